"""Brute-force grid areas (paper Sec. III): count the cells whose centres are members."""

from __future__ import annotations

import dataclasses

import numpy as np

from ftw._validation import check_arm, check_callback, check_resolution
from ftw.measure.result import Areas, set_key
from ftw.membership import Membership, failure_set, in_w0, limits_array, load_kernel, membership
from ftw.robot import Arm

__all__ = ["Grid", "boundary_cells", "check_grid_resolution", "grid_areas", "make_grid"]

# What a grid keeps per cell while areas are counted: coordinates, radius, five masks and
# the per-chunk working set of the membership test.
BYTES_PER_CELL = 64


@dataclasses.dataclass(frozen=True)
class Grid:
    """An N x N grid of square cells over [-R, R]², R = l1 + l2 + l3.

    Only cells whose centres lie in the reach annulus of the unlimited arm can be members;
    ``points`` holds those centres and ``index`` their flat positions in the full grid.
    """

    resolution: int
    half_width: float
    points: np.ndarray
    index: np.ndarray

    @property
    def cell(self) -> float:
        """Edge length of a cell (m)."""
        return 2 * self.half_width / self.resolution

    @property
    def cell_area(self) -> float:
        """Area of a cell (m²)."""
        return self.cell**2

    def image(self, mask) -> np.ndarray:
        """(N, N) bool image of a mask over ``points``; row = y index, column = x index."""
        full = np.zeros(self.resolution * self.resolution, dtype=bool)
        full[self.index] = mask
        return full.reshape(self.resolution, self.resolution)

    @property
    def centres(self) -> np.ndarray:
        """(N,) cell-centre coordinates along either axis."""
        return -self.half_width + self.cell * (np.arange(self.resolution) + 0.5)


def check_grid_resolution(resolution) -> int:
    """``resolution`` as an int, refused unless >= 2 and small enough for this machine's memory."""
    return check_resolution(resolution, bytes_per_cell=BYTES_PER_CELL)


def make_grid(arm: Arm, resolution: int) -> Grid:
    """The grid used for ``arm`` at ``resolution`` cells a side (refuses one too big for memory)."""
    resolution = check_grid_resolution(resolution)
    half_width = arm.reach
    cell = 2 * half_width / resolution
    centres = -half_width + cell * (np.arange(resolution) + 0.5)
    x, y = np.meshgrid(centres, centres)
    radius = np.hypot(x, y).ravel()
    index = np.flatnonzero((radius <= half_width) & (radius >= arm.inner_reach))
    points = np.stack([x.ravel()[index], y.ravel()[index]], axis=1)
    return Grid(resolution, half_width, points, index)


def boundary_cells(image) -> int:
    """Number of member cells with a non-member among their 8 neighbours, and vice versa."""
    padded = np.pad(image, 1)
    mixed = np.zeros(image.shape, dtype=bool)
    rows, cols = image.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                mixed |= padded[1 + dy : 1 + dy + rows, 1 + dx : 1 + dx + cols] != image
    return int(mixed.sum())


def _error(grid: Grid, mask) -> float:
    # The boundary passes through about half of the mixed cells; any of those may be counted
    # wrongly, so their area bounds the error (a bound, not a standard error).
    return 0.5 * boundary_cells(grid.image(mask)) * grid.cell_area


def grid_areas(arm: Arm, limits, *, resolution: int = 400, failures=None, progress=None) -> Areas:
    """A0, AF, A1-A3 and A0max by counting grid cells (paper Sec. III).

    Parameters
    ----------
    arm : Arm
    limits : Limits or (3, 2) array
        Artificial limits (radians).
    resolution : int, keyword-only
        Cells along each side of the square [-R, R]².
    failures : sequence of int, optional, keyword-only
        Failure index set F (1-based), default ``arm.failures``.
    progress : callable(done, total), optional, keyword-only
        Called as blocks of grid points finish (a fine grid takes many seconds).

    Returns
    -------
    Areas
        With ``errors`` (m², the area of cells the boundary crosses) and ``details``
        (``resolution``, ``cell`` in m).

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("pa10")
    >>> areas = grid_areas(arm, symmetric_limits(arm, [24.4, 45.1, 40.9]), resolution=100)
    >>> round(areas.A0, 2), round(areas.AF, 2)
    (0.99, 0.22)
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    failures = failure_set(arm, failures)
    check_callback(progress, "progress", "a function of (done, total)")
    grid = make_grid(arm, resolution)
    load_kernel(arm, points=len(grid.points) * (arm.n + 2))  # W0, each Wi and A0max's W0 at once
    # Blocks of points between progress calls: an arm of five or more joints, or several locks,
    # costs 10-10^4 times more a point than the 3R kernels, so its blocks are smaller (for 4R
    # arms smaller blocks cost more time than they show progress).
    size = 65536 if arm.n <= 4 and arm.tolerate == 1 else 8192
    blocks = np.array_split(np.arange(len(grid.points)), max(1, -(-len(grid.points) // size)))
    parts, full_parts = [], []
    for k, block in enumerate(blocks):
        if progress:
            progress(k, len(blocks))
        parts.append(membership(arm, grid.points[block], limits, failures=failures))
        full_parts.append(in_w0(arm, grid.points[block], arm.physical))
    if progress:
        progress(len(blocks), len(blocks))
    member = Membership(
        np.concatenate([p.w0 for p in parts]),
        np.concatenate([p.wi for p in parts], axis=1),
        np.concatenate([p.wf for p in parts]),
        {joints: np.concatenate([p.ws[joints] for p in parts]) for joints in parts[0].ws},
    )
    full = np.concatenate(full_parts)
    cell_area = grid.cell_area
    masks = {"A0": member.w0, "AF": member.wf, "A0max": full}
    masks.update({f"A{j + 1}": member.wi[j] for j in range(arm.n)})
    sets = {set_key(joints): mask for joints, mask in member.ws.items()}
    masks.update(sets)
    return Areas(
        A0=float(member.w0.sum() * cell_area),
        AF=float(member.wf.sum() * cell_area),
        A0max=float(full.sum() * cell_area),
        Ai=tuple(float(member.wi[j].sum() * cell_area) for j in range(arm.n)),
        method="grid",
        errors={name: _error(grid, mask) for name, mask in masks.items()},
        details={"resolution": grid.resolution, "cell": grid.cell},
        sets={name: float(mask.sum() * cell_area) for name, mask in sets.items()},
    )
