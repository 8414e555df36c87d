"""Lesson 00 — scalar fields: trilinear interpolation and central-difference gradients."""

from __future__ import annotations

import numpy as np

from ... import fields
from ..compare import close
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register
from . import lesson00_intro  # noqa: F401

# ---------------------------------------------------------------------------------------------
# 00.trilinear_cell — interpolate inside one cell from its 8 corner values
# ---------------------------------------------------------------------------------------------


def _trilinear_cell_reference(corners, u, v, w):
    corners = np.asarray(corners, dtype=np.float64)
    return fields.trilinear(fields.Volume(corners), np.array([u, v, w], dtype=np.float64))


def _blend(corners, wx, wy, wz):
    """sum over corners of corners[a, b, c] * wx[a] * wy[b] * wz[c]."""
    c = np.asarray(corners, dtype=np.float64)
    return float(np.einsum("abc,a,b,c->", c, np.asarray(wx), np.asarray(wy), np.asarray(wz)))


def _cell_cases():
    # A linear field f = 1 + 2x - y + 3z is reproduced exactly by trilinear interpolation.
    a, b, c = np.meshgrid([0.0, 1.0], [0.0, 1.0], [0.0, 1.0], indexing="ij")
    linear = 1 + 2 * a - b + 3 * c
    one_hot = np.zeros((2, 2, 2))
    one_hot[1, 0, 0] = 1.0  # only the corner at x=1, y=0, z=0 is set: isolates one weight
    saddle = np.array([[[0.0, 1.0], [1.0, 0.0]], [[1.0, 0.0], [0.0, 1.0]]])
    return [
        Case("linear field at (0.2, 0.5, 0.7)", (linear, 0.2, 0.5, 0.7)),
        Case("one corner set, point (0.3, 0.6, 0.1)", (one_hot, 0.3, 0.6, 0.1)),
        Case("at a corner (u, v, w) = (1, 1, 0)", (saddle * 3 + 1, 1.0, 1.0, 0.0)),
        Case("checkerboard corners, centre", (saddle, 0.5, 0.5, 0.5)),
        Case("asymmetric corners, (0.9, 0.2, 0.4)", (np.arange(8.0).reshape(2, 2, 2) ** 1.5, 0.9, 0.2, 0.4)),
    ]


def _cell_hidden(rng):
    cases = []
    for k in range(6):
        corners = rng.normal(size=(2, 2, 2)) * 10
        u, v, w = rng.uniform(0, 1, size=3)
        cases.append(Case(f"random cell {k}", (corners, float(u), float(v), float(w))))
    return cases


_TRILINEAR_CELL_CORRECT = """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    total = 0.0
    for a in (0, 1):
        for b in (0, 1):
            for cc in (0, 1):
                total += c[a, b, cc] * (u if a else 1 - u) * (v if b else 1 - v) * (w if cc else 1 - w)
    return total
"""

# One sum over the eight corners, as many students write it: the base of the mistakes below.
_TRILINEAR_BY_SUM = """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    return sum(c[a, b, d] * (u if a else 1 - u) * (v if b else 1 - v) * (w if d else 1 - w)
               for a in (0, 1) for b in (0, 1) for d in (0, 1))
"""
_WEIGHTS = "(u if a else 1 - u) * (v if b else 1 - v) * (w if d else 1 - w)"

register(
    Exercise(
        id="00.trilinear_cell",
        function="trilinear_cell",
        signature="trilinear_cell(corners, u, v, w) -> float",
        points=3,
        summary="value at local coordinates (u, v, w) in [0, 1]^3 of a cell whose corner values are "
        "corners[a, b, c] (corner at x = a, y = b, z = c)",
        reference=_trilinear_cell_reference,
        public_cases=_cell_cases,
        hidden_cases=_cell_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "weights swapped",
                variant(
                    _TRILINEAR_BY_SUM,
                    (_WEIGHTS, "(1 - u if a else u) * (1 - v if b else v) * (1 - w if d else w)"),
                ),
                "the weights are swapped: the corner at a = 1 gets weight u and the one at a = 0 gets "
                "1 - u (a corner's weight grows as the point moves toward it)",
            ),
            Mistake(
                "axes mixed up",
                variant(
                    _TRILINEAR_BY_SUM,
                    (_WEIGHTS, "(w if a else 1 - w) * (v if b else 1 - v) * (u if d else 1 - u)"),
                ),
                "u, v, w are applied to the wrong axes: u belongs to the first index of corners "
                "(x), v to the second (y), w to the third (z)",
            ),
            Mistake(
                "nearest corner",
                """
def trilinear_cell(corners, u, v, w):
    return float(np.asarray(corners)[int(round(u)), int(round(v)), int(round(w))])
""",
                "that is the value of the nearest corner; trilinear interpolation blends all eight corners",
            ),
            Mistake(
                "plain average",
                """
def trilinear_cell(corners, u, v, w):
    return float(np.asarray(corners).mean())
""",
                "that is the average of the corners; each corner's weight must depend on (u, v, w), "
                "e.g. (1 - u)(1 - v)(1 - w) for the corner at (0, 0, 0)",
            ),
            Mistake(
                "only along x",
                """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    return float((1 - u) * c[0, 0, 0] + u * c[1, 0, 0])
""",
                "you interpolated along x only; after blending along x, blend the results along y, then along z",
            ),
            Mistake(
                "no cross terms",
                """
def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    c0 = c[0, 0, 0]
    return float(c0 + u * (c[1, 0, 0] - c0) + v * (c[0, 1, 0] - c0) + w * (c[0, 0, 1] - c0))
""",
                "that is a linear function fitted to four corners; trilinear interpolation uses all eight, "
                "with product weights such as u (1 - v) w, so it has the cross terms uv, vw, uw and uvw",
            ),
        ],
        alternatives=[_TRILINEAR_CELL_CORRECT, _TRILINEAR_BY_SUM],
        generic_hint="write the value as a sum over the 8 corners of corners[a, b, c] times a weight that is "
        "u or 1 - u along x (and likewise v, w): the weights must sum to 1",
        rules=[
            Rule(
                "corners[a, b, c] is the corner at x = a, y = b, z = c (u along axis 0)",
                "linear field at (0.2, 0.5, 0.7)",
                mistake="axes mixed up",
            ),
            Rule(
                "weight u for the corner at a = 1, 1 - u at a = 0",
                "at a corner (u, v, w) = (1, 1, 0)",
                mistake="weights swapped",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 00.sample_trilinear — find the cell of a world point, then interpolate in it
# ---------------------------------------------------------------------------------------------


def _sample_reference(data, origin, spacing, point):
    vol = fields.Volume(np.asarray(data, dtype=np.float64), origin=origin, spacing=spacing)
    return fields.trilinear(vol, np.asarray(point, dtype=np.float64))


_CLAMP_HINT = (
    "a point on the last sample has floor(t) = n - 1, and there is no cell n - 1: clamp the cell "
    "index to at most n - 2 (its local coordinate is then 1)"
)


def _sample_cases():
    x, y, z = np.meshgrid(np.arange(4.0), np.arange(5.0), np.arange(3.0), indexing="ij")
    linear = 0.5 + x - 2 * y + 0.25 * z
    wavy = np.sin(x) * np.cos(0.7 * y) + z**2
    return [
        Case("linear field, unit grid", (linear, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (1.5, 2.25, 0.5))),
        Case("shifted origin", (wavy, (-1.0, 2.0, 0.5), (1.0, 1.0, 1.0), (0.2, 4.7, 1.9))),
        Case("anisotropic spacing", (wavy, (0.0, 0.0, 0.0), (0.5, 2.0, 0.25), (0.8, 5.5, 0.3))),
        Case("point on the last sample", (wavy, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (3.0, 4.0, 2.0))),
        Case("origin and spacing together", (linear, (10.0, -3.0, 1.0), (0.1, 0.5, 2.0), (10.15, -1.2, 4.5))),
    ]


def _sample_hidden(rng):
    from datasets_gen import smooth_noise

    cases = []
    for k in range(5):
        shape = tuple(int(n) for n in rng.integers(3, 9, size=3))
        data = np.asarray(
            smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.5).data, np.float64
        )
        origin = tuple(float(o) for o in rng.uniform(-5, 5, size=3))
        spacing = tuple(float(h) for h in rng.uniform(0.2, 3, size=3))
        frac = rng.uniform(0, 1, size=3) * (np.array(shape) - 1)
        point = tuple(float(o + f * h) for o, f, h in zip(origin, frac, spacing, strict=True))
        cases.append(Case(f"random grid {k}", (data, origin, spacing, point)))
    return cases


_SAMPLE_TRILINEAR_CORRECT = """
def sample_trilinear(data, origin, spacing, point):
    data = np.asarray(data, float)
    t = (np.asarray(point, float) - origin) / np.asarray(spacing, float)
    i = np.clip(np.floor(t).astype(int), 0, np.array(data.shape) - 2)
    u, v, w = t - i
    c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
    cx = c[0] * (1 - u) + c[1] * u
    cy = cx[0] * (1 - v) + cx[1] * v
    return float(cy[0] * (1 - w) + cy[1] * w)
"""

register(
    Exercise(
        id="00.sample_trilinear",
        function="sample_trilinear",
        signature="sample_trilinear(data, origin, spacing, point) -> float",
        points=3,
        summary="trilinear value of the field data (samples at origin + (i, j, k) * spacing) at a world point",
        reference=_sample_reference,
        public_cases=_sample_cases,
        hidden_cases=_sample_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "origin ignored",
                variant(
                    _SAMPLE_TRILINEAR_CORRECT,
                    ("(np.asarray(point, float) - origin)", "np.asarray(point, float)"),
                ),
                "the origin is ignored: the index coordinate is (point - origin) / spacing",
            ),
            Mistake(
                "multiplied by spacing",
                variant(_SAMPLE_TRILINEAR_CORRECT, (") / np.asarray(spacing", ") * np.asarray(spacing")),
                "divide by the spacing to go from world to index coordinates, do not multiply",
            ),
            Mistake(
                "spacing ignored",
                variant(_SAMPLE_TRILINEAR_CORRECT, (" / np.asarray(spacing, float)", "")),
                "the spacing is ignored: samples are spacing apart, so index = (point - origin) / spacing",
            ),
            Mistake(
                "nearest sample",
                """
def sample_trilinear(data, origin, spacing, point):
    t = (np.asarray(point, float) - origin) / np.asarray(spacing, float)
    return float(np.asarray(data)[tuple(np.rint(t).astype(int))])
""",
                "that is the nearest sample's value; interpolate between the 8 corners of the cell",
            ),
            Mistake(
                "no clamp at the last sample",
                variant(
                    _SAMPLE_TRILINEAR_CORRECT,
                    (
                        "    i = np.clip(np.floor(t).astype(int), 0, np.array(data.shape) - 2)\n",
                        "    i = np.floor(t).astype(int)\n",
                    ),
                ),
                expect="n - 2",
            ),
        ],
        alternatives=[_SAMPLE_TRILINEAR_CORRECT],
        generic_hint="compute the fractional index t = (point - origin) / spacing, the cell i = floor(t) "
        "(at most n - 2 on each axis), the local coordinates t - i, then interpolate in that cell",
        error_hints=[(words, _CLAMP_HINT) for words in ("index", "broadcast", "unpack")],
        rules=[
            Rule(
                "samples at origin + index * spacing: subtract the origin",
                "shifted origin",
                mistake="origin ignored",
            ),
            Rule(
                "divide by the spacing of each axis", "anisotropic spacing", mistake="multiplied by spacing"
            ),
            Rule(
                "a point on the last sample is inside (the last cell, weight 1)",
                "point on the last sample",
                mistake="no clamp at the last sample",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 00.central_gradient — the gradient of a sampled field by central differences
# ---------------------------------------------------------------------------------------------


def _gradient_reference(f, spacing):
    return fields.gradient(fields.Volume(np.asarray(f, dtype=np.float64), spacing=spacing))


def _gradient_cases():
    x, y, z = np.meshgrid(np.arange(5.0), np.arange(4.0), np.arange(6.0), indexing="ij")
    return [
        Case("linear field 2x - y + 0.5z, unit spacing", (2 * x - y + 0.5 * z, (1.0, 1.0, 1.0))),
        Case("quadratic x^2 + yz, unit spacing", (x**2 + y * z, (1.0, 1.0, 1.0))),
        Case("quadratic, spacing (0.5, 2, 1)", (x**2 + y * z, (0.5, 2.0, 1.0))),
        Case("sin(x) cos(y) + z^3, spacing 0.25", (np.sin(x) * np.cos(y) + z**3, (0.25, 0.25, 0.25))),
    ]


def _gradient_hidden(rng):
    from datasets_gen import smooth_noise

    cases = []
    for _ in range(4):
        shape = tuple(int(n) for n in rng.integers(3, 10, size=3))
        data = np.asarray(
            smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.5).data, np.float64
        )
        spacing = tuple(float(h) for h in rng.uniform(0.2, 3.0, size=3))
        cases.append(Case(f"smooth noise {shape}", (data, spacing)))
    return cases


def _gradient_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    answer = np.asarray(answer, dtype=np.float64)
    if answer.shape != np.shape(expected):
        return None
    error = np.abs(answer - expected)
    i, j, k, comp = np.unravel_index(int(np.argmax(error)), error.shape)
    name = ("df/dx", "df/dy", "df/dz")[comp]
    mine, ref = answer[:, :, k, comp], expected[:, :, k, comp]
    lo, hi = float(min(mine.min(), ref.min())), float(max(mine.max(), ref.max()))
    worst = float(np.abs(mine - ref).max()) or 1.0
    fig, axes = plt.subplots(1, 3, figsize=(9.5, 2.9), constrained_layout=True)
    panels = (
        (mine, f"yours: {name}", "viridis", lo, hi),
        (ref, f"reference: {name}", "viridis", lo, hi),
        (mine - ref, "yours - reference", "RdBu_r", -worst, worst),
    )
    for ax, (img, title, cmap, vmin, vmax) in zip(axes, panels, strict=True):
        im = ax.imshow(img.T, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax)
        ax.set_title(title)
        ax.set_xlabel("i (x)")
        ax.set_ylabel("j (y)")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle(
        f"{case.name}: slice k = {k}, where your {name} is furthest off (sample {(int(i), int(j), int(k))})"
    )
    return fig


_CENTRAL_GRADIENT_CORRECT = """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        g = np.moveaxis(out[..., a], a, 0)  # a view: writing g fills component a of out
        m = np.moveaxis(f, a, 0)
        g[1:-1] = (m[2:] - m[:-2]) / (2 * spacing[a])
        g[0] = (m[1] - m[0]) / spacing[a]
        g[-1] = (m[-1] - m[-2]) / spacing[a]
    return out
"""

register(
    Exercise(
        id="00.central_gradient",
        function="central_gradient",
        signature="central_gradient(f, spacing) -> array of shape f.shape + (3,)",
        points=4,
        summary="gradient of a 3D field: central differences inside, one-sided differences on the border",
        reference=_gradient_reference,
        public_cases=_gradient_cases,
        hidden_cases=_gradient_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="d/dx d/dy d/dz"),
        forbidden=("numpy.gradient",),
        mistakes=[
            Mistake(
                "no 1/2",
                variant(_CENTRAL_GRADIENT_CORRECT, ("/ (2 * spacing[a])", "/ spacing[a]")),
                "inside, divide the central difference f[i+1] - f[i-1] by 2h: it spans two spacings",
            ),
            Mistake(
                "forward everywhere",
                """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    out = np.zeros(f.shape + (3,))
    for a in range(3):
        d = np.diff(f, axis=a, append=np.take(f, [-1], axis=a)) / spacing[a]
        last = [slice(None)] * 3
        last[a] = -1
        before = [slice(None)] * 3
        before[a] = -2
        d[tuple(last)] = d[tuple(before)]
        out[..., a] = d
    return out
""",
                "you used one-sided differences everywhere; use central differences (f[i+1] - f[i-1]) / 2h "
                "inside and one-sided ones only on the first and last sample",
            ),
            Mistake(
                "periodic border",
                """
def central_gradient(f, spacing):
    f = np.asarray(f, float)
    return np.stack([(np.roll(f, -1, a) - np.roll(f, 1, a)) / (2 * spacing[a]) for a in range(3)], axis=-1)
""",
                "on the border the neighbour outside the grid does not exist (np.roll wraps around to the "
                "other side); use (f[1] - f[0]) / h and (f[n-1] - f[n-2]) / h there",
            ),
            Mistake(
                "spacing ignored",
                variant(
                    _CENTRAL_GRADIENT_CORRECT,
                    ("/ (2 * spacing[a])", "/ 2"),
                    ("(m[1] - m[0]) / spacing[a]", "m[1] - m[0]"),
                    ("(m[-1] - m[-2]) / spacing[a]", "m[-1] - m[-2]"),
                ),
                "divide by the spacing of each axis: spacing[0] for d/dx, spacing[1] for d/dy, spacing[2] for d/dz",
            ),
            Mistake(
                "border over 2h",
                variant(
                    _CENTRAL_GRADIENT_CORRECT,
                    ("(m[1] - m[0]) / spacing[a]", "(m[1] - m[0]) / (2 * spacing[a])"),
                    ("(m[-1] - m[-2]) / spacing[a]", "(m[-1] - m[-2]) / (2 * spacing[a])"),
                ),
                "inside you are right; on the border the one-sided difference spans ONE spacing: "
                "(f[1] - f[0]) / h, not / 2h",
            ),
            Mistake(
                "components in another order",
                variant(
                    _CENTRAL_GRADIENT_CORRECT,
                    ("np.moveaxis(out[..., a], a, 0)", "np.moveaxis(out[..., 2 - a], a, 0)"),
                ),
                "grad[..., a] must be the derivative along axis a (0: x, 1: y, 2: z): your components are in "
                "another order",
            ),
            Mistake(
                "second-order border",
                variant(
                    _CENTRAL_GRADIENT_CORRECT,
                    ("(m[1] - m[0]) / spacing[a]", "(-3 * m[0] + 4 * m[1] - m[2]) / (2 * spacing[a])"),
                    ("(m[-1] - m[-2]) / spacing[a]", "(3 * m[-1] - 4 * m[-2] + m[-3]) / (2 * spacing[a])"),
                ),
                "inside you are right; on the border use the simple one-sided difference (f[1] - f[0]) / h, "
                "not a second-order formula",
            ),
            Mistake(
                "np.gradient",
                """
def central_gradient(f, spacing):
    return np.stack(np.gradient(np.asarray(f, float), *spacing), axis=-1)
""",
                expect="ready-made version",
            ),
        ],
        alternatives=[_CENTRAL_GRADIENT_CORRECT],
        generic_hint="component a of the answer is the derivative along axis a of f; check the interior with "
        "a linear field first: its gradient is the same constant everywhere",
        picture=_gradient_picture,
        rules=[
            Rule(
                "divide by the spacing of each axis",
                "quadratic, spacing (0.5, 2, 1)",
                mistake="spacing ignored",
            ),
            Rule(
                "central differences inside, one-sided on the border",
                "quadratic x^2 + yz, unit spacing",
                mistake="forward everywhere",
            ),
            Rule(
                "the border uses the simple one-sided difference (f1 - f0) / h",
                "quadratic x^2 + yz, unit spacing",
                mistake="second-order border",
            ),
            Rule(
                "grad[..., a] is the derivative along axis a (0: x, 1: y, 2: z)",
                "linear field 2x - y + 0.5z, unit spacing",
                mistake="components in another order",
            ),
        ],
    )
)
