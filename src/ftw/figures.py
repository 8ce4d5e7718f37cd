"""Figures of the paper drawn from ftw's results (matplotlib, imported lazily, Agg backend).

Every plotting function takes ``ax=None`` (a new figure is made) and returns its artists, so
that notebooks can restyle them and tests can inspect them without looking at pixels.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["plot_tradeoff", "save_figure", "sweep_figures"]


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
    method = result.meta.get("method", "grid")
    detail = (
        f", {result.meta['resolution']}² grid" if method == "grid" and "resolution" in result.meta else ""
    )
    ax.set(
        xlabel=xlabel,
        ylabel=ylabel,
        title=f"{title}\n({result.meta.get('robot', {}).get('name', 'arm')}, {method}{detail})",
    )
    ax.title.set_fontsize(10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return artists


def save_figure(figure, stem) -> list[Path]:
    """Write ``figure`` as ``stem.png`` and ``stem.svg``; returns the paths."""
    from ftw._io import atomic_write

    stem = Path(stem)
    paths = []
    for suffix in (".png", ".svg"):
        path = stem.with_suffix(suffix)
        with atomic_write(path, "wb") as file:
            figure.savefig(file, format=suffix[1:], dpi=150)
        paths.append(path)
    return paths


def sweep_figures(result, folder) -> list[Path]:
    """Figs. 2 and 3 of the paper from a sweep, as PNG and SVG in ``folder``."""
    import matplotlib.pyplot as plt

    folder = Path(folder)
    paths = []
    for name, normalised in (("fig2_tradeoff", False), ("fig3_tradeoff_normalised", True)):
        artists = plot_tradeoff(result, normalised=normalised)
        figure = artists["ax"].figure
        paths += save_figure(figure, folder / name)
        plt.close(figure)
    return paths
