"""``stitchmesh sweep``: the table, plot and JSON it writes, bad input (exit 2, one line,
nothing on disk), and Ctrl-C in the middle of a sweep on a local Dask cluster."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_promise import (
    EXAMPLES,
    assert_clean_error,
    blocked,
    environment,
    hidden_files,
    run_main,
)

from stitchmesh.cli import SUBCOMMANDS
from stitchmesh.cli.sweep import main
from stitchmesh.optional import available

PLATE = EXAMPLES / "plate_hole_tension.toml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_registered():
    assert "sweep" in SUBCOMMANDS


def test_the_clis_written_out_default_is_the_librarys():
    from stitchmesh.cli import sweep as cli_sweep
    from stitchmesh.sweep import SCHEDULER_TIMEOUT

    assert cli_sweep.SCHEDULER_TIMEOUT == SCHEDULER_TIMEOUT


def test_sweep_in_this_process_writes_table_plot_and_json(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    status = main([str(PLATE), "--vary", "radius=3:5:3", "--set", "n=4", "--workers", "0",
                   "--quantity", "nodes,max_von_mises", "-o", "r.csv", "--plot", "r.png",
                   "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    report = json.loads(captured.out)
    assert report["vary"] == {"radius": [3, 4, 5]} and report["set"] == {"n": "4"}
    assert (report["variants"], report["ok"], report["failed"], report["computed"]) == (
        3, 2, 1, 3)
    assert report["rows"][2]["error"]["class"] == "ModelError"
    assert report["where"] == "this process" and report["cache"] == ".stitchmesh-cache"
    with open("r.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["ok", "ok", "failed"]
    assert rows[0]["nodes"] == "45"
    assert Path("r.png").read_bytes()[:8] == PNG_MAGIC
    assert len(list(Path(".stitchmesh-cache").glob("*.json"))) == 3
    # the second run takes every variant from the cache
    assert main([str(PLATE), "--vary", "radius=3:5:3", "--set", "n=4", "--workers", "0",
                 "--quantity", "nodes,max_von_mises"]) == 0
    out = capsys.readouterr().out
    assert "0 computed, 3 from the cache" in out
    assert "| 4 | ok | 45 |" in out and "failed: variant 2 (radius=5): ModelError:" in out
    assert not hidden_files(tmp_path)


def test_sweep_on_two_local_dask_workers(tmp_path, capsys):
    pytest.importorskip("distributed")
    pytest.importorskip("pyarrow")
    status = main([str(PLATE), "--vary", "radius=1:2:2", "--vary", "n=4:6:2",
                   "--cache", str(tmp_path / "c"), "-o", str(tmp_path / "r.parquet"),
                   "--quantity", "elements", "--quantity", "max_displacement"])
    out = capsys.readouterr().out
    assert status == 0
    assert "4 variants of radius (2), n (2): 4 ok, 0 failed; 4 computed" in out
    assert "local Dask cluster (2 workers)" in out and f"wrote {tmp_path / 'r.parquet'}" in out
    import pyarrow.parquet as parquet

    table = parquet.read_table(tmp_path / "r.parquet")
    assert table.column("elements").to_pylist() == [32, 72, 32, 72]
    assert table.column("radius").to_pylist() == [1, 1, 2, 2]


@pytest.mark.parametrize("args, match", [
    (["--vary", "radiu=1:2:3"], "no parameter 'radiu' in the model (did you mean 'radius'?)"),
    (["--vary", "radius=1:2"], "--vary: expected START:STOP:COUNT"),
    (["--vary", "radius=1:2:0"], "--vary: expected COUNT to be at least 1"),
    (["--vary", "radius=1:x:3"], "--vary: expected START and STOP to be numbers"),
    (["--vary", "radius=1:2:3", "--vary", "radius=1:2:3"], "varied twice"),
    (["--vary", "radius=1:2:3", "--set", "radius=2"], "both varied and set"),
    (["--vary", "radius=1:2:3", "--quantity", "max_vm"], "unknown quantity 'max_vm'"),
    (["--vary", "radius=1:2:3", "-o", "r.txt"], "-o: the table is written as .csv, .parquet"),
    (["--vary", "radius=1:2:3", "--plot", "p.gif"], "--plot: the plot is written as"),
    (["--vary", "radius=1:2:3", "-o", "same.png", "--plot", "same.png"], "-o:"),
    (["--vary", "radius=1:2:3", "--workers", "-1"], "--workers: expected a number of workers"),
    (["--vary", "radius=1:2:3", "--workers", "100000"],
     "--workers: 100000 local worker processes asked for; at most"),
    (["--vary", "radius=1:2:3", "--scheduler-timeout", "0"], "--scheduler-timeout: expected"),
    pytest.param(["--vary", "radius=1:2:3", "--scheduler", "nonsense://x"],
                 "--scheduler: cannot reach the scheduler at 'nonsense://x'",
                 marks=pytest.mark.skipif(not available("distributed"),
                                          reason="dask[distributed] is not installed")),
    (["--vary", "n=4:8:200000"], "200000 variants asked for"),
])
def test_bad_input_exits_2_with_one_line_and_leaves_nothing(tmp_path, monkeypatch, args,
                                                            match):
    monkeypatch.chdir(tmp_path)
    status, out, err = run_main("sweep", PLATE, *args)
    assert_clean_error(status, err, match=match)
    assert out == "" and list(tmp_path.iterdir()) == []  # no cache, no table, no plot


def test_missing_model_file_exits_2(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, _, err = run_main("sweep", "missing.toml", "--vary", "radius=1:2:3")
    assert_clean_error(status, err, match="missing.toml")
    assert list(tmp_path.iterdir()) == []


def test_cache_that_is_a_file_exits_2(tmp_path):
    (tmp_path / "c").write_text("")
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:3", "--cache",
                              tmp_path / "c")
    assert_clean_error(status, err, match="--cache: exists and is not a directory")


def test_without_dask_or_pyarrow_the_line_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocked(monkeypatch, "distributed")
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:3")
    line = assert_clean_error(status, err, match="pip install 'stitchmesh[sweep]'")
    assert "--workers 0 runs it in this process" in line and "workers=0" not in line
    blocked(monkeypatch, "pyarrow")
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:3", "--workers", "0",
                              "-o", "r.parquet")
    assert_clean_error(status, err, match="writing Parquet needs pyarrow")
    assert list(tmp_path.iterdir()) == []
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:2", "--set", "n=4",
                              "--workers", "0", "--quantity", "nodes", "--no-cache")
    assert status == 0 and list(tmp_path.iterdir()) == []  # --no-cache writes nothing


def test_missing_packages_are_checked_after_the_arguments_and_the_model(tmp_path,
                                                                        monkeypatch):
    """Without Dask, a bad argument or a missing model file is named first, not Dask."""
    monkeypatch.chdir(tmp_path)
    blocked(monkeypatch, "distributed", "dask")
    status, _, err = run_main("sweep", "missing.toml", "--vary", "radius=1:2:3")
    assert_clean_error(status, err, match="missing.toml")
    status, _, err = run_main("sweep", PLATE, "--vary", "radiu=1:2:3")
    assert_clean_error(status, err, match="no parameter 'radiu'")
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:3", "--workers", "-1")
    assert_clean_error(status, err, match="--workers: expected")
    assert list(tmp_path.iterdir()) == []


def test_plot_without_matplotlib_exits_2_before_any_variant_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocked(monkeypatch, "matplotlib")
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:2", "--set", "n=4",
                              "--workers", "0", "--quantity", "nodes", "--plot", "p.png")
    assert_clean_error(status, err, match="sweep --plot needs matplotlib: pip install "
                                          "'stitchmesh[plot]'")
    assert list(tmp_path.iterdir()) == []  # no variant ran: no cache


@pytest.fixture
def silent_port():
    """A loopback port that accepts connections and never answers."""
    import socket

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        yield server.getsockname()[1]


def test_a_scheduler_that_never_answers_times_out(tmp_path, monkeypatch, silent_port):
    pytest.importorskip("distributed")
    monkeypatch.chdir(tmp_path)
    began = time.monotonic()
    status, _, err = run_main("sweep", PLATE, "--vary", "radius=1:2:2", "--scheduler",
                              f"tcp://127.0.0.1:{silent_port}", "--scheduler-timeout", "0.5")
    assert_clean_error(status, err, match=f"--scheduler: cannot reach the scheduler at "
                                          f"'tcp://127.0.0.1:{silent_port}': no answer within "
                                          f"0.5 s")
    assert time.monotonic() - began < 20 and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("answer", [
    b"HTTP/1.1 400 Bad Request\r\nconnection: close\r\n\r\n",  # a proxy in the way
    (24).to_bytes(8, "little") + (1).to_bytes(8, "little") + (8).to_bytes(8, "little")
    + b"\xc1" * 8,  # Dask's framing around bytes that are not msgpack
    (24).to_bytes(8, "little") + (1).to_bytes(8, "little") + (8).to_bytes(8, "little")
    + b"\x93\x01\x02\x03" + bytes(4),  # msgpack that is not a handshake
])
def test_a_scheduler_address_where_something_else_answers(tmp_path, answer):
    """Whatever answers that is not Dask (an HTTP proxy, bytes that are not its protocol):
    exit 2 with one line, no Dask log or traceback (Dask logs undecodable frames as
    CRITICAL and read an HTTP answer as a 3 EiB message), nothing written."""
    import socket
    import threading

    pytest.importorskip("distributed")

    def serve(server):
        while True:
            try:
                connection, _ = server.accept()
            except OSError:
                return
            with connection:
                connection.recv(4096)
                connection.sendall(answer)
                time.sleep(0.5)

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        threading.Thread(target=serve, args=(server,), daemon=True).start()
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        done = subprocess.run(
            [sys.executable, "-m", "stitchmesh.cli", "sweep", str(PLATE), "--vary",
             "radius=1:2:2", "--scheduler", address, "-o", "r.csv"], cwd=tmp_path,
            env=environment(), capture_output=True, text=True, timeout=120)
    assert_clean_error(done.returncode, done.stderr, match=(
        f"--scheduler: cannot reach the scheduler at '{address}': what answers there is not "
        "a Dask scheduler"))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("workers", [
    "0", pytest.param("2", marks=pytest.mark.slow)])  # a cluster start: 10-40 s when busy
def test_ctrl_c_stops_the_sweep_and_the_next_run_resumes(tmp_path, workers):
    """SIGINT to the whole process group (as a terminal sends it): one line, status 130,
    no table, no temporary file; the finished variants are cached and not run again."""
    if workers != "0":
        pytest.importorskip("distributed")
    cache = tmp_path / "cache"
    # 8 variants of about 0.2 s each (n = 24: 1,225 nodes)
    args = [sys.executable, "-m", "stitchmesh.cli", "sweep", str(PLATE), "--vary",
            "radius=0.5:3:8", "--set", "n=24", "--cache", str(cache), "-o",
            str(tmp_path / "r.csv"), "--json", "--workers", workers]
    child = subprocess.Popen(args, cwd=tmp_path, env=environment(), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and child.poll() is None and (
            not cache.is_dir() or len(list(cache.glob("*.json"))) < 2):
        time.sleep(0.05)
    assert child.poll() is None, child.communicate()
    os.killpg(child.pid, signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert_clean_error(child.returncode, err, match="interrupted (SIGINT)", code=130)
    assert out == "" and not (tmp_path / "r.csv").exists() and not hidden_files(tmp_path)
    cached = len(list(cache.glob("*.json")))
    assert 2 <= cached < 8
    done = subprocess.run(args, cwd=tmp_path, env=environment(), capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert (report["computed"], report["cached"], report["ok"]) == (8 - cached, cached, 8)
