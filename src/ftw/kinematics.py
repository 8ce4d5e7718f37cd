"""Kinematics of the planar 3R arm: Eqs. (1)-(3), and the arm left after a locked joint.

Points in the plane are handled as complex numbers inside (x + iy), which keeps the
two-link sub-problems short; the public functions take and return real arrays.
"""

from __future__ import annotations

import itertools

import numpy as np

from ftw.robot import Arm

__all__ = [
    "forward",
    "jacobian",
    "null_vector",
    "locked_joint_solutions",
    "locked_joint_singular_angles",
    "wrap_angle",
    "chain_strata",
    "chain_breakpoints",
    "held_chain",
    "two_link_chain_angles",
]


# A two-link sub-problem is solvable when |cos| <= 1; rounding can push an exactly singular
# configuration (a straight elbow) a hair past 1, so accept that hair.
_REACH = 1.0 + 1e-12


def wrap_angle(angle, lower):
    """Map ``angle`` into the turn [lower, lower + 2π)."""
    return lower + np.mod(np.asarray(angle) - lower, 2.0 * np.pi)


def _as_complex(points) -> np.ndarray:
    points = np.asarray(points, dtype=float)
    return points[..., 0] + 1j * points[..., 1]


def _configurations(arm, q) -> np.ndarray:
    """``q`` as a float array of shape (..., n) for ``arm``, refused with a message otherwise."""
    from ftw._validation import FtwInputError, check_arm, check_finite_array

    check_arm(arm)
    q = check_finite_array(q, "q")
    if q.ndim == 0 or q.shape[-1] != arm.n:
        raise FtwInputError(
            "q", f"expected {arm.n} joint angles (radians) per configuration, got shape {q.shape}"
        )
    return q


def _link_vectors(links, q):
    """Each link as a complex number, l_i exp(i (q_1 + ... + q_i)), shape (..., n)."""
    return np.asarray(links, dtype=float) * np.exp(1j * np.cumsum(np.asarray(q, dtype=float), axis=-1))


def chain_columns(links, q) -> tuple[np.ndarray, np.ndarray]:
    """Link vectors and Jacobian columns of a chain, as complex numbers, shape (..., n) each.

    Column j is i × (end − position of joint j): each joint swings everything beyond it.
    """
    vectors = _link_vectors(links, q)
    return vectors, 1j * np.flip(np.cumsum(np.flip(vectors, axis=-1), axis=-1), axis=-1)


def _forward_complex(links, q):
    return _link_vectors(links, q).sum(axis=-1)


def forward(arm: Arm, q) -> np.ndarray:
    """End-effector position f(θ), paper Eq. (1).

    Parameters
    ----------
    arm : Arm
    q : (..., n) array
        Joint angles in radians, one per joint of ``arm``.

    Returns
    -------
    (..., 2) array
        Positions in metres.

    Examples
    --------
    >>> from ftw.robot import preset
    >>> forward(preset("pa10"), np.radians([0, 90, 90])).round(3).tolist()
    [0.0, 0.5]
    """
    z = _forward_complex(arm.links, _configurations(arm, q))
    return np.stack([z.real, z.imag], axis=-1) + 0.0


def jacobian(arm: Arm, q) -> np.ndarray:
    """Manipulator Jacobian J of paper Eq. (2).

    Parameters
    ----------
    q : (..., n) array

    Returns
    -------
    (..., 2, n) array
        ∂f/∂q_j in column j.
    """
    _, columns = chain_columns(arm.links, _configurations(arm, q))
    return np.stack([columns.real, columns.imag], axis=-2)


def null_vector(arm: Arm, q) -> np.ndarray:
    """Canonical null vector n_J of the Jacobian, paper Eq. (3).

    Its i-th entry vanishes exactly where the arm left after locking joint i is singular.
    Only a 3R arm has one: the null space of an n-joint arm's Jacobian has n - 2 dimensions.

    Parameters
    ----------
    q : (..., 3) array

    Returns
    -------
    (..., 3) array
    """
    from ftw._validation import FtwInputError, check_arm

    if check_arm(arm).n != 3:
        raise FtwInputError(
            "arm", f"the canonical null vector (Eq. 3) is defined for 3-joint arms; this arm has {arm.n}"
        )
    q = _configurations(arm, q)
    l1, l2, l3 = arm.links
    s2, s3, s23 = np.sin(q[..., 1]), np.sin(q[..., 2]), np.sin(q[..., 1] + q[..., 2])
    return np.stack([l2 * l3 * s3, -l2 * l3 * s3 - l1 * l3 * s23, l1 * l2 * s2 + l1 * l3 * s23], axis=-1)


def _locked_solutions_complex(links, z, joint, theta):
    """Both solutions of the two-link problem left when ``joint`` (0-based) is held at theta.

    Returns q of shape (..., 2, 3) (branch σ = +1, -1 on axis -2) and the (...,) cosine of
    the sub-problem's elbow angle; the solutions are real where |cosine| <= 1.
    """
    theta = np.asarray(theta, dtype=float)
    angles, cosine = _locked_branch_angles(links, z, joint, theta)
    shape = np.broadcast_shapes(np.shape(z), theta.shape)
    q = np.empty(shape + (2, 3))
    for branch in (0, 1):
        q[..., branch, joint] = theta
        for other, pair in angles.items():
            q[..., branch, other] = pair[branch]
    return q, np.broadcast_to(cosine, shape)


def _locked_joint_angles(links, z, joint, values, target, base=None):
    """Angles of joint ``target`` with ``joint`` held at each of ``values``: (N, 2 len(values)).

    What the breakpoints of a projection need, for N points ``z`` and a few locked values at once
    (both branches of each, in no particular order), with arg(z) (``base``) shared between calls;
    NaN where a point is out of reach.
    """
    theta = np.atleast_1d(np.asarray(values, dtype=float))[None, :]
    base = None if base is None else base[:, None]
    angles, cosine = _locked_branch_angles(links, z[:, None], joint, theta, base)
    reach = np.abs(cosine) <= _REACH
    return np.concatenate([np.where(reach, a, np.nan) for a in angles[target]], axis=1)


def _locked_branch_angles(links, z, joint, theta, base=None):
    """The two healthy joints' angles on both branches, with ``joint`` held at (array) theta.

    Returns ``{j: (branch +1, branch -1)}`` for the two joints j other than ``joint`` (arrays
    of the broadcast shape) and the cosine of the sub-problem's elbow angle (real solutions
    where |cosine| <= 1), in real arithmetic: every membership test runs this on many points.
    A two-link arm (a, b) reaching p with elbow angle ±γ has its first link at
    arg(p) ∓ atan2(b sin γ, a + b cos γ), one arctangent for both branches.
    """
    l1, l2, l3 = (float(v) for v in links)
    theta = np.asarray(theta, dtype=float)
    cos, sin = np.cos(theta), np.sin(theta)
    x, y = z.real, z.imag
    if joint == 0:
        # The point seen from joint 2 in link 1's frame: a two-link (l2, l3) problem.
        px, py = x * cos + y * sin - l1, y * cos - x * sin
        cosine = (px * px + py * py - l2 * l2 - l3 * l3) / (2 * l2 * l3)
        clipped = np.clip(cosine, -1, 1)
        elbow = np.arccos(clipped)
        shoulder = np.arctan2(l3 * np.sqrt(1 - clipped * clipped), l2 + l3 * clipped)
        turn = np.arctan2(py, px)
        return {1: (turn - shoulder, turn + shoulder), 2: (elbow, -elbow)}, cosine
    if base is None:
        base = np.arctan2(y, x)
    if joint == 2:  # links 2-3 rigid: a two-link arm (l1, |c|), c = l2 + l3 e^{iθ}
        cx, cy = l2 + l3 * cos, l3 * sin
    else:  # joint 3 at c = l1 + l2 e^{iθ} in link 1's frame: a two-link arm (|c|, l3)
        cx, cy = l1 + l2 * cos, l2 * sin
    length = np.sqrt(cx * cx + cy * cy)
    offset = np.arctan2(cy, cx)
    first, second = (l1, length) if joint == 2 else (length, l3)
    cosine = (x * x + y * y - first * first - second * second) / (2 * first * second)
    clipped = np.clip(cosine, -1, 1)
    elbow = np.arccos(clipped)
    shoulder = np.arctan2(second * np.sqrt(1 - clipped * clipped), first + second * clipped)
    if joint == 2:
        return {0: (base - shoulder, base + shoulder), 1: (elbow - offset, -elbow - offset)}, cosine
    turn, shift = base - offset, offset - theta
    return {0: (turn - shoulder, turn + shoulder), 2: (elbow + shift, -elbow + shift)}, cosine


def locked_joint_solutions(arm: Arm, points, joint: int, theta):
    """Configurations reaching ``points`` with ``joint`` locked at ``theta``.

    This is f restricted to the reduced configuration space ^iC(θ_i) of paper Eq. (5), solved
    in closed form: the arm left after the lock is a two-link arm with two solutions.

    Parameters
    ----------
    points : (..., 2) array
    joint : int
        0-based locked joint.
    theta : array broadcastable with ``points[..., 0]``
        Locked angle(s), radians.

    Returns
    -------
    q : (..., 2, 3) array
        The two solutions (elbow branch on axis -2); angles are not wrapped.
    valid : (..., 2) bool array
        Whether each solution exists.
    """
    q, cosine = _locked_solutions_complex(arm.links, _as_complex(points), joint, theta)
    valid = np.abs(cosine) <= _REACH
    return q, np.broadcast_to(valid[..., None], q.shape[:-1])


def _singular_angles_complex(links, z, joint):
    l1, l2, l3 = links
    r = np.abs(z)
    if joint == 0:
        # |z - l1 e^{iθ}| = l2 ± l3  <=>  cos(θ - φ) = (r² + l1² - ρ²) / (2 l1 r)
        radii = np.array([l2 + l3, abs(l2 - l3)])
        with np.errstate(divide="ignore", invalid="ignore"):
            cosine = (r[..., None] ** 2 + l1 * l1 - radii**2) / (2 * l1 * r[..., None])
        base = np.angle(z)[..., None]
    elif joint == 2:
        # |l2 + l3 e^{iθ}| = r ± l1
        radii = np.stack([r + l1, np.abs(r - l1)], axis=-1)
        cosine = (radii**2 - l2 * l2 - l3 * l3) / (2 * l2 * l3)
        base = np.zeros_like(r)[..., None]
    else:
        # |l1 + l2 e^{iθ}| = r ± l3
        radii = np.stack([r + l3, np.abs(r - l3)], axis=-1)
        cosine = (radii**2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        base = np.zeros_like(r)[..., None]
    ok = np.abs(cosine) <= _REACH
    angle = np.arccos(np.clip(cosine, -1, 1))
    angles = np.concatenate([base + angle, base - angle], axis=-1)
    return np.where(np.concatenate([ok, ok], axis=-1), angles, np.nan)


def locked_joint_singular_angles(arm: Arm, points, joint: int) -> np.ndarray:
    """Locked angles at which the arm left after locking ``joint`` is singular (n_Ji = 0).

    These are the ends of the intervals of θ_i over which ``points`` stay reachable.

    Parameters
    ----------
    points : (..., 2) array
    joint : int
        0-based.

    Returns
    -------
    (..., 4) array
        Angles in radians, NaN where there is none.
    """
    return _singular_angles_complex(arm.links, _as_complex(points), joint)


# --- Chains of any length -----------------------------------------------------------------
#
# A chain is given by complex link vectors L_0 ... L_{m-1} (one row per point, shape (N, m)):
# f(q) = Σ_t L_t e^{i(q_0 + ... + q_t)}.  Real link lengths are the arm itself; holding a joint
# merges two links into one complex link, which keeps the sub-problems in this same form.


def _chain_sum(links, held: dict, start: int, stop: int):
    """Σ_{t=start}^{stop-1} L_t e^{i(q_{start+1} + ... + q_t)} and that angle sum, in joint start's frame."""
    vector = np.zeros(links.shape[0], dtype=complex)
    angle = 0.0
    for t in range(start, stop):
        if t > start:
            angle = angle + held[t]
        vector = vector + links[:, t] * np.exp(1j * angle)
    return vector, angle


def strata_faces(box, joints):
    """The faces of a box of joint values on which critical strata lie, one set of free joints at a time.

    Yields ``(free, faces)``: the free joints (every one of ``joints`` with a full turn of range
    among them), and an iterator over the faces, each a dict holding every other joint of
    ``joints`` at one end of its range.  Shared by :func:`chain_strata` and the membership test's
    strata configurations, so that both enumerate the same strata.
    """
    joints = list(joints)
    unlimited = [k for k in joints if box[k, 1] - box[k, 0] >= 2 * np.pi]
    for size in range(1, len(joints) + 1):
        for free in itertools.combinations(joints, size):
            if any(k not in free for k in unlimited):
                continue
            fixed = [k for k in joints if k not in free]
            yield (
                free,
                (dict(zip(fixed, v, strict=True)) for v in itertools.product(*[box[k] for k in fixed])),
            )


def chain_strata(links, box, joint: int):
    """Critical strata of a chain with ``joint`` held, as the closed forms of their θ_joint.

    The reachable set of the chain with joint j held at θ is bounded by arcs on which a set F of
    the other joints is free with the end effector and every free joint on one line (a singular
    sub-chain), and the remaining joints sit at limits (paper Sec. IV, generalised).  A point x
    enters or leaves that set only at θ where it lies on such an arc: a two-link problem in
    (θ, q_{min F}), solved in closed form.  Each stratum is returned as ``(kind, ...)`` arrays
    that :func:`chain_breakpoints` turns into angles.  Joints with a full turn of range are
    always free.  Extra strata only add breakpoints, so limits are not checked here.
    """
    count, m = links.shape
    out = []
    for free, faces in strata_faces(box, [k for k in range(m) if k != joint]):
        size, ends = len(free), [*free, m]
        for held in faces:
            first = free[0]
            if joint < first:
                # Case A: the first free joint moves on a circle about joint `joint`.
                base, angle = _chain_sum(links, held, 0, joint)
                if joint > 0:
                    angle = angle + held[0]
                    base = base * np.exp(1j * held[0])
                arm, _ = _chain_sum(links, held, joint, first)
                segments = [np.abs(_chain_sum(links, held, ends[a], ends[a + 1])[0]) for a in range(size)]
                for signs in itertools.product((1.0, -1.0), repeat=size - 1):
                    radius = np.abs(
                        segments[0] + sum(s * r for s, r in zip(signs, segments[1:], strict=True))
                    )
                    out.append(("circle", base, angle, arm, radius))
            else:
                # Case B: the held joint is inside one straight segment, whose length it sets.
                base, _ = _chain_sum(links, held, 0, first)
                if first > 0:
                    base = base * np.exp(1j * held[0])
                a = max(k for k in range(size) if free[k] < joint)
                segments = [
                    np.abs(_chain_sum(links, held, ends[b], ends[b + 1])[0]) for b in range(size) if b != a
                ]
                near, turn = _chain_sum(links, held, free[a], joint)
                far, _ = _chain_sum(links, held, joint, ends[a + 1])
                far = far * np.exp(1j * turn)
                for signs in itertools.product((1.0, -1.0), repeat=size - 1):
                    rest = sum((s * r for s, r in zip(signs, segments, strict=True)), np.zeros(count))
                    out.append(("segment", base, near, far, rest))
    return out


def chain_breakpoints(strata, target) -> np.ndarray:
    """(N, K) angles of the held joint at which ``target`` lies on a stratum (NaN where none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _chain_breakpoints(strata, target)


def _chain_breakpoints(strata, target):
    out = []
    for kind, base, *rest in strata:
        if kind == "circle":
            angle, arm, radius = rest
            d = target - base
            cosine = (np.abs(d) ** 2 + np.abs(arm) ** 2 - radius**2) / (2 * np.abs(d) * np.abs(arm))
            centre = np.angle(d) - angle - np.angle(arm)
        else:
            near, far, others = rest
            length = np.abs(target - base) + others
            product = near * np.conj(far)
            cosine = (length**2 - np.abs(near) ** 2 - np.abs(far) ** 2) / (2 * np.abs(product))
            centre = np.angle(product)
        # A tangency (|cos| = 1 up to rounding) is a breakpoint too: dropped, a point at the edge
        # of a stratum (e.g. at full reach) would make one piece of an isolated feasible angle.
        spread = np.arccos(np.where(np.abs(cosine) <= _REACH, np.clip(cosine, -1.0, 1.0), np.nan))
        out += [centre + spread, centre - spread]
    if not out:  # a chain of the held joint alone has no strata
        return np.empty((np.shape(target)[0], 0))
    return np.stack(out, axis=1)


def held_chain(links, target, joint: int, theta):
    """The chain left when ``joint`` is held at ``theta`` (one angle per row): (links, target)."""
    turn = np.exp(1j * np.asarray(theta, dtype=float))
    if joint == 0:
        return links[:, 1:] * turn[:, None], target - links[:, 0] * turn
    merged = links.copy()
    merged[:, joint - 1] = links[:, joint - 1] + links[:, joint] * turn
    merged[:, joint + 1 :] = links[:, joint + 1 :] * turn[:, None]
    return np.delete(merged, joint, axis=1), target


def two_link_chain_angles(first, second, target):
    """Both solutions (q_a, q_b) of target = e^{iq_a}(first + second e^{iq_b}); NaN where unreachable.

    Returns two (q_a, q_b) pairs of arrays.
    """
    product = first * np.conj(second)
    with np.errstate(divide="ignore", invalid="ignore"):
        cosine = (np.abs(target) ** 2 - np.abs(first) ** 2 - np.abs(second) ** 2) / (2 * np.abs(product))
    spread = np.arccos(np.where(np.abs(cosine) <= _REACH, np.clip(cosine, -1.0, 1.0), np.nan))
    out = []
    for sign in (1.0, -1.0):
        qb = np.angle(product) - sign * spread
        qa = np.angle(target) - np.angle(first + second * np.exp(1j * qb))
        out.append((qa, qb))
    return out
