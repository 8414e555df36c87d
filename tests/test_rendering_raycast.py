"""The ray caster: physics (Beer-Lambert, step independence), geometry (silhouettes), MIP, and the
Numba kernel against the NumPy peer and against the one-ray primitives."""

import math

import numpy as np
import pytest
from scipy import ndimage

import datasets_gen
from volvis_edu import Camera, Lighting, TransferFunction, Volume, render
from volvis_edu.rendering.compositing import correct_opacity, front_to_back
from volvis_edu.rendering.raycast import homogeneous_blocks, prepare, ray_samples, refine


@pytest.fixture(scope="module")
def phantom():
    return prepare(datasets_gen.head_phantom(size=32, seed=1))


@pytest.fixture(scope="module")
def phantom_tf():
    # air transparent, soft tissue faint, blood and bone stronger, with colours per tissue
    return TransferFunction(
        [(0, 0.0), (9, 0.0), (30, 0.05), (100, 0.1), (130, 0.4), (170, 0.1), (220, 0.8)],
        [(0, 0, 0, 0), (40, 0.9, 0.6, 0.5), (130, 0.9, 0.1, 0.1), (255, 1, 1, 0.9)],
    )


CAMERAS = {
    "front, orthographic": lambda v: Camera.fit(v),
    "oblique, perspective": lambda v: Camera.fit(v, azimuth=35, elevation=25, projection="perspective"),
}


@pytest.mark.parametrize("camera", list(CAMERAS))
@pytest.mark.parametrize("mode", ["composite", "shaded", "mip"])
def test_numba_and_numpy_renderers_agree(phantom, phantom_tf, camera, mode):
    cam = CAMERAS[camera](phantom)
    kw = dict(mode=mode, size=(31, 24), step=0.7)
    fast, fast_counts = render(phantom, phantom_tf, cam, return_counts=True, **kw)
    slow, slow_counts = render(phantom, phantom_tf, cam, engine="numpy", return_counts=True, **kw)
    # Composite blends the float32 samples in float32 (both engines); their sample positions
    # differ by rounding (1e-13), which can move a float32 weight by one unit in the last place.
    tol = 1e-9 if mode == "mip" else 1e-6
    assert np.allclose(fast, slow, rtol=tol, atol=tol)
    assert fast[..., 3].max() > 0.3  # something was drawn
    assert (fast_counts <= slow_counts).all()  # the kernel skips empty space, the peer does not


def test_engines_agree_with_every_option(phantom):
    tf = TransferFunction([(0, 0.0), (60, 0.3), (255, 0.9)], [(0, 0, 0, 1), (255, 1, 1, 0)],
                          gradient_opacity=[(0, 0.0), (400, 1.0)])  # fmt: skip
    lighting = Lighting(direction=(1, -2, 0.5), ambient=0.1, diffuse=0.5, specular=0.6, shininess=7.5)
    kw = dict(mode="shaded", size=(13, 17), step=0.4, lighting=lighting, supersample=2, early_stop=0.9,
              unit_distance=0.05, premultiplied=False)  # fmt: skip
    fast = render(phantom, tf, Camera.fit(phantom, azimuth=-70, projection="perspective"), **kw)
    slow = render(
        phantom, tf, Camera.fit(phantom, azimuth=-70, projection="perspective"), engine="numpy", **kw
    )
    assert fast.shape == (17, 13, 4)
    assert np.allclose(fast, slow, rtol=1e-6, atol=1e-6)  # float32 blending, as above


@pytest.mark.parametrize("mode", ["composite", "shaded", "mip"])
def test_empty_space_skipping_gives_the_same_image(phantom, mode):
    # opacity only for blood (110..169): most blocks are empty
    tf = TransferFunction([(0, 0.0), (105, 0.0), (130, 0.6), (170, 0.0), (255, 0.0)], (1, 0.2, 0.1))
    cam = CAMERAS["oblique, perspective"](phantom)
    full, n_full = render(phantom, tf, cam, mode=mode, size=(40, 40), skip_empty=False, return_counts=True)
    for block in (2, 4, 8):
        skipped, n_skip = render(phantom, tf, cam, mode=mode, size=(40, 40), block=block, return_counts=True)
        assert np.array_equal(skipped, full)
        assert n_skip.sum() < (0.8 if block == 2 else 1.0) * n_full.sum()
    assert full[..., 3].max() > 0.2


def test_a_transparent_volume_and_missed_rays_give_nothing(phantom):
    tf = TransferFunction([(0, 0.0), (255, 0.0)])
    image, counts = render(phantom, tf, size=(16, 16), return_counts=True)
    assert not image.any() and not counts.any()  # every block is skipped
    away = Camera((0, 10, 0), (0, 20, 0))  # looking away from the volume
    assert not render(phantom, TransferFunction.ct_example(), away, size=(8, 8)).any()


def test_early_termination_saves_samples_and_stops_at_the_threshold(phantom):
    tf = TransferFunction([(0, 0.0), (9, 0.0), (20, 0.5), (255, 0.9)])
    full, n_full = render(phantom, tf, size=(24, 24), early_stop=1.0, return_counts=True)
    early, n_early = render(phantom, tf, size=(24, 24), early_stop=0.9, return_counts=True)
    assert n_early.sum() < 0.6 * n_full.sum()
    stopped = early[..., 3] < full[..., 3] - 1e-12
    assert stopped.any() and (early[stopped, 3] >= 0.9).all()
    assert np.abs(early - full).max() <= 0.1 + 1e-9  # at most the remaining transparency


@pytest.mark.parametrize("jitter, max_step", [(False, None), (True, None), (False, 3.0)])
@pytest.mark.parametrize("step", [0.5, 0.37, 1.3])
def test_a_constant_slab_transmits_by_beer_lambert(step, jitter, max_step):
    # max_step: the homogeneous box is crossed in slabs up to 3 voxels thick, each corrected
    # density constant in a box 2 x 3 x 1.5 world units; alpha 0.3 per 0.25 world units
    vol = Volume(np.full((9, 13, 7), 5.0), origin=(0, 0, 0), spacing=(0.25, 0.25, 0.25))
    tf = TransferFunction([(0, 0.3)], (1.0, 0.5, 0.25))
    sigma = -math.log(1 - 0.3) / 0.25  # extinction coefficient
    along_y = Camera((1.0, -5.0, 0.75), (1.0, 0.0, 0.75), parallel_scale=0.5)
    kw = dict(step=step, unit_distance=0.25, jitter=jitter, max_step=max_step)
    image, counts = render(vol, tf, along_y, size=(8, 8), return_counts=True, **kw)
    if max_step:
        # 12 voxels: 3 blocks of 4, each crossed by a slab of 3 voxels and one of 1 (slabs end at a block's side)
        assert counts.max() <= 6
    expected = 1 - math.exp(-sigma * 3.0)  # path length: the box's y extent
    assert np.allclose(image[..., 3], expected, rtol=1e-9)
    assert np.allclose(image[..., :3], expected * np.array([1.0, 0.5, 0.25]), rtol=1e-9)
    # perspective rays cross the slab obliquely: path length = thickness / |d_y|
    eye = Camera((1.0, -6.0, 0.75), (1.0, 0.0, 0.75), projection="perspective", view_angle=8)
    image = render(vol, tf, eye, size=(9, 7), **kw)
    _, directions = eye.rays((9, 7))
    path = 3.0 / np.abs(directions[..., 1])
    assert np.allclose(image[..., 3], 1 - np.exp(-sigma * path), rtol=1e-9)


def _shell_scene():
    """A thin semi-transparent spherical shell seen head-on, and a reference at a tiny step."""
    n = 48
    x, y, z = np.meshgrid(*[np.linspace(-1, 1, n)] * 3, indexing="ij")
    radius = Volume(np.sqrt(x**2 + y**2 + z**2).astype(np.float32), origin=-1, spacing=2 / (n - 1))
    tf = TransferFunction([(0, 0.0), (0.75, 0.0), (0.8, 0.3), (0.85, 0.0), (2, 0.0)], (1, 1, 1))
    cam = Camera((0, -3, 0), (0, 0, 0), projection="perspective", view_angle=40)
    return prepare(radius), tf, cam, render(radius, tf, cam, size=64, step=0.05)


def _ring_energy(image, reference):
    """Energy of the error's mean over rings about the image centre: concentric rings keep it,
    noise (which averages out along a ring) does not."""
    error = image[..., 3] - reference[..., 3]
    rows, cols = np.indices(error.shape)
    ring = np.hypot(rows - (error.shape[0] - 1) / 2, cols - (error.shape[1] - 1) / 2).astype(int).ravel()
    pixels = np.bincount(ring)
    mean = np.bincount(ring, error.ravel()) / np.maximum(pixels, 1)
    return float((pixels * mean**2).sum()), float((error**2).sum())


def test_jitter_turns_wood_grain_rings_into_noise():
    rv, tf, cam, reference = _shell_scene()
    plain = render(rv, tf, cam, size=64, step=1.5)
    jittered = render(rv, tf, cam, size=64, step=1.5, jitter=True)
    rings, total = _ring_energy(plain, reference)
    assert rings > 0.6 * total > 0.1  # without jitter the error is mostly concentric rings
    jitter_rings, jitter_total = _ring_energy(jittered, reference)
    assert jitter_rings < 0.1 * rings  # measured 0.012 against 0.42
    assert jitter_total < 1.5 * total  # the error became noise, not larger
    assert render(rv, tf, cam, size=64, step=1.5, jitter=False).tolist() == plain.tolist()


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_shading_a_thin_curved_shell_shows_no_voxel_rings(engine):
    # A skull-like shell (a Gaussian profile 1.5 voxels wide): a cell on its surface has corners
    # past the shell's middle, whose gradients point the other way. Lighting the corners and
    # blending the lighting made the shade follow the voxel layers: rings around every point
    # where the surface is parallel to a grid plane (issue #16). The image of a smooth sphere
    # should be smooth: little left after a high-pass.
    n = 48
    x = np.arange(n) - (n - 1) / 2
    r = np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2)
    data = (1000.0 * np.exp(-(((r - 18.0) / 1.5) ** 2))).astype(np.float32)
    tf = TransferFunction([(0, 0.0), (300, 0.0), (600, 0.6), (1000, 0.9)])
    cam = Camera.fit(Volume(data), azimuth=20, elevation=15)
    image = render(
        data, tf, cam, mode="shaded", size=96, step=0.2, lighting=Lighting(specular=0.0), engine=engine
    )
    grey = image[..., :3].mean(axis=-1)
    inside = ndimage.binary_erosion(image[..., 3] > 0.5, iterations=5)  # off the silhouette
    assert inside.sum() > 900
    ring = grey - ndimage.gaussian_filter(grey, 1.5)
    # measured 0.029 with corner lighting, 0.010 with the per-sample normal (step 0.2)
    assert np.sqrt(np.mean(ring[inside] ** 2)) < 0.015
    assert grey[inside].min() > 0.25  # lit (ambient 0.25 at the least), not a black disc


@pytest.mark.parametrize("mode", ["composite", "mip"])
def test_jitter_is_seeded_and_both_engines_and_skipping_agree(phantom, phantom_tf, mode):
    cam = CAMERAS["oblique, perspective"](phantom)
    kw = dict(mode=mode, size=(21, 17), step=1.3, jitter=True, seed=7)
    first = render(phantom, phantom_tf, cam, **kw)
    assert np.array_equal(first, render(phantom, phantom_tf, cam, **kw))
    assert not np.allclose(first, render(phantom, phantom_tf, cam, **(kw | {"seed": 8})), atol=1e-3)
    assert not np.allclose(first, render(phantom, phantom_tf, cam, **(kw | {"jitter": False})), atol=1e-3)
    assert np.allclose(first, render(phantom, phantom_tf, cam, engine="numpy", **kw), rtol=1e-6, atol=1e-6)
    # skipping must find the jittered samples where the plain loop takes them
    assert np.array_equal(first, render(phantom, phantom_tf, cam, skip_empty=False, **kw))


def test_refinement_casts_rays_only_along_an_edge_and_is_exact_elsewhere():
    # A cast that needs no renderer: a vertical edge at col 21.5 over a linear ramp in rows.
    calls = []

    def cast(pixels, offsets):
        calls.append(len(pixels))
        rgba = np.zeros((len(pixels), 4))
        rgba[:, 3] = (pixels[:, 0] > 21) * 0.5 + pixels[:, 1] / 100
        return rgba, np.full(len(pixels), 7)

    rgba, samples, cast_mask = refine(cast, (50, 37), 8, tolerance=0.1)
    cols, rows = np.meshgrid(np.arange(50), np.arange(37))
    assert np.allclose(rgba[..., 3], (cols > 21) * 0.5 + rows / 100)  # bilinear is exact on the ramp
    assert cast_mask[:, 21:23].all()  # both sides of the edge are cast ...
    assert not cast_mask[:, :15].any() or cast_mask[:, :15].sum() == cast_mask[:, :15][::8, ::8].sum()
    assert cast_mask.sum() < 0.3 * 50 * 37  # ... and little else
    assert sum(calls) >= cast_mask.sum() and (samples[cast_mask] == 7).all() and not samples[~cast_mask].any()


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_adaptive_refinement_matches_supersampling_with_fewer_rays(phantom, phantom_tf, engine):
    cam = CAMERAS["oblique, perspective"](phantom)
    kw = dict(size=(40, 30), supersample=4, engine=engine)
    brute, brute_rays = render(phantom, phantom_tf, cam, return_counts="rays", **kw)
    assert (brute_rays == 16).all()
    adaptive, rays = render(phantom, phantom_tf, cam, adaptive=0.01, return_counts="rays", **kw)
    # stated tolerance: within 0.02 of 4 x 4 supersampling (measured 0.003) with under half the rays
    assert np.abs(adaptive - brute).max() < 0.02
    assert rays.sum() < 0.5 * brute_rays.sum()
    coarse, coarse_rays = render(phantom, phantom_tf, cam, adaptive=0.2, return_counts="rays", **kw)
    assert coarse_rays.sum() < rays.sum() and np.abs(coarse - brute).max() > np.abs(adaptive - brute).max()
    plain = render(phantom, phantom_tf, cam, size=(40, 30), engine=engine)
    assert np.abs(plain - brute).max() > 5 * np.abs(adaptive - brute).max()  # supersampling mattered
    if engine == "numpy":
        numba_image = render(phantom, phantom_tf, cam, adaptive=0.01, **(kw | {"engine": "numba"}))
        assert np.allclose(adaptive, numba_image, rtol=1e-6, atol=1e-6)


def test_adaptive_mip_refines_too(phantom, phantom_tf):
    cam = CAMERAS["front, orthographic"](phantom)
    brute = render(phantom, phantom_tf, cam, mode="mip", size=(24, 20), supersample=2)
    adaptive, rays = render(phantom, phantom_tf, cam, mode="mip", size=(24, 20), supersample=2, adaptive=0.01,
                            return_counts="rays")  # fmt: skip
    assert np.abs(adaptive - brute).max() < 0.02 and rays.sum() < 4 * 24 * 20


def test_adaptive_step_size_keeps_the_accuracy_for_fewer_samples(phantom, phantom_tf):
    cam = CAMERAS["oblique, perspective"](phantom)
    kw = dict(size=(30, 26), skip_empty=False, early_stop=1.0)
    reference = render(phantom, phantom_tf, cam, step=0.05, **kw)
    plain, plain_samples = render(phantom, phantom_tf, cam, return_counts=True, **kw)
    long, long_samples = render(phantom, phantom_tf, cam, max_step=4, return_counts=True, **kw)
    error, long_error = np.abs(plain - reference).max(), np.abs(long - reference).max()
    assert long_error < error + 0.01  # measured the same to 1e-4
    assert long_samples.sum() < 0.7 * plain_samples.sum()  # measured 0.63 on this 32^3 head
    slow = render(phantom, phantom_tf, cam, max_step=4, engine="numpy", **kw)
    assert np.allclose(long, slow, rtol=1e-6, atol=1e-6)
    # uniform fog is one homogeneous region: thick slabs, each corrected, give what thin ones do
    flat = TransferFunction([(0, 0.02), (255, 0.02)], (1, 1, 1))
    fog = render(phantom, flat, cam, step=0.05, **kw)
    assert np.abs(render(phantom, flat, cam, max_step=4, **kw) - fog).max() < 1e-6


def test_homogeneous_blocks_follow_the_classification():
    tf = TransferFunction([(0, 0.0), (10, 0.0), (20, 0.5), (30, 0.5)], (1, 1, 1))
    table = np.column_stack([np.ones((len(tf.table()), 3)), tf.table()[:, 3]])
    low, high = np.array([0.0, 12.0, 22.0, 5.0]), np.array([8.0, 18.0, 29.0, 25.0])
    assert homogeneous_blocks(low, high, tf, table, 0.01).tolist() == [True, False, True, False]
    assert homogeneous_blocks(low, high, tf, table, 1.0).all()


def test_opacity_correction_makes_the_image_independent_of_the_step():
    vol = datasets_gen.marschner_lobb(size=33)
    tf = TransferFunction([(0, 0.0), (0.4, 0.0), (0.6, 0.15), (1, 0.3)], [(0, 0, 0, 1), (1, 1, 0.6, 0)])
    cam = Camera.fit(vol, azimuth=20, elevation=30)
    voxel = float(vol.spacing.min())
    kw = dict(size=(40, 40), early_stop=1.0)
    corrected = [render(vol, tf, cam, step=s, **kw) for s in (0.5, 0.25)]
    # "uncorrected": the table's opacity is used per sample whatever the step
    uncorrected = [render(vol, tf, cam, step=s, unit_distance=s * voxel, **kw) for s in (0.5, 0.25)]
    assert np.abs(corrected[0] - corrected[1]).max() < 0.03
    assert np.abs(uncorrected[0] - uncorrected[1]).max() > 0.15
    assert corrected[0][..., 3].max() > 0.5


@pytest.mark.parametrize("camera", list(CAMERAS))
def test_mip_is_the_largest_sample_on_the_ray(phantom, camera):
    cam = CAMERAS[camera](phantom)
    identity = TransferFunction([(0, 0.0), (255, 1.0)])  # alpha = value / 255, exactly, in the table
    image = render(phantom, identity, cam, mode="mip", size=(12, 10), step=0.6)
    origins, directions = cam.rays((12, 10))
    checked = 0
    for row in range(10):
        for col in range(12):
            _, _, values, _ = ray_samples(phantom, origins[row, col], directions[row, col], step=0.6)
            if len(values) == 0:
                assert image[row, col, 3] == 0
                continue
            assert image[row, col, 3] * 255 == pytest.approx(values.max(), abs=1e-6)
            checked += 1
    assert checked > 25


def test_one_pixel_is_the_front_to_back_composite_of_its_samples(phantom, phantom_tf):
    cam = CAMERAS["oblique, perspective"](phantom)
    step, voxel = 0.8, phantom.voxel
    image = render(phantom, phantom_tf, cam, size=(9, 9), step=step, early_stop=1.0)
    origins, directions = cam.rays((9, 9))
    table = phantom_tf.table()
    table[:, 3] = correct_opacity(table[:, 3], step * voxel, voxel)  # the renderer corrects the table
    for row, col in [(4, 4), (3, 5), (5, 3)]:
        _, _, values, widths = ray_samples(phantom, origins[row, col], directions[row, col], step=step)
        rgba = phantom_tf.lookup(values, table)
        # the last slab is thinner than a step
        alphas = 1 - (1 - rgba[:, 3]) ** (widths / (step * voxel))
        expected, _ = front_to_back(rgba[:, :3], alphas)
        assert np.allclose(image[row, col], expected, rtol=1e-6, atol=1e-6)  # float32 blending
        assert expected[3] > 0.05


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_an_opaque_sphere_has_the_right_silhouette(projection):
    radius = 0.6
    vol = datasets_gen.sphere(size=48, radius=radius)  # signed distance, negative inside
    tf = TransferFunction([(-1, 1.0), (0, 1.0), (0.01, 0.0)])
    cam = Camera(
        (0.1, -4.0, -0.05), (0.1, 0.0, -0.05), projection=projection, view_angle=30, parallel_scale=1.0
    )
    image = render(vol, tf, cam, size=(121, 121), step=0.25)
    opaque = image[..., 3] > 0.5
    # in pixels: the visible disc's radius from its area, and its centre
    if projection == "orthographic":
        pixel = 2 * cam.parallel_scale / 121
        expected = radius / pixel
    else:
        distance = np.linalg.norm(cam.position - [0, 0, 0])
        angular = math.asin(radius / distance)  # half the angle the sphere fills
        expected = math.tan(angular) / math.tan(math.radians(15)) * 121 / 2
    measured = math.sqrt(opaque.sum() / math.pi)
    assert measured == pytest.approx(expected, abs=1.0)
    rows, cols = np.nonzero(opaque)
    # the sphere sits at the origin: 0.1 left of the view's centre and 0.05 above it
    assert cols.mean() < 60 and rows.mean() < 60


def test_image_orientation_and_premultiplied_colour():
    at_x = np.zeros((16, 16, 16), np.float32)
    at_x[12:, 6:10, 6:10] = 1.0  # a block at large x
    at_z = np.zeros((16, 16, 16), np.float32)
    at_z[6:10, 6:10, 12:] = 1.0  # a block at large z
    tf = TransferFunction([(0, 0.0), (0.5, 0.8), (1, 0.8)], (0.2, 0.4, 1.0))
    # the default view is from +y: +z is up, and +x is to the LEFT (the camera's right is -x)
    rows, cols = np.nonzero(render(at_x, tf, size=(32, 32))[..., 3] > 0.3)
    assert 12 < rows.mean() < 20 and cols.mean() < 12
    image = render(at_z, tf, size=(32, 32))
    rows, cols = np.nonzero(image[..., 3] > 0.3)
    assert rows.mean() < 12 and 12 < cols.mean() < 20
    straight = render(at_z, tf, size=(32, 32), premultiplied=False)
    alpha = image[..., 3:]
    shown = alpha[..., 0] > 0
    assert np.allclose(straight[shown, :3] * alpha[shown], image[shown, :3])
    assert np.allclose(straight[shown, :3], [0.2, 0.4, 1.0])  # the colour itself, coverage divided out


def test_ray_samples_cover_the_path(phantom):
    t, points, values, widths = ray_samples(phantom, (0.1, -3, 0.2), (0, 1, 0.1), step=0.5)
    lower, upper = phantom.bounds[:, 0], phantom.bounds[:, 1]
    assert (points >= lower).all() and (points <= upper).all()
    assert np.all(np.diff(t) > 0) and len(values) == len(t) == len(widths)
    # the widths add up to the chord through the box (y from -1 to 1, direction (0, 1, 0.1) normalised)
    assert widths.sum() == pytest.approx(2 * math.sqrt(1.01))
    assert [len(a) for a in ray_samples(phantom, (5, 5, 5), (1, 0, 0))] == [0, 0, 0, 0]


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"tf": "bone"}, TypeError, "tf must be a TransferFunction"),
        ({"camera": (0, 0, 5)}, TypeError, "camera must be a volvis_edu.Camera"),
        ({"mode": "xray"}, ValueError, "mode"),
        ({"step": 0}, ValueError, "step"),
        ({"step": "fine"}, TypeError, "step"),
        ({"size": (0, 10)}, ValueError, "size[0]"),
        ({"size": (64,)}, TypeError, "size"),
        ({"early_stop": 0}, ValueError, "early_stop"),
        ({"block": 6}, ValueError, "block"),
        ({"supersample": 0}, ValueError, "supersample"),
        ({"engine": "gpu"}, ValueError, "engine"),
        ({"lighting": {"ambient": 0.1}, "mode": "shaded"}, TypeError, "lighting must be a volvis_edu"),
        ({"lighting": Lighting(), "mode": "mip"}, ValueError, "lighting applies to mode 'shaded' only"),
        ({"unit_distance": -1}, ValueError, "unit_distance"),
        ({"skip_empty": "yes"}, TypeError, "skip_empty"),
        ({"jitter": 1}, TypeError, "jitter"),
        ({"adaptive": -0.1}, ValueError, "adaptive"),
        ({"max_step": 0.2}, ValueError, "max_step"),
        ({"max_step": 2, "mode": "mip"}, ValueError, "max_step"),
        ({"step_tolerance": -1}, ValueError, "step_tolerance"),
        ({"return_counts": "pixels"}, ValueError, "return_counts"),
        ({"seed": -1}, ValueError, "seed"),
        ({"volume": np.zeros((4, 4))}, ValueError, "volume"),
        ({"volume": np.full((4, 4, 4), np.nan)}, ValueError, "volume"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, words):
    args = {"volume": np.zeros((4, 4, 4)), "tf": TransferFunction([(0, 0.5)]), "size": (4, 4)} | kwargs
    volume, tf = args.pop("volume"), args.pop("tf")
    with pytest.raises(error) as info:
        render(volume, tf, **args)
    assert words in str(info.value)


def test_lighting_is_one_checked_value_that_shaded_rendering_uses(phantom, phantom_tf):
    from dataclasses import FrozenInstanceError

    side = Lighting(direction=(0, 0, 5.0))
    assert side.direction == (0.0, 0.0, 1.0) and side.shininess == 16.0
    with pytest.raises(FrozenInstanceError):
        side.ambient = 0.5  # type: ignore[misc]
    for name in ("ambient", "diffuse", "specular"):
        with pytest.raises(ValueError, match=rf"^{name} must be <= 1, got 2"):
            Lighting(**{name: 2})
    with pytest.raises(ValueError, match=r"^shininess must be >= 0, got -1"):
        Lighting(shininess=-1)
    with pytest.raises(ValueError, match=r"^direction must be a non-zero"):
        Lighting(direction=(0, 0, 0))
    # all ambient, nothing else: every sample keeps its classified colour, the unshaded image
    cam = CAMERAS["oblique, perspective"](phantom)
    kw = dict(size=(20, 16), step=0.7)
    flat = render(
        phantom,
        phantom_tf,
        cam,
        mode="shaded",
        lighting=Lighting(ambient=1.0, diffuse=0.0, specular=0.0),
        **kw,
    )
    assert flat.shape == (16, 20, 4) and np.allclose(flat, render(phantom, phantom_tf, cam, **kw), atol=1e-12)
    # the light's direction matters: a light from behind darkens what the headlight shows
    head_on = render(phantom, phantom_tf, cam, mode="shaded", **kw)
    behind = render(
        phantom, phantom_tf, cam, mode="shaded", lighting=Lighting(direction=tuple(cam.basis()[0])), **kw
    )
    assert behind[..., :3].sum() < 0.8 * head_on[..., :3].sum()
    assert np.array_equal(behind[..., 3], head_on[..., 3])  # lighting changes colour, not opacity
