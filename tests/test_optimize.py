import numpy as np
import pytest

from common import PA10
from ftw.optimize import compare_fronts, hypervolume, optimise_limits
from ftw.pareto import pareto_mask
from ftw.sweep import Lattice, sweep

pytest.importorskip("pymoo")


def _union_of_boxes(points) -> float:
    """Area of the union of the boxes [0, x] x [0, y], by cutting the plane at every coordinate."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    xs, ys = np.unique(np.r_[0.0, points[:, 0]]), np.unique(np.r_[0.0, points[:, 1]])
    area = 0.0
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            if ((points[:, 0] >= xs[i + 1]) & (points[:, 1] >= ys[j + 1])).any():
                area += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j])
    return area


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
    # Against the lattice of the same problem, every number computed another way.
    lattice = sweep(PA10, Lattice((10.0, 40.0), (20.0, 45.0), (20.0, 50.0)), resolution=40, workers=1)
    comparison = compare_fronts(first.objectives, lattice.objectives)
    assert comparison["hypervolume"] == pytest.approx(_union_of_boxes(first.objectives), abs=1e-12)
    assert comparison["lattice_hypervolume"] == pytest.approx(_union_of_boxes(lattice.objectives), abs=1e-12)
    assert comparison["best_min_ratio"] == max(min(a, b) for a, b in first.objectives.tolist())
    assert comparison["lattice_best_min_ratio"] == max(min(a, b) for a, b in lattice.objectives.tolist())


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_compare_fronts_on_a_triangular_lattice_with_a_known_front(n):
    # Designs (i/n, j/n) with i + j <= n: the front is the diagonal i + j = n, whose staircase
    # has area sum_i (1/n)(n - i)/n = (n - 1)/(2n), and the best min(x, y) on it is floor(n/2)/n.
    lattice = np.array([[i / n, j / n] for i in range(n + 1) for j in range(n + 1 - i)])
    assert pareto_mask(lattice).tolist() == [round(i + j, 9) == 1 for i, j in lattice.tolist()]
    # A front of two hand-placed designs: boxes 0.5 x 0.5 and 0.25 x 1, overlapping in 0.25 x 0.5.
    front = np.array([[0.5, 0.5], [0.25, 1.0], [0.2, 0.2]])
    comparison = compare_fronts(front, lattice)
    assert comparison["hypervolume"] == pytest.approx(0.25 + 0.25 - 0.125)
    assert comparison["best_min_ratio"] == 0.5
    assert comparison["lattice_hypervolume"] == pytest.approx((n - 1) / (2 * n))
    assert comparison["lattice_best_min_ratio"] == pytest.approx((n // 2) / n)
    assert _union_of_boxes(lattice) == pytest.approx((n - 1) / (2 * n))
    assert _union_of_boxes(front) == pytest.approx(0.375)
