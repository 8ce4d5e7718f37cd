"""Arms of any number of joints: exact membership against brute force and closed forms."""

import importlib
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ftw
from common import PA10
from ftw.kinematics import two_link_chain_angles
from ftw.membership import (
    _degrees_text,
    _inside,
    feasible_intervals,
    in_slice,
    in_wi,
    limits_array,
    wi_half_widths,
)


def arm4(links=(0.4, 0.35, 0.3, 0.25)):
    return ftw.Arm.from_degrees("4r", links, [-150, -140, -150, -130], [150, 140, 150, 130], [0, 40, 50, 30])


def arm5():
    return ftw.Arm.from_degrees(
        "5r", [0.3, 0.3, 0.25, 0.2, 0.15], [-160, -150, -150, -150, -150], [160] * 5, [0, 30, 30, 30, 30]
    )


def brute_reach(links, points, box, samples=240):
    """Brute force: sample every joint but the last two on a lattice, solve those two in closed form.

    ``links`` may be complex (a chain with held joints merged, see held_chain).
    """
    z = points[:, 0] + 1j * points[:, 1]
    links = np.asarray(links, dtype=complex)
    n = len(links)
    grids = np.meshgrid(*[np.linspace(lo, hi, samples) for lo, hi in box[: n - 2]], indexing="ij")
    heads = np.stack([g.ravel() for g in grids], axis=1)
    out = np.zeros(len(z), dtype=bool)
    for block in np.array_split(heads, max(1, len(heads) * len(z) // 2_000_000)):
        angle = np.cumsum(block, axis=1)
        base = (links[: n - 2] * np.exp(1j * angle)).sum(axis=1)
        target = (z[None, :] - base[:, None]) * np.exp(-1j * angle[:, -1:])
        first = np.full(target.shape, links[n - 2])
        second = np.full(target.shape, links[n - 1])
        for qa, qb in two_link_chain_angles(first, second, target):
            out |= (np.isfinite(qb) & _inside(qa, *box[n - 2]) & _inside(qb, *box[n - 1])).any(axis=0)
    return out


def far_from_boundary(mask_fn, points, step):
    """Points whose membership does not change within ``step`` in any of 8 directions."""
    here = mask_fn(points)
    same = np.ones(len(points), dtype=bool)
    for angle in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        same &= mask_fn(points + step * np.array([np.cos(angle), np.sin(angle)])) == here
    return same


@pytest.mark.parametrize(
    "make, samples, step",
    [(arm4, 200, 0.03), pytest.param(arm5, 40, 0.06, marks=pytest.mark.slow)],  # 5R: ~26 s
)
def test_w0_membership_equals_brute_force(make, samples, step):
    arm = make()
    limits = ftw.symmetric_limits(arm, [30] * arm.n)
    points = np.random.default_rng(5).uniform(-arm.reach, arm.reach, (1500, 2))
    exact = ftw.in_w0(arm, points, limits)
    brute = brute_reach(arm.links, points, limits.array, samples)
    # Sampling can only miss reachable points (brute ⊆ exact), and only near the boundary.
    assert not (brute & ~exact).any()
    keep = far_from_boundary(lambda p: ftw.in_w0(arm, p, limits), points, step)
    assert keep.sum() > 1000 and exact.sum() > 100
    assert (exact[keep] == brute[keep]).all()


def brute_wi(arm, limits, joint, points, locks, samples):
    """Brute force Wi: reachable (brute_reach of the chain with the joint held) at every lock angle."""
    from ftw.kinematics import held_chain

    box = np.delete(arm.physical.array, joint - 1, axis=0)
    out = np.ones(len(points), dtype=bool)
    for theta in np.linspace(*limits.array[joint - 1], locks):
        chain, shift = held_chain(
            arm.links.astype(complex)[None, :], np.zeros(1, complex), joint - 1, [theta]
        )
        moved = points + np.array([shift[0].real, shift[0].imag])
        out &= brute_reach(chain[0], moved, box, samples)
    return out


@pytest.mark.parametrize("joint", [1, 2, 3, 4])
def test_single_failure_membership_equals_brute_force(joint):
    arm = arm4()
    limits = ftw.symmetric_limits(arm, [30, 40, 35, 45])
    points = np.random.default_rng(joint).uniform(-1.3, 1.3, (500, 2))
    exact = ftw.in_wi(arm, points, limits, joint)
    brute = brute_wi(arm, limits, joint, points, 13, 100)
    keep = far_from_boundary(lambda p: ftw.in_wi(arm, p, limits, joint), points, 0.03)
    assert keep.sum() > 250 and exact.sum() > 50
    # A coarse brute force can miss a short run of bad lock angles or a thin reachable sliver:
    # where it disagrees, a fine one must agree with the exact test.
    differ = np.flatnonzero(keep & (exact != brute))
    assert len(differ) <= 0.05 * keep.sum()
    fine = brute_wi(arm, limits, joint, points[differ], 181, 300)
    assert (fine == exact[differ]).all()


def test_4r_without_limits_is_the_annulus():
    inf = math.inf
    links = [0.3, 0.5, 0.2, 0.25]
    arm = ftw.Arm.from_degrees("free4", links, [-inf] * 4, [inf] * 4, [0, 0, 0, 0])
    area = ftw.grid_areas(arm, arm.physical, resolution=300).A0max
    outer, inner = sum(links), max(0.0, 2 * max(links) - sum(links))
    exact = math.pi * (outer**2 - inner**2)
    cell = 2 * arm.reach / 300
    assert abs(area - exact) < 2 * math.pi * (outer + inner) * cell


def test_points_where_a_stratum_is_tangent():
    # At full reach (1.4, 0) only θ1 = 0 reaches: a lock anywhere else in ±20° loses the point.  The
    # breakpoint there is a tangency (|cos| = 1 up to rounding); dropped, the whole range was one
    # reachable piece.  (0.35, 1.05) is reached at θ1 = 0 only on a tangent stratum too: in W1 for
    # a lock of zero width, for a sweep (half-width 0) as for the one design.
    arm = ftw.preset("planar4r")
    wide, zero = ftw.symmetric_limits(arm, [20] * 4), ftw.symmetric_limits(arm, [0, 20, 20, 20])
    assert not ftw.in_wi(arm, [[1.4, 0.0]], wide, 1)[0]
    assert ftw.in_wi(arm, [[1.4, 0.0], [0.35, 1.05]], zero, 1).all()
    half = wi_half_widths(arm, [[0.35, 1.05]])
    assert half[0, 0] == 0.0


def test_a_frozen_last_joint_makes_the_3r_arm_with_a_longer_last_link():
    # Joint 4 cannot move (physical and artificial range [0, 0]): links 3 and 4 are one 0.45 m link.
    lower, upper, nominal = [-94, -143, -150, 0], [94, 143, 150, 0], [0, 90, 90, 0]
    four = ftw.Arm.from_degrees("4r", [0.45, 0.5, 0.3, 0.15], lower, upper, nominal, failures=[1, 2, 3])
    three = ftw.Arm.from_degrees("3r", [0.45, 0.5, 0.45], lower[:3], upper[:3], nominal[:3])
    a4 = ftw.grid_areas(four, ftw.symmetric_limits(four, [24.4, 45.1, 40.9, 0]), resolution=120)
    a3 = ftw.grid_areas(three, ftw.symmetric_limits(three, [24.4, 45.1, 40.9]), resolution=120)
    assert (a4.A0, a4.AF, a4.A0max, a4.Ai[:3]) == (a3.A0, a3.AF, a3.A0max, a3.Ai)


def test_the_generic_engine_agrees_with_the_3r_kernels():
    import importlib

    m = importlib.import_module("ftw.membership")

    limits = ftw.symmetric_limits(PA10, [24.4, 45.1, 40.9])
    points = np.random.default_rng(9).uniform(-1.4, 1.4, (4000, 2))
    z = points[:, 0] + 1j * points[:, 1]
    for joint in range(3):
        box = limits.array if joint == 0 else m._wi_limits(PA10, limits.array, joint)
        fast = feasible_intervals(PA10, points, joint, box)
        generic = m.JointIntervals(*m._generic_chunk(PA10.links, z, joint, box, box[joint]), box[joint])
        lo, hi = box[joint]
        want = fast.meets(lo, hi) if joint == 0 else fast.covers(lo, hi)
        got = generic.meets(lo, hi) if joint == 0 else generic.covers(lo, hi)
        assert (want == got).all()


def test_settling_a_point_early_changes_no_answer():
    # in_w0 / in_wi / nearest_feasible stop testing a point once its answer is known; they must
    # give what every piece, all tested, gives (feasible_intervals), frozen joints included.
    import importlib

    m = importlib.import_module("ftw.membership")
    sweep = importlib.import_module("ftw.sweep")
    arm = ftw.Arm.from_degrees(
        "odd4", [0.5, 0.2, 0.4, 0.3], [-170, -100, -120, -60], [120, 140, 90, 170], [10, 40, -20, 50]
    )
    points = np.random.default_rng(4).uniform(-1.4, 1.4, (3000, 2))
    for dtheta in ([30, 25, 40, 20], [0, 25, 0, 20]):
        limits = ftw.symmetric_limits(arm, dtheta).array
        whole = feasible_intervals(arm, points, 0, limits)
        assert (ftw.in_w0(arm, points, limits) == whole.meets(*limits[0])).all()
        for j in range(4):
            box = m._wi_limits(arm, limits, j)
            want = feasible_intervals(arm, points, j, box).covers(*limits[j])
            assert (ftw.in_wi(arm, points, limits, j + 1) == want).all()
        window = np.radians([-50.0, 70.0])
        near = m.nearest_feasible(arm, points, 0, limits, window=window, centre=np.radians(10))
        assert np.array_equal(
            near, feasible_intervals(arm, points, 0, limits, window=window).distance(np.radians(10))
        )
    # the sweep's W0 table, filled by blocks where a point's corners agree, equals every entry computed
    axes = [np.radians([0.0, 20.0])] + [np.radians([0.0, 10.0, 25.0])] * 3
    first = sweep._w0_first(arm, points[:800], axes)
    centre = arm.nominal
    for index in itertools.product(range(3), repeat=3):
        if sum(k > 0 for k in index) < 2:
            continue  # one other joint moving: isolated angles, solved in closed form (next test)
        half = [axes[0][-1]] + [axes[j + 1][k] for j, k in enumerate(index)]
        box = np.stack([centre - half, centre + half], axis=1)
        direct = feasible_intervals(arm, points[:800], 0, box).distance(centre[0])
        want = np.searchsorted(axes[0], direct - 1e-9, side="left")
        assert np.array_equal(first[(slice(None), *index)], want)


def _reach_and_projection(arm, half_deg, points, v1=180.0):
    """The sweep's turn of joint 1 (from the rest's boundary) and the projection's, for one box."""
    import importlib

    sweep = importlib.import_module("ftw.sweep")
    m = importlib.import_module("ftw.membership")
    box = np.stack([arm.nominal - np.radians(half_deg), arm.nominal + np.radians(half_deg)], axis=1)
    box[0] = arm.nominal[0] + np.radians([-v1, v1])
    points = np.asarray(points, dtype=float)
    got = sweep._reach(arm, points, box, box[0])[0]
    want = m.nearest_feasible(arm, points, 0, box, window=box[0], centre=float(arm.nominal[0]))
    return got, want


def _same_turns(got, want):
    assert np.array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    assert np.allclose(got[finite], want[finite], rtol=0, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    links=st.lists(st.floats(0.1, 0.6), min_size=4, max_size=5),
    lower=st.lists(st.sampled_from([-180.0, -150.0, -90.0, -30.0]), min_size=5, max_size=5),
    upper=st.lists(st.sampled_from([20.0, 90.0, 150.0, 180.0, math.inf]), min_size=5, max_size=5),
    widths=st.lists(st.sampled_from([3.0, 20.0, 45.0, 90.0, 150.0, 180.0]), min_size=5, max_size=5),
    seed=st.integers(0, 1000),
)
def test_the_sweeps_reach_from_the_rests_boundary_equals_the_projection(links, lower, upper, widths, seed):
    # The sweep's W0 table turns joint 1 to the nearest crossing of the point's circle with the
    # exact boundary of what joints 2 ... n reach; the projection of the point's self-motion
    # manifold (nearest_feasible) must give the same turn, whichever way the point is reached:
    # random points, grid points (which fall on vertices and circles of equal-link arms), points
    # whose circle runs through a vertex of the rest's boundary, and points near the base (whose
    # circle may lie wholly inside the rest's region).
    import importlib

    from ftw.measure.grid import make_grid

    sweep = importlib.import_module("ftw.sweep")
    n = len(links)
    low = [-math.inf if u == math.inf else lo for lo, u in zip(lower, upper, strict=False)][:n]
    high = list(upper[:n])
    low[0], high[0] = -math.inf, math.inf  # joint 1 free: its whole circle is looked along
    nominal = [(max(lo, -170.0) + min(u, 170.0)) / 2 for lo, u in zip(low, high, strict=True)]
    arm = ftw.Arm.from_degrees("r", links, low, high, nominal)
    room = np.minimum(np.array(nominal) - np.array(low), np.array(high) - np.array(nominal))
    half = np.minimum(np.array(widths[:n]), room)
    rng = np.random.default_rng(seed)
    reach = sum(links)
    points = [rng.uniform(-reach, reach, (300, 2)), make_grid(arm, 20).points, rng.normal(0, 0.02, (20, 2))]
    box = np.radians(np.stack([np.array(nominal) - half, np.array(nominal) + half], axis=1))
    region = sweep._rest_region(arm, box[1:])
    assert region is not None  # the boundary is what is tested, not the projection it falls back on
    for vertex in region[1].vertices + arm.links[0]:  # circles through the vertices, turned at random
        turn = np.exp(1j * (arm.nominal[0] + rng.uniform(-np.pi, np.pi, 3)))
        points.append(np.stack([(vertex * turn).real, (vertex * turn).imag], axis=1))
    _same_turns(*_reach_and_projection(arm, half, np.concatenate(points)))


def test_a_sweep_counts_boundary_cells_as_the_design_does():
    # Cell centres of planar4r at resolution 60 lie exactly on W0's boundary at round half-widths
    # (q = [-30, 30, 150, 120] deg reaches (0.35, -0.35) with three joints at limits); the sweep
    # once counted them (turn = Δθ1 within 1e-9 rad) where ftw area did not.  Ties are decided
    # as the design's own grid decides them.
    from ftw.sweep import Lattice

    arm = ftw.preset("planar4r")
    for design in ([0, 60, 60, 120], [30, 30, 120, 90]):
        swept = ftw.sweep(arm, Lattice(*[[v] for v in design]), resolution=60, workers=1)
        alone = ftw.grid_areas(arm, ftw.symmetric_limits(arm, design), resolution=60)
        assert swept.areas[0, 0] == alone.A0 and swept.areas[0, 1] == alone.AF


def test_the_sweeps_reach_where_rounding_could_mislead_it():
    # Found by review, each once a wrong turn: a grid point of planar4r whose circle runs
    # through a vertex of the rest's boundary (the crossing fell between the two arcs' ranges:
    # 0 instead of 90°); a circle lying on an arc (l1 = l2, joint 2's box ending at 180°); a
    # grid point 1e-16 m from the base.
    four = ftw.preset("planar4r")
    _same_turns(
        *_reach_and_projection(four, [0, 120, 40, 40], [(-1.0499999999999998, -0.3500000000000001)], 150)
    )
    equal = ftw.Arm.from_degrees("eq", [0.3] * 4, [-180] * 4, [180] * 4, [0, 30, 30, 30])
    _same_turns(*_reach_and_projection(equal, [0, 150, 150, 150], [(0.0, -0.6)]))
    small = ftw.Arm.from_degrees("r09", [0.225] * 4, [-180] * 4, [180] * 4, [0] * 4)
    _same_turns(*_reach_and_projection(small, [0, 30, 150, 30], [(1.1102230246251565e-16,) * 2]))


@settings(max_examples=15)
@given(
    links=st.lists(st.floats(0.1, 0.6), min_size=4, max_size=5),
    lower=st.lists(st.sampled_from([-180.0, -150.0, -90.0, -30.0, 0.0]), min_size=5, max_size=5),
    upper=st.lists(st.sampled_from([0.0, 20.0, 90.0, 150.0, 180.0, math.inf]), min_size=5, max_size=5),
    widths=st.lists(st.sampled_from([0.0, 3.0, 20.0, 45.0]), min_size=5, max_size=5),
    seed=st.integers(0, 1000),
)
def test_settling_early_changes_no_answer_on_random_arms(links, lower, upper, widths, seed):
    # Joints with ±inf or zero-width physical ranges, zero and wide artificial ranges, random points:
    # the settled tests equal every piece tested.
    import importlib

    m = importlib.import_module("ftw.membership")
    n = len(links)
    low = [-math.inf if u == math.inf else lo for lo, u in zip(lower, upper, strict=False)][:n]
    nominal = [
        0.0 if lo == 0 == u else (max(lo, -170.0) + min(u, 170.0)) / 2
        for lo, u in zip(low, upper[:n], strict=True)
    ]
    arm = ftw.Arm.from_degrees("r", links, low, upper[:n], nominal)
    half = np.array(widths[:n])
    limits = np.radians(
        np.stack(
            [np.maximum(low, np.array(nominal) - half), np.minimum(upper[:n], np.array(nominal) + half)], 1
        )
    )
    reach = sum(links)
    points = np.random.default_rng(seed).uniform(-reach, reach, (300, 2))
    points[0] = [reach, 0.0]  # full reach: a tangency
    if (limits[:, 1] > limits[:, 0]).all():
        assert (
            ftw.in_w0(arm, points, limits) == feasible_intervals(arm, points, 0, limits).meets(*limits[0])
        ).all()
    for j in range(n):
        box = m._wi_limits(arm, limits, j)
        want = feasible_intervals(arm, points, j, box).covers(*limits[j])
        assert (ftw.in_wi(arm, points, limits, j + 1) == want).all()
    window = limits[0] if limits[0, 1] > limits[0, 0] else limits[0] + [-0.2, 0.2]
    centre = float(np.clip(arm.nominal[0], *window))
    near = m.nearest_feasible(arm, points, 0, limits, window=window, centre=centre)
    assert np.array_equal(near, feasible_intervals(arm, points, 0, limits, window=window).distance(centre))


def test_a_4r_sweep_equals_its_designs_one_at_a_time():
    arm = ftw.preset("planar4r")
    result = ftw.sweep(arm, [[10, 20], [10, 20], [15], [10, 25]], resolution=50, workers=1)
    assert result.designs.shape == (8, 4) and result.areas.shape == (8, 6)
    for k in (0, 3, 7):
        one = ftw.grid_areas(arm, ftw.symmetric_limits(arm, result.designs[k]), resolution=50)
        assert result.areas[k].tolist() == [one.A0, one.AF, *one.Ai]


def test_the_rests_boundaries_are_journalled_and_found_once(tmp_path, monkeypatch):
    """An n > 3 sweep first finds the W0 boundary of joints 2 ... n for every (Δθ2 ... Δθn), in
    journalled blocks: an interrupted sweep keeps the blocks that finished (and says so), and the
    rerun finds only the others, with the areas of a sweep never interrupted."""
    sweeps = importlib.import_module("ftw.sweep")
    arm = ftw.preset("planar4r")
    lattice = [[10, 30], [10, 20, 30, 40, 50], [10, 20, 30, 40, 50], [10, 20, 30, 40, 50]]
    blocks = sweeps._rest_blocks(arm, [np.radians(v) for v in lattice])
    assert [len(b) for b in blocks] == [63, 62]  # 125 combinations in blocks of at most 64
    found = []
    boundary = sweeps.region_boundary

    def counted(sub, box, region):
        found.append(box.tobytes())
        return boundary(sub, box, region)

    monkeypatch.setattr(sweeps, "region_boundary", counted)
    monkeypatch.setattr(sweeps, "_REST_REGIONS", {})
    from common import stop_after

    journal = tmp_path / "s.partial"
    seen = []
    with pytest.raises(KeyboardInterrupt) as stopped:
        ftw.sweep(arm, lattice, resolution=40, workers=1, journal=journal, progress=stop_after(1, seen))
    assert stopped.value.ftw_kept == 1 and [p.name for p in journal.glob("*.npz")] == ["rest-00000.npz"]
    assert {total for _, total in seen} == {2 + 8}  # the two blocks and the grid's eight chunks
    assert found == [box.tobytes() for box in blocks[0]]
    found.clear()
    monkeypatch.setattr(sweeps, "_REST_REGIONS", {})
    resumed = ftw.sweep(arm, lattice, resolution=40, workers=1, journal=journal)
    assert found == [box.tobytes() for box in blocks[1]]  # the first block came from the journal
    with pytest.raises(KeyboardInterrupt):  # a journalled block damaged: found again, no crash
        ftw.sweep(arm, lattice, resolution=40, workers=1, journal=journal, progress=stop_after(2))
    part = journal / "rest-00001.npz"
    with np.load(part) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["radius"] = arrays["radius"][:-1]
    np.savez(part, **arrays)
    found.clear()
    monkeypatch.setattr(sweeps, "_REST_REGIONS", {})
    again = ftw.sweep(arm, lattice, resolution=40, workers=1, journal=journal)
    assert found == [box.tobytes() for box in blocks[1]] and np.array_equal(again.areas, resumed.areas)
    assert not journal.exists() and not sweeps._PRIMED
    monkeypatch.setattr(sweeps, "_REST_REGIONS", {})
    fresh = ftw.sweep(arm, lattice, resolution=40, workers=2)
    assert np.array_equal(resumed.areas, fresh.areas)
    one = ftw.grid_areas(arm, ftw.symmetric_limits(arm, fresh.designs[77]), resolution=40)
    assert fresh.areas[77].tolist() == [one.A0, one.AF, *one.Ai]


def test_a_sweep_stopped_before_any_part_finished_says_nothing_was_kept(tmp_path, capsys, monkeypatch):
    from hostile_helpers import run_inprocess

    sweeps = importlib.import_module("ftw.sweep")

    def stopped(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweeps, "_rest_tables", stopped)
    run = run_inprocess(capsys, "sweep", "--robot", "planar4r", "--step", "20", "--out", tmp_path / "s.csv")
    assert run.code == 130
    assert run.err.strip() == "ftw: interrupted before any part of the sweep had finished; nothing was kept"
    assert list(tmp_path.iterdir()) == []
    run = run_inprocess(capsys, "sweep", "--robot", "planar4r", "--step", "20", "--out", "/dev/null")
    line = run.err.strip()  # a device: no journal
    assert run.code == 130 and line.endswith("keeps no journal, so nothing was kept: a rerun starts over")


def test_a_4r_sweep_with_two_zero_ranges_equals_its_designs():
    # Δθ2 = Δθ3 = 0: one other joint moves, so the feasible angles of joint 1 are isolated (the
    # sweep's W0 table found none: A0 = 0 against 0.037 m² for the design on its own).
    arm = ftw.preset("planar4r")
    result = ftw.sweep(arm, [[10, 20], [0], [0], [10]], resolution=60, workers=1)
    for k in range(len(result.designs)):
        one = ftw.grid_areas(arm, ftw.symmetric_limits(arm, result.designs[k]), resolution=60)
        assert one.A0 > 0.03 and result.areas[k].tolist() == [one.A0, one.AF, *one.Ai]


def test_a_point_reached_at_one_isolated_angle_is_in_w0():
    # (1.4, 0) is reached by planar4r only with every joint at 0: a single θ1 (a tangency).
    arm = ftw.preset("planar4r")
    assert ftw.in_w0(arm, [[1.4, 0.0]], arm.physical)[0] and ftw.in_w0(PA10, [[1.4, 0.0]], PA10.physical)[0]
    q = np.random.default_rng(2).uniform(-np.pi * 5 / 6, np.pi * 5 / 6, 500)
    ends = np.stack([np.cos(q), np.sin(q)], axis=1) * 1.4  # θ1 = q, the others 0: at full reach
    assert ftw.in_w0(arm, ends, arm.physical).all()


def random_design(links, widths, grow, tolerate=1):
    """A random 4R/5R arm, a design, and the same design with one range 10 deg wider."""
    n = len(links)
    arm = ftw.Arm.from_degrees("r", links, [-150] * n, [150] * n, [0] + [35] * (n - 1), tolerate=tolerate)
    bigger = np.array(widths[:n])
    bigger[grow % n] += 10
    return arm, ftw.symmetric_limits(arm, widths[:n]), ftw.symmetric_limits(arm, bigger)


@given(
    links=st.lists(st.floats(0.15, 0.6), min_size=4, max_size=5),
    widths=st.lists(st.floats(5, 40), min_size=5, max_size=5),
    grow=st.integers(0, 4),
)
def test_invariants_on_random_arms(links, widths, grow):
    n = len(links)
    arm, small, large = random_design(links, widths, grow)
    points = np.random.default_rng(n).uniform(-arm.reach, arm.reach, (300, 2))
    m_small = ftw.membership(arm, points, small)
    m_large = ftw.membership(arm, points, large)
    assert not (m_small.wf & ~m_small.w0).any()  # WF ⊆ W0
    assert not (m_small.w0 & ~m_large.w0).any()  # W0 grows with the artificial box
    assert not (m_large.wi & ~m_small.wi).any()  # Wi shrinks as [a_i, ā_i] grows


@settings(max_examples=4, deadline=None)
@given(
    links=st.lists(st.floats(0.15, 0.6), min_size=4, max_size=5),
    widths=st.lists(st.floats(5, 40), min_size=5, max_size=5),
    grow=st.integers(0, 4),
)
def test_invariants_of_two_locks_on_random_arms(links, widths, grow):
    n = len(links)
    arm, small, large = random_design(links, widths, grow, tolerate=2)
    points = np.random.default_rng(n).uniform(-arm.reach, arm.reach, (80, 2)) * 0.8
    m_small = ftw.membership(arm, points, small)
    m_large = ftw.membership(arm, points, large)
    assert len(m_small.ws) == n * (n - 1) // 2
    assert not (m_small.wf & ~m_small.w0).any()  # WF ⊆ W0
    for joints, mask in m_small.ws.items():
        assert not (m_large.ws[joints] & ~mask).any()  # W_S shrinks as a lock range grows


@pytest.mark.parametrize(
    "argv, name",
    [
        (["area", "--robot", "planar4r", "--dtheta", "20", "20", "20"], "--dtheta"),
        (
            ["area", "--robot", "planar4r", "--dtheta", "20", "20", "20", "20", "--tolerate", "0"],
            "--tolerate",
        ),
        (
            ["area", "--robot", "planar4r", "--dtheta", "20", "20", "20", "20", "--tolerate", "3"],
            "--tolerate",
        ),
        (["area", "--robot", "planar4r", "--dtheta", "20", "20", "20", "20", "--fail", "5"], "--fail"),
        (["area", "--robot", "planar4r", "--lower", "0", "0", "0", "--upper", "1", "1", "1", "1"], "--lower"),
    ],
)
def test_bad_nr_invocations(capsys, argv, name):
    from common import run_cli

    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and name in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("links", [[1.0], [0.1] * 9, [0.5, 0.0, 0.5, 0.5]])
def test_arm_size_and_zero_links_are_refused(links):
    n = len(links)
    with pytest.raises(ftw.FtwInputError) as info:
        ftw.Arm.from_degrees("x", links, [-90] * n, [90] * n, [0] * n)
    assert info.value.argument == "links"


def brute_ws(arm, points, limits, joints, samples):
    """Brute force of W_S with two joints left free: every lock of a lattice over the lock box,
    the two free joints solved in closed form.  Misses bad locks between lattice points, so it
    may only claim more members than the truth."""
    n, locks = arm.n, [j - 1 for j in joints]
    p, q = [k for k in range(n) if k not in locks]
    box, physical, links = np.asarray(limits.array), arm.physical.array, arm.links
    z = points[:, 0] + 1j * points[:, 1]
    out = np.ones(len(z), dtype=bool)
    for values in itertools.product(*[np.linspace(*box[k], samples) for k in locks]):
        theta = np.zeros(n)
        theta[locks] = values

        def turn(a, b, theta=theta):
            return np.exp(1j * theta[a : b + 1].sum())

        # f = before + e^{iθ_p}(first + second e^{iθ_q}), θ_p and θ_q the free angles
        before = sum(links[k] * turn(0, k) for k in range(p))
        first = sum(links[k] * turn(p + 1, k) for k in range(p, q))
        second = sum(links[k] * turn(p + 1, k) for k in range(q, n))
        target = (z - before) / turn(0, p)
        reach = np.zeros(len(z), dtype=bool)
        for qa, qb in two_link_chain_angles(np.full(len(z), first), np.full(len(z), second), target):
            reach |= np.isfinite(qb) & _inside(qa, *physical[p]) & _inside(qb, *physical[q])
        out &= reach
    return out


@pytest.mark.parametrize(
    "dtheta, joints",
    [
        # W23 is also held against a brute force by test_exact_sets_of_two_locks_against_brute_force
        pytest.param([20, 20, 20, 20], (2, 3), marks=pytest.mark.slow),
        ([30, 40, 30, 50], (1, 3)),
        pytest.param([40, 60, 60, 60], (2, 4), marks=pytest.mark.slow),
        pytest.param([25, 35, 45, 30], (3, 4), marks=pytest.mark.slow),
    ],
)
def test_two_locked_joints_against_brute_force(dtheta, joints):
    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, dtheta)
    points = ftw.measure.grid.make_grid(arm, 70).points
    exact = ftw.in_ws(arm, points, limits, joints)
    brute = brute_ws(arm, points, limits, joints, samples=41)
    # The brute force checks fewer locks: it can only say "member" where ftw says not.
    assert not (exact & ~brute).any()
    assert exact.sum() > 100  # not a vacuous region
    # Where they differ, a finer lattice of locks finds most of the bad locks the coarse one missed;
    # the rest lie in lock intervals narrower than its spacing (test_a_witness_lock_...).
    disagree = np.flatnonzero(brute & ~exact)
    assert len(disagree) <= 0.03 * exact.sum()
    finer = brute_ws(arm, points[disagree], limits, joints, samples=401)
    assert finer.sum() <= max(2, 0.5 * len(disagree))


def test_a_witness_lock_for_a_point_left_out():
    # A point ftw puts outside W13 although a 41 x 41 lock lattice reaches it: the bad lock is real.
    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [30, 40, 30, 50])
    point = np.array([[-0.22166667, -0.15166667]])
    assert not ftw.in_ws(arm, point, limits, [1, 3])[0]
    assert brute_ws(arm, point, limits, [1, 3], samples=41)[0]
    lock = limits.array.copy()
    lock[0] = np.radians(29.775)
    lock[2] = np.radians(3.9989)
    assert not brute_ws(arm, point, type("L", (), {"array": lock})(), [1, 3], samples=1)[0]


@pytest.mark.parametrize(
    "degrees, text",
    [(-24.4, "-24.4"), (20.0, "20"), (100.0, "100"), (-6.1934, "-6.193"), (-1e-4, "0"), (0.0, "0")],
)
def test_angles_in_words_have_three_decimals_and_no_trailing_zeros(degrees, text):
    assert _degrees_text(degrees, degrees=True) == text
    assert _degrees_text(np.radians(degrees)) == text


class _Held:
    """Artificial limits of zero width at given lock angles (radians): a one-lock brute force."""

    def __init__(self, arm, joints, angles):
        self.array = arm.physical.array.copy()
        for j, a in zip(joints, angles, strict=True):
            self.array[j - 1] = a


@pytest.mark.parametrize(
    "name, dtheta, joints",
    [
        ("planar4r", [30, 40, 30, 50], (1, 3)),
        ("planar4r", [20, 20, 20, 20], (2, 4)),
        ("5r", [15] * 5, (1, 3, 4)),
    ],
)
def test_a_point_left_out_of_w_s_gets_a_lock_that_leaves_it_out_of_reach(name, dtheta, joints):
    arm = (
        ftw.Arm.from_degrees("5r", [0.35, 0.3, 0.25, 0.2, 0.15], [-170] * 5, [170] * 5, [0, 30, 30, 30, 30])
        if name == "5r"
        else ftw.preset(name)
    )
    limits = ftw.symmetric_limits(arm, dtheta)
    points = ftw.measure.grid.make_grid(arm, 14 if name == "5r" else 24).points[:: 2 if name == "5r" else 1]
    member = ftw.in_ws(arm, points, limits, joints)
    assert 5 < member.sum() < len(points) - 20
    box = limits.array
    for point, inside in zip(points, member, strict=True):
        lock = ftw.ws_witness(arm, point, limits, joints)
        assert (lock is None) == inside
        if lock is not None:
            assert all(box[j - 1, 0] <= a <= box[j - 1, 1] for j, a in zip(joints, lock, strict=True))
            assert not brute_ws(arm, point[None], _Held(arm, joints, lock), joints, samples=1)[0]
    out = np.flatnonzero(~member & ftw.in_w0(arm, points, limits))[0]
    entry = ftw.explain_point(arm.with_tolerance(len(joints)), points[out], limits, failures=joints)
    region = "W" + "".join(str(j) for j in joints)
    assert not entry[region]["member"] and len(entry[region]["lock"]) == len(joints)
    shown = entry[region]["why"].split(" lock at ")[1].split(" deg")[0]
    assert shown == ", ".join(
        f"θ{j} = {_degrees_text(np.radians(a))}" for j, a in zip(joints, entry[region]["lock"], strict=True)
    )


def _joint_position(arm, q, joint):
    """Where joint ``joint`` (0-based) sits for angles q: Σ_{t<joint} l_t e^{i(q_0 + ... + q_t)}."""
    return sum(arm.links[t] * np.exp(1j * np.sum(q[: t + 1])) for t in range(joint))


def _circle_crossings(c1, r1, c2, r2):
    """The two points where circles (c1, r1) and (c2, r2) cross (complex), or none."""
    d = abs(c2 - c1)
    along = (d * d + r1 * r1 - r2 * r2) / (2 * d)
    if abs(along) > r1:
        return []
    across = math.sqrt(r1 * r1 - along * along)
    unit = (c2 - c1) / d
    return [c1 + unit * (along + 1j * sign * across) for sign in (1.0, -1.0)]


@pytest.mark.parametrize("joints", list(itertools.combinations(range(1, 5), 2)))
@pytest.mark.parametrize("make", [lambda: ftw.preset("planar4r"), arm4])
def test_a_corner_of_the_bad_locks_is_found_where_two_strata_cross(make, joints):
    # Lock S at (u, v) inside the box; with p free and q at its lower limit the end effector is on a
    # circle about joint p, with q free and p at its upper limit on a circle about joint q.  A point
    # where the two circles cross is on both strata at that lock: u must be among the corner angles.
    membership = importlib.import_module("ftw.membership")
    arm = make().with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [30, 40, 35, 45])
    box = limits.array
    p, q = [k for k in range(4) if k + 1 not in joints]
    rng = np.random.default_rng(sum(joints))
    found = 0
    for _ in range(6):
        q_a = rng.uniform(box[:, 0], box[:, 1])
        q_a[q] = arm.lower[q]
        q_b = q_a.copy()
        q_b[p], q_b[q] = arm.upper[p], rng.uniform(box[q, 0], box[q, 1])
        tip_a, tip_b = (_joint_position(arm, c, 4) for c in (q_a, q_b))
        c_a, c_b = _joint_position(arm, q_a, p), _joint_position(arm, q_b, q)
        for x in _circle_crossings(c_a, abs(tip_a - c_a), c_b, abs(tip_b - c_b)):
            point = np.array([[x.real, x.imag]])
            links, target, lock_box, locks, _ = membership._lock_setup(arm, point, box, joints)
            corners, failed = membership._corner_angles(links, target, lock_box, locks)
            assert not failed[0]
            u = q_a[joints[0] - 1]
            miss = np.abs(np.angle(np.exp(1j * (corners[0] - u))))
            assert np.nanmin(miss) < 1e-8, (x, np.degrees(u))
            found += 1
    assert found >= 4


@pytest.mark.slow
def test_three_locked_joints_of_a_5r_arm_against_brute_force():
    arm = arm5().with_tolerance(3)
    limits = ftw.symmetric_limits(arm, [20, 25, 20, 25, 20])
    points = ftw.measure.grid.make_grid(arm, 40).points
    exact = ftw.in_ws(arm, points, limits, (1, 3, 5))
    brute = brute_ws(arm, points, limits, (1, 3, 5), samples=9)
    assert exact.sum() > 50 and not (exact & ~brute).any()
    assert (brute & ~exact).sum() <= 0.05 * exact.sum()


@pytest.mark.parametrize("joints", [(1, 2), (1, 3), (2, 3)])
@pytest.mark.parametrize("make", [lambda: ftw.preset("planar4r"), arm4])
def test_a_corner_where_one_stratum_turns_back_is_found(make, joints):
    # The last free joint q turns with p at its upper limit: the end effector is on a circle about
    # joint q, whose centre moves with the second lock v.  A point on the envelope of those circles
    # at (u, v) (|x - c| = r, (x - c)·c' = 0) is where the curve G = 0 turns back in v: u must be
    # among the corner angles (the resultant of G and ∂G/∂v).
    membership = importlib.import_module("ftw.membership")
    arm = make().with_tolerance(2)
    box = ftw.symmetric_limits(arm, [30, 40, 35, 45]).array
    a, b = (j - 1 for j in joints)
    p, q = [k for k in range(4) if k + 1 not in joints]
    rng = np.random.default_rng(10 * a + b)
    found = 0
    for _ in range(4):
        config = rng.uniform(box[:, 0], box[:, 1])
        config[p] = arm.upper[p]
        centre = _joint_position(arm, config, q)
        # d(centre)/dv: the links from joint b up to joint q turn with v
        turn = sum(1j * arm.links[t] * np.exp(1j * np.sum(config[: t + 1])) for t in range(b, q))
        radius = abs(_joint_position(arm, config, 4) - centre)
        for sign in (1.0, -1.0):
            x = centre + radius * np.exp(1j * (np.angle(turn) + sign * np.pi / 2))
            links, target, lock_box, locks, _ = membership._lock_setup(
                arm, np.array([[x.real, x.imag]]), box, joints
            )
            corners, failed = membership._corner_angles(links, target, lock_box, locks)
            assert not failed[0]
            miss = np.abs(np.angle(np.exp(1j * (corners[0] - config[a]))))
            assert np.nanmin(miss) < 1e-7, (x, np.degrees(config[a]))
            found += 1
    assert found == 8


def test_corners_of_a_three_joint_free_chain_decide_as_a_fine_step(monkeypatch):
    # Two locks of a 5R arm leave three joints free (strata of degree 1, 2 and 4): with the corners
    # switched on for them, no row is left to the step, and the answers are those of cuts every
    # 0.02 deg on points near W12's boundary (the free-chain limit keeps the step by default).
    membership = importlib.import_module("ftw.membership")
    arm = arm5().with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20, 25, 20, 25, 20])
    grid = ftw.measure.grid.make_grid(arm, 40).points
    both = grid[in_wi(arm, grid, limits, 1) & in_wi(arm, grid, limits, 2)]  # the points the test runs on
    member = ftw.in_ws(arm, both, limits, (1, 2))
    inside, outside = both[member], both[~member]
    gap = np.linalg.norm(inside[:, None] - outside[None, :], axis=2)  # the points nearest the edge
    points = np.concatenate([inside[np.argsort(gap.min(1))[:30]], outside[np.argsort(gap.min(0))[:30]]])
    monkeypatch.setattr(membership, "CORNER_FREE_JOINTS", 3)
    links, target, box, locks, _ = membership._lock_setup(arm, points, limits.array, (1, 2))
    assert not membership._corner_angles(links, target, box, locks)[1].any()
    corners = ftw.in_ws(arm, points, limits, (1, 2))
    monkeypatch.setattr(membership, "EXACT_CORNERS", False)
    monkeypatch.setattr(membership, "LOCK_STEP", np.radians(0.02))
    fine = ftw.in_ws(arm, points, limits, (1, 2))
    assert 0 < corners.sum() < len(points) and (corners == fine).all()


def test_the_corners_of_a_wider_lock_box_hold_those_of_a_narrower_one():
    # What lets a tolerance-2 sweep find each point's corners once, for its widest box
    # (membership._WidestCuts): every corner for a narrower range of the second lock is among them.
    membership = importlib.import_module("ftw.membership")
    arm = ftw.preset("planar4r")
    points = ftw.measure.grid.make_grid(arm, 30).points
    wide, narrow = ftw.symmetric_limits(arm, [20, 40, 20, 20]), ftw.symmetric_limits(arm, [20, 10, 20, 20])
    found = []
    for limits in (wide, narrow):
        links, target, box, locks, _ = membership._lock_setup(arm, points, limits.array, (1, 2))
        corners, failed = membership._corner_angles(links, target, box, locks)
        found.append((membership._cuts([corners], *box[locks[0]]), failed))
    (big, big_failed), (small, small_failed) = found
    assert not (small_failed & ~big_failed).any()
    gap = np.abs(small[:, :, None] - big[:, None, :])
    missing = np.isfinite(small) & ~(np.nan_to_num(gap, nan=np.inf) <= 1e-9).any(axis=2)
    assert np.isfinite(small).sum() > 100 and not missing.any()
    assert np.isfinite(big).sum() > np.isfinite(small).sum()  # the wider box has more


def test_the_closed_form_angles_and_the_corners_decide_without_a_step(monkeypatch):
    # planar4r, S = {2, 3}, 20 deg everywhere: the closed-form critical angles, the corners and the
    # range ends decide (a step changes nothing); without the angles and the corners points are
    # wrongly kept (8 of 2,828 here).
    membership = importlib.import_module("ftw.membership")
    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [20] * 4)
    points = ftw.measure.grid.make_grid(arm, 60).points
    default = ftw.in_ws(arm, points, limits, [2, 3])
    monkeypatch.setattr(membership, "LOCK_STEP", 1e9)
    assert (ftw.in_ws(arm, points, limits, [2, 3]) == default).all()
    monkeypatch.setattr(membership, "_lock_critical_angles", lambda links, *a: np.empty((len(links), 0)))
    monkeypatch.setattr(
        membership,
        "_corner_angles",
        lambda links, *a: (np.empty((len(links), 0)), np.zeros(len(links), bool)),
    )
    assert (ftw.in_ws(arm, points, limits, [2, 3]) & ~default).sum() >= 4


def test_bad_locks_between_two_corners_are_found_without_a_step(monkeypatch):
    # planar4r (30, 40, 35, 45 deg), S = {1, 3}: for this point the locks with θ1 between two corners
    # (11.56 and 18.95 deg, no closed-form angle between them) and θ3 near 0 leave it unreachable.
    membership = importlib.import_module("ftw.membership")
    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [30, 40, 35, 45])
    point = np.array([[-0.2566666666666666, -0.07]])
    lock = limits.array.copy()
    lock[0], lock[2] = np.radians(15.2551), np.radians(-0.023)
    assert not brute_ws(arm, point, type("L", (), {"array": lock})(), [1, 3], samples=1)[0]
    monkeypatch.setattr(membership, "LOCK_STEP", 1e9)
    assert not ftw.in_ws(arm, point, limits, [1, 3])[0]
    monkeypatch.setattr(
        membership,
        "_corner_angles",
        lambda links, *a: (np.empty((len(links), 0)), np.zeros(len(links), bool)),
    )
    assert ftw.in_ws(arm, point, limits, [1, 3])[0]  # the closed-form angles alone miss them


def test_a_first_lock_of_zero_width_is_that_joint_frozen():
    arm = ftw.preset("planar4r")
    lock = np.radians(37.0)
    lower, upper, nominal = arm.lower.copy(), arm.upper.copy(), arm.nominal.copy()
    lower[1] = upper[1] = nominal[1] = lock
    frozen = ftw.Arm(arm.name, arm.links, lower, upper, nominal)
    limits = ftw.symmetric_limits(arm, [20] * 4).array.copy()
    limits[1] = lock
    points = ftw.measure.grid.make_grid(arm, 50).points
    two = ftw.in_ws(arm, points, limits, [2, 4])
    assert two.sum() > 100
    assert (two == ftw.in_wi(frozen, points, limits, 4)).all()


def test_locking_more_joints_only_shrinks_the_region():
    arm = arm5()
    limits = ftw.symmetric_limits(arm, [20, 25, 20, 25, 20])
    points = ftw.measure.grid.make_grid(arm, 20).points
    w13 = ftw.in_ws(arm, points, limits, [1, 3])
    w135 = ftw.in_ws(arm, points, limits, [1, 3, 5])
    assert w135.sum() > 0 and not (w135 & ~w13).any()
    assert not (w13 & ~ftw.in_wi(arm, points, limits, 3)).any()
    wide = ftw.symmetric_limits(arm, [20, 25, 30, 25, 20])
    assert not (ftw.in_ws(arm, points, wide, [1, 3]) & ~w13).any()  # W_S shrinks as a lock range grows


def test_a_lock_of_zero_width_is_one_joint_frozen():
    # Locking joint 4 of a 4R arm at exactly 0 deg is the 3R arm with l3 + l4 (joint 4 frozen there).
    arm = ftw.Arm.from_degrees(
        "4r", [0.4, 0.35, 0.3, 0.25], [-150, -140, -150, 0], [150, 140, 150, 0], [0, 40, 50, 0]
    )
    three = ftw.Arm.from_degrees("3r", [0.4, 0.35, 0.55], [-150, -140, -150], [150, 140, 150], [0, 40, 50])
    points = ftw.measure.grid.make_grid(three, 60).points
    four = ftw.in_ws(arm, points, ftw.symmetric_limits(arm, [20, 30, 25, 0]), [2, 4])
    assert four.sum() > 100
    assert (four == ftw.in_wi(three, points, ftw.symmetric_limits(three, [20, 30, 25]), 2)).all()


def test_tolerating_two_failures_end_to_end(capsys):
    import json

    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    areas = ftw.grid_areas(arm, limits, resolution=60)
    assert sorted(areas.sets) == ["A12", "A13", "A14", "A23", "A24", "A34"]
    member = ftw.membership(arm, ftw.measure.grid.make_grid(arm, 60).points, limits)
    assert areas.AF == pytest.approx(member.wf.sum() * (2 * arm.reach / 60) ** 2)
    assert set(member.ws) == set(arm.failure_sets())
    points = ftw.measure.grid.make_grid(arm, 60).points
    alone = ftw.in_ws(arm, points, limits, (1, 4))  # without the single-failure masks handed over
    assert (member.ws[(1, 4)] == alone).all() and alone.sum() > 100
    assert areas.sets["A14"] == pytest.approx(alone.sum() * (2 * arm.reach / 60) ** 2)
    assert 0 < areas.AF < min(areas.sets.values())
    from common import run_cli

    code, text, _ = run_cli(
        capsys,
        "area",
        "--robot",
        "planar4r",
        "--dtheta",
        *["20"] * 4,
        "--tolerate",
        "2",
        "--resolution",
        "60",
        "--json",
    )
    out = json.loads(text)
    assert code == 0
    assert out["AF"] == areas.AF and out["A24"] == areas.sets["A24"] and "A24" in out["errors"]
    with pytest.raises(ftw.FtwInputError) as info:
        ftw.in_wf(ftw.preset("planar4r").with_tolerance(2).with_failures([3]), [[0.5, 0.5]], limits)
    assert info.value.argument == "tolerate"


def test_a_4r_sweep_tolerating_two_equals_its_designs_one_at_a_time():
    # zero and off-step half-widths, on the first joint of some sets (1 in S) and not (3 in S)
    arm = ftw.preset("planar4r").with_tolerance(2)
    result = ftw.sweep(arm, [[0, 7.3, 20], [20], [0, 20], [20]], resolution=36, workers=1)
    assert np.nanmax(result.areas[:, 1]) > 0
    # each W_S's area is a column of its own, after A1 ... A4
    assert result.sets == ("A12", "A13", "A14", "A23", "A24", "A34") and result.areas.shape == (6, 12)
    for k in range(len(result.designs)):
        one = ftw.grid_areas(arm, ftw.symmetric_limits(arm, result.designs[k]), resolution=36)
        assert result.areas[k].tolist() == [one.A0, one.AF, *one.Ai, *[one.sets[s] for s in result.sets]]
    # and so is a list of limits (each design on its own)
    listed = ftw.sweep(arm, limits=[ftw.symmetric_limits(arm, d) for d in result.designs[:2]], resolution=36)
    assert listed.sets == result.sets and listed.areas.tolist() == result.areas[:2].tolist()


def test_a_sweep_tolerating_two_writes_and_reads_every_set_column(tmp_path):
    arm = ftw.preset("planar4r").with_tolerance(2).with_failures([1, 2, 4])
    result = ftw.sweep(arm, [[10, 20], [10], [10], [10]], resolution=30, workers=1, out=tmp_path / "s.csv")
    header = (tmp_path / "s.csv").read_text().splitlines()[0].split(",")
    assert header[4:14] == ["A0", "AF", "A1", "A2", "A3", "A4", "A12", "A14", "A24", "A0max"]
    for path in ("s.csv", "s.json"):
        again = ftw.read_sweep(tmp_path / path)
        assert again.sets == ("A12", "A14", "A24") and again.areas.tolist() == result.areas.tolist()
    # a 3-joint sweep keeps its columns
    three = ftw.sweep(ftw.preset("pa10"), [[10], [10], [10]], resolution=30, workers=1)
    assert three.sets == () and list(three.rows()[0])[:8] == ["d1", "d2", "d3", "A0", "AF", "A1", "A2", "A3"]


def test_4r_commands_end_to_end(capsys, tmp_path):
    import json

    from common import run_cli

    code, out, _ = run_cli(
        capsys, "area", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--resolution", "40"
    )
    assert code == 0 and "A4 " in out and "q4 [10, 50]" in out
    points = tmp_path / "p.csv"
    points.write_text("x,y\n0.5,0.9\n")
    code, out, _ = run_cli(
        capsys, "check", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--points", str(points)
    )
    assert code == 0 and "W4" in out.splitlines()[1]
    sweep = tmp_path / "s4.csv"
    argv = ["sweep", "--robot", "planar4r", "--from", *["10"] * 4, "--to", *["20"] * 4, "--step", "10"]
    code, out, _ = run_cli(capsys, *argv, "--resolution", "30", "--workers", "1", "--out", str(sweep))
    assert code == 0 and out.startswith("16 designs")
    assert sweep.read_text().splitlines()[0].startswith("d1,d2,d3,d4,A0,AF,A1,A2,A3,A4,A0max")
    code, out, _ = run_cli(capsys, "pareto", str(sweep), "--json")
    assert code == 0 and all("d4" in row and "A4" in row for row in json.loads(out))
    code, out, _ = run_cli(capsys, "figures", str(sweep), "--out", str(tmp_path / "fig"))
    assert code == 0 and (tmp_path / "fig" / "fig3_tradeoff_normalised.png").exists()
    # exact: every area of a single-failure 4R design, as the library gives them
    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [20] * 4)
    exact = ftw.exact_areas(arm, limits)
    code, out, err = run_cli(
        capsys, "area", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--method", "exact", "--json"
    )
    assert code == 0 and err == ""
    printed = json.loads(out)
    assert printed["AF"] == exact.AF and printed["A4"] == exact.Ai[3] and printed["A0"] == exact.A0
    code, out, err = run_cli(capsys, "boundary", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--json")
    assert code == 0 and json.loads(out)["areas"]["WF"] == exact.AF
    code, out, err = run_cli(
        capsys, "boundary", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--plot", str(tmp_path / "b")
    )
    assert code == 0 and "θ4 (deg)" in out and (tmp_path / "b" / "fig6_wf.png").exists()
    # two joints locking together: every W_S and WF exact here (tests below); where one does not
    # resolve, the rest is printed and it is named unresolved, exit status 3 (never a number
    # that is not exact)
    two = ftw.exact_areas(arm.with_tolerance(2), limits)
    argv = ["area", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--method", "exact", "--tolerate", "2"]
    code, out, err = run_cli(capsys, *argv)
    rows = dict(line.split(None, 1) for line in out.splitlines() if line[:1] == "A")
    assert code == 0 and err == ""
    assert rows["AF"].split()[0] == f"{two.AF:.6f}" and rows["A14"].split()[0] == f"{two.sets['A14']:.6f}"
    from ftw.measure import exact as exact_module

    cached = exact_module._ws_boundary

    def refuse_w14(arm, limits, name):
        if name == "W14":
            raise ftw.BoundaryError("W14: the boundary does not close near (1.0, 2.0) m")
        return cached(arm, limits, name)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(exact_module, "_ws_boundary", refuse_w14)
        code, out, err = run_cli(capsys, *argv)
    rows = dict(line.split(None, 1) for line in out.splitlines() if line[:1] == "A")
    assert code == 3 and err.count("\n") == 1 and "W14, WF" in err
    assert rows["A0"].strip() == f"{exact.A0:.6f}" and rows["A4"].strip() == f"{exact.Ai[3]:.6f}"
    assert rows["A12"].split()[0] == f"{two.sets['A12']:.6f}"
    assert all(rows[k].strip() == "unresolved" for k in ("AF", "A14", "AF/A0"))


@pytest.mark.parametrize(
    "make, dtheta",
    [
        (lambda: ftw.preset("planar4r"), [27.3, 14.4, 6.4, 5.6]),
        (arm4, [33.5, 36.9, 26.2, 30.5]),
        pytest.param(arm5, [25] * 5, marks=pytest.mark.slow),  # 135 s: a 5R grid at 160²
    ],
)
def test_exact_w0_of_any_arm_against_a_fine_grid(make, dtheta):
    from ftw.boundary import region_boundary

    arm = make()
    limits = ftw.symmetric_limits(arm, dtheta)
    boundary = region_boundary(arm, limits, "W0")
    resolution = 500 if arm.n == 4 else 160
    grid = ftw.grid_areas(arm, limits, resolution=resolution)
    length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
    cell = 2 * arm.reach / resolution
    # 6 standard deviations of the cell-counting error along a boundary of this length (as in
    # test_golden): a missing or wrong arc moves the area by far more.
    assert abs(boundary.area - grid.A0) < 6 * 0.33 * math.sqrt(length * cell**3)
    assert all(arc.kind == "arc" for arc in boundary.arcs)


def test_exact_w0max_of_the_free_4r_arm_is_the_annulus():
    from ftw.measure.exact import exact_a0max

    inf = math.inf
    links = [0.3, 0.5, 0.2, 0.25]
    arm = ftw.Arm.from_degrees("free4", links, [-inf] * 4, [inf] * 4, [0, 0, 0, 0])
    outer, inner = sum(links), max(0.0, 2 * max(links) - sum(links))
    assert exact_a0max(arm) == pytest.approx(math.pi * (outer**2 - inner**2), rel=1e-12)


def test_frozen_everything_and_one_moving_joint():
    # One moving joint: no area at all, and no redundancy; a message, not a silent 0.
    arm = ftw.Arm.from_degrees("f", [0.5, 0.4, 0.3], [0, 10, 0], [0, 10, 90], [0, 10, 0])
    limits = ftw.symmetric_limits(arm, [0, 0, 0])
    with pytest.raises(ftw.FtwInputError, match="an arm of 1 moving joint .3 in all. has no redundancy"):
        ftw.grid_areas(arm, limits, resolution=40)


def arm_n(n, dtheta=15.0):
    """An n-joint arm curled like planar4r (equal links, 1.2 m of reach) and θ* ± dtheta."""
    arm = ftw.Arm.from_degrees(f"{n}r", [1.2 / n] * n, [-150] * n, [150] * n, [0] + [25] * (n - 1))
    return arm, ftw.symmetric_limits(arm, [dtheta] * n)


@pytest.mark.parametrize("n", [6, 7, 8])
def test_every_configuration_inside_the_box_reaches_a_point_of_w0(n):
    # No false negative, up to eight joints: f(q) of any q in the box is in W0 by definition.
    arm, limits = arm_n(n)
    lower, upper = limits.array.T
    q = np.random.default_rng(n).uniform(lower, upper, (400, n))
    q[:50] = np.where(np.random.default_rng(0).random((50, n)) < 0.5, lower, upper)  # box corners
    assert ftw.in_w0(arm, ftw.forward(arm, q), limits).all()


def test_6r_membership_equals_brute_force():
    # W0 and one W_i of a 6R arm against sampling of every joint but the last two.
    arm, limits = arm_n(6, 20.0)
    points = np.random.default_rng(6).uniform(-0.9, 1.2, (700, 2))
    exact = ftw.in_w0(arm, points, limits)
    brute = brute_reach(arm.links, points, limits.array, 14)
    assert not (brute & ~exact).any()
    keep = far_from_boundary(lambda p: ftw.in_w0(arm, p, limits), points, 0.1)
    assert keep.sum() > 400 and exact[keep].sum() > 60
    assert (exact[keep] == brute[keep]).all()
    exact = ftw.in_wi(arm, points, limits, 2)
    brute = brute_wi(arm, limits, 2, points, 5, 12)
    keep = far_from_boundary(lambda p: ftw.in_wi(arm, p, limits, 2), points, 0.1)
    assert keep.sum() > 300 and exact[keep].sum() > 60 and (~exact[keep]).sum() > 30
    assert (exact[keep] == brute[keep]).all()


@settings(max_examples=15, deadline=None)
@given(
    st.lists(st.floats(0.1, 0.5), min_size=4, max_size=5),
    st.lists(st.floats(5.0, 170.0), min_size=10, max_size=10),
    st.integers(0, 2**31),
)
def test_the_end_of_range_test_equals_one_test_per_piece(links, widths, seed):
    # W0 from the first joint's lower limit and the strata configurations (_chain_reach) against
    # one test inside every piece between the first joint's breakpoints (the test before it).
    membership = importlib.import_module("ftw.membership")
    n = len(links)
    lower, upper = -np.radians(widths[:n]), np.radians(widths[5 : 5 + n])
    rng = np.random.default_rng(seed)
    points = rng.uniform(-sum(links), sum(links), (300, 2))
    chain = np.broadcast_to(np.asarray(links, complex), (300, n)).copy()
    box = np.stack([lower, upper], axis=1)
    target = points[:, 0] + 1j * points[:, 1]
    fast = membership._chain_reach(chain, target, box)
    assert (fast == membership._chain_reach_by_pieces(chain, target, box)).all()


def test_a_link_folded_back_onto_an_equal_one_against_brute_force():
    # Joint 3 at its limit of 180° folds link 3 back onto link 2 (equal lengths): on the strata
    # with joints 2 and 4 free, the segment from joint 2 to joint 4 has no length, so the line
    # does not fix joint 2's angle.  A configuration with fewer free joints is found instead.
    links, nominal = [0.5, 0.3, 0.3, 0.4], [0, 30, 160, 30]
    arm = ftw.Arm.from_degrees("fold", links, [-150] * 4, [150, 150, 180, 150], nominal)
    limits = ftw.symmetric_limits(arm, [30, 30, 20, 30])
    points = np.random.default_rng(3).uniform([-0.15, -0.75], [0.85, 0.6], (500, 2))
    exact = ftw.in_w0(arm, points, limits)
    brute = brute_reach(arm.links, points, limits.array, 200)
    assert not (brute & ~exact).any()
    keep = far_from_boundary(lambda p: ftw.in_w0(arm, p, limits), points, 0.02)
    assert keep.sum() > 350 and exact[keep].sum() > 60
    # Near the fold some points are reached only in a thin band of joint 1's angles, which the
    # lattice steps over (2 of 500 here): a fine lattice must then agree.
    differ = np.flatnonzero(keep & (exact != brute))
    assert len(differ) <= 5
    assert (brute_reach(arm.links, points[differ], limits.array, 1000) == exact[differ]).all()


def test_a_point_reached_only_by_a_folded_line():
    # Wide ranges: this point is reached only on strata whose line folds back (a sign pattern
    # other than all +); found by an independent review (least-squares witness to 1e-11 m).
    membership = importlib.import_module("ftw.membership")
    links = np.array([0.726642266119196, 0.1738994204762855, 0.6181454494082015, 0.8575675153814495])
    box = np.array(
        [
            [-1.4232820623146056, np.pi],
            [-2.540422261427695, np.pi],
            [-2.8035239924263666, np.pi],
            [-0.4165991573546779, 1.3059204950419447],
        ]
    )
    target = np.array([0.1447173554722242 - 0.26812644155883j])
    assert membership._chain_reach(links.astype(complex)[None, :], target, box).all()
    point = np.array([[target[0].real, target[0].imag]])
    assert brute_reach(links, point, box, 3000).all()


def test_a_point_on_no_stratum_is_found_at_the_lower_limit():
    # Joints 2-4 turn freely, so the only strata are the rest's lines, straight or folded:
    # circles of radius 0.75, 0.35, 0.25 and 0.15 m about joint 2.  These points stay 0.41 to
    # 0.69 m from joint 2 whatever joint 1's angle (±10°): they lie on no stratum, and only the
    # chain with joint 1 held at its lower limit finds them.
    inf = math.inf
    free = [-inf] * 3
    arm = ftw.Arm.from_degrees("free", [0.5, 0.3, 0.25, 0.2], [-10, *free], [10, inf, inf, inf], [0] * 4)
    limits = ftw.Limits.from_degrees(arm, [-10, -180, -180, -180], [10, 180, 180, 180])
    rng = np.random.default_rng(1)
    radius, angle = rng.uniform(0.5, 0.6, 300), rng.uniform(0, 2 * np.pi, 300)
    points = np.stack([0.5 + radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    assert ftw.in_w0(arm, points, limits).all()


def test_exact_w0_of_a_6r_arm_against_a_fine_count():
    from ftw.boundary import region_boundary

    arm, limits = arm_n(6, 20.0)
    boundary = region_boundary(arm, limits, "W0")
    resolution = 240
    cell = 2 * arm.reach / resolution
    centres = -arm.reach + cell * (np.arange(resolution) + 0.5)
    x, y = np.meshgrid(centres, centres)
    counted = ftw.in_w0(arm, np.stack([x.ravel(), y.ravel()], axis=1), limits).sum() * cell**2
    length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
    assert abs(boundary.area - counted) < 6 * 0.33 * math.sqrt(length * cell**3)
    assert all(arc.kind == "arc" for arc in boundary.arcs) and boundary.area > 0.5


def random_chain(n, seed):
    """A random n-joint arm (links 0.1-0.6 m, asymmetric limits, one joint in five free) and a
    random box of artificial limits inside its physical ones."""
    rng = np.random.default_rng(seed)
    links = rng.uniform(0.1, 0.6, n)
    lower, upper = -rng.uniform(60, 180, n), rng.uniform(60, 180, n)
    free = rng.random(n) < 0.2
    lower[free], upper[free] = -np.inf, np.inf
    middle = (np.maximum(lower, -170) + np.minimum(upper, 170)) / 2
    nominal = np.where(free, 0.0, middle * rng.uniform(0, 1, n))
    arm = ftw.Arm.from_degrees("r", links, lower, upper, nominal)
    room = np.minimum(nominal - np.maximum(lower, -400), np.minimum(upper, 400) - nominal)
    half = rng.uniform(0.05, 1, n) * np.minimum(room, 179)
    return arm, ftw.Limits.from_degrees(arm, nominal - half, nominal + half)


@pytest.mark.parametrize("n, seed", [(4, 1), (4, 2), (5, 3), (5, 4)])
def test_w0_swept_from_the_rests_boundary_equals_the_one_from_every_stratum(n, seed, monkeypatch):
    """From six joints on, W0's candidate arcs are swept from the exact boundary of what joints
    2 ... n reach (regions._swept_candidates) instead of taken from every stratum of the box.
    Forced on for 4R and 5R arms, it gives the same regions."""
    regions = importlib.import_module("ftw.boundary.regions")
    arm, limits = random_chain(n, seed)
    for region in ("W0", "W0max"):
        monkeypatch.setattr(regions, "RECURSIVE_W0_JOINTS", 99)
        strata = regions.region_boundary(arm, limits, region)
        with monkeypatch.context() as patched:
            patched.setattr(regions, "RECURSIVE_W0_JOINTS", 3)  # the 3-joint rest is swept too

            def only_for_2r(original):  # the 2-joint rest at the bottom takes its strata
                def candidates(arm, *args):
                    assert arm.n == 2, "a stratum was asked for: the swept candidates did not close"
                    return original(arm, *args)

                return candidates

            for name in ("chain_box_candidates", "box_candidates"):  # no falling back on them
                patched.setattr(regions, name, only_for_2r(getattr(regions, name)))
            swept = regions.region_boundary(arm, limits, region)
        assert swept.area == pytest.approx(strata.area, abs=1e-10) and strata.area > 0.01
        assert len(swept.arcs) == len(strata.arcs)
        for arc in swept.arcs:  # each condition names its own joint, in joint order
            others = [f"q{k}" for k in range(1, n + 1) if k != arc.joint]
            assert [text.split()[0] for text in arc.conditions] == others, arc.conditions


@pytest.mark.parametrize("width", [0.0, 1e-4, 0.2])
def test_w0_of_a_6r_arm_whose_rest_has_held_or_thin_joints(width):
    """Joints 3-6 held (or nearly): what joints 2-6 reach is a curve (or a band thinner than the
    joins), whose boundary has no area; W0 came out empty (A0 = 0) or 3e-8 m² short until such
    rests were sent to the strata (a review).  Against the strata and a grid count."""
    from ftw.boundary import region_boundary

    regions = importlib.import_module("ftw.boundary.regions")
    arm = ftw.Arm.from_degrees(
        "z6", [0.3, 0.25, 0.2, 0.2, 0.15, 0.1], [-170] * 6, [170] * 6, [0, 30, 20, 10, 20, 10]
    )
    low, high = np.array([-60, -30, 20, 10, 20, 10.0]), np.array([60, 90, 20, 10, 20, 10.0])
    low[2:] -= width / 2
    high[2:] += width / 2
    limits = ftw.Limits.from_degrees(arm, low, high)
    found = region_boundary(arm, limits, "W0")
    strata = regions._boundary_from_candidates(
        arm,
        "W0",
        regions.chain_box_candidates(arm, limits.array, [regions._ARTIFICIAL] * 6),
        lambda p: ftw.in_w0(arm, p, limits),
    )
    assert found.area == pytest.approx(strata.area, abs=1e-12) and found.area > 0.7
    if width == 0.2:  # the swept candidates: the same region
        assert regions._swept_candidates(arm, limits.array, [regions._ARTIFICIAL] * 6, "W0")
    else:
        with pytest.raises(ftw.BoundaryError, match="no range"):
            regions._swept_candidates(arm, limits.array, [regions._ARTIFICIAL] * 6, "W0")


def test_a0max_of_a_7r_arm_whose_strata_are_too_many_to_probe():
    """W0max of this 7R arm (wide asymmetric physical limits) has more than a million candidate
    pieces from its strata (unresolved before, after 8 s); swept from the rest's boundary it
    resolves in about a second, and equals a count of in_w0 on a grid."""
    from ftw.boundary import region_boundary

    arm = ftw.Arm.from_degrees(
        "r7",
        [0.2115, 0.1670, 0.2646, 0.1481, 0.2829, 0.3301, 0.4595],
        [-164.04, -66.22, -174.73, -146.41, -178.65, -74.25, -105.00],
        [120.27, 149.67, 97.32, 113.99, 93.14, 113.90, 121.20],
        [-15.41, 29.38, -25.59, -11.42, -27.06, 13.96, 5.70],
    )
    boundary = region_boundary(arm, arm.physical, "W0max")
    resolution = 150
    cell = 2 * arm.reach / resolution
    centres = -arm.reach + cell * (np.arange(resolution) + 0.5)
    x, y = np.meshgrid(centres, centres)
    counted = ftw.in_w0(arm, np.stack([x.ravel(), y.ravel()], axis=1), arm.physical).sum() * cell**2
    length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
    assert abs(boundary.area - counted) < 6 * 0.33 * math.sqrt(length * cell**3)
    assert boundary.area > 10


def test_a_region_with_more_pieces_than_ftw_probes_is_unresolved(monkeypatch, capsys):
    # W0max of a 7R arm with wide physical limits had 1.45 million candidate pieces and asked for
    # 33 GiB (a hostile run): past MAX_PIECES such a region is unresolved, exit 3, one line.
    regions = importlib.import_module("ftw.boundary.regions")
    exact = importlib.import_module("ftw.measure.exact")
    monkeypatch.setattr(regions, "MAX_PIECES", 20)
    monkeypatch.setattr(exact, "_A0MAX_CACHE", {})
    arm = ftw.preset("planar4r")
    with pytest.raises(ftw.BoundaryError, match="W0max has .* candidate pieces, more than the 20 ftw probes"):
        regions.region_boundary(arm, arm.physical, "W0max")
    assert math.isnan(ftw.exact_areas(arm, ftw.symmetric_limits(arm, [20] * 4), partial=True).A0max)
    from common import run_cli

    argv = ["area", "--robot", "planar4r", "--dtheta", "20", "20", "20", "20", "--method", "exact"]
    code, out, err = run_cli(capsys, *argv)
    assert code == 3 and err.count("\n") == 1 and "W0max" in err


def test_post_failure_regions_past_five_joints_are_unresolved_not_attempted(capsys):
    from ftw.measure.exact import resolved_boundaries

    arm, limits = arm_n(6, 20.0)
    parts, unresolved = resolved_boundaries(arm, limits)
    assert set(parts) == {"W0"}
    assert set(unresolved) == {*(f"W{j}" for j in range(1, 7)), "WF"}
    assert "W1 of a 6-joint arm is not computed exactly" in unresolved["W1"]
    areas = ftw.exact_areas(arm, limits, partial=True)
    assert areas.A0 == pytest.approx(parts["W0"].area) and math.isnan(areas.AF)


@pytest.mark.parametrize("n", [2, 4, 5, 8])
def test_forward_and_jacobian_use_every_link(n):
    # Eq. (1) summed over all n links (it once summed three), and J its exact derivative.
    rng = np.random.default_rng(n)
    links = rng.uniform(0.1, 1.0, n)
    arm = ftw.Arm("any", links, np.full(n, -3.0), np.full(n, 3.0), np.zeros(n))
    assert ftw.forward(arm, np.zeros(n)).tolist() == pytest.approx([links.sum(), 0.0])
    q = rng.uniform(-3, 3, size=(6, n))
    step = 1e-6
    numeric = np.stack(
        [(ftw.forward(arm, q + step * e) - ftw.forward(arm, q - step * e)) / (2 * step) for e in np.eye(n)],
        axis=-1,
    )
    assert np.abs(ftw.jacobian(arm, q) - numeric).max() < 1e-8
    if n != 3:
        with pytest.raises(ftw.FtwInputError, match=r"^arm: the canonical null vector"):
            ftw.null_vector(arm, q)


def test_nsga2_on_a_4r_arm_with_grid_areas(capsys):
    from ftw.optimize import optimise_limits
    from hostile_helpers import assert_user_error, run_inprocess

    result = optimise_limits(
        ftw.preset("planar4r"), method="grid", resolution=30, population=6, generations=2, workers=1
    )
    assert result.lower.shape[1] == 4 and (result.lower <= result.upper).all()
    assert np.isfinite(result.objectives).all() and (result.objectives >= 0).all()
    run = run_inprocess(capsys, "optimize", "--robot", "planar4r")
    assert_user_error(run, "--method", "3-joint")


@pytest.mark.parametrize("name", ["planar4r", "five"])
def test_manifold_slices_of_an_nr_arm_reach_the_point(name, tmp_path, capsys):
    from ftw.figures import _manifold_slices
    from hostile_helpers import run_inprocess

    arm = (
        ftw.preset("planar4r")
        if name == "planar4r"
        else ftw.Arm.from_degrees("five", [0.3] * 5, [-150] * 5, [150] * 5, [0, 20, 20, 20, 20])
    )
    point = [0.6, 0.5]
    found = [entry for entry in _manifold_slices(arm, point, None, 4) if entry[2] is not None]
    assert found
    for _, _, manifold, held in found:
        assert len(held) == arm.n - 3
        q = np.concatenate([np.tile(held, (len(manifold.q), 1)), manifold.q], axis=1)
        assert np.abs(ftw.forward(arm, q) - point).max() < 1e-12
    run = run_inprocess(
        capsys, "manifold", "--robot", "planar4r", "--point", "0.6", "0.5", "--plot", tmp_path / "m.png"
    )
    assert run.code == 0 and (tmp_path / "m.png").stat().st_size > 1000


def test_a_slice_without_configurations_is_named_not_dropped(tmp_path, capsys):
    """With joints 2 ... n - 3 held at θ*, some slices of θ1 reach no configuration: the plot's
    title and the command say which, rather than drawing fewer slices than asked for."""
    from ftw.figures import _manifold_slices, plot_manifolds
    from hostile_helpers import run_inprocess

    arm = ftw.Arm.from_degrees("r8", [0.15] * 8, [-150] * 8, [150] * 8, [0] + [25] * 7)
    point = [0.3, 0.2]
    entries = list(_manifold_slices(arm, point, None, 5))
    empty = [np.degrees(held[0]) for _, _, manifold, held in entries if manifold is None]
    assert 0 < len(empty) < 5
    tail = ftw.Arm.from_degrees("tail", [0.15] * 3, [-150] * 3, [150] * 3, [25] * 3)
    for _, _, manifold, held in entries:  # an empty slice is one the last three joints cannot reach
        angles = np.cumsum(held)
        base = np.sum(0.15 * np.exp(1j * angles))
        local = (complex(*point) - base) * np.exp(-1j * angles[-1])
        reached = ftw.in_w0(tail, [[local.real, local.imag]], tail.physical)[0]
        assert reached == (manifold is not None)
    artists = plot_manifolds(arm, point)
    assert artists["empty"] == pytest.approx(empty)
    assert "empty at θ1 = " in artists["axes"][1].get_title()
    robot = tmp_path / "r8.toml"
    robot.write_text(
        "links = [0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15]\nlower = [-150, -150, -150, -150, "
        "-150, -150, -150, -150]\nupper = [150, 150, 150, 150, 150, 150, 150, 150]\n"
        "nominal = [0, 25, 25, 25, 25, 25, 25, 25]\n"
    )
    run = run_inprocess(
        capsys, "manifold", "--robot-file", robot, "--point", "0.3", "0.2", "--plot", tmp_path / "m.png"
    )
    assert run.code == 0
    assert f"{len(empty)} slice" in run.out and "reach no configuration with joints 2-5 at θ*" in run.out


def test_a_2r_arm_has_its_workspace():
    """A 2R arm's W0 was empty (its first joint's feasible angles are isolated points, which the
    projection's piece test cannot find); every f(q) of the box is in W0, and the free arm's
    exact W0 is the annulus."""
    from ftw.robot import Arm, Limits

    arm = Arm.from_degrees(name="2r", links=[0.7, 0.4], lower=[-100, -150], upper=[120, 150], nominal=[0, 0])
    limits = Limits.from_degrees(arm, [-30, 20], [60, 140])
    rng = np.random.default_rng(7)
    q = rng.uniform(np.radians([-30, 20]), np.radians([60, 140]), (2000, 2))
    z = 0.7 * np.exp(1j * q[:, 0]) + 0.4 * np.exp(1j * q.sum(axis=1))
    assert ftw.in_w0(arm, np.stack([z.real, z.imag], axis=1), limits).all()
    # Beyond the reach, and inside the smallest radius the box allows (|l1 + l2 e^{i q2}|, q2 <= 140°).
    inner = abs(0.7 + 0.4 * np.exp(1j * np.radians(140)))
    assert not ftw.in_w0(arm, [[1.2, 0.0], [0.0, 0.99 * inner]], limits).any()
    free = Arm.from_degrees(name="2r", links=[0.7, 0.4], lower=[-180, -180], upper=[180, 180], nominal=[0, 0])
    area = ftw.region_boundary(free, Limits.from_degrees(free, [-180, -180], [180, 180]), "W0").area
    assert area == pytest.approx(np.pi * (1.1**2 - 0.3**2), rel=1e-12)


def test_manifold_of_an_nr_arm_at_full_reach_is_one_configuration(capsys):
    from common import run_cli

    code, out, _ = run_cli(capsys, "manifold", "--robot", "planar4r", "--point", "1.4", "0")
    assert code == 0 and "one configuration" in out and "dimensional" not in out
    code, out, _ = run_cli(capsys, "manifold", "--robot", "planar4r", "--point", "1.0", "0.2")
    assert code == 0 and "2-dimensional" in out


# ---------------------------------------------------------------------------------------------
# Exact post-failure boundaries of n-joint arms (single failures)


def test_a_4r_arm_with_a_frozen_last_joint_has_the_exact_areas_of_its_3r_arm():
    # Joint 4 of zero width at 0°: the arm is the 3R arm with links l1, l2, l3 + l4, and the
    # generic n-joint engine (strata of the arm left, their crossings) must give every area the
    # 3R closed forms give; W4 (joint 4 locked at its one angle) is the physical workspace.
    from ftw.measure.exact import exact_a0max

    four = ftw.Arm.from_degrees(
        "4r0",
        [0.4, 0.35, 0.3, 0.25],
        [-150, -140, -150, 0],
        [150, 140, 150, 0],
        [0, 40, 50, 0],
        failures=(1, 2, 3),
    )
    three = ftw.Arm.from_degrees("3r", [0.4, 0.35, 0.55], [-150, -140, -150], [150, 140, 150], [0, 40, 50])
    got = ftw.exact_areas(four, ftw.symmetric_limits(four, [30, 25, 20, 0]), boundaries=False)
    want = ftw.exact_areas(three, ftw.symmetric_limits(three, [30, 25, 20]), boundaries=False)
    for key in ("A0", "AF"):
        assert getattr(got, key) == pytest.approx(getattr(want, key), abs=1e-12)
    assert np.allclose(got.Ai[:3], want.Ai, rtol=0, atol=1e-12)
    assert got.Ai[3] == pytest.approx(exact_a0max(three), abs=1e-12)


def _frozen_last_joint_pairs(count):
    """(4R arm with joint 4 frozen at 0°, its limits, the 3R arm l1, l2, l3 + l4, its limits)."""
    rng = np.random.default_rng(5)
    while count:
        physical = rng.uniform(100, 170, 3)
        nominal = [0, *rng.uniform(-60, 60, 2)]
        links, last = list(rng.uniform(0.2, 0.6, 3)), rng.uniform(0.1, 0.4)
        four = ftw.Arm.from_degrees(
            "4r", [*links, last], [*-physical, 0], [*physical, 0], [*nominal, 0], (1, 2, 3)
        )
        three = ftw.Arm.from_degrees("3r", [*links[:2], links[2] + last], -physical, physical, nominal)
        dtheta = rng.uniform(3, 60, 3)
        try:
            limits, limits3 = ftw.symmetric_limits(four, [*dtheta, 0]), ftw.symmetric_limits(three, dtheta)
        except ftw.FtwInputError:
            continue
        count -= 1
        yield four, limits, three, limits3


def test_a_frozen_joint_is_folded_into_its_link_for_exact_areas():
    # Random 4R arms with joint 4 frozen at 0° and wide ranges: the n-joint engine left 14 of 40
    # such designs unresolved (a W2 or W3 that did not close); folded into the 3R arm (ftw.robot.
    # fold_frozen) every area is the 3R closed forms' to rounding, W4 that arm's A0max.
    from ftw.measure.exact import exact_a0max

    for four, limits, three, limits3 in _frozen_last_joint_pairs(10):
        got = ftw.exact_areas(four, limits, boundaries=False)
        want = ftw.exact_areas(three, limits3, boundaries=False)
        assert got.A0 == pytest.approx(want.A0, abs=1e-12) and got.AF == pytest.approx(want.AF, abs=1e-12)
        assert np.allclose(got.Ai[:3], want.Ai, rtol=0, atol=1e-12)
        assert got.Ai[3] == pytest.approx(exact_a0max(three), abs=1e-12)


def _frozen_5r():
    # Joint 1 frozen at 20° (a base offset), joint 4 at -30° (a bent link): the 3R arm left
    # has links 0.2, |0.4 + 0.25 e^{-30°i}|, 0.3 and shifted angles.
    arm = ftw.Arm.from_degrees(
        "f5",
        [0.3, 0.2, 0.4, 0.25, 0.3],
        [20, -100, -90, -30, -120],
        [20, 100, 90, -30, 120],
        [20, 0, 10, -30, 5],
        failures=(1, 2, 3, 5),
    )
    return arm, ftw.symmetric_limits(arm, [0, 30, 40, 0, 50])


@pytest.mark.parametrize("region", ["W0", "W1", "W2", "W3", "W4", "W5", "WF"])
def test_a_folded_boundary_is_told_in_the_full_arms_joints_and_coordinates(region):
    # Each curve of a region of the folded 5R arm, drawn from its (full-arm) joint angles, must
    # have the region on its left and not on its right (membership folds frozen joints on its
    # own), its Green's terms must sum to the area with the base offset, and the area must agree
    # with a 300² grid within its bound.
    from ftw.boundary import region_boundary

    arm, limits = _frozen_5r()
    boundary = region_boundary(arm, limits, region)
    test = {"W0": lambda p: ftw.in_w0(arm, p, limits), "WF": lambda p: ftw.in_wf(arm, p, limits)}
    member = test.get(region, lambda p: ftw.in_wi(arm, p, limits, int(region[1:])))
    assert boundary.arcs and sum(a.area for a in boundary.arcs) == pytest.approx(boundary.area, abs=1e-12)
    for arc in boundary.arcs:
        assert set(arc.fixed) | {arc.joint} == {1, 2, 3, 4, 5} and arc.fixed.get(4) == pytest.approx(
            math.radians(-30)
        )
        points = arc.points(9)[1:-1]
        step = np.gradient(points, axis=0)
        normal = np.stack([-step[:, 1], step[:, 0]], axis=1) / np.linalg.norm(step, axis=1)[:, None]
        assert member(points + 1e-6 * normal).all() and not member(points - 1e-6 * normal).any()
        # each curve's own Green's term, moved with the base offset: against its polygon
        x, y = arc.points(40001).T
        assert arc.area == pytest.approx(0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])), abs=1e-8)
    grid = ftw.grid_areas(arm, limits, resolution=300)
    key = {"W0": "A0", "WF": "AF"}.get(region, "A" + region[1:])
    value = grid.A0 if key == "A0" else grid.AF if key == "AF" else grid.Ai[int(region[1:]) - 1]
    assert abs(boundary.area - value) <= grid.errors[key]


def test_the_limits_of_a_frozen_joint_have_no_derivative():
    arm, limits = _frozen_5r()
    gradient = ftw.area_gradients(arm, limits, check_structure=False).values
    assert all(
        math.isnan(gradient[a][f"{side}{j}"]) for a in gradient for side in ("lower", "upper") for j in (1, 4)
    )
    moved = limits_array(limits, arm).copy()
    step = 1e-6
    moved[4, 0] += step
    ahead = ftw.exact_areas(arm, moved, boundaries=False)
    moved[4, 0] -= 2 * step
    behind = ftw.exact_areas(arm, moved, boundaries=False)
    assert gradient["A0"]["lower5"] == pytest.approx((ahead.A0 - behind.A0) / (2 * step), rel=1e-6)
    assert gradient["A5"]["lower5"] == pytest.approx((ahead.Ai[4] - behind.Ai[4]) / (2 * step), rel=1e-6)
    with pytest.raises(ftw.FtwInputError, match="joint 1 has a physical range of zero width"):
        ftw.area_gradients(arm, limits, links=True)


def test_frozen_joints_that_leave_no_arm_are_refused():
    # A joint frozen at 180° between two equal links folds them onto each other: the rigid link
    # is 0 m long (A0 came out 0, and the grid exited 0 with it; hostile review).
    with pytest.raises(ftw.FtwInputError, match=r"links: links 3-4 .*joint 4 at 180 deg.*moves nothing"):
        ftw.Arm.from_degrees(
            "f", [0.45, 0.5, 0.25, 0.25], [-94, -143, -150, 180], [94, 143, 150, 180], [0, 90, 90, 180]
        )
    # Two moving joints: no redundancy, however many joints the file lists.
    two = ftw.Arm.from_degrees("two", [0.45, 0.5, 0.45], [-94, 0, -150], [94, 0, 150], [0, 0, 90])
    with pytest.raises(
        ftw.FtwInputError, match=r"robot: an arm of 2 moving joints \(3 in all\) has no redundancy"
    ):
        ftw.exact_areas(two, ftw.symmetric_limits(two, [20, 0, 30]))
    with pytest.raises(ftw.FtwInputError, match=r"robot: an arm of 2 moving joints"):
        ftw.grid_areas(two, ftw.symmetric_limits(two, [20, 0, 30]), resolution=20)
    # Three moving joints of four tolerate one lock at a time, not two.
    with pytest.raises(
        ftw.FtwInputError, match=r"tolerate: an arm of 3 moving joints \(4 in all\) can tolerate at most 1"
    ):
        ftw.Arm.from_degrees(
            "t", [0.4, 0.3, 0.3, 0.2], [-150, -150, -150, 0], [150, 150, 150, 0], [0] * 4, tolerate=2
        )
    # Degrees beyond a turn either way (1e308 printed as inf before).
    with pytest.raises(ftw.FtwInputError, match=r"lower: joint 4: 1e\+308 deg is beyond ±360 deg"):
        ftw.Arm.from_degrees(
            "b", [0.4, 0.3, 0.3, 0.2], [-150, -150, -150, 1e308], [150, 150, 150, 1e308], [0, 0, 0, 1e308]
        )


def test_a_folded_condition_names_the_full_arms_angles():
    # Joint 3 frozen at 179.9°: the shorter arm's "q2 = 0° (... θ3 = 0 or π)" is told at the
    # full arm's angles, which the curve's own columns show.
    from ftw.boundary import region_boundary

    arm = ftw.Arm.from_degrees(
        "m", [0.45, 0.5, 0.2, 0.25], [-94, -143, 179.9, -150], [94, 143, 179.9, 150], [0, 90, 179.9, 90]
    )
    arcs = region_boundary(arm, ftw.symmetric_limits(arm, [24.4, 45.1, 0, 40.9]), "W1").arcs
    told = [a for a in arcs if "or π" in a.condition or "° or" in a.condition]
    assert told and all("or π" not in a.condition for a in told)
    for arc in told:
        held = float(arc.condition.split("q2 = ")[1].split("°")[0])
        assert held == pytest.approx(math.degrees(arc.fixed[2]), abs=1e-3)
        either = arc.condition.split("θ4 = ")[1].split(")")[0]  # "A° or B°"
        angles = [float(v.strip(" °")) for v in either.split(" or ")]
        assert arc.joint == 4 or min(abs(math.degrees(arc.fixed[4]) - v) for v in angles) < 1e-3


def _generic_wi(arm, limits, region):
    """W_i of a 3R arm by the n-joint engine instead of the 3R closed forms."""
    from ftw.boundary.candidates import chain_box_candidates
    from ftw.boundary.corners import chain_corner_candidates, chain_flip_candidates
    from ftw.boundary.regions import _boundary_from_candidates, _region_setup
    from ftw.membership import limits_array

    box, kinds, member = _region_setup(arm, limits_array(limits, arm), region)
    locked = int(region[1:]) - 1
    candidates = chain_box_candidates(arm, box, kinds) + chain_flip_candidates(arm, box, kinds, locked)
    corners = chain_corner_candidates(arm, box, kinds, locked)
    return _boundary_from_candidates(arm, region, candidates, member, corners)


def test_the_n_joint_engine_on_3r_arms_gives_the_3r_closed_forms():
    # The 3R W1-W3 use closed forms for their slice arcs, corner curves and notch circles; the
    # n-joint engine derives them from the strata of the arm left.  Random 3R arms and limits.
    from ftw.boundary import region_boundary

    rng = np.random.default_rng(7)
    compared = 0
    for k in range(25):
        arm = ftw.preset("pa10")
        dtheta = [24.4, 45.1, 40.9]
        if k:
            physical = rng.uniform(90, 170, 3)
            nominal = [0, *rng.uniform(-80, 80, 2)]
            arm = ftw.Arm.from_degrees(
                "r", list(rng.uniform(0.2, 0.6, 3)), list(-physical), list(physical), nominal
            )
            dtheta = rng.uniform(3, 60, 3)
        try:
            limits = ftw.symmetric_limits(arm, dtheta)
        except ftw.FtwInputError:
            continue
        for region in ("W1", "W2", "W3"):
            assert _generic_wi(arm, limits, region).area == pytest.approx(
                region_boundary(arm, limits, region).area, abs=1e-12
            )
            compared += 1
    assert compared >= 45


@pytest.mark.parametrize(
    "make, dtheta",
    [
        (lambda: ftw.preset("planar4r"), [20, 20, 20, 20]),
        (arm4, [33.5, 36.9, 26.2, 30.5]),
        pytest.param(arm5, [25] * 5, marks=pytest.mark.slow),
    ],
)
def test_exact_post_failure_areas_of_nr_arms_against_a_fine_grid(make, dtheta):
    # Each A_i and AF within 6 standard deviations of the cell-counting error along its boundary:
    # a missing or wrong arc moves an area by far more.
    arm = make()
    limits = ftw.symmetric_limits(arm, dtheta)
    parts = ftw.exact_boundaries(arm, limits)
    resolution = 400 if arm.n == 4 else 160
    grid = ftw.grid_areas(arm, limits, resolution=resolution)
    cell = 2 * arm.reach / resolution
    counted = {"WF": grid.AF, **{f"W{j + 1}": area for j, area in enumerate(grid.Ai)}}
    for name, area in counted.items():
        boundary = parts[name]
        length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
        assert abs(boundary.area - area) < 6 * 0.33 * math.sqrt(length * cell**3), name
    assert any(arc.kind == "corner" for name in counted for arc in parts[name].arcs)


def test_exact_post_failure_areas_of_a_4r_arm_are_monotone_and_nested():
    # A_i shrinks as joint i's locked range grows; WF ⊆ W0 and WF ⊆ W_i, so AF <= A0, A_i.
    arm = arm4()
    small = ftw.exact_areas(arm, ftw.symmetric_limits(arm, [10, 15, 10, 15]), boundaries=False)
    large = ftw.exact_areas(arm, ftw.symmetric_limits(arm, [25, 30, 20, 35]), boundaries=False)
    assert all(a > b for a, b in zip(small.Ai, large.Ai, strict=True))
    for result in (small, large):
        assert result.AF <= min(result.A0, *result.Ai) + 1e-12


def _region_cells(arm, limits, region, resolution):
    """Area of W0 or one W_i counted on a grid, and the grid's cell size."""
    from ftw.measure.grid import make_grid

    grid = make_grid(arm, resolution)
    if region == "W0":
        inside = ftw.in_w0(arm, grid.points, limits)
    else:
        inside = ftw.in_wi(arm, grid.points, limits, int(region[1:]))
    return inside.sum() * grid.cell_area, grid.cell


def _degrees_case(links, lower, upper, nominal, low, up, region):
    return {"links": links, "degrees": (lower, upper, nominal, low, up), "region": region}


@pytest.mark.parametrize(
    "case",
    [
        # a corner curve that merges tangentially into a notch circle at θ2 = 0 (links 1-2
        # straight): the corner's end now cuts the circle
        {"preset": "planar4r", "dtheta": [5, 50, 5, 5], "region": "W2"},
        # two corner curves on one slice circle that touch where it passes the touching point of a
        # stratum and its face (cut by the meeting search); random arm, full precision
        {
            "links": [0.40379835260860375, 0.4043555537866132, 0.5012120830808711, 0.25916881431398264],
            "upper": [2.6207678886511134, 2.3590142382040007, 2.5583151990725495, 1.4150743594247186],
            "nominal": [0.0, 0.6332700182193866, -0.6464896574917596, -0.8763941488031104],
            "low": [-0.9031718910909906, -0.27592712901957694, -1.5708616609069876, -1.398227593736419],
            "up": [0.9031718910909906, 1.54246716545835, 0.2778823459234685, -0.35456070386980165],
            "region": "W2",
        },
        # twin pieces: a circle piece and a corner piece between the same two vertices, about
        # 1e-7 m apart, both judged boundary; their parameter middles lie far apart, so only the
        # distance from each middle to the other piece tells them (the second also needs the
        # looser join, 1.4e-6 m)
        {
            "preset": "planar4r",
            "dtheta": [49.27516080599591, 49.436743435507154, 33.34290585731781, 20.719075904847788],
            "region": "W2",
        },
        {
            "preset": "planar4r",
            "dtheta": [29.669925541820692, 48.94167200297237, 17.953405151839426, 22.588155987505747],
            "region": "W2",
        },
        # two corner curves sharing a slice circle that touch where their other circles, about
        # one centre, reach equal radii at one lock: the meeting search skipped such pairs (W3)
        _degrees_case(
            [0.156, 0.201, 0.327, 0.458],
            [-85.5, -105.4, -81.8, -164.9],
            [85.5, 105.4, 81.8, 164.9],
            [-42.2, 0.0, -15.5, 0.0],
            [-82.94, -4.16, -30.49, -14.62],
            [-31.42, 4.16, -0.14, 14.62],
            "W3",
        ),
        # an arc of joint 4 inside the circle of the singular chain, tangent to it where joint 1
        # reaches its limit: pieces 1e-5 m long judged boundary on both circles (W0, closed with
        # the 1.5e-5 m join and checked on a lattice)
        _degrees_case(
            [0.397, 0.306, 0.53, 0.28],
            [-105.7, -169.9, -107.7, -116.3],
            [105.7, 169.9, 107.7, 116.3],
            [0.0, 25.6, 44.1, -14.5],
            [-28.35, -19.04, 29.91, -46.9],
            [28.35, 70.24, 58.29, 31.38],
            "W0",
        ),
        # two corner curves sharing a slice circle that touch (a double root): missed by the old
        # meeting search, and then its root search stopped with them 1.2e-9 m apart, above the
        # 1e-9 m that counts as meeting
        _degrees_case(
            [0.167, 0.463, 0.215, 0.358],
            [-109.9, -107.7, -145.0, -math.inf],
            [114.8, 79.4, 145.0, math.inf],
            [-8.2, 0.0, 1.4, -79.0],
            [-59.78, -24.42, -23.08, -129.83],
            [43.38, 8.46, 25.88, -59.12],
            "W2",
        ),
        # a free last joint: closes with the 1.4e-6 m join (vertices 2e-6 m apart)
        _degrees_case(
            [0.257, 0.395, 0.316, 0.422],
            [-61.4, -152.0, -141.5, -math.inf],
            [61.4, 152.0, 141.5, math.inf],
            [0.0, 29.6, -86.4, 65.8],
            [-16.36, -9.59, -123.09, 21.83],
            [16.36, 68.79, -66.23, 109.77],
            "W4",
        ),
    ],
)
def test_4r_post_failure_boundaries_that_once_did_not_close(case):
    if "preset" in case:
        arm = ftw.preset(case["preset"])
        limits = ftw.symmetric_limits(arm, case["dtheta"])
    elif "degrees" in case:
        lower, upper, nominal, low, up = case["degrees"]
        arm = ftw.Arm.from_degrees("r", case["links"], lower, upper, nominal)
        limits = ftw.Limits.from_degrees(arm, low, up)
    else:
        upper = np.array(case["upper"])
        arm = ftw.Arm("r", np.array(case["links"]), -upper, upper, np.array(case["nominal"]))
        limits = ftw.Limits(arm, np.array(case["low"]), np.array(case["up"]))
    boundary = ftw.region_boundary(arm, limits, case["region"])
    counted, cell = _region_cells(arm, limits, case["region"], 300)
    length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
    assert abs(boundary.area - counted) < 6 * 0.33 * math.sqrt(length * cell**3)


def test_a_boundary_closed_only_by_the_looser_join_must_pass_the_lattice_check(monkeypatch):
    # W0 of the arm above whose arc of joint 4 is tangent to the singular circle: it closes with
    # the 1.5e-5 m join only, and is refused when the lattice check refuses it.
    import ftw.boundary.regions as regions

    arm = ftw.Arm.from_degrees(
        "r",
        [0.397, 0.306, 0.53, 0.28],
        [-105.7, -169.9, -107.7, -116.3],
        [105.7, 169.9, 107.7, 116.3],
        [0.0, 25.6, 44.1, -14.5],
    )
    limits = ftw.Limits.from_degrees(arm, [-28.35, -19.04, 29.91, -46.9], [28.35, 70.24, 58.29, 31.38])
    checked = []

    def refuse(arm, found, member, points=None):
        checked.append(found.region)
        raise ftw.BoundaryError(f"{found.region}: refused")

    monkeypatch.setattr(regions, "_check_on_lattice", refuse)
    with pytest.raises(ftw.BoundaryError, match="does not close"):
        ftw.region_boundary(arm, limits, "W0")
    assert checked and set(checked) == {"W0"}


def test_a_4r_arm_with_a_free_joint_has_exact_post_failure_boundaries():
    # Joint 2 without limits (always free, always on its arcs: an infinite margin, which once
    # made a warning an error); W3 against a 300² grid.
    inf = math.inf
    arm = ftw.Arm.from_degrees(
        "free2",
        [0.30464485369972655, 0.3193964573656493, 0.5256902962377121, 0.23676637685403878],
        [-126.0110578562, -inf, -80.6691180703, -66.0661290066],
        [126.0110578562, inf, 80.6691180703, 66.0661290066],
        [0.0, -36.004901135, 25.1892823801, 9.9625060449],
    )
    limits = ftw.Limits.from_degrees(
        arm,
        [-27.65995507587287, -77.15484715378156, -1.909443996302473, -29.129004713756164],
        [27.65995507587287, 5.145044883713753, 52.2880087564921, 49.05401680349311],
    )
    boundary = ftw.region_boundary(arm, limits, "W3")
    counted, cell = _region_cells(arm, limits, "W3", 300)
    length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
    assert abs(boundary.area - counted) < 6 * 0.33 * math.sqrt(length * cell**3)


def test_a_2r_arm_has_no_exact_post_failure_areas_and_says_so(capsys, tmp_path):
    from hostile_helpers import assert_user_error, run_inprocess

    arm = ftw.Arm.from_degrees("2r", [1.0, 0.5], [-100, -100], [100, 100], [0, 0])
    with pytest.raises(ftw.FtwInputError, match="no redundancy"):
        ftw.exact_areas(arm, ftw.symmetric_limits(arm, [30, 30]), partial=True)
    assert ftw.region_boundary(arm, ftw.symmetric_limits(arm, [30, 30]), "W0").area > 0
    robot = tmp_path / "two.toml"
    robot.write_text("links = [1.0, 0.5]\nlower = [-100, -100]\nupper = [100, 100]\nnominal = [0, 0]\n")
    for command in (
        ["area", "--method", "exact", "--dtheta", "30", "30"],
        ["optimize", "--algorithm", "gradient"],
    ):
        assert_user_error(
            run_inprocess(capsys, *command, "--robot-file", str(robot)), "--robot-file", "redundancy"
        )


def test_wf_of_two_locks_is_never_the_single_failure_wf():
    # region_boundary("WF") once intersected W0 with the single-failure W_i whatever the arm's
    # tolerance: 0.3214 m² for planar4r tolerating two locks, whose WF is about 0.016 m².
    import dataclasses

    arm = dataclasses.replace(ftw.preset("planar4r"), tolerate=2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    from ftw.measure.exact import resolved_boundaries

    single = ftw.region_boundary(ftw.preset("planar4r"), limits, "WF").area
    parts, unresolved = resolved_boundaries(arm, limits)
    assert single == pytest.approx(0.321353, abs=1e-6) and parts["WF"].area == pytest.approx(
        0.016017, abs=1e-6
    )
    # and the rest of exact_areas' example (its doctest is skipped: this is the 30 s it costs)
    assert not unresolved and parts["W12"].area == pytest.approx(0.295019, abs=1e-6)
    assert parts["W0"].area == pytest.approx(0.609269, abs=1e-6)


def _enclosed(boundary, points):
    """Whether each point lies inside the boundary's loops (even-odd), from the loops densely sampled."""
    from matplotlib.path import Path

    inside = np.zeros(len(points), dtype=bool)
    for loop in boundary.loops:
        polygon = np.concatenate([arc.points(2000)[:-1] for arc in loop])
        inside ^= Path(polygon).contains_points(points)
    return inside


def _distance_to(boundary, points):
    samples = np.concatenate([arc.points(2000) for arc in boundary.arcs])
    return np.array([np.hypot(*(samples - p).T).min() for p in points])


@pytest.mark.parametrize(
    "joints",
    [
        (2, 3),
        pytest.param((1, 4), marks=pytest.mark.slow),
        pytest.param((1, 3), marks=pytest.mark.slow),
        pytest.param((3, 4), marks=pytest.mark.slow),
    ],
)
def test_exact_sets_of_two_locks_against_brute_force(joints):
    # W_S from its exact boundary against an independent brute force (a 41 x 41 lattice of locks,
    # the two free joints in closed form), on a lattice over the region's box: the exact region
    # holds no point that a lattice lock refutes (farther than 1 mm from its curves); the brute
    # force, which misses bad locks between its lattice points, may hold a few more.
    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    boundary = ftw.region_boundary(arm, limits, "W" + "".join(map(str, joints)))
    box = boundary.box
    x, y = np.meshgrid(
        np.linspace(box[0] - 0.02, box[2] + 0.02, 60), np.linspace(box[1] - 0.02, box[3] + 0.02, 60)
    )
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    exact = _enclosed(boundary, points)
    brute = brute_ws(arm, points, limits, joints, samples=41)
    assert exact.sum() > 300  # not a vacuous region
    refuted = np.flatnonzero(exact & ~brute)
    assert (_distance_to(boundary, points[refuted]) < 1e-3).all()
    extra = np.flatnonzero(brute & ~exact)
    assert len(extra) <= 0.02 * exact.sum()
    # and the exact region is what the membership test says at every point off the curves
    differ = np.flatnonzero(exact != ftw.in_ws(arm, points, limits, joints))
    assert (_distance_to(boundary, points[differ]) < 1e-4).all()


def test_exact_areas_of_two_locks_against_fine_counts():
    # Each A_S and AF within 6 standard deviations of the cell-counting error along its boundary,
    # counted on a lattice over the region's own box (WF: about 0.016 m², 2 mm cells).
    from ftw.measure.exact import areas_from_boundaries, resolved_boundaries

    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    parts, unresolved = resolved_boundaries(arm, limits)
    areas = areas_from_boundaries(arm, parts)
    assert not unresolved and sorted(areas.sets) == ["A12", "A13", "A14", "A23", "A24", "A34"]
    for name in ("W14", "WF"):
        boundary = parts[name]
        box = boundary.box
        cell = (box[2:] - box[:2]).max() / 100
        x, y = np.meshgrid(
            np.arange(box[0] - cell, box[2] + cell, cell), np.arange(box[1] - cell, box[3] + cell, cell)
        )
        points = np.stack([x.ravel(), y.ravel()], axis=1)
        if name == "WF":
            counted = ftw.in_wf(arm, points, limits).sum() * cell**2
        else:
            counted = ftw.in_ws(arm, points, limits, [1, 4]).sum() * cell**2
        length = sum(np.abs(np.diff(arc.points(200) @ np.array([1, 1j]))).sum() for arc in boundary.arcs)
        assert abs(boundary.area - counted) < 6 * 0.33 * math.sqrt(length * cell**3), name
    assert areas.sets["A14"] == parts["W14"].area and areas.AF == parts["WF"].area
    assert areas.AF < min(areas.sets.values()) and areas.AF <= areas.A0


@pytest.mark.slow
def test_with_joint_1_locked_the_base_circles_close_w14():
    # W14 turns with joint 1's lock about the base: its boundary runs along circles about the base
    # through the points of joint 4's corner curves nearest and farthest from it.  Without them its
    # pieces do not close.
    from ftw.boundary import regions

    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    found = ftw.region_boundary(arm, limits, "W14")
    assert any("joint 1 turns the corner" in arc.condition for arc in found.arcs)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(regions, "_base_circles", lambda *args: [])
        with pytest.raises(ftw.BoundaryError, match="does not close"):
            ftw.region_boundary(arm, limits, "W14")


def test_a_set_boundary_missing_a_loop_is_refused():
    # A whole loop of curves outside the candidate families would close without it: the lattice
    # check against the membership test refuses such a boundary instead of giving its area.
    import dataclasses

    from ftw.boundary import regions

    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [20] * 4)
    found = ftw.region_boundary(arm, limits, "W13")

    def member(points):
        return ftw.in_ws(arm, points, limits, [1, 3])

    regions._check_on_lattice(arm, found, member)  # the right boundary passes
    for loops in ([], found.loops[1:] if len(found.loops) > 1 else []):
        with pytest.raises(ftw.BoundaryError, match="misses a part of the region"):
            regions._check_on_lattice(arm, dataclasses.replace(found, loops=loops), member)


def test_an_exact_sweep_keeps_the_areas_that_resolve(monkeypatch):
    from common import leave_unresolved
    from ftw.measure import exact

    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [20] * 4)
    whole = exact.exact_areas(arm, limits, boundaries=False)
    leave_unresolved(monkeypatch, 3)
    row = exact.exact_areas_many(arm, [limits])[0]
    assert row[0] == whole.A0 and np.isnan(row[1]) and np.isnan(row[4])
    assert row[2] == whole.Ai[0] and row[5] == whole.Ai[3]


def test_limit_messages_name_the_side_and_the_joint(capsys):
    from hostile_helpers import assert_user_error, run_inprocess

    four = ["--robot", "planar4r"]
    run = run_inprocess(
        capsys, "area", *four, "--lower", "-20", "10", "10", "10", "--upper", "20", "50", "50", "160"
    )
    assert_user_error(run, "--upper", "joint 4", not_names=("--lower",))
    run = run_inprocess(
        capsys, "area", *four, "--lower", "-20", "10", "10", "10", "--upper", "20", "50", "50", "5"
    )
    assert_user_error(run, "--lower", "joint 4", "exceeds")
    run = run_inprocess(capsys, "segment", *four, "--through", "10", "10", "10", "20", "20", "20")
    assert_user_error(run, "--robot", "3-joint")
    free = ftw.Arm.from_degrees(
        "free", [0.35] * 4, [-150, -150, -math.inf, -150], [150, 150, math.inf, 150], [0, 30, 30, 30]
    )
    with pytest.raises(ftw.FtwInputError, match="^dtheta: joint 3: 200 deg; a half-width is at most 180 deg"):
        ftw.symmetric_limits(free, [10, 10, 200, 10])


def test_the_default_lattice_fits_a_joint_with_less_room_than_its_first_value():
    # A joint 3° from its physical limits gets the one value 3° (the default starts at 5°, which
    # once made `ftw sweep` with no --from/--to an error blamed on --to).
    from ftw.sweep import Lattice

    arm = ftw.Arm.from_degrees(
        "narrow", [0.35] * 4, [-150, 27, -150, -150], [150, 33, 150, 150], [0, 30, 30, 30]
    )
    lattice = Lattice.for_arm(arm)
    lattice.check(arm)
    assert lattice.values[1] == (3.0,)
    assert lattice.values[0][0] == 5.0 and lattice.values[0][-1] == 45.0


@pytest.mark.parametrize("joint", [0, 1, 2, 3])
def test_a_slice_is_the_chain_left_with_one_joint_held_by_brute_force(joint):
    # in_slice (paper Eq. 5: joint held at θ, the others within physical limits) against the chain
    # left (held_chain), one joint of it sampled and the last two solved, at a θ per point.
    arm = arm4()
    rng = np.random.default_rng(joint)
    points = rng.uniform(-1.3, 1.3, (300, 2))
    theta = rng.uniform(*arm.physical.array[joint], 300)
    got = in_slice(arm, points, joint, theta)
    rest = np.delete(arm.physical.array, joint, axis=0)
    want = np.zeros(len(points), dtype=bool)
    for k, (point, value) in enumerate(zip(points, theta, strict=True)):
        chain, moved = ftw.kinematics.held_chain(
            arm.links.astype(complex)[None, :], np.array([point[0] + 1j * point[1]]), joint, np.array([value])
        )
        want[k] = brute_reach(chain[0], np.array([[moved[0].real, moved[0].imag]]), rest, samples=3000)[0]
    far = far_from_boundary(lambda p: in_slice(arm, p, joint, theta), points, 0.01)
    assert far.sum() > 200 and got.any() and not got.all()
    assert np.array_equal(got[far], want[far])


def test_a_region_of_one_lock_lies_in_each_of_its_slices():
    # Wi = ∩ S(θ) over the lock range: what the exact boundary's slice filter relies on.
    arm = arm4()
    limits = ftw.symmetric_limits(arm, [20, 30, 25, 35])
    points = np.random.default_rng(5).uniform(-1.3, 1.3, (3000, 2))
    for joint in range(4):
        inside = in_wi(arm, points, limits, joint + 1)
        assert inside.sum() > 100
        for theta in np.linspace(*limits.array[joint], 5):
            assert not (inside & ~in_slice(arm, points, joint, theta)).any()


@pytest.mark.slow  # ~2 min: the region is done again with the frozen joints left in
def test_a_folded_region_that_does_not_close_is_done_again_unfolded():
    # Review: joint 1 frozen at 180°, joint 4 at -90°, joint 5 free.  The shorter arm's W3 does
    # not close; the full arm's W5 did before folding (1.223168, a 400² grid 1.222464 ± 0.0508),
    # and does again: a folded region that fails is computed with the joints left in.
    inf = math.inf
    lower, upper = [180, -160, -150, -90, -inf, -140], [180, 160, 150, -90, inf, 140]
    arm = ftw.Arm.from_degrees("c", [0.3, 0.35, 0.3, 0.2, 0.25, 0.2], lower, upper, [180, 0, 0, -90, 0, 0])
    limits = ftw.Limits.from_degrees(arm, [180, -30, -50, -90, -170, -20], [180, 40, 10, -90, 100, 60])
    areas = ftw.exact_areas(arm, limits, boundaries=False)
    assert areas.Ai[4] == pytest.approx(1.223167897825956, abs=1e-9)


@pytest.mark.slow
def test_an_exact_sweep_of_two_locks_equals_its_designs():
    # 40 s: exact sweeps take a tolerance of two; a set that does not resolve is NaN, the rest kept
    arm = ftw.preset("planar4r").with_tolerance(2)
    from ftw.measure import exact

    result = ftw.sweep(arm, [[20], [20], [20], [20, 40]], method="exact", workers=1)
    assert len(result.designs) == 2
    exact._WI_CACHE.clear()  # the designs one at a time computed afresh, not read from the sweep's
    for k, dtheta in enumerate(result.designs):
        one = ftw.exact_areas(arm, ftw.symmetric_limits(arm, dtheta), boundaries=False, partial=True)
        np.testing.assert_array_equal(result.areas[k], [one.A0, one.AF, *one.Ai, *one.sets.values()])
    assert np.isfinite(result.areas[0]).all()  # Δθ = 20° on every joint: all six sets resolve
    assert result.areas[0][1] == pytest.approx(0.016017, abs=1e-6)  # AF, as in the README


def test_a_set_that_closes_only_without_the_base_circles():
    # W13 with Δθ1 = Δθ3 = 30°: the circles about the base add cuts next to its curves that keep
    # the pieces from closing; without them it closes (and passes the lattice check).
    arm = ftw.preset("planar4r").with_tolerance(2)
    found = ftw.region_boundary(arm, ftw.symmetric_limits(arm, [30, 10, 30, 10]), "W13")
    assert found.area == pytest.approx(0.878612, abs=1e-6)
    assert not any("joint 1 turns" in arc.condition for arc in found.arcs)


def test_an_exact_sweep_of_two_locks_journals_every_design():
    # seconds a design: Ctrl-C must keep each finished one, so each is its own journalled chunk
    from ftw.sweep import _configuration

    two = ftw.preset("planar4r").with_tolerance(2)
    meta = _configuration(two, [[10, 20]] * 4, None, "exact", 200, (1, 2, 3, 4))[0]
    assert meta["designs_per_chunk"] == 1
    one = _configuration(ftw.preset("planar4r"), [[10, 20]] * 4, None, "exact", 200, (1, 2, 3, 4))[0]
    assert "designs_per_chunk" not in one  # single failures: as before (the same configuration key)


def test_an_unresolved_region_is_drawn_as_such(monkeypatch, tmp_path, capsys):
    # ftw boundary --plot: a region that does not resolve gets a figure saying so, not the figure
    # of an earlier design left in the folder
    from common import leave_unresolved, run_cli

    argv = ["boundary", "--robot", "pa10", "--dtheta", "24.4", "45.1", "40.9", "--plot", str(tmp_path)]
    assert run_cli(capsys, *argv)[0] == 0
    leave_unresolved(monkeypatch, 2)
    code, out, err = run_cli(capsys, *argv, "--force")
    assert code == 3 and err.count("\n") == 1
    assert "WF unresolved" in (tmp_path / "fig6_wf.svg").read_text()


def test_a_closed_set_boundary_missing_a_thin_strip_is_refused():
    # W13 of planar4r with Δθ = 40, 20, 40, 20: with or without the circles about the base the
    # pieces close, but miss a strip about the base 0.6 mm wide over 63° (a vertex of the other
    # lock's region, whose circle is not a candidate; about 1.8e-4 m²).  The square lattice alone
    # caught it only by one lucky point (review); the polar lattice of spokes catches it.
    # Membership with the corners of the bad locks (exact for two locks) puts a few of the pieces'
    # probes out (bad locks within 0.04 deg of corners, witnessed in closed form), and the pieces
    # no longer close for this design; the test keeps the membership of the 0.25 deg step, under
    # which they close, to hold the polar lattice to its job.
    from ftw.boundary import regions

    membership = importlib.import_module("ftw.membership")
    arm = ftw.preset("planar4r").with_tolerance(2)
    limits = ftw.symmetric_limits(arm, [40, 20, 40, 20])
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(membership, "EXACT_CORNERS", False)
        # the square lattice off: the polar one must refuse it on its own
        patch.setattr(regions, "_square_lattice", lambda arm: np.zeros((0, 2)))
        with pytest.raises(ftw.BoundaryError, match="misses a part of the region"):
            ftw.region_boundary(arm, limits, "W13")


def test_exact_set_columns_follow_the_failure_sets_whatever_order_the_areas_come_in(monkeypatch, tmp_path):
    # The exact path of the set columns without the 20-60 s of a real tolerance-2 design: each
    # area stands in as a number that names it, handed over in reverse order.
    import types

    from ftw.measure import exact

    arm = ftw.preset("planar4r").with_tolerance(2).with_failures([1, 2, 4])

    def fake(arm_, limits, **kwargs):
        half = float(np.degrees(arm_.nominal[0] - limits[0, 0]))
        sets = {"A24": half + 0.24, "A14": half + 0.14, "A12": half + 0.12}
        return types.SimpleNamespace(
            A0=half + 1, AF=half + 0.01, Ai=tuple(half + 0.1 * j for j in range(1, 5)), sets=sets
        )

    monkeypatch.setattr(exact, "exact_areas", fake)
    monkeypatch.setattr(exact, "exact_a0max", lambda arm_: 100.0)
    result = ftw.sweep(arm, [[10, 20], [10], [10], [10]], method="exact", workers=1, out=tmp_path / "s.csv")
    assert result.sets == ("A12", "A14", "A24")
    for k, half in enumerate((10, 20)):
        np.testing.assert_allclose(result.areas[k, 6:], [half + 0.12, half + 0.14, half + 0.24])
    again = ftw.read_sweep(tmp_path / "s.csv")
    assert again.sets == result.sets and again.areas.tolist() == result.areas.tolist()
