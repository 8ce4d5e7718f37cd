"""Boundary pieces chained into closed loops of arcs, and their Green's-theorem terms (Eqs. 8, 11)."""

from __future__ import annotations

import cmath
import dataclasses
import functools
import math

import numpy as np

from ftw.boundary._shared import _JOIN_TOL, BoundaryError, _angle_in
from ftw.boundary.corners import _corner_area_terms, _corner_points
from ftw.boundary.pieces import _Circles
from ftw.robot import TWO_PI, Arm


@dataclasses.dataclass(frozen=True)
class Arc:
    """One boundary curve, traversed with its region on the left.

    Attributes
    ----------
    joint : int
        The varying joint, 1-based (for a corner curve, the locked joint whose angle moves it).
    start, end : float
        That joint's angle at the curve's two ends, radians, in the loop's direction.
    fixed : dict
        The two other joints (1-based keys) and their constant angles, radians; for a corner
        curve, the joints held at a limit on either branch, and their limits.
    conditions : tuple of str
        Why each fixed joint has its value, in joint order (Tables II-III's last column).
    kind : str
        ``"arc"`` (a circular arc) or ``"corner"`` (a curve traced by a corner of a
        post-failure workspace; not a circle).
    centre : complex or None
    radius : float or None
        The circle of an arc.
    area : float
        The curve's Green's-theorem term ½∫(x dy - y dx) (Eqs. 8, 11), m².
    frame : tuple
        (angle, offset) for an arm with frozen joints (:func:`ftw.robot.fold_frozen`): a corner
        curve's ``source`` is the shorter arm's, at lock angle ``start`` + angle there and moved
        by ``offset`` here; (0.0, 0j) otherwise.
    """

    joint: int
    start: float
    end: float
    fixed: dict
    conditions: tuple
    kind: str
    centre: complex | None
    radius: float | None
    area: float
    source: object = dataclasses.field(default=None, repr=False, compare=False)
    links: tuple = dataclasses.field(default=(0.0, 0.0, 0.0), repr=False, compare=False)
    # A corner curve of an arm with frozen joints is computed on the shorter arm: its lock angle
    # there is ``start`` + frame[0] and its points are moved by frame[1] (ftw.robot.fold_frozen).
    frame: tuple = dataclasses.field(default=(0.0, 0j), repr=False, compare=False)

    @property
    def condition(self) -> str:
        """The boundary condition satisfied, as in Tables II-III: "q1 = ā1 and q3 = a̲3"."""
        if self.kind == "corner":
            return f"corner: {self.conditions[0]} crosses {self.conditions[1]}"
        return " and ".join(c for c in self.conditions if c)

    def points(self, count: int = 64) -> np.ndarray:
        """(count, 2) points along the curve in its direction, metres."""
        t = np.linspace(self.start, self.end, count)
        if self.kind == "corner":
            z = _corner_points(self.source, t + self.frame[0]) + self.frame[1]
        else:
            q = [np.full_like(t, self.fixed.get(j, 0.0)) for j in range(1, len(self.links) + 1)]
            q[self.joint - 1] = t
            z = sum(
                length * np.exp(1j * angle)
                for length, angle in zip(self.links, np.cumsum(q, axis=0), strict=True)
            )
        return np.stack([z.real, z.imag], axis=1)

    @functools.cached_property
    def box(self) -> np.ndarray:
        """[x_min, y_min, x_max, y_max] enclosing the curve, metres.

        Exact for a circular arc (its ends, and the points of the circle facing the four axis
        directions that the arc passes).  A corner curve is sampled every ~0.25° of its lock and
        the box widened by the longest step between samples, which the curve cannot leave.
        """
        if self.kind == "corner":
            count = max(9, int(abs(self.end - self.start) / math.radians(0.25)) + 2)
            p = self.points(count)
            margin = float(np.max(np.hypot(*np.diff(p, axis=0).T))) if count > 1 else 0.0
            return np.r_[p.min(axis=0) - margin, p.max(axis=0) + margin]
        q, angle, start = [self.fixed.get(j, 0.0) for j in range(1, len(self.links) + 1)], 0.0, 0j
        q[self.joint - 1] = self.start
        for length, value in zip(self.links, q, strict=True):
            angle += value
            start += length * cmath.exp(1j * angle)
        sweep = self.end - self.start  # the angle about the centre turns with the joint
        first = cmath.phase(start - self.centre)
        ends = [start, self.centre + self.radius * cmath.exp(1j * (first + sweep))]
        for k in range(4):  # the points facing +x, +y, -x, -y, where the arc passes them
            if abs(sweep) >= TWO_PI or (
                (k * math.pi / 2 - first) * math.copysign(1.0, sweep)
            ) % TWO_PI <= abs(sweep):
                ends.append(self.centre + self.radius * 1j**k)
        x, y = [z.real for z in ends], [z.imag for z in ends]
        return np.array([min(x), min(y), max(x), max(y)])

    def to_dict(self) -> dict:
        """JSON-ready dict: degrees for angles, m² for the area."""
        out = {
            "joint": self.joint,
            "from": math.degrees(self.start),
            "to": math.degrees(self.end),
            "fixed": {str(j): math.degrees(v) for j, v in sorted(self.fixed.items())},
            "condition": self.condition,
            "kind": self.kind,
            "area": self.area,
        }
        if self.kind == "arc":
            out["centre"] = [self.centre.real, self.centre.imag]
            out["radius"] = self.radius
        return out


def arc_area_term(centre, radius, start_angle, end_angle):
    """Green's-theorem term ½∫(x dy - y dx) along a circular arc, in closed form (Eq. 11).

    On x = c + ρ e^{iβ} from β0 to β1 (either direction):
    ½[ρ²(β1 - β0) + ρ c_x (sin β1 - sin β0) - ρ c_y (cos β1 - cos β0)].

    Parameters
    ----------
    centre : complex or array of complex
    radius, start_angle, end_angle : float or arrays

    Examples
    --------
    >>> float(arc_area_term(0j, 1.0, 0.0, 2 * np.pi))  # the unit circle
    3.141592653589793
    """
    centre = np.asarray(centre)
    return 0.5 * (
        radius**2 * (end_angle - start_angle)
        + radius * centre.real * (np.sin(end_angle) - np.sin(start_angle))
        - radius * centre.imag * (np.cos(end_angle) - np.cos(start_angle))
    )


@dataclasses.dataclass(frozen=True)
class Boundary:
    """A region's boundary: closed loops of curves, and the area they enclose.

    Attributes
    ----------
    region : str
    loops : list of list of Arc
        Each loop closed, region on the left (outer loops counter-clockwise, holes clockwise).
    area : float
        Sum of the curves' Green's-theorem terms (Eq. 8), m², and of the chords closing the
        rounding gaps (under 1e-7 m) where curves meet.
    folded : Boundary or None
        For an arm with frozen joints, the same region of the shorter arm it was computed on.
    """

    region: str
    loops: list
    area: float
    # For an arm with frozen joints: the same region of the shorter arm it was computed on.
    folded: object = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def arcs(self) -> list[Arc]:
        """All curves, loop after loop."""
        return [arc for loop in self.loops for arc in loop]

    @property
    def signature(self) -> tuple:
        """The boundary's combinatorics: the sorted multiset of its curves, "θj varies, condition".

        Slivers (|term| < 1e-8 m², a square centimetre) are left out: they come and go with
        rounding where curves nearly touch.  Comparing signatures tells
        whether two designs have the same boundary curves (Sec. IV).
        """
        return tuple(sorted(f"θ{a.joint} varies, {a.condition}" for a in self.arcs if abs(a.area) >= 1e-8))

    @functools.cached_property
    def box(self) -> np.ndarray:
        """[x_min, y_min, x_max, y_max] enclosing the region (every curve's :meth:`Arc.box`).

        An empty region has an empty box (minimum above maximum).
        """
        if not self.loops:
            return np.array([np.inf, np.inf, -np.inf, -np.inf])
        boxes = np.array([arc.box for arc in self.arcs])
        return np.r_[boxes[:, :2].min(axis=0), boxes[:, 2:].max(axis=0)]

    @functools.cached_property
    def circles(self) -> CircleTable:
        """The arcs as a :class:`CircleTable` (for :meth:`circle_gaps`); W0-like regions only."""
        if any(arc.kind != "arc" for arc in self.arcs):
            raise ValueError(f"circle_gaps needs circular arcs, and {self.region} has a corner curve")
        return CircleTable.of(self.arcs)

    def circle_gaps(self, centre: complex, radius, angle) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`CircleTable.circle_gaps` of this boundary's arcs (it has no corner curves)."""
        return self.circles.circle_gaps(centre, radius, angle)

    def to_list(self) -> list[dict]:
        """Curves as dicts with a ``loop`` index and a ``curve`` letter in loop order."""
        out = []
        for number, loop in enumerate(self.loops):
            for arc in loop:
                row = arc.to_dict()
                row["loop"] = number
                out.append(row)
        for index, row in enumerate(out):
            row["curve"] = _curve_name(self.region, index)
        return out


@dataclasses.dataclass(frozen=True, eq=False)
class CircleTable:
    """A boundary of circular arcs as six arrays, one entry per arc, for :meth:`circle_gaps`.

    ``centre`` (complex), ``radius``, ``begin`` and ``finish`` (unit directions from the centre
    to the arc's two ends, complex), ``turn`` (+1 counter-clockwise, -1 clockwise) and ``end``
    (the arc's sweep as a pseudo-angle, see :func:`_pseudo_angle`; above 4 for a whole circle).
    Small and picklable: a sweep keeps thousands of them and journals them to disk.
    """

    centre: np.ndarray
    radius: np.ndarray
    begin: np.ndarray
    finish: np.ndarray
    turn: np.ndarray
    end: np.ndarray

    @classmethod
    def of(cls, arcs) -> CircleTable:
        """The table of circular arcs ``arcs`` (their circles, ends and directions)."""
        centre = np.array([arc.centre for arc in arcs], dtype=complex)
        radius = np.array([arc.radius for arc in arcs], dtype=float)
        first = np.array([complex(*arc.points(2)[0]) for arc in arcs], dtype=complex)
        sweep = np.array([arc.end - arc.start for arc in arcs], dtype=float)
        span = np.abs(sweep)
        end = np.where(span >= TWO_PI, 5.0, _pseudo_angle(np.cos(span), np.sin(span)))
        begin = (first - centre) / radius
        return cls(centre, radius, begin, begin * np.exp(1j * sweep), np.sign(sweep), end)

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """The six arrays, in field order."""
        return self.centre, self.radius, self.begin, self.finish, self.turn, self.end

    @property
    def vertices(self) -> np.ndarray:
        """(arcs,) complex: each arc's first end."""
        return self.centre + self.radius * self.begin

    def circle_gaps(self, centre: complex, radius, angle) -> tuple[np.ndarray, np.ndarray]:
        """How far circles turn from ``angle`` to the boundary, and whether they start inside.

        Circle k is centre + radius[k] e^{iψ}.  Returns (gap, inside): gap[k] = min |ψ - angle[k]|
        (mod 2π, at most π) over the ψ where the circle meets a curve of the boundary, inf where
        it meets none; inside[k] whether the circle, turning counter-clockwise from
        ``angle[k]``, first crosses the boundary leaving the region: 1 yes, 0 no, -1 it crosses
        none, -2 unsure.  Unsure are the circles that rounding could misjudge: one that meets
        the boundary within ``UNSURE`` (m) of an arc's end (a vertex: the two arcs' half-open
        ranges could both miss it) or nearly tangentially (two crossings ~1e-4 rad apart, or a
        touch), one that runs along an arc, and one of radius under ``UNSURE``; the caller
        decides those another way.  Only circular arcs are supported (W0, whose boundary has no
        corner curves).  Real arithmetic on (arcs x circles) arrays, one arctangent per circle.
        """
        radius = np.asarray(radius, dtype=float)
        angle = np.asarray(angle, dtype=float)
        gap = np.full(len(angle), np.inf)
        inside = np.full(len(angle), -1, dtype=np.int8)
        # numpy's where and temporaries slow down several times beyond ~10^4 elements: chunks.
        step = max(64, 12_000 // max(1, len(self.radius)))
        for s in range(0, len(angle), step):
            gap[s : s + step], inside[s : s + step] = self._circle_gaps(
                centre, radius[s : s + step], angle[s : s + step]
            )
        return gap, inside

    def _circle_gaps(self, centre, radius, angle):
        """:meth:`circle_gaps` of one chunk of circles."""
        gap = np.full(len(angle), np.inf)
        inside = np.full(len(angle), -1, dtype=np.int8)
        arcs, rho, begin, finish, turn, end = self.arrays
        offset = arcs - centre
        apart = np.abs(offset) >= UNSURE  # concentric: they never cross, unless they coincide
        unsure = radius < UNSURE
        for k in np.flatnonzero(~apart):
            unsure |= np.abs(radius - rho[k]) < UNSURE
        if not apart.any() or not len(angle):
            return gap, np.where(unsure, -2, inside).astype(np.int8)
        # Arcs down, circles along (long inner loops).
        offset, rho, begin, finish, turn, end = (
            x[apart][:, None] for x in (offset, rho, begin, finish, turn, end)
        )
        d = np.abs(offset)
        ux, uy = offset.real / d, offset.imag / d  # towards the arc's centre
        r = radius[None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            cosine = (r * r + (d * d - rho * rho)) / (2 * d * r)  # of the angle at the circles' centre
        meets = np.abs(cosine) <= 1.0 + 1e-12
        touches = np.abs(cosine) > 1.0 - 1e-9  # nearly tangent: which side is in is unsure
        cosine = np.clip(cosine, -1.0, 1.0)
        sine = np.sqrt(1.0 - cosine * cosine)
        sx, sy = np.cos(angle), np.sin(angle)  # the spoke at ``angle``
        ahead = np.full(len(angle), np.inf)  # pseudo-angle of the turn to the first crossing
        columns = np.arange(len(angle))
        for side in (1.0, -1.0):
            ex = ux * cosine - side * uy * sine  # direction of the crossing from the circles' centre
            ey = uy * cosine + side * ux * sine
            outx, outy = r * ex - offset.real, r * ey - offset.imag  # from the arc's centre
            bx, by = begin.real, begin.imag
            along = _pseudo_angle((outx * bx + outy * by) / rho, (outy * bx - outx * by) * turn / rho)
            on = meets & (along < end)
            near_end = (np.abs(outx + 1j * outy - rho * begin) < UNSURE) | (
                np.abs(outx + 1j * outy - rho * finish) < UNSURE
            )
            unsure |= ((meets & near_end) | (on & touches)).any(axis=0)
            relx, rely = ex * sx + ey * sy, ey * sx - ex * sy  # e^{i(ψ - angle)}
            k = np.argmax(np.where(on, relx, -2.0), axis=0)
            turned = np.abs(np.arctan2(rely[k, columns], relx[k, columns]))
            gap = np.where(on[k, columns], np.minimum(gap, turned), gap)
            # The region is on the arc's left: towards its centre when the arc turns
            # counter-clockwise.  The circle leaves it where it moves away from that side.
            order = np.where(on & ~touches, _pseudo_angle(relx, rely), np.inf)
            k = np.argmin(order, axis=0)
            nearer = order[k, columns] < ahead
            leaving = (ex[k, columns] * outy[k, columns] - ey[k, columns] * outx[k, columns]) * turn[k, 0] > 0
            ahead = np.where(nearer, order[k, columns], ahead)
            inside = np.where(nearer, leaving, inside).astype(np.int8)
        return gap, np.where(unsure, -2, inside).astype(np.int8)


UNSURE = 1e-9  # m: crossings this near an arc's end, and circles this small, are decided another way


def _pseudo_angle(cosine, sine):
    """A stand-in for the angle in [0, 2π) of (cos, sin), increasing with it, in [0, 4)."""
    return 2.0 - np.copysign(1.0 + cosine, sine)  # 1 - cos for sin >= 0, 3 + cos below


def _curve_name(region: str, index: int) -> str:
    letters = "abcdefghijklmno" if region in ("W0", "W0max") else "pqrstuvwxyzabcdefghijklmno"
    return letters[index] if index < len(letters) else f"c{index}"


def _without_duplicates(keep, forward, starts, ends, middles, tol=_JOIN_TOL, along=None, apart=_JOIN_TOL):
    """Boundary pieces less those running between the same two vertices as an earlier one.

    Two curves from one vertex to another, both with the region on their left, can only both be
    boundary if the lens between them is thinner than the probes can resolve (two candidate
    circles a few 1e-11 m apart); either bounds the region to that accuracy, so one is kept.
    ``middles`` (one per kept piece) tells such twins from two closed curves that merely start
    at the same point (two circles touching where both are cut).  Vertices are the same within
    ``tol``; the curves must be within ``_JOIN_TOL`` of each other, whatever ``tol``.
    ``along(rows)``, optional: points along those kept pieces in their parameter direction,
    (len(rows), k); two pieces are also twins where the middle of each lies within ``apart`` of
    the other's points and both run the same way there (a corner curve and a circle 1e-7 m apart
    over 0.4 mm, whose parameters put their middles 7e-5 m apart: W4 of a random 5R arm).  Both
    can be boundary with the region on one side only where the probes cannot resolve the lens
    between them, so ``apart`` is twice the probes' distance (:func:`~ftw.boundary.pieces._probes`).
    """
    begin = np.where(forward[keep], starts[keep], ends[keep])
    end = np.where(forward[keep], ends[keep], starts[keep])
    ends_meet = (np.abs(begin[:, None] - begin[None, :]) < tol) & (np.abs(end[:, None] - end[None, :]) < tol)
    if along is None:
        same = ends_meet & (np.abs(middles[:, None] - middles[None, :]) < _JOIN_TOL)
    else:
        i, j = np.nonzero(np.triu(ends_meet, 1))
        same = np.zeros_like(ends_meet)
        if len(i):
            rows = np.unique(np.concatenate([i, j]))
            where = np.searchsorted(rows, np.stack([i, j]))
            points = along(rows)
            # the direction each runs with the region on its left, at its middle sample: a
            # region's edge and a hole's edge a hair apart (a crescent) are no twins
            half = points.shape[1] // 2
            heading = (points[:, half + 1] - points[:, half - 1]) * np.where(forward[keep[rows]], 1, -1)
            alike = (np.conj(heading[where[0]]) * heading[where[1]]).real > 0
            near = np.abs(middles[i] - middles[j]) < _JOIN_TOL
            near |= (_polyline_distance(middles[i], points[where[1]]) < apart) & (
                _polyline_distance(middles[j], points[where[0]]) < apart
            )
            twins = near & alike
            same[i[twins], j[twins]] = same[j[twins], i[twins]] = True
    earlier = np.tril(same, -1).any(axis=1)
    return keep[~earlier]


def _polyline_distance(points, lines):
    """(m,) distance from each point to the polyline through the row of ``lines`` (m, k) it pairs with."""
    a, b = lines[:, :-1], lines[:, 1:]
    d = b - a
    length2 = np.maximum(np.abs(d) ** 2, 1e-300)
    t = np.clip(((np.conj(d) * (points[:, None] - a)).real) / length2, 0.0, 1.0)
    return np.abs(a + t * d - points[:, None]).min(axis=1)


def _loops(
    arm: Arm,
    region: str,
    circles: _Circles,
    pieces,
    forward: np.ndarray,
    starts,
    ends,
    short=None,
    tol=_JOIN_TOL,
):
    """Chain oriented boundary pieces into closed loops of merged curves.

    ``forward`` says whether each piece runs with the region on its left in its own parameter
    direction; ``starts`` and ``ends`` are its end points in that direction; ``short`` marks the
    pieces shorter than the join tolerance ``tol``, used only to bridge a gap (:func:`_chains`).

    Returns the loops and the Green's-theorem terms of the chords that close the gaps (shorter
    than the join tolerance) left at vertices by rounding and by dropped specks: a gap of
    1e-8 m at 0.7 m from the base is otherwise an error of 4e-9 m² in the area.
    """
    p_begin = np.where(forward, starts, ends)
    p_end = np.where(forward, ends, starts)
    # Green's terms of every piece in its own direction, all at once: corner pieces integrated,
    # circle pieces in closed form.
    terms = np.full(len(pieces), np.nan)
    rows, coefficients, sign = pieces.corner_table()
    if len(rows):
        terms[rows] = _corner_area_terms(coefficients, sign, pieces.start[rows], pieces.end[rows])
    rows = np.flatnonzero(pieces.circle)
    if len(rows):
        source = pieces.source[rows]
        centre, radius = circles.centre[source], circles.radius[source]
        terms[rows] = arc_area_term(centre, radius, pieces.start[rows], pieces.end[rows])
    chains = _chains(region, p_begin, p_end, short, tol)
    loops = [_merge(arm, chain, pieces, circles, forward, terms) for chain in chains]
    return loops, _chord_terms(chains, p_begin, p_end)


def _chains(region: str, p_begin, p_end, short=None, tol=_JOIN_TOL) -> list[list[int]]:
    """Pieces chained end to start into closed loops (lists of indices), nearest start first.

    ``short`` pieces (shorter than the join tolerance ``tol``) neither start a loop nor continue one
    that another piece continues: each is used once, only where no other piece starts within
    the tolerance; those left over are dropped (crossings computed twice).
    """
    n = len(p_begin)
    gap = np.abs(p_begin[None, :] - p_end[:, None])  # from the end of piece i to the start of j
    # For each end, the starts within the join tolerance, nearest first (ties: lower index, as
    # an argmin over the row would take): a loop only ever continues to one of those.
    i, j = np.nonzero(gap < tol)
    order = np.lexsort((j, gap[i, j], i))
    near = [[] for _ in range(n)]
    for a, b in zip(i[order].tolist(), j[order].tolist(), strict=True):
        near[a].append(b)
    spare = [False] * n if short is None else [bool(v) for v in short]
    used = list(spare)
    chains = []
    for first in range(n):
        if used[first]:
            continue
        chain = [first]
        used[first] = True
        while first not in near[chain[-1]]:
            nxt = next((k for k in near[chain[-1]] if not used[k]), None)
            if nxt is not None:
                used[nxt] = True
            else:  # a bridge: a short piece starting here
                nxt = next((k for k in near[chain[-1]] if spare[k]), None)
                if nxt is None:
                    where = p_end[chain[-1]]
                    raise BoundaryError(
                        f"{region}: the boundary does not close near ({where.real:.6f}, {where.imag:.6f}) m; "
                        "a boundary curve lies outside the candidate families"
                    )
                spare[nxt] = False
            chain.append(nxt)
        chains.append(chain)
    return chains


def _chord_terms(chains, p_begin, p_end) -> float:
    order = np.concatenate(chains)
    following = np.concatenate([np.roll(chain, -1) for chain in chains])
    return float((0.5 * (np.conj(p_end[order]) * p_begin[following]).imag).sum())


def _merge(arm, chain, pieces, circles, forward, terms):
    """Consecutive pieces of one curve with one condition become one arc."""
    circle, source, member = pieces.circle.tolist(), pieces.source.tolist(), pieces.member.tolist()
    runs = []
    for index in chain:
        if circle[index]:
            key = ("circle", source[index], pieces.members[member[index]][0].conditions)
        else:
            key = ("corner", source[index], pieces.corners[source[index]].conditions)
        if runs and runs[-1][0] == key:
            runs[-1][1].append(index)
        else:
            runs.append((key, [index]))
    if len(runs) > 1 and runs[0][0] == runs[-1][0]:
        runs[0] = (runs[0][0], runs[-1][1] + runs[0][1])
        runs.pop()
    arcs = []
    links = tuple(arm.links)
    start, end, ahead, term = pieces.start.tolist(), pieces.end.tolist(), forward.tolist(), terms.tolist()
    for (kind, source, _), indices in runs:
        first = indices[0]
        if kind == "circle":
            candidate, offset, _, _ = pieces.members[member[first]]
            signed = [end[k] - start[k] if ahead[k] else -(end[k] - start[k]) for k in indices]
            # numpy's sum, as before (pairwise from eight terms on): the same last bit
            total = sum(signed) if len(signed) < 8 else float(np.sum(signed))
            a0 = start[first] if ahead[first] else end[first]
            t0 = _angle_in(a0 - offset, (candidate.lower, candidate.upper))
            t0 = a0 - offset if t0 is None else t0
            fixed = {j + 1: candidate.fixed[j] for j in range(len(candidate.fixed)) if j != candidate.varying}
            arcs.append(
                Arc(
                    candidate.varying + 1,
                    float(t0),
                    float(t0 + total),
                    fixed,
                    candidate.conditions,
                    "arc",
                    complex(circles.centre[source]),
                    float(circles.radius[source]),
                    # the pieces' own terms: a speck dropped inside the run leaves a gap that
                    # a0 .. a0 + total would shift the arc across (1e-9 m² seen)
                    float(sum(term[k] if ahead[k] else -term[k] for k in indices)),
                    candidate,
                    links,
                )
            )
        else:
            corner = pieces.corners[source]
            last = indices[-1]
            if ahead[first]:
                t0, t1 = start[first], end[last]
            else:
                t0, t1 = end[first], start[last]
            signed = [term[k] if ahead[k] else -term[k] for k in indices]
            area = sum(signed) if len(signed) < 8 else float(np.sum(signed))
            fixed = {j + 1: v for a in (corner.first, corner.second) for j, v in a.values().items()}
            arcs.append(
                Arc(
                    corner.locked + 1,
                    float(t0),
                    float(t1),
                    fixed,
                    corner.conditions,
                    "corner",
                    None,
                    None,
                    float(area),
                    corner,
                    links,
                )
            )
    return arcs
