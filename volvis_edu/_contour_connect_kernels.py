"""Numba kernels behind :mod:`volvis_edu.contour_connect` (plain loops, read them next to lesson 12).

Two closed polygons ``a`` (m points, on slice z_a) and ``b`` (n points, on slice z_b) are joined
by a band of m + n triangles. Each triangle has one edge on a contour and its third corner on
the other, so a triangulation is a walk through the toroidal grid of "spans" (a_i, b_j): a step
in i adds the triangle (a_i, a_i+1, b_j), a step in j adds (a_i, b_j, b_j+1) (Keppel 1975; Fuchs,
Kedem & Uselton 1977). The greedy walk takes the shorter of the two new diagonals at each step;
the optimal one is the shortest path (least total area) by dynamic programming.

Triangles are written as vertex numbers into ``[a_0 .. a_m-1, b_0 .. b_n-1]``; ``b_order[j]`` is
the input number of the j-th point of b in the walk's order (b reversed to run the way a runs).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def triangle_area(p, q, r):
    ux, uy, uz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    vx, vy, vz = r[0] - p[0], r[1] - p[1], r[2] - p[2]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    return 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)


@njit(cache=True)
def _dist2(p, q):
    return (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2


@njit(cache=True)
def _emit(faces, t, m, step_a, i, j, j0, n, b_order):
    """Write the triangle of one step from span (i, j): along a (step_a) or along b."""
    ia = i % m
    jb = m + b_order[(j0 + j) % n]
    if step_a:
        faces[t, 0], faces[t, 1], faces[t, 2] = ia, jb, (i + 1) % m
    else:
        faces[t, 0], faces[t, 1], faces[t, 2] = ia, jb, m + b_order[(j0 + j + 1) % n]


@njit(cache=True)
def greedy_band(a, b, b_order, j0, faces):
    """Shortest diagonal first (Christiansen & Sederberg 1978), starting at the span (a_0, b_j0).

    A walk may not make m steps along a in a row (one point of b joined to every point of a) nor
    n along b: such a walk is a "double fan", both fans through one span, whose diagonal would be
    shared by four triangles (a non-manifold edge). Every other walk is a proper band."""
    m, n = a.shape[0], b.shape[0]
    i, j = 0, 0
    run_a, run_b = 0, 0  # steps along a (along b) since the last step along the other
    for t in range(m + n):
        if i == m:
            step_a = False
        elif j == n:
            step_a = True
        elif run_a == m - 1:
            step_a = False  # one more would take a all the way round b_j: a double fan
        elif run_b == n - 1:
            step_a = True
        else:
            # the two candidates' new diagonals: a_i+1 -- b_j or a_i -- b_j+1
            d_a = _dist2(a[(i + 1) % m], b[b_order[(j0 + j) % n]])
            d_b = _dist2(a[i % m], b[b_order[(j0 + j + 1) % n]])
            step_a = d_a <= d_b
        _emit(faces, t, m, step_a, i, j, j0, n, b_order)
        if step_a:
            i += 1
            run_a, run_b = run_a + 1, 0
        else:
            j += 1
            run_a, run_b = 0, run_b + 1


@njit(cache=True)
def _band_walk(a, b, b_order, j0, cost_open, cost_turned, came):
    """Least total area of a proper walk from span (0, j0) to (m, n + j0) whose first step is
    along a, row by row (cost_*: work rows of n + 1). Returns that area; ``came`` (m + 1, n + 1, 2)
    int8, or empty to skip it, receives each state's best move: 0 along b from (i, j - 1) with
    the same flag, 1 along a from (i - 1, j) not turned, 2 along a from (i - 1, j) turned.

    Every band has exactly one triangle on the edge a_0 a_1, so starting each walk with it (at
    the b_j0 of that triangle) counts every band once. A state is a span and a flag, "turned":
    whether a step along a came after the walk left b_0 (index 1 of the work rows). Reaching b_n
    (b_0 again) unturned would mean all n steps along b at one point of a, a double fan, which
    is not allowed (see :func:`greedy_band`)."""
    m, n = a.shape[0], b.shape[0]
    keep = came.shape[0] > 0
    for j in range(n + 1):  # row i = 0: only the start, since the first step is along a
        cost_open[j] = np.inf
        cost_turned[j] = np.inf
    cost_open[0] = 0.0
    for i in range(1, m + 1):
        ai0, ai1 = a[(i - 1) % m], a[i % m]
        b0 = b[b_order[j0 % n]]
        cost_open[0] = cost_open[0] + triangle_area(ai0, b0, ai1)  # along a on b_0
        if keep:
            came[i, 0, 0] = 1
        for j in range(1, n + 1):
            bj_prev, bj = b[b_order[(j0 + j - 1) % n]], b[b_order[(j0 + j) % n]]
            along_a = triangle_area(ai0, bj, ai1)
            from_open = cost_open[j] + along_a  # the row above's states, not yet overwritten
            from_turned = cost_turned[j] + along_a
            along_b = triangle_area(ai1, bj_prev, bj)
            cost_open[j] = cost_open[j - 1] + along_b if j < n else np.inf
            best, move = from_open, 1
            if from_turned < best:
                best, move = from_turned, 2
            if cost_turned[j - 1] + along_b < best:  # (cost_turned[0] is always inf)
                best, move = cost_turned[j - 1] + along_b, 0
            cost_turned[j] = best
            if keep:
                came[i, j, 0] = 0
                came[i, j, 1] = move
    return cost_turned[n]


@njit(cache=True)
def optimal_band(a, b, b_order, faces):
    """The least-area band: the dynamic programme for every start span (a_0, b_j0), then the
    best one again with its moves kept, walked back from the end. O(m n^2) time, O(m n) memory."""
    m, n = a.shape[0], b.shape[0]
    cost_open = np.empty(n + 1, np.float64)
    cost_turned = np.empty(n + 1, np.float64)
    none = np.empty((0, 0, 2), np.int8)
    best_j0, best = 0, np.inf
    for j0 in range(n):
        c = _band_walk(a, b, b_order, j0, cost_open, cost_turned, none)
        if c < best:
            best, best_j0 = c, j0
    j0 = best_j0
    came = np.zeros((m + 1, n + 1, 2), np.int8)
    area = _band_walk(a, b, b_order, j0, cost_open, cost_turned, came)
    i, j, turned = m, n, 1
    for t in range(m + n - 1, -1, -1):
        move = came[i, j, turned] if j > 0 else 1
        if move == 0:
            j -= 1
            _emit(faces, t, m, False, i, j, j0, n, b_order)
        else:
            i -= 1
            turned = 1 if move == 2 else 0
            _emit(faces, t, m, True, i, j, j0, n, b_order)
    return area


@njit(cache=True)
def claim_interior(poly, ox, oy, sx, sy, owner, owner_area, label, area):
    """Give the grid samples inside ``poly`` (even-odd rule, scanlines along axis 1) to ``label``
    where no smaller contour has them: each sample ends with its innermost contour."""
    nx, ny = owner.shape
    k = poly.shape[0]
    xmin, xmax = poly[:, 0].min(), poly[:, 0].max()
    i_lo = max(int(np.ceil((xmin - ox) / sx)), 0)
    i_hi = min(int(np.floor((xmax - ox) / sx)), nx - 1)
    crossings = np.empty(k, np.float64)
    for i in range(i_lo, i_hi + 1):
        x = ox + i * sx
        count = 0
        for e in range(k):
            x0, y0 = poly[e, 0], poly[e, 1]
            x1, y1 = poly[(e + 1) % k, 0], poly[(e + 1) % k, 1]
            if (x0 <= x) != (x1 <= x):  # half-open: a vertex on the line counts once
                crossings[count] = y0 + (x - x0) * (y1 - y0) / (x1 - x0)
                count += 1
        ys = np.sort(crossings[:count])
        for c in range(0, count - 1, 2):
            j_lo = max(int(np.ceil((ys[c] - oy) / sy)), 0)
            j_hi = min(int(np.floor((ys[c + 1] - oy) / sy)), ny - 1)
            for j in range(j_lo, j_hi + 1):
                if area < owner_area[i, j]:
                    owner_area[i, j] = area
                    owner[i, j] = label


@njit(cache=True)
def ear_clip(poly, faces):
    """Triangulate a counter-clockwise polygon by cutting off ears (O(k^2)) into ``faces``
    (k - 2 rows); returns how many triangles were written. The polygon may touch itself at
    repeated points (the two sides of a bridge to a hole)."""
    k = poly.shape[0]
    prev = np.empty(k, np.int64)
    nxt = np.empty(k, np.int64)
    for v in range(k):
        prev[v] = (v - 1) % k
        nxt[v] = (v + 1) % k
    left = k
    t = 0
    v = 0
    misses = 0
    while left > 3:
        p, q = prev[v], nxt[v]
        ax, ay = poly[p, 0], poly[p, 1]
        bx, by = poly[v, 0], poly[v, 1]
        cx, cy = poly[q, 0], poly[q, 1]
        cross = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        ear = cross > 0.0
        if ear:  # no other corner inside the triangle (p, v, q)
            w = nxt[q]
            while w != p:
                wx, wy = poly[w, 0], poly[w, 1]
                if (wx == ax and wy == ay) or (wx == cx and wy == cy) or (wx == bx and wy == by):
                    w = nxt[w]
                    continue  # the other end of a bridge to a hole: the same point as a corner
                d1 = (bx - ax) * (wy - ay) - (by - ay) * (wx - ax)
                d2 = (cx - bx) * (wy - by) - (cy - by) * (wx - bx)
                d3 = (ax - cx) * (wy - cy) - (ay - cy) * (wx - cx)
                if d1 >= 0.0 and d2 >= 0.0 and d3 >= 0.0:
                    ear = False
                    break
                w = nxt[w]
        misses = 0 if ear else misses + 1
        # a full round without an ear (collinear corners, a polygon touching itself): cut anyway
        if ear or misses > left:
            faces[t, 0], faces[t, 1], faces[t, 2] = p, v, q
            t += 1
            nxt[p] = q
            prev[q] = p
            left -= 1
            misses = 0
        v = q
    if left == 3:
        faces[t, 0], faces[t, 1], faces[t, 2] = prev[v], v, nxt[v]
        t += 1
    return t
