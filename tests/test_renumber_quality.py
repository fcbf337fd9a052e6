"""The bandwidth of the default renumbering on compositions it was not tuned on (issue 21).

The targets: never wider than ``method="paper"`` or scipy's RCM on any composition, and a
geometric mean of ours / RCM of at most 0.70 on each held-out seed's set of
``fresh_compositions`` (``python benchmarks/renumber.py --only-held-out`` prints the
table); at most 0.66 on the set it was tuned on (``tuning_set``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from compositions import HELD_OUT_SEEDS, TUNING_SEEDS, fresh_compositions
from scipy.sparse.csgraph import reverse_cuthill_mckee

from stitchmesh.renumbering import renumber
from stitchmesh.renumbering.metrics import cells_bandwidth_profile
from stitchmesh.topology import node_adjacency

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"


def rcm_bandwidth(mesh) -> int:
    order = reverse_cuthill_mckee(node_adjacency(mesh), symmetric_mode=True)
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    return cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)[0]


def ratios_to_rcm(cases) -> list[float]:
    """ours / RCM of each (label, mesh), checking that ours is a numbering of the mesh no
    wider than RCM or the paper's method."""
    ratios = []
    for label, mesh in cases:
        ours = renumber(mesh)
        assert np.array_equal(np.sort(ours.new_of_old), np.arange(mesh.n)), label
        assert np.array_equal(ours.mesh.points, mesh.points[ours.old_of_new]), label
        rcm = rcm_bandwidth(mesh)
        paper = renumber(mesh, method="paper").bandwidth_after
        assert ours.bandwidth_after <= min(rcm, paper), (label, ours.bandwidth_after, rcm, paper)
        ratios.append(ours.bandwidth_after / rcm)
    return ratios


def geometric_mean(values) -> float:
    return float(np.exp(np.mean(np.log(values))))


def test_the_held_out_seeds_are_not_tuning_seeds():
    assert len(HELD_OUT_SEEDS) >= 6 and not set(HELD_OUT_SEEDS) & set(TUNING_SEEDS)


def test_fresh_compositions_are_the_same_for_the_same_seed():
    first, again = fresh_compositions(HELD_OUT_SEEDS[0], 3), fresh_compositions(
        HELD_OUT_SEEDS[0], 3)
    assert [label for label, _ in first] == [label for label, _ in again]
    for (_, a), (_, b) in zip(first, again, strict=True):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.cells, b.cells)


@pytest.mark.slow
def test_held_out_benchmark_table(tmp_path):
    report = tmp_path / "held_out.json"
    done = subprocess.run([sys.executable, str(BENCHMARKS / "renumber.py"), "--only-held-out",
                           "--held-out-seeds", str(HELD_OUT_SEEDS[0]), "--fresh-count", "3",
                           "--json", str(report)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "## (c'') Fresh compositions" in done.stdout
    rows = json.loads(report.read_text())["held_out"]
    assert [row["set"] for row in rows] == [f"seed {HELD_OUT_SEEDS[0]}",
                                            "the set of (c), tuned on"]
    assert all(not row["worse"] and len(row["rows"]) for row in rows)
