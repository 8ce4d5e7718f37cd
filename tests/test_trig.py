"""Trigonometric polynomials from their values: closed-form roots, resultants and exclusion tests."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ftw import _trig


def _with_roots(roots, angles):
    """Π_k sin((t - r_k) / 2) at ``angles``: with an even number of roots, a trigonometric
    polynomial of degree len(roots) / 2 whose real roots are exactly ``roots``."""
    return np.prod(np.sin((angles[:, None] - np.asarray(roots)[None, :]) / 2), axis=1)


def _turn_gap(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def _separated(roots, gap=0.05):
    return all(_turn_gap(a, b) >= gap for i, a in enumerate(roots) for b in roots[i + 1 :])


@settings(max_examples=60, deadline=None)
@given(
    roots=st.lists(st.floats(-3.1, 3.1), min_size=2, max_size=8).filter(
        lambda r: len(r) % 2 == 0 and _separated(r)
    ),
    padding=st.integers(0, 3),
)
def test_the_real_roots_of_a_polynomial_given_by_its_values(roots, padding):
    degree = len(roots) // 2
    count = 2 * (degree + padding) + 1  # more values than needed: the extra coefficients are zero
    coefs = _trig.coefficients(_with_roots(roots, _trig.samples(count)))
    found, zero = _trig.unit_roots(coefs[None, :])
    assert not zero[0]
    found = found[0][np.isfinite(found[0])]
    assert len(found) == len(roots)  # every root, and nothing else
    for r in roots:
        assert _turn_gap(found, r).min() < 1e-8


def test_double_and_triple_roots_are_found():
    # Touching curves give double roots; eigenvalues put a root of multiplicity m about eps^(1/m)
    # off the circle, inside UNIT_SLACK for m <= 3.
    for roots in ([0.4, 0.4, -1.0, 2.0], [1.0, 1.0, 1.0, -2.0], [0.0, 0.0, 0.0, 0.5, 0.5, 3.0]):
        coefs = _trig.coefficients(_with_roots(roots, _trig.samples(len(roots) + 1)))
        found = _trig.unit_roots(coefs[None, :])[0][0]
        found = found[np.isfinite(found)]
        for r in roots:
            assert _turn_gap(found, r).min() < 1e-4


def test_a_polynomial_without_real_roots_has_none():
    angles = _trig.samples(9)
    values = 2.0 + np.cos(angles) + 0.5 * np.sin(2 * angles)
    found, zero = _trig.unit_roots(_trig.coefficients(values)[None, :])
    assert not zero[0] and not np.isfinite(found).any()
    _, zero = _trig.unit_roots(np.zeros((1, 9)))
    assert zero[0]


def test_the_exclusion_test_never_clears_an_interval_holding_a_root():
    rng = np.random.default_rng(3)
    for _ in range(200):
        roots = rng.uniform(-np.pi, np.pi, 4)
        coefs = _trig.coefficients(_with_roots(roots, _trig.samples(7)))[None, :]
        lo = rng.uniform(-np.pi, 2.5)
        hi = lo + rng.uniform(0.01, 1.0)
        inside = (_turn_gap(roots, (lo + hi) / 2) <= (hi - lo) / 2).any()
        if inside:
            assert not _trig.root_free(coefs, lo, hi)[0]
    # far from its roots an interval is cleared
    coefs = _trig.coefficients(_with_roots([0.0, 0.1], _trig.samples(3)))[None, :]
    assert _trig.root_free(coefs, 1.0, 2.0)[0]


def test_the_two_angle_exclusion_test_never_clears_a_box_holding_a_zero():
    # G(u, v) = cos u + cos v - c vanishes on a closed curve; a box through it is never cleared.
    nodes = _trig.samples(3)
    u, v = np.meshgrid(nodes, nodes, indexing="ij")
    for c in (0.3, 1.0, 1.7):
        table = _trig.coefficients(_trig.coefficients(np.cos(u) + np.cos(v) - c, axis=1), axis=0)[None]
        on = np.arccos(c - np.cos(0.2))  # (0.2, on) is on the curve
        assert not _trig.root_free_2d(table, np.array([[0.1, 0.3], [on - 0.05, on + 0.05]]))[0]
        assert _trig.root_free_2d(table, np.array([[2.9, 3.1], [2.9, 3.1]]))[0]  # G = -2 - c there


def test_the_resultant_of_two_polynomials_vanishes_where_they_share_a_root():
    # (z - a)(z - b) and (z - c): the resultant is (c - a)(c - b) up to sign.
    a, b, c = 0.3 + 0.2j, -0.5j, 0.7
    p = np.array([a * b, -(a + b), 1.0])
    q = np.array([-c, 1.0])
    det = np.linalg.det(_trig.sylvester(p, q))
    assert np.isclose(abs(det), abs((c - a) * (c - b)))
    assert abs(np.linalg.det(_trig.sylvester(p, np.array([-a, 1.0])))) < 1e-14
    assert abs(det) <= _trig.hadamard(_trig.sylvester(p, q)) + 1e-12
    # the derivative's resultant vanishes at a double root
    double = np.array([a * a, -2 * a, 1.0])
    assert abs(np.linalg.det(_trig.sylvester(double, _trig.derivative(double)))) < 1e-14
