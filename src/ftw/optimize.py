"""Continuous Pareto optimisation of the artificial limits with NSGA-II (pymoo), beyond the lattice.

Symmetric limits θ* ± Δθ have 3 variables; asymmetric limits [a_i, ā_i] anywhere inside the
physical range have 6 (θ* need not be their centre).  Both objectives of the paper, A0/A0max and
AF/A0, are maximised; every population is evaluated as one batch on all cores.  Seeded runs are
reproducible.  :func:`compare_fronts` puts a front beside the lattice front of the same problem.
"""

from __future__ import annotations

import contextlib
import dataclasses

import numpy as np

from ftw._pool import worker_pool
from ftw._validation import FtwInputError, check_arm, check_choice, check_integer, check_workers
from ftw.measure import Method
from ftw.membership import failure_set, load_kernel
from ftw.pareto import pareto_mask
from ftw.robot import Arm

__all__ = ["OptimisationResult", "compare_fronts", "hypervolume", "optimise_limits"]


def hypervolume(objectives) -> float:
    """Area dominated by a set of (A0/A0max, AF/A0) points (both maximised) above the origin."""
    points = np.asarray(objectives, dtype=float).reshape(-1, 2)
    points = points[np.isfinite(points).all(axis=1)]
    points = points[pareto_mask(points)] if len(points) else points
    if not len(points):
        return 0.0
    order = np.argsort(-points[:, 0])
    x, y = points[order, 0], points[order, 1]
    # Staircase: x decreasing, y increasing along the front.
    best_y = np.maximum.accumulate(y)
    widths = x - np.r_[x[1:], 0.0]
    return float(np.sum(widths * best_y))


def _evaluate(arm, limits_batch, method, resolution, failures):
    from ftw.boundary import BoundaryError
    from ftw.measure import areas

    out = np.zeros((len(limits_batch), 2))
    for k, limits in enumerate(limits_batch):
        try:
            result = areas(arm, limits, method=method, resolution=resolution, failures=failures)
        except BoundaryError:
            continue  # unresolved: scored as the worst design
        # AF/A0 is undefined where A0 = 0: such a design is scored as the worst.
        out[k] = np.nan_to_num([result.A0_over_A0max, result.AF_over_A0], nan=0.0)
    return out


@dataclasses.dataclass
class OptimisationResult:
    """The non-dominated designs NSGA-II found.

    Attributes
    ----------
    lower, upper : (n, 3) arrays
        Artificial limits of each front design, degrees.
    objectives : (n, 2) array
        A0/A0max and AF/A0.
    symmetric : bool
    evaluations : int
    seed : int
    """

    lower: np.ndarray
    upper: np.ndarray
    objectives: np.ndarray
    symmetric: bool
    evaluations: int
    seed: int

    @property
    def hypervolume(self) -> float:
        """Hypervolume of the front (reference point at the origin)."""
        return hypervolume(self.objectives)

    @property
    def best_balanced(self) -> float:
        """The largest min(A0/A0max, AF/A0) on the front."""
        return float(np.max(np.min(self.objectives, axis=1))) if len(self.objectives) else 0.0

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "symmetric": self.symmetric,
            "seed": self.seed,
            "evaluations": self.evaluations,
            "hypervolume": self.hypervolume,
            "best_min_ratio": self.best_balanced,
            "front": [
                {
                    "lower": lo.tolist(),
                    "upper": hi.tolist(),
                    "A0_over_A0max": float(o[0]),
                    "AF_over_A0": float(o[1]),
                }
                for lo, hi, o in zip(self.lower, self.upper, self.objectives, strict=True)
            ],
        }


def optimise_limits(
    arm: Arm,
    *,
    symmetric: bool = True,
    population: int = 40,
    generations: int = 30,
    seed: int = 0,
    method: str = "exact",
    resolution: int = 100,
    failures=None,
    workers: int | None = None,
) -> OptimisationResult:
    """NSGA-II on the artificial limits, maximising (A0/A0max, AF/A0).

    Parameters
    ----------
    symmetric : bool, keyword-only
        Optimise Δθ (n variables) or [a_i, ā_i] (2n variables, each inside the physical range; a
        joint without limits within a turn of θ*).  Arms of any n with ``method="grid"``; exact
        areas need 3 joints.
    population, generations, seed : int, keyword-only
    method : {"exact", "grid"}, keyword-only
        How each design's areas are computed (``resolution`` for the grid).

    Returns
    -------
    OptimisationResult
    """
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.problem import Problem
        from pymoo.optimize import minimize
    except ImportError:
        raise FtwInputError("ftw optimize", 'needs pymoo: pip install ".[optimize]"') from None
    check_arm(arm)
    method = check_choice(method, Method, "method")
    if arm.n != 3 and method == "exact":
        raise FtwInputError(
            "method",
            f"exact NSGA-II runs on 3-joint arms (an exact design of this {arm.n}-joint arm takes seconds, "
            "a run thousands of them): use grid",
        )
    population = check_integer(population, "population", minimum=4)
    generations = check_integer(generations, "generations", minimum=1)
    seed = check_integer(seed, "seed", minimum=0, maximum=2**32 - 1)
    failures = failure_set(arm, failures)
    workers = check_workers(workers, work=population)
    if method == "grid":
        from ftw.measure.grid import check_grid_resolution

        resolution = check_grid_resolution(resolution)  # here, not in a worker
    n = arm.n
    nominal = arm.nominal
    box = arm.search_box  # the physical range; one turn of a joint that turns further
    if symmetric:
        most = np.maximum(np.minimum(nominal - box[:, 0], box[:, 1] - nominal), 0.0)
        lower_bound, upper_bound = np.minimum(np.full(n, np.radians(0.5)), most), most
    else:
        lower_bound = np.concatenate([box[:, 0], box[:, 0]])
        upper_bound = np.concatenate([box[:, 1], box[:, 1]])

    def to_limits(x):
        if symmetric:
            return np.stack([nominal - x, nominal + x], axis=1)
        a, b = x[:n], x[n:]
        return np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)

    load_kernel(arm)  # population x generations designs: loaded once, before the workers fork
    stack = contextlib.ExitStack()
    pool = stack.enter_context(worker_pool(workers)) if workers > 1 else None
    count = {"n": 0}

    class LimitsProblem(Problem):
        def __init__(self):
            super().__init__(n_var=len(lower_bound), n_obj=2, xl=lower_bound, xu=upper_bound)

        def _evaluate(self, x, out, *args, **kwargs):
            batch = [to_limits(row) for row in x]
            count["n"] += len(batch)
            if pool is None:
                values = _evaluate(arm, batch, method, resolution, failures)
            else:
                chunks = np.array_split(np.arange(len(batch)), workers)
                parts = pool.map(
                    _evaluate,
                    [arm] * len(chunks),
                    [[batch[k] for k in c] for c in chunks],
                    [method] * len(chunks),
                    [resolution] * len(chunks),
                    [failures] * len(chunks),
                )
                values = np.concatenate(list(parts))
            out["F"] = -values

    with stack:
        result = minimize(
            LimitsProblem(), NSGA2(pop_size=population), ("n_gen", generations), seed=seed, verbose=False
        )
    x = np.atleast_2d(result.X)
    objectives = -np.atleast_2d(result.F)
    limits = np.array([to_limits(row) for row in x])
    keep = pareto_mask(objectives)
    order = np.argsort(objectives[keep, 0])
    return OptimisationResult(
        np.degrees(limits[keep, :, 0])[order],
        np.degrees(limits[keep, :, 1])[order],
        objectives[keep][order],
        symmetric,
        count["n"],
        seed,
    )


def compare_fronts(front_objectives, lattice_objectives) -> dict:
    """Hypervolume and best min(A0/A0max, AF/A0) of a front beside the lattice front."""
    lattice = np.asarray(lattice_objectives, dtype=float)
    front = np.asarray(front_objectives, dtype=float)

    def best(values):
        values = values[np.isfinite(values).all(axis=1)]
        return float(np.max(np.min(values, axis=1))) if len(values) else 0.0

    return {
        "hypervolume": hypervolume(front),
        "lattice_hypervolume": hypervolume(lattice),
        "best_min_ratio": best(front),
        "lattice_best_min_ratio": best(lattice),
    }
