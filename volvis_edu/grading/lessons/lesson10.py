"""Lesson 10 — transfer functions and shading: classify, light, emphasise boundaries."""

from __future__ import annotations

import numpy as np

from ...rendering import TransferFunction
from ...rendering.shading import blinn_phong
from ..compare import close
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 10.apply_transfer_function — classification: value -> (r, g, b, alpha)
# ---------------------------------------------------------------------------------------------


def _apply_reference(values, opacity_points, color_points):
    return TransferFunction(opacity_points, color_points)(np.asarray(values, dtype=np.float64))


def _phantom_values(n: int, seed: int):
    from datasets_gen import head_phantom

    data = head_phantom(size=24, seed=seed).data.ravel()
    rng = np.random.default_rng(seed)
    # Sample values between voxels too: a ray's samples are interpolated, not integers.
    picks = data[rng.integers(0, data.size, size=n)].astype(float)
    return picks + rng.uniform(-2, 2, size=n) * (picks > 0)


def _apply_cases():
    ramp_opacity = np.array([[0.0, 0.0], [1.0, 1.0]])
    grey = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
    # The lecture's CT transfer function (air 0, muscle 30-100, blood 130, bone 255), as control points.
    ct = TransferFunction.ct_example()
    return [
        Case("a ramp from 0 to 1", (np.array([0.0, 0.25, 0.5, 1.0]), ramp_opacity, grey)),
        Case("values beyond the ends keep the end values", (np.array([-3.0, 0.5, 7.0]), ramp_opacity, grey)),
        Case(
            "the lecture's CT function at the tissues' values",
            (
                np.array([0.0, 15.0, 30.0, 65.0, 115.0, 130.0, 200.0, 255.0]),
                ct.opacity_points,
                ct.color_points,
            ),
        ),
        Case(
            "the CT function on phantom samples", (_phantom_values(40, 0), ct.opacity_points, ct.color_points)
        ),
        Case(
            "opacity and colour with different control values",
            (
                np.linspace(-1, 11, 13),
                np.array([[0.0, 0.1], [4.0, 0.9], [10.0, 0.3]]),
                np.array([[2.0, 1.0, 0.0, 0.0], [6.0, 0.0, 1.0, 0.0], [8.0, 0.0, 0.0, 1.0]]),
            ),
        ),
    ]


def _apply_hidden(rng):
    cases = []
    for k in range(3):
        n_o, n_c = int(rng.integers(2, 6)), int(rng.integers(2, 6))
        xo = np.sort(rng.choice(np.arange(0, 256), size=n_o, replace=False)).astype(float)
        xc = np.sort(rng.choice(np.arange(0, 256), size=n_c, replace=False)).astype(float)
        opacity = np.column_stack([xo, rng.uniform(0, 1, n_o)])
        color = np.column_stack([xc, rng.uniform(0, 1, (n_c, 3))])
        cases.append(
            Case(f"random function {k}", (_phantom_values(30, int(rng.integers(1 << 20))), opacity, color))
        )
    return cases


_APPLY_TRANSFER_FUNCTION_CORRECT = """
def apply_transfer_function(values, opacity_points, color_points):
    values = np.asarray(values, dtype=float)
    out = np.zeros((len(values), 4))
    for n, v in enumerate(values):
        for column, (points, first) in enumerate([(color_points, 1), (color_points, 2), (color_points, 3),
                                                  (opacity_points, 1)]):
            xs = [p[0] for p in points]
            ys = [p[first] for p in points]
            if v <= xs[0]:
                out[n, column] = ys[0]
            elif v >= xs[-1]:
                out[n, column] = ys[-1]
            else:
                k = next(i for i in range(len(xs) - 1) if xs[i] <= v <= xs[i + 1])
                f = (v - xs[k]) / (xs[k + 1] - xs[k])
                out[n, column] = ys[k] + f * (ys[k + 1] - ys[k])
    return out
"""

register(
    Exercise(
        id="10.apply_transfer_function",
        function="apply_transfer_function",
        signature="apply_transfer_function(values, opacity_points, color_points) -> array (n, 4)",
        points=3,
        summary="classify sample values with a piecewise-linear transfer function: opacity_points rows "
        "(value, alpha), color_points rows (value, r, g, b); return rows (r, g, b, alpha), not premultiplied",
        reference=_apply_reference,
        public_cases=_apply_cases,
        hidden_cases=_apply_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="r g b alpha"),
        mistakes=[
            Mistake(
                "nearest control point",
                """
def apply_transfer_function(values, opacity_points, color_points):
    op, cp = np.asarray(opacity_points, float), np.asarray(color_points, float)
    out = []
    for v in values:
        a = op[np.argmin(np.abs(op[:, 0] - v)), 1]
        c = cp[np.argmin(np.abs(cp[:, 0] - v)), 1:]
        out.append([*c, a])
    return np.array(out)
""",
                "that is the nearest control point's value (a step function); interpolate linearly "
                "between the two control points around each value",
            ),
            Mistake(
                "extrapolated beyond the ends",
                """
def apply_transfer_function(values, opacity_points, color_points):
    def lerp(points, col, v):
        points = np.asarray(points, float)
        k = min(max(np.searchsorted(points[:, 0], v) - 1, 0), len(points) - 2)
        f = (v - points[k, 0]) / (points[k + 1, 0] - points[k, 0])
        return points[k, col] + f * (points[k + 1, col] - points[k, col])
    return np.array([[lerp(color_points, 1, v), lerp(color_points, 2, v), lerp(color_points, 3, v),
                      lerp(opacity_points, 1, v)] for v in values])
""",
                "beyond the first and last control points keep the end values (clamp), do not continue the "
                "end segments' slopes",
            ),
            Mistake(
                "colour premultiplied",
                """
def apply_transfer_function(values, opacity_points, color_points):
    op, cp = np.asarray(opacity_points, float), np.asarray(color_points, float)
    a = np.interp(values, op[:, 0], op[:, 1])
    rgb = np.stack([np.interp(values, cp[:, 0], cp[:, c]) for c in (1, 2, 3)], axis=1)
    return np.column_stack([rgb * a[:, None], a])
""",
                "return the colour itself, not multiplied by alpha: premultiplying is the compositing step's job",
            ),
            Mistake(
                "colour on the opacity's values",
                """
def apply_transfer_function(values, opacity_points, color_points):
    op, cp = np.asarray(opacity_points, float), np.asarray(color_points, float)
    alpha = np.interp(values, op[:, 0], op[:, 1])
    xs = np.linspace(op[0, 0], op[-1, 0], len(cp))  # the colours spread over the opacity's range
    return np.column_stack([np.interp(values, xs, cp[:, c]) for c in (1, 2, 3)] + [alpha])
""",
                hint="opacity and colour have their own control values: interpolate the colour at "
                "color_points[:, 0], the opacity at opacity_points[:, 0]",
            ),
        ],
        alternatives=[_APPLY_TRANSFER_FUNCTION_CORRECT],
        generic_hint="np.interp(values, points[:, 0], points[:, column]) interpolates linearly and keeps the end "
        "values beyond the ends; do it for alpha and for each colour component",
        forbidden=(),
        rules=[
            Rule(
                "values beyond the ends keep the end values",
                "values beyond the ends keep the end values",
                mistake="extrapolated beyond the ends",
            ),
            Rule(
                "colour and opacity have their own control values",
                "opacity and colour with different control values",
                mistake="colour on the opacity's values",
            ),
            Rule("colour not premultiplied", "a ramp from 0 to 1", mistake="colour premultiplied"),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 10.shade_sample — Blinn-Phong from the gradient
# ---------------------------------------------------------------------------------------------


def _shade_reference(color, gradient, light, view, ambient, diffuse, specular, shininess):
    return blinn_phong(color, gradient, light, view, ambient=ambient, diffuse=diffuse, specular=specular,
                       shininess=shininess)  # fmt: skip


def _shade_cases():
    rng = np.random.default_rng(10)
    # Normals from the phantom's gradient at voxels on the skull (a real boundary).
    from datasets_gen import head_phantom

    from ...fields import gradient

    head = head_phantom(size=24, seed=0)
    g = gradient(head)
    skull = np.argwhere((head.data > 150) & (np.linalg.norm(g, axis=-1) > 1000))
    i, j, k = skull[len(skull) // 3]
    common = (0.2, 0.7, 0.4, 12.0)
    return [
        Case(
            "surface facing the eye, headlight",
            ([1.0, 0.5, 0.2], [0.0, 0.0, 2.0], [0, 0, -1.0], [0, 0, -1.0], *common),
        ),
        Case(
            "light from the side at 60 degrees",
            ([0.9, 0.9, 0.9], [0.0, 0.0, 1.0], [np.sqrt(3), 0, -1.0], [0, 0, -1.0], *common),
        ),
        Case(
            "surface turned away from the light",
            ([0.3, 0.8, 0.3], [0.0, 0.0, 1.0], [0.0, 0.2, 1.0], [0, 0, -1.0], *common),
        ),
        Case(
            "a highlight off-centre",
            ([0.5, 0.5, 1.0], [0.3, -0.2, 1.5], [1.0, 1.0, -2.0], [-1.0, 0.0, -2.0], 0.1, 0.6, 0.8, 30.0),
        ),
        Case(
            "the phantom's skull, random light",
            ([0.92, 0.9, 0.84], g[i, j, k], rng.normal(size=3), rng.normal(size=3), *common),
        ),
    ]


def _shade_hidden(rng):
    cases = []
    for k in range(5):
        cases.append(
            Case(
                f"random sample {k}",
                (
                    rng.uniform(0, 1, 3),
                    rng.normal(size=3) * rng.uniform(0.1, 50),
                    rng.normal(size=3),
                    rng.normal(size=3),
                    float(rng.uniform(0, 0.4)),
                    float(rng.uniform(0.3, 1)),
                    float(rng.uniform(0, 1)),
                    float(rng.uniform(2, 40)),
                ),
            )
        )
    return cases


_SHADE_SAMPLE_CORRECT = """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    g = np.asarray(gradient, float)
    n = -g / math.sqrt(g @ g)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    h = (l + v) / np.linalg.norm(l + v)
    spec = specular * max(n @ h, 0.0) ** shininess
    return np.asarray(color, float) * (ambient + diffuse * max(n @ l, 0.0)) + spec
"""

register(
    Exercise(
        id="10.shade_sample",
        function="shade_sample",
        signature="shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess) -> array (3,)",
        points=3,
        summary="Blinn-Phong shading of one sample: normal n = -gradient / |gradient|, unit vectors toward "
        "the light and the eye, half vector h; color * (ambient + diffuse max(n.l, 0)) + specular max(n.h, 0)^shininess",
        reference=_shade_reference,
        public_cases=_shade_cases,
        hidden_cases=_shade_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="r g b"),
        mistakes=[
            Mistake(
                "normal along +gradient",
                variant(_SHADE_SAMPLE_CORRECT, ("n = -g / math.sqrt(g @ g)", "n = g / math.sqrt(g @ g)")),
                "your normal points the wrong way: the gradient points INTO dense material (toward higher "
                "values), the surface's outward normal is -gradient / |gradient|",
            ),
            Mistake(
                "gradient not normalised",
                variant(_SHADE_SAMPLE_CORRECT, ("n = -g / math.sqrt(g @ g)", "n = -g")),
                "normalise the normal: n = -gradient / |gradient| has length 1, whatever the gradient's size",
            ),
            Mistake(
                "Phong's reflection vector",
                variant(
                    _SHADE_SAMPLE_CORRECT,
                    ("h = (l + v) / np.linalg.norm(l + v)", "r = 2 * (n @ l) * n - l"),
                    ("max(n @ h, 0.0)", "max(r @ v, 0.0)"),
                ),
                "this is Phong's r . v highlight; Blinn-Phong uses the half vector h = (l + v) / |l + v| and n . h",
            ),
            Mistake(
                "no clamp on n . l",
                variant(_SHADE_SAMPLE_CORRECT, ("diffuse * max(n @ l, 0.0)", "diffuse * (n @ l)")),
                "a surface turned away from the light gets no diffuse light: use max(n . l, 0), not a negative amount",
            ),
            Mistake(
                "coloured highlight",
                variant(_SHADE_SAMPLE_CORRECT, ("max(n @ l, 0.0)) + spec", "max(n @ l, 0.0) + spec)")),
                "the highlight is the light's colour (white): add specular * max(n . h, 0)^shininess to every "
                "component, not multiplied by the sample's colour",
            ),
        ],
        alternatives=[_SHADE_SAMPLE_CORRECT],
        generic_hint="normalise light and view too; n = -g / |g|; h = (l + v) / |l + v|; "
        "color * (ambient + diffuse * max(n.l, 0)) + specular * max(n.h, 0) ** shininess",
        rules=[
            Rule(
                "the diffuse term is clamped: max(0, n . l)",
                "surface turned away from the light",
                mistake="no clamp on n . l",
            ),
            Rule(
                "Blinn's half vector, not Phong's reflection vector",
                "a highlight off-centre",
                mistake="Phong's reflection vector",
            ),
            Rule(
                "the normal is -gradient / |gradient|",
                "surface facing the eye, headlight",
                mistake="normal along +gradient",
            ),
            Rule(
                "the normal has length 1 whatever |gradient|",
                "surface facing the eye, headlight",
                mistake="gradient not normalised",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 10.gradient_opacity — make homogeneous regions transparent, keep boundaries
# ---------------------------------------------------------------------------------------------


def _gradient_opacity_reference(alphas, gradients, g_low, g_high):
    tf = TransferFunction([(0.0, 1.0)], gradient_opacity=[(g_low, 0.0), (g_high, 1.0)])
    magnitude = np.linalg.norm(np.asarray(gradients, dtype=np.float64), axis=-1)
    return np.asarray(alphas, dtype=np.float64) * tf.gradient_factor(magnitude)


def _phantom_gradients(n: int, seed: int):
    from datasets_gen import head_phantom

    from ...fields import gradient

    head = head_phantom(size=24, seed=seed)
    g = gradient(head).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(g), size=n)
    alphas = TransferFunction.ct_example().opacity(head.data.ravel()[picks])
    return alphas, g[picks]


def _gradient_cases():
    g = np.array([[0.0, 0, 0], [3.0, 4.0, 0], [0, 0, 10.0], [1.0, 1.0, 1.0], [0, -30.0, 40.0]])
    return [
        Case("gradients of length 0, 5, 10, sqrt 3 and 50", (np.full(5, 0.8), g, 2.0, 20.0)),
        Case("all below the low end", (np.array([0.5, 1.0]), np.array([[0.1, 0, 0], [0, 0.2, 0]]), 1.0, 2.0)),
        Case(
            "all above the high end",
            (np.array([0.3, 0.6]), np.array([[50.0, 0, 0], [0, -80.0, 0]]), 1.0, 2.0),
        ),
        Case("phantom samples (CT opacities)", (*_phantom_gradients(30, 0), 300.0, 3000.0)),
    ]


def _gradient_hidden(rng):
    cases = []
    for k in range(3):
        lo = float(rng.uniform(0, 500))
        cases.append(
            Case(
                f"phantom samples {k}",
                (*_phantom_gradients(25, int(rng.integers(1 << 20))), lo, lo + float(rng.uniform(100, 3000))),
            )
        )
    return cases


_GRADIENT_OPACITY_CORRECT = """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.sqrt((np.asarray(gradients, float) ** 2).sum(axis=1))
    factor = np.minimum(np.maximum((m - g_low) / (g_high - g_low), 0.0), 1.0)
    return np.asarray(alphas, float) * factor
"""

register(
    Exercise(
        id="10.gradient_opacity",
        function="gradient_opacity",
        signature="gradient_opacity(alphas, gradients, g_low, g_high) -> array (n,)",
        points=2,
        summary="scale each opacity by a factor of the gradient magnitude |g| that is 0 up to g_low, rises "
        "linearly to 1 at g_high and stays 1 beyond",
        reference=_gradient_opacity_reference,
        public_cases=_gradient_cases,
        hidden_cases=_gradient_hidden,
        compare=close(rtol=1e-9, atol=1e-12),
        mistakes=[
            Mistake(
                "squared magnitude",
                """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = (np.asarray(gradients) ** 2).sum(axis=1)
    return np.asarray(alphas) * np.clip((m - g_low) / (g_high - g_low), 0, 1)
""",
                "the magnitude is the length sqrt(gx^2 + gy^2 + gz^2), not its square",
            ),
            Mistake(
                "no clamp",
                """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.linalg.norm(gradients, axis=1)
    return np.asarray(alphas) * (m - g_low) / (g_high - g_low)
""",
                "the factor stays between 0 and 1: clip (|g| - g_low) / (g_high - g_low) to [0, 1]",
            ),
            Mistake(
                "factor replaces the opacity",
                """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.linalg.norm(gradients, axis=1)
    return np.clip((m - g_low) / (g_high - g_low), 0, 1)
""",
                "multiply the sample's opacity by the factor: a transparent sample must stay transparent "
                "even on a strong boundary",
            ),
            Mistake(
                "sum of components",
                variant(
                    _GRADIENT_OPACITY_CORRECT,
                    (
                        "    m = np.sqrt((np.asarray(gradients, float) ** 2).sum(axis=1))\n",
                        "    m = np.abs(np.asarray(gradients, float)).sum(axis=1)\n",
                    ),
                ),
                "the magnitude is the Euclidean length sqrt(gx^2 + gy^2 + gz^2), not |gx| + |gy| + |gz|",
            ),
        ],
        alternatives=[_GRADIENT_OPACITY_CORRECT],
        generic_hint="m = np.linalg.norm(gradients, axis=1); factor = np.clip((m - g_low) / (g_high - g_low), 0, 1); "
        "return alphas * factor",
        rules=[
            Rule(
                "|g| is the Euclidean length",
                "gradients of length 0, 5, 10, sqrt 3 and 50",
                mistake="sum of components",
            ),
            Rule(
                "the factor multiplies the opacity",
                "all above the high end",
                mistake="factor replaces the opacity",
            ),
        ],
    )
)
