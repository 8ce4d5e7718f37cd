"""Helpers for the hostile-user tests: run ftw (in-process or as a real process) and check the contract.

The contract for bad input: exit status 2, exactly one line on stderr (a trailing newline aside)
starting ``ftw: error: `` and naming the offending option as the user typed it, and no traceback
anywhere.
"""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

ERROR_PREFIX = "ftw: error: "
WARNING_PREFIX = "ftw: warning: "
# NaN or infinity printed as a number (JSON null is fine; json.dumps would print NaN / Infinity).
NON_FINITE = re.compile(r"\b(nan|inf|infinity)\b", re.IGNORECASE)

# A small sweep: 8 designs on a 30 x 30 grid, about a second.
SMALL_SWEEP = [
    "sweep",
    "--from",
    "5",
    "5",
    "5",
    "--to",
    "10",
    "10",
    "10",
    "--step",
    "5",
    "--resolution",
    "30",
]

PA10_TOML = {
    "name": '"pa10"',
    "links": "[0.45, 0.50, 0.45]",
    "lower": "[-94, -143, -150]",
    "upper": "[94, 143, 150]",
    "nominal": "[0, 90, 90]",
}


def robot_toml(drop=(), **values) -> str:
    """PA-10's robot file with some keys replaced by raw TOML text (or dropped)."""
    data = {**PA10_TOML, **values}
    return "".join(f"{key} = {text}\n" for key, text in data.items() if key not in drop)


def ftw_command() -> list[str]:
    """How to start the ftw console script of this environment as a real process."""
    beside = Path(sys.executable).parent / "ftw"
    if beside.exists():
        return [str(beside)]
    found = shutil.which("ftw")
    if found:
        return [found]
    return [sys.executable, "-c", "from ftw.cli import main; main()"]


FTW = ftw_command()


def ftw_env() -> dict:
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONWARNINGS", None)
    return env


@dataclasses.dataclass
class Run:
    code: int
    out: str
    err: str
    seconds: float


def _print_warning(message, category, filename, lineno, file=None, line=None):
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _python_default_warnings():
    """Warnings as in a fresh ``python`` process (what a user of the shell sees): printed to stderr.

    Call inside ``warnings.catch_warnings()``, which restores pytest's filters and recorder.
    """
    warnings.simplefilter("always")
    for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
        warnings.simplefilter("ignore", category)
    warnings.showwarning = _print_warning


def run_inprocess(capsys, *argv) -> Run:
    """Run ``ftw argv`` in this process: exit status, stdout, stderr.

    SystemExit is caught; any other exception escapes (and fails the test).  Warnings behave as in a
    real process (printed to stderr), not as pytest's ``filterwarnings = error``.
    """
    from ftw.cli import main

    capsys.readouterr()
    start = time.monotonic()
    code = 0
    with warnings.catch_warnings():
        _python_default_warnings()
        try:
            result = main([str(a) for a in argv])
            code = result if isinstance(result, int) else 0
        except SystemExit as stop:
            code = stop.code
    seconds = time.monotonic() - start
    out, err = capsys.readouterr()
    if code is None:
        code = 0
    elif not isinstance(code, int):
        err += str(code)
        code = 1
    return Run(code, out, err, seconds)


def as_from_a_terminal() -> None:
    """``preexec_fn`` for a child that should take Ctrl-C as a user's shell gives it.

    Run in the background of a non-interactive shell (``pytest &``, a CI runner), the test
    process inherits an ignored SIGINT, and so would ftw: ftw keeps an ignored SIGINT ignored on
    purpose, which is not what these tests are about.
    """
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def kill_group(pid: int) -> None:
    """SIGKILL the process group a test started (``start_new_session=True``), if still there."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_ftw(*argv, timeout: float = 180, cwd=None, stdout=None, umask: int = -1) -> Run:
    """Run ``ftw argv`` as a real process (its own process group); output via files, not pipes."""
    import tempfile

    with tempfile.TemporaryFile("w+") as out_file, tempfile.TemporaryFile("w+") as err_file:
        start = time.monotonic()
        proc = subprocess.Popen(
            [*FTW, *map(str, argv)],
            stdin=subprocess.DEVNULL,
            stdout=out_file if stdout is None else stdout,
            stderr=err_file,
            cwd=cwd,
            env=ftw_env(),
            start_new_session=True,
            umask=umask,
        )
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            kill_group(proc.pid)
            proc.wait()
            raise AssertionError(
                f"`ftw {' '.join(map(str, argv))}` still running after {timeout} s"
            ) from None
        finally:
            kill_group(proc.pid)  # leftovers of ours, if any
        seconds = time.monotonic() - start
        out_file.seek(0)
        err_file.seek(0)
        return Run(code, out_file.read(), err_file.read(), seconds)


def err_lines(err: str) -> list[str]:
    return err.removesuffix("\n").split("\n") if err.removesuffix("\n") else []


def assert_no_traceback(run: Run) -> None:
    assert "Traceback" not in run.out + run.err, f"traceback:\n{run.err[-3000:]}"
    assert "RuntimeWarning" not in run.err, f"RuntimeWarning on stderr:\n{run.err[-3000:]}"


def assert_user_error(run: Run, *names: str, not_names=()) -> str:
    """Exit 2, one ``ftw: error:`` line naming every one of ``names``; returns that line."""
    assert_no_traceback(run)
    assert run.code == 2, f"exit {run.code}, stderr: {run.err[-2000:]!r}, stdout: {run.out[-500:]!r}"
    lines = err_lines(run.err)
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}: {run.err[-2000:]!r}"
    line = lines[0]
    assert line.startswith(ERROR_PREFIX), line
    for name in names:
        assert name in line, f"{name!r} not named in {line!r}"
    for name in not_names:
        assert name not in line, f"{name!r} wrongly named in {line!r}"
    return line


def make_sweep_file(folder: Path, name: str = "sweep.csv") -> Path:
    """A small sweep file (CSV and JSON twin) written by the library."""
    import ftw

    result = ftw.sweep(
        ftw.preset("pa10"), ftw.Lattice.from_range((5, 5, 5), (10, 10, 10), 5), resolution=30, workers=1
    )
    path = Path(folder) / name
    result.write(path)
    return path


def proc_stat(pid: int):
    """(state, ppid) of a process from /proc, or None if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[1])


def alive(pid: int) -> bool:
    """Whether a process exists and is not a zombie."""
    stat = proc_stat(pid)
    return stat is not None and stat[0] not in ("Z", "X")


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (children, their children, ...), from /proc/*/stat."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            stat = proc_stat(int(entry.name))
            if stat is not None and stat[0] not in ("Z", "X"):
                parents[int(entry.name)] = stat[1]
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def wait_for(condition, timeout: float, interval: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(interval)
    return bool(condition())
