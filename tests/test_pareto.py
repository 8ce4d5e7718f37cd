import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ftw.pareto import pareto_mask


def brute_force(values):
    n = len(values)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        for j in range(n):
            if (values[j] >= values[i]).all() and (values[j] > values[i]).any():
                keep[i] = False
    return keep


@given(
    arrays(
        float, st.tuples(st.integers(1, 60), st.just(2)), elements=st.sampled_from([0.0, 0.25, 0.5, 1.0, 2.0])
    )
)
def test_two_objective_filter_matches_definition_with_ties(values):
    assert (pareto_mask(values) == brute_force(values)).all()


def test_duplicates_are_all_kept_and_nan_never():
    values = np.array([[1.0, 1.0], [1.0, 1.0], [0.5, 0.5], [np.nan, 9.0]])
    assert pareto_mask(values).tolist() == [True, True, False, False]


def test_three_objectives():
    rng = np.random.default_rng(0)
    values = rng.integers(0, 4, (80, 3)).astype(float)
    assert (pareto_mask(values) == brute_force(values)).all()
