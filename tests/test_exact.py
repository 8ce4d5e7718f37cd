import itertools
import json
import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ftw
import ftw.boundary.pieces as pieces_module
from common import (
    PA10,
    TABLE_I,
    annulus_area,
    free_first_joint_annulus,
    free_first_joint_arm,
    limits_deg,
    unlimited_arm,
)
from ftw.boundary import BoundaryError, arc_area_term, region_boundary
from ftw.kinematics import forward
from ftw.measure import areas, grid_areas
from ftw.measure.exact import curve_a_area, curve_s_area, exact_areas, exact_boundaries, resolved_boundaries
from ftw.robot import Arm, symmetric_limits


@pytest.mark.parametrize("name", ["P1", "P2", "P3"])
def test_table_i_a0_to_every_printed_digit(name):
    dtheta, a0, *_ = TABLE_I[name]
    assert round(exact_areas(PA10, symmetric_limits(PA10, dtheta)).A0, 4) == a0


def test_table_i_af_of_p2_to_every_printed_digit():
    assert round(exact_areas(PA10, symmetric_limits(PA10, TABLE_I["P2"][0])).AF, 4) == 0.2223


def test_curve_a_closed_form_and_eq16_as_printed():
    dtheta = TABLE_I["P2"][0]
    parts = exact_boundaries(PA10, symmetric_limits(PA10, dtheta))
    d1, d3 = np.radians([dtheta[0], 90 - dtheta[2]])
    (arc,) = [a for a in parts["W0"].arcs if a.joint == 2 and np.allclose([a.fixed[1], a.fixed[3]], [d1, d3])]
    assert arc.conditions == ("q1 = a\u03041", "q3 = a\u03323")  # ā1 and a̲3
    assert arc.area == pytest.approx(curve_a_area(PA10, dtheta), abs=1e-12)
    l1, l2, l3 = PA10.links
    d1, d2, d3 = np.radians(dtheta)
    eq16 = 0.5 * (
        np.pi * (l2**2 + l3**2) + 2 * np.pi * l2 * l3 * np.sin(d3) - 2 * l1 * l3 * np.sin(d2) * np.cos(d3)
    )
    assert abs(eq16 - arc.area) > 0.1  # Eq. (16) as printed is not the integral over curve a
    # ...but it is for Δθ2 = 90°, where the range 2Δθ2 of θ2 equals π.
    assert curve_a_area(PA10, [d1, 90, np.degrees(d3)]) == pytest.approx(
        0.5 * (np.pi * (l2**2 + l3**2) + 2 * np.pi * l2 * l3 * np.sin(d3) - 2 * l1 * l3 * np.cos(d3))
    )


def test_curve_s_of_eq19_integrated_by_hand():
    dtheta = TABLE_I["P2"][0]
    l1, l2, l3 = PA10.links
    b1, b2 = PA10.lower[0], PA10.upper[1]
    q3 = np.radians(90 - dtheta[2])
    reach = l1 + l2 * np.exp(1j * b2) + l3 * np.exp(1j * (b2 + q3))
    start = -np.radians(dtheta[0]) + np.angle(reach)
    term = arc_area_term(0j, abs(reach), start, b1 + np.angle(reach))
    assert term == pytest.approx(curve_s_area(PA10, dtheta), abs=1e-12)


def test_unlimited_arm_exact_annulus():
    arm = unlimited_arm((1.0, 0.4, 0.3))
    result = exact_areas(arm, limits_deg(arm, [-180] * 3, [180] * 3))
    assert result.A0 == pytest.approx(annulus_area(1.7, 0.3), abs=1e-12)
    assert result.A0max == pytest.approx(annulus_area(1.7, 0.3), abs=1e-12)
    assert result.AF == 0


def test_free_first_joint_exact_annulus():
    arm = free_first_joint_arm()
    result = exact_areas(arm, limits_deg(arm, [-180, 30, 20], [180, 60, 50]))
    assert result.A0 == pytest.approx(free_first_joint_annulus(arm, (30, 60), (20, 50)), abs=1e-12)


def _shoelace(boundary, count):
    """Area enclosed by a boundary's loops, as polygons through ``count`` points of each curve."""
    total = 0.0
    for loop in boundary.loops:
        z = np.concatenate([p[:, 0] + 1j * p[:, 1] for p in (arc.points(count) for arc in loop)])
        total += 0.5 * float(np.sum((np.conj(z) * np.roll(z, -1)).imag))
    return total


def test_loops_are_closed_chains_of_arcs():
    parts = exact_boundaries(PA10, symmetric_limits(PA10, TABLE_I["P2"][0]))
    for name, part in parts.items():
        assert part.loops, name
        for loop in part.loops:
            ends = [arc.points(2) for arc in loop]
            for previous, following in zip(ends, ends[1:] + ends[:1], strict=True):
                assert np.allclose(previous[-1], following[0], atol=1e-7), name
        # The Green's terms summed in closed form against the shoelace area of the loops traced
        # densely (4,000 points a curve; the inscribed polygons lose ~1e-7 m² in all).
        assert part.area == pytest.approx(_shoelace(part, 4000), abs=3e-7), name
    # The circular arcs are images of configurations with the stated joints fixed.
    for arc in parts["W0"].arcs:
        q = np.array([arc.fixed.get(j, arc.start) for j in (1, 2, 3)])
        assert np.allclose(forward(PA10, q), arc.points(2)[0], atol=1e-12)


def test_empty_wf_and_limits_at_physical_bounds():
    wide = exact_areas(PA10, symmetric_limits(PA10, [90, 50, 60]))
    assert wide.AF == 0 and wide.details["boundary"]["WF"] == []
    edge = symmetric_limits(PA10, [94, 53, 60])
    exact = exact_areas(PA10, edge)
    grid = grid_areas(PA10, edge, resolution=200)
    assert abs(exact.A0 - grid.A0) <= grid.errors["A0"]
    assert exact.A0 <= exact.A0max + 1e-9


def _check_against_grid(arm, limits):
    exact = areas(arm, limits, method="exact").to_dict()
    for resolution in (160, 640):
        # A sliver thinner than a cell is invisible to the coarse grid (its bound is then 0):
        # such a disagreement must vanish on a grid four times finer.
        grid = grid_areas(arm, limits, resolution=resolution)
        bad = [
            k
            for k in ("A0", "AF", "A1", "A2", "A3", "A0max")
            if abs(exact[k] - grid.to_dict()[k]) > grid.errors[k] + 1e-12
        ]
        if not bad:
            break
    assert not bad, [(k, exact[k], grid.to_dict()[k], grid.errors[k]) for k in bad]
    assert exact["AF"] <= exact["A0"] + 1e-12 <= exact["A0max"] + 2e-12


@settings(max_examples=6)
@given(st.tuples(st.floats(3, 90), st.floats(3, 50), st.floats(3, 60)))
def test_exact_agrees_with_grid_on_random_designs(dtheta):
    _check_against_grid(PA10, symmetric_limits(PA10, dtheta))


@settings(max_examples=5)
@given(
    st.tuples(st.floats(0.2, 1.0), st.floats(0.2, 1.0), st.floats(0.2, 1.0)),
    st.tuples(st.floats(60, 170), st.floats(60, 170), st.floats(60, 170)),
    st.tuples(st.floats(0.1, 0.9), st.floats(0.1, 0.9), st.floats(0.1, 0.9)),
)
def test_exact_agrees_with_grid_on_random_arms(links, spans, fractions):
    spans = np.radians(spans)
    lower, upper = -spans, spans
    nominal = lower + np.array(fractions) * (upper - lower)
    arm = Arm("random", np.array(links), lower, upper, nominal)
    half = 0.5 * np.minimum(nominal - lower, upper - nominal)
    # Never a wrong number: either the exact areas agree with the grid, or the design is
    # reported as unresolved.
    try:
        _check_against_grid(arm, np.stack([nominal - half, nominal + half], axis=1))
    except BoundaryError:
        pass


def test_outstretched_nominal_with_equal_links():
    # Found by the property test above: equal links, θ* = 0 (the arm straight, a singular
    # configuration) and limits symmetric about it.  W3's boundary then has circles that touch
    # tangentially, which rounding used to split into two points with a sliver between them.
    arm = Arm("straight", np.ones(3), np.radians([-60.0] * 3), np.radians([60.0] * 3), np.zeros(3))
    _check_against_grid(arm, np.radians([[-30.0, 30.0]] * 3))


def test_wi_cache_gives_the_same_boundaries():
    import importlib

    exact = importlib.import_module("ftw.measure.exact")
    limits = symmetric_limits(PA10, TABLE_I["P2"][0])
    first = exact_areas(PA10, limits, boundaries=False)
    exact._WI_CACHE.clear()
    again = exact_areas(PA10, limits, boundaries=False)
    assert first.Ai == again.Ai and first.AF == again.AF
    # W2 depends only on [a2, ā2]: another Δθ1, Δθ3 reuses it.
    other = exact_areas(PA10, symmetric_limits(PA10, [10, TABLE_I["P2"][0][1], 20]), boundaries=False)
    assert other.Ai[1] == first.Ai[1]


@pytest.mark.parametrize(
    "dtheta",
    [
        # W1: found by a fresh random run of the property test above.
        pytest.param([53.65625, 3.0, 3.0], id="W1-at-53.65625"),
        # W3: every design of the 1° lattice with Δθ3 = 11° failed.  At q3 = a̲3 = 79° the
        # physical limit q2 = b̄2 = 143° lies 4e-8 m from the folded singular circle.
        pytest.param([5.0, 5.0, 11.0], id="W3-at-11"),
    ],
)
def test_curves_closer_than_the_probe_distance(dtheta):
    # Two candidate curves 4e-8 m apart used to be probed 1.4e-7 m either side, so both were
    # taken as boundary and the loops did not close; the probe now stays closer than the
    # nearest other curve.
    _check_against_grid(PA10, symmetric_limits(PA10, dtheta))


def test_corner_curve_touching_an_envelope_circle():
    # Found by a random-arm search: W2's corner curve (q1 = b̲1 on one elbow branch, q3 = b̲3 on
    # the other) touches the circle q1 = b̲1, θ3 = 0 (the envelope of the q1 = b̲1 slice arcs)
    # and the boundary turns from one to the other there.  Neither curve used to be cut at the
    # touching point, so each was judged boundary or not as a whole.
    arm = Arm(
        "touching",
        np.array([0.472, 0.417, 0.962]),
        np.radians([-108.9, -167.8, -116.7]),
        np.radians([108.9, 167.8, 116.7]),
        np.radians([3.7, 106.5, 45.3]),
    )
    _check_against_grid(arm, np.radians([[-29.0, 36.4], [91.6, 121.3], [13.6, 77.1]]))


def test_vertex_gaps_do_not_bias_the_area(monkeypatch):
    # Crossings computed twice land a few 1e-8 m apart; the chords closing those gaps are part
    # of the area.  Without them, the extra cut where W2's corner curve touches a circle (found
    # to 4e-8 rad) moved P2's A2 by 8e-9 m²; with them, the cut changes nothing.
    limits = symmetric_limits(PA10, TABLE_I["P2"][0])
    with_cut = region_boundary(PA10, limits, "W2")
    monkeypatch.setattr(pieces_module, "_TOUCH", 0.0)
    without_cut = region_boundary(PA10, limits, "W2")
    assert with_cut.area == pytest.approx(without_cut.area, abs=1e-13)
    assert abs(with_cut.area - sum(arc.area for arc in with_cut.arcs)) < 1e-7


def _hard_designs():
    path = pathlib.Path(__file__).parent / "data" / "hard_designs.json"
    designs = json.loads(path.read_text())["designs"]
    return [pytest.param(d, id=f"{d['region']}-{d['found'].rsplit(' ', 1)[-1].rstrip(')')}") for d in designs]


@pytest.mark.parametrize("design", _hard_designs())
def test_designs_that_once_did_not_close(design):
    # Every one of these made a region's boundary fail to close (a random search found 12 in
    # 2,000 arms and designs); kept at full precision, since rounding would undo the
    # near-coincidences that made them hard.
    arm = Arm(
        "hard",
        np.array(design["links"]),
        np.array(design["lower"]),
        np.array(design["upper"]),
        np.array(design["nominal"]),
    )
    _check_against_grid(arm, np.array(design["limits"]))


def test_twin_pieces_are_dropped_but_touching_closed_curves_are_not():
    from ftw.boundary.loops import _without_duplicates

    keep = np.arange(4)
    forward = np.array([True, True, True, False])
    # Pieces 0 and 1: twins from 0 to 1 (circles 1e-11 m apart); pieces 2 and 3: two whole
    # circles, one a hole, cut where they touch, so both start and end at 2 + 0j.
    starts = np.array([0j, 1e-11j, 2 + 0j, 2 + 0j])
    ends = np.array([1 + 0j, 1 + 1e-11j, 2 + 0j, 2 + 0j])
    middles = np.array([0.5 + 0.1j, 0.5 + 0.1j, 1 + 0j, 1.5 + 0j])
    assert _without_duplicates(keep, forward, starts, ends, middles).tolist() == [0, 2, 3]


def test_twin_pieces_whose_parameters_put_their_middles_apart_are_dropped():
    from ftw.boundary.loops import _without_duplicates

    # A circle piece and a corner piece between the same two vertices, 1e-8 m apart, whose
    # parameter middles lie 7e-5 m apart along them (W4 of a random 5R arm); and a third piece
    # between the same vertices bulging 1 mm away, which is no twin.
    x = np.linspace(0.0, 4e-4, 65)
    lines = np.array([x + 0j, x + 1e-8j, x + 1e-3j * np.sin(np.pi * x / 4e-4)])
    keep = np.arange(3)
    forward = np.ones(3, dtype=bool)
    starts, ends = lines[:, 0], lines[:, -1]
    middles = np.array([2e-4 + 0j, 2.7e-4 + 1e-8j, 2e-4 + 1e-3j])
    assert _without_duplicates(keep, forward, starts, ends, middles).tolist() == [0, 1, 2]
    assert _without_duplicates(
        keep, forward, starts, ends, middles, 1e-7, lambda rows: lines[rows]
    ).tolist() == [0, 2]


def test_two_tangent_circles_bounding_a_crescent_are_not_twins_at_a_loose_join():
    from ftw.boundary.loops import _without_duplicates

    # Circles of radii 0.5 and 0.5 - 4e-8 m touching at 0.5 + 0j, cut there, one the region's
    # outer edge and the other a hole's: a crescent up to 8e-8 m wide (middles 8e-8 m apart),
    # which neither join may take for one curve twice (the review of the looser join).
    angles = np.linspace(0.0, 2 * np.pi, 65)
    outer = 0.5 * np.exp(1j * angles)
    inner = 4e-8 + (0.5 - 4e-8) * np.exp(1j * angles)
    lines = np.array([outer, inner])
    forward = np.array([True, False])
    starts, ends = lines[:, 0], lines[:, -1]
    middles = lines[:, 32]
    for tol in (1e-7, 1.5e-5):
        kept = _without_duplicates(
            np.arange(2), forward, starts, ends, middles, tol, lambda rows: lines[rows], 3e-7
        )
        assert kept.tolist() == [0, 1]


def test_wf_equal_to_w0_gives_af_over_a0_exactly_one():
    # Small limits: no single failure costs any of W0.  WF's loops are summed over other pieces
    # than W0's, so the two areas used to differ by 1e-16 and rounding decided which of these
    # designs the Pareto front kept (AF/A0 = 1.000000000000001 beat 0.9999999999999999).
    for dtheta in ([5, 5, 5], [10, 10, 15], [15, 10, 15]):
        result = exact_areas(PA10, symmetric_limits(PA10, dtheta), boundaries=False)
        assert result.AF == result.A0 and result.AF_over_A0 == 1.0


@pytest.mark.parametrize(
    ("links", "lower", "upper", "nominal", "dtheta", "region"),
    [
        # joint 3 locked across θ3 = 0: W3 has a notch bounded by the circle where the joint-2
        # limit circles of the two elbow branches coincide (found by a random search, not the paper)
        (
            [0.32906333945932836, 0.30715656835879007, 0.5319880722256378],
            [-105.2888218768, -168.0426382741, -98.5981782709],
            [126.1671030662, 121.5727837657, 108.5849180228],
            [0.0, 39.8009160006, 22.9927619328],
            [44.917, 9.5545, 24.401],
            "W3",
        ),
        # the same for joint 2 locked (the joint-3 limit circles coincide)
        (
            [0.5547846749285816, 0.4079146855055481, 0.31638940957447786],
            [-91.3222108423, -155.061619136, -163.0204461822],
            [138.5308620614, 148.3597248787, 133.4899993172],
            [0.0, 69.611587806, 50.5365686594],
            [5.150617509358145, 52.157235212316316, 6.84720664180054],
            "W2",
        ),
    ],
)
def test_elbow_branches_meeting_at_a_lock_bound_a_notch(links, lower, upper, nominal, dtheta, region):
    arm = ftw.Arm.from_degrees("random", links, lower, upper, nominal)
    limits = ftw.symmetric_limits(arm, dtheta)
    boundary = ftw.region_boundary(arm, limits, region)
    assert any(f"joint {region[1]} locked" in arc.condition for arc in boundary.arcs)
    grid = ftw.grid_areas(arm, limits, resolution=400)
    k = int(region[1]) - 1
    assert abs(boundary.area - grid.Ai[k]) <= grid.errors[f"A{k + 1}"]


def _short_stretch_designs(cause=None):
    path = pathlib.Path(__file__).parent / "data" / "short_corner_stretches.json"
    designs = json.loads(path.read_text())["designs"]
    return [
        pytest.param(d, id=f"{d['region']}-case{d['case']}")
        for d in designs
        if cause is None or d["cause"] == cause
    ]


def _pruned_and_whole(design, monkeypatch):
    """A region's area with the corner curves pruned (the fast path) and with every corner whole."""
    import ftw.boundary.regions as regions

    arm = Arm("r", design["links"], design["lower"], design["upper"], design["nominal"])
    limits = np.array(design["limits"])
    pruned = region_boundary(arm, limits, design["region"]).area
    whole = regions._boundary_from_candidates
    monkeypatch.setattr(
        regions,
        "_boundary_from_candidates",
        lambda arm, region, candidates, member, corners=(), prune=True, **slices: whole(
            arm, region, candidates, member, corners, prune=False, **slices
        ),
    )
    return pruned, region_boundary(arm, limits, design["region"]).area


@pytest.mark.parametrize("design", _short_stretch_designs())
def test_pruning_keeps_corner_stretches_shorter_than_its_samples(design, monkeypatch):
    # Each of these once lost a corner stretch (between two samples, or from a range end to a held
    # value of the locked joint) or shifted a merged arc across a dropped speck: the loops closed
    # and the area was off by 3e-12 to 1.3e-6 m².
    pruned, whole = _pruned_and_whole(design, monkeypatch)
    assert pruned == pytest.approx(whole, rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("design", _short_stretch_designs("stretch between samples"))
def test_without_probing_the_unsampled_pieces_a_stretch_is_lost(design, monkeypatch):
    # The test above can fail: with the pieces between cuts left unprobed (the samples alone),
    # each of these is wrong again.
    import ftw.boundary.corners as corners

    monkeypatch.setattr(corners, "_unsampled_pieces", lambda *args: (np.zeros(0, int), np.zeros(0)))
    pruned, whole = _pruned_and_whole(design, monkeypatch)
    assert abs(pruned - whole) > 5e-11


def test_a_joint_short_of_a_full_turn_by_two_thousandths_of_a_degree_closes_with_a_looser_join():
    # Joint 1 with physical limits ±179.999° (a hostile audit): W0max's vertices at the gap lie
    # 1e-6 m apart; it closes with the looser join (checked on a lattice) and is the annulus
    # of the full turn (the other joints reach every point of it).
    links = [0.5, 0.4, 0.3]
    arm = Arm(
        "near180", links, np.radians([-179.999, -140, -130]), np.radians([179.999, 140, 130]), [0, 0, 0]
    )
    full = Arm("full", links, np.radians([-180, -140, -130]), np.radians([180, 140, 130]), [0, 0, 0])
    found = region_boundary(arm, symmetric_limits(arm, [40, 50, 60]), "W0max")
    assert found.area == pytest.approx(
        region_boundary(full, symmetric_limits(full, [40, 50, 60]), "W0max").area, abs=1e-12
    )


def test_an_unresolved_a0max_leaves_the_other_areas_exact(monkeypatch):
    # Joint 1 with physical limits ±179.999° (a hostile audit): W0max does not close with the
    # 1e-7 m join alone; with partial=True the other areas are still given (exact_areas raised
    # BoundaryError before).
    import ftw.boundary.regions as regions
    import ftw.measure.exact as exact_module

    monkeypatch.setattr(regions, "_LOOSE_JOIN", ())
    monkeypatch.setattr(exact_module, "_A0MAX_CACHE", {})
    arm = Arm(
        "near180",
        [0.5, 0.4, 0.3],
        np.radians([-179.999, -140, -130]),
        np.radians([179.999, 140, 130]),
        [0, 0, 0],
    )
    limits = symmetric_limits(arm, [40, 50, 60])
    with pytest.raises(BoundaryError, match="W0max"):
        exact_areas(arm, limits)
    some = exact_areas(arm, limits, partial=True)
    assert np.isnan(some.A0max) and np.isnan(some.errors["A0max"])
    assert list(some.details["unresolved"]) == ["W0max"]
    grid = grid_areas(arm, limits, resolution=200)
    exact, fine = some.to_dict(), grid.to_dict()
    for key in ("A0", "AF", "A1", "A2", "A3"):
        assert abs(exact[key] - fine[key]) <= grid.errors[key], key


def test_the_cli_prints_what_resolves_when_a0max_does_not(capsys, tmp_path, monkeypatch):
    import ftw.boundary.regions as regions
    import ftw.measure.exact as exact_module
    from hostile_helpers import run_inprocess

    monkeypatch.setattr(regions, "_LOOSE_JOIN", ())
    monkeypatch.setattr(exact_module, "_A0MAX_CACHE", {})

    robot = tmp_path / "near180.toml"
    robot.write_text(
        'name = "near180"\nlinks = [0.5, 0.4, 0.3]\nlower = [-179.999, -140, -130]\n'
        "upper = [179.999, 140, 130]\nnominal = [0, 0, 0]\n"
    )
    run = run_inprocess(capsys, "area", "--method", "exact", "--robot-file", robot, "--dtheta", 40, 50, 60)
    assert run.code == 3
    assert "A0max       unresolved" in run.out and "AF/A0         0.031068" in run.out
    assert run.err.count("\n") == 1 and "W0max: W0max" not in run.err
    assert run.err.startswith("ftw: error: exact areas unresolved for W0max: the boundary does not close")


def _skipped_boundary_pieces(arm, limits, region):
    """Pieces the slice filter leaves out that the region's own test calls boundary (count)."""
    import ftw.boundary.regions as regions
    from ftw.boundary.pieces import _distinct_corners, _group, _pieces, _probes

    seen = []
    once = regions._boundary_from_candidates_once

    def spy(arm, region, candidates, member, corners, circles, slices=None, *joins):
        if slices is not None:
            kept, circular = _distinct_corners(list(corners), circles)
            grouped = _group(arm, list(candidates) + circular) if circular else circles
            pieces = _pieces(grouped, kept)
            left, right, _ = _probes(arm, grouped, pieces)
            ask = slices.asks(pieces, grouped, left, right, {id(c) for c in circular})
            sides = member(np.stack([np.r_[left.real, right.real], np.r_[left.imag, right.imag]], axis=1))
            seen.append(int((~ask & (sides[: len(pieces)] != sides[len(pieces) :])).sum()))
        return once(arm, region, candidates, member, corners, circles, slices, *joins)

    regions._boundary_from_candidates_once = spy
    fold = regions.fold_frozen
    regions.fold_frozen = lambda arm: None  # a frozen joint left in: the n-joint engine and its slices
    try:
        area = region_boundary(arm, limits, region).area
    finally:
        regions._boundary_from_candidates_once = once
        regions.fold_frozen = fold
    return area, seen


_SLICE_CASES = [
    # (links, lower, upper, nominal, artificial lower, artificial upper, region, area of c9a2959)
    # A notch circle at a lock inside the range bounds W2 while inside every slice (review).
    (
        [0.5746784499716535] * 4,
        [-86.32679214100058, -155.15640922736316, -139.39613651901402, -153.46081104264866],
        [84.16136374821238, 76.1222084758071, 151.63501075652056, 62.42744684521038],
        [0.0, 31.770404621277237, -50.0406804549714, -11.952023479538724],
        [-29.326406169367264, 19.823913778320005, -62.69163916191886, -60.22293764866509],
        [33.53073255712175, 46.32325299642689, -15.291289196379005, 9.843586986787823],
        "W2",
        None,
    ),
    # Resolved before the slices were used, not by their first version (review): joint 4 frozen.
    (
        [0.3601223857871553, 0.4330012886788428, 0.4416202683101139, 0.32283832792088374],
        [-62.610805200293726, -128.117972382604, -98.81627253203311, -36.47181975820178],
        [166.46858586049547, 101.42271536146376, 103.07738120110263, -36.47181975820178],
        [0.0, 26.574981228033963, 29.65364424579046, -36.47181975820178],
        [-27.1547680697743, 0.8042008059966079, 16.563749036279482, -36.47181975820178],
        [16.733548988564, 63.493783095411096, 62.612920916434355, -36.47181975820178],
        "W3",
        2.374964580707774,
    ),
]


@pytest.mark.parametrize("case", _SLICE_CASES, ids=["notch", "frozen-joint"])
def test_the_slices_leave_out_no_boundary_piece(case):
    # The slice filter (ftw.boundary.regions._Slices) must never leave out a piece that the
    # region's own test calls boundary; with notch circles or corner pieces left to it, each of
    # these lost one (the first then fell back to the slow path, the second did not close).
    links, lower, upper, nominal, low, high, region, before = case
    arm = Arm.from_degrees("r", links, lower, upper, nominal)
    limits = ftw.Limits.from_degrees(arm, low, high)
    area, seen = _skipped_boundary_pieces(arm, limits, region)
    assert seen and all(count == 0 for count in seen)
    if before is not None:
        assert area == pytest.approx(before, rel=1e-12)
        # ftw itself folds the frozen joint into the links (a 3R arm): the same area
        assert region_boundary(arm, limits, region).area == pytest.approx(before, rel=1e-12)


def test_the_range_end_rule_alone_keeps_the_notch_circle(monkeypatch):
    # The notch case above is guarded twice (notch circles are exempt, and only circles held at
    # an end of the lock range are decided by slices): the second rule alone must hold too.
    import ftw.boundary.regions as regions

    links, lower, upper, nominal, low, high, region, _ = _SLICE_CASES[0]
    arm = Arm.from_degrees("r", links, lower, upper, nominal)
    whole = regions._boundary_from_candidates

    def without_exemptions(*args, **kwargs):
        return whole(*args, **{**kwargs, "exempt": ()})

    monkeypatch.setattr(regions, "_boundary_from_candidates", without_exemptions)
    _, seen = _skipped_boundary_pieces(arm, ftw.Limits.from_degrees(arm, low, high), region)
    assert seen and all(count == 0 for count in seen)


def test_polylines_cross_where_every_pair_of_segments_does():
    # The vectorised crossing search against every pair of segments, with a curve of one point
    # and one with a NaN point (no box: no crossings, as the pair-by-pair search had it).
    from types import SimpleNamespace as Curve

    from ftw.boundary.corners import _all_polyline_crossings

    rng = np.random.default_rng(4)
    curves = []
    for k in range(40):
        s = np.linspace(0, 1, int(rng.integers(2, 60)))
        z = complex(*rng.normal(size=2)) + rng.uniform(0.2, 1.5) * np.exp(1j * rng.uniform(-4, 4) * s)
        if k % 9 == 0:
            z[len(z) // 2] += 2.5  # a long spike
        curves.append(Curve(t=s, z=z))
    curves.append(Curve(t=np.zeros(1), z=np.zeros(1, complex)))
    curves.append(Curve(t=np.linspace(0, 1, 5), z=np.array([0, 1, np.nan, 1j, 2], dtype=complex)))
    joined = [np.concatenate([getattr(c, key) for c in curves]) for key in ("t", "z")]
    m, n, s_m, s_n = _all_polyline_crossings(*joined, [len(c.z) for c in curves])
    want = []  # in the promised order: by pair of curves, then by segment of each
    for i, j in itertools.combinations(range(len(curves)), 2):
        first, second = curves[i], curves[j]
        if not (np.isfinite(first.z).all() and np.isfinite(second.z).all()):
            continue
        for a in range(len(first.z) - 1):
            p, r = first.z[a], first.z[a + 1] - first.z[a]
            q, d = second.z[:-1], np.diff(second.z)
            cross = (np.conj(r) * d).imag
            with np.errstate(divide="ignore", invalid="ignore"):
                u = (np.conj(q - p) * d).imag / cross
                v = (np.conj(q - p) * r).imag / cross
            for b in np.flatnonzero((np.abs(cross) > 1e-300) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)):
                at_first = first.t[a] + u[b] * (first.t[a + 1] - first.t[a])
                want.append((i, j, at_first, second.t[b] + v[b] * (second.t[b + 1] - second.t[b])))
    got = list(zip(m.tolist(), n.tolist(), s_m.tolist(), s_n.tolist(), strict=True))
    assert len(want) > 50 and got == want


# The notch arm with joint 2's range starting where the corner curve's two circles touch
# (θ0, the corner curve's end): the curve's points move like √(a̲2 - θ0) there.
_TOUCH = 28.7540215635272


def _notch_w2(offset):
    links, lower, upper, nominal, low, high, region, _ = _SLICE_CASES[0]
    arm = Arm.from_degrees("r", links, lower, upper, nominal)
    low = list(low)
    low[1] = _TOUCH + offset
    return region_boundary(arm, ftw.Limits.from_degrees(arm, low, high), region)


def test_a_range_end_just_past_a_tangency_moves_the_area_smoothly():
    # W2 can only grow as its lock range shrinks, and near θ0 the area is smooth in a̲2 (the
    # √ terms cancel in the area).  A corner piece starting 1e-6° past the tangency had its
    # quadrature nodes straddle the √ behaviour: the area fell by 2.8e-6 m² instead of rising.
    offsets = [0.0, 1e-9, 1e-6, 1e-4, 1e-3]
    area = np.array([_notch_w2(offset).area for offset in offsets])
    assert np.all(np.diff(area) >= -1e-12), area
    slope = (area[-1] - area[-2]) / (offsets[-1] - offsets[-2])  # m² per degree, ~0.025
    for offset, value in zip(offsets[1:-1], area[1:-1], strict=True):
        assert value - area[0] == pytest.approx(slope * offset, rel=0.05, abs=1e-10)


def test_a_corner_term_near_a_tangency_matches_its_polygon():
    # One corner curve, from just past the tangency to its far end, against the Green's term of
    # a polygon through 400,000 of its points, graded towards both ends.
    from ftw.boundary.corners import _corner_points

    for offset in (1e-9, 1e-6, 1e-4):
        corner = next(arc for arc in _notch_w2(offset).arcs if arc.kind == "corner")
        v = np.linspace(0.0, 1.0, 400_001)
        w = 3 * v**2 - 2 * v**3
        w = w * w * (3 - 2 * w)
        z = _corner_points(corner.source, corner.start + (corner.end - corner.start) * w)
        polygon = 0.5 * np.sum(z[:-1].real * z[1:].imag - z[1:].real * z[:-1].imag)
        assert corner.area == pytest.approx(polygon, abs=1e-11)


@pytest.mark.parametrize("joint, side, step", [(1, 0, -1e-7), (1, 1, 1e-7), (2, 0, 1e-7), (2, 1, -1e-7)])
def test_crossings_closer_than_the_join_tolerance_still_close_the_loop(joint, side, step):
    # Equal 1 m links, ±180°, Δθ = (18.2072, 111.3416, 111.3416)° with one limit of joints 2-3
    # moved by 1e-7 rad: three concentric candidate circles lie within 5e-8 m of each other, and
    # a boundary circle crosses them at points 1e-7 m apart.  Its two pieces between them were
    # dropped as shorter than the join tolerance, leaving a gap of 2e-7 m: W0 did not close
    # (found by the structure check of area_gradients).  Mirror designs have equal areas.
    from ftw.boundary import region_boundary
    from ftw.membership import limits_array

    arm = Arm.from_degrees("equal", [1, 1, 1], [-180] * 3, [180] * 3, [0, 0, 0])
    base = limits_array(ftw.symmetric_limits(arm, [18.2072, 111.3416, 111.3416]), arm)
    moved, mirror = base.copy(), base.copy()
    moved[joint, side] += step
    mirror[joint, 1 - side] -= step
    area = region_boundary(arm, moved, "W0").area
    assert area == pytest.approx(region_boundary(arm, mirror, "W0").area, abs=1e-12)
    grown = step < 0 if side == 0 else step > 0
    here = region_boundary(arm, base, "W0").area
    assert (area >= here) if grown else (area <= here)
    assert 1e-8 < abs(area - here) < 3e-7  # 1e-7 rad moves A0 by 1.5-2e-7 m² here (one-sided gradients)


def _random_designs(count, seed):
    """(arm, limits) of random 3R and 4R arms: links, physical limits, θ* and ranges all random."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        n = 3 + k % 2
        span = rng.uniform(60, 170, n)
        lower, upper = -span + rng.uniform(-10, 10, n), span + rng.uniform(-10, 10, n)
        nominal = rng.uniform(0.5 * lower, 0.5 * upper)
        arm = Arm.from_degrees(
            "random", list(rng.uniform(0.2, 0.6, n)), list(lower), list(upper), list(nominal)
        )
        room = np.degrees(np.minimum(arm.upper - arm.nominal, arm.nominal - arm.lower))
        out.append((arm, symmetric_limits(arm, list(np.minimum(rng.uniform(3, 60, n), 0.999 * room)))))
    return out


@pytest.mark.parametrize(
    "arm, limits", _random_designs(6, 11) + [(PA10, symmetric_limits(PA10, [24.4, 45.1, 40.9]))]
)
def test_every_curve_lies_inside_its_box(arm, limits):
    parts, _ = resolved_boundaries(arm, limits)
    for part in parts.values():
        for arc in part.arcs:
            points, box = arc.points(4001), arc.box
            assert (points >= box[:2] - 1e-12).all() and (points <= box[2:] + 1e-12).all(), arc
            if arc.kind == "arc":  # exact: as tight as the samples show (4000 steps)
                step = arc.radius * abs(arc.end - arc.start) / 4000
                assert (
                    np.abs(np.r_[points.min(axis=0), points.max(axis=0)] - box).max()
                    <= step**2 / arc.radius + 1e-12
                )
        if part.loops:
            boxes = np.array([arc.box for arc in part.arcs])
            assert (part.box[:2] <= boxes[:, :2]).all() and (part.box[2:] >= boxes[:, 2:]).all()


@pytest.mark.parametrize(
    "arm, limits", _random_designs(8, 5) + [(PA10, symmetric_limits(PA10, [24.4, 45.1, 40.9]))]
)
def test_wf_leaves_out_only_curves_that_cannot_bound_it(arm, limits, monkeypatch):
    # WF lies inside W0 and every Wi: the curves of those boundaries outside the common box are
    # left out of WF's candidates.  The same WF, to rounding, as with every curve kept (the
    # reference, computed first: the pruned WF must resolve wherever it does).
    import ftw.boundary.regions as regions

    parts, unresolved = resolved_boundaries(arm, limits)
    inputs = {k: v for k, v in parts.items() if k != "WF"}
    if any(name in unresolved for name in ("W0", *[f"W{j}" for j in arm.failures])):
        pytest.skip("a region WF needs is unresolved")
    apart = regions._apart
    monkeypatch.setattr(regions, "_apart", lambda one, other: False)
    try:
        whole = region_boundary(arm, limits, "WF", parts=inputs)
    except BoundaryError:
        pytest.skip("WF unresolved with every curve kept")
    kept = []
    monkeypatch.setattr(
        regions, "_apart", lambda one, other: kept.append(apart(one, other)) or apart(one, other)
    )
    pruned = region_boundary(arm, limits, "WF", parts=inputs)
    assert pruned.area == pytest.approx(whole.area, abs=1e-12)
    assert sorted(pruned.signature) == sorted(whole.signature)
    assert len(kept) == sum(len(inputs[name].arcs) for name in ("W0", *[f"W{j}" for j in arm.failures]))


def test_wf_of_regions_whose_boxes_do_not_meet_is_empty():
    from ftw.boundary.loops import Boundary
    from ftw.boundary.regions import _common_box

    near, far = Boundary("W0", [], 0.0), Boundary("W1", [], 0.0)
    object.__setattr__(near, "box", np.array([0.0, 0.0, 1.0, 1.0]))
    object.__setattr__(far, "box", np.array([2.0, 0.0, 3.0, 1.0]))
    assert _common_box([near, far]) is None
    object.__setattr__(far, "box", np.array([0.5, 0.5, 3.0, 1.0]))
    assert _common_box([near, far]) == pytest.approx([0.5 - 1e-6, 0.5 - 1e-6, 1.0 + 1e-6, 1.0 + 1e-6])
