"""Where pyvista draws in a notebook: one decision, made here.

- In JupyterLab with a browser: ``trame`` (interactive, rendered by the kernel's VTK and
  streamed; works offline once the wasm download is switched off).
- Headless (tests, CI, nbclient): ``static`` (a PNG in the output), because nobody can look
  at an interactive view and a trame server would only cost time.
- ``VOLVIS_EDU_PV_BACKEND`` overrides both (any backend pyvista knows, e.g. ``client``).
"""

from __future__ import annotations

import os
import tempfile

ENV_BACKEND = "VOLVIS_EDU_PV_BACKEND"
_HEADLESS_MARKERS = ("CI", "PYTEST_CURRENT_TEST", "VOLVIS_EDU_HEADLESS")


def prepare_environment() -> None:
    """Environment settings that must be in place before VTK opens a window.

    - EGL first: VTK otherwise tries X, fails with "bad X server connection" and then falls
      back; with Mesa's EGL this renders offscreen with no display.
    - trame-vtklocal tries to download a wasm bundle from the internet on first use; an
      existing empty folder stops it (the course runs offline).
    """
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    if "VTK_WASM_DIR_OVERRIDE" not in os.environ:
        folder = os.path.join(tempfile.gettempdir(), "volvis-edu-vtk-wasm")
        os.makedirs(folder, exist_ok=True)
        os.environ["VTK_WASM_DIR_OVERRIDE"] = folder


def choose_backend() -> str:
    """The pyvista Jupyter backend to use here (see the module docstring)."""
    forced = os.environ.get(ENV_BACKEND, "").strip()
    if forced:
        return forced
    if any(os.environ.get(name) for name in _HEADLESS_MARKERS):
        return "static"
    # nbclient/papermill runs have no browser attached; JupyterLab sets this for its kernels.
    if os.environ.get("JPY_SESSION_NAME") or os.environ.get("JPY_PARENT_PID"):
        return "trame"
    return "static"


def setup_notebook(backend: str | None = None) -> str:
    """Configure pyvista for this notebook and return the backend chosen.

    Call once at the top of a lesson: ``from volvis_edu.viz import setup_notebook; setup_notebook()``.
    """
    prepare_environment()
    import pyvista as pv

    chosen = backend or choose_backend()
    # The trame Jupyter extension routes views through a server part that fails offline;
    # without it pyvista serves trame views itself and they render in JupyterLab.
    try:
        pv.global_theme.trame.jupyter_extension_enabled = False
    except AttributeError:
        pass
    if chosen == "static":
        pv.OFF_SCREEN = True
    pv.set_jupyter_backend(chosen)
    return chosen
