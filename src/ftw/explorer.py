"""The live explorer: artificial limits on sliders, W0 and WF redrawn from their exact boundaries.

``ftw explore`` serves it on 127.0.0.1; in Jupyter::

    from bokeh.io import output_notebook, show
    import ftw.explorer
    output_notebook()
    show(ftw.explorer.app(ftw.preset("pa10")))

Built on Bokeh (``pip install "ftw[explore]"``), the library made for interactive plots served
from Python: the page is Bokeh's own, every number on it is computed here, in Python.
:func:`explorer_view` is the one call behind a redraw (what the page shows, for given limits in
degrees), so everything the explorer prints can be had without a browser.
"""

from __future__ import annotations

import dataclasses
import math
import socket
import time

import numpy as np

from ftw._validation import FtwInputError, check_integer, n_joint_arm
from ftw.boundary import Boundary, BoundaryError, region_boundary
from ftw.robot import Arm, Limits

__all__ = ["LOOPBACK", "View", "app", "default_limits", "explorer_view", "free_port", "serve"]

_POINTS_PER_CURVE = 32  # corner curves; a circular arc gets one point per 3.75° it turns
_COLOURS = {"W0": "#4c78a8", "WF": "#f58518"}
LOOPBACK = ("127.0.0.1", "localhost")  # addresses reachable from this machine only


@dataclasses.dataclass
class View:
    """What the explorer shows for one design.

    Attributes
    ----------
    limits : Limits or None
        None when the controls give no valid limits (``message`` says why).
    areas : dict
        ``A0``, ``AF``, ``A1`` … ``An``, ``A0max``, ``A0/A0max``, ``AF/A0`` (m², NaN where not
        computed).
    regions : dict
        ``"W0"``, ``"WF"``: polygons, each a list of rings ((k, 2) arrays, metres): the outer
        loop first, then its holes.
    curves : list of dict
        One per boundary curve: ``region``, ``curve`` (its letter, as ``ftw boundary`` prints),
        ``condition`` (Tables II-III's words) and ``points`` ((k, 2) array).
    message : str
        Empty, or why something is not shown (an unresolved boundary, limits out of range).
    milliseconds : float
        Time spent computing the view.
    """

    limits: Limits | None
    areas: dict
    regions: dict
    curves: list
    message: str
    milliseconds: float


def explorer_view(arm: Arm, lower, upper, *, failures=None) -> View:
    """The exact regions, curves and areas for artificial limits [lower, upper] in degrees.

    Never raises for a bad design: limits outside the physical range, or a boundary that cannot
    be resolved, come back as ``message`` with nothing drawn for what is unknown.

    Examples
    --------
    >>> import ftw
    >>> arm = ftw.preset("pa10")
    >>> view = explorer_view(arm, [-24.4, 44.9, 49.1], [24.4, 135.1, 130.9])
    >>> round(view.areas["AF"], 6), view.message
    (0.222349, '')
    """
    from ftw._validation import check_arm
    from ftw.measure.exact import areas_from_boundaries, exact_a0max, exact_boundaries

    check_arm(arm)
    start = time.perf_counter()
    names = ["A0", "AF", *(f"A{j + 1}" for j in range(arm.n)), "A0max", "A0/A0max", "AF/A0"]
    areas = dict.fromkeys(names, math.nan)
    regions: dict = {"W0": [], "WF": []}
    curves: list = []

    def finish(limits, message=""):
        return View(limits, areas, regions, curves, message, 1000 * (time.perf_counter() - start))

    areas["A0max"] = exact_a0max(arm)  # the physical workspace: whatever the controls say
    try:
        limits = Limits.from_degrees(arm, lower, upper)
    except FtwInputError as error:
        return finish(None, str(error))
    try:
        if arm.tolerate > 1:
            parts = {"W0": region_boundary(arm, limits, "W0")}
            message = (
                f"WF and each A_S of {arm.tolerate} joints locking together take seconds a design, too "
                "slow to redraw live (W0 and A0 here are exact; ftw area --method exact gives the rest)"
            )
        else:
            parts = exact_boundaries(arm, limits, failures=failures)
            result = areas_from_boundaries(arm, parts)
            areas.update(AF=result.AF, A0max=result.A0max)
            areas.update({f"A{j + 1}": value for j, value in enumerate(result.Ai)})
            message = ""
    except (BoundaryError, FtwInputError) as error:
        # WF (or a Wi) unresolved, or no failure leaves the arm an area (2 joints): W0 alone is
        # still drawn and measured, when it resolves.
        message = f"unresolved design: {error}" if isinstance(error, BoundaryError) else str(error)
        try:
            parts = {"W0": region_boundary(arm, limits, "W0")}
        except BoundaryError:
            return finish(limits, message)
    areas["A0"] = parts["W0"].area
    if areas["A0max"] > 0:
        areas["A0/A0max"] = areas["A0"] / areas["A0max"]
    if areas["A0"] > 0 and math.isfinite(areas["AF"]):
        areas["AF/A0"] = areas["AF"] / areas["A0"]
    for name in ("W0", "WF"):
        if name in parts:
            regions[name], drawn = _drawing(parts[name])
            curves += drawn
    return finish(limits, message)


def _drawing(boundary: Boundary) -> tuple[list, list[dict]]:
    """The region's polygons (:func:`_polygons`) and its labelled curves, each curve sampled once."""
    sampled = [[_sampled(arc) for arc in loop] for loop in boundary.loops]
    rows = boundary.to_list()
    points = [p for loop in sampled for p in loop]  # in the order of boundary.arcs, as rows
    curves = [
        {"region": boundary.region, "curve": row["curve"], "condition": row["condition"], "points": p}
        for row, p in zip(rows, points, strict=True)
    ]
    return _polygons([np.concatenate(loop) for loop in sampled]), curves


def _sampled(arc) -> np.ndarray:
    """Points along a curve for drawing: about one per 3.75° of a circular arc (4 at least)."""
    if arc.kind != "arc":
        return arc.points(_POINTS_PER_CURVE)
    return arc.points(int(min(97, max(4, math.ceil(abs(arc.end - arc.start) / (math.pi / 48)) + 1))))


def _signed_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _polygons(rings) -> list[list[np.ndarray]]:
    """Closed rings as polygons with holes: counter-clockwise rings are outer, clockwise ones holes."""
    signed = [_signed_area(ring) for ring in rings]
    outer = [(ring, abs(a)) for ring, a in zip(rings, signed, strict=True) if a > 0]
    holes = [ring for ring, a in zip(rings, signed, strict=True) if a <= 0]
    polygons = [[ring] for ring, _ in outer]
    for hole in holes:
        probe = hole[len(hole) // 2]
        # The smallest outer loop around the hole holds it (loops never cross).
        around = [k for k, (ring, _) in enumerate(outer) if _contains(ring, probe)]
        if around:
            polygons[min(around, key=lambda k: outer[k][1])].append(hole)
        else:
            polygons.append([hole])  # a hole in no loop: drawn, never silently dropped
    return polygons


def _contains(ring: np.ndarray, point) -> bool:
    """Whether ``point`` lies inside the closed polygon ``ring`` (even-odd ray casting)."""
    x, y = ring[:, 0], ring[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    px, py = float(point[0]), float(point[1])
    straddles = (y > py) != (y2 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = x + (py - y) * (x2 - x) / (y2 - y)
    return bool(np.count_nonzero(straddles & (px < crossing)) % 2)


# ---------------------------------------------------------------------------------------------
# The Bokeh document
# ---------------------------------------------------------------------------------------------


def _joint_range(arm: Arm, j: int) -> tuple[float, float]:
    """The slider's span for joint j (degrees): the physical range, or a turn about θ* if none."""
    lo, hi = math.degrees(arm.lower[j]), math.degrees(arm.upper[j])
    nominal = math.degrees(arm.nominal[j])
    if not math.isfinite(lo) or not math.isfinite(hi) or hi - lo > 360:
        lo, hi = nominal - 180.0, nominal + 180.0
    return lo, hi


def default_limits(arm: Arm) -> Limits:
    """θ* ± 30° (less where a physical limit is nearer): where the explorer starts by default."""
    half = []
    for j in range(arm.n):
        lo, hi = _joint_range(arm, j)
        nominal = math.degrees(arm.nominal[j])
        half.append(max(0.0, min(30.0, nominal - lo, hi - nominal)))
    from ftw.robot import symmetric_limits

    return symmetric_limits(arm, half)


def _in_the_background() -> None:
    """Lower this worker's priority: the page's redraws come first on a machine of few cores."""
    import contextlib
    import os

    with contextlib.suppress(OSError, AttributeError):
        os.nice(10)


def lattice_step(arm: Arm) -> int | None:
    """The step (degrees) of the exact lattice the explorer draws for this arm, or None (none).

    The paper's 5° for 3R arms (2,160 designs, ~15 s on one core); 10° for 4R arms (625 designs of
    5° ... 45°, ~45 s: an exact 4R design costs tens of times a 3R one); none for other arms or for
    several joints locking at once (their exact areas take seconds to minutes a design, or do not resolve).
    """
    if arm.tolerate > 1 or not 3 <= arm.n <= 4:
        return None
    return 5 if arm.n == 3 else 10


def _lattice_job(arm: Arm, failures):
    """The exact lattice of :func:`lattice_step` (a SweepResult); run in the worker."""
    _in_the_background()
    if arm.n == 3:
        from ftw.ascent import lattice_front

        return lattice_front(arm, failures, workers=1)[2]
    from ftw.sweep import Lattice, sweep

    lattice = Lattice.for_arm(arm, step=lattice_step(arm))
    return sweep(arm, lattice, method="exact", failures=failures, workers=1)


def _front_job(arm: Arm, failures, points: int, lattice):
    """The exact Pareto front's (k, 2) ratios, seeded by the lattice already computed; in the worker."""
    _in_the_background()
    from ftw.ascent import exact_front

    return exact_front(arm, points=points, failures=failures, workers=1, lattice=lattice).objectives


class _Background:
    """The lattice and the exact front, computed once per server in one worker process.

    Results arrive on the executor's thread; every open page is told through its document's
    ``add_next_tick_callback`` (the one thread-safe Document method).  Pages leave the list when
    their session ends, so a job that outlives a closed tab finds nobody to tell.
    """

    def __init__(self, arm: Arm, failures, pool, front=None, front_points: int = 50):
        import threading

        self.arm, self.failures, self.pool, self.front_points = arm, failures, pool, front_points
        self.lattice = None  # (ratios (m, 2), Pareto mask) once done
        self.front = None if front is None else np.asarray(front, dtype=float)
        self.status = {"lattice": "computing", "front": "computing"}
        self.pages: set = set()
        self.lock = threading.Lock()
        if lattice_step(arm) is None:
            why = "single failures only" if arm.tolerate > 1 else "arms of 3 or 4 joints"
            self.status = dict.fromkeys(self.status, f"off ({why})")
            return
        if front is not None:
            self.status["front"] = "read from file"
        elif arm.n != 3:  # minutes of exact 4R evaluations: computed by ftw optimize, read with --front
            self.status["front"] = "off (more than 3 joints: --front FILE of ftw optimize --objective front)"
        if pool is None:
            self.status["lattice"] = "off"
            if front is None and arm.n == 3:
                self.status["front"] = "off"
            return
        pool.submit(_lattice_job, arm, failures).add_done_callback(self._lattice_done)

    def _lattice_done(self, future) -> None:
        from ftw.pareto import pareto_mask

        try:
            result = future.result()
        except BaseException as error:  # shown on the page, never a traceback in the terminal
            self._failed("lattice", error)
            if self.front is None:
                self._failed("front", error)
            return
        ratios = result.objectives
        ok = np.isfinite(ratios).all(axis=1)
        mask = np.zeros(len(ratios), dtype=bool)
        mask[ok] = pareto_mask(ratios[ok])
        self.lattice, self.status["lattice"] = (ratios, mask), "done"
        if self.front is None and self.arm.n == 3:
            try:
                job = self.pool.submit(_front_job, self.arm, self.failures, self.front_points, result)
            except RuntimeError as error:  # the server is stopping
                self._failed("front", error)
            else:
                job.add_done_callback(self._front_done)
        self._tell()

    def _front_done(self, future) -> None:
        try:
            self.front = np.asarray(future.result(), dtype=float)
        except BaseException as error:
            self._failed("front", error)
            return
        self.status["front"] = "done"
        self._tell()

    def _failed(self, kind, error) -> None:
        if isinstance(error, Exception):
            self.status[kind] = f"failed ({type(error).__name__}: {error})"
        else:
            self.status[kind] = "stopped"
        self._tell()

    def join(self, page) -> None:
        with self.lock:
            self.pages.add(page)

    def leave(self, page) -> None:
        with self.lock:
            self.pages.discard(page)

    def _tell(self) -> None:
        with self.lock:
            pages = list(self.pages)
        for page in pages:
            try:
                page.doc.add_next_tick_callback(page.show_background)
            except (RuntimeError, AttributeError):  # its session ended meanwhile
                self.leave(page)


def app(arm: Arm, limits=None, *, failures=None, pool=None, front=None, front_points: int = 50):
    """The explorer as a Bokeh application handler: ``modify_doc(doc)``.

    Parameters
    ----------
    arm : Arm
    limits : Limits, optional
        Where the controls start (default :func:`default_limits`).
    failures : sequence of int, optional, keyword-only
    pool : concurrent.futures.Executor, optional, keyword-only
        Where the exact lattice (:func:`lattice_step`) and the exact front are computed for the Pareto plot (a
        process pool keeps the page responsive); without one, the plot shows the design only.
    front : (k, 2) array, optional, keyword-only
        An exact front (A0/A0max, AF/A0) to draw instead of computing one
        (``ftw.ascent.read_front(path, arm).objectives``).
    """
    from ftw.membership import failure_set

    failures = failure_set(arm, failures)
    start = default_limits(arm) if limits is None else limits
    if start.arm.n != arm.n:
        raise FtwInputError("limits", f"limits for {start.arm.n} joints given for {n_joint_arm(arm.n)}")
    background = _Background(arm, failures, pool, front, front_points)
    from ftw.measure.exact import exact_a0max

    exact_a0max(arm)  # cached per arm: the first page's redraw does not pay for it

    def modify_doc(doc):
        _Page(arm, start, failures, background).attach(doc)

    return modify_doc


class _Page:
    """One browser session's models and callbacks."""

    def __init__(self, arm, limits, failures, background):
        self.arm, self.failures, self.background = arm, failures, background
        step = lattice_step(arm)
        self._step_text = f"{step}°" if step else "no"
        self.nominal = [float(v) for v in np.degrees(arm.nominal)]
        self.lower = [round(v, 9) for v in np.degrees(limits.lower).tolist()]
        self.upper = [round(v, 9) for v in np.degrees(limits.upper).tolist()]
        self.busy = False
        self.pending = False
        self.from_browser: dict = {}  # per slider, the last value its browser sent

    # -- building ---------------------------------------------------------------------------
    def attach(self, doc):
        from bokeh.layouts import column, row

        self.doc = doc
        controls = self._controls()
        workspace = self._workspace()
        pareto = self._pareto()
        self.areas_div, self.message_div, self.status_div = self._text()
        doc.title = f"ftw explore: {self.arm.name}"
        doc.add_root(
            row(
                column(*controls, self.areas_div, self.message_div, self.status_div, width=420),
                column(workspace, pareto),
                name="layout",
            )
        )
        doc.add_root(self.numbers)  # not drawn: the exact numbers, for scripts driving the page
        self.refresh()
        self.background.join(self)
        doc.on_session_destroyed(lambda context: self.background.leave(self))
        self.show_background()

    def _controls(self):
        from bokeh.layouts import row
        from bokeh.models import CheckboxGroup, Div, NumericInput, RangeSlider

        symmetric = Limits.from_degrees(self.arm, self.lower, self.upper).dtheta is not None
        self.symmetric = CheckboxGroup(
            labels=["symmetric about θ*"], active=[0] if symmetric else [], name="symmetric"
        )
        self.symmetric.on_change("active", lambda attr, old, new: self._symmetric_toggled())
        widgets = [
            Div(text=f"<b>{self.arm.name}</b>: {self.arm.n} joints; artificial limits (deg), θ* marked"),
            self.symmetric,
        ]
        self.sliders, self.inputs = [], []
        for j in range(self.arm.n):
            lo, hi = _joint_range(self.arm, j)
            fixed = hi <= lo  # a joint that cannot move: its slider only shows where it is
            slider = RangeSlider(
                start=lo - fixed,
                end=hi + fixed,
                disabled=fixed,
                value=(self.lower[j], self.upper[j]),
                step=0.1,
                title=f"q{j + 1}  (θ* = {self.nominal[j]:g}°, physical [{lo:g}, {hi:g}])",
                name=f"q{j + 1}",
                width=400,
            )
            slider.on_change("value", lambda attr, old, new, j=j: self._slid(j, old, new))
            low = NumericInput(
                value=self.lower[j], mode="float", title=f"a̲{j + 1}", name=f"lower{j + 1}", width=120
            )
            high = NumericInput(
                value=self.upper[j], mode="float", title=f"ā{j + 1}", name=f"upper{j + 1}", width=120
            )
            low.on_change("value", lambda attr, old, new, j=j: self._typed(j, 0, new))
            high.on_change("value", lambda attr, old, new, j=j: self._typed(j, 1, new))
            self.sliders.append(slider)
            self.inputs.append((low, high))
            widgets += [slider, row(low, high)]
        return widgets

    def _workspace(self):
        from bokeh.models import ColumnDataSource, HoverTool, LabelSet
        from bokeh.plotting import figure

        reach = float(np.sum(self.arm.links)) * 1.08
        plot = figure(
            width=600,
            height=470,
            match_aspect=True,
            x_range=(-reach, reach),
            y_range=(-reach, reach),
            title="W0 (blue) and WF (orange), exact boundaries; hover a curve for its condition",
            tools="pan,wheel_zoom,box_zoom,reset,save",
            name="workspace",
        )
        self.fill = {}
        for name in ("W0", "WF"):
            source = ColumnDataSource({"xs": [], "ys": []}, name=f"{name}_fill")
            plot.multi_polygons(
                "xs", "ys", source=source, fill_color=_COLOURS[name], fill_alpha=0.25, line_alpha=0.0
            )
            self.fill[name] = source
        # One source for the curves and their labels (x, y: the label at the curve's middle).
        self.curve_source = ColumnDataSource(
            {
                "xs": [],
                "ys": [],
                "region": [],
                "curve": [],
                "condition": [],
                "colour": [],
                "x": [],
                "y": [],
                "text": [],
            },
            name="curves",
        )
        lines = plot.multi_line("xs", "ys", source=self.curve_source, line_color="colour", line_width=2.5)
        plot.add_tools(
            HoverTool(
                renderers=[lines],
                tooltips=[("region", "@region"), ("curve", "@curve"), ("condition", "@condition")],
                line_policy="nearest",
            )
        )
        plot.add_layout(
            LabelSet(
                x="x",
                y="y",
                text="text",
                source=self.curve_source,
                text_color="colour",
                text_font_size="9pt",
                x_offset=3,
                y_offset=3,
            )
        )
        angles = np.cumsum(self.arm.nominal)
        joints = np.concatenate([[0j], np.cumsum(self.arm.links * np.exp(1j * angles))])
        plot.line(joints.real, joints.imag, line_width=5, line_color="#333333", legend_label="arm at θ*")
        plot.scatter(joints.real[:-1], joints.imag[:-1], size=9, fill_color="white", line_color="black")
        plot.scatter(joints.real[-1:], joints.imag[-1:], size=9, marker="square", color="#d62728")
        plot.xaxis.axis_label, plot.yaxis.axis_label = "x1 (m)", "x2 (m)"
        plot.legend.location = "top_left"
        return plot

    def _pareto(self):
        from bokeh.models import ColumnDataSource
        from bokeh.plotting import figure

        plot = figure(
            width=600,
            height=270,
            title=f"Trade-off (Fig. 3): {self._step_text} exact lattice (grey), its front (black), "
            "exact front (orange)",
            x_axis_label="A0 / A0max",
            x_range=(0, 1),
            y_range=(0, 1.05),
            y_axis_label="AF / A0",
            tools="pan,wheel_zoom,box_zoom,reset,save",
            name="pareto",
        )
        self.lattice_source = ColumnDataSource({"x": [], "y": []}, name="lattice")
        self.lattice_front_source = ColumnDataSource({"x": [], "y": []}, name="lattice_front")
        self.front_source = ColumnDataSource({"x": [], "y": []}, name="exact_front")
        self.design_source = ColumnDataSource({"x": [], "y": []}, name="design")
        plot.scatter("x", "y", source=self.lattice_source, size=3, color="#aaaaaa")
        plot.line("x", "y", source=self.lattice_front_source, color="black", line_width=1.5)
        plot.line("x", "y", source=self.front_source, color=_COLOURS["WF"], line_width=2.5)
        plot.scatter("x", "y", source=self.design_source, size=14, marker="star", color="#d62728")
        return plot

    def _text(self):
        from bokeh.models import ColumnDataSource, Div

        self.numbers = ColumnDataSource({"name": [], "value": []}, name="numbers")
        areas = Div(text="", name="areas", width=400)
        message = Div(text="", name="message", width=400, styles={"color": "#b00020"})
        self.status_div = Div(text="", name="status", width=400)
        return areas, message, self.status_div

    # -- callbacks ---------------------------------------------------------------------------
    def _slid(self, j, old, new):
        if self.busy:
            return
        lower, upper = float(new[0]), float(new[1])
        if not (math.isfinite(lower) and math.isfinite(upper)):
            self.message_text(f"q{j + 1}: the slider sent {new!r}, not two finite angles; ignored")
            return
        last = self.from_browser.get(j, old)  # what the browser had: it may not have our echo yet
        self.from_browser[j] = (lower, upper)
        if self.symmetric.active:
            moved_lower = abs(lower - float(last[0])) >= abs(upper - float(last[1]))
            half = self.nominal[j] - lower if moved_lower else upper - self.nominal[j]
            lower, upper = self._symmetric(j, half)
        self._set(j, lower, upper)

    def _typed(self, j, end, value):
        if self.busy:
            return
        box = f"{'a̲' if end == 0 else 'ā'}{j + 1}"
        if value is None or not math.isfinite(float(value)):
            self.message_text(f"{box}: type a finite number of degrees, got {value!r}")
            return
        lower, upper = self.lower[j], self.upper[j]
        if end == 0:
            lower = float(value)
        else:
            upper = float(value)
        if self.symmetric.active:
            half = (self.nominal[j] - lower) if end == 0 else (upper - self.nominal[j])
            lower, upper = self.nominal[j] - half, self.nominal[j] + half
        self._set(j, lower, upper)

    def _symmetric_toggled(self):
        if not self.symmetric.active:
            return
        for j in range(self.arm.n):
            nominal = self.nominal[j]
            self._set(j, *self._symmetric(j, min(nominal - self.lower[j], self.upper[j] - nominal)))

    def _symmetric(self, j, half):
        """θ*_j ± half, the half-width kept within 0 and the slider's span on both sides."""
        lo, hi = _joint_range(self.arm, j)
        nominal = self.nominal[j]
        half = max(0.0, min(half, nominal - lo, hi - nominal))
        return nominal - half, nominal + half

    def _set(self, j, lower, upper):
        self.lower[j], self.upper[j] = round(float(lower), 9), round(float(upper), 9)
        self._show_controls(j)
        self.schedule()

    def _show_controls(self, j):
        self.busy = True
        try:
            lo, hi = _joint_range(self.arm, j)
            inside = lo <= self.lower[j] <= self.upper[j] <= hi
            if inside:
                self.sliders[j].value = (self.lower[j], self.upper[j])
            self.inputs[j][0].value = self.lower[j]
            self.inputs[j][1].value = self.upper[j]
        finally:
            self.busy = False

    def schedule(self):
        """Redraw at the next tick, once, with the latest values (a drag sends many)."""
        if not self.pending:
            self.pending = True
            self.doc.add_next_tick_callback(self._tick)

    def _tick(self):
        self.pending = False
        self.refresh()

    def message_text(self, text):
        self.message_div.text = _escape(text)

    def refresh(self):
        view = explorer_view(self.arm, self.lower, self.upper, failures=self.failures)
        # One message to the browser for the whole redraw, not one per changed model.
        self.doc.hold("combine")
        try:
            self._show(view)
        finally:
            self.doc.unhold()

    def _show(self, view):
        for name, polygons in view.regions.items():
            self.fill[name].data = {
                "xs": [[[_rounded(ring[:, 0]) for ring in polygon] for polygon in polygons]],
                "ys": [[[_rounded(ring[:, 1]) for ring in polygon] for polygon in polygons]],
            }
        curves = view.curves
        middles = [c["points"][len(c["points"]) // 2] for c in curves]
        self.curve_source.data = {
            "xs": [_rounded(c["points"][:, 0]) for c in curves],
            "ys": [_rounded(c["points"][:, 1]) for c in curves],
            "region": [c["region"] for c in curves],
            "curve": [c["curve"] for c in curves],
            "condition": [c["condition"] for c in curves],
            "colour": [_COLOURS[c["region"]] for c in curves],
            "x": [float(m[0]) for m in middles],
            "y": [float(m[1]) for m in middles],
            "text": [f"{c['region']} {c['curve']}" for c in curves],
        }
        names = list(view.areas)
        self.numbers.data = {"name": names, "value": [view.areas[k] for k in names]}
        self.areas_div.text = _areas_html(view)
        self.message_text(view.message)
        ratio = view.areas["A0/A0max"], view.areas["AF/A0"]
        finite = all(math.isfinite(v) for v in ratio)
        self.design_source.data = {"x": [ratio[0]] if finite else [], "y": [ratio[1]] if finite else []}

    # -- the Pareto plot's background work ------------------------------------------------------
    def _status(self):
        status = self.background.status
        self.status_div.text = _escape(
            f"{self._step_text} exact lattice: {status['lattice']}; exact front: {status['front']}"
        )

    def show_background(self):
        """Draw whatever the background jobs have produced so far (and their status), in one message."""
        self.doc.hold("combine")
        try:
            self._show_background()
        finally:
            self.doc.unhold()

    def _show_background(self):
        background = self.background
        if background.lattice is not None:
            ratios, mask = background.lattice
            front = ratios[mask]
            front = front[np.argsort(front[:, 0])]
            self.lattice_source.data = {"x": ratios[:, 0].tolist(), "y": ratios[:, 1].tolist()}
            self.lattice_front_source.data = {"x": front[:, 0].tolist(), "y": front[:, 1].tolist()}
        if background.front is not None:
            front = background.front[np.argsort(background.front[:, 0])]
            self.front_source.data = {"x": front[:, 0].tolist(), "y": front[:, 1].tolist()}
        self._status()


def _rounded(values) -> list[float]:
    """Drawing coordinates as a plain list, to 0.1 µm.

    Plain JSON, not a binary frame per array: a redraw has a hundred small arrays.
    """
    return np.round(values, 7).tolist()


def _escape(text: str) -> str:
    import html

    return html.escape(str(text))


def _areas_html(view: View) -> str:
    rows = []
    for name, value in view.areas.items():
        unit = "" if "/" in name else " m²"
        shown = "—" if not math.isfinite(value) else f"{value:.6f}{unit}"
        rows.append(f"<tr><td>{_escape(name)}</td><td style='text-align:right'>{shown}</td></tr>")
    return (
        "<table style='font-family:monospace'>"
        + "".join(rows)
        + f"</table><small>exact, computed in {view.milliseconds:.1f} ms</small>"
    )


# ---------------------------------------------------------------------------------------------
# Serving
# ---------------------------------------------------------------------------------------------


def free_port(address: str = "127.0.0.1") -> int:
    """A port free on ``address`` now (the OS picks it)."""
    family = socket.AF_INET6 if ":" in address else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.bind((address, 0))
        return probe.getsockname()[1]


def serve(
    arm: Arm,
    limits=None,
    *,
    failures=None,
    port: int = 5006,
    address: str = "127.0.0.1",
    open_browser: bool = True,
    front=None,
    compute_background: bool = True,
    on_start=None,
) -> None:
    """Serve the explorer until interrupted (Ctrl-C).

    Parameters
    ----------
    port : int
        0 picks a free port.
    address : str
        The interface to listen on; 127.0.0.1 (this machine only) by default.
    on_start : callable(url), optional
        Called once the server listens (``ftw explore`` prints the URL there).
    compute_background : bool
        Compute the exact lattice (5°; 10° for 4R arms) and the exact front in a worker process
        for the Pareto plot.
    """
    from ftw._compat import import_uninterrupted, signals_held

    try:
        Server = import_uninterrupted("bokeh.server.server").Server
    except ImportError:
        raise FtwInputError("ftw explore", 'the explorer needs Bokeh: pip install "ftw[explore]"') from None
    port = check_integer(port, "port", minimum=0, maximum=65535)
    if not isinstance(address, str) or not address.strip():
        raise FtwInputError("host", "expected an address such as 127.0.0.1")
    if ":" in address:
        raise FtwInputError(
            "host",
            f"{address}: the explorer's server (Bokeh) takes IPv4 addresses and names only; use 127.0.0.1",
        )
    if port == 0:
        try:
            port = free_port(address)
        except OSError as error:
            raise FtwInputError("host", f"cannot listen on {address}: {error.strerror or error}") from None
    from ftw._pool import worker_pool
    from ftw.membership import load_kernel

    load_kernel(arm)  # every redraw is an exact design: the compiled kernel from the first one
    with worker_pool(1) as pool:
        handler = app(arm, limits, failures=failures, pool=pool if compute_background else None, front=front)
        shown = address
        origins = [f"{shown}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"]
        if address not in LOOPBACK:
            origins.append(f"*:{port}")  # reachable from elsewhere, as the user asked: any page origin
        try:
            server = Server(
                {"/": handler}, port=port, address=address, allow_websocket_origin=origins, num_procs=1
            )
        except OSError as error:
            import errno

            if error.errno == errno.EADDRINUSE:
                raise FtwInputError(
                    "port", f"{port} is in use on {address}; choose another, or --port 0 for any free port"
                ) from None
            raise FtwInputError(
                "host", f"cannot listen on {address}:{port}: {error.strerror or error}"
            ) from None
        server.start()
        url = f"http://{shown}:{port}/"
        if on_start is not None:
            on_start(url)
        if open_browser:
            import webbrowser

            server.io_loop.add_callback(lambda: webbrowser.open(url))
        # A signal handler that raises would raise inside whatever callback runs (a redraw), where
        # asyncio catches every exception but KeyboardInterrupt and SystemExit: it printed a
        # traceback and the server kept running.  Held, a signal only stops the loop.
        loop = server.io_loop
        with signals_held(on_first=lambda: loop.asyncio_loop.call_soon_threadsafe(loop.stop)):
            try:
                loop.start()
            finally:
                server.stop()
