"""The ray caster's Numba helpers against plain NumPy references of the same steps."""

import numpy as np
import pytest

import datasets_gen
from volvis_edu import Lighting, TransferFunction
from volvis_edu.rendering import _raycast_kernels as K
from volvis_edu.rendering.compositing import correct_opacity
from volvis_edu.rendering.raycast import prepare, shading_parameters, visible_blocks
from volvis_edu.rendering.shading import blinn_phong
from volvis_edu.rendering.transfer import interpolate_table


def test_block_ranges_match_numpy_over_each_blocks_samples():
    data = datasets_gen.smooth_noise(size=(19, 8, 12), seed=1, sigma=1.5).data
    low = np.empty((5, 2, 3), np.float32)
    high = np.empty((5, 2, 3), np.float32)
    K.block_minmax_kernel(data, 4, low, high)
    for bi in range(5):
        for bj in range(2):
            for bk in range(3):
                # block b spans cells 4b .. 4b+3, i.e. samples 4b .. 4b+4 (clipped to the grid)
                piece = data[4 * bi : 4 * bi + 5, 4 * bj : 4 * bj + 5, 4 * bk : 4 * bk + 5]
                assert low[bi, bj, bk] == piece.min() and high[bi, bj, bk] == piece.max()
    assert prepare(data).block_ranges(4)[0].shape == (5, 2, 3)  # ceil(cells / 4) per axis


def test_a_block_is_visible_exactly_when_its_range_meets_nonzero_opacity():
    tf = TransferFunction([(0, 0.0), (40, 0.0), (50, 1.0), (60, 0.0), (100, 0.0)], table_size=101)
    table = correct_opacity(tf.table()[:, 3], 0.5)
    low = np.array([[[0.0, 41.0, 61.0, 0.0, 55.0]]])
    high = np.array([[[30.0, 45.0, 90.0, 100.0, 56.0]]])
    visible = visible_blocks(low, high, tf, table)
    # [0, 30] and [61, 90] only meet zero opacity (even widened by one table entry)
    assert visible.tolist() == [[[False, True, False, True, True]]]


def test_table_position_finds_the_entry_and_fraction_and_clamps_at_the_ends():
    # entries at lo + e / scale = 10, 10.5, 11, 11.5, 12
    lo, scale, n = 10.0, 2.0, 5
    cases = {10.0: (0, 0.0), 10.75: (1, 0.5), 11.6: (3, 0.2), 12.0: (3, 1.0), 3.0: (0, 0.0), 99.0: (3, 1.0)}
    for value, (index, frac) in cases.items():
        got = K.table_position(value, lo, scale, n)
        assert got[0] == index and got[1] == pytest.approx(frac, abs=1e-12), value
    assert K.table_position(np.inf, lo, scale, n) == (3, 1.0)
    assert K.table_position(-np.inf, lo, scale, n) == (0, 0.0)


def test_the_table_lookup_blends_two_entries_and_keeps_nan_and_shape():
    table = np.array([[0.0, 1.0], [10.0, 3.0], [30.0, 2.0]])
    values = np.array([[0.5, 1.25], [-7.0, np.nan]])
    out = interpolate_table(table, values, lo=0.0, scale=1.0)
    assert out.shape == (2, 2, 2)
    assert out[0, 0].tolist() == [5.0, 2.0] and out[0, 1].tolist() == [15.0, 2.75]
    assert out[1, 0].tolist() == [0.0, 1.0] and np.isnan(out[1, 1]).all()
    assert interpolate_table(table[:, 0], [2.0], 0.0, 1.0).tolist() == [30.0]
    with pytest.raises(ValueError, match=r"^table must have shape .* got \(1, 2\)"):
        interpolate_table(table[:1], [0.5], 0.0, 1.0)
    # the renderers' kernels and TransferFunction.lookup read the same table the same way
    tf = TransferFunction([(-1, 0.0), (0.3, 0.9), (2, 0.1)], [(-1, 0, 0, 1), (2, 1, 0.5, 0)], table_size=64)
    assert np.array_equal(tf.lookup([0.3, 5.0]), interpolate_table(tf.table(), [0.3, 5.0], -1.0, 63 / 3))


def test_kernel_shading_matches_the_numpy_blinn_phong():
    rng = np.random.default_rng(2)
    colors = rng.uniform(0, 1, (200, 3))
    grads = rng.normal(size=(200, 3))
    grads[:5] = 0  # no normal
    light = rng.normal(size=(200, 3))
    light /= np.linalg.norm(light, axis=1, keepdims=True)
    view = rng.normal(size=(200, 3))
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    view[5:10] = -light[5:10]  # light exactly behind: no half vector
    coef = dict(ambient=0.2, diffuse=0.6, specular=0.5, shininess=12.0)
    expected = blinn_phong(colors, grads, light, view, **coef)
    ours = [
        K.shade_blinn_phong(
            *c, *g, *lv, *vv, coef["ambient"], coef["diffuse"], coef["specular"], coef["shininess"]
        )
        for c, g, lv, vv in zip(colors, grads, light, view, strict=True)
    ]
    assert np.allclose(ours, expected, rtol=1e-12, atol=1e-12)


def test_blinn_phong_by_hand_and_the_normal_points_against_the_gradient():
    # light and eye along -z; the field grows along +z, so the surface faces them: fully lit
    lit = blinn_phong([0.5, 0.5, 0.5], [0, 0, 3.0], [0, 0, -1], [0, 0, -1], ambient=0.1, diffuse=0.7,
                      specular=0.2, shininess=5)  # fmt: skip
    assert lit.tolist() == pytest.approx([0.5 * 0.8 + 0.2] * 3)
    # the same sample seen from the other side: the surface turns its back, ambient only
    back = blinn_phong([0.5, 0.5, 0.5], [0, 0, 3.0], [0, 0, 1], [0, 0, 1], ambient=0.1, diffuse=0.7,
                       specular=0.2, shininess=5)  # fmt: skip
    assert back.tolist() == pytest.approx([0.05] * 3)
    # light at 60 degrees: Lambert's cosine 0.5; the half vector at 30 degrees: cos^4 = 0.5625
    tilted = blinn_phong([1.0, 0, 0], [0, 0, 1.0], [np.sin(np.pi / 3), 0, -0.5], [0, 0, -1], ambient=0,
                         diffuse=1, specular=1, shininess=4)  # fmt: skip
    assert tilted.tolist() == pytest.approx([0.5 + 0.5625, 0.5625, 0.5625])
    with pytest.raises(ValueError, match="shininess"):
        blinn_phong([1, 1, 1], [1, 0, 0], [1, 0, 0], [1, 0, 0], shininess=-1)
    with pytest.raises(ValueError, match="light"):
        blinn_phong([1, 1, 1], [1, 0, 0], [0, 0, 0], [1, 0, 0])


def test_slab_layout_covers_the_path_exactly():
    for t_near, t_far, step in [(0.0, 1.0, 0.25), (0.3, 1.0, 0.25), (2.0, 2.0, 0.1), (0.0, 0.05, 0.1)]:
        n_full, rest, n = K.slabs(t_near, t_far, step)
        assert n_full * step + rest == pytest.approx(t_far - t_near)
        assert 0 <= rest < step and n == n_full + (rest > 0)
        t = [K.sample_t(s, t_near, step, n_full, rest) for s in range(n)]
        assert all(t_near < x < t_far for x in t) and t == sorted(t)
        # a jittered ray samples the same slabs, each as far into it as its offset says
        for offset in (0.0, 0.3, 0.999):
            t = np.array([K.sample_t(s, t_near, step, n_full, rest, offset) for s in range(n)])
            starts = t_near + np.arange(n) * step
            widths = np.where(np.arange(n) < n_full, step, rest)
            assert np.allclose(t, starts + offset * widths)
            for s in range(n_full):
                assert K.first_sample_after(t[s], t_near, step, offset) == s


def _chessboard_distance(visible):
    """Brute force: for every block, the smallest max(|di|, |dj|, |dk|) to a visible block."""
    where = np.argwhere(visible)
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in visible.shape], indexing="ij"), axis=-1)
    if len(where) == 0:
        return np.full(visible.shape, 255)
    d = np.abs(grid[..., None, :] - where[None, None, None]).max(axis=-1).min(axis=-1)
    return np.minimum(d, 255)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_leap_distance_is_the_chessboard_distance_to_a_visible_block(seed):
    rng = np.random.default_rng(seed)
    visible = rng.random((9, 6, 11)) < (0.02 if seed < 2 else 0.3)
    visible[0, 0, 0] = seed == 1  # seed 1: at least a corner; others may have none nearby
    leap = np.empty(visible.shape, dtype=np.uint8)
    K.leap_distance_kernel(visible, leap)
    assert np.array_equal(leap, _chessboard_distance(visible))
    none = np.zeros((3, 4, 5), dtype=bool)
    K.leap_distance_kernel(none, leap[:3, :4, :5])
    assert (leap[:3, :4, :5] == 255).all()  # nothing visible: leap as far as the table allows


def test_float32_trilinear_matches_the_float64_reference():
    data = datasets_gen.smooth_noise(size=(7, 6, 5), seed=4, sigma=1.0).data.astype(np.float32) * 300
    rng = np.random.default_rng(5)
    for _ in range(200):
        i, j, k = rng.integers(0, 4, 3)
        u, v, w = rng.random(3)
        corners = data[i : i + 2, j : j + 2, k : k + 2].astype(np.float64)
        along_x = corners[0] * (1 - u) + corners[1] * u
        along_y = along_x[0] * (1 - v) + along_x[1] * v
        expected = along_y[0] * (1 - w) + along_y[1] * w
        assert K.trilinear32(data, i, j, k, u, v, w) == pytest.approx(expected, rel=1e-6, abs=1e-4)


def test_gradient_and_shading_blends_are_trilinear():
    rng = np.random.default_rng(6)
    grad = rng.normal(size=(3, 3, 3, 3)).astype(np.float32)
    light, view = np.array([0.6, 0.0, 0.8]), np.array([0.0, 0.6, 0.8])
    shading = shading_parameters(
        light, view, Lighting(ambient=0.2, diffuse=0.6, specular=0.5, shininess=12.0)
    )
    for _ in range(50):
        i, j, k = rng.integers(0, 2, 3)
        u, v, w = rng.random(3)
        weights = np.array([[[(1 - u if a == 0 else u) * (1 - v if b == 0 else v) * (1 - w if c == 0 else w)
                              for c in (0, 1)] for b in (0, 1)] for a in (0, 1)])  # fmt: skip
        g = (weights[..., None] * grad[i : i + 2, j : j + 2, k : k + 2]).sum(axis=(0, 1, 2))
        assert np.allclose(K.gradient_at(grad, i, j, k, u, v, w), g, rtol=1e-5, atol=1e-5)
        # one normal per sample, from the blended gradient: colour (1, 0, 0) gives lit + highlight, highlight
        red = blinn_phong(
            [1.0, 0.0, 0.0], g, light, view, ambient=0.2, diffuse=0.6, specular=0.5, shininess=12.0
        )
        shade = (red[0] - red[1], red[1])
        assert np.allclose(K.shading_at(grad, shading, i, j, k, u, v, w), shade, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("n", [1, 2, 3, 16, 1024, 1089])
def test_the_tile_order_visits_every_tile_once_and_spreads_them(n):
    stride = K.tile_stride(n)
    order = (np.arange(n) * stride) % n
    assert sorted(order.tolist()) == list(range(n))
    if n >= 16:  # each half of the tasks (one thread's share under static scheduling) spans the image
        assert order[: n // 2].min() < n // 8 and order[: n // 2].max() > n - n // 8


def test_rays_of_listed_pixels_are_those_of_the_image_and_continue_past_its_edge():
    from volvis_edu import Camera

    cam = Camera((0.3, -4, 1), (0, 0, 0), (0, 0.2, 1), projection="perspective", view_angle=50)
    origins, directions = cam.rays((7, 5))
    pixels = np.array(
        [[0, 0], [6, 4], [3, 2], [7, 5], [9, 1]], dtype=np.int64
    )  # the last two: beyond the edge
    got_o, got_d = np.empty((5, 3)), np.empty((5, 3))
    K.pixel_rays_kernel(cam.view_parameters((7, 5)), pixels, got_o, got_d)
    assert np.allclose(got_d[:3], directions[pixels[:3, 1], pixels[:3, 0]], atol=1e-12)
    assert np.allclose(got_o, cam.position)
    # one pixel further right: on the image plane (d / (d . forward)), the step between columns again
    forward = cam.basis()[0]
    on_plane = directions[2] / (directions[2] @ forward)[:, None]
    beyond = np.empty((1, 3)), np.empty((1, 3))
    K.pixel_rays_kernel(cam.view_parameters((7, 5)), np.array([[7, 2]]), *beyond)
    assert np.allclose(beyond[1][0] / (beyond[1][0] @ forward), 2 * on_plane[6] - on_plane[5])
