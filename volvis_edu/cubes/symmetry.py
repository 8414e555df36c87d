"""The cube's symmetries, the classes of the 256 configurations, and the 1987 ("classic") table.

Three operations map a configuration to one with "the same" surface:

- the 24 **rotations** of the cube (they permute its corners);
- the 24 **reflections** (a rotation followed by the point reflection through the centre);
  together with the rotations they make the 48 symmetries of the cube;
- the **complement** (swap above and below: bits ``c ^ 255``), which keeps the intersected edges
  and reverses the surface's orientation.

Counting the classes (orbits) of the 256 configurations, directly and by Burnside's lemma
(the number of orbits is the average number of configurations a group element leaves fixed)::

    rotations                            23
    rotations + complement               15   (Lorensen & Cline's 15 cases, the empty one included)
    rotations + reflections              22
    rotations + reflections + complement 14   (seed 003's "fourteen cases")

Lorensen & Cline (1987) drew one triangulation per class of "rotations + complement" and
obtained the rest by rotating and complementing it. Complementing keeps the segments on an
ambiguous face but swaps which corners they keep apart, so a cell and its neighbour may cut a
shared face in two different ways and leave a hole: :func:`classic_polygons` builds that table
(the base cases triangulated by the face walk) so the lessons can show the holes. Numbering of
the 15 cases as in Lorensen & Cline and Lewiner et al. (2003); for the mirror pair 11/14, case 11
is the class of configuration 23 (corners v0, v1, v2, v4).
"""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np

from .table import CORNERS, EDGES, triangulate

__all__ = [
    "CASE_OF",
    "REFLECTIONS",
    "REPRESENTATIVES",
    "ROTATIONS",
    "burnside_count",
    "classes",
    "classic_polygons",
    "classify",
    "complement",
    "edge_permutation",
    "transform",
]


def _corner_of(xyz) -> int:
    return int(np.flatnonzero((CORNERS == np.asarray(xyz)).all(axis=1))[0])


def _as_permutation(mapping) -> tuple[int, ...]:
    """Corner permutation from a map of (x, y, z) in {0, 1}^3."""
    return tuple(_corner_of(mapping(*CORNERS[n])) for n in range(8))


def _compose(p, q) -> tuple[int, ...]:
    """Apply q, then p."""
    return tuple(p[q[n]] for n in range(8))


def _generate(generators) -> list[tuple[int, ...]]:
    identity = tuple(range(8))
    group, frontier = {identity}, [identity]
    while frontier:
        new = []
        for g in frontier:
            for h in generators:
                gh = _compose(h, g)
                if gh not in group:
                    group.add(gh)
                    new.append(gh)
        frontier = new
    return sorted(group)


# Quarter turns about the z and x axes through the cube's centre generate all 24 rotations.
_TURN_Z = _as_permutation(lambda x, y, z: (1 - y, x, z))
_TURN_X = _as_permutation(lambda x, y, z: (x, 1 - z, y))
_INVERSION = _as_permutation(lambda x, y, z: (1 - x, 1 - y, 1 - z))

#: ``ROTATIONS[r][n]`` = the corner that corner n goes to under rotation r (``ROTATIONS[0]`` is the identity).
ROTATIONS = np.array(_generate([_TURN_Z, _TURN_X]), dtype=np.int64)
#: The 24 improper symmetries (rotation followed by the point reflection through the centre).
REFLECTIONS = np.array(sorted(_compose(_INVERSION, tuple(r)) for r in ROTATIONS), dtype=np.int64)


def transform(config: int, perm) -> int:
    """The configuration after moving every corner n to ``perm[n]``."""
    return sum(1 << int(perm[n]) for n in range(8) if (config >> n) & 1)


def complement(config: int) -> int:
    """Above and below swapped."""
    return int(config) ^ 0xFF


def edge_permutation(perm) -> np.ndarray:
    """``edge_permutation(perm)[e]`` = the edge that edge e goes to when the corners move by ``perm``."""
    lookup = {frozenset((int(a), int(b))): e for e, (a, b) in enumerate(EDGES)}
    return np.array([lookup[frozenset((int(perm[a]), int(perm[b])))] for a, b in EDGES], dtype=np.int64)


def _group(reflections: bool):
    return np.concatenate([ROTATIONS, REFLECTIONS]) if reflections else ROTATIONS


def classes(*, reflections: bool = False, complement: bool = False) -> list[list[int]]:
    """The orbits of the 256 configurations under the rotations (and optionally more).

    Returns the orbits as sorted lists, ordered by their smallest member.

    Examples
    --------
    >>> len(classes()), len(classes(complement=True))
    (23, 15)
    >>> len(classes(reflections=True)), len(classes(reflections=True, complement=True))
    (22, 14)
    """
    group = _group(reflections)
    seen, orbits = set(), []
    for c in range(256):
        if c in seen:
            continue
        orbit = {transform(c, g) for g in group}
        if complement:
            orbit |= {x ^ 0xFF for x in orbit}
        seen |= orbit
        orbits.append(sorted(orbit))
    return orbits


def _cycles(perm) -> list[int]:
    lengths, done = [], set()
    for start in range(8):
        if start in done:
            continue
        n, length = start, 0
        while n not in done:
            done.add(n)
            n = int(perm[n])
            length += 1
        lengths.append(length)
    return lengths


def burnside_count(*, reflections: bool = False, complement: bool = False) -> int:
    """The number of classes by Burnside's lemma: the mean number of configurations a symmetry fixes.

    A corner permutation fixes a configuration when the bits are constant on each of its cycles:
    ``2 ** (number of cycles)`` configurations. Permutation-then-complement fixes one when the
    bits alternate along each cycle, possible only if every cycle has even length.

    Examples
    --------
    >>> burnside_count(), burnside_count(complement=True)
    (23, 15)
    """
    group = _group(reflections)
    total = 0
    for g in group:
        cyc = _cycles(g)
        total += 2 ** len(cyc)
        if complement:
            total += 2 ** len(cyc) if all(n % 2 == 0 for n in cyc) else 0
    size = len(group) * (2 if complement else 1)
    assert total % size == 0
    return total // size


def _adjacent(a: int, b: int) -> bool:
    return int(np.abs(CORNERS[a] - CORNERS[b]).sum()) == 1


def _case_number(corners: list[int], chirality_class: frozenset) -> int:
    """Lorensen & Cline's case number of a set of at most 4 above corners, from its shape."""
    k = len(corners)
    pairs = [(a, b) for a, b in itertools.combinations(corners, 2) if _adjacent(a, b)]
    if k <= 1:
        return k
    if k == 2:
        distance = int(np.abs(CORNERS[corners[0]] - CORNERS[corners[1]]).sum())
        return {1: 2, 2: 3, 3: 4}[distance]
    if k == 3:
        return {2: 5, 1: 6, 0: 7}[len(pairs)]
    degree = {n: sum(n in p for p in pairs) for n in corners}
    if len(pairs) == 4:
        return 8  # a whole face
    if len(pairs) == 3:
        if max(degree.values()) == 3:
            return 9  # a corner and its three neighbours
        return 11 if sum(1 << n for n in corners) in chirality_class else 14  # a zig-zag path
    if len(pairs) == 2:
        return 10 if max(degree.values()) == 1 else 12  # two opposite edges / an L and a far corner
    return 13  # four corners, no two adjacent


@cache
def _case_tables():
    case11 = frozenset(transform(23, r) for r in ROTATIONS)
    case_of = np.zeros(256, dtype=np.int64)
    for orbit in classes(complement=True):
        rep = min(orbit, key=lambda c: (bin(c).count("1"), c))
        corners = [n for n in range(8) if (rep >> n) & 1]
        number = _case_number(corners, case11 | frozenset(x ^ 0xFF for x in case11))
        case_of[orbit] = number
    reps = np.zeros(15, dtype=np.int64)
    for number in range(15):
        members = np.flatnonzero(case_of == number)
        reps[number] = min(members, key=lambda c: (bin(int(c)).count("1"), int(c)))
    return case_of, reps


#: ``CASE_OF[config]`` = Lorensen & Cline's case number (0..14) of each configuration.
CASE_OF = _case_tables()[0]
#: ``REPRESENTATIVES[case]`` = the configuration drawn for each case: fewest above corners, then smallest.
REPRESENTATIVES = _case_tables()[1]


def classify(config: int) -> tuple[int, int, bool]:
    """Which base case a configuration is, and how to get it from that case's representative.

    Returns ``(case, rotation, complemented)`` such that
    ``config == transform(REPRESENTATIVES[case], ROTATIONS[rotation])``, complemented if
    ``complemented``. A plain rotation is preferred when both work.

    Examples
    --------
    >>> case, r, flipped = classify(0b01000001)  # v0 and v6 above: opposite corners
    >>> case, flipped, transform(int(REPRESENTATIVES[case]), ROTATIONS[r]) == 0b01000001
    (4, False, True)
    >>> classify(254)  # seven corners above: case 1, complemented
    (1, 0, True)
    """
    if isinstance(config, bool) or not isinstance(config, int | np.integer) or not 0 <= int(config) <= 255:
        raise ValueError(f"config must be an integer in 0..255, got {config!r}")
    case = int(CASE_OF[int(config)])
    rep = int(REPRESENTATIVES[case])
    for flip in (False, True):
        for r, rot in enumerate(ROTATIONS):
            image = transform(rep, rot)
            if (image ^ 0xFF if flip else image) == int(config):
                return case, r, flip
    raise AssertionError("unreachable: every configuration is in its case's orbit")


def _canonical(loop: list[int]) -> list[int]:
    start = loop.index(min(loop))
    return loop[start:] + loop[:start]


@cache
def classic_polygons() -> tuple[tuple[tuple[int, ...], ...], ...]:
    """The 1987 construction: the 15 base cases' polygons, moved to all 256 configurations.

    Each base case is triangulated by the face walk (which keeps its above corners apart on
    ambiguous faces). A configuration reached by rotation gets the rotated polygons; one reached
    only through the complement gets them reversed, which on an ambiguous face keeps the *below*
    corners apart instead. Neighbouring cells may then disagree on a shared face: the holes.
    """
    from .table import walk_faces

    base = {case: walk_faces(int(REPRESENTATIVES[case])) for case in range(15)}
    out = []
    for config in range(256):
        case, r, flip = classify(config)
        perm = edge_permutation(ROTATIONS[r])
        loops = [[int(perm[e]) for e in loop] for loop in base[case]]
        if flip:
            loops = [loop[::-1] for loop in loops]
        out.append(tuple(sorted(tuple(_canonical(loop)) for loop in loops)))
    return tuple(out)


def classic_triangles(config: int) -> list[tuple[int, int, int]]:
    """Triangles of the classic table for one configuration (each polygon triangulated)."""
    return triangulate(classic_polygons()[int(config)])
