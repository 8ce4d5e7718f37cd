"""The boundary of each region: W0, W1-W3, WF and W0max (A0max), for any artificial limits."""

from __future__ import annotations

import cmath
import contextlib
import dataclasses
import math
import re

import numpy as np

from ftw._validation import n_joint_arm
from ftw.boundary._shared import _JOIN_TOL, BoundaryError, _angle_in, _limit_name
from ftw.boundary.candidates import (
    _Candidate,
    _candidate_at,
    _chain_circle_arrays,
    box_candidates,
    chain_box_candidates,
    slice_corner_candidates,
    slice_flip_candidates,
)
from ftw.boundary.corners import (
    _active_corners,
    _corner_geometry,
    _corner_velocity,
    _roots,
    chain_corner_candidates,
    chain_flip_candidates,
    chain_slices,
    corner_candidates,
)
from ftw.boundary.loops import Boundary, _loops, _without_duplicates
from ftw.boundary.pieces import (
    _PROBE,
    _distinct_corners,
    _group,
    _piece_ends,
    _piece_points,
    _pieces,
    _probes,
)
from ftw.kinematics import forward
from ftw.membership import failure_set, in_slice, in_w0, in_wi, in_ws, limits_array, region_name
from ftw.robot import TWO_PI, Arm, Folded, fold_frozen, rest_arm

REGIONS = ("W0", "W1", "W2", "W3", "WF", "W0max")  # of a 3R arm; W1 ... Wn for n joints


def _boundary_from_candidates(
    arm: Arm,
    region: str,
    candidates,
    member,
    corners=(),
    *,
    prune=True,
    locked: int | None = None,
    lock_range=None,
    exempt=(),
    loose=True,
) -> Boundary:
    """The region's boundary from its candidate arcs and corner curves, given its membership test.

    Corner curves are first cut down to where sampling says they may be boundary
    (:func:`~ftw.boundary.corners._active_corners`); if the loops then fail to close, every
    corner curve is used whole.  ``locked``: the 0-based joint of a Wi and ``lock_range`` its
    artificial range: its slices then decide most pieces first (:class:`_Slices`; ``exempt``:
    candidates always given the region's own test).  If that does not close, the region is done
    again without them, exactly as before they were used.  Where no attempt closes with vertices
    joined within ``_JOIN_TOL``, each is tried again with the looser ``_LOOSE_JOIN`` (unless
    ``loose`` is false: a W_S, whose attempts cost seconds each and which never closed that way
    where the strict join failed).
    """
    circles = _group(arm, candidates)
    pruned = {}

    def active(on_slice=None):  # each pruning once, for both passes below
        if on_slice not in pruned:
            pruned[on_slice] = _pruned(arm, candidates, member, corners, circles, on_slice)
        return pruned[on_slice]

    attempts = []  # (corner curves, slices), in order
    if locked is not None:
        slices = _Slices(locked, tuple(lock_range), lambda p, theta: in_slice(arm, p, locked, theta), exempt)
        attempts.append(lambda: (active(slices.member) if corners and prune else corners, slices))
    if corners and prune:
        attempts.append(lambda: (active(), None))
    attempts.append(lambda: (corners, None))
    # Every attempt with vertices joined within _JOIN_TOL first; only then the looser joins
    # (checked on a lattice), so that a strict closure is never passed over for a loose one.
    passes = [(_JOIN_TOL,)]
    if loose and _LOOSE_JOIN:
        passes.append(tuple(t * max(1.0, float(arm.reach)) for t in _LOOSE_JOIN))
    strict = None  # what the last strict attempt said: where its pieces do not close
    for joins in passes:
        for attempt in attempts:
            try:
                tried, sliced = attempt()
                return _boundary_from_candidates_once(
                    arm, region, candidates, member, tried, circles, sliced, joins
                )
            except BoundaryError as error:
                if joins is passes[0]:
                    strict = error
    raise strict


def _pruned(arm: Arm, candidates, member, corners, circles, on_slice=None):
    """The corner curves cut down to where they may be boundary (:func:`_active_corners`)."""
    # 21 samples a curve for n >= 4 (half the probes of 41, same areas on 48 random 4R
    # regions to 5e-15 m²: the pieces without a sample inside are probed anyway)
    samples = 41 if arm.n == 3 else 21
    centres = (circles.centre, circles.radius)
    out = []
    for joint in dict.fromkeys(c.locked for c in corners):  # one locked joint, except in a W_S
        group = [c for c in corners if c.locked == joint]
        held = {c.fixed[joint] for c in candidates if c.varying != joint and math.isfinite(c.fixed[joint])}
        out += _active_corners(arm, group, member, centres, held, samples=samples, on_slice=on_slice)
    return out


@dataclasses.dataclass(frozen=True)
class _Slices:
    """The slices S(θ) of a region of one locked joint (Wi is the intersection of its slices).

    ``member(points, theta)`` tests S(θ), one θ per point (:func:`ftw.membership.in_slice`);
    ``lock_range`` is the locked joint's artificial range; ``exempt`` holds the candidates (by
    ``id``) whose circles always get the region's own test.
    """

    locked: int
    lock_range: tuple
    member: object
    exempt: object = ()

    def asks(self, pieces, circles, left, right, traced=()) -> np.ndarray:
        """(P,) bool: the pieces whose two sides the region's own test must decide.

        A circle all of whose arcs hold the locked joint at an end of its range θ bounds Wi only
        where it bounds S(θ) for one of those ends (Wi ⊆ S(θ); a piece inside S(θ) that ran
        along Wi's boundary would run along another candidate curve, which bounds Wi there):
        such a piece is not asked if each of those slices puts both its probes on one side.
        Every other piece is asked: corner pieces, circles with an arc on which the locked joint
        turns, notch circles at a lock inside the range (a gap in the feasible locks opens beside
        them at locks near theirs, while they lie inside every slice: an independent review found
        one on a 4R arm), and circles with an ``exempt`` or ``traced`` arc (a corner curve lying
        on a circle).
        """
        count = len(pieces)
        ends = set(self.lock_range)
        values = []
        for members in circles.members:
            held = {c.fixed[self.locked] for c, *_ in members}
            always = any(id(c) in traced or id(c) in self.exempt for c, *_ in members)
            values.append(None if always or not held <= ends else sorted(held))
        table = np.full((len(values), 2), np.nan)
        for g, v in enumerate(values):
            if v is not None:
                table[g, : len(v)] = v
        locks = np.full((count, 2), np.nan)
        rows = np.flatnonzero(pieces.circle)
        locks[rows] = table[pieces.source[rows]]
        ask = ~np.isfinite(locks[:, 0])
        k, j = np.nonzero(np.isfinite(locks))
        if len(k):
            points = np.concatenate([left[k], right[k]])
            sides = self.member(np.stack([points.real, points.imag], axis=1), np.tile(locks[k, j], 2))
            ask[k[sides[: len(k)] != sides[len(k) :]]] = True
        return ask


def _boundary_from_candidates_once(
    arm: Arm,
    region: str,
    candidates,
    member,
    corners,
    circles,
    slices: _Slices | None = None,
    joins=(_JOIN_TOL,),
) -> Boundary:
    """Group, split, probe, keep, chain: the pipeline of :mod:`ftw.boundary` once.

    ``circles``: the candidates grouped by circle (:func:`~ftw.boundary.pieces._group`);
    ``slices``: the region's slices, which decide most pieces of a Wi for less (:class:`_Slices`);
    ``joins``: the join tolerances tried in turn (m); a boundary closed with one above
    ``_JOIN_TOL`` must also pass :func:`_check_on_lattice`, or the next is tried.
    """
    corners, circular = _distinct_corners(list(corners), circles)
    if circular:
        circles = _group(arm, list(candidates) + circular)
    pieces = _pieces(circles, corners)
    if not pieces:
        return Boundary(region, [], 0.0)
    if len(pieces) > MAX_PIECES:
        raise BoundaryError(
            f"{region} has {len(pieces):,} candidate pieces, more than the {MAX_PIECES:,} ftw probes "
            "(every piece costs two membership tests); its area with an error bound comes from the grid "
            "(ftw area --method grid, ftw.grid_areas)"
        )
    left, right, middles = _probes(arm, circles, pieces)
    n = len(pieces)
    ask = (
        np.ones(n, dtype=bool)
        if slices is None
        else slices.asks(pieces, circles, left, right, {id(c) for c in circular})
    )
    rows = np.flatnonzero(ask)
    probes = np.concatenate([left[rows], right[rows]])
    in_left, in_right = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    inside = member(np.stack([probes.real, probes.imag], axis=1))
    in_left[rows], in_right[rows] = inside[: len(rows)], inside[len(rows) :]
    starts, ends = _piece_ends(circles, pieces)
    radius = np.append(circles.radius, 0.0)[np.where(pieces.circle, pieces.source, -1)]
    length = np.where(pieces.circle, radius * (pieces.end - pieces.start), np.abs(ends - starts))
    boundary = in_left != in_right
    if not (boundary & (length >= _JOIN_TOL)).any():
        return Boundary(region, [], 0.0)  # an empty region (WF often is)

    def close(tol):
        found = _closed(arm, region, circles, pieces, (in_left, starts, ends, middles), boundary, length, tol)
        if tol > _JOIN_TOL:
            _check_on_lattice(arm, found, member)
        return found

    for tol in joins[:-1]:
        try:
            return close(tol)
        except BoundaryError:
            pass
    return close(joins[-1])


# Join tolerances (m, times the reach if over 1 m) tried after _JOIN_TOL, where the pieces do not
# close: two circles tangent at a vertex (W0 of a random 4R arm: an arc of joint 4 inside the
# circle of the singular chain, touching it where joint 1 reaches its limit) cross each other
# at points 1e-5 m apart, and the slivers between them are judged boundary on both sides.
_LOOSE_JOIN = (1e-6, 1e-5)
_TWIN_SAMPLES = 65  # points along each of two pieces between the same vertices, to tell twins


def _closed(arm: Arm, region: str, circles, pieces, sides, boundary, length, tol: float) -> Boundary:
    """The loops of the boundary pieces, vertices joined within ``tol`` (m).

    A boundary piece shorter than ``tol`` is mostly a crossing or touching point computed twice;
    it would close on itself as a loop of its own, so it only bridges a gap the others leave (two
    crossings 1e-7 m apart on a curve, from three circles 5e-8 m apart).  Dropping it, or
    bridging a gap shorter than ``tol`` with a chord, changes the area by less than ``tol``².
    """
    in_left, starts, ends, middles = sides
    long = length >= tol
    edges = boundary & long
    keep = np.flatnonzero(edges)

    def along(rows):
        some = pieces.take(keep[rows])
        fractions = np.linspace(0.0, 1.0, _TWIN_SAMPLES)
        return _piece_points(
            circles, some, some.start[:, None] + (some.end - some.start)[:, None] * fractions
        )

    apart = max(_JOIN_TOL, 2 * _PROBE * float(arm.reach))
    keep = _without_duplicates(keep, in_left, starts, ends, middles[edges], tol, along, apart)
    keep = np.sort(np.concatenate([keep, np.flatnonzero(boundary & ~long)]))  # the order pieces come in
    kept = pieces.take(keep)
    short = length[keep] < tol
    loops, chords = _loops(arm, region, circles, kept, in_left[keep], starts[keep], ends[keep], short, tol)
    area = float(sum(arc.area for loop in loops for arc in loop)) + chords
    return Boundary(region, loops, area)


# The post-failure regions' corner curves and their all-pairs meeting search grow with every
# joint: a 6R arm's W2 asked for arrays of 800,000 pairs x 65 samples and ran out of 24 GiB.
# Beyond this they are reported unresolved (W0 and W0max, arcs only, stay exact for any n).
MAX_EXACT_FAILURE_JOINTS = 5
# Pieces of candidate curves probed at most: W0 of the curled 8R arm has about 600,000 (two
# minutes); W0max of a 7R arm with ±150-170° limits had 1.45 million, and an 8R one far more.
MAX_PIECES = 1_000_000
# From this many joints on, W0's candidates are swept from the rest's boundary (_swept_candidates).
# The same regions to 1e-14 m² from four joints on (5R: 6 times faster); from six, where every
# stratum is thousands of circles, so that the curves of 4R and 5R arms keep their names.
RECURSIVE_W0_JOINTS = 6
_ARTIFICIAL = ("artificial lower", "artificial upper")
_PHYSICAL = ("physical lower", "physical upper")


def _region_setup(arm: Arm, limits: np.ndarray, region: str):
    physical = arm.physical.array
    if region == "W0":
        return limits, [_ARTIFICIAL] * arm.n, (lambda p: in_w0(arm, p, limits))
    if region == "W0max":
        return physical, [_PHYSICAL] * arm.n, (lambda p: in_w0(arm, p, physical))
    joint = int(region[1:]) - 1
    box = physical.copy()
    box[joint] = limits[joint]
    kinds = [_PHYSICAL] * arm.n
    kinds[joint] = _ARTIFICIAL
    return box, kinds, (lambda p: in_wi(arm, p, limits, joint + 1))


def region_boundary(arm: Arm, limits, region: str, *, failures=None, parts=None) -> Boundary:
    """Exact boundary of one region for the given artificial limits.

    Parameters
    ----------
    arm : Arm
    limits : Limits or (n, 2) array (radians)
    region : {"W0", "W1", ..., "Wn", "WF", "W0max"} or a set of joints locking together ("W13")
        W0max is W0 with physical limits only (its area is A0max).  WF is W0 ∩ every W_S of the
        arm's tolerance (the W_i for 1).  A set: ``W`` and its joints in increasing order, at
        most n - 2 of them (:func:`_set_boundary`).
    failures : sequence of int, optional, keyword-only
        Failure index set for WF (1-based), default ``arm.failures``.
    parts : dict, optional, keyword-only
        Boundaries already found for W0, the W_i and the W_S, reused for WF.

    Returns
    -------
    Boundary

    Raises
    ------
    BoundaryError
        When the boundary pieces do not close into loops.
    """
    limits = limits_array(limits, arm)
    names = ("W0", *[f"W{j}" for j in range(1, arm.n + 1)], "WF", "W0max")
    locked_set = _failure_set_of(arm, region)
    if region not in names and locked_set is None:
        from ftw._validation import FtwInputError

        raise FtwInputError(
            "region",
            f"{region!r} is not one of {', '.join(names)}, nor W and the joints of a set that lock "
            f"together (W13: joints 1 and 3; at most {arm.n - 2} of this arm's {arm.n})",
        )
    folded = fold_frozen(arm)
    if folded is not None:
        try:
            return _folded_boundary(arm, folded, limits, region, failures, parts)
        except BoundaryError:
            pass  # rare (1 region of 60 random folded arms, review): the joints left in, as before
        parts = {k: b for k, b in (parts or {}).items() if getattr(b, "folded", None) is None}
    if region not in ("W0", "W0max", "WF") and arm.n > MAX_EXACT_FAILURE_JOINTS:
        raise BoundaryError(
            f"{region} of {n_joint_arm(arm.n)} is not computed exactly: past "
            f"{MAX_EXACT_FAILURE_JOINTS} joints its candidate curves pair up beyond this "
            "machine's memory; its area with an error bound comes from the grid (ftw area --method grid, "
            "ftw.grid_areas)"
        )
    if locked_set is not None:
        return _set_boundary(arm, limits, region, locked_set)
    if region in ("W0", "W0max"):
        box, kinds, member = _region_setup(arm, limits, region)
        if arm.n >= RECURSIVE_W0_JOINTS:
            try:
                candidates = _swept_candidates(arm, box, kinds, region)
            except BoundaryError:  # the rest's boundary did not close: every stratum instead
                pass
            else:
                with contextlib.suppress(BoundaryError):
                    return _boundary_from_candidates(arm, region, candidates, member)
        found = chain_box_candidates if arm.n != 3 else box_candidates
        return _boundary_from_candidates(arm, region, found(arm, box, kinds), member)
    if region != "WF":
        box, kinds, member = _region_setup(arm, limits, region)
        locked = int(region[1:]) - 1
        corners, extra = [], []  # extra: notch and slice-corner circles, always probed in full
        if arm.n != 3:
            candidates = chain_box_candidates(arm, box, kinds)
            slices = chain_slices(arm, box, kinds, locked)
            corners = chain_corner_candidates(arm, box, kinds, locked, slices)
            extra = chain_flip_candidates(arm, box, kinds, locked, slices)
        else:
            candidates = box_candidates(arm, box, kinds)
            if region == "W1":
                extra = slice_corner_candidates(arm, box, kinds)
            else:
                corners = corner_candidates(arm, box, kinds, locked)
                extra = slice_flip_candidates(arm, box, kinds, locked)
        return _boundary_from_candidates(
            arm,
            region,
            candidates + extra,
            member,
            corners,
            # For 3R arms the closed-form Wi test is as cheap as a slice test: no slices.
            locked=locked if arm.n > 3 else None,
            lock_range=limits[locked],
            exempt={id(c) for c in extra},
        )
    failures = failure_set(arm, failures)
    parts = dict(parts or {})
    sets = arm.failure_sets(failures)  # every S of the arm's tolerance (one joint each for 1)
    names = ["W0"] + [region_name(joints) for joints in sets]
    for name in names:
        if name not in parts:
            parts[name] = region_boundary(arm, limits, name)
    candidates, corners = [], []
    # WF lies inside every one of these regions, hence inside the intersection of their boxes:
    # a curve outside it bounds no part of WF, and cuts other curves only where WF is not.
    box = _common_box([parts[name] for name in names])
    if box is None:
        return Boundary("WF", [], 0.0)  # the regions' boxes do not meet: WF is empty
    for name in names:
        for arc in parts[name].arcs:
            if _apart(arc.box, box):
                continue
            low, high = sorted((arc.start, arc.end))
            if arc.kind == "corner":
                corners.append(dataclasses.replace(arc.source, lower=low, upper=high))
            else:
                fixed = [arc.fixed.get(j, math.nan) for j in range(1, arm.n + 1)]
                notch = getattr(arc.source, "notch", None)  # a notch circle's lock moves with the links
                candidates.append(_Candidate(arc.joint - 1, tuple(fixed), arc.conditions, low, high, notch))

    def member(points):
        # Each test only where the previous ones passed: WF = W0 ∩ (∩ W_S).
        inside = in_w0(arm, points, limits)
        for joints in sets:
            rows = np.flatnonzero(inside)
            inside[rows] = in_ws(arm, points[rows], limits, joints)
        return inside

    # The corner curves handed over are already cut to where they bound a Wi: no pruning.
    return _boundary_from_candidates(arm, "WF", candidates, member, corners, prune=False)


def _swept_candidates(arm: Arm, box, kinds, region: str) -> list[_Candidate]:
    """Candidate arcs of W0 (or W0max) from the exact boundary of what joints 2 ... n reach.

    W0 = ∪ e^{iθ1}(l1 + A) over θ1 in its range, A the W0 of the arm of joints 2 ... n in link
    1's frame.  A point of its boundary lies on e^{iθ1}(l1 + ∂A) with θ1 at a limit, or is swept
    by a point p of ∂A that turning θ1 cannot push inside: a vertex of ∂A, or a point of an arc
    where |l1 + p| is stationary (there joint 1 and the arc's joint are on one line with the end
    effector, a stratum of :func:`~ftw.boundary.candidates.chain_box_candidates`).  So the
    candidates are: each arc of ∂A with θ1 at either limit, and the circle about the base of each
    vertex and each stationary point: a few per arc of ∂A, against every stratum of the box
    (thousands past six joints, cut into millions of pieces).  ∂A comes from
    :func:`region_boundary` of the shorter arm (recursively, down to three joints).
    """
    n = arm.n
    widths = box[1:, 1] - box[1:, 0]
    sweeps = np.minimum(widths, TWO_PI) * np.cumsum(arm.links[::-1])[::-1][1:]  # m, at the tip
    if (sweeps < _THIN_REST).any():
        # A rest with a held (or nearly held) joint reaches a curve, or a band so thin that its
        # boundary loses pieces shorter than the joins (a review: W0 came out empty, or 3e-8 m²
        # short): the strata instead.
        raise BoundaryError("a joint of the rest has (almost) no range")
    rest = region_boundary(rest_arm(arm), box[1:], region)
    if not rest.arcs or rest.area <= 0:
        raise BoundaryError("the rest reaches no area")
    l1 = float(arm.links[0])
    ends = []
    if box[0, 1] - box[0, 0] < TWO_PI - 1e-12:  # θ1 at either limit (none for a full turn)
        ends = [(float(box[0, k]), _limit_name(kinds[0][k], 0)) for k in (0, 1)]
    out = []
    for arc in rest.arcs:
        j = arc.joint  # the arc's joint: j + 1 of this arm, index j
        fixed = [math.nan] + [arc.fixed.get(k, math.nan) for k in range(1, n)]
        named = [_renumbered(c) for c in arc.conditions]
        low, high = sorted((arc.start, arc.end))
        for angle, name in ends:
            held = list(fixed)
            held[0] = angle
            out.append(_Candidate(j, tuple(held), (name, *named), low, high))
        # the base's circles: p at the arc's first end, and where |l1 + p| is stationary
        start = complex(*arc.points(2)[0])
        offset = cmath.phase(start - arc.centre) - arc.start  # direction from the centre - angle
        at = [f"q{j + 1} where two curves of W0 of joints 2-{n} meet"] + [
            _limit_name(kinds[j][k], j) for k in (0, 1) if abs(arc.start - box[j, k]) <= 1e-12
        ]
        for angle, text in [(arc.start, at[-1])] + [
            (cmath.phase(l1 + arc.centre) + k * math.pi - offset, f"q{j + 1} on the line of q1 (singular)")
            for k in (0, 1)
        ]:
            inside = _angle_in(angle, (low - 1e-9, high + 1e-9))
            if inside is None:
                continue
            held = list(fixed)
            held[j] = inside
            conditions = list(named)
            # in joint order, where the rest's arc names its other n - 2 joints (a rest with
            # frozen joints names fewer: the text then comes last)
            conditions.insert(j - 1 if len(conditions) == n - 2 else len(conditions), text)
            out.append(_Candidate(0, tuple(held), tuple(conditions), *box[0]))
    return out


def _renumbered(text: str) -> str:
    """A condition of the arm of joints 2 ... n in this arm's numbering (its q1 is q2)."""
    text = _JOINT_SPAN.sub(lambda m: f"joints {int(m.group(1)) + 1}-{int(m.group(2)) + 1}", text)
    return _JOINT_NUMBER.sub(lambda m: f"{m.group(1)}{int(m.group(2)) + 1}", text)


_JOINT_SPAN = re.compile(r"joints (\d+)-(\d+)")  # "W0 of joints 2-6" in a condition
# m: a joint of the rest whose range moves the tip less than this sends W0 to the strata (its
# boundary's features are then too small for the joins, and sweeping them makes whole arcs)
_THIN_REST = 1e-4


def _failure_set_of(arm: Arm, region: str):
    """The 0-based joints of a region of several joints locking together ("W13"), else None."""
    digits = region[1:]
    if not (region.startswith("W") and digits.isdigit() and len(digits) > 1):
        return None
    joints = [int(c) for c in digits]
    if joints != sorted(set(joints)) or joints[0] < 1 or joints[-1] > arm.n or len(joints) > arm.n - 2:
        return None
    return tuple(j - 1 for j in joints)


def _set_boundary(arm: Arm, limits: np.ndarray, region: str, locked: tuple) -> Boundary:
    """W_S of several joints locking together, from the families that bound one joint's W_i.

    The box holds the artificial ranges of the joints of S and the physical limits of the others.
    Candidates: the arcs of the box's critical strata (each joint of S at an end of its range or
    on the line: the boundary of the workspace at a corner of the lock box, and arcs standing
    still to first order in every lock), and, for each joint of S as the one whose lock moves,
    the corner curves and notch circles of its slices with the other joints of S at an end of
    their ranges or on the line.  Where the boundary needs a curve outside these families (a
    fold of the corner curves' two-parameter family, say), the pieces do not close and the
    region is unresolved (:class:`BoundaryError`), never a wrong number.
    """
    box = arm.physical.array.copy()
    kinds = [_PHYSICAL] * arm.n
    for joint in locked:
        box[joint] = limits[joint]
        kinds[joint] = _ARTIFICIAL
    candidates = chain_box_candidates(arm, box, kinds)
    corners, extra, base = [], [], []
    for joint in locked:
        slices = chain_slices(arm, box, kinds, joint)
        found = chain_corner_candidates(arm, box, kinds, joint, slices)
        notches = chain_flip_candidates(arm, box, kinds, joint, slices)
        if locked[0] == 0 and joint != 0:
            base += _base_circles(arm, box, found, notches)
        corners += found
        extra += notches
    joints = [j + 1 for j in locked]

    def member(points):
        return in_ws(arm, points, limits, joints)

    # The lattice the region is checked on: the square one, and the spokes from the base where
    # joint 1 is in S (a missed part is then a strip along a circle about the base).
    points = _square_lattice(arm)
    if locked[0] == 0:
        points = np.concatenate([points, _polar_lattice(arm)])

    def attempt(tried):
        found = _boundary_from_candidates(arm, region, tried, member, corners, loose=False)
        _check_on_lattice(arm, found, member, points)
        return found

    # With the circles about the base first; where those (extra cuts, near-coincident curves)
    # keep the pieces from closing, once more without them: either answer passes the same checks.
    if base:
        try:
            return attempt(candidates + extra + base)
        except BoundaryError:
            pass
    return attempt(candidates + extra)


def _base_circles(arm: Arm, box, corners, notches) -> list[_Candidate]:
    """Circles about the base through the points of the other locks' curves nearest and farthest.

    With joint 1 in S, locking it at α turns the whole workspace of the other locks about the
    base: W_S = ⋂_α R_α V, V the region of the other joints of S with joint 1 held.  In polar
    coordinates a point belongs iff its arc of radius r, over joint 1's range, lies in V; the
    boundary at a lock α inside the range is where that arc touches ∂V tangentially, i.e. at the
    points of ∂V locally nearest to or farthest from the base.  For circles of V those lie on
    the box's strata (joint 1 on the line); for the corner curves and notch circles of the other
    locks they are these circles, and so are the corner curves' ends (vertices of V at the ends
    of their lock's range).  Vertices of V where a corner curve crosses another curve inside
    its range are not among them (as candidates, every such crossing came to 1,400 circles and
    left the pieces unable to close): where one bounds W_S, it is unresolved.  Joint 1 turns
    over its range on each.
    """
    out = []
    radial = []  # (the corner, the lock there, why)
    for corner in corners:
        coefficients = np.array(corner.coefficients)
        theta = np.linspace(corner.lower, corner.upper, 241)
        point, velocity = _corner_velocity(coefficients, corner.sign, theta)
        slope = (np.conj(point) * velocity).real  # ½ d|x|²/dθ
        valid = _corner_geometry(coefficients, corner.sign, theta)[1] >= 0
        k = np.flatnonzero((np.sign(slope[:-1]) * np.sign(slope[1:]) < 0) & valid[:-1] & valid[1:])
        if len(k):

            def gap(t, coefficients=coefficients, sign=corner.sign):
                z, dz = _corner_velocity(coefficients, sign, t)
                return (np.conj(z) * dz).real

            for t in _roots(gap, theta[k], theta[k + 1]):
                radial.append((corner, float(t), "nearest to or farthest from the base"))
        for t, is_valid in ((corner.lower, valid[0]), (corner.upper, valid[-1])):
            if is_valid:
                radial.append((corner, float(t), "at an end of its lock's range"))
    seen = set()  # one arc per point turned back to joint 1 at 0 (the arc is its turn over the range)
    for corner, t, why in radial:
        found = _corner_configuration(arm, box, corner, t)
        if found is None:
            continue
        q, point = found
        start = point * np.exp(-1j * q[0])
        key = (round(float(start.real), 9), round(float(start.imag), 9))
        if key in seen:
            continue
        seen.add(key)
        text = f"joint 1 turns the corner of joint {corner.locked + 1} ({corner.conditions[0]} × "
        text += f"{corner.conditions[1]}) {why}"
        fixed = (math.nan, *q[1:])
        out.append(_Candidate(0, fixed, (text,) + ("",) * (arm.n - 2), *box[0]))
    for notch in notches:
        centre, radius, offset = _chain_circle_arrays(arm.links, notch.varying, np.nan_to_num(notch.fixed))
        if abs(centre) < 1e-12:
            continue  # already a circle about the base
        for side in (1.0, -1.0):  # the farthest and the nearest point of the circle
            q = list(np.nan_to_num(notch.fixed))
            turned = float(np.angle(side * centre / abs(centre))) - float(offset)
            q[notch.varying] = _within_range(turned, box[notch.varying])
            text = f"joint 1 turns the {'farthest' if side > 0 else 'nearest'} point of a notch circle"
            out.append(_Candidate(0, (math.nan, *q[1:]), (text,) + ("",) * (arm.n - 2), *box[0]))
    return out


def _within_range(angle: float, limits) -> float:
    """The angle taken into the joint's range where a whole turn does it, else into (-π, π]."""
    inside = _angle_in(angle, limits)
    return inside if inside is not None else math.remainder(angle, TWO_PI)


def _corner_configuration(arm: Arm, box, corner, theta: float):
    """(joint angles (n,), point) of a corner curve at lock θ, on its first slice (or None)."""
    point = _corner_geometry(np.array(corner.coefficients), corner.sign, theta)[0]
    for stratum in (corner.first, corner.second):
        candidate = _candidate_at(arm, box, stratum, corner.locked, theta, "")
        if candidate is None:
            continue
        q = np.nan_to_num(np.array(candidate.fixed, dtype=float))
        centre, radius, offset = _chain_circle_arrays(arm.links, candidate.varying, q)
        q[candidate.varying] = _within_range(
            float(np.angle(point - centre)) - float(offset), box[candidate.varying]
        )
        x, y = forward(arm, q)
        if abs(complex(x, y) - point) < 1e-9:
            return q, complex(point)
    return None


#: Points a side of the lattice on which a W_S boundary is checked (:func:`_check_on_lattice`).
SET_CHECK_RESOLUTION = 120
_CHECK_CLEARANCE = 1e-4  # m: lattice points nearer the boundary than this are not compared


#: Spokes, and the step along them (m), of the polar lattice of a W_S with joint 1 in S.
POLAR_SPOKES, POLAR_STEP = 24, 5e-4


def _polar_lattice(arm: Arm) -> np.ndarray:
    """Points on ``POLAR_SPOKES`` spokes from the base, ``POLAR_STEP`` apart along each.

    With joint 1 in S, a part of W_S that the families miss is bounded by circles about the base
    (through vertices of the other locks' region, see :func:`_base_circles`): a strip that may be
    a fraction of a millimetre wide and many degrees long, which the square lattice can miss.
    Every strip wider than the step and longer than 15° crosses a spoke at a lattice point.
    """
    radii = np.arange(0.5 * POLAR_STEP, float(arm.reach), POLAR_STEP)
    angles = np.arange(POLAR_SPOKES) * (TWO_PI / POLAR_SPOKES) + 0.1  # off the axes
    z = radii[None, :] * np.exp(1j * angles[:, None])
    return np.stack([z.real.ravel(), z.imag.ravel()], axis=1)


def _square_lattice(arm: Arm, resolution: int | None = None) -> np.ndarray:
    """Points of a ``resolution``² lattice over the arm's reach (``SET_CHECK_RESOLUTION``), inside it."""
    resolution = SET_CHECK_RESOLUTION if resolution is None else resolution
    reach = float(arm.reach)
    axis = (np.arange(resolution) + 0.5) / resolution * 2 * reach - reach
    x, y = np.meshgrid(axis, axis)
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    return points[np.hypot(points[:, 0], points[:, 1]) <= reach]


def _check_on_lattice(arm: Arm, found: Boundary, member, points=None) -> None:
    """Refuse a boundary whose region disagrees with the membership test away from the curves.

    The candidate families of a W_S are not proven complete: where they miss part of a boundary
    loop its pieces do not close, but a whole loop of missing curves (an island, a hole) would be
    missed silently.  The region the loops enclose (even-odd) is compared with ``member`` at
    ``points`` (default :func:`_square_lattice`); a point where they differ farther than
    ``_CHECK_CLEARANCE`` from every curve raises :class:`BoundaryError`.  A loop missed in this
    way would have to fit between the points.
    """
    from matplotlib.path import Path

    points = _square_lattice(arm) if points is None else points
    polygons = []
    for loop in found.loops:
        # about every millimetre and every degree: within 4e-5 m of the curves (radii up to 2 m)
        sampled = [arc.points(_samples(arc))[:-1] for arc in loop]
        polygons.append(np.concatenate(sampled))
    enclosed = np.zeros(len(points), dtype=bool)
    for polygon in polygons:
        enclosed ^= Path(polygon).contains_points(points)
    differ = np.flatnonzero(enclosed != member(points))
    if not len(differ):
        return
    outline = np.concatenate(polygons) if polygons else np.zeros((0, 2))
    closing = [np.roll(p, -1, axis=0) for p in polygons]
    ends = np.concatenate(closing) if closing else np.zeros((0, 2))
    for k in differ:
        if _segment_distance(points[k], outline, ends) > _CHECK_CLEARANCE:
            where = points[k]
            raise BoundaryError(
                f"{found.region}: the boundary found misses a part of the region near "
                f"({where[0]:.6f}, {where[1]:.6f}) m (a loop of curves outside the candidate families)"
            )


def _samples(arc) -> int:
    p = arc.points(17)
    length = float(np.hypot(*np.diff(p, axis=0).T).sum())
    return max(16, int(np.ceil(length / 1e-3)), int(np.ceil(math.degrees(abs(arc.end - arc.start)))))


def _segment_distance(point, starts, ends) -> float:
    """Distance from a point to the nearest of the segments starts[k] -> ends[k]."""
    if not len(starts):
        return math.inf
    d = ends - starts
    length2 = np.maximum((d * d).sum(axis=1), 1e-300)
    t = np.clip(((point - starts) * d).sum(axis=1) / length2, 0.0, 1.0)
    nearest = starts + t[:, None] * d
    return float(np.sqrt(((nearest - point) ** 2).sum(axis=1)).min())


_BOX_MARGIN = 1e-6  # m, around the common box of WF's regions: far above rounding


def _common_box(boundaries):
    """The intersection of the regions' boxes, widened by ``_BOX_MARGIN``; None if empty."""
    boxes = np.array([b.box for b in boundaries])
    low, high = boxes[:, :2].max(axis=0), boxes[:, 2:].min(axis=0)
    if (low > high).any():
        return None
    return np.r_[low - _BOX_MARGIN, high + _BOX_MARGIN]


def _apart(one, other) -> bool:
    """Whether two boxes [x_min, y_min, x_max, y_max] have no point in common."""
    return bool(one[0] > other[2] or one[2] < other[0] or one[1] > other[3] or one[3] < other[1])


def _folded_boundary(arm: Arm, folded: Folded, limits, region: str, failures, parts) -> Boundary:
    """A region of an arm with frozen joints: computed on the shorter arm, told in this arm's joints.

    A frozen joint is a rigid part of a link (:func:`ftw.robot.fold_frozen`): W0, each W_i of a
    moving joint and WF are the shorter arm's, moved by the base offset.  W_i of a frozen joint
    locks it at its one angle: the physical workspace W0max.  A frozen joint in the failure set
    adds nothing to WF (its W_i ⊇ W0).
    """
    if _failure_set_of(arm, region) is not None or (region == "WF" and arm.tolerate > 1):
        # several joints locking together: the shorter arm may tolerate fewer; left unfolded
        raise BoundaryError(f"{region} of several joints locking together is not folded")
    shorter, short_limits = folded.arm, folded.limits(limits)
    name = region
    if region not in ("W0", "WF", "W0max"):  # W1 ... Wn
        joint = folded.joint(int(region[1:]) - 1)
        name = "W0max" if joint is None else f"W{joint + 1}"
    elif region == "WF":
        joints = [folded.joint(j - 1) for j in failure_set(arm, failures)]
        moving = sorted(j + 1 for j in joints if j is not None)
        if not moving:
            name = "W0"  # every failure-prone joint is frozen: WF = W0
        else:
            within = {}
            for given in (parts or {}).values():
                if getattr(given, "folded", None) is not None:
                    within[given.folded.region] = given.folded
            found = region_boundary(shorter, short_limits, "WF", failures=moving, parts=within)
            return _unfolded(arm, folded, found, region)
    return _unfolded(arm, folded, region_boundary(shorter, short_limits, name), region)


_JOINT_NUMBER = re.compile(r"(q|θ|n_J|joint |[ab][\u0332\u0304])(\d+)")
_HELD_AT = re.compile(r"q(\d+) = (-?\d+)°")  # a joint held at an angle (the shorter arm's)
_STRAIGHT = re.compile(r"θ(\d+) = 0 or π")  # a joint straight or folded (the shorter arm's)


def _unfolded(arm: Arm, folded: Folded, found: Boundary, region: str) -> Boundary:
    """A boundary of the shorter arm in the full arm's joints, angles and coordinates."""
    kept, shift, offset = folded.kept, folded.shift, folded.offset
    frozen = {j + 1: angle for j, angle in folded.frozen.items()}

    def held_at(m) -> str:
        j = int(m.group(1)) - 1
        return f"q{j + 1} = {round(float(m.group(2)) - math.degrees(shift[j]), 3):g}°"

    def straight(m) -> str:
        j = int(m.group(1)) - 1
        angle = round(-math.degrees(shift[j]), 3)
        return f"θ{j + 1} = {angle:g}° or {round(angle + (180 if angle <= 0 else -180), 3):g}°"

    def renumbered(text: str) -> str:
        text = _STRAIGHT.sub(straight, _HELD_AT.sub(held_at, text))
        return _JOINT_NUMBER.sub(lambda m: f"{m.group(1)}{kept[int(m.group(2)) - 1] + 1}", text)

    def arc(a):
        j = a.joint - 1
        fixed = {kept[k - 1] + 1: v - shift[k - 1] for k, v in a.fixed.items()}
        fixed.update(frozen)
        ends = a.points(2)  # the shorter arm's end points: the Green's term moves with the offset
        moved = 0.5 * ((ends[1, 1] - ends[0, 1]) * offset.real - (ends[1, 0] - ends[0, 0]) * offset.imag)
        return dataclasses.replace(
            a,
            joint=kept[j] + 1,
            start=float(a.start - shift[j]),
            end=float(a.end - shift[j]),
            fixed=dict(sorted(fixed.items())),
            conditions=tuple(renumbered(c) for c in a.conditions),
            centre=None if a.centre is None else a.centre + offset,
            area=float(a.area + moved),
            links=tuple(float(v) for v in arm.links),
            frame=(float(shift[j]), offset),
        )

    loops = [[arc(a) for a in loop] for loop in found.loops]
    return Boundary(region, loops, found.area, folded=found)
