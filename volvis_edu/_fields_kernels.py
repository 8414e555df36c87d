"""Numba kernels behind :mod:`volvis_edu.fields` (plain loops, read them next to lesson 00)."""

from numba import njit, prange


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
        # The cell's lower corner; a point on the upper face belongs to the last cell.
        i = min(int(x), ni - 2)
        j = min(int(y), nj - 2)
        k = min(int(z), nk - 2)
        u = x - i
        v = y - j
        w = z - k
        # Blend along x on the four x-edges of the cell ...
        c00 = data[i, j, k] * (1.0 - u) + data[i + 1, j, k] * u
        c10 = data[i, j + 1, k] * (1.0 - u) + data[i + 1, j + 1, k] * u
        c01 = data[i, j, k + 1] * (1.0 - u) + data[i + 1, j, k + 1] * u
        c11 = data[i, j + 1, k + 1] * (1.0 - u) + data[i + 1, j + 1, k + 1] * u
        # ... then along y on the two resulting lines, then along z.
        c0 = c00 * (1.0 - v) + c10 * v
        c1 = c01 * (1.0 - v) + c11 * v
        out[p] = c0 * (1.0 - w) + c1 * w


@njit(cache=True, parallel=True)
def gradient3_kernel(data, spacing, out):
    """Central differences (f[i+1] - f[i-1]) / 2h inside, one-sided differences on the border."""
    ni, nj, nk = data.shape
    hx, hy, hz = spacing[0], spacing[1], spacing[2]
    for i in prange(ni):
        # At a border the neighbour on one side is missing: use the forward or backward
        # difference over one spacing instead (first-order accurate there).
        i0 = max(i - 1, 0)
        i1 = min(i + 1, ni - 1)
        for j in range(nj):
            j0 = max(j - 1, 0)
            j1 = min(j + 1, nj - 1)
            for k in range(nk):
                k0 = max(k - 1, 0)
                k1 = min(k + 1, nk - 1)
                out[i, j, k, 0] = (data[i1, j, k] - data[i0, j, k]) / ((i1 - i0) * hx)
                out[i, j, k, 1] = (data[i, j1, k] - data[i, j0, k]) / ((j1 - j0) * hy)
                out[i, j, k, 2] = (data[i, j, k1] - data[i, j, k0]) / ((k1 - k0) * hz)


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
