"""Worker processes that stop when asked and die with their parent.

* Workers ignore SIGINT: Ctrl-C reaches the parent, which cancels what has not started and
  terminates the workers at once, instead of letting the pool finish (and throw away) the rest.
* On Linux each worker asks the kernel to kill it when its parent dies (PR_SET_PDEATHSIG), and
  every worker also watches its parent's pid, so SIGKILL or SIGTERM of the parent leaves no
  worker behind.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import os
import signal
import sys
import threading

__all__ = ["terminate", "worker_pool"]

_PR_SET_PDEATHSIG = 1


def _watch_parent(parent: int) -> None:
    while True:
        threading.Event().wait(0.5)
        if os.getppid() != parent:
            os._exit(1)


def _initialise(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "SIGHUP"):  # the terminal closing reaches the parent too, which stops us
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, inherited by fork
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # the parent died before we got here
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _context():
    # fork keeps start-up cheap (no re-import per worker) and makes the workers children of this
    # process; elsewhere the platform's default.
    if sys.platform.startswith("linux"):
        return multiprocessing.get_context("fork")
    return None


@contextlib.contextmanager
def worker_pool(workers: int):
    """A ``ProcessPoolExecutor`` of ``workers`` processes, terminated at once on any exception."""
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=_context(), initializer=_initialise, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        terminate(pool)
        raise
    else:
        pool.shutdown(wait=True)


def terminate(pool) -> None:
    """Cancel queued work and kill the workers now (they hold no state worth keeping)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)  # shutdown() forgets it
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.kill()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=1)
    # The pool's manager thread now sees its workers gone and closes its wake-up pipe.  Wait
    # for it: Python 3.11's exit hook writes to that pipe without the pool's lock, and if the
    # thread closes it meanwhile the user gets "OSError: Bad file descriptor" and a traceback
    # after the one-line message (fixed in CPython by gh-125451, not in 3.11).
    if manager is not None:
        with contextlib.suppress(Exception):
            manager.join(timeout=2)
