"""Hostile files and paths: every reader error is an InputError naming the file, every
writer error names its target, and 1D, 2D and 3D points go through every format."""

import os
import stat

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stitchmesh as sm
import stitchmesh.io as smio
from stitchmesh.errors import InputError, MeshFileError, OutputPathError

SUFFIXES = [".vtu", ".msh", ".inp", ".xdmf"]


@pytest.mark.parametrize("suffix", SUFFIXES)
@pytest.mark.parametrize("kind", ["directory", "fifo", "device"])
def test_a_path_that_is_no_regular_file_says_what_it_is(tmp_path, suffix, kind):
    path = tmp_path / f"mesh{suffix}"
    if kind == "directory":
        path.mkdir()
        what = "a directory"
    elif kind == "fifo":
        os.mkfifo(path)  # opening it would block: it must be refused before
        what = "a FIFO"
    else:
        if not stat.S_ISCHR(os.stat("/dev/zero").st_mode):
            pytest.skip("no /dev/zero")
        path.symlink_to("/dev/zero")
        what = "a character device"
    with pytest.raises(MeshFileError, match=f"it is {what}") as caught:
        smio.read(path)
    assert caught.value.file == str(path)


def _written(tmp_path, suffix, **options):
    mesh = sm.box(divisions=(2, 2, 1)).with_sets(node_sets={"a": [0, 1, 2]})
    path = tmp_path / f"mesh{suffix}"
    smio.write(mesh, path, **options)
    return path


def test_an_xdmf_whose_heavy_data_is_not_hdf5(tmp_path):
    pytest.importorskip("h5py")
    path = _written(tmp_path, ".xdmf", data_format="HDF")
    (tmp_path / "mesh.h5").write_bytes(b"not an HDF5 file\n")
    with pytest.raises(MeshFileError, match="cannot read it as XDMF") as caught:
        smio.read(path)
    assert caught.value.file == str(path)


def test_xdmf_data_that_does_not_match_its_dimensions_or_is_missing(tmp_path):
    """Our XDMF reader: inline data cut short and a missing HDF5 data set are input errors
    naming the file."""
    path = _written(tmp_path, ".xdmf")
    text = path.read_text()
    cut = text.replace("\n</DataItem>", "</DataItem>", 1)
    first, rest = cut.split("</DataItem>", 1)
    path.write_text(first.rsplit("\n", 2)[0] + "</DataItem>" + rest)
    with pytest.raises(MeshFileError, match="holds .* numbers") as caught:
        smio.read(path)
    assert caught.value.file == str(path)
    pytest.importorskip("h5py")
    path = _written(tmp_path, ".xdmf", data_format="HDF")
    path.write_text(path.read_text().replace("mesh.h5:/data0", "mesh.h5:/nothing"))
    with pytest.raises(MeshFileError, match="cannot read it as XDMF") as caught:
        smio.read(path)
    assert caught.value.file == str(path)


def test_a_junk_file_gives_a_reason(tmp_path):
    path = tmp_path / "junk.vtu"
    path.write_text("junk\n")
    with pytest.raises(MeshFileError) as caught:
        smio.read(path)
    assert not str(caught.value).rstrip().endswith(":")
    assert "without a reason" in str(caught.value)


@pytest.mark.parametrize(("suffix", "options"), [(".vtu", {}), (".msh", {}),
                                                  (".msh", {"binary": False}),
                                                  (".msh", {"file_format": "gmsh22"}),
                                                  (".inp", {}), (".xdmf", {})])
@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fraction=st.floats(0.0, 0.999))
def test_a_truncated_file_is_an_input_error_naming_the_file(tmp_path, suffix, options, fraction):
    if suffix == ".xdmf":
        pytest.importorskip("h5py")
    path = _written(tmp_path, suffix, **options)
    data = path.read_bytes()
    path.write_bytes(data[:int(fraction * len(data))])
    try:
        mesh = smio.read(path)
    except InputError as error:
        assert error.file == str(path) or str(path) in str(error), error
    else:  # what is left may still be a valid file (a cut after the last section)
        assert isinstance(mesh, sm.Mesh)


def test_an_unwritable_target_is_named_not_its_temporary_file(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root may write into any directory")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        with pytest.raises(OutputPathError) as caught:
            smio.write(sm.box(), locked / "m.vtu")
    finally:
        locked.chmod(0o755)
    assert caught.value.file == str(locked / "m.vtu")
    assert ".tmp" not in str(caught.value)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_lines_on_the_x_axis_from_another_tool_are_1d_and_go_through_every_writer(tmp_path,
                                                                                 suffix):
    """A VTU of lines along x written by meshio reads back with 1D points; every writer
    takes them and the mesh reads back the same."""
    meshio = pytest.importorskip("meshio")
    if suffix == ".xdmf":
        pytest.importorskip("h5py")
    points = np.column_stack([np.linspace(0.0, 3.0, 7), np.zeros(7), np.zeros(7)])
    meshio.write(tmp_path / "lines.vtu", meshio.Mesh(points, [("line", np.column_stack(
        [np.arange(6), np.arange(1, 7)]))]))
    mesh = smio.read(tmp_path / "lines.vtu")
    assert mesh.points.shape == (7, 1) and mesh.dim == 1
    smio.write(mesh, tmp_path / f"out{suffix}")
    back = smio.read(tmp_path / f"out{suffix}")
    np.testing.assert_array_equal(back.points, mesh.points)
    np.testing.assert_array_equal(back.cells, mesh.cells)


def _array_text(blocks: list[bytes], block_size: int, last_size: int) -> str:
    """The text of a compressed VTU data array: its header and `blocks` in base64."""
    import base64
    import struct

    header = struct.pack(f"<{3 + len(blocks)}I", len(blocks), block_size, last_size,
                         *map(len, blocks))
    return (base64.b64encode(header) + base64.b64encode(b"".join(blocks))).decode()


@pytest.mark.parametrize("damage", ["raw size", "block count", "bad block", "bad header",
                                    "short data"])
def test_a_vtu_set_array_that_does_not_hold_its_header_is_refused_naming_the_file(
        tmp_path, damage):
    """Our own VTU reader decodes the set arrays in bulk: a set array whose blocks are not
    what its header says (or not zlib at all) is a MeshFileError naming the file, never a
    set with members beyond the mesh or a traceback."""
    import re
    import zlib

    mesh = sm.line([0.0], [1.0], 40_000).with_sets(cell_sets={"a": [3], "b": [5]})
    path = tmp_path / "m.vtu"
    smio.write(mesh, path)
    good = zlib.compress(bytes(32768))
    text = {"raw size": _array_text([good, zlib.compress(bytes(9000))], 32768, 7000),
            "block count": _array_text([good, good, good], 32768, 32768),
            "bad block": _array_text([good, b"not zlib"], 32768, 7232),
            "bad header": "AAAA",
            "short data": _array_text([good, good], 32768, 7232)[:-12]}[damage]
    content = path.read_text()
    content, replaced = re.subn(r'(Name="set:b" format="binary">)[^<]*', lambda found:
                                found.group(1) + "\n" + text + "\n", content)
    assert replaced == 1
    path.write_text(content)
    with pytest.raises(MeshFileError) as caught:
        smio.read(path)
    assert caught.value.file == str(path)
