"""Slice-contour-connect: bands between two contours, and surfaces from slice stacks."""

import collections
import itertools
import math

import numpy as np
import pytest

import datasets_gen
from volvis_edu import Volume, marching_cubes
from volvis_edu.contour_connect import connect_contours, polygon_area, surface_from_slices
from volvis_edu.mesh import boundary_loops, hausdorff_distance

METHODS = ("shortest-diagonal", "optimal")


def circle(n, radius=1.0, centre=(0.0, 0.0), phase=0.0, ccw=True):
    t = phase + np.arange(n) * 2 * np.pi / n
    pts = np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)])
    return pts if ccw else pts[::-1].copy()


def band_area_aligned(n, r1, r2, h):
    """Exact area of the band between two aligned regular n-gons: n planar isosceles trapezoids
    (any diagonal splits a planar trapezoid into the same area)."""
    s = math.sin(math.pi / n)
    slant = math.hypot((r2 - r1) * math.cos(math.pi / n), h)
    return n * (r1 + r2) * s * slant


def face_normals(mesh):
    v = mesh.vertices.astype(np.float64)
    p0, p1, p2 = (v[mesh.faces[:, k]] for k in range(3))
    return np.cross(p1 - p0, p2 - p0), (p0 + p1 + p2) / 3


@pytest.mark.parametrize("method", METHODS)
def test_concentric_circles_give_a_watertight_band_of_the_right_area(method):
    a, b = circle(48, 1.0), circle(48, 0.6)
    band = connect_contours(a, b, z_a=0.0, z_b=0.5, method=method)
    assert band.n_vertices == band.n_faces == 96
    check = band.check()
    assert check.boundary_edges == 96 and check.holes == 2 and boundary_loops(band.faces) == 2
    assert check.non_manifold_edges == 0 and check.orientation_conflicts == 0 and check.degenerate_faces == 0
    assert check.euler_characteristic == 0 and check.components == 1
    assert band.area() == pytest.approx(band_area_aligned(48, 1.0, 0.6, 0.5), rel=1e-6)  # float32 mesh


def test_normals_point_to_the_left_of_the_first_contour():
    """Counter-clockwise contours: inward, toward higher values as marching squares orients them,
    whichever slice is higher and whichever way the second contour runs."""
    for z_b, ccw_b in itertools.product((1.0, -1.0), (True, False)):
        for method in METHODS:
            band = connect_contours(circle(30), circle(20, 0.8, ccw=ccw_b), z_a=0.0, z_b=z_b, method=method)
            normal, centre = face_normals(band)
            radial = np.einsum("ij,ij->i", normal[:, :2], centre[:, :2])
            assert (radial < 0).all(), (z_b, ccw_b, method)
            assert band.check().orientation_conflicts == 0
    band = connect_contours(circle(30, ccw=False), circle(20, 0.8, ccw=False), z_a=0.0, z_b=1.0)
    normal, centre = face_normals(band)
    assert (np.einsum("ij,ij->i", normal[:, :2], centre[:, :2]) > 0).all()  # clockwise: outward


def star(rng, k, centre=(0.0, 0.0), ccw=True):
    """A star-shaped contour of k points at random angles and radii (counter-clockwise or not)."""
    t = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.6, 1.4, k)
    pts = np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])
    return pts if ccw else pts[::-1].copy()


def check_band(band, a, b, z_a, z_b):
    """What every band between a (m points at z_a) and b (n points at z_b) must be, read off the
    mesh alone: vertices a then b in input order; each triangle one edge between neighbours of
    one contour and its third corner on the other; every edge of both contours used once; no
    directed edge twice (consistent winding); the normals to the left of a's travel."""
    m, n = len(a), len(b)
    np.testing.assert_allclose(band.vertices[:m, :2], a, atol=1e-5)
    np.testing.assert_allclose(band.vertices[m:, :2], b, atol=1e-5)
    assert (band.vertices[:m, 2] == np.float32(z_a)).all() and (band.vertices[m:, 2] == np.float32(z_b)).all()
    faces = band.faces.astype(np.int64)
    assert faces.shape == (m + n, 3) and faces.min() >= 0 and faces.max() < m + n
    used = {"a": [], "b": []}
    directed = []
    for tri in faces.tolist():
        on_a = [v < m for v in tri]
        assert sum(on_a) in (1, 2), tri  # never all three corners on one contour
        side = on_a.count(True) == 2
        for k in range(3):
            p, q = tri[k], tri[(k + 1) % 3]
            directed.append((p, q))
            if (p < m) == (q < m) == side:  # the triangle's edge on its contour
                size, base = (m, 0) if side else (n, m)
                i, j = p - base, q - base
                assert (j - i) % size in (1, size - 1), tri  # neighbours on that contour
                used["a" if side else "b"].append((i, j))
    for name, size in (("a", m), ("b", n)):
        edge_numbers = sorted(i if (j - i) % size == 1 else j for i, j in used[name])  # edge i: (i, i+1)
        assert edge_numbers == list(range(size)), name  # each edge of the contour exactly once
    assert len(set(directed)) == len(directed)  # an edge shared by two triangles runs both ways
    forward = {name: [(j - i) % size == 1 for i, j in used[name]] for name, size in (("a", m), ("b", n))}
    assert len(set(forward["a"])) == 1 and len(set(forward["b"])) == 1  # each contour walked one way
    # up x forward = left: a triangle on a with b above faces left of a when a's edge runs backward
    assert forward["a"][0] == (z_b < z_a)
    same_way = (polygon_area(a) > 0) == (polygon_area(b) > 0)
    assert forward["b"][0] == (forward["a"][0] != same_way)  # the two loops run opposite ways


def greedy_as_documented(a, b):
    """The shortest-diagonal rule as connect_contours documents it, written again from the text:
    b walked the way a runs, start at a[0] and its nearest point of b, at each step the triangle
    whose new diagonal is shorter (a tie steps along a), but never all the way round one point of
    the other contour. Triangles as sets of input indices."""
    m, n = len(a), len(b)
    order = np.arange(n) if (polygon_area(a) > 0) == (polygon_area(b) > 0) else np.arange(n)[::-1]
    j0 = int(np.argmin(np.linalg.norm(b[order] - a[0], axis=1)))
    order = np.roll(order, -j0)
    i = j = run_a = run_b = 0
    triangles = []
    while i + j < m + n:
        if i == m:
            along_a = False
        elif j == n:
            along_a = True
        elif run_a == m - 1 or run_b == n - 1:  # no full turn around one point: a double fan
            along_a = run_b == n - 1
        else:
            along_a = math.dist(a[(i + 1) % m], b[order[j % n]]) <= math.dist(a[i % m], b[order[(j + 1) % n]])
        if along_a:
            triangles.append(frozenset([i % m, (i + 1) % m, m + int(order[j % n])]))
            i, run_a, run_b = i + 1, run_a + 1, 0
        else:
            triangles.append(frozenset([i % m, m + int(order[j % n]), m + int(order[(j + 1) % n])]))
            j, run_a, run_b = j + 1, 0, run_b + 1
    return triangles


@pytest.mark.parametrize(("m", "n"), [(9, 6), (6, 9), (7, 7), (3, 11), (11, 3), (5, 4), (4, 5)])
@pytest.mark.parametrize("ccw_b", [True, False])
def test_every_band_is_a_consistent_strip_between_the_right_slices(m, n, ccw_b):
    """Longer, shorter and equal second contours, both orientations of b, b above and below a."""
    rng = np.random.default_rng(m * 100 + n)
    for trial in range(3):
        a = star(rng, m)
        b = 0.7 * star(rng, n, centre=(0.1, -0.2), ccw=ccw_b)
        for z_a, z_b in ((0.0, 0.5), (2.0, 1.0)):
            bands = {method: connect_contours(a, b, z_a=z_a, z_b=z_b, method=method) for method in METHODS}
            for band in bands.values():
                check_band(band, a, b, z_a, z_b)
            greedy = {frozenset(t) for t in bands["shortest-diagonal"].faces.tolist()}
            assert greedy == set(greedy_as_documented(a, b)), (trial, z_a)
            small = math.comb(m + n, m) * n <= 700 and trial == 0 and z_a == 0  # the brute force: slow
            optimal = brute_force_min_area(a, b, z_a, z_b) if small else bands["optimal"].area()
            assert bands["optimal"].area() == pytest.approx(optimal, rel=1e-6)
            assert bands["shortest-diagonal"].area() >= optimal * (1 - 1e-6)


def brute_force_min_area(a, b, z_a, z_b):
    """Every band of the kind (every start on b walked the way a runs, every order of m steps along
    a and n along b) that is a surface: no edge shared by more than two triangles."""
    a3 = np.column_stack([a, np.full(len(a), z_a)])
    b3 = np.column_stack([b, np.full(len(b), z_b)])
    m, n = len(a), len(b)
    order = np.arange(n) if (polygon_area(a) > 0) == (polygon_area(b) > 0) else np.arange(n)[::-1]

    def area(p, q, r):
        return 0.5 * np.linalg.norm(np.cross(q - p, r - p))

    best = np.inf
    for j0 in range(n):
        for along_a in itertools.combinations(range(m + n), m):
            steps = set(along_a)
            i = j = 0
            total = 0.0
            triangles = []
            for t in range(m + n):
                bj, bk = order[(j0 + j) % n], order[(j0 + j + 1) % n]
                if t in steps:
                    total += area(a3[i % m], b3[bj], a3[(i + 1) % m])
                    triangles.append((i % m, m + bj, (i + 1) % m))
                    i += 1
                else:
                    total += area(a3[i % m], b3[bj], b3[bk])
                    triangles.append((i % m, m + bj, m + bk))
                    j += 1
            edges = collections.Counter(frozenset(e) for t in triangles for e in itertools.combinations(t, 2))
            if max(edges.values()) <= 2:
                best = min(best, total)
    return best


@pytest.mark.parametrize("method", METHODS)
def test_far_apart_or_tiny_contours_still_give_a_surface(method):
    """Where one point of a contour is nearest to all of the other (contours far apart in x/y, a
    3-point contour in a large one), both fans through one span would share a diagonal between
    four triangles: neither method may give that double fan."""
    cases = [
        (circle(12), circle(12, 1.0, centre=(10.0, 0.0))),
        (circle(3), circle(12, 0.2, centre=(0.3, 0.0))),
        (circle(12, 0.2, centre=(0.3, 0.0)), circle(3)),
        (circle(9), circle(5, 0.5, centre=(-40.0, 25.0), ccw=False)),
    ]
    for a, b in cases:
        for z_b in (0.1, -3.0):
            band = connect_contours(a, b, z_a=0.0, z_b=z_b, method=method)
            check_band(band, a, b, 0.0, z_b)
            assert band.check().non_manifold_edges == 0


def test_optimal_is_the_least_area_band_and_greedy_is_no_better():
    rng = np.random.default_rng(2)
    for trial in range(4):
        a = circle(5, 1.0, phase=rng.uniform(0, 6)) * rng.uniform(0.8, 1.2, (5, 1))
        b = circle(4, 0.7, centre=(0.2, -0.1), phase=rng.uniform(0, 6))
        optimal = connect_contours(a, b, z_a=0.0, z_b=0.4, method="optimal").area()
        greedy = connect_contours(a, b, z_a=0.0, z_b=0.4, method="shortest-diagonal").area()
        assert optimal == pytest.approx(brute_force_min_area(a, b, 0.0, 0.4), rel=1e-6), trial
        assert optimal <= greedy + 1e-12


def test_optimal_beats_greedy_where_the_contours_differ():
    a = circle(60, 1.0)
    b = np.column_stack(
        [
            0.3 + 0.5 * np.cos(np.linspace(0, 2 * np.pi, 25, endpoint=False)),
            0.2 * np.sin(np.linspace(0, 2 * np.pi, 25, endpoint=False)),
        ]
    )
    greedy = connect_contours(a, b, z_a=0.0, z_b=0.3)
    optimal = connect_contours(a, b, z_a=0.0, z_b=0.3, method="optimal")
    assert optimal.area() <= greedy.area()
    for band in (greedy, optimal):
        check = band.check()
        assert check.holes == 2 and check.non_manifold_edges == 0 and check.orientation_conflicts == 0


def test_closing_point_is_dropped_and_vertices_keep_the_input_order():
    a = circle(12)
    closed = np.vstack([a, a[:1]])
    band = connect_contours(closed, circle(9, 0.5), z_a=1.0, z_b=2.0)
    assert band.n_vertices == 21
    np.testing.assert_allclose(band.vertices[:12, :2], a, atol=1e-6)
    np.testing.assert_array_equal(band.vertices[:12, 2], 1.0)
    np.testing.assert_array_equal(band.vertices[12:, 2], 2.0)


def test_polygon_area():
    assert polygon_area(circle(4)) == pytest.approx(2.0)
    assert polygon_area(circle(4, ccw=False)) == pytest.approx(-2.0)


# ---------------------------------------------------------------------------------------------
# surfaces from slices
# ---------------------------------------------------------------------------------------------


def test_a_sphere_from_its_slices_is_closed_and_near_marching_cubes():
    vol = datasets_gen.sphere(size=32)
    result = surface_from_slices(vol, 0.0)
    check = result.mesh.check()
    assert check.closed and check.oriented and check.euler_characteristic == 2
    assert not result.branchings and not result.open_lines
    assert len(result.ends) == 2 and len(result.joined) == sum(map(len, result.contours)) - 1
    mc = marching_cubes(vol, 0.0)
    assert np.sign(check.volume) == np.sign(mc.volume())
    assert abs(check.volume / mc.volume() - 1) < 0.03
    assert hausdorff_distance(result.mesh, mc) < 2 * float(vol.spacing[2])
    greedy = surface_from_slices(vol, 0.0, method="shortest-diagonal")
    assert greedy.mesh.area() >= result.mesh.area() - 1e-9


def triangles_by_position(mesh):
    v = mesh.vertices
    return {frozenset(map(tuple, v[f].tolist())) for f in mesh.faces}


@pytest.mark.parametrize("spacing_z", [0.02, 5.0])
def test_slices_are_joined_as_the_band_at_their_real_heights(spacing_z):
    """The least-area band depends on the gap between the slices: the stack's own spacing, not 1."""
    n = 24
    axis = np.linspace(-1, 1, n)
    x, y = np.meshgrid(axis, axis, indexing="ij")
    data = np.full((n, n, 4), -1.0)
    data[:, :, 1] = 1 - (x / 0.9) ** 2 - (y / 0.3) ** 2  # long in x, then long in y
    data[:, :, 2] = 1 - ((x - 0.2) / 0.3) ** 2 - (y / 0.8) ** 2
    h = axis[1] - axis[0]
    result = surface_from_slices(data, 0.0, caps=False, spacing=(h, h, spacing_z), origin=(-1, -1, 3.0))
    ((k, a, b),) = result.joined
    band = connect_contours(
        result.contours[1][a],
        result.contours[2][b],
        z_a=3.0 + spacing_z,
        z_b=3.0 + 2 * spacing_z,
        method="optimal",
    )
    assert triangles_by_position(result.mesh) == triangles_by_position(band)


def two_balls_merging(n=24):
    """Two vertical rods below, fused into one slab above: a fork between two slices."""
    axis = np.linspace(-1, 1, n)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    rods = np.minimum(np.hypot(x - 0.4, y), np.hypot(x + 0.4, y)) - 0.25
    slab = np.maximum(np.abs(x) - 0.7, np.abs(y) - 0.3)
    field = np.where(z < 0, rods, slab)
    field = np.maximum(field, np.abs(z) - 0.7)  # end both inside the grid
    h = axis[1] - axis[0]
    return Volume(-field.astype(np.float32), origin=(-1, -1, -1), spacing=(h, h, h))


def test_branching_is_reported_not_a_crash():
    result = surface_from_slices(two_balls_merging(), 0.0)
    assert len(result.branchings) == 1
    k, below, above = result.branchings[0]
    assert len(below) == 2 and len(above) == 1
    assert result.mesh.n_faces > 0
    assert result.mesh.check().non_manifold_edges == 0
    assert "1 branchings left open" in str(result)


def test_lines_leaving_the_slice_and_holes():
    axis = np.linspace(-1, 1, 20)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    slab = (x + 0.0 * z).astype(np.float32)  # contour lines run across every slice
    result = surface_from_slices(slab, 0.1)
    assert len(result.open_lines) == 20 and result.mesh.n_faces == 0
    rho = np.hypot(x, y)
    tube = np.where(np.abs(z) < 0.6, -np.maximum(rho - 0.8, 0.4 - rho), -1.0).astype(np.float32)
    tube_result = surface_from_slices(tube, 0.0)  # a thick tube: outline and hole joined separately
    check = tube_result.mesh.check()
    assert not tube_result.branchings and check.closed and check.oriented
    assert check.euler_characteristic == 0  # a torus-like closed surface: genus 1


def test_noise_gives_no_non_manifold_edges_and_one_slice_objects_are_reported():
    vol = datasets_gen.white_noise(size=10, seed=3)
    result = surface_from_slices(vol, float(np.median(vol.data)))
    check = result.mesh.check()
    assert result.isolated and check.non_manifold_edges == 0 and check.orientation_conflicts == 0
    assert check.unused_vertices == 0 and check.duplicate_faces == 0
    lone = np.zeros((6, 6, 5), np.float32)
    lone[2:4, 2:4, 2] = 1.0  # an object one slice thick
    alone = surface_from_slices(lone, 0.5)
    assert alone.isolated == [(2, 0)] and alone.mesh.n_faces == 0 and not alone.ends


@pytest.mark.parametrize("ccw", [True, False])
def test_a_cap_with_two_holes_covers_exactly_the_region(ccw):
    from volvis_edu.contour_connect import _cap

    outer = circle(40, 1.0, ccw=ccw)
    holes = [
        circle(12, 0.3, centre=(0.45, 0.1), ccw=not ccw),
        circle(10, 0.25, centre=(-0.4, -0.2), ccw=not ccw),
    ]
    points = np.vstack([outer, *holes])
    for top in (False, True):
        faces = _cap(outer, holes, top)
        assert len(faces) == 40 + 12 + 10 - 2 + 2 * 2  # a bridge adds two triangles per hole
        p0, p1, p2 = (points[faces[:, k]] for k in range(3))
        u, v = p1 - p0, p2 - p0
        signed = 0.5 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        want = abs(polygon_area(outer)) - sum(abs(polygon_area(h)) for h in holes)
        # all triangles turn the same way (none folded over), and together they cover the region
        assert (np.sign(signed) == np.sign(signed[0])).all()
        assert abs(signed.sum()) == pytest.approx(want, rel=1e-9)
        # facing: a bottom cap of a counter-clockwise outline faces up (+z), a top cap down
        assert (signed[0] > 0) == (ccw != top)


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda: connect_contours(circle(8)[:2], circle(8), z_a=0, z_b=1), ValueError, "contour_a"),
        (lambda: connect_contours(circle(8), np.zeros((5, 3)), z_a=0, z_b=1), ValueError, "contour_b"),
        (
            lambda: connect_contours(circle(8), [[0, 0], [1, 1], [2, 2]], z_a=0, z_b=1),
            ValueError,
            "contour_b",
        ),
        (lambda: connect_contours(circle(8), circle(8) * np.nan, z_a=0, z_b=1), ValueError, "contour_b"),
        (lambda: connect_contours(circle(8), circle(8), z_a=1, z_b=1), ValueError, "z_a and z_b"),
        (
            lambda: connect_contours(circle(8), circle(8), z_a=1, z_b=1 + 1e-12),
            ValueError,
            "z_a and z_b.*float32",
        ),
        (lambda: connect_contours(circle(8), circle(8), z_a=0, z_b=1e39), ValueError, "z_b.*1e\\+39"),
        (
            lambda: connect_contours(circle(8), [[0, 0], [1, 1], [1, 0], [0, 1]], z_a=0, z_b=1),
            ValueError,
            "contour_b.*cancel",
        ),
        (
            lambda: connect_contours(np.vstack([circle(8)[:3], circle(8)[2:]]), circle(8), z_a=0, z_b=1),
            ValueError,
            "contour_a.*points 2 and 3",
        ),
        (lambda: connect_contours(circle(8) * 1e300, circle(8), z_a=0, z_b=1), ValueError, "contour_a"),
        (lambda: connect_contours(circle(8), circle(8), z_a="0", z_b=1), TypeError, "z_a"),
        (lambda: connect_contours(circle(8), circle(8), z_a=0, z_b=1, method="best"), ValueError, "method"),
        (lambda: surface_from_slices(np.zeros((4, 4)), 0.5), ValueError, "volume"),
        (lambda: surface_from_slices(np.zeros((4, 4, 4)), [0.5, 1]), TypeError, "level"),
        (lambda: surface_from_slices(np.zeros((4, 4, 4)), 0.5, caps=1), TypeError, "caps"),
    ],
)
def test_bad_input_names_the_argument(call, error, words):
    with pytest.raises(error, match=words):
        call()
