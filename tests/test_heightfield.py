"""Height-field meshes: world coordinates, a consistent upward winding, a disc's topology,
normals from the gradient, and the conversion to pyvista."""

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import datasets_gen
from volvis_edu import Volume
from volvis_edu.heightfield import height_field, height_field_faces


def _face_normals(vertices, faces):
    v = vertices.astype(np.float64)
    return np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])


def test_vertices_are_the_samples_in_world_coordinates():
    heights = np.random.default_rng(0).normal(size=(4, 6))
    hf = height_field(heights, spacing=(0.5, 2.0), origin=(-1.0, 3.0), scale=3.0)
    assert hf.vertices.dtype == np.float32 and hf.vertices.shape == (24, 3)
    expected = [(-1.0 + 0.5 * i, 3.0 + 2.0 * j, 3.0 * heights[i, j]) for i in range(4) for j in range(6)]
    assert np.allclose(hf.vertices, expected, atol=1e-5)


def test_a_2d_volume_carries_its_own_grid():
    vol = datasets_gen.hills2d(size=(9, 7), seed=3)
    hf = height_field(vol, scale=0.5)
    assert np.allclose(hf.vertices[:, :2].min(axis=0), vol.origin)
    assert np.allclose(hf.vertices[:, :2].max(axis=0), [b[1] for b in vol.bounds])
    assert np.allclose(hf.vertices[:, 2], 0.5 * vol.data.ravel(), atol=1e-6)


def test_every_triangle_is_half_a_cell_and_faces_up():
    hf = height_field(np.random.default_rng(1).normal(size=(5, 8)) * 10, spacing=(0.3, 0.7), scale=-4.0)
    assert hf.faces.dtype == np.int32 and hf.faces.shape == (2 * 4 * 7, 3)
    normals = _face_normals(hf.vertices, hf.faces)
    # Whatever the heights, the projection onto the xy-plane is counter-clockwise with area h_x h_y / 2.
    assert np.allclose(normals[:, 2], 0.3 * 0.7, rtol=1e-5)
    xy = hf.vertices[hf.faces][:, :, :2]
    assert np.allclose(np.ptp(xy, axis=1), [0.3, 0.7], rtol=1e-5)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 9), st.integers(2, 9))
def test_the_mesh_is_a_consistently_oriented_disc(nx, ny):
    faces = height_field_faces((nx, ny))
    directed = Counter((int(a), int(b)) for f in faces for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])))
    assert max(directed.values()) == 1  # no edge twice in the same direction: consistent winding
    undirected = Counter(tuple(sorted(e)) for e in directed)
    boundary = [e for e, c in undirected.items() if c == 1]
    assert set(undirected.values()) <= {1, 2}
    assert len(boundary) == 2 * (nx - 1) + 2 * (ny - 1)
    # Euler characteristic V - E + F of a disc is 1.
    assert nx * ny - len(undirected) + len(faces) == 1
    assert len(np.unique(faces)) == nx * ny  # every sample is used


def test_normals_of_a_tilted_plane_are_exact():
    x, y = np.meshgrid(np.linspace(0, 1, 6), np.linspace(0, 2, 5), indexing="ij")
    vol = Volume(0.5 * x - 0.25 * y, spacing=(0.2, 0.5))
    hf = height_field(vol, scale=2.0)
    expected = np.array([-1.0, 0.5, 1.0]) / np.linalg.norm([-1.0, 0.5, 1.0])
    assert np.allclose(hf.normals, expected, atol=1e-6)


def test_vertex_normals_agree_with_the_faces_around_them():
    vol = datasets_gen.hills2d(size=40, seed=0)
    hf = height_field(vol, scale=0.8)
    face_n = _face_normals(hf.vertices, hf.faces)
    accumulated = np.zeros((len(hf.vertices), 3))
    for corner in range(3):
        np.add.at(accumulated, hf.faces[:, corner], face_n)
    accumulated /= np.linalg.norm(accumulated, axis=1, keepdims=True)
    assert (np.einsum("ij,ij->i", accumulated, hf.normals) > 0.98).all()


def test_colour_scalars_follow_the_vertices():
    heights = np.arange(12.0).reshape(3, 4)
    colour = heights[::-1] * 10
    hf = height_field(heights, colour_by=colour, normals=False)
    assert hf.normals is None
    assert np.allclose(hf.scalars, colour.ravel())
    assert np.allclose(hf.vertices[:, 2], heights.ravel())


def test_to_pyvista_gives_the_same_surface_and_upward_normals():
    from volvis_edu.viz import to_pyvista

    vol = datasets_gen.hills2d(size=24, seed=5)
    hf = height_field(vol, scale=0.5, colour_by=vol.data)
    poly = to_pyvista(hf)
    assert poly.n_points == 24 * 24 and poly.n_cells == 2 * 23 * 23
    assert np.isclose(poly.area, poly.compute_cell_sizes()["Area"].sum())
    vtk_normals = poly.compute_normals(
        cell_normals=True, point_normals=False, auto_orient_normals=False, consistent_normals=False
    )["Normals"]
    assert (vtk_normals[:, 2] > 0).all()
    flat = to_pyvista(height_field(np.zeros((5, 3)), spacing=(0.5, 2.0)))
    assert np.isclose(flat.area, 4 * 0.5 * 2 * 2.0)


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda: height_field(np.zeros((3, 3, 3))), ValueError, "heights must be a 2D"),
        (lambda: height_field(np.zeros((1, 5))), ValueError, "at least 2 samples"),
        (lambda: height_field(np.zeros((3, 3)), scale=np.inf), ValueError, "scale must be finite"),
        (lambda: height_field(np.zeros((3, 3)), spacing=(1, 0)), ValueError, "spacing must be > 0"),
        (
            lambda: height_field(np.zeros((3, 3)), colour_by=np.zeros((3, 4))),
            ValueError,
            "colour_by must have",
        ),
        (lambda: height_field(Volume(np.zeros((3, 3))), spacing=2), TypeError, "give spacing/origin when"),
        (lambda: height_field_faces((1, 4)), ValueError, "shape must be at least"),
    ],
)
def test_bad_input_names_the_argument(call, error, words):
    with pytest.raises(error, match=words):
        call()
