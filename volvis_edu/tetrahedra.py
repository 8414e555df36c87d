r"""Marching tetrahedra: cut every cube into 5 or 6 tetrahedra and contour each one.

Inside a tetrahedron the field is taken as the **linear** function through its four samples.
Its level set ``f = iso`` is a plane, so each tetrahedron holds at most one flat piece of surface:
a triangle (one corner on its own side) or a quadrilateral (two and two), cut into two triangles.
A linear function has no saddle, so unlike marching cubes (lesson 05) there is no ambiguous case
to decide: the 16-entry table below is the whole algorithm.

Numbering. Cube corners are those of :mod:`volvis_edu.cubes.table` (Lorensen & Cline, from 0)::

    v0 (0,0,0)  v1 (1,0,0)  v2 (1,1,0)  v3 (0,1,0)  v4 (0,0,1)  v5 (1,0,1)  v6 (1,1,1)  v7 (0,1,1)

A tetrahedron is 4 corner numbers ``(t0, t1, t2, t3)``, always listed with positive orientation
(``det(t1 - t0, t2 - t0, t3 - t0) > 0``); its edges are :data:`TET_EDGES`, edge m from corner
``TET_EDGES[m, 0]`` to ``TET_EDGES[m, 1]``.

The two splits (:func:`cube_tetrahedra`):

``split=6``
    The six tetrahedra around the main diagonal v0-v6, one per path v0 -> v6 along the three
    axes (Kuhn's triangulation). Every face of the cube is cut by the diagonal from its lowest to
    its highest corner, the same in every cube, so neighbours always match.
``split=5``
    One central tetrahedron on four corners no two of which share an edge, plus the four corner
    tetrahedra cut off around it. The central one is v0, v2, v5, v7 (the corners of even
    coordinate sum) in an even cube and v1, v3, v4, v6 in an odd one. The face diagonals of a
    cube are the edges of its central tetrahedron, so neighbouring cubes only agree when the
    choice **alternates** like a checkerboard: the parity of cell (i, j, k) is ``(i + j + k) % 2``.
    Without that flip (``flip=False``, for teaching) two cubes cut their shared face along
    different diagonals and the surface cracks open there.

The tetra table (:func:`tetra_table`) is derived from the tetrahedron's geometry: for each of the
16 configurations (bit n set when corner n is >= iso) the intersected edges are put in order
around the direction from the below corners to the above ones, so every triangle is counter-
clockwise seen from the higher values: the orientation of :func:`volvis_edu.marching_cubes`,
with right-hand normals toward increasing values. Up to the tetrahedron's 24 symmetries and the
complement there are two non-empty classes: one triangle (8 configurations), one quadrilateral
(6 configurations).

Shared vertices and ties follow marching cubes: each intersected cube edge or diagonal gets one
vertex (linear interpolation, :func:`volvis_edu._fields_kernels.edge_fraction`, the same function
marching cubes uses), a corner equal to the iso-value counts as above, and no vertex comes closer
than 1e-6 of its edge to a sample, so integer data at an integer iso-value gives no zero-area or
duplicate triangles.

Normals. A vertex on the edge from sample a to sample b, at fraction ``t`` of it, gets the
normal ``(1 - t) grad(a) + t grad(b)`` scaled to unit length, with grad the central-difference
gradient of the samples (:func:`volvis_edu.gradient`: one-sided differences on the volume's
border); it points toward higher values. This is the gradient's linear interpolation along the
tetrahedron's edge, consistent with the piecewise-linear field inside each tetrahedron. On a cube
edge it equals the trilinearly interpolated gradient of :func:`volvis_edu.marching_cubes`; on a
face or body diagonal it does not (the trilinear blend there also weighs the cell's other
corners). The second kernel pass writes each normal next to its vertex: no volume of gradients
is made. Where the blend is exactly zero (flat data at a tie) the normal is the area-weighted
mean of the normals of the triangles around the vertex instead.
"""

from __future__ import annotations

from functools import cache
from itertools import permutations
from numbers import Real

import numba
import numpy as np

from . import _tetrahedra_kernels as _k
from ._fields_kernels import edge_fraction
from ._threads import serial_below
from ._validate import as_finite_scalar, as_flag, as_iso_values
from .cubes.table import CORNERS
from .fields import Volume, as_volume, check_float32_vertices
from .mesh import Mesh

__all__ = [
    "EDGE_TYPES",
    "SPLITS",
    "TET_EDGES",
    "cell_edge_keys",
    "cell_parity",
    "cube_tetrahedra",
    "dividing_point_errors",
    "fusion_error",
    "marching_tetrahedra",
    "multires_tetrahedra",
    "tetra_case",
    "tetra_table",
    "tetra_triangles",
]

SPLITS = (5, 6)

#: ``TET_EDGES[m]`` = the two corners (0..3) of edge m of a tetrahedron.
TET_EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]], dtype=np.int64)

#: The kinds of grid edge a tetrahedron edge can be, keyed by their lower sample (i, j, k):
#: ``EDGE_TYPES[t] = (start offset, end offset)``. 0-2: the x-, y-, z-edge; 3-8: the two diagonals
#: of the face square normal to x, y, z ("main" from its lowest corner to its highest, "anti"
#: the other one); 9: the cube's main diagonal (6-split only).
EDGE_TYPES = np.array(
    [
        [[0, 0, 0], [1, 0, 0]],
        [[0, 0, 0], [0, 1, 0]],
        [[0, 0, 0], [0, 0, 1]],
        [[0, 0, 0], [0, 1, 1]],  # face normal to x, main
        [[0, 1, 0], [0, 0, 1]],  # face normal to x, anti
        [[0, 0, 0], [1, 0, 1]],  # face normal to y, main
        [[1, 0, 0], [0, 0, 1]],  # face normal to y, anti
        [[0, 0, 0], [1, 1, 0]],  # face normal to z, main
        [[1, 0, 0], [0, 1, 0]],  # face normal to z, anti
        [[0, 0, 0], [1, 1, 1]],  # main diagonal of the cube
    ],
    dtype=np.int64,
)


def _orientation(points) -> float:
    p = np.asarray(points, dtype=np.float64)
    return float(np.linalg.det(np.stack([p[1] - p[0], p[2] - p[0], p[3] - p[0]])))


def _positive(tet) -> tuple[int, ...]:
    """The tetrahedron's corners reordered (two swapped if needed) to positive orientation."""
    tet = list(tet)
    if _orientation(CORNERS[tet]) < 0:
        tet[2], tet[3] = tet[3], tet[2]
    return tuple(int(c) for c in tet)


def _corner_number(xyz) -> int:
    return int(np.flatnonzero((CORNERS == np.asarray(xyz)).all(axis=1))[0])


def _as_split(split) -> int:
    if isinstance(split, bool) or not isinstance(split, Real | np.integer) or split not in SPLITS:
        raise ValueError(f"split must be 5 or 6 (tetrahedra per cube), got {split!r}")
    return SPLITS[SPLITS.index(split)]  # the plain int equal to split (which may be 6.0 or np.int64(6))


@cache
def _cube_tetrahedra(split: int, parity: int) -> np.ndarray:
    tets = []
    if split == 6:
        # One tetrahedron per monotone path from v0 to v6: step along axis a, then b, then c.
        for a, b, _ in permutations(range(3)):
            p1 = np.eye(3, dtype=np.int64)[a]
            p2 = p1 + np.eye(3, dtype=np.int64)[b]
            tets.append(_positive([0, _corner_number(p1), _corner_number(p2), 6]))
    else:
        # The corners of coordinate-sum parity `parity` are pairwise diagonal: the central
        # tetrahedron. Each other corner with its three axis neighbours is a corner tetrahedron.
        kept = [n for n in range(8) if CORNERS[n].sum() % 2 == parity]
        tets.append(_positive(kept))
        for n in range(8):
            if n in kept:
                continue
            neighbours = [m for m in kept if np.abs(CORNERS[m] - CORNERS[n]).sum() == 1]
            tets.append(_positive([n, *neighbours]))
    out = np.array(tets, dtype=np.int64)
    out.setflags(write=False)
    return out


def cube_tetrahedra(split: int = 6, parity: int = 0) -> np.ndarray:
    """The tetrahedra a cube is cut into, as corner numbers (v0..v7 as in marching cubes).

    Parameters
    ----------
    split : {5, 6}
        6: six tetrahedra around the main diagonal v0-v6. 5: a central tetrahedron and four
        corner ones.
    parity : {0, 1}
        For the 5-split: 0 puts the central tetrahedron on v0, v2, v5, v7 (the corners of even
        coordinate sum), 1 on v1, v3, v4, v6. A cell (i, j, k) takes ``(i + j + k) % 2``
        (:func:`cell_parity`) so that neighbouring cubes cut their shared face alike. The 6-split
        ignores it.

    Returns
    -------
    ndarray of int64, shape (split, 4)
        One row per tetrahedron, its corners in positive orientation (read-only).

    Examples
    --------
    >>> cube_tetrahedra(5, parity=0)[0]  # the central tetrahedron of an even cube
    array([0, 2, 7, 5])
    >>> cube_tetrahedra(6).shape
    (6, 4)
    """
    split = _as_split(split)
    if parity not in (0, 1) or isinstance(parity, bool):
        raise ValueError(f"parity must be 0 or 1, got {parity!r}")
    return _cube_tetrahedra(split, int(parity))


def cell_parity(i: int, j: int, k: int) -> int:
    """Which 5-split a cell takes: ``(i + j + k) % 2`` (the checkerboard of alternating flips).

    Examples
    --------
    >>> cell_parity(0, 0, 0), cell_parity(1, 0, 0), cell_parity(1, 1, 0)
    (0, 1, 0)
    """
    return int(i + j + k) % 2


def _edge_key(a: int, b: int) -> tuple[int, int, int, int]:
    """The grid edge from cube corner a to corner b as (di, dj, dk, type) of :data:`EDGE_TYPES`."""
    pa, pb = CORNERS[a], CORNERS[b]
    low = np.minimum(pa, pb)
    for t, (start, end) in enumerate(EDGE_TYPES):
        ends = {tuple(low + start), tuple(low + end)}
        if ends == {tuple(pa), tuple(pb)}:
            di, dj, dk = (int(x) for x in low)
            return (di, dj, dk, t)
    raise ValueError(f"corners {a} and {b} are not joined by a grid edge or diagonal")


@cache
def cell_edge_keys(split: int = 6, parity: int = 0) -> np.ndarray:
    """For each tetrahedron of :func:`cube_tetrahedra` and each of its 6 edges: which grid edge
    it is, as ``(di, dj, dk, type)`` relative to the cell's lower corner (see :data:`EDGE_TYPES`).

    Two cells that share a face find the same keys for its diagonal exactly when they cut it
    alike: this is how the kernels share one vertex per edge.

    Examples
    --------
    >>> cell_edge_keys(6)[0, 2]  # edge v0-v6 of the first tetrahedron: the main diagonal
    array([0, 0, 0, 9])
    """
    tets = cube_tetrahedra(split, parity)
    keys = np.array([[_edge_key(tet[a], tet[b]) for a, b in TET_EDGES] for tet in tets], dtype=np.int64)
    keys.setflags(write=False)
    return keys


# ---------------------------------------------------------------------------------------------
# one tetrahedron
# ---------------------------------------------------------------------------------------------

#: The reference tetrahedron the table is derived on (positively oriented).
_REFERENCE = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])


@cache
def tetra_table() -> tuple[tuple[tuple[int, int, int], ...], ...]:
    """The 16-entry triangle table of a positively oriented tetrahedron, built from its geometry.

    Entry ``case`` (bit n set when corner n is above) lists triangles as triples of edge numbers
    (:data:`TET_EDGES`). The intersected edges (one corner above, one below) are sorted by angle
    around the direction from the below corners' centre to the above corners' centre, so each
    triangle is counter-clockwise seen from the higher values; four edges make a quadrilateral,
    cut into two triangles from its lowest-numbered edge.

    Examples
    --------
    >>> tetra_table()[1]  # only corner 0 above: one triangle on the edges around it
    ((0, 2, 1),)
    >>> [len(t) for t in tetra_table()]
    [0, 1, 1, 2, 1, 2, 2, 1, 1, 2, 2, 1, 2, 1, 1, 0]
    """
    table: list[tuple[tuple[int, int, int], ...]] = []
    for case in range(16):
        above = [(case >> n) & 1 for n in range(4)]
        crossed = [m for m, (a, b) in enumerate(TET_EDGES) if above[a] != above[b]]
        if not crossed:
            table.append(())
            continue
        up = _REFERENCE[[n for n in range(4) if above[n]]].mean(axis=0)
        down = _REFERENCE[[n for n in range(4) if not above[n]]].mean(axis=0)
        d = (up - down) / np.linalg.norm(up - down)
        mids = np.array([_REFERENCE[TET_EDGES[m]].mean(axis=0) for m in crossed])
        r = mids - mids.mean(axis=0)
        u = r[0] - (r[0] @ d) * d
        u /= np.linalg.norm(u)
        w = np.cross(d, u)
        # counter-clockwise around d (right-hand rule): the normal of the fan points along d
        ring = [crossed[n] for n in np.argsort(np.arctan2(r @ w, r @ u))]
        start = ring.index(min(ring))
        ring = ring[start:] + ring[:start]
        table.append(tuple((ring[0], ring[n], ring[n + 1]) for n in range(1, len(ring) - 1)))
    return tuple(table)


def tetra_case(values, iso) -> int:
    """The configuration 0..15 of one tetrahedron: bit n set when ``values[n] >= iso``.

    Examples
    --------
    >>> tetra_case([0.5, -1.0, 2.0, 0.0], 0.0)  # corners 0, 2 and 3 above (3 counts: ties are above)
    13
    """
    v = _as_values(values)
    iso = as_finite_scalar(iso, "iso")
    return int(sum(1 << n for n in range(4) if v[n] >= iso))


def _as_values(values) -> np.ndarray:
    try:
        v = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("values must be 4 numbers, one per corner of the tetrahedron") from None
    if v.shape != (4,):
        raise ValueError(f"values must have shape (4,) (one per corner), got {v.shape}")
    if not np.isfinite(v).all():
        raise ValueError("values must be finite")
    return v


def tetra_triangles(points, values, iso) -> np.ndarray:
    """The piece of the surface ``f = iso`` inside one tetrahedron, as triangles of points.

    Parameters
    ----------
    points : array_like (4, 3)
        The corners of the tetrahedron (any orientation, not flat).
    values : array_like (4,)
        The field at the corners; inside, the field is the linear function through them.
    iso : float

    Returns
    -------
    ndarray of float64, shape (m, 3, 3)
        m = 0, 1 or 2 triangles, each counter-clockwise seen from the higher values (its
        right-hand normal points toward increasing f). Vertices by linear interpolation along the
        edges, as in :func:`marching_tetrahedra`.

    Examples
    --------
    >>> tet = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> tri = tetra_triangles(tet, [1.0, 0.0, 0.0, 0.0], 0.5)
    >>> tri.shape, tri[0].tolist()
    ((1, 3, 3), [[0.5, 0.0, 0.0], [0.0, 0.0, 0.5], [0.0, 0.5, 0.0]])
    """
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("points must be a (4, 3) array of numbers") from None
    if p.shape != (4, 3):
        raise ValueError(f"points must have shape (4, 3) (the corners of a tetrahedron), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("points must be finite")
    v = _as_values(values)
    iso = as_finite_scalar(iso, "iso")
    volume = _orientation(p)
    scale = max(float(np.abs(p - p[0]).max()), 1e-300) ** 3
    if abs(volume) <= 1e-12 * scale:
        raise ValueError("points are flat (coplanar): they do not span a tetrahedron")
    out = []
    for tri in tetra_table()[tetra_case(v, iso)]:
        corners = []
        for m in tri:
            a, b = TET_EDGES[m]
            corners.append(p[a] + edge_fraction(v[a], v[b], iso) * (p[b] - p[a]))
        out.append(corners if volume > 0 else corners[::-1])  # the table is for positive orientation
    return np.array(out, dtype=np.float64).reshape(-1, 3, 3)


def fusion_error(p0, p1, v0, vm, v1, iso) -> float:
    """What fusing an edge costs: the error metrics of multi-resolution tetrahedra (seed 003).

    A fine level has samples ``v0`` at ``p0``, ``vm`` at the edge's midpoint and ``v1`` at
    ``p1``; fusing drops the midpoint (the coarse level sees only ``v0`` and ``v1``). The
    **geometric error** is the distance between the iso-point on the fine edge (linear on each
    half) and the one on the coarse edge (linear on the whole). The **topological error**: when
    the two levels cross the iso-value a different number of times (the fine edge twice, the
    coarse one not at all), fusing would change the surface's topology; that costs ``inf``.

    Parameters
    ----------
    p0, p1 : array_like (3,)
        The ends of the edge.
    v0, vm, v1 : float
        The field at p0, at the midpoint (p0 + p1) / 2, and at p1.
    iso : float

    Returns
    -------
    float
        0 where neither level crosses; the distance between the two iso-points where both cross
        once; ``inf`` where only the fine level crosses (twice).

    Examples
    --------
    >>> fusion_error([0, 0, 0], [2, 0, 0], -1.0, 0.5, 1.0, 0.0)  # fine x = 2/3, coarse x = 1
    0.33333333333333337
    >>> fusion_error([0, 0, 0], [2, 0, 0], -1.0, 0.0, 1.0, 0.5)  # the midpoint is linear: no error
    0.0
    >>> fusion_error([0, 0, 0], [2, 0, 0], 1.0, -1.0, 1.0, 0.0)  # a dent the coarse level misses
    inf
    """
    a, b = (np.asarray(p, dtype=np.float64) for p in (p0, p1))
    if a.shape != (3,) or b.shape != (3,):
        raise ValueError(f"p0 and p1 must be points (3 numbers each), got shapes {a.shape} and {b.shape}")
    v0, vm, v1, iso = (
        as_finite_scalar(v, name) for v, name in ((v0, "v0"), (vm, "vm"), (v1, "v1"), (iso, "iso"))
    )
    return float(_k.edge_fusion_error(a, b, v0, vm, v1, iso))


# ---------------------------------------------------------------------------------------------
# the march
# ---------------------------------------------------------------------------------------------


@cache
def _cell_tables(split: int, flip: bool):
    """The tetra table expanded to the cube, as the kernels read it: ``(mode, start, keys)``.

    For cell parity P and cube configuration c (bit n: corner v_n above), the triangles of all
    the cell's tetrahedra are ``keys[start[P, c]:start[P, c + 1]]``, each corner given as the
    key (di, dj, dk, type) of its grid edge (:func:`cell_edge_keys`).
    """
    mode = 0 if split == 6 else (1 if flip else 2)
    table = tetra_table()
    start = np.zeros((2, 257), dtype=np.int64)
    keys: list[np.ndarray] = []
    for parity in (0, 1):
        p = parity if mode == 1 else 0
        tets, tet_keys = cube_tetrahedra(split, p), cell_edge_keys(split, p)
        for config in range(256):
            start[parity, config] = len(keys)
            for tet, edge_keys in zip(tets, tet_keys, strict=True):
                case = sum(((config >> int(tet[n])) & 1) << n for n in range(4))
                keys.extend(edge_keys[list(tri)] for tri in table[case])
        start[parity, 256] = len(keys)
    return mode, start, np.ascontiguousarray(np.array(keys, dtype=np.int64).reshape(-1, 3, 4))


def _chunks(n_planes: int, n_chunks: int) -> np.ndarray:
    """Plane boundaries of the slabs the kernels run in parallel (the result does not depend on them)."""
    return np.unique(np.linspace(0, n_planes, min(n_planes, n_chunks) + 1).astype(np.int64))


def _extract(vol: Volume, iso: float, split: int, flip: bool, with_normals: bool):
    """Vertices, faces, normals (None without ``with_normals``) and how many normals are zero."""
    data = vol.data
    nx, ny, _ = data.shape
    mode, cell_start, cell_keys = _cell_tables(split, flip)
    chunks = _chunks(nx, 4 * numba.get_num_threads())
    plane_vertices = np.zeros(nx, dtype=np.int64)
    row_triangles = np.zeros((nx, ny), dtype=np.int64)
    _k.count_kernel(
        data,
        iso,
        chunks,
        mode,
        EDGE_TYPES,
        cell_start,
        vol.origin,
        vol.spacing,
        plane_vertices,
        row_triangles,
    )
    vert_first = np.concatenate([[0], np.cumsum(plane_vertices)]).astype(np.int64)
    tri_first = np.concatenate([[0], np.cumsum(row_triangles.sum(axis=1))]).astype(np.int64)
    n_vertices, n_triangles = int(vert_first[-1]), int(tri_first[-1])
    verts = np.empty((n_vertices, 3), dtype=np.float32)
    faces = np.empty((n_triangles, 3), dtype=np.int32 if n_vertices < 2**31 else np.int64)
    normals = np.empty((n_vertices if with_normals else 0, 3), dtype=np.float32)
    zeros = 0
    if n_triangles:
        zeros = _k.emit_kernel(
            data, iso, chunks, mode, EDGE_TYPES, cell_start, cell_keys, vert_first, tri_first,
            row_triangles, vol.origin, vol.spacing, verts, faces, normals, with_normals,
        )  # fmt: skip
    return verts, faces, normals if with_normals else None, zeros


def marching_tetrahedra(
    volume, iso, *, split: int = 6, normals: bool = True, flip: bool = True, spacing=None, origin=None
):
    """Extract the isosurface ``f = iso`` by cutting every cell into tetrahedra.

    Parameters
    ----------
    volume : Volume or array_like (nx, ny, nz)
        The sampled field. A plain array is taken with ``spacing`` and ``origin`` (default 1 and 0).
    iso : float or sequence of float
        The iso-value; a sequence gives one mesh per value.
    split : {6, 5}, optional
        Tetrahedra per cube (see the module docstring). Default 6.
    normals : bool, optional
        Vertex normals: the central-difference gradients of the two samples of the vertex's
        edge, blended with the vertex's fraction ``t`` along it, ``(1 - t) grad(a) + t grad(b)``,
        and scaled to unit length (toward higher values). That is the gradient's linear
        interpolation along the tetrahedron's edge; on cube edges it equals the trilinear
        interpolation of :func:`volvis_edu.marching_cubes`, on face and body diagonals it does
        not (see the module docstring). Default True.
    flip : bool, optional
        5-split only: alternate the split from cell to cell (checkerboard) so that neighbouring
        cubes cut their shared face along the same diagonal. ``False`` exists to show the cracks
        that appear without it (lesson 06); the 6-split needs no flip and ignores it.
    spacing, origin : float or sequence of 3 floats, optional
        Grid geometry for a plain array (not allowed with a Volume, which carries its own).

    Returns
    -------
    Mesh or list of Mesh
        Vertices in world coordinates (float32), one per intersected cube edge or diagonal;
        triangles (int32) counter-clockwise seen from the higher values. An iso-value outside the
        data's range gives an empty mesh. A grid whose float32 vertices would overflow or
        collapse is refused with a ValueError, as in :func:`~volvis_edu.marching_cubes`.

    Examples
    --------
    >>> import numpy as np
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 21)] * 3, indexing="ij")
    >>> ball = np.sqrt(x**2 + y**2 + z**2)
    >>> mesh = marching_tetrahedra(ball, 0.6, spacing=0.1, origin=-1)
    >>> report = mesh.check()
    >>> report.closed, report.euler_characteristic, round(report.volume, 2)  # 4/3 pi 0.6^3 = 0.905
    (True, 2, 0.89)
    >>> [m.n_faces for m in marching_tetrahedra(ball, [0.3, 0.6], split=5, normals=False)]
    [776, 3172]
    """
    vol = as_volume(volume, ndim=3, spacing=spacing, origin=origin)
    check_float32_vertices(vol)
    split = _as_split(split)
    normals = as_flag(normals, "normals")
    flip = as_flag(flip, "flip")
    isos, single = as_iso_values(iso)
    meshes = []
    with serial_below(vol.data.size):
        for value in isos:
            verts, faces, nrm, zeros = _extract(vol, value, split, flip, normals)
            mesh = Mesh._trusted(verts, faces, nrm)
            if zeros:
                mesh.fill_flat_normals()
            meshes.append(mesh)
    return meshes[0] if single else meshes


# ---------------------------------------------------------------------------------------------
# multi-resolution (Zhou, Chen & Kaufman 1997): adaptive subdivision and fusion of tetrahedra
# ---------------------------------------------------------------------------------------------


def _hierarchy_volume(volume, iso, spacing, origin):
    vol = as_volume(volume, ndim=3, spacing=spacing, origin=origin)
    n = vol.data.shape[0]
    levels = n.bit_length() - 1
    if len(set(vol.data.shape)) != 1 or n < 3 or n != (1 << levels) + 1:
        raise ValueError(
            f"volume must have 2^L + 1 samples along every axis (5, 9, 17, 33, 65, ...), got shape {vol.data.shape}"
        )
    return vol, levels, as_finite_scalar(iso, "iso")


def dividing_point_errors(volume, iso, *, spacing=None, origin=None) -> np.ndarray:
    """The fusion error of every dividing point of the tetrahedral hierarchy, saturated.

    The hierarchy (see :func:`multires_tetrahedra`) bisects tetrahedra at the midpoints of their
    refinement edges; every such midpoint is a grid sample, the **dividing point**. Its error is
    the largest :func:`fusion_error` over the tetrahedra bisected there (the distance between the
    iso-point with the dividing point, new, and without it, old; ``inf`` where dropping it would
    change the topology), and then the largest error of every dividing point below it in the
    hierarchy: fusing a tetrahedron fuses all its descendants too.

    Returns
    -------
    ndarray, the volume's shape, float64
        The error at each sample (0 at the corners of the box, which divide nothing).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(-1, 1, 9)
    >>> plane = np.broadcast_to(x[:, None, None], (9, 9, 9))  # linear: no dividing point moves the surface
    >>> float(dividing_point_errors(plane, 0.1).max())
    0.0
    """
    vol, levels, iso = _hierarchy_volume(volume, iso, spacing, origin)
    n_pairs = 6 * (1 << (3 * levels))
    err = _k.dividing_errors(vol.data, iso, vol.spacing, n_pairs)
    return err.reshape(vol.data.shape)


@cache
def _tri_arrays():
    table = tetra_table()
    count = np.array([len(t) for t in table], dtype=np.int64)
    edges = np.zeros((16, 2, 3), dtype=np.int64)
    for case, triangles in enumerate(table):
        for t, tri in enumerate(triangles):
            edges[case, t] = tri
    return count, edges


def multires_tetrahedra(volume, iso, tolerance, *, spacing=None, origin=None, errors=None):
    """An adaptive marching-tetrahedra surface: fine tetrahedra only where fusing them would cost
    more than ``tolerance`` (Zhou, Chen & Kaufman 1997).

    The volume must have ``2^L + 1`` samples along each axis. Its box is cut into six Kuhn
    tetrahedra; a tetrahedron is **subdivided** by bisecting its refinement edge at the dividing
    point (Maubach 1995: three bisections give tetrahedra of half the size, down to the 6-split of
    every cell). Read bottom-up this is **fusion**: the tetrahedra around a dividing point are
    merged back (the point removed) wherever its saturated error
    (:func:`dividing_point_errors`) is at most ``tolerance``. Since a dividing point is kept or
    removed in every tetrahedron around it, and never kept while one it depends on is removed,
    neighbouring tetrahedra always share their faces: the surface has no cracks.

    Parameters
    ----------
    volume : Volume or array_like (n, n, n), n = 2^L + 1
    iso : float
    tolerance : float
        The geometric error allowed, in world units. Topological errors are infinite, so any finite
        tolerance keeps every dividing point that would change the topology; ``0`` gives the finest
        surface wherever a dividing point moves it at all, ``inf`` the six root tetrahedra.
    errors : ndarray, optional
        :func:`dividing_point_errors` of this volume and iso-value, to reuse for several tolerances.

    Returns
    -------
    Mesh
        Shared vertices (one per crossed tetrahedron edge), triangles counter-clockwise seen from
        the higher values, no normals.

    Examples
    --------
    >>> import numpy as np
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 17)] * 3, indexing="ij")
    >>> ball = np.sqrt(x**2 + y**2 + z**2)
    >>> fine = multires_tetrahedra(ball, 0.6, 0.0, spacing=0.125, origin=-1)
    >>> coarse = multires_tetrahedra(ball, 0.6, 0.05, spacing=0.125, origin=-1)
    >>> coarse.n_faces < fine.n_faces, coarse.check().closed, fine.check().closed
    (True, True, True)
    """
    vol, _, iso = _hierarchy_volume(volume, iso, spacing, origin)
    if isinstance(tolerance, Real) and tolerance == np.inf:
        tolerance = np.inf
    else:
        tolerance = as_finite_scalar(tolerance, "tolerance")
    if tolerance < 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance}")
    err = dividing_point_errors(vol, iso) if errors is None else np.asarray(errors, dtype=np.float64)
    if err.shape != vol.data.shape:
        raise ValueError(f"errors must have the volume's shape {vol.data.shape}, got {err.shape}")
    err = err.reshape(-1)
    count, edges = _tri_arrays()
    dummy = np.empty((0, 3, 2), dtype=np.int64)
    _, n_tri = _k.adaptive_leaves(vol.data, iso, err, tolerance, count, edges, False, dummy)
    segments = np.empty((n_tri, 3, 2), dtype=np.int64)
    _k.adaptive_leaves(vol.data, iso, err, tolerance, count, edges, True, segments)
    lo, hi = np.minimum(segments[..., 0], segments[..., 1]), np.maximum(segments[..., 0], segments[..., 1])
    keys = lo * vol.data.size + hi
    unique, faces = np.unique(keys.reshape(-1), return_inverse=True)
    verts = np.empty((len(unique), 3), dtype=np.float64)
    _k.segment_vertices(
        vol.data, iso, unique // vol.data.size, unique % vol.data.size, vol.origin, vol.spacing, verts
    )
    return Mesh(verts.astype(np.float32), faces.reshape(-1, 3).astype(np.int32))
