"""Lesson 03 — marching squares: case index, edge interpolation, the saddle decision, a full contour.

Conventions are the library's (:mod:`volvis_edu.squares`): ``field[i, j]`` is the sample at
x = i, y = j; corners of a cell counter-clockwise ``c0 = (i, j)``, ``c1 = (i+1, j)``,
``c2 = (i+1, j+1)``, ``c3 = (i, j+1)``; bit k of the case index set when ``ck >= iso``;
segments oriented with higher values on their left.

The typical wrong contours are small edits (:func:`~volvis_edu.grading.exercise.variant`) of one
student's whole contour, ``_CONTOUR_SEGMENTS_CORRECT``, which is also a tested correct alternative.
"""

from __future__ import annotations

import numpy as np

from ... import squares
from ..compare import Verdict, close, exact
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 03.case_index — the 4-bit case of every cell
# ---------------------------------------------------------------------------------------------


def _case_reference(values, iso):
    return squares.square_case_index(np.asarray(values, dtype=np.float64), iso).astype(np.int64)


def _case_cases():
    one_each = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])  # a peak: c2, c3, c1, c0 above
    ramp = np.add.outer(np.arange(4.0), 0.3 * np.arange(5.0))  # rises along x, a little along y
    ties = np.array([[1, 2, 1, 0], [0, 1, 2, 2], [1, 0, 1, 0]])  # integer samples, iso = 1 equals many
    return [
        Case("a peak in a 3 x 3 grid: one corner above in each cell", (one_each, 1.0)),
        Case("a ramp rising along x (axis 0)", (ramp, 1.7)),
        Case("samples equal to the iso-value", (ties, 1)),
        Case("checkerboard: ambiguous cells", (np.indices((4, 4)).sum(axis=0) % 2 * 1.0, 0.5)),
        Case("white noise 6 x 5", (np.round(np.random.default_rng(3).uniform(-1, 1, (6, 5)), 3), 0.1)),
    ]


def _case_hidden(rng):
    from datasets_gen import white_noise

    cases = []
    for _ in range(4):
        shape = tuple(int(n) for n in rng.integers(3, 10, size=2))
        data = np.asarray(white_noise(size=shape, seed=int(rng.integers(1 << 30)), ndim=2).data, np.float64)
        cases.append(Case(f"white noise {shape}", (data, float(rng.uniform(-0.5, 0.5)))))
    ints = rng.integers(0, 4, size=(7, 6))
    cases.append(Case("integers, iso equal to sample values", (ints, int(rng.integers(1, 3)))))
    return cases


_CASE_INDEX_CORRECT = """
def case_index(values, iso):
    v = np.asarray(values) >= iso
    return (v[:-1, :-1] * 1 + v[1:, :-1] * 2 + v[1:, 1:] * 4 + v[:-1, 1:] * 8).astype(int)
"""

register(
    Exercise(
        id="03.case_index",
        function="case_index",
        signature="case_index(values, iso) -> int array of shape (nx - 1, ny - 1)",
        points=2,
        summary="the marching-squares case of every cell: bit k set when corner ck >= iso, corners "
        "c0 = (i, j), c1 = (i+1, j), c2 = (i+1, j+1), c3 = (i, j+1)",
        reference=_case_reference,
        public_cases=_case_cases,
        hidden_cases=_case_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "inverted bits",
                """
def case_index(values, iso):
    below = np.asarray(values) < iso
    return below[:-1, :-1] + 2 * below[1:, :-1] + 4 * below[1:, 1:] + 8 * below[:-1, 1:]
""",
                "every case is 15 minus the right one, as if each bit were set for a corner BELOW the "
                "iso-value: set bit k when corner k is above (value >= iso)",
            ),
            Mistake(
                "reading order",
                variant(
                    _CASE_INDEX_CORRECT,
                    (
                        "    v = np.asarray(values) >= iso\n    return (v[:-1, :-1] * 1 + v[1:, :-1] * 2 + v[1:, 1:] * 4 + v[:-1, 1:] * 8).astype(int)\n",
                        "    v = (np.asarray(values) >= iso).astype(int)\n    nx, ny = v.shape\n    out = np.zeros((nx - 1, ny - 1), int)\n    for i in range(nx - 1):\n        for j in range(ny - 1):\n            # corners left to right, bottom to top\n            out[i, j] = v[i, j] + 2 * v[i + 1, j] + 4 * v[i, j + 1] + 8 * v[i + 1, j + 1]\n    return out\n",
                    ),
                ),
                "the corners must go counter-clockwise around the cell: c2 = (i+1, j+1) is bit 2 (weight 4) "
                "and c3 = (i, j+1) is bit 3 (weight 8); you numbered them in reading order",
            ),
            Mistake(
                "x and y swapped",
                """
def case_index(values, iso):
    v = (np.asarray(values) >= iso).astype(int)
    return v[:-1, :-1] + 2 * v[:-1, 1:] + 4 * v[1:, 1:] + 8 * v[1:, :-1]
""",
                "x is axis 0: c1 is the neighbour (i+1, j), c3 is (i, j+1); you swapped the two axes "
                "(clockwise numbering)",
            ),
            Mistake(
                "bits reversed",
                """
def case_index(values, iso):
    v = (np.asarray(values) >= iso).astype(int)
    return 8 * v[:-1, :-1] + 4 * v[1:, :-1] + 2 * v[1:, 1:] + v[:-1, 1:]
""",
                "corner c0 = (i, j) is the lowest bit (weight 1) and c3 the highest (weight 8); your bit "
                "order is reversed",
            ),
            Mistake(
                "ties below",
                """
def case_index(values, iso):
    v = (np.asarray(values) > iso).astype(int)
    return v[:-1, :-1] + 2 * v[1:, :-1] + 4 * v[1:, 1:] + 8 * v[:-1, 1:]
""",
                "a sample equal to the iso-value counts as above: compare with >=, not >",
            ),
        ],
        alternatives=[_CASE_INDEX_CORRECT],
        rules=[
            Rule(
                "x is axis 0: c1 = (i+1, j), c3 = (i, j+1)",
                "a ramp rising along x (axis 0)",
                mistake="x and y swapped",
            ),
            Rule(
                "corners counter-clockwise, c0 the lowest bit (weight 1)",
                "a peak in a 3 x 3 grid: one corner above in each cell",
                mistake="reading order",
            ),
            Rule(
                "a sample equal to the iso-value counts as above (>=)",
                "samples equal to the iso-value",
                mistake="ties below",
            ),
            Rule("the output has one entry per cell, shape (nx - 1, ny - 1)", "white noise 6 x 5"),
        ],
        generic_hint="for each cell take the four corners counter-clockwise from (i, j), classify each as "
        "above (>= iso) or below, and add 2**k for every corner k above",
        error_hints=[
            (
                "broadcast",
                "the four corner arrays are values[:-1, :-1], values[1:, :-1], values[1:, 1:] "
                "and values[:-1, 1:], all of shape (nx - 1, ny - 1)",
            )
        ],
    )
)

# ---------------------------------------------------------------------------------------------
# 03.edge_crossing — where along an edge the linear interpolant reaches the iso-value
# ---------------------------------------------------------------------------------------------


def _crossing_reference(fa, fb, iso):
    return squares.edge_crossing(np.asarray(fa, np.float64), np.asarray(fb, np.float64), iso)


def _crossing_cases():
    return [
        Case("one edge, 0 to 4, iso 1", (np.array([0.0]), np.array([4.0]), 1.0)),
        Case(
            "falling edges (fa above, fb below)",
            (np.array([5.0, 1.0, 0.2]), np.array([-3.0, -1.0, -0.6]), 0.0),
        ),
        Case("mixed directions", (np.array([-1.0, 2.0, 0.5, 3.0]), np.array([3.0, -2.0, 0.9, 0.6]), 0.7)),
        Case("an end exactly at the iso-value", (np.array([1.0, 3.0]), np.array([3.0, 1.0]), 3.0)),
    ]


def _crossing_hidden(rng):
    cases = []
    for _ in range(4):
        n = int(rng.integers(3, 12))
        iso = float(rng.uniform(-1, 1))
        above = iso + rng.uniform(0.01, 3, size=n)
        below = iso - rng.uniform(0.01, 3, size=n)
        flip = rng.random(n) < 0.5
        fa, fb = np.where(flip, above, below), np.where(flip, below, above)
        cases.append(Case(f"{n} random crossed edges", (fa, fb, iso)))
    return cases


_EDGE_CROSSING_CORRECT = """
def edge_crossing(fa, fb, iso):
    fa = np.asarray(fa, float)
    return (iso - fa) / (np.asarray(fb, float) - fa)
"""

register(
    Exercise(
        id="03.edge_crossing",
        function="edge_crossing",
        signature="edge_crossing(fa, fb, iso) -> array of t in [0, 1], same shape as fa",
        points=2,
        summary="the fraction t along each edge from the sample fa to the sample fb where the linear "
        "interpolant fa + t (fb - fa) equals iso (every edge given is crossed)",
        reference=_crossing_reference,
        public_cases=_crossing_cases,
        hidden_cases=_crossing_hidden,
        compare=close(rtol=1e-9, atol=1e-12),
        mistakes=[
            Mistake(
                "midpoints",
                """
def edge_crossing(fa, fb, iso):
    return np.ones_like(np.asarray(fa, float)) / 2
""",
                "you put every vertex at the midpoint of its edge; interpolate: the vertex moves toward the "
                "end whose value is closer to the iso-value, t = (iso - fa) / (fb - fa)",
            ),
            Mistake(
                "from the other end",
                """
def edge_crossing(fa, fb, iso):
    fa, fb = np.asarray(fa, float), np.asarray(fb, float)
    return (iso - fb) / (fa - fb)
""",
                "t is measured from the fa end (t = 0 at a, t = 1 at b); yours is measured from b: "
                "t = (iso - fa) / (fb - fa)",
            ),
            Mistake(
                "absolute difference",
                """
def edge_crossing(fa, fb, iso):
    fa, fb = np.asarray(fa, float), np.asarray(fb, float)
    return (iso - fa) / abs(fb - fa)
""",
                "keep the sign of fb - fa: on a falling edge (fa > fb) both iso - fa and fb - fa are "
                "negative and t comes out positive",
            ),
            Mistake(
                "divided by fb",
                """
def edge_crossing(fa, fb, iso):
    fa, fb = np.asarray(fa, float), np.asarray(fb, float)
    return (iso - fa) / fb
""",
                "divide by the change along the edge, fb - fa, not by fb",
            ),
        ],
        alternatives=[_EDGE_CROSSING_CORRECT],
        rules=[
            Rule(
                "t is measured from the fa end (t = 0 at a)",
                "one edge, 0 to 4, iso 1",
                mistake="from the other end",
            ),
            Rule(
                "falling edges (fa > fb) work too: keep the sign of fb - fa",
                "falling edges (fa above, fb below)",
                mistake="absolute difference",
            ),
            Rule("an end at the iso-value gives t = 0 or 1", "an end exactly at the iso-value"),
        ],
        generic_hint="solve fa + t (fb - fa) = iso for t; check it on fa = 0, fb = 4, iso = 1 (t = 0.25)",
    )
)

# ---------------------------------------------------------------------------------------------
# 03.decide_ambiguous — the asymptotic decider on cases 5 and 10
# ---------------------------------------------------------------------------------------------


def _decide_reference(f0, f1, f2, f3, iso):
    return squares.decide_ambiguous(f0, f1, f2, f3, iso)


def _saddle(f0, f1, f2, f3):
    f0, f1, f2, f3 = (np.asarray(f, dtype=np.float64) for f in (f0, f1, f2, f3))
    return (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3)


def _ambiguous_cells(rng, n, iso=0.0):
    """n ambiguous cells (both diagonal patterns), corner values at least 0.05 from iso."""
    hi = iso + rng.uniform(0.05, 2, size=(n, 2))
    lo = iso - rng.uniform(0.05, 2, size=(n, 2))
    case5 = rng.random(n) < 0.5
    f0 = np.where(case5, hi[:, 0], lo[:, 0])
    f2 = np.where(case5, hi[:, 1], lo[:, 1])
    f1 = np.where(case5, lo[:, 0], hi[:, 0])
    f3 = np.where(case5, lo[:, 1], hi[:, 1])
    return f0, f1, f2, f3


def _misleading_cells(iso=0.5, n=4):
    """Ambiguous cells where the corner average and the saddle value fall on different sides of iso."""
    rng = np.random.default_rng(5)
    cells = np.round(np.stack(_ambiguous_cells(rng, 400, iso)), 2)
    saddle = _saddle(*cells)
    average = cells.mean(axis=0)
    ambiguous = ((cells[0] >= iso) == (cells[2] >= iso)) & ((cells[1] >= iso) == (cells[3] >= iso))
    ambiguous &= (cells[0] >= iso) != (cells[1] >= iso)
    clear = ambiguous & (np.abs(saddle - iso) > 0.02)
    joined = np.flatnonzero(clear & (saddle >= iso) & (average < iso))[:n]
    separate = np.flatnonzero(clear & (saddle < iso) & (average >= iso))[:n]
    pick = np.concatenate([joined, separate])
    return tuple(cells[k][pick] for k in range(4))


def _decide_cases():
    rng = np.random.default_rng(11)
    return [
        Case(
            "two symmetric cells, saddles 0.5 and 0.3, iso 0.4",
            (np.array([1.0, 0.6]), np.array([0.0, 0.0]), np.array([1.0, 0.6]), np.array([0.0, 0.0]), 0.4),
        ),
        Case(
            "case 10 (c1 and c3 above): one joined, one separated",
            (np.array([-1.0, -0.9]), np.array([2.0, 0.3]), np.array([-0.5, -0.8]), np.array([1.0, 0.2]), 0.0),
        ),
        Case("cells where the corner average misleads", (*_misleading_cells(0.5), 0.5)),
        Case("20 random ambiguous cells, iso 0", (*_ambiguous_cells(rng, 20), 0.0)),
        # Saddles exactly 1.0 in floating point (also when shifted by iso first): the rule for ties.
        Case(
            "saddle values exactly at iso: joined (>=)",
            (np.array([3.0, 0.0]), np.array([0.0, 3.0]), np.array([2.0, -1.0]), np.array([-1.0, 2.0]), 1.0),
        ),
    ]


def _decide_hidden(rng):
    cases = []
    for _ in range(3):
        iso = float(rng.uniform(-1, 1))
        cases.append(Case(f"random ambiguous cells, iso {iso:.2f}", (*_ambiguous_cells(rng, 30, iso), iso)))
    return cases


_DECIDE_AMBIGUOUS_CORRECT = """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) - iso for f in (f0, f1, f2, f3))
    # shifted by iso, the saddle is above iso when its shifted value is >= 0
    return (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3) >= 0
"""

# Unshifted, as most students write it: the base of the mistakes below.
_DECIDE_BY_SADDLE = """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) for f in (f0, f1, f2, f3))
    saddle = (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3)
    return saddle >= iso
"""

register(
    Exercise(
        id="03.decide_ambiguous",
        function="decide_ambiguous",
        signature="decide_ambiguous(f0, f1, f2, f3, iso) -> bool array (True: the above corners are joined)",
        points=2,
        summary="for ambiguous cells with corner values f0..f3 (counter-clockwise from (i, j)), whether "
        "the bilinear saddle value is >= iso, which joins the two above corners through the cell",
        reference=_decide_reference,
        public_cases=_decide_cases,
        hidden_cases=_decide_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "always separate",
                """
def decide_ambiguous(f0, f1, f2, f3, iso):
    return np.zeros(len(f0), dtype=bool)
""",
                "every cell of this case came out separated, but in some the saddle value is >= iso: decide "
                "each cell by the saddle value of the bilinear interpolant, (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3)",
            ),
            Mistake(
                "always join",
                """
def decide_ambiguous(f0, f1, f2, f3, iso):
    return np.full(np.shape(f0), True)
""",
                "every cell of this case came out joined, but in some the saddle value is below iso: decide "
                "each cell by the saddle value of the bilinear interpolant, (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3)",
            ),
            Mistake(
                "centre average",
                """
def decide_ambiguous(f0, f1, f2, f3, iso):
    centre = 0.25 * (np.asarray(f0) + np.asarray(f1) + np.asarray(f2) + np.asarray(f3))
    return centre >= iso
""",
                "the average of the four corners is the interpolant's value at the cell's centre, not at its "
                "saddle point; use the saddle value (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3)",
            ),
            Mistake(
                "comparison reversed",
                variant(_DECIDE_BY_SADDLE, ("saddle >= iso", "saddle <= iso")),
                "every decision of this case is the opposite of the right one: the above corners are joined "
                "when the saddle value is ABOVE (>=) the iso-value",
            ),
            Mistake(
                "adjacent corners paired",
                variant(
                    _DECIDE_BY_SADDLE,
                    (
                        "(f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3)",
                        "(f0 * f1 - f2 * f3) / (f0 + f1 - f2 - f3)",
                    ),
                ),
                "the saddle value pairs opposite corners: f0 with f2 and f1 with f3, "
                "(f0 f2 - f1 f3) / (f0 + f2 - f1 - f3)",
            ),
            Mistake(
                "saddle equal to iso separated",
                variant(_DECIDE_AMBIGUOUS_CORRECT, (") >= 0", ") > 0")),
                "a saddle value exactly equal to the iso-value counts as above, so the above corners are "
                "joined: s >= iso, not s > iso",
            ),
            Mistake(
                "multiplied through by the denominator",
                """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) for f in (f0, f1, f2, f3))
    return f0 * f2 - f1 * f3 >= iso * (f0 + f2 - f1 - f3)
""",
                "right where f0 + f2 - f1 - f3 > 0 (case 5), reversed where it is negative (case 10): "
                "multiplying s >= iso by the denominator flips the comparison when it is negative; divide first",
            ),
            Mistake(
                "wrong denominator",
                """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) for f in (f0, f1, f2, f3))
    return (f0 * f2 - f1 * f3) / (f0 + f1 + f2 + f3) >= iso
""",
                "the denominator of the saddle value is f0 + f2 - f1 - f3 (one diagonal's sum minus the other's), "
                "not the sum of all four corners",
            ),
        ],
        alternatives=[_DECIDE_AMBIGUOUS_CORRECT, _DECIDE_BY_SADDLE],
        rules=[
            Rule(
                "a saddle value equal to iso joins the above corners (>=)",
                "saddle values exactly at iso: joined (>=)",
                mistake="saddle equal to iso separated",
            ),
            Rule(
                "the saddle value decides, not the corner average",
                "cells where the corner average misleads",
                mistake="centre average",
            ),
            Rule(
                "case 10 (c1, c3 above) uses the same formula",
                "case 10 (c1 and c3 above): one joined, one separated",
                mistake="multiplied through by the denominator",
            ),
        ],
        generic_hint="compute the saddle value s = (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3) of each cell and "
        "return s >= iso",
    )
)

# ---------------------------------------------------------------------------------------------
# 03.contour_segments — the whole contour of a small grid, as oriented segments
# ---------------------------------------------------------------------------------------------


class _AnyDirection:
    """A mistake's output meaning "these segments, each in either direction" (never crosses processes)."""

    def __init__(self, segments):
        self.segments = segments


def _as_segments(value):
    arr = np.asarray(value, dtype=np.float64)
    if arr.size == 0:
        return np.empty((0, 2, 2))
    if arr.ndim != 3 or arr.shape[1:] != (2, 2):
        raise ValueError(
            f"your answer has shape {arr.shape}; expected (m, 2, 2): m segments of two (x, y) points"
        )
    return arr


def _match(got, want, atol, *, either_direction=False):
    """Pair segments of ``got`` with those of ``want`` (order ignored). Returns (#matched, #reversed)."""
    if len(got) == 0 or len(want) == 0:
        return 0, 0
    a = got.reshape(len(got), 4)
    fwd = want.reshape(len(want), 4)
    rev = want[:, ::-1].reshape(len(want), 4)
    d_fwd = np.abs(a[:, None, :] - fwd[None, :, :]).max(axis=2)
    d_rev = np.abs(a[:, None, :] - rev[None, :, :]).max(axis=2)
    free = np.ones(len(want), bool)
    matched = reversed_ = 0
    for k in range(len(a)):
        hit = np.flatnonzero(free & (d_fwd[k] <= atol))
        if len(hit):
            free[hit[0]] = False
            matched += 1
            continue
        hit = np.flatnonzero(free & (d_rev[k] <= atol))
        if len(hit):
            free[hit[0]] = False
            matched += 1
            reversed_ += 1
    return matched, reversed_


def segments_compare(atol: float = 1e-7):
    """Compare sets of oriented segments, ignoring their order; say what is missing or reversed."""

    def compare(answer, expected) -> Verdict:
        either = isinstance(expected, _AnyDirection)
        want = _as_segments(expected.segments if either else expected)
        try:
            got = _as_segments(answer)
        except (TypeError, ValueError) as exc:
            return Verdict(False, str(exc))
        matched, reversed_ = _match(got, want, atol)
        if len(got) == len(want) == matched and (reversed_ == 0 or either):
            return Verdict(True)
        if len(got) == len(want) == matched:
            return Verdict(
                False,
                f"every segment is in the right place, but {reversed_} of {len(want)} run the "
                "wrong way (higher values must be on the left)",
            )
        return Verdict(
            False,
            f"{len(got)} segments where {len(want)} were expected; {matched} of yours match one "
            f"of the expected segments ({reversed_} of them reversed)",
        )

    return compare


def _segments_reference(field, iso):
    return squares.contour_segments(np.asarray(field, dtype=np.float64), iso)


def _segments_cases():
    peak = np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.3, 0.0], [0.0, 0.2, 0.0, 0.0]])
    ramp = np.add.outer(np.linspace(0, 1, 4), np.linspace(0, 0.6, 3))
    saddle = np.array([[1.0, -0.5, 0.8], [-0.9, 0.6, -0.2], [0.7, -0.4, 0.9]])
    return [
        Case("a single peak: one closed loop", (peak, 0.5)),
        Case("a ramp: one open line, border to border", (ramp, 0.55)),
        Case("a checkerboard of saddles: the decider matters", (saddle, 0.1)),
        Case("the same grid just below the saddles", (saddle, -0.08)),
        Case("white noise 7 x 6", (np.round(np.random.default_rng(8).uniform(-1, 1, (7, 6)), 3), 0.0)),
        Case("cells whose corner average misleads the decider", (_misleading_grid(), 0.5)),
        Case("a saddle exactly at the iso-value: joined (>=)", (np.array([[3.0, -1.0], [0.0, 2.0]]), 1.0)),
    ]


def _misleading_grid():
    """Ambiguous cells on the diagonal of a grid, each decided differently by the saddle and the corner mean."""
    f0, f1, f2, f3 = _misleading_cells(0.5, n=2)
    n = len(f0)
    # Off the diagonal cells the field is a far-below constant, so those cells stay unambiguous.
    field = np.full((2 * n, 2 * n), -1.0)
    for k in range(n):
        i = 2 * k
        field[i, i], field[i + 1, i], field[i + 1, i + 1], field[i, i + 1] = f0[k], f1[k], f2[k], f3[k]
    return field


def _segments_hidden(rng):
    from datasets_gen import smooth_noise, white_noise

    cases = []
    for _ in range(3):
        shape = tuple(int(n) for n in rng.integers(5, 13, size=2))
        data = np.asarray(white_noise(size=shape, seed=int(rng.integers(1 << 30)), ndim=2).data, np.float64)
        cases.append(Case(f"white noise {shape}", (data, float(rng.uniform(-0.3, 0.3)))))
    shape = tuple(int(n) for n in rng.integers(10, 17, size=2))
    data = smooth_noise(size=shape, seed=int(rng.integers(1 << 30)), sigma=1.5, ndim=2).data
    cases.append(Case(f"smooth noise {shape}", (np.asarray(data, np.float64), float(rng.uniform(-0.5, 0.5)))))
    return cases


def _segments_picture(case, answer, expected):
    import matplotlib.pyplot as plt

    field, iso = case.args
    field = np.asarray(field, dtype=np.float64)
    try:
        got = _as_segments(answer)
    except (TypeError, ValueError):
        return None
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), constrained_layout=True, sharex=True, sharey=True)
    for ax, segs, title, colour in (
        (axes[0], got, "yours", "crimson"),
        (axes[1], expected, "reference", "C0"),
    ):
        im = ax.imshow(
            field.T,
            origin="lower",
            cmap="coolwarm",
            extent=(-0.5, field.shape[0] - 0.5, -0.5, field.shape[1] - 0.5),
        )
        above = np.argwhere(field >= iso)
        ax.plot(*above.T, "o", ms=4, mfc="k", mec="k", label="samples >= iso")
        for (x0, y0), (x1, y1) in segs:
            ax.annotate("", (x1, y1), (x0, y0), arrowprops=dict(arrowstyle="->", color=colour, lw=2))
        ax.set_title(f"{title}: {len(segs)} segments")
        ax.set_xlabel("i (x)")
        ax.set_ylabel("j (y)")
        ax.set_xticks(range(field.shape[0]))
        ax.set_yticks(range(field.shape[1]))
        ax.grid(True, color="0.4", lw=0.5)
    axes[0].legend(loc="upper right", fontsize=8)
    fig.colorbar(im, ax=axes, label="field value", shrink=0.8)
    fig.suptitle(f"{case.name} (iso {iso:g}); arrows: higher values on their left")
    return fig


_CONTOUR_SEGMENTS_CORRECT = """
def contour_segments(field, iso):
    f = np.asarray(field, float)
    nx, ny = f.shape
    corner = [(0, 0), (1, 0), (1, 1), (0, 1)]
    segs = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            v = [f[i + a, j + b] for a, b in corner]
            up = [x >= iso for x in v]                                  # CLASSIFY

            def point(e):
                a, b = e, (e + 1) % 4
                t = (iso - v[a]) / (v[b] - v[a])                        # INTERPOLATE
                (ai, aj), (bi, bj) = corner[a], corner[b]
                return (i + ai + t * (bi - ai), j + aj + t * (bj - aj))

            outs = [e for e in range(4) if up[e] and not up[(e + 1) % 4]]
            ins = [e for e in range(4) if not up[e] and up[(e + 1) % 4]]
            if len(outs) == 1:
                segs.append((point(outs[0]), point(ins[0])))            # ORIENT
            elif len(outs) == 2:
                s = (v[0] * v[2] - v[1] * v[3]) / (v[0] + v[2] - v[1] - v[3])
                for e in outs:
                    to = (e + 1) % 4 if s >= iso else (e - 1) % 4       # DECIDE
                    segs.append((point(e), point(to)))                  # ORIENT2
    return np.array(segs, dtype=float).reshape(-1, 2, 2)
"""

register(
    Exercise(
        id="03.contour_segments",
        function="contour_segments",
        signature="contour_segments(field, iso) -> array (m, 2, 2) of segments ((x0, y0), (x1, y1)), index coordinates",
        points=4,
        summary="all contour segments of a 2D grid by marching squares: interpolated vertices, ambiguous cells "
        "by the asymptotic decider, each segment with higher values on its left (order of segments free)",
        reference=_segments_reference,
        public_cases=_segments_cases,
        hidden_cases=_segments_hidden,
        compare=segments_compare(),
        mistakes=[
            Mistake(
                "reversed",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "                segs.append((point(outs[0]), point(ins[0])))            # ORIENT\n",
                        "                segs.append((point(ins[0]), point(outs[0])))            # ORIENT\n",
                    ),
                    (
                        "                    segs.append((point(e), point(to)))                  # ORIENT2\n",
                        "                    segs.append((point(to), point(e)))                  # ORIENT2\n",
                    ),
                ),
                "all your segments run the wrong way: walking from (x0, y0) to (x1, y1) the higher values must "
                "be on the LEFT",
            ),
            Mistake(
                "inverted bits",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "            up = [x >= iso for x in v]                                  # CLASSIFY\n",
                        "            up = [x < iso for x in v]                                  # CLASSIFY\n",
                    ),
                ),
                "your segments are reversed and every ambiguous cell is paired the other way: that is what "
                "setting the case bits for the corners BELOW the iso-value does; set them for corners >= iso",
            ),
            Mistake(
                "orientation lost",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "                segs.append((point(outs[0]), point(ins[0])))            # ORIENT\n",
                        "                segs.append(sorted((point(outs[0]), point(ins[0]))))            # ORIENT\n",
                    ),
                    (
                        "                    segs.append((point(e), point(to)))                  # ORIENT2\n",
                        "                    segs.append(sorted((point(e), point(to))))                  # ORIENT2\n",
                    ),
                ),
                "the segments are in the right places but some run the wrong way: orient each one so that the "
                "higher values are on its left (go from the edge where the line leaves the above region, "
                "counter-clockwise, to the edge where it enters)",
            ),
            Mistake(
                "corner average decides",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    ("s = (v[0] * v[2] - v[1] * v[3]) / (v[0] + v[2] - v[1] - v[3])", "s = sum(v) / 4"),
                ),
                "some ambiguous cells are paired as the average of their four corners says; the saddle "
                "value (f0 f2 - f1 f3) / (f0 + f2 - f1 - f3) decides (your decide_ambiguous)",
            ),
            Mistake(
                "saddle equal to iso separated",
                variant(_CONTOUR_SEGMENTS_CORRECT, ("if s >= iso else", "if s > iso else")),
                "a saddle value exactly equal to the iso-value counts as above: join the above corners "
                "when s >= iso",
            ),
            Mistake(
                "vertex mirrored on the top and left edges",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "t = (iso - v[a]) / (v[b] - v[a])",
                        "t = (iso - v[a]) / (v[b] - v[a]) if e < 2 else (iso - v[b]) / (v[a] - v[b])",
                    ),
                ),
                "the vertices on the top edge (c2 to c3) and the left edge (c3 to c0) are mirrored along the "
                "edge: t = (iso - fa) / (fb - fa) is measured from corner a, so the vertex is a + t (b - a) "
                "with the same a (a = c2 on the top edge, a = c3 on the left one, going counter-clockwise)",
            ),
            Mistake(
                "midpoints",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "                t = (iso - v[a]) / (v[b] - v[a])                        # INTERPOLATE\n",
                        "                t = 0.5                        # INTERPOLATE\n",
                    ),
                ),
                "your vertices sit at the midpoints of the edges; put them where the linear interpolant "
                "reaches the iso-value (your edge_crossing)",
            ),
            Mistake(
                "fixed choice: separate",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "                    to = (e + 1) % 4 if s >= iso else (e - 1) % 4       # DECIDE\n",
                        "                    to = (e - 1) % 4       # DECIDE\n",
                    ),
                ),
                "the ambiguous cells (cases 5 and 10) are resolved by a fixed choice that always separates the "
                "above corners; decide each one by the saddle value (your decide_ambiguous)",
            ),
            Mistake(
                "fixed choice: join",
                variant(
                    _CONTOUR_SEGMENTS_CORRECT,
                    (
                        "                    to = (e + 1) % 4 if s >= iso else (e - 1) % 4       # DECIDE\n",
                        "                    to = (e + 1) % 4       # DECIDE\n",
                    ),
                ),
                "the ambiguous cells (cases 5 and 10) are resolved by a fixed choice that always joins the "
                "above corners; decide each one by the saddle value (your decide_ambiguous)",
            ),
        ],
        alternatives=[_CONTOUR_SEGMENTS_CORRECT],
        rules=[
            Rule(
                "higher values on the left of each segment",
                "a single peak: one closed loop",
                mistake="reversed",
            ),
            Rule(
                "ambiguous cells by the saddle value, not the corner average",
                "cells whose corner average misleads the decider",
                mistake="corner average decides",
            ),
            Rule(
                "a saddle value equal to iso joins the above corners (>=)",
                "a saddle exactly at the iso-value: joined (>=)",
                mistake="saddle equal to iso separated",
            ),
            Rule(
                "vertices interpolated, on every edge of the cell",
                "a ramp: one open line, border to border",
                mistake="midpoints",
            ),
            Rule("the order of the segments is free", "white noise 7 x 6"),
        ],
        generic_hint="per cell: the case index, then for each crossed edge its interpolated vertex, then the "
        "case's segments (two in cases 5 and 10, paired by decide_ambiguous), each from the edge "
        "where the line leaves the above corners to the edge where it enters them",
        picture=_segments_picture,
        timeout=10.0,
    )
)
