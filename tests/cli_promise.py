"""The command line's promise, checked from outside and inside.

Bad input exits with status 2 and one line on stderr, success with 0; no
traceback; nothing partial (no hidden temporary file) left on disk.
"""

import io
import os
import subprocess
import sys
import time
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


_STAGE_HARNESS = """\
import importlib
import sys
import time

from stitchmesh.cli import main

module, name = {targets!r}[sys.argv[1]]
module = importlib.import_module(module)
original = getattr(module, name)

def marked(*args, **kwargs):
    # the stage's work, repeated for up to 30 s: the signal lands inside it however fast
    # or slow the machine is
    print("STAGE", file=sys.stderr, flush=True)
    until = time.monotonic() + 30.0
    result = original(*args, **kwargs)
    while time.monotonic() < until:
        result = original(*args, **kwargs)
    return result

setattr(module, name, marked)
sys.argv = ["stitchmesh", *sys.argv[2:]]  # as the stitchmesh command runs it
sys.exit(main())
"""


def interrupt_stage(folder: Path, targets: dict, stage: str, args, signum: int,
                    wait: float) -> tuple[int, float, str]:
    """Run the stitchmesh command `args` with the function ``targets[stage] = (module,
    name)`` repeated for up to 30 s (so that the signal lands inside the stage however fast
    or slow the machine is), and send `signum` `wait` seconds after it began: the exit
    status, the seconds from the signal to the exit, and stderr after the stage began."""
    harness = folder / "harness.py"
    harness.write_text(_STAGE_HARNESS.format(targets=targets))
    process = subprocess.Popen([sys.executable, str(harness), stage, "-q", *map(str, args)],
                               stderr=subprocess.PIPE, text=True, env=environment())
    for line in process.stderr:
        if line.startswith("STAGE"):
            break
    time.sleep(wait)
    sent = time.perf_counter()
    process.send_signal(signum)
    rest = process.stderr.read()
    status = process.wait(timeout=120)
    return status, time.perf_counter() - sent, rest


def allowed_delay() -> float:
    """Seconds from a signal to the exit: 1 s on an idle machine, scaled by the load per
    core beyond 1 (a busy machine delays every process, the exit too)."""
    return max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1))
