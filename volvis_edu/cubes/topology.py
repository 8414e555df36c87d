"""Per-cell topology: does a method connect a cell's surface the way the trilinear interpolant does?

Inside one cell the isosurface of the trilinear interpolant consists of a few pieces (discs, or
tubes joining two loops on the faces); each intersected edge of the cell belongs to exactly one.
The *topology* of a cell is this grouping of its intersected edges into pieces, together with the
number of loops the surface traces on the cell's faces (a tube is two loops and one piece).

- :func:`interpolant_topology` is the oracle: the interpolant's own topology, computed without
  any marching cubes. The cell is sampled on a fine grid (samples of the trilinear function are
  exact, and it is still trilinear in every sub-cell). A sub-cell whose above corners are joined
  along its edges, and its below corners too, holds one connected region of each sign (a
  trilinear function has no interior extremum), so where every sub-cell is like that, the above
  and below regions of the cell are exactly the components of the samples of each sign linked
  through shared sub-cells (26-connectivity, both signs), and on a face likewise through shared
  sub-squares. A surface piece separates one region above from one below (pieces and regions
  form a tree), so an edge's piece is the pair of regions at its two ends, and the loops on the
  faces are one fewer than the face regions. Where some sub-cell is not like that (a saddle
  within a sub-cell of the iso-value) the sampling is made finer, up to ``max_refine``; the
  result says whether it was decided.
- :func:`cell_topology` gives the same for a method's triangles in the cell (the table's, with
  the asymptotic decider and, for ``"exact"``, the interior tests); :func:`cell_pieces` the
  grouping alone, :func:`interpolant_pieces` the oracle's.
- :func:`mismatch_rate` counts, over random cells, how often the two differ (lesson 05);
  :func:`mesh_cell_topologies` reads the topology of many cells off any extractor's mesh, which
  is how ``volvis-edu bench`` measures the peers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import ndimage

from .._validate import as_choice, as_finite_scalar, as_positive_int
from .decider import joins_above
from .exact import interior_bits
from .extract import METHODS, interior_tables, kernel_tables
from .table import CENTRE, CORNERS, EDGES, FACE_GRID_CORNERS, FACES, cube_index, intersected_edges

__all__ = [
    "STRIDE",
    "CellTopology",
    "cell_pieces",
    "cell_topology",
    "cell_triangles",
    "interpolant_pieces",
    "interpolant_topologies",
    "interpolant_topology",
    "mesh_cell_topologies",
    "mismatch_rate",
    "random_cells",
    "spread_cells",
]


class CellTopology(NamedTuple):
    """The topology of the surface in one cell.

    ``pieces``: the intersected edges grouped by the surface piece that crosses them; ``loops``:
    how many closed curves the surface traces on the cell's faces. ``tunnels`` = loops - pieces
    (a tube uses two loops). ``decided`` is False only from the oracle, where even its finest
    sampling could not resolve a saddle that sits almost exactly at the iso-value."""

    pieces: frozenset
    loops: int
    decided: bool = True

    @property
    def tunnels(self) -> int:
        return self.loops - len(self.pieces)

    def same_as(self, other: CellTopology) -> bool:
        return self.pieces == other.pieces and self.loops == other.loops


def _as_corners(corners) -> np.ndarray:
    c = np.asarray(corners, dtype=np.float64)
    if c.shape != (2, 2, 2):
        raise ValueError(
            f"corners must have shape (2, 2, 2) (corners[a, b, c] at x=a, y=b, z=c), got {c.shape}"
        )
    if not np.isfinite(c).all():
        raise ValueError("corners must be finite")
    return c


def _groups(pairs, items) -> frozenset:
    parent = {e: e for e in items}

    def find(e):
        while parent[e] != e:
            e = parent[e]
        return e

    for a, b in pairs:
        parent[find(a)] = find(b)
    groups: dict = {}
    for e in items:
        groups.setdefault(find(e), set()).add(e)
    return frozenset(frozenset(g) for g in groups.values())


def _find(parent, x):
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


def _triangles_topology(triangles, edge_of) -> CellTopology:
    """Pieces and face loops of a cell's triangles (vertex numbers); ``edge_of[v]`` is the cube edge
    vertex v lies on, or -1 for a vertex inside the cell."""
    parent: dict = {}
    for t in triangles:
        for v in t:
            parent.setdefault(v, v)
        parent[_find(parent, t[0])] = _find(parent, t[1])
        parent[_find(parent, t[1])] = _find(parent, t[2])
    pieces: dict = {}
    for v in parent:
        if edge_of[v] >= 0:
            pieces.setdefault(_find(parent, v), set()).add(int(edge_of[v]))
    # the boundary of the cell's surface: its edges used by one triangle (they lie on the faces)
    uses: dict = {}
    for t in triangles:
        for m in range(3):
            key = frozenset((t[m], t[(m + 1) % 3]))
            uses[key] = uses.get(key, 0) + 1
    uses = {key: n for key, n in uses.items() if len(key) == 2}  # not a degenerate triangle's
    ring = {v: v for key, n in uses.items() if n == 1 for v in key}
    for key, n in uses.items():
        if n == 1:
            a, b = tuple(key)
            ring[_find(ring, a)] = _find(ring, b)
    loops = len({_find(ring, v) for v in ring})
    return CellTopology(frozenset(frozenset(p) for p in pieces.values()), loops)


def cell_triangles(corners, iso, method: str = "decider") -> list[tuple[int, int, int]]:
    """The triangles a method makes in one cell, as edge numbers (12 and up: the cell's extra
    vertices), by the same table lookup as the kernels: the configuration, the asymptotic decider
    on each ambiguous face, and for ``"exact"`` the interior tests.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -0.2); c[0, 0, 0] = c[1, 1, 1] = 1.0  # opposite corners, a tunnel
    >>> len(cell_triangles(c, 0.0, "decider")), len(cell_triangles(c, 0.0, "exact"))  # 2 discs, 1 tube
    (2, 6)
    """
    c = _as_corners(corners)
    iso = as_finite_scalar(iso, "iso")
    method = as_choice(method, METHODS, "method")
    config = cube_index(c, iso)
    n_amb, amb, sub_start, tri_start, tri_edges = kernel_tables(method)
    (n_int, int_start, int_tests), _, _, _ = interior_tables(method)
    sub = int(sub_start[config])
    for m in range(int(n_amb[config])):
        f00, f10, f01, f11 = (float(c[tuple(CORNERS[n])]) for n in FACE_GRID_CORNERS[amb[config, m]])
        if joins_above(f00, f10, f01, f11, iso):
            sub += 1 << m
    g = np.array([c[tuple(CORNERS[n])] - iso for n in range(8)])
    entry = int(int_start[sub]) + (int(interior_bits(g, n_int[sub], int_tests[sub])) if n_int[sub] else 0)
    return [(int(e0), int(e1), int(e2)) for e0, e1, e2 in tri_edges[tri_start[entry] : tri_start[entry + 1]]]


def cell_topology(corners, iso, method: str = "decider") -> CellTopology:
    """The topology of a method's surface in one cell (see :func:`cell_triangles`).

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -0.2); c[0, 0, 0] = c[1, 1, 1] = 1.0
    >>> cell_topology(c, 0.0, "exact").tunnels, cell_topology(c, 0.0, "decider").tunnels
    (1, 0)
    """
    triangles = cell_triangles(corners, iso, method)
    edge_of = {e: (e if e < CENTRE else -1) for t in triangles for e in t}
    return _triangles_topology(triangles, edge_of)


def cell_pieces(corners, iso, method: str = "decider") -> frozenset:
    """The method's grouping of the cell's intersected edges into connected surface pieces.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -1.0); c[0, 0, 0] = c[1, 1, 0] = 1.0  # a face diagonal (case 3)
    >>> sorted(sorted(p) for p in cell_pieces(c, 0.0, "consistent"))  # kept apart: two pieces
    [[0, 3, 8], [1, 2, 11]]
    >>> c[0, 0, 0] = c[1, 1, 0] = 3.0  # saddle value 1 > 0: the decider joins them
    >>> sorted(sorted(p) for p in cell_pieces(c, 0.0, "decider"))
    [[0, 1, 2, 3, 8, 11]]
    """
    return cell_topology(corners, iso, method).pieces


# -- the oracle ----------------------------------------------------------------------------------


def _single_region(config: int) -> bool:
    """Are the above corners of a configuration joined along the cube's edges, and the below ones?"""
    bits = [(config >> n) & 1 for n in range(8)]
    parent = list(range(8))
    for a, b in EDGES:
        if bits[a] == bits[b]:
            parent[_find(parent, int(a))] = _find(parent, int(b))
    roots = {(bits[n], _find(parent, n)) for n in range(8)}
    return len(roots) <= 2


#: Sub-cells whose configuration leaves no doubt: one region above and one below.
_PLAIN = np.array([_single_region(c) for c in range(256)])
_FACE_AXES = [(axis, side) for axis in range(3) for side in (0, 1)]  # face 2 * axis + side
_ONLY_WITHIN = {3: np.zeros((3, 3, 3, 3), dtype=bool), 2: np.zeros((3, 3, 3, 3), dtype=bool)}
_ONLY_WITHIN[3][1] = True  # 26-connectivity inside a cell, none between cells
_ONLY_WITHIN[2][1, 1] = True  # 8-connectivity inside a face


def _sampled(cells: np.ndarray, iso: float, r: int):
    """Topologies of a batch of cells sampled r times finer, and whether each is decided."""
    u = np.linspace(0.0, 1.0, r + 1)
    w = np.stack([1.0 - u, u], axis=1)
    g = np.einsum("nabc,ia,jb,kc->nijk", cells - iso, w, w, w, optimize=True)
    up = g >= 0.0
    code = np.zeros(up[:, :-1, :-1, :-1].shape, dtype=np.uint8)
    for n, (dx, dy, dz) in enumerate(CORNERS):
        code |= up[:, dx : dx + r, dy : dy + r, dz : dz + r].astype(np.uint8) << n
    decided = _PLAIN[code].all(axis=(1, 2, 3))
    up_label, _ = ndimage.label(up, _ONLY_WITHIN[3])
    down_label, _ = ndimage.label(~up, _ONLY_WITHIN[3])
    ix = CORNERS * r
    corner_up = up_label[:, ix[:, 0], ix[:, 1], ix[:, 2]]
    corner_down = down_label[:, ix[:, 0], ix[:, 1], ix[:, 2]]
    # each face on its own: which of its corners does the face itself join?
    faces = np.stack([np.take(up, side * r, axis=1 + axis) for axis, side in _FACE_AXES], axis=1)
    a, b, c, d = faces[..., :-1, :-1], faces[..., 1:, :-1], faces[..., :-1, 1:], faces[..., 1:, 1:]
    decided &= ~((a == d) & (b == c) & (a != b)).any(axis=(1, 2, 3))
    face_up, _ = ndimage.label(faces, _ONLY_WITHIN[2])
    face_down, _ = ndimage.label(~faces, _ONLY_WITHIN[2])
    face_corners = []  # (face, corner, row, column) of every corner of every face
    for f, (axis, _side) in enumerate(_FACE_AXES):
        others = [x for x in range(3) if x != axis]
        face_corners += [(f, n, CORNERS[n, others[0]] * r, CORNERS[n, others[1]] * r) for n in FACES[f]]
    at = np.array(face_corners)
    face_label = np.where(
        up[:, ix[at[:, 1], 0], ix[at[:, 1], 1], ix[at[:, 1], 2]],
        face_up[:, at[:, 0], at[:, 2], at[:, 3]],
        -face_down[:, at[:, 0], at[:, 2], at[:, 3]],
    )  # (cells, 24): sign tells the side
    corner_is_up = up[:, ix[:, 0], ix[:, 1], ix[:, 2]]
    out = []
    for m in range(len(cells)):
        config = int(sum(1 << n for n in range(8) if corner_is_up[m, n]))
        edges = intersected_edges(config)
        parent = list(range(8))
        first: dict = {}
        for q, (_, n, _, _) in enumerate(at):
            key = int(face_label[m, q])
            if key in first:
                parent[_find(parent, int(n))] = _find(parent, first[key])
            else:
                first[key] = int(n)
        regions = len({_find(parent, n) for n in range(8)})
        pieces: dict = {}
        for e in edges:
            p, q = (int(n) for n in EDGES[e])
            if not corner_is_up[m, p]:
                p, q = q, p
            pieces.setdefault((corner_up[m, p], corner_down[m, q]), set()).add(e)
        top = frozenset(frozenset(x) for x in pieces.values())
        out.append(CellTopology(top, regions - 1 if edges else 0, bool(decided[m])))
    return out


def interpolant_topologies(cells, iso, *, refine: int = 6, max_refine: int = 128) -> list[CellTopology]:
    """The oracle on many cells at once: ``cells`` is (n, 2, 2, 2) (``cells[m, a, b, c]`` at corner
    x=a, y=b, z=c of cell m). See the module docstring; cells that the sampling cannot decide are
    sampled twice as finely, up to ``max_refine``.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2, 2), -0.2); c[:, 0, 0, 0] = c[:, 1, 1, 1] = 1.0
    >>> c[1, 0, 0, 0] = 3.0; c[1, 1, 1, 1] = 0.05  # the centre is above, yet no tunnel
    >>> [t.tunnels for t in interpolant_topologies(c, 0.0)]
    [1, 0]
    """
    cells = np.asarray(cells, dtype=np.float64)
    if cells.ndim != 4 or cells.shape[1:] != (2, 2, 2):
        raise ValueError(f"cells must have shape (n, 2, 2, 2), got {cells.shape}")
    if not np.isfinite(cells).all():
        raise ValueError("cells must be finite")
    iso = as_finite_scalar(iso, "iso")
    refine = as_positive_int(refine, "refine", minimum=2)
    max_refine = as_positive_int(max_refine, "max_refine", minimum=refine)
    result: list = [None] * len(cells)
    todo, r = np.arange(len(cells)), refine
    while len(todo):
        batch = max(1, int(2e7 // (r + 1) ** 3))  # about 160 MB of samples at a time
        again = []
        for lo in range(0, len(todo), batch):
            ids = todo[lo : lo + batch]
            for m, top in zip(ids, _sampled(cells[ids], iso, r), strict=True):
                if top.decided or 2 * r > max_refine:
                    result[m] = top
                else:
                    again.append(m)
        todo, r = np.array(again, dtype=np.int64), 2 * r
    return result


def interpolant_topology(corners, iso, *, refine: int = 16, max_refine: int = 128) -> CellTopology:
    """The trilinear interpolant's topology in one cell (the oracle, see the module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -0.2); c[0, 0, 0] = c[1, 1, 1] = 1.0
    >>> t = interpolant_topology(c, 0.0)
    >>> len(t.pieces), t.loops, t.tunnels  # one tube joining the two corners' loops
    (1, 2, 1)
    """
    return interpolant_topologies(_as_corners(corners)[None], iso, refine=refine, max_refine=max_refine)[0]


def interpolant_pieces(corners, iso, *, refine: int = 16) -> frozenset:
    """The trilinear interpolant's grouping of the cell's intersected edges (the oracle's pieces).

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -1.0); c[0, 0, 0] = c[1, 1, 0] = 3.0
    >>> sorted(sorted(p) for p in interpolant_pieces(c, 0.0))
    [[0, 1, 2, 3, 8, 11]]
    """
    return interpolant_topology(corners, iso, refine=refine, max_refine=max(refine, 128)).pieces


def random_cells(n_cells: int, *, seed: int = 0) -> np.ndarray:
    """``n_cells`` random cells that the iso-value 0 cuts: corner values uniform in [-1, 1]."""
    n_cells = as_positive_int(n_cells, "n_cells")
    rng = np.random.default_rng(seed)
    out = np.empty((0, 2, 2, 2))
    while len(out) < n_cells:
        c = rng.uniform(-1.0, 1.0, size=(2 * n_cells, 2, 2, 2))
        cut = (c.reshape(len(c), -1) >= 0).any(axis=1) & (c.reshape(len(c), -1) < 0).any(axis=1)
        out = np.concatenate([out, c[cut]])
    return out[:n_cells]


def mismatch_rate(method: str, n_cells: int = 1000, *, seed: int = 0, refine: int = 16) -> float:
    """Fraction of random cells (corner values uniform in [-1, 1], iso 0) whose topology by
    ``method`` differs from the trilinear interpolant's.

    Examples
    --------
    >>> mismatch_rate("consistent", 20, seed=1) > mismatch_rate("decider", 20, seed=1)
    True
    """
    method = as_choice(method, METHODS, "method")
    n_cells = as_positive_int(n_cells, "n_cells")
    rng = np.random.default_rng(seed)
    cells = rng.uniform(-1.0, 1.0, size=(n_cells, 2, 2, 2))
    truth = interpolant_topologies(cells, 0.0, refine=refine)
    wrong = sum(not cell_topology(c, 0.0, method).same_as(t) for c, t in zip(cells, truth, strict=True))
    return wrong / n_cells


# -- any extractor's mesh, cell by cell ----------------------------------------------------------

#: Cells laid out for :func:`mesh_cell_topologies`: cell m's corners are the samples
#: ``STRIDE * index + {0, 1}``; the samples between cells belong to no cell that is measured.
STRIDE = 3


def spread_cells(cells, gap_value: float) -> np.ndarray:
    """A volume holding each cell on its own (samples ``3 i``, ``3 i + 1`` along each axis of cell
    i), the samples between cells set to ``gap_value``: any extractor run on it makes, in cell
    m, what it makes for that cell alone (a cell's triangles depend on its 8 samples only)."""
    cells = np.asarray(cells, dtype=np.float64)
    side = int(np.ceil(len(cells) ** (1 / 3)))
    vol = np.full((STRIDE * side,) * 3, gap_value, dtype=np.float64)
    for m, c in enumerate(cells):
        i, j, k = np.unravel_index(m, (side,) * 3)
        vol[STRIDE * i : STRIDE * i + 2, STRIDE * j : STRIDE * j + 2, STRIDE * k : STRIDE * k + 2] = c
    return vol


_EDGE_BY_LINE = {}
for _e, (_p, _q) in enumerate(EDGES):
    _axis = int(np.flatnonzero(CORNERS[_q] - CORNERS[_p])[0])
    _EDGE_BY_LINE[(_axis, *[int(CORNERS[_p][x]) for x in range(3) if x != _axis])] = _e


def mesh_cell_topologies(vertices, faces, n_cells: int) -> list[CellTopology]:
    """The topology in each cell of a mesh extracted (at spacing 1, origin 0) from
    :func:`spread_cells`: triangles go to the cell their centroid lies in, vertices to the cube
    edge they lie on (by position, so duplicated vertices are one; the extractor's positions are
    compared exactly, as a vertex on a grid edge has two integer coordinates)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    side = int(np.ceil(n_cells ** (1 / 3)))
    centroid = v[f].mean(axis=1)
    index = np.floor(centroid / STRIDE).astype(np.int64)
    local = centroid - STRIDE * index
    inside = ((local > 0) & (local < 1)).all(axis=1) & (index < side).all(axis=1)
    cell = np.where(inside, np.ravel_multi_index(np.clip(index, 0, side - 1).T, (side,) * 3), -1)
    order = np.argsort(cell, kind="stable")
    bounds = np.searchsorted(cell[order], np.arange(n_cells + 1))
    out = []
    for m in range(n_cells):
        tris = f[order[bounds[m] : bounds[m + 1]]]
        origin = STRIDE * np.array(np.unravel_index(m, (side,) * 3))
        key_of: dict[tuple[float, ...], int] = {}
        edge_of: dict[int, int] = {}
        triangles: list[tuple[int, ...]] = []
        for t in tris:
            ids = []
            for x in t:
                p = v[x] - origin  # exact: the coordinates are integers plus a fraction
                key = tuple(p)
                if key not in key_of:
                    key_of[key] = len(key_of)
                    # on a cube edge: two coordinates are exactly 0 or 1 (a vertex a hair from a
                    # corner still has its third coordinate strictly inside)
                    on = [a for a in range(3) if p[a] == 0.0 or p[a] == 1.0]
                    edge = -1
                    if len(on) == 2:
                        axis = ({0, 1, 2} - set(on)).pop()
                        edge = _EDGE_BY_LINE[(axis, *[int(p[a] > 0.5) for a in on])]
                    edge_of[key_of[key]] = edge
                ids.append(key_of[key])
            triangles.append(tuple(ids))
        out.append(_triangles_topology(triangles, edge_of))
    return out
