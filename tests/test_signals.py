"""Signals during a sweep, with real processes: Ctrl-C resumes, a killed parent takes its workers along."""

import os
import signal
import subprocess
import sys
import time

import pytest

from hostile_helpers import FTW, alive, as_from_a_terminal, descendants, ftw_env, kill_group, wait_for

EXACT_SWEEP = ["sweep", "--method", "exact", "--workers", "2"]
INTERRUPTED = "ftw: interrupted; {kept} kept: rerun the same command to resume"


class Sweep:
    """``ftw sweep`` started in its own process group, stdout and stderr to files."""

    def __init__(self, folder, *argv):
        self.folder = folder
        self.argv = [*FTW, *argv]
        self.out = open(folder / "sweep.out", "w+")
        self.err = open(folder / "sweep.err", "w+")
        self.proc = subprocess.Popen(
            self.argv,
            cwd=folder,
            stdin=subprocess.DEVNULL,
            stdout=self.out,
            stderr=self.err,
            env=ftw_env(),
            start_new_session=True,
            preexec_fn=as_from_a_terminal,
        )

    @property
    def pid(self):
        return self.proc.pid

    def stderr(self):
        self.err.flush()
        return (self.folder / "sweep.err").read_text()

    def close(self):
        kill_group(self.proc.pid)
        self.proc.wait()
        self.out.close()
        self.err.close()


@pytest.fixture
def start(tmp_path):
    started = []

    def run(*argv):
        sweep = Sweep(tmp_path, *argv)
        started.append(sweep)
        return sweep

    yield run
    for sweep in started:
        sweep.close()


def chunks(partial):
    return sorted(partial.glob("chunk-*.npz")) if partial.is_dir() else []


def wait_for_chunk(sweep, partial, timeout=90):
    found = wait_for(lambda: chunks(partial) or sweep.proc.poll() is not None, timeout)
    assert found and sweep.proc.poll() is None, f"no chunk while running: {sweep.stderr()[-2000:]}"


def interrupt(sweep):
    """SIGINT to the ftw process only; returns the seconds until it exited."""
    sent = time.monotonic()
    os.kill(sweep.pid, signal.SIGINT)
    try:
        sweep.proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("ftw still running 30 s after SIGINT")
    return time.monotonic() - sent


def test_sigint_exits_130_and_keeps_the_finished_chunks(tmp_path, start):
    (tmp_path / "tmp").mkdir()
    partial = tmp_path / "tmp" / "x.csv.partial"
    sweep = start(*EXACT_SWEEP, "--out", "tmp/x.csv")
    wait_for_chunk(sweep, partial)
    seconds = interrupt(sweep)
    err = sweep.stderr()
    assert "Traceback" not in err, err
    assert sweep.proc.returncode == 130, err
    assert seconds <= 2, f"took {seconds:.1f} s to stop"
    kept = len(chunks(partial))
    assert kept, "the finished chunks were thrown away"
    part = "finished part" if kept == 1 else "finished parts"
    assert err.strip().splitlines()[-1] == INTERRUPTED.format(kept=f"{kept} {part}"), err


def test_the_terminal_closing_stops_a_sweep_with_one_line_and_keeps_its_parts(tmp_path, start):
    # Found by a hostile run: SIGHUP (the terminal closed) ended a sweep with no message.  The
    # terminal sends it to the whole foreground group, workers included.
    partial = tmp_path / "h.csv.partial"
    sweep = start(*EXACT_SWEEP, "--out", "h.csv")
    wait_for_chunk(sweep, partial)
    os.killpg(sweep.pid, signal.SIGHUP)
    try:
        sweep.proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("ftw still running 30 s after SIGHUP")
    err = sweep.stderr()
    assert "Traceback" not in err and sweep.proc.returncode == 129, err
    kept = len(chunks(partial))
    assert kept and err.strip().splitlines()[-1].startswith("ftw: hung up (the terminal closed); "), err
    assert f"{kept} finished part" in err


def test_rerun_after_sigint_completes(tmp_path, start):
    argv = [*EXACT_SWEEP, "--to", "90", "50", "30", "--out", "y.csv"]  # 1,080 designs
    partial = tmp_path / "y.csv.partial"
    first = start(*argv)
    wait_for_chunk(first, partial)
    interrupt(first)
    assert first.proc.returncode == 130, first.stderr()
    kept = len(chunks(partial))
    assert kept
    rerun = subprocess.run(
        [*FTW, *argv], cwd=tmp_path, capture_output=True, text=True, env=ftw_env(), timeout=300
    )
    assert "Traceback" not in rerun.stderr, rerun.stderr
    assert rerun.returncode == 0, rerun.stderr
    lines = (tmp_path / "y.csv").read_text().splitlines()
    assert lines[0].startswith("d1,") and len(lines) == 1 + 18 * 10 * 6


@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_killed_parent_takes_its_workers_along(tmp_path, start, signum):
    sweep = start(*EXACT_SWEEP, "--out", "k.csv")
    assert wait_for(lambda: len(descendants(sweep.pid)) >= 2 or sweep.proc.poll() is not None, 60)
    time.sleep(0.5)
    workers = descendants(sweep.pid)
    assert sweep.proc.poll() is None and workers, f"no worker processes seen: {sweep.stderr()[-2000:]}"
    os.kill(sweep.pid, signum)
    time.sleep(5)
    left = sorted(pid for pid in workers if alive(pid))
    assert not left, f"workers {left} outlived their parent (killed with {signal.Signals(signum).name})"
    assert sweep.proc.poll() is not None, "the parent is still running 5 s after SIGTERM"


@pytest.mark.parametrize(
    ("signum", "code", "word"),
    [
        (signal.SIGINT, 130, "interrupted"),
        (signal.SIGTERM, 143, "terminated"),
        (signal.SIGHUP, 129, "hung up (the terminal closed)"),
    ],
)
def test_a_signal_while_ftw_is_still_importing_is_one_line(signum, code, word):
    # The first tenths of a second go to importing numpy, matplotlib and ftw itself.  Before
    # that the interpreter imports its own site module, where a signal is Python's fatal error
    # and no program can answer it (seen: 5 runs in 15 on a quiet machine with a fixed 0.05 s):
    # the signal goes after the time a bare interpreter takes to start, measured here.
    start = time.monotonic()
    subprocess.run([sys.executable, "-c", "pass"], env=ftw_env(), check=True)
    bare = time.monotonic() - start
    proc = subprocess.Popen(
        [*FTW, "area", "--dtheta", "24.4", "45.1", "40.9"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=ftw_env(),
        start_new_session=True,
        preexec_fn=as_from_a_terminal,
    )
    try:
        time.sleep(max(0.05, 2 * bare))
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=30)
    finally:
        kill_group(proc.pid)
    assert proc.returncode == code, err
    assert err.decode().strip() == f"ftw: {word}" and b"Traceback" not in err


def _sleep(seconds):
    time.sleep(seconds)
    return seconds


def test_a_terminated_pool_leaves_no_pipe_for_the_exit_hook():
    # Python 3.11's exit hook writes to each pool's wake-up pipe without the pool's lock; if the
    # pool's manager thread is still closing that pipe, the user sees "OSError: Bad file
    # descriptor" and a traceback after "ftw: interrupted" (seen once in CI).  terminate() must
    # leave the thread finished and its pipe closed, so that the hook writes nothing.
    from ftw._pool import terminate, worker_pool

    with pytest.raises(KeyboardInterrupt), worker_pool(2) as pool:
        futures = [pool.submit(_sleep, 5) for _ in range(4)]
        time.sleep(0.3)
        manager, wakeup = pool._executor_manager_thread, pool._executor_manager_thread_wakeup
        raise KeyboardInterrupt
    assert not manager.is_alive()
    assert wakeup._closed
    assert all(f.done() for f in futures)
    terminate(pool)  # a second call is harmless


def test_the_console_script_stops_on_the_same_signals_with_the_same_words():
    import ftw_entry
    from ftw._compat import STOP_WORDS

    assert ftw_entry.STOP_WORDS == STOP_WORDS


def test_ctrl_c_gives_the_terminal_its_cursor_back(tmp_path):
    # A progress bar hides the cursor; Ctrl-C used to leave it hidden (the shell's prompt then had
    # no cursor) and printed "ftw: interrupted" on the bar's line.  Stderr is a terminal here.
    import pty
    import select

    pid, fd = pty.fork()
    if pid == 0:  # the child: ftw with stderr (and stdout) on the terminal
        os.chdir(tmp_path)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.execv(FTW[0], [*FTW, "area", "--robot", "planar4r", "--dtheta", *["20"] * 4, "--tolerate", "2"])
    shown, start = b"", time.monotonic()
    while b"%" not in shown and time.monotonic() - start < 60:
        if select.select([fd], [], [], 0.2)[0]:
            shown += os.read(fd, 4096)
    os.kill(pid, signal.SIGINT)
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:  # the child is gone and the terminal closed
            break
        if not chunk:
            break
        shown += chunk
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    assert os.waitstatus_to_exitcode(status) == 130
    assert b"\x1b[?25l" in shown  # the bar was drawn (and hid the cursor)
    after = shown[shown.rindex(b"\x1b[?25l") :]
    assert b"\x1b[?25h\r\nftw: interrupted" in after
