"""Lesson 08 — the fast marching method and signed distance fields.

The exercises follow the lecture: the naive distance (the O(N x M) baseline), the upwind update
that solves the eikonal equation on one sample, the march itself (known / trial / far with a
heap), and the signed distance of a mask. Each typical mistake below is written the way a
student writes it, so its answer can be recognised and answered with the matching hint.
"""

from __future__ import annotations

import math

import numpy as np

from ... import distance
from ..compare import close
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

_INF = math.inf


def _example():
    from datasets_gen import fmm_example

    return fmm_example()


def _sources(shape, points, values=None):
    initial = np.full(shape, _INF)
    for k, p in enumerate(points):
        initial[p] = 0.0 if values is None else values[k]
    return initial


def _disc_mask(shape, centre, radius):
    i, j = np.indices(shape)
    return np.hypot(i - centre[0], j - centre[1]) < radius


def _random_mask(rng, shape):
    mask = np.zeros(shape, bool)
    for _ in range(int(rng.integers(1, 4))):
        centre = rng.uniform(0.2, 0.8, size=2) * np.array(shape)
        mask |= _disc_mask(shape, centre, rng.uniform(1.5, 0.35 * min(shape)))
    if mask.all() or not mask.any():
        mask[:] = False
        mask[shape[0] // 2, shape[1] // 2] = True
    return mask


def _field_picture(title):
    """yours | reference | yours - reference, for 2D answers."""

    def picture(case, answer, expected):
        import matplotlib.pyplot as plt

        answer = np.asarray(answer, dtype=np.float64)
        expected = np.asarray(expected, dtype=np.float64)
        if answer.shape != expected.shape or answer.ndim != 2:
            return None
        finite = np.isfinite(expected)
        lo, hi = float(expected[finite].min()), float(expected[finite].max())
        diff = np.where(np.isfinite(answer) & finite, answer - expected, np.nan)
        worst = float(np.nanmax(np.abs(diff))) if np.isfinite(diff).any() else 1.0
        fig, axes = plt.subplots(1, 3, figsize=(10, 3.2), constrained_layout=True)
        panels = (
            (answer, "yours", "viridis", lo, hi),
            (expected, "reference", "viridis", lo, hi),
            (diff, "yours - reference", "RdBu_r", -(worst or 1.0), worst or 1.0),
        )
        for ax, (img, name, cmap, vmin, vmax) in zip(axes, panels, strict=True):
            im = ax.imshow(img.T, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax)
            ax.set_title(name)
            ax.set_xlabel("i (x)")
            ax.set_ylabel("j (y)")
            fig.colorbar(im, ax=ax, shrink=0.8)
        fig.suptitle(f"{title}: {case.name}")
        return fig

    return picture


# ---------------------------------------------------------------------------------------------
# 08.naive_distance — for every sample, look at every source
# ---------------------------------------------------------------------------------------------


def _naive_reference(initial, h):
    return distance.brute_force_distance(np.asarray(initial, dtype=np.float64), spacing=float(h))


def _naive_cases():
    ex = _example()
    line = _sources((7, 9), [(3, k) for k in range(2, 7)])
    return [
        Case("the lecture's 5x5 example (0 on the surface, inf elsewhere)", (ex.input_image, 1.0)),
        Case("one source in a corner, h = 0.5", (_sources((6, 8), [(0, 0)]), 0.5)),
        Case("a short line of sources, h = 1", (line, 1.0)),
        Case(
            "two sources with start values 0 and 1.5, h = 0.25",
            (_sources((9, 7), [(1, 1), (7, 5)], [0.0, 1.5]), 0.25),
        ),
    ]


def _naive_hidden(rng):
    cases = []
    for k in range(4):
        shape = tuple(int(n) for n in rng.integers(4, 12, size=2))
        m = int(rng.integers(1, 5))
        flat = rng.choice(shape[0] * shape[1], size=m, replace=False)
        points = [tuple(int(v) for v in np.unravel_index(f, shape)) for f in flat]
        values = [float(v) for v in rng.uniform(0, 2, size=m)]
        cases.append(
            Case(f"random sources {k}", (_sources(shape, points, values), float(rng.uniform(0.2, 2))))
        )
    return cases


_NAIVE_DISTANCE_CORRECT = """
def naive_distance(initial, h):
    initial = np.asarray(initial, float)
    out = np.full(initial.shape, np.inf)
    for i in range(initial.shape[0]):
        for j in range(initial.shape[1]):
            for (si, sj) in np.argwhere(np.isfinite(initial)):
                d = initial[si, sj] + h * math.hypot(i - si, j - sj)
                if d < out[i, j]:
                    out[i, j] = d
    return out
"""

register(
    Exercise(
        id="08.naive_distance",
        function="naive_distance",
        signature="naive_distance(initial, h) -> array of initial.shape",
        points=2,
        summary="for every sample, the minimum over the samples s with a finite start value of "
        "initial[s] + the Euclidean distance to s (grid spacing h)",
        reference=_naive_reference,
        public_cases=_naive_cases,
        hidden_cases=_naive_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "Manhattan",
                variant(
                    _NAIVE_DISTANCE_CORRECT,
                    (
                        "                d = initial[si, sj] + h * math.hypot(i - si, j - sj)\n",
                        "                d = initial[si, sj] + h * (abs(i - si) + abs(j - sj))\n",
                    ),
                ),
                "that is the Manhattan distance |di| + |dj|: the straight line has length "
                "h * sqrt(di^2 + dj^2)",
            ),
            Mistake(
                "no square root",
                variant(
                    _NAIVE_DISTANCE_CORRECT,
                    (
                        "                d = initial[si, sj] + h * math.hypot(i - si, j - sj)\n",
                        "                d = initial[si, sj] + h * h * ((i - si) ** 2 + (j - sj) ** 2)\n",
                    ),
                ),
                "you returned the squared distance: take the square root of h^2 (di^2 + dj^2)",
            ),
            Mistake(
                "spacing ignored",
                variant(
                    _NAIVE_DISTANCE_CORRECT,
                    (
                        "                d = initial[si, sj] + h * math.hypot(i - si, j - sj)\n",
                        "                d = initial[si, sj] + math.hypot(i - si, j - sj)\n",
                    ),
                ),
                "the samples are h apart: multiply the distance in grid steps by h",
            ),
            Mistake(
                "start values ignored",
                variant(
                    _NAIVE_DISTANCE_CORRECT,
                    (
                        "                d = initial[si, sj] + h * math.hypot(i - si, j - sj)\n",
                        "                d = h * math.hypot(i - si, j - sj)\n",
                    ),
                ),
                "add the source's own start value: the answer is min over sources of initial[s] + |x - x_s|",
            ),
            Mistake(
                "Chebyshev",
                variant(
                    _NAIVE_DISTANCE_CORRECT, ("math.hypot(i - si, j - sj)", "max(abs(i - si), abs(j - sj))")
                ),
                "that is max(|di|, |dj|) (the chessboard distance); use sqrt(di^2 + dj^2)",
            ),
        ],
        alternatives=[_NAIVE_DISTANCE_CORRECT],
        generic_hint="loop over the samples with a finite start value (np.argwhere(np.isfinite(initial))) "
        "and keep, for every sample, the smallest initial[s] + h * sqrt(di^2 + dj^2)",
        picture=_field_picture("naive distance"),
        rules=[
            Rule("distances scale with h", "one source in a corner, h = 0.5", mistake="spacing ignored"),
            Rule(
                "start values add to the distance",
                "two sources with start values 0 and 1.5, h = 0.25",
                mistake="start values ignored",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 08.eikonal_update_2d — one sample's upwind update
# ---------------------------------------------------------------------------------------------


def _update_reference(tx, ty, h):
    return distance.eikonal_update_2d(float(tx), float(ty), float(h))


_CAUSALITY_HINT = (
    "the quadratic's root uses both neighbours, which is only right when the answer is larger than "
    "both (causality): when |tx - ty| >= h the larger neighbour is not upwind, so use the "
    "one-neighbour update T = min(tx, ty) + h"
)


def _update_cases():
    return [
        Case("one neighbour (ty = inf)", (0.0, _INF, 1.0)),
        Case("one neighbour along y, h = 0.5", (_INF, 2.5, 0.5)),
        Case("equal neighbours", (0.0, 0.0, 1.0)),
        Case("close neighbours", (1.0, 1.5, 1.0)),
        Case("|tx - ty| between h and sqrt(2) h", (0.0, 1.2, 1.0)),
        Case("neighbours far apart", (0.0, 2.0, 1.0)),
        Case("fine grid, h = 0.25", (3.0, 3.1, 0.25)),
        Case("tx larger than ty, h = 2", (5.0, 4.0, 2.0)),
    ]


def _update_hidden(rng):
    cases = []
    for k in range(6):
        h = float(rng.uniform(0.1, 3))
        tx = float(rng.uniform(0, 10))
        ty = tx + float(rng.choice([-1, 1])) * h * float(
            rng.choice([rng.uniform(0, 1), rng.uniform(1, 1.41)])
        )
        cases.append(Case(f"random neighbours {k}", (tx, max(ty, 0.0), h)))
    cases.append(
        Case("random single neighbour", (float(rng.uniform(0, 5)), _INF, float(rng.uniform(0.1, 2))))
    )
    return cases


_EIKONAL_UPDATE_2D_CORRECT = """
def eikonal_update_2d(tx, ty, h):
    a, b = sorted((tx, ty))
    if b - a >= h:
        return a + h
    return 0.5 * (a + b + math.sqrt(2 * h * h - (a - b) ** 2))
"""

register(
    Exercise(
        id="08.eikonal_update_2d",
        function="eikonal_update_2d",
        signature="eikonal_update_2d(tx, ty, h) -> float",
        points=3,
        summary="the new value T of a sample from its smaller KNOWN neighbour values along x (tx) and y "
        "(ty, inf where there is none): the larger root of ((T - tx)/h)^2 + ((T - ty)/h)^2 = 1 if both are "
        "upwind, else min(tx, ty) + h",
        reference=_update_reference,
        public_cases=_update_cases,
        hidden_cases=_update_hidden,
        compare=close(rtol=1e-9, atol=1e-12),
        mistakes=[
            Mistake(
                "Dijkstra update",
                """
def eikonal_update_2d(tx, ty, h):
    return min(tx, ty) + h
""",
                "T = min(tx, ty) + h is Dijkstra's update on the grid graph: it gives Manhattan distances. "
                "When both neighbours are close (|tx - ty| < h) solve ((T - tx)/h)^2 + ((T - ty)/h)^2 = 1",
            ),
            Mistake(
                "no causality check",
                """
def eikonal_update_2d(tx, ty, h):
    if math.isinf(tx) or math.isinf(ty):
        return min(tx, ty) + h
    return 0.5 * (tx + ty + math.sqrt(2 * h * h - (tx - ty) ** 2))
""",
                _CAUSALITY_HINT,
            ),
            Mistake(
                "real roots only",
                """
def eikonal_update_2d(tx, ty, h):
    disc = 2 * h * h - (tx - ty) ** 2
    if math.isinf(tx) or math.isinf(ty) or disc < 0:
        return min(tx, ty) + h
    return 0.5 * (tx + ty + math.sqrt(disc))
""",
                _CAUSALITY_HINT,
            ),
            Mistake(
                "smaller root",
                variant(_EIKONAL_UPDATE_2D_CORRECT, ("a + b + math.sqrt", "a + b - math.sqrt")),
                "take the larger root, (tx + ty + sqrt(2h^2 - (tx - ty)^2)) / 2: the front arrives after "
                "it has passed both neighbours",
            ),
            Mistake(
                "h left out of the quadratic",
                variant(_EIKONAL_UPDATE_2D_CORRECT, ("2 * h * h - (a - b)", "2 - (a - b)")),
                "the quadratic is ((T - tx)/h)^2 + ((T - ty)/h)^2 = 1, so the discriminant is "
                "2h^2 - (tx - ty)^2, not 2 - (tx - ty)^2",
            ),
        ],
        alternatives=[_EIKONAL_UPDATE_2D_CORRECT],
        generic_hint="with a = min(tx, ty), b = max(tx, ty): if b - a < h, T = (a + b + sqrt(2h^2 - (a - b)^2)) / 2, "
        "otherwise T = a + h (this also covers b = inf)",
        error_hints=[
            (
                "math domain error",
                "a negative discriminant 2h^2 - (tx - ty)^2: either the neighbours are too far apart for "
                "both to be upwind (when |tx - ty| >= h use T = min(tx, ty) + h), or h is missing from 2h^2",
            ),
            ("inf", "when one neighbour is inf, use the one-neighbour update before any arithmetic with it"),
        ],
        rules=[
            Rule(
                "|tx - ty| >= h: only the smaller neighbour counts (T = min + h)",
                "neighbours far apart",
                mistake="no causality check",
            ),
            Rule("h enters the quadratic", "fine grid, h = 0.25", mistake="h left out of the quadratic"),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 08.fast_march_2d — the march: known / trial / far and a heap
# ---------------------------------------------------------------------------------------------


def _march_reference(initial, h):
    return distance.fast_march(np.asarray(initial, dtype=np.float64), spacing=float(h), order=1)


def _march_cases():
    ex = _example()
    return [
        Case("the lecture's 5x5 example", (ex.input_image, 1.0)),
        Case("one source in the middle of 9x9, h = 0.5", (_sources((9, 9), [(4, 4)]), 0.5)),
        Case(
            "a diagonal line of sources on 10x12",
            (_sources((10, 12), [(k, k + 1) for k in range(2, 9)]), 1.0),
        ),
        Case(
            "two sources with start values 0 and 3 (3 is KNOWN and stays 3)",
            (_sources((8, 11), [(2, 2), (2, 4)], [0.0, 3.0]), 1.0),
        ),
        Case(
            "a ring of sources, h = 0.2",
            (np.where(np.abs(np.hypot(*np.indices((15, 15)) - 7.0) - 5) < 0.5, 0.0, _INF), 0.2),
        ),
    ]


def _march_hidden(rng):
    cases = []
    for k in range(4):
        shape = tuple(int(n) for n in rng.integers(6, 16, size=2))
        m = int(rng.integers(1, 5))
        flat = rng.choice(shape[0] * shape[1], size=m, replace=False)
        points = [tuple(int(v) for v in np.unravel_index(f, shape)) for f in flat]
        values = [float(v) for v in rng.uniform(0, 1, size=m)]
        cases.append(
            Case(f"random sources {k}", (_sources(shape, points, values), float(rng.uniform(0.2, 2))))
        )
    return cases


_FAST_MARCH_2D_CORRECT = (
    _EIKONAL_UPDATE_2D_CORRECT
    + """
import heapq

def fast_march_2d(initial, h):
    T = np.array(initial, dtype=float)
    n, m = T.shape
    known = np.isfinite(T)
    heap = []
    def neighbours(i, j):
        return [(a, b) for a, b in ((i-1, j), (i+1, j), (i, j-1), (i, j+1)) if 0 <= a < n and 0 <= b < m]
    def recompute(i, j):
        tx = min([T[a, j] for a in (i - 1, i + 1) if 0 <= a < n and known[a, j]], default=math.inf)
        ty = min([T[i, b] for b in (j - 1, j + 1) if 0 <= b < m and known[i, b]], default=math.inf)
        return eikonal_update_2d(tx, ty, h)
    def around(i, j):
        for a, b in neighbours(i, j):
            if not known[a, b]:
                t = recompute(a, b)
                if t < T[a, b]:
                    T[a, b] = t
                    heapq.heappush(heap, (t, a, b))
    for i, j in zip(*np.nonzero(known)):
        around(i, j)
    while heap:
        t, i, j = heapq.heappop(heap)
        if known[i, j]:
            continue
        known[i, j] = True
        around(i, j)
    return T
"""
)

register(
    Exercise(
        id="08.fast_march_2d",
        function="fast_march_2d",
        signature="fast_march_2d(initial, h) -> array of initial.shape",
        points=4,
        summary="first-order fast marching on a 2D grid: samples with a finite start value are KNOWN and keep "
        "it; repeatedly accept the smallest TRIAL value from a heap and update its 4 neighbours with "
        "eikonal_update_2d",
        reference=_march_reference,
        public_cases=_march_cases,
        hidden_cases=_march_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "Dijkstra update",
                variant(
                    _FAST_MARCH_2D_CORRECT,
                    (
                        "    a, b = sorted((tx, ty))\n    if b - a >= h:\n        return a + h\n    return 0.5 * (a + b + math.sqrt(2 * h * h - (a - b) ** 2))\n",
                        "    return min(tx, ty) + h\n",
                    ),
                ),
                "these are Manhattan distances, as Dijkstra on the 4-neighbour grid gives: either your update "
                "is T = min + h (use eikonal_update_2d with the smaller KNOWN neighbour along x and along y), "
                "or a TRIAL sample keeps the first value it got from one neighbour (recompute TRIAL "
                "neighbours too when a sample is accepted)",
            ),
            Mistake(
                "8-neighbour Dijkstra (the slide)",
                variant(
                    _FAST_MARCH_2D_CORRECT,
                    (
                        _EIKONAL_UPDATE_2D_CORRECT.lstrip("\n"),  # no update: steps of h and sqrt(2) h
                        "",
                    ),
                    (
                        "    def neighbours(i, j):\n        return [(a, b) for a, b in ((i-1, j), (i+1, j), (i, j-1), (i, j+1)) if 0 <= a < n and 0 <= b < m]\n    def recompute(i, j):\n        tx = min([T[a, j] for a in (i - 1, i + 1) if 0 <= a < n and known[a, j]], default=math.inf)\n        ty = min([T[i, b] for b in (j - 1, j + 1) if 0 <= b < m and known[i, b]], default=math.inf)\n        return eikonal_update_2d(tx, ty, h)\n",
                        "    steps = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b]\n",
                    ),
                    (
                        "        for a, b in neighbours(i, j):\n            if not known[a, b]:\n                t = recompute(a, b)\n",
                        "        for da, db in steps:\n            a, b = i + da, j + db\n            if 0 <= a < n and 0 <= b < m and not known[a, b]:\n                t = T[i, j] + h * math.hypot(da, db)\n",
                    ),
                ),
                "these are the slide's numbers: Dijkstra on the 8-neighbour graph (steps h and sqrt(2) h). "
                "Fast marching updates the 4 face neighbours with the eikonal update instead",
            ),
            Mistake(
                "trial neighbours not updated",
                variant(
                    _FAST_MARCH_2D_CORRECT,
                    ("if not known[a, b]:", "if not known[a, b] and T[a, b] == math.inf:"),
                ),
                "when a sample is accepted, recompute ALL its neighbours that are not KNOWN -- the TRIAL ones "
                "already in the heap too: their value can go down now that they have a new KNOWN neighbour",
            ),
            Mistake(
                "stale heap entries",
                variant(
                    _FAST_MARCH_2D_CORRECT,
                    ("        if known[i, j]:\n            continue\n", "        T[i, j] = t\n"),
                ),
                "a sample can be in the heap several times (each time its value went down); when an entry "
                "comes out for a sample that is already KNOWN (or whose value is smaller now), skip it",
            ),
            Mistake(
                "start values in the heap",
                _EIKONAL_UPDATE_2D_CORRECT
                + """
import heapq

def fast_march_2d(initial, h):
    initial = np.asarray(initial, float)
    n, m = initial.shape
    T = np.full((n, m), math.inf)
    known = np.zeros((n, m), bool)
    heap = []
    for (i, j), v in np.ndenumerate(initial):
        if np.isfinite(v):
            T[i, j] = v
            heap.append((v, i, j))
    heapq.heapify(heap)
    while heap:
        t, i, j = heapq.heappop(heap)
        if known[i, j]:
            continue
        known[i, j] = True
        for a, b in ((i-1, j), (i+1, j), (i, j-1), (i, j+1)):
            if 0 <= a < n and 0 <= b < m and not known[a, b]:
                tx = min([T[c, b] for c in (a - 1, a + 1) if 0 <= c < n and known[c, b]], default=math.inf)
                ty = min([T[a, c] for c in (b - 1, b + 1) if 0 <= c < m and known[a, c]], default=math.inf)
                new = eikonal_update_2d(tx, ty, h)
                if new < T[a, b]:
                    T[a, b] = new
                    heapq.heappush(heap, (new, a, b))
    return T
""",
                "samples with a finite start value are KNOWN from the start and keep their value; only "
                "their neighbours go into the heap",
            ),
        ],
        alternatives=[_FAST_MARCH_2D_CORRECT],
        generic_hint="keep a boolean array `known`; push (value, i, j) onto a heapq heap; pop the smallest, skip "
        "it if already known, mark it known, and update each of its 4 neighbours that is not known",
        timeout=10.0,
        picture=_field_picture("fast marching"),
        rules=[
            Rule(
                "samples with a finite start value are KNOWN and keep it",
                "two sources with start values 0 and 3 (3 is KNOWN and stays 3)",
                mistake="start values in the heap",
            ),
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 08.signed_distance_from_mask — the sign
# ---------------------------------------------------------------------------------------------


def _sign_reference(mask, h):
    return distance.signed_distance(np.asarray(mask, dtype=bool), spacing=float(h), order=1)


def _sign_cases():
    square = np.zeros((12, 10), bool)
    square[3:8, 2:6] = True
    line = np.zeros((9, 11), bool)
    line[4, 1:10] = True
    ell = np.zeros((14, 14), bool)
    ell[2:11, 2:6] = True
    ell[7:11, 2:12] = True
    return [
        Case("a rectangle, h = 1", (square, 1.0)),
        Case("a disc of radius 5, h = 0.1", (_disc_mask((16, 16), (7.3, 8.1), 5.0), 0.1)),
        Case("a one-sample-thin line", (line, 1.0)),
        Case("an L shape (a concave corner), h = 0.5", (ell, 0.5)),
        Case(
            "two discs touching the border",
            (_disc_mask((13, 15), (0, 3), 4.0) | _disc_mask((13, 15), (9, 12), 3.5), 1.0),
        ),
    ]


def _sign_hidden(rng):
    return [
        Case(
            f"random discs {k}",
            (
                _random_mask(rng, tuple(int(n) for n in rng.integers(10, 22, size=2))),
                float(rng.uniform(0.2, 2)),
            ),
        )
        for k in range(4)
    ]


_SIGNED_DISTANCE_FROM_MASK_CORRECT = (
    _FAST_MARCH_2D_CORRECT
    + """
def signed_distance_from_mask(mask, h):
    mask = np.asarray(mask, bool)
    n, m = mask.shape
    start = np.full(mask.shape, np.inf)
    for i in range(n):
        for j in range(m):
            k = 0
            if any(0 <= a < n and mask[a, j] != mask[i, j] for a in (i - 1, i + 1)):
                k += 1
            if any(0 <= b < m and mask[i, b] != mask[i, j] for b in (j - 1, j + 1)):
                k += 1
            if k:
                start[i, j] = h / (2 * math.sqrt(k))
    T = fast_march_2d(start, h)
    return np.where(mask, -T, T)
"""
)

register(
    Exercise(
        id="08.signed_distance_from_mask",
        function="signed_distance_from_mask",
        signature="signed_distance_from_mask(mask, h) -> array of mask.shape",
        points=3,
        summary="signed distance to the boundary of a mask (True = inside, negative distance): the boundary "
        "lies halfway between inside and outside samples; start the samples next to it at h / (2 sqrt(k)) "
        "(k = number of axes along which a neighbour is on the other side), march with fast_march_2d, "
        "then negate the inside",
        reference=_sign_reference,
        public_cases=_sign_cases,
        hidden_cases=_sign_hidden,
        compare=close(rtol=1e-9, atol=1e-9),
        mistakes=[
            Mistake(
                "sign flipped",
                variant(
                    _SIGNED_DISTANCE_FROM_MASK_CORRECT,
                    ("    return np.where(mask, -T, T)\n", "    return np.where(mask, T, -T)\n"),
                ),
                "the sign is the wrong way round: inside (mask True) is negative, outside positive",
            ),
            Mistake(
                "not signed",
                variant(_SIGNED_DISTANCE_FROM_MASK_CORRECT, ("return np.where(mask, -T, T)", "return T")),
                "the distances are right but unsigned: make them negative where mask is True",
            ),
            Mistake(
                "boundary on the inside samples (staircase)",
                variant(
                    _SIGNED_DISTANCE_FROM_MASK_CORRECT,
                    (
                        "            if k:\n                start[i, j] = h / (2 * math.sqrt(k))\n",
                        "            if k and mask[i, j]:\n                start[i, j] = 0.0\n",
                    ),
                ),
                "the boundary is not on the inside samples (distance 0) but halfway to the outside ones: "
                "start the samples on both sides at h / (2 sqrt(k))",
            ),
            Mistake(
                "h / 2 everywhere",
                variant(
                    _SIGNED_DISTANCE_FROM_MASK_CORRECT,
                    ("start[i, j] = h / (2 * math.sqrt(k))", "start[i, j] = h / 2"),
                ),
                hint="a sample with a neighbour on the other side along BOTH axes is closer to the boundary "
                "than h / 2: with d = h/2 along each crossing axis, 1/T^2 = sum 1/d^2, T = h / (2 sqrt(k))",
            ),
            Mistake(
                "outside only",
                variant(_SIGNED_DISTANCE_FROM_MASK_CORRECT, ("if k:", "if k and not mask[i, j]:")),
                "start BOTH sides of the boundary: the inside samples next to it are h / (2 sqrt(k)) "
                "from it too (the march then goes outward on each side)",
            ),
            Mistake(
                "spacing ignored",
                variant(
                    _SIGNED_DISTANCE_FROM_MASK_CORRECT,
                    (
                        "                start[i, j] = h / (2 * math.sqrt(k))\n    T = fast_march_2d(start, h)\n",
                        "                start[i, j] = 1 / (2 * math.sqrt(k))\n    T = fast_march_2d(start, 1.0)\n",
                    ),
                ),
                "your distances are in samples, not in world units: the spacing h scales the start values "
                "(h / (2 sqrt(k))) and every step of the march (fast_march_2d(start, h))",
            ),
            Mistake(
                "the array's edge as a boundary",
                variant(
                    _SIGNED_DISTANCE_FROM_MASK_CORRECT,
                    (
                        "            if any(0 <= a < n and mask[a, j] != mask[i, j] for a in (i - 1, i + 1)):\n",
                        "            if any((mask[a, j] if 0 <= a < n else False) != mask[i, j] for a in (i - 1, i + 1)):\n",
                    ),
                    (
                        "            if any(0 <= b < m and mask[i, b] != mask[i, j] for b in (j - 1, j + 1)):\n",
                        "            if any((mask[i, b] if 0 <= b < m else False) != mask[i, j] for b in (j - 1, j + 1)):\n",
                    ),
                ),
                "the array's edge is not the mask's boundary: only a neighbour that exists and lies on the "
                "other side counts (an inside sample on the array's edge has no neighbour beyond it)",
            ),
        ],
        rules=[
            Rule(
                "negative inside (mask True), positive outside",
                "a rectangle, h = 1",
                mistake="sign flipped",
            ),
            Rule(
                "a sample with neighbours across along both axes starts at h / (2 sqrt 2), not h / 2",
                "a rectangle, h = 1",
                mistake="h / 2 everywhere",
            ),
            Rule(
                "the samples on BOTH sides of the boundary get start values",
                "a rectangle, h = 1",
                mistake="outside only",
            ),
            Rule(
                "distances in world units: h scales the start values and the march",
                "a disc of radius 5, h = 0.1",
                mistake="spacing ignored",
            ),
            Rule(
                "the array's edge is not a boundary (only existing neighbours on the other side count)",
                "two discs touching the border",
                mistake="the array's edge as a boundary",
            ),
        ],
        alternatives=[_SIGNED_DISTANCE_FROM_MASK_CORRECT],
        generic_hint="1. k = number of axes with a neighbour on the other side; 2. start = h / (2 sqrt(k)) where "
        "k > 0, inf elsewhere; 3. T = fast_march_2d(start, h); 4. return -T inside, T outside",
        timeout=10.0,
        picture=_field_picture("signed distance"),
    )
)
