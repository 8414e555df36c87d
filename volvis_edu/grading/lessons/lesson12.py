"""Lesson 12 — the CT pipeline: connected components, joining contours, Taubin smoothing, VTK's opacity
unit distance, the Hausdorff error."""

from __future__ import annotations

import numpy as np

from ...contour_connect import connect_contours
from ...mesh_cleanup import smooth_taubin
from ...rendering.compositing import correct_opacity
from ...segmentation import label_components
from ..compare import close, exact
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 12.label_components — 6-connected components of a 3D mask
# ---------------------------------------------------------------------------------------------


def _label_reference(mask) -> np.ndarray:
    """6-connected components numbered 1, 2, ... in the order of their first voxel in C order."""
    return label_components(mask, connectivity=6)[1]


def _bone_mask(size, seed: int) -> np.ndarray:
    """The head phantom's bone (and everything denser than blood), thresholded: one big component and crumbs."""
    from datasets_gen import head_phantom

    return head_phantom(size=size, seed=seed).data >= 185


def _label_cases():
    diagonal = np.zeros((3, 3, 3), dtype=bool)
    diagonal[0, 0, 0] = diagonal[1, 1, 0] = diagonal[2, 2, 2] = diagonal[2, 1, 2] = (
        True  # edge and face contact
    )
    wrap = np.zeros((5, 4, 3), dtype=bool)
    wrap[0, 1, 1] = wrap[4, 1, 1] = wrap[2, 0, 2] = wrap[2, 3, 2] = True  # opposite faces: no wrap-around
    order = np.zeros((4, 5, 6), dtype=bool)
    order[3, 0, 0] = True  # last along x, first along z
    order[0, 4, 5] = True  # first in C order
    order[1, 2, 0:4] = True  # a rod along z
    order[1, 0:4, 3] = True  # a rod along y crossing it: one component shaped like a T
    snake = np.zeros((4, 4, 4), dtype=bool)
    snake[0, :, 0] = snake[:, 3, 0] = snake[3, 3, :] = True  # one path that turns around every axis
    snake[0, 0, 2] = True  # beside the path, touching none of it
    rng = np.random.default_rng(12)
    return [
        Case("voxels touching along an edge or a corner are not neighbours", (diagonal,)),
        Case("opposite faces of the grid do not touch", (wrap,)),
        Case("numbered in order of first voxel, C order (x slowest)", (order,)),
        Case("a path turning around every axis, and a loner", (snake,)),
        Case("random voxels, 30 % set", (rng.uniform(size=(7, 6, 5)) < 0.3,)),
        Case("the bone of the head phantom, 24^3", (_bone_mask(24, 0),)),
    ]


def _label_hidden(rng):
    cases = []
    for k in range(3):
        shape = tuple(int(s) for s in rng.integers(3, 10, 3))
        cases.append(Case(f"random mask {k}", (rng.uniform(size=shape) < rng.uniform(0.2, 0.45),)))
    cases.append(
        Case(
            "the phantom's bone, another seed",
            (_bone_mask(int(rng.integers(16, 24)), int(rng.integers(1 << 20))),),
        )
    )
    return cases


_LABEL_CORRECT = """
def label_components(mask):
    mask = np.asarray(mask, dtype=bool)
    nx, ny, nz = mask.shape
    labels = np.zeros(mask.shape, dtype=int)
    current = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if not mask[i, j, k] or labels[i, j, k]:
                    continue
                current += 1
                labels[i, j, k] = current
                queue = [(i, j, k)]
                while queue:
                    a, b, c = queue.pop(0)
                    for da, db, dc in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
                        p, q, r = a + da, b + db, c + dc
                        if 0 <= p < nx and 0 <= q < ny and 0 <= r < nz and mask[p, q, r] and not labels[p, q, r]:
                            labels[p, q, r] = current
                            queue.append((p, q, r))
    return labels
"""

# The same flood fill written per axis and step (a stack, np.nonzero's C order): the base of the
# mistakes below that step off the grid or renumber.
_LABEL_BY_AXES = """
def label_components(mask):
    mask = np.asarray(mask, dtype=bool)
    labels = np.zeros(mask.shape, dtype=int)
    current = 0
    for start in zip(*np.nonzero(mask)):
        if labels[start]:
            continue
        current += 1
        labels[start] = current
        todo = [start]
        while todo:
            here = todo.pop()
            for axis in range(3):
                for step in (-1, 1):
                    n = list(here)
                    n[axis] += step
                    if 0 <= n[axis] < mask.shape[axis] and mask[tuple(n)] and not labels[tuple(n)]:
                        labels[tuple(n)] = current
                        todo.append(tuple(n))
    return labels
"""

_NEIGHBOURS_6 = "((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))"
_NEIGHBOURS_26 = (
    "[(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)]"
)

register(
    Exercise(
        id="12.label_components",
        function="label_components",
        signature="label_components(mask) -> int array like mask",
        points=3,
        summary="label the 6-connected components of a 3D boolean mask: two set voxels are neighbours when "
        "they share a face (one index differs by 1, no wrap-around); 0 for unset voxels, components "
        "numbered 1, 2, ... in the order of their first voxel in C order (i, then j, then k)",
        reference=_label_reference,
        public_cases=_label_cases,
        hidden_cases=_label_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "26-connectivity",
                variant(_LABEL_CORRECT, (_NEIGHBOURS_6, _NEIGHBOURS_26)),
                "you joined voxels that touch only along an edge or at a corner (26-connectivity); here "
                "neighbours share a face: the 6 offsets (+-1, 0, 0), (0, +-1, 0), (0, 0, +-1)",
            ),
            Mistake(
                "wraps around",
                variant(
                    _LABEL_BY_AXES,
                    (
                        "                    n[axis] += step\n"
                        "                    if 0 <= n[axis] < mask.shape[axis] and mask[tuple(n)] and not labels[tuple(n)]:\n"
                        "                        labels[tuple(n)] = current\n"
                        "                        todo.append(tuple(n))\n",
                        "                    n[axis] = (n[axis] + step) % mask.shape[axis]\n"
                        "                    n = tuple(n)\n"
                        "                    if mask[n] and not labels[n]:\n"
                        "                        labels[n] = current\n"
                        "                        todo.append(n)\n",
                    ),
                ),
                "index -1 is the LAST voxel in Python, and a modulo wraps around too: a voxel on one face of "
                "the grid is not next to the opposite face; skip neighbours outside 0 <= index < shape",
            ),
            Mistake(
                "slice by slice",
                """
def label_components(mask):
    mask = np.asarray(mask, dtype=bool)
    labels = np.zeros(mask.shape, dtype=int)
    current = 0
    for k in range(mask.shape[2]):
        for i in range(mask.shape[0]):
            for j in range(mask.shape[1]):
                if not mask[i, j, k] or labels[i, j, k]:
                    continue
                current += 1
                labels[i, j, k] = current
                todo = [(i, j)]
                while todo:
                    a, b = todo.pop()
                    for p, q in ((a + 1, b), (a - 1, b), (a, b + 1), (a, b - 1)):
                        if 0 <= p < mask.shape[0] and 0 <= q < mask.shape[1] and mask[p, q, k] and not labels[p, q, k]:
                            labels[p, q, k] = current
                            todo.append((p, q))
    return labels
""",
                "you labelled each slice on its own: a voxel's neighbours include the voxels above and below "
                "it in the next slices, (0, 0, +-1)",
            ),
            Mistake(
                "numbered from 0",
                variant(_LABEL_CORRECT, ("    return labels\n", "    return labels - (labels > 0)\n")),
                "0 means background: the first component is 1",
            ),
            Mistake(
                "numbered by size",
                variant(
                    _LABEL_BY_AXES,
                    (
                        "    return labels\n",
                        "    sizes = np.bincount(labels.ravel())[1:]\n"
                        "    rank = np.zeros(current + 1, dtype=int)\n"
                        '    rank[1:][np.argsort(-sizes, kind="stable")] = np.arange(1, current + 1)\n'
                        "    return rank[labels]\n",
                    ),
                ),
                "the components are right but numbered by size; number them in the order of their first voxel "
                "in C order, as np.nonzero lists the voxels",
            ),
            Mistake(
                "scan order k first",
                """
def label_components(mask):
    mask = np.asarray(mask, dtype=bool)
    labels = np.zeros(mask.shape, dtype=int)
    current = 0
    for k in range(mask.shape[2]):
        for j in range(mask.shape[1]):
            for i in range(mask.shape[0]):
                if not mask[i, j, k] or labels[i, j, k]:
                    continue
                current += 1
                labels[i, j, k] = current
                todo = [(i, j, k)]
                while todo:
                    a, b, c = todo.pop()
                    for p, q, r in ((a + 1, b, c), (a - 1, b, c), (a, b + 1, c), (a, b - 1, c), (a, b, c + 1), (a, b, c - 1)):
                        if 0 <= p < mask.shape[0] and 0 <= q < mask.shape[1] and 0 <= r < mask.shape[2] and mask[p, q, r] and not labels[p, q, r]:
                            labels[p, q, r] = current
                            todo.append((p, q, r))
    return labels
""",
                "the components are right but numbered in another order: C order runs i slowest and k fastest "
                "(for i: for j: for k:), the order of np.nonzero",
            ),
        ],
        alternatives=[_LABEL_CORRECT, _LABEL_BY_AXES],
        generic_hint="labels = zeros; for each set voxel in C order not labelled yet: a new label, then a "
        "flood fill (a stack or a queue) over the 6 face neighbours inside the grid that are set and unlabelled",
        rules=[
            Rule(
                "neighbours share a face (6-connectivity)",
                "voxels touching along an edge or a corner are not neighbours",
                mistake="26-connectivity",
            ),
            Rule(
                "no wrap-around at the grid's faces",
                "opposite faces of the grid do not touch",
                mistake="wraps around",
            ),
            Rule(
                "components numbered 1, 2, ... by their first voxel in C order",
                "numbered in order of first voxel, C order (x slowest)",
                mistake="scan order k first",
            ),
        ],
        timeout=10.0,
    )
)

# ---------------------------------------------------------------------------------------------
# 12.join_contours — the shortest-diagonal band between two closed contours
# ---------------------------------------------------------------------------------------------


def _join_reference(a, b) -> np.ndarray:
    """Christiansen & Sederberg's greedy tiling (the cases start b at its point nearest to a[0])."""
    return connect_contours(a, b, z_a=0.0, z_b=1.0, method="shortest-diagonal").faces


def _aligned(a, b):
    """b started at its point nearest to a[0], as the exercise's caller does. The longer contour
    is a: connect_contours walks the longer one as its first (for its optimal search), which for
    the greedy rule is the exercise's order only when a is not the shorter."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if len(b) > len(a):
        a, b = b, a
    return a, np.roll(b, -int(np.argmin(np.linalg.norm(b - a[0], axis=1))), axis=0)


def _circle(k, radius=1.0, centre=(0.0, 0.0), phase=0.0, squash=1.0):
    t = phase + 2 * np.pi * np.arange(k) / k
    return np.column_stack([centre[0] + radius * np.cos(t), centre[1] + squash * radius * np.sin(t)])


def _star(rng, k):
    # Jittered even angles: every gap under pi, so the star runs counter-clockwise round its
    # centre as the lesson's contours do, and the greedy rule never fans one point to a whole contour.
    t = 2 * np.pi * (np.arange(k) + rng.uniform(-0.35, 0.35, k)) / k
    r = rng.uniform(0.6, 1.4, k)
    return np.column_stack([r * np.cos(t), r * np.sin(t)]) + rng.normal(0, 0.1, 2)


def _skin_contours(size: int, seed: int, k0: int):
    """The anatomical head's skin on two neighbouring slices by marching squares: counter-clockwise,
    the first started at its +x point, the second at its point nearest to that."""
    from datasets_gen import anatomical_head

    from ...squares import marching_squares

    head = anatomical_head(size=size, seed=seed)
    out = []
    for k in (k0, k0 + 1):
        lines = marching_squares(head.data[:, :, k].astype(np.float32), -500.0)
        line = max(lines, key=len).astype(np.float64)
        line = line[:-1] if np.allclose(line[0], line[-1]) else line  # closed: no repeated point
        x, y = line[:, 0], line[:, 1]
        if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0:
            line = line[::-1]
        out.append(np.roll(line, -int(np.argmax(line[:, 0])), axis=0))
    return _aligned(*out)


def _join_cases():
    square = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    return [
        Case("two squares of 4 points, the same size: every choice is a tie", (square, square * 1.0)),
        Case("8 points on a circle, 5 on a smaller one", (_circle(8), _circle(5, 0.6))),
        Case(
            "7 points on a shifted ellipse, then 3",
            _aligned(_circle(7, 1.2, (0.3, 0.1), 0.2, 0.6), _circle(3, 0.5)),
        ),
        Case("6 points below 6 turned by a third of a step", (_circle(6), _circle(6, 1.0, phase=np.pi / 9))),
        Case("the anatomical head's skin on slices 20 and 21 of 40", _skin_contours(40, 0, 20)),
    ]


def _join_hidden(rng):
    cases = [
        Case(
            f"random star contours {k}",
            _aligned(_star(rng, int(rng.integers(4, 14))), _star(rng, int(rng.integers(4, 14)))),
        )
        for k in range(3)
    ]
    cases.append(
        Case(
            "the head's skin, other slices",
            _skin_contours(32, int(rng.integers(1 << 20)), int(rng.integers(8, 22))),
        )
    )
    return cases


_JOIN_CORRECT = """
def join_contours(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    i = j = 0
    faces = []
    while i + j < n + m:
        if i == n:
            step_on_a = False
        elif j == m:
            step_on_a = True
        else:
            new_span_a = math.dist(a[(i + 1) % n], b[j % m])
            new_span_b = math.dist(a[i % n], b[(j + 1) % m])
            step_on_a = new_span_a <= new_span_b
        if step_on_a:
            faces.append([i % n, n + j % m, (i + 1) % n])
            i += 1
        else:
            faces.append([i % n, n + j % m, n + (j + 1) % m])
            j += 1
    return np.array(faces)
"""

_STEP_CHOICE = "            step_on_a = new_span_a <= new_span_b\n"

register(
    Exercise(
        id="12.join_contours",
        function="join_contours",
        signature="join_contours(a, b) -> int array (len(a) + len(b), 3)",
        points=3,
        summary="tile the band between two closed contours a (n, 2) and b (m, 2) by the shortest diagonal: "
        "start with the span a[0]-b[0]; at each step make the triangle (a_i, b_j, a_i+1) if the new span "
        "a_i+1-b_j is no longer than a_i-b_j+1 (a tie steps on a), else (a_i, b_j, b_j+1); once a contour "
        "has gone all the way round, step on the other; vertex indices into np.vstack([a, b]) (b's from n), "
        "triangles in the order they are made",
        reference=_join_reference,
        public_cases=_join_cases,
        hidden_cases=_join_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "longest diagonal",
                variant(_JOIN_CORRECT, (_STEP_CHOICE, "            step_on_a = new_span_a >= new_span_b\n")),
                "you kept the LONGER span; the shortest-diagonal rule steps on the contour whose new span is "
                "shorter (new_span_a <= new_span_b steps on a)",
            ),
            Mistake(
                "ties step on b",
                variant(_JOIN_CORRECT, (_STEP_CHOICE, "            step_on_a = new_span_a < new_span_b\n")),
                "when both new spans have the same length, step on a (<=, not <)",
            ),
            Mistake(
                "band not closed",
                variant(_JOIN_CORRECT, ("    while i + j < n + m:\n", "    while i + j < n + m - 2:\n")),
                "the contours are closed: go on until both have gone all the way round, back to a[0] and "
                "b[0], which makes len(a) + len(b) triangles",
            ),
            Mistake(
                "b's indices not offset",
                """
def join_contours(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    i = j = 0
    faces = []
    while i < n or j < m:
        if j == m or (i < n and math.dist(a[(i + 1) % n], b[j % m]) <= math.dist(a[i % n], b[(j + 1) % m])):
            faces.append([i % n, j % m, (i + 1) % n])
            i += 1
        else:
            faces.append([i % n, j % m, (j + 1) % m])
            j += 1
    return np.array(faces)
""",
                "the vertices are np.vstack([a, b]): b's point j has index len(a) + j",
            ),
            Mistake(
                "zipper",
                """
def join_contours(a, b):
    n, m = len(a), len(b)
    i = j = 0
    faces = []
    while i < n or j < m:
        if j == m or (i < n and i * m <= j * n):
            faces.append([i % n, n + j % m, (i + 1) % n])
            i += 1
        else:
            faces.append([i % n, n + j % m, n + (j + 1) % m])
            j += 1
    return np.array(faces)
""",
                "you advanced by the contours' lengths, not by the spans' lengths: compare the two new "
                "spans a_i+1-b_j and a_i-b_j+1 and keep the shorter",
            ),
            Mistake(
                "triangles turned the other way",
                variant(
                    _JOIN_CORRECT,
                    ("[i % n, n + j % m, (i + 1) % n]", "[i % n, (i + 1) % n, n + j % m]"),
                    ("[i % n, n + j % m, n + (j + 1) % m]", "[i % n, n + (j + 1) % m, n + j % m]"),
                ),
                "the order of a triangle's corners fixes which side faces out: (a_i, b_j, a_i+1) and "
                "(a_i, b_j, b_j+1), as the text gives them",
            ),
        ],
        alternatives=[_JOIN_CORRECT],
        generic_hint="i = j = 0; while i < n or j < m: step on a if j == m or (i < n and "
        "|a[i+1] - b[j]| <= |a[i] - b[j+1]|) (indices modulo n and m); "
        "on a: (i, n+j, i+1), on b: (i, n+j, n+j+1)",
        rules=[
            Rule(
                "a tie steps on a",
                "two squares of 4 points, the same size: every choice is a tie",
                mistake="ties step on b",
            ),
            Rule(
                "closed contours: len(a) + len(b) triangles, back to the first span",
                "8 points on a circle, 5 on a smaller one",
                mistake="band not closed",
            ),
            Rule(
                "triangles (a_i, b_j, a_i+1) and (a_i, b_j, b_j+1)",
                "8 points on a circle, 5 on a smaller one",
                mistake="triangles turned the other way",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 12.taubin_step — one lambda | mu step of Taubin's smoothing
# ---------------------------------------------------------------------------------------------


def _taubin_reference(vertices, faces, lam, mu) -> np.ndarray:
    """One Taubin step: a Laplacian step with lam, then one with mu from the moved vertices."""
    mesh = smooth_taubin(vertices, faces, iterations=1, lam=lam, mu=mu, keep_boundary=False)
    return mesh.vertices.astype(np.float64)


def _bumpy_sphere(size: int, seed: int):
    """A marching-cubes sphere of a noisy field: the staircase and noise Taubin is meant to remove."""
    from datasets_gen import sphere

    from ...cubes import marching_cubes

    vol = sphere(size=size)
    rng = np.random.default_rng(seed)
    noisy = vol.with_data(vol.data + rng.normal(0, 0.02, vol.shape).astype(np.float32))
    mesh = marching_cubes(noisy, 0.0, normals=False)
    return mesh.vertices.astype(np.float64), mesh.faces.astype(np.int64)


def _patch():
    """An open 3 x 4 grid of vertices, bumped: boundary edges belong to one triangle only."""
    x, y = np.meshgrid(np.arange(3.0), np.arange(4.0), indexing="ij")
    z = np.array([[0, 0.3, 0, 0.1], [0.2, 1.0, -0.4, 0], [0, 0.1, 0.5, 0]])
    v = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    faces = []
    for i in range(2):
        for j in range(3):
            p = i * 4 + j
            faces += [[p, p + 4, p + 5], [p, p + 5, p + 1]]
    return v, np.array(faces)


def _taubin_cases():
    tet = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 3]])
    tet_faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    patch_v, patch_f = _patch()
    spare_v = np.vstack([tet, [[5.0, 5.0, 5.0]]])  # a vertex no triangle uses
    bumpy_v, bumpy_f = _bumpy_sphere(10, 0)
    return [
        Case("a tetrahedron, lambda 0.5, mu -0.53", (tet, tet_faces, 0.5, -0.53)),
        Case("an open, bumped 3 x 4 patch", (patch_v, patch_f, 0.33, -0.34)),
        Case("a vertex that no triangle uses stays where it is", (spare_v, tet_faces, 0.6, -0.62)),
        Case("a noisy marching-cubes sphere, 10^3", (bumpy_v, bumpy_f, 0.5, -0.53)),
    ]


def _taubin_hidden(rng):
    v, f = _bumpy_sphere(int(rng.integers(8, 12)), int(rng.integers(1 << 20)))
    pv, pf = _patch()
    lam = float(rng.uniform(0.3, 0.7))
    mu = -lam / (1 - lam * float(rng.uniform(0.05, 0.1)))
    return [
        Case("a noisy sphere", (v, f, lam, mu)),
        Case("a jittered patch", (pv + rng.normal(0, 0.1, pv.shape), pf, lam, mu)),
    ]


_TAUBIN_CORRECT = """
def taubin_step(vertices, faces, lam, mu):
    v = np.array(vertices, dtype=float)
    neighbours = [set() for _ in range(len(v))]
    for a, b, c in np.asarray(faces):
        neighbours[a] |= {b, c}
        neighbours[b] |= {a, c}
        neighbours[c] |= {a, b}
    for factor in (lam, mu):
        new = v.copy()
        for p, ring in enumerate(neighbours):
            if ring:
                mean = v[sorted(ring)].mean(axis=0)
                new[p] = v[p] + factor * (mean - v[p])
        v = new
    return v
"""

register(
    Exercise(
        id="12.taubin_step",
        function="taubin_step",
        signature="taubin_step(vertices, faces, lam, mu) -> array (n, 3)",
        points=2,
        summary="one step of Taubin's smoothing: every vertex moves by lam * (mean of its edge neighbours - "
        "itself), all at once; then again with mu (negative) from the moved positions; neighbours share an "
        "edge, each counted once; a vertex in no triangle stays",
        reference=_taubin_reference,
        public_cases=_taubin_cases,
        hidden_cases=_taubin_hidden,
        compare=close(rtol=1e-6, atol=1e-6, components="x y z"),  # the library works in float32
        mistakes=[
            Mistake(
                "both passes from the start",
                """
def taubin_step(vertices, faces, lam, mu):
    v = np.array(vertices, dtype=float)
    neighbours = [set() for _ in range(len(v))]
    for a, b, c in np.asarray(faces):
        neighbours[a] |= {b, c}
        neighbours[b] |= {a, c}
        neighbours[c] |= {a, b}
    new = v.copy()
    for p, ring in enumerate(neighbours):
        if ring:
            change = v[sorted(ring)].mean(axis=0) - v[p]
            new[p] = v[p] + lam * change + mu * change
    return new
""",
                "the mu pass starts from the positions the lam pass produced, not from the original vertices "
                "(lam + mu in one step is almost no smoothing at all)",
            ),
            Mistake(
                "Laplacian only",
                variant(_TAUBIN_CORRECT, ("    for factor in (lam, mu):\n", "    for factor in (lam,):\n")),
                "after the shrinking lam step comes the inflating mu step (mu < 0): without it this is plain "
                "Laplacian smoothing, which shrinks the mesh",
            ),
            Mistake(
                "mu's sign flipped",
                variant(
                    _TAUBIN_CORRECT, ("    for factor in (lam, mu):\n", "    for factor in (lam, -mu):\n")
                ),
                "mu is already negative: use it as it is, v + mu * (mean - v), which pushes the vertex away "
                "from its neighbours",
            ),
            Mistake(
                "neighbours counted once per triangle",
                """
def taubin_step(vertices, faces, lam, mu):
    v = np.array(vertices, dtype=float)
    f = np.asarray(faces)
    for factor in (lam, mu):
        total = np.zeros_like(v)
        count = np.zeros(len(v))
        for a, b, c in f:
            for p, q in ((a, b), (b, c), (c, a)):
                total[p] += v[q]
                total[q] += v[p]
                count[p] += 1
                count[q] += 1
        moved = count > 0
        v[moved] += factor * (total[moved] / count[moved, None] - v[moved])
    return v
""",
                "an edge inside the mesh belongs to two triangles, one on the border to one: collect each "
                "vertex's neighbours as a set, so that each counts once",
            ),
            Mistake(
                "itself in the mean",
                variant(
                    _TAUBIN_CORRECT,
                    (
                        "                mean = v[sorted(ring)].mean(axis=0)\n",
                        "                mean = v[sorted(ring | {p})].mean(axis=0)\n",
                    ),
                ),
                "the umbrella operator averages the NEIGHBOURS only; the vertex itself is not one of them",
            ),
            Mistake(
                "moved in place",
                variant(_TAUBIN_CORRECT, ("        new = v.copy()\n", "        new = v\n")),
                "every vertex must move from the positions before this pass: write the new positions into a "
                "copy, not into the array you are still reading",
            ),
        ],
        alternatives=[_TAUBIN_CORRECT],
        generic_hint="neighbours = a set per vertex from the triangles' edges; for factor in (lam, mu): "
        "new = v.copy(); new[p] = v[p] + factor * (mean(v[neighbours[p]]) - v[p]); v = new",
        rules=[
            Rule(
                "each edge neighbour counts once",
                "an open, bumped 3 x 4 patch",
                mistake="neighbours counted once per triangle",
            ),
            Rule("a vertex in no triangle stays", "a vertex that no triangle uses stays where it is"),
            Rule(
                "the mu pass starts where the lam pass ended",
                "a tetrahedron, lambda 0.5, mu -0.53",
                mistake="both passes from the start",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 12.vtk_opacity_points — step 1 of VTK's three: opacities for the property's unit distance
# ---------------------------------------------------------------------------------------------


def _vtk_points_reference(opacity_points, designed_for, unit_distance) -> np.ndarray:
    points = np.array(opacity_points, dtype=np.float64)
    points[:, 1] = correct_opacity(points[:, 1], step=unit_distance, unit_distance=designed_for)
    return points


_CT_POINTS = [(0, 0.0), (30, 0.2), (100, 0.2), (130, 0.5), (255, 1.0)]


def _vtk_cases():
    return [
        Case(
            "the lecture's CT function, per voxel of 2 / 63, for VTK's default unit 1",
            (_CT_POINTS, 2 / 63, 1.0),
        ),
        Case(
            "designed per 2 mm, unit 1 mm (the lecture's 0.8 -> 0.553)",
            ([(0, 0.0), (50, 0.8), (100, 0.3)], 2.0, 1.0),
        ),
        Case("unit distance equal to the design: nothing changes", ([(-5, 0.1), (5, 0.9)], 0.7, 0.7)),
        Case(
            "a bone ramp for a unit 4 voxels long",
            ([(0, 0.0), (170, 0.0), (230, 0.8), (255, 0.95)], 0.5, 2.0),
        ),
    ]


def _vtk_hidden(rng):
    cases = []
    for k in range(3):
        values = np.sort(rng.uniform(-1000, 3000, int(rng.integers(2, 7))))
        alphas = rng.uniform(0, 1, len(values))
        alphas[rng.integers(len(values))] = 0.0
        pts = [(float(x), float(a)) for x, a in zip(values, alphas, strict=True)]
        cases.append(
            Case(f"random function {k}", (pts, float(rng.uniform(0.2, 3.0)), float(rng.uniform(0.2, 3.0))))
        )
    return cases


_VTK_POINTS_CORRECT = """
def vtk_opacity_points(opacity_points, designed_for, unit_distance):
    out = []
    for value, alpha in opacity_points:
        out.append([value, 1.0 - (1.0 - alpha) ** (unit_distance / designed_for)])
    return np.array(out, dtype=float)
"""

register(
    Exercise(
        id="12.vtk_opacity_points",
        function="vtk_opacity_points",
        signature="vtk_opacity_points(opacity_points, designed_for, unit_distance) -> array (k, 2)",
        points=2,
        summary="the (value, alpha) points to give VTK's vtkPiecewiseFunction when the transfer function's "
        "alphas are opacities of a slab designed_for thick and the vtkVolumeProperty's scalar opacity unit "
        "distance is unit_distance: the values unchanged, alpha -> 1 - (1 - alpha) ** (unit_distance / designed_for)",
        reference=_vtk_points_reference,
        public_cases=_vtk_cases,
        hidden_cases=_vtk_hidden,
        compare=close(rtol=1e-9, atol=1e-12, components="value alpha"),
        mistakes=[
            Mistake(
                "ratio upside down",
                variant(
                    _VTK_POINTS_CORRECT, ("(unit_distance / designed_for)", "(designed_for / unit_distance)")
                ),
                "VTK's alpha is for a slab unit_distance thick, that is unit_distance / designed_for of your "
                "slabs: the exponent is unit_distance / designed_for",
            ),
            Mistake(
                "linear",
                variant(
                    _VTK_POINTS_CORRECT,
                    (
                        "1.0 - (1.0 - alpha) ** (unit_distance / designed_for)",
                        "min(1.0, alpha * unit_distance / designed_for)",
                    ),
                ),
                "opacity does not scale linearly with thickness: transparencies multiply, so "
                "1 - alpha' = (1 - alpha) ** (unit_distance / designed_for)",
            ),
            Mistake(
                "power of the opacity",
                variant(
                    _VTK_POINTS_CORRECT,
                    (
                        "1.0 - (1.0 - alpha) ** (unit_distance / designed_for)",
                        "alpha ** (designed_for / unit_distance)",
                    ),
                ),
                "it is the transparency 1 - alpha that is raised to the power, not alpha",
            ),
            Mistake(
                "alphas only",
                "def vtk_opacity_points(opacity_points, designed_for, unit_distance):\n"
                "    a = np.array([p[1] for p in opacity_points], dtype=float)\n"
                "    return 1 - (1 - a) ** (unit_distance / designed_for)\n",
                "return the points, (value, corrected alpha) rows, as vtkPiecewiseFunction.AddPoint takes them",
            ),
        ],
        alternatives=[_VTK_POINTS_CORRECT],
        generic_hint="for each (value, alpha): (value, 1 - (1 - alpha) ** (unit_distance / designed_for))",
        rules=[
            Rule(
                "values are not changed, only alphas",
                "designed per 2 mm, unit 1 mm (the lecture's 0.8 -> 0.553)",
                mistake="alphas only",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 12.hausdorff — the symmetric Hausdorff distance between two point sets
# ---------------------------------------------------------------------------------------------


def _hausdorff_reference(a, b) -> float:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1))
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def _sphere_points(rng, n, radius=1.0):
    p = rng.normal(size=(n, 3))
    return radius * p / np.linalg.norm(p, axis=1, keepdims=True)


def _hausdorff_cases():
    rng = np.random.default_rng(1212)
    b = rng.uniform(-1, 1, (30, 3))
    outlier = np.vstack([b[:10], [[4.0, 0.0, 0.0]]])
    return [
        Case("a is 10 points of b: a to b is 0, b to a is not", (b[:10], b)),
        Case("b is 10 points of a: the other way round", (b, b[:10])),
        Case("one far point in a", (outlier, b)),
        Case(
            "two spheres, radii 1 and 1.1 (answer about 0.1)",
            (_sphere_points(rng, 200), _sphere_points(rng, 150, 1.1)),
        ),
        Case("one point each", ([[0.0, 0.0, 0.0]], [[3.0, 4.0, 12.0]])),
    ]


def _hausdorff_hidden(rng):
    return [
        Case(
            f"random sets {k}",
            (
                rng.uniform(-1, 1, (int(rng.integers(1, 40)), 3)),
                rng.normal(0, 1, (int(rng.integers(1, 40)), 3)),
            ),
        )
        for k in range(4)
    ]


_HAUSDORFF_CORRECT = """
def hausdorff(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    worst = 0.0
    for src, dst in ((a, b), (b, a)):
        for p in src:
            nearest = np.sqrt(((dst - p) ** 2).sum(axis=1)).min()
            worst = max(worst, nearest)
    return float(worst)
"""

_BOTH_WAYS = "    for src, dst in ((a, b), (b, a)):\n"

register(
    Exercise(
        id="12.hausdorff",
        function="hausdorff",
        signature="hausdorff(a, b) -> float",
        points=2,
        summary="the symmetric Hausdorff distance between point sets a (n, 3) and b (m, 3): the largest "
        "distance from a point of either set to the nearest point of the other, "
        "max(max_a min_b |a - b|, max_b min_a |a - b|)",
        reference=_hausdorff_reference,
        public_cases=_hausdorff_cases,
        hidden_cases=_hausdorff_hidden,
        compare=close(rtol=1e-9, atol=1e-12),
        mistakes=[
            Mistake(
                "a to b only",
                variant(_HAUSDORFF_CORRECT, (_BOTH_WAYS, "    for src, dst in ((a, b),):\n")),
                "you measured from a to b only; a can lie on b while b reaches far from a: take the larger of "
                "the two directions",
            ),
            Mistake(
                "b to a only",
                variant(_HAUSDORFF_CORRECT, (_BOTH_WAYS, "    for src, dst in ((b, a),):\n")),
                "you measured from b to a only; take the larger of the two directions",
            ),
            Mistake(
                "the smaller direction",
                """
def hausdorff(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1))
    return float(min(d.min(axis=1).max(), d.min(axis=0).max()))
""",
                "the symmetric distance is the LARGER of the two one-sided ones (max, not min)",
            ),
            Mistake(
                "mean distance",
                """
def hausdorff(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1))
    return float(max(d.min(axis=1).mean(), d.min(axis=0).mean()))
""",
                "that is the mean distance to the nearest point; Hausdorff is the worst one: max of the minima",
            ),
            Mistake(
                "largest distance overall",
                """
def hausdorff(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1)).max())
""",
                "each point is measured to the NEAREST point of the other set (min), and only then is the "
                "worst of those taken (max)",
            ),
            Mistake(
                "squared",
                variant(
                    _HAUSDORFF_CORRECT,
                    ("np.sqrt(((dst - p) ** 2).sum(axis=1)).min()", "((dst - p) ** 2).sum(axis=1).min()"),
                ),
                "you returned a squared distance: take the square root",
            ),
        ],
        alternatives=[_HAUSDORFF_CORRECT],
        generic_hint="d = distances between all pairs (n, m); return max(d.min(axis=1).max(), d.min(axis=0).max())",
        rules=[
            Rule(
                "symmetric: the larger of the two directions",
                "a is 10 points of b: a to b is 0, b to a is not",
                mistake="a to b only",
            ),
        ],
    )
)
