"""Signed distance fields: fast marching against scikit-fmm and SciPy's exact distance transform.

Speed and accuracy side by side, on the same inputs in the same run. The shapes are given as a
level-set function phi whose exact signed distance is known: in 2D a circle, the union of two
overlapping circles and a rectangle; in 3D a sphere, the union of two overlapping spheres and a
box (the issue's three: smooth, a concave crease where two spheres meet, corners and edges).
phi is the exact distance for the ball and the box, ``min(d1, d2)`` for a union (exact outside,
not inside: the march has to fix the inside). Sizes tiny (the smoke test), small (1024^2,
128^3) and full (2048^2, 192^3).

One case per shape and order, so that "vs ours" compares the same order:
``distance2d-circle-o1`` (ours vs ``skfmm.distance(order=1)``), ``distance2d-circle-o2``,
``distance2d-union-o*``, ``distance2d-rect-o*``, ``distance3d-sphere-o*``,
``distance3d-union-o*``, ``distance3d-box-o*``; ``distance2d-edt`` / ``distance3d-edt`` time our
exact transform against ``scipy.ndimage.distance_transform_edt`` on the mask of the circle /
sphere. ``volvis-edu bench distance3d`` runs every 3D case.

The runner prints the times. Each case prints, when it is set up (outside the timed calls), the
max / mean |error| of its contenders against the analytic distance, in the band |d| < 5h and
over the whole grid, side by side, with the ratio ours / theirs (<= 1: our error is no larger).
The EDT rows are signed (outside minus inside) and shifted by h/2 (the boundary halfway between
samples): what a sample-centre transform of a mask can reach.
"""

from __future__ import annotations

import functools
import sys

import numpy as np

from benchmarks.runner import case
from volvis_edu.distance import exact_distance_transform, signed_distance

SIZES_2D = {"tiny": 64, "small": 1024, "full": 2048}
SIZES_3D = {"tiny": 24, "small": 128, "full": 192}
# Centres off the grid's symmetry, so that no sample sits on a special spot.
BALL = ((0.013, -0.021, 0.007), 0.6)
UNION = (((-0.25, 0.02, 0.01), 0.45), ((0.3, 0.05, -0.02), 0.35))
BOX = ((0.02, -0.03, 0.01), (0.5, 0.35, 0.4))
MEASURES = ("band max", "band mean", "whole max", "whole mean")


def _ball(G, centre, radius):
    return np.sqrt(sum((g - c) ** 2 for g, c in zip(G, centre, strict=True))) - radius


def _box(G, centre, half):
    """Exact signed distance to an axis-aligned box, corners and edges included."""
    q = [np.abs(g - c) - b for g, c, b in zip(G, centre, half, strict=True)]
    return np.sqrt(sum(np.maximum(qi, 0) ** 2 for qi in q)) + np.minimum(np.maximum.reduce(q), 0)


def _union_exact(G, ball1, ball2):
    """Exact signed distance to the union of two overlapping balls, inside too. The boundary is
    S1 outside B2 plus S2 outside B1: the nearest boundary point is a radial projection if that
    survives, else on the circle (2D: the two points) where the spheres meet."""
    ndim = len(G)
    (c1, r1), (c2, r2) = [(np.asarray(c[:ndim], float), r) for c, r in (ball1, ball2)]
    P = np.stack(G, -1)
    d1, d2 = np.linalg.norm(P - c1, axis=-1), np.linalg.norm(P - c2, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        q1 = c1 + r1 * (P - c1) / d1[..., None]
        q2 = c2 + r2 * (P - c2) / d2[..., None]
    best = np.full(d1.shape, np.inf)
    best = np.where(np.linalg.norm(q1 - c2, axis=-1) >= r2, np.minimum(best, np.abs(d1 - r1)), best)
    best = np.where(np.linalg.norm(q2 - c1, axis=-1) >= r1, np.minimum(best, np.abs(d2 - r2)), best)
    length = np.linalg.norm(c2 - c1)
    axis = (c2 - c1) / length
    a = (length**2 + r1**2 - r2**2) / (2 * length)
    rho = np.sqrt(r1**2 - a**2)
    v = P - (c1 + a * axis)
    z = v @ axis
    w = np.linalg.norm(v - z[..., None] * axis, axis=-1)
    best = np.minimum(best, np.sqrt(z**2 + (w - rho) ** 2))
    return np.where((d1 < r1) | (d2 < r2), -best, best)


SHAPES = {
    # name: (2D label, 3D label, (phi, exact signed distance) from the grid)
    "ball": ("circle", "sphere", lambda G: (_ball(G, BALL[0][: len(G)], BALL[1]),) * 2),
    "union": (
        "two-circle union",
        "two-sphere union",
        lambda G: (
            np.minimum(*[_ball(G, c[: len(G)], r) for c, r in UNION]),
            _union_exact(G, *UNION),
        ),
    ),
    "box": ("rectangle", "box", lambda G: (_box(G, BOX[0][: len(G)], BOX[1][: len(G)]),) * 2),
}


@functools.lru_cache(maxsize=2)
def _input(shape: str, n: int, ndim: int):
    """(phi, exact, h) on n^ndim samples of [-1, 1]^ndim."""
    axis = np.linspace(-1.0, 1.0, n)
    G = np.meshgrid(*[axis] * ndim, indexing="ij")
    phi, exact = SHAPES[shape][2](G)
    return phi, exact, float(axis[1] - axis[0])


def _edt_signed(edt, inside, h):
    """Signed distance of a mask from ``edt(m)`` = the distance to the nearest True sample of m:
    inside, minus the distance to the nearest outside sample; outside, the distance to the
    nearest inside sample; both moved by h/2 toward the boundary halfway between samples."""
    return np.where(inside, -edt(~inside) + h / 2, edt(inside) - h / 2)


def _fmm(phi, h, order):
    contenders = {
        f"volvis_edu.signed_distance o{order}": lambda: signed_distance(phi, spacing=h, order=order)
    }
    try:
        import skfmm

        contenders[f"scikit-fmm distance o{order}"] = lambda: skfmm.distance(phi, dx=h, order=order)
    except ImportError:
        contenders[f"scikit-fmm distance o{order}"] = None
    return contenders


def _edt(phi, h):
    inside = phi < 0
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


def errors(d: np.ndarray, exact: np.ndarray, h: float) -> dict[str, float]:
    """Max / mean |d - exact| in the band |exact| < 5h and over the whole grid."""
    err = np.abs(d - exact)
    band = np.abs(exact) < 5 * h
    return {
        "band max": float(err[band].max()),
        "band mean": float(err[band].mean()),
        "whole max": float(err.max()),
        "whole mean": float(err.mean()),
    }


def accuracy_table(label: str, exact: np.ndarray, h: float, contenders: dict) -> str:
    """The contenders' errors side by side, and the first one's relative to each other one."""
    measured = {name: errors(fn(), exact, h) for name, fn in contenders.items() if fn is not None}
    names = list(measured)
    lines = [
        f"accuracy, {label} (h = {h:.3g}): |error| in world units; band: |d| < 5h",
        f"  {'':<38}" + "".join(f" {m:>10}" for m in MEASURES),
    ]
    lines += [f"  {name:<38}" + "".join(f" {measured[name][m]:10.3e}" for m in MEASURES) for name in names]
    for other in names[1:]:
        ratios = [measured[names[0]][m] / measured[other][m] for m in MEASURES]
        row = f"ours / {other.split()[0]} (<= 1: no larger)"
        lines.append(f"  {row:<38}" + "".join(f" {r:10.4f}" for r in ratios))
    return "\n".join(lines)


def _make(shape, ndim, size, which):
    n = (SIZES_2D if ndim == 2 else SIZES_3D)[size]
    phi, exact, h = _input(shape, n, ndim)
    name = SHAPES[shape][ndim - 2]
    label = f"{name} {n}^{ndim}" + (" mask" if which == "edt" else "")
    contenders = _edt(phi, h) if which == "edt" else _fmm(phi, h, which)
    # The runner prints only times; the accuracy of the same calls goes to stderr beside them.
    what = label if which == "edt" else f"{label}, order {which}"
    print("\n" + accuracy_table(what, exact, h, contenders) + "\n", file=sys.stderr)
    return label, contenders


def _register(name, shape, ndim, which, what):
    case(name, what)(lambda size: _make(shape, ndim, size, which))


_CASES = {
    2: {"circle": "ball", "union": "union", "rect": "box"},
    3: {"sphere": "ball", "union": "union", "box": "box"},
}
for _ndim, _shapes in _CASES.items():
    for _case, _shape in _shapes.items():
        for _order in (1, 2):
            _register(
                f"distance{_ndim}d-{_case}-o{_order}",
                _shape,
                _ndim,
                _order,
                f"{SHAPES[_shape][_ndim - 2]}: fast marching order {_order} vs scikit-fmm",
            )
_register(
    "distance2d-edt", "ball", 2, "edt", "circle mask: exact EDT vs scipy.ndimage.distance_transform_edt"
)
_register(
    "distance3d-edt", "ball", 3, "edt", "sphere mask: exact EDT vs scipy.ndimage.distance_transform_edt"
)
