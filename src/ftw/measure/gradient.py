"""Exact area gradients from the exact boundaries: dA/dp = ∮ (∂x/∂p · n) ds.

Every region is bounded by curves whose points are reached by known configurations q (Tables
II-III): a joint at a limit, a joint turning, joints on a singular line.  When a design parameter
p moves, each boundary point moves with ∂x/∂p, and the area changes by the flux of that motion
through the boundary (the tangential part only slides points along the curve; by the envelope
theorem, the joints that sit on a singular line contribute nothing to first order):

- an artificial limit p = a̲_j or ā_j moves the boundary points whose configuration holds joint j
  at that limit (condition ``q_j = a̲_j`` / ``q_j = ā_j``) by ∂x/∂q_j = J_j(q), the j-th column of
  the Jacobian (Eq. 2); every other curve, physical limits and corner curves included, does not
  depend on p (a corner curve of W_i is traced inside [a̲_i, ā_i]; only its ends move);
- a link length l_k moves every boundary point by ∂x/∂l_k = e^{i(θ1 + ... + θk)} on circular arcs;
  a corner curve is the crossing of two circles, |x - c_m|² = r_m² (m = 1, 2), whose centres and
  radii move with l_k, so x' solves (x - c_m)·x' = (x - c_m)·c_m' + r_m r_m'.

Along each curve the flux ∫ v·n ds is integrated by 32-point Gauss-Legendre quadrature in the
turning joint's angle (the integrand is a trigonometric polynomial of low degree on arcs); on
corner curves, whose ends can be square-root singular where the two circles become tangent, in
u with θ = start + (end - start)(1 - cos u)/2, as for their areas.  ``docs/exact-gradients.md``
derives each case.

Where the boundary changes structure at the design itself (an arc vanishes or appears, or WF
switches from one region's curve to another's), the area is not differentiable there;
:func:`area_gradients` then says so and gives both one-sided derivatives.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw._validation import check_arm
from ftw.boundary import Boundary, BoundaryError
from ftw.boundary._shared import _limit_name
from ftw.boundary.corners import (
    _ChainSlice,
    _columns,
    _corner_geometry,
    _corner_rule,
    _corner_velocity,
    _slice_coefficients,
    chain_slice_link_derivatives,
)
from ftw.kinematics import chain_columns
from ftw.membership import failure_set, limits_array
from ftw.robot import Arm, Limits

__all__ = ["Gradients", "area_gradients", "boundary_gradient"]

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(32)
STRUCTURE_STEP = 1e-7  # rad: designs this close on either side are compared for a structure change
REGION_AREAS = {"W0": "A0", "WF": "AF", "W0max": "A0max"}


def _area_key(region: str) -> str:
    return REGION_AREAS.get(region, "A" + region[1:])


def parameter_names(n: int, links: bool = False) -> list[str]:
    """``lower1 .. lowern, upper1 .. uppern`` (and ``link1 .. linkn``)."""
    names = [f"lower{j}" for j in range(1, n + 1)] + [f"upper{j}" for j in range(1, n + 1)]
    return names + ([f"link{j}" for j in range(1, n + 1)] if links else [])


def _arc_configurations(arc, n: int):
    """Quadrature nodes along an arc: the configurations (m, n) and the half-width of the range."""
    half = 0.5 * (arc.end - arc.start)
    angles = 0.5 * (arc.end + arc.start) + half * _NODES
    q = np.zeros((len(angles), n))
    for joint, value in arc.fixed.items():
        q[:, joint - 1] = value
    q[:, arc.joint - 1] = angles
    return q, half


def _arc_flux(arc, n: int, links: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """∫ ∂x/∂q_j · n ds for every joint j, and ∫ ∂x/∂l_k · n ds for every link k, along one arc."""
    q, half = _arc_configurations(arc, n)
    link_vectors, columns = chain_columns(arc.links, q)  # columns: J_j as complex numbers
    normal = -1j * columns[:, arc.joint - 1]  # dx/dφ turned -90°: outward, times ds/dφ
    joints = half * (_WEIGHTS @ (np.conj(columns) * normal[:, None]).real)
    if not links:
        return joints, None
    directions = link_vectors / np.asarray(arc.links, dtype=float)
    return joints, half * (_WEIGHTS @ (np.conj(directions) * normal[:, None]).real)


def _flipped_elbow_link_flux(arc, n: int) -> np.ndarray:
    """∫ ∂x/∂l_k · n ds along a W1 arc traced by a crossing of the two elbow branches.

    With joint 1 locked, the point is reached by (q2, q3) = (c, v) with q2 at its limit (free
    joint 3 slides it along that sheet) and by the flipped branch (c + 2 arg(l2 + l3 e^{iv}), -v),
    held by its q2 or its q3 (the other joint slides it).  The crossing moves by x' with
    x' = u_a + α J3(a) = u_b + β J_free(b), u = ∂x/∂l_k on each branch.
    """
    q, half = _arc_configurations(arc, n)
    lengths = np.asarray(arc.links, dtype=float)
    l2, l3 = lengths[1], lengths[2]
    flipped = q.copy()
    flipped[:, 1] = q[:, 1] + 2.0 * np.angle(l2 + l3 * np.exp(1j * q[:, 2]))
    flipped[:, 2] = -q[:, 2]
    held_joint = 2 if arc.conditions[1].rstrip().endswith("2") else 3
    free_b = 3 if held_joint == 2 else 2

    vectors_a, jac_a = chain_columns(lengths, q)
    vectors_b, jac_b = chain_columns(lengths, flipped)
    units_a, units_b = vectors_a / lengths, vectors_b / lengths
    tangent_a, tangent_b = jac_a[:, 2], jac_b[:, free_b - 1]
    normal = -1j * jac_a[:, arc.joint - 1]
    out = np.zeros(n)
    for k in range(n):
        rhs = units_b[:, k] - units_a[:, k]
        # α t_a - β t_b = rhs (complex = two real equations)
        det = (tangent_a * np.conj(-tangent_b)).imag
        alpha = (rhs * np.conj(-tangent_b)).imag / det
        velocity = units_a[:, k] + alpha * tangent_a
        out[k] = half * float(_WEIGHTS @ (np.conj(velocity) * normal).real)
    return out


def _meeting_branches_link_flux(arc, locked: int) -> np.ndarray:
    """∫ ∂x/∂l_k · n ds along a W2/W3 circle about the base where two limit circles coincide.

    With joint ``locked`` (2 or 3, 1-based) locked at θ*, the held joint's limit circles
    R_c(θ, l) and R_c'(θ, l) coincide; θ* moves with the links so that they stay equal:
    dθ*/dl = (∂R_c'/∂l - ∂R_c/∂l) / (∂R_c/∂θ - ∂R_c'/∂θ), and the circle's radius moves by
    dR = ∂R_c/∂l + ∂R_c/∂θ dθ*/dl.  On a circle about the base n ds = x dφ / |x|, so the flux is
    dR R (end - start).
    """
    l1, l2, l3 = (float(v) for v in arc.links)
    held = 2 if locked == 3 else 3
    theta, c = arc.fixed[locked], arc.fixed[held]

    def pieces(v):
        if locked == 3:  # z = l1 + (l2 + l3 e^{iθ}) e^{iv}
            z = l1 + (l2 + l3 * np.exp(1j * theta)) * np.exp(1j * v)
            dl = np.array([1.0, np.exp(1j * v), np.exp(1j * (v + theta))])
            dtheta = 1j * l3 * np.exp(1j * (v + theta))
        else:  # z = l1 + (l2 + l3 e^{iv}) e^{iθ}
            z = l1 + (l2 + l3 * np.exp(1j * v)) * np.exp(1j * theta)
            dl = np.array([1.0, np.exp(1j * theta), np.exp(1j * (v + theta))])
            dtheta = 1j * (l2 + l3 * np.exp(1j * v)) * np.exp(1j * theta)
        radius = abs(z)
        return radius, (np.conj(z) * dl).real / radius, float((np.conj(z) * dtheta).real) / radius

    if locked == 3:
        other = -c - 2.0 * np.angle(l2 + l3 * np.exp(1j * theta))
    else:
        other = 2.0 * np.angle(l1 + l2 * np.exp(1j * theta)) - c - 2.0 * theta
    radius, dr_l, dr_t = pieces(c)
    _, dr_l_other, dr_t_other = pieces(other)
    dtheta = (dr_l_other - dr_l) / (dr_t - dr_t_other)
    return (dr_l + dr_t * dtheta) * radius * (arc.end - arc.start)


def _corner_link_flux(arc, n: int) -> np.ndarray:
    """∫ ∂x/∂l_k · n ds along a corner curve (crossing of two circles that move with the links).

    Where the two circles become tangent at or just beyond an end of the curve, x' and dx/dθ
    grow like (θ_end - θ)^(-1/2); the quadrature is the area's
    (:func:`ftw.boundary.corners._corner_rule`), which follows that behaviour.
    """
    corner = arc.source
    coefficients = np.asarray(corner.coefficients, dtype=complex)[None, :]
    sign = np.array([corner.sign])
    nodes, weights = _corner_rule(coefficients, [arc.start], [arc.end])
    theta, weights = nodes.reshape(-1), weights.reshape(-1)
    x = _corner_geometry(coefficients, sign, theta[None, :])[0].reshape(-1)
    tangent = _corner_velocity(coefficients, sign, theta[None, :])[1].reshape(-1)
    normal = -1j * tangent
    w = np.exp(1j * theta)
    a1, b1, c1, d1, e1, a2, b2, c2, d2, e2 = (v.reshape(-1)[0] for v in _columns(coefficients))
    if isinstance(corner.first, _ChainSlice):  # n joints: the strata's circles
        links = np.asarray(arc.links, dtype=float)
        table = np.concatenate(
            [
                chain_slice_link_derivatives(links, corner.locked, side)
                for side in (corner.first, corner.second)
            ],
            axis=1,
        )
    else:
        table = np.array(
            [
                _slice_coefficients(unit, corner.locked, corner.first)
                + _slice_coefficients(unit, corner.locked, corner.second)
                for unit in np.eye(n)
            ],
            dtype=complex,
        )
    out = np.zeros(n)
    for k in range(n):
        da1, db1, dc1, dd1, de1, da2, db2, dc2, dd2, de2 = (complex(v) for v in table[k])
        rows, rhs = [], []
        for a, b, c, d, e, da, db, dc, dd, de in (
            (a1, b1, c1, d1, e1, da1, db1, dc1, dd1, de1),
            (a2, b2, c2, d2, e2, da2, db2, dc2, dd2, de2),
        ):
            centre, centre_dot = a + b * w, da + db * w
            radius_vector, radius_dot = c + d * w, dc + dd * w
            offset = x - centre
            rows.append(offset)
            # (x - c)·x' = (x - c)·c' + r r', r = |C + D w| + E (E = 0 for 3R):
            # r r' = (|u| + E)(Re(conj(u) u')/|u| + E'), u = C + D w
            size = np.abs(radius_vector)
            along = (np.conj(radius_vector) * radius_dot).real
            with np.errstate(divide="ignore", invalid="ignore"):
                slope = np.where(size > 0, along / np.where(size > 0, size, 1.0), 0.0)
            rr = (size + e.real) * (slope + de.real) if (e != 0 or de != 0) else along
            rhs.append((np.conj(offset) * centre_dot).real + rr)
        # Solve [Re o1, Im o1; Re o2, Im o2] x' = rhs for each node.
        m11, m12, m21, m22 = rows[0].real, rows[0].imag, rows[1].real, rows[1].imag
        det = m11 * m22 - m12 * m21
        vx = (rhs[0] * m22 - m12 * rhs[1]) / det
        vy = (m11 * rhs[1] - m21 * rhs[0]) / det
        velocity = vx + 1j * vy
        out[k] = float(weights @ (np.conj(velocity) * normal).real.ravel())
    return out


def _notch_lock_derivative(arc, notch) -> np.ndarray:
    """dθ0/dl_k of a notch circle's lock θ0, where its stratum's radius equals another's (n joints).

    g(θ, l) = R1² - R2² = 0 at θ0 with R = |C + D w| + E (:func:`ftw.boundary.corners.chain_flip_candidates`),
    so dθ0/dl_k = -(∂g/∂l_k)/(∂g/∂θ), each term in closed form from the strata's coefficients.
    """
    locked, one, other = notch
    theta = arc.fixed[locked + 1]
    w = np.exp(1j * theta)
    links = np.asarray(arc.links, dtype=float)
    d_theta, d_links = 0.0, np.zeros(len(links))
    for stratum, sign in ((one, 1.0), (other, -1.0)):
        _, _, c, d, e = (complex(v) for v in stratum.coefficients)
        u = c + d * w
        size = abs(u)
        radius = size + e.real
        derivatives = chain_slice_link_derivatives(links, locked, stratum)
        du = derivatives[:, 2] + derivatives[:, 3] * w
        if size > 0:
            d_theta += sign * 2 * radius * (np.conj(u) * 1j * d * w).real / size
            d_links += sign * 2 * radius * ((np.conj(u) * du).real / size + derivatives[:, 4].real)
        else:
            d_links += sign * 2 * radius * derivatives[:, 4].real
    if d_theta == 0:
        return np.zeros(len(links))
    return -d_links / d_theta


def boundary_gradient(boundary: Boundary, n: int, *, links: bool = False) -> dict[str, float]:
    """dA/dp of one region (m² per radian, per metre for links) from its exact boundary."""
    if links and any(arc.frame != (0.0, 0j) for arc in boundary.arcs):
        from ftw._validation import FtwInputError

        raise FtwInputError(
            "links",
            "link derivatives of a boundary computed with frozen joints folded into the links "
            "are not implemented",
        )
    grad = dict.fromkeys(parameter_names(n, links), 0.0)
    limit_keys = {}
    for j in range(n):
        limit_keys[_limit_name("artificial lower", j)] = (f"lower{j + 1}", j)
        limit_keys[_limit_name("artificial upper", j)] = (f"upper{j + 1}", j)
    for arc in boundary.arcs:
        if arc.kind == "corner":
            if links:
                for k, value in enumerate(_corner_link_flux(arc, n)):
                    grad[f"link{k + 1}"] += value
            continue
        held = [limit_keys[c] for c in arc.conditions if c in limit_keys]
        if not held and not links:
            continue
        joints, link_flux = _arc_flux(arc, n, links)
        for key, j in held:
            grad[key] += float(joints[j])
        if links:
            meeting = [c for c in arc.conditions if c.startswith("other elbow branch")]
            if meeting and "locked)" in meeting[0]:
                link_flux = _meeting_branches_link_flux(arc, int(meeting[0].split("(joint ")[1][0]))
            elif meeting:
                link_flux = _flipped_elbow_link_flux(arc, n)
            notch = getattr(arc.source, "notch", None)
            if notch is not None:  # n joints: the lock θ0 of a notch circle moves with the links
                link_flux = link_flux + joints[notch[0]] * _notch_lock_derivative(arc, notch)
            for k in range(n):
                grad[f"link{k + 1}"] += float(link_flux[k])
    return grad


@dataclasses.dataclass(frozen=True)
class Gradients:
    """Exact derivatives of A0, AF, A1 ... An (and A0max with links) at one design.

    Attributes
    ----------
    values : dict
        ``{"A0": {"lower1": ..., "upper1": ..., ...}, "AF": {...}, ...}``: m² per radian of each
        artificial limit, m² per metre of each link (with ``links=True``).
    one_sided : dict
        Where the boundary changes structure at the design: ``{parameter: {"left": {area: ...},
        "right": {area: ...}}}``, each side's derivative; ``values`` then holds their mean.
    """

    values: dict
    one_sided: dict

    def per_degree(self) -> dict:
        """The same, m² per degree for limits (m² per metre for links): what the CLI prints."""
        scale = math.pi / 180.0

        def convert(table):
            return {k: v * scale if not k.startswith("link") else v for k, v in table.items()}

        return {
            "gradient": {area: convert(t) for area, t in self.values.items()},
            "one_sided": {
                p: {side: {a: convert({p: v})[p] for a, v in sides[side].items()} for side in sides}
                for p, sides in self.one_sided.items()
            },
        }


def _all_gradients(arm, limits, failures, links, *, a0max: bool = True):
    from ftw.measure.exact import exact_boundaries

    parts = exact_boundaries(arm, limits, failures=failures)
    order = ["W0", "WF", *[f"W{j}" for j in range(1, arm.n + 1)]]
    out = {_area_key(region): boundary_gradient(parts[region], arm.n, links=links) for region in order}
    if links and a0max:
        from ftw.boundary import region_boundary

        parts = dict(parts)
        parts["W0max"] = region_boundary(arm, arm.physical, "W0max")
        out["A0max"] = boundary_gradient(parts["W0max"], arm.n, links=True)
    return out, parts


def _signatures(parts) -> dict:
    return {region: b.signature for region, b in parts.items()}


def _moved(arm, limits, key, step):
    """The arm and limits with parameter ``key`` moved by ``step`` (rad or m), or None if not allowed."""
    values = limits.copy()
    if key.startswith("link"):
        k = int(key[4:]) - 1
        lengths = np.array(arm.links, dtype=float)
        lengths[k] += step
        moved_arm = Arm(arm.name, lengths, arm.lower, arm.upper, arm.nominal, arm.failures, arm.tolerate)
        return moved_arm, values
    j = int(key[5:]) - 1
    side = 0 if key.startswith("lower") else 1
    values[j, side] += step
    if values[j, 0] > values[j, 1] or values[j, 0] < arm.lower[j] or values[j, 1] > arm.upper[j]:
        return None
    return arm, values


def check_gradient_arm(arm: Arm, links: bool) -> None:
    """Refuse what the boundary-velocity terms do not cover: K >= 2 locks at once.

    For limits every term is an arc's ∫ ∂x/∂q_j · n ds (a collinear joint adds nothing: its column
    is parallel to the turning joint's), for any n; corner curves and the notch circles do not
    move with the artificial limits.  With links they do: the corner curves by the motion of
    their two circles, a notch circle also by that of its lock θ0 (:func:`_notch_lock_derivative`).
    """
    from ftw._validation import FtwInputError

    arm.check_tolerate()
    if arm.tolerate > 1:  # the arm's own tolerance (a robot file's tolerate key): name the robot
        raise FtwInputError(
            "robot",
            f"tolerates {arm.tolerate} joints locking at once, whose exact gradients are not implemented "
            "(allowed: tolerate = 1; NSGA-II on grid areas takes it: --algorithm nsga2 --method grid)",
        )
    if links and arm.frozen:
        # Its boundaries are the shorter arm's (ftw.robot.fold_frozen), whose merged links move
        # otherwise (an arm that does not fold has been refused above or when it was made).
        raise FtwInputError(
            "robot",
            f"joint {arm.frozen[0] + 1} has a physical range of zero width (a rigid part of a link): "
            "link-length derivatives and link co-design of such an arm are not implemented "
            "(allowed: derivatives by the artificial limits; or give the arm with those links merged)",
        )


def area_gradients(arm: Arm, limits, *, failures=None, links: bool = False, check_structure: bool = True):
    """Exact gradients of every area with respect to the artificial limits (and link lengths).

    Parameters
    ----------
    arm : Arm
    limits : Limits or (n, 2) array
    failures : sequence of int, optional
    links : bool
        Also differentiate with respect to l1 ... ln (A0max too).
    check_structure : bool
        Compare the boundaries just left and right of the design in each parameter (2 more exact
        evaluations per parameter); where they differ, report both one-sided derivatives (a
        side whose design does not resolve is left out).  An optimiser that copes with jumps
        itself turns this off.

    Returns
    -------
    Gradients
        NaN for the limits of a joint whose physical range has zero width (they cannot move).

    Examples
    --------
    >>> import ftw
    >>> arm = ftw.preset("pa10")
    >>> g = area_gradients(arm, ftw.symmetric_limits(arm, [24.4, 45.1, 40.9]), check_structure=False)
    >>> round(g.values["A0"]["upper1"], 6)  # m² per radian of ā1
    0.620903
    """
    check_arm(arm)
    check_gradient_arm(arm, links)
    if isinstance(limits, Limits):
        limits = limits_array(limits, arm)
    limits = np.array(limits_array(limits, arm), dtype=float)
    failures = failure_set(arm, failures)
    values, parts = _all_gradients(arm, limits, failures, links)
    one_sided = {}
    if check_structure:
        here = _signatures(parts)
        from ftw.measure.exact import exact_boundaries

        for key in parameter_names(arm.n, links):
            sides = {}
            for side, step in (("left", -STRUCTURE_STEP), ("right", STRUCTURE_STEP)):
                moved = _moved(arm, limits, key, step)
                if moved is None:
                    continue
                moved_arm, moved_limits = moved
                try:
                    moved_parts = exact_boundaries(moved_arm, moved_limits, failures=failures)
                except BoundaryError:  # a neighbour 1e-7 rad away that does not resolve: no side
                    continue
                if _signatures(moved_parts) != here:
                    grads, _ = _all_gradients(moved_arm, moved_limits, failures, links)
                    sides[side] = {area: table[key] for area, table in grads.items()}
            if sides:
                for side in ("left", "right"):
                    sides.setdefault(side, {area: table[key] for area, table in values.items()})
                one_sided[key] = sides
                for area in values:
                    values[area][key] = 0.5 * (sides["left"][area] + sides["right"][area])
    for j in arm.frozen:  # a limit that cannot move: no derivative
        for table in values.values():
            table[f"lower{j + 1}"] = table[f"upper{j + 1}"] = math.nan
    return Gradients(values, one_sided)
