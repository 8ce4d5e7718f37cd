"""The compiled 3R membership kernel (numba) against the numpy kernel it twins."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import ftw
from ftw._validation import FtwInputError
from ftw.boundary.regions import region_boundary
from ftw.membership import in_w0, in_wi, limits_array

pytest.importorskip("numba", reason='the compiled kernel needs numba (pip install ".[fast]")')


def _random_arm(rng, index):
    links = rng.uniform(0.1, 0.6, 3)
    lower, upper = -rng.uniform(20, 180, 3), rng.uniform(20, 180, 3)
    if index % 4 == 0:
        lower[0], upper[0] = -180, 180  # a joint with a whole turn
    nominal = rng.uniform(0.3, 0.7) * lower + rng.uniform(0.3, 0.7) * upper
    arm = ftw.Arm.from_degrees("random", links, lower, upper, nominal)
    half = rng.uniform(0.5, 60, 3)
    if index % 5 == 1:
        half[rng.integers(3)] = 0.0  # a joint held: a single lock angle, a zero-width window
    low = np.maximum(nominal - half, lower)
    high = np.minimum(nominal + half, upper)
    return arm, ftw.Limits.from_degrees(arm, low, high)


def _near_boundaries(arm, limits):
    """Points 1e-7 m either side of every boundary curve: where a wrong breakpoint would show."""
    points = []
    for region in ("W0", "W1", "W2", "W3"):
        try:
            boundary = region_boundary(arm, limits, region)
        except ftw.BoundaryError:
            continue
        for arc in boundary.arcs:
            p = arc.points(17)
            tangent = np.gradient(p, axis=0)
            normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
            normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
            for offset in (-1e-7, 1e-7):  # on a curve itself the last bit of sin, cos may decide
                points.append(p + offset * normal)
    return np.concatenate(points) if points else np.zeros((0, 2))


def _all_tests(arm, limits, points):
    return np.array([in_w0(arm, points, limits)] + [in_wi(arm, points, limits, j) for j in (1, 2, 3)])


def test_the_compiled_kernel_decides_every_point_as_the_numpy_kernel(monkeypatch):
    rng = np.random.default_rng(12)
    checked = inside = 0
    for index in range(40):
        arm, limits = _random_arm(rng, index)
        points = np.concatenate(
            [rng.uniform(-1.05, 1.05, (1500, 2)) * arm.reach, _near_boundaries(arm, limits), [[0.0, 0.0]]]
        )
        monkeypatch.setenv("FTW_KERNEL", "numpy")
        reference = _all_tests(arm, limits, points)
        monkeypatch.setenv("FTW_KERNEL", "numba")
        compiled = _all_tests(arm, limits, points)
        mismatch = np.argwhere(reference != compiled)
        assert not len(mismatch), f"arm {index}: region/point {mismatch[:5].tolist()} differ"
        checked += reference.size
        inside += reference.sum()
    assert 0.2 * checked < inside < 0.8 * checked  # both answers are common: the check can fail


def test_exact_areas_are_the_same_with_either_kernel(monkeypatch):
    arm = ftw.preset("pa10")
    for dtheta in ([24.4, 45.1, 40.9], [5, 50, 15], [40, 10, 60]):
        limits = ftw.symmetric_limits(arm, dtheta)
        found = {}
        for mode in ("numpy", "numba"):
            monkeypatch.setenv("FTW_KERNEL", mode)
            ftw.measure.exact._WI_CACHE.clear()
            found[mode] = ftw.exact_areas(arm, limits, boundaries=False)
        reference, compiled = found["numpy"], found["numba"]
        expected = (reference.A0, reference.AF, *reference.Ai)
        assert (compiled.A0, compiled.AF, *compiled.Ai) == pytest.approx(expected, abs=1e-12)


def test_the_kernel_is_chosen_by_name(monkeypatch):
    arm = ftw.preset("pa10")
    limits = limits_array(ftw.symmetric_limits(arm, [24.4, 45.1, 40.9]), arm)
    monkeypatch.setenv("FTW_KERNEL", "fortran")
    with pytest.raises(FtwInputError, match="FTW_KERNEL: 'fortran' is not one of auto, numpy, numba"):
        in_w0(arm, [[0.0, 0.5]], limits)
    for mode in ("auto", "NumPy", "numba", ""):
        monkeypatch.setenv("FTW_KERNEL", mode)
        assert in_w0(arm, [[0.0, 0.5], [1.4, 0.0]], limits).tolist() == [True, False]


@pytest.mark.parametrize(
    "where, error, words",
    [
        ("_import_compiled", RuntimeError("cannot cache function 'decide': no locator available"),
         "numba cannot compile here \\(RuntimeError: .*no locator available"),
        ("_warm_up", OSError(28, "No space left on device"),  # the first compile, a full disk under the cache
         "numba cannot compile here \\(OSError: \\[Errno 28\\] No space left on device"),
        ("_import_compiled", ModuleNotFoundError("No module named 'numba'", name="numba"),
         "numba is not installed \\(the .\\[fast\\] extra\\)"),
    ],
)  # fmt: skip
def test_the_kernel_falls_back_to_numpy_and_says_why(monkeypatch, where, error, words):
    # Hostile review: a full disk under numba's cache failed at the first compile, outside the
    # guarded import, and `ftw area` exited 2 with "cannot write to standard output".
    membership = importlib.import_module("ftw.membership")
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [24.4, 45.1, 40.9])

    def broken(*args):
        raise error

    monkeypatch.setattr(membership, where, broken)
    monkeypatch.setenv("FTW_KERNEL", "auto")
    assert not membership.load_kernel(arm)  # auto: numpy, the same answers
    assert in_w0(arm, [[0.0, 0.5], [1.4, 0.0]], limits).tolist() == [True, False]
    monkeypatch.setenv("FTW_KERNEL", "numba")
    with pytest.raises(FtwInputError, match=f"^FTW_KERNEL: {words}.*; use auto or numpy$"):
        in_w0(arm, [[0.0, 0.5]], limits)


def test_a_long_job_loads_the_kernel_only_when_it_pays(monkeypatch):
    membership = importlib.import_module("ftw.membership")
    monkeypatch.setenv("FTW_KERNEL", "auto")
    assert not membership.load_kernel(ftw.preset("pa10"), points=10_000)
    assert membership._kernel_state["module"] is None
    assert membership.load_kernel(ftw.preset("pa10"), points=10**7)


def test_the_kernel_is_loaded_up_front_only_for_3r_arms(monkeypatch):
    membership = importlib.import_module("ftw.membership")
    monkeypatch.setenv("FTW_KERNEL", "auto")
    assert not membership.load_kernel(ftw.preset("planar4r"))
    assert membership._kernel_state["module"] is None  # nothing imported for a 4R arm
    assert membership.load_kernel(ftw.preset("pa10"))
    assert membership._compiled_kernel(1) is not None


def test_the_compiled_constants_are_the_numpy_kernels():
    # Written as literals in ftw._compiled (numba's cache checks that file's own source only).
    compiled = importlib.import_module("ftw._compiled")
    assert compiled._TOL == importlib.import_module("ftw.membership")._TOL
    assert compiled._REACH == importlib.import_module("ftw.kinematics")._REACH


@pytest.mark.parametrize(
    "broken, words",
    [
        ("jit off", "numba's compiler is switched off \\(NUMBA_DISABLE_JIT\\)"),
        ("numpy too new", "numba cannot be imported \\(Numba needs NumPy 2.3 or less"),
    ],
)
def test_a_numba_that_cannot_help_is_named_and_left_out(monkeypatch, broken, words):
    # Hostile review: with NUMBA_DISABLE_JIT=1 auto ran numba's uncompiled loops (15 s for one
    # design), and a numba that fails to import was reported as "not installed".
    membership = importlib.import_module("ftw.membership")
    if broken == "jit off":
        monkeypatch.setattr(importlib.import_module("numba").config, "DISABLE_JIT", True)
    else:

        def too_new():
            raise ImportError("Numba needs NumPy 2.3 or less. Got NumPy 2.9.", name="ftw._compiled")

        monkeypatch.setattr(membership, "_import_compiled", too_new)
    arm = ftw.preset("pa10")
    monkeypatch.setenv("FTW_KERNEL", "auto")
    assert not membership.load_kernel(arm)
    monkeypatch.setenv("FTW_KERNEL", "numba")
    with pytest.raises(FtwInputError, match=f"FTW_KERNEL: {words}"):
        membership.check_kernel_choice()
