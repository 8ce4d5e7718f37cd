"""Exact workspace boundaries as loops of circular arcs (paper Sec. IV, Tables II-III).

Every boundary curve of W0, Wi and WF of a planar 3R arm is a circular arc on which two joints
are fixed and the third varies: about the base when joint 1 varies, about joint 2 when joint 2
varies, about joint 3 when joint 3 varies.  The fixed values come from the conditions of the
paper's tables: an artificial limit (a_i, ā_i), a physical limit (b_i, b̄_i), or a singularity
of the arm left after a locked failure (n_Ji = 0, Eq. 3).

Nothing is typed in by hand.  For each region ftw

1. generates candidate arcs from the critical strata of a box of joint values: its edges (two
   joints at limits), the singular curves of its faces (one joint at a limit, n_Jm = 0), and the
   arm's own singular circles (θ2, θ3 ∈ {0, π});
2. splits every candidate circle where it meets every other;
3. tests a point just inside and just outside each piece with the exact membership test of
   :mod:`ftw.membership`; a piece whose two sides differ is boundary, oriented with the region on
   its left;
4. chains the boundary pieces into closed loops, merging neighbours with the same condition.

A chain that does not close means a boundary curve outside the candidate families; the region is
then reported as unresolved (:class:`BoundaryError`) rather than given a wrong area.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw.membership import in_w0, in_wi, limits_array
from ftw.robot import TWO_PI, Arm

__all__ = [
    "Arc",
    "Boundary",
    "BoundaryError",
    "REGIONS",
    "arc_area_term",
    "corner_area_term",
    "region_boundary",
]

REGIONS = ("W0", "W1", "W2", "W3", "WF", "W0max")
_GROUP_TOL = 1e-9  # circles closer than this (centre and radius, m) are the same circle
_JOIN_TOL = 1e-7  # arc ends closer than this (m) are the same vertex
_MIN_RADIUS = 1e-9
_TANGENT = 1e-7  # m; circles crossing at points closer than twice this are taken as touching
_MIN_PIECE = 1e-9  # radians; shorter pieces are crossings computed twice, and are dropped
_PROBE = 1e-7  # of the reach: how far beside a piece its two sides are tested ...
_MIN_PROBE = 1e-10  # ... and the least distance, when another curve passes closer
_TOUCH = 1e-6  # m; a corner curve passing a circle closer than this is cut where it is closest
_TOUCH_SAMPLE = 1e-3  # m; sampled minima closer than this are refined (samples are 0.5° apart)
_LOWER_BAR, _OVER_BAR = "\u0332", "\u0304"


class BoundaryError(RuntimeError):
    """A region's boundary could not be resolved into closed loops of known arcs."""


def _limit_name(kind: str, joint: int) -> str:
    letter = "a" if kind.startswith("artificial") else "b"
    mark = _LOWER_BAR if kind.endswith("lower") else _OVER_BAR
    return f"q{joint + 1} = {letter}{mark}{joint + 1}"


@dataclasses.dataclass(frozen=True)
class _Value:
    """A value at which a joint is held on a candidate arc, and why."""

    angle: float
    condition: str


def _box_values(arm: Arm, box: np.ndarray, kinds: list[tuple[str, str]]):
    """Candidate fixed values per joint: the box's limits, plus θ2, θ3 ∈ {0, π} inside it."""
    values = []
    for j in range(3):
        row = []
        if box[j, 1] - box[j, 0] < TWO_PI - 1e-12:
            row.append(_Value(float(box[j, 0]), _limit_name(kinds[j][0], j)))
            row.append(_Value(float(box[j, 1]), _limit_name(kinds[j][1], j)))
        if j > 0:
            for angle in (0.0, math.pi):
                inside = _angle_in(angle, box[j])
                if inside is not None:
                    text = (
                        "n_J1(q) = 0"
                        if j == 2
                        else f"q2 = {int(round(math.degrees(angle)))}° (n_J3 = 0 with θ3 = 0 or π)"
                    )
                    row.append(_Value(inside, text))
        values.append(row)
    return values


def _angle_in(angle: float, interval) -> float | None:
    """The representative of ``angle`` (mod 2π) inside ``interval``, or None."""
    lo, hi = float(interval[0]), float(interval[1])
    shifted = lo + (angle - lo) % TWO_PI
    if shifted <= hi + 1e-12:
        return min(shifted, hi)
    if abs(shifted - TWO_PI - lo) < 1e-12:
        return lo
    return None


def _face_singular_values(arm: Arm, joint: int, angle: float):
    """Values of the other wrist joint on the singular curve of the face q_joint = angle.

    joint 1 (q2 = c): n_J2 = 0  <=>  l2 sin q3 + l1 sin(c + q3) = 0, solved for q3;
    joint 2 (q3 = c): n_J3 = 0  <=>  l2 sin q2 + l3 sin(q2 + c) = 0, solved for q2.
    """
    l1, l2, l3 = arm.links
    if joint == 1:
        base = -math.atan2(l1 * math.sin(angle), l2 + l1 * math.cos(angle))
        return 2, [base, base + math.pi], "n_J2(q) = 0"
    base = -math.atan2(l3 * math.sin(angle), l2 + l3 * math.cos(angle))
    return 1, [base, base + math.pi], "n_J3(q) = 0"


@dataclasses.dataclass(frozen=True)
class _Candidate:
    varying: int
    fixed: tuple[float, float, float]  # NaN at the varying joint
    conditions: tuple[str, str]
    lower: float
    upper: float


def box_candidates(arm: Arm, box, kinds) -> list[_Candidate]:
    """Candidate boundary arcs of the image of a box of joint values (and of slices of it).

    Edges of the box (two joints at limits, the third over its range), singular curves of its
    faces (n_Jm = 0 on the face q_m = limit), and arcs with θ2 or θ3 at 0 or π (where n_J1 or the
    whole Jacobian's rank drops).
    """
    box = np.asarray(box, dtype=float)
    values = _box_values(arm, box, kinds)
    out = []
    for varying in range(3):
        j, k = [m for m in range(3) if m != varying]
        for vj in values[j]:
            for vk in values[k]:
                fixed = [math.nan] * 3
                fixed[j], fixed[k] = vj.angle, vk.angle
                out.append(_Candidate(varying, tuple(fixed), (vj.condition, vk.condition), *box[varying]))
    for face in (1, 2):
        for value in values[face][:2] if box[face, 1] - box[face, 0] < TWO_PI - 1e-12 else []:
            other, solutions, text = _face_singular_values(arm, face, value.angle)
            for solution in solutions:
                inside = _angle_in(solution, box[other])
                if inside is None:
                    continue
                fixed = [math.nan] * 3
                fixed[face], fixed[other] = value.angle, inside
                conditions = (text, value.condition) if other < face else (value.condition, text)
                out.append(_Candidate(0, tuple(fixed), conditions, *box[0]))
    return out


def slice_corner_candidates(arm: Arm, box, kinds) -> list[_Candidate]:
    """Arcs traced by corners of the post-failure workspace of a locked joint 1.

    With joint 1 locked at θ, links 2-3 form the same two-link arm rotated by θ, and the corners
    where a boundary arc of one elbow branch crosses one of the other branch keep their
    (q2, q3) as θ varies: they trace circles about the base.  The elbow flip of (q2, q3) is
    (q2 + 2 arg(l2 + l3 e^{iq3}), -q3).  Two kinds of crossing give fixed values:

    * q2 = c on one branch and q2 = c' on the other:  arg(l2 + l3 e^{iq3}) = (c' - c) / 2;
    * q2 = c on one branch and q3 = c' on the other:  q3 = -c'.
    """
    box = np.asarray(box, dtype=float)
    l2, l3 = float(arm.links[1]), float(arm.links[2])
    if box[1, 1] - box[1, 0] >= TWO_PI - 1e-12:
        return []
    out = []
    limits2 = [
        (float(box[1, 0]), _limit_name(kinds[1][0], 1)),
        (float(box[1, 1]), _limit_name(kinds[1][1], 1)),
    ]
    for c, name in limits2:
        for c_other, name_other in limits2:
            if c_other == c:
                continue
            for gamma in ((c_other - c) / 2, (c_other - c) / 2 + math.pi):
                ratio = l2 * math.sin(gamma) / l3
                if abs(ratio) > 1:
                    continue
                for s in (gamma + math.asin(ratio), gamma + math.pi - math.asin(ratio)):
                    beta = math.atan2(l3 * math.sin(s), l2 + l3 * math.cos(s))
                    if abs(math.remainder(c + 2 * beta - c_other, TWO_PI)) > 1e-9:
                        continue
                    inside = _angle_in(s, box[2])
                    if inside is not None:
                        text = f"other elbow branch at {name_other.split(' = ')[1]}"
                        out.append(_Candidate(0, (math.nan, c, inside), (name, text), *box[0]))
        if box[2, 1] - box[2, 0] < TWO_PI - 1e-12:
            for k, value in enumerate(box[2]):
                inside = _angle_in(-float(value), box[2])
                if inside is not None:
                    text = f"other elbow branch at {_limit_name(kinds[2][k], 2).split(' = ')[1]}"
                    out.append(_Candidate(0, (math.nan, c, inside), (name, text), *box[0]))
    return out


def _circle_arrays(links, varying, q1, q2, q3):
    """Centre (complex), radius and angle offset of the circle traced when ``varying`` turns."""
    l1, l2, l3 = links
    if varying == 0:
        reach = l1 + l2 * np.exp(1j * q2) + l3 * np.exp(1j * (q2 + q3))
        return np.zeros_like(reach), np.abs(reach), np.angle(reach)
    if varying == 1:
        tail = l2 + l3 * np.exp(1j * q3)
        return l1 * np.exp(1j * q1) + 0j, np.abs(tail), q1 + np.angle(tail)
    centre = l1 * np.exp(1j * q1) + l2 * np.exp(1j * (q1 + q2))
    return centre, np.full(np.shape(centre), float(l3)), q1 + q2


def _circle(links, varying, fixed):
    centre, radius, offset = _circle_arrays(links, varying, *(np.asarray(f, dtype=float) for f in fixed))
    return complex(centre), float(radius), float(offset)


# -- corners of a post-failure workspace that move as the locked angle varies --------------------


@dataclasses.dataclass(frozen=True)
class _SliceArc:
    """A boundary arc of the workspace left with a joint locked at θ: joint ``joint`` held at ``value``."""

    joint: int
    value: float
    condition: str


def _slice_coefficients(links, locked: int, arc: _SliceArc):
    """(A, B, C, D) with the slice arc's circle centred at A + B w, of radius |C + D w|, w = e^{iθ}.

    Locked joint 2 (θ = q2): q1 = v gives the circle of joint 3 about l1 e^{iv} + l2 e^{i(v+θ)}
    with radius l3; q3 = v the circle of joint 1 of radius |l1 + (l2 + l3 e^{iv}) w|.
    Locked joint 3 (θ = q3): q1 = v gives the circle of joint 2 about l1 e^{iv} of radius
    |l2 + l3 w|; q2 = v the circle of joint 1 of radius |l1 + l2 e^{iv} + l3 e^{iv} w|.
    """
    l1, l2, l3 = (float(v) for v in links)
    e = complex(math.cos(arc.value), math.sin(arc.value))
    if locked == 1:
        return (l1 * e, l2 * e, l3, 0.0) if arc.joint == 0 else (0.0, 0.0, l1, l2 + l3 * e)
    if locked == 2:
        return (l1 * e, 0.0, l2, l3) if arc.joint == 0 else (0.0, 0.0, l1 + l2 * e, l3 * e)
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


def _make_corner(links, locked, first, second, sign, lower, upper) -> _Corner:
    coefficients = _slice_coefficients(links, locked, first) + _slice_coefficients(links, locked, second)
    return _Corner(locked, first, second, float(sign), float(lower), float(upper), coefficients)


def _corner_table(corners):
    """(K, 8) complex coefficients and (K,) signs of a list of corner curves."""
    coefficients = np.array([c.coefficients for c in corners], dtype=complex).reshape(-1, 8)
    return coefficients, np.array([c.sign for c in corners], dtype=float)


def _corner_geometry(coefficients, sign, theta):
    """Points of corner curves at locked angles ``theta`` and the discriminant h² (m²) there.

    ``coefficients`` (..., 8) and ``sign`` (...) broadcast with ``theta``; the point is the
    crossing of the two slice circles on the side ``sign``, real where h² >= 0.
    """
    w = np.exp(1j * np.asarray(theta, dtype=float))
    a1, b1, c1, d1, a2, b2, c2, d2 = np.moveaxis(np.asarray(coefficients), -1, 0)
    centre_a, centre_b = a1 + b1 * w, a2 + b2 * w
    u, v = c1 + d1 * w, c2 + d2 * w
    ra2 = u.real * u.real + u.imag * u.imag
    rb2 = v.real * v.real + v.imag * v.imag
    delta = centre_b - centre_a
    d2 = delta.real * delta.real + delta.imag * delta.imag
    with np.errstate(divide="ignore", invalid="ignore"):
        along = (ra2 - rb2 + d2) / (2 * d2)  # distance along delta from centre_a, over |delta|
        h2 = np.where(d2 > 1e-24, ra2 - along * along * d2, -1.0)
        point = centre_a + delta * (along + 1j * sign * np.sqrt(np.maximum(h2, 0.0) / d2))
    return point, h2


def _corner_velocity(coefficients, sign, theta):
    """Points of corner curves and their derivatives dx/dθ, in closed form (arguments as above).

    Differentiating :func:`_corner_geometry` term by term (dw/dθ = i w) keeps the quadrature
    of :func:`_corner_area_terms` at rounding error; a finite difference of step 1e-6 would
    leave 1e-10 of noise in the derivative.
    """
    w = np.exp(1j * np.asarray(theta, dtype=float))
    dw = 1j * w
    a1, b1, c1, d1, a2, b2, c2, d2 = np.moveaxis(np.asarray(coefficients), -1, 0)
    centre_a, u, v = a1 + b1 * w, c1 + d1 * w, c2 + d2 * w
    delta = (a2 - a1) + (b2 - b1) * w
    ddelta = (b2 - b1) * dw
    ra2, rb2, dd = np.abs(u) ** 2, np.abs(v) ** 2, np.abs(delta) ** 2
    dra2 = 2 * (np.conj(u) * d1 * dw).real
    drb2 = 2 * (np.conj(v) * d2 * dw).real
    ddd = 2 * (np.conj(delta) * ddelta).real
    with np.errstate(divide="ignore", invalid="ignore"):
        along = (ra2 - rb2 + dd) / (2 * dd)
        dalong = (dra2 - drb2 + ddd) / (2 * dd) - along * ddd / dd
        gamma = np.maximum(ra2 / dd - along * along, 0.0)
        dgamma = dra2 / dd - ra2 * ddd / dd**2 - 2 * along * dalong
        beta = np.sqrt(gamma)
        dbeta = np.where(beta > 0, dgamma / (2 * beta), 0.0)
        point = centre_a + delta * (along + 1j * sign * beta)
        velocity = b1 * dw + ddelta * (along + 1j * sign * beta) + delta * (dalong + 1j * sign * dbeta)
    return point, velocity


def _corner_points(corner: _Corner, theta):
    """(...) complex points of one corner curve at locked angles ``theta``."""
    return _corner_geometry(np.array(corner.coefficients), corner.sign, theta)[0]


def corner_candidates(arm: Arm, box, kinds, locked: int) -> list[_Corner]:
    """Non-circular boundary curves of W2 (locked = 1) or W3 (locked = 2).

    With joint 2 or 3 locked at θ, the two-link arm left changes shape with θ, so the corners
    of its workspace where two boundary arcs cross (a joint limit on one elbow branch, another
    limit or the singular circle on the other) move along curves that are not circles.  Each
    is computed pointwise as the crossing of two circles.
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
    theta = np.linspace(box[locked, 0], box[locked, 1], 241)
    _, h2 = _corner_geometry(coefficients[:, None, :], 1.0, theta[None, :])
    valid = h2 >= 0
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
                out.append(_make_corner(links, locked, first, second, sign, lo, hi))
    return out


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
        done = (np.abs(step) <= 4e-15 * np.maximum(1.0, np.abs(x))) | (np.abs(value) <= 1e-15)
        nxt = x - step
        inside = (nxt >= np.minimum(a, b)) & (nxt <= np.maximum(a, b))
        x = np.where(done, x, np.where(inside, nxt, 0.5 * (a + b)))
        if done.all():
            break
    return x


def _roots(function, a, b, *, iterations: int = 60):
    """Roots of a vectorised ``function`` in brackets [a, b] (arrays), by the Illinois method.

    Each bracket must hold a sign change (or a zero at an end); all are refined at once.
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fa, fb = function(a), function(b)
    for _ in range(iterations):
        # Done where the bracket is down to rounding or the value is (m² or m²/rad of g).
        done = (np.abs(b - a) <= 1e-15 * np.maximum(1.0, np.abs(a))) | (np.abs(fb) < 1e-13) | (fa == 0)
        if done.all():
            break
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
    return np.where(np.abs(fa) < np.abs(fb), a, b)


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

    @property
    def condition(self) -> str:
        """The boundary condition satisfied, as in Tables II-III: "q1 = ā1 and q3 = a̲3"."""
        if self.kind == "corner":
            return f"corner: {self.conditions[0]} crosses {self.conditions[1]}"
        return " and ".join(self.conditions)

    def points(self, count: int = 64) -> np.ndarray:
        """(count, 2) points along the curve in its direction, metres."""
        t = np.linspace(self.start, self.end, count)
        if self.kind == "corner":
            z = _corner_points(self.source, t)
        else:
            q = [np.full_like(t, self.fixed.get(j, 0.0)) for j in (1, 2, 3)]
            q[self.joint - 1] = t
            l1, l2, l3 = self.links
            z = (
                l1 * np.exp(1j * q[0])
                + l2 * np.exp(1j * (q[0] + q[1]))
                + l3 * np.exp(1j * (q[0] + q[1] + q[2]))
            )
        return np.stack([z.real, z.imag], axis=1)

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


_GAUSS = np.polynomial.legendre.leggauss(48)


def _corner_area_terms(coefficients, sign, start, end) -> np.ndarray:
    """½∫(x dy - y dx) along corner curves (rows of ``coefficients``) from ``start`` to ``end``.

    Not circles, so no closed form: Gauss-Legendre quadrature (48 nodes) in u with
    θ = start + (end - start)(1 - cos u)/2, which removes the square-root behaviour at the
    ends where the two crossing arcs become tangent.  Converges to rounding error.
    """
    nodes, weights = _GAUSS
    u = 0.5 * np.pi * (nodes + 1)
    start, end = np.asarray(start, dtype=float)[:, None], np.asarray(end, dtype=float)[:, None]
    coefficients, sign = np.asarray(coefficients)[:, None, :], np.asarray(sign, dtype=float)[:, None]
    theta = start + (end - start) * 0.5 * (1 - np.cos(u))
    x, velocity = _corner_velocity(coefficients, sign, theta)
    derivative = velocity * (end - start) * 0.5 * np.sin(u)  # dx/du
    integrand = 0.5 * (np.conj(x) * derivative).imag
    return 0.5 * np.pi * integrand @ weights


def corner_area_term(corner: _Corner, start: float, end: float) -> float:
    """½∫(x dy - y dx) along one corner curve from locked angle ``start`` to ``end`` (m²)."""
    coefficients, sign = _corner_table([corner])
    return float(_corner_area_terms(coefficients, sign, [start], [end])[0])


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
    """

    region: str
    loops: list
    area: float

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


def _curve_name(region: str, index: int) -> str:
    letters = "abcdefghijklmno" if region in ("W0", "W0max") else "pqrstuvwxyzabcdefghijklmno"
    return letters[index] if index < len(letters) else f"c{index}"


# -- pieces ------------------------------------------------------------------------------------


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
        for joint in range(3):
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


_SAMPLES = 193


def _distinct_corners(links, corners, circles: _Circles):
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
    joint, 33 to ``_SAMPLES`` each) and every bracketed crossing is refined at once.
    """
    cuts = [[] for _ in corners]
    if not corners:
        return cuts
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    counts = np.clip(np.ceil((upper - lower) / 0.009), 33, _SAMPLES).astype(int)
    owner = np.repeat(np.arange(len(corners)), counts)
    position = np.arange(owner.size) - (np.cumsum(counts) - counts)[owner]
    t = lower[owner] + (upper - lower)[owner] * position / (counts[owner] - 1)
    z = _corner_geometry(coefficients[owner], sign[owner], t)[0]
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

            def distance(s):
                point, velocity = _corner_velocity(coefficients[rows], sign[rows], s)
                offset = point - centres[group]
                return np.abs(offset) ** 2 - radii[group] ** 2, 2 * (np.conj(offset) * velocity).real

            roots = _newton_roots(distance, t[k], t[k + 1])
            add(rows, roots, _corner_geometry(coefficients[rows], sign[rows], roots)[0], group)
        add(*_touching(coefficients, sign, owner, t, g, circles))
    bounds = np.cumsum(counts)[:-1]
    polylines = list(zip(np.split(t, bounds), np.split(z, bounds), strict=True))
    low = np.array([[p[1].real.min(), p[1].imag.min()] for p in polylines])
    high = np.array([[p[1].real.max(), p[1].imag.max()] for p in polylines])
    for m in range(len(corners)):
        for n in range(m + 1, len(corners)):
            if (low[m] > high[n]).any() or (low[n] > high[m]).any():
                continue  # bounding boxes apart
            for s_m, s_n in _polyline_crossings(polylines[m], polylines[n]):
                s_m, s_n = _refine_crossing(corners[m], corners[n], s_m, s_n)
                cuts[m].append(s_m)
                cuts[n].append(s_n)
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
        rows = np.array([index for index, row in enumerate(cuts) for _ in row], dtype=int)
        parameters = np.array([v for row in cuts for v in row])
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
    in closed form.  A cut where nothing touches is harmless.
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

    def slope(s, rows=rows, group=group):
        point, velocity = _corner_velocity(coefficients[rows], sign[rows], s)
        return 2 * (np.conj(point - circles.centre[group]) * velocity).real

    a = t[np.where(before[k], k - 1, k)]
    b = t[np.where(after[k], k + 1, k)]
    ok = (np.sign(slope(a)) * np.sign(slope(b)) <= 0) & (b > a)
    rows, group, a, b = rows[ok], group[ok], a[ok], b[ok]
    if not len(rows):
        return empty
    roots = _roots(lambda s: slope(s, rows, group), a, b)
    points = _corner_geometry(coefficients[rows], sign[rows], roots)[0]
    near = np.abs(np.abs(points - circles.centre[group]) - circles.radius[group]) < _TOUCH
    return rows[near], roots[near], points[near], group[near]


def _polyline_crossings(first, second):
    (t1, z1), (t2, z2) = first, second
    p, r = z1[:-1, None], (z1[1:] - z1[:-1])[:, None]
    q, s = z2[None, :-1], (z2[1:] - z2[:-1])[None, :]
    cross = (np.conj(r) * s).imag
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (np.conj(q - p) * s).imag / cross
        v = (np.conj(q - p) * r).imag / cross
    hit = np.argwhere((np.abs(cross) > 1e-300) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1))
    return [(t1[a] + u[a, b] * (t1[a + 1] - t1[a]), t2[b] + v[a, b] * (t2[b + 1] - t2[b])) for a, b in hit]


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


def _pieces(links, circles: _Circles, corners) -> _Pieces:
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
        cover = (member_group[None, :] == cut_group[:, None]) & (
            np.mod(middle[:, None] - member_start[None, :], TWO_PI) <= member_span[None, :]
        )
        useful = np.flatnonzero(cover.any(axis=1) & (upper - cut_angle > _MIN_PIECE))
        parts.append(
            (
                np.ones(len(useful), bool),
                cut_group[useful],
                cut_angle[useful],
                upper[useful],
                cover.argmax(axis=1)[useful],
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
        gap = np.abs(np.abs(middle[:, None] - circles.centre[None, :]) - circles.radius[None, :])
        rows = np.flatnonzero(pieces.circle)
        gap[rows, pieces.source[rows]] = np.inf
        step = np.minimum(step, 0.25 * gap.min(axis=1))
    if pieces.corners:
        gap = _corner_distances(pieces.corners, middle, 4 * step.max())
        rows = np.flatnonzero(~pieces.circle)
        gap[rows, pieces.source[rows]] = np.inf
        step = np.minimum(step, 0.25 * gap.min(axis=1))
    return np.maximum(step, _MIN_PROBE * arm.reach)


def _corner_distances(corners, points, within, samples: int = 65):
    """(P, K) distances from points to corner curves, exact where under ``within``, else a bound.

    The nearest of ``samples`` samples gives a distance good to half a chord; pairs that may be
    closer than ``within`` are refined by Gauss-Newton steps on the foot of the perpendicular.
    """
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    t = lower[:, None] + (upper - lower)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
    z = _corner_geometry(coefficients[:, None, :], sign[:, None], t)[0]
    distance = np.abs(points[:, None, None] - z[None, :, :])
    nearest = distance.argmin(axis=2)
    coarse = np.take_along_axis(distance, nearest[..., None], axis=2)[..., 0]
    chord = 0.5 * np.abs(np.diff(z, axis=1)).max(axis=1)
    out = np.maximum(coarse - chord[None, :], within)
    p, k = np.nonzero(coarse - chord[None, :] < within)
    if not len(p):
        return out
    theta = t[k, nearest[p, k]]
    for _ in range(3):
        point, velocity = _corner_velocity(coefficients[k], sign[k], theta)
        speed = np.abs(velocity) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            move = np.where(speed > 0, (np.conj(point - points[p]) * velocity).real / speed, 0.0)
        theta = np.clip(theta - move, lower[k], upper[k])
    out[p, k] = np.abs(_corner_geometry(coefficients[k], sign[k], theta)[0] - points[p])
    return out


def _probes(arm, circles, pieces: _Pieces):
    """Points just left and just right of each piece's middle, in parameter direction."""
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
    return left, right


def _without_duplicates(keep, forward, starts, ends):
    """Boundary pieces less those running between the same two vertices as an earlier one.

    Two curves from one vertex to another, both with the region on their left, can only both be
    boundary if the lens between them is thinner than the probes can resolve (two candidate
    circles a few 1e-11 m apart); either bounds the region to that accuracy, so one is kept.
    """
    begin = np.where(forward[keep], starts[keep], ends[keep])
    end = np.where(forward[keep], ends[keep], starts[keep])
    same = (np.abs(begin[:, None] - begin[None, :]) < _JOIN_TOL) & (
        np.abs(end[:, None] - end[None, :]) < _JOIN_TOL
    )
    earlier = np.tril(same, -1).any(axis=1)
    return keep[~earlier]


def _loops(arm: Arm, region: str, circles: _Circles, pieces, forward: np.ndarray, starts, ends):
    """Chain oriented boundary pieces into closed loops of merged curves.

    ``forward`` says whether each piece runs with the region on its left in its own parameter
    direction; ``starts`` and ``ends`` are its end points in that direction.

    Returns the loops and the Green's-theorem terms of the chords that close the gaps (shorter
    than the join tolerance) left at vertices by rounding and by dropped specks: a gap of
    1e-8 m at 0.7 m from the base is otherwise an error of 4e-9 m² in the area.
    """
    p_begin = np.where(forward, starts, ends)
    p_end = np.where(forward, ends, starts)
    # Green's terms of the corner pieces in their own direction, integrated all at once.
    terms = np.full(len(pieces), np.nan)
    rows, coefficients, sign = pieces.corner_table()
    if len(rows):
        terms[rows] = _corner_area_terms(coefficients, sign, pieces.start[rows], pieces.end[rows])
    n = len(pieces)
    chains = _chains(p_begin, p_end)
    if chains is not None:
        loops = [_merge(arm, chain, pieces, circles, forward, terms) for chain in chains]
        return loops, _chord_terms(chains, p_begin, p_end)
    used = np.zeros(n, dtype=bool)
    loops = []
    chains = []
    for first in range(n):
        if used[first]:
            continue
        chain = [first]
        used[first] = True
        while abs(p_end[chain[-1]] - p_begin[first]) >= _JOIN_TOL:
            gap = np.abs(p_begin - p_end[chain[-1]])
            gap[used] = np.inf
            nxt = int(np.argmin(gap))
            if gap[nxt] >= _JOIN_TOL:
                where = p_end[chain[-1]]
                raise BoundaryError(
                    f"{region}: the boundary does not close near ({where.real:.6f}, {where.imag:.6f}) m; "
                    "a boundary curve lies outside the candidate families"
                )
            chain.append(nxt)
            used[nxt] = True
        loops.append(_merge(arm, chain, pieces, circles, forward, terms))
        chains.append(chain)
    return loops, _chord_terms(chains, p_begin, p_end)


def _chains(p_begin, p_end):
    """Loops as lists of piece indices when every piece has one clear successor, else None.

    The common case, done with one distance matrix; ambiguous vertices (two pieces starting
    within the join tolerance of one end) are left to the greedy chaining of :func:`_loops`.
    """
    n = len(p_begin)
    gap = np.abs(p_begin[None, :] - p_end[:, None])
    successor = gap.argmin(axis=1)
    close = gap < _JOIN_TOL
    if not (close.sum(axis=1) == 1).all() or len(np.unique(successor)) != n:
        return None
    seen = np.zeros(n, dtype=bool)
    chains = []
    for first in range(n):
        if seen[first]:
            continue
        chain = [first]
        seen[first] = True
        while successor[chain[-1]] != first:
            chain.append(int(successor[chain[-1]]))
            seen[chain[-1]] = True
        chains.append(chain)
    return chains


def _chord_terms(chains, p_begin, p_end) -> float:
    order = np.concatenate(chains)
    following = np.concatenate([np.roll(chain, -1) for chain in chains])
    return float((0.5 * (np.conj(p_end[order]) * p_begin[following]).imag).sum())


def _merge(arm, chain, pieces, circles, forward, terms):
    """Consecutive pieces of one curve with one condition become one arc."""
    runs = []
    for index in chain:
        circle, source = bool(pieces.circle[index]), int(pieces.source[index])
        if circle:
            conditions = pieces.members[pieces.member[index]][0].conditions
        else:
            conditions = pieces.corners[source].conditions
        key = ("circle" if circle else "corner", source, conditions)
        if runs and runs[-1][0] == key:
            runs[-1][1].append(index)
        else:
            runs.append((key, [index]))
    if len(runs) > 1 and runs[0][0] == runs[-1][0]:
        runs[0] = (runs[0][0], runs[-1][1] + runs[0][1])
        runs.pop()
    arcs = []
    links = tuple(arm.links)
    for (kind, source, _), indices in runs:
        first = indices[0]
        if kind == "circle":
            candidate, offset, _, _ = pieces.members[pieces.member[first]]
            centre, radius = circles.centre[source], circles.radius[source]
            signed = (pieces.end[indices] - pieces.start[indices]) * np.where(forward[indices], 1, -1)
            a0 = float(pieces.start[first] if forward[first] else pieces.end[first])
            total = float(signed.sum())
            t0 = _angle_in(a0 - offset, (candidate.lower, candidate.upper))
            t0 = a0 - offset if t0 is None else t0
            fixed = {j + 1: candidate.fixed[j] for j in range(3) if j != candidate.varying}
            arcs.append(
                Arc(
                    candidate.varying + 1,
                    float(t0),
                    float(t0 + total),
                    fixed,
                    candidate.conditions,
                    "arc",
                    complex(centre),
                    float(radius),
                    float(arc_area_term(centre, radius, a0, a0 + total)),
                    candidate,
                    links,
                )
            )
        else:
            corner = pieces.corners[source]
            last = indices[-1]
            if forward[first]:
                t0, t1 = pieces.start[first], pieces.end[last]
            else:
                t0, t1 = pieces.end[first], pieces.start[last]
            area = float((terms[indices] * np.where(forward[indices], 1, -1)).sum())
            fixed = {a.joint + 1: a.value for a in (corner.first, corner.second)}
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


def _active_corners(arm: Arm, corners, member, samples: int = 41):
    """Corner curves cut down to where they may be boundary, judged on a sampling of each.

    A fast path only: if a short boundary stretch slips between samples the loops do not close
    and the caller retries with every corner whole.
    """
    if not corners:
        return corners
    coefficients, sign = _corner_table(corners)
    lower = np.array([c.lower for c in corners])
    upper = np.array([c.upper for c in corners])
    t = lower[:, None] + (upper - lower)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
    z = _corner_geometry(coefficients[:, None, :], sign[:, None], t)[0]
    tangent = np.gradient(z, axis=1)
    size = np.abs(tangent)
    normal = np.where(size > 0, 1j * tangent / np.where(size > 0, size, 1), 1j)
    step = 1e-7 * arm.reach
    probes = np.concatenate([(z + step * normal).ravel(), (z - step * normal).ravel()])
    inside = member(np.stack([probes.real, probes.imag], axis=1)).reshape(2, *z.shape)
    active = inside[0] != inside[1]
    # Pad by one sample each way: a stretch starts somewhere between its first active sample
    # and the one before.
    padded = active.copy()
    padded[:, 1:] |= active[:, :-1]
    padded[:, :-1] |= active[:, 1:]
    out = []
    for corner, row, flags in zip(corners, t, padded, strict=True):
        edges = np.flatnonzero(np.diff(np.r_[0, flags.astype(int), 0]))
        for begin, end in zip(edges[::2], edges[1::2], strict=True):
            lo = row[max(begin - 1, 0)]
            hi = row[min(end, samples - 1)]
            out.append(dataclasses.replace(corner, lower=float(lo), upper=float(hi)))
    return out


def _boundary_from_candidates(
    arm: Arm, region: str, candidates, member, corners=(), *, prune=True
) -> Boundary:
    if corners and prune:
        try:
            return _boundary_from_candidates_once(
                arm, region, candidates, member, _active_corners(arm, list(corners), member)
            )
        except BoundaryError:
            pass
    return _boundary_from_candidates_once(arm, region, candidates, member, corners)


def _boundary_from_candidates_once(arm: Arm, region: str, candidates, member, corners) -> Boundary:
    circles = _group(arm, candidates)
    corners, circular = _distinct_corners(arm.links, list(corners), circles)
    if circular:
        circles = _group(arm, list(candidates) + circular)
    pieces = _pieces(arm.links, circles, corners)
    if not pieces:
        return Boundary(region, [], 0.0)
    left, right = _probes(arm, circles, pieces)
    probes = np.concatenate([left, right])
    inside = member(np.stack([probes.real, probes.imag], axis=1))
    n = len(pieces)
    in_left, in_right = inside[:n], inside[n:]
    starts, ends = _piece_ends(circles, pieces)
    # A boundary piece shorter than the join tolerance is a crossing or touching point computed
    # twice; kept, it would close on itself as a loop of its own.
    radius = np.append(circles.radius, 0.0)[np.where(pieces.circle, pieces.source, -1)]
    length = np.where(pieces.circle, radius * (pieces.end - pieces.start), np.abs(ends - starts))
    keep = np.flatnonzero((in_left != in_right) & (length >= _JOIN_TOL))
    if not len(keep):
        return Boundary(region, [], 0.0)  # an empty region (WF often is)
    keep = _without_duplicates(keep, in_left, starts, ends)
    kept = pieces.take(keep)
    loops, chords = _loops(arm, region, circles, kept, in_left[keep], starts[keep], ends[keep])
    area = float(sum(arc.area for loop in loops for arc in loop)) + chords
    return Boundary(region, loops, area)


_ARTIFICIAL = ("artificial lower", "artificial upper")
_PHYSICAL = ("physical lower", "physical upper")


def _region_setup(arm: Arm, limits: np.ndarray, region: str):
    physical = arm.physical.array
    if region == "W0":
        return limits, [_ARTIFICIAL] * 3, (lambda p: in_w0(arm, p, limits))
    if region == "W0max":
        return physical, [_PHYSICAL] * 3, (lambda p: in_w0(arm, p, physical))
    joint = int(region[1]) - 1
    box = physical.copy()
    box[joint] = limits[joint]
    kinds = [_PHYSICAL] * 3
    kinds[joint] = _ARTIFICIAL
    return box, kinds, (lambda p: in_wi(arm, p, limits, joint + 1))


def region_boundary(arm: Arm, limits, region: str, *, failures=None, parts=None) -> Boundary:
    """Exact boundary of one region for the given artificial limits.

    Parameters
    ----------
    arm : Arm
    limits : Limits or (3, 2) array
    region : {"W0", "W1", "W2", "W3", "WF", "W0max"}
        W0max is W0 with physical limits only (its area is A0max).
    failures : sequence of int, optional, keyword-only
        Failure index set for WF (1-based), default ``arm.failures``.
    parts : dict, optional, keyword-only
        Boundaries already found for W0 and the Wi, reused for WF.

    Returns
    -------
    Boundary

    Raises
    ------
    BoundaryError
        When the boundary pieces do not close into loops.
    """
    limits = limits_array(limits)
    if region not in REGIONS:
        from ftw._validation import FtwInputError

        raise FtwInputError("region", f"{region!r} is not one of {', '.join(REGIONS)}")
    if region != "WF":
        box, kinds, member = _region_setup(arm, limits, region)
        candidates = box_candidates(arm, box, kinds)
        corners = []
        if region == "W1":
            candidates += slice_corner_candidates(arm, box, kinds)
        elif region in ("W2", "W3"):
            corners = corner_candidates(arm, box, kinds, int(region[1]) - 1)
        return _boundary_from_candidates(arm, region, candidates, member, corners)
    failures = arm.failures if failures is None else tuple(failures)
    parts = dict(parts or {})
    names = ["W0"] + [f"W{j}" for j in failures]
    for name in names:
        if name not in parts:
            parts[name] = region_boundary(arm, limits, name)
    candidates, corners = [], []
    for name in names:
        for arc in parts[name].arcs:
            low, high = sorted((arc.start, arc.end))
            if arc.kind == "corner":
                corners.append(dataclasses.replace(arc.source, lower=low, upper=high))
            else:
                fixed = [arc.fixed.get(j, math.nan) for j in (1, 2, 3)]
                candidates.append(_Candidate(arc.joint - 1, tuple(fixed), arc.conditions, low, high))

    def member(points):
        # Each test only where the previous ones passed: WF = W0 ∩ (∩ Wi).
        inside = in_w0(arm, points, limits)
        for j in failures:
            rows = np.flatnonzero(inside)
            inside[rows] = in_wi(arm, points[rows], limits, j)
        return inside

    # The corner curves handed over are already cut to where they bound a Wi: no pruning.
    return _boundary_from_candidates(arm, "WF", candidates, member, corners, prune=False)
