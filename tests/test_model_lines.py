"""The measurement of issue 14: lines of input of the bracket and of the plate with holes
written with the paper's primitives only (tests/models_before/) and with composite shapes,
patterns and [parameters] (examples/), side by side with a Gmsh .geo of the same bracket
(examples/bracket.geo), which Gmsh builds here into a comparable structured hex mesh.

``python tests/test_model_lines.py`` prints the table of README.md ("Less input").
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from cli_promise import run_main

from stitchmesh.model import build_model, load_model

ROOT = Path(__file__).parents[1]
EXAMPLES = ROOT / "examples"
BEFORE = Path(__file__).parent / "models_before"
GEO = EXAMPLES / "bracket.geo"
MODELS = ("bracket", "plate_with_holes")


def input_lines(path: Path) -> int:
    """Lines that are neither blank nor only a comment (``#`` in TOML, ``//`` in a .geo)."""
    comment = "//" if path.suffix == ".geo" else "#"
    return sum(1 for line in path.read_text(encoding="utf-8").splitlines()
               if line.strip() and not line.strip().startswith(comment))


def counts() -> dict[str, tuple[int, int]]:
    """Lines of input before and after, per model."""
    return {name: (input_lines(BEFORE / f"{name}.toml"), input_lines(EXAMPLES / f"{name}.toml"))
            for name in MODELS}


def test_rewritten_models_are_a_third_of_the_old_and_shorter_than_the_geo():
    geo = input_lines(GEO)
    for name, (before, after) in counts().items():
        assert 3 * after <= before, name
        assert after < geo, name
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for name, (before, after) in counts().items():
        assert re.search(rf"^\| `{name}` \| {before} \| {after} \|", readme, flags=re.M), name
    assert f"| Gmsh `examples/bracket.geo` | | {geo} |" in readme


def sorted_rows(points: np.ndarray) -> np.ndarray:
    return points[np.lexsort(np.round(points, 9).T[::-1])]


@pytest.mark.parametrize("name", MODELS)
def test_rewritten_models_build_the_same_body_no_worse(name, tmp_path):
    old = build_model(load_model(BEFORE / f"{name}.toml"), renumber=False).composed
    new = build_model(load_model(EXAMPLES / f"{name}.toml"), renumber=False).composed
    assert (new.n, new.m, new.cell_type) == (old.n, old.m, old.cell_type)
    sets = {"bracket": ("fillet", "bolt_hole_1", "bolt_hole_2", "zmin", "zmax"),
            "plate_with_holes": ("clamped", "load", "hole_1", "hole_2", "hole_3")}[name]
    for set_name in sets:
        assert len(new.node_sets[set_name]) == len(old.node_sets[set_name]), set_name

    def kept(mesh):  # the bracket's corner block is a curved quadrilateral now
        if name == "plate_with_holes":
            return mesh.points
        return mesh.points[(mesh.points[:, :2] > 2.25 - 1e-9).any(axis=1)]

    np.testing.assert_allclose(sorted_rows(kept(new)), sorted_rows(kept(old)), atol=1e-12)
    quality = {}
    for label, path in (("old", BEFORE / f"{name}.toml"), ("new", EXAMPLES / f"{name}.toml")):
        out = tmp_path / f"{label}.vtu"
        assert run_main("build", path, "-o", out, "--quiet")[0] == 0
        quality[label] = info(out)["quality"]
    old_q, new_q = quality["old"], quality["new"]
    assert new_q["scaled_jacobian_min"] >= old_q["scaled_jacobian_min"] - 1e-12
    assert new_q["aspect_ratio_max"] <= old_q["aspect_ratio_max"] + 1e-12
    if name == "plate_with_holes":
        assert new_q == pytest.approx(old_q, rel=1e-12)


def build_geo(out: Path) -> Path:
    """Mesh examples/bracket.geo with Gmsh (3D) and write it to `out` (.msh)."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(["gmsh", "-nopopup"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(GEO))
        gmsh.model.mesh.generate(3)
        gmsh.write(str(out))
    finally:
        gmsh.finalize()
    return out


def info(path: Path) -> dict:
    status, printed, err = run_main("info", path, "--json")
    assert status == 0, err
    return json.loads(printed)


def test_gmsh_builds_a_comparable_bracket_from_the_geo(tmp_path):
    theirs = info(build_geo(tmp_path / "bracket_gmsh.msh"))
    assert run_main("build", EXAMPLES / "bracket.toml", "-o", tmp_path / "ours.vtu",
                    "--quiet")[0] == 0
    ours = info(tmp_path / "ours.vtu")
    assert theirs["cell_type"] == ours["cell_type"] == "hexahedron"
    assert (theirs["n"], theirs["m"]) == (ours["n"], ours["m"]) == (1227, 672)
    for name in ("fillet", "bolt_hole_1", "bolt_hole_2", "zmin", "zmax"):
        assert theirs["node_sets"][name] == ours["node_sets"][name], name
    assert theirs["conformity"]["conforming"] and ours["conformity"]["conforming"]
    # the same or better element quality
    assert ours["quality"]["scaled_jacobian_min"] >= theirs["quality"]["scaled_jacobian_min"] - 1e-9
    assert ours["quality"]["aspect_ratio_max"] <= theirs["quality"]["aspect_ratio_max"] + 1e-9


def main() -> int:
    geo = input_lines(GEO)
    print("| model | before | after | after / before |")  # noqa: T201
    print("|---|---:|---:|---:|")  # noqa: T201
    for name, (before, after) in counts().items():
        print(f"| `{name}` | {before} | {after} | {after / before:.2f} |")  # noqa: T201
    print(f"| Gmsh `examples/bracket.geo` | | {geo} | |")  # noqa: T201
    return 0


if __name__ == "__main__":
    raise SystemExit(main())



def test_a_bar_of_1d_points_builds_and_every_command_takes_it(tmp_path):
    model = tmp_path / "bar.toml"
    model.write_text('[[subarea]]\nshape = "line"\nstart = [0.0]\nend = [1.0]\n'
                     "divisions = 4\n")  # the 1D search of close pairs failed (zip)
    mesh = tmp_path / "bar.vtu"
    status, out, err = run_main("build", model, "-o", mesh, "--json")
    assert status == 0, err
    assert json.loads(out)["n"] == 5 and json.loads(out)["conformity"]["conforming"]
    for command in (["info", mesh], ["renumber", mesh, "-o", tmp_path / "r.vtu"]):
        status, _, err = run_main(*command)
        assert status == 0, err
    pytest.importorskip("pymetis")
    status, _, err = run_main("partition", mesh, "-n", "2", "-o", tmp_path / "p.msh")
    assert status == 0, err
