"""Transfer functions: the classification step of direct volume rendering.

A 1D transfer function maps a scalar value ``s`` to a colour and an opacity,
``R -> RGBA, s -> (r, g, b, alpha)``. Here both are **piecewise linear** between control points,
the form VTK uses (``vtkPiecewiseFunction`` for the opacity, ``vtkColorTransferFunction`` for the
colour), so the same function can be handed to VTK and to our ray caster and the two pictures
compared. An optional third piecewise-linear function of the gradient magnitude ``|grad f|``
scales the opacity (VTK's *gradient opacity*): it keeps the boundaries between tissues and makes
their homogeneous insides transparent.

The renderers do not evaluate the control points at every sample: they read a **lookup table**,
the function sampled at ``table_size`` equally spaced values over :attr:`TransferFunction.range`,
and interpolate linearly between its entries (:meth:`TransferFunction.lookup`).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_finite_scalar, as_positive, as_positive_int, check_memory
from . import _raycast_kernels as _k

__all__ = ["TransferFunction", "interpolate_table"]


def _control_points(points, name: str, width: int, *, unit_interval: bool) -> np.ndarray:
    """Control points as a float64 (k, width) array: column 0 the abscissa, the rest in [0, 1]."""
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a sequence of rows of {width} numbers (value, ...)") from exc
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape (k, {width}), one control point per row, got {arr.shape}")
    if len(arr) == 0:
        raise ValueError(f"{name} needs at least one control point")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains non-finite numbers (NaN or inf)")
    if (arr[1:, 0] <= arr[:-1, 0]).any():  # not np.diff: it overflows for +-1e308
        raise ValueError(f"{name}: the control points' values (first column) must be strictly increasing")
    if unit_interval and ((arr[:, 1:] < 0).any() or (arr[:, 1:] > 1).any()):
        raise ValueError(f"{name}: opacities and colour components must lie in [0, 1]")
    return arr


def interpolate_table(table, values, lo: float, scale: float) -> np.ndarray:
    """Linear interpolation in a lookup table whose entry ``e`` holds the function at ``lo + e / scale``.

    The one table lookup of the renderers: the compiled ``table_position`` of
    :mod:`~volvis_edu.rendering._raycast_kernels` (which the ray caster's kernels call per
    sample) run over every value (``lookup_kernel``). Values beyond the table's ends get the end entries, NaN gives NaN.

    Parameters
    ----------
    table : array_like (n, c) or (n,)
        The entries, n >= 2.
    values : array_like
        Where to read it, any shape.
    lo, scale : float
        The value of entry 0, and entries per unit of value.

    Returns
    -------
    ndarray, shape ``values.shape + table.shape[1:]``, float64

    Examples
    --------
    >>> interpolate_table([0.0, 10.0, 30.0], [0.5, 1.5, 7.0], lo=0.0, scale=1.0).tolist()
    [5.0, 20.0, 30.0]
    """
    try:
        entries = np.asarray(table, dtype=np.float64)
        points = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError("table and values must be arrays of numbers") from exc
    if entries.ndim not in (1, 2) or len(entries) < 2:
        raise ValueError(f"table must have shape (n,) or (n, c) with n >= 2 entries, got {entries.shape}")
    rows = np.ascontiguousarray(entries.reshape(len(entries), -1))
    flat = np.ascontiguousarray(points.ravel())
    out = np.empty((flat.size, rows.shape[1]))
    _k.lookup_kernel(rows, flat, float(lo), float(scale), out)
    return out.reshape(points.shape + entries.shape[1:])


def _piecewise_linear(points: np.ndarray, x) -> np.ndarray:
    """Evaluate columns 1.. of ``points`` at ``x``, linear in between, constant beyond the ends."""
    x = np.asarray(x, dtype=np.float64)
    cols = [np.interp(x, points[:, 0], points[:, c]) for c in range(1, points.shape[1])]
    return np.stack(cols, axis=-1)


class TransferFunction:
    """A piecewise-linear transfer function: scalar value -> (r, g, b, alpha).

    Parameters
    ----------
    opacity : array_like, shape (k, 2)
        Control points ``(value, alpha)``, values strictly increasing, alpha in [0, 1]. The alpha
        is the opacity of a slab of thickness ``unit_distance`` (see :func:`render`): the
        renderer corrects it for its step size.
    color : array_like, shape (m, 4) or (3,), optional
        Control points ``(value, r, g, b)`` with components in [0, 1], or one colour for every
        value. Default white.
    gradient_opacity : array_like, shape (p, 2), optional
        Control points ``(|grad f|, factor)``, factor in [0, 1]: the opacity is multiplied by
        this function of the gradient magnitude (in value units per world unit). Default none.
    range : (float, float), optional
        The values the lookup table spans. Default: from the smallest to the largest control
        value of ``opacity`` and ``color``. Outside the control points every function keeps its
        end value (VTK's clamping).
    table_size : int, optional
        Entries of the lookup table, >= 2. Default 1024.

    Examples
    --------
    >>> tf = TransferFunction([(0, 0.0), (100, 0.5)], [(0, 1, 0, 0), (100, 0, 0, 1)])
    >>> tf([50.0]).round(3).tolist()
    [[0.5, 0.0, 0.5, 0.25]]
    >>> tf.range, tf.table().shape
    ((0.0, 100.0), (1024, 4))
    """

    def __init__(self, opacity, color=None, *, gradient_opacity=None, range=None, table_size: int = 1024):
        self.opacity_points = _control_points(opacity, "opacity", 2, unit_interval=True)
        if color is None:
            color = (1.0, 1.0, 1.0)
        if np.ndim(color) == 1:
            rgb = np.asarray(color, dtype=np.float64)
            if rgb.shape != (3,):
                raise ValueError(
                    f"color must be one (r, g, b) colour or rows (value, r, g, b), got shape {rgb.shape}"
                )
            color = [(self.opacity_points[0, 0], *rgb)]
        self.color_points = _control_points(color, "color", 4, unit_interval=True)
        self.gradient_points = (
            None
            if gradient_opacity is None
            else _control_points(gradient_opacity, "gradient_opacity", 2, unit_interval=True)
        )
        if range is None:
            values = np.concatenate([self.opacity_points[:, 0], self.color_points[:, 0]])
            lo, hi = float(values.min()), float(values.max())
        else:
            if isinstance(range, str | bytes) or np.ndim(range) != 1 or len(range) != 2:
                raise TypeError("range must be a pair of numbers (low, high)")
            lo, hi = as_finite_scalar(range[0], "range[0]"), as_finite_scalar(range[1], "range[1]")
        if hi <= lo:
            # A single control point: any table works, give it a unit width.
            if range is not None:
                raise ValueError(f"range must have low < high, got ({lo}, {hi})")
            hi = lo + 1.0 if lo + 1.0 > lo else lo + abs(lo) * 1e-9
        if not np.isfinite(hi - lo):
            # The table's spacing (hi - lo) / (n - 1) would be inf and its entries NaN.
            name = "range" if range is not None else "opacity and color"
            raise ValueError(f"{name}: the table's span {hi} - ({lo}) overflows; keep it below 1.7e308")
        self.range = (lo, hi)
        self.table_size = as_positive_int(table_size, "table_size", minimum=2)
        # the renderers keep a few float64 copies of the table, 20 numbers per entry in all
        check_memory(self.table_size * 20 * 8, "table_size", f"a lookup table of {self.table_size} entries")

    # -- evaluation --------------------------------------------------------------------------

    def opacity(self, values) -> np.ndarray:
        """Alpha at ``values`` (exact piecewise-linear evaluation), same shape as ``values``."""
        return _piecewise_linear(self.opacity_points, values)[..., 0]

    def color(self, values) -> np.ndarray:
        """(r, g, b) at ``values``, shape ``values.shape + (3,)``."""
        return _piecewise_linear(self.color_points, values)

    def gradient_factor(self, magnitudes) -> np.ndarray:
        """The opacity factor at gradient magnitudes ``magnitudes`` (1 without gradient opacity)."""
        magnitudes = np.asarray(magnitudes, dtype=np.float64)
        if self.gradient_points is None:
            return np.ones_like(magnitudes)
        return _piecewise_linear(self.gradient_points, magnitudes)[..., 0]

    def __call__(self, values) -> np.ndarray:
        """(r, g, b, alpha) at ``values``, shape ``values.shape + (4,)``; colour not premultiplied."""
        return np.concatenate([self.color(values), self.opacity(values)[..., None]], axis=-1)

    # -- lookup tables (what the renderers read) ---------------------------------------------

    def table_values(self) -> np.ndarray:
        """The values at which :meth:`table` samples the function (``table_size`` of them)."""
        lo, hi = self.range
        return np.linspace(lo, hi, self.table_size)

    def table(self) -> np.ndarray:
        """The lookup table: RGBA at :meth:`table_values`, shape (table_size, 4), float64."""
        return self(self.table_values())

    def gradient_table(self) -> tuple[float, float, np.ndarray] | None:
        """``(low, high, factors)``: the gradient opacity sampled like :meth:`table` (or None)."""
        if self.gradient_points is None:
            return None
        lo, hi = float(self.gradient_points[0, 0]), float(self.gradient_points[-1, 0])
        if hi <= lo:
            hi = lo + 1.0
        g = np.linspace(lo, hi, self.table_size)
        return lo, hi, self.gradient_factor(g)

    def lookup(self, values, table: np.ndarray | None = None) -> np.ndarray:
        """Classify ``values`` through a lookup table, interpolating linearly between its entries.

        This is what the ray casters do at every sample (:func:`interpolate_table`, the kernels'
        ``table_position``).

        Parameters
        ----------
        values : array_like
            Scalar values, any shape.
        table : array_like (n, c) or (n,), optional
            Entries spaced evenly over :attr:`range`, n >= 2. Default :meth:`table`; the
            renderers pass it with the opacity already corrected for their step size.

        Returns
        -------
        ndarray, shape ``values.shape + table.shape[1:]``, float64
            Values outside :attr:`range` get the end entries; NaN gives NaN.

        Examples
        --------
        >>> tf = TransferFunction([(0, 0.0), (10, 1.0)])
        >>> tf.lookup([2.5, -4.0, 99.0])[:, 3].round(6).tolist()
        [0.25, 0.0, 1.0]
        """
        table = self.table() if table is None else table
        lo, hi = self.range
        n = np.shape(table)[0] if np.ndim(table) > 0 else 0  # fewer than 2: interpolate_table says so
        return interpolate_table(table, values, lo, (max(n, 2) - 1) / (hi - lo))

    # -- presets -----------------------------------------------------------------------------

    @classmethod
    def ct_example(cls, **kwargs) -> TransferFunction:
        """The worked CT transfer function of the lecture: air, muscle, blood, bone.

        Air (0) is transparent, muscle (30 to 100) pink with alpha 0.2, blood (130) red with
        alpha 0.5, bone (255) grey-white and opaque, linear in between. The values are on the
        0..255 scale of :func:`datasets_gen.head_phantom`. Keyword arguments go to the
        constructor (``gradient_opacity=...``).

        Examples
        --------
        >>> tf = TransferFunction.ct_example()
        >>> tf.opacity([0, 65, 130, 255]).tolist()
        [0.0, 0.2, 0.5, 1.0]
        """
        opacity = [(0, 0.0), (30, 0.2), (100, 0.2), (130, 0.5), (255, 1.0)]
        pink, red, bone = (0.95, 0.62, 0.6), (0.85, 0.08, 0.06), (0.92, 0.9, 0.84)
        color = [(0, 0.0, 0.0, 0.0), (30, *pink), (100, *pink), (130, *red), (255, *bone)]
        return cls(opacity, color, **kwargs)

    @classmethod
    def ct_head(
        cls, *, skin: float = 0.04, vessels: float = 0.2, bone: float = 0.3, **kwargs
    ) -> TransferFunction:
        """Skin, vessels and bone at once, on the Hounsfield-like scale of :func:`datasets_gen.anatomical_head`.

        Air is transparent; the skin shows as a translucent shell through the fat under it
        and the partial-volume band of the air/skin boundary (-650 to -20 HU); soft tissue,
        CSF and brain (-20 to 190 HU) are transparent, so the inside is seen through them;
        contrast-filled blood (about 280 HU) is red; bone rises from 450 HU (diploe, faint)
        to 1500 HU and teeth (ivory, nearly opaque). The opacities are **per millimetre**:
        render the phantom (whose spacing is in mm) with ``unit_distance=1.0`` so that the
        look does not depend on the voxel size. Bone's surfaces pass through the blood's
        values on their way from soft tissue to bone (partial volume), so bone has a thin
        red rim: the classic ambiguity of a 1D transfer function.

        Parameters
        ----------
        skin, vessels, bone : float, optional
            Peak opacity per mm of the skin (fat) band, of the blood and of cortical bone,
            in [0, 1]. Defaults 0.04, 0.2, 0.3.
        **kwargs
            Passed to the constructor (``gradient_opacity=...``, ``table_size=...``).

        Examples
        --------
        >>> tf = TransferFunction.ct_head()
        >>> tf.opacity([-1000, -100, 40, 280, 1500]).round(2).tolist()
        [0.0, 0.04, 0.0, 0.2, 0.3]
        >>> tf.color([280])[0].round(2).tolist()
        [0.85, 0.06, 0.05]
        """
        for name, value in (("skin", skin), ("vessels", vessels), ("bone", bone)):
            value = as_finite_scalar(value, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be an opacity per mm in [0, 1], got {value}")
        skin_c, fat_c, red, ivory = (
            (0.93, 0.72, 0.62),
            (0.95, 0.8, 0.6),
            (0.85, 0.06, 0.05),
            (1.0, 0.96, 0.88),
        )
        opacity = [
            (-1000, 0.0), (-650, 0.0), (-350, 0.6 * skin), (-120, skin), (-80, skin), (-20, 0.0),
            (190, 0.0), (260, vessels), (310, vessels), (400, 0.0),
            (480, 0.0), (900, 0.35 * bone), (1500, bone), (2600, max(bone, min(1.0, 3.0 * bone))),
        ]  # fmt: skip
        color = [(-1000, *skin_c), (-100, *fat_c), (60, *skin_c), (180, *red), (310, *red), (420, *ivory),
                 (2600, 1.0, 1.0, 1.0)]  # fmt: skip
        return cls(opacity, color, **kwargs)

    @classmethod
    def ct_vessels(cls, *, bone: float = 0.02, edge: float | None = 180.0, **kwargs) -> TransferFunction:
        """Angiography look on the Hounsfield-like scale: opaque red vessels, bone a faint ghost, no skin.

        Contrast-filled blood (about 280 HU, opacity 0.6 per mm) in red, bone from 450 HU at
        ``bone`` opacity per mm for orientation, soft tissue and skin transparent. Render
        :func:`datasets_gen.anatomical_head` with ``unit_distance=1.0`` (mm).

        Bone's surfaces pass through the blood's values on their way from soft tissue to bone
        (partial volume), and a 1D function would paint every bone surface red. A gradient
        opacity removes them: where the field changes faster than ``edge`` HU per mm (a bone
        surface; a vessel's inside changes slowly) the opacity fades to zero (from
        ``edge / 1.8`` on). Those gradients grow as the voxels shrink (a blurred edge is a few
        voxels wide): the default suits 1 mm voxels (256^3 of the phantom), about 100 suits 2 mm
        (128^3). ``edge=None`` leaves it out, to see the rims.

        Examples
        --------
        >>> tf = TransferFunction.ct_vessels()
        >>> tf.opacity([0, 280, 1400]).round(2).tolist(), tf.gradient_factor([0, 300]).tolist()
        ([0.0, 0.6, 0.02], [1.0, 0.0])
        """
        bone = as_finite_scalar(bone, "bone")
        if not 0.0 <= bone <= 1.0:
            raise ValueError(f"bone must be an opacity per mm in [0, 1], got {bone}")
        if edge is not None and "gradient_opacity" not in kwargs:
            edge = as_positive(edge, "edge")
            kwargs["gradient_opacity"] = [(0.0, 1.0), (edge / 1.8, 1.0), (edge, 0.0)]
        red, ivory = (0.9, 0.1, 0.08), (0.85, 0.85, 0.8)
        opacity = [(-1000, 0.0), (190, 0.0), (250, 0.6), (320, 0.6), (420, 0.0), (600, bone), (3000, bone)]
        color = [(-1000, *red), (320, *red), (450, *ivory), (3000, *ivory)]
        return cls(opacity, color, **kwargs)

    @classmethod
    def ct_window(cls, level: float = 400.0, width: float = 2000.0, **kwargs) -> TransferFunction:
        """A CT display window as a transfer function: grey ramp, for MIP and for slices.

        Values below ``level - width / 2`` are black and transparent, above ``level + width /
        2`` white and opaque, linear in between: the windowing a radiologist sets (brain
        window ``level=40, width=80``, bone window ``level=400, width=2000``). With
        ``mode="mip"`` the brightest sample on each ray is shown through this window.

        Examples
        --------
        >>> tf = TransferFunction.ct_window(level=40, width=80)
        >>> tf.opacity([-100, 40, 100]).tolist(), tf.color([40])[0].tolist()
        ([0.0, 0.5, 1.0], [0.5, 0.5, 0.5])
        """
        level = as_finite_scalar(level, "level")
        width = as_positive(width, "width")
        lo, hi = level - width / 2, level + width / 2
        return cls([(lo, 0.0), (hi, 1.0)], [(lo, 0.0, 0.0, 0.0), (hi, 1.0, 1.0, 1.0)], **kwargs)

    def __repr__(self) -> str:
        grad = (
            "" if self.gradient_points is None else f", {len(self.gradient_points)} gradient-opacity points"
        )
        return (
            f"TransferFunction({len(self.opacity_points)} opacity points, {len(self.color_points)} colour points"
            f"{grad}, range={self.range})"
        )

    def __eq__(self, other) -> bool:
        if not isinstance(other, TransferFunction):
            return NotImplemented
        mine, theirs = self.gradient_points, other.gradient_points
        same_grad = (mine is None and theirs is None) or (
            mine is not None and theirs is not None and np.array_equal(mine, theirs)
        )
        return (
            np.array_equal(self.opacity_points, other.opacity_points)
            and np.array_equal(self.color_points, other.color_points)
            and same_grad
            and self.range == other.range
            and self.table_size == other.table_size
        )

    # No __hash__: defining __eq__ leaves it None, so a (mutable) transfer function is unhashable.
