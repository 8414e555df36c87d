"""The marching cubes table, built by walking faces: its properties, the classes, the 1987 table.

Everything here is checked against the cube's geometry (corner coordinates), facts from the
lecture decks and the literature (class sizes, the seed's worked cases 4 and 9), or an
independent implementation (scikit-image's case table) — never against the builder itself.
"""

import base64
import itertools

import numpy as np
import pytest

from volvis_edu.cubes import symmetry as S
from volvis_edu.cubes import table as T
from volvis_edu.cubes.extract import kernel_tables

CONFIGS = range(256)


def bits(config):
    return [(config >> n) & 1 for n in range(8)]


def edge_faces(e):
    """The two faces (axis, side) an edge lies on, from corner coordinates only."""
    a, b = T.CORNERS[T.EDGES[e]]
    return {(ax, int(a[ax])) for ax in range(3) if a[ax] == b[ax]}


def all_sub_cases():
    """(config, choice, polygons) for every sub-case of the decider's table."""
    for c in CONFIGS:
        faces = T.ambiguous_faces(c)
        for d in range(1 << len(faces)):
            choice = {f: bool((d >> m) & 1) for m, f in enumerate(faces)}
            yield c, choice, T.walk_faces(c, choice)


# -- numbering --------------------------------------------------------------------------------


def test_edges_join_neighbouring_corners_from_lower_to_upper():
    for a, b in T.EDGES:
        step = T.CORNERS[b] - T.CORNERS[a]
        assert sorted(step.tolist()) == [0, 0, 1]  # one unit along one axis, upward
    assert len({frozenset(e) for e in T.EDGES.tolist()}) == 12


def test_faces_are_counter_clockwise_seen_from_outside():
    centre = np.full(3, 0.5)
    for f, corners in enumerate(T.FACES):
        p = T.CORNERS[corners].astype(float)
        normal = np.cross(p[1] - p[0], p[2] - p[1])
        outward = p.mean(axis=0) - centre
        assert normal @ outward > 0, f
        axis, side = f // 2, f % 2
        assert (p[:, axis] == side).all()


def test_cube_index_bits_match_the_seeds_worked_examples():
    # Seed 003 (1-based L&C numbering): case 4 is INDEX 01000001 -> corners v1 and v7, i.e. our v0, v6;
    # triangles e1 e9 e4 and e6 e7 e12 -> our edges {0, 8, 3} and {5, 6, 11}.
    polygons = T.walk_faces(0b01000001)
    assert sorted(sorted(p) for p in polygons) == [[0, 3, 8], [5, 6, 11]]
    # Case 9 is INDEX 10110001 (our v0, v4, v5, v7): one hexagon on edges e1 e4 e6 e7 e10 e11
    # (1-based) -> ours 0, 3, 5, 6, 9, 10.
    (hexagon,) = T.walk_faces(0b10110001)
    assert sorted(hexagon) == [0, 3, 5, 6, 9, 10]


# -- the face walk ----------------------------------------------------------------------------


@pytest.mark.parametrize("config", CONFIGS)
def test_polygons_use_exactly_the_intersected_edges_once(config):
    b = bits(config)
    crossed = [e for e, (p, q) in enumerate(T.EDGES) if b[p] != b[q]]
    for _, _, polygons in [(config, {}, T.walk_faces(config))]:
        used = [e for poly in polygons for e in poly]
        assert sorted(used) == crossed  # every intersected edge, each in exactly one polygon, once
        for poly in polygons:
            assert len(poly) >= 3


def test_every_sub_case_uses_each_intersected_edge_once():
    for c, _, polygons in all_sub_cases():
        assert sorted(e for p in polygons for e in p) == T.intersected_edges(c)


def _left_of(p, q, x, outward):
    """Is x on the left of the segment p -> q, seen from outside along ``outward``?"""
    return np.cross(q - p, x - p) @ outward > 0


def test_segments_keep_the_above_corners_on_their_left_seen_from_outside():
    # The orientation convention, checked with plain geometry: consecutive edges of a loop share
    # one face; on it, the corners on the left of the segment are not all below and the ones on
    # the right not all above (reversed orientation would break exactly this).
    mid = np.array([(T.CORNERS[a] + T.CORNERS[b]) / 2 for a, b in T.EDGES], dtype=float)
    for c, _, polygons in all_sub_cases():
        b = bits(c)
        for poly in polygons:
            for e0, e1 in zip(poly, poly[1:] + poly[:1], strict=True):
                ((axis, side),) = edge_faces(e0) & edge_faces(e1)
                outward = np.zeros(3)
                outward[axis] = 1 if side else -1
                corners = [n for n in range(8) if T.CORNERS[n, axis] == side]
                left = [b[n] for n in corners if _left_of(mid[e0], mid[e1], T.CORNERS[n], outward)]
                right = [b[n] for n in corners if not _left_of(mid[e0], mid[e1], T.CORNERS[n], outward)]
                assert left and right
                assert not all(v == 0 for v in left), (c, poly)
                assert not all(v == 1 for v in right), (c, poly)


def test_consistent_rule_keeps_above_corners_apart_on_ambiguous_faces():
    for c in CONFIGS:
        for f in T.ambiguous_faces(c):
            above = [n for n in T.FACES[f] if bits(c)[n]]
            # the two above corners of the face must be in different "cut-off" regions: no segment
            # on this face runs between the two edges around one below corner
            for poly in T.walk_faces(c):
                for e0, e1 in zip(poly, poly[1:] + poly[:1], strict=True):
                    shared = set(T.EDGES[e0]) & set(T.EDGES[e1])
                    if shared and (f // 2, f % 2) in edge_faces(e0) & edge_faces(e1):
                        assert shared.pop() in above  # each segment cuts off an above corner


def _boundary(triangles):
    """Directed edges of a set of triangles that are not cancelled by their reverse."""
    directed = [(t[i], t[(i + 1) % 3]) for t in triangles for i in range(3)]
    count = {}
    for a, b in directed:
        count[(a, b)] = count.get((a, b), 0) + 1
    out = set()
    for (a, b), n in count.items():
        assert n == 1, "an edge used twice in the same direction: inconsistent winding"
        if (b, a) not in count:
            out.add((a, b))
    return out


def test_triangles_cover_each_polygon_with_consistent_winding():
    for c, _, polygons in all_sub_cases():
        tris = T.triangulate(polygons)
        loop_edges = {(p[i], p[(i + 1) % len(p)]) for p in polygons for i in range(len(p))}
        assert _boundary(tris) == loop_edges
        centred = sum(T.CENTRE in t for t in tris)
        expected = sum(len(p) - 2 for p in polygons)
        assert len(tris) == (expected + 2 if centred else expected)


def test_no_triangle_or_diagonal_lies_in_a_face_of_the_cube():
    # A diagonal along a face could be made by the neighbouring cell too (a non-manifold edge).
    for c, _, polygons in all_sub_cases():
        segments = {frozenset((p[i], p[(i + 1) % len(p)])) for p in polygons for i in range(len(p))}
        for t in T.triangulate(polygons):
            for a, b in itertools.combinations(t, 2):
                if T.CENTRE in (a, b) or frozenset((a, b)) in segments:
                    continue
                assert not (edge_faces(a) & edge_faces(b)), (c, t)


def test_centre_vertices_only_in_decider_sub_cases_that_join_above_corners():
    for c, choice, polygons in all_sub_cases():
        if any(T.CENTRE in t for t in T.triangulate(polygons)):
            assert any(choice.values()), c
    assert not (T.TRIANGLE_TABLE == T.CENTRE).any()


def test_triangle_table_rows_are_the_consistent_polygons():
    for c in CONFIGS:
        row = T.TRIANGLE_TABLE[c]
        tris = [tuple(row[i : i + 3]) for i in range(0, len(row) - 1, 3) if row[i] >= 0]
        assert _boundary(tris) == {
            (p[i], p[(i + 1) % len(p)]) for p in T.walk_faces(c) for i in range(len(p))
        }
        assert row[len(tris) * 3] == -1
    assert T.TRIANGLE_TABLE.shape == (256, 16)  # at most 5 triangles per configuration


def test_edge_table_marks_intersected_edges():
    for c in CONFIGS:
        b = bits(c)
        assert [(T.EDGE_TABLE[c] >> e) & 1 for e in range(12)] == [int(b[p] != b[q]) for p, q in T.EDGES]


def test_ambiguous_faces_are_the_alternating_ones():
    count = 0
    for c in CONFIGS:
        b = bits(c)
        for f in range(6):
            ring = [b[n] for n in T.FACES[f]]
            alternating = ring in ([0, 1, 0, 1], [1, 0, 1, 0])
            assert (f in T.ambiguous_faces(c)) == alternating
            count += alternating
    assert count == 6 * 2 * 16  # per face: 2 of its 16 patterns, times the other 4 corners' 16


def test_face_grid_corners_are_in_grid_order():
    for f, corners in enumerate(T.FACE_GRID_CORNERS):
        axis = f // 2
        t1, t2 = [a for a in range(3) if a != axis]
        coords = [(int(T.CORNERS[n, t1]), int(T.CORNERS[n, t2])) for n in corners]
        assert coords == [(0, 0), (1, 0), (0, 1), (1, 1)]
        assert (T.CORNERS[corners, axis] == f % 2).all()


def test_decider_sub_case_zero_is_the_consistent_table():
    n_amb, amb, sub_start, tri_start, tri_edges = kernel_tables("decider")
    c_amb, _, c_start, c_tri_start, c_tri = kernel_tables("consistent")
    assert not c_amb.any()
    for c in CONFIGS:
        s, cs = sub_start[c], c_start[c]
        assert (
            tri_edges[tri_start[s] : tri_start[s + 1]].tolist()
            == c_tri[c_tri_start[cs] : c_tri_start[cs + 1]].tolist()
        )
        assert n_amb[c] == len(T.ambiguous_faces(c))
        # sub-cases of one configuration are consecutive
        if c < 255:
            assert sub_start[c + 1] - sub_start[c] == 1 << n_amb[c]


def test_walk_faces_rejects_bad_configs():
    for bad in (-1, 256, 3.0, True, "7"):
        with pytest.raises(ValueError, match="config"):
            T.walk_faces(bad)


# -- symmetry and classes ---------------------------------------------------------------------


def test_rotations_are_the_24_proper_symmetries():
    # Each must keep edges as edges and have determinant +1 as a map of coordinates.
    assert len({tuple(r) for r in S.ROTATIONS}) == 24
    edges = {frozenset(e) for e in T.EDGES.tolist()}
    for group, det in ((S.ROTATIONS, 1), (S.REFLECTIONS, -1)):
        for perm in group:
            assert {frozenset((int(perm[a]), int(perm[b]))) for a, b in T.EDGES} == edges
            # the linear part: images of the three unit steps from v0
            origin = T.CORNERS[perm[0]]
            axes = [T.CORNERS[perm[T.EDGES[e, 1]]] - origin for e in (0, 3, 8)]
            assert round(np.linalg.det(np.array(axes, dtype=float))) == det
    assert not {tuple(r) for r in S.ROTATIONS} & {tuple(r) for r in S.REFLECTIONS}


@pytest.mark.parametrize(
    ("reflections", "complement", "count"),
    [(False, False, 23), (False, True, 15), (True, False, 22), (True, True, 14)],
)
def test_class_counts(reflections, complement, count):
    orbits = S.classes(reflections=reflections, complement=complement)
    assert len(orbits) == count == S.burnside_count(reflections=reflections, complement=complement)
    assert sorted(c for o in orbits for c in o) == list(CONFIGS)  # a partition of the 256


def test_classes_are_closed_under_their_operations():
    for orbit in S.classes(complement=True):
        members = set(orbit)
        for c in orbit:
            assert c ^ 0xFF in members
            assert all(S.transform(c, r) in members for r in S.ROTATIONS)


def test_case_sizes_are_lorensen_and_clines():
    # Known sizes of the 15 cases (e.g. Lewiner et al. 2003, Table 1), cases 0..14.
    sizes = [2, 16, 24, 24, 8, 48, 48, 16, 6, 8, 6, 12, 24, 2, 12]
    assert np.bincount(S.CASE_OF, minlength=15).tolist() == sizes
    assert S.CASE_OF[0] == S.CASE_OF[255] == 0 and S.CASE_OF[1] == 1
    assert S.CASE_OF[0b01000001] == 4 and S.CASE_OF[0b10110001] == 9  # seed 003's examples


def test_case_numbers_agree_with_scikit_image():
    luts = pytest.importorskip("skimage.measure._marching_cubes_lewiner_luts")
    shape, text = luts.CASES
    theirs = np.frombuffer(base64.decodebytes(text.encode()), dtype=np.int8).reshape(shape)[:, 0]
    assert (S.CASE_OF == theirs).all()


def test_classify_reconstructs_every_configuration():
    for c in CONFIGS:
        case, r, flip = S.classify(c)
        image = S.transform(int(S.REPRESENTATIVES[case]), S.ROTATIONS[r])
        assert (image ^ 0xFF if flip else image) == c
        if flip:  # complement only where no rotation reaches it
            rep = int(S.REPRESENTATIVES[case])
            assert all(S.transform(rep, rot) != c for rot in S.ROTATIONS)


def test_mirror_pair_11_and_14_swap_under_a_reflection():
    eleven = [c for c in CONFIGS if S.CASE_OF[c] == 11]
    mirrored = {S.transform(c, S.REFLECTIONS[0]) for c in eleven}
    assert all(S.CASE_OF[c] == 14 for c in mirrored)


# -- the classic (1987) table ----------------------------------------------------------------


def test_classic_table_is_a_valid_triangulation_of_every_configuration():
    for c in CONFIGS:
        polys = S.classic_polygons()[c]
        assert sorted(e for p in polys for e in p) == T.intersected_edges(c)


def test_classic_differs_from_consistent_only_on_complemented_ambiguous_configurations():
    for c in CONFIGS:
        same = S.classic_polygons()[c] == tuple(tuple(p) for p in T.walk_faces(c))
        if not T.ambiguous_faces(c):
            assert same, c  # no choice to make: the polygons are forced
        elif bin(c).count("1") <= 4:
            assert same, c  # reached by a rotation: keeps the above corners apart, as the walk does
        else:
            # reached through the complement only: on every ambiguous face the above corners joined
            joined = {f: True for f in T.ambiguous_faces(c)}
            assert S.classic_polygons()[c] == tuple(tuple(p) for p in T.walk_faces(c, joined)), c


def test_classic_disagrees_across_a_face_where_consistent_agrees():
    # Case 3 (v0, v2 above: bottom face ambiguous) below a cell whose top face has the same
    # pattern but is the complement of case 6c ... found by search: a pair of configurations
    # sharing an ambiguous face on which the classic table cuts differently.
    found = False
    for low in CONFIGS:
        if 5 not in T.ambiguous_faces(low):  # face z = 1 of the lower cell
            continue
        top_bits = [bits(low)[n] for n in (4, 5, 6, 7)]
        for upper_rest in range(16):
            up = sum(b << n for n, b in enumerate(top_bits)) | (upper_rest << 4)
            segs = []
            for cfg, face in ((low, 5), (up, 4)):
                loops = S.classic_polygons()[cfg]
                face_edges = set(T.FACE_EDGES[face])
                segs.append(
                    {
                        frozenset((p[i], p[(i + 1) % len(p)]))
                        for p in loops
                        for i in range(len(p))
                        if {p[i], p[(i + 1) % len(p)]} <= face_edges
                    }
                )
            # edges of the upper cell's bottom face are the lower cell's top-face edges shifted by 4
            shifted = {frozenset(e - 4 for e in s) for s in segs[0]}
            if shifted != segs[1]:
                found = True
                break
        if found:
            break
    assert found, "the 1987 table never disagrees across a face: then it would have no holes"
