"""Deprecated import paths kept working for a while.

The subpackage of area methods was called ``ftw.areas``, which clashed with the function
:func:`ftw.areas`: ``import ftw.areas as m`` gave the function.  It is now
:mod:`ftw.measure`; importing ``ftw.areas.<module>`` still works, warns, and gives the same
module objects as ``ftw.measure.<module>`` (so classes compare equal).  The alias module is
callable like the function it would otherwise hide.
"""

from __future__ import annotations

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


class _AreasAlias(types.ModuleType):
    """``ftw.areas`` as a module: forwards to ftw.measure, and calls :func:`ftw.areas`."""

    def __call__(self, *args, **kwargs):
        from ftw.measure import areas

        return areas(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        _warn(f"{_OLD}.{name}")
        return getattr(importlib.import_module(_NEW), name)


class _Loader(importlib.abc.Loader):
    def create_module(self, spec):
        if spec.name == _OLD:
            module = _AreasAlias(_OLD, "deprecated alias of ftw.measure")
            module.__path__ = []
            return module
        _warn(spec.name)
        return importlib.import_module(_NEW + spec.name[len(_OLD) :])

    def exec_module(self, module):
        pass


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        if fullname == _OLD or fullname.startswith(_OLD + "."):
            return importlib.machinery.ModuleSpec(fullname, _Loader(), is_package=fullname == _OLD)
        return None


def install() -> None:
    """Add the finder once (called by ``ftw/__init__``)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())
