"""Reproduce the paper: Figs. 1-6 and Tables I-III, a side-by-side comparison, one HTML report.

:func:`reproduce` writes into a folder: ``fig1_arm`` ... ``fig6_wf`` (PNG and SVG), ``table1.md`` /
``.csv``, ``table2.md`` / ``.csv`` (W0's curves), ``table3.md`` / ``.csv`` (WF's curves),
``comparison.md`` (the paper's numbers beside ftw's, each difference explained) and ``report.html``
(everything in one self-contained file; hovering a design of the Pareto plot shows its Δθ and
areas).  The grid sweep of Figs. 2-3 is cached as ``sweep.csv`` and reused when present.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import math
from pathlib import Path

import numpy as np

from ftw._io import OutputGuard, check_output_folder, config_key
from ftw._validation import FtwInputError, check_arm, check_callback, check_integer
from ftw.ascent import FRONT_ALGORITHM, exact_front, read_front
from ftw.measure.exact import exact_areas, exact_boundaries
from ftw.measure.grid import grid_areas
from ftw.robot import Arm, symmetric_limits
from ftw.structure import PAPER_SEGMENT, boundary_changes
from ftw.sweep import read_sweep, sweep

__all__ = ["PAPER_TABLE_I", "reproduce"]

PAPER_TABLE_I = {
    "P1": ([23.3, 44.2, 39.9], 0.9408, 0.2333, 0.1729, 0.2480),
    "P2": ([24.4, 45.1, 40.9], 0.9932, 0.2223, 0.1826, 0.2239),
    "P3": ([29.9, 50.6, 46.8], 1.3030, 0.1600, 0.2395, 0.1228),
}

_EXPLAIN = {
    "A0": "agrees to every printed digit",
    "AF": "differs in the last digit: the curves bounding WF change between P1 and P3 (see the "
    "Sec. IV check), while the paper used Table III's curves, found at P2, for all three points",
    "A0/A0max": "ftw's exact A0max is {a0max:.6f} m²; Table I implies about 5.44 m²",
    "AF/A0": "follows from A0 and AF",
}


def _markdown(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _sections_markdown(sections) -> str:
    """Markdown of ``(level, heading, paragraphs, table)`` sections; ``table`` is (header, rows) or None."""
    parts = []
    for level, heading, paragraphs, table in sections:
        parts.append("#" * level + f" {heading}\n")
        parts += [f"{paragraph}\n" for paragraph in paragraphs]
        if table is not None:
            parts.append(_markdown(*table))
    return "\n".join(parts)


def _sections_html(sections) -> str:
    """The same sections as :func:`_sections_markdown`, as HTML (headings one level down)."""
    parts = []
    for level, heading, paragraphs, table in sections:
        tag = f"h{min(level + 1, 6)}"
        parts.append(f"<{tag}>{html.escape(heading)}</{tag}>")
        parts += [f"<p>{html.escape(paragraph)}</p>" for paragraph in paragraphs]
        if table is not None:
            header, rows = table
            parts.append("<table><tr>" + "".join(f"<th>{html.escape(str(c))}</th>" for c in header) + "</tr>")
            for row in rows:
                parts.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>")
            parts.append("</table>")
    return "".join(parts)


def _write_table(folder: Path, stem: str, title: str, header, rows, guard) -> list[Path]:
    with guard.write(folder / f"{stem}.md") as file:
        file.write(f"# {title}\n\n" + _markdown(header, rows))
    with guard.write(folder / f"{stem}.csv", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(header)
        writer.writerows(rows)
    return [folder / f"{stem}.md", folder / f"{stem}.csv"]


def _curve_rows(boundary):
    rows = []
    for arc in boundary.to_list():
        cells = []
        for j in (1, 2, 3):
            if arc["joint"] == j:
                cells.append(f"{arc['from']:.3f} to {arc['to']:.3f}")
            else:
                cells.append(f"{arc['fixed'][str(j)]:.3f}")
        rows.append([arc["curve"], *cells, arc["condition"], f"{arc['area']:.6f}"])
    return rows


def _nice_ticks(high: float, most: int = 8) -> tuple[np.ndarray, int]:
    """Round ticks 0, s, 2s, ... up to ``high`` with s = 1, 2 or 5 × 10^k (at most ``most`` of them).

    Returns the ticks and the decimals that print them exactly.

    Examples
    --------
    >>> _nice_ticks(0.2975)
    (array([0.  , 0.05, 0.1 , 0.15, 0.2 , 0.25]), 2)
    """
    if not high > 0 or not np.isfinite(high):
        return np.array([0.0]), 0
    raw = high / (most - 1)
    exponent = math.floor(math.log10(raw))
    for multiple in (1, 2, 5, 10):
        if multiple * 10.0**exponent >= raw * (1 - 1e-12):
            break
    if multiple == 10:
        multiple, exponent = 1, exponent + 1
    step = multiple * 10.0**exponent
    decimals = max(0, -exponent)
    count = math.floor(high / step * (1 + 1e-12)) + 1
    return np.round(np.arange(count) * step, decimals), decimals


def _pareto_svg(result) -> str:
    """An SVG scatter of Fig. 3 whose points carry <title> tooltips: hover shows Δθ and areas."""
    width, height, pad = 640, 440, 50
    x, y = result.objectives[:, 0], result.objectives[:, 1]
    right = max(x.max(), 1e-9) * 1.05  # the x axis runs from 0 to here
    sx = lambda v: pad + (v - 0) / right * (width - 2 * pad)  # noqa: E731
    sy = lambda v: height - pad - v / 1.05 * (height - 2 * pad)  # noqa: E731
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-size="12">',
        f'<rect width="{width}" height="{height}" fill="white"/>',
        f'<line x1="{pad}" y1="{height - pad}" x2="{width - pad}" y2="{height - pad}" stroke="black"/>',
        f'<line x1="{pad}" y1="{pad}" x2="{pad}" y2="{height - pad}" stroke="black"/>',
        f'<text x="{width / 2}" y="{height - 12}" text-anchor="middle">A0/A0max</text>',
        f'<text x="14" y="{height / 2}" transform="rotate(-90 14 {height / 2})" '
        'text-anchor="middle">AF/A0</text>',
    ]
    for tick in np.linspace(0, 1, 6):
        parts.append(f'<text x="{pad - 6}" y="{sy(tick) + 4:.1f}" text-anchor="end">{tick:.1f}</text>')
    ticks, decimals = _nice_ticks(right)
    for tick in ticks:
        parts.append(
            f'<text class="xtick" x="{sx(tick):.1f}" y="{height - pad + 16}" '
            f'text-anchor="middle">{tick:.{decimals}f}</text>'
        )
    order = np.argsort(result.pareto)  # Pareto points last, on top
    for k in order:
        d, a = result.designs[k], result.areas[k]
        tip = (
            f"Δθ = [{d[0]:g}, {d[1]:g}, {d[2]:g}] deg; A0 = {a[0]:.4f}, AF = {a[1]:.4f} m²; "
            f"A0/A0max = {x[k]:.4f}, AF/A0 = {y[k]:.4f}" + (" (Pareto optimal)" if result.pareto[k] else "")
        )
        colour, size = ("red", 4.5) if result.pareto[k] else ("#777", 2.2)
        parts.append(
            f'<circle class="{"pareto" if result.pareto[k] else "design"}" cx="{sx(x[k]):.1f}" '
            f'cy="{sy(y[k]):.1f}" r="{size}" fill="{colour}"><title>{html.escape(tip)}</title></circle>'
        )
    parts.append("</svg>")
    return "".join(parts)


def _front_section(front, lattice) -> tuple:
    """The comparison's section on the exact front (ftw.exact_front) beside the lattice's front."""
    from ftw.optimize import hypervolume

    if front is None:
        return (2, "The exact Pareto front", ["Not computed (front_points=0)."], None)
    ratios = lattice.objectives
    ok = lattice.pareto & np.isfinite(ratios).all(axis=1)
    paragraph = (
        f"{len(front.A0)} designs by the ε-constraint method on exact areas and exact gradients "
        f"(ftw.exact_front; Fig. 7): hypervolume of (A0/A0max, AF/A0) {front.hypervolume:.6f}, beside "
        f"{hypervolume(ratios[ok]):.6f} for the Pareto designs of Fig. 3's lattice "
        f"({len(lattice.designs)} designs, {lattice.meta.get('method', 'grid')} areas). The front "
        "holds the solves' designs and the exact 5° lattice designs no solve beat; its staircase "
        "hypervolume counts only the area its points dominate, so a finer lattice can exceed it "
        "(docs/exact-gradients.md)."
    )
    columns = front.columns()
    names = [k for k in columns if k.startswith("d")] or [
        k for k in columns if k.startswith(("lower", "upper"))
    ]
    header = [*names, "A0", "AF", "A0/A0max", "AF/A0"]
    rows = [
        [*(f"{columns[k][i]:.4f}" for k in names)]
        + [f"{columns[k][i]:.6f}" for k in ("A0", "AF", "A0_over_A0max", "AF_over_A0")]
        for i in range(len(front.A0))
    ]
    return (2, "The exact Pareto front", [paragraph], (header, rows))


def _png_base64(path: Path) -> str:
    return base64.b64encode(path.read_bytes()).decode("ascii")


_FIGURES = [
    "fig1_arm",
    "fig2_tradeoff",
    "fig3_tradeoff_normalised",
    "fig4_pareto_segment",
    "fig5_w0",
    "fig6_wf",
    "fig7_exact_front",
]
_OUTPUTS = [
    *[f"{stem}{suffix}" for stem in _FIGURES for suffix in (".png", ".svg")],
    *[f"table{k}{suffix}" for k in (1, 2, 3) for suffix in (".md", ".csv")],
    "comparison.md",
    "report.html",
]


def reproduce(
    folder,
    *,
    arm: Arm | None = None,
    resolution: int = 400,
    samples: int = 41,
    progress=None,
    force: bool = False,
    front_points: int = 50,
) -> list[Path]:
    """Regenerate every figure and table of the paper into ``folder`` (see the module docstring).

    Parameters
    ----------
    folder : str or Path
        Where to write; created if missing.
    arm : Arm, optional, keyword-only
        Default the paper's ``pa10``.
    resolution : int, keyword-only
        Grid of the Figs. 2-3 sweep (cached as ``folder/sweep.csv`` and reused by a later run
        with the same settings).
    samples : int, keyword-only
        Designs sampled along the Sec. IV path.
    progress : callable(str), optional, keyword-only
    force : bool, keyword-only
        Replace files in ``folder`` that ftw did not write with these settings (otherwise such
        a file stops the run before any work, with a message naming it).
    front_points : int, keyword-only
        Points of the exact Pareto front drawn over Fig. 3 (``fig7_exact_front``; cached as
        ``folder/exact_front.csv``); 0 leaves the front out.  50 points take about 100 s.

    Returns
    -------
    list of Path
        The paths written.
    """
    import matplotlib.pyplot as plt

    from ftw import figures
    from ftw.robot import preset
    from ftw.sweep import sweep_key

    arm = preset("pa10") if arm is None else check_arm(arm)
    front_points = check_integer(front_points, "front_points", minimum=0, maximum=2000)
    check_callback(progress, "progress", "a function of a line of text")
    check_output_folder(folder, "out")
    folder = Path(folder)
    guard = OutputGuard(config_key(["reproduce", arm.to_dict(), resolution, samples]), force=force)
    guard.check(*[folder / name for name in _OUTPUTS])
    cache = folder / "sweep.csv"
    cached = OutputGuard(sweep_key(arm, resolution=resolution), force=force)
    reuse = cached.owned(cache) and cached.owned(cache.with_suffix(".json"))
    if not reuse:
        cached.check(cache, cache.with_suffix(".json"))
    front_file = folder / "exact_front.csv"
    front_guard = OutputGuard(
        config_key(["exact_front", arm.to_dict(), front_points, FRONT_ALGORITHM]), force=force
    )
    reuse_front = bool(front_points) and front_guard.owned(front_file)
    if front_points and not reuse_front:
        front_guard.check(front_file)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise FtwInputError("out", f"cannot create {folder} ({error.strerror})") from None
    written = []

    def step(message):
        if progress:
            progress(message)

    step("Fig. 1")
    artists = figures.plot_arm(arm)
    written += figures.save_figure(artists["ax"].figure, folder / "fig1_arm", guard=guard)
    plt.close(artists["ax"].figure)

    if reuse:
        result = read_sweep(cache)
    else:
        step(f"sweep of {2160} designs at resolution {resolution}")
        result = sweep(arm, resolution=resolution, out=cache, force=force)
        written += result.paths
    step("Figs. 2-3")
    written += figures.sweep_figures(result, folder, guard=guard)

    front = None
    if front_points:
        step(f"the exact Pareto front, {front_points} points (exact areas and gradients)")
        if reuse_front:
            front = read_front(front_file, arm, argument="out")
        else:
            front = exact_front(arm, points=front_points)
            with front_guard.write(front_file) as file:
                file.write(front.to_csv())
            written.append(front_file)
        artists = figures.plot_exact_front(front, lattice=result)
        written += figures.save_figure(artists["ax"].figure, folder / "fig7_exact_front", guard=guard)
        plt.close(artists["ax"].figure)

    step("Sec. IV check and Fig. 4")
    report = boundary_changes(arm, PAPER_SEGMENT, samples=samples)
    artists = figures.plot_segment(report, sweep=result)
    written += figures.save_figure(artists["ax"].figure, folder / "fig4_pareto_segment", guard=guard)
    plt.close(artists["ax"].figure)

    step("Figs. 5-6, Tables I-III")
    p2 = PAPER_TABLE_I["P2"][0]
    written += figures.paper_boundary_figures(arm, p2, folder, guard=guard)
    parts = exact_boundaries(arm, symmetric_limits(arm, p2))
    header = ["curve", "θ1 (deg)", "θ2 (deg)", "θ3 (deg)", "condition satisfied", "Green's term (m²)"]
    written += _write_table(
        folder, "table2", f"Table II: boundaries of W0 for Δθ = {p2}", header, _curve_rows(parts["W0"]), guard
    )
    written += _write_table(
        folder,
        "table3",
        f"Table III: boundaries of WF for Δθ = {p2}",
        header,
        _curve_rows(parts["WF"]),
        guard,
    )

    rows, comparison = [], []
    for name, (dtheta, a0, af, r1, r2) in PAPER_TABLE_I.items():
        exact = exact_areas(arm, symmetric_limits(arm, dtheta), boundaries=False)
        grid = grid_areas(arm, symmetric_limits(arm, dtheta), resolution=resolution)
        rows.append(
            [
                name,
                dtheta,
                f"{exact.A0:.4f}",
                f"{exact.AF:.4f}",
                f"{exact.A0_over_A0max:.4f}",
                f"{exact.AF_over_A0:.4f}",
                f"{grid.A0:.4f} ± {grid.errors['A0']:.4f}",
                f"{grid.AF:.4f} ± {grid.errors['AF']:.4f}",
            ]
        )
        for label, paper, ours in (
            ("A0", a0, exact.A0),
            ("AF", af, exact.AF),
            ("A0/A0max", r1, exact.A0_over_A0max),
            ("AF/A0", r2, exact.AF_over_A0),
        ):
            same = f"{ours:.4f}" == f"{paper:.4f}"
            why = "agrees to every printed digit" if same else _EXPLAIN[label].format(a0max=exact.A0max)
            comparison.append([name, label, f"{paper:.4f}", f"{ours:.6f}", f"{ours - paper:+.6f}", why])
    written += _write_table(
        folder,
        "table1",
        "Table I, recomputed (exact; grid ± its error bound)",
        [
            "point",
            "Δθ (deg)",
            "A0",
            "AF",
            "A0/A0max",
            "AF/A0",
            f"A0 grid {resolution}²",
            f"AF grid {resolution}²",
        ],
        rows,
        guard,
    )
    changes = [
        [
            c.region,
            ", ".join(f"{v:.4f}" for v in c.after),
            "; ".join(c.appeared) or "-",
            "; ".join(c.vanished) or "-",
        ]
        for c in report.changes
    ]
    # One structured source for comparison.md and report.html, so that the two cannot drift apart.
    sections = [
        (
            1,
            "The paper's numbers beside ftw's",
            [],
            (["point", "quantity", "paper", "ftw (exact)", "difference", "why"], comparison),
        ),
        (
            2,
            "Sec. IV: do the boundary curves hold from P1 to P3?",
            [
                f"W0 has {sorted(set(report.signatures['W0']))} curves along the path (the claim holds "
                f"for W0); WF has {sorted(set(report.signatures['WF']))}."
            ],
            (["region", "changes at Δθ (deg)", "appears", "vanishes"], changes),
        ),
        _front_section(front, result),
        (
            2,
            "Eq. (16)",
            [
                "As printed, Eq. (16) replaces the range 2Δθ2 of θ2 by π; ftw integrates curve a as "
                "Δθ2 (l2² + l3² + 2 l2 l3 sin Δθ3) − l1 l3 sin Δθ2 cos Δθ3 (docs/paper-differences.md)."
            ],
            None,
        ),
    ]
    text = _sections_markdown(sections)
    with guard.write(folder / "comparison.md") as file:
        file.write(text)
    written.append(folder / "comparison.md")

    step("report.html")
    buffer = io.StringIO()
    buffer.write(
        "<!doctype html><html><head><meta charset='utf-8'><title>ftw: reproduction of Naik et al.</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px}circle.pareto:hover{r:7}</style>"
        "</head><body><h1>Failure-tolerant workspace of the planar PA-10: reproduction</h1>"
    )
    buffer.write("<h2>Fig. 3, interactive (hover a point)</h2>" + _pareto_svg(result))
    for stem, caption in (
        ("fig1_arm", "Fig. 1"),
        ("fig2_tradeoff", "Fig. 2"),
        ("fig3_tradeoff_normalised", "Fig. 3"),
        ("fig4_pareto_segment", "Fig. 4"),
        ("fig5_w0", "Fig. 5"),
        ("fig6_wf", "Fig. 6"),
        ("fig7_exact_front", "Beyond the paper: the exact Pareto front over Fig. 3"),
    ):
        if stem == "fig7_exact_front" and front is None:
            continue  # left out (front_points=0); an older run's figure may lie there
        buffer.write(
            f"<h2>{caption}</h2><img alt='{caption}' style='max-width:100%' "
            f"src='data:image/png;base64,{_png_base64(folder / (stem + '.png'))}'/>"
        )
    for stem in ("table1", "table2", "table3"):
        with open(folder / f"{stem}.csv", encoding="utf-8") as file:
            table = list(csv.reader(file))
        buffer.write(f"<h2>{stem.replace('table', 'Table ')}</h2><table>")
        buffer.write("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in table[0]) + "</tr>")
        for row in table[1:]:
            buffer.write("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>")
        buffer.write("</table>")
    buffer.write(_sections_html(sections))
    buffer.write("</body></html>")
    with guard.write(folder / "report.html") as file:
        file.write(buffer.getvalue())
    written.append(folder / "report.html")
    return written
