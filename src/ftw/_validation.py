"""One place that checks user input and names the bad argument.

Every public function and the command line call these helpers, so a user sees the same
one-line message from Python (as :class:`FtwInputError`, a ``ValueError``) and from the shell
(exit status 2, no traceback).
"""

from __future__ import annotations

import enum
import math
import numbers
import warnings
from collections.abc import Iterable

import numpy as np

__all__ = [
    "FtwInputError",
    "FtwWarning",
    "check_arm",
    "check_choice",
    "check_failures",
    "check_finite_array",
    "check_integer",
    "check_joint",
    "check_joint_count",
    "check_points",
    "check_resolution",
    "check_workers",
    "warn",
]


class FtwInputError(ValueError):
    """A user-supplied value is not allowed; the message names the argument and what is."""

    def __init__(self, argument: str, message: str, *, path: bool = False):
        self.argument = argument
        self.message = message
        self.path = path  # ``argument`` is a file the user named, not an option: shown as it is
        super().__init__(f"{argument}: {message}")

    def __reduce__(self):
        # Picklable, so that an error raised in a worker process reaches the user as itself.
        return (_input_error, (type(self), self.argument, self.message, self.path))


def _input_error(cls, argument, message, path):
    return cls(argument, message, path=path)


class FtwWarning(UserWarning):
    """Something ftw can compute but that is probably not what the user meant (units, say)."""


def n_joint_arm(n: int) -> str:
    """The words "a 6-joint arm" or "an 8-joint arm", with the article as the number is spoken."""
    return f"{'an' if n in (8, 11, 18) else 'a'} {n}-joint arm"


def warn(message: str, *, stacklevel: int = 3) -> None:
    """Issue an :class:`FtwWarning` (the command line prints it as one ``ftw: warning:`` line)."""
    warnings.warn(message, FtwWarning, stacklevel=stacklevel)


def check_finite_array(
    value, argument: str, *, shape=None, positive=False, nonnegative=False, allow_inf=False
):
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
    allow_inf : bool, keyword-only
        Accept ``inf`` and ``-inf`` (physical limits of a free joint); NaN is always refused.
    """
    if (
        value is None
        or isinstance(value, (bool, np.bool_, str, bytes))
        or (
            isinstance(value, (list, tuple))
            and any(isinstance(v, (bool, np.bool_, str, bytes)) for v in value)
        )
    ):
        raise FtwInputError(argument, f"expected numbers, got {value!r}")
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise FtwInputError(argument, f"expected numbers, got {value!r}") from None
    if np.asarray(value).dtype.kind == "b":
        raise FtwInputError(argument, f"expected numbers, got {value!r}")
    if shape is not None:
        if array.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, array.shape, strict=True)
        ):
            raise FtwInputError(argument, f"expected {_shape_text(shape)}, got {_got_text(array)}")
    if np.isnan(array).any():
        raise FtwInputError(argument, "NaN is not a number")
    if not allow_inf and np.isinf(array).any():
        raise FtwInputError(argument, f"every value must be finite, got {_show(array)}")
    if positive and not (array > 0).all():
        raise FtwInputError(argument, f"every value must be > 0, got {_show(array)}")
    if nonnegative and not (array >= 0).all():
        raise FtwInputError(argument, f"every value must be >= 0, got {_show(array)}")
    return array


def _show(array) -> str:
    array = np.asarray(array)
    return f"{array.tolist()}" if array.size <= 8 else f"an array of shape {array.shape}"


def check_points(points, argument: str = "points") -> np.ndarray:
    """(N, 2) float array of finite workspace points (metres); one point may be given as (2,)."""
    array = check_finite_array(points, argument)
    if array.ndim == 1 and array.shape == (2,):
        array = array.reshape(1, 2)
    if array.ndim == 1 and array.size == 0:
        array = array.reshape(0, 2)
    if array.ndim != 2 or array.shape[1] != 2:
        raise FtwInputError(argument, f"expected an N x 2 array of x, y in metres, got shape {array.shape}")
    return array


def check_integer(value, argument: str, *, minimum=None, maximum=None) -> int:
    """Return ``value`` as an int; refuse bools, fractions, NaN and values out of range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise FtwInputError(argument, f"expected a whole number, got {value!r}")
    if not math.isfinite(value) or value != int(value):
        raise FtwInputError(argument, f"expected a whole number, got {value!r}")
    value = int(value)
    if minimum is not None and value < minimum or maximum is not None and value > maximum:
        allowed = (
            f"from {minimum} to {maximum}"
            if minimum is not None and maximum is not None
            else (f">= {minimum}" if minimum is not None else f"<= {maximum}")
        )
        raise FtwInputError(argument, f"expected a whole number {allowed}, got {value}")
    return value


def check_joint(joint, joints: int, argument: str = "joint") -> int:
    """A 1-based joint number of an arm with ``joints`` joints, as an int (1 ... joints)."""
    if isinstance(joint, (bool, np.bool_)) or not isinstance(joint, numbers.Real):
        raise FtwInputError(argument, f"joints are numbered {_numbering(joints)}; got {joint!r}")
    if not math.isfinite(joint) or joint != int(joint) or not 1 <= joint <= joints:
        raise FtwInputError(argument, f"joints are numbered {_numbering(joints)}; got {joint!r}")
    return int(joint)


def _numbering(joints: int) -> str:
    return ", ".join(str(j) for j in range(1, joints + 1))


def check_failures(failures, joints: int, argument: str = "failures") -> tuple[int, ...]:
    """The failure index set F as a sorted tuple of distinct 1-based joints (paper Eq. 7).

    A single joint number is taken as the set of that one joint; an empty set is refused, and so
    is a joint given twice (a set names each joint once: ``--fail 1 1`` is most likely a typo).
    """
    if isinstance(failures, numbers.Real) and not isinstance(failures, (bool, np.bool_)):
        failures = (failures,)
    if isinstance(failures, np.ndarray):
        failures = failures.tolist()
    if isinstance(failures, (str, bytes)) or not isinstance(failures, Iterable):
        raise FtwInputError(
            argument, f"expected joint numbers such as [2] or [1, 2, 3] (1-based), got {failures!r}"
        )
    given = list(failures)
    if not given:
        raise FtwInputError(argument, f"give at least one joint (numbered {_numbering(joints)})")
    try:
        checked = [check_joint(f, joints, argument) for f in given]
    except FtwInputError:
        raise FtwInputError(argument, f"joints are numbered {_numbering(joints)}; got {given!r}") from None
    twice = sorted({j for j in checked if checked.count(j) > 1})
    if twice:
        raise FtwInputError(
            argument,
            f"joint {twice[0]} is given more than once; a set names each joint once, got {checked!r}",
        )
    return tuple(sorted(checked))


def check_workers(workers, *, work: int | None = None, argument: str = "workers") -> int:
    """Processes to use: default every core; never more than the pieces of ``work`` to share."""
    import os

    cores = os.cpu_count() or 1
    if workers is None:
        workers = cores
    else:
        workers = check_integer(workers, argument, minimum=1)
        if workers > 4 * cores:
            message = f"{workers} processes on {cores} cores would only wait on each other; using {cores}"
            warn(f"{argument}: {message}")
            workers = cores
    if work is not None:
        workers = max(1, min(workers, int(work)))
    return workers


def check_joint_count(limits, joints: int, argument: str = "limits") -> None:
    """Refuse (count, k, 2) limits for k joints other than the arm's ``joints``, saying both counts."""
    try:
        shape = np.shape(limits)
    except ValueError:  # ragged: check_finite_array says what is wrong
        return
    if len(shape) == 3 and shape[2] == 2 and shape[1] != joints:
        raise FtwInputError(argument, f"these are limits for {shape[1]} joints, and the arm has {joints}")


def check_arm(arm, argument: str = "arm"):
    """Refuse anything that is not an :class:`ftw.Arm` (a preset name, say) with a clear message."""
    from ftw.robot import Arm

    if not isinstance(arm, Arm):
        hint = f"ftw.preset({arm!r})" if isinstance(arm, str) else "ftw.preset('pa10')"
        raise FtwInputError(argument, f"expected an ftw.Arm such as {hint}, got {type(arm).__name__}")
    return arm


def check_flag(value, argument: str) -> bool:
    """``value`` if it is True or False (numpy's too); otherwise raise (a string "no" is true)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise FtwInputError(argument, f"expected True or False, got {value!r}")


def read_user_text(path, argument: str, *, what: str | None = None) -> str:
    """The text of a file the user named (UTF-8, a byte-order mark dropped), or raise naming ``argument``.

    The reason is the system's words ("No such file or directory", "Is a directory"), or "not
    UTF-8 text"; ``what`` names the file in the message (default its path).
    """
    from pathlib import Path

    try:
        return Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        reason = "not UTF-8 text"
    except OSError as error:
        reason = error.strerror or type(error).__name__
    raise FtwInputError(argument, f"cannot read {what or path} ({reason})")


def check_callback(value, argument: str, expected: str):
    """``value`` if it is None or callable (a progress report, say); otherwise raise saying what it takes."""
    if value is not None and not callable(value):
        raise FtwInputError(argument, f"expected {expected}, got {type(value).__name__}")
    return value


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
            f"{resolution} x {resolution} cells need about {need / 1024**3:.3g} GiB; "
            f"this machine allows at most about {largest} cells a side",
        )
    return resolution


def _shape_text(shape) -> str:
    """'a list of numbers', '3 numbers', 'N x 2 numbers': what a shape asks for, in words."""
    if shape == (-1,):
        return "a list of numbers"
    if shape == ():
        return "one number"
    return " x ".join("N" if s == -1 else str(s) for s in shape) + " numbers"


def _got_text(array) -> str:
    """'one number', '4 numbers' or 'an array of shape (2, 3)': what was given, in words."""
    if array.ndim == 0:
        return "one number"
    if array.ndim == 1:
        return f"{len(array)} number" + ("" if len(array) == 1 else "s")
    return f"an array of shape {array.shape}"
