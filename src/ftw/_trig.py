"""Trigonometric polynomials known by their values on the circle: coefficients, resultants, real roots.

A real trigonometric polynomial of degree d, f(t) = Σ_{p=-d}^{d} c_p e^{ipt}, is fixed by its values at
Q >= 2d + 1 equally spaced angles, and its real roots are the arguments of the roots on the unit circle
of the ordinary polynomial w^d f (w = e^{it}).  Used by the membership test of several locked joints
(:func:`ftw.membership._corner_angles`) to find, without sampling, the angles where two curves of the
plane of two joint angles meet: the resultant in the second angle of the two curves' equations is a
trigonometric polynomial in the first, computed here from its values.

Every array has leading batch axes (one row per point); the last axis is the one described.
"""

from __future__ import annotations

import numpy as np

#: A root w is taken as real (on the unit circle) when | |w| - 1 | is below this.  Loose on purpose:
#: an angle too many only cuts a range once more; one too few could hide a bad interval.  A real
#: root of multiplicity m comes back from the eigenvalues about eps^(1/m) off the circle (1e-4
#: for m = 4), so a tight bound would drop the roots of touching curves.
UNIT_SLACK = 1e-3

# Coefficients below this fraction of a row's largest are taken as zero when a row's degree is found.
_NEGLIGIBLE = 1e-11


def samples(count: int) -> np.ndarray:
    """The ``count`` equally spaced angles 2πa/count, a = 0..count-1."""
    return 2 * np.pi * np.arange(count) / count


def coefficients(values, axis: int = -1) -> np.ndarray:
    """The coefficients c_{-d} .. c_d (in that order) of values taken at :func:`samples` (2d + 1 of them)."""
    values = np.asarray(values)
    return np.fft.fftshift(np.fft.fft(values, axis=axis), axes=axis) / values.shape[axis]


def evaluate(coefs, angles) -> np.ndarray:
    """Σ_p c_p e^{ipt} for coefficients (..., 2d + 1) at each of ``angles`` (M,): (..., M)."""
    d = (coefs.shape[-1] - 1) // 2
    basis = np.exp(1j * np.outer(np.arange(-d, d + 1), angles))  # (2d + 1, M)
    return coefs @ basis


def sylvester(a, b) -> np.ndarray:
    """Sylvester matrices (..., A + B, A + B) of polynomials a (..., A + 1) and b (..., B + 1).

    Coefficients in ascending order; the determinant is the resultant of a and b.
    """
    A, B = a.shape[-1] - 1, b.shape[-1] - 1
    size = A + B
    out = np.zeros((*np.broadcast_shapes(a.shape[:-1], b.shape[:-1]), size, size), dtype=complex)
    for row in range(B):
        out[..., row, row : row + A + 1] = a[..., ::-1]
    for row in range(A):
        out[..., B + row, row : row + B + 1] = b[..., ::-1]
    return out


def derivative(a) -> np.ndarray:
    """Ascending coefficients of the derivative of polynomials with ascending coefficients ``a``."""
    return a[..., 1:] * np.arange(1, a.shape[-1])


def hadamard(matrices) -> np.ndarray:
    """Hadamard's bound on |det| of each matrix: the product of its rows' norms."""
    return np.sqrt(np.prod((matrices.real**2 + matrices.imag**2).sum(axis=-1), axis=-1))


def root_free(coefs, lo, hi, count: int = 64) -> np.ndarray:
    """(N,) bool: rows certainly without a root in [lo, hi] (a sufficient test, up to rounding).

    |f| is sampled at ``count`` angles across [lo, hi]; f cannot vanish within h/2 of a sample
    where |f| > L h / 2, L = Σ |p c_p| bounding |f'|.  Rows it cannot clear may still have no root.
    """
    d = (coefs.shape[-1] - 1) // 2
    angles = np.linspace(lo, hi, count)
    step = (hi - lo) / (count - 1)
    slope = np.abs(coefs) @ np.abs(np.arange(-d, d + 1))
    least = np.abs(evaluate(coefs, angles)).min(axis=-1)
    return least > slope * step / 2 * (1 + 1e-9)


def root_free_2d(coefs, box, count: int = 24) -> np.ndarray:
    """(N,) bool: rows certainly without a zero in ``box`` ((2, 2): [lo, hi] of each angle).

    For trigonometric polynomials in two angles with coefficients (N, 2d + 1, 2d + 1) (first
    angle, second angle); the test of :func:`root_free` on a ``count`` x ``count`` grid of the box.
    """
    d = (coefs.shape[-1] - 1) // 2
    freq = np.abs(np.arange(-d, d + 1))
    magnitude = np.abs(coefs)
    slopes = [np.einsum("npq,p->n", magnitude, freq), np.einsum("npq,q->n", magnitude, freq)]
    axes = [np.linspace(lo, hi, count) for lo, hi in box]
    steps = [(hi - lo) / (count - 1) for lo, hi in box]
    inner = evaluate(coefs, axes[1])  # (N, 2d + 1, count): the second angle summed out
    values = evaluate(np.swapaxes(inner, 1, 2), axes[0])  # (N, count, count)
    least = np.abs(values).min(axis=(1, 2))
    return least > (slopes[0] * steps[0] + slopes[1] * steps[1]) / 2 * (1 + 1e-9)


def polynomial_roots(coefs):
    """Every root of polynomials with ascending coefficients (N, M): (N, M - 1) complex, NaN-padded.

    A row's degree is found from its coefficients (negligible ones, below 1e-11 of the row's
    largest, dropped at either end: a root at 0 or at infinity is not returned), so that a
    polynomial of lower degree than its row has no spurious roots from rounding noise.  Rows
    that are all zero have none.
    """
    coefs = np.asarray(coefs, dtype=complex)
    count, width = coefs.shape
    out = np.full((count, width - 1), np.nan, dtype=complex)
    scale = np.abs(coefs).max(axis=1)
    big = np.abs(coefs) > _NEGLIGIBLE * scale[:, None]
    low = np.argmax(big, axis=1)
    high = width - 1 - np.argmax(big[:, ::-1], axis=1)
    degree = np.where(big.any(axis=1), high - low, 0)
    for deg in np.unique(degree):
        if deg == 0:
            continue
        rows = np.flatnonzero(degree == deg)
        # The coefficients low .. high of each row, made monic: a companion matrix per row.
        poly = coefs[rows[:, None], low[rows, None] + np.arange(deg + 1)]
        companion = np.zeros((len(rows), deg, deg), dtype=complex)
        companion[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
        companion[:, :, -1] = -poly[:, :-1] / poly[:, -1:]
        out[rows, :deg] = np.linalg.eigvals(companion)
    return out


def unit_roots(coefs):
    """Real roots of trigonometric polynomials with coefficients (N, 2d + 1) (order -d..d).

    Returns (N, 2d) angles in (-π, π] (NaN-padded) and (N,) whether every coefficient is zero
    (the polynomial vanishes: no roots to give).  The roots of w^d f on the unit circle, within
    UNIT_SLACK (:func:`polynomial_roots`).
    """
    coefs = np.asarray(coefs, dtype=complex)
    roots = polynomial_roots(coefs)
    real = np.abs(np.abs(roots) - 1.0) < UNIT_SLACK
    return np.where(real, np.angle(roots), np.nan), ~(np.abs(coefs) > 0).any(axis=1)


def share_a_root(a, b, *, tolerance=1e-6) -> np.ndarray:
    """(N,) bool: polynomials with ascending coefficients a and b (one pair per row) have a common root.

    Roots α, β are taken as common when |α - β| <= tolerance (1 + |α|).  With ``b`` None, whether
    ``a`` has a repeated root.  Unlike the size of the resultant, this does not depend on how the
    polynomials are scaled or how far apart their roots are.
    """
    ra = polynomial_roots(a)
    rb = ra if b is None else polynomial_roots(b)
    gap = np.abs(ra[:, :, None] - rb[:, None, :]) / (1 + np.abs(ra[:, :, None]))
    if b is None:
        gap[:, np.arange(ra.shape[1]), np.arange(ra.shape[1])] = np.inf
    return (np.nan_to_num(gap, nan=np.inf) <= tolerance).any(axis=(1, 2))
