"""Sweep of symmetric artificial limits over a lattice of Δθ (paper Sec. III, Figs. 2-3).

The grid sweep does the Δθ-independent work once: each grid point's Wi half-widths
(:func:`~ftw.membership.wi_half_widths`) and its W0 distance table
(:func:`~ftw.membership.w0_distance_table`) decide its membership for every design of the
lattice, so 2,160 designs cost about as much as a few designs evaluated one at a time.
Work is split into chunks of grid points, run on all cores, and journalled so that an
interrupted sweep resumes where it stopped.
"""

from __future__ import annotations

import concurrent.futures
import csv
import dataclasses
import hashlib
import itertools
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ftw._io import atomic_write
from ftw._validation import FtwInputError, check_choice, check_finite_array
from ftw.measure import Method
from ftw.measure.grid import make_grid
from ftw.membership import in_w0, membership, w0_distance_table, wi_half_widths
from ftw.pareto import pareto_mask
from ftw.robot import Arm, Limits, symmetric_limits

__all__ = ["COLUMNS", "LIMIT_COLUMNS", "Lattice", "SweepResult", "read_limits", "read_sweep", "sweep"]

LIMIT_COLUMNS = ["lower1", "lower2", "lower3", "upper1", "upper2", "upper3"]
COLUMNS = ["d1", "d2", "d3", "A0", "AF", "A1", "A2", "A3", "A0max", "A0_over_A0max", "AF_over_A0", "pareto"]
_TOL = 1e-9


@dataclasses.dataclass(frozen=True)
class Lattice:
    """A lattice of symmetric half-widths Δθ, degrees: every combination of the three value lists."""

    dtheta1: tuple[float, ...]
    dtheta2: tuple[float, ...]
    dtheta3: tuple[float, ...]

    @classmethod
    def from_range(cls, start=(5, 5, 5), stop=(90, 50, 60), step=5) -> Lattice:
        """Values start, start + step, ... up to and including stop, per joint (the paper's default).

        Examples
        --------
        >>> len(Lattice.from_range().designs)
        2160
        """
        start = check_finite_array(start, "from", shape=(3,), nonnegative=True)
        stop = check_finite_array(stop, "to", shape=(3,), nonnegative=True)
        step = np.broadcast_to(check_finite_array(step, "step", positive=True), (3,))
        if not (np.isfinite(start).all() and np.isfinite(stop).all() and np.isfinite(step).all()):
            raise FtwInputError("from", "lattice bounds must be finite")
        if (stop < start).any():
            raise FtwInputError("to", f"each upper end must be >= the lower end {start.tolist()}")
        values = []
        for a, b, s in zip(start, stop, step, strict=True):
            count = int(np.floor((b - a) / s + 1e-9)) + 1
            if count > 10_000:
                raise FtwInputError(
                    "step", f"{count} values on one axis; use a step of at least {(b - a) / 10_000:g}"
                )
            values.append(tuple(float(v) for v in np.round(a + s * np.arange(count), 9)))
        return cls(*values)

    @property
    def axes(self) -> list[np.ndarray]:
        """The three value lists as arrays (degrees)."""
        return [np.array(v, dtype=float) for v in (self.dtheta1, self.dtheta2, self.dtheta3)]

    @property
    def designs(self) -> np.ndarray:
        """(n, 3) array of Δθ (degrees), Δθ3 varying fastest."""
        return np.array(list(itertools.product(self.dtheta1, self.dtheta2, self.dtheta3)), dtype=float)

    def check(self, arm: Arm) -> None:
        """Refuse a lattice whose largest Δθ puts a limit outside the arm's physical range."""
        symmetric_limits(arm, [max(v) for v in (self.dtheta1, self.dtheta2, self.dtheta3)], argument="to")


@dataclasses.dataclass
class SweepResult:
    """Areas of every design of a sweep.

    Attributes
    ----------
    designs : (n, 3) array
        Δθ per design, degrees.
    areas : (n, 5) array
        A0, AF, A1, A2, A3 per design, m².
    A0max : float
    pareto : (n,) bool array
        Pareto optimal for maximising (A0/A0max, AF/A0); see :func:`ftw.pareto.pareto_mask`.
    meta : dict
        Robot, method, resolution and lattice.
    limits : (n, 3, 2) array, optional
        Artificial limits [lower, upper] per joint, degrees; for asymmetric designs ``designs``
        holds NaN.
    """

    designs: np.ndarray
    areas: np.ndarray
    A0max: float
    meta: dict
    limits: np.ndarray | None = None
    pareto: np.ndarray = dataclasses.field(init=False)

    def __post_init__(self):
        self.pareto = pareto_mask(self.objectives)

    @property
    def objectives(self) -> np.ndarray:
        """(n, 2) array: A0/A0max and AF/A0 (0 where A0 = 0)."""
        a0, af = self.areas[:, 0], self.areas[:, 1]
        ratio = np.divide(af, a0, out=np.zeros_like(af), where=a0 > 0)
        return np.stack([a0 / self.A0max if self.A0max > 0 else np.zeros_like(a0), ratio], axis=1)

    def rows(self) -> list[dict]:
        """One dict per design with the keys of :data:`COLUMNS`."""
        objectives = self.objectives
        out = []
        for k in range(len(self.designs)):
            d = self.designs[k]
            a = self.areas[k]
            out.append(
                {
                    "d1": float(d[0]),
                    "d2": float(d[1]),
                    "d3": float(d[2]),
                    "A0": float(a[0]),
                    "AF": float(a[1]),
                    "A1": float(a[2]),
                    "A2": float(a[3]),
                    "A3": float(a[4]),
                    "A0max": float(self.A0max),
                    "A0_over_A0max": float(objectives[k, 0]),
                    "AF_over_A0": float(objectives[k, 1]),
                    "pareto": bool(self.pareto[k]),
                }
            )
            if self.limits is not None:
                out[-1].update(dict(zip(LIMIT_COLUMNS, map(float, self.limits[k].T.ravel()), strict=True)))
        return out

    def pareto_rows(self) -> list[dict]:
        """Rows of the Pareto-optimal designs, by increasing A0/A0max."""
        rows = [row for row in self.rows() if row["pareto"]]
        return sorted(rows, key=lambda row: (row["A0_over_A0max"], -row["AF_over_A0"]))

    def write(self, path) -> list[Path]:
        """Write ``path`` (CSV, one row per design) and a JSON twin beside it, atomically."""
        path = Path(path)
        rows = self.rows()
        with atomic_write(path, newline="") as file:
            writer = csv.DictWriter(
                file, fieldnames=COLUMNS + (LIMIT_COLUMNS if self.limits is not None else [])
            )
            writer.writeheader()
            for row in rows:
                writer.writerow(
                    {k: (repr(v) if isinstance(v, float) else str(v).lower()) for k, v in row.items()}
                )
        twin = path.with_suffix(".json")
        with atomic_write(twin) as file:
            json.dump({"meta": self.meta, "designs": rows}, file, indent=1)
        return [path, twin]


def read_sweep(path) -> SweepResult:
    """Read a sweep written by :meth:`SweepResult.write` (its CSV, or the JSON twin)."""
    path = Path(path)
    argument = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise FtwInputError(argument, f"cannot read sweep file ({error.__class__.__name__})") from None
    meta = {}
    try:
        if path.suffix == ".json":
            data = json.loads(text)
            rows, meta = data["designs"], data.get("meta", {})
        else:
            rows = list(csv.DictReader(text.splitlines()))
            twin = path.with_suffix(".json")
            if twin.exists():
                try:
                    meta = json.loads(twin.read_text(encoding="utf-8")).get("meta", {})
                except (OSError, ValueError):
                    meta = {}
        if not rows:
            raise ValueError("no designs")
        missing = [c for c in COLUMNS[:9] if c not in rows[0]]
        if missing:
            raise ValueError(f"missing column(s) {', '.join(missing)}")
        designs = np.array([[float(r["d1"]), float(r["d2"]), float(r["d3"])] for r in rows])
        areas = np.array([[float(r[c]) for c in ("A0", "AF", "A1", "A2", "A3")] for r in rows])
        a0max = float(rows[0]["A0max"])
        limits = None
        if all(c in rows[0] for c in LIMIT_COLUMNS):
            flat = np.array([[float(r[c]) for c in LIMIT_COLUMNS] for r in rows])
            limits = np.stack([flat[:, :3], flat[:, 3:]], axis=2)
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        raise FtwInputError(argument, f"not an ftw sweep file ({error})") from None
    # NaN areas mark designs an exact sweep could not resolve; anything else must be finite.
    described = np.isfinite(designs).all() if limits is None else np.isfinite(limits).all()
    if not (described and np.isfinite(a0max) and not np.isinf(areas).any()):
        raise FtwInputError(argument, "not an ftw sweep file (non-finite values)")
    return SweepResult(designs, areas, a0max, meta, limits)


def _grid_chunk(arm: Arm, points, axes_radians, failures):
    """Counts of member cells of W0, WF, W1-W3 for every design, and of W0max, over ``points``.

    Each point is in W0 for Δθ1 from its distance-table entry up, and in Wi for Δθi up to its
    half-width, so per point and (Δθ2, Δθ3) the designs it belongs to are a run of Δθ1 values:
    counting runs with a difference array costs O(points x (Δθ2, Δθ3) pairs) instead of a
    boolean per point and design.
    """
    v1, v2, v3 = axes_radians
    n1, n2, n3 = len(v1), len(v2), len(v3)
    table = w0_distance_table(arm, points, v2, v3, dtheta1_max=float(v1.max()))
    half = wi_half_widths(arm, points)
    # W0 for design index i >= first (v1[i] >= table - tol); Wi for index < last (v[i] <= half + tol).
    first = np.searchsorted(v1, table - _TOL, side="left")
    last = [np.searchsorted(axis, half[j] + _TOL, side="right") for j, axis in enumerate(axes_radians)]
    pairs = (np.arange(n2)[:, None] * n3 + np.arange(n3)[None, :])[None, :, :]
    size = (n1 + 1) * n2 * n3

    def runs(start, stop, valid):
        """Count, per design, the points whose run [start, stop) of Δθ1 indices covers it."""
        starts = np.bincount((start * n2 * n3 + pairs)[valid], minlength=size)
        stops = np.bincount((stop * n2 * n3 + pairs)[valid], minlength=size)
        return np.cumsum((starts - stops).reshape(n1 + 1, n2, n3), axis=0)[:n1]

    everything = np.broadcast_to(n1, first.shape)
    w0 = runs(first, everything, first < n1)
    stop = np.minimum(last[0][:, None, None], n1) if 1 in failures else everything
    stop = np.broadcast_to(stop, first.shape)
    valid = first < stop
    if 2 in failures:
        valid = valid & (np.arange(n2)[None, :, None] < last[1][:, None, None])
    if 3 in failures:
        valid = valid & (np.arange(n3)[None, None, :] < last[2][:, None, None])
    wf = runs(first, stop, valid)
    counts = np.empty((n1, n2, n3, 5), dtype=np.int64)
    counts[..., 0] = w0
    counts[..., 1] = wf
    for j, axis in enumerate(axes_radians):
        # Points in Wi at index k: those with last > k.
        inside = len(points) - np.cumsum(np.bincount(last[j], minlength=len(axis) + 1))[: len(axis)]
        shape = [1, 1, 1]
        shape[j] = len(axis)
        counts[..., 2 + j] = np.broadcast_to(inside.reshape(shape), (n1, n2, n3))
    full = int(in_w0(arm, points, arm.physical).sum())
    return counts.reshape(-1, 5), full


def _config_key(meta: dict) -> str:
    return hashlib.sha256(json.dumps(meta, sort_keys=True).encode()).hexdigest()[:16]


class _Journal:
    """Finished chunks of a sweep, kept on disk so that an interrupted sweep can resume."""

    def __init__(self, folder, meta):
        self.folder = Path(folder) if folder is not None else None
        if self.folder is None:
            return
        key = _config_key(meta)
        stamp = self.folder / "config.json"
        if self.folder.exists():
            try:
                same = json.loads(stamp.read_text())["key"] == key
            except (OSError, ValueError, KeyError):
                same = False
            if not same:
                shutil.rmtree(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        with atomic_write(stamp) as file:
            json.dump({"key": key, "meta": meta}, file)

    def load(self, chunk: int):
        if self.folder is None:
            return None
        path = self.folder / f"chunk-{chunk:05d}.npz"
        if not path.exists():
            return None
        try:
            with np.load(path) as data:
                return data["counts"], int(data["full"]) if data["full"].dtype.kind in "iu" else float(
                    data["full"]
                )
        except (OSError, ValueError, KeyError):
            return None

    def save(self, chunk: int, result) -> None:
        if self.folder is None:
            return
        with atomic_write(self.folder / f"chunk-{chunk:05d}.npz", "wb") as file:
            np.savez(file, counts=result[0], full=result[1])

    def remove(self) -> None:
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)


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
) -> SweepResult:
    """Areas of every design of a lattice of symmetric limits (paper Sec. III), or of a list of limits.

    Parameters
    ----------
    arm : Arm
    lattice : Lattice, optional
        Default: the paper's [5, 5, 5] to [90, 50, 60] degrees in steps of 5 (2,160 designs).
    method : {"grid", "exact"}, keyword-only
    resolution : int, keyword-only
        Grid cells a side (grid method).
    workers : int, optional, keyword-only
        Processes to use; default every core.
    journal : path, optional, keyword-only
        Folder where finished work is kept; a sweep given the same folder and settings
        resumes from it.  Removed when the sweep completes.
    progress : callable(done, total), optional, keyword-only
    failures : sequence of int, optional, keyword-only
        Failure index set F (1-based), default ``arm.failures``.
    limits : (n, 3, 2) array, optional, keyword-only
        Instead of a lattice: any artificial limits [lower, upper] per joint, degrees (asymmetric
        ones too).  Each design is then evaluated on its own.
    scheduler : str, optional, keyword-only
        Address of a ``dask.distributed`` scheduler ("tcp://host:8786"): the work is sent there
        instead of to local processes.  The results are the same to the last digit.

    Returns
    -------
    SweepResult
    """
    method = check_choice(method, Method, "method")
    failures = arm.failures if failures is None else tuple(sorted(set(failures)))
    workers = os.cpu_count() or 1 if workers is None else int(workers)
    if workers < 1:
        raise FtwInputError("workers", f"expected a whole number >= 1, got {workers}")
    meta = {"robot": arm.to_dict(), "method": method, "failures": list(failures)}
    if limits is not None:
        if lattice is not None:
            raise FtwInputError("limits", "give a lattice or a list of limits, not both")
        given = check_finite_array(limits, "limits", shape=(-1, 3, 2))
        if not len(given):
            raise FtwInputError("limits", "no designs")
        checked = [Limits(arm, np.radians(row[:, 0]), np.radians(row[:, 1])) for row in given]
        limits_rad = np.array([c.array for c in checked])
        designs = np.array(
            [np.degrees(c.dtheta) if c.dtheta is not None else np.full(3, np.nan) for c in checked]
        )
        meta["limits"] = given.tolist()
    else:
        lattice = Lattice.from_range() if lattice is None else lattice
        lattice.check(arm)
        designs = lattice.designs
        half = np.radians(designs)
        limits_rad = np.stack([arm.nominal - half, arm.nominal + half], axis=2)
        meta["lattice"] = [list(v) for v in (lattice.dtheta1, lattice.dtheta2, lattice.dtheta3)]
    limits_deg = np.degrees(limits_rad)
    if method == "exact":
        from ftw.measure.exact import exact_a0max

        chunks = np.array_split(np.arange(len(designs)), max(1, -(-len(designs) // 24)))
        tasks = [(_exact_chunk, (arm, limits_rad[c], failures)) for c in chunks]
        results = _run(tasks, workers, _Journal(journal, meta), progress, scheduler)
        areas = np.concatenate([r[0] for r in results])
        meta["unresolved"] = [limits_deg[k].tolist() for k in np.flatnonzero(np.isnan(areas).any(axis=1))]
        return SweepResult(designs, areas, exact_a0max(arm), meta, limits_deg)
    grid = make_grid(arm, resolution)
    meta["resolution"] = grid.resolution
    meta["cell"] = grid.cell
    n_chunks = max(4 * workers, -(-len(grid.points) // 8192))
    chunks = np.array_split(np.arange(len(grid.points)), n_chunks)
    if limits is None:
        axes = [np.radians(axis) for axis in lattice.axes]
        tasks = [(_grid_chunk, (arm, grid.points[c], axes, failures)) for c in chunks]
    else:
        tasks = [(_grid_limits_chunk, (arm, grid.points[c], limits_rad, failures)) for c in chunks]
    results = _run(tasks, workers, _Journal(journal, meta), progress, scheduler)
    counts = sum(r[0] for r in results)
    full = sum(r[1] for r in results)
    return SweepResult(designs, counts * grid.cell_area, full * grid.cell_area, meta, limits_deg)


def _grid_limits_chunk(arm: Arm, points, limits_rad, failures):
    """Counts of member cells of W0, WF, W1-W3 per design of a list of limits, and of W0max."""
    counts = np.empty((len(limits_rad), 5), dtype=np.int64)
    for k, limits in enumerate(limits_rad):
        member = membership(arm, points, limits, failures=failures)
        counts[k] = [member.w0.sum(), member.wf.sum(), *member.wi.sum(axis=1)]
    return counts, int(in_w0(arm, points, arm.physical).sum())


def _exact_chunk(arm: Arm, limits_rad, failures):
    """Exact A0, AF, A1-A3 of each design; NaN where a boundary cannot be resolved."""
    from ftw.measure.exact import BoundaryError, exact_areas

    out = np.full((len(limits_rad), 5), np.nan)
    for k, limits in enumerate(limits_rad):
        try:
            result = exact_areas(arm, limits, failures=failures, boundaries=False)
        except BoundaryError:
            continue
        out[k] = [result.A0, result.AF, *result.Ai]
    return out, 0


def _run(tasks, workers, book, progress, scheduler=None):
    """Run (function, arguments) tasks, journalled; results in task order.

    Locally on ``workers`` processes, or on the ``dask.distributed`` cluster at ``scheduler``.
    """
    n = len(tasks)
    results = {k: book.load(k) for k in range(n)}
    todo = [k for k, r in results.items() if r is None]
    done = n - len(todo)
    if progress:
        progress(done, n)

    def finish(k, result):
        nonlocal done
        results[k] = result
        book.save(k, result)
        done += 1
        if progress:
            progress(done, n)

    if scheduler is not None:
        _run_on_cluster(tasks, todo, scheduler, finish)
    elif workers == 1 or len(todo) <= 1:
        for k in todo:
            function, arguments = tasks[k]
            finish(k, function(*arguments))
    else:
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(tasks[k][0], *tasks[k][1]): k for k in todo}
            for future in concurrent.futures.as_completed(futures):
                finish(futures[future], future.result())
    book.remove()
    return [results[k] for k in range(n)]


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


def read_limits(path) -> np.ndarray:
    """(n, 3, 2) artificial limits (degrees) from a CSV with columns lower1..3, upper1..3."""
    path = Path(path)
    try:
        rows = list(csv.DictReader(path.read_text(encoding="utf-8").splitlines()))
    except (OSError, UnicodeDecodeError) as error:
        raise FtwInputError(str(path), f"cannot read limits file ({error.__class__.__name__})") from None
    if not rows or any(c not in rows[0] for c in LIMIT_COLUMNS):
        raise FtwInputError(str(path), f"expected a CSV with columns {', '.join(LIMIT_COLUMNS)} (degrees)")
    try:
        flat = np.array([[float(r[c]) for c in LIMIT_COLUMNS] for r in rows])
    except (TypeError, ValueError):
        raise FtwInputError(str(path), "every limit must be a number of degrees") from None
    return np.stack([flat[:, :3], flat[:, 3:]], axis=2)
