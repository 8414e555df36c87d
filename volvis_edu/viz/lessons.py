"""Helpers that several lesson notebooks share, written once here instead of in each notebook.

- :func:`timed`: a call's value and its wall-clock time (lessons 00, 08).
- :func:`best_view`: a viewing angle for a cell's triangles (lessons 04, 05).
- :func:`open_edge_lines`: a mesh's holes as lines to draw in pyvista (lessons 05, 06).
- :func:`hex_to_rgb`, :func:`tissue_tf`: the head phantom's tissue transfer function (lessons 10, 11).
- :class:`LiveView`: one 3D view that a widget callback redraws in place (lessons 04, 07).
"""

from __future__ import annotations

import time

import numpy as np

from ..cubes import table as T
from ..mesh import boundary_edges
from ..rendering.transfer import TransferFunction
from .backend import prepare_environment

__all__ = ["LiveView", "best_view", "hex_to_rgb", "open_edge_lines", "timed", "tissue_tf"]


def timed(fn, *args, warmup: bool = False, **kwargs):
    """``(fn(*args, **kwargs), seconds)``: the value and how long the call took.

    With ``warmup=True`` the function is called once first, untimed, so that a Numba kernel's
    compilation on its first call is left out of the time.

    Examples
    --------
    >>> value, seconds = timed(sum, [1, 2, 3])
    >>> value, seconds >= 0
    (6, True)
    """
    if warmup:
        fn(*args, **kwargs)
    start = time.perf_counter()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - start


def best_view(triangles) -> tuple[int, int]:
    """``(elevation, azimuth)`` in degrees from which no triangle of a cell is seen edge-on, as far as possible.

    ``triangles`` are triples of edge numbers (vertices at the edges' midpoints, as the lessons'
    cell pictures draw them); triangles using the cell's centre vertex are ignored.

    Examples
    --------
    >>> best_view([(0, 1, 2)])  # one triangle on the midpoints of edges e0, e1 and e2
    (34, -75)
    """
    mid = np.array([(T.CORNERS[a] + T.CORNERS[b]) / 2 for a, b in T.EDGES], dtype=float)
    normals = [np.cross(mid[t[1]] - mid[t[0]], mid[t[2]] - mid[t[0]]) for t in triangles if T.CENTRE not in t]
    normals = [n / np.linalg.norm(n) for n in normals]
    best, score = (26, -38), -1.0
    for elev in (18, 26, 34):
        for azim in range(-75, -10, 5):
            e, a = np.radians(elev), np.radians(azim)
            eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
            s = min((abs(n @ eye) for n in normals), default=1.0)
            if s > score + 1e-9:
                best, score = (elev, azim), s
    return best


def open_edge_lines(mesh, box, *, tol: float = 1e-5):
    """The boundary edges of ``mesh`` that do not lie on a face of ``box``: the holes' rims.

    Returns a ``pyvista.PolyData`` of lines to draw, or None when the mesh has no such edge.
    ``box`` is anything with ``bounds`` ((x0, x1), (y0, y1), (z0, z1)), e.g. the
    :class:`~volvis_edu.Volume` the mesh came from; an edge on the box is where the volume cut
    the surface, not a hole.
    """
    edges = boundary_edges(mesh.faces)
    bounds = np.asarray(box.bounds, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    p = mesh.vertices[edges[:, 0]].astype(float)
    q = mesh.vertices[edges[:, 1]].astype(float)
    # an edge lies on a face of the box when both its ends are on the same face plane
    on_lo = (np.abs(p - lo) < tol) & (np.abs(q - lo) < tol)
    on_hi = (np.abs(p - hi) < tol) & (np.abs(q - hi) < tol)
    inside = edges[~(on_lo | on_hi).any(axis=1)]
    if not len(inside):
        return None
    prepare_environment()
    import pyvista as pv

    lines = np.hstack([np.full((len(inside), 1), 2), inside]).ravel()
    return pv.PolyData(np.asarray(mesh.vertices), lines=lines)


def hex_to_rgb(color: str) -> list[float]:
    """``"#rrggbb"`` -> ``[r, g, b]`` in [0, 1].

    Examples
    --------
    >>> hex_to_rgb("#ff8000")
    [1.0, 0.5019607843137255, 0.0]
    """
    if not (isinstance(color, str) and len(color) == 7 and color[0] == "#"):
        raise ValueError(f"color must be a string '#rrggbb', got {color!r}")
    return [int(color[i : i + 2], 16) / 255 for i in (1, 3, 5)]


def tissue_tf(alphas, colors, gradient_opacity=None, *, tissues=None) -> TransferFunction:
    """The tissue transfer function of lessons 10 and 11: a plateau per tissue over its value range.

    Parameters
    ----------
    alphas : dict
        Opacity per tissue name (every tissue but air).
    colors : dict
        ``"#rrggbb"`` colour per tissue name.
    gradient_opacity : optional
        Passed to :class:`~volvis_edu.TransferFunction`.
    tissues : dict, optional
        Tissue name -> (low, high) value range; default ``datasets_gen.TISSUES`` (the head
        phantom's). Air is transparent and black.
    """
    if tissues is None:
        from datasets_gen import TISSUES as tissues
    opacity, color = [(0, 0.0), (tissues["air"][1], 0.0)], [(0, 0, 0, 0)]
    for name, (lo, hi) in tissues.items():
        if name == "air":
            continue
        opacity += [(lo, alphas[name]), (hi, alphas[name])]
        color += [(lo, *hex_to_rgb(colors[name])), (hi, *hex_to_rgb(colors[name]))]
    return TransferFunction(opacity, color, gradient_opacity=gradient_opacity)


class LiveView:
    """One pyvista plotter that a widget callback redraws in place, built and shown once.

    A callback that makes a new plotter on every slider move makes, with the trame backend, a
    new server view and websocket each time: JupyterLab logs the old one's closing, the picture
    flickers and now and then the new view loses its connection. Here the callback only replaces
    named actors (:meth:`mesh`, :meth:`text`) and calls :meth:`refresh`, which draws the one view
    once per move.

    Parameters
    ----------
    plotter : pyvista.Plotter
        A plotter not shown yet. Add what never changes (labels, the camera) to it directly.
    backend : str, optional
        The Jupyter backend; default pyvista's current one (see
        :func:`~volvis_edu.viz.setup_notebook`). With ``"static"`` (headless runs) each refresh
        shows a new picture; with any other the view is shown once and re-rendered.

    Attributes
    ----------
    output : ipywidgets.Output
        Where the view appears: display it once, e.g. in a ``VBox`` under the sliders.

    Examples
    --------
    >>> import pyvista as pv
    >>> view = LiveView(pv.Plotter(off_screen=True), backend="static")
    >>> view.mesh("ball", pv.Sphere(radius=0.5), color="crimson")
    >>> view.mesh("ball", pv.Sphere(radius=0.8), color="crimson")  # replaces it
    >>> list(view.plotter.actors)
    ['ball']
    """

    def __init__(self, plotter, *, backend: str | None = None):
        prepare_environment()
        import ipywidgets
        import pyvista as pv

        if not isinstance(plotter, pv.BasePlotter):
            raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
        if backend is not None and not isinstance(backend, str):
            raise TypeError(f"backend must be a str such as 'static' or 'trame', got {backend!r}")
        self.plotter = plotter
        self.backend = backend or pv.global_theme.jupyter_backend
        self.output = ipywidgets.Output()
        self._shown = False

    def mesh(self, name: str, mesh, **options) -> None:
        """Add the actor ``name`` showing ``mesh``, or replace the one of that name.

        ``mesh`` None, or with no points, removes the actor (VTK cannot draw an empty mesh).
        ``options`` go to ``plotter.add_mesh``. Nothing is drawn until :meth:`refresh`.
        """
        if mesh is None or mesh.n_points == 0:
            # pyvista's deprecation wrapper types the bound method as unbound (first argument a plotter)
            self.plotter.remove_actor(name, reset_camera=False, render=False)  # type: ignore[arg-type]
            return
        # render=False: a trame view would otherwise be pushed once per actor, in mid-change
        self.plotter.add_mesh(mesh, name=name, reset_camera=False, render=False, **options)

    def text(self, name: str, text: str, **options) -> None:
        """Add or replace the text ``name`` (``options`` go to ``plotter.add_text``)."""
        self.plotter.add_text(text, name=name, render=False, **options)

    def refresh(self) -> None:
        """Draw the view as it now is: the first call shows it in :attr:`output`, later ones redraw it."""
        from IPython.display import clear_output, display

        if self.backend == "static":
            import PIL.Image

            self.plotter.render()  # a screenshot renders by itself only the first time
            pixels = self.plotter.screenshot(return_img=True)
            assert pixels is not None  # return_img=True always returns the image
            picture = PIL.Image.fromarray(pixels)
            with self.output:
                clear_output(wait=True)
                display(picture)
        elif not self._shown:
            widget = self.plotter.show(jupyter_backend=self.backend, return_viewer=True)
            with self.output:
                display(widget)
        else:
            # the trame view is registered as a render callback: this pushes the new frame
            self.plotter.render()
        self._shown = True
