import matplotlib.pyplot as plt
import numpy as np

from common import PA10, TABLE_I
from ftw.figures import plot_boundary, plot_segment
from ftw.measure.exact import exact_boundaries
from ftw.robot import symmetric_limits
from ftw.structure import PAPER_SEGMENT, boundary_changes


def test_sec_iv_claim_holds_for_w0_but_not_for_wf():
    report = boundary_changes(PA10, PAPER_SEGMENT, samples=13)
    assert set(report.signatures["W0"]) == {8}  # Table II's eight curves, all the way
    assert report.changes and {c.region for c in report.changes} == {"WF"}
    for change in report.changes:
        assert change.appeared or change.vanished
        assert np.linalg.norm(change.after - change.before) < 1e-3
    # P1 and P3 themselves have different WF curves.
    ends = [
        exact_boundaries(PA10, symmetric_limits(PA10, d))["WF"].signature
        for d in (TABLE_I["P1"][0], TABLE_I["P3"][0])
    ]
    assert ends[0] != ends[1]


def test_boundary_figure_draws_every_curve_with_its_label():
    parts = exact_boundaries(PA10, symmetric_limits(PA10, TABLE_I["P2"][0]))
    artists = plot_boundary(parts["W0"])
    assert len(artists["curves"]) == len(parts["W0"].arcs) == 8
    assert [t.get_text() for t in artists["labels"]] == list("abcdefgh")
    assert artists["ax"].get_xlabel() == "$x_1$ (m)"
    plt.close(artists["ax"].figure)


def test_segment_figure():
    report = boundary_changes(PA10, PAPER_SEGMENT, samples=7)
    artists = plot_segment(report)
    assert len(artists["points"].get_offsets()) == 3
    assert "Fig. 4" in artists["ax"].get_title()
    plt.close(artists["ax"].figure)
