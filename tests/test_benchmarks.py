"""The benchmark scripts run (on small sizes), so that a refactoring cannot break them unseen."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"


def run(script, *args, timeout=600):
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), *args], capture_output=True,
                          text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_stitch_benchmark_on_small_boxes():
    data = json.loads(run("stitch.py", "--divisions", "6", "--repeat", "1", "--json"))
    assert data["expected_nodes"] == 2 * 7**3 - 7**2
    ours = data["rows"][0]
    assert ours["tool"] == "stitchmesh.stitch" and ours["same_node_count"]
    for row in data["rows"][1:]:  # peers that are installed give the same count
        assert row["seconds"] is None or row["same_node_count"]


@pytest.mark.slow
def test_renumber_benchmark_with_a_small_large_case():
    out = run("renumber.py", "--large", "--large-size", "12", "--skip-choices")
    assert "Worse than RCM on: none" in out


def test_renumber_benchmark_on_small_tube_sheets(tmp_path):
    report = tmp_path / "tubes.json"
    out = run("renumber.py", "--only-tubesheets", "--tube-sizes", "2:2", "3:2", "--repeat", "1",
              "--json", str(report))
    assert "## (f) Tube sheets" in out and "load average" in out
    rows = json.loads(report.read_text())["tubesheets"]
    assert [(row["dim"], row["count"]) for row in rows] == [(2, 2), (3, 2)]
    for row in rows:
        assert row["bw_ours"] <= row["bw_rcm"] and row["ratio"] > 0


def test_solver_benchmark_on_small_rows():
    data = json.loads(run("solve.py", "--rows", "box:3", "plate:4", "--repeat", "1", "--json"))
    assert data["threads"]["OPENBLAS_NUM_THREADS"] == data["threads"]["MKL_NUM_THREADS"] == "1"
    for row in data["rows"]:
        assert {"banded", "sparse", "auto"} <= set(row["solvers"])
        assert row["auto_choice"] == "banded" and row["auto_ratio"] > 0
        for name, item in row["solvers"].items():
            assert item["peak_bytes"] >= 0 and item["seconds"] > 0
            assert name == "banded" or item["difference_to_banded"] < 1e-7


@pytest.mark.slow
def test_solve_and_validate_benchmarks():
    assert "banded" in run("solve.py", "--numberings", "--size", "3", "3", "2", "--repeat", "1")
    rows = json.loads(run("validate.py", "--json"))
    assert all({"case", "computed", "reference", "relative_error"} <= set(r) for r in rows)


def test_recovery_benchmark_on_small_meshes():
    rows = json.loads(run("recovery.py", "--size", "20", "--repeat", "1", "--json"))
    assert [r["cell_type"] for r in rows] == ["quad", "hexahedron", "hexahedron27"]
    assert all(r["spr_seconds"] > 0 and r["ratio"] > 0 for r in rows)


@pytest.mark.slow
def test_compose_benchmark_on_small_grids():
    for dim in ("2", "3"):
        data = json.loads(run("compose.py", "--dim", dim, "--sizes", "8", "27", "--repeat", "1",
                              "--json"))
        for row in data["rows"]:
            assert row["stitchmesh_nodes"] == row["nodes"]
            assert row["pyvista"] is None or row["pyvista_nodes"] == row["nodes"]
            assert row["gmsh"] is None or row["gmsh_nodes"] == row["nodes"]
        assert data["exponent_stitchmesh"] is not None


@pytest.mark.slow
def test_conformity_benchmark_runs():
    rows = json.loads(run("conformity.py", "--repeat", "1", "--json"))
    assert all(row["conforming"] for row in rows)


@pytest.mark.parametrize("lattice", ["square", "staggered"])
def test_tubesheet_benchmark_makes_the_same_mesh_as_gmsh(tmp_path, lattice):
    pytest.importorskip("gmsh", reason="the tube sheet's peer is a Gmsh script")
    out = tmp_path / "rows.json"
    run("tubesheet.py", "--dim", "2", "3", "--sizes", "2", "--repeat", "1", "--formats", ".vtu",
        "--default-max", "0", "--lattice", lattice, "--json", str(out))
    rows = json.loads(out.read_text())
    assert [row["dim"] for row in rows] == [2, 3]
    for row in rows:
        assert (row["n"], row["m"]) == (row["gmsh_n"], row["gmsh_m"])
        assert row["tools"]["gmsh"][0] > 0 and row["tools"]["stitchmesh .vtu"][0] > 0
