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


def free_first_joint_arm():
    """PA-10 links and joint 2-3 limits, joint 1 free: W0 of a (q2, q3) box is an annulus."""
    return Arm(
        "free1",
        PA10.links,
        np.array([-np.inf, *PA10.lower[1:]]),
        np.array([np.inf, *PA10.upper[1:]]),
        PA10.nominal,
    )


def free_first_joint_annulus(arm, q2_range, q3_range):
    """Exact W0 area for q2 in q2_range, q3 in q3_range (degrees) when every cosine decreases on the box."""
    l1, l2, l3 = arm.links

    def radius(q2, q3):
        q2, q3 = np.radians(q2), np.radians(q3)
        return abs(l1 + l2 * np.exp(1j * q2) + l3 * np.exp(1j * (q2 + q3)))

    return annulus_area(radius(q2_range[0], q3_range[0]), radius(q2_range[1], q3_range[1]))


def run_cli(capsys, *argv):
    """Run the ftw command line in-process: (exit status, stdout, stderr)."""
    import pytest

    from ftw.cli import main

    with pytest.raises(SystemExit) as info:
        main(list(argv))
        raise SystemExit(0)
    out, err = capsys.readouterr()
    return info.value.code or 0, out, err


def leave_unresolved(monkeypatch, joint: int, where: str = "(1.0, 2.0)"):
    """Make W<joint> unresolved in ftw.measure.exact (as a boundary that does not close)."""
    from ftw.boundary import BoundaryError
    from ftw.measure import exact

    found = exact._wi_boundary

    def unresolved(arm, limits, j):
        if j == joint:
            raise BoundaryError(f"W{joint}: the boundary does not close near {where} m")
        return found(arm, limits, j)

    monkeypatch.setattr(exact, "_wi_boundary", unresolved)
    exact._WI_CACHE.clear()


def stop_after(parts: int, seen=None):
    """A sweep's progress callback that presses Ctrl-C (raises KeyboardInterrupt) once ``parts``
    are done; each (done, total) it is given is appended to ``seen``."""

    def progress(done, total):
        if seen is not None:
            seen.append((done, total))
        if done == parts:
            raise KeyboardInterrupt

    return progress
