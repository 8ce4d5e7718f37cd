"""Exact area gradients from the boundary (ftw.area_gradients) against central differences."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ftw
from ftw.measure.exact import exact_areas
from ftw.measure.gradient import area_gradients
from hostile_helpers import assert_user_error, run_inprocess

STEP = np.radians(1e-4)  # the step: 1e-4 degrees


def areas_of(arm, lower, upper):
    result = exact_areas(arm, ftw.Limits(arm, lower, upper), boundaries=False)
    out = {"A0": result.A0, "AF": result.AF, "A0max": result.A0max}
    out.update({f"A{j + 1}": v for j, v in enumerate(result.Ai)})
    return out


def central(arm, limits, key):
    lower, upper = np.array(limits.lower), np.array(limits.upper)
    links = np.array(arm.links, dtype=float)
    step = 1e-6 if key.startswith("link") else STEP
    sides = []
    for sign in (1, -1):
        lo, hi, ln = lower.copy(), upper.copy(), links.copy()
        if key.startswith("link"):
            ln[int(key[4:]) - 1] += sign * step
        elif key.startswith("lower"):
            lo[int(key[5:]) - 1] += sign * step
        else:
            hi[int(key[5:]) - 1] += sign * step
        moved = ftw.Arm(arm.name, ln, arm.lower, arm.upper, arm.nominal)
        sides.append(areas_of(moved, lo, hi))
    return {area: (sides[0][area] - sides[1][area]) / (2 * step) for area in sides[0]}


def assert_matches(gradient, arm, limits, keys):
    for key in keys:
        numeric = central(arm, limits, key)
        for area, table in gradient.values.items():
            exact, fd = table[key], numeric[area]
            assert abs(exact - fd) <= 1e-5 * max(abs(fd), 1e-2), (area, key, exact, fd)


def test_table_one_design_every_limit():
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    g = area_gradients(arm, limits)
    assert g.one_sided == {}
    assert_matches(g, arm, limits, [f"{s}{j}" for s in ("lower", "upper") for j in (1, 2, 3)])
    # each Wi depends on its own joint's limits only
    assert g.values["A1"]["lower2"] == 0.0 and g.values["A2"]["upper3"] == 0.0
    assert g.values["A0"]["upper1"] == pytest.approx(0.620903, abs=1e-6)


@settings(max_examples=6, deadline=None)
@given(
    st.lists(st.floats(0.3, 0.7), min_size=3, max_size=3),
    st.lists(st.floats(8.0, 40.0), min_size=3, max_size=3),
)
def test_random_links_and_limits_with_link_derivatives(links, dtheta):
    arm = ftw.Arm.from_degrees("random", links, [-94, -143, -150], [94, 143, 150], [0, 90, 90])
    limits = ftw.symmetric_limits(arm, dtheta)
    g = area_gradients(arm, limits, links=True, check_structure=False)
    assert_matches(g, arm, limits, ["lower1", "upper2", "lower3", "link1", "link2", "link3"])


def test_a_structure_change_gives_both_one_sided_derivatives():
    # Δθ2 = Δθ3 = 45°: WF's boundary switches curves exactly here.
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [25, 45, 45])
    g = area_gradients(arm, limits)
    assert "upper2" in g.one_sided
    sides = g.one_sided["upper2"]
    h = np.radians(1e-4)
    lower, upper = np.array(limits.lower), np.array(limits.upper)
    here = areas_of(arm, lower, upper)["AF"]
    plus, minus = upper.copy(), upper.copy()
    plus[1] += h
    minus[1] -= h
    right = (areas_of(arm, lower, plus)["AF"] - here) / h
    left = (here - areas_of(arm, lower, minus)["AF"]) / h
    assert sides["right"]["AF"] == pytest.approx(right, rel=1e-3, abs=1e-6)
    assert sides["left"]["AF"] == pytest.approx(left, rel=1e-3, abs=1e-6)
    assert abs(sides["right"]["AF"] - sides["left"]["AF"]) > 0.1


def test_cli_gradient_json_per_degree(capsys):
    run = run_inprocess(
        capsys, "area", "--dtheta", "24.4", "45.1", "40.9", "--method", "exact", "--gradient", "--json"
    )
    assert run.code == 0, run.err
    out = json.loads(run.out)
    assert set(out["gradient"]) == {"A0", "AF", "A1", "A2", "A3"}
    assert out["gradient"]["A0"]["upper1"] == pytest.approx(0.620903 * np.pi / 180, rel=1e-5)
    text = run_inprocess(
        capsys, "area", "--dtheta", "24.4", "45.1", "40.9", "--method", "exact", "--gradient"
    )
    assert "gradient, m^2 per degree" in text.out


def test_cli_gradient_needs_exact(capsys):
    run = run_inprocess(capsys, "area", "--dtheta", "24.4", "45.1", "40.9", "--gradient")
    assert_user_error(run, "--gradient", "--method exact")


@pytest.mark.parametrize(
    ("links", "lower", "upper", "nominal", "dtheta"),
    [
        # a W2 corner curve ends where its two circles become tangent (square-root end): link
        # derivatives were 22 % off before the quadrature's change of variable
        (
            [0.48769, 0.60183, 0.34096],
            [-154.14, -146.23, -141.49],
            [166.05, 124.68, 123.21],
            [0, 30.74, 53.61],
            [23.43, 41.83, 16.50],
        ),
        # W3 and W2 notches bounded by circles where the elbow branches meet at a lock
        (
            [0.32906333945932836, 0.30715656835879007, 0.5319880722256378],
            [-105.2888218768, -168.0426382741, -98.5981782709],
            [126.1671030662, 121.5727837657, 108.5849180228],
            [0.0, 39.8009160006, 22.9927619328],
            [44.917, 9.5545, 24.401],
        ),
        (
            [0.5547846749285816, 0.4079146855055481, 0.31638940957447786],
            [-91.3222108423, -155.061619136, -163.0204461822],
            [138.5308620614, 148.3597248787, 133.4899993172],
            [0.0, 69.611587806, 50.5365686594],
            [5.150617509358145, 52.157235212316316, 6.84720664180054],
        ),
    ],
)
def test_link_derivatives_on_corner_ends_and_meeting_branches(links, lower, upper, nominal, dtheta):
    arm = ftw.Arm.from_degrees("hard", links, lower, upper, nominal)
    limits = ftw.symmetric_limits(arm, dtheta)
    g = area_gradients(arm, limits, links=True, check_structure=False)
    assert_matches(g, arm, limits, ["link1", "link2", "link3", "lower2", "upper3"])


@pytest.mark.parametrize(
    "make, dtheta",
    [
        (lambda: ftw.preset("planar4r"), [20, 25, 15, 27]),
        (
            lambda: ftw.Arm.from_degrees(
                "4r", [0.4, 0.35, 0.3, 0.25], [-150, -140, -150, -130], [150, 140, 150, 130], [0, 40, 50, 30]
            ),
            [20, 25, 15, 27],
        ),
    ],
)
def test_limit_gradients_of_4r_arms(make, dtheta):
    # Arcs with collinear joints add nothing of their own (their columns are parallel to the
    # turning joint's), and corner curves do not move with the artificial limits: the 3R terms
    # carry over to n joints.
    arm = make()
    limits = ftw.symmetric_limits(arm, dtheta)
    if arm.name == "planar4r":
        g = area_gradients(arm, limits)
        assert g.one_sided == {}  # no structure change within 1e-7 rad of this design
        keys = ["lower1", "upper4", "lower4"]
    else:
        g = area_gradients(arm, limits, check_structure=False)
        keys = ["upper2", "lower3"]
    assert_matches(g, arm, limits, keys)


@pytest.mark.parametrize(
    "links, lower, upper, nominal, dtheta",
    [
        (
            [0.522, 0.5232, 0.4061, 0.3143],
            [-93.88, -104.52, -113.72, -89.38],
            [83.55, 123.99, 124.72, 90.96],
            [-9.7, 3.26, 19.05, -31.37],
            [30.0, 17.22, 44.58, 7.89],
        ),
        pytest.param(  # a second arm, 20 s: the first holds both terms in the default run
            [0.2058, 0.5733, 0.2343, 0.538],
            [-111.99, -170.79, -111.12, -160.79],
            [116.79, 164.87, 110.39, 167.1],
            [-34.99, 24.62, 11.85, -14.93],
            [40.93, 13.73, 22.57, 40.91],
            marks=pytest.mark.slow,
        ),
    ],
)
def test_4r_link_gradients_with_corner_curves_and_notch_circles(links, lower, upper, nominal, dtheta):
    # Link derivatives of n-joint arms: the corner curves move with their two strata's circles
    # (the offset E of a folded stratum too), a notch circle also with its lock θ0.  Against
    # central differences of exact areas at two steps (the better of the two: at 1e-5 m the
    # areas' 1e-9 m² rounding shows, at 1e-4 m a structure change can fall inside the step).
    # Leaving out either term costs 1.7e-3 to 3e-2 relative on these designs.
    arm = ftw.Arm.from_degrees("4r", links, lower, upper, nominal)
    limits = ftw.symmetric_limits(arm, dtheta)
    parts = ftw.exact_boundaries(arm, limits)
    arcs = [arc for boundary in parts.values() for arc in boundary.arcs]
    assert any(arc.kind == "corner" for arc in arcs)
    assert any(getattr(arc.source, "notch", None) is not None for arc in arcs if arc.kind == "arc")
    gradient = area_gradients(arm, limits, links=True, check_structure=False).values
    keys = ["A0", "AF", "A1", "A2", "A3", "A4"]

    def areas(lengths):
        moved = ftw.Arm.from_degrees("4r", list(lengths), lower, upper, nominal)
        found = exact_areas(
            moved, ftw.Limits(moved, limits.lower, limits.upper), boundaries=False, partial=True
        )
        return np.array([found.A0, found.AF, *found.Ai])  # NaN where a moved design does not resolve

    for k in range(4):
        exact = np.array([gradient[key][f"link{k + 1}"] for key in keys])
        errors = []
        for step in (1e-4, 1e-5):
            plus, minus = np.array(links, dtype=float), np.array(links, dtype=float)
            plus[k] += step
            minus[k] -= step
            central_difference = (areas(plus) - areas(minus)) / (2 * step)
            errors.append(np.abs(central_difference - exact) / np.maximum(1.0, np.abs(central_difference)))
        best = np.fmin(*errors)
        assert np.isfinite(best).sum() >= 5, (k, errors)
        assert np.nanmax(best) < 2e-5, (k, errors)


def test_two_locks_are_refused():
    arm = ftw.preset("planar4r")
    two = ftw.Arm.from_degrees("two", arm.links, [-150] * 4, [150] * 4, [0, 30, 30, 30], tolerate=2)
    with pytest.raises(ftw.FtwInputError, match="^robot: tolerates 2 joints locking at once"):
        area_gradients(two, ftw.symmetric_limits(two, [20] * 4))


def test_a_bare_limits_array_in_degrees_is_named_limits():
    # Hostile review: the message named "lower", an argument the caller never gave.
    arm = ftw.preset("planar4r")
    with pytest.raises(ftw.FtwInputError, match=r"^limits: joint 1: .*\(a bare limits array is in radians\)"):
        area_gradients(arm, np.array([[-20.0, 20.0]] * 4))
