"""Golden exact areas (tests/data/golden_exact.json, written by tests/data/make_golden.py).

The exact method is checked three ways on about twenty designs (the paper's P1-P3, random pa10
limits, random arms, two once-hard designs):

* its areas equal the stored ones to 1e-9 m²: any change to any arc changes an area by far more;
* the stored fine-grid areas agree with the stored exact ones within a tolerance set by each
  boundary's length and the cell (a few standard deviations of the counting error), tight enough
  that leaving out the smallest Green's term of a boundary breaks it for almost every design;
* recomputing the grid gives the stored grid numbers (slow).
"""

import importlib.util
import json
import pathlib

import numpy as np
import pytest

from ftw.boundary import region_boundary
from ftw.measure.exact import exact_areas, exact_boundaries
from ftw.measure.grid import grid_areas

DATA = pathlib.Path(__file__).parent / "data"
_spec = importlib.util.spec_from_file_location("make_golden", DATA / "make_golden.py")
make_golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_golden)

GOLDEN = json.loads((DATA / "golden_exact.json").read_text(encoding="utf-8"))
DESIGNS = {d["name"]: d for d in GOLDEN["designs"]}
KEYS = make_golden.KEYS


def _boundaries(design):
    arm = make_golden.arm_of(design)
    parts = exact_boundaries(arm, np.array(design["limits"]), failures=tuple(design["failures"]))
    parts["W0max"] = region_boundary(arm, arm.physical, "W0max")
    return {key: parts[make_golden.REGION[key]] for key in KEYS}


def _tolerance(design, key):
    return make_golden.tolerance(design["boundary_length"][key], design["grid"]["cell"])


def test_the_golden_set_spans_the_intended_designs():
    names = list(DESIGNS)
    assert names[:3] == ["P1", "P2", "P3"] and len(names) >= 20
    assert sum(n.startswith("pa10-") for n in names) >= 8
    assert sum(n.startswith("random-") for n in names) >= 8
    assert sum(n.startswith("hard-") for n in names) >= 1
    assert {tuple(d["failures"]) for d in DESIGNS.values()} > {(1, 2, 3)}  # a failure subset too
    assert (
        round(DESIGNS["P2"]["exact"]["A0"], 4) == 0.9932 and round(DESIGNS["P2"]["exact"]["AF"], 4) == 0.2223
    )


@pytest.mark.parametrize("name", list(DESIGNS))
def test_exact_areas_equal_the_golden_ones(name):
    design = DESIGNS[name]
    arm = make_golden.arm_of(design)
    result = exact_areas(
        arm, np.array(design["limits"]), failures=tuple(design["failures"]), boundaries=False
    ).to_dict()
    wrong = {k: (result[k], v) for k, v in design["exact"].items() if abs(result[k] - v) > 1e-9}
    assert not wrong, wrong


def _polygon_area(boundary, count):
    total = 0.0
    for loop in boundary.loops:
        z = np.concatenate([p[:, 0] + 1j * p[:, 1] for p in (arc.points(count) for arc in loop)])
        total += 0.5 * float(np.sum((np.conj(z) * np.roll(z, -1)).imag))
    return total


@pytest.mark.parametrize("name", list(DESIGNS))
def test_golden_boundaries_enclose_their_shoelace_area(name):
    # Independent of the closed-form arc terms: the polygons through 4,000 and 8,000 points of
    # each curve, whose shortfall (~1/n²) Richardson's extrapolation removes.
    for key, boundary in _boundaries(DESIGNS[name]).items():
        coarse, fine = _polygon_area(boundary, 4000), _polygon_area(boundary, 8000)
        assert boundary.area == pytest.approx((4 * fine - coarse) / 3, abs=1e-9), key


def test_fine_grid_agrees_with_exact_within_the_boundary_tolerance():
    ratios, shares = [], []
    for design in DESIGNS.values():
        for key in KEYS:
            difference = abs(design["grid"]["areas"][key] - design["exact"][key])
            tolerance = _tolerance(design, key)
            assert difference <= tolerance, (design["name"], key, difference, tolerance)
            if design["boundary_length"][key]:
                ratios.append(difference / tolerance)
                shares.append(tolerance / design["grid"]["errors"][key])
    assert len(ratios) >= 100 and max(ratios) < 1
    # Far tighter than the grid's own mixed-cell bound, which a wrong arc could hide in: a
    # fortieth of it typically, a sixth for the shortest boundaries (0.3 m).
    assert np.median(shares) < 0.05 and max(shares) < 0.2


def test_dropping_the_smallest_arc_term_breaks_the_tolerance():
    # What the check above would catch: each boundary with its smallest Green's term left out
    # (as if that arc were lost), compared with the fine grid.
    caught, missed = 0, []
    for design in DESIGNS.values():
        for key, boundary in _boundaries(design).items():
            if not boundary.arcs:
                continue
            smallest = min(boundary.arcs, key=lambda arc: abs(arc.area))
            wrong = design["exact"][key] - smallest.area
            if abs(wrong - design["grid"]["areas"][key]) > _tolerance(design, key):
                caught += 1
            else:
                missed.append((design["name"], key, smallest.area))
    assert caught >= 100 and len(missed) <= 0.05 * (caught + len(missed)), missed
    # Every design has such a perturbation caught in most of its regions.
    per_design = {name: sum(m[0] == name for m in missed) for name in DESIGNS}
    assert max(per_design.values()) <= 2, per_design


@pytest.mark.slow
@pytest.mark.parametrize("name", ["P2", "random-3", "hard-WF-seed7-case899"])
def test_grid_recomputed_gives_the_stored_numbers(name):
    design = DESIGNS[name]
    arm = make_golden.arm_of(design)
    grid = grid_areas(
        arm,
        np.array(design["limits"]),
        resolution=design["grid"]["resolution"],
        failures=tuple(design["failures"]),
    )
    assert grid.details["cell"] == pytest.approx(design["grid"]["cell"], rel=1e-15)
    stored = design["grid"]
    for key in KEYS:
        assert grid.to_dict()[key] == pytest.approx(stored["areas"][key], rel=1e-12, abs=1e-15), key
        assert grid.errors[key] == pytest.approx(stored["errors"][key], rel=1e-12, abs=1e-15), key
