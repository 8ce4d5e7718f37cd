"""Deprecated import paths kept working for a while.

The subpackage of area methods was called ``ftw.areas``, which clashed with the function
:func:`ftw.areas`: ``import ftw.areas as m`` gave the function.  It is now
:mod:`ftw.measure`; importing ``ftw.areas.<module>`` still works, warns, and gives the same
module objects as ``ftw.measure.<module>`` (so classes compare equal), while ``ftw.areas``
stays the function (its signature, docstring and pickling untouched).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

__all__ = ["install"]

_OLD, _NEW = "ftw.areas", "ftw.measure"


def _warn(name: str) -> None:
    warnings.warn(
        f"{name} is deprecated; use {name.replace(_OLD, _NEW, 1)}", DeprecationWarning, stacklevel=3
    )


class _Loader(importlib.abc.Loader):
    """``ftw.areas`` is the function :func:`ftw.areas` itself; ``ftw.areas.<module>`` the new module."""

    def create_module(self, spec):
        return types.ModuleType(spec.name)  # a placeholder: exec_module puts the real object in place

    def exec_module(self, module):
        name = module.__name__
        if name == _OLD:
            from ftw.measure import areas

            areas.__path__ = []  # lets the import system look up ftw.areas.<module> through us
            areas.__spec__ = module.__spec__
            sys.modules[name] = areas  # so `import ftw.areas...` leaves ftw.areas the function
            return
        _warn(name)
        sys.modules[name] = importlib.import_module(_NEW + name[len(_OLD) :])


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        if fullname == _OLD or fullname.startswith(_OLD + "."):
            return importlib.machinery.ModuleSpec(fullname, _Loader(), is_package=fullname == _OLD)
        return None


def install() -> None:
    """Add the finder once (called by ``ftw/__init__``)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())


def _stop_words() -> dict:
    import signal

    words = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated"}
    if hasattr(signal, "SIGHUP"):  # the terminal closed (not on Windows)
        words[signal.SIGHUP] = "hung up (the terminal closed)"
    return words


#: The signals that stop ftw, and what the command line says for each (exit status 128 + number).
#: The console script's first instant (``ftw_entry``, which must not import ftw) keeps a copy.
STOP_WORDS = _stop_words()


@contextlib.contextmanager
def signals_held(on_first=None):
    """The signals of STOP_WORDS held back inside: remembered, and handed on once the block is done.

    Some third-party code catches BaseException (trimesh's imports, under yourdfpy, while they
    probe optional dependencies; llvmlite's callbacks while numba compiles; asyncio's loop around
    each callback of the explorer's server), which would swallow the exception ftw's signal
    handler raises: Ctrl-C would be lost, or reported as another error.  Once the block ends the
    signal goes to the handler that was in place (which raises, or exits, as before).

    ``on_first``: called at the first signal, to end the block soon (the explorer stops its
    server's loop); a second signal before the block ends then ends the process at once.
    """
    import os
    import signal

    got: list[int] = []
    previous = {}

    def hold(number, frame):
        if got and on_first is not None:  # asked twice: leave now (the explorer holds no file open)
            os.write(2, f"ftw: {STOP_WORDS.get(number, 'interrupted')}\n".encode())
            os._exit(128 + number)
        got.append(number)
        if on_first is not None:
            on_first()

    try:
        for signum in STOP_WORDS:
            handler = signal.getsignal(signum)
            if handler is not signal.SIG_IGN:
                previous[signum] = signal.signal(signum, hold)
    except ValueError:  # not the main thread: signals are not ours to handle
        pass
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if got:
            handler = previous[got[0]]
            if callable(handler):
                handler(got[0], None)
            else:
                os.kill(os.getpid(), got[0])  # the default action, now that it can act


def import_uninterrupted(name: str):
    """Import a third-party module with ftw's stop signals held back until done (:func:`signals_held`)."""
    import importlib

    with signals_held():
        return importlib.import_module(name)
