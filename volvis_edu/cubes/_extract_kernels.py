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
can vectorise them. Pass 1 also trims every row of samples to the span where it changes side
(:func:`_classify_row`); pass 2 reads and compares only the samples in those spans, and both
passes skip the rows of edges and cells whose rows of samples say no crossing can be there and
cut the others short, as VTK's flying edges does: empty space costs little. Pass 2 then reads a
row's flags (crossed edges, cut cells) 8 bytes at a time and skips the zero words. Corner numbering and tables:
:mod:`volvis_edu.cubes.table`.

Normals are written by pass 2 next to their vertices. A vertex lies on a grid edge, where the
trilinear interpolant of the central-difference gradient is the blend of the gradients at the
edge's two samples (:func:`_edge_normal`); a cell's centre vertex gets the full trilinear blend
of its cell's eight corner gradients (:func:`volvis_edu._fields_kernels.interpolated_gradient`), and so do the exact method's extra
vertices (a tube's ring, :mod:`volvis_edu.cubes.exact`). The gradients come from
:func:`volvis_edu._fields_kernels.central_difference`, computed where a vertex needs them: no
volume of gradients is ever held.
"""

import numpy as np
from numba import njit, prange

from .._fields_kernels import (
    central_difference,
    edge_fraction,
    interpolated_gradient,
    write_unit_normal,
)
from .decider import joins_above
from .exact import interior_bits

#: Edge number 12 in a triangle: the cell's first extra vertex (12 + x: extra vertex x).
CENTRE = 12


@njit(cache=True, inline="always")
def _row_cells(p, q, j, s, e, codes, configs, active):
    """The cube indices of the cells s..e-1 of row j into ``configs``, and ``active[k] = 1`` where
    cell k is cut (its index is neither 0 nor 255); ``active`` is zero elsewhere (it is padded to
    whole 8-byte words, see :func:`_words`)."""
    _fill(active, 0)
    _span_codes(p, q, j, s, e + 1, codes)
    # two simple loops rather than one: each of them vectorises
    cd, cf, ac = codes[s : e + 1], configs[s:e], active[s:e]
    for k in range(e - s):
        cf[k] = cd[k] | (cd[k + 1] << 4)
    for k in range(e - s):
        ac[k] = np.uint8(cf[k] + 1) > 1  # 0 and 255 (255 + 1 wraps to 0) are not cut


@njit(cache=True, inline="always")
def _fill(view, value):
    """``view[:] = value`` as a plain loop from 0, which compiles to a memset."""
    for k in range(view.shape[0]):
        view[k] = value


@njit(cache=True, inline="always")
def _span_codes(p, q, j, s, e, codes):
    """:func:`volvis_edu._fields_kernels.row_codes` for samples s..e-1 only."""
    # Every loop over part of a row runs over views from 0: an index that starts at an arbitrary
    # value might be negative, and Numba's wrap-around check would keep the loop from vectorising.
    p0, q0, q1, p1, cd = p[j, s:e], q[j, s:e], q[j + 1, s:e], p[j + 1, s:e], codes[s:e]
    for k in range(e - s):
        cd[k] = p0[k] | (q0[k] << 1) | (q1[k] << 2) | (p1[k] << 3)


# -- trimming: where in a row the surface can be ----------------------------------------------
#
# A row of samples (i, j, 0..nz-1) is trimmed to (a, b): its samples before a are all on the
# side of its first sample, those from b on on the side of its last, so every crossed z-edge of
# the row lies between a - 1 and b. A row without a crossed edge is (nz, 0). Pass 1 computes the
# trims while it classifies every sample; pass 2 classifies only the samples between a and b and
# fills the rest with the two end classes, and both passes visit only the part of a row of edges
# or cells where its rows' trims say a crossing can be (as VTK's flying edges does): in a volume
# that is mostly empty space most rows are then skipped at once, and the others are cut short.


@njit(cache=True, inline="always")
def _classify_row(data, i, j, iso, bits, trims):
    """Classify the samples of row (i, j) into ``bits[j]`` and write its trim into ``trims[j]``;
    returns the number of the row's crossed z-edges."""
    nz = bits.shape[1]
    for k in range(nz):
        bits[j, k] = data[i, j, k] >= iso
    changes = 0
    for k in range(nz - 1):
        changes += bits[j, k] ^ bits[j, k + 1]
    if changes == 0:
        trims[j, 0] = nz
        trims[j, 1] = 0
        return 0
    first = bits[j, 0]
    a = 1
    while bits[j, a] == first:
        a += 1
    last = bits[j, nz - 1]
    b = nz - 1
    while bits[j, b - 1] == last:
        b -= 1
    trims[j, 0] = a
    trims[j, 1] = b
    return changes


@njit(cache=True)
def _classify_plane_trimmed(data, i, iso, bits, trims):
    """Pass 1: ``bits[j, k] = 1`` where sample (i, j, k) is above the iso-value, and the rows' trims.
    Returns the number of crossed z-edges in the plane."""
    crossed = 0
    for j in range(bits.shape[0]):
        crossed += _classify_row(data, i, j, iso, bits, trims)
    return crossed


@njit(cache=True)
def _refill_plane(data, i, iso, bits, trims):
    """Pass 2: the same ``bits`` as :func:`_classify_plane_trimmed`, from the trims pass 1 left:
    only the samples between a row's a and b are read and compared, the rest are its end classes."""
    ny, nz = bits.shape
    for j in range(ny):
        a = trims[j, 0]
        b = trims[j, 1]
        first = np.uint8(data[i, j, 0] >= iso)
        if a >= nz:  # no crossed edge: the whole row is on one side
            _fill(bits[j], first)
            continue
        _fill(bits[j, :a], first)
        row, values = bits[j, a:b], data[i, j, a:b]  # views from 0: see _span_codes
        for k in range(b - a):
            row[k] = values[k] >= iso
        _fill(bits[j, b:], np.uint8(data[i, j, nz - 1] >= iso))


@njit(cache=True, inline="always")
def _pair_span(p, tp, jp, q, tq, jq, nz):
    """Samples [s, e) outside which row jp of ``p`` and row jq of ``q`` (trims ``tp``, ``tq``) are
    on the same side: only there can an edge between them be crossed."""
    s = min(tp[jp, 0], tq[jq, 0]) if p[jp, 0] == q[jq, 0] else 0
    e = max(tp[jp, 1], tq[jq, 1]) if p[jp, nz - 1] == q[jq, nz - 1] else nz
    return s, e


@njit(cache=True, inline="always")
def _edge_span(p, tp, q, tq, i, j, nx, ny, nz):
    """Samples [s, e) of row j of plane i (``p``; ``q`` the next plane) outside which none of the
    x-, y- and z-edges starting at its samples is crossed; s >= e: none anywhere."""
    s = tp[j, 0] - 1  # z-edges of the row: from a - 1 to b (none if it has no crossing)
    e = tp[j, 1]
    if i + 1 < nx:
        s1, e1 = _pair_span(p, tp, j, q, tq, j, nz)
        if s1 < e1:
            s = min(s, s1)
            e = max(e, e1)
    if j + 1 < ny:
        s1, e1 = _pair_span(p, tp, j, p, tp, j + 1, nz)
        if s1 < e1:
            s = min(s, s1)
            e = max(e, e1)
    return s, e


@njit(cache=True, inline="always")
def _cell_span(p, tp, q, tq, j, nz):
    """Cells [s, e) of row j of the layer between planes ``p`` and ``q`` outside which no cell is
    cut (its four rows of samples are on one side there); s >= e: no cell of the row is cut."""
    first = p[j, 0]
    if first == p[j + 1, 0] and first == q[j, 0] and first == q[j + 1, 0]:
        s = min(min(tp[j, 0], tp[j + 1, 0]), min(tq[j, 0], tq[j + 1, 0])) - 1
    else:
        s = 0
    last = p[j, nz - 1]
    if last == p[j + 1, nz - 1] and last == q[j, nz - 1] and last == q[j + 1, nz - 1]:
        e = min(max(max(tp[j, 1], tp[j + 1, 1]), max(tq[j, 1], tq[j + 1, 1])), nz - 1)
    else:
        e = nz - 1
    return s, e


@njit(cache=True, inline="always")
def _padded(n):
    """A zeroed byte array of at least n entries, in whole 8-byte words."""
    return np.zeros((n + 7) // 8 * 8, dtype=np.uint8)


@njit(cache=True, inline="always")
def _words(flags):
    """The bytes of ``flags`` 8 at a time: a row is mostly zeros, and a zero word skips 8 at once."""
    return flags.view(np.uint64)


@njit(cache=True, inline="always")
def _corner_value(data, i, j, k, corner_offsets, n):
    return float(data[i + corner_offsets[n, 0], j + corner_offsets[n, 1], k + corner_offsets[n, 2]])


@njit(cache=True)
def _sub_case(data, i, j, k, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid, interior):
    """The table entry of a cell: its configuration's first sub-case, plus one bit per ambiguous
    face on which the asymptotic decider joins the above corners; then, where that sub-case asks
    for them (only in the exact method's table), the interior tests' bits
    (:func:`volvis_edu.cubes.exact.interior_bits`)."""
    n_int, int_start, int_tests = interior[0], interior[1], interior[2]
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
    if n_int[sub] == 0:
        return int_start[sub]
    g = (
        _corner_value(data, i, j, k, corner_offsets, 0) - iso,
        _corner_value(data, i, j, k, corner_offsets, 1) - iso,
        _corner_value(data, i, j, k, corner_offsets, 2) - iso,
        _corner_value(data, i, j, k, corner_offsets, 3) - iso,
        _corner_value(data, i, j, k, corner_offsets, 4) - iso,
        _corner_value(data, i, j, k, corner_offsets, 5) - iso,
        _corner_value(data, i, j, k, corner_offsets, 6) - iso,
        _corner_value(data, i, j, k, corner_offsets, 7) - iso,
    )
    return int_start[sub] + interior_bits(g, n_int[sub], int_tests[sub])


@njit(cache=True)
def _direct_entries(n_amb, sub_start, interior):
    """Per configuration the table entry, or -1 where a cell must compute it (:func:`_sub_case`:
    it has ambiguous faces, or its one sub-case asks for interior tests)."""
    n_int, int_start = interior[0], interior[1]
    direct = np.empty(256, dtype=np.int64)
    for c in range(256):
        s = sub_start[c]
        direct[c] = int_start[s] if n_amb[c] == 0 and n_int[s] == 0 else -1
    return direct


@njit(cache=True, parallel=True)
def count_kernel(
    data, iso, chunks, n_amb, amb, sub_start, tri_start, corner_offsets, face_grid,
    interior, entry_extra, plane_vertices, row_triangles, trims,
):  # fmt: skip
    """Pass 1: vertices of each plane (its edges' and its layer's extra vertices); triangles of
    each row of cells; the trim of every row of samples into ``trims[i, j]`` (see
    :func:`_classify_row`). ``entry_extra[s]`` is the number of extra vertices of table entry s (a
    centre, a tube's ring); ``interior`` = (n_int, int_start, int_tests), see :func:`_sub_case`."""
    nx, ny, nz = data.shape
    # Triangles of each configuration, or -1 where a cell must look its entry up (it has an
    # ambiguous face or an interior test; only those entries have extra vertices).
    direct = _direct_entries(n_amb, sub_start, interior)
    info = np.empty(256, dtype=np.int64)
    for c in range(256):
        s = direct[c]
        info[c] = tri_start[s + 1] - tri_start[s] if s >= 0 else -1
    for chunk in prange(len(chunks) - 1):
        a = chunks[chunk]
        b = chunks[chunk + 1]
        p = np.empty((ny, nz), dtype=np.uint8)  # plane i
        q = np.empty((ny, nz), dtype=np.uint8)  # plane i + 1
        # plane b's trims: that plane is the next chunk's, which writes them into ``trims``
        scratch = np.empty((ny, 2), dtype=trims.dtype)
        codes = np.empty(nz, dtype=np.uint8)
        z_lower = _classify_plane_trimmed(data, a, iso, p, trims[a])
        for i in range(a, b):
            last = i + 1 == nx
            tp = trims[i]
            tq = scratch if last or i + 1 == b else trims[i + 1]
            z_upper = 0
            if not last:
                z_upper = _classify_plane_trimmed(data, i + 1, iso, q, tq)
            # -- vertices: one per intersected edge starting at a sample of plane i
            nv = z_lower  # its z-edges, counted while classifying
            for j in range(ny):
                s, e = _edge_span(p, tp, q, tq, i, j, nx, ny, nz)
                if s >= e:
                    continue
                row = p[j, s:e]  # views from 0: see _span_codes
                if j + 1 < ny:
                    other = p[j + 1, s:e]
                    for k in range(e - s):
                        nv += row[k] ^ other[k]  # y-edges
                if not last:
                    other = q[j, s:e]
                    for k in range(e - s):
                        nv += row[k] ^ other[k]  # x-edges
            if last:
                plane_vertices[i] = nv
                break
            # -- triangles of the cells of layer i
            centres = 0
            for j in range(ny - 1):
                s, e = _cell_span(p, tp, q, tq, j, nz)
                row = 0
                _span_codes(p, q, j, s, e + 1, codes)
                # every cell of the span (info is 0 for configurations 0 and 255): skipping the
                # uncut ones would take a branch per cell, mispredicted often where the surface is dense
                cd = codes[s : e + 1]  # a view from 0: see _span_codes
                for m in range(e - s):
                    config = cd[m] | (cd[m + 1] << 4)  # the cube index
                    n = info[config]
                    if n < 0:
                        sub = _sub_case(
                            data, i, j, s + m, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid,
                            interior,
                        )  # fmt: skip
                        n = tri_start[sub + 1] - tri_start[sub]
                        centres += entry_extra[sub]
                    row += n
                row_triangles[i, j] = row
            # the centre vertices of layer i are numbered after the edge vertices of plane i
            plane_vertices[i] = nv + centres
            p, q = q, p
            z_lower = z_upper


@njit(cache=True, inline="always")
def _vertex(verts, n, t, i, j, k, axis, origin, spacing):
    """Write the vertex at fraction ``t`` of the edge from sample (i, j, k) along ``axis``."""
    x = float(i)
    y = float(j)
    z = float(k)
    if axis == 0:
        x += t
    elif axis == 1:
        y += t
    else:
        z += t
    verts[n, 0] = origin[0] + x * spacing[0]
    verts[n, 1] = origin[1] + y * spacing[1]
    verts[n, 2] = origin[2] + z * spacing[2]
    # Far from the origin float32 may not resolve TIE_OFFSET: then one float32 step.
    start = np.float32(origin[axis] + (i, j, k)[axis] * spacing[axis])
    end = np.float32(origin[axis] + ((i, j, k)[axis] + 1) * spacing[axis])
    if verts[n, axis] == start:
        verts[n, axis] = np.nextafter(start, end)
    elif verts[n, axis] == end:
        verts[n, axis] = np.nextafter(end, start)


@njit(cache=True, inline="always")
def _edge_normal(normals, n, data, t, g0x, g0y, g0z, i, j, k, spacing):
    """The normal of a vertex at fraction ``t`` of the edge that ends at sample (i, j, k), whose
    other end has the gradient (g0x, g0y, g0z).

    On a grid edge the trilinear interpolant of the sampled gradient is the 1D blend of the two
    end samples' gradients (the weights of the six other corners of the cell are 0), so this IS
    the trilinearly interpolated central-difference gradient, without a volume of gradients.
    """
    g1x, g1y, g1z = central_difference(data, i, j, k, spacing[0], spacing[1], spacing[2])
    s = 1.0 - t
    return write_unit_normal(normals, n, s * g0x + t * g1x, s * g0y + t * g1y, s * g0z + t * g1z)


@njit(cache=True)
def _extras(
    verts, normals, with_normals, n, data, iso, i, j, k, weights, corner_offsets, edges, edge_axis,
    origin, spacing,
):  # fmt: skip
    """Write a cell's extra vertices n, n + 1, ... (a loop's centre, a tube's ring): each a weighted
    mean of the cell's edge vertices (``weights[x, e]``; a centre is the mean of its loop's
    vertices), with the normal the interpolated gradient there, like every other vertex's.
    Returns how many of those gradients are zero."""
    zeros = 0
    for x in range(weights.shape[0]):
        u = 0.0  # local coordinates in the cell
        v = 0.0
        w = 0.0
        for e in range(12):
            c = weights[x, e]
            if c == 0.0:
                continue
            a = edges[e, 0]
            v0 = _corner_value(data, i, j, k, corner_offsets, a)
            f = edge_fraction(v0, _corner_value(data, i, j, k, corner_offsets, edges[e, 1]), iso)
            axis = edge_axis[e]
            u += c * (corner_offsets[a, 0] + (f if axis == 0 else 0.0))
            v += c * (corner_offsets[a, 1] + (f if axis == 1 else 0.0))
            w += c * (corner_offsets[a, 2] + (f if axis == 2 else 0.0))
        verts[n + x, 0] = origin[0] + (i + u) * spacing[0]
        verts[n + x, 1] = origin[1] + (j + v) * spacing[1]
        verts[n + x, 2] = origin[2] + (k + w) * spacing[2]
        if with_normals:
            gx, gy, gz = interpolated_gradient(data, i, j, k, u, v, w, spacing)
            zeros += write_unit_normal(normals, n + x, gx, gy, gz)
    return zeros


@njit(cache=True)
def _plane_edges(
    data, iso, i, p, q, tp, tq, flags, first, ids, write, verts, normals, with_normals, origin, spacing,
):  # fmt: skip
    """Number the intersected edges starting in plane i from ``first`` on (and write their vertices
    and, ``with_normals``, their normals).

    ``p`` and ``q`` are the classified planes i and i + 1, ``tp`` and ``tq`` their rows' trims
    (``q`` and ``tq`` unused for the last plane); ``ids[j, k, axis]`` receives the vertex number of the edge from sample (i, j, k) along ``axis``.
    Returns the next free vertex number and how many of the normals written are zero.
    """
    nx, ny, nz = data.shape
    shade = write and with_normals
    words = _words(flags)  # flags is padded to whole words
    n = first
    zeros = 0
    g0x = g0y = g0z = 0.0
    for j in range(ny):
        s, e = _edge_span(p, tp, q, tq, i, j, nx, ny, nz)
        if s >= e:
            continue  # no crossed edge starts in this row
        # Which of the three edges starting at each sample of the span are intersected (bits x, y,
        # z), computed for the whole span first: branch-free, so it vectorises, and most samples
        # are 0; outside the span they are all 0.
        _fill(flags, 0)
        span, row = flags[s:e], p[j, s:e]  # views from 0: see _span_codes
        if i + 1 < nx:
            other = q[j, s:e]
            for k in range(e - s):
                span[k] |= row[k] ^ other[k]
        if j + 1 < ny:
            other = p[j + 1, s:e]
            for k in range(e - s):
                span[k] |= (row[k] ^ other[k]) << 1
        along = p[j, s : min(e, nz - 1) + 1]
        for k in range(along.shape[0] - 1):
            span[k] |= (along[k] ^ along[k + 1]) << 2
        for w in range(words.shape[0]):
            if words[w] == 0:
                continue  # 8 samples without a crossed edge
            for k in range(8 * w, 8 * w + 8):
                crossed = flags[k]
                if crossed == 0:
                    continue
                v0 = float(data[i, j, k])
                if shade:  # the sample's gradient serves all (up to 3) of its edges
                    g0x, g0y, g0z = central_difference(data, i, j, k, spacing[0], spacing[1], spacing[2])
                if crossed & 1:
                    ids[j, k, 0] = n
                    if write:
                        t = edge_fraction(v0, float(data[i + 1, j, k]), iso)
                        _vertex(verts, n, t, i, j, k, 0, origin, spacing)
                        if shade:
                            zeros += _edge_normal(normals, n, data, t, g0x, g0y, g0z, i + 1, j, k, spacing)
                    n += 1
                if crossed & 2:
                    ids[j, k, 1] = n
                    if write:
                        t = edge_fraction(v0, float(data[i, j + 1, k]), iso)
                        _vertex(verts, n, t, i, j, k, 1, origin, spacing)
                        if shade:
                            zeros += _edge_normal(normals, n, data, t, g0x, g0y, g0z, i, j + 1, k, spacing)
                    n += 1
                if crossed & 4:
                    ids[j, k, 2] = n
                    if write:
                        t = edge_fraction(v0, float(data[i, j, k + 1]), iso)
                        _vertex(verts, n, t, i, j, k, 2, origin, spacing)
                        if shade:
                            zeros += _edge_normal(normals, n, data, t, g0x, g0y, g0z, i, j, k + 1, spacing)
                    n += 1
    return n, zeros


@njit(cache=True, parallel=True)
def emit_kernel(
    data, iso, chunks, vert_first, tri_first, row_triangles,
    n_amb, amb, sub_start, tri_start, tri_edges, corner_offsets, face_grid, edges, edge_axis, edge_low,
    origin, spacing, verts, faces, normals, with_normals, interior, extra_start, extra_weights, trims,
):  # fmt: skip
    """Pass 2: vertices, triangles and (``with_normals``) normals, each chunk of planes
    [chunks[c], chunks[c+1]) in parallel. Returns how many normals are zero (flat spots).
    Table entry s has the extra vertices ``extra_weights[extra_start[s]:extra_start[s + 1]]``."""
    nx, ny, nz = data.shape
    direct = _direct_entries(n_amb, sub_start, interior)
    zeros = np.zeros(len(chunks) - 1, dtype=np.int64)  # per chunk: no reduction across threads
    for chunk in prange(len(chunks) - 1):
        a = chunks[chunk]
        b = chunks[chunk + 1]
        p = np.empty((ny, nz), dtype=np.uint8)
        q = np.empty((ny, nz), dtype=np.uint8)
        r = np.empty((ny, nz), dtype=np.uint8)
        codes = np.empty(nz, dtype=np.uint8)
        configs = np.empty(nz, dtype=np.uint8)
        active = _padded(nz)
        active_words = _words(active)
        flags = _padded(nz)
        # Edge -> vertex maps: ids[side, j, k, axis] for the layer's two planes (a sample's three
        # edges side by side: a cell's 12 edges then lie in a few cache lines); which of the two
        # buffers is the lower plane alternates from layer to layer (``lower``).
        ids = np.empty((2, ny, nz, 3), dtype=faces.dtype)
        flat = ids.reshape(-1)
        where = np.empty(12, dtype=np.int64)  # position of edge e of cell (j=0, k=0) in ``flat``
        lower = 0
        _refill_plane(data, a, iso, p, trims[a])
        if a + 1 < nx:
            _refill_plane(data, a + 1, iso, q, trims[a + 1])
        # ``centre``: the next free vertex number of the current plane, after its edges' vertices
        centre, local_zeros = _plane_edges(
            data, iso, a, p, q, trims[a], trims[min(a + 1, nx - 1)], flags, vert_first[a], ids[lower], True,
            verts, normals, with_normals, origin, spacing,
        )  # fmt: skip
        for i in range(a, b):
            if i + 1 == nx:
                break
            # Plane i + 1's edges (x-edges need plane i + 2). It belongs to the next chunk when
            # i + 1 == b: number its edges (the same numbers that chunk gives them), write nothing.
            if i + 2 < nx:
                _refill_plane(data, i + 2, iso, r, trims[i + 2])
            upper_centre, upper_zeros = _plane_edges(
                data, iso, i + 1, q, r, trims[i + 1], trims[min(i + 2, nx - 1)], flags, vert_first[i + 1],
                ids[1 - lower], i + 1 < b, verts, normals, with_normals, origin, spacing,
            )  # fmt: skip
            local_zeros += upper_zeros
            for e in range(12):
                # Edge e of a cell starts at its corner edge_low[e] and runs along edge_axis[e].
                side = lower ^ edge_low[e, 0]
                where[e] = ((side * ny + edge_low[e, 1]) * nz + edge_low[e, 2]) * 3 + edge_axis[e]
            f = tri_first[i]
            for j in range(ny - 1):
                if row_triangles[i, j] == 0:
                    continue  # pass 1 saw no surface in this row
                lo, hi = _cell_span(p, trims[i], q, trims[i + 1], j, nz)
                _row_cells(p, q, j, lo, hi, codes, configs, active)
                for w in range(active_words.shape[0]):
                    if active_words[w] == 0:
                        continue  # 8 cells without surface
                    for k in range(8 * w, 8 * w + 8):
                        if active[k] == 0:
                            continue
                        config = configs[k]
                        sub = direct[config]
                        if sub < 0:
                            sub = _sub_case(
                                data, i, j, k, config, iso, n_amb, amb, sub_start, corner_offsets, face_grid,
                                interior,
                            )  # fmt: skip
                        cell = (j * nz + k) * 3
                        first_extra = extra_start[sub]
                        n_extra = extra_start[sub + 1] - first_extra
                        if n_extra:
                            # extra vertices (a centre, a ring): numbers 12, 13, ... in the entry
                            local_zeros += _extras(
                                verts, normals, with_normals, centre, data, iso, i, j, k,
                                extra_weights[first_extra : first_extra + n_extra], corner_offsets, edges,
                                edge_axis, origin, spacing,
                            )  # fmt: skip
                            for t in range(tri_start[sub], tri_start[sub + 1]):
                                for m in range(3):
                                    e = tri_edges[t, m]
                                    faces[f, m] = (
                                        centre + e - CENTRE if e >= CENTRE else flat[where[e] + cell]
                                    )
                                f += 1
                            centre += n_extra
                            continue
                        for t in range(tri_start[sub], tri_start[sub + 1]):
                            faces[f, 0] = flat[where[tri_edges[t, 0]] + cell]
                            faces[f, 1] = flat[where[tri_edges[t, 1]] + cell]
                            faces[f, 2] = flat[where[tri_edges[t, 2]] + cell]
                            f += 1
            p, q, r = q, r, p
            lower = 1 - lower
            centre = upper_centre
        zeros[chunk] = local_zeros
    return zeros.sum()
