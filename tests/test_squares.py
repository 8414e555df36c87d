"""Marching squares: the kernel against a plain-Python reference, and the properties that are the truth."""

from __future__ import annotations

from collections import Counter
from itertools import pairwise

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import datasets_gen as dg
from volvis_edu import Volume
from volvis_edu import squares as sq
from volvis_edu.squares import (
    build_case_table,
    contour_segments,
    decide_ambiguous,
    edge_crossing,
    marching_squares,
    saddle_value,
    square_case_index,
)

# ------------------------------------------------------------------------------------------------
# A plain-Python reference of the same algorithm, written from the lesson, not from the kernel:
# a hand-typed case table, dictionaries keyed by grid edges, no Numba.
# ------------------------------------------------------------------------------------------------

# Segments per case as (from_edge, to_edge), above corners on the left; edges e0 bottom, e1 right,
# e2 top, e3 left. For 5 and 10: (separated, joined).
HAND_TABLE = {
    0: [],
    1: [(0, 3)],
    2: [(1, 0)],
    3: [(1, 3)],
    4: [(2, 1)],
    6: [(2, 0)],
    7: [(2, 3)],
    8: [(3, 2)],
    9: [(0, 2)],
    11: [(1, 2)],
    12: [(3, 1)],
    13: [(0, 1)],
    14: [(3, 0)],
    15: [],
}
HAND_AMBIGUOUS = {5: ([(0, 3), (2, 1)], [(0, 1), (2, 3)]), 10: ([(1, 0), (3, 2)], [(1, 2), (3, 0)])}


def reference_segments(f, iso, method="decider"):
    """Oriented segments (index coordinates) of every cell, for fields without ties."""
    f = np.asarray(f, dtype=np.float64)
    nx, ny = f.shape
    segments = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            vals = [f[c] for c in corners]
            case = sum(1 << k for k in range(4) if vals[k] >= iso)
            if case in HAND_AMBIGUOUS:
                # Bilinear saddle value, straight from the formula.
                f0, f1, f2, f3 = vals
                saddle = (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3)
                joined = method == "decider" and saddle >= iso
                pairs = HAND_AMBIGUOUS[case][1 if joined else 0]
            else:
                pairs = HAND_TABLE[case]
            for ea, eb in pairs:
                pts = []
                for e in (ea, eb):
                    # From the edge's lower-index sample, so both cells of an edge get the
                    # very same vertex (the other direction rounds differently).
                    (ia, ja), (ib, jb) = sorted([corners[e], corners[(e + 1) % 4]])
                    t = (iso - f[ia, ja]) / (f[ib, jb] - f[ia, ja])
                    pts.append((ia + t * (ib - ia), ja + t * (jb - ja)))
                segments.append(tuple(pts))
    return segments


def reference_polylines(f, iso, method="decider"):
    """Link the reference segments through their end points with a dictionary."""
    segs = reference_segments(f, iso, method)
    succ = {a: b for a, b in segs}
    starts = set(succ) - set(succ.values())
    lines, seen = [], set()
    for start in sorted(starts) + sorted(succ):
        if start in seen:
            continue
        line, p = [start], start
        seen.add(p)
        while p in succ:
            p = succ[p]
            line.append(p)
            if p in seen:
                break
            seen.add(p)
        lines.append(line)
    return lines


def canonical(line):
    """A polyline as a tuple of rounded points; a closed loop rotated to start at its least point."""
    pts = [tuple(p) for p in np.round(np.asarray(line, dtype=np.float64), 9)]
    if len(pts) > 1 and pts[0] == pts[-1]:
        ring = pts[:-1]
        k = ring.index(min(ring))
        pts = ring[k:] + ring[:k] + [ring[k]]
    return tuple(pts)


def as_segment_set(segments, digits=9):
    return Counter((tuple(np.round(a, digits)), tuple(np.round(b, digits))) for a, b in segments)


def segments_of(lines):
    return [(tuple(a), tuple(b)) for line in lines for a, b in pairwise(line)]


def cell_of(segment):
    mid = (np.asarray(segment[0]) + np.asarray(segment[1])) / 2
    return tuple(int(v) for v in np.floor(mid))


# ------------------------------------------------------------------------------------------------
# The table
# ------------------------------------------------------------------------------------------------


def test_case_table_matches_the_hand_written_table():
    table = build_case_table()
    assert table.shape == (16, 2, 2, 2)
    for case in range(16):
        for joined in (0, 1):
            got = [tuple(int(e) for e in seg) for seg in table[case, joined] if seg[0] >= 0]
            want = HAND_AMBIGUOUS[case][joined] if case in HAND_AMBIGUOUS else HAND_TABLE[case]
            assert got == want, (case, joined)


def test_case_table_is_rotation_equivariant_and_uses_every_crossed_edge_once():
    table = build_case_table()
    for case in range(16):
        rotated = ((case << 1) | (case >> 3)) & 15  # corner k -> k + 1
        for joined in (0, 1):
            segs = {tuple(s) for s in table[case, joined].tolist() if s[0] >= 0}
            rot = {tuple(s) for s in table[rotated, joined].tolist() if s[0] >= 0}
            assert {((a + 1) % 4, (b + 1) % 4) for a, b in segs} == rot
            crossed = {k for k in range(4) if ((case >> k) & 1) != ((case >> ((k + 1) % 4)) & 1)}
            used = [e for s in segs for e in s]
            assert sorted(used) == sorted(crossed)


def test_sixteen_cases_fall_into_six_classes_up_to_rotation():
    classes = {min(((c << r) | (c >> (4 - r))) & 15 for r in range(4)) for c in range(16)}
    assert len(classes) == 6
    assert sorted(sq.AMBIGUOUS_CASES) == [c for c in range(16) if c in (0b0101, 0b1010)]


# ------------------------------------------------------------------------------------------------
# Kernel against the reference
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["decider", "classic"])
@pytest.mark.parametrize(
    "field",
    [
        dg.white_noise(size=24, seed=3, ndim=2).data,
        dg.smooth_noise(size=32, seed=1, sigma=1.5, ndim=2).data,
        dg.saddle2d().data,
        dg.hills2d(size=20, seed=4).data,
    ],
    ids=["white", "smooth", "saddle", "hills"],
)
def test_segments_match_the_reference(field, method):
    iso = 0.05 if field.shape == (21, 21) else 0.0
    if field.shape == (21, 21):
        iso = -0.05  # the decider joins here, so the two methods really differ
    got = contour_segments(field, iso, method=method)
    want = reference_segments(field, iso, method)
    assert len(got) == len(want) > 0
    assert as_segment_set(got) == as_segment_set(want)


@pytest.mark.parametrize("method", ["decider", "classic"])
def test_polylines_match_the_reference(method):
    f = dg.white_noise(size=20, seed=7, ndim=2).data
    got = marching_squares(f, 0.1, method=method)
    want = reference_polylines(f, 0.1, method)
    assert sorted(map(canonical, got)) == sorted(map(canonical, want))


@settings(max_examples=60, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(2, 7), st.integers(2, 7)),
        # Away from the iso-value: near-ties round vertices onto samples (tested separately).
        elements=st.floats(-1, 1, allow_nan=False, width=32).filter(lambda v: abs(v) > 1e-3),
    ),
    st.sampled_from(["decider", "classic"]),
)
def test_random_small_grids_match_the_reference(f, method):
    got = contour_segments(f, 0.0, method=method)
    want = reference_segments(f, 0.0, method)
    assert as_segment_set(got) == as_segment_set(want)


# ------------------------------------------------------------------------------------------------
# Geometry: vertices on the level set, closed curves closed
# ------------------------------------------------------------------------------------------------


def test_circle_vertices_lie_on_the_circle_and_converge_quadratically():
    errors = []
    for size in (17, 33, 65, 129):
        vol = dg.circle2d(size=size, radius=0.6)
        (loop,) = marching_squares(vol, 0.0)
        r = np.hypot(loop[:, 0], loop[:, 1])
        h = float(vol.spacing[0])
        errors.append(np.abs(r - 0.6).max())
        # Interpolating |x| - r linearly along an edge errs by at most ~h^2 / (2 r).
        assert errors[-1] < h * h / (2 * 0.6) + 1e-6, (size, errors[-1])
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert (ratios > 3.0).all(), ratios  # halving h quarters the error


def test_midpoints_would_be_first_order_only():
    """The interpolated vertex beats the edge midpoint by orders of magnitude on a fine grid."""
    vol = dg.circle2d(size=129)
    (loop,) = marching_squares(vol, 0.0)
    h = vol.spacing[0]
    idx = (loop - vol.origin) / h
    midpoints = vol.origin + np.where(np.abs(idx - np.round(idx)) > 1e-9, np.floor(idx) + 0.5, idx) * h
    err_mid = np.abs(np.hypot(*midpoints.T) - 0.6).max()
    err_lin = np.abs(np.hypot(*loop.T) - 0.6).max()
    assert err_mid > 0.2 * h and err_lin < 0.01 * h


@pytest.mark.parametrize(("a", "b"), [(0.8, 0.4), (0.3, 0.7)])
def test_ellipse_vertices_approach_the_level_set_with_refinement(a, b):
    errors = []
    for size in (21, 41, 81):
        vol = Volume(np.zeros((size, size)), origin=-1.0, spacing=2.0 / (size - 1))
        x, y = vol.grid()
        f = np.sqrt((x / a) ** 2 + (y / b) ** 2)  # level 1 is the ellipse
        (loop,) = marching_squares(vol.with_data(f), 1.0)
        assert np.array_equal(loop[0], loop[-1])
        errors.append(np.abs(np.sqrt((loop[:, 0] / a) ** 2 + (loop[:, 1] / b) ** 2) - 1).max())
    assert errors[0] > errors[1] > errors[2] and errors[2] < 2e-3


def test_world_coordinates_from_spacing_origin_or_a_volume():
    f = dg.hills2d(size=24, seed=1).data
    base = marching_squares(f, 0.2)
    moved = marching_squares(f, 0.2, spacing=(0.5, 2.0), origin=(10.0, -3.0))
    vol = marching_squares(Volume(f, origin=(10.0, -3.0), spacing=(0.5, 2.0)), 0.2)
    assert len(base) == len(moved) == len(vol) > 0
    for a, b, c in zip(base, moved, vol, strict=True):
        np.testing.assert_allclose(b, a * [0.5, 2.0] + [10.0, -3.0])
        np.testing.assert_array_equal(b, c)
        assert a.dtype == np.float64 and a.ndim == 2 and a.shape[1] == 2


def test_closed_inside_open_on_the_border():
    f = dg.hills2d(size=48, seed=0).data
    lines = marching_squares(f, 0.1)
    nx, ny = f.shape
    on_border = lambda p: p[0] in (0, nx - 1) or p[1] in (0, ny - 1)  # noqa: E731
    assert any(np.array_equal(L[0], L[-1]) for L in lines)
    assert any(not np.array_equal(L[0], L[-1]) for L in lines)
    for line in lines:
        if np.array_equal(line[0], line[-1]):
            assert len(line) >= 4
            assert len({tuple(p) for p in line[:-1]}) == len(line) - 1  # no point repeats inside
        else:
            assert on_border(line[0]) and on_border(line[-1])
            assert not any(on_border(p) for p in line[1:-1])


def test_iso_outside_the_range_gives_no_lines():
    f = dg.hills2d(size=16).data
    assert marching_squares(f, 10.0) == [] and marching_squares(f, -10.0) == []
    assert contour_segments(f, 10.0).shape == (0, 2, 2)


# ------------------------------------------------------------------------------------------------
# Topology: shared vertices, no duplicates, no dangling ends, orientation
# ------------------------------------------------------------------------------------------------


def check_manifold(lines, shape):
    """Every interior vertex has one segment in and one out; no duplicates, no zero lengths."""
    segs = segments_of(lines)
    assert all(a != b for a, b in segs), "zero-length segment"
    undirected = Counter(frozenset(s) for s in segs)
    assert max(undirected.values(), default=1) == 1, "duplicate segment"
    outs = Counter(a for a, _ in segs)
    ins = Counter(b for _, b in segs)
    nx, ny = shape
    for p in set(outs) | set(ins):
        interior = 0 < p[0] < nx - 1 and 0 < p[1] < ny - 1
        if interior:
            assert outs[p] == ins[p] == 1, f"vertex {p}: {ins[p]} in, {outs[p]} out"
        else:
            assert outs[p] + ins[p] == 1, f"border vertex {p} shared by {outs[p] + ins[p]} segments"
    return segs


@pytest.mark.parametrize("method", ["decider", "classic"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_white_noise_every_interior_endpoint_is_shared_by_two_segments(seed, method):
    f = dg.white_noise(size=64, seed=seed, ndim=2).data
    ambiguous = np.isin(square_case_index(f, 0.0), [5, 10]).sum()
    assert ambiguous > 100  # the test exercises the decision
    segs = check_manifold(marching_squares(f, 0.0, method=method), f.shape)
    assert len(segs) > 1000


@settings(max_examples=60, deadline=None)
@given(
    arrays(
        np.float32,
        st.tuples(st.integers(2, 9), st.integers(2, 9)),
        elements=st.floats(-1, 1, allow_nan=False, width=32),
    ),
    st.floats(-0.9, 0.9),
)
def test_random_grids_are_manifold(f, iso):
    # Ties and near-ties (tested below) may let two lines touch at a sample; here none.
    assume(np.abs(f.astype(np.float64) - iso).min() > 1e-6)
    check_manifold(marching_squares(f, iso), f.shape)


@settings(max_examples=100, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(2, 6), st.integers(2, 6)),
        elements=st.sampled_from([-1.0, -1e-300, -1e-40, 0.0, 1e-40, 1e-300, 1.0]),
    ),
    st.sampled_from([0.0, 1e-40, -1e-40, 5e-324]),
)
def test_near_ties_are_repaired_like_ties(f, iso):
    """Values a hair from the iso-value round vertices exactly onto samples: still clean."""
    check_tie_invariants(marching_squares(f, iso), f.shape)


def test_near_tie_twins_along_a_cell_diagonal_cancel():
    # Cell (1, 1) is ambiguous with all four vertices rounded onto its two below corners (2, 1)
    # and (1, 2): the two segments of the fixed choice would run both ways along the diagonal.
    f = np.array([[1e-40, 2.0, -1e-300], [1e-40, 1e-40, -5e-324], [-1e-40, -1e-300, 1.0]])
    for method in ("classic", "decider"):
        segs = check_tie_invariants(marching_squares(f, 5e-324, method=method), f.shape)
        assert ((1.0, 2.0), (2.0, 1.0)) not in segs and ((2.0, 1.0), (1.0, 2.0)) not in segs


def test_orientation_higher_values_on_the_left():
    vol = dg.hills2d(size=96, seed=2)
    gx, gy = np.gradient(vol.data.astype(np.float64), *vol.spacing)
    segs = contour_segments(vol, 0.15)
    assert len(segs) > 100
    d = segs[:, 1] - segs[:, 0]
    mid = (segs[:, 0] + segs[:, 1]) / 2
    i, j = np.round((mid - vol.origin) / vol.spacing).astype(int).T
    # The left normal of the walking direction, (-dy, dx), points uphill.
    uphill = -d[:, 1] * gx[i, j] + d[:, 0] * gy[i, j]
    assert (uphill > 0).all()


def test_loops_around_a_peak_run_counter_clockwise_around_a_pit_clockwise():
    def signed_area(line):
        x, y = line[:, 0], line[:, 1]
        return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))

    vol = dg.circle2d(size=33)
    (pit,) = marching_squares(vol, 0.0)  # the inside is lower: a pit
    (peak,) = marching_squares(vol.with_data(-vol.data), 0.0)
    area = np.pi * 0.6**2
    assert signed_area(pit) == pytest.approx(-area, rel=0.02)
    assert signed_area(peak) == pytest.approx(area, rel=0.02)


# ------------------------------------------------------------------------------------------------
# Ambiguity: the decider against a fixed choice
# ------------------------------------------------------------------------------------------------


def test_classic_differs_from_the_decider_exactly_on_ambiguous_cells():
    vol = dg.saddle2d()  # 16 saddle cells at the centres, saddle value exactly 0
    for iso, differ in ((-0.05, True), (0.05, False)):
        cases = square_case_index(vol, iso)
        ambiguous = {tuple(c) for c in np.argwhere(np.isin(cases, [5, 10]))}
        assert len(ambiguous) == 16
        by_cell = {}
        for method in ("decider", "classic"):
            for seg in contour_segments(vol.data, iso, method=method):
                by_cell.setdefault((method, cell_of(seg)), set()).add(tuple(np.round(seg.ravel(), 9)))
        cells = {cell for _, cell in by_cell}
        changed = {c for c in cells if by_cell.get(("decider", c)) != by_cell.get(("classic", c))}
        assert changed == (ambiguous if differ else set())


def test_decider_gives_the_true_topology_of_the_egg_crate():
    vol = dg.saddle2d()
    # Above +0.05 the bumps are separate: one closed loop each (9 inside, plus border pieces).
    # Below -0.05 the pits are separate, so the decider cuts them off one by one as well.
    for iso in (0.05, -0.05):
        loops = [L for L in marching_squares(vol, iso) if np.array_equal(L[0], L[-1])]
        centres = np.array([L[:-1].mean(axis=0) for L in loops])
        value = np.cos(2 * np.pi * centres[:, 0]) * np.cos(2 * np.pi * centres[:, 1])
        assert (np.sign(value) == np.sign(iso)).all()
        # The fixed choice always separates the above corners: right for iso > 0 only. Below 0
        # it joins the pits and cuts off the bumps instead, the wrong topology.
        classic = [L for L in marching_squares(vol, iso, method="classic") if np.array_equal(L[0], L[-1])]
        centres = np.array([L[:-1].mean(axis=0) for L in classic])
        value = np.cos(2 * np.pi * centres[:, 0]) * np.cos(2 * np.pi * centres[:, 1])
        assert (value > 0).all()


def test_decide_ambiguous_agrees_with_the_interpolants_connected_components():
    from scipy import ndimage

    rng = np.random.default_rng(5)
    u = np.linspace(0, 1, 201)
    uu, vv = np.meshgrid(u, u, indexing="ij")
    checked = 0
    while checked < 40:
        hi = rng.uniform(0.1, 1, size=2)
        lo = rng.uniform(-1, -0.1, size=2)
        f0, f1, f2, f3 = hi[0], lo[0], hi[1], lo[1]
        s = saddle_value(f0, f1, f2, f3)
        if abs(s) < 0.02:
            continue  # too close to call on a sampled grid
        bil = f0 * (1 - uu) * (1 - vv) + f1 * uu * (1 - vv) + f2 * uu * vv + f3 * (1 - uu) * vv
        _, parts = ndimage.label(bil >= 0)  # 4-connected pieces of the above region
        assert decide_ambiguous(f0, f1, f2, f3, 0.0) == (parts == 1)
        assert decide_ambiguous(f1, f2, f3, f0, 0.0) == (parts == 1)  # the same cell as case 10
        checked += 1


def test_saddle_value_is_where_the_bilinear_gradient_vanishes():
    rng = np.random.default_rng(2)
    for _ in range(20):
        f0, f1, f2, f3 = rng.normal(size=4)
        # f(u, v) = f0 + (f1 - f0) u + (f3 - f0) v + k u v, k = f0 - f1 + f2 - f3
        k = f0 - f1 + f2 - f3
        u, v = -(f3 - f0) / k, -(f1 - f0) / k
        value = f0 + (f1 - f0) * u + (f3 - f0) * v + k * u * v
        assert saddle_value(f0, f1, f2, f3) == pytest.approx(value, rel=1e-9, abs=1e-12)
    assert np.isnan(saddle_value(1.0, 2.0, 3.0, 2.0))  # a plane: no saddle
    out = saddle_value(np.ones(3), -np.ones(3), np.ones(3), -np.ones(3))
    assert out.shape == (3,) and (out == 0).all()


# ------------------------------------------------------------------------------------------------
# The step functions
# ------------------------------------------------------------------------------------------------


def test_square_case_index_bits():
    f = np.zeros((2, 2))
    for k, (di, dj) in enumerate(sq.CORNER_OFFSETS):
        g = f.copy()
        g[di, dj] = 1.0
        assert square_case_index(g, 0.5)[0, 0] == 1 << k
    field = dg.white_noise(size=9, seed=4, ndim=2).data
    cases = square_case_index(field, 0.1)
    b = (field >= 0.1).astype(int)
    manual = b[:-1, :-1] + 2 * b[1:, :-1] + 4 * b[1:, 1:] + 8 * b[:-1, 1:]
    np.testing.assert_array_equal(cases, manual)
    assert square_case_index(np.array([[1, 1], [1, 1]], dtype=np.int16), 1)[0, 0] == 15  # >= iso is above


def test_edge_crossing():
    assert edge_crossing(0.0, 4.0, 1.0) == 0.25
    assert edge_crossing(4.0, 0.0, 1.0) == 0.75
    assert edge_crossing(2.0, 2.0, 1.0) != edge_crossing(2.0, 2.0, 1.0)  # not crossed: NaN
    np.testing.assert_array_equal(edge_crossing([0.0, 1.0], [1.0, 0.0], 1.0), [1.0, 0.0])  # ties
    assert edge_crossing(np.zeros((2, 3)), np.ones((2, 3)), 0.5).shape == (2, 3)


# ------------------------------------------------------------------------------------------------
# Ties: samples equal to the iso-value (integer fields)
# ------------------------------------------------------------------------------------------------


def test_a_single_sample_touching_iso_gives_nothing():
    f = np.zeros((5, 5))
    f[2, 2] = 1.0
    assert marching_squares(f, 1.0) == []
    f[0, 0] = 1.0  # on the border too
    assert marching_squares(f, 1.0) == []


def test_a_step_at_iso_is_one_straight_line_through_the_samples():
    f = np.repeat(np.array([0, 0, 1, 1, 2], dtype=np.int16)[:, None], 6, axis=1)
    (line,) = marching_squares(f, 1)
    np.testing.assert_array_equal(line, np.column_stack([np.full(6, 2.0), np.arange(6.0)])[::-1])


def test_a_ridge_at_iso_with_lower_sides_has_zero_width_and_gives_nothing():
    f = -np.abs(np.arange(7) - 3)[:, None] * np.ones((1, 5))
    assert marching_squares(f, 0.0) == []
    # A whisker of such samples on a blob leaves just the blob's outline.
    g = np.zeros((9, 9))
    g[1:4, 1:4] = 2.0
    whisker = g.copy()
    whisker[4:7, 2] = 1.0
    plain = sorted(map(tuple, segments_of(marching_squares(g, 1.0))))
    with_whisker = segments_of(marching_squares(whisker, 1.0))
    check_manifold(marching_squares(whisker, 1.0), g.shape)
    assert len(marching_squares(whisker, 1.0)) == 1
    # The whisker's base sample (4, 2) is in the above region (cells of non-zero area), so the
    # outline passes through it instead of the edge midpoint (3.5, 2); the rest is gone.
    expected = ({p for s in plain for p in s} - {(3.5, 2.0)}) | {(4.0, 2.0)}
    assert {p for s in with_whisker for p in s} == expected


def test_saddle_sample_at_iso_lines_touch_but_never_double():
    x, y = np.meshgrid(np.arange(-3, 4), np.arange(-3, 4), indexing="ij")
    f = (x * x - y * y).astype(np.int32)
    lines = marching_squares(f, 0)
    check_tie_invariants(lines, f.shape)
    # The level set is the two diagonals (samples with |x| = |y| are exactly 0); they cross at
    # the saddle sample (3, 3), where two lines touch: 2 in, 2 out.
    segs = segments_of(lines)
    assert Counter(b for _, b in segs)[(3.0, 3.0)] == Counter(a for a, _ in segs)[(3.0, 3.0)] == 2
    assert all(abs(abs(p[0] - 3) - abs(p[1] - 3)) < 1e-12 for s in segs for p in s)


def check_tie_invariants(lines, shape):
    """No zero-length or doubled segment; lines may touch at a sample, but never end inside."""
    segs = segments_of(lines)
    assert all(len(line) >= 2 for line in lines)
    assert all(a != b for a, b in segs), "zero-length segment"
    assert max(Counter(frozenset(s) for s in segs).values(), default=1) == 1, "duplicate segment"
    outs, ins = Counter(a for a, _ in segs), Counter(b for _, b in segs)
    nx, ny = shape
    for p in set(outs) | set(ins):
        if 0 < p[0] < nx - 1 and 0 < p[1] < ny - 1:
            assert outs[p] == ins[p], f"line ends inside at {p}"
    return segs


@settings(max_examples=150, deadline=None)
@given(
    arrays(np.int8, st.tuples(st.integers(2, 8), st.integers(2, 8)), elements=st.integers(0, 2)),
    st.sampled_from(["decider", "classic"]),
)
def test_integer_fields_with_ties_stay_clean(f, method):
    lines = marching_squares(f, 1, method=method)
    segs = check_tie_invariants(lines, f.shape)
    # The same lines as just below the iso-value, up to the repaired degeneracies: every vertex
    # is one of that contour's vertices.
    near = {tuple(np.round(p, 6)) for line in marching_squares(f.astype(float), 1 - 1e-9) for p in line}
    assert {tuple(np.round(p, 6)) for s in segs for p in s} <= near


# ------------------------------------------------------------------------------------------------
# Agreement with scikit-image on inputs without ambiguous cells
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("vol", "iso"),
    [(dg.circle2d(size=40), 0.0), (dg.hills2d(size=50, seed=3), 0.2), (dg.hills2d(size=50, seed=3), -0.3)],
    ids=["circle", "hills+", "hills-"],
)
def test_agrees_with_skimage_find_contours(vol, iso):
    measure = pytest.importorskip("skimage.measure")
    data = vol.data.astype(np.float64)
    assert not np.isin(square_case_index(data, iso), [5, 10]).any()
    ours = marching_squares(data, iso)  # index coordinates (x, y) = skimage's (row, col)
    theirs = measure.find_contours(data, iso)
    assert len(ours) == len(theirs) > 0

    def points(lines):
        return sorted({tuple(np.round(p, 9)) for line in lines for p in line})

    assert points(ours) == points(theirs)
    assert sorted(len(L) for L in ours) == sorted(len(L) for L in theirs)


# ------------------------------------------------------------------------------------------------
# Inputs
# ------------------------------------------------------------------------------------------------


def test_dtypes_are_accepted():
    f = dg.hills2d(size=20).data
    ref = marching_squares(f.astype(np.float64), 0.0)
    for dtype in (np.float32, np.float16):
        assert len(marching_squares(f.astype(dtype), 0.0)) == len(ref)
    mask = f > 0
    lines = marching_squares(mask, 0.5)
    assert lines and all(np.isin(np.round((L % 1) * 2, 9), [0, 1]).all() for L in lines)  # midpoints
    assert marching_squares(np.arange(12).reshape(3, 4), 5.5)


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"field": np.zeros((3, 3, 3))}, ValueError, "field must be a 2D"),
        ({"field": np.zeros(5)}, ValueError, "field"),
        ({"field": np.zeros((1, 5))}, ValueError, "field needs at least 2"),
        ({"field": np.array([[0.0, np.nan], [1.0, 2.0]])}, ValueError, "field contains 1 non-finite"),
        ({"field": np.array([["a", "b"], ["c", "d"]])}, TypeError, "field must hold real numbers"),
        ({"iso": float("nan")}, ValueError, "iso must be finite"),
        ({"iso": "0.5"}, TypeError, "iso must be a real number"),
        ({"method": "fast"}, ValueError, "method must be one of 'decider', 'classic'"),
        ({"spacing": 0.0}, ValueError, "spacing must be > 0"),
        ({"spacing": (1.0, 2.0, 3.0)}, ValueError, "spacing must have 2 components"),
        ({"origin": (0.0, np.inf)}, ValueError, "origin must be finite"),
        ({"field": Volume(np.zeros((3, 3))), "spacing": 2.0}, TypeError, "field is a Volume"),
        ({"field": Volume(np.zeros((3, 3, 3)))}, ValueError, "field must be a 2D"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, words):
    args = {"field": np.zeros((3, 3)), "iso": 0.5, **kwargs}
    field, iso = args.pop("field"), args.pop("iso")
    with pytest.raises(error, match=words):
        marching_squares(field, iso, **args)


def test_helpers_validate_too():
    with pytest.raises(ValueError, match="field must be a 2D"):
        square_case_index(np.zeros(4), 0.0)
    with pytest.raises(ValueError, match="fa and fb must have the same shape"):
        edge_crossing(np.zeros(2), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="f2 contains non-finite"):
        saddle_value(1.0, 2.0, np.nan, 0.0)
    with pytest.raises(TypeError, match="iso must be a real number"):
        decide_ambiguous(1.0, 0.0, 1.0, 0.0, None)


def test_the_package_exposes_marching_squares():
    import volvis_edu

    assert volvis_edu.marching_squares is marching_squares


def test_benchmark_cases_run_on_tiny_inputs():
    """The benchmark's cases build, and every contender returns polylines (timings not asserted)."""
    from benchmarks import runner

    runner.load_cases()
    for name in ("squares_hills", "squares_smooth_noise", "squares_white_noise"):
        label, contenders = runner.CASES[name].make("tiny")
        assert "64^2" in label and next(iter(contenders)) == "volvis_edu.marching_squares"
        ours = contenders["volvis_edu.marching_squares"]()
        assert ours and all(line.shape[1] == 2 for line in ours)
        peer = contenders["skimage.measure.find_contours"]
        if peer is not None and name != "squares_white_noise":  # no ambiguous cells: same lines
            assert len(peer()) == len(ours)


def test_int64_vertex_ids_give_the_same_contour():
    """Grids with more than 2^31 edges use int64 vertex ids; the kernels agree with the int32 path."""
    from volvis_edu import _squares_kernels as kernels

    f = dg.white_noise(size=40, seed=9, ndim=2).data.astype(np.float64)
    results = []
    for dtype in (np.int32, np.int64):
        pos, nxt, n, border, n_border, _, n_ties = kernels.march_cells(
            f, 0.0, True, sq.build_case_table(), np.empty(0, dtype)
        )
        assert nxt.dtype == dtype and n_ties == 0
        points, offsets, closed = kernels.link_polylines(pos, nxt, n, border, n_border, 0.0, 0.0, 1.0, 1.0)
        results.append((points, offsets, closed))
    for a, b in zip(*results, strict=True):
        np.testing.assert_array_equal(a, b)
    lines = marching_squares(f, 0.0)
    np.testing.assert_array_equal(np.concatenate(lines), results[0][0])
