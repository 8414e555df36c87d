"""Viz helpers: conversions to pyvista, the backend choice, and an offscreen isosurface picture."""

import numpy as np
import pytest

import datasets_gen
from volvis_edu import Volume
from volvis_edu.mesh import Mesh
from volvis_edu.viz import choose_backend, show_slice, to_pyvista


def test_volume_to_pyvista_keeps_the_index_convention():
    data = np.arange(2 * 3 * 4, dtype=float).reshape(2, 3, 4)
    grid = to_pyvista(Volume(data, origin=(1, 2, 3), spacing=(0.5, 1, 2)))
    assert grid.dimensions == (2, 3, 4) and grid.origin == (1, 2, 3)
    # the VTK point nearest world (1.5, 4, 5) carries data[1, 2, 1]
    pid = grid.find_closest_point((1.5, 4.0, 5.0))
    assert grid.point_data["values"][pid] == data[1, 2, 1]


def test_2d_field_becomes_a_flat_image():
    grid = to_pyvista(np.zeros((4, 5)))
    assert grid.dimensions == (4, 5, 1)


def test_mesh_normals_become_the_active_normals():
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    poly = to_pyvista((verts, np.array([[0, 1, 2]]), normals))
    assert poly.point_data.active_normals is not None
    assert np.allclose(poly.point_data.active_normals, normals)
    with pytest.raises(ValueError, match="normals"):
        to_pyvista((verts, np.array([[0, 1, 2]]), normals[:2]))


def test_mesh_to_pyvista_and_bad_meshes():
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    poly = to_pyvista((verts, np.array([[0, 1, 2]])))
    assert poly.n_cells == 1 and poly.n_points == 3
    with pytest.raises(ValueError, match="faces refer to vertices that do not exist"):
        to_pyvista((verts, np.array([[0, 1, 3]])))
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\)"):
        to_pyvista((verts[:, :2], np.array([[0, 1, 2]])))


def test_backend_choice(monkeypatch):
    monkeypatch.setenv("VOLVIS_EDU_PV_BACKEND", "client")
    assert choose_backend() == "client"
    monkeypatch.delenv("VOLVIS_EDU_PV_BACKEND")
    monkeypatch.setenv("CI", "true")
    assert choose_backend() == "static"
    for name in ("CI", "PYTEST_CURRENT_TEST", "VOLVIS_EDU_HEADLESS"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("JPY_SESSION_NAME", "lesson.ipynb")
    assert choose_backend() == "trame"


def test_isosurface_renders_offscreen_and_is_not_blank(tmp_path):
    import pyvista as pv

    grid = to_pyvista(datasets_gen.sphere(size=32))
    surface = grid.contour([0.0])
    plotter = pv.Plotter(off_screen=True, window_size=(200, 160))
    plotter.set_background("white")
    plotter.add_mesh(surface, color="tomato")
    path = tmp_path / "sphere.png"
    image = plotter.screenshot(str(path))
    plotter.close()
    assert path.exists() and image.shape[:2] == (160, 200)
    coloured = np.abs(image[..., :3].astype(int) - 255).sum(axis=-1) > 30
    assert 0.1 < coloured.mean() < 0.9, f"{coloured.mean():.2f} of the picture is not background"
    assert image[80, 100, 0] > image[80, 100, 2]  # the sphere (red) sits in the middle


def test_show_slice_labels_and_errors():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vol = datasets_gen.sphere(size=9)
    image = show_slice(vol, "y", 4)
    ax = image.axes
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "z" and "y = " in ax.get_title()
    assert len(ax.figure.axes) == 2  # the colour bar
    left, _right, _, _ = image.get_extent()
    assert np.isclose(left, vol.bounds[0][0] - vol.spacing[0] / 2)
    plt.close("all")
    with pytest.raises(ValueError, match="axis must be one of"):
        show_slice(vol, "w")
    with pytest.raises(ValueError, match="index must be in"):
        show_slice(vol, "z", 99)


def test_open_edge_lines_draws_the_holes_and_not_the_cut_at_the_box():
    from volvis_edu.viz.lessons import open_edge_lines

    box = Volume(np.zeros((3, 3, 3)))  # bounds [0, 2]^3
    # one triangle floating inside the box: its three edges are a hole's rim
    inside = Mesh(np.array([[0.5, 0.5, 1.0], [1.5, 0.5, 1.0], [0.5, 1.5, 1.0]]), np.array([[0, 1, 2]]))
    lines = open_edge_lines(inside, box)
    assert lines.n_lines == 3
    # the same triangle lying in the box's face z = 0: where the volume cut the surface, no hole
    on_face = Mesh(np.array([[0.5, 0.5, 0.0], [1.5, 0.5, 0.0], [0.5, 1.5, 0.0]]), np.array([[0, 1, 2]]))
    assert open_edge_lines(on_face, box) is None


def test_tissue_tf_is_a_plateau_per_tissue_and_air_is_clear():
    from volvis_edu.viz.lessons import hex_to_rgb, tissue_tf

    tissues = {"air": (0, 10), "bone": (100, 200)}
    tf = tissue_tf({"bone": 0.5}, {"bone": "#ff0000"}, tissues=tissues)
    assert tf.opacity(np.array([5.0, 150.0]))[1] == 0.5 and tf.opacity(np.array([5.0]))[0] == 0.0
    np.testing.assert_allclose(tf.color(np.array([150.0]))[0], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="color"):
        hex_to_rgb("red")


def _recording_display(monkeypatch) -> list:
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", shown.append)
    monkeypatch.setattr(IPython.display, "clear_output", lambda wait=False: None)
    return shown


def test_live_view_redraws_one_plotter_with_its_actors_replaced_by_name(monkeypatch):
    import pyvista as pv

    from volvis_edu.viz.lessons import LiveView

    shown = _recording_display(monkeypatch)
    plotter = pv.Plotter(off_screen=True, window_size=(80, 60))
    window = plotter.render_window
    view = LiveView(plotter, backend="static")
    plotter.camera_position = [(0, -6, 0), (0, 0, 0), (0, 0, 1)]
    view.mesh("ball", pv.Sphere(radius=0.3), color="red")
    view.text("caption", "small")
    view.refresh()
    view.mesh("ball", pv.Sphere(radius=1.5), color="red")  # replaces the small one
    view.text("caption", "large")
    view.refresh()
    assert sorted(plotter.actors) == ["ball", "caption"]
    assert view.plotter.render_window is window  # the same window: no new plotter
    small, large = ((np.asarray(p)[..., 0] > 150) & (np.asarray(p)[..., 1] < 80) for p in shown)  # red pixels
    assert large.sum() > 4 * small.sum() > 0, "the second picture must show the new, larger ball"
    view.mesh("ball", None)  # and an absent mesh removes its actor (VTK cannot draw an empty one)
    view.mesh("ball", pv.PolyData())
    assert sorted(plotter.actors) == ["caption"]
    plotter.close()


def test_live_view_shows_an_interactive_view_once_then_renders_it(monkeypatch):
    import pyvista as pv

    from volvis_edu.viz.lessons import LiveView

    shown = _recording_display(monkeypatch)

    class Recorder(pv.Plotter):  # a trame view needs a browser: record what LiveView asks
        calls: list = []  # noqa: RUF012

        def show(self, **kwargs):
            self.calls.append(("show", kwargs.get("jupyter_backend"), kwargs.get("return_viewer")))
            return "the trame widget"

        def render(self):
            self.calls.append(("render",))

    plotter = Recorder(off_screen=True)
    plotter.calls.clear()  # the constructor renders once, setting the window size
    view = LiveView(plotter, backend="trame")
    for radius in (0.5, 1.0, 1.5):
        view.mesh("ball", pv.Sphere(radius=radius))
        view.refresh()
    assert plotter.calls == [("show", "trame", True), ("render",), ("render",)]
    assert shown == ["the trame widget"]
    plotter.close()
    with pytest.raises(TypeError, match=r"plotter must be a pyvista\.Plotter"):
        LiveView("plotter")
