"""Workspace areas: brute-force grid counts (Sec. III) and exact boundary integrals (Secs. IV-V)."""

from __future__ import annotations

import enum

from ftw._validation import check_choice
from ftw.measure.grid import Grid, grid_areas, make_grid
from ftw.measure.result import Areas

__all__ = ["Areas", "Grid", "Method", "areas", "grid_areas", "make_grid"]


class Method(enum.Enum):
    """How areas are computed."""

    GRID = "grid"
    EXACT = "exact"


def areas(arm, limits, *, method: str = "grid", resolution: int = 400, failures=None) -> Areas:
    """Areas of W0, W1-W3, WF and A0max for one design, by ``method`` ("grid" or "exact")."""
    method = check_choice(method, Method, "method")
    if method == "grid":
        return grid_areas(arm, limits, resolution=resolution, failures=failures)
    from ftw.measure.exact import exact_areas

    return exact_areas(arm, limits, failures=failures)
