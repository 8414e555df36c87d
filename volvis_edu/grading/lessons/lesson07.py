"""Lesson 07 — opaque cubes (cuberille) and dividing cubes."""

from __future__ import annotations

import numpy as np

from ... import cuberille, dividing
from ..compare import Verdict, close, exact
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register
from . import lesson07_cameras  # noqa: F401  (the first part of the lesson: cameras and sampling)

# ---------------------------------------------------------------------------------------------
# 07.surface_cells — which cells contain the surface
# ---------------------------------------------------------------------------------------------


def _surface_reference(f, iso):
    return cuberille.surface_cells(np.asarray(f), iso)


def _surface_cases():
    from datasets_gen import head_phantom, metaballs, sphere

    ramp = np.add.outer(np.add.outer(np.arange(4.0), np.zeros(3)), np.zeros(3))  # f = x index
    return [
        Case("sphere (signed distance), 8^3, iso 0", (sphere(size=8).data, 0.0)),
        Case("metaballs 10^3, iso 0.5", (metaballs(size=10, n=3, seed=2).data, 0.5)),
        Case("ramp f = i, iso 1 (a sample equals iso)", (ramp, 1.0)),
        Case("head phantom 12^3 (integers), iso 95: many ties", (head_phantom(size=12, noise=0).data, 95.0)),
        Case("ramp f = i, iso 1.5", (ramp, 1.5)),
    ]


def _surface_hidden(rng):
    from datasets_gen import smooth_noise

    cases = []
    for _ in range(4):
        shape = tuple(int(n) for n in rng.integers(3, 9, size=3))
        ints = rng.integers(0, 4, size=shape).astype(np.float64)
        cases.append(Case(f"random integers {shape}, iso 2", (ints, 2.0)))
        noise = smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.0).data
        cases.append(Case(f"smooth noise {shape}", (noise, float(rng.uniform(-0.5, 0.5)))))
    return cases


def _surface_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    answer = np.asarray(answer)
    if answer.shape != np.shape(expected):
        return None
    wrong = answer.astype(bool) != expected
    k = int(np.argmax(wrong.sum(axis=(0, 1))))
    fig, axes = plt.subplots(1, 2, figsize=(7.5, 3.4), constrained_layout=True)
    for ax, img, title in ((axes[0], answer[:, :, k], "yours"), (axes[1], expected[:, :, k], "reference")):
        ax.imshow(img.T.astype(float), origin="lower", cmap="Greys", vmin=0, vmax=1.3)
        bad = np.argwhere(wrong[:, :, k])
        ax.plot(bad[:, 0], bad[:, 1], "rx", ms=8, label="differs")
        ax.set_title(f"{title}: surface cells (dark), slice k = {k}")
        ax.set_xlabel("cell i (x)")
        ax.set_ylabel("cell j (y)")
    axes[0].legend(loc="upper right", fontsize=8)
    return fig


_SURFACE_CELLS_CORRECT = """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    nx, ny, nz = f.shape
    out = np.zeros((nx - 1, ny - 1, nz - 1), dtype=bool)
    for i in range(nx - 1):
        for j in range(ny - 1):
            for k in range(nz - 1):
                corners = f[i:i + 2, j:j + 2, k:k + 2]
                out[i, j, k] = corners.min() < iso <= corners.max()
    return out
"""

register(
    Exercise(
        id="07.surface_cells",
        function="surface_cells",
        signature="surface_cells(f, iso) -> bool array of shape (nx - 1, ny - 1, nz - 1)",
        points=3,
        summary="True for the cells whose 8 corner values straddle iso: at least one corner below iso "
        "(f < iso) and at least one not below (f >= iso)",
        reference=_surface_reference,
        public_cases=_surface_cases,
        hidden_cases=_surface_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "ties inside",
                """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return (c.min(axis=0) <= iso) & (c.max(axis=0) >= iso)
""",
                "a corner equal to iso counts as 'not below' (f >= iso): a cell whose corners are all >= iso "
                "holds no crossing, even if one of them equals iso. Use min < iso <= max",
            ),
            Mistake(
                "strict",
                """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return (c.min(axis=0) < iso) & (c.max(axis=0) > iso)
""",
                "a cell with a corner exactly at iso and another below it does contain the surface: "
                "use min < iso <= max, not min < iso < max",
            ),
            Mistake(
                "one face",
                """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, :-1] for a in (0, 1) for b in (0, 1)])
    return (c.min(axis=0) < iso) & (c.max(axis=0) >= iso)
""",
                "you looked at four corners (one face of the cell); the surface can cross the cell through "
                "the other four: use all eight",
            ),
            Mistake(
                "x edges only",
                """
def surface_cells(f, iso):
    below = np.asarray(f, dtype=float) < iso
    crossing = below[1:] != below[:-1]  # only the cell's x-edge at its lower corner
    return crossing[:, :-1, :-1]
""",
                hint="you tested one edge of each cell; a cell contains the surface when any two of its 8 corners "
                "are on different sides of iso",
            ),
            Mistake(
                "inside cells",
                """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return c.max(axis=0) < iso
""",
                "those are the cells entirely inside (all corners below iso); the opaque-cubes model keeps the "
                "cells the surface passes through: some corners below, some not",
            ),
            Mistake(
                "samples instead of cells",
                """
def surface_cells(f, iso):
    return np.abs(np.asarray(f, dtype=float) - iso) < 0.1
""",
                expect="return what the signature promises",
            ),
        ],
        alternatives=[_SURFACE_CELLS_CORRECT],
        generic_hint="take the minimum and the maximum of the 8 corner values of each cell "
        "(slices f[a:nx-1+a, b:ny-1+b, c:nz-1+c] for a, b, c in {0, 1}); "
        "the cell is a surface cell when min < iso <= max",
        picture=_surface_picture,
        rules=[
            Rule(
                "a sample equal to iso is not below (f >= iso)",
                "ramp f = i, iso 1 (a sample equals iso)",
                mistake="strict",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 07.shell_faces — the faces between solid and empty cells
# ---------------------------------------------------------------------------------------------


def _shell_reference(solid):
    return cuberille.boundary_faces(np.asarray(solid, dtype=bool))


def _sorted_rows(value):
    arr = np.asarray(value)
    if arr.size == 0:
        return np.zeros((0, 5), dtype=np.int64), ""
    if arr.dtype.kind not in "iub" and not (arr.dtype.kind == "f" and np.all(arr == np.round(arr))):
        return None, "the rows must hold integers (i, j, k, axis, step)"
    if arr.ndim != 2 or arr.shape[1] != 5:
        return (
            None,
            f"your answer has shape {arr.shape}; expected one row (i, j, k, axis, step) per face: (m, 5)",
        )
    arr = arr.astype(np.int64)
    return arr[np.lexsort(arr.T[::-1])], ""


def _same_faces(answer, expected) -> Verdict:
    got, problem = _sorted_rows(answer)
    if got is None:
        return Verdict(False, problem)
    exp, _ = _sorted_rows(expected)
    if got.shape == exp.shape and np.array_equal(got, exp):
        return Verdict(True)
    mine = {tuple(r) for r in got.tolist()}
    theirs = {tuple(r) for r in exp.tolist()}
    extra = sorted(mine - theirs)
    missing = sorted(theirs - mine)
    parts = [f"you gave {len(got)} faces, the shell has {len(exp)}"]
    if len(mine) < len(got):
        parts.append(f"{len(got) - len(mine)} of your rows are repeated")
    if extra:
        parts.append(f"{len(extra)} of yours are not shell faces, e.g. {extra[0]}")
    if missing:
        parts.append(f"{len(missing)} shell faces are missing, e.g. {missing[0]}")
    return Verdict(False, "; ".join(parts))


def _shell_cases():
    from datasets_gen import sphere

    one = np.zeros((3, 3, 3), bool)
    one[1, 1, 1] = True
    block = np.zeros((4, 4, 4), bool)
    block[1:3, 1:3, 1:3] = True
    ell = np.zeros((3, 3, 2), bool)
    ell[0, :, 0] = True
    ell[:, 0, 0] = True
    corner = np.zeros((2, 2, 2), bool)
    corner[0, 0, 0] = True  # on the grid's border: its outer faces belong to the shell
    rng = np.random.default_rng(7)
    return [
        Case("one solid cell in the middle", (one,)),
        Case("a 2x2x2 block", (block,)),
        Case("an L of 5 cells touching the border", (ell,)),
        Case("one cell in the corner of the grid", (corner,)),
        Case("random cells 4x3x3", (rng.random((4, 3, 3)) < 0.5,)),
        Case("surface cells of a sphere, 8^3", (cuberille.surface_cells(sphere(size=8), 0.0),)),
    ]


def _shell_hidden(rng):
    cases = []
    for k in range(4):
        shape = tuple(int(n) for n in rng.integers(2, 6, size=3))
        cases.append(Case(f"random cells {shape} ({k})", (rng.random(shape) < rng.uniform(0.3, 0.7),)))
    return cases


_SHELL_FACES_CORRECT = """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    padded = np.zeros(tuple(n + 2 for n in solid.shape), dtype=bool)
    padded[1:-1, 1:-1, 1:-1] = solid
    faces = []
    for i, j, k in zip(*np.nonzero(solid)):
        for axis in range(3):
            for step in (-1, 1):
                n = [i + 1, j + 1, k + 1]
                n[axis] += step
                if not padded[n[0], n[1], n[2]]:
                    faces.append([i, j, k, axis, step])
    return np.array(faces, dtype=int).reshape(-1, 5)
"""

# The same per face step by step, as many students write it: the base of the mistakes below.
_SHELL_BY_STEPS = """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                n = [i, j, k]
                n[axis] += step
                if not 0 <= n[axis] < solid.shape[axis] or not solid[tuple(n)]:
                    faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
"""
_OUTSIDE_OR_EMPTY = "if not 0 <= n[axis] < solid.shape[axis] or not solid[tuple(n)]:"

register(
    Exercise(
        id="07.shell_faces",
        function="shell_faces",
        signature="shell_faces(solid) -> int array (m, 5), one row (i, j, k, axis, step) per face",
        points=4,
        summary="the faces of the solid cells that face a non-solid neighbour (outside the grid counts as "
        "not solid): solid cell (i, j, k) and the direction step * e_axis (step -1 or +1) toward "
        "the neighbour; any order",
        reference=_shell_reference,
        public_cases=_shell_cases,
        hidden_cases=_shell_hidden,
        compare=_same_faces,
        mistakes=[
            Mistake(
                "all six faces",
                """
def shell_faces(solid):
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
""",
                "you emitted all six faces of every solid cell; a face between two solid cells is hidden "
                "inside the model: emit only faces whose neighbour is not solid (that makes a closed shell)",
            ),
            Mistake(
                "border faces missing",
                variant(
                    _SHELL_BY_STEPS,
                    (_OUTSIDE_OR_EMPTY, "if 0 <= n[axis] < solid.shape[axis] and not solid[tuple(n)]:"),
                ),
                "the faces on the border of the grid are missing: outside the grid nothing is solid, so a "
                "solid cell on the border needs its outer face too, or the shell has holes",
            ),
            Mistake(
                "from the empty side",
                variant(
                    _SHELL_BY_STEPS,
                    ("np.argwhere(solid)", "np.argwhere(~solid)"),
                    (_OUTSIDE_OR_EMPTY, "if 0 <= n[axis] < solid.shape[axis] and solid[tuple(n)]:"),
                ),
                "you described each face from the empty cell; give the solid cell and the step from it "
                "toward its empty neighbour (that is also the outward normal)",
            ),
            Mistake(
                "step reversed",
                variant(
                    _SHELL_FACES_CORRECT,
                    (
                        "    padded = np.zeros(tuple(n + 2 for n in solid.shape), dtype=bool)\n    padded[1:-1, 1:-1, 1:-1] = solid\n",
                        "    pad = np.pad(solid, 1)\n",
                    ),
                    (
                        "    for i, j, k in zip(*np.nonzero(solid)):\n",
                        "    for i, j, k in np.argwhere(solid):\n",
                    ),
                    (
                        "                if not padded[n[0], n[1], n[2]]:\n                    faces.append([i, j, k, axis, step])\n    return np.array(faces, dtype=int).reshape(-1, 5)\n",
                        "                if not pad[tuple(n)]:\n                    faces.append((i, j, k, axis, -step))\n    return np.array(faces).reshape(-1, 5)\n",
                    ),
                ),
                "step points the wrong way: it goes from the solid cell toward its non-solid neighbour "
                "(+1 for the neighbour at index + 1)",
            ),
            Mistake(
                "negative index wraps around",
                variant(
                    _SHELL_BY_STEPS,
                    (_OUTSIDE_OR_EMPTY, "if n[axis] == solid.shape[axis] or not solid[tuple(n)]:"),
                ),
                expect="outside the grid or not solid",
            ),
        ],
        alternatives=[_SHELL_FACES_CORRECT, _SHELL_BY_STEPS],
        generic_hint="for each solid cell and each of the 6 directions (axis 0, 1, 2; step -1, +1), look at "
        "the neighbour; emit (i, j, k, axis, step) when it is outside the grid or not solid",
        error_hints=[
            (
                "IndexError",
                "a neighbour index of -1 or n is outside the grid: test the bounds before "
                "reading solid[neighbour] (negative indices wrap around in NumPy)",
            )
        ],
        rules=[
            Rule(
                "outside the grid counts as not solid",
                "one cell in the corner of the grid",
                mistake="border faces missing",
            ),
            Rule(
                "no wrap-around at the border (negative index)",
                "an L of 5 cells touching the border",
                mistake="negative index wraps around",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 07.classify_subcell — the dividing-cubes stopping rule
# ---------------------------------------------------------------------------------------------


def _classify_reference(corner_values, corner_pixels, iso):
    return dividing.classify_subcell(corner_values, corner_pixels, iso)


def _same_word(answer, expected) -> Verdict:
    if not isinstance(answer, str):
        return Verdict(
            False, f"return one of the strings 'discard', 'point', 'split', not a {type(answer).__name__}"
        )
    if answer.strip().lower() == expected:
        return Verdict(True)
    return Verdict(False, f"got {answer!r}, expected {expected!r}")


def _box(origin, ex, ey, ez):
    """Pixel positions of the 8 corners of a sub-cell whose edges project to ex, ey, ez."""
    a, b, c = np.indices((2, 2, 2))
    return np.asarray(origin, float) + a[..., None] * ex + b[..., None] * ey + c[..., None] * ez


def _classify_cases():
    ramp = np.indices((2, 2, 2)).sum(axis=0).astype(float) - 1.4  # -1.4 .. 1.6: straddles 0
    axis_aligned = lambda s: _box((10.0, 20.0), np.array([s, 0.0]), np.array([0.0, s]), np.array([0.0, 0.0]))  # noqa: E731
    diagonal = _box((40.0, 40.0), np.array([0.5, 0.3]), np.array([-0.3, 0.5]), np.array([0.2, -0.25]))
    return [
        Case("surface inside, 0.5 px", (ramp, axis_aligned(0.5), 0.0)),
        Case("surface inside, 3 px", (ramp, axis_aligned(3.0), 0.0)),
        Case("no surface (all corners above), 3 px", (ramp + 5, axis_aligned(3.0), 0.0)),
        Case("no surface (all corners below), 0.5 px", (ramp - 5, axis_aligned(0.5), 0.0)),
        Case("surface inside, exactly 1 px", (ramp, axis_aligned(1.0), 0.0)),
        Case(
            "1.5 px wide, 0.5 px high",
            (ramp, _box((5, 5), np.array([1.5, 0]), np.array([0, 0.5]), np.zeros(2)), 0.0),
        ),
        Case(
            "0.5 px wide, 1.5 px high",
            (ramp, _box((5, 5), np.array([0.5, 0]), np.array([0, 1.5]), np.zeros(2)), 0.0),
        ),
        Case("tilted: every edge < 1 px, the projection > 1 px", (ramp, diagonal, 0.0)),
        Case("corners 0 .. 3 and iso 0: one corner at iso", (ramp + 1.4, axis_aligned(3.0), 0.0)),
        Case("corners -3 .. 0 and iso 0: the largest corner at iso", (ramp - 1.6, axis_aligned(3.0), 0.0)),
    ]


def _classify_hidden(rng):
    cases = []
    for k in range(8):
        values = rng.normal(size=(2, 2, 2)) + rng.choice([-2.0, 0.0, 0.0, 2.0])
        edges = rng.normal(size=(3, 2)) * rng.choice([0.2, 0.5, 1.0])
        cases.append(Case(f"random sub-cell {k}", (values, _box(rng.uniform(0, 100, 2), *edges), 0.0)))
    return cases


_CLASSIFY_SUBCELL_CORRECT = """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() < iso <= v.max()):
        return "discard"
    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)
    width, height = xy.max(axis=0) - xy.min(axis=0)
    return "point" if width <= 1 and height <= 1 else "split"
"""

register(
    Exercise(
        id="07.classify_subcell",
        function="classify_subcell",
        signature="classify_subcell(corner_values, corner_pixels, iso) -> 'discard' | 'point' | 'split'",
        points=3,
        summary="the stopping rule: 'discard' when the 8 corner values do not straddle iso; 'point' when the "
        "bounding rectangle of the 8 projected corners (corner_pixels[a, b, c] = (x, y)) is at most 1 "
        "pixel wide and high; else 'split'",
        reference=_classify_reference,
        public_cases=_classify_cases,
        hidden_cases=_classify_hidden,
        compare=_same_word,
        mistakes=[
            Mistake(
                "ties",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT,
                    ("    if not (v.min() < iso <= v.max()):\n", "    if not (v.min() <= iso <= v.max()):\n"),
                ),
                "a corner equal to iso counts as not below: straddling means min < iso <= max",
            ),
            Mistake(
                "largest corner at iso discarded",
                variant(_CLASSIFY_SUBCELL_CORRECT, ("v.min() < iso <= v.max()", "v.min() < iso < v.max()")),
                "a corner equal to iso counts as not below, so a sub-cell whose largest corner equals iso "
                "still holds the surface: straddling means min < iso <= max",
            ),
            Mistake(
                "no surface test",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT,
                    (
                        '    v = np.asarray(corner_values, dtype=float)\n    if not (v.min() < iso <= v.max()):\n        return "discard"\n',
                        "",
                    ),
                ),
                "you subdivide sub-cells that do not contain the surface: when all 8 corners are on one side "
                "of iso, the trilinear field inside is too (its extremes are at the corners), so discard it",
            ),
            Mistake(
                "width only",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT,
                    (
                        '    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)\n    width, height = xy.max(axis=0) - xy.min(axis=0)\n    return "point" if width <= 1 and height <= 1 else "split"\n',
                        '    x = np.asarray(corner_pixels, dtype=float)[..., 0]\n    return "point" if x.max() - x.min() <= 1 else "split"\n',
                    ),
                ),
                "you checked only the width of the projection; it must be at most one pixel high too",
            ),
            Mistake(
                "area",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT, ("if width <= 1 and height <= 1", "if width * height <= 1")
                ),
                hint="width x height <= 1 lets a long thin projection through; require width <= 1 and height <= 1",
            ),
            Mistake(
                "one edge",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT,
                    (
                        '    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)\n    width, height = xy.max(axis=0) - xy.min(axis=0)\n    return "point" if width <= 1 and height <= 1 else "split"\n',
                        '    p = np.asarray(corner_pixels, dtype=float)\n    edge = max(np.linalg.norm(p[1, 0, 0] - p[0, 0, 0]), np.linalg.norm(p[0, 1, 0] - p[0, 0, 0]))\n    return "point" if edge <= 1 else "split"\n',
                    ),
                ),
                "the projection of a box is larger than any one of its edges: take the bounding rectangle "
                "(min and max of x and of y) of all 8 projected corners",
            ),
            Mistake(
                "strict",
                variant(
                    _CLASSIFY_SUBCELL_CORRECT,
                    (
                        '    return "point" if width <= 1 and height <= 1 else "split"\n',
                        '    return "point" if width < 1 and height < 1 else "split"\n',
                    ),
                ),
                "'at most one pixel': a projection exactly 1 pixel wide is small enough (<= 1, not < 1)",
            ),
        ],
        alternatives=[_CLASSIFY_SUBCELL_CORRECT],
        rules=[
            Rule(
                "the surface passes when min < iso <= max (a corner at iso is not below)",
                "corners -3 .. 0 and iso 0: the largest corner at iso",
                mistake="largest corner at iso discarded",
            ),
            Rule("exactly 1 px is small enough for a point (<= 1)", "surface inside, exactly 1 px"),
            Rule(
                "a point needs at most 1 px wide AND at most 1 px high",
                "0.5 px wide, 1.5 px high",
                mistake="width only",
            ),
        ],
        generic_hint="first the surface test on the values (min < iso <= max, else 'discard'), then the size "
        "test on the pixels: width = max x - min x, height = max y - min y over the 8 corners",
    )
)

# ---------------------------------------------------------------------------------------------
# 07.shade_point — a surface point's normal and Lambert brightness from its gradient
# ---------------------------------------------------------------------------------------------

AMBIENT, DIFFUSE = 0.15, 0.85


def _shade_reference(gradient, light):
    n = dividing.surface_normals(np.asarray(gradient, dtype=np.float64))
    intensity = dividing.shade(n, light, ambient=AMBIENT, diffuse=DIFFUSE, specular=0.0)
    return np.append(n, intensity)


def _shade_cases():
    return [
        Case("facing the light, |g| = 2", ([0.0, 0.0, 2.0], [0.0, 0.0, 1.0])),
        Case("45 degrees, |g| = 0.5", ([0.0, 0.3, 0.4], [0.0, 1.0, 0.0])),
        Case("light direction not unit length", ([1.0, 0.0, 0.0], [3.0, 4.0, 0.0])),
        Case("facing away from the light", ([0.0, 0.0, -1.5], [0.2, 0.0, 1.0])),
        Case("oblique, |g| = 3", ([1.0, 2.0, 2.0], [1.0, 1.0, 1.0])),
    ]


def _shade_hidden(rng):
    cases = []
    for k in range(6):
        g = rng.normal(size=3) * rng.uniform(0.2, 5)
        light = rng.normal(size=3) * rng.uniform(0.5, 3)
        cases.append(Case(f"random gradient and light {k}", (g.tolist(), light.tolist())))
    return cases


_SHADE_POINT_CORRECT = """
import math

def shade_point(gradient, light):
    gx, gy, gz = gradient
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    n = [gx / g, gy / g, gz / g]
    lx, ly, lz = light
    l = math.sqrt(lx * lx + ly * ly + lz * lz)
    cos = (n[0] * lx + n[1] * ly + n[2] * lz) / l
    return np.array(n + [0.15 + 0.85 * max(0.0, cos)])
"""

register(
    Exercise(
        id="07.shade_point",
        function="shade_point",
        signature="shade_point(gradient, light) -> array [nx, ny, nz, intensity]",
        points=3,
        summary="unit outward normal n = g / |g| of a field that is negative inside, and the Lambert "
        "intensity 0.15 + 0.85 * max(0, n . l) for the unit light direction l = light / |light|",
        reference=_shade_reference,
        public_cases=_shade_cases,
        hidden_cases=_shade_hidden,
        compare=close(rtol=1e-7, atol=1e-9),
        mistakes=[
            Mistake(
                "not normalised",
                """
def shade_point(gradient, light):
    n = np.asarray(gradient, dtype=float)
    l = np.asarray(light, dtype=float)
    l = l / np.linalg.norm(l)
    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ l)))
""",
                "the normal must have length 1: divide the gradient by its length |g| (a steep field would "
                "otherwise look brighter than a flat one)",
            ),
            Mistake(
                "inward",
                variant(
                    _SHADE_POINT_CORRECT,
                    ("import math\n", ""),
                    (
                        "    gx, gy, gz = gradient\n    g = math.sqrt(gx * gx + gy * gy + gz * gz)\n    n = [gx / g, gy / g, gz / g]\n    lx, ly, lz = light\n    l = math.sqrt(lx * lx + ly * ly + lz * lz)\n    cos = (n[0] * lx + n[1] * ly + n[2] * lz) / l\n    return np.array(n + [0.15 + 0.85 * max(0.0, cos)])\n",
                        "    g = np.asarray(gradient, dtype=float)\n    n = -g / np.linalg.norm(g)\n    l = np.asarray(light, dtype=float)\n    l = l / np.linalg.norm(l)\n    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ l)))\n",
                    ),
                ),
                "your normal points inward: the field is negative inside and grows outward, so the outward "
                "normal is +g / |g|",
            ),
            Mistake(
                "light not normalised",
                """
def shade_point(gradient, light):
    g = np.asarray(gradient, dtype=float)
    n = g / np.linalg.norm(g)
    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ np.asarray(light, dtype=float))))
""",
                "normalise the light direction too: n . l is the cosine of the angle only for unit vectors",
            ),
            Mistake(
                "no clamp",
                variant(
                    _SHADE_POINT_CORRECT,
                    ("import math\n", ""),
                    (
                        "    gx, gy, gz = gradient\n    g = math.sqrt(gx * gx + gy * gy + gz * gz)\n    n = [gx / g, gy / g, gz / g]\n    lx, ly, lz = light\n    l = math.sqrt(lx * lx + ly * ly + lz * lz)\n    cos = (n[0] * lx + n[1] * ly + n[2] * lz) / l\n    return np.array(n + [0.15 + 0.85 * max(0.0, cos)])\n",
                        "    g = np.asarray(gradient, dtype=float)\n    n = g / np.linalg.norm(g)\n    l = np.asarray(light, dtype=float)\n    l = l / np.linalg.norm(l)\n    return np.append(n, 0.15 + 0.85 * float(n @ l))\n",
                    ),
                ),
                "a surface facing away from the light gets no diffuse light: use max(0, n . l)",
            ),
            Mistake(
                "absolute value",
                variant(
                    _SHADE_POINT_CORRECT,
                    ("import math\n", ""),
                    (
                        "    gx, gy, gz = gradient\n    g = math.sqrt(gx * gx + gy * gy + gz * gz)\n    n = [gx / g, gy / g, gz / g]\n    lx, ly, lz = light\n    l = math.sqrt(lx * lx + ly * ly + lz * lz)\n    cos = (n[0] * lx + n[1] * ly + n[2] * lz) / l\n    return np.array(n + [0.15 + 0.85 * max(0.0, cos)])\n",
                        "    g = np.asarray(gradient, dtype=float)\n    n = g / np.linalg.norm(g)\n    l = np.asarray(light, dtype=float)\n    l = l / np.linalg.norm(l)\n    return np.append(n, 0.15 + 0.85 * abs(float(n @ l)))\n",
                    ),
                ),
                "|n . l| lights the side facing away from the light; use max(0, n . l)",
            ),
            Mistake(
                "no ambient",
                variant(_SHADE_POINT_CORRECT, ("0.15 + 0.85 * max(0.0, cos)", "0.85 * max(0.0, cos)")),
                "add the ambient term 0.15, so surfaces facing away from the light are dark grey, not black",
            ),
        ],
        alternatives=[_SHADE_POINT_CORRECT],
        generic_hint="n = g / |g|; l = light / |light|; intensity = 0.15 + 0.85 * max(0, n . l); "
        "return [n[0], n[1], n[2], intensity]",
        rules=[
            Rule(
                "the light direction is made unit length",
                "light direction not unit length",
                mistake="light not normalised",
            ),
            Rule(
                "max(0, n . l): facing away gets only the ambient term",
                "facing away from the light",
                mistake="no clamp",
            ),
            Rule(
                "the gradient points outward: n = grad / |grad|",
                "facing the light, |g| = 2",
                mistake="inward",
            ),
        ],
    )
)
