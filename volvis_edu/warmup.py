"""``volvis-edu warmup``: compile the library's Numba kernels before a student needs them.

Numba compiles a kernel on its first call for each argument type and caches the machine code
on disk (``cache=True``: next to the package in ``__pycache__``, or in ``NUMBA_CACHE_DIR``).
Without a warm-up, the first run of a lesson spends most of its time compiling (lesson 09:
72 s cold, two cells of 20 s). The warm-up calls every public function the lessons call, on
tiny inputs of the types the lessons pass (float32 data sets, int16 CT phantoms, float64
arrays built by hand), so each kernel lands in the cache once.

``volvis-edu lab`` starts it in the background the first time (a marker file records that
the current sources were warmed; editing the library, or reinstalling over it, changes the
marker's key, as it invalidates Numba's cache).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from ._paths import PACKAGE_DIR

# ----------------------------------------------------------------------------------------------
# The steps: (label, function). Each compiles one technique's kernels for the lessons' types.


def _fields():
    import numpy as np

    import datasets_gen
    from volvis_edu import Volume, gradient, trilinear

    for vol in (datasets_gen.metaballs(size=8, n=2, seed=0), Volume(np.zeros((4, 4, 4)))):
        trilinear(vol, np.zeros((3, 3)))
        trilinear(vol, np.zeros(3))
        gradient(vol)
    gradient(datasets_gen.hills2d(size=8))
    gradient(datasets_gen.head_phantom(size=16))


def _colour():
    import numpy as np

    from volvis_edu import colour
    from volvis_edu.heightfield import height_field

    for values in (np.linspace(0, 1, 8, dtype=np.float32), np.linspace(0, 1, 8)):
        colour.map_colours(values, colour.HEATED, vmin=0, vmax=1)
        colour.banded_colours(values, "viridis", 4, vmin=0, vmax=1)
    hills = np.random.default_rng(0).random((6, 6))
    height_field(hills, scale=0.5, colour_by=hills)
    height_field(hills.astype(np.float32), scale=0.5)


def _slicing():
    import numpy as np

    import datasets_gen
    from volvis_edu.slicing import slice_contours, slice_plane, wireframe_contours

    for vol in (datasets_gen.head_phantom(size=16), datasets_gen.metaballs(size=8, n=2, seed=0)):
        slice_plane(vol, np.zeros(3), np.array([0.3, -0.5, 1.0]), size=1.0, resolution=6)
    blobs = datasets_gen.metaballs(size=8, n=2, seed=0)
    slice_contours(blobs, 0.5, 2)
    wireframe_contours(blobs, 0.5, 2, step=2)


def _squares():
    import numpy as np

    import datasets_gen
    from volvis_edu import marching_squares
    from volvis_edu.squares import contour_segments, square_case_index

    for field in (datasets_gen.hills2d(size=8), np.random.default_rng(0).random((6, 6)) - 0.5):
        for method in ("decider", "classic"):
            marching_squares(field, 0.1, method=method)
            contour_segments(field, 0.1, method=method)
        square_case_index(field, 0.1)


def _cubes():
    import numpy as np

    import datasets_gen
    from volvis_edu import Volume, marching_cubes

    volumes = (
        datasets_gen.sphere(size=8),  # float32
        Volume(np.random.default_rng(0).random((5, 5, 5)) - 0.5),  # float64
        datasets_gen.head_phantom(size=16),  # int16
    )
    for vol in volumes:
        iso = float(vol.data.min() + vol.data.max()) / 2
        for method in ("decider", "exact", "consistent", "classic"):
            for normals in (True, False):
                marching_cubes(vol, iso, method=method, normals=normals).check()
        marching_cubes(vol, [iso, iso * 0.9])


def _tetrahedra():
    import numpy as np

    import datasets_gen
    from volvis_edu import Volume, marching_tetrahedra
    from volvis_edu.tetrahedra import multires_tetrahedra

    for vol in (datasets_gen.sphere(size=8), Volume(np.random.default_rng(0).random((5, 5, 5)) - 0.5)):
        for split in (5, 6):
            for normals in (True, False):
                marching_tetrahedra(vol, 0.0, split=split, normals=normals)
    # lesson 06's multi-resolution half: the hierarchy wants 2^L + 1 samples per axis
    multires_tetrahedra(datasets_gen.sphere(size=9), 0.0, 0.1)


def _cuberille():
    import datasets_gen
    from volvis_edu import Camera, dividing_cubes, opaque_cubes

    ball, blobs = datasets_gen.sphere(size=8), datasets_gen.metaballs(size=8, n=2, seed=0)
    opaque_cubes(ball, 0.0)
    opaque_cubes(ball, 0.0, variant="voxels")
    opaque_cubes(blobs, 0.5, variant="voxels", inside="above")
    dividing_cubes(blobs, 0.5, Camera.fit(blobs, azimuth=35, elevation=25, zoom=1.8), 16, inside="above")


def _distance():
    import numpy as np

    from volvis_edu import signed_distance
    from volvis_edu.distance import fast_march

    for ndim in (2, 3):
        mask = np.zeros((6,) * ndim, dtype=bool)
        mask[(slice(2, 4),) * ndim] = True
        for order in (1, 2):
            signed_distance(mask, order=order)
        phi = mask.astype(float) - 0.5
        signed_distance(phi, spacing=0.5)
    start = np.full((6, 6), np.inf)
    start[3, 3] = 0.0
    fast_march(start, order=1)
    fast_march(start, order=2, speed=np.ones((6, 6)))
    fast_march(start, update="dijkstra", neighbours="all")


def _rendering():
    import datasets_gen
    from volvis_edu import Camera, TransferFunction, render, render_slices, splat
    from volvis_edu.rendering.object_order import classify
    from volvis_edu.rendering.raycast import prepare

    head = datasets_gen.head_phantom(size=16)  # int16, the CT lessons
    blobs = datasets_gen.metaballs(size=8, n=2, seed=0)  # float32
    ct = TransferFunction.ct_example()
    fog = TransferFunction([(0.0, 0.0), (2.0, 0.5)], (0.6, 0.8, 1.0))
    for vol, tf in ((head, ct), (blobs, fog)):
        camera = Camera.fit(vol, azimuth=30, elevation=20)
        for data in (vol, prepare(vol)):  # lessons render raw volumes and prepared ones
            for mode in ("composite", "shaded", "mip"):
                render(data, tf, camera, mode=mode, size=(8, 8))
                # lesson 07's sampling part: jittered starts, adaptive rays and steps
                steps = {} if mode == "mip" else {"max_step": 4.0}  # adaptive steps composite only
                render(data, tf, camera, mode=mode, size=(8, 8), jitter=True, adaptive=0.01, **steps)
        for data in (vol, classify(vol, tf)):
            render_slices(data, tf, camera, size=(8, 8))
            splat(data, tf, camera, size=(8, 8))
    # Lesson 10's gradient opacity: the ray caster then also reads the gradient, a kernel of its own
    # per combination (11 s in lesson 10 without this); the CT head's vessels render it jittered.
    edges = TransferFunction.ct_vessels(edge=100.0)
    camera = Camera.fit(head, azimuth=30, elevation=20)
    for data in (head, prepare(head)):
        for mode in ("composite", "shaded"):
            render(data, edges, camera, mode=mode, size=(8, 8))
            render(data, edges, camera, mode=mode, size=(8, 8), jitter=True)


def _segmentation_and_mesh():
    import numpy as np

    import datasets_gen
    from volvis_edu import (
        Volume,
        binary_close,
        decimate,
        fill_holes,
        label_components,
        largest_component,
        marching_cubes,
        smooth_taubin,
        surface_from_slices,
    )

    # The capstone's pipeline in miniature: a thresholded CT mask is labelled, its holes filled
    # and closed, the surface smoothed and decimated; the slice stack is joined contour by contour.
    head = datasets_gen.head_phantom(size=16)  # int16, as the capstone's CT stack
    level = 0.5 * (float(head.data.min()) + float(head.data.max()))
    mask = head.data >= level
    for connectivity in (6, 26):
        label_components(mask, connectivity=connectivity)
        largest_component(mask, connectivity=connectivity)
    label_components(mask[:, :, 8])  # one slice: a 2D mask
    fill_holes(mask)
    fill_holes(mask, axis=2)
    binary_close(mask, radius=1)
    ball = datasets_gen.sphere(size=8)
    surface = marching_cubes(ball, 0.0)
    for keep_boundary in (True, False):
        smooth_taubin(surface, iterations=2, keep_boundary=keep_boundary)
    decimate(surface, target_reduction=0.5)
    for vol in (head, Volume(mask.astype(np.float32))):
        for method in ("optimal", "shortest-diagonal"):
            surface_from_slices(vol, level if vol is head else 0.5, method=method)


STEPS: list[tuple[str, Callable[[], None]]] = [
    ("fields: trilinear, gradient", _fields),
    ("colour maps, height fields", _colour),
    ("slices and wire-frame contours", _slicing),
    ("marching squares", _squares),
    ("marching cubes (3 methods, 3 types)", _cubes),
    ("marching tetrahedra", _tetrahedra),
    ("opaque and dividing cubes", _cuberille),
    ("fast marching, signed distance", _distance),
    ("ray casting, texture slices, splatting", _rendering),
    ("segmentation, mesh clean-up, slice-contour-connect", _segmentation_and_mesh),
]


# ----------------------------------------------------------------------------------------------
# Running it


def run(*, out=sys.stderr, steps=None) -> list[str]:
    """Run the warm-up steps, one progress line each; return the labels of the failed steps.

    A failing step is reported and skipped: a warm-up must never stop a student.
    """
    steps = STEPS if steps is None else steps
    failed = []
    started = time.monotonic()
    for number, (label, step) in enumerate(steps, 1):
        t0 = time.monotonic()
        print(f"volvis-edu warmup [{number}/{len(steps)}] {label} ...", file=out, flush=True)
        try:
            step()
        except Exception as exc:  # a bug in one technique must not keep the others cold
            failed.append(label)
            print(f"volvis-edu warmup: {label} failed: {type(exc).__name__}: {exc}", file=out, flush=True)
            continue
        print(
            f"volvis-edu warmup [{number}/{len(steps)}] {label}: {time.monotonic() - t0:.1f} s",
            file=out,
            flush=True,
        )
    print(
        f"volvis-edu warmup: done in {time.monotonic() - started:.0f} s"
        + (f", {len(failed)} step(s) failed" if failed else "; the lessons' kernels are compiled and cached"),
        file=out,
        flush=True,
    )
    return failed


def fingerprint() -> str:
    """Changes whenever a library source file changes (as Numba's cache index does)."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        stat = path.stat()
        digest.update(f"{path.relative_to(PACKAGE_DIR)}:{stat.st_size}:{stat.st_mtime_ns}\n".encode())
    digest.update(sys.version.encode())
    return digest.hexdigest()[:16]


def marker_path() -> Path:
    """Where the "these sources are warmed" marker lives (beside Numba's cache when it is moved)."""
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "volvis-edu"
    )
    return Path(base) / f"volvis-edu-warmup-{fingerprint()}.done"


def is_warm() -> bool:
    return marker_path().exists()


def mark_warm() -> None:
    path = marker_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(time.strftime("%Y-%m-%d %H:%M:%S\n"), encoding="utf-8")
    except OSError:
        pass  # no writable cache folder: the next `lab` warms again, which is only slower


def start_background() -> subprocess.Popen:
    """Start ``python -m volvis_edu.warmup`` detached; its progress lines go to this terminal."""
    return subprocess.Popen(
        [sys.executable, "-m", "volvis_edu.warmup"],
        stdin=subprocess.DEVNULL,
        start_new_session=True,  # Ctrl-C on JupyterLab leaves it to finish its compiles
    )


def main(argv: list[str] | None = None) -> int:
    failed = run()
    if not failed:
        mark_warm()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
