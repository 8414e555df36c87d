"""Isosurface extraction by marching cubes: validation, the two kernel passes, ties and normals.

Three ways to cut a cell, because the lessons compare them:

``"decider"`` (default)
    The face-walk table with every ambiguous face decided by the asymptotic decider (the
    bilinear saddle value, :mod:`volvis_edu.cubes.decider`). Neighbouring cells decide a shared
    face identically, so the surface is watertight, and the face topology follows the data.
``"consistent"``
    The face-walk table with the fixed rule "keep the above corners apart" on ambiguous faces.
    Watertight, but the topology on those faces is an arbitrary choice.
``"exact"``
    Marching cubes 33 with the correct interior test (:mod:`volvis_edu.cubes.exact`): the faces
    as ``"decider"``, and inside the cell the interpolant's own topology, tubes (tunnels) joining
    two loops where the trilinear function has them. Watertight like the decider; the same
    kernels, so about as fast.
``"classic"``
    Lorensen & Cline's 1987 construction: 15 base cases extended to 256 by rotations and by the
    complement (:func:`volvis_edu.cubes.symmetry.classic_polygons`). It leaves holes where two
    cells cut a shared ambiguous face differently.

Interior (body) ambiguities. The decider settles the faces; inside the cell each closed loop of
face segments then becomes its own disc (fan of triangles). The trilinear interpolant can
instead join two loops by a tube through the cell (cases 4, 6, 7, 10, 12, 13 with the right
values, Chernyaev's "MC33" sub-cases): ``"decider"`` does not reproduce those tunnels,
``"exact"`` does. The surface stays watertight either way (the loops on the faces are the same);
:mod:`volvis_edu.cubes.topology` measures how often the per-cell topology differs from the
interpolant's.

Ties. A corner exactly at the iso-value counts as above (``>=``), in every cell alike, and a
face whose saddle value equals the iso-value joins the above corners; both cells of a face take
that decision from the same four samples in the same order, so they agree bit for bit. The
vertices of all intersected edges at such a sample would land on the sample itself and make
zero-area triangles; instead no vertex comes closer to a sample than 1e-6 of its edge (one
float32 step where that is finer than float32 resolves): the surface of ``f >= iso - epsilon``,
"simulation of simplicity". Integer CT data at an integer iso-value therefore gives a closed
manifold with no holes, no duplicate and no zero-area triangles. (Welding those vertices into
one would pinch the surface into non-manifold edges wherever two sheets touch at the iso-value.)

Normals. A vertex's normal is the central-difference gradient of the samples
(:func:`volvis_edu.gradient`: one-sided differences on the volume's border), trilinearly
interpolated at the vertex and scaled to unit length; it points toward higher values. A vertex
sits on a grid edge, where the trilinear interpolant reduces to the blend of the gradients at the
edge's two samples with the vertex's own fraction ``t``, so the second kernel pass writes each
normal next to its vertex from those two gradients: no volume of gradients is made. A decider
cell's centre vertex lies inside its cell and gets the full trilinear blend of the cell's eight
corner gradients at its position (the same definition, not an average of its neighbours'
normals). Where the interpolated gradient is exactly zero (flat data at a tie) the normal is the
area-weighted mean of the normals of the triangles around the vertex instead.
"""

from __future__ import annotations

from functools import cache

import numba
import numpy as np

from .._threads import serial_below
from .._validate import as_choice, as_finite_scalar, as_flag, as_iso_values
from ..fields import Volume, as_volume, check_float32_vertices
from ..mesh import Mesh
from . import _extract_kernels as _k
from .exact import exact_table
from .symmetry import classic_polygons
from .table import (
    CENTRE,
    CORNERS,
    EDGE_AXIS,
    EDGES,
    FACE_GRID_CORNERS,
    decider_table,
    polygon_table,
    triangulate,
)

__all__ = ["METHODS", "edge_vertex", "interior_tables", "kernel_tables", "marching_cubes"]

METHODS = ("decider", "consistent", "classic", "exact")


def _flat_table(polygons_per_config):
    """Tables without ambiguous-face choices: one sub-case per configuration."""
    tri_start, tri_edges = [0], []
    for polygons in polygons_per_config:
        tri_edges.extend(triangulate(polygons))
        tri_start.append(len(tri_edges))
    return (
        np.zeros(256, dtype=np.int64),
        np.full((256, 6), -1, dtype=np.int64),
        np.arange(256, dtype=np.int64),
        np.array(tri_start, dtype=np.int64),
        np.array(tri_edges, dtype=np.int64).reshape(-1, 3),
    )


@cache
def kernel_tables(method: str):
    """``(n_amb, amb, sub_start, tri_start, tri_edges)`` of a method, as the kernels read them.

    For configuration ``c`` the triangles are ``tri_edges[tri_start[s]:tri_start[s + 1]]`` with
    ``s = sub_start[c] + d``, where bit m of ``d`` says the decider joins the above corners on face
    ``amb[c, m]`` (m < ``n_amb[c]``; always 0 for 'consistent' and 'classic').
    """
    method = as_choice(method, METHODS, "method")
    if method == "exact":
        amb, sub_start, _, _, _, tri_start, tri_edges, _, _ = exact_table()
        return (amb >= 0).sum(axis=1).astype(np.int64), amb, sub_start, tri_start, tri_edges
    if method == "decider":
        amb, sub_start, tri_start, tri_edges = decider_table()
        return (amb >= 0).sum(axis=1).astype(np.int64), amb, sub_start, tri_start, tri_edges.astype(np.int64)
    return _flat_table(polygon_table() if method == "consistent" else classic_polygons())


@cache
def interior_tables(method: str):
    """``(interior, entry_extra, extra_start, extra_weights)`` of a method, as the kernels read them.

    ``interior = (n_int, int_start, int_tests)``: the table entry of face sub-case s is
    ``int_start[s]`` plus the bits of its ``n_int[s]`` interior tests (only the exact method has
    any, :func:`volvis_edu.cubes.exact.exact_table`). Entry e has ``entry_extra[e]`` extra vertices,
    each a weighted mean of the cell's edge vertices (the rows
    ``extra_weights[extra_start[e]:extra_start[e + 1]]``); in the other tables that is a loop's centre.
    """
    method = as_choice(method, METHODS, "method")
    if method == "exact":
        _, _, n_int, int_start, int_tests, _, _, extra_start, extra_weights = exact_table()
    else:
        _, _, _, tri_start, tri_edges = kernel_tables(method)
        n_sub = len(tri_start) - 1
        n_int, int_start = np.zeros(n_sub, dtype=np.int64), np.arange(n_sub, dtype=np.int64)
        int_tests = np.full((n_sub, 4), -1, dtype=np.int64)
        extra_start, extra_weights = [0], []
        for s in range(n_sub):
            tris = tri_edges[tri_start[s] : tri_start[s + 1]]
            loop = sorted({int(e) for t in tris if CENTRE in t for e in t if e != CENTRE})
            if loop:
                extra_weights.append(np.bincount(loop, minlength=12) / len(loop))
            extra_start.append(len(extra_weights))
        extra_start = np.array(extra_start, dtype=np.int64)
        extra_weights = np.array(extra_weights, dtype=np.float64).reshape(-1, 12)
    return (n_int, int_start, int_tests), np.diff(extra_start), extra_start, extra_weights


def _chunks(work: np.ndarray, n_chunks: int) -> np.ndarray:
    """Plane boundaries splitting the planes into runs of about equal work."""
    n = len(work)
    n_chunks = max(1, min(n_chunks, n))
    cum = np.cumsum(work, dtype=np.float64)
    targets = cum[-1] * np.arange(1, n_chunks) / n_chunks
    cuts = np.searchsorted(cum, targets, side="right") + 1
    return np.unique(np.concatenate([[0], np.clip(cuts, 1, n - 1), [n]])).astype(np.int64)


def _extract(vol: Volume, iso: float, tables, interior_tables, with_normals: bool):
    """Vertices, faces, normals (None without ``with_normals``) and how many normals are zero."""
    data = vol.data
    nx, ny, nz = data.shape
    n_amb, amb, sub_start, tri_start, tri_edges = tables
    interior, entry_extra, extra_start, extra_weights = interior_tables
    corner_offsets = CORNERS
    plane_vertices = np.zeros(nx, dtype=np.int64)
    row_triangles = np.zeros((nx, ny), dtype=np.int64)
    trims = np.empty((nx, ny, 2), dtype=np.int64)  # per row of samples: where a crossing can be
    threads = numba.get_num_threads()
    even = np.unique(np.linspace(0, nx, min(nx, 4 * threads) + 1).astype(np.int64))
    _k.count_kernel(
        data, iso, even, n_amb, amb, sub_start, tri_start, corner_offsets, FACE_GRID_CORNERS,
        interior, entry_extra, plane_vertices, row_triangles, trims,
    )  # fmt: skip
    layer_triangles = row_triangles.sum(axis=1)
    vert_first = np.concatenate([[0], np.cumsum(plane_vertices)]).astype(np.int64)
    tri_first = np.concatenate([[0], np.cumsum(layer_triangles)]).astype(np.int64)
    n_vertices, n_triangles = int(vert_first[-1]), int(tri_first[-1])
    verts = np.empty((n_vertices, 3), dtype=np.float32)
    faces = np.empty((n_triangles, 3), dtype=np.int32 if n_vertices < 2**31 else np.int64)
    normals = np.empty((n_vertices if with_normals else 0, 3), dtype=np.float32)
    zeros = 0
    if n_triangles:
        work = plane_vertices + layer_triangles + ny * nz // 8  # the scan of empty cells costs too
        chunks = _chunks(work, 4 * threads)
        zeros = _k.emit_kernel(
            data, iso, chunks, vert_first, tri_first, row_triangles,
            n_amb, amb, sub_start, tri_start, tri_edges, corner_offsets, FACE_GRID_CORNERS,
            EDGES, EDGE_AXIS, CORNERS[EDGES[:, 0]],
            vol.origin, vol.spacing, verts, faces, normals, with_normals, interior, extra_start, extra_weights,
            trims,
        )  # fmt: skip
    return verts, faces, normals if with_normals else None, zeros


def edge_vertex(p0, p1, v0, v1, iso) -> np.ndarray:
    """Where the iso-value crosses the edge from point p0 (value v0) to p1 (value v1).

    Linear interpolation, as in every cell of :func:`marching_cubes` (the same function):
    ``p0 + t (p1 - p0)`` with ``t = (iso - v0) / (v1 - v0)``, kept 1e-6 of the edge away from the
    ends (see the module docstring on ties).

    Examples
    --------
    >>> edge_vertex([0, 0, 0], [1, 0, 0], 0.0, 10.0, 2.5)
    array([0.25, 0.  , 0.  ])
    """
    p0 = np.asarray(p0, dtype=np.float64)
    p1 = np.asarray(p1, dtype=np.float64)
    v0, v1, iso = (as_finite_scalar(v, name) for v, name in ((v0, "v0"), (v1, "v1"), (iso, "iso")))
    if (v0 >= iso) == (v1 >= iso):
        raise ValueError(f"the iso-value {iso} does not cross this edge (v0 = {v0}, v1 = {v1})")
    return p0 + _k.edge_fraction(v0, v1, iso) * (p1 - p0)


def marching_cubes(volume, iso, *, method: str = "decider", normals: bool = True, spacing=None, origin=None):
    """Extract the isosurface ``f = iso`` of a 3D field as an indexed triangle mesh.

    Parameters
    ----------
    volume : Volume or array_like (nx, ny, nz)
        The sampled field. A plain array is taken with ``spacing`` and ``origin`` (default 1 and 0).
    iso : float or sequence of float
        The iso-value; a sequence gives one mesh per value.
    method : {'decider', 'consistent', 'classic', 'exact'}, optional
        How ambiguous faces (and, for 'exact', the cell's interior) are cut (see the module
        docstring). Default 'decider'.
    normals : bool, optional
        Compute vertex normals from the trilinearly interpolated central-difference gradient
        (unit length, pointing toward higher values; see the module docstring). They add 15-50 % to
        the extraction's time (measured at 256^3) and no memory beyond their own array. Default True.
    spacing, origin : float or sequence of 3 floats, optional
        Grid geometry for a plain array (not allowed with a Volume, which carries its own).

    Returns
    -------
    Mesh or list of Mesh
        Vertices in world coordinates (float32), one per intersected edge, placed by linear
        interpolation; triangles (int32) counter-clockwise seen from the higher values. An
        iso-value outside the data's range gives an empty mesh. A grid whose float32 vertices
        would overflow or collapse (coordinates beyond 1.7e38, or fewer than 256 float32 steps
        per cell, e.g. spacing 1 at origin 1e8) is refused with a ValueError: extract at origin
        0 and map the vertices in float64.

    Examples
    --------
    >>> import numpy as np
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 21)] * 3, indexing="ij")
    >>> ball = np.sqrt(x**2 + y**2 + z**2)
    >>> mesh = marching_cubes(ball, 0.6, spacing=0.1, origin=-1)
    >>> report = mesh.check()
    >>> report.closed, report.euler_characteristic, round(report.volume, 2)  # 4/3 pi 0.6^3 = 0.905
    (True, 2, 0.89)
    >>> [m.n_faces for m in marching_cubes(ball, [0.3, 0.6], normals=False)]
    [320, 1304]
    """
    vol = as_volume(volume, ndim=3, spacing=spacing, origin=origin)
    check_float32_vertices(vol)
    method = as_choice(method, METHODS, "method")
    normals = as_flag(normals, "normals")
    isos, single = as_iso_values(iso)
    tables = kernel_tables(method)
    meshes = []
    with serial_below(vol.data.size):
        for value in isos:
            verts, faces, nrm, zeros = _extract(vol, value, tables, interior_tables(method), bool(normals))
            mesh = Mesh._trusted(verts, faces, nrm)
            if zeros:
                mesh.fill_flat_normals()
            meshes.append(mesh)
    return meshes[0] if single else meshes
