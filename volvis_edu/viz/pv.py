"""Conversions from volvis-edu's NumPy objects to pyvista (VTK) objects."""

from __future__ import annotations

import numpy as np

from .._validate import as_field
from ..fields import Volume
from .backend import prepare_environment


def _mesh_arrays(obj):
    if isinstance(obj, tuple) and len(obj) in (2, 3):
        return obj[0], obj[1], (obj[2] if len(obj) == 3 else None)
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):
        return obj.vertices, obj.faces, getattr(obj, "normals", None)
    return None


def to_pyvista(obj, *, name: str = "values"):
    """Convert a volume or a triangle mesh to pyvista.

    Parameters
    ----------
    obj : Volume, ndarray, mesh or (vertices, faces[, normals])
        A :class:`~volvis_edu.Volume` (or a 2D/3D array, taken with origin 0 and spacing 1)
        becomes a ``pyvista.ImageData`` with the samples as point data ``name``. A mesh, i.e. an
        object with ``vertices`` (n, 3) and ``faces`` (m, 3) (and optional ``normals``) or such a
        tuple, becomes a ``pyvista.PolyData``.

    Examples
    --------
    >>> import numpy as np
    >>> from volvis_edu import Volume
    >>> grid = to_pyvista(Volume(np.arange(24.0).reshape(2, 3, 4), spacing=0.5))
    >>> grid.dimensions, grid.spacing
    ((2, 3, 4), (0.5, 0.5, 0.5))
    """
    prepare_environment()
    import pyvista as pv

    arrays = _mesh_arrays(obj)
    if arrays is not None:
        vertices, faces, normals = arrays
        vertices = np.asarray(vertices, dtype=np.float32)
        faces = np.asarray(faces)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise ValueError(f"vertices must have shape (n, 3), got {vertices.shape}")
        if faces.ndim != 2 or faces.shape[1] != 3 or faces.dtype.kind not in "iu":
            raise ValueError(
                f"faces must be an integer array of shape (m, 3), got {faces.dtype} {faces.shape}"
            )
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError("faces refer to vertices that do not exist")
        cells = np.hstack([np.full((len(faces), 1), 3, dtype=np.int64), faces.astype(np.int64)])
        poly = pv.PolyData(vertices, cells.ravel())
        if normals is not None:
            normals = np.asarray(normals, dtype=np.float32)
            if normals.shape != vertices.shape:
                raise ValueError(
                    f"normals must have the shape of vertices {vertices.shape}, got {normals.shape}"
                )
            # Active normals: VTK's renderer then shades with the gradient normals (smooth, as the
            # lessons explain) instead of computing its own from the faces.
            poly.point_data.set_array(normals, "Normals")
            poly.point_data.active_normals_name = "Normals"
        return poly

    vol = obj if isinstance(obj, Volume) else Volume(as_field(obj, "obj"))
    data = vol.data
    origin, spacing = vol.origin, vol.spacing
    if vol.ndim == 2:
        data = data[:, :, None]
        origin, spacing = np.append(origin, 0.0), np.append(spacing, 1.0)
    grid = pv.ImageData(dimensions=data.shape, spacing=tuple(spacing), origin=tuple(origin))
    # VTK stores points x-fastest: that is Fortran order of our data[i, j, k] (i = x).
    grid.point_data[name] = data.ravel(order="F")
    return grid
