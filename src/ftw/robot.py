"""Robot model: a planar nR arm, its physical limits, nominal configuration and failure sets.

Paper Sec. II.  Interfaces take degrees and metres; everything stored here is in radians.
Joint numbers are 1-based wherever a user sees them (``failures``, TOML files, the CLI) and
0-based inside arrays.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import numpy as np

from ftw._validation import (
    FtwInputError,
    FtwWarning,
    check_failures,
    check_finite_array,
    check_integer,
    n_joint_arm,
    read_user_text,
    warn,
)

__all__ = ["Arm", "Folded", "Limits", "fold_frozen", "load_arm", "preset", "preset_names", "symmetric_limits"]

TWO_PI = 2.0 * math.pi
MIN_JOINTS, MAX_JOINTS = 2, 8  # planar arms of 2 to 8 revolute joints
MAX_REACH = 1e6  # m: beyond this, areas of order reach² lose the digits ftw prints
PLAUSIBLE_REACH = 100.0  # m: a longer arm is more likely given in millimetres than in metres
SHORTEST_LINK = 1e-6  # of the reach: shorter links make the geometry numerically degenerate


def _degrees(radians) -> list[float]:
    """Radians as degrees for people: rounded to 1e-10 deg, so 60° does not print as 59.99999999999999."""
    return [float(v) for v in np.round(np.degrees(radians), 10)]


@dataclasses.dataclass(frozen=True, eq=False)
class Arm:
    """A planar serial arm of n revolute joints (2 ≤ n ≤ 8).

    Attributes
    ----------
    name : str
    links : (n,) float array
        Link lengths l1 ... ln in metres.
    lower, upper : (n,) float array
        Physical limits b_i and b̄_i in radians; ``-inf``/``inf`` for a joint without limits.
    nominal : (n,) float array
        The configuration θ* around which symmetric artificial limits are placed (radians).
    failures : tuple of int, optional
        The failure-prone joints F, 1-based (paper Eq. 7); default every joint.
    tolerate : int
        How many joints may lock at once, k (default 1): WF is W0 ∩ W_S over every S ⊆ F with
        |S| = k.  An arm can tolerate at most n − 2 (the other joints must still position the
        end effector in the plane).
    """

    name: str
    links: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    nominal: np.ndarray
    failures: tuple[int, ...] | None = None
    tolerate: int = 1

    def __post_init__(self):
        links = check_finite_array(self.links, "links", shape=(-1,))
        if not MIN_JOINTS <= len(links) <= MAX_JOINTS:
            raise FtwInputError(
                "links", f"ftw models arms of {MIN_JOINTS} to {MAX_JOINTS} joints: got {len(links)} lengths"
            )
        joints = len(links)
        if not (links > 0).all():
            raise FtwInputError("links", f"link lengths must be > 0 m, got {links.tolist()}")
        reach = float(links.sum())
        if reach > MAX_REACH:
            raise FtwInputError("links", f"the arm's reach must be at most {MAX_REACH:g} m, got {reach:g} m")
        if links.min() < SHORTEST_LINK * reach:
            raise FtwInputError(
                "links", f"each link must be at least {SHORTEST_LINK:g} of the reach, got {links.tolist()}"
            )
        if reach > PLAUSIBLE_REACH:
            warn(
                f"links: the arm reaches {reach:g} m; lengths are in metres (were they given in millimetres?)"
            )
        for key in ("lower", "upper", "nominal"):
            given = np.shape(getattr(self, key))
            if given != (joints,):
                raise FtwInputError(
                    key, f"expected {joints} numbers, one per joint (links has {joints}), got shape {given}"
                )
        lower = check_finite_array(self.lower, "lower", shape=(joints,), allow_inf=True)
        upper = check_finite_array(self.upper, "upper", shape=(joints,), allow_inf=True)
        if not (lower <= upper).all():
            raise FtwInputError("lower", "each physical lower limit must not exceed its upper limit")
        finite = np.concatenate([lower[np.isfinite(lower)], upper[np.isfinite(upper)]])
        if (np.abs(finite) > TWO_PI + 1e-9).any():
            warn(
                "lower/upper: physical limits beyond ±2π rad (±360°): Arm takes radians; were they "
                "given in degrees? Use Arm.from_degrees(...)"
            )
        nominal = check_finite_array(self.nominal, "nominal", shape=(joints,))
        if not ((lower <= nominal) & (nominal <= upper)).all():
            raise FtwInputError("nominal", "the nominal configuration must lie within the physical limits")
        _check_rigid_links(links, lower, upper)
        failures = (
            tuple(range(1, joints + 1)) if self.failures is None else check_failures(self.failures, joints)
        )
        tolerate = check_integer(self.tolerate, "tolerate", minimum=1)
        for field, value in [("links", links), ("lower", lower), ("upper", upper), ("nominal", nominal)]:
            value.setflags(write=False)
            object.__setattr__(self, field, value)
        object.__setattr__(self, "failures", failures)
        object.__setattr__(self, "tolerate", tolerate)
        if tolerate != 1:
            self.failure_sets()  # refuses a tolerance the arm or its failure set cannot have

    @classmethod
    def from_degrees(cls, name: str, links, lower, upper, nominal, failures=None, tolerate: int = 1) -> Arm:
        """An arm from metres and degrees, the units of robot files and the command line.

        Examples
        --------
        >>> arm = Arm.from_degrees("pa10", [0.45, 0.5, 0.45], [-94, -143, -150], [94, 143, 150], [0, 90, 90])
        >>> arm.nominal.round(4).tolist()
        [0.0, 1.5708, 1.5708]
        """
        degrees = {}
        for key, value in (("lower", lower), ("upper", upper), ("nominal", nominal)):
            allow_inf = key != "nominal"
            given = check_finite_array(value, key, shape=(-1,), allow_inf=allow_inf)
            beyond = np.flatnonzero(np.isfinite(given) & (np.abs(given) > 360.0 + 1e-9))
            if len(beyond):
                j = int(beyond[0])
                raise FtwInputError(
                    key,
                    f"joint {j + 1}: {given[j]:g} deg is beyond ±360 deg (a turn changes nothing; "
                    "give limits within ±360, or ±inf for a joint without limits)",
                )
            degrees[key] = np.radians(given)
        return cls(name, links, failures=failures, tolerate=tolerate, **degrees)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def frozen(self) -> tuple[int, ...]:
        """The 0-based joints that cannot move (a physical range of zero width)."""
        return tuple(int(j) for j in np.flatnonzero(self.upper - self.lower <= 0))

    @property
    def moving(self) -> int:
        """Number of joints that can move (a physical range of nonzero width)."""
        return self.n - len(self.frozen)

    def failure_sets(self, failures=None, tolerate=None) -> list[tuple[int, ...]]:
        """Every set S of joints that may lock together: S ⊆ F with |S| = k (1-based, sorted).

        Sets smaller than k need no term of their own: locking fewer joints leaves more freedom,
        so W_S ⊇ W_T for S ⊂ T (docs/planar-nr.md).
        """
        failures = self.failures if failures is None else check_failures(failures, self.n)
        k = self.check_tolerate(tolerate)
        if k > len(failures):
            raise FtwInputError(
                "tolerate",
                f"cannot lock {k} joints at once from a failure set of {len(failures)} "
                f"(F = {{{', '.join(map(str, failures))}}}): give a tolerance of at most {len(failures)} "
                f"or a failure set of at least {k} joints",
            )
        return list(itertools.combinations(failures, k))

    def check_tolerate(self, tolerate=None) -> int:
        """The tolerance k to use, refused unless 1 <= k <= n - 2."""
        k = self.tolerate if tolerate is None else check_integer(tolerate, "tolerate", minimum=1)
        moving = self.moving
        arm = (
            n_joint_arm(self.n)
            if moving == self.n
            else f"an arm of {moving} moving joint{'' if moving == 1 else 's'} ({self.n} in all)"
        )
        if k > moving - 2 and moving <= 2 and tolerate is None and self.tolerate == 1:
            raise FtwInputError(
                "robot", f"{arm} has no redundancy: no failure leaves it a workspace with area"
            )
        if k > moving - 2:
            most = moving - 2
            raise FtwInputError(
                "tolerate",
                f"{arm} can tolerate at most {most} locked joint{'s' if most > 1 else ''} (n - 2: the other "
                f"joints must still reach points of the plane); got {k}"
                if most >= 1
                else f"{arm} has no redundancy: no failure leaves it a workspace with area",
            )
        return k

    @property
    def reach(self) -> float:
        """Largest distance from the base the end effector can reach, l1 + l2 + l3 (m)."""
        return float(self.links.sum())

    @property
    def inner_reach(self) -> float:
        """Smallest distance from the base the arm can reach without joint limits (m): 2 max l - Σ l, or 0."""
        return max(0.0, float(2 * self.links.max() - self.links.sum()))

    @property
    def physical(self) -> Limits:
        """The physical limits B as a :class:`Limits`; a joint without limits spans 2π around θ*."""
        return Limits(self, self.lower, self.upper, _check=False)

    @property
    def search_box(self) -> np.ndarray:
        """(n, 2) radians: where an optimiser may put asymmetric artificial limits.

        The physical range; for a joint that turns a full turn or more, one turn inside it, as
        centred on θ* as the range allows (θ* ± π for a joint without limits, [-π, π] for one of
        ±180°, whatever θ*).
        """
        lower, upper = np.array(self.lower, dtype=float), np.array(self.upper, dtype=float)
        nominal = np.asarray(self.nominal, dtype=float)
        turn = upper - lower >= TWO_PI
        start = np.clip(nominal - math.pi, lower, upper - TWO_PI)
        # θ* stays inside and the ends inside the physical range, whatever the rounding of 2π.
        low = np.where(turn, np.minimum(start, nominal), lower)
        high = np.where(turn, np.clip(start + TWO_PI, nominal, upper), upper)
        return np.stack([low, high], axis=1)

    def unlimited(self, joint: int) -> bool:
        """Whether 0-based ``joint`` has a physical range of a full turn or more."""
        return bool(self.upper[joint] - self.lower[joint] >= TWO_PI)

    def with_failures(self, failures) -> Arm:
        """A copy of this arm with another failure index set (1-based)."""
        return dataclasses.replace(self, failures=check_failures(failures, self.n))

    def with_tolerance(self, tolerate: int) -> Arm:
        """A copy of this arm tolerating ``tolerate`` simultaneous locked joints."""
        return dataclasses.replace(self, tolerate=tolerate)

    def to_dict(self) -> dict:
        """The arm in the units of its robot file (metres and degrees)."""
        return {
            "name": self.name,
            "links": self.links.tolist(),
            "lower": _degrees(self.lower),
            "upper": _degrees(self.upper),
            "nominal": _degrees(self.nominal),
            "failures": list(self.failures),
            "tolerate": self.tolerate,
        }

    def __repr__(self) -> str:
        d = self.to_dict()
        return (
            f"Arm.from_degrees(name={d['name']!r}, links={d['links']}, lower={d['lower']}, "
            f"upper={d['upper']}, nominal={d['nominal']}, failures={tuple(d['failures'])}"
            + (f", tolerate={self.tolerate})" if self.tolerate != 1 else ")")
        )


@dataclasses.dataclass(frozen=True, eq=False)
class Limits:
    """Artificial joint limits [a_i, ā_i] of an arm, in radians (paper Sec. II).

    Use :func:`symmetric_limits` for the paper's θ* ± Δθ, :meth:`from_degrees` for limits in
    degrees, or give ``lower`` and ``upper`` in radians.
    """

    arm: Arm
    lower: np.ndarray
    upper: np.ndarray
    _check: dataclasses.InitVar[bool] = True

    def __post_init__(self, _check):
        lower = np.array(self.lower, dtype=float)
        upper = np.array(self.upper, dtype=float)
        if _check:
            from ftw._validation import check_arm

            check_arm(self.arm)
            lower = check_finite_array(lower, "lower", shape=(self.arm.n,))
            upper = check_finite_array(upper, "upper", shape=(self.arm.n,))
            crossed = np.flatnonzero(lower > upper)
            if len(crossed):
                j = int(crossed[0])
                raise FtwInputError(
                    "limits",
                    f"joint {j + 1}: the artificial lower limit {math.degrees(lower[j]):g} deg exceeds "
                    f"the upper {math.degrees(upper[j]):g} deg (each lower limit must not exceed its upper)",
                )
            tol = 1e-9
            for j in range(self.arm.n):
                if lower[j] < self.arm.lower[j] - tol or upper[j] > self.arm.upper[j] + tol:
                    side = "lower" if lower[j] < self.arm.lower[j] - tol else "upper"
                    raise FtwInputError(
                        side,
                        f"joint {j + 1}: [{math.degrees(lower[j]):g}, {math.degrees(upper[j]):g}] deg "
                        f"leaves the physical range [{math.degrees(self.arm.lower[j]):g}, "
                        f"{math.degrees(self.arm.upper[j]):g}] deg",
                    )
                if upper[j] - lower[j] > TWO_PI + 1e-9:  # one turn, up to rounding (as _within)
                    raise FtwInputError("limits", f"joint {j + 1}: an artificial range is at most 360 deg")
        else:
            # Physical limits of an unlimited joint: one full turn centred on θ*.
            for j in range(self.arm.n):
                if upper[j] - lower[j] >= TWO_PI:
                    lower[j] = self.arm.nominal[j] - math.pi
                    upper[j] = self.arm.nominal[j] + math.pi
        lower.setflags(write=False)
        upper.setflags(write=False)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    @classmethod
    def from_degrees(cls, arm: Arm, lower, upper) -> Limits:
        """Artificial limits [a_i, ā_i] given in degrees.

        Examples
        --------
        >>> limits = Limits.from_degrees(preset("pa10"), [-10, 60, 50], [30, 120, 130])
        >>> limits.to_dict()["dtheta"] is None
        True
        """
        lower = check_finite_array(lower, "lower", shape=(arm.n,))
        upper = check_finite_array(upper, "upper", shape=(arm.n,))
        return cls(arm, np.radians(lower), np.radians(upper))

    @property
    def array(self) -> np.ndarray:
        """(n, 2) array of [lower, upper] per joint, radians."""
        return np.stack([self.lower, self.upper], axis=1)

    @property
    def dtheta(self) -> np.ndarray | None:
        """(n,) half-widths Δθ (radians) when the limits are symmetric about θ*, else None."""
        below = self.arm.nominal - self.lower
        above = self.upper - self.arm.nominal
        return below if np.allclose(below, above, atol=1e-12) else None

    def to_dict(self) -> dict:
        """Limits in degrees, with ``dtheta`` where symmetric."""
        out = {"lower": _degrees(self.lower), "upper": _degrees(self.upper)}
        dtheta = self.dtheta
        out["dtheta"] = None if dtheta is None else _degrees(dtheta)
        return out


@dataclasses.dataclass(frozen=True, eq=False)
class Folded:
    """An arm whose joints of zero physical width are merged into rigid links (position only).

    A joint that cannot move is part of a rigid link: the end effector's position is that of a
    shorter arm (:func:`fold_frozen`) moved by ``offset``.  Joint j of the shorter arm is joint
    ``kept[j]`` (0-based) of this one, its angle θ' = θ + ``shift[j]``; ``frozen`` maps each
    merged joint (0-based) to its one angle.  Areas are those of the shorter arm.
    """

    arm: Arm
    kept: tuple[int, ...]
    shift: np.ndarray
    frozen: dict
    offset: complex

    def limits(self, limits: np.ndarray) -> np.ndarray:
        """(n, 2) limits of the full arm (radians) as the shorter arm's (m, 2)."""
        return np.asarray(limits, dtype=float)[list(self.kept)] + self.shift[:, None]

    def joint(self, joint: int) -> int | None:
        """The shorter arm's 0-based joint for this arm's 0-based ``joint`` (None if frozen)."""
        return self.kept.index(joint) if joint in self.kept else None


def _check_rigid_links(links, lower, upper) -> None:
    """Refuse frozen joints that fold two links onto each other (a rigid link of almost no length)."""
    if (np.asarray(upper) - np.asarray(lower) > 0).all():
        return
    kept, angle, _, vectors, _ = _rigid_links(links, lower, upper)
    reach = float(np.sum(links))
    for g, vector in enumerate(vectors):
        if abs(vector) < SHORTEST_LINK * reach:
            stop = kept[g + 1] if g + 1 < len(kept) else len(links)
            frozen = ", ".join(f"{j + 1} at {math.degrees(angle[j]):g} deg" for j in range(kept[g] + 1, stop))
            raise FtwInputError(
                "links",
                f"links {kept[g] + 1}-{stop} and the frozen joint(s) between them (zero-width range: joint "
                f"{frozen}) make a rigid link {abs(vector):.3g} m long, which moves nothing; each rigid "
                f"link must be at least {SHORTEST_LINK:g} of the reach (leave those joints and links out)",
            )


def _rigid_links(links, lower, upper):
    """The arm's moving joints and the rigid links between them, frozen joints (zero width) merged.

    Returns (kept, angle, offset, vectors, before): the 0-based moving joints; each frozen joint's
    angle; the base offset of the links before the first moving joint; per moving joint g the
    vector of its rigid link in its own frame (Σ l_k e^{i(frozen angles after it up to k)}); and
    ``before[g]``, the frozen angles between moving joints g - 1 and g (before[0]: all before
    the first).
    """
    width = np.asarray(upper) - np.asarray(lower)
    n = len(links)
    kept = tuple(j for j in range(n) if width[j] > 0)
    angle = {j: float(lower[j]) for j in range(n) if width[j] <= 0}
    direction, offset = 0.0, 0j
    for k in range(kept[0] if kept else n):
        direction += angle[k]
        offset += links[k] * np.exp(1j * direction)
    vectors, before = [], [direction]
    for g, start in enumerate(kept):
        stop = kept[g + 1] if g + 1 < len(kept) else n
        relative, vector = 0.0, 0j
        for k in range(start, stop):
            if k > start:
                relative += angle[k]
            vector += links[k] * np.exp(1j * relative)
        vectors.append(complex(vector))
        before.append(relative)  # the frozen angles between this moving joint and the next
    return kept, angle, complex(offset), vectors, before


def fold_frozen(arm: Arm) -> Folded | None:
    """The arm with its joints of zero physical width merged into its links, or None.

    None when no joint is frozen, when fewer than three joints would move, or when the arm
    tolerates several locks at once.  (A merged link shorter than ftw models is refused when
    the arm is made: :func:`_check_rigid_links`.)

    Examples
    --------
    >>> frozen_last = ([-150, -150, -150, 0], [150, 150, 150, 0], [0, 0, 0, 0])
    >>> arm = Arm.from_degrees("4r", [0.4, 0.35, 0.3, 0.25], *frozen_last)
    >>> folded = fold_frozen(arm)
    >>> folded.arm.links.round(6).tolist(), folded.kept
    ([0.4, 0.35, 0.55], (0, 1, 2))
    """
    if not arm.frozen:
        return None  # the common case: no more work
    kept, angle, offset, vectors, before = _rigid_links(arm.links, arm.lower, arm.upper)
    if len(kept) < 3 or arm.tolerate != 1:
        return None
    links = [abs(v) for v in vectors]
    phases = [float(np.angle(v)) for v in vectors]
    # θ'_g = θ_g + (frozen angles since the previous moving joint) + φ_g - φ_{g-1}
    shift = np.array([before[g] + phases[g] - (phases[g - 1] if g else 0.0) for g in range(len(kept))])
    shift = (shift + math.pi) % TWO_PI - math.pi  # a turn changes no position; keeps limits near ±2π
    failures = tuple(kept.index(f - 1) + 1 for f in arm.failures if f - 1 in kept) or None
    lower, upper = arm.lower[list(kept)] + shift, arm.upper[list(kept)] + shift
    with warnings.catch_warnings():  # the full arm was warned about already
        warnings.simplefilter("ignore", FtwWarning)
        shorter = Arm(arm.name, np.array(links), lower, upper, arm.nominal[list(kept)] + shift, failures)
    return Folded(shorter, kept, shift, angle, complex(offset))


def rest_arm(arm: Arm) -> Arm:
    """The arm of joints 2 ... n (what they reach is what the arm reaches with joint 1 held at 0).

    Named after the original joints ("r joints 2-7", then "r joints 3-7"), and not warned about
    again (the full arm was).
    """
    found = re.fullmatch(r"(.*) joints (\d+)-(\d+)", arm.name)
    name, first = (found.group(1), int(found.group(2)) + 1) if found else (arm.name, 2)
    last = first + arm.n - 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtwWarning)
        rest = (arm.links[1:], arm.lower[1:], arm.upper[1:], arm.nominal[1:])
        return Arm(f"{name} joints {first}-{last}", *rest)


def symmetric_limits(arm: Arm, dtheta_degrees, *, argument: str = "dtheta") -> Limits:
    """Artificial limits θ* ± Δθ (paper Sec. II), Δθ given in degrees.

    Examples
    --------
    >>> limits = symmetric_limits(preset("pa10"), [24.4, 45.1, 40.9])
    >>> np.degrees(limits.upper).round(1).tolist()
    [24.4, 135.1, 130.9]
    """
    from ftw._validation import check_arm

    check_arm(arm)
    dtheta = check_finite_array(dtheta_degrees, argument, shape=(-1,), nonnegative=True)
    if dtheta.shape != (arm.n,):
        raise FtwInputError(
            argument, f"give {arm.n} half-widths (degrees) for {n_joint_arm(arm.n)}, got {len(dtheta)}"
        )
    half = np.radians(dtheta)
    lower, upper = arm.nominal - half, arm.nominal + half
    tol = 1e-9
    for j in range(arm.n):
        if lower[j] < arm.lower[j] - tol or upper[j] > arm.upper[j] + tol:
            lo, hi = math.degrees(arm.lower[j]), math.degrees(arm.upper[j])
            nom = math.degrees(arm.nominal[j])
            most = min(nom - lo, hi - nom)
            raise FtwInputError(
                argument,
                f"joint {j + 1}: {dtheta[j]:g} deg puts an artificial limit outside the physical "
                f"range [{lo:g}, {hi:g}] deg; allowed 0 to {most:g} deg",
            )
        if dtheta[j] > 180.0 + 1e-9:  # a joint without limits: a half-width of half a turn at most
            raise FtwInputError(
                argument, f"joint {j + 1}: {dtheta[j]:g} deg; a half-width is at most 180 deg"
            )
    return Limits(arm, np.clip(lower, arm.lower, arm.upper), np.clip(upper, arm.lower, arm.upper))


def _arm_from_mapping(data, source: str) -> Arm:
    if not isinstance(data, dict):
        raise FtwInputError(source, "expected a table of keys")
    missing = [key for key in ("links", "lower", "upper", "nominal") if key not in data]
    if missing:
        raise FtwInputError(source, f"missing key(s) {', '.join(missing)}; need links, lower, upper, nominal")
    unknown = set(data) - {"name", "links", "lower", "upper", "nominal", "failures", "tolerate"}
    if unknown:
        raise FtwInputError(source, f"unknown key(s) {', '.join(sorted(unknown))}")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise FtwInputError(source, f"name: expected a string, got {name!r}")
    try:
        return Arm.from_degrees(
            name=name,
            links=data["links"],
            lower=data["lower"],
            upper=data["upper"],
            nominal=data["nominal"],
            failures=data.get("failures"),
            tolerate=data.get("tolerate", 1),
        )
    except FtwInputError as error:
        raise FtwInputError(source, str(error)) from None
    except (TypeError, ValueError) as error:
        raise FtwInputError(source, str(error)) from None


def load_arm(path) -> Arm:
    """Read an arm from a TOML robot file (metres and degrees; see ``presets/pa10.toml``).

    Parameters
    ----------
    path : str or Path
        A TOML file with ``links`` (m), ``lower``, ``upper`` and ``nominal`` (degrees; ``inf``
        for a joint without limits), and optionally ``name`` and ``failures`` (1-based joints).

    Returns
    -------
    Arm

    Raises
    ------
    FtwInputError
        Naming the file and the key that is wrong.
    """
    path = Path(path)
    text = read_user_text(path, str(path), what="robot file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FtwInputError(str(path), f"not a valid TOML robot file ({error})") from None
    return _arm_from_mapping(data, str(path))


def preset_names() -> list[str]:
    """Names of the robots shipped with ftw."""
    folder = resources.files("ftw") / "presets"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


def preset(name: str) -> Arm:
    """A robot shipped with ftw, by name (``"pa10"``).

    Examples
    --------
    >>> preset("pa10").links.tolist()
    [0.45, 0.5, 0.45]
    """
    names = preset_names()
    if name not in names:
        hint = ""
        if str(name).endswith(".toml") or "/" in str(name) or "\\" in str(name):
            hint = " (a robot file is read with --robot-file, or ftw.load_arm in Python)"
        raise FtwInputError("robot", f"unknown preset {name!r}; choose one of {', '.join(names)}{hint}")
    text = (resources.files("ftw") / "presets" / f"{name}.toml").read_text(encoding="utf-8")
    return _arm_from_mapping(tomllib.loads(text), name)
