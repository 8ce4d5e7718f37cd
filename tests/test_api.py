"""The Python API's contracts: units, validators, module paths."""

import importlib
import math
import pickle
import sys
import warnings

import numpy as np
import pytest

import ftw
from common import PA10, p2_limits
from ftw._validation import check_failures, check_joint


def test_deprecated_module_path_gives_the_same_module_and_warns():
    sys.modules.pop("ftw.areas.exact", None)
    with pytest.warns(DeprecationWarning, match="ftw.measure.exact"):
        old = importlib.import_module("ftw.areas.exact")
    assert old is importlib.import_module("ftw.measure.exact")
    assert callable(ftw.areas)  # the function keeps working even once the alias module is imported
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import ftw.areas as alias
    assert alias(PA10, p2_limits(), method="exact").A0 == pytest.approx(0.9932, abs=5e-5)


@pytest.mark.parametrize(
    "given, expected",
    [((2,), (2,)), (2, (2,)), ([3, 1], (1, 3)), (np.array([1, 2]), (1, 2)), ((2.0,), (2,))],
)
def test_failure_sets_accepted(given, expected):
    assert check_failures(given, 3) == expected


# [3, 1, 3]: a set names each joint once; a joint given twice is most likely a typo, not a set
@pytest.mark.parametrize(
    "given", [(1.5,), (0,), (4,), [], [True], "2", None, 2.5, (-1,), (math.nan,), [3, 1, 3]]
)
def test_failure_sets_refused_naming_the_argument(given):
    with pytest.raises(ftw.FtwInputError) as info:
        check_failures(given, 3)
    assert info.value.argument == "failures"


@pytest.mark.parametrize("joint", [0, 4, 1.7, True, "1", math.inf])
def test_joint_numbers_refused(joint):
    with pytest.raises(ftw.FtwInputError, match="joints are numbered 1, 2, 3"):
        check_joint(joint, 3)


def test_every_public_function_uses_the_same_failure_validator():
    points = [[0.0, 0.5]]
    for call in (
        lambda f: ftw.in_wf(PA10, points, p2_limits(), failures=f),
        lambda f: ftw.membership(PA10, points, p2_limits(), failures=f),
        lambda f: ftw.explain_point(PA10, points[0], p2_limits(), failures=f),
        lambda f: ftw.grid_areas(PA10, p2_limits(), resolution=20, failures=f),
        lambda f: ftw.exact_areas(PA10, p2_limits(), failures=f),
        lambda f: PA10.with_failures(f),
    ):
        with pytest.raises(ftw.FtwInputError) as info:
            call([0])
        assert info.value.argument == "failures"


def test_units_are_explicit():
    arm = ftw.Arm.from_degrees("pa10", [0.45, 0.5, 0.45], [-94, -143, -150], [94, 143, 150], [0, 90, 90])
    assert np.allclose(arm.upper, PA10.upper)
    again = eval(repr(arm), {"Arm": ftw.Arm, "inf": math.inf})  # noqa: S307 - our own repr
    assert np.allclose(again.lower, arm.lower) and again.failures == arm.failures
    limits = ftw.Limits.from_degrees(arm, [-10, 60, 50], [30, 120, 130])
    assert limits.to_dict()["lower"] == [-10.0, 60.0, 50.0]
    with pytest.warns(ftw._validation.FtwWarning, match="degrees"):
        ftw.Arm("deg", [0.45, 0.5, 0.45], [-94, -143, -150], [94, 143, 150], [0, 1.5, 1.5])
    with pytest.warns(ftw._validation.FtwWarning, match="millimetres"):
        ftw.Arm.from_degrees("mm", [450, 500, 450], [-94, -143, -150], [94, 143, 150], [0, 90, 90])


def test_free_joints_keep_their_infinite_limits():
    arm = ftw.Arm.from_degrees("free", [1, 1, 1], [-math.inf] * 3, [math.inf] * 3, [0, 90, 90])
    assert np.isinf(arm.lower).all() and "inf" in repr(arm)


def test_errors_pickle_as_themselves():
    error = pickle.loads(pickle.dumps(ftw.FtwInputError("links", "must be > 0")))
    assert (
        type(error) is ftw.FtwInputError and error.argument == "links" and str(error) == "links: must be > 0"
    )


def test_a_lattice_can_be_given_as_three_lists():
    lattice = ftw.Lattice.coerce([[10, 5], [5], [5.0]])
    assert lattice.dtheta1 == (5.0, 10.0) and len(lattice.designs) == 2
    with pytest.raises(ftw.FtwInputError) as info:
        ftw.Lattice((-5.0,), (5.0,), (5.0,))
    assert info.value.argument == "dtheta1"
    with pytest.raises(ftw.FtwInputError) as info:
        ftw.Lattice.from_range(step=math.inf)
    assert info.value.argument == "step"


def test_undefined_ratio_is_nan_not_zero():
    empty = ftw.Limits.from_degrees(PA10, [0, 90, 90], [0, 90, 90])
    result = ftw.exact_areas(PA10, empty)
    assert result.A0 == 0 and math.isnan(result.AF_over_A0) and result.to_dict()["AF_over_A0"] is None


PAIRS = "a function of \\(done, total\\)"


@pytest.mark.parametrize(
    ("call", "expected"),
    [
        (lambda p: ftw.grid_areas(PA10, p2_limits(), resolution=20, progress=p), PAIRS),
        (lambda p: ftw.areas(PA10, p2_limits(), method="exact", progress=p), PAIRS),
        (lambda p: ftw.sweep(PA10, [[10], [10], [10]], resolution=20, progress=p), PAIRS),
        (lambda p: ftw.reproduce("unused-folder", progress=p), "a function of a line of text"),
    ],
)
def test_a_progress_that_is_not_a_function_is_refused_before_any_work(call, expected, tmp_path, monkeypatch):
    # Before: grid_areas and sweep raised TypeError ("'int' object is not callable") at the first report.
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ftw.FtwInputError, match=f"^progress: expected {expected}, got int$"):
        call(3)
    assert not (tmp_path / "unused-folder").exists()


def test_exact_areas_report_progress_region_by_region():
    calls = []
    four = ftw.preset("planar4r")
    result = ftw.exact_areas(four, ftw.symmetric_limits(four, [20] * 4), progress=lambda *a: calls.append(a))
    # W0, W1-W4, WF: 6 regions, one call before the first and one after each.
    assert calls == [(k, 6) for k in range(7)]
    assert round(result.AF, 6) == 0.321353
