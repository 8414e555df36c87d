"""Numba kernels of marching cubes: an edge-first march in two passes over x-slabs.

Read them next to lesson 04. The volume is ``data[i, j, k]`` (i = x, k = z fastest in memory).
The planes i = const are split into chunks that run in parallel; inside a chunk the cells are
visited layer by layer (between planes i and i + 1), row by row (j), along z (k).

Pass 1 (:func:`count_kernel`) counts, per x-plane, the intersected edges that start in the plane
(x-edges toward the next plane, y- and z-edges inside it) and, per row of cells, the triangles.
Prefix sums of these counts give every plane's first vertex and every layer's first triangle, so
pass 2 (:func:`emit_kernel`) writes vertices and triangles straight into output arrays of the
exact size: no growing lists, no merge of per-thread pieces, no duplicate vertices to weld.

Each intersected edge gets exactly one vertex. Pass 2 numbers the edges of a plane in a fixed
order (sample by sample: x-edge, y-edge, z-edge) and keeps, for the two planes of the current
layer, a map from edge to vertex number; a cell looks up its 12 edges there.

Both passes first classify the samples of a plane (1: value >= iso, "above") into a byte array;
every later test is on these bytes, and the loops over a row have no branches, so the compiler
can vectorise them. Corner numbering and tables: :mod:`volvis_edu.cubes.table`.
"""

import numpy as np
from numba import njit, prange

from .decider import joins_above

#: Smallest distance of a vertex from a sample, as a fraction of its edge (see :func:`_crossing`).
TIE_OFFSET = 1e-6
#: Edge number 12 in a triangle: the cell's extra centre vertex (decider sub-cases only).
CENTRE = 12


@njit(cache=True, inline="always")
def _classify_plane(data, i, iso, bits):
    """bits[j, k] = 1 where sample (i, j, k) is above the iso-value."""
    ny, nz = bits.shape
    for j in range(ny):
        for k in range(nz):
            bits[j, k] = data[i, j, k] >= iso


@njit(cache=True, inline="always")
def _row_codes(p, q, j, codes):
    """The 4 lower corners of every cell of row j, as bits v0 | v1 | v2 | v3.

    Corners v0..v3 of cell (i, j, k) are the samples (i, j), (i+1, j), (i+1, j+1), (i, j+1) at
    height k, and v4..v7 the same at height k + 1, so the cube index of cell k is
    ``codes[k] | codes[k + 1] << 4``: every code serves two cells.
    """
    for k in range(codes.shape[0]):
        codes[k] = p[j, k] | (q[j, k] << 1) | (q[j + 1, k] << 2) | (p[j + 1, k] << 3)


@njit(cache=True, inline="always")
def _corner_value(data, i, j, k, corner_offsets, n):
    return float(data[i + corner_offsets[n, 0], j + corner_offsets[n, 1], k + corner_offsets[n, 2]])


@njit(cache=True)
def _sub_case(data, i, j, k, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid):
    """The table row of a cell: its configuration's first sub-case, plus one bit per ambiguous
    face on which the asymptotic decider joins the above corners."""
    sub = sub_start[config]
    for m in range(n_amb[config]):
        face = amb[config, m]
        # The face's four samples in GRID order: the neighbouring cell reads the same samples in
        # the same order and so takes the same decision, bit for bit.
        f00 = _corner_value(data, i, j, k, corner_offsets, face_grid[face, 0])
        f10 = _corner_value(data, i, j, k, corner_offsets, face_grid[face, 1])
        f01 = _corner_value(data, i, j, k, corner_offsets, face_grid[face, 2])
        f11 = _corner_value(data, i, j, k, corner_offsets, face_grid[face, 3])
        if joins_above(f00, f10, f01, f11, iso):
            sub += 1 << m
    return sub


@njit(cache=True, parallel=True)
def count_kernel(
    data, iso, chunks, n_amb, amb, sub_start, tri_start, corner_offsets, face_grid,
    sub_centres, plane_vertices, row_triangles,
):  # fmt: skip
    """Pass 1: vertices of each plane (its edges' and its layer's centre vertices); triangles of
    each row of cells. ``sub_centres[s]`` is 1 when sub-case s has a centre vertex."""
    nx, ny, nz = data.shape
    # Triangles of each configuration, or -1 where a cell must look its sub-case up (it has an
    # ambiguous face: only in the decider's table).
    info = np.empty(256, dtype=np.int64)
    for c in range(256):
        info[c] = tri_start[sub_start[c] + 1] - tri_start[sub_start[c]] if n_amb[c] == 0 else -1
    for chunk in prange(len(chunks) - 1):
        p = np.empty((ny, nz), dtype=np.uint8)  # plane i
        q = np.empty((ny, nz), dtype=np.uint8)  # plane i + 1
        codes = np.empty(nz, dtype=np.uint8)
        _classify_plane(data, chunks[chunk], iso, p)
        for i in range(chunks[chunk], chunks[chunk + 1]):
            last = i + 1 == nx
            if not last:
                _classify_plane(data, i + 1, iso, q)
            # -- vertices: one per intersected edge starting at a sample of plane i
            nv = 0
            for j in range(ny):
                for k in range(nz - 1):
                    nv += p[j, k] ^ p[j, k + 1]  # z-edges
                if j + 1 < ny:
                    for k in range(nz):
                        nv += p[j, k] ^ p[j + 1, k]  # y-edges
                if not last:
                    for k in range(nz):
                        nv += p[j, k] ^ q[j, k]  # x-edges
            if last:
                plane_vertices[i] = nv
                break
            # -- triangles of the cells of layer i
            centres = 0
            for j in range(ny - 1):
                _row_codes(p, q, j, codes)
                lowest, highest = codes.min(), codes.max()
                if lowest == highest and (lowest == 0 or lowest == 15):
                    row_triangles[i, j] = 0  # the whole row of cells is below (or above): skip it
                    continue
                row = 0
                for k in range(nz - 1):
                    config = codes[k] | (codes[k + 1] << 4)  # the cube index
                    n = info[config]  # 0 for configurations 0 and 255: no surface
                    if n < 0:
                        sub = _sub_case(
                            data, i, j, k, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid
                        )
                        n = tri_start[sub + 1] - tri_start[sub]
                        centres += sub_centres[sub]
                    row += n
                row_triangles[i, j] = row
            # the centre vertices of layer i are numbered after the edge vertices of plane i
            plane_vertices[i] = nv + centres
            p, q = q, p


@njit(cache=True, inline="always")
def edge_fraction(v0, v1, iso):
    """How far along an edge (0 at the sample with value v0, 1 at v1) the iso-value is crossed."""
    # x = i + (iso - D(i)) / (D(i+1) - D(i)): where the line through the two samples meets iso.
    t = (iso - v0) / (v1 - v0)
    # Ties: a sample exactly at the iso-value counts as above, and the vertices of all its
    # intersected edges would land ON it (t = 0 or 1), making triangles of zero area. Keep every
    # vertex at least TIE_OFFSET of the edge away from the samples: the surface of
    # f >= iso - epsilon, a closed manifold without zero-area or duplicate triangles.
    return min(max(t, TIE_OFFSET), 1.0 - TIE_OFFSET)


@njit(cache=True, inline="always")
def _crossing(iso, i, j, k, axis, v0, v1, origin, spacing):
    """World position where the edge from sample (i, j, k) along ``axis`` meets the iso-value."""
    t = edge_fraction(v0, v1, iso)
    x = float(i)
    y = float(j)
    z = float(k)
    if axis == 0:
        x += t
    elif axis == 1:
        y += t
    else:
        z += t
    return origin[0] + x * spacing[0], origin[1] + y * spacing[1], origin[2] + z * spacing[2]


@njit(cache=True, inline="always")
def _vertex(verts, n, iso, i, j, k, axis, v0, v1, origin, spacing):
    """Write the vertex of the edge from sample (i, j, k) along ``axis``."""
    x, y, z = _crossing(iso, i, j, k, axis, v0, v1, origin, spacing)
    verts[n, 0] = x
    verts[n, 1] = y
    verts[n, 2] = z
    # Far from the origin float32 may not resolve TIE_OFFSET: then one float32 step.
    start = np.float32(origin[axis] + (i, j, k)[axis] * spacing[axis])
    end = np.float32(origin[axis] + ((i, j, k)[axis] + 1) * spacing[axis])
    if verts[n, axis] == start:
        verts[n, axis] = np.nextafter(start, end)
    elif verts[n, axis] == end:
        verts[n, axis] = np.nextafter(end, start)


@njit(cache=True)
def _centre(
    verts, n, data, iso, i, j, k, sub, tri_start, tri_edges, corner_offsets, edges, edge_axis, origin, spacing
):
    """Write the extra vertex of a cell: the mean of the vertices of the loop around it.

    Each edge of the loop appears in two of the triangles around the centre, so averaging over
    those triangles' other two corners weighs every edge alike.
    """
    sx = 0.0
    sy = 0.0
    sz = 0.0
    count = 0
    for t in range(tri_start[sub], tri_start[sub + 1]):
        if tri_edges[t, 0] != CENTRE:
            continue
        for m in (1, 2):
            e = tri_edges[t, m]
            a = edges[e, 0]
            b = edges[e, 1]
            ia = i + corner_offsets[a, 0]
            ja = j + corner_offsets[a, 1]
            ka = k + corner_offsets[a, 2]
            v0 = float(data[ia, ja, ka])
            v1 = float(data[i + corner_offsets[b, 0], j + corner_offsets[b, 1], k + corner_offsets[b, 2]])
            x, y, z = _crossing(iso, ia, ja, ka, edge_axis[e], v0, v1, origin, spacing)
            sx += x
            sy += y
            sz += z
            count += 1
    verts[n, 0] = sx / count
    verts[n, 1] = sy / count
    verts[n, 2] = sz / count


@njit(cache=True)
def _plane_edges(data, iso, i, p, q, flags, first, ids, write, verts, origin, spacing):
    """Number the intersected edges starting in plane i from ``first`` on (and write their vertices).

    ``p`` and ``q`` are the classified planes i and i + 1 (``q`` unused for the last plane);
    ``ids[axis, j, k]`` receives the vertex number of the edge from sample (i, j, k) along ``axis``.
    """
    nx, ny, nz = data.shape
    n = first
    for j in range(ny):
        # Which of the three edges starting at each sample of the row are intersected (bits x, y, z),
        # computed for the whole row first: branch-free, so it vectorises, and most samples are 0.
        for k in range(nz):
            flags[k] = 0
        if i + 1 < nx:
            for k in range(nz):
                flags[k] |= p[j, k] ^ q[j, k]
        if j + 1 < ny:
            for k in range(nz):
                flags[k] |= (p[j, k] ^ p[j + 1, k]) << 1
        for k in range(nz - 1):
            flags[k] |= (p[j, k] ^ p[j, k + 1]) << 2
        for k in range(nz):
            crossed = flags[k]
            if crossed == 0:
                continue
            v0 = float(data[i, j, k])
            if crossed & 1:
                ids[0, j, k] = n
                if write:
                    _vertex(verts, n, iso, i, j, k, 0, v0, float(data[i + 1, j, k]), origin, spacing)
                n += 1
            if crossed & 2:
                ids[1, j, k] = n
                if write:
                    _vertex(verts, n, iso, i, j, k, 1, v0, float(data[i, j + 1, k]), origin, spacing)
                n += 1
            if crossed & 4:
                ids[2, j, k] = n
                if write:
                    _vertex(verts, n, iso, i, j, k, 2, v0, float(data[i, j, k + 1]), origin, spacing)
                n += 1
    return n


@njit(cache=True, parallel=True)
def emit_kernel(
    data, iso, chunks, vert_first, tri_first, row_triangles,
    n_amb, amb, sub_start, tri_start, tri_edges, corner_offsets, face_grid, edges, edge_axis, edge_low,
    origin, spacing, verts, faces,
):  # fmt: skip
    """Pass 2: vertices and triangles, each chunk of planes [chunks[c], chunks[c+1]) in parallel."""
    nx, ny, nz = data.shape
    for chunk in prange(len(chunks) - 1):
        a = chunks[chunk]
        b = chunks[chunk + 1]
        p = np.empty((ny, nz), dtype=np.uint8)
        q = np.empty((ny, nz), dtype=np.uint8)
        r = np.empty((ny, nz), dtype=np.uint8)
        codes = np.empty(nz, dtype=np.uint8)
        flags = np.empty(nz, dtype=np.uint8)
        # Edge -> vertex maps: ids[side, axis, j, k] for the layer's two planes; which of the two
        # buffers is the lower plane alternates from layer to layer (``lower``).
        ids = np.empty((2, 3, ny, nz), dtype=faces.dtype)
        flat = ids.reshape(-1)
        where = np.empty(12, dtype=np.int64)  # position of edge e of cell (j=0, k=0) in ``flat``
        lower = 0
        _classify_plane(data, a, iso, p)
        if a + 1 < nx:
            _classify_plane(data, a + 1, iso, q)
        # ``centre``: the next free vertex number of the current plane, after its edges' vertices
        centre = _plane_edges(
            data, iso, a, p, q, flags, vert_first[a], ids[lower], True, verts, origin, spacing
        )
        for i in range(a, b):
            if i + 1 == nx:
                break
            # Plane i + 1's edges (x-edges need plane i + 2). It belongs to the next chunk when
            # i + 1 == b: number its edges (the same numbers that chunk gives them), write nothing.
            if i + 2 < nx:
                _classify_plane(data, i + 2, iso, r)
            upper_centre = _plane_edges(
                data,
                iso,
                i + 1,
                q,
                r,
                flags,
                vert_first[i + 1],
                ids[1 - lower],
                i + 1 < b,
                verts,
                origin,
                spacing,
            )
            for e in range(12):
                # Edge e of a cell starts at its corner edge_low[e] and runs along edge_axis[e].
                side = lower ^ edge_low[e, 0]
                where[e] = ((side * 3 + edge_axis[e]) * ny + edge_low[e, 1]) * nz + edge_low[e, 2]
            f = tri_first[i]
            for j in range(ny - 1):
                if row_triangles[i, j] == 0:
                    continue  # pass 1 saw no surface in this row
                _row_codes(p, q, j, codes)
                for k in range(nz - 1):
                    config = codes[k] | (codes[k + 1] << 4)
                    if config == 0 or config == 255:
                        continue
                    sub = sub_start[config]
                    if n_amb[config]:
                        sub = _sub_case(
                            data, i, j, k, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid
                        )
                    cell = j * nz + k
                    if tri_edges[tri_start[sub], 0] == CENTRE:
                        # a loop with an extra vertex (its triangles come first in the sub-case)
                        _centre(verts, centre, data, iso, i, j, k, sub, tri_start, tri_edges,
                                corner_offsets, edges, edge_axis, origin, spacing)  # fmt: skip
                        for t in range(tri_start[sub], tri_start[sub + 1]):
                            for m in range(3):
                                e = tri_edges[t, m]
                                faces[f, m] = centre if e == CENTRE else flat[where[e] + cell]
                            f += 1
                        centre += 1
                        continue
                    for t in range(tri_start[sub], tri_start[sub + 1]):
                        faces[f, 0] = flat[where[tri_edges[t, 0]] + cell]
                        faces[f, 1] = flat[where[tri_edges[t, 1]] + cell]
                        faces[f, 2] = flat[where[tri_edges[t, 2]] + cell]
                        f += 1
            p, q, r = q, r, p
            lower = 1 - lower
            centre = upper_centre


@njit(cache=True, parallel=True)
def normalize_kernel(normals):
    """Scale each row to unit length; rows of length 0 stay 0 (the caller fills them in)."""
    for n in prange(normals.shape[0]):
        length = np.sqrt(normals[n, 0] ** 2 + normals[n, 1] ** 2 + normals[n, 2] ** 2)
        if length > 0.0:
            normals[n, 0] /= length
            normals[n, 1] /= length
            normals[n, 2] /= length


@njit(cache=True, parallel=True)
def index_coords_kernel(verts, origin, spacing, first_plane, upper, out):
    """Fractional grid indices of world points, relative to plane ``first_plane``, clamped to the
    grid (float32 rounding may put a vertex a hair outside it)."""
    for n in prange(verts.shape[0]):
        for a in range(3):
            x = (verts[n, a] - origin[a]) / spacing[a]
            if a == 0:
                x -= first_plane
            out[n, a] = min(max(x, 0.0), upper[a])
