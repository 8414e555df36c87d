"""The graders of lesson 06 are tested: a correct independent implementation passes; each typical
mistake, written as a student would write it, loses points and gets its hint; stubs score zero."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT_TETS = """
CORNER = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
START, END = (0, 0, 0), (1, 1, 1)


def cube_tetrahedra(split, i, j, k):
    if split == 6:
        tets = []
        for first in range(3):
            for second in range(3):
                if second != first:
                    p1 = list(START)
                    p1[first] = 1 - p1[first]
                    p2 = list(p1)
                    p2[second] = 1 - p2[second]
                    tets.append([CORNER.index(START), CORNER.index(tuple(p1)), CORNER.index(tuple(p2)),
                                 CORNER.index(END)])
        return tets
    parity = (i + j + k) % 2
    central = [n for n, c in enumerate(CORNER) if sum(c) % 2 == parity]
    tets = [central]
    for n, c in enumerate(CORNER):
        if sum(c) % 2 != parity:
            near = [m for m in central if sum(abs(a - b) for a, b in zip(c, CORNER[m])) == 1]
            tets.append([n] + near)
    return tets
"""

WRONG_TETS = {
    "no flip": (
        CORRECT_TETS.replace("parity = (i + j + k) % 2", "parity = 0"),
        "ANY axis|parity of i + j + k",
    ),
    "parity inverted": (
        CORRECT_TETS.replace("parity = (i + j + k) % 2", "parity = (i + j + k + 1) % 2"),
        "wrong way round",
    ),
    "binary corner order": (
        CORRECT_TETS.replace(
            "CORNER = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]",
            "CORNER = [(n & 1, (n >> 1) & 1, (n >> 2) & 1) for n in range(8)]",
        ),
        "a + 2b + 4c",
    ),
    "wrong diagonal": (
        CORRECT_TETS.replace("START, END = (0, 0, 0), (1, 1, 1)", "START, END = (1, 0, 0), (0, 1, 1)"),
        "v1-v7",
    ),
    "central only": (
        CORRECT_TETS.replace("    tets = [central]\n    for", "    return [central]\n    for"),
        "four corner",
    ),
}

CORRECT_CUT = """
def tetra_triangles(points, values, iso):
    p = np.asarray(points, dtype=float)
    v = np.asarray(values, dtype=float)
    above = v >= iso
    pts = [p[a] + (iso - v[a]) / (v[b] - v[a]) * (p[b] - p[a])
           for a in range(4) for b in range(a + 1, 4) if above[a] != above[b]]
    if not pts:
        return np.zeros((0, 3, 3))
    # the gradient of the linear function through the corners points to the higher values
    grad = np.linalg.solve(np.array([p[1] - p[0], p[2] - p[0], p[3] - p[0]]), v[1:] - v[0])
    centre = np.mean(pts, axis=0)
    u = pts[0] - centre
    w = np.cross(grad, u)
    pts.sort(key=lambda q: math.atan2(np.dot(q - centre, w), np.dot(q - centre, u)))
    tris = [[pts[0], pts[n], pts[n + 1]] for n in range(1, len(pts) - 1)]
    return np.array(tris)
"""

WRONG_CUT = {
    "t from the other end": (
        CORRECT_CUT.replace(
            "p[a] + (iso - v[a]) / (v[b] - v[a]) * (p[b] - p[a])",
            "p[b] + (iso - v[a]) / (v[b] - v[a]) * (p[a] - p[b])",
        ),
        "stepped",
    ),
    "midpoints": (
        CORRECT_CUT.replace("p[a] + (iso - v[a]) / (v[b] - v[a]) * (p[b] - p[a])", "(p[a] + p[b]) / 2"),
        "midpoints",
    ),
    "orientation flipped": (
        CORRECT_CUT.replace("w = np.cross(grad, u)", "w = np.cross(u, grad)"),
        "wound the other way",
    ),
    "complement forgotten": (
        CORRECT_CUT.replace("    if not pts:", "    if not pts or above.sum() == 3:"),
        "complement case",
    ),
    "complement not reversed": (
        CORRECT_CUT.replace("w = np.cross(grad, u)", "w = np.cross(grad if above.sum() != 3 else -grad, u)"),
        "lone corner is below",
    ),
    "quadrilateral as one triangle": (
        CORRECT_CUT.replace("for n in range(1, len(pts) - 1)]", "for n in range(1, 2)]"),
        "two triangles",
    ),
    "quadrilateral out of order": (
        """
def tetra_triangles(points, values, iso):
    p = np.asarray(points, dtype=float)
    v = np.asarray(values, dtype=float)
    above = v >= iso
    pts = [p[a] + (iso - v[a]) / (v[b] - v[a]) * (p[b] - p[a])
           for a in range(4) for b in range(a + 1, 4) if above[a] != above[b]]
    grad = np.linalg.solve(np.array([p[1] - p[0], p[2] - p[0], p[3] - p[0]]), v[1:] - v[0])
    tris = []
    for n in range(1, len(pts) - 1):
        tri = [pts[0], pts[n], pts[n + 1]]
        if np.dot(np.cross(tri[1] - tri[0], tri[2] - tri[0]), grad) < 0:
            tri = [tri[0], tri[2], tri[1]]
        tris.append(tri)
    return np.array(tris).reshape(-1, 3, 3)
""",
        "cross each other",
    ),
}

CORRECT_FUSION = """
def fusion_error(p0, p1, v0, vm, v1, iso):
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    pm = (p0 + p1) / 2
    s0, sm, s1 = v0 >= iso, vm >= iso, v1 >= iso
    if s0 == s1:
        return 0.0 if sm == s0 else float("inf")
    coarse = p0 + (iso - v0) / (v1 - v0) * (p1 - p0)
    if s0 != sm:
        fine = p0 + (iso - v0) / (vm - v0) * (pm - p0)
    else:
        fine = pm + (iso - vm) / (v1 - vm) * (p1 - pm)
    return float(np.linalg.norm(fine - coarse))
"""

WRONG_FUSION = {
    "topology ignored": (
        CORRECT_FUSION.replace('return 0.0 if sm == s0 else float("inf")', "return 0.0"),
        "topological error",
    ),
    "not a distance": (
        CORRECT_FUSION.replace(
            "return float(np.linalg.norm(fine - coarse))",
            "return float(np.linalg.norm(fine - coarse) / np.linalg.norm(p1 - p0))",
        ),
        "world units",
    ),
    "coarse from the other end": (
        CORRECT_FUSION.replace(
            "coarse = p0 + (iso - v0) / (v1 - v0) * (p1 - p0)",
            "coarse = p1 + (iso - v0) / (v1 - v0) * (p0 - p1)",
        ),
        "stepped from p1",
    ),
    "fine on the wrong half": (CORRECT_FUSION.replace("if s0 != sm:", "if True:"), "different sides"),
}

CATALOGUE = {
    "06.cube_tetrahedra": WRONG_TETS,
    "06.tetra_triangles": WRONG_CUT,
    "06.fusion_error": WRONG_FUSION,
}


@pytest.mark.parametrize(
    ("exercise_id", "source"),
    [
        ("06.cube_tetrahedra", CORRECT_TETS),
        ("06.tetra_triangles", CORRECT_CUT),
        ("06.fusion_error", CORRECT_FUSION),
    ],
)
def test_a_correct_independent_implementation_passes_everything(exercise_id, source):
    assert_passes(exercise_id, "import math\n" + source)


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, "import math\n" + source, tuple(hint_words.split("|")), name=name)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("06", 10)
