import matplotlib.pyplot as plt
import numpy as np

from common import PA10
from ftw.figures import plot_tradeoff
from ftw.sweep import Lattice, sweep


def test_tradeoff_artists_show_designs_and_pareto_front():
    result = sweep(PA10, Lattice((10.0, 30.0), (20.0, 40.0), (20.0, 40.0)), resolution=40, workers=1)
    figure, (left, right) = plt.subplots(1, 2)
    fig2 = plot_tradeoff(result, ax=left)
    fig3 = plot_tradeoff(result, normalised=True, ax=right)
    assert len(fig2["designs"].get_offsets()) == 8
    assert len(fig2["pareto"].get_offsets()) == result.pareto.sum()
    assert np.allclose(fig3["designs"].get_offsets()[:, 0], result.objectives[:, 0])
    assert "Fig. 2" in left.get_title() and "Fig. 3" in right.get_title()
    assert "m$^2$" in left.get_xlabel() and "A_{0max}" in right.get_xlabel()
    assert fig3["interest"].get_edgecolor()[:3] == (0.0, 0.0, 1.0)
    plt.close(figure)


def _blank_margins(path):
    """Share of the image's width and height left blank (white) around the drawing."""
    import matplotlib.image

    pixels = matplotlib.image.imread(path)[..., :3]
    ink = (pixels < 0.98).any(axis=2)
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    height, width = ink.shape
    return 1 - (cols[-1] - cols[0] + 1) / width, 1 - (rows[-1] - rows[0] + 1) / height


def test_boundary_figures_are_saved_tight_around_the_drawing(tmp_path):
    from common import TABLE_I
    from ftw.figures import paper_boundary_figures

    paths = paper_boundary_figures(PA10, TABLE_I["P2"][0], tmp_path)
    assert [p.name for p in paths] == ["fig5_w0.png", "fig5_w0.svg", "fig6_wf.png", "fig6_wf.svg"]
    for path in paths[::2]:
        blank_x, blank_y = _blank_margins(path)
        # Untrimmed, W_F's wide equal-aspect plot left a third of the page's height blank.
        assert blank_x < 0.06 and blank_y < 0.06, (path.name, blank_x, blank_y)
    assert (tmp_path / "fig6_wf.svg").read_text().startswith("<?xml")


def test_region_cells_of_a_4r_arm_are_the_grid_areas_cells():
    import pytest

    import ftw
    from ftw.figures import plot_region_cells

    arm = ftw.preset("planar4r")
    limits = ftw.symmetric_limits(arm, [20] * 4)
    areas = ftw.grid_areas(arm, limits, resolution=60)
    for region, area in (("WF", areas.AF), ("W0", areas.A0), ("W4", areas.Ai[3])):
        artists = plot_region_cells(arm, limits, region, resolution=60)
        drawn = (~np.ma.getmaskarray(artists["image"].get_array())).sum() * (2 * arm.reach / 60) ** 2
        assert artists["area"] == area and drawn == pytest.approx(area, rel=1e-12)
        plt.close(artists["ax"].figure)
    with pytest.raises(ftw.FtwInputError) as info:
        plot_region_cells(arm, limits, "W5", resolution=20)
    assert info.value.argument == "region"
