"""Signed distance fields: fast marching against scikit-fmm and SciPy's exact distance transform.

Speed and accuracy side by side, on the same inputs in the same run: a circle (2D) and a sphere
(3D) given as their exact signed distance phi (so the analytic answer is known), sizes tiny (the
smoke test), small (1024^2, 128^3) and full (2048^2, 192^3). One case per order, so that "vs
ours" compares the same order: ``distance2d-o1`` (ours vs ``skfmm.distance(order=1)``),
``distance2d-o2``, ``distance3d-o1``, ``distance3d-o2``; ``distance2d-edt`` / ``distance3d-edt``
time our exact transform against ``scipy.ndimage.distance_transform_edt`` on the mask phi < 0.

The runner prints the times; each case prints, when it is set up (outside the timed calls), the
max / mean error of its contenders against the analytic distance, in the band |d| < 5h and over
the whole grid. The EDT rows are signed (outside minus inside) and shifted by h/2 (the boundary
halfway between samples): what a sample-centre transform of a mask can reach.
"""

from __future__ import annotations

import functools
import sys

import numpy as np

from benchmarks.runner import case
from volvis_edu.distance import exact_distance_transform, signed_distance

SIZES_2D = {"tiny": 64, "small": 1024, "full": 2048}
SIZES_3D = {"tiny": 24, "small": 128, "full": 192}
RADIUS = 0.6
CENTRE = (0.013, -0.021, 0.007)  # off the grid's symmetry, so no sample sits on a special spot


def _ball(n: int, ndim: int):
    axis = np.linspace(-1.0, 1.0, n)
    h = float(axis[1] - axis[0])
    grids = np.meshgrid(*[axis] * ndim, indexing="ij")
    exact = np.sqrt(sum((g - c) ** 2 for g, c in zip(grids, CENTRE, strict=False))) - RADIUS
    return exact, h


def _edt_signed(edt, inside, h):
    """Signed distance of a mask from ``edt(m)`` = the distance to the nearest True sample of m:
    inside, minus the distance to the nearest outside sample; outside, the distance to the
    nearest inside sample; both moved by h/2 toward the boundary halfway between samples."""
    return np.where(inside, -edt(~inside) + h / 2, edt(inside) - h / 2)


@functools.cache
def _input(n: int, ndim: int):
    return _ball(n, ndim)


def _fmm(exact, h, order):
    contenders = {
        f"volvis_edu.signed_distance o{order}": lambda: signed_distance(exact, spacing=h, order=order)
    }
    try:
        import skfmm

        contenders[f"scikit-fmm distance o{order}"] = lambda: skfmm.distance(exact, dx=h, order=order)
    except ImportError:
        contenders[f"scikit-fmm distance o{order}"] = None
    return contenders


def _edt(exact, h):
    inside = exact < 0
    contenders = {
        "volvis_edu.exact_distance_transform": lambda: _edt_signed(
            lambda m: exact_distance_transform(m, spacing=h), inside, h
        )
    }
    try:
        from scipy import ndimage

        contenders["scipy distance_transform_edt"] = lambda: _edt_signed(
            lambda m: ndimage.distance_transform_edt(~m, sampling=h), inside, h
        )
    except ImportError:
        contenders["scipy distance_transform_edt"] = None
    return contenders


def accuracy_table(label: str, exact: np.ndarray, h: float, contenders: dict) -> str:
    """Max / mean |error| against the analytic distance, in the band |d| < 5h and everywhere."""
    band = np.abs(exact) < 5 * h
    lines = [
        f"accuracy, {label} (h = {h:.3g}); errors in world units",
        f"  {'contender':<38} {'band max':>10} {'band mean':>10} {'whole max':>10} {'whole mean':>10}",
    ]
    for name, fn in contenders.items():
        if fn is None:
            continue
        err = np.abs(fn() - exact)
        lines.append(
            f"  {name:<38} {err[band].max():10.2e} {err[band].mean():10.2e} {err.max():10.2e} {err.mean():10.2e}"
        )
    return "\n".join(lines)


def _make(sizes, ndim, size, which):
    n = sizes[size]
    exact, h = _input(n, ndim)
    label = f"{'circle' if ndim == 2 else 'sphere'} {n}^{ndim}"
    contenders = _edt(exact, h) if which == "edt" else _fmm(exact, h, which)
    # The runner prints only times; the accuracy of the same calls goes to stderr beside them.
    print("\n" + accuracy_table(label, exact, h, contenders) + "\n", file=sys.stderr)
    return label, contenders


def _register(name, sizes, ndim, which, what):
    case(name, what)(lambda size: _make(sizes, ndim, size, which))


for _order in (1, 2):
    _register(
        f"distance2d-o{_order}", SIZES_2D, 2, _order, f"circle: fast marching order {_order} vs scikit-fmm"
    )
    _register(
        f"distance3d-o{_order}", SIZES_3D, 3, _order, f"sphere: fast marching order {_order} vs scikit-fmm"
    )
_register(
    "distance2d-edt", SIZES_2D, 2, "edt", "circle mask: exact EDT vs scipy.ndimage.distance_transform_edt"
)
_register(
    "distance3d-edt", SIZES_3D, 3, "edt", "sphere mask: exact EDT vs scipy.ndimage.distance_transform_edt"
)
