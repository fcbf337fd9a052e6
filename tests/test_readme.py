"""The README's first command prints what it shows; its examples table is what they build.

(Its Python example runs in tests/test_docs.py, with those of docs/.)"""

import re
from pathlib import Path

from stitchmesh.cli import main

README = Path(__file__).parents[1] / "README.md"


def test_first_command_prints_the_table_shown(tmp_path, capsys):
    example = Path(__file__).parents[1] / "examples" / "paper_example2.toml"
    assert main(["build", str(example), "-o", str(tmp_path / "example2.vtu")]) == 0
    printed = capsys.readouterr().out
    shown = README.read_text().split("```\n   No  subarea", 1)[1].split("```", 1)[0]
    table_rows = [line for line in ("   No  subarea" + shown).splitlines()
                  if line.strip().startswith(("No", "1", "2", "3", "4", "5", "6", "total"))]
    for row in table_rows:
        assert row in printed


def test_examples_table_shows_what_the_examples_build():
    from stitchmesh.model import build_model, load_model

    examples = Path(__file__).parents[1] / "examples"
    rows = re.findall(r"^\| `(\w+\.toml)` \| [^\n]*? \| (\d+) \| (\d+) \| (\d+) → (\d+) \|$",
                      README.read_text(), flags=re.M)
    assert {name for name, *_ in rows} == {p.name for p in examples.glob("*.toml")}
    for name, n, m, before, after in rows:
        result = build_model(load_model(examples / name))
        shown = tuple(int(x) for x in (n, m, before, after))
        built = (result.mesh.n, result.mesh.m, result.renumbered.bandwidth_before,
                 result.renumbered.bandwidth_after)
        assert built == shown, name
