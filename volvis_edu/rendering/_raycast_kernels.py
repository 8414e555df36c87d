"""Numba kernels of the ray caster (read them next to lessons 09 and 10).

Each pixel's ray is made (``pixel_ray``), clipped to the volume's box (``clip_ray``) and then
followed in **index coordinates** of the volume (sample ``data[i, j, k]`` sits at ``(i, j, k)``):
``o = (origin_world - grid_origin) / spacing`` and ``d = direction_world / spacing``, so the
sample at distance ``t`` (world units) along the ray is at ``o + t d``. The path through the box
is cut into slabs of thickness ``step`` (the last one thinner), each represented by the sample
at its middle (``slabs``, ``sample_t``). One ray per pixel, rays in parallel (``prange``).
``Camera.rays``, ``clip_rays`` and ``ray_samples`` call the same helpers.

Per sample the pipeline of the lecture: 1. interpolation (trilinear, the helpers of ``volvis_edu._fields_kernels``), 2. gradient (trilinear
interpolation of the central-difference gradient computed once per volume), 3. classification
(lookup table), 4. shading (Blinn-Phong), 5. compositing (front to back, with early ray
termination). Empty space is skipped a block at a time: a block whose samples all classify to
zero opacity is jumped over in one go.
"""

import math

from numba import njit, prange

from .._fields_kernels import FMA, blend_corners, cell_and_weight, cell_corners, trilinear_at

MODE_COMPOSITE = 0
MODE_SHADED = 1


@njit(cache=True, fastmath=FMA)
def table_position(value, lo, scale, n):
    """Entry ``index`` and fraction ``frac`` of ``value`` in a lookup table of ``n`` entries from ``lo``."""
    p = (value - lo) * scale
    if p <= 0.0:
        return 0, 0.0
    if p >= n - 1:
        return n - 2, 1.0
    index = int(p)
    return index, p - index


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
def shade_blinn_phong(r, g, b, gx, gy, gz, lx, ly, lz, vx, vy, vz, ambient, diffuse, specular, shininess):
    """Blinn-Phong with the normal -grad f / |grad f| (see volvis_edu.rendering.shading)."""
    norm = math.sqrt(gx * gx + gy * gy + gz * gz)
    if norm == 0.0:
        # No normal in a homogeneous region: lit as if facing the light, no highlight.
        lit = ambient + diffuse
        return r * lit, g * lit, b * lit
    inv_norm = 1.0 / norm  # one division instead of three
    nx, ny, nz = -gx * inv_norm, -gy * inv_norm, -gz * inv_norm
    n_dot_l = nx * lx + ny * ly + nz * lz
    hx, hy, hz = lx + vx, ly + vy, lz + vz
    h_norm = math.sqrt(hx * hx + hy * hy + hz * hz)
    spec = 0.0
    if h_norm > 0.0:
        n_dot_h = (nx * hx + ny * hy + nz * hz) / h_norm
        if n_dot_h > 0.0:
            spec = specular * specular_power(n_dot_h, shininess)
    lit = ambient + diffuse * max(n_dot_l, 0.0)
    return r * lit + spec, g * lit + spec, b * lit + spec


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
def clip_kernel(origins, directions, lower, upper, t_near, t_far):
    """``clip_ray`` for rays given as (n, 3) arrays."""
    for r in prange(origins.shape[0]):
        t_near[r], t_far[r] = clip_ray(
            origins[r, 0], origins[r, 1], origins[r, 2], directions[r, 0], directions[r, 1], directions[r, 2],
            lower, upper,
        )  # fmt: skip


@njit(cache=True, fastmath=FMA)
def block_exit(ox, oy, oz, inv_x, inv_y, inv_z, bi, bj, bk, block, ni, nj, nk):
    """Distance t at which the ray o + t d leaves the box of block (bi, bj, bk) (index coordinates).

    ``inv_*`` are 1 / d per axis (inf where d is 0, so that axis never limits the exit).
    """
    lo = bi * block
    hi = min(lo + block, ni - 1)
    t_exit = (hi - ox) * inv_x if inv_x > 0.0 else (lo - ox) * inv_x
    lo = bj * block
    hi = min(lo + block, nj - 1)
    t_exit = min(t_exit, (hi - oy) * inv_y if inv_y > 0.0 else (lo - oy) * inv_y)
    lo = bk * block
    hi = min(lo + block, nk - 1)
    t_exit = min(t_exit, (hi - oz) * inv_z if inv_z > 0.0 else (lo - oz) * inv_z)
    return t_exit


@njit(cache=True, fastmath=FMA)
def inverse(d):
    """1 / d, with +inf for d = 0 (a ray parallel to a block face never leaves through it)."""
    return 1.0 / d if d != 0.0 else math.inf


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
def sample_t(s, t_near, step, n_full, rest):
    """Distance along the ray of sample s: the middle of its slab."""
    if s < n_full:
        return t_near + (s + 0.5) * step
    return t_near + n_full * step + 0.5 * rest


@njit(cache=True, fastmath=FMA)
def first_sample_after(t, t_near, step):
    """Index of the first full-slab sample at or after distance t (a little before, to be safe)."""
    return math.ceil((t - t_near) / step - 0.5 - 1e-6)


@njit(cache=True, fastmath=FMA)
def index_ray(
    r, width, height, perspective, position, forward, right, up, scale, lower, upper, origin, spacing
):
    """Pixel r's ray, clipped to the box, in index coordinates; also its world direction."""
    ox, oy, oz, dx, dy, dz = pixel_ray(
        r % width, r // width, width, height, perspective, position, forward, right, up, scale
    )
    t_near, t_far = clip_ray(ox, oy, oz, dx, dy, dz, lower, upper)
    io = ((ox - origin[0]) / spacing[0], (oy - origin[1]) / spacing[1], (oz - origin[2]) / spacing[2])
    idir = (dx / spacing[0], dy / spacing[1], dz / spacing[2])
    return io, idir, (dx, dy, dz), t_near, t_far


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


@njit(cache=True, parallel=True, fastmath=FMA)
def composite_kernel(
    data,
    grad_x,
    grad_y,
    grad_z,
    view,
    grid,
    step,
    rgba_table,
    table_lo,
    table_scale,
    gradient_table,
    gradient_lo,
    gradient_scale,
    use_gradient_opacity,
    mode,
    light,
    headlight,
    ambient,
    diffuse,
    specular,
    shininess,
    block_visible,
    block_shift,
    visible_lower,
    visible_upper,
    skip_empty,
    early_stop,
    out,
    counts,
):
    """Emission-absorption ray casting, front to back, one ray per pixel.

    ``view = (width, height, perspective, position, forward, right, up, scale)`` describes the
    camera (see ``pixel_ray``), ``grid = (lower, upper, origin, spacing)`` the volume's box and
    grid. ``rgba_table`` (n, 4) holds colours and opacities, the latter already corrected for
    ``step`` (world units); one row per table entry keeps a lookup within one or two cache lines.
    Blocks are ``2 ** block_shift`` cells wide; ``visible_lower/upper`` bound the visible ones
    (index coordinates). ``out[r]`` receives the premultiplied
    (r, g, b, alpha) of pixel r (row-major), ``counts[r]`` how many samples it interpolated.
    """
    width, height, perspective, position, forward, right, up, scale = view
    lower, upper, origin, spacing = grid
    block = 1 << block_shift
    ni, nj, nk = data.shape
    n_table = rgba_table.shape[0]
    n_gradient = gradient_table.shape[0]
    need_gradient = mode == MODE_SHADED or use_gradient_opacity
    for r in prange(width * height):
        out[r, 0] = 0.0
        out[r, 1] = 0.0
        out[r, 2] = 0.0
        out[r, 3] = 0.0
        counts[r] = 0
        (ox, oy, oz), (dx, dy, dz), (wx, wy, wz), t_near, t_far = index_ray(
            r, width, height, perspective, position, forward, right, up, scale, lower, upper, origin, spacing
        )
        if t_far < t_near:
            continue  # the ray misses the volume
        inv_x, inv_y, inv_z = inverse(dx), inverse(dy), inverse(dz)
        # Toward the eye, and toward the light (the headlight sits at the eye).
        vx, vy, vz = -wx, -wy, -wz
        if headlight:
            lx, ly, lz = vx, vy, vz
        else:
            lx, ly, lz = light[0], light[1], light[2]
        n_full, rest, n_steps = slabs(t_near, t_far, step)
        s = 0
        if skip_empty:
            # Outside the box around the visible blocks everything is transparent: start at the
            # last sample before that box and stop after the first one beyond it. The samples
            # stay where they would be without skipping.
            t_in, t_out = clip_ray(ox, oy, oz, dx, dy, dz, visible_lower, visible_upper)
            if t_out < t_in:
                continue
            s = max(0, first_sample_after(t_in, t_near, step) - 1)
            n_steps = min(n_steps, first_sample_after(t_out, t_near, step) + 1)
        acc_r = 0.0
        acc_g = 0.0
        acc_b = 0.0
        transparency = 1.0  # 1 - accumulated opacity
        evaluated = 0
        # With steps shorter than a voxel, consecutive samples often share a cell: its corners
        # (values, and gradients once needed) are read once and kept while the ray stays in it.
        cell = (-1, -1, -1)
        gradient_cell = (-1, -1, -1)
        corners = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        corners_x = corners
        corners_y = corners
        corners_z = corners
        while s < n_steps:
            # Sample s sits in the middle of its slab, whether or not blocks were skipped.
            t = sample_t(s, t_near, step, n_full, rest)
            x = min(max(ox + t * dx, 0.0), ni - 1.0)
            y = min(max(oy + t * dy, 0.0), nj - 1.0)
            z = min(max(oz + t * dz, 0.0), nk - 1.0)
            i, u = cell_and_weight(x, ni)
            j, v = cell_and_weight(y, nj)
            k, w = cell_and_weight(z, nk)
            if skip_empty:
                bi, bj, bk = i >> block_shift, j >> block_shift, k >> block_shift
                if not block_visible[bi, bj, bk]:
                    # Every sample of this block classifies to alpha = 0: jump to the first
                    # sample at (or just before) the block's far side.
                    t_exit = block_exit(ox, oy, oz, inv_x, inv_y, inv_z, bi, bj, bk, block, ni, nj, nk)
                    s = max(s + 1, first_sample_after(t_exit, t_near, step))
                    continue
            # 1. interpolation
            if (i, j, k) != cell:
                cell = (i, j, k)
                corners = cell_corners(data, i, j, k)
            value = blend_corners(corners, u, v, w)
            evaluated += 1
            # 3. classification
            index, frac = table_position(value, table_lo, table_scale, n_table)
            alpha = rgba_table[index, 3] * (1.0 - frac) + rgba_table[index + 1, 3] * frac
            if alpha <= 0.0:
                s += 1
                continue
            cr = rgba_table[index, 0] * (1.0 - frac) + rgba_table[index + 1, 0] * frac
            cg = rgba_table[index, 1] * (1.0 - frac) + rgba_table[index + 1, 1] * frac
            cb = rgba_table[index, 2] * (1.0 - frac) + rgba_table[index + 1, 2] * frac
            if need_gradient:
                # 2. gradient, interpolated like the value
                if (i, j, k) != gradient_cell:
                    gradient_cell = (i, j, k)
                    corners_x = cell_corners(grad_x, i, j, k)
                    corners_y = cell_corners(grad_y, i, j, k)
                    corners_z = cell_corners(grad_z, i, j, k)
                gx = blend_corners(corners_x, u, v, w)
                gy = blend_corners(corners_y, u, v, w)
                gz = blend_corners(corners_z, u, v, w)
                if use_gradient_opacity:
                    magnitude = math.sqrt(gx * gx + gy * gy + gz * gz)
                    gi, gf = table_position(magnitude, gradient_lo, gradient_scale, n_gradient)
                    alpha *= gradient_table[gi] * (1.0 - gf) + gradient_table[gi + 1] * gf
                # 4. shading
                if mode == MODE_SHADED:
                    cr, cg, cb = shade_blinn_phong(
                        cr, cg, cb, gx, gy, gz, lx, ly, lz, vx, vy, vz, ambient, diffuse, specular, shininess
                    )
            if s == n_full:
                # The last slab is thinner than a step: correct its opacity for its thickness.
                alpha = 1.0 - (1.0 - alpha) ** (rest / step)
            # 5. compositing, front to back: what is still visible through the slabs in front
            # (the transparency) sees this slab's light alpha * colour.
            weight = transparency * alpha
            acc_r += weight * cr
            acc_g += weight * cg
            acc_b += weight * cb
            transparency *= 1.0 - alpha
            if 1.0 - transparency >= early_stop:
                break  # early ray termination: what lies behind can change little
            s += 1
        out[r, 0] = acc_r
        out[r, 1] = acc_g
        out[r, 2] = acc_b
        out[r, 3] = 1.0 - transparency
        counts[r] = evaluated


@njit(cache=True, parallel=True, fastmath=FMA)
def mip_kernel(data, view, grid, step, block_max, block_shift, skip_empty, out, counts):
    """Maximum intensity projection: ``out[r]`` is the largest sample along pixel r's ray (-inf on a miss).

    Same ``view`` and ``grid`` as :func:`composite_kernel`. A block whose largest sample is no
    larger than the maximum found so far cannot change the answer and is jumped over.
    """
    width, height, perspective, position, forward, right, up, scale = view
    lower, upper, origin, spacing = grid
    block = 1 << block_shift
    ni, nj, nk = data.shape
    for r in prange(width * height):
        out[r] = -math.inf
        counts[r] = 0
        (ox, oy, oz), (dx, dy, dz), _, t_near, t_far = index_ray(
            r, width, height, perspective, position, forward, right, up, scale, lower, upper, origin, spacing
        )
        if t_far < t_near:
            continue
        inv_x, inv_y, inv_z = inverse(dx), inverse(dy), inverse(dz)
        n_full, rest, n_steps = slabs(t_near, t_far, step)
        best = -math.inf
        evaluated = 0
        s = 0
        while s < n_steps:
            t = sample_t(s, t_near, step, n_full, rest)
            x = min(max(ox + t * dx, 0.0), ni - 1.0)
            y = min(max(oy + t * dy, 0.0), nj - 1.0)
            z = min(max(oz + t * dz, 0.0), nk - 1.0)
            i, u = cell_and_weight(x, ni)
            j, v = cell_and_weight(y, nj)
            k, w = cell_and_weight(z, nk)
            if skip_empty:
                bi, bj, bk = i >> block_shift, j >> block_shift, k >> block_shift
                if block_max[bi, bj, bk] <= best:
                    t_exit = block_exit(ox, oy, oz, inv_x, inv_y, inv_z, bi, bj, bk, block, ni, nj, nk)
                    s = max(s + 1, first_sample_after(t_exit, t_near, step))
                    continue
            value = trilinear_at(data, i, j, k, u, v, w)
            evaluated += 1
            best = max(best, value)
            s += 1
        out[r] = best
        counts[r] = evaluated
