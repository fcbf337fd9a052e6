"""Tests of ``stitchmesh solve``."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
from cli_promise import allowed_delay, interrupt_stage
from plate_models import plate_toml

from stitchmesh.cli import main
from stitchmesh.cli.common import SOLVERS as CLI_SOLVERS
from stitchmesh.fem.solvers import SOLVERS
from stitchmesh.optional import available

MODEL = plate_toml(divisions=6)

KEYS = {"dofs", "half_bandwidth", "band_bytes", "solve_seconds", "max_displacement",
        "max_von_mises"}


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "plate.toml"
    path.write_text(MODEL)
    return path


def _solver(name):
    package = {"pardiso": "pypardiso", "amg": "pyamg"}.get(name)
    return pytest.param(name, marks=pytest.mark.skipif(
        package is not None and not available(package),  # absent, or does not import
        reason=f"{package} is not installed or does not import (pip install "
               f"'stitchmesh[solvers]')"))


@pytest.mark.parametrize("solver", [_solver(name) for name in SOLVERS])
def test_solve_json_report_and_result_file(model, tmp_path, capsys, solver):
    out = tmp_path / "result.vtu"
    assert main(["solve", str(model), "-o", str(out), "--json", "--solver", solver]) == 0
    report = json.loads(capsys.readouterr().out)
    assert KEYS <= set(report)
    assert report["requested"] == solver and report["renumbered"] is True
    assert report["solver"] == ("banded" if solver == "auto" else solver)
    assert bool(report["reason"]) == (solver == "auto")
    assert report["band_bytes"] == 8 * report["half_bandwidth"] * report["dofs"]
    data = meshio.read(out)
    assert {"displacement", "stress", "von_mises"} <= set(data.point_data)
    assert np.isclose(data.point_data["von_mises"].max(), report["max_von_mises"])
    assert np.isclose(np.linalg.norm(data.point_data["displacement"], axis=1).max(),
                      report["max_displacement"])


def test_solvers_and_numberings_agree(model, tmp_path, capsys):
    reports = {}
    for flags in ([], ["--solver", "sparse"], ["--no-renumber"]):
        out = tmp_path / "r.vtu"
        assert main(["solve", str(model), "-o", str(out), "--json", *flags]) == 0
        reports[" ".join(flags)] = json.loads(capsys.readouterr().out)
    values = [r["max_displacement"] for r in reports.values()]
    assert np.allclose(values, values[0], rtol=1e-10)
    assert reports["--no-renumber"]["renumbered"] is False
    assert reports[""]["half_bandwidth"] <= reports["--no-renumber"]["half_bandwidth"]


def test_text_report(model, tmp_path, capsys):
    out = tmp_path / "result.vtu"
    assert main(["solve", str(model), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "half bandwidth" in text and "max von Mises" in text and f"wrote {out}" in text
    assert "auto chose banded: the fastest estimate that fits in" in text


def test_the_cli_offers_every_solver():
    assert CLI_SOLVERS == SOLVERS


def test_a_missing_extra_is_bad_input_naming_it(model, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyamg", None)
    out = tmp_path / "result.vtu"
    assert main(["solve", str(model), "-o", str(out), "--solver", "amg"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'stitchmesh[solvers]'" in err
    assert not out.exists()


@pytest.mark.parametrize(("edit", "output", "message"), [
    (('set = "right"', 'set = "rigth"'), "r.vtu",
     "load[1].set: unknown node set 'rigth' (known: bottom, left, notch, right, top)"),
    (None, "r.msh", "results are written as .vtu"),
    (None, "missing/r.vtu", "does not exist"),
])
def test_errors_exit_2_with_one_line(model, tmp_path, capsys, edit, output, message):
    if edit:
        model.write_text(MODEL.replace(*edit))
    out = tmp_path / output
    assert main(["solve", str(model), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_singular_model_is_reported(model, tmp_path, capsys):
    model.write_text(MODEL.replace('set = "top"\nsymmetry = true', 'set = "top"\n'
                                   'components = ["x"]'))
    assert main(["solve", str(model), "-o", str(tmp_path / "r.vtu")]) == 2
    assert "rigid-body motion" in capsys.readouterr().err


def test_help_lists_solve(capsys):
    assert main(["--help"]) == 0
    assert "solve" in capsys.readouterr().out


def test_the_solve_example_runs_and_reports_the_stress_concentration(tmp_path, capsys):
    example = Path(__file__).parents[1] / "examples" / "plate_hole_tension.toml"
    assert main(["solve", str(example), "-o", str(tmp_path / "result.vtu"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert KEYS <= set(report)
    # a finite plate of width 5a: the peak is a little above Kirsch's 3 sigma
    assert 3.0 < report["max_von_mises"] / 100.0 < 3.5
    # the figures examples/README.md and README.md show are the ones solve prints
    root = Path(__file__).parents[1]
    shown = re.search(r"`max_von_mises` ≈ ([\d.]+) MPa, ([\d.]+) times",
                      (root / "examples" / "README.md").read_text(encoding="utf-8"))
    assert float(shown[1]) == round(report["max_von_mises"], 1)
    assert float(shown[2]) == round(report["max_von_mises"] / 100.0, 1)
    assert f"peak von Mises {shown[2]} ×" in (root / "README.md").read_text(encoding="utf-8")


# -- signals ----------------------------------------------------------------------------
BOX = """\
[model]
name = "bar"

[[subarea]]
shape = "box"
size = [4.0, 1.0, 1.0]
divisions = [{nx}, {ny}, {ny}]

[material]
E = 1000.0
nu = 0.3

[[support]]
set = "xmin"

[[load]]
type = "traction"
set = "xmax"
value = [0.0, 0.0, -1.0]
"""

STAGES = {"assemble": ("stitchmesh.fem.analysis", "assemble_system"),
          "solve": ("stitchmesh.fem.analysis", "solve_system"),
          "recover": ("stitchmesh.fem.analysis", "nodal_stresses"),
          "write": ("stitchmesh.fem.output", "write_solution")}


def _interrupt_delay(tmp_path, stage: str, solver: str, signum, divisions=(30, 10),
                     wait: float = 0.1) -> tuple[int, float, str]:
    """Run ``stitchmesh solve`` on a box, send `signum` `wait` seconds after `stage`
    begins: the exit status, the seconds from the signal to the exit, and stderr."""
    model = tmp_path / "box.toml"
    model.write_text(BOX.format(nx=divisions[0], ny=divisions[1]))
    return interrupt_stage(tmp_path, STAGES, stage, ["solve", model, "-o", tmp_path / "r.vtu",
                                                     "--solver", solver], signum, wait)


@pytest.mark.parametrize(("stage", "solver", "signame"), [
    ("assemble", "banded", "SIGINT"),
    ("solve", "banded", "SIGINT"),
    ("solve", "sparse", "SIGTERM"),
    ("recover", "sparse", "SIGINT"),
    ("write", "sparse", "SIGTERM"),
])
def test_a_signal_during_a_solve_is_acted_on_within_a_second(tmp_path, stage, solver,
                                                             signame):
    import signal

    signum = getattr(signal, signame)
    status, delay, err = _interrupt_delay(tmp_path, stage, solver, signum)
    assert status == 128 + signum, err
    assert err == f"stitchmesh solve: interrupted ({signame})\n"
    assert delay < allowed_delay(), f"{delay:.2f} s from {signame} to the exit"
    left = sorted(p.name for p in tmp_path.iterdir())
    if stage == "write" and "r.vtu" in left:  # from a write the harness repeated: whole
        import stitchmesh as sm

        assert sm.read(tmp_path / "r.vtu").n > 0
        left.remove("r.vtu")
    assert left == ["box.toml", "harness.py"]


@pytest.mark.slow
@pytest.mark.parametrize(("stage", "solver"), [
    ("solve", "banded"), ("solve", "amg"), ("write", "banded")])
def test_a_signal_during_a_large_solve_is_acted_on_within_a_second(tmp_path, stage, solver):
    import signal

    if solver == "amg" and not available("pyamg"):
        pytest.skip("pyamg is not installed")
    status, delay, err = _interrupt_delay(tmp_path, stage, solver, signal.SIGINT, (60, 16),
                                          wait=0.5)
    assert status == 130, err
    assert delay < allowed_delay(), f"{delay:.2f} s from SIGINT to the exit"


def test_solve_json_reports_seconds_and_peak_memory_per_stage(model, tmp_path, capsys):
    assert main(["-q", "solve", str(model), "-o", str(tmp_path / "r.vtu"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    stages = report["stages"]
    assert list(stages) == ["build", "renumber", "assemble", "solve", "recover", "write"]
    for name, row in stages.items():
        assert set(row) == {"seconds", "peak_bytes", "added_bytes"}, name
        assert 0.0 <= row["seconds"] < 600 and row["peak_bytes"] >= row["added_bytes"] >= 0
    assert all(row["peak_bytes"] > 10e6 for row in stages.values())  # a Python process
    assert isinstance(report["stage_peaks_own"], bool)
    assert main(["-q", "solve", str(model), "-o", str(tmp_path / "r.vtu"), "--json",
                 "--no-renumber"]) == 0
    assert "renumber" not in json.loads(capsys.readouterr().out)["stages"]


@pytest.mark.parametrize("command", ["solve", "converge"])
def test_order_options_make_the_whole_model_quadratic(tmp_path, command):
    from cli_promise import run_cli

    model = Path(__file__).parents[1] / "examples" / "plate_hole_tension.toml"
    if command == "solve":
        out = tmp_path / "r.vtu"
        status, _, err = run_cli("solve", model, "-o", out, "--order", "2", "--serendipity",
                                 "--json")
        assert status == 0, err
        assert {block.type for block in meshio.read(out).cells} == {"quad8"}
    else:
        status, text, err = run_cli("converge", model, "--levels", "1", "2", "--order", "2",
                                    "--json")
        assert status == 0, err
        _, linear, _ = run_cli("converge", model, "--levels", "1", "2", "--json")
        nodes = [level["n"] for level in json.loads(text)["levels"]]
        assert all(q > n for q, n in zip(nodes, [level["n"] for level in
                                                 json.loads(linear)["levels"]], strict=True))
    output = ["-o", tmp_path / "x.vtu"] if command == "solve" else []
    status, _, err = run_cli(command, model, *output, "--serendipity")
    assert status == 2 and err.count("\n") == 1
    assert "--serendipity: needs --order 2" in err
