"""Sweep of symmetric artificial limits over a lattice of Δθ (paper Sec. III, Figs. 2-3).

The grid sweep does the Δθ-independent work once: each grid point's Wi half-widths
(:func:`~ftw.membership.wi_half_widths`) and its W0 distance table
(:func:`~ftw.membership.w0_distance_table`; for n > 3 joints, the turn of joint 1 to the exact
boundary of what the other joints reach, :func:`_reach`) decide its membership for every design
of the lattice, so 2,160 designs cost about as much as a few designs evaluated one at a time.
Work is split into chunks of grid points, run on all cores, and journalled so that an
interrupted sweep resumes where it stopped.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import csv
import dataclasses
import itertools
import json
import math
import os
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ftw._io import OutputGuard, atomic_write, check_output_path, config_key, is_special, json_ready
from ftw._pool import worker_pool
from ftw._validation import (
    FtwInputError,
    check_arm,
    check_callback,
    check_choice,
    check_finite_array,
    check_joint_count,
    check_points,
    check_workers,
    n_joint_arm,
    read_user_text,
)
from ftw.boundary import BoundaryError, region_boundary
from ftw.boundary.loops import CircleTable
from ftw.measure import Method
from ftw.measure.grid import make_grid
from ftw.measure.result import set_keys
from ftw.membership import (
    failure_set,
    in_w0,
    load_kernel,
    membership,
    nearest_feasible,
    w0_distance_table,
    wi_half_widths,
    ws_lattice_counts,
)
from ftw.pareto import pareto_mask
from ftw.robot import Arm, Limits, rest_arm, symmetric_limits

__all__ = [
    "COLUMNS",
    "LIMIT_COLUMNS",
    "Lattice",
    "SweepResult",
    "lattice_counts",
    "read_limits",
    "read_sweep",
    "sweep",
]

LIMIT_COLUMNS = ["lower1", "lower2", "lower3", "upper1", "upper2", "upper3"]  # of a 3-joint arm
COLUMNS = ["d1", "d2", "d3", "A0", "AF", "A1", "A2", "A3", "A0max", "A0_over_A0max", "AF_over_A0", "pareto"]
_TOL = 1e-9
_KERNEL_DESIGNS = 64  # an exact sweep of this many designs loads the compiled kernel first
MAX_DESIGNS = 5_000_000  # a sweep keeps a row of areas per design: beyond this, memory runs out


def columns(joints: int, sets=()) -> list[str]:
    """The CSV columns of a sweep of an arm with ``joints`` joints (:data:`COLUMNS` for three).

    ``sets``: the area keys of the failure sets of a tolerance of two or more (``"A12"``, ...),
    after A1 ... An.
    """
    d = [f"d{j}" for j in range(1, joints + 1)]
    a = [f"A{j}" for j in range(1, joints + 1)]
    return [*d, "A0", "AF", *a, *sets, "A0max", "A0_over_A0max", "AF_over_A0", "pareto"]


def limit_columns(joints: int) -> list[str]:
    """``lower1 .. lowern, upper1 .. uppern`` (:data:`LIMIT_COLUMNS` for three joints)."""
    return [f"lower{j}" for j in range(1, joints + 1)] + [f"upper{j}" for j in range(1, joints + 1)]


class Lattice:
    """A lattice of symmetric half-widths Δθ, degrees: every combination of one value list per joint.

    ``Lattice((5.0, 10.0), (5.0,), (5.0,))`` has two designs; :meth:`from_range` gives the paper's.
    """

    def __init__(self, *axes):
        if len(axes) < 2:
            raise FtwInputError(
                "lattice", f"give one list of Δθ values per joint (at least 2), got {len(axes)}"
            )
        checked = []
        for j, axis in enumerate(axes, start=1):
            values = check_finite_array(axis, f"dtheta{j}", shape=(-1,), nonnegative=True)
            if not len(values):
                raise FtwInputError(f"dtheta{j}", "give at least one value (degrees)")
            checked.append(tuple(float(v) for v in np.unique(values)))
        self._axes = tuple(checked)

    def __repr__(self) -> str:
        return f"Lattice{self._axes!r}"

    def __eq__(self, other) -> bool:
        return isinstance(other, Lattice) and self._axes == other._axes

    def __hash__(self) -> int:
        return hash(self._axes)

    def __getattr__(self, name):
        # dtheta1, dtheta2, ...: the value list of one joint
        if name.startswith("dtheta") and name[6:].isdigit() and 1 <= int(name[6:]) <= len(self._axes):
            return self._axes[int(name[6:]) - 1]
        raise AttributeError(name)

    @property
    def joints(self) -> int:
        """Number of joints (axes)."""
        return len(self._axes)

    @property
    def values(self) -> tuple[tuple[float, ...], ...]:
        """The value list of every joint (degrees)."""
        return self._axes

    @classmethod
    def coerce(cls, value) -> Lattice:
        """A :class:`Lattice` from itself or from one sequence of Δθ values (degrees) per joint."""
        if isinstance(value, Lattice):
            return value
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
            raise FtwInputError(
                "lattice", f"expected a Lattice or one list of Δθ values (degrees) per joint, got {value!r}"
            )
        return cls(*[np.atleast_1d(np.asarray(v, dtype=object)).tolist() for v in value])

    @classmethod
    def from_range(cls, start=(5, 5, 5), stop=(90, 50, 60), step=5) -> Lattice:
        """Values start, start + step, ... up to and including stop, per joint (the paper's default).

        Examples
        --------
        >>> len(Lattice.from_range().designs)
        2160
        """
        start = check_finite_array(start, "from", shape=(-1,))
        stop = check_finite_array(stop, "to", shape=(-1,))
        for name, ends in (("from", start), ("to", stop)):
            if (ends < 0).any():
                joint = int(np.flatnonzero(ends < 0)[0])
                raise FtwInputError(
                    name, f"joint {joint + 1}'s Δθ must be >= 0 (degrees), got {ends[joint]:g}"
                )
        if len(start) != len(stop):
            raise FtwInputError("to", f"give as many values as --from ({len(start)}), got {len(stop)}")
        step = np.broadcast_to(check_finite_array(step, "step", positive=True), start.shape)
        if (stop < start).any():
            joint = int(np.flatnonzero(stop < start)[0])
            raise FtwInputError(
                "to",
                f"joint {joint + 1} ends at {stop[joint]:g}, below where --from starts it "
                f"({start[joint]:g}); each upper end must be >= the lower end",
            )
        values = []
        for a, b, s in zip(start, stop, step, strict=True):
            count = int(np.floor((b - a) / s + 1e-9)) + 1
            if count > 10_000:
                raise FtwInputError(
                    "step", f"{count} values on one axis; use a step of at least {(b - a) / 10_000:g}"
                )
            values.append(tuple(float(v) for v in np.round(a + s * np.arange(count), 9)))
        total = math.prod(len(v) for v in values)
        if total > MAX_DESIGNS:
            raise FtwInputError(
                "step",
                f"{total:,} designs (one per combination of the joints' values); at most {MAX_DESIGNS:,}: "
                "give a larger --step, or a narrower --from/--to",
            )
        return cls(*values)

    @classmethod
    def for_arm(cls, arm: Arm, start=None, stop=None, step=5) -> Lattice:
        """The default lattice of an arm: the paper's for 3 joints; 5° to 45° per joint otherwise.

        Where a joint's physical limits are nearer than 45° to θ*, its upper end is the largest
        multiple of ``step`` that fits (nearer than 5°: its one value is that room).
        ``start``/``stop`` override either end.
        """
        for name, value in (("from", start), ("to", stop)):
            if value is not None and np.ndim(value) == 1 and len(value) != arm.n:
                raise FtwInputError(name, f"give {arm.n} values, one per joint, got {len(value)}")
        if arm.n == 3 and start is None and stop is None:
            return cls.from_range(step=step)
        room = np.degrees(np.minimum(arm.nominal - arm.physical.lower, arm.physical.upper - arm.nominal))
        if start is None:  # 5°, or the whole room of a joint with less
            start = np.round(np.minimum(5.0, room), 10)
        if stop is None:
            ends = (90.0, 50.0, 60.0) if arm.n == 3 else (45.0,) * arm.n
            stop = np.maximum(np.asarray(start, dtype=float), np.minimum(ends, room))
        lattice = cls.from_range(start, stop, step)
        if lattice.joints != arm.n:
            raise FtwInputError("from", f"give {arm.n} values, one per joint, got {lattice.joints}")
        return lattice

    @property
    def axes(self) -> list[np.ndarray]:
        """The value lists as arrays (degrees)."""
        return [np.array(v, dtype=float) for v in self._axes]

    @property
    def designs(self) -> np.ndarray:
        """(count, n) array of Δθ (degrees), the last joint's varying fastest."""
        return np.array(list(itertools.product(*self._axes)), dtype=float).reshape(-1, self.joints)

    def check(self, arm: Arm) -> None:
        """Refuse a lattice of the wrong size, or whose largest Δθ leaves the physical range."""
        if self.joints != arm.n:
            raise FtwInputError(
                "lattice", f"{n_joint_arm(arm.n)} needs {arm.n} lists of Δθ, got {self.joints}"
            )
        symmetric_limits(arm, [max(v) for v in self._axes], argument="to")


@dataclasses.dataclass
class SweepResult:
    """Areas of every design of a sweep.

    Attributes
    ----------
    designs : (n, 3) array
        Δθ per design, degrees.
    areas : (n, 5) array
        A0, AF, A1, A2, A3 per design, m² (A0, AF, A1 ... An for n joints, then the area of each
        failure set of a tolerance of two or more, in the order of ``sets``).
    A0max : float
    pareto : (n,) bool array
        Pareto optimal for maximising (A0/A0max, AF/A0); see :func:`ftw.pareto.pareto_mask`.
    meta : dict
        Robot, method, resolution and lattice.
    limits : (n, 3, 2) array, optional
        Artificial limits [lower, upper] per joint, degrees; for asymmetric designs ``designs``
        holds NaN.
    sets : tuple of str
        Area keys of the failure sets (``("A12", "A13", ...)``) with a tolerance of two or more
        joints locking at once; empty otherwise.
    """

    designs: np.ndarray
    areas: np.ndarray
    A0max: float
    meta: dict
    limits: np.ndarray | None = None
    sets: tuple = ()
    pareto: np.ndarray = dataclasses.field(init=False)
    paths: list = dataclasses.field(init=False, default_factory=list, repr=False)

    def __post_init__(self):
        self.sets = tuple(self.sets)
        names = columns(self.designs.shape[1], self.sets)[self.designs.shape[1] : -4]
        if self.areas.shape[1:] != (len(names),):
            raise ValueError(
                f"areas must have {len(names)} columns ({', '.join(names)}), got {self.areas.shape}"
            )
        self.pareto = pareto_mask(self.objectives)

    @property
    def objectives(self) -> np.ndarray:
        """(n, 2) array: A0/A0max and AF/A0 (NaN, undefined, where A0 = 0: never Pareto optimal)."""
        a0, af = self.areas[:, 0], self.areas[:, 1]
        ratio = np.divide(af, a0, out=np.full_like(af, np.nan), where=a0 > 0)
        return np.stack([a0 / self.A0max if self.A0max > 0 else np.zeros_like(a0), ratio], axis=1)

    @property
    def joints(self) -> int:
        """Number of joints of the swept arm."""
        return self.designs.shape[1]

    def rows(self) -> list[dict]:
        """One dict per design with the keys of :func:`columns` (and :func:`limit_columns`)."""
        objectives = self.objectives
        n = self.joints
        names = columns(n, self.sets)[:-4]
        limit_names = limit_columns(n)
        out = []
        for k in range(len(self.designs)):
            row = dict(zip(names, map(float, [*self.designs[k], *self.areas[k]]), strict=True))
            row.update(
                {
                    "A0max": float(self.A0max),
                    "A0_over_A0max": float(objectives[k, 0]),
                    "AF_over_A0": float(objectives[k, 1]),
                    "pareto": bool(self.pareto[k]),
                }
            )
            if self.limits is not None:
                row.update(dict(zip(limit_names, map(float, self.limits[k].T.ravel()), strict=True)))
            out.append(row)
        return out

    def pareto_rows(self) -> list[dict]:
        """Rows of the Pareto-optimal designs, by increasing A0/A0max."""
        rows = [row for row in self.rows() if row["pareto"]]
        return sorted(rows, key=lambda row: (row["A0_over_A0max"], -row["AF_over_A0"]))

    def write(self, path, *, force: bool = False) -> list[Path]:
        """Write ``path`` (CSV, one row per design) and a JSON twin beside it, atomically.

        An existing file is replaced only if ftw wrote it for this same sweep configuration
        (or with ``force``); a device or FIFO is written through, with no twin.

        Returns
        -------
        list of Path
            The files written.
        """
        shown, _, twin = _sweep_files(path)
        key = self.meta.get("config_key") or config_key(self.meta)
        guard = OutputGuard(key, force=force, argument="out")
        guard.check(*([shown] if twin is None else [shown, twin]))
        rows = self.rows()
        with guard.write(shown, newline="") as file:
            writer = csv.DictWriter(
                file,
                fieldnames=columns(self.joints, self.sets)
                + (limit_columns(self.joints) if self.limits is not None else []),
            )
            writer.writeheader()
            for row in rows:
                writer.writerow(
                    {k: (repr(v) if isinstance(v, float) else str(v).lower()) for k, v in row.items()}
                )
        if twin is None:
            return [shown]
        with guard.write(twin) as file:
            json.dump(json_ready({"meta": self.meta, "designs": rows}), file, indent=1, allow_nan=False)
        return [shown, twin]


def _number(value) -> float:
    if isinstance(value, bool):  # JSON true/false: float() would take it for 1 or 0
        raise ValueError(f"expected a number, got {json.dumps(value)}")
    return float("nan") if value is None else float(value)


def _twin_meta(twin: Path) -> dict:
    """The metadata of a CSV's JSON twin; none where the twin is missing or is not one of ftw's."""
    try:
        data = json.loads(twin.read_text(encoding="utf-8")) if twin.exists() else {}
    except (OSError, ValueError):
        return {}
    meta = data.get("meta", {}) if isinstance(data, dict) else {}
    return meta if isinstance(meta, dict) else {}


def _set_columns_of(header, n: int, meta: dict) -> tuple[str, ...]:
    """The A_S columns of a sweep file, in order, checked: every set of k joints of some F, in order.

    Where the metadata names the sets (``meta["sets"]``), the columns must be exactly those.
    """
    sets = tuple(c for c in header if re.fullmatch(r"A[1-9]{2,}", c))
    expected = meta.get("sets")
    if expected is not None:
        if list(sets) != list(expected):
            raise ValueError(
                f"its set columns {', '.join(sets) or '(none)'} are not {', '.join(map(str, expected))}"
            )
        return sets
    if not sets:
        return sets
    joints = [tuple(int(c) for c in name[1:]) for name in sets]
    k, every = len(joints[0]), sorted({j for s in joints for j in s})
    if not (2 <= k <= n - 2 and every[-1] <= n and joints == list(itertools.combinations(every, k))):
        raise ValueError(
            f"its set columns {', '.join(sets)} are not every set of {k} of joints "
            f"{', '.join(map(str, every))} in order, for {n} joints"
        )
    return sets


def read_sweep(path) -> SweepResult:
    """Read a sweep written by :meth:`SweepResult.write` (its CSV, or the JSON twin).

    Parameters
    ----------
    path : str or Path
        The CSV (its JSON twin beside it, if present, supplies the metadata) or the JSON twin.

    Returns
    -------
    SweepResult

    Raises
    ------
    FtwInputError
        If the file cannot be read or is not an ftw sweep, naming the file.
    """
    path = Path(path)
    argument = str(path)
    if path.is_dir():
        raise FtwInputError(argument, "is a folder; give a sweep file (CSV or JSON)", path=True)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FtwInputError(
            argument, "no such sweep file (give the CSV or JSON path ftw sweep wrote)", path=True
        ) from None
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) and error.strerror else error.__class__.__name__
        raise FtwInputError(argument, f"cannot read sweep file ({reason})", path=True) from None
    meta = {}
    try:
        if path.suffix == ".json":
            data = json.loads(text)
            if not isinstance(data, dict):
                raise ValueError("expected an object with designs and meta")
            rows, meta = data["designs"], data.get("meta", {})
            if not isinstance(meta, dict):
                raise ValueError("meta must be an object")
            if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
                raise ValueError("designs must be a list of objects")
            header = list(rows[0]) if rows else []
        else:
            reader = csv.DictReader(text.splitlines())
            rows, header = list(reader), list(reader.fieldnames or [])
            twice = sorted({c for c in header if header.count(c) > 1})
            if twice:
                raise ValueError(f"column {twice[0]} appears more than once")
            meta = _twin_meta(path.with_suffix(".json"))
        if not rows:
            raise ValueError("no designs")
        n = 0
        while f"d{n + 1}" in rows[0]:
            n += 1
        missing = [c for c in columns(max(n, 3))[: 2 * max(n, 3) + 3] if c not in rows[0]]
        if missing:
            raise ValueError(f"missing column(s) {', '.join(missing)}")
        designs = np.array([[_number(r[f"d{j}"]) for j in range(1, n + 1)] for r in rows])
        sets = _set_columns_of(header, n, meta)
        areas = np.array(
            [[_number(r[c]) for c in ["A0", "AF", *[f"A{j}" for j in range(1, n + 1)], *sets]] for r in rows]
        )
        a0max = float(rows[0]["A0max"])
        limits = None
        if all(c in rows[0] for c in limit_columns(n)):
            flat = np.array([[_number(r[c]) for c in limit_columns(n)] for r in rows])
            limits = np.stack([flat[:, :n], flat[:, n:]], axis=2)
        flags = {str(r.get("pareto", "false")).lower() for r in rows}
        if not flags <= {"true", "false"}:
            raise ValueError(f"pareto must be true or false, got {sorted(flags - {'true', 'false'})[0]!r}")
    except KeyError as error:
        raise FtwInputError(
            argument, f"not an ftw sweep file (a design has no {error.args[0]})", path=True
        ) from None
    except (ValueError, TypeError, AttributeError) as error:
        raise FtwInputError(argument, f"not an ftw sweep file ({error})", path=True) from None
    # NaN areas mark designs an exact sweep could not resolve; anything else must be finite.
    described = np.isfinite(designs).all() if limits is None else np.isfinite(limits).all()
    if not (described and np.isfinite(a0max) and not np.isinf(areas).any()):
        raise FtwInputError(argument, "not an ftw sweep file (non-finite values)", path=True)
    known = areas[np.isfinite(areas)]
    tolerance = 1e-9 * max(1.0, a0max)
    a0, af = areas[:, 0], areas[:, 1]
    if (
        not 0 < a0max < 1e13
        or (known < 0).any()
        or (a0 > a0max + tolerance).any()
        or (af > a0 + tolerance).any()
    ):
        raise FtwInputError(
            argument,
            "not an ftw sweep file (areas must satisfy 0 <= AF <= A0 <= A0max, with A0max > 0)",
            path=True,
        )
    after = areas[:, 2:]  # each W_i and W_S lies in W0max; WF lies in each W_S (all of F)
    with np.errstate(invalid="ignore"):
        if (after > a0max + tolerance).any() or (areas[:, 2 + n :] < af[:, None] - tolerance).any():
            raise FtwInputError(
                argument,
                "not an ftw sweep file (areas must satisfy AF <= A_S and A_i, A_S <= A0max)",
                path=True,
            )
    return SweepResult(designs, areas, a0max, meta, limits, sets)


def lattice_counts(arm: Arm, points, axes_radians, failures):
    """Counts of member cells of W0, WF, W1 ... Wn for every design, and of W0max, over ``points``.

    With a tolerance of two or more, each design's row also counts the members of every W_S of
    the tolerance (in the order of :func:`~ftw.measure.result.set_keys`).

    Each point is in W0 for Δθ1 from its distance-table entry up, and in Wi for Δθi up to its
    half-width, so per point and (Δθ2 ... Δθn) the designs it belongs to are a run of Δθ1 values:
    counting runs with a difference array costs O(points x (Δθ2 ... Δθn) combinations) instead of
    a boolean per point and design.
    """
    check_arm(arm)
    failures = failure_set(arm, failures)
    points = check_points(points)
    n = arm.n
    if len(axes_radians) != n:
        raise FtwInputError("axes_radians", f"give one axis per joint ({n}), got {len(axes_radians)}")
    axes_radians = [np.asarray(axis, dtype=float) for axis in axes_radians]
    if any(len(axis) == 0 or (np.diff(axis) <= 0).any() for axis in axes_radians):
        # the run counting (and the W0 table's blocks) read an index as an order of values
        raise FtwInputError("axes_radians", "each axis must hold increasing values (as Lattice makes them)")
    sizes = [len(axis) for axis in axes_radians]
    n1, rest = sizes[0], sizes[1:]
    first = _w0_first(arm, points, axes_radians)  # (N, K2, ..., Kn)
    half = wi_half_widths(arm, points)
    # W0 for design index i >= first; Wi for index < last (v[i] <= half + tol).
    last = [np.searchsorted(axis, half[j] + _TOL, side="right") for j, axis in enumerate(axes_radians)]
    inner = int(np.prod(rest))
    combos = np.arange(inner).reshape(rest)[None]
    size = (n1 + 1) * inner

    def runs(start, stop, valid):
        """Count, per design, the points whose run [start, stop) of Δθ1 indices covers it."""
        starts = np.bincount((start * inner + combos)[valid], minlength=size)
        stops = np.bincount((stop * inner + combos)[valid], minlength=size)
        return np.cumsum((starts - stops).reshape(n1 + 1, *rest), axis=0)[:n1]

    expand = (slice(None),) + (None,) * (n - 1)
    everything = np.broadcast_to(n1, first.shape)
    w0 = runs(first, everything, first < n1)
    sets = []
    if arm.tolerate > 1:
        stop, valid, sets = _set_constraints(arm, points, axes_radians, failures, first)
    else:
        stop = np.minimum(last[0][expand], n1) if 1 in failures else everything
        stop = np.broadcast_to(stop, first.shape)
        valid = first < stop
        for j in range(2, n + 1):
            if j in failures:
                index = [None] * n
                index[j - 1] = slice(None)
                valid = valid & (np.arange(sizes[j - 1])[tuple(index)] < last[j - 1][expand])
    wf = runs(first, stop, valid)
    counts = np.empty((*sizes, n + 2 + len(sets)), dtype=np.int64)
    counts[..., 0] = w0
    counts[..., 1] = wf
    for j, axis in enumerate(axes_radians):
        inside = _members_by_index(last[j], len(axis))  # points in Wi at index k: last > k
        shape = [1] * n
        shape[j] = len(axis)
        counts[..., 2 + j] = np.broadcast_to(inside.reshape(shape), sizes)
    for k, inside in enumerate(sets):
        counts[..., n + 2 + k] = np.broadcast_to(inside, sizes)
    full = int(in_w0(arm, points, arm.physical).sum())
    return counts.reshape(-1, counts.shape[-1]), full


def _members_by_index(values, size: int) -> np.ndarray:
    """(size, ...) how many of the N points have a value above each index 0 .. size - 1.

    ``values``: (N, ...) integers from 0 to ``size``, the trailing axes counted apart (the
    combinations of other joints' Δθ); a histogram per column, not a points x designs array.
    """
    flat = values.reshape(len(values), -1)
    combos = flat.shape[1]
    cells = np.minimum(flat, size) + (size + 1) * np.arange(combos)[None, :]
    histogram = np.bincount(cells.ravel(), minlength=combos * (size + 1)).reshape(combos, size + 1)
    return (len(values) - np.cumsum(histogram, axis=1)[:, :size]).T.reshape(size, *values.shape[1:])


def _set_constraints(arm: Arm, points, axes_radians, failures, first):
    """With a tolerance k >= 2: per point and (Δθ2 ... Δθn) the end of the run of Δθ1 indices in WF.

    For each failure set S, :func:`~ftw.membership.ws_lattice_counts` gives how many Δθ of S's
    first joint keep the point in W_S per combination of its other joints' Δθ; S then bounds the
    run (S holds joint 1) or removes combinations (it does not).  Returns (stop, valid) as the
    single-failure case does, and for each S the number of points in W_S per design (an array
    that broadcasts to the lattice's shape).
    """
    n, sizes = arm.n, [len(axis) for axis in axes_radians]
    stop = np.full(first.shape, sizes[0])
    valid = np.ones(first.shape, dtype=bool)
    members = []
    for joints in arm.failure_sets(failures):
        lead, rest = joints[0] - 1, [j - 1 for j in joints[1:]]
        count = ws_lattice_counts(arm, points, joints, axes_radians[lead], [axes_radians[r] for r in rest])
        inside = _members_by_index(count, sizes[lead])  # in W_S at lead index i: count > i
        shape = [1] * n
        for axis, joint in zip(range(inside.ndim), [lead, *rest], strict=True):
            shape[joint] = inside.shape[axis]
        members.append(inside.reshape(shape))
        shape = [len(points)] + [sizes[t] if t in rest else 1 for t in range(1, n)]
        count = count.reshape(shape)
        if lead == 0:
            stop = np.minimum(stop, count)
        else:
            index = [1] * n
            index[lead] = sizes[lead]
            valid &= np.arange(sizes[lead]).reshape(index) < count
    valid &= first < stop
    return np.broadcast_to(stop, first.shape), valid, members


def _w0_first(arm: Arm, points, axes_radians) -> np.ndarray:
    """(N, K2, ..., Kn): the first index of Δθ1 at which each point is in W0 (K1: never).

    The index is that of the least Δθ1 >= the distance joint 1 must reach (the 3R table, or
    :func:`_reach` for n > 3), less a tolerance of 1e-9 rad.  For n > 3
    not every entry is computed: a larger box of the other joints only adds feasible angles of
    joint 1, so an entry is non-increasing in each index.  Where a point's entries at the two
    opposite corners of a block of combinations are equal, every entry of the block is that
    index; other points are tested on the block's halves, down to single entries.  Comparing
    indices rather than distances leaves a block undivided wherever Δθ1's lattice cannot tell
    the difference.
    """
    v1, *rest = axes_radians
    if arm.n == 3:
        table = w0_distance_table(arm, points, rest[0], rest[1], dtheta1_max=float(v1.max()))
        return np.searchsorted(v1, table - _TOL, side="left")
    centre = arm.nominal
    window = np.array([centre[0] - float(v1.max()), centre[0] + float(v1.max())])
    first = np.full((len(points), *[len(v) for v in rest]), -1, dtype=np.int64)

    def entry(index, rows):
        """Fill (and return) first[rows, *index], computing only the entries not yet known."""
        column = (slice(None), *index)
        missing = rows[first[column][rows] < 0]
        if len(missing):
            box = np.concatenate([window[None], _rest_box(arm, rest, index)])
            reach, edge = _reach(arm, points[missing], box, window)
            found = np.searchsorted(v1, reach - _TOL, side="left")
            _settle_ties(arm, points[missing], box, v1, np.where(reach > 0, reach, edge), found)
            first[(missing, *index)] = found
        return first[column][rows]

    def block(low, high, rows):
        at_low, at_high = entry(low, rows), entry(high, rows)
        same = at_low == at_high
        span = tuple(slice(a, b + 1) for a, b in zip(low, high, strict=True))
        first[(rows[same], *span)] = at_low[same].reshape(-1, *[1] * len(low))
        rows = rows[~same]
        widths = [b - a for a, b in zip(low, high, strict=True)]
        if not len(rows) or max(widths) == 0:
            return
        axis = int(np.argmax(widths))
        middle = (low[axis] + high[axis]) // 2
        block(low, (*high[:axis], middle, *high[axis + 1 :]), rows)
        block((*low[:axis], middle + 1, *low[axis + 1 :]), high, rows)

    block(tuple(0 for _ in rest), tuple(len(v) - 1 for v in rest), np.arange(len(points)))
    return first


def _settle_ties(arm: Arm, points, box, v1, reach, found) -> None:
    """Where a point's reach is a lattice value of Δθ1 (within 1e-9 rad), decide as ftw area does.

    (For a point reached at θ1* itself, ``reach`` is its circle's turn to the rest's boundary: a
    tie with Δθ1 = 0 only where the point is on that boundary.)

    Such a point lies on W0's boundary for that design (a grid cell centre on a vertex or arc of
    equal-link arms at round half-widths); its membership is what :func:`~ftw.membership.in_w0`
    says for the design, so that a sweep counts the cells a design's own grid areas count.
    ``found`` (the index of the first Δθ1 reaching the point) is moved on by one where it does not.
    """
    at = np.minimum(found, len(v1) - 1)
    tie = np.flatnonzero((found < len(v1)) & (np.abs(v1[at] - reach) <= _TOL))
    centre = arm.nominal[0]
    for k in np.unique(found[tie]):
        rows = tie[found[tie] == k]
        design = box.copy()
        design[0] = [centre - v1[k], centre + v1[k]]
        found[rows[~in_w0(arm, points[rows], design)]] += 1


def _reach(arm: Arm, points, box, window) -> tuple[np.ndarray, np.ndarray]:
    """How far joint 1 must turn from θ1* for the other joints, in ``box[1:]``, to reach each point.

    Returns (turn, edge), each (N,): edge is the turn of the point's circle to the rest's
    boundary (0 where the projection answered), which tells a point on it from one inside.

    With θ1 = φ the rest of the arm must reach x' = e^{-iφ} x - l1 (in link 1's frame): x' runs
    round the circle of radius |x| about -l1 as φ turns, and the answer is 0 where x' at θ1* is
    in the rest's W0 for ``box[1:]``, else the turn to the first crossing of that circle with the
    region's exact boundary (inf if none).  The region is the same for every point, so its
    boundary is found once per box (and kept); where it does not resolve, or a joint of the rest
    is held (a box of zero width), :func:`~ftw.membership.nearest_feasible` answers instead.
    """
    rest = _rest_region(arm, box[1:])
    if rest is None:
        reach = nearest_feasible(arm, points, 0, box, window=window, centre=float(arm.nominal[0]))
        return reach, np.zeros(len(reach))
    sub, boundary = rest
    z = points[:, 0] + 1j * points[:, 1]
    radius = np.abs(z)
    psi = np.angle(z) - arm.nominal[0]
    gap, inside = boundary.circle_gaps(complex(-arm.links[0]), radius, psi)
    alone = inside == -1  # a circle that never meets the boundary is all inside or all outside
    if alone.any():
        at = radius[alone] * np.exp(1j * psi[alone]) - arm.links[0]
        inside[alone] = in_w0(sub, np.stack([at.real, at.imag], axis=1), box[1:])
    out = np.where(inside > 0, 0.0, gap)
    unsure = inside == -2  # through a vertex, nearly tangent, along an arc, or at the base
    if unsure.any():
        out[unsure] = nearest_feasible(
            arm, points[unsure], 0, box, window=window, centre=float(arm.nominal[0])
        )
        gap[unsure] = 0.0
    return out, gap


def _rest_box(arm: Arm, rest, index) -> np.ndarray:
    """(n - 1, 2) limits of joints 2 ... n at lattice index ``index`` of their axes ``rest``."""
    half = np.array([axis[k] for axis, k in zip(rest, index, strict=True)])
    return np.stack([arm.nominal[1:] - half, arm.nominal[1:] + half], axis=1)


def _rest_boxes(arm: Arm, axes_radians) -> np.ndarray:
    """(combinations, n - 1, 2): the box of joints 2 ... n of every (Δθ2 ... Δθn), in lattice order."""
    rest = axes_radians[1:]
    combos = itertools.product(*(range(len(v)) for v in rest))
    return np.array([_rest_box(arm, rest, index) for index in combos]).reshape(-1, arm.n - 1, 2)


def _rest_blocks(arm: Arm, axes_radians) -> list[np.ndarray]:
    """The rest's boxes in the blocks a sweep finds (and journals) their boundaries in.

    Fixed by the lattice alone (never by the number of workers), so that a resumed sweep reads
    each journalled block as the same boxes.
    """
    boxes = _rest_boxes(arm, axes_radians)
    return np.array_split(boxes, max(1, -(-len(boxes) // _REST_BLOCK)))


def _rest_tables(arm: Arm, boxes) -> dict:
    """A task: the rest's W0 boundary for each box, packed as arrays for the journal.

    ``arcs[k]`` is box k's number of arcs (-1: no boundary, the projection answers), and the six
    arrays of :class:`~ftw.boundary.loops.CircleTable` hold the arcs box after box.
    """
    found = [_rest_region(arm, box) for box in boxes]
    tables = [entry[1] for entry in found if entry is not None]
    packed = {"arcs": np.array([-1 if entry is None else len(entry[1].radius) for entry in found])}
    for name in _TABLE_FIELDS:
        parts = [getattr(table, name) for table in tables]
        packed[name] = np.concatenate(parts) if parts else np.zeros(0)
    return packed


class _Primed:
    """The rest's boundaries a running sweep found for its whole lattice, kept as packed blocks.

    Each box's :class:`~ftw.boundary.loops.CircleTable` is made on lookup from views of its
    block's arrays, so a lattice's tens of thousands of boundaries cost their arrays' bytes, not
    a Python object each (and forked workers share the arrays).
    """

    def __init__(self):
        self.clear()

    def clear(self) -> None:
        self.arm, self.sub, self.index, self.blocks = None, None, {}, []

    def __bool__(self) -> bool:
        return bool(self.index)

    def add(self, arm: Arm, boxes, packed) -> None:
        """A block :func:`_rest_tables` packed; ValueError if its arrays do not fit its boxes."""
        arcs = np.asarray(packed["arcs"]).astype(np.int64)
        counts = np.maximum(arcs, 0)
        sizes = {np.shape(packed[name]) for name in _TABLE_FIELDS}
        if len(arcs) != len(boxes) or sizes != {(int(counts.sum()),)}:
            raise ValueError("a journalled block of other boxes, or damaged")
        if self.arm != _arm_key(arm):
            self.clear()
            self.arm, self.sub = _arm_key(arm), rest_arm(arm)
        block = len(self.blocks)
        self.blocks.append({name: np.asarray(packed[name]) for name in _TABLE_FIELDS})
        for box, start, count in zip(boxes, np.cumsum(counts) - counts, arcs, strict=True):
            self.index[box.tobytes()] = (block, int(start), int(count))

    def get(self, arm: Arm, box):
        """(rest arm, CircleTable) or None (no boundary) for a box it holds, else _MISSING."""
        found = self.index.get(box.tobytes()) if self.arm == _arm_key(arm) else None
        if found is None:
            return _MISSING
        block, start, count = found
        if count < 0:
            return None
        arrays = self.blocks[block]
        return self.sub, CircleTable(*(arrays[name][start : start + count] for name in _TABLE_FIELDS))


def _arm_key(arm: Arm) -> tuple:
    return tuple(tuple(map(float, v)) for v in (arm.links, arm.lower, arm.upper, arm.nominal))


def _rest_key(arm: Arm, box) -> tuple:
    return (*_arm_key(arm), box.tobytes())


def _rest_region(arm: Arm, box):
    """(arm of joints 2 ... n, :class:`~ftw.boundary.loops.CircleTable` of its W0 for ``box``), or None.

    Kept per process: those a sweep found first (:data:`_PRIMED`, held while it runs), and up to
    :data:`_KEEP_REST_REGIONS` others.
    """
    if (box[:, 1] - box[:, 0] <= 0).any():
        return None
    found = _PRIMED.get(arm, box)
    if found is not _MISSING:
        return found
    key = _rest_key(arm, box)
    found = _REST_REGIONS.get(key, _MISSING)
    if found is _MISSING:
        sub = rest_arm(arm)
        try:
            boundary = region_boundary(sub, box, "W0")
        except BoundaryError:
            found = None
        else:  # only the arcs' circles and ends are used: not the candidates they came from
            found = (sub, boundary.circles)
        if len(_REST_REGIONS) >= _KEEP_REST_REGIONS:
            _REST_REGIONS.clear()
        _REST_REGIONS[key] = found
    return found


_TABLE_FIELDS = tuple(field.name for field in dataclasses.fields(CircleTable))
_REST_REGIONS: dict = {}
_KEEP_REST_REGIONS = 20_000  # about 2 kB each
_PRIMED = _Primed()  # the rest's boundaries a running sweep found for its whole lattice
_REST_BLOCK = 64  # boundaries a journalled task finds
_MISSING = object()
_JOURNAL_MARK = "ftw-journal.json"
_NOT_OURS = object()  # a journal stamp that ftw did not write
_PART = r"(chunk|rest)-\d{5}\.npz"  # a finished part of a sweep: a grid chunk, a block of boundaries
_PART_FILE = re.compile(_PART)
_JOURNAL_FILE = re.compile(
    rf"({_PART}|lock|ftw-journal\.json"  # the journal's own files
    rf"|\.({_PART}|ftw-journal\.json)\.[^/]*\.tmp)$"  # and atomic_write's leftovers
)


class _Journal:
    """Finished chunks of a sweep, kept on disk so that an interrupted sweep can resume.

    The folder holds ``ftw-journal.json`` (the configuration it belongs to), ``chunk-NNNNN.npz``
    files (each stamped with that configuration too) and ``lock``, which the sweep that owns
    the folder holds with ``flock`` while it runs: a second process with the same output is
    refused.  Only ftw's own files are ever deleted: a folder holding anything else, or
    journal-named files without ftw's stamp, is refused rather than touched.
    """

    _LOCK_TEXT = "ftw sweep lock\n"

    def __init__(self, folder, key: str, meta: dict, *, force: bool = False, argument: str = "out"):
        self.folder = Path(folder) if folder is not None else None
        self.key = key
        self._lock = None
        self._saved = 0
        self.argument = argument
        if self.folder is None:
            return
        shown = str(self.folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise FtwInputError(argument, f"{shown} exists and is not an ftw journal folder; move it away")
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            names = os.listdir(self.folder)
        except OSError as error:
            raise FtwInputError(argument, f"cannot use {shown} ({error.strerror})") from None
        stamp = self.folder / _JOURNAL_MARK
        found = self._stamp(stamp)
        foreign = sorted(name for name in names if not _JOURNAL_FILE.fullmatch(name))
        if found == _NOT_OURS:
            foreign.append(_JOURNAL_MARK)
        if found in (None, _NOT_OURS):
            # No ftw stamp: only an empty folder or ftw's own lock file may be taken over.
            foreign += [name for name in names if _JOURNAL_FILE.fullmatch(name) and not self._ours(name)]
        if foreign:
            raise FtwInputError(
                argument,
                f"{shown} holds files ftw did not write ({', '.join(sorted(set(foreign))[:3])}); move "
                "them away (ftw only deletes its own journal files)",
            )
        self._lock = self._acquire(argument)
        found = self._stamp(stamp)  # again, now that the folder is ours
        if found not in (None, key):
            if not force:
                self.close()
                raise FtwInputError(
                    argument,
                    f"{shown} holds an interrupted sweep with other settings (or of an earlier version "
                    "of ftw); rerun that sweep to finish it, or use --force to discard it",
                )
            self._clear()
        if found != key:
            with atomic_write(stamp, argument=argument) as file:
                json.dump({"written_by": "ftw", "key": key, "meta": meta}, file)

    @staticmethod
    def _stamp(path):
        """The key in an ftw journal stamp; None if there is no stamp; raises if it is not ftw's."""
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError, UnicodeDecodeError):
            return _NOT_OURS
        if not isinstance(data, dict) or data.get("written_by") != "ftw":
            return _NOT_OURS
        return data.get("key")

    def _ours(self, name: str) -> bool:
        if name != "lock":
            return False
        try:
            return (self.folder / name).read_text(encoding="utf-8") in ("", self._LOCK_TEXT)
        except (OSError, UnicodeDecodeError):
            return False

    def _acquire(self, argument):
        try:
            import fcntl
        except ImportError:  # pragma: no cover
            return None
        path = self.folder / "lock"
        for _ in range(5):
            try:
                handle = open(path, "a+", encoding="utf-8")  # noqa: SIM115 - held until close()
            except OSError as error:
                raise FtwInputError(argument, f"cannot lock {path} ({error.strerror})") from None
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                raise FtwInputError(
                    argument,
                    f"another ftw process is writing this output ({self.folder} is locked); wait for "
                    "it to finish or choose another --out",
                ) from None
            try:
                same = os.fstat(handle.fileno()).st_ino == os.stat(path).st_ino
            except OSError:
                same = False
            if same:  # not a lock file another process has just removed
                if os.fstat(handle.fileno()).st_size == 0:
                    handle.write(self._LOCK_TEXT)
                    handle.flush()
                return handle
            handle.close()
        raise FtwInputError(argument, f"cannot lock {path}: it keeps being replaced")

    def _clear(self) -> None:
        for path in self.folder.iterdir():
            if path.name != "lock" and _JOURNAL_FILE.fullmatch(path.name):
                path.unlink(missing_ok=True)

    def load(self, chunk: int, kind: str = "chunk"):
        """A finished part: (counts, full) of a grid chunk, or the arrays of a ``"rest"`` block."""
        if self.folder is None:
            return None
        path = self.folder / f"{kind}-{chunk:05d}.npz"
        if not path.exists():
            return None
        try:
            with np.load(path) as data:
                if str(data["key"]) != self.key:
                    return None
                if kind != "chunk":
                    return {name: data[name] for name in data.files if name != "key"}
                full = data["full"]
                return data["counts"], int(full) if full.dtype.kind in "iu" else float(full)
        except Exception:  # noqa: BLE001 - a damaged chunk is simply computed again
            return None

    def save(self, chunk: int, result, kind: str = "chunk") -> None:
        if self.folder is None:
            return
        arrays = {"counts": result[0], "full": result[1]} if kind == "chunk" else result
        with atomic_write(self.folder / f"{kind}-{chunk:05d}.npz", "wb", argument=self.argument) as file:
            np.savez(file, key=self.key, **arrays)
        self._saved += 1

    def has_all(self, chunks: int) -> bool:
        """Whether grid chunks 0 ... chunks - 1 are all journalled (as files: read when loaded)."""
        if self.folder is None:
            return False
        return all((self.folder / f"chunk-{k:05d}.npz").exists() for k in range(chunks))

    def kept(self) -> int:
        """How many finished parts (grid chunks, blocks of boundaries) the folder holds."""
        if self.folder is None:
            return 0
        try:
            return sum(1 for p in self.folder.iterdir() if _PART_FILE.fullmatch(p.name))
        except OSError:
            return 0

    def close(self, *, failed: bool = False) -> None:
        """Let go of the lock (the journal stays for a later run to resume)."""
        if failed and self.folder is not None and self._lock is not None:
            if not self.kept():
                self.remove()  # nothing finished: leave no empty journal behind
                return
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def remove(self) -> None:
        """Delete the journal's own files and, if then empty, its folder."""
        if self.folder is None:
            return
        with contextlib.suppress(OSError):
            self._clear()
            (self.folder / "lock").unlink()
        if self._lock is not None:
            self._lock.close()
            self._lock = None
        with contextlib.suppress(OSError):
            self.folder.rmdir()


def sweep(
    arm: Arm,
    lattice: Lattice | None = None,
    *,
    method: str = "grid",
    resolution: int = 200,
    workers: int | None = None,
    journal=None,
    progress: Callable[[int, int], None] | None = None,
    failures=None,
    scheduler: str | None = None,
    limits=None,
    out=None,
    force: bool = False,
) -> SweepResult:
    """Areas of every design of a lattice of symmetric limits (paper Sec. III), or of a list of limits.

    Parameters
    ----------
    arm : Arm
    lattice : Lattice or three sequences of Δθ values (degrees), optional
        Default: the paper's [5, 5, 5] to [90, 50, 60] degrees in steps of 5 (2,160 designs).
        ``[[5, 10], [5], [5]]`` is the lattice of those values.
    method : {"grid", "exact"}, keyword-only
    resolution : int, keyword-only
        Grid cells a side (grid method).
    workers : int, optional, keyword-only
        Processes to use; default every core, never more than there are pieces of work.
    journal : path, optional, keyword-only
        Folder where finished work is kept; a sweep given the same folder and settings
        resumes from it.  Removed when the sweep completes.  Default ``OUT.partial`` when ``out``
        is given.
    progress : callable(done, total), optional, keyword-only
    failures : sequence of int, optional, keyword-only
        Failure index set F (1-based), default ``arm.failures``.
    limits : sequence of Limits, or (n, 3, 2) array in DEGREES, optional, keyword-only
        Instead of a lattice: any artificial limits [lower, upper] per joint (asymmetric ones
        too), as :class:`~ftw.robot.Limits` objects or in degrees like a ``--limits`` CSV.  Each
        design is then evaluated on its own.
    scheduler : str, optional, keyword-only
        Address of a ``dask.distributed`` scheduler ("tcp://host:8786"): the work is sent there
        instead of to local processes.  The results are the same to the last digit.
    out : path, optional, keyword-only
        Also write the result there (CSV) with a JSON twin beside it, as :meth:`SweepResult.write`
        does, while holding the journal's lock: two processes never write the same output.
    force : bool, keyword-only
        Replace output files (and a journal of other settings) that ftw did not write for this
        configuration.

    Returns
    -------
    SweepResult
    """
    check_arm(arm).check_tolerate()  # a 2-joint arm: no failure leaves it an area, as ftw area says
    method = check_choice(method, Method, "method")
    failures = failure_set(arm, failures)
    check_callback(progress, "progress", "a function of (done, total)")
    if workers is not None:
        workers = check_workers(workers)
    if isinstance(scheduler, str) and not scheduler.strip():
        raise FtwInputError("scheduler", "expected an address such as tcp://127.0.0.1:8786")
    meta, lattice, designs, limits_rad, grid = _configuration(
        arm, lattice, limits, method, resolution, failures
    )
    limits_deg = np.round(np.degrees(limits_rad), 10)
    key = meta["config_key"]
    targets = _Outputs(out, key, force) if out is not None else None
    if journal is None and targets is not None:
        journal = targets.journal
    book = _Journal(journal, key, meta, force=force, argument="out" if out is not None else "journal")
    try:
        if method == "exact":
            from ftw.measure.exact import exact_a0max

            # Journalled in chunks of 24 designs (milliseconds each for 3R); one a chunk when
            # several joints lock together (seconds each), so Ctrl-C keeps every finished design.
            size = meta.get("designs_per_chunk", 24)
            chunks = np.array_split(np.arange(len(designs)), max(1, -(-len(designs) // size)))
            tasks = [(_exact_chunk, (arm, limits_rad[c], failures)) for c in chunks]
            if len(designs) >= _KERNEL_DESIGNS:
                load_kernel(arm)  # before the workers fork: each shares it instead of loading its own
            results = _run(tasks, workers, book, progress, scheduler)
            areas = np.concatenate([r[0] for r in results])
            unresolved = np.flatnonzero(np.isnan(areas).any(axis=1))
            meta["unresolved"] = [limits_deg[k].tolist() for k in unresolved]
            result = SweepResult(designs, areas, exact_a0max(arm), meta, limits_deg, meta.get("sets", ()))
        else:
            chunks = np.array_split(np.arange(len(grid.points)), meta["chunks"])
            if limits is None:
                axes = [np.radians(axis) for axis in lattice.axes]
                tasks = [(lattice_counts, (arm, grid.points[c], axes, failures)) for c in chunks]
                if arm.n > 3 and scheduler is None:
                    progress = _prime_rest_regions(arm, axes, workers, book, progress, len(tasks))
            else:
                tasks = [(_grid_limits_chunk, (arm, grid.points[c], limits_rad, failures)) for c in chunks]
            results = _run(tasks, workers, book, progress, scheduler)
            counts = sum(r[0] for r in results)
            full = sum(r[1] for r in results)
            result = SweepResult(
                designs,
                counts * grid.cell_area,
                full * grid.cell_area,
                meta,
                limits_deg,
                meta.get("sets", ()),
            )
        if targets is not None:
            result.paths = targets.write(result)
        book.remove()
        return result
    except BaseException as error:
        with contextlib.suppress(AttributeError, TypeError):  # for the message: what a rerun resumes
            # What a rerun resumes; -1 without a journal (an output that is a device or a stream).
            error.ftw_kept = book.kept() if book.folder is not None else -1
        book.close(failed=True)
        raise
    finally:
        _PRIMED.clear()
        book.close()


def _configuration(arm, lattice, limits, method, resolution, failures):
    """The sweep's metadata (with its configuration key), designs, limits (radians) and grid."""
    meta = {"robot": arm.to_dict(), "method": method, "failures": list(failures)}
    if limits is not None:
        if lattice is not None:
            raise FtwInputError("limits", "give a lattice or a list of limits, not both")
        limits_rad = _limits_radians(arm, limits)
        dtheta = np.round(np.degrees(arm.nominal - limits_rad[:, :, 0]), 10) + 0.0  # as the limits columns
        symmetric = np.isclose(limits_rad[:, :, 0] + limits_rad[:, :, 1], 2 * arm.nominal, atol=1e-12, rtol=0)
        designs = np.where(symmetric.all(axis=1)[:, None], dtheta, np.nan)
        meta["limits"] = np.degrees(limits_rad).tolist()
    else:
        lattice = Lattice.for_arm(arm) if lattice is None else Lattice.coerce(lattice)
        lattice.check(arm)
        designs = lattice.designs
        half = np.radians(designs)
        limits_rad = np.stack([arm.nominal - half, arm.nominal + half], axis=2)
        meta["lattice"] = [list(v) for v in lattice.values]
    grid = None
    if method == "grid":
        grid = make_grid(arm, resolution)
        meta["resolution"] = grid.resolution
        meta["cell"] = grid.cell
        # How the grid is cut into journalled chunks: fixed by the grid alone (never by the
        # number of workers), so that a resumed sweep reads each chunk as the same points.
        meta["chunks"] = max(8, -(-len(grid.points) // 8192))
    if arm.tolerate > 1:
        meta["sets"] = set_keys(arm, failures)  # one more column per failure set
        if method == "exact":
            meta["designs_per_chunk"] = 1
    meta["config_key"] = config_key(meta)
    return meta, lattice, designs, limits_rad, grid


def sweep_key(arm: Arm, lattice=None, *, limits=None, method="grid", resolution=200, failures=None) -> str:
    """The configuration key a :func:`sweep` with these settings stamps on its journal and output."""
    failures = failure_set(arm, failures)
    return _configuration(arm, lattice, limits, check_choice(method, Method, "method"), resolution, failures)[
        0
    ]["config_key"]


def _limits_radians(arm: Arm, limits) -> np.ndarray:
    """(count, n, 2) radians from a sequence of Limits or a (count, n, 2) array in degrees."""
    if isinstance(limits, Limits):
        limits = [limits]
    if isinstance(limits, (list, tuple)) and limits and all(isinstance(x, Limits) for x in limits):
        return np.array([x.array for x in limits])
    check_joint_count(limits, arm.n, "limits")
    given = check_finite_array(limits, "limits", shape=(-1, arm.n, 2))
    if not len(given):
        raise FtwInputError("limits", "no designs")
    return np.array([Limits.from_degrees(arm, row[:, 0], row[:, 1]).array for row in given])


def _sweep_files(out):
    """(path as given, real path, JSON twin or None for a device or FIFO) of a sweep's output."""
    shown = Path(out)
    real = check_output_path(shown, "out")
    twin = None if is_special(real) else shown.with_suffix(".json")
    if twin is not None and Path(os.path.realpath(twin)) == real:
        raise FtwInputError(
            "out", f"{out} would be both the CSV and its JSON twin; give a name ending in .csv"
        )
    return shown, real, twin


class _Outputs:
    """A sweep's CSV and its JSON twin: checked before the work, written after it."""

    def __init__(self, out, key: str, force: bool):
        self.shown, real, self.twin = _sweep_files(out)
        self.guard = OutputGuard(key, force=force, argument="out")
        self.guard.check(*self.paths)
        # Beside the real file: two names for one output (a symlink) share one journal and lock.
        self.journal = None if self.twin is None else real.with_name(real.name + ".partial")

    @property
    def paths(self) -> list[Path]:
        return [self.shown] + ([] if self.twin is None else [self.twin])

    def write(self, result: SweepResult) -> list[Path]:
        return result.write(self.shown, force=self.guard.force)


def _grid_limits_chunk(arm: Arm, points, limits_rad, failures):
    """Member cells of W0, WF, W1 ... Wn (and each W_S) per design of a list of limits, and of W0max."""
    sets = arm.failure_sets(failures) if arm.tolerate > 1 else []
    counts = np.empty((len(limits_rad), arm.n + 2 + len(sets)), dtype=np.int64)
    for k, limits in enumerate(limits_rad):
        member = membership(arm, points, limits, failures=failures)
        counts[k] = [
            member.w0.sum(),
            member.wf.sum(),
            *member.wi.sum(axis=1),
            *[member.ws[j].sum() for j in sets],
        ]
    return counts, int(in_w0(arm, points, arm.physical).sum())


def _exact_chunk(arm: Arm, limits_rad, failures):
    """Exact A0, AF, A1 ... An (and each A_S) of each design; NaN where a boundary cannot be resolved."""
    from ftw.measure.exact import exact_areas_many

    return exact_areas_many(arm, limits_rad, failures=failures), 0


def _run(tasks, workers, book, progress, scheduler=None, *, kind="chunk"):
    """Run (function, arguments) tasks, journalled as parts ``kind``-NNNNN; results in task order.

    Locally on ``workers`` processes (never more than the tasks left), or on the
    ``dask.distributed`` cluster at ``scheduler``.  On Ctrl-C the workers are stopped at once;
    what finished stays in the journal.
    """
    n = len(tasks)
    results = {k: book.load(k, kind) for k in range(n)}
    todo = [k for k, r in results.items() if r is None]
    done = n - len(todo)
    if progress:
        progress(done, n)

    def finish(k, result):
        nonlocal done
        results[k] = result
        book.save(k, result, kind)
        done += 1
        if progress:
            progress(done, n)

    workers = check_workers(workers, work=len(todo))
    if scheduler is not None:
        _run_on_cluster(tasks, todo, scheduler, finish)
    elif workers == 1:
        for k in todo:
            function, arguments = tasks[k]
            finish(k, function(*arguments))
    else:
        with worker_pool(workers) as pool:
            futures = {pool.submit(tasks[k][0], *tasks[k][1]): k for k in todo}
            for future in concurrent.futures.as_completed(futures):
                finish(futures[future], future.result())
    return [results[k] for k in range(n)]


def _prime_rest_regions(arm: Arm, axes_radians, workers, book, progress, chunks: int):
    """Find the rest's W0 boundary for every (Δθ2 ... Δθn) of the lattice, once, journalled.

    The grid chunks of an n > 3 sweep all need every one of them (1,000 boundaries, ~3 s, for a
    10^4-design 4R lattice; 59,049 boundaries of 5R arms for the default 6R lattice): found here
    in blocks, on the sweep's processes, before its chunk workers are forked, they are shared
    (where processes fork, as on Linux; elsewhere each worker still finds its own), and an
    interrupted sweep keeps the blocks that finished.  Skipped when every chunk is already
    journalled.  Returns the progress callable for the chunks (the two phases share one count).
    """
    blocks = _rest_blocks(arm, axes_radians)
    parts = len(blocks) + chunks
    shifted = (lambda offset: lambda done, _: progress(offset + done, parts)) if progress else None
    if book.has_all(chunks):
        return shifted(len(blocks)) if shifted else None
    tasks = [(_rest_tables, (arm, block)) for block in blocks]
    found = _run(tasks, workers, book, shifted(0) if shifted else None, kind="rest")
    for k, (block, packed) in enumerate(zip(blocks, found, strict=True)):
        try:
            _PRIMED.add(arm, block, packed)
        except (ValueError, KeyError, TypeError):  # a damaged part: found again and journalled
            packed = _rest_tables(arm, block)
            book.save(k, packed, "rest")
            _PRIMED.add(arm, block, packed)
    return shifted(len(blocks)) if shifted else None


def _run_on_cluster(tasks, todo, scheduler, finish):
    """Send tasks to a dask.distributed scheduler; each finished task is journalled at once.

    Dask reruns the tasks of a worker that dies elsewhere (``retries``), so a lost worker costs only
    its own chunks; if the whole run stops, the journal keeps what finished.
    """
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise FtwInputError("scheduler", 'a cluster needs dask.distributed: pip install ".[dask]"') from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise FtwInputError(
            "scheduler", f"cannot reach a dask scheduler at {scheduler!r} ({error})"
        ) from None
    with client:
        futures = {client.submit(tasks[k][0], *tasks[k][1], pure=False, retries=3): k for k in todo}
        for future in as_completed(futures):
            finish(futures[future], future.result())


def read_limits(path, *, argument: str = "limits") -> np.ndarray:
    """(count, n, 2) artificial limits (degrees) from a CSV with columns lower1..n, upper1..n.

    A UTF-8 byte-order mark and spaces around the column names are accepted.
    """
    path = Path(path)
    text = read_user_text(path, argument)
    rows = [{(k or "").strip(): v for k, v in row.items()} for row in csv.DictReader(text.splitlines())]
    n = 0
    while rows and f"lower{n + 1}" in rows[0]:
        n += 1
    if not rows or n < 2 or any(c not in rows[0] for c in limit_columns(n)):
        raise FtwInputError(
            argument,
            f"{path}: expected a CSV with columns lower1 .. lowern, upper1 .. uppern in degrees "
            f"(for 3 joints {', '.join(LIMIT_COLUMNS)})",
        )
    try:
        flat = np.array([[float(r[c]) for c in limit_columns(n)] for r in rows])
    except (TypeError, ValueError):
        raise FtwInputError(argument, f"{path}: every limit must be a number of degrees") from None
    if not np.isfinite(flat).all():
        raise FtwInputError(argument, f"{path}: every limit must be a finite number of degrees")
    return np.stack([flat[:, :n], flat[:, n:]], axis=2)
