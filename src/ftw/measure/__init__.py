"""Workspace areas: brute-force grid counts (Sec. III) and exact boundary integrals (Secs. IV-V)."""

from __future__ import annotations

import enum

from ftw._validation import check_arm, check_choice
from ftw.measure.grid import Grid, grid_areas, make_grid
from ftw.measure.result import Areas

__all__ = ["Areas", "Grid", "Method", "areas", "grid_areas", "make_grid"]


class Method(enum.Enum):
    """How areas are computed."""

    GRID = "grid"
    EXACT = "exact"


def areas(arm, limits, *, method: str = "grid", resolution: int = 400, failures=None, progress=None) -> Areas:
    """Areas of W0, W1-W3, WF and A0max for one design (Table I), by ``method``.

    Parameters
    ----------
    arm : Arm
        The robot, e.g. ``ftw.preset("pa10")``.
    limits : Limits or (3, 2) array
        Artificial limits; build them with :func:`ftw.symmetric_limits` (Δθ in degrees) or
        :meth:`ftw.Limits.from_degrees`.  A bare array is in radians.
    method : {"grid", "exact"}, keyword-only
        Count grid cells (Sec. III; with an error bound) or integrate the exact boundaries
        (Secs. IV-V).
    resolution : int, keyword-only
        Grid cells a side (grid method only).
    failures : sequence of int, optional, keyword-only
        The failure index set F (1-based joints); default ``arm.failures``.
    progress : callable(done, total), optional, keyword-only
        Progress: blocks of grid points, or the exact regions (W0, each W_i and W_S, WF).

    Returns
    -------
    Areas

    Raises
    ------
    FtwInputError
        For a bad argument (the message names it).
    BoundaryError
        When ``method="exact"`` cannot resolve a region's boundary (never a wrong number).

    Examples
    --------
    >>> import ftw
    >>> arm = ftw.preset("pa10")
    >>> result = ftw.areas(arm, ftw.symmetric_limits(arm, [24.4, 45.1, 40.9]), method="exact")
    >>> round(result.A0, 4), round(result.AF, 4)
    (0.9932, 0.2223)
    """
    check_arm(arm)
    method = check_choice(method, Method, "method")
    if method == "grid":
        return grid_areas(arm, limits, resolution=resolution, failures=failures, progress=progress)
    from ftw.measure.exact import exact_areas

    return exact_areas(arm, limits, failures=failures, progress=progress)
