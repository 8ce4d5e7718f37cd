"""Corner curves of the W_i: the non-circular boundary curves the paper's tables do not have.

With joint 2 or 3 of a 3R arm locked at θ, the two-link arm left changes shape with θ, and a
corner of its workspace (one elbow branch's limit arc crossing the other branch's) moves along a
curve that is not a circle.  Each is held as two circles with centre A + B e^{iθ} and radius
||C + D e^{iθ}| + E| (E = 0 for 3R), so that many are evaluated at once and differentiated in
closed form.  For an arm of n joints the circles are the critical strata of the arm left after
any lock (:func:`chain_slices`, :func:`chain_corner_candidates`); the 3R closed forms
(:func:`corner_candidates`) are the n = 3 instance.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw.boundary._shared import _limit_name
from ftw.boundary.candidates import _Candidate, _candidate_at, strata
from ftw.robot import TWO_PI, Arm


@dataclasses.dataclass(frozen=True)
class _SliceArc:
    """A boundary arc of the workspace left with a joint locked at θ: joint ``joint`` held at ``value``."""

    joint: int
    value: float
    condition: str

    def values(self) -> dict:
        """The joint held on this arc and its value (0-based key), as :meth:`_ChainSlice.values`."""
        return {self.joint: self.value}


def _slice_coefficients(links, locked: int, arc: _SliceArc):
    """(A, B, C, D, E) with the slice arc's circle centred at A + B w, of radius |C + D w|, w = e^{iθ}.

    E (the offset of :func:`_chain_slice_coefficients`, radius ||C + D w| + E|) is 0 for 3R.

    Locked joint 2 (θ = q2): q1 = v gives the circle of joint 3 about l1 e^{iv} + l2 e^{i(v+θ)}
    with radius l3; q3 = v the circle of joint 1 of radius |l1 + (l2 + l3 e^{iv}) w|.
    Locked joint 3 (θ = q3): q1 = v gives the circle of joint 2 about l1 e^{iv} of radius
    |l2 + l3 w|; q2 = v the circle of joint 1 of radius |l1 + l2 e^{iv} + l3 e^{iv} w|.
    """
    l1, l2, l3 = (float(v) for v in links)
    e = complex(math.cos(arc.value), math.sin(arc.value))
    if locked == 1:
        return (l1 * e, l2 * e, l3, 0.0, 0.0) if arc.joint == 0 else (0.0, 0.0, l1, l2 + l3 * e, 0.0)
    if locked == 2:
        return (l1 * e, 0.0, l2, l3, 0.0) if arc.joint == 0 else (0.0, 0.0, l1 + l2 * e, l3 * e, 0.0)
    raise ValueError("corner curves exist for a locked joint 2 or 3 only")


@dataclasses.dataclass(frozen=True)
class _Corner:
    """A curve traced by a crossing of two slice arcs as the locked joint turns over [lower, upper].

    ``coefficients`` holds both slice circles as in :func:`_slice_coefficients`, so that many
    corner curves are evaluated at once (:func:`_corner_geometry`).
    """

    locked: int
    first: _SliceArc
    second: _SliceArc
    sign: float
    lower: float
    upper: float
    coefficients: tuple = dataclasses.field(default=(), repr=False, compare=False)

    @property
    def conditions(self):
        return (self.first.condition, self.second.condition)


_WIDTH = 10  # coefficients of a corner curve: (A, B, C, D, E) of each of its two slice circles


def _corner_table(corners):
    """(K, 10) complex coefficients and (K,) signs of a list of corner curves."""
    coefficients = np.array([c.coefficients for c in corners], dtype=complex).reshape(-1, _WIDTH)
    return coefficients, np.array([c.sign for c in corners], dtype=float)


def _columns(coefficients):
    """The ten coefficient columns of a (..., 10) array (indexing: np.moveaxis costs 25 µs)."""
    coefficients = np.asarray(coefficients)
    return [coefficients[..., k] for k in range(_WIDTH)]


def _offset_radius2(size2, offset):
    """Squared radius (|u| + E)² from |u|² and the offset E (exactly |u|² where E = 0, as for 3R)."""
    offset = offset.real
    if not offset.any():
        return size2
    return size2 + offset * (2 * np.sqrt(size2) + offset)


def _offset_slope(slope, size2, offset):
    """d(|u| + E)²/dθ from d|u|²/dθ: the factor 1 + E/|u| (|u| = 0 leaves the slope, which is 0)."""
    offset = offset.real
    if not offset.any():
        return slope
    size = np.sqrt(size2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return slope * np.where(size > 0, 1 + offset / np.where(size > 0, size, 1), 1.0)


def _corner_geometry(coefficients, sign, theta):
    """Points of corner curves at locked angles ``theta`` and the discriminant h² (m²) there.

    ``coefficients`` (..., 10) and ``sign`` (...) broadcast with ``theta``; the point is the
    crossing of the two slice circles on the side ``sign``, real where h² >= 0.
    """
    w = np.exp(1j * np.asarray(theta, dtype=float))
    a1, b1, c1, d1, e1, a2, b2, c2, d2, e2 = _columns(coefficients)
    centre_a, centre_b = a1 + b1 * w, a2 + b2 * w
    u, v = c1 + d1 * w, c2 + d2 * w
    ra2 = _offset_radius2(u.real * u.real + u.imag * u.imag, e1)
    rb2 = _offset_radius2(v.real * v.real + v.imag * v.imag, e2)
    delta = centre_b - centre_a
    d2 = delta.real * delta.real + delta.imag * delta.imag
    with np.errstate(divide="ignore", invalid="ignore"):
        along = (ra2 - rb2 + d2) / (2 * d2)  # distance along delta from centre_a, over |delta|
        h2 = np.where(d2 > 1e-24, ra2 - along * along * d2, -1.0)
        point = centre_a + delta * (along + 1j * sign * np.sqrt(np.maximum(h2, 0.0) / d2))
    return point, h2


def _crossing(coefficients, theta):
    """The crossing's parts at locked angles ``theta`` and their θ-derivatives (see below)."""
    w = np.exp(1j * np.asarray(theta, dtype=float))
    dw = 1j * w
    a1, b1, c1, d1, e1, a2, b2, c2, d2, e2 = _columns(coefficients)
    centre_a, u, v = a1 + b1 * w, c1 + d1 * w, c2 + d2 * w
    delta = (a2 - a1) + (b2 - b1) * w
    ddelta = (b2 - b1) * dw
    ua2, va2, dd = np.abs(u) ** 2, np.abs(v) ** 2, np.abs(delta) ** 2
    ra2, rb2 = _offset_radius2(ua2, e1), _offset_radius2(va2, e2)
    dra2 = _offset_slope(2 * (np.conj(u) * d1 * dw).real, ua2, e1)
    drb2 = _offset_slope(2 * (np.conj(v) * d2 * dw).real, va2, e2)
    ddd = 2 * (np.conj(delta) * ddelta).real
    with np.errstate(divide="ignore", invalid="ignore"):
        along = (ra2 - rb2 + dd) / (2 * dd)
        dalong = (dra2 - drb2 + ddd) / (2 * dd) - along * ddd / dd
        gamma = ra2 / dd - along * along
        dgamma = dra2 / dd - ra2 * ddd / dd**2 - 2 * along * dalong
    return b1 * dw, centre_a, delta, ddelta, along, dalong, gamma, dgamma


def _corner_velocity(coefficients, sign, theta):
    """Points of corner curves and their derivatives dx/dθ, in closed form (arguments as above).

    Differentiating :func:`_corner_geometry` term by term (dw/dθ = i w) keeps the quadrature
    of :func:`_corner_area_terms` at rounding error; a finite difference of step 1e-6 would
    leave 1e-10 of noise in the derivative.  γ = h²/|Δ|² is the squared half-chord over the
    squared distance of the centres; the curve ends where it reaches 0 (the circles touch).
    """
    dcentre, centre_a, delta, ddelta, along, dalong, gamma, dgamma = _crossing(coefficients, theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        beta = np.sqrt(np.maximum(gamma, 0.0))
        dbeta = np.where(beta > 0, dgamma / (2 * beta), 0.0)
        point = centre_a + delta * (along + 1j * sign * beta)
        velocity = dcentre + ddelta * (along + 1j * sign * beta) + delta * (dalong + 1j * sign * dbeta)
    return point, velocity


def _corner_points(corner: _Corner, theta):
    """(...) complex points of one corner curve at locked angles ``theta``."""
    return _corner_geometry(np.array(corner.coefficients), corner.sign, theta)[0]


def corner_candidates(arm: Arm, box, kinds, locked: int) -> list[_Corner]:
    """Non-circular boundary curves of W2 (locked = 1) or W3 (locked = 2) of a 3R arm.

    With joint 2 or 3 locked at θ, the two-link arm left changes shape with θ, so the corners
    of its workspace where two boundary arcs cross (a joint limit on one elbow branch, another
    limit or the singular circle on the other) move along curves that are not circles.  Each
    is computed pointwise as the crossing of two circles.  (The closed forms of the n = 3 case of
    :func:`chain_corner_candidates`, which gives the same curves; a test holds them equal.)
    """
    box = np.asarray(box, dtype=float)
    links = arm.links
    arcs = []
    for joint in range(3):
        if joint == locked or box[joint, 1] - box[joint, 0] >= TWO_PI - 1e-12:
            continue
        for k in range(2):
            arcs.append(_SliceArc(joint, float(box[joint, k]), _limit_name(kinds[joint][k], joint)))
    # The singular circles of the slice (links left straight or folded) are tangent to the
    # joint-1 limit arcs for every θ and concentric with the others: they make no corners.
    # Two circles centred on the base never cross.
    pairs = [
        (first, second)
        for m, first in enumerate(arcs)
        for second in arcs[m + 1 :]
        if first.joint == 0 or second.joint == 0
    ]
    if not pairs:
        return []
    coefficients = np.array(
        [_slice_coefficients(links, locked, f) + _slice_coefficients(links, locked, s) for f, s in pairs]
    )
    return _pair_corners(locked, pairs, coefficients, np.linspace(box[locked, 0], box[locked, 1], 241))


def _pair_corners(
    locked: int, pairs, coefficients, theta, *, tangent: float = -1.0, on_arcs=None
) -> list[_Corner]:
    """Corner curves of pairs of slice circles: where each pair crosses, over the locked range.

    ``coefficients`` (P, 10) for the pairs, ``theta`` the locked joint's samples.  A pair whose
    discriminant h² stays within ``tangent`` (m²) of 0 at every sample touches along the whole
    range (a face of a stratum against the stratum) and makes no corner.  ``on_arcs(sign, points)``
    (optional) says, per pair and sample, whether the crossing on that side lies on both slice
    arcs (their joints inside their ranges); each curve is then kept where it does, padded to
    the samples around (elsewhere it is no vertex of any slice, so no boundary).
    """
    _, h2 = _corner_geometry(coefficients[:, None, :], 1.0, theta[None, :])
    valid = h2 >= 0
    if tangent > 0:
        valid &= ~(np.abs(h2) <= tangent).all(axis=1)[:, None]
    arcs = {}
    if on_arcs is not None:
        for sign in (1.0, -1.0):
            points = _corner_geometry(coefficients[:, None, :], sign, theta[None, :])[0]
            arcs[sign] = _maybe_on(on_arcs(sign, points))
    # Where the two circles start or stop crossing, refined all at once.
    pair, k = np.nonzero(np.diff(valid.astype(int), axis=1))
    roots = (
        _roots(lambda t: _corner_geometry(coefficients[pair], 1.0, t)[1], theta[k], theta[k + 1])
        if len(pair)
        else np.zeros(0)
    )
    edge = {(int(p), int(i)): float(r) for p, i, r in zip(pair, k, roots, strict=True)}
    out = []
    for index, (first, second) in enumerate(pairs):
        flags = valid[index]
        if not flags.any():
            continue
        changes = np.flatnonzero(np.diff(flags.astype(int)))
        bounds = np.concatenate([[0], changes + 1, [len(theta)]])
        for lo_index, hi_index in zip(bounds[:-1], bounds[1:], strict=True):
            if not flags[lo_index]:
                continue
            lo = edge[(index, lo_index - 1)] if lo_index > 0 else theta[0]
            hi = edge[(index, hi_index - 1)] if hi_index < len(theta) else theta[-1]
            if hi - lo <= 1e-12:
                continue
            for sign in (1.0, -1.0):
                spans = [(lo, hi)]
                if on_arcs is not None:
                    spans = _spans(arcs[sign][index], theta, lo_index, hi_index, lo, hi)
                for a, b in spans:
                    out.append(
                        _Corner(locked, first, second, sign, float(a), float(b), tuple(coefficients[index]))
                    )
    return out


_ARC_SLACK = 0.01  # rad: how far outside its range a joint may seem to be between samples
_SAME_CIRCLE = 1e-12  # of the reach: slice coefficients this close are one circle (or one centre)
_TOUCHING = 1e-13  # of the reach squared: |h²| this small at every sample is two circles touching


def _maybe_on(margin):
    """Samples next to a sample interval where a crossing may lie on both slice arcs.

    ``margin`` (P, S): the least distance (rad) of the slices' joints inside their ranges,
    negative outside.  Between two samples it can rise by about its change there (more near a
    tangency, where that change is large too), so an interval counts where the larger end
    margin is within that change (and ``_ARC_SLACK``) of 0.
    """
    with np.errstate(invalid="ignore"):  # inf - inf: a joint without limits, always on its arc
        change = np.abs(np.diff(margin, axis=1))
    near = np.maximum(margin[:, :-1], margin[:, 1:]) >= -(change + _ARC_SLACK)
    near |= ~np.isfinite(change)
    flags = np.zeros(margin.shape, dtype=bool)
    flags[:, :-1] |= near
    flags[:, 1:] |= near
    return flags


def _spans(flags, theta, lo_index: int, hi_index: int, lo: float, hi: float):
    """Sub-intervals of [lo, hi] where ``flags`` (per sample) hold, padded by one sample each way."""
    marks = flags.copy()
    marks[:lo_index] = False
    marks[hi_index:] = False
    padded = marks.copy()
    padded[1:] |= marks[:-1]
    padded[:-1] |= marks[1:]
    edges = np.flatnonzero(np.diff(np.r_[0, padded.astype(int), 0]))
    out = []
    for begin, end in zip(edges[::2], edges[1::2], strict=True):
        a, b = max(lo, theta[max(begin - 1, 0)]), min(hi, theta[min(end, len(theta) - 1)])
        if b - a > 1e-12:
            out.append((a, b))
    return out


@dataclasses.dataclass(frozen=True)
class _ChainSlice:
    """A boundary circle of the workspace left with joint ``locked`` held at θ, for any n joints.

    The stratum of the arm left: the joints not free held at a limit (``held``; NaN where free
    or locked), the first free joint ``joint`` turning, and the other free joints on its line
    (``collinear``: (joint, flip) pairs, flip 1 for folded back), the Jacobian of the free joints
    of rank one, as in :func:`ftw.boundary.candidates.chain_box_candidates`.
    """

    joint: int
    held: tuple
    collinear: tuple
    names: tuple  # per joint: why it has its value ("" for the turning and the locked joint)
    coefficients: tuple = dataclasses.field(default=(), repr=False, compare=False)

    @property
    def condition(self) -> str:
        return ", ".join(name for name in self.names if name)

    def values(self) -> dict:
        """The joints held at a limit and their values (0-based keys)."""
        return {j: v for j, v in enumerate(self.held) if math.isfinite(v)}


def _segment(links, held, start: int, stop: int, locked: int):
    """The links start..stop-1 in the frame of link ``start`` as C + D w (w = e^{iθ}, θ the lock).

    D is 0 unless the locked joint lies inside the segment (start < locked < stop).  Also the turn
    of the joints held inside it (start < t < stop), to which the lock θ adds when it is inside.
    """
    c, d, turn = 0j, 0j, 0.0
    for t in range(start, stop):
        if t > start and t != locked:
            turn += held[t]
        term = links[t] * complex(math.cos(turn), math.sin(turn))
        if start < locked <= t:
            d += term
        else:
            c += term
    return c, d, turn


def _chain_slice_coefficients(links, locked: int, joint: int, held, collinear):
    """(A, B, C, D, E): the slice circle centred at A + B w, of radius ||C + D w| + E|, w = e^{iθ}.

    The centre is the turning joint's position (it moves with θ when the locked joint comes
    before it); the radius is |Σ s_m |segment m|| over the segments between the free joints
    (s_m = ±1 as they fold), one of which may hold the locked joint (|C + D w|, the others sum
    to ±E).
    """
    a, b = _base_segment(links, held, joint, locked)
    total, moving = 0.0, None
    for start, stop, sign in _free_segments(len(links), joint, collinear):
        c, d, _ = _segment(links, held, start, stop, locked)
        if d != 0:
            moving = (c, d, sign)
        else:
            total += sign * abs(c)
    if moving is None:
        return (a, b, complex(abs(total)), 0j, 0.0)
    c, d, s = moving
    return (a, b, c, d, s * total)


def _free_segments(n: int, joint: int, collinear):
    """(start, stop, sign) of each segment between free joints: ``joint``, then the collinear ones.

    ``sign`` is ±1 as the segments fold (a flip of 1 turns the segment back), as the radius
    Σ s_m |segment m| of :func:`_chain_slice_coefficients` takes them.
    """
    free = [joint, *[j for j, _ in collinear]]
    flips = [0, *[f for _, f in collinear]]
    sign = 1.0
    for m, start in enumerate(free):
        sign = -sign if flips[m] else sign
        yield start, free[m + 1] if m + 1 < len(free) else n, sign


def chain_slice_link_derivatives(links, locked: int, stratum: _ChainSlice) -> np.ndarray:
    """(n, 5) d(A, B, C, D, E)/dl_k of a slice circle (:func:`_chain_slice_coefficients`), k = 1..n.

    A, B, C, D are sums of l_t e^{i·(held angles)}, linear in the links; E and a radius C with
    no moving segment are sums of ±|segment|, whose derivative is Re(conj(c) dc)/|c|.  The
    held angles do not move with the links (they are limits); the collinear joints' do, but
    only along the circle (their Jacobian columns are tangent to it at a singular stratum).
    """
    n = len(links)
    held = [0.0 if math.isnan(v) else v for v in stratum.held]
    out = np.zeros((n, 5), dtype=complex)
    for k in range(n):
        unit = [0.0] * n
        unit[k] = 1.0
        da, db = _base_segment(unit, held, stratum.joint, locked)
        total, dtotal, moving = 0.0, 0.0, None
        for start, stop, sign in _free_segments(n, stratum.joint, stratum.collinear):
            c, d, _ = _segment(links, held, start, stop, locked)
            dc, dd, _ = _segment(unit, held, start, stop, locked)
            if d != 0:
                moving = (dc, dd, sign)
            else:
                total += sign * abs(c)
                dtotal += sign * ((np.conj(c) * dc).real / abs(c) if abs(c) > 0 else 0.0)
        if moving is None:
            out[k] = (da, db, math.copysign(1.0, total) * dtotal, 0.0, 0.0)
        else:
            dc, dd, s_ = moving
            out[k] = (da, db, dc, dd, s_ * dtotal)
    return out


def _base_segment(links, held, joint: int, locked: int):
    """Position of ``joint`` as A + B w: links 0..joint-1 with their joints held (θ at ``locked``)."""
    a, b, turn = 0j, 0j, 0.0
    for t in range(joint):
        if t != locked:
            turn += held[t]
        term = links[t] * complex(math.cos(turn), math.sin(turn))
        if t >= locked:
            b += term
        else:
            a += term
    return a, b


def chain_slices(arm: Arm, box, kinds, locked: int) -> list[_ChainSlice]:
    """Every critical stratum of the arm left with joint ``locked`` held, as slice circles.

    Free sets F of the other joints (joints with a full turn always free), the rest at their
    limits, the free joints after the first on its line (both ways): the candidate boundary arcs
    of the workspace at each lock θ.
    """
    box = np.asarray(box, dtype=float)
    n = arm.n
    links = [float(v) for v in arm.links]
    out = []
    for free, held, names, flips in strata(box, kinds, [k for k in range(n) if k != locked]):
        collinear = tuple(zip(free[1:], flips, strict=True))
        for (j, f), p in zip(collinear, free, strict=False):
            names[j] = f"q{j + 1} {'folded onto' if f else 'on'} the line of q{p + 1} (singular)"
        values_held = [0.0 if math.isnan(v) else v for v in held]
        coefficients = _chain_slice_coefficients(links, locked, free[0], values_held, collinear)
        out.append(_ChainSlice(free[0], tuple(held), collinear, tuple(names), coefficients))
    return out


def chain_flip_candidates(arm: Arm, box, kinds, locked: int, slices=None) -> list[_Candidate]:
    """Circles where two slice circles on one centre have equal radii at a lock θ0 (any n joints).

    Two critical strata of the arm left whose circles share a centre for every lock never cross,
    but where their radii become equal the workspace's boundary switches from one to the other,
    and W_i can have a notch bounded by that circle at θ0: the n-joint form of
    :func:`ftw.boundary.candidates.slice_flip_candidates`.  Returned as circles of the first
    stratum's turning joint with the locked joint held at θ0.  ``slices``: :func:`chain_slices`
    of the box, if already made.
    """
    box = np.asarray(box, dtype=float)
    slices = chain_slices(arm, box, kinds, locked) if slices is None else slices
    table = np.array([s.coefficients for s in slices], dtype=complex).reshape(-1, 5)
    scale = float(arm.reach)
    same = (np.abs(table[:, None, 0] - table[None, :, 0]) < _SAME_CIRCLE * scale) & (
        np.abs(table[:, None, 1] - table[None, :, 1]) < _SAME_CIRCLE * scale
    )
    first, second = np.nonzero(np.triu(same, 1))
    if not len(first):
        return []
    theta = np.linspace(box[locked, 0], box[locked, 1], 241)

    def gap(rows, t):
        w = np.exp(1j * t)
        out = []
        for side in (first, second):
            u = table[side[rows], 2] + table[side[rows], 3] * w
            out.append(_offset_radius2(u.real * u.real + u.imag * u.imag, table[side[rows], 4]))
        return out[0] - out[1]

    every = np.arange(len(first))
    g = gap(every[:, None], theta[None, :])
    flat = (np.abs(g) <= _TOUCHING * scale**2).all(axis=1)  # the same circle at every lock
    rows, k = np.nonzero((np.sign(g[:, :-1]) * np.sign(g[:, 1:]) < 0) & ~flat[:, None])
    roots = []
    if len(rows):
        roots = list(zip(rows, _roots(lambda t: gap(rows, t), theta[k], theta[k + 1]), strict=True))
    rows, k = np.nonzero((g == 0) & ~flat[:, None])
    roots += list(zip(rows, theta[k], strict=True))
    out = []
    for row, theta0 in roots:
        one, other = slices[first[row]], slices[second[row]]
        text = f"other stratum at {other.condition} (joint {locked + 1} locked)"
        candidate = _candidate_at(arm, box, one, locked, float(theta0), text, notch=(locked, one, other))
        if candidate is not None:
            out.append(candidate)
    return out


def chain_corner_candidates(arm: Arm, box, kinds, locked: int, slices=None) -> list[_Corner]:
    """Non-circular boundary curves of W_i (i = ``locked`` + 1) of an arm of any number of joints.

    With joint i locked at θ the arm left has n - 1 joints, and the corners of its workspace, where
    the circles of two of its critical strata (:func:`chain_slices`) cross, move with θ.  Pairs on
    one centre never cross (they meet where their radii are equal: see
    :func:`chain_flip_candidates`), and a stratum touches its faces all along (no corner).
    ``slices``: :func:`chain_slices` of the box, if already made.
    """
    box = np.asarray(box, dtype=float)
    slices = chain_slices(arm, box, kinds, locked) if slices is None else slices
    table = np.array([s.coefficients for s in slices], dtype=complex).reshape(-1, 5)
    scale = float(arm.reach)
    close = np.abs(table[:, None, :] - table[None, :, :]) < _SAME_CIRCLE * scale
    # One circle for strata on the same circle at every lock (q4 = ±b4 of a symmetric range
    # give one circle of joint 3): their crossings would be one curve twice, over different
    # stretches.  A crossing is on the circle's arcs where it is on any of theirs.
    leader = close.all(axis=2).argmax(axis=1)
    unique = np.flatnonzero(leader == np.arange(len(slices)))
    members = [np.flatnonzero(leader == u) for u in unique]
    same = close[np.ix_(unique, unique)][:, :, :2].all(axis=2)  # one centre at every lock
    first, second = (unique[side] for side in np.nonzero(np.triu(~same, 1)))
    if not len(first):
        return []
    pairs = [(slices[f], slices[s]) for f, s in zip(first, second, strict=True)]
    coefficients = np.concatenate([table[first], table[second]], axis=1)
    theta = np.linspace(box[locked, 0], box[locked, 1], 241)
    centre, offset, fine = _slice_frames(slices, arm.links, box, locked, theta)
    lows = np.array([box[s.joint, 0] for s in slices])
    widths = np.array([box[s.joint, 1] - box[s.joint, 0] for s in slices])
    depth = max(len(m) for m in members)
    # per slice kept: its group's members, the first repeated to a common length
    grouped = {int(u): np.resize(m, depth) for u, m in zip(unique, members, strict=True)}

    def on_arcs(sign, points):
        margin = np.full(points.shape, np.inf)
        for side in (first, second):
            rows = np.array([grouped[int(v)] for v in side])
            best = np.full(points.shape, -np.inf)
            for column in range(depth):
                member = rows[:, column]
                turn = np.angle(points - centre[member]) - offset[member]
                here = np.minimum(fine[member], _range_margin(turn, lows[member], widths[member]))
                best = np.maximum(best, here)
            margin = np.minimum(margin, best)
        return margin

    return _pair_corners(locked, pairs, coefficients, theta, tangent=_TOUCHING * scale**2, on_arcs=on_arcs)


def _range_margin(angle, low, width):
    """Signed distance (rad) of angles inside [low, low + width] mod 2π: negative outside."""
    low, width = np.asarray(low, dtype=float), np.asarray(width, dtype=float)
    if low.ndim:
        low, width = low[:, None], width[:, None]
    if np.ndim(width) == 0 and width >= TWO_PI - 1e-12:
        return np.full(np.shape(angle), np.inf)
    u = np.mod(angle - low, TWO_PI)
    inside = np.minimum(u, width - u)
    outside = -np.minimum(u - width, TWO_PI - u)
    return np.where(width >= TWO_PI - 1e-12, np.inf, np.where(u <= width, inside, outside))


def _slice_frames(slices, links, box, locked: int, theta):
    """Per slice circle and locked angle: centre, zero direction, collinear joints' margins.

    Each (K, S): the circle's centre (A + B w of its coefficients); the turning joint's zero
    direction; how far inside their ranges the collinear joints are (rad, negative outside).  A
    point x on the circle is reached with the turning joint at arg(x - centre) - offset.  The
    segments between free joints are :func:`_segment`'s, evaluated at every lock.
    """
    links = [float(v) for v in links]
    n = len(links)
    theta = np.asarray(theta, dtype=float)
    w = np.exp(1j * theta)
    shape = (len(slices), len(theta))
    centre, offset = np.zeros(shape, complex), np.zeros(shape)
    fine = np.full(shape, np.inf)
    for k, stratum in enumerate(slices):
        held = [0.0 if math.isnan(v) else v for v in stratum.held]
        joint = stratum.joint
        a, b = stratum.coefficients[:2]
        centre[k] = a + b * w
        heading = sum(held[t] for t in range(joint) if t != locked) + (theta if locked < joint else 0.0)
        free = [joint, *[j for j, _ in stratum.collinear]]
        flips = [0, *[f for _, f in stratum.collinear]]
        vectors = []
        for m, start in enumerate(free):
            stop = free[m + 1] if m + 1 < len(free) else n
            c, d, turn = _segment(links, held, start, stop, locked)
            vectors.append((c + d * w, turn + (theta if start < locked < stop else 0.0)))
        total, sign = np.zeros(len(theta)), 1.0
        for m in range(len(free)):
            sign = -sign if flips[m] else sign
            total = total + sign * np.abs(vectors[m][0])
            if m:
                before, between = vectors[m - 1]
                angle = np.angle(before) - between - np.angle(vectors[m][0]) + math.pi * flips[m]
                g = free[m]
                fine[k] = np.minimum(fine[k], _range_margin(angle, box[g, 0], box[g, 1] - box[g, 0]))
        offset[k] = heading + np.angle(vectors[0][0]) + np.where(total < 0, math.pi, 0.0)
    return centre, offset, fine


def _newton_roots(function, a, b, *, iterations: int = 30):
    """Roots in brackets [a, b] of ``function(x) -> (value, slope)``, by safeguarded Newton.

    A Newton step that leaves the bracket (kept around the sign change) is replaced by
    bisection; every bracket is refined at once.
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fa, fb = function(a)[0], function(b)[0]
    # From the end nearer a zero: a crossing at a sample point puts a rounding-sized value,
    # of either sign, at one end.
    x = np.where(np.abs(fa) <= np.abs(fb), a, b)
    for _ in range(iterations):
        value, slope = function(x)
        # Keep the bracket around the sign change.
        left = np.sign(value) == np.sign(fa)
        a, fa = np.where(left, x, a), np.where(left, value, fa)
        b = np.where(left, b, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(slope != 0, value / slope, np.inf)
        scale = np.maximum(1.0, np.abs(x))
        # Done where the step or the value is at rounding, or the bracket has closed around x (a
        # near-double root: the slope vanishes there and the step is meaningless).
        done = (np.abs(step) <= 4e-15 * scale) | (np.abs(value) <= 1e-15) | (np.abs(b - a) <= 1e-13 * scale)
        nxt = x - step
        inside = (nxt >= np.minimum(a, b)) & (nxt <= np.maximum(a, b))
        x = np.where(done, x, np.where(inside, nxt, 0.5 * (a + b)))
        if done.all():
            break
    return x


def _roots(function, a, b, *, iterations: int = 60, small: float = 1e-13, freeze: bool = False):
    """Roots of a vectorised ``function`` in brackets [a, b] (arrays), by the Illinois method.

    Each bracket must hold a sign change (or a zero at an end); all are refined at once.  Done
    where the bracket is down to rounding or |value| < ``small``.  ``freeze``: a bracket done
    stays as it is while the others go on (else it is stepped on, as it always was here: a zero
    at an end can then leave the bracket, so the answer depended on the other brackets).
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fa, fb = function(a), function(b)
    for _ in range(iterations):
        # Done where the bracket is down to rounding or the value is (m² or m²/rad of g).
        done = (np.abs(b - a) <= 1e-13 * np.maximum(1.0, np.abs(a))) | (np.abs(fb) < small) | (fa == 0)
        if done.all():
            break
        if freeze and done.any():
            a_done, b_done, fa_done, fb_done = a[done], b[done], fa[done], fb[done]
        denominator = fb - fa
        c = np.where(
            denominator != 0, b - fb * (b - a) / np.where(denominator != 0, denominator, 1), 0.5 * (a + b)
        )
        c = np.where((c > np.minimum(a, b)) & (c < np.maximum(a, b)), c, 0.5 * (a + b))
        fc = function(c)
        same = np.sign(fc) == np.sign(fb)
        # Illinois: halve the kept end's value when the same end is kept twice in a row.
        fa = np.where(same, fa * 0.5, fb)
        a = np.where(same, a, b)
        b, fb = c, fc
        if freeze and done.any():
            a[done], b[done], fa[done], fb[done] = a_done, b_done, fa_done, fb_done
    return np.where(np.abs(fa) < np.abs(fb), a, b)


_GAUSS = np.polynomial.legendre.leggauss(48)
_TOUCH_ITERATIONS = 8


def _touching(coefficients, end, toward):
    """The angles beyond ``end`` (on the side away from ``toward``) where the two circles touch.

    Newton's method on γ(θ) from ``end``, for the rows whose first step lands within the span
    |toward - end| beyond it (a root farther away, or missed where γ bends, leaves the cosine
    rule accurate); NaN where it finds no simple root within one span.
    """
    *_, gamma, dgamma = _crossing(coefficients, end)
    span = np.abs(toward - end)
    outward = np.sign(end - toward)
    with np.errstate(divide="ignore", invalid="ignore"):
        first = -(gamma / dgamma) * outward  # the first step, measured away from the curve
    rows = np.nonzero((first >= -1e-12 * np.maximum(span, 1.0)) & (first <= span))[0]
    out = np.full(np.shape(end), np.nan)
    if not len(rows):
        return out
    coefficients = np.broadcast_to(coefficients, (*np.shape(end), np.shape(coefficients)[-1]))[rows]
    end, span, outward = end[rows], span[rows], outward[rows]
    root = end + first[rows] * outward
    for _ in range(_TOUCH_ITERATIONS):
        *_, gamma, dgamma = _crossing(coefficients, root)
        with np.errstate(invalid="ignore"):
            # A simple root: γ at rounding within a Newton step (γ is a difference of O(1) terms).
            simple = np.abs(gamma) <= np.abs(dgamma) * (1e-12 * span + 1e-15)
        if np.all(simple | ~np.isfinite(root)):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            root = root - np.where(simple, 0.0, np.where(dgamma != 0, gamma / dgamma, np.nan))
    beyond = (root - end) * outward
    with np.errstate(invalid="ignore"):
        ok = simple & (beyond >= -1e-12 * np.maximum(span, 1.0)) & (beyond <= span)
    out[rows] = np.where(ok, root, np.nan)
    return out


def _corner_rule(coefficients, start, end):
    """Quadrature nodes θ (R, 96) and weights (dθ included) for corner curves from ``start`` to ``end``.

    Where the two crossing circles touch at an end of the curve, x grows like the square root of
    the distance to that angle, and so does it within a few nodes' width beyond the end: a
    corner piece that starts at a crossing or a range end just past a tangency.  Each half of
    the interval is therefore integrated in s with θ = r ∓ s², r the angle where the circles
    touch beyond its end (:func:`_touching`), which makes the integrand smooth; a half with no
    such angle within half a span gets the cosine rule θ - end ∝ 1 - cos u, as a curve ending
    exactly at a tangency needs.  96 nodes in all.
    """
    nodes, weights = _GAUSS
    start, end = np.asarray(start, dtype=float)[:, None], np.asarray(end, dtype=float)[:, None]
    coefficients = np.asarray(coefficients)[:, None, :]
    middle = 0.5 * (start + end)
    near, far = np.concatenate([start, end]), np.concatenate([middle, middle])  # the two halves
    root = _touching(np.concatenate([coefficients, coefficients]), near, far)
    found = np.isfinite(root)
    side = np.sign(near - far)  # θ = r - side·s², s from √distance (at near) to √(distance + L/2)
    distance = np.where(found, np.maximum((root - near) * side, 0.0), 0.0)
    s0, s1 = np.sqrt(distance), np.sqrt(distance + np.abs(near - far))
    s = 0.5 * (s0 + s1) + 0.5 * (s1 - s0) * nodes
    substituted = near + side * (distance - s * s)
    # No such angle: the old rule's half, θ - near growing like the square of the node.
    u = 0.25 * np.pi * (nodes + 1)
    clustered = near + (far - near) * (1 - np.cos(u))
    theta = np.where(found, substituted, clustered)
    weight = np.where(found, (s1 - s0) * s, 0.25 * np.pi * np.abs(far - near) * np.sin(u))
    weight = np.concatenate([np.sign(end - start)] * 2) * weight * weights
    count = len(start)
    return np.concatenate([theta[:count], theta[count:]], axis=1), np.concatenate(
        [weight[:count], weight[count:]], axis=1
    )


def _corner_area_terms(coefficients, sign, start, end) -> np.ndarray:
    """½∫(x dy - y dx) along corner curves (rows of ``coefficients``) from ``start`` to ``end``.

    Not circles, so no closed form: quadrature (:func:`_corner_rule`) that follows the
    square-root behaviour where the two crossing arcs touch at or just beyond an end.  Converges
    to rounding error, except at an end on a tangency: there γ is a difference of O(1) terms, so
    the touching angle is known to ~1e-15 rad, and the √ turns that into ~1e-9 m² (either way:
    the cosine rule about the end itself is off by as much where the root lies just beyond it).
    """
    theta, weight = _corner_rule(coefficients, start, end)
    coefficients, sign = np.asarray(coefficients)[:, None, :], np.asarray(sign, dtype=float)[:, None]
    x, velocity = _corner_velocity(coefficients, sign, theta)
    integrand = 0.5 * (np.conj(x) * velocity).imag
    return (integrand * weight).sum(axis=1)


def _sector_probes(coefficients, theta, points, step):
    """(4, P) points ``step`` from each corner point into the four sectors its two circles make.

    At a crossing of two slice circles the slice S(θ), if those are its only boundary curves
    there, is a union of the four sectors between them; the probes tell which.  NaN where the
    circles (nearly) touch, so that no sector is told apart.
    """
    w = np.exp(1j * np.asarray(theta, dtype=float))
    a1, b1, *_, a2, b2 = _columns(coefficients)[:7]
    first, second = 1j * (points - (a1 + b1 * w)), 1j * (points - (a2 + b2 * w))  # the tangents
    with np.errstate(divide="ignore", invalid="ignore"):
        first, second = first / np.abs(first), second / np.abs(second)
        out = []
        for direction in (first + second, first - second, second - first, -first - second):
            out.append(points + step * direction / np.abs(direction))
        out = np.array(out)
    apart = np.abs((np.conj(first) * second).imag) > 1e-6
    return np.where(apart[None, :], out, np.nan)


def _on_slice_boundary(on_slice, coefficients, theta, points, step) -> np.ndarray:
    """(P,) bool: each corner point may be on the boundary of its slice S(θ) (``on_slice`` tests S).

    False only where its four sectors are all inside S(θ) (the crossing is inside the slice) or
    all outside (the point is outside the slice, so outside the region too).
    """
    probes = _sector_probes(coefficients, theta, points, step)
    unsure = ~np.isfinite(probes).all(axis=0)
    flat = np.where(np.isfinite(probes), probes, 0.0).ravel()
    inside = on_slice(np.stack([flat.real, flat.imag], axis=1), np.tile(theta, 4)).reshape(4, -1)
    return unsure | (inside.any(axis=0) & ~inside.all(axis=0))


def corner_area_term(corner: _Corner, start: float, end: float) -> float:
    """½∫(x dy - y dx) along one corner curve from locked angle ``start`` to ``end`` (m²)."""
    coefficients, sign = _corner_table([corner])
    return float(_corner_area_terms(coefficients, sign, [start], [end])[0])


_ON_CIRCLE = 1e-9  # m; a corner sample this close to a circle all along lies on it (no crossings)
_PROBED = 1e-12  # rad; pieces shorter than this are crossings found twice, not pieces


def _active_corners(arm: Arm, corners, member, circles, held=(), samples: int = 41, on_slice=None):
    """Corner curves cut down to where they may be boundary: probed pieces and samples.

    A corner curve is boundary, or not, along the whole of each piece between its crossings with
    the other candidate curves and the locked joint's ``held`` values (where it touches a singular
    circle, see :func:`ftw.boundary.pieces._corner_crossings`).  Each curve is probed on both sides
    at ``samples`` points and at the middle of every piece that holds none of them inside
    (:func:`_unsampled_pieces`; ``circles`` are the candidate circles' (centres, radii)).  The
    stretches kept hold every active sample and piece, padded to the samples around them; the rest
    is left out.  If the loops do not close, the caller retries with every corner whole.

    ``on_slice(points, theta)``, if given, tests the slice S(θ) of the region's locked joint held
    at θ (the region is the intersection of its slices).  A crossing that bounds the region where
    the locked joint is at θ is on the boundary of S(θ): a sample whose four sectors are all
    inside S(θ) (the crossing inside the slice) or all outside (then outside the region too) is
    not active, and only the others get the region's own, far dearer, test
    (:func:`_on_slice_boundary`).  A stretch of corner curve inside its slices bounds the region
    only where another candidate curve runs along it, and that one is kept.
    """
    if not corners:
        return corners
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    t = lower[:, None] + (upper - lower)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
    z = _corner_geometry(coefficients[:, None, :], sign[:, None], t)[0]
    meet = isinstance(corners[0].first, _ChainSlice)  # strata touching their faces: n >= 4 only
    rows, middles = _unsampled_pieces(coefficients, sign, lower, upper, samples, circles, held, meet)
    extra, velocity = _corner_velocity(coefficients[rows], sign[rows], middles)
    points = np.concatenate([z.ravel(), extra])
    tangent = np.concatenate([np.gradient(z, axis=1).ravel(), velocity])
    size = np.abs(tangent)
    normal = np.where(size > 0, 1j * tangent / np.where(size > 0, size, 1), 1j)
    offset = 1e-7 * arm.reach * normal
    probes = np.concatenate([points + offset, points - offset])
    xy = np.stack([probes.real, probes.imag], axis=1)
    if on_slice is None:
        inside = member(xy).reshape(2, -1)
    else:
        theta = np.concatenate([t.ravel(), middles])
        owner = np.concatenate([np.repeat(np.arange(len(corners)), samples), rows])
        step = 1e-7 * arm.reach
        ask = np.flatnonzero(_on_slice_boundary(on_slice, coefficients[owner], theta, points, step))
        inside = np.zeros((2, len(points)), dtype=bool)
        inside[:, ask] = member(np.concatenate([xy[ask], xy[len(points) + ask]])).reshape(2, -1)
    active = inside[0] != inside[1]
    # Pad by one sample each way: a stretch starts somewhere between its first active sample
    # and the one before.  An active piece between two samples marks both.
    flags = active[: z.size].reshape(z.shape)
    padded = flags.copy()
    padded[:, 1:] |= flags[:, :-1]
    padded[:, :-1] |= flags[:, 1:]
    hit = active[z.size :]
    interval = _sample_interval(middles[hit], lower[rows[hit]], upper[rows[hit]], samples)
    padded[rows[hit], interval] = True
    padded[rows[hit], interval + 1] = True
    out = []
    for corner, row, marks in zip(corners, t, padded, strict=True):
        edges = np.flatnonzero(np.diff(np.r_[0, marks.astype(int), 0]))
        for begin, end in zip(edges[::2], edges[1::2], strict=True):
            lo = row[max(begin - 1, 0)]
            hi = row[min(end, samples - 1)]
            out.append(dataclasses.replace(corner, lower=float(lo), upper=float(hi)))
    return out


def _sample_interval(parameters, lower, upper, samples: int) -> np.ndarray:
    """Index j of the sample interval [t_j, t_j+1] holding each parameter (samples evenly spread)."""
    spacing = (upper - lower) / (samples - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        index = np.floor((parameters - lower) / np.where(spacing > 0, spacing, 1))
    return np.clip(np.nan_to_num(index).astype(int), 0, samples - 2)


def _unsampled_pieces(coefficients, sign, lower, upper, samples: int, circles, held, meet: bool = False):
    """(rows, parameters): the middle of every piece of a corner curve with no coarse sample inside.

    The pieces run between the curve's cuts (:func:`_corner_cuts`).  A sample at a piece's end is
    a vertex where other curves meet, whose probes say nothing of the piece: only samples strictly
    inside count.
    """
    rows, values = _corner_cuts(coefficients, sign, lower, upper, circles, held, meet=meet)
    order = np.lexsort((values, rows))
    rows, values = rows[order], values[order]
    pair = np.flatnonzero((rows[1:] == rows[:-1]) & (values[1:] - values[:-1] > _PROBED))
    row, start, end = rows[pair], values[pair], values[pair + 1]
    spacing = (upper - lower)[row] / (samples - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        index = np.floor((start - lower[row]) / np.where(spacing > 0, spacing, 1)) + 1
    inside = lower[row] + index * spacing < end
    return row[~inside], 0.5 * (start[~inside] + end[~inside])


_STEP = 0.009  # rad; corner curves are sampled this finely for crossings, ...
_SAMPLES = (33, 193)  # ... with at least and at most this many samples a curve


def _sample_curves(coefficients, sign, lower, upper, step: float = _STEP):
    """All corner curves sampled in one evaluation, about one sample every ``step`` radians.

    Returns (counts, owner, t, z): samples per curve, and per sample its curve, parameter, point.
    """
    counts = np.clip(np.ceil((upper - lower) / step), *_SAMPLES).astype(int)
    owner = np.repeat(np.arange(len(lower)), counts)
    position = np.arange(owner.size) - (np.cumsum(counts) - counts)[owner]
    t = lower[owner] + (upper - lower)[owner] * position / (counts[owner] - 1)
    return counts, owner, t, _corner_geometry(coefficients[owner], sign[owner], t)[0]


def _corner_cuts(coefficients, sign, lower, upper, circles, held, step: float = _STEP, *, meet: bool = False):
    """(rows, parameters) where corner curves may change from boundary to not: every end and cut.

    Cuts: crossings with the ``circles`` ((centres, radii): a secant between samples about ``step``
    radians apart, 33 to 193 a curve as in the crossing search), both crossings where a curve passes
    a circle twice between samples (a parabola through three samples of |x - c| - r), the locked
    joint's ``held`` values, and crossings with the other curves (polylines).  Located to about
    1e-5 rad: a piece shorter than that may go unprobed.
    """
    count = len(lower)
    counts, owner, t, z = _sample_curves(coefficients, sign, lower, upper, step)
    rows = [np.arange(count), np.arange(count)]
    values = [lower, upper]
    centres, radii = circles
    if len(radii):
        found = _circle_cuts(owner, t, z, centres, radii)
        rows.append(found[0])
        values.append(found[1])
    held = np.asarray(sorted(held), dtype=float)
    if len(held):
        k, v = np.nonzero((held[None, :] > lower[:, None]) & (held[None, :] < upper[:, None]))
        rows.append(k)
        values.append(held[v])
    found = _polyline_cuts(t, z, counts)
    rows.append(found[0])
    values.append(found[1])
    if meet:
        found = _meeting_cuts(np.zeros(count, int), coefficients, sign, lower, upper)
        rows.append(found[0])
        values.append(found[1])
    return np.concatenate(rows).astype(int), np.concatenate(values)


_MEET = 1e-9  # m; two corner curves on one slice circle closer than this at one lock meet there


def _meeting_cuts(locked, coefficients, sign, lower, upper, samples: int = 65):
    """(rows, parameters) where two corner curves on one slice circle meet at the same lock.

    Two corners that share a slice circle S (S ∩ X and S ∩ Y) are two points of S(θ); they meet
    where S passes through a point of X ∩ Y.  Where X and Y touch all along (a stratum and its
    face, arms of four or more joints), or touch at that lock only (two circles about one centre
    whose radii become equal there: W3 of a random 4R arm, where the two curves touch 1 mm from
    where a notch circle cuts them 1.7e-5 m apart), the curves touch rather than cross, which
    the polyline search cannot see.  Minima of |A(θ) - B(θ)|² on common samples, refined as
    roots of its derivative in closed form; kept where the curves are within ``_MEET``.  Only
    minima that the curves' travel between samples could bring within ``_MEET`` are refined.
    """
    empty = (np.zeros(0, int), np.zeros(0))
    if len(lower) < 2:
        return empty
    # Each slice circle (a half of the coefficients, with the locked joint) by number.
    ids = {}
    halves = np.array(
        [
            [ids.setdefault((int(locked[index]), half.tobytes()), len(ids)) for half in (row[:5], row[5:])]
            for index, row in enumerate(coefficients)
        ]
    ).reshape(-1, 2)
    owner = np.repeat(np.arange(len(halves)), 2)
    order = np.argsort(halves.ravel(), kind="stable")
    circle, owner = halves.ravel()[order], owner[order]
    bounds = np.flatnonzero(np.r_[True, circle[1:] != circle[:-1], True])
    first, second = [], []
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if b - a > 1:
            i, j = np.triu_indices(b - a, 1)
            first.append(owner[a:b][i])
            second.append(owner[a:b][j])
    if not first:
        return empty
    first, second = np.concatenate(first), np.concatenate(second)
    first, second = np.minimum(first, second), np.maximum(first, second)
    # Distinct curves (each with a circle besides the one shared) whose lock ranges overlap.
    keep = (
        (first != second)
        & (lower[second] < upper[first])
        & (lower[first] < upper[second])
        & (halves[first, 0] != halves[first, 1])
        & (halves[second, 0] != halves[second, 1])
    )
    pair = np.unique(first[keep].astype(np.int64) * len(halves) + second[keep])
    first, second = pair // len(halves), pair % len(halves)
    if not len(first):
        return empty
    lo, hi = np.maximum(lower[first], lower[second]), np.minimum(upper[first], upper[second])
    t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]

    def slope(rows, theta):
        a, da = _corner_velocity(coefficients[first[rows]], sign[first[rows]], theta)
        b, db = _corner_velocity(coefficients[second[rows]], sign[second[rows]], theta)
        return 2 * (np.conj(a - b) * (da - db)).real

    za = _corner_geometry(coefficients[first][:, None, :], sign[first][:, None], t)[0]
    zb = _corner_geometry(coefficients[second][:, None, :], sign[second][:, None], t)[0]
    d = np.abs(za - zb) ** 2
    low = np.zeros(d.shape, dtype=bool)
    low[:, 1:-1] = (d[:, 1:-1] <= d[:, :-2]) & (d[:, 1:-1] <= d[:, 2:])
    low &= np.isfinite(d)
    # A minimum between samples j - 1 and j + 1 is at least √d_j less both curves' travel there,
    # which their chords bound (with a margin for the arcs): the rest cannot come within _MEET.
    step = np.abs(np.diff(za, axis=1)) + np.abs(np.diff(zb, axis=1))
    travel = np.zeros(d.shape)
    travel[:, 1:-1] = np.maximum(step[:, :-1], step[:, 1:])
    low &= np.sqrt(d) <= 2.0 * travel + _MEET
    k, j = np.nonzero(low)
    if not len(k):
        return empty
    a, b = t[k, j - 1], t[k, j + 1]
    ok = np.sign(slope(k, a)) * np.sign(slope(k, b)) <= 0
    k, a, b = k[ok], a[ok], b[ok]
    if not len(k):
        return empty
    # To the bracket's rounding: where the curves touch, the slope is cubic in the distance to
    # the root, and stopping at a slope of 1e-13 m²/rad left them 1.2e-9 m apart (W2 of a 4R arm).
    roots = _roots(lambda x: slope(k, x), a, b, small=0.0, freeze=True)
    gap = np.abs(
        _corner_geometry(coefficients[first[k]], sign[first[k]], roots)[0]
        - _corner_geometry(coefficients[second[k]], sign[second[k]], roots)[0]
    )
    near = gap < _MEET
    k, roots = k[near], roots[near]
    return np.concatenate([first[k], second[k]]), np.concatenate([roots, roots])


def _circle_cuts(owner, t, z, centres, radii):
    """Where sampled curves (``owner``, ``t``, ``z``; ``owner`` sorted) cross circles (centres, radii).

    With g = |z - c| - r along each curve: its sign changes, and both crossings of a parabola
    through three samples where |g| has an interior minimum with no sign change.  Only the pairs
    of a curve and a circle that come within twice the curve's longest chord of each other can
    have either (a box around the curve's samples tells), and only those are evaluated.
    """
    fresh = np.r_[True, owner[1:] != owner[:-1]]
    starts = np.flatnonzero(fresh)
    counts = np.diff(np.r_[starts, len(owner)])
    chord = np.abs(np.diff(z, append=z[-1:]))  # to the next sample (of the same curve where it counts)
    chord[np.r_[starts[1:] - 1, len(owner) - 1]] = 0.0
    margin = 2.0 * np.maximum.reduceat(chord, starts) + 4 * _ON_CIRCLE
    low_x, high_x = np.minimum.reduceat(z.real, starts), np.maximum.reduceat(z.real, starts)
    low_y, high_y = np.minimum.reduceat(z.imag, starts), np.maximum.reduceat(z.imag, starts)
    cx, cy = centres.real[None, :], centres.imag[None, :]
    near = np.hypot(
        np.maximum(np.maximum(low_x[:, None] - cx, cx - high_x[:, None]), 0.0),
        np.maximum(np.maximum(low_y[:, None] - cy, cy - high_y[:, None]), 0.0),
    )
    far = np.hypot(
        np.maximum(np.abs(cx - low_x[:, None]), np.abs(cx - high_x[:, None])),
        np.maximum(np.abs(cy - low_y[:, None]), np.abs(cy - high_y[:, None])),
    )
    curve, group = np.nonzero(
        (near - margin[:, None] <= radii[None, :]) & (far + margin[:, None] >= radii[None, :])
    )
    # One run of entries per (curve, circle) pair: every sample of the curve, in order.
    size = counts[curve]
    pair = np.repeat(np.arange(len(curve)), size)
    sample = starts[curve][pair] + (np.arange(pair.size) - (np.cumsum(size) - size)[pair])
    circle = group[pair]
    g = np.abs(z[sample] - centres[circle]) - radii[circle]
    # A curve that runs along a circle (|g| at rounding at every one of its samples) lies on it:
    # its sign changes there are rounding, not crossings (such corners become circle arcs).
    if len(g):
        along = np.logical_and.reduceat(np.abs(g) <= _ON_CIRCLE, np.cumsum(size) - size)
        g = np.where(along[pair], np.nan, g)
    same = pair[:-1] == pair[1:]
    k = np.flatnonzero((np.sign(g[:-1]) * np.sign(g[1:]) < 0) & same)
    ga, gb = g[k], g[k + 1]
    at, after_t = t[sample[k]], t[sample[k] + 1]
    rows, values = [owner[sample[k]]], [at + (after_t - at) * ga / (ga - gb)]
    # Two crossings between samples: |g| has an interior minimum with no sign change; the parabola
    # through the three samples gives both (or its vertex, where it only touches).
    magnitude = np.abs(g)
    low = np.zeros(magnitude.shape, dtype=bool)
    low[1:-1] = (
        (magnitude[1:-1] < magnitude[:-2])
        & (magnitude[1:-1] <= magnitude[2:])
        & (np.sign(g[:-2]) == np.sign(g[2:]))
        & same[:-1]
        & same[1:]
        & (magnitude[1:-1] <= 2 * chord[sample[1:-1]])
    )
    k = np.flatnonzero(low)
    if len(k):
        before, here, after = g[k - 1], g[k], g[k + 1]
        at = t[sample[k]]
        h = t[sample[k] + 1] - at
        # g ≈ here + b s + c s² in s = (θ - t_k) / h
        b, c = 0.5 * (after - before), 0.5 * (after + before) - here
        with np.errstate(divide="ignore", invalid="ignore"):
            vertex = np.where(c != 0, -b / (2 * c), 0.0)
            root = np.sqrt(np.maximum(b * b - 4 * c * here, 0.0)) / (2 * np.abs(c))
        for shift in (vertex, vertex - root, vertex + root):
            rows.append(owner[sample[k]])
            values.append(at + np.clip(np.nan_to_num(shift), -1, 1) * h)
    return np.concatenate(rows), np.concatenate(values)


def _polyline_cuts(t, z, counts):
    """Where sampled curves (as :func:`_all_polyline_crossings` takes them) cross: (rows, parameters)."""
    m, n, s_m, s_n = _all_polyline_crossings(t, z, counts)
    return np.concatenate([m, n]), np.concatenate([s_m, s_n])


def _all_polyline_crossings(t, z, counts):
    """Every crossing of two sampled curves as polylines: arrays (m, n, s_m, s_n), m < n.

    ``t``, ``z``: the parameters and points of every curve one after the other, ``counts`` of
    them a curve (as :func:`_sample_curves` gives them).  Only segments whose boxes meet are
    tested, found at once for every pair of curves by hashing the segments into square cells
    about as large as most segments (with the hundreds of corner curves of a 4- or 5-joint arm, a
    loop over pairs of curves cost seconds).  Ordered by curve pair, then by segment.
    """
    empty = np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0)
    counts = np.asarray(counts, dtype=int)
    if len(counts) < 2:
        return empty
    segments = np.maximum(counts - 1, 0)
    owner = np.repeat(np.arange(len(counts)), segments)
    local = np.arange(owner.size) - (np.cumsum(segments) - segments)[owner]
    begin = local + (np.cumsum(counts) - counts)[owner]  # index in z of each segment's start
    start, end = z[begin], z[begin + 1]
    low = np.minimum(start.real, end.real) + 1j * np.minimum(start.imag, end.imag)
    high = np.maximum(start.real, end.real) + 1j * np.maximum(start.imag, end.imag)
    # A curve with a point that is not finite has no box, and no crossings (as pair by pair).
    bad = np.bincount(np.repeat(np.arange(len(counts)), counts), ~np.isfinite(z), minlength=len(counts))
    usable = np.flatnonzero(np.repeat(bad == 0, segments))
    if not len(usable):
        return empty
    a, b = (usable[k] for k in _segment_pairs(low[usable], high[usable]))
    a, b = a[owner[a] != owner[b]], b[owner[a] != owner[b]]
    swap = owner[a] > owner[b]
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    pair = np.unique(a.astype(np.int64) * owner.size + b)
    a, b = pair // owner.size, pair % owner.size
    if not len(a):
        return empty
    p, r = z[begin[a]], z[begin[a] + 1] - z[begin[a]]
    q, d = z[begin[b]], z[begin[b] + 1] - z[begin[b]]
    cross = (np.conj(r) * d).imag
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (np.conj(q - p) * d).imag / cross
        v = (np.conj(q - p) * r).imag / cross
    hit = (np.abs(cross) > 1e-300) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)
    a, b, u, v = a[hit], b[hit], u[hit], v[hit]
    order = np.lexsort((local[b], local[a], owner[b], owner[a]))
    a, b, u, v = a[order], b[order], u[order], v[order]
    ta, tb = begin[a], begin[b]
    return owner[a], owner[b], t[ta] + u * (t[ta + 1] - t[ta]), t[tb] + v * (t[tb + 1] - t[tb])


def _segment_pairs(low, high, spread: int = 8):
    """(a, b), a < b: every pair of segments whose boxes (``low``, ``high`` corners) meet, and some more.

    Segments are put in every square cell their box touches; the cell is the 90th percentile of
    the boxes' sizes, doubled while the cells taken exceed ``spread`` a segment.  Two boxes that
    meet share a cell (the cell of a point of both), so no pair that meets is left out.
    """
    size = np.maximum(high.real - low.real, high.imag - low.imag)
    cell = max(float(np.quantile(size, 0.9)), float(size.max()) * 1e-6, 1e-300)
    origin = complex(low.real.min(), low.imag.min())
    while True:
        x0 = np.floor((low.real - origin.real) / cell).astype(np.int64)
        x1 = np.floor((high.real - origin.real) / cell).astype(np.int64)
        y0 = np.floor((low.imag - origin.imag) / cell).astype(np.int64)
        y1 = np.floor((high.imag - origin.imag) / cell).astype(np.int64)
        nx, ny = x1 - x0 + 1, y1 - y0 + 1
        if (nx * ny).sum() <= spread * len(size):
            break
        cell *= 2.0
    taken = nx * ny
    segment = np.repeat(np.arange(len(size)), taken)
    k = np.arange(segment.size) - (np.cumsum(taken) - taken)[segment]
    key = (x0[segment] + k % nx[segment]) * (int(y1.max()) + 2) + (y0[segment] + k // nx[segment])
    order = np.argsort(key, kind="stable")
    key, segment = key[order], segment[order]
    # Within each run of one cell, every entry with each one after it.
    end = np.searchsorted(key, key, side="right")
    after = end - np.arange(len(key)) - 1
    first = np.repeat(np.arange(len(key)), after)
    second = first + 1 + (np.arange(first.size) - (np.cumsum(after) - after)[first])
    a, b = segment[first], segment[second]
    meet = (
        (low.real[a] <= high.real[b])
        & (high.real[a] >= low.real[b])
        & (low.imag[a] <= high.imag[b])
        & (high.imag[a] >= low.imag[b])
    )
    a, b = a[meet], b[meet]
    return np.minimum(a, b), np.maximum(a, b)
