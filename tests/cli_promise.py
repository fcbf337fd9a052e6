"""The command line's promise, checked from outside and inside.

Bad input exits with status 2 and one line on stderr, success with 0; no
traceback; nothing partial (no hidden temporary file) left on disk.
"""

import io
import os
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

ROOT = Path(__file__).parents[1]
EXAMPLES = ROOT / "examples"


def environment() -> dict:
    """The environment of a child ``stitchmesh``: this tree's sources first."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT / "src"), *filter(None, [env.get("PYTHONPATH")])])
    return env


def run_cli(*args, cwd=None, timeout=120, stdin=subprocess.DEVNULL):
    """Run ``python -m stitchmesh.cli ARGS``; return (status, stdout, stderr)."""
    done = subprocess.run([sys.executable, "-m", "stitchmesh.cli", *map(str, args)],
                          cwd=cwd, env=environment(), capture_output=True, text=True,
                          timeout=timeout, stdin=stdin)
    return done.returncode, done.stdout, done.stderr


def run_main(*args):
    """``main(ARGS)`` in this process; return (status, stdout, stderr)."""
    from stitchmesh.cli import main

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


def hidden_files(directory) -> list[str]:
    """Temporary files of unfinished writes in `directory` (recursively)."""
    return sorted(str(p) for p in Path(directory).rglob(".*.tmp"))


def assert_clean_error(status, stderr, *, match=None, code=2):
    """Exit status `code`, exactly one line on stderr, no traceback, `match` in it."""
    lines = stderr.splitlines()
    assert status == code, stderr
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    if match is not None:
        assert match in lines[0], lines[0]
    return lines[0]


def blocked(monkeypatch, *names):
    """Hide packages (and their loaded submodules) from imports, as if not installed."""
    for name in names:
        for loaded in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
            monkeypatch.setitem(sys.modules, loaded, None)
        monkeypatch.setitem(sys.modules, name, None)
