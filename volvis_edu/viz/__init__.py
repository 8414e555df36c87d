"""Plotting helpers, kept out of the core: only this subpackage imports matplotlib or pyvista.

- :func:`to_pyvista` turns a :class:`~volvis_edu.Volume` or a triangle mesh into a pyvista object.
- :func:`setup_notebook` picks the pyvista Jupyter backend in one place.
- :func:`show_slice` draws an axis-aligned slice with labelled axes and a colour bar.
"""

from .backend import choose_backend, setup_notebook
from .mpl import show_slice
from .pv import to_pyvista

__all__ = ["choose_backend", "setup_notebook", "show_slice", "to_pyvista"]
