"""The command line's promise on bad input, outputs and signals, driven from outside.

Every case runs ``python -m stitchmesh.cli`` in a subprocess (or ``main`` where
only the exit status matters) and checks: exit 0 or 2, one line on stderr, no
traceback, nothing partial on disk.
"""

import shutil
import signal
import subprocess
import sys
import time

import pytest
from cli_promise import (
    EXAMPLES,
    assert_clean_error,
    environment,
    hidden_files,
    run_cli,
    run_main,
)

EXAMPLE1 = EXAMPLES / "paper_example1.toml"


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "model.toml"
    shutil.copy(EXAMPLE1, path)
    return path


@pytest.fixture
def two_meshes(tmp_path, model):
    a, b = tmp_path / "a.vtu", tmp_path / "b.vtu"
    for path in (a, b):
        assert run_main("build", model, "-o", path)[0] == 0
    return a, b


# -- item 1: outputs that are inputs or other outputs ----------------------------------------
@pytest.mark.parametrize("report", ["model.toml", "out.vtu", "./out.vtu"])
def test_build_refuses_a_report_over_the_model_or_the_mesh(tmp_path, model, report):
    before = model.read_bytes()
    status, out, err = run_cli("build", "model.toml", "-o", "out.vtu", "--report", report,
                               cwd=tmp_path)
    assert_clean_error(status, err, match="--report")
    assert out == ""
    assert model.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml"]


def test_stitch_refuses_a_report_over_an_input(tmp_path, two_meshes):
    a, b = two_meshes
    before = a.read_bytes()
    status, _, err = run_cli("stitch", a, b, "-o", tmp_path / "ab.vtu", "--report", a)
    assert_clean_error(status, err, match="is an input")
    assert a.read_bytes() == before
    assert not (tmp_path / "ab.vtu").exists()


def test_stitch_and_renumber_refuse_an_output_over_an_input(tmp_path, two_meshes):
    a, b = two_meshes
    assert_clean_error(*run_main("stitch", a, b, "-o", b)[::2], match="is an input")
    assert_clean_error(*run_main("renumber", a, "-o", a)[::2], match="is an input")


def test_renumber_writes_a_pattern_only_as_a_pattern(tmp_path):
    pattern = tmp_path / "x.mtx"
    pattern.write_text("%%MatrixMarket matrix coordinate pattern symmetric\n2 2 1\n2 1\n")
    status, _, err = run_cli("renumber", pattern, "-o", tmp_path / "out.vtu")
    assert_clean_error(status, err, match=".mtx")
    assert not (tmp_path / "out.vtu").exists()


# -- item 4: partial and hidden files ---------------------------------------------------------
def test_a_legal_name_at_the_length_limit_is_written(tmp_path, model):
    name = "a" * 245 + ".vtu"
    status, _, err = run_cli("build", "model.toml", "-o", name, cwd=tmp_path)
    assert status == 0, err
    assert (tmp_path / name).is_file()
    assert hidden_files(tmp_path) == []


def test_an_unusable_output_is_refused_before_the_work(tmp_path, model):
    (tmp_path / "dir.vtu").mkdir()
    for output, words in [("missing/out.vtu", "does not exist"), ("dir.vtu", "is a directory"),
                          ("a" * 300 + ".vtu", "file name is")]:
        status, out, err = run_cli("build", "model.toml", "-o", output, cwd=tmp_path)
        assert_clean_error(status, err, match=words)
        assert out == ""
    assert hidden_files(tmp_path) == []


@pytest.mark.parametrize("output, words", [
    ("nosuchdir/x.vtu", "model.output: 'nosuchdir/x.vtu': the directory 'nosuchdir' does not"),
    ("x.foo", "model.output: 'x.foo': unknown mesh file extension '.foo'"),
])
def test_an_unusable_output_of_the_model_file_is_blamed_on_its_field(tmp_path, output, words):
    (tmp_path / "model.toml").write_text(f'[model]\noutput = "{output}"\n\n[[subarea]]\n'
                                         'shape = "box"\nsize = [1, 1, 1]\n'
                                         'divisions = [1, 1, 1]\n')
    status, out, err = run_cli("build", "model.toml", cwd=tmp_path)
    assert_clean_error(status, err, match=f"model.toml:2: {words}")
    assert " -o" not in err and out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml"]


def test_a_report_that_cannot_be_written_leaves_no_mesh(tmp_path, model, monkeypatch):
    import stitchmesh.cli.build as build

    def broken(path, text):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(build, "write_text", broken)
    status, _, err = run_main("build", model, "-o", tmp_path / "out.vtu", "--report",
                              tmp_path / "out.json")
    assert status == 1 and len(err.splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml"]


_SLOW_WRITER = """
import sys, time
from stitchmesh.formats import vtu
def slow(self, array):  # the VTU writer stalls once its temporary file is open
    open(sys.argv[1], "w").close()
    time.sleep(60)
vtu._Encoder.text = slow
from stitchmesh.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("name", ["SIGTERM", "SIGINT", "SIGHUP"])
def test_a_signal_during_writing_leaves_nothing_and_says_one_line(tmp_path, model, name):
    number = getattr(signal, name)
    work = tmp_path / "work"
    work.mkdir()
    marker = tmp_path / "writing"
    child = subprocess.Popen(
        [sys.executable, "-c", _SLOW_WRITER, str(marker), "build", str(model), "-o",
         str(work / "out.vtu"), "--report", str(work / "out.json")],
        env=environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert hidden_files(work) != []  # the temporary file exists while the write runs
    child.send_signal(number)
    _, err = child.communicate(timeout=30)
    assert_clean_error(child.returncode, err, code=128 + number, match=f"interrupted ({name})")
    assert list(work.iterdir()) == []


def test_a_closed_stdout_is_quiet(tmp_path):
    child = subprocess.Popen([sys.executable, "-m", "stitchmesh.cli", "schema"],
                             env=environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    child.stdout.close()
    err = child.stderr.read()
    child.wait(timeout=60)
    assert err == b""
    assert child.returncode == 141


def test_schema_piped_into_head_is_quiet():
    done = subprocess.run(f'"{sys.executable}" -m stitchmesh.cli schema | head -1', shell=True,
                          env=environment(), capture_output=True, text=True, timeout=60)
    assert done.stdout == "{\n"
    assert done.stderr == ""


# -- item 5: sizes refused before allocation ---------------------------------------------------
BOX = """[[subarea]]
shape = "box"
size = [1, 1, 1]
divisions = {divisions}
"""
EXTRUSION = """[[subarea]]
shape = "extrude"
height = 1
divisions = 100000000
[subarea.section]
shape = "quadrilateral"
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
divisions = [2, 2]
"""


@pytest.mark.parametrize("text, where", [
    (BOX.format(divisions="[9223372036854775807, 1, 1]"), ":4: subarea[1].divisions:"),
    (EXTRUSION, ":4: subarea[1].divisions:"),
])
def test_a_model_too_large_is_refused_at_once(tmp_path, text, where):
    (tmp_path / "big.toml").write_text(text)
    start = time.monotonic()
    status, _, err = run_cli("build", "big.toml", "-o", "out.vtu", cwd=tmp_path)
    line = assert_clean_error(status, err, match=where)
    assert "more than the limit" in line and "needs about" in line
    assert time.monotonic() - start < 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.toml"]


@pytest.mark.slow
def test_a_200_cubed_box_builds(tmp_path):
    (tmp_path / "box.toml").write_text(BOX.format(divisions="[200, 200, 200]"))
    status, out, err = run_cli("build", "box.toml", "-o", "box.vtu", cwd=tmp_path, timeout=3600)
    assert status == 0, err
    assert "m = 8000000 elements" in out


@pytest.mark.parametrize("text, words", [
    ("%%MatrixMarket matrix coordinate pattern symmetric\n200000000 200000000 3\n2 1\n3 2\n5 4\n",
     "more than the limit"),
    ("%%MatrixMarket matrix array real general\n200000 200000\n1\n", "more than the limit"),
    ("%%MatrixMarket matrix coordinate pattern general\n3 3 1\n99999999999999999999 1\n",
     "Integer out of range"),
    ("%%MatrixMarket matrix coordinate pattern general\n0 0 0\n", "no rows"),
    ("", "not a readable MatrixMarket file"),
])
def test_a_bad_or_huge_pattern_is_refused_from_its_header(tmp_path, text, words):
    (tmp_path / "x.mtx").write_text(text)
    start = time.monotonic()
    status, _, err = run_cli("renumber", "x.mtx", "-o", "y.mtx", cwd=tmp_path)
    assert_clean_error(status, err, match=words)
    assert time.monotonic() - start < 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.mtx"]


def test_plot_refuses_a_huge_resolution_and_numbers_on_a_large_mesh(tmp_path):
    pytest.importorskip("matplotlib")
    (tmp_path / "sq.toml").write_text(
        '[[subarea]]\nshape = "quadrilateral"\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n'
        'divisions = [100, 100]\n')
    assert run_main("build", tmp_path / "sq.toml", "-o", tmp_path / "sq.vtu")[0] == 0
    for option, words in [(["--dpi", "100000"], "--dpi"), (["--dpi", "0"], "--dpi"),
                          (["--numbers"], "node numbers")]:
        start = time.monotonic()
        status, _, err = run_cli("plot", "sq.vtu", "-o", "sq.png", *option, cwd=tmp_path)
        assert_clean_error(status, err, match=words)
        assert time.monotonic() - start < 60
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sq.toml", "sq.vtu"]


# -- item 6: no NaN or infinity accepted -------------------------------------------------------
PLATE = EXAMPLES / "plate_hole_tension.toml"


@pytest.mark.parametrize("old, new, where", [
    ("E = 210000.0 ", "E = 1e308 ", "material.E"),
    ("E = 210000.0 ", "E = 1e-300 ", "material.E"),
    ("value = [100.0, 0.0]", "value = [1e308, 0.0]", "load[1].value"),
])
def test_a_solve_that_overflows_is_refused_naming_the_field(tmp_path, old, new, where):
    text = PLATE.read_text()
    assert old in text
    (tmp_path / "plate.toml").write_text(text.replace(old, new))
    status, out, err = run_cli("solve", "plate.toml", "-o", "r.vtu", "--json", cwd=tmp_path)
    line = assert_clean_error(status, err, match=where)
    assert line.startswith("stitchmesh solve: error: plate.toml:")
    assert "not finite" in line and "NaN" not in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plate.toml"]


# -- item 7: transforms in model files ---------------------------------------------------------
@pytest.mark.parametrize("transforms", [
    "[{ translate = [1e17, 0, 0] }]",
    "[{ scale = 1e-200 }, { scale = 1e-200 }]",
    "[{ scale = 1e308 }, { scale = 1e308 }]",
])
def test_a_transform_that_breaks_the_mesh_names_file_line_and_field(tmp_path, transforms):
    (tmp_path / "t.toml").write_text(BOX.format(divisions="[2, 2, 2]")
                                     + f"transforms = {transforms}\n")
    status, _, err = run_cli("build", "t.toml", "-o", "t.vtu", cwd=tmp_path)
    assert_clean_error(status, err, match="t.toml:5: subarea[1].transforms[")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.toml"]


# -- item 8: locations ---------------------------------------------------------------------
def test_errors_after_a_multi_line_string_have_the_right_line(tmp_path):
    (tmp_path / "m.toml").write_text(
        '[model]\ndescription = """\nA note with a table in it:\n[[subarea]]\n'
        'divisions = [1, 2]\n"""\n\n' + BOX.format(divisions="[2, 0, 2]"))
    status, _, err = run_cli("build", "m.toml", "-o", "m.vtu", cwd=tmp_path)
    assert_clean_error(status, err, match="m.toml:11: subarea[1].divisions:")


@pytest.mark.parametrize("text, where", [
    (BOX.format(divisions="[400, 1, 1]") + "grading = 10.0\n", "b.toml:5: subarea[1].grading:"),
    ('[[subarea]]\nshape = "polyline"\npoints = [[0, 0], [1, 0, 3], [2, 1]]\ndivisions = 2\n',
     "b.toml:3: subarea[1].points: expected (p, dim) coordinates"),
])
def test_shape_errors_name_the_field_and_its_line(tmp_path, text, where):
    (tmp_path / "b.toml").write_text(text)
    status, _, err = run_cli("build", "b.toml", "-o", "b.vtu", cwd=tmp_path)
    assert_clean_error(status, err, match=where)


def test_a_directory_as_the_model_is_called_one(tmp_path):
    (tmp_path / "model.toml").mkdir()
    status, _, err = run_cli("build", "model.toml", "-o", "out.vtu", cwd=tmp_path)
    assert_clean_error(status, err, match="is a directory")


@pytest.mark.parametrize("model, words", [
    ("singular", "singular"),
    ("bar", "'line' cells"),
])
def test_solve_errors_name_the_model_file(tmp_path, model, words):
    if model == "singular":
        text = PLATE.read_text()
        text = text.split("[[support]]")[0] + "[[load]]" + text.split("[[load]]")[1]
    else:
        text = ('[[subarea]]\nshape = "line"\nstart = [0, 0]\nend = [1, 0]\ndivisions = 4\n\n'
                '[material]\nE = 1.0\nnu = 0.3\n\n[[support]]\nset = "start"\n')
    (tmp_path / "m.toml").write_text(text)
    status, _, err = run_cli("solve", "m.toml", "-o", "r.vtu", cwd=tmp_path)
    line = assert_clean_error(status, err, match=words)
    assert line.startswith("stitchmesh solve: error: m.toml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]


def test_a_solve_too_large_for_the_memory_is_refused_with_the_estimate(tmp_path, monkeypatch):
    shutil.copy(PLATE, tmp_path / "plate.toml")
    # the build (20 MB estimated) fits, the banded solver (45.5 MB) does not
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", "2.5e7")
    status, _, err = run_cli("solve", "plate.toml", "-o", "r.vtu", "--solver", "banded",
                             "--refine", "10", cwd=tmp_path)
    line = assert_clean_error(status, err, match="plate.toml: solver: the banded solver needs")
    assert "more than the limit of 25 MB" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plate.toml"]


@pytest.mark.parametrize("tail, words", [
    ("1, 1, 2, 3, 99999999999999999999\n", "out of range"),
    ("1, 1, 2, 3, 4\n*NSET, NSET=a, GENERATE\n1, 999999999999999, 1\n", "more than the limit"),
])
def test_an_abaqus_file_with_huge_numbers_is_refused(tmp_path, tail, words):
    (tmp_path / "m.inp").write_text("*NODE\n1, 0, 0\n2, 1, 0\n3, 1, 1\n4, 0, 1\n"
                                    "*ELEMENT, TYPE=CPS4\n" + tail)
    start = time.monotonic()
    status, _, err = run_cli("info", "m.inp", cwd=tmp_path)
    assert_clean_error(status, err, match=words)
    assert time.monotonic() - start < 30
