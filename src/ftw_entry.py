"""The ``ftw`` console script: Ctrl-C is handled from the first instant, before ftw is imported.

Importing ftw (numpy, matplotlib, click) takes a few tenths of a second; a SIGINT, SIGTERM or
SIGHUP in that time would otherwise print a KeyboardInterrupt traceback (or nothing).  Here it
exits quietly with the usual status (130, 143, 129); once :func:`ftw.cli.main` runs, its own
handlers take over.
"""

from __future__ import annotations

import os
import signal
import sys


def _early_stop(signum, frame):
    # Nothing has been started yet, so there is nothing to clean up: leave at once.  Raising here
    # instead would unwind through whatever is being imported, and some imports turn any error
    # into their own ImportError with a traceback (numpy's C extension did, for SIGTERM).
    try:
        os.write(2, f"ftw: {STOP_WORDS.get(signum, 'interrupted')}\n".encode())
    except OSError:
        pass
    os._exit(128 + signum)


# What ftw says when each signal stops it (exit status 128 + the signal's number): a copy of
# ftw._compat.STOP_WORDS, which this module cannot import in its first instant (a test holds them equal).
STOP_WORDS = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated"}
if hasattr(signal, "SIGHUP"):  # the terminal closed (not on Windows)
    STOP_WORDS[signal.SIGHUP] = "hung up (the terminal closed)"


def main():
    """Entry point of the ``ftw`` console script."""
    for signum in STOP_WORDS:
        if signal.getsignal(signum) is not signal.SIG_IGN:  # ignored by our parent: keep it so
            signal.signal(signum, _early_stop)
    from ftw.cli import main as cli_main

    return cli_main()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
