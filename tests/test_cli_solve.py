"""Tests of ``stitchmesh solve``."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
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
