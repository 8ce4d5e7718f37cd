"""ftw: the failure-tolerant workspace of planar kinematically redundant robots.

Implements Naik, Maciejewski, Roberts, Hoover and Ben-Gharbia, "An Example of Computing the
Failure-Tolerant Workspace Area for a Planar Kinematically Redundant Robot".  The pipeline,
one module per concept, in the order data flows:

spatial (URDF, DH) → robot (Sec. II) → kinematics (Eqs. 1-3) → manifolds (Sec. III) → membership (Eqs. 4-7) →
measure.grid (Sec. III) / measure.exact (Secs. IV-V) → sweep (Sec. III) → pareto → figures → cli.
"""

from ftw import _compat, figures, measure
from ftw._validation import FtwInputError
from ftw.ascent import exact_front, maximise_area
from ftw.boundary import Arc, Boundary, BoundaryError, region_boundary
from ftw.design import design_for_task
from ftw.kinematics import forward, jacobian, null_vector
from ftw.manifolds import Manifold, self_motion_manifolds
from ftw.measure import Areas, areas, grid_areas
from ftw.measure.exact import exact_areas, exact_areas_many, exact_boundaries
from ftw.measure.gradient import Gradients, area_gradients
from ftw.membership import explain_point, in_w0, in_wf, in_wi, in_ws, membership, ws_witness
from ftw.pareto import pareto_mask
from ftw.report import reproduce
from ftw.robot import Arm, Limits, load_arm, preset, preset_names, symmetric_limits
from ftw.spatial import from_dh, from_urdf, to_dh
from ftw.structure import boundary_changes
from ftw.sweep import Lattice, SweepResult, read_sweep, sweep

__all__ = [
    "figures",
    "measure",
    "Arc",
    "Boundary",
    "BoundaryError",
    "boundary_changes",
    "exact_areas",
    "exact_areas_many",
    "design_for_task",
    "explain_point",
    "reproduce",
    "exact_boundaries",
    "exact_front",
    "maximise_area",
    "region_boundary",
    "Areas",
    "Arm",
    "FtwInputError",
    "Lattice",
    "Limits",
    "Manifold",
    "SweepResult",
    "areas",
    "area_gradients",
    "Gradients",
    "forward",
    "from_dh",
    "from_urdf",
    "grid_areas",
    "in_w0",
    "in_wf",
    "in_wi",
    "in_ws",
    "ws_witness",
    "jacobian",
    "load_arm",
    "membership",
    "null_vector",
    "pareto_mask",
    "preset",
    "preset_names",
    "read_sweep",
    "self_motion_manifolds",
    "sweep",
    "symmetric_limits",
    "to_dh",
]
__version__ = "0.1.0"
_compat.install()
