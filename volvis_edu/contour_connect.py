"""Slice-contour-connect: a surface from the contours of a stack of slices.

The oldest way from CT slices to a surface (Keppel 1975; Fuchs, Kedem & Uselton 1977), before
marching cubes: draw the contour of the tissue on every slice, then join each contour to the
matching one on the next slice by a band of triangles.

- :func:`connect_contours` joins two closed polygons on neighbouring slices. Every triangle has
  one edge on one contour and its third corner on the other, so a band of ``m + n`` triangles
  is a walk around both contours. ``"shortest-diagonal"`` walks greedily, taking the shorter
  new diagonal at each step; ``"optimal"`` finds the band of least total area by dynamic
  programming over every start (Keppel's and Fuchs' criterion).
- :func:`surface_from_slices` runs :func:`~volvis_edu.marching_squares` on every slice, pairs
  the contours of neighbouring slices by the area their interiors share, joins each one-to-one
  pair, and caps the contours that end. What the method cannot do is reported, not hidden:
  **branching** (one contour above two, where a vessel forks or two bones meet) and contours
  that run off the slice's border stay open, listed in the result.

Orientation: contours follow :func:`~volvis_edu.marching_squares` (higher values on the left),
and the triangles' normals point to the contours' left, toward higher values, as the normals of
:func:`~volvis_edu.marching_cubes` do.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _contour_connect_kernels as _k
from ._validate import as_choice, as_finite_scalar, as_iso_value, as_points, check_memory
from .fields import Volume, as_volume
from .mesh import Mesh
from .squares import marching_squares

__all__ = ["SliceSurface", "connect_contours", "polygon_area", "surface_from_slices"]

METHODS = ("shortest-diagonal", "optimal")


def polygon_area(polygon) -> float:
    """Signed area of a closed polygon (shoelace formula): > 0 counter-clockwise.

    Examples
    --------
    >>> polygon_area([[0, 0], [1, 0], [1, 1], [0, 1]])
    1.0
    >>> polygon_area([[0, 0], [0, 1], [1, 1], [1, 0]])
    -1.0
    """
    p, _ = as_points(polygon, 2, "polygon")
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _as_contour(contour, name: str) -> np.ndarray:
    """A closed polygon as (k, 2) float64 without the repeated closing point; k >= 3, area > 0."""
    p, lead = as_points(contour, 2, name)
    if len(lead) != 1:
        raise ValueError(f"{name} must have shape (k, 2), one row per point, got {np.shape(contour)}")
    if len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]  # marching_squares closes its loops by repeating the first point
    if len(p) < 3:
        raise ValueError(f"{name} needs at least 3 distinct points to be a closed polygon, got {len(p)}")
    if float(np.abs(p).max()) > float(np.finfo(np.float32).max):
        raise ValueError(
            f"{name}: coordinates up to {float(np.abs(p).max()):g} overflow float32, the mesh's type"
        )
    repeated = np.flatnonzero(np.all(p == np.roll(p, -1, axis=0), axis=1))
    if len(repeated):
        i = int(repeated[0])
        raise ValueError(
            f"{name} has two equal consecutive points (a zero-length edge): points {i} and "
            f"{(i + 1) % len(p)} are both {tuple(p[i].tolist())}"
        )
    if polygon_area(p) == 0.0:
        raise ValueError(
            f"{name} encloses no area: its points are collinear, or it crosses itself so that its "
            "loops cancel (a figure eight); a contour must run once round its region"
        )
    return np.ascontiguousarray(p)


def _as_heights(z_a, z_b) -> tuple[float, float]:
    """The two slices' heights: finite, within float32 (the mesh's type), and still two heights there."""
    heights = []
    for value, name in ((z_a, "z_a"), (z_b, "z_b")):
        z = as_finite_scalar(value, name)
        if abs(z) > float(np.finfo(np.float32).max):
            raise ValueError(f"{name} = {z:g} overflows float32, the mesh's type")
        heights.append(z)
    za, zb = heights
    if za == zb:
        raise ValueError(f"z_a and z_b must differ (the contours lie on two slices), got both {za:g}")
    if np.float32(za) == np.float32(zb):
        raise ValueError(
            f"z_a and z_b ({za!r} and {zb!r}) are the same height in float32, the mesh's type: "
            "the band would be flat; set the slices further apart"
        )
    return za, zb


def _band(a2: np.ndarray, b2: np.ndarray, z_a: float, z_b: float, method: str) -> np.ndarray:
    """The band's triangles as numbers into ``[a points, b points]`` (input order), normals to the
    contours' left. b is walked the way a runs. The greedy walk starts at a[0], as documented;
    the optimal search (whose result does not depend on which contour comes first) runs over
    the starts of the shorter contour, as its cost is m n^2 with n the second contour."""
    swap = method == "optimal" and len(b2) > len(a2)
    if swap:
        a2, b2, z_a, z_b = b2, a2, z_b, z_a
    m, n = len(a2), len(b2)
    a = np.column_stack([a2, np.full(m, z_a)])
    b = np.column_stack([b2, np.full(n, z_b)])
    same_way = (polygon_area(a2) > 0) == (polygon_area(b2) > 0)
    b_order = np.arange(n) if same_way else np.arange(n)[::-1].copy()
    faces = np.empty((m + n, 3), np.int64)
    if method == "optimal":
        check_memory(2.0 * (m + 1) * (n + 1), "contour_a", f"the optimal band's table for {m} x {n} points")
        _k.optimal_band(a, b, b_order, faces)
    else:
        j0 = int(np.argmin(((b2[b_order] - a2[0]) ** 2).sum(axis=1)))
        _k.greedy_band(a, b, b_order, j0, faces)
    if swap:  # numbers back to the caller's order: a's points first
        faces = np.where(faces < m, faces + n, faces - m)
    # the kernels' triangles face left of the first contour's travel when the second lies above
    # it; with the first contour above, or travelling against the caller's a, they face right
    left_of_a = (z_b > z_a) == (not swap or same_way)
    if not left_of_a:
        faces = faces[:, ::-1]
    return np.ascontiguousarray(faces)


def connect_contours(contour_a, contour_b, *, z_a, z_b, method: str = "shortest-diagonal") -> Mesh:
    """Join two closed contours on neighbouring slices by a band of triangles.

    Parameters
    ----------
    contour_a, contour_b : array_like, shape (m, 2) and (n, 2)
        Closed polygons, (x, y) per point; a repeated closing point (as
        :func:`~volvis_edu.marching_squares` gives) is dropped. They may run either way round:
        ``contour_b`` is walked in ``contour_a``'s direction.
    z_a, z_b : float
        The heights of the two slices: different, also once rounded to float32 (the mesh's type).
    method : {"shortest-diagonal", "optimal"}, optional
        ``"shortest-diagonal"`` (default): start at ``a[0]`` and its nearest point of b, then at
        each step add the triangle whose new edge across the band is shorter, a tie stepping
        along a (linear time); whichever contour is longer, the walk starts on ``a``.
        ``"optimal"``: the band of least total area over every triangulation of this kind
        (dynamic programming for each start, ``O(m n min(m, n))`` time). Neither method joins
        one point to the whole other contour while a point of that contour is joined to the
        whole first one (a "double fan": its shared diagonal would belong to four triangles);
        where the greedy rule would, it steps along the other contour instead.

    Returns
    -------
    Mesh
        ``m + n`` vertices (a's points at ``z_a``, then b's at ``z_b``, in the given order) and
        ``m + n`` triangles: an open band whose two boundary loops are the contours. The
        normals point to the left of ``contour_a``'s direction of travel (for a contour of
        :func:`~volvis_edu.marching_squares`: toward higher values).

    Raises
    ------
    ValueError
        A contour with fewer than 3 distinct points, two equal consecutive points, no enclosed
        area, non-finite coordinates or coordinates beyond float32; equal heights; an unknown
        method.
    TypeError
        A height that is not a real number.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    >>> circle = np.column_stack([np.cos(t), np.sin(t)])
    >>> band = connect_contours(circle, 0.5 * circle, z_a=0.0, z_b=1.0, method="optimal")
    >>> band
    Mesh(32 vertices, 32 triangles)
    >>> report = band.check()
    >>> report.holes, report.non_manifold_edges, report.orientation_conflicts
    (2, 0, 0)
    """
    a = _as_contour(contour_a, "contour_a")
    b = _as_contour(contour_b, "contour_b")
    za, zb = _as_heights(z_a, z_b)
    method = as_choice(method, METHODS, "method")
    faces = _band(a, b, za, zb, method)
    vertices = np.vstack(
        [np.column_stack([a, np.full(len(a), za)]), np.column_stack([b, np.full(len(b), zb)])]
    )
    return Mesh(vertices, faces)


@dataclass
class SliceSurface:
    """What :func:`surface_from_slices` built, and where the method broke down.

    ``contours[k]`` are the closed contours of slice k (each (p, 2), no repeated point);
    contour ``(k, c)`` means ``contours[k][c]``.
    """

    mesh: Mesh
    contours: list[list[np.ndarray]]
    #: ``(k, a, b)``: contour a of slice k joined to contour b of slice k + 1
    joined: list[tuple[int, int, int]] = field(default_factory=list)
    #: ``(k, above, below)``: contours of slice k and k + 1 that overlap but not one to one
    #: (a fork, a merge), left unjoined: the method cannot join one contour to two
    branchings: list[tuple[int, tuple[int, ...], tuple[int, ...]]] = field(default_factory=list)
    #: ``(k, c, side)``: a contour with no partner on the slice above ("top") or below ("bottom"),
    #: capped there (with the holes inside it that end with it)
    ends: list[tuple[int, int, str]] = field(default_factory=list)
    #: ``(k, index)``: lines of marching squares that run off the slice (index into its lines)
    open_lines: list[tuple[int, int]] = field(default_factory=list)
    #: ``(k, c)``: contours with a partner on neither side (an object one slice thick), left out:
    #: capped on both sides they would be a flat sheet with no inside
    isolated: list[tuple[int, int]] = field(default_factory=list)

    def __str__(self) -> str:
        return (
            f"{self.mesh}: {sum(map(len, self.contours))} contours on {len(self.contours)} slices, "
            f"{len(self.joined)} joined pairs, {len(self.branchings)} branchings left open, "
            f"{len(self.ends)} ends, {len(self.isolated)} isolated contours left out, "
            f"{len(self.open_lines)} lines leaving the slice"
        )


def _owners(contours: list[np.ndarray], areas: list[float], vol: Volume) -> np.ndarray:
    """For every sample of the slice, the innermost contour around it (-1: none)."""
    nx, ny = vol.shape[:2]
    owner = np.full((nx, ny), -1, np.int64)
    owner_area = np.full((nx, ny), np.inf)
    (ox, oy), (sx, sy) = vol.origin[:2], vol.spacing[:2]
    for c, (poly, area) in enumerate(zip(contours, areas, strict=True)):
        _k.claim_interior(poly, ox, oy, sx, sy, owner, owner_area, c, abs(area))
    return owner


def _inside(point: np.ndarray, poly: np.ndarray) -> bool:
    """Even-odd point-in-polygon test."""
    x, y = point
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    crosses = (y0 <= y) != (y1 <= y)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return bool(np.count_nonzero(crosses & (at > x)) % 2)


def _parents(contours: list[np.ndarray], areas: list[float]) -> list[int]:
    """For each contour of a slice, the innermost other contour around it (-1: none)."""
    parents = []
    for c, poly in enumerate(contours):
        around = [
            (abs(areas[d]), d)
            for d, other in enumerate(contours)
            if d != c and abs(areas[d]) > abs(areas[c]) and _inside(poly[0], other)
        ]
        parents.append(min(around)[1] if around else -1)
    return parents


def _segments_cross(p, q, a, b) -> np.ndarray:
    """Whether segment pq properly crosses each segment (a[i], b[i])."""

    def orient(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (
            w[..., 0] - u[..., 0]
        )

    d1, d2 = orient(p, q, a), orient(p, q, b)
    d3, d4 = orient(a, b, p), orient(a, b, q)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def _bridge_holes(outer: np.ndarray, holes: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """One polygon of indices (into ``[outer, hole 0, hole 1, ...]``) that walks the outer
    boundary (counter-clockwise) and, through a bridge to each hole and back, each hole
    (clockwise): the region with holes as a simple polygon that touches itself along the bridges
    (Eberly, "Triangulation by ear clipping"). Each bridge joins a hole's rightmost point to
    the nearest point that it can see."""
    points = np.vstack([outer, *holes]) if holes else outer
    offsets = np.cumsum([len(outer)] + [len(h) for h in holes])
    loop = list(range(len(outer)))
    hole_loops = [list(range(offsets[i], offsets[i] + len(h))) for i, h in enumerate(holes)]
    for h in sorted(range(len(holes)), key=lambda i: -holes[i][:, 0].max()):
        ring = hole_loops[h]
        m = ring[int(np.argmax(points[ring, 0]))]
        # every edge a bridge must not cross: the loop so far and the holes not yet bridged
        edges = [(loop[i], loop[(i + 1) % len(loop)]) for i in range(len(loop))]
        for other in hole_loops:
            if other is not ring:
                edges += [(other[i], other[(i + 1) % len(other)]) for i in range(len(other))]
        ea, eb = np.array(edges).T
        order = np.argsort(((points[loop] - points[m]) ** 2).sum(axis=1), kind="stable")
        chosen = int(order[0])
        for pos in order:
            c = loop[pos]
            touching = (ea == c) | (eb == c) | (ea == m) | (eb == m)
            if not (_segments_cross(points[m], points[c], points[ea], points[eb]) & ~touching).any():
                chosen = int(pos)
                break
        start = ring.index(m)
        walk = ring[start:] + ring[: start + 1]  # around the hole, back to m
        loop = loop[: chosen + 1] + walk + loop[chosen:]
        hole_loops[h] = []  # bridged: part of the loop now
    return points, np.array(loop)


def _cap(outer: np.ndarray, holes: list[np.ndarray], top: bool) -> np.ndarray:
    """Triangles filling a contour (minus the holes inside it that end with it), as indices into
    ``[outer, hole 0, ...]`` in the input order. They run the outer contour's own way round, and
    the other way on a top cap, so that they face the contour's left (the higher values) as the
    bands do."""
    ccw = polygon_area(outer) > 0
    flip = (lambda p: p) if ccw else (lambda p: p[::-1])
    n_outer = len(outer)
    points, loop = _bridge_holes(flip(outer), [flip(h) for h in holes])
    faces = np.empty((len(loop) - 2, 3), np.int64)
    t = _k.ear_clip(np.ascontiguousarray(points[loop]), faces)
    faces = loop[faces[:t]]
    if not ccw:  # back to the input order of each contour, and to its clockwise turn
        starts = np.cumsum([0, n_outer] + [len(h) for h in holes])
        index = np.concatenate([starts[i] + np.arange(b - starts[i])[::-1] for i, b in enumerate(starts[1:])])
        faces = index[faces][:, ::-1]
    return faces[:, ::-1] if top else faces


def surface_from_slices(
    volume, level, *, method: str = "optimal", caps: bool = True, spacing=None, origin=None
) -> SliceSurface:
    """A surface from a stack of slices by slice-contour-connect, with its failures reported.

    Parameters
    ----------
    volume : Volume or array_like (nx, ny, nz)
        The stack: slice k is ``volume[:, :, k]`` at height ``z = origin_z + k spacing_z``.
    level : float
        The iso-value contoured on every slice (samples ``>= level`` are inside).
    method : {"optimal", "shortest-diagonal"}, optional
        How each pair of contours is joined (:func:`connect_contours`). Default ``"optimal"``.
    caps : bool, optional
        Close each contour that ends (no partner on the next slice) with a flat cap (ear
        clipping). Default True.
    spacing, origin : optional
        The grid's spacing and origin when ``volume`` is an array (as for a Volume).

    Returns
    -------
    SliceSurface
        The mesh (only the vertices its triangles use), the contours per slice, the pairs
        joined, and the **branchings** left open (one contour overlapping two on the next
        slice: a fork the method cannot join), the ends, the isolated contours (one slice
        thick, left out) and the lines that leave the slice (not closed, not joined).

    Notes
    -----
    Contours of neighbouring slices are paired when their own interiors (the samples whose
    innermost contour they are) share a sample and they run the same way round (an object's
    outline with an outline, a hole's with a hole). A contour smaller than the sample spacing
    owns no sample and counts as an end.

    Examples
    --------
    >>> import datasets_gen
    >>> result = surface_from_slices(datasets_gen.sphere(size=24), 0.0)
    >>> len(result.branchings), result.mesh.check().closed
    (0, True)
    """
    vol = as_volume(volume, "volume", ndim=3, spacing=spacing, origin=origin)
    level = as_iso_value(level, "level")
    method = as_choice(method, METHODS, "method")
    if not isinstance(caps, bool | np.bool_):
        raise TypeError(f"caps must be True or False, got {type(caps).__name__}")
    data = vol.data
    (ox, oy, oz), (sx, sy, sz) = vol.origin, vol.spacing
    nz = data.shape[2]
    contours, areas, owners, open_lines = [], [], [], []
    for k in range(nz):
        lines = marching_squares(
            np.ascontiguousarray(data[:, :, k]), level, spacing=(sx, sy), origin=(ox, oy)
        )
        closed = []
        for index, line in enumerate(lines):
            if len(line) >= 4 and np.array_equal(line[0], line[-1]):
                closed.append(np.ascontiguousarray(line[:-1]))
            else:
                open_lines.append((k, index))
        contours.append(closed)
        areas.append([polygon_area(p) for p in closed])
        owners.append(_owners(closed, areas[-1], vol))
    # one vertex block per contour, shared by the bands above and below it
    starts: list[list[int]] = []
    total = 0
    for slice_contours in contours:
        starts.append([])
        for poly in slice_contours:
            starts[-1].append(total)
            total += len(poly)
    vertices = np.empty((total, 3))
    for k, slice_contours in enumerate(contours):
        for c, poly in enumerate(slice_contours):
            s = starts[k][c]
            vertices[s : s + len(poly), :2] = poly
            vertices[s : s + len(poly), 2] = oz + k * sz
    result = SliceSurface(mesh=None, contours=contours, open_lines=open_lines)  # type: ignore[arg-type]  # set below
    faces = []
    has_above = [np.zeros(len(c), bool) for c in contours]
    has_below = [np.zeros(len(c), bool) for c in contours]
    for k in range(nz - 1):
        lo, hi = owners[k], owners[k + 1]
        both = (lo >= 0) & (hi >= 0)
        pairs = {
            (int(a), int(b))
            for a, b in zip(lo[both].tolist(), hi[both].tolist(), strict=True)
            if (areas[k][a] > 0) == (areas[k + 1][b] > 0)
        }
        for a, b in pairs:
            has_above[k][a] = True
            has_below[k + 1][b] = True
        for group_lo, group_hi in _groups(pairs):
            if len(group_lo) == 1 and len(group_hi) == 1:
                a, b = group_lo[0], group_hi[0]
                # the slices' real gap: the least-area band depends on it (the greedy one does not)
                band = _band(contours[k][a], contours[k + 1][b], 0.0, sz, method)
                m = len(contours[k][a])
                faces.append(np.where(band < m, band + starts[k][a], band - m + starts[k + 1][b]))
                result.joined.append((k, a, b))
            else:
                result.branchings.append((k, tuple(group_lo), tuple(group_hi)))
    for k, slice_contours in enumerate(contours):
        parents = _parents(slice_contours, areas[k]) if caps else []
        alone = ~has_above[k] & ~has_below[k]
        result.isolated.extend((k, int(c)) for c in np.flatnonzero(alone))
        for side, partnered in (("top", has_above[k]), ("bottom", has_below[k])):
            ending = [c for c in range(len(slice_contours)) if not partnered[c] and not alone[c]]
            result.ends.extend((k, c, side) for c in ending)
            if not caps:
                continue
            # a region's cap is an ending contour with the ending holes right inside it; a hole
            # whose outline goes on is capped alone (a cavity closing)
            is_root: dict[int, bool] = {}
            for c in sorted(ending, key=lambda c: -abs(areas[k][c])):  # parents first
                p = parents[c]
                is_root[c] = p < 0 or partnered[p] or not is_root.get(p, True)
            for c in ending:
                if not is_root[c]:
                    continue
                children = [d for d in ending if parents[d] == c and not is_root[d]]
                cap = _cap(slice_contours[c], [slice_contours[d] for d in children], side == "top")
                blocks = [c, *children]
                to_global = np.concatenate([starts[k][d] + np.arange(len(slice_contours[d])) for d in blocks])
                faces.append(to_global[cap])
    all_faces = np.concatenate(faces) if faces else np.zeros((0, 3), np.int64)
    # the vertices of contours left out (isolated, or in a branching on both sides) go
    used, renumbered = np.unique(all_faces, return_inverse=True)
    result.mesh = Mesh(vertices[used], renumbered.reshape(-1, 3))
    return result


def _groups(pairs: set[tuple[int, int]]) -> list[tuple[list[int], list[int]]]:
    """The connected groups of a bipartite pairing: (contours below, contours above) per group."""
    parent: dict[tuple[str, int], tuple[str, int]] = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x

    for a, b in pairs:
        ra, rb = find(("lo", a)), find(("hi", b))
        if ra != rb:
            parent[rb] = ra
    groups: dict[tuple[str, int], tuple[list[int], list[int]]] = {}
    for side, c in sorted(parent):
        lo, hi = groups.setdefault(find((side, c)), ([], []))
        (lo if side == "lo" else hi).append(c)
    return sorted(groups.values())
