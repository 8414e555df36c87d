"""Tests of datasets_gen.io (npy + sidecar, our own .vti writer, PNG stacks) and the datasets CLI."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
import pyvista as pv
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import datasets_gen as dg
from datasets_gen import cli
from datasets_gen import io as dio
from volvis_edu.fields import Volume


def read_vti_with_pyvista(path) -> tuple[np.ndarray, tuple, tuple]:
    """Values in our ij layout (VTK stores x fastest = Fortran order), origin and spacing."""
    grid = pv.read(path)
    values = np.asarray(grid.point_data["values"]).reshape(grid.dimensions, order="F")
    return values, tuple(grid.origin), tuple(grid.spacing)


def _volume(dtype, shape, seed=0) -> Volume:
    rng = np.random.default_rng(seed)
    if np.dtype(dtype).kind == "f":
        data = rng.normal(size=shape).astype(dtype)
    else:
        info = np.iinfo(dtype)
        data = rng.integers(max(info.min, -1000), min(info.max, 1000), size=shape, endpoint=True).astype(
            dtype
        )
    return Volume(
        data, origin=(-1.5, 0.25, 3.0)[: len(shape)], spacing=(0.5, 0.125, 2.0)[: len(shape)], description="t"
    )


# ----------------------------------------------------------------------------------------------
# .npy
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "vol", [dg.head_phantom(size=10), dg.circle2d(size=(7, 5)), _volume(np.float64, (3, 4, 5))]
)
def test_npy_round_trip(tmp_path, vol):
    npy, side = dio.write_npy(vol, tmp_path / "sub" / "field.npy")
    assert npy == tmp_path / "sub" / "field.npy" and side == tmp_path / "sub" / "field.json"
    raw = np.load(npy, allow_pickle=False)
    np.testing.assert_array_equal(raw, vol.data)
    assert raw.dtype == vol.data.dtype
    meta = json.loads(side.read_text())
    assert meta["origin"] == list(vol.origin) and meta["spacing"] == list(vol.spacing)
    assert meta["shape"] == list(vol.shape) and meta["dtype"] == str(vol.data.dtype)
    assert meta["description"] == vol.description
    back = dio.read_npy(npy)
    np.testing.assert_array_equal(back.data, vol.data)
    np.testing.assert_array_equal(back.origin, vol.origin)
    np.testing.assert_array_equal(back.spacing, vol.spacing)
    assert back.description == vol.description


def test_npy_adds_the_suffix_and_reads_without_sidecar(tmp_path):
    npy, side = dio.write_npy(np.arange(8.0).reshape(2, 2, 2), tmp_path / "plain")
    assert npy.name == "plain.npy" and side.name == "plain.json"
    side.unlink()
    back = dio.read_npy(npy)
    np.testing.assert_array_equal(back.spacing, [1, 1, 1])


# ----------------------------------------------------------------------------------------------
# .vti (our writer, read back by VTK through pyvista)
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("encoding", ["binary", "ascii"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int16, np.uint8, np.int32, np.uint16])
def test_vti_round_trip_through_vtk(tmp_path, encoding, dtype):
    vol = _volume(dtype, (5, 4, 3))
    path = dio.write_vti(vol, tmp_path / "v.vti", encoding=encoding)
    values, origin, spacing = read_vti_with_pyvista(path)
    assert values.dtype == vol.data.dtype
    np.testing.assert_array_equal(values, vol.data)  # the x-fastest order is right
    assert origin == pytest.approx(tuple(vol.origin)) and spacing == pytest.approx(tuple(vol.spacing))


def test_vti_of_a_data_set_and_of_a_2d_field(tmp_path):
    vol = dg.head_phantom(size=(12, 10, 8))
    values, origin, spacing = read_vti_with_pyvista(dio.write_vti(vol, tmp_path / "head.vti"))
    np.testing.assert_array_equal(values, vol.data)
    assert origin == pytest.approx((-1, -1, -1)) and spacing == pytest.approx(tuple(vol.spacing))
    flat = dg.circle2d(size=(6, 9))
    values, origin, spacing = read_vti_with_pyvista(dio.write_vti(flat, tmp_path / "c.vti"))
    assert values.shape == (6, 9, 1)
    np.testing.assert_array_equal(values[:, :, 0], flat.data)
    assert origin[:2] == pytest.approx((-1, -1)) and spacing[:2] == pytest.approx(tuple(flat.spacing))


def test_vti_binary_in_many_chunks(tmp_path, monkeypatch):
    monkeypatch.setattr(dio, "_CHUNK", 30)  # header + data spread over many base64 pieces
    vol = _volume(np.float32, (7, 6, 5), seed=3)
    values, _, _ = read_vti_with_pyvista(dio.write_vti(vol, tmp_path / "chunks.vti", progress=True))
    np.testing.assert_array_equal(values, vol.data)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    shape=st.tuples(st.integers(2, 6), st.integers(2, 6), st.integers(2, 6)),
    dtype=st.sampled_from([np.float32, np.int16, np.uint8, np.int8]),
    seed=st.integers(0, 1000),
    encoding=st.sampled_from(["binary", "ascii"]),
)
def test_vti_round_trip_any_shape(tmp_path, shape, dtype, seed, encoding):
    vol = _volume(dtype, shape, seed)
    values, _, _ = read_vti_with_pyvista(dio.write_vti(vol, tmp_path / "any.vti", encoding=encoding))
    np.testing.assert_array_equal(values, vol.data)


def test_vti_rejects_bad_arguments(tmp_path):
    vol = _volume(np.float32, (3, 3, 3))
    with pytest.raises(ValueError, match=r"^encoding"):
        dio.write_vti(vol, tmp_path / "x.vti", encoding="zlib")
    with pytest.raises(ValueError, match=r"^name"):
        dio.write_vti(vol, tmp_path / "x.vti", name='a"b')
    with pytest.raises(TypeError, match=r"^path"):
        dio.write_vti(vol, 3)


# ----------------------------------------------------------------------------------------------
# PNG stacks
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_png_stack_of_integer_data_is_exact(tmp_path, axis):
    vol = dg.head_phantom(size=(9, 8, 7))
    files = dio.write_png_stack(vol, tmp_path / "pngs", axis=axis)
    assert len(files) == vol.shape[axis]
    with Image.open(files[3]) as img:
        assert img.mode == "L"  # 8-bit grayscale
        pixels = np.asarray(img)
    np.testing.assert_array_equal(pixels, np.take(vol.data, 3, axis=axis))
    back = dio.read_png_stack(tmp_path / "pngs")
    assert back.data.dtype == np.int16
    np.testing.assert_array_equal(back.data, vol.data)
    np.testing.assert_allclose(back.spacing, vol.spacing)
    np.testing.assert_allclose(back.origin, vol.origin)


def test_png_stack_scales_float_data(tmp_path):
    vol = dg.torus(size=10)
    files = dio.write_png_stack(vol, tmp_path, prefix="tor", progress=True)
    assert files[0].name == "tor_0000.png"
    stacked = np.stack([np.asarray(Image.open(f)) for f in files], axis=-1)
    assert stacked.min() == 0 and stacked.max() == 255
    back = dio.read_png_stack(tmp_path)
    span = float(vol.data.max() - vol.data.min())
    np.testing.assert_allclose(back.data, vol.data, atol=span / 255)


def test_png_stack_is_the_slice_stack_pipeline(tmp_path):
    stack = dg.slice_stack(size=16, n_slices=6)
    files = dio.write_png_stack(stack.to_volume(), tmp_path)
    images = [np.asarray(Image.open(f)) for f in files]
    np.testing.assert_array_equal(np.stack(images), stack.images)
    vol = dg.volume_from_slices(images, stack.pixel_spacing, stack.slice_thickness, origin=stack.origin)
    np.testing.assert_array_equal(vol.data, stack.to_volume().data)


def test_png_stack_errors(tmp_path):
    with pytest.raises(ValueError, match=r"^axis"):
        dio.write_png_stack(dg.torus(size=4), tmp_path, axis=3)
    with pytest.raises(ValueError, match="3D"):
        dio.write_png_stack(dg.circle2d(size=4), tmp_path)
    with pytest.raises(ValueError, match=r"^folder"):
        dio.read_png_stack(tmp_path)  # nothing was written by the failed calls


# ----------------------------------------------------------------------------------------------
# The CLI: volvis-edu datasets
# ----------------------------------------------------------------------------------------------


def run_cli(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="volvis-edu datasets")
    cli.configure_parser(parser)
    return cli.run(parser.parse_args(list(argv)))


def test_cli_list(capsys):
    assert run_cli("--list") == 0
    out = capsys.readouterr().out
    for name in dg.REGISTRY:
        assert name in out


def test_cli_writes_npy_with_seed_and_params(tmp_path, capsys):
    out = tmp_path / "orb.npy"
    assert run_cli("hydrogen_orbital", "--size", "12,10,8", "--out", str(out), "-p", "n=2", "-p", "l=1") == 0
    assert "wrote" in capsys.readouterr().out
    back = dio.read_npy(out)
    np.testing.assert_array_equal(back.data, dg.hydrogen_orbital(size=(12, 10, 8), n=2, l=1).data)
    assert run_cli("metaballs", "--size", "10", "--seed", "4", "--out", str(tmp_path / "m.npy")) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "m.npy"), dg.metaballs(size=10, seed=4).data)
    assert run_cli("sphere", "--size", "9", "-p", "kind=quadratic", "--out", str(tmp_path / "s.npy")) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "s.npy"), dg.sphere(size=9, kind="quadratic").data)


@pytest.mark.parametrize("encoding", ["binary", "ascii"])
def test_cli_writes_vti(tmp_path, encoding):
    out = tmp_path / "phantom.vti"
    assert (
        run_cli("head_phantom", "--size", "12", "--seed", "2", "--out", str(out), "--encoding", encoding) == 0
    )
    values, origin, spacing = read_vti_with_pyvista(out)
    vol = dg.head_phantom(size=12, seed=2)
    np.testing.assert_array_equal(values, vol.data)
    assert origin == pytest.approx((-1, -1, -1)) and spacing == pytest.approx(tuple(vol.spacing))


def test_cli_writes_png_stacks(tmp_path):
    assert (
        run_cli("slice_stack", "--size", "16", "-p", "n_slices=5", "--out", str(tmp_path / "ct") + "/") == 0
    )
    files = sorted((tmp_path / "ct").glob("slice_*.png"))
    assert len(files) == 5
    np.testing.assert_array_equal(
        np.asarray(Image.open(files[2])), dg.slice_stack(size=16, n_slices=5).images[2]
    )
    assert (
        run_cli("combustion", "--size", "8", "--out", str(tmp_path / "flame" / "t.png"), "--axis", "0") == 0
    )
    assert len(list((tmp_path / "flame").glob("t_*.png"))) == 8
    assert json.loads((tmp_path / "flame" / "slices.json").read_text())["axis"] == 0


@pytest.mark.parametrize(
    "argv, message",
    [
        ((), "NAME"),
        (("spheer", "--out", "x.npy"), "did you mean sphere"),
        (("sphere",), "--out"),
        (("sphere", "--seed", "1", "--out", "x.npy"), "does not take seed"),
        (("sphere", "-p", "colour=3", "--out", "x.npy"), "does not take colour"),
        (("sphere", "--size", "1", "--out", "x.npy"), "size must be >= 2"),
        (("sphere", "--size", "8", "--out", "x.txt"), ".npy, .vti, .png"),
        (("circle2d", "--size", "8", "--out", "pngs/"), "2D"),
    ],
)
def test_cli_errors(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    assert run_cli(*argv) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir()), "nothing is written on an error"


def test_cli_bad_size_is_a_parser_error(capsys):
    with pytest.raises(SystemExit):
        run_cli("sphere", "--size", "big", "--out", "x.npy")
    assert "--size" in capsys.readouterr().err


def test_python_m_datasets_gen(tmp_path):
    from datasets_gen.__main__ import main

    assert main(["torus", "--size", "6", "--out", str(tmp_path / "t.npy")]) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "t.npy"), dg.torus(size=6).data)
