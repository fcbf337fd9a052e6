"""Abaqus/CalculiX input files: the layout ccx reads, element names, surfaces, other files."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stitchmesh as sm
import stitchmesh.io as smio
from stitchmesh.abaqus import DEFAULT_ELEMENTS, ELEMENTS, abaqus_face_of_facet
from stitchmesh.cells import facet_nodes


def _data_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line and not line.startswith("*")]


@pytest.mark.parametrize("mesh", [
    sm.box((np.pi, 2 / 3, 1.0), (2, 2, 2), origin=(0.1, -1 / 3, 1e-7), order=2, serendipity=True),
    sm.notched_rectangle((2.0, 1.0), (0.3, 0.2), (4, 3, 3), order=2, serendipity=True),
], ids=["hexahedron20", "quad8"])
def test_fields_fit_f20_and_lines_hold_at_most_16_entries(tmp_path, mesh):
    path = tmp_path / "m.inp"
    mesh = mesh.translated(np.full(mesh.dim, 1.2345678901234567e-11))
    sm.write(mesh, path)
    text = path.read_text()
    for line in _data_lines(text):
        words = line.rstrip(",").split(",")
        assert len(words) <= 16, line
        assert all(len(w.strip()) <= 20 for w in words), line
    back = smio.read(path)
    np.testing.assert_allclose(back.points, mesh.points, rtol=5e-14, atol=0)
    np.testing.assert_array_equal(back.cells, mesh.cells)
    assert {k: v.tolist() for k, v in back.facet_sets.items()} == {
        k: v.tolist() for k, v in mesh.facet_sets.items()}
    assert set(back.node_sets) == set(mesh.node_sets) and "NALL" not in back.node_sets
    assert "EALL" not in back.cell_sets


def _listed(numbers) -> str:
    """An Abaqus data line list, plainly: 16 a line, joined by ", ", lines by ",\\n"."""
    words = [str(k) for k in numbers]
    return ",\n".join(", ".join(words[k:k + 16]) for k in range(0, len(words), 16)) + "\n"


def _written(mesh, path) -> str:
    """What stitchmesh's .inp of `mesh` holds, written out by plain Python formatting."""
    def coordinate(x):
        text = repr(float(x))
        return text if len(text) <= 20 else next(
            t for t in (f"{x:.{d}e}" for d in range(13, 0, -1)) if len(t) <= 20)

    lines = [f"*HEADING\n{mesh.name}\n** written by stitchmesh: {mesh.n} nodes, {mesh.m} "
             f"elements, space dimension {mesh.dim}\n*NODE\n"]
    lines += [f"{k}, {', '.join(map(coordinate, row))}\n"
              for k, row in enumerate(mesh.points.tolist(), start=1)]
    element = DEFAULT_ELEMENTS[(mesh.cell_type, mesh.dim, "stress")]
    lines.append(f"*NSET, NSET=NALL, GENERATE\n1, {mesh.n}, 1\n"
                 f"*ELEMENT, TYPE={element}, ELSET=EALL\n")
    lines += [_listed([k, *row]) for k, row in enumerate((mesh.cells + 1).tolist(), start=1)]
    for keyword, sets in (("NSET", mesh.node_sets), ("ELSET", mesh.cell_sets)):
        for name, members in sets.items():
            if members[-1] - members[0] == len(members) - 1 and len(members) > 16:
                lines.append(f"*{keyword}, {keyword}={name}, GENERATE\n"
                             f"{members[0] + 1}, {members[-1] + 1}, 1\n")
            else:
                lines.append(f"*{keyword}, {keyword}={name}\n" + _listed(members + 1))
    faces = abaqus_face_of_facet(mesh.cell_type)
    for name, rows in mesh.facet_sets.items():
        lines.append(f"*SURFACE, NAME={name}, TYPE=ELEMENT\n")
        lines += [f"{c + 1}, S{faces[f]}\n" for c, f in rows.tolist()]
    return "".join(lines)


@settings(max_examples=25, deadline=None)
@given(order=st.sampled_from([1, 2]), divisions=st.tuples(*[st.integers(1, 4)] * 3),
       scale=st.sampled_from([1.0, 1e-9, 3e17, 1 / 3]), seed=st.integers(0, 2**31))
def test_the_lines_are_those_of_plain_formatting(tmp_path_factory, order, divisions, scale,
                                                 seed):
    """Node, element, set and surface lines made by numpy: the text plain Python formatting
    writes (16 entries a line, the 20-character coordinates, -0.0 apart from 0.0), for
    sets of every size, scattered or ranges, and 21-entry hex20 rows."""
    rng = np.random.default_rng(seed)
    mesh = sm.box((1.0, 2.0, 0.5), divisions, origin=(0.0, 1.2345678901234567e-11, -0.25),
                  order=order, serendipity=order == 2)
    points = mesh.points * scale
    points[(points == 0) & (rng.random(points.shape) < 0.5)] = -0.0
    sizes = rng.integers(1, 40, size=6)
    mesh = sm.Mesh(points, mesh.cells, mesh.cell_type, name="box",
                   facet_sets=mesh.facet_sets).with_sets(
        node_sets={f"n{k}": np.unique(rng.integers(0, mesh.n, size=s))
                   for k, s in enumerate(sizes)} | {"range": np.arange(3, 3 + mesh.n // 2)},
        cell_sets={f"c{k}": np.unique(rng.integers(0, mesh.m, size=s))
                   for k, s in enumerate(sizes)})
    path = tmp_path_factory.mktemp("inp") / "m.inp"
    sm.write(mesh, path)
    assert path.read_text() == _written(mesh, path)


def test_element_names_and_defaults(tmp_path):
    quad8 = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2), order=2, serendipity=True)
    path = tmp_path / "q.inp"
    sm.write(quad8, path)
    assert "*ELEMENT, TYPE=CPS8, ELSET=EALL" in path.read_text()  # not a shell
    sm.write(quad8, path, plane="strain")
    assert "TYPE=CPE8," in path.read_text()
    sm.write(quad8, path, element_type="cpe8r")
    assert "TYPE=CPE8R," in path.read_text()
    assert smio.read(path).cell_type == "quad8"
    with pytest.raises(ValueError, match="element_type: expected one of .*'CPS8'.*got 'C3D8'"):
        sm.write(quad8, path, element_type="C3D8")
    with pytest.raises(ValueError, match="plane: expected 'stress' or 'strain', got 'shell'"):
        sm.write(quad8, path, plane="shell")
    with pytest.raises(ValueError, match="float_fmt: .*not an option of Abaqus files"):
        sm.write(quad8, path, float_fmt=".16e")
    with pytest.raises(ValueError, match="no element for 'hexahedron27'"):
        sm.write(sm.box(divisions=(1, 1, 1), order=2), tmp_path / "h.inp")
    assert all(ELEMENTS[name] == key[0] for key, name in DEFAULT_ELEMENTS.items())


def test_abaqus_face_numbers():
    # S1 = 1-2-3-4, S2 = 5-8-7-6, S3 = 1-5-6-2, S4 = 2-6-7-3, S5 = 3-7-8-4, S6 = 4-8-5-1
    assert abaqus_face_of_facet("hexahedron").tolist() == [1, 2, 3, 5, 6, 4]
    assert abaqus_face_of_facet("hexahedron20").tolist() == [1, 2, 3, 5, 6, 4]
    assert abaqus_face_of_facet("quad").tolist() == [1, 2, 3, 4]
    box = sm.box(divisions=(1, 1, 1))
    text_path = "S{}"
    assert text_path.format(abaqus_face_of_facet("hexahedron")[box.facet_sets["xmax"][0, 1]]) \
        == "S4"  # x = 1 is the face 2-6-7-3


def test_surfaces_are_element_faces(tmp_path):
    mesh = sm.box(divisions=(2, 1, 1))
    path = tmp_path / "b.inp"
    sm.write(mesh, path)
    text = path.read_text()
    block = re.search(r"\*SURFACE, NAME=zmax, TYPE=ELEMENT\n((?:\d+, S\d\n)+)", text).group(1)
    assert block.split("\n")[:2] == ["1, S2", "2, S2"]
    nodes = facet_nodes(mesh.cells, mesh.cell_type, mesh.facet_sets["zmax"])
    np.testing.assert_array_equal(np.unique(nodes), mesh.node_sets["zmax"])


def test_reads_files_of_other_tools(tmp_path):
    path = tmp_path / "other.inp"
    path.write_text("""*Heading
** from another tool
*Node
 10, 0., 0.
 20, 1., 0.
 30, 1., 1.
 40, 0., 1.
 50, 2., 0.
 60, 2., 1.
*Element, type=CPE4, elset=plate
 7, 10, 20, 30, 40
 8, 20, 50, 60, 30
*Element, type=T2D2
 100, 50, 60
*Nset, nset=corners
 10, 50
*Nset, nset=both
 corners, 60
*Elset, elset=second, generate
 8, 8, 1
*Elset, elset=edge
 100
*Surface, name=load, type=ELEMENT
 second, S2
""")
    mesh = smio.read(path)
    assert mesh.cell_type == "quad" and mesh.dim == 2 and mesh.m == 2
    np.testing.assert_array_equal(mesh.cells, [[0, 1, 2, 3], [1, 4, 5, 2]])
    assert mesh.node_sets["corners"].tolist() == [0, 4]
    assert mesh.node_sets["both"].tolist() == [0, 4, 5]
    assert mesh.node_sets["edge"].tolist() == [4, 5]  # an element set of helper elements
    assert mesh.cell_sets["plate"].tolist() == [0, 1] and mesh.cell_sets["second"].tolist() == [1]
    assert mesh.facet_sets["load"].tolist() == [[1, 1]]


@pytest.mark.parametrize("text, message", [
    ("*NODE\n1, 0, 0\n*ELEMENT, TYPE=C3D4\n1, 1, 1, 1, 1\n", "element type 'C3D4' is not one"),
    ("*NODE\n1, 0, x\n", r"bad data line '1, 0, x'"),
    ("*NODE\n1, 0, 0\n2, 1, 0\n*ELEMENT, TYPE=T2D2\n1, 1, 3\n", "undefined node 3"),
    ("*PART, NAME=a\n", r"\*PART: files with parts"),
    ("** nothing\n", r"no \*NODE or no \*ELEMENT"),
])
def test_bad_files_name_the_file_and_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.inp"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as caught:
        smio.read(path)
    assert caught.value.file == str(path)


_TWO_QUADS = ("*NODE\n1, 0, 0\n2, 1, 0\n3, 1, 1\n4, 0, 1\n5, 2, 0\n6, 2, 1\n"
              "*ELEMENT, TYPE=CPS4, ELSET=plate\n1, 1, 2, 3, 4\n2, 2, 5, 6, 3\n")


@pytest.mark.parametrize("target", ["7", "missing_elements"])
def test_a_surface_naming_an_element_that_does_not_exist_is_refused(tmp_path, target):
    path = tmp_path / "bad.inp"
    extra = "*ELSET, ELSET=missing_elements\n7\n" if not target.isdigit() else ""
    path.write_text(_TWO_QUADS + extra + f"*SURFACE, NAME=load, TYPE=ELEMENT\n{target}, S2\n")
    with pytest.raises(ValueError, match="surface 'load' refers to undefined element 7") as caught:
        smio.read(path)
    assert caught.value.file == str(path)


def test_the_generate_guard_counts_every_line_of_the_file(tmp_path, monkeypatch):
    """Many GENERATE lines each under the limit, together over it: refused before the
    memory is taken (the guard was per line)."""
    from stitchmesh.errors import ResourceError

    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", "1.5e8")
    lines = "".join(f"*NSET, NSET=s{k}, GENERATE\n1, 1000000, 1\n" for k in range(3))
    path = tmp_path / "many.inp"
    path.write_text(_TWO_QUADS + lines)
    with pytest.raises(ResourceError, match="3,000,000 numbers in all"):
        smio.read(path)


def test_a_meshio_written_file_with_boundary_helper_elements_is_read(tmp_path):
    """meshio writes quads as CAX4P and hexahedra as C3D8RH: the boundary quads of a hex
    mesh are helper elements, read as node (and facet) sets."""
    import meshio

    box = sm.box(divisions=(2, 2, 1))
    rows = box.facet_sets["zmin"]
    data = meshio.Mesh(box.points, [("hexahedron", box.cells),
                                    ("quad", facet_nodes(box.cells, "hexahedron", rows))],
                       cell_sets={"bottom": [np.array([], dtype=int), np.arange(len(rows))]})
    path = tmp_path / "meshio.inp"
    meshio.write(path, data, file_format="abaqus")
    assert "CAX4P" in path.read_text()
    mesh = smio.read(path)
    assert mesh.cell_type == "hexahedron" and mesh.m == box.m
    np.testing.assert_array_equal(mesh.cells, box.cells)
    assert mesh.node_sets["bottom"].tolist() == box.node_sets["zmin"].tolist()
