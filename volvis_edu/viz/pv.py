"""Conversions from volvis-edu's objects to pyvista (VTK) objects.

Every converter to VTK lives here, so the core never imports VTK: a volume, a mesh, a
:class:`~volvis_edu.Camera` and a :class:`~volvis_edu.TransferFunction` all go through
:func:`to_pyvista` (the last two also have their own functions, below).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_field, as_flag, as_positive
from ..fields import Volume
from ..rendering.camera import Camera
from ..rendering.shading import Lighting
from ..rendering.transfer import TransferFunction
from .backend import prepare_environment


def _mesh_arrays(obj):
    if isinstance(obj, tuple) and len(obj) in (2, 3):
        return obj[0], obj[1], (obj[2] if len(obj) == 3 else None)
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):
        return obj.vertices, obj.faces, getattr(obj, "normals", None)
    return None


def to_pyvista(obj, *, name: str = "values", **options):
    """Convert a volume, a triangle mesh, a camera or a transfer function to pyvista.

    Parameters
    ----------
    obj : Volume, ndarray, mesh, (vertices, faces[, normals]), Camera or TransferFunction
        A :class:`~volvis_edu.Volume` (or a 2D/3D array, taken with origin 0 and spacing 1)
        becomes a ``pyvista.ImageData`` with the samples as point data ``name``. A mesh, i.e. an
        object with ``vertices`` (n, 3) and ``faces`` (m, 3) (and optional ``normals``) or such a
        tuple, becomes a ``pyvista.PolyData``. A :class:`~volvis_edu.Camera` becomes a
        ``pyvista.Camera`` (:func:`camera_to_pyvista`), a :class:`~volvis_edu.TransferFunction`
        a volume property (:func:`transfer_function_to_pyvista`, which takes ``options``).
    name : str, optional
        The point data's name for a volume.
    **options
        Only for a transfer function: ``unit_distance``, ``shade`` and the lighting.

    Examples
    --------
    >>> import numpy as np
    >>> from volvis_edu import Volume
    >>> grid = to_pyvista(Volume(np.arange(24.0).reshape(2, 3, 4), spacing=0.5))
    >>> grid.dimensions, grid.spacing
    ((2, 3, 4), (0.5, 0.5, 0.5))
    """
    if isinstance(obj, TransferFunction):
        return transfer_function_to_pyvista(obj, **options)
    if options:
        raise TypeError(
            f"to_pyvista takes {sorted(options)} only for a TransferFunction, got {type(obj).__name__}"
        )
    if isinstance(obj, Camera):
        return camera_to_pyvista(obj)
    prepare_environment()
    import pyvista as pv

    arrays = _mesh_arrays(obj)
    if arrays is not None:
        vertices, faces, normals = arrays
        vertices = np.asarray(vertices, dtype=np.float32)
        faces = np.asarray(faces)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise ValueError(f"vertices must have shape (n, 3), got {vertices.shape}")
        if faces.ndim != 2 or faces.shape[1] != 3 or faces.dtype.kind not in "iu":
            raise ValueError(
                f"faces must be an integer array of shape (m, 3), got {faces.dtype} {faces.shape}"
            )
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError("faces refer to vertices that do not exist")
        cells = np.hstack([np.full((len(faces), 1), 3, dtype=np.int64), faces.astype(np.int64)])
        poly = pv.PolyData(vertices, cells.ravel())
        if normals is not None:
            normals = np.asarray(normals, dtype=np.float32)
            if normals.shape != vertices.shape:
                raise ValueError(
                    f"normals must have the shape of vertices {vertices.shape}, got {normals.shape}"
                )
            # Active normals: VTK's renderer then shades with the gradient normals (smooth, as the
            # lessons explain) instead of computing its own from the faces.
            poly.point_data.set_array(normals, "Normals")
            poly.point_data.active_normals_name = "Normals"
        return poly

    vol = obj if isinstance(obj, Volume) else Volume(as_field(obj, "obj"))
    data = vol.data
    origin, spacing = vol.origin, vol.spacing
    if vol.ndim == 2:
        data = data[:, :, None]
        origin, spacing = np.append(origin, 0.0), np.append(spacing, 1.0)
    grid = pv.ImageData(dimensions=data.shape, spacing=tuple(spacing), origin=tuple(origin))
    # VTK stores points x-fastest: that is Fortran order of our data[i, j, k] (i = x).
    grid.point_data[name] = data.ravel(order="F")
    return grid


def camera_to_pyvista(camera: Camera):
    """The same view as a ``pyvista.Camera``: ``plotter.camera = camera_to_pyvista(cam)``.

    Call ``plotter.renderer.ResetCameraClippingRange()`` afterwards so VTK's near and far
    planes enclose the scene.
    """
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a volvis_edu.Camera, got {type(camera).__name__}")
    prepare_environment()
    import pyvista as pv

    cam = pv.Camera()
    cam.position = tuple(camera.position)
    cam.focal_point = tuple(camera.focal_point)
    cam.up = tuple(camera.view_up)
    cam.view_angle = camera.view_angle
    cam.parallel_projection = camera.projection == "orthographic"
    cam.parallel_scale = camera.parallel_scale
    return cam


def transfer_function_to_vtk(tf: TransferFunction):
    """The same function as VTK objects: ``(vtkPiecewiseFunction, vtkColorTransferFunction)``.

    Control points are copied exactly; both clamp beyond their ends, and the colour is
    interpolated in RGB (VTK's default would be in another colour space).
    """
    if not isinstance(tf, TransferFunction):
        raise TypeError(f"tf must be a volvis_edu.TransferFunction, got {type(tf).__name__}")
    prepare_environment()
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

    opacity = vtkPiecewiseFunction()
    for value, alpha in tf.opacity_points:
        opacity.AddPoint(float(value), float(alpha))
    opacity.SetClamping(True)
    color = vtkColorTransferFunction()
    color.SetColorSpaceToRGB()
    for value, r, g, b in tf.color_points:
        color.AddRGBPoint(float(value), float(r), float(g), float(b))
    color.SetClamping(True)
    return opacity, color


def transfer_function_to_pyvista(
    tf: TransferFunction,
    *,
    unit_distance: float = 1.0,
    shade: bool = False,
    lighting: Lighting | None = None,
):
    """A ``pyvista.plotting.volume_property.VolumeProperty`` holding ``tf``.

    Give it to a volume added with ``plotter.add_volume``: ``actor.prop = to_pyvista(tf, ...)``.
    It has the opacity and colour functions of :func:`transfer_function_to_vtk`, the gradient
    opacity if there is one, trilinear interpolation, the opacity unit distance and the lighting
    coefficients of ``lighting`` (a :class:`~volvis_edu.Lighting`, as
    :func:`~volvis_edu.rendering.render` takes; default ``Lighting()``). Its direction is the
    scene's, not the property's: a ``Lighting`` with a direction is refused (add a
    ``pyvista.Light`` to the plotter instead).

    Examples
    --------
    >>> from volvis_edu import TransferFunction
    >>> prop = to_pyvista(TransferFunction([(0, 0.0), (1, 1.0)]), unit_distance=0.5)
    >>> round(prop.GetScalarOpacityUnitDistance(), 3), prop.GetScalarOpacity().GetSize()
    (0.5, 2)
    """
    if lighting is None:
        lighting = Lighting()
    elif not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a volvis_edu.Lighting, got {type(lighting).__name__}")
    if lighting.direction is not None:
        raise ValueError(
            f"lighting: a volume property has no light direction (got {lighting.direction}); "
            "add a pyvista.Light to the plotter and give Lighting(direction=None)"
        )
    unit_distance = as_positive(unit_distance, "unit_distance")
    opacity, color = transfer_function_to_vtk(tf)
    from pyvista.plotting.volume_property import VolumeProperty
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    prop = VolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(color)
    if tf.gradient_points is not None:
        gradient = vtkPiecewiseFunction()
        for g, factor in tf.gradient_points:
            gradient.AddPoint(float(g), float(factor))
        gradient.SetClamping(True)
        prop.SetGradientOpacity(gradient)
    prop.SetInterpolationTypeToLinear()
    prop.SetScalarOpacityUnitDistance(float(unit_distance))
    prop.SetShade(as_flag(shade, "shade"))
    prop.SetAmbient(lighting.ambient)
    prop.SetDiffuse(lighting.diffuse)
    prop.SetSpecular(lighting.specular)
    prop.SetSpecularPower(lighting.shininess)
    return prop
