"""Speed of ftw's main jobs, printed as seconds and as ratios to baselines run in the same process.

Run:  python benchmarks/bench.py            (all)
      python benchmarks/bench.py grid       (only the grid figures; also: exact, kernel, nr, nr-large,
                                             tolerate, gradient, explore, cluster,
                                             sets, sets-small, sets-random, reach)
"""

from __future__ import annotations

import contextlib
import itertools
import os
import statistics
import sys
import time

import numpy as np

import ftw
from ftw.sweep import Lattice


def timed(function, repeat=1):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return best, value


@contextlib.contextmanager
def kernel(mode):
    """FTW_KERNEL set to ``mode`` inside (ftw.membership reads it at every 3R test)."""
    before = os.environ.get("FTW_KERNEL")
    os.environ["FTW_KERNEL"] = mode
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("FTW_KERNEL", None)
        else:
            os.environ["FTW_KERNEL"] = before


def grid_benchmarks():
    """The grid figures and their baselines, all with the numpy kernel (as the targets were set)."""
    with kernel("numpy"):
        return _grid_benchmarks()


def _grid_benchmarks():
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    lattice = Lattice.from_range()
    one_400, _ = timed(lambda: ftw.grid_areas(arm, limits, resolution=400))
    one_200, _ = timed(lambda: ftw.grid_areas(arm, limits, resolution=200), repeat=2)
    sweep_200, result = timed(lambda: ftw.sweep(arm, lattice, resolution=200))
    sweep_400, _ = timed(lambda: ftw.sweep(arm, lattice, resolution=400))
    print(f"grid: one design (A0, A1-A3, AF, A0max), resolution 400   {one_400:8.2f} s")
    print(f"grid: one design, resolution 200 (baseline B200)          {one_200:8.2f} s")
    print(
        f"grid: default sweep, {len(result.designs)} designs, resolution 200  {sweep_200:8.2f} s"
        f"  = {sweep_200 / one_200:5.2f} x B200  (target <= ~2)"
    )
    print(
        f"grid: default sweep, resolution 400                       {sweep_400:8.2f} s"
        f"  = {sweep_400 / one_400:5.2f} x one design at 400  (target < 60 s)"
    )
    return one_400


def _fastest_kernel() -> str:
    try:
        import numba  # noqa: F401
    except ImportError:
        return "numpy"
    return "numba"


def exact_benchmarks(one_400=None):
    """The exact engine with the fastest kernel installed (numba with ``.[fast]``)."""
    mode = _fastest_kernel()
    print(f"exact: with the {mode} kernel")
    with kernel(mode):
        _exact_benchmarks(one_400)


def _exact_benchmarks(one_400=None):
    from ftw.measure import exact as exact_module
    from ftw.measure.exact import exact_a0max, exact_areas

    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    exact_a0max(arm)  # cached per arm; a sweep computes it once

    def cold():
        exact_module._WI_CACHE.clear()  # a design on its own: W1-W3 computed too
        return exact_areas(arm, limits, boundaries=False)

    cold()  # the compiled kernel loaded before timing
    one, _ = timed(cold, repeat=5)
    warm, _ = timed(lambda: exact_areas(arm, limits, boundaries=False), repeat=5)
    a0, _ = timed(lambda: ftw.region_boundary(arm, limits, "W0").area, repeat=20)
    if one_400 is None:
        one_400, _ = timed(lambda: ftw.grid_areas(arm, limits, resolution=400))
    sweep_time, result = timed(lambda: ftw.sweep(arm, method="exact"))
    print(
        f"exact: one design (A0, A1-A3, AF)                         {one * 1000:8.1f} ms"
        f"  = 1/{one_400 / one:5.0f} of the grid at resolution 400 (target <= 5 ms)"
    )
    print(f"exact: one design in a sweep (W1-W3 of its ranges cached) {warm * 1000:8.1f} ms")
    print(f"exact: A0 alone (W0's boundary)                           {a0 * 1000:8.2f} ms  (target <= 0.5)")
    unresolved = len(result.meta["unresolved"])
    print(
        f"exact: default sweep, {len(result.designs)} designs ({unresolved} unresolved)   {sweep_time:8.2f} s"
        f"  (target < 120 s; issue target <= 3 s)"
    )


def kernel_benchmarks():
    """The 3R membership test in numpy (the baseline) and compiled (numba), in the same process."""
    from ftw.measure import exact as exact_module
    from ftw.measure.exact import exact_a0max, exact_areas
    from ftw.membership import in_w0, in_wi

    try:
        import numba  # noqa: F401
    except ImportError:
        print('kernel: numba not installed (pip install ".[fast]")')
        return
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    points = np.random.default_rng(0).uniform(-1.4, 1.4, (10_000, 2))
    exact_a0max(arm)

    def cold():
        exact_module._WI_CACHE.clear()
        return exact_areas(arm, limits, boundaries=False)

    jobs = {
        "in_w0, 10^4 points": (lambda: in_w0(arm, points, limits), 3, "ms"),
        "in_wi (joint 2), 10^4 points": (lambda: in_wi(arm, points, limits, 2), 3, "ms"),
        "one exact design (A0, A1-A3, AF)": (cold, 5, "ms"),
        "one exact design in a sweep": (lambda: exact_areas(arm, limits, boundaries=False), 5, "ms"),
        "grid: one design, resolution 400": (lambda: ftw.grid_areas(arm, limits, resolution=400), 1, "s"),
        "exact: default sweep, 2160 designs": (lambda: ftw.sweep(arm, method="exact"), 1, "s"),
    }
    times = {}
    for mode in ("numpy", "numba"):
        with kernel(mode):
            for name, (job, repeat, _) in jobs.items():
                job()  # the compiled kernel loaded (and the Wi cache warm) before timing
                times[mode, name] = timed(job, repeat)[0]
    for name, (_, _, unit) in jobs.items():
        scale = 1000 if unit == "ms" else 1
        base, fast = times["numpy", name] * scale, times["numba", name] * scale
        print(
            f"kernel: {name:36s} numpy {base:8.2f} {unit:2s} numba {fast:8.2f} {unit:2s}"
            f"  = 1/{base / fast:4.1f}"
        )


def nr_benchmarks(large=False):
    """4R and 5R arms beside the 3R arm, in the same process (targets of the planar-nR issue)."""
    three = ftw.preset("pa10")
    four = ftw.preset("planar4r")
    five = ftw.Arm.from_degrees("5r", [0.3, 0.3, 0.3, 0.25, 0.25], [-150] * 5, [150] * 5, [0, 30, 30, 30, 30])
    for resolution in (200, 400):
        t3, _ = timed(
            lambda r=resolution: ftw.grid_areas(
                three, ftw.symmetric_limits(three, [24.4, 45.1, 40.9]), resolution=r
            )
        )
        t4, _ = timed(
            lambda r=resolution: ftw.grid_areas(four, ftw.symmetric_limits(four, [20] * 4), resolution=r)
        )
        print(
            f"nR: one 4R design (A0, A1-A4, AF, A0max), resolution {resolution}  {t4:8.2f} s"
            f"  = {t4 / t3:5.2f} x the 3R design  (target <= 5)"
        )
    t5, _ = timed(lambda: ftw.grid_areas(five, ftw.symmetric_limits(five, [20] * 5), resolution=100))
    print(f"nR: one 5R design, resolution 100                         {t5:8.2f} s")
    # Every exact area of the 5R design (W1-W5 probed through their slices, see
    # ftw.boundary.regions._Slices), beside the 5R grid above.
    e5, _ = timed(lambda: ftw.exact_areas(five, ftw.symmetric_limits(five, [20] * 5), boundaries=False))
    e4, _ = timed(lambda: ftw.exact_areas(four, ftw.symmetric_limits(four, [20] * 4), boundaries=False))
    print(f"nR: one 5R design, every exact area        {e5:8.2f} s  = {e5 / t5:5.2f} x its grid at 100")
    print(f"nR: one 4R design, every exact area        {e4:8.2f} s  = {e4 / t4:5.2f} x its grid at 400")
    # 4^4 = 256 designs; the 10^4 (10 values a joint) with "nr-large" (about 100 s).
    lattices = [Lattice.from_range([5] * 4, [50] * 4, 15)]
    if large:
        lattices.append(Lattice.from_range([5] * 4, [50] * 4, 5))
    one_200, _ = timed(lambda: ftw.grid_areas(four, ftw.symmetric_limits(four, [20] * 4), resolution=200))
    for lattice in lattices:
        sweep_200, result = timed(lambda lattice=lattice: ftw.sweep(four, lattice, resolution=200))
        print(
            f"nR: 4R sweep, {len(result.designs)} designs, resolution 200      {sweep_200:8.2f} s"
            f"  = {sweep_200 / one_200:5.2f} x one 4R design  (target <= 10)"
        )
    # Exact A0 (W0's boundary), the 3R arm beside the 4R one.
    t3, _ = timed(
        lambda: ftw.region_boundary(three, ftw.symmetric_limits(three, [24.4, 45.1, 40.9]), "W0"), 5
    )
    t4, _ = timed(lambda: ftw.region_boundary(four, ftw.symmetric_limits(four, [20] * 4), "W0"), 5)
    print(
        f"nR: exact A0 of one 4R design                         {t4 * 1000:8.1f} ms"
        f"  = {t4 / t3:5.2f} x the 3R design  (target <= 50 ms)"
    )


@contextlib.contextmanager
def reach_by_pieces():
    """Whether a chain reaches, decided as before: one test per piece of its first joint, at every level."""
    import importlib

    membership = importlib.import_module("ftw.membership")
    current = membership._chain_reach

    def by_pieces(links, target, box):
        if links.shape[1] <= 2:  # the closed forms, unchanged
            return current(links, target, box)
        return membership._chain_reach_by_pieces(links, target, box)

    membership._chain_reach = by_pieces
    try:
        yield
    finally:
        membership._chain_reach = current


def _curled(n):
    """An n-joint arm curled like planar4r (equal links, 1.2 m) and θ* ± 20°."""
    arm = ftw.Arm.from_degrees(f"{n}r", [1.2 / n] * n, [-150] * n, [150] * n, [0] + [25] * (n - 1))
    return arm, ftw.symmetric_limits(arm, [20] * n)


def reach_benchmarks():
    """W0 and W2 per point: the end-of-range test beside the test by pieces it replaced, same process."""
    for n, side in ((4, 80), (5, 50), (6, 40), (7, 40), (8, 40)):
        arm, limits = _curled(n)
        g = np.linspace(-arm.reach, arm.reach, side)
        points = np.stack([c.ravel() for c in np.meshgrid(g, g)], axis=1)
        for name, joint in (("W0", None), ("W2", 2)):
            print(f"reach: {n}R {name}, {len(points)} points  {_reach_line(arm, points, limits, joint)}")


def _reach_line(arm, points, limits, joint):
    def test():
        return ftw.in_w0(arm, points, limits) if joint is None else ftw.in_wi(arm, points, limits, joint)

    new, inside = timed(test)
    line = f"{new / len(points) * 1e3:7.3f} ms a point"
    if arm.n > 6:
        return line + "  (by pieces: not run, 7R took over 2 min for 1,264 points)"
    with reach_by_pieces():
        old, before = timed(test)
    same = "same answers" if (before == inside).all() else "ANSWERS DIFFER"
    return line + f"  {old / len(points) * 1e3:7.3f} ms by pieces = {old / new:5.1f} x, {same}"


def tolerance_benchmarks():
    """Several joints locking at once (tolerance 2) beside single failures, same 4R design and grid."""
    four = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(four, [20] * 4)
    resolution = 200
    t1, one = timed(lambda: ftw.grid_areas(four, limits, resolution=resolution))
    t2, two = timed(lambda: ftw.grid_areas(four.with_tolerance(2), limits, resolution=resolution))
    print(
        f"tolerate: 4R design, resolution {resolution}, every pair locking   {t2:8.2f} s"
        f"  = {t2 / t1:5.1f} x single failures ({t1:.2f} s); AF {two.AF:.6f} vs {one.AF:.6f} m^2"
    )


def gradient_benchmarks():
    """Exact gradients and gradient optimisation beside one exact design (issue: exact Pareto front)."""
    from ftw.measure import exact as exact_module
    from ftw.measure.exact import exact_a0max, exact_areas
    from ftw.measure.gradient import area_gradients

    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    exact_a0max(arm)

    def cold(function):
        def run():
            exact_module._WI_CACHE.clear()
            return function()

        return run

    one, _ = timed(cold(lambda: exact_areas(arm, limits, boundaries=False)), repeat=5)
    grad, _ = timed(cold(lambda: area_gradients(arm, limits, check_structure=False)), repeat=5)
    checked, _ = timed(cold(lambda: area_gradients(arm, limits)), repeat=2)
    print(f"gradient: one exact design (baseline E)                   {one * 1000:8.1f} ms")
    print(
        f"gradient: areas + exact gradient of every area             {grad * 1000:8.1f} ms"
        f"  = {grad / one:5.2f} x E  (target <= 2)"
    )
    print(
        f"gradient: the same, checking structure changes either side {checked * 1000:8.1f} ms"
        f"  = {checked / one:5.1f} x E"
    )
    optimum, result = timed(lambda: ftw.maximise_area(arm))
    print(
        f"gradient: symmetric AF optimum from a cold start           {optimum:8.2f} s"
        f"  ({result.evaluations} evaluations, AF {result.value:.6f}; target < 10 s)"
    )
    front, result = timed(lambda: ftw.exact_front(arm, points=50))
    print(
        f"gradient: exact front, 50 points                           {front:8.2f} s"
        f"  (hypervolume {result.hypervolume:.6f}; target < 120 s)"
    )


def explore_benchmarks():
    """The explorer's redraw in a real headless Chromium, beside the same designs computed in-process."""
    import pathlib
    import tempfile

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests"))
    import browser_helpers
    from ftw.explorer import explorer_view
    from ftw.measure import exact as exact_module

    reason = browser_helpers.missing_browser()
    if reason:
        print(f"explore: skipped ({reason})")
        return
    arm = ftw.preset("pa10")
    uppers = [120.0 + (k % 10) * 1.5 for k in range(60)]
    # Baseline: what the server computes per move (W0, W3 and WF anew; W1 and W2 cached).
    lower, upper = [-24.4, 44.9, 49.1], [24.4, 135.1, 130.9]
    explorer_view(arm, lower, upper)
    alone = []
    for value in uppers:
        for key in [k for k in exact_module._WI_CACHE if k[3] == 3]:  # W3 anew, as on the server
            del exact_module._WI_CACHE[key]
        alone.append(timed(lambda value=value: explorer_view(arm, lower, [*upper[:2], value]))[0] * 1000)
    with tempfile.TemporaryDirectory() as folder:
        server = browser_helpers.Server("--dtheta", "24.4", "45.1", "40.9", "--no-lattice")
        driver = browser_helpers.chromium(pathlib.Path(folder) / "chromium")
        try:
            browser_helpers.open_page(driver, server.url)
            driver.execute_script(browser_helpers.CHECKBOX).click()
            browser_helpers.wait(
                driver, "return Bokeh.documents[0].get_model_by_name('symmetric').active.length == 0"
            )
            times = browser_helpers.redraw_times(driver, "q3", 49.1, uppers)
        finally:
            driver.quit()
            server.stop()
    print(
        f"explore: one redraw in Chromium (q3 moved, 60 times)  median {np.median(times):6.1f} ms, "
        f"95th percentile {np.percentile(times, 95):6.1f} ms  (target < 100 ms)"
    )
    print(
        f"explore: the same designs in-process (explorer_view)  median {np.median(alone):6.1f} ms, "
        f"95th percentile {np.percentile(alone, 95):6.1f} ms"
    )


def sets_benchmarks(values=(10.0, 25.0, 40.0)):
    """Exact W_S of planar4r tolerating 2 on the lattice values^4: how many resolve, and their cost.

    ``python benchmarks/bench.py sets`` (81 designs, about 30 min on one core); ``sets-small``
    takes 10° and 40° (16 designs).
    """
    from ftw.boundary import BoundaryError, region_boundary

    arm = ftw.preset("planar4r").with_tolerance(2)
    names = ["W" + "".join(map(str, s)) for s in arm.failure_sets()]
    resolved = dict.fromkeys(names, 0)
    times, whole = [], 0
    designs = list(itertools.product(values, repeat=4))
    for dtheta in designs:
        limits = ftw.symmetric_limits(arm, list(dtheta))
        ok = 0
        for name in names:
            start = time.perf_counter()
            try:
                region_boundary(arm, limits, name)
                resolved[name] += 1
                ok += 1
            except BoundaryError:
                pass
            times.append(time.perf_counter() - start)
        whole += ok == len(names)
    total = sum(resolved.values())
    print(
        f"sets: planar4r, tolerate 2, lattice {list(values)}^4: {total} of {len(designs) * len(names)} W_S "
        f"resolve, all six in {whole} of {len(designs)} designs; per set median "
        f"{statistics.median(times):.1f} s, max {max(times):.1f} s; "
        + ", ".join(f"{name} {count}" for name, count in resolved.items())
    )


def _random_4r(rng):
    """A random 4R arm tolerating 2 and artificial limits 3-30° either side of its θ* (degrees)."""
    links = np.round(rng.uniform(0.15, 0.6, 4), 3)
    physical = rng.uniform(80, 170, 4)
    lower, upper = -physical, physical.copy()
    asymmetric = rng.random(4) < 0.4
    upper[asymmetric] = np.minimum(
        170,
        physical[asymmetric] * rng.uniform(0.6, 1.0, asymmetric.sum()) + rng.uniform(0, 40, asymmetric.sum()),
    )
    nominal = rng.uniform(0.4 * lower, 0.4 * upper)
    low = np.round(np.maximum(lower, nominal - rng.uniform(3, 30, 4)), 2)
    high = np.round(np.minimum(upper, nominal + rng.uniform(3, 30, 4)), 2)
    nominal = np.round(nominal, 1)
    arm = ftw.Arm.from_degrees(
        "r", links.tolist(), lower.tolist(), upper.tolist(), nominal.tolist(), tolerate=2
    )
    return arm, ftw.Limits.from_degrees(
        arm, np.minimum(low, nominal).tolist(), np.maximum(high, nominal).tolist()
    )


def random_sets_benchmarks(count=12, seed=5):
    """Exact W_S of random 4R arms tolerating 2: how many resolve, and each against a count of in_ws.

    ``python benchmarks/bench.py sets-random`` (12 arms, 72 sets, about 10 min on one core).  Each
    resolved W_S is compared with ``in_ws`` counted on a randomly offset lattice of 160 cells a
    side over its box: z = (exact - count) / σ, σ = 0.33 √(perimeter · cell³).
    """
    from ftw.boundary import BoundaryError, region_boundary

    rng = np.random.default_rng(seed)
    resolved, total, whole, z, times = 0, 0, 0, [], []
    for _ in range(count):
        arm, limits = _random_4r(rng)
        ok = 0
        for joints in arm.failure_sets():
            name = "W" + "".join(map(str, joints))
            total += 1
            start = time.perf_counter()
            try:
                found = region_boundary(arm, limits, name)
            except BoundaryError:
                times.append(time.perf_counter() - start)
                continue
            times.append(time.perf_counter() - start)
            resolved += 1
            ok += 1
            if found.area <= 0 or not found.arcs:
                continue
            box = found.box
            pad = 0.01 * max(box[2] - box[0], box[3] - box[1])
            low, high = box[:2] - pad, box[2:] + pad
            cell = max(high - low) / 160
            offset = rng.uniform(0, cell, 2)
            x, y = np.meshgrid(
                np.arange(low[0] + offset[0], high[0], cell), np.arange(low[1] + offset[1], high[1], cell)
            )
            count_area = (
                ftw.in_ws(arm, np.stack([x.ravel(), y.ravel()], 1), limits, joints).sum() * cell * cell
            )
            perimeter = sum(
                np.linalg.norm(np.diff(arc.points(200), axis=0), axis=1).sum() for arc in found.arcs
            )
            z.append((found.area - count_area) / (0.33 * np.sqrt(perimeter * cell**3)))
        whole += ok == len(arm.failure_sets())
    z = np.array(z)
    print(
        f"sets-random: {count} random 4R arms, tolerate 2: {resolved} of {total} W_S resolve, all six in "
        f"{whole} arms; against in_ws counts: mean {z.mean():.2f} σ, spread {z.std():.2f} σ, "
        f"at most {np.abs(z).max():.2f} σ; per set median {statistics.median(times):.1f} s"
    )


def main(argv):
    which = set(argv) or {"grid", "exact", "kernel", "nr", "tolerate", "gradient", "explore"}
    if "explore" in which:
        explore_benchmarks()
    if "gradient" in which:
        gradient_benchmarks()
    one_400 = grid_benchmarks() if "grid" in which else None
    if "exact" in which:
        exact_benchmarks(one_400)
    if "kernel" in which:
        kernel_benchmarks()
    if "nr" in which or "nr-large" in which:
        nr_benchmarks(large="nr-large" in which)
    if "tolerate" in which:
        tolerance_benchmarks()
    if "sets" in which or "sets-small" in which:
        sets_benchmarks((10.0, 40.0) if "sets-small" in which else (10.0, 25.0, 40.0))
    if "sets-random" in which:
        random_sets_benchmarks()
    if "reach" in which:
        reach_benchmarks()
    if "cluster" in which or not argv:
        cluster_benchmarks()


def cluster_benchmarks():
    """Designs per second locally and on a local two-worker dask cluster, in the same run."""
    try:
        from distributed import LocalCluster
    except ImportError:
        print("cluster: dask.distributed not installed (pip install '.[dask]')")
        return
    arm = ftw.preset("pa10")
    small = Lattice.from_range((20, 40, 40), (30, 50, 50), 5)  # 27 designs
    large = Lattice.from_range((10, 30, 30), (40, 50, 50), 5)  # 175 designs
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        for lattice in (small, large):
            n = len(lattice.designs)
            local, _ = timed(lambda lattice=lattice: ftw.sweep(arm, lattice, method="exact", workers=2))
            remote, _ = timed(
                lambda lattice=lattice: ftw.sweep(arm, lattice, method="exact", scheduler=address)
            )
            print(
                f"cluster: exact sweep of {n:4d} designs: local 2 processes {n / local:6.1f} designs/s, "
                f"dask 2 workers {n / remote:6.1f} designs/s  (cluster/local time {remote / local:4.2f})"
            )


if __name__ == "__main__":
    main(sys.argv[1:])
