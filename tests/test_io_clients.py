"""Real clients read what stitchmesh writes: Gmsh's API, meshio, VTK, h5py, scikit-fem.

Each test checks counts, sets and numbering as the client itself sees them.
"""

import numpy as np
import pytest

import stitchmesh as sm
import stitchmesh.io as smio
from stitchmesh.cells import facet_nodes


def _two_boxes():
    mesh, _ = sm.compose([sm.box(divisions=(2, 2, 2)),
                          sm.box(origin=(1, 0, 0), divisions=(2, 2, 2)).with_name("right")])
    return mesh


def _gmsh_groups(path):
    """``{name: (dim, element count, node tags)}`` of the physical groups, as Gmsh reads them."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        tags, _, _ = gmsh.model.mesh.getNodes()
        groups = {"": (None, len(tags), None)}
        for dim, tag in sorted(gmsh.model.getPhysicalGroups(), key=lambda g: g[1]):
            count, nodes = 0, []
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, element_tags, element_nodes = gmsh.model.mesh.getElements(dim, entity)
                count += sum(len(t) for t in element_tags)
                nodes += [np.asarray(n, dtype=np.int64) for n in element_nodes]
            groups[gmsh.model.getPhysicalName(dim, tag)] = (
                dim, count, np.unique(np.concatenate(nodes)) - 1 if nodes else np.empty(0))
    finally:
        gmsh.finalize()
    return groups


@pytest.mark.parametrize("file_format", ["gmsh", "gmsh22"])
def test_gmsh_sees_each_element_once_and_the_boundary_groups(tmp_path, file_format):
    mesh = _two_boxes()
    path = tmp_path / "m.msh"
    smio.write(mesh, path, file_format=file_format)
    groups = _gmsh_groups(path)
    assert groups.pop("")[1] == mesh.n
    assert groups["box"][:2] == (3, 8) and groups["right"][:2] == (3, 8)
    own = {k: v for k, v in groups.items() if not k.startswith("stitchmesh:")}
    assert sum(c for d, c, _ in own.values() if d == 3) == mesh.m  # not doubled
    names = [k for k in groups if not k.startswith("stitchmesh:")]
    assert names[:2] == ["box", "right"]  # the model's own sets first
    for name, rows in mesh.facet_sets.items():
        dim, count, nodes = groups[name]
        assert (dim, count) == (2, len(rows))
        np.testing.assert_array_equal(nodes, np.unique(facet_nodes(mesh.cells, "hexahedron",
                                                                   rows)))


@pytest.mark.parametrize("file_format", ["gmsh", "gmsh22"])
def test_gmsh_files_survive_a_meshio_round_trip(tmp_path, file_format):
    import meshio

    mesh = _two_boxes()
    first, second = tmp_path / "a.msh", tmp_path / "b.msh"
    smio.write(mesh, first, file_format=file_format)
    data = meshio.read(first)
    main = [k for k, b in enumerate(data.cells) if b.type == "hexahedron"]
    physical = np.concatenate([data.cell_data["gmsh:physical"][k] for k in main])
    tag = {name: int(v[0]) for name, v in data.field_data.items()}
    assert set(np.unique(physical)) == {tag["box"], tag["right"]}  # not the hidden group
    meshio.write(second, data, file_format=file_format)
    groups = _gmsh_groups(second)  # Gmsh opens meshio's file
    assert groups[""][1] == mesh.n and groups["box"][1] == 8
    back = smio.read(second)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    np.testing.assert_array_equal(back.points, mesh.points)
    assert {k: v.tolist() for k, v in back.facet_sets.items()} == {
        k: v.tolist() for k, v in mesh.facet_sets.items()}
