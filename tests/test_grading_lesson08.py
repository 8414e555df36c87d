"""The graders of lesson 08 are tested: a correct independent implementation passes, the stubs
score zero, and each typical mistake -- written the way a student writes it -- loses points and
gets the matching hint."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    judge_source,
    mistake_cases,
)

# -- correct implementations, written independently of the solutions ---------------------------

NAIVE = """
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

UPDATE = """
def eikonal_update_2d(tx, ty, h):
    a, b = sorted((tx, ty))
    if b - a >= h:
        return a + h
    return 0.5 * (a + b + math.sqrt(2 * h * h - (a - b) ** 2))
"""

MARCH = (
    UPDATE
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

SIGN = (
    MARCH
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

CORRECT = {
    "08.naive_distance": NAIVE,
    "08.eikonal_update_2d": UPDATE,
    "08.fast_march_2d": MARCH,
    "08.signed_distance_from_mask": SIGN,
}


@pytest.mark.parametrize("exercise_id", sorted(CORRECT))
def test_a_correct_independent_implementation_passes_everything(exercise_id):
    assert_passes(exercise_id, CORRECT[exercise_id])


# -- typical mistakes ----------------------------------------------------------------------------

WRONG_NAIVE = {
    "Manhattan": (NAIVE.replace("math.hypot(i - si, j - sj)", "(abs(i - si) + abs(j - sj))"), "Manhattan"),
    "squared": (
        NAIVE.replace("h * math.hypot(i - si, j - sj)", "h * h * ((i - si) ** 2 + (j - sj) ** 2)"),
        "squared",
    ),
    "no h": (NAIVE.replace("h * math.hypot", "math.hypot"), "multiply the distance in grid steps by h"),
    "start values ignored": (NAIVE.replace("initial[si, sj] + h", "h"), "start value"),
}

WRONG_UPDATE = {
    "Dijkstra": (
        """
def eikonal_update_2d(tx, ty, h):
    return min(tx, ty) + h
""",
        "Dijkstra",
    ),
    "no causality check": (
        """
def eikonal_update_2d(tx, ty, h):
    if math.isinf(tx) or math.isinf(ty):
        return min(tx, ty) + h
    return 0.5 * (tx + ty + math.sqrt(2 * h * h - (tx - ty) ** 2))
""",
        "causality",
    ),
    "checks the discriminant, not causality": (
        """
def eikonal_update_2d(tx, ty, h):
    disc = 2 * h * h - (tx - ty) ** 2
    if math.isinf(tx) or math.isinf(ty) or disc < 0:
        return min(tx, ty) + h
    return 0.5 * (tx + ty + math.sqrt(disc))
""",
        "causality",
    ),
    "smaller root": (
        """
def eikonal_update_2d(tx, ty, h):
    a, b = sorted((tx, ty))
    if b - a >= h:
        return a + h
    return 0.5 * (a + b - math.sqrt(2 * h * h - (a - b) ** 2))
""",
        "larger root",
    ),
    "h missing": (
        """
def eikonal_update_2d(tx, ty, h):
    a, b = sorted((tx, ty))
    if b - a >= h:
        return a + h
    return 0.5 * (a + b + math.sqrt(2 - (a - b) ** 2))
""",
        "2h^2",
    ),
}

DIJKSTRA_UPDATE = WRONG_UPDATE["Dijkstra"][0]

WRONG_MARCH = {
    "Dijkstra update": (MARCH.replace(UPDATE, DIJKSTRA_UPDATE), "Manhattan"),
    "8-neighbour Dijkstra like the slide": (
        """
import heapq

def fast_march_2d(initial, h):
    T = np.array(initial, dtype=float)
    n, m = T.shape
    known = np.isfinite(T)
    heap = []
    steps = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b]
    def around(i, j):
        for da, db in steps:
            a, b = i + da, j + db
            if 0 <= a < n and 0 <= b < m and not known[a, b]:
                t = T[i, j] + h * math.hypot(da, db)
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
""",
        "slide",
    ),
    "trial neighbours not updated": (
        MARCH.replace(
            """            if not known[a, b]:
                t = recompute(a, b)""",
            """            if not known[a, b] and T[a, b] == math.inf:
                t = recompute(a, b)""",
        ),
        "TRIAL ones",
    ),
    "stale entries overwrite": (
        MARCH.replace(
            """        if known[i, j]:
            continue
        known[i, j] = True""",
            """        T[i, j] = t
        known[i, j] = True""",
        ),
        "skip it",
    ),
    "sources in the heap": (
        UPDATE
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
        "KNOWN from the start",
    ),
}

WRONG_SIGN = {
    "sign flipped": (SIGN.replace("np.where(mask, -T, T)", "np.where(mask, T, -T)"), "wrong way round"),
    "not signed": (SIGN.replace("np.where(mask, -T, T)", "T"), "unsigned"),
    "h / 2 everywhere": (SIGN.replace("h / (2 * math.sqrt(k))", "h / 2"), "sqrt(k)"),
    "outside only": (
        SIGN.replace("            if k:\n", "            if k and not mask[i, j]:\n"),
        "BOTH sides",
    ),
    "staircase": (
        SIGN.replace(
            "            if k:\n                start[i, j] = h / (2 * math.sqrt(k))",
            "            if k and mask[i, j]:\n                start[i, j] = 0.0",
        ),
        "halfway",
    ),
}

CATALOGUE = {
    "08.naive_distance": WRONG_NAIVE,
    "08.eikonal_update_2d": WRONG_UPDATE,
    "08.fast_march_2d": WRONG_MARCH,
    "08.signed_distance_from_mask": WRONG_SIGN,
}


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert source != CORRECT[exercise_id], f"{name}: the mistake was not written into the source"
    assert_caught(exercise_id, source, hint_words, name=name)


def test_a_wrong_update_shows_up_in_the_march_with_the_update_hint():
    """fast_march_2d calls the student's own update: a Dijkstra update gives Manhattan distances."""
    score, hints, _ = judge_source("08.fast_march_2d", WRONG_MARCH["Dijkstra update"][0])
    assert score < 0.5 and any("T = min + h" in h for h in hints)


def test_the_pictures_of_a_failing_check_show_yours_beside_the_reference():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from volvis_edu.grading.registry import get_exercise

    for exercise_id in ("08.naive_distance", "08.fast_march_2d", "08.signed_distance_from_mask"):
        ex = get_exercise(exercise_id)
        case = ex.cases()[1]
        expected = ex.expected(case)
        fig = ex.picture(case, np.asarray(expected) * 1.5, expected)
        titles = [ax.get_title() for ax in fig.axes]
        assert {"yours", "reference", "yours - reference"} <= set(titles)
        plt.close(fig)
        assert ex.picture(case, np.zeros(3), expected) is None  # wrong shape: no picture


# -- the whole pipeline --------------------------------------------------------------------------


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("08", 12)
