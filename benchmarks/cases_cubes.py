"""Marching cubes against scikit-image (Lewiner, Lorensen) and VTK (flying edges, marching cubes).

Timed cases (``python -m benchmarks cubes``): the same float32 volumes for every contender, ours
first. VTK runs through pyvista's ``contour`` (pyvista 0.49: ``method="flying_edges"`` or
``"marching_cubes"``; it makes no normals unless ``compute_normals=True``). scikit-image always
computes normals, so compare it with our default (``normals=True``) and VTK's default with our
``normals=False``.

Two measurements need a fresh process and are run as a script::

    python -m benchmarks.cases_cubes memory [--size 256]   # peak memory (VmHWM) per contender, smooth noise
    python -m benchmarks.cases_cubes first-call            # import + first call, warm Numba cache
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import numpy as np

import datasets_gen
from benchmarks.runner import case
from volvis_edu import marching_cubes

GRID = {"tiny": 16, "small": 128, "full": 256}

VOLUMES = {
    "sphere": (lambda n: datasets_gen.sphere(size=n), 0.0),
    "marschner_lobb": (lambda n: datasets_gen.marschner_lobb(size=n), 0.5),
    "gyroid": (lambda n: datasets_gen.gyroid(size=n), 0.0),
    "smooth_noise": (lambda n: datasets_gen.smooth_noise(size=n, seed=0), 0.0),
}


def _vtk_grid(vol):
    try:
        from volvis_edu.viz import to_pyvista
    except ImportError:
        return None
    try:
        return to_pyvista(vol, name="f")
    except ImportError:
        return None


def contenders(vol, iso):
    """Name -> zero-argument callable (None when the peer is missing), ours first."""
    out = {
        "volvis_edu decider, normals": lambda: marching_cubes(vol, iso),
        "volvis_edu decider, no normals": lambda: marching_cubes(vol, iso, normals=False),
        "volvis_edu consistent, no normals": lambda: marching_cubes(
            vol, iso, method="consistent", normals=False
        ),
    }
    try:
        from skimage.measure import marching_cubes as sk

        data, spacing = vol.data, tuple(vol.spacing)
        out["skimage lewiner (normals)"] = lambda: sk(data, iso, spacing=spacing, method="lewiner")
        out["skimage lorensen (normals)"] = lambda: sk(data, iso, spacing=spacing, method="lorensen")
    except ImportError:
        out["scikit-image"] = None
    grid = _vtk_grid(vol)
    if grid is None:
        out["VTK (pyvista)"] = None
    else:
        out["VTK flying edges"] = lambda: grid.contour([iso], scalars="f", method="flying_edges")
        out["VTK flying edges, normals"] = lambda: grid.contour(
            [iso], scalars="f", method="flying_edges", compute_normals=True
        )
        out["VTK marching cubes"] = lambda: grid.contour([iso], scalars="f", method="marching_cubes")
    return out


def _register(name):
    make, iso = VOLUMES[name]

    @case(f"cubes-{name}", f"marching cubes of {name.replace('_', ' ')} at iso {iso}")
    def _case(size):
        n = GRID[size]
        vol = make(n)
        return f"{n}^3 float32", contenders(vol, iso)

    return _case


for _name in VOLUMES:
    _register(_name)


# -- fresh-process measurements ------------------------------------------------------------

_CHILD = r"""
import json, sys
name, path = sys.argv[1], sys.argv[2]

def high_water_mb():
    # VmHWM: this process's peak resident memory (ru_maxrss would include the parent's at fork)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024

import numpy as np
from volvis_edu import Volume
n_side = np.load(path, mmap_mode="r").shape[0]
if name.startswith("volvis_edu"):
    from volvis_edu import marching_cubes
    marching_cubes(np.random.default_rng(0).normal(size=(8, 8, 8)).astype(np.float32), 0.0)  # load the kernels
elif name.startswith("VTK"):
    import pyvista  # noqa: F401  (its import is not the contour's memory)
else:
    from skimage.measure import marching_cubes as sk
vol = Volume(np.load(path), origin=-1.0, spacing=2.0 / (n_side - 1))  # the data set, as every contender gets it
base = high_water_mb()
if name.startswith("volvis_edu"):
    n = marching_cubes(vol, 0.0, normals=not name.endswith("no normals")).n_faces
elif name.startswith("skimage"):
    n = len(sk(vol.data, 0.0, spacing=tuple(vol.spacing))[1])
else:
    from volvis_edu.viz import to_pyvista
    grid = to_pyvista(vol, name="f")
    n = grid.contour([0.0], scalars="f", method="flying_edges", compute_normals=name.endswith("normals")).n_cells
print(json.dumps({"peak_mb": high_water_mb(), "before_mb": base, "triangles": int(n)}))
"""

MEMORY_CONTENDERS = (
    "volvis_edu decider, normals",
    "volvis_edu decider, no normals",
    "skimage lewiner",
    "VTK flying edges",
    "VTK flying edges, normals",
)


def memory(size: int) -> list[dict]:
    """Peak resident memory of each contender on smooth noise, one fresh process each.

    The volume is made here and handed over as a ``.npy`` file, so that making it (an FFT in
    float64) does not set the children's peak.
    """
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp(prefix="volvis-bench-"))
    path = folder / "noise.npy"
    np.save(path, datasets_gen.smooth_noise(size=size, seed=0).data)
    rows = []
    for name in MEMORY_CONTENDERS:
        res = subprocess.run([sys.executable, "-c", _CHILD, name, str(path)], capture_output=True, text=True)
        if res.returncode:
            rows.append({"contender": name, "error": res.stderr.strip().splitlines()[-1:]})
            continue
        rows.append({"contender": name, **json.loads(res.stdout)})
    path.unlink()
    folder.rmdir()
    return rows


_FIRST = r"""
import time
t0 = time.perf_counter()
from volvis_edu import marching_cubes
import numpy as np

import datasets_gen
vol = datasets_gen.sphere(size=32)
t1 = time.perf_counter()
marching_cubes(vol, 0.0)
t2 = time.perf_counter()
marching_cubes(vol, 0.0)
t3 = time.perf_counter()
print(f"import {t1 - t0:.2f} s, first call {t2 - t1:.2f} s, second call {(t3 - t2) * 1e3:.1f} ms")
"""


def first_call() -> str:
    """Import and first call in a fresh process (run it twice: the first run may fill the cache)."""
    return subprocess.run(
        [sys.executable, "-c", _FIRST], capture_output=True, text=True, check=True
    ).stdout.strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.cases_cubes")
    parser.add_argument("what", choices=("memory", "first-call"))
    parser.add_argument("--size", type=int, default=256)
    args = parser.parse_args(argv)
    if args.what == "memory":
        print(f"peak resident memory, smooth noise {args.size}^3 float32, one fresh process each")
        for row in memory(args.size):
            if "error" in row:
                print(f"  {row['contender']:<34} failed: {row['error']}")
            else:
                print(
                    f"  {row['contender']:<34} peak {row['peak_mb']:7.0f} MB (with the data loaded and the "
                    f"library imported: {row['before_mb']:5.0f} MB), {row['triangles']:,} triangles"
                )
    else:
        print(first_call())
        print(first_call())
    return 0


if __name__ == "__main__":
    sys.exit(main())
