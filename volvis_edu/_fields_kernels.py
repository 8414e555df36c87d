"""Numba kernels behind :mod:`volvis_edu.fields` (plain loops, read them next to lesson 00).

The small ``@njit`` helpers here (``cell_and_weight``, ``cell_corners``, ``blend_corners``,
``trilinear_at``, ``central_difference``) are the one implementation of trilinear interpolation
and of the central-difference gradient: the ray caster, marching cubes' normals and the
dividing-cubes renderer call them from their own kernels.
"""

from numba import njit, prange

# Fused multiply-add only: a * b + c in one rounding. No other fast-math licence (infinities and
# NaN keep their meaning: callers use inf for "never" and -inf for "nothing seen yet").
FMA = {"contract"}


@njit(cache=True, fastmath=FMA)
def cell_and_weight(x, n):
    """The cell ``i`` holding index coordinate ``x`` on an axis of ``n`` samples, and ``x - i``.

    A point on the last sample belongs to the last cell (``i = n - 2``, weight 1).
    """
    i = min(int(x), n - 2)
    return i, x - i


@njit(cache=True, fastmath=FMA)
def cell_corners(data, i, j, k):
    """The 8 corner values of cell (i, j, k), named c<x><y><z> by their offsets (0 or 1)."""
    return (
        float(data[i, j, k]), float(data[i + 1, j, k]), float(data[i, j + 1, k]), float(data[i + 1, j + 1, k]),
        float(data[i, j, k + 1]), float(data[i + 1, j, k + 1]), float(data[i, j + 1, k + 1]),
        float(data[i + 1, j + 1, k + 1]),
    )  # fmt: skip


@njit(cache=True, fastmath=FMA)
def blend_corners(corners, u, v, w):
    """Trilinear blend of a cell's corners at local coordinates (u, v, w): along x, then y, then z."""
    c000, c100, c010, c110, c001, c101, c011, c111 = corners
    c00 = c000 * (1.0 - u) + c100 * u
    c10 = c010 * (1.0 - u) + c110 * u
    c01 = c001 * (1.0 - u) + c101 * u
    c11 = c011 * (1.0 - u) + c111 * u
    c0 = c00 * (1.0 - v) + c10 * v
    c1 = c01 * (1.0 - v) + c11 * v
    return c0 * (1.0 - w) + c1 * w


@njit(cache=True, fastmath=FMA)
def trilinear_at(data, i, j, k, u, v, w):
    """Trilinear value in cell (i, j, k) at local coordinates (u, v, w)."""
    return blend_corners(cell_corners(data, i, j, k), u, v, w)


@njit(cache=True)
def central_difference(data, i, j, k, hx, hy, hz):
    """The gradient of a 3D grid at sample (i, j, k): (f[i+1] - f[i-1]) / 2h inside.

    At a border the neighbour on one side is missing: the forward or backward difference over
    one spacing is used instead (first-order accurate there).
    """
    ni, nj, nk = data.shape
    i0 = max(i - 1, 0)
    i1 = min(i + 1, ni - 1)
    j0 = max(j - 1, 0)
    j1 = min(j + 1, nj - 1)
    k0 = max(k - 1, 0)
    k1 = min(k + 1, nk - 1)
    gx = (float(data[i1, j, k]) - float(data[i0, j, k])) / ((i1 - i0) * hx)
    gy = (float(data[i, j1, k]) - float(data[i, j0, k])) / ((j1 - j0) * hy)
    gz = (float(data[i, j, k1]) - float(data[i, j, k0])) / ((k1 - k0) * hz)
    return gx, gy, gz


@njit(cache=True, parallel=True)
def trilinear_kernel(data, points_index, outside, out):
    """Trilinear interpolation at points given in (fractional) index coordinates.

    For each point: find the cell (i, j, k) that holds it, the local coordinates (u, v, w) in
    [0, 1] inside that cell, then blend the 8 corner values, one axis at a time.
    """
    ni, nj, nk = data.shape
    for p in prange(points_index.shape[0]):
        x = points_index[p, 0]
        y = points_index[p, 1]
        z = points_index[p, 2]
        if x < 0.0 or y < 0.0 or z < 0.0 or x > ni - 1 or y > nj - 1 or z > nk - 1:
            out[p] = outside
            continue
        i, u = cell_and_weight(x, ni)
        j, v = cell_and_weight(y, nj)
        k, w = cell_and_weight(z, nk)
        out[p] = trilinear_at(data, i, j, k, u, v, w)


@njit(cache=True, parallel=True)
def gradient3_kernel(data, spacing, out):
    """Central differences at every sample (see :func:`central_difference`)."""
    ni, nj, nk = data.shape
    hx, hy, hz = spacing[0], spacing[1], spacing[2]
    for i in prange(ni):
        for j in range(nj):
            for k in range(nk):
                gx, gy, gz = central_difference(data, i, j, k, hx, hy, hz)
                out[i, j, k, 0] = gx
                out[i, j, k, 1] = gy
                out[i, j, k, 2] = gz


@njit(cache=True, parallel=True)
def gradient2_kernel(data, spacing, out):
    """The 2D version of :func:`gradient3_kernel`."""
    ni, nj = data.shape
    hx, hy = spacing[0], spacing[1]
    for i in prange(ni):
        i0 = max(i - 1, 0)
        i1 = min(i + 1, ni - 1)
        for j in range(nj):
            j0 = max(j - 1, 0)
            j1 = min(j + 1, nj - 1)
            out[i, j, 0] = (data[i1, j] - data[i0, j]) / ((i1 - i0) * hx)
            out[i, j, 1] = (data[i, j1] - data[i, j0]) / ((j1 - j0) * hy)
