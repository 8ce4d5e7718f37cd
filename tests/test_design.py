import json

import numpy as np
import pytest

from common import PA10, run_cli
from ftw.design import design_for_task, disc_points, polygon_points, read_points
from ftw.membership import in_wf
from ftw.report import reproduce
from ftw.robot import symmetric_limits
from ftw.sweep import Lattice

SMALL = Lattice((10.0, 20.0, 25.0), (20.0, 30.0, 45.0), (20.0, 30.0, 45.0))


def test_recommendation_covers_every_task_point():
    task = disc_points([0.1, 0.55], 0.05)
    result = design_for_task(PA10, task, lattice=SMALL, resolution=80)
    best = result.recommended
    assert best is not None and result.verified
    assert in_wf(PA10, task, symmetric_limits(PA10, best.dtheta)).all()  # independent per-point check
    assert best.score == max(d.score for d in result.pareto)
    assert best.score == pytest.approx(min(best.A0_over_A0max, best.AF_over_A0))
    weighted = design_for_task(PA10, task, lattice=SMALL, resolution=80, weight=1.0)
    assert weighted.recommended.A0_over_A0max == max(d.A0_over_A0max for d in weighted.pareto)


def test_task_no_design_covers_is_reported():
    result = design_for_task(PA10, [[1.39, 0.0]], lattice=SMALL, resolution=40)
    assert result.recommended is None and result.covering == 0
    assert result.to_dict()["recommended"] is None


def test_task_regions_and_files(tmp_path):
    square = polygon_points([[0, 0.5], [0.05, 0.5], [0.05, 0.55], [0, 0.55]], spacing=0.01)
    assert len(square) > 20 and (square[:, 0] >= 0).all()
    path = tmp_path / "t.csv"
    path.write_text("x,y\n0.0,0.5\n0.1,0.55\n")
    assert read_points(path).tolist() == [[0.0, 0.5], [0.1, 0.55]]
    path.write_text("x,y\n0.0,zero\n")
    from ftw import FtwInputError

    with pytest.raises(FtwInputError, match="two numbers"):
        read_points(path)


def run(capsys, *argv):
    return run_cli(capsys, *argv)


def test_design_check_manifold_commands(capsys, tmp_path):
    code, out, _ = run(
        capsys,
        "design",
        "--disc",
        "0.1",
        "0.55",
        "0.05",
        "--from",
        "10",
        "20",
        "20",
        "--to",
        "25",
        "45",
        "45",
        "--step",
        "5",
        "--resolution",
        "60",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and data["recommended"]["lower"] and data["recommended"]["dtheta"]
    task = tmp_path / "t.csv"
    task.write_text("0.0,0.5\n0.6,0.3\n")
    code, out, _ = run(capsys, "check", "--dtheta", "24.4", "45.1", "40.9", "--points", str(task), "--json")
    data = json.loads(out)
    rows = data["points"]
    assert code == 0 and data["failures"] == [1, 2, 3] and rows[0]["WF"] and not rows[1]["WF"]
    code, out, _ = run(
        capsys,
        "manifold",
        "--point",
        "0.6",
        "0.3",
        "--dtheta",
        "24.4",
        "45.1",
        "40.9",
        "--json",
        "--plot",
        str(tmp_path / "m.png"),
    )
    data = json.loads(out)
    assert code == 0 and data["components"] == 1 and not data["membership"]["W1"]["member"]
    assert data["membership"]["W1"]["uncovered"] and (tmp_path / "m.png").exists()
    code, _, err = run(capsys, "design")
    assert code == 2 and "--task" in err


def test_reproduce_writes_every_figure_and_table(tmp_path):
    paths = reproduce(tmp_path, resolution=60, samples=5, front_points=0)
    names = {p.name for p in paths}
    for k, stem in enumerate(
        ["fig1_arm", "fig2_tradeoff", "fig3_tradeoff_normalised", "fig4_pareto_segment", "fig5_w0", "fig6_wf"]
    ):
        assert f"{stem}.png" in names and f"{stem}.svg" in names, k
    for stem in ("table1", "table2", "table3"):
        assert f"{stem}.md" in names and f"{stem}.csv" in names
    page = (tmp_path / "report.html").read_text()
    assert page.count("data:image/png;base64") == 6 and "<title>Δθ = [" in page
    assert "0.9932" in (tmp_path / "table1.md").read_text()
    again = reproduce(tmp_path, resolution=60, samples=5, front_points=0)  # reuses the cached sweep
    assert "sweep.csv" not in {p.name for p in again}
    import csv

    rows = list(csv.reader((tmp_path / "table1.csv").read_text(encoding="utf-8").splitlines()))
    assert rows[0][:3] == ["point", "Δθ (deg)", "A0"] and [r[2] for r in rows[1:]] == [
        "0.9408",
        "0.9932",
        "1.3030",
    ]


def test_design_among_listed_asymmetric_limits():
    task = disc_points([0.1, 0.55], 0.05)
    limits = np.array(
        [
            [[-0.06, 19.18], [-76.1, 101.94], [-96.01, 87.0]],
            [[-25.0, 25.0], [45.0, 135.0], [45.0, 135.0]],
            [[-30.0, 20.0], [50.0, 140.0], [40.0, 125.0]],
        ]
    )
    result = design_for_task(PA10, task, limits=limits, resolution=60)
    assert result.covering >= 1 and result.verified
    for design in result.pareto:
        assert in_wf(PA10, task, np.radians(np.stack([design.lower, design.upper], axis=1))).all()


def test_design_of_a_4r_arm_among_listed_limits_and_by_default():
    # Listed limits for an arm of four joints (they were refused as not 3 x 2), and the default
    # lattice of such an arm (it was the paper's three-joint lattice).
    import ftw

    arm = ftw.preset("planar4r")
    task = disc_points([0.8, 0.6], 0.05)
    lattice = Lattice((10.0, 20.0), (20.0,), (20.0,), (20.0,))
    by_lattice = design_for_task(arm, task, lattice=lattice, resolution=40)
    limits = [
        np.degrees(np.stack([arm.nominal - h, arm.nominal + h], axis=1)) for h in np.radians(lattice.designs)
    ]
    listed = design_for_task(arm, task, limits=np.array(limits), resolution=40)
    assert listed.covering == by_lattice.covering == 1  # Δθ1 = 10° leaves part of the disc out
    assert listed.recommended.lower == pytest.approx(by_lattice.recommended.lower)
    assert in_wf(
        arm, task, ftw.Limits.from_degrees(arm, listed.recommended.lower, listed.recommended.upper)
    ).all()
    default = design_for_task(arm, task, resolution=30, workers=1)  # the arm's own 9^4 lattice
    assert default.designs == len(Lattice.for_arm(arm).designs) == 9**4
    assert default.recommended is not None and default.verified
