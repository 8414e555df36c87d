"""Direct volume rendering by ray casting: :func:`render`.

For every pixel a ray leaves the camera (:mod:`~volvis_edu.rendering.camera`) and is clipped to
the volume's box; its path through the box is cut into slabs ``step`` voxels thick (the last one
thinner, its opacity corrected for that), each sampled at its middle. At each sample the field is interpolated
trilinearly, classified by the transfer function (:mod:`~volvis_edu.rendering.transfer`),
optionally shaded from the gradient (:mod:`~volvis_edu.rendering.shading`) and composited front
to back (:mod:`~volvis_edu.rendering.compositing`) until the ray leaves the volume or is nearly
opaque. The hot loop is a Numba kernel (``engine="numba"``); ``engine="numpy"`` runs the readable
vectorised peer in :mod:`~volvis_edu.rendering.numpy_raycast` on the same prepared inputs.
"""

from __future__ import annotations

import numba
import numpy as np

from .._validate import (
    as_camera,
    as_choice,
    as_finite_scalar,
    as_flag,
    as_positive,
    as_positive_int,
    as_unit_vector,
    as_vector,
    check_memory,
    vector_length,
)
from ..fields import Volume, as_volume, gradient
from . import _raycast_kernels as _k
from . import numpy_raycast
from .camera import Camera, image_size
from .compositing import correct_opacity, unpremultiply
from .shading import Lighting
from .transfer import TransferFunction

__all__ = [
    "MAX_SAMPLES_PER_RAY",
    "RenderVolume",
    "classify_maxima",
    "homogeneous_blocks",
    "prepare",
    "ray_samples",
    "refine",
    "render",
]

#: The work budget of one ray: ``step`` so small that a ray would take more samples than this is
#: refused (``step=1e-7`` took 26 s for 12 x 10 pixels). 2**20 samples cross a 1024^3 volume's
#: diagonal 590 times.
MAX_SAMPLES_PER_RAY = 1 << 20
# What one ray costs in the image buffers (RGBA float64 + a count + a jitter offset), bytes.
_BYTES_PER_RAY = 4 * 8 + 8 + 8 + 8

MODES = ("composite", "shaded", "mip")
COUNTS = ("samples", "rays")
#: Adaptive refinement starts from one ray every this many pixels (per axis).
ADAPTIVE_START = 2
ENGINES = ("numba", "numpy")


class RenderVolume:
    """A volume made ready for repeated rendering: float32 samples; gradient, block ranges and the
    last transfer function's empty-space map cached.

    :func:`render` accepts one in place of a :class:`~volvis_edu.Volume` (VTK keeps the same
    things between frames). Build it with :func:`prepare`. The samples are copied, so changing
    the original array afterwards does not change the cached gradient.
    """

    def __init__(self, volume) -> None:
        vol = as_volume(volume, "volume", ndim=3)
        big = float(np.abs(vol.data).max()) if vol.data.dtype.kind == "f" else 0.0
        if big > float(np.finfo(np.float32).max):
            # The renderer samples in float32 (as VTK does): such values would become inf.
            raise ValueError(
                f"volume has values up to {big:g}, beyond float32's {np.finfo(np.float32).max:.3g} that the "
                "renderer samples in; rescale the data (and the transfer function) first"
            )
        self.data = np.ascontiguousarray(vol.data, dtype=np.float32)
        self.origin = vol.origin.copy()
        self.spacing = vol.spacing.copy()
        self.shape = self.data.shape
        self._gradient: np.ndarray | None = None
        self._blocks: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._skipping: tuple[tuple, tuple] | None = None

    @property
    def bounds(self) -> np.ndarray:
        """(3, 2) array of the box's (low, high) world coordinates per axis."""
        upper = self.origin + (np.asarray(self.shape) - 1) * self.spacing
        return np.stack([self.origin, upper], axis=1)

    @property
    def voxel(self) -> float:
        """The length of one "voxel" for ``step`` and ``unit_distance``: the smallest spacing."""
        return float(self.spacing.min())

    def gradient(self) -> np.ndarray:
        """Central-difference gradient (float32, shape + (3,)), computed on first use."""
        if self._gradient is None:
            g = gradient(Volume(self.data, self.origin, self.spacing))
            if not np.isfinite(g).all():
                # float32 (as VTK) holds |grad f| up to 3.4e38: tiny spacings with big steps exceed it
                raise ValueError(
                    "volume: its gradient overflows float32 (values change by more than 3.4e38 per world unit, "
                    f"spacing {tuple(self.spacing.tolist())}); render it with a larger spacing or smaller values"
                )
            self._gradient = g
        return self._gradient

    def block_ranges(self, block: int) -> tuple[np.ndarray, np.ndarray]:
        """Per block of ``block`` cells: the smallest and largest sample (see the kernel)."""
        if block not in self._blocks:
            counts = tuple(-(-(n - 1) // block) for n in self.shape)  # cells per axis / block, rounded up
            low = np.empty(counts, dtype=np.float32)
            high = np.empty(counts, dtype=np.float32)
            _k.block_minmax_kernel(self.data, block, low, high)
            self._blocks[block] = (low, high)
        return self._blocks[block]

    def skipping(self, block: int, tf: TransferFunction, alpha_table) -> tuple:
        """What the composite kernel needs to skip empty space for this transfer function.

        ``(leap, visible_lower, visible_upper)``: per block the chessboard distance to the
        nearest block that may hold a non-transparent sample (0 for those), and the index-space
        box around them. Kept for the last transfer function and block size used, as VTK keeps
        its space-leaping flags until the transfer function changes.
        """
        key = (block, tf.range, np.asarray(alpha_table, dtype=np.float64).tobytes())
        if self._skipping is None or self._skipping[0] != key:
            visible = visible_blocks(*self.block_ranges(block), tf, alpha_table)
            leap = np.empty(visible.shape, dtype=np.uint8)
            _k.leap_distance_kernel(visible, leap)
            self._skipping = (key, (leap, *_visible_box(visible, block, self.shape)))
        return self._skipping[1]


def prepare(volume) -> RenderVolume:
    """Prepare ``volume`` for rendering many frames (gradient and block ranges are kept).

    Examples
    --------
    >>> import numpy as np
    >>> rv = prepare(np.arange(27.0).reshape(3, 3, 3))
    >>> rv.data.dtype, rv.gradient().shape
    (dtype('float32'), (3, 3, 3, 3))
    """
    return volume if isinstance(volume, RenderVolume) else RenderVolume(volume)


def visible_blocks(block_min, block_max, tf: TransferFunction, alpha_table) -> np.ndarray:
    """Which blocks may hold a sample of non-zero opacity.

    A block's samples lie in [min, max]; so do its trilinear values, whose classification reads
    the table entries between those of min and max. The test widens that span by one entry on
    each side so that rounding in the kernel can never reach an entry it did not check.
    """
    first, last = _table_span(block_min, block_max, tf, len(alpha_table))
    # Non-zero entries counted with a prefix sum: any in [first, last] <=> the counts differ.
    nonzero = np.concatenate([[0], np.cumsum(alpha_table > 0)])
    return nonzero[last + 1] - nonzero[first] > 0


def _table_span(block_min, block_max, tf: TransferFunction, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first and last entries of an ``n``-entry table that a block's values can read, widened
    by one entry on each side so that the kernel's rounding cannot reach an entry not counted."""
    lo, hi = tf.range
    scale = (n - 1) / (hi - lo)
    # Clipped while still floating point: a value far outside the range (a fill value of 9.97e36,
    # say) cast to int64 first wraps around and would make its block look empty.
    first = np.clip(np.floor((block_min.astype(np.float64) - lo) * scale) - 1, 0, n - 1).astype(np.int64)
    last = np.clip(np.ceil((block_max.astype(np.float64) - lo) * scale) + 1, 0, n - 1).astype(np.int64)
    return first, last


def homogeneous_blocks(
    block_min, block_max, tf: TransferFunction, rgba_table, tolerance: float
) -> np.ndarray:
    """Which blocks classify (almost) uniformly: where the adaptive step size takes long steps.

    A block's values lie in [min, max]; over the table entries between them the opacity and
    the premultiplied colour (``rgba_table`` (n, 4): colour, then the opacity per step) may
    change by at most ``tolerance`` in total (the total variation, which bounds any difference
    between two of its samples). Transparent blocks are homogeneous.

    Examples
    --------
    >>> import numpy as np
    >>> tf = TransferFunction([(0, 0.0), (10, 0.0), (20, 0.5)])
    >>> table = np.column_stack([np.ones((len(tf.table()), 3)), tf.table()[:, 3]])
    >>> homogeneous_blocks(np.array([0.0, 5.0]), np.array([8.0, 15.0]), tf, table, 0.01).tolist()
    [True, False]
    """
    first, last = _table_span(block_min, block_max, tf, len(rgba_table))
    rgba = np.asarray(rgba_table, dtype=np.float64)
    premultiplied = np.column_stack([rgba[:, :3] * rgba[:, 3:], rgba[:, 3]])
    # total variation from entry 0, per channel: the variation over [first, last] is a difference
    variation = np.vstack([np.zeros((1, 4)), np.cumsum(np.abs(np.diff(premultiplied, axis=0)), axis=0)])
    return (variation[last] - variation[first]).max(axis=-1) <= tolerance


def refine(cast, size, start: int, tolerance: float, rng=None):
    """Adaptive refinement in image space (Levoy 1990): rays where the image changes, interpolation elsewhere.

    Rays are cast on a lattice ``start`` rays apart (a power of two). Each square of the
    lattice whose four corner rays differ by more than ``tolerance`` (in any RGBA channel) is
    split into four, casting the rays at its edge midpoints and centre, until neighbouring rays
    are adjacent; the rays inside a square that was not split are interpolated bilinearly
    from its corners (coarse squares first, so a finer square's values win on a shared edge).

    Parameters
    ----------
    cast : callable
        ``cast(pixels, offsets) -> (rgba (n, 4), samples (n,))`` for ``pixels`` (n, 2) int64
        (col, row) of the ray grid; ``offsets`` (n,) or None (see ``render``'s jitter).
    size : (width, height)
        The ray grid. The lattice reaches a little past its right and bottom edges.
    start : int
        Lattice spacing in rays, a power of two.
    tolerance : float
        Largest difference between corner rays that is interpolated across.
    rng : numpy.random.Generator, optional
        Draws each ray's jitter offset (None: no jitter).

    Returns
    -------
    rgba : ndarray (height, width, 4)
    samples : ndarray of int64 (height, width)
        Samples interpolated by each ray (0 where the ray was interpolated, not cast).
    cast : ndarray of bool (height, width)
        Which rays were cast.

    Examples
    --------
    An image that is 1 right of column 4.5 and 0 left of it: only the rays along the edge are cast.

    >>> import numpy as np
    >>> def cast(pixels, offsets):
    ...     rgba = np.zeros((len(pixels), 4))
    ...     rgba[:, 3] = pixels[:, 0] > 4
    ...     return rgba, np.ones(len(pixels), dtype=np.int64)
    >>> rgba, samples, was_cast = refine(cast, (16, 9), 4, tolerance=0.1)
    >>> bool((rgba[..., 3] == (np.arange(16) > 4)).all()), int(was_cast.sum()), 16 * 9
    (True, 38, 144)
    """
    width, height = size
    padded_w = -(-(width - 1) // start) * start + 1
    padded_h = -(-(height - 1) // start) * start + 1
    values = np.zeros((padded_h, padded_w, 4))
    samples = np.zeros((padded_h, padded_w), dtype=np.int64)
    done = np.zeros((padded_h, padded_w), dtype=bool)
    offsets = None if rng is None else rng.random((padded_h, padded_w))

    wanted = np.zeros(padded_h * padded_w, dtype=bool)

    def cast_at(rows, cols):
        # Marked on the grid and read back in row-major order: duplicates vanish, and neighbouring
        # rays, which read the same cells, are cast one after the other.
        wanted[:] = False
        wanted[rows * padded_w + cols] = True
        np.logical_and(wanted, ~done.ravel(), out=wanted)
        index = np.flatnonzero(wanted)
        rows, cols = np.divmod(index, padded_w)
        if len(index):
            rgba, n = cast(np.column_stack([cols, rows]).astype(np.int64),
                           None if offsets is None else offsets.flat[index].copy())  # fmt: skip
            values[rows, cols], samples[rows, cols], done[rows, cols] = rgba, n, True

    g = start
    r0, c0 = (a.ravel() for a in np.meshgrid(np.arange(0, padded_h - 1, g), np.arange(0, padded_w - 1, g),
                                               indexing="ij"))  # fmt: skip
    if padded_h == 1 or padded_w == 1:  # a one-ray-wide image: no squares, every ray cast
        r0, c0 = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        rows, cols = np.indices((padded_h, padded_w)).reshape(2, -1)
        cast_at(rows, cols)
    lattice = np.arange(0, max(padded_h, padded_w), g)
    cast_at(
        *[
            a.ravel()
            for a in np.meshgrid(lattice[lattice < padded_h], lattice[lattice < padded_w], indexing="ij")
        ]
    )
    smooth = []
    while g > 1 and len(r0):
        corners = np.stack([values[r0, c0], values[r0, c0 + g], values[r0 + g, c0], values[r0 + g, c0 + g]])
        split = (corners.max(axis=0) - corners.min(axis=0)).max(axis=-1) > tolerance
        smooth.append((r0[~split], c0[~split], g))
        r0, c0, h = r0[split], c0[split], g // 2
        cast_at(
            np.concatenate([r0, r0 + h, r0 + h, r0 + h, r0 + g]),
            np.concatenate([c0 + h, c0, c0 + h, c0 + g, c0 + h]),
        )
        r0 = np.concatenate([r0, r0, r0 + h, r0 + h])
        c0 = np.concatenate([c0, c0 + h, c0, c0 + h])
        g = h
    for r, c, g in smooth:
        f = np.arange(g + 1) / g
        rows = r[:, None, None] + np.arange(g + 1)[None, :, None]
        cols = c[:, None, None] + np.arange(g + 1)[None, None, :]
        fy, fx = f[None, :, None, None], f[None, None, :, None]
        v00, v01 = values[r, c][:, None, None], values[r, c + g][:, None, None]
        v10, v11 = values[r + g, c][:, None, None], values[r + g, c + g][:, None, None]
        blend = (1 - fy) * ((1 - fx) * v00 + fx * v01) + fy * ((1 - fx) * v10 + fx * v11)
        rows, cols = np.broadcast_arrays(rows, cols)
        keep = ~done[rows, cols]
        values[rows[keep], cols[keep]] = blend[keep]
    return values[:height, :width], samples[:height, :width], done[:height, :width]


#: Pixels per side of the square tiles the kernels hand to threads. Threads take tiles as they
#: finish (not one fixed half of the image each), so a busy part of the image, or a core shared
#: with other work, does not leave the other threads idle; and the rays of a tile read
#: neighbouring cells, which stay in the cache from one ray to the next.
TILE = 16


def shading_parameters(light, view, lighting: Lighting) -> np.ndarray:
    """What the kernels shade a frame with: ``(light, halfway, ambient, diffuse, specular, shininess)``.

    ``light`` and ``view`` are unit vectors toward the light and the eye; the halfway vector is
    their normalised sum (zero where they are opposite); the coefficients are ``lighting``'s.
    Exact for parallel rays; for a perspective camera the renderer passes the central viewing
    direction, as VTK does.
    """
    halfway = np.asarray(light, dtype=float) + view
    norm = np.linalg.norm(halfway)
    halfway = halfway / norm if norm > 0 else np.zeros(3)
    k = lighting
    coefficients = [k.ambient, k.diffuse, k.specular, k.shininess]
    return np.concatenate([light, halfway, coefficients]).astype(np.float64)


def _visible_box(visible, block: int, shape) -> tuple[np.ndarray, np.ndarray]:
    """Index-space box around all visible blocks (an empty box, lower > upper, if none is)."""
    where = np.argwhere(visible)
    if len(where) == 0:
        return np.ones(3), np.zeros(3)
    lower = where.min(axis=0) * block
    upper = np.minimum((where.max(axis=0) + 1) * block, np.asarray(shape) - 1)
    return lower.astype(np.float64), upper.astype(np.float64)


def render(
    volume,
    tf: TransferFunction,
    camera: Camera | None = None,
    *,
    mode: str = "composite",
    step: float = 0.5,
    size=(512, 512),
    unit_distance: float | None = None,
    early_stop: float = 0.99,
    skip_empty: bool = True,
    block: int = 4,
    lighting: Lighting | None = None,
    supersample: int = 1,
    adaptive: float | None = None,
    max_step: float | None = None,
    step_tolerance: float = 0.01,
    jitter: bool = False,
    seed: int = 0,
    premultiplied: bool = True,
    engine: str = "numba",
    return_counts: bool | str = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Render a volume by ray casting into an RGBA image.

    Parameters
    ----------
    volume : Volume, array_like (nx, ny, nz) or RenderVolume
        The scalar field (a plain array means origin 0, spacing 1). A :class:`RenderVolume`
        from :func:`prepare` keeps the gradient between frames.
    tf : TransferFunction
        Classification: value -> colour and opacity (and the optional gradient opacity).
    camera : Camera, optional
        Default :meth:`Camera.fit` of the volume (orthographic, from +y).
    mode : {"composite", "shaded", "mip"}, optional
        ``"composite"``: emission-absorption, unshaded. ``"shaded"``: the same with each
        sample's colour lit by Blinn-Phong, the normal being -grad f / |grad f| of the
        gradient interpolated at the sample (trilinearly, like the value; lighting the cell's
        corners and blending their lighting, as VTK's CPU ray caster does, shows the voxel
        layers as rings on curved surfaces). One light and view direction serve the whole frame (for a
        perspective camera, the central viewing direction). ``"mip"``: maximum intensity
        projection, the largest value on the ray classified by ``tf`` (opacity uncorrected).
    step : float, optional
        Distance between samples along a ray, in voxels (the smallest spacing). Default 0.5.
        Samples sit in the middle of their slab; the last slab of a ray is thinner and its
        opacity is corrected for its thickness, so a homogeneous slab gives exactly the
        Beer-Lambert transmittance for any step.
    size : int or (width, height), optional
        Image size in pixels (as pyvista's ``window_size``); an int gives a square. Default (512, 512).
    unit_distance : float, optional
        World length for which the transfer function's opacities are given; each sample's
        opacity is corrected to ``1 - (1 - alpha)^(step / unit_distance)`` (applied to the
        lookup table, as VTK does). Default one voxel.
    early_stop : float, optional
        Early ray termination: a ray stops once its opacity reaches this, in (0, 1]. 1 stops
        only on a fully opaque sample (no change to the image). Default 0.99.
    skip_empty : bool, optional
        Leap over blocks of ``block`` cells whose values all get zero opacity, as many at once
        as are empty around the ray (for MIP: blocks whose values cannot beat the maximum so
        far). The image is the same either way.
    block : int, optional
        Block size (cells per axis) for empty-space skipping, a power of two. Default 4.
    lighting : Lighting, optional
        The light's direction and the Blinn-Phong coefficients of ``mode="shaded"`` (other
        modes refuse it). Default ``Lighting()``: a headlight at the eye, ambient 0.25,
        diffuse 0.75, specular 0.3, shininess 16.
    supersample : int, optional
        Rays per pixel along each image axis (s x s rays, averaged). Default 1.
    adaptive : float, optional
        Adaptive ray splitting in image space (:func:`refine`, Levoy 1990): cast one ray every
        ``ADAPTIVE_START`` pixels, split each square of four rays whose colours or opacities
        differ by more than this tolerance, down to the ``supersample`` grid, and interpolate
        the rays of the squares not split. Same image as ``supersample`` alone where the image
        is smooth, for fewer rays (``return_counts="rays"`` says how many). Features smaller
        than the start spacing that no corner ray meets can be missed. Default None (every ray).
    max_step : float, optional
        Adaptive step size, in voxels (>= ``step``): in blocks (of ``block`` cells) whose
        classification is homogeneous (:func:`homogeneous_blocks`, within ``step_tolerance``)
        samples are up to ``max_step`` apart, each slab's opacity corrected to
        ``1 - (1 - alpha) ** (width / step)``; elsewhere ``step``. Composite and shaded modes;
        it replaces empty-space skipping (empty blocks are homogeneous). Default None.
    step_tolerance : float, optional
        How much the opacity and the premultiplied colour may vary over a block's values for
        the block to count as homogeneous. Default 0.01.
    jitter : bool, optional
        Start each ray's samples at its own random offset in [0, step) (all its samples move by
        it): neighbouring rays then no longer sample the same depths, and the wood-grain rings
        that a coarse step draws on curved surfaces (every ray meeting a surface at the same
        sample layer) become fine noise. Default False (every sample in the middle of its slab).
    seed : int, optional
        Seed of the offsets with ``jitter``: the same seed gives the same image. Default 0.
    premultiplied : bool, optional
        Return premultiplied colour (the composited colour, ready to put over black or to add
        ``(1 - alpha) * background``). False divides it by alpha. Default True.
    engine : {"numba", "numpy"}, optional
        The compiled kernel, or the vectorised NumPy peer (slow; same images).
    return_counts : bool or {"samples", "rays"}, optional
        Also return how many samples each pixel interpolated (True or "samples"), or how many
        rays were cast inside it ("rays": ``supersample ** 2`` without ``adaptive``), shape
        (height, width).

    Returns
    -------
    image : ndarray, shape (height, width, 4), float64
        RGBA; row 0 is the top of the image. Pixels whose rays miss the volume are 0.
    counts : ndarray of int64, shape (height, width)
        Only with ``return_counts``. Adaptive refinement also casts a few rays just beyond the
        right and bottom edges; they are not counted.

    Examples
    --------
    >>> import numpy as np
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 16)] * 3, indexing="ij")
    >>> ball = Volume((x**2 + y**2 + z**2 < 0.5).astype(np.float32), origin=-1, spacing=2 / 15)
    >>> tf = TransferFunction([(0, 0.0), (1, 0.5)], (1.0, 0.8, 0.2))
    >>> image = render(ball, tf, size=(8, 6))
    >>> image.shape, bool(image[3, 4, 3] > 0.9), float(image[0, 0, 3])
    ((6, 8, 4), True, 0.0)
    """
    rv = prepare(volume)
    if not isinstance(tf, TransferFunction):
        raise TypeError(f"tf must be a TransferFunction, got {type(tf).__name__}")
    camera = as_camera(camera, rv)
    mode = as_choice(mode, MODES, "mode")
    engine = as_choice(engine, ENGINES, "engine")
    width, height = image_size(size)
    step_world = as_positive(step, "step") * rv.voxel
    unit = rv.voxel if unit_distance is None else as_positive(unit_distance, "unit_distance")
    early_stop = as_finite_scalar(early_stop, "early_stop")
    if not 0 < early_stop <= 1:
        raise ValueError(f"early_stop must lie in (0, 1], got {early_stop}")
    block = as_positive_int(block, "block", minimum=2)
    if block & (block - 1):
        raise ValueError(f"block must be a power of two (2, 4, 8, ...), got {block}")
    supersample = as_positive_int(supersample, "supersample")
    jitter = as_flag(jitter, "jitter")
    seed = as_positive_int(seed, "seed", minimum=0)
    skip_empty = as_flag(skip_empty, "skip_empty")
    premultiplied = as_flag(premultiplied, "premultiplied")
    counted: str | None  # which counts to return: "samples", "rays" or none
    if isinstance(return_counts, str):
        counted = as_choice(return_counts, COUNTS, "return_counts")
    else:
        counted = "samples" if as_flag(return_counts, "return_counts") else None
    if adaptive is not None:
        adaptive = as_positive(adaptive, "adaptive", strict=False)
    if max_step is not None:
        max_step = as_positive(max_step, "max_step")
        if max_step < step:
            raise ValueError(f"max_step must be at least step ({step:g} voxels), got {max_step:g}")
        if mode == "mip":
            raise ValueError(
                "max_step (adaptive step size) applies to mode 'composite' or 'shaded', not 'mip'"
            )
    step_tolerance = as_positive(step_tolerance, "step_tolerance", strict=False)
    if lighting is None:
        lighting = Lighting()
    elif not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a volvis_edu.Lighting, got {type(lighting).__name__}")
    elif mode != "shaded":
        raise ValueError(f"lighting applies to mode 'shaded' only, got mode {mode!r}")
    check_memory(float(width) * height * supersample**2 * _BYTES_PER_RAY, "size", f"a {width} x {height} image "
                 f"with {supersample}^2 rays per pixel")  # fmt: skip
    _check_samples(rv, step_world)

    ss = supersample
    fine = (width * ss, height * ss)  # the grid of rays: s x s per pixel
    view = camera.view_parameters(fine)
    bounds = rv.bounds
    grid = (bounds[:, 0].copy(), bounds[:, 1].copy(), rv.origin, rv.spacing)
    rng = np.random.default_rng(seed)
    table = tf.table()
    color_table = np.ascontiguousarray(table[:, :3])
    lo, hi = tf.range
    table_scale = (len(table) - 1) / (hi - lo)
    shift = block.bit_length() - 1

    if mode == "mip":
        block_max = rv.block_ranges(block)[1]

        def cast(pixels, offsets):
            n = fine[0] * fine[1] if pixels is None else len(pixels)
            if engine == "numba":
                best, counts = np.empty(n, dtype=np.float64), np.zeros(n, dtype=np.int64)
                with numba.parallel_chunksize(1):
                    _k.mip_kernel(
                        rv.data, view, grid, step_world, block_max, shift, bool(skip_empty), TILE, best, counts,
                        np.zeros(0) if offsets is None else offsets, pixels,
                    )  # fmt: skip
            else:
                rays = numpy_raycast.index_rays(camera, fine, rv, pixels)
                best, counts = numpy_raycast.march_mip(rv.data, *rays[:2], *rays[3:], step_world, offsets)
            return classify_maxima(tf, best), counts
    else:
        alpha_table = correct_opacity(table[:, 3], step_world, unit)
        gradient_info = tf.gradient_table()
        if gradient_info is None:
            g_lo, g_scale, g_table = 0.0, 1.0, np.ones(2)
        else:
            g_lo, g_hi, g_table = gradient_info
            g_scale = (len(g_table) - 1) / (g_hi - g_lo)
        grad = rv.gradient() if gradient_info is not None else None
        shaded = mode == "shaded"
        shade_gradient = rv.gradient() if shaded else None
        shades, frame_light = np.zeros(10), None  # read only when shading
        if shaded:
            # One light and view direction for the frame (as VTK's CPU ray caster): toward the eye.
            forward = camera.basis()[0]
            light = -forward if lighting.direction is None else np.asarray(lighting.direction)
            frame_light = (light, -forward, lighting)
            shades = shading_parameters(*frame_light)
        rgba_table = np.column_stack([color_table, alpha_table])
        # each row: the entry, then the step to the next one (the kernel reads one row per sample)
        steps = np.vstack([np.diff(rgba_table, axis=0), np.zeros((1, 4))])
        interpolation_table = np.ascontiguousarray(np.hstack([rgba_table, steps]))
        widths = None
        if max_step is not None:
            homogeneous = homogeneous_blocks(*rv.block_ranges(block), tf, rgba_table, step_tolerance)
            widths = np.where(homogeneous, max_step * rv.voxel, step_world)
        if skip_empty and widths is None:
            skipping = (True, *rv.skipping(block, tf, alpha_table))
        else:
            skipping = (False, np.zeros((1, 1, 1), dtype=np.uint8), np.zeros(3), np.zeros(3))

        def cast(pixels, offsets):
            n = fine[0] * fine[1] if pixels is None else len(pixels)
            if engine == "numba":
                rgba, counts = np.empty((n, 4), dtype=np.float64), np.zeros(n, dtype=np.int64)
                with numba.parallel_chunksize(1):
                    _k.composite_kernel(
                        rv.data, grad, shade_gradient, view, grid, step_world,
                        (interpolation_table, lo, table_scale, g_table, g_lo, g_scale, gradient_info is not None),
                        shades, (skipping[0], skipping[1], shift, skipping[2], skipping[3]),
                        early_stop, TILE, rgba, counts, np.zeros(0) if offsets is None else offsets,
                        pixels, widths,
                    )  # fmt: skip
                return rgba, counts
            return numpy_raycast.march_composite(
                rv.data, grad, shade_gradient, *numpy_raycast.index_rays(camera, fine, rv, pixels), step_world,
                color_table=color_table, alpha_table=alpha_table, table_lo=lo, table_scale=table_scale,
                gradient_table=g_table, gradient_lo=g_lo, gradient_scale=g_scale, shading=frame_light,
                early_stop=early_stop, offsets=offsets, widths=widths, shift=shift,
            )  # fmt: skip

    if adaptive is None:
        # Drawn here, not in the kernels, so that both engines (and any thread order) get the same ones.
        rgba, counts = cast(None, rng.random(fine[0] * fine[1]) if jitter else None)
        image = rgba.reshape(fine[1], fine[0], 4)
        counts = counts.reshape(fine[1], fine[0])
        cast_mask = np.ones(counts.shape, dtype=bool)
    else:
        image, counts, cast_mask = refine(cast, fine, ADAPTIVE_START * ss, adaptive, rng if jitter else None)
    if ss > 1:
        # A box filter over each pixel's s x s rays; premultiplied colours average correctly.
        image = image.reshape(height, ss, width, ss, 4).mean(axis=(1, 3))
        counts = counts.reshape(height, ss, width, ss).sum(axis=(1, 3))
        cast_mask = cast_mask.reshape(height, ss, width, ss).sum(axis=(1, 3))
    if not premultiplied:
        image = unpremultiply(image)
    if counted is None:
        return image
    return image, (counts if counted == "samples" else cast_mask.astype(np.int64))


def classify_maxima(tf: TransferFunction, best) -> np.ndarray:
    """MIP's pixels: each ray's largest value classified by ``tf`` (opacity uncorrected), premultiplied.

    ``best`` holds the maxima, -inf for a ray that met no sample (left transparent black).
    The ray caster and the texture-slicing renderer both finish MIP with it.

    Examples
    --------
    >>> tf = TransferFunction([(0, 0.0), (10, 0.5)], (1.0, 0.5, 0.0))
    >>> classify_maxima(tf, np.array([10.0, -np.inf])).tolist()
    [[0.5, 0.25, 0.0, 0.5], [0.0, 0.0, 0.0, 0.0]]
    """
    best = np.asarray(best, dtype=np.float64)
    rgba = np.zeros((*best.shape, 4))
    hit = np.isfinite(best)
    rgba[hit] = tf.lookup(best[hit])
    rgba[..., :3] *= rgba[..., 3:]
    return rgba


def _check_samples(rv: RenderVolume, step_world: float) -> None:
    """Refuse a step that would put more than MAX_SAMPLES_PER_RAY samples on the longest ray."""
    samples = float(vector_length((np.asarray(rv.shape) - 1) * rv.spacing)) / step_world
    if samples > MAX_SAMPLES_PER_RAY:
        raise ValueError(
            f"step: {step_world / rv.voxel:g} voxels puts about {samples:.3g} samples on the volume's diagonal, "
            f"more than the budget of {MAX_SAMPLES_PER_RAY} per ray (raycast.MAX_SAMPLES_PER_RAY)"
        )


def ray_samples(volume, origin, direction, step: float = 0.5):
    """The samples of one ray through a volume, exactly as :func:`render` takes them.

    The ray ``origin + t * direction`` (``direction`` normalised) is clipped to the volume's box,
    and its path through the box is cut into slabs ``step`` voxels thick, the last one
    thinner; each slab is represented by the sample at its middle.

    Returns
    -------
    t : ndarray (m,)
        Distance of each sample from ``origin`` (world units).
    points : ndarray (m, 3)
        Their world positions.
    values : ndarray (m,)
        The trilinearly interpolated field.
    widths : ndarray (m,)
        The thickness of each sample's slab (world units): ``step`` voxels, less for the last.
        All four are empty if the ray misses.

    Pass a :class:`RenderVolume` (:func:`prepare`) when sampling many rays of one volume.

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.arange(4.0)[:, None, None] * np.ones((4, 4, 4))
    >>> t, points, values, widths = ray_samples(ramp, (-1, 1, 1), (1, 0, 0), step=1.2)
    >>> t.tolist(), values.round(2).tolist(), widths.round(2).tolist()
    ([1.6, 2.8, 3.7], [0.6, 1.8, 2.7], [1.2, 1.2, 0.6])
    """
    rv = prepare(volume)
    o = as_vector(origin, 3, "origin")
    d = as_unit_vector(direction, "direction")
    step_world = as_positive(step, "step") * rv.voxel
    _check_samples(rv, step_world)
    bounds = rv.bounds
    t_near, t_far = _k.clip_ray(*o, *d, bounds[:, 0].copy(), bounds[:, 1].copy())
    if t_far < t_near:
        return np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.zeros(0)
    n_full, rest, n = _k.slabs(t_near, t_far, step_world)
    t = np.array([_k.sample_t(s, t_near, step_world, n_full, rest) for s in range(n)])
    widths = np.where(np.arange(n) < n_full, step_world, rest)
    points = np.clip(o + t[:, None] * d, bounds[:, 0], bounds[:, 1])
    values = np.empty(n)
    _k.sample_points_kernel(rv.data, np.ascontiguousarray((points - rv.origin) / rv.spacing), values)
    return t, points, values, widths
