"""One place that checks user input and names the bad argument.

Every public function and the command line call these helpers, so a user sees the same
one-line message from Python (as :class:`FtwInputError`, a ``ValueError``) and from the shell
(exit status 2, no traceback).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable

import numpy as np

__all__ = ["FtwInputError", "check_choice", "check_finite_array", "check_resolution"]


class FtwInputError(ValueError):
    """A user-supplied value is not allowed; the message names the argument and what is."""

    def __init__(self, argument: str, message: str):
        self.argument = argument
        super().__init__(f"{argument}: {message}")


def check_finite_array(value, argument: str, *, shape=None, positive=False, nonnegative=False):
    """Return ``value`` as a float array, or raise naming ``argument``.

    Parameters
    ----------
    value : array_like
        What the user gave.
    argument : str
        Its name as the user knows it (``"links"``, ``"--dtheta"``).
    shape : tuple of int, optional
        Required shape; ``-1`` matches any length.
    positive, nonnegative : bool, keyword-only
        Require every entry to be > 0 (or >= 0).
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise FtwInputError(argument, f"expected numbers, got {value!r}") from None
    if shape is not None:
        if array.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, array.shape, strict=True)
        ):
            want = " x ".join("any" if s == -1 else str(s) for s in shape)
            raise FtwInputError(argument, f"expected {want} numbers, got shape {array.shape}")
    if np.isnan(array).any():
        raise FtwInputError(argument, "NaN is not a number")
    if positive and not (array > 0).all():
        raise FtwInputError(argument, f"every value must be > 0, got {array.tolist()}")
    if nonnegative and not (array >= 0).all():
        raise FtwInputError(argument, f"every value must be >= 0, got {array.tolist()}")
    return array


def check_choice(value, choices: type[enum.Enum] | Iterable[str], argument: str):
    """Return ``value`` if it is one of ``choices``; otherwise raise listing them."""
    names = [c.value for c in choices] if isinstance(choices, type) else list(choices)
    if isinstance(value, enum.Enum):
        value = value.value
    if value not in names:
        raise FtwInputError(argument, f"{value!r} is not one of {', '.join(map(repr, names))}")
    return value


def available_memory_bytes() -> int:
    """Memory the machine can give us now (MemAvailable), falling back to physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        import os

        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def check_resolution(resolution, *, bytes_per_cell: float, argument: str = "resolution") -> int:
    """Return the grid resolution as an int, refusing one that cannot fit in memory.

    ``bytes_per_cell`` is what the caller keeps per grid cell; half of the available memory
    is the most we allow ourselves.
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer, float)):
        raise FtwInputError(argument, f"expected a whole number of cells, got {resolution!r}")
    if not math.isfinite(resolution) or resolution != int(resolution) or resolution < 2:
        raise FtwInputError(argument, f"expected a whole number >= 2, got {resolution!r}")
    resolution = int(resolution)
    need = float(resolution) ** 2 * bytes_per_cell
    have = available_memory_bytes() / 2
    if need > have:
        largest = int(math.sqrt(have / bytes_per_cell))
        raise FtwInputError(
            argument,
            f"{resolution} x {resolution} cells need about {need / 1024**3:.1f} GiB; "
            f"this machine allows at most about {largest}",
        )
    return resolution
