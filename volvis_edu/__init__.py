"""volvis-edu: the reference library of an open course on volume visualization.

NumPy in, NumPy out; hot loops in Numba. See the README's API tour.

Technique modules load on first use (``volvis_edu.marching_cubes`` imports the marching cubes
code only when asked for), so ``import volvis_edu`` stays quick.
"""

from importlib import import_module

from .fields import Volume, gradient, trilinear

__version__ = "0.1.0"

# public name -> module that defines it (module names differ from function names on purpose:
# a submodule called like a function would replace that function on the package once imported)
_LAZY = {
    "Mesh": "volvis_edu.mesh",
    "marching_squares": "volvis_edu.squares",
    "marching_cubes": "volvis_edu.cubes",
    "marching_tetrahedra": "volvis_edu.tetrahedra",
    "opaque_cubes": "volvis_edu.cuberille",
    "dividing_cubes": "volvis_edu.dividing",
    "signed_distance": "volvis_edu.distance",
    "TransferFunction": "volvis_edu.rendering",
    "Camera": "volvis_edu.rendering",
    "Lighting": "volvis_edu.rendering",
    "render": "volvis_edu.rendering",
    "render_slices": "volvis_edu.rendering.object_order",
    "splat": "volvis_edu.rendering.object_order",
    "threshold": "volvis_edu.segmentation",
    "label_components": "volvis_edu.segmentation",
    "largest_component": "volvis_edu.segmentation",
    "fill_holes": "volvis_edu.segmentation",
    "binary_erode": "volvis_edu.segmentation",
    "binary_dilate": "volvis_edu.segmentation",
    "binary_open": "volvis_edu.segmentation",
    "binary_close": "volvis_edu.segmentation",
    "smooth_laplacian": "volvis_edu.mesh_cleanup",
    "smooth_taubin": "volvis_edu.mesh_cleanup",
    "decimate": "volvis_edu.mesh_cleanup",
    "connect_contours": "volvis_edu.contour_connect",
    "surface_from_slices": "volvis_edu.contour_connect",
}

__all__ = ["Volume", "gradient", "trilinear", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        try:
            module = import_module(_LAZY[name])
        except ModuleNotFoundError as exc:
            raise AttributeError(f"volvis_edu.{name} is not available yet ({exc})") from exc
        value = getattr(module, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'volvis_edu' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
