"""Marching cubes: the look-up table built from the cube, the asymptotic decider, extraction.

- :mod:`~volvis_edu.cubes.table`: corner/edge numbering and the face-walk construction of the table;
- :mod:`~volvis_edu.cubes.symmetry`: rotations, reflections, complement, the 15 classes, the 1987 table;
- :mod:`~volvis_edu.cubes.decider`: the asymptotic decider on one face (bilinear saddle value);
- :mod:`~volvis_edu.cubes.extract`: :func:`marching_cubes` (Numba kernels in ``_kernels``).
"""

from .extract import METHODS, edge_vertex, marching_cubes
from .table import cube_index

__all__ = ["METHODS", "cube_index", "edge_vertex", "marching_cubes"]
