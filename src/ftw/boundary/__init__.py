"""Exact workspace boundaries as closed loops of curves (paper Sec. IV, Tables II-III).

Nothing is typed in by hand.  For each region ftw

1. generates candidate arcs from the critical strata of a box of joint values (:mod:`.candidates`):
   its edges (two joints at limits), the singular curves of its faces (one joint at a limit,
   n_Jm = 0), and the arm's own singular circles (θ2, θ3 ∈ {0, π}); for W2 and W3 also the
   non-circular corner curves of :mod:`.corners`;
2. splits every candidate where it meets every other (:mod:`.pieces`);
3. tests a point just left and just right of each piece with the exact membership test of
   :mod:`ftw.membership`; a piece whose two sides differ is boundary, oriented with the region on
   its left;
4. chains the boundary pieces into closed loops, merging neighbours with the same condition, and
   sums their Green's-theorem terms (:mod:`.loops`).

:mod:`.regions` puts these together for W0, W1-W3, WF and W0max.  A chain that does not close
means a boundary curve outside the candidate families; the region is then reported as unresolved
(:class:`BoundaryError`) rather than given a wrong area.  ``docs/exact-boundaries.md`` lists the
near-degenerate cases that shaped each stage, with their tests.
"""

from ftw.boundary._shared import BoundaryError
from ftw.boundary.corners import corner_area_term
from ftw.boundary.loops import Arc, Boundary, arc_area_term
from ftw.boundary.regions import REGIONS, region_boundary

__all__ = [
    "Arc",
    "Boundary",
    "BoundaryError",
    "REGIONS",
    "arc_area_term",
    "corner_area_term",
    "region_boundary",
]
