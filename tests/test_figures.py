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
