"""Object-order volume rendering: 2D-texture slicing (:func:`render_slices`) and splatting (:func:`splat`).

A ray caster (:func:`volvis_edu.render`) is *image order*: for every pixel, walk along its ray
through the volume. The methods here are *object order*: for every piece of the volume — a slice,
a voxel — find the pixels it covers and add its contribution there. They take the same inputs as
the ray caster (a volume, a :class:`~volvis_edu.TransferFunction`, a :class:`~volvis_edu.Camera`)
and return the same premultiplied (h, w, 4) RGBA image, so the three can be compared directly.

* **2D-texture slicing** (Cabral, Cam & Foran 1994; the classic use of graphics hardware): the
  volume is a stack of axis-aligned slices, the stack whose axis is most nearly parallel to the
  viewing direction (:func:`slice_axis`). Each slice is classified by the transfer function
  (a coloured, translucent texture), drawn as a rectangle with bilinear texture filtering and
  blended into the image back to front. The distance between slices along a ray is
  ``spacing / |cos angle|``, so their opacity is corrected for it (:func:`slice_opacity`).
  When the view turns past 45 degrees the stack changes axis and the image jumps ("popping").
* **Splatting** (Westover 1990): every non-transparent voxel is projected into the image and
  throws its *footprint* there — the integral of its reconstruction kernel (a Gaussian) along
  the viewing rays, read from a precomputed table (:func:`footprint_table`). Footprints are
  added within a *sheet* (a slice of voxels most perpendicular to the view) and the sheets are
  composited front to back.

Classification (value -> colour and opacity at every voxel) is done before interpolation by
default: the slices' texels and the splatted voxels carry colours, not values
("pre-classification"), where the ray caster interpolates the value and classifies each sample.
:func:`classify` does it once so that many views can be rendered from the result.
``render_slices(..., classification="post")`` filters the values and classifies every sample
instead, as the ray caster does.

Both renderers need an orthographic camera (a perspective one is refused, naming ``camera``).
"""

from __future__ import annotations

import numba
import numpy as np

from .._validate import (
    as_camera,
    as_choice,
    as_flag,
    as_positive,
    as_positive_int,
    as_unit_vector,
    as_vector,
    check_memory,
)
from ..fields import Volume, as_volume, gradient
from . import _object_order_kernels as _k
from .camera import Camera, image_size
from .compositing import correct_opacity, unpremultiply
from .raycast import RenderVolume, classify_maxima
from .transfer import TransferFunction

__all__ = [
    "ClassifiedVolume",
    "classify",
    "composite_slices",
    "footprint_table",
    "render_slices",
    "slice_axis",
    "slice_opacity",
    "splat",
]

MODES = ("composite", "mip")
COMPOSITING = ("back_to_front", "front_to_back")
CLASSIFICATIONS = ("pre", "post")
SPLAT_ORDERS = ("sheets", "voxels", "unsorted")
#: Image rows a thread takes at a time: threads take the next rows as they finish, so busy rows
#: (or a core shared with other work) do not leave the other threads idle.
ROWS_PER_CHUNK = 4
#: The footprint table covers the Gaussian out to this many standard deviations.
TABLE_RADIUS = 3.0
# What one pixel costs in the image buffers (RGBA, opacity and emission buffers, samples), bytes.
_BYTES_PER_PIXEL = 12 * 8


# -- the pieces: which stack, how opaque a slice is, the footprint, compositing a stack ----------


def slice_axis(direction) -> int:
    """The axis of the slice stack to draw for a viewing direction: the one most parallel to it.

    The slices of that stack are the most nearly perpendicular to the rays, so the rays cross
    them at the smallest angle and the slices never show edge-on. Ties (exactly 45 degrees)
    go to the lower axis.

    Parameters
    ----------
    direction : sequence of 3 floats
        The viewing direction (any length > 0; only the absolute components count).

    Returns
    -------
    int
        0, 1 or 2: ``argmax |direction|``.

    Examples
    --------
    >>> slice_axis((0.2, -0.9, 0.3)), slice_axis((1, 0, -1))
    (1, 0)
    """
    return int(np.argmax(np.abs(as_unit_vector(direction, "direction"))))


def _slice_distance(direction, axis: int, spacing) -> float:
    """World distance between neighbouring slices of stack ``axis`` along a ray: h_a / |cos|."""
    d = as_unit_vector(direction, "direction")
    if d[axis] == 0:
        raise ValueError(f"axis: the slices along axis {axis} are parallel to the viewing direction")
    return float(np.asarray(spacing, dtype=np.float64)[axis] / abs(d[axis]))


def slice_opacity(alpha, direction, axis: int, spacing, unit_distance: float = 1.0):
    """Opacity of one slice of stack ``axis`` for a ray along ``direction``.

    The slices are ``spacing[axis]`` apart along their normal, so a ray at angle theta to the
    normal travels ``spacing[axis] / |cos theta|`` between two of them. ``alpha`` is the
    opacity of ``unit_distance`` of material (the transfer function's), hence

    .. math:: \\alpha' = 1 - (1 - \\alpha)^{h_a / (|\\cos\\theta|\\, \\Delta s_0)},
              \\qquad |\\cos\\theta| = |d_a| / |d|.

    Parameters
    ----------
    alpha : float or array_like
        Opacity per ``unit_distance``, in [0, 1].
    direction : sequence of 3 floats
        The viewing direction (any length > 0).
    axis : int
        The stack's axis (0, 1 or 2).
    spacing : float or sequence of 3 floats
        The grid spacing (world units).
    unit_distance : float, optional
        The thickness ``alpha`` refers to. Default 1.

    Returns
    -------
    float or ndarray
        The corrected opacity, same shape as ``alpha``.

    Examples
    --------
    Looking at 60 degrees to the slices' normal, a ray crosses two voxels' worth between slices:

    >>> round(slice_opacity(0.5, (0, 3**0.5 / 2, 0.5), 2, 1.0), 4)
    0.75
    """
    axis = _axis(axis)
    spacing = as_vector(spacing, 3, "spacing")
    if (spacing <= 0).any():
        raise ValueError(f"spacing must be > 0 along every axis, got {tuple(spacing.tolist())}")
    return correct_opacity(alpha, _slice_distance(direction, axis, spacing), unit_distance)


def footprint_table(size: int = 65, radius: float = TABLE_RADIUS) -> np.ndarray:
    """Westover's footprint table for a Gaussian kernel, in units of the kernel's width.

    Integrating a 3D Gaussian ``exp(-|x|^2 / 2)`` along any line gives a 2D Gaussian of the
    same width: the footprint. The kernel is cut off at ``radius``; so that it falls to zero
    there without a step (a step would print a faint ring pattern on a homogeneous region), the
    value at the cut-off is subtracted. The table samples

    .. math:: T(x, y) = e^{-(x^2 + y^2)/2} - e^{-r^2/2} \\quad (x^2 + y^2 < r^2), \\qquad 0 \\text{ beyond},

    at ``size x size`` points evenly spaced over ``[-radius, radius]^2`` (``numpy.linspace``),
    scaled so that it integrates to 1: ``table.sum() * h**2 == 1`` with
    ``h = 2 radius / (size - 1)``. A renderer maps a pixel's offset from a voxel's projected
    centre into these coordinates and reads the table (bilinear interpolation between its
    entries integrates to the same 1, since the border is zero).

    Parameters
    ----------
    size : int, optional
        Entries per side, >= 3. Default 65.
    radius : float, optional
        The cut-off, in standard deviations of the Gaussian, > 0. Default 3.

    Returns
    -------
    ndarray, shape (size, size), float64
        ``table[i, j]`` is the footprint at ``(x_i, y_j)``.

    Examples
    --------
    >>> table = footprint_table(33, 3.0)
    >>> h = 6.0 / 32
    >>> round(float(table.sum() * h**2), 12), int(table.argmax()) == 16 * 33 + 16, float(table[0, 16])
    (1.0, True, 0.0)
    """
    size = as_positive_int(size, "size", minimum=3)
    check_memory(size * size * 8 * 4, "size", f"a {size} x {size} footprint table")
    radius = as_positive(radius, "radius", maximum=1e100)
    x = np.linspace(-radius, radius, size)
    r2 = x[:, None] ** 2 + x[None, :] ** 2
    table = np.where(r2 < radius**2, np.exp(-0.5 * r2) - np.exp(-0.5 * radius**2), 0.0)
    h = 2.0 * radius / (size - 1)
    total = table.sum() * h**2
    if total == 0:
        raise ValueError(f"size {size} is too small: no entry of the table lies inside the radius")
    return table / total


def composite_slices(slices) -> np.ndarray:
    """Composite a stack of classified slices back to front (the "over" operator, every pixel at once).

    Parameters
    ----------
    slices : array_like, shape (n, h, w, 4)
        ``slices[s]`` is an image of rows ``(r, g, b, alpha)``, colour not premultiplied, the
        opacity already corrected for the distance between slices; ``slices[0]`` is the slice
        nearest to the eye.

    Returns
    -------
    ndarray, shape (h, w, 4), float64
        Premultiplied colour and accumulated opacity: starting behind the last slice,
        ``C <- alpha c + (1 - alpha) C`` and ``A <- alpha + (1 - alpha) A`` for each slice.

    Examples
    --------
    A red half-transparent slice in front of an opaque blue one:

    >>> stack = np.zeros((2, 1, 1, 4))
    >>> stack[0, 0, 0] = (1, 0, 0, 0.5)
    >>> stack[1, 0, 0] = (0, 0, 1, 1.0)
    >>> composite_slices(stack)[0, 0].tolist()
    [0.5, 0.0, 0.5, 1.0]
    """
    try:
        stack = np.asarray(slices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError("slices must be an array of numbers of shape (n, h, w, 4)") from exc
    if stack.ndim != 4 or stack.shape[-1] != 4 or 0 in stack.shape:
        raise ValueError(f"slices must have shape (n, h, w, 4) with n, h, w >= 1, got {stack.shape}")
    if not np.isfinite(stack).all():
        raise ValueError("slices contains non-finite values (NaN or inf)")
    if (stack[..., 3] < 0).any() or (stack[..., 3] > 1).any():
        raise ValueError("slices: the opacities (last component) must lie in [0, 1]")
    out = np.empty(stack.shape[1:])
    _k.composite_stack_kernel(np.ascontiguousarray(stack), out)
    return out


# -- classification, once per volume and transfer function ---------------------------------------


class ClassifiedVolume(RenderVolume):
    """A volume classified by a transfer function, kept for rendering many views.

    Build it with :func:`classify`; :func:`render_slices` and :func:`splat` accept it in place of
    a volume (with the same transfer function). It holds the float32 samples and, made on first
    use and kept: every voxel's colour and opacity (:attr:`color`, :attr:`alpha`: per
    ``unit_distance``, gradient opacity applied), the gradient magnitude, and the slice stacks
    (:meth:`stack`) — per axis a copy of the volume laid out slice by slice, as 2D-texture
    renderers keep them: three stacks, three times the memory of the volume.
    """

    def __init__(self, volume, tf: TransferFunction):
        if not isinstance(tf, TransferFunction):
            raise TypeError(f"tf must be a TransferFunction, got {type(tf).__name__}")
        # The samples, box and voxel size are the ray caster's (RenderVolume): one definition.
        super().__init__(_as_volume(volume))
        self.tf = tf
        self._fields: dict[str, np.ndarray] = {"values": self.data}
        self._stacks: dict[tuple[int, str], np.ndarray] = {}

    def _field(self, name: str) -> np.ndarray:
        if name not in self._fields:
            if name == "gradient_magnitude":
                g = gradient(Volume(self.data, self.origin, self.spacing))
                self._fields[name] = np.linalg.norm(g, axis=-1).astype(np.float32)
            else:
                rgba = self.tf.lookup(self.data)
                alpha = rgba[..., 3]
                if self.tf.gradient_points is not None:
                    alpha = alpha * self.tf.gradient_factor(self._field("gradient_magnitude"))
                self._fields["color"] = np.ascontiguousarray(rgba[..., :3], dtype=np.float32)
                self._fields["alpha"] = np.ascontiguousarray(alpha, dtype=np.float32)
        return self._fields[name]

    @property
    def color(self) -> np.ndarray:
        """Every voxel's classified colour, shape + (3,), float32 (not premultiplied)."""
        return self._field("color")

    @property
    def alpha(self) -> np.ndarray:
        """Every voxel's opacity per unit distance (times the gradient opacity), float32."""
        return self._field("alpha")

    def stack(self, axis: int, name: str = "values") -> np.ndarray:
        """One field laid out slice by slice along ``axis``: shape (n_axis, ...), C-contiguous, kept.

        ``name`` is ``"values"``, ``"color"``, ``"alpha"`` or ``"gradient_magnitude"``; the
        other two axes keep their order.
        """
        axis = _axis(axis)
        name = as_choice(name, ("values", "color", "alpha", "gradient_magnitude"), "name")
        if (axis, name) not in self._stacks:
            self._stacks[axis, name] = np.ascontiguousarray(np.moveaxis(self._field(name), axis, 0))
        return self._stacks[axis, name]

    def __repr__(self) -> str:
        return f"ClassifiedVolume(shape={self.shape}, spacing={tuple(self.spacing.tolist())}, tf={self.tf!r})"


def classify(volume, tf: TransferFunction) -> ClassifiedVolume:
    """Classify every voxel once, for rendering many views with :func:`render_slices` or :func:`splat`.

    Examples
    --------
    >>> cv = classify(np.arange(27.0).reshape(3, 3, 3), TransferFunction([(0, 0.0), (26, 0.5)]))
    >>> cv.color.shape, float(cv.alpha[2, 2, 2])
    ((3, 3, 3, 3), 0.5)
    """
    return ClassifiedVolume(volume, tf)


# -- shared validation and geometry ----------------------------------------------------------


def _axis(axis) -> int:
    if isinstance(axis, bool) or not isinstance(axis, int | np.integer) or not 0 <= int(axis) <= 2:
        raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
    return int(axis)


def _as_volume(volume) -> Volume:
    if isinstance(volume, RenderVolume):
        return Volume(volume.data, volume.origin, volume.spacing)
    return as_volume(volume, "volume", ndim=3)


def _prepared(volume, tf) -> ClassifiedVolume:
    if not isinstance(tf, TransferFunction):
        raise TypeError(f"tf must be a TransferFunction, got {type(tf).__name__}")
    if isinstance(volume, ClassifiedVolume):
        if volume.tf != tf:
            raise ValueError("tf differs from the transfer function the volume was classified with")
        return volume
    return ClassifiedVolume(volume, tf)


def _image_plane(camera: Camera, width: int, height: int):
    """``(o, e_col, e_row, forward)``: where pixel (0, 0)'s ray starts and the world step from one
    pixel to the next along a row and down a column, read off the camera's own rays.

    An orthographic camera's rays all go along ``forward``; pixel (row, col)'s starts at
    ``o + col * e_col + row * e_row``.
    """
    origins, directions = camera.rays((max(width, 2), height))  # a pixel's size depends on the height
    forward = directions[0, 0] / np.linalg.norm(directions[0, 0])
    e_col = origins[0, 1] - origins[0, 0]
    # with a single row, the step down a column follows from square pixels and rows running down
    e_row = origins[1, 0] - origins[0, 0] if height >= 2 else np.cross(forward, e_col)
    o = origins[0, 0] if width >= 2 else camera.rays((1, height))[0][0, 0]
    return o, e_col, e_row, forward


def _finish(rgba: np.ndarray, premultiplied: bool) -> np.ndarray:
    return rgba if premultiplied else unpremultiply(rgba)


def _other_axes(axis: int) -> list[int]:
    return [a for a in range(3) if a != axis]


# -- 2D-texture slicing -------------------------------------------------------------------------


def render_slices(
    volume,
    tf: TransferFunction,
    camera: Camera | None = None,
    *,
    mode: str = "composite",
    size=(512, 512),
    unit_distance: float | None = None,
    compositing: str = "back_to_front",
    classification: str = "pre",
    axis: int | None = None,
    premultiplied: bool = True,
) -> np.ndarray:
    """Render a volume with 2D textures: a stack of axis-aligned slices, blended into the image.

    1. Choose the stack: the slices perpendicular to the axis most parallel to the view
       (:func:`slice_axis`).
    2. Classify every texel (:func:`classify`) and correct its opacity for the distance between
       slices along the rays, ``spacing[axis] / |cos angle|`` (:func:`slice_opacity`). The first
       and last slices stand for half a slab each (the box ends at them), so a homogeneous
       volume gives the same Beer-Lambert transmittance as the ray caster.
    3. Draw each slice as a textured rectangle: every pixel its rectangle covers fetches the
       slice's premultiplied texels with bilinear filtering and blends them into the image,
       back to front with "over" (or front to back with "under").

    Parameters
    ----------
    volume : Volume, array_like (nx, ny, nz), RenderVolume or ClassifiedVolume
        The scalar field. A :class:`ClassifiedVolume` (:func:`classify`) keeps the
        classification and the slice stacks between frames.
    tf : TransferFunction
        Classification. Opacities are per ``unit_distance``; a gradient opacity is applied at
        the voxels.
    camera : Camera, optional
        An orthographic camera. Default :meth:`Camera.fit` of the volume.
    mode : {"composite", "mip"}, optional
        ``"composite"``: emission-absorption. ``"mip"``: per pixel the largest filtered value
        over all slices, classified by ``tf`` (opacity uncorrected), as :func:`volvis_edu.render`.
    size : int or (width, height), optional
        Image size in pixels. Default (512, 512).
    unit_distance : float, optional
        World length for which the transfer function's opacities are given. Default one voxel
        (the smallest spacing), as for the ray caster.
    compositing : {"back_to_front", "front_to_back"}, optional
        Slice order; both give the same image (up to rounding). Default back to front.
    classification : {"pre", "post"}, optional
        ``"pre"`` (default): the texels are classified, then filtered — the 2D-texture method
        as Cabral et al. had it. ``"post"``: the values are filtered and every sample is
        classified, as the ray caster does (graphics hardware later did this with dependent
        texture reads); sharp transfer functions then keep their sharp boundaries, and false
        ones (values interpolated across two tissues) appear as they do in the ray caster.
    axis : int, optional
        Draw this stack (0, 1 or 2) instead of the one :func:`slice_axis` picks.
    premultiplied : bool, optional
        Return premultiplied colour (default), as :func:`volvis_edu.render` does.

    Returns
    -------
    ndarray, shape (height, width, 4), float64
        RGBA, row 0 at the top; 0 where no slice is drawn.

    Examples
    --------
    A ball drawn by its texture slices is the ray caster's ball (:func:`volvis_edu.render`) up to
    the slices' bilinear filtering:

    >>> import numpy as np
    >>> from volvis_edu import render
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 16)] * 3, indexing="ij")
    >>> ball = Volume((x**2 + y**2 + z**2 < 0.5).astype(np.float32), origin=-1, spacing=2 / 15)
    >>> tf = TransferFunction([(0, 0.0), (1, 0.5)], (1.0, 0.8, 0.2))
    >>> slices, rays = render_slices(ball, tf, size=(8, 6)), render(ball, tf, size=(8, 6))
    >>> slices.shape, bool(slices[3, 4, 3] > 0.9), bool(np.abs(slices - rays).max() < 0.1)
    ((6, 8, 4), True, True)
    """
    mode = as_choice(mode, MODES, "mode")
    compositing = as_choice(compositing, COMPOSITING, "compositing")
    classification = as_choice(classification, CLASSIFICATIONS, "classification")
    premultiplied = as_flag(premultiplied, "premultiplied")
    width, height = image_size(size)
    check_memory(width * height * _BYTES_PER_PIXEL, "size", f"a {width} x {height} image")
    cv = _prepared(volume, tf)  # classifies on first need only (not for MIP or post-classification)
    camera = as_camera(camera, cv, orthographic_for="render_slices")
    unit = cv.voxel if unit_distance is None else as_positive(unit_distance, "unit_distance")
    o, e_col, e_row, forward = _image_plane(camera, width, height)
    axis = slice_axis(forward) if axis is None else _axis(axis)
    if forward[axis] == 0:
        raise ValueError(f"axis: the slices along axis {axis} are parallel to the viewing direction")
    origin, spacing = cv.origin, cv.spacing
    # The geometry in index coordinates, the stack's axis first (see the kernels' docstring).
    order = [axis, *_other_axes(axis)]
    geometry = tuple(np.ascontiguousarray(v[order]) for v in ((o - origin) / spacing, e_col / spacing,
                                                              e_row / spacing, forward / spacing))  # fmt: skip
    n_a = cv.shape[axis]
    out = np.zeros((height, width, 4))

    if mode == "mip":
        best = np.empty((height, width))
        with numba.parallel_chunksize(ROWS_PER_CHUNK):
            _k.mip_slices_kernel(cv.stack(axis), *geometry, best)
        return _finish(classify_maxima(tf, best), premultiplied)

    # The slices in drawing order: back to front, or front to back.
    far_first = geometry[3][0] < 0  # rays run toward lower slice indices: slice 0 is the farthest
    front_to_back = compositing == "front_to_back"
    first, stride = (0, 1) if far_first != front_to_back else (n_a - 1, -1)
    # Opacity of each slice's slab along the rays: spacing / |cos|; the two end slices stand for
    # half a slab each (the box ends at them).
    half = spacing.copy()
    half[axis] *= 0.5

    if classification == "pre":
        color, alpha = cv.stack(axis, "color"), cv.stack(axis, "alpha")
        corrected = slice_opacity(alpha, forward, axis, spacing, unit)
        ends = [0, n_a - 1]
        corrected[ends] = slice_opacity(alpha[ends], forward, axis, half, unit)
        texels = np.empty((*alpha.shape, 4), dtype=np.float32)
        texels[..., :3] = color * corrected[..., None]  # premultiplied, as a texture unit filters it
        texels[..., 3] = corrected
        with numba.parallel_chunksize(ROWS_PER_CHUNK):
            _k.draw_slices_kernel(texels, *geometry, first, stride, front_to_back, out)
        return _finish(out, premultiplied)

    # Post-classification: filter the values, then classify each slice's samples through the
    # transfer function's lookup table, its opacities corrected for the slab (as render does).
    values = cv.stack(axis)
    magnitude = cv.stack(axis, "gradient_magnitude") if tf.gradient_points is not None else None
    table = tf.table()
    tables = []
    for h in (spacing, half):
        corrected_table = table.copy()
        corrected_table[:, 3] = slice_opacity(table[:, 3], forward, axis, h, unit)
        tables.append(corrected_table)
    samples = np.empty(height * width)
    hit = np.empty(height * width, dtype=np.bool_)
    flat = out.reshape(-1, 1, 4)  # one pixel per row: the compositing helpers index (row, col)
    for step in range(n_a):
        s = first + step * stride
        _k.resample_slice_kernel(values, s, *geometry, width, samples, hit)
        where = np.flatnonzero(hit)
        if len(where) == 0:
            continue
        rgba = tf.lookup(samples[where], tables[s in (0, n_a - 1)])
        if magnitude is not None:
            _k.resample_slice_kernel(magnitude, s, *geometry, width, samples, hit)
            rgba[:, 3] *= tf.gradient_factor(samples[where])
        rgba[:, :3] *= rgba[:, 3:]
        _k.blend_kernel(flat, where, rgba, front_to_back)
    return _finish(out, premultiplied)


# -- splatting ---------------------------------------------------------------------------------


def splat(
    volume,
    tf: TransferFunction,
    camera: Camera | None = None,
    *,
    size=(512, 512),
    kernel_radius: float = 2.0,
    unit_distance: float | None = None,
    order: str = "sheets",
    table_size: int = 65,
    premultiplied: bool = True,
) -> np.ndarray:
    """Render a volume by splatting (Westover 1990): every voxel throws its footprint into the image.

    Each voxel carries a Gaussian reconstruction kernel, of standard deviation
    ``kernel_radius / 3`` voxels along each axis and cut off at ``kernel_radius``. Seen along
    the rays its integral is a 2D Gaussian, the *footprint*, read from a precomputed table
    (:func:`footprint_table`) stretched to the kernel's projected shape (an ellipse when the
    spacing is not the same along every axis) and placed at the voxel's projected centre.

    With ``order="sheets"`` (Westover's sheet buffers) the voxels are grouped in sheets, the
    slices of the stack most perpendicular to the view (:func:`slice_axis`). Within a sheet the
    footprints, times each voxel's opacity and colour, are *added* into a sheet buffer:
    between the voxels they reconstruct the sheet's classified opacity and colour, as the
    texture filter does for a slice. Then the sheet's opacity is corrected for its thickness
    along the rays, ``spacing[axis] / |cos angle|`` (half at the two end sheets), and the sheet
    is composited front to back under the image.

    Parameters
    ----------
    volume : Volume, array_like (nx, ny, nz), RenderVolume or ClassifiedVolume
        The scalar field (a :class:`ClassifiedVolume` keeps the classification).
    tf : TransferFunction
        Classification; opacities per ``unit_distance``.
    camera : Camera, optional
        An orthographic camera. Default :meth:`Camera.fit` of the volume.
    size : int or (width, height), optional
        Image size in pixels. Default (512, 512).
    kernel_radius : float, optional
        Cut-off radius of the kernel in voxels, > 0 (the Gaussian's standard deviation is a
        third of it). Too small leaves holes between the voxels, too large blurs. Default 2.
    unit_distance : float, optional
        World length the transfer function's opacities refer to. Default one voxel.
    order : {"sheets", "voxels", "unsorted"}, optional
        ``"sheets"``: sheet buffers, front to back (default). ``"voxels"``: every footprint
        composited on its own with "over", voxels sorted back to front by depth (Westover's
        first method, 1989). ``"unsorted"``: the same in the order the voxels are stored in,
        whatever the view — right from some directions only; it shows why the order matters.
    table_size : int, optional
        Entries per side of the footprint table, >= 3. Default 65.
    premultiplied : bool, optional
        Return premultiplied colour (default).

    Returns
    -------
    ndarray, shape (height, width, 4), float64
        RGBA, row 0 at the top.

    Examples
    --------
    Classified once (:func:`classify`), a ball splatted from two sides: the same opaque disc.

    >>> import numpy as np
    >>> x, y, z = np.meshgrid(*[np.linspace(-1, 1, 16)] * 3, indexing="ij")
    >>> tf = TransferFunction([(0, 0.0), (1, 0.5)], (1.0, 0.8, 0.2))
    >>> ball = classify(Volume((x**2 + y**2 + z**2 < 0.5).astype(np.float32), origin=-1, spacing=2 / 15), tf)
    >>> front, side = (splat(ball, tf, Camera.fit(ball, azimuth=a), size=(8, 6)) for a in (0, 90))
    >>> front.shape, bool(front[3, 4, 3] > 0.9 and side[3, 4, 3] > 0.9), float(front[0, 0, 3])
    ((6, 8, 4), True, 0.0)
    """
    cv = _prepared(volume, tf)
    camera = as_camera(camera, cv, orthographic_for="splat")
    width, height = image_size(size)
    check_memory(width * height * _BYTES_PER_PIXEL, "size", f"a {width} x {height} image")
    kernel_radius = as_positive(kernel_radius, "kernel_radius")
    unit = cv.voxel if unit_distance is None else as_positive(unit_distance, "unit_distance")
    order = as_choice(order, SPLAT_ORDERS, "order")
    table = footprint_table(as_positive_int(table_size, "table_size", minimum=3), TABLE_RADIUS)
    premultiplied = as_flag(premultiplied, "premultiplied")
    o, e_col, e_row, forward = _image_plane(camera, width, height)
    axis = slice_axis(forward)
    origin, spacing = cv.origin, cv.spacing

    # The visible voxels, grouped by sheet along the chosen axis (the stack's first index).
    color_stack, alpha_stack = cv.stack(axis, "color"), cv.stack(axis, "alpha")
    sheet, b, c = np.nonzero(alpha_stack > 0)
    if order == "unsorted":
        i, j, k = np.nonzero(cv.alpha > 0)  # the array's own order, i slowest
        index = np.column_stack([i, j, k])
        alpha, color = cv.alpha[i, j, k], cv.color[i, j, k]
    else:
        index = np.empty((len(sheet), 3), dtype=np.int64)
        index[:, axis], index[:, _other_axes(axis)] = sheet, np.column_stack([b, c])
        alpha, color = alpha_stack[sheet, b, c], color_stack[sheet, b, c]
    out = np.zeros((height, width, 4))
    if len(index) == 0:
        return _finish(out, premultiplied)

    # Projection of a voxel's centre to (col, row) in pixels: affine in its index (orthographic).
    pixel = float(np.linalg.norm(e_col))  # world size of a pixel (square)
    to_col = e_col / pixel**2
    to_row = e_row / pixel**2
    projection = np.array(
        [(origin - o) @ to_col, *(spacing * to_col), (origin - o) @ to_row, *(spacing * to_row)]
    )
    # The footprint's shape: the kernel's covariance seen in the image plane, in pixels^2.
    sigma_world = kernel_radius / TABLE_RADIUS * spacing
    plane = np.stack([to_col, to_row])  # world offset -> pixel offset
    scaled = plane * sigma_world  # pixels per kernel sigma: squared after scaling, so no underflow
    cov = scaled @ scaled.T
    chol = np.linalg.cholesky(cov)
    to_table = np.linalg.inv(chol)
    half_w, half_h = TABLE_RADIUS * np.sqrt(np.diag(cov))
    footprint = (*to_table.ravel().tolist(), float(half_w), float(half_h))
    # Normalisation: the footprints of one sheet must add up to 1 between its voxels. Seen along
    # the rays a sheet's cell covers h_b h_c |cos| of the image plane (half of it on the box's
    # side faces); the table integrates to 1 over (pixel^2 det chol) of it.
    lateral = _other_axes(axis)
    # the cell's image-plane area in pixels^2, formed as ratios (1e-100 spacings would underflow)
    cell = float(np.prod(spacing[lateral] / pixel) * abs(forward[axis]))
    share = cell * np.prod([np.where((index[:, a] == 0) | (index[:, a] == cv.shape[a] - 1), 0.5, 1.0)
                            for a in lateral], axis=0)  # fmt: skip
    per_table = share / float(np.linalg.det(chol))
    # Each sheet stands for a slab of the volume, distance between sheets along the rays, half
    # of it at the two end sheets (the box ends there): its thickness in unit distances.
    n_sheets = cv.shape[axis]
    thickness = np.full(n_sheets, _slice_distance(forward, axis, spacing))
    thickness[[0, -1]] *= 0.5
    voxels = np.ascontiguousarray(index, dtype=np.int64)
    color = np.ascontiguousarray(color, dtype=np.float64)
    alpha = alpha.astype(np.float64)

    if order == "sheets":
        counts = np.bincount(sheet, minlength=n_sheets)
        sheet_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        front_first = forward[axis] > 0  # rays run toward higher indices: sheet 0 is in front
        first, stride = (0, 1) if front_first else (n_sheets - 1, -1)
        # Bands of rows, one thread each; a few per thread so that a busy band does not hold
        # the others up.
        n_bands = max(1, min(height, 4 * numba.get_num_threads()))
        opacity = np.zeros((height, width))
        emission = np.zeros((height, width, 3))
        with numba.parallel_chunksize(1):
            _k.splat_sheets_kernel(
                voxels, per_table * alpha, color, sheet_start, thickness / unit, first, stride, projection,
                footprint, table, TABLE_RADIUS, n_bands, opacity, emission, out,
            )  # fmt: skip
    else:
        # Without sheet buffers each voxel is its own slab: its opacity corrected for the slab.
        slab_alpha = correct_opacity(alpha, thickness[index[:, axis]], unit)
        if order == "voxels":
            depth = (origin + voxels * spacing) @ forward
            sequence = np.argsort(-depth, kind="stable")  # the farthest first
        else:
            sequence = np.arange(len(voxels))
        _k.splat_voxels_kernel(
            voxels, per_table * slab_alpha, color, sequence, projection, footprint, table, TABLE_RADIUS, out
        )
    return _finish(out, premultiplied)
