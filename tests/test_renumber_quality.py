"""The bandwidth of the default renumbering on compositions it was not tuned on (issue 21),
and the combined level structures (stitchmesh.renumbering.combined) that help it there.

The targets: never wider than ``method="paper"`` or scipy's RCM on any composition, and a
geometric mean of ours / RCM of at most 0.70 on each held-out seed's set of
``fresh_compositions`` (``python benchmarks/renumber.py --only-held-out`` prints the
table); at most 0.66 on the set it was tuned on (``tuning_set``).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from compositions import (
    HELD_OUT_SEEDS,
    TUNING_SEEDS,
    fresh_compositions,
    random_composition,
    tuning_set,
)
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import reverse_cuthill_mckee

from stitchmesh.renumbering import (
    RenumberOptions,
    candidate_fronts,
    renumber,
    renumber_pattern,
)
from stitchmesh.renumbering._levels import Component
from stitchmesh.renumbering.breadth import BreadthFirst
from stitchmesh.renumbering.combined import (
    combined_levels,
    combined_numberings,
    distances,
    level_numbering,
)
from stitchmesh.renumbering.metrics import cells_bandwidth_profile
from stitchmesh.renumbering.options import LARGE_COMPONENT, resolve_options
from stitchmesh.renumbering.search import number_components
from stitchmesh.topology import node_adjacency, node_graphs, pattern_components

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"


def rcm_bandwidth(mesh) -> int:
    order = reverse_cuthill_mckee(node_adjacency(mesh), symmetric_mode=True)
    new_of_old = np.empty(mesh.n, dtype=np.intp)
    new_of_old[order] = np.arange(mesh.n)
    return cells_bandwidth_profile(new_of_old[mesh.cells], mesh.n)[0]


def ratios_to_rcm(cases) -> list[float]:
    """ours / RCM of each (label, mesh), checking that ours is a numbering of the mesh no
    wider than RCM nor than the paper's method."""
    ratios = []
    for label, mesh in cases:
        ours = renumber(mesh)
        assert np.array_equal(np.sort(ours.new_of_old), np.arange(mesh.n)), label
        assert np.array_equal(ours.mesh.points, mesh.points[ours.old_of_new]), label
        rcm = rcm_bandwidth(mesh)
        assert ours.bandwidth_after <= rcm, (label, ours.bandwidth_after, rcm)
        paper = renumber(mesh, method="paper").bandwidth_after
        assert ours.bandwidth_after <= paper, (label, ours.bandwidth_after, paper)
        ratios.append(ours.bandwidth_after / rcm)
    return ratios


def largest_component(mesh) -> int:
    return int(np.bincount(pattern_components(node_adjacency(mesh))[1]).max())


def component_of(mesh) -> Component:
    """The largest connected component of `mesh`'s node graph, in local numbers."""
    graph = node_adjacency(mesh)
    labels = pattern_components(graph)[1]
    nodes = np.flatnonzero(labels == np.bincount(labels).argmax())
    sub = graph[nodes][:, nodes].tocsr()
    sub.sort_indices()
    return Component(nodes, sub)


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


# -- combined level structures ------------------------------------------------------------
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(0, 10**6))
def test_combined_levels_are_a_level_structure(seed, pick):
    comp = component_of(random_composition(seed))
    start = np.array([pick % comp.n])
    down = distances(comp, start)
    up = distances(comp, np.flatnonzero(down == down.max()))
    assert (down >= 0).all() and down[start[0]] == 0
    rows = np.repeat(np.arange(comp.n), comp.degree)
    for first, second in ((down, up), (up, down)):
        levels = combined_levels(comp, first, second)
        # every edge within a level or between adjacent ones; the levels from 0, no gap
        assert np.abs(levels[rows] - levels[comp.indices]).max(initial=0) <= 1
        assert set(np.unique(levels).tolist()) == set(range(int(levels.max()) + 1))
        # each node keeps the level from one end or the other, all shifted alike
        mirrored = first.max() - second
        shifts = [int(first[0] - levels[0]), int(mirrored[0] - levels[0])]
        assert any(((levels + shift == first) | (levels + shift == mirrored)).all()
                   for shift in shifts)
        order = level_numbering(comp, levels, np.arange(comp.n))
        assert np.array_equal(np.sort(order), np.arange(comp.n))
        assert (np.diff(levels[order]) >= 0).all()  # level by level


def test_level_numbering_is_cuthill_mckee_within_the_levels():
    # a path 0 - 1 - ... - 5 with a chord 1 - 3 in two levels numbers each level by the
    # smallest numbered neighbour, then degree, then the given rank
    import scipy.sparse as sp

    edges = np.array([(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (1, 3)])
    graph = sp.coo_matrix((np.ones(12, dtype=np.int8), (np.r_[edges[:, 0], edges[:, 1]],
                                                        np.r_[edges[:, 1], edges[:, 0]])),
                          shape=(6, 6)).tocsr()
    graph.sort_indices()
    comp = Component(np.arange(6), graph)
    levels = np.array([0, 1, 2, 2, 3, 4])
    order = level_numbering(comp, levels, np.array([0, 1, 5, 4, 3, 2]))
    # level 2: node 3 (degree 3) and node 2 (degree 2) both next to node 1: degree first
    assert order.tolist() == [0, 1, 2, 3, 4, 5]
    assert level_numbering(comp, np.array([0, 1, 1, 2, 2, 3]), np.arange(6)).tolist() == [
        0, 1, 2, 3, 4, 5]


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_combined_numberings_are_scored_right(seed):
    comp = component_of(random_composition(seed))
    order = np.arange(comp.n)
    for numbering, band, prof, (low, high) in combined_numberings(comp, order[:1], order):
        new = np.empty(comp.n, dtype=np.intp)
        new[numbering] = np.arange(comp.n)
        rows = np.repeat(np.arange(comp.n), comp.degree)
        gaps = new[rows] - new[comp.indices]
        assert band == max(int(np.abs(gaps).max(initial=0)), 0)
        lowest = np.minimum.reduceat(np.minimum(new[comp.indices], new[rows]),
                                     comp.indptr[:-1]) if comp.n > 1 else new
        assert prof == int((new - np.minimum(lowest, new)).sum())
        expected_low, expected_high = comp.extremes(new)
        assert np.array_equal(low, expected_low) and np.array_equal(high, expected_high)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_combined_level_structures_never_widen_a_numbering(seed):
    # kept only when narrower (or of a smaller profile at the same bandwidth)
    mesh = random_composition(seed)
    default = renumber(mesh)
    without = renumber(mesh, options=RenumberOptions(combined=False))
    assert (default.bandwidth_after, default.profile_after) <= (without.bandwidth_after,
                                                                 without.profile_after)
    assert np.array_equal(np.sort(default.new_of_old), np.arange(mesh.n))
    graph = node_adjacency(mesh)
    assert (renumber_pattern(graph).bandwidth_after
            <= renumber_pattern(graph, options=RenumberOptions(combined=False)).bandwidth_after)


def test_combined_level_structures_narrow_a_composition():
    # held-out seed 11's plate of 4 x 4 cells (quad): 51 without, 46 with (RCM 64)
    _, mesh = fresh_compositions(11, 1)[0]
    assert renumber(mesh).bandwidth_after < renumber(
        mesh, options=RenumberOptions(combined=False)).bandwidth_after


@pytest.mark.slow
@pytest.mark.parametrize("seed", HELD_OUT_SEEDS)
def test_held_out_compositions_at_most_0_70_of_rcm(seed):
    assert geometric_mean(ratios_to_rcm(fresh_compositions(seed, 20))) <= 0.70


@pytest.mark.slow
def test_tuning_set_at_most_0_66_of_rcm():
    assert geometric_mean(ratios_to_rcm(tuning_set())) <= 0.66


@pytest.mark.slow
def test_a_screened_composition_is_no_wider_than_the_paper_method():
    # held-out seed 314159's plate of 3 x 6 cells, extruded (hexahedron27, 15,000 nodes):
    # screened 951, the paper's walk from a side edge 926
    _, mesh = fresh_compositions(314159, 19)[18]
    assert largest_component(mesh) > LARGE_COMPONENT
    assert renumber(mesh).bandwidth_after <= renumber(mesh, method="paper").bandwidth_after


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
def test_the_compiled_walk_is_the_papers_walk(seed):
    # the search through nodes and cells numbers every front as the paper's level by
    # level walk does: the same order, bandwidth and profile
    mesh = random_composition(seed)
    graph, positions = node_graphs(mesh)
    if pattern_components(graph)[0] > 1:
        return
    comp = Component(np.arange(mesh.n), graph, None, mesh.cells, positions)
    walk = BreadthFirst(comp, mesh.n, walk=True)
    for front in candidate_fronts(mesh):
        start = front.path if front.path is not None else front.nodes
        _, first = np.unique(start, return_index=True)
        start = start[np.sort(first)]  # a closed edge's first node once
        order, band, prof = walk.number(comp, start)
        paper = renumber(mesh, method="paper", fronts=[front])
        assert np.array_equal(order, paper.old_of_new), front.name
        assert (band, prof) == (paper.bandwidth_after, paper.profile_after), front.name


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6))
@example(35)  # screened 35, the paper's walk 34
def test_a_screened_component_is_no_wider_than_the_paper_method(seed):
    # every component above 10 nodes screened: the paper's walk still runs from each
    # front whose widest level is narrower than the screened bandwidth
    mesh = random_composition(seed)
    options = dataclasses.replace(resolve_options("frontal", False), large_component=10)
    graph, positions = node_graphs(mesh)
    *_, band, _ = number_components(graph, candidate_fronts(mesh), options, mesh.cells,
                                    mesh.points, positions)
    assert band <= renumber(mesh, method="paper").bandwidth_after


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


def test_a_winner_as_narrow_as_half_the_largest_degree_is_not_renumbered_again(monkeypatch):
    # a line numbered from its end has bandwidth 1: the combined level structures cannot
    # narrow it, so they are not built (a 9,000-element line: 0.5 s of 3 s)
    import stitchmesh as sm
    from stitchmesh.renumbering import search

    def refuse(*args):
        raise AssertionError("combined level structures built for a winner of bandwidth 1")

    monkeypatch.setattr(search, "combined_numberings", refuse)
    assert renumber(sm.line([0.0], [1.0], 200)).bandwidth_after == 1
    with pytest.raises(AssertionError):
        renumber(fresh_compositions(11, 1)[0][1])  # a plate does build them
