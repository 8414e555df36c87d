"""Numba kernels behind :mod:`volvis_edu.distance` (plain loops, read them next to lesson 08).

Every grid is handled as a flat C-ordered array with its ``shape`` and ``strides`` (in samples),
so one compiled kernel serves 2D and 3D. A sample's neighbour along axis ``a`` is ``p +- strides[a]``.

Fast marching keeps every sample in one of three states (Sethian's names):

- ``KNOWN``: its value is final;
- ``TRIAL``: it has a tentative value and sits in the priority queue (a binary min-heap);
- ``FAR``: nothing has reached it yet (value ``inf``).
"""

import numpy as np
from numba import njit, prange

FAR = np.uint8(0)
TRIAL = np.uint8(1)
KNOWN = np.uint8(2)


# ---------------------------------------------------------------------------------------------
# The local solver: the upwind quadratic of the eikonal equation
# ---------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def solve_upwind(t0, a0, t1, a1, t2, a2, n, rhs):
    """The largest root T of  sum_a alpha_a (T - t_a)^2 = rhs  over the terms that keep T >= t_a.

    ``(t_a, alpha_a)`` for the first ``n`` (1 to 3) axes: the upwind neighbour value and its
    weight (1 / h_a^2 for a first-order difference, 9 / (4 h_a^2) for a second-order one);
    ``rhs`` is 1 / F^2.

    Causality: the solution may only use neighbours smaller than itself (information flows from
    small to large values). The terms are taken in increasing order of t_a, and a term joins only
    while the current solution is larger than its t_a; with one term the answer is the
    one-neighbour fallback T = t_0 + sqrt(rhs / alpha_0). A term joins only where the quadratic
    is negative at its t_a, so the discriminant stays >= 0: no square root of a negative number.
    """
    # Sort the (at most 3) terms by t.
    if n > 1 and t1 < t0:
        t0, a0, t1, a1 = t1, a1, t0, a0
    if n > 2:
        if t2 < t1:
            t1, a1, t2, a2 = t2, a2, t1, a1
        if t1 < t0:
            t0, a0, t1, a1 = t1, a1, t0, a0
    # Work relative to the smallest value, u = T - t_0: the coefficients stay small, so the
    # discriminant does not lose digits when the distances themselves are large.
    u = np.sqrt(rhs / a0)
    if n > 1 and u > t1 - t0:
        s1 = t1 - t0
        a = a0 + a1
        b = a1 * s1
        c = a1 * s1 * s1
        u = (b + np.sqrt(max(b * b - a * (c - rhs), 0.0))) / a
        if n > 2 and u > t2 - t0:
            s2 = t2 - t0
            a += a2
            b += a2 * s2
            c += a2 * s2 * s2
            u = (b + np.sqrt(max(b * b - a * (c - rhs), 0.0))) / a
    return t0 + u


# ---------------------------------------------------------------------------------------------
# The priority queue: an indexed binary min-heap (so a TRIAL value can decrease in place)
# ---------------------------------------------------------------------------------------------
# heap[i]: the sample at heap slot i, key[i]: its value, pos[p]: the slot of sample p (-1: none).
# Keys live beside the samples (not looked up in T) so that sifting touches only the heap.


@njit(cache=True, inline="always")
def heap_sift_up(heap, key, pos, i):
    node = heap[i]
    k = key[i]
    while i > 0:
        parent = (i - 1) >> 1
        if key[parent] <= k:
            break
        heap[i] = heap[parent]
        key[i] = key[parent]
        pos[heap[i]] = i
        i = parent
    heap[i] = node
    key[i] = k
    pos[node] = i


@njit(cache=True, inline="always")
def heap_sift_down(heap, key, pos, i, size):
    node = heap[i]
    k = key[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and key[child + 1] < key[child]:
            child += 1
        if key[child] >= k:
            break
        heap[i] = heap[child]
        key[i] = key[child]
        pos[heap[i]] = i
        i = child
    heap[i] = node
    key[i] = k
    pos[node] = i


@njit(cache=True, inline="always")
def heap_push_or_decrease(heap, key, pos, size, p, value):
    """Put ``p`` in the heap with ``value``, or lower its key if it is there; returns the new size."""
    i = pos[p]
    if i < 0:
        heap[size] = p
        key[size] = value
        pos[p] = size
        heap_sift_up(heap, key, pos, size)
        return size + 1
    key[i] = value
    heap_sift_up(heap, key, pos, i)
    return size


@njit(cache=True, inline="always")
def heap_pop(heap, key, pos, size):
    """Remove the smallest entry; returns (sample, value, new size)."""
    p = heap[0]
    value = key[0]
    pos[p] = -1
    size -= 1
    if size > 0:
        heap[0] = heap[size]
        key[0] = key[size]
        pos[heap[0]] = 0
        heap_sift_down(heap, key, pos, 0, size)
    return p, value, size


# ---------------------------------------------------------------------------------------------
# Fast marching
# ---------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def march_kernel(
    T,
    state,
    shape,
    strides,
    spacing,
    order,
    side,
    side_is_sign,
    speed,
    narrow,
    dijkstra,
    offsets,
    costs,
    record,
    acc_log,
    upd_step,
    upd_index,
    upd_value,
    heap,
    key,
    pos,
):
    """Sethian's fast marching method on a flat grid, in place.

    On entry ``state`` is KNOWN where ``T`` holds a starting value (those are never changed) and
    FAR elsewhere (``T = inf``). ``shape``, ``strides`` (in samples) and ``spacing`` are tuples.
    ``side`` (int8, length N, or length 0 for "one side") marks where T has a kink that the
    second-order stencil must not straddle as if T were smooth there: with ``side_is_sign`` the
    two sides of an interface (the *signed* distance is smooth across it, so a far sample on the
    other side enters with its sign, -T), without it the starting samples (a point source's
    cone, a flat region of zeros: never a far sample). ``speed`` has length N or 1. The march
    stops when the smallest TRIAL value exceeds ``narrow``. With ``record`` the accepted samples
    go to ``acc_log`` and every new tentative value to ``upd_*`` (step 0: initialisation, step
    k: while accepting the k-th sample). ``heap``, ``key`` (length N) and ``pos`` (length N, all
    -1) are the priority queue's storage, int32 indices where N allows (less memory traffic).
    Returns (samples accepted, updates recorded).
    """
    n_points = T.shape[0]
    ndim = len(shape)
    use_side = side.shape[0] == n_points
    one_speed = speed.shape[0] == 1
    coord = np.zeros(3, dtype=np.int64)  # grid coordinates of the sample being accepted
    t = np.zeros(3)  # upwind neighbour value per axis ...
    alpha = np.zeros(3)  # ... and its weight in the quadratic
    size = 0
    n_upd = 0
    n_acc = 0
    next_initial = 0
    while True:
        # 1. Pick the sample p whose neighbours are (re)computed. First every initially KNOWN
        #    sample (their neighbours become TRIAL: the initial heap), then the march proper:
        #    the smallest TRIAL value is accepted -- it cannot improve any more, since every
        #    other way to reach it passes through larger values.
        if next_initial < n_points:
            p = next_initial
            next_initial += 1
            if state[p] != KNOWN:
                continue
        else:
            if size == 0:
                break
            p, value, size = heap_pop(heap, key, pos, size)
            if value > narrow:
                break  # the front has left the band: p and everything after stay unreached
            state[p] = KNOWN
            if record:
                acc_log[n_acc] = p
            n_acc += 1
        r = p
        for a in range(ndim):
            coord[a] = r // strides[a]
            r -= coord[a] * strides[a]

        if dijkstra:
            # 2a. Graph relaxation: T(q) = min(T(q), T(p) + step length / F(q)) over the stencil.
            for k in range(offsets.shape[0]):
                q = p
                inside = True
                for a in range(ndim):
                    c = coord[a] + offsets[k, a]
                    if c < 0 or c >= shape[a]:
                        inside = False
                    q += offsets[k, a] * strides[a]
                if not inside or state[q] == KNOWN:
                    continue
                f = speed[0] if one_speed else speed[q]
                value = T[p] + costs[k] / f
                if value < T[q]:
                    T[q] = value
                    state[q] = TRIAL
                    size = heap_push_or_decrease(heap, key, pos, size, q, value)
                    if record:
                        upd_step[n_upd] = n_acc
                        upd_index[n_upd] = q
                        upd_value[n_upd] = value
                        n_upd += 1
            continue

        # 2b. Eikonal update of every face neighbour q of p that is not KNOWN -- FAR ones and
        #     the TRIAL ones already in the heap alike (their value can only go down).
        for a in range(ndim):
            for direction in (-1, 1):
                cq = coord[a] + direction
                if cq < 0 or cq >= shape[a]:
                    continue
                q = p + direction * strides[a]
                if state[q] == KNOWN:
                    # Order 2: p may now be the far sample, along a, of the second-order stencil
                    # of the sample beyond q -- if T[p] <= T[q], which in the march means a tie
                    # (a front parallel to a grid line or plane). Then that sample, if TRIAL, is
                    # updated again; else it would keep the value it got from q alone, and the
                    # answer would depend on which of two equal values the heap hands out first.
                    cq += direction
                    if order != 2 or T[p] > T[q] or cq < 0 or cq >= shape[a]:
                        continue
                    q += direction * strides[a]
                    if state[q] != TRIAL:
                        continue
                # Per axis b, the upwind neighbour of q is its smaller KNOWN neighbour along b
                # (first order: term (T - t1)^2 / h^2). With order 2, when the sample two steps
                # away in the same direction is KNOWN and not larger, the one-sided second-order
                # difference (3T - 4 t1 + t2) / 2h replaces it: term 9 / (4 h^2) (T - t')^2 with
                # t' = (4 t1 - t2) / 3. The side rule: across an interface t2 enters with its sign
                # (-T there: a difference of the smooth signed distance); a starting sample is
                # never t2.
                n = 0
                for b in range(ndim):
                    cb = cq if b == a else coord[b]
                    best = np.inf
                    best_dir = 0
                    if cb > 0:
                        q1 = q - strides[b]
                        if state[q1] == KNOWN:
                            best = T[q1]
                            best_dir = -1
                    if cb < shape[b] - 1:
                        q1 = q + strides[b]
                        if state[q1] == KNOWN and T[q1] < best:
                            best = T[q1]
                            best_dir = 1
                    if best_dir == 0:
                        continue  # no KNOWN neighbour along b: no term
                    h = spacing[b]
                    t[n] = best
                    alpha[n] = 1.0 / (h * h)
                    if order == 2:
                        c2 = cb + 2 * best_dir
                        if 0 <= c2 < shape[b]:
                            q2 = q + 2 * best_dir * strides[b]
                            if state[q2] == KNOWN:
                                t2 = T[q2]
                                usable = True
                                if use_side and side[q2] != side[q]:
                                    if side_is_sign:
                                        t2 = -t2
                                    else:
                                        usable = False
                                if usable and t2 <= best:
                                    t[n] = (4.0 * best - t2) / 3.0
                                    alpha[n] = 9.0 / (4.0 * h * h)
                    n += 1
                f = speed[0] if one_speed else speed[q]
                value = solve_upwind(t[0], alpha[0], t[1], alpha[1], t[2], alpha[2], n, 1.0 / (f * f))
                if value < T[q]:
                    T[q] = value
                    state[q] = TRIAL
                    size = heap_push_or_decrease(heap, key, pos, size, q, value)
                    if record:
                        upd_step[n_upd] = n_acc
                        upd_index[n_upd] = q
                        upd_value[n_upd] = value
                        n_upd += 1
    # 3. Whatever is not KNOWN was not reached within the band.
    for p in range(n_points):
        if state[p] != KNOWN:
            T[p] = np.inf
    return n_acc, n_upd


# ---------------------------------------------------------------------------------------------
# Initialisation at an interface: sub-cell distances from the linearly interpolated crossings
# ---------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def band_value(p, phi, shape, strides, spacing):
    """Distance estimate of sample ``p`` if it is next to the zero crossing of ``phi``, else ``inf``.

    A sample is next to the interface when a face neighbour lies on the other side
    (``phi < 0`` is inside). Along such an axis the crossing sits, by linear interpolation, at
    ``theta h`` with ``theta = phi / (phi - phi_neighbour)``: the one-sided slope
    ``|phi - phi_neighbour| / h`` is the derivative there (the nearer crossing if both sides
    cross). Along an axis without a crossing it is the smaller one-sided slope (minmod). The
    distance is ``|phi| / |grad phi|``: exact for a planar interface and any linear phi, and for
    a mask (phi = +-1/2) it gives h / (2 sqrt(k)) with k crossing axes, i.e. the planar formula
    1/d^2 = sum over crossing axes of 1/d_a^2 with d_a = h/2.
    """
    ndim = len(shape)
    v = phi[p]
    if v == 0.0:
        return 0.0
    inside = v < 0.0
    g2 = 0.0
    crossed_any = False
    for a in range(ndim):
        c = (p // strides[a]) % shape[a]
        h = spacing[a]
        lo_ok = c > 0
        hi_ok = c < shape[a] - 1
        lo = phi[p - strides[a]] if lo_ok else 0.0
        hi = phi[p + strides[a]] if hi_ok else 0.0
        slope = 0.0
        crossed = False
        if lo_ok and (lo < 0.0) != inside:
            slope = abs(v - lo) / h
            crossed = True
        if hi_ok and (hi < 0.0) != inside:
            s = abs(hi - v) / h
            if s > slope:
                slope = s
            crossed = True
        if crossed:
            crossed_any = True
            g2 += slope * slope
        else:
            # No crossing along this axis: the smaller of the two one-sided slopes (minmod;
            # 0 if they disagree in sign), so a kink of phi -- the medial axis of a corner --
            # does not leak into the slope the way a central difference across it would.
            d_lo = (v - lo) / h
            d_hi = (hi - v) / h
            if lo_ok and hi_ok:
                if d_lo * d_hi <= 0.0:
                    d = 0.0
                elif abs(d_lo) < abs(d_hi):
                    d = d_lo
                else:
                    d = d_hi
            elif lo_ok:
                d = d_lo
            elif hi_ok:
                d = d_hi
            else:
                d = 0.0
            g2 += d * d
    return abs(v) / np.sqrt(g2) if crossed_any else np.inf


@njit(cache=True, parallel=True, error_model="numpy")
def initial_band_kernel(phi, shape, strides, spacing, out):
    """:func:`band_value` of every sample, in parallel (large grids)."""
    for p in prange(phi.shape[0]):
        out[p] = band_value(p, phi, shape, strides, spacing)


@njit(cache=True, error_model="numpy")
def initial_band_kernel_serial(phi, shape, strides, spacing, out):
    """The same on one thread: waking the thread pool costs more than a small grid."""
    for p in range(phi.shape[0]):
        out[p] = band_value(p, phi, shape, strides, spacing)


# ---------------------------------------------------------------------------------------------
# References: brute force and an exact Euclidean distance transform
# ---------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def brute_force_value(p, shape, strides, spacing, src_coord, src_value):
    """min over sources s of value_s + |x_p - x_s|: one pass over all sources for sample p."""
    ndim = len(shape)
    best = np.inf
    for s in range(src_value.shape[0]):
        d2 = 0.0
        for a in range(ndim):
            d = ((p // strides[a]) % shape[a]) * spacing[a] - src_coord[s, a]
            d2 += d * d
        value = src_value[s] + np.sqrt(d2)
        if value < best:
            best = value
    return best


@njit(cache=True, parallel=True, error_model="numpy")
def brute_force_kernel(shape, strides, spacing, src_coord, src_value, out):
    """:func:`brute_force_value` of every sample, in parallel (large N x M)."""
    for p in prange(out.shape[0]):
        out[p] = brute_force_value(p, shape, strides, spacing, src_coord, src_value)


@njit(cache=True, error_model="numpy")
def brute_force_kernel_serial(shape, strides, spacing, src_coord, src_value, out):
    """The same on one thread."""
    for p in range(out.shape[0]):
        out[p] = brute_force_value(p, shape, strides, spacing, src_coord, src_value)


@njit(cache=True, error_model="numpy", inline="always")
def edt_row(f, row, h2, v, z):
    """1D squared-distance transform of ``f[row]`` in place (Felzenszwalb & Huttenlocher).

    The row becomes d(q) = min_p f(p) + h2 (q - p)^2: the lower envelope of the parabolas rooted
    at the samples with finite f, built left to right (``v``: roots, ``z``: where each parabola
    starts to be the lowest), then read off. Exact, O(n). ``v`` and ``z`` are scratch space.
    """
    n = f.shape[1]
    g = f[row].copy()
    k = -1
    s = 0.0
    for q in range(n):
        if g[q] == np.inf:
            continue
        if k < 0:
            k = 0
            v[0] = q
            z[0] = -np.inf
            z[1] = np.inf
            continue
        while True:
            p = v[k]
            # where the parabolas rooted at p and q meet
            s = ((g[q] + h2 * q * q) - (g[p] + h2 * p * p)) / (2.0 * h2 * (q - p))
            if s <= z[k]:
                k -= 1
                if k < 0:
                    break
            else:
                break
        k += 1
        v[k] = q
        z[k] = -np.inf if k == 0 else s
        z[k + 1] = np.inf
    if k < 0:
        return  # no finite sample in this row: it stays inf
    j = 0
    for q in range(n):
        while z[j + 1] < q:
            j += 1
        d = q - v[j]
        f[row, q] = g[v[j]] + h2 * d * d


@njit(cache=True, parallel=True, error_model="numpy")
def edt_lines_kernel(f, h2):
    """:func:`edt_row` on every row of ``f``, in parallel (large grids)."""
    n = f.shape[1]
    for row in prange(f.shape[0]):
        edt_row(f, row, h2, np.empty(n, dtype=np.int64), np.empty(n + 1, dtype=np.float64))


@njit(cache=True, error_model="numpy")
def edt_lines_kernel_serial(f, h2):
    """The same on one thread, with one scratch buffer for all rows."""
    n = f.shape[1]
    v = np.empty(n, dtype=np.int64)
    z = np.empty(n + 1, dtype=np.float64)
    for row in range(f.shape[0]):
        edt_row(f, row, h2, v, z)
