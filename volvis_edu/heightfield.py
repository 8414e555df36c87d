"""Height fields: a 2D scalar field drawn as a surface ``z = scale * f(x, y)`` (lesson 01).

Every sample ``f[i, j]`` becomes the vertex ``(x_i, y_j, scale * f[i, j])`` in world
coordinates (``x_i = origin_x + i * h_x``); every cell between four neighbouring samples becomes
two triangles. A second field of the same shape can ride along as per-vertex colour scalars:
height shows one quantity, colour another.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import as_field, as_finite_scalar
from .fields import as_volume, gradient

__all__ = ["HeightField", "height_field", "height_field_faces"]


@dataclass(frozen=True, slots=True)
class HeightField:
    """A height-field mesh: ``vertices`` (n, 3) float32 in world coordinates, ``faces`` (m, 3)
    int32 (int64 beyond 2^31 vertices), unit ``normals`` (n, 3) float32 or None, and ``scalars``
    (n,) float64 (the colour field) or None. Vertex ``i * ny + j`` is sample ``[i, j]``.

    ``volvis_edu.viz.to_pyvista`` converts it (the scalars are added by the caller, by name).
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    scalars: np.ndarray | None = None

    @property
    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices, faces)``: the plain-data form that graders and converters take."""
        return self.vertices, self.faces


def height_field_faces(shape: tuple[int, int]) -> np.ndarray:
    """The triangles of a height field on an ``(nx, ny)`` grid, counter-clockwise seen from +z.

    Cell ``(i, j)`` has the corners a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1) and
    becomes the triangles (a, b, c) and (a, c, d), split along the diagonal a-c. With x to the
    right and y up, a -> b -> c turns left, so the normals ``(b - a) x (c - a)`` point up (+z).
    Faces are listed cell by cell, ``i`` slowest.

    Examples
    --------
    >>> height_field_faces((2, 3))
    array([[0, 3, 4],
           [0, 4, 1],
           [1, 4, 5],
           [1, 5, 2]], dtype=int32)
    """
    nx, ny = (int(n) for n in shape)
    if nx < 2 or ny < 2:
        raise ValueError(f"shape must be at least (2, 2) to have a cell, got {shape}")
    dtype: type[np.signedinteger] = np.int32 if nx * ny <= np.iinfo(np.int32).max else np.int64
    i, j = np.meshgrid(np.arange(nx - 1, dtype=dtype), np.arange(ny - 1, dtype=dtype), indexing="ij")
    a = (i * ny + j).ravel()
    b, c, d = a + ny, a + ny + 1, a + 1  # the vertex of sample [i, j] has index i * ny + j
    faces = np.empty((2 * a.size, 3), dtype=dtype)
    faces[0::2] = np.column_stack([a, b, c])
    faces[1::2] = np.column_stack([a, c, d])
    return faces


def height_field(
    heights, *, spacing=None, origin=None, scale: float = 1.0, colour_by=None, normals: bool = True
) -> HeightField:
    """Build the height-field mesh of a 2D field.

    Parameters
    ----------
    heights : Volume (2D) or array_like (nx, ny)
        ``heights[i, j]`` is the field at ``origin + (i, j) * spacing`` (axis 0 is x).
    spacing, origin : float or pair of floats, optional
        For a plain array (a 2D Volume carries its own). Default 1 and 0.
    scale : float, optional
        Height per unit of field value: ``z = scale * heights``. Negative flips the relief.
    colour_by : Volume or array_like (nx, ny), optional
        A second field on the same grid, returned as the per-vertex ``scalars``.
    normals : bool, optional
        Compute smooth vertex normals from the central-difference gradient (for shading).

    Returns
    -------
    HeightField

    Examples
    --------
    >>> import numpy as np
    >>> hf = height_field(np.array([[0.0, 1.0], [2.0, 3.0]]), spacing=(0.5, 2.0), origin=(1, 0), scale=10)
    >>> hf.vertices
    array([[ 1. ,  0. ,  0. ],
           [ 1. ,  2. , 10. ],
           [ 1.5,  0. , 20. ],
           [ 1.5,  2. , 30. ]], dtype=float32)
    >>> hf.faces
    array([[0, 2, 3],
           [0, 3, 1]], dtype=int32)
    """
    field = as_volume(heights, "heights", ndim=2, spacing=spacing, origin=origin)
    scale = as_finite_scalar(scale, "scale")
    nx, ny = field.shape
    x, y = field.grid()
    z = scale * field.data.astype(np.float64)
    vertices = np.column_stack([x.ravel(), y.ravel(), z.ravel()]).astype(np.float32)
    faces = height_field_faces((nx, ny))

    vertex_normals = None
    if normals:
        # The surface z = s f(x, y) has the upward normal (-s df/dx, -s df/dy, 1), normalised.
        g = gradient(field)
        n = np.stack([-scale * g[..., 0], -scale * g[..., 1], np.ones((nx, ny))], axis=-1).reshape(-1, 3)
        vertex_normals = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)

    scalars = None
    if colour_by is not None:
        colour = as_field(colour_by, "colour_by", ndim=2)
        if colour.shape != field.shape:
            raise ValueError(f"colour_by must have the heights' shape {field.shape}, got {colour.shape}")
        scalars = colour.astype(np.float64).ravel()
    return HeightField(vertices, faces, vertex_normals, scalars)
