"""Numba kernels of the ray caster (read them next to lessons 09 and 10).

Each pixel's ray is made (``pixel_ray``), clipped to the volume's box (``clip_ray``) and then
followed in **index coordinates** of the volume (sample ``data[i, j, k]`` sits at ``(i, j, k)``):
``o = (origin_world - grid_origin) / spacing`` and ``d = direction_world / spacing``, so the
sample at distance ``t`` (world units) along the ray is at ``o + t d``. The path through the box
is cut into slabs of thickness ``step`` (the last one thinner), each represented by the sample
at its middle (``slabs``, ``sample_t``). Rays are handed to threads in square tiles of pixels
(``composite_kernel``). ``Camera.rays``, ``clip_rays`` and ``ray_samples`` call the same helpers.

Per sample the pipeline of the lecture: 1. interpolation (trilinear, of the float32 samples in
float32), 2. gradient (central differences once per volume, interpolated like the value),
3. classification (lookup table: ``table_position``, the package's one table lookup),
4. shading (Blinn-Phong of the interpolated gradient's direction, ``shading_at``), 5. compositing (front to back, with early ray termination). Empty space
is leapt over: every block of cells knows how far (in blocks) the nearest block with a visible
value is (``leap_distance_kernel``), and a ray in an empty block jumps across all of that.

Where this module differs from the helpers of ``volvis_edu._fields_kernels`` (``cell_index``
clamps at 0 too, ``trilinear32`` blends in float32) it is for speed, and said so there.
"""

import math

import numpy as np
from numba import njit, prange

from .._fields_kernels import FMA, cell_and_weight, project_point, trilinear_at


@njit(cache=True, fastmath=FMA)
def table_position(value, lo, scale, n):
    """Entry ``index`` and fraction ``frac`` of ``value`` in a lookup table of ``n`` entries from ``lo``.

    Entry ``e`` holds the function at ``lo + e / scale``; the value lies ``frac`` of the way from
    entry ``index`` to entry ``index + 1``. Values beyond the ends (infinities too) get the end
    entries.
    """
    p = min(max((value - lo) * scale, 0.0), n - 1.0)  # beyond the ends: the end entries
    # max(.., 0) changes nothing (p >= 0) but tells the compiler: no wrap-around test on reads
    index = max(min(int(p), n - 2), 0)
    return index, p - index


@njit(cache=True, fastmath=FMA)
def lookup_kernel(table, values, lo, scale, out):
    """``out[v]``: row ``table_position(values[v])`` of ``table`` (n, c) blended linearly with the next.

    What :meth:`TransferFunction.lookup` runs (through ``transfer.interpolate_table``), so the NumPy
    ray caster, MIP's classification and the object-order renderers read a table exactly as the
    kernels here do. A NaN value has no place in the table: its row of ``out`` is NaN.
    """
    n, channels = table.shape
    for v in range(values.shape[0]):
        value = values[v]
        if math.isnan(value):
            for c in range(channels):
                out[v, c] = math.nan
            continue
        index, frac = table_position(value, lo, scale, n)
        for c in range(channels):
            out[v, c] = table[index, c] * (1.0 - frac) + table[index + 1, c] * frac


@njit(cache=True, fastmath=FMA)
def specular_power(x, shininess):
    """x ** shininess; by repeated squaring for whole exponents (a few multiplications instead of pow)."""
    n = int(shininess)
    if n != shininess or n > 1024:
        return x**shininess
    result = 1.0
    base = x
    while n > 0:
        if n & 1:
            result *= base
        base *= base
        n >>= 1
    return result


@njit(cache=True, fastmath=FMA)
def pixel_ray(col, row, width, height, perspective, position, forward, right, up, scale):
    """World origin and unit direction of the ray through the centre of pixel (row, col).

    Pixel centres map to x in [-aspect, aspect] (left to right) and y in [-1, 1] (bottom to
    top; row 0 is the top row). Orthographic: the ray starts at ``position + scale (x right +
    y up)`` and goes along ``forward`` (``scale`` = parallel scale). Perspective: it starts at
    the eye and goes along ``forward + scale (x right + y up)``, normalised (``scale`` =
    tan(view angle / 2)).
    """
    x = ((col + 0.5) / width * 2.0 - 1.0) * (width / height)
    y = 1.0 - (row + 0.5) / height * 2.0
    if perspective:
        dx = forward[0] + scale * (x * right[0] + y * up[0])
        dy = forward[1] + scale * (x * right[1] + y * up[1])
        dz = forward[2] + scale * (x * right[2] + y * up[2])
        norm = math.sqrt(dx * dx + dy * dy + dz * dz)
        return position[0], position[1], position[2], dx / norm, dy / norm, dz / norm
    ox = position[0] + scale * (x * right[0] + y * up[0])
    oy = position[1] + scale * (x * right[1] + y * up[1])
    oz = position[2] + scale * (x * right[2] + y * up[2])
    return ox, oy, oz, forward[0], forward[1], forward[2]


@njit(cache=True, parallel=True)
def project_kernel(view, points, out):
    """``project_point`` of every row of ``points`` (n, 3) into ``out`` (n, 3)."""
    for p in prange(points.shape[0]):
        out[p, 0], out[p, 1], out[p, 2] = project_point(view, points[p, 0], points[p, 1], points[p, 2])


@njit(cache=True, fastmath=FMA)
def slab(o, d, lo, hi, t_near, t_far):
    """Narrow [t_near, t_far] to where o + t d lies between the planes lo and hi of one axis."""
    if d == 0.0:
        if o < lo or o > hi:
            return 1.0, 0.0  # parallel to the slab and outside it: never inside
        return t_near, t_far
    t0 = (lo - o) / d
    t1 = (hi - o) / d
    if t0 > t1:
        t0, t1 = t1, t0
    return max(t_near, t0), min(t_far, t1)


@njit(cache=True, fastmath=FMA)
def clip_ray(ox, oy, oz, dx, dy, dz, lower, upper):
    """The slab method: the ray is inside the box between its latest entry and earliest exit.

    Returns (t_near, t_far) with t_near >= 0; the ray misses the box where t_far < t_near.
    """
    t_near, t_far = 0.0, math.inf
    t_near, t_far = slab(ox, dx, lower[0], upper[0], t_near, t_far)
    t_near, t_far = slab(oy, dy, lower[1], upper[1], t_near, t_far)
    t_near, t_far = slab(oz, dz, lower[2], upper[2], t_near, t_far)
    return t_near, t_far


@njit(cache=True, parallel=True)
def rays_kernel(width, height, perspective, position, forward, right, up, scale, origins, directions):
    """Every pixel's ray (``pixel_ray``) into ``origins`` and ``directions`` of shape (height, width, 3)."""
    for row in prange(height):
        for col in range(width):
            ox, oy, oz, dx, dy, dz = pixel_ray(
                col, row, width, height, perspective, position, forward, right, up, scale
            )
            origins[row, col, 0], origins[row, col, 1], origins[row, col, 2] = ox, oy, oz
            directions[row, col, 0], directions[row, col, 1], directions[row, col, 2] = dx, dy, dz


@njit(cache=True, parallel=True)
def pixel_rays_kernel(view, pixels, origins, directions):
    """``pixel_ray`` of each (col, row) in ``pixels`` (n, 2) into ``origins`` and ``directions`` (n, 3)."""
    width, height, perspective, position, forward, right, up, scale = view
    for p in prange(pixels.shape[0]):
        ox, oy, oz, dx, dy, dz = pixel_ray(
            pixels[p, 0], pixels[p, 1], width, height, perspective, position, forward, right, up, scale
        )
        origins[p, 0], origins[p, 1], origins[p, 2] = ox, oy, oz
        directions[p, 0], directions[p, 1], directions[p, 2] = dx, dy, dz


@njit(cache=True, parallel=True)
def clip_kernel(origins, directions, lower, upper, t_near, t_far):
    """``clip_ray`` for rays given as (n, 3) arrays."""
    for r in prange(origins.shape[0]):
        t_near[r], t_far[r] = clip_ray(
            origins[r, 0], origins[r, 1], origins[r, 2], directions[r, 0], directions[r, 1], directions[r, 2],
            lower, upper,
        )  # fmt: skip


@njit(cache=True, fastmath=FMA)
def cell_index(x, n):
    """The cell ``i`` holding index coordinate ``x`` on an axis of ``n`` samples, and ``x - i``.

    ``_fields_kernels.cell_and_weight`` with the index also clamped at 0. The renderers' sample
    points lie inside the grid up to rounding, so the clamps change nothing there; but knowing
    that the index is never negative lets the compiler drop the wrap-around test that
    NumPy-style indexing puts on every array access (eight of them per new cell).
    """
    i = max(min(int(x), n - 2), 0)
    return i, x - i


@njit(cache=True, fastmath=FMA)
def blend32(c000, c100, c010, c110, c001, c101, c011, c111, u, v, w):
    """Trilinear blend of 8 float32 corners in float32 (u, v, w float32 too); see ``blend_corners``.

    The samples are stored as float32; blending them in that precision saves a conversion per
    corner, and seven digits are more than an 8- to 16-bit scan or a lookup table resolves.
    """
    one = np.float32(1.0)
    c00 = c000 * (one - u) + c100 * u
    c10 = c010 * (one - u) + c110 * u
    c01 = c001 * (one - u) + c101 * u
    c11 = c011 * (one - u) + c111 * u
    c0 = c00 * (one - v) + c10 * v
    c1 = c01 * (one - v) + c11 * v
    return c0 * (one - w) + c1 * w


@njit(cache=True, fastmath=FMA)
def trilinear32(data, i, j, k, u, v, w):
    """Trilinear value of a float32 grid in cell (i, j, k), blended in float32, returned as float."""
    d = data
    return float(
        blend32(
            d[i, j, k], d[i + 1, j, k], d[i, j + 1, k], d[i + 1, j + 1, k],
            d[i, j, k + 1], d[i + 1, j, k + 1], d[i, j + 1, k + 1], d[i + 1, j + 1, k + 1],
            np.float32(u), np.float32(v), np.float32(w),
        )
    )  # fmt: skip


@njit(cache=True, fastmath=FMA)
def box_exit(ox, oy, oz, dx, dy, dz, lower, upper):
    """Distance t at which the ray o + t d, inside the box ``lower <= p <= upper``, leaves it.

    Only the exit face of each axis matters (the one the ray moves toward); an axis along which
    the ray does not move never limits the exit.
    """
    t_exit = math.inf
    if dx > 0.0:
        t_exit = (upper[0] - ox) / dx
    elif dx < 0.0:
        t_exit = (lower[0] - ox) / dx
    if dy > 0.0:
        t_exit = min(t_exit, (upper[1] - oy) / dy)
    elif dy < 0.0:
        t_exit = min(t_exit, (lower[1] - oy) / dy)
    if dz > 0.0:
        t_exit = min(t_exit, (upper[2] - oz) / dz)
    elif dz < 0.0:
        t_exit = min(t_exit, (lower[2] - oz) / dz)
    return t_exit


@njit(cache=True, fastmath=FMA)
def leap_box(bi, bj, bk, reach, block, shape):
    """Index-space box of the blocks within ``reach - 1`` of block (bi, bj, bk) (Chebyshev distance).

    Block b covers cells ``b * block .. (b + 1) * block - 1``, i.e. index coordinates from
    ``b * block`` to ``(b + 1) * block`` (clipped to the grid, whose last coordinate is n - 1).
    """
    n = reach - 1
    lower = (max(bi - n, 0) * block, max(bj - n, 0) * block, max(bk - n, 0) * block)
    upper = (
        min((bi + n + 1) * block, shape[0] - 1),
        min((bj + n + 1) * block, shape[1] - 1),
        min((bk + n + 1) * block, shape[2] - 1),
    )
    return lower, upper


@njit(cache=True, fastmath=FMA)
def slabs(t_near, t_far, step):
    """How a ray's path [t_near, t_far] is cut into slabs: ``(n_full, rest, n_samples)``.

    ``n_full`` slabs of thickness ``step``, then one thinner slab of thickness ``rest`` (if any).
    Each slab is represented by the sample at its middle (the midpoint rule), so a path of
    length L gets exactly L worth of slabs whatever the step.
    """
    length = t_far - t_near
    n_full = math.floor(length / step)
    rest = length - n_full * step
    if rest > 1e-9 * step:
        return n_full, rest, n_full + 1
    return n_full, 0.0, n_full


@njit(cache=True, fastmath=FMA)
def sample_t(s, t_near, step, n_full, rest, offset=0.5):
    """Distance along the ray of sample s: ``offset`` of the way into its slab (0.5: the middle).

    A jittered ray (``render(jitter=True)``) takes its own ``offset`` in [0, 1): its samples all
    move by the same fraction of a step, so neighbouring rays no longer sample the same depths.
    """
    if s < n_full:
        return t_near + (s + offset) * step
    return t_near + n_full * step + offset * rest


@njit(cache=True, fastmath=FMA)
def first_sample_after(t, t_near, step, offset=0.5):
    """Index of the first full-slab sample at or after distance t (a little before, to be safe)."""
    return math.ceil((t - t_near) / step - offset - 1e-6)


@njit(cache=True, fastmath=FMA)
def pixel_index_ray(
    col, row, width, height, perspective, position, forward, right, up, scale, lower, upper, origin, spacing
):
    """Pixel (col, row)'s ray, clipped to the box, in index coordinates; also its world direction.

    Either may lie outside the image (adaptive refinement casts a margin of rays beyond its edge).
    """
    ox, oy, oz, dx, dy, dz = pixel_ray(
        col, row, width, height, perspective, position, forward, right, up, scale
    )
    t_near, t_far = clip_ray(ox, oy, oz, dx, dy, dz, lower, upper)
    io = ((ox - origin[0]) / spacing[0], (oy - origin[1]) / spacing[1], (oz - origin[2]) / spacing[2])
    idir = (dx / spacing[0], dy / spacing[1], dz / spacing[2])
    return io, idir, (dx, dy, dz), t_near, t_far


@njit(cache=True, fastmath=FMA)
def ray_at(view, grid, col, row):
    """``pixel_index_ray`` of pixel (col, row) for the kernels' ``view`` and ``grid`` tuples."""
    width, height, perspective, position, forward, right, up, scale = view
    lower, upper, origin, spacing = grid
    return pixel_index_ray(
        col,
        row,
        width,
        height,
        perspective,
        position,
        forward,
        right,
        up,
        scale,
        lower,
        upper,
        origin,
        spacing,
    )


@njit(cache=True)
def tiling(width, height, tile):
    """``(tiles_x, n_tiles, stride)``: the image cut into ``tile`` x ``tile`` squares, and the
    step (``tile_stride``) by which the tasks visit them."""
    tiles_x = (width + tile - 1) // tile
    n_tiles = tiles_x * ((height + tile - 1) // tile)
    return tiles_x, n_tiles, tile_stride(n_tiles)


@njit(cache=True)
def tile_corner(task, tiling_, tile):
    """(row0, col0) of the first pixel of task ``task``'s tile.

    Tasks visit the tiles in a scattered order: a thread handed a contiguous range of tasks
    gets tiles from all over the image, not one half of it that may be emptier.
    """
    tiles_x, n_tiles, stride = tiling_
    tile_index = (task * stride) % n_tiles
    return (tile_index // tiles_x) * tile, (tile_index % tiles_x) * tile


@njit(cache=True)
def ray_offset(offsets, r):
    """How far into its slabs ray r samples: ``offsets[r]``, or the middle if there are none."""
    return offsets[r] if offsets.shape[0] > 0 else 0.5


@njit(cache=True, fastmath=FMA)
def sample_points_kernel(data, points, out):
    """Trilinear values at points in index coordinates, clamped into the grid as the renderers do.

    Serial on purpose: it serves one ray at a time (``ray_samples``), where starting threads
    would cost more than the work.
    """
    ni, nj, nk = data.shape
    for p in range(points.shape[0]):
        i, u = cell_and_weight(min(max(points[p, 0], 0.0), ni - 1.0), ni)
        j, v = cell_and_weight(min(max(points[p, 1], 0.0), nj - 1.0), nj)
        k, w = cell_and_weight(min(max(points[p, 2], 0.0), nk - 1.0), nk)
        out[p] = trilinear_at(data, i, j, k, u, v, w)


@njit(cache=True, parallel=True)
def block_minmax_kernel(data, block, out_min, out_max):
    """Smallest and largest sample of every block of ``block`` cells per axis.

    Block b covers cells b*block .. b*block + block - 1, hence samples b*block .. (b+1)*block
    (the last layer is shared with the next block): every trilinear value inside it lies
    between these two numbers.
    """
    ni, nj, nk = data.shape
    nbi, nbj, nbk = out_min.shape
    for bi in prange(nbi):
        for bj in range(nbj):
            for bk in range(nbk):
                lo = math.inf
                hi = -math.inf
                for i in range(bi * block, min(bi * block + block, ni - 1) + 1):
                    for j in range(bj * block, min(bj * block + block, nj - 1) + 1):
                        for k in range(bk * block, min(bk * block + block, nk - 1) + 1):
                            value = data[i, j, k]
                            lo = min(lo, value)
                            hi = max(hi, value)
                out_min[bi, bj, bk] = lo
                out_max[bi, bj, bk] = hi


@njit(cache=True)
def leap_distance_kernel(visible, out):
    """How far empty space reaches around every block: the chessboard distance to a visible block.

    ``out[b]`` is 0 for a visible block; for an empty one it is the smallest
    ``max(|bi - ci|, |bj - cj|, |bk - ck|)`` over the visible blocks c (255 at most), so every
    block within ``out[b] - 1`` of b is empty and a ray can leap across that whole cube at once.
    Two passes of the 26-neighbour chamfer (forward, then backward) give this distance exactly.
    """
    ni, nj, nk = visible.shape
    far = 255
    for i in range(ni):
        for j in range(nj):
            for k in range(nk):
                out[i, j, k] = 0 if visible[i, j, k] else far
    for sweep in (1, -1):
        for a in range(ni):
            i = a if sweep == 1 else ni - 1 - a
            for b in range(nj):
                j = b if sweep == 1 else nj - 1 - b
                for c in range(nk):
                    k = c if sweep == 1 else nk - 1 - c
                    best = out[i, j, k]
                    if best == 0:
                        continue
                    # the 13 neighbours already swept: previous plane, previous row, previous block
                    for di in range(-1, 1):
                        for dj in range(-1, 2):
                            for dk in range(-1, 2):
                                if di == 0 and (dj > 0 or (dj == 0 and dk >= 0)):
                                    continue
                                ni_ = i + sweep * di
                                nj_ = j + sweep * dj
                                nk_ = k + sweep * dk
                                if 0 <= ni_ < ni and 0 <= nj_ < nj and 0 <= nk_ < nk:
                                    best = min(best, out[ni_, nj_, nk_] + 1)
                    out[i, j, k] = best


@njit(cache=True, fastmath=FMA)
def blinn_phong_terms(gx, gy, gz, lx, ly, lz, hx, hy, hz, ambient, diffuse, specular, shininess):
    """``(lit, highlight)`` of Blinn-Phong for the normal -grad f / |grad f| (see ``shade_blinn_phong``).

    ``l`` is the unit vector toward the light, ``h`` the unit half vector (0 where there is
    none); the shaded colour is ``colour * lit + highlight``.
    """
    norm2 = gx * gx + gy * gy + gz * gz
    if norm2 == 0.0:
        # No normal in a homogeneous region: lit as if facing the light, no highlight.
        return ambient + diffuse, 0.0
    inv_norm = -1.0 / math.sqrt(norm2)  # one division instead of three; minus: n = -grad f
    nx, ny, nz = gx * inv_norm, gy * inv_norm, gz * inv_norm
    n_dot_l = nx * lx + ny * ly + nz * lz
    n_dot_h = nx * hx + ny * hy + nz * hz
    highlight = specular * specular_power(n_dot_h, shininess) if n_dot_h > 0.0 else 0.0
    return ambient + diffuse * max(n_dot_l, 0.0), highlight


@njit(cache=True, fastmath=FMA)
def half_vector(lx, ly, lz, vx, vy, vz):
    """Unit vector halfway between the light and view directions (zero if they are opposite)."""
    hx, hy, hz = lx + vx, ly + vy, lz + vz
    h_norm = math.sqrt(hx * hx + hy * hy + hz * hz)
    if h_norm == 0.0:
        return 0.0, 0.0, 0.0
    return hx / h_norm, hy / h_norm, hz / h_norm


@njit(cache=True, fastmath=FMA)
def shade_blinn_phong(r, g, b, gx, gy, gz, lx, ly, lz, vx, vy, vz, ambient, diffuse, specular, shininess):
    """Blinn-Phong with the normal -grad f / |grad f| (see volvis_edu.rendering.shading).

    ``l`` toward the light and ``v`` toward the eye are unit vectors. The kernels call
    ``blinn_phong_terms`` with the half vector made once per ray.
    """
    hx, hy, hz = half_vector(lx, ly, lz, vx, vy, vz)
    lit, highlight = blinn_phong_terms(
        gx, gy, gz, lx, ly, lz, hx, hy, hz, ambient, diffuse, specular, shininess
    )
    return r * lit + highlight, g * lit + highlight, b * lit + highlight


@njit(cache=True, fastmath=FMA)
def weighted_corners(g, i, j, k, m, weights):
    """Component m of the 8 corner gradients of cell (i, j, k), summed with the trilinear weights."""
    a, b, c, d, e, f, h, q = weights
    near = a * g[i, j, k, m] + b * g[i + 1, j, k, m] + c * g[i, j + 1, k, m] + d * g[i + 1, j + 1, k, m]
    far = e * g[i, j, k + 1, m] + f * g[i + 1, j, k + 1, m] + h * g[i, j + 1, k + 1, m]
    return float(near + (far + q * g[i + 1, j + 1, k + 1, m]))


@njit(cache=True, fastmath=FMA)
def gradient_at(gradient, i, j, k, u, v, w):
    """The gradient (stored as float32 (x, y, z) per sample) interpolated in cell (i, j, k), in float32.

    The same trilinear blend as ``blend32``, written as a weighted sum of the corners: the eight
    weights are made once and serve all three components.
    """
    u, v, w = np.float32(u), np.float32(v), np.float32(w)
    one = np.float32(1.0)
    u0, v0, w0 = one - u, one - v, one - w
    w00, w10, w01, w11 = u0 * v0, u * v0, u0 * v, u * v
    weights = (w00 * w0, w10 * w0, w01 * w0, w11 * w0, w00 * w, w10 * w, w01 * w, w11 * w)
    return (
        weighted_corners(gradient, i, j, k, 0, weights),
        weighted_corners(gradient, i, j, k, 1, weights),
        weighted_corners(gradient, i, j, k, 2, weights),
    )


@njit(cache=True, fastmath=FMA)
def shading_at(gradient, shading, i, j, k, u, v, w):
    """``(lit, highlight)`` at a point of cell (i, j, k): Blinn-Phong of the interpolated gradient.

    ``shading = (lx, ly, lz, hx, hy, hz, ambient, diffuse, specular, shininess)``: the unit
    vectors toward the light and halfway to the eye (one pair per frame), then the coefficients.
    One normal per sample, from the gradient blended like the value: lighting each corner and
    blending the lighting (VTK's CPU ray caster, this module before) gives a corner with a weak,
    off-axis gradient (noise, the far side of a thin shell) as much say as one on the surface,
    so the shade changes with the sample's place in its cell and the voxel layers show as
    rings on curved surfaces; the blended gradient weighs each corner by its gradient's size.
    """
    gx, gy, gz = gradient_at(gradient, i, j, k, u, v, w)
    s = shading
    return blinn_phong_terms(gx, gy, gz, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9])


@njit(cache=True, fastmath=FMA)
def colour_sample(
    gradient, shade_gradient, i, j, k, u, v, w, table, index, frac, alpha, classification, shading
):
    """Steps 2-4 at one sample already classified to ``alpha`` (table row ``index`` + ``frac``):
    its colour, then the gradient-magnitude opacity and the shading where they are asked for.
    ``(r, g, b, alpha)``."""
    _, _, _, gradient_table, gradient_lo, gradient_scale, _ = classification
    cr = table[index, 0] + frac * table[index, 4]
    cg = table[index, 1] + frac * table[index, 5]
    cb = table[index, 2] + frac * table[index, 6]
    if gradient is not None:
        # 2. gradient, interpolated like the value, for the gradient-magnitude opacity
        gx, gy, gz = gradient_at(gradient, i, j, k, u, v, w)
        magnitude = math.sqrt(gx * gx + gy * gy + gz * gz)
        gi, gf = table_position(magnitude, gradient_lo, gradient_scale, gradient_table.shape[0])
        alpha *= gradient_table[gi] * (1.0 - gf) + gradient_table[gi + 1] * gf
    if shade_gradient is not None:
        # 4. shading: Blinn-Phong with the normal -grad f / |grad f| at the sample
        lit, highlight = shading_at(shade_gradient, shading, i, j, k, u, v, w)
        cr = cr * lit + highlight
        cg = cg * lit + highlight
        cb = cb * lit + highlight
    return cr, cg, cb, alpha


@njit(cache=True, fastmath=FMA)
def front_to_back(acc_r, acc_g, acc_b, transparency, cr, cg, cb, alpha):
    """One slab composited behind what is in front: what is still visible through the slabs in
    front (the transparency) sees this slab's light alpha * colour. The new (r, g, b, transparency)."""
    weight = transparency * alpha
    return acc_r + weight * cr, acc_g + weight * cg, acc_b + weight * cb, transparency * (1.0 - alpha)


@njit(cache=True, fastmath=FMA)
def composite_ray_adaptive(data, gradient, shade_gradient, ray, step, classification, shading, widths, shift,
                           early_stop, offset):  # fmt: skip
    """``composite_ray`` with an adaptive step size: slabs as thick as ``widths`` allows.

    ``widths[block]`` (world units) is ``step`` where the block's classification varies and
    more where it is homogeneous. A slab starts where the last one ended, takes its block's
    width, but never reaches past that block (a thick slab would otherwise run into a varying
    neighbour) or the ray's end; its opacity, given per ``step`` by the table, is corrected to
    ``1 - (1 - alpha) ** (width / step)`` (the same correction as for a thin last slab).
    """
    (ox, oy, oz), (dx, dy, dz), _, t_near, t_far = ray
    table, table_lo, table_scale, _, _, _, _ = classification
    ni, nj, nk = data.shape
    block = 1 << shift
    n_table = table.shape[0]
    acc_r = 0.0
    acc_g = 0.0
    acc_b = 0.0
    transparency = 1.0
    stop_transparency = 1.0 - early_stop
    evaluated = 0
    t = t_near
    while t_far - t > 1e-9 * step:
        # Which block the slab starts in: judged half a step in, away from the face just crossed.
        probe = min(t + 0.5 * step, t_far)
        bi = cell_index(ox + probe * dx, ni)[0] >> shift
        bj = cell_index(oy + probe * dy, nj)[0] >> shift
        bk = cell_index(oz + probe * dz, nk)[0] >> shift
        width = widths[bi, bj, bk]
        if width > step:
            lower, upper = leap_box(bi, bj, bk, 1, block, data.shape)
            width = max(step, min(width, box_exit(ox, oy, oz, dx, dy, dz, lower, upper) - t))
        width = min(width, t_far - t)
        ts = t + offset * width
        i, u = cell_index(ox + ts * dx, ni)
        j, v = cell_index(oy + ts * dy, nj)
        k, w = cell_index(oz + ts * dz, nk)
        value = trilinear32(data, i, j, k, u, v, w)
        evaluated += 1
        index, frac = table_position(value, table_lo, table_scale, n_table)
        alpha = table[index, 3] + frac * table[index, 7]
        t += width
        if alpha <= 0.0:
            continue
        cr, cg, cb, alpha = colour_sample(
            gradient, shade_gradient, i, j, k, u, v, w, table, index, frac, alpha, classification, shading
        )
        if width != step:
            # opacity correction: the table holds the opacity of a slab ``step`` thick
            alpha = 1.0 - (1.0 - alpha) ** (width / step)
        acc_r, acc_g, acc_b, transparency = front_to_back(
            acc_r, acc_g, acc_b, transparency, cr, cg, cb, alpha
        )
        if transparency <= stop_transparency:
            break
    return acc_r, acc_g, acc_b, 1.0 - transparency, evaluated


@njit(cache=True, fastmath=FMA)
def composite_ray(
    data, gradient, shade_gradient, ray, step, classification, shading, skipping, early_stop, offset=0.5
):
    """Emission-absorption along one ray, front to back: ``(r, g, b, alpha, samples interpolated)``.

    ``ray = (o, d, world_d, t_near, t_far)``: origin and direction in index coordinates, the
    unit world direction, and the part of the ray inside the box. ``shade_gradient`` (the
    gradient, for shading) and ``gradient`` (for gradient opacity) are None when not
    needed: Numba then compiles this function without those steps, and the loop holds few
    enough values to keep them in registers. ``classification``, ``shading`` and
    ``skipping`` are described in :func:`composite_kernel`; ``offset`` places each sample in
    its slab (``sample_t``).
    """
    (ox, oy, oz), (dx, dy, dz), _, t_near, t_far = ray
    table, table_lo, table_scale, _, _, _, _ = classification
    skip_empty, leap, shift, visible_lower, visible_upper = skipping
    ni, nj, nk = data.shape
    block = 1 << shift
    n_table = table.shape[0]
    n_full, rest, n_steps = slabs(t_near, t_far, step)
    s = 0
    if skip_empty:
        # Outside the box around the visible blocks everything is transparent: start at the
        # last sample before that box and stop after the first one beyond it. The samples
        # stay where they would be without skipping.
        t_in, t_out = clip_ray(ox, oy, oz, dx, dy, dz, visible_lower, visible_upper)
        if t_out < t_in:
            return 0.0, 0.0, 0.0, 0.0, 0
        s = max(0, first_sample_after(t_in, t_near, step, offset) - 1)
        n_steps = min(n_steps, first_sample_after(t_out, t_near, step, offset) + 1)
    # Full slab s has its sample at o + (t_near + (s + offset) step) d = first + s * advance.
    first_x = ox + (t_near + offset * step) * dx
    first_y = oy + (t_near + offset * step) * dy
    first_z = oz + (t_near + offset * step) * dz
    advance_x, advance_y, advance_z = step * dx, step * dy, step * dz
    acc_r = 0.0
    acc_g = 0.0
    acc_b = 0.0
    transparency = 1.0  # 1 - accumulated opacity
    stop_transparency = 1.0 - early_stop
    evaluated = 0
    block_i, block_j, block_k = -1, -1, -1  # the block last found visible
    x, y, z = first_x + s * advance_x, first_y + s * advance_y, first_z + s * advance_z
    while s < n_steps:
        if s == n_full:
            # the last slab is thinner: its sample sits as far into it as the others in theirs
            t = t_near + n_full * step + offset * rest
            x, y, z = ox + t * dx, oy + t * dy, oz + t * dz
        i, u = cell_index(x, ni)
        j, v = cell_index(y, nj)
        k, w = cell_index(z, nk)
        if skip_empty:
            bi, bj, bk = i >> shift, j >> shift, k >> shift
            if bi != block_i or bj != block_j or bk != block_k:
                reach = leap[bi, bj, bk]
                if reach > 0:
                    # Every block within reach - 1 of this one classifies to alpha = 0: leap to
                    # the first sample at (or just before) the far side of that cube of blocks.
                    lower, upper = leap_box(bi, bj, bk, reach, block, data.shape)
                    t_exit = box_exit(ox, oy, oz, dx, dy, dz, lower, upper)
                    s = max(s + 1, first_sample_after(t_exit, t_near, step, offset))
                    x, y, z = first_x + s * advance_x, first_y + s * advance_y, first_z + s * advance_z
                    continue
                block_i, block_j, block_k = bi, bj, bk
        # 1. interpolation
        value = trilinear32(data, i, j, k, u, v, w)
        evaluated += 1
        # 3. classification: row ``index`` of the table holds r, g, b and the step-corrected
        # alpha of entry ``index``, then how much each grows to the next entry (one cache line)
        index, frac = table_position(value, table_lo, table_scale, n_table)
        alpha = table[index, 3] + frac * table[index, 7]
        if (gradient is not None or shade_gradient is not None) and alpha <= 0.0:
            # Transparent: no gradient or shading to compute. (Unshaded, compositing a zero
            # alpha costs less than the test would, so there is no such test then.)
            s += 1
            x, y, z = x + advance_x, y + advance_y, z + advance_z
            continue
        cr, cg, cb, alpha = colour_sample(
            gradient, shade_gradient, i, j, k, u, v, w, table, index, frac, alpha, classification, shading
        )
        if s == n_full:
            # The last slab is thinner than a step: correct its opacity for its thickness.
            alpha = 1.0 - (1.0 - alpha) ** (rest / step)
        # 5. compositing, front to back
        acc_r, acc_g, acc_b, transparency = front_to_back(
            acc_r, acc_g, acc_b, transparency, cr, cg, cb, alpha
        )
        if transparency <= stop_transparency:
            break  # early ray termination: what lies behind can change little
        s += 1
        x, y, z = x + advance_x, y + advance_y, z + advance_z
    return acc_r, acc_g, acc_b, 1.0 - transparency, evaluated


@njit(cache=True)
def tile_stride(n):
    """A step through 0 .. n - 1 that visits every number once (coprime to n), near n / golden ratio."""
    stride = max(int(n * 0.6180339887), 1)
    while math.gcd(stride, n) != 1:
        stride += 1
    return stride


@njit(cache=True, fastmath=FMA)
def composite_pixel(
    data, gradient, shade_gradient, ray, step, classification, shading, skipping, early_stop, offset, widths
):
    """One pixel of ``composite_kernel``: nothing where the ray misses the box, else its composite."""
    if ray[4] < ray[3]:
        return 0.0, 0.0, 0.0, 0.0, 0
    shift = skipping[2]
    if widths is not None:
        return composite_ray_adaptive(
            data,
            gradient,
            shade_gradient,
            ray,
            step,
            classification,
            shading,
            widths,
            shift,
            early_stop,
            offset,
        )
    return composite_ray(data, gradient, shade_gradient, ray, step, classification, shading, skipping, early_stop,
                         offset)  # fmt: skip


@njit(cache=True, parallel=True, fastmath=FMA)
def composite_kernel(
    data, gradient, shade_gradient, view, grid, step, classification, shading, skipping, early_stop, tile, out,
    counts, offsets, pixels, widths,
):  # fmt: skip
    """Emission-absorption ray casting, one ray per pixel, tiles of pixels in parallel.

    ``view = (width, height, perspective, position, forward, right, up, scale)`` describes the
    camera (see ``pixel_ray``), ``grid = (lower, upper, origin, spacing)`` the volume's box and
    grid; ``gradient`` has shape ``data.shape + (3,)``.

    ``classification = (table, lo, scale, gradient_table, gradient_lo, gradient_scale,
    use_gradient_opacity)``: ``table`` (n, 8) holds per entry the colour and opacity (the latter
    already corrected for ``step``, in world units) and their differences to the next entry, so
    a linear interpolation reads one row, one cache line: ``row[:4] + frac * row[4:]``.
    ``shade_gradient`` (the gradient, float32 shape ``data.shape + (3,)``) and ``shading``
    (light, halfway vector and coefficients, see :func:`shading_at`) shade; ``gradient`` scales the opacity by the gradient
    magnitude when ``use_gradient_opacity``; each is None when not used.
    ``skipping = (skip_empty, leap, shift, visible_lower, visible_upper)``: blocks are
    ``2 ** shift`` cells wide, ``leap`` is :func:`leap_distance_kernel` of the visible ones and
    ``visible_lower/upper`` bound them (index coordinates).

    The image is cut into ``tile`` x ``tile`` squares, each one task: neighbouring rays read
    the same cells, so a square's rays find them in the cache where a long row of rays would
    have pushed them out. ``out[r]`` receives the premultiplied (r, g, b, alpha) of pixel r
    (row-major), ``counts[r]`` how many samples it interpolated. ``offsets[r]`` is how far into
    its slabs ray r samples (``sample_t``); an empty ``offsets`` means 0.5, the middle, for all.

    Adaptive sampling: ``pixels`` (n, 2), unless None, lists the (col, row) of the only rays to
    cast, ray p into ``out[p]`` and with ``offsets[p]`` (image-space refinement); ``widths`` (per
    block, world units), unless None, makes each ray take ``composite_ray_adaptive``'s adaptive
    step instead of skipping empty space. Passed as None, Numba compiles the kernel without
    those paths (as for ``gradient`` and ``shade_gradient``): plain rendering does not pay their
    compilation.
    """
    if pixels is not None:
        for p in prange(pixels.shape[0]):
            out[p, 0], out[p, 1], out[p, 2], out[p, 3], counts[p] = composite_pixel(
                data, gradient, shade_gradient, ray_at(view, grid, pixels[p, 0], pixels[p, 1]), step,
                classification, shading, skipping, early_stop, ray_offset(offsets, p), widths,
            )  # fmt: skip
        return
    width, height = view[0], view[1]
    tiles = tiling(width, height, tile)
    for task in prange(tiles[1]):
        row0, col0 = tile_corner(task, tiles, tile)
        for row in range(row0, min(row0 + tile, height)):
            for col in range(col0, min(col0 + tile, width)):
                r = row * width + col
                out[r, 0], out[r, 1], out[r, 2], out[r, 3], counts[r] = composite_pixel(
                    data, gradient, shade_gradient, ray_at(view, grid, col, row), step, classification, shading,
                    skipping, early_stop, ray_offset(offsets, r), widths,
                )  # fmt: skip


@njit(cache=True, fastmath=FMA)
def mip_ray(data, ray, step, block_max, shift, skip_empty, offset=0.5):
    """Largest sample along one ray (``ray`` as in :func:`composite_ray`): ``(maximum, samples)``.

    A block whose largest sample is no larger than the maximum found so far cannot change the
    answer: the ray jumps over it.
    """
    (ox, oy, oz), (dx, dy, dz), _, t_near, t_far = ray
    ni, nj, nk = data.shape
    block = 1 << shift
    n_full, rest, n_steps = slabs(t_near, t_far, step)
    best = -math.inf
    evaluated = 0
    s = 0
    while s < n_steps:
        t = sample_t(s, t_near, step, n_full, rest, offset)
        i, u = cell_index(ox + t * dx, ni)
        j, v = cell_index(oy + t * dy, nj)
        k, w = cell_index(oz + t * dz, nk)
        if skip_empty and block_max[i >> shift, j >> shift, k >> shift] <= best:
            lower, upper = leap_box(i >> shift, j >> shift, k >> shift, 1, block, data.shape)
            t_exit = box_exit(ox, oy, oz, dx, dy, dz, lower, upper)
            s = max(s + 1, first_sample_after(t_exit, t_near, step, offset))
            continue
        best = max(best, trilinear_at(data, i, j, k, u, v, w))
        evaluated += 1
        s += 1
    return best, evaluated


@njit(cache=True, fastmath=FMA)
def mip_pixel(data, ray, step, block_max, shift, skip_empty, offset):
    """One pixel of ``mip_kernel``: -inf where the ray misses the box, else its maximum."""
    if ray[4] < ray[3]:
        return -math.inf, 0
    return mip_ray(data, ray, step, block_max, shift, skip_empty, offset)


@njit(cache=True, parallel=True, fastmath=FMA)
def mip_kernel(data, view, grid, step, block_max, shift, skip_empty, tile, out, counts, offsets, pixels):
    """Maximum intensity projection: ``out[r]`` is the largest sample along pixel r's ray (-inf on a miss).

    Same ``view``, ``grid``, tiles, ``offsets`` and ``pixels`` as :func:`composite_kernel`.
    """
    if pixels is not None:
        for p in prange(pixels.shape[0]):
            out[p], counts[p] = mip_pixel(
                data, ray_at(view, grid, pixels[p, 0], pixels[p, 1]), step, block_max, shift, skip_empty,
                ray_offset(offsets, p),
            )  # fmt: skip
        return
    width, height = view[0], view[1]
    tiles = tiling(width, height, tile)
    for task in prange(tiles[1]):
        row0, col0 = tile_corner(task, tiles, tile)
        for row in range(row0, min(row0 + tile, height)):
            for col in range(col0, min(col0 + tile, width)):
                r = row * width + col
                out[r], counts[r] = mip_pixel(
                    data, ray_at(view, grid, col, row), step, block_max, shift, skip_empty, ray_offset(offsets, r),
                )  # fmt: skip
