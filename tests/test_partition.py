"""Tests of stitchmesh.partition: METIS parts, the substructuring numbering, partitioned files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import connected_components

import stitchmesh as sm
from stitchmesh.errors import OutputPathError, ParameterError, ParameterTypeError, ResourceError
from stitchmesh.metrics import cells_bandwidth_profile
from stitchmesh.partition import (
    IMBALANCE_TOLERANCE,
    PARTITION_ARRAY,
    check_seeds,
    dual_graph,
    edge_cut,
    imbalance,
    largest_balanced,
    metis_parts,
    partition,
    write_partitioned,
)

pytest.importorskip("pymetis")
EXAMPLES = Path(__file__).parents[1] / "examples"


def model(name: str):
    from stitchmesh.model import build_model, load_model

    return build_model(load_model(EXAMPLES / name), renumber=False).mesh


@pytest.fixture(scope="module")
def example2():
    return model("paper_example2.toml")


@pytest.fixture(scope="module")
def plate():
    return model("plate_with_holes.toml")


def check_invariants(mesh, result, k):
    """Everything a partition promises, recomputed from the input mesh."""
    new = result.mesh
    # a permutation of nodes and cells that keeps the geometry and the cells
    assert np.array_equal(np.sort(result.old_of_new), np.arange(mesh.n))
    assert np.array_equal(result.new_of_old[result.old_of_new], np.arange(mesh.n))
    assert np.array_equal(np.sort(result.cell_old_of_new), np.arange(mesh.m))
    assert np.array_equal(new.points, mesh.points[result.old_of_new])
    assert np.array_equal(new.cells, result.new_of_old[mesh.cells[result.cell_old_of_new]])
    for name, nodes in mesh.node_sets.items():
        assert np.array_equal(np.sort(result.new_of_old[nodes]), new.node_sets[name])
    # every cell in exactly one part, parts grouped in order
    assert result.parts.shape == (mesh.m,)
    assert result.parts.min() >= 0 and result.parts.max() < k
    assert np.all(np.diff(result.parts) >= 0)
    assert sum(row["cells"] for row in result.parts_table) == mesh.m
    # which parts hold each node, from scratch
    holders = [set() for _ in range(new.n)]
    for cell, part in zip(new.cells, result.parts, strict=True):
        for node in cell:
            holders[node].add(int(part))
    assert np.array_equal(result.shared, [len(h) for h in holders])
    assert np.array_equal(result.owner, [min(h) for h in holders])
    # interior nodes of part p are one contiguous range, in part order; interface last
    offsets = result.interior_offsets
    assert offsets[0] == 0 and np.all(np.diff(offsets) >= 0)
    for p in range(k):
        inside = np.arange(offsets[p], offsets[p + 1])
        assert all(holders[i] == {p} for i in inside)
    assert np.all(result.shared[offsets[k]:] > 1) and np.all(result.shared[:offsets[k]] == 1)
    # part p's local numbering: its nodes in increasing number, interior first
    for p, row in enumerate(result.parts_table):
        local = result.local_nodes(p)
        assert np.array_equal(local, np.unique(new.cells[result.parts == p]))
        interface = result.shared[local] > 1
        assert not interface[:row["interior"]].any() and interface[row["interior"]:].all()
        assert row["nodes"] == len(local) and row["interface"] == interface.sum()


@pytest.mark.parametrize("k", [1, 2, 4, 8])
def test_example2_partition_keeps_every_promise(example2, k):
    result = partition(example2, k)
    check_invariants(example2, result, k)
    assert result.k == k
    assert result.imbalance <= IMBALANCE_TOLERANCE
    assert result.edge_cut == edge_cut(dual_graph(example2), result.parts[result.cell_new_of_old])
    if k == 1:
        assert result.edge_cut == 0 and not result.interface.any()


def test_parts_are_connected_and_the_count_is_recomputed(example2):
    result = partition(example2, 8)
    graph = dual_graph(result.mesh)
    for p, row in enumerate(result.parts_table):
        members = np.flatnonzero(result.parts == p)
        pieces = connected_components(graph[members][:, members], directed=False)[0]
        assert row["components"] == pieces == 1  # METIS k-way with contiguous parts


def test_disconnected_mesh_is_partitioned_and_its_pieces_reported():
    left = sm.box(size=(1, 1, 1), divisions=(3, 3, 3))
    right = sm.box(origin=(5, 0, 0), size=(1, 1, 1), divisions=(3, 3, 3))
    mesh = sm.Mesh(np.vstack([left.points, right.points]),
                   np.vstack([left.cells, right.cells + left.n]), "hexahedron")
    result = partition(mesh, 3)
    check_invariants(mesh, result, 3)
    assert result.method.startswith("metis k-way,") or "recursive" in result.method
    assert sum(row["components"] for row in result.parts_table) >= 3


def test_per_part_bandwidths_are_those_of_the_local_numbering(plate):
    result = partition(plate, 4)
    for p, row in enumerate(result.parts_table):
        cells = result.mesh.cells[result.parts == p]
        local = np.searchsorted(result.local_nodes(p), cells)
        assert row["bandwidth"] == cells_bandwidth_profile(local, row["nodes"])[0]
        inner = [c[c < row["interior"]] for c in local]
        assert row["interior_bandwidth"] == max(int(c.max() - c.min()) for c in inner if len(c))
        assert row["interior_bandwidth"] <= row["bandwidth"]


def test_dual_graph_of_boxes_quads_and_bars():
    cube = dual_graph(sm.box(size=(1, 1, 1), divisions=(2, 2, 2)))
    assert cube.shape == (8, 8) and np.all(np.diff(cube.indptr) == 3)
    assert (cube != cube.T).nnz == 0 and cube.diagonal().sum() == 0
    grid = dual_graph(sm.quadrilateral([(0, 0), (3, 0), (3, 1), (0, 1)], (3, 1)))
    assert grid.toarray().tolist() == [[0, 1, 0], [1, 0, 1], [0, 1, 0]]
    quadratic = dual_graph(sm.box(size=(1, 1, 1), divisions=(2, 2, 2), order=2))
    assert (quadratic != cube).nnz == 0  # mid nodes do not add edge neighbours
    frame = sm.Mesh(np.array([[0.0, 0], [1, 0], [2, 0], [1, 1]]),
                    np.array([[0, 1], [1, 2], [1, 3]]), "line")
    assert dual_graph(frame).toarray().sum() == 6  # three bars at one joint


def test_edge_cut_and_imbalance():
    graph = sp.csr_matrix(np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]]))
    assert edge_cut(graph, [0, 0, 1]) == 1 and edge_cut(graph, [0, 1, 0]) == 2
    assert imbalance([0, 0, 1, 1], 2) == 0 and imbalance([0, 0, 0, 1], 2) == pytest.approx(0.5)


def test_bad_k_is_refused(plate):
    for k in (0, -1, plate.m + 1):
        with pytest.raises(ParameterError, match="number of parts") as caught:
            partition(plate, k)
        assert caught.value.field == "k" and caught.value.value == k
    with pytest.raises(ParameterTypeError):
        partition(plate, 2.5)
    with pytest.raises(ParameterTypeError):
        partition(plate, True)
    with pytest.raises(ParameterError, match="tolerance"):
        partition(plate, 2, tolerance=-0.1)


def test_seeds_are_bounded_before_any_run(plate):
    import itertools

    with pytest.raises(ResourceError, match="at most 100") as caught:
        partition(plate, 2, seeds=range(1, 100_000_001))
    assert (caught.value.estimate, caught.value.limit) == (100_000_000, 100)
    with pytest.raises(ResourceError, match="more than 100"):
        metis_parts(dual_graph(plate), 2, seeds=itertools.count(1))
    for bad in ((), (1.5,), "12", (True,), 3):
        with pytest.raises(ParameterError):
            check_seeds(bad)
    assert check_seeds(range(1, 101)) == tuple(range(1, 101))


def test_k_equal_to_the_number_of_cells():
    mesh = sm.quadrilateral([(0, 0), (2, 0), (2, 2), (0, 2)], (2, 2))
    result = partition(mesh, 4)
    check_invariants(mesh, result, 4)
    assert sorted(row["cells"] for row in result.parts_table) == [1, 1, 1, 1]


@settings(max_examples=25, deadline=None)
@given(nx=st.integers(1, 7), ny=st.integers(1, 7), nz=st.integers(1, 3),
       k=st.integers(1, 9), solid=st.booleans())
def test_partition_invariants_hold_on_any_grid(nx, ny, nz, k, solid):
    if solid:
        mesh = sm.box(size=(nx, ny, nz), divisions=(nx, ny, nz))
    else:
        mesh = sm.quadrilateral([(0, 0), (nx, 0), (nx + 1, ny), (0, ny)], (nx, ny))
    k = min(k, mesh.m)
    result = partition(mesh, k)
    check_invariants(mesh, result, k)
    counts = np.bincount(result.parts, minlength=k)
    assert counts.sum() == mesh.m and counts.min() > 0  # METIS alone leaves some empty
    assert counts.max() <= largest_balanced(mesh.m, k)


def test_largest_balanced_part():
    assert largest_balanced(880, 4) == 226  # 1.03 * 220 = 226.6
    assert largest_balanced(4, 3) == 2  # ceil(4 / 3): 3 % of 1.33 cells is no cell
    assert largest_balanced(100, 100) == 1


def test_a_partition_with_empty_or_large_parts_is_rebalanced():
    from stitchmesh.partition import _rebalanced

    path = sp.diags([np.ones(8), np.ones(8)], [-1, 1], shape=(9, 9), format="csr")
    for start in ([0] * 9, [0, 0, 0, 0, 0, 0, 0, 1, 1], [2] * 8 + [0]):
        parts = _rebalanced(path, np.array(start), 3, 3)
        assert np.bincount(parts, minlength=3).tolist() == [3, 3, 3]
    # the k-way run that METIS leaves a part empty is not kept (m = 4, k = 3)
    mesh = sm.box(size=(1, 2, 2), divisions=(1, 2, 2))
    assert sorted(row["cells"] for row in partition(mesh, 3).parts_table) == [1, 1, 2]


# -- files ---------------------------------------------------------------------------------
def gmsh_partitions(path):
    """(number of partitions, {element tag: partition}, physical names) as Gmsh reads them."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        count = gmsh.model.getNumberOfPartitions()
        top = max(d for d, _ in gmsh.model.getEntities())
        where = {}
        for dim, tag in gmsh.model.getEntities(top):
            owners = list(gmsh.model.getPartitions(dim, tag))
            for tags in gmsh.model.mesh.getElements(dim, tag)[1]:
                for element in tags:
                    assert int(element) not in where
                    where[int(element)] = owners
        names = {gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
        nodes = len(gmsh.model.mesh.getNodes()[0])
        return count, where, names, nodes
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("binary", [True, False])
def test_gmsh_reads_the_partitions_back(tmp_path, example2, binary):
    result = partition(example2, 4)
    path = tmp_path / "parts.msh"
    write_partitioned(result, path, binary=binary)
    count, where, names, nodes = gmsh_partitions(path)
    assert count == 4 and nodes == example2.n
    assert len(where) == example2.m
    for cell, part in enumerate(result.parts):
        assert where[cell + 1] == [part + 1]
    assert set(example2.cell_sets) | set(example2.node_sets) <= names


def test_gmsh_reads_partitions_of_quadratic_cells(tmp_path):
    mesh = sm.box_with_spherical_notch(size=(1, 1, 1), notch_radius=0.5, divisions=(3, 2),
                                       order=2, serendipity=True)
    result = partition(mesh, 3)
    path = tmp_path / "hex20.msh"
    write_partitioned(result, path)
    count, where, _, nodes = gmsh_partitions(path)
    assert count == 3 and nodes == mesh.n
    assert [where[c + 1] for c in range(mesh.m)] == [[p + 1] for p in result.parts]


@pytest.mark.parametrize("suffix", [".vtu", ".xdmf"])
def test_meshio_reads_the_partition_array(tmp_path, example2, suffix):
    import meshio

    result = partition(example2, 4)
    path = tmp_path / f"parts{suffix}"
    write_partitioned(result, path)
    data = meshio.read(path)
    cells = np.concatenate([np.asarray(a).ravel() for a in data.cell_data[PARTITION_ARRAY]])
    assert np.array_equal(cells, result.parts + 1)
    assert "subarea" in data.cell_data
    assert np.array_equal(np.asarray(data.point_data["partition_owner"]).ravel(),
                          result.owner + 1)
    assert np.array_equal(np.asarray(data.point_data["partition_shared"]).ravel(),
                          result.shared)
    back = sm.read(path)  # the mesh in the substructuring numbering, with its sets
    assert np.array_equal(back.cells, result.mesh.cells)
    assert set(back.cell_sets) == set(example2.cell_sets)


def test_write_partitioned_refuses_other_formats(tmp_path, plate):
    result = partition(plate, 2)
    with pytest.raises(OutputPathError, match="'.inp'"):
        write_partitioned(result, tmp_path / "parts.inp")
    with pytest.raises(OutputPathError, match="does not exist"):
        write_partitioned(result, tmp_path / "missing" / "parts.msh")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("binary", [True, False])
def test_partitioned_msh_reads_back_as_the_mesh_with_its_parts(tmp_path, example2, binary):
    from stitchmesh.partition import is_partitioned, read_partitioned

    result = partition(example2, 3)
    path = tmp_path / "parts.msh"
    write_partitioned(result, path, binary=binary)
    assert is_partitioned(path)
    mesh, parts = read_partitioned(path)
    assert np.array_equal(parts, result.parts)
    back = sm.read(path)
    for got in (mesh, back):
        assert np.array_equal(got.cells, result.mesh.cells)
        assert np.array_equal(got.points, result.mesh.points)
        assert got.name == example2.name and set(got.cell_sets) == set(example2.cell_sets)
        for name, nodes in result.mesh.node_sets.items():
            assert np.array_equal(got.node_sets[name], nodes)
    plain = tmp_path / "plain.msh"
    sm.write(example2, plain)
    assert not is_partitioned(plain) and read_partitioned(plain)[1] is None


def test_gmsh_own_partitioned_file_is_read(tmp_path, example2):
    gmsh = pytest.importorskip("gmsh")
    from stitchmesh.partition import read_partitioned

    plain, theirs = tmp_path / "plain.msh", tmp_path / "gmsh.msh"
    sm.write(example2, plain)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(plain))
        gmsh.model.mesh.partition(4)  # with Gmsh's partition boundaries (topology)
        gmsh.write(str(theirs))
    finally:
        gmsh.finalize()
    mesh, parts = read_partitioned(theirs)
    assert mesh.m == example2.m and mesh.n == example2.n
    assert sorted(np.unique(parts)) == [0, 1, 2, 3]
    assert set(mesh.cell_sets) == set(example2.cell_sets)


def test_benchmark_runs_on_the_small_meshes():
    import json
    import subprocess
    import sys

    pytest.importorskip("gmsh")
    script = Path(__file__).parents[1] / "benchmarks" / "partition.py"
    done = subprocess.run([sys.executable, str(script), "--quick", "--ks", "2", "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    assert len(rows) == 5 and all(r["k"] == 2 for r in rows)
    assert {r["cell_type"] for r in rows} == {"hexahedron", "quad", "hexahedron20", "quad9"}
    for row in rows:
        assert row["imbalance"] <= 0.03 and row["edge_cut"] <= row["gmsh_edge_cut"]
        assert row["time_ratio"] > 0 and row["max_interior_bandwidth"] > 0


def test_vtk_reads_the_partition_array(tmp_path, plate):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    result = partition(plate, 3)
    path = tmp_path / "parts.vtu"
    write_partitioned(result, path)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfCells() == plate.m
    cells = vtk_to_numpy(grid.GetCellData().GetArray(PARTITION_ARRAY))
    assert np.array_equal(cells, result.parts + 1)
    owners = vtk_to_numpy(grid.GetPointData().GetArray("partition_owner"))
    assert np.array_equal(owners, result.owner + 1)


@pytest.mark.parametrize("binary", [True, False])
def test_gmsh_reads_the_ghost_cells(tmp_path, plate, binary):
    gmsh = pytest.importorskip("gmsh")
    from stitchmesh.partition import ghost_cells, read_partitioned

    result = partition(plate, 3)
    path = tmp_path / "ghosts.msh"
    write_partitioned(result, path, binary=binary, ghosts=True)
    expected = ghost_cells(result)
    # from scratch: the cells of other parts that share a node with part p
    for p in range(3):
        nodes = np.unique(result.mesh.cells[result.parts == p])
        touching = np.isin(result.mesh.cells, nodes).any(axis=1) & (result.parts != p)
        assert np.array_equal(np.flatnonzero(expected[:, p].toarray().ravel()),
                              np.flatnonzero(touching))
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        assert gmsh.model.getNumberOfPartitions() == 3
        found = set()  # (cell, the partition it is a ghost of, its own partition)
        for dim, tag in gmsh.model.getEntities(2):
            if gmsh.model.getType(dim, tag) != "Ghost surface":
                continue
            host = int(gmsh.model.getPartitions(dim, tag)[0])
            elements, owners = gmsh.model.mesh.getGhostElements(dim, tag)
            found |= {(int(e) - 1, host, int(o)) for e, o in zip(elements, owners, strict=True)}
    finally:
        gmsh.finalize()
    rows, cols = expected.nonzero()
    wanted = {(int(c), int(p) + 1, int(result.parts[c]) + 1)
              for c, p in zip(rows, cols, strict=True)}
    assert found == wanted and found
    mesh, parts = read_partitioned(path)  # meshio skips the ghost section
    assert np.array_equal(parts, result.parts) and mesh.m == plate.m
