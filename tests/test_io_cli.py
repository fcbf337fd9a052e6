"""The command line writes every file variant the library writes, and the real clients read
them: ``--format gmsh22|gmsh41`` and ``--ascii`` (Gmsh), ``--hdf5`` (XDMF with HDF5)."""

from pathlib import Path

import numpy as np
import pytest
from cli_promise import assert_clean_error, blocked, run_main
from gmsh_client import opened_in_gmsh

import stitchmesh.io as smio

EXAMPLES = Path(__file__).parents[1] / "examples"
PLATE = EXAMPLES / "plate_hole_tension.toml"


def _gmsh_counts(path):
    """(nodes, 2D elements) as the gmsh package reads the file."""
    with opened_in_gmsh(path) as gmsh:
        tags, _, _ = gmsh.model.mesh.getNodes()
        _, elements, _ = gmsh.model.mesh.getElements(2)
        return len(tags), sum(len(e) for e in elements)


@pytest.mark.parametrize(("flags", "head"), [
    ([], b"$MeshFormat\n4.1 1 8\n"),
    (["--format", "gmsh41"], b"$MeshFormat\n4.1 1 8\n"),
    (["--format", "gmsh22"], b"$MeshFormat\n2.2 1 8\n"),
    (["--ascii"], b"$MeshFormat\n4.1 0 8\n"),
    (["--format", "gmsh22", "--ascii"], b"$MeshFormat\n2.2 0 8\n"),
], ids=["default", "gmsh41", "gmsh22", "ascii", "gmsh22-ascii"])
def test_build_writes_each_gmsh_variant_and_gmsh_reads_it(tmp_path, flags, head):
    out = tmp_path / "plate.msh"
    status, _, err = run_main("build", PLATE, "-o", out, "--quiet", *flags)
    assert status == 0, err
    assert out.read_bytes().startswith(head)
    mesh = smio.read(out)
    assert _gmsh_counts(out) == (mesh.n, mesh.m)
    assert mesh.cell_type == "quad" and mesh.n == 153


def _h5_datasets(path):
    h5py = pytest.importorskip("h5py")
    found = {}

    def visit(name, item):  # returns None: visititems goes on
        if isinstance(item, h5py.Dataset):
            found[name] = item.shape

    with h5py.File(path) as f:
        f.visititems(visit)
    return found


def test_build_hdf5_writes_xdmf_and_h5_that_meshio_and_h5py_read(tmp_path):
    import meshio

    out = tmp_path / "plate.xdmf"
    status, _, err = run_main("build", PLATE, "-o", out, "--quiet", "--hdf5")
    assert status == 0, err
    shapes = _h5_datasets(tmp_path / "plate.h5")
    assert (153, 2) in shapes.values() and (128, 4) in shapes.values()
    assert "plate.h5:" in out.read_text()
    data = meshio.read(out)
    assert len(data.points) == 153 and len(data.cells[0].data) == 128
    back = smio.read(out)
    assert back.n == 153 and set(back.facet_sets) == {"bottom", "right", "notch", "left",
                                                      "top"}


@pytest.mark.parametrize("command", ["build", "solve", "partition"])
def test_xdmf_needs_h5py_only_for_hdf5_heavy_data(tmp_path, monkeypatch, command):
    """Without h5py, inline XDMF is written; ``--hdf5`` exits 2 naming the pip command,
    before any work, with nothing on disk."""
    if command == "partition":
        pytest.importorskip("pymetis")
    blocked(monkeypatch, "h5py")
    out = tmp_path / "out.xdmf"
    extra = ["-n", "2"] if command == "partition" else []
    status, _, err = run_main(command, PLATE, "-o", out, "--quiet", *extra, "--hdf5")
    assert_clean_error(status, err, match=r"needs h5py: pip install")
    assert list(tmp_path.iterdir()) == []
    status, _, err = run_main(command, PLATE, "-o", out, "--quiet", *extra)
    assert status == 0, err
    assert smio.read(out).n > 0


def test_solve_hdf5_results_are_read_by_meshio_and_h5py(tmp_path):
    import meshio

    out = tmp_path / "r.xdmf"
    status, _, err = run_main("solve", PLATE, "-o", out, "--quiet", "--hdf5")
    assert status == 0, err
    assert (153, 6) in _h5_datasets(tmp_path / "r.h5").values()  # the stress
    data = meshio.read(out)
    np.testing.assert_array_equal(data.point_data["stress_xy"], data.point_data["stress"][:, 3])


def test_partition_writes_ascii_msh_and_hdf5_xdmf(tmp_path):
    pytest.importorskip("pymetis")
    status, _, err = run_main("partition", PLATE, "-n", "2", "-o", tmp_path / "p.msh",
                              "--ascii", "--quiet")
    assert status == 0, err
    assert (tmp_path / "p.msh").read_bytes().startswith(b"$MeshFormat\n4.1 0 8\n")
    assert _gmsh_counts(tmp_path / "p.msh") == (153, 128)
    status, _, err = run_main("partition", PLATE, "-n", "2", "-o", tmp_path / "p.xdmf",
                              "--hdf5", "--quiet")
    assert status == 0, err
    assert (128,) in _h5_datasets(tmp_path / "p.h5").values()  # the partition array


@pytest.mark.parametrize(("command", "out", "flags", "message"), [
    ("build", "m.vtu", ["--format", "gmsh22"], "--format applies to Gmsh files (.msh) only"),
    ("build", "m.inp", ["--ascii"], "--ascii applies to Gmsh files (.msh) only"),
    ("build", "m.msh", ["--hdf5"], "--hdf5 applies to XDMF files"),
    ("solve", "r.vtu", ["--hdf5"], "--hdf5 applies to XDMF files"),
    ("partition", "p.msh", ["--format", "gmsh22"], "MSH 2.2 has no partitioned entities"),
    ("partition", "p.vtu", ["--ascii"], "--ascii applies to Gmsh files (.msh) only"),
])
def test_options_for_another_format_are_refused_before_any_work(tmp_path, command, out, flags,
                                                                 message):
    extra = ["-n", "2"] if command == "partition" else []
    status, _, err = run_main(command, PLATE, *extra, "-o", tmp_path / out, *flags)
    assert_clean_error(status, err, match=message)
    assert list(tmp_path.iterdir()) == []
