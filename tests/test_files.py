"""Hostile file systems: user files in the way, umask, symlinks, FIFOs, devices, two writers at once."""

import json
import os
import shutil
import stat
import subprocess
import time

import pytest

import ftw
from hostile_helpers import (
    FTW,
    SMALL_SWEEP,
    assert_no_traceback,
    assert_user_error,
    ftw_env,
    kill_group,
    run_ftw,
    wait_for,
)

USER_TEXT = "my own notes, not ftw's\n"


def sweep(tmp_path, *more, timeout=120):
    return run_ftw(*SMALL_SWEEP, *more, cwd=tmp_path, timeout=timeout)


# --- user files in the way ---


@pytest.mark.parametrize("force", [[], ["--force"]], ids=["plain", "force"])
def test_partial_folder_holding_a_user_file_is_left_alone(tmp_path, force):
    folder = tmp_path / "keep.csv.partial"
    folder.mkdir()
    (folder / "notes.txt").write_text(USER_TEXT)
    run = sweep(tmp_path, "--out", "keep.csv", *force)
    assert_user_error(run, "--out")
    assert folder.is_dir()
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]
    assert (folder / "notes.txt").read_text() == USER_TEXT
    assert not (tmp_path / "keep.csv").exists()


@pytest.mark.parametrize("existing", ["data.csv", "data.json"])
def test_unrelated_file_is_refused_then_replaced_with_force(tmp_path, existing):
    (tmp_path / existing).write_text(USER_TEXT)
    run = sweep(tmp_path, "--out", "data.csv")
    line = assert_user_error(run, "--out")
    assert "--force" in line
    assert (tmp_path / existing).read_text() == USER_TEXT
    run = sweep(tmp_path, "--out", "data.csv", "--force")
    assert_no_traceback(run)
    assert run.code == 0, run.err
    assert (tmp_path / "data.csv").read_text().startswith("d1,")
    assert "designs" in json.loads((tmp_path / "data.json").read_text())


def test_same_sweep_twice_then_other_settings_need_force(tmp_path):
    for _ in range(2):
        run = sweep(tmp_path, "--out", "s.csv")
        assert_no_traceback(run)
        assert run.code == 0, run.err
    first = (tmp_path / "s.csv").read_text()
    run = sweep(tmp_path, "--out", "s.csv", "--fail", "2")
    line = assert_user_error(run)
    assert "--force" in line
    assert (tmp_path / "s.csv").read_text() == first
    run = sweep(tmp_path, "--out", "s.csv", "--fail", "2", "--force")
    assert run.code == 0, run.err
    assert json.loads((tmp_path / "s.json").read_text())["meta"]["failures"] == [2]


def test_reproduce_leaves_a_user_sweep_file_alone(tmp_path):
    folder = tmp_path / "rep"
    folder.mkdir()
    (folder / "sweep.csv").write_text(USER_TEXT)
    run = run_ftw("reproduce", "--out", "rep", "--resolution", "20", cwd=tmp_path, timeout=300)
    assert_user_error(run, "--out")
    assert (folder / "sweep.csv").read_text() == USER_TEXT


def test_reproduce_leaves_a_user_front_file_alone(tmp_path):
    folder = tmp_path / "rep"
    folder.mkdir()
    (folder / "exact_front.csv").write_text(USER_TEXT)
    run = run_ftw(
        "reproduce", "--out", "rep", "--resolution", "20", "--front-points", "2", cwd=tmp_path, timeout=300
    )
    line = assert_user_error(run, "--out")
    assert "exact_front.csv" in line
    assert (folder / "exact_front.csv").read_text() == USER_TEXT
    assert not (folder / "sweep.csv").exists()  # refused before any work


# --- modes follow the umask ---

MODES = [(0o022, 0o644), (0o077, 0o600)]


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("umask, mode", MODES, ids=["022", "077"])
def test_sweep_and_figure_files_follow_the_umask(tmp_path, umask, mode):
    run = run_ftw(*SMALL_SWEEP, "--out", "s.csv", cwd=tmp_path, umask=umask)
    assert run.code == 0, run.err
    run = run_ftw("figures", "s.csv", "--out", "figs", cwd=tmp_path, umask=umask)
    assert run.code == 0, run.err
    run = run_ftw("manifold", "--point", "0", "0.5", "--plot", "m.png", cwd=tmp_path, umask=umask)
    assert run.code == 0, run.err
    paths = [
        tmp_path / "s.csv",
        tmp_path / "s.json",
        tmp_path / "figs" / "fig2_tradeoff.png",
        tmp_path / "m.png",
    ]
    assert {p.name: oct(_mode(p)) for p in paths} == {p.name: oct(mode) for p in paths}


@pytest.mark.parametrize(
    "umask, mode",
    # a whole reproduce run each (~20 s): the strict umask runs by default, the usual one with the slow tests
    [pytest.param(*MODES[0], marks=pytest.mark.slow), MODES[1]],
    ids=["022", "077"],
)
def test_report_follows_the_umask(tmp_path, umask, mode):
    run = run_ftw(
        "reproduce",
        "--out",
        "rep",
        "--resolution",
        "20",
        "--front-points",
        "2",
        cwd=tmp_path,
        umask=umask,
        timeout=300,
    )
    assert run.code == 0, run.err
    names = (
        "report.html",
        "sweep.csv",
        "table1.csv",
        "fig1_arm.png",
        "exact_front.csv",
        "fig7_exact_front.png",
    )
    paths = [tmp_path / "rep" / name for name in names]
    assert {p.name: oct(_mode(p)) for p in paths} == {p.name: oct(mode) for p in paths}


# --- symlinks, FIFOs and devices ---


def test_symlink_out_stays_a_symlink(tmp_path):
    (tmp_path / "data").mkdir()
    target = tmp_path / "data" / "target.csv"
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    run = sweep(tmp_path, "--out", "link.csv")
    assert_no_traceback(run)
    assert run.code == 0, run.err
    assert link.is_symlink()
    assert os.readlink(link) == str(target)
    assert target.read_text().startswith("d1,")


def test_fifo_out_is_written_through(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    received = bytearray()
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader is there before ftw opens it
    proc = subprocess.Popen(
        [*FTW, *SMALL_SWEEP, "--out", str(fifo)],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=ftw_env(),
        start_new_session=True,
    )
    try:
        end = time.monotonic() + 120
        while time.monotonic() < end:
            try:
                chunk = os.read(reader, 65536)
            except BlockingIOError:
                chunk = None
            if chunk:
                received += chunk
                continue
            if proc.poll() is not None:
                break
            time.sleep(0.02)
        err = proc.communicate(timeout=10)[1].decode()
        while True:
            try:
                chunk = os.read(reader, 65536)
            except BlockingIOError:
                break
            if not chunk:
                break
            received += chunk
    finally:
        os.close(reader)
        kill_group(proc.pid)
        proc.wait()
    assert "Traceback" not in err, err
    assert proc.returncode == 0, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode), "the FIFO was replaced"
    assert received.decode().splitlines()[0].startswith("d1,"), bytes(received[:200])


@pytest.fixture
def dev_null_guard():
    """Put /dev/null back as the null device (and remove what a run put beside it), whatever happens."""
    before = set(os.listdir("/dev"))
    yield
    ok = stat.S_ISCHR(os.lstat("/dev/null").st_mode) and os.lstat("/dev/null").st_rdev == os.makedev(1, 3)
    if not ok:
        tmp = "/dev/.null-restore"
        os.mknod(tmp, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        os.chmod(tmp, 0o666)
        os.replace(tmp, "/dev/null")
    for name in set(os.listdir("/dev")) - before:
        if "null" in name:
            path = os.path.join("/dev", name)
            if os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path, ignore_errors=True)
            else:
                os.unlink(path)


@pytest.mark.skipif(os.geteuid() != 0, reason="only root can replace /dev/null")
def test_dev_null_out_stays_the_null_device(tmp_path, dev_null_guard):
    before = set(os.listdir("/dev"))
    run = sweep(tmp_path, "--out", "/dev/null")
    created = sorted(set(os.listdir("/dev")) - before)
    mode = os.lstat("/dev/null")
    assert stat.S_ISCHR(mode.st_mode) and mode.st_rdev == os.makedev(1, 3), "/dev/null is no longer a device"
    assert not created, f"ftw created {created} in /dev"
    assert_no_traceback(run)
    assert run.code in (0, 2), run.err


# --- two writers at once ---


def test_second_writer_is_refused_while_the_first_runs(tmp_path):
    command = [
        "sweep",
        "--method",
        "exact",
        "--workers",
        "1",
        "--from",
        "5",
        "5",
        "5",
        "--to",
        "90",
        "50",
        "60",
    ]
    command += ["--step", "5", "--out", "x.csv"]
    log = open(tmp_path / "first.err", "w")
    first = subprocess.Popen(
        [*FTW, *command],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=log,
        env=ftw_env(),
        start_new_session=True,
    )
    try:
        assert wait_for(lambda: (tmp_path / "x.csv.partial").exists() or first.poll() is not None, 60)
        assert first.poll() is None, "the first sweep ended before the test could race it"
        run = run_ftw(*command, cwd=tmp_path, timeout=30)
        line = assert_user_error(run, "--out")
        assert "another ftw" in line
        assert first.poll() is None, "the second writer stopped the first"
    finally:
        kill_group(first.pid)
        first.wait()
        log.close()


ROBOT_TOML = "\n".join(
    [
        "links = [0.45, 0.48, 0.5]",
        "lower = [-94, -143, -150]",
        "upper = [94, 143, 150]",
        "nominal = [0, 90, 90]",
        "",
    ]
)
LATTICE = ["--from", "5", "5", "5", "--to", "10", "10", "10", "--resolution", "20"]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (
            ["sweep", "--robot-file", "arm.toml", *LATTICE, "--out", "arm.toml", "--force"],
            "arm.toml is the file",
        ),
        (
            ["sweep", "--robot-file=arm.toml", *LATTICE, "--out=./arm.toml"],
            "./arm.toml is the file --robot-file",
        ),
        (
            ["sweep", "--robot-file", "arm.json", *LATTICE, "--out", "arm.csv", "--force"],
            "JSON twin arm.json",
        ),
        (["area", "--robot-file", "arm.toml", "--dtheta", "5", "5", "5", "--resolution", "20"], None),
    ],
)
def test_an_output_is_never_a_file_the_command_reads(tmp_path, argv, words):
    # Hostile run: `ftw sweep --urdf arm.urdf --out arm.urdf --force` replaced the URDF it read.
    for name in ("arm.toml", "arm.json"):
        (tmp_path / name).write_text(ROBOT_TOML)
    run = run_ftw(*argv, cwd=tmp_path)
    if words is None:
        assert run.code == 0, run.err
    else:
        assert_user_error(run, "--out")
        assert words in run.err and "ftw does not write over its input" in run.err
    for name in ("arm.toml", "arm.json"):
        assert (tmp_path / name).read_text() == ROBOT_TOML


def test_the_input_check_follows_links_and_knows_only_a_sweep_writes_a_twin(tmp_path):
    # Review: the twin was worked out from the link's target (ftw writes it beside the link's
    # name), and every --out or --plot was given a twin (only a sweep's --out has one).
    (tmp_path / "d").mkdir()
    os.symlink("d/x.csv", tmp_path / "sym.csv")
    (tmp_path / "sym.json").write_text(ROBOT_TOML)
    (tmp_path / "lim.csv").write_text("lower1,lower2,lower3,upper1,upper2,upper3\n-10,80,80,10,100,100\n")
    argv = ["sweep", "--robot-file", "sym.json", "--limits", "lim.csv", "--resolution", "20", "--force"]
    run = run_ftw(*argv, "--out", "sym.csv", cwd=tmp_path)
    assert_user_error(run, "--out")
    assert "JSON twin sym.json would be the file --robot-file reads" in run.err
    assert (tmp_path / "sym.json").read_text() == ROBOT_TOML and not (tmp_path / "d" / "x.csv").exists()
    os.link(tmp_path / "sym.json", tmp_path / "hard.toml")  # the same file by another name
    run = run_ftw(*argv, "--out", "hard.toml", cwd=tmp_path)
    assert_user_error(run, "--out")
    assert "hard.toml is the file --robot-file reads (sym.json)" in run.err
    # ftw area writes no twin: a --plot beside a JSON robot file of the same stem is fine
    run = run_ftw(
        "boundary",
        "--robot-file",
        "sym.json",
        "--dtheta",
        "20",
        "20",
        "20",
        "--plot",
        "sym.png",
        cwd=tmp_path,
    )
    assert run.code == 0, run.err
    assert (tmp_path / "sym.json").read_text() == ROBOT_TOML


def test_the_input_check_covers_figures_streams_and_knows_counts(tmp_path, monkeypatch):
    # Hostile run: `ftw figures figs/fig2_tradeoff.png --out figs --force` replaced its sweep file by
    # the figure; --robot-file /dev/stdin (< r.json) let the sweep's twin replace r.json; --plot
    # /dev/fd/3 (3<>arm.toml) wrote a PNG into the robot file; optimize --points 3 (a count) was
    # taken for a file named 3.
    from ftw.cli import _check_outputs_are_not_inputs

    (tmp_path / "figs").mkdir()
    sweep_csv = tmp_path / "figs" / "fig2_tradeoff.png"
    run = run_ftw(*SMALL_SWEEP, "--out", "s.csv", cwd=tmp_path)
    assert run.code == 0, run.err
    shutil.copy(tmp_path / "s.csv", sweep_csv)
    before = sweep_csv.read_bytes()
    run = run_ftw("figures", "figs/fig2_tradeoff.png", "--out", "figs", "--force", cwd=tmp_path)
    assert_user_error(run, "--out")
    assert "would be the file ftw figures reads" in run.err and sweep_csv.read_bytes() == before
    (tmp_path / "r.json").write_text(ROBOT_TOML)
    with open(tmp_path / "r.json") as stdin:
        done = subprocess.run(
            [
                *FTW,
                *SMALL_SWEEP[:1],
                "--robot-file",
                "/dev/stdin",
                *SMALL_SWEEP[1:],
                "--out",
                "r.csv",
                "--force",
            ],
            cwd=tmp_path,
            stdin=stdin,
            capture_output=True,
            text=True,
            env=ftw_env(),
            timeout=120,
        )
    assert done.returncode == 2 and "r.csv's JSON twin r.json would be the file --robot-file" in done.stderr
    assert (tmp_path / "r.json").read_text() == ROBOT_TOML
    monkeypatch.chdir(tmp_path)
    (tmp_path / "3").write_text("a count, not a file\n")
    _check_outputs_are_not_inputs(["optimize", "--points", "3", "--out", "3"])  # no error
    with pytest.raises(ftw.FtwInputError, match="^--plot: /dev/fd/.* is the file --robot-file reads"):
        with open(tmp_path / "r.json", "r+") as handle:
            fd = handle.fileno()
            _check_outputs_are_not_inputs(["boundary", "--robot-file", "r.json", "--plot", f"/dev/fd/{fd}"])


def test_a_file_named_with_a_trailing_separator_is_told_apart_from_a_folder(tmp_path):
    # Hostile run: --plot arm.toml/ suggested "arm.toml/out.csv", a CSV inside a file.
    (tmp_path / "arm.toml").write_text(ROBOT_TOML)
    argv = ["manifold", "--robot-file", "arm.toml", "--dtheta", "20", "20", "20", "--point", "0.5", "0.5"]
    run = run_ftw(*argv, "--plot", "arm.toml/", cwd=tmp_path)
    assert_user_error(run, "--plot")
    assert "arm.toml/ ends in '/', but arm.toml is a file, not a folder" in run.err
    run = run_ftw(*argv, "--plot", "new/", cwd=tmp_path)
    assert_user_error(run, "--plot")
    assert "new/ names a folder; give a file name (such as new/out.png)" in run.err
    assert (tmp_path / "arm.toml").read_text() == ROBOT_TOML
