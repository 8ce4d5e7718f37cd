"""The areas of one design, whichever method computed them."""

from __future__ import annotations

import dataclasses

import numpy as np

from ftw.membership import region_name

__all__ = ["Areas", "set_key", "set_keys"]


def _ratio(numerator: float, denominator: float) -> float:
    return float(numerator / denominator) if denominator > 0 else float("nan")


def set_key(joints) -> str:
    """The area key of a failure set: ``"A"`` and its 1-based joints in increasing order (``"A13"``)."""
    return "A" + region_name(joints)[1:]


def set_keys(arm, failures=None) -> list[str]:
    """The area key of each failure set of the arm's tolerance (``arm.failure_sets`` order; none for one)."""
    return [set_key(joints) for joints in arm.failure_sets(failures)] if arm.tolerate > 1 else []


def _or_none(value: float):
    """JSON has no NaN: an undefined ratio is null."""
    return None if value != value else value


@dataclasses.dataclass(frozen=True)
class Areas:
    """Workspace areas of one design, m² (paper Sec. II, Table I).

    Attributes
    ----------
    A0, AF, A0max : float
        Areas of W0, WF and of W0 with physical limits only.
    Ai : (n,) tuple of float
        Areas of W1 ... Wn (Eq. 6), each on its own (not intersected with W0).
    sets : dict
        With a tolerance k >= 2: the area of each W_S (S ⊆ F, |S| = k), keyed ``"A" + joints``
        (``"A13"``); empty otherwise.
    method : str
        ``"grid"`` or ``"exact"``.
    errors : dict
        Error estimate (m²) per area for the grid method, zeros for the exact one.
    details : dict
        Method-specific extras (resolution and cell size; boundary loops).
    """

    A0: float
    AF: float
    A0max: float
    Ai: tuple[float, ...]
    method: str
    errors: dict = dataclasses.field(default_factory=dict)
    details: dict = dataclasses.field(default_factory=dict)
    sets: dict = dataclasses.field(default_factory=dict)

    @property
    def A0_over_A0max(self) -> float:
        """Normalised pre-failure area A0/A0max (the paper's first objective)."""
        return _ratio(self.A0, self.A0max)

    @property
    def AF_over_A0(self) -> float:
        """Normalised failure-tolerant area AF/A0 (the second objective); NaN (undefined) where A0 = 0."""
        return _ratio(self.AF, self.A0)

    def to_dict(self) -> dict:
        """Plain JSON-ready dict with the keys the command line prints."""
        out = {
            "A0": self.A0,
            "AF": self.AF,
            "A0max": self.A0max,
            **{f"A{j + 1}": area for j, area in enumerate(self.Ai)},
            **self.sets,
            "A0_over_A0max": _or_none(self.A0_over_A0max),
            "AF_over_A0": _or_none(self.AF_over_A0),
            "method": self.method,
        }
        if self.errors:
            out["errors"] = {k: float(v) for k, v in self.errors.items()}
        out.update(self.details)
        return out

    def as_array(self) -> np.ndarray:
        """(n + 5,) array: A0, AF, A1 ... An, A0max, A0/A0max, AF/A0."""
        return np.array([self.A0, self.AF, *self.Ai, self.A0max, self.A0_over_A0max, self.AF_over_A0])
