"""An anatomical CT head phantom in Hounsfield-like units, built from analytic quadrics.

In the manner of the FORBILD head phantom (Yu et al., 2012: a head made of ellipsoids,
cylinders and cones with fixed attenuation each), every structure here is a quadric, a tube
(a capsule swept along a polyline) or, for the face and the facial skeleton, a smooth union of
such primitives and of bars swept along a curve (approximate signed distances blended over a few
millimetres, so that bones grow out of each other and the skin follows the bone), painted into a
label grid in order, later structures over earlier ones; the CT values are then the tissues' Hounsfield-like numbers, optionally blurred
(the scanner's point-spread function: partial volume at every boundary) and with noise.

The scale (int16, Hounsfield-like: water 0, air -1000):

================  =====  ===============  ==============================================
tissue            label  HU (noise-free)  where
================  =====  ===============  ==============================================
air               0      -1000            around the head, nasal cavity, sinuses
fat               1      -100             under the skin, in the orbits
soft_tissue       2      50               skin, scalp, face, tongue, neck muscles
csf               3      8                around the brain, ventricles, spinal canal
eye               4      12               the eyeballs (vitreous)
brain             5      28 - 40          white matter 28, grey matter (outer 7 mm) 40
blood             6      280              contrast-filled arteries and venous sinuses
cancellous_bone   7      600              diploe of the skull, vertebrae, jaw core
cortical_bone     8      1400             skull tables, skull base, face, jaw
teeth             9      1800 - 2600      dentin 1800, enamel caps 2600
================  =====  ===============  ==============================================

Geometry (world coordinates in millimetres, the box is [-120, 120]^3 mm): x is left-right,
y back (-) to front (+, the face), z feet (-) to top (+); the box cuts the neck at z = -120.
The cranium is a closed bony shell 4 to 11 mm thick (thicker at the back, seeded variation; up
to 16 mm where the frontal bone holds the frontal sinus),
open only where vessels enter; the facial skeleton has a maxilla that narrows
toward the alveolar ridge around the upper teeth (with the hard palate), zygomatic bones with
their arches back to the temporal bones, orbital rims with lateral pillars, the nasal bones over
the piriform aperture; the orbits are holes in it with the eyes in fat; the nasal cavity (with a
septum, open through the nostrils), the maxillary, frontal and sphenoid sinuses are air; the
mandible is cortical bone around cancellous bone: a body along the lower arch of teeth with the
chin in front, the angles, and rami rising to the condyles (the temporomandibular joints) and the
coronoid processes; the skin, fat and muscle of the face lie over the bones (nose, lips, cheeks,
eyelids, chin; ears on the sides); the brain
has lateral, third and fourth ventricles and an interhemispheric fissure; the internal carotid
and vertebral arteries rise through the neck to a circle-of-Willis-like ring, which feeds the
anterior, middle and posterior cerebral arteries; the superior sagittal and the transverse
sinuses run under the skull; the jugular veins descend the neck.

The seed drives a small anatomical variation (head size within +-3 %, the skull-thickness
pattern, the course of the vessels) and the noise, so labels depend on the seed; the same
seed gives the same volume, bit for bit.
"""

from __future__ import annotations

import itertools

import numpy as np

from volvis_edu.fields import Volume
from volvis_edu.validate import as_positive_int

from ._common import as_nonnegative_real, as_seed, as_size, make_volume

__all__ = [
    "FIELD_OF_VIEW",
    "HEAD_HU",
    "HEAD_LABELS",
    "HEAD_TISSUES",
    "anatomical_head",
    "anatomical_head_labels",
    "head_ct_slices",
    "head_ct_slices_volume",
]

#: Side of the cubic box the phantom fills, in mm: the grid spans [-120, 120] mm on every axis.
FIELD_OF_VIEW = 240.0

#: Tissue name -> label code in :func:`anatomical_head_labels`.
HEAD_LABELS: dict[str, int] = {
    "air": 0,
    "fat": 1,
    "soft_tissue": 2,
    "csf": 3,
    "eye": 4,
    "brain": 5,
    "blood": 6,
    "cancellous_bone": 7,
    "cortical_bone": 8,
    "teeth": 9,
}

#: Tissue name -> (lowest, highest) noise-free HU of that tissue in :func:`anatomical_head`
#: (``noise=0, blur=0``). With noise and blur the values spread around these (partial volume
#: at the boundaries); a transfer function or a threshold should aim at these ranges.
HEAD_TISSUES: dict[str, tuple[int, int]] = {
    "air": (-1000, -1000),
    "fat": (-100, -100),
    "soft_tissue": (50, 50),
    "csf": (8, 8),
    "eye": (12, 12),
    "brain": (28, 40),
    "blood": (280, 280),
    "cancellous_bone": (600, 600),
    "cortical_bone": (1400, 1400),
    "teeth": (1800, 2600),
}

#: Tissue name -> nominal HU (the first value of the tissue's range where it has two).
HEAD_HU: dict[str, int] = {name: lo for name, (lo, _) in HEAD_TISSUES.items()}

# Painting codes: a label plus the sub-tissues with their own HU (white/grey matter, dentin/enamel).
_GREY, _ENAMEL = 10, 11
_CODE_LABEL = np.array([*range(10), HEAD_LABELS["brain"], HEAD_LABELS["teeth"]], dtype=np.uint8)
_CODE_HU = np.array([*(HEAD_HU[n] for n in HEAD_LABELS), 40, 2600], dtype=np.float32)

_L = HEAD_LABELS


class _Grid:
    """The sampling grid and the painting canvas: codes and HU, painted inside bounding boxes.

    Every structure is given by an approximate signed distance ``d`` in mm (positive inside).
    A sample takes the structure's code where ``d >= 0`` and its HU is blended toward the
    structure's by the coverage ``c(d)``: a step for ``sigma = 0``, else a smoothstep over
    ``3.53 sigma`` (as steep at ``d = 0`` as the Gaussian's integral, and close to it): a sharp
    boundary seen through a Gaussian point-spread function of standard deviation ``sigma``
    mm, evaluated analytically. Blurring a painted (binary) grid instead leaves the voxel
    staircase in the data, which shading shows as rings.
    """

    def __init__(self, shape, lo: float = -FIELD_OF_VIEW / 2, hi: float = FIELD_OF_VIEW / 2):
        self.shape = shape
        # float32 coordinates: painting is bandwidth-bound, and 1e-7 relative is 0.01 um here.
        self.axes = [np.linspace(lo, hi, n, dtype=np.float32) for n in shape]
        self.origin = np.full(3, lo)
        self.spacing = np.array([(hi - lo) / (n - 1) for n in shape])
        self.h = float(self.spacing.min())
        self.sigma = 0.0
        self.codes = np.zeros(shape, dtype=np.uint8)
        self.hu = np.full(shape, _CODE_HU[0], dtype=np.float32)

    def window(self, low, high):
        """Index slices of the samples inside the world box [low, high] (None if empty)."""
        out = []
        for ax, a, b in zip(self.axes, low, high, strict=True):
            # The coverage reaches 1.8 sigma (and a voxel) beyond the structure's own box.
            margin = self.h + 1.8 * self.sigma
            i0 = np.searchsorted(ax, a - margin, "left")
            i1 = np.searchsorted(ax, b + margin, "right")
            if i1 <= i0:
                return None
            out.append(slice(int(i0), int(i1)))
        return tuple(out)

    def coverage(self, distance) -> np.ndarray:
        """The fraction of a voxel inside a structure, from the signed distance (see the class)."""
        if self.sigma > 0:
            # A smoothstep as steep at the boundary as the Gaussian's integral (3.53 sigma wide):
            # the same partial volume to a few percent, at a fraction of the cost of tanh or erf.
            t = np.clip(distance * np.float32(1.0 / (3.53 * self.sigma)) + np.float32(0.5), 0.0, 1.0)
            return t * t * (np.float32(3.0) - np.float32(2.0) * t)
        return (distance >= 0).astype(np.float32)

    def blend(self, code: int, win, distance, where=None, *, cover=None):
        """Paint ``code`` over the window ``win`` given the signed distance there (or the coverage)."""
        codes = self.codes[win]
        hu = self.hu[win]
        if cover is None:
            cover = self.coverage(np.broadcast_to(distance, codes.shape))
        if where is not None:
            cover = cover * np.isin(codes, where)
        hu += cover * (_CODE_HU[code] - hu)
        codes[cover >= 0.5] = code

    def paint(self, code: int, low, high, distance, where=None):
        """Paint ``code`` where ``distance(x, y, z) >= 0`` inside the box [low, high] (mm).

        ``distance`` receives open (broadcastable) coordinate arrays of the box and returns the
        signed distance in mm (positive inside); ``where``, if given, lists the codes that may
        be painted over (the others are kept).
        """
        win = self.window(low, high)
        if win is None:
            return
        sx, sy, sz = win
        y = self.axes[1][sy].reshape(1, -1, 1)
        z = self.axes[2][sz].reshape(1, 1, -1)
        rows = max(1, (1 << 21) // max(1, (sy.stop - sy.start) * (sz.stop - sz.start)))
        for i0 in range(sx.start, sx.stop, rows):
            i1 = min(sx.stop, i0 + rows)
            x = self.axes[0][i0:i1].reshape(-1, 1, 1)
            self.blend(code, (slice(i0, i1), sy, sz), distance(x, y, z), where)


def _ellipsoid_distance(u, v, w, a):
    """Approximate signed distance (positive inside) to the ellipsoid of semi-axes ``a``.

    ``(1 - q) / |grad q|`` with ``q`` the normalised radius: exact on the surface to first
    order, which is all the coverage of one voxel needs.
    """
    U, V, W = u / a[0], v / a[1], w / a[2]
    q = np.sqrt(U * U + V * V + W * W)
    grad = np.sqrt((U / a[0]) ** 2 + (V / a[1]) ** 2 + (W / a[2]) ** 2)
    return (1.0 - q) * q / np.maximum(grad, 1e-9)


def _ellipse_distance(u, v, a):
    """The 2D version of :func:`_ellipsoid_distance` (an elliptic cylinder)."""
    U, V = u / a[0], v / a[1]
    q = np.sqrt(U * U + V * V)
    grad = np.sqrt((U / a[0]) ** 2 + (V / a[1]) ** 2)
    return (1.0 - q) * q / np.maximum(grad, 1e-9)


def _ellipsoid(grid: _Grid, code, centre, axes, *, rotate_z: float = 0.0, cut=None, where=None):
    """Paint a solid ellipsoid, optionally rotated about z and intersected with ``cut`` (a distance)."""
    c = np.asarray(centre, dtype=np.float32)
    a = np.asarray(axes, dtype=np.float32)
    t = np.deg2rad(rotate_z)
    cos, sin = np.float32(np.cos(t)), np.float32(np.sin(t))
    reach = np.full(3, a.max())

    def distance(x, y, z):
        u = cos * (x - c[0]) + sin * (y - c[1])
        v = -sin * (x - c[0]) + cos * (y - c[1])
        d = _ellipsoid_distance(u, v, z - c[2], a)
        return d if cut is None else np.minimum(d, cut(x, y, z))

    grid.paint(code, c - reach, c + reach, distance, where)


def _tube(grid: _Grid, code, points, radius, *, where=None):
    """Paint a tube of ``radius`` (mm) along the polyline ``points``: a union of capsules.

    The capsules' coverages are combined by their maximum before one blend, so the joints of a
    smooth vessel do not bulge (two half-covered capsules are not a fully covered voxel).
    """
    pts = np.asarray(points, dtype=np.float32)
    radius = np.float32(radius)
    win = grid.window(pts.min(axis=0) - radius, pts.max(axis=0) + radius)
    if win is None:
        return
    cover = np.zeros(tuple(w.stop - w.start for w in win), dtype=np.float32)
    for p, q in itertools.pairwise(pts):
        d = q - p
        dd = np.float32(max(float(d @ d), 1e-12))
        sub = grid.window(np.minimum(p, q) - radius, np.maximum(p, q) + radius)
        if sub is None:
            continue
        x, y, z = (
            ax[w].reshape(shape)
            for ax, w, shape in zip(grid.axes, sub, ((-1, 1, 1), (1, -1, 1), (1, 1, -1)), strict=True)
        )
        t = np.clip(((x - p[0]) * d[0] + (y - p[1]) * d[1] + (z - p[2]) * d[2]) / dd, 0.0, 1.0)
        r2 = (x - p[0] - t * d[0]) ** 2 + (y - p[1] - t * d[1]) ** 2 + (z - p[2] - t * d[2]) ** 2
        local = tuple(slice(a.start - w.start, a.stop - w.start) for a, w in zip(sub, win, strict=True))
        np.maximum(cover[local], grid.coverage(radius - np.sqrt(r2)), out=cover[local])
    grid.blend(code, win, None, where, cover=cover)


def _spline(points, n: int = 8) -> np.ndarray:
    """A smooth curve through ``points`` (Catmull-Rom, ``n`` segments per span)."""
    p = np.asarray(points, dtype=float)
    p = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        for t in np.linspace(0.0, 1.0, n, endpoint=False):
            t2, t3 = t * t, t * t * t
            out.append(
                0.5
                * (
                    2 * p1
                    + (-p0 + p2) * t
                    + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2
                    + (-p0 + 3 * p1 - 3 * p2 + p3) * t3
                )
            )
    out.append(p[-2])
    return np.array(out)


def _f32(values) -> np.ndarray:
    # Every constant of the painting in float32: a float64 one would promote whole grids.
    return np.asarray(values, dtype=np.float32)


def _smooth_max(a, b, k: float):
    """Smooth union of two signed distances (positive inside): ``max`` with its crease rounded over ``k`` mm."""
    if k <= 0:
        return np.maximum(a, b)
    k = np.float32(k)
    h = np.clip(np.float32(0.5) + np.float32(0.5) * (a - b) / k, 0.0, 1.0)
    return b + (a - b) * h + k * h * (np.float32(1.0) - h)


class _Field:
    """A signed distance (positive inside) sampled on a window of the grid, built up by unions.

    The facial skeleton and the face are soft shapes, not quadrics: each is the smooth union of
    a few primitives (ellipsoids, capsules, bars swept along a curve), each evaluated only in its
    own box (plus ``pad`` mm: the reach of the smooth union and of the skin's offset over the
    bone), so a face costs about one evaluation of the window. Outside every box it is -1000.
    """

    def __init__(self, grid: _Grid, low, high):
        self.g = grid
        self.win = grid.window(low, high)
        shape = tuple(w.stop - w.start for w in self.win) if self.win is not None else (0, 0, 0)
        self.d = np.full(shape, -1000.0, dtype=np.float32)

    def _local(self, low, high):
        sub = self.g.window(low, high)
        if sub is None or self.win is None:
            return None, None
        sub = tuple(
            slice(max(a.start, w.start), min(a.stop, w.stop)) for a, w in zip(sub, self.win, strict=True)
        )
        if any(s.stop <= s.start for s in sub):
            return None, None
        local = tuple(slice(s.start - w.start, s.stop - w.start) for s, w in zip(sub, self.win, strict=True))
        return sub, local

    def add(self, low, high, distance, k: float = 0.0, pad: float = 12.0):
        """Unite (smoothly over ``k`` mm) ``distance(x, y, z)`` evaluated in the box [low, high] + ``pad``."""
        sub, local = self._local(np.asarray(low) - pad, np.asarray(high) + pad)
        if sub is None:
            return
        x, y, z = (
            ax[w].reshape(shape)
            for ax, w, shape in zip(self.g.axes, sub, ((-1, 1, 1), (1, -1, 1), (1, 1, -1)), strict=True)
        )
        self.d[local] = _smooth_max(self.d[local], np.broadcast_to(distance(x, y, z), self.d[local].shape), k)

    def merge(self, other: _Field, k: float = 0.0, offset: float = 0.0):
        """Unite ``other`` grown by ``offset`` mm (where the windows overlap)."""
        if other.win is None or self.win is None:
            return
        sub = tuple(
            slice(max(a.start, b.start), min(a.stop, b.stop))
            for a, b in zip(self.win, other.win, strict=True)
        )
        if any(s.stop <= s.start for s in sub):
            return
        mine = tuple(slice(s.start - w.start, s.stop - w.start) for s, w in zip(sub, self.win, strict=True))
        theirs = tuple(
            slice(s.start - w.start, s.stop - w.start) for s, w in zip(sub, other.win, strict=True)
        )
        self.d[mine] = _smooth_max(self.d[mine], other.d[theirs] + np.float32(offset), k)

    def coords(self):
        """Open coordinate arrays of the window."""
        return tuple(
            ax[w].reshape(shape)
            for ax, w, shape in zip(self.g.axes, self.win, ((-1, 1, 1), (1, -1, 1), (1, 1, -1)), strict=True)
        )

    def ellipsoid(self, centre, axes, k: float = 0.0, pad: float = 12.0):
        c, a = _f32(centre), _f32(axes)
        self.add(c - a, c + a, lambda x, y, z: _ellipsoid_distance(x - c[0], y - c[1], z - c[2], a), k, pad)

    def capsules(self, points, radius: float, k: float = 0.0, pad: float = 12.0):
        """A tube of ``radius`` mm along the polyline ``points`` (its segments united sharply, then smoothly)."""
        pts = _f32(points)
        r = np.float32(radius)
        part = _Field(self.g, pts.min(axis=0) - r - pad, pts.max(axis=0) + r + pad)
        for p, q in itertools.pairwise(pts):
            d = q - p
            dd = np.float32(max(float(d @ d), 1e-12))

            def distance(x, y, z, p=p, d=d, dd=dd):
                t = np.clip(((x - p[0]) * d[0] + (y - p[1]) * d[1] + (z - p[2]) * d[2]) / dd, 0.0, 1.0)
                r2 = (x - p[0] - t * d[0]) ** 2 + (y - p[1] - t * d[1]) ** 2 + (z - p[2] - t * d[2]) ** 2
                return r - np.sqrt(r2)

            part.add(np.minimum(p, q) - r, np.maximum(p, q) + r, distance, 0.0, pad)
        self.merge(part, k)

    def bar(self, points, width: float, height: float, k: float = 0.0, pad: float = 12.0):
        """A bar with a rounded ``2 width x 2 height`` mm section swept along a (not vertical) polyline.

        The section stays upright (``height`` along z) while the path turns in the horizontal
        plane: a jaw's body, an alveolar ridge, a zygomatic arch.
        """
        pts = _f32(points)
        w, h = np.float32(width), np.float32(height)
        rr = np.float32(min(width, height))  # a stadium: no flat faces to read as a box
        reach = _f32([w, w, h])
        part = _Field(self.g, pts.min(axis=0) - reach - pad, pts.max(axis=0) + reach + pad)
        for p, q in itertools.pairwise(pts):
            d = q - p
            dd = np.float32(max(float(d[0] ** 2 + d[1] ** 2), 1e-12))

            def distance(x, y, z, p=p, d=d, dd=dd):
                t = np.clip(((x - p[0]) * d[0] + (y - p[1]) * d[1]) / dd, 0.0, 1.0)
                s = np.sqrt((x - p[0] - t * d[0]) ** 2 + (y - p[1] - t * d[1]) ** 2) - (w - rr)
                v = np.abs(z - p[2] - t * d[2]) - (h - rr)
                out = np.sqrt(np.maximum(s, 0.0) ** 2 + np.maximum(v, 0.0) ** 2) + np.minimum(
                    np.maximum(s, v), 0.0
                )
                return rr - out

            part.add(np.minimum(p, q) - reach, np.maximum(p, q) + reach, distance, 0.0, pad)
        self.merge(part, k)

    def paint(self, code: int, grow: float = 0.0, where=None, cap=None):
        """Blend ``code`` where the field (grown by ``grow`` mm, cut by ``cap(x, y, z)``) is inside."""
        if self.win is None:
            return
        d = self.d + np.float32(grow)
        if cap is not None:
            d = np.minimum(d, cap(*self.coords()))
        self.g.blend(code, self.win, d, where)


def _paint_grid(g: _Grid, seed: int) -> _Grid:
    """Paint the phantom's codes on the grid ``g`` (its axes sorted, not necessarily equally spaced)."""
    rng = np.random.default_rng(seed)
    k = np.float32(1.0 + rng.uniform(-0.03, 0.03))  # head size
    S = _L["soft_tissue"]
    # Cranium (skin), its skull and the brain cavity share centre and shape.
    cc = _f32([0.0, -8.0, 25.0]) * k
    skin_axes = _f32([74.0, 94.0, 88.0]) * k
    skull_axes = skin_axes - 7.0  # 7 mm scalp: 4 mm skin, 3 mm fat

    def z_base(y):
        # The skull base: a tilted floor, high at the front (over the orbits), low at the back.
        return -12.0 + 0.33 * y

    def cranial_floor(x, y):
        # ... with the middle cranial fossae (under the temporal lobes) 15 mm deeper at the sides.
        side = np.clip((np.abs(x) - 14.0) / 20.0, 0.0, 1.0)
        return z_base(y) - 15.0 * side * side * (3.0 - 2.0 * side) * np.exp(-(((y - 2.0) / 26.0) ** 2))

    # -- the facial skeleton and the face: smooth unions of primitives (see _Field) --------------
    def K(v):
        return _f32(v) * k

    not_brain = [S, _L["fat"], _L["air"], _L["csf"]]
    # The maxilla with the zygomatic bodies, the bridge between the orbits, the alveolar ridge
    # around the upper teeth and the hard palate: a shell (hollowed below), the skull over its top.
    maxilla = _Field(g, K([-75.0, -10.0, -72.0]), K([75.0, 106.0, 30.0]))
    body_c, body_a = K([0.0, 51.0, -29.0]), K([35.0, 33.0, 16.0])

    def maxillary_body(x, y, z):
        # Narrowing toward the alveolar ridge: x widened (the bone narrowed) below the cheek bones.
        taper = 1.0 + 0.35 * np.clip((-24.0 * k - z) / (20.0 * k), 0.0, 1.0)
        return _ellipsoid_distance(x * taper, y - body_c[1], z - body_c[2], body_a) / taper

    maxilla.add(body_c - body_a, body_c + body_a, maxillary_body, 6.0, pad=20.0)  # under the nose
    maxilla.ellipsoid(K([0.0, 69.0, -9.0]), K([12.0, 12.0, 13.0]), 5.0, pad=20.0)  # frontal processes
    for s in (-1, 1):
        maxilla.ellipsoid(K([s * 46.0, 58.0, -25.0]), K([9.0, 7.0, 10.0]), 8.0, pad=20.0)  # zygomatic bodies
    jc = K([0.0, 28.0])
    mid = K([40.0, 53.0])  # the mid-line of both dental arches
    curve = [(mid[0] * np.cos(t), jc[1] + mid[1] * np.sin(t)) for t in np.linspace(np.pi, 0.0, 13)]
    # The upper arch ends at the maxillary tuberosities, the lower flares out to the jaw's angles.
    upper = np.array([(-37.0 * k, 16.0 * k), *curve, (37.0 * k, 16.0 * k)], dtype=np.float32)
    lower = np.array([(-45.0 * k, 2.0 * k), *curve, (45.0 * k, 2.0 * k)], dtype=np.float32)
    maxilla.bar(np.column_stack([upper, np.full(len(upper), -43.0 * k)]), 5.5 * k, 7.0 * k, 4.0, pad=20.0)
    maxilla.add(
        K([-40.0, 10.0, -42.0]),
        K([40.0, 82.0, -38.0]),
        lambda x, y, z: np.minimum(
            np.minimum(_ellipse_distance(x, y - jc[1], K([34.0, 49.0])), 2.0 * k - np.abs(z + 40.0 * k)),
            y - 10.0 * k,
        ),
        3.0,
        pad=20.0,
    )  # the hard palate
    # The zygomatic arches, from the cheek bones back to the temporal bones in front of the ears.
    arches = _Field(g, K([-78.0, -22.0, -46.0]), K([78.0, 80.0, 2.0]))
    for s in (-1, 1):
        path = K(
            [[s * 44, 60, -26], [s * 54, 46, -25], [s * 59, 27, -23], [s * 59, 9, -22], [s * 55, -3, -22]]
        )
        arches.bar(path, 2.6 * k, 5.0 * k, 0.0, pad=14.0)
    # The orbital rims around the orbits' openings (the lateral rim set back), the nasal bones.
    rims = _Field(g, K([-68.0, 45.0, -46.0]), K([68.0, 104.0, 22.0]))
    t = np.linspace(0.0, 2.0 * np.pi, 19)
    for s in (-1, 1):
        loop = np.column_stack(
            [
                s * (31.0 + 18.5 * np.cos(t)),
                70.5 - 7.0 * np.cos(t) + 3.0 * np.sin(t),
                -12.0 + 15.5 * np.sin(t),
            ]
        )
        rims.capsules(loop * k, 2.4 * k, 4.0, pad=14.0)
    nasal_bones = [
        K([[s * 2.5, 79.0, -1.0], [s * 4.5, 87.0, -10.0], [s * 6.0, 90.0, -16.0]]) for s in (-1, 1)
    ]
    for bone in nasal_bones:
        rims.capsules(bone, 2.4 * k, 2.0, pad=14.0)
    for s in (-1, 1):  # the lateral orbital pillars, from the cheek bones up to the frontal bone
        rims.capsules(
            K([[s * 46.0, 60.0, -24.0], [s * 49.0, 62.0, -10.0], [s * 45.0, 66.0, 4.0]]),
            3.5 * k,
            4.0,
            pad=14.0,
        )
    # The mandible: a body swept along the lower arch with the chin in front, the angles, the
    # rami rising to the condyles (the temporomandibular joints) and the coronoid processes.
    mandible = _Field(g, K([-76.0, -36.0, -108.0]), K([76.0, 110.0, -4.0]))
    mandible.bar(np.column_stack([lower, np.full(len(lower), -73.0 * k)]), 5.5 * k, 11.0 * k, 0.0, pad=16.0)
    mandible.ellipsoid(K([0.0, 80.0, -81.0]), K([14.0, 6.5, 7.0]), 5.0, pad=16.0)  # the chin
    for s in (-1, 1):

        def ramus(x, y, z, s=s):
            # A flat lens 8 mm thick, leaning back, flaring out toward the top.
            xc = s * (46.5 + 0.1 * (z / k + 80.0)) * k
            v = y + (1.0 + 0.2 * (z / k + 50.0)) * k
            return _ellipsoid_distance(x - xc, v, z + 52.0 * k, K([4.0, 10.0, 28.0]))

        mandible.add(
            K([s * 47.0 - 6.0, -20.0, -82.0]), K([s * 47.0 + 6.0, 16.0, -20.0]), ramus, 4.0, pad=16.0
        )
        mandible.ellipsoid(K([s * 52.0, -6.0, -25.0]), K([9.0, 5.0, 5.0]), 3.0, pad=16.0)  # condyle
        mandible.ellipsoid(K([s * 47.0, 13.0, -36.0]), K([3.0, 5.0, 11.0]), 3.0, pad=16.0)  # coronoid process
    # The face: soft tissue over the bones (thickest over the cheeks and the mouth) with the
    # nose, the lips, the eyelids and the chin.
    # It takes in the cranium (painting a boundary twice would move its partial volume).
    face = _Field(
        g,
        np.minimum(cc - skin_axes, K([-80.0, -40.0, -108.0])),
        np.maximum(cc + skin_axes, K([80.0, 118.0, 40.0])),
    )
    face.add(
        cc - skin_axes,
        cc + skin_axes,
        lambda x, y, z: _ellipsoid_distance(x - cc[0], y - cc[1], z - cc[2], skin_axes),
    )
    face.merge(maxilla, 8.0, offset=9.0 * k)
    face.merge(arches, 12.0, offset=3.0 * k)
    face.merge(rims, 10.0, offset=3.5 * k)
    face.merge(mandible, 8.0, offset=7.5 * k)
    face.ellipsoid(K([0.0, 35.0, -50.0]), K([48.0, 50.0, 36.0]), 8.0)  # mouth and tongue
    for s in (-1, 1):
        face.ellipsoid(K([s * 38.0, 46.0, -42.0]), K([21.0, 32.0, 25.0]), 10.0)  # cheeks
        face.ellipsoid(K([s * 44.0, 6.0, -56.0]), K([11.0, 24.0, 29.0]), 12.0)  # masseters
        face.ellipsoid(K([s * 31.0, 63.0, -12.0]), K([16.0, 17.0, 13.0]), 6.0)  # eyelids
    face.ellipsoid(K([0.0, 38.0, -84.0]), K([38.0, 44.0, 14.0]), 10.0)  # under the chin
    face.ellipsoid(K([0.0, 88.0, -50.0]), K([19.0, 8.0, 5.5]), 4.0)  # upper lip
    face.ellipsoid(K([0.0, 87.0, -60.5]), K([17.0, 8.0, 5.0]), 4.0)  # lower lip
    face.capsules(
        K([[0.0, 86.0, -4.0], [0.0, 96.0, -22.0], [0.0, 100.0, -31.0]]), 6.5 * k, 5.0
    )  # nasal dorsum
    face.ellipsoid(K([0.0, 99.0, -34.0]), K([9.0, 9.0, 7.0]), 4.0)  # nasal tip
    for s in (-1, 1):
        face.ellipsoid(K([s * 11.0, 91.0, -35.0]), K([6.0, 8.0, 6.0]), 3.0)  # the wings of the nose
    # The arches and the rims grow out of the maxilla and the cheek bones (after the face took the
    # maxilla in, so the skin over them stays thin).
    maxilla.merge(arches, 5.0)
    maxilla.merge(rims, 6.0)
    neck_c, neck_r = _f32([0.0, -12.0]) * k, _f32([52.0, 56.0]) * k

    def neck(grow):
        r = neck_r + grow

        def distance(x, y, z):
            return np.minimum(_ellipse_distance(x - neck_c[0], y - neck_c[1], r), -30.0 * k - z)

        lo = (neck_c[0] - r[0], neck_c[1] - r[1], -130.0)
        hi = (neck_c[0] + r[0], neck_c[1] + r[1], -30.0 * k)
        return lo, hi, distance

    # -- skin, fat, muscle: the cranium, the face, the neck, the ears --------------------------
    for code, grow in ((S, 0.0), (_L["fat"], -4.0), (S, -7.0)):
        face.paint(code, grow)
        g.paint(code, *neck(grow))
    for s in (-1, 1):
        # An ear: a thin shell leaning out at the back, its rim (the helix) rolled, a lobe below.
        _ellipsoid(g, S, K([s * 71.0, -10.0, -14.0]), K([4.5, 15.0, 27.0]), rotate_z=s * 20.0)
        ang = np.linspace(-0.2 * np.pi, 1.3 * np.pi, 12)
        helix = np.column_stack(
            [
                np.full_like(ang, 0.0),
                14.0 * np.cos(ang + 0.5 * np.pi) - 10.0,
                26.0 * np.sin(ang + 0.5 * np.pi) - 12.0,
            ]
        )
        helix[:, 0] = s * (71.0 - 0.36 * (helix[:, 1] + 10.0))
        _tube(g, S, helix * k, 2.6 * k)
        _ellipsoid(g, S, K([s * 71.0, -6.0, -39.0]), K([4.0, 7.0, 7.0]))  # lobe

    # -- the facial skeleton: the shell below the anterior skull base (the skull paints over it) --
    def below_skull_base(x, y, z):
        return z_base(y) - 2.0 - z

    maxilla.paint(_L["cortical_bone"], where=not_brain, cap=below_skull_base)
    maxilla.paint(S, -3.5 * k, where=[_L["cortical_bone"]], cap=below_skull_base)
    # -- the skull: a shell with seeded thickness, tables of cortical bone around the diploe -----
    coef = _f32(rng.normal(0.0, 0.6, size=3))

    frontal_sinus = _f32([0.0, 73.5, 28.0]) * k
    sinus_dir = (frontal_sinus - cc) / np.linalg.norm(frontal_sinus - cc)

    def thickness(u, v, w):
        q = np.maximum(np.sqrt(u * u + v * v + w * w), 1e-9)
        du, dv, dw = u / q, v / q, w / q
        # Thicker at the back (occiput) and the top, thinner at the temples; seeded variation.
        t = (
            6.5
            - 1.8 * dv
            + 0.8 * dw
            - 1.5 * du * du
            + coef[0] * du * dv
            + coef[1] * dv * dw
            + coef[2] * dw * du
        )
        # The frontal bone thickens around the frontal sinus (which is carved into it).
        t = t + 9.0 * np.exp(
            -((du - sinus_dir[0]) ** 2 + (dv - sinus_dir[1]) ** 2 + (dw - sinus_dir[2]) ** 2) / 0.03
        )
        return np.clip(t, 4.0, 16.0)

    lo, hi = cc - skull_axes, cc + skull_axes
    win = g.window(lo, hi)
    if win is not None:
        x, y, z = (ax[w] for ax, w in zip(g.axes, win, strict=True))
        x, y, z = x.reshape(-1, 1, 1), y.reshape(1, -1, 1), z.reshape(1, 1, -1)
        u, v, w = x - cc[0], y - cc[1], z - cc[2]
        depth = _ellipsoid_distance(u, v, w, skull_axes)  # mm below the skull's outer surface
        t = thickness(u, v, w)
        zb = cranial_floor(x, y)
        above_floor = z - (zb - 9.0)  # the skull base is a 9 mm floor under the cavity
        bone = np.minimum(np.minimum(depth, above_floor), np.maximum(t - depth, zb - z))
        shell = np.minimum(t - 1.8 - depth, z - zb)
        floor = np.minimum(zb - 2.0 - z, z - (zb - 7.0))
        diploe = np.minimum(np.minimum(depth - 1.8, above_floor), np.maximum(shell, floor))
        g.blend(_L["cortical_bone"], win, bone)
        g.blend(_L["cancellous_bone"], win, diploe)
        # The brain cavity: CSF, the brain 2 mm in, grey matter over white matter 7 mm further in.
        for code, grow in ((_L["csf"], 0.0), (_GREY, 2.0), (_L["brain"], 9.0)):
            g.blend(code, win, np.minimum(depth - t - grow, z - zb - grow))
        del depth, t, bone, diploe, shell, floor
    # Interhemispheric fissure (above the corpus callosum).
    fissure = _f32([1.2, 200.0, 200.0])
    g.paint(
        _L["csf"],
        cc - fissure,
        cc + fissure,
        lambda x, y, z: np.minimum(1.2 - np.abs(x), z - 38.0 * k),
        where=[_GREY, _L["brain"]],
    )
    # Ventricles: two lateral (rotated), the third and the fourth.
    brainish = [_GREY, _L["brain"]]
    for s in (-1, 1):
        _ellipsoid(
            g,
            _L["csf"],
            _f32([s * 11.0, 2.0, 30.0]) * k,
            _f32([6.0, 30.0, 8.0]) * k,
            rotate_z=-s * 12.0,
            where=brainish,
        )
        _ellipsoid(
            g,
            _L["csf"],
            _f32([s * 16.0, -26.0, 20.0]) * k,
            _f32([5.0, 12.0, 12.0]) * k,
            rotate_z=s * 25.0,
            where=brainish,
        )
    _ellipsoid(g, _L["csf"], _f32([0.0, -2.0, 14.0]) * k, _f32([2.0, 13.0, 8.0]) * k, where=brainish)
    _ellipsoid(g, _L["csf"], _f32([0.0, -42.0, -12.0]) * k, _f32([5.0, 4.0, 7.0]) * k, where=brainish)

    # The zygomatic arches, over what the skull left of the soft tissue at their level.
    arches.paint(_L["cortical_bone"], where=not_brain)
    # Sinuses and the nasal cavity (air), the septum (bone) in the middle.
    for s in (-1, 1):
        _ellipsoid(g, _L["air"], _f32([s * 25.0, 52.0, -28.0]) * k, _f32([12.0, 17.0, 13.0]) * k)
    nasal = lambda x, y, z: np.abs(x) - 1.0  # noqa: E731 - the septum stays
    _ellipsoid(g, _L["air"], _f32([0.0, 62.0, -24.0]) * k, _f32([10.0, 32.0, 17.0]) * k, cut=nasal)
    _ellipsoid(
        g,
        _L["air"],
        frontal_sinus,
        _f32([14.0, 3.5, 9.0]) * k,
        where=[_L["cancellous_bone"], _L["cortical_bone"]],
    )
    # The sphenoid sinus, under the skull base (its floor stays closed over it).
    _ellipsoid(
        g, _L["air"], _f32([0.0, 20.0, -18.0]) * k, _f32([9.0, 8.0, 5.0]) * k, where=[S, _L["cortical_bone"]]
    )
    # Nostrils: the nasal cavity opens under the nose.
    _ellipsoid(g, _L["air"], _f32([0.0, 93.0, -35.0]) * k, _f32([6.0, 5.0, 7.0]) * k, cut=nasal)

    # -- orbits: holes in the facial skeleton, fat around the eyes -----------------------------
    for s in (-1, 1):
        _ellipsoid(
            g,
            _L["fat"],
            _f32([s * 31.0, 60.0, -12.0]) * k,
            _f32([16.0, 26.0, 14.0]) * k,
            cut=lambda x, y, z: 78.0 * k - y,  # under the eyelids
            where=[S, _L["cortical_bone"], _L["air"]],
        )
        _ellipsoid(g, _L["eye"], _f32([s * 31.0, 64.0, -12.0]) * k, _f32([11.0, 11.0, 11.0]) * k)
        _tube(
            g, S, _f32([[s * 31, 54, -12], [s * 18, 30, -6]]) * k, 2.0 * k, where=[_L["fat"]]
        )  # optic nerve

    # The orbital rims and the nasal bones, over the orbits' fat and the nasal cavity's air.
    rims.paint(_L["cortical_bone"], where=[S, _L["fat"], _L["air"]])

    # -- jaw and teeth -----------------------------------------------------------------------------
    mandible.paint(_L["cortical_bone"])
    mandible.paint(_L["cancellous_bone"], -2.5 * k, where=[_L["cortical_bone"]])
    # Teeth along the arches: dentin with an enamel cap facing the bite.
    n_teeth = 14
    for angle in np.linspace(np.deg2rad(8.0), np.deg2rad(172.0), n_teeth):
        tx, ty = jc[0] + mid[0] * np.cos(angle), jc[1] + mid[1] * np.sin(angle)
        for z_root, z_bite, sign in ((-66.0, -56.5, 1.0), (-46.0, -55.5, -1.0)):
            zc = 0.5 * (z_root + z_bite) * k
            half = 0.5 * abs(z_bite - z_root) * k
            _ellipsoid(g, _L["teeth"], (tx, ty, zc), _f32([3.4, 3.4, half / k]) * k)
            _ellipsoid(g, _ENAMEL, (tx, ty, zc + sign * half * 0.55), _f32([3.6, 3.6, half * 0.5 / k]) * k)

    # -- neck: cervical spine with its canal -------------------------------------------------------
    spine_c = _f32([0.0, -22.0]) * k
    spine_top = z_base(spine_c[1]) - 9.0
    for code, r in ((_L["cortical_bone"], 13.0), (_L["cancellous_bone"], 10.5)):
        rr = r * k

        def distance(x, y, z, rr=rr):
            disc = np.abs(((z - spine_top) % (18.0 * k)) - 9.0 * k) - 1.6 * k  # the discs between
            body = rr - np.sqrt((x - spine_c[0]) ** 2 + (y - spine_c[1]) ** 2)
            return np.minimum(np.minimum(body, disc), spine_top - z)

        g.paint(code, (-rr, spine_c[1] - rr, -130.0), (rr, spine_c[1] + rr, spine_top), distance)
    canal = _f32([0.0, -36.0]) * k
    # The canal ends (rounded) under the skull base: the foramen magnum is left closed.
    canal_top = z_base(canal[1]) - 9.0 - 6.5 * k - 2.0
    _tube(g, _L["csf"], [(canal[0], canal[1], -130.0), (canal[0], canal[1], canal_top)], 6.5 * k)
    _tube(g, S, [(canal[0], canal[1], -130.0), (canal[0], canal[1], canal_top)], 4.0 * k)  # the cord
    for code, r in ((_L["cortical_bone"], 9.0), (_L["csf"], 6.5)):  # the neural arches behind the canal
        rr = r * k
        _tube(
            g,
            code,
            [(0.0, canal[1] - 4.0 * k, -130.0), (0.0, canal[1] - 4.0 * k, spine_top - 12.0)],
            rr,
            where=[S, _L["fat"]],
        )

    # -- vessels with contrast ---------------------------------------------------------------------
    B = _L["blood"]
    wiggle = rng.normal(0.0, 1.5, size=(4, 3))
    willis_c = _f32([0.0, 8.0, z_base(8.0) + 9.0]) * _f32([1.0, k, 1.0])
    ring_a = _f32([13.0, 16.0]) * k
    ring = [
        (willis_c[0] + ring_a[0] * np.cos(t), willis_c[1] + ring_a[1] * np.sin(t), willis_c[2])
        for t in np.linspace(0, 2 * np.pi, 25)
    ]
    _tube(g, B, ring, 2.0 * k)
    for s, w in ((-1, wiggle[0]), (1, wiggle[1])):
        carotid = [
            (s * 22.0, 14.0, -130.0),
            (s * 21.0, 12.0, -80.0),
            (s * 19.0 + w[0], 14.0 + w[1], -40.0),
            (s * 17.0, 18.0 + w[2], willis_c[2] - 12.0),
            (s * ring_a[0], willis_c[1], willis_c[2]),
        ]
        _tube(g, B, _spline(_f32(carotid) * [k, k, 1.0]), 3.0 * k)
        vertebral = [
            (s * 9.0, -12.0, -130.0),
            (s * 8.0 + w[0], -12.0, -60.0),
            (s * 3.0, -10.0, willis_c[2] - 25.0),
        ]
        _tube(g, B, _spline(_f32(vertebral) * [k, k, 1.0]), 2.2 * k)
        # Middle cerebral artery: out to the side and up over the insula.
        mca = [
            (s * ring_a[0], willis_c[1], willis_c[2]),
            (s * 35.0, 10.0, willis_c[2] + 4.0),
            (s * 50.0, 0.0 + w[1], 30.0),
            (s * 54.0, -25.0, 48.0),
        ]
        _tube(g, B, _spline(_f32(mca) * [k, k, 1.0]), 2.0 * k)
        pca = [
            (s * 6.0, willis_c[1] - ring_a[1], willis_c[2]),
            (s * 24.0, -30.0, willis_c[2] + 6.0),
            (s * 30.0, -62.0 + w[2], 20.0),
        ]
        _tube(g, B, _spline(_f32(pca) * [k, k, 1.0]), 1.8 * k)
        jugular = [(s * 32.0, -4.0, -130.0), (s * 30.0, -6.0, -70.0), (s * 36.0, -20.0, z_base(-20.0) - 4.0)]
        _tube(g, B, _spline(_f32(jugular) * [k, k, 1.0]), 4.0 * k, where=[S, _L["fat"]])
    # Basilar artery: the vertebrals join and climb the brainstem to the back of the ring.
    _tube(
        g,
        B,
        _f32([(0.0, -10.0, willis_c[2] - 25.0), (0.0, willis_c[1] - ring_a[1], willis_c[2])]) * [1, k, 1],
        2.4 * k,
    )
    # Anterior cerebral arteries: forward and up over the corpus callosum, in the fissure.
    for s in (-1, 1):
        aca = [
            (s * 3.0, willis_c[1] + ring_a[1], willis_c[2]),
            (s * 2.0, 48.0, 22.0),
            (s * 2.0, 40.0, 52.0),
            (s * 2.0, 0.0, 66.0 + wiggle[3][0]),
            (s * 2.0, -40.0, 60.0),
        ]
        _tube(g, B, _spline(_f32(aca) * [1.0, k, k]), 1.8 * k)
    # Venous sinuses under the skull: the superior sagittal (midline, front to back) and the transverse.
    sag = []
    for t in np.linspace(np.deg2rad(20.0), np.deg2rad(200.0), 24):
        # Along the inner skull surface in the midline plane, 3 mm in.
        ay, az = skull_axes[1] - 10.0, skull_axes[2] - 10.0
        sag.append((0.0, cc[1] + ay * np.cos(t), cc[2] + az * np.sin(t)))
    _tube(g, B, sag, 3.2 * k, where=[_L["csf"], _GREY, _L["brain"]])
    for s in (-1, 1):
        trans = [sag[-1], (s * 40.0, -80.0 * k, cc[2] - 22.0 * k), (s * 52.0, -55.0 * k, z_base(-50.0) + 6.0)]
        _tube(g, B, _spline(trans), 2.8 * k, where=[_L["csf"], _GREY, _L["brain"], B])
    return g


def _check(size, seed, noise, blur, minimum: int = 4):
    shape = as_size(size, 3, minimum=minimum)
    seed = as_seed(seed)
    noise = as_nonnegative_real(noise, "noise")
    blur = as_nonnegative_real(blur, "blur")
    return shape, seed, noise, blur


def _noisy_int16(hu: np.ndarray, seed: int, noise: float) -> np.ndarray:
    """Add the scanner's noise and round to int16 in the range a 12-bit scanner writes."""
    if noise > 0:
        # Its own stream (not the anatomy's): changing the noise level keeps the anatomy.
        rng = np.random.default_rng([seed, 1])
        hu = hu + rng.standard_normal(size=hu.shape, dtype=np.float32) * np.float32(noise)
    return np.clip(np.rint(hu), -1024, 3071).astype(np.int16)


def anatomical_head_labels(*, size=128, seed: int = 0) -> Volume:
    """The tissue label of every voxel of :func:`anatomical_head` (same grid, same seed).

    The segmentation ground truth of the capstone: code ``HEAD_LABELS[name]`` (see the module
    docstring for the anatomy). A voxel's label is the tissue at its centre, so the labels do
    not depend on ``noise`` or ``blur``.

    Parameters
    ----------
    size : int or tuple of 3 ints, optional
        Samples per axis over the [-120, 120] mm box, >= 4. Default 128.
    seed : int, optional
        Seed of the anatomical variation. Default 0.

    Returns
    -------
    Volume
        uint8 label codes 0..9, origin (-120, -120, -120) mm, spacing 240 / (size - 1) mm.

    Examples
    --------
    >>> lab = anatomical_head_labels(size=16)
    >>> lab.data.dtype, int(lab.data[0, 0, 0]) == HEAD_LABELS["air"], round(float(lab.spacing[0]), 1)
    (dtype('uint8'), True, 16.0)
    """
    shape, seed, _, _ = _check(size, seed, 0.0, 0.0)
    g = _paint_grid(_Grid(shape), seed)
    description = f"anatomical head labels (seed {seed}; codes: HEAD_LABELS)"
    return make_volume(_CODE_LABEL[g.codes], g.origin, g.spacing, description, np.uint8)


def anatomical_head(*, size=128, seed: int = 0, noise: float = 8.0, blur: float = 1.0) -> Volume:
    """A CT-like anatomical head in Hounsfield-like units (int16), with skull, face, brain and vessels.

    The volume the rendering lessons and the capstone look into: skin and fat, a skull of
    varying thickness (cortical tables around the diploe), orbits, nasal cavity and sinuses,
    jaw and teeth, a brain with ventricles, and contrast-filled arteries and venous sinuses
    (see the module docstring for the anatomy and :data:`HEAD_TISSUES` for the scale). Good
    thresholds: -500 (skin: air against the rest), 150 (vessels and bone against soft tissue),
    450 (bone alone: above the blood's 280, below the diploe's 600), 1600 (teeth).

    Parameters
    ----------
    size : int or tuple of 3 ints, optional
        Samples per axis over the [-120, 120] mm box, >= 4. Default 128 (1.9 mm voxels).
    seed : int, optional
        Seed of the anatomical variation and of the noise. Default 0.
    noise : float, optional
        Standard deviation of the Gaussian noise in HU, >= 0. Default 8.
    blur : float, optional
        Standard deviation of the scanner's Gaussian point-spread function in voxels (of the
        finest axis), >= 0: the partial-volume effect, applied analytically to every
        boundary (so curved surfaces carry no voxel staircase). 0 gives sharp boundaries,
        every voxel exactly its tissue's value. Default 1.

    Returns
    -------
    Volume
        int16 HU, origin (-120, -120, -120) mm, spacing 240 / (size - 1) mm per axis.

    Examples
    --------
    >>> vol = anatomical_head(size=16, noise=0, blur=0)
    >>> vol.data.dtype, int(vol.data[0, 0, 0]), int(vol.data.max()) >= HEAD_HU["cortical_bone"]
    (dtype('int16'), -1000, True)
    """
    shape, seed, noise, blur = _check(size, seed, noise, blur)
    g = _Grid(shape)
    g.sigma = blur * g.h
    _paint_grid(g, seed)
    description = f"anatomical CT head, HU (seed {seed}, noise {noise:g}, blur {blur:g})"
    return make_volume(_noisy_int16(g.hu, seed, noise), g.origin, g.spacing, description, np.int16)


def head_ct_slices(*, size=128, n_slices: int = 40, seed: int = 0, noise: float = 8.0, blur: float = 1.0):
    """Axial CT slices of :func:`anatomical_head`: ``n_slices`` int16 HU images of ``size x size``.

    The scanner's output the capstone starts from: thick slices (``240 / (n_slices - 1)`` mm
    apart, thicker than the pixels, as in clinical scans), so the volume stacked from them is
    anisotropic and its spacing must be read from the stack. Each slice is the phantom
    averaged over the slice's thickness (the slice profile: a box of five sub-slices), so thin
    structures fade into their neighbours along z as they do in a real thick-slice scan.

    Parameters
    ----------
    size : int, optional
        Pixels per row and per column, >= 4. Default 128.
    n_slices : int, optional
        Number of axial slices (along z), >= 2. Default 40.
    seed : int, optional
        Seed of the anatomy and of the noise. Default 0.
    noise, blur : float, optional
        As for :func:`anatomical_head` (``blur`` in pixels).

    Returns
    -------
    SliceStack
        ``images`` int16 of shape (n_slices, size, size), rows along x and columns along y,
        pixel spacing 240 / (size - 1) mm, slice thickness 240 / (n_slices - 1) mm, origin
        (-120, -120, -120) mm.

    Examples
    --------
    >>> stack = head_ct_slices(size=16, n_slices=5)
    >>> stack.images.shape, stack.images.dtype, stack.slice_thickness, stack.to_volume().shape
    ((5, 16, 16), dtype('int16'), 60.0, (16, 16, 5))
    """
    from .phantom import SliceStack

    size = as_positive_int(size, "size", minimum=4)
    n_slices = as_positive_int(n_slices, "n_slices", minimum=2)
    sub = 5
    _, seed, noise, blur = _check((size, size, n_slices * sub), seed, noise, blur, minimum=2)
    pixel = FIELD_OF_VIEW / (size - 1)
    thickness = FIELD_OF_VIEW / (n_slices - 1)
    # Sub-slices spread over each slice's thickness, averaged: the slice-sensitivity profile.
    fine = _Grid((size, size, n_slices * sub))
    offsets = (np.arange(sub) - (sub - 1) / 2) * thickness / sub
    centres = np.linspace(-FIELD_OF_VIEW / 2, FIELD_OF_VIEW / 2, n_slices)
    fine.axes[2] = (centres[:, None] + offsets[None, :]).ravel().astype(np.float32)
    fine.h = float(min(pixel, thickness / sub))
    fine.sigma = blur * pixel
    hu = _paint_grid(fine, seed).hu.reshape(size, size, n_slices, sub).mean(axis=-1)
    images = np.ascontiguousarray(np.moveaxis(_noisy_int16(hu, seed, noise), -1, 0))
    return SliceStack(
        images=images,
        pixel_spacing=(pixel, pixel),
        slice_thickness=float(thickness),
        description=f"{n_slices} axial CT slices of {size}x{size} pixels, HU, of the anatomical head (seed {seed})",
        origin=(-FIELD_OF_VIEW / 2,) * 3,
    )


def head_ct_slices_volume(*, size=128, n_slices: int = 40, seed: int = 0) -> Volume:
    """:func:`head_ct_slices` already stacked into an anisotropic int16 :class:`Volume` (the CLI's form).

    Examples
    --------
    >>> vol = head_ct_slices_volume(size=8, n_slices=3)
    >>> vol.shape, vol.data.dtype, float(vol.spacing[2])
    ((8, 8, 3), dtype('int16'), 120.0)
    """
    return head_ct_slices(size=size, n_slices=n_slices, seed=seed).to_volume()
