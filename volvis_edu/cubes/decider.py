r"""The asymptotic decider (Nielson & Hamann 1991): which way to cut an ambiguous face.

On a face of a cell the trilinear interpolant is bilinear. With corner values ``f00, f10, f01,
f11`` (``fst`` at local coordinates (s, t))::

    f(s, t) = f00 (1-s)(1-t) + f10 s (1-t) + f01 (1-s) t + f11 s t

Its contour lines are hyperbolas whose asymptotes cross at the **saddle point**

    s* = (f00 - f01) / D,   t* = (f00 - f10) / D,   D = f00 + f11 - f10 - f01,

where the value is

    f* = (f00 f11 - f10 f01) / D.

A face is *ambiguous* when the corners above and below the iso-value alternate (above on one
diagonal, below on the other). Then the saddle lies inside the face, and it decides:
if ``f* >= iso`` the two above corners are connected across the face (the contour cuts off
the below corners), otherwise they are kept apart. Both cells that share the face compute the
same numbers from the same four samples, so they always agree: no holes. Ties (``f* == iso``)
join the above corners, as a corner equal to the iso-value counts as above.

With ``a = f00 - iso``, ``b = f10 - iso``, ``c = f01 - iso``, ``d = f11 - iso`` one finds
``f* - iso = (a d - b c) / D``. On an ambiguous face ``D > 0`` when (00, 11) is the above
diagonal and ``D < 0`` when (10, 01) is, so the decision needs no division (:func:`joins_above`). Interior (body) ambiguities are not decided here; see
:mod:`volvis_edu.cubes.extract`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["bilinear_saddle", "is_ambiguous", "joins_above", "saddle_value"]


@njit(cache=True)
def saddle_value(f00, f10, f01, f11):
    """Value of the bilinear interpolant at its saddle point (NaN when it has none, D = 0).

    Examples
    --------
    >>> saddle_value(1.0, -1.0, -1.0, 1.0)  # symmetric: the saddle sits at the centre with value 0
    0.0
    >>> saddle_value(2.0, -1.0, -1.0, 1.0)
    0.2
    """
    d = f00 + f11 - f10 - f01
    if d == 0.0:
        return np.nan
    return (f00 * f11 - f10 * f01) / d


def bilinear_saddle(f00, f10, f01, f11) -> tuple[float, float, float]:
    """Saddle point ``(s*, t*, f*)`` of a face's bilinear interpolant (local coordinates in the face).

    The point may lie outside [0, 1]^2 when the face is not ambiguous; all three are NaN when
    the interpolant has no saddle (``f00 + f11 == f10 + f01``: it is then linear along a direction).

    Examples
    --------
    >>> bilinear_saddle(2.0, -1.0, -1.0, 1.0)
    (0.6, 0.6, 0.2)
    """
    vals = [float(v) for v in (f00, f10, f01, f11)]
    if not all(np.isfinite(vals)):
        raise ValueError("f00, f10, f01, f11 must be finite numbers")
    a, b, c, e = vals
    d = a + e - b - c
    if d == 0.0:
        return (float("nan"),) * 3
    return (a - c) / d, (a - b) / d, float(saddle_value(a, b, c, e))


@njit(cache=True)
def is_ambiguous(f00, f10, f01, f11, iso):
    """True when above (>= iso) and below corners alternate around the face."""
    a00 = f00 >= iso
    a10 = f10 >= iso
    a01 = f01 >= iso
    a11 = f11 >= iso
    return a00 == a11 and a10 == a01 and a00 != a10


@njit(cache=True)
def joins_above(f00, f10, f01, f11, iso):
    """The asymptotic decider on one ambiguous face: are its two above corners connected?

    ``(f00, f10, f01, f11)`` are the face's samples in grid order (corner (0,0), (1,0), (0,1),
    (1,1) of the face). Returns True when the saddle value is >= iso.

    Examples
    --------
    >>> joins_above(2.0, -1.0, -1.0, 1.0, 0.0)  # saddle value 1 / 5 > 0: joined
    True
    >>> joins_above(1.0, -2.0, -1.0, 0.5, 0.0)  # saddle value -1.5 / 4.5 < 0: kept apart
    False
    """
    a = f00 - iso
    b = f10 - iso
    c = f01 - iso
    d = f11 - iso
    det = a * d - b * c  # (f* - iso) * D
    if a >= 0.0:  # the above diagonal is (00, 11): D > 0
        return det >= 0.0
    return det <= 0.0  # the above diagonal is (10, 01): D < 0
