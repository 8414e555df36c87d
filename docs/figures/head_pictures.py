"""The payoff pictures of the rendering lessons: the anatomical CT head at 512 x 512.

Run ``python docs/figures/head_pictures.py [--out DIR] [--size N] [--volume N]``: writes
``head_mip.png``, ``head_composite.png``, ``head_shaded.png``, ``head_vessels.png``,
``head_rings.png`` (composite at step 1 voxel, the same with jitter, at step 0.25; shaded),
``head_before_after.png`` (the old ellipsoid phantom with ``ct_example`` next to the new head with
``ct_head``) and ``head_faces.png`` (the bone iso-surface at 300 HU above the skin's at -300 HU,
from the front, at three quarters and from the side, as a student's marching cubes shows them)
into DIR (default ``.cache/pictures``), and prints what each took. About a minute on two cores
for 256^3 at 512^2.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from PIL import Image

import datasets_gen
from volvis_edu.rendering import Camera, TransferFunction, render
from volvis_edu.rendering.raycast import prepare


def _png(image: np.ndarray, path: Path) -> None:
    rgb = np.clip(image[..., :3], 0.0, 1.0)  # premultiplied: over black
    Image.fromarray((rgb * 255 + 0.5).astype(np.uint8)).save(path)


def face_views(head, path: Path, size: int) -> None:
    """Bone (300 HU) and skin (-300 HU) iso-surfaces by our marching cubes, from three sides (pyvista)."""
    import os

    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")  # headless: no X attempt
    import pyvista as pv

    from volvis_edu.cubes import marching_cubes

    views = [(0.0, 1.0, 0.0), (0.7, 0.75, 0.05), (1.0, 0.0, 0.0)]  # front, three quarters, side
    rows = []
    for iso, colour in ((300.0, "ivory"), (-300.0, "peachpuff")):
        mesh = marching_cubes(head, iso)
        faces = np.hstack([np.full((len(mesh.faces), 1), 3), mesh.faces]).ravel()
        surface = pv.PolyData(np.asarray(mesh.vertices), faces)
        tiles = []
        for d in views:
            plotter = pv.Plotter(off_screen=True, window_size=(size, size))
            plotter.add_mesh(surface, color=colour, smooth_shading=True, specular=0.2)
            plotter.camera_position = [tuple(400.0 * np.asarray(d) + (0, 10, -30)), (0, 10, -30), (0, 0, 1)]
            tiles.append(plotter.screenshot(return_img=True))
            plotter.close()
        rows.append(np.concatenate(tiles, axis=1))
    Image.fromarray(np.concatenate(rows, axis=0)).save(path)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".cache/pictures")
    parser.add_argument("--size", type=int, default=512, help="image side in pixels")
    parser.add_argument("--volume", type=int, default=256, help="phantom samples per axis")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    size = args.size

    t0 = time.perf_counter()
    head = datasets_gen.anatomical_head(size=args.volume, seed=0)
    print(f"anatomical_head({args.volume}): {time.perf_counter() - t0:.1f} s")
    rv = prepare(head)
    front = Camera.fit(head, zoom=1.3)
    oblique = Camera.fit(head, azimuth=35, elevation=12, zoom=1.3)
    # Opacities of the CT presets are per mm; the phantom's spacing is in mm.
    common = dict(size=size, unit_distance=1.0, jitter=True)
    jobs = [
        ("head_mip", dict(tf=TransferFunction.ct_window(level=600, width=2400), camera=front, mode="mip")),
        ("head_composite", dict(tf=TransferFunction.ct_head(), camera=front, mode="composite")),
        ("head_shaded", dict(tf=TransferFunction.ct_head(), camera=oblique, mode="shaded")),
        ("head_vessels", dict(tf=TransferFunction.ct_vessels(), camera=oblique, mode="shaded")),
    ]
    for name, job in jobs:
        t = time.perf_counter()
        image = render(rv, job["tf"], job["camera"], mode=job["mode"], **common)
        _png(image, out / f"{name}.png")
        print(f"{name}: {time.perf_counter() - t:.1f} s")

    # The onion rings: a coarse step without and with jitter, and a fine step, same view; then
    # shaded with jitter (one normal per sample from the blended gradient: the shading adds no rings).
    close = Camera.fit(head, azimuth=35, elevation=30, zoom=2.6)
    tiles = []
    for mode, step, jitter in (("composite", 1.0, False), ("composite", 1.0, True), ("composite", 0.25, False),
                               ("shaded", 0.5, True)):  # fmt: skip
        image = render(rv, TransferFunction.ct_head(), close, mode=mode, size=size // 2,
                       unit_distance=1.0, step=step, jitter=jitter)  # fmt: skip
        tiles.append(image)
    _png(np.concatenate(tiles, axis=1), out / "head_rings.png")

    # Before and after: the ellipsoid phantom with the lecture's function, then the new head.
    old = datasets_gen.head_phantom(size=args.volume // 2, seed=0)
    before = render(old, TransferFunction.ct_example(), size=size // 2)
    after = render(
        rv, TransferFunction.ct_head(), Camera.fit(head), size=size // 2, unit_distance=1.0, jitter=True
    )
    _png(np.concatenate([before, after], axis=1), out / "head_before_after.png")
    t = time.perf_counter()
    face_views(
        datasets_gen.anatomical_head(size=min(args.volume, 160), seed=0), out / "head_faces.png", size // 2
    )
    print(f"head_faces: {time.perf_counter() - t:.1f} s")
    print(f"all: {time.perf_counter() - t0:.1f} s -> {out}")


if __name__ == "__main__":
    main()
