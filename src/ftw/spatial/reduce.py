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
from ftw.robot import MAX_JOINTS, MIN_JOINTS, Arm

__all__ = ["ChainJoint", "PlanarReduction", "SpatialChain", "reduce_chain"]

PLANAR_TOLERANCE_DEG = 0.01  # default: free axes this close to parallel count as parallel
LENGTH_DIGITS = 12  # link lengths rounded to 1e-12 m (no model is given more finely)
ANGLE_DIGITS = 10  # offsets and limits rounded to 1e-10 degrees
FULL_TURN = 2.0 * math.pi - 1e-9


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

    def summary(self) -> str:
        """One line for the command line."""
        joints = ", ".join(self.joints)
        out_of_plane = self.out_of_plane if self.out_of_plane > 1e-12 else 0.0
        return (
            f"{self.source}: planar joints {joints}; axes parallel within {self.misalignment:.2g} deg, "
            f"{out_of_plane:.3g} m out of plane, Eq. (1) matches the model to {self.fk_error:.1e} m"
        )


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
            movable = ", ".join(names) or "none"
            raise FtwInputError(
                "lock",
                f"{name!r} is not a movable joint between base and tip of {chain.source} "
                f"(its movable joints: {movable})",
            )
        joint = names[name]
        number = float(check_finite_array(value, f"lock {name}", shape=()))
        model = number if joint.kind == "prismatic" else math.radians(number)
        low = -math.inf if joint.lower is None else joint.lower
        high = math.inf if joint.upper is None else joint.upper
        if not low - 1e-9 <= model <= high + 1e-9:
            unit, scale = ("m", 1.0) if joint.kind == "prismatic" else ("deg", 180.0 / math.pi)
            raise FtwInputError(
                "lock",
                f"joint {name}: {number:g} {unit} is outside its limits "
                f"[{low * scale:g}, {high * scale:g}] {unit}",
            )
        values[name] = model
    return values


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
        raise FtwInputError(
            "lock",
            f"{len(free)} joint(s) of {chain.source} are left free "
            f"({', '.join(chain.joints[k].name for k in free) or 'none'}); a planar arm needs "
            f"{MIN_JOINTS} to {MAX_JOINTS}: lock the others ({chain.lock_hint})",
        )
    return free


def _plane(chain, free, points, axes, tolerance):
    """The plane's normal and in-plane basis; refuses free axes that are not parallel."""
    first = chain.joints[free[0]].name
    normal = axes[free[0]] / np.linalg.norm(axes[free[0]])
    worst = 0.0
    for k in free[1:]:
        cosine = abs(float(np.dot(axes[k], normal)) / float(np.linalg.norm(axes[k])))
        angle = math.degrees(math.acos(min(1.0, cosine)))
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
    if np.linalg.norm(along) < 1e-9:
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
    return lengths, np.angle(np.exp(1j * relative))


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
        Largest angle (degrees) between free joints' axes still taken as parallel.

    Returns
    -------
    (Arm, PlanarReduction)
    """
    tolerance = float(check_finite_array(planar_tolerance, "planar_tolerance", shape=(), nonnegative=True))
    tool = np.zeros(3) if tool is None else check_finite_array(tool, "tool", shape=(3,))
    locked = _lock_values(chain, lock)
    free = _free_joints(chain, locked)
    free_names = [chain.joints[k].name for k in free]
    if nominal is None:
        q_star = np.zeros(len(free))
    else:
        q_star = check_finite_array(nominal, "nominal", shape=(-1,))
        if q_star.shape != (len(free),):
            raise FtwInputError(
                "nominal",
                f"give {len(free)} angles in degrees, one per free joint ({', '.join(free_names)}), "
                f"got {q_star.size}",
            )
        q_star = np.radians(q_star)

    def configuration(q_free):
        q = np.zeros(len(chain.joints))
        for k, joint in enumerate(chain.joints):
            q[k] = locked.get(joint.name, 0.0)
        q[free] = q_free
        return q

    points, axes, tip_frame = chain.frames(configuration(np.zeros(len(free))))
    normal, x_axis, y_axis, misalignment = _plane(chain, free, points, axes, tolerance)
    origin = points[free[0]]
    basis = np.stack([x_axis, y_axis])
    tip = _tip_point(tip_frame, tool)
    points2 = (points[free] - origin) @ basis.T
    tip2 = basis @ (tip - origin)
    lengths, offsets = _planar_angles(points2, tip2)
    for i, length in enumerate(lengths):
        if length < 1e-9:
            end = free_names[i + 1] if i + 1 < len(free) else "the tip"
            raise FtwInputError(
                "tip" if i + 1 == len(free) else "lock",
                f"joint {free_names[i]} and {end} are 0 m apart in the plane: the arm has a link of no "
                "length (choose another tip, give a tool offset, or lock one of the joints)",
            )
    signs = np.where(axes[free] @ normal >= 0.0, 1, -1)
    heights = np.abs(np.concatenate([(points[free] - origin) @ normal, [(tip - origin) @ normal]]))

    lower, upper = np.empty(len(free)), np.empty(len(free))
    for i, k in enumerate(free):
        lower[i], upper[i] = _joint_range(chain.joints[k], offsets[i], signs[i])
        joint = chain.joints[k]
        if joint.kind == "revolute" and joint.lower is not None and joint.upper is not None:
            if not joint.lower - 1e-9 <= q_star[i] <= joint.upper + 1e-9:
                raise FtwInputError(
                    "nominal",
                    f"joint {joint.name}: {math.degrees(q_star[i]):g} deg is outside its limits "
                    f"[{math.degrees(joint.lower):g}, {math.degrees(joint.upper):g}] deg",
                )
    theta_star = offsets + signs * q_star
    # One turn is one angle: put θ* in (-180°, 180°] and move finite limits with it.
    turns = np.round(theta_star / (2.0 * math.pi))
    theta_star = theta_star - 2.0 * math.pi * turns
    lower, upper = lower - 2.0 * math.pi * turns, upper - 2.0 * math.pi * turns

    arm = Arm.from_degrees(
        name=name if name is not None else chain.name,
        links=np.round(lengths, LENGTH_DIGITS),
        lower=_rounded_degrees(lower),
        upper=_rounded_degrees(upper),
        nominal=_rounded_degrees(theta_star),
        failures=failures,
        tolerate=tolerate,
    )
    error = _forward_mismatch(chain, arm, free, configuration, offsets, signs, origin, basis, tool)
    allowed = 1e-9 * arm.reach + math.radians(misalignment) * 4.0 * arm.reach
    if error > allowed:
        raise FtwInputError(
            "lock",
            f"{chain.source}: the planar arm does not reproduce the model's motion ({error:.3g} m off): "
            "the chain is not planar with these locks",
        )
    if misalignment > 1e-6:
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
    )
    return arm, reduction


def _forward_mismatch(chain, arm, free, configuration, offsets, signs, origin, basis, tool) -> float:
    """Largest distance between the model's projected tip and Eq. (1), at random configurations."""
    from ftw.kinematics import forward

    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(12):
        q_free = np.empty(len(free))
        for i, k in enumerate(free):
            joint = chain.joints[k]
            low = -math.pi if joint.lower is None else max(joint.lower, -math.pi)
            high = math.pi if joint.upper is None else min(joint.upper, math.pi)
            q_free[i] = rng.uniform(low, high) if high > low else low
        _, _, tip_frame = chain.frames(configuration(q_free))
        model = basis @ (_tip_point(tip_frame, tool) - origin)
        planar = forward(arm, offsets + signs * q_free)
        worst = max(worst, float(np.hypot(*(model - planar))))
    return worst
