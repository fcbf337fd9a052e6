"""Tests of stitchmesh.fronts: candidate initial fronts from meshes and sparsity patterns."""

import time
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import connected_components, shortest_path

import stitchmesh
from stitchmesh import Mesh, shapes, topology
from stitchmesh.renumbering import fronts
from stitchmesh.stitch import stitch

MATRICES = Path(__file__).parent / "data"  # public Harwell-Boeing patterns (see its README)
MTX = sorted(MATRICES.glob("*.mtx"))


def rectangle(nx=4, ny=3):
    return stitchmesh.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (nx, ny))


def l_prism(k=2):
    a = stitchmesh.box(divisions=(k, k, k))
    return stitch(stitch(a, a.translated([1, 0, 0])), a.translated([0, 1, 0]))


def counts(found):
    return tuple(sum(f.kind == kind for f in found) for kind in ("vertex", "edge", "surface"))


def read_pattern(path):
    return topology.symmetric_pattern(scipy.io.mmread(path))


# -- the Front record ------------------------------------------------------------------
def test_front_is_sorted_read_only_and_hashable():
    front = fronts.Front("edge 0 (3 nodes)", "edge", np.array([5, 2, 9, 2]), path=[5, 2, 9])
    np.testing.assert_array_equal(front.nodes, [2, 5, 9])
    assert front.size == 3 and not front.nodes.flags.writeable
    np.testing.assert_array_equal(front.path, [5, 2, 9])
    same = fronts.Front("edge 0 (3 nodes)", "edge", [2, 5, 9])
    assert front == same and hash(front) == hash(same)
    assert front != fronts.Front("edge 0 (3 nodes)", "edge", [2, 5])
    with pytest.raises(ValueError, match="kind"):
        fronts.Front("x", "corner", [1])
    with pytest.raises(ValueError, match="non-empty integer"):
        fronts.Front("x", "vertex", [])


# -- mesh fronts -----------------------------------------------------------------------
def test_rectangle_box_and_l_prism_counts():
    assert counts(fronts.candidate_fronts(rectangle())) == (4, 4, 0)
    assert counts(fronts.candidate_fronts(stitchmesh.box(divisions=(2, 3, 4)))) == (8, 12, 6)
    assert counts(fronts.candidate_fronts(l_prism())) == (10, 18, 8)


def test_quarter_annulus_and_notched_box_counts():
    annulus = shapes.quarter_annulus((1, 1), (2, 2), (8, 3), origin=(0, 0))
    assert counts(fronts.candidate_fronts(annulus)) == (4, 4, 0)
    notched = shapes.box_with_spherical_notch((2, 2, 2), 1.0, (4, 3))
    search = fronts.find_fronts(notched, kinds=("vertex", "edge", "surface"))
    assert search.found["edge"] == 15 and search.found["surface"] == 7
    assert search.found["vertex"] == len(topology.vertices(notched))


def test_names_kinds_and_order():
    box = stitchmesh.box(divisions=(2, 2, 2))
    found = fronts.candidate_fronts(box)
    assert [f.kind for f in found] == ["vertex"] * 8 + ["edge"] * 12 + ["surface"] * 6
    assert [f.name for f in found[:2]] == ["vertex 0", "vertex 2"]
    assert found[8].name == "edge 0 (3 nodes)" and found[20].name == "surface 0 (9 nodes)"
    edges = topology.boundary_edges(box)
    for front, edge in zip(found[8:20], edges, strict=True):
        np.testing.assert_array_equal(front.path, edge)
        np.testing.assert_array_equal(front.nodes, np.unique(edge))
    # The box's named face sets equal its surfaces: dropped as duplicates.
    search = fronts.find_fronts(box)
    assert search.found["node_set"] == 6 and search.kept["node_set"] == 0
    assert search.duplicates == 6
    assert search.summary() == (
        "26 fronts: 8 vertex, 12 edge, 6 surface, 0 node_set (of 6: 6 duplicates)")


def test_given_node_sets_replace_the_mesh_sets():
    box = stitchmesh.box(divisions=(2, 2, 2))
    found = fronts.candidate_fronts(box, node_sets={"notch": [13, 4, 4], "corner": [0],
                                                     "empty": []})
    named = [f for f in found if f.kind == "node_set"]
    assert [f.name for f in named] == ["set 'notch'"]  # 'corner' is vertex 0
    np.testing.assert_array_equal(named[0].nodes, [4, 13])
    with pytest.raises(ValueError, match=r"node_sets\['bad'\]"):
        fronts.candidate_fronts(box, node_sets={"bad": [0, box.n]})


def test_kinds_select_and_order_the_fronts():
    box = stitchmesh.box(divisions=(2, 2, 2))
    found = fronts.candidate_fronts(box, kinds=("surface", "vertex"))
    assert [f.kind for f in found] == ["surface"] * 6 + ["vertex"] * 8
    with pytest.raises(ValueError, match="kinds"):
        fronts.candidate_fronts(box, kinds=("vertex", "corner"))
    with pytest.raises(ValueError, match="kinds"):
        fronts.candidate_fronts(box, kinds=("vertex", "vertex"))
    graph_kinds = fronts.find_fronts(box, kinds=fronts.FRONT_KINDS)
    assert set(graph_kinds.found) == set(fronts.FRONT_KINDS)
    # A box's pseudo-peripheral nodes are corners, i.e. vertices already listed.
    assert graph_kinds.kept["peripheral"] == 0 and graph_kinds.dropped["peripheral"] == 2
    mixed = fronts.find_fronts(box, kinds=("low_degree", "vertex"),
                               adjacency=topology.node_adjacency(box))
    assert list(mixed.found) == ["low_degree", "vertex"]
    assert mixed.fronts[0].kind == "low_degree"
    with pytest.raises(ValueError, match="adjacency"):
        fronts.find_fronts(box, kinds=("peripheral",), adjacency=sp.eye(3, format="csr"))


def test_cap_per_kind_keeps_spread_vertices_and_the_largest_edges():
    # A comb of 40 separate bars: 80 free ends (vertices) and 40 edges.
    bars = [stitchmesh.line([x, 0.0], [x, 1.0 + x / 10], 2 + (x % 3)) for x in range(40)]
    points = np.vstack([b.points for b in bars])
    offsets = np.cumsum([0] + [b.n for b in bars[:-1]])
    cells = np.vstack([b.cells + o for b, o in zip(bars, offsets, strict=True)])
    comb = Mesh(points, cells, "line")
    search = fronts.find_fronts(comb, max_per_kind=8)
    assert search.found["vertex"] == 80 and search.kept["vertex"] == 8
    assert search.found["edge"] == 40 and search.kept["edge"] == 8
    assert search.capped == {"vertex": 80, "edge": 40}
    assert "capped at 8" in search.summary()
    chosen = np.array([f.nodes[0] for f in search.fronts if f.kind == "vertex"])
    x = comb.points[chosen, 0]
    assert x.min() == 0 and x.max() == 39  # both ends of the comb are kept
    sizes = [f.size for f in search.fronts if f.kind == "edge"]
    assert min(sizes) == 5  # only the longest bars (4 cells) are kept
    unlimited = fronts.find_fronts(comb, max_per_kind=None)
    assert unlimited.kept["vertex"] == 80 and unlimited.capped == {}
    with pytest.raises(ValueError, match="max_per_kind"):
        fronts.find_fronts(comb, max_per_kind=0)


def lattice_sets(count, shape=((0, 0), (1, 0), (1, 1))):
    """A 30 x 30 grid of quads with `count` node sets, translates of one `shape` of grid
    points, along the diagonal band of the grid, and one set that is not a translate."""
    mesh = stitchmesh.quadrilateral([[0, 0], [30, 0], [30, 30], [0, 30]], (30, 30))
    index = np.arange(31 * 31).reshape(31, 31).T  # node (i, j) at x = i, y = j
    assert np.allclose(mesh.points[index[3, 5]], (3, 5))
    sets = {}
    for k in range(count):
        i, j = k % 28, k // 28 * 3
        sets[f"copy{k:02d}"] = [index[i + a, j + b] for a, b in shape]
    sets["other"] = [index[0, 0], index[0, 1], index[1, 0]]  # a reflection of the shape
    return mesh.with_sets(sets)


def test_a_crowd_of_translates_keeps_the_ones_farthest_apart():
    cap = fronts.MAX_FRONTS_PER_KIND
    mesh = lattice_sets(cap + 8)
    search = fronts.find_fronts(mesh, kinds=["node_set"])
    names = [f.name for f in search.fronts]
    kept = [name for name in names if name.startswith("set 'copy")]
    assert len(kept) == fronts.MAX_TRANSLATES == 2
    assert "set 'other'" in names  # not a translate of the others: kept
    assert search.translates["node_set"] == cap + 8 - 2
    assert "translates" in search.summary() and "capped" not in search.summary()
    # the two kept are far apart: the two ends of the band of copies
    centres = [mesh.points[f.nodes].mean(axis=0) for f in search.fronts
               if f.name.startswith("set 'copy")]
    assert np.linalg.norm(centres[0] - centres[1]) > 20
    # None keeps every translate (and then the cap applies)
    every = fronts.find_fronts(mesh, kinds=["node_set"], max_translates=None)
    assert every.translates["node_set"] == 0 and len(every.fronts) == cap


def test_the_mesh_sets_are_taken_as_the_mesh_stores_them(monkeypatch):
    # A mesh's own sets are sorted, distinct and in range: taking them as fronts costs no
    # step per set (a pattern of 15,000 copies has 60,000 of them), only the fronts kept.
    mesh = lattice_sets(200)
    calls = []
    original = fronts.sorted_unique
    monkeypatch.setattr(fronts, "sorted_unique",
                        lambda values: calls.append(1) or original(values))
    search = fronts.find_fronts(mesh, kinds=["node_set"])
    assert len(calls) <= len(search.fronts)
    given = fronts.find_fronts(mesh, node_sets=dict(mesh.node_sets), kinds=["node_set"])
    assert [f.name for f in given.fronts] == [f.name for f in search.fronts]


def test_translates_no_more_than_the_cap_are_all_kept():
    mesh = lattice_sets(fronts.MAX_FRONTS_PER_KIND - 1)
    search = fronts.find_fronts(mesh, kinds=["node_set"])
    assert search.translates["node_set"] == 0
    assert len(search.fronts) == fronts.MAX_FRONTS_PER_KIND


def test_translate_groups_need_the_same_shape_not_the_same_size():
    # sets of the same size whose shapes differ are separate groups
    mesh = lattice_sets(fronts.MAX_FRONTS_PER_KIND + 1)
    index = np.arange(31 * 31).reshape(31, 31).T
    bent = {f"bent{k:02d}": [index[k % 28, 20], index[k % 28 + 2, 20], index[k % 28, 21]]
            for k in range(fronts.MAX_FRONTS_PER_KIND + 1)}
    search = fronts.find_fronts(mesh.with_sets(bent), kinds=["node_set"])
    names = [f.name for f in search.fronts]
    assert sum(name.startswith("set 'copy") for name in names) == 2
    assert sum(name.startswith("set 'bent") for name in names) == 2


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_fronts_are_deterministic_and_independent_of_the_cell_order(seed):
    mesh = l_prism(2)
    first = fronts.candidate_fronts(mesh)
    again = fronts.candidate_fronts(mesh)
    shuffled = Mesh(mesh.points, mesh.cells[np.random.default_rng(seed).permutation(mesh.m)],
                    mesh.cell_type, mesh.node_sets)
    other = fronts.candidate_fronts(shuffled)
    assert first == again == other
    keys = [f.nodes.tobytes() for f in first]
    assert len(set(keys)) == len(keys)


# -- graph mode ------------------------------------------------------------------------
def grid_graph(nx, ny):
    """The 5-point graph of an nx by ny grid, nodes numbered with x fastest."""
    rows, cols = [], []
    for j in range(ny):
        for i in range(nx):
            k = i + nx * j
            if i + 1 < nx:
                rows.append(k), cols.append(k + 1)
            if j + 1 < ny:
                rows.append(k), cols.append(k + nx)
    lower = sp.coo_matrix((np.ones(len(rows)), (cols, rows)), shape=(nx * ny, nx * ny))
    return topology.symmetric_pattern(lower)


def test_peripheral_pair_of_a_path_and_a_grid():
    path = topology.symmetric_pattern(sp.diags([np.ones(9)], [-1], shape=(10, 10)))
    node, far, eccentricity = fronts.pseudo_peripheral_pair(path, 4)
    assert {node, far} == {0, 9} and eccentricity == 9
    grid = grid_graph(5, 7)
    node, far, eccentricity = fronts.pseudo_peripheral_pair(grid, 17)
    assert eccentricity == 4 + 6  # the grid's diameter
    assert {node, far} in ({0, 34}, {4, 30})
    with pytest.raises(ValueError, match="start"):
        fronts.pseudo_peripheral_pair(grid, 35)


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 40), st.integers(0, 2**32 - 1), st.floats(0.02, 0.3))
def test_level_structure_matches_shortest_paths(n, seed, density):
    rng = np.random.default_rng(seed)
    graph = topology.symmetric_pattern(sp.random(n, n, density=density, random_state=rng))
    root = int(rng.integers(n))
    order, pointers = fronts.rooted_levels(graph, root)
    distance = shortest_path(graph, unweighted=True, indices=root)
    reached = np.flatnonzero(np.isfinite(distance))
    assert sorted(order.tolist()) == reached.tolist()
    for level in range(len(pointers) - 1):
        assert np.all(distance[order[pointers[level]:pointers[level + 1]]] == level)


@pytest.mark.parametrize("path", MTX, ids=[p.stem for p in MTX])
def test_pattern_fronts_on_the_reference_matrices(path):
    graph = read_pattern(path)
    found = fronts.pattern_fronts(graph)
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels)
    big = np.flatnonzero(sizes > 1)
    assert len(found) <= fronts.MAX_PATTERN_FRONTS * len(big)
    assert all(f.size == 1 and f.kind in ("peripheral", "low_degree") for f in found)
    starts = [int(f.nodes[0]) for f in found]
    assert len(set(starts)) == len(starts)
    peripheral = [int(f.nodes[0]) for f in found if f.kind == "peripheral"]
    assert sorted(labels[peripheral].tolist()) == sorted(np.repeat(big, 2).tolist())
    # The pair found from each component's first front spans its pseudo-diameter.
    first = peripheral[0::2]
    for u, v in zip(first, peripheral[1::2], strict=True):
        distance = shortest_path(graph, unweighted=True, indices=u)
        assert distance[v] == distance[np.isfinite(distance)].max()
    assert fronts.pattern_fronts(graph) == found  # deterministic


def test_pattern_fronts_reads_the_readme_components():
    graph = read_pattern(MATRICES / "dwt_198.mtx")
    found = fronts.pattern_fronts(graph, max_fronts=3)
    assert sum(f.kind == "peripheral" for f in found) == 2 * 6
    assert len(found) == 3 * 6
    assert found[0].name.endswith("(component 0)")
    single = fronts.pattern_fronts(grid_graph(4, 4), max_fronts=1)
    assert [f.kind for f in single] == ["peripheral", "peripheral"]
    assert "component" not in single[0].name


def test_pattern_fronts_rejects_bad_patterns():
    lower = sp.tril(scipy.io.mmread(MATRICES / "can_24.mtx"), k=-1)
    with pytest.raises(ValueError, match="symmetric"):
        fronts.pattern_fronts(lower)
    assert fronts.pattern_fronts(topology.symmetric_pattern(lower)) == fronts.pattern_fronts(
        read_pattern(MATRICES / "can_24.mtx"))
    with pytest.raises(ValueError, match="square"):
        fronts.pattern_fronts(sp.eye(3, 4, format="csr"))
    with pytest.raises(ValueError, match="sparse"):
        fronts.pattern_fronts(np.eye(3))
    with pytest.raises(ValueError, match="max_fronts"):
        fronts.pattern_fronts(sp.eye(3, format="csr"), max_fronts=-1)
    # Isolated nodes need no front; the diagonal is ignored.
    assert fronts.pattern_fronts(sp.eye(5, format="csr")) == []


@pytest.mark.slow
def test_big_box_timing(record_property):
    mesh = stitchmesh.box(divisions=(100, 100, 100))
    start = time.perf_counter()
    search = fronts.find_fronts(mesh)
    record_property("candidate_fronts_seconds", time.perf_counter() - start)
    assert counts(search.fronts) == (8, 12, 6)
