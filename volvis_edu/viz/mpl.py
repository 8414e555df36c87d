"""Matplotlib helpers for slices and colour bars."""

from __future__ import annotations

import numpy as np

from .._validate import as_choice
from ..fields import as_volume

_AXES = "xyz"


def show_slice(
    volume,
    axis: str | int = "z",
    index: int | None = None,
    *,
    ax=None,
    cmap="viridis",
    vmin=None,
    vmax=None,
    colorbar: bool = True,
    title: str | None = None,
    label: str = "value",
):
    """Draw an axis-aligned slice of a 3D volume (or a whole 2D field) in world coordinates.

    The picture is oriented as a student expects: first in-plane axis to the right, second up,
    axes labelled with their names, a colour bar saying what the colours mean.

    Returns the matplotlib ``AxesImage``.
    """
    import matplotlib.pyplot as plt

    vol = as_volume(volume)
    if vol.ndim == 2:
        plane, (a, b) = vol.data, (0, 1)
        where = ""
    else:
        if isinstance(axis, str):
            axis = _AXES.index(as_choice(axis, tuple(_AXES), "axis"))
        elif axis not in (0, 1, 2):
            raise ValueError(f"axis must be 'x', 'y', 'z' or 0, 1, 2, got {axis!r}")
        n = vol.shape[axis]
        index = n // 2 if index is None else index
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"index must be an integer, got {type(index).__name__}")
        if not 0 <= index < n:
            raise ValueError(f"index must be in [0, {n - 1}] along axis {_AXES[axis]}, got {index}")
        plane = np.take(vol.data, index, axis=axis)
        a, b = [d for d in range(3) if d != axis]
        where = f"{_AXES[axis]} = {vol.origin[axis] + index * vol.spacing[axis]:.3g}"
    (a0, a1), (b0, b1) = vol.bounds[a], vol.bounds[b]
    # Each pixel is one sample, centred on the sample's position: the image reaches half a
    # spacing beyond the first and last samples.
    ha, hb = vol.spacing[a] / 2, vol.spacing[b] / 2
    a0, a1, b0, b1 = a0 - ha, a1 + ha, b0 - hb, b1 + hb
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4))
    image = ax.imshow(
        plane.T,
        origin="lower",
        extent=(a0, a1, b0, b1),
        cmap=cmap,
        vmin=vmin,
        vmax=vmax,
        interpolation="nearest",
    )
    ax.set_xlabel(_AXES[a])
    ax.set_ylabel(_AXES[b])
    ax.set_title(title if title is not None else (f"slice {where}" if where else "field"))
    if colorbar:
        ax.figure.colorbar(image, ax=ax, label=label, shrink=0.85)
    return image
