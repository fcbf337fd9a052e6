"""SIGINT and SIGTERM during every long stage of ``stitchmesh build`` are acted on within a
second (exit 128 + the signal, one line, nothing written), on a body where each stage takes
more than 0.3 s; at about a million cells in the slow suite.

The stages of ``solve`` (assembly, solve, recovery, write) have theirs in test_cli_solve.
"""

from __future__ import annotations

import signal

import pytest
from cli_promise import allowed_delay, interrupt_stage

# 256 tube sheet cells (a hole in a box, 512 hexahedra each) in a 16 x 16 grid: 131,072
# cells; shapes 0.3 s, compose 0.4 s, check 0.9 s, renumber 1.8 s, write 1.3 s at load 2.4
GRID = """\
[[subarea]]
shape = "box_with_cylindrical_hole"
size = [1.0, 1.0, 0.5]
hole_radius = 0.3
divisions = [8, 8, {layers}, 4]
pattern = {{ kind = "grid", count = [{count}, {count}], step = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] }}
"""

STAGES = {"shapes": ("stitchmesh.model.build", "subarea_parts"),
          "compose": ("stitchmesh.model.build", "compose"),
          "check": ("stitchmesh.model.build", "check_conformity"),
          "renumber": ("stitchmesh.renumbering", "renumber"),
          "write": ("stitchmesh.formats", "write")}


def _interrupt_build(tmp_path, stage: str, signum: int, model_text: str,
                     wait: float) -> tuple[int, float, str]:
    """``stitchmesh build`` of `model_text`, `signum` sent `wait` s into `stage`."""
    model = tmp_path / "m.toml"
    model.write_text(model_text)
    return interrupt_stage(tmp_path, STAGES, stage, ["build", model, "-o", tmp_path / "out.vtu"],
                           signum, wait)


def _check(tmp_path, stage, signame, status, delay, err):
    signum = getattr(signal, signame)
    assert status == 128 + signum, err
    assert err == f"stitchmesh build: interrupted ({signame})\n"
    assert delay < allowed_delay(), f"{delay:.2f} s from {signame} to the exit ({stage})"
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ["harness.py", "m.toml"], left


@pytest.mark.parametrize(("stage", "signame"), [
    ("shapes", "SIGINT"), ("compose", "SIGTERM"), ("check", "SIGINT"),
    ("renumber", "SIGTERM"), ("write", "SIGINT")])
def test_a_signal_during_a_build_stage_is_acted_on_within_a_second(tmp_path, stage, signame):
    status, delay, err = _interrupt_build(tmp_path, stage, getattr(signal, signame),
                                          GRID.format(layers=4, count=16), wait=0.2)
    _check(tmp_path, stage, signame, status, delay, err)


@pytest.mark.slow
@pytest.mark.parametrize("stage", ["shapes", "compose", "check", "renumber", "write"])
def test_a_signal_during_a_build_stage_of_a_million_cells(tmp_path, stage):
    """48 x 48 tube sheet cells of 8 layers: 2,304 parts, 1,179,648 hexahedra (a single
    search of the check's over all its facets held the interpreter for 2 s)."""
    status, delay, err = _interrupt_build(tmp_path, stage, signal.SIGINT,
                                          GRID.format(layers=4, count=48), wait=1.0)
    _check(tmp_path, stage, "SIGINT", status, delay, err)
