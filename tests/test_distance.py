"""Signed distance fields by fast marching: kernels against plain-Python references of the same
algorithms, accuracy against analytic distances (with observed orders of convergence) and
against scikit-fmm at the same order, the properties that are the truth (|grad d| = 1, the sign,
symmetry), and bad input naming the argument."""

import heapq
import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import datasets_gen
from volvis_edu import Volume, signed_distance
from volvis_edu.distance import (
    brute_force_distance,
    eikonal_update_2d,
    exact_distance_transform,
    fast_march,
    initial_band,
)

# ---------------------------------------------------------------------------------------------
# Plain-Python references of the same algorithms
# ---------------------------------------------------------------------------------------------


def reference_upwind(terms, rhs):
    """Largest root of sum alpha (T - t)^2 = rhs, adding terms in increasing t while T > t."""
    terms = sorted(terms)
    t0 = terms[0][0]
    used = [terms[0]]
    u = math.sqrt(rhs / terms[0][1])
    for t, a in terms[1:]:
        if u <= t - t0:
            break
        used.append((t, a))
        A = sum(w for _, w in used)
        B = sum(w * (s - t0) for s, w in used)
        C = sum(w * (s - t0) ** 2 for s, w in used) - rhs
        u = (B + math.sqrt(max(B * B - A * C, 0.0))) / A
    return t0 + u


def reference_fast_march(
    initial, spacing, order=1, side=None, speed=None, update="eikonal", neighbours="face", side_is_sign=False
):
    """Fast marching with heapq and lazy deletion, on dicts of grid indices: the same algorithm
    as the kernel (KNOWN start values frozen, upwind update from KNOWN neighbours; second order:
    a far sample where ``side`` differs is skipped, or, with ``side_is_sign``, taken as -T, and
    accepting p revisits the TRIAL sample two steps beyond a KNOWN neighbour), written
    independently of it."""
    initial = np.asarray(initial, dtype=float)
    shape = initial.shape
    ndim = initial.ndim
    T = {idx: float(initial[idx]) for idx in np.ndindex(shape)}
    known = {idx for idx, v in T.items() if math.isfinite(v)}
    F = (lambda idx: 1.0) if speed is None else (lambda idx: float(speed[idx]))

    def inside(idx):
        return all(0 <= c < n for c, n in zip(idx, shape, strict=True))

    def shift(idx, axis, k):
        out = list(idx)
        out[axis] += k
        return tuple(out)

    def eikonal(q):
        terms = []
        for b in range(ndim):
            cands = [
                (T[shift(q, b, d)], d) for d in (-1, 1) if inside(shift(q, b, d)) and shift(q, b, d) in known
            ]
            if not cands:
                continue
            t1, d = min(cands, key=lambda c: (c[0], c[1]))
            h = spacing[b]
            term = (t1, 1 / h**2)
            q2 = shift(q, b, 2 * d)
            if order == 2 and inside(q2) and q2 in known:
                t2 = T[q2]
                if side is not None and side[q2] != side[q]:
                    t2 = -t2 if side_is_sign else math.inf  # across the kink: signed, or not at all
                if t2 <= t1:
                    term = ((4 * t1 - t2) / 3, 9 / (4 * h**2))
            terms.append(term)
        return reference_upwind(terms, 1 / F(q) ** 2)

    if update == "dijkstra":
        steps = [o for o in itertools.product((-1, 0, 1), repeat=ndim) if any(o)]
        if neighbours == "face":
            steps = [o for o in steps if sum(map(abs, o)) == 1]
    else:
        steps = [o for o in itertools.product((-1, 0, 1), repeat=ndim) if sum(map(abs, o)) == 1]

    heap = []

    def relax(p):
        for o in steps:
            q = tuple(c + d for c, d in zip(p, o, strict=True))
            if inside(q) and q in known and update == "eikonal" and order == 2:
                # p is the far sample of the second-order stencil of the sample beyond q
                q = tuple(c + d for c, d in zip(q, o, strict=True))
                if not inside(q) or q in known or T[q] == math.inf:
                    continue  # only a TRIAL sample is revisited
            if not inside(q) or q in known:
                continue
            if update == "dijkstra":
                value = T[p] + math.sqrt(sum((d * h) ** 2 for d, h in zip(o, spacing, strict=True))) / F(q)
            else:
                value = eikonal(q)
            if value < T[q]:
                T[q] = value
                heapq.heappush(heap, (value, q))

    for p in sorted(known):
        relax(p)
    while heap:
        value, p = heapq.heappop(heap)
        if p in known or value > T[p]:
            continue  # a stale entry: p was accepted already, or got a smaller value later
        known.add(p)
        relax(p)
    out = np.full(shape, np.inf)
    for idx in known:
        out[idx] = T[idx]
    return out


def reference_initial_band(phi, spacing):
    """Vectorised NumPy version of the sub-cell initialisation (see distance.initial_band)."""
    phi = np.asarray(phi, dtype=float)
    inside = phi < 0
    g2 = np.zeros(phi.shape)
    crossed_any = np.zeros(phi.shape, bool)
    for a, h in enumerate(spacing):
        pad_v = np.moveaxis(phi, a, 0)
        pad_in = np.moveaxis(inside, a, 0)
        lo = np.full(pad_v.shape, np.nan)
        hi = np.full(pad_v.shape, np.nan)
        lo[1:] = pad_v[:-1]
        hi[:-1] = pad_v[1:]
        lo_in = np.zeros(pad_v.shape, bool)
        hi_in = np.zeros(pad_v.shape, bool)
        lo_in[1:] = pad_in[:-1]
        hi_in[:-1] = pad_in[1:]
        lo_cross = ~np.isnan(lo) & (lo_in != pad_in)
        hi_cross = ~np.isnan(hi) & (hi_in != pad_in)
        slope = np.maximum(
            np.where(lo_cross, np.abs(pad_v - lo) / h, 0), np.where(hi_cross, np.abs(hi - pad_v) / h, 0)
        )
        d_lo = (pad_v - lo) / h
        d_hi = (hi - pad_v) / h
        minmod = np.where(d_lo * d_hi <= 0, 0.0, np.where(np.abs(d_lo) < np.abs(d_hi), d_lo, d_hi))
        one_sided = np.where(np.isnan(d_lo), np.nan_to_num(d_hi), np.where(np.isnan(d_hi), d_lo, minmod))
        crossed = lo_cross | hi_cross
        g = np.where(crossed, slope, one_sided)
        g2 += np.moveaxis(g**2, 0, a)
        crossed_any |= np.moveaxis(crossed, 0, a)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(crossed_any, np.abs(phi) / np.sqrt(g2), np.inf)
    return np.where(phi == 0, 0.0, out)


# ---------------------------------------------------------------------------------------------
# Analytic distances
# ---------------------------------------------------------------------------------------------


def grid(n, ndim, lo=-1.0, hi=1.0):
    axis = np.linspace(lo, hi, n)
    return np.meshgrid(*[axis] * ndim, indexing="ij"), axis[1] - axis[0]


def ball(G, c, r):
    return np.sqrt(sum((g - ci) ** 2 for g, ci in zip(G, c, strict=True))) - r


def box(G, c, b):
    """Exact signed distance to an axis-aligned box (centre c, half-sizes b), corners included."""
    q = [np.abs(g - ci) - bi for g, ci, bi in zip(G, c, b, strict=True)]
    outside = np.sqrt(sum(np.maximum(qi, 0) ** 2 for qi in q))
    return outside + np.minimum(np.maximum.reduce(q), 0)


def two_ball_union(G, c1, r1, c2, r2):
    """Exact signed distance to the union of two overlapping balls (inside too: min(d1, d2) is
    exact only outside). The boundary is S1 outside B2 plus S2 outside B1: the nearest boundary
    point is a radial projection if it survives, else on the circle where the spheres meet."""
    P = np.stack(G, -1)
    c1, c2 = np.asarray(c1, float), np.asarray(c2, float)
    d1, d2 = np.linalg.norm(P - c1, axis=-1), np.linalg.norm(P - c2, axis=-1)
    q1 = c1 + r1 * (P - c1) / d1[..., None]
    q2 = c2 + r2 * (P - c2) / d2[..., None]
    best = np.full(d1.shape, np.inf)
    best = np.where(np.linalg.norm(q1 - c2, axis=-1) >= r2, np.minimum(best, np.abs(d1 - r1)), best)
    best = np.where(np.linalg.norm(q2 - c1, axis=-1) >= r1, np.minimum(best, np.abs(d2 - r2)), best)
    length = np.linalg.norm(c2 - c1)
    n = (c2 - c1) / length
    a = (length**2 + r1**2 - r2**2) / (2 * length)
    rho = math.sqrt(r1**2 - a**2)
    v = P - (c1 + a * n)
    z = v @ n
    w = np.linalg.norm(v - z[..., None] * n, axis=-1)
    best = np.minimum(best, np.sqrt(z**2 + (w - rho) ** 2))
    return np.where((d1 < r1) | (d2 < r2), -best, best)


C2, C3 = (0.013, -0.021), (0.013, -0.021, 0.007)
SHAPES = {
    # name: (ndim, phi given to signed_distance, exact signed distance)
    "circle": (2, lambda G: ball(G, C2, 0.6), lambda G: ball(G, C2, 0.6)),
    "two circles": (
        2,
        lambda G: np.minimum(ball(G, (-0.25, 0.02), 0.45), ball(G, (0.3, 0.05), 0.35)),
        lambda G: two_ball_union(G, (-0.25, 0.02), 0.45, (0.3, 0.05), 0.35),
    ),
    "rectangle": (
        2,
        lambda G: box(G, (0.02, -0.03), (0.5, 0.35)),
        lambda G: box(G, (0.02, -0.03), (0.5, 0.35)),
    ),
    "sphere": (3, lambda G: ball(G, C3, 0.6), lambda G: ball(G, C3, 0.6)),
    "two spheres": (
        3,
        lambda G: np.minimum(ball(G, (-0.25, 0.02, 0.01), 0.45), ball(G, (0.3, 0.05, -0.02), 0.35)),
        lambda G: two_ball_union(G, (-0.25, 0.02, 0.01), 0.45, (0.3, 0.05, -0.02), 0.35),
    ),
    "box": (
        3,
        lambda G: box(G, (0.02, -0.03, 0.01), (0.5, 0.35, 0.4)),
        lambda G: box(G, (0.02, -0.03, 0.01), (0.5, 0.35, 0.4)),
    ),
}


def errors(name, n, order):
    ndim, phi_f, exact_f = SHAPES[name]
    G, h = grid(n, ndim)
    exact = exact_f(G)
    d = signed_distance(phi_f(G), spacing=h, order=order)
    err = np.abs(d - exact)
    band = np.abs(exact) < 5 * h
    return {
        "h": h,
        "band max": err[band].max(),
        "band mean": err[band].mean(),
        "max": err.max(),
        "mean": err.mean(),
    }


def observed_order(name, sizes, order, measure):
    e = [errors(name, n, order) for n in sizes]
    return [math.log(a[measure] / b[measure]) / math.log(a["h"] / b["h"]) for a, b in itertools.pairwise(e)]


# ---------------------------------------------------------------------------------------------
# The local update
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("tx", "ty", "h"),
    [
        (0.0, 0.0, 1.0),
        (0.3, 0.0, 1.0),
        (2.0, 2.9, 1.0),
        (1.0, 2.2, 1.0),
        (0.0, 1.3, 1.0),
        (5.0, math.inf, 0.5),
        (1.0, 1.1, 0.25),
    ],
)
def test_eikonal_update_2d_is_the_causal_root(tx, ty, h):
    a, b = min(tx, ty), max(tx, ty)
    # closed form: both neighbours upwind only if they differ by less than h
    expected = (a + b + math.sqrt(2 * h * h - (a - b) ** 2)) / 2 if b - a < h else a + h
    assert eikonal_update_2d(tx, ty, h) == pytest.approx(expected, rel=1e-14)
    T = eikonal_update_2d(tx, ty, h)
    assert T >= b or b - a >= h  # causal: never below a neighbour it uses


def test_eikonal_update_2d_both_missing_is_inf_and_bad_input_is_named():
    assert eikonal_update_2d(math.inf, math.inf) == math.inf
    with pytest.raises(ValueError, match="tx"):
        eikonal_update_2d(math.nan, 0.0)
    with pytest.raises(TypeError, match="ty"):
        eikonal_update_2d(0.0, "1")
    with pytest.raises(ValueError, match="h must be > 0"):
        eikonal_update_2d(0.0, 0.0, -1.0)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0, 5), min_size=1, max_size=3),
    st.lists(st.floats(0.2, 3), min_size=3, max_size=3),
    st.floats(0.25, 4),
)
def test_the_kernel_solver_matches_the_reference_and_satisfies_the_quadratic(ts, hs, rhs):
    from volvis_edu._distance_kernels import solve_upwind

    alphas = [1 / h**2 for h in hs[: len(ts)]]
    padded = [*ts, 0.0, 0.0][:3], [*alphas, 1.0, 1.0][:3]
    T = solve_upwind(
        padded[0][0], padded[1][0], padded[0][1], padded[1][1], padded[0][2], padded[1][2], len(ts), rhs
    )
    assert T == pytest.approx(reference_upwind(list(zip(ts, alphas, strict=True)), rhs), rel=1e-12, abs=1e-12)
    used = [(t, a) for t, a in zip(ts, alphas, strict=True) if t < T]
    assert sum(a * (T - t) ** 2 for t, a in used) == pytest.approx(rhs, rel=1e-9)


# ---------------------------------------------------------------------------------------------
# The kernel against the plain-Python reference of the same algorithm
# ---------------------------------------------------------------------------------------------


def random_sources(rng, shape, k):
    initial = np.full(shape, np.inf)
    for idx in rng.choice(np.prod(shape), size=k, replace=False):
        initial[np.unravel_index(idx, shape)] = rng.uniform(0, 0.5)
    return initial


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize(
    ("shape", "spacing"), [((9, 11), (1.0, 1.0)), ((7, 10), (0.5, 1.3)), ((6, 7, 5), (1.0, 0.7, 1.2))]
)
def test_fast_march_matches_the_python_reference(shape, spacing, order):
    rng = np.random.default_rng(sum(shape) + order)
    for k in (1, 3):
        initial = random_sources(rng, shape, k)
        ours = fast_march(initial, spacing=spacing, order=order)
        ref = reference_fast_march(initial, spacing, order, side=np.isfinite(initial))
        np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("neighbours", ["face", "all"])
def test_dijkstra_matches_the_python_reference(neighbours):
    rng = np.random.default_rng(5)
    for shape, spacing in [((8, 9), (1.0, 0.6)), ((5, 6, 4), (1.0, 1.0, 2.0))]:
        initial = random_sources(rng, shape, 2)
        speed = rng.uniform(0.5, 2.0, size=shape)
        ours = fast_march(initial, spacing=spacing, update="dijkstra", neighbours=neighbours, speed=speed)
        ref = reference_fast_march(initial, spacing, update="dijkstra", neighbours=neighbours, speed=speed)
        np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)


def test_variable_speed_matches_the_reference():
    rng = np.random.default_rng(11)
    initial = random_sources(rng, (10, 8), 2)
    speed = rng.uniform(0.3, 3.0, size=(10, 8))
    for order in (1, 2):
        np.testing.assert_allclose(
            fast_march(initial, spacing=(0.4, 0.5), order=order, speed=speed),
            reference_fast_march(initial, (0.4, 0.5), order, side=np.isfinite(initial), speed=speed),
            rtol=1e-12,
        )


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize(
    ("n", "ndim", "shape"),
    [
        (13, 2, lambda G: np.minimum(ball(G, (-0.3, 0.1), 0.35), ball(G, (0.35, -0.2), 0.3))),
        # flat faces: fronts parallel to a grid line give exact ties in the heap
        (15, 2, lambda G: box(G, (0.02, -0.03), (0.5, 0.35))),
        (9, 3, lambda G: box(G, (0.02, -0.03, 0.01), (0.5, 0.35, 0.4))),
    ],
)
def test_signed_distance_march_matches_the_reference_with_the_side_rule(n, ndim, shape, order):
    """The whole of signed_distance: initial band, one march on both sides, sign."""
    G, h = grid(n, ndim)
    phi = shape(G)
    band = reference_initial_band(phi, (h,) * ndim)
    inside = phi < 0
    ref = reference_fast_march(band, (h,) * ndim, order, side=inside, side_is_sign=True)
    np.testing.assert_allclose(
        signed_distance(phi, spacing=h, order=order), np.where(inside, -ref, ref), rtol=1e-12
    )


def test_across_the_interface_the_second_order_stencil_takes_the_signed_value():
    """The unsigned distance has a kink at the surface, the signed one does not: with the far
    sample's sign (-T over there) the one-sided difference is that of a smooth function, and it
    beats both leaving the far sample out (first order there) and using its unsigned value."""
    G, h = grid(25, 2)
    exact = ball(G, (0.04, -0.03), 0.55)
    band, inside, near = reference_initial_band(exact, (h, h)), exact < 0, np.abs(exact) < 5 * h
    err = {}
    for name, kw in {
        "unsigned": {"side": None},
        "left out": {"side": inside},
        "signed": {"side": inside, "side_is_sign": True},
    }.items():
        T = reference_fast_march(band, (h, h), 2, **kw)
        e = np.abs(np.where(inside, -T, T) - exact)
        err[name] = (e[near].max(), e[near].mean())
    ours = signed_distance(exact, spacing=h, order=2)
    assert np.abs(ours - exact)[near].max() == pytest.approx(err["signed"][0], rel=1e-9)
    # measured (band max / h, band mean / h): 0.29, 0.069 | 0.13, 0.025 | 0.078, 0.015
    for k in (0, 1):
        assert err["signed"][k] < 0.7 * err["left out"][k] < 0.7 * err["unsigned"][k]


def test_a_symmetric_shape_gets_a_symmetric_field():
    """A box centred on the grid: its faces make fronts parallel to the grid lines, so the heap
    holds many exactly equal values. Accepting one may make it the far sample of another's
    second-order stencil; without revisiting that sample the result depends on which tie the
    heap hands out first, and mirror images differ (by up to 0.2 h before that was done)."""
    for n, ndim in ((65, 2), (33, 3)):
        h = 2.0 / (n - 1)
        axis = (np.arange(n) - (n - 1) / 2) * h  # exactly antisymmetric
        G = np.meshgrid(*[axis] * ndim, indexing="ij")
        phi = box(G, (0.0,) * ndim, (0.5, 0.35, 0.4)[:ndim])
        for order in (1, 2):
            d = signed_distance(phi, spacing=h, order=order)
            for a in range(ndim):
                np.testing.assert_allclose(d, np.flip(d, axis=a), rtol=0, atol=1e-9 * h)


def test_initial_band_matches_the_numpy_reference():
    rng = np.random.default_rng(3)
    for shape, spacing in [((12, 9), (1.0, 1.0)), ((8, 7, 9), (0.5, 1.0, 2.0))]:
        phi = datasets_gen.smooth_noise(
            size=shape, seed=int(rng.integers(100)), sigma=1.5, ndim=len(shape)
        ).data.astype(float)
        phi[2, 3] = 0.0  # a sample exactly on the interface
        np.testing.assert_allclose(
            initial_band(phi, spacing=spacing), reference_initial_band(phi, spacing), rtol=1e-14
        )


# ---------------------------------------------------------------------------------------------
# The references: brute force and the exact Euclidean distance transform
# ---------------------------------------------------------------------------------------------


def test_brute_force_is_min_over_sources_of_value_plus_distance():
    rng = np.random.default_rng(0)
    initial = random_sources(rng, (6, 7, 5), 4)
    spacing = np.array([0.5, 1.0, 1.5])
    idx = np.indices(initial.shape).reshape(3, -1).T * spacing
    src = np.argwhere(np.isfinite(initial))
    direct = (initial[tuple(src.T)] + np.linalg.norm(idx[:, None, :] - src[None] * spacing, axis=-1)).min(
        axis=1
    )
    np.testing.assert_allclose(brute_force_distance(initial, spacing=spacing).ravel(), direct, rtol=1e-14)


@pytest.mark.parametrize(
    ("shape", "spacing"), [((17, 23), (1.0, 1.0)), ((13, 9), (0.5, 1.7)), ((9, 11, 7), (1.0, 0.6, 1.4))]
)
def test_exact_distance_transform_equals_brute_force(shape, spacing):
    rng = np.random.default_rng(len(shape))
    for density in (0.02, 0.3):
        sources = rng.random(shape) < density
        sources.flat[0] = True
        expected = brute_force_distance(np.where(sources, 0.0, np.inf), spacing=spacing)
        np.testing.assert_allclose(
            exact_distance_transform(sources, spacing=spacing), expected, rtol=1e-12, atol=1e-12
        )


def test_exact_distance_transform_edge_cases():
    assert np.isinf(exact_distance_transform(np.zeros((3, 4), bool))).all()
    assert (exact_distance_transform(np.ones((3, 4), bool)) == 0).all()
    one = np.zeros((1, 6), bool)
    one[0, 4] = True
    np.testing.assert_array_equal(
        exact_distance_transform(one, spacing=2.0), [[8.0, 6.0, 4.0, 2.0, 0.0, 2.0]]
    )
    with pytest.raises(TypeError, match="sources must be a boolean mask"):
        exact_distance_transform(np.full((3, 3), 0.5))


# ---------------------------------------------------------------------------------------------
# The lecture's 5 x 5 example and the march's record
# ---------------------------------------------------------------------------------------------


def test_the_slide_is_8_neighbour_dijkstra_with_diagonal_sqrt2():
    ex = datasets_gen.fmm_example()
    T, rec = fast_march(ex.input_image, update="dijkstra", neighbours="all", record=True)
    np.testing.assert_array_equal(np.round(T, 1), ex.expected)  # the slide prints one decimal
    # the slide's second table is the initial heap: the neighbours of the surface pixels
    known, trial, _ = rec.state(0)
    np.testing.assert_array_equal(known, ex.mask)
    np.testing.assert_array_equal(
        np.round(np.where(np.isnan(trial), np.where(known, 0, np.inf), trial), 1), ex.initial
    )
    # and it is not the Euclidean distance: pixel (4, 2) is sqrt(5) from (2, 3), the slide says
    # 2.4 = 1 + sqrt(2)
    assert T[4, 2] == pytest.approx(1 + math.sqrt(2)) and ex.exact[4, 2] == pytest.approx(math.sqrt(5))


@pytest.mark.parametrize(("update", "order"), [("eikonal", 1), ("eikonal", 2), ("dijkstra", 1)])
def test_the_record_is_a_consistent_history(update, order):
    ex = datasets_gen.fmm_example()
    T, rec = fast_march(ex.input_image, update=update, order=order, record=True)
    assert rec.n_steps == 22  # every pixel but the 3 surface pixels is accepted once
    accepted_values = T.ravel()[rec.accepted]
    assert (np.diff(accepted_values) >= -1e-12).all()  # the front only moves forward
    for step in range(rec.n_steps + 1):
        known, trial, just = rec.state(step)
        assert known.sum() == 3 + step
        assert not (known & np.isfinite(trial)).any()
        heap = rec.heap(step)
        if step < rec.n_steps:
            # the next sample accepted is the heap's smallest entry, with its final value
            nxt = tuple(np.unravel_index(rec.accepted[step], T.shape))
            assert heap[0][0] == pytest.approx(T[nxt]) and T[nxt] == min(v for v, _ in heap)
        if just is not None:
            assert known[just]
    with pytest.raises(ValueError, match="step"):
        rec.state(rec.n_steps + 1)


# ---------------------------------------------------------------------------------------------
# Accuracy against analytic distances
# ---------------------------------------------------------------------------------------------


def test_dijkstra_on_the_grid_graph_is_not_euclidean_but_fast_marching_is_close():
    n = 41
    start = np.full((n, n), np.inf)
    start[0, 0] = 0.0
    i, j = np.indices((n, n))
    exact = np.hypot(i, j)
    manhattan = fast_march(start, update="dijkstra")
    octile = fast_march(start, update="dijkstra", neighbours="all")
    np.testing.assert_allclose(manhattan, i + j)
    np.testing.assert_allclose(octile, np.maximum(i, j) + (math.sqrt(2) - 1) * np.minimum(i, j))
    fmm = fast_march(start, order=2)
    far = exact > 10
    assert (manhattan - exact)[far].max() / exact[far].max() > 0.35  # 41% off along the diagonal
    assert (octile - exact)[far].max() > 1.0
    assert (np.abs(fmm - exact)[far] / exact[far]).max() < 0.04


def test_a_plane_is_exact_in_2d_and_3d_with_anisotropic_spacing():
    for spacing in [(0.5, 1.3), (0.7, 1.0, 0.4)]:
        shape = (40, 30) if len(spacing) == 2 else (24, 20, 28)
        coords = np.meshgrid(*[np.arange(n) * h for n, h in zip(shape, spacing, strict=True)], indexing="ij")
        normal = np.array([0.6, 0.8]) if len(spacing) == 2 else np.array([0.48, 0.6, 0.64])
        centre = [(m - 1) * h / 2 + 0.01 for m, h in zip(shape, spacing, strict=True)]
        plane = sum((c - o) * n for c, o, n in zip(coords, centre, normal, strict=True))
        # The upwind stencil reaches back toward the plane along every axis: where the box
        # between a sample and the plane's crossings of its axis lines lies inside the grid,
        # one-sided differences of a linear function are exact, and so is the march. Elsewhere
        # the distance is decided by parts of the plane outside the grid.
        reach = [c - plane / n for c, n in zip(coords, normal, strict=True)]
        seen = np.logical_and.reduce(
            [(r >= 2 * h) & (r <= (m - 3) * h) for r, h, m in zip(reach, spacing, shape, strict=True)]
        )
        assert seen.mean() > 0.15
        for order in (1, 2):
            d = signed_distance(plane, spacing=spacing, order=order)
            np.testing.assert_allclose(d[seen], plane[seen], atol=1e-12)


def test_circle_errors_are_small_and_second_order_is_better():
    first = errors("circle", 129, 1)
    second = errors("circle", 129, 2)
    h = first["h"]
    assert first["band max"] < 0.06 * h  # sub-cell start values, not a staircase
    # measured 0.0083 h; 0.016 h while the second-order stencil left out a far sample across the
    # circle instead of taking it with its sign
    assert second["band max"] < 0.012 * h
    assert second["mean"] < first["mean"] / 10 and second["max"] < first["max"] / 2


def test_the_error_falls_at_the_expected_order():
    # first order: error ~ h over the whole grid; second order: ~ h^2 (mean over the grid, and
    # the band's max error, where the sub-cell start values dominate)
    for name, sizes in (("circle", (65, 129, 257)), ("sphere", (33, 65))):
        assert all(0.8 < p < 1.3 for p in observed_order(name, sizes, 1, "mean")), name
        assert all(1.7 < p < 2.4 for p in observed_order(name, sizes, 2, "mean")), name
        assert all(1.7 < p < 2.4 for p in observed_order(name, sizes, 2, "band max")), name
    # a box: convex corners make the exterior a fan from a point (first order at best); concave
    # ones inside, and the crease where two spheres meet, bound the band's max error by ~h
    for name in ("box", "two spheres"):
        assert all(p > 1.6 for p in observed_order(name, (33, 65), 2, "band mean")), name
        e = errors(name, 65, 2)
        assert e["band max"] < 0.8 * e["h"] and e["max"] < 1.0 * e["h"]


def test_two_sphere_union_inside_is_not_min_of_distances():
    """signed_distance fixes the inside of min(d1, d2), which is not a distance there."""
    ndim, phi_f, exact_f = SHAPES["two spheres"]
    G, h = grid(49, ndim)
    phi, exact = phi_f(G), exact_f(G)
    d = signed_distance(phi, spacing=h)
    inside = exact < -4 * h
    assert np.abs(phi - exact)[inside].max() > 0.05  # the input is off by a lot inside
    assert np.abs(d - exact)[inside].max() < 0.6 * h


# ---------------------------------------------------------------------------------------------
# Against scikit-fmm (Sethian's method in C++, a dev dependency): error no larger, same order
# ---------------------------------------------------------------------------------------------

MEASURES = ("band max", "band mean", "max", "mean")


def skfmm_errors(name, n, order):
    skfmm = pytest.importorskip("skfmm")
    ndim, phi_f, exact_f = SHAPES[name]
    G, h = grid(n, ndim)
    exact = exact_f(G)
    err = np.abs(skfmm.distance(phi_f(G), dx=float(h), order=order) - exact)
    band = np.abs(exact) < 5 * h
    return {"band max": err[band].max(), "band mean": err[band].mean(), "max": err.max(), "mean": err.mean()}


def skfmm_start_values(phi, h):
    """scikit-fmm's start values, as its documentation of the method describes them: per axis
    the distance d_a to the nearer linearly interpolated crossing, then 1/d^2 = sum 1/d_a^2 over
    the crossing axes only (the others are left out, as if the gradient had no part there)."""
    inv = np.zeros(phi.shape)
    for a in range(phi.ndim):
        v = np.moveaxis(phi, a, 0)
        d = np.full(v.shape, np.inf)
        for src, dst in ((np.s_[1:], np.s_[:-1]), (np.s_[:-1], np.s_[1:])):
            nb = np.full(v.shape, np.nan)
            nb[dst] = v[src]
            with np.errstate(invalid="ignore", divide="ignore"):
                d = np.minimum(d, np.where(v * nb < 0, h * v / (v - nb), np.inf))
        inv += np.moveaxis(1 / d**2, 0, a)
    with np.errstate(divide="ignore"):
        return np.where(inv > 0, 1 / np.sqrt(inv), np.inf)


@pytest.mark.parametrize(
    ("name", "n"),
    [
        ("circle", 129),
        ("two circles", 129),
        ("rectangle", 129),
        ("sphere", 49),
        ("two spheres", 49),
        ("box", 49),
    ],
)
def test_error_is_no_larger_than_scikit_fmms_at_the_same_order(name, n):
    """Max and mean, in the band |d| < 5h and over the whole grid, orders 1 and 2. Corners (the
    rectangle and the box) were the hard case: ties in the heap and the second-order stencil
    next to the surface decide there. The one exception, order 1's whole-grid max on curved
    shapes, has its own test below."""
    curved = name not in ("rectangle", "box")
    for order in (1, 2):
        ours, theirs = errors(name, n, order), skfmm_errors(name, n, order)
        for measure in MEASURES:
            if order == 1 and measure == "max" and curved:
                continue
            # equal where both take the same stencils (corners, order 1 on flat faces): allow round-off
            assert ours[measure] <= theirs[measure] * (1 + 1e-9), (order, measure, ours, theirs)
        if curved and name in ("circle", "sphere"):
            # near a smooth surface the sub-cell start values pay off
            assert ours["band max"] < (0.7 if order == 1 else 0.2) * theirs["band max"]
            assert ours["band mean"] < (0.8 if order == 1 else 0.2) * theirs["band mean"]


def test_order_one_differs_from_scikit_fmm_only_in_its_start_values():
    """The one measure where scikit-fmm is ahead: order 1's whole-grid max on a curved shape,
    by about 2% (3% on a sphere). Inside a convex shape the first-order march underestimates
    |d| (its one-sided differences overestimate the slope of a concave T), most at the centre.
    scikit-fmm's start values are too large by up to ~0.3 h, which offsets part of that. Our
    start values are as good as the exact ones: with those the march's error is the same."""
    skfmm = pytest.importorskip("skfmm")
    G, h = grid(129, 2)
    exact = ball(G, C2, 0.6)
    inside = exact < 0
    ours_start = initial_band(exact, spacing=h)
    start = np.isfinite(ours_start)
    their_start = skfmm_start_values(exact, h)
    np.testing.assert_array_equal(np.isfinite(their_start), start)

    def march(values):
        T = fast_march(np.where(start, values, np.inf), spacing=h, order=1)
        return np.where(inside, -T, T)

    theirs = skfmm.distance(exact, dx=float(h), order=1)
    np.testing.assert_allclose(march(their_start), theirs, rtol=0, atol=1e-12)  # the same march
    ours = signed_distance(exact, spacing=h, order=1)
    np.testing.assert_array_equal(march(ours_start), ours)
    bias = (their_start - np.abs(exact))[start]
    assert np.abs(ours_start - np.abs(exact))[start].max() < 0.02 * h  # measured 0.007 h
    assert bias.max() > 0.2 * h and bias.mean() > 0.01 * h  # too large: measured 0.24 h, 0.023 h

    def worst(d):
        return np.abs(d - exact).max()

    assert worst(march(np.abs(exact))) == pytest.approx(worst(ours), rel=1e-3)
    at = np.unravel_index(np.abs(ours - exact).argmax(), exact.shape)
    assert exact[at] < -0.55 and abs(ours[at]) < abs(exact[at])  # near the centre, too small
    assert worst(ours) < 1.05 * worst(theirs)


# ---------------------------------------------------------------------------------------------
# Properties: the sign, |grad d| = 1 away from the medial axis
# ---------------------------------------------------------------------------------------------


def union_of_discs_exact(G, discs):
    """Exact signed distance to a union of discs. The boundary is made of arcs: the nearest point
    is a radial projection onto a circle if it lies outside every other disc, otherwise an arc's
    end, i.e. a point where two circles cross that lies outside every other disc."""
    X, Y = G
    inside = np.zeros(X.shape, bool)
    best = np.full(X.shape, np.inf)
    for i, (cx, cy, r) in enumerate(discs):
        d = np.hypot(X - cx, Y - cy)
        inside |= d < r
        # radial projection (at the centre itself every boundary point is as near: take one)
        ux = np.where(d > 0, (X - cx) / np.where(d > 0, d, 1), 1.0)
        uy = np.where(d > 0, (Y - cy) / np.where(d > 0, d, 1), 0.0)
        qx, qy = cx + r * ux, cy + r * uy
        free = np.ones(X.shape, bool)
        for j, (ox, oy, orr) in enumerate(discs):
            if j != i:
                free &= np.hypot(qx - ox, qy - oy) >= orr
        best = np.where(free, np.minimum(best, np.abs(d - r)), best)
    for (ax, ay, ar), (bx, by, br) in itertools.combinations(discs, 2):
        L = math.hypot(bx - ax, by - ay)
        if L == 0 or L >= ar + br or L <= abs(ar - br):
            continue  # the circles do not cross
        a = (L * L + ar * ar - br * br) / (2 * L)
        k = math.sqrt(ar * ar - a * a)
        ux, uy = (bx - ax) / L, (by - ay) / L
        for sgn in (-1, 1):
            px, py = ax + a * ux - sgn * k * uy, ay + a * uy + sgn * k * ux
            if all(math.hypot(px - ox, py - oy) >= orr - 1e-12 for ox, oy, orr in discs):
                best = np.minimum(best, np.hypot(X - px, Y - py))
    return np.where(inside, -best, best)


discs = st.lists(
    st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(0.15, 0.45)), min_size=1, max_size=3
)


def without_contained(shapes):
    """The balls that are not inside another one (those change nothing), duplicates dropped."""
    shapes = list(dict.fromkeys(shapes))
    return [
        s
        for i, s in enumerate(shapes)
        if not any(
            math.dist(s[:-1], o[:-1]) + s[-1] <= o[-1] and (s[-1] < o[-1] or j < i)
            for j, o in enumerate(shapes)
            if j != i
        )
    ]


def grid_resolves(shapes, n):
    """Whether n x n samples of [-1, 1]^2 see the union of discs as it is: no two circles within
    two samples of touching (a neck or a crease thinner than the grid), and the same number of
    inside and outside pieces as on a grid eight times finer (no hole that falls between samples)."""
    from scipy import ndimage

    h = 2 / (n - 1)
    for (ax, ay, ar), (bx, by, br) in itertools.combinations(shapes, 2):
        L = math.hypot(bx - ax, by - ay)
        if abs(L - (ar + br)) < 2 * h or abs(L - abs(ar - br)) < 2 * h:
            return False
    counts = []
    for m in (n, 8 * (n - 1) + 1):
        G, _ = grid(m, 2)
        inside = np.min([ball(G, (cx, cy), r) for cx, cy, r in shapes], axis=0) < 0
        counts.append((ndimage.label(inside)[1], ndimage.label(~inside)[1]))
    return counts[0] == counts[1]


@settings(max_examples=12, deadline=None)
@given(discs)
def test_gradient_magnitude_is_one_away_from_the_medial_axis(shapes):
    shapes = without_contained(shapes)
    assume(grid_resolves(shapes, 49))  # the march can only know the shape the samples show
    G, h = grid(49, 2)
    phi = np.min([ball(G, (cx, cy), r) for cx, cy, r in shapes], axis=0)
    exact = union_of_discs_exact(G, shapes)
    d = signed_distance(phi, spacing=h, order=2)
    assert (np.sign(d) == np.sign(phi)).all()
    # creases where two circles cross are concave corners: there the error reaches about h
    assert np.abs(d - exact).max() < 2 * h
    gx, gy = np.gradient(d, h)
    ex, ey = np.gradient(exact, h)
    # away from the medial axis: the exact field has no kink within two samples
    kinked = np.abs(np.hypot(ex, ey) - 1) > 0.01
    kinked[[0, -1], :] = kinked[:, [0, -1]] = True
    near = np.zeros_like(kinked)
    for di, dj in itertools.product(range(-2, 3), repeat=2):
        near |= np.roll(np.roll(kinked, di, 0), dj, 1)
    smooth = ~near
    assert smooth.mean() > 0.3
    assert np.abs(np.hypot(gx, gy)[smooth] - 1).max() < 0.1
    assert np.abs(np.hypot(gx, gy)[smooth] - 1).mean() < 0.01


balls = st.lists(
    st.tuples(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(0.2, 0.45)),
    min_size=1,
    max_size=2,
)


@settings(max_examples=8, deadline=None)
@given(balls)
def test_gradient_magnitude_is_one_outside_random_balls_in_3d(shapes):
    shapes = without_contained(shapes)  # a ball inside another: every sample "on the medial surface"
    G, h = grid(25, 3)
    each = np.stack([ball(G, (cx, cy, cz), r) for cx, cy, cz, r in shapes])
    phi = each.min(axis=0)  # outside a union the distance is exactly the smallest one
    d = signed_distance(phi, spacing=h, order=2)
    assert (np.sign(d) == np.sign(phi)).all()
    grad = np.linalg.norm(np.stack(np.gradient(d, h)), axis=0)
    second = np.sort(each, axis=0)[1] if len(shapes) > 1 else np.full(phi.shape, np.inf)
    away = (phi > 2 * h) & (second - phi > 3 * h)  # outside, one nearest ball, off the medial surface
    away[[0, -1]] = away[:, [0, -1]] = away[:, :, [0, -1]] = False
    assume(away.sum() > 100)  # balls closer than 3h leave no sample that far from the medial surface
    assert np.abs(grad[away] - 1).max() < 0.1 and np.abs(grad[away] - 1).mean() < 0.01
    assert np.abs(d - phi)[away].max() < 0.5 * h


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([(20, 17), (9, 8, 10)]), st.sampled_from([1, 2]))
def test_sign_is_right_everywhere(seed, shape, order):
    phi = datasets_gen.smooth_noise(size=shape, seed=seed, sigma=2.0, ndim=len(shape)).data.astype(float)
    phi -= np.median(phi)
    phi[tuple(np.array(shape) // 2)] = 0.0
    d = signed_distance(phi, spacing=0.5, order=order)
    np.testing.assert_array_equal(np.sign(d), np.sign(phi))
    mask = phi < 0
    dm = signed_distance(mask, spacing=0.5, order=order)
    assert (dm[mask] < 0).all() and (dm[~mask] > 0).all()
    assert np.abs(dm).min() >= 0.5 / (2 * math.sqrt(len(shape))) - 1e-12  # the boundary is halfway


# ---------------------------------------------------------------------------------------------
# Masks, narrow band, volumes, options
# ---------------------------------------------------------------------------------------------


def test_mask_boundary_lies_halfway_and_a_disc_mask_is_within_a_cell():
    half = np.zeros((7, 9), bool)
    half[:3] = True
    for order in (1, 2):
        d = signed_distance(half, spacing=0.5, order=order)
        np.testing.assert_allclose(d, ((np.arange(7) - 2.5) * 0.5)[:, None] * np.ones((1, 9)), atol=1e-12)
    G, h = grid(81, 2)
    exact = ball(G, (0.05, 0.0), 0.55)
    d = signed_distance(exact < 0, spacing=h)
    assert np.abs(d - exact).max() < 0.75 * h  # the staircase of a mask costs up to ~h/2
    np.testing.assert_array_equal(signed_distance((exact < 0).astype(np.uint8), spacing=h), d)


def test_narrow_band_computes_the_same_values_and_clips_the_rest():
    G, h = grid(65, 2)
    phi = ball(G, (0.1, 0.0), 0.5)
    full = signed_distance(phi, spacing=h)
    narrow = signed_distance(phi, spacing=h, narrow=0.2)
    near = np.abs(full) <= 0.2
    np.testing.assert_array_equal(narrow[near], full[near])
    np.testing.assert_array_equal(narrow[~near], np.sign(full[~near]) * 0.2)
    T = fast_march(np.where(np.abs(phi) < h / 2, 0.0, np.inf), spacing=h, narrow=0.3)
    assert np.isinf(T).any() and T[np.isfinite(T)].max() <= 0.3


def test_a_volume_brings_its_spacing_and_speed_scales_time():
    vol = datasets_gen.sphere(size=21, radius=0.5)
    d = signed_distance(vol)
    np.testing.assert_allclose(d, signed_distance(vol.data, spacing=vol.spacing))
    assert np.abs(d - vol.data).max() < 0.5 * vol.spacing[0]
    start = np.full((9, 9), np.inf)
    start[4, 4] = 0.0
    np.testing.assert_allclose(fast_march(start, speed=2.0), fast_march(start) / 2, rtol=1e-14)


def test_three_dimensional_masks_with_anisotropic_spacing():
    spacing = (0.05, 0.08, 0.04)
    axes = [np.arange(n) * h - 0.6 for n, h in zip((25, 16, 31), spacing, strict=True)]
    G = np.meshgrid(*axes, indexing="ij")
    exact = ball(G, (0.0, 0.0, 0.0), 0.4)
    d = signed_distance(exact, spacing=spacing)
    band = np.abs(exact) < 3 * max(spacing)
    assert np.abs(d - exact)[band].max() < 0.15 * max(spacing)
    assert np.abs(d - exact).max() < 0.6 * max(spacing)


# ---------------------------------------------------------------------------------------------
# Bad input names the argument
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda: signed_distance(np.zeros(5) - 1), ValueError, "phi_or_mask must be a 2D or 3D"),
        (lambda: signed_distance(np.array([[np.nan, 1.0]])), ValueError, "phi_or_mask contains 1 non-finite"),
        (lambda: signed_distance(np.ones((4, 4))), ValueError, "no interface"),
        (lambda: signed_distance(np.ones((4, 4), bool)), ValueError, "every sample is inside"),
        (lambda: signed_distance(np.array([[-1.0, 1.0]]), order=3), ValueError, "order must be 1 or 2"),
        (lambda: signed_distance(np.array([[-1.0, 1.0]]), narrow=-1), ValueError, "narrow must be > 0"),
        (lambda: signed_distance(np.array([[-1.0, 1.0]]), narrow="far"), TypeError, "narrow"),
        (
            lambda: signed_distance(np.array([[-1.0, 1.0]]), spacing=(1, -1)),
            ValueError,
            "spacing must be > 0",
        ),
        (lambda: signed_distance(np.array([["a", "b"]])), TypeError, "phi_or_mask must hold real numbers"),
        (lambda: signed_distance(Volume(np.array([[-1.0, 1.0], [1, 1]])), spacing=2.0), TypeError, "Volume"),
        (lambda: fast_march(np.full((3, 3), np.inf)), ValueError, "initial has no finite value"),
        (lambda: fast_march(np.array([[0.0, np.nan]])), ValueError, "initial contains NaN"),
        (lambda: fast_march(np.array([[0.0, -np.inf]])), ValueError, "-inf"),
        (lambda: fast_march(np.array([[0.0, np.inf]]), update="bfs"), ValueError, "update must be one of"),
        (lambda: fast_march(np.array([[0.0, np.inf]]), neighbours="all"), ValueError, "neighbours"),
        (lambda: fast_march(np.array([[0.0, np.inf]]), speed=np.ones(3)), ValueError, "speed must be"),
        (lambda: fast_march(np.array([[0.0, np.inf]]), speed=0.0), ValueError, "speed must be > 0"),
        (
            lambda: fast_march(np.array([[0.0, np.inf]]), speed=np.array([[1.0, -1.0]])),
            ValueError,
            "speed must be finite and > 0",
        ),
        (lambda: brute_force_distance(np.full((2, 2), np.inf)), ValueError, "initial has no finite value"),
    ],
)
def test_bad_input_names_the_argument(call, error, words):
    with pytest.raises(error, match=words):
        call()


# ---------------------------------------------------------------------------------------------
# The benchmark cases run (tiny inputs; timings are not asserted)
# ---------------------------------------------------------------------------------------------


def test_benchmark_cases_run_and_report_accuracy(capsys):
    from benchmarks import cases_distance as cd
    from benchmarks import runner

    runner.load_cases()
    names = [n for n in runner.CASES if n.startswith(("distance2d", "distance3d"))]
    assert len(names) == 14  # 3 shapes x 2 orders x 2D/3D, and the two EDT cases
    for name in names:
        rows = runner.run_case(runner.CASES[name], "tiny", 1)
        assert rows[0]["contender"].startswith("volvis_edu") and rows[0]["ratio"] == 1.0
        assert all(r["seconds"] is None or r["seconds"] > 0 for r in rows)
    err = capsys.readouterr().err
    for label in ("circle 64^2", "two-circle union 64^2", "rectangle 64^2"):
        assert err.count(f"accuracy, {label}, order") == 2, label
    for label in ("sphere 24^3", "two-sphere union 24^3", "box 24^3"):
        assert err.count(f"accuracy, {label}, order") == 2, label
    assert err.count("accuracy, circle 64^2 mask") == 1 and err.count("accuracy, sphere 24^3 mask") == 1
    assert "band max" in err and "whole mean" in err and err.count("ours / scikit-fmm") == 12
    # the benchmark's analytic distances agree with the ones here (written separately)
    for (ndim, n), pairs in {
        (2, 64): {"ball": "circle", "union": "two circles", "box": "rectangle"},
        (3, 24): {"ball": "sphere", "union": "two spheres", "box": "box"},
    }.items():
        G, h = grid(n, ndim)
        for shape, ours in pairs.items():
            phi, exact, hb = cd._input(shape, n, ndim)
            assert hb == pytest.approx(h)
            np.testing.assert_allclose(exact, SHAPES[ours][2](G), rtol=0, atol=1e-12)
            np.testing.assert_allclose(phi, SHAPES[ours][1](G), rtol=0, atol=1e-12)
    # every contender answers the same question: the signed distance (a mask's within h)
    phi, exact, h = cd._input("ball", 64, 2)
    for contenders, bound in ((cd._fmm(phi, h, 2), 0.3 * h), (cd._edt(phi, h), 0.75 * h)):
        for name, fn in contenders.items():
            assert np.abs(fn() - exact).max() < bound, name
