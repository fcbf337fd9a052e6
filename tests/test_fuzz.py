"""Fuzzing the command line: random mutations of model and mesh files keep its promise.

Every run of ``stitchmesh`` on a mutated example model (``build``, ``solve``)
or a mutated small mesh file (``info``, ``renumber``, ``stitch``) must exit
with 0 or 2; on 2, print exactly one line on stderr; never a traceback or an
"internal error"; leave no temporary file; and a file it writes must be
readable by ``stitchmesh info``. The default suite runs a bounded, derandomized
set of examples in-process (plus a few through the executable); ``-m slow``
runs many more. ``STITCHMESH_MEMORY_LIMIT`` is lowered so that a mutation
that asks for a large mesh is refused at once instead of being built.
"""

import re
from pathlib import Path

import pytest
from cli_promise import EXAMPLES, hidden_files, run_cli, run_main
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stitchmesh as sm

MODELS = ["paper_example1.toml", "plate_hole_tension.toml", "plate_with_holes.toml"]
SLOW_MODELS = [*MODELS, "bracket.toml", "paper_example2.toml"]
MESH_FORMATS = [".vtu", ".msh", ".inp"]
FUZZ_MEMORY_LIMIT = "5e7"
"""Bytes: meshes beyond about 80 000 hexahedra are refused, so each run stays short."""

REPLACEMENTS = ["0", "-1", "1e308", "-1e308", "1e-300", "nan", "inf", "-inf",
                "9223372036854775807", "99999999999999999999", "0.5", "3", "1000",
                '"x"', "[]", "[1, 2]", "true", "{}", '"a & <b>"', "1e17"]
"""Values a mutation puts where a number, string or array was."""

_TOKEN = re.compile(r'-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|"[^"\n]*"|\[[^\[\]\n]*\]')

_DEFAULT = settings(max_examples=20, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])
_SLOW = settings(_DEFAULT, max_examples=400)


# -- mutations ------------------------------------------------------------------------------
def mutate_text(text: str, ops) -> str:
    """Apply `ops`, each ``(kind, a, b, choice)`` with ``a``, ``b`` in [0, 1), to `text`."""
    for kind, a, b, choice in ops:
        lines = text.split("\n")
        i, j = int(a * len(lines)), int(b * len(lines))
        tokens = list(_TOKEN.finditer(text))
        if kind == "value" and tokens:
            token = tokens[int(a * len(tokens))]
            text = text[:token.start()] + REPLACEMENTS[choice % len(REPLACEMENTS)] + \
                text[token.end():]
        elif kind == "delete":
            del lines[i]
            text = "\n".join(lines)
        elif kind == "duplicate":
            lines.insert(j, lines[i])
            text = "\n".join(lines)
        elif kind == "swap":
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif kind == "truncate":
            text = text[:int(a * len(text))]
        elif kind == "character":
            at = int(a * len(text))
            text = text[:at] + "=[]{}\"'#.,-0\n\x00é"[choice % 15] + text[at + (choice % 2):]
    return text


OPS = st.lists(
    st.tuples(st.sampled_from(["value", "value", "value", "delete", "duplicate", "swap",
                               "truncate", "character"]),
              st.floats(0, 1, exclude_max=True), st.floats(0, 1, exclude_max=True),
              st.integers(0, 1000)),
    min_size=1, max_size=3)


# -- the promise -------------------------------------------------------------------------------
def check_promise(status: int, stderr: str, directory: Path, outputs) -> None:
    """Exit 0 or 2; one error line on 2; no traceback; nothing partial; outputs readable."""
    lines = stderr.splitlines()
    assert status in (0, 2), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    if status == 2:
        assert len(lines) == 1, stderr
        assert re.match(r"stitchmesh \w+: error: \S", lines[0]), lines[0]
    else:
        assert all(re.match(r"stitchmesh \w+: warning: ", line) for line in lines), stderr
    assert hidden_files(directory) == []
    for output in outputs:
        if status != 0:
            assert not output.exists(), output
        elif output.suffix in (".vtu", ".msh", ".inp"):
            info_status, _, info_err = run_main("info", output)
            assert info_status == 0, info_err


@pytest.fixture
def small_limit(monkeypatch):
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", FUZZ_MEMORY_LIMIT)


def _run_model(tmp_path, name: str, ops, command: str) -> None:
    work = tmp_path / f"run{len(list(tmp_path.iterdir()))}"
    work.mkdir()
    model = work / name
    model.write_text(mutate_text((EXAMPLES / name).read_text(), ops), encoding="utf-8")
    output = work / "out.vtu"
    report = work / "report.json"
    extra = ["--report", str(report)] if command == "build" else []
    status, _, err = run_main(command, model, "-o", output, *extra)
    check_promise(status, err, work, [output, report] if extra else [output])


@_DEFAULT
@given(name=st.sampled_from(MODELS), ops=OPS)
def test_mutated_models_build_or_fail_cleanly(tmp_path, small_limit, name, ops):
    _run_model(tmp_path, name, ops, "build")


@_DEFAULT
@given(ops=OPS)
def test_mutated_problems_solve_or_fail_cleanly(tmp_path, small_limit, ops):
    _run_model(tmp_path, "plate_hole_tension.toml", ops, "solve")


@pytest.mark.slow
@_SLOW
@given(name=st.sampled_from(SLOW_MODELS), ops=OPS, command=st.sampled_from(["build", "solve"]))
def test_many_mutated_models(tmp_path, small_limit, name, ops, command):
    _run_model(tmp_path, name, ops, command)


# -- mesh files -------------------------------------------------------------------------------
def _seed_meshes(directory: Path) -> dict[str, Path]:
    square = sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2), name="square")
    block = sm.box(divisions=(1, 1, 2), name="block")
    seeds = {}
    for mesh in (square, block):
        for suffix in MESH_FORMATS:
            path = directory / f"{mesh.name}{suffix}"
            options = {"binary": False} if suffix == ".msh" else {}
            sm.write(mesh, path, **options)
            seeds[path.name] = path
    return seeds


@pytest.fixture(scope="module")
def seed_meshes(tmp_path_factory):
    return _seed_meshes(tmp_path_factory.mktemp("seeds"))


def _run_mesh(tmp_path, seed_meshes, name, ops, command) -> None:
    work = tmp_path / f"run{len(list(tmp_path.iterdir()))}"
    work.mkdir()
    seed = seed_meshes[name]
    mutated = work / seed.name
    mutated.write_bytes(mutate_text(seed.read_bytes().decode("latin-1"), ops)
                        .encode("latin-1", errors="replace"))
    output = work / f"out{seed.suffix}"
    if command == "info":
        status, _, err = run_main("info", mutated)
        outputs = []
    elif command == "renumber":
        status, _, err = run_main("renumber", mutated, "-o", output)
        outputs = [output]
    else:
        status, _, err = run_main("stitch", mutated, seed, "-o", output)
        outputs = [output]
    check_promise(status, err, work, outputs)


MESH_NAMES = [f"{stem}{suffix}" for stem in ("square", "block") for suffix in MESH_FORMATS]


@_DEFAULT
@given(name=st.sampled_from(MESH_NAMES), ops=OPS,
       command=st.sampled_from(["info", "renumber", "stitch"]))
def test_mutated_mesh_files_are_read_or_refused_cleanly(tmp_path, small_limit, seed_meshes,
                                                        name, ops, command):
    _run_mesh(tmp_path, seed_meshes, name, ops, command)


@pytest.mark.slow
@_SLOW
@given(name=st.sampled_from(MESH_NAMES), ops=OPS,
       command=st.sampled_from(["info", "renumber", "stitch"]))
def test_many_mutated_mesh_files(tmp_path, small_limit, seed_meshes, name, ops, command):
    _run_mesh(tmp_path, seed_meshes, name, ops, command)


# -- a few through the executable ---------------------------------------------------------------
@pytest.mark.parametrize("name, ops", [
    ("paper_example1.toml", [("value", 0.3, 0.0, 2)]),
    ("plate_with_holes.toml", [("truncate", 0.6, 0.0, 0)]),
    ("plate_hole_tension.toml", [("value", 0.9, 0.0, 5), ("swap", 0.2, 0.7, 0)]),
])
def test_mutated_models_through_the_executable(tmp_path, small_limit, name, ops):
    model = tmp_path / name
    model.write_text(mutate_text((EXAMPLES / name).read_text(), ops))
    status, _, err = run_cli("build", model, "-o", tmp_path / "out.vtu", cwd=tmp_path)
    check_promise(status, err, tmp_path, [tmp_path / "out.vtu"])


def test_mutations_change_the_text():
    text = (EXAMPLES / "paper_example1.toml").read_text()
    assert mutate_text(text, [("value", 0.5, 0.0, 2)]) != text
    assert mutate_text(text, [("truncate", 0.5, 0.0, 0)]) == text[:len(text) // 2]
