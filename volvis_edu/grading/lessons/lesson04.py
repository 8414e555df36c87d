"""Lesson 04 — marching cubes: the cube index, edge interpolation, the table by walking faces, the march."""

from __future__ import annotations

import numpy as np

from ...cubes import table as T
from ...cubes.extract import edge_vertex, marching_cubes
from ...mesh import Mesh, hausdorff_distance
from ..compare import Comparator, Verdict, close, exact
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 04.cube_index — the 8-bit configuration of a cell
# ---------------------------------------------------------------------------------------------


def _corners_of(config, low=-1.0, high=1.0):
    c = np.full((2, 2, 2), low)
    for n in range(8):
        if (config >> n) & 1:
            c[tuple(T.CORNERS[n])] = high
    return c


def _index_cases():
    ramp = np.arange(8.0).reshape(2, 2, 2)  # distinct values: every corner's bit is visible
    tie = _corners_of(0b00001111)
    tie[1, 1, 1] = 0.25  # v6 exactly at the iso-value
    return [
        Case("only corner v0 above", (_corners_of(1), 0.0)),
        Case("only corner v1 = (1, 0, 0) above", (_corners_of(2), 0.0)),
        Case("only corner v3 = (0, 1, 0) above", (_corners_of(8), 0.0)),
        Case("seed 003's case 4: v0 and v6 above", (_corners_of(0b01000001), 0.0)),
        Case("seed 003's case 9: v0, v4, v5, v7 above", (_corners_of(0b10110001), 0.0)),
        Case("values 0..7 in array order, iso 3.5", (ramp, 3.5)),
        Case("a corner exactly at the iso-value counts as above", (tie, 0.25)),
        Case("all below", (np.zeros((2, 2, 2)), 1.0)),
    ]


def _index_hidden(rng):
    cases = []
    for k in range(6):
        c = rng.normal(size=(2, 2, 2))
        cases.append(Case(f"random cell {k}", (c, float(rng.normal() * 0.5))))
    c = rng.integers(0, 4, size=(2, 2, 2)).astype(float)
    cases.append(Case("integer corners, iso equal to some", (c, float(c[1, 0, 1]))))
    return cases


_CUBE_INDEX_CORRECT = """
ORDER = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]

def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << n for n, (a, b, d) in enumerate(ORDER) if c[a, b, d] >= iso)
"""

register(
    Exercise(
        id="04.cube_index",
        function="cube_index",
        signature="cube_index(corners, iso) -> int",
        points=2,
        summary="the configuration 0..255 of a cell: bit n set when corner n (numbered as in the "
        "lesson's figure) has a value >= iso; corners[a, b, c] is the value at (x, y, z) = (a, b, c)",
        reference=T.cube_index,
        public_cases=_index_cases,
        hidden_cases=_index_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "binary corner order",
                """
def cube_index(corners, iso):
    c = np.asarray(corners)
    return sum(1 << (a + 2 * b + 4 * d) for a in (0, 1) for b in (0, 1) for d in (0, 1) if c[a, b, d] >= iso)
""",
                "the corner bits are in the wrong order: you numbered the corners a + 2b + 4c, but the "
                "lesson's (Lorensen & Cline's) numbering goes round the bottom face: v0 (0,0,0), v1 (1,0,0), "
                "v2 (1,1,0), v3 (0,1,0), then v4..v7 the same at z = 1",
            ),
            Mistake(
                "array order",
                """
def cube_index(corners, iso):
    flat = np.asarray(corners).ravel()
    return int(sum(1 << n for n in range(8) if flat[n] >= iso))
""",
                "the corner bits are in the wrong order: corners.ravel() lists (0,0,0), (0,0,1), (0,1,0), ...; "
                "use the lesson's numbering v0 (0,0,0), v1 (1,0,0), v2 (1,1,0), v3 (0,1,0), v4 (0,0,1), ...",
            ),
            Mistake(
                "strict comparison",
                variant(_CUBE_INDEX_CORRECT, ("c[a, b, d] >= iso", "c[a, b, d] > iso")),
                "a corner whose value equals the iso-value must count as above (>=), not below: otherwise "
                "two neighbouring cells can classify the same sample differently",
            ),
            Mistake(
                "bits of the corners below",
                variant(_CUBE_INDEX_CORRECT, ("c[a, b, d] >= iso", "c[a, b, d] < iso")),
                "you set the bits of the corners BELOW the iso-value; set bit n when corner n is >= iso "
                "(your answer is the complement, 255 - index)",
            ),
        ],
        alternatives=[_CUBE_INDEX_CORRECT],
        generic_hint="loop over the 8 corners in the lesson's order; corner n contributes 2**n when its value is >= iso",
        rules=[
            Rule(
                "a corner exactly at iso counts as above (>=)",
                "a corner exactly at the iso-value counts as above",
                mistake="strict comparison",
            ),
            Rule(
                "bit n for corner v_n, numbered as in the table",
                "only corner v3 = (0, 1, 0) above",
                mistake="binary corner order",
            ),
            Rule(
                "the bits of the corners above (>= iso), not below",
                "only corner v0 above",
                mistake="bits of the corners below",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 04.edge_vertex — where the surface crosses an edge
# ---------------------------------------------------------------------------------------------


def _edge_cases():
    x = np.array([1.0, 0.0, 0.0])
    return [
        Case("unit x-edge, values 0 and 10, iso 2.5", (np.zeros(3), x, 0.0, 10.0, 2.5)),
        Case("the same edge, values 10 and 0", (np.zeros(3), x, 10.0, 0.0, 2.5)),
        Case(
            "an edge along z in world coordinates",
            (np.array([2.0, -1.0, 0.5]), np.array([2.0, -1.0, 1.25]), -3.0, 1.0, 0.0),
        ),
        Case(
            "negative values, iso -0.7",
            (np.array([0.0, 4.0, 0.0]), np.array([0.0, 4.5, 0.0]), -1.0, -0.2, -0.7),
        ),
        Case("iso close to one end", (np.zeros(3), np.array([0.0, 2.0, 0.0]), 5.0, 1.0, 4.9)),
        # Exercise 4 calls edge_vertex with the corners' index tuples: plain integers, not arrays.
        Case(
            "end points as tuples of integers, as exercise 4 passes them",
            ((1, 2, 3), (1, 2, 4), -1.0, 3.0, 0.0),
        ),
    ]


def _edge_hidden(rng):
    cases = []
    for k in range(6):
        p0 = rng.uniform(-5, 5, size=3)
        axis = int(rng.integers(3))
        p1 = p0.copy()
        p1[axis] += rng.uniform(0.1, 2.0)
        v0, v1 = sorted(rng.uniform(-10, 10, size=2))
        if rng.random() < 0.5:
            v0, v1 = v1, v0
        iso = float(v0 + rng.uniform(0.05, 0.95) * (v1 - v0))
        cases.append(Case(f"random edge {k}", (p0, p1, float(v0), float(v1), iso)))
    return cases


_EDGE_VERTEX_CORRECT = """
def edge_vertex(p0, p1, v0, v1, iso):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    return p0 + (iso - v0) / (v1 - v0) * (p1 - p0)
"""

register(
    Exercise(
        id="04.edge_vertex",
        function="edge_vertex",
        signature="edge_vertex(p0, p1, v0, v1, iso) -> array of shape (3,)",
        points=2,
        summary="the point of the edge from p0 (value v0) to p1 (value v1) where the linear interpolant equals iso",
        reference=edge_vertex,
        public_cases=_edge_cases,
        hidden_cases=_edge_hidden,
        compare=close(rtol=0.0, atol=1e-5),
        mistakes=[
            Mistake(
                "midpoint",
                """
def edge_vertex(p0, p1, v0, v1, iso):
    return (np.asarray(p0, float) + np.asarray(p1, float)) / 2
""",
                "your vertex is at the midpoint of the edge; it should move toward the corner whose value is "
                "closer to the iso-value: p0 + t (p1 - p0) with t = (iso - v0) / (v1 - v0)",
            ),
            Mistake(
                "t from the other end",
                """
def edge_vertex(p0, p1, v0, v1, iso):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    t = (iso - v0) / (v1 - v0)
    return p1 + t * (p0 - p1)
""",
                "t = (iso - v0) / (v1 - v0) is measured from p0 (t = 0 at p0, 1 at p1), but you stepped from p1",
            ),
            Mistake(
                "no subtraction",
                variant(_EDGE_VERTEX_CORRECT, ("(iso - v0) / (v1 - v0)", "iso / v1")),
                "the fraction is (iso - v0) / (v1 - v0), seed 003's x = i + (v - D(i)) / (D(i+1) - D(i)): "
                "subtract v0 above and below the line",
            ),
            Mistake(
                "nearest corner",
                """
def edge_vertex(p0, p1, v0, v1, iso):
    return np.asarray(p0 if abs(v0 - iso) < abs(v1 - iso) else p1, dtype=float)
""",
                "that is the corner nearer in value; the vertex lies between the corners, by linear interpolation",
            ),
            Mistake(
                "end points used as given",
                variant(
                    _EDGE_VERTEX_CORRECT, ("    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)\n", "")
                ),
                expect="np.asarray",
            ),
        ],
        alternatives=[_EDGE_VERTEX_CORRECT],
        generic_hint="t = (iso - v0) / (v1 - v0) lies in [0, 1]; the vertex is p0 + t * (p1 - p0)",
        error_hints=[
            (
                "unsupported operand type",
                "p0 and p1 may come as tuples or lists of numbers (exercise 4 passes tuples): make them "
                "arrays first, np.asarray(p0, dtype=float), then the arithmetic works",
            )
        ],
        rules=[
            Rule(
                "t = (iso - v0) / (v1 - v0) is measured from p0, whichever value is larger",
                "the same edge, values 10 and 0",
                mistake="t from the other end",
            ),
            Rule(
                "the vertex lies between the corners (linear interpolation, not the nearer corner)",
                "iso close to one end",
                mistake="nearest corner",
            ),
            Rule(
                "p0 and p1 are any 3 numbers (tuples of integers included); the answer is a float array (3,)",
                "end points as tuples of integers, as exercise 4 passes them",
                mistake="end points used as given",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 04.table_entry — one configuration's triangles by walking around the faces
# ---------------------------------------------------------------------------------------------


def _table_reference(config):
    return [tuple(t) for t in T.triangulate(T.walk_faces(int(config)))]


def _as_triangles(answer):
    try:
        arr = np.asarray(answer, dtype=np.int64).reshape(-1, 3) if len(answer) else np.zeros((0, 3), np.int64)
    except (TypeError, ValueError):
        return None
    return [tuple(int(x) for x in row) for row in arr]


def _directed_boundary(triangles):
    directed = [(t[i], t[(i + 1) % 3]) for t in triangles for i in range(3)]
    return {d for d in directed if (d[1], d[0]) not in set(directed)}, directed


def same_surface_in_cell() -> Comparator:
    """Two triangle lists of one cell describe the same oriented surface: the same loops of edges
    (any triangulation of a loop is accepted), wound the same way."""

    def compare(answer, expected) -> Verdict:
        got = _as_triangles(answer)
        if got is None:
            return Verdict(False, "your answer is not a list of triangles, each three edge numbers")
        want = [tuple(t) for t in expected]
        if any(not 0 <= e < 12 for t in got for e in t):
            return Verdict(False, "edge numbers run from 0 to 11")
        used, needed = {e for t in got for e in t}, {e for t in want for e in t}
        if used - needed:
            return Verdict(
                False, f"your triangles use edges {sorted(used - needed)}, which the surface does not cross"
            )
        if needed - used:
            return Verdict(
                False,
                f"edges {sorted(needed - used)} are crossed by the surface but in none of your triangles",
            )
        bg, directed = _directed_boundary(got)
        bw, _ = _directed_boundary(want)
        if len(set(directed)) < len(directed):
            return Verdict(
                False,
                "two of your triangles run along the same edge in the same direction: "
                "their windings disagree",
            )
        if bg == bw and len(got) == len(want):
            return Verdict(True)
        if bg == {(b, a) for a, b in bw}:
            return Verdict(False, "your polygons are right but wound the other way round")
        if len(got) != len(want):
            return Verdict(
                False, f"{len(got)} triangles, expected {len(want)} (a polygon with n edges gives n - 2)"
            )
        return Verdict(False, "your triangles join the intersected edges into different polygons")

    return compare


def _table_cases():
    return [
        Case("one corner above (config 1)", (1,)),
        Case("an edge above: v0, v1 (config 3, a quadrilateral)", (3,)),
        Case("seed 003's case 4: v0, v6 (config 65, two triangles)", (65,)),
        Case("seed 003's case 9: v0, v4, v5, v7 (config 177, a hexagon)", (177,)),
        Case("case 3 (config 5): an ambiguous face, kept apart", (5,)),
        Case("a whole face above (config 15)", (15,)),
        Case("seven corners above (config 127)", (127,)),
        Case("case 13 (config 90): every face ambiguous", (90,)),
    ]


def _table_hidden(rng):
    configs = [int(c) for c in rng.choice(np.arange(1, 255), size=8, replace=False)]
    return [Case(f"configuration {c}", (c,)) for c in configs]


def _cube_picture(case, answer, expected):
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    got = _as_triangles(answer)
    if got is None:
        return None
    mid = np.array([(T.CORNERS[a] + T.CORNERS[b]) / 2 for a, b in T.EDGES], dtype=float)
    config = int(case.args[0])
    fig = plt.figure(figsize=(8, 3.8))
    for n, (tris, title) in enumerate(((got, "yours"), ([tuple(t) for t in expected], "expected"))):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        for a, b in T.EDGES:
            ax.plot(*zip(T.CORNERS[a], T.CORNERS[b], strict=True), color="0.6", lw=1)
        for v in range(8):
            above = (config >> v) & 1
            ax.scatter(*T.CORNERS[v], s=60, color="crimson" if above else "white", edgecolor="k", zorder=5)
            ax.text(*(T.CORNERS[v] * 1.12 - 0.06), f"v{v}", fontsize=8)
        good = [t for t in tris if all(0 <= e < 12 for e in t)]
        if good:
            poly = Poly3DCollection([mid[list(t)] for t in good], alpha=0.6, facecolor="C0", edgecolor="k")
            ax.add_collection3d(poly)
        ax.set_title(f"{title}: {len(tris)} triangle(s)")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.set_box_aspect((1, 1, 1))
    fig.suptitle(f"configuration {config} (red: above)")
    return fig


_TABLE_ENTRY_CORRECT = """
EDGES = [(0, 1), (1, 2), (3, 2), (0, 3), (4, 5), (5, 6), (7, 6), (4, 7), (0, 4), (1, 5), (3, 7), (2, 6)]
FACES = [[4, 7, 3, 0], [1, 2, 6, 5], [1, 5, 4, 0], [3, 7, 6, 2], [3, 2, 1, 0], [4, 5, 6, 7]]
FACE_EDGES = [[7, 10, 3, 8], [1, 11, 5, 9], [9, 4, 8, 0], [10, 6, 11, 2], [2, 1, 0, 3], [4, 5, 6, 7]]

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

def table_entry(config):
    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, len(p) - 1)]
"""

register(
    Exercise(
        id="04.table_entry",
        function="table_entry",
        signature="table_entry(config) -> list of (e0, e1, e2) edge-number triples",
        points=3,
        summary="the triangles of one configuration, built by walking around the cube's faces (seed 000's "
        "algorithm): polygons through the intersected edges, cut into triangles, normals toward the above corners",
        reference=_table_reference,
        public_cases=_table_cases,
        hidden_cases=_table_hidden,
        compare=same_surface_in_cell(),
        mistakes=[
            Mistake(
                "reversed winding",
                variant(
                    _TABLE_ENTRY_CORRECT,
                    (
                        "    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, len(p) - 1)]\n",
                        "    return [(p[0], p[i + 1], p[i]) for p in polygons(config) for i in range(1, len(p) - 1)]\n",
                    ),
                ),
                "your polygons run the wrong way round: walk to the face on the RIGHT of each edge (going from "
                "its below corner to its above corner, seen from outside) and turn clockwise; the normals "
                "(right-hand rule) must point toward the above corners",
            ),
            Mistake(
                "first polygon only",
                variant(
                    _TABLE_ENTRY_CORRECT,
                    (
                        "    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, len(p) - 1)]\n",
                        "    return [(p[0], p[i], p[i + 1]) for p in polygons(config, all_loops=False) for i in range(1, len(p) - 1)]\n",
                    ),
                ),
                "a polygon (and its triangles) is missing: after closing one loop, start again at an unused "
                "intersected edge until every intersected edge has been used",
            ),
            Mistake(
                "fan one triangle short",
                variant(
                    _TABLE_ENTRY_CORRECT,
                    (
                        "    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, len(p) - 1)]\n",
                        "    return [(p[0], p[i], p[i + 1]) for p in polygons(config) for i in range(1, max(len(p) - 2, 2))]\n",
                    ),
                ),
                "a triangle is missing: a polygon with n edges needs n - 2 triangles (a fan from its first "
                "vertex: (p0, p1, p2), (p0, p2, p3), ..., (p0, p[n-2], p[n-1]))",
            ),
            Mistake(
                "joined on ambiguous faces",
                # Counter-clockwise around the face: on an ambiguous face that takes the other pair of edges.
                variant(_TABLE_ENTRY_CORRECT, ("steps=(1, 2, 3), all_loops", "steps=(3, 2, 1), all_loops")),
                hint="on an ambiguous face take the FIRST intersected edge clockwise: that cuts off the above "
                "corner between them (the fixed rule of the table); you joined the above corners instead",
            ),
        ],
        alternatives=[_TABLE_ENTRY_CORRECT],
        generic_hint="list the intersected edges; from an unused one, repeatedly go to the face on its right and "
        "take the next intersected edge clockwise, until you are back; then fan each polygon",
        picture=_cube_picture,
        rules=[
            Rule(
                "ambiguous faces kept apart (the face walk)",
                "case 3 (config 5): an ambiguous face, kept apart",
                mistake="joined on ambiguous faces",
            ),
            Rule(
                "a polygon of n points is n - 2 triangles",
                "a whole face above (config 15)",
                mistake="fan one triangle short",
            ),
            Rule(
                "every polygon, not only the first",
                "case 13 (config 90): every face ambiguous",
                mistake="first polygon only",
            ),
            Rule(
                "the polygons' direction (winding) is part of the answer",
                "one corner above (config 1)",
                mistake="reversed winding",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 04.small_marching_cubes — the whole march on a small volume
# ---------------------------------------------------------------------------------------------


def _mc_reference(data, iso, table):
    mesh = marching_cubes(np.asarray(data, dtype=np.float64), float(iso), method="consistent", normals=False)
    return mesh.vertices.astype(np.float64), mesh.faces.astype(np.int64)


def _as_mesh(answer):
    try:
        vertices, faces = answer
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces, dtype=np.int64)
        if f.size == 0:
            f = f.reshape(0, 3)
        return Mesh(v.reshape(-1, 3) if v.size else np.zeros((0, 3)), f)
    except (TypeError, ValueError):
        return None


def same_mesh(*, area_rtol: float = 0.01, distance: float = 0.02) -> Comparator:
    """Meshes compared by their properties, not their vertex order: shared vertices, the same holes
    (edges on the volume's border are fine), orientation, area and the Hausdorff distance."""

    def compare(answer, expected) -> Verdict:
        mine = _as_mesh(answer)
        if mine is None:
            return Verdict(
                False,
                "return (vertices, faces): an (n, 3) array of points and an (m, 3) array "
                "of vertex numbers that exist",
            )
        ref = _as_mesh(expected)
        if ref is None:  # a mistake's output used for diagnosis may be broken itself
            return Verdict(False, "the expected mesh is not valid")
        if ref.n_faces == 0 or mine.n_faces == 0:
            ok = ref.n_faces == mine.n_faces
            return Verdict(ok, "" if ok else f"{mine.n_faces} triangles, expected {ref.n_faces}")
        rm, rr = mine.check(), ref.check()
        if mine.n_vertices > 1.5 * ref.n_vertices:
            unique = len(np.unique(np.round(mine.vertices, 5), axis=0))
            return Verdict(
                False,
                f"{mine.n_vertices} vertices, but only {unique} different points (expected "
                f"{ref.n_vertices}): vertices are not shared between triangles",
            )
        d = hausdorff_distance(mine, ref)
        if d > distance:
            return Verdict(
                False, f"your surface is up to {d:.3g} away from the reference (allowed {distance})"
            )
        if rm.boundary_edges != rr.boundary_edges:
            return Verdict(
                False,
                f"{rm.boundary_edges} boundary edges where the reference has {rr.boundary_edges} "
                f"(those on the volume's border): holes, or triangles that do not share edges",
            )
        if rm.orientation_conflicts:
            return Verdict(
                False,
                f"{rm.orientation_conflicts} edges where neighbouring triangles disagree on which side is up",
            )
        if np.sign(rm.volume) != np.sign(rr.volume) and abs(rr.volume) > 1e-9:
            return Verdict(
                False, "your triangles are wound the other way: normals must point toward higher values"
            )
        if abs(rm.area - rr.area) > area_rtol * rr.area:
            return Verdict(False, f"area {rm.area:.4g}, expected {rr.area:.4g}")
        return Verdict(True)

    return compare


def _mc_cases():
    import datasets_gen as dg

    table = T.TRIANGLE_TABLE.astype(np.int64)
    sphere = np.asarray(dg.sphere(size=10, radius=0.65).data, dtype=np.float64)
    torus = np.asarray(dg.torus(size=14).data, dtype=np.float64)
    noise = np.asarray(dg.smooth_noise(size=8, seed=3, sigma=1.5).data, dtype=np.float64)
    blobs = np.asarray(dg.metaballs(size=12, n=3, seed=2).data, dtype=np.float64)
    return [
        Case("sphere, 10^3 samples", (sphere, 0.0, table)),
        Case("torus, 14^3 samples", (torus, 0.0, table)),
        Case("metaballs, 12^3, iso 0.5", (blobs, 0.5, table)),
        Case("smooth noise, 8^3 (cut by the box)", (noise, 0.2, table)),
    ]


def _mc_hidden(rng):
    import datasets_gen as dg

    table = T.TRIANGLE_TABLE.astype(np.int64)
    cases = []
    for _ in range(3):
        shape = tuple(int(n) for n in rng.integers(6, 10, size=3))
        data = np.asarray(
            dg.smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.5).data, np.float64
        )
        cases.append(Case(f"smooth noise {shape}", (data, float(rng.uniform(-0.5, 0.5)), table)))
    return cases


def _mesh_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    mine = _as_mesh(answer)
    if mine is None or mine.n_faces == 0:
        return None
    ref = Mesh(*expected)
    fig = plt.figure(figsize=(9, 4))
    for n, (mesh, title) in enumerate(((mine, "yours"), (ref, "reference"))):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        v = mesh.vertices
        ax.plot_trisurf(
            v[:, 0],
            v[:, 1],
            v[:, 2],
            triangles=mesh.faces,
            color="C0" if n else "C1",
            edgecolor="k",
            linewidth=0.2,
            alpha=0.9,
        )
        ax.set_title(f"{title}: {mesh.n_faces} triangles, {mesh.n_vertices} vertices")
        ax.set_xlabel("i")
        ax.set_ylabel("j")
        ax.set_zlabel("k")
        ax.set_box_aspect(np.ptp(ref.vertices, axis=0) + 1e-9)
    fig.suptitle(case.name)
    return fig


_SMALL_MARCHING_CUBES_CORRECT = """
ORDER = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]

EDGES = [(0, 1), (1, 2), (3, 2), (0, 3), (4, 5), (5, 6), (7, 6), (4, 7), (0, 4), (1, 5), (3, 7), (2, 6)]
FACES = [[4, 7, 3, 0], [1, 2, 6, 5], [1, 5, 4, 0], [3, 7, 6, 2], [3, 2, 1, 0], [4, 5, 6, 7]]
FACE_EDGES = [[7, 10, 3, 8], [1, 11, 5, 9], [9, 4, 8, 0], [10, 6, 11, 2], [2, 1, 0, 3], [4, 5, 6, 7]]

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

register(
    Exercise(
        id="04.small_marching_cubes",
        function="small_marching_cubes",
        signature="small_marching_cubes(data, iso, table) -> (vertices (n, 3), faces (m, 3))",
        points=5,
        summary="marching cubes on a small volume with the given 256 x 16 table: vertices in index "
        "coordinates by linear interpolation, one shared vertex per intersected edge",
        reference=_mc_reference,
        public_cases=_mc_cases,
        hidden_cases=_mc_hidden,
        compare=same_mesh(),
        timeout=20.0,
        mistakes=[
            Mistake(
                "midpoint vertices",
                variant(
                    _SMALL_MARCHING_CUBES_CORRECT, ("s = (iso - data[p]) / (data[q] - data[p])", "s = 0.5")
                ),
                "your vertices sit at the midpoints of the edges; interpolate: p0 + (iso - v0) / (v1 - v0) (p1 - p0)",
            ),
            Mistake(
                "one vertex per triangle corner",
                variant(_SMALL_MARCHING_CUBES_CORRECT, ("if (p, q) not in index:", "if True:")),
                "every intersected edge must get ONE vertex shared by all triangles that use it (a dictionary "
                "from the edge's two samples to the vertex number); new vertices per cell leave the mesh in pieces",
            ),
            Mistake(
                "corner bits in the wrong order",
                variant(
                    _SMALL_MARCHING_CUBES_CORRECT,
                    (
                        "                config = sum(1 << n for n, p in enumerate(corner) if data[p] >= iso)\n",
                        "                config = sum(1 << (a + 2 * b + 4 * c) for a in (0, 1) for b in (0, 1) for c in (0, 1) if data[i + a, j + b, k + c] >= iso)\n",
                    ),
                ),
                "the cube index uses the corners in the wrong order (a + 2b + 4c); number them as in the figure: "
                "v0 (0,0,0), v1 (1,0,0), v2 (1,1,0), v3 (0,1,0), then the same at z = 1",
            ),
            Mistake(
                "reversed triangles",
                variant(_SMALL_MARCHING_CUBES_CORRECT, ("faces.append(tri)", "faces.append(tri[::-1])")),
                "your triangles are wound the other way round: keep the table's order (e0, e1, e2)",
            ),
            Mistake(
                "last layer of cells missing",
                variant(
                    _SMALL_MARCHING_CUBES_CORRECT, ("for i in range(nx - 1):", "for i in range(nx - 2):")
                ),
                "the cells run from 0 to n - 2 along each axis (n samples make n - 1 cells): you skipped a layer",
            ),
        ],
        alternatives=[_SMALL_MARCHING_CUBES_CORRECT],
        generic_hint="for every cell: cube index, table row, and for each edge of each triangle the interpolated "
        "vertex, looked up in a dictionary keyed by the edge so that neighbouring cells share it",
        picture=_mesh_picture,
        rules=[
            Rule(
                "every cell, the last layer included",
                "smooth noise, 8^3 (cut by the box)",
                mistake="last layer of cells missing",
            ),
        ],
    )
)
