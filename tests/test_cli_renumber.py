"""Tests of ``stitchmesh renumber`` (run through ``stitchmesh.cli.main``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp

from stitchmesh import Mesh, box, quadrilateral
from stitchmesh.cli import main
from stitchmesh.io import read, write
from stitchmesh.metrics import bandwidth, profile
from stitchmesh.topology import node_adjacency

MATRICES = Path(__file__).parent / "data"  # public Harwell-Boeing patterns (see its README)
KEYS = {"bandwidth_before", "bandwidth_after", "half_bandwidth_before", "half_bandwidth_after",
        "profile_before", "profile_after", "front", "candidates", "seconds"}


def run_json(capsys, argv) -> dict:
    capsys.readouterr()
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1  # one JSON object on one line
    return json.loads(out)


@pytest.mark.parametrize("method", ["frontal", "paper"])
def test_mtx_round_trip(tmp_path, capsys, method):
    source = MATRICES / "dwt_245.mtx"
    target = tmp_path / "renumbered.mtx"
    facts = run_json(capsys, ["renumber", str(source), "-o", str(target), "--json",
                              "--method", method])
    assert KEYS <= set(facts)
    assert facts["mode"] == "pattern" and facts["method"] == method
    original = scipy.io.mmread(source)
    permuted = scipy.io.mmread(target)
    assert scipy.io.mminfo(target)[3:] == scipy.io.mminfo(source)[3:]  # field and symmetry
    assert permuted.shape == original.shape and permuted.nnz == original.nnz
    assert facts["bandwidth_before"] == bandwidth(original)
    assert facts["bandwidth_after"] == bandwidth(permuted)
    assert facts["profile_after"] == profile(permuted)
    assert facts["half_bandwidth_after"] == facts["bandwidth_after"] + 1
    assert facts["bandwidth_after"] < facts["bandwidth_before"]
    assert facts["front"]["name"] and facts["front"]["kind"] in ("peripheral", "low_degree")
    assert len(facts["candidates"]) > 1
    assert sum(row["winner"] for row in facts["candidates"]) == 1
    # Same graph up to a permutation: the sorted degree sequences agree.
    degree = np.sort(np.diff((original + original.T).tocsr().indptr))
    assert np.array_equal(np.sort(np.diff((permuted + permuted.T).tocsr().indptr)), degree)
    assert not list(tmp_path.glob(".*.tmp"))  # the atomic write left nothing behind


def test_mtx_with_values_and_dofs(tmp_path, capsys):
    a = sp.random(20, 20, density=0.15, random_state=5, format="csr")
    a = (a + a.T + sp.eye(20)).tocoo()
    source, target = tmp_path / "a.mtx", tmp_path / "b.mtx"
    scipy.io.mmwrite(source, a, symmetry="symmetric")
    facts = run_json(capsys, ["renumber", str(source), "-o", str(target), "--json",
                              "--dofs-per-node", "3"])
    assert facts["dofs_per_node"] == 3
    assert facts["half_bandwidth_after"] == 3 * (facts["bandwidth_after"] + 1)
    b = scipy.io.mmread(target).toarray()
    assert np.isclose(np.sort(b.ravel()), np.sort(a.toarray().ravel())).all()
    assert np.isclose(np.trace(b), np.trace(a.toarray()))


def test_mesh_round_trip(tmp_path, capsys):
    mesh = box(size=(4.0, 1.0, 1.0), divisions=(8, 2, 2))
    scramble = np.random.default_rng(0).permutation(mesh.n)
    inverse = np.argsort(scramble)
    scrambled = Mesh(mesh.points[scramble], inverse[mesh.cells], mesh.cell_type,
                     {k: inverse[v] for k, v in mesh.node_sets.items()}, name="bar")
    source, target = tmp_path / "bar.vtu", tmp_path / "bar_renumbered.vtu"
    write(scrambled, source)
    facts = run_json(capsys, ["renumber", str(source), "-o", str(target), "--json"])
    assert KEYS <= set(facts)
    assert facts["mode"] == "mesh" and facts["n"] == mesh.n and facts["m"] == mesh.m
    result = read(target)
    assert result.n == mesh.n and result.m == mesh.m
    assert facts["bandwidth_after"] == bandwidth(result) == 3 * 3 + 3 + 1
    assert facts["bandwidth_before"] == bandwidth(read(source))
    assert facts["half_bandwidth_after"] == 3 * (facts["bandwidth_after"] + 1)
    # Same geometry: the same set of points, and the same adjacency up to the permutation.
    assert np.allclose(np.sort(result.points, axis=0), np.sort(mesh.points, axis=0))
    assert node_adjacency(result).nnz == node_adjacency(mesh).nnz
    assert set(result.node_sets) >= {"xmin", "xmax"}


def test_summary_output(tmp_path, capsys):
    mesh = quadrilateral([(0, 0), (6, 0), (6, 2), (0, 2)], (6, 2))
    source, target = tmp_path / "strip.vtu", tmp_path / "out.vtu"
    write(mesh, source)
    capsys.readouterr()
    assert main(["renumber", str(source), "-o", str(target), "--method", "paper"]) == 0
    out = capsys.readouterr().out
    assert "bandwidth" in out and "winning front" in out and "(winner)" in out
    assert target.exists()


def test_errors(tmp_path, capsys):
    missing = tmp_path / "missing.mtx"
    assert main(["renumber", str(missing), "-o", str(tmp_path / "x.mtx")]) == 2
    assert "renumber: error" in capsys.readouterr().err
    source = MATRICES / "can_24.mtx"
    assert main(["renumber", str(source), "-o", str(tmp_path / "x.mtx"),
                 "--dofs-per-node", "0"]) == 2
    assert "--dofs-per-node" in capsys.readouterr().err
    assert main(["renumber", str(source), "-o", str(tmp_path / "no" / "x.mtx")]) == 2
    assert "does not exist" in capsys.readouterr().err
    garbage = tmp_path / "garbage.mtx"
    garbage.write_text("not a matrix\n")
    assert main(["renumber", str(garbage), "-o", str(tmp_path / "y.mtx")]) == 2
    assert main(["renumber", str(source), "-o", str(tmp_path / "z.mtx"),
                 "--method", "rcm"]) == 2  # argparse rejects the choice
    assert not (tmp_path / "z.mtx").exists()


def test_the_table_names_the_order_of_every_row(tmp_path, capsys):
    # A front is run in several orders: each row says which (the table once listed
    # "surface 2" three times alike).
    source, target = tmp_path / "box.vtu", tmp_path / "out.vtu"
    write(box(divisions=(4, 3, 2)), source)
    capsys.readouterr()
    assert main(["renumber", str(source), "-o", str(target)]) == 0
    lines = capsys.readouterr().out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("front "))
    assert lines[header].split()[:3] == ["front", "order", "kind"]
    rows = [line for line in lines[header + 1:] if line and not line.startswith(("...",
                                                                                 "order:"))]
    keys = [(line[:40].strip(), line[41:49].strip()) for line in rows]
    assert len(set(keys)) == len(keys)  # (front, order) tells every row apart
    assert {order for _, order in keys} <= {"found", "cm", "nearest", "bfs", "rcm"}
    fronts = [front for front, _ in keys]
    assert any(fronts.count(front) > 1 for front in fronts)  # one front, several orders
    legend = next(line for line in lines if line.startswith("order: "))
    assert all(f"{order} = " in legend for _, order in keys)
    winning = next(line for line in lines if line.startswith("winning front"))
    assert ", order " in winning
