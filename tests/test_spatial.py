"""Arms from URDF files and DH models (ftw.spatial), reduced as the paper reduces the PA-10."""

from __future__ import annotations

import importlib.metadata
import math
import re
from pathlib import Path

import numpy as np
import pytest

import ftw
from ftw import FtwInputError
from hostile_helpers import assert_user_error, run_inprocess

pytest.importorskip("yourdfpy", reason="URDF reading needs the urdf extra: pip install 'ftw[urdf]'")

DATA = Path(__file__).parent / "data"
PA10_URDF = DATA / "pa10_7dof.urdf"
PA10_DH = DATA / "pa10_7dof_dh.toml"
PLANAR4R_URDF = DATA / "planar4r.urdf"
PA10_LOCKS = {"S1": 0, "S3": 0, "E2": 0, "W2": 0}
PLANAR4R_NOMINAL = [0, 0, -30, 75]  # planar4r's θ* in the URDF's own joint coordinates
FIELDS = ("links", "lower", "upper", "nominal")


def same_arm(a, b, tol=0.0):
    for key in FIELDS:
        x, y = getattr(a, key), getattr(b, key)
        assert np.array_equal(np.isinf(x), np.isinf(y)), key
        finite = np.isfinite(x)
        assert np.abs(x[finite] - y[finite]).max(initial=0.0) <= tol, (key, x, y)
    assert a.failures == b.failures


def rtb():
    return pytest.importorskip(
        "roboticstoolbox", reason="DH models need the rtb extra: pip install 'ftw[rtb]'"
    )


def stdout_without_name(result):
    assert result.code == 0, result.err
    return re.sub(r"^robot \S+,", "robot NAME,", result.out)


def assert_bad_input(result, pattern):
    line = assert_user_error(result)
    assert re.search(pattern, line), line


# ---- the paper's reduction, through a URDF and a DH table --------------------------------------


def test_pa10_urdf_is_the_paper_arm_to_the_last_bit():
    arm, reduction = ftw.from_urdf(PA10_URDF, lock=PA10_LOCKS, nominal=[0, 90, 90], details=True)
    same_arm(arm, ftw.preset("pa10"))
    assert reduction.joints == ("S2", "E1", "W1")
    assert reduction.signs == (1, 1, 1)
    assert reduction.misalignment == 0.0 and reduction.fk_error < 1e-12


def test_pa10_dh_table_is_the_paper_arm_to_the_last_bit():
    rtb()
    arm, reduction = ftw.from_dh(PA10_DH, lock=PA10_LOCKS, details=True)
    same_arm(arm, ftw.preset("pa10"))
    assert reduction.joints == ("S2", "E1", "W1")


@pytest.mark.parametrize(
    "source",
    [
        ["--urdf", str(PA10_URDF), "--tip", "tool", "--nominal", "0", "90", "90"],
        ["--dh", str(PA10_DH)],
    ],
    ids=["urdf", "dh"],
)
def test_cli_prints_table_one_exactly_as_the_preset(capsys, source):
    if "--dh" in source:
        rtb()
    design = ["--dtheta", "24.4", "45.1", "40.9", "--method", "exact"]
    reduced = run_inprocess(capsys, *["area", *source, "--lock", "S1=0", "S3=0", "E2=0", "W2=0", *design])
    preset = run_inprocess(capsys, *["area", "--robot", "pa10", *design])
    assert stdout_without_name(reduced) == stdout_without_name(preset)
    assert "0.222349" in reduced.out  # Table I, AF of the P2 design
    assert "planar joints S2, E1, W1" in reduced.err


def test_a_4r_urdf_written_as_urdfs_are_is_its_toml_twin():
    # Tilted plane, a built-in bend, a reversed axis, a turned frame, joints off the plane.
    arm, reduction = ftw.from_urdf(PLANAR4R_URDF, nominal=PLANAR4R_NOMINAL, details=True)
    twin = ftw.preset("planar4r")
    same_arm(arm, twin)
    assert reduction.signs == (1, 1, -1, 1)
    assert reduction.offsets == (0.0, 30.0, 0.0, -45.0)
    assert reduction.out_of_plane == pytest.approx(0.06)
    limits = ftw.symmetric_limits(arm, [20, 20, 20, 20])
    twin_limits = ftw.symmetric_limits(twin, [20, 20, 20, 20])
    grid = ftw.grid_areas(arm, limits, resolution=60)
    twin_grid = ftw.grid_areas(twin, twin_limits, resolution=60)
    assert (grid.A0, grid.AF, grid.Ai) == (twin_grid.A0, twin_grid.AF, twin_grid.Ai)
    exact = ftw.region_boundary(arm, limits, "W0").area
    assert exact == pytest.approx(ftw.region_boundary(twin, twin_limits, "W0").area, abs=1e-12)


def test_reduced_arm_moves_as_the_model_does():
    # Eq. (1) on the stored arm against the URDF's own forward kinematics, far from θ*, point by
    # point in the reported plane (a mirrored arm or a wrong q1 would show).
    from ftw.spatial.urdf import urdf_chain

    chain = urdf_chain(PLANAR4R_URDF)
    arm, reduction = ftw.from_urdf(PLANAR4R_URDF, nominal=PLANAR4R_NOMINAL, details=True)
    q = np.random.default_rng(5).uniform(-2.5, 2.5, size=(20, 4))
    theta = arm.nominal + np.array(reduction.signs) * (q - np.radians(PLANAR4R_NOMINAL))
    for k in range(len(q)):
        _, _, tip = chain.frames(q[k])
        assert reduction.to_plane(tip[:3, 3]) == pytest.approx(ftw.forward(arm, theta[k]), abs=1e-12)
    assert reduction.angles() == "θ1 = j1, θ2 = j2 + 30, θ3 = -j3, θ4 = j4 - 45"


def test_a_reversed_axis_swaps_the_ends_of_its_limits(tmp_path):
    text = PLANAR4R_URDF.read_text()
    old = '<axis xyz="0 0 -1"/>\n    <limit lower="' + repr(math.radians(-150))
    assert old in text
    path = tmp_path / "reversed.urdf"
    path.write_text(text.replace(old, '<axis xyz="0 0 -1"/>\n    <limit lower="' + repr(math.radians(-100))))
    arm = ftw.from_urdf(path, nominal=PLANAR4R_NOMINAL)
    assert np.degrees([arm.lower[2], arm.upper[2]]).tolist() == [-150.0, 100.0]


def test_a_built_in_bend_keeps_the_range_and_its_middle_within_a_turn(tmp_path):
    # j2 built at 170° (not 30°): its URDF range [-180, 120] is ftw's [-10, 290] (middle 140°, no
    # shift), and θ*2 = 170 + 100 = 270° stays inside it rather than being wrapped to -90°.
    text = PLANAR4R_URDF.read_text().replace(
        f'rpy="0 0 {math.radians(30)!r}"', f'rpy="0 0 {math.radians(170)!r}"'
    )
    path = tmp_path / "bent.urdf"
    path.write_text(text)
    arm = ftw.from_urdf(path, nominal=[0, 100, -30, 75])
    assert np.degrees([arm.lower[1], arm.upper[1], arm.nominal[1]]).tolist() == [-10.0, 290.0, 270.0]
    # j2 built at -170°: [-350, -50], middle -200 -> moved a turn up to [10, 310]
    text = PLANAR4R_URDF.read_text().replace(
        f'rpy="0 0 {math.radians(30)!r}"', f'rpy="0 0 {math.radians(-170)!r}"'
    )
    path.write_text(text)
    arm = ftw.from_urdf(path, nominal=[0, 100, -30, 75])
    assert np.degrees([arm.lower[1], arm.upper[1], arm.nominal[1]]).tolist() == pytest.approx(
        [10.0, 310.0, 290.0]
    )


def test_planar_tolerance_is_bounded_and_a_near_miss_is_reported(tmp_path):
    with pytest.raises(FtwInputError, match=r"^planar_tolerance: at most 1 deg"):
        ftw.from_urdf(PLANAR4R_URDF, planar_tolerance=90)
    tilt = math.tan(math.radians(0.5))
    path = tmp_path / "tilted.urdf"
    path.write_text(PLANAR4R_URDF.read_text().replace('<axis xyz="0 0 -1"/>', f'<axis xyz="0 {tilt!r} -1"/>'))
    with pytest.raises(FtwInputError, match=r"joint j3 turns about an axis 0\.5 deg from joint j1's"):
        ftw.from_urdf(path, nominal=PLANAR4R_NOMINAL)
    with pytest.warns(ftw._validation.FtwWarning, match=r"axes differ by up to 0\.5 deg"):
        arm, reduction = ftw.from_urdf(path, nominal=PLANAR4R_NOMINAL, planar_tolerance=1, details=True)
    assert reduction.misalignment == pytest.approx(0.5, abs=1e-9)
    assert np.abs(arm.links - 0.35).max() < 1e-3


def test_a_base_inside_the_chain_and_a_looping_file(tmp_path):
    arm = ftw.from_urdf(
        PA10_URDF, base="shoulder_base", lock={"S3": 0, "E2": 0, "W2": 0}, nominal=[0, 90, 90]
    )
    same_arm(arm, ftw.preset("pa10"))
    loop = tmp_path / "loop.urdf"
    loop.write_text(
        '<robot name="loop"><link name="r"/><link name="a"/><link name="b"/>'
        '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>'
    )
    with pytest.raises(FtwInputError):
        ftw.from_urdf(loop, tip="b")


def test_lock_with_an_equals_sign_takes_the_following_locks(capsys):
    first = run_inprocess(
        capsys,
        "area",
        "--urdf",
        PA10_URDF,
        "--lock=S1=0",
        "S3=0",
        "E2=0",
        "W2=0",
        "--nominal",
        "0",
        "90",
        "90",
        "--dtheta",
        "5",
        "5",
        "5",
    )
    assert first.code == 0, first.err


def test_limits_and_signs_follow_the_model_coordinates():
    # Joint 3 turns the other way: its URDF range [-150, 150] stays [-150, 150], its θ* flips.
    arm = ftw.from_urdf(PLANAR4R_URDF, nominal=[10, -20, 40, 5])
    assert np.degrees(arm.nominal).round(9).tolist() == [10.0, 10.0, -40.0, -40.0]


def test_continuous_and_full_turn_joints_are_unlimited(tmp_path):
    text = PLANAR4R_URDF.read_text()
    text = text.replace('<joint name="j1" type="revolute">', '<joint name="j1" type="continuous">')
    text = text.replace(
        f'lower="{math.radians(-105)!r}" upper="{math.radians(195)!r}"',
        f'lower="{-math.pi - 1e-11!r}" upper="{math.pi + 1e-11!r}"',
    )
    path = tmp_path / "free.urdf"
    path.write_text(text)
    arm = ftw.from_urdf(path, nominal=PLANAR4R_NOMINAL)
    assert np.isinf(arm.lower[[0, 3]]).all() and np.isinf(arm.upper[[0, 3]]).all()
    assert np.degrees(arm.lower[1:3]).tolist() == [-150.0, -150.0]


def test_tool_point_lengthens_the_last_link():
    arm = ftw.from_urdf(PA10_URDF, lock=PA10_LOCKS, nominal=[0, 90, 90], tip="flange", tool=[0, 0, 0.37])
    same_arm(arm, ftw.preset("pa10"))
    short = ftw.from_urdf(PA10_URDF, lock=PA10_LOCKS, tip="flange")
    assert short.links.tolist() == [0.45, 0.5, 0.08]


def test_locked_angles_change_the_planar_arm():
    # W2 rolls the (straight) tool about its own axis: nothing changes; E2 at 90 deg bends W1 out
    # of the plane of S2 and E1, which the planarity check must refuse.
    rolled = ftw.from_urdf(PA10_URDF, lock={**PA10_LOCKS, "W2": 60}, nominal=[0, 90, 90])
    same_arm(rolled, ftw.preset("pa10"))
    with pytest.raises(FtwInputError, match=r"joint W1 turns about an axis 90 deg from joint S2's"):
        ftw.from_urdf(PA10_URDF, lock={**PA10_LOCKS, "E2": 90})
    # E2 at 180 deg turns W1's axis around: W1 now counts the other way
    flipped, reduction = ftw.from_urdf(PA10_URDF, lock={**PA10_LOCKS, "E2": 180}, details=True)
    assert reduction.signs == (1, 1, -1)


# ---- a URDF that ftw's tests did not write ------------------------------------------------------


def _packaged_urdf(name: str) -> Path:
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install -e '.[dev]')")
    found = [f for f in files if str(f).endswith(name)]
    if not found:
        pytest.skip(f"example-robot-data does not ship {name}")
    return Path(found[0].locate())


def test_ur5_from_its_published_urdf_matches_its_published_dh_model():
    """UR5's shoulder lift, elbow and wrist 1 are a planar 3R arm: URDF and DH must agree."""
    path = _packaged_urdf("ur5_joint_limited_robot.urdf")
    arm, reduction = ftw.from_urdf(
        path,
        tip="wrist_3_link",
        lock={"shoulder_pan_joint": 0, "wrist_2_joint": 0, "wrist_3_joint": 0},
        details=True,
    )
    assert reduction.joints == ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint")
    assert arm.links.tolist() == [0.425, 0.39225, 0.09465]
    assert np.isinf(arm.lower).all()  # ±π in the URDF: every angle reachable
    # the elbow sits 0.1197 m beside the shoulder along the axes: reported, harmless
    assert reduction.misalignment < 1e-6 and reduction.out_of_plane == pytest.approx(0.1197, abs=1e-12)
    # the file rounds π/2 to 1.57079632679 in wrist 1's frame: θ*3 is 90° to 3e-10 deg
    assert np.degrees(arm.nominal) == pytest.approx([0.0, 0.0, 90.0], abs=1e-9)
    rtb()
    dh_arm = ftw.from_dh("UR5", lock={"q1": 0, "q5": 0, "q6": 0})
    assert np.allclose(dh_arm.links, arm.links, atol=1e-12)
    assert np.allclose(dh_arm.nominal, arm.nominal, atol=1e-9)


def test_ur5_needs_a_tip_and_its_pan_joint_locked():
    path = _packaged_urdf("ur5_joint_limited_robot.urdf")
    with pytest.raises(
        FtwInputError, match=r"tip: .*branches below 'world': choose the tip link, one of .*tool0"
    ):
        ftw.from_urdf(path)
    with pytest.raises(FtwInputError, match=r"joint shoulder_lift_joint turns about an axis 90 deg"):
        ftw.from_urdf(path, tip="tool0")


# ---- Denavit-Hartenberg ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["pa10", "planar4r"])
def test_toml_to_dh_to_ftw_round_trip(name):
    rtb()
    arm = ftw.preset(name)
    same_arm(ftw.from_dh(ftw.to_dh(arm)), arm, tol=1e-12)


def test_to_dh_moves_as_eq_one_and_keeps_free_joints_free():
    rtb()
    arm = ftw.Arm.from_degrees(
        "odd", [0.3, 0.7, 0.2, 0.5], [-inf, -120, -30, -170], [inf, 10, 150, 170], [0, -40, 60, 0]
    )
    robot = ftw.to_dh(arm)
    q = np.random.default_rng(1).uniform(-3, 3, size=(10, 4))
    tips = np.array([robot.fkine(qk).t[:2] for qk in q])
    assert np.allclose(tips, ftw.forward(arm, q), atol=1e-12)
    same_arm(ftw.from_dh(robot), arm, tol=1e-12)


def test_modified_dh_table_gives_the_same_arm(tmp_path):
    rtb()
    # Craig's convention: alpha and a of joint j describe the frame before it.
    table = """
name = "pa10_mdh"
convention = "modified"
tool = [0, 0, 0.45]
nominal = [0, 0, 0, 90, 0, 90, 0]
[[joints]]
name = "S1"
d = 0.317
qlim = [-177, 177]
[[joints]]
name = "S2"
alpha = -90
qlim = [-94, 94]
[[joints]]
name = "S3"
alpha = 90
d = 0.45
qlim = [-174, 174]
[[joints]]
name = "E1"
alpha = -90
qlim = [-143, 143]
[[joints]]
name = "E2"
alpha = 90
d = 0.50
qlim = [-255, 255]
[[joints]]
name = "W1"
alpha = -90
qlim = [-150, 150]
[[joints]]
name = "W2"
alpha = 90
qlim = [-270, 270]
"""
    path = tmp_path / "pa10_mdh.toml"
    path.write_text(table)
    arm = ftw.from_dh(path, lock=PA10_LOCKS)
    same_arm(arm, ftw.preset("pa10"))


def test_a_flipped_dh_joint_turns_the_other_way():
    toolbox = rtb()
    links = [toolbox.RevoluteDH(a=0.4), toolbox.RevoluteDH(a=0.3, flip=True), toolbox.RevoluteDH(a=0.2)]
    robot = toolbox.DHRobot(links, name="flip")
    arm, reduction = ftw.from_dh(robot, nominal=[0, 30, 0], details=True)
    assert reduction.signs == (1, -1, 1)
    assert np.degrees(arm.nominal).tolist() == pytest.approx([0.0, -30.0, 0.0])


def test_prismatic_d_is_refused_not_dropped(tmp_path):
    rtb()
    path = tmp_path / "p.toml"
    path.write_text('[[joints]]\na = 1\n[[joints]]\na = 1\n[[joints]]\ntype = "prismatic"\nd = 5\n')
    with pytest.raises(FtwInputError, match=r"^dh: p\.toml: joint 3: d is the variable of a prismatic joint"):
        ftw.from_dh(path)
    with pytest.raises(FtwInputError, match=r"^lock: expected a mapping"):
        ftw.from_dh(PA10_DH, lock=5)


def test_toolbox_models_by_name():
    rtb()
    arm = ftw.from_dh("Planar3")
    assert arm.links.tolist() == [1.0, 1.0, 1.0] and np.isinf(arm.lower).all()


# ---- bad input: one line, exit 2, naming the joint or link ----------------------------------------


def _bad_urdfs(tmp_path) -> dict[str, Path]:
    text = PLANAR4R_URDF.read_text()
    files = {
        "garbage": "this is not xml <robot",
        "empty": "",
        "prismatic": text.replace('<joint name="j3" type="revolute">', '<joint name="j3" type="prismatic">'),
        "tilted": text.replace('<axis xyz="0 0 -1"/>', '<axis xyz="0 0.2 -1"/>'),
        "no_limit": re.sub(r'(<joint name="j2" type="revolute">(?:.|\n)*?)<limit [^>]*/>', r"\1", text),
        # cut inside the tool's origin: a forgiving parser would read a shorter last link
        "truncated": text[: text.index('<origin xyz="0.35 0 0.05"') + 20],
        "duplicate": text.replace('<joint name="j3"', '<joint name="j2"'),
        "nan_axis": text.replace('<axis xyz="0 0 -1"/>', '<axis xyz="0 nan -1"/>'),
        # Hostile run (2026-12-22): these were refused in yourdfpy's words ("list index out of
        # range", "('name')", "operands could not be broadcast ..."), a loop as "0 joints left
        # free", and two roots were accepted with one of them picked silently.
        "not_robot": '<?xml version="1.0"?><html><body/></html>',
        "bad_type": text.replace('<joint name="j3" type="revolute">', '<joint name="j3" type="banana">'),
        "undefined": text.replace('<link name="link3"/>', ""),
        "short_axis": text.replace('<axis xyz="0 0 -1"/>', '<axis xyz="0 0"/>'),
        "loop": text.replace(
            "</robot>",
            '<joint name="back" type="fixed"><parent link="tip"/><child link="world"/></joint></robot>',
        ),
        "two_roots": text.replace(
            '<link name="world"/>',
            '<link name="world"/><link name="other"/><link name="more"/><joint name="j9" type="fixed">'
            '<parent link="other"/><child link="more"/></joint>',
        ),
        # a link joined to nothing is no tree of its own: the root is the other one
        "dummy_link": text.replace('<link name="world"/>', '<link name="dummy"/><link name="world"/>'),
        "dup_link": text.replace('<link name="world"/>', '<link name="world"/><link name="world"/>'),
        "namespaced": text.replace("<robot name=", '<robot xmlns="http://www.ros.org" name='),
        "self_joint": text.replace(
            '<parent link="link2"/>\n    <child link="link3"/>',
            '<parent link="link3"/>\n    <child link="link3"/>',
        ),
        "limit_text": text.replace('lower="-2.6179938779914944"', 'lower="abc"', 1),
        "underscore": text.replace('xyz="0.35 0 0.02"', 'xyz="0.3_5 0 0.02"'),
        "two_parents": text.replace(
            "</robot>",
            '<joint name="x" type="fixed"><parent link="world"/><child link="link2"/></joint></robot>',
        ),
    }
    out = {}
    for name, content in files.items():
        out[name] = tmp_path / f"{name}.urdf"
        out[name].write_text(content)
    return out


@pytest.mark.parametrize(
    ("case", "extra", "pattern"),
    [
        ("garbage", [], r"--urdf: .*garbage\.urdf: not well-formed XML"),
        ("empty", [], r"--urdf: .*empty\.urdf: the file is empty"),
        ("missing", [], r"--urdf: .*missing\.urdf: cannot read it"),
        ("prismatic", [], r"--lock: joint j3 is prismatic"),
        ("tilted", [], r"--lock: joint j3 turns about an axis 11\.3\d* deg from joint j1's"),
        ("no_limit", [], r"--urdf: joint j2 of no_limit\.urdf is revolute without <limit"),
        ("truncated", [], r"--urdf: .*truncated\.urdf: not well-formed XML"),
        ("duplicate", [], r"--urdf: .*duplicate\.urdf: joint names must be unique; j2 repeats"),
        ("nan_axis", [], r"--urdf: joint j3 of .*nan_axis\.urdf has a non-finite origin or axis"),
        (
            "not_robot",
            [],
            r"--urdf: .*not_robot\.urdf: not a URDF file \(its top element is <html>, not <robot>\)$",
        ),
        ("bad_type", [], r"--urdf: .*bad_type\.urdf: joint j3 has type 'banana'; URDF joints are revolute, "),
        ("undefined", [], r"--urdf: .*undefined\.urdf: joint j3's child link 'link3' is not defined$"),
        ("short_axis", [], r"--urdf: .*short_axis\.urdf: joint j3's <axis xyz='0 0'> is not three numbers$"),
        ("loop", [], r"--urdf: .*loop\.urdf: every link is the child of a joint, so the joints form a loop"),
        (
            "two_roots",
            [],
            r"--base: .*two_roots\.urdf has 2 root links \(other, world\): not one tree; choose",
        ),
        ("two_roots", ["--base", "world"], None),  # named: the chain from it is read
        ("dummy_link", [], None),
        (
            "two_parents",
            [],
            r"--urdf: .*two_parents\.urdf: link link2 is the child of two joints \(a loop\)$",
        ),
        (
            "namespaced",
            [],
            r"--urdf: .*namespaced\.urdf: its elements are in the XML namespace 'http://www\.ros\.org'",
        ),
        ("self_joint", [], r"--urdf: .*self_joint\.urdf: joint j3 joins link 'link3' to itself$"),
        ("limit_text", [], r"--urdf: .*limit_text\.urdf: joint j1's <limit lower='abc'> is not a number$"),
        (
            "underscore",
            [],
            r"--urdf: .*underscore\.urdf: joint j2's <origin xyz='0\.3_5 0 0\.02'> is not three",
        ),
        ("dup_link", [], r"--urdf: .*dup_link\.urdf: link names must be unique; world repeats$"),
        (
            "good",
            ["--lock"],
            r"--lock: expected NAME=DEG \(a joint name and an angle\), got '--dtheta'",
        ),
        (
            "good",
            ["--tool", "1e6", "0", "0"],
            r"--tool: the planar arm of planar4r\.urdf reaches 1000001 m; ftw measures arms of at most",
        ),
        ("good", ["--lock", "j1=nan"], r"--lock: joint j1: NaN is not a number"),
        ("good", ["--lock", "j1=0,j2=0"], r"--lock: expected one NAME=DEG per lock, separated by spaces"),
        ("good", ["--lock", "j1=1_0"], r"--lock: expected NAME=DEG with a number"),
        ("good", ["--tip", "hand"], r"--tip: planar4r\.urdf has no link 'hand'"),
        ("good", ["--base", "floor"], r"--base: planar4r\.urdf has no link 'floor'"),
        ("good", ["--lock", "elbow=0"], r"--lock: 'elbow' is not a movable joint between base and tip"),
        ("good", ["--lock", "j2"], r"--lock: expected NAME=DEG"),
        ("good", ["--lock", "j2=abc"], r"--lock: expected NAME=DEG with a number"),
        ("good", ["--lock", "j2=500"], r"--lock: joint j2: 500 deg is outside its limits \[-180, 120\] deg"),
        (
            "good",
            ["--lock", "j1=0", "j2=0", "j3=0"],
            r"--lock: 1 of the 4 movable joints of planar4r\.urdf's chain is left free \(j4\); "
            r".*: lock fewer of them$",
        ),
        ("good", ["--nominal", "0", "0"], r"--nominal: give 4 angles in degrees, one per free joint"),
        ("good", ["--nominal", "0", "0", "0", "200"], r"--nominal: joint j4: 200 deg is outside its limits"),
        (
            "good",
            ["--tip", "link1"],
            r"--lock: 1 of the 1 movable joint of .* is left free .*: choose a chain with more joints",
        ),
        ("good", ["--robot", "pa10"], r"--urdf: give one robot, not --robot and --urdf"),
        ("good", ["--planar-tolerance", "-1"], r"--planar-tolerance: every value must be >= 0"),
    ],
)
def test_bad_urdf_input(capsys, tmp_path, case, extra, pattern):
    paths = _bad_urdfs(tmp_path)
    path = {"good": PLANAR4R_URDF, "missing": tmp_path / "missing.urdf"}.get(case) or paths[case]
    nominal = [] if "--nominal" in extra else ["--nominal", *map(str, PLANAR4R_NOMINAL)]
    result = run_inprocess(
        capsys, *["area", "--urdf", str(path), *nominal, *extra, "--dtheta", "5", "5", "5", "5"]
    )
    if pattern is None:
        assert result.code == 0, result.err
    else:
        assert_bad_input(result, pattern)


def test_model_options_need_a_model(capsys):
    for extra in (
        ["--lock", "S1=0"],
        ["--tip", "tool"],
        ["--nominal", "0", "90", "90"],
        ["--tool", "0", "0", "1"],
    ):
        result = run_inprocess(capsys, *["area", "--robot", "pa10", *extra, "--dtheta", "5", "5", "5"])
        assert_bad_input(result, r"--(lock|tip|nominal|tool): applies to an arm read with --urdf or --dh")
    rtb()
    result = run_inprocess(
        capsys, *["area", "--dh", str(PA10_DH), "--tip", "tool", "--dtheta", "5", "5", "5"]
    )
    assert_bad_input(result, r"--tip: applies to --urdf")


@pytest.mark.parametrize(
    ("table", "pattern"),
    [
        ("joints = 3", r"--dh: bad\.toml: expected \[\[joints\]\] tables"),
        (
            'convention = "craig"\n[[joints]]\na = 1',
            r"--dh: bad\.toml: convention must be 'standard' or 'modified'",
        ),
        ("[[joints]]\na = 1\nlength = 2", r"--dh: bad\.toml: joint 1: unknown key\(s\) length"),
        ("[[joints]]\na = 1\nqlim = [10, -10]", r"--dh: bad\.toml: joint 1: qlim must be \[lower, upper\]"),
        ("[[joints]]\na = 'x'", r"--dh: bad\.toml: joint 1: a: expected numbers"),
        ("[[joints]]\na = 1\n[[joints]]\na = 1", r"a 2-joint arm has no redundancy"),
        ("[[joints]]\na =", r"--dh: \S*bad\.toml: not a valid TOML DH table"),
    ],
)
def test_bad_dh_tables(capsys, tmp_path, table, pattern):
    rtb()
    path = tmp_path / "bad.toml"
    path.write_text(table)
    result = run_inprocess(capsys, *["area", "--dh", str(path), "--dtheta", "5", "5"])
    assert_bad_input(result, pattern)


def test_prismatic_dh_joint_must_be_locked(capsys, tmp_path):
    rtb()
    path = tmp_path / "rrp.toml"
    path.write_text('[[joints]]\na = 1\n[[joints]]\na = 1\n[[joints]]\ntype = "prismatic"\nqlim = [0, 0.5]\n')
    assert_bad_input(
        run_inprocess(capsys, *["area", "--dh", str(path), "--dtheta", "5", "5"]),
        r"--lock: joint q3 is prismatic",
    )
    arm = ftw.from_dh(path, lock={"q3": 0.2})
    assert arm.links.tolist() == [1.0, 1.0]


def test_a_table_given_as_text_or_a_name_too_long_for_a_path(capsys):
    rtb()
    for value in ("x" * 300, PA10_DH.read_text()):
        assert_bad_input(
            run_inprocess(capsys, *["area", "--dh", value, "--dtheta", "5", "5", "5"]),
            r"--dh: expected a DH table \(path\) or a Robotics Toolbox model name",
        )


def test_a_warning_before_an_error_leaves_one_line(capsys, tmp_path):
    # links in millimetres warn; the bad --dtheta that follows must still be the only line
    path = tmp_path / "mm.urdf"
    path.write_text(PLANAR4R_URDF.read_text().replace('xyz="0.35 0 0', 'xyz="350 0 0'))
    run = run_inprocess(
        capsys, "area", "--urdf", path, "--nominal", *map(str, PLANAR4R_NOMINAL), "--dtheta", "5"
    )
    assert_bad_input(run, r"--dtheta: give 4 half-widths")
    run = run_inprocess(
        capsys,
        "area",
        "--urdf",
        path,
        "--nominal",
        *map(str, PLANAR4R_NOMINAL),
        "--dtheta",
        "5",
        "5",
        "5",
        "5",
        "--resolution",
        "20",
    )
    assert run.code == 0 and "ftw: warning: links: the arm reaches" in run.err


def test_unknown_toolbox_model(capsys):
    rtb()
    assert_bad_input(
        run_inprocess(capsys, *["area", "--dh", "Robby", "--dtheta", "5", "5", "5"]),
        r"--dh: no file 'Robby' and no Robotics Toolbox DH model of that name \(models: .*UR5",
    )


def test_python_api_raises_the_same_words():
    with pytest.raises(FtwInputError, match=r"^lock: 'elbow' is not a movable joint"):
        ftw.from_urdf(PLANAR4R_URDF, lock={"elbow": 0})
    with pytest.raises(FtwInputError, match=r"^lock: expected a mapping"):
        ftw.from_urdf(PLANAR4R_URDF, lock=["j1"])
    with pytest.raises(FtwInputError, match=r"^tool: expected 3 numbers"):
        ftw.from_urdf(PLANAR4R_URDF, tool=[0, 1])


def test_robots_explains_how_to_bring_an_arm(capsys):
    result = run_inprocess(capsys, *["robots"])
    assert result.code == 0
    for word in ("pa10", "planar4r", "--robot-file", "--urdf", "--dh", "--lock"):
        assert word in result.out


inf = math.inf


@pytest.mark.parametrize(("module", "option"), [("yourdfpy", "--urdf"), ("roboticstoolbox", "--dh")])
def test_missing_extra_is_one_line(capsys, monkeypatch, module, option):
    monkeypatch.setitem(__import__("sys").modules, module, None)  # as if not installed
    path = PA10_URDF if option == "--urdf" else PA10_DH
    result = run_inprocess(capsys, "area", option, path, "--lock", "S1=0", "--dtheta", "5", "5", "5")
    extra = "urdf" if option == "--urdf" else "rtb"
    assert_bad_input(result, rf"{option}: .*pip install \"ftw\[{extra}\]\"")


def test_ctrl_c_during_an_import_that_swallows_exceptions_is_kept(tmp_path, monkeypatch):
    """trimesh's import (under yourdfpy) catches BaseException: a Ctrl-C then must not be lost."""
    import os
    import signal
    import sys
    import threading

    from ftw._compat import import_uninterrupted

    (tmp_path / "swallower.py").write_text(
        "import time\nend = time.time() + 0.4\nwhile time.time() < end:\n"
        "    try:\n        time.sleep(0.01)\n    except BaseException:\n        pass\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))

    class Stop(BaseException):
        pass

    def stop(signum, frame):
        raise Stop

    previous = signal.signal(signal.SIGINT, stop)
    try:
        threading.Timer(0.1, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        with pytest.raises(Stop):
            import_uninterrupted("swallower")
        assert "swallower" in sys.modules  # the import finished first
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_zero_pose_outside_the_limits_asks_for_nominal_without_blaming_it(tmp_path):
    # Hostile run: "--nominal: joint j2: 0 deg is outside its limits" when no --nominal was given.
    text = PLANAR4R_URDF.read_text().replace(
        'lower="-3.141592653589793" upper="2.0943951023931953"', 'lower="0.5" upper="2.0"'
    )
    path = tmp_path / "offset.urdf"
    path.write_text(text)
    with pytest.raises(
        ftw.FtwInputError, match=r"^nominal: joint j2: the default θ\* of 0 deg \(the model's"
    ):
        ftw.from_urdf(path)
    assert ftw.from_urdf(path, nominal=[0, 60, 0, 0]).n == 4
