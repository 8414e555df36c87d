"""Dividing cubes: the subdivision against a plain recursive NumPy version, points on the surface,
outward unit normals, the silhouette of a sphere, the z-buffer and the shading."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import datasets_gen
from volvis_edu import Camera, Volume, dividing_cubes
from volvis_edu.dividing import classify_subcell, render_points, shade, surface_normals

CORNERS = np.array([(c & 1, (c >> 1) & 1, (c >> 2) & 1) for c in range(8)], dtype=np.float64)


def numpy_projector(cam, width, height):
    """World -> (pixel x, pixel y, depth), written out again from the camera's definition."""
    forward = np.subtract(cam.focal_point, cam.position)
    forward = forward / np.linalg.norm(forward)
    right = np.cross(forward, cam.view_up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)

    def project(p):
        rel = np.atleast_2d(p) - cam.position
        depth, across, upward = rel @ forward, rel @ right, rel @ up
        if cam.projection == "perspective":
            focal = 0.5 * height / math.tan(math.radians(cam.view_angle) / 2)
            return 0.5 * width + focal * across / depth, 0.5 * height - focal * upward / depth, depth
        pixel = 2 * cam.parallel_scale / height
        return 0.5 * width + across / pixel, 0.5 * height - upward / pixel, depth

    return project


def numpy_trilinear(data, points):
    """Trilinear interpolation at index coordinates, written out (cell clamped at the upper border)."""
    cell = np.clip(np.floor(points).astype(int), 0, np.array(data.shape) - 2)
    t = points - cell
    out = np.zeros(len(points))
    for a, b, c in CORNERS.astype(int):
        weight = np.prod(np.where([a, b, c], t, 1 - t), axis=1)
        out += weight * data[cell[:, 0] + a, cell[:, 1] + b, cell[:, 2] + c]
    return out


def numpy_dividing_cubes(data, iso, cam, width, height, max_level=30):
    """The same algorithm as plain recursion, one sub-cell at a time.

    Returns the leaves' centres (grid index coordinates, = world with origin 0 and spacing 1) and
    levels, sorted.
    """
    data = np.asarray(data, dtype=np.float64)
    project = numpy_projector(cam, width, height)
    leaves = []

    def visit(lower, size, level):
        corners = lower + size * CORNERS
        values = numpy_trilinear(data, corners)
        if not (values.min() < iso <= values.max()):
            return
        px, py, depth = project(corners)
        if cam.projection == "perspective" and (depth <= 0).any():
            return
        if px.max() < 0 or py.max() < 0 or px.min() > width or py.min() > height:
            return
        if (np.ptp(px) <= 1 and np.ptp(py) <= 1) or level == max_level:
            leaves.append((*(lower + size / 2), level))
            return
        for offset in CORNERS:
            visit(lower + size / 2 * offset, size / 2, level + 1)

    nx, ny, nz = data.shape
    for cell in np.ndindex(nx - 1, ny - 1, nz - 1):
        visit(np.array(cell, dtype=np.float64), 1.0, 0)
    leaves = np.array(leaves).reshape(-1, 4)
    return leaves[np.lexsort(leaves.T[::-1])]


def sorted_leaves(result, vol):
    idx = (result.points.astype(np.float64) - vol.origin) / vol.spacing
    rows = np.column_stack([idx, result.level])
    return rows[np.lexsort(rows.T[::-1])]


SIDE = Camera((3.0, -2.0, 4.5), (3.0, 3.0, 3.0), view_up=(0.2, 0.1, 1.0), parallel_scale=3.4)


@pytest.mark.parametrize(
    ("camera", "size", "max_level"),
    [
        (SIDE, (32, 24), None),
        (Camera((9.0, 8.0, 7.0), (3.0, 3.0, 3.0), projection="perspective", view_angle=40.0), 24, None),
        (SIDE, 48, 1),
    ],
)
def test_subdivision_matches_a_plain_recursive_numpy_version(camera, size, max_level):
    data = datasets_gen.metaballs(size=7, n=2, seed=3).data.astype(np.float64)
    w, h = (size, size) if isinstance(size, int) else size
    result = dividing_cubes(Volume(data), 0.5, camera, (w, h), inside="above", max_level=max_level)
    expected = numpy_dividing_cubes(data, 0.5, camera, w, h, 30 if max_level is None else max_level)
    got = sorted_leaves(result, Volume(data))
    assert len(got) == len(expected) > 20
    np.testing.assert_allclose(got, expected, atol=1e-5)
    assert result.tested[0] == int(
        ((lambda c: (c.min(0) < 0.5) & (c.max(0) >= 0.5))(
            np.stack([data[a : 6 + a, b : 6 + b, c : 6 + c] for a in (0, 1) for b in (0, 1) for c in (0, 1)])
        )).sum()
    )  # fmt: skip


def _sub_cell_half_diagonal(vol, result):
    return 0.5 * np.linalg.norm(vol.spacing) / 2.0 ** result.level.astype(np.float64)


def test_points_lie_within_half_a_sub_cell_of_a_plane():
    # a linear field is reproduced exactly by trilinear interpolation: the bound is exact
    vol = datasets_gen.sphere(size=12)
    x, y, z = vol.grid()
    a = np.array([0.3, 0.5, -0.8])
    plane = vol.with_data(a[0] * x + a[1] * y + a[2] * z + 0.1)
    result = dividing_cubes(plane, 0.0, Camera.fit(vol, azimuth=30, elevation=20), 80)
    distance = np.abs(result.points.astype(np.float64) @ a + 0.1) / np.linalg.norm(a)
    assert len(distance) > 1000
    assert (distance <= _sub_cell_half_diagonal(vol, result) + 1e-6).all()


def test_points_lie_within_half_a_sub_cell_of_a_sphere():
    radius = 0.6
    vol = datasets_gen.sphere(size=40, radius=radius)
    result = dividing_cubes(vol, 0.0, Camera.fit(vol, azimuth=20, elevation=35), 160)
    r = np.linalg.norm(result.points.astype(np.float64), axis=1)
    h = float(vol.spacing[0])
    # plus the trilinear interpolation error of |x| - r: at most (3 h^2 / 8) / |x| (its curvature)
    interpolation = 3 * h**2 / 8 / (radius - math.sqrt(3) * h)
    assert (np.abs(r - radius) <= _sub_cell_half_diagonal(vol, result) + interpolation).all()
    assert result.level.min() == result.level.max() >= 1  # orthographic: one sub-cell size everywhere


def test_normals_are_unit_and_point_outward_for_both_inside_conventions():
    vol = datasets_gen.sphere(size=32)
    cam = Camera.fit(vol, azimuth=30, elevation=20)
    below = dividing_cubes(vol, 0.0, cam, 64)
    p = below.points.astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(below.normals, axis=1), 1.0, atol=1e-5)
    assert ((below.normals * p).sum(axis=1) / np.linalg.norm(p, axis=1) > 0.99).all()
    # the same surface as a density (large inside): the normals must still point out
    above = dividing_cubes(vol.with_data(-vol.data), 0.0, cam, 64, inside="above")
    np.testing.assert_allclose(above.points, below.points)
    np.testing.assert_allclose(above.normals, below.normals, atol=1e-6)


def _pixel_radius(depth, width, height):
    cols, rows = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    return np.hypot(cols - width / 2, rows - height / 2), np.isfinite(depth)


def test_orthographic_silhouette_of_a_sphere_is_right_to_a_pixel_and_has_no_holes():
    radius, n = 0.6, 96
    vol = datasets_gen.sphere(size=40, radius=radius)
    cam = Camera((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), parallel_scale=1.0)
    result = dividing_cubes(vol, 0.0, cam, n)
    dist, lit = _pixel_radius(result.depth, n, n)
    r_px = radius / (2.0 / n)
    assert lit[dist <= r_px - 1].all(), "a pixel inside the silhouette got no point"
    assert not lit[dist >= r_px + 1].any(), "a pixel outside the silhouette got a point"
    # the front of the sphere is what the z-buffer keeps: depth 5 - sqrt(r^2 - d^2)
    inner = dist <= 0.8 * r_px  # (near the rim the depth changes by more than a sub-cell per pixel)
    d_world = dist[inner] * 2.0 / n
    np.testing.assert_allclose(result.depth[inner], 5 - np.sqrt(radius**2 - d_world**2), atol=0.03)


def test_perspective_silhouette_of_a_sphere_is_right_to_a_pixel():
    radius, n, eye, angle = 0.6, 100, 3.0, 40.0
    vol = datasets_gen.sphere(size=40, radius=radius)
    cam = Camera((0.0, 0.0, eye), (0.0, 0.0, 0.0), view_up=(0.0, 1.0, 0.0), projection="perspective",
                     view_angle=angle)  # fmt: skip
    result = dividing_cubes(vol, 0.0, cam, n)
    dist, lit = _pixel_radius(result.depth, n, n)
    # the silhouette is the cone of half-angle asin(r / distance) around the view axis
    r_px = math.tan(math.asin(radius / eye)) * (n / 2) / math.tan(math.radians(angle / 2))
    assert lit[dist <= r_px - 1].all()
    assert not lit[dist >= r_px + 1].any()
    assert result.level.max() > result.level.min()  # nearer cells are split further


def test_the_point_count_grows_with_the_image_area():
    vol = datasets_gen.torus(size=24)
    cam = Camera.fit(vol, azimuth=10, elevation=50)
    counts = [len(dividing_cubes(vol, 0.0, cam, n).points) for n in (32, 64, 128)]
    ratios = np.array(counts[1:]) / counts[:-1]
    assert ((ratios > 3) & (ratios < 5)).all(), counts  # one more halving per doubling: ~4x


def test_a_coarse_preview_covers_every_pixel_the_fine_image_covers():
    vol = datasets_gen.torus(size=20)
    cam = Camera.fit(vol, azimuth=30, elevation=40)
    fine = dividing_cubes(vol, 0.0, cam, 64)
    for level in (0, 1):
        coarse = dividing_cubes(vol, 0.0, cam, 64, max_level=level)
        assert coarse.level.max() == level and len(coarse.tested) == level + 1
        assert (np.isfinite(coarse.depth) | ~np.isfinite(fine.depth)).all()


def test_nothing_in_view_gives_the_background():
    vol = datasets_gen.sphere(size=16)
    away = Camera((0.0, 0.0, 5.0), (0.0, 0.0, 10.0), view_up=(0, 1, 0), projection="perspective")
    result = dividing_cubes(vol, 0.0, away, 16, background=(0.0, 0.5, 1.0))
    assert len(result.points) == 0 and np.isinf(result.depth).all()
    np.testing.assert_allclose(result.image, np.broadcast_to([0.0, 0.5, 1.0], (16, 16, 3)))


# -- the renderer ------------------------------------------------------------------------------------


def test_zbuffer_keeps_the_nearest_point_of_each_pixel():
    rng = np.random.default_rng(4)
    points = rng.uniform(-1, 1, size=(3000, 3))
    normals = surface_normals(rng.normal(size=(3000, 3)))
    cam = Camera((0.3, -4.0, 0.5), (0.0, 0.0, 0.0), parallel_scale=1.1)
    width, height = 20, 15
    image, depth = render_points(points, normals, cam, (width, height), specular=0.0)
    px, py, d = numpy_projector(cam, width, height)(points)
    expected = np.full((height, width), np.inf)
    winner = np.full((height, width), -1)
    for p in range(len(points)):
        c, r = int(np.floor(px[p])), int(np.floor(py[p]))
        if 0 <= c < width and 0 <= r < height and d[p] < expected[r, c]:
            expected[r, c], winner[r, c] = d[p], p
    np.testing.assert_allclose(depth, expected, rtol=1e-6)
    # each pixel is shaded with its winner's normal: Lambert with the headlight, two-sided
    toward_eye = -(np.array(cam.focal_point) - cam.position)
    toward_eye /= np.linalg.norm(toward_eye)
    r, c = np.nonzero(winner >= 0)
    n = normals[winner[r, c]]
    n = np.where(((n @ toward_eye) < 0)[:, None], -n, n)
    grey = 0.15 + 0.85 * np.clip(n @ toward_eye, 0, None)
    np.testing.assert_allclose(
        image[r, c], np.minimum(1, grey[:, None] * np.array([0.9, 0.75, 0.55])), atol=1e-6
    )


def test_shade_is_ambient_plus_lambert_plus_phong():
    rng = np.random.default_rng(5)
    n = surface_normals(rng.normal(size=(50, 3)))
    light, view = np.array([1.0, 2.0, 2.0]), np.array([0.0, 0.0, 3.0])
    got = shade(n, light, view=view, ambient=0.1, diffuse=0.7, specular=0.4, shininess=8)
    l_, v = light / 3.0, view / 3.0
    n_dot_l = n @ l_
    mirror = 2 * n_dot_l[:, None] * n - l_
    spec = np.where(n_dot_l > 0, np.clip(mirror @ v, 0, None) ** 8, 0.0)
    np.testing.assert_allclose(got, 0.1 + 0.7 * np.clip(n_dot_l, 0, None) + 0.4 * spec, rtol=1e-12)


def test_surface_normals_and_the_stopping_rule_pieces():
    np.testing.assert_allclose(surface_normals([[0, 0, 0], [2, 0, 0]]), [[0, 0, 0], [1, 0, 0]])
    values = np.indices((2, 2, 2)).sum(axis=0) - 1.5
    box = np.moveaxis(np.indices((2, 2, 2))[:2], 0, -1).astype(float)
    assert classify_subcell(values, box, 0.0) == "point"  # exactly one pixel: small enough
    assert classify_subcell(values, box * 1.01, 0.0) == "split"
    assert classify_subcell(values, box * [1.5, 0.5], 0.0) == "split"  # too wide, though not too high
    assert classify_subcell(values + 1.5, box * 5, 0.0) == "discard"  # min == iso: nothing below iso


# -- cameras and bad input -----------------------------------------------------------------------


def test_the_camera_is_the_ray_casters_given_as_itself_or_as_a_dict():
    vol = datasets_gen.sphere(size=12)
    cam = Camera.fit(vol, azimuth=40, elevation=20)
    fields = {"position": cam.position, "focal_point": cam.focal_point, "view_up": cam.view_up,
              "projection": cam.projection, "parallel_scale": cam.parallel_scale}  # fmt: skip
    ref = dividing_cubes(vol, 0.0, cam, 24).image
    np.testing.assert_array_equal(dividing_cubes(vol, 0.0, fields, 24).image, ref)
    np.testing.assert_array_equal(dividing_cubes(vol, 0.0, None, 24).image,
                                  dividing_cubes(vol, 0.0, Camera.fit(vol, azimuth=30, elevation=20), 24).image)  # fmt: skip
    with pytest.raises(TypeError, match=r"volvis_edu\.Camera"):
        dividing_cubes(vol, 0.0, SimpleNamespace(**fields), 24)


def test_points_land_where_the_ray_caster_looks():
    # a point on pixel (col, row)'s ray projects into that pixel: one camera for both renderers
    for cam in (Camera((0.2, -4.0, 0.3), (0.0, 0.0, 0.0), parallel_scale=1.3),
                Camera((3.0, -2.0, 1.0), (0.0, 0.1, 0.0), projection="perspective", view_angle=40)):  # fmt: skip
        origins, directions = cam.rays((9, 7))
        points = origins + 2.5 * directions
        pixels, depth = cam.project(points.reshape(-1, 3), (9, 7))
        rows, cols = np.mgrid[0:7, 0:9]
        assert np.allclose(pixels, np.stack([cols.ravel() + 0.5, rows.ravel() + 0.5], axis=1))
        image, zbuf = render_points(points.reshape(-1, 3), -directions.reshape(-1, 3), cam, (9, 7))
        assert (zbuf < np.inf).all()  # every pixel got its own point
        assert np.allclose(zbuf.ravel(), depth, rtol=1e-6)


def test_bad_input_names_the_argument():
    vol = datasets_gen.sphere(size=8)
    cam = Camera.fit(vol, azimuth=30, elevation=20)
    with pytest.raises(ValueError, match="image_size"):
        dividing_cubes(vol, 0.0, cam, 0)
    with pytest.raises(TypeError, match="image_size"):
        dividing_cubes(vol, 0.0, cam, "big")
    with pytest.raises(TypeError, match="camera"):
        dividing_cubes(vol, 0.0, "front", 16)
    with pytest.raises(ValueError, match="iso"):
        dividing_cubes(vol, math.inf, cam, 16)
    with pytest.raises(ValueError, match="inside"):
        dividing_cubes(vol, 0.0, cam, 16, inside="in")
    with pytest.raises(ValueError, match="max_level"):
        dividing_cubes(vol, 0.0, cam, 16, max_level=-1)
    with pytest.raises(ValueError, match="volume"):
        dividing_cubes(np.zeros((5, 5)), 0.0, cam, 16)
    with pytest.raises(ValueError, match="view_up"):
        Camera((0, 0, 5), (0, 0, 0), view_up=(0, 0, 1))
    with pytest.raises(ValueError, match="parallel_scale"):
        Camera((0, 0, 5), (0, 0, 0), view_up=(0, 1, 0), parallel_scale=0)
    with pytest.raises(ValueError, match="projection"):
        Camera((0, 0, 5), (0, 0, 0), view_up=(0, 1, 0), projection="fisheye")
    with pytest.raises(ValueError, match="normals"):
        render_points(np.zeros((3, 3)), np.zeros((2, 3)), cam, 8)
    with pytest.raises(ValueError, match="corner_pixels"):
        classify_subcell(np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), 0.0)
    with pytest.raises(ValueError, match="light"):
        shade([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])


def test_the_benchmark_cases_run_on_tiny_inputs():
    # timings are not asserted (benchmarks/ reports them); the cases must run and put ours first
    from benchmarks import runner

    runner.load_cases()
    for name in ("dividing_cubes_256", "opaque_cubes"):
        rows = runner.run_case(runner.CASES[name], "tiny", repeat=1)
        assert rows[0]["contender"].startswith("volvis_edu.") and rows[0]["ratio"] == 1.0
        assert all(r["seconds"] is None or r["seconds"] > 0 for r in rows)
