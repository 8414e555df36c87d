"""The anatomical CT head (datasets_gen.head) and the CT transfer-function presets.

The anatomy is checked from the label volume alone (where are the eyes, the brain, the skull),
so the tests do not restate the painting's constants: they ask whether what a radiologist
would look for is there.
"""

from __future__ import annotations

import argparse

import numpy as np
import pytest
from scipy import ndimage

import datasets_gen as dg
from datasets_gen import cli
from volvis_edu.rendering import TransferFunction

L = dg.HEAD_LABELS
BONE = (L["cortical_bone"], L["cancellous_bone"], L["teeth"])
N = 96  # 2.5 mm voxels: every structure of the phantom is at least a voxel thick


@pytest.fixture(scope="module")
def labels():
    return dg.anatomical_head_labels(size=N, seed=0)


@pytest.fixture(scope="module")
def sharp():
    return dg.anatomical_head(size=N, seed=0, noise=0, blur=0)


def _centroid(mask: np.ndarray) -> np.ndarray:
    return np.argwhere(mask).mean(axis=0)


def _cranial_cavity(lab: np.ndarray) -> np.ndarray:
    """The voxels reachable from the brain without crossing bone or vessel walls (6-connected)."""
    open_ = ~np.isin(lab, (*BONE, L["blood"]))
    parts, _ = ndimage.label(open_)
    seed = tuple(np.round(_centroid(lab == L["brain"])).astype(int))
    assert lab[seed] == L["brain"], "the brain's centroid should lie in the brain"
    return parts == parts[seed]


# -- grid, types, seeds ----------------------------------------------------------------------------


def test_grid_dtype_and_spacing_in_mm():
    vol = dg.anatomical_head(size=(20, 18, 16), seed=3)
    lab = dg.anatomical_head_labels(size=(20, 18, 16), seed=3)
    assert vol.data.dtype == np.int16 and lab.data.dtype == np.uint8
    assert vol.shape == lab.shape == (20, 18, 16)
    np.testing.assert_allclose(vol.spacing, [240 / 19, 240 / 17, 240 / 15])
    np.testing.assert_allclose(vol.origin, [-120, -120, -120])
    np.testing.assert_array_equal(lab.spacing, vol.spacing)
    assert set(np.unique(lab.data)) <= set(L.values())


def test_same_seed_same_head_other_seed_other_head():
    a, b = dg.anatomical_head(size=40, seed=5), dg.anatomical_head(size=40, seed=5)
    np.testing.assert_array_equal(a.data, b.data)
    la, lb = dg.anatomical_head_labels(size=40, seed=5), dg.anatomical_head_labels(size=40, seed=6)
    assert not np.array_equal(la.data, lb.data)  # the anatomy varies with the seed
    # ... but only a little: the same head, a few percent of its voxels relabelled.
    assert np.mean(la.data != lb.data) < 0.1


def test_noise_keeps_the_anatomy():
    quiet = dg.anatomical_head(size=32, seed=1, noise=0)
    noisy = dg.anatomical_head(size=32, seed=1, noise=20)
    diff = noisy.data.astype(float) - quiet.data
    assert 15 < diff.std() < 25 and abs(diff.mean()) < 2


# -- values against labels ---------------------------------------------------------------------------


def test_sharp_values_lie_in_their_tissues_range(labels, sharp):
    for name, code in L.items():
        lo, hi = dg.HEAD_TISSUES[name]
        values = sharp.data[labels.data == code]
        assert values.size, name
        assert lo <= values.min() and values.max() <= hi, (name, values.min(), values.max())


def test_scale_is_hounsfield_like():
    hu = dg.HEAD_HU
    assert hu["air"] == -1000 and hu["fat"] < 0 <= hu["csf"] <= 15 and 0 <= hu["eye"] <= 15
    lo, hi = dg.HEAD_TISSUES["brain"]
    assert 25 <= lo < hi <= 45
    assert 200 <= hu["blood"] <= 300 < 400 <= hu["cancellous_bone"] < hu["cortical_bone"] <= 1500
    assert dg.HEAD_TISSUES["teeth"][1] > hu["cortical_bone"]


def test_blurred_noisy_values_centre_on_their_tissue(labels):
    vol = dg.anatomical_head(size=N, seed=0)  # defaults: noise 8, blur 1 voxel
    for name, code in L.items():
        inner = ndimage.binary_erosion(labels.data == code, iterations=2)
        if inner.sum() < 20:
            continue  # thin tissues have no inside at 2.5 mm voxels
        lo, hi = dg.HEAD_TISSUES[name]
        median = float(np.median(vol.data[inner]))
        assert lo - 15 <= median <= hi + 15, (name, median)


def test_partial_volume_blur_makes_boundaries_gradual(labels):
    sharp = dg.anatomical_head(size=N, seed=0, noise=0, blur=0).data
    soft = dg.anatomical_head(size=N, seed=0, noise=0, blur=1.0).data
    levels = {int(v) for v in np.unique(sharp)}
    assert len(levels) <= 12  # one value per painting code
    assert np.unique(soft).size > 500
    # Blur moves values near boundaries, and much less a few voxels away from them (not
    # zero: vessels thinner than a voxel have no label but still spread their contrast).
    lab = labels.data
    boundary = np.zeros(lab.shape, dtype=bool)
    for axis in range(3):
        step = np.diff(lab, axis=axis) != 0
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        boundary[tuple(lo)] |= step
        boundary[tuple(hi)] |= step
    distance = ndimage.distance_transform_edt(~boundary)
    moved = np.abs(soft.astype(int) - sharp)
    near, far = moved[boundary].mean(), moved[distance >= 4].mean()
    assert near > 50 and far < near / 20, (near, far)
    assert np.median(moved[distance >= 4]) == 0


# -- anatomy -------------------------------------------------------------------------------------------


def test_skull_is_a_closed_shell_around_the_brain(labels):
    lab = labels.data
    cavity = _cranial_cavity(lab)
    # Nothing of the cavity reaches the box's faces or the air outside the head.
    for axis in range(3):
        assert not cavity.take(0, axis).any() and not cavity.take(-1, axis).any()
    inside = lab[cavity]
    assert set(np.unique(inside)) <= {L["brain"], L["csf"]}
    assert (inside == L["brain"]).sum() > 0.7 * (lab == L["brain"]).sum()


def test_skull_thickness_varies_within_anatomical_range():
    lab = dg.anatomical_head_labels(size=160, seed=0)
    data, h = lab.data, float(lab.spacing[0])
    centre = np.round(_centroid(data == L["brain"])).astype(int)
    bone = np.isin(data, BONE)

    def thickness(direction):
        # Bone run (mm) first met walking from the brain's centre along an axis direction.
        idx = centre.copy()
        step = np.array(direction)
        while not bone[tuple(idx)]:
            idx += step
        run = 0
        while bone[tuple(idx)]:
            idx, run = idx + step, run + 1
        return run * h

    up, back, left, right = (thickness(d) for d in ((0, 0, 1), (0, -1, 0), (-1, 0, 0), (1, 0, 0)))
    for t in (up, back, left, right):
        assert 3.0 <= t <= 13.0, (up, back, left, right)
    assert back > max(left, right)  # thicker at the occiput than at the temples


def test_orbits_are_holes_in_the_skull_with_eyes_in_fat(labels):
    lab = labels.data
    eyes, n = ndimage.label(lab == L["eye"])
    assert n == 2
    for k in (1, 2):
        c = np.round(_centroid(eyes == k)).astype(int)
        forward = lab[c[0], c[1] :, c[2]]  # +y: toward the face
        behind = lab[c[0], : c[1], c[2]]
        assert not np.isin(forward, BONE).any()  # the orbit opens to the front: a hole
        assert np.isin(behind, BONE).any()  # ... and has bone behind it
        shell = ndimage.binary_dilation(eyes == k, iterations=2) & (eyes != k)
        assert np.mean(lab[shell] == L["fat"]) > 0.4  # orbital fat around the eyeball
    c1, c2 = (_centroid(eyes == k) for k in (1, 2))
    assert abs(c1[0] - c2[0]) * labels.spacing[0] > 40  # two eyes, side by side (x)


def test_sinuses_are_air_pockets_inside_the_head(labels):
    lab = labels.data
    air, n = ndimage.label(lab == L["air"])
    outside = air[0, 0, 0]
    pockets = [k for k in range(1, n + 1) if k != outside and (air == k).sum() >= 8]
    assert len(pockets) >= 3  # maxillary (2), frontal, sphenoid: not open to the outside


def test_ventricles_are_csf_enclosed_by_brain(labels):
    lab = labels.data
    csf, n = ndimage.label(lab == L["csf"])
    # Components of CSF that touch anything but brain (or a vessel running through) are not enclosed.
    foreign = ndimage.binary_dilation(~np.isin(lab, (L["brain"], L["blood"], L["csf"])))
    touching = set(np.unique(csf[foreign & (csf > 0)]).tolist())
    sizes = np.bincount(csf.ravel())
    enclosed = [k for k in range(1, n + 1) if k not in touching and sizes[k] >= 8]
    assert len(enclosed) >= 2


def test_teeth_and_jaw(labels, sharp):
    lab = labels.data
    teeth, n = ndimage.label(lab == L["teeth"])
    assert n >= 16  # two arches of separate teeth
    assert sharp.data[lab == L["teeth"]].max() > dg.HEAD_HU["cortical_bone"]  # enamel
    # The teeth lie below the eyes and in front of the spine.
    eye_z = _centroid(lab == L["eye"])[2]
    assert _centroid(lab == L["teeth"])[2] < eye_z


def test_skin_covers_the_face_and_the_skeleton(labels):
    # Seen from the front and from either side, every ray that meets the head meets skin (soft
    # tissue) first: no bone, tooth or eye pokes through the face, and the face is not a block
    # (the nose is the frontmost skin, in front of the eyes, the lips and the chin).
    lab = labels.data
    for axis, flip in ((1, True), (0, False), (0, True)):
        rays = np.moveaxis(lab, axis, -1)
        rays = rays[..., ::-1] if flip else rays
        hit = rays != L["air"]
        first = np.take_along_axis(rays, hit.argmax(axis=-1)[..., None], axis=-1)[..., 0]
        met = first[hit.any(axis=-1)]
        assert np.isin(met, (L["soft_tissue"], L["fat"])).all(), (axis, flip, np.unique(met))
    head = lab != L["air"]
    front = np.where(head.any(axis=1), head.shape[1] - 1 - np.argmax(head[:, ::-1, :], axis=1), -1)
    mid = front[lab.shape[0] // 2]  # the profile: frontmost skin (y index) per height
    z_tip = int(np.argmax(mid))
    z_eye = round(float(_centroid(lab == L["eye"])[2]))
    z_teeth = round(float(_centroid(lab == L["teeth"])[2]))
    assert z_teeth < z_tip < z_eye
    assert (mid[z_tip] - mid[z_eye]) * labels.spacing[1] > 10  # the nose stands out of the face
    assert (mid[z_tip] - mid[z_teeth]) * labels.spacing[1] > 5  # ... and in front of the lips


def test_vessels_carry_contrast_inside_the_skull(labels):
    lab = labels.data
    cavity = _cranial_cavity(lab)
    near = ndimage.binary_dilation(cavity, iterations=1)
    intracranial_blood = (lab == L["blood"]) & near
    assert intracranial_blood.sum() > 50  # the circle of Willis and the cerebral arteries
    vol = dg.anatomical_head(size=N, seed=0, noise=8, blur=1.0)
    core = ndimage.binary_erosion(lab == L["blood"])
    brain = ndimage.binary_erosion(lab == L["brain"], iterations=2)
    assert np.median(vol.data[core]) > np.median(vol.data[brain]) + 150
    # The carotids rise through the neck: blood at the bottom slice, on both sides of the midline.
    bottom = np.argwhere(lab[:, :, 1] == L["blood"])
    mid = (lab.shape[0] - 1) / 2
    assert (bottom[:, 0] < mid).any() and (bottom[:, 0] > mid).any()


# -- the slice stack ----------------------------------------------------------------------------------


def test_head_ct_slices_are_thick_axial_hu_images():
    stack = dg.head_ct_slices(size=48, n_slices=13, seed=0)
    assert stack.images.shape == (13, 48, 48) and stack.images.dtype == np.int16
    assert stack.pixel_spacing == pytest.approx((240 / 47, 240 / 47))
    assert stack.slice_thickness == pytest.approx(20.0)
    vol = stack.to_volume()
    assert vol.shape == (48, 48, 13) and vol.data.dtype == np.int16
    np.testing.assert_allclose(vol.spacing, [240 / 47, 240 / 47, 20.0])
    # The same head as the volume sampled on that grid (thick slices average along z).
    ref = dg.anatomical_head(size=(48, 48, 13), seed=0, noise=0)
    r = np.corrcoef(vol.data.ravel().astype(float), ref.data.ravel().astype(float))[0, 1]
    assert r > 0.9
    # ... and not identical: thin structures fade into the slice's thickness.
    assert np.abs(vol.data.astype(int) - ref.data).mean() > 5


def test_cli_writes_the_head_as_vti(tmp_path):
    pv = pytest.importorskip("pyvista")
    out = tmp_path / "head.vti"
    parser = argparse.ArgumentParser()
    cli.configure_parser(parser)
    assert (
        cli.run(parser.parse_args(["anatomical_head", "--size", "12", "--seed", "1", "--out", str(out)])) == 0
    )
    grid = pv.read(out)
    values = np.asarray(grid.point_data["values"]).reshape(grid.dimensions, order="F")
    np.testing.assert_array_equal(values, dg.anatomical_head(size=12, seed=1).data)
    assert grid.origin == pytest.approx((-120, -120, -120))


# -- validation ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, exc, word",
    [
        (lambda: dg.anatomical_head(size=3), ValueError, "size"),
        (lambda: dg.anatomical_head(size=2.5), TypeError, "size"),
        (lambda: dg.anatomical_head(seed=-1), ValueError, "seed"),
        (lambda: dg.anatomical_head(seed=None), TypeError, "seed"),
        (lambda: dg.anatomical_head(size=8, noise=-1), ValueError, "noise"),
        (lambda: dg.anatomical_head(size=8, blur=float("nan")), ValueError, "blur"),
        (lambda: dg.anatomical_head(size=8, blur="1"), TypeError, "blur"),
        (lambda: dg.anatomical_head_labels(size=(8, 8)), ValueError, "size"),
        (lambda: dg.head_ct_slices(size=8, n_slices=1), ValueError, "n_slices"),
        (lambda: dg.head_ct_slices(size=3), ValueError, "size"),
        (lambda: TransferFunction.ct_head(skin=2), ValueError, "skin"),
        (lambda: TransferFunction.ct_head(bone=-0.1), ValueError, "bone"),
        (lambda: TransferFunction.ct_vessels(bone=1.5), ValueError, "bone"),
        (lambda: TransferFunction.ct_vessels(edge=0), ValueError, "edge"),
        (lambda: TransferFunction.ct_window(width=0), ValueError, "width"),
        (lambda: TransferFunction.ct_window(level=float("inf")), ValueError, "level"),
    ],
)
def test_bad_arguments_are_refused_by_name(call, exc, word):
    with pytest.raises(exc, match=word):
        call()


# -- transfer-function presets -----------------------------------------------------------------------------


def test_ct_head_shows_skin_vessels_and_bone_and_hides_the_brain():
    tf = TransferFunction.ct_head()
    hu = dg.HEAD_HU
    alpha = dict(zip(hu, tf.opacity(list(hu.values())), strict=True))
    assert alpha["air"] == 0
    assert 0 < alpha["fat"] < 0.2  # translucent skin (through the fat under it)
    for name in ("soft_tissue", "csf", "eye", "brain"):
        assert alpha[name] == 0, name  # seen through
    assert alpha["blood"] > alpha["fat"] and alpha["cortical_bone"] > alpha["cancellous_bone"] > 0
    r, g, b = tf.color([hu["blood"]])[0]
    assert r > 0.6 and g < 0.2 and b < 0.2  # blood is red
    assert min(tf.color([hu["cortical_bone"]])[0]) > 0.8  # bone is near white


def test_ct_vessels_and_ct_window():
    tf = TransferFunction.ct_vessels()
    hu = dg.HEAD_HU
    assert tf.opacity([hu["blood"]])[0] > 10 * tf.opacity([hu["cortical_bone"]])[0] > 0
    assert tf.opacity([hu["fat"], hu["brain"]]).tolist() == [0.0, 0.0]
    # Bone surfaces (steep) lose their opacity, a vessel's inside (flat) keeps it.
    assert tf.gradient_factor([0.0, 50.0, 400.0]).tolist() == [1.0, 1.0, 0.0]
    assert TransferFunction.ct_vessels(edge=None).gradient_points is None
    win = TransferFunction.ct_window(level=40, width=80)
    values = np.linspace(-200, 200, 41)
    grey = win.color(values)
    assert np.all(np.diff(win.opacity(values)) >= 0) and np.allclose(grey[:, 0], grey[:, 2])
    assert win.opacity([0.0, 80.0]).tolist() == [0.0, 1.0]
