"""Tests of the frontal renumbering (sections 3.4 and 3.5 of the paper)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp
from compositions import random_composition
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import reverse_cuthill_mckee, shortest_path

import stitchmesh as sm
from stitchmesh import Mesh, ParameterError, box, quadrilateral
from stitchmesh.renumbering import (
    Front,
    RenumberOptions,
    bandwidth,
    half_bandwidth,
    profile,
    renumber,
    renumber_pattern,
)
from stitchmesh.renumbering.metrics import cells_bandwidth_profile
from stitchmesh.renumbering.options import MESH_FINALISTS, ORDERS
from stitchmesh.topology import node_adjacency, pattern_components, symmetric_pattern

MATRICES = Path(__file__).parent / "data"  # public Harwell-Boeing patterns (see its README)
FULL_SET = os.environ.get("STITCHMESH_MATRICES")  # folder of the 46 DWT/CAN/BCSSTK patterns


# -- helpers -----------------------------------------------------------------------------
def dense_metrics(matrix) -> tuple[int, int]:
    """Bandwidth and profile by brute force on a dense symmetric pattern."""
    a = np.asarray(matrix != 0)
    a = a | a.T
    n = len(a)
    rows, cols = np.nonzero(a)
    band = int(np.abs(rows - cols).max()) if len(rows) else 0
    prof = 0
    for i in range(n):
        lower = np.flatnonzero(a[i, : i + 1])
        prof += i - (lower[0] if len(lower) else i)
    return band, prof


def mesh_pattern(mesh: Mesh) -> np.ndarray:
    """Dense share-a-cell pattern of a small mesh, by a loop over cells."""
    a = np.zeros((mesh.n, mesh.n), dtype=bool)
    for cell in mesh.cells:
        a[np.ix_(cell, cell)] = True
    return a


def levels_from(mesh_or_graph, front) -> np.ndarray:
    """Breadth-first level of every node from the node set `front` (multi-source)."""
    graph = node_adjacency(mesh_or_graph) if isinstance(mesh_or_graph, Mesh) else mesh_or_graph
    distances = shortest_path(graph, unweighted=True, indices=np.asarray(front))
    return distances.min(axis=0)


def check_result(mesh: Mesh, result) -> None:
    """Every invariant a renumbering of `mesh` must keep."""
    n, m = mesh.n, mesh.m
    assert np.array_equal(np.sort(result.new_of_old), np.arange(n))
    assert np.array_equal(result.old_of_new[result.new_of_old], np.arange(n))
    assert np.array_equal(np.sort(result.cell_new_of_old), np.arange(m))
    assert np.array_equal(result.cell_old_of_new[result.cell_new_of_old], np.arange(m))
    new = result.mesh
    # Same geometry and connectivity, up to the permutations.
    assert np.array_equal(new.points[result.new_of_old], mesh.points)
    assert np.array_equal(new.cells, result.new_of_old[mesh.cells[result.cell_old_of_new]])
    assert new.cell_type == mesh.cell_type and new.name == mesh.name
    for name, nodes in mesh.node_sets.items():
        assert np.array_equal(new.node_sets[name], np.sort(result.new_of_old[nodes]))
    for name, cells in mesh.cell_sets.items():
        assert np.array_equal(new.cell_sets[name], np.sort(result.cell_new_of_old[cells]))
    # Cells in order of their lowest new node.
    low = new.cells.min(axis=1)
    assert np.all(np.diff(low) >= 0)
    # Reported statistics equal the ones recomputed from the input and the output.
    assert result.bandwidth_before == bandwidth(mesh)
    assert result.bandwidth_after == bandwidth(new)
    assert result.profile_before == profile(mesh)
    assert result.profile_after == profile(new)
    dofs = result.dofs_per_node
    assert result.half_bandwidth_before == half_bandwidth(mesh, dofs)
    assert result.half_bandwidth_after == half_bandwidth(new, dofs)
    assert result.half_bandwidth_after == (result.bandwidth_after + 1) * dofs
    # Meshes are valid (the public constructor re-checks everything).
    Mesh(new.points, new.cells, new.cell_type, dict(new.node_sets), dict(new.cell_sets),
         new.name)


# -- metrics -----------------------------------------------------------------------------
def test_metrics_of_a_strip_by_hand():
    # 3 quads in a row, nodes numbered along the bottom then along the top:
    # 0 1 2 3 / 4 5 6 7, each cell spans n_min = i, n_max = i + 5.
    mesh = quadrilateral([(0, 0), (3, 0), (3, 1), (0, 1)], (3, 1))
    assert bandwidth(mesh) == 5
    assert half_bandwidth(mesh) == 12  # (5 + 1) * V with V = 2 (2D)
    assert half_bandwidth(mesh, dofs_per_node=3) == 18
    # rows 0..3 see nothing below them except row i-1 (rows 1, 2, 3: 1 each);
    # rows 4..7 start at nodes 0, 0, 1, 2.
    assert profile(mesh) == 3 + (4 - 0) + (5 - 0) + (6 - 1) + (7 - 2)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 25), st.floats(0.05, 0.6), st.integers(0, 2**31 - 1))
def test_pattern_metrics_equal_brute_force(n, density, seed):
    rng = np.random.default_rng(seed)
    a = rng.random((n, n)) < density
    np.fill_diagonal(a, rng.random(n) < 0.5)  # the diagonal never counts
    matrix = sp.csr_matrix(a.astype(float))
    band, prof = dense_metrics(a)
    assert bandwidth(matrix) == band
    assert profile(matrix) == prof
    assert half_bandwidth(matrix) == band + 1


def test_mesh_metrics_equal_brute_force():
    mesh = box(size=(2.0, 1.0, 1.5), divisions=(3, 2, 2))
    band, prof = dense_metrics(mesh_pattern(mesh))
    assert bandwidth(mesh) == band
    assert profile(mesh) == prof
    assert half_bandwidth(mesh) == (band + 1) * 3


def test_half_bandwidth_rejects_bad_dofs():
    mesh = box(divisions=(1, 1, 1))
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="dofs_per_node"):
            half_bandwidth(mesh, bad)


# -- the renumbering of meshes -----------------------------------------------------------
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 6)),
       st.sampled_from(["frontal", "paper"]), st.integers(0, 2**31 - 1))
def test_renumbering_of_boxes_is_a_consistent_permutation(divisions, method, seed):
    rng = np.random.default_rng(seed)
    mesh = box(size=tuple(rng.uniform(0.5, 3.0, 3)), divisions=divisions)
    # Scramble the input numbering so that the renumbering has something to do.
    scramble = rng.permutation(mesh.n)
    inverse = np.argsort(scramble)
    cell_order = rng.permutation(mesh.m)
    scrambled = Mesh(mesh.points[scramble], inverse[mesh.cells[cell_order]], mesh.cell_type,
                     {k: inverse[v] for k, v in mesh.node_sets.items()},
                     {"odd": np.arange(1, mesh.m, 2)}, "scrambled")
    result = renumber(scrambled, method=method)
    check_result(scrambled, result)
    assert result.bandwidth_after <= result.bandwidth_before or result.bandwidth_before < 2


def test_quadrilateral_strip_and_sets():
    mesh = quadrilateral([(0, 0), (8, 0), (8, 2), (0, 2)], (8, 2))
    result = renumber(mesh)
    check_result(mesh, result)
    # A strip is best numbered across its short side: 3 nodes per front.
    assert result.bandwidth_after == 4
    assert result.front.kind in ("edge", "node_set")
    assert result.front.size == 3


def test_paper_method_numbers_the_initial_front_first_then_front_by_front():
    mesh = quadrilateral([(0, 0), (4, 0), (4, 3), (0, 3)], (4, 3))
    start = mesh.node_sets["left"]
    front = Front("left side", "node_set", start)
    result = renumber(mesh, method="paper", fronts=[front])
    check_result(mesh, result)
    k = len(start)
    assert np.array_equal(result.old_of_new[:k], np.sort(start))  # numbers 1..k (0-based 0..k-1)
    # The later fronts are the breadth-first levels, each numbered consecutively.
    levels = levels_from(mesh, start)[result.old_of_new]
    assert np.all(np.diff(levels) >= 0)
    assert result.front == front
    assert [row["front"] for row in result.candidates] == ["left side"]


def test_paper_method_numbers_each_front_in_the_order_found():
    # Two quads side by side, front = node 0; the paper walks node 0's cell (cell 0),
    # whose nodes in local order are 0, 1, 4, 3 (4 = top middle), so the second front is
    # numbered 1, 4, 3 in that order; then the third: cell 1 (via node 1) gives 2, 5.
    mesh = quadrilateral([(0, 0), (2, 0), (2, 1), (0, 1)], (2, 1))
    assert mesh.cells.tolist() == [[0, 1, 4, 3], [1, 2, 5, 4]]
    result = renumber(mesh, method="paper", fronts=[Front("corner", "vertex", [0])])
    assert result.old_of_new.tolist() == [0, 1, 4, 3, 2, 5]


def test_frontal_fronts_are_consecutive_and_the_winner_is_the_best_candidate():
    mesh = box(size=(3.0, 1.0, 1.0), divisions=(9, 3, 3))
    exhaustive = renumber(mesh, options=RenumberOptions(finalists=1000))  # nothing abandoned
    assert not any(row["abandoned"] for row in exhaustive.candidates)
    best = min(row["bandwidth"] for row in exhaustive.candidates)
    assert exhaustive.bandwidth_after == best
    result = renumber(mesh)
    assert result.bandwidth_after == best
    winner = [row for row in result.candidates if row["winner"]]
    assert len(winner) == 1 and winner[0]["bandwidth"] == best
    assert winner[0]["l"] == result.half_bandwidth_after
    for row in result.candidates:
        if row["abandoned"]:  # a mesh's candidate that can at best tie is abandoned too
            assert row["bandwidth"] >= best and row["profile"] is None
        else:
            assert row["bandwidth"] >= best
    # Candidates that cannot be among the MESH_FINALISTS best are abandoned, not run to the
    # end (scipy's RCM numbering is a finished candidate of its own).
    finished = [row for row in result.candidates if not row["abandoned"]]
    frontal = [row for row in finished if row["order"] != "rcm"]
    assert 1 <= len(frontal) <= MESH_FINALISTS < len(result.candidates)
    assert winner[0] in finished
    # The numbering goes front by front from the winning front (or back, reversed).
    levels = levels_from(mesh, result.front.nodes)[result.old_of_new]
    steps = np.diff(levels)
    assert np.all(steps >= 0) or np.all(steps <= 0)


@pytest.mark.parametrize("divisions", [(8, 4, 4), (4, 8, 3), (5, 4, 9), (6, 6, 6)])
def test_single_box_is_numbered_plane_by_plane_from_its_smallest_face(divisions):
    mesh = box(divisions=divisions)
    nodes = np.array(divisions) + 1
    # Plane by plane along the longest axis, rows along the middle one: a node sees the
    # next plane up to one row and one node further.
    order = np.sort(nodes)
    smallest_face = order[0] * order[1] + order[0] + 1
    largest_face = order[1] * order[2] + order[1] + 1
    result = renumber(mesh)
    check_result(mesh, result)
    assert result.bandwidth_after <= smallest_face <= largest_face
    assert result.front.kind in ("surface", "node_set")


def test_two_boxes_sharing_a_face_beat_rcm_by_half():
    from stitchmesh.stitch import stitch

    a = box((6, 6, 6), (6, 6, 6), origin=(0, 0, 0))
    b = box((6, 6, 6), (6, 6, 6), origin=(6, 0, 0))
    mesh = stitch(a, b)
    graph = node_adjacency(mesh)
    rcm = reverse_cuthill_mckee(graph, symmetric_mode=True)
    rcm_band = bandwidth(graph[rcm][:, rcm])
    result = renumber(mesh)
    check_result(mesh, result)
    assert result.bandwidth_after == 7 * 7 + 7 + 1
    assert 2 * result.bandwidth_after <= rcm_band


def test_disconnected_mesh_numbers_each_component_in_turn():
    left = box((2, 1, 1), (4, 2, 2), origin=(0, 0, 0))
    right = box((1, 1, 1), (2, 2, 2), origin=(5, 0, 0))
    mesh = Mesh(np.vstack([right.points, left.points]),
                np.vstack([right.cells, left.cells + right.n]), "hexahedron",
                {"right_xmin": right.node_sets["xmin"]}, name="two bodies")
    result = renumber(mesh)
    check_result(mesh, result)
    components = {row["component"] for row in result.candidates}
    assert len(components) == 2 and len(result.fronts) == 2
    # The component of node 0 comes first and takes the numbers 0 .. right.n - 1.
    assert set(result.old_of_new[:right.n].tolist()) == set(range(right.n))
    band_left = renumber(left).bandwidth_after
    band_right = renumber(right).bandwidth_after
    assert result.bandwidth_after == max(band_left, band_right)
    assert result.front == result.fronts[int(band_left > band_right)] or band_left == band_right


def test_fronts_that_miss_a_component_fall_back_to_a_peripheral_start():
    left = box((2, 1, 1), (4, 2, 2), origin=(0, 0, 0))
    right = box((1, 1, 1), (2, 2, 2), origin=(5, 0, 0))
    mesh = Mesh(np.vstack([left.points, right.points]),
                np.vstack([left.cells, right.cells + left.n]), "hexahedron")
    fronts = {"xmin of the left box": left.node_sets["xmin"]}
    result = renumber(mesh, fronts=fronts, method="paper")
    check_result(mesh, result)
    kinds = sorted((row["component"], row["kind"]) for row in result.candidates)
    assert [kind for _, kind in kinds] == ["node_set", "peripheral"]
    # The default adds peripheral starts and scipy's RCM to every component.
    result = renumber(mesh, fronts=fronts)
    check_result(mesh, result)
    kinds = {c: {row["kind"] for row in result.candidates if row["component"] == c}
             for c in (0, 1)}
    assert kinds == {0: {"node_set", "peripheral"}, 1: {"peripheral"}}


def test_front_split_across_components_and_front_validation():
    left = quadrilateral([(0, 0), (2, 0), (2, 1), (0, 1)], (2, 1))
    right = quadrilateral([(3, 0), (5, 0), (5, 1), (3, 1)], (2, 1))
    mesh = Mesh(np.vstack([left.points, right.points]),
                np.vstack([left.cells, right.cells + left.n]), "quad")
    both = Front("both bottoms", "node_set",
                 np.concatenate([left.node_sets["bottom"], right.node_sets["bottom"] + left.n]))
    result = renumber(mesh, fronts=[both], method="paper")
    check_result(mesh, result)
    assert [row["start_size"] for row in result.candidates] == [3, 3]
    assert np.array_equal(result.old_of_new[:3], left.node_sets["bottom"])
    with pytest.raises(ValueError, match="outside"):
        renumber(mesh, fronts=[Front("far", "node_set", [mesh.n + 3])])
    with pytest.raises(ValueError, match="at least one"):
        renumber(mesh, fronts=[])


def test_line_meshes_and_options():
    from stitchmesh import polyline

    frame = polyline([(0, 0), (1, 0), (1, 1), (0, 1)], divisions=3)
    result = renumber(frame)
    check_result(frame, result)
    assert result.bandwidth_after == 1
    for options in ({"order": "cm"}, {"order": "found"}, {"peripheral": True},
                    {"refine": 3, "finalists": 2}, {"reverse": False}):
        check_result(frame, renumber(frame, options=RenumberOptions(**options)))


@pytest.mark.parametrize("kwargs, message", [
    ({"method": "rcm"}, "method"),
    ({"dofs_per_node": 0}, "dofs_per_node"),
    ({"options": {"finalists": 2}}, "options: expected a RenumberOptions, got dict"),
])
def test_renumber_rejects_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        renumber(box(divisions=(2, 2, 2)), **kwargs)


@pytest.mark.parametrize("fields, message", [
    ({"order": "random"}, r"order: expected one or more distinct of \['found', 'cm', 'nearest'\]"),
    ({"order": ("cm", "cm")}, "order"),
    ({"order": ()}, "order"),
    ({"refine": -1}, "refine: expected a non-negative integer, got -1"),
    ({"refine": True}, "refine"),
    ({"finalists": 0}, "finalists: expected a positive integer, got 0"),
])
def test_renumber_options_are_checked_when_made(fields, message):
    with pytest.raises(ParameterError, match=message):
        RenumberOptions(**fields)


def test_renumber_options_are_one_frozen_object_and_a_pattern_has_no_nearest_order():
    options = RenumberOptions(order=["cm", "found"], finalists=2)
    assert options.order == ("cm", "found")  # a list becomes a tuple: hashable
    assert hash(options) == hash(RenumberOptions(order=("cm", "found"), finalists=2))
    with pytest.raises(AttributeError):
        options.finalists = 3
    with pytest.raises(TypeError):
        renumber(box(divisions=(2, 2, 2)), finalists=2)  # tuning is one object, not keywords
    with pytest.raises(ParameterError, match=r"order: expected one or more distinct of "
                                             r"\['found', 'cm'\], got 'nearest'"):
        renumber_pattern(sp.eye(3, format="csr"), options=RenumberOptions(order="nearest"))


def test_reversal_keeps_the_bandwidth_and_lowers_the_profile():
    mesh = quadrilateral([(0, 0), (6, 0), (6, 4), (0, 4)], (6, 4))
    forward = renumber(mesh, options=RenumberOptions(reverse=False))
    best = renumber(mesh)
    assert best.bandwidth_after == forward.bandwidth_after
    assert best.profile_after <= forward.profile_after


# -- graph mode --------------------------------------------------------------------------
def test_pattern_renumbering_of_a_scrambled_grid():
    mesh = quadrilateral([(0, 0), (12, 0), (12, 3), (0, 3)], (12, 3))
    graph = node_adjacency(mesh)
    scramble = np.random.default_rng(7).permutation(mesh.n)
    scrambled = graph[scramble][:, scramble]
    result = renumber_pattern(scrambled)
    assert np.array_equal(np.sort(result.new_of_old), np.arange(mesh.n))
    expected = scrambled[result.old_of_new][:, result.old_of_new]
    assert (abs(result.pattern - expected)).nnz == 0
    assert result.bandwidth_after == bandwidth(result.pattern) == bandwidth(expected)
    assert result.profile_after == profile(expected)
    assert result.bandwidth_before == bandwidth(scrambled)
    # Across the short side the bandwidth is 5; from single start nodes (graph mode has no
    # edges to start from) the first fronts are L-shaped, one node wider.
    rcm = reverse_cuthill_mckee(scrambled.tocsr(), symmetric_mode=True)
    assert result.bandwidth_after <= min(6, bandwidth(scrambled[rcm][:, rcm]))
    assert result.half_bandwidth_after == result.bandwidth_after + 1


def test_pattern_paper_method_and_permuted_values():
    a = sp.random(30, 30, density=0.1, random_state=3, format="csr")
    a = a + a.T + sp.eye(30)
    result = renumber_pattern(a, method="paper", dofs_per_node=2)
    permuted = result.permuted(a)
    assert np.allclose(permuted.toarray(), a.toarray()[np.ix_(result.old_of_new,
                                                                result.old_of_new)])
    assert result.half_bandwidth_after == 2 * (result.bandwidth_after + 1)
    assert result.bandwidth_after == bandwidth(permuted)


def test_disconnected_pattern_with_isolated_nodes():
    blocks = [symmetric_pattern(sp.diags([1.0, 1.0], [-1, 1], shape=(k, k))) for k in (5, 1, 7, 1)]
    graph = sp.block_diag(blocks, format="csr")
    scramble = np.random.default_rng(1).permutation(graph.shape[0])
    scrambled = graph[scramble][:, scramble]
    result = renumber_pattern(scrambled)
    assert np.array_equal(np.sort(result.old_of_new), np.arange(graph.shape[0]))
    assert result.bandwidth_after == 1  # paths numbered end to end
    assert len(result.fronts) == 2  # isolated nodes need no front
    empty = renumber_pattern(sp.csr_matrix((4, 4)))
    assert empty.bandwidth_after == 0 and len(empty.old_of_new) == 4


def test_pattern_rejects_non_square():
    with pytest.raises(ValueError, match="square"):
        renumber_pattern(sp.csr_matrix((3, 4)))


def _readme_rcm(folder: Path) -> dict[str, int]:
    text = (folder / "README.md").read_text()
    rows = re.findall(r"^\| (\w+) \| \d+ \| \d+ \| \d+ \| \d+ \| (\d+) \|", text, re.M)
    return {name: int(value) for name, value in rows}


def _never_worse_than_rcm(files) -> float:
    """Check each pattern against scipy RCM; return the geometric mean of ours / RCM."""
    ratios = []
    for path in files:
        graph = symmetric_pattern(scipy.io.mmread(path))
        rcm = reverse_cuthill_mckee(graph, symmetric_mode=True)
        rcm_band = bandwidth(graph[rcm][:, rcm])
        result = renumber_pattern(graph)
        assert result.bandwidth_after <= rcm_band, path.name
        assert result.bandwidth_after == bandwidth(result.pattern)
        ratios.append(result.bandwidth_after / rcm_band)
    return float(np.exp(np.mean(np.log(ratios))))


def test_never_worse_than_scipy_rcm_on_the_bundled_matrices():
    files = sorted(MATRICES.glob("*.mtx"))
    assert len(files) == 28
    assert set(_readme_rcm(MATRICES)) == {path.stem for path in files}
    assert _never_worse_than_rcm(files) <= 0.75


@pytest.mark.slow
def test_never_worse_than_scipy_rcm_on_the_46_matrices():
    if not FULL_SET or not Path(FULL_SET).is_dir():
        pytest.skip("set STITCHMESH_MATRICES to the folder of the 46 reference matrices (not in "
                    "the repository; tests/data holds 28 of them)")
    full_set = Path(FULL_SET)
    files = sorted(full_set.glob("*.mtx"))
    assert len(files) == 46
    assert set(_readme_rcm(full_set)) == {path.stem for path in files}
    assert _never_worse_than_rcm(files) <= 0.75


def test_two_boxes_beat_gmsh_rcmk_by_half():
    gmsh = pytest.importorskip("gmsh")
    from stitchmesh.stitch import stitch

    mesh = stitch(box((8, 8, 8), (8, 8, 8), origin=(0, 0, 0)),
                  box((8, 8, 8), (8, 8, 8), origin=(8, 0, 0)))
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        gmsh.model.add("two boxes")
        gmsh.model.addDiscreteEntity(3, 1)
        gmsh.model.mesh.addNodes(3, 1, np.arange(1, mesh.n + 1), mesh.points.ravel())
        gmsh.model.mesh.addElements(3, 1, [5], [np.arange(1, mesh.m + 1)],
                                    [(mesh.cells + 1).ravel()])
        old, new = gmsh.model.mesh.computeRenumbering("RCMK")
    finally:
        gmsh.finalize()
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[np.asarray(old, dtype=np.intp) - 1] = np.asarray(new, dtype=np.intp) - 1
    cells = new_of_old[mesh.cells]
    rcmk = int((cells.max(axis=1) - cells.min(axis=1)).max())
    assert 2 * renumber(mesh).bandwidth_after <= rcmk


def _benchmark(name: str):
    """The module ``benchmarks/<name>.py``."""
    import importlib.util
    import sys

    folder = Path(__file__).parents[1] / "benchmarks"
    sys.path.insert(0, str(folder))  # (benchmarks/renumber.py imports benchmarks/tubesheet.py)
    spec = importlib.util.spec_from_file_location(f"{name}_benchmark", folder / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.parametrize(("dim", "count", "order", "lattice"), [
    (2, 6, 1, "square"), (2, 6, 1, "staggered"), (2, 6, 1, "two-sizes"), (2, 6, 2, "square"),
    (2, 5, 2, "staggered"), (3, 4, 1, "square"), (3, 4, 1, "staggered"), (3, 3, 2, "square"),
    (3, 3, 2, "two-sizes"),
    # above the size limit of the level search: screened by breadth-first numberings
    (2, 20, 1, "square"), (2, 20, 1, "staggered"), (3, 12, 1, "square"),
])
def test_tube_sheets_are_no_wider_than_gmsh_rcmk(dim, count, order, lattice):
    # The body the tool is for (benchmarks/tubesheet.py's model files), linear and
    # quadratic, three lattices: never wider than Gmsh's RCMK on the same mesh, whose
    # profile benchmarks/renumber.py --tubesheets reports beside ours.
    pytest.importorskip("gmsh")
    module = _benchmark("renumber")
    mesh = module.tube_sheet(dim, count, order, lattice)
    rcmk_band, _ = module.gmsh_rcmk_metrics(mesh)
    result = renumber(mesh)
    check_result(mesh, result)
    assert result.bandwidth_after <= rcmk_band


@pytest.mark.slow
def test_benchmark_script_runs_and_meets_its_targets(capsys):
    module = _benchmark("renumber")
    assert module.main(["--skip-choices"]) == 0
    out = capsys.readouterr().out
    assert "MISSED" not in out
    assert "## (a)" in out and "## (b)" in out


@pytest.mark.parametrize("method", ["frontal", "paper"])
@pytest.mark.parametrize("serendipity", [False, True])
def test_quadratic_cells(method, serendipity):
    for mesh in (box(size=(3, 1, 1), divisions=(6, 2, 2), order=2, serendipity=serendipity),
                 quadrilateral([(0, 0), (6, 0), (6, 2), (0, 2)], (6, 2), order=2,
                               serendipity=serendipity)):
        graph = node_adjacency(mesh)
        rcm = reverse_cuthill_mckee(graph, symmetric_mode=True)
        result = renumber(mesh, method=method)
        check_result(mesh, result)
        assert result.bandwidth_after <= bandwidth(graph[rcm][:, rcm])


def test_frontal_method_never_makes_a_numbering_worse():
    # a 3x3 quad9 block is numbered row by row already; the best of one finalist's
    # refinement does not do better (eight finalists find a smaller profile)
    plate = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (3, 3), order=2)
    result = sm.renumber(plate, options=sm.RenumberOptions(finalists=1))
    assert result.kept_original
    assert result.mesh is plate
    assert (result.bandwidth_after, result.profile_after) == (result.bandwidth_before,
                                                              result.profile_before)
    np.testing.assert_array_equal(result.new_of_old, np.arange(plate.n))
    assert result.to_dict()["kept_original"] is True
    # the paper's method stays faithful and returns its own numbering
    assert not sm.renumber(plate, method="paper").kept_original


@settings(max_examples=15, deadline=None)
@given(st.integers(1, 4), st.integers(1, 4), st.integers(1, 3), st.sampled_from([1, 2]))
def test_bandwidth_after_is_never_above_before(nx, ny, nz, order):
    mesh = sm.box(divisions=(nx, ny, nz), order=order)
    result = sm.renumber(mesh)
    assert result.bandwidth_after <= result.bandwidth_before


def rcm_mesh_bandwidth(mesh: Mesh) -> int:
    order = reverse_cuthill_mckee(node_adjacency(mesh), symmetric_mode=True)
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    cells = new_of_old[mesh.cells]
    return int((cells.max(axis=1) - cells.min(axis=1)).max())


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_never_wider_than_the_paper_method_or_rcm_on_compositions(seed):
    # perforated plates (flat and extruded), cavity solids and frames, linear and quadratic
    mesh = random_composition(seed)
    result = renumber(mesh)
    check_result(mesh, result)  # a permutation that keeps the geometry and the sets
    assert result.bandwidth_after <= renumber(mesh, method="paper").bandwidth_after
    assert result.bandwidth_after <= rcm_mesh_bandwidth(mesh)
    assert result.bandwidth_after <= result.bandwidth_before


# -- the level searches shared by the orders, and the bounds from the levels --------------
def walk_numbering(mesh: Mesh, start) -> list[int]:
    """The paper's numbering from `start` (a list of nodes, in order), walked node by node:
    each front's nodes in order, each node's cells in order, each cell's nodes in order."""
    cells_of = [[] for _ in range(mesh.n)]
    for c, cell in enumerate(mesh.cells.tolist()):
        for v in dict.fromkeys(cell):
            cells_of[v].append(c)
    number = {v: i for i, v in enumerate(start)}
    order, front = list(start), list(start)
    while front:
        new = []
        for u in front:
            for c in cells_of[u]:
                for v in mesh.cells[c].tolist():
                    if v not in number:
                        number[v] = len(order)
                        order.append(v)
                        new.append(v)
        front = new
    return order


def cuthill_mckee_numbering(graph: sp.csr_matrix, start) -> list[int]:
    """Cuthill-McKee from `start`: each new front by (smallest numbered neighbour, degree,
    node number)."""
    degree = np.diff(graph.indptr)
    number = {v: i for i, v in enumerate(start)}
    order, front = list(start), list(start)
    while front:
        found = {}
        for u in front:
            for v in graph.indices[graph.indptr[u]:graph.indptr[u + 1]].tolist():
                if v not in number:
                    found[v] = min(found.get(v, len(order)), number[u])
        front = sorted(found, key=lambda v: (found[v], degree[v], v))
        for v in front:
            number[v] = len(order)
            order.append(v)
    return order


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(1, 6))
def test_the_orders_number_each_level_as_walked_node_by_node(seed, size):
    # The paper's order comes from the cells of two levels and Cuthill-McKee's from each
    # node's neighbours in the level before; both equal the node-by-node definitions.
    mesh = random_composition(seed)
    rng = np.random.default_rng(seed)
    start = rng.choice(mesh.n, size=min(size, mesh.n), replace=False)
    front = Front("start", "edge", start, path=start)  # a path keeps its order
    paper = renumber(mesh, method="paper", fronts=[front])
    count = sp.csgraph.connected_components(node_adjacency(mesh))[0]
    if count == 1:
        assert paper.old_of_new.tolist() == walk_numbering(mesh, start.tolist())
        graph = node_adjacency(mesh)
        cm = renumber_pattern(graph, fronts=[front], options=RenumberOptions(
            order="cm", reverse=False, refine=0, finalists=1))
        assert cm.old_of_new.tolist() == cuthill_mckee_numbering(graph, start.tolist())


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_the_level_bounds_decide_only_how_soon_a_loser_stops(seed):
    # Without the widths of the levels found ahead (running bandwidths only, as the
    # search was before), every numbering is the same.
    from stitchmesh.renumbering import _levels

    mesh = random_composition(seed)
    three = RenumberOptions(finalists=3)
    with_bounds = [renumber(mesh), renumber(mesh, method="paper"), renumber(mesh, options=three)]
    lower, lookahead = _levels.Run.lower, _levels.LOOKAHEAD
    try:
        _levels.Run.lower = lambda run: run.bandwidth
        _levels.LOOKAHEAD = 0
        plain = [renumber(mesh), renumber(mesh, method="paper"), renumber(mesh, options=three)]
    finally:
        _levels.Run.lower, _levels.LOOKAHEAD = lower, lookahead
    for a, b in zip(with_bounds, plain, strict=True):
        assert np.array_equal(a.old_of_new, b.old_of_new)
        assert (a.bandwidth_after, a.profile_after) == (b.bandwidth_after, b.profile_after)
        finished = [(r["front"], r["order"]) for r in a.candidates if not r["abandoned"]]
        assert finished == [(r["front"], r["order"]) for r in b.candidates if not r["abandoned"]]
    # An abandoned candidate's bandwidth is a lower bound of what it would have reached.
    exhaustive = renumber(mesh, options=RenumberOptions(finalists=10_000))
    reached = {(r["front"], r["order"], r["component"]): r["bandwidth"]
               for r in exhaustive.candidates}
    for row in with_bounds[0].candidates:
        if row["abandoned"]:
            assert row["bandwidth"] <= reached[(row["front"], row["order"], row["component"])]


def test_the_numberings_match_their_fingerprints():
    # benchmarks/renumber_fingerprints.py --quick, run when the numberings last changed on
    # purpose: a refactoring of the search changes no numbering and no report row.
    import importlib.util

    path = Path(__file__).parents[1] / "benchmarks" / "renumber_fingerprints.py"
    spec = importlib.util.spec_from_file_location("renumber_fingerprints", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    stored = dict(line.split(": ", 1) for line in (
        Path(__file__).parent / "data" / "renumber_fingerprints.txt").read_text().splitlines())
    assert module.fingerprints(quick=True) == stored


def _screened(mesh, large=10):
    """number_components of `mesh` with every component above `large` nodes screened."""
    import dataclasses

    from stitchmesh.renumbering import candidate_fronts, search
    from stitchmesh.renumbering.options import resolve_options
    from stitchmesh.topology import node_graphs

    options = dataclasses.replace(resolve_options("frontal", False), large_component=large)
    graph, positions = node_graphs(mesh)
    return search.number_components(graph, candidate_fronts(mesh), options, mesh.cells,
                                    mesh.points, positions)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_a_large_component_is_screened_by_breadth_first_numberings(seed):
    # Components above SearchOptions.large_component: each front numbered once by the
    # compiled breadth-first search, scored from its predecessors; never wider than RCM.
    mesh = random_composition(seed)
    order, _, rows, _, band, prof = _screened(mesh)
    assert sorted(order.tolist()) == list(range(mesh.n))
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    assert (band, prof) == cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)
    components = {row["component"] for row in rows}
    assert sum(row["winner"] for row in rows) == len(components)
    _, labels = pattern_components(node_adjacency(mesh))
    for c in components:
        if np.count_nonzero(labels == c) <= 10:
            continue  # not above the size limit: searched as usual
        mine = [row for row in rows if row["component"] == c]
        # screened ("bfs"), mirror images of screened fronts, RCM, the level search from
        # the best screened face, and the paper's walk
        assert {row["order"] for row in mine} <= {"bfs", "image", "rcm", "nearest", "cm",
                                                  "found"}
        for row in mine:  # an image has its original's bandwidth and profile, never wins
            if row["order"] == "image":
                original = next(r for r in mine if r["front"] == row["image_of"])
                assert original["order"] == "bfs" and not row["winner"]
                assert row["bandwidth"] == original["bandwidth"]
                if not original["reversed"]:  # (the winner's profile is after reversal)
                    assert row["profile"] == original["profile"]
        # the level search from one face at most (the paper's walk, "found", also runs
        # from each front whose widest level is narrower than the best)
        assert len({row["front"] for row in mine if row["order"] in ("cm", "nearest")}) <= 1
        rcm = [row for row in mine if row["order"] == "rcm"]
        winner = next(row for row in mine if row["winner"])
        assert rcm and winner["bandwidth"] <= rcm[0]["bandwidth"]
        for row in mine:  # an abandoned front's first level is no narrower than the best
            if row["abandoned"]:
                assert row["profile"] is None and row["bandwidth"] >= winner["bandwidth"]


def test_named_sets_are_mapped_and_sorted_each_whatever_their_sizes():
    from stitchmesh.renumbering.entry import _mapped_sets

    rng = np.random.default_rng(5)
    new_of_old = rng.permutation(50)
    sets = {"empty": np.array([], dtype=np.intp), "all": np.arange(50), "one": np.array([7]),
            **{f"s{i}": np.sort(rng.choice(50, i, replace=False)) for i in range(1, 40, 3)}}
    mapped = _mapped_sets(sets, new_of_old)
    assert list(mapped) == list(sets)
    for name, members in sets.items():
        np.testing.assert_array_equal(mapped[name], np.sort(new_of_old[members]))
        assert mapped[name].dtype == np.intp and not mapped[name].flags.writeable
    assert _mapped_sets({}, new_of_old) == {}
    assert _mapped_sets({"none": np.array([], dtype=np.intp)}, new_of_old)["none"].size == 0


def test_an_image_of_a_screened_front_costs_no_bound_and_no_numbering(monkeypatch):
    # A front whose mirror image was numbered, or dropped on its first front's width, is
    # not counted again: the image's row repeats its original's (a dropped one's bound).
    from stitchmesh.renumbering import search

    counted = []
    bound = search._next_front_size
    monkeypatch.setattr(search, "_next_front_size",
                        lambda comp, start, limit: counted.append(len(start))
                        or bound(comp, start, limit))
    mesh = box((2, 2, 1), (6, 6, 2))  # a square slab: its top is the image of its bottom
    *_, rows, _, _, _ = _screened(mesh)
    images = [row for row in rows if row["order"] == "image"]
    screened = [row for row in rows if row["order"] == "bfs"]
    assert images and len(counted) == len(screened)
    by_name = {row["front"]: row for row in screened}
    for row in images:
        original = by_name[row["image_of"]]
        assert (row["bandwidth"], row["abandoned"]) == (original["bandwidth"],
                                                        original["abandoned"])
    assert any(row["abandoned"] for row in images)  # the images of a dropped front


def test_a_screened_front_is_scored_as_the_mesh_measures_it():
    from stitchmesh.renumbering import _levels, search

    mesh = sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3))
    _, _, rows, *_ = _screened(mesh)
    fronts = {front.name: front for front in sm.renumbering.candidate_fronts(mesh)}
    graph = node_adjacency(mesh)
    graph.sort_indices()
    component = _levels.Component(np.arange(mesh.n), graph)
    numbering = search.BreadthFirst(component, mesh.n)
    for row in rows:
        if row["order"] != "bfs" or row["abandoned"] or row["front"] not in fronts:
            continue  # (the peripheral starts are single nodes)
        front = fronts[row["front"]]
        start = front.path if front.path is not None else front.nodes
        _, first = np.unique(start, return_index=True)
        start = start[np.sort(first)]  # a closed edge's first node once
        order, band, prof = numbering.number(component, start)
        new_of_old = np.empty(mesh.n, dtype=np.intp)
        new_of_old[order] = np.arange(mesh.n)
        assert order[: len(start)].tolist() == start.tolist()  # the front first, in order
        assert (band, prof) == cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)


def test_a_front_is_ordered_only_when_a_run_numbers_it(monkeypatch):
    from stitchmesh.renumbering import search

    mesh = box(size=(2, 1, 1), divisions=(8, 4, 4))
    half = np.arange(0, mesh.n, 2)
    mesh = mesh.with_sets({"half": half})  # its next front is all the other nodes: never run
    ordered = []
    original = search._ordered_start

    def counting(graph, start, *args):
        ordered.append(len(start))
        return original(graph, start, *args)

    monkeypatch.setattr(search, "_ordered_start", counting)
    result = renumber(mesh)
    row = next(r for r in result.candidates if r["front"] == "set 'half'")
    assert row["abandoned"] and len(half) not in ordered
    assert ordered  # the fronts that ran were ordered


def test_a_screened_face_is_also_run_by_the_level_search():
    # On a large component the best screened front, when it is a face, is run in every
    # order too: two boxes get the plane-by-plane numbering as below the size limit.
    from stitchmesh.stitch import stitch

    a = box((6, 6, 6), (6, 6, 6), origin=(0, 0, 0), name="a")
    mesh = stitch(a, box((6, 6, 6), (6, 6, 6), origin=(6, 0, 0), name="b"))
    _, _, rows, critical, band, _ = _screened(mesh)
    assert band == renumber(mesh).bandwidth_after == 7 * 7 + 7 + 1
    winner = next(row for row in rows if row["winner"])
    assert winner["order"] in ("nearest", "cm", "found") and critical.kind == "surface"
    assert sum(row["winner"] for row in rows) == 1


def _strip(cells_across: int, cells_along: int):
    return quadrilateral([[0, 0], [cells_along, 0], [cells_along, cells_across],
                          [0, cells_across]], (cells_along, cells_across))


def test_a_screened_numbering_as_narrow_as_half_the_largest_degree_is_kept():
    # No numbering is narrower than half the largest degree: a screened numbering that
    # narrow gets no level search (a strip one cell wide: degree 5, bandwidth 3).
    mesh = _strip(1, 400)
    _, _, rows, _, band, _ = _screened(mesh)
    assert band == 3 == (int(np.diff(node_adjacency(mesh).indptr).max()) + 1) // 2
    assert not [row for row in rows if row["order"] in ORDERS]


def test_a_screened_small_face_gets_midpoint_sweeps_instead_of_the_level_search(monkeypatch):
    # From a face of s nodes the level search takes about n / s numpy steps per order: a
    # linear pattern of 1,500 squares numbered from its end (3 nodes, 3,000 levels) would
    # take 9,000 of them. The screened numbering and RCM's are swept instead, to the
    # bandwidth the level search gave (4, from 5 screened and 6 by RCM).
    import warnings

    from stitchmesh.model import build_model, parse_model
    from stitchmesh.renumbering import _levels, options

    text = ('[[subarea]]\nshape = "quadrilateral"\n'
            'vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n'
            'divisions = [2, 2]\npattern = { kind = "linear", count = 1500, step = [1.0, 0.0] }\n')
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = build_model(parse_model(text, source="strip.toml"), renumber=False).mesh
    assert mesh.n > options.LEVEL_STEPS * 3
    steps = []
    original = _levels.Run.advance
    monkeypatch.setattr(_levels.Run, "advance",
                        lambda run, *args: steps.append(1) or original(run, *args))
    order, _, rows, _, band, prof = _screened(mesh)
    assert not steps and not [row for row in rows if row["order"] in ORDERS]
    winner = next(row for row in rows if row["winner"])
    assert (winner["refined_bandwidth"], winner["refined_profile"]) == (band, prof) == (4, 33002)
    assert band < min(row["bandwidth"] for row in rows if not row["abandoned"])
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    assert (band, prof) == cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)


@pytest.mark.parametrize("mesh", [
    sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3)),
    box((2, 1, 1), (4, 2, 2), order=2).with_sets({"every other": np.arange(0, 40, 2)}),
])
def test_the_renumbered_sets_are_stored_as_the_checked_constructor_stores_them(mesh):
    # renumber() maps all the node, cell and facet sets in one sort each and hands them to
    # Mesh.from_trusted as they are: sorted, unique, read-only intp, as Mesh(...) makes them.
    renumbered = renumber(mesh).mesh
    checked = Mesh(renumbered.points, renumbered.cells, renumbered.cell_type,
                   {k: np.array(v) for k, v in renumbered.node_sets.items()},
                   {k: np.array(v) for k, v in renumbered.cell_sets.items()}, renumbered.name,
                   facet_sets={k: np.array(v) for k, v in renumbered.facet_sets.items()})
    for kind in ("node_sets", "cell_sets", "facet_sets"):
        ours, theirs = getattr(renumbered, kind), getattr(checked, kind)
        assert ours.keys() == theirs.keys() == getattr(mesh, kind).keys()
        for name in ours:
            assert np.array_equal(ours[name], theirs[name]), (kind, name)
            assert ours[name].dtype == np.intp and not ours[name].flags.writeable


def _next_front_size_by_steps(comp, start, limit):
    """The screening's next-front bound as first defined: counted after every `limit`
    nodes of the front."""
    from stitchmesh.renumbering._levels import row_gather

    inside = np.zeros(comp.n, dtype=bool)
    inside[start] = True
    reached = np.zeros(comp.n, dtype=bool)
    step = len(start) if limit >= len(start) else max(int(limit), 1)
    count = 0
    for low in range(0, len(start), step):
        reached[row_gather(comp.graph, start[low:low + step])[1]] = True
        count = int(np.count_nonzero(reached & ~inside))
        if count >= limit:
            break
    return count


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(1, 40), st.integers(1, 7), st.data())
def test_the_next_front_bound_is_counted_as_step_by_step(seed, limit, block, data):
    # Blocks of FRONT_BLOCK nodes counted by what they add give the count of the
    # step-by-step definition, for any front (any order), limit and block size.
    from stitchmesh.renumbering import _levels, search

    mesh = random_composition(seed)
    graph = node_adjacency(mesh)
    graph.sort_indices()
    component = _levels.Component(np.arange(mesh.n), graph)
    size = data.draw(st.integers(1, mesh.n))
    start = np.random.default_rng(seed).permutation(mesh.n)[:size]
    limit = data.draw(st.sampled_from([limit, np.inf]))
    expected = _next_front_size_by_steps(component, start, limit)
    original = search.FRONT_BLOCK
    try:
        search.FRONT_BLOCK = block
        assert search._next_front_size(component, start, limit) == expected
    finally:
        search.FRONT_BLOCK = original


def test_a_long_line_is_screened_in_few_steps(monkeypatch):
    # A 1M-element line took 250 s: its whole-line front never reaches the bound of
    # bandwidth 1, and the bound was counted node by node over the whole component.
    from stitchmesh.renumbering import search

    calls = []
    gather = search.row_gather
    monkeypatch.setattr(search, "row_gather", lambda *a: calls.append(1) or gather(*a))
    mesh = sm.line((0.0,), (1.0,), 100_000)
    renumbered = sm.renumber(mesh).mesh
    assert len(calls) < 2_000  # about n / FRONT_BLOCK per front, not n
    assert cells_bandwidth_profile(renumbered.cells, renumbered.n)[0] == 1


@pytest.mark.parametrize("power", [-400, -60, 0, 60, 400])
def test_a_body_scaled_by_a_power_of_two_is_numbered_alike(power):
    # The "nearest" order compares float32 squared distances: a body 2**400 across
    # overflowed them (inf, then RuntimeWarning and ties), one 2**-400 across vanished.
    import warnings

    mesh = sm.rectangle_with_hole((2.0, 1.0), 0.3, (8, 4, 3))
    scaled = Mesh(np.ldexp(mesh.points, power), mesh.cells, cell_type=mesh.cell_type)
    plain = Mesh(mesh.points, mesh.cells, cell_type=mesh.cell_type)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.array_equal(sm.renumber(scaled).mesh.cells, sm.renumber(plain).mesh.cells)


def _thin_pattern(kind: str, n: int) -> sp.csr_matrix:
    """A path, a ladder (two paths joined by rungs) or a cycle of `n` nodes, scrambled."""
    half = n // 2
    ends = {"path": (np.arange(n - 1), np.arange(1, n)),
            "cycle": (np.arange(n), (np.arange(n) + 1) % n),
            "ladder": (np.concatenate([np.arange(half - 1), np.arange(half, n - 1),
                                       np.arange(half)]),
                       np.concatenate([np.arange(1, half), np.arange(half + 1, n),
                                       np.arange(half, n)]))}[kind]
    graph = symmetric_pattern(sp.coo_matrix((np.ones(len(ends[0])), ends), shape=(n, n)))
    scramble = np.random.default_rng(n).permutation(n)
    return graph[scramble][:, scramble].tocsr()


@pytest.mark.parametrize("kind", ["path", "ladder", "cycle"])
@pytest.mark.parametrize("method", ["frontal", "paper"])
def test_a_long_thin_pattern_is_screened_not_searched_level_by_level(kind, method,
                                                                     monkeypatch):
    # A 20,000-node path took 110 s: 64 start nodes, each run numbering 10,000-20,000
    # levels of one or two nodes a numpy step at a time.
    from stitchmesh.renumbering import _levels

    steps = []
    advance = _levels.Run.advance
    monkeypatch.setattr(_levels.Run, "advance", lambda *a: steps.append(1) or advance(*a))
    graph = _thin_pattern(kind, 20_000)
    result = renumber_pattern(graph, method=method)
    assert len(steps) == 0
    assert {row["order"] for row in result.candidates} == {"bfs"}
    rcm = reverse_cuthill_mckee(graph, symmetric_mode=True)
    assert result.bandwidth_after == {"path": 1, "ladder": 2, "cycle": 2}[kind]
    assert result.bandwidth_after <= bandwidth(graph[rcm][:, rcm])
    assert sorted(result.old_of_new.tolist()) == list(range(graph.shape[0]))


def test_a_pattern_within_the_level_step_bound_is_searched_level_by_level():
    from stitchmesh.renumbering.options import PATTERN_LEVEL_STEPS, PATTERN_MAX_FRONTS

    # The path's ends are its peripheral starts; with 64 start nodes a path of n nodes
    # takes about 64 n steps from its middle nodes.
    n = PATTERN_LEVEL_STEPS // (2 * PATTERN_MAX_FRONTS)
    result = renumber_pattern(_thin_pattern("path", n))
    assert {row["order"] for row in result.candidates} == {"cm"}
    assert result.bandwidth_after == 1


def test_rooted_levels_stop_at_the_most_asked_for():
    from stitchmesh.renumbering.fronts import rooted_levels

    graph = symmetric_pattern(sp.diags([np.ones(9)], [1], shape=(10, 10)))
    order, pointers = rooted_levels(graph, 0)
    assert order.tolist() == list(range(10)) and pointers.tolist() == list(range(11))
    assert rooted_levels(graph, 0, 4)[1].tolist() == [0, 1, 2, 3, 4]
    assert rooted_levels(graph, 5, 2)[1].tolist() == [0, 1, 3]
