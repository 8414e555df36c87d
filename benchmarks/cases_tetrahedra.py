"""Marching tetrahedra (5- and 6-split) against our marching cubes and VTK's tetrahedral contour.

Timed cases (``python -m benchmarks tetra``): the same float32 volumes for every contender, ours
first. VTK has no marching tetrahedra on image data; its route is ``ImageData.triangulate()``
(vtkDataSetTriangleFilter: 5 tetrahedra per voxel, alternating like our checkerboard) followed by
``contour`` (linear per tetrahedron) — the same surface as our 5-split. It is timed twice: with
the triangulation (what a user pays) and contouring an already triangulated grid. No contender
computes normals (VTK's tetrahedral contour makes none).

The triangle counts of each contender are printed once per case below the table, because the
point of the lesson (and of seed 000) is that tetrahedra make more triangles than cubes.
"""

from __future__ import annotations

import datasets_gen
from benchmarks.runner import case
from volvis_edu import marching_cubes, marching_tetrahedra

GRID = {"tiny": 12, "small": 128, "full": 192}

VOLUMES = {
    "sphere": (lambda n: datasets_gen.sphere(size=n), 0.0),
    "smooth_noise": (lambda n: datasets_gen.smooth_noise(size=n, seed=0), 0.0),
}


def _triangles(result) -> int:
    return int(result.n_faces if hasattr(result, "n_faces") else result.n_cells)


def contenders(vol, iso):
    """Name -> zero-argument callable returning the surface (None when the peer is missing), ours first."""
    out = {
        "volvis_edu tetrahedra 6-split": lambda: marching_tetrahedra(vol, iso, split=6, normals=False),
        "volvis_edu tetrahedra 5-split": lambda: marching_tetrahedra(vol, iso, split=5, normals=False),
        "volvis_edu tetrahedra 6, normals": lambda: marching_tetrahedra(vol, iso, split=6),
        "volvis_edu marching_cubes": lambda: marching_cubes(vol, iso, normals=False),
    }
    try:
        from volvis_edu.viz import to_pyvista

        grid = to_pyvista(vol, name="f")
    except ImportError:
        out["VTK (pyvista)"] = None
        return out
    tets = {}

    def pre_triangulated():
        if "grid" not in tets:
            tets["grid"] = grid.triangulate()  # once, outside the timed calls after the warm-up
        return tets["grid"].contour([iso], scalars="f")

    out["VTK triangulate + contour"] = lambda: grid.triangulate().contour([iso], scalars="f")
    out["VTK contour of tetrahedra"] = pre_triangulated
    return out


def _register(name):
    make, iso = VOLUMES[name]

    @case(f"tetra-{name}", f"marching tetrahedra of {name.replace('_', ' ')} at iso {iso}")
    def _case(size):
        n = GRID[size]
        vol = make(n)
        named = contenders(vol, iso)
        counts = {k: _triangles(fn()) for k, fn in named.items() if fn is not None and "normals" not in k}
        print(f"triangles, {name} {n}^3: " + ", ".join(f"{k}: {v:,}" for k, v in counts.items()))
        return f"{n}^3 float32", named

    return _case


for _name in VOLUMES:
    _register(_name)
