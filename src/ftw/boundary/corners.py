"""Corner curves of W2 and W3: the non-circular boundary curves the paper's tables do not have.

With joint 2 or 3 locked at θ, the two-link arm left changes shape with θ, and a corner of its
workspace (one elbow branch's limit arc crossing the other branch's) moves along a curve that is
not a circle.  Each is held as two circles with centre A + B e^{iθ} and radius |C + D e^{iθ}|, so
that many are evaluated at once and differentiated in closed form.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw.boundary._shared import _limit_name
from ftw.robot import TWO_PI, Arm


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


def _columns(coefficients):
    """The eight coefficient columns of a (..., 8) array (indexing: np.moveaxis costs 25 µs)."""
    coefficients = np.asarray(coefficients)
    return [coefficients[..., k] for k in range(8)]


def _corner_geometry(coefficients, sign, theta):
    """Points of corner curves at locked angles ``theta`` and the discriminant h² (m²) there.

    ``coefficients`` (..., 8) and ``sign`` (...) broadcast with ``theta``; the point is the
    crossing of the two slice circles on the side ``sign``, real where h² >= 0.
    """
    w = np.exp(1j * np.asarray(theta, dtype=float))
    a1, b1, c1, d1, a2, b2, c2, d2 = _columns(coefficients)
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
    a1, b1, c1, d1, a2, b2, c2, d2 = _columns(coefficients)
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
