import os

# Headless everywhere: pyvista renders offscreen through EGL, notebooks use the static backend.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("VOLVIS_EDU_PV_BACKEND", "static")

pytest_plugins = ["volvis_edu.grading.pytest_plugin"]
