"""A spatial serial chain reduced to ftw's planar arm, the way the paper reduces the PA-10.

The paper (Sec. II) locks joints 1, 3, 5 and 7 of the 7-joint PA-10 at zero and analyses the
planar arm that joints 2, 4 and 6 leave.  This module does that for any chain read from a URDF
file or a Denavit-Hartenberg model:

1. the locked joints are set to the angles given (in the model's own joint coordinates);
2. the joints left free must be revolute and turn about parallel axes (within a tolerance);
   their common direction n is the normal of the plane of motion;
3. with the free joints at zero, the axes' piercing points in that plane and the tip point
   give the link lengths l_i (joint to joint, and last joint to tip);
4. ftw's angles are θ_i = θ⁰_i + s_i q_i: θ⁰_i is the angle between link i - 1 and link i in
   the model's zero pose (so that θ = 0 means links aligned, as Eq. (1) assumes), and s_i = ±1
   says whether the joint's axis points along n or against it.  Limits and θ* follow.

The reduced arm is then checked against the model's own forward kinematics at random
configurations (the tip projected into the plane must match Eq. (1)); a mismatch is an error.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping

import numpy as np

from ftw._validation import FtwInputError, check_finite_array, warn
from ftw.kinematics import wrap_angle
from ftw.robot import MAX_JOINTS, MAX_REACH, MIN_JOINTS, Arm

__all__ = ["ChainJoint", "PlanarReduction", "SpatialChain", "reduce_chain"]

PLANAR_TOLERANCE_DEG = 0.01  # default: free axes this close to parallel count as parallel
MAX_PLANAR_TOLERANCE_DEG = 1.0  # beyond this a chain is not planar, whatever the user asks
WARN_MISALIGNMENT_DEG = 1e-6  # axes further apart than this are reported as only nearly parallel
MAX_NOMINAL_DEG = 3600.0  # larger angles lose the digits of their remainder modulo a turn
LIMIT_SLACK = 1e-6  # rad: models round their limits; θ* this far outside is on them
NO_LENGTH = 1e-9  # m: joints closer than this in the plane share an axis
ROUNDING = 1e-9  # of the reach: what the self-check allows for rounding
LENGTH_DIGITS = 12  # link lengths rounded to 1e-12 m (no model is given more finely)
ANGLE_DIGITS = 10  # offsets and limits rounded to 1e-10 degrees
FULL_TURN = 2.0 * math.pi - LIMIT_SLACK  # a range this wide reaches every angle


@dataclasses.dataclass(frozen=True)
class ChainJoint:
    """One movable joint of a spatial chain, in the model's own units.

    ``kind`` is ``"revolute"`` (limits in radians), ``"continuous"`` (no limits) or
    ``"prismatic"`` (limits in metres).  ``lower``/``upper`` are ``None`` where the model has none.
    """

    name: str
    kind: str
    lower: float | None = None
    upper: float | None = None


@dataclasses.dataclass(frozen=True)
class SpatialChain:
    """A serial chain from a base to a tip, as a reader (URDF, DH) hands it over.

    ``frames(q)`` takes the movable joints' values (radians or metres, model coordinates) and
    returns, in the base frame, each joint's axis point (m, 3), its unit axis direction (m, 3) and
    the tip frame as a 4 x 4 transform.  ``kind`` names the source format for messages ("URDF").
    """

    name: str
    source: str
    kind: str
    joints: tuple[ChainJoint, ...]
    frames: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    lock_hint: str = "--lock NAME=DEG"


@dataclasses.dataclass(frozen=True)
class PlanarReduction:
    """What the reduction did and found, for the user to check.

    Attributes
    ----------
    joints : tuple of str
        The model's names of the joints left free, in order: ftw's joints 1 ... n.
    locked : dict
        Locked joint names and values (degrees for revolute joints, metres for prismatic).
    signs : tuple of int
        s_i = +1 where the joint's axis points along the plane's normal, -1 against it.
    offsets : tuple of float
        θ⁰_i in degrees: ftw's θ_i = θ⁰_i + s_i q_i.
    misalignment : float
        Largest angle (degrees) between a free joint's axis and the plane's normal.
    out_of_plane : float
        Largest distance (m) of a free joint's axis point or the tip from the plane through the
        first free joint; harmless for planar motion, reported so a user can see it.
    fk_error : float
        Largest distance (m) between the model's tip, projected into the plane, and ftw's Eq. (1)
        at random configurations.
    """

    source: str
    joints: tuple[str, ...]
    locked: dict
    signs: tuple[int, ...]
    offsets: tuple[float, ...]
    misalignment: float
    out_of_plane: float
    fk_error: float
    origin: tuple = (0.0, 0.0, 0.0)
    x_axis: tuple = (1.0, 0.0, 0.0)
    y_axis: tuple = (0.0, 1.0, 0.0)

    def to_plane(self, points) -> np.ndarray:
        """Points of the model's base frame (..., 3) in ftw's plane (..., 2), metres."""
        basis = np.array([self.x_axis, self.y_axis])
        return (np.asarray(points, dtype=float) - np.array(self.origin)) @ basis.T

    def angles(self) -> str:
        """Ftw's angles in the model's joint coordinates: "θ1 = S2, θ2 = E1 + 90, ..."."""
        terms = []
        for i, (joint, sign, offset) in enumerate(zip(self.joints, self.signs, self.offsets, strict=True)):
            text = ("" if sign > 0 else "-") + joint
            if offset:
                text += f" {'+' if offset > 0 else '-'} {abs(offset):g}"
            terms.append(f"θ{i + 1} = {text}")
        return ", ".join(terms)

    def summary(self) -> str:
        """One line for the command line."""
        joints = ", ".join(self.joints)
        out_of_plane = self.out_of_plane if self.out_of_plane > 1e-12 else 0.0
        return (
            f"{self.source}: planar joints {joints} ({self.angles()}, degrees); axes parallel within "
            f"{self.misalignment:.2g} deg, {out_of_plane:.3g} m out of plane, Eq. (1) matches the model "
            f"to {self.fk_error:.1e} m"
        )


def short_list(names, *, ordered: bool = False) -> str:
    """Names for a message, "a, b, c", the first 12 of a longer list and how many there are.

    Sorted unless ``ordered`` (a chain's joints keep their order).
    """
    names = list(names) if ordered else sorted(names)
    shown = ", ".join(names[:12])
    return shown + (f", ... ({len(names)} in all)" if len(names) > 12 else "")


def _lock_values(chain: SpatialChain, lock) -> dict[str, float]:
    """Locked joints as {name: value in model units}, checked against the chain and its limits."""
    if lock is None:
        return {}
    if not isinstance(lock, Mapping):
        raise FtwInputError("lock", f"expected a mapping of joint name to angle in degrees, got {lock!r}")
    names = {j.name: j for j in chain.joints}
    values = {}
    for name, value in lock.items():
        if name not in names:
            movable = short_list(names, ordered=True) or "none"
            raise FtwInputError(
                "lock",
                f"{name!r} is not a movable joint between base and tip of {chain.source} "
                f"(its movable joints: {movable})",
            )
        joint = names[name]
        try:
            number = float(check_finite_array(value, "lock", shape=()))
        except FtwInputError as error:
            raise FtwInputError("lock", f"joint {name}: {error.message}") from None
        model = number if joint.kind == "prismatic" else math.radians(number)
        values[name] = _on_joint(joint, model, "lock")
    return values


def _on_joint(joint: ChainJoint, value: float, argument: str, *, given: bool = True) -> float:
    """``value`` (model units) checked against the joint's limits; within LIMIT_SLACK it is put on them.

    A model's limits are rounded (1.57079632679 for π/2), so a value 1e-6 rad outside is on them.
    ``given``: the user gave ``value`` (else it is a default, and the message says so).
    """
    low = -math.inf if joint.lower is None else joint.lower
    high = math.inf if joint.upper is None else joint.upper
    if not low - LIMIT_SLACK <= value <= high + LIMIT_SLACK:
        unit, scale = ("m", 1.0) if joint.kind == "prismatic" else ("deg", 180.0 / math.pi)
        shown = (
            f"{value * scale:.10g} {unit}" if given else f"the default θ* of 0 {unit} (the model's zero pose)"
        )
        raise FtwInputError(
            argument,
            f"joint {joint.name}: {shown} is outside its limits [{low * scale:.10g}, {high * scale:.10g}] "
            f"{unit}" + ("" if given else "; give θ* of every free joint"),
        )
    return min(max(value, low), high)


def _free_joints(chain: SpatialChain, locked: dict) -> list[int]:
    free = [k for k, j in enumerate(chain.joints) if j.name not in locked]
    for k in free:
        joint = chain.joints[k]
        if joint.kind == "prismatic":
            raise FtwInputError(
                "lock",
                f"joint {joint.name} is prismatic; ftw's planar arm has revolute joints only: lock it "
                "(value in metres) or choose a tip before it",
            )
    if not MIN_JOINTS <= len(free) <= MAX_JOINTS:
        named = short_list((chain.joints[k].name for k in free), ordered=True) or "none"
        total = len(chain.joints)
        if len(free) > MAX_JOINTS:
            advice = f"lock the others ({chain.lock_hint})"
        elif total >= MIN_JOINTS:
            advice = "lock fewer of them"
        else:  # every joint of the chain is free and still too few
            advice = "choose a chain with more joints (--base, --tip)"
        raise FtwInputError(
            "lock",
            f"{len(free)} of the {total} movable joint{'s' * (total != 1)} of {chain.source}'s chain "
            f"{'is' if len(free) == 1 else 'are'} left free ({named}); a planar arm needs "
            f"{MIN_JOINTS} to {MAX_JOINTS}: {advice}",
        )
    return free


def _plane(chain, free, points, axes, tolerance):
    """The plane's normal and in-plane basis; refuses free axes that are not parallel."""
    first = chain.joints[free[0]].name
    normal = axes[free[0]] / np.linalg.norm(axes[free[0]])
    worst = 0.0
    for k in free[1:]:
        axis = axes[k] / np.linalg.norm(axes[k])
        angle = math.degrees(
            math.atan2(float(np.linalg.norm(np.cross(axis, normal))), abs(float(axis @ normal)))
        )
        if angle > tolerance:
            raise FtwInputError(
                "lock",
                f"joint {chain.joints[k].name} turns about an axis {angle:.4g} deg from joint {first}'s: "
                f"the free joints of a planar arm must have parallel axes (tolerance {tolerance:g} deg); "
                f"lock it ({chain.lock_hint})",
            )
        worst = max(worst, angle)
    along = points[free[1]] - points[free[0]]
    along = along - np.dot(along, normal) * normal
    if np.linalg.norm(along) < NO_LENGTH:
        raise FtwInputError(
            "lock",
            f"joints {first} and {chain.joints[free[1]].name} turn about the same axis "
            "(0 m apart in the plane); lock one of them",
        )
    x_axis = along / np.linalg.norm(along)
    return normal, x_axis, np.cross(normal, x_axis), worst


def _tip_point(tip_frame: np.ndarray, tool) -> np.ndarray:
    return tip_frame[:3, :3] @ tool + tip_frame[:3, 3]


def _planar_angles(points2, tip2) -> tuple[np.ndarray, np.ndarray]:
    """Link lengths and relative angles θ⁰ of the planar chain through ``points2`` to ``tip2``."""
    chain = np.vstack([points2, tip2[None]])
    vectors = np.diff(chain, axis=0)
    lengths = np.hypot(vectors[:, 0], vectors[:, 1])
    absolute = np.arctan2(vectors[:, 1], vectors[:, 0])
    relative = np.diff(np.concatenate([[0.0], absolute]))
    return lengths, wrap_angle(relative, -math.pi)


def _joint_range(joint: ChainJoint, offset: float, sign: int) -> tuple[float, float]:
    """The joint's physical limits in ftw's coordinates (radians), ±inf where it can turn fully."""
    if joint.kind == "continuous" or joint.lower is None or joint.upper is None:
        return -math.inf, math.inf
    if joint.upper - joint.lower >= FULL_TURN:  # a full turn or more reaches every angle
        return -math.inf, math.inf
    ends = sorted((offset + sign * joint.lower, offset + sign * joint.upper))
    return ends[0], ends[1]


def _rounded_degrees(radians) -> np.ndarray:
    return np.round(np.degrees(np.asarray(radians, dtype=float)), ANGLE_DIGITS) + 0.0  # no -0.0


def _nominal(chain, free, nominal) -> np.ndarray:
    """θ* of the free joints in model coordinates (radians), checked against their limits."""
    names = [chain.joints[k].name for k in free]
    if nominal is None:
        q_star = np.zeros(len(free))
    else:
        q_star = check_finite_array(nominal, "nominal", shape=(-1,))
        if q_star.shape != (len(free),):
            raise FtwInputError(
                "nominal",
                f"give {len(free)} angles in degrees, one per free joint ({', '.join(names)}), "
                f"got {q_star.size}",
            )
        if (np.abs(q_star) > MAX_NOMINAL_DEG).any():
            raise FtwInputError(
                "nominal", f"angles are in degrees, at most ±{MAX_NOMINAL_DEG:g}; got {q_star.tolist()}"
            )
        q_star = np.radians(q_star)
    for i, k in enumerate(free):
        q_star[i] = _on_joint(chain.joints[k], q_star[i], "nominal", given=nominal is not None)
    return q_star


def _ftw_ranges(chain, free, offsets, signs, q_star):
    """Physical limits and θ* in ftw's coordinates, each joint moved by whole turns.

    A limited joint is moved so that its range's midpoint lies in (-180°, 180°] (its limits then
    stay within ±360°); a joint without limits so that θ* does.
    """
    lower, upper = np.empty(len(free)), np.empty(len(free))
    for i, k in enumerate(free):
        lower[i], upper[i] = _joint_range(chain.joints[k], offsets[i], signs[i])
    theta_star = offsets + signs * q_star
    middle = theta_star.copy()
    limited = np.isfinite(lower) & np.isfinite(upper)
    middle[limited] = 0.5 * (lower[limited] + upper[limited])
    turns = -np.floor((math.pi - middle) / (2.0 * math.pi))  # middle - 2π turns in (-π, π]
    shift = 2.0 * math.pi * turns
    return lower - shift, upper - shift, theta_star - shift


def reduce_chain(
    chain: SpatialChain,
    *,
    lock=None,
    nominal=None,
    tool=None,
    failures=None,
    tolerate: int = 1,
    name: str | None = None,
    planar_tolerance: float = PLANAR_TOLERANCE_DEG,
) -> tuple[Arm, PlanarReduction]:
    """Reduce ``chain`` to a planar arm; see the module's docstring for the steps.

    Parameters
    ----------
    chain : SpatialChain
    lock : mapping of str to float, optional
        Joints to lock and their values: degrees for revolute joints, metres for prismatic ones.
    nominal : sequence of float, optional
        θ* of the free joints in the model's own coordinates (degrees); default the model's zero.
    tool : (3,) array_like, optional
        A tool point in the tip frame (metres); default the tip frame's origin.
    failures, tolerate
        As for :class:`ftw.Arm`.
    name : str, optional
        The arm's name (default the model's).
    planar_tolerance : float
        Largest angle (degrees, at most 1) between free joints' axes still taken as parallel.

    Returns
    -------
    (Arm, PlanarReduction)
    """
    tolerance = float(check_finite_array(planar_tolerance, "planar_tolerance", shape=(), nonnegative=True))
    if tolerance > MAX_PLANAR_TOLERANCE_DEG:
        raise FtwInputError(
            "planar_tolerance",
            f"at most {MAX_PLANAR_TOLERANCE_DEG:g} deg (beyond that the arm is not planar), "
            f"got {tolerance:g}",
        )
    tool = np.zeros(3) if tool is None else check_finite_array(tool, "tool", shape=(3,))
    locked = _lock_values(chain, lock)
    free = _free_joints(chain, locked)
    free_names = [chain.joints[k].name for k in free]
    q_star = _nominal(chain, free, nominal)

    def configuration(q_free):
        q = np.array([locked.get(joint.name, 0.0) for joint in chain.joints])
        q[free] = q_free
        return q

    points, axes, tip_frame = chain.frames(configuration(np.zeros(len(free))))
    normal, x_axis, y_axis, misalignment = _plane(chain, free, points, axes, tolerance)
    origin = points[free[0]]
    basis = np.stack([x_axis, y_axis])
    tip = _tip_point(tip_frame, tool)
    lengths, offsets = _planar_angles((points[free] - origin) @ basis.T, basis @ (tip - origin))
    for i, length in enumerate(lengths):
        if length < NO_LENGTH:
            last = i + 1 == len(free)
            end = "the tip" if last else free_names[i + 1]
            raise FtwInputError(
                ("tip" if chain.kind == "URDF" else "tool") if last else "lock",
                f"joint{'' if last else 's'} {free_names[i]} and {end} are 0 m apart in the plane: the arm "
                "has a link of no length (choose another tip, give a tool offset, or lock one of the joints)",
            )
    signs = np.where(axes[free] @ normal >= 0.0, 1, -1)
    heights = np.abs(np.concatenate([(points[free] - origin) @ normal, [(tip - origin) @ normal]]))
    lower, upper, theta_star = _ftw_ranges(chain, free, offsets, signs, q_star)
    reach = float(np.sum(lengths))
    if reach > MAX_REACH:  # Arm would refuse it, naming its own argument (links)
        bare = _planar_angles((points[free] - origin) @ basis.T, basis @ (tip_frame[:3, 3] - origin))[0]
        source = "urdf" if chain.kind == "URDF" else "dh"
        raise FtwInputError(
            "tool" if tool.any() and float(np.sum(bare)) <= MAX_REACH else source,
            f"the planar arm of {chain.source} reaches {reach:.7g} m; ftw measures arms of at most "
            f"{MAX_REACH:g} m (lengths are in metres)",
        )
    arm = Arm.from_degrees(
        name=name if name is not None else chain.name,
        links=np.round(lengths, LENGTH_DIGITS),
        lower=_rounded_degrees(lower),
        upper=_rounded_degrees(upper),
        nominal=_rounded_degrees(theta_star),
        failures=failures,
        tolerate=tolerate,
    )
    frame = _Frame(origin, basis, normal)
    error = _forward_mismatch(chain, arm, free, configuration, q_star, signs, frame, tool)
    # A tilt α of an axis moves the tip in the plane by at most sin α times its distance from the
    # tip; a correct reduction is then within that, plus rounding.
    spread = float(np.linalg.norm(tip[None] - points[free], axis=1).sum())
    allowed = ROUNDING * arm.reach + 2.0 * math.sin(math.radians(misalignment)) * spread
    if error > allowed:
        raise FtwInputError(
            "lock",
            f"{chain.source}: the planar arm does not reproduce the model's motion ({error:.3g} m off): "
            "the chain is not planar with these locks",
        )
    if misalignment > WARN_MISALIGNMENT_DEG:
        warn(f"{chain.source}: free joint axes differ by up to {misalignment:.3g} deg; taken as parallel")
    kinds = {j.name: j.kind for j in chain.joints}
    reduction = PlanarReduction(
        source=chain.source,
        joints=tuple(free_names),
        locked={k: v if kinds[k] == "prismatic" else math.degrees(v) for k, v in locked.items()},
        signs=tuple(int(s) for s in signs),
        offsets=tuple(float(v) for v in _rounded_degrees(offsets)),
        misalignment=misalignment,
        out_of_plane=float(heights.max()),
        fk_error=error,
        origin=tuple(float(v) for v in origin),
        x_axis=tuple(float(v) for v in x_axis),
        y_axis=tuple(float(v) for v in y_axis),
    )
    return arm, reduction


@dataclasses.dataclass(frozen=True)
class _Frame:
    origin: np.ndarray
    basis: np.ndarray  # (2, 3): the plane's x and y axes in the model's base frame
    normal: np.ndarray

    def planar(self, point) -> np.ndarray:
        return self.basis @ (np.asarray(point) - self.origin)


def _forward_mismatch(chain, arm, free, configuration, q_star, signs, frame, tool) -> float:
    """Largest distance between the model's projected tip and Eq. (1) on the stored arm.

    Checked at θ* and at random configurations (θ = θ*_ftw + s (q - q*), the stored nominal and
    signs), so that a wrong offset, sign, length or turn shows.
    """
    from ftw.kinematics import forward

    rng = np.random.default_rng(0)
    worst = 0.0
    for trial in range(13):
        q_free = q_star.copy()
        if trial:
            for i, k in enumerate(free):
                joint = chain.joints[k]
                low = -math.pi if joint.lower is None else max(joint.lower, -math.pi)
                high = math.pi if joint.upper is None else min(joint.upper, math.pi)
                q_free[i] = rng.uniform(low, high) if high > low else low
        _, _, tip_frame = chain.frames(configuration(q_free))
        model = frame.planar(_tip_point(tip_frame, tool))
        planar = forward(arm, arm.nominal + signs * (q_free - q_star))
        worst = max(worst, float(np.hypot(*(model - planar))))
    return worst
