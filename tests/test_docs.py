"""The README and docs/ show what the code does: their Python runs, their error samples are
the CLI's output, the README's command table lists every option ``--help`` shows.

A ```` ```python ```` block is run; a block that cannot run here (it needs a cluster, or a
file of the user's) is fenced with more words after the language, e.g.
```` ```python (needs a cluster) ````, which Markdown renders the same.
"""

import ast
import contextlib
import importlib.util
import io
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from stitchmesh.cli import SUBCOMMANDS, build_parser, main

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```$", re.S | re.M)


def _name(page: Path) -> str:
    return str(page.relative_to(ROOT))


def script_of(page: Path) -> str:
    """The page's ```python blocks as one script, each block on the lines it has in the page
    (everything else blank), so that a traceback's line number is the page's."""
    text = page.read_text(encoding="utf-8")
    lines = [""] * (text.count("\n") + 1)
    for match in PYTHON_BLOCK.finditer(text):
        first = text.count("\n", 0, match.start(1))
        for offset, line in enumerate(match[1].splitlines()):
            lines[first + offset] = line
    return "\n".join(lines) + "\n"


def _optional_modules() -> set[str]:
    """Top-level module names of the optional dependencies (pyproject's extras)."""
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = set()
    for requirements in extras["optional-dependencies"].values():
        for requirement in requirements:
            names.add(re.split(r"[\[<>=;! ]", requirement, maxsplit=1)[0].replace("-", "_"))
    return names


def _missing_optional(script: str) -> list[str]:
    optional = _optional_modules()
    imported = set()
    for node in ast.walk(ast.parse(script)):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            imported.add(node.module.split(".")[0])
    return sorted(m for m in imported & optional if importlib.util.find_spec(m) is None)


KNOWN_FAILING = {
    # page: why its blocks fail today. When the page runs, this strict xfail fails
    # (XPASS): delete the page's entry.
}


def _page_param(page: Path):
    reason = KNOWN_FAILING.get(_name(page))
    marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
    return pytest.param(page, marks=marks, id=_name(page))


@pytest.mark.parametrize("page", [_page_param(p) for p in PAGES
                                  if PYTHON_BLOCK.search(p.read_text())])
def test_python_blocks_run_in_order_as_one_script(page, tmp_path):
    script = script_of(page)
    missing = _missing_optional(script)
    if missing:
        pytest.skip(f"{_name(page)} imports {', '.join(missing)}, not installed")
    for folder in ("examples", "docs"):  # paths as from the repository's root
        (tmp_path / folder).symlink_to(ROOT / folder)
    path = tmp_path / page.name.replace(".md", "_md.py")
    path.write_text(script, encoding="utf-8")
    result = subprocess.run([sys.executable, path.name], cwd=tmp_path, capture_output=True,
                            text=True, timeout=600,
                            env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    last = (result.stderr.strip().splitlines() or [""])[-1]
    if result.returncode and last.startswith("stitchmesh.errors.MissingPackageError"):
        pytest.skip(f"{_name(page)}: {last}")
    assert result.returncode == 0, (
        f"a ```python block of {_name(page)} fails (line numbers are the page's):\n"
        f"{result.stderr[-3000:]}")


# -- error samples ----------------------------------------------------------------------
REFUSED = re.compile(r"```toml refused\n(.*?)```\n+```text\n(.*?)\n```", re.S)
ERROR_LINE = re.compile(r"^stitchmesh \w+: error: .*$", re.M)


def refusals() -> list[tuple[str, str]]:
    """(model text, the lines shown) of each refused model of docs/model.md."""
    return REFUSED.findall((ROOT / "docs" / "model.md").read_text(encoding="utf-8"))


def test_every_refused_model_of_the_docs_shows_the_clis_exact_output(tmp_path, monkeypatch):
    examples = refusals()
    assert len(examples) >= 5
    models = tmp_path / "models"
    models.mkdir()
    os.symlink(tmp_path, models / "linked")  # the doc's symbolic link leads out
    monkeypatch.chdir(models)
    for text, shown in examples:
        Path("hostile.toml").write_text(text, encoding="utf-8")
        # the model's own output field where it has one (-o would take its place)
        output = [] if re.search(r"^output\s*=", text, re.M) else ["-o", "out.vtu"]
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
            status = main(["build", "hostile.toml", *output])
        assert (status, stderr.getvalue()) == (2, shown + "\n")
        assert sorted(p.name for p in Path().iterdir()) == ["hostile.toml", "linked"]


def test_every_error_line_of_the_docs_is_a_tested_sample():
    tested = {line for _, shown in refusals() for line in shown.splitlines()}
    for page in PAGES:
        for line in ERROR_LINE.findall(page.read_text(encoding="utf-8")):
            assert line in tested, (f"{_name(page)} shows {line!r}, which no test checks "
                                    "against the CLI's output (see tests/test_docs.py)")


def test_the_errors_section_of_the_model_page_shows_only_tested_samples():
    page = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    section = page.split("\n## Errors\n", 1)[1].split("\n## ", 1)[0]
    fences = re.findall(r"^```(.*)$", section, flags=re.M)[::2]  # the opening fences
    assert fences and set(fences) == {"toml refused", "text"}, fences
    assert fences.count("toml refused") == fences.count("text") >= 8
    tested = {shown for _, shown in refusals()}
    for shown in re.findall(r"```text\n(.*?)\n```", section, flags=re.S):
        assert shown in tested


# -- the README's command table -----------------------------------------------------------
def _subparsers(parser):
    (action,) = [a for a in parser._actions if a.dest == "command"]
    return action.choices


def command_table() -> dict[str, str]:
    """{subcommand: its row of the README's command table (the usage cell)}."""
    rows = re.findall(r"^\| `stitchmesh (\w+)([^|]*(?:\\\|[^|]*)*)` \|", README.read_text(),
                      flags=re.M)
    return {name: usage.replace("\\|", "|") for name, usage in rows}


def options_of(parser) -> list[list[str]]:
    """The option strings of each option `parser`'s --help shows (but -h)."""
    return [list(action.option_strings) for action in parser._actions
            if action.option_strings and action.help != "==SUPPRESS=="
            and "-h" not in action.option_strings]


def test_the_readme_command_table_lists_every_subcommand_and_every_option():
    table = command_table()
    assert sorted(table) == sorted(SUBCOMMANDS), "README's command table: one row a subcommand"
    missing = {}
    for name, parser in _subparsers(build_parser()).items():
        shown = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", table[name]))
        absent = [strings[-1] for strings in options_of(parser) if not shown & set(strings)]
        if absent:
            missing[name] = absent
    assert not missing, ("README.md's command table misses options that --help shows; add "
                         f"them to the command's row: {missing}")


def test_the_readme_command_table_shows_no_option_that_help_does_not():
    table = command_table()
    for name, parser in _subparsers(build_parser()).items():
        known = {s for strings in options_of(parser) for s in strings}
        shown = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", table[name]))
        assert shown <= known, f"README's row of {name} shows {sorted(shown - known)}"


# -- --help is plain text ------------------------------------------------------------------
RST = re.compile(r"``|:[a-z]+:`|`[^`\s][^`]*`")


@pytest.mark.parametrize("command", [None, *SUBCOMMANDS])
def test_help_shows_no_restructuredtext_markup(command):
    parser = build_parser(command)
    text = (_subparsers(parser)[command] if command else parser).format_help()
    assert not RST.search(text), f"{command or 'stitchmesh'} --help shows {RST.search(text)[0]!r}"


# -- docs/gallery.py ------------------------------------------------------------------------
def test_the_gallery_writes_where_it_is_told_and_leaves_the_committed_pictures(tmp_path):
    pytest.importorskip("matplotlib")
    images = ROOT / "docs" / "images"
    before = {p.name: p.stat().st_mtime_ns for p in images.glob("*.png")}
    script = ROOT / "docs" / "gallery.py"
    result = subprocess.run([sys.executable, str(script), "--only", "node_sets.png",
                             "--out", str(tmp_path / "pictures")], capture_output=True,
                            text=True, timeout=300, cwd=tmp_path,
                            env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert result.returncode == 0, result.stderr
    assert [p.name for p in (tmp_path / "pictures").iterdir()] == ["node_sets.png"]
    assert {p.name: p.stat().st_mtime_ns for p in images.glob("*.png")} == before
    spec = importlib.util.spec_from_file_location("gallery", script)
    gallery = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gallery)
    assert gallery.OUT == ROOT / "build" / "gallery"  # by default, not docs/images
    assert {f"{name}" for name in gallery.pictures()} <= set(before)
