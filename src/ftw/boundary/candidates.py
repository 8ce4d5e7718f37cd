"""Candidate circular arcs from the critical strata of a box of joint values (paper Sec. IV).

Every boundary curve of W0, W1 and WF, and most of W2 and W3, is a circular arc on which two
joints are fixed and the third varies: about the base when joint 1 varies, about joint 2 when joint
2 varies, about joint 3 when joint 3 varies.  The fixed values come from the conditions of the
paper's Tables II-III: an artificial limit (a_i, ā_i), a physical limit (b_i, b̄_i), or a
singularity of the arm left after a locked failure (n_Ji = 0, Eq. 3).
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from ftw.boundary._shared import _angle_in, _limit_name
from ftw.robot import TWO_PI, Arm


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
    # A notch circle of an n-joint arm (chain_flip_candidates): (locked joint, the stratum whose
    # circle it is, the stratum of equal radius at the lock), for the lock's link derivative.
    notch: tuple | None = dataclasses.field(default=None, compare=False, repr=False)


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


def slice_flip_candidates(arm: Arm, box, kinds, locked: int) -> list[_Candidate]:
    """Circles about the base where the two elbow branches of a locked joint 2 or 3 meet limits.

    With joint 3 locked at θ (W3), the joint-2 limit arcs q2 = c and q2 = c' are circles about
    the base of radii |l1 + w e^{ic}| and |l1 + w e^{ic'}|, w = l2 + l3 e^{iθ}.  They coincide
    where arg w = -(c + c')/2 (mod π); at that lock one branch of the slice reaches the circle
    at q2 = c and the other at q2 = c', so a gap in the feasible locks is born there and W3 has
    a notch bounded by that circle.  With joint 2 locked at θ (W2) the joint-3 limit arcs
    |l1 + (l2 + l3 e^{iv}) e^{iθ}| coincide where Re(l3 (e^{ic} - e^{ic'}) e^{iθ}) =
    (|l2 + l3 e^{ic'}|² - |l2 + l3 e^{ic}|²) / (2 l1).  (W1's counterpart is
    :func:`slice_corner_candidates`.)
    """
    box = np.asarray(box, dtype=float)
    l1, l2, l3 = (float(v) for v in arm.links)
    held = 1 if locked == 2 else 2  # the joint whose two limits meet
    if box[held, 1] - box[held, 0] >= TWO_PI - 1e-12:
        return []
    ends = [(float(box[held, k]), _limit_name(kinds[held][k], held)) for k in range(2)]
    out = []
    for c, name in ends:
        for c_other, name_other in ends:
            if c_other == c:
                continue
            if locked == 2:
                locks = []
                for gamma in (-(c + c_other) / 2, -(c + c_other) / 2 + math.pi):
                    ratio = l2 * math.sin(gamma) / l3
                    if abs(ratio) <= 1:
                        locks += [gamma + math.asin(ratio), gamma + math.pi - math.asin(ratio)]
            else:
                a, b = (
                    l2 + l3 * complex(math.cos(c), math.sin(c)),
                    l2 + l3 * complex(math.cos(c_other), math.sin(c_other)),
                )
                d = a - b
                k = (abs(b) ** 2 - abs(a) ** 2) / (2 * l1)
                locks = []
                if abs(d) > 1e-15 and abs(k / abs(d)) <= 1:
                    base, spread = -math.atan2(d.imag, d.real), math.acos(k / abs(d))
                    locks = [base + spread, base - spread]
            for theta in locks:
                fixed = [math.nan, 0.0, 0.0]
                fixed[held], fixed[locked] = c, theta
                q_a, q_b = list(fixed), list(fixed)
                q_b[held] = c_other
                radii = [abs(_radius_about_base(arm.links, q)) for q in (q_a, q_b)]
                if abs(radii[0] - radii[1]) > 1e-9 * max(1.0, radii[0]):
                    continue
                inside = _angle_in(theta, box[locked])
                if inside is None:
                    continue
                fixed[locked] = inside
                text = f"other elbow branch at {name_other.split(' = ')[1]} (joint {locked + 1} locked)"
                conditions = (name, text) if held < locked else (text, name)
                out.append(_Candidate(0, tuple(fixed), conditions, *box[0]))
    return out


def _radius_about_base(links, q) -> float:
    l1, l2, l3 = (float(v) for v in links)
    return abs(l1 + l2 * np.exp(1j * q[1]) + l3 * np.exp(1j * (q[1] + q[2])))


def _circle_arrays(links, varying, *q):
    """Centre (complex), radius and angle offset of the circle traced when ``varying`` turns.

    ``q`` holds one array of fixed angles per joint (the varying joint's is ignored).
    """
    if len(links) != 3:
        return _chain_circle_arrays(links, varying, q)
    q1, q2, q3 = q
    l1, l2, l3 = links
    if varying == 0:
        reach = l1 + l2 * np.exp(1j * q2) + l3 * np.exp(1j * (q2 + q3))
        return np.zeros_like(reach), np.abs(reach), np.angle(reach)
    if varying == 1:
        tail = l2 + l3 * np.exp(1j * q3)
        return l1 * np.exp(1j * q1) + 0j, np.abs(tail), q1 + np.angle(tail)
    centre = l1 * np.exp(1j * q1) + l2 * np.exp(1j * (q1 + q2))
    return centre, np.full(np.shape(centre), float(l3)), q1 + q2


def _chain_circle_arrays(links, varying, q):
    """:func:`_circle_arrays` for any number of joints: centre p_varying, radius and offset of the tail."""
    q = [np.asarray(v, dtype=float) for v in q]
    shape = np.shape(q[0])
    centre, angle = np.zeros(shape, complex), np.zeros(shape)
    for t in range(varying):
        angle = angle + q[t]
        centre = centre + links[t] * np.exp(1j * angle)
    tail, turn = np.zeros(shape, complex), np.zeros(shape)
    for t in range(varying, len(links)):
        if t > varying:
            turn = turn + q[t]
        tail = tail + links[t] * np.exp(1j * turn)
    return centre, np.abs(tail), angle + np.angle(tail)


def chain_box_candidates(arm: Arm, box, kinds) -> list[_Candidate]:
    """Candidate arcs of the image of a box of joint values, for an arm of any number of joints.

    The image's boundary lies on the critical arcs of the box's faces: a set F of joints free,
    the others at limits, and (for |F| >= 2) every free joint on one line with the end effector
    (the Jacobian of the free joints loses rank).  On such an arc only the first free joint turns;
    the others are constants: a limit, or the angle that keeps their segment on the line (two
    choices each).  Joints with a full turn of range are always free.
    """
    box = np.asarray(box, dtype=float)
    n = arm.n
    links = np.asarray(arm.links, dtype=float)
    out = []
    for free, angles, conditions, flips in strata(box, kinds, range(n)):
        held = list(angles)
        for a in range(1, len(free)):
            held[free[a]] = _collinear_angle(links, held, free[a - 1], free[a]) + math.pi * flips[a - 1]
            conditions[free[a]] = f"q{free[a] + 1} on the line of q{free[a - 1] + 1} (singular)"
        for k in free[1:]:
            inside = _angle_in(held[k], box[k])
            if inside is None:
                break
            held[k] = inside
        else:
            varying = free[0]
            named = tuple(conditions[k] for k in range(n) if k != varying)
            out.append(_Candidate(varying, tuple(held), named, *box[varying]))
    return out


def strata(box, kinds, joints):
    """The critical strata of a box over ``joints``: (free, held, names, flips), in one order.

    ``free``: the free joints (those with a full turn of range always among them); ``held``: per
    joint of the box, the limit of each joint of ``joints`` not free (NaN elsewhere); ``names``:
    their limits' names ("" elsewhere; a fresh list each time); ``flips``: per free joint after the
    first, 0 on the line of the one before, 1 folded back onto it.
    """
    box = np.asarray(box, dtype=float)
    n = len(box)
    joints = list(joints)
    unlimited = [k for k in joints if box[k, 1] - box[k, 0] >= TWO_PI - 1e-12]
    for size in range(1, len(joints) + 1):
        for free in itertools.combinations(joints, size):
            if any(k not in free for k in unlimited):
                continue
            fixed = [k for k in joints if k not in free]
            for values in itertools.product((0, 1), repeat=len(fixed)):
                held = [math.nan] * n
                names = [""] * n
                for k, v in zip(fixed, values, strict=True):
                    held[k] = float(box[k, v])
                    names[k] = _limit_name(kinds[k][v], k)
                for flips in itertools.product((0, 1), repeat=size - 1):
                    yield free, held, list(names), flips


def _candidate_at(arm: Arm, box, stratum, locked: int, theta: float, text: str, notch=None):
    """The circle of a slice stratum (:class:`ftw.boundary.corners._ChainSlice`) at the lock θ.

    The collinear joints take their angles on the turning joint's line at θ; None where one of
    them, or θ, is outside its range.  ``text``: why the locked joint has the value θ.
    """
    links = np.asarray(arm.links, dtype=float)
    angles = list(stratum.held)
    angles[locked] = theta
    names = list(stratum.names)
    names[locked] = text
    previous = stratum.joint
    for joint, flip in stratum.collinear:
        inside = _angle_in(_collinear_angle(links, angles, previous, joint) + math.pi * flip, box[joint])
        if inside is None:
            return None
        angles[joint] = inside
        previous = joint
    inside = _angle_in(theta, box[locked])
    if inside is None:
        return None
    angles[locked] = inside
    named = tuple(names[k] for k in range(arm.n) if k != stratum.joint)
    return _Candidate(stratum.joint, tuple(angles), named, *box[stratum.joint], notch=notch)


def _collinear_angle(links, held, previous: int, joint: int) -> float:
    """The angle of ``joint`` that puts its segment on the line of the segment from ``previous``.

    Segment vectors are taken in their own first link's frame, with the joints between two free
    joints at their held values; the following free joint is not needed (its angle turns the next
    segment only).
    """

    def segment(start, stop):
        vector, turn = 0j, 0.0
        for t in range(start, stop):
            if t > start:
                turn += held[t]
            vector += links[t] * np.exp(1j * turn)
        return vector, turn

    before, between = segment(previous, joint)
    stop = next((t for t in range(joint + 1, len(links)) if math.isnan(held[t])), len(links))
    after, _ = segment(joint, stop)
    return float(np.angle(before) - between - np.angle(after))
