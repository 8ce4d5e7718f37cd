import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from common import PA10
from ftw.kinematics import forward
from ftw.manifolds import self_motion_manifolds


@pytest.mark.parametrize(
    "point, count, branches",
    [
        ([0.0, 0.5], 1, [2]),  # the nominal point: one loop of both elbow branches
        ([0.3, 0.0], 2, [1, 1]),  # every orientation reachable: two separate loops
        ([0.0, 0.0], 2, [1, 1]),  # the base itself
        ([1.3999, 0.0], 1, [2]),  # just inside full reach: a tiny loop
        ([1.5, 0.0], 0, []),  # out of reach
    ],
)
def test_component_count_and_shape(point, count, branches):
    manifolds = self_motion_manifolds(PA10, point)
    assert len(manifolds) == count
    assert [m.branches for m in manifolds] == branches


def test_two_arcs_of_orientation_give_two_loops():
    # l1 = l2 makes the inner radius 0; unequal links with a hole do produce two ψ-arcs.
    from ftw.robot import Arm

    arm = Arm("hole", np.array([1.0, 0.3, 0.5]), -np.full(3, np.inf), np.full(3, np.inf), np.zeros(3))
    manifolds = self_motion_manifolds(arm, [0.9, 0.0])
    assert [m.branches for m in manifolds] == [2, 2]


@given(st.floats(0.0, 1.399), st.floats(-np.pi, np.pi))
def test_every_configuration_reaches_the_point_and_loops_close(radius, phase):
    point = radius * np.array([np.cos(phase), np.sin(phase)])
    manifolds = self_motion_manifolds(PA10, point, samples=201)
    assert manifolds
    for manifold in manifolds:
        assert np.allclose(forward(PA10, manifold.q), point, atol=1e-9)
        gap = np.angle(np.exp(1j * (manifold.q[-1] - manifold.q[0])))
        assert np.abs(gap).max() < 1e-6
