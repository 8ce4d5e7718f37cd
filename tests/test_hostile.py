"""Hostile users: bad numbers, bad paths, misleading messages, and fuzzed command lines.

Every bad invocation must end in exit status 2 with one ``ftw: error:`` line naming the option the
user typed (see :func:`hostile_helpers.assert_user_error`); the Python API raises
:class:`ftw.FtwInputError` naming the argument.
"""

import json
import math
import os
import pickle
import re
import shutil
import subprocess
import sys
import types

import click
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import ftw
from hostile_helpers import (
    FTW,
    NON_FINITE,
    SMALL_SWEEP,
    WARNING_PREFIX,
    assert_no_traceback,
    assert_user_error,
    err_lines,
    ftw_env,
    make_sweep_file,
    robot_toml,
    run_ftw,
    run_inprocess,
)

try:
    import pymoo  # noqa: F401

    HAVE_PYMOO = True
except ImportError:
    HAVE_PYMOO = False

needs_pymoo = pytest.mark.skipif(not HAVE_PYMOO, reason="ftw optimize needs pymoo")

P2 = ["--dtheta", "24.4", "45.1", "40.9"]
LIMITS_CSV = "lower1,lower2,lower3,upper1,upper2,upper3\n-10,60,50,30,120,130\n"
BIG_LINK = robot_toml(links="[1e300, 0.5, 0.45]")
MM_ARM = robot_toml(name='"pa10 in mm"', links="[450, 500, 450]")


@pytest.fixture(scope="session")
def session_sweep(tmp_path_factory):
    return make_sweep_file(tmp_path_factory.mktemp("sweep"))


@pytest.fixture
def workdir(tmp_path, monkeypatch, session_sweep):
    """A scratch folder as cwd, holding a regular file ``afile``, a sweep, a robot file, points."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("a user's file\n")
    shutil.copy(session_sweep, tmp_path / "sweep.csv")
    shutil.copy(session_sweep.with_suffix(".json"), tmp_path / "sweep.json")
    (tmp_path / "pa10.toml").write_text(robot_toml())
    (tmp_path / "points.csv").write_text("0.0,0.5\n0.3,0.6\n")
    (tmp_path / "limits.csv").write_text(LIMITS_CSV)
    return tmp_path


def cli(capsys, *argv):
    return run_inprocess(capsys, *argv)


def row(argv, names, *, files=None, not_names=(), needs=None, id=None):
    marks = [needs] if needs is not None else []
    return pytest.param(argv, names, files or {}, not_names, marks=marks, id=id)


def toml_row(id, name, **values):
    """``ftw area --robot-file`` with PA-10's file, some keys replaced (raw TOML): must name ``name``."""
    argv = ["area", "--robot-file", "arm.toml", *P2, "--resolution", "20"]
    return row(argv, [name], files={"arm.toml": robot_toml(**values)}, id=id)


TWO_JOINTS = 'name = "two"\nlinks = [0.5, 0.4]\nlower = [-150, -150]\nupper = [150, 150]\nnominal = [0, 30]\n'
LIMITS_4R = "lower1,lower2,lower3,lower4,upper1,upper2,upper3,upper4\n-10,20,20,20,10,40,40,40\n"

BAD_INVOCATIONS = [
    # --- wrong numbers, silently: robot files -------------------------------------------------------
    toml_row("toml-failures-fraction", "failures", failures="[1.5]"),
    toml_row("toml-failures-0", "failures", failures="[0]"),
    toml_row("toml-failures-4", "failures", failures="[4]"),
    toml_row("toml-failures-empty", "failures", failures="[]"),
    toml_row("toml-failures-bool", "failures", failures="[true]"),
    toml_row("toml-failures-string", "failures", failures='["2"]'),
    toml_row("toml-failures-mixed", "failures", failures="[2, 2.5]"),
    toml_row("toml-links-bool", "links", links="[true, 0.5, 0.45]"),
    toml_row("toml-links-string", "links", links='["0.45", 0.5, 0.45]'),
    toml_row("toml-links-two", "links", links="[0.45, 0.5]"),
    toml_row("toml-links-four", "links", links="[0.45, 0.5, 0.45, 0.3]"),
    toml_row("toml-links-zero", "links", links="[0, 0.5, 0.45]"),
    toml_row("toml-links-negative", "links", links="[-0.45, 0.5, 0.45]"),
    toml_row("toml-links-inf", "links", links="[inf, 0.5, 0.45]"),
    toml_row("toml-links-nan", "links", links="[nan, 0.5, 0.45]"),
    toml_row("toml-links-scalar", "links", links="0.45"),
    toml_row("toml-links-table", "links", links="{ l1 = 0.45 }"),
    toml_row("toml-nominal-nan", "nominal", nominal="[0, 90, nan]"),
    toml_row("toml-lower-string", "lower", lower='["a", -143, -150]'),
    toml_row("toml-upper-two", "upper", upper="[94, 143]"),
    row(
        ["area", "--robot-file", "arm.toml", *P2, "--method", "exact"],
        ["links"],
        files={"arm.toml": BIG_LINK},
        id="toml-links-1e300-exact",
    ),
    row(
        ["area", "--robot-file", "arm.toml", *P2, "--resolution", "20"],
        ["links"],
        files={"arm.toml": BIG_LINK},
        id="toml-links-1e300-grid",
    ),
    toml_row("toml-links-1e300-middle", "links", links="[0.45, 1e300, 0.45]"),
    row(
        ["boundary", "--robot-file", "arm.toml", *P2],
        ["links"],
        files={"arm.toml": BIG_LINK},
        id="boundary-links-1e300",
    ),
    row(
        ["check", "--robot-file", "arm.toml", *P2, "--points", "points.csv"],
        ["links"],
        files={"arm.toml": BIG_LINK},
        id="check-links-1e300",
    ),
    # --- wrong numbers, silently: points ----------------------------------------------------------------
    row(
        ["check", *P2, "--points", "ab.csv"],
        ["--points"],
        files={"ab.csv": "a,b\n0.0,0.5\n"},
        id="check-header-a-b",
    ),
    row(
        ["check", *P2, "--points", "xz.csv"],
        ["--points"],
        files={"xz.csv": "x,z\n0.0,0.5\n"},
        id="check-header-x-z",
    ),
    row(
        ["check", *P2, "--points", "nan.csv"],
        ["--points"],
        files={"nan.csv": "0.0,0.5\nnan,0.5\n"},
        id="check-points-nan",
    ),
    row(
        ["check", *P2, "--points", "inf.csv"],
        ["--points"],
        files={"inf.csv": "0.0,inf\n"},
        id="check-points-inf",
    ),
    row(
        ["check", *P2, "--points", "empty.csv"],
        ["--points"],
        files={"empty.csv": ""},
        id="check-points-empty",
    ),
    row(["check", *P2, "--points", "missing.csv"], ["--points"], id="check-points-missing"),
    row(["manifold", "--point", "inf", "0.3"], ["--point"], id="manifold-point-inf"),
    row(["manifold", "--point", "nan", "0.3"], ["--point"], id="manifold-point-nan"),
    row(["manifold", "--point", "0.3", "-inf"], ["--point"], id="manifold-point-minus-inf"),
    row(["manifold", "--point", "inf", "0.3", *P2], ["--point"], id="manifold-point-inf-with-limits"),
    # --- bad paths: tracebacks -------------------------------------------------------------------------
    row([*SMALL_SWEEP, "--out", "res.json"], ["--out"], id="sweep-out-json"),
    row([*SMALL_SWEEP, "--out", "/proc/x.csv"], ["--out"], id="sweep-out-proc"),
    row([*SMALL_SWEEP, "--out", "afile/x.csv"], ["--out"], id="sweep-out-under-a-file"),
    row([*SMALL_SWEEP, "--out", ""], ["--out"], id="sweep-out-empty"),
    row([*SMALL_SWEEP, "--out", "."], ["--out"], id="sweep-out-dot"),
    row(["figures", "sweep.csv", "--out", "afile"], ["--out"], id="figures-out-file"),
    row(["figures", "sweep.csv", "--out", "/proc/figs"], ["--out"], id="figures-out-proc"),
    row(["reproduce", "--out", "afile", "--resolution", "20"], ["--out"], id="reproduce-out-file"),
    row(["boundary", *P2, "--plot", "afile"], ["--plot"], id="boundary-plot-file"),
    row(["boundary", *P2, "--plot", "/proc/figs"], ["--plot"], id="boundary-plot-proc"),
    row(["segment", "--plot", "afile"], ["--plot"], id="segment-plot-file"),
    row(["manifold", "--point", "0", "0.5", "--plot", "m.jpgx"], ["--plot"], id="manifold-plot-jpgx"),
    row(["manifold", "--point", "0", "0.5", "--plot", "m.txt"], ["--plot"], id="manifold-plot-txt"),
    row(
        ["manifold", "--point", "0", "0.5", "--plot", "afile/m.png"],
        ["--plot"],
        id="manifold-plot-under-file",
    ),
    # --- bad numbers: tracebacks ---------------------------------------------------------------------
    row(["design", "--disc", "0.1", "0.55", "inf"], ["--disc"], id="design-disc-inf"),
    row(["design", "--disc", "0.1", "0.55", "nan"], ["--disc"], id="design-disc-nan"),
    row(["design", "--disc", "0.1", "0.55", "-0.1"], ["--disc"], id="design-disc-negative"),
    row(["design", "--disc", "inf", "0.55", "0.1"], ["--disc"], id="design-disc-centre-inf"),
    row(
        ["optimize", "--seed", "-1", "--population", "4", "--generations", "1"],
        ["--seed"],
        needs=needs_pymoo,
        id="optimize-seed-negative",
    ),
    row(
        ["optimize", "--method", "grid", "--resolution", "0", "--population", "4", "--generations", "1"],
        ["--resolution"],
        needs=needs_pymoo,
        id="optimize-resolution-0",
    ),
    row(
        ["optimize", "--method", "grid", "--resolution", "-5", "--population", "4", "--generations", "1"],
        ["--resolution"],
        needs=needs_pymoo,
        id="optimize-resolution-negative",
    ),
    row(
        ["optimize", "--workers", "0", "--population", "4", "--generations", "1"],
        ["--workers"],
        needs=needs_pymoo,
        id="optimize-workers-0",
    ),
    row(
        ["optimize", "--workers", "-1", "--population", "4", "--generations", "1"],
        ["--workers"],
        needs=needs_pymoo,
        id="optimize-workers-negative",
    ),
    # --- misleading messages -----------------------------------------------------------------------------
    row(["sweep", "--step", "inf"], ["--step"], not_names=["--from"], id="sweep-step-inf"),
    row(["sweep", "--step", "nan"], ["--step"], not_names=["--from"], id="sweep-step-nan"),
    row(["sweep", "--step", "0"], ["--step"], not_names=["--from"], id="sweep-step-0"),
    row(["sweep", "--step", "10", "10"], ["--step takes 1 value", "'10'"], id="sweep-step-two-values"),
    row(["area", "--resolution", "50", "60"], ["--resolution takes 1 value"], id="area-resolution-two"),
    row(["area", *P2, "--json", "3"], ["--json takes no value", "'3'"], id="area-flag-with-a-value"),
    row(["sweep", "--step", "-5"], ["--step"], not_names=["--from"], id="sweep-step-negative"),
    row(["sweep", "--to", "90", "nan", "60"], ["--to"], not_names=["--from"], id="sweep-to-nan"),
    # a 2-joint arm has no failure-tolerant area: sweep and design say so as ftw area does
    row(
        ["sweep", "--robot-file", "two.toml", "--resolution", "20"],
        ["--robot-file", "no redundancy"],
        files={"two.toml": TWO_JOINTS},
        id="sweep-2r",
    ),
    row(
        ["design", "--robot-file", "two.toml", "--disc", "0.5", "0.3", "0.05"],
        ["--robot-file", "no redundancy"],
        files={"two.toml": TWO_JOINTS},
        id="design-2r",
    ),
    # limits for 4 joints given to a 3-joint arm: both counts named
    row(
        ["sweep", "--limits", "l4.csv"],
        ["--limits", "4 joints", "has 3"],
        files={"l4.csv": LIMITS_4R},
        id="l4-3r",
    ),
    # --from alone, with a count that is not the arm's (once a traceback from the default --to)
    row(["sweep", "--robot", "planar4r", "--from", "10", "10", "10"], ["--from", "4"], id="sweep-4r-from-3"),
    row(["sweep", "--from", "10", "10", "10", "10"], ["--from", "3"], id="sweep-3r-from-4"),
    row(
        ["sweep", "--robot", "planar4r", "--from", "10"], ["--from"], not_names=["--to"], id="sweep-4r-from-1"
    ),
    row(["sweep", "--robot", "planar4r", "--to", "20", "20"], ["--to", "4"], id="sweep-4r-to-2"),
    row(
        ["design", "--robot", "planar4r", "--from", "10", "10", "10", "--disc", "1", "0.4", "0.01"],
        ["--from"],
        id="design-4r-from-3",
    ),
    row(
        ["design", "--disc", "0", "0.5", "0.05", "--step", "inf"],
        ["--step"],
        not_names=["--from"],
        id="design-step-inf",
    ),
    row(
        ["segment", "--through", "24", "45", "40", "--through", "24", "45", "40"],
        ["--through"],
        not_names=["--dtheta"],
        id="segment-through-repeated",
    ),
    row(
        [
            "segment",
            "--through",
            "24",
            "45",
            "40",
            "--through",
            "24",
            "45",
            "40",
            "--through",
            "24",
            "45",
            "40",
        ],
        ["--through"],
        not_names=["--dtheta"],
        id="segment-through-repeated-thrice",
    ),
    row(
        [*SMALL_SWEEP, "--limits", "limits.csv", "--out", "l.csv"],
        ["--limits", "--from"],
        id="sweep-limits-and-from",
    ),
    row(
        ["sweep", "--limits", "limits.csv", "--to", "10", "10", "10", "--out", "l.csv"],
        ["--limits", "--to"],
        id="sweep-limits-and-to",
    ),
    row(
        ["sweep", "--limits", "limits.csv", "--step", "10", "--out", "l.csv"],
        ["--limits", "--step"],
        id="sweep-limits-and-step",
    ),
    row(
        ["design", "--disc", "0", "0.5", "0.05", "--limits", "limits.csv", "--from", "5", "5", "5"],
        ["--limits", "--from"],
        id="design-limits-and-from",
    ),
    row(
        ["design", "--disc", "0", "0.5", "0.05", "--limits", "limits.csv", "--to", "10", "10", "10"],
        ["--limits", "--to"],
        id="design-limits-and-to",
    ),
    row([*SMALL_SWEEP, "--workers", "0", "--out", "w.csv"], ["--workers"], id="sweep-workers-0"),
    row([*SMALL_SWEEP, "--workers", "-3", "--out", "w.csv"], ["--workers"], id="sweep-workers-negative"),
    row(["area", "--dtheta", "inf", "5", "5"], ["--dtheta"], id="area-dtheta-inf"),
    row(
        ["area", "--lower", "nan", "60", "50", "--upper", "30", "120", "130"],
        ["--lower"],
        id="area-lower-nan",
    ),
    row(["area", *P2, "--fail", "0"], ["--fail"], id="area-fail-0"),
    row(["area", *P2, "--fail", "4"], ["--fail"], id="area-fail-4"),
    row(["area", *P2, "--resolution", "0"], ["--resolution"], id="area-resolution-0"),
]


@pytest.mark.parametrize("argv, names, files, not_names", BAD_INVOCATIONS)
def test_bad_invocation_is_one_line_exit_2(capsys, workdir, argv, names, files, not_names):
    for name, text in files.items():
        (workdir / name).write_text(text)
    run = cli(capsys, *argv)
    assert_user_error(run, *names, not_names=not_names)
    assert (workdir / "afile").read_text() == "a user's file\n"


@pytest.fixture(scope="module")
def tolerance_two_sweep(tmp_path_factory):
    """A 2-design sweep of planar4r tolerating two locks (set columns A12 ... A34), CSV and twin."""
    folder = tmp_path_factory.mktemp("t2")
    arm = ftw.preset("planar4r").with_tolerance(2)
    ftw.sweep(arm, [[10, 20], [10], [10], [10]], resolution=30, workers=1, out=folder / "t2.csv")
    return folder


def _edited_sweep(folder, edit, twin):
    """The tolerance-2 sweep as CSV text, edited (header, rows) -> (header, rows), and its twin or None."""
    import csv

    with open(folder / "t2.csv", newline="") as file:
        reader = csv.reader(file)
        header, *rows = list(reader)
    header, rows = edit(header, rows)
    text = "\n".join(",".join(line) for line in [header, *rows]) + "\n"
    return text, (folder / "t2.json").read_text() if twin else None


def _swap(header, rows, a="A12", b="A13"):
    i, j = header.index(a), header.index(b)
    order = list(range(len(header)))
    order[i], order[j] = j, i
    return [header[k] for k in order], [[r[k] for k in order] for r in rows]


def _drop(header, rows, name="A13"):
    k = header.index(name)
    return header[:k] + header[k + 1 :], [r[:k] + r[k + 1 :] for r in rows]


def _set(header, rows, name="A13", value="0"):
    k = header.index(name)
    return header, [r[:k] + [value] + r[k + 1 :] for r in rows]


@pytest.mark.parametrize("twin", [True, False], ids=["with-twin", "csv-alone"])
@pytest.mark.parametrize(
    "edit, words",
    [
        (_drop, "set columns"),
        (_swap, "set columns"),
        (lambda h, r: (h[:-1] + ["A12"], [x[:-1] + [x[h.index("A12")]] for x in r]), "more than once"),
        (lambda h, r: _set(h, r, "A13", "0"), "AF <= A_S"),  # WF lies in every W_S
        (lambda h, r: _set(h, r, "A13", "1e20"), "A0max"),
    ],
    ids=["drop-a13", "swap-a12-a13", "a12-twice", "a13-below-af", "a13-above-a0max"],
)
def test_an_edited_tolerance_two_sweep_file_is_refused(
    capsys, tmp_path, tolerance_two_sweep, edit, words, twin
):
    # Each set's column is checked (against the twin's list of sets where there is one): a file
    # read with a column lost, moved or doubled would give the wrong A_S to every design.
    text, meta = _edited_sweep(tolerance_two_sweep, edit, twin)
    (tmp_path / "s.csv").write_text(text)
    if meta is not None:
        (tmp_path / "s.json").write_text(meta)
    for command in (
        ["pareto", str(tmp_path / "s.csv")],
        ["figures", str(tmp_path / "s.csv"), "--out", str(tmp_path)],
    ):
        line = assert_user_error(run_inprocess(capsys, *command), "s.csv")
        assert words in line
    with pytest.raises(ftw.FtwInputError, match=re.escape(words)):
        ftw.read_sweep(tmp_path / "s.csv")


@pytest.mark.parametrize(
    "data, words",
    [
        (lambda d: {**d, "meta": "hand edited"}, "meta must be an object"),
        (lambda d: [d], "an object"),
        (
            lambda d: {
                **d,
                "designs": [d["designs"][0], {k: v for k, v in d["designs"][1].items() if k != "A13"}],
            },
            "no A13",
        ),
        (lambda d: {**d, "designs": [{**d["designs"][0], "A13": True}, d["designs"][1]]}, "got true"),
    ],
    ids=["meta-a-string", "a-list", "a13-missing-from-a-later-design", "an-area-true"],
)
def test_an_edited_json_sweep_is_refused(capsys, tmp_path, tolerance_two_sweep, data, words):
    (tmp_path / "s.json").write_text(
        json.dumps(data(json.loads((tolerance_two_sweep / "t2.json").read_text())))
    )
    for command in (
        ["pareto", str(tmp_path / "s.json")],
        ["figures", str(tmp_path / "s.json"), "--out", str(tmp_path)],
    ):
        line = assert_user_error(run_inprocess(capsys, *command), "s.json")
        assert words in line


def test_pareto_of_a_sweep_with_no_resolved_design_says_so(capsys, tmp_path, tolerance_two_sweep):
    # an exact sweep whose every design is unresolved: AF is NaN everywhere, no front to list
    text, meta = _edited_sweep(tolerance_two_sweep, lambda h, r: _set(h, r, "AF", "nan"), twin=True)
    (tmp_path / "s.csv").write_text(text)
    (tmp_path / "s.json").write_text(meta)
    run = run_inprocess(capsys, "pareto", str(tmp_path / "s.csv"))
    assert run.code == 0 and len(run.out.splitlines()) == 1  # the header alone
    assert err_lines(run.err) == [err_lines(run.err)[0]] and "no Pareto front" in run.err
    assert run.err.startswith(WARNING_PREFIX)


def test_a_csv_beside_a_foreign_json_is_read_without_it(capsys, tmp_path, tolerance_two_sweep):
    # a twin that is not ftw's (a list, a robot that is a string) leaves the good CSV readable
    shutil.copy(tolerance_two_sweep / "t2.csv", tmp_path / "s.csv")
    (tmp_path / "s.json").write_text("[1, 2]")
    assert run_inprocess(capsys, "pareto", str(tmp_path / "s.csv")).code == 0
    meta = json.loads((tolerance_two_sweep / "t2.json").read_text())
    meta["meta"]["robot"] = "x"
    (tmp_path / "s.json").write_text(json.dumps(meta))
    run = run_inprocess(capsys, "figures", str(tmp_path / "s.csv"), "--out", str(tmp_path / "f"))
    assert run.code == 0, run.err


# Refused at once: a task beyond the arm's reach of 1.4 m must not start sampling or sweeping.
@pytest.mark.parametrize(
    "disc",
    [("0.1", "0.55", "100"), ("0.1", "0.55", "10"), ("5", "5", "0.1")],
    ids=["r100", "r10", "far-away"],
)
def test_task_beyond_reach_is_refused_at_once(tmp_path, disc):
    run = run_ftw("design", "--disc", *disc, timeout=20, cwd=tmp_path)
    assert run.seconds < 5, f"took {run.seconds:.1f} s"
    assert_user_error(run, "--disc")


def test_a_thousand_workers_for_eight_designs_is_quick(tmp_path):
    run = run_ftw(*SMALL_SWEEP, "--workers", "1000", "--out", "w.csv", timeout=60, cwd=tmp_path)
    assert_no_traceback(run)
    assert run.code == 0, run.err
    assert run.seconds < 10, f"took {run.seconds:.1f} s"


# --- Python API ---

ARM = ftw.preset("pa10")
LIMITS = ftw.symmetric_limits(ARM, [24.4, 45.1, 40.9])
POINTS = [[0.0, 0.5], [0.3, 0.6]]


def arm_with(**changes):
    fields = {"name": "a", "links": ARM.links, "lower": ARM.lower, "upper": ARM.upper, "nominal": ARM.nominal}
    fields.update(changes)
    return lambda: ftw.Arm(**fields)


API_ERRORS = [
    pytest.param(arm_with(failures=(1.5,)), "failures", id="Arm-failures-fraction"),
    pytest.param(arm_with(failures=(0,)), "failures", id="Arm-failures-0"),
    pytest.param(arm_with(failures=(4,)), "failures", id="Arm-failures-4"),
    pytest.param(arm_with(failures=()), "failures", id="Arm-failures-empty"),
    pytest.param(arm_with(failures=(True,)), "failures", id="Arm-failures-bool"),
    pytest.param(arm_with(links=(True, 0.5, 0.45)), "links", id="Arm-links-bool"),
    pytest.param(arm_with(links=(1e300, 0.5, 0.45)), "links", id="Arm-links-1e300"),
    pytest.param(arm_with(links=(math.nan, 0.5, 0.45)), "links", id="Arm-links-nan"),
    pytest.param(lambda: ftw.in_wi(ARM, POINTS, LIMITS, 1.7), "joint", id="in_wi-joint-fraction"),
    pytest.param(lambda: ftw.in_wi(ARM, POINTS, LIMITS, 0), "joint", id="in_wi-joint-0"),
    pytest.param(lambda: ftw.in_wi(ARM, POINTS, LIMITS, 4), "joint", id="in_wi-joint-4"),
    pytest.param(lambda: ftw.in_wi(ARM, POINTS, LIMITS, True), "joint", id="in_wi-joint-bool"),
    pytest.param(lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[0]), "failures", id="in_wf-failures-0"),
    pytest.param(lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[5]), "failures", id="in_wf-failures-5"),
    pytest.param(lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[4]), "failures", id="in_wf-failures-4"),
    pytest.param(lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[]), "failures", id="in_wf-failures-empty"),
    pytest.param(
        lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[True]), "failures", id="in_wf-failures-bool"
    ),
    pytest.param(
        lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=True), "failures", id="in_wf-failures-bare-bool"
    ),
    pytest.param(
        lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=[1.5]), "failures", id="in_wf-failures-fraction"
    ),
    pytest.param(lambda: ftw.in_wf(ARM, POINTS, LIMITS, failures=0), "failures", id="in_wf-failures-bare-0"),
    pytest.param(
        lambda: ftw.membership(ARM, POINTS, LIMITS, failures=[0]), "failures", id="membership-failures-0"
    ),
    pytest.param(lambda: ftw.in_wf(ARM, [[math.nan, 0.5]], LIMITS), "points", id="in_wf-points-nan"),
    pytest.param(lambda: ftw.in_wf(ARM, [[math.inf, 0.5]], LIMITS), "points", id="in_wf-points-inf"),
    pytest.param(lambda: ftw.in_wf(ARM, [[0, 0.5, 0]], LIMITS), "points", id="in_wf-points-three-columns"),
    pytest.param(lambda: ftw.in_wf(ARM, [[0.5]], LIMITS), "points", id="in_wf-points-one-column"),
    pytest.param(lambda: ftw.in_w0(ARM, [[0, 0.5, 0]], LIMITS), "points", id="in_w0-points-three-columns"),
    pytest.param(lambda: ftw.forward(ARM, [0, 90]), "q", id="forward-two-angles"),
    pytest.param(lambda: ftw.forward(ARM, [0, 90, 90, 0]), "q", id="forward-four-angles"),
    pytest.param(lambda: ftw.areas("pa10", LIMITS), "arm", id="areas-arm-string"),
    pytest.param(lambda: ftw.areas(None, LIMITS), "arm", id="areas-arm-none"),
    pytest.param(lambda: ftw.in_wf("pa10", POINTS, LIMITS), "arm", id="in_wf-arm-string"),
    pytest.param(lambda: ftw.Lattice((-5.0,), (5.0,), (5.0,)), "dtheta1", id="Lattice-negative-1"),
    pytest.param(lambda: ftw.Lattice((5.0,), (math.nan,), (5.0,)), "dtheta2", id="Lattice-nan-2"),
    pytest.param(lambda: ftw.Lattice((5.0,), (5.0,), (math.inf,)), "dtheta3", id="Lattice-inf-3"),
]


@pytest.mark.parametrize("call, argument", API_ERRORS)
def test_api_refuses_bad_input_naming_the_argument(call, argument):
    with pytest.raises(ftw.FtwInputError) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert info.value.argument == argument


def test_a_bare_joint_number_is_one_failure():
    bare = ftw.in_wf(ARM, POINTS + [[0.9, 0.3], [0.2, 0.9]], LIMITS, failures=2)
    listed = ftw.in_wf(ARM, POINTS + [[0.9, 0.3], [0.2, 0.9]], LIMITS, failures=[2])
    assert bare.tolist() == listed.tolist()


def test_ragged_lattice_lists_are_a_lattice():
    result = ftw.sweep(ARM, [[5, 10], [5], [5]], resolution=20, workers=1)
    assert np.asarray(result.designs).tolist() == [[5.0, 5.0, 5.0], [10.0, 5.0, 5.0]]


def _ftw_exception_classes():
    import importlib
    import pkgutil

    classes = set()
    for info in pkgutil.walk_packages(ftw.__path__, "ftw."):
        if info.name.startswith("ftw.areas"):
            continue
        try:
            module = importlib.import_module(info.name)
        except ImportError:
            continue
        for value in vars(module).values():
            if (
                isinstance(value, type)
                and issubclass(value, BaseException)
                and value.__module__.startswith("ftw")
            ):
                classes.add(value)
    return sorted(classes, key=lambda c: c.__qualname__)


def _instance(cls):
    if issubclass(cls, ftw.FtwInputError):
        return cls("points", "expected an N x 2 array")
    for args in [("the boundary of W0 cannot be resolved",), ("design", "cannot be resolved"), ()]:
        try:
            return cls(*args)
        except TypeError:
            continue
    raise AssertionError(f"cannot make a {cls.__qualname__}")


def test_every_ftw_exception_pickles():
    classes = _ftw_exception_classes()
    assert ftw.FtwInputError in classes and ftw.BoundaryError in classes
    for cls in classes:
        error = _instance(cls)
        again = pickle.loads(pickle.dumps(error))
        assert type(again) is cls
        assert str(again) == str(error)
        assert getattr(again, "argument", None) == getattr(error, "argument", None)


def test_real_errors_pickle():
    calls = [p.values[0] for p in API_ERRORS if p.id in ("Arm-failures-0", "in_wi-joint-4", "Arm-links-nan")]
    assert len(calls) == 3
    for call in calls:
        with pytest.raises(ftw.FtwInputError) as info:
            call()
        again = pickle.loads(pickle.dumps(info.value))
        assert (type(again), again.argument, str(again)) == (
            type(info.value),
            info.value.argument,
            str(info.value),
        )


# --- wrong numbers, silently: units and headers ---


def _check_rows(data):
    if isinstance(data, list):
        return data
    lists = [v for v in data.values() if isinstance(v, list) and v and isinstance(v[0], dict) and "x" in v[0]]
    assert lists, f"no rows of points in {data}"
    return lists[0]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("y,x\n0.5,0.0\n", [(0.0, 0.5)]),
        ("x,y\n0.0,0.5\n", [(0.0, 0.5)]),
        ("0.0,0.5\n0.3,0.6\n", [(0.0, 0.5), (0.3, 0.6)]),
        (" y , x \n0.5,0.0\n0.6,0.3\n", [(0.0, 0.5), (0.3, 0.6)]),
    ],
    ids=["y-x", "x-y", "headerless", "y-x-spaced"],
)
def test_check_points_honours_a_header(capsys, workdir, text, expected):
    (workdir / "p.csv").write_text(text)
    run = cli(capsys, "check", *P2, "--points", "p.csv", "--json")
    assert run.code == 0, run.err
    rows = _check_rows(json.loads(run.out))
    assert [(r["x"], r["y"]) for r in rows] == expected
    for r in rows:
        assert {"x", "y", "W0", "W1", "W2", "W3", "WF"} <= set(r)


def test_check_header_y_x_agrees_with_x_y(capsys, workdir):
    (workdir / "yx.csv").write_text("y,x\n0.5,0.0\n0.3,0.9\n")
    (workdir / "xy.csv").write_text("0.0,0.5\n0.9,0.3\n")
    a = cli(capsys, "check", *P2, "--points", "yx.csv", "--json")
    b = cli(capsys, "check", *P2, "--points", "xy.csv", "--json")
    assert a.code == b.code == 0
    assert _check_rows(json.loads(a.out)) == _check_rows(json.loads(b.out))


def _table_rows(out):
    names = {"A0", "AF", "A1", "A2", "A3", "A0max", "A0/A0max", "AF/A0"}
    return {
        line.split()[0]: line.split()[1:]
        for line in out.splitlines()
        if line.split() and line.split()[0] in names
    }


@pytest.mark.parametrize("method", ["exact", "grid"])
def test_millimetre_arm_warns_once_and_keeps_columns_apart(tmp_path, method):
    (tmp_path / "mm.toml").write_text(MM_ARM)
    extra = ["--method", "exact"] if method == "exact" else ["--resolution", "40"]
    run = run_ftw("area", "--robot-file", "mm.toml", *P2, *extra, cwd=tmp_path, timeout=120)
    assert_no_traceback(run)
    assert run.code == 0, run.err
    lines = err_lines(run.err)
    assert len(lines) == 1, run.err
    assert lines[0].startswith(WARNING_PREFIX), lines[0]
    assert re.search(r"1400(\.0+)?\s*m\b", lines[0]), f"the reach in m is not mentioned: {lines[0]!r}"
    assert "millimet" in lines[0].lower(), lines[0]
    rows = _table_rows(run.out)
    assert set(rows) == {"A0", "AF", "A1", "A2", "A3", "A0max", "A0/A0max", "AF/A0"}, run.out
    for name, cells in rows.items():
        width = 2 if method == "grid" and "/" not in name else 1
        assert len(cells) == width, f"columns run together in the {name} row: {run.out}"
        for cell in cells:
            float(cell)


def test_millimetre_arm_area_scales_by_a_million(capsys, workdir):
    (workdir / "mm.toml").write_text(MM_ARM)
    mm = cli(capsys, "area", "--robot-file", "mm.toml", *P2, "--method", "exact")
    metre = cli(capsys, "area", "--robot-file", "pa10.toml", *P2, "--method", "exact", "--json")
    assert mm.code == 0 and metre.code == 0, mm.err + metre.err
    a0_mm = float(_table_rows(mm.out)["A0"][0])
    a0_m = json.loads(metre.out)["A0"]
    assert a0_mm == pytest.approx(1e6 * a0_m, rel=1e-6)


def test_limits_csv_with_a_byte_order_mark_is_accepted(capsys, workdir):
    (workdir / "bom.csv").write_bytes(b"\xef\xbb\xbf" + LIMITS_CSV.encode())
    run = cli(
        capsys, "sweep", "--limits", "bom.csv", "--resolution", "20", "--workers", "1", "--out", "b.csv"
    )
    assert_no_traceback(run)
    assert run.code == 0, run.err


def test_points_csv_with_a_byte_order_mark_is_accepted(capsys, workdir):
    (workdir / "bom.csv").write_bytes(b"\xef\xbb\xbfy,x\n0.5,0.0\n")
    run = cli(capsys, "check", *P2, "--points", "bom.csv", "--json")
    assert run.code == 0, run.err
    assert [(r["x"], r["y"]) for r in _check_rows(json.loads(run.out))] == [(0.0, 0.5)]


# --- the failure set is shown ---


def test_area_table_shows_the_failure_set(capsys, workdir):
    run = cli(capsys, "area", *P2, "--resolution", "20", "--fail", "2")
    assert run.code == 0, run.err
    assert "F = {2}" in run.out
    run = cli(capsys, "area", *P2, "--resolution", "20", "--fail", "2", "3")
    assert "F = {2, 3}" in run.out


@pytest.mark.parametrize(
    "argv",
    [
        ["area", *P2, "--resolution", "20"],
        ["check", *P2, "--points", "points.csv"],
        ["boundary", *P2],
        ["manifold", "--point", "0", "0.5", *P2],
        [
            "design",
            "--disc",
            "0",
            "0.5",
            "0.05",
            "--from",
            "20",
            "40",
            "35",
            "--to",
            "25",
            "45",
            "40",
            "--resolution",
            "20",
        ],
    ],
    ids=["area", "check", "boundary", "manifold", "design"],
)
def test_json_carries_the_failure_set(capsys, workdir, argv):
    run = cli(capsys, *argv, "--fail", "2", "--json")
    assert run.code == 0, run.err
    data = json.loads(run.out)
    if isinstance(data, list):  # check: each row may carry it
        assert data and all(r.get("failures") == [2] for r in data)
    else:
        assert data.get("failures") == [2], sorted(data)


# --- the API in degrees ---


def test_arm_and_limits_from_degrees():
    arm = ftw.Arm.from_degrees(
        "d", [0.45, 0.5, 0.45], [-94, -143, -150], [94, 143, 150], [0, 90, 90], failures=(2, 3)
    )
    assert np.allclose(arm.lower, np.radians([-94, -143, -150]))
    assert np.allclose(arm.upper, np.radians([94, 143, 150]))
    assert np.allclose(arm.nominal, np.radians([0, 90, 90]))
    assert tuple(arm.failures) == (2, 3)
    limits = ftw.Limits.from_degrees(arm, [-10, 60, 50], [30, 120, 130])
    assert np.allclose(limits.lower, np.radians([-10, 60, 50]))
    assert np.allclose(limits.upper, np.radians([30, 120, 130]))


def _free_joint_arm():
    return ftw.Arm(
        "free",
        np.array([0.45, 0.5, 0.45]),
        np.array([-np.inf, -2.0, -2.5]),
        np.array([np.inf, 2.0, 2.5]),
        np.radians([0, 90, 90]),
        failures=(1, 3),
    )


@pytest.mark.parametrize("make", [lambda: ARM, _free_joint_arm], ids=["pa10", "free-joint"])
def test_repr_is_in_degrees_and_evaluates_back(make):
    arm = make()
    text = repr(arm)
    assert "deg" in text
    again = eval(text, {"Arm": ftw.Arm, "inf": math.inf})  # noqa: S307
    assert isinstance(again, ftw.Arm)
    assert np.allclose(again.links, arm.links)
    for field in ("lower", "upper", "nominal"):
        assert np.allclose(getattr(again, field), getattr(arm, field)), field
    assert tuple(again.failures) == tuple(arm.failures)


def test_arm_given_degrees_by_mistake_warns():
    with pytest.warns(UserWarning, match="degrees"):
        ftw.Arm(
            "oops",
            np.array([0.45, 0.5, 0.45]),
            np.array([-94.0, -143.0, -150.0]),
            np.array([94.0, 143.0, 150.0]),
            np.radians([0.0, 90.0, 90.0]),
        )


def _fresh_python(code):
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=ftw_env(), timeout=120
    )


def test_figures_reachable_after_import_ftw():
    done = _fresh_python("import ftw; ftw.figures.plot_arm(ftw.preset('pa10'))")
    assert done.returncode == 0, done.stderr


def test_import_ftw_measure_is_a_module():
    done = _fresh_python("import types, ftw.measure as m; assert isinstance(m, types.ModuleType), type(m)")
    assert done.returncode == 0, done.stderr
    import ftw.measure as m

    assert isinstance(m, types.ModuleType)


# --- help ---


def test_help_shows_each_first_sentence_unabridged():
    from ftw.cli import cli as group

    run = run_ftw("--help", timeout=60)
    assert run.code == 0, run.err
    listing = " ".join(run.out.split("Commands:", 1)[1].split())
    assert "Draw Figs. 2 and 3" in listing
    assert "Regenerate Figs. 1-6" in listing
    for name, command in group.commands.items():
        first = " ".join((command.help or "").strip().split("\n\n")[0].split())
        sentence = re.split(r"(?<!Figs)(?<!Fig)(?<!Eqs)(?<!Eq)(?<!e\.g)\.\s+(?=[A-Z])", first)[0]
        core = sentence.split(" (library:")[0].rstrip(".")
        assert core, f"{name} has no help"
        assert core in listing, f"`ftw --help` abridges {name}: wanted {core!r}"
    assert "..." not in listing


def test_every_option_has_help_text():
    from ftw.cli import cli as group

    missing = [
        f"{name} {option.opts[0]}"
        for name, command in group.commands.items()
        for option in command.params
        if isinstance(option, click.Option) and not (option.help or "").strip()
    ]
    missing += [
        f"ftw {o.opts[0]}" for o in group.params if isinstance(o, click.Option) and not (o.help or "").strip()
    ]
    assert not missing, f"options without help: {missing}"


# --- output details ---


def test_no_negative_zero_in_boundary_tables(capsys, workdir):
    run = cli(capsys, "boundary", *P2)
    assert run.code == 0, run.err
    # "-0.000" as a whole number (-0.000203 is a real value, not a negative zero)
    zeros = re.findall(r"(?<![\d.])-0(?:\.0+)?(?![\d.])", run.out)
    assert not zeros, f"negative zero printed: {zeros}"


@pytest.mark.parametrize(
    "argv, wanted",
    [
        (
            [
                "sweep",
                "--from",
                "5",
                "5",
                "5",
                "--to",
                "5",
                "5",
                "5",
                "--resolution",
                "20",
                "--out",
                "s1.csv",
            ],
            "1 design",
        ),
        (["sweep", "--limits", "limits.csv", "--resolution", "20", "--out", "s1.csv"], "1 design"),
        (["check", *P2, "--points", "one.csv"], "of 1 point"),
        (["design", "--task", "one.csv", "--limits", "limits.csv", "--resolution", "20"], "1 point"),
    ],
    ids=["sweep-lattice", "sweep-limits", "check", "design"],
)
def test_singular_nouns(capsys, workdir, argv, wanted):
    (workdir / "one.csv").write_text("0.0,0.5\n")
    run = cli(capsys, *argv)
    assert run.code == 0, run.err
    assert wanted in run.out
    assert not re.search(r"\b1 (designs|points)\b", run.out), run.out


@pytest.mark.parametrize("method", [["--method", "exact"], ["--resolution", "30"]], ids=["exact", "grid"])
def test_af_over_a0_undefined_when_a0_is_zero(capsys, workdir, method):
    box = ["--lower", "0", "90", "90", "--upper", "0", "90", "90"]
    table = cli(capsys, "area", *box, *method)
    assert table.code == 0, table.err
    rows = _table_rows(table.out)
    assert float(rows["A0"][0]) == 0
    assert rows["AF/A0"][0] == "undefined", table.out
    data = cli(capsys, "area", *box, *method, "--json")
    assert data.code == 0, data.err
    assert json.loads(data.out)["AF_over_A0"] is None


def test_pareto_into_a_closed_pipe(session_sweep):
    proc = subprocess.Popen(
        [*FTW, "pareto", str(session_sweep)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ftw_env()
    )
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert proc.wait(timeout=60) == 0, err
    assert "BrokenPipe" not in err and "Traceback" not in err, err


def test_pareto_piped_into_head(session_sweep):
    command = " ".join(map(str, FTW)) + f" pareto {session_sweep} | head -1"
    done = subprocess.run(
        ["bash", "-c", "set -o pipefail; " + command],
        capture_output=True,
        text=True,
        env=ftw_env(),
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert "BrokenPipe" not in done.stderr and "Traceback" not in done.stderr
    assert len(done.stdout.splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["robots"],
        ["area", *P2, "--resolution", "20"],
        ["boundary", *P2],
        ["pareto", "SWEEP"],
        ["--help"],
        [*SMALL_SWEEP, "--out", "full.csv"],
    ],
    ids=["robots", "area", "boundary", "pareto", "help", "sweep"],
)
def test_stdout_on_dev_full(tmp_path, session_sweep, argv):
    argv = [str(session_sweep) if a == "SWEEP" else a for a in argv]
    with open("/dev/full", "w") as full:
        run = run_ftw(*argv, stdout=full, cwd=tmp_path, timeout=120)
    assert_user_error(run)
    assert "standard output" in run.err


@pytest.mark.parametrize(
    "argv",
    [
        ["segment", "--through", "24", "45", "40", "--through", "24", "45", "40"],
        ["area", "--lower", "0", "90", "90", "--upper", "0", "90", "90", "--method", "exact"],
        ["manifold", "--point", "inf", "0.3"],
        ["boundary", *P2],
    ],
    ids=["segment-repeated", "area-zero-box", "manifold-inf", "boundary"],
)
def test_no_runtime_warning_text_on_stderr(tmp_path, argv):
    run = run_ftw(*argv, cwd=tmp_path, timeout=120)
    assert "RuntimeWarning" not in run.err, run.err
    assert "Traceback" not in run.err, run.err


# --- fuzz ---

FUZZ_COMMANDS = [
    ["area", "--method", "exact"],
    ["area", "--resolution", "20"],
    ["check"],
    ["manifold"],
    ["boundary"],
    ["robots"],
]
FUZZ_VALUES = [
    "nan", "inf", "-inf", "-1", "0", "1e300", "", "x", "--",
    "pa10.toml", "missing.toml", "points.csv", "afile", "sweep.csv",
    "0.5", "24.4", "45", "2", "3",
]  # fmt: skip
FUZZ_OPTIONS = {
    "--dtheta": 3,
    "--lower": 3,
    "--upper": 3,
    "--fail": 1,
    "--point": 2,
    "--points": 1,
    "--robot": 1,
    "--robot-file": 1,
    "--resolution": 1,
    "--method": 1,
    "--json": 0,
}


@st.composite
def fuzz_argv(draw):
    argv = list(draw(st.sampled_from(FUZZ_COMMANDS)))
    for _ in range(draw(st.integers(0, 4))):
        option = draw(st.sampled_from(sorted(FUZZ_OPTIONS)))
        argv.append(option)
        argv += [draw(st.sampled_from(FUZZ_VALUES)) for _ in range(FUZZ_OPTIONS[option])]
    return argv


def _fuzz_examples(cap):
    return min(cap, settings.default.max_examples)


@settings(max_examples=_fuzz_examples(30), suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=fuzz_argv())
@example(argv=["manifold", "--point", "inf", "0.3"])
@example(argv=["manifold", "--point", "0.5", "-inf", "--dtheta", "24.4", "45", "45", "--json"])
@example(argv=["area", "--method", "exact", "--robot-file", "sweep.csv", "--dtheta", "24.4", "45", "45"])
@example(argv=["check", "--points", "points.csv", "--lower", "0", "45", "45", "--upper", "0", "45", "45"])
def test_fuzzed_command_lines(capsys, workdir, argv):
    run = cli(capsys, *argv)
    assert run.code in (0, 2, 3), (argv, run.code, run.err)
    assert_no_traceback(run)
    assert not NON_FINITE.search(run.out), (argv, run.out)
    if run.code == 2:
        lines = err_lines(run.err)
        assert len(lines) == 1 and lines[0].startswith("ftw: error: "), (argv, run.err)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(value)


SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e300, -1e300, 1e-300, 0.45, 450.0, 90.0, -94.0, 360.0, 1e6]),
    st.integers(-(2**63), 2**63 - 1),
    st.sampled_from([0, 1, 2, 3, 4, -1]),
    st.booleans(),
    st.text(max_size=5),
)
TOML_VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, min_size=0, max_size=5),
    st.lists(st.floats(-400, 400), min_size=3, max_size=3),
    st.lists(st.sampled_from([1, 2, 3, 0, 4, 2.5, True]), min_size=0, max_size=4),
    st.dictionaries(st.sampled_from(["a", "b", "links"]), SCALARS, max_size=2),
    st.lists(st.lists(SCALARS, max_size=2), max_size=3),
)
TOML_KEYS = ["name", "links", "lower", "upper", "nominal", "failures"]


@st.composite
def robot_files(draw):
    data = {
        "name": "pa10",
        "links": [0.45, 0.5, 0.45],
        "lower": [-94, -143, -150],
        "upper": [94, 143, 150],
        "nominal": [0, 90, 90],
    }
    for key in draw(st.lists(st.sampled_from(TOML_KEYS), max_size=3, unique=True)):
        data[key] = draw(TOML_VALUES)
    for key in draw(st.lists(st.sampled_from(TOML_KEYS), max_size=1)):
        data.pop(key, None)
    if draw(st.booleans()) and draw(st.booleans()):
        data["colour"] = draw(SCALARS)
    text = "".join(f"{key} = {_toml_value(value)}\n" for key, value in data.items())
    if draw(st.integers(0, 9)) == 0:  # garbled
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["[", "=", '"', "\x00", "]]", "\n= 1"])) + text[cut:]
    return text


@settings(max_examples=_fuzz_examples(30), suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=robot_files())
@example(text=robot_toml(links="[1e300, 0.5, 0.45]"))
@example(text=robot_toml(links="[true, 0.5, 0.45]", failures="[1.5]"))
@example(text=robot_toml(lower="[-inf, -143, -150]", upper="[inf, 143, 150]"))
@example(text=robot_toml(links="[450, 500, 450]"))
def test_fuzzed_robot_files(capsys, workdir, text):
    (workdir / "arm.toml").write_text(text, encoding="utf-8")
    run = cli(capsys, "area", "--robot-file", "arm.toml", "--dtheta", "5", "5", "5", "--method", "exact")
    assert run.code in (0, 2, 3), (text, run.code, run.err)
    assert_no_traceback(run)
    assert not NON_FINITE.search(run.out), (text, run.out)
    if run.code == 2:
        lines = err_lines(run.err)
        assert len(lines) == 1 and lines[0].startswith("ftw: error: "), (text, run.err)


def test_fuzz_helpers_write_valid_toml():
    import tomllib

    text = "".join(
        f"{k} = {_toml_value(v)}\n"
        for k, v in {"a": [math.nan, -math.inf, 1e300, True, 'q"x'], "b": {"c": 1}, "d": -0.0}.items()
    )
    data = tomllib.loads(text)
    assert math.isnan(data["a"][0]) and data["a"][1] == -math.inf and data["b"] == {"c": 1}


def test_odd_output_names_of_figures_and_files(capsys, tmp_path):
    # a folder name too long for the file system, and a file option ending in "/" (Path() would
    # drop the slash and write a file named like the folder)
    long = str(tmp_path / ("x" * 300))
    run = run_inprocess(capsys, "boundary", "--robot", "pa10", "--dtheta", "20", "20", "20", "--plot", long)
    assert "too long" in assert_user_error(run, "--plot")
    folder = str(tmp_path / "dir2") + "/"
    run = run_inprocess(capsys, "sweep", "--robot", "pa10", "--resolution", "20", "--out", folder)
    assert "names a folder" in assert_user_error(run, "--out")
    assert not (tmp_path / "dir2").exists()
    with pytest.raises(ftw.FtwInputError) as info:
        arm = ftw.preset("planar4r")
        ftw.in_ws(arm, [[0.5, 0.9]], ftw.symmetric_limits(arm, [20] * 4), [1, 1])
    assert info.value.argument == "joints"


def test_a_robot_file_given_as_a_preset_name_points_to_robot_file(capsys, tmp_path):
    # Found by hand: `ftw area --robot five.toml` named only the presets.
    run = run_inprocess(capsys, "area", "--robot", str(tmp_path / "five.toml"))
    assert_user_error(run, "--robot", "--robot-file")
    assert "--robot-file" not in assert_user_error(
        run_inprocess(capsys, "area", "--robot", "pa11"), "--robot"
    )


@pytest.mark.parametrize("robot", ["pa10", "planar4r"])  # a 4R arm tests no 3R point: checked first
def test_an_unknown_kernel_in_the_environment_is_named(capsys, workdir, monkeypatch, robot):
    monkeypatch.setenv("FTW_KERNEL", "fortran")
    dtheta = P2 if robot == "pa10" else ["--dtheta", "20", "20", "20", "20"]
    run = cli(capsys, "area", "--robot", robot, *dtheta)
    assert_user_error(run, "FTW_KERNEL")
    assert "auto, numpy, numba" in run.err


def test_a_joint_given_twice_in_a_failure_set_is_refused(capsys, workdir):
    # Found by a hostile run: `--fail 1 1` was taken as F = {1} without a word.
    line = assert_user_error(cli(capsys, "area", "--robot", "pa10", *P2, "--fail", "1", "1"), "--fail")
    assert "joint 1 is given more than once" in line
    run = cli(capsys, "optimize", "--robot", "pa10", "--fail", "2", "--fail", "2")
    assert "given more than once" in assert_user_error(run, "--fail")
    with pytest.raises(ftw.FtwInputError, match="given more than once") as info:
        ftw.in_wf(
            ftw.preset("pa10"),
            [[0.5, 0.5]],
            ftw.symmetric_limits(ftw.preset("pa10"), [20] * 3),
            failures=[2, 2],
        )
    assert info.value.argument == "failures"


def test_lattice_ends_name_the_joint_that_is_wrong(capsys, workdir):
    # Found by a hostile run: the messages printed the whole list and left the joint to be found.
    sweep = ["sweep", "--robot", "planar4r", "--step", "10", "--resolution", "20"]
    line = assert_user_error(
        cli(capsys, *sweep, "--from", "10", "10", "-5", "10", "--to", *["20"] * 4), "--from"
    )
    assert "joint 3" in line and "-5" in line
    line = assert_user_error(
        cli(capsys, *sweep, "--from", "10", "10", "30", "10", "--to", *["20"] * 4), "--to"
    )
    assert "joint 3 ends at 20" in line and "(30)" in line
    line = assert_user_error(
        cli(capsys, *sweep, "--from", *["10"] * 4, "--to", "20", "-1", "20", "20"), "--to"
    )
    assert "joint 2" in line


def test_the_resolution_cap_says_its_unit(capsys, workdir):
    line = assert_user_error(
        cli(capsys, "area", "--robot", "pa10", *P2, "--resolution", "10000000"), "--resolution"
    )
    assert re.search(r"at most about \d+ cells a side$", line)


def test_optimize_takes_the_tolerance_of_the_other_commands(capsys, workdir):
    # Found by a hostile run: ftw optimize obeyed a robot file's `tolerate = 2` but had no --tolerate.
    run = cli(capsys, "optimize", "--robot", "pa10", "--tolerate", "2")
    assert "at most 1 locked joint " in assert_user_error(run, "--tolerate")
    argv = ["optimize", "--robot", "planar4r", "--method", "grid", "--resolution", "16", "--population", "4"]
    run = cli(
        capsys, *argv, "--generations", "1", "--workers", "1", "--tolerate", "2", "--fail", "1", "2", "3"
    )
    assert run.code == 0, run.err
    assert "F = {1, 2, 3}, tolerating 2 locked at once" in run.out


def test_a_far_point_prints_in_a_few_characters(capsys, workdir):
    # Found by a hostile run: a 1e308 m coordinate printed as 309 digits.
    (workdir / "far.csv").write_text("x,y\n1e308,0\n0.5,0.5\n")
    run = cli(capsys, "check", "--robot", "pa10", *P2, "--points", "far.csv")
    assert run.code == 0, run.err
    assert " 1.0e+308 " in run.out and max(len(line) for line in run.out.splitlines()) < 120


EIGHT_DESIGNS = ["sweep", "--robot", "pa10", "--from", "5", "5", "5", "--to", "10", "10", "10", "--step", "5"]


def test_a_sweep_to_standard_output_goes_down_a_pipe(tmp_path):
    # Found by a hostile run: `--out /dev/stdout | ...` said "No such file or directory" (the name
    # of a pipe does not resolve to a path), and `> file` refused the file the shell had made.
    proc = subprocess.run(
        [*FTW, *EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/stdout"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=ftw_env(),
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("d1,d2,d3,A0,AF") and len(lines) == 1 + 8  # only the CSV
    assert "8 designs" in proc.stderr and "wrote /dev/stdout" in proc.stderr
    assert not list(tmp_path.iterdir())  # no twin, no journal, no manifest


def test_a_sweep_appended_to_a_file_keeps_what_was_there(tmp_path):
    kept = tmp_path / "log.txt"
    kept.write_text("the user's line\n")
    with open(kept, "a") as appended:
        run = run_ftw(
            *EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/stdout", stdout=appended, cwd=tmp_path
        )
    assert run.code == 0, run.err
    text = kept.read_text()
    assert text.startswith("the user's line\nd1,d2,d3,") and len(text.splitlines()) == 1 + 1 + 8


def test_a_descriptor_not_open_for_writing_is_refused(tmp_path):
    run = run_ftw(*EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/fd/9", cwd=tmp_path)
    assert "/dev/fd/9: that descriptor is not open" in assert_user_error(run, "--out")
    (tmp_path / "in.txt").write_text("x\n")
    with open(tmp_path / "in.txt") as stdin:
        proc = subprocess.run(
            [*FTW, *EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/stdin"],
            stdin=stdin,
            capture_output=True,
            text=True,
            cwd=tmp_path,
            env=ftw_env(),
            timeout=120,
        )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "--out: cannot write /dev/stdin: that descriptor is open for reading only" in proc.stderr
    assert (tmp_path / "in.txt").read_text() == "x\n"


def test_standard_output_closed_is_refused_not_written_to_dev_null(tmp_path):
    # Found by a review: with fd 1 closed, /dev/null took its number and the CSV went there (exit 0).
    proc = subprocess.run(
        [*FTW, *EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/stdout"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env=ftw_env(),
        timeout=120,
        preexec_fn=lambda: os.close(1),
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "--out: cannot write /dev/stdout: that descriptor was closed when ftw started" in proc.stderr


def test_a_sweep_down_a_pipe_that_closes_early_is_a_success(tmp_path):
    # Found by a review: `--out /dev/stdout | head -1` exited 2 with "Broken pipe" (ftw pareto | head: 0).
    shell = (
        f"{' '.join(FTW)} {' '.join(EIGHT_DESIGNS)} --to 90 50 60 --resolution 12 --out /dev/stdout | head -1"
    )
    proc = subprocess.run(
        ["bash", "-o", "pipefail", "-c", shell],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=ftw_env(),
        timeout=300,
    )
    assert proc.stdout.startswith("d1,d2,d3,A0,AF") and proc.stdout.count("\n") == 1
    assert proc.returncode == 0, proc.stderr  # 432 designs: more than a pipe's 64 KiB buffer
    assert "Traceback" not in proc.stderr and "error" not in proc.stderr


def test_a_figure_to_standard_output_is_the_figure_alone(tmp_path):
    # Found by a review: the report was printed into the PNG (text, then the image, then "wrote").
    with open(tmp_path / "m.png", "w") as image:
        run = run_ftw(
            "manifold", "--robot", "pa10", *P2, "--point", "0.5", "0.5", "--plot", "/dev/stdout", stdout=image
        )
    assert run.code == 0, run.err
    data = (tmp_path / "m.png").read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and data.rstrip().endswith(b"IEND\xaeB`\x82")
    assert "self-motion manifold" in run.err and "wrote /dev/stdout" in run.err


def test_a_grid_area_of_zero_says_that_a_thin_part_is_not_seen(capsys, workdir):
    run = cli(capsys, "area", "--robot", "pa10", "--dtheta", "90", "50", "60", "--resolution", "50")
    assert run.code == 0, run.err
    line = run.out.strip().splitlines()[-1]
    assert line.startswith("AF = 0 ± 0: no cell centre lies inside") and "(56.000 mm)" in line
    run = cli(capsys, "area", "--robot", "pa10", *P2, "--resolution", "50")
    assert "± 0: no cell centre" not in run.out  # every area seen: no such line


def test_only_an_output_option_on_standard_output_sends_ftw_text_to_stderr(capsys):
    from ftw.cli import _writes_stdout

    assert _writes_stdout(["sweep", "--out", "/dev/stdout"]) and _writes_stdout(["x", "--plot=/dev/fd/1"])
    assert _writes_stdout(["sweep", "--out", "//dev//stdout"])
    assert not _writes_stdout(["check", "--points", "/dev/stdout"]) and not _writes_stdout(["sweep", "--out"])
    assert not _writes_stdout(["sweep", "--out", "/dev/stderr"])


def test_a_closed_standard_input_is_not_written_through(tmp_path):
    # Found by a review: with stdin and stdout closed, /dev/null took fd 0 and --out /dev/stdin wrote there.
    proc = subprocess.run(
        [*FTW, *EIGHT_DESIGNS, "--resolution", "20", "--out", "/dev/stdin"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=ftw_env(),
        timeout=120,
        preexec_fn=lambda: os.close(0),
    )
    assert proc.returncode == 2, proc.stderr
    assert (
        proc.stderr.strip()
        == "ftw: error: --out: cannot write /dev/stdin: that descriptor was closed when ftw started"
    )


def test_a_dangling_link_into_a_missing_folder_is_refused(capsys, workdir, tmp_path):
    # Found by a hostile run: ftw created the missing folders at the link's target (as root: anywhere).
    target = tmp_path / "nowhere" / "deeper" / "x.csv"
    (workdir / "dangle.csv").symlink_to(target)
    run = cli(capsys, *EIGHT_DESIGNS, "--resolution", "20", "--out", "dangle.csv")
    assert "is a symbolic link to" in assert_user_error(run, "--out") and "does not exist" in run.err
    assert not (tmp_path / "nowhere").exists()
    (tmp_path / "nowhere" / "deeper").mkdir(parents=True)  # its folder there: the link is written through
    run = cli(capsys, *EIGHT_DESIGNS, "--resolution", "20", "--out", "dangle.csv")
    assert run.code == 0, run.err
    assert target.read_text().startswith("d1,d2,d3")


def test_main_gives_back_stdout_after_a_file_written_to_it(tmp_path, monkeypatch):
    # Found on reading the change: main() sent stdout to stderr for --out /dev/stdout and left it so,
    # for whatever the calling program printed next.
    from ftw.cli import main

    monkeypatch.chdir(tmp_path)
    before = sys.stdout
    with pytest.raises(SystemExit):
        main(
            [
                "sweep",
                "--robot",
                "pa10",
                "--out",
                "/dev/stdout",
                "--from",
                "5",
                "5",
                "5",
                "--to",
                "1",
                "5",
                "5",
            ]
        )
    assert sys.stdout is before
