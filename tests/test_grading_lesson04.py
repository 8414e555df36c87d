"""The graders of lesson 04 are tested: a correct independent implementation passes; each typical
mistake, written as a student would write it, loses points and gets its hint; stubs score zero."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

ORDER = "ORDER = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]\n"

CORRECT_INDEX = (
    ORDER
    + """
def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << n for n, (a, b, d) in enumerate(ORDER) if c[a, b, d] >= iso)
"""
)

WRONG_INDEX = {
    "binary order": (
        """
def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << (a + 2 * b + 4 * d) for a in (0, 1) for b in (0, 1) for d in (0, 1) if c[a, b, d] >= iso)
""",
        "corner bits are in the wrong order",
    ),
    "ravel order": (
        """
def cube_index(corners, iso):
    flat = np.asarray(corners).ravel()
    return int(sum(1 << n for n in range(8) if flat[n] >= iso))
""",
        "corners.ravel()",
    ),
    "strict": (
        ORDER
        + """
def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << n for n, (a, b, d) in enumerate(ORDER) if c[a, b, d] > iso)
""",
        "must count as above",
    ),
    "complement": (
        ORDER
        + """
def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << n for n, (a, b, d) in enumerate(ORDER) if c[a, b, d] < iso)
""",
        "BELOW the iso-value",
    ),
}

CORRECT_EDGE = """
def edge_vertex(p0, p1, v0, v1, iso):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    return p0 + (iso - v0) / (v1 - v0) * (p1 - p0)
"""

WRONG_EDGE = {
    "midpoint": (
        """
def edge_vertex(p0, p1, v0, v1, iso):
    return (np.asarray(p0, float) + np.asarray(p1, float)) / 2
""",
        "midpoint",
    ),
    "other end": (
        """
def edge_vertex(p0, p1, v0, v1, iso):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    t = (iso - v0) / (v1 - v0)
    return p1 + t * (p0 - p1)
""",
        "measured from p0",
    ),
    "no subtraction": (
        """
def edge_vertex(p0, p1, v0, v1, iso):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    return p0 + iso / v1 * (p1 - p0)
""",
        "subtract v0",
    ),
}

GEOMETRY = """
EDGES = [(0, 1), (1, 2), (3, 2), (0, 3), (4, 5), (5, 6), (7, 6), (4, 7), (0, 4), (1, 5), (3, 7), (2, 6)]
FACES = [[4, 7, 3, 0], [1, 2, 6, 5], [1, 5, 4, 0], [3, 7, 6, 2], [3, 2, 1, 0], [4, 5, 6, 7]]
FACE_EDGES = [[7, 10, 3, 8], [1, 11, 5, 9], [9, 4, 8, 0], [10, 6, 11, 2], [2, 1, 0, 3], [4, 5, 6, 7]]
"""

WALK = (
    GEOMETRY
    + """
def polygons(config, steps=(1, 2, 3), all_loops=True):
    above = [(config >> n) & 1 for n in range(8)]
    crossed = [e for e, (a, b) in enumerate(EDGES) if above[a] != above[b]]
    unused, loops = set(crossed), []
    while unused:
        first = edge = min(unused)
        loop = []
        while True:
            loop.append(edge)
            unused.discard(edge)
            for f in range(6):
                if edge in FACE_EDGES[f]:
                    m = FACE_EDGES[f].index(edge)
                    if above[FACES[f][m]] and not above[FACES[f][(m + 1) % 4]]:
                        break  # the face on the edge's right, seen from outside
            for step in steps:  # clockwise around that face
                nxt = FACE_EDGES[f][(m - step) % 4]
                if nxt in crossed:
                    break
            edge = nxt
            if edge == first:
                break
        loops.append(loop)
        if not all_loops:
            break
    return loops
"""
)

CORRECT_TABLE = (
    WALK
    + """
def table_entry(config):
    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, len(p) - 1)]
"""
)

WRONG_TABLE = {
    "reversed": (
        WALK
        + """
def table_entry(config):
    return [(p[0], p[i + 1], p[i]) for p in polygons(config) for i in range(1, len(p) - 1)]
""",
        "wrong way round",
    ),
    "first polygon only": (
        WALK
        + """
def table_entry(config):
    return [(p[0], p[i], p[i + 1]) for p in polygons(config, all_loops=False) for i in range(1, len(p) - 1)]
""",
        "start again at an unused",
    ),
    "fan one short": (
        WALK
        + """
def table_entry(config):
    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, max(len(p) - 2, 2))]
""",
        "n - 2 triangles",
    ),
}

CORRECT_MC = (
    ORDER
    + GEOMETRY
    + """
def small_marching_cubes(data, iso, table):
    data = np.asarray(data, float)
    nx, ny, nz = data.shape
    vertices, faces, index = [], [], {}
    for i in range(nx - 1):
        for j in range(ny - 1):
            for k in range(nz - 1):
                corner = [(i + a, j + b, k + c) for a, b, c in ORDER]
                config = sum(1 << n for n, p in enumerate(corner) if data[p] >= iso)
                row = table[config]
                for t in range(0, 15, 3):
                    if row[t] < 0:
                        break
                    tri = []
                    for e in row[t:t + 3]:
                        p, q = corner[EDGES[e][0]], corner[EDGES[e][1]]
                        if (p, q) not in index:
                            s = (iso - data[p]) / (data[q] - data[p])
                            vertices.append([p[d] + s * (q[d] - p[d]) for d in range(3)])
                            index[(p, q)] = len(vertices) - 1
                        tri.append(index[(p, q)])
                    faces.append(tri)
    return np.array(vertices).reshape(-1, 3), np.array(faces, dtype=int).reshape(-1, 3)
"""
)

WRONG_MC = {
    "midpoint": (CORRECT_MC.replace("s = (iso - data[p]) / (data[q] - data[p])", "s = 0.5"), "midpoints"),
    "not shared": (CORRECT_MC.replace("if (p, q) not in index:", "if True:"), "ONE vertex shared"),
    "binary order": (
        CORRECT_MC.replace(
            "config = sum(1 << n for n, p in enumerate(corner) if data[p] >= iso)",
            "config = sum(1 << (a + 2 * b + 4 * c) for a in (0, 1) for b in (0, 1) for c in (0, 1) "
            "if data[i + a, j + b, k + c] >= iso)",
        ),
        "wrong order",
    ),
    "reversed": (CORRECT_MC.replace("faces.append(tri)", "faces.append(tri[::-1])"), "wound the other way"),
    "last layer missing": (
        CORRECT_MC.replace("for i in range(nx - 1):", "for i in range(nx - 2):"),
        "skipped a layer",
    ),
}

CATALOGUE = {
    "04.cube_index": WRONG_INDEX,
    "04.edge_vertex": WRONG_EDGE,
    "04.table_entry": WRONG_TABLE,
    "04.small_marching_cubes": WRONG_MC,
}


@pytest.mark.parametrize(
    ("exercise_id", "source"),
    [("04.cube_index", CORRECT_INDEX), ("04.edge_vertex", CORRECT_EDGE), ("04.table_entry", CORRECT_TABLE),
     ("04.small_marching_cubes", CORRECT_MC)],
)  # fmt: skip
def test_a_correct_independent_implementation_passes_everything(exercise_id, source):
    assert_passes(exercise_id, source)


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("04", 12)
