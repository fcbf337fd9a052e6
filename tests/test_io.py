"""Tests of reading and writing meshes through meshio (stitchmesh.io)."""

from __future__ import annotations

import os
import stat
import tempfile
import warnings
from pathlib import Path

import meshio
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh
from stitchmesh import Mesh
from stitchmesh import io as smio
from stitchmesh.errors import OutputPathError
from stitchmesh.optional import available

FORMATS = [("vtu", ".vtu"), ("gmsh", ".msh"), ("gmsh22", ".msh"), ("abaqus", ".inp"),
           ("xdmf", ".xdmf")]
FORMAT_IDS = [name for name, _ in FORMATS]


# -- reference meshes ------------------------------------------------------------------
def _with_test_sets(mesh: Mesh, overlapping: bool = True) -> Mesh:
    """Add cell sets, overlapping unless asked not to (Gmsh 2.2 keeps one group per cell),
    and node sets (not empty: Abaqus cannot hold empty sets)."""
    m, n = mesh.m, mesh.n
    cell_sets = {"lower_half": np.arange((m + 1) // 2), "last": [m - 1]}
    if overlapping:
        cell_sets["odd"] = np.arange(1, m, 2)
    else:  # without the shape's set of all cells
        mesh = Mesh(mesh.points, mesh.cells, mesh.cell_type, mesh.node_sets, {}, mesh.name,
                    mesh.facet_sets)
    return mesh.with_sets(
        node_sets={"first_two": [0, 1], "every_third": np.arange(0, n, 3)},
        cell_sets=cell_sets,
    )


def _quad_in_3d() -> Mesh:
    flat = stitchmesh.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (3, 2))
    points = np.column_stack([flat.points, 0.5 * flat.points[:, 0]])  # a tilted plane
    return Mesh(points, flat.cells, "quad", flat.node_sets, flat.cell_sets, "tilted")


def _flat_in_3d(mesh: Mesh) -> Mesh:
    """`mesh` with a zero z column added: only an explicit record keeps it 3D."""
    points = np.column_stack([mesh.points, np.zeros((mesh.n, 3 - mesh.dim))])
    return Mesh(points, mesh.cells, mesh.cell_type, mesh.node_sets, mesh.cell_sets, mesh.name)


MESHES = {
    "line_1d": lambda: stitchmesh.line([0.0], [2.0], 4),
    "line_2d": lambda: stitchmesh.line([0.0, 0.0], [1.0, 2.0], 5),
    "line_2d_on_x_axis": lambda: stitchmesh.line([0.0, 0.0], [3.0, 0.0], 3),
    "line_3d": lambda: stitchmesh.line([0.0, 0.0, 0.0], [1.0, 2.0, 3.0], 4, grading=1.3),
    "line_3d_in_plane_z0": lambda: _flat_in_3d(stitchmesh.line([0.0, 0.0], [1.0, 2.0], 3)),
    "quad_2d": lambda: stitchmesh.quadrilateral([[0, 0], [2, 0], [2.5, 1], [0, 1.5]], (4, 3)),
    "quad_3d": _quad_in_3d,
    "quad_3d_in_plane_z0": lambda: _flat_in_3d(
        stitchmesh.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2))),
    "hexahedron": lambda: stitchmesh.box((1.0, 2.0, 0.7), (3, 2, 2), origin=(0.5, -1.0, 2.0)),
}


def _sets(sets) -> dict[str, list[int]]:
    return {name: members.tolist() for name, members in sets.items()}


def _snapshot(mesh: Mesh):
    return (mesh.points.copy(), mesh.cells.copy(), mesh.cell_type, _sets(mesh.node_sets),
            _sets(mesh.cell_sets), mesh.name)


def write_then_read(mesh: Mesh, path: Path, file_format: str | None = None, **options) -> Mesh:
    """Write and read back `mesh`; check that nothing changed and the dtypes survived."""
    before = _snapshot(mesh)
    smio.write(mesh, path, file_format=file_format, **options)
    back = smio.read(path, file_format=file_format)
    after = _snapshot(mesh)
    assert all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
               for a, b in zip(before, after, strict=True)), "write changed its input"
    assert back.points.dtype == np.float64
    assert back.cells.dtype == np.intp
    assert all(v.dtype == np.intp for v in (*back.node_sets.values(), *back.cell_sets.values()))
    assert back.points.shape == mesh.points.shape
    np.testing.assert_array_equal(back.points, mesh.points)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    assert back.cell_type == mesh.cell_type
    assert _sets(back.node_sets) == _sets(mesh.node_sets)
    assert _sets(back.cell_sets) == _sets(mesh.cell_sets)
    keeps_facets = (file_format or smio.EXTENSIONS[path.suffix]) in (
        "vtu", "xdmf", "gmsh", "gmsh41", "gmsh22", "abaqus") and back.dim > 1
    if keeps_facets and mesh.cell_type not in ("line", "line3"):
        assert {k: v.tolist() for k, v in back.facet_sets.items()} == {
            k: v.tolist() for k, v in mesh.facet_sets.items()}
    return back


# -- round trips -------------------------------------------------------------------------
@pytest.mark.parametrize("mesh_name", list(MESHES))
@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_round_trip_keeps_numbering_and_sets(tmp_path, mesh_name, file_format, suffix):
    mesh = _with_test_sets(MESHES[mesh_name](), overlapping=file_format != "gmsh22")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing of these meshes may be dropped
        write_then_read(mesh, tmp_path / f"mesh{suffix}", file_format)


@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_round_trip_does_not_print(tmp_path, capfd, file_format, suffix):
    write_then_read(_with_test_sets(MESHES["quad_2d"](), overlapping=file_format != "gmsh22"),
                    tmp_path / f"m{suffix}", file_format)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize("file_format", ["gmsh", "gmsh22"])
@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_gmsh_binary_and_ascii(tmp_path, file_format, binary):
    mesh = _with_test_sets(MESHES["hexahedron"](), overlapping=file_format == "gmsh")
    write_then_read(mesh, tmp_path / "m.msh", file_format, binary=binary)
    header = (tmp_path / "m.msh").read_bytes()[:40].split(b"\n")[1]
    assert header.split()[:2] == [b"4.1" if file_format == "gmsh" else b"2.2",
                                  b"1" if binary else b"0"]


def test_msh_extension_means_gmsh41_and_gmsh41_is_an_alias(tmp_path):
    mesh = MESHES["quad_2d"]()
    smio.write(mesh, tmp_path / "a.msh")
    smio.write(mesh, tmp_path / "b.msh", file_format="gmsh41")
    for name in ("a.msh", "b.msh"):
        assert (tmp_path / name).read_bytes().startswith(b"$MeshFormat\n4.1 ")
    assert (tmp_path / "a.msh").read_bytes() == (tmp_path / "b.msh").read_bytes()


@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_empty_sets(tmp_path, file_format, suffix):
    mesh = MESHES["quad_2d"]().with_sets(node_sets={"no_nodes": []}, cell_sets={"no_cells": []})
    path = tmp_path / f"m{suffix}"
    if file_format == "abaqus":
        with pytest.warns(smio.FormatWarning, match="no_cells.*no_nodes|no_nodes.*no_cells"):
            smio.write(mesh, path)
        back = smio.read(path)
        expected_nodes = {k: v for k, v in _sets(mesh.node_sets).items() if v}
        expected_cells = {k: v for k, v in _sets(mesh.cell_sets).items() if v}
        assert _sets(back.node_sets) == expected_nodes and "no_nodes" not in expected_nodes
        assert _sets(back.cell_sets) == expected_cells and "no_cells" not in expected_cells
    else:
        write_then_read(mesh, path, file_format)


@pytest.mark.parametrize(("file_format", "suffix"), FORMATS)
@pytest.mark.parametrize("data_format", ["XML", "HDF"])
def test_every_format_keeps_the_mesh_name(tmp_path, file_format, suffix, data_format):
    if data_format == "HDF" and file_format != "xdmf":
        pytest.skip("data_format applies to XDMF only")
    if data_format == "HDF":
        pytest.importorskip("h5py")
    options = {"data_format": data_format} if file_format == "xdmf" else {}
    name = "wing_rib_3" if file_format == "abaqus" else "wing rib <3> & co"  # also a set name
    mesh = MESHES["hexahedron"]().with_name(name)
    assert smio.read(write_path(mesh, tmp_path / f"x{suffix}", file_format, **options)
                     ).name == name


def test_files_without_a_name_name_the_mesh_after_the_file(tmp_path):
    """meshio names no mesh: its VTU has no name, its XDMF grid the fixed name 'Grid'."""
    meshio = pytest.importorskip("meshio")
    pytest.importorskip("h5py")  # meshio's XDMF module
    mesh = MESHES["hexahedron"]().with_name("rib")
    meshio.write(tmp_path / "other.vtu", smio.to_meshio(mesh))
    assert smio.read(tmp_path / "other.vtu").name == "other"
    meshio.write(tmp_path / "part_7.xdmf", meshio.Mesh(mesh.points, [("hexahedron", mesh.cells)]),
                 data_format="XML")
    assert smio.read(tmp_path / "part_7.xdmf").name == "part_7"


def write_path(mesh, path, file_format=None, **options) -> Path:
    smio.write(mesh, path, file_format=file_format, **options)
    return path


def test_gmsh41_identical_cells_round_trip(tmp_path):
    # Mesh accepts two cells with the same nodes; Gmsh 4.1 keeps both, 2.2 cannot
    cube = stitchmesh.box()
    twice = Mesh(cube.points, np.vstack([cube.cells, cube.cells]), "hexahedron",
                 cell_sets={"second": [1]})
    write_then_read(twice, tmp_path / "m.msh", "gmsh")
    with pytest.raises(ValueError, match=r"cells \[1\] repeat earlier cells"):
        smio.write(twice, tmp_path / "m22.msh", file_format="gmsh22")
    assert not (tmp_path / "m22.msh").exists()


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_gmsh_arbitrary_overlapping_cell_sets(data):
    """Gmsh 4.1 splits the cells into runs of equal membership (2.2 keeps one group per
    element: see test_gmsh22_writes_each_element_once)."""
    mesh = stitchmesh.box(divisions=(3, 2, 2))
    count = data.draw(st.integers(0, 4), label="sets")
    members = st.lists(st.integers(0, mesh.m - 1), max_size=mesh.m)
    cell_sets = {f"s{k}": data.draw(members, label=f"s{k}") for k in range(count)}
    nodes = st.lists(st.integers(0, mesh.n - 1), max_size=6)
    node_sets = {f"n{k}": data.draw(nodes, label=f"n{k}") for k in range(2)}
    mesh = mesh.with_sets(node_sets, cell_sets)
    with tempfile.TemporaryDirectory() as directory:
        write_then_read(mesh, Path(directory) / "m.msh", "gmsh")


def test_gmsh22_writes_each_element_once(tmp_path):
    mesh = stitchmesh.box(divisions=(3, 2, 2))
    mesh = Mesh(mesh.points, mesh.cells, mesh.cell_type, mesh.node_sets,
                {"a": np.arange(6), "b": np.arange(6, 12)}, "two", mesh.facet_sets)
    write_then_read(mesh, tmp_path / "m.msh", "gmsh22")
    data = meshio.read(tmp_path / "m.msh")
    assert [len(b) for b in data.cells if b.type == "hexahedron"] == [mesh.m]
    overlapping = mesh.with_sets(cell_sets={"c": [0, 6]})
    with pytest.warns(smio.FormatWarning, match=r"one physical group per element.*\['c'\]"):
        smio.write(overlapping, tmp_path / "o.msh", file_format="gmsh22")
    back = smio.read(tmp_path / "o.msh")
    assert back.m == mesh.m and back.cell_sets["c"].tolist() == []


# -- files read by Gmsh itself -------------------------------------------------------------
@pytest.mark.parametrize("file_format", ["gmsh", "gmsh22"])
@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_gmsh_reads_the_physical_groups(tmp_path, file_format, binary):
    gmsh = pytest.importorskip("gmsh")
    other = {"odd": [1, 3, 5, 7]} if file_format == "gmsh" else {"upper": [4, 5, 6, 7]}
    box = stitchmesh.box(divisions=(2, 2, 2))
    own = {"box": np.arange(8)} if file_format == "gmsh" else {}
    mesh = Mesh(box.points, box.cells, box.cell_type, {**box.node_sets, "corner": [0]},
                {"half": [0, 1, 2, 3], **other, **own}, "box", box.facet_sets)
    path = write_path(mesh, tmp_path / "m.msh", file_format, binary=binary)
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        node_tags, coordinates, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(node_tags)
        np.testing.assert_array_equal(coordinates.reshape(-1, 3)[order], mesh.points)
        groups = {}
        for dim, tag in sorted(gmsh.model.getPhysicalGroups(), key=lambda g: g[1]):
            centres = []
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, _, element_nodes = gmsh.model.mesh.getElements(dim, entity)
                for flat in element_nodes:
                    per = {3: 8, 2: 4, 0: 1}[dim]
                    nodes = flat.astype(np.int64).reshape(-1, per) - 1
                    centres.append(mesh.points[nodes].mean(axis=1))
            groups[gmsh.model.getPhysicalName(dim, tag)] = (dim, np.unique(
                np.concatenate(centres), axis=0))
    finally:
        gmsh.finalize()
    centres = mesh.points[mesh.cells].mean(axis=1)
    for name in ("half", *other, *own):
        dim, found = groups[name]
        assert dim == 3
        np.testing.assert_array_equal(found, np.unique(centres[mesh.cell_sets[name]], axis=0))
    assert groups["corner"][0] == 0
    np.testing.assert_array_equal(groups["corner"][1], mesh.points[[0]])
    assert groups["xmin"][0] == 2 and groups["xmin"][1].shape == (4, 3)  # boundary faces
    # the model's own sets first, the group that records the dimension last
    assert list(groups) == ["half", *other, *own, "xmin", "xmax", "ymin", "ymax", "zmin", "zmax",
                            "corner", *(["stitchmesh:dim=3:name=box"] if own else [])]


# -- atomic writing ------------------------------------------------------------------------
def _failing_meshio_write(filename, *args, **kwargs):
    with open(filename, "w") as f:
        f.write("half a mesh")
    raise RuntimeError("disk full (simulated)")


def _failing_inp_write(mesh, stream, *args, **kwargs):
    stream.write("half a mesh")
    raise RuntimeError("disk full (simulated)")


def _failing_model_write(out, stream, *args, **kwargs):
    stream.write(b"half a mesh")
    raise RuntimeError("disk full (simulated)")


def _failing_text(self, array):
    raise RuntimeError("disk full (simulated)")


def _failing_xml(*args):
    def parts():
        yield '<?xml version="1.0"?>\n<Xdmf Version="3.0">\n'
        raise RuntimeError("disk full (simulated)")
    return parts()


def _break_writers(monkeypatch):
    """Break every writer midway: meshio's (Gmsh 2.2) and stitchmesh's own (VTU, Gmsh 4.1,
    Abaqus, XDMF), each after part of the file is written."""
    from stitchmesh.formats import abaqus, gmsh41, vtu, xdmf

    monkeypatch.setattr(meshio, "write", _failing_meshio_write)
    monkeypatch.setattr(abaqus, "write_inp", _failing_inp_write)
    monkeypatch.setattr(gmsh41, "write_model", _failing_model_write)
    monkeypatch.setattr(vtu._Encoder, "text", _failing_text)
    monkeypatch.setattr(xdmf, "_xml", _failing_xml)


@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_failed_write_leaves_no_file(tmp_path, monkeypatch, file_format, suffix):
    _break_writers(monkeypatch)
    target = tmp_path / f"m{suffix}"
    with pytest.raises(RuntimeError, match="simulated"):
        smio.write(MESHES["quad_2d"](), target, file_format=file_format)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_failed_write_keeps_the_previous_file(tmp_path, monkeypatch, file_format, suffix):
    target = tmp_path / f"m{suffix}"
    target.write_text("previous content")
    _break_writers(monkeypatch)
    with pytest.raises(RuntimeError, match="simulated"):
        smio.write(MESHES["quad_2d"](), target, file_format=file_format)
    assert target.read_text() == "previous content"
    assert list(tmp_path.iterdir()) == [target]


def test_a_validation_error_writes_nothing(tmp_path):
    target = tmp_path / "m.msh"
    target.write_text("previous content")
    mesh = MESHES["quad_2d"]().with_sets(node_sets={"left": [0]}, cell_sets={"left": [0]})
    with pytest.raises(ValueError, match="'left'"):
        smio.write(mesh, target)
    assert list(tmp_path.iterdir()) == [target]
    assert target.read_text() == "previous content"


def test_replacing_keeps_permissions_and_new_files_follow_umask(tmp_path):
    target = tmp_path / "m.vtu"
    target.write_text("old")
    target.chmod(0o640)
    smio.write(MESHES["quad_2d"](), target)
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    fresh = write_path(MESHES["quad_2d"](), tmp_path / "fresh.vtu")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~umask


def test_missing_directory(tmp_path):
    with pytest.raises(OutputPathError, match="does not exist"):
        smio.write(MESHES["quad_2d"](), tmp_path / "nowhere" / "m.vtu")


# -- bad input -------------------------------------------------------------------------------
def test_unknown_extension_names_the_path_and_the_supported_ones(tmp_path):
    path = tmp_path / "mesh.stl"
    with pytest.raises(ValueError, match="mesh.stl") as error:
        smio.write(MESHES["quad_2d"](), path)
    for extension in (".vtu", ".msh", ".inp", ".xdmf"):
        assert extension in str(error.value)
    assert "'gmsh22'" in str(error.value)
    assert not path.exists()
    with pytest.raises(ValueError, match=r"mesh\.xyz.*\.vtu"):
        smio.read(tmp_path / "mesh.xyz")  # .stl is a format meshio reads (triangles)


def test_unknown_file_format(tmp_path):
    with pytest.raises(ValueError, match=r"file_format: unknown format 'stl'.*'vtu'"):
        smio.write(MESHES["quad_2d"](), tmp_path / "m.vtu", file_format="stl")


def test_write_needs_a_mesh(tmp_path):
    with pytest.raises(TypeError, match="stitchmesh.Mesh"):
        smio.write(meshio.Mesh(np.zeros((2, 3)), [("line", [[0, 1]])]), tmp_path / "m.vtu")


@pytest.mark.parametrize(
    ("cells", "message"),
    [
        ([("tetra", [[0, 1, 2, 3]])], r"unsupported type 'tetra'.*tetra \(1\)"),
        ([("quad", [[0, 1, 2, 3]]), ("triangle", [[0, 1, 2]])],
         r"several main \(2D\) cell types \['quad', 'triangle'\]"),
        ([("vertex", [[0], [1]])], "unsupported type 'vertex'"),
    ],
)
@pytest.mark.parametrize("suffix", [".vtu", ".msh"])
def test_reading_unsupported_cells(tmp_path, cells, message, suffix):
    points = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1]])
    path = tmp_path / f"m{suffix}"
    extra = {"file_format": "gmsh22"} if suffix == ".msh" else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        meshio.write(path, meshio.Mesh(points, cells), **extra)
    with pytest.raises(ValueError, match=message):
        smio.read(path)


def test_reading_a_missing_or_broken_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        smio.read(tmp_path / "absent.vtu")
    broken = tmp_path / "broken.msh"
    broken.write_text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1\n")
    with pytest.raises(ValueError, match="broken.msh.*cannot read it as Gmsh"):
        smio.read(broken)


@pytest.mark.parametrize("name", ['say "hi"', "back\\slash", "stitchmesh:mine"])
def test_gmsh_refuses_names_it_cannot_spell(tmp_path, name):
    mesh = MESHES["quad_2d"]().with_sets(cell_sets={name: [0]})
    with pytest.raises(ValueError, match="Gmsh physical names"):
        smio.write(mesh, tmp_path / "m.msh")


def test_abaqus_refuses_names_it_cannot_spell(tmp_path):
    mesh = MESHES["quad_2d"]().with_sets(node_sets={"set, with comma": [0]})
    with pytest.raises(ValueError, match=r"node_sets\['set, with comma'\]: Abaqus set names"):
        smio.write(mesh, tmp_path / "m.inp")


def test_abaqus_element_type(tmp_path):
    mesh = _quad_in_3d()
    path = write_path(mesh, tmp_path / "m.inp", element_type="S4R")
    assert "*ELEMENT, TYPE=S4R, ELSET=EALL\n" in path.read_text()
    write_then_read(mesh, tmp_path / "n.inp")
    assert "TYPE=S4, ELSET=EALL\n" in (tmp_path / "n.inp").read_text()
    hexahedra = write_path(MESHES["hexahedron"](), tmp_path / "h.inp")
    assert "TYPE=C3D8, ELSET=EALL\n" in hexahedra.read_text()
    with pytest.raises(ValueError, match=r"element_type: expected one of \[.*'S4'.*got 'C3D8'"):
        smio.write(mesh, tmp_path / "bad.inp", element_type="C3D8")


def test_abaqus_warns_about_names_that_differ_in_case(tmp_path):
    mesh = MESHES["quad_2d"]().with_sets(cell_sets={"Top": [0], "top": [1]})
    with pytest.warns(smio.FormatWarning, match="differ only in case"):
        back = smio.read(write_path(mesh, tmp_path / "m.inp"))
    assert _sets(back.cell_sets) == _sets(mesh.cell_sets)


def test_xdmf_with_hdf5_heavy_data(tmp_path):
    h5py = pytest.importorskip("h5py")
    mesh = _with_test_sets(MESHES["hexahedron"]())
    write_then_read(mesh, tmp_path / "m.xdmf", data_format="HDF")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.h5", "m.xdmf"]
    text = (tmp_path / "m.xdmf").read_text()
    assert 'Format="HDF"' in text and ">m.h5:/" in text
    with h5py.File(tmp_path / "m.h5") as f:  # the heavy data, as h5py reads it
        shapes = sorted(f[key].shape for key in f)
    assert (mesh.n, 3) in shapes and (mesh.m, 8) in shapes
    with pytest.raises(ValueError, match="data_format: expected 'XML'.*got 'Binary'"):
        smio.write(mesh, tmp_path / "b.xdmf", data_format="Binary")
    assert not (tmp_path / "b.xdmf").exists()


# -- files written by other tools --------------------------------------------------------------
def test_read_a_vtu_written_by_meshio(tmp_path):
    quads = stitchmesh.quadrilateral([[0, 0], [3, 0], [3, 2], [0, 2]], (3, 2))
    points = np.column_stack([quads.points, np.zeros(quads.n)])
    boundary = np.array([[0, 1], [1, 2], [2, 3]])
    foreign = meshio.Mesh(points, [("line", boundary), ("quad", quads.cells)],
                          point_data={"temperature": np.arange(quads.n, dtype=float)},
                          cell_data={"material": [np.zeros(3), np.ones(quads.m)]})
    path = tmp_path / "foreign.vtu"
    meshio.write(path, foreign)
    mesh = smio.read(path)
    assert mesh.cell_type == "quad" and mesh.dim == 2
    np.testing.assert_array_equal(mesh.points, quads.points)
    np.testing.assert_array_equal(mesh.cells, quads.cells)
    assert dict(mesh.node_sets) == {} and dict(mesh.cell_sets) == {}
    assert mesh.name == "foreign"


def _gmsh_box(path: Path, version: float, save_all: bool = False) -> None:
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("box")
        volume = gmsh.model.occ.addBox(0, 0, 0, 1, 2, 3)
        gmsh.model.occ.synchronize()
        for _, curve in gmsh.model.getEntities(1):
            gmsh.model.mesh.setTransfiniteCurve(curve, 3)
        for _, surface in gmsh.model.getEntities(2):
            gmsh.model.mesh.setTransfiniteSurface(surface)
            gmsh.model.mesh.setRecombine(2, surface)
        gmsh.model.mesh.setTransfiniteVolume(volume)
        bottom = [s for _, s in gmsh.model.getEntities(2)
                  if abs(gmsh.model.occ.getCenterOfMass(2, s)[2]) < 1e-12]
        gmsh.model.addPhysicalGroup(3, [volume], name="solid")
        gmsh.model.addPhysicalGroup(2, bottom, name="bottom")
        gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.option.setNumber("Mesh.SaveAll", int(save_all))
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("version", [4.1, 2.2])
def test_read_a_box_meshed_by_gmsh(tmp_path, version):
    path = tmp_path / "gmsh_box.msh"
    _gmsh_box(path, version)
    mesh = smio.read(path)
    assert (mesh.cell_type, mesh.n, mesh.m, mesh.dim) == ("hexahedron", 27, 8, 3)
    np.testing.assert_allclose(mesh.bounding_box[1], [1, 2, 3])
    assert mesh.cell_sets["solid"].tolist() == list(range(8))
    bottom = mesh.node_sets["bottom"]
    np.testing.assert_array_equal(bottom, np.flatnonzero(mesh.points[:, 2] == 0))
    assert bottom.size == 9
    # and it goes on round-tripping through every format
    for file_format, suffix in FORMATS:
        if file_format != "xdmf" or available("h5py"):  # meshio's XDMF needs h5py
            write_then_read(mesh, tmp_path / f"again_{file_format}{suffix}", file_format)


def test_meshio_limitation_on_gmsh41_saved_with_save_all_is_explained(tmp_path):
    path = tmp_path / "all.msh"
    _gmsh_box(path, 4.1, save_all=True)
    with pytest.raises(ValueError, match="Mesh.SaveAll=1; save without SaveAll or as MSH 2.2"):
        smio.read(path)
    _gmsh_box(path, 2.2, save_all=True)  # MSH 2.2 is read; the quads, lines, points dropped
    mesh = smio.read(path)
    assert (mesh.n, mesh.m, mesh.cell_type) == (27, 8, "hexahedron")


def test_read_warns_about_unnamed_gmsh_groups(tmp_path):
    points = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    foreign = meshio.Mesh(points, [("quad", [[0, 1, 2, 3]])],
                          cell_data={"gmsh:physical": [[7]], "gmsh:geometrical": [[1]]})
    path = tmp_path / "unnamed.msh"
    meshio.write(path, foreign, file_format="gmsh22")
    with pytest.warns(smio.FormatWarning, match=r"without a name are ignored.*\(7, 2\)"):
        mesh = smio.read(path)
    assert dict(mesh.cell_sets) == {} and mesh.dim == 2


# -- names and corrupt files (issue 11, items 2 and 9) ------------------------------------------
NASTY = 'clamped & fixed <"x">'


@pytest.mark.parametrize(("file_format", "suffix"), [("vtu", ".vtu"), ("xdmf", ".xdmf")])
def test_xml_formats_escape_names(tmp_path, file_format, suffix):
    mesh = MESHES["hexahedron"]().with_sets(node_sets={NASTY: [0]}, cell_sets={"a&b": [1]})
    write_then_read(mesh, tmp_path / f"m{suffix}", file_format)


def test_vtk_reads_a_vtu_with_escaped_names(tmp_path):
    vtk = pytest.importorskip("vtk")
    mesh = MESHES["hexahedron"]().with_sets(node_sets={NASTY: [0]})
    smio.write(mesh, tmp_path / "m.vtu")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / "m.vtu"))
    reader.Update()
    grid = reader.GetOutput()
    assert (grid.GetNumberOfPoints(), grid.GetNumberOfCells()) == (mesh.n, mesh.m)
    data = grid.GetPointData()
    assert f"set:{NASTY}" in [data.GetArrayName(k) for k in range(data.GetNumberOfArrays())]


@pytest.mark.parametrize("name", ["tab\there", "two\nlines", "cr\rhere"])
@pytest.mark.parametrize(("file_format", "suffix"), FORMATS, ids=FORMAT_IDS)
def test_control_characters_in_names_are_refused_in_every_format(tmp_path, name, file_format,
                                                                  suffix):
    mesh = MESHES["quad_2d"]().with_sets(cell_sets={name: [0]})
    with pytest.raises(ValueError, match="control characters") as caught:
        smio.write(mesh, tmp_path / f"m{suffix}", file_format=file_format)
    assert caught.value.field == f"cell_sets[{name!r}]"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("node, element, message", [
    ("0 0 0 0", "1 1 2 0 1 0 1", "node entry 1: node tags must be positive, got 0"),
    ("-3 0 0 0", "1 1 2 0 1 -3 1", "node entry 1: node tags must be positive, got -3"),
    ("2 0 0 0", "1 1 2 0 1 0 1", "element 1: node tags must be positive, got 0"),
])
def test_msh22_refuses_node_tags_below_one(tmp_path, node, element, message):
    path = tmp_path / "bad.msh"
    path.write_text(f"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n{node}\n1 1 0 0\n"
                    f"$EndNodes\n$Elements\n1\n{element}\n$EndElements\n")
    with pytest.raises(ValueError, match=f"cannot read it as Gmsh MSH 2.2: {message}"):
        smio.read(path)


def test_msh22_errors_name_version_2_2(tmp_path):
    path = tmp_path / "bad.msh"
    path.write_text("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n")
    with pytest.raises(ValueError, match="cannot read it as Gmsh MSH 2.2") as caught:
        smio.read(path)
    assert "4.1" not in str(caught.value)


def test_reading_and_writing_print_nothing(tmp_path, capfd):
    import meshio

    mesh = MESHES["hexahedron"]()
    meshio.write(tmp_path / "other.vtk", smio.to_meshio(mesh))
    capfd.readouterr()
    back = smio.read(tmp_path / "other.vtk")  # meshio would print about point sets
    smio.write(back, tmp_path / "m.vtu")
    assert capfd.readouterr() == ("", "")
