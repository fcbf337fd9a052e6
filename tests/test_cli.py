"""The build, stitch, info and schema subcommands, through main([...]) and the executable."""

import gc
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stitchmesh.io as smio
from stitchmesh import box, quadrilateral
from stitchmesh.cli import SUBCOMMANDS, build_parser, common, main, requested_command
from stitchmesh.model import build_model, json_schema, load_model
from stitchmesh.stitch import Coincidence, join

ROOT = Path(__file__).parents[1]
EXAMPLE1 = ROOT / "examples" / "paper_example1.toml"
EXAMPLE2 = ROOT / "examples" / "paper_example2.toml"
STEP_KEYS = {"subarea", "elements", "nodes", "stitched", "new_nodes", "total_nodes"}


def _square(x0, divisions, name):
    return quadrilateral([[x0, 0], [x0 + 1, 0], [x0 + 1, 1], [x0, 1]], divisions, name=name)


def test_subcommands_are_registered():
    assert {"build", "stitch", "info", "schema"} <= set(SUBCOMMANDS)


def test_help_of_the_command_and_of_every_subcommand_imports_no_numpy_scipy_or_meshio():
    # --help must start fast: the parsers import nothing heavy (their modules import
    # numpy, scipy and meshio in the functions that run the command).
    script = (
        "import contextlib, io, sys\n"
        "from stitchmesh.cli import SUBCOMMANDS, main\n"
        "for argv in [['--help'], *([name, '--help'] for name in SUBCOMMANDS)]:\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        assert main(argv) == 0, argv\n"
        "heavy = {'numpy', 'scipy', 'scipy.sparse', 'meshio', 'tqdm', 'matplotlib'}\n"
        "print(sorted(heavy & set(sys.modules)))\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]", f"--help imported {result.stdout.strip()}"


UNUSED_BY_A_BUILD = {
    "meshio", "tqdm", "matplotlib", "pyvista", "vtk", "gmsh", "h5py", "dask", "distributed",
    "pymetis", "pypardiso", "pyamg", "skfem", "scipy.optimize", "scipy.interpolate",
    "scipy.io", "scipy.integrate", "scipy.stats", "stitchmesh.io", "stitchmesh.fem",
    "stitchmesh.plot", "stitchmesh.sweep", "stitchmesh.partition",
    "xml.etree", "fractions"}  # stdlib too: what only reading and matching divisions use
FORMAT_MODULES = {".vtu": "vtu", ".msh": "gmsh41", ".inp": "abaqus", ".xdmf": "xdmf"}


@pytest.mark.parametrize("suffix", [".vtu", ".inp"])
def test_a_small_build_imports_only_what_it_uses(tmp_path, suffix):
    """``stitchmesh build`` of a small model imports no optional package, no solver,
    plotting or sweep module, and no file format but the one it writes (each import is
    start-up time of every build)."""
    unused = UNUSED_BY_A_BUILD | {f"stitchmesh.formats.{module}"
                                  for ext, module in FORMAT_MODULES.items() if ext != suffix}
    script = ("import contextlib, io, sys\n"
              "unused = set(sys.stdin.read().split())\n"
              "from stitchmesh.cli import main\n"
              "with contextlib.redirect_stdout(io.StringIO()):\n"
              "    assert main(sys.argv[1:]) == 0\n"
              "print(sorted(unused & set(sys.modules)))\n")
    result = subprocess.run(
        [sys.executable, "-c", script, "-q", "build", str(ROOT / "examples" / "tube_sheet.toml"),
         "-o", str(tmp_path / f"sheet{suffix}")], input=" ".join(sorted(unused)),
        capture_output=True, text=True, check=True, timeout=120)
    assert result.stdout.strip() == "[]", f"a build imported {result.stdout.strip()}"
    assert (tmp_path / f"sheet{suffix}").exists()


def test_a_subcommand_registers_only_its_own_parser():
    parser = build_parser("info")
    (subparsers,) = [a for a in parser._actions if a.dest == "command"]
    assert list(subparsers.choices) == ["info"]
    assert requested_command(["-q", "info", "x.vtu"]) == "info"
    assert requested_command(["--help"]) is None
    (every,) = [a for a in build_parser()._actions if a.dest == "command"]
    assert list(every.choices) == list(SUBCOMMANDS)


def test_the_option_choices_written_out_for_help_are_the_librarys():
    from stitchmesh.fem.convergence import MAX_NODES
    from stitchmesh.frontal import METHODS

    assert common.RENUMBER_METHODS == METHODS
    assert common.MAX_STUDY_NODES == MAX_NODES


# -- build ----------------------------------------------------------------------------------
def test_build_writes_the_mesh_and_the_report(tmp_path, capsys):
    output, report = tmp_path / "ex1.vtu", tmp_path / "ex1.json"
    assert main(["build", str(EXAMPLE1), "-o", str(output), "--report", str(report)]) == 0
    out = capsys.readouterr().out
    assert "cavity_lower_right" in out and "total" in out
    data = json.loads(report.read_text())
    assert STEP_KEYS <= set(data["steps"][0])
    assert [s["subarea"] for s in data["steps"]][:2] == ["cavity_lower_right",
                                                         "cavity_upper_right"]
    assert (data["n"], data["m"]) == (365, 312)
    assert data["bandwidth_after"] < data["bandwidth_before"]
    assert data["half_bandwidth_after"] == (data["bandwidth_after"] + 1) * 2
    assert (f"bandwidth max(n_max - n_min): {data['bandwidth_before']} before, "
            f"{data['bandwidth_after']} after renumbering") in out
    expected = build_model(load_model(EXAMPLE1)).mesh
    mesh = smio.read(output)
    np.testing.assert_array_equal(mesh.cells, expected.cells)
    np.testing.assert_allclose(mesh.points, expected.points)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ex1.json", "ex1.vtu"]


def test_build_no_renumber_json(tmp_path, capsys):
    output = tmp_path / "ex2.msh"
    assert main(["build", str(EXAMPLE2), "-o", str(output), "--no-renumber", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["renumbered"] is False
    assert data["bandwidth_after"] == data["bandwidth_before"]
    assert [s["stitched"] for s in data["steps"]] == [0, 25, 36, 50, 25, 93]
    assert (data["n"], data["m"]) == (1307, 880)
    composed = build_model(load_model(EXAMPLE2), renumber=False).composed
    np.testing.assert_array_equal(smio.read(output).cells, composed.cells)


def test_build_uses_the_model_output(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(EXAMPLE1.read_text().replace('output = "paper_example1.vtu"',
                                                  'output = "sub/out.inp"'))
    (tmp_path / "sub").mkdir()
    assert main(["-q", "build", str(model)]) == 0
    assert (tmp_path / "sub" / "out.inp").is_file()
    assert f"wrote {tmp_path / 'sub' / 'out.inp'}" in capsys.readouterr().out


@pytest.mark.parametrize("arguments, message", [
    (["-o", "{tmp}/out.xyz"], "unknown mesh file extension '.xyz'"),
    (["-o", "{tmp}/missing/out.vtu"], "does not exist"),
    (["-o", "{tmp}/out.vtu", "--report", "{tmp}/missing/r.json"], "--report"),
])
def test_build_refuses_outputs_it_cannot_write(tmp_path, capsys, arguments, message):
    arguments = [a.format(tmp=tmp_path) for a in arguments]
    assert main(["build", str(EXAMPLE1), *arguments]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stitchmesh build: error: ") and message in err
    assert list(tmp_path.iterdir()) == []


def test_build_without_output(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(EXAMPLE1.read_text().replace('output = "paper_example1.vtu"\n', ""))
    assert main(["build", str(model)]) == 2
    assert "no output file: give -o OUT" in capsys.readouterr().err
    assert main(["build", str(tmp_path / "absent.toml"), "-o", str(tmp_path / "x.vtu")]) == 2
    assert "no such model file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]


def test_build_prints_warnings(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text('[[subarea]]\nshape = "box"\n\n[[subarea]]\nshape = "box"\n'
                     'origin = [3.0, 0.0, 0.0]\n')
    assert main(["build", str(model), "-o", str(tmp_path / "m.vtu")]) == 0
    err = capsys.readouterr().err
    assert ("stitchmesh build: warning: subarea[2] ('box_2') shares no node with the subareas "
            "before it") in err


# -- stitch ---------------------------------------------------------------------------------
def test_stitch_files(tmp_path, capsys):
    left, right = tmp_path / "left.vtu", tmp_path / "right.msh"
    smio.write(_square(0, (2, 2), "part_a"), left)
    smio.write(_square(1, (2, 2), "part_b"), right)
    output, report = tmp_path / "both.vtu", tmp_path / "both.json"
    assert main(["stitch", str(left), str(right), "-o", str(output), "--report",
                 str(report)]) == 0
    assert "wrote" in capsys.readouterr().out
    mesh = smio.read(output)
    assert (mesh.n, mesh.m) == (15, 8)
    data = json.loads(report.read_text())
    assert [s["stitched"] for s in data["steps"]] == [0, 3]
    assert STEP_KEYS <= set(data["steps"][1]) and (data["n"], data["m"]) == (15, 8)
    assert set(mesh.cell_sets) == {"part_a", "part_b"}


def test_stitch_and_info_read_other_meshio_formats(tmp_path, capsys):
    import meshio

    for name, x0, suffix in (("a", 0, ".vtk"), ("b", 1, ".mesh")):
        square = _square(x0, (2, 2), name)
        meshio.Mesh(square.points, [("quad", square.cells)]).write(tmp_path / f"{name}{suffix}")
    output = tmp_path / "ab.vtu"
    assert main(["stitch", str(tmp_path / "a.vtk"), str(tmp_path / "b.mesh"), "-o",
                 str(output)]) == 0
    assert (smio.read(output).n, smio.read(output).m) == (15, 8)
    capsys.readouterr()
    assert main(["info", str(tmp_path / "b.mesh"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["name"], data["n"], data["dim"]) == ("b", 9, 2)
    (tmp_path / "empty.obj").write_text("x\n")
    assert main(["info", str(tmp_path / "empty.obj")]) == 2
    assert "the file has no cells" in capsys.readouterr().err


def test_stitch_bad_inputs(tmp_path, capsys):
    left, fine = tmp_path / "left.vtu", tmp_path / "fine.vtu"
    smio.write(_square(0, (2, 2), "left"), left)
    smio.write(_square(1, (3, 3), "fine"), fine)
    output = tmp_path / "out.vtu"
    assert main(["stitch", str(left), str(fine), "-o", str(output)]) == 2
    assert "'fine' does not conform to 'left'" in capsys.readouterr().err
    assert main(["stitch", str(left), str(left), "-o", str(output), "--eps", "0.9"]) == 2
    assert "eps" in capsys.readouterr().err
    assert main(["stitch", str(left), "-o", str(output)]) == 2
    assert "at least two mesh files" in capsys.readouterr().err
    assert main(["stitch", str(left), str(tmp_path / "none.vtu"), "-o", str(output)]) == 2
    assert "no such file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fine.vtu", "left.vtu"]


# -- info ------------------------------------------------------------------------------------
def test_info_text_and_json(tmp_path, capsys):
    output = tmp_path / "ex2.vtu"
    assert main(["-q", "build", str(EXAMPLE2), "-o", str(output)]) == 0
    capsys.readouterr()
    assert main(["info", str(output)]) == 0
    text = capsys.readouterr().out
    assert "nodes n          1307" in text and "conforming" in text
    assert main(["info", str(output), "--json", "--dofs-per-node", "6"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["n"], data["m"], data["cell_type"], data["dim"]) == (1307, 880, "hexahedron", 3)
    assert data["node_sets"]["cavity"] == 113 and data["cell_sets"]["type3_recess"] == 192
    assert data["half_bandwidth"] == (data["bandwidth"] + 1) * 6
    quality = data["quality"]
    assert 0 < quality["scaled_jacobian_min"] < quality["scaled_jacobian_max"] <= 1 + 1e-12
    assert 1 <= quality["aspect_ratio_min"] < quality["aspect_ratio_max"]
    assert data["components"] == 1 and data["conformity"]["conforming"] is True


def test_info_lists_the_facet_sets_in_text_and_json(tmp_path, capsys):
    path = tmp_path / "box.vtu"
    smio.write(box(size=(1, 1, 1), divisions=(2, 3, 4)), path)
    assert main(["info", str(path)]) == 0
    (line,) = [x for x in capsys.readouterr().out.splitlines() if x.startswith("facet sets")]
    assert line.split(None, 2)[2] == ("xmax (12), xmin (12), ymax (8), ymin (8), zmax (6), "
                                      "zmin (6)")
    assert main(["info", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["facet_sets"] == {
        "xmax": 12, "xmin": 12, "ymax": 8, "ymin": 8, "zmax": 6, "zmin": 6}


def test_info_finds_unstitched_parts(tmp_path, capsys):
    empty = np.empty(0, dtype=np.intp)
    mesh = join(_square(0, (2, 2), "a"), _square(1, (2, 2), "b"), Coincidence(empty, empty, 0))
    path = tmp_path / "cracked.vtu"
    smio.write(mesh, path)
    assert main(["info", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["components"] == 2
    assert data["conformity"]["conforming"] is False
    assert data["conformity"]["coincident_nodes"] == 6
    assert main(["info", str(path)]) == 0
    assert "NOT conforming: 6 coincident boundary nodes" in capsys.readouterr().out


def test_info_of_a_frame(tmp_path, capsys):
    from stitchmesh import polyline

    path = tmp_path / "frame.vtu"
    smio.write(polyline([[0, 0], [0, 3], [4, 3]], [3, 4]), path)
    assert main(["info", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["quality"] == {"scaled_jacobian_min": None, "scaled_jacobian_max": None,
                               "aspect_ratio_min": None, "aspect_ratio_max": None}
    assert data["bandwidth"] == 1


# -- schema ----------------------------------------------------------------------------------
def test_schema_prints_the_json_schema(capsys):
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == json_schema()


# -- progress bars ---------------------------------------------------------------------------
class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_only_on_a_terminal_and_not_quiet():
    assert not common.enabled(False, io.StringIO())
    assert not common.enabled(True, _Terminal())
    assert common.enabled(False, _Terminal())


def test_progress_bars_show_after_the_delay(monkeypatch):
    monkeypatch.setattr(common, "DELAY", 0.0)
    stream = _Terminal()
    progress = common.progress_factory(False, stream)
    with progress("stitching", 3) as bar:
        bar.update(3)
    with progress("renumbering", None):
        import time

        time.sleep(0.3)
    text = stream.getvalue()
    assert "stitching" in text and "renumbering" in text
    silent = common.progress_factory(True, stream)
    with silent("quiet", 2) as bar:
        bar.update(2)
    assert "quiet" not in stream.getvalue()


@pytest.mark.parametrize("command, stages", [
    (["renumber", "{mesh}", "-o", "{out}"], ["reading", "renumbering", "writing"]),
    (["info", "{mesh}"], ["reading", "checking"]),
])
def test_renumber_and_info_show_their_stages_on_a_terminal(tmp_path, monkeypatch, command,
                                                           stages):
    import stitchmesh

    mesh = tmp_path / "box.vtu"
    stitchmesh.write(stitchmesh.box(divisions=(3, 3, 3)), mesh)
    monkeypatch.setattr(common, "DELAY", 0.0)
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    argv = [a.format(mesh=mesh, out=tmp_path / "out.vtu") for a in command]
    assert main(argv) == 0
    assert all(stage in terminal.getvalue() for stage in stages), terminal.getvalue()


# -- the installed executable ----------------------------------------------------------------
def test_installed_executable(tmp_path):
    executable = [sys.executable, "-m", "stitchmesh.cli"]  # the interpreter running the tests
    output, report = tmp_path / "ex2.vtu", tmp_path / "ex2.json"
    done = subprocess.run([*executable, "build", str(EXAMPLE2), "-o", str(output), "--report",
                           str(report)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "type3_recess_long" in done.stdout and done.stderr == ""
    data = json.loads(report.read_text())
    assert {"steps", "n", "m", "bandwidth_before", "bandwidth_after",
            "half_bandwidth_after"} <= set(data)
    assert STEP_KEYS <= set(data["steps"][0]) and data["n"] == 1307
    failed = subprocess.run([*executable, "build", str(tmp_path / "ex2.json"), "-o",
                             str(tmp_path / "bad.vtu")], capture_output=True, text=True,
                            timeout=120)
    assert failed.returncode == 2 and failed.stderr.count("\n") == 1
    assert "invalid TOML" in failed.stderr and not (tmp_path / "bad.vtu").exists()


def test_the_command_ends_without_the_interpreter_shutdown_its_output_complete(tmp_path):
    """Run as the command, main() ends the process once the command has ended (no
    interpreter shutdown: an atexit handler never runs), with all of stdout through a pipe
    and the command's status (0, and 2 for bad input)."""
    script = ("import atexit, sys\n"
              "atexit.register(lambda: print('SHUTDOWN', file=sys.stderr))\n"
              "from stitchmesh.cli import main\n"
              "sys.argv = ['stitchmesh', *sys.argv[1:]]\n"
              "sys.exit(main())\n")
    output = tmp_path / "ex2.vtu"
    done = subprocess.run([sys.executable, "-c", script, "build", str(EXAMPLE2), "-o",
                           str(output), "--json"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert json.loads(done.stdout)["n"] == 1307 and output.exists()
    failed = subprocess.run([sys.executable, "-c", script, "build", str(tmp_path / "none.toml"),
                             "-o", str(tmp_path / "bad.vtu")], capture_output=True, text=True,
                            timeout=120)
    assert failed.returncode == 2 and failed.stderr.count("\n") == 1
    assert "SHUTDOWN" not in failed.stderr and not (tmp_path / "bad.vtu").exists()


def test_the_command_imports_before_it_collects_garbage(tmp_path):
    """Run as the command, build's heavy imports are made before it runs, with the garbage
    collector off, and then frozen out of the collector's passes; the collector is on while
    the command runs. A program calling main([...]) keeps its collector as it was."""
    script = ("import gc, sys\n"
              "from stitchmesh.cli import build, main\n"
              "real = build.run\n"
              "def run(args):\n"
              "    print(gc.isenabled(), gc.get_freeze_count() > 0, 'stitchmesh.model' in "
              "sys.modules, flush=True)\n"
              "    return real(args)\n"
              "run.__module__ = build.__name__\n"
              "build.run = run\n"
              "print(gc.get_freeze_count(), 'stitchmesh.model' in sys.modules)\n"
              "sys.argv = ['stitchmesh', *sys.argv[1:]]\n"
              "main()\n")
    output = tmp_path / "ex2.vtu"
    done = subprocess.run([sys.executable, "-c", script, "-q", "build", str(EXAMPLE2), "-o",
                           str(output)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.splitlines()[:2] == ["0 False", "True True True"]
    assert output.exists()
    frozen, enabled = gc.get_freeze_count(), gc.isenabled()
    assert main(["-q", "build", str(EXAMPLE2), "-o", str(tmp_path / "again.vtu")]) == 0
    assert (gc.get_freeze_count(), gc.isenabled()) == (frozen, enabled)



def test_every_declared_import_of_a_subcommand_is_a_module():
    # a misspelt name would fail every run of the command (an exit 1 before any work)
    import importlib
    import pkgutil

    import stitchmesh.cli as cli

    declared = {}
    for info in pkgutil.iter_modules(cli.__path__):
        if info.name == "__main__":  # (importing it runs the command)
            continue
        module = importlib.import_module(f"stitchmesh.cli.{info.name}")
        declared.update({name: info.name for name in getattr(module, "IMPORTS", ())})
    assert {"build", "stitch", "renumber", "info"} <= set(declared.values())
    for name in declared:
        assert importlib.import_module(name).__name__ == name

# -- Abaqus/CalculiX options -------------------------------------------------------------------
def test_build_and_stitch_take_the_abaqus_element_options(tmp_path, capsys):
    output = tmp_path / "ex1.inp"
    assert main(["build", str(EXAMPLE1), "-o", str(output), "--plane", "strain"]) == 0
    assert "*ELEMENT, TYPE=CPE4, ELSET=EALL" in output.read_text()
    parts = [tmp_path / "a.vtu", tmp_path / "b.vtu"]
    smio.write(_square(0.0, (2, 2), "a"), parts[0])
    smio.write(_square(1.0, (2, 2), "b"), parts[1])
    joined = tmp_path / "ab.inp"
    assert main(["stitch", *map(str, parts), "-o", str(joined), "--element-type", "CPS4R"]) == 0
    assert "*ELEMENT, TYPE=CPS4R, ELSET=EALL" in joined.read_text()
    capsys.readouterr()
    assert main(["build", str(EXAMPLE1), "-o", str(tmp_path / "x.vtu"), "--plane",
                 "strain"]) == 2
    assert "--plane applies to Abaqus files (.inp) only" in capsys.readouterr().err
    assert main(["build", str(EXAMPLE1), "-o", str(tmp_path / "y.inp"), "--element-type",
                 "C3D8"]) == 2
    assert "element_type: expected one of" in capsys.readouterr().err
    assert not (tmp_path / "x.vtu").exists() and not (tmp_path / "y.inp").exists()
