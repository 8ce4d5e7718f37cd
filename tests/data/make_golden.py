"""Regenerate ``tests/data/golden_exact.json``: exact and fine-grid areas of about twenty designs.

Run from the repository root (it takes several minutes: one fine grid per design)::

    python tests/data/make_golden.py [--resolution 1600] [--out tests/data/golden_exact.json]

The designs are drawn from fixed seeds, so a rerun writes the same file unless the library's
numbers change.  Stored per design: the arm and limits (radians, full precision), the failure set,
the exact areas (``exact_areas(..., boundaries=False)``), the length of each region's boundary
(metres, for the test tolerance) and the grid areas at ``--resolution`` with their error bounds.

While generating, every exact area is checked against the fine grid: the difference must lie far
inside the grid's mixed-cell error bound (a tenth of it) and inside the statistical tolerance of
``tests/test_golden.py`` (:func:`tolerance`).  A design that fails either check stops the run
with the numbers; nothing is stored silently.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ftw.boundary import BoundaryError, region_boundary
from ftw.measure.exact import exact_areas, exact_boundaries
from ftw.measure.grid import grid_areas
from ftw.robot import Arm, Limits, preset, symmetric_limits

HERE = Path(__file__).parent
KEYS = ("A0", "AF", "A1", "A2", "A3", "A0max")
REGION = {"A0": "W0", "AF": "WF", "A1": "W1", "A2": "W2", "A3": "W3", "A0max": "W0max"}
# Tolerance on |grid - exact| (see tolerance()): this many standard deviations of the
# cell-counting error of a boundary of length L on cells of edge h.
SIGMAS = 6.0
# The generator asks |grid - exact| to be within the tolerance and at most this share of the
# grid's own (mixed-cell) bound.
BOUND_SHARE = 0.1


def tolerance(length: float, cell: float) -> float:
    """Tolerance on |grid area - exact area| for a boundary of ``length`` m on cells of ``cell`` m.

    A boundary of length L crosses about (4/π) L/h cells of edge h; counting a crossed cell by
    its centre is wrong by at most h² either way, about uniformly, and the errors of cells along
    a curved boundary are nearly independent.  Their sum has a standard deviation of about
    h² √(L/h · 4/π / 12) ≈ 0.33 √(L h³), far below the mixed-cell bound (≈ L h) that
    ``grid_areas`` reports.  The tolerance is ``SIGMAS`` such deviations.
    """
    return SIGMAS * math.sqrt(4 / math.pi / 12) * math.sqrt(length * cell**3)


def boundary_length(boundary) -> float:
    """Length of a boundary (m): circular arcs exactly, corner curves as fine polylines."""
    total = 0.0
    for arc in boundary.arcs:
        if arc.kind == "arc":
            total += arc.radius * abs(arc.end - arc.start)
        else:
            points = arc.points(4097)
            total += float(np.abs(np.diff(points[:, 0] + 1j * points[:, 1])).sum())
    return total


def _arm_dict(arm: Arm) -> dict:
    return {
        "links": arm.links.tolist(),
        "lower": arm.lower.tolist(),
        "upper": arm.upper.tolist(),
        "nominal": arm.nominal.tolist(),
    }


def _design(name, source, arm, limits, failures=None):
    limits = limits.array if isinstance(limits, Limits) else np.asarray(limits, dtype=float)
    return {
        "name": name,
        "source": source,
        "arm": _arm_dict(arm),
        "limits": limits.tolist(),
        "failures": list(arm.failures if failures is None else failures),
    }


def arm_of(design) -> Arm:
    """The :class:`Arm` of a stored design."""
    a = design["arm"]
    return Arm(
        design["name"],
        np.array(a["links"]),
        np.array(a["lower"]),
        np.array(a["upper"]),
        np.array(a["nominal"]),
    )


def _areas(arm, limits, failures):
    try:
        return exact_areas(arm, limits, failures=failures, boundaries=False)
    except BoundaryError:
        return None


def designs() -> tuple[list[dict], list[str]]:
    """The golden designs and the random draws skipped (unresolved, or an unwanted empty WF)."""
    pa10 = preset("pa10")
    out = [
        _design(name, f"paper Table I, Δθ = {dtheta} deg", pa10, symmetric_limits(pa10, dtheta))
        for name, dtheta in (
            ("P1", [23.3, 44.2, 39.9]),
            ("P2", [24.4, 45.1, 40.9]),
            ("P3", [29.9, 50.6, 46.8]),
        )
    ]
    skipped = []
    rng = np.random.default_rng(20240611)
    physical = pa10.physical.array
    most = np.minimum(pa10.nominal - physical[:, 0], physical[:, 1] - pa10.nominal)
    while len(out) < 3 + 8:
        k = len(out) - 3
        if k < 4:
            # Symmetric, anywhere in the range the physical limits allow.
            dtheta = rng.uniform(0.03, 0.97, 3) * np.degrees(most)
            limits = symmetric_limits(pa10, dtheta)
            name, failures = f"pa10-sym-{k}", None
        else:
            # Asymmetric: a random width and position of each range inside the physical one.
            span = physical[:, 1] - physical[:, 0]
            width = rng.uniform(0.05, 0.6, 3) * span
            low = physical[:, 0] + rng.random(3) * (span - width)
            limits = Limits(pa10, low, low + width)
            name, failures = f"pa10-asym-{k - 4}", ((2, 3) if k == 7 else None)
        if _areas(pa10, limits, failures) is not None:
            out.append(_design(name, "pa10, random (seed 20240611)", pa10, limits, failures))
        else:
            skipped.append(f"{name}, unresolved: {limits.array.tolist()}")
    rng = np.random.default_rng(7071)
    while len(out) < 11 + 8:
        k = len(out) - 11
        links = rng.uniform(0.2, 1.0, 3)
        spans = np.radians(rng.uniform(60, 170, 3))
        lower, upper = -spans, spans
        nominal = lower + rng.uniform(0.1, 0.9, 3) * (upper - lower)
        arm = Arm(f"random-{k}", links, lower, upper, nominal)
        if k % 2 == 0:
            half = rng.uniform(0.2, 0.95, 3) * np.minimum(nominal - lower, upper - nominal)
            limits = Limits(arm, nominal - half, nominal + half)
        else:
            limits = Limits(
                arm,
                nominal - rng.uniform(0.05, 0.95, 3) * (nominal - lower),
                nominal + rng.uniform(0.05, 0.95, 3) * (upper - nominal),
            )
        failures = (1,) if k == 5 else None
        found = _areas(arm, limits, failures)
        # Most random arms have an empty WF (W1 is empty once l1 > l2 + l3, say): all but the
        # last two are drawn again until WF is not, so that AF is tested on other arms too.
        if found is not None and (found.AF > 0 or k >= 6):
            out.append(_design(f"random-{k}", "random arm (seed 7071)", arm, limits, failures))
        else:
            why = "unresolved" if found is None else "empty WF"
            skipped.append(f"random-{k}, {why}: {_arm_dict(arm)} {limits.array.tolist()}")
    hard = json.loads((HERE / "hard_designs.json").read_text())["designs"]
    for entry in (hard[0], hard[-1]):
        arm = Arm(
            "hard",
            np.array(entry["links"]),
            np.array(entry["lower"]),
            np.array(entry["upper"]),
            np.array(entry["nominal"]),
        )
        tag = entry["found"].removeprefix("random search ").strip("()").replace(", ", "-").replace(" ", "")
        out.append(
            _design(
                f"hard-{entry['region']}-{tag}", f"hard_designs.json, {entry['found']}", arm, entry["limits"]
            )
        )
    return out, skipped


def measure(design, resolution: int) -> dict:
    """Exact areas, boundary lengths and grid areas of one design (the stored record)."""
    arm = arm_of(design)
    limits = np.array(design["limits"])
    failures = tuple(design["failures"])
    exact = exact_areas(arm, limits, failures=failures, boundaries=False).to_dict()
    parts = exact_boundaries(arm, limits, failures=failures)
    parts["W0max"] = region_boundary(arm, arm.physical, "W0max")
    grid = grid_areas(arm, limits, resolution=resolution, failures=failures)
    g = grid.to_dict()
    return {
        **design,
        "exact": {k: exact[k] for k in KEYS},
        "boundary_length": {k: boundary_length(parts[REGION[k]]) for k in KEYS},
        "grid": {
            "resolution": grid.details["resolution"],
            "cell": grid.details["cell"],
            "areas": {k: g[k] for k in KEYS},
            "errors": {k: float(grid.errors[k]) for k in KEYS},
        },
    }


def check(record) -> list[dict]:
    """Per area: |grid - exact| against the grid's bound and the test tolerance."""
    rows = []
    cell = record["grid"]["cell"]
    for k in KEYS:
        difference = abs(record["grid"]["areas"][k] - record["exact"][k])
        rows.append(
            {
                "design": record["name"],
                "area": k,
                "difference": difference,
                "bound": record["grid"]["errors"][k],
                "tolerance": tolerance(record["boundary_length"][k], cell),
            }
        )
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=1600)
    parser.add_argument("--out", type=Path, default=HERE / "golden_exact.json")
    parser.add_argument("--keep", action="store_true", help="write the file even if a design disagrees")
    args = parser.parse_args(argv)
    chosen, skipped = designs()
    for line in skipped:
        print("skipped", line, file=sys.stderr)
    records, rows = [], []
    for design in chosen:
        start = time.perf_counter()
        record = measure(design, args.resolution)
        records.append(record)
        rows += check(record)
        worst = max(check(record), key=lambda r: r["difference"] / max(r["tolerance"], 1e-300))
        print(
            f"{design['name']:>22}: {time.perf_counter() - start:5.1f} s; worst {worst['area']}: "
            f"|grid - exact| = {worst['difference']:.2e} m², {worst['difference'] / worst['tolerance']:.3f} "
            f"of the tolerance, {worst['difference'] / max(worst['bound'], 1e-300):.3f} of the bound",
            file=sys.stderr,
        )
    bad = [
        r
        for r in rows
        if r["difference"] > r["tolerance"] or r["difference"] > BOUND_SHARE * r["bound"] + 1e-12
    ]
    by_bound = max(rows, key=lambda r: r["difference"] / max(r["bound"], 1e-300))
    by_tolerance = max(rows, key=lambda r: r["difference"] / max(r["tolerance"], 1e-300))
    largest = max(rows, key=lambda r: r["difference"])
    print(
        f"worst |grid - exact| / grid bound: {by_bound['difference'] / max(by_bound['bound'], 1e-300):.4f} "
        f"({by_bound['design']} {by_bound['area']})\n"
        f"worst |grid - exact| / tolerance: "
        f"{by_tolerance['difference'] / max(by_tolerance['tolerance'], 1e-300):.4f} "
        f"({by_tolerance['design']} {by_tolerance['area']})\n"
        f"largest |grid - exact|: {largest['difference']:.3e} m² ({largest['design']} {largest['area']})",
        file=sys.stderr,
    )
    for r in bad:
        print("DISAGREES:", r, file=sys.stderr)
    if bad and not args.keep:
        return 1
    document = {
        "description": (
            "Exact areas (m², full precision) of designs spanning the paper's points, random pa10 limits, "
            "random arms and hard designs, beside grid areas at a fine resolution with their mixed-cell "
            "error bounds and each region's boundary length (m). Angles in radians. Written by "
            "tests/data/make_golden.py; checked by tests/test_golden.py."
        ),
        "resolution": args.resolution,
        "sigmas": SIGMAS,
        "designs": records,
    }
    args.out.write_text(json.dumps(document, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"wrote {args.out} ({len(records)} designs)", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
