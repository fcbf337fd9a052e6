"""Tests of ``stitchmesh partition`` (run through ``stitchmesh.cli.main``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_promise import assert_clean_error, hidden_files, run_main

import stitchmesh as sm
from stitchmesh.optional import available

needs_metis = pytest.mark.skipif(not available("pymetis"), reason="pymetis is not installed "
                                 "(pip install 'stitchmesh[partition]')")
EXAMPLES = Path(__file__).parents[1] / "examples"
MODEL = EXAMPLES / "paper_example2.toml"


@needs_metis
def test_model_to_gmsh_with_the_text_report(tmp_path):
    gmsh = pytest.importorskip("gmsh")
    out = tmp_path / "parts.msh"
    status, stdout, stderr = run_main("partition", MODEL, "-n", 4, "-o", out, "--ghosts")
    assert status == 0, stderr
    assert "n = 1307 nodes, m = 880 elements" in stdout
    assert "4 parts (metis" in stdout and "edge cut" in stdout and "imbalance" in stdout
    assert stdout.count("\n   ") >= 4 and f"wrote {out}" in stdout
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(out))
        assert gmsh.model.getNumberOfPartitions() == 4
        kinds = [gmsh.model.getType(d, t) for d, t in gmsh.model.getEntities(3)]
        assert kinds.count("Ghost volume") == 4
    finally:
        gmsh.finalize()


@needs_metis
def test_json_report(tmp_path):
    out = tmp_path / "parts.vtu"
    status, stdout, stderr = run_main("partition", MODEL, "-n", 3, "-o", out, "--json",
                                      "--tries", 2)
    assert status == 0, stderr
    report = json.loads(stdout)
    assert report["k"] == 3 and report["m"] == 880 and report["output"] == str(out)
    assert report["method"].endswith(("seed 1", "seed 2"))
    assert report["imbalance"] <= 0.03 and report["edge_cut"] > 0
    assert [row["part"] for row in report["parts"]] == [1, 2, 3]
    assert sum(row["cells"] for row in report["parts"]) == 880
    for row in report["parts"]:
        assert row["interior"] + row["interface"] == row["nodes"]
        assert {"bandwidth", "interior_bandwidth", "frontal_bandwidth", "components"} <= set(row)
    assert report["interface_first"] == sum(row["interior"] for row in report["parts"])


@needs_metis
def test_mesh_file_to_vtu_and_set_on_a_model(tmp_path):
    import meshio

    source = tmp_path / "plate.vtu"
    sm.write(sm.quadrilateral([(0, 0), (4, 0), (4, 2), (0, 2)], (8, 4)), source)
    out = tmp_path / "parts.vtu"
    status, _, stderr = run_main("partition", source, "-n", 2, "-o", out)
    assert status == 0, stderr
    parts = np.asarray(meshio.read(out).cell_data["partition"][0])
    assert sorted(np.unique(parts)) == [1, 2] and len(parts) == 32
    holes = EXAMPLES / "plate_with_holes.toml"
    status, stdout, stderr = run_main("partition", holes, "-n", 2, "-o", tmp_path / "p.xdmf",
                                      "--set", "n=3", "--json")
    assert status == 0, stderr
    assert json.loads(stdout)["m"] < 624  # the model's 624 cells with n = 6
    status, _, stderr = run_main("partition", holes, "-n", 2, "-o", tmp_path / "q.xdmf",
                                 "--set", "hole_d=0.3")
    assert_clean_error(status, stderr, match="hole_d")
    assert not (tmp_path / "q.xdmf").exists()


@needs_metis
@pytest.mark.parametrize(("args", "match"), [
    (["-n", "0"], "-n: expected a positive number of parts"),
    (["-n", "-3"], "-n: expected a positive number of parts"),
    (["-n", "881"], "at most the number of cells, 880"),
    (["-n", "2", "--tries", "0"], "--tries: expected a positive integer"),
])
def test_bad_k_exits_2_and_writes_nothing(tmp_path, args, match):
    out = tmp_path / "parts.msh"
    status, _stdout, stderr = run_main("partition", MODEL, *args, "-o", out)
    assert_clean_error(status, stderr, match=match)
    assert not out.exists() and not hidden_files(tmp_path)


@needs_metis
def test_bad_inputs_and_outputs_exit_2(tmp_path):
    garbage = tmp_path / "garbage.msh"
    garbage.write_text("$MeshFormat\nthis is not a mesh\n")
    cases = [
        ([garbage, "-n", 2, "-o", tmp_path / "a.msh"], "garbage.msh"),
        ([tmp_path / "missing.vtu", "-n", 2, "-o", tmp_path / "b.msh"], "no such file"),
        ([MODEL, "-n", 2, "-o", tmp_path / "c.inp"], "expected a .msh, .vtu or .xdmf file"),
        ([MODEL, "-n", 2, "-o", tmp_path / "nowhere" / "d.msh"], "does not exist"),
        ([MODEL, "-n", 2, "-o", MODEL.with_suffix(".msh").parent], "expected a .msh"),
        ([garbage, "-n", 2, "-o", garbage], "garbage.msh"),
        ([tmp_path / "x.vtu", "-n", 2, "-o", tmp_path / "e.vtu", "--set", "a=1"], "--set"),
        ([MODEL, "-n", 2, "-o", tmp_path / "f.vtu", "--ghosts"], "--ghosts applies to Gmsh"),
        ([MODEL, "-n", 2, "-o", tmp_path / "g.xdmf", "--ascii"], "--ascii applies to Gmsh"),
    ]
    for args, match in cases:
        status, _, stderr = run_main("partition", *args)
        assert_clean_error(status, stderr, match=match)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["garbage.msh"]
    assert garbage.read_text() == "$MeshFormat\nthis is not a mesh\n"


def test_missing_pymetis_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pymetis", None)
    status, _, stderr = run_main("partition", MODEL, "-n", 2, "-o", tmp_path / "p.msh")
    # a missing optional package is bad input (exit 2), as for the solvers and the sweep
    assert_clean_error(status, stderr, match="pip install 'stitchmesh[partition]'", code=2)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("tries", ["101", "100000000"])
def test_tries_are_bounded_up_front(tmp_path, tries):
    """Refused at once (before pymetis is asked for, before the mesh is read)."""
    out = tmp_path / "parts.msh"
    status, _, stderr = run_main("partition", MODEL, "-n", 2, "-o", out, "--tries", tries)
    assert_clean_error(status, stderr, match=f"--tries: {tries} METIS runs of each algorithm "
                                             "asked for; at most 100")
    assert not list(tmp_path.iterdir())


def test_missing_input_is_named_before_missing_pymetis(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pymetis", None)
    status, _, stderr = run_main("partition", tmp_path / "missing.vtu", "-n", 2, "-o",
                                 tmp_path / "p.msh")
    assert_clean_error(status, stderr, match="missing.vtu': no such file")


@needs_metis
@pytest.mark.parametrize("suffix", [".msh", ".vtu"])
def test_meshes_of_1d_points_are_partitioned(tmp_path, suffix):
    """Bars on the x axis with (n, 1) points, from a mesh file and from a model file."""
    cells = np.c_[np.arange(12), np.arange(1, 13)]
    source = tmp_path / "bars.vtu"
    sm.write(sm.Mesh(np.linspace(0.0, 3.0, 13)[:, None], cells, "line"), source)
    model = tmp_path / "bars.toml"
    model.write_text('[[subarea]]\nshape = "line"\nstart = [0.0]\nend = [3.0]\n'
                     'divisions = 12\n')
    for given in (source, model):
        out = tmp_path / f"{given.stem}-parts{suffix}"
        status, stdout, stderr = run_main("partition", given, "-n", 3, "-o", out, "--json")
        assert status == 0, stderr
        report = json.loads(stdout)
        assert (report["n"], report["m"], report["k"], report["edge_cut"]) == (13, 12, 3, 2)
        back = sm.read(out)
        assert back.points.shape == (13, 1) and back.m == 12
