import json

import pytest

import ftw
from common import run_cli


def run(capsys, *argv):
    return run_cli(capsys, *argv)


def test_area_json_has_the_documented_keys(capsys):
    code, out, _ = run(
        capsys,
        "area",
        "--robot",
        "pa10",
        "--dtheta",
        "24.4",
        "45.1",
        "40.9",
        "--method",
        "grid",
        "--resolution",
        "120",
        "--json",
    )
    assert code == 0
    data = json.loads(out)
    for key in (
        "A0",
        "AF",
        "A0max",
        "A1",
        "A2",
        "A3",
        "A0_over_A0max",
        "AF_over_A0",
        "robot",
        "limits",
        "method",
        "resolution",
    ):
        assert key in data
    assert data["limits"]["dtheta"] == pytest.approx([24.4, 45.1, 40.9])
    assert data["AF"] <= data["A0"] <= data["A0max"]


def test_area_table_and_failure_set(capsys):
    code, out, _ = run(
        capsys, "area", "--dtheta", "24.4", "45.1", "40.9", "--resolution", "80", "--fail", "2", "3"
    )
    assert code == 0 and "A0/A0max" in out


def test_asymmetric_limits_on_the_command_line(capsys):
    code, out, _ = run(
        capsys,
        "area",
        "--lower",
        "-10",
        "60",
        "50",
        "--upper",
        "30",
        "120",
        "130",
        "--resolution",
        "60",
        "--json",
    )
    assert code == 0 and json.loads(out)["limits"]["dtheta"] is None


@pytest.mark.parametrize(
    "argv, names",
    [
        (["area", "--robot", "nope", "--dtheta", "1", "1", "1"], "--robot"),
        (["area", "--dtheta", "100", "50", "60"], "--dtheta"),
        (["area", "--dtheta", "x", "50", "60"], "--dtheta"),
        (["area", "--dtheta", "5", "5", "5", "--resolution", "100000000"], "--resolution"),
        (["area", "--dtheta", "5", "5", "5", "--resolution", "1"], "--resolution"),
        (["area", "--dtheta", "5", "5", "5", "--fail", "7"], "--fail"),
        (["area", "--dtheta", "5", "5", "5", "--method", "magic"], "--method"),
        (["area", "--robot-file", "/nonexistent.toml", "--dtheta", "5", "5", "5"], "nonexistent"),
        (["pareto", "/nonexistent.csv"], "nonexistent"),
        (["sweep", "--to", "95", "50", "60", "--resolution", "20"], "--to"),
    ],
)
def test_user_errors_are_one_line_with_status_2(capsys, argv, names, tmp_path):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert names in err


def test_broken_robot_file_and_bad_sweep_file(capsys, tmp_path):
    robot = tmp_path / "arm.toml"
    robot.write_text("links = [0.45, 0.5]\n")
    code, _, err = run(capsys, "area", "--robot-file", str(robot), "--dtheta", "5", "5", "5")
    assert code == 2 and "missing key" in err
    sweep_file = tmp_path / "s.csv"
    sweep_file.write_text("a,b\n1,2\n")
    code, _, err = run(capsys, "pareto", str(sweep_file))
    assert code == 2 and "not an ftw sweep file" in err


def test_sweep_pareto_and_figures(capsys, tmp_path):
    out = tmp_path / "s.csv"
    code, text, _ = run(
        capsys,
        "sweep",
        "--from",
        "10",
        "20",
        "20",
        "--to",
        "30",
        "40",
        "40",
        "--step",
        "10",
        "--resolution",
        "40",
        "--workers",
        "1",
        "--out",
        str(out),
    )
    assert code == 0 and out.exists() and "27 designs" in text
    code, text, _ = run(capsys, "pareto", str(out), "--json")
    rows = json.loads(text)
    assert code == 0 and rows and all(row["pareto"] for row in rows)
    code, text, _ = run(capsys, "figures", str(out), "--out", str(tmp_path / "fig"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "fig").iterdir() if not p.name.startswith(".")) == [
        "fig2_tradeoff.png",
        "fig2_tradeoff.svg",
        "fig3_tradeoff_normalised.png",
        "fig3_tradeoff_normalised.svg",
    ]


def test_exact_area_and_boundary_json(capsys):
    code, out, _ = run(capsys, "area", "--dtheta", "24.4", "45.1", "40.9", "--method", "exact", "--json")
    data = json.loads(out)
    assert code == 0 and round(data["A0"], 4) == 0.9932 and round(data["AF"], 4) == 0.2223
    assert set(data["boundary"]) == {"W0", "W1", "W2", "W3", "WF"}
    code, out, _ = run(capsys, "boundary", "--robot", "pa10", "--dtheta", "24.4", "45.1", "40.9", "--json")
    data = json.loads(out)
    assert code == 0
    for region in ("W0", "W1", "W2", "W3", "WF"):
        for arc in data[region]:
            assert {"joint", "from", "to", "fixed", "condition", "area"} <= set(arc)
            assert arc["joint"] in (1, 2, 3) and len(arc["fixed"]) == 2
    assert len(data["W0"]) == 8  # Table II has eight curves a-h
    assert sum(a["area"] for a in data["WF"]) == pytest.approx(data["areas"]["WF"])
    code, out, _ = run(capsys, "boundary", "--dtheta", "24.4", "45.1", "40.9")
    assert code == 0 and "Table II" in out and "Table III" in out


def test_unresolved_design_says_so_with_status_3(capsys, monkeypatch):
    from common import leave_unresolved
    from ftw.boundary import BoundaryError

    leave_unresolved(monkeypatch, 3)
    code, out, err = run(capsys, "area", "--dtheta", "30", "30", "30", "--method", "exact")
    # what resolves is printed, what does not is named: no number for A3 or AF
    assert code == 3 and "Traceback" not in err
    assert "exact areas unresolved for W3, WF: W3: the boundary does not close" in err
    rows = dict(line.split(None, 1) for line in out.splitlines() if line[:1] == "A")
    assert rows["A3"].strip() == rows["AF"].strip() == rows["AF/A0"].strip() == "unresolved"
    arm = ftw.preset("pa10")
    limits = ftw.symmetric_limits(arm, [30] * 3)
    assert rows["A0"].strip() == f"{ftw.region_boundary(arm, limits, 'W0').area:.6f}"
    code, out, err = run(capsys, "area", "--dtheta", "30", "30", "30", "--method", "exact", "--json")
    assert (
        code == 3
        and json.loads(out)["A3"] is None
        and json.loads(out)["unresolved"]["WF"].startswith("WF needs W3")
    )
    assert err.count("\n") == 1
    with pytest.raises(BoundaryError):
        ftw.exact_areas(arm, limits)


@pytest.mark.parametrize("term", ["xterm", "dumb"])
def test_a_slow_exact_area_shows_its_progress_on_a_terminal(tmp_path, term):
    # A 5R arm's exact areas take a minute, tolerating 2 hours: stderr on a terminal gets a bar
    # that moves region by region (W0, W1-W4, WF here), and stdout the table alone.
    import os
    import subprocess

    from hostile_helpers import FTW

    leader, follower = os.openpty()
    command = [*FTW, "area", "--robot", "planar4r", "--dtheta", *["20"] * 4]
    env = {**os.environ, "TERM": term}
    done = subprocess.run(
        [*command, "--method", "exact"],
        stdout=subprocess.PIPE,
        stderr=follower,
        cwd=tmp_path,
        timeout=120,
        env=env,
    )
    os.close(follower)
    shown = b""
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # the terminal's other side is closed: all read
            break
        if not chunk:
            break
        shown += chunk
    os.close(leader)
    assert done.returncode == 0
    if term == "dumb":  # a terminal that cannot move its cursor gets no bar (and no cursor escapes)
        assert shown == b""
    else:
        assert b"exact" in shown and b"100%" in shown and b"16%" in shown
    assert done.stdout.decode().startswith("robot planar4r, method exact")
