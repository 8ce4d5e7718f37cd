"""Where the combinatorics of the exact boundaries change along a path of designs (Sec. IV, Fig. 4).

Sec. IV claims that the boundary curves of W0 and WF do not change from P1 to P3.  This module
tests such claims: it walks a piecewise-linear path through given Δθ, computes each design's
boundary *signature* (per loop, the cyclic sequence of conditions), and bisects between samples
wherever the signature changes, naming the curves that appear or vanish.
"""

from __future__ import annotations

import dataclasses
from collections import Counter

import numpy as np

from ftw._validation import FtwInputError, check_arm, check_finite_array, check_integer
from ftw.boundary import BoundaryError
from ftw.measure.exact import exact_a0max, exact_boundaries
from ftw.membership import failure_set
from ftw.robot import Arm, symmetric_limits

__all__ = ["PAPER_SEGMENT", "StructureChange", "SegmentReport", "boundary_changes", "check_segment_arm"]

PAPER_SEGMENT = ([23.3, 44.2, 39.9], [24.4, 45.1, 40.9], [29.9, 50.6, 46.8])  # P1, P2, P3


@dataclasses.dataclass(frozen=True)
class StructureChange:
    """A change of one region's boundary between two nearby designs on the path."""

    region: str
    before: np.ndarray  # Δθ (degrees) just before the change
    after: np.ndarray  # and just after
    appeared: tuple[str, ...]
    vanished: tuple[str, ...]

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "region": self.region,
            "dtheta_before": self.before.tolist(),
            "dtheta_after": self.after.tolist(),
            "appeared": list(self.appeared),
            "vanished": list(self.vanished),
        }


@dataclasses.dataclass
class SegmentReport:
    """Exact areas along the path and the structure changes found on it."""

    parameter: np.ndarray  # (k,) position along the path, 0 at the first point, 1 at the last
    designs: np.ndarray  # (k, 3) Δθ, degrees
    areas: np.ndarray  # (k, 2) A0, AF
    A0max: float
    changes: list
    signatures: dict  # region -> list of curve counts per sample
    arm: Arm = None
    through: np.ndarray = None

    @property
    def objectives(self) -> np.ndarray:
        """(k, 2) A0/A0max and AF/A0 along the path."""
        return np.stack([self.areas[:, 0] / self.A0max, self.areas[:, 1] / self.areas[:, 0]], axis=1)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "A0max": self.A0max,
            "samples": [
                {"t": float(t), "dtheta": d.tolist(), "A0": float(a[0]), "AF": float(a[1])}
                for t, d, a in zip(self.parameter, self.designs, self.areas, strict=True)
            ],
            "changes": [c.to_dict() for c in self.changes],
        }


def _path(points):
    points = np.asarray(points, dtype=float)
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cumulative = np.r_[0, np.cumsum(lengths)] / lengths.sum()

    def at(t):
        k = min(np.searchsorted(cumulative, t, side="right") - 1, len(points) - 2)
        local = (t - cumulative[k]) / (cumulative[k + 1] - cumulative[k])
        return points[k] + local * (points[k + 1] - points[k])

    return at


def _signatures(arm, dtheta, regions, failures):
    parts = exact_boundaries(arm, symmetric_limits(arm, dtheta), failures=failures)
    return {r: parts[r].signature for r in regions}, parts


def check_segment_arm(arm: Arm) -> None:
    """Refuse an arm :func:`boundary_changes` cannot check: bad input (exit 2), not an unresolved design."""
    check_arm(arm)
    if arm.n != 3:
        raise FtwInputError(
            "robot", f"the boundary-change check is implemented for 3-joint arms; this arm has {arm.n}"
        )


def boundary_changes(
    arm: Arm,
    through=PAPER_SEGMENT,
    *,
    samples: int = 61,
    regions=("W0", "WF"),
    failures=None,
    tolerance=1e-4,
    argument: str = "through",
) -> SegmentReport:
    """Find where the boundaries of ``regions`` change along the path ``through`` (Δθ, degrees).

    Parameters
    ----------
    through : sequence of (3,) Δθ
        The path's corners, default P1, P2, P3 of Table I.
    samples : int, keyword-only
        Designs evaluated along the path before bisection.
    tolerance : float, keyword-only
        Bisection stops when the two designs differ by less than this (degrees).
    argument : str, keyword-only
        The name errors in ``through`` are reported under.

    Returns
    -------
    SegmentReport
    """
    check_segment_arm(arm)
    failures = failure_set(arm, failures)
    samples = check_integer(samples, "samples", minimum=2)
    corners = check_finite_array(through, argument, shape=(-1, 3), nonnegative=True)
    if len(corners) < 2:
        raise FtwInputError(argument, "give at least two designs (three numbers each)")
    for corner in corners:
        symmetric_limits(arm, corner, argument=argument)
    for k in range(len(corners) - 1):
        if np.allclose(corners[k], corners[k + 1], rtol=0, atol=1e-12):
            raise FtwInputError(argument, f"designs {k + 1} and {k + 2} are the same; give distinct corners")
    at = _path(corners)
    t = np.linspace(0.0, 1.0, samples)
    designs = np.array([at(v) for v in t])
    sig, areas = [], []
    for d in designs:
        s, parts = _signatures(arm, d, regions, failures)
        sig.append(s)
        areas.append([parts["W0"].area, parts["WF"].area])
    changes = []
    scale = np.linalg.norm(designs[-1] - designs[0])
    for k in range(samples - 1):
        for region in regions:
            if sig[k][region] == sig[k + 1][region]:
                continue
            lo, hi = t[k], t[k + 1]
            s_lo, s_hi = sig[k][region], sig[k + 1][region]
            while (hi - lo) * scale > tolerance:
                mid = 0.5 * (lo + hi)
                try:
                    s_mid = _signatures(arm, at(mid), (region,), failures)[0][region]
                except BoundaryError:
                    break
                if s_mid == s_lo:
                    lo = mid
                else:
                    hi, s_hi = mid, s_mid
            appeared = tuple(sorted((Counter(s_hi) - Counter(s_lo)).elements()))
            vanished = tuple(sorted((Counter(s_lo) - Counter(s_hi)).elements()))
            changes.append(StructureChange(region, at(lo), at(hi), appeared, vanished))
    counts = {r: [len(s[r]) for s in sig] for r in regions}
    return SegmentReport(
        t, designs, np.array(areas), exact_a0max(arm), changes, counts, arm, np.asarray(through, dtype=float)
    )
