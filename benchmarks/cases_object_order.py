"""Object-order rendering: 2D-texture slicing and splatting against our ray caster.

Every contender renders the head phantom with the same transfer function (air transparent, soft
tissue faint, blood and bone stronger), the same orthographic camera (azimuth 30, elevation 20) and
image size, in this process:

- ``render_slices (pre)``: :func:`volvis_edu.render_slices`, texels classified then filtered;
- ``render_slices (post)``: the same with ``classification="post"`` (values filtered, every
  sample classified through the transfer function's table in NumPy, slice by slice);
- ``splat``: :func:`volvis_edu.splat`, Westover's sheet buffers, kernel radius 2 voxels;
- ``render (ray caster)``: :func:`volvis_edu.render`, step 0.5 voxel, early termination, empty
  space skipping.

Each keeps what it keeps between frames in a real viewer: the object-order renderers a
:func:`~volvis_edu.rendering.object_order.classify`'d volume (colours, opacities, the slice stacks), the
ray caster a :func:`~volvis_edu.rendering.raycast.prepare`'d one (gradient, block ranges).

Cases ``object_order_256`` and ``object_order_512`` (the image size); ``--size`` picks the grid:
``tiny`` 32^3 (at 64^2, the smoke test), ``small`` 64^3, ``full`` 128^3.
``python -m benchmarks.cases_object_order`` prints the 2 x 2 table of ms per frame (64^3 and 128^3
at 256^2 and 512^2).
"""

from __future__ import annotations

import argparse
import sys

import datasets_gen
from benchmarks.cases_rendering import PHANTOM_TF  # the same classification as the ray caster's rows
from benchmarks.runner import CASES, case, format_table, run_case
from volvis_edu import Camera, render, render_slices, splat
from volvis_edu.rendering.object_order import classify
from volvis_edu.rendering.raycast import prepare

GRID = {"tiny": 32, "small": 64, "full": 128}
IMAGES = (256, 512)
STEP = 0.5


def _make(image: int):
    def make(size):
        n = GRID[size]
        pixels = 64 if size == "tiny" else image
        volume = datasets_gen.head_phantom(size=n, seed=0)
        classified = classify(volume, PHANTOM_TF)
        rv = prepare(volume)
        camera = Camera.fit(volume, azimuth=30, elevation=20)
        shape = (pixels, pixels)
        label = f"{n}^3 {pixels}^2"
        contenders = {
            "volvis_edu.render_slices (pre)": lambda: render_slices(
                classified, PHANTOM_TF, camera, size=shape
            ),
            "volvis_edu.render_slices (post)": lambda: render_slices(
                classified, PHANTOM_TF, camera, size=shape, classification="post"
            ),
            "volvis_edu.splat": lambda: splat(classified, PHANTOM_TF, camera, size=shape),
            "volvis_edu.render (ray caster)": lambda: render(rv, PHANTOM_TF, camera, size=shape, step=STEP),
        }
        return label, contenders

    return make


for _image in IMAGES:
    case(f"object_order_{_image}", f"2D textures and splatting vs the ray caster, head phantom, {_image}^2")(
        _make(_image)
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.cases_object_order", description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", nargs="*", default=["small", "full"], choices=tuple(GRID))
    args = parser.parse_args(argv)
    rows = []
    for size in args.sizes:
        for image in IMAGES:
            rows.extend(run_case(CASES[f"object_order_{image}"], size, args.repeat))
    print(format_table(rows))
    print("\nvs ours: contender's median / render_slices (pre) (> 1 means the texture slicer is faster).\n")
    print(f"{'input':<14}" + "".join(f"{name.removeprefix('volvis_edu.'):>26}" for name in _names(rows)))
    for label in dict.fromkeys(r["input"] for r in rows):
        times = {r["contender"]: r["seconds"] for r in rows if r["input"] == label}
        print(f"{label:<14}" + "".join(f"{times[name] * 1e3:>23.1f} ms" for name in _names(rows)))
    return 0


def _names(rows) -> list[str]:
    return list(dict.fromkeys(r["contender"] for r in rows))


if __name__ == "__main__":
    sys.exit(main())
