"""Regenerates docs/planar4r-w0-wf.png: run from the repository root, python docs/planar4r_figure.py."""

import matplotlib
import numpy as np

import ftw
from ftw.figures import plot_boundary

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

arm = ftw.preset("planar4r")
limits = ftw.symmetric_limits(arm, [20] * 4)
parts = ftw.exact_boundaries(arm, limits)
fig, axes = plt.subplots(2, 1, figsize=(10, 9.5), layout="constrained")
for ax, name in zip(axes, ("W0", "WF"), strict=True):
    boundary = parts[name]
    plot_boundary(
        boundary,
        ax=ax,
        title=f"planar4r, Δθ = 20° each: {name}, exact area {boundary.area:.6f} m²",
    )
points = np.concatenate([arc.points(96) for arc in parts["W0"].arcs])
pad = 0.05
for ax in axes:
    ax.set_xlim(points[:, 0].min() - pad, points[:, 0].max() + pad)
    ax.set_ylim(points[:, 1].min() - pad, points[:, 1].max() + pad)
fig.savefig("docs/planar4r-w0-wf.png", dpi=100, bbox_inches="tight")
