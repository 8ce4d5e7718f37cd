"""Splitting candidate curves at their crossings and probing both sides of every piece.

The awkward cases this has to survive (circles 1e-11 m apart, corner curves touching their
envelopes, triple points) are listed with their tests in docs/exact-boundaries.md.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw.boundary._shared import _GROUP_TOL, _MIN_RADIUS, _angle_in
from ftw.boundary.candidates import _circle_arrays
from ftw.boundary.corners import (
    _all_polyline_crossings,
    _ChainSlice,
    _corner_geometry,
    _corner_table,
    _corner_velocity,
    _meeting_cuts,
    _newton_roots,
    _roots,
    _sample_curves,
)
from ftw.robot import TWO_PI, Arm

_TANGENT = 1e-7  # m; circles crossing at points closer than twice this are taken as touching
_MIN_PIECE = 1e-9  # radians; shorter pieces are crossings computed twice, and are dropped
_PROBE = 1e-7  # of the reach: how far beside a piece its two sides are tested ...
_MIN_PROBE = 1e-10  # ... and the least distance, when another curve passes closer
_TOUCH = 1e-6  # m; a corner curve passing a circle closer than this is cut where it is closest
_TOUCH_SAMPLE = 1e-3  # m; sampled minima closer than this are refined (samples are 0.5° apart)


@dataclasses.dataclass
class _Circles:
    """Candidate arcs grouped by geometric circle."""

    centre: np.ndarray  # (G,) complex
    radius: np.ndarray  # (G,)
    members: list  # per group: list of (candidate, offset, start angle, span)


def _group(arm: Arm, candidates) -> _Circles:
    """Group candidate arcs by the circle they lie on, in order of first appearance."""
    candidates = [c for c in candidates if c.upper - c.lower > 1e-12]
    n = len(candidates)
    centre, radius, offset = np.zeros(n, complex), np.zeros(n), np.zeros(n)
    if n:
        varying = np.array([c.varying for c in candidates])
        fixed = np.nan_to_num(np.array([c.fixed for c in candidates], dtype=float))
        for joint in range(arm.n):
            rows = np.flatnonzero(varying == joint)
            if len(rows):
                centre[rows], radius[rows], offset[rows] = _circle_arrays(arm.links, joint, *fixed[rows].T)
    kept = np.flatnonzero(radius >= _MIN_RADIUS)
    centre, radius, offset = centre[kept], radius[kept], offset[kept]
    close = (np.abs(centre[:, None] - centre[None, :]) < _GROUP_TOL) & (
        np.abs(radius[:, None] - radius[None, :]) < _GROUP_TOL
    )
    leader = close.argmax(axis=1) if len(kept) else np.zeros(0, int)
    while len(leader) and (leader[leader] != leader).any():
        leader = leader[leader]
    heads, group = np.unique(leader, return_inverse=True)
    members = [[] for _ in heads]
    for position, (index, g) in enumerate(zip(kept, group, strict=True)):
        candidate = candidates[index]
        span = min(candidate.upper - candidate.lower, TWO_PI)
        turn = float(offset[position])
        members[g].append((candidate, turn, candidate.lower + turn, span))
    return _Circles(centre[heads].astype(complex), radius[heads].astype(float), members)


def _distinct_corners(corners, circles: _Circles):
    """Split corner curves into genuine ones and those that run along a candidate circle.

    A corner traced on a circle (the crossing of two arcs of one elbow branch traces an edge of
    the box; symmetric limits can put a crossing of two branches on a circle too) is returned as
    a circular candidate over the joint range it covers, so that no boundary is counted twice.
    """
    kept, samples, circular = [], [], []
    if not corners:
        return kept, circular
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    t_all = lower[:, None] + (upper - lower)[:, None] * np.linspace(0, 1, 9)[None, :]
    z_all = _corner_geometry(coefficients[:, None, :], sign[:, None], t_all)[0]
    for corner, z in zip(corners, z_all, strict=True):
        if len(circles.radius):
            residual = np.abs(np.abs(z[:, None] - circles.centre[None, :]) - circles.radius[None, :])
            on = np.flatnonzero(residual.max(axis=0) < 1e-9)
            if len(on):
                candidate, offset, _, _ = circles.members[on[0]][0]
                joint = np.unwrap(np.angle(z - circles.centre[on[0]])) - offset
                lower = float(joint.min())
                shift = _angle_in(lower, (candidate.lower - math.pi, candidate.lower + math.pi)) - lower
                circular.append(
                    dataclasses.replace(
                        candidate,
                        conditions=corner.conditions,
                        lower=lower + shift,
                        upper=float(joint.max()) + shift,
                    )
                )
                continue
        duplicate = any(
            other.locked == corner.locked
            and abs(other.lower - corner.lower) < 1e-12
            and abs(other.upper - corner.upper) < 1e-12
            and np.abs(zo - z).max() < 1e-9
            for other, zo in zip(kept, samples, strict=True)
        )
        if not duplicate:
            kept.append(corner)
            samples.append(z)
    return kept, circular


def _circle_crossings(circles: _Circles):
    """Where circles meet: (groups, angles), each crossing once per circle through it."""
    c, r = circles.centre, circles.radius
    n = len(c)
    if n < 2:
        return np.zeros(0, int), np.zeros(0)
    i, j = np.triu_indices(n, 1)
    delta = c[j] - c[i]
    d = np.abs(delta)
    ok = (d > _GROUP_TOL) & (d <= r[i] + r[j] + 1e-12) & (d >= np.abs(r[i] - r[j]) - 1e-12)
    i, j, delta, d = i[ok], j[ok], delta[ok], d[ok]
    a = (r[i] ** 2 - r[j] ** 2 + d**2) / (2 * d)
    h = np.sqrt(np.maximum(r[i] ** 2 - a**2, 0.0))
    # Tangent circles: rounding splits the touching point into two a few 1e-8 m apart, which
    # would leave a sliver piece between them; snap them together.
    h = np.where(h < _TANGENT, 0.0, h)
    unit = delta / d
    points = np.concatenate([c[i] + unit * (a + 1j * h), c[i] + unit * (a - 1j * h)])
    first, second = np.tile(i, 2), np.tile(j, 2)
    groups = np.concatenate([first, second])
    return groups, np.angle(np.concatenate([points - c[first], points - c[second]]))


def _corner_crossings(corners, circles: _Circles, circle_cuts):
    """Parameters where corner curves meet circles and each other; circle cuts are appended.

    All corner curves are sampled in one evaluation (about one sample per 0.5° of the locked
    joint, 33 to 193 each: :func:`~ftw.boundary.corners._sample_curves`) and every bracketed
    crossing is refined at once.
    """
    cuts = [[] for _ in corners]
    if not corners:
        return cuts
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    counts, owner, t, z = _sample_curves(coefficients, sign, lower, upper)
    centres, radii = circles.centre, circles.radius

    def add(rows, parameters, points, groups):
        for row, parameter, point, group in zip(rows, parameters, points, groups, strict=True):
            cuts[row].append(float(parameter))
            circle_cuts[group].append(float(np.angle(point - centres[group])))

    if len(radii):
        g = np.abs(z[:, None] - centres[None, :]) ** 2 - radii[None, :] ** 2
        same = owner[:-1] == owner[1:]
        k, group = np.nonzero(g == 0)
        add(owner[k], t[k], z[k], group)
        k, group = np.nonzero((np.sign(g[:-1]) * np.sign(g[1:]) < 0) & same[:, None])
        if len(k):
            rows = owner[k]
            roots = _newton_roots(_gap_to_circles(coefficients, sign, rows, group, circles), t[k], t[k + 1])
            add(rows, roots, _corner_geometry(coefficients[rows], sign[rows], roots)[0], group)
        add(*_touching(coefficients, sign, owner, t, g, circles))
    for m, n, s_m, s_n in zip(*_all_polyline_crossings(t, z, counts), strict=True):
        s_m, s_n = _refine_crossing(corners[m], corners[n], float(s_m), float(s_n))
        cuts[m].append(s_m)
        cuts[n].append(s_n)
    if isinstance(corners[0].first, _ChainSlice):  # strata that touch their faces: n >= 4 only
        locked = np.array([c.locked for c in corners])
        for row, parameter in zip(*_meeting_cuts(locked, coefficients, sign, lower, upper), strict=True):
            cuts[row].append(float(parameter))
    # A corner curve touches, without crossing, the singular curve of a face where the locked
    # joint takes that curve's fixed value (one elbow branch turns there): cut it at every fixed
    # value of its locked joint, and cut each circle through the point.
    values = {joint: set() for joint in {c.locked for c in corners}}
    for members in circles.members:
        for candidate, *_ in members:
            for joint, held in values.items():
                if candidate.varying != joint:
                    held.add(candidate.fixed[joint])
    for index, corner in enumerate(corners):
        cuts[index] += [v for v in values[corner.locked] if corner.lower < v < corner.upper]
    if len(radii):
        # Every cut, and each curve's two ends (a corner can end on a circle it merges into
        # tangentially, with no crossing to cut that circle there: arms of four or more joints).
        count = len(corners)
        rows = np.array(
            [index for index, row in enumerate(cuts) for _ in row] + [*range(count), *range(count)], dtype=int
        )
        parameters = np.array([v for row in cuts for v in row] + list(lower) + list(upper))
        if len(rows):
            points = _corner_geometry(coefficients[rows], sign[rows], parameters)[0]
            residual = np.abs(np.abs(points[:, None] - centres[None, :]) - radii[None, :])
            for k, group in np.argwhere(residual < 1e-9):
                circle_cuts[group].append(float(np.angle(points[k] - centres[group])))
    return cuts


def _touching(coefficients, sign, owner, t, g, circles):
    """Where corner curves touch a circle without crossing it: (rows, parameters, points, groups).

    A corner lies on a slice arc, and the slice arcs have envelopes among the candidate circles
    (q1 = b̲1 with θ3 = 0, say): the corner touches such a circle where its free joint passes
    the envelope's value, and the boundary turns from one curve to the other there.  Such
    points show as a sampled minimum of |g| = ||x - c|² - r²| with no sign change (the first
    or last sample of a curve included); the minimum is refined as a root of dg/dθ, computed
    in closed form.  A cut where nothing touches is harmless.  A minimum that lies across the
    circle from the samples means two crossings between samples; both are returned as well.
    """
    empty = (np.zeros(0, int), np.zeros(0), np.zeros(0, complex), np.zeros(0, int))
    size = np.abs(g)
    n = len(t)
    if n < 2:
        return empty
    # Neighbours on the same curve; a missing one (at a curve's end) never beats the sample.
    before = np.r_[False, owner[1:] == owner[:-1]]
    after = np.r_[owner[:-1] == owner[1:], False]
    previous = np.where(before[:, None], np.roll(size, 1, axis=0), np.inf)
    following = np.where(after[:, None], np.roll(size, -1, axis=0), np.inf)
    sign_before = np.where(before[:, None], np.sign(np.roll(g, 1, axis=0)), np.sign(g))
    sign_after = np.where(after[:, None], np.sign(np.roll(g, -1, axis=0)), np.sign(g))
    low = (size <= previous) & (size <= following) & (sign_before == sign_after)
    low &= size < _TOUCH_SAMPLE * 2 * circles.radius[None, :]
    k, group = np.nonzero(low)
    if not len(k):
        return empty
    rows = owner[k]
    a = t[np.where(before[k], k - 1, k)]
    b = t[np.where(after[k], k + 1, k)]
    gap = _gap_to_circles(coefficients, sign, rows, group, circles)
    ok = (np.sign(gap(a)[1]) * np.sign(gap(b)[1]) <= 0) & (b > a)
    rows, group, a, b = rows[ok], group[ok], a[ok], b[ok]
    if not len(rows):
        return empty
    gap = _gap_to_circles(coefficients, sign, rows, group, circles)
    roots = _roots(lambda s: gap(s)[1], a, b)
    points = _corner_geometry(coefficients[rows], sign[rows], roots)[0]
    offset = np.abs(points - circles.centre[group]) - circles.radius[group]
    near = np.abs(offset) < _TOUCH
    out = [(rows[near], roots[near], points[near], group[near])]
    # The extremum on the other side of the circle from the samples: the curve crosses it twice
    # between two samples (0.2° apart, say), and both crossings are cuts.
    sampled = np.sign(g[k[ok], group])
    twice = np.flatnonzero((np.sign(offset) != sampled) & (offset != 0))
    if len(twice):
        r, grp = rows[twice], group[twice]
        gap = _gap_to_circles(coefficients, sign, r, grp, circles)
        for lo, hi in ((a[twice], roots[twice]), (roots[twice], b[twice])):
            crossing = _newton_roots(gap, lo, hi)
            out.append((r, crossing, _corner_geometry(coefficients[r], sign[r], crossing)[0], grp))
    return tuple(np.concatenate([part[m] for part in out]) for m in range(4))


def _gap_to_circles(coefficients, sign, rows, groups, circles):
    """The function s -> (|x(s) - c|² - r², its derivative) of corner curves against circles.

    Pairwise: corner curve ``rows[k]`` against circle ``groups[k]``, derivative in closed form;
    what the crossing and touching searches solve for.
    """

    def gap(s):
        point, velocity = _corner_velocity(coefficients[rows], sign[rows], s)
        offset = point - circles.centre[groups]
        return np.abs(offset) ** 2 - circles.radius[groups] ** 2, 2 * (np.conj(offset) * velocity).real

    return gap


def _refine_crossing(first, second, s1, s2):
    """Newton's method on x1(s1) = x2(s2), with the curves' derivatives in closed form."""
    c1, c2 = np.array(first.coefficients), np.array(second.coefficients)
    for _ in range(20):
        z1, d1 = _corner_velocity(c1, first.sign, s1)
        z2, d2 = _corner_velocity(c2, second.sign, s2)
        residual = complex(z1 - z2)
        if abs(residual) < 1e-14:
            break
        d1, d2 = complex(d1), -complex(d2)
        matrix = np.array([[d1.real, d2.real], [d1.imag, d2.imag]])
        try:
            ds = np.linalg.solve(matrix, [-residual.real, -residual.imag])
        except np.linalg.LinAlgError:
            break
        s1 = float(np.clip(s1 + ds[0], first.lower, first.upper))
        s2 = float(np.clip(s2 + ds[1], second.lower, second.upper))
    return s1, s2


@dataclasses.dataclass
class _Pieces:
    """Pieces of candidate curves between consecutive cuts, as parallel arrays.

    Row k is a piece of circle group ``source[k]`` (``circle[k]``; angles about the centre,
    counter-clockwise) or of corner curve ``source[k]`` (locked-joint angles); ``start < end``.
    ``member[k]`` indexes ``members`` (the covering candidate arc of a circle piece).
    """

    circle: np.ndarray
    source: np.ndarray
    start: np.ndarray
    end: np.ndarray
    member: np.ndarray
    members: list
    corners: list

    def __len__(self) -> int:
        return len(self.start)

    def take(self, rows) -> _Pieces:
        rows = np.asarray(rows, dtype=int)
        return dataclasses.replace(
            self,
            circle=self.circle[rows],
            source=self.source[rows],
            start=self.start[rows],
            end=self.end[rows],
            member=self.member[rows],
        )

    def corner_table(self):
        """Rows of corner pieces, and their curves' coefficients and signs."""
        rows = np.flatnonzero(~self.circle)
        coefficients, sign = _corner_table(self.corners)
        return rows, coefficients[self.source[rows]], sign[self.source[rows]]


def _ends_on_circles(circles: _Circles, member_group, member_start, member_span):
    """Cuts where an end of one candidate arc lies on another circle: (groups, angles).

    Ends normally coincide with crossings already found; where two candidate circles nearly
    coincide (a physical limit within 1e-5 rad of a singular value), an arc end can fall between
    crossings, and the circle it lies on must be cut there too so that the duplicate pieces
    have the same ends.
    """
    angle = np.concatenate([member_start, member_start + member_span])
    owner = np.concatenate([member_group, member_group])
    points = circles.centre[owner] + circles.radius[owner] * np.exp(1j * angle)
    offset = points[:, None] - circles.centre[None, :]
    near = np.abs(np.abs(offset) - circles.radius[None, :]) < _GROUP_TOL
    near[np.arange(len(owner)), owner] = False
    k, group = np.nonzero(near)
    return group, np.angle(offset[k, group])


def _first_cover(member_group, member_start, member_span, cut_group, middle) -> np.ndarray:
    """(C,) for each cut, the first member arc of its circle that covers the piece's middle, or -1.

    ``member_group`` is sorted (members are listed circle by circle); only the members of a cut's
    own circle are compared, so the work is the cuts times the arcs per circle, not all arcs.
    """
    groups = int(max(member_group.max(initial=-1), cut_group.max(initial=-1))) + 1
    count = np.bincount(member_group, minlength=groups)
    first = np.concatenate([[0], np.cumsum(count)[:-1]])
    per_cut = count[cut_group]
    cut = np.repeat(np.arange(len(cut_group)), per_cut)
    member = np.repeat(first[cut_group] - np.cumsum(per_cut) + per_cut, per_cut) + np.arange(per_cut.sum())
    covers = np.mod(middle[cut] - member_start[member], TWO_PI) <= member_span[member]
    owner = np.full(len(cut_group), len(member_group))
    np.minimum.at(owner, cut[covers], member[covers])
    return np.where(owner < len(member_group), owner, -1)


def _pieces(circles: _Circles, corners) -> _Pieces:
    """Split every candidate circle and corner curve at all its crossings.

    Circle pieces run counter-clockwise between consecutive cuts (angles about the centre);
    each belongs to the first member arc of its circle that covers it.
    """
    groups, angles = _circle_crossings(circles)
    corner_circle_cuts = [[] for _ in circles.members]
    corner_cuts = _corner_crossings(corners, circles, corner_circle_cuts)
    members = [member for row in circles.members for member in row]
    parts = []
    if members:
        member_group = np.array([g for g, row in enumerate(circles.members) for _ in row])
        member_start = np.array([m[2] for m in members])
        member_span = np.array([m[3] for m in members])
        extra = [(g, v) for g, row in enumerate(corner_circle_cuts) for v in row]
        ends_group, ends_angle = _ends_on_circles(circles, member_group, member_start, member_span)
        cut_group = np.concatenate(
            [groups, [g for g, _ in extra], member_group, member_group, ends_group]
        ).astype(int)
        cut_angle = np.mod(
            np.concatenate(
                [angles, [v for _, v in extra], member_start, member_start + member_span, ends_angle]
            ),
            TWO_PI,
        )
        order = np.lexsort((cut_angle, cut_group))
        cut_group, cut_angle = cut_group[order], cut_angle[order]
        fresh = np.r_[True, (cut_group[1:] != cut_group[:-1]) | (cut_angle[1:] != cut_angle[:-1])]
        cut_group, cut_angle = cut_group[fresh], cut_angle[fresh]
        first = np.r_[True, cut_group[1:] != cut_group[:-1]]
        last = np.r_[cut_group[1:] != cut_group[:-1], True]
        head = np.flatnonzero(first)[np.cumsum(first) - 1]
        upper = np.where(last, cut_angle[head] + TWO_PI, np.roll(cut_angle, -1))
        middle = 0.5 * (cut_angle + upper)
        owner = _first_cover(member_group, member_start, member_span, cut_group, middle)
        useful = np.flatnonzero((owner >= 0) & (upper - cut_angle > _MIN_PIECE))
        parts.append(
            (
                np.ones(len(useful), bool),
                cut_group[useful],
                cut_angle[useful],
                upper[useful],
                owner[useful],
            )
        )
    for index, corner in enumerate(corners):
        cuts = np.unique(
            np.clip([corner.lower, corner.upper, *corner_cuts[index]], corner.lower, corner.upper)
        )
        keep = np.flatnonzero(np.diff(cuts) > _MIN_PIECE)
        parts.append(
            (
                np.zeros(len(keep), bool),
                np.full(len(keep), index),
                cuts[keep],
                cuts[keep + 1],
                np.full(len(keep), -1),
            )
        )
    columns = [np.concatenate([p[k] for p in parts]) if parts else np.zeros(0) for k in range(5)]
    return _Pieces(
        columns[0].astype(bool),
        columns[1].astype(int),
        columns[2].astype(float),
        columns[3].astype(float),
        columns[4].astype(int),
        members,
        list(corners),
    )


def _piece_points(circles: _Circles, pieces: _Pieces, parameters):
    """Points of every piece at per-piece parameters (P, k), all in one evaluation."""
    out = np.zeros(parameters.shape, dtype=complex)
    rows, coefficients, sign = pieces.corner_table()
    if len(rows):
        out[rows] = _corner_geometry(coefficients[:, None, :], sign[:, None], parameters[rows])[0]
    rows = np.flatnonzero(pieces.circle)
    if len(rows):
        groups = pieces.source[rows]
        out[rows] = circles.centre[groups][:, None] + circles.radius[groups][:, None] * np.exp(
            1j * parameters[rows]
        )
    return out


def _piece_ends(circles, pieces: _Pieces):
    """Start and end points (complex) of every piece in its own parameter direction."""
    points = _piece_points(circles, pieces, np.stack([pieces.start, pieces.end], axis=1))
    return points[:, 0], points[:, 1]


def _probe_steps(arm, circles, pieces, middle):
    """How far from each piece's middle to probe: 1e-7 of the reach, or less near another curve.

    Two candidate curves closer than the probe distance (a physical limit that nearly meets a
    singular circle, two circles through nearly the same two points) would otherwise put both
    probes of each on the same sides of both, and both would be taken as boundary.
    """
    step = np.full(len(pieces), _PROBE * arm.reach)
    if len(circles.radius):
        # In blocks of pieces: a long arm has a million pieces and thousands of circles.
        blocks = max(1, len(pieces) * len(circles.radius) // 4_000_000)
        for block in np.array_split(np.arange(len(pieces)), blocks):
            gap = np.abs(np.abs(middle[block, None] - circles.centre[None, :]) - circles.radius[None, :])
            own = np.flatnonzero(pieces.circle[block])
            gap[own, pieces.source[block[own]]] = np.inf
            step[block] = np.minimum(step[block], 0.25 * gap.min(axis=1))
    if pieces.corners:
        own = np.where(pieces.circle, -1, pieces.source)
        step = np.minimum(step, 0.25 * _nearest_corner(pieces.corners, middle, 4 * step.max(), own))
    return np.maximum(step, _MIN_PROBE * arm.reach)


_PAIRS = 200_000  # (point, corner) pairs refined at once: bounded memory for 5-joint arms


def _nearest_corner(corners, points, within, own, samples: int = 65):
    """(P,) distance from each point to the nearest corner curve but its own (``own``, -1 for none).

    Exact where under ``within``, else at least ``within`` or a lower bound above it.  The nearest
    of ``samples`` samples gives a distance good to half a chord; pairs that may be closer than
    ``within`` are refined by Gauss-Newton steps on the foot of the perpendicular.  Points and
    pairs go in blocks, so memory stays bounded with the thousands of corners of a 5R arm.
    """
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    t = lower[:, None] + (upper - lower)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
    z = _corner_geometry(coefficients[:, None, :], sign[:, None], t)[0]
    chord = 0.5 * np.abs(np.diff(z, axis=1)).max(axis=1)
    low, high = z.real.min(axis=1), z.real.max(axis=1)
    bottom, top = z.imag.min(axis=1), z.imag.max(axis=1)
    out = np.full(len(points), float(within))
    block = max(1, _PAIRS // max(1, len(corners)))
    for start in range(0, len(points), block):
        rows = np.arange(start, min(start + block, len(points)))
        chunk = points[rows]
        # Most points are far from every corner curve: a box around the samples tells them apart.
        margin = (within + chord)[None, :]
        near = (
            (chunk.real[:, None] > low[None, :] - margin)
            & (chunk.real[:, None] < high[None, :] + margin)
            & (chunk.imag[:, None] > bottom[None, :] - margin)
            & (chunk.imag[:, None] < top[None, :] + margin)
        )
        near[np.flatnonzero(own[rows] >= 0), own[rows][own[rows] >= 0]] = False
        p, k = np.nonzero(near)
        for first in range(0, len(p), _PAIRS):
            pp, kk = p[first : first + _PAIRS], k[first : first + _PAIRS]
            found = _pair_distances(coefficients, sign, lower, upper, t, z, chord, chunk[pp], kk, within)
            np.minimum.at(out, rows[pp], found)
    return out


def _pair_distances(coefficients, sign, lower, upper, t, z, chord, points, k, within):
    """Distances from ``points`` to corner curves ``k`` (pairwise), exact under ``within``."""
    distance = np.abs(points[:, None] - z[k])
    nearest = distance.argmin(axis=1)
    out = distance[np.arange(len(k)), nearest] - chord[k]
    close = np.flatnonzero(out < within)
    if not len(close):
        return out
    kc, pc = k[close], points[close]
    theta = t[kc, nearest[close]]
    for _ in range(3):
        point, velocity = _corner_velocity(coefficients[kc], sign[kc], theta)
        speed = np.abs(velocity) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            move = np.where(speed > 0, (np.conj(point - pc) * velocity).real / speed, 0.0)
        theta = np.clip(theta - move, lower[kc], upper[kc])
    out[close] = np.abs(_corner_geometry(coefficients[kc], sign[kc], theta)[0] - pc)
    return out


def _probes(arm, circles, pieces: _Pieces):
    """Points just left and just right of each piece's middle, in parameter direction, and the middle."""
    mid = 0.5 * (pieces.start + pieces.end)
    delta = 1e-6 * (pieces.end - pieces.start)
    z = _piece_points(circles, pieces, np.stack([mid - delta, mid, mid + delta], axis=1))
    tangent = z[:, 2] - z[:, 0]
    size = np.abs(tangent)
    normal = np.where(size > 0, 1j * tangent / np.where(size > 0, size, 1), 1j)
    step = _probe_steps(arm, circles, pieces, z[:, 1])
    left, right = z[:, 1] + step * normal, z[:, 1] - step * normal
    circle = pieces.circle
    if circle.any():
        groups = pieces.source[circle]
        c, r = circles.centre[groups], circles.radius[groups]
        e = np.minimum(step[circle], 0.25 * r)
        direction = np.exp(1j * mid[circle])
        left[circle] = c + (r - e) * direction  # counter-clockwise: the centre is on the left
        right[circle] = c + (r + e) * direction
    return left, right, z[:, 1]
