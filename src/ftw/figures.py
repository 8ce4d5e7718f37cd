"""Figures of the paper drawn from ftw's results (matplotlib, imported lazily, Agg backend).

Every plotting function takes ``ax=None`` (a new figure is made) and returns its artists, so
that notebooks can restyle them and tests can inspect them without looking at pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = [
    "paper_boundary_figures",
    "plot_exact_front",
    "plot_boundary",
    "plot_region_cells",
    "plot_segment",
    "plot_tradeoff",
    "save_figure",
    "sweep_figures",
]


def _axes(ax):
    if ax is not None:
        return ax
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    return ax


def plot_tradeoff(result, *, normalised: bool = False, ax=None) -> dict:
    """Fig. 2 (A0 against AF) or, with ``normalised``, Fig. 3 (A0/A0max against AF/A0).

    Parameters
    ----------
    result : SweepResult
    normalised : bool, keyword-only
    ax : matplotlib Axes, optional

    Returns
    -------
    dict
        ``designs`` and ``pareto`` (PathCollections), ``ax``; with ``normalised`` also
        ``interest`` (the rectangle around A_F/A_0 ≈ A_0/A_0max ≈ 0.2 that Sec. III singles out).
    """
    ax = _axes(ax)
    if normalised:
        x, y = result.objectives[:, 0], result.objectives[:, 1]
        xlabel, ylabel = (
            "$A_0/A_{0max}$ (pre-failure, normalised)",
            "$A_F/A_0$ (failure tolerant, normalised)",
        )
        title = "Fig. 3. Normalised trade-off over the artificial-limit sweep"
    else:
        x, y = result.areas[:, 0], result.areas[:, 1]
        xlabel, ylabel = "$A_0$ (m$^2$, pre-failure workspace)", "$A_F$ (m$^2$, failure-tolerant workspace)"
        title = "Fig. 2. Trade-off between $A_0$ and $A_F$ over the artificial-limit sweep"
    designs = ax.scatter(x, y, s=6, color="0.45", label=f"designs ({len(x)})")
    mask = result.pareto
    pareto = ax.scatter(
        x[mask], y[mask], s=40, marker="*", color="red", label=f"Pareto optimal ({int(mask.sum())})"
    )
    artists = {"ax": ax, "designs": designs, "pareto": pareto}
    if normalised:
        from matplotlib.patches import Rectangle

        interest = Rectangle(
            (0.15, 0.15),
            0.1,
            0.1,
            fill=False,
            edgecolor="blue",
            linewidth=1.2,
            label=r"$A_F/A_0 \approx A_0/A_{0max} \approx 0.2$",
        )
        ax.add_patch(interest)
        artists["interest"] = interest
    ax.set(xlabel=xlabel, ylabel=ylabel, title=f"{title}\n({_sweep_caption(result.meta)})")
    ax.title.set_fontsize(10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return artists


def _sweep_caption(meta: dict) -> str:
    """The caption of a sweep figure from its meta: robot, method, grid, tolerance (several locks)."""
    robot = meta.get("robot") if isinstance(meta.get("robot"), dict) else {}
    method = meta.get("method", "grid")
    parts = [str(robot.get("name", "arm")), str(method)]
    if method == "grid" and "resolution" in meta:
        parts[-1] += f", {meta['resolution']}² grid"
    tolerate = robot.get("tolerate", 1)
    if isinstance(tolerate, int) and tolerate > 1:
        parts.append(f"tolerating {tolerate} locked at once")
    return ", ".join(parts)


def plot_exact_front(front, lattice=None, *, ax=None) -> dict:
    """The exact Pareto front (:func:`ftw.exact_front`) drawn over Fig. 3 (a lattice and its front).

    Parameters
    ----------
    front : ExactFront
    lattice : SweepResult, optional
        Default: the lattice the front was seeded from (the exact 5° lattice of a 3-joint arm, a
        grid sweep for more joints: the title says which).
    ax : matplotlib Axes, optional

    Returns
    -------
    dict
        ``front`` (Line2D), ``designs`` and ``pareto`` (PathCollections of the lattice), ``ax``.
    """
    lattice = front.lattice if lattice is None else lattice
    artists = plot_tradeoff(lattice, normalised=True, ax=ax) if lattice is not None else {"ax": _axes(ax)}
    ax = artists["ax"]
    objectives = front.objectives
    (line,) = ax.plot(
        objectives[:, 0],
        objectives[:, 1],
        "-o",
        color="tab:blue",
        markersize=3,
        linewidth=1.2,
        label=f"exact front, gradients ({len(objectives)} designs; hypervolume {front.hypervolume:.4f})",
    )
    artists["front"] = line
    kind = "symmetric" if front.symmetric else "asymmetric"
    under = "exact areas"
    if lattice is not None and lattice.meta.get("method", "grid") == "grid":
        detail = f" at {lattice.meta['resolution']}²" if "resolution" in lattice.meta else ""
        under = f"front exact; the designs' dots from grid areas{detail}"
    ax.set_title(f"Exact Pareto front ({kind} limits) over Fig. 3\n({front.arm.name}, {under})", fontsize=10)
    ax.legend(loc="best", fontsize=8)
    return artists


def save_figure(figure, stem, *, guard=None) -> list[Path]:
    """Write ``figure`` as ``stem.png`` and ``stem.svg``, cropped to its drawing; returns the paths.

    The page is cut tight around the artists (a small pad kept), so that a plot of equal aspect,
    such as Figs. 5 and 6, is not saved with the blank bands its figure size leaves around it.
    ``guard`` (an :class:`ftw._io.OutputGuard`) refuses to replace files ftw did not write for
    the same configuration and records the ones it writes.
    """
    from ftw._io import atomic_write

    stem = Path(stem)
    paths = []
    for suffix in (".png", ".svg"):
        path = stem.with_suffix(suffix)
        with guard.write(path, "wb") if guard is not None else atomic_write(path, "wb") as file:
            figure.savefig(file, format=suffix[1:], dpi=150, bbox_inches="tight", pad_inches=0.05)
        paths.append(path)
    return paths


def sweep_figures(result, folder, *, guard=None) -> list[Path]:
    """Figs. 2 and 3 of the paper from a sweep, as PNG and SVG in ``folder``."""
    import matplotlib.pyplot as plt

    folder = Path(folder)
    paths = []
    for name, normalised in (("fig2_tradeoff", False), ("fig3_tradeoff_normalised", True)):
        artists = plot_tradeoff(result, normalised=normalised)
        figure = artists["ax"].figure
        paths += save_figure(figure, folder / name, guard=guard)
        plt.close(figure)
    return paths


def plot_boundary(boundary, *, ax=None, labels: bool = True, title: str | None = None) -> dict:
    """A region with every boundary curve drawn and labelled (Figs. 5 and 6 for W0 and WF).

    Parameters
    ----------
    boundary : ftw.boundary.Boundary
    ax : matplotlib Axes, optional
    labels : bool, keyword-only
        Write each curve's letter (as in ``ftw boundary``) at its middle.

    Returns
    -------
    dict
        ``ax``, ``fill`` (the PathPatch of the region), ``curves`` (one Line2D per curve) and
        ``labels`` (Text artists).
    """
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    ax = _axes(ax)
    vertices, codes = [], []
    for loop in boundary.loops:
        points = np.concatenate([arc.points(96) for arc in loop])
        vertices += points.tolist() + [points[0].tolist()]
        codes += [MplPath.MOVETO] + [MplPath.LINETO] * (len(points) - 1) + [MplPath.CLOSEPOLY]
    fill = None
    if vertices:
        fill = PathPatch(MplPath(vertices, codes), facecolor="0.85", edgecolor="none", label=boundary.region)
        ax.add_patch(fill)
    curves, texts = [], []
    rows = boundary.to_list()
    colours = [f"C{k % 10}" for k in range(len(rows))]
    for arc, row, colour in zip(boundary.arcs, rows, colours, strict=True):
        points = arc.points(96)
        (line,) = ax.plot(
            points[:, 0],
            points[:, 1],
            color=colour,
            linewidth=1.8,
            label=f"{row['curve']}: {row['condition']}",
        )
        curves.append(line)
        if labels:
            middle = points[len(points) // 2]
            texts.append(
                ax.annotate(
                    row["curve"],
                    middle,
                    color=colour,
                    fontsize=9,
                    fontweight="bold",
                    xytext=(3, 3),
                    textcoords="offset points",
                )
            )
    ax.set_aspect("equal")
    ax.set(
        xlabel="$x_1$ (m)",
        ylabel="$x_2$ (m)",
        title=title or f"{boundary.region}, area {boundary.area:.4f} m$^2$",
    )
    ax.title.set_fontsize(10)
    ax.grid(True, alpha=0.3)
    if curves:
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    ax.autoscale_view()
    return {"ax": ax, "fill": fill, "curves": curves, "labels": texts}


def plot_region_cells(arm, limits, region: str = "WF", *, resolution: int = 200, ax=None) -> dict:
    """The grid cells of a region (any arm and tolerance), drawn as an image.

    A region without an exact boundary (WF of an arm tolerating two locks, say) is drawn as
    ``ftw area --method grid`` counts it.

    Parameters
    ----------
    arm, limits
        As for :func:`ftw.grid_areas`.
    region : str
        ``"W0"``, ``"WF"``, ``"W1"`` ... or a failure set's ``"W13"`` (with the arm's tolerance).
    resolution : int, keyword-only
        Cells a side.

    Returns
    -------
    dict
        ``ax``, ``image`` (the AxesImage) and ``area`` (m², the cells' count times their area).
    """
    from ftw.measure.grid import make_grid
    from ftw.membership import limits_array, membership

    ax = _axes(ax)
    grid = make_grid(arm, resolution)
    member = membership(arm, grid.points, limits_array(limits, arm))
    masks = {"W0": member.w0, "WF": member.wf}
    masks.update({f"W{j + 1}": member.wi[j] for j in range(arm.n)})
    masks.update({"W" + "".join(map(str, joints)): mask for joints, mask in member.ws.items()})
    if region not in masks:
        from ftw._validation import FtwInputError

        raise FtwInputError("region", f"expected one of {', '.join(masks)}, got {region!r}")
    edge = grid.half_width
    image = ax.imshow(
        np.ma.masked_where(~grid.image(masks[region]), np.ones((resolution, resolution))),
        origin="lower",
        extent=(-edge, edge, -edge, edge),
        cmap="Oranges",
        vmin=0,
        vmax=1.6,
        interpolation="nearest",
        alpha=0.8,
        zorder=1.5,  # above a region's fill (plot_boundary), below its curves
    )
    ax.set_aspect("equal")
    ax.set(xlabel="$x_1$ (m)", ylabel="$x_2$ (m)")
    return {"ax": ax, "image": image, "area": float(masks[region].sum() * grid.cell_area)}


def plot_segment(report, *, ax=None, sweep=None) -> dict:
    """Fig. 4: the stretch of the Pareto front from P1 to P3, exact, with structure changes marked.

    Parameters
    ----------
    report : ftw.structure.SegmentReport
    sweep : SweepResult, optional
        Its Pareto-optimal designs near the segment are shown too.

    Returns
    -------
    dict
        ``ax``, ``path`` (Line2D of the exact objectives along the path), ``points`` (the path's
        corners, P1-P3), ``changes`` (markers where WF's or W0's curves change) and, with a
        sweep, ``pareto``.
    """
    ax = _axes(ax)
    objectives = report.objectives
    (path,) = ax.plot(objectives[:, 0], objectives[:, 1], "-", color="C0", label="exact, along P1-P2-P3")
    corners = [0.0, *np.cumsum(np.linalg.norm(np.diff(report.through, axis=0), axis=1))]
    corners = np.array(corners) / corners[-1]
    at = np.array([np.interp(c, report.parameter, objectives[:, 0]) for c in corners])
    bt = np.array([np.interp(c, report.parameter, objectives[:, 1]) for c in corners])
    points = ax.scatter(at, bt, marker="o", color="black", zorder=3, label="P1, P2, P3 (Table I)")
    for k, (x, y) in enumerate(zip(at, bt, strict=True)):
        ax.annotate(f"P{k + 1}", (x, y), xytext=(5, 5), textcoords="offset points")
    artists = {"ax": ax, "path": path, "points": points}
    if report.changes:
        from ftw.measure.exact import exact_areas
        from ftw.robot import symmetric_limits

        xy = []
        for change in report.changes:
            result = exact_areas(report.arm, symmetric_limits(report.arm, change.after), boundaries=False)
            xy.append([result.A0_over_A0max, result.AF_over_A0])
        xy = np.array(xy)
        artists["changes"] = ax.scatter(
            xy[:, 0],
            xy[:, 1],
            marker="x",
            color="red",
            s=60,
            zorder=4,
            label="boundary curves of $W_F$ change",
        )
    if sweep is not None:
        mask = sweep.pareto
        near = (
            mask & (sweep.objectives[:, 0] >= at.min() - 0.03) & (sweep.objectives[:, 0] <= at.max() + 0.03)
        )
        artists["pareto"] = ax.scatter(
            sweep.objectives[near, 0],
            sweep.objectives[near, 1],
            marker="*",
            color="red",
            label="Pareto optimal (sweep)",
        )
    ax.set(
        xlabel="$A_0/A_{0max}$",
        ylabel="$A_F/A_0$",
        title="Fig. 4. Part of the Pareto front near $A_F/A_0 \\approx A_0/A_{0max} \\approx 0.2$",
    )
    ax.title.set_fontsize(10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return artists


def paper_boundary_figures(arm, dtheta, folder, *, report=None, sweep=None, guard=None) -> list[Path]:
    """Figs. 4, 5 and 6 of the paper (PNG and SVG) in ``folder``."""
    import matplotlib.pyplot as plt

    from ftw.measure.exact import exact_boundaries
    from ftw.robot import symmetric_limits

    folder = Path(folder)
    parts = exact_boundaries(arm, symmetric_limits(arm, dtheta))
    label = ", ".join(f"Δθ{k + 1} = {v:g}°" for k, v in enumerate(dtheta))
    paths = []
    for name, region, number in (("fig5_w0", "W0", 5), ("fig6_wf", "WF", 6)):
        what = "Pre-failure workspace $W_0$" if region == "W0" else "Failure tolerant workspace $W_F$"
        artists = plot_boundary(
            parts[region], title=f"Fig. {number}. {what} for {label}\n(area {parts[region].area:.4f} m$^2$)"
        )
        figure = artists["ax"].figure
        figure.set_size_inches(9, 5.5)
        paths += save_figure(figure, folder / name, guard=guard)
        plt.close(figure)
    if report is not None:
        artists = plot_segment(report, sweep=sweep)
        paths += save_figure(artists["ax"].figure, folder / "fig4_pareto_segment", guard=guard)
        plt.close(artists["ax"].figure)
    return paths


def plot_arm(arm, q=None, *, ax=None) -> dict:
    """Fig. 1: the arm drawn in a configuration (default its nominal θ*), links and joints.

    Returns ``ax``, ``links`` (Line2D) and ``joints`` (PathCollection).
    """
    ax = _axes(ax)
    q = arm.nominal if q is None else np.asarray(q, dtype=float)
    angles = np.cumsum(q)
    points = np.concatenate([[0j], np.cumsum(arm.links * np.exp(1j * angles))])
    (links,) = ax.plot(points.real, points.imag, "-", color="C0", linewidth=4, solid_capstyle="round")
    joints = ax.scatter(points.real[:-1], points.imag[:-1], s=80, color="white", edgecolor="black", zorder=3)
    ax.scatter(points.real[-1:], points.imag[-1:], s=60, marker="s", color="C3", zorder=3)
    for k in range(len(arm.links)):
        middle = 0.5 * (points[k] + points[k + 1])
        ax.annotate(
            f"$l_{k + 1}$ = {arm.links[k]:g} m",
            (middle.real, middle.imag),
            xytext=(6, 6),
            textcoords="offset points",
        )
    degrees = ", ".join(f"{v:g}°" for v in np.degrees(q))
    ax.set_aspect("equal")
    ax.margins(0.25)
    ax.set(xlabel="$x_1$ (m)", ylabel="$x_2$ (m)", title=f"Fig. 1. {arm.name} in θ = [{degrees}]")
    ax.grid(True, alpha=0.3)
    return {"ax": ax, "links": links, "joints": joints}


def plot_manifolds(arm, point, limits=None, *, axes=None, slices: int = 5) -> dict:
    """A point's self-motion manifolds in joint space, projected on (θ1, θ2), (θ1, θ3), (θ2, θ3).

    The artificial-limit box is drawn dashed in red, the physical limits solid in grey.  For an
    arm of n > 3 joints the manifold has n - 2 dimensions: it is drawn as ``slices`` slices, θ1
    held at values across its artificial range (physical without limits) and joints 2 ... n - 3
    at θ*, each slice the 3R manifold of the last three joints, projected on their pairs.

    Parameters
    ----------
    axes : sequence of three matplotlib Axes, optional
    slices : int
        Slices of θ1 for n > 3.

    Returns
    -------
    dict
        ``axes``, ``curves`` (per manifold, its three Line2D), ``boxes`` and ``empty`` (n > 3:
        the θ1 of each slice, in degrees, in which no configuration reaches the point, so none is
        drawn; also named in the title).
    """
    from matplotlib.patches import Rectangle

    from ftw.membership import limits_array

    if axes is None:
        import matplotlib.pyplot as plt

        _axes(None)
        figure, axes = plt.subplots(1, 3, figsize=(13, 4.3), layout="constrained")
    physical = arm.physical.array
    box = None if limits is None else limits_array(limits, arm)
    n = arm.n
    first = n - 3  # the last three joints are drawn; for n > 3 the ones before are held
    pairs = [(first, first + 1), (first, first + 2), (first + 1, first + 2)]
    curves, boxes = [], []
    physical_window = physical[first:, 0] + 0.5 * (physical[first:, 1] - physical[first:, 0]) - np.pi
    empty = []  # slices (n > 3) in which no configuration reaches the point
    for label, colour, manifold, held in _manifold_slices(arm, point, box, slices):
        if manifold is None:
            empty.append(float(np.degrees(held[0])))
            continue
        q = np.degrees(manifold.wrapped(np.where(np.isfinite(physical_window), physical_window, -np.pi)))
        lines = []
        for ax, (i, j) in zip(axes, pairs, strict=True):
            (line,) = ax.plot(q[:, i - first], q[:, j - first], color=colour, label=label)
            lines.append(line)
        curves.append(lines)
    manifolds = curves
    for ax, (i, j) in zip(axes, pairs, strict=True):
        lo, hi = np.degrees(physical[[i, j], 0]), np.degrees(physical[[i, j], 1])
        boxes.append(
            ax.add_patch(Rectangle(lo, *(hi - lo), fill=False, edgecolor="0.5", label="physical limits"))
        )
        if box is not None:
            lo, hi = np.degrees(box[[i, j], 0]), np.degrees(box[[i, j], 1])
            boxes.append(
                ax.add_patch(
                    Rectangle(
                        lo, *(hi - lo), fill=False, edgecolor="red", linestyle="--", label="artificial limits"
                    )
                )
            )
        ax.autoscale_view()  # to the boxes too, when no slice has a curve
        ax.set(xlabel=f"θ{i + 1} (deg)", ylabel=f"θ{j + 1} (deg)")
        ax.grid(True, alpha=0.3)
    handles, names = axes[0].get_legend_handles_labels()
    unique = dict(zip(names, handles, strict=True))
    axes[0].legend(unique.values(), unique.keys(), fontsize=8)
    x, y = np.asarray(point, dtype=float)
    title = f"Self-motion manifolds of x = ({x:g}, {y:g}) m: {len(manifolds)} component(s)"
    if n > 3:
        held = ", ".join(f"θ{j + 1} = θ*" for j in range(1, n - 3))
        title = f"Slices of the {n - 2}-D self-motion manifold of x = ({x:g}, {y:g}) m at θ1 values" + (
            f" ({held})" if held else ""
        )
        if empty:
            title += "; empty at θ1 = " + ", ".join(f"{a:.1f}°" for a in empty)
    axes[1].set_title(title, fontsize=9)
    return {"axes": list(axes), "curves": curves, "boxes": boxes, "empty": empty}


def _manifold_slices(arm, point, box, slices):
    """(label, colour, Manifold of the last three joints, angles held before them) per component."""
    from ftw.manifolds import self_motion_manifolds
    from ftw.robot import Arm

    if arm.n == 3:
        for m, manifold in enumerate(self_motion_manifolds(arm, point)):
            yield f"$M_{m + 1}$", f"C{m}", manifold, np.zeros(0)
        return
    window = box[0] if box is not None else arm.physical.array[0]
    window = np.clip(window, arm.nominal[0] - np.pi, arm.nominal[0] + np.pi)
    tail = Arm("tail", arm.links[-3:], arm.lower[-3:], arm.upper[-3:], arm.nominal[-3:])
    z = complex(*np.asarray(point, dtype=float))
    for k, theta1 in enumerate(np.linspace(window[0], window[1], slices)):
        held = np.concatenate([[theta1], arm.nominal[1 : arm.n - 3]])
        angles = np.cumsum(held)
        base = complex(np.sum(arm.links[: arm.n - 3] * np.exp(1j * angles)))
        local = (z - base) * np.exp(-1j * angles[-1])
        found = self_motion_manifolds(tail, [local.real, local.imag])
        for manifold in found or [None]:  # None: no configuration in this slice
            yield f"θ1 = {np.degrees(theta1):.1f}°", f"C{k}", manifold, held
