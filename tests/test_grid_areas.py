import numpy as np
import pytest

from common import (
    PA10,
    TABLE_I,
    annulus_area,
    free_first_joint_annulus,
    free_first_joint_arm,
    limits_deg,
    unlimited_arm,
)
from ftw.measure import areas, grid_areas
from ftw.robot import Arm, symmetric_limits


def _check(value, exact, error):
    assert abs(value - exact) <= error, (value, exact, error)


def test_unlimited_arm_gives_the_annulus():
    arm = unlimited_arm((1.0, 0.4, 0.3))  # a hole of radius 0.3
    limits = limits_deg(arm, [-180] * 3, [180] * 3)
    result = grid_areas(arm, limits, resolution=200)
    exact = annulus_area(1.7, 0.3)
    _check(result.A0, exact, result.errors["A0"])
    _check(result.A0max, exact, result.errors["A0max"])
    # W1: every lock angle must leave |x - l1 e^{iθ}| within [l2 - l3, l2 + l3]: impossible
    # when l1 > l2 + l3, so WF is empty.
    assert result.Ai[0] == 0 and result.AF == 0


def test_grid_converges_on_the_annulus():
    arm = unlimited_arm((1.0, 0.4, 0.3))
    limits = limits_deg(arm, [-180] * 3, [180] * 3)
    exact = annulus_area(1.7, 0.3)
    results = [grid_areas(arm, limits, resolution=n) for n in (25, 50, 100, 200, 400)]
    errors = [abs(r.A0 - exact) for r in results]
    bounds = [r.errors["A0"] for r in results]
    assert all(e <= b for e, b in zip(errors, bounds, strict=True))
    assert all(b2 < b1 for b1, b2 in zip(bounds, bounds[1:], strict=False))  # bound shrinks ~1/N
    assert errors[-1] < errors[0] / 2  # lattice-point counts are not monotone, but they converge


def test_free_first_joint_sweeps_an_annulus():
    # Joint 1 free: W0 is the annulus between the extreme radii |l1 + l2 e^{iq2} + l3 e^{i(q2+q3)}|
    # over the (q2, q3) box; here every cosine decreases on the box, so the extremes are corners.
    arm = free_first_joint_arm()
    limits = limits_deg(arm, [-180, 30, 20], [180, 60, 50])
    exact = free_first_joint_annulus(arm, (30, 60), (20, 50))
    result = grid_areas(arm, limits, resolution=300)
    _check(result.A0, exact, result.errors["A0"])
    assert result.A0 == pytest.approx(exact, rel=0.01)


@pytest.mark.parametrize("theta3", [0.0, 60.0, 150.0])
def test_two_link_workspace_after_locking_joint_3(theta3):
    # With joint 3 locked at one angle, links 2-3 are one rigid link L: W3 is the 2R annulus.
    arm = unlimited_arm()
    limits = limits_deg(arm, [-180, -180, theta3], [180, 180, theta3])
    l1, l2, l3 = arm.links
    length = abs(l2 + l3 * np.exp(1j * np.radians(theta3)))
    result = grid_areas(arm, limits, resolution=300)
    exact = 4 * np.pi * l1 * length
    _check(result.Ai[2], exact, result.errors["A3"])


def test_two_link_workspace_with_a_limited_elbow():
    # Joint 1 free, joint 2 physically within [0, 90] deg, joint 3 locked at 40 deg.
    inf = np.inf
    arm = Arm(
        "elbow",
        np.array([0.45, 0.5, 0.45]),
        np.radians([-inf, 0, -150]),
        np.radians([inf, 90, 150]),
        np.radians([0, 45, 40]),
    )
    limits = limits_deg(arm, [-180, 0, 40], [180, 90, 40])
    l1, l2, l3 = arm.links
    link = l2 + l3 * np.exp(1j * np.radians(40))
    q2 = np.radians(np.linspace(0, 90, 100001))
    radii = np.abs(l1 + link * np.exp(1j * q2))
    exact = annulus_area(radii.max(), radii.min())
    result = grid_areas(arm, limits, resolution=300)
    _check(result.Ai[2], exact, result.errors["A3"])


@pytest.mark.parametrize("name", ["P1", "P2", "P3"])
def test_table_i_brute_force(name):
    dtheta, a0, af, *_ = TABLE_I[name]
    result = areas(PA10, symmetric_limits(PA10, dtheta), method="grid", resolution=400)
    assert result.A0 == pytest.approx(a0, rel=0.005)
    assert result.AF == pytest.approx(af, rel=0.01)
    assert result.AF <= result.A0 <= result.A0max


def test_failure_set_restricts_wf():
    limits = symmetric_limits(PA10, TABLE_I["P2"][0])
    everything = grid_areas(PA10, limits, resolution=100)
    some = grid_areas(PA10, limits, resolution=100, failures=[2, 3])
    assert some.AF >= everything.AF
    assert some.A0 == everything.A0 and some.Ai == everything.Ai


def test_resolution_too_large_for_memory_is_refused():
    from ftw import FtwInputError

    with pytest.raises(FtwInputError, match="resolution"):
        grid_areas(PA10, symmetric_limits(PA10, [5, 5, 5]), resolution=10**7)
