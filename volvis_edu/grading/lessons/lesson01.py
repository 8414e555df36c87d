"""Lesson 01 — colour mapping and height fields: a colour table, a banded map, a height-field mesh."""

from __future__ import annotations

import numpy as np

from ... import colour, heightfield
from ..compare import Verdict, close
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 01.apply_colour_table — scalars -> RGB through a piecewise-linear table
# ---------------------------------------------------------------------------------------------


def _table_reference(values, vmin, vmax, positions, colours):
    return colour.map_colours(values, (positions, colours), vmin=vmin, vmax=vmax)


_ORANGE = ([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
_DIVERGING = ([0.0, 0.3, 1.0], [[0.2, 0.3, 0.9], [0.95, 0.95, 0.95], [0.8, 0.1, 0.1]])
_FOUR = ([0.0, 0.2, 0.5, 1.0], [[0.0, 0.0, 0.3], [0.1, 0.6, 0.9], [0.9, 0.9, 0.2], [1.0, 0.2, 0.0]])


def _table_cases():
    a = np.array
    return [
        Case("two colours, values inside [vmin, vmax]", (a([0.0, 2.5, 5.0, 7.5, 10.0]), 0.0, 10.0, *_ORANGE)),
        Case(
            "vmin = 100: normalise by (v - vmin) / (vmax - vmin)",
            (a([100.0, 110.0, 130.0, 150.0]), 100.0, 150.0, *_ORANGE),
        ),
        Case(
            "three colours at uneven positions 0, 0.3, 1",
            (a([-1.0, -0.7, -0.4, 0.0, 0.5, 1.0]), -1.0, 1.0, *_DIVERGING),
        ),
        Case(
            "values outside [vmin, vmax] take the end colours",
            (a([-5.0, -0.1, 0.4, 1.3, 8.0]), 0.0, 1.0, *_FOUR),
        ),
        Case("a 2D array of values", (a([[2.0, 3.0, 4.0], [5.0, 6.0, 7.0]]), 2.5, 6.5, *_FOUR)),
    ]


def _random_table(rng):
    k = int(rng.integers(3, 7))
    inner = np.sort(rng.uniform(0.1, 0.9, size=k - 2))
    positions = np.concatenate([[0.0], inner, [1.0]])
    return positions, rng.uniform(0, 1, size=(k, 3))


def _table_hidden(rng):
    cases = []
    for k in range(5):
        positions, colours = _random_table(rng)
        vmin = float(rng.uniform(-50, 50))
        vmax = vmin + float(rng.uniform(1, 80))
        span = vmax - vmin
        values = rng.uniform(vmin - 0.3 * span, vmax + 0.3 * span, size=(3, 7))
        cases.append(
            Case(f"random table {k} ({len(positions)} colours)", (values, vmin, vmax, positions, colours))
        )
    return cases


def _strip_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    answer = np.asarray(answer, dtype=np.float64)
    if answer.shape != np.shape(expected):
        return None
    values = np.asarray(case.args[0], dtype=np.float64).ravel()
    order = np.argsort(values)
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 2.4), sharex=True, constrained_layout=True)
    for ax, rgb, title in ((axes[0], answer, "yours"), (axes[1], expected, "expected")):
        ax.imshow(
            np.clip(rgb.reshape(-1, 3)[order][None], 0, 1),
            aspect="auto",
            extent=(-0.5, len(values) - 0.5, 0, 1),
        )
        ax.set_yticks([])
        ax.set_ylabel(title, rotation=0, ha="right", va="center")
    axes[1].set_xticks(range(len(values)), [f"{v:.3g}" for v in values[order]], rotation=60, fontsize=7)
    axes[1].set_xlabel("value (sorted)")
    fig.suptitle(f"{case.name}: colour of each value")
    return fig


_APPLY_COLOUR_TABLE_CORRECT = """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values = np.asarray(values, float)
    out = np.zeros(values.shape + (3,))
    for index in np.ndindex(values.shape):
        t = (values[index] - vmin) / (vmax - vmin)
        t = min(max(t, 0.0), 1.0)
        k = 0
        while k < len(positions) - 2 and t > positions[k + 1]:
            k += 1
        w = (t - positions[k]) / (positions[k + 1] - positions[k])
        out[index] = [(1 - w) * colours[k][c] + w * colours[k + 1][c] for c in range(3)]
    return out
"""

register(
    Exercise(
        id="01.apply_colour_table",
        function="apply_colour_table",
        signature="apply_colour_table(values, vmin, vmax, positions, colours) -> array values.shape + (3,)",
        points=3,
        summary="normalise t = (v - vmin) / (vmax - vmin), clamp to [0, 1], interpolate the colour linearly "
        "between the control points (positions[k], colours[k]) around t",
        reference=_table_reference,
        public_cases=_table_cases,
        hidden_cases=_table_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="R G B"),
        forbidden=("numpy.interp",),
        mistakes=[
            Mistake(
                "no clamping",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)
    t = (values - vmin) / (vmax - vmin)

    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * (1 - w)[..., None] + colours[k + 1] * w[..., None]
""",
                "values below vmin or above vmax must take the first or last colour: clamp t to [0, 1] "
                "before the lookup (otherwise the end segments are extrapolated into colours that are "
                "not in the table)",
            ),
            Mistake(
                "divided by vmax",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)
    t = np.clip(values / vmax, 0, 1)

    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * (1 - w)[..., None] + colours[k + 1] * w[..., None]
""",
                "t = v / vmax is only right when vmin = 0: normalise with t = (v - vmin) / (vmax - vmin)",
            ),
            Mistake(
                "vmin not subtracted",
                variant(
                    _APPLY_COLOUR_TABLE_CORRECT,
                    (
                        "        t = (values[index] - vmin) / (vmax - vmin)\n",
                        "        t = values[index] / (vmax - vmin)\n",
                    ),
                ),
                "you divided by the range but did not subtract vmin first: t = (v - vmin) / (vmax - vmin)",
            ),
            Mistake(
                "data range",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)
    t = (values - values.min()) / (values.max() - values.min())

    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * (1 - w)[..., None] + colours[k + 1] * w[..., None]
""",
                "you normalised with the data's own minimum and maximum; use the vmin and vmax you are "
                "given (a colour bar must mean the same in every picture)",
            ),
            Mistake(
                "nearest control point",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)

    t = np.clip((values - vmin) / (vmax - vmin), 0, 1)
    return colours[np.abs(t[..., None] - positions).argmin(axis=-1)]
""",
                "that is the colour of the nearest control point; interpolate linearly between the two "
                "control points on either side of t",
            ),
            Mistake(
                "weights swapped",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)

    t = np.clip((values - vmin) / (vmax - vmin), 0, 1)
    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * w[..., None] + colours[k + 1] * (1 - w)[..., None]
""",
                "the blend weights are swapped: at t = positions[k] the colour must be colours[k], so "
                "colours[k] gets the weight 1 - w and colours[k + 1] gets w, w = (t - p_k) / (p_{k+1} - p_k)",
            ),
            Mistake(
                "positions ignored",
                variant(
                    _APPLY_COLOUR_TABLE_CORRECT,
                    (
                        "    values = np.asarray(values, float)\n    out = np.zeros(values.shape + (3,))\n    for index in np.ndindex(values.shape):\n        t = (values[index] - vmin) / (vmax - vmin)\n        t = min(max(t, 0.0), 1.0)\n        k = 0\n        while k < len(positions) - 2 and t > positions[k + 1]:\n            k += 1\n        w = (t - positions[k]) / (positions[k + 1] - positions[k])\n        out[index] = [(1 - w) * colours[k][c] + w * colours[k + 1][c] for c in range(3)]\n    return out",
                        "    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)\n\n    t = np.clip((values - vmin) / (vmax - vmin), 0, 1) * (len(colours) - 1)\n    k = np.minimum(np.floor(t).astype(int), len(colours) - 2)\n    w = (t - k)[..., None]\n    return colours[k] * (1 - w) + colours[k + 1] * w",
                    ),
                ),
                "you spaced the control points equally; they sit at the given positions (find the segment "
                "with positions[k] <= t <= positions[k + 1], e.g. with np.searchsorted)",
            ),
            Mistake(
                "np.interp",
                """
def apply_colour_table(values, vmin, vmax, positions, colours):
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    return np.stack([np.interp(t, positions, np.asarray(colours)[:, c]) for c in range(3)], axis=-1)
""",
                expect="np.interp is switched off",
            ),
        ],
        alternatives=[_APPLY_COLOUR_TABLE_CORRECT],
        generic_hint="work per value: t = clip((v - vmin) / (vmax - vmin), 0, 1); find k with positions[k] <= t "
        "<= positions[k + 1]; w = (t - positions[k]) / (positions[k + 1] - positions[k]); "
        "colour = (1 - w) colours[k] + w colours[k + 1]",
        error_hints=[
            (
                "switched off while grading",
                "np.interp is switched off for this exercise: find the segment of each t yourself "
                "(np.searchsorted helps) and blend its two colours",
            )
        ],
        picture=_strip_picture,
        rules=[
            Rule(
                "values outside [vmin, vmax] clamp to the end colours",
                "values outside [vmin, vmax] take the end colours",
                mistake="no clamping",
            ),
            Rule(
                "t = (v - vmin) / (vmax - vmin)",
                "vmin = 100: normalise by (v - vmin) / (vmax - vmin)",
                mistake="vmin not subtracted",
            ),
            Rule(
                "control points at uneven positions",
                "three colours at uneven positions 0, 0.3, 1",
                mistake="positions ignored",
            ),
            Rule(
                "[vmin, vmax] as given, not the data's range",
                "values outside [vmin, vmax] take the end colours",
                mistake="data range",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 01.banded_colours — n equal bands, one colour each
# ---------------------------------------------------------------------------------------------


def _banded_reference(values, vmin, vmax, n_bands, positions, colours):
    return colour.banded_colours(values, (positions, colours), n_bands, vmin=vmin, vmax=vmax)


def _banded_cases():
    a = np.array
    ramp = np.linspace(0.0, 1.0, 21)
    return [
        Case(
            "4 bands over [0, 1], black-orange table, values on the band edges too",
            (ramp, 0.0, 1.0, 4, *_ORANGE),
        ),
        Case(
            "5 bands over [-2, 3], three-colour table",
            (a([-2.0, -1.2, -0.9, 0.5, 1.1, 2.2, 2.9, 3.0]), -2.0, 3.0, 5, *_DIVERGING),
        ),
        Case(
            "2 bands: below and above the middle", (a([10.0, 12.0, 14.9, 15.1, 20.0]), 10.0, 20.0, 2, *_FOUR)
        ),
        Case(
            "values outside the range fall in the end bands",
            (a([-10.0, -0.01, 0.55, 1.01, 50.0]), 0.0, 1.0, 3, *_FOUR),
        ),
        Case("7 bands on a 2D array", (a([[0.1, 0.9, 1.6], [2.4, 3.3, 3.95]]), 0.0, 4.0, 7, *_FOUR)),
    ]


def _banded_hidden(rng):
    cases = []
    for _k in range(5):
        positions, colours = _random_table(rng)
        n = int(rng.integers(2, 12))
        vmin = float(rng.uniform(-20, 20))
        vmax = vmin + float(rng.uniform(1, 40))
        values = rng.uniform(vmin - 2, vmax + 2, size=25)
        # Stay clear of the band edges: which side of an edge a value lands on must not depend on
        # how the arithmetic rounds.
        edges = np.linspace(vmin, vmax, n + 1)
        far = np.abs(values[:, None] - edges[None, :]).min(axis=1) > 1e-6 * (vmax - vmin)
        values = np.append(values[far], vmax)
        cases.append(Case(f"random: {n} bands", (values, vmin, vmax, n, positions, colours)))
    return cases


_BANDED_COLOURS_CORRECT = (
    _APPLY_COLOUR_TABLE_CORRECT
    + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    values = np.asarray(values, float)
    width = (vmax - vmin) / n_bands
    band = np.floor((values - vmin) / width)
    band = np.clip(band, 0, n_bands - 1)
    return apply_colour_table(band / (n_bands - 1), 0, 1, positions, colours)
"""
)

register(
    Exercise(
        id="01.banded_colours",
        function="banded_colours",
        signature="banded_colours(values, vmin, vmax, n_bands, positions, colours) -> array values.shape + (3,)",
        points=3,
        summary="cut [vmin, vmax] into n_bands equal bands; band b = floor(t n_bands) (vmax in the last band) gets "
        "the table's colour at b / (n_bands - 1)",
        reference=_banded_reference,
        public_cases=_banded_cases,
        hidden_cases=_banded_hidden,
        compare=close(rtol=1e-9, atol=1e-9, components="R G B"),
        forbidden=("numpy.interp", "numpy.digitize"),
        mistakes=[
            Mistake(
                "n - 1 bands",
                variant(
                    _BANDED_COLOURS_CORRECT,
                    ("    width = (vmax - vmin) / n_bands\n", "    width = (vmax - vmin) / (n_bands - 1)\n"),
                ),
                "off by one: floor(t (n - 1)) makes only n - 1 bands (the last colour then appears at "
                "vmax alone); the band is b = floor(t n), with b = n (t = 1) put into band n - 1",
            ),
            Mistake(
                "rounded",
                variant(
                    _BANDED_COLOURS_CORRECT,
                    ("width = (vmax - vmin) / n_bands", "width = (vmax - vmin) / (n_bands - 1)"),
                    ("band = np.floor(", "band = np.round("),
                ),
                "round(t (n - 1)) makes the first and last bands half as wide as the others; all bands "
                "must have the same width (vmax - vmin) / n: use b = floor(t n)",
            ),
            Mistake(
                "band centres",
                variant(_BANDED_COLOURS_CORRECT, ("band / (n_bands - 1)", "(band + 0.5) / n_bands")),
                "each band gets the colour at b / (n - 1), so the first band shows the table's first colour "
                "and the last band its last colour; you used the band's centre (b + 0.5) / n",
            ),
            Mistake(
                "lower edges",
                variant(_BANDED_COLOURS_CORRECT, ("band / (n_bands - 1)", "band / n_bands")),
                "with the colour at b / n the last band never reaches the table's last colour; use b / (n - 1)",
            ),
            Mistake(
                "continuous",
                variant(
                    _BANDED_COLOURS_CORRECT,
                    (
                        "    return apply_colour_table(band / (n_bands - 1), 0, 1, positions, colours)\n",
                        "    return apply_colour_table(values, vmin, vmax, positions, colours)\n",
                    ),
                ),
                "that is the continuous colour map: quantise first (one band index per value), then look "
                "up one colour per band",
            ),
            Mistake(
                "data range",
                variant(
                    _BANDED_COLOURS_CORRECT,
                    ("    width = (vmax", "    vmin, vmax = values.min(), values.max()\n    width = (vmax"),
                ),
                "the bands are cut from the given vmin and vmax, not from the data's minimum and maximum",
            ),
            Mistake(
                "vmax one past the last band",
                variant(
                    _BANDED_COLOURS_CORRECT,
                    (
                        "    band = np.clip(band, 0, n_bands - 1)\n    return apply_colour_table(band / (n_bands - 1), 0, 1, positions, colours)\n",
                        "    palette = apply_colour_table(np.arange(n_bands) / (n_bands - 1), 0, 1, positions, colours)\n    return palette[band.astype(int)]\n",
                    ),
                ),
                expect="one past the last band",
            ),
        ],
        alternatives=[_BANDED_COLOURS_CORRECT],
        generic_hint="t = clip((v - vmin) / (vmax - vmin), 0, 1); b = min(floor(t n), n - 1); the colour is the "
        "colour table's at b / (n - 1) (you may call your apply_colour_table with vmin = 0, vmax = 1)",
        error_hints=[
            (
                "IndexError",
                "a value equal to vmax gives floor(t n) = n, one past the last band: "
                "put it in band n - 1 (np.minimum)",
            ),
            (
                "switched off while grading",
                "np.interp and np.digitize are switched off here: compute the band index with np.floor",
            ),
        ],
        picture=_strip_picture,
        rules=[
            Rule(
                "band b = floor(t n_bands), not rounded",
                "4 bands over [0, 1], black-orange table, values on the band edges too",
                mistake="rounded",
            ),
            Rule(
                "values outside the range fall in the end bands",
                "values outside the range fall in the end bands",
                mistake="data range",
            ),
            Rule(
                "a value equal to vmax is in the last band",
                "4 bands over [0, 1], black-orange table, values on the band edges too",
                mistake="vmax one past the last band",
            ),
            Rule(
                "band b takes the table's colour at b / (n_bands - 1)",
                "4 bands over [0, 1], black-orange table, values on the band edges too",
                mistake="band centres",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 01.height_field — a 2D array becomes a triangle mesh z = scale * f(x, y)
# ---------------------------------------------------------------------------------------------


def _height_reference(heights, spacing, origin, scale):
    hf = heightfield.height_field(
        np.asarray(heights, dtype=np.float64), spacing=spacing, origin=origin, scale=scale, normals=False
    )
    return [hf.vertices.astype(np.float64), hf.faces.astype(np.int64)]


def _match_vertices(got: np.ndarray, want: np.ndarray, tol: float):
    """For each vertex of ``got`` the index of the vertex of ``want`` at the same place, or -1."""
    d2 = ((got[:, None, :] - want[None, :, :]) ** 2).sum(axis=-1)
    nearest = d2.argmin(axis=1)
    dist = np.sqrt(d2[np.arange(len(got)), nearest])
    return np.where(dist <= tol, nearest, -1), dist


def _rotate_to_min(faces: np.ndarray) -> np.ndarray:
    """Each triangle rotated to start at its smallest index: the cyclic order (the winding) is kept."""
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    start = np.argmin(f, axis=1)
    return f[np.arange(len(f))[:, None], (start[:, None] + np.arange(3)) % 3]


def _compare_meshes(answer, expected) -> Verdict:
    """Same surface: the same vertex positions (in any order) and the same oriented triangles."""
    if not isinstance(answer, list | tuple) or len(answer) != 2:
        return Verdict(False, "return two arrays, (vertices, faces)")
    try:
        verts = np.asarray(answer[0], dtype=np.float64)
        faces = np.asarray(answer[1])
    except (TypeError, ValueError):
        return Verdict(False, "vertices and faces must be numeric arrays")
    want_v = np.asarray(expected[0], dtype=np.float64)
    want_f = np.asarray(expected[1], dtype=np.int64)
    if verts.ndim != 2 or verts.shape[1:] != (3,):
        return Verdict(False, f"vertices must have shape (n, 3), got {verts.shape}")
    if faces.ndim != 2 or faces.shape[1:] != (3,) or (faces.size and faces.dtype.kind not in "iu"):
        return Verdict(
            False, f"faces must be an integer array of shape (m, 3), got {faces.dtype} {faces.shape}"
        )
    extent = float(np.abs(want_v).max()) + 1.0
    tol = 1e-5 * extent
    if (
        verts.shape == want_v.shape
        and np.array_equal(faces, want_f)
        and np.allclose(verts, want_v, rtol=0, atol=tol)
    ):
        return Verdict(True)  # literally the same arrays (also how a mistake is recognised)
    if len(verts) != len(want_v):
        return Verdict(False, f"{len(verts)} vertices, expected {len(want_v)} (one per sample)")
    if len(faces) != len(want_f):
        return Verdict(
            False, f"{len(faces)} triangles, expected {len(want_f)} (two per cell: 2 (nx - 1)(ny - 1))"
        )
    if faces.size and (faces.min() < 0 or faces.max() >= len(verts)):
        return Verdict(
            False,
            f"faces refer to vertex numbers that do not exist (they go up to {int(faces.max())}, "
            f"there are {len(verts)} vertices, numbered from 0)",
        )
    match, _ = _match_vertices(verts, want_v, tol)
    if (match < 0).any():
        bad = int(np.argmax(match < 0))
        near, _ = _match_vertices(verts[bad : bad + 1], want_v, np.inf)
        return Verdict(
            False,
            f"{int((match < 0).sum())} of {len(verts)} vertices are not where a sample is: "
            f"vertex {bad} is at {tuple(float(c) for c in np.round(verts[bad], 4))}, the nearest "
            f"sample position is {tuple(float(c) for c in np.round(want_v[near[0]], 4))}",
        )
    if len(np.unique(match)) != len(match):
        return Verdict(False, "some samples have two vertices and others none")
    mine = _rotate_to_min(match[faces])
    want_set = {tuple(r) for r in _rotate_to_min(want_f).tolist()}
    mine_rows = [tuple(r) for r in mine.tolist()]
    if sorted(mine_rows) == sorted(want_set) and len(set(mine_rows)) == len(mine_rows):
        return Verdict(True)
    reversed_rows = [tuple(r) for r in _rotate_to_min(mine[:, ::-1]).tolist()]
    wrong = [k for k, r in enumerate(mine_rows) if r not in want_set]
    flipped = sum(reversed_rows[k] in want_set for k in wrong)
    detail = f"; {flipped} of them are the right corners wound the other way round" if flipped else ""
    return Verdict(
        False, f"the vertices are right, but {len(wrong)} of {len(mine_rows)} triangles differ{detail}"
    )


def _height_cases():
    a = np.array
    small = a([[0.0, 1.0, 0.5], [2.0, 1.5, 0.0]])
    hills = np.round(np.sin(np.arange(20.0)).reshape(4, 5), 3)
    return [
        Case("2 x 3 samples, unit grid", (small, (1.0, 1.0), (0.0, 0.0), 1.0)),
        Case("4 x 5 samples, spacing (0.5, 2)", (hills, (0.5, 2.0), (0.0, 0.0), 1.0)),
        Case("origin (-1, 3) and scale 2.5", (hills, (1.0, 1.0), (-1.0, 3.0), 2.5)),
        Case(
            "5 x 4 samples, everything together", (hills.T[:, ::-1].copy(), (0.25, 0.75), (2.0, -1.0), -0.5)
        ),
    ]


def _height_hidden(rng):
    from datasets_gen import hills2d

    cases = []
    for _k in range(4):
        nx, ny = (int(n) for n in rng.integers(3, 9, size=2))
        if nx == ny:
            ny += 1  # a square grid would hide an x/y mix-up
        h = np.asarray(hills2d(size=(nx, ny), seed=int(rng.integers(1 << 30))).data, dtype=np.float64)
        spacing = tuple(float(s) for s in rng.uniform(0.2, 2.0, size=2))
        origin = tuple(float(o) for o in rng.uniform(-5, 5, size=2))
        scale = float(rng.uniform(0.5, 4.0) * rng.choice([-1.0, 1.0]))
        cases.append(Case(f"hills {nx} x {ny}", (h, spacing, origin, scale)))
    return cases


_HEIGHT_FIELD_CORRECT = """
def height_field(heights, spacing, origin, scale):
    nx, ny = np.shape(heights)
    index = {}
    vertices = []
    # a different vertex order from the solution's (j slowest): the grader must accept it
    for j in range(ny):
        for i in range(nx):
            index[i, j] = len(vertices)
            vertices.append((origin[0] + i * spacing[0], origin[1] + j * spacing[1], scale * heights[i][j]))
    faces = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            faces.append((b, c, a))  # the same triangle (a, b, c), started at another corner
            faces.append((a, c, d))
    return np.array(vertices), np.array(faces)
"""

# Written with NumPy as many students do (vertex i * ny + j): the base of the mistakes below.
_HEIGHT_FIELD_NUMPY = """
def height_field(heights, spacing, origin, scale):
    heights = np.asarray(heights, float)
    nx, ny = heights.shape
    X, Y = np.meshgrid(origin[0] + spacing[0] * np.arange(nx), origin[1] + spacing[1] * np.arange(ny), indexing="ij")
    vertices = np.column_stack([X.ravel(), Y.ravel(), scale * heights.ravel()])
    faces = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            faces += [(a, b, c), (a, c, d)]
    return vertices, np.array(faces)
"""

register(
    Exercise(
        id="01.height_field",
        function="height_field",
        signature="height_field(heights, spacing, origin, scale) -> (vertices (n, 3), faces (m, 3) int)",
        points=4,
        summary="one vertex (x_i, y_j, scale * heights[i, j]) per sample in world coordinates; each cell split into "
        "the triangles (a, b, c) and (a, c, d), counter-clockwise seen from +z",
        reference=_height_reference,
        public_cases=_height_cases,
        hidden_cases=_height_hidden,
        compare=_compare_meshes,
        mistakes=[
            Mistake(
                "inconsistent winding",
                variant(_HEIGHT_FIELD_NUMPY, ("(a, c, d)]", "(a, d, c)]")),
                "half of your triangles are wound clockwise: every triangle must go round counter-clockwise seen from above, (a, b, c) and (a, c, d) with a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1); otherwise neighbouring normals point in opposite directions",
            ),
            Mistake(
                "all clockwise",
                variant(_HEIGHT_FIELD_NUMPY, ("[(a, b, c), (a, c, d)]", "[(a, c, b), (a, d, c)]")),
                "all your triangles are clockwise seen from above, so their normals point down (-z): list the corners counter-clockwise, (a, b, c) and (a, c, d)",
            ),
            Mistake(
                "other diagonal",
                variant(_HEIGHT_FIELD_NUMPY, ("[(a, b, c), (a, c, d)]", "[(a, b, d), (b, c, d)]")),
                "you split the cells along the other diagonal (b-d); the exercise asks for the diagonal a-c, from (i, j) to (i+1, j+1): triangles (a, b, c) and (a, c, d)",
            ),
            Mistake(
                "meshgrid xy",
                variant(_HEIGHT_FIELD_NUMPY, (', indexing="ij")', ")")),
                "np.meshgrid(xs, ys) defaults to indexing='xy' (x varies fastest), but heights[i, j].ravel() has j fastest: use np.meshgrid(xs, ys, indexing='ij') so vertex i * ny + j sits at (x_i, y_j)",
            ),
            Mistake(
                "x and y swapped",
                variant(
                    _HEIGHT_FIELD_NUMPY,
                    ("np.column_stack([X.ravel(), Y.ravel(),", "np.column_stack([Y.ravel(), X.ravel(),"),
                ),
                "x and y are swapped: axis 0 of heights is x, so sample [i, j] sits at x = origin[0] + i * spacing[0], y = origin[1] + j * spacing[1]",
            ),
            Mistake(
                "vertex stride nx",
                variant(
                    _HEIGHT_FIELD_NUMPY,
                    (
                        "            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1\n",
                        "            a, b, c, d = i * nx + j, (i + 1) * nx + j, (i + 1) * nx + j + 1, i * nx + j + 1\n",
                    ),
                ),
                "your faces number the vertices as i * nx + j; with j running fastest the vertex of sample [i, j] is i * ny + j (ny samples per row i)",
            ),
            Mistake(
                "origin ignored",
                variant(
                    _HEIGHT_FIELD_NUMPY,
                    (
                        "origin[0] + spacing[0] * np.arange(nx), origin[1] + spacing[1] * np.arange(ny)",
                        "spacing[0] * np.arange(nx), spacing[1] * np.arange(ny)",
                    ),
                ),
                "the origin is missing: x = origin[0] + i * spacing[0], y = origin[1] + j * spacing[1]",
            ),
            Mistake(
                "index coordinates",
                variant(
                    _HEIGHT_FIELD_NUMPY,
                    (
                        "origin[0] + spacing[0] * np.arange(nx), origin[1] + spacing[1] * np.arange(ny)",
                        "np.arange(nx), np.arange(ny)",
                    ),
                ),
                "the vertices are in index coordinates (i, j): put them in world coordinates, x = origin[0] + i * spacing[0] and y = origin[1] + j * spacing[1]",
            ),
            Mistake(
                "scale ignored",
                variant(_HEIGHT_FIELD_NUMPY, ("scale * heights.ravel()", "heights.ravel()")),
                "the height of a vertex is scale * heights[i, j]",
            ),
            Mistake(
                "a row of cells missing",
                variant(_HEIGHT_FIELD_NUMPY, ("for i in range(nx - 1):", "for i in range(nx - 2):")),
                expect="gives the triangles",
            ),
        ],
        alternatives=[_HEIGHT_FIELD_CORRECT, _HEIGHT_FIELD_NUMPY],
        generic_hint="vertex i * ny + j is (origin[0] + i * spacing[0], origin[1] + j * spacing[1], scale * "
        "heights[i, j]); cell (i, j) has corners a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1) "
        "and gives the triangles (a, b, c) and (a, c, d)",
        error_hints=[
            (
                "IndexError",
                "a cell (i, j) needs i + 1 and j + 1: loop i over range(nx - 1) and j over range(ny - 1)",
            )
        ],
        rules=[
            Rule(
                "vertices in world coordinates from the origin",
                "origin (-1, 3) and scale 2.5",
                mistake="origin ignored",
            ),
            Rule("the spacing of each axis", "4 x 5 samples, spacing (0.5, 2)", mistake="index coordinates"),
            Rule("z = scale * height", "origin (-1, 3) and scale 2.5", mistake="scale ignored"),
            Rule(
                "every triangle counter-clockwise seen from +z: (a, b, c) and (a, c, d)",
                "2 x 3 samples, unit grid",
                mistake="inconsistent winding",
            ),
            Rule(
                "each cell is cut along the diagonal a-c",
                "2 x 3 samples, unit grid",
                mistake="other diagonal",
            ),
            Rule(
                "vertex i ny + j is sample [i, j] (what heights.ravel() gives)",
                "2 x 3 samples, unit grid",
                mistake="vertex stride nx",
            ),
        ],
    )
)
