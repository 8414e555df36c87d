"""Marching cubes extraction: the kernels against a plain reference, and the properties that are
the truth (watertight, topology, convergence, ties, agreement with scikit-image)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import datasets_gen as dg
from volvis_edu import Volume, trilinear
from volvis_edu.cubes import extract as X
from volvis_edu.cubes import marching_cubes
from volvis_edu.cubes.decider import joins_above
from volvis_edu.cubes.table import CENTRE, CORNERS, EDGES, FACE_GRID_CORNERS
from volvis_edu.cubes.topology import cell_pieces, interpolant_pieces, mismatch_rate
from volvis_edu.mesh import Mesh

METHODS = ("decider", "consistent", "classic")
WATERTIGHT = ("decider", "consistent")
TIE_OFFSET = 1e-6


# -- a plain reference of the same algorithm ------------------------------------------------


def reference_marching_cubes(data, iso, method, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0)):
    """Cell by cell in Python: the table lookup, the decider per ambiguous face, one vertex per edge.

    Returns vertex positions (float64) and triangles as tuples of vertex *keys*: (i, j, k, axis)
    for an edge vertex, ("centre", i, j, k) for a cell's extra vertex.
    """
    data = np.asarray(data, dtype=np.float64)
    spacing, origin = np.asarray(spacing, float), np.asarray(origin, float)
    n_amb, amb, sub_start, tri_start, tri_edges = X.kernel_tables(method)
    position, triangles = {}, []

    def edge_vertex(i, j, k, axis):
        step = np.eye(3, dtype=int)[axis]
        v0, v1 = data[i, j, k], data[tuple(np.array([i, j, k]) + step)]
        t = np.clip((iso - v0) / (v1 - v0), TIE_OFFSET, 1 - TIE_OFFSET)
        return origin + (np.array([i, j, k]) + t * step) * spacing

    nx, ny, nz = data.shape
    for i in range(nx - 1):
        for j in range(ny - 1):
            for k in range(nz - 1):
                corner = [data[i + a, j + b, k + c] for a, b, c in CORNERS]
                config = sum(1 << n for n in range(8) if corner[n] >= iso)
                sub = sub_start[config]
                for m in range(n_amb[config]):
                    f = [corner[n] for n in FACE_GRID_CORNERS[amb[config, m]]]
                    if joins_above(*f, iso):
                        sub += 1 << m
                keys_of_edge = []
                for lo, _ in EDGES:
                    a, b, c = CORNERS[lo]
                    axis = int(np.flatnonzero(CORNERS[_] - CORNERS[lo])[0])
                    keys_of_edge.append((i + a, j + b, k + c, axis))
                tris = tri_edges[tri_start[sub] : tri_start[sub + 1]]
                for t in tris:
                    key = []
                    for e in t:
                        if e == CENTRE:
                            key.append(("centre", i, j, k))
                        else:
                            key.append(keys_of_edge[e])
                            position.setdefault(keys_of_edge[e], edge_vertex(*keys_of_edge[e]))
                    triangles.append(tuple(key))
                if any(CENTRE in t for t in tris):
                    loop = {keys_of_edge[e] for t in tris if CENTRE in t for e in t if e != CENTRE}
                    position[("centre", i, j, k)] = np.mean([position[q] for q in loop], axis=0)
    return position, triangles


def rotated(tri):
    """A triangle's vertex numbers starting at the smallest (same orientation)."""
    start = tri.index(min(tri))
    return tuple(tri[start:]) + tuple(tri[:start])


def assert_matches_reference(data, iso, method, **geometry):
    mesh = marching_cubes(data, iso, method=method, normals=False, **geometry)
    position, triangles = reference_marching_cubes(data, iso, method, **geometry)
    assert mesh.n_faces == len(triangles)
    assert mesh.n_vertices == len(position)  # one vertex per intersected edge (+ centres), shared
    keys = list(position)
    ref = np.array([position[k] for k in keys])
    # each kernel vertex is the reference vertex it sits on (float32 vs float64 positions)
    dist = np.linalg.norm(mesh.vertices.astype(float)[:, None, :] - ref[None, :, :], axis=-1)
    match = dist.argmin(axis=1)
    assert dist[np.arange(len(match)), match].max() < 2e-6
    assert len(set(match.tolist())) == len(keys)  # a one-to-one correspondence
    number = {k: n for n, k in enumerate(keys)}
    got = sorted(rotated([int(match[v]) for v in f]) for f in mesh.faces)
    want = sorted(rotated([number[k] for k in t]) for t in triangles)
    assert got == want


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kernels_match_the_reference_on_white_noise(method, seed):
    data = np.random.default_rng(seed).uniform(-1, 1, size=(5, 6, 7))
    assert_matches_reference(data, 0.05, method, spacing=(0.5, 1.0, 2.0), origin=(1.0, -2.0, 0.5))


@pytest.mark.parametrize("method", METHODS)
def test_kernels_match_the_reference_on_integer_ties(method):
    data = np.random.default_rng(7).integers(0, 4, size=(6, 5, 6)).astype(np.int16)
    assert_matches_reference(data, 2.0, method)


def test_kernels_match_the_reference_on_float32_smooth_noise():
    vol = dg.smooth_noise(size=9, seed=3, sigma=1.0)
    assert_matches_reference(vol.data, 0.1, "decider", spacing=tuple(vol.spacing), origin=tuple(vol.origin))


def test_result_does_not_depend_on_how_planes_are_split_between_threads(monkeypatch):
    vol = dg.white_noise(size=(23, 9, 11), seed=4)
    one = marching_cubes(vol, 0.0, normals=False)
    split = X._chunks
    monkeypatch.setattr(X, "_chunks", lambda work, n: split(work, 17))  # many small chunks
    many = marching_cubes(vol, 0.0, normals=False)
    monkeypatch.setattr(X, "_chunks", lambda work, n: split(work, 1))  # one chunk
    single = marching_cubes(vol, 0.0, normals=False)
    np.testing.assert_array_equal(single.faces, many.faces)
    np.testing.assert_array_equal(one.vertices, many.vertices)
    np.testing.assert_array_equal(one.faces, many.faces)


# -- trimmed rows: the kernels visit only the part of a row where its trims allow a crossing ----


def trimmed_volumes():
    """Volumes where most rows (along z) are uncut: every way a row's trim can look to the kernels."""
    shape = (5, 6, 40)  # rows of 40 samples: 5 words of flags, spans that start and end mid-word
    one_row = np.zeros(shape)
    one_row[2, 3, 17:21] = 1.0  # one row cut in its middle; its neighbours are uncut
    corner = np.zeros(shape)
    corner[-2:, -2:, -3:] = 1.0  # a block in the far corner: the surface meets three borders
    ends = -np.ones(shape)
    ends[:, :, 0] = 1.0  # every row cut next to its first sample
    ends[1, 2, 25:] = 1.0  # a row whose two ends are on different sides
    ends[3, 4, :] = 1.0  # a row wholly above among rows that are not: cut between rows only
    slabs = -np.ones(shape)
    slabs[:, :3, :] = 1.0  # uncut rows whose neighbours are on the other side: y- and x-edges only
    slabs[:2, :, :] = 1.0
    ties = np.zeros(shape, dtype=np.int16)
    ties[2, 2, 10:13] = 2  # samples exactly at the iso-value in a short span
    ties[2, 3, 12] = 2
    ties[4, 5, 39] = 3
    rng = np.random.default_rng(11)
    sparse = np.where(rng.random((*shape[:2], 1)) < 0.5, 1.0, -1.0) * np.ones(shape)
    flip = rng.random(shape) < 0.01
    sparse[flip] = -sparse[flip] * rng.uniform(0.2, 2.0, size=flip.sum())  # uniform rows of both sides
    return [
        ("one-row", one_row, 0.5), ("corner", corner, 0.5), ("ends", ends, 0.0), ("slabs", slabs, 0.0),
        ("ties", ties, 2.0), ("sparse", sparse, 0.0), ("sphere", dg.sphere(size=(7, 9, 33)).data, 0.0),
    ]  # fmt: skip


TRIMMED = trimmed_volumes()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("data, iso", [c[1:] for c in TRIMMED], ids=[c[0] for c in TRIMMED])
def test_kernels_match_the_reference_where_rows_are_trimmed(data, iso, method):
    assert_matches_reference(data, iso, method)


@pytest.mark.parametrize("data, iso", [c[1:] for c in TRIMMED], ids=[c[0] for c in TRIMMED])
def test_trimmed_volumes_are_closed_and_split_between_threads_alike(data, iso, monkeypatch):
    one = marching_cubes(data, iso, method="decider")
    assert_sound(one, Volume(data), watertight=True)
    split = X._chunks
    monkeypatch.setattr(X, "_chunks", lambda work, n: split(work, 17))  # a chunk per plane
    many = marching_cubes(data, iso, method="decider")
    np.testing.assert_array_equal(one.faces, many.faces)
    np.testing.assert_array_equal(one.vertices, many.vertices)
    np.testing.assert_array_equal(one.normals, many.normals)


def numpy_trims(data, iso):
    """Per row of samples (i, j): (a, b) with samples before a all on the side of the first one,
    samples from b on on the side of the last one, both as tight as can be; (nz, 0) if uncut."""
    above = np.asarray(data) >= iso
    nz = above.shape[2]
    trims = np.empty(above.shape[:2] + (2,), dtype=np.int64)
    for i, j in np.ndindex(above.shape[:2]):
        row = above[i, j]
        if (row == row[0]).all():
            trims[i, j] = nz, 0
        else:
            trims[i, j] = np.flatnonzero(row != row[0])[0], np.flatnonzero(row != row[-1])[-1] + 1
    return trims


@pytest.mark.parametrize("data, iso", [c[1:] for c in TRIMMED], ids=[c[0] for c in TRIMMED])
def test_pass_one_trims_every_row_tightly(data, iso):
    nx, ny, _ = data.shape
    n_amb, amb, sub_start, tri_start, _ = X.kernel_tables("decider")
    interior, entry_extra, _, _ = X.interior_tables("decider")
    trims = np.full((nx, ny, 2), -1, dtype=np.int64)
    for chunks in ([0, nx], [0, 2, 3, nx]):  # the plane after a chunk is classified by two chunks
        X._k.count_kernel(
            data, iso, np.array(chunks), n_amb, amb, sub_start, tri_start, CORNERS, FACE_GRID_CORNERS,
            interior, entry_extra, np.zeros(nx, dtype=np.int64), np.zeros((nx, ny), dtype=np.int64), trims,
        )  # fmt: skip
        np.testing.assert_array_equal(trims, numpy_trims(data, iso))


def test_chunks_cover_all_planes_in_order():
    for n, parts in ((1, 4), (5, 2), (40, 8), (7, 30)):
        chunks = X._chunks(np.arange(n) % 3 + 1.0, parts)
        assert chunks[0] == 0 and chunks[-1] == n and (np.diff(chunks) > 0).all()


# -- watertight, manifold, oriented ---------------------------------------------------------


def assert_sound(mesh, box, *, watertight=True):
    r = mesh.check(box=box)
    if watertight:
        assert r.open_edges == 0, r
    assert r.non_manifold_edges == 0, r
    assert r.orientation_conflicts == 0, r
    assert r.degenerate_faces == 0, r
    assert r.duplicate_faces == 0, r
    assert r.unused_vertices == 0, r
    return r


@pytest.mark.parametrize("method", WATERTIGHT)
@pytest.mark.parametrize(
    "vol",
    [dg.white_noise(size=24, seed=1), dg.white_noise(size=(9, 17, 13), seed=2, distribution="normal"),
     dg.smooth_noise(size=32, seed=5, sigma=1.0), dg.smooth_noise(size=40, seed=6, sigma=2.0)],
    ids=["white24", "white-normal", "smooth-s1", "smooth-s2"],
)  # fmt: skip
def test_watertight_on_noise(method, vol):
    for iso in (0.0, 0.3):
        assert_sound(marching_cubes(vol, iso, method=method, normals=False), vol)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=arrays(np.float64, st.tuples(*[st.integers(2, 6)] * 3), elements=st.floats(-1, 1, width=32)),
    iso=st.floats(-0.5, 0.5),
    method=st.sampled_from(WATERTIGHT),
)
def test_watertight_on_random_small_grids(data, iso, method):
    assert_sound(marching_cubes(data, iso, method=method, normals=False), Volume(data))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=arrays(np.int16, st.tuples(*[st.integers(2, 6)] * 3), elements=st.integers(0, 3)),
    iso=st.integers(0, 3),
    method=st.sampled_from(WATERTIGHT),
)
def test_ties_on_random_integer_grids(data, iso, method):
    # The iso-value equals many samples: no holes, no duplicate, no zero-area triangles.
    assert_sound(marching_cubes(data, float(iso), method=method, normals=False), Volume(data))


@pytest.mark.parametrize("method", WATERTIGHT)
@pytest.mark.parametrize("iso", [70.0, 95.0, 130.0])
def test_ties_on_the_ct_head_phantom(method, iso):
    vol = dg.head_phantom(size=48, seed=2)
    assert vol.data.dtype == np.int16 and (vol.data == iso).sum() > 10  # exact ties
    r = assert_sound(marching_cubes(vol, iso, method=method, normals=False), vol)
    assert r.n_faces > 1000


def test_scikit_image_bug_8109_configuration_has_no_duplicate_faces():
    # scikit-image issue #8109: a 3x2x2 integer volume whose middle face has saddle value exactly 0.
    data = np.array([[[13, -1], [-1, -7]], [[-1, 1], [7, -7]], [[15, -9], [-3, -1]]], dtype=np.int16)
    for method in WATERTIGHT:
        assert_sound(marching_cubes(data, 0.0, method=method, normals=False), Volume(data))


def test_classic_leaves_holes_on_noise():
    # The 1987 table cuts shared ambiguous faces inconsistently: the lesson's claim stays true.
    for vol in (dg.white_noise(size=24, seed=1), dg.smooth_noise(size=40, seed=6, sigma=2.0)):
        r = assert_sound(marching_cubes(vol, 0.0, method="classic", normals=False), vol, watertight=False)
        assert r.open_edges > 0 and r.holes > 0


def test_decider_and_consistent_differ_exactly_on_ambiguous_faces():
    data = dg.white_noise(size=10, seed=8).data.astype(np.float64)
    _, tri_d = reference_marching_cubes(data, 0.0, "decider")
    _, tri_c = reference_marching_cubes(data, 0.0, "consistent")

    def by_cell(tris):
        cells = {}
        for t in tris:
            keys = [k for k in t if k[0] != "centre"]
            # a cell's triangles use edges of that cell only: the cell is the smallest corner
            cell = tuple(min(k[a] for k in keys) for a in range(3)) if t[0][0] != "centre" else t[0][1:]
            cells.setdefault(cell, set()).add(frozenset(t))
        return cells

    # cells whose decider keeps every ambiguous face's above corners apart must be identical
    differing, joined = set(), set()
    nx, ny, nz = data.shape
    for i in range(nx - 1):
        for j in range(ny - 1):
            for k in range(nz - 1):
                c = data[i : i + 2, j : j + 2, k : k + 2]
                for f in range(6):
                    vals = [c[tuple(CORNERS[n])] for n in FACE_GRID_CORNERS[f]]
                    amb = (vals[0] >= 0) == (vals[3] >= 0) != (vals[1] >= 0) == (vals[2] >= 0)
                    if amb and joins_above(*vals, 0.0):
                        joined.add((i, j, k))
                pd, pc = cell_pieces(c, 0.0, "decider"), cell_pieces(c, 0.0, "consistent")
                if pd != pc:
                    differing.add((i, j, k))
    assert joined and differing == joined
    # and the meshes: the same vertex on every intersected edge; the decider adds centre vertices
    md = marching_cubes(data, 0.0, method="decider", normals=False)
    mc = marching_cubes(data, 0.0, method="consistent", normals=False)
    ours = set(map(tuple, np.round(md.vertices.astype(float), 6)))
    theirs = set(map(tuple, np.round(mc.vertices.astype(float), 6)))
    assert theirs <= ours and md.n_vertices - mc.n_vertices == len(ours - theirs)


# -- geometry: shapes with known topology, area and volume ----------------------------------


@pytest.mark.parametrize("method", WATERTIGHT)
@pytest.mark.parametrize(("shape", "chi"), [("sphere", 2), ("torus", 0), ("genus2", -2)])
@pytest.mark.parametrize("size", [24, 48])
def test_euler_characteristic_of_analytic_shapes(method, shape, chi, size):
    vol = getattr(dg, shape)(size=size)
    r = assert_sound(marching_cubes(vol, 0.0, method=method, normals=False), vol)
    assert r.closed and r.euler_characteristic == chi and r.components == 1
    assert r.volume > 0  # normals toward higher values: outward for a field negative inside


def test_classic_is_closed_only_where_no_face_is_ambiguous():
    # genus 2 at 24 samples has ambiguous faces (its necks are thin): the 1987 table leaks there.
    coarse = marching_cubes(dg.genus2(size=24), 0.0, method="classic", normals=False).check()
    assert coarse.holes > 0
    fine = marching_cubes(dg.genus2(size=48), 0.0, method="classic", normals=False).check()
    assert fine.closed and fine.euler_characteristic == -2


@pytest.mark.parametrize(
    ("make", "area", "volume"),
    [
        (lambda n: dg.sphere(size=n, radius=0.6), 4 * np.pi * 0.6**2, 4 / 3 * np.pi * 0.6**3),
        (
            lambda n: dg.torus(size=n, major=0.55, minor=0.25),
            4 * np.pi**2 * 0.55 * 0.25,
            2 * np.pi**2 * 0.55 * 0.25**2,
        ),
    ],
    ids=["sphere", "torus"],
)
def test_area_and_volume_converge_to_the_analytic_values(make, area, volume):
    errors = []
    for n in (17, 33, 65):
        r = marching_cubes(make(n), 0.0, normals=False).check()
        errors.append((abs(r.area - area) / area, abs(r.volume - volume) / volume))
    errors = np.array(errors)
    assert (np.diff(errors, axis=0) < 0).all(), errors  # each refinement is better
    assert errors[-1].max() < 0.01, errors
    assert errors[0].max() / errors[-1].max() > 6  # about second order: h^2 falls 16x


def test_agrees_with_scikit_image_on_a_non_ambiguous_input():
    measure = pytest.importorskip("skimage.measure")
    for spacing in ((1.0, 1.0, 1.0), (0.5, 1.0, 1.5)):
        sphere = dg.sphere(size=33, radius=0.63)
        vol = Volume(sphere.data, origin=(-1.0, 0.25, 2.0), spacing=spacing)
        mesh = marching_cubes(vol, 0.0, normals=False)
        verts, faces, _, _ = measure.marching_cubes(vol.data, 0.0, spacing=spacing, method="lewiner")
        world = verts + vol.origin  # scikit-image: index coordinates times spacing, no origin
        assert len(faces) == mesh.n_faces
        ours = mesh.vertices[np.lexsort(mesh.vertices.T[::-1])].astype(float)
        theirs = world[np.lexsort(world.T[::-1])]
        assert ours.shape == theirs.shape
        np.testing.assert_allclose(ours, theirs, atol=1e-6)


def test_world_coordinates_follow_origin_and_spacing():
    data = dg.sphere(size=20).data
    a = marching_cubes(data, 0.0, normals=False)
    b = marching_cubes(data, 0.0, normals=False, spacing=(2.0, 0.5, 1.0), origin=(10.0, -3.0, 7.0))
    np.testing.assert_allclose(
        b.vertices, a.vertices * [2.0, 0.5, 1.0] + [10.0, -3.0, 7.0], rtol=1e-6, atol=1e-5
    )
    np.testing.assert_array_equal(a.faces, b.faces)


def test_vertices_are_interpolated_not_midpoints():
    # f = x along a line of samples 0, 10: the iso-value 2.5 is crossed a quarter of the way.
    data = np.zeros((2, 2, 2))
    data[1] = 10.0
    mesh = marching_cubes(data, 2.5, normals=False)
    np.testing.assert_allclose(mesh.vertices[:, 0], 0.25)
    assert mesh.n_vertices == 4 and mesh.n_faces == 2


# -- normals -------------------------------------------------------------------------------


def numpy_normals(vol, vertices):
    """The normals' definition: np.gradient (central differences, one-sided on the border),
    trilinearly interpolated at the vertices, scaled to unit length."""
    grad = np.gradient(vol.data.astype(np.float64), *vol.spacing)
    index = (vertices.astype(np.float64) - vol.origin) / vol.spacing
    g = np.stack([trilinear(Volume(component), index) for component in grad], axis=-1)
    with np.errstate(invalid="ignore"):  # a zero gradient gives NaN: no direction
        return g / np.linalg.norm(g, axis=1, keepdims=True)


def centre_vertices(mesh, vol):
    """Vertices inside a cell (not on a grid edge): the decider sub-cases' extra vertices."""
    index = (mesh.vertices.astype(np.float64) - vol.origin) / vol.spacing
    off_grid = np.abs(index - np.round(index)) > 1e-4
    return off_grid.sum(axis=1) >= 2


@pytest.mark.parametrize("method", METHODS)
def test_normals_are_the_interpolated_gradient(method):
    # Surfaces that cross the volume's border too (one-sided differences there), anisotropic
    # spacing, an origin away from 0, and, for 'decider', cells with an extra centre vertex.
    vol = dg.smooth_noise(size=(14, 11, 12), seed=1, sigma=0.6)
    vol = Volume(vol.data, origin=(0.5, -1.0, 2.0), spacing=(0.5, 0.25, 1.0))
    mesh = marching_cubes(vol, 0.0, method=method)
    assert mesh.n_vertices > 1000
    if method == "decider":
        assert centre_vertices(mesh, vol).sum() >= 3
    np.testing.assert_allclose(mesh.normals, numpy_normals(vol, mesh.vertices), atol=1e-5)


def test_normals_of_integer_data_at_ties_are_the_interpolated_gradient():
    # Vertices 1e-6 of an edge from a sample that equals the iso-value: the gradient there.
    data = np.random.default_rng(5).integers(0, 5, size=(9, 8, 7)).astype(np.int16)
    vol = Volume(data, spacing=(1.0, 2.0, 0.5))
    mesh = marching_cubes(vol, 2.0)
    expected = numpy_normals(vol, mesh.vertices)
    finite = np.isfinite(expected).all(axis=1)  # a zero gradient has no direction (see below)
    assert finite.mean() > 0.95
    np.testing.assert_allclose(mesh.normals[finite], expected[finite], atol=1e-5)


def test_normals_do_not_depend_on_how_planes_are_split_between_threads(monkeypatch):
    # Each chunk writes the vertices of its own planes only; every normal must be written once.
    vol = dg.smooth_noise(size=(31, 10, 9), seed=6, sigma=1.0)
    split = X._chunks
    monkeypatch.setattr(X, "_chunks", lambda work, n: split(work, 13))
    mesh = marching_cubes(vol, 0.0)
    np.testing.assert_allclose(mesh.normals, numpy_normals(vol, mesh.vertices), atol=1e-5)
    monkeypatch.setattr(X, "_chunks", lambda work, n: split(work, 1))
    np.testing.assert_array_equal(marching_cubes(vol, 0.0).normals, mesh.normals)


def test_normals_of_a_sphere_point_outward_and_along_the_radius():
    mesh = marching_cubes(dg.sphere(size=40, radius=0.6), 0.0)
    radial = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-5)
    assert np.einsum("ij,ij->i", radial, mesh.normals).min() > 0.999


def test_face_winding_agrees_with_the_gradient_normals():
    vol = dg.metaballs(size=32, seed=2)
    mesh = marching_cubes(vol, dg.METABALL_ISO)
    n_face = mesh.face_normals()
    n_vert = mesh.normals[mesh.faces].mean(axis=1)
    assert (np.einsum("ij,ij->i", n_face, n_vert) > 0).mean() > 0.999


def test_flat_spot_falls_back_to_face_normals():
    # Samples 1 0 1 0 1 along x: the central differences at samples 1, 2, 3 are all 0, so the
    # sheets at x = 1.5 and 2.5 have a zero gradient; their normals come from the faces (+-x).
    data = np.zeros((5, 3, 3))
    data[::2] = 1.0
    mesh = marching_cubes(data, 0.5)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-5)
    flat = np.isclose(mesh.vertices[:, 0], 1.5) | np.isclose(mesh.vertices[:, 0], 2.5)
    assert flat.sum() == 18
    np.testing.assert_allclose(mesh.normals[flat], mesh.vertex_normals_from_faces()[flat], atol=1e-6)
    np.testing.assert_allclose(np.abs(mesh.normals[flat, 0]), 1.0, atol=1e-6)
    outer = ~flat  # x = 0.5 and 3.5: the one-sided differences at the border are not 0
    np.testing.assert_allclose(
        mesh.normals[outer], numpy_normals(Volume(data), mesh.vertices)[outer], atol=1e-6
    )


# -- several iso-values, empty results, bad input -------------------------------------------


def test_several_iso_values_give_one_mesh_each():
    vol = dg.hydrogen_orbital(size=24, n=3, l=2, m=0)
    isos = [0.05, 0.2, 0.5]
    meshes = marching_cubes(vol, isos)
    assert isinstance(meshes, list) and len(meshes) == 3
    for iso, mesh in zip(isos, meshes, strict=True):
        alone = marching_cubes(vol, iso)
        np.testing.assert_array_equal(mesh.vertices, alone.vertices)
        np.testing.assert_array_equal(mesh.faces, alone.faces)
        np.testing.assert_array_equal(mesh.normals, alone.normals)
    assert meshes[0].area() > meshes[2].area()  # nested lobes: the outer one is larger
    assert isinstance(marching_cubes(vol, np.float32(0.1)), Mesh)
    assert len(marching_cubes(vol, np.array([0.1, 0.2]))) == 2


def test_iso_outside_the_range_gives_an_empty_mesh():
    mesh = marching_cubes(np.zeros((3, 3, 3)), 1.0)
    assert mesh.n_faces == 0 and mesh.n_vertices == 0 and mesh.vertices.shape == (0, 3)
    assert mesh.normals.shape == (0, 3) and mesh.faces.dtype == np.int32
    assert mesh.check().closed


def test_output_types():
    mesh = marching_cubes(dg.sphere(size=12), 0.0)
    assert mesh.vertices.dtype == np.float32 and mesh.faces.dtype == np.int32
    assert mesh.normals.dtype == np.float32 and mesh.normals.shape == mesh.vertices.shape
    assert mesh.vertices.flags.c_contiguous and mesh.faces.flags.c_contiguous


def test_bool_and_integer_volumes():
    mask = np.zeros((6, 6, 6), dtype=bool)
    mask[2:4, 2:4, 2:4] = True
    r = marching_cubes(mask, 0.5).check()
    assert r.closed and r.euler_characteristic == 2


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        (dict(volume=np.zeros((3, 3))), ValueError, "volume"),
        (dict(volume=np.zeros((3, 3, 1))), ValueError, "volume"),
        (dict(volume=np.full((3, 3, 3), np.nan)), ValueError, "volume"),
        (dict(volume="abc"), TypeError, "volume"),
        (dict(iso=float("nan")), ValueError, "iso"),
        (dict(iso="0.5"), TypeError, "iso"),
        (dict(iso=[0.1, None]), TypeError, r"iso\[1\]"),
        (dict(iso=[]), ValueError, "iso"),
        (dict(method="lewiner"), ValueError, "method"),
        (dict(normals="yes"), TypeError, "normals"),
        (dict(volume=Volume(np.zeros((3, 3, 3))), spacing=2.0), TypeError, "spacing"),
        (dict(spacing=(1.0, -1.0, 1.0)), ValueError, "spacing"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, words):
    args = dict(volume=np.zeros((3, 3, 3)), iso=0.5)
    args.update(kwargs)
    volume, iso = args.pop("volume"), args.pop("iso")
    with pytest.raises(error, match=words):
        marching_cubes(volume, iso, **args)


# -- per-cell topology against the trilinear interpolant ------------------------------------


def test_interpolant_pieces_of_known_cells():
    c = np.full((2, 2, 2), -1.1)
    c[0, 0, 0] = c[1, 1, 1] = 0.9  # opposite corners (case 4): the interpolant keeps them apart
    assert interpolant_pieces(c, 0.0) == cell_pieces(c, 0.0, "decider")
    assert len(interpolant_pieces(c, 0.0)) == 2
    c = np.full((2, 2, 2), -0.2)
    c[0, 0, 0] = c[1, 1, 1] = 1.0  # weak negatives: a tunnel joins the two (case 4.2)
    assert len(interpolant_pieces(c, 0.0, refine=32)) == 1
    assert len(cell_pieces(c, 0.0, "decider")) == 2  # the documented body ambiguity


def test_decider_topology_is_much_closer_to_the_interpolant():
    rates = {m: mismatch_rate(m, 120, seed=3, refine=16) for m in METHODS}
    assert rates["decider"] < 0.05
    assert rates["consistent"] > 0.1 and rates["classic"] > 0.1
