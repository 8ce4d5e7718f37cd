import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from common import PA10, p2_limits, random_configurations
from ftw.kinematics import forward, locked_joint_solutions
from ftw.membership import feasible_intervals, in_w0, in_wi, membership, w0_distance_table, wi_half_widths
from ftw.robot import symmetric_limits

dtheta = st.tuples(st.floats(1, 94), st.floats(1, 53), st.floats(1, 60))


def _wrapped_inside(q, lower, upper):
    return np.mod(q - lower + 1e-9, 2 * np.pi) - 1e-9 <= upper - lower + 1e-9


def test_images_of_the_box_are_in_w0():
    rng = np.random.default_rng(1)
    limits = p2_limits().array
    points = forward(PA10, random_configurations(rng, limits, 3000))
    assert in_w0(PA10, points, limits).all()


def test_w0_outsiders_have_no_configuration_in_the_box():
    # Sample the whole self-motion manifold densely through joint 1 and check the box.
    rng = np.random.default_rng(2)
    limits = p2_limits().array
    points = rng.uniform(-1.4, 1.4, (400, 2))
    inside = in_w0(PA10, points, limits)
    theta = np.linspace(limits[0, 0], limits[0, 1], 4001)
    q, valid = locked_joint_solutions(PA10, points[:, None, :], 0, theta[None, :])
    ok = valid & _wrapped_inside(q[..., 1], *limits[1]) & _wrapped_inside(q[..., 2], *limits[2])
    sampled = ok.any(axis=(1, 2))
    assert not (sampled & ~inside).any()  # anything sampling finds, the exact test finds
    assert (inside & ~sampled).sum() <= 2  # and it misses nothing but hair-thin slivers


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_wi_matches_dense_locking(joint):
    rng = np.random.default_rng(joint)
    limits = p2_limits().array
    physical = PA10.physical.array
    points = rng.uniform(-1.4, 1.4, (300, 2))
    exact = in_wi(PA10, points, limits, joint)
    i = joint - 1
    theta = np.linspace(limits[i, 0], limits[i, 1], 801)
    q, valid = locked_joint_solutions(PA10, points[:, None, :], i, theta[None, :])
    ok = valid.copy()
    for j in range(3):
        if j != i:
            ok &= _wrapped_inside(q[..., j], *physical[j])
    sampled = ok.any(axis=2).all(axis=1)  # every locked angle has a solution
    assert not (exact & ~sampled).any()
    assert (sampled & ~exact).sum() <= 3


def test_intervals_are_exact_at_their_ends():
    # At a breakpoint between feasible and infeasible, a joint sits on a limit or the locked
    # arm is singular: check the breakpoints reproduce the conditions.
    limits = p2_limits().array
    point = np.array([[0.2, 0.6]])
    intervals = feasible_intervals(PA10, point, 0, limits)
    breaks = intervals.breaks[0][np.isfinite(intervals.breaks[0])]
    assert intervals.feasible.any()
    for theta in breaks[1:-1]:
        q, valid = locked_joint_solutions(PA10, point, 0, theta)
        on_limit = [
            np.isclose(np.mod(q[0, :, j] - v + np.pi, 2 * np.pi) - np.pi, 0, atol=1e-9).any()
            for j in (1, 2)
            for v in limits[j]
        ]
        singular = np.allclose(q[0, 0], q[0, 1], atol=1e-5)
        assert any(on_limit) or singular


@given(dtheta)
def test_nesting_wf_in_w0_in_w0max(d):
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.4, 1.4, (500, 2))
    limits = symmetric_limits(PA10, d)
    m = membership(PA10, points, limits)
    full = in_w0(PA10, points, PA10.physical)
    assert not (m.wf & ~m.w0).any()
    assert not (m.w0 & ~full).any()
    assert not (m.wf & ~m.wi.all(axis=0)).any()


@given(dtheta, st.integers(0, 2), st.floats(0.5, 10))
def test_monotone_in_each_limit(d, joint, grow):
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.4, 1.4, (500, 2))
    small = np.array(d)
    big = small.copy()
    big[joint] = min(big[joint] + grow, [94, 53, 60][joint])
    a, b = symmetric_limits(PA10, small), symmetric_limits(PA10, big)
    # W0 grows with every Δθ_i; Wi shrinks as Δθ_i grows (more lock angles to survive).
    assert not (in_w0(PA10, points, a) & ~in_w0(PA10, points, b)).any()
    assert not (in_wi(PA10, points, b, joint + 1) & ~in_wi(PA10, points, a, joint + 1)).any()


def test_sweep_tables_agree_with_direct_membership():
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.4, 1.4, (3000, 2))
    values2, values3 = np.radians([20, 45, 50]), np.radians([10, 40, 60])
    table = w0_distance_table(PA10, points, values2, values3, dtheta1_max=np.radians(60))
    half = wi_half_widths(PA10, points)
    for d1 in (10, 24, 60):
        for k2, d2 in enumerate([20, 45, 50]):
            for k3, d3 in enumerate([10, 40, 60]):
                limits = symmetric_limits(PA10, [d1, d2, d3])
                direct = membership(PA10, points, limits)
                assert ((table[:, k2, k3] <= np.radians(d1) + 1e-9) == direct.w0).sum() >= len(points) - 1
                for j, dj in enumerate([d1, d2, d3]):
                    assert ((half[j] >= np.radians(dj) - 1e-9) == direct.wi[j]).all()


def test_a_single_reachable_lock_angle_is_written_as_open_ends():
    # At full reach only the straight arm at θ1 = 10° reaches the point: every other lock of
    # joint 1 fails.  The text said "[-24.4, 10], [10, 24.4]", as if 10 failed too.
    import ftw

    arm = ftw.preset("pa10")
    reach = sum(arm.links)
    point = [reach * np.cos(np.radians(10)), reach * np.sin(np.radians(10))]
    entry = ftw.explain_point(arm, point, ftw.symmetric_limits(arm, [24.4, 45.1, 40.9]))["W1"]
    assert not entry["member"]
    assert "θ1 in [-24.4, 10), (10, 24.4] deg" in entry["why"]
    (a, b), (c, d) = entry["uncovered"]
    assert (a, d) == (-24.4, 24.4) and 0 < c - b < 1e-5
