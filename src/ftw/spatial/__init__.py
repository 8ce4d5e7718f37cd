"""Arms from the files roboticists already have: URDF files and Denavit-Hartenberg models.

Each reader builds a :class:`~ftw.spatial.reduce.SpatialChain` and reduces it to ftw's planar
:class:`ftw.Arm` by locking joints, as the paper reduces the 7-joint PA-10 (Sec. II).  The
readers' libraries (yourdfpy, the Robotics Toolbox for Python) are optional extras, imported only
when a file of their kind is read.
"""

from ftw.spatial.dh import from_dh, to_dh
from ftw.spatial.reduce import PlanarReduction, reduce_chain
from ftw.spatial.urdf import from_urdf

__all__ = ["PlanarReduction", "from_dh", "from_urdf", "reduce_chain", "to_dh"]
