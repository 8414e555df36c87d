"""Mesh checks on meshes whose answers are known by construction."""

import itertools

import numpy as np
import pytest

from volvis_edu import Mesh
from volvis_edu.mesh import (
    boundary_edges,
    boundary_loops,
    connected_components,
    enclosed_volume,
    euler_characteristic,
    hausdorff_distance,
    non_manifold_edges,
    orientation_conflicts,
    surface_area,
)

TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])  # outward


def cube_mesh(size=1.0, shift=(0.0, 0.0, 0.0)):
    """A unit cube as 12 outward triangles (each square face split once)."""
    v = np.array(list(itertools.product((0, 1), repeat=3)), float) * size + shift  # index = 4x + 2y + z
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(f)


def torus_mesh(n=12, m=8, major=1.0, minor=0.3):
    """A quad-grid torus: closed, genus 1, chi = 0."""
    u, w = np.meshgrid(np.arange(n) * 2 * np.pi / n, np.arange(m) * 2 * np.pi / m, indexing="ij")
    x = (major + minor * np.cos(w)) * np.cos(u)
    y = (major + minor * np.cos(w)) * np.sin(u)
    z = minor * np.sin(w)
    v = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    idx = np.arange(n * m).reshape(n, m)
    faces = []
    for i in range(n):
        for j in range(m):
            a, b, c, d = idx[i, j], idx[(i + 1) % n, j], idx[(i + 1) % n, (j + 1) % m], idx[i, (j + 1) % m]
            faces += [(a, b, c), (a, c, d)]
    return v, np.array(faces)


def test_closed_tetrahedron():
    r = Mesh(TET_V, TET_F).check()
    assert r.closed and r.watertight and r.oriented
    assert (r.n_vertices, r.n_faces, r.n_edges, r.euler_characteristic, r.components) == (4, 4, 6, 2, 1)
    assert r.genus == 0
    assert r.volume == pytest.approx(1 / 6)
    assert r.area == pytest.approx(1.5 + np.sqrt(3) / 2)


def test_cube_volume_area_and_sign():
    v, f = cube_mesh(2.0, shift=(5, -3, 1))
    assert enclosed_volume(v, f) == pytest.approx(8.0)  # independent of where the cube is
    assert surface_area(v, f) == pytest.approx(24.0)
    assert enclosed_volume(v, f[:, ::-1]) == pytest.approx(-8.0)  # inward normals: negative


def test_torus_has_euler_characteristic_zero():
    v, f = torus_mesh()
    r = Mesh(v, f).check()
    assert r.closed and r.oriented and r.euler_characteristic == 0 and r.genus == 1
    # area of the polyhedral torus approaches 4 pi^2 R r from below
    assert 0.9 * 4 * np.pi**2 * 0.3 < r.area < 4 * np.pi**2 * 0.3


def test_open_square_has_four_boundary_edges_one_hole():
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    f = [[0, 1, 2], [0, 2, 3]]
    r = Mesh(v, f).check()
    assert r.boundary_edges == r.open_edges == 4 and r.holes == 1 and not r.watertight
    assert r.euler_characteristic == 1 and r.genus is None


def test_removing_triangles_from_a_closed_mesh_makes_holes():
    v, f = torus_mesh(16, 10)
    kept = np.delete(f, [0, 40, 41, 100], axis=0)  # 40, 41 are the two halves of one quad
    r = Mesh(v, kept).check()
    assert r.holes == 3 and r.open_edges == 3 + 4 + 3
    assert len(boundary_edges(kept)) == r.boundary_edges
    assert boundary_loops(kept) == 3


def test_edges_on_the_box_are_not_holes():
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    f = [[0, 1, 2], [0, 2, 3]]
    box = ((0, 1), (0, 1), (-1, 1))  # the square's sides lie on the box faces x=0, x=1, y=0, y=1
    r = Mesh(v, f).check(box=box)
    assert r.boundary_edges == 4 and r.open_edges == 0 and r.holes == 0 and r.watertight
    r = Mesh(v, f).check(box=((-1, 1), (0, 1), (-1, 1)))  # the side x = 0 is inside this box
    assert r.open_edges == 1 and r.holes == 1


def test_flipped_triangle_is_an_orientation_conflict():
    f = TET_F.copy()
    f[2] = f[2, ::-1]
    assert len(orientation_conflicts(f)) == 3
    r = Mesh(TET_V, f).check()
    assert r.orientation_conflicts == 3 and not r.oriented and r.closed


def test_non_manifold_duplicate_and_degenerate():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [2, 0, 0]], float)
    f = [[0, 1, 2], [1, 0, 3], [0, 1, 4], [0, 1, 2], [0, 1, 5], [2, 2, 3]]
    r = Mesh(v, f).check()
    assert r.non_manifold_edges >= 1 and len(non_manifold_edges(f)) == r.non_manifold_edges
    assert r.duplicate_faces == 1
    assert r.degenerate_faces == 2  # (0, 1, 5) is collinear, (2, 2, 3) repeats a vertex


def test_components_and_unused_vertices():
    v1, f1 = cube_mesh()
    v2, f2 = cube_mesh(shift=(3, 0, 0))
    v = np.vstack([v1, v2, [[9, 9, 9]]])
    f = np.vstack([f1, f2 + len(v1)])
    n, labels = connected_components(f)
    assert n == 2 and (labels[: len(f1)] == labels[0]).all() and labels[-1] != labels[0]
    r = Mesh(v, f).check()
    assert r.components == 2 and r.unused_vertices == 1 and r.euler_characteristic == 4


def test_components_kernel_against_breadth_first_search():
    rng = np.random.default_rng(0)
    f = rng.integers(0, 300, size=(200, 3))
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    # plain BFS over triangles sharing a vertex
    by_vertex = {}
    for t, tri in enumerate(f):
        for x in tri:
            by_vertex.setdefault(int(x), []).append(t)
    label, count = -np.ones(len(f), int), 0
    for start in range(len(f)):
        if label[start] >= 0:
            continue
        stack, label[start] = [start], count
        while stack:
            t = stack.pop()
            for x in f[t]:
                for u in by_vertex[int(x)]:
                    if label[u] < 0:
                        label[u] = count
                        stack.append(u)
        count += 1
    n, labels = connected_components(f)
    assert n == count
    # the same partition (labels may be numbered differently)
    assert len({(a, b) for a, b in zip(labels, label, strict=True)}) == count


def test_euler_characteristic_function():
    assert euler_characteristic(TET_F) == 2
    assert euler_characteristic(torus_mesh()[1]) == 0


def test_hausdorff_distance_against_sampling():
    v, f = cube_mesh()
    shifted = (v + [0.1, 0.0, 0.0], f)
    assert hausdorff_distance((v, f), shifted) == pytest.approx(0.1)
    # a point-to-triangle brute force on a bent surface
    rng = np.random.default_rng(1)
    bent = (v * [1.0, 1.0, 1.3] + rng.normal(scale=0.02, size=v.shape), f)
    d = hausdorff_distance((v, f), bent)
    # the distance from a vertex to a triangle is at most its distance to the triangle's vertices
    a, b = v, bent[0]
    upper = max(np.linalg.norm(a[:, None] - b[None], axis=-1).min(axis=1).max(),
                np.linalg.norm(b[:, None] - a[None], axis=-1).min(axis=1).max())  # fmt: skip
    assert 0 < d <= upper + 1e-12
    assert hausdorff_distance((v, f), (v, f)) == 0.0


def test_point_triangle_distance_regions():
    from volvis_edu.mesh import _point_triangle_distance2

    tri = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.0, 1, 0]])
    cases = {  # point: distance, one per Voronoi region of the triangle
        (0.2, 0.2, 0.5): 0.5,  # above the inside
        (-1, -1, 0): np.sqrt(2),  # vertex a
        (2, -1, 0): np.sqrt(2),  # vertex b
        (-1, 2, 0): np.sqrt(2),  # vertex c
        (0.5, -1, 0): 1.0,  # edge ab
        (-1, 0.5, 0): 1.0,  # edge ac
        (1, 1, 0): np.sqrt(0.5),  # edge bc
    }
    for p, d in cases.items():
        assert np.sqrt(_point_triangle_distance2(*map(float, p), tri)) == pytest.approx(d)
        # every region again with the corners relabelled: the distance may not depend on the order
        for order in ([1, 2, 0], [2, 0, 1], [0, 2, 1]):
            assert np.sqrt(_point_triangle_distance2(*map(float, p), tri[order])) == pytest.approx(d)


def _brute_point_surface(points, vertices, faces):
    """Plain NumPy reference: every point against every triangle (plane projection when it falls
    inside, else the nearest of the three edges)."""
    best = np.full(len(points), np.inf)
    for a, b, c in vertices[faces].astype(np.float64):
        # minimise |a + s (b - a) + t (c - a) - p| over the triangle: the unconstrained plane
        # optimum when it lies inside, else the best of the three edges (clamped segments)
        e0, e1 = b - a, c - a
        gram = np.array([[e0 @ e0, e0 @ e1], [e0 @ e1, e1 @ e1]])
        rhs = np.stack([(points - a) @ e0, (points - a) @ e1], axis=1)
        st = np.linalg.solve(gram, rhs.T).T
        inside = (st[:, 0] >= 0) & (st[:, 1] >= 0) & (st.sum(axis=1) <= 1)
        plane = np.linalg.norm(a + st[:, :1] * e0 + st[:, 1:] * e1 - points, axis=1)
        d = np.where(inside, plane, np.inf)
        for p0, p1 in ((a, b), (b, c), (c, a)):
            seg = p1 - p0
            u = np.clip((points - p0) @ seg / (seg @ seg), 0, 1)
            d = np.minimum(d, np.linalg.norm(p0 + u[:, None] * seg - points, axis=1))
        best = np.minimum(best, d)
    return best


def test_grid_search_finds_the_nearest_triangle_like_brute_force():
    from volvis_edu.mesh import _distances_to_surface

    v, f = torus_mesh()
    rng = np.random.default_rng(4)
    mesh = Mesh(v + rng.normal(scale=0.01, size=v.shape), f)
    # points near the surface, far from it, and outside the mesh's box in every direction
    points = np.concatenate([v + rng.normal(scale=0.05, size=v.shape), rng.uniform(-3, 3, size=(200, 3))])
    expected = _brute_point_surface(points, mesh.vertices, mesh.faces)
    assert np.allclose(_distances_to_surface(points, mesh), expected, rtol=1e-9, atol=1e-6)


def test_face_and_vertex_normals():
    v, f = cube_mesh()
    mesh = Mesh(v, f)
    fn = mesh.face_normals()
    centre = v[f].mean(axis=1) - 0.5
    assert (np.einsum("ij,ij->i", fn, centre) > 0).all()  # outward
    vn = mesh.vertex_normals_from_faces()
    np.testing.assert_allclose(np.linalg.norm(vn, axis=1), 1.0, rtol=1e-6)
    assert (np.einsum("ij,ij->i", vn, v - 0.5) > 0).all()


def test_storage_types_and_validation():
    mesh = Mesh(TET_V, TET_F, normals=TET_V + 1)
    assert (
        mesh.vertices.dtype == np.float32
        and mesh.faces.dtype == np.int32
        and mesh.normals.dtype == np.float32
    )
    assert repr(mesh) == "Mesh(4 vertices, 4 triangles, with normals)"
    with pytest.raises(ValueError, match="vertices"):
        Mesh(np.zeros((4, 2)), TET_F)
    with pytest.raises(ValueError, match="vertices"):
        Mesh(np.full((4, 3), np.nan), TET_F)
    with pytest.raises(ValueError, match="faces"):
        Mesh(TET_V, [[0, 1, 4]])
    with pytest.raises(ValueError, match="faces"):
        Mesh(TET_V, [[0, 1, -1]])
    with pytest.raises(TypeError, match="faces"):
        Mesh(TET_V, [[0.0, 1.0, 2.0]])
    with pytest.raises(ValueError, match="normals"):
        Mesh(TET_V, TET_F, normals=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="box"):
        Mesh(TET_V, TET_F).check(box=(0, 1))
    empty = Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))
    assert empty.check().closed and empty.check().n_faces == 0


def test_check_result_as_dict_and_text():
    r = Mesh(TET_V, TET_F).check()
    d = r.as_dict()
    assert d["closed"] and d["euler_characteristic"] == 2 and d["genus"] == 0
    assert "closed" in str(r) and "chi = 2" in str(r)


def test_point_triangle_distance_against_dense_sampling():
    # NumPy reference: the nearest of many points spread over the triangle (barycentric grid)
    from volvis_edu.mesh import _point_triangle_distance2

    rng = np.random.default_rng(5)
    u, v = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    keep = u + v <= 1
    u, v = u[keep], v[keep]
    for _ in range(20):
        a, b, c = rng.normal(size=(3, 3))
        p = rng.normal(size=3) * 2
        samples = a + u[:, None] * (b - a) + v[:, None] * (c - a)
        reference = np.linalg.norm(samples - p, axis=1).min()
        got = np.sqrt(_point_triangle_distance2(*p, np.array([a, b, c])))
        assert got <= reference + 1e-12  # the exact distance is never above a sampled one
        assert reference - got < 0.02 * max(np.linalg.norm(b - a), np.linalg.norm(c - a))
