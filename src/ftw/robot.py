"""Robot model: a planar 3R arm, its physical limits, nominal configuration and failure set.

Paper Sec. II.  Interfaces take degrees and metres; everything stored here is in radians.
Joint numbers are 1-based wherever a user sees them (``failures``, TOML files, the CLI) and
0-based inside arrays.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np

from ftw._validation import FtwInputError, check_failures, check_finite_array, warn

__all__ = ["Arm", "Limits", "load_arm", "preset", "preset_names", "symmetric_limits"]

TWO_PI = 2.0 * math.pi
JOINTS = 3  # ftw models planar 3R arms
MAX_REACH = 1e6  # m: beyond this, areas of order reach² lose the digits ftw prints
PLAUSIBLE_REACH = 100.0  # m: a longer arm is more likely given in millimetres than in metres
SHORTEST_LINK = 1e-6  # of the reach: shorter links make the geometry numerically degenerate


def _degrees(radians) -> list[float]:
    """Radians as degrees for people: rounded to 1e-10 deg, so 60° does not print as 59.99999999999999."""
    return [float(v) for v in np.round(np.degrees(radians), 10)]


@dataclasses.dataclass(frozen=True, eq=False)
class Arm:
    """A planar revolute arm with three joints.

    Attributes
    ----------
    name : str
    links : (3,) float array
        Link lengths l1, l2, l3 in metres.
    lower, upper : (3,) float array
        Physical limits b_i and b̄_i in radians; ``-inf``/``inf`` for a joint without limits.
    nominal : (3,) float array
        The configuration θ* around which symmetric artificial limits are placed (radians).
    failures : tuple of int
        The failure index set F, 1-based (paper Eq. 7).
    """

    name: str
    links: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    nominal: np.ndarray
    failures: tuple[int, ...] = (1, 2, 3)

    def __post_init__(self):
        links = check_finite_array(self.links, "links", shape=(-1,))
        if links.shape != (JOINTS,):
            raise FtwInputError("links", f"ftw models planar 3R arms: give 3 lengths, got {len(links)}")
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
        lower = check_finite_array(self.lower, "lower", shape=(JOINTS,), allow_inf=True)
        upper = check_finite_array(self.upper, "upper", shape=(JOINTS,), allow_inf=True)
        if not (lower < upper).all():
            raise FtwInputError("lower", "each physical lower limit must be below its upper limit")
        finite = np.concatenate([lower[np.isfinite(lower)], upper[np.isfinite(upper)]])
        if (np.abs(finite) > TWO_PI + 1e-9).any():
            warn(
                "lower/upper: physical limits beyond ±2π rad (±360°): Arm takes radians; were they "
                "given in degrees? Use Arm.from_degrees(...)"
            )
        nominal = check_finite_array(self.nominal, "nominal", shape=(JOINTS,))
        if not ((lower <= nominal) & (nominal <= upper)).all():
            raise FtwInputError("nominal", "the nominal configuration must lie within the physical limits")
        failures = check_failures(self.failures, JOINTS)
        for field, value in [("links", links), ("lower", lower), ("upper", upper), ("nominal", nominal)]:
            value.setflags(write=False)
            object.__setattr__(self, field, value)
        object.__setattr__(self, "failures", failures)

    @classmethod
    def from_degrees(cls, name: str, links, lower, upper, nominal, failures=(1, 2, 3)) -> Arm:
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
            degrees[key] = np.radians(check_finite_array(value, key, shape=(JOINTS,), allow_inf=allow_inf))
        return cls(name, links, failures=failures, **degrees)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def reach(self) -> float:
        """Largest distance from the base the end effector can reach, l1 + l2 + l3 (m)."""
        return float(self.links.sum())

    @property
    def physical(self) -> Limits:
        """The physical limits B as a :class:`Limits`; a joint without limits spans 2π around θ*."""
        return Limits(self, self.lower, self.upper, _check=False)

    def unlimited(self, joint: int) -> bool:
        """Whether 0-based ``joint`` has a physical range of a full turn or more."""
        return bool(self.upper[joint] - self.lower[joint] >= TWO_PI)

    def with_failures(self, failures) -> Arm:
        """A copy of this arm with another failure index set (1-based)."""
        return dataclasses.replace(self, failures=check_failures(failures, self.n))

    def to_dict(self) -> dict:
        """The arm in the units of its robot file (metres and degrees)."""
        return {
            "name": self.name,
            "links": self.links.tolist(),
            "lower": _degrees(self.lower),
            "upper": _degrees(self.upper),
            "nominal": _degrees(self.nominal),
            "failures": list(self.failures),
        }

    def __repr__(self) -> str:
        d = self.to_dict()
        return (
            f"Arm.from_degrees(name={d['name']!r}, links={d['links']}, lower={d['lower']}, "
            f"upper={d['upper']}, nominal={d['nominal']}, failures={tuple(d['failures'])})"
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
            lower = check_finite_array(lower, "lower", shape=(JOINTS,))
            upper = check_finite_array(upper, "upper", shape=(JOINTS,))
            if not (lower <= upper).all():
                raise FtwInputError("limits", "each artificial lower limit must not exceed its upper limit")
            tol = 1e-9
            for j in range(3):
                if lower[j] < self.arm.lower[j] - tol or upper[j] > self.arm.upper[j] + tol:
                    raise FtwInputError(
                        "limits",
                        f"joint {j + 1}: [{math.degrees(lower[j]):g}, {math.degrees(upper[j]):g}] deg "
                        f"leaves the physical range [{math.degrees(self.arm.lower[j]):g}, "
                        f"{math.degrees(self.arm.upper[j]):g}] deg",
                    )
                if upper[j] - lower[j] > TWO_PI:
                    raise FtwInputError("limits", f"joint {j + 1}: an artificial range is at most 360 deg")
        else:
            # Physical limits of an unlimited joint: one full turn centred on θ*.
            for j in range(3):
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
        lower = check_finite_array(lower, "lower", shape=(JOINTS,))
        upper = check_finite_array(upper, "upper", shape=(JOINTS,))
        return cls(arm, np.radians(lower), np.radians(upper))

    @property
    def array(self) -> np.ndarray:
        """(3, 2) array of [lower, upper] per joint, radians."""
        return np.stack([self.lower, self.upper], axis=1)

    @property
    def dtheta(self) -> np.ndarray | None:
        """(3,) half-widths Δθ (radians) when the limits are symmetric about θ*, else None."""
        below = self.arm.nominal - self.lower
        above = self.upper - self.arm.nominal
        return below if np.allclose(below, above, atol=1e-12) else None

    def to_dict(self) -> dict:
        """Limits in degrees, with ``dtheta`` where symmetric."""
        out = {"lower": _degrees(self.lower), "upper": _degrees(self.upper)}
        dtheta = self.dtheta
        out["dtheta"] = None if dtheta is None else _degrees(dtheta)
        return out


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
    dtheta = check_finite_array(dtheta_degrees, argument, shape=(JOINTS,), nonnegative=True)
    half = np.radians(dtheta)
    lower, upper = arm.nominal - half, arm.nominal + half
    tol = 1e-9
    for j in range(3):
        if lower[j] < arm.lower[j] - tol or upper[j] > arm.upper[j] + tol:
            lo, hi = math.degrees(arm.lower[j]), math.degrees(arm.upper[j])
            nom = math.degrees(arm.nominal[j])
            most = min(nom - lo, hi - nom)
            raise FtwInputError(
                argument,
                f"joint {j + 1}: {dtheta[j]:g} deg puts an artificial limit outside the physical "
                f"range [{lo:g}, {hi:g}] deg; allowed 0 to {most:g} deg",
            )
    return Limits(arm, np.clip(lower, arm.lower, arm.upper), np.clip(upper, arm.lower, arm.upper))


def _arm_from_mapping(data, source: str) -> Arm:
    if not isinstance(data, dict):
        raise FtwInputError(source, "expected a table of keys")
    missing = [key for key in ("links", "lower", "upper", "nominal") if key not in data]
    if missing:
        raise FtwInputError(source, f"missing key(s) {', '.join(missing)}; need links, lower, upper, nominal")
    unknown = set(data) - {"name", "links", "lower", "upper", "nominal", "failures"}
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
            failures=data.get("failures", (1, 2, 3)),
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
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise FtwInputError(str(path), f"cannot read robot file ({error.__class__.__name__})") from None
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
        raise FtwInputError("robot", f"unknown preset {name!r}; choose one of {', '.join(names)}")
    text = (resources.files("ftw") / "presets" / f"{name}.toml").read_text(encoding="utf-8")
    return _arm_from_mapping(tomllib.loads(text), name)
