"""Numba kernels behind :mod:`volvis_edu.squares` (plain loops, read them next to lesson 03).

Names follow the lesson. A cell ``(i, j)`` has four corners, numbered counter-clockwise in the
(x, y) plane (x = axis 0 to the right, y = axis 1 up)::

    c3 = (i, j+1) ---- e2 ---- c2 = (i+1, j+1)
         |                          |
         e3                         e1
         |                          |
    c0 = (i, j)   ---- e0 ---- c1 = (i+1, j)

Edge ``ek`` joins corner ``ck`` to corner ``c(k+1)``. ``case_index`` has bit ``k`` set when
corner ``ck`` is *above* the iso-value (``f >= iso``). Every crossed edge of the grid gets one
vertex (one id), shared by the two cells on either side, so segments link up through vertex ids.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def case_of(b0, b1, b2, b3):
    """Marching-squares case index: bit k is set when corner ck is above the iso-value."""
    return int(b0) | (int(b1) << 1) | (int(b2) << 2) | (int(b3) << 3)


@njit(cache=True)
def crossing_t(ga, gb):
    """Where the linear interpolant between a and b reaches the iso-value, as t in [0, 1] from a.

    ``ga = f(a) - iso`` and ``gb = f(b) - iso`` have different signs ("above" means ``>= 0``).
    ``f(a) + t (f(b) - f(a)) = iso`` gives ``t = ga / (ga - gb)``; when a sample equals the
    iso-value exactly, t is exactly 0 or 1, so the vertex sits exactly on that sample.
    """
    return ga / (ga - gb)


@njit(cache=True)
def saddle_value(f0, f1, f2, f3):
    """Value of the bilinear interpolant of a cell at its saddle point (corners c0..c3).

    ``f(u, v) = f0 (1-u)(1-v) + f1 u (1-v) + f2 u v + f3 (1-u) v`` has zero gradient at one
    point, where ``f = (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3)``. In an ambiguous cell the
    denominator cannot vanish (both diagonals lie on opposite sides of the iso-value).
    """
    denom = f0 + f2 - f1 - f3
    if denom == 0.0:
        return np.nan
    return (f0 * f2 - f1 * f3) / denom


@njit(cache=True)
def _products_ge(a, b, c, d):
    """``a * b >= c * d`` for non-negative numbers, exact about zeros and safe from underflow.

    A plain product of two tiny values rounds to 0 and would turn "0 < tiny" into a tie.
    """
    if a == 0.0 or b == 0.0:
        return c == 0.0 or d == 0.0
    if c == 0.0 or d == 0.0:
        return True
    p = a * b
    q = c * d
    if 1e-290 < p < 1e290 and 1e-290 < q < 1e290:
        return p >= q
    return math.log(a) + math.log(b) >= math.log(c) + math.log(d)


@njit(cache=True)
def centre_is_above(g0, g1, g2, g3):
    """Asymptotic decider: is the saddle of the bilinear interpolant above the iso-value?

    Inputs are corner values minus the iso-value. True joins the two above corners through the
    cell (the below corners are cut off); False separates them. A saddle exactly at the
    iso-value counts as above, like a sample equal to it.

    In an ambiguous cell the saddle value ``(g0 g2 - g1 g3) / (g0 + g2 - g1 - g3)`` is above
    zero exactly when the product of the two above corners' values is at least the product of
    the two below corners' (the denominator has the sign of the above pair), which needs no
    division and stays exact when an above corner equals the iso-value.
    """
    if (g0 >= 0.0) == (g2 >= 0.0) and (g1 >= 0.0) == (g3 >= 0.0) and (g0 >= 0.0) != (g1 >= 0.0):
        if g0 >= 0.0:
            return _products_ge(g0, g2, -g1, -g3)
        return _products_ge(g1, g3, -g0, -g2)
    return saddle_value(g0, g1, g2, g3) >= 0.0


@njit(cache=True)
def case_index_kernel(field, iso, out):
    """Case index of every cell of a 2D field."""
    nx, ny = field.shape
    for i in range(nx - 1):
        for j in range(ny - 1):
            out[i, j] = case_of(
                np.uint8(field[i, j] >= iso),
                np.uint8(field[i + 1, j] >= iso),
                np.uint8(field[i + 1, j + 1] >= iso),
                np.uint8(field[i, j + 1] >= iso),
            )


@njit(cache=True)
def edge_crossing_kernel(fa, fb, iso, out):
    """``crossing_t`` over flat arrays; NaN where the edge is not crossed."""
    for k in range(fa.shape[0]):
        ga = fa[k] - iso
        gb = fb[k] - iso
        if (ga >= 0.0) != (gb >= 0.0):
            out[k] = crossing_t(ga, gb)
        else:
            out[k] = np.nan


@njit(cache=True)
def saddle_kernel(f0, f1, f2, f3, out):
    for k in range(f0.shape[0]):
        out[k] = saddle_value(f0[k], f1[k], f2[k], f3[k])


@njit(cache=True)
def decide_kernel(f0, f1, f2, f3, iso, out):
    for k in range(f0.shape[0]):
        out[k] = centre_is_above(f0[k] - iso, f1[k] - iso, f2[k] - iso, f3[k] - iso)


@njit(cache=True)
def _grow(a, cap):
    b = np.empty(cap, a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True)
def _grow_rows(a, cap):
    b = np.empty((cap, a.shape[1]), a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True)
def march_cells(field, iso, use_decider, table, id_type):
    """Visit every cell once: make one vertex per crossed edge and one oriented segment per piece.

    Returns ``(pos, nxt, n, border, n_border, ties, n_ties)``: vertex positions ``(x, y)`` in
    index coordinates, the segment leaving each vertex (``nxt[v]`` is the vertex it goes to, -1
    at the end of an open line; of ``id_type``'s dtype, int32 when the grid allows), the vertex
    count, the vertices on the grid's border, and the tie records (see below). Segments are
    oriented with the above region on their left, so every vertex has at most one segment in
    and one out, and a border vertex exactly one.

    ``table[case, joined, s] = (from_edge, to_edge)`` for up to two segments per case
    (-1 for none); ``joined`` only matters for the ambiguous cases 5 and 10.

    Ties (a sample equal to the iso-value, or so close that rounding puts a vertex exactly on
    it) make vertices of different edges coincide. Zero-length segments this creates are
    dropped when the polylines are written out. What needs the grid is recorded here: a
    segment lying along a cell edge (both ends on that edge's line) may have a twin running
    the other way in the cell across the edge, the two bounding a region of zero width; with
    values a hair from the iso-value, the two segments of an ambiguous cell can also coincide
    along its diagonal. ``ties`` rows are ``(code, v_from, v_to)``: a grid edge is named by
    ``2 * (lower sample's flat index) + axis``, a cell's diagonal by ``2 nx ny + flat index``.
    """
    nx, ny = field.shape
    cap = 4 * (nx + ny) + 64  # >= the left border's vertices
    pos = np.empty((cap, 2), np.float64)
    nxt = np.empty(cap, id_type.dtype)
    n = 0
    border = np.empty(2 * (nx + ny), np.int64)
    n_border = 0
    ties = np.empty((2 * ny, 3), np.int64)
    n_ties = 0
    # yid[j]: vertex on the y-edge (i, j)-(i, j+1), the left edge of cell (i, j); a cell makes the
    # vertex on its right edge, which the next column of cells reads as their left edge.
    yid = np.full(ny - 1, -1, np.int64)
    eid = np.empty(4, np.int64)

    # Step 0: vertices on the left border (column i = 0), which no cell makes as a right edge.
    for j in range(ny - 1):
        ga = np.float64(field[0, j]) - iso
        gb = np.float64(field[0, j + 1]) - iso
        if (ga >= 0.0) != (gb >= 0.0):
            pos[n, 0] = 0.0
            pos[n, 1] = j + crossing_t(ga, gb)
            nxt[n] = -1
            yid[j] = n
            border[n_border] = n
            n_border += 1
            n += 1

    for i in range(nx - 1):
        # Room for what one column of cells can add (2 vertices and 2 tie records per cell, plus
        # the border vertex): arrays are only re-allocated here, never inside the cell loop,
        # which keeps that loop free of reference counting.
        if n + 2 * ny + 1 > cap:
            # Guess the total from the columns done so far (noise is much the same everywhere),
            # so that big fields are copied once or twice rather than ten times.
            guess = int(1.1 * n / i * (nx - 1)) if i > 0 else 0
            cap = max(2 * cap, guess, n + 2 * ny + 1)
            pos = _grow_rows(pos, cap)
            nxt = _grow(nxt, cap)
        if n_ties + 2 * ny > ties.shape[0]:
            ties = _grow_rows(ties, max(2 * ties.shape[0], n_ties + 2 * ny))
        # Bottom border edge of the column: the x-edge (i, 0)-(i+1, 0).
        g0 = np.float64(field[i, 0]) - iso
        g1 = np.float64(field[i + 1, 0]) - iso
        bottom = -1
        if (g0 >= 0.0) != (g1 >= 0.0):
            pos[n, 0] = i + crossing_t(g0, g1)
            pos[n, 1] = 0.0
            nxt[n] = -1
            bottom = n
            border[n_border] = n
            n_border += 1
            n += 1
        for j in range(ny - 1):
            # Step 1: classify the corners; c0 and c1 were c3 and c2 of the cell below.
            g3 = np.float64(field[i, j + 1]) - iso
            g2 = np.float64(field[i + 1, j + 1]) - iso
            case = case_of(g0 >= 0.0, g1 >= 0.0, g2 >= 0.0, g3 >= 0.0)
            if case == 0 or case == 15:
                # Nothing crosses this cell: its right and top edges have no vertex.
                yid[j] = -1
                bottom = -1
                g0 = g3
                g1 = g2
                continue
            # Step 2: one vertex on each crossed edge this cell owns (right e1, top e2), at the
            # linear-interpolation point; bottom e0 and left e3 were made by earlier cells.
            left = yid[j]
            right = -1
            top = -1
            if (g1 >= 0.0) != (g2 >= 0.0):
                pos[n, 0] = i + 1.0
                pos[n, 1] = j + crossing_t(g1, g2)
                nxt[n] = -1
                right = n
                if i == nx - 2:
                    border[n_border] = n
                    n_border += 1
                n += 1
            if (g3 >= 0.0) != (g2 >= 0.0):
                pos[n, 0] = i + crossing_t(g3, g2)
                pos[n, 1] = j + 1.0
                nxt[n] = -1
                top = n
                if j == ny - 2:
                    border[n_border] = n
                    n_border += 1
                n += 1
            eid[0] = bottom
            eid[1] = right
            eid[2] = top
            eid[3] = left
            # Step 3: the ambiguous cases 5 and 10 need a decision: the asymptotic decider
            # looks at the saddle of the bilinear interpolant, "classic" never joins.
            joined = 0
            if case == 5 or case == 10:
                if use_decider and centre_is_above(g0, g1, g2, g3):
                    joined = 1
            # Step 4: the segments of the case, oriented with the above corners on the left.
            for s in range(2):
                ef = table[case, joined, s, 0]
                if ef < 0:
                    break
                vf = eid[ef]
                vt = eid[table[case, joined, s, 1]]
                nxt[vf] = vt
                # Only a vertex sitting exactly on a corner can put a segment along a cell edge.
                xf = pos[vf, 0]
                yf = pos[vf, 1]
                xt = pos[vt, 0]
                yt = pos[vt, 1]
                code = -1
                if yf == j and yt == j:
                    code = 2 * (i * ny + j)
                elif yf == j + 1 and yt == j + 1:
                    code = 2 * (i * ny + j + 1)
                elif xf == i and xt == i:
                    code = 2 * (i * ny + j) + 1
                elif xf == i + 1 and xt == i + 1:
                    code = 2 * ((i + 1) * ny + j) + 1
                elif (
                    (xf == i or xf == i + 1)
                    and (yf == j or yf == j + 1)
                    and (xt == i or xt == i + 1)
                    and (yt == j or yt == j + 1)
                ):
                    # Corner to opposite corner: rounding put all four vertices of an
                    # ambiguous cell on its two below corners; the other segment may be a twin.
                    code = 2 * nx * ny + i * ny + j
                if code >= 0 and (xf != xt or yf != yt):
                    ties[n_ties, 0] = code
                    ties[n_ties, 1] = vf
                    ties[n_ties, 2] = vt
                    n_ties += 1
            yid[j] = right
            bottom = top
            g0 = g3
            g1 = g2
    return pos, nxt, n, border, n_border, ties, n_ties


@njit(cache=True)
def _find(parent, v):
    root = v
    while parent[root] != root:
        root = parent[root]
    while parent[v] != root:  # path compression keeps later look-ups short
        up = parent[v]
        parent[v] = root
        v = up
    return root


@njit(cache=True)
def _union(parent, a, b):
    ra = _find(parent, a)
    rb = _find(parent, b)
    if ra != rb:
        parent[max(ra, rb)] = min(ra, rb)


@njit(cache=True)
def resolve_ties(pos, nxt, n, ties, n_ties):
    """Remove twin segments; returns the successor of each vertex after the repair, and the starts.

    Two segments along the same grid edge (or cell diagonal) running in opposite directions
    between the same two points bound a region of zero width (e.g. a ridge of samples at the
    iso-value with lower values on both sides). Both are removed, and their end vertices,
    which coincide pairwise, are merged (represented by the smallest id; the others get no
    successor). Each merge joins
    a vertex that lost its outgoing segment with one that lost its incoming segment, so every
    merged vertex still has at most one segment in and one out. The starts (vertices with a
    successor but no predecessor) are where open lines begin.
    """
    parent = np.arange(n)
    dead = np.zeros(n, np.bool_)
    used = np.zeros(n_ties, np.bool_)
    order = np.argsort(ties[:n_ties, 0], kind="mergesort")
    start = 0
    while start < n_ties:
        stop = start + 1
        while stop < n_ties and ties[order[stop], 0] == ties[order[start], 0]:
            stop += 1
        for a in range(start, stop):
            for b in range(a + 1, stop):
                ra = order[a]
                rb = order[b]
                if used[ra] or used[rb]:
                    continue
                af, at_ = ties[ra, 1], ties[ra, 2]
                bf, bt = ties[rb, 1], ties[rb, 2]
                if (
                    pos[af, 0] == pos[bt, 0]
                    and pos[af, 1] == pos[bt, 1]
                    and pos[at_, 0] == pos[bf, 0]
                    and pos[at_, 1] == pos[bf, 1]
                ):
                    used[ra] = True
                    used[rb] = True
                    dead[af] = True
                    dead[bf] = True
                    _union(parent, af, bt)
                    _union(parent, at_, bf)
        start = stop
    link = np.full(n, -1, nxt.dtype)
    for v in range(n):
        if nxt[v] >= 0 and not dead[v]:
            link[_find(parent, v)] = _find(parent, nxt[v])
    has_in = np.zeros(n, np.bool_)
    for v in range(n):
        if link[v] >= 0:
            has_in[link[v]] = True
    starts = np.empty(n, np.int64)
    n_starts = 0
    for v in range(n):
        if link[v] >= 0 and not has_in[v]:
            starts[n_starts] = v
            n_starts += 1
    return link, starts, n_starts


@njit(cache=True)
def link_polylines(pos, link, n, starts, n_starts, ox, oy, sx, sy):
    """Follow the successor links into polylines, in time linear in the number of segments.

    Open lines begin at ``starts`` (vertices no segment enters: on the border); whatever is
    left afterwards are closed loops, which repeat their first point at the end. Consecutive
    equal points (a zero-length segment, from a tie) are written once, and a line that shrinks
    to a point (or a loop to there-and-back) is dropped. Returns the points in world
    coordinates, the offsets of each polyline in them, and whether each is closed.

    One walk writes everything: the buffer is sized for the worst case (every vertex once, plus
    the repeated first point of each loop; a loop kept has at least 3 vertices), and the part
    never written costs no memory, as untouched pages are not committed.
    """
    visited = np.zeros(n, np.bool_)
    points = np.empty((n + n // 3 + 2, 2), np.float64)
    offsets = np.empty(64, np.int64)
    closed = np.empty(64, np.bool_)
    offsets[0] = 0
    count = 0
    p = 0
    for sweep in range(2):
        for k in range(n_starts if sweep == 0 else n):
            v0 = starts[k] if sweep == 0 else k
            if link[v0] < 0 or visited[v0]:
                continue
            begin = p
            x0 = ox + pos[v0, 0] * sx
            y0 = oy + pos[v0, 1] * sy
            v = v0
            while v >= 0 and not visited[v]:
                visited[v] = True
                x = ox + pos[v, 0] * sx
                y = oy + pos[v, 1] * sy
                if p == begin or x != points[p - 1, 0] or y != points[p - 1, 1]:
                    points[p, 0] = x
                    points[p, 1] = y
                    p += 1
                v = link[v]
            is_closed = v == v0
            if is_closed:
                if p - begin > 1 and points[p - 1, 0] == x0 and points[p - 1, 1] == y0:
                    p -= 1  # the closing segment had zero length
                points[p, 0] = x0
                points[p, 1] = y0
                p += 1
            if p - begin < (4 if is_closed else 2):
                p = begin  # collapsed to a point, or a loop there and back: no line
                continue
            if count + 1 == offsets.shape[0]:
                offsets = _grow(offsets, 2 * offsets.shape[0])
                closed = _grow(closed, 2 * closed.shape[0])
            closed[count] = is_closed
            count += 1
            offsets[count] = p
    return points[:p], offsets[: count + 1].copy(), closed[:count].copy()
