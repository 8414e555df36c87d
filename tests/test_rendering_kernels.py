"""The ray caster's Numba helpers against plain NumPy references of the same steps."""

import numpy as np
import pytest

import datasets_gen
from volvis_edu import TransferFunction
from volvis_edu.rendering import _raycast_kernels as K
from volvis_edu.rendering.compositing import correct_opacity
from volvis_edu.rendering.raycast import prepare, visible_blocks
from volvis_edu.rendering.shading import blinn_phong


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


def test_table_position_is_the_lookup_of_the_transfer_function():
    tf = TransferFunction([(-1, 0.0), (0.3, 0.9), (2, 0.1)], [(-1, 0, 0, 1), (2, 1, 0.5, 0)], table_size=64)
    table = tf.table()
    lo, hi = tf.range
    scale = (len(table) - 1) / (hi - lo)
    values = np.linspace(-3, 4, 97)
    ours = []
    for value in values:
        index, frac = K.table_position(value, lo, scale, len(table))
        ours.append(table[index] * (1 - frac) + table[index + 1] * frac)
    assert np.allclose(ours, tf.lookup(values), atol=1e-12)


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
