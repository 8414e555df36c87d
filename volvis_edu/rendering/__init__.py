"""Direct volume rendering: transfer functions, compositing, cameras and a ray caster.

- :class:`TransferFunction` — piecewise-linear value -> colour and opacity (+ gradient opacity),
  as lookup tables; converts to VTK/pyvista.
- :class:`Camera` — orthographic or perspective, VTK's parameters; one ray per pixel.
- :class:`Lighting` — the light and Blinn-Phong coefficients of ``render(mode="shaded")``.
- :func:`render` — ray casting (composite, shaded, MIP) into an (h, w, 4) RGBA array.

The pieces live in modules named for what they are: ``transfer``, ``compositing`` (one ray,
front to back and back to front, opacity correction), ``shading`` (Blinn-Phong), ``camera``,
``raycast`` (the public renderer), ``_raycast_kernels`` (Numba) and ``numpy_raycast`` (the
vectorised NumPy peer).
"""

from .camera import Camera
from .raycast import render
from .shading import Lighting
from .transfer import TransferFunction

__all__ = ["Camera", "Lighting", "TransferFunction", "render"]
