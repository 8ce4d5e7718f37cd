"""Task-driven design: artificial limits whose WF contains a task (the paper's closing use case).

An automation engineer gives the task as workspace points, or as a region (disc or polygon) that is
sampled into points.  ftw tests every design of a lattice of symmetric limits for whether all task
points are in its WF, using the per-point work of the sweep (:func:`ftw.membership.w0_distance_table`
and :func:`ftw.membership.wi_half_widths`, which decide membership exactly for every design at once),
keeps the covering designs, finds their Pareto front for (A0/A0max, AF/A0) and recommends one.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from ftw._validation import (
    FtwInputError,
    check_arm,
    check_finite_array,
    check_joint_count,
    check_points,
    read_user_text,
)
from ftw.membership import failure_set, in_w0, membership
from ftw.pareto import pareto_mask
from ftw.robot import Arm
from ftw.sweep import Lattice, lattice_counts, sweep

__all__ = [
    "Design",
    "DesignResult",
    "check_task_reach",
    "design_for_task",
    "disc_points",
    "polygon_points",
    "read_points",
]


def read_points(path, *, argument: str = "task") -> np.ndarray:
    """(N, 2) points from a CSV of x, y in metres.

    A first row that is not numbers is a header: its columns must include ``x`` and ``y`` (in
    any order, any case; other columns are ignored); without a header the first two columns are
    x and y.  Lines starting with ``#`` and a UTF-8 byte-order mark are ignored.
    """
    path = Path(path)
    rows = list(csv.reader(read_user_text(path, argument).splitlines()))
    points = []
    columns = (0, 1)
    first = True
    for number, row in enumerate(rows, start=1):
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        if first:
            first = False
            try:
                [float(c) for c in cells[:2]]
            except ValueError:
                names = [c.lower() for c in cells]
                if "x" not in names or "y" not in names:
                    raise FtwInputError(
                        argument,
                        f"{path}:{number}: a header must name columns x and y, got {', '.join(cells)}",
                    ) from None
                columns = (names.index("x"), names.index("y"))
                continue
        if columns == (0, 1) and len([c for c in cells if c]) != 2:
            raise FtwInputError(
                argument, f"{path}:{number}: expected two numbers x, y in metres, got {len(cells)}"
            )
        try:
            values = [float(cells[k]) for k in columns]
        except (ValueError, IndexError):
            raise FtwInputError(argument, f"{path}:{number}: expected two numbers x, y in metres") from None
        if not np.isfinite(values).all():
            raise FtwInputError(argument, f"{path}:{number}: expected two finite numbers x, y in metres")
        points.append(values)
    if not points:
        raise FtwInputError(argument, f"{path}: no points (expected rows of x, y in metres)")
    return np.array(points)


def check_task_reach(arm: Arm, points, argument: str = "task") -> None:
    """Refuse at once a task that reaches beyond the arm (no design could ever cover it)."""
    points = check_points(points, argument)
    distance = float(np.hypot(points[:, 0], points[:, 1]).max())
    if distance > arm.reach * (1 + 1e-12):
        raise FtwInputError(
            argument,
            f"the task reaches {distance:g} m from the base, beyond the arm's reach of {arm.reach:g} m",
        )


def disc_points(centre, radius, *, spacing: float = 0.01) -> np.ndarray:
    """Points sampling a disc: its rim every ``spacing`` m and a square lattice inside."""
    centre = check_finite_array(centre, "disc", shape=(2,))
    radius = float(check_finite_array(radius, "disc", positive=True))
    spacing = float(check_finite_array(spacing, "spacing", positive=True))
    if (2 * radius / spacing) ** 2 > 4e6:
        raise FtwInputError(
            "disc", f"a disc of radius {radius:g} m sampled every {spacing:g} m is too many points"
        )
    count = max(16, int(np.ceil(2 * np.pi * radius / spacing)))
    angle = np.linspace(0, 2 * np.pi, count, endpoint=False)
    rim = centre + radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    axis = np.arange(-radius, radius + spacing / 2, spacing)
    x, y = np.meshgrid(axis, axis)
    inside = np.hypot(x, y) < radius
    return np.concatenate([rim, centre + np.stack([x[inside], y[inside]], axis=1)])


def polygon_points(vertices, *, spacing: float = 0.01) -> np.ndarray:
    """Points sampling a polygon: its edges every ``spacing`` m and a square lattice inside."""
    from matplotlib.path import Path as MplPath

    vertices = check_finite_array(vertices, "polygon", shape=(-1, 2))
    if len(vertices) < 3:
        raise FtwInputError("polygon", "a polygon needs at least three vertices")
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    if np.prod(extent / spacing + 1) > 4e6:
        raise FtwInputError("polygon", f"a polygon of {extent[0]:g} x {extent[1]:g} m is too many points")
    edges = []
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0), strict=True):
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        edges.append(a + np.linspace(0, 1, count, endpoint=False)[:, None] * (b - a))
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    x, y = np.meshgrid(np.arange(lo[0], hi[0], spacing), np.arange(lo[1], hi[1], spacing))
    grid = np.stack([x.ravel(), y.ravel()], axis=1)
    inside = grid[MplPath(vertices).contains_points(grid)]
    return np.concatenate([*edges, inside])


@dataclasses.dataclass(frozen=True)
class Design:
    """One candidate set of artificial limits and its areas."""

    dtheta: np.ndarray | None  # (n,) degrees, None for limits not symmetric about θ*
    lower: np.ndarray  # (n,) degrees
    upper: np.ndarray
    A0: float
    AF: float
    A0_over_A0max: float
    AF_over_A0: float
    score: float

    def to_dict(self) -> dict:
        """JSON-ready dict (degrees, m²)."""
        return {
            "dtheta": None if self.dtheta is None else self.dtheta.tolist(),
            "lower": self.lower.tolist(),
            "upper": self.upper.tolist(),
            "A0": self.A0,
            "AF": self.AF,
            "A0_over_A0max": self.A0_over_A0max,
            "AF_over_A0": self.AF_over_A0,
            "score": self.score,
        }


@dataclasses.dataclass
class DesignResult:
    """The outcome of :func:`design_for_task`."""

    recommended: Design | None
    pareto: list  # covering Pareto-optimal designs, by increasing A0/A0max
    covering: int  # how many designs of the lattice cover the task
    designs: int  # how many were tried
    rule: str
    verified: bool  # the recommendation's WF holds every task point, by the direct per-point test
    method: str
    failures: tuple = ()
    reason: str | None = None  # why nothing covers, when that is known before any design is tried

    def to_dict(self) -> dict:
        """JSON-ready dict; ``recommended`` is None when no design covers the task."""
        return {
            "recommended": None if self.recommended is None else self.recommended.to_dict(),
            "pareto": [d.to_dict() for d in self.pareto],
            "covering_designs": self.covering,
            "designs_tried": self.designs,
            "rule": self.rule,
            "verified": self.verified,
            "area_method": self.method,
            "failures": list(self.failures),
            "reason": self.reason,
        }


def design_for_task(
    arm: Arm,
    task,
    *,
    lattice: Lattice | None = None,
    weight: float | None = None,
    method: str = "grid",
    resolution: int = 200,
    failures=None,
    workers: int | None = None,
    limits=None,
) -> DesignResult:
    """Artificial limits whose failure-tolerant workspace contains every task point.

    Parameters
    ----------
    arm : Arm
    task : (N, 2) array
        Task points in metres.
    lattice : Lattice, optional, keyword-only
        Designs to try; default the arm's lattice (:meth:`Lattice.for_arm`: the paper's for 3 joints).
    weight : float in [0, 1], optional, keyword-only
        Recommend the covering Pareto design maximising weight·A0/A0max + (1 - weight)·AF/A0.
        Default (None): maximise min(A0/A0max, AF/A0), the balanced choice of Sec. III.
    method : {"grid", "exact"}, keyword-only
        How the areas of the designs are computed; coverage is always decided exactly per point.
    limits : (count, n, 2) array, optional, keyword-only
        Instead of a lattice: candidate limits [lower, upper] per joint (degrees), asymmetric ones
        too.

    Returns
    -------
    DesignResult

    Examples
    --------
    >>> from ftw.robot import preset
    >>> from ftw.sweep import Lattice
    >>> result = design_for_task(preset("pa10"), [[0.0, 0.5], [0.1, 0.55]],
    ...                          lattice=Lattice((10.0, 20.0), (20.0, 30.0), (20.0, 30.0)), resolution=60)
    >>> result.recommended is not None and result.verified
    True
    """
    check_arm(arm).check_tolerate()  # a 2-joint arm: no failure leaves it an area
    task = check_points(task, "task")
    if len(task) == 0:
        raise FtwInputError("task", "no task points")
    if weight is not None:
        weight = float(check_finite_array(weight, "weight"))
        if not 0 <= weight <= 1:
            raise FtwInputError("weight", f"expected a number from 0 to 1, got {weight!r}")
    failures = failure_set(arm, failures)
    if lattice is not None and limits is not None:
        raise FtwInputError("limits", "give a lattice or a list of limits, not both")
    lattice = None if lattice is None else Lattice.coerce(lattice)
    check_task_reach(arm, task)
    rule = (
        "largest min(A0/A0max, AF/A0)"
        if weight is None
        else f"largest {weight:g}·A0/A0max + {1 - weight:g}·AF/A0"
    )
    tried = len(limits) if limits is not None else None
    outside = int((~in_w0(arm, task, arm.physical)).sum())
    if outside:
        tried = (
            tried
            if tried is not None
            else len((Lattice.for_arm(arm) if lattice is None else Lattice.coerce(lattice)).designs)
        )
        reason = (
            f"{outside} of the {len(task)} task points lie outside the arm's physical workspace "
            "(W0 with physical limits only): no artificial limits can keep them in WF"
        )
        return DesignResult(None, [], 0, tried, rule, False, method, failures, reason)
    if limits is None:
        lattice = Lattice.for_arm(arm) if lattice is None else Lattice.coerce(lattice)
        counts, _ = lattice_counts(arm, task, [np.radians(a) for a in lattice.axes], failures)
        covers = counts[:, 1] == len(task)
        half = np.radians(lattice.designs)
        candidates = np.degrees(np.stack([arm.nominal - half, arm.nominal + half], axis=2))
    else:
        check_joint_count(limits, arm.n, "limits")
        candidates = check_finite_array(limits, "limits", shape=(-1, arm.n, 2))
        covers = np.array(
            [membership(arm, task, np.radians(c), failures=failures).wf.all() for c in candidates], dtype=bool
        )
    if not covers.any():
        return DesignResult(None, [], 0, len(candidates), rule, False, method, failures)
    index = np.flatnonzero(covers)
    if limits is None and method == "grid":
        # The lattice sweep shares its per-point work across designs: cheaper for all of them than
        # evaluating the covering ones one at a time.
        result = sweep(arm, lattice, method=method, resolution=resolution, failures=failures, workers=workers)
        result = dataclasses.replace(
            result, designs=result.designs[index], areas=result.areas[index], limits=result.limits[index]
        )
    else:
        result = sweep(
            arm,
            limits=candidates[index],
            method=method,
            resolution=resolution,
            failures=failures,
            workers=workers,
        )
    objectives = result.objectives
    valid = np.flatnonzero(np.isfinite(objectives).all(axis=1))
    front = valid[pareto_mask(objectives[valid])]
    if weight is None:
        score = np.min(objectives[front], axis=1)
    else:
        score = weight * objectives[front, 0] + (1 - weight) * objectives[front, 1]
    order = np.argsort(objectives[front, 0])
    chosen = []
    for k in order:
        d = front[k]
        lower, upper = result.limits[d, :, 0], result.limits[d, :, 1]
        symmetric = np.allclose(lower + upper, 2 * np.degrees(arm.nominal), atol=1e-9)
        dtheta = (upper - lower) / 2 if symmetric else None
        chosen.append(
            Design(
                dtheta,
                lower,
                upper,
                float(result.areas[d, 0]),
                float(result.areas[d, 1]),
                float(objectives[d, 0]),
                float(objectives[d, 1]),
                float(score[k]),
            )
        )
    best = max(chosen, key=lambda design: design.score)
    check = membership(arm, task, np.radians(np.stack([best.lower, best.upper], axis=1)), failures=failures)
    return DesignResult(
        best, chosen, int(covers.sum()), len(candidates), rule, bool(check.wf.all()), method, failures
    )
