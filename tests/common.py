"""Shared test geometry: arms, limits and helpers used across the test modules."""

import numpy as np

from ftw.robot import Arm, Limits, preset, symmetric_limits

PA10 = preset("pa10")
TABLE_I = {
    # point: (Δθ in degrees, A0, AF, A0/A0max, AF/A0) as printed in the paper
    "P1": ([23.3, 44.2, 39.9], 0.9408, 0.2333, 0.1729, 0.2480),
    "P2": ([24.4, 45.1, 40.9], 0.9932, 0.2223, 0.1826, 0.2239),
    "P3": ([29.9, 50.6, 46.8], 1.3030, 0.1600, 0.2395, 0.1228),
}


def unlimited_arm(links=(0.45, 0.5, 0.45)):
    """An arm whose joints all turn freely."""
    inf = np.inf
    return Arm("free", np.array(links), np.array([-inf] * 3), np.array([inf] * 3), np.radians([0, 90, 90]))


def limits_deg(arm, lower, upper):
    return Limits(arm, np.radians(lower), np.radians(upper))


def p2_limits():
    return symmetric_limits(PA10, TABLE_I["P2"][0])


def random_configurations(rng, limits_array, count):
    lo, hi = limits_array[:, 0], limits_array[:, 1]
    return lo + (hi - lo) * rng.random((count, 3))


def annulus_area(outer, inner):
    return np.pi * (outer**2 - inner**2)
