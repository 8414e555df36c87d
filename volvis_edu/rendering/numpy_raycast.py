"""The ray caster in vectorised NumPy: the readable peer of the Numba kernel.

Same model and same inputs as :mod:`~volvis_edu.rendering._raycast_kernels` (rays in index
coordinates, clipped, tables with corrected opacity), but instead of following one ray to the
end it advances **all rays one step at a time**: gather the eight corners of every active ray's
cell, blend, classify, shade, composite, and drop the rays that left the volume or became
opaque. It is what :func:`~volvis_edu.rendering.render` runs with ``engine="numpy"``; the
tests check that both engines give the same image, the benchmarks how much faster the kernel is.
It does not skip empty space (the kernel's skipping does not change the image).
"""

from __future__ import annotations

import numpy as np

from .shading import blinn_phong
from .transfer import interpolate_table

__all__ = ["index_rays", "march_composite", "march_mip", "trilinear_numpy"]


def index_rays(camera, size, rv, pixels=None):
    """Every pixel's ray, clipped to the box: index-space origins and directions, world
    directions, ``t_near`` and ``t_far`` (flattened, row-major), as the kernels make them.

    ``pixels`` (n, 2): only the rays of these (col, row), in that order (adaptive refinement).
    """
    from . import _raycast_kernels as _k
    from .camera import clip_rays

    if pixels is None:
        origins, directions = camera.rays(size)
        origins = origins.reshape(-1, 3)
        directions = directions.reshape(-1, 3)
    else:
        origins = np.empty((len(pixels), 3))
        directions = np.empty((len(pixels), 3))
        _k.pixel_rays_kernel(camera.view_parameters(size), pixels, origins, directions)
    bounds = rv.bounds
    t_near, t_far = clip_rays(origins, directions, bounds[:, 0], bounds[:, 1])
    return (origins - rv.origin) / rv.spacing, directions / rv.spacing, directions, t_near, t_far


def _cells(data_shape, points):
    """Cell indices and local coordinates of points given in index coordinates (inside the grid)."""
    limit = np.asarray(data_shape) - 1.0
    points = np.clip(points, 0.0, limit)
    cell = np.minimum(points.astype(np.intp), np.asarray(data_shape) - 2)
    return cell, points - cell


def trilinear_numpy(data, cell, weights):
    """Trilinear values at many points at once: the 8 corners gathered by fancy indexing.

    The blend runs in the precision of ``weights`` (and ``data``): the composite renderer passes
    float32 weights to blend float32 samples in float32, as its kernel does; MIP uses float64.
    """
    i, j, k = cell[:, 0], cell[:, 1], cell[:, 2]
    u, v, w = weights[:, 0], weights[:, 1], weights[:, 2]
    c00 = data[i, j, k] * (1.0 - u) + data[i + 1, j, k] * u
    c10 = data[i, j + 1, k] * (1.0 - u) + data[i + 1, j + 1, k] * u
    c01 = data[i, j, k + 1] * (1.0 - u) + data[i + 1, j, k + 1] * u
    c11 = data[i, j + 1, k + 1] * (1.0 - u) + data[i + 1, j + 1, k + 1] * u
    c0 = c00 * (1.0 - v) + c10 * v
    c1 = c01 * (1.0 - v) + c11 * v
    return c0 * (1.0 - w) + c1 * w


def _slabs(t_near, t_far, step):
    """Per ray: full slabs, the thickness of the last thinner one, and the number of samples."""
    length = np.maximum(t_far - t_near, 0.0)
    n_full = np.floor(length / step).astype(np.int64)
    rest = length - n_full * step
    partial = rest > 1e-9 * step
    rest = np.where(partial, rest, 0.0)
    return n_full, rest, n_full + partial


def _sample_t(s, t_near, step, n_full, rest, offset=0.5):
    """Sample s of each ray: ``offset`` (per ray, or 0.5: the middle) into its slab (the last may be thinner)."""
    return np.where(s < n_full, t_near + (s + offset) * step, t_near + n_full * step + offset * rest)


def _sample_cells(data_shape, s, active, origins, directions, t_near, step, n_full, rest, offsets):
    """Cells and local coordinates of sample ``s`` of the rays ``active`` (``offsets``: see ``_sample_t``)."""
    offset = 0.5 if offsets is None else offsets[active]
    t = _sample_t(s, t_near[active], step, n_full[active], rest[active], offset)
    return _cells(data_shape, origins[active] + t[:, None] * directions[active])


def march_composite(
    data,
    grad,
    shade_gradient,
    origins,
    directions,
    world_directions,
    t_near,
    t_far,
    step,
    *,
    color_table,
    alpha_table,
    table_lo,
    table_scale,
    gradient_table,
    gradient_lo,
    gradient_scale,
    shading,
    early_stop,
    offsets=None,
    widths=None,
    shift=2,
):
    """Front-to-back compositing of every ray, all rays advancing together.

    ``grad`` (for gradient opacity) and ``shade_gradient`` (the gradient, for shading) may be None.
    Shading lights each sample by Blinn-Phong of the interpolated gradient, as the kernel does;
    ``shading = (light, view, lighting)``: unit vectors toward the light and the eye, and a
    ``Lighting``. Returns ``(rgba, counts)``: premultiplied (n, 4) colours and opacities, and the
    number of samples each ray interpolated.
    ``offsets`` (n,) places each ray's samples in their slabs (``_sample_t``); None: the middle.
    ``widths`` (per block of ``2 ** shift`` cells, world units): the adaptive step size of the
    kernel's ``composite_ray_adaptive``.
    """
    tables = (color_table, alpha_table, table_lo, table_scale, gradient_table, gradient_lo, gradient_scale,
              shading)  # fmt: skip
    if widths is not None:
        return _march_adaptive(
            data, grad, shade_gradient, origins, directions, t_near, t_far, step, tables, early_stop, offsets, widths,
            shift,
        )  # fmt: skip
    n_rays = len(origins)
    rgba = np.zeros((n_rays, 4))
    transparency = np.ones(n_rays)
    counts = np.zeros(n_rays, dtype=np.int64)
    n_full, rest, n_steps = _slabs(t_near, t_far, step)
    active = np.flatnonzero(n_steps > 0)
    s = 0
    while active.size:
        cell, weights = _sample_cells(data.shape, s, active, origins, directions, t_near, step, n_full, rest,
                                      offsets)  # fmt: skip
        weights = weights.astype(np.float32)  # the kernel blends the float32 samples in float32
        counts[active] += 1
        alpha, color = _classify(data, grad, shade_gradient, cell, weights, tables)
        # The last slab of a ray may be thinner than a step: its opacity is corrected for that.
        last = s == n_full[active]
        alpha = np.where(last, 1.0 - (1.0 - alpha) ** (rest[active] / step), alpha)
        # Front to back: this slab's light, dimmed by everything in front of it.
        weight = transparency[active] * alpha
        rgba[active, :3] += weight[:, None] * color
        transparency[active] *= 1.0 - alpha
        finished = (transparency[active] <= 1.0 - early_stop) | (s + 1 >= n_steps[active])
        active = active[~finished]
        s += 1
    rgba[:, 3] = 1.0 - transparency
    return rgba, counts


def _classify(data, grad, shade_gradient, cell, weights, tables):
    """Opacity and colour of samples at ``cell`` + ``weights`` (the kernel's steps 1-4)."""
    color_table, alpha_table, table_lo, table_scale = tables[:4]
    gradient_table, gradient_lo, gradient_scale, shading = tables[4:]
    value = trilinear_numpy(data, cell, weights).astype(np.float64)
    alpha = interpolate_table(alpha_table, value, table_lo, table_scale)
    color = interpolate_table(color_table, value, table_lo, table_scale)
    if grad is not None:
        g = np.stack([trilinear_numpy(grad[..., c], cell, weights) for c in range(3)], axis=-1)
        factor = interpolate_table(
            gradient_table, np.linalg.norm(g.astype(np.float64), axis=1), gradient_lo, gradient_scale
        )
        alpha = alpha * factor
    if shade_gradient is not None:
        g = np.stack([trilinear_numpy(shade_gradient[..., c], cell, weights) for c in range(3)], axis=-1)
        light, view, k = shading  # directions toward the light and the eye, and a Lighting
        color = blinn_phong(color, g.astype(np.float64), light, view, ambient=k.ambient, diffuse=k.diffuse,
                            specular=k.specular, shininess=k.shininess)  # fmt: skip
    return alpha, color


def _march_adaptive(data, grad, shade_gradient, origins, directions, t_near, t_far, step, tables, early_stop, offsets,
                    widths, shift):  # fmt: skip
    """``march_composite`` with the adaptive step size: each ray's slab as thick as its block allows."""
    n_rays = len(origins)
    rgba = np.zeros((n_rays, 4))
    transparency = np.ones(n_rays)
    counts = np.zeros(n_rays, dtype=np.int64)
    t = t_near.copy()
    block = 1 << shift
    limit = np.asarray(data.shape) - 1
    active = np.flatnonzero(t_far - t > 1e-9 * step)
    while active.size:
        o, d, ta = origins[active], directions[active], t[active]
        # the block a slab starts in, judged half a step in (as the kernel does)
        probe = np.minimum(ta + 0.5 * step, t_far[active])
        cell, _ = _cells(data.shape, o + probe[:, None] * d)
        b = cell >> shift
        width = widths[b[:, 0], b[:, 1], b[:, 2]].astype(np.float64)
        lower = b * block
        upper = np.minimum((b + 1) * block, limit)
        with np.errstate(divide="ignore", invalid="ignore"):
            exits = np.where(d > 0, (upper - o) / d, np.where(d < 0, (lower - o) / d, np.inf))
        exit_t = exits.min(axis=1)
        width = np.where(width > step, np.maximum(step, np.minimum(width, exit_t - ta)), width)
        width = np.minimum(width, t_far[active] - ta)
        offset = 0.5 if offsets is None else offsets[active]
        ts = ta + offset * width
        cell, weights = _cells(data.shape, o + ts[:, None] * d)
        alpha, color = _classify(data, grad, shade_gradient, cell, weights.astype(np.float32), tables)
        counts[active] += 1
        alpha = np.where(width != step, 1.0 - (1.0 - alpha) ** (width / step), alpha)
        weight = transparency[active] * alpha
        rgba[active, :3] += weight[:, None] * color
        transparency[active] *= 1.0 - alpha
        t[active] = ta + width
        finished = (transparency[active] <= 1.0 - early_stop) | (t_far[active] - t[active] <= 1e-9 * step)
        active = active[~finished]
    rgba[:, 3] = 1.0 - transparency
    return rgba, counts


def march_mip(data, origins, directions, t_near, t_far, step, offsets=None):
    """Maximum intensity projection of every ray: ``(maximum, counts)``, -inf where a ray misses.

    ``offsets`` as in :func:`march_composite`.
    """
    n_rays = len(origins)
    best = np.full(n_rays, -np.inf)
    counts = np.zeros(n_rays, dtype=np.int64)
    n_full, rest, n_steps = _slabs(t_near, t_far, step)
    active = np.flatnonzero(n_steps > 0)
    s = 0
    while active.size:
        cell, weights = _sample_cells(data.shape, s, active, origins, directions, t_near, step, n_full, rest,
                                      offsets)  # fmt: skip
        best[active] = np.maximum(best[active], trilinear_numpy(data, cell, weights))
        counts[active] += 1
        active = active[s + 1 < n_steps[active]]
        s += 1
    return best, counts
