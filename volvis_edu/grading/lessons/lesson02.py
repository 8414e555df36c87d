"""Lesson 02 — quick look: the points of a slicing plane, resampling it, wire-frame contours in 3D."""

from __future__ import annotations

import numpy as np

from ... import fields, slicing
from ..compare import Verdict, close
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 02.plane_points — an orthonormal frame and a grid of points on the plane
# ---------------------------------------------------------------------------------------------


def _points_reference(point, normal, up, size, resolution):
    return slicing.plane_points(point, normal, up=up, size=size, resolution=resolution)


def _unit(x):
    x = np.asarray(x, dtype=np.float64)
    return x / np.linalg.norm(x)


def _points_cases():
    return [
        Case(
            "normal +z, up +y: the plane z = 2",
            ((0.0, 0.0, 2.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (2.0, 1.0), (5, 3)),
        ),
        Case("normal of length 4", ((1.0, 0.0, 0.0), (4.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0), (3, 4))),
        Case(
            "up not perpendicular to the normal",
            ((0.0, 0.0, 0.0), (0.0, 1.0, 1.0), (0.0, 0.0, 1.0), (2.0, 2.0), (3, 3)),
        ),
        Case(
            "oblique normal (1, 2, 2), length 3",
            ((0.5, -1.0, 2.0), (1.0, 2.0, 2.0), (0.0, 0.0, 1.0), (3.0, 1.5), (4, 6)),
        ),
        Case("everything skewed", ((-1.0, 2.0, 0.5), (2.0, -1.0, 0.5), (1.0, 1.0, 1.0), (1.2, 2.4), (6, 5))),
    ]


def _points_hidden(rng):
    cases = []
    while len(cases) < 5:
        normal = rng.normal(size=3) * rng.uniform(0.5, 4)
        up = rng.normal(size=3)
        if np.linalg.norm(np.cross(_unit(normal), _unit(up))) < 0.3:
            continue  # nearly parallel: the frame would be ill-conditioned
        point = rng.uniform(-3, 3, size=3)
        size = rng.uniform(0.5, 4, size=2)
        resolution = rng.integers(2, 9, size=2)
        if resolution[0] == resolution[1]:
            resolution[1] += 1  # a square grid would hide swapped axes
        cases.append(
            Case(
                f"random plane {len(cases)}",
                (
                    tuple(map(float, point)),
                    tuple(map(float, normal)),
                    tuple(map(float, up)),
                    tuple(map(float, size)),
                    tuple(map(int, resolution)),
                ),
            )
        )
    return cases


_PLANE_POINTS_CORRECT = """
def plane_points(point, normal, up, size, resolution):
    n = np.array(normal, float) / math.sqrt(sum(c * c for c in normal))
    a = np.array(up, float)
    v = a - (a @ n) * n
    v /= math.sqrt(v @ v)
    u = np.array([v[1] * n[2] - v[2] * n[1], v[2] * n[0] - v[0] * n[2], v[0] * n[1] - v[1] * n[0]])
    out = np.zeros((resolution[0], resolution[1], 3))
    for i in range(resolution[0]):
        for j in range(resolution[1]):
            s = -size[0] / 2 + i * size[0] / (resolution[0] - 1)
            t = -size[1] / 2 + j * size[1] / (resolution[1] - 1)
            out[i, j] = np.array(point, float) + s * u + t * v
    return out
"""

# Written with NumPy as many students do: the base of the mistakes below.
_PLANE_POINTS_NUMPY = """
def plane_points(point, normal, up, size, resolution):
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    up = np.asarray(up, float)
    v = up - np.dot(up, n) * n
    v = v / np.linalg.norm(v)
    u = np.cross(v, n)
    s = np.linspace(-size[0] / 2, size[0] / 2, resolution[0])
    t = np.linspace(-size[1] / 2, size[1] / 2, resolution[1])
    return np.asarray(point, float) + s[:, None, None] * u + t[None, :, None] * v
"""

register(
    Exercise(
        id="02.plane_points",
        function="plane_points",
        signature="plane_points(point, normal, up, size, resolution) -> array (nu, nv, 3)",
        points=3,
        summary="world coordinates of an nu x nv grid of samples centred on point, in the plane with this normal; "
        "axis 0 runs along u = v x n, axis 1 along v (up made perpendicular to n)",
        reference=_points_reference,
        public_cases=_points_cases,
        hidden_cases=_points_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="x y z"),
        mistakes=[
            Mistake(
                "normal not normalised",
                variant(_PLANE_POINTS_NUMPY, ("    n = n / np.linalg.norm(n)\n", "")),
                "make the normal a unit vector first, n = normal / |normal|: removing the part of up along an unnormalised normal, up - (up . normal) normal, does not give a vector in the plane",
            ),
            Mistake(
                "up not projected",
                variant(_PLANE_POINTS_NUMPY, ("v = up - np.dot(up, n) * n", "v = up")),
                "your frame is not orthonormal: up is not perpendicular to the normal, so v = up / |up| leaves the plane. Remove its normal part first, v = up - (up . n) n, then normalise",
            ),
            Mistake(
                "up not projected, u from it",
                variant(
                    _PLANE_POINTS_NUMPY,
                    ("    v = up - np.dot(up, n) * n\n", "    v = up\n"),
                    ("    u = np.cross(v, n)\n", "    u = np.cross(v, n)\n    u = u / np.linalg.norm(u)\n"),
                ),
                "your frame is not orthonormal: up is not perpendicular to the normal, so v = up / |up| leaves the plane and u = v x n is shorter than 1. Remove the normal part first, v = up - (up . n) n, then normalise",
            ),
            Mistake(
                "v not normalised",
                variant(_PLANE_POINTS_NUMPY, ("    v = v / np.linalg.norm(v)\n", "")),
                "after removing the normal part, v = up - (up . n) n is shorter than 1: divide by its length, or the samples are not size / (resolution - 1) apart",
            ),
            Mistake(
                "u and v swapped",
                variant(
                    _PLANE_POINTS_NUMPY,
                    (
                        "s[:, None, None] * u + t[None, :, None] * v",
                        "s[:, None, None] * v + t[None, :, None] * u",
                    ),
                ),
                "the in-plane axes are swapped: axis 0 of the result (resolution[0] samples, size[0] wide) runs along u = v x n, axis 1 along v",
            ),
            Mistake(
                "left-handed",
                variant(_PLANE_POINTS_NUMPY, ("u = np.cross(v, n)", "u = np.cross(n, v)")),
                "u points the wrong way (the image would be mirrored): u = v x n, so that u x v = n",
            ),
            Mistake(
                "corner at point",
                variant(
                    _PLANE_POINTS_NUMPY,
                    (
                        "    s = np.linspace(-size[0] / 2, size[0] / 2, resolution[0])\n    t = np.linspace(-size[1] / 2, size[1] / 2, resolution[1])\n",
                        "    s = np.linspace(0, size[0], resolution[0])\n    t = np.linspace(0, size[1], resolution[1])\n",
                    ),
                ),
                "the rectangle must be centred on point: offsets run from -size/2 to +size/2, not from 0 to size",
            ),
            Mistake(
                "step size / n",
                variant(
                    _PLANE_POINTS_NUMPY,
                    (
                        "    s = np.linspace(-size[0] / 2, size[0] / 2, resolution[0])\n    t = np.linspace(-size[1] / 2, size[1] / 2, resolution[1])\n",
                        "    s = np.arange(resolution[0]) * size[0] / resolution[0] - size[0] / 2\n    t = np.arange(resolution[1]) * size[1] / resolution[1] - size[1] / 2\n",
                    ),
                ),
                "with n samples across a width w the step is w / (n - 1), so that the first and the last sample lie on the rectangle's edges (np.linspace(-w / 2, w / 2, n))",
            ),
            Mistake(
                "transposed",
                variant(
                    _PLANE_POINTS_NUMPY,
                    (
                        "    return np.asarray(point, float) + s[:, None, None] * u + t[None, :, None] * v\n",
                        "    return (np.asarray(point, float) + s[:, None, None] * u + t[None, :, None] * v).transpose(1, 0, 2)\n",
                    ),
                ),
                "the result is transposed: it must have shape (resolution[0], resolution[1], 3), points[a, b] being the sample a along u and b along v",
            ),
        ],
        alternatives=[_PLANE_POINTS_CORRECT, _PLANE_POINTS_NUMPY],
        generic_hint="n = normal / |normal|; v = up - (up . n) n, normalised; u = v x n; points[a, b] = point + "
        "s_a u + t_b v with s = linspace(-w/2, w/2, nu), t = linspace(-h/2, h/2, nv)",
        rules=[
            Rule(
                "up is projected onto the plane (v perpendicular to n)",
                "up not perpendicular to the normal",
                mistake="up not projected",
            ),
            Rule(
                "v is a unit vector even when up is not perpendicular",
                "up not perpendicular to the normal",
                mistake="v not normalised",
            ),
            Rule(
                "axis 0 of the result runs along u, axis 1 along v",
                "normal +z, up +y: the plane z = 2",
                mistake="u and v swapped",
            ),
            Rule("the normal need not have length 1", "normal of length 4", mistake="normal not normalised"),
            Rule(
                "u = v x n (right-handed: u x v = n)",
                "normal +z, up +y: the plane z = 2",
                mistake="left-handed",
            ),
            Rule(
                "the grid is centred on point, size / (resolution - 1) apart",
                "normal +z, up +y: the plane z = 2",
                mistake="step size / n",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 02.sample_plane — resample the volume on that grid (trilinear, NaN outside)
# ---------------------------------------------------------------------------------------------


def _sample_reference(data, origin, spacing, point, normal, up, size, resolution):
    vol = fields.Volume(np.asarray(data, dtype=np.float64), origin=origin, spacing=spacing)
    return slicing.slice_plane(vol, point, normal, up=up, size=size, resolution=resolution).image


def _points(point, normal, up, size, resolution):
    return slicing.plane_points(point, normal, up=up, size=size, resolution=resolution)


def _trilinear_at_index(data, index, outside=np.nan):
    return fields.trilinear(fields.Volume(np.asarray(data, dtype=np.float64)), index, outside=outside)


def _origin_ignored(data, origin, spacing, point, normal, up, size, resolution):
    return _trilinear_at_index(data, _points(point, normal, up, size, resolution) / np.asarray(spacing))


def _times_spacing(data, origin, spacing, point, normal, up, size, resolution):
    index = (_points(point, normal, up, size, resolution) - origin) * np.asarray(spacing)
    return _trilinear_at_index(data, index)


def _index(data, origin, spacing, point, normal, up, size, resolution):
    return (_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)


def _axes_reversed(data, origin, spacing, point, normal, up, size, resolution):
    # data read as data[z, y, x]: the x index lands on axis 2
    flipped = np.transpose(np.asarray(data, dtype=np.float64), (2, 1, 0))
    return _trilinear_at_index(flipped, _index(data, origin, spacing, point, normal, up, size, resolution))


def _linear_field(shape, coeffs, origin, spacing):
    axes = [o + h * np.arange(n) for o, h, n in zip(origin, spacing, shape, strict=True)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    return coeffs[0] * x + coeffs[1] * y + coeffs[2] * z + coeffs[3]


def _away_from_the_border(data, origin, spacing, point, normal, up, size, resolution) -> bool:
    """No sample within rounding distance of the grid's box: inside/outside must not depend on the last digit."""
    index = _index(data, origin, spacing, point, normal, up, size, resolution)
    upper = np.array(np.shape(data)) - 1
    return bool((np.minimum(np.abs(index), np.abs(index - upper)) > 1e-6).all())


def _sample_cases():
    from datasets_gen import smooth_noise

    linear = _linear_field((5, 6, 4), (1.0, -2.0, 0.5, 3.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    noise = np.asarray(smooth_noise(size=(8, 7, 9), seed=3, sigma=1.5).data, dtype=np.float64)
    shifted = _linear_field((6, 5, 7), (0.3, 1.0, -1.5, 0.0), (-1.0, 2.0, 0.5), (0.5, 0.75, 0.25))
    cases = [
        Case(
            "linear field, unit grid, plane z = 1.5",
            (
                linear,
                (0, 0, 0),
                (1, 1, 1),
                (2.0, 2.5, 1.5),
                (0.0, 0.0, 1.0),
                (0.0, 1.0, 0.0),
                (3.0, 4.0),
                (7, 9),
            ),
        ),
        Case(
            "linear field, oblique plane",
            (
                linear,
                (0, 0, 0),
                (1, 1, 1),
                (2.0, 2.5, 1.5),
                (1.0, 1.0, 2.0),
                (0.0, 0.0, 1.0),
                (2.0, 1.5),
                (5, 4),
            ),
        ),
        Case(
            "origin and spacing: world -> index",
            (
                shifted,
                (-1.0, 2.0, 0.5),
                (0.5, 0.75, 0.25),
                (0.2, 3.4, 1.2),
                (0.0, 1.0, 0.3),
                (0.0, 0.0, 1.0),
                (1.6, 1.1),
                (6, 5),
            ),
        ),
        Case(
            "smooth noise, a plane partly outside the volume (NaN there)",
            (
                noise,
                (0.0, 0.0, 0.0),
                (1.0, 1.0, 1.0),
                (5.1, 3.2, 4.3),
                (0.3, -0.4, 1.0),
                (0.0, 1.0, 0.0),
                (10.0, 8.0),
                (9, 8),
            ),
        ),
    ]
    for case in cases:
        assert _away_from_the_border(*case.args), case.name
    # The box is closed: planes exactly on the first and the last z-sample (index 0 and 3) are inside.
    for z in (0.0, 3.0):
        plane = ((0, 0, 0), (1, 1, 1), (2.0, 2.5, z), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (3.0, 4.0), (7, 9))
        cases.append(Case(f"the plane z = {z:g} on the border samples: inside, not NaN", (linear, *plane)))
    return cases


def _sample_hidden(rng):
    from datasets_gen import smooth_noise

    cases = []
    while len(cases) < 4:
        shape = tuple(int(n) for n in rng.integers(4, 10, size=3))
        data = np.asarray(
            smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.5).data, np.float64
        )
        origin = tuple(float(o) for o in rng.uniform(-3, 3, size=3))
        spacing = tuple(float(h) for h in rng.uniform(0.3, 2.0, size=3))
        centre = np.array(origin) + rng.uniform(0.2, 0.8, size=3) * (np.array(shape) - 1) * spacing
        normal, up = rng.normal(size=3), rng.normal(size=3)
        if np.linalg.norm(np.cross(_unit(normal), _unit(up))) < 0.3:
            continue
        extent = float(np.max((np.array(shape) - 1) * spacing))
        size = tuple(float(s) for s in rng.uniform(0.5, 1.3, size=2) * extent)
        resolution = (int(rng.integers(4, 10)), int(rng.integers(4, 10)))
        args = (
            data,
            origin,
            spacing,
            tuple(map(float, centre)),
            tuple(map(float, normal)),
            tuple(map(float, up)),
            size,
            resolution,
        )
        if _away_from_the_border(*args):
            cases.append(Case(f"smooth noise {shape}, random plane", args))
    return cases


def _sample_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    answer = np.asarray(answer, dtype=np.float64)
    if answer.shape != np.shape(expected):
        return None
    finite = expected[np.isfinite(expected)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.3), constrained_layout=True)
    for ax, img, title in ((axes[0], answer, "yours"), (axes[1], expected, "expected")):
        im = ax.imshow(img.T, origin="lower", cmap="viridis", vmin=lo, vmax=hi)
        ax.set_title(title)
        ax.set_xlabel("a (along u)")
        ax.set_ylabel("b (along v)")
    fig.colorbar(im, ax=axes, label="value (blank: NaN, outside the volume)", shrink=0.85)
    fig.suptitle(case.name)
    return fig


_SAMPLE_PLANE_CORRECT = (
    _PLANE_POINTS_CORRECT
    + """
def sample_plane(data, origin, spacing, point, normal, up, size, resolution):
    data = np.asarray(data, float)
    pts = plane_points(point, normal, up, size, resolution)
    out = np.full(pts.shape[:2], np.nan)
    for a in range(pts.shape[0]):
        for b in range(pts.shape[1]):
            t = [(pts[a, b, d] - origin[d]) / spacing[d] for d in range(3)]
            if any(t[d] < 0 or t[d] > data.shape[d] - 1 for d in range(3)):
                continue
            i = [min(int(math.floor(t[d])), data.shape[d] - 2) for d in range(3)]
            w = [t[d] - i[d] for d in range(3)]
            c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
            c = c[0] * (1 - w[0]) + c[1] * w[0]
            c = c[0] * (1 - w[1]) + c[1] * w[1]
            out[a, b] = c[0] * (1 - w[2]) + c[1] * w[2]
    return out
"""
)

# The NumPy-style plane_points of exercise 1 and a NumPy-style sample_plane: the base of mistakes below.
_SAMPLE_PLANE_NUMPY = (
    _PLANE_POINTS_NUMPY
    + """
def sample_plane(data, origin, spacing, point, normal, up, size, resolution):
    data = np.asarray(data, float)
    t = (plane_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)
    upper = np.array(data.shape) - 1
    inside = np.all((t >= 0) & (t <= upper), axis=-1)
    cell = np.clip(np.floor(t).astype(int), 0, upper - 1)
    w = t - cell
    i, j, k = cell[..., 0], cell[..., 1], cell[..., 2]
    value = 0.0
    for a in (0, 1):
        for b in (0, 1):
            for c in (0, 1):
                value = value + ((w[..., 0] if a else 1 - w[..., 0]) * (w[..., 1] if b else 1 - w[..., 1])
                                 * (w[..., 2] if c else 1 - w[..., 2]) * data[i + a, j + b, k + c])
    return np.where(inside, value, np.nan)
"""
)

register(
    Exercise(
        id="02.sample_plane",
        function="sample_plane",
        signature="sample_plane(data, origin, spacing, point, normal, up, size, resolution) -> array (nu, nv)",
        points=4,
        summary="the trilinear value of the volume at every point of plane_points(...); NaN for points outside "
        "the volume's box",
        reference=_sample_reference,
        public_cases=_sample_cases,
        hidden_cases=_sample_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "world used as index",
                variant(
                    _SAMPLE_PLANE_NUMPY,
                    (
                        "    t = (plane_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)\n",
                        "    t = plane_points(point, normal, up, size, resolution)\n",
                    ),
                ),
                "the points are world coordinates: turn them into index coordinates (p - origin) / spacing "
                "before you look up the cell",
            ),
            Mistake(
                "origin ignored",
                variant(
                    _SAMPLE_PLANE_CORRECT,
                    ("(pts[a, b, d] - origin[d]) / spacing[d]", "pts[a, b, d] / spacing[d]"),
                ),
                hint="the origin is missing: the index coordinates are (p - origin) / spacing",
            ),
            Mistake(
                "multiplied by spacing",
                variant(
                    _SAMPLE_PLANE_CORRECT,
                    ("(pts[a, b, d] - origin[d]) / spacing[d]", "(pts[a, b, d] - origin[d]) * spacing[d]"),
                ),
                hint="divide by the spacing to go from world to index coordinates, do not multiply",
            ),
            Mistake(
                "nearest sample",
                variant(
                    _SAMPLE_PLANE_NUMPY,
                    (
                        "    cell = np.clip(np.floor(t).astype(int), 0, upper - 1)\n    w = t - cell\n    i, j, k = cell[..., 0], cell[..., 1], cell[..., 2]\n    value = 0.0\n    for a in (0, 1):\n        for b in (0, 1):\n            for c in (0, 1):\n                value = value + ((w[..., 0] if a else 1 - w[..., 0]) * (w[..., 1] if b else 1 - w[..., 1])\n                                 * (w[..., 2] if c else 1 - w[..., 2]) * data[i + a, j + b, k + c])\n    return np.where(inside, value, np.nan)\n",
                        "    idx = np.clip(np.rint(t).astype(int), 0, upper)\n    return np.where(inside, data[idx[..., 0], idx[..., 1], idx[..., 2]], np.nan)\n",
                    ),
                ),
                "that is the nearest sample's value; interpolate trilinearly between the 8 corners of the cell",
            ),
            Mistake(
                "outside clamped",
                variant(
                    _SAMPLE_PLANE_NUMPY,
                    ("    w = t - cell\n", "    w = np.clip(t - cell, 0, 1)\n"),
                    ("    return np.where(inside, value, np.nan)\n", "    return value\n"),
                ),
                "points outside the volume get the value of the nearest border sample: there is no data there, "
                "return NaN (np.nan) for them",
            ),
            Mistake(
                "zero outside",
                variant(
                    _SAMPLE_PLANE_NUMPY,
                    (
                        "    return np.where(inside, value, np.nan)\n",
                        "    return np.where(inside, value, 0.0)\n",
                    ),
                ),
                "outside the volume return NaN, not 0: 0 is a value, NaN says 'no data' (and is drawn blank)",
            ),
            Mistake(
                "axes reversed",
                # data read as data[z, y, x]: the x index lands on axis 2
                variant(
                    _SAMPLE_PLANE_CORRECT,
                    (
                        "    data = np.asarray(data, float)\n",
                        "    data = np.asarray(data, float).transpose(2, 1, 0)\n",
                    ),
                ),
                hint="data[i, j, k] has x along axis 0 and z along axis 2: index it with the x index first",
            ),
            Mistake(
                "cell not clamped",
                variant(
                    _SAMPLE_PLANE_NUMPY,
                    (
                        "    cell = np.clip(np.floor(t).astype(int), 0, upper - 1)\n",
                        "    cell = np.floor(t).astype(int)\n",
                    ),
                ),
                expect="cell index out of range",
            ),
            Mistake(
                "border counted as outside",
                variant(
                    _SAMPLE_PLANE_CORRECT,
                    ("t[d] < 0 or t[d] > data.shape[d] - 1", "t[d] <= 0 or t[d] >= data.shape[d] - 1"),
                ),
                "a point exactly on the border samples (index coordinate 0 or n - 1) is inside the box and "
                "gets a value; NaN is only for points outside",
            ),
        ],
        alternatives=[_SAMPLE_PLANE_CORRECT, _SAMPLE_PLANE_NUMPY],
        rules=[
            Rule(
                "the box is closed: a point on the border samples (index 0 or n - 1) gets a value",
                "the plane z = 0 on the border samples: inside, not NaN",
                mistake="border counted as outside",
            ),
            Rule(
                "NaN for points outside the box",
                "smooth noise, a plane partly outside the volume (NaN there)",
            ),
            Rule(
                "the cell is at most n - 2 per axis (a point on the last sample)",
                "smooth noise, a plane partly outside the volume (NaN there)",
                mistake="cell not clamped",
            ),
            Rule(
                "sample [i, j, k] at origin + (i, j, k) * spacing",
                "origin and spacing: world -> index",
                mistake="origin ignored",
            ),
            Rule(
                "data[i, j, k]: x along axis 0",
                "linear field, unit grid, plane z = 1.5",
                mistake="axes reversed",
            ),
        ],
        generic_hint="points = plane_points(...); t = (points - origin) / spacing; inside where 0 <= t <= n - 1 "
        "on every axis; the cell i = floor(t) clamped to at most n - 2; blend its 8 corners with "
        "the weights t - i, as in lesson 00",
        error_hints=[
            (
                "IndexError",
                "a point outside the volume (or on its last sample) gives a cell index out of "
                "range: mark outside points as NaN, clamp the cell to at most n - 2",
            )
        ],
        picture=_sample_picture,
    )
)

# ---------------------------------------------------------------------------------------------
# 02.place_contours — slice contours (2D, index coordinates) into 3D world coordinates
# ---------------------------------------------------------------------------------------------


def _place_reference(slice_lines, axis, origin, spacing):
    return [
        [
            slicing.slice_to_world(
                np.asarray(line, dtype=np.float64).reshape(-1, 2), axis, k, origin=origin, spacing=spacing
            )
            for line in lines
        ]
        for k, lines in enumerate(slice_lines)
    ]


def _compare_nested(rtol=1e-9, atol=1e-9):
    values = close(rtol=rtol, atol=atol, components="x y z")

    def compare(answer, expected, where="") -> Verdict:
        if isinstance(expected, list):
            if not isinstance(answer, list | tuple):
                return Verdict(False, f"{where or 'the answer'} must be a list, got {type(answer).__name__}")
            if len(answer) != len(expected):
                what = "slices" if not where else "polylines"
                return Verdict(
                    False,
                    f"{where or 'the answer'} has {len(answer)} entries, expected {len(expected)} "
                    f"(one per {what[:-1]})",
                )
            for index, (a, e) in enumerate(zip(answer, expected, strict=True)):
                inner = f"slice {index}" if not where else f"{where}, polyline {index}"
                verdict = compare(a, e, inner)
                if not verdict.ok:
                    return verdict
            return Verdict(True)
        verdict = values(answer, expected)
        return verdict if verdict.ok else Verdict(False, f"{where}: {verdict.message}")

    return lambda answer, expected: compare(answer, expected)


def _contour_case(name, volume, iso, axis):
    per_slice = slicing.slice_contours(volume, iso, axis)
    lines = [[np.asarray(line, dtype=np.float64) for line in lines] for lines in per_slice]
    return Case(name, (lines, int(axis), tuple(map(float, volume.origin)), tuple(map(float, volume.spacing))))


def _place_cases():
    from datasets_gen import metaballs, sphere

    ball = sphere(size=(9, 9, 9), radius=0.7)
    ball_unit = fields.Volume(ball.data)  # origin 0, spacing 1: index and world coordinates coincide
    blobs = metaballs(size=(10, 12, 8), n=3, seed=2)
    shifted = fields.Volume(blobs.data, origin=(-2.0, 1.0, 0.5), spacing=(0.5, 0.25, 0.75))
    return [
        _contour_case("sphere, unit grid, slices along z", ball_unit, 0.0, 2),
        _contour_case("sphere on [-1, 1]^3, slices along z", ball, 0.0, 2),
        _contour_case("metaballs, anisotropic grid, slices along z", shifted, 0.5, 2),
        _contour_case("metaballs, anisotropic grid, slices along x", shifted, 0.5, 0),
        _contour_case("metaballs, anisotropic grid, slices along y", shifted, 0.5, 1),
    ]


def _place_hidden(rng):
    from datasets_gen import metaballs

    cases = []
    for k in range(4):
        shape = tuple(int(n) for n in rng.integers(7, 12, size=3))
        blobs = metaballs(size=shape, n=3, seed=int(rng.integers(1 << 30)))
        vol = fields.Volume(
            blobs.data, origin=tuple(rng.uniform(-3, 3, size=3)), spacing=tuple(rng.uniform(0.2, 1.5, size=3))
        )
        cases.append(_contour_case(f"metaballs {shape}, axis {k % 3}", vol, 0.5, k % 3))
    return cases


_PLACE_CONTOURS_CORRECT = """
def place_contours(slice_lines, axis, origin, spacing):
    result = []
    for k, lines in enumerate(slice_lines):
        here = []
        for line in lines:
            line = np.asarray(line, float)
            cols = []
            m = 0
            for d in range(3):
                if d == axis:
                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))
                else:
                    cols.append(origin[d] + line[:, m] * spacing[d])
                    m += 1
            here.append(np.stack(cols, axis=1))
        result.append(here)
    return result
"""

register(
    Exercise(
        id="02.place_contours",
        function="place_contours",
        signature="place_contours(slice_lines, axis, origin, spacing) -> list (per slice) of lists of arrays (m, 3)",
        points=3,
        summary="slice_lines[k] holds the contour polylines (m, 2) of slice k along axis, in index coordinates of the "
        "two other axes (increasing order); return them as 3D world polylines, same nesting",
        reference=_place_reference,
        public_cases=_place_cases,
        hidden_cases=_place_hidden,
        compare=_compare_nested(),
        mistakes=[
            Mistake(
                "slice index, not world",
                variant(
                    _PLACE_CONTOURS_CORRECT,
                    (
                        "    result = []",
                        "    origin, spacing = np.asarray(origin, float), np.asarray(spacing, float)\n    others = [d for d in range(3) if d != axis]\n    out = []",
                    ),
                    ("here = []", "placed = []"),
                    (
                        "            cols = []\n            m = 0\n            for d in range(3):\n                if d == axis:\n                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))\n                else:\n                    cols.append(origin[d] + line[:, m] * spacing[d])\n                    m += 1\n            here.append(np.stack(cols, axis=1))\n        result.append(here)\n    return result",
                        "            xyz = np.empty((len(line), 3))\n            xyz[:, axis] = k\n            xyz[:, others] = origin[others] + line * spacing[others]\n            placed.append(xyz)\n        out.append(placed)\n    return out",
                    ),
                ),
                "the slice's own coordinate is its index k: it must be the world coordinate origin[axis] + "
                "k * spacing[axis]",
            ),
            Mistake(
                "in-plane left in index coordinates",
                variant(
                    _PLACE_CONTOURS_CORRECT,
                    (
                        "    result = []",
                        "    origin, spacing = np.asarray(origin, float), np.asarray(spacing, float)\n    others = [d for d in range(3) if d != axis]\n    out = []",
                    ),
                    ("here = []", "placed = []"),
                    (
                        "            cols = []\n            m = 0\n            for d in range(3):\n                if d == axis:\n                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))\n                else:\n                    cols.append(origin[d] + line[:, m] * spacing[d])\n                    m += 1\n            here.append(np.stack(cols, axis=1))\n        result.append(here)\n    return result",
                        "            xyz = np.empty((len(line), 3))\n            xyz[:, axis] = origin[axis] + k * spacing[axis]\n            xyz[:, others] = line\n            placed.append(xyz)\n        out.append(placed)\n    return out",
                    ),
                ),
                "the in-plane coordinates are grid indices: turn them into world coordinates too, origin[d] + "
                "p * spacing[d] for each of the two other axes d",
            ),
            Mistake(
                "slice coordinate always last",
                """
def place_contours(slice_lines, axis, origin, spacing):
    others = [d for d in range(3) if d != axis]
    return [[np.column_stack([origin[others[0]] + np.asarray(l)[:, 0] * spacing[others[0]],
                              origin[others[1]] + np.asarray(l)[:, 1] * spacing[others[1]],
                              np.full(len(l), origin[axis] + k * spacing[axis])]) for l in lines]
            for k, lines in enumerate(slice_lines)]
""",
                "the slice coordinate goes in position axis (0 for x, 1 for y, 2 for z), not always last; the "
                "two in-plane coordinates fill the other positions in increasing order",
            ),
            Mistake(
                "spacing of the first two axes",
                variant(_PLACE_CONTOURS_CORRECT, ("line[:, m] * spacing[d]", "line[:, m] * spacing[m]")),
                hint="the in-plane coordinates belong to the two axes other than axis: use their spacing (and "
                "origin), e.g. spacing[1] and spacing[2] for slices along x",
            ),
            Mistake(
                "in-plane axes swapped",
                variant(
                    _PLACE_CONTOURS_CORRECT,
                    (
                        "    result = []",
                        "    origin, spacing = np.asarray(origin, float), np.asarray(spacing, float)\n    others = [d for d in range(3) if d != axis]\n    out = []",
                    ),
                    ("here = []", "placed = []"),
                    (
                        "            cols = []\n            m = 0\n            for d in range(3):\n                if d == axis:\n                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))\n                else:\n                    cols.append(origin[d] + line[:, m] * spacing[d])\n                    m += 1\n            here.append(np.stack(cols, axis=1))\n        result.append(here)\n    return result",
                        "            xyz = np.empty((len(line), 3))\n            xyz[:, axis] = origin[axis] + k * spacing[axis]\n            xyz[:, others] = origin[others] + line[:, ::-1] * spacing[others]\n            placed.append(xyz)\n        out.append(placed)\n    return out",
                    ),
                ),
                "the two in-plane coordinates are swapped: the first belongs to the lower-numbered remaining "
                "axis (y for slices along x, x for slices along y or z)",
            ),
            Mistake(
                "flat list",
                variant(
                    _PLACE_CONTOURS_CORRECT,
                    (
                        "    result = []",
                        "    origin, spacing = np.asarray(origin, float), np.asarray(spacing, float)\n    others = [d for d in range(3) if d != axis]\n    out = []",
                    ),
                    ("here = []", "placed = []"),
                    (
                        "            cols = []\n            m = 0\n            for d in range(3):\n                if d == axis:\n                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))\n                else:\n                    cols.append(origin[d] + line[:, m] * spacing[d])\n                    m += 1\n            here.append(np.stack(cols, axis=1))\n        result.append(here)\n    return result",
                        "            xyz = np.empty((len(line), 3))\n            xyz[:, axis] = origin[axis] + k * spacing[axis]\n            xyz[:, others] = origin[others] + line * spacing[others]\n            placed.append(xyz)\n        out.extend(placed)\n    return out",
                    ),
                ),
                "keep the nesting: one list per slice (possibly empty), each holding that slice's polylines",
            ),
        ],
        alternatives=[_PLACE_CONTOURS_CORRECT],
        generic_hint="for slice k along axis: point (p, q) -> a 3D point whose coordinate axis is origin[axis] + k * "
        "spacing[axis] and whose other two coordinates (in increasing axis order) are origin[d] + p * "
        "spacing[d] and origin[e] + q * spacing[e]",
        rules=[
            Rule(
                "the slice coordinate goes on the slice axis (not always last)",
                "metaballs, anisotropic grid, slices along x",
                mistake="slice coordinate always last",
            ),
            Rule(
                "in-plane spacing of the two other axes",
                "metaballs, anisotropic grid, slices along y",
                mistake="spacing of the first two axes",
            ),
        ],
    )
)
