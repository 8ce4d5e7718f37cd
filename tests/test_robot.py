import numpy as np
import pytest

from common import PA10
from ftw import FtwInputError, load_arm, preset, symmetric_limits
from ftw.robot import Arm, Limits


def test_pa10_preset_matches_paper():
    assert PA10.links.tolist() == [0.45, 0.5, 0.45]
    assert np.degrees(PA10.lower).round(6).tolist() == [-94, -143, -150]
    assert np.degrees(PA10.upper).round(6).tolist() == [94, 143, 150]
    assert np.degrees(PA10.nominal).round(6).tolist() == [0, 90, 90]
    assert PA10.failures == (1, 2, 3)


def test_robot_file_round_trip(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(
        'name = "x"\nlinks = [1, 2, 1.5]\nlower = [-90, -inf, -120]\nupper = [90, inf, 120]\n'
        "nominal = [0, 45, 30]\nfailures = [2]\n"
    )
    arm = load_arm(path)
    assert arm.name == "x" and arm.failures == (2,)
    assert arm.unlimited(1) and not arm.unlimited(0)
    physical = arm.physical.array
    assert physical[1, 1] - physical[1, 0] == pytest.approx(2 * np.pi)


@pytest.mark.parametrize(
    "text, message",
    [
        ("links = [1]\nlower=[0]\nupper=[1]\nnominal=[0]\n", "2 to 8 joints"),
        ("links = [1, 2, 3]\n", "missing key"),
        ('links = [1, "a", 3]\nlower=[-1,-1,-1]\nupper=[1,1,1]\nnominal=[0,0,0]\n', "numbers"),
        ("links = [1, 0, 3]\nlower=[-1,-1,-1]\nupper=[1,1,1]\nnominal=[0,0,0]\n", "> 0"),
        ("links = [1, 1, 3]\nlower=[-1,-1,-1]\nupper=[1,-2,1]\nnominal=[0,0,0]\n", "must not exceed"),
        ("links = [1, 1, 3]\nlower=[-1,-1,-1]\nupper=[1,1,1]\nnominal=[0,5,0]\n", "nominal"),
        ("links = [1, 1, 3\n", "TOML"),
        ("links = [1, 1, 1]\nlower=[-1,-1,-1]\nupper=[1,1,1]\nnominal=[0,0,0]\nspeed=3\n", "unknown key"),
    ],
)
def test_broken_robot_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "arm.toml"
    path.write_text(text)
    with pytest.raises(FtwInputError, match=message) as info:
        load_arm(path)
    assert str(path) in str(info.value)


def test_unknown_preset_lists_choices():
    with pytest.raises(FtwInputError, match="pa10"):
        preset("pa11")


@pytest.mark.parametrize("dtheta", [[100, 50, 60], [5, 54, 5], [5, 5, 61], [-1, 5, 5]])
def test_limits_outside_physical_range_are_refused(dtheta):
    with pytest.raises(FtwInputError, match="dtheta"):
        symmetric_limits(PA10, dtheta)


def test_limits_at_physical_bounds_are_allowed():
    limits = symmetric_limits(PA10, [94, 53, 60])
    assert np.degrees(limits.upper).round(9).tolist() == [94, 143, 150]
    assert limits.dtheta is not None


def test_asymmetric_limits_have_no_dtheta():
    limits = Limits(PA10, np.radians([-10, 80, 70]), np.radians([20, 100, 100]))
    assert limits.dtheta is None
    with pytest.raises(FtwInputError, match="physical"):
        Limits(PA10, np.radians([-100, 80, 70]), np.radians([20, 100, 100]))


def test_arm_rejects_bad_failures():
    with pytest.raises(FtwInputError, match="failures"):
        Arm("x", np.ones(3), -np.ones(3), np.ones(3), np.zeros(3), failures=(0,))
