"""Marching cubes against scikit-image (Lewiner, Lorensen) and VTK (flying edges, marching cubes).

Timed cases (``python -m benchmarks cubes``): the same float32 volumes for every contender, ours
first. VTK runs through pyvista's ``contour`` (pyvista 0.49: ``method="flying_edges"`` or
``"marching_cubes"``; it makes no normals unless ``compute_normals=True``). scikit-image always
computes normals, so compare it with our default (``normals=True``) and VTK's default with our
``normals=False``.

VTK's threads. The VTK wheel's default SMP backend is "Sequential": pyvista's flying edges runs
on one thread. "VTK flying edges, 2 threads" switches the backend to "STDThread" with two threads
for its call only, so both readings are there.

Topology (``volvis-edu bench cubes-topology --size full``): the fraction of 10^5 random cells
whose surface has another topology than the trilinear interpolant's (the oracle of
:mod:`volvis_edu.cubes.topology`), for our four methods, scikit-image's Lewiner and Lorensen and
VTK's flying edges, every extractor run on one volume of spread-out cells.

Three measurements are run as a script::

    python -m benchmarks.cases_cubes alternate [--size 256] [--repeat 7]  # contenders in turn
    python -m benchmarks.cases_cubes memory [--size 256]   # peak memory (VmHWM) per contender, smooth noise
    python -m benchmarks.cases_cubes first-call            # import + first call, warm Numba cache

``alternate`` times one call of each contender in turn, round after round, instead of all the
runs of one contender and then the next: on a machine shared with other work the load then
falls on every contender alike, and the ratios (against VTK's flying edges and scikit-image's
Lewiner) stay meaningful when the medians do not. It prints the load average before and after,
and a second table of CPU time (``time.process_time``: all threads of the process, so on a busy
machine it shows work rather than waiting; an OpenMP worker still spinning after our call counts
against whoever runs next, so read that table with ``NUMBA_NUM_THREADS=1``). On a machine whose
two cores are shared, a second thread often finds its core taken: then two threads are slower
than one, because the static split waits for the slower half; compare with
``NUMBA_NUM_THREADS=1`` (and ``OMP_WAIT_POLICY=passive``, which stops the idle thread spinning).

Measured (``alternate --size 256 --repeat 7``, ``NUMBA_NUM_THREADS=2``, wall clock, no normals;
the course machine, 2 cores shared with other work, load 2.4: wall clock about equal to CPU time,
so our second thread barely ran). Before and after rows are trimmed as in flying edges (pass 1
keeps every row's span, pass 2 reads only the spans), the two runs back to back::

    volume          exact/decider   exact/FE      decider/FE
                    before  after   before after  before after
    sphere           1.00   1.00     1.42  1.21    1.42  1.21
    marschner_lobb   0.92   1.02     0.78  0.83    0.85  0.81
    gyroid           0.94   0.98     0.67  0.59    0.71  0.60
    smooth_noise     1.05   1.05     0.64  0.65    0.61  0.62

On one thread, CPU time (minimum of 11 calls, the old and new kernels alternated in one process)
the decider went from 38 to 29 ms on the sphere, and stayed within about 5 % on the dense volumes
(gyroid 77 -> 81 ms, smooth noise 248 -> 258 ms: the per-row trims cost a little where every
row is cut).

On the idle machine (load 1.0, ``alternate --size 256 --repeat 5``, 2026-12-18), where our
second thread does run: wall clock exact/decider 1.05 / 0.99 / 1.00 / 0.97 and exact/FE 0.35 /
0.34 / 0.25 / 0.28 (sphere, Marschner-Lobb, gyroid, smooth noise); even counting both threads'
CPU time, exact/FE is 0.75 / 0.69 / 0.50 / 0.56. ``"decider"`` stays the default all the same:
lesson 04 teaches the 256-case table, and its outputs (vertex and triangle counts, one vertex per
cut edge) are those of the table; ``method="exact"`` is one argument away at the same speed.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import numpy as np

import datasets_gen
from benchmarks.runner import case, report
from volvis_edu import marching_cubes
from volvis_edu.cubes import topology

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
        "volvis_edu exact, normals": lambda: marching_cubes(vol, iso, method="exact"),
        "volvis_edu exact, no normals": lambda: marching_cubes(vol, iso, method="exact", normals=False),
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
        out["VTK flying edges"] = lambda: _vtk_contour(grid, iso, 1, "flying_edges")
        out["VTK flying edges, normals"] = lambda: _vtk_contour(grid, iso, 1, "flying_edges", normals=True)
        threads = _vtk_threads(2)
        _vtk_threads(1)  # VTK's default here; other benchmark cases use VTK too
        out["VTK flying edges, 2 threads"] = (
            (lambda: _vtk_contour(grid, iso, 2, "flying_edges")) if threads else None
        )
        out["VTK marching cubes"] = lambda: _vtk_contour(grid, iso, 1, "marching_cubes")
    return out


def _vtk_threads(n: int) -> bool:
    """Run VTK's SMP code on n threads (1: the "Sequential" backend); False if that is not built in."""
    from vtkmodules.vtkCommonCore import vtkSMPTools

    if n == 1:
        return vtkSMPTools.SetBackend("Sequential")
    if not vtkSMPTools.SetBackend("STDThread"):
        vtkSMPTools.SetBackend("Sequential")
        return False
    vtkSMPTools.Initialize(n)
    return True


def _vtk_contour(grid, iso, threads, method, *, normals=False):
    _vtk_threads(threads)
    try:
        return grid.contour([iso], scalars="f", method=method, compute_normals=normals)
    finally:
        if threads != 1:
            _vtk_threads(1)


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


# -- topology: wrong cells per method and peer ----------------------------------------------------

TOPOLOGY_CELLS = {"tiny": 1000, "small": 10_000, "full": 100_000}


def topology_extractors():
    """Name -> (volume as float64 array -> (vertices, triangles)) at spacing 1, origin 0; None if missing."""
    out = {
        f"volvis_edu {m}": (lambda v, m=m: _as_pair(marching_cubes(v, 0.0, method=m, normals=False)))
        for m in ("classic", "consistent", "decider", "exact")
    }
    try:
        from skimage.measure import marching_cubes as sk

        out["skimage lewiner"] = lambda v: sk(v, 0.0, method="lewiner", allow_degenerate=True)[:2]
        out["skimage lorensen"] = lambda v: sk(v, 0.0, method="lorensen", allow_degenerate=True)[:2]
    except ImportError:
        out["scikit-image"] = None
    try:
        import pyvista as pv

        def flying_edges(v):
            grid = pv.ImageData(dimensions=v.shape)
            grid.point_data["f"] = v.ravel(order="F")
            surface = grid.contour([0.0], scalars="f", method="flying_edges")
            return surface.points, surface.faces.reshape(-1, 4)[:, 1:]

        out["VTK flying edges"] = flying_edges
    except ImportError:
        out["VTK (pyvista)"] = None
    return out


def _as_pair(mesh):
    return mesh.vertices, mesh.faces


def wrong_topology(n_cells: int, seed: int = 0) -> tuple[dict, int]:
    """Fraction of random cells (corner values uniform in [-1, 1], iso 0 inside their range) whose
    surface's topology differs from the trilinear interpolant's (the oracle of
    :mod:`volvis_edu.cubes.topology`), per extractor; and how many cells the oracle left undecided
    (a saddle within rounding of the iso-value; they are left out)."""
    cells = topology.random_cells(n_cells, seed=seed)
    truth = topology.interpolant_topologies(cells, 0.0)
    decided = np.array([t.decided for t in truth])
    volume = topology.spread_cells(cells, 5.0)
    rates = {}
    for name, extract in topology_extractors().items():
        if extract is None:
            rates[name] = None
            continue
        verts, faces = extract(volume)
        got = topology.mesh_cell_topologies(verts, faces, n_cells)
        wrong = sum(g != t for g, t, d in zip(got, truth, decided, strict=True) if d)
        rates[name] = wrong / decided.sum()
    return rates, int((~decided).sum())


@report("cubes-topology", "cells whose topology differs from the trilinear interpolant's")
def _topology_report(size):
    n = TOPOLOGY_CELLS[size]
    rates, undecided = wrong_topology(n)
    lines = [f"{n:,} random cells (uniform corners, iso inside their range); oracle undecided: {undecided}"]
    for name, rate in rates.items():
        lines.append(f"  {name:<24} " + ("not installed" if rate is None else f"{100 * rate:7.3f} % wrong"))
    return "\n".join(lines)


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


ALTERNATE_CONTENDERS = (
    "volvis_edu decider, normals",
    "volvis_edu decider, no normals",
    "volvis_edu exact, normals",
    "volvis_edu exact, no normals",
    "skimage lewiner (normals)",
    "VTK flying edges",
    "VTK flying edges, normals",
    "VTK flying edges, 2 threads",
)


def alternate(size: int, repeat: int, names=tuple(VOLUMES)) -> tuple[list[dict], list[dict]]:
    """Median wall-clock and median CPU seconds (this process, all threads) of each contender on
    each volume, the contenders timed in turn."""
    import statistics
    import time

    wall, cpu = [], []
    for name in names:
        make, iso = VOLUMES[name]
        every = contenders(make(size), iso)
        chosen = {k: every[k] for k in ALTERNATE_CONTENDERS if every.get(k) is not None}
        for fn in chosen.values():
            fn()  # warm: compile, fill caches
        times = {k: [] for k in chosen}
        work = {k: [] for k in chosen}
        for _ in range(repeat):
            for k, fn in chosen.items():
                start, start_cpu = time.perf_counter(), time.process_time()
                fn()
                times[k].append(time.perf_counter() - start)
                work[k].append(time.process_time() - start_cpu)
        wall.append({"volume": name, **{k: statistics.median(v) for k, v in times.items()}})
        cpu.append({"volume": name, **{k: statistics.median(v) for k, v in work.items()}})
    _vtk_threads(1)
    return wall, cpu


#: (label, numerator, denominator) of the ratio columns of ``alternate``; > 1: the first is slower
RATIOS = (
    ("exact N/ours N", "volvis_edu exact, normals", "volvis_edu decider, normals"),
    ("exact/ours", "volvis_edu exact, no normals", "volvis_edu decider, no normals"),
    ("exact/FE", "volvis_edu exact, no normals", "VTK flying edges"),
    ("ours N/FE", "volvis_edu decider, normals", "VTK flying edges"),
    ("ours/FE", "volvis_edu decider, no normals", "VTK flying edges"),
    ("ours N/FE N", "volvis_edu decider, normals", "VTK flying edges, normals"),
    ("ours N/FE 2t", "volvis_edu decider, normals", "VTK flying edges, 2 threads"),
    ("lewiner/ours N", "skimage lewiner (normals)", "volvis_edu decider, normals"),
)
SHORT = {
    "volvis_edu decider, normals": "ours N",
    "volvis_edu decider, no normals": "ours",
    "volvis_edu exact, normals": "exact N",
    "volvis_edu exact, no normals": "exact",
    "skimage lewiner (normals)": "lewiner",
    "VTK flying edges": "FE",
    "VTK flying edges, normals": "FE N",
    "VTK flying edges, 2 threads": "FE 2t",
}


def _ratio(row: dict, a: str, b: str) -> str:
    return f"{row[a] / row[b]:.2f}" if a in row and b in row else "-"


def _print_alternate(size: int, repeat: int) -> None:
    import os

    import numba

    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(
        f"{size}^3 float32, median of {repeat} rounds (contenders in turn), ms; numba threads "
        f"{numba.get_num_threads()}; load before {load}"
    )
    wall, cpu = alternate(size, repeat)
    for title, rows in (("wall clock", wall), ("CPU time, all threads (a spinning thread counts)", cpu)):
        print(f"-- {title}")
        print(
            f"{'volume':<16}"
            + "".join(f"{SHORT[k]:>9}" for k in ALTERNATE_CONTENDERS)
            + "".join(f"{label:>16}" for label, *_ in RATIOS)
        )
        for r in rows:
            print(
                f"{r['volume']:<16}"
                + "".join(f"{r[k] * 1e3:9.1f}" if k in r else f"{'-':>9}" for k in ALTERNATE_CONTENDERS)
                + "".join(f"{_ratio(r, a, b):>16}" for _, a, b in RATIOS)
            )
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load after {load}; numba threading layer {numba.threading_layer()}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.cases_cubes")
    parser.add_argument("what", choices=("alternate", "memory", "first-call"))
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    if args.what == "alternate":
        _print_alternate(args.size, args.repeat)
    elif args.what == "memory":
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
