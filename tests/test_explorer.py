"""The live explorer (ftw explore): its numbers, its page, its server, and a real headless browser.

The browser tests drive Debian's Chromium through its ChromeDriver (selenium); where either is
missing they are skipped with the reason (``.ci/run`` installs both, so CI runs them).
"""

from __future__ import annotations

import csv
import json
import math
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest

import browser_helpers
import ftw
from ftw.robot import Arm, Limits
from hostile_helpers import (
    as_from_a_terminal,
    assert_user_error,
    err_lines,
    ftw_env,
    run_ftw,
)

pytest.importorskip("bokeh", reason='the explorer needs Bokeh: pip install "ftw[explore]"')

from ftw import explorer  # noqa: E402

P2_LOWER, P2_UPPER = [-24.4, 44.9, 49.1], [24.4, 135.1, 130.9]


def _ring_area(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


# ---------------------------------------------------------------------------------------------
# The numbers: explorer_view is exact_areas, and draws what it measured
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "lower, upper",
    [(P2_LOWER, P2_UPPER), ([-10.0, 60.0, 50.0], [30.0, 120.0, 130.0]), ([-50, 40, 30], [5, 100, 150])],
)
def test_the_view_shows_the_exact_areas(lower, upper):
    arm = ftw.preset("pa10")
    view = explorer.explorer_view(arm, lower, upper)
    exact = ftw.exact_areas(arm, Limits.from_degrees(arm, lower, upper))
    assert view.message == ""
    assert view.areas["A0"] == exact.A0 and view.areas["AF"] == exact.AF
    assert [view.areas[f"A{j}"] for j in (1, 2, 3)] == list(exact.Ai)
    assert view.areas["A0max"] == exact.A0max
    assert view.areas["AF/A0"] == exact.AF / exact.A0
    # The drawn polygons enclose the measured areas (arcs sampled every 3.75°: < 0.5 %).
    for name, area in (("W0", exact.A0), ("WF", exact.AF)):
        drawn = sum(_ring_area(ring) for polygon in view.regions[name] for ring in polygon)
        assert drawn == pytest.approx(area, rel=5e-3)
    # Every boundary curve is drawn with its letter and condition, as ftw boundary lists them.
    parts = ftw.exact_boundaries(arm, Limits.from_degrees(arm, lower, upper))
    expected = [
        (name, row["curve"], row["condition"]) for name in ("W0", "WF") for row in parts[name].to_list()
    ]
    assert [(c["region"], c["curve"], c["condition"]) for c in view.curves] == expected


def test_holes_are_drawn_as_holes():
    """An unlimited 2R arm's workspace is an annulus: one polygon, its outer ring and one hole."""
    arm = Arm.from_degrees(name="2r", links=[1.0, 0.5], lower=[-180, -180], upper=[180, 180], nominal=[0, 0])
    view = explorer.explorer_view(arm, [-180, -180], [180, 180])
    assert view.areas["A0"] == pytest.approx(2 * math.pi, rel=1e-12)
    (polygon,) = view.regions["W0"]
    assert len(polygon) == 2
    assert _ring_area(polygon[0]) > 0 > _ring_area(polygon[1])
    assert sum(_ring_area(r) for r in polygon) == pytest.approx(2 * math.pi, rel=5e-3)
    assert "no redundancy" in view.message and math.isnan(view.areas["AF"])


def test_bad_limits_and_unresolved_designs_are_messages(monkeypatch):
    arm = ftw.preset("pa10")
    view = explorer.explorer_view(arm, [-24.4, 44.9, 49.1], [24.4, 135.1, 170])
    assert view.limits is None and "joint 3" in view.message and "physical range" in view.message
    assert view.regions == {"W0": [], "WF": []} and math.isnan(view.areas["A0"])

    from ftw.measure import exact

    def unresolved(*args, **kwargs):
        raise ftw.BoundaryError("WF: a chain of boundary pieces does not close")

    monkeypatch.setattr(exact, "exact_boundaries", unresolved)
    view = explorer.explorer_view(arm, P2_LOWER, P2_UPPER)
    assert view.message.startswith("unresolved design: WF")
    assert math.isnan(view.areas["AF"]) and view.regions["WF"] == []
    # W0 resolves on its own: still drawn and measured, with A0max.
    assert (
        view.areas["A0"] == ftw.region_boundary(arm, Limits.from_degrees(arm, P2_LOWER, P2_UPPER), "W0").area
    )
    assert {c["region"] for c in view.curves} == {"W0"} and view.areas["A0max"] > 5


def test_the_page_redraws_when_a_slider_moves():
    from bokeh.document import Document

    arm = ftw.preset("pa10")
    doc = Document()
    explorer.app(arm, Limits.from_degrees(arm, P2_LOWER, P2_UPPER))(doc)
    numbers = doc.get_model_by_name("numbers")
    assert numbers.data["value"][1] == ftw.exact_areas(arm, Limits.from_degrees(arm, P2_LOWER, P2_UPPER)).AF
    before = list(doc.get_model_by_name("W0_fill").data["xs"][0][0][0])

    def run_ticks():
        for callback in list(doc.session_callbacks):
            doc.remove_next_tick_callback(callback)
            callback.callback()

    # Symmetric mode (the start is symmetric): moving the lower end moves the upper one.
    doc.get_model_by_name("q1").value = (-40.0, 24.4)
    run_ticks()
    assert doc.get_model_by_name("q1").value == (-40.0, 40.0)
    expected = ftw.exact_areas(arm, ftw.symmetric_limits(arm, [40, 45.1, 40.9]))
    assert numbers.data["value"][:2] == [expected.A0, expected.AF]
    assert list(doc.get_model_by_name("W0_fill").data["xs"][0][0][0]) != before
    assert f"{expected.AF:.6f}" in doc.get_model_by_name("areas").text

    # Asymmetric: each end on its own; a typed value outside the physical range is a message.
    doc.get_model_by_name("symmetric").active = []
    doc.get_model_by_name("q2").value = (50.0, 135.1)
    run_ticks()
    expected = ftw.exact_areas(arm, Limits.from_degrees(arm, [-40, 50, 49.1], [40, 135.1, 130.9]))
    assert numbers.data["value"][1] == expected.AF
    doc.get_model_by_name("upper3").value = 170.0
    run_ticks()
    message = doc.get_model_by_name("message").text
    assert "joint 3" in message and "physical range [-150, 150]" in message
    assert doc.get_model_by_name("curves").data["xs"] == []
    assert math.isnan(numbers.data["value"][1])


_NO_4R_FRONT = "off (more than 3 joints: --front FILE of ftw optimize --objective front)"


def test_a_4r_arm_gets_its_exact_lattice_and_no_front(monkeypatch):
    # 4R: an exact lattice of 10° steps (here 40°: 16 designs, to stay quick) in the background,
    # its points the exact areas of their designs; the exact front is 3R-only and says so.  Five
    # joints, or two locking at once, get neither, with the reason.
    import concurrent.futures

    from bokeh.document import Document

    assert explorer.lattice_step(ftw.preset("pa10")) == 5
    assert explorer.lattice_step(ftw.preset("planar4r")) == 10
    five = Arm.from_degrees("5r", [0.3] * 5, [-150] * 5, [150] * 5, [0, 30, 30, 30, 30])
    assert explorer.lattice_step(five) is None
    assert explorer.lattice_step(ftw.preset("planar4r").with_tolerance(2)) is None
    assert explorer._Background(five, (1, 2, 3, 4, 5), None).status == {
        "lattice": "off (arms of 3 or 4 joints)",
        "front": "off (arms of 3 or 4 joints)",
    }

    arm = ftw.preset("planar4r")
    monkeypatch.setattr(explorer, "lattice_step", lambda arm: 40)
    doc = Document()
    with concurrent.futures.ThreadPoolExecutor(1) as pool:  # leaving it waits for the job
        explorer.app(arm, pool=pool)(doc)
        status = doc.get_model_by_name("status")
        assert status.text == "40° exact lattice: computing; exact front: " + _NO_4R_FRONT
    for callback in list(doc.session_callbacks):  # what the job told the page
        doc.remove_next_tick_callback(callback)
        callback.callback()
    assert status.text == "40° exact lattice: done; exact front: " + _NO_4R_FRONT
    lattice = doc.get_model_by_name("lattice").data
    assert len(lattice["x"]) == 16
    exact = ftw.exact_areas(arm, ftw.symmetric_limits(arm, [45, 5, 45, 5]))
    pairs = set(zip(lattice["x"], lattice["y"], strict=True))
    assert (exact.A0 / exact.A0max, exact.AF / exact.A0) in pairs
    assert doc.get_model_by_name("exact_front").data["x"] == []


# ---------------------------------------------------------------------------------------------
# ftw explore from a shell: bad input, the server, Ctrl-C
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--port", "-1"], ["--port"]),
        (["--port", "70000"], ["--port"]),
        (["--port", "abc"], ["--port"]),
        (["--host", ""], ["--host"]),
        (["--host", "no.such.host.invalid"], ["--host"]),
        (["--host", "::1"], ["--host"]),
        (["--lower", "-10", "60", "60"], ["--upper"]),
        (["--dtheta", "10", "10"], ["--dtheta"]),
        (["--dtheta", "10", "10", "100"], ["--dtheta"]),
        (["--front", "missing.csv"], ["--front"]),
        (
            ["--robot", "planar4r", "--dtheta", "10", "10", "10", "10", "--front", "f3.csv"],
            ["--front", "3-joint"],
        ),  # noqa: E501
    ],
)
def test_bad_invocations(tmp_path, argv, names):
    (tmp_path / "f.csv").write_text("A0_over_A0max,AF_over_A0\n0.2,0.5\n", encoding="utf-8")
    three = "lower1,lower2,lower3,upper1,upper2,upper3,A0_over_A0max,AF_over_A0\n-9,-9,-9,9,9,9,0.2,0.5\n"
    (tmp_path / "f3.csv").write_text(three, encoding="utf-8")  # a front of another arm
    assert_user_error(run_ftw("explore", "--no-browser", *argv, timeout=60, cwd=tmp_path), *names)


def test_a_port_in_use_is_a_message():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        line = assert_user_error(run_ftw("explore", "--no-browser", "--port", port, timeout=60), "--port")
    assert f"{port} is in use" in line


def test_without_bokeh_the_message_says_what_to_install(tmp_path):
    code = (
        "import sys; sys.modules['bokeh.server.server'] = None\n"
        "from ftw.cli import main; main(['explore', '--no-browser'])"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=ftw_env()
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert err_lines(proc.stderr) == [
        'ftw: error: ftw explore: the explorer needs Bokeh: pip install "ftw[explore]"'
    ]


def test_serves_on_loopback_and_stops_on_ctrl_c():
    server = browser_helpers.Server("--no-lattice")
    try:
        with urllib.request.urlopen(server.url, timeout=30) as response:
            page = response.read().decode("utf-8")
        assert "Bokeh" in page and "ftw explore: pa10" in page
        time.sleep(0.5)
        start = time.monotonic()
        server.proc.send_signal(signal.SIGINT)
        code = server.proc.wait(timeout=10)
        seconds = time.monotonic() - start
    finally:
        err = server.stop()
    assert code == 130 and seconds < 3, (code, seconds, err)
    assert "Traceback" not in err
    lines = err_lines(err)
    assert lines[0].startswith("ftw explore: serving http://127.0.0.1:") and "this machine only" in lines[0]
    assert lines[-1] == "ftw: interrupted" and len(lines) == 2, err


# ---------------------------------------------------------------------------------------------
# In a real browser
# ---------------------------------------------------------------------------------------------


def _exact_af(*argv):
    run = run_ftw("area", "--method", "exact", "--json", *argv, timeout=120)
    assert run.code == 0, run.err
    return json.loads(run.out)["AF"]


@pytest.fixture
def browser(tmp_path):
    reason = browser_helpers.missing_browser()
    if reason:
        pytest.skip(reason)
    driver = browser_helpers.chromium(tmp_path / "chromium")
    try:
        yield driver
    finally:
        driver.quit()


def test_in_a_real_browser(browser, tmp_path):
    """Drag a slider in headless Chromium: the region and AF become those of ftw area --method exact."""
    from selenium.webdriver.common.action_chains import ActionChains

    model, wait = browser_helpers.model, browser_helpers.wait
    arm = ftw.preset("pa10")
    front = tmp_path / "front.csv"
    with open(front, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["A0_over_A0max", "AF_over_A0"])
        writer.writerows([[0.10, 0.60], [0.18, 0.25], [0.05, 0.95]])
    server = browser_helpers.Server("--dtheta", "24.4", "45.1", "40.9", "--front", front)
    try:
        browser_helpers.open_page(browser, server.url)
        start = model(browser, "numbers", "data")["value"]
        assert start[1] == _exact_af("--dtheta", "24.4", "45.1", "40.9")
        fill = model(browser, "W0_fill", "data")["xs"]

        # A real drag of q1's upper handle; symmetric mode moves the lower one with it.
        handles = browser.execute_script(browser_helpers.SLIDER_HANDLES)
        assert len(handles) == 6
        ActionChains(browser).click_and_hold(handles[1]).move_by_offset(40, 0).release().perform()
        wait(browser, "return Bokeh.documents[0].get_model_by_name('q1').value[1] > 30")
        # The server's echo makes the range symmetric again (the browser may see it a moment later).
        wait(browser, "const v = Bokeh.documents[0].get_model_by_name('q1').value; return v[0] == -v[1]")
        low, high = model(browser, "q1", "value")
        assert low == pytest.approx(-high, abs=1e-9) and high > 30
        wait(
            browser, f"return Bokeh.documents[0].get_model_by_name('numbers').data.value[0] !== {start[0]!r}"
        )
        time.sleep(0.5)  # the last of the drag's updates
        shown = model(browser, "numbers", "data")["value"]
        af = _exact_af("--dtheta", f"{high!r}", "45.1", "40.9")
        assert shown[1] == pytest.approx(af, rel=1e-12, abs=1e-15)
        assert f"{af:.6f}" in model(browser, "areas", "text")
        assert model(browser, "W0_fill", "data")["xs"] != fill
        assert len(model(browser, "exact_front", "data")["x"]) == 3

        # The lattice arrives from the worker process while the page stays live.
        wait(
            browser,
            "return Bokeh.documents[0].get_model_by_name('lattice').data.x.length == 2160",
            timeout=300,
        )
        # The status is its own model and may reach the page a moment after the points (CI saw
        # the points with the old status twice, under load): it must come to say done.
        status = "return Bokeh.documents[0].get_model_by_name('status').text"
        wait(browser, f"{status}.includes('5° exact lattice: done')", timeout=30)
        assert "5° exact lattice: done" in model(browser, "status", "text")

        # Redraws: asymmetric now (a click on the check box), q3's upper end moved 30 times.
        browser.execute_script(browser_helpers.CHECKBOX).click()
        wait(browser, "return Bokeh.documents[0].get_model_by_name('symmetric').active.length == 0")
        # Each move redraws (the speed itself is measured by benchmarks/bench.py explore).
        browser_helpers.redraw_times(browser, "q3", 49.1, [120.0 + (k % 10) * 1.5 for k in range(30)])
        assert model(browser, "q3", "value") == [49.1, 133.5]
        expected = ftw.exact_areas(arm, Limits.from_degrees(arm, [-high, 44.9, 49.1], [high, 135.1, 133.5]))
        assert model(browser, "numbers", "data")["value"][:2] == [expected.A0, expected.AF]

        # A typed value outside the physical range: a message on the page, nothing wrong drawn.
        browser.execute_script("Bokeh.documents[0].get_model_by_name('upper2').value = 170")
        message = wait(browser, "return Bokeh.documents[0].get_model_by_name('message').text")
        assert "joint 2" in message and "physical range [-143, 143]" in message
        assert model(browser, "curves", "data")["xs"] == []
    finally:
        err = server.stop(signal.SIGINT)
    assert server.proc.returncode == 130, err
    assert "Traceback" not in err


_CTRL_C_IN_A_CALLBACK = """
import os, signal, sys, time
import ftw
from ftw import explorer
from ftw.cli import _Stopped, _stop

signal.signal(signal.SIGINT, _stop)  # as the command line has it: raises its own exception


def on_start(url):
    import tornado.ioloop

    def busy():  # a redraw, say: the signal arrives while it runs
        os.kill(os.getpid(), signal.SIGINT)
        start = time.monotonic()
        while time.monotonic() - start < 1.0:
            pass

    tornado.ioloop.IOLoop.current().call_later(0.3, busy)


arm = ftw.preset("pa10")
try:
    explorer.serve(arm, port=0, open_browser=False, compute_background=False, on_start=on_start)
except _Stopped:
    sys.exit(130)
"""


def test_ctrl_c_during_a_redraw_stops_the_server():
    # Found by CI: the command line's signal handler raised inside a Bokeh callback, asyncio
    # caught the exception there (it lets only KeyboardInterrupt and SystemExit through), printed
    # a traceback, and the server kept running.
    proc = subprocess.run(
        [sys.executable, "-c", _CTRL_C_IN_A_CALLBACK],
        capture_output=True,
        text=True,
        env=ftw_env(),
        timeout=60,
        preexec_fn=as_from_a_terminal,
    )
    assert proc.returncode == 130, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "Exception in callback" not in proc.stderr, proc.stderr[-2000:]
