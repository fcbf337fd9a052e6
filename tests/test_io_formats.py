"""The format modules behind stitchmesh.io: the registry, and writers whose cost follows
the content (a named set costs what it holds, never cells x sets)."""

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh as sm
from stitchmesh import formats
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
    tags = {name: k + 1 for k, name in enumerate(sets)}
    assert runs(mesh, tags) == _dense_runs(m, list(sets.values()))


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
