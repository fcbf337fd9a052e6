"""``stitchmesh converge`` end to end: table, JSON, plot; bad input exits 2 with one line."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from stitchmesh.cli import main
from stitchmesh.cli.converge import main as converge_main

MODEL = str(Path(__file__).parent.parent / "examples" / "plate_hole_tension.toml")


def test_converge_prints_the_table_order_and_extrapolation(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    plot = tmp_path / "plot.png"
    assert main(["-q", "converge", MODEL, "--quantity", "max_von_mises", "-o", str(plot),
                 "--solver", "sparse"]) == 0
    out = capsys.readouterr().out
    assert "| refine | nodes | elements | DOFs | value | change | ZZ estimate | seconds |" in out
    assert "| 4 | 2145 | 2048 | 4224 |" in out
    assert "observed order" in out and "extrapolated" in out and "stopped: levels" in out
    assert plot.stat().st_size > 1000 and plot.read_bytes()[:4] == b"\x89PNG"


def test_converge_json_for_scripts(capsys):
    assert converge_main([MODEL, "--quantity", "reaction:left:x", "--levels", "1", "2",
                          "--solver", "sparse", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["quantity"] == "reaction:left:x"
    assert [lv["refine"] for lv in report["levels"]] == [1, 2]
    # the reaction on the symmetry plane balances the remote tension: 100 MPa x 5 x 10 mm
    assert report["levels"][1]["value"] == pytest.approx(-5000.0, rel=1e-9)
    assert report["order"] is None and report["note"] == "two levels"
    assert report["extrapolated"] is None  # nothing was extrapolated from two levels
    assert report["finest"] == report["levels"][1]["value"]
    assert report["plot"] is None


@pytest.mark.parametrize(("args", "message"), [
    (["--quantity", "max_vonmises"], "quantity: expected one of max_von_mises"),
    (["--quantity", "stress:hole"], "quantity: unknown node set 'hole' (known: "),
    (["--quantity", "max_temperature"], "not a quantity of a elasticity problem"),
    (["--levels", "2", "1"], "levels: expected increasing positive integers"),
    (["--levels", "1", "3"], "levels: expected refine factors each twice the one before"),
    (["--levels", "1", "2", "8"], "levels: expected refine factors each twice the one before"),
    (["-o", "plot.txt"], "the plot is written as .png, .svg, .pdf"),
    (["--tolerance", "0"], "tolerance: expected a number in (0, 1)"),
])
def test_converge_bad_input_exits_2_with_one_line(tmp_path, capsys, monkeypatch, args,
                                                  message):
    monkeypatch.chdir(tmp_path)
    levels = [] if "--levels" in args else ["--levels", "1"]  # one cheap solve at most
    assert main(["-q", "converge", MODEL, *args, *levels]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and message in captured.err, captured.err
    assert captured.err.startswith("stitchmesh converge: error: ")
    assert list(tmp_path.iterdir()) == []  # nothing left on disk


def test_converge_plot_flag_names_the_file_after_the_model(tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    assert main(["-q", "converge", MODEL, "--levels", "1", "2", "--plot"]) == 0
    assert (tmp_path / "plate_hole_tension-convergence.png").is_file()
    assert "wrote plate_hole_tension-convergence.png" in capsys.readouterr().out


def test_converge_missing_model_exits_2(tmp_path, capsys):
    assert main(["-q", "converge", str(tmp_path / "none.toml")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_converge_takes_the_solvers_and_parameters_of_solve(capsys):
    from stitchmesh.cli.converge import SOLVERS as CLI_SOLVERS
    from stitchmesh.fem.solvers import SOLVERS

    assert CLI_SOLVERS == SOLVERS
    assert main(["-q", "converge", MODEL, "--levels", "1", "--set", "nope=1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope" in err


def test_converge_plot_without_matplotlib_fails_before_the_solves(tmp_path, capsys,
                                                                  monkeypatch):
    import stitchmesh.fem.convergence as convergence

    def no_solves(*args, **kwargs):
        raise AssertionError("solved before checking for matplotlib")

    monkeypatch.setattr(convergence, "model_study", no_solves)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    plot = tmp_path / "plot.png"
    assert main(["-q", "converge", MODEL, "-o", str(plot)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'stitchmesh[plot]'" in err, err
    assert not plot.exists()
