"""Gradient optimisation on exact areas (ftw.maximise_area, ftw.exact_front)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ftw
from ftw import ascent
from ftw.ascent import exact_front, maximise_area
from hostile_helpers import assert_user_error, run_inprocess


@pytest.fixture(scope="module")
def symmetric_optimum():
    return maximise_area(ftw.preset("pa10"))


def test_symmetric_af_optimum_beats_the_lattices_and_is_verified(symmetric_optimum):
    arm = ftw.preset("pa10")
    best = symmetric_optimum
    # the exact 5° lattice's best AF is 0.300924 at [15, 30, 30]; the 1° designs around the
    # optimum reach 0.304680 at [16, 30, 28]
    assert best.value > 0.3046795
    for d in ([15, 30, 30], [16, 30, 28], [16, 29, 27], [17, 30, 28]):
        assert ftw.exact_areas(arm, ftw.symmetric_limits(arm, d), boundaries=False).AF < best.value
    grid = ftw.grid_areas(arm, best.limits, resolution=200)
    assert abs(grid.AF - best.value) <= grid.errors["AF"]
    assert best.limits.dtheta is not None
    # a local optimum: no small move of any half-width gains area
    for j in range(3):
        for step in (-0.05, 0.05):
            moved = np.degrees(best.limits.dtheta)
            moved[j] += step
            assert (
                ftw.exact_areas(arm, ftw.symmetric_limits(arm, moved), boundaries=False).AF
                <= best.value + 1e-9
            )


def test_asymmetric_optimum_is_at_least_the_symmetric_and_nsga2s(symmetric_optimum):
    # NSGA-II on exact areas, asymmetric, 5,000 evaluations (ftw optimize --asymmetric
    # --population 100 --generations 50, seed 0): its best AF is 0.457146 m², at limits centred
    # near 0° on joints 2 and 3.  Seeded only around θ* = (0, 90, 90)°, the gradient solve
    # stopped at 0.328689; the scattered seeds (_Problem.scattered) find 0.461301.
    arm = ftw.preset("pa10")
    best = maximise_area(arm, symmetric=False)
    assert best.value >= symmetric_optimum.value and best.value > 0.457146
    # Searched over the whole physical range: q3 below θ*3 - 180° = -90° (earlier versions capped
    # every joint at θ* ± 180°, which held q3 at -90° and AF at 0.460777).
    assert best.limits.lower[2] < np.radians(-90.5)
    assert ftw.exact_areas(arm, best.limits, boundaries=False).AF == pytest.approx(best.value, abs=1e-12)
    grid = ftw.grid_areas(arm, best.limits, resolution=200)
    assert abs(grid.AF - best.value) <= grid.errors["AF"]
    assert (best.limits.lower <= best.limits.upper).all()
    assert (best.limits.lower >= arm.lower - 1e-12).all() and (best.limits.upper <= arm.upper + 1e-12).all()


@pytest.mark.slow  # ~25 s: two symmetric solves and the asymmetric one
def test_the_asymmetric_optimum_of_an_equal_link_arm_is_at_least_its_symmetric_one():
    # Three 1 m links, ±180° physical: the symmetric optimum, Δθ = (18.21, 111.34, 111.34)°, sits
    # on a kink (equal links given equal ranges); the asymmetric solves from the lattice used to
    # end at 3.562108 m², 2e-5 below it (one stayed on its seed, 15/105/105).
    arm = ftw.Arm.from_degrees("equal", [1, 1, 1], [-180] * 3, [180] * 3, [0, 0, 0])
    symmetric = maximise_area(arm)
    assert symmetric.value == pytest.approx(3.562127, abs=1e-6)
    assert maximise_area(arm, symmetric=False).value >= symmetric.value


def test_cli_gradient_optimum_json(capsys):
    run = run_inprocess(capsys, "optimize", "--algorithm", "gradient", "--objective", "A0", "--json")
    assert run.code == 0, run.err
    out = json.loads(run.out)
    assert out["objective"] == "A0" and out["evaluations"] > 0
    # A0 is largest with the widest limits the physical range allows
    assert out["A0_over_A0max"] == pytest.approx(
        ftw.exact_areas(
            ftw.preset("pa10"), ftw.symmetric_limits(ftw.preset("pa10"), out["dtheta"]), boundaries=False
        ).A0
        / out["A0max"],
        abs=1e-12,
    )
    assert out["dtheta"][1] == pytest.approx(53.0, abs=1e-6)


def test_bad_gradient_invocations(capsys, tmp_path):
    assert_user_error(run_inprocess(capsys, "optimize", "--algorithm", "gradient", "--out", "x.csv"), "--out")
    assert_user_error(run_inprocess(capsys, "optimize", "--out", "x.csv"), "--out")
    two = tmp_path / "two.toml"
    two.write_text(
        'name = "two"\nlinks = [0.4, 0.35, 0.3, 0.2]\nlower = [-150, -150, -150, -150]\n'
        "upper = [150, 150, 150, 150]\nnominal = [0, 30, 30, 30]\ntolerate = 2\n"
    )
    run = run_inprocess(
        capsys, "optimize", "--algorithm", "gradient", "--robot-file", str(two), "--links", "free"
    )
    assert_user_error(run, "tolerates 2 joints")


def test_a_budget_of_exact_evaluations_stops_the_solve_at_its_best_design(capsys):
    # --evaluations N: the local solve stops after N exact evaluations, at the best design it
    # evaluated (never worse than its seed), and says so; the areas printed are that design's.
    arm = ftw.preset("pa10")
    lines = []
    short = ftw.maximise_area(arm, evaluations=2, progress=lines.append)
    assert short.stopped is not None and "after 2 exact evaluations" in short.stopped
    assert sum(line.startswith("exact evaluation") for line in lines) == 2
    full = ftw.maximise_area(arm)
    assert full.stopped is None and full.value >= short.value - 1e-12
    exact = ftw.exact_areas(arm, short.limits)
    assert short.value == exact.AF
    assert_user_error(run_inprocess(capsys, "optimize", "--evaluations", "3"), "--evaluations")


def test_a_4r_arm_is_seeded_by_the_best_designs_of_a_grid_sweep(monkeypatch):
    # n > 3: the seeding lattice is ranked by one grid sweep and only its best few are evaluated
    # exactly.  Here 3 values a joint (81 designs) at a coarse grid, to stay quick.
    from ftw import ascent
    from ftw.sweep import Lattice, sweep

    monkeypatch.setattr(ascent, "GRID_SEED_DESIGNS", 81)
    monkeypatch.setattr(ascent, "GRID_SEED_RESOLUTION", 40)
    arm = ftw.preset("planar4r")  # physical ±150°, θ* = (0, 30, 30, 30)
    lattice = Lattice([50, 100, 150], [40, 80, 120], [40, 80, 120], [40, 80, 120])
    result = sweep(arm, lattice, resolution=40)
    for objective, column in (("AF", 1), ("A0", 0)):
        best = result.designs[np.argsort(-result.areas[:, column], kind="stable")[: ascent.GRID_SEEDS_RANKED]]
        seeds = ascent._grid_seeds(ascent._Problem(arm, True, arm.failures), objective)
        assert np.allclose(np.degrees(seeds), best, atol=1e-9)
    asymmetric = ascent._grid_seeds(ascent._Problem(arm, False, arm.failures), "AF")
    order = np.argsort(-result.areas[:, 1], kind="stable")[: ascent.GRID_SEEDS_RANKED]
    half = np.radians(result.designs[order])
    assert np.allclose(asymmetric, np.concatenate([arm.nominal - half, arm.nominal + half], axis=1))
    # the solve starts a little inside the lattice design (off the kinks of equal limits)
    shrink = 1.0 - ascent.GRID_SEED_JITTER * np.arange(1, 5) / 4
    problem = ascent._Problem(arm, False, arm.failures)
    inside = ascent._off_lattice(problem, asymmetric[0])
    assert np.allclose(inside[4:] - inside[:4], (asymmetric[0][4:] - asymmetric[0][:4]) * shrink)
    assert np.allclose(inside[4:] + inside[:4], 2 * arm.nominal)


def test_the_exact_front_of_a_4r_arm_starts_from_a_grid_sweeps_front(monkeypatch, tmp_path, capsys):
    # n > 3: no exact 5° lattice; the seeds are designs spread along a grid sweep's front, each
    # evaluated exactly, and every solve has a budget.  Every point printed is exact (checked
    # against exact_areas), the front is undominated, and no seed dominates any of its points.
    from ftw import ascent
    from ftw.pareto import pareto_mask

    monkeypatch.setattr(ascent, "GRID_SEED_DESIGNS", 81)
    monkeypatch.setattr(ascent, "GRID_SEED_RESOLUTION", 40)
    arm = ftw.Arm.from_degrees(
        "small4", [0.4, 0.35, 0.3, 0.2], [-150, -120, -130, -110], [150, 120, 130, 110], [0, 20, -20, 10]
    )
    front = exact_front(arm, points=3, evaluations=2, workers=1)
    assert front.lattice is not None and len(front.lattice.designs) == 81
    problem = ascent._Problem(arm, True, arm.failures)
    seeds, seed_ratios, _ = ascent._grid_front(problem, 3, lattice=front.lattice)
    assert 1 <= len(seeds) <= 3 and front.evaluations <= len(seeds) + 3 * 2 + 3
    points = front.objectives
    assert pareto_mask(points).all()
    for seed in seed_ratios:
        assert not np.any((seed >= points - 1e-9).all(axis=1) & (seed > points + 1e-9).any(axis=1))
    for lower, upper, a0, af in zip(front.lower, front.upper, front.A0, front.AF, strict=True):
        exact = ftw.exact_areas(arm, ftw.Limits.from_degrees(arm, lower, upper))
        assert (a0, af) == pytest.approx((exact.A0, exact.AF), abs=1e-9)
    # The CLI, with its budget in the file's key.
    path = tmp_path / "arm.toml"
    path.write_text(
        'name = "small4"\nlinks = [0.4, 0.35, 0.3, 0.2]\nlower = [-150, -120, -130, -110]\n'
        "upper = [150, 120, 130, 110]\nnominal = [0, 20, -20, 10]\n"
    )
    argv = ["optimize", "--algorithm", "gradient", "--objective", "front", "--robot-file", str(path)]
    run = run_inprocess(capsys, *argv, "--points", "3", "--evaluations", "2", "--workers", "1")
    assert run.code == 0, run.err
    assert run.out.startswith("exact front, symmetric limits, F = {1, 2, 3, 4}: ")


def test_every_solve_of_an_n_joint_front_has_the_budget(monkeypatch):
    # With --links free, a point whose free-links solve finds nothing better is solved again with
    # the seed's links held (a second problem): that solve has the budget too (review: it had none,
    # 25 exact 4R evaluations where 2 were asked for).
    from ftw import ascent

    monkeypatch.setattr(ascent, "GRID_SEED_DESIGNS", 81)
    monkeypatch.setattr(ascent, "GRID_SEED_RESOLUTION", 40)
    budgets = []

    def nothing_better(problem, start, objective, constraints=(), iterations=80, *, budget=None, **_):
        budgets.append((problem.link_bounds is not None, budget))
        return np.asarray(start, dtype=float), False

    monkeypatch.setattr(ascent, "_solve", nothing_better)
    arm = ftw.Arm.from_degrees(
        "small4", [0.4, 0.35, 0.3, 0.2], [-150, -120, -130, -110], [150, 120, 130, 110], [0, 20, -20, 10]
    )
    exact_front(arm, points=2, evaluations=2, workers=1, links=True)
    assert {free for free, _ in budgets} == {True, False}  # both problems were solved
    assert {budget for _, budget in budgets} == {2}


@pytest.mark.slow
def test_exact_front_is_never_dominated_by_the_lattice(tmp_path):
    from ftw.sweep import Lattice, sweep

    arm = ftw.preset("pa10")
    lattice = sweep(arm, Lattice.for_arm(arm), method="exact")
    front = exact_front(arm, points=12, lattice=lattice)
    # Refining adds solves across the widest gaps and designs between neighbours: a larger
    # hypervolume, every point still a real design with its exact areas.
    refined = exact_front(arm, points=12, lattice=lattice, refine=6, workers=2)
    assert refined.hypervolume > front.hypervolume + 1e-4
    # the same designs and areas on one process as on two
    alone = exact_front(arm, points=12, lattice=lattice, refine=6, workers=1)
    for name in ("lower", "upper", "A0", "AF"):
        assert np.array_equal(getattr(alone, name), getattr(refined, name)), name
    old = {tuple(row) for row in np.round(front.lower, 9)}
    new = [k for k, row in enumerate(np.round(refined.lower, 9)) if tuple(row) not in old]
    assert len(new) >= 4
    for k in np.array(new)[np.linspace(0, len(new) - 1, 4).astype(int)]:
        limits = ftw.Limits(arm, np.radians(refined.lower[k]), np.radians(refined.upper[k]))
        areas = ftw.exact_areas(arm, limits, boundaries=False)
        assert (areas.A0, areas.AF) == pytest.approx((refined.A0[k], refined.AF[k]), abs=1e-12)
    objectives = lattice.objectives[np.isfinite(lattice.objectives).all(axis=1)]
    for point in np.concatenate([front.objectives, refined.objectives]):
        dominated = (objectives[:, 0] >= point[0] - 1e-9) & (objectives[:, 1] > point[1] + 1e-9)
        assert not dominated.any(), point
    csv = front.to_csv().splitlines()
    assert csv[0].startswith(
        "lower1,lower2,lower3,upper1,upper2,upper3,d1,d2,d3,A0,AF,A0_over_A0max,AF_over_A0"
    )
    assert len(csv) == len(front.A0) + 1


def test_codesign_keeps_the_reach_and_gains_on_the_pa10_links(symmetric_optimum):
    arm = ftw.preset("pa10")
    best = maximise_area(arm, links=True)
    assert best.arm.links.sum() == pytest.approx(arm.links.sum(), abs=1e-9)
    assert (best.arm.links >= 0.05 * 1.4 - 1e-12).all()
    assert np.array_equal(best.arm.lower, arm.lower) and np.array_equal(best.arm.upper, arm.upper)
    assert best.value > 1.3 * symmetric_optimum.value
    grid = ftw.grid_areas(best.arm, best.limits, resolution=200)
    assert abs(grid.AF - best.value) <= grid.errors["AF"]
    with pytest.raises(ftw.FtwInputError, match=r"^link_bounds: the links' bounds"):
        maximise_area(arm, links=True, link_bounds=[0.1, 0.2])


def test_codesign_with_bounds_the_arm_itself_breaks_keeps_the_sum():
    # pa10's 0.45, 0.5, 0.45 m lie outside these bounds: the seed is moved inside, sum kept
    best = maximise_area(ftw.preset("pa10"), links=True, link_bounds=[0.5, 0.6, 0.2, 0.5, 0.5, 0.6])
    assert best.arm.links.sum() == pytest.approx(1.4, abs=1e-9)
    assert (best.arm.links >= [0.5 - 1e-12, 0.2 - 1e-12, 0.5 - 1e-12]).all()
    assert (best.arm.links <= [0.6 + 1e-12, 0.5 + 1e-12, 0.6 + 1e-12]).all()


@pytest.mark.slow
def test_cli_front_writes_its_csv_and_figure(capsys, tmp_path):
    out, plot = tmp_path / "front.csv", tmp_path / "front.png"
    run = run_inprocess(
        capsys,
        "optimize",
        "--algorithm",
        "gradient",
        "--objective",
        "front",
        "--points",
        "4",
        "--out",
        out,
        "--plot",
        plot,
    )
    assert run.code == 0, run.err
    rows = out.read_text().splitlines()
    assert rows[0].startswith("lower1,") and len(rows) >= 2  # the solves' designs and the lattice's
    assert len(set(rows[1:])) == len(rows) - 1  # no design twice
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_front_options_are_refused_elsewhere(capsys, tmp_path):
    assert_user_error(
        run_inprocess(capsys, "optimize", "--algorithm", "gradient", "--plot", tmp_path / "f.png"), "--plot"
    )
    assert_user_error(run_inprocess(capsys, "optimize", "--plot", tmp_path / "f.png"), "--plot")
    assert_user_error(run_inprocess(capsys, "optimize", "--refine", "5"), "--refine")
    # given on the command line, an option that would be ignored is refused, default value or not
    for args, name in (
        (["--points", "6"], "--points"),
        (["--objective", "A0"], "--objective"),
        (["--refine", "0"], "--refine"),
        (["--algorithm", "gradient", "--objective", "AF", "--points", "6"], "--points"),
        (["--algorithm", "gradient", "--objective", "AF", "--refine", "0"], "--refine"),
    ):
        assert_user_error(run_inprocess(capsys, "optimize", *args), name)
    # a trailing slash names a folder (click's Path would drop it), refused before any work
    out = str(tmp_path / "front.csv") + "/"
    assert_user_error(
        run_inprocess(capsys, "optimize", "--algorithm", "gradient", "--objective", "front", "--out", out),
        "--out",
    )
    assert_user_error(
        run_inprocess(capsys, "optimize", "--algorithm", "gradient", "--objective", "AF", "--refine", "5"),
        "--refine",
    )


def test_read_front_reads_what_to_csv_wrote(tmp_path):
    from ftw.ascent import ExactFront, read_front

    arm = ftw.preset("pa10")
    a0max = ftw.measure.exact.exact_a0max(arm)
    lower = np.array([[-20.0, 50.0, 60.0], [-10.0, 70.0, 70.0]])
    upper = np.array([[20.0, 130.0, 120.0], [10.0, 110.0, 110.0]])
    found = [
        ftw.exact_areas(arm, ftw.Limits.from_degrees(arm, lo, hi))
        for lo, hi in zip(lower, upper, strict=True)
    ]
    a0, af = np.array([f.A0 for f in found]), np.array([f.AF for f in found])
    front = ExactFront(arm, lower, upper, True, a0, af, a0max, 7)
    path = tmp_path / "front.csv"
    path.write_text(front.to_csv(), encoding="utf-8")
    again = read_front(path, arm)
    assert np.array_equal(again.lower, front.lower) and np.array_equal(again.upper, front.upper)
    assert np.allclose(again.objectives, front.objectives, rtol=1e-9) and again.symmetric
    # Ratios only (a front from elsewhere): the areas follow from them.
    only = tmp_path / "ratios.csv"
    only.write_text("A0_over_A0max,AF_over_A0\n0.2,0.5\n0.1,0.7\n", encoding="utf-8")
    assert np.allclose(read_front(only, arm).objectives, [[0.2, 0.5], [0.1, 0.7]], rtol=1e-12)
    for text, words in (
        ("x,y\n1,2\n", "is not a front CSV"),
        ("A0_over_A0max,AF_over_A0\n", "has no designs"),
    ):
        bad = tmp_path / "bad.csv"
        bad.write_text(text, encoding="utf-8")
        with pytest.raises(ftw.FtwInputError, match=f"front: .*{words}"):
            read_front(bad, arm)
    with pytest.raises(ftw.FtwInputError, match="front: cannot read"):
        read_front(tmp_path / "missing.csv", arm)
    # A front of the same number of joints but another failure set, links or physical range is
    # refused by its designs (hostile review: such a file was drawn as this arm's front).
    another = "was written for another arm or failure set"
    with pytest.raises(ftw.FtwInputError, match=f"front: .*{another}: design 2 has A0 .* F = {{1, 2}}"):
        read_front(path, arm, failures=[1, 2])
    longer = ftw.Arm.from_degrees("l", [0.45, 0.48, 0.5], [-94, -143, -150], [94, 143, 150], [0, 90, 90])
    with pytest.raises(ftw.FtwInputError, match="front: .*was written for another arm"):
        read_front(path, longer)  # (its A0max tells, before any design is evaluated)
    # joint 1 turned, the same A0max
    turned = ftw.Arm.from_degrees("t", arm.links, [-10, -143, -150], [178, 143, 150], [0, 90, 90])
    with pytest.raises(ftw.FtwInputError, match=f"front: .*{another}: design 1's limits lie outside"):
        read_front(path, turned)


@pytest.mark.slow  # ~60 s (the exact 5° lattice, then six co-design solves): keeps the default run < 10 min
def test_codesigned_front_keeps_the_reach_and_dominates_the_lattice():
    """--links free on the front: each design its own links (sum = reach) and its own A0max, each
    verified by an independent exact computation on that arm; no lattice design dominates it."""
    from ftw.optimize import hypervolume

    arm = ftw.preset("pa10")
    front = exact_front(arm, points=6, links=True)
    assert front.links.shape == (len(front.A0), 3)
    assert np.allclose(front.links.sum(axis=1), 1.4, atol=1e-9)
    for k in range(len(front.A0)):
        own = ftw.Arm(arm.name, front.links[k], arm.lower, arm.upper, arm.nominal)
        areas = ftw.exact_areas(own, ftw.Limits(own, np.radians(front.lower[k]), np.radians(front.upper[k])))
        assert areas.A0 == pytest.approx(front.A0[k], rel=1e-9) and areas.AF == pytest.approx(
            front.AF[k], rel=1e-9
        )
        assert areas.A0max == pytest.approx(front.A0max[k], rel=1e-9)
    lattice = front.lattice.objectives[front.lattice.pareto]
    for point in front.objectives:
        assert not ((lattice[:, 0] >= point[0] + 1e-9) & (lattice[:, 1] >= point[1] + 1e-9)).any()
    assert front.hypervolume > 1.02 * hypervolume(lattice)  # 6 targets; 50 give 1.26 times
    assert (np.abs(front.links - arm.links).max(axis=1) > 1e-3).any()
    columns = front.to_csv().splitlines()[0]
    assert "link1,link2,link3,A0max" in columns


def test_gradient_refuses_what_it_would_ignore(capsys, tmp_path):
    base = ("optimize", "--algorithm", "gradient")
    for extra, name in ((["--compare", "x.csv"], "--compare"), (["--population", "8"], "--population")):
        assert_user_error(run_inprocess(capsys, *base, *extra), name, "nsga2")
    same = tmp_path / "same.png"
    run = run_inprocess(capsys, *base, "--objective", "front", "--out", same, "--plot", same)
    assert_user_error(run, "--plot")
    assert not same.exists()


def test_link_bounds_take_one_row_per_link():
    from ftw.ascent import check_link_bounds

    arm = ftw.preset("pa10")
    assert check_link_bounds(arm, [[0.1, 1.0]] * 3).tolist() == [[0.1, 1.0]] * 3
    assert check_link_bounds(arm, [0.1, 1.0] * 3).tolist() == [[0.1, 1.0]] * 3


def test_exact_areas_many_refuses_what_it_cannot_do():
    arm = ftw.preset("pa10")
    with pytest.raises(ftw.FtwInputError, match="^limits: expected an"):
        ftw.exact_areas_many(arm, None)
    one = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    assert ftw.exact_areas_many(arm, [one])[0, 1] == ftw.exact_areas(arm, one).AF


@pytest.mark.slow
def test_codesigned_front_is_never_worse_than_the_fixed_links_front():
    """The arm's own links are a co-design too: with as few targets as 3 (where the free-link solves
    find nothing better), the co-designed front still holds what the fixed-link solves find."""
    arm = ftw.preset("pa10")
    fixed = exact_front(arm, points=3)
    free = exact_front(arm, points=3, links=True, lattice=fixed.lattice)
    assert free.hypervolume >= fixed.hypervolume - 1e-12


def test_a_refined_front_from_a_small_lattice():
    # Fast (a 27-design seeding lattice): refining adds area, every new point is a real design with
    # its exact areas, and one process gives the same front as two.
    from ftw.sweep import Lattice, sweep

    arm = ftw.preset("pa10")
    lattice = sweep(arm, Lattice.from_range([5, 5, 5], [45, 45, 45], 20), method="exact", workers=1)
    front = exact_front(arm, points=4, lattice=lattice, workers=1)
    refined = exact_front(arm, points=4, lattice=lattice, refine=4, workers=2)
    alone = exact_front(arm, points=4, lattice=lattice, refine=4, workers=1)
    assert refined.hypervolume > front.hypervolume
    for name in ("lower", "upper", "A0", "AF"):
        assert np.array_equal(getattr(alone, name), getattr(refined, name)), name
    old = {tuple(row) for row in np.round(front.lower, 9)}
    new = [k for k, row in enumerate(np.round(refined.lower, 9)) if tuple(row) not in old]
    assert new
    k = new[len(new) // 2]
    areas = ftw.exact_areas(arm, ftw.Limits(arm, np.radians(refined.lower[k]), np.radians(refined.upper[k])))
    assert (areas.A0, areas.AF) == pytest.approx((refined.A0[k], refined.AF[k]), abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"progress": 5}, "^progress: expected a function of \\(done, total\\), got int"),
        ({"lattice": "x"}, "^lattice: expected the SweepResult of ftw.sweep, got str"),
        ({"links": True, "link_bounds": [[0.1, 0.5]] * 3}, "^link_bounds: give MIN MAX .* or 4 pairs; got 6"),
        ({"links": True, "link_bounds": [0.3, 0.1]}, "^link_bounds: link 1: MIN 0.3 m exceeds MAX 0.1 m"),
    ],
)
def test_bad_front_arguments_are_named_before_any_work(kwargs, words):
    # Hostile review: a bad progress or lattice failed after 12 s with a bare TypeError or
    # AttributeError; link bounds had other words than the CLI's.
    with pytest.raises(ftw.FtwInputError, match=words):
        exact_front(ftw.preset("planar4r"), points=2, evaluations=1, workers=1, **kwargs)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"symmetric": "no"}, "^symmetric: expected True or False, got 'no'"),
        ({"symmetric": None}, "^symmetric: expected True or False, got None"),
        ({"links": "fixed"}, "^links: expected True or False, got 'fixed'"),
        ({"link_bounds": [[0.1, 0.2]] * 3}, "^link_bounds: applies with links=True"),
    ],
)
@pytest.mark.parametrize("function", ["maximise_area", "exact_front"])
def test_the_optimisers_check_their_options_as_the_cli_does(function, kwargs, words):
    # Hostile review: links="fixed" co-designed the links, symmetric="no" ran symmetric and None
    # asymmetric, and maximise_area ignored link bounds given without links.
    call = maximise_area if function == "maximise_area" else exact_front
    with pytest.raises(ftw.FtwInputError, match=words):
        call(ftw.preset("pa10"), workers=1, **kwargs)


def test_maximise_area_names_a_progress_that_is_not_a_function():
    with pytest.raises(ftw.FtwInputError, match="^progress: expected a function of a line of text, got int"):
        maximise_area(ftw.preset("pa10"), progress=3)


def test_asymmetric_limits_are_searched_over_the_whole_physical_range():
    # Hostile review: every joint was held within θ* ± 180°, so pa10's q2, q3 (θ* = 90°) could not
    # go below -90° (physical -143°, -150°): the asymmetric A0 optimum stopped at 5.323951 m²,
    # below the physical range's own 5.404341.  A joint without limits keeps one turn about θ*.
    arm = ftw.preset("pa10")
    box = np.array(ascent._Problem(arm, False, arm.failures).bounds)
    assert np.allclose(box, np.concatenate([arm.physical.array] * 2))
    lower, upper = [-np.inf, -120, -150], [np.inf, 120, 150]
    free = ftw.Arm.from_degrees("free", [0.4, 0.4, 0.3], lower, upper, [30, 0, 0])
    box = np.array(ascent._Problem(free, False, free.failures).bounds)
    assert np.allclose(np.degrees(box[0]), [-150, 210])


def test_a_joint_of_a_full_turn_is_searched_within_its_own_range():
    # Review: a ±180° joint with θ* = 90° was searched over θ* ± 180° = [-90°, 270°]; NSGA-II then
    # proposed limits beyond 180° and failed ("leaves the physical range [-180, 180]").
    pytest.importorskip("pymoo")
    from ftw.optimize import optimise_limits

    arm = ftw.Arm.from_degrees("turn", [0.4, 0.3, 0.3], [-180, -150, -150], [180, 150, 150], [90, 0, 0])
    assert np.allclose(np.degrees(arm.search_box), [[-180, 180], [-150, 150], [-150, 150]])
    box = np.array(ascent._Problem(arm, False, arm.failures).bounds)  # the gradient solves' too
    assert np.allclose(np.degrees(box[:3]), [[-180, 180], [-150, 150], [-150, 150]])
    for symmetric in (True, False):
        found = optimise_limits(
            arm, symmetric=symmetric, population=8, generations=2, method="grid", resolution=30, workers=1
        )
        assert (np.asarray(found.lower) >= -180 - 1e-9).all() and (
            np.asarray(found.upper) <= 180 + 1e-9
        ).all()


def test_the_front_of_an_arm_with_three_moving_joints_starts_from_its_exact_lattice(monkeypatch):
    # Hostile review: a 4R arm with a frozen joint took the grid-seeded path of arms of more moving
    # joints (3 designs, hypervolume 0.020268 against 0.048398 from its exact lattice).
    def refuse(*args, **kwargs):
        raise AssertionError("the grid-seeded path of arms of more than 3 moving joints")

    monkeypatch.setattr(ascent, "_grid_front", refuse)
    arm = ftw.Arm.from_degrees(
        "frozen4", [0.4, 0.3, 0.3, 0.4], [-150, 20, -150, -150], [150, 20, 150, 150], [0, 20, 30, 30]
    )
    front = exact_front(arm, points=2, evaluations=2, workers=1)
    assert len(front.A0) >= 2 and (front.lower[:, 1] == 20).all()


def test_two_fronts_report_their_progress_as_one_bar():
    # Review: the asymmetric front (the symmetric front first, then its own) reported (1, 4),
    # (2, 4), (5, 8), ...: the total changed and the CLI's bar, sized by the first call, overran.
    calls = []
    first, second = ascent._shared_progress(lambda done, total: calls.append((done, total)), 5, 8)
    for done in range(0, 8):
        first(done, 7)
    for done in range(0, 12):
        second(done, 11)
    assert {total for _, total in calls} == {13}
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)
    assert calls[-1] == (13, 13) and calls[7] == (5, 13)
    assert ascent._shared_progress(None, 5, 8) == (None, None)


@pytest.mark.parametrize(
    "lower, upper, nominal",
    [(-np.inf, np.inf, theta) for theta in (0, 280, 300, 320, 359)]
    + [(-359, 1, 1), (-1, 359, -1), (-180, 180, 180), (-181, 181, 180), (-200, 250, 37)],
)
def test_every_design_of_the_search_box_is_a_design(lower, upper, nominal):
    # Review: for a joint without limits and θ* of 284-359° the box was 2π plus a rounding step
    # wide and Limits refused it ("at most 360 deg"); for [-359°, 1°] with θ* = 1° it left θ* out.
    arm = ftw.Arm.from_degrees("t", [0.4, 0.3, 0.3], [lower, -150, -150], [upper, 150, 150], [nominal, 0, 0])
    box = arm.search_box
    assert box[0, 0] <= arm.nominal[0] <= box[0, 1]
    assert box[0, 1] - box[0, 0] <= 2 * np.pi + 1e-12
    ftw.Limits(arm, box[:, 0], box[:, 1])  # the whole box, and each end alone
    ftw.Limits(arm, box[:, 0], box[:, 0])
    ftw.Limits(arm, box[:, 1], box[:, 1])


@pytest.mark.slow  # ~25 s: an asymmetric front and the symmetric one it starts from
def test_the_asymmetric_front_reports_progress_on_one_fixed_total():
    calls = []
    exact_front(
        ftw.preset("pa10"), points=2, symmetric=False, refine=1, progress=lambda d, t: calls.append((d, t))
    )
    assert len({total for _, total in calls}) == 1
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)
    assert calls[-1][0] == calls[-1][1]


P2_FRONT_ROW = "0.9931996225279837,0.2223491697225404,0.18377810425869173,0.22387158097845095"


@pytest.mark.parametrize(
    ("header", "row", "words"),
    [
        # limits swapped, AF 10 % high: the re-evaluation raised an input error, which skipped the check
        (
            "lower1,lower2,lower3,upper1,upper2,upper3,A0,AF,A0_over_A0max,AF_over_A0",
            "24.4,135.1,130.9,-24.4,44.9,49.1,0.9931996225279837,0.2445840866947944,0.18377810425869173,0.2462587",
            "front.csv, design 1: joint 1's lower limit 24.4 is above its upper limit -24.4",
        ),
        # a co-designed front with a NaN link: the message named --links
        (
            "lower1,lower2,lower3,upper1,upper2,upper3,link1,link2,link3,A0,AF,A0max,A0_over_A0max,AF_over_A0",
            "-24.4,44.9,49.1,24.4,135.1,130.9,nan,0.5,0.45,0.99319962,0.2445840,5.4043414,0.18377810,0.2462587",
            r"front.csv, design 1: its links must be positive lengths in metres, got \[nan, 0.5, 0.45\]",
        ),
        # a sweep's CSV has both ratio columns: it was told it had not
        (
            "d1,d2,d3,A0,AF,A1,A2,A3,A0max,A0_over_A0max,AF_over_A0,pareto",
            "24.4,45.1,40.9,0.99,0.22,1,1,1,5.4,0.18,0.22,1",
            r"front.csv is a sweep \(ftw sweep\), not a front",
        ),
    ],
)
def test_a_front_file_that_is_not_this_arms_front_is_refused(tmp_path, header, row, words):
    from ftw.ascent import read_front

    path = tmp_path / "front.csv"
    path.write_text(f"{header}\n{row}\n", encoding="utf-8")
    with pytest.raises(ftw.FtwInputError, match=f"^front: .*{words}"):
        read_front(path, ftw.preset("pa10"))
    # the same file with the P2 design the right way round is this arm's front
    if header.startswith("lower") and "link1" not in header:
        path.write_text(f"{header}\n-24.4,44.9,49.1,24.4,135.1,130.9,{P2_FRONT_ROW}\n", encoding="utf-8")
        assert read_front(path, ftw.preset("pa10")).objectives.shape == (1, 2)


def test_a_front_of_ratios_and_limits_alone_has_its_limits_checked(tmp_path):
    # Review: the reversed-limit check ran only on designs with area columns.
    from ftw.ascent import read_front

    path = tmp_path / "front.csv"
    header = "lower1,lower2,lower3,upper1,upper2,upper3,A0_over_A0max,AF_over_A0"
    path.write_text(f"{header}\n24.4,135.1,130.9,-24.4,44.9,49.1,0.18,0.22\n", encoding="utf-8")
    with pytest.raises(ftw.FtwInputError, match="design 1: joint 1's lower limit 24.4 is above its upper"):
        read_front(path, ftw.preset("pa10"))
    path.write_text(f"{header}\n-24.4,44.9,49.1,24.4,135.1,130.9,0.18,0.22\n", encoding="utf-8")
    assert read_front(path, ftw.preset("pa10")).objectives.tolist() == [[0.18, 0.22]]
