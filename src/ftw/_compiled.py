"""The 3R membership test compiled with numba (``pip install ".[fast]"``), point by point.

:func:`ftw.membership.in_w0` and :func:`~ftw.membership.in_wi` of a 3R arm project each point's
self-motion onto one joint: the feasible angles of that joint are cut at closed-form breakpoints
(the singular angles of the arm left after holding it, and the angles at which another joint
reaches a limit), and one configuration inside each piece decides the piece.  numpy does that
with a dozen arrays per call (``membership._feasible_chunk``, then ``JointIntervals.meets`` /
``covers``), which costs about 2 µs a point and 0.1 ms a call.  This module does the same
arithmetic, formula for formula, in one compiled loop per point, and stops as soon as a point is
settled (W0: the first reachable piece in the range; Wi: the first unreachable one).  The numpy
path stays the reference: ``tests/test_compiled.py`` checks that both give the same answer.

Imported only when numba is installed and a process has enough points to test for it to pay
(``membership._compiled_kernel``, ``membership.load_kernel``); compiled once per installation
(``cache=True``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI
_TOL = 1e-10  # membership._TOL
_REACH = 1.0 + 1e-12  # kinematics._REACH


@numba.njit(cache=True, inline="always")
def _turns(angle):
    return angle - _TWO_PI * math.floor(angle * _INV_TWO_PI)


@numba.njit(cache=True, inline="always")
def _inside(q, lower, upper):
    span = upper - lower
    if span >= _TWO_PI:
        return True
    return _turns(q - lower + _TOL) - _TOL <= span + _TOL


@numba.njit(cache=True)
def _branch_angles(l1, l2, l3, x, y, joint, theta, base, out):
    """kinematics._locked_branch_angles at one point and one angle.

    ``out`` gets (a0, b0, a1, b1): the two other joints' angles (in increasing joint order) on
    branch +1 then branch -1; returns the sub-problem's elbow cosine.
    """
    cos, sin = math.cos(theta), math.sin(theta)
    if joint == 0:
        px, py = x * cos + y * sin - l1, y * cos - x * sin
        cosine = (px * px + py * py - l2 * l2 - l3 * l3) / (2 * l2 * l3)
        clipped = min(max(cosine, -1.0), 1.0)
        elbow = math.acos(clipped)
        shoulder = math.atan2(l3 * math.sqrt(1 - clipped * clipped), l2 + l3 * clipped)
        turn = math.atan2(py, px)
        out[0], out[1], out[2], out[3] = turn - shoulder, elbow, turn + shoulder, -elbow
        return cosine
    if joint == 2:
        cx, cy = l2 + l3 * cos, l3 * sin
    else:
        cx, cy = l1 + l2 * cos, l2 * sin
    length = math.sqrt(cx * cx + cy * cy)
    offset = math.atan2(cy, cx)
    if joint == 2:
        first, second = l1, length
    else:
        first, second = length, l3
    cosine = (x * x + y * y - first * first - second * second) / (2 * first * second)
    clipped = min(max(cosine, -1.0), 1.0)
    elbow = math.acos(clipped)
    shoulder = math.atan2(second * math.sqrt(1 - clipped * clipped), first + second * clipped)
    if joint == 2:
        out[0], out[1], out[2], out[3] = base - shoulder, elbow - offset, base + shoulder, -elbow - offset
        return cosine
    turn, shift = base - offset, offset - theta
    out[0], out[1], out[2], out[3] = turn - shoulder, elbow + shift, turn + shoulder, -elbow + shift
    return cosine


@numba.njit(cache=True)
def _singular(l1, l2, l3, x, y, joint, out):
    """kinematics._singular_angles_complex at one point: up to 4 angles into ``out``; the count."""
    r = math.hypot(x, y)
    count = 0
    for k in range(2):
        if joint == 0:
            radius = l2 + l3 if k == 0 else abs(l2 - l3)
            if r == 0.0:
                continue  # numpy: a division by zero, NaN or ±inf cosine, no angle
            cosine = (r * r + l1 * l1 - radius * radius) / (2 * l1 * r)
            base = math.atan2(y, x)
        elif joint == 2:
            radius = r + l1 if k == 0 else abs(r - l1)
            cosine = (radius * radius - l2 * l2 - l3 * l3) / (2 * l2 * l3)
            base = 0.0
        else:
            radius = r + l3 if k == 0 else abs(r - l3)
            cosine = (radius * radius - l1 * l1 - l2 * l2) / (2 * l1 * l2)
            base = 0.0
        if abs(cosine) <= _REACH:
            angle = math.acos(min(max(cosine, -1.0), 1.0))
            out[count] = base + angle
            out[count + 1] = base - angle
            count += 2
    return count


@numba.njit(cache=True)
def _decide(l1, l2, l3, x, y, joint, limits, lo, hi, lower, upper, covers, breaks, angles, cand):
    """One point: ``covers`` (Wi) or ``meets`` (W0) of [lower, upper] by joint's feasible pieces."""
    base = math.atan2(y, x)
    count = 2
    breaks[0], breaks[1] = lo, hi
    if hi - lo > 0:
        got = _singular(l1, l2, l3, x, y, joint, cand)
        for k in range(got):
            c = lo + _turns(cand[k] - lo)
            if c <= hi:
                breaks[count] = c
                count += 1
        for j in range(3):
            if j == joint or limits[j, 1] - limits[j, 0] >= _TWO_PI:
                continue
            for side in range(2):
                cosine = _branch_angles(l1, l2, l3, x, y, j, limits[j, side], base, angles)
                if abs(cosine) > _REACH:
                    continue
                # joint's angle among the other two's (increasing joint order), on both branches
                slot = 0 if joint < 3 - j - joint else 1
                for a in (angles[slot], angles[2 + slot]):
                    c = lo + _turns(a - lo)
                    if c <= hi:
                        breaks[count] = c
                        count += 1
        # insertion sort (at most 14 values)
        for k in range(1, count):
            v = breaks[k]
            m = k - 1
            while m >= 0 and breaks[m] > v:
                breaks[m + 1] = breaks[m]
                m -= 1
            breaks[m + 1] = v
        pieces = count - 1
    else:
        breaks[1] = lo
        pieces = 1
    first, second = (1, 2) if joint == 0 else ((0, 2) if joint == 1 else (0, 1))
    single = upper - lower <= 0
    slack = _TOL if (single and not covers) else 0.0
    low, high = lower - slack, upper + slack
    any_relevant = False
    for k in range(pieces):
        start, end = breaks[k], breaks[k + 1]
        if not end >= start:
            continue  # not known
        point = single and start <= lower and lower <= end
        if not covers:
            point = point or (end <= start and lower <= start and start <= upper)
        overlap = min(end, high) - max(start, low)
        if not (overlap > 0 or point):
            continue
        any_relevant = True
        mid = 0.5 * (start + end)
        cosine = _branch_angles(l1, l2, l3, x, y, joint, mid, base, angles)
        f0, f1, s0, s1 = limits[first, 0], limits[first, 1], limits[second, 0], limits[second, 1]
        ok = abs(cosine) <= _REACH and (
            (_inside(angles[0], f0, f1) and _inside(angles[1], s0, s1))
            or (_inside(angles[2], f0, f1) and _inside(angles[3], s0, s1))
        )
        if covers and not ok:
            return False
        if not covers and ok:
            return True
    if covers:
        return any_relevant and lower >= lo - _TOL and upper <= hi + _TOL
    return False


@numba.njit(cache=True)
def decide(links, x, y, joint, limits, window, lower, upper, covers):
    """(N,) bool: ``feasible_intervals(...).covers(lower, upper)`` or ``.meets(lower, upper)``.

    ``links``: the 3 link lengths; ``x, y``: the points; ``joint``: 0-based projected joint;
    ``limits``: (3, 2) box (radians) for the other joints; ``window``: joint's angles considered.
    """
    l1, l2, l3, lo, hi = links[0], links[1], links[2], window[0], window[1]
    out = np.empty(x.shape[0], dtype=np.bool_)
    breaks, angles, cand = np.empty(16), np.empty(4), np.empty(4)
    for p in range(x.shape[0]):
        out[p] = _decide(
            l1, l2, l3, x[p], y[p], joint, limits, lo, hi, lower, upper, covers, breaks, angles, cand
        )
    return out
