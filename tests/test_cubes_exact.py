"""The exact method (marching cubes 33 with the correct interior test) against the topology oracle,
a plain Python reference of the same algorithm, and the properties the decider has (watertight,
manifold, oriented) on noise and ties."""

import numpy as np
import pytest
from scipy import ndimage

import datasets_gen as dg
from volvis_edu import Volume
from volvis_edu.cubes import marching_cubes
from volvis_edu.cubes.exact import exact_table, tube
from volvis_edu.cubes.symmetry import REPRESENTATIVES, classify
from volvis_edu.cubes.table import CORNERS, EDGES, FACE_GRID_CORNERS, ambiguous_faces, cube_index, walk_faces
from volvis_edu.cubes.topology import (
    cell_topology,
    interpolant_topologies,
    interpolant_topology,
    mesh_cell_topologies,
    random_cells,
    spread_cells,
)

TIE_OFFSET = 1e-6


def cell(values):
    """Corner values in corner order v0..v7 -> the (2, 2, 2) cell."""
    c = np.zeros((2, 2, 2))
    for n, v in enumerate(values):
        c[tuple(CORNERS[n])] = v
    return c


def kernel_topology(c, iso=0.0):
    """The topology of the Numba kernel's own mesh of one cell."""
    mesh = marching_cubes(c, iso, method="exact", normals=False)
    return mesh_cell_topologies(mesh.vertices, mesh.faces, 1)[0]


# -- Chernyaev's sub-cases, each against the oracle --------------------------------------------

#: A cell of each sub-case of marching cubes 33 (Chernyaev 1995), corner values v0..v7 at iso 0,
#: in the orientation of the library's representative of its case (symmetry.REPRESENTATIVES).
SUBCASES = {
    "1": [0.42, -0.18, -0.57, -0.47, -0.8, -0.72, -0.16, -0.93],
    "2": [0.93, 0.2, -0.3, -0.12, -0.86, -0.35, -0.82, -0.42],
    "3.1": [0.288, -0.949, 0.23, -0.22, -0.382, -0.269, -0.687, -0.159],
    "3.2": [0.559, -0.58, 0.911, -0.319, -0.261, -0.95, -0.946, -0.502],
    "4.1.1": [-0.069, -0.271, 0.253, -0.478, 0.588, -0.631, -0.839, -0.728],
    "4.1.2": [-0.338, -0.04, 0.705, -0.495, 0.827, -0.1, -0.395, -0.421],
    "5": [0.79, 0.77, 0.17, -0.59, -0.42, -0.93, -1.0, -0.68],
    "6.1.1": [0.325, -0.891, 0.292, -0.431, 0.16, -0.692, -0.671, -0.383],
    "6.1.2": [0.005, -0.188, 0.305, -0.048, 0.605, -0.089, -0.163, -0.368],
    "6.2": [0.45, -0.71, 0.722, -0.16, 0.965, -0.333, -0.616, -0.456],
    "7.1": [-0.943, 0.908, -0.796, 0.258, 0.17, -0.311, -0.822, -0.575],
    "7.2": [-0.688, 0.606, -0.092, 0.169, 0.014, -0.65, -0.855, -0.304],
    "7.3": [-0.98, 0.643, -0.059, 0.35, 0.991, -0.565, -0.217, -0.997],
    "7.4.1": [-0.478, 0.917, -0.005, 0.241, 0.109, -0.105, -0.014, -0.005],
    "7.4.2": [-0.66, 0.973, -0.005, 0.029, 0.788, -0.117, -0.718, -0.005],
    "8": [0.65, 0.89, 0.27, 0.82, -0.85, -0.04, -0.18, -0.89],
    "9": [0.32, 0.56, -0.6, 0.07, 0.55, -0.88, -0.82, -0.51],
    "10.1.1": [-0.28, -0.186, 0.395, 0.824, 0.035, 0.067, -0.493, -0.347],
    "10.1.2": [-0.076, -0.14, 0.295, 0.035, 0.41, 0.006, -0.092, -0.5],
    "10.2": [-0.72, -0.114, 0.574, 0.252, 0.626, 0.275, -0.454, -0.54],
    "11": [0.39, 0.6, 0.96, -0.97, 0.31, -0.24, -0.95, -0.45],
    "12.1.1": [-0.195, 0.425, 0.51, 0.021, 0.007, -0.361, -0.718, -0.314],
    "12.1.2": [-0.728, 0.023, 0.151, 0.012, 0.822, -0.074, -0.005, -0.515],
    "12.2": [-0.426, 0.248, 0.147, 0.055, 0.505, -0.107, -0.482, -0.281],
    "12.3": [-0.111, 0.005, 0.161, 0.203, 0.907, -0.366, -0.788, -0.764],
    "13.1": [-0.657, 0.251, -0.549, 0.173, 0.061, -0.568, 0.246, -0.413],
    "13.2": [-0.87, 0.032, -0.698, 0.902, 0.22, -0.464, 0.072, -0.185],
    "13.3": [-0.603, 0.565, -0.688, 0.957, 0.304, -0.805, 0.675, -0.71],
    "13.4": [-0.201, 0.05, -0.054, 0.682, 0.195, -0.808, 0.446, -0.141],
    "13.5.1": [-0.757, 0.44, -0.55, 0.727, 0.919, -0.776, 0.432, -0.056],
    "13.5.2": [-0.183, 0.744, -0.728, 0.365, 0.633, -0.924, 0.755, -0.558],
    "14": [0.19, -0.39, 0.56, 0.76, 0.89, -0.02, -0.11, -0.22],
}

#: What makes each sub-case (Chernyaev's definitions): its case, on how many of its ambiguous faces
#: the decider joins the above corners (for 12, which of its two faces), and the interpolant's
#: loops on the faces, pieces, tunnels.
DEFINITION = {
    "1": (1, 0, 1, 1, 0),
    "2": (2, 0, 1, 1, 0),
    "3.1": (3, 0, 2, 2, 0),
    "3.2": (3, 1, 1, 1, 0),
    "4.1.1": (4, 0, 2, 2, 0),
    "4.1.2": (4, 0, 2, 1, 1),
    "5": (5, 0, 1, 1, 0),
    "6.1.1": (6, 0, 2, 2, 0),
    "6.1.2": (6, 0, 2, 1, 1),
    "6.2": (6, 1, 1, 1, 0),
    "7.1": (7, 0, 3, 3, 0),
    "7.2": (7, 1, 2, 2, 0),
    "7.3": (7, 2, 1, 1, 0),
    "7.4.1": (7, 3, 2, 2, 0),
    "7.4.2": (7, 3, 2, 1, 1),
    "8": (8, 0, 1, 1, 0),
    "9": (9, 0, 1, 1, 0),
    "10.1.1": (10, 0, 2, 2, 0),
    "10.1.2": (10, 0, 2, 1, 1),
    "10.2": (10, 1, 1, 1, 0),
    "11": (11, 0, 1, 1, 0),
    "12.1.1": (12, (0, 0), 2, 2, 0),
    "12.1.2": (12, (0, 0), 2, 1, 1),
    "12.2": (12, (0, 1), 1, 1, 0),
    "12.3": (12, (1, 0), 1, 1, 0),
    "13.1": (13, 0, 4, 4, 0),
    "13.2": (13, 1, 3, 3, 0),
    "13.3": (13, 2, 2, 2, 0),
    "13.4": (13, 3, 1, 1, 0),
    "13.5.1": (13, 3, 3, 3, 0),
    "13.5.2": (13, 3, 3, 2, 1),
    "14": (14, 0, 1, 1, 0),
}


def definition_of(c, truth):
    config = cube_index(c, 0.0)
    case, _, complemented = classify(config)
    joined = tuple(
        int(bool(_joins(c, f)) != complemented) for f in ambiguous_faces(config)
    )  # the representative's above corners
    return case, joined if case == 12 else sum(joined), truth.loops, len(truth.pieces), truth.tunnels


def _joins(c, face):
    f00, f10, f01, f11 = (float(c[tuple(CORNERS[n])]) for n in FACE_GRID_CORNERS[face])
    return (f00 * f11 - f10 * f01) / (f00 + f11 - f10 - f01) >= 0.0  # the saddle value, iso 0


def test_the_sub_cases_are_all_there():
    assert len(SUBCASES) == 32 and set(SUBCASES) == set(DEFINITION)  # Chernyaev's 33 with the empty case
    for name, values in SUBCASES.items():
        assert cube_index(cell(values), 0.0) == REPRESENTATIVES[DEFINITION[name][0]], name


@pytest.mark.parametrize("name", list(SUBCASES))
def test_sub_case_has_the_interpolants_topology(name):
    c = cell(SUBCASES[name])
    truth = interpolant_topology(c, 0.0)
    assert truth.decided
    assert definition_of(c, truth) == DEFINITION[name]  # the cell is that sub-case
    assert cell_topology(c, 0.0, "exact") == truth  # the table
    assert kernel_topology(c) == truth  # the kernel's mesh


def test_sub_cases_with_a_tunnel_are_where_the_decider_is_wrong():
    tunnels = [n for n, d in DEFINITION.items() if d[-1]]
    assert tunnels == ["4.1.2", "6.1.2", "7.4.2", "10.1.2", "12.1.2", "13.5.2"]
    for name in tunnels:
        c = cell(SUBCASES[name])
        assert cell_topology(c, 0.0, "decider").tunnels == 0
        assert cell_topology(c, 0.0, "exact").tunnels == 1


def test_centre_above_the_iso_value_is_no_tunnel():
    # Lesson 05's old rule ("a tunnel when the centre value is above the iso-value") fails here.
    c = np.full((2, 2, 2), -0.2)
    c[0, 0, 0], c[1, 1, 1] = 3.0, 0.05
    assert c.mean() == pytest.approx(0.23125)  # the trilinear value at the centre: 0.23 > 0
    truth = interpolant_topology(c, 0.0, refine=32)
    assert truth.decided and truth.tunnels == 0 and len(truth.pieces) == 2
    assert cell_topology(c, 0.0, "exact") == truth
    assert kernel_topology(c) == truth
    c[0, 0, 0], c[1, 1, 1] = 1.0, 1.0  # symmetric: now there is one
    assert interpolant_topology(c, 0.0).tunnels == 1 == kernel_topology(c).tunnels


def test_tube_between_loops_that_share_a_face_goes_through_inner_vertices():
    first, second = walk_faces(int(REPRESENTATIVES[10]))  # case 10: the loops share two faces
    triangles, extras = tube(first, second)
    assert len(extras) == 3 and all(min(t) < 12 for t in triangles)
    directed = [(t[m], t[(m + 1) % 3]) for t in triangles for m in range(3)]
    assert len(set(directed)) == len(directed)  # oriented: no directed edge twice
    boundary = {d for d in directed if d[::-1] not in directed}
    loops = {(p[m], p[(m + 1) % len(p)]) for p in (first, second) for m in range(len(p))}
    assert boundary == loops  # an annulus: its boundary is the two loops, as oriented
    undirected = [frozenset(d) for d in directed]
    assert max(undirected.count(e) for e in undirected) == 2  # manifold: no pinched rung


# -- random cells --------------------------------------------------------------------------------


def test_random_cells_have_the_interpolants_topology():
    cells = random_cells(3000, seed=17)
    truth = interpolant_topologies(cells, 0.0)
    decided = [m for m, t in enumerate(truth) if t.decided]
    assert len(decided) > 2990
    wrong = {
        method: sum(cell_topology(cells[m], 0.0, method) != truth[m] for m in decided)
        for method in ("exact", "decider")
    }
    assert wrong["exact"] == 0
    assert wrong["decider"] > 3  # about 0.4 %: the oracle can tell


def test_kernel_agrees_with_the_table_cell_by_cell():
    cells = random_cells(1500, seed=3)
    vol = spread_cells(cells, 5.0)
    mesh = marching_cubes(vol, 0.0, method="exact", normals=False)
    got = mesh_cell_topologies(mesh.vertices, mesh.faces, len(cells))
    assert [cell_topology(c, 0.0, "exact") for c in cells] == got


# -- a plain Python reference of the same algorithm ----------------------------------------------


def reference_exact(data, iso):
    """Cell by cell: the decider on every ambiguous face (the saddle value), the interior test by
    the largest value of P(t) = g0 g2 - g1 g3 (-P for the other diagonal) over the sections z = t
    where both columns have the sign, the table entry, one vertex per edge, the extra vertices as
    weighted means. Vertex keys: (i, j, k, axis) on an edge, (i, j, k, "x", n) inside a cell."""
    amb, sub_start, n_int, int_start, int_tests, tri_start, tri_edges, extra_start, weights = exact_table()
    data = np.asarray(data, dtype=np.float64)
    position, triangles = {}, []

    def crossing(v0, v1):
        return min(max((iso - v0) / (v1 - v0), TIE_OFFSET), 1 - TIE_OFFSET)

    def joined(g, test):
        a, below = test % 2, test >= 2
        b = 1 - a
        cols = [(g[x], g[x + 4]) for x in range(4)]

        def sign_interval(lo, hi):
            inside = [(lo < 0) == below, (hi < 0) == below]
            if all(inside):
                return 0.0, 1.0
            if not any(inside):
                return 1.0, 0.0
            t = lo / (lo - hi)
            return (0.0, t) if inside[0] else (t, 1.0)

        (s0, e0), (s1, e1) = sign_interval(*cols[a]), sign_interval(*cols[a + 2])
        lo, hi = max(s0, s1), min(e0, e1)
        if lo > hi:
            return False

        def p(t):
            v = [(1 - t) * c0 + t * c1 for c0, c1 in cols]
            return v[a] * v[a + 2] - v[b] * v[b + 2]

        # a quadratic: its largest value on [lo, hi] is at an end or at its vertex
        qa = 2 * (p(1.0) + p(0.0) - 2 * p(0.5))  # P = qa t^2 + qb t + P(0), up to rounding
        qb = p(1.0) - p(0.0) - qa
        ts = [lo, hi]
        if qa < 0:
            ts.append(min(max(-qb / (2 * qa), lo), hi))
        best = max(p(t) for t in ts)
        return best > 0 if below else best >= 0

    nx, ny, nz = data.shape
    for i in range(nx - 1):
        for j in range(ny - 1):
            for k in range(nz - 1):
                v = [data[i + a, j + b, k + c] for a, b, c in CORNERS]
                config = sum(1 << n for n in range(8) if v[n] >= iso)
                sub = sub_start[config]
                for m, face in enumerate(f for f in amb[config] if f >= 0):
                    f00, f10, f01, f11 = (v[n] - iso for n in FACE_GRID_CORNERS[face])
                    if (f00 * f11 - f10 * f01) * (1 if f00 >= 0 else -1) >= 0:
                        sub += 1 << m
                entry = int_start[sub]
                g = [x - iso for x in v]
                for m in range(n_int[sub]):
                    entry += joined(g, int_tests[sub, m]) << m
                key = []
                for e, (lo, hi) in enumerate(EDGES):
                    a, b, c = CORNERS[lo]
                    axis = int(np.flatnonzero(CORNERS[hi] - CORNERS[lo])[0])
                    key.append((i + a, j + b, k + c, axis))
                    if (v[lo] >= iso) != (v[hi] >= iso):
                        point = np.array([i + a, j + b, k + c], dtype=float)
                        point[axis] += crossing(v[lo], v[hi])
                        position.setdefault(key[-1], point)
                for x in range(extra_start[entry + 1] - extra_start[entry]):
                    w = weights[extra_start[entry] + x]
                    key.append((i, j, k, "x", x))
                    position[key[-1]] = sum(w[e] * position[key[e]] for e in range(12) if w[e])
                for t in tri_edges[tri_start[entry] : tri_start[entry + 1]]:
                    triangles.append(tuple(key[e] for e in t))
    return position, triangles


def rotated(tri):
    start = tri.index(min(tri))
    return tuple(tri[start:]) + tuple(tri[:start])


@pytest.mark.parametrize(
    "data, iso",
    [
        (np.random.default_rng(0).uniform(-1, 1, size=(6, 7, 5)), 0.05),
        (np.random.default_rng(1).normal(size=(5, 5, 8)), -0.2),
        (np.random.default_rng(2).integers(0, 4, size=(6, 5, 6)).astype(np.int16), 2.0),  # ties
        (dg.smooth_noise(size=9, seed=3, sigma=0.7).data, 0.0),
    ],
    ids=["uniform", "normal", "int16-ties", "smooth"],
)
def test_kernel_matches_the_python_reference(data, iso):
    assert_matches_python_reference(data, iso)


def sparse_volume(seed):
    """Rows of samples mostly uncut, on either side, with a few samples flipped: the trimmed rows."""
    rng = np.random.default_rng(seed)
    data = np.where(rng.random((5, 6, 1)) < 0.5, 1.0, -1.0) * np.ones((5, 6, 37))
    flip = rng.random(data.shape) < 0.03
    data[flip] = -data[flip] * rng.uniform(0.2, 2.0, size=flip.sum())
    return data


@pytest.mark.parametrize("seed", [0, 1])
def test_kernel_matches_the_python_reference_where_rows_are_trimmed(seed):
    assert_matches_python_reference(sparse_volume(seed), 0.0)
    corner = np.zeros((4, 5, 30), dtype=np.int16)
    corner[-2:, -2:, -4:] = 2  # the surface meets three borders; samples at the iso-value
    corner[1, 2, 12:15] = 1
    assert_matches_python_reference(corner, 1.0)


def assert_matches_python_reference(data, iso):
    mesh = marching_cubes(data, iso, method="exact", normals=False)
    position, triangles = reference_exact(data, iso)
    keys = list(position)
    ref = np.array([position[k] for k in keys])
    assert mesh.n_vertices == len(keys) and mesh.n_faces == len(triangles)
    dist = np.linalg.norm(mesh.vertices.astype(float)[:, None, :] - ref[None, :, :], axis=-1)
    match = dist.argmin(axis=1)
    assert dist[np.arange(len(match)), match].max() < 2e-5
    assert len(set(match.tolist())) == len(keys)
    number = {k: n for n, k in enumerate(keys)}
    got = sorted(rotated([int(match[v]) for v in f]) for f in mesh.faces)
    assert got == sorted(rotated([number[k] for k in t]) for t in triangles)


# -- watertight, manifold, oriented --------------------------------------------------------------


def assert_sound(mesh, box):
    r = mesh.check(box=box)
    assert (r.open_edges, r.non_manifold_edges, r.orientation_conflicts) == (0, 0, 0), r
    assert (r.degenerate_faces, r.duplicate_faces, r.unused_vertices) == (0, 0, 0), r
    return r


@pytest.mark.parametrize(
    "vol, iso, tubes",
    [
        (dg.white_noise(size=48, seed=1), 0.0, True),
        (dg.white_noise(size=48, seed=2, distribution="normal"), 0.3, True),
        (dg.smooth_noise(size=40, seed=5, sigma=1.0), 0.0, False),
        (dg.smooth_noise(size=40, seed=6, sigma=2.0), 0.1, False),
    ],
    ids=["white48", "white48-normal", "smooth-s1", "smooth-s2"],
)
def test_watertight_manifold_oriented_on_noise(vol, iso, tubes):
    exact = marching_cubes(vol, iso, method="exact")
    decider = marching_cubes(vol, iso, method="decider", normals=False)
    assert_sound(exact, vol)
    assert exact.n_faces >= decider.n_faces  # tubes have more triangles than two discs
    if tubes:
        assert exact.n_faces > decider.n_faces
    # one vertex per intersected edge, as the decider, plus the inner ones of centres and rings
    assert exact.n_vertices >= decider.n_vertices
    np.testing.assert_allclose(np.linalg.norm(exact.normals, axis=1), 1.0, atol=1e-5)


def test_watertight_on_int16_ties():
    data = np.random.default_rng(9).integers(0, 5, size=(24, 20, 22)).astype(np.int16)
    for iso in (1.0, 2.0, 3.0):
        mesh = marching_cubes(data, iso, method="exact")
        assert_sound(mesh, Volume(data))
    vol = dg.head_phantom(size=48, seed=0)
    assert vol.data.dtype == np.int16
    values, counts = np.unique(vol.data[vol.data > 0], return_counts=True)
    for iso in values[np.argsort(counts)[-2:]].astype(float):  # the two most frequent: many ties
        assert (vol.data == iso).sum() > 10
        assert_sound(marching_cubes(vol, iso, method="exact"), vol)


def test_normals_are_the_interpolated_gradient_at_every_vertex():
    vol = dg.white_noise(size=(12, 10, 11), seed=4)
    vol = Volume(vol.data, origin=(0.5, -1.0, 2.0), spacing=(0.5, 0.25, 1.0))
    mesh = marching_cubes(vol, 0.0, method="exact")
    index = (mesh.vertices.astype(np.float64) - vol.origin) / vol.spacing
    inner = (np.abs(index - np.round(index)) > 1e-4).sum(axis=1) >= 2  # centres and rings
    assert inner.sum() > 20
    grad = np.gradient(vol.data.astype(np.float64), *vol.spacing)
    g = np.stack([ndimage.map_coordinates(d, index.T, order=1) for d in grad], axis=1)
    # float32 vertices, float64 here
    np.testing.assert_allclose(mesh.normals, g / np.linalg.norm(g, axis=1, keepdims=True), atol=5e-5)


def test_benchmark_report_of_wrong_cells():
    from benchmarks.cases_cubes import wrong_topology

    rates, undecided = wrong_topology(400, seed=1)
    assert undecided < 5
    assert rates["volvis_edu exact"] == 0.0
    assert rates["volvis_edu consistent"] > 0.1  # a fixed rule on ambiguous faces
    assert 0.0 <= rates["volvis_edu decider"] < 0.05
