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


def main(argv):
    which = set(argv) or {"grid", "exact"}
    if "grid" in which:
        grid_benchmarks()


if __name__ == "__main__":
    main(sys.argv[1:])
