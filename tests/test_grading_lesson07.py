"""The graders of lesson 07 are tested: a correct independent implementation passes, the stubs score
zero, and each typical mistake, written as a student would write it, loses points with its hint."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT = {
    "07.surface_cells": """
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
""",
    "07.shell_faces": """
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
""",
    "07.classify_subcell": """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() < iso <= v.max()):
        return "discard"
    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)
    width, height = xy.max(axis=0) - xy.min(axis=0)
    return "point" if width <= 1 and height <= 1 else "split"
""",
    "07.shade_point": """
import math

def shade_point(gradient, light):
    gx, gy, gz = gradient
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    n = [gx / g, gy / g, gz / g]
    lx, ly, lz = light
    l = math.sqrt(lx * lx + ly * ly + lz * lz)
    cos = (n[0] * lx + n[1] * ly + n[2] * lz) / l
    return np.array(n + [0.15 + 0.85 * max(0.0, cos)])
""",
}

WRONG = {
    "07.surface_cells": {
        "ties inside": (
            """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return (c.min(axis=0) <= iso) & (c.max(axis=0) >= iso)
""",
            "counts as 'not below'",
        ),
        "strict": (
            """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return (c.min(axis=0) < iso) & (c.max(axis=0) > iso)
""",
            "not min < iso < max",
        ),
        "one face": (
            """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, :-1] for a in (0, 1) for b in (0, 1)])
    return (c.min(axis=0) < iso) & (c.max(axis=0) >= iso)
""",
            "four corners",
        ),
        "inside cells": (
            """
def surface_cells(f, iso):
    f = np.asarray(f, dtype=float)
    c = np.stack([f[a:f.shape[0] - 1 + a, b:f.shape[1] - 1 + b, d:f.shape[2] - 1 + d]
                  for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    return c.max(axis=0) < iso
""",
            "entirely inside",
        ),
        "samples instead of cells": (
            """
def surface_cells(f, iso):
    return np.abs(np.asarray(f, dtype=float) - iso) < 0.1
""",
            "return what the signature promises",
        ),
    },
    "07.shell_faces": {
        "all six faces": (
            """
def shell_faces(solid):
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
""",
            "all six faces",
        ),
        "border faces skipped": (
            """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                n = [i, j, k]
                n[axis] += step
                if 0 <= n[axis] < solid.shape[axis] and not solid[tuple(n)]:
                    faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
""",
            "border of the grid",
        ),
        "negative index wraps around": (
            """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                n = [i, j, k]
                n[axis] += step
                if n[axis] == solid.shape[axis] or not solid[tuple(n)]:
                    faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
""",
            "outside the grid or not solid",  # no mistake matches: the generic hint
        ),
        "from the empty side": (
            """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    faces = []
    for i, j, k in np.argwhere(~solid):
        for axis in range(3):
            for step in (-1, 1):
                n = [i, j, k]
                n[axis] += step
                if 0 <= n[axis] < solid.shape[axis] and solid[tuple(n)]:
                    faces.append((i, j, k, axis, step))
    return np.array(faces).reshape(-1, 5)
""",
            "from the empty cell",
        ),
        "step reversed": (
            """
def shell_faces(solid):
    solid = np.asarray(solid, dtype=bool)
    pad = np.pad(solid, 1)
    faces = []
    for i, j, k in np.argwhere(solid):
        for axis in range(3):
            for step in (-1, 1):
                n = [i + 1, j + 1, k + 1]
                n[axis] += step
                if not pad[tuple(n)]:
                    faces.append((i, j, k, axis, -step))
    return np.array(faces).reshape(-1, 5)
""",
            "step points the wrong way",
        ),
    },
    "07.classify_subcell": {
        "subdivides without a surface": (
            """
def classify_subcell(corner_values, corner_pixels, iso):
    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)
    width, height = xy.max(axis=0) - xy.min(axis=0)
    return "point" if width <= 1 and height <= 1 else "split"
""",
            "do not contain the surface",
        ),
        "width only": (
            """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() < iso <= v.max()):
        return "discard"
    x = np.asarray(corner_pixels, dtype=float)[..., 0]
    return "point" if x.max() - x.min() <= 1 else "split"
""",
            "high too",
        ),
        "one edge": (
            """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() < iso <= v.max()):
        return "discard"
    p = np.asarray(corner_pixels, dtype=float)
    edge = max(np.linalg.norm(p[1, 0, 0] - p[0, 0, 0]), np.linalg.norm(p[0, 1, 0] - p[0, 0, 0]))
    return "point" if edge <= 1 else "split"
""",
            "bounding rectangle",
        ),
        "strict": (
            """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() < iso <= v.max()):
        return "discard"
    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)
    width, height = xy.max(axis=0) - xy.min(axis=0)
    return "point" if width < 1 and height < 1 else "split"
""",
            "<= 1, not < 1",
        ),
        "ties": (
            """
def classify_subcell(corner_values, corner_pixels, iso):
    v = np.asarray(corner_values, dtype=float)
    if not (v.min() <= iso <= v.max()):
        return "discard"
    xy = np.asarray(corner_pixels, dtype=float).reshape(-1, 2)
    width, height = xy.max(axis=0) - xy.min(axis=0)
    return "point" if width <= 1 and height <= 1 else "split"
""",
            "min < iso <= max",
        ),
    },
    "07.shade_point": {
        "normal not normalised": (
            """
def shade_point(gradient, light):
    n = np.asarray(gradient, dtype=float)
    l = np.asarray(light, dtype=float)
    l = l / np.linalg.norm(l)
    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ l)))
""",
            "length 1",
        ),
        "inward normal": (
            """
def shade_point(gradient, light):
    g = np.asarray(gradient, dtype=float)
    n = -g / np.linalg.norm(g)
    l = np.asarray(light, dtype=float)
    l = l / np.linalg.norm(l)
    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ l)))
""",
            "points inward",
        ),
        "light not normalised": (
            """
def shade_point(gradient, light):
    g = np.asarray(gradient, dtype=float)
    n = g / np.linalg.norm(g)
    return np.append(n, 0.15 + 0.85 * max(0.0, float(n @ np.asarray(light, dtype=float))))
""",
            "light direction too",
        ),
        "no clamp": (
            """
def shade_point(gradient, light):
    g = np.asarray(gradient, dtype=float)
    n = g / np.linalg.norm(g)
    l = np.asarray(light, dtype=float)
    l = l / np.linalg.norm(l)
    return np.append(n, 0.15 + 0.85 * float(n @ l))
""",
            "max(0, n . l)",
        ),
        "two-sided": (
            """
def shade_point(gradient, light):
    g = np.asarray(gradient, dtype=float)
    n = g / np.linalg.norm(g)
    l = np.asarray(light, dtype=float)
    l = l / np.linalg.norm(l)
    return np.append(n, 0.15 + 0.85 * abs(float(n @ l)))
""",
            "|n . l|",
        ),
    },
}


@pytest.mark.parametrize("exercise_id", sorted(CORRECT))
def test_a_correct_independent_implementation_passes_everything(exercise_id):
    assert_passes(exercise_id, CORRECT[exercise_id])


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(WRONG))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("07", 13)
