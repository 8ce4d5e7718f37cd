"""What every stage of the boundary computation shares: tolerances, the error, limit names."""

from __future__ import annotations

from ftw.robot import TWO_PI

_GROUP_TOL = 1e-9  # circles closer than this (centre and radius, m) are the same circle
_JOIN_TOL = 1e-7  # arc ends closer than this (m) are the same vertex
_MIN_RADIUS = 1e-9
_LOWER_BAR, _OVER_BAR = "\u0332", "\u0304"


class BoundaryError(RuntimeError):
    """A region's boundary could not be resolved into closed loops of known arcs."""


def _limit_name(kind: str, joint: int) -> str:
    letter = "a" if kind.startswith("artificial") else "b"
    mark = _LOWER_BAR if kind.endswith("lower") else _OVER_BAR
    return f"q{joint + 1} = {letter}{mark}{joint + 1}"


def _angle_in(angle: float, interval) -> float | None:
    """The representative of ``angle`` (mod 2π) inside ``interval``, or None."""
    lo, hi = float(interval[0]), float(interval[1])
    shifted = lo + (angle - lo) % TWO_PI
    if shifted <= hi + 1e-12:
        return min(shifted, hi)
    if abs(shifted - TWO_PI - lo) < 1e-12:
        return lo
    return None
