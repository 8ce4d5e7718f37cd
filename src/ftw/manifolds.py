"""Self-motion manifolds of a workspace point (paper Sec. III, refs. [19], [20]).

For a planar 3R arm positioning its end effector, the configurations reaching a point x form
closed curves M_k in joint space.  We parametrise them by the end-effector orientation
ψ = θ1 + θ2 + θ3: the wrist w(ψ) = x - l3 e^{iψ} must be reachable by links 1 and 2, which
holds on arcs of ψ found in closed form; over an arc the two elbow branches meet at its ends
(where θ2 = 0 or π) and close into one loop, and over the whole circle they stay two loops.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ftw._validation import FtwInputError, check_arm, check_finite_array
from ftw.robot import Arm

__all__ = ["Manifold", "self_motion_manifolds"]


@dataclasses.dataclass(frozen=True)
class Manifold:
    """One connected component M_k of a point's self-motion manifold.

    Attributes
    ----------
    q : (K, 3) array
        Configurations along the closed curve, radians, continuous (not wrapped); the last
        row equals the first modulo 2π per joint.
    orientation : (2,) array
        The arc of end-effector orientations ψ it spans (radians); a full turn for a loop
        over every orientation.
    branches : int
        2 if the loop is made of both elbow branches joined at the arc's ends, 1 if it is one
        branch over every orientation.
    """

    q: np.ndarray
    orientation: np.ndarray
    branches: int

    def wrapped(self, lower) -> np.ndarray:
        """(K, 3) configurations wrapped into [lower, lower + 2π) per joint, NaN rows at the jumps.

        Ready to plot: a line drawn through it never crosses the window.
        """
        lower = np.asarray(lower, dtype=float)
        q = lower + np.mod(self.q - lower, 2 * np.pi)
        jump = (np.abs(np.diff(q, axis=0)) > np.pi).any(axis=1)
        if not jump.any():
            return q
        rows = []
        for k in range(len(q)):
            rows.append(q[k])
            if k < len(jump) and jump[k]:
                rows.append(np.full(3, np.nan))
        return np.array(rows)


def _branch(arm: Arm, z: complex, psi: np.ndarray, sign: float) -> np.ndarray:
    l1, l2, l3 = arm.links
    w = z - l3 * np.exp(1j * psi)
    cosine = np.clip((np.abs(w) ** 2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    q2 = sign * np.arccos(cosine)
    q1 = np.angle(w) - np.angle(l1 + l2 * np.exp(1j * q2))
    q = np.stack([q1, q2, psi - q1 - q2], axis=1)
    return np.unwrap(q, axis=0)


def self_motion_manifolds(arm: Arm, point, *, samples: int = 721) -> list[Manifold]:
    """Every connected component of the set of configurations reaching ``point``.

    Parameters
    ----------
    arm : Arm
    point : (2,) array
        Workspace point, metres.
    samples : int, keyword-only
        Configurations per branch; spaced more densely near the arc's ends, where the loop
        turns.

    Returns
    -------
    list of Manifold
        Empty if the point is out of reach.  Joint limits are not applied: membership
        decides which parts count.

    Examples
    --------
    >>> from ftw.robot import preset
    >>> [m.branches for m in self_motion_manifolds(preset("pa10"), [0.0, 0.5])]
    [2]
    >>> len(self_motion_manifolds(preset("pa10"), [0.3, 0.0]))
    2
    """
    check_arm(arm)
    if arm.n != 3:
        raise FtwInputError(
            "robot", f"self-motion manifolds are traced for 3-joint arms; this arm has {arm.n}"
        )
    x, y = check_finite_array(point, "point", shape=(2,))
    l1, l2, l3 = (float(v) for v in arm.links)
    z = complex(x, y)
    r, phi = abs(z), math.atan2(y, x)
    if r < 1e-15:
        reach = abs(l1 - l2) <= l3 <= l1 + l2
        arcs = [(-math.pi, math.pi)] if reach else []
    else:
        c_out = (r * r + l3 * l3 - (l1 + l2) ** 2) / (2 * r * l3)
        c_in = (r * r + l3 * l3 - (l1 - l2) ** 2) / (2 * r * l3)
        if c_out > 1 or c_in < -1 or c_out > c_in:
            return []
        u_out = math.acos(max(c_out, -1.0))
        u_in = math.acos(min(c_in, 1.0))
        if u_in <= 0.0 and u_out >= math.pi:
            arcs = [(-math.pi, math.pi)]
        elif u_in <= 0.0:
            arcs = [(-u_out, u_out)]
        elif u_out >= math.pi:
            arcs = [(u_in, 2 * math.pi - u_in)]
        else:
            arcs = [(u_in, u_out), (-u_out, -u_in)]
        arcs = [(phi + a, phi + b) for a, b in arcs]
    s = 0.5 * (1 - np.cos(np.linspace(0.0, np.pi, samples)))
    components = []
    for start, end in arcs:
        psi = start + (end - start) * s
        full = end - start >= 2 * math.pi - 1e-12
        if full:
            for sign in (1.0, -1.0):
                q = _branch(arm, z, psi, sign)
                components.append(Manifold(q, np.array([start, end]), 1))
        else:
            up = _branch(arm, z, psi, 1.0)
            down = _branch(arm, z, psi[::-1], -1.0)
            down += 2 * np.pi * np.round((up[-1] - down[0]) / (2 * np.pi))
            q = np.concatenate([up, down[1:]])
            components.append(Manifold(q, np.array([start, end]), 2))
    return components
