"""Speed of ftw's main jobs, printed as seconds and as ratios to baselines run in the same process.

Run:  python benchmarks/bench.py            (all)
      python benchmarks/bench.py grid       (only the grid figures)
"""

from __future__ import annotations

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


def grid_benchmarks():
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


def exact_benchmarks(one_400=None):
    from ftw.areas.exact import exact_a0max, exact_areas

    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])
    exact_a0max(arm)  # cached per arm; a sweep computes it once
    one, _ = timed(lambda: exact_areas(arm, limits, boundaries=False), repeat=5)
    if one_400 is None:
        one_400, _ = timed(lambda: ftw.grid_areas(arm, limits, resolution=400))
    sweep_time, result = timed(lambda: ftw.sweep(arm, method="exact"))
    print(
        f"exact: one design (A0, A1-A3, AF)                         {one * 1000:8.1f} ms"
        f"  = 1/{one_400 / one:5.0f} of the grid at resolution 400"
    )
    unresolved = len(result.meta["unresolved"])
    print(
        f"exact: default sweep, {len(result.designs)} designs ({unresolved} unresolved)   {sweep_time:8.2f} s"
        f"  (target < 120 s)"
    )


def main(argv):
    which = set(argv) or {"grid", "exact"}
    one_400 = grid_benchmarks() if "grid" in which else None
    if "exact" in which:
        exact_benchmarks(one_400)


if __name__ == "__main__":
    main(sys.argv[1:])
