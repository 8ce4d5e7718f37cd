"""Two locked joints: the corners of the set of bad locks against cuts every 0.02°, on random arms.

Run:  python benchmarks/corners.py SEED COUNT [N] [RESOLUTION]   (defaults: 4 joints, 60²)

For COUNT random N-joint arms tolerating two locks (asymmetric physical limits, a free joint in 30 %
of them, asymmetric artificial ranges 5-50°), every pair of joints is tested on a RESOLUTION² grid
three ways: the closed-form critical angles only, with the corners (ftw's default for two free
joints; forced on for longer free chains), and with cuts every 0.02° instead of the corners.  Prints
each set where they differ, and the totals; the corners and the 0.02° step should agree.
"""

from __future__ import annotations

import importlib
import sys
import time

import numpy as np

import ftw

membership = importlib.import_module("ftw.membership")


def random_arm(rng, n):
    links = rng.uniform(0.2, 0.6, n)
    lower, upper = rng.uniform(-170, -60, n), rng.uniform(60, 170, n)
    if rng.random() < 0.3:
        k = rng.integers(n)
        lower[k], upper[k] = -np.inf, np.inf
    nominal = rng.uniform(-40, 40, n)
    return ftw.Arm.from_degrees(
        "r", links.tolist(), lower.tolist(), upper.tolist(), nominal.tolist(), tolerate=2
    )


def test(arm, points, limits, joints, *, corners, step):
    membership.EXACT_CORNERS, membership.LOCK_STEP = corners, step
    start = time.perf_counter()
    inside = membership.in_ws(arm, points, limits, joints)
    return inside, time.perf_counter() - start


def main(argv):
    seed, count = int(argv[0]), int(argv[1])
    n = int(argv[2]) if len(argv) > 2 else 4
    resolution = int(argv[3]) if len(argv) > 3 else 60
    membership.CORNER_FREE_JOINTS = n - 2
    rng = np.random.default_rng(seed)
    total = {"closed-form only": 0, "corners": 0, "step 0.02": 0, "corners vs step": 0}
    times = {"corners": 0.0, "step 0.02": 0.0}
    for trial in range(count):
        arm = random_arm(rng, n)
        nominal = np.degrees(arm.nominal)
        below, above = rng.uniform(5, 50, n), rng.uniform(5, 50, n)
        limits = ftw.Limits.from_degrees(
            arm,
            np.maximum(nominal - below, np.degrees(arm.lower)),
            np.minimum(nominal + above, np.degrees(arm.upper)),
        )
        axis = np.linspace(-arm.reach, arm.reach, resolution)
        points = np.stack(np.meshgrid(axis, axis), axis=-1).reshape(-1, 2)
        for joints in arm.failure_sets():
            alone, _ = test(arm, points, limits, joints, corners=False, step=1e9)
            corners, t_corners = test(arm, points, limits, joints, corners=True, step=np.radians(0.25))
            fine, t_fine = test(arm, points, limits, joints, corners=False, step=np.radians(0.02))
            total["closed-form only"] += int(alone.sum())
            total["corners"] += int(corners.sum())
            total["step 0.02"] += int(fine.sum())
            total["corners vs step"] += int((corners != fine).sum())
            times["corners"] += t_corners
            times["step 0.02"] += t_fine
            if (alone != corners).any() or (corners != fine).any():
                print(
                    f"arm {trial} S={joints}: closed-form only {alone.sum()}, corners {corners.sum()}, "
                    f"step 0.02 {fine.sum()}; corners {t_corners:.2f} s, step {t_fine:.2f} s",
                    flush=True,
                )
    membership.EXACT_CORNERS, membership.LOCK_STEP = True, np.radians(0.25)
    print("points in W_S:", total)
    print(f"time: corners {times['corners']:.1f} s, step 0.02 {times['step 0.02']:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
