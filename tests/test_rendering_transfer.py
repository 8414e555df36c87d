"""Transfer functions: piecewise-linear evaluation, lookup tables, VTK conversion, bad input."""

import numpy as np
import pytest

from volvis_edu import Lighting, TransferFunction
from volvis_edu.viz import to_pyvista, transfer_function_to_vtk


def test_values_between_control_points_are_linear_and_ends_are_clamped():
    tf = TransferFunction([(10, 0.0), (20, 0.8), (40, 0.2)], [(10, 1, 0, 0), (40, 0, 0, 1)])
    # by hand: halfway from 10 to 20 -> 0.4; a quarter from 20 to 40 -> 0.8 - 0.25 * 0.6 = 0.65
    assert tf.opacity([15, 25]).tolist() == pytest.approx([0.4, 0.65])
    assert tf.opacity([-100, 1000]).tolist() == [0.0, 0.2]  # clamped to the end values
    assert np.allclose(tf.color([25]), [[0.5, 0.0, 0.5]])  # halfway from 10 to 40
    rgba = tf(np.array([[15.0, 40.0]]))
    assert rgba.shape == (1, 2, 4)
    assert rgba[0, 1].tolist() == pytest.approx([0.0, 0.0, 1.0, 0.2])


def test_a_single_colour_and_the_default_white():
    assert TransferFunction([(0, 0.5)], (0.2, 0.3, 0.4)).color([7.0]).tolist() == [[0.2, 0.3, 0.4]]
    assert TransferFunction([(0, 0.0), (1, 1.0)]).color([0.5]).tolist() == [[1.0, 1.0, 1.0]]


def test_the_lookup_table_samples_the_function_and_interpolates_it():
    tf = TransferFunction([(0, 0.0), (3, 1.0), (10, 0.3)], [(0, 0, 0, 0), (10, 1, 0.5, 0.25)], table_size=11)
    assert tf.range == (0.0, 10.0)
    nodes = tf.table_values()
    assert nodes.tolist() == list(range(11))
    assert np.allclose(tf.table(), tf(nodes))
    # between nodes the lookup is linear in the table: exact here because every kink is on a node
    x = np.linspace(-2, 12, 57)
    assert np.allclose(tf.lookup(x), tf(x), atol=1e-12)
    # a kink between nodes is smoothed by the table, by less than half the jump in slope times a cell
    coarse = TransferFunction([(0, 0.0), (3.5, 1.0), (10, 0.0)], table_size=11)
    x = np.linspace(0, 10, 401)
    err = np.abs(coarse.lookup(x)[..., 3] - coarse.opacity(x))
    slope_jump = 1 / 3.5 + 1 / 6.5
    assert 0 < err.max() <= 0.5 * slope_jump * 1.0 / 2 + 1e-12


def test_gradient_opacity_factor():
    tf = TransferFunction([(0, 1.0)], gradient_opacity=[(5, 0.0), (15, 1.0)])
    assert tf.gradient_factor([0, 10, 20]).tolist() == [0.0, 0.5, 1.0]
    lo, hi, table = tf.gradient_table()
    assert (lo, hi) == (5.0, 15.0) and table[0] == 0 and table[-1] == 1
    assert TransferFunction([(0, 1.0)]).gradient_factor([3.0]).tolist() == [1.0]
    assert TransferFunction([(0, 1.0)]).gradient_table() is None


def test_the_lecture_ct_transfer_function():
    tf = TransferFunction.ct_example()
    assert tf.opacity([0, 30, 65, 100, 130, 255]).tolist() == pytest.approx([0, 0.2, 0.2, 0.2, 0.5, 1.0])
    red = tf.color([130])[0]
    assert red[0] > 0.8 and red[1] < 0.2 and red[2] < 0.2  # blood is red
    grey = tf.color([255])[0]
    assert grey.min() > 0.8  # bone is grey-white


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"opacity": [(0, 0.5), (0, 0.7)]}, ValueError, "strictly increasing"),
        ({"opacity": [(0, 1.5)]}, ValueError, "[0, 1]"),
        ({"opacity": [0, 1, 2]}, ValueError, "opacity must have shape (k, 2)"),
        ({"opacity": [(0, np.nan)]}, ValueError, "opacity contains non-finite"),
        ({"opacity": "dense"}, TypeError, "opacity must be"),
        ({"opacity": [(0, 1.0)], "color": [(0, 1, 0)]}, ValueError, "color"),
        ({"opacity": [(0, 1.0)], "color": [(0, 2, 0, 0)]}, ValueError, "color"),
        ({"opacity": [(0, 1.0)], "gradient_opacity": [(1, 0.5), (0, 1)]}, ValueError, "gradient_opacity"),
        ({"opacity": [(0, 1.0)], "range": (5, 5)}, ValueError, "range"),
        ({"opacity": [(0, 1.0)], "range": 5}, TypeError, "range"),
        ({"opacity": [(0, 1.0)], "table_size": 1}, ValueError, "table_size"),
        ({"opacity": [(0, 1.0)], "table_size": 2.5}, TypeError, "table_size"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, words):
    with pytest.raises(error, match=None) as info:
        TransferFunction(**kwargs)
    assert words in str(info.value)


def test_vtk_functions_evaluate_like_ours():
    tf = TransferFunction(
        [(0, 0.0), (30, 0.2), (130, 0.5), (255, 1.0)],
        [(0, 0, 0, 0), (100, 0.9, 0.5, 0.4), (255, 1, 1, 1)],
    )
    opacity, color = transfer_function_to_vtk(tf)
    x = np.linspace(-20, 280, 61)
    vtk_alpha = np.array([opacity.GetValue(v) for v in x])
    vtk_rgb = np.array([color.GetColor(v) for v in x])
    assert np.allclose(vtk_alpha, tf.opacity(x), atol=1e-6)
    assert np.allclose(vtk_rgb, tf.color(x), atol=1e-6)


def test_pyvista_property_carries_everything_the_renderer_uses():
    tf = TransferFunction([(0, 0.0), (1, 1.0)], gradient_opacity=[(0, 0.0), (2, 1.0)])
    lit = Lighting(ambient=0.1, diffuse=0.6, specular=0.2, shininess=8)
    prop = to_pyvista(tf, unit_distance=0.25, shade=True, lighting=lit)
    assert prop.GetScalarOpacityUnitDistance() == pytest.approx(0.25)
    assert prop.GetShade() == 1 and prop.GetInterpolationType() == 1  # linear
    assert (
        prop.GetAmbient(),
        prop.GetDiffuse(),
        prop.GetSpecular(),
        prop.GetSpecularPower(),
    ) == pytest.approx((0.1, 0.6, 0.2, 8))
    assert prop.GetGradientOpacity().GetValue(1.0) == pytest.approx(0.5)
    assert prop.GetScalarOpacity().GetValue(0.5) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="unit_distance"):
        to_pyvista(tf, unit_distance=0)
    # the light's direction belongs to the scene (a pyvista.Light), not to the volume's property
    with pytest.raises(ValueError, match=r"^lighting: a volume property has no light direction"):
        to_pyvista(tf, shade=True, lighting=Lighting(direction=(1, 0, 0)))
    with pytest.raises(TypeError, match=r"^lighting must be a volvis_edu.Lighting, got dict"):
        to_pyvista(tf, shade=True, lighting={"ambient": 0.1})


def test_importing_the_renderer_does_not_import_vtk():
    import subprocess
    import sys

    code = (
        "import sys, volvis_edu.rendering as r; r.TransferFunction([(0, 1.0)]); print('vtk' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
