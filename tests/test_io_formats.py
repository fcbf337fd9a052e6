"""The format modules behind stitchmesh.io: the registry, and writers whose cost follows
the content (a named set costs what it holds, never cells x sets)."""

import re
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh as sm
from stitchmesh import formats
from stitchmesh.errors import FormatWarning
from stitchmesh.formats.gmsh import runs
from stitchmesh.mesh import Mesh


def test_every_format_has_one_registry_entry_and_the_old_names_still_import():
    import stitchmesh.abaqus
    import stitchmesh.io as smio
    from stitchmesh.errors import FormatWarning

    assert set(formats.REGISTRY) == set(smio.FORMATS) == {"vtu", "gmsh", "gmsh22", "abaqus",
                                                          "xdmf"}
    assert smio.EXTENSIONS == {".vtu": "vtu", ".msh": "gmsh", ".inp": "abaqus",
                               ".xdmf": "xdmf", ".xmf": "xdmf"}
    assert smio.FormatWarning is FormatWarning and smio.read is formats.read
    assert stitchmesh.abaqus.write_inp is formats.abaqus.write_inp


def _dense_runs(m, sets):
    """Runs of equal membership from the m x sets matrix (the definition)."""
    member = np.zeros((m, len(sets)), dtype=bool)
    for column, members in enumerate(sets):
        member[members, column] = True
    starts = np.concatenate([[0], np.flatnonzero((member[1:] != member[:-1]).any(axis=1)) + 1])
    stops = np.append(starts[1:], m)
    return [(int(a), int(b), [k + 1 for k in np.flatnonzero(member[a])])
            for a, b in zip(starts, stops, strict=True)]


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 40).flatmap(lambda m: st.tuples(
    st.just(m), st.lists(st.sets(st.integers(0, m - 1)), max_size=6))))
def test_entity_runs_from_the_sets_members_are_the_runs_of_equal_membership(case):
    m, members = case
    mesh = sm.line([0.0], [1.0], m)
    sets = {f"s{k}": np.array(sorted(s), dtype=np.intp) for k, s in enumerate(members)}
    mesh = Mesh(mesh.points, mesh.cells, "line", {}, sets)
    edges, pointer, values = runs(mesh, np.arange(1, len(sets) + 1))
    found = [(int(edges[k]), int(edges[k + 1]), values[pointer[k]:pointer[k + 1]].tolist())
             for k in range(len(edges) - 1)]
    assert found == _dense_runs(m, list(sets.values()))


def _many_sets(parts: int = 400):
    """A strip of `parts` boxes in a row, each its own cell set (as patterns give)."""
    cells_per_part = 8
    mesh = sm.box((parts, 1.0, 1.0), (2 * parts, 2, 2))
    ranges = {f"part_{k}": np.arange(k * cells_per_part, (k + 1) * cells_per_part)
              for k in range(parts)}
    nodes = {f"nodes_{k}": np.arange(k * 9, k * 9 + 9) for k in range(parts)}
    return mesh.with_sets(node_sets=nodes, cell_sets=ranges)


@pytest.mark.parametrize("suffix", [".vtu", ".msh", ".inp"])
def test_a_write_allocates_what_the_sets_hold_not_cells_times_sets(tmp_path, suffix):
    """400 cell sets of 8 cells and 400 node sets of 9 nodes on 3,200 cells: a mask per set
    (or a cells x sets matrix) would take 1.3 MB per 400 sets of that size; the writers
    stay below what one array of the mesh's points and cells takes, whatever the sets."""
    mesh = _many_sets()
    sm.write(mesh, tmp_path / f"warm{suffix}")  # imports and caches outside the measure
    one_mesh = mesh.points.nbytes + mesh.cells.nbytes
    tracemalloc.start()
    try:
        sm.write(mesh, tmp_path / f"m{suffix}")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 2 * one_mesh + (2 << 20), peak
    back = sm.read(tmp_path / f"m{suffix}")
    assert {k: v.tolist() for k, v in back.cell_sets.items() if k.startswith("part_")} == {
        k: v.tolist() for k, v in mesh.cell_sets.items() if k.startswith("part_")}
    assert {k: v.tolist() for k, v in back.node_sets.items() if k.startswith("nodes_")} == {
        k: v.tolist() for k, v in mesh.node_sets.items() if k.startswith("nodes_")}


def _scattered(mesh: Mesh, count: int, seed: int) -> Mesh:
    """`mesh` with `count` cell sets and node sets of random, scattered members (a
    renumbered pattern's sets: one Gmsh entity per run of equal membership)."""
    rng = np.random.default_rng(seed)
    cells = {f"c{k}": rng.choice(mesh.m, rng.integers(0, mesh.m // 2 + 1), replace=False)
             for k in range(count)}
    nodes = {f"n{k}": rng.choice(mesh.n, rng.integers(1, 6), replace=False)
             for k in range(count)}
    facets = {f"f{k}": rows[rng.random(len(rows)) < 0.5]
              for k, rows in enumerate(mesh.facet_sets.values())}
    return mesh.with_sets(nodes, cells, facets)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2 ** 31), st.integers(0, 12), st.sampled_from([2, 3]),
       st.sampled_from([1, 2]))
def test_gmsh41_binary_and_ascii_hold_the_same_scattered_sets(seed, count, dim, order):
    """The writers lay out every entity, node block and element block with vectorized
    byte records; binary and ASCII files read back as the mesh, sets and numbering."""
    import tempfile
    from pathlib import Path

    corners = [[0, 0], [1, 0], [1, 1], [0, 1]]
    cells = {"order": order, "serendipity": order == 2}
    base = (sm.box(divisions=(3, 2, 2), **cells) if dim == 3 else
            sm.quadrilateral(corners, (4, 3), **cells))
    mesh = _scattered(base, count, seed)
    with tempfile.TemporaryDirectory() as folder:
        for binary in (True, False):
            path = Path(folder) / f"m{int(binary)}.msh"
            sm.write(mesh, path, binary=binary)
            back = sm.read(path)
            np.testing.assert_array_equal(back.cells, mesh.cells)
            np.testing.assert_array_equal(back.points, mesh.points)
            for mine, theirs in ((mesh.cell_sets, back.cell_sets),
                                 (mesh.node_sets, back.node_sets),
                                 (mesh.facet_sets, back.facet_sets)):
                assert {k: v.tolist() for k, v in mine.items() if len(v)} == {
                    k: v.tolist() for k, v in theirs.items() if k in mine and len(v)}


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2 ** 31), st.integers(0, 12), st.sampled_from([2, 3]),
       st.sampled_from([1, 2]))
def test_gmsh41_blocks_framed_a_chunk_at_a_time_give_the_file_of_one_block_at_a_time(
        seed, count, dim, order):
    """Node and element blocks framed in vectorised chunks of any size (a chunk of one
    block is that block written as it stands) give the same bytes."""
    import tempfile
    from pathlib import Path

    from stitchmesh.formats import gmsh41

    corners = [[0, 0], [1, 0], [1, 1], [0, 1]]
    cells = {"order": order, "serendipity": order == 2}
    base = (sm.box(divisions=(4, 3, 2), **cells) if dim == 3 else
            sm.quadrilateral(corners, (5, 4), **cells))
    mesh = _scattered(base, count, seed)
    files = []
    with tempfile.TemporaryDirectory() as folder:
        for chunk in (1, 40, 300, gmsh41.CHUNK_BYTES):
            path = Path(folder) / f"m{chunk}.msh"
            with pytest.MonkeyPatch.context() as patch:
                patch.setattr(gmsh41, "CHUNK_BYTES", chunk)
                sm.write(mesh, path)
            files.append(path.read_bytes())
    assert all(data == files[0] for data in files[1:])


def test_gmsh22_warning_lists_a_few_of_many_overlapping_sets(tmp_path):
    """Thousands of overlapping sets (a pattern's copies and quadrants) are named ten at
    a time, found from the runs (not runs x sets)."""
    mesh = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (30, 20))
    sets = {"all": np.arange(mesh.m), **{f"cell_{k}": [k] for k in range(mesh.m)}}
    mesh = mesh.with_sets(cell_sets=sets)
    with pytest.warns(FormatWarning) as caught:
        sm.write(mesh, tmp_path / "m.msh", file_format="gmsh22")
    later = len(mesh.cell_sets) - 1  # every set but the first of each cell
    assert re.search(rf"in the cell sets \[('[^']+', ){{9}}'[^']+'\] and {later - 10} more keep",
                     str(caught[0].message))


def test_vtu_blocks_compressed_on_threads_give_the_same_file(tmp_path, monkeypatch):
    """Set blocks spanning many 32 KiB blocks, compressed serially or on two threads:
    the same bytes, read back as the mesh (zlib's run-length strategy for set blocks)."""
    from stitchmesh.formats import vtu

    mesh = _scattered(sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (300, 250)), 40, 7)
    files = []
    for workers in (1, 2):
        monkeypatch.setattr(vtu, "WORKERS", workers)
        files.append(tmp_path / f"w{workers}.vtu")
        sm.write(mesh, files[-1])
    assert files[0].read_bytes() == files[1].read_bytes()
    back = sm.read(files[1])
    for mine, theirs in ((mesh.cell_sets, back.cell_sets), (mesh.node_sets, back.node_sets),
                         (mesh.facet_sets, back.facet_sets)):
        assert {k: v.tolist() for k, v in mine.items()} == {
            k: v.tolist() for k, v in theirs.items() if k in mine}


def _same_sets(a: Mesh, b: Mesh, exact: bool = True) -> None:
    assert (a.name, a.dim, a.cell_type) == (b.name, b.dim, b.cell_type)
    if exact:
        np.testing.assert_array_equal(a.points, b.points)
    else:  # ASCII VTU keeps 12 digits
        np.testing.assert_allclose(a.points, b.points, rtol=1e-10)
    np.testing.assert_array_equal(a.cells, b.cells)
    for mine, theirs in ((a.node_sets, b.node_sets), (a.cell_sets, b.cell_sets),
                         (a.facet_sets, b.facet_sets)):
        assert list(mine) == list(theirs)
        assert all(np.array_equal(mine[k], theirs[k]) for k in mine)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2 ** 31), st.integers(0, 8), st.sampled_from([1, 2, 3]),
       st.sampled_from([(True, "zlib"), (True, "lzma"), (True, None), (False, None)]))
def test_our_vtu_reader_reads_our_files_as_meshio_does(seed, count, dim, variant):
    """Sets from the blocks (never a dense array per set) are the sets meshio's dense
    arrays give, for every variant the writer writes and 1D, 2D and 3D meshes."""
    import tempfile
    from pathlib import Path

    from stitchmesh.formats import vtu

    base = {1: lambda: sm.line([0.0], [2.0], 9),
            2: lambda: sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (5, 4)),
            3: lambda: sm.box(divisions=(3, 2, 2))}[dim]()
    mesh = _scattered(base, count, seed)
    binary, compression = variant
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.vtu"
        sm.write(mesh, path, binary=binary, compression=compression)
        ours = sm.read(path)
        _same_sets(ours, vtu.read_meshio(path))
        _same_sets(ours, mesh, exact=binary)


def test_vtu_files_of_other_tools_are_read_through_meshio(tmp_path):
    """A file without our comment (VTK's own writer, meshio's) goes to meshio."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray

    mesh = sm.box(divisions=(3, 2, 2))
    grid = vtk.vtkUnstructuredGrid()
    points = vtk.vtkPoints()
    points.SetData(numpy_to_vtk(mesh.points.copy(), deep=True))
    grid.SetPoints(points)
    cells = vtk.vtkCellArray()
    offsets = np.arange(0, 8 * mesh.m + 1, 8, dtype=np.int64)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(mesh.cells.ravel().astype(np.int64), deep=True))
    grid.SetCells(vtk.VTK_HEXAHEDRON, cells)
    mask = np.zeros(mesh.m, dtype=np.uint8)
    mask[[1, 4]] = 1
    array = numpy_to_vtk(mask, deep=True)
    array.SetName("set:picked")
    grid.GetCellData().AddArray(array)
    writer = vtk.vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(tmp_path / "vtk.vtu"))
    writer.SetInputData(grid)
    assert writer.Write() == 1
    back = sm.read(tmp_path / "vtk.vtu")
    np.testing.assert_array_equal(back.cells, mesh.cells)
    assert back.cell_sets["picked"].tolist() == [1, 4] and back.name == "vtk"


def test_reading_our_vtu_allocates_what_the_sets_hold(tmp_path):
    """800 sets on 3,200 cells: meshio's reader makes a dense array per set; ours stays
    below a few arrays of the mesh's size."""
    from stitchmesh.formats import vtu

    mesh = _many_sets()
    sm.write(mesh, tmp_path / "m.vtu")
    sm.read(tmp_path / "m.vtu")  # imports and caches outside the measure

    def peak(make):
        tracemalloc.start()
        try:
            made = make()
            return made, tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    arrays = (mesh.points, mesh.cells, mesh.cell_type, dict(mesh.node_sets),
              dict(mesh.cell_sets), mesh.name, dict(mesh.facet_sets))
    _, validating = peak(lambda: Mesh(*arrays))  # what making the Mesh itself takes
    back, reading = peak(lambda: sm.read(tmp_path / "m.vtu"))
    _, dense = peak(lambda: vtu.read_meshio(tmp_path / "m.vtu"))
    bound = validating + 2 * (mesh.points.nbytes + mesh.cells.nbytes) + (2 << 20)
    assert reading < bound < dense, (reading, bound, dense)
    _same_sets(back, mesh)


def test_writing_vtu_msh_inp_imports_neither_meshio_nor_scipy(tmp_path):
    """Our own writers do the job: meshio (and scipy) are imported only where needed."""
    import subprocess
    import sys

    code = ("import sys, numpy as np\nfrom stitchmesh import Mesh\nfrom stitchmesh.io import "
            "write\nm = Mesh(np.array([[0., 0], [1, 0], [1, 1], [0, 1]]), "
            "np.array([[0, 1, 2, 3]]), 'quad', {'a': [0]}, {'c': [0]})\n"
            f"for e in ('vtu', 'msh', 'inp'):\n    write(m, {str(tmp_path)!r} + '/m.' + e)\n"
            "print(sorted(n for n in ('meshio', 'scipy') if n in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


@settings(max_examples=6, deadline=None, derandomize=True)
@given(st.integers(0, 2 ** 31), st.integers(1, 30))
def test_our_vtu_reader_reads_sets_over_many_blocks_as_meshio_does(seed, count):
    """Sets of a mesh of 70,000 cells (three 32 KiB blocks an array; the last one shorter):
    members in any block, several blocks alike (the same members 32,768 places apart),
    empty sets and full ones, decoded all at once, are the ones meshio's dense arrays give."""
    import tempfile
    from pathlib import Path

    from stitchmesh.formats import vtu

    mesh = sm.line([0.0], [1.0], 70_000)
    rng = np.random.default_rng(seed)
    cells = {}
    for k in range(count):
        kind = rng.integers(4)
        if kind == 0:
            members = rng.choice(mesh.m, rng.integers(0, 8), replace=False)
        elif kind == 1:  # the same places in every block
            members = rng.integers(0, 4000, 3)[:, None] + vtu.BLOCK_SIZE * np.arange(3)
        elif kind == 2:
            members = np.arange(rng.integers(0, mesh.m), mesh.m)
        else:
            members = []
        cells[f"c{k}"] = np.asarray(members, dtype=np.intp).ravel()
    nodes = {f"n{k}": rng.choice(mesh.n, rng.integers(1, 5), replace=False)
             for k in range(count)}
    mesh = mesh.with_sets(nodes, cells)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.vtu"
        sm.write(mesh, path)
        ours = sm.read(path)
        _same_sets(ours, vtu.read_meshio(path))
        _same_sets(ours, mesh)
        assert all(not members.flags.writeable for members in ours.cell_sets.values())


def test_our_vtu_reader_decompresses_each_distinct_block_once(tmp_path, monkeypatch):
    """2,000 sets of one cell each on a line of 40,000 cells (two blocks an array): one
    decompression per distinct compressed block (the all-zero blocks are one), not one per
    block of every set."""
    import zlib

    from stitchmesh.formats import vtu

    mesh = sm.line([0.0], [1.0], 40_000)
    mesh = mesh.with_sets(cell_sets={f"c{k}": [k % 1000] for k in range(2000)})
    sm.write(mesh, tmp_path / "m.vtu")
    calls = []
    monkeypatch.setitem(vtu._DECOMPRESSORS, "vtkZLibDataCompressor",
                        lambda block: calls.append(1) or zlib.decompress(block))
    back = sm.read(tmp_path / "m.vtu")
    assert back.cell_sets["c1999"].tolist() == [999]
    # 1,000 distinct first blocks and the all-zero second block, and the 76 blocks of the
    # name, points, cells and subarea arrays (4,000 blocks in the set arrays)
    assert len(calls) == 1001 + 76, len(calls)
