"""Opaque cubes (cuberille): kernels against plain NumPy, and the shell is a closed, outward surface."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis.extra import numpy as hnp

import datasets_gen
from volvis_edu import Volume, opaque_cubes
from volvis_edu.cuberille import MERGED, SHEET_COUNT, SHEET_LABEL, boundary_faces, surface_cells

# -- plain NumPy references of the same steps ------------------------------------------------------


def numpy_surface_cells(f, iso):
    f = np.asarray(f, dtype=np.float64)
    nx, ny, nz = f.shape
    corners = np.stack(
        [f[a : nx - 1 + a, b : ny - 1 + b, c : nz - 1 + c] for a in (0, 1) for b in (0, 1) for c in (0, 1)]
    )
    return (corners.min(axis=0) < iso) & (corners.max(axis=0) >= iso)


def numpy_boundary_faces(solid):
    """Rows (i, j, k, axis, step): pad with empty boxes, compare each box with its neighbour."""
    solid = np.asarray(solid, dtype=bool)
    padded = np.pad(solid, 1)
    rows = []
    for axis in range(3):
        for step in (-1, 1):
            neighbour = np.roll(padded, -step, axis=axis)[1:-1, 1:-1, 1:-1]
            for i, j, k in np.argwhere(solid & ~neighbour):
                rows.append((i, j, k, axis, step))
    rows = np.array(rows, dtype=np.int64).reshape(-1, 5)
    return rows[np.lexsort(rows.T[::-1])]


def sorted_rows(rows):
    rows = np.asarray(rows, dtype=np.int64)
    return rows[np.lexsort(rows.T[::-1])]


def squares_of(faces, spacing, shift):
    """World (centre, normal) of each face row: the square the triangles must tile."""
    faces = np.asarray(faces)
    centre = faces[:, :3] + 0.5 + shift
    normal = np.zeros((len(faces), 3))
    normal[np.arange(len(faces)), faces[:, 3]] = faces[:, 4]
    centre = centre + 0.5 * normal
    return centre * spacing, normal


# -- classify ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("data", "iso"),
    [
        (datasets_gen.white_noise(size=(9, 7, 8), seed=1).data, 0.0),
        (datasets_gen.head_phantom(size=12, noise=0).data, 95.0),  # int16, many samples equal to iso
        (np.random.default_rng(2).integers(0, 3, size=(6, 5, 4)), 1.0),
    ],
)
def test_surface_cells_kernel_matches_numpy(data, iso):
    np.testing.assert_array_equal(surface_cells(data, iso), numpy_surface_cells(data, iso))


def test_surface_cells_tie_convention():
    f = np.zeros((2, 2, 2))
    f[1] = 1.0
    assert surface_cells(f, 1.0).all()  # a corner below and one equal to iso: crosses
    assert not surface_cells(f, 0.0).any()  # none below 0: nothing crosses, though corners equal iso
    assert not surface_cells(f, 1.5).any()


# -- faces -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_boundary_faces_kernel_matches_numpy(seed):
    rng = np.random.default_rng(seed)
    solid = rng.random(tuple(rng.integers(1, 7, size=3))) < 0.5
    np.testing.assert_array_equal(sorted_rows(boundary_faces(solid)), numpy_boundary_faces(solid))


def test_boundary_faces_of_one_box_and_a_pair():
    one = np.zeros((3, 3, 3), bool)
    one[1, 1, 1] = True
    faces = boundary_faces(one)
    assert len(faces) == 6 and (faces[:, :3] == 1).all()
    assert {(a, s) for a, s in faces[:, 3:]} == {(a, s) for a in range(3) for s in (-1, 1)}
    two = one.copy()
    two[2, 1, 1] = True
    rows = {tuple(r) for r in boundary_faces(two).tolist()}
    assert len(rows) == 10 and (1, 1, 1, 0, 1) not in rows and (2, 1, 1, 0, -1) not in rows


def test_boundary_faces_rejects_non_binary_input():
    with pytest.raises(ValueError, match="solid"):
        boundary_faces(np.full((2, 2, 2), 3))
    with pytest.raises(ValueError, match="solid"):
        boundary_faces(np.zeros((2, 2)))


# -- the sheet tables (built by code): properties a table typed in by hand could break ------------


def _transform(pattern, perm, flips):
    """Pattern of the 8 boxes after permuting and mirroring the block's axes."""
    out = 0
    for a, b, c in itertools.product((0, 1), repeat=3):
        if (pattern >> (a + 2 * b + 4 * c)) & 1:
            coords = [a, b, c]
            new = [coords[perm[axis]] ^ flips[axis] for axis in range(3)]
            out |= 1 << (new[0] + 2 * new[1] + 4 * new[2])
    return out


def test_sheet_counts_are_invariant_under_the_48_symmetries_of_the_cube():
    for perm in itertools.permutations(range(3)):
        for flips in itertools.product((0, 1), repeat=3):
            moved = np.array([_transform(p, perm, flips) for p in range(256)])
            np.testing.assert_array_equal(SHEET_COUNT[moved], SHEET_COUNT)


def test_sheet_tables_cover_exactly_the_shell_faces():
    for pattern in range(256):
        labels = SHEET_LABEL[pattern]
        on_shell = labels >= 0
        # a face of the block is on the shell when its two boxes differ
        expected = []
        for n in range(3):
            o0, o1 = (a for a in range(3) if a != n)
            for t1, t0 in itertools.product((0, 1), repeat=2):
                lo = [0, 0, 0]
                lo[o0], lo[o1] = t0, t1
                hi = list(lo)
                hi[n] = 1
                bit = lambda c, p=pattern: (p >> (c[0] + 2 * c[1] + 4 * c[2])) & 1  # noqa: E731
                expected.append(bit(lo) != bit(hi))
        np.testing.assert_array_equal(on_shell, expected)
        if on_shell.any():
            counts = np.bincount(labels[on_shell])
            assert len(counts) == SHEET_COUNT[pattern] and counts.min() >= 3  # a sheet turns round the point
    assert SHEET_COUNT[0] == SHEET_COUNT[255] == 0
    assert SHEET_COUNT[0b10000001] == 2  # two boxes meeting only at the point: two sheets
    # four shell faces around a half-axis happen only for two boxes diagonal across it
    assert not MERGED[[1, 3, 15, 254]].any()


# -- the shell mesh --------------------------------------------------------------------------------


def _assert_closed_outward(mesh, solid_count, box_volume):
    report = mesh.check()
    assert report.boundary_edges == 0, report
    assert report.non_manifold_edges == 0, report
    assert report.orientation_conflicts == 0, report
    assert report.degenerate_faces == 0 and report.duplicate_faces == 0 and report.unused_vertices == 0
    # outward orientation: the divergence theorem gives the solid's volume, box by box, and > 0
    np.testing.assert_allclose(report.volume, solid_count * box_volume, rtol=1e-5)
    return report


@pytest.mark.parametrize(
    ("name", "variant", "chi", "components"),
    [
        ("sphere", "cells", 4, 2),  # a layer of cells around a sphere: outer and inner sphere
        ("sphere", "voxels", 2, 1),
        ("torus", "cells", 0, 2),
        ("torus", "voxels", 0, 1),
    ],
)
def test_shell_of_analytic_surfaces_is_closed_with_the_right_topology(name, variant, chi, components):
    vol = getattr(datasets_gen, name)(size=24)
    mesh = opaque_cubes(vol, 0.0, variant=variant)
    solid = surface_cells(vol, 0.0) if variant == "cells" else vol.data < 0
    report = _assert_closed_outward(mesh, int(solid.sum()), float(np.prod(vol.spacing)))
    assert report.euler_characteristic == chi and report.components == components


@pytest.mark.parametrize("variant", ["cells", "voxels"])
def test_shell_of_white_noise_is_a_closed_oriented_manifold(variant):
    vol = datasets_gen.white_noise(size=14, seed=5)
    mesh = opaque_cubes(vol, 0.0, variant=variant)
    solid = surface_cells(vol, 0.0) if variant == "cells" else vol.data < 0
    _assert_closed_outward(mesh, int(solid.sum()), float(np.prod(vol.spacing)))


@settings(max_examples=60, deadline=None)
@given(hnp.arrays(np.bool_, hnp.array_shapes(min_dims=3, max_dims=3, min_side=2, max_side=5)))
def test_any_set_of_voxels_gives_a_closed_outward_shell(solid):
    # every inside voxel is one box: pinched edges and corners of all kinds occur
    mesh = opaque_cubes(np.where(solid, -1.0, 1.0), 0.0, variant="voxels")
    if not solid.any():
        assert mesh.n_faces == 0
        return
    _assert_closed_outward(mesh, int(solid.sum()), 1.0)


def test_two_boxes_sharing_only_an_edge_stay_two_closed_boxes():
    solid = np.zeros((2, 2, 2), bool)
    solid[0, 0, 0] = solid[1, 1, 0] = True
    mesh = opaque_cubes(np.where(solid, -1.0, 1.0), 0.0, variant="voxels")
    report = _assert_closed_outward(mesh, 2, 1.0)
    assert report.components == 2 and report.euler_characteristic == 4 and mesh.n_faces == 24


def test_triangles_tile_exactly_the_boundary_squares_facing_out():
    vol = Volume(
        datasets_gen.white_noise(size=6, seed=10).data, origin=(1.0, -2.0, 0.5), spacing=(0.5, 1.0, 2.0)
    )
    for variant, shift in (("cells", 0.0), ("voxels", -0.5)):
        mesh = opaque_cubes(vol, 0.0, variant=variant)
        solid = numpy_surface_cells(vol.data, 0.0) if variant == "cells" else vol.data < 0
        centres, normals = squares_of(numpy_boundary_faces(solid), vol.spacing, shift)
        centres += vol.origin
        tri = mesh.vertices[mesh.faces].astype(np.float64)
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        tri_normal = cross / np.linalg.norm(cross, axis=1, keepdims=True)
        centroid = tri.mean(axis=1)
        # assign each triangle to the square whose plane and extent contain its centroid
        half = 0.5 * vol.spacing
        inside = (np.abs(centroid[:, None, :] - centres[None]) <= half + 1e-6).all(axis=2)
        on_plane = np.abs(((centroid[:, None, :] - centres[None]) * normals[None]).sum(axis=2)) < 1e-5
        owner = inside & on_plane & ((tri_normal[:, None, :] * normals[None]).sum(axis=2) > 0.999)
        assert (owner.sum(axis=1) == 1).all(), "every triangle lies in one square and faces out"
        if variant == "voxels":  # this field has pinched edges: some squares are fans around their centre
            assert mesh.n_faces > 2 * len(centres)
        area = 0.5 * np.linalg.norm(cross, axis=1)
        per_square = owner.T.astype(float) @ area
        square_area = np.prod(vol.spacing) / vol.spacing[np.abs(normals).argmax(axis=1)]
        np.testing.assert_allclose(per_square, square_area, rtol=1e-5)


def test_voxel_boxes_are_centred_on_their_samples():
    f = np.ones((3, 3, 3))
    f[2, 1, 0] = -1.0
    mesh = opaque_cubes(Volume(f, origin=(10.0, 0.0, 0.0), spacing=2.0), 0.0, variant="voxels")
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    np.testing.assert_allclose((lo + hi) / 2, [14.0, 2.0, 0.0])
    np.testing.assert_allclose(hi - lo, [2.0, 2.0, 2.0])


def test_inside_above_takes_the_other_side_for_voxels_only():
    vol = datasets_gen.metaballs(size=16, n=3, seed=0)
    dense = opaque_cubes(vol, 0.5, variant="voxels", inside="above")
    _assert_closed_outward(dense, int((vol.data >= 0.5).sum()), float(np.prod(vol.spacing)))
    cells_a = opaque_cubes(vol, 0.5, inside="above")
    cells_b = opaque_cubes(vol, 0.5, inside="below")
    np.testing.assert_array_equal(cells_a.faces, cells_b.faces)


def test_empty_when_no_cell_contains_the_iso_value():
    mesh = opaque_cubes(datasets_gen.sphere(size=8), 5.0)
    assert mesh.n_faces == 0 and mesh.n_vertices == 0


def test_bad_input_names_the_argument():
    vol = datasets_gen.sphere(size=6)
    with pytest.raises(ValueError, match="iso"):
        opaque_cubes(vol, float("nan"))
    with pytest.raises(TypeError, match="iso"):
        opaque_cubes(vol, "0")
    with pytest.raises(ValueError, match="variant"):
        opaque_cubes(vol, 0.0, variant="lego")
    with pytest.raises(ValueError, match="inside"):
        opaque_cubes(vol, 0.0, inside="out")
    with pytest.raises(ValueError, match="volume"):
        opaque_cubes(np.zeros((4, 4)), 0.0)


def test_every_pattern_of_the_boxes_around_a_lattice_point_gives_a_closed_shell():
    # the 8 boxes around one lattice point in all 255 non-empty solid/empty patterns, each block
    # alone in its own corner of one grid (two empty voxels between blocks keep them apart)
    solid = np.zeros((16 * 4, 16 * 4, 4), dtype=bool)
    for pattern in range(1, 256):
        u, v = divmod(pattern, 16)
        for a, b, c in itertools.product((0, 1), repeat=3):
            solid[4 * u + 1 + a, 4 * v + 1 + b, 1 + c] = (pattern >> (a + 2 * b + 4 * c)) & 1
    mesh = opaque_cubes(np.where(solid, -1.0, 1.0), 0.0, variant="voxels")
    report = _assert_closed_outward(mesh, int(solid.sum()), 1.0)
    assert report.components >= 255
