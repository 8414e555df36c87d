"""The shared validator and the findings of issue 15: each reproducer is a test here.

Volumes are tiny (<= 12^3) and reuse the dtypes the other library tests compile for, so this
file costs seconds once the kernels are cached.
"""

from __future__ import annotations

import numpy as np
import pytest

import datasets_gen
from volvis_edu import (
    Camera,
    Lighting,
    Mesh,
    TransferFunction,
    Volume,
    dividing_cubes,
    gradient,
    marching_cubes,
    marching_tetrahedra,
    opaque_cubes,
    render,
    render_slices,
    signed_distance,
    splat,
    trilinear,
)
from volvis_edu import _validate as v
from volvis_edu.rendering import raycast
from volvis_edu.rendering.shading import blinn_phong


def _ball(n=12):
    x = np.linspace(-1, 1, n)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    return np.sqrt(X**2 + Y**2 + Z**2) - 0.5


RAMP_TF = TransferFunction([(0, 0), (1, 1)])


# -- silent wrong results ------------------------------------------------------------------------


def test_empty_space_skipping_keeps_blocks_with_values_far_outside_the_range():
    # 1e17 cast to int64 before clipping wrapped around: the block looked empty, the image black.
    D = np.full((8, 8, 8), 1e17)
    D[0] = 0
    skipped = render(D, RAMP_TF, size=(8, 8))
    plain = render(D, RAMP_TF, size=(8, 8), skip_empty=False)
    assert skipped[..., 3].max() == pytest.approx(1.0)
    np.testing.assert_allclose(skipped, plain, atol=1e-6)


def test_visible_blocks_with_a_netcdf_fill_value():
    low = np.array([[[-1.0]], [[9.97e36]]], dtype=np.float32)
    visible = raycast.visible_blocks(low, low, RAMP_TF, RAMP_TF.table()[:, 3])
    assert visible.tolist() == [[[False]], [[True]]]  # 9.97e36 classifies as the last entry (alpha 1)


def test_trilinear_on_the_grids_own_last_sample_is_not_nan():
    vol = Volume(np.ones((4, 4, 4)), origin=0.1, spacing=0.1)
    assert trilinear(vol, vol.index_to_world([3, 3, 3])) == 1.0
    assert trilinear(vol, vol.index_to_world([0, 0, 0])) == 1.0
    # a point really outside stays outside
    assert np.isnan(trilinear(vol, vol.index_to_world([3.001, 3, 3])))


@pytest.mark.parametrize("dtype", [">f8", ">f4", ">i2"])
def test_big_endian_arrays_work_like_native_ones(dtype):
    phi = _ball()
    data = (phi * 100).astype(dtype) if dtype == ">i2" else phi.astype(dtype)
    native = data.astype(data.dtype.newbyteorder("="))
    np.testing.assert_array_equal(gradient(data), gradient(native))
    assert marching_cubes(data, 0.0).n_faces == marching_cubes(native, 0.0).n_faces > 0
    assert marching_tetrahedra(data, 0.0).n_faces == marching_tetrahedra(native, 0.0).n_faces > 0
    assert opaque_cubes(data, 0.0).n_faces == opaque_cubes(native, 0.0).n_faces > 0
    assert trilinear(data, [5.5, 5.5, 5.5]) == trilinear(native, [5.5, 5.5, 5.5])
    assert len(dividing_cubes(data, 0.0, image_size=8).points) == len(
        dividing_cubes(native, 0.0, image_size=8).points
    )


def test_fields_reach_kernels_in_few_dtypes_native_and_writeable():
    ro = np.zeros((3, 3, 3))
    ro.flags.writeable = False
    for arr, want in [
        (np.zeros((3, 3), np.int8), np.int16),
        (np.zeros((3, 3), np.uint16), np.float32),
        (np.zeros((3, 3), np.int64), np.float64),
        (np.zeros((3, 3), bool), np.uint8),
        (np.zeros((3, 3), ">f4"), np.float32),
        (ro, np.float64),
        (np.zeros((6, 6))[::2, ::2], np.float64),
    ]:
        out = v.as_field(arr)
        assert out.dtype == want and out.dtype.isnative and out.flags.writeable and out.flags.c_contiguous


def test_signed_distance_takes_a_0_255_mask_as_a_mask():
    mask = _ball() < 0
    from_bool = signed_distance(mask)
    np.testing.assert_array_equal(signed_distance(mask.astype(np.uint8) * 255), from_bool)
    np.testing.assert_array_equal(signed_distance(mask.astype(np.int32)), from_bool)
    assert from_bool.min() < -1  # the inside is negative, not the level set's zero


@pytest.mark.parametrize("scale", [10.0, 1e-200, 1e200, 3.0])
def test_signed_distance_depends_only_on_the_sign_and_zero_crossing(scale):
    phi = datasets_gen.metaballs(size=12, seed=3).data.astype(np.float64) - datasets_gen.METABALL_ISO
    np.testing.assert_allclose(signed_distance(phi * scale), signed_distance(phi), atol=1e-9)


def test_lookup_of_nan_is_nan_not_an_index_error():
    out = RAMP_TF.lookup(np.array([np.nan, 0.5]))
    assert np.isnan(out[0]).all()
    np.testing.assert_allclose(out[1], RAMP_TF([0.5])[0], atol=1e-3)


def test_transfer_function_range_that_overflows_is_refused():
    with pytest.raises(ValueError, match="range: the table's span"):
        TransferFunction([(0, 0), (1, 1)], range=(-1e308, 1e308))
    with pytest.raises(ValueError, match="opacity and color"):
        TransferFunction([(-1e308, 0), (1e308, 1)])


# -- misleading errors -----------------------------------------------------------------------


def test_a_huge_finite_sample_is_called_huge_not_non_finite():
    D = np.zeros((8, 8, 8))
    D[4, 4, 4] = 1.7e308
    with pytest.raises(ValueError, match=r"values up to 1.7e\+308.*float32") as info:
        render(D, RAMP_TF, mode="shaded", size=(8, 8))
    assert "non-finite" not in str(info.value)


@pytest.mark.parametrize("spacing", [1e200, 1e-200])
def test_extreme_spacing_is_refused_naming_spacing(spacing):
    with pytest.raises(ValueError, match=r"^spacing must lie in"):
        Volume(np.ones((4, 4, 4)), spacing=spacing)


def test_splat_with_tiny_spacing_has_no_linalg_error():
    # 1e-100 is inside the grid limits; the footprint's covariance once underflowed to 0
    vol = Volume((_ball(8) < 0).astype(np.float64), spacing=1e-100)
    big = Volume(vol.data)
    np.testing.assert_allclose(splat(vol, RAMP_TF, size=(8, 8)), splat(big, RAMP_TF, size=(8, 8)), atol=1e-9)


def test_camera_far_away_is_not_called_parallel():
    cam = Camera((0, -1e300, 0), (0, 0, 0))
    forward, right, up = cam.basis()
    np.testing.assert_allclose(forward, [0, 1, 0])
    np.testing.assert_allclose(up, [0, 0, 1])
    with pytest.raises(ValueError, match="view_up must not be parallel"):
        Camera((0, -1e300, 0), (0, 0, 0), view_up=(0, 1, 0))
    with pytest.raises(ValueError, match="overflows"):
        Camera((0, -1e308, 0), (0, 1e308, 0))


@pytest.mark.parametrize("name", ["ambient", "diffuse", "specular"])
def test_lighting_coefficients_share_one_rule(name):
    data = np.random.default_rng(0).random((6, 6, 6))
    for call in (
        lambda kw: render(data, RAMP_TF, mode="shaded", size=(4, 4), lighting=Lighting(**kw)),
        lambda kw: blinn_phong([1, 1, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1], **kw),
        lambda kw: dividing_cubes(_ball(6), 0.0, image_size=4, **kw),
    ):
        with pytest.raises(ValueError, match=f"^{name} must be <= 1"):
            call({name: 1e308})
        with pytest.raises(ValueError, match=f"^{name} must be >= 0"):
            call({name: -1})


# -- loose validation ----------------------------------------------------------------------------


def test_strings_and_complex_numbers_are_refused():
    with pytest.raises(TypeError, match=r"^spacing"):
        Volume(np.ones((3, 3, 3)), spacing=("1", "1", "1"))
    with pytest.raises(TypeError, match=r"^points"):
        trilinear(np.ones((3, 3, 3)), np.array([[1 + 1j, 1, 1]]))
    with pytest.raises(TypeError, match=r"^iso"):
        marching_cubes(_ball(), 1 + 0j)


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"color": (2, 0, 0)}, ValueError, "^color must have components in"),
        ({"background": (0, 0, -1)}, ValueError, "^background"),
        ({"shininess": -1}, ValueError, "^shininess must be >= 0"),
        ({"two_sided": 1}, TypeError, "^two_sided must be True or False"),
        ({"light": (0, 0, 0)}, ValueError, "^light must be a non-zero"),
    ],
)
def test_dividing_cubes_checks_its_shading_arguments(kwargs, error, words):
    with pytest.raises(error, match=words):
        dividing_cubes(_ball(6), 0.0, image_size=4, **kwargs)


def test_iso_values_have_one_rule_everywhere():
    ball = _ball(8)
    for several in (marching_cubes, marching_tetrahedra):
        assert len(several(ball, np.array([0.0, 0.1]))) == 2
        assert len(several(ball, (x for x in [0.0]))) == 1
        with pytest.raises(TypeError, match=r"^iso must be a number or a one-dimensional"):
            several(ball, np.zeros((1, 1)))
        with pytest.raises(ValueError, match=r"^iso is an empty"):
            several(ball, [])
    for one in (opaque_cubes, lambda b, iso: dividing_cubes(b, iso, image_size=4)):
        assert one(ball, np.float32(0.0)) is not None
        with pytest.raises(TypeError, match=r"^iso must be one number here"):
            one(ball, np.array([0.0]))


def test_masked_arrays_are_refused_unless_nothing_is_masked():
    phi = _ball(8)
    masked = np.ma.masked_array(phi, mask=phi > 0.3)
    with pytest.raises(ValueError, match=r"masked array with .* masked sample"):
        marching_cubes(masked, 0.0)
    with pytest.raises(ValueError, match="masked"):
        Volume(masked)
    clean = np.ma.masked_array(phi)
    assert marching_cubes(clean, 0.0).n_faces == marching_cubes(phi, 0.0).n_faces


def test_flags_and_cameras_have_one_rule_everywhere():
    ball = (_ball(6) < 0).astype(np.float64)
    cam = {"position": (0, -10, 0), "focal_point": (0, 0, 0), "parallel_scale": 2.0}
    images = [f(ball, RAMP_TF, cam, size=(4, 4)) for f in (render, render_slices, splat)]
    assert all(im.shape == (4, 4, 4) for im in images)
    for f in (render, render_slices, splat):
        with pytest.raises(TypeError, match=r"^premultiplied must be True or False"):
            f(ball, RAMP_TF, size=(4, 4), premultiplied=1)
        with pytest.raises(TypeError, match=r"^camera must be a volvis_edu.Camera"):
            f(ball, RAMP_TF, (0, 0, 5), size=(4, 4))


def test_unit_vectors_of_any_finite_length():
    np.testing.assert_allclose(v.as_unit_vector((0, 1e300, 1e300), "d"), [0, 2**-0.5, 2**-0.5])
    np.testing.assert_allclose(v.as_unit_vector((0, 0, 1e-320), "d"), [0, 0, 1])
    with pytest.raises(ValueError, match=r"^d must be a non-zero"):
        v.as_unit_vector((0, 0, 0), "d")
    assert v.vector_length([3e200, 4e200]) == pytest.approx(5e200)


# -- float32 vertices --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "geometry, words",
    [
        ({"spacing": 1e39}, "beyond what float32"),
        ({"spacing": 1e-45}, "collapse"),
        ({"origin": 1e8}, "collapse"),
    ],
)
def test_float32_vertices_that_would_overflow_or_collapse_are_refused(geometry, words):
    vol = Volume(_ball(8), **geometry)
    for extract in (marching_cubes, marching_tetrahedra, opaque_cubes):
        with pytest.raises(ValueError, match=f"^volume: .*{words}"):
            extract(vol, 0.0)


def test_float32_vertices_far_from_the_origin_keep_their_area_when_accepted():
    near = marching_cubes(Volume(_ball(8), spacing=0.25), 0.0)
    far = marching_cubes(Volume(_ball(8), spacing=0.25, origin=1e3), 0.0)
    assert far.check().area == pytest.approx(near.check().area, rel=1e-3)


def test_mesh_refuses_vertices_that_overflow_float32():
    with pytest.raises(ValueError, match=r"^vertices: coordinates up to"):
        Mesh([[0, 0, 0], [1e39, 0, 0], [0, 1, 0]], [[0, 1, 2]])


# -- work budgets ------------------------------------------------------------------------------


@pytest.fixture
def small_limit(monkeypatch):
    monkeypatch.setattr(v, "MEMORY_LIMIT", 2**20)  # 1 MiB: every big request below is refused at once


def test_dividing_cubes_refuses_an_image_size_beyond_the_budget():
    vol = datasets_gen.metaballs(size=40, seed=3)
    with pytest.raises(ValueError, match=r"^image_size: dividing cubes at 8192 x 8192 .* needs about \d"):
        dividing_cubes(vol, datasets_gen.METABALL_ISO, image_size=8192)


@pytest.mark.usefixtures("small_limit")
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: render(_ball(6), RAMP_TF, size=(1000, 1000)), "size"),
        (lambda: render_slices(_ball(6), RAMP_TF, size=(1000, 1000)), "size"),
        (lambda: splat(_ball(6), RAMP_TF, size=(1000, 1000)), "size"),
        (lambda: TransferFunction([(0, 0), (1, 1)], table_size=10**6), "table_size"),
        (lambda: datasets_gen.sphere(size=200), "size"),
        (lambda: marching_cubes(np.broadcast_to(np.float64(1), (100, 100, 100)), 0.5), "volume"),
    ],
)
def test_allocations_sized_by_an_argument_are_checked_against_the_limit(call, name):
    with pytest.raises(ValueError, match=f"^{name}: .* needs about .* GiB, more than the limit"):
        call()


def test_a_tiny_step_is_refused_by_the_per_ray_budget():
    with pytest.raises(ValueError, match=r"^step: .* samples .* per ray"):
        render(_ball(8), RAMP_TF, size=(12, 10), step=1e-7)


def test_memory_limit_defaults_to_a_fraction_of_the_machine(monkeypatch):
    monkeypatch.delenv("VOLVIS_EDU_MEMORY_LIMIT", raising=False)
    physical = __import__("os").sysconf("SC_PAGE_SIZE") * __import__("os").sysconf("SC_PHYS_PAGES")
    assert 0 < v.memory_limit() <= physical // 2
    monkeypatch.setenv("VOLVIS_EDU_MEMORY_LIMIT", "12345")
    assert v.memory_limit() == 12345


def test_memory_limit_follows_an_address_space_rlimit(monkeypatch):
    import resource

    monkeypatch.delenv("VOLVIS_EDU_MEMORY_LIMIT", raising=False)
    monkeypatch.setattr(resource, "getrlimit", lambda which: (3 * 2**30, resource.RLIM_INFINITY))
    assert v.memory_limit() <= 3 * 2**30 // 2


def test_zero_stride_inputs_are_checked_without_being_expanded():
    huge = np.broadcast_to(np.float64(np.nan), (10**4, 10**4, 10**4))  # 8 TB if expanded
    with pytest.raises(ValueError, match="non-finite"):
        v.as_field(huge, allow_nonfinite=False)


def test_a_gradient_that_overflows_float32_is_refused_not_rendered_as_nan():
    # found by tests/test_fuzz.py: 1 / 1e-100 per world unit is beyond float32's range
    data = np.ones((2, 2, 3))
    data[0, 0, 1] = 0
    tf = TransferFunction([(0, 0.2), (1, 0.8)], gradient_opacity=[(0, 0), (2, 1)])
    with pytest.raises(ValueError, match=r"^volume: its gradient overflows float32"):
        render(Volume(data, spacing=1e-100), tf, size=(4, 3))


def test_image_sizes_have_one_rule_an_int_is_a_square():
    ball = (_ball(6) < 0).astype(np.float64)
    assert render(ball, RAMP_TF, size=5).shape == (5, 5, 4)
    assert splat(ball, RAMP_TF, size=5).shape == render_slices(ball, RAMP_TF, size=5).shape == (5, 5, 4)
    assert dividing_cubes(_ball(6), 0.0, image_size=(5, 3)).image.shape == (3, 5, 3)
    for bad in ("5", 5.0, True, (5,)):
        with pytest.raises(TypeError, match=r"^size"):
            render(ball, RAMP_TF, size=bad)
        with pytest.raises(TypeError, match=r"^image_size"):
            dividing_cubes(_ball(6), 0.0, image_size=bad)
