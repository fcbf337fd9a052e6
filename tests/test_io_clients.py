"""Real clients read what stitchmesh writes: Gmsh's API, meshio, VTK, h5py, scikit-fem.

Each test checks counts, sets and numbering as the client itself sees them.
"""

from pathlib import Path

import numpy as np
import pytest
from gmsh_client import opened_in_gmsh

import stitchmesh as sm
import stitchmesh.io as smio
from stitchmesh.cells import facet_nodes


def _two_boxes():
    mesh, _ = sm.compose([sm.box(divisions=(2, 2, 2)),
                          sm.box(origin=(1, 0, 0), divisions=(2, 2, 2)).with_name("right")])
    return mesh


def _gmsh_groups(path):
    """``{name: (dim, element count, node tags)}`` of the physical groups, as Gmsh reads them."""
    with opened_in_gmsh(path) as gmsh:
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


@pytest.mark.parametrize("make", [
    lambda: _two_boxes(),
    lambda: sm.box(divisions=(2, 2, 1), order=2),
    lambda: sm.notched_rectangle((2.0, 1.0), (0.3, 0.2), (4, 3, 3), order=2, serendipity=True),
], ids=["hexahedron", "hexahedron27", "quad8"])
def test_scikit_fem_boundaries_are_the_facet_sets(make):
    pytest.importorskip("skfem")
    from stitchmesh.fem.interop import to_skfem

    mesh = make()
    converted = to_skfem(mesh)
    assert set(converted.boundaries) == set(mesh.facet_sets)
    on_boundary = set(np.asarray(converted.boundary_facets()).tolist())
    corners = 4 if mesh.cell_type.startswith("hex") else 2
    for name, rows in mesh.facet_sets.items():
        found = np.asarray(converted.boundaries[name])
        assert set(found.tolist()) <= on_boundary and len(found) == len(rows)
        theirs = converted.p[:, converted.facets[:, found]].mean(axis=1).T
        ours = mesh.points[facet_nodes(mesh.cells, mesh.cell_type, rows)[:, :corners]].mean(1)
        np.testing.assert_allclose(theirs, ours, atol=1e-12)


def test_vtk_reads_results_with_component_names(tmp_path):
    vtk = pytest.importorskip("vtk")
    from stitchmesh.cli import main

    model = Path(__file__).parents[1] / "examples" / "plate_hole_tension.toml"
    assert main(["solve", str(model), "-o", str(tmp_path / "r.vtu"), "--quiet"]) == 0
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / "r.vtu"))
    reader.Update()
    grid = reader.GetOutput()
    stress = grid.GetPointData().GetArray("stress")
    assert grid.GetNumberOfPoints() == 153 and grid.GetNumberOfCells() == 128
    assert [stress.GetComponentName(k) for k in range(6)] == ["xx", "yy", "zz", "xy", "yz",
                                                              "xz"]
    cells = grid.GetCellData()
    assert cells.GetArray("subarea").GetRange() == (1.0, 1.0)
    back = smio.read(tmp_path / "r.vtu")
    assert set(back.facet_sets) == {"bottom", "right", "notch", "left", "top"}


def test_solve_writes_xdmf_that_meshio_and_h5py_clients_read(tmp_path):
    pytest.importorskip("h5py")
    import meshio

    from stitchmesh.cli import main

    model = Path(__file__).parents[1] / "examples" / "plate_hole_tension.toml"
    assert main(["solve", str(model), "-o", str(tmp_path / "r.xdmf"), "--quiet"]) == 0
    data = meshio.read(tmp_path / "r.xdmf")
    assert len(data.points) == 153 and data.point_data["stress"].shape == (153, 6)
    np.testing.assert_array_equal(data.point_data["stress_xy"], data.point_data["stress"][:, 3])
    assert smio.read(tmp_path / "r.xdmf").n == 153


def test_global_options_anywhere(tmp_path, capsys):
    from stitchmesh.cli import main

    mesh = tmp_path / "m.vtu"
    smio.write(sm.box(divisions=(2, 2, 2)), mesh)
    assert main(["info", str(mesh), "--quiet", "--json"]) == 0
    assert '"n": 27' in capsys.readouterr().out
    with pytest.raises(FileNotFoundError):  # --debug after the subcommand shows the error
        main(["info", str(tmp_path / "missing.vtu"), "--debug"])


@pytest.mark.parametrize("make", [
    lambda: sm.notched_rectangle((2.0, 1.0), (0.3, 0.2), (4, 3, 3)),
    lambda: _two_boxes(),
], ids=["quad", "two-boxes"])
def test_scikit_fem_loads_our_msh_with_the_model_subdomains_only(tmp_path, make):
    """skfem's own loader makes a subdomain of every group: the reserved group that records
    the dimension and name must not be one holding every cell."""
    pytest.importorskip("skfem")
    import meshio
    from skfem.io.meshio import from_meshio

    mesh = make()
    smio.write(mesh, tmp_path / "m.msh")
    loaded = from_meshio(meshio.read(tmp_path / "m.msh"))
    assert set(loaded.subdomains or {}) == set(mesh.cell_sets)
    assert set(loaded.boundaries or {}) == set(mesh.facet_sets)
    back = smio.read(tmp_path / "m.msh")
    assert back.name == mesh.name and back.dim == mesh.dim


@pytest.mark.parametrize("data_format", ["XML", "HDF"])
@pytest.mark.parametrize("make", [
    lambda: sm.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (3, 2)),
    lambda: sm.box(divisions=(2, 2, 1), order=2, serendipity=True),
], ids=["quad", "hexahedron20"])
def test_vtk_and_meshio_read_our_xdmf_with_its_sets_and_name(tmp_path, data_format, make):
    """VTK's XDMF reader (ParaView's) and meshio read our own XDMF writer's files: the
    counts, the node order and the sets as 0/1 arrays; ours reads back the mesh name."""
    vtk = pytest.importorskip("vtk")
    meshio = pytest.importorskip("meshio")
    if data_format == "HDF":
        pytest.importorskip("h5py")
    from vtk.util.numpy_support import vtk_to_numpy

    mesh = make()
    mesh = mesh.with_sets(cell_sets={"picked": [1, 3]}).with_name("rib <3> & co")
    path = tmp_path / "m.xdmf"
    sm.write(mesh, path, data_format=data_format)
    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutputDataObject(0)
    assert (grid.GetNumberOfPoints(), grid.GetNumberOfCells()) == (mesh.n, mesh.m)
    points = vtk_to_numpy(grid.GetPoints().GetData())
    np.testing.assert_allclose(points[:, :mesh.dim], mesh.points)
    picked = vtk_to_numpy(grid.GetCellData().GetArray("set:picked"))
    assert np.flatnonzero(picked).tolist() == [1, 3]
    back = sm.read(path)
    assert back.name == mesh.name and back.cell_sets["picked"].tolist() == [1, 3]
    np.testing.assert_array_equal(back.cells, mesh.cells)
    pytest.importorskip("h5py")  # meshio's XDMF module imports it
    data = meshio.read(path)
    np.testing.assert_array_equal(data.cells[0].data, mesh.cells)
    assert np.flatnonzero(data.cell_data["set:picked"][0]).tolist() == [1, 3]
