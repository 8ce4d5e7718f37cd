import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from common import PA10
from ftw.kinematics import (
    _locked_branch_angles,
    _locked_joint_angles,
    forward,
    jacobian,
    locked_joint_singular_angles,
    locked_joint_solutions,
    null_vector,
)

angles = st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3)


def test_nominal_configuration_of_fig1():
    # θ* = [0, 90°, 90°]: l1 along x, l2 straight up, l3 back along -x (Fig. 1).
    assert np.allclose(forward(PA10, np.radians([0, 90, 90])), [0.0, 0.5])


@given(angles)
def test_jacobian_is_the_derivative_of_eq1(q):
    q = np.array(q)
    step = 1e-6
    numeric = np.stack(
        [(forward(PA10, q + step * e) - forward(PA10, q - step * e)) / (2 * step) for e in np.eye(3)], axis=1
    )
    assert np.allclose(jacobian(PA10, q), numeric, atol=1e-8)


@given(angles)
def test_null_vector_of_eq3_spans_the_null_space(q):
    q = np.array(q)
    assert np.allclose(jacobian(PA10, q) @ null_vector(PA10, q), 0, atol=1e-12)
    # The canonical null vector is the cross product of J's rows (Eq. 3).
    rows = jacobian(PA10, q)
    assert np.allclose(np.cross(rows[0], rows[1]), null_vector(PA10, q))


@given(angles, st.integers(0, 2))
def test_locked_joint_solutions_reach_the_point(q, joint):
    q = np.array(q)
    point = forward(PA10, q)
    solutions, valid = locked_joint_solutions(PA10, point, joint, q[joint])
    assert valid.all()
    assert np.allclose(forward(PA10, solutions), point, atol=1e-9)
    # One of the two is the configuration we started from.
    difference = np.angle(np.exp(1j * (solutions - q)))
    assert np.abs(difference).max(axis=1).min() < 1e-6


@given(st.floats(0.05, 1.35), st.floats(-np.pi, np.pi), st.integers(0, 2))
def test_singular_angles_are_where_the_locked_arm_is_singular(radius, phase, joint):
    point = radius * np.array([np.cos(phase), np.sin(phase)])
    for theta in locked_joint_singular_angles(PA10, point, joint):
        if np.isnan(theta):
            continue
        solutions, valid = locked_joint_solutions(PA10, point, joint, theta)
        # Both branches meet and n_Ji vanishes there.
        assert np.allclose(np.angle(np.exp(1j * (solutions[0] - solutions[1]))), 0, atol=2e-4)
        assert abs(null_vector(PA10, solutions[0])[joint]) < 1e-3


@given(
    st.lists(st.floats(-1.5, 1.5), min_size=2, max_size=2),
    st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
    st.integers(0, 2),
)
def test_fast_membership_kernels_agree_with_the_locked_solutions(point, thetas, joint):
    # The membership tests call the two-link solver directly (the healthy joints' angles, or
    # one joint's for several locked values at once, sharing arg(z)); both must give the angles
    # of locked_joint_solutions, which the test above checks against Eq. (1).
    z = np.array([complex(*point)])
    for theta in thetas:
        q, valid = locked_joint_solutions(PA10, np.array([point]), joint, theta)
        angles, cosine = _locked_branch_angles(PA10.links, z, joint, np.array([theta]))
        for other in (j for j in range(3) if j != joint):
            single = _locked_joint_angles(PA10.links, z, joint, [theta], other)[0]
            for branch in (0, 1):
                if not valid[0, branch]:
                    assert np.isnan(single[branch])
                    continue
                expected = q[0, branch, other]
                for got in (angles[other][branch][0], single[branch]):
                    assert abs(np.angle(np.exp(1j * (got - expected)))) < 1e-9
        assert (np.abs(cosine) <= 1 + 1e-12) == valid[0, 0]
