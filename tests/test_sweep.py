"""Parameter sweeps (stitchmesh.sweep): ranges, plans, cache keys, running on a real local
Dask cluster (loopback only), failures recorded, resuming from the cache, tables, plots."""

import csv
import json
import os
import sys
from pathlib import Path

import pytest

from stitchmesh.errors import (
    InputError,
    MissingPackageError,
    ModelError,
    OutputPathError,
    ParameterError,
    ResourceError,
)
from stitchmesh.fem.modelfile import load_problem, solve_problem
from stitchmesh.sweep import (
    Range,
    check_scheduler,
    check_workers,
    default_quantities,
    local_cluster,
    max_local_workers,
    parse_quantities,
    plan_sweep,
    run_sweep,
    run_variant,
    sweep_figure,
    table_columns,
    variant_key,
    write_table,
)

EXAMPLES = Path(__file__).parents[1] / "examples"
PLATE = EXAMPLES / "plate_hole_tension.toml"
SMALL = {"n": 4}
"""Coarse variants of the plate (45 nodes): each solves in milliseconds."""

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def hidden_files(directory):
    return sorted(str(p) for p in Path(directory).rglob(".*.tmp"))


@pytest.fixture(scope="module")
def cluster():
    """A real Dask cluster of 2 worker processes on the loopback interface."""
    pytest.importorskip("distributed")
    local = local_cluster(2)
    with local:
        yield local


# -- ranges and quantities ------------------------------------------------------------------
def test_range_values_are_evenly_spaced_and_whole_numbers_are_ints():
    assert Range.parse("radius=0.5:2.5:5").values == (0.5, 1.0, 1.5, 2.0, 2.5)
    values = Range.parse("n=4:12:5").values
    assert values == (4, 6, 8, 10, 12) and all(isinstance(v, int) for v in values)
    assert Range.parse(" r = 3 : 9 : 1 ").values == (3,)
    assert Range.parse("r=2:1:3").values == (2, 1.5, 1)


@pytest.mark.parametrize("text, detail", [
    ("radius", "expected NAME=START:STOP:COUNT"),
    ("=1:2:3", "expected NAME=START:STOP:COUNT"),
    ("radius=1:2", "expected START:STOP:COUNT"),
    ("radius=1:2:3:4", "expected START:STOP:COUNT"),
    ("radius=1::3", "expected START:STOP:COUNT"),
    ("radius=a:2:3", "numbers"),
    ("radius=1:inf:3", "finite"),
    ("radius=1:2:2.5", "whole number"),
    ("radius=1:2:0", "at least 1"),
    ("radius=1:2:-3", "at least 1"),
])
def test_bad_ranges_name_the_text(text, detail):
    with pytest.raises(ParameterError) as caught:
        Range.parse(text, field="--vary")
    assert caught.value.field == "--vary" and caught.value.value == text
    assert detail in str(caught.value)


def test_quantities_are_checked():
    assert parse_quantities(["nodes,max_von_mises", "stress:top:xx"]) == (
        "nodes", "max_von_mises", "stress:top:xx")
    for bad, detail in [(["max_vonmises"], "did you mean 'max_von_mises'"),
                        (["nodes,,elements"], "separated by commas"),
                        (["nodes", "nodes"], "twice"), (["stress:top:qq"], "component")]:
        with pytest.raises(ParameterError, match=detail) as caught:
            parse_quantities(bad)
        assert caught.value.field == "quantity"


def test_default_quantities_solve_only_a_model_with_material(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")])
    assert plan.settings.quantities == default_quantities(plan.variants[0].model) == (
        "nodes", "elements", "bandwidth", "max_displacement", "max_von_mises")
    assert plan.settings.solve
    geometry = tmp_path / "geometry.toml"
    geometry.write_text(PLATE.read_text().split("[material]")[0])
    plan = plan_sweep(geometry, [Range.parse("radius=1:2:2")])
    assert plan.settings.quantities == ("nodes", "elements", "bandwidth")
    assert not plan.settings.solve and plan.variants[0].problem is None


# -- plans ----------------------------------------------------------------------------------
def test_plan_refuses_bad_input_before_any_work(tmp_path):
    with pytest.raises(ParameterError, match="did you mean 'radius'") as caught:
        plan_sweep(PLATE, [Range.parse("radiu=1:2:3")])
    assert caught.value.field == "vary" and caught.value.file == str(PLATE)
    with pytest.raises(ParameterError, match="varied twice"):
        plan_sweep(PLATE, [Range.parse("n=4:6:2"), Range.parse("n=4:8:3")])
    with pytest.raises(ParameterError, match="both varied and set"):
        plan_sweep(PLATE, [Range.parse("n=4:6:2")], fixed={"n": 4})
    with pytest.raises(ParameterError, match="at least one parameter"):
        plan_sweep(PLATE, [])
    with pytest.raises(ResourceError) as caught:
        plan_sweep(PLATE, [Range.parse("n=4:8:1000"), Range.parse("radius=1:2:1000")])
    assert caught.value.estimate == 1_000_000
    with pytest.raises(FileNotFoundError):
        plan_sweep(tmp_path / "missing.toml", [Range.parse("n=4:6:2")])
    no_parameters = tmp_path / "plain.toml"
    no_parameters.write_text((EXAMPLES / "paper_example1.toml").read_text())
    with pytest.raises(ParameterError, match="no \\[parameters\\] table"):
        plan_sweep(no_parameters, [Range.parse("n=4:6:2")])
    with pytest.raises(ModelError):  # the file as written must read (here: --set)
        plan_sweep(PLATE, [Range.parse("n=4:6:2")], fixed={"radius": "1 +"})


def test_every_combination_is_one_variant_last_range_fastest():
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2"), Range.parse("n=4:8:3")],
                      ["nodes"])
    assert [dict(v.parameters) for v in plan.variants] == [
        {"radius": r, "n": n} for r in (1, 2) for n in (4, 6, 8)]
    assert [v.index for v in plan.variants] == list(range(6))
    assert plan.variants[4].model.parameters["n"] == 6


def test_cache_key_is_the_resolved_model(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("side=5:6:2"), Range.parse("radius=1:2:2")],
                      ["nodes"])
    keys = [v.key for v in plan.variants]
    assert len(set(keys)) == 4
    # the same model under another file name and description has the same key
    copy = tmp_path / "copy.toml"
    copy.write_text(PLATE.read_text().replace('name = "plate_hole_tension"',
                                              'name = "plate_hole_tension"\n'
                                              'description = "a copy"'))
    again = plan_sweep(copy, [Range.parse("side=5:6:2"), Range.parse("radius=1:2:2")],
                       ["nodes"])
    assert [v.key for v in again.variants] == keys
    # another quantity, solver or refinement is another key
    other = plan_sweep(PLATE, [Range.parse("side=5:6:2"), Range.parse("radius=1:2:2")],
                       ["elements"])
    assert not set(v.key for v in other.variants) & set(keys)
    model = plan.variants[0].model
    assert variant_key(model, plan.settings) == keys[0]


def test_a_parameter_that_changes_nothing_resolves_to_the_same_key(tmp_path):
    path = tmp_path / "unused.toml"
    path.write_text(PLATE.read_text().replace("side = 5.0", "side = 5.0\nunused = 1"))
    plan = plan_sweep(path, [Range.parse("unused=1:3:3")], ["nodes"], fixed=SMALL)
    assert len({v.key for v in plan.variants}) == 1
    result = run_sweep(plan, workers=0, cache=tmp_path / "cache")  # one build for the three
    assert result.computed == 1 and [row["nodes"] for row in result.rows] == [45] * 3
    assert [row["unused"] for row in result.rows] == [1, 2, 3]
    assert len(list((tmp_path / "cache").glob("*.json"))) == 1


def test_the_same_model_twice_is_one_dask_task(cluster):
    plan = plan_sweep(PLATE, [Range.parse("n=4:4:2")], ["nodes"])
    result = run_sweep(plan, scheduler=cluster.scheduler_address)
    assert result.computed == 1 and [row["nodes"] for row in result.rows] == [45, 45]


# -- running --------------------------------------------------------------------------------
def _direct(parameters):
    build, problem = load_problem(PLATE, parameters=parameters)
    return build, solve_problem(build.mesh, problem)


def test_failures_are_recorded_and_the_others_go_on(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=3:5:3")], fixed=SMALL)
    result = run_sweep(plan, workers=0, cache=tmp_path / "cache")
    assert [row["status"] for row in result.rows] == ["ok", "ok", "failed"]
    failed = result.rows[2]
    assert failed["error"]["class"] == "ModelError"
    assert failed["error"]["field"] == "subarea[1].notch_radii"
    assert failed["error"]["line"] is not None and "fits" in failed["error"]["message"]
    assert failed["nodes"] is None and failed["max_von_mises"] is None
    build, solution = _direct({"radius": 4, **SMALL})
    ok = result.rows[1]
    assert (ok["nodes"], ok["elements"]) == (build.mesh.n, build.mesh.m)
    assert ok["bandwidth"] == build.after["bandwidth"]
    assert ok["max_von_mises"] == pytest.approx(solution.summary()["max_von_mises"], rel=1e-12)
    assert ok["worker"].endswith(f":{os.getpid()}")
    assert (result.count("ok"), result.count("failed"), result.computed) == (2, 1, 3)
    assert result.cached == 0


def test_a_variant_that_does_not_resolve_is_a_failure_too():
    # n = 5.5 is no integer: the divisions of the model do not resolve
    plan = plan_sweep(PLATE, [Range.parse("n=4:7:3")], ["nodes"])
    assert plan.variants[1].key is None and plan.variants[1].failure["field"].endswith(
        "divisions")
    result = run_sweep(plan, workers=0)
    assert [row["status"] for row in result.rows] == ["ok", "failed", "ok"]
    assert "integer" in result.rows[1]["error"]["message"]


def test_a_bug_in_one_variant_is_an_error_not_cached(tmp_path, monkeypatch):
    import stitchmesh.model as model_package

    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")], ["nodes"], fixed=SMALL)
    real = model_package.build_model

    def flaky(model, **kwargs):
        if model.parameters["radius"] == 2:
            raise RuntimeError("a bug")
        return real(model, **kwargs)

    monkeypatch.setattr(model_package, "build_model", flaky)
    result = run_sweep(plan, workers=0, cache=tmp_path)
    assert [row["status"] for row in result.rows] == ["ok", "error"]
    assert result.rows[1]["error"] == {"class": "RuntimeError", "message": "a bug"}
    assert len(list(tmp_path.glob("*.json"))) == 1  # the error is run again next time
    monkeypatch.setattr(model_package, "build_model", real)
    again = run_sweep(plan, workers=0, cache=tmp_path)
    assert [row["cached"] for row in again.rows] == [True, False]
    assert again.rows[1]["status"] == "ok"


def test_run_variant_never_raises():
    plan = plan_sweep(PLATE, [Range.parse("radius=5:5:1")], ["nodes"])
    record = run_variant(plan.variants[0].model, None, plan.text, plan.settings)
    assert record["status"] == "failed" and record["values"] == {}


def test_dask_workers_give_the_serial_results(cluster, tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:5:5"), Range.parse("n=4:6:2")],
                      ["nodes", "bandwidth", "max_von_mises", "stress:top:xx"])
    serial = run_sweep(plan, workers=0)
    parallel = run_sweep(plan, scheduler=cluster.scheduler_address, cache=tmp_path / "cache")
    assert parallel.where == f"Dask scheduler {cluster.scheduler_address}"
    strip = ("seconds", "cpu_seconds", "worker", "cached")
    assert [{k: v for k, v in r.items() if k not in strip} for r in parallel.rows] == [
        {k: v for k, v in r.items() if k not in strip} for r in serial.rows]
    workers = {row["worker"] for row in parallel.rows if row["status"] == "ok"}
    assert workers and not any(w.endswith(f":{os.getpid()}") for w in workers)
    assert parallel.count("failed") == 2 and len(list((tmp_path / "cache").glob("*.json"))) == 10
    assert not hidden_files(tmp_path)


class _StopAfter:
    """A progress bar that raises KeyboardInterrupt after `limit` finished variants (as
    Ctrl-C would in the middle of a sweep)."""

    def __init__(self, limit):
        self.limit, self.seen = limit, 0

    def __call__(self, desc, total, unit):
        from contextlib import nullcontext

        return nullcontext(self)

    def update(self, n=1):
        self.seen += n
        if self.seen >= self.limit:
            raise KeyboardInterrupt


def test_an_interrupted_sweep_resumes_without_recomputing(cluster, tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:5:9")], ["nodes", "max_von_mises"],
                      fixed=SMALL)
    cache = tmp_path / "cache"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(plan, scheduler=cluster.scheduler_address, cache=cache,
                  progress=_StopAfter(3))
    done = {p.stem for p in cache.glob("*.json")}
    assert 3 <= len(done) < 9 and not hidden_files(tmp_path)
    result = run_sweep(plan, scheduler=cluster.scheduler_address, cache=cache)
    recomputed = [row["key"] for row in result.rows if not row["cached"]]
    assert len(recomputed) == 9 - len(done) and not set(recomputed) & done
    again = run_sweep(plan, scheduler=cluster.scheduler_address, cache=cache)
    assert again.computed == 0 and again.where.startswith("nothing to run")
    assert [r["max_von_mises"] for r in again.rows] == [r["max_von_mises"] for r in result.rows]
    assert result.rows[-1]["status"] == again.rows[-1]["status"] == "failed"  # radius 5


def test_a_damaged_cache_file_is_computed_again(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")], ["nodes"], fixed=SMALL)
    run_sweep(plan, workers=0, cache=tmp_path)
    (tmp_path / f"{plan.variants[0].key}.json").write_text("{not json")
    result = run_sweep(plan, workers=0, cache=tmp_path)
    assert [row["cached"] for row in result.rows] == [False, True]
    record = json.loads((tmp_path / f"{plan.variants[0].key}.json").read_text())
    assert record["values"] == {"nodes": 45} and record["key"] == plan.variants[0].key


def test_cache_directory_is_checked_and_made_only_when_written(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")], ["nodes"], fixed=SMALL)
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OutputPathError):
        run_sweep(plan, workers=0, cache=blocker)
    with pytest.raises(OutputPathError):
        run_sweep(plan, workers=0, cache=blocker / "below")
    with pytest.raises(ParameterError):
        run_sweep(plan, workers=-1, cache=tmp_path / "never")
    assert not (tmp_path / "never").exists()
    run_sweep(plan, workers=0, cache=tmp_path / "deep" / "cache")
    assert len(list((tmp_path / "deep" / "cache").glob("*.json"))) == 2


def test_without_dask_only_the_in_process_sweep_runs(monkeypatch):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")], ["nodes"], fixed=SMALL)
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingPackageError,
                       match=r"pip install 'stitchmesh\[sweep\]'") as caught:
        run_sweep(plan, workers=2)
    assert isinstance(caught.value, InputError) and "\n" not in str(caught.value)
    assert caught.value.package == "dask[distributed]" and caught.value.extra == "sweep"
    assert run_sweep(plan, workers=0).count("ok") == 2


def test_workers_are_bounded_before_anything_starts(tmp_path):
    plan = plan_sweep(PLATE, [Range.parse("radius=1:2:2")], ["nodes"], fixed=SMALL)
    limit = max_local_workers()
    assert limit >= 8 and check_workers(limit) == limit and check_workers(0) == 0
    with pytest.raises(ResourceError, match=f"at most {limit}") as caught:
        run_sweep(plan, workers=100_000, cache=tmp_path / "never")
    assert (caught.value.estimate, caught.value.limit) == (100_000, limit)
    assert "scheduler" in str(caught.value) and not (tmp_path / "never").exists()
    for bad in (-1, 2.0, True, "2"):
        with pytest.raises(ParameterError):
            check_workers(bad)


def test_a_scheduler_that_cannot_be_reached_is_named_within_the_timeout():
    """Loopback only: a port that accepts and never answers, one that answers bytes that
    are not Dask's (Dask read them as a 3 EiB message), one where nothing listens."""
    import socket
    import threading
    import time

    pytest.importorskip("distributed")
    with socket.socket() as silent, socket.socket() as talker, socket.socket() as closed:
        for server in (silent, talker, closed):
            server.bind(("127.0.0.1", 0))
        silent.listen(8)
        talker.listen(8)
        closed_port = closed.getsockname()[1]
        closed.close()

        def answer():
            connection, _ = talker.accept()
            with connection:
                connection.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" * 8)
                time.sleep(2)

        threading.Thread(target=answer, daemon=True).start()
        cases = [(silent.getsockname()[1], "no answer within 0.5 s"),
                 (talker.getsockname()[1], "is not a Dask scheduler"),
                 (closed_port, "")]
        for port, reason in cases:
            address = f"tcp://127.0.0.1:{port}"
            began = time.monotonic()
            with pytest.raises(ParameterError, match="cannot reach the scheduler at") as caught:
                check_scheduler(address, timeout=0.5)
            assert reason in str(caught.value) and caught.value.value == address
            assert time.monotonic() - began < 10
    with pytest.raises(ParameterError, match="positive number of seconds"):
        check_scheduler("tcp://127.0.0.1:1", timeout=0)


# -- tables and plots -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def swept():
    plan = plan_sweep(PLATE, [Range.parse("radius=3:5:3"), Range.parse("n=4:6:2")],
                      ["nodes", "max_von_mises"])
    return run_sweep(plan, workers=0)


def test_csv_table(swept, tmp_path):
    write_table(swept, tmp_path / "r.csv")
    with open(tmp_path / "r.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["index", "radius", "n", "status", "nodes", "max_von_mises",
                             "error_class", "error", "error_field", "error_value", "seconds",
                             "cpu_seconds", "worker", "cached", "key"]
    assert [(r["radius"], r["n"], r["status"]) for r in rows] == [
        ("3", "4", "ok"), ("3", "6", "ok"), ("4", "4", "ok"), ("4", "6", "ok"),
        ("5", "4", "failed"), ("5", "6", "failed")]
    assert float(rows[1]["max_von_mises"]) == swept.rows[1]["max_von_mises"]  # exact repr
    assert rows[4]["error_class"] == "ModelError" and rows[4]["nodes"] == ""
    assert rows[4]["error_field"] == "subarea[1].notch_radii"
    assert not hidden_files(tmp_path)


def test_parquet_table(swept, tmp_path):
    parquet = pytest.importorskip("pyarrow.parquet")
    write_table(swept, tmp_path / "r.parquet")
    table = parquet.read_table(tmp_path / "r.parquet")
    assert table.column_names == list(table_columns(swept))
    assert str(table.schema.field("nodes").type) == "int64"
    assert str(table.schema.field("max_von_mises").type) == "double"
    assert table.column("max_von_mises").to_pylist() == [r["max_von_mises"] for r in swept.rows]
    assert table.column("status").to_pylist()[-1] == "failed"
    assert table.column("nodes").null_count == 2


def test_table_extension_is_checked(swept, tmp_path):
    with pytest.raises(ParameterError, match=".csv, .parquet"):
        write_table(swept, tmp_path / "r.txt")
    assert not list(tmp_path.iterdir())


def test_plot_is_a_png(swept, tmp_path):
    pytest.importorskip("matplotlib")
    from stitchmesh.plot import save_figure

    figure = sweep_figure(swept)
    assert len(figure.axes) == 4  # 2 quantities x 2 parameters
    assert figure.axes[0].get_xlabel() == "radius"
    assert figure.axes[1].get_xlabel() == "n"
    save_figure(figure, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").read_bytes()[:8] == PNG_MAGIC


@pytest.mark.slow
def test_benchmark_runs_on_a_small_sweep():
    import subprocess

    pytest.importorskip("distributed")
    script = Path(__file__).parents[1] / "benchmarks" / "sweep.py"
    done = subprocess.run([sys.executable, str(script), "--variants", "2", "--n", "4",
                           "--repeat", "1", "--tiny", "4", "--json"], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert [row["run"] for row in data["best"]] == ["serial", "dask 2"]
    assert data["best"][1]["processes"] >= 1 and data["best"][0]["speedup"] == 1
    assert data["task_overhead"]["variants"] == 4


def test_local_workers_have_one_blas_thread_and_glibcs_own_trimming(cluster):
    from distributed import Client

    def environment():
        import os

        return os.environ.get("OMP_NUM_THREADS"), os.environ.get("MALLOC_TRIM_THRESHOLD_")

    with Client(cluster) as client:
        seen = client.run(environment)
    expected = ("1", os.environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert len(seen) == 2 and set(seen.values()) == {expected}


def test_a_busy_dashboard_port_gives_no_warning(recwarn):
    import socket

    pytest.importorskip("distributed")
    with socket.socket() as busy:
        try:
            busy.bind(("127.0.0.1", 8787))
        except OSError:
            pass  # another cluster has it: the same case
        busy.listen()
        with local_cluster(1) as local:
            assert local.scheduler_address.startswith("tcp://127.0.0.1:")
    assert not [w for w in recwarn if "already in use" in str(w.message)]


def test_the_bar_counts_done_failed_and_remaining():
    from contextlib import nullcontext

    class Bar:
        def __init__(self):
            self.n, self.shown = 0, []

        def update(self, n=1):
            self.n += n

        def set_postfix_str(self, text):
            self.shown.append((self.n, text))

    bar = Bar()
    asked = []

    def progress(desc, total, unit):
        asked.append((desc, total, unit))
        return nullcontext(bar)

    plan = plan_sweep(PLATE, [Range.parse("radius=4:5:2")], ["nodes"], fixed=SMALL)
    run_sweep(plan, workers=0, progress=progress)
    assert asked == [("sweep", 2, "variant")]
    assert bar.shown == [(0, "done 0, failed 0, remaining 2"),
                         (1, "done 1, failed 0, remaining 1"),
                         (2, "done 1, failed 1, remaining 0")]
