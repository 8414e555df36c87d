"""Shading a volume sample as if it were a bit of surface (Blinn-Phong).

Unshaded emission-absorption images look like glowing fog: nothing tells the eye which way a
boundary faces. Shading borrows the surface normal from the field: the gradient is perpendicular
to the level surfaces, and for data that is *dense inside* (CT: bone is brighter than air) it
points inward, so the outward normal is ``n = -grad f / |grad f|``. Then, with ``l`` the unit
vector toward the light, ``v`` toward the eye and ``h = (l + v) / |l + v|`` halfway between::

    colour' = colour * (ambient + diffuse * max(n . l, 0)) + specular * max(n . h, 0) ** shininess

(Lambert's law for the diffuse part, Blinn's half-vector for the highlight, which is white).
Where the gradient vanishes there is no normal; such samples are lit as if they faced the light,
without a highlight, so homogeneous regions keep their classified colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_lighting, as_points, as_unit_vector, vector_length

__all__ = ["Lighting", "blinn_phong"]


@dataclass(frozen=True, kw_only=True)
class Lighting:
    """The light and the Blinn-Phong coefficients of shaded volume rendering, as one value.

    :func:`~volvis_edu.render` takes it as ``lighting=`` (with ``mode="shaded"``), and
    :func:`volvis_edu.viz.to_pyvista` puts the same coefficients on a VTK volume property, so
    the two pictures can be compared. Keyword arguments only (five numbers in a row are easy to
    misplace); frozen: change a copy with :func:`dataclasses.replace`.

    Parameters
    ----------
    direction : sequence of 3 floats, optional
        Direction from the scene toward the light, in world coordinates (any length > 0;
        stored as a unit vector). Default None: a headlight, from the eye.
    ambient, diffuse, specular : float, optional
        The coefficients of the ambient, Lambert and highlight terms, each in [0, 1] (VTK's
        range). Defaults 0.25, 0.75, 0.3.
    shininess : float, optional
        The highlight's exponent, >= 0 (VTK's specular power). Default 16.

    Examples
    --------
    >>> from dataclasses import replace
    >>> side = Lighting(direction=(2, 0, 0), specular=0.0)
    >>> side.direction, side.ambient, replace(side, specular=0.5).specular
    ((1.0, 0.0, 0.0), 0.25, 0.5)
    >>> Lighting(diffuse=1.5)
    Traceback (most recent call last):
    ...
    ValueError: diffuse must be <= 1, got 1.5
    """

    direction: tuple[float, float, float] | None = None
    ambient: float = 0.25
    diffuse: float = 0.75
    specular: float = 0.3
    shininess: float = 16.0

    def __post_init__(self) -> None:
        # Checked here, once: every renderer that takes a Lighting can trust its fields.
        ka, kd, ks, shininess = as_lighting(self.ambient, self.diffuse, self.specular, self.shininess)
        for name, value in (("ambient", ka), ("diffuse", kd), ("specular", ks), ("shininess", shininess)):
            object.__setattr__(self, name, value)
        if self.direction is not None:
            d = as_unit_vector(self.direction, "direction")
            object.__setattr__(self, "direction", (float(d[0]), float(d[1]), float(d[2])))


def blinn_phong(colors, gradients, light, view, *, ambient=0.25, diffuse=0.75, specular=0.3, shininess=16.0):
    """Shade colours with the Blinn-Phong model, the normal being ``-gradient / |gradient|``.

    Parameters
    ----------
    colors : array_like, shape (..., 3)
        Classified colours (not premultiplied).
    gradients : array_like, shape (..., 3)
        The field's gradient at the samples (world units).
    light, view : array_like, shape (3,) or (..., 3)
        Directions from the sample toward the light and toward the eye (any length > 0).
    ambient, diffuse, specular, shininess : float, optional
        Lighting coefficients: the first three in [0, 1], shininess >= 0.

    Returns
    -------
    ndarray, shape (..., 3)
        The shaded colours (not clipped to [0, 1]).

    Examples
    --------
    A sample on a surface that faces the viewer (the field grows away from it), light from the eye:

    >>> blinn_phong([1.0, 0.5, 0.0], [0, 0, 2.0], light=[0, 0, -1], view=[0, 0, -1]).tolist()
    [1.3, 0.8, 0.3]
    """
    ka, kd, ks, shininess = as_lighting(ambient, diffuse, specular, shininess)
    c = _real(colors, "colors")
    g = _real(gradients, "gradients")
    if c.shape[-1:] != (3,) or g.shape[-1:] != (3,):
        raise ValueError(f"colors and gradients must have shape (..., 3), got {c.shape} and {g.shape}")
    l = as_unit_vector(light, "light", batch=True)
    v = as_unit_vector(view, "view", batch=True)
    halfway = l + v
    h_norm = np.linalg.norm(halfway, axis=-1, keepdims=True)
    # Light exactly behind the sample as seen from the eye: no half vector, no highlight.
    halfway = np.divide(halfway, h_norm, out=np.zeros_like(halfway), where=h_norm > 0)
    g_norm = vector_length(g)[..., None]  # without overflow: a 1e200 gradient still has a direction
    has_normal = g_norm > 0
    normal = np.divide(-g, g_norm, out=np.zeros_like(g), where=has_normal)
    n_dot_l = np.where(has_normal, np.sum(normal * l, axis=-1, keepdims=True), 1.0)
    n_dot_h = np.sum(normal * halfway, axis=-1, keepdims=True)
    diffuse_term = ka + kd * np.maximum(n_dot_l, 0.0)
    lit_side = has_normal & (n_dot_h > 0)
    specular_term = np.where(lit_side, ks * np.where(lit_side, n_dot_h, 1.0) ** shininess, 0.0)
    return c * diffuse_term + specular_term


def _real(values, name: str) -> np.ndarray:
    arr, lead = as_points(values, 3, name)
    return arr.reshape(*lead, 3)
