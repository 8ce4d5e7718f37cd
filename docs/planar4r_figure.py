"""Regenerates docs/planar4r-w0-wf.png: run from the repository root, python docs/planar4r_figure.py."""

import matplotlib
import numpy as np

import ftw
from ftw.figures import plot_boundary, plot_region_cells

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

arm = ftw.preset("planar4r")
limits = ftw.symmetric_limits(arm, [20] * 4)
w0 = ftw.region_boundary(arm, limits, "W0")
fig, ax = plt.subplots(figsize=(9, 5), layout="constrained")
cells = plot_region_cells(arm, limits, "WF", resolution=400, ax=ax)
plot_boundary(
    w0,
    ax=ax,
    title=f"planar4r, Δθ = 20° each: W0 exact ({w0.area:.6f} m², every arc labelled); "
    f"WF orange, grid 400² ({cells['area']:.6f} m²)",
)
points = np.concatenate([arc.points(96) for arc in w0.arcs])
pad = 0.05
ax.set_xlim(points[:, 0].min() - pad, points[:, 0].max() + pad)
ax.set_ylim(points[:, 1].min() - pad, points[:, 1].max() + pad)
fig.savefig("docs/planar4r-w0-wf.png", dpi=110)
