"""Pareto front of a sweep: the non-dominated designs for maximising (A0/A0max, AF/A0)."""

from __future__ import annotations

import numpy as np

from ftw._validation import FtwInputError

__all__ = ["pareto_mask"]


def pareto_mask(objectives) -> np.ndarray:
    """(n,) bool: which rows of ``objectives`` are Pareto optimal when every column is maximised.

    A row is dominated when another row is at least as good in every objective and strictly
    better in one.  Rows with identical objectives do not dominate each other, so duplicates
    of a non-dominated point are all kept; NaN rows are never optimal.  For two objectives a
    sort does it in O(n log n); more objectives fall back to a pairwise check.

    Parameters
    ----------
    objectives : (n, k) array

    Examples
    --------
    >>> pareto_mask([[1, 0], [0, 1], [0.5, 0.5], [0.4, 0.4], [1, 0]]).tolist()
    [True, True, True, False, True]
    """
    values = np.asarray(objectives, dtype=float)
    if values.ndim != 2:
        raise FtwInputError("objectives", f"expected an (n, k) array, got shape {values.shape}")
    finite = np.isfinite(values).all(axis=1)
    mask = np.zeros(len(values), dtype=bool)
    rows = np.flatnonzero(finite)
    if len(rows) == 0:
        return mask
    v = values[rows]
    if v.shape[1] == 2:
        order = np.lexsort((-v[:, 1], -v[:, 0]))  # f1 descending, then f2 descending
        f1, f2 = v[order, 0], v[order, 1]
        # Best f2 among rows with strictly larger f1: a row survives only if it beats that.
        group_start = np.r_[True, f1[1:] != f1[:-1]]
        group_id = np.cumsum(group_start) - 1
        group_best = f2[group_start]  # first row of each group holds its best f2
        best_before = np.r_[-np.inf, np.maximum.accumulate(group_best)[:-1]]
        keep = (f2 == group_best[group_id]) & (f2 > best_before[group_id])
        mask[rows[order[keep]]] = True
        return mask
    better_eq = (v[:, None, :] >= v[None, :, :]).all(axis=2)
    strictly = (v[:, None, :] > v[None, :, :]).any(axis=2)
    dominated = (better_eq & strictly).any(axis=0)
    mask[rows[~dominated]] = True
    return mask
