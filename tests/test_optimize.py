import numpy as np
import pytest

from common import PA10
from ftw.optimize import compare_fronts, hypervolume, optimise_limits
from ftw.pareto import pareto_mask

pytest.importorskip("pymoo")


def test_hypervolume_of_a_staircase():
    assert hypervolume([[1.0, 0.0], [0.0, 1.0]]) == 0.0
    assert hypervolume([[0.5, 0.5]]) == pytest.approx(0.25)
    assert hypervolume([[0.5, 0.5], [0.25, 1.0], [0.2, 0.2]]) == pytest.approx(0.25 + 0.25 * 0.5)


@pytest.mark.parametrize("symmetric", [True, False])
def test_nsga2_is_seeded_and_returns_a_valid_front(symmetric):
    options = dict(symmetric=symmetric, population=8, generations=3, method="grid", resolution=40, workers=1)
    first = optimise_limits(PA10, seed=3, **options)
    again = optimise_limits(PA10, seed=3, **options)
    assert np.array_equal(first.objectives, again.objectives)  # reproducible
    assert pareto_mask(first.objectives).all()
    physical = np.degrees(PA10.physical.array)
    assert (first.lower >= physical[:, 0] - 1e-9).all() and (first.upper <= physical[:, 1] + 1e-9).all()
    assert (first.lower <= first.upper).all()
    if symmetric:
        assert np.allclose(first.lower + first.upper, 2 * np.degrees(PA10.nominal))
    comparison = compare_fronts(first.objectives, first.objectives)
    assert comparison["hypervolume"] == comparison["lattice_hypervolume"] == pytest.approx(first.hypervolume)
