"""Gradient optimisation of the artificial limits on exact areas (Bader and Maciejewski, 2020).

Every evaluation is one exact design (:func:`ftw.exact_areas`) and its exact gradient
(:mod:`ftw.measure.gradient`), so a local optimiser sees the true area, not a grid count.

- :func:`maximise_area` maximises AF (or A0) over symmetric limits θ* ± Δθ (n variables) or
  asymmetric limits [a̲_i, ā_i] inside the physical range (2n variables, a̲_i ≤ ā_i).  AF is not
  smooth everywhere: its gradient jumps where the boundary of WF changes structure (one region's
  curve takes over from another's), and the optimum of AF typically sits on such a ridge.  So:
  the designs of a coarse exact lattice seed SLSQP (scipy), which handles the ridge as well as a
  smooth quasi-Newton method can, from the best seed; the result is kept only if it is feasible
  and better, so it is never worse than the best lattice design.
- :func:`exact_front` traces the Pareto front of (A0/A0max, AF/A0) by the ε-constraint method:
  targets along the exact 5° lattice's front, each a bound on one ratio while the other is
  maximised, started from the previous solution or the best lattice design meeting the bound.
  The lattice's Pareto designs compete with the solutions; the non-dominated set is the front.
  The two chains of targets (bounds on AF/A0 where the front is steep, on A0/A0max where it is
  flat) run on two processes.  ``refine`` adds solves across the staircase's widest gaps and
  designs between neighbours, for a denser front (a larger hypervolume).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import math
import re

import numpy as np

from ftw._validation import (
    FtwInputError,
    check_arm,
    check_callback,
    check_choice,
    check_finite_array,
    check_flag,
    check_integer,
    check_workers,
    read_user_text,
)
from ftw.boundary import BoundaryError
from ftw.measure.exact import exact_a0max
from ftw.measure.gradient import _all_gradients
from ftw.membership import failure_set, limits_array, load_kernel
from ftw.pareto import pareto_mask
from ftw.robot import Arm, Limits

__all__ = [
    "FRONT_ALGORITHM",
    "ExactFront",
    "Optimum",
    "exact_front",
    "lattice_front",
    "maximise_area",
    "read_front",
]

OBJECTIVES = ("AF", "A0")
LATTICE_STEP = math.radians(15.0)  # the seeding lattice (symmetric half-widths, or centres and widths)
SEEDS = 1  # local solves from the best seeds (a second one found the same optimum to 1e-7 m² on pa10)
# Arms of more than 3 joints: an exact design costs 0.2-8 s, so the seeding lattice is ranked by a
# grid sweep (about this many designs, at this resolution) and only its best few are evaluated exactly.
GRID_SEED_DESIGNS = 10_000
GRID_SEED_RESOLUTION = 100
GRID_SEEDS_EXACT = 4  # evaluated exactly at a time, down the ranking until one resolves
GRID_SEEDS_RANKED = 32
NR_EVALUATIONS = 30  # default budget of exact evaluations of the local solve for n > 3 joints
NR_FRONT_EVALUATIONS = 8  # default budget of each front point's solve for n > 3 joints
GRID_SEED_JITTER = 0.005  # the solve starts with each Δθj shrunk by this times j / n (_off_lattice)
SCATTERED_SEEDS = (
    512  # asymmetric seeds spread over the physical box, beside the θ*-centred lattice (3 joints)
)
ASYMMETRIC_SOLVES = 6  # asymmetric local solves, from the best seeds (3 joints; 3 left an arm at 0.325)
SYMMETRIC_START_EVALUATIONS = 60  # of the asymmetric solve from the symmetric optimum (3 joints)
SOLVE_ITERATIONS = 15  # SLSQP iterations per point of the front (each starts near its optimum)
BOUND_SLACK = 1e-6  # a front point's bound (A0/A0max or AF/A0 >= t) holds to SLSQP's tolerance
# Bump on any change to how the front is traced (targets, slack, iterations, seeds): caches of a
# front (ftw reproduce's exact_front.csv, ftw optimize --out) are keyed by it.
# 3: asymmetric fronts of 3 moving joints are also seeded by scattered designs; 4: and by the
# symmetric front, over the whole physical range (not θ* ± 180°), frozen joints folded
FRONT_ALGORITHM = 4


class _Problem:
    """Designs as vectors x (radians, metres) for the local solver.

    Δθ (symmetric) or [lower..., upper...] (asymmetric), followed by the link lengths l1 ... ln
    when they are variables too (``link_bounds``).
    """

    def __init__(self, arm: Arm, symmetric: bool, failures, link_bounds=None, *, normalise: bool = False):
        self.arm, self.symmetric, self.failures = arm, symmetric, failures
        # With free links A0max moves too: A0/A0max then needs A0max's area and gradient.
        self.normalise = normalise and link_bounds is not None
        self.a0max = exact_a0max(arm)
        n = arm.n
        nominal = np.asarray(arm.nominal, dtype=float)
        if symmetric:
            below = np.minimum(nominal - arm.lower, math.pi)
            above = np.minimum(arm.upper - nominal, math.pi)
            self.bounds = [(0.0, float(min(b, a))) for b, a in zip(below, above, strict=True)]
        else:  # the physical range (one turn of a joint that turns further), θ* inside or not
            self.bounds = [(float(lo), float(hi)) for lo, hi in arm.search_box] * 2
        self.size = len(self.bounds)
        self.link_bounds = link_bounds
        if link_bounds is not None:
            self.bounds = self.bounds + [tuple(map(float, b)) for b in link_bounds]
        self.n = n
        self.evaluations = 0
        self.budget = None  # exact evaluations allowed to each front point's solve (None: no limit)
        self._cache: dict = {}

    def limits(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)[: self.size]
        if self.symmetric:
            nominal = np.asarray(self.arm.nominal, dtype=float)
            return np.stack([nominal - x, nominal + x], axis=1)
        return np.stack([x[: self.n], x[self.n :]], axis=1)

    def arm_at(self, x) -> Arm:
        if self.link_bounds is None:
            return self.arm
        arm = self.arm
        links = np.asarray(x, dtype=float)[self.size :]
        return Arm(arm.name, links, arm.lower, arm.upper, arm.nominal, arm.failures, arm.tolerate)

    def evaluate(self, x) -> tuple[dict, dict] | None:
        """Areas and their gradients in x at design x (cached), or None if unresolved."""
        key = tuple(np.round(np.asarray(x, dtype=float), 15))
        if key in self._cache:
            return self._cache[key]
        limits = self.limits(x)
        limits[:, 0] = np.maximum(limits[:, 0], self.arm.lower)
        limits[:, 1] = np.minimum(np.maximum(limits[:, 1], limits[:, 0]), self.arm.upper)
        self.evaluations += 1
        links = self.link_bounds is not None
        try:
            grads, parts = _all_gradients(self.arm_at(x), limits, self.failures, links, a0max=self.normalise)
        except (BoundaryError, FtwInputError):
            found = None
        else:
            areas = {"A0": parts["W0"].area, "AF": min(parts["WF"].area, parts["W0"].area)}
            found_grads = {k: self._in_x(grads[k]) for k in ("A0", "AF")}
            if self.normalise:
                areas["A0max"], found_grads["A0max"] = parts["W0max"].area, self._in_x(grads["A0max"])
            else:
                areas["A0max"], found_grads["A0max"] = self.a0max, np.zeros(len(self.bounds))
            found = (areas, found_grads)
        self.remember(x, found)
        return found

    def remember(self, x, found) -> None:
        """Keep an evaluation of design x (made here or in another process)."""
        if len(self._cache) > 4096:
            self._cache.clear()
        self._cache[tuple(np.round(np.asarray(x, dtype=float), 15))] = found

    def _in_x(self, table) -> np.ndarray:
        lower = np.array([table[f"lower{j}"] for j in range(1, self.n + 1)])
        upper = np.array([table[f"upper{j}"] for j in range(1, self.n + 1)])
        out = upper - lower if self.symmetric else np.concatenate([lower, upper])
        if self.link_bounds is not None:
            out = np.concatenate([out, [table[f"link{k}"] for k in range(1, self.n + 1)]])
        return out

    def seeds(self):
        """A coarse lattice of designs: symmetric half-widths, or centres ± widths (the arm's links).

        The seeds of 3-joint arms; an arm of more joints is seeded by :func:`_grid_seeds`.
        """
        if not self.symmetric:  # θ* ± the symmetric seeds, and designs spread over the box
            half = _Problem(self.arm, True, self.failures).seeds()
            return np.concatenate(
                [_with_links(self, half), self.with_start_links(self.scattered(SCATTERED_SEEDS))]
            )
        axes = []
        for lo, hi in self.bounds[: self.n]:
            count = max(2, int(math.ceil((hi - lo) / LATTICE_STEP)) + 1)
            axes.append(np.linspace(lo, hi, count)[1:-1])
        grids = np.meshgrid(*[a if len(a) else np.array([0.0]) for a in axes], indexing="ij")
        return self.with_start_links(np.stack([g.ravel() for g in grids], axis=1))

    def with_start_links(self, x) -> np.ndarray:
        """Designs x (k, limit variables), with the arm's links (within bounds) where they vary."""
        if self.link_bounds is None:
            return x
        start = _links_within(self.arm.links, np.array(self.link_bounds), float(np.sum(self.arm.links)))
        return np.concatenate([x, np.tile(start, (len(x), 1))], axis=1)

    def scattered(self, count: int) -> np.ndarray:
        """``count`` asymmetric designs [lower..., upper...] spread over the physical box (Sobol).

        Asymmetric limits need not be centred on θ*: pa10's best AF has them centred near 0°
        on joints 2 and 3 (θ* is 90°), where no design of the θ*-centred lattice leads.  The
        same points every run (a fixed seed).
        """
        from scipy.stats import qmc

        lows = np.array([b[0] for b in self.bounds[: self.n]])
        highs = np.array([b[1] for b in self.bounds[: self.n]])
        unit = qmc.Sobol(2 * self.n, seed=0).random(count)
        ends = lows + (highs - lows) * np.stack([unit[:, : self.n], unit[:, self.n :]])
        return np.concatenate([ends.min(axis=0), ends.max(axis=0)], axis=1)

    def feasible(self, x) -> bool:
        """Whether x keeps a̲ ≤ ā and the links' sum (what SLSQP may end slightly outside of)."""
        limits = self.limits(x)
        if (limits[:, 0] > limits[:, 1] + 1e-12).any():
            return False
        if self.link_bounds is not None:
            return abs(float(np.sum(np.asarray(x)[self.size :])) - float(np.sum(self.arm.links))) < 1e-9
        return True

    def constraints(self):
        out = []
        n, size = self.n, self.size
        if not self.symmetric:
            matrix = np.zeros((n, len(self.bounds)))
            matrix[:, :n], matrix[:, n:size] = -np.eye(n), np.eye(n)  # upper - lower >= 0
            out.append({"type": "ineq", "fun": lambda x: matrix @ x, "jac": lambda x: matrix})
        if self.link_bounds is not None:
            total = np.zeros(len(self.bounds))
            total[size:] = 1.0
            reach = float(np.sum(self.arm.links))
            out.append({"type": "eq", "fun": lambda x: total @ x - reach, "jac": lambda x: total})
        return out


@dataclasses.dataclass
class Optimum:
    """The best design found, its exact areas, and what it cost."""

    arm: Arm
    limits: Limits
    objective: str
    value: float
    areas: object
    evaluations: int
    seeds: int
    stopped: str | None = None  # why the local solve stopped early, if it did

    def to_dict(self) -> dict:
        """JSON-ready: the design in degrees, the areas and ratios, the evaluations."""
        out = {"objective": self.objective, "value": self.value, "evaluations": self.evaluations}
        out["stopped"] = self.stopped
        out.update(self.limits.to_dict())
        out["links"] = [float(v) for v in self.arm.links]
        out.update(self.areas.to_dict())
        return out


class _Spent(Exception):
    """The local solve's budget of exact evaluations is used up."""


def _solve(
    problem: _Problem,
    start,
    objective,
    constraints=(),
    iterations: int = 80,
    *,
    budget=None,
    progress=None,
    meets=None,
):
    """(x, whether the budget ran out): SLSQP from ``start``.

    With ``budget``, stopped after that many exact evaluations at the best feasible design it
    evaluated (``meets(x)``, if given, must hold too: the extra ``constraints``).  ``progress``
    (a callable taking a line of text) hears of every evaluation.
    """
    from scipy.optimize import minimize

    spent, best = [0], [-np.inf, np.asarray(start, dtype=float)]

    def function(x):
        if budget is not None and spent[0] >= budget:
            raise _Spent
        spent[0] += 1
        found = problem.evaluate(x)
        if found is None:
            return 0.0, np.zeros(len(x))
        values, grads = found
        value = objective(values)
        if problem.feasible(x) and value > best[0] and (meets is None or meets(x)):
            best[:] = [value, np.array(x, dtype=float)]
        if progress is not None:
            progress(f"exact evaluation {spent[0]}: {value:.6f} (best {best[0]:.6f})")
        return -value, -objective.gradient(values, grads)

    ran_out = False
    try:
        result = minimize(
            function,
            np.asarray(start, dtype=float),
            jac=True,
            method="SLSQP",
            bounds=problem.bounds,
            constraints=[*problem.constraints(), *constraints],
            options={"ftol": 1e-12, "maxiter": iterations},
        )
        x = result.x
    except _Spent:
        x, ran_out = best[1], True
    return np.clip(x, [b[0] for b in problem.bounds], [b[1] for b in problem.bounds]), ran_out


class _Area:
    def __init__(self, key):
        self.key = key

    def __call__(self, values):
        return values[self.key]

    def gradient(self, values, grads):
        return grads[self.key]


def _links_within(links, bounds, reach) -> np.ndarray:
    """The arm's links moved into their bounds with their sum kept at the reach (a feasible seed)."""
    links = np.clip(np.asarray(links, dtype=float), bounds[:, 0], bounds[:, 1])
    for _ in range(len(links) + 1):  # spread what is missing over the links that have room
        gap = reach - links.sum()
        room = bounds[:, 1] - links if gap > 0 else links - bounds[:, 0]
        if abs(gap) < 1e-15 or room.sum() <= 0:
            break
        links = np.clip(
            links + np.sign(gap) * room * min(1.0, abs(gap) / room.sum()), bounds[:, 0], bounds[:, 1]
        )
    return links


def _to_limits(problem: _Problem, x, arm=None) -> Limits:
    limits = problem.limits(x)
    return Limits(arm or problem.arm, limits[:, 0], limits[:, 1])


def check_link_bounds(arm: Arm, link_bounds, argument: str = "link_bounds") -> np.ndarray:
    """(n, 2) bounds on each link length (m), default 5 % to 90 % of the arm's reach."""
    reach = float(np.sum(arm.links))
    if link_bounds is None:
        return np.tile([0.05 * reach, 0.9 * reach], (arm.n, 1))
    array = np.asarray(link_bounds, dtype=object)
    if array.ndim == 2 and array.shape[1] == 2:  # (min, max) rows: counted as the CLI's numbers
        link_bounds = array.ravel().tolist()
    bounds = np.asarray(check_finite_array(link_bounds, argument, shape=(-1,), positive=True), dtype=float)
    if bounds.shape == (2,):
        bounds = np.tile(bounds, (arm.n, 1))
    elif bounds.shape == (2 * arm.n,):
        bounds = bounds.reshape(arm.n, 2)
    else:
        raise FtwInputError(
            argument, f"give MIN MAX (m) for every link, or {arm.n} pairs; got {bounds.size} numbers"
        )
    wrong = np.flatnonzero(bounds[:, 0] > bounds[:, 1])
    if len(wrong):
        k = wrong[0]
        raise FtwInputError(
            argument, f"link {k + 1}: MIN {bounds[k, 0]:g} m exceeds MAX {bounds[k, 1]:g} m (give MIN MAX)"
        )
    if bounds[:, 0].sum() > reach or bounds[:, 1].sum() < reach:
        raise FtwInputError(
            argument,
            f"the links' bounds {bounds.tolist()} m must allow lengths summing to the reach {reach:g} m",
        )
    return bounds


def _check_options(symmetric, links, link_bounds, progress, called: str) -> tuple[bool, bool]:
    """The options :func:`maximise_area` and :func:`exact_front` share, checked as the CLI checks them."""
    symmetric, links = check_flag(symmetric, "symmetric"), check_flag(links, "links")
    if link_bounds is not None and not links:
        raise FtwInputError("link_bounds", "applies with links=True (--links free)")
    check_callback(progress, "progress", called)
    return symmetric, links


def maximise_area(
    arm: Arm,
    *,
    objective: str = "AF",
    symmetric: bool = True,
    failures=None,
    links: bool = False,
    link_bounds=None,
    workers=None,
    evaluations: int | None = None,
    progress=None,
) -> Optimum:
    """The artificial limits (and link lengths) that maximise AF (or A0), by SLSQP on exact gradients.

    Parameters
    ----------
    arm : Arm
        Any number of joints, one locking at a time.
    objective : {"AF", "A0"}
    symmetric : bool
        θ* ± Δθ (n variables) or asymmetric [a̲_i, ā_i] (2n variables).
    failures : sequence of int, optional
    links : bool
        Co-design: the link lengths are variables too (n more), their sum fixed at the arm's
        reach, physical limits and θ* unchanged.
    link_bounds : array_like, optional
        With ``links``: MIN MAX (m) for every link, or one pair per link (default 5 % to 90 % of the
        reach).
    workers : int, optional
        Processes for the seeding lattice's evaluations (default every core; the solve is one).
    evaluations : int, optional
        At most this many exact evaluations in each local solve, which then stops at the best
        design it evaluated (``Optimum.stopped`` says so); the seeds' evaluations come on top.
        Default: no limit for 3 moving joints, ``NR_EVALUATIONS`` for more (an exact design of
        a 4R arm with wide ranges costs 10-60 s).
    progress : callable, optional
        Called with a line of text at each stage and exact evaluation.

    Returns
    -------
    Optimum
    """
    from ftw.measure.exact import exact_areas
    from ftw.measure.gradient import check_gradient_arm

    check_arm(arm)
    objective = check_choice(objective, OBJECTIVES, "objective")
    symmetric, links = _check_options(symmetric, links, link_bounds, progress, "a function of a line of text")
    check_gradient_arm(arm, links)
    failures = failure_set(arm, failures)
    bounds = check_link_bounds(arm, link_bounds) if links else None
    budget_text = "the budget asked for"
    if evaluations is None:
        evaluations = None if arm.moving == 3 else NR_EVALUATIONS
        budget_text = "the default budget for arms of more than 3 joints"
    else:
        evaluations = check_integer(evaluations, "evaluations", minimum=1, maximum=100_000)
    say = progress if progress is not None else (lambda line: None)
    load_kernel(arm)  # hundreds of exact designs: loaded once, before any worker forks
    problem = _Problem(arm, symmetric, failures, bounds)
    goal = _Area(objective)
    scored = []
    grid_seeded = arm.moving > 3  # frozen joints fold into links: 3 moving joints are a 3R arm
    if grid_seeded:
        say(f"ranking about {GRID_SEED_DESIGNS:,} symmetric designs by grid areas ({GRID_SEED_RESOLUTION}²)")
        ranked = _grid_seeds(problem, objective, workers)
        say(f"the grid's best {GRID_SEEDS_EXACT}, exact")
    else:
        ranked = problem.seeds()
        say(f"{len(ranked)} seeding designs, exact")
    # 3 joints: every seed; more: the grid's best few, and the next few while none resolves.
    batch = GRID_SEEDS_EXACT if grid_seeded else len(ranked)
    for start in range(0, len(ranked), batch):
        seeds = ranked[start : start + batch]
        for x, found in zip(seeds, _evaluate_many(problem, seeds, workers), strict=True):
            if found is not None:
                scored.append((goal(found[0]), tuple(x)))
        if scored:
            break
    if not scored:
        raise BoundaryError("no design of the seeding lattice resolves exactly")
    scored.sort(reverse=True)
    best_value, best_x = scored[0][0], np.array(scored[0][1])
    stopped = None
    solves = SEEDS if symmetric or grid_seeded else ASYMMETRIC_SOLVES
    for value, start in scored[:solves]:
        say(f"local solve (SLSQP) from {objective} = {value:.6f}")
        first = _off_lattice(problem, start) if grid_seeded else start
        x, ran_out = _solve(problem, first, goal, budget=evaluations, progress=say)
        reached = _reached(problem, goal, x)
        if not grid_seeded and not ran_out and reached <= value + 1e-12:
            # Stuck on its lattice seed: equal links given equal limits sit on a kink of the
            # area (an equal-link 3R arm's asymmetric solve ended below the symmetric optimum).
            say("the solve did not leave its lattice seed: again from a little off it")
            again, short = _solve(
                problem, _off_lattice(problem, start), goal, budget=evaluations, progress=say
            )
            if (retried := _reached(problem, goal, again)) > reached:
                x, ran_out, reached = again, short, retried
        if reached > best_value:
            best_value, best_x = reached, x
        if ran_out:
            stopped = (
                f"the local solve stopped after {evaluations} exact evaluation"
                f"{'' if evaluations == 1 else 's'} ({budget_text}); "
                "this is the best design evaluated"
            )
    spent = 0
    if not symmetric and arm.moving == 3:
        # Asymmetric limits contain the symmetric ones: their optimum is one more start, and the
        # answer is never below it (an equal-link arm's symmetric optimum sits on a kink, where
        # the asymmetric solves from the lattice ended 5e-6 below it).
        say("the symmetric optimum, as one more start")
        inner = maximise_area(
            arm, objective=objective, failures=failures, links=links, link_bounds=link_bounds,
            workers=workers, evaluations=evaluations, progress=progress,
        )  # fmt: skip
        spent = inner.evaluations
        start = _as_variables(problem, inner)
        budget = (
            SYMMETRIC_START_EVALUATIONS
            if evaluations is None
            else min(evaluations, SYMMETRIC_START_EVALUATIONS)
        )
        x, _ = _solve(problem, start, goal, budget=budget, progress=say)
        for candidate in (start, x):
            if (reached := _reached(problem, goal, candidate)) > best_value:
                best_value, best_x = reached, candidate
    best_arm = problem.arm_at(best_x)
    limits = _to_limits(problem, best_x, best_arm)
    areas = exact_areas(best_arm, limits, failures=failures, boundaries=False)
    value = float(getattr(areas, objective))
    return Optimum(
        best_arm,
        limits,
        objective,
        value,
        areas,
        problem.evaluations + spent,
        min(solves, len(scored)),
        stopped,
    )


def _as_variables(problem: _Problem, optimum: Optimum) -> np.ndarray:
    """An optimum's design as the variables x of an asymmetric ``problem`` (links too if free)."""
    x = limits_array(optimum.limits, optimum.arm).T.ravel()  # [lower..., upper...]
    if problem.link_bounds is not None:
        x = np.concatenate([x, optimum.arm.links])
    return np.asarray(x, dtype=float)


def _reached(problem: _Problem, goal, x) -> float:
    """The objective at design x, or -inf where x is infeasible or does not resolve."""
    found = problem.evaluate(x)
    return goal(found[0]) if found is not None and problem.feasible(x) else -math.inf


def _grid_seeds(problem: _Problem, objective: str, workers=None) -> np.ndarray:
    """The best designs of a symmetric lattice by grid areas: the seeds of an arm of n > 3 joints.

    About ``GRID_SEED_DESIGNS`` designs (Δθ from the largest the physical limits allow down, evenly,
    on every joint) in one grid sweep at ``GRID_SEED_RESOLUTION``; the ``GRID_SEEDS_RANKED`` with
    the largest grid ``objective`` are returned, best first (as the problem's variables:
    :func:`_with_links`), to be evaluated exactly a few at a time until one resolves.  The grid only chooses
    where the exact solve starts.
    """
    result = _grid_seed_sweep(problem, workers)
    score = result.areas[:, 1 if objective == "AF" else 0]
    half = np.radians(result.designs[np.argsort(-score, kind="stable")[:GRID_SEEDS_RANKED]])
    return _with_links(problem, half)


def _grid_seed_sweep(problem: _Problem, workers=None):
    """The grid sweep that seeds an arm of n > 3 joints (:func:`_grid_seeds`, :func:`_grid_front`).

    About ``GRID_SEED_DESIGNS`` symmetric designs, Δθ from the largest the physical limits allow
    down, evenly, on every joint, at ``GRID_SEED_RESOLUTION``.
    """
    from ftw.sweep import Lattice, sweep

    arm = problem.arm
    per_joint = max(2, int(round(GRID_SEED_DESIGNS ** (1.0 / problem.n))))
    nominal = np.asarray(arm.nominal, dtype=float)
    room = np.minimum(np.minimum(nominal - arm.lower, arm.upper - nominal), math.pi)
    axes = [np.round(np.degrees(np.linspace(0.0, r, per_joint + 1)[1:]), 9) for r in room]
    lattice = Lattice(*axes)
    return sweep(arm, lattice, resolution=GRID_SEED_RESOLUTION, failures=problem.failures, workers=workers)


def _with_links(problem: _Problem, half) -> np.ndarray:
    """Designs x of symmetric half-widths (k, n), as the problem's variables.

    θ* ∓ them where asymmetric; the arm's links (within their bounds) appended where they are
    variables too.
    """
    nominal = np.asarray(problem.arm.nominal, dtype=float)
    return problem.with_start_links(
        half if problem.symmetric else np.concatenate([nominal - half, nominal + half], axis=1)
    )


def _off_lattice(problem: _Problem, x) -> np.ndarray:
    """Design x with each joint j's range about θ* shrunk by ``GRID_SEED_JITTER`` j / n.

    A lattice gives joints of equal links equal limits, where boundary circles of different
    regions coincide and the area has a kink (SLSQP started on one did not move): the local solve
    of an arm of n > 3 joints starts a little off its lattice seed.
    """
    n = problem.n
    shrink = 1.0 - GRID_SEED_JITTER * np.arange(1, n + 1) / n
    x = np.array(x, dtype=float)
    if problem.symmetric:
        x[:n] = x[:n] * shrink
    else:
        nominal = np.asarray(problem.arm.nominal, dtype=float)
        x[:n] = nominal - (nominal - x[:n]) * shrink
        x[n : 2 * n] = nominal + (x[n : 2 * n] - nominal) * shrink
    return x


def _evaluate_share(problem: _Problem, designs):
    """Evaluations of some designs in one process: (designs, evaluations spent, evaluations)."""
    before = problem.evaluations
    found = [problem.evaluate(x) for x in designs]
    return designs, problem.evaluations - before, found


def _evaluate_many(problem: _Problem, designs, workers=None) -> list:
    """``problem.evaluate`` of every design, shared between processes; each kept in its cache."""
    from ftw._pool import worker_pool

    designs = [np.asarray(x, dtype=float) for x in designs]
    # At least 8 designs a process (one for arms of more joints, whose designs cost seconds).
    workers = check_workers(workers, work=max(1, len(designs) // (8 if problem.n == 3 else 1)))
    if workers == 1:
        return [problem.evaluate(x) for x in designs]
    with worker_pool(workers) as pool:
        return _in_shares(pool, workers, _evaluate_share, problem, designs)[1]


def _in_shares(pool, workers: int, function, problem: _Problem, items):
    """``function(problem, share)`` on interleaved shares of ``items`` in ``pool``, taken back here.

    ``function`` returns (designs, evaluations spent, each design's evaluation), as
    :func:`_evaluate_share` and :func:`_solve_targets` do; returns (designs, evaluations) in the
    order of ``items``, the evaluations counted and kept in ``problem``.
    """
    shares = [items[w::workers] for w in range(workers) if items[w::workers]]
    designs, values = [None] * len(items), [None] * len(items)
    for w, (solved, spent, found) in enumerate(pool.map(function, [problem] * len(shares), shares)):
        _remember_all(problem, spent, solved, found)
        designs[w::workers], values[w::workers] = solved, found
    return designs, values


def _remember_all(problem: _Problem, spent: int, designs, found) -> None:
    """What another process spent and evaluated, counted and kept in this process's ``problem``."""
    problem.evaluations += spent
    for x, value in zip(designs, found, strict=True):
        problem.remember(x, value)


class _Share:
    """A0/A0max and its gradient (A0max moves with free links)."""

    def __call__(self, values):
        return values["A0"] / values["A0max"]

    def gradient(self, values, grads):
        a0, a0max = values["A0"], values["A0max"]
        return (grads["A0"] * a0max - a0 * grads["A0max"]) / (a0max * a0max)


class _Ratio:
    """AF/A0 and its gradient (quotient rule)."""

    def __call__(self, values):
        return values["AF"] / values["A0"] if values["A0"] > 0 else 0.0

    def gradient(self, values, grads):
        a0, af = values["A0"], values["AF"]
        if a0 <= 0:
            return np.zeros_like(grads["A0"])
        return (grads["AF"] * a0 - af * grads["A0"]) / (a0 * a0)


@dataclasses.dataclass
class ExactFront:
    """The continuous Pareto front of (A0/A0max, AF/A0): one design per point."""

    arm: Arm
    lower: np.ndarray  # (k, n) degrees
    upper: np.ndarray
    symmetric: bool
    A0: np.ndarray
    AF: np.ndarray
    A0max: float | np.ndarray  # one value, or one per design when the links are free
    evaluations: int
    lattice: object = dataclasses.field(default=None, repr=False)  # the seeding SweepResult
    links: np.ndarray | None = None  # (k, n) metres, when the links were variables too

    @property
    def objectives(self) -> np.ndarray:
        """(k, 2) A0/A0max and AF/A0."""
        return _ratios(self.A0, self.AF, self.A0max)

    @property
    def hypervolume(self) -> float:
        """Area dominated by the front above the origin (as ftw.optimize.hypervolume)."""
        from ftw.optimize import hypervolume

        return hypervolume(self.objectives)

    def columns(self) -> dict[str, np.ndarray]:
        """Design columns (lower1.., upper1.., d1.. where symmetric) and the areas and ratios."""
        n = self.arm.n
        out = {f"lower{j + 1}": self.lower[:, j] for j in range(n)}
        out.update({f"upper{j + 1}": self.upper[:, j] for j in range(n)})
        if self.symmetric:
            out.update({f"d{j + 1}": (self.upper[:, j] - self.lower[:, j]) / 2 for j in range(n)})
        if self.links is not None:
            out.update({f"link{j + 1}": self.links[:, j] for j in range(n)})
            out["A0max"] = np.broadcast_to(self.A0max, self.A0.shape)
        objectives = self.objectives
        out.update(
            {"A0": self.A0, "AF": self.AF, "A0_over_A0max": objectives[:, 0], "AF_over_A0": objectives[:, 1]}
        )
        return out

    def to_csv(self) -> str:
        """The front as CSV text (degrees, m²)."""
        columns = self.columns()
        lines = [",".join(columns)]
        for k in range(len(self.A0)):
            lines.append(",".join(f"{columns[c][k]:.10g}" for c in columns))
        return "\n".join(lines) + "\n"


_DESIGN_COLUMN = re.compile(r"(lower|upper|d)(\d+)$")  # a front CSV's design columns: lower1, d2, ...


def read_front(path, arm: Arm, *, failures=None, argument: str = "front") -> ExactFront:
    """An exact front from the CSV that :meth:`ExactFront.to_csv` wrote (``ftw optimize ... --out``).

    The designs' limits (degrees) and areas are read back as written; A0max is the arm's.  Only
    the ratio columns are needed (``A0_over_A0max``, ``AF_over_A0``); a front without design or
    area columns (written by another tool) gets them from the ratios where it can, NaN otherwise.
    A front with them is checked against ``arm`` and ``failures`` (default the arm's): one of its
    designs is evaluated exactly (:func:`_check_front_arm`).

    Raises
    ------
    FtwInputError
        Naming ``argument``, if the file cannot be read or has no front in it.
    """
    import csv
    from pathlib import Path

    check_arm(arm)
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise FtwInputError(argument, f"expected the path of a front CSV, got {path!r}")
    path = Path(path)
    if path.is_dir():
        raise FtwInputError(
            argument, f"{path} is a folder; give the CSV of ftw optimize --objective front --out"
        )
    text = read_user_text(path, argument)
    try:
        reader = csv.DictReader(text.splitlines())
        fields = reader.fieldnames or []
    except csv.Error:
        fields = []
    if "pareto" in fields:  # outside the try below: FtwInputError is a ValueError
        raise FtwInputError(
            argument,
            f"{path} is a sweep (ftw sweep), not a front; give the CSV of ftw optimize --objective front",
        )
    try:
        rows = list(reader)
        ratios = np.array([[float(r["A0_over_A0max"]), float(r["AF_over_A0"])] for r in rows], dtype=float)
    except (KeyError, ValueError, TypeError, csv.Error):
        raise FtwInputError(
            argument, f"{path} is not a front CSV of ftw optimize (columns A0_over_A0max, AF_over_A0)"
        ) from None
    if not len(ratios):
        raise FtwInputError(argument, f"{path} has no designs")
    joints = {int(m.group(2)) for m in map(_DESIGN_COLUMN.match, reader.fieldnames) if m}
    if joints and joints != set(range(1, arm.n + 1)):
        raise FtwInputError(
            argument,
            f"{path} is a front of a {max(joints)}-joint arm (columns lower1..., upper1...); "
            f"this arm has {arm.n} joints",
        )
    bad = np.flatnonzero(
        ~(np.isfinite(ratios).all(axis=1) & (ratios >= 0).all(axis=1) & (ratios <= 1).all(axis=1))
    )
    if len(bad):
        raise FtwInputError(
            argument,
            f"{path}, design {bad[0] + 1}: A0_over_A0max and AF_over_A0 must be numbers in [0, 1], "
            f"got {ratios[bad[0]].tolist()}",
        )

    def column(name):
        try:
            return np.array([float(r[name]) for r in rows], dtype=float)
        except (KeyError, ValueError, TypeError):
            return np.full(len(rows), np.nan)

    n = arm.n
    lower = np.stack([column(f"lower{j + 1}") for j in range(n)], axis=1)
    upper = np.stack([column(f"upper{j + 1}") for j in range(n)], axis=1)
    links = None
    a0max = exact_a0max(arm)
    if rows and "link1" in rows[0]:  # a co-designed front: each design its own links and A0max
        links = np.stack([column(f"link{j + 1}") for j in range(n)], axis=1)
        a0max = column("A0max")
        a0max = np.where(np.isfinite(a0max), a0max, column("A0") / ratios[:, 0])
    a0 = column("A0")
    a0 = np.where(np.isfinite(a0), a0, ratios[:, 0] * a0max)
    af = column("AF")
    af = np.where(np.isfinite(af), af, ratios[:, 1] * a0)
    written = np.isfinite(column("A0"))
    if written.any() and not np.allclose((a0 / a0max)[written], ratios[written, 0], rtol=1e-6, atol=1e-12):
        raise FtwInputError(
            argument,
            f"{path} was written for another arm: its A0 / A0max differs from its A0_over_A0max "
            f"with this arm's A0max {exact_a0max(arm):.6f} m²",
        )
    symmetric = bool(rows and "d1" in rows[0])
    _check_front_arm(path, arm, failure_set(arm, failures), lower, upper, links, a0, af, written, argument)
    return ExactFront(arm, lower, upper, symmetric, a0, af, a0max, 0, links=links)


def _check_front_arm(path, arm: Arm, failures, lower, upper, links, a0, af, written, argument) -> None:
    """Refuse a front written for another arm or failure set, by its designs.

    Each design's limits must lie within this arm's physical limits (and, with link columns, its
    links must sum to this arm's reach); then the design with the narrowest ranges is evaluated
    exactly (milliseconds for 3R, about a second for 4R) and its A0 and AF must be the file's.
    Designs without limit columns (a front from another tool) are not checked, and designs without
    area columns only by their limits and links.
    """
    from ftw.measure.exact import exact_areas

    # The limits and links of every design that has them are checked; the areas of those written.
    rows = np.flatnonzero(np.isfinite(lower).all(axis=1) & np.isfinite(upper).all(axis=1))
    if not len(rows):
        return
    another = f"{path} was written for another arm or failure set"
    low, high = np.degrees(arm.lower), np.degrees(arm.upper)
    reversed_ = rows[(lower[rows] > upper[rows]).any(axis=1)]
    if len(reversed_):
        k = reversed_[0]
        j = int(np.argmax(lower[k] > upper[k]))
        raise FtwInputError(
            argument,
            f"{path}, design {k + 1}: joint {j + 1}'s lower limit {lower[k, j]:g} is above its upper "
            f"limit {upper[k, j]:g} (degrees)",
        )
    outside = rows[((lower[rows] < low - 1e-6) | (upper[rows] > high + 1e-6)).any(axis=1)]
    if len(outside):
        raise FtwInputError(argument, f"{another}: design {outside[0] + 1}'s limits lie outside this arm's")
    if links is not None:
        bad = rows[~((links[rows] > 0) & np.isfinite(links[rows])).all(axis=1)]
        if len(bad):
            raise FtwInputError(
                argument,
                f"{path}, design {bad[0] + 1}: its links must be positive lengths in metres, "
                f"got {links[bad[0]].tolist()}",
            )
        reach = float(np.sum(arm.links))
        off = rows[np.abs(np.sum(links[rows], axis=1) - reach) > 1e-6 * reach]
        if len(off):
            raise FtwInputError(
                argument, f"{another}: design {off[0] + 1}'s links do not sum to this arm's reach {reach:g} m"
            )
    rows = rows[written[rows]]
    if not len(rows):
        return
    k = rows[np.argmin(np.sum(upper[rows] - lower[rows], axis=1))]
    try:
        checked = (
            arm
            if links is None
            else Arm(arm.name, links[k], arm.lower, arm.upper, arm.nominal, arm.failures, arm.tolerate)
        )
        found = exact_areas(
            checked, Limits.from_degrees(checked, lower[k], upper[k]), failures=failures, boundaries=False
        )
    except BoundaryError:
        return  # not resolved exactly here: nothing to compare
    except FtwInputError as error:  # the design itself is not one ftw can evaluate
        raise FtwInputError(argument, f"{path}, design {k + 1}: {error.message}") from None
    if not np.allclose([found.A0, found.AF], [a0[k], af[k]], rtol=1e-6, atol=1e-9):
        raise FtwInputError(
            argument,
            f"{another}: design {k + 1} has A0 {a0[k]:.6f}, AF {af[k]:.6f} m² in the file but "
            f"{found.A0:.6f}, {found.AF:.6f} m² on this arm with F = {{{', '.join(map(str, failures))}}}",
        )


def lattice_front(arm: Arm, failures=None, workers=None, *, lattice=None):
    """The exact default lattice (5°) of symmetric limits and its Pareto designs.

    Returns (half-widths of the Pareto designs (k, n) in radians, their (k, 2) ratios, the whole
    SweepResult): the seeds of :func:`exact_front`.  ``lattice`` reuses a sweep already made.
    """
    from ftw.sweep import Lattice, sweep

    failures = failure_set(arm, failures)
    result = lattice
    if result is None:
        result = sweep(arm, Lattice.for_arm(arm), method="exact", failures=failures, workers=workers)
    objectives = result.objectives
    keep = result.pareto & np.isfinite(objectives).all(axis=1)
    return np.radians(result.designs[keep]), objectives[keep], result


def _with_scattered(problem: _Problem, seeds, objectives, workers=None):
    """The front's seeds and their ratios with the non-dominated scattered designs added.

    Asymmetric limits need not be centred on θ* (:meth:`_Problem.scattered`): its designs are
    evaluated exactly and the Pareto designs of both sets seed the front.
    """
    extra = problem.with_start_links(problem.scattered(SCATTERED_SEEDS))
    found = _evaluate_many(problem, extra, workers)
    rows = [k for k, f in enumerate(found) if f is not None]
    values = [found[k][0] for k in rows]
    ratios = _ratios([v["A0"] for v in values], [v["AF"] for v in values], [v["A0max"] for v in values])
    return _pareto_seeds(seeds, objectives, extra[rows], ratios)


def _pareto_seeds(seeds, objectives, designs, ratios):
    """The Pareto designs of the seeds and some more designs, with their (k, 2) ratios."""
    designs = np.concatenate([seeds, designs])
    ratios = np.concatenate([np.asarray(objectives, dtype=float).reshape(-1, 2), ratios])
    keep = pareto_mask(ratios)
    return designs[keep], ratios[keep]


def _shared_progress(progress, first_share: int, second_share: int):
    """Two ``progress(done, total)`` callbacks that report two jobs as one (None, None if none).

    The total is fixed (the shares' sum) and each job's (done, total) is scaled into its share,
    so that a bar sized by the first call runs once from 0 to the end.
    """
    if progress is None:
        return None, None
    whole = first_share + second_share

    def first(done, total):
        progress(round(done * first_share / max(total, 1)), whole)

    def second(done, total):
        progress(first_share + round(done * second_share / max(total, 1)), whole)

    return first, second


def _with_front(problem: _Problem, front: ExactFront, seeds, objectives):
    """The seeds and their ratios with the designs of another front (symmetric, say) added."""
    variables = [np.radians(front.lower), np.radians(front.upper)]
    if front.links is not None:
        variables.append(front.links)
    return _pareto_seeds(seeds, objectives, np.concatenate(variables, axis=1), front.objectives)


def _grid_front(problem: _Problem, points: int, workers=None, *, lattice=None):
    """Seeds of the exact front of an arm of n > 3 joints, from a grid sweep's front.

    The lattice of :func:`_grid_seed_sweep` is swept once; of its Pareto designs (by grid areas), ``points``
    spread evenly along the front's length are evaluated exactly (``workers`` processes), and
    those that resolve and are not dominated (by exact areas) are the seeds.  Returns
    (half-widths (k, n) in radians, their exact (k, 2) ratios, the grid SweepResult): the grid
    only chooses where the solves start.
    """
    if lattice is None:
        lattice = _grid_seed_sweep(problem, workers)
    objectives = lattice.objectives
    on_front = np.flatnonzero(lattice.pareto & np.isfinite(objectives).all(axis=1))
    on_front = on_front[np.argsort(objectives[on_front, 0], kind="stable")]
    x, y = objectives[on_front, 0], objectives[on_front, 1]
    length = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    picks = np.unique([int(np.argmin(np.abs(length - u))) for u in np.linspace(0.0, length[-1], points)])
    half = np.radians(lattice.designs[on_front[picks]])
    found = _evaluate_many(problem, _with_links(problem, half), workers)  # with gradients, for the solves
    resolved = np.array([f is not None for f in found])
    if not resolved.any():
        raise BoundaryError("no design of the grid sweep's front resolves exactly")
    half, ratios = half[resolved], _ratio_points([f for f in found if f is not None])
    keep = pareto_mask(ratios)
    return half[keep], ratios[keep], lattice


def front_budget(arm: Arm, evaluations=None) -> int | None:
    """Exact evaluations allowed to each front point's solve: ``evaluations``, or the default.

    No limit for 3 joints, ``NR_FRONT_EVALUATIONS`` for more (also what keys a front's file).
    """
    if evaluations is None:
        return None if arm.moving == 3 else NR_FRONT_EVALUATIONS
    return check_integer(evaluations, "evaluations", minimum=1, maximum=100_000)


def exact_front(
    arm: Arm,
    *,
    points: int = 50,
    symmetric: bool = True,
    failures=None,
    workers=None,
    progress=None,
    links: bool = False,
    link_bounds=None,
    lattice=None,
    refine: int = 0,
    evaluations: int | None = None,
) -> ExactFront:
    """The exact Pareto front by the ε-constraint method on exact areas and gradients.

    ``points`` targets are spread evenly along the length of the exact 5° lattice's front in the
    plane of (A0/A0max, AF/A0) (:func:`_front_targets`).  Where the front is flat, SLSQP maximises
    AF/A0 subject to A0/A0max ≥ t; where it is steep, A0/A0max subject to AF/A0 ≥ t; each from the
    best lattice design meeting its bound or the previous target's solution.  A solution is kept
    only if it is no worse than its start.  The lattice's Pareto designs then compete with the
    solutions: the front is the non-dominated set of both, so it holds lattice designs too where no
    solve beat them, and no lattice design dominates any of its points.

    An arm of more than 3 joints has no exact 5° lattice to seed from (an exact 4R design costs
    0.2-20 s): :func:`_grid_front` seeds it from a grid sweep's front, and each solve has a budget
    of exact evaluations.

    Parameters
    ----------
    arm : Arm
        Any number of joints, one locking at a time.
    points : int
        Targets along the front (solves; the front also keeps the lattice's undominated designs).
    symmetric : bool
        θ* ± Δθ or asymmetric limits.
    failures : sequence of int, optional
    workers : int, optional
        Processes for the seeding lattice, the two chains of targets, the refining rounds and the
        designs between neighbours (default every core).  The designs and areas do not depend on
        it; the count of evaluations may, by what each process's cache saves.
    progress : callable, optional
        Called with (done, total) as targets finish: after each with one process, after each chain
        with two, after each refining round.
    links : bool
        Co-design: the link lengths are variables too, their sum kept at the arm's reach (within
        ``link_bounds``, default 5 % to 90 % of the reach each).  Each design is then normalised by
        its own A0max; the seeds are the lattice designs on the arm's own links.
    link_bounds : (n, 2) array or a (min, max) pair, metres, optional
    lattice : SweepResult, optional
        The exact 5° lattice of :func:`lattice_front` (for more than 3 joints, the grid sweep of
        :func:`_grid_front`), if already computed.
    refine : int
        Solves added where the front found so far leaves most area undominated: in rounds, the
        largest gaps between neighbouring points of its staircase ((x2 - x1)(y1 - y2)) each get a
        target halfway, started from the neighbour that meets its bound; then ``FILL`` (3) designs
        evenly between each two neighbours are evaluated and compete too (most of a refined front's
        points are these; :func:`_refine_front`).

    evaluations : int, optional
        At most this many exact evaluations in each point's solve, which then keeps the best
        design meeting its bound (never worse than its start).  Default: no limit for 3 joints,
        ``NR_FRONT_EVALUATIONS`` for more.

    Returns
    -------
    ExactFront
    """
    check_arm(arm)
    points = check_integer(points, "points", minimum=2, maximum=2000)
    refine = check_integer(refine, "refine", minimum=0, maximum=20000)
    from ftw.measure.gradient import check_gradient_arm

    symmetric, links = _check_options(symmetric, links, link_bounds, progress, "a function of (done, total)")
    check_gradient_arm(arm, links)
    failures = failure_set(arm, failures)
    from ftw.sweep import SweepResult

    if lattice is not None and not isinstance(lattice, SweepResult):
        raise FtwInputError("lattice", f"expected the SweepResult of ftw.sweep, got {type(lattice).__name__}")
    evaluations = front_budget(arm, evaluations)
    bounds = check_link_bounds(arm, link_bounds) if links else None
    load_kernel(arm)  # thousands of exact designs: loaded once, before any worker forks
    problem = _Problem(arm, symmetric, failures, bounds, normalise=True)
    problem.budget = evaluations
    if arm.moving == 3:  # frozen joints fold into links: 3 moving joints are a 3R arm
        seeds, seed_objectives, lattice = lattice_front(arm, failures, workers, lattice=lattice)
    else:
        seeds, seed_objectives, lattice = _grid_front(problem, points, workers, lattice=lattice)
    seeds = _with_links(problem, seeds)
    before = 0  # evaluations of the symmetric front an asymmetric one starts from
    if not symmetric and arm.moving == 3:
        seeds, seed_objectives = _with_scattered(problem, seeds, seed_objectives, workers)
        # Symmetric limits are asymmetric ones: the symmetric front's designs seed and compete,
        # so that no point of it dominates a point of this front (hostile review: with 5 points,
        # two symmetric points were dominated by none of the asymmetric front's).
        first, progress = _shared_progress(progress, points, points + refine)
        inner = exact_front(
            arm, points=points, failures=failures, links=links, link_bounds=link_bounds, workers=workers,
            progress=first, lattice=lattice, evaluations=evaluations,
        )  # fmt: skip
        seeds, seed_objectives = _with_front(problem, inner, seeds, seed_objectives)
        before = inner.evaluations
    fixed = start_links = None
    if bounds is not None:
        start_links = seeds[0, problem.size :]
        fixed = _Problem(problem.arm_at(seeds[0]), symmetric, failures)  # the seeds' links, held
        fixed.budget = evaluations
    targets = _front_targets(seed_objectives, points)
    # Each chain runs with its bound loosening, so that the previous solution always meets the next
    # bound and starts it: steep targets from the knee down (AF/A0 falling), flat ones from the far
    # end back (A0/A0max falling).  Neither chain starts from the other's designs: with two
    # processes they run side by side (the same designs as one after the other).
    chains = [
        sorted((target for target in targets if target[0] == kind), key=lambda target: -target[1])
        for kind in ("AF", "A0")
    ]
    chains = [chain for chain in chains if chain]
    job = _FrontChain(problem, fixed, start_links, seeds, seed_objectives)
    designs = []
    total = len(targets) + refine
    for found in _map_chains(job, chains, workers, progress, total):
        designs += found
    # The lattice's own Pareto designs compete too: whatever SLSQP's tolerance on a bound, no
    # lattice design dominates a point of the front.
    designs += [seed for seed in seeds if problem.evaluate(seed) is not None]
    if refine:
        report = None if progress is None else (lambda done, _: progress(len(targets) + done, total))
        designs += _refine_front(problem, designs, refine, workers, report)
        if progress is not None:
            progress(total, total)  # also when the rounds ran out of gaps early
    limits = np.array([problem.limits(x) for x in designs])
    values = [problem.evaluate(x)[0] for x in designs]
    a0 = np.array([v["A0"] for v in values])
    af = np.array([v["AF"] for v in values])
    a0max = np.array([v["A0max"] for v in values])
    objectives = _ratios(a0, af, a0max)
    keep = pareto_mask(objectives)
    variables = np.array(designs)
    _, first = np.unique(np.round(variables, 12), axis=0, return_index=True)
    once = np.zeros(len(limits), dtype=bool)
    once[first] = True  # two targets can end at one design: keep it once
    keep &= once
    chosen = np.flatnonzero(keep)[np.argsort(-objectives[keep, 0])]
    return ExactFront(
        arm,
        np.degrees(limits[chosen, :, 0]),
        np.degrees(limits[chosen, :, 1]),
        symmetric,
        a0[chosen],
        af[chosen],
        a0max[chosen] if bounds is not None else problem.a0max,
        before + problem.evaluations + (fixed.evaluations if fixed is not None else 0),
        lattice,
        links=None if bounds is None else variables[chosen][:, problem.size :],
    )


class _FrontChain:
    """One chain of front targets, each solve started from the previous one's design where it helps.

    Called on a list of (kind, t) targets of one kind; returns (designs, evaluations spent by the
    problem and by the fixed-links problem, each design's evaluation), so that a chain can run in a
    worker process and its designs need no evaluation again.
    """

    def __init__(self, problem, fixed, start_links, seeds, seed_objectives):
        self.problem, self.fixed, self.start_links = problem, fixed, start_links
        self.seeds, self.seed_objectives = seeds, seed_objectives

    def __call__(self, chain, progress=None):
        problem, fixed, seeds, seed_objectives = self.problem, self.fixed, self.seeds, self.seed_objectives
        before = (problem.evaluations, fixed.evaluations if fixed is not None else 0)
        ratio, share = _Ratio(), _Share()
        designs, previous = [], None
        for kind, t in chain:
            column = 0 if kind == "A0" else 1
            feasible = seed_objectives[:, column] >= t - 1e-12
            start = seeds[feasible][np.argmax(seed_objectives[feasible, 1 - column])]
            objective, bound = _roles(kind, ratio, share)
            if (
                previous is not None
                and _value(problem, previous, bound) >= t - 1e-12
                and _value(problem, previous, objective) > _value(problem, start, objective)
            ):
                start = previous  # the previous target's design meets this bound too, and is better
            x = _front_point(problem, kind, t, start, ratio, share)
            if fixed is not None and x is start and np.allclose(start[problem.size :], self.start_links):
                # Free links found nothing better from here; the seed's own links are a co-design
                # too: what the limits alone reach competes for the front (the chain goes on from x).
                limits_only = _front_point(fixed, kind, t, start[: problem.size], ratio, share)
                designs.append(np.concatenate([limits_only, self.start_links]))
            previous = x
            designs.append(x)
            if progress is not None:
                progress(1)
        spent = (
            problem.evaluations - before[0],
            (fixed.evaluations if fixed is not None else 0) - before[1],
        )
        return designs, spent, [problem.evaluate(x) for x in designs]


def _map_chains(job: _FrontChain, chains, workers, progress, total):
    """Run each chain of front targets (on two processes when there are two and ``workers`` allows)."""
    from ftw._pool import worker_pool

    done = 0

    def advance(count):
        nonlocal done
        done += count
        if progress is not None:
            progress(done, total)

    workers = check_workers(workers, work=len(chains))
    if workers == 1:
        return [job(chain, advance)[0] for chain in chains]
    results = [None] * len(chains)
    with worker_pool(workers) as pool:
        futures = {pool.submit(job, chain): k for k, chain in enumerate(chains)}
        for future in concurrent.futures.as_completed(futures):
            k = futures[future]
            designs, spent, found = future.result()
            _remember_all(job.problem, spent[0], designs, found)
            if job.fixed is not None:
                job.fixed.evaluations += spent[1]
            results[k] = designs
            advance(len(chains[k]))
    return results


def _solve_targets(problem: _Problem, targets):
    """Independent front targets [(kind, t, start)] in one process, as :func:`_evaluate_share` returns."""
    before = problem.evaluations
    ratio, share = _Ratio(), _Share()
    designs = [_front_point(problem, kind, t, start, ratio, share) for kind, t, start in targets]
    return designs, problem.evaluations - before, [problem.evaluate(x) for x in designs]


def _gap_target(problem: _Problem, left, right, x, y):
    """(kind, t, start) halfway across the staircase gap between front designs ``left`` and ``right``.

    ``x``, ``y``: their (A0/A0max, AF/A0), x rising.  A flat gap bounds A0/A0max, a steep one AF/A0;
    the start is the neighbour that meets the bound, or the design halfway between the two when that
    meets it too and is better.
    """
    ratio, share = _Ratio(), _Share()
    if abs(y[0] - y[1]) > abs(x[1] - x[0]):
        kind, t, start = "AF", float(0.5 * (y[0] + y[1])), left
    else:
        kind, t, start = "A0", float(0.5 * (x[0] + x[1])), right
    objective, bound = _roles(kind, ratio, share)
    middle = 0.5 * (np.asarray(left) + np.asarray(right))
    if (
        problem.feasible(middle)
        and _value(problem, middle, bound) >= t
        and _value(problem, middle, objective) > _value(problem, start, objective)
    ):
        start = middle
    return kind, t, start


def _ratio_points(found) -> np.ndarray:
    """(k, 2) (A0/A0max, AF/A0) of evaluations (none of them None)."""
    values = [v[0] for v in found]
    return _ratios([v["A0"] for v in values], [v["AF"] for v in values], [v["A0max"] for v in values])


def _staircase(points) -> np.ndarray:
    """Indices of the non-dominated points, A0/A0max rising."""
    front = np.flatnonzero(pareto_mask(points))
    return front[np.argsort(points[front, 0], kind="stable")]


def _refine_front(problem: _Problem, designs, count: int, workers, progress) -> list:
    """``count`` more front points across the staircase's largest gaps, then designs between neighbours.

    A staircase of points leaves undominated, between neighbours (x1, y1) and (x2, y2), at most
    the rectangle (x2 - x1)(y1 - y2); in rounds of up to 16 (shared between the processes), the
    largest such gaps not solved across before each get a target at their middle
    (:func:`_gap_target`).  Each solve is never worse than its start.  Then
    :func:`_between_neighbours`.  The rounds end early when no gap is left to solve across.
    """
    from ftw._pool import worker_pool

    found = [problem.evaluate(x) for x in designs]
    kept = [x for x, v in zip(designs, found, strict=True) if v is not None]
    points = _ratio_points([v for v in found if v is not None])
    workers = check_workers(workers, work=2)
    added, done, tried = [], 0, set()
    pool_context = worker_pool(workers) if workers > 1 else contextlib.nullcontext()
    with pool_context as pool:
        while done < count:
            front = _staircase(points)
            x, y = points[front, 0], points[front, 1]
            gaps = np.diff(x) * -np.diff(y)
            targets = []
            for k in np.argsort(-gaps, kind="stable"):
                if len(targets) == min(16, count - done) or gaps[k] <= 1e-12:
                    break
                left, right = kept[front[k]], kept[front[k + 1]]
                pair = (tuple(np.round(left, 12)), tuple(np.round(right, 12)))
                if pair not in tried:  # solved across once already: what it found is in the front
                    tried.add(pair)
                    targets.append(_gap_target(problem, left, right, x[k : k + 2], y[k : k + 2]))
            if not targets:
                break
            solved, values = _solve_all(problem, targets, pool, workers)
            added += solved
            kept += [x for x, v in zip(solved, values, strict=True) if v is not None]
            points = np.concatenate([points, _ratio_points([v for v in values if v is not None])])
            done += len(targets)
            if progress is not None:
                progress(done, count)
    return added + _between_neighbours(problem, kept, points, workers)


def _solve_all(problem: _Problem, targets, pool, workers):
    """Solve independent targets (in ``pool`` when given): designs and evaluations in target order."""
    if pool is None:
        designs, _, values = _solve_targets(problem, targets)
        return designs, values
    return _in_shares(pool, workers, _solve_targets, problem, targets)


FILL = 3  # designs evaluated between each two neighbours of the refined front


def _between_neighbours(problem: _Problem, kept, points, workers) -> list:
    """``FILL`` designs evenly between each two neighbouring points of the front: evaluations only.

    ``kept``: designs, ``points`` their (A0/A0max, AF/A0).  Neighbours on a smooth stretch of the
    front are near each other in design space, and so are the optimal designs between them; these
    in-between designs cost one evaluation each (no solve) and compete for the front like every
    other (each a real design with exact areas).
    """
    front = _staircase(points)
    weights = np.arange(1, FILL + 1) / (FILL + 1)
    between = [
        (1 - w) * np.asarray(kept[a]) + w * np.asarray(kept[b])
        for a, b in zip(front[:-1], front[1:], strict=True)
        for w in weights
    ]
    between = [x for x in between if problem.feasible(x)]
    return [
        x for x, v in zip(between, _evaluate_many(problem, between, workers), strict=True) if v is not None
    ]


def _front_point(problem, kind: str, t: float, start, ratio, share):
    """One target of the front: SLSQP from ``start``; ``start`` itself unless the result is better.

    ``kind`` "A0": the most AF/A0 with A0/A0max >= t (where the front is flat); "AF": the most
    A0/A0max with AF/A0 >= t (where it is steep).  The bound holds to BOUND_SLACK.
    """
    objective, bound = _roles(kind, ratio, share)
    constraint = {
        "type": "ineq",
        "fun": lambda x: _bound_value(problem, x, bound) - t,
        "jac": lambda x: _objective_gradient(problem, x, bound),
    }
    x, _ = _solve(
        problem,
        start,
        objective,
        [constraint],
        iterations=SOLVE_ITERATIONS,
        budget=problem.budget,
        meets=lambda x: _value(problem, x, bound) >= t - BOUND_SLACK,
    )
    if (
        problem.evaluate(x) is None
        or not problem.feasible(x)
        or _value(problem, x, bound) < t - BOUND_SLACK
        or _value(problem, x, objective) < _value(problem, start, objective)
    ):
        return start  # never worse than where it started
    return x


def _roles(kind: str, ratio, share):
    """(objective, bound) of a front target: "A0" bounds A0/A0max and maximises AF/A0, "AF" the reverse."""
    return (ratio, share) if kind == "A0" else (share, ratio)


def _front_targets(objectives, points: int) -> list[tuple[str, float]]:
    """Where to put the front's points, each as a bound on the coordinate that changes least there.

    The points are equally spaced along the seed front's length in the plane of (A0/A0max, AF/A0).
    Spacing by length, not by A0/A0max alone, puts points where the front turns, and bounding the
    slower coordinate keeps each solve well posed: a bound on A0/A0max where the front is flat
    ("A0", maximise AF/A0), a bound on AF/A0 where it is steep ("AF", maximise A0).  The first
    target is the steep end's AF/A0 = its largest value (the knee of the front at AF = A0).
    """
    order = np.argsort(objectives[:, 0])
    x, y = objectives[order, 0], objectives[order, 1]
    if len(x) == 1:
        return [("A0", float(x[0]))] * points
    length = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    out = []
    for u in np.linspace(0.0, length[-1], points):
        k = int(min(np.searchsorted(length, u, side="right") - 1, len(x) - 2))
        w = 0.0 if length[k + 1] == length[k] else (u - length[k]) / (length[k + 1] - length[k])
        steep = abs(y[k + 1] - y[k]) > abs(x[k + 1] - x[k])
        if steep:
            out.append(("AF", float(y[k] + w * (y[k + 1] - y[k]))))
        else:
            out.append(("A0", float(x[k] + w * (x[k + 1] - x[k]))))
    return out


def _bound_value(problem, x, objective) -> float:
    """A ratio for a constraint: 0 (the worst) at an unresolved design, never -inf (SLSQP stops on it)."""
    found = problem.evaluate(x)
    return 0.0 if found is None else objective(found[0])


def _objective_gradient(problem, x, objective) -> np.ndarray:
    found = problem.evaluate(x)
    return np.zeros(len(x)) if found is None else objective.gradient(*found)


def _ratios(a0, af, a0max) -> np.ndarray:
    """(k, 2) A0/A0max and AF/A0 (0 where A0 = 0, the worst)."""
    a0, af = np.asarray(a0, dtype=float), np.asarray(af, dtype=float)
    return np.stack([a0 / a0max, np.where(a0 > 0, af / np.maximum(a0, 1e-300), 0.0)], axis=1)


def _value(problem, x, objective) -> float:
    found = problem.evaluate(x)
    return -math.inf if found is None else objective(found[0])
