"""Membership of workspace points in W0, Wi and WF (paper Eqs. 4-7 and the conditions of Sec. III).

Everything here rests on one exact computation, :func:`feasible_intervals`: for each point,
the set of angles θ_i at which joint i can be held while the other two joints, within given
limits, still reach the point.  That set is the projection onto axis i of the part of the
point's self-motion manifold that keeps the other joints within their limits.  It is a union of
intervals whose ends are found in closed form (where the arm left after locking joint i is
singular, n_Ji = 0, or where another joint reaches one of its limits), so no decision rests on
sampling the manifold.

* x ∈ W0 (Eq. 4) iff some θ1 ∈ [a1, ā1] is feasible with joints 2 and 3 in their artificial
  limits: the projection onto axis 1 of the manifold inside the artificial box is not empty.
* x ∈ Wi (Eq. 6) iff every θi ∈ [ai, āi] is feasible with the other joints within their
  *physical* limits: the projection covers [ai, āi].
* WF = W0 ∩ (∩_{i∈F} Wi) (Eq. 7).
"""

from __future__ import annotations

import dataclasses
import itertools
import os

import numpy as np

from ftw import _trig
from ftw._validation import (
    FtwInputError,
    check_arm,
    check_failures,
    check_finite_array,
    check_joint,
    check_points,
    n_joint_arm,
)
from ftw.kinematics import (
    _REACH,
    _as_complex,
    _chain_sum,
    _locked_branch_angles,
    _locked_joint_angles,
    _singular_angles_complex,
    chain_breakpoints,
    chain_strata,
    held_chain,
    strata_faces,
    two_link_chain_angles,
)
from ftw.robot import TWO_PI, Arm, Limits

__all__ = [
    "JointIntervals",
    "Membership",
    "feasible_intervals",
    "in_w0",
    "in_wi",
    "in_slice",
    "in_ws",
    "ws_lattice_counts",
    "region_name",
    "in_wf",
    "membership",
    "limits_array",
    "w0_distance_table",
    "wi_half_widths",
    "nearest_feasible",
    "explain_point",
    "failure_set",
    "ws_witness",
]

_TOL = 1e-10
_CHUNK = 16384
_PIECES_AT_ONCE = 200_000
MAX_MEMBERSHIP_JOINTS = 8
# A resultant below this fraction of Hadamard's bound on it may vanish identically: a shared root
# decides (_resultant_roots).
_VANISHING = 1e-10


def limits_array(limits, arm=None) -> np.ndarray:
    """(n, 2) radian array from a :class:`~ftw.robot.Limits` or an array of the same.

    A bare array is in radians, like :class:`~ftw.robot.Limits`; use
    :meth:`Limits.from_degrees <ftw.robot.Limits.from_degrees>` for degrees.
    """
    if isinstance(limits, Limits):
        if arm is not None and limits.arm.n != arm.n:
            raise FtwInputError("limits", f"limits for {limits.arm.n} joints given for {n_joint_arm(arm.n)}")
        if arm is not None and limits.arm is not arm:
            Limits(arm, limits.lower, limits.upper)  # limits made for another arm: check them on this one
        return limits.array
    array = check_finite_array(limits, "limits", shape=(-1 if arm is None else arm.n, 2))
    if arm is not None and not _within(arm, array):
        try:
            Limits(arm, array[:, 0], array[:, 1])  # raises, naming what is wrong
        except FtwInputError as error:  # named as the argument given: a bare array, in radians
            raise FtwInputError("limits", f"{error.message} (a bare limits array is in radians)") from None
    if (np.abs(array) > 2 * TWO_PI).any():
        from ftw._validation import warn

        warn(
            "limits: a bare limits array is in radians; values beyond ±4π look like degrees "
            "(use Limits.from_degrees)"
        )
    return array


def _within(arm: Arm, array) -> bool:
    """Whether a bare (n, 2) radian array is a box inside the arm's physical limits (fast path).

    A full turn may sit anywhere on a joint without limits (its physical box is θ* ± π).
    """
    lower, upper = array[:, 0], array[:, 1]
    inside = (lower >= arm.lower - 1e-9) & (upper <= arm.upper + 1e-9)
    free = (upper - lower >= TWO_PI - 1e-9) & (arm.upper - arm.lower >= TWO_PI)
    return bool(((lower <= upper) & (inside | free) & (upper - lower <= TWO_PI + 1e-9)).all())


def failure_set(arm: Arm, failures) -> tuple[int, ...]:
    """The failure index set F to use: ``failures`` checked, or the arm's own (1-based joints).

    With a tolerance k >= 2 the set must hold at least k joints (``arm.failure_sets``).
    """
    failures = arm.failures if failures is None else check_failures(failures, arm.n)
    if arm.tolerate > 1:
        arm.failure_sets(failures)
    return failures


def _turns(angle):
    """``angle`` mod 2π in [0, 2π]; a floor is several times faster than np.mod on these arrays."""
    return angle - TWO_PI * np.floor(angle * (1.0 / TWO_PI))


def _inside(q, lower, upper):
    """Whether angles q lie in the arc [lower, upper] of the circle (tolerant at both ends)."""
    span = upper - lower
    if span >= TWO_PI:
        return np.ones(np.shape(q), dtype=bool)
    offset = _turns(q - lower + _TOL) - _TOL
    return offset <= span + _TOL


@dataclasses.dataclass(frozen=True)
class JointIntervals:
    """Feasible angles of one joint at many points, as segments between sorted breakpoints.

    Attributes
    ----------
    breaks : (N, M) array
        Sorted breakpoints per point within the window (radians), NaN-padded at the end.
    feasible : (N, M - 1) bool array
        Whether the segment [breaks[:, k], breaks[:, k + 1]] is feasible; padding is False.
    known : (N, M - 1) bool array
        Whether segment k exists (both ends are breakpoints).
    window : (2,) array
        The angles considered, [lo, hi].
    """

    breaks: np.ndarray
    feasible: np.ndarray
    known: np.ndarray
    window: np.ndarray

    def _relevant(self, lower, upper, *, widen_single=False):
        start, end = self.breaks[:, :-1], self.breaks[:, 1:]
        lower = np.asarray(lower, dtype=float)[..., None]
        upper = np.asarray(upper, dtype=float)[..., None]
        single = upper - lower <= 0
        point = single & (start <= lower) & (lower <= end)
        if widen_single:
            # For `meets`: a single angle also meets a piece that ends within rounding of it (a
            # breakpoint computed 1e-17 rad to the wrong side must not hide a configuration that
            # holds there), and a piece of zero length inside [lower, upper] counts: where a point
            # is reached at one isolated angle (a tangency, e.g. at full reach) it is reached.
            point |= (end <= start) & (lower <= start) & (start <= upper)
            slack = np.where(single, _TOL, 0.0)
            lower, upper = lower - slack, upper + slack
        overlap = np.minimum(end, upper) - np.maximum(start, lower)
        return self.known & ((overlap > 0) | point)

    def inside(self, lower, upper):
        """Whether [lower, upper] lies in the window (else it cannot be covered)."""
        return (lower >= self.window[0] - _TOL) & (upper <= self.window[1] + _TOL)

    def covers(self, lower, upper) -> np.ndarray:
        """(N,) bool: every angle in [lower, upper] is feasible (a Wi test)."""
        inside = self.inside(lower, upper)
        relevant = self._relevant(lower, upper)
        return inside & ~(relevant & ~self.feasible).any(axis=1) & relevant.any(axis=1)

    def meets(self, lower, upper) -> np.ndarray:
        """(N,) bool: some angle in [lower, upper] is feasible (the W0 test)."""
        return (self._relevant(lower, upper, widen_single=True) & self.feasible).any(axis=1)

    def half_width(self, centre) -> np.ndarray:
        """(N,) largest Δ with [centre - Δ, centre + Δ] feasible; -inf if centre is not.

        This is what a sweep of symmetric limits needs: x ∈ Wi(Δθ) iff Δθ_i <= half_width.
        """
        start, end = self.breaks[:, :-1], self.breaks[:, 1:]
        gap = np.maximum(np.maximum(start - centre, centre - end), 0.0)
        blocked = self.known & ~self.feasible
        width = np.where(blocked, gap, np.inf).min(axis=1)
        width = np.minimum(width, np.minimum(centre - self.window[0], self.window[1] - centre))
        reached = self.meets(centre, centre)
        return np.where(reached, width, -np.inf)

    def distance(self, centre) -> np.ndarray:
        """(N,) distance from ``centre`` to the nearest feasible angle; inf if there is none.

        x ∈ W0(Δθ) iff Δθ_1 >= distance(θ*_1) of the projection onto axis 1.
        """
        start, end = self.breaks[:, :-1], self.breaks[:, 1:]
        gap = np.maximum(np.maximum(start - centre, centre - end), 0.0)
        return np.where(self.known & self.feasible, gap, np.inf).min(axis=1)


def _sorted_breaks(candidates, lo, hi):
    """(N, M) sorted breakpoints in [lo, hi]: the window's ends and the candidate angles in it.

    ``candidates`` are (N, k) arrays of angles (NaN for none), taken mod 2π into the window.
    """
    cand = lo + _turns(np.concatenate(candidates, axis=-1) - lo)
    cand = np.where(cand <= hi, cand, np.nan)
    ends = np.broadcast_to(np.array([lo, hi]), (cand.shape[0], 2))
    return np.sort(np.concatenate([ends, cand], axis=1), axis=1)


def _feasible_chunk(links, z, joint, limits, window):
    lo, hi = float(window[0]), float(window[1])
    others = [j for j in range(3) if j != joint]
    base = np.arctan2(z.imag, z.real)  # arg(z), shared by every two-link solve below
    if hi - lo <= 0:
        breaks = np.full((z.shape[0], 2), lo)
        mids = breaks[:, :1]
    else:
        candidates = [_singular_angles_complex(links, z, joint)]
        for j in others:
            if limits[j, 1] - limits[j, 0] < TWO_PI:
                candidates.append(_locked_joint_angles(links, z, j, limits[j], joint, base))
        breaks = _sorted_breaks(candidates, lo, hi)
        mids = 0.5 * (breaks[:, :-1] + breaks[:, 1:])
    known = np.isfinite(mids) & (breaks[:, 1:] >= breaks[:, :-1])
    safe_mids = np.where(known, mids, lo)
    angles, cosine = _locked_branch_angles(links, z[:, None], joint, safe_mids, base[:, None])
    branches = []
    for branch in (0, 1):
        ok = _inside(angles[others[0]][branch], *limits[others[0]])
        branches.append(ok & _inside(angles[others[1]][branch], *limits[others[1]]))
    feasible = (branches[0] | branches[1]) & (np.abs(cosine) <= _REACH) & known
    return breaks, feasible, known


def _chain_reach(links, target, box) -> np.ndarray:
    """(N,) bool: some q inside ``box`` puts the chain's end at ``target`` (one chain per row).

    Two links: closed form.  More: the set of first-joint angles that reach is closed, so it is
    empty, or it holds the first joint's lower limit, or it has an end inside its range.  At such
    an end the target is on the edge of what the rest of the chain reaches, where every joint
    reaching it is at a limit or one of a singular sub-chain (:func:`_stratum_reach`, closed form).
    The lower limit is the shorter chain with that joint held, tested the same way.  Exact: no
    sampling, and one shorter chain per level instead of one per piece.
    """
    count, m = links.shape
    if m == 0:
        return np.abs(target) <= 1e-12
    if m == 1:
        close = np.abs(np.abs(target) - np.abs(links[:, 0])) <= 1e-12 * (1 + np.abs(target))
        return close & _inside(np.angle(target) - np.angle(links[:, 0]), *box[0])
    if m == 2:
        out = np.zeros(count, dtype=bool)
        for qa, qb in two_link_chain_angles(links[:, 0], links[:, 1], target):
            out |= np.isfinite(qb) & _inside(qa, *box[0]) & _inside(qb, *box[1])
        return out
    out = np.zeros(count, dtype=bool)
    rows = np.flatnonzero(_in_reach(links, target))
    for block in _blocks(rows, _PIECES_AT_ONCE >> m):
        chain, moved = held_chain(links[block], target[block], 0, np.full(len(block), box[0, 0]))
        reached = _chain_reach(chain, moved, box[1:])
        left = block[~reached]
        out[block[reached]] = True
        out[left[_stratum_reach(links[left], target[left], box)]] = True
    return out


def _chain_reach_by_pieces(links, target, box) -> np.ndarray:
    """:func:`_chain_reach` by one test per piece between the first joint's breakpoints.

    The test it replaced (slower; the lower levels use :func:`_chain_reach`): kept as the
    reference that tests and ``benchmarks/bench.py reach`` compare against.
    """
    breaks, mids, known = _chain_breaks(links, target, box, 0, box[0])
    return _decide(links, target, box, 0, mids, known, any_piece=True)


def _in_ring(distance, outer, longest) -> np.ndarray:
    """Whether ``distance`` is in the annulus of a chain ``outer`` long whose longest link is ``longest``."""
    inner = np.maximum(0.0, 2 * longest - outer)
    slack = 1e-12 * (1.0 + outer)
    return (distance <= outer + slack) & (distance >= inner - slack)


def _in_reach(links, target) -> np.ndarray:
    """(N,) bool: ``target`` lies in the annulus the chain reaches without limits."""
    lengths = np.abs(links)
    return _in_ring(np.abs(target), lengths.sum(axis=1), lengths.max(axis=1))


def _sign_patterns(size: int) -> np.ndarray:
    """(2^(size-1), size) signs of a line's segments relative to the first (+1)."""
    rest = list(itertools.product((1.0, -1.0), repeat=size - 1))
    return np.array([(1.0, *signs) for signs in rest])


def _stratum_reach(links, target, box) -> np.ndarray:
    """(N,) bool: a configuration inside ``box`` on a critical stratum puts the chain's end at ``target``.

    A stratum (as :func:`~ftw.kinematics.chain_strata` with the first joint held): a set F of
    the other joints is free, F and the end effector lie on one line, the rest sit at limits.  For
    each, the first joint's angles putting the target on it are closed form (two per sign pattern
    of the line), and each gives one configuration: the line's direction is the target's from the
    first free joint, which fixes every free joint's angle.  A row is found when one of those
    configurations is inside ``box`` (each such configuration reaches the target: a "yes" is
    never wrong, up to the tolerance of :func:`_inside`).

    At an end of the first joint's feasible set take, of the configurations reaching the target,
    one with the fewest free joints.  No segment of its line has zero length: two free joints
    joined by one (or the first free joint on the base, with the first joint) could turn together,
    one against the other, until one of them reached a limit, leaving fewer free joints; a last
    free joint on the end effector could turn alone.  Joints with a full turn never reach a limit,
    but any angle passes their test.  So its line fixes its angles, and it is found.
    """
    count, m = links.shape
    found = np.zeros(count, dtype=bool)
    distance = np.abs(target)
    active = np.arange(count)
    for free, faces in strata_faces(box, range(1, m)):
        active = active[~found[active]]
        if len(active) == 0:
            return found
        chain, d, heading = links[active], distance[active], np.angle(target[active])
        size, ends = len(free), [*free, m]
        patterns = _sign_patterns(size)  # (K, size)
        turns = np.where(patterns < 0, np.pi, 0.0)
        for held in faces:
            arm = _chain_sum(chain, held, 0, free[0])[0]
            chords = np.stack([_chain_sum(chain, held, ends[a], ends[a + 1])[0] for a in range(size)], 1)
            lengths, reach = np.abs(chords), np.abs(arm)  # (N, size), (N,)
            signed = lengths @ patterns.T  # (N, K): the line's length, signed along its first chord
            with np.errstate(divide="ignore", invalid="ignore"):
                cosine = ((d * d + reach * reach)[:, None] - signed * signed) / (2 * d * reach)[:, None]
            # Each test below keeps only the candidates that pass it.
            rows, k = np.nonzero(np.abs(cosine) <= _REACH)
            spread = np.arccos(np.clip(cosine[rows, k], -1.0, 1.0))
            rows, k, first = np.repeat(rows, 2), np.repeat(k, 2), np.repeat(spread, 2)
            first *= np.tile([1.0, -1.0], len(spread))
            first += (heading - np.angle(arm))[rows]
            keep = _inside(first, *box[0])
            rows, k, first = rows[keep], k[keep], first[keep]
            line = target[active[rows]] - arm[rows] * np.exp(1j * first)
            direction = np.angle(line * np.sign(signed[rows, k]))
            previous, at = first, 0
            for a, joint in enumerate(free):
                between = sum(held[t] for t in range(at + 1, joint))
                absolute = direction + turns[k, a] - np.angle(chords[:, a])[rows]
                keep = _inside(absolute - previous - between, *box[joint])
                rows, k, direction, previous = rows[keep], k[keep], direction[keep], absolute[keep]
                at = joint
            found[active[rows]] = True
    return found


def _chain_breaks(links, target, box, joint, window):
    """Sorted breakpoints of θ_joint in ``window``, one angle inside each piece, and which exist."""
    count = links.shape[0]
    lo, hi = float(window[0]), float(window[1])
    if hi - lo > TWO_PI:
        hi = lo + TWO_PI
    if hi - lo <= 0:
        breaks = np.full((count, 2), lo)
        mids = breaks[:, :1]
    else:
        candidates = chain_breakpoints(chain_strata(links, box, joint), target)
        breaks = _sorted_breaks([candidates], lo, hi)
        breaks = breaks[:, np.isfinite(breaks).any(axis=0)]
        mids = 0.5 * (breaks[:, :-1] + breaks[:, 1:])
    known = np.isfinite(mids) & (breaks[:, 1:] >= breaks[:, :-1])
    return breaks, mids, known


def _pieces_reached(links, target, box, joint, rows, theta):
    """(len(rows),) bool: with ``joint`` held at ``theta``, the others (in ``box``) reach ``target``."""
    out = np.zeros(len(rows), dtype=bool)
    possible = np.flatnonzero(_in_annulus(links, target, joint, rows, theta))
    smaller = np.delete(box, joint, axis=0)
    # In blocks, so that the pieces of every level never hold more than a few hundred MB at once.
    for block in _blocks(possible, _PIECES_AT_ONCE):
        rest, moved = held_chain(links[rows[block]], target[rows[block]], joint, theta[block])
        out[block] = _chain_reach(rest, moved, smaller)
    return out


def _chain_pieces(links, target, box, joint, window):
    """Breakpoints of θ_joint in ``window`` and, per piece, whether the others (in ``box``) reach."""
    breaks, mids, known = _chain_breaks(links, target, box, joint, window)
    rows, cols = np.nonzero(known)
    feasible = np.zeros(mids.shape, dtype=bool)
    feasible[rows, cols] = _pieces_reached(links, target, box, joint, rows, mids[rows, cols])
    return breaks, feasible, known


def _groups(width: int):
    """Column indices 0..width-1 in groups of growing size (1, 2, 4, ...).

    A row settled by an early group skips the rest: most rows are settled by the first few groups,
    with a handful of array passes per level instead of one per column.
    """
    start, size = 0, 1
    while start < width:
        yield np.arange(start, min(width, start + size))
        start, size = start + size, 2 * size


def _chains(links, count: int) -> np.ndarray:
    """One writable copy of the (real or complex) links per row: the chains of ``count`` points."""
    return np.broadcast_to(np.asarray(links, dtype=complex), (count, len(links))).copy()


def _decide(links, target, box, joint, mids, relevant, *, any_piece: bool):
    """(N,) bool: some relevant piece is feasible (``any_piece``), or every one is (else).

    The same pieces and tests as :func:`_chain_pieces`, but a row stops being tested once its
    answer is known (pieces taken in :func:`_groups`).
    """
    count, width = relevant.shape
    answer = np.full(count, not any_piece)
    open_ = relevant.any(axis=1)
    for cols in _groups(width):
        rows, k = np.nonzero(relevant[:, cols] & open_[:, None])
        reached = _pieces_reached(links, target, box, joint, rows, mids[rows, cols[k]])
        settled = rows[reached] if any_piece else rows[~reached]
        answer[settled] = any_piece
        open_[settled] = False
    return answer


def _in_annulus(links, target, joint, rows, theta):
    """Whether the chain left after holding ``joint`` at ``theta`` could reach without its limits.

    Without limits the shorter chain reaches an annulus: a piece outside it needs no deeper test.
    The moved target (joint 0 held) or the merged link (another joint held) is computed as
    :func:`~ftw.kinematics.held_chain` computes it; the other links keep their lengths, taken
    once per point.  (Expanding |a - b e^{iθ}|² instead lost ~1e-8 m to cancellation.)
    """
    lengths = np.abs(links)
    turn = np.exp(1j * theta)
    if joint == 0:
        distance = np.abs(target[rows] - links[rows, 0] * turn)
        others = lengths[:, 1:]
        outer = others.sum(axis=1)[rows]
        longest = others.max(axis=1, initial=0.0)[rows]
    else:
        merged = np.abs(links[rows, joint - 1] + links[rows, joint] * turn)
        others = np.delete(lengths, [joint - 1, joint], axis=1)
        outer = others.sum(axis=1)[rows] + merged
        longest = np.maximum(others.max(axis=1, initial=0.0)[rows], merged)
        distance = np.abs(target[rows])
    return _in_ring(distance, outer, longest)


def _without_frozen_joints(links, z, limits, joint):
    """Hold every joint other than ``joint`` whose range has zero width, merging its links.

    A joint that cannot move is part of a rigid link; left in, it would make the feasible set of
    the projected joint a set of isolated angles, which no test inside a piece can find.
    Returns the shorter chain's (complex) links, shifted targets, box and the joint's new index.
    """
    frozen = [k for k in range(len(limits)) if k != joint and limits[k, 1] - limits[k, 0] <= 0]
    if not frozen:
        return links, z, limits, joint
    chain = np.asarray(links, dtype=complex)[None, :]
    offset = np.zeros(1, dtype=complex)
    box = np.asarray(limits, dtype=float)
    for k in sorted(frozen, reverse=True):
        chain, offset = held_chain(chain, offset, k, np.array([box[k, 0]]))
        box = np.delete(box, k, axis=0)
        joint -= k < joint
    # held_chain moves the target by -L0 e^{iθ} when the first joint is held: offset holds that.
    return chain[0], z + offset[0], box, joint


def _check_joints(links) -> None:
    if len(links) > MAX_MEMBERSHIP_JOINTS:
        raise FtwInputError(
            "robot",
            f"exact membership is implemented for arms of up to {MAX_MEMBERSHIP_JOINTS} moving joints; "
            f"this one has {len(links)} (its cost grows with every joint: see docs/planar-nr.md)",
        )


def _generic_chunk(links, z, joint, limits, window):
    chain = _chains(links, z.shape[0])
    return _chain_pieces(chain, z, limits, joint, window)


def feasible_intervals(arm: Arm, points, joint: int, limits, *, window=None) -> JointIntervals:
    """Angles at which ``joint`` can be held while the others, within ``limits``, reach each point.

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
        Workspace points, metres.
    joint : int
        0-based joint whose angle is projected on.
    limits : (3, 2) array or Limits
        Limits for the other two joints (radians); row ``joint`` is the default window.
    window : (2,) array, optional, keyword-only
        The range of θ_joint considered (radians), at most one turn.

    Returns
    -------
    JointIntervals
    """
    limits = limits_array(limits, arm)
    window = limits[joint] if window is None else check_finite_array(window, "window", shape=(2,))
    links, z, limits, joint, window, three, chunk = _projection(arm, points, joint, limits, window)
    kernel = _feasible_chunk if three else _generic_chunk
    parts = [kernel(links, z[s : s + chunk], joint, limits, window) for s in range(0, max(len(z), 1), chunk)]
    if len(z) == 0:
        parts = [(np.zeros((0, 2)), np.zeros((0, 1), bool), np.zeros((0, 1), bool))]
    if len(parts) == 1:
        breaks, feasible, known = parts[0]
        return JointIntervals(breaks, feasible, known, np.asarray(window, dtype=float))
    width = max(p[0].shape[1] for p in parts)

    def pad(a, fill, w):
        return np.pad(a, ((0, 0), (0, w - a.shape[1])), constant_values=fill)

    breaks = np.concatenate([pad(p[0], np.nan, width) for p in parts])
    feasible = np.concatenate([pad(p[1], False, width - 1) for p in parts])
    known = np.concatenate([pad(p[2], False, width - 1) for p in parts])
    return JointIntervals(breaks, feasible, known, np.asarray(window, dtype=float))


def _projection(arm: Arm, points, joint, limits, window):
    """What projecting on ``joint`` needs: the chain without frozen joints, its 3R-ness, chunk size."""
    if window[1] - window[0] > TWO_PI:
        window = np.array([window[0], window[0] + TWO_PI])
    z = _as_complex(check_points(points))
    links, z, limits, joint = _without_frozen_joints(arm.links, z, limits, joint)
    _check_joints(links[1:] if window[1] - window[0] <= 0 else links)  # a held joint does not move
    # The 3R arm has its own kernels (the same breakpoints, written out for three joints).
    three = len(links) == 3 and np.isrealobj(links)
    chunk = _CHUNK if three else max(512, _CHUNK >> max(0, len(links) - 3))
    return links, z, limits, joint, np.asarray(window, dtype=float), three, chunk


_KERNEL_MODES = ("auto", "numpy", "numba")
# "auto": the compiled kernel once a process has tested this many 3R points in numpy (about 1 s
# of work, what loading numba costs: its import and the cached kernel, ~0.9 s), so that a
# command evaluating a few designs does not pay for it.
_COMPILE_AFTER = 600_000
_kernel_state = {"module": None, "points": 0}


def _import_compiled():
    import importlib

    return importlib.import_module("ftw._compiled")


def _warm_up(module) -> None:
    """One call, which compiles the kernel (or loads it from numba's cache), with the real calls' types."""
    one = np.zeros(1)
    module.decide(np.ones(3), one, one.copy(), 0, np.zeros((3, 2)), np.zeros(2), 0.0, 0.0, False)


def _load_compiled():
    """:mod:`ftw._compiled`, compiled (or read from numba's cache) by one call; False if it cannot be.

    The import and the first call run with Ctrl-C held back until they are done (numba compiles
    through llvmlite callbacks that would swallow it: :func:`ftw._compat.signals_held`).  Done
    here once, workers forked after inherit the compiled kernel instead of each compiling its own
    (a cold cache: ~3-6 s apiece), and its failures (a full disk under the cache, say) are caught.
    """
    from ftw._compat import signals_held

    try:
        with signals_held():
            module = _import_compiled()
            if module.numba.config.DISABLE_JIT:  # numba's loops uncompiled: ten times slower than numpy
                _kernel_state["why"] = "numba's compiler is switched off (NUMBA_DISABLE_JIT)"
                return False
            _warm_up(module)
    except ImportError as error:
        if not (isinstance(error, ModuleNotFoundError) and error.name == "numba"):
            # installed, but not importable (a numpy it does not support, ...)
            _kernel_state["why"] = f"numba cannot be imported ({error})"
        return False
    except Exception as error:  # numba there but unusable (no cache directory it may write, ...)
        _kernel_state["why"] = f"numba cannot compile here ({type(error).__name__}: {error})"
        return False
    return module


def _kernel_mode() -> str:
    """``FTW_KERNEL`` (case and spaces aside; empty is ``auto``), refused unless a known mode."""
    mode = os.environ.get("FTW_KERNEL", "auto").strip().lower() or "auto"
    if mode not in _KERNEL_MODES:
        raise FtwInputError("FTW_KERNEL", f"{mode!r} is not one of {', '.join(_KERNEL_MODES)}")
    return mode


def _compiled_kernel(count: int):
    """:mod:`ftw._compiled` if the 3R test of ``count`` more points should use it, else None.

    ``FTW_KERNEL`` chooses: ``auto`` (default; numba if installed, once it pays), ``numpy`` (the
    reference kernel only) or ``numba`` (always; an error if numba cannot be used).
    """
    mode = _kernel_mode()
    if mode == "numpy":
        return None
    module = _kernel_state["module"]
    if module is None:
        _kernel_state["points"] += count
        if mode == "auto" and _kernel_state["points"] < _COMPILE_AFTER:
            return None
        module = _kernel_state["module"] = _load_compiled()
    if module is False and mode == "numba":
        why = _kernel_state.get("why", "numba is not installed (the .[fast] extra)")
        raise FtwInputError("FTW_KERNEL", f"{why}; use auto or numpy")
    return module or None


def check_kernel_choice() -> str:
    """``FTW_KERNEL`` checked at once (and with ``numba``, numba loaded): the mode.

    The CLI calls this first, so that a bad value is refused for every command, also those that
    test no 3R point (a 4R arm's, say).
    """
    mode = _kernel_mode()
    if mode == "numba":
        _compiled_kernel(0)
    return mode


def load_kernel(arm: Arm | None = None, *, points: int | None = None) -> bool:
    """Load the compiled 3R kernel now, if numba is installed and ``FTW_KERNEL`` allows; whether it is.

    A long job (an exact sweep of many designs, an optimisation, the explorer, a fine grid: one
    that will test ``points`` 3R points, if it knows) calls this first, before any worker
    process forks, so that each inherits the compiled kernel instead of compiling or loading its
    own; short jobs leave it to the first ``_COMPILE_AFTER`` points.  Nothing is loaded for an
    ``arm`` of more than 3 moving joints (its tests are not 3R ones), or for fewer ``points``.
    """
    if (arm is not None and arm.moving != 3) or (points is not None and points < _COMPILE_AFTER):
        return False
    return _compiled_kernel(_COMPILE_AFTER) is not None


def _settled(arm: Arm, points, joint: int, limits, *, any_piece: bool):
    """``feasible_intervals(...).meets`` (``any_piece``) or ``.covers`` over the whole window.

    The same answer, from the same pieces and tests, but each row stops once settled (a W0 point
    once one piece reaches, a Wi point once one fails).  For a 3R arm: the compiled kernel's
    answer (:mod:`ftw._compiled`, the same arithmetic point by point) where it is in use, else
    None, for the numpy kernel, which decides every piece at once faster than it could skip any.
    """
    links, z, box, joint, window, three, chunk = _projection(arm, points, joint, limits, limits[joint])
    lo, hi = box[joint]
    if three:
        kernel = _compiled_kernel(len(z))
        if kernel is None:
            return None
        # Fresh, writable, contiguous float arrays: one compiled signature (a read-only array
        # would be another, compiled again).
        x, y, box = np.array(z.real, dtype=float), np.array(z.imag, dtype=float), np.array(box, dtype=float)
        links, window = np.array(links, dtype=float), np.array(window, dtype=float)
        return kernel.decide(links, x, y, int(joint), box, window, float(lo), float(hi), not any_piece)
    out = np.zeros(len(z), dtype=bool)
    for s in range(0, len(z), chunk):
        target = z[s : s + chunk]
        chain = _chains(links, len(target))
        out[s : s + chunk] = _settle(chain, target, box, joint, window, lo, hi, any_piece=any_piece)
    return out


def _settle(links, target, box, joint, window, lo, hi, *, any_piece: bool):
    """``meets(lo, hi)`` (``any_piece``) or ``covers(lo, hi)`` of the projection, settled early."""
    breaks, mids, known = _chain_breaks(links, target, box, joint, window)
    intervals = JointIntervals(breaks, known, known, window)
    relevant = intervals._relevant(lo, hi, widen_single=any_piece)
    decided = _decide(links, target, box, joint, mids, relevant, any_piece=any_piece)
    if not any_piece:
        decided &= intervals.inside(lo, hi) & relevant.any(axis=1)
    return decided


def _nearest(links, target, box, joint, breaks, mids, known, centre):
    """(N,) distance from ``centre`` to the nearest feasible piece (inf if none), settled early.

    :meth:`JointIntervals.distance` from the same pieces and tests, taken nearest first (in
    growing groups, as :func:`_decide`): a row stops at the first group with a feasible piece.
    """
    start, end = breaks[:, :-1], breaks[:, 1:]
    gap = np.where(known, np.maximum(np.maximum(start - centre, centre - end), 0.0), np.inf)
    order = np.argsort(gap, axis=1, kind="stable")
    gap = np.take_along_axis(gap, order, axis=1)
    mids = np.take_along_axis(mids, order, axis=1)
    count, width = gap.shape
    out = np.full(count, np.inf)
    open_ = np.isfinite(gap[:, 0]) if width else np.zeros(count, dtype=bool)
    for cols in _groups(width):
        rows, k = np.nonzero(np.isfinite(gap[:, cols]) & open_[:, None])
        reached = _pieces_reached(links, target, box, joint, rows, mids[rows, cols[k]])
        np.minimum.at(out, rows[reached], gap[rows[reached], cols[k[reached]]])
        open_[rows[reached]] = False
    return out


def _two_link_nearest(links, z, box, index, window, centre):
    """:func:`nearest_feasible` when one other joint moves: the feasible angles are isolated.

    (Cut into pieces, no angle inside a piece would find them, and a sweep's W0 table with every
    other Δθ but one 0 came out empty.)  Both closed-form solutions are taken instead.
    """
    chain = _chains(links, len(z))
    lo, hi = window
    out = np.full(len(z), np.inf)
    for qa, qb in two_link_chain_angles(chain[:, 0], chain[:, 1], z):
        mine, other = (qa, qb) if index == 0 else (qb, qa)
        angle = lo - _TOL + _turns(mine - (lo - _TOL))  # into the window, if it is there
        ok = np.isfinite(qb) & _inside(other, *box[1 - index]) & (angle <= hi + _TOL)
        out = np.where(ok, np.minimum(out, np.abs(angle - centre)), out)
    return out


def nearest_feasible(arm: Arm, points, joint: int, limits, *, window, centre: float) -> np.ndarray:
    """``feasible_intervals(arm, points, joint, limits, window=window).distance(centre)``, faster.

    For arms other than 3R the pieces are tested nearest first and each point stops at its first
    feasible one (a sweep's W0 table asks this for every combination of the other joints' limits).
    """
    limits = limits_array(limits, arm)
    window = check_finite_array(window, "window", shape=(2,))
    links, z, box, index, window, three, chunk = _projection(arm, points, joint, limits, window)
    if three:
        return feasible_intervals(arm, points, joint, limits, window=window).distance(centre)
    if len(links) == 2:
        return _two_link_nearest(links, z, box, index, window, centre)
    out = np.empty(len(z))
    for s in range(0, len(z), chunk):
        target = z[s : s + chunk]
        chain = _chains(links, len(target))
        breaks, mids, known = _chain_breaks(chain, target, box, index, window)
        out[s : s + chunk] = _nearest(chain, target, box, index, breaks, mids, known, centre)
    return out


def _wi_limits(arm: Arm, limits: np.ndarray, joint: int) -> np.ndarray:
    """Physical limits for the healthy joints, the artificial range for the locked one."""
    physical = arm.physical.array.copy()
    physical[joint] = limits[joint]
    return physical


def in_w0(arm: Arm, points, limits) -> np.ndarray:
    """(N,) bool: points in the pre-failure workspace W0 = f(box of artificial limits), Eq. (4).

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("pa10")
    >>> in_w0(arm, [[0.0, 0.5], [1.4, 0.0]], symmetric_limits(arm, [24.4, 45.1, 40.9])).tolist()
    [True, False]
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    moving = np.flatnonzero(limits[:, 1] - limits[:, 0] > 0)
    if len(moving) < arm.n or arm.n != 3:
        # Frozen joints, or not a 3R arm: test the chain of the moving ones directly (projecting on
        # a joint with one moving joint left would leave isolated feasible angles, which no test
        # inside a piece between breakpoints can find: a 2R arm's W0 came out empty).  The 3R arm
        # keeps its own kernels.
        points = check_points(points)
        links, z, box, _ = _without_frozen_joints(arm.links, _as_complex(points), limits, -1)
        _check_joints(links)
        if len(box) == 0:
            return np.abs(z) <= 1e-12
        chain = _chains(links, len(z))
        return _chain_reach(chain, z, box)
    settled = _settled(arm, points, 0, limits, any_piece=True)
    if settled is not None:
        return settled
    return feasible_intervals(arm, points, 0, limits).meets(limits[0, 0], limits[0, 1])


def in_wi(arm: Arm, points, limits, joint: int) -> np.ndarray:
    """(N,) bool: points in Wi, reachable after ``joint`` locks anywhere in its range, Eq. (6).

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
        Workspace points, metres.
    limits : Limits or (3, 2) array
        Artificial limits (a bare array is in radians).
    joint : int
        The joint that locks, 1-based.

    Returns
    -------
    (N,) bool array
        Whether every lock angle θi in [ai, āi] leaves the point reachable with the other joints
        inside their physical limits.
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    index = check_joint(joint, arm.n) - 1
    box = _wi_limits(arm, limits, index)
    settled = _settled(arm, points, index, box, any_piece=False)
    if settled is not None:
        return settled
    return feasible_intervals(arm, points, index, box).covers(limits[index, 0], limits[index, 1])


def in_slice(arm: Arm, points, joint: int, theta, limits=None) -> np.ndarray:
    """(N,) bool: points reached with ``joint`` (0-based) held at ``theta``, the others within ``limits``.

    The slice S(θ) of paper Eq. (5): Wi is the intersection of the S(θ) over the locked joint's
    range, so a point outside one slice is outside Wi (one closed-form chain test instead of a
    projection over the whole range).  ``theta``: radians, one per point or one for all;
    ``limits`` default the physical ones (row ``joint`` is not used).
    """
    check_arm(arm)
    box = arm.physical.array if limits is None else limits_array(limits, arm)
    z = _as_complex(check_points(points))
    theta = np.broadcast_to(check_finite_array(theta, "theta"), z.shape).astype(float)
    # Frozen joints fold into their links first (a chain test inside pieces cannot find the
    # isolated angles they would leave).
    links, z, box, index = _without_frozen_joints(arm.links, z, box, joint)
    _check_joints(np.delete(links, index))  # the held joint does not move
    chain = _chains(links, len(z))
    return _pieces_reached(chain, z, box, index, np.arange(len(z)), theta)


# --- Several joints locked at once (tolerance k >= 2) --------------------------------------
#
# x ∈ W_S iff every lock θ_S in the box of artificial ranges leaves x reachable.  The first locked
# joint i is projected on: the set H of its angles after which every lock of the others still
# leaves x reachable is closed, and A_i ⊆ H is decided by testing both ends of A_i and one angle
# inside each whole piece between the angles where H can change, recursively on the chain left:
# the closed-form critical angles of i (the strata of :func:`chain_strata` with each other locked
# joint either held at an end of its range or turning freely), and the corners of the set of bad
# locks, where two strata hold at once.  With two locks and two free joints the corners are the
# real roots of resultants (:func:`_corner_angles`), so the test is exact; otherwise the pieces
# are also cut every LOCK_STEP instead, which makes a bad interval hidden inside one piece
# narrower than the step, but does not rule it out (docs/planar-nr.md, "Several joints at once").

#: Largest piece of a locked joint's range tested by one angle when several joints lock at once.
LOCK_STEP = np.radians(0.25)
#: Whether two locks are cut at the corners of their set of bad locks (else every LOCK_STEP).
EXACT_CORNERS = True
#: Longest chain left free by two locks whose corners are found (two joints: a 4R arm, or the
#: inner level of three locks on a 5R arm).  Longer free chains keep the step: the resultants'
#: degrees grow as 4^(m-1) for m free joints, and their corners cost more than the step does
#: (5R, two locks, m = 3: 10-40 ms a point against 1-4 ms for cuts every 0.02°, with the same
#: answers on 10 sets; a 7R arm's 200 points took 62 s and 7 GB, the 0.25° step 9 s).
CORNER_FREE_JOINTS = 2
# Rows of one corner computation (its Sylvester matrices take about 0.5 MB a row for 5R).
_CORNER_ROWS = 256


def region_name(joints) -> str:
    """The region key of a failure set: ``"W"`` and its 1-based joints in increasing order (``"W13"``)."""
    return "W" + "".join(str(j) for j in sorted(joints))


def _blocks(rows, size):
    """``rows`` cut into consecutive blocks of at most about ``size``."""
    return np.array_split(rows, max(1, -(-len(rows) // size)))


def _hold(links, target, box, locks, joint, theta):
    """The chain left when chain joint ``joint`` is held at ``theta`` (scalar or one per row)."""
    theta = np.broadcast_to(np.asarray(theta, dtype=float), (links.shape[0],))
    chain, moved = held_chain(links, target, joint, theta)
    return chain, moved, np.delete(box, joint, axis=0), tuple(k - (k > joint) for k in locks if k != joint)


def _lock_critical_angles(links, target, box, locks):
    """(N, K) closed-form critical angles of the first locked joint (NaN where none).

    For every face of the other locked joints' box (each one held at an end of its range, or
    turning without limits), the breakpoints of the first one on the chain that face leaves.
    Later locks are held first (descending chain index), so the earlier ones keep their indices.
    """
    out = []
    others = range(1, len(locks))
    for size in range(len(locks)):
        for held in itertools.combinations(others, size):
            for values in itertools.product(*[box[locks[p]] for p in held]):
                chain, moved, bx, left = links, target, box.copy(), locks
                for p in others:
                    if p not in held:
                        bx[locks[p]] = (-np.pi, np.pi)  # turning freely: a full turn of range
                for p, value in sorted(zip(held, values, strict=True), key=lambda pv: -locks[pv[0]]):
                    chain, moved, bx, left = _hold(chain, moved, bx, left, left[p], value)
                out.append(chain_breakpoints(chain_strata(chain, bx, left[0]), moved))
    return np.concatenate(out, axis=1)


def _locks_covered(links, target, box, locks, anchors, step):
    """(N,) bool: every lock of chain joints ``locks`` within their ranges leaves ``target`` reachable.

    ``box`` holds the artificial ranges of the locked joints and the physical limits of the others
    (one chain per row); the pieces of each locked joint's range are also cut at
    ``anchors[k] + m step`` (m whole).
    """
    count = links.shape[0]
    first = locks[0]
    lo, hi = float(box[first, 0]), float(box[first, 1])
    if len(locks) == 1:
        return _settle(links, target, box, first, np.array([lo, hi]), lo, hi, any_piece=False)
    if count == 0:
        return np.zeros(0, dtype=bool)
    if hi - lo <= 0:
        return _held_angles_covered(links, target, box, locks, anchors, step, np.full((count, 1), lo))
    critical = _lock_critical_angles(links, target, box, locks)
    # First the two ends of the range and one angle inside each piece between closed-form critical
    # angles (most points that are not members fail here), then, for the others, one angle inside
    # each piece cut at the critical angles and every ``step``.  Only whole pieces (both ends cuts)
    # are tested, so the angles tested do not depend on where the range ends (a sweep shares them).
    coarse = _whole_pieces(_cuts([critical], lo, hi))[2]
    angles = np.concatenate([np.tile([lo, hi], (count, 1)), coarse], axis=1)
    out = _held_angles_covered(links, target, box, locks, anchors, step, angles)
    rows = np.flatnonzero(out)
    fine = _whole_pieces(
        _cuts([critical[rows], _fine_cuts(links[rows], target[rows], box, locks, anchors[0], step)], lo, hi)
    )[2]
    out[rows] = _held_angles_covered(links[rows], target[rows], box, locks, anchors, step, fine)
    return out


def _fine_cuts(links, target, box, locks, anchor, step):
    """The first lock's angles, beyond the closed-form critical ones, where its range is also cut.

    Two locks that leave at most CORNER_FREE_JOINTS joints free: the corners of the set of bad
    locks in the range (:func:`_corner_angles`), and every ``step`` only on rows whose corners are
    not known.  Otherwise every ``step``.
    """
    lo, hi = box[locks[0]]
    steps = _step_cuts(anchor, lo, hi, step, links.shape[0])
    if len(locks) != 2 or not EXACT_CORNERS or links.shape[1] - 2 > CORNER_FREE_JOINTS:
        return steps
    parts = []
    for block in _blocks(np.arange(links.shape[0]), _CORNER_ROWS):
        corners, failed = _corner_angles(links[block], target[block], box, locks)
        corners = _cuts([corners], lo, hi)  # only those in the range, NaN-padded at the end
        parts.append((corners[:, np.isfinite(corners).any(axis=0)], failed))
    width = max(c.shape[1] for c, _ in parts)
    corners = np.concatenate(
        [np.pad(c, ((0, 0), (0, width - c.shape[1])), constant_values=np.nan) for c, _ in parts]
    )
    failed = np.concatenate([f for _, f in parts])
    return np.concatenate([corners, np.where(failed[:, None], steps, np.nan)], axis=1)


def _free_strata(links, target, box):
    """Every critical stratum of a chain whose joints all move, as (degree, G) with G (N,) real.

    A stratum (:func:`~ftw.kinematics.strata_faces`): a set F of the joints free, on one line with
    the end effector, the others at the ends of their ranges.  The end effector is then on a
    circle about joint min F whose radius is |Σ ±r_a|, r_a the lengths of the line's segments; the
    target is on one of its circles iff G = Π_σ (|x - c|² - (Σ σ_a r_a)²) = 0 (one factor per sign
    pattern).  G is a homogeneous polynomial of degree 2^(|F| - 1) in |x - c|² and the r_a² (it
    is even in each r_a), each of degree at most one in every joint angle held to make the chain,
    so G has degree at most 2^(|F| - 1) in each such angle: that degree is returned.
    """
    out = []
    for free, faces in strata_faces(box, range(links.shape[1])):
        size, ends = len(free), [*free, links.shape[1]]
        patterns = _sign_patterns(size)
        for held in faces:
            centre = 0.0 if free[0] == 0 else _chain_sum(links, held, 0, free[0])[0] * np.exp(1j * held[0])
            squared = np.abs(target - centre) ** 2
            lengths = np.stack(
                [np.abs(_chain_sum(links, held, ends[a], ends[a + 1])[0]) for a in range(size)], axis=1
            )
            out.append((len(patterns), np.prod(squared[:, None] - (lengths @ patterns.T) ** 2, axis=1)))
    return out


def _corner_angles(links, target, box, locks):
    """(N, K) angles of the first of two locks where two strata hold at once; (N,) rows that failed.

    With the two locks at (u, v), the target is on a stratum of the chain left iff G_k(u, v) = 0
    (:func:`_free_strata`).  A corner of the set of bad locks is where two of these curves meet,
    or where one is singular or turns back in u (G_k = ∂G_k/∂v = 0).  Eliminating v, each such u
    is a real root of the resultant in e^{iv} of the two equations (of G_k and ∂G_k/∂v), a
    trigonometric polynomial in u of known degree: found from its values at enough angles, and its
    roots as eigenvalues (:mod:`ftw._trig`), to about 1e-6 rad for roots of multiplicity up to 3.
    Every corner inside the box is among the angles returned (NaN-padded, not only those in the
    first lock's range); some are not corners (cutting there only adds a piece).

    A row is marked failed where a resultant vanishes identically: small against Hadamard's bound
    and the two polynomials in e^{iv} sharing a root at two angles u (two curves that share a part,
    or a curve that does not depend on v).  Its corners are not known: the caller cuts it every step.
    """
    count = links.shape[0]
    first, second = locks
    lo, hi = box[first]
    # The highest degree is that of the stratum with every free joint on the line.
    top = 2 ** (len(box) - 3)
    nodes = _trig.samples(2 * top + 1)
    grid = len(nodes)
    u = np.tile(np.repeat(nodes, grid), count)
    v = np.tile(nodes, grid * count)
    chain, moved = np.repeat(links, grid * grid, axis=0), np.repeat(target, grid * grid)
    chain, moved, smaller, left = _hold(chain, moved, box, locks, second, v)  # later lock first
    chain, moved, smaller, left = _hold(chain, moved, smaller, left, first, u)
    tables = []
    for degree, values in _free_strata(chain, moved, smaller):
        table = _trig.coefficients(_trig.coefficients(values.reshape(count, grid, grid), axis=2), axis=1)
        middle = slice(top - degree, top + degree + 1)
        tables.append((degree, table[:, middle, middle]))  # (N, u frequency, v frequency)
    # Only curves that enter the box of the two locks can meet there.
    enters = [~_trig.root_free_2d(table, box[[first, second]]) for _, table in tables]
    # Every pair is solved, also on a row that failed on an earlier one (its other corners are
    # kept beside the step): the corners found for a larger lock box then hold every corner inside
    # a smaller one, so that a sweep can find them once for its widest box (_WidestCuts).
    found, failed = [], np.zeros(count, dtype=bool)
    for k in range(len(tables)):
        for m in range(k, len(tables)):
            both = enters[k] & enters[m]
            if m != k and tables[k][0] == tables[m][0]:
                # Two strata on one circle (mirror-image limits give equal radii): one curve, no corner.
                (_, tk), (_, tm) = tables[k], tables[m]
                both &= np.abs(tk - tm).max(axis=(1, 2)) > _VANISHING * np.abs(tk).max(axis=(1, 2))
            rows = np.flatnonzero(both)
            if len(rows):
                roots, lost = _resultant_roots(tables[k], tables[m] if m != k else None, rows, lo, hi)
                failed[rows] |= lost
                out = np.full((count, roots.shape[1]), np.nan)
                out[rows] = roots
                found.append(out)
    if not found:
        return np.full((count, 0), np.nan), failed
    return np.concatenate(found, axis=1), failed


def _resultant_roots(one, other, rows, lo, hi):
    """Real roots u of the resultant in e^{iv} of two curves G(u, v) = 0, on ``rows``.

    ``one`` and ``other`` are (degree, (N, 2d + 1, 2d + 1) coefficients); ``other`` None means
    ∂/∂v of ``one``.  Returns the roots (len(rows), K; every real root where the resultant may
    vanish in [lo, hi], none on rows it cannot) and whether each row's resultant vanishes
    identically (then its roots are not known).
    """
    (dk, tk) = one
    dm, tm = other if other is not None else one
    # The resultant's degree in u: at most 4 dk dm for two curves, (4 dk - 1) dk for one and ∂/∂v.
    span = 4 * dk * dm if other is not None else (4 * dk - 1) * dk
    angles = _trig.samples(2 * span + 1)
    gk = np.swapaxes(_trig.evaluate(np.swapaxes(tk[rows], 1, 2), angles), 1, 2)  # (rows, angles, v coefs)
    gm = np.swapaxes(_trig.evaluate(np.swapaxes(tm[rows], 1, 2), angles), 1, 2) if other is not None else None
    matrices = _trig.sylvester(gk, gm if other is not None else _trig.derivative(gk))
    resultant = np.linalg.det(matrices)
    # A resultant far below Hadamard's bound may still be a true one (roots of very different
    # sizes make it small): it vanishes identically only if the two polynomials share a root at
    # every u.  Asked at two angles that are not samples.
    suspect = np.flatnonzero(
        np.abs(resultant).max(axis=1) <= _VANISHING * _trig.hadamard(matrices).max(axis=1)
    )
    failed = np.zeros(len(rows), dtype=bool)
    if len(suspect):
        failed[suspect] = True
        for u in (1.1, 2.9):
            a = _trig.evaluate(np.swapaxes(tk[rows[suspect]], 1, 2), np.array([u]))[..., 0]
            b = (
                _trig.evaluate(np.swapaxes(tm[rows[suspect]], 1, 2), np.array([u]))[..., 0]
                if other is not None
                else None
            )
            failed[suspect] &= _trig.share_a_root(a, b)
    coefs = _trig.coefficients(resultant, axis=1)
    roots = np.full((len(rows), coefs.shape[1] - 1), np.nan)
    open_ = np.flatnonzero(~failed & ~_trig.root_free(coefs, lo, hi))
    roots[open_], zero = _trig.unit_roots(coefs[open_])
    failed[open_] |= zero
    return roots, failed


def _step_cuts(anchor, lo, hi, step, rows):
    """(rows, M): the angles anchor + m step (m whole) inside [lo, hi], the same on every row."""
    m = np.arange(np.ceil((lo - _TOL - anchor) / step), np.floor((hi + _TOL - anchor) / step) + 1)
    return np.tile(anchor + m * step, (rows, 1))


def _cuts(candidates, lo, hi):
    """(N, M) the candidate angles (taken mod 2π) inside [lo, hi], sorted, NaN-padded at the end."""
    cand = lo - _TOL + _turns(np.concatenate(candidates, axis=-1) - (lo - _TOL))
    return np.sort(np.where(cand <= hi + _TOL, cand, np.nan), axis=1)


def _whole_pieces(cuts):
    """(start, end, middle) of each piece between consecutive cuts of a row; NaN where none."""
    start, end = cuts[:, :-1], cuts[:, 1:]
    middle = np.where(end > start, 0.5 * (start + end), np.nan)
    return start, end, middle


def _held_angles_covered(links, target, box, locks, anchors, step, angles, *, per_angle=False):
    """Whether, with the first locked joint held at each finite angle of its row, the rest are covered.

    (N,) bool over rows (every angle passes), or with ``per_angle`` the (N, M) result per angle.
    """

    def covered(rows, cols):
        ok = np.ones(len(rows), dtype=bool)
        for block in _blocks(np.arange(len(rows)), _PIECES_AT_ONCE):
            r = rows[block]
            chain, moved, smaller, left = _hold(
                links[r], target[r], box, locks, locks[0], angles[r, cols[block]]
            )
            ok[block] = _locks_covered(chain, moved, smaller, left, anchors[1:], step)
        return ok

    finite = np.isfinite(angles)
    if per_angle:
        rows, cols = np.nonzero(finite)
        out = np.ones(angles.shape, dtype=bool)
        out[rows, cols] = covered(rows, cols)
        return out
    # A row fails at its first angle that fails: the angles are taken in groups of growing size
    # (as in _decide), and a failed row is not tested further.  Same angles, same answer.
    out = np.ones(links.shape[0], dtype=bool)
    for group in _groups(angles.shape[1]):
        rows, k = np.nonzero(finite[:, group] & out[:, None])
        if len(rows):
            out[rows[~covered(rows, group[k])]] = False
    return out


def _bad_lock(links, target, box, locks, anchors, step):
    """One lock of chain joints ``locks`` that leaves ``target`` out of reach (one row), or None.

    The angles tried are every angle :func:`_locks_covered` tries (the range's ends, one angle
    inside each piece between the closed-form critical angles, then inside each piece cut at
    the finer cuts too), level by level; the last lock is found where, with every lock held, the
    free joints cannot reach the point (:func:`_chain_reach`), so a lock returned is checked in
    closed form.  Angles in radians, in the order of ``locks``.
    """
    first = locks[0]
    lo, hi = float(box[first, 0]), float(box[first, 1])
    if hi - lo <= 0:
        angles = np.array([lo])
    elif len(locks) == 1:
        _, mids, known = _chain_breaks(links, target, box, first, np.array([lo, hi]))
        angles = np.concatenate([[lo, hi], mids[known]])
    else:
        critical = _lock_critical_angles(links, target, box, locks)
        fine = [critical, _fine_cuts(links, target, box, locks, anchors[0], step)]
        coarse, finer = (_whole_pieces(_cuts(cuts, lo, hi))[2][0] for cuts in ([critical], fine))
        angles = np.concatenate([[lo, hi], coarse, finer])
    for angle in angles[np.isfinite(angles) & (angles >= lo) & (angles <= hi)]:
        chain, moved, smaller, left = _hold(links, target, box, locks, first, angle)
        if len(left) == 0:
            if not _chain_reach(chain, moved, smaller)[0]:
                return [float(angle)]
            continue
        rest = _bad_lock(chain, moved, smaller, left, anchors[1:], step)
        if rest is not None:
            return [float(angle), *rest]
    return None


def ws_witness(arm: Arm, point, limits, joints):
    """A lock of the joints of S, within their ranges, that leaves ``point`` out of reach, or None.

    Parameters
    ----------
    arm : Arm
    point : (2,) array
        A workspace point, metres.
    limits : Limits or (n, 2) array
        Artificial limits (a bare array is in radians).
    joints : sequence of int
        The set S of joints that lock together, 1-based.

    Returns
    -------
    (|S|,) array or None
        Lock angles (radians, one per joint of S in increasing order) after which no configuration
        of the other joints within their physical limits reaches the point (checked in closed
        form); None where the point is in W_S (exactly where :func:`in_ws` says so).

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("planar4r")
    >>> limits = symmetric_limits(arm, [20, 20, 20, 20])
    >>> print(ws_witness(arm, [0.6, 0.6], limits, [2, 3]))
    None
    >>> np.degrees(ws_witness(arm, [1.2, 0.1], limits, [1, 2])).round(6).tolist()
    [20.0, 50.0]
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    joints = check_failures(joints, arm.n, "joints")
    point = check_finite_array(point, "point", shape=(2,)).reshape(1, 2)
    links, target, box, locks, anchors = _lock_setup(arm, point, limits, joints)
    found = _bad_lock(links, target, box, locks, anchors, LOCK_STEP)
    return None if found is None else np.array(found)


def _lock_setup(arm: Arm, points, limits, joints):
    """The chains (one per point) of W_S: links, targets, box, the locked joints' chain indices, θ*.

    ``joints`` is a checked failure set S.  The box holds the physical limits, and the artificial
    ranges of the joints of S; joints that cannot move are merged into rigid links (as for one
    lock: their angles would be isolated points).
    """
    if len(joints) > arm.n - 2:
        raise FtwInputError(
            "joints",
            f"{n_joint_arm(arm.n)} with {len(joints)} joints locked has fewer than two left to move: "
            "W_S has no area",
        )
    box = arm.physical.array.copy()
    locks = [j - 1 for j in joints]
    box[locks] = limits[locks]
    links = np.broadcast_to(np.asarray(arm.links, dtype=complex), (len(points), arm.n)).copy()
    target = _as_complex(points)
    anchors = arm.nominal[locks]
    for k in reversed(range(arm.n)):
        if k not in locks and box[k, 1] - box[k, 0] <= 0:
            links, target, box, shifted = _hold(links, target, box, tuple(locks), k, box[k, 0])
            locks = list(shifted)
    _check_joints(range(links.shape[1]))
    return links, target, box, tuple(locks), anchors


def in_ws(arm: Arm, points, limits, joints, *, within=None) -> np.ndarray:
    """(N,) bool: points in W_S, reachable after every joint of S locks anywhere in its range.

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
        Workspace points, metres.
    limits : Limits or (n, 2) array
        Artificial limits (a bare array is in radians).
    joints : sequence of int
        The set S of joints that lock together, 1-based; one joint is :func:`in_wi`.
    within : (N,) bool array, optional, keyword-only
        Points already known to lie in W_i for every i of S (a caller that has them); the others
        are not members (W_S ⊆ W_i) and are not tested again.

    Returns
    -------
    (N,) bool array
        Whether every lock θ_S in ∏_{i∈S} [a_i, ā_i] leaves the point reachable with the other
        joints inside their physical limits.

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("planar4r")
    >>> in_ws(arm, [[0.6, 0.6], [0.1, 0.0]], symmetric_limits(arm, [10, 10, 10, 10]), [2, 3]).tolist()
    [True, False]
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    joints = check_failures(joints, arm.n, "joints")
    if len(joints) == 1:
        return in_wi(arm, points, limits, joints[0])
    points = check_points(points)
    links, target, box, locks, anchors = _lock_setup(arm, points, limits, joints)
    if within is not None:
        within = np.asarray(within)
        if within.shape != (len(points),) or within.dtype != bool:
            raise FtwInputError(
                "within",
                f"expected {len(points)} booleans, one per point, got shape {within.shape} of {within.dtype}",
            )
    else:
        # W_S ⊆ W_i for every i of S: only points in each of those need the full test.
        within = np.ones(len(points), dtype=bool)
        for j in joints:
            rows = np.flatnonzero(within)
            within[rows] = in_wi(arm, points[rows], limits, j)
    out = np.array(within, dtype=bool)
    for block in _blocks(np.flatnonzero(out), _CHUNK >> 4):
        out[block] = _locks_covered(links[block], target[block], box, locks, anchors, LOCK_STEP)
    return out


def ws_lattice_counts(arm: Arm, points, joints, first_values, rest_values) -> np.ndarray:
    """Per point, how many of a lattice's half-widths of S's first joint keep it in W_S.

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
    joints : sequence of int
        The failure set S (1-based, |S| >= 2).
    first_values : (K,) array
        The lattice's symmetric half-widths Δθ (radians) of S's first joint, increasing.
    rest_values : sequence of arrays
        The half-widths (radians) of each other joint of S.

    Returns
    -------
    (N, K_2, ..., K_k) int array
        For each combination of the other joints' half-widths, the number c of leading values of
        ``first_values`` for which the point is in W_S (the designs 0 .. c - 1).  Each design is
        decided as :func:`in_ws` decides it (both range ends and one angle inside each whole piece
        between cuts; the corners those of the lattice's widest box, :class:`_WidestCuts`, the
        same inside the design's box), so a sweep equals its designs one at a time, except that a
        design is also counted out where a smaller one of the lattice has a bad lock in its range.
    """
    check_arm(arm)
    points = check_points(points)
    joints = check_failures(joints, arm.n, "joints")
    if len(joints) < 2:
        raise FtwInputError("joints", f"expected a set of at least 2 joints, got {list(joints)}")
    values = check_finite_array(first_values, "first_values", shape=(-1,), nonnegative=True)
    if not len(values) or (np.diff(values) <= 0).any():
        raise FtwInputError("first_values", "expected increasing half-widths >= 0 (radians), at least one")
    if isinstance(rest_values, np.ndarray) or len(rest_values) != len(joints) - 1:
        raise FtwInputError(
            "rest_values", f"expected {len(joints) - 1} arrays of half-widths, one per other joint"
        )
    rest_values = [check_finite_array(v, "rest_values", shape=(-1,), nonnegative=True) for v in rest_values]
    lead = joints[0] - 1
    centre = arm.nominal[lead]
    singles = wi_half_widths(arm, points)
    out = np.zeros((len(points), *[len(v) for v in rest_values]), dtype=np.int64)
    shared = _WidestCuts.make(arm, points, joints, values, rest_values)
    for index in itertools.product(*[range(len(v)) for v in rest_values]):
        limits = arm.physical.array.copy()
        limits[lead] = centre + np.array([-values.max(), values.max()])
        within = singles[lead] >= values.min() - _TOL
        for joint, axis, k in zip(joints[1:], rest_values, index, strict=True):
            limits[joint - 1] = arm.nominal[joint - 1] + np.array([-axis[k], axis[k]])
            within &= singles[joint - 1] >= axis[k] - _TOL
        for block in _blocks(np.flatnonzero(within), _CHUNK >> 4):
            out[(block, *index)] = _lattice_count(
                arm, points[block], limits, joints, values, singles[lead][block], shared, block
            )
    return out


class _WidestCuts:
    """The finer cuts of S's first joint (:func:`_fine_cuts`) for a lattice's widest box, per point.

    The corners of two locks found for the widest range of the second hold every corner inside
    any narrower box (a pair is left out only where its curves certainly do not meet in the wide
    box, so nowhere in the narrow one), and the cuts every step are anchored at θ*, the same for
    every range: so one search serves every value of the second joint's range.  (A design on its
    own may solve fewer pairs, its box test being another sufficient one, or more; the corners
    inside its box are the same.)  Found for a point the first time a design needs them, and
    kept.  Three locks or more: None (the caller finds its cuts itself).
    """

    def __init__(self, arm: Arm, points, joints, values, rest_values):
        self.arm, self.points, self.joints = arm, points, joints
        lead = joints[0] - 1
        self.limits = arm.physical.array.copy()
        self.limits[lead] = arm.nominal[lead] + np.array([-values.max(), values.max()])
        for joint, axis in zip(joints[1:], rest_values, strict=True):
            self.limits[joint - 1] = arm.nominal[joint - 1] + np.array([-axis.max(), axis.max()])
        self.found: dict[int, np.ndarray] = {}

    @classmethod
    def make(cls, arm: Arm, points, joints, values, rest_values):
        return cls(arm, points, joints, values, rest_values) if len(joints) == 2 else None

    def __call__(self, rows) -> np.ndarray:
        """(len(rows), K) cuts of the points ``rows`` (indices into the points), NaN-padded."""
        missing = np.array([r for r in rows if int(r) not in self.found], dtype=int)
        if len(missing):
            links, target, box, locks, anchors = _lock_setup(
                self.arm, self.points[missing], self.limits, self.joints
            )
            cuts = _fine_cuts(links, target, box, locks, anchors[0], LOCK_STEP)
            for r, row in zip(missing, cuts, strict=True):
                self.found[int(r)] = row[np.isfinite(row)]
        width = max((len(self.found[int(r)]) for r in rows), default=0)
        out = np.full((len(rows), width), np.nan)
        for k, r in enumerate(rows):
            row = self.found[int(r)]
            out[k, : len(row)] = row
        return out


def _lattice_count(arm: Arm, points, limits, joints, values, single, shared, indices):
    """:func:`ws_lattice_counts` for one combination of the other locks' ranges.

    ``shared``: the finer cuts for the lattice's widest box (:class:`_WidestCuts`) of the points
    ``indices`` (these ``points``), or None to find them here.
    """
    links, target, box, locks, anchors = _lock_setup(arm, points, limits, joints)
    lo, hi = box[locks[0]]
    centre = anchors[0]
    critical = _lock_critical_angles(links, target, box, locks)
    ends = np.tile(np.concatenate([centre - values, centre + values]), (len(points), 1))
    ok = _held_angles_covered(links, target, box, locks, anchors, LOCK_STEP, ends, per_angle=True)
    member = ok[:, : len(values)] & ok[:, len(values) :] & (values <= single[:, None] + _TOL)
    for fine in (False, True):
        # Only rows in W_S at the smallest value can count any design (as in_ws tests only those).
        rows = np.flatnonzero(member[:, 0])
        cand = [critical[rows]]
        if fine:
            cand.append(
                shared(indices[rows])
                if shared is not None
                else _fine_cuts(links[rows], target[rows], box, locks, centre, LOCK_STEP)
            )
        start, end, middle = _whole_pieces(_cuts(cand, lo, hi))
        passed = _held_angles_covered(
            links[rows], target[rows], box, locks, anchors, LOCK_STEP, middle, per_angle=True
        )
        reach = np.maximum(centre - start, end - centre)  # a piece lies in the range of half-width >= reach
        nearest = np.where(np.isfinite(middle) & ~passed, reach, np.inf).min(axis=1, initial=np.inf)
        member[rows] &= values < nearest[:, None] - _TOL
    return np.cumprod(member, axis=1).sum(axis=1)


@dataclasses.dataclass(frozen=True)
class Membership:
    """Membership of N points: ``w0`` (N,), ``wi`` (n, N) for W1..Wn, ``wf`` (N,).

    With a tolerance k >= 2, ``ws`` maps each failure set S (a sorted tuple of 1-based joints,
    |S| = k) to its (N,) mask, and WF = W0 ∩ ⋂ W_S; otherwise ``ws`` is empty.
    """

    w0: np.ndarray
    wi: np.ndarray
    wf: np.ndarray
    ws: dict = dataclasses.field(default_factory=dict)


def membership(arm: Arm, points, limits, *, failures=None) -> Membership:
    """Membership of ``points`` in W0, each Wi, each W_S of the arm's tolerance and WF (Eqs. 4, 6, 7).

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
        Workspace points, metres.
    limits : Limits or (3, 2) array
        Artificial limits (a bare array is in radians).
    failures : sequence of int, optional, keyword-only
        The failure index set F (1-based joints); default ``arm.failures``.

    Returns
    -------
    Membership
        ``w0`` (N,), ``wi`` (n, N) for W1..Wn and ``wf`` (N,) bool arrays; with ``arm.tolerate``
        k >= 2 also ``ws``, one (N,) array per failure set S ⊆ F with |S| = k.

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("pa10")
    >>> m = membership(arm, [[0.0, 0.5]], symmetric_limits(arm, [24.4, 45.1, 40.9]), failures=[2])
    >>> bool(m.w0[0]), bool(m.wf[0])
    (True, True)
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    failures = failure_set(arm, failures)
    points = check_points(points)
    arm.check_tolerate()
    w0 = in_w0(arm, points, limits)
    wi = np.stack([in_wi(arm, points, limits, j) for j in range(1, arm.n + 1)])
    if arm.tolerate == 1:
        return Membership(w0, wi, w0 & wi[[f - 1 for f in failures]].all(axis=0))
    ws = {}
    for joints in arm.failure_sets(failures):
        within = wi[[j - 1 for j in joints]].all(axis=0)
        ws[joints] = in_ws(arm, points, limits, joints, within=within)
    wf = w0 & np.all(list(ws.values()), axis=0)
    return Membership(w0, wi, wf, ws)


def in_wf(arm: Arm, points, limits, *, failures=None) -> np.ndarray:
    """(N,) bool: points in the failure-tolerant workspace WF = W0 ∩ (∩_{i∈F} Wi), Eq. (7).

    With ``arm.tolerate`` k >= 2, WF = W0 ∩ (∩ W_S) over every S ⊆ F with |S| = k.

    Parameters
    ----------
    arm : Arm
    points : (N, 2) array
        Workspace points, metres.
    limits : Limits or (3, 2) array
        Artificial limits (a bare array is in radians).
    failures : sequence of int, optional, keyword-only
        The failure index set F (1-based joints); default ``arm.failures``.

    Returns
    -------
    (N,) bool array
    """
    return membership(arm, points, limits, failures=failures).wf


def _wrap_signed(angle):
    return _turns(angle + np.pi) - np.pi


def _distance_table_chunk(links, z, centre, values2, values3, window):
    lo, hi = float(window[0]), float(window[1])
    candidates = [_singular_angles_complex(links, z, 0)]
    base = np.arctan2(z.imag, z.real)
    for joint, values in ((1, values2), (2, values3)):
        held = np.concatenate([centre[joint] - values, centre[joint] + values])
        candidates.append(_locked_joint_angles(links, z, joint, held, 0, base))
    breaks = _sorted_breaks(candidates, lo, hi)
    start, end = breaks[:, :-1], breaks[:, 1:]
    mids = 0.5 * (start + end)
    known = np.isfinite(mids)
    angles, cosine = _locked_branch_angles(links, z[:, None], 0, np.where(known, mids, lo))
    # Within a segment each branch keeps the class of (|q2 - θ2*|, |q3 - θ3*|) among the
    # lattice values, because every crossing of a lattice value is a breakpoint.
    d2 = np.abs(_wrap_signed(np.stack(angles[1], axis=-1) - centre[1]))
    d3 = np.abs(_wrap_signed(np.stack(angles[2], axis=-1) - centre[2]))
    k2 = np.searchsorted(values2, d2 - _TOL)
    k3 = np.searchsorted(values3, d3 - _TOL)
    gap = np.maximum(np.maximum(start - centre[0], centre[0] - end), 0.0)
    ok = np.broadcast_to((known & (np.abs(cosine) <= _REACH))[..., None], k2.shape)
    gap = np.broadcast_to(gap[..., None], ok.shape)
    n2, n3 = len(values2) + 1, len(values3) + 1
    table = np.full(z.shape[0] * n2 * n3, np.inf)
    rows = np.broadcast_to(np.arange(z.shape[0])[:, None, None], ok.shape)
    flat = (rows * n2 + k2) * n3 + k3
    np.minimum.at(table, flat[ok], gap[ok])
    table = table.reshape(z.shape[0], n2, n3)
    table = np.minimum.accumulate(np.minimum.accumulate(table, axis=1), axis=2)
    return table[:, :-1, :-1]


def w0_distance_table(arm: Arm, points, dtheta2, dtheta3, *, dtheta1_max) -> np.ndarray:
    """For symmetric limits on a lattice: how far joint 1 must reach for each point to be in W0.

    ``table[n, k, l]`` is the distance from θ1* to the projection onto axis 1 of point n's
    self-motion manifold inside |q2 - θ2*| <= dtheta2[k], |q3 - θ3*| <= dtheta3[l].  Point n is
    in W0(Δθ) iff Δθ1 >= table[n, k, l], so one pass serves every Δθ1 (paper Sec. III sweep).
    Breakpoints are found in closed form for every lattice value at once.

    Parameters
    ----------
    points : (N, 2) array
    dtheta2, dtheta3 : (K2,), (K3,) sorted arrays
        Half-widths of joints 2 and 3, radians.
    dtheta1_max : float, keyword-only
        Largest Δθ1 of interest (radians); farther distances come out as inf.

    Returns
    -------
    (N, K2, K3) array
    """
    check_arm(arm)
    points = check_points(points)
    values2 = np.sort(check_finite_array(dtheta2, "dtheta2", shape=(-1,), nonnegative=True))
    values3 = np.sort(check_finite_array(dtheta3, "dtheta3", shape=(-1,), nonnegative=True))
    centre = arm.nominal
    window = np.array([centre[0] - dtheta1_max, centre[0] + dtheta1_max])
    z = _as_complex(np.asarray(points, dtype=float).reshape(-1, 2))
    chunk = max(1024, _CHUNK // max(1, (len(values2) + len(values3)) // 4))
    parts = [
        _distance_table_chunk(arm.links, z[s : s + chunk], centre, values2, values3, window)
        for s in range(0, len(z), chunk)
    ]
    if not parts:
        return np.zeros((0, len(values2), len(values3)))
    return np.concatenate(parts)


def wi_half_widths(arm: Arm, points) -> np.ndarray:
    """(3, N) largest symmetric Δθ_i about θ_i* for which each point is in Wi (Eq. 6); -inf if none.

    Wi depends on the artificial limits only through [a_i, ā_i], so this one number per point
    and joint decides Wi for every symmetric design.
    """
    physical = arm.physical.array
    return np.stack(
        [feasible_intervals(arm, points, j, physical).half_width(arm.nominal[j]) for j in range(arm.n)]
    )


def explain_point(arm: Arm, point, limits, *, failures=None) -> dict:
    """Why one point is or is not in W0, each Wi and WF, in words and numbers (degrees).

    Returns
    -------
    dict
        ``W0``, ``W1`` ... ``Wn``, each W_S of the arm's tolerance, ``WF``: each
        ``{"member": bool, "why": str}``; the Wi entries also list ``uncovered``, the locked angles
        of [a_i, ā_i] (degrees) after which the point cannot be reached with the other joints inside
        their physical limits; a W_S the point is not in gives ``lock``, one lock of S (degrees, a
        witness from :func:`ws_witness`) after which it cannot.
    """
    check_arm(arm)
    limits = limits_array(limits, arm)
    failures = failure_set(arm, failures)
    point = check_finite_array(point, "point", shape=(2,)).reshape(1, 2)
    out = {}
    w0 = bool(in_w0(arm, point, limits)[0])
    out["W0"] = {
        "member": w0,
        "why": "a configuration inside the artificial limits reaches it"
        if w0
        else "no configuration inside the artificial limits reaches it",
    }
    for j in range(arm.n):
        intervals = feasible_intervals(arm, point, j, _wi_limits(arm, limits, j))
        lo, hi = limits[j]
        member = bool(intervals.covers(lo, hi)[0])
        start, end = intervals.breaks[0, :-1], intervals.breaks[0, 1:]
        bad = intervals.known[0] & ~intervals.feasible[0] & (np.minimum(end, hi) > np.maximum(start, lo))
        uncovered = [
            [float(np.degrees(max(s, lo))), float(np.degrees(min(e, hi)))]
            for s, e in zip(start[bad], end[bad], strict=True)
        ]
        if member:
            why = (
                f"for every lock angle θ{j + 1} in {_span_text(lo, hi)} deg the other "
                "joints reach it within their physical limits"
            )
        else:
            spans = _spans_text(uncovered)
            why = (
                f"if joint {j + 1} locks at θ{j + 1} in {spans} deg, no configuration within the physical "
                "limits reaches it"
            )
        out[f"W{j + 1}"] = {"member": member, "why": why, "uncovered": uncovered}
    needed = [f"W{j}" for j in failures]
    if arm.tolerate > 1:
        needed = []
        for joints in arm.failure_sets(failures):
            name = region_name(joints)
            within = np.array([all(out[f"W{j}"]["member"] for j in joints)])
            member = bool(in_ws(arm, point, limits, joints, within=within)[0])
            locks = ", ".join(f"θ{j} in {_span_text(*limits[j - 1])}" for j in joints)
            out[name] = {
                "member": member,
                "why": f"for every lock {locks} deg the other joints reach it within their physical limits",
            }
            if not member:
                out[name].update(_bad_lock_entry(arm, point[0], limits, joints, locks))
            needed.append(name)
    wf = w0 and all(out[name]["member"] for name in needed)
    missing = [name for name in ["W0", *needed] if not out[name]["member"]]
    every = "every Wi of F" if arm.tolerate == 1 else f"every W_S (S ⊆ F, |S| = {arm.tolerate})"
    out["WF"] = {"member": wf, "why": f"in W0 and in {every}" if wf else f"not in {', '.join(missing)}"}
    return out


def _degrees_text(value: float, *, degrees: bool = False) -> str:
    """An angle in degrees to three decimals, trailing zeros left out (-24.4, 20, -6.193)."""
    text = f"{value if degrees else np.degrees(value):.3f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _span_text(lo: float, hi: float, *, degrees: bool = False) -> str:
    return f"[{_degrees_text(lo, degrees=degrees)}, {_degrees_text(hi, degrees=degrees)}]"


def _spans_text(spans) -> str:
    """Spans in degrees, "[a, b], [c, d]", with ends that meet written open: "[a, b), (b, d]".

    Two spans that meet at the printed digits are split by one reachable angle (a point at full
    reach, say), which belongs to neither.
    """
    ends = [[_degrees_text(a, degrees=True), _degrees_text(b, degrees=True)] for a, b in spans]
    opens = [False] + [ends[k][1] == ends[k + 1][0] for k in range(len(ends) - 1)]
    closes = [*opens[1:], False]
    return ", ".join(
        f"{'(' if o else '['}{a}, {b}{')' if c else ']'}"
        for (a, b), o, c in zip(ends, opens, closes, strict=True)
    )


def _bad_lock_entry(arm: Arm, point, limits, joints, locks: str) -> dict:
    """``why`` and ``lock`` (degrees) of a point out of W_S: a lock of S that leaves it out of reach."""
    found = ws_witness(arm, point, limits, joints)
    if found is None:  # in_ws said no, and ws_witness tries the same angles: a guard only
        return {"why": f"some lock {locks} deg leaves it out of reach of the other joints"}
    angles = ", ".join(f"θ{j} = {_degrees_text(a)}" for j, a in zip(joints, found, strict=True))
    named = " and ".join([", ".join(str(j) for j in joints[:-1]), str(joints[-1])])
    return {
        "why": f"if joints {named} lock at {angles} deg, no configuration within the physical limits "
        "reaches it",
        "lock": [round(float(np.degrees(a)), 10) for a in found],
    }
