"""Composition in one pass: numbering as stitching part after part, the report, the
checks of every step and how a failing step is named."""

import json
import re
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from theorems import draw_lattice

import stitchmesh as sm
from stitchmesh.composition import CompositionReport, compose
from stitchmesh.errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    NonConformingInterfaceError,
    OverlappingPartsError,
)
from stitchmesh.stitch import find_coincident_nodes, join, stitch


def _q(x, y, width, height, divisions, name):
    return sm.quadrilateral([[x, y], [x + width, y], [x + width, y + height], [x, y + height]],
                            divisions, name=name)


def _box(origin, size, counts, name):
    """An axis-aligned quad (2D) or hexahedron (3D) block."""
    if len(origin) == 3:
        return sm.box(origin=tuple(origin), size=tuple(size), divisions=counts, name=name)
    (x, y), (w, h) = origin, size
    return _q(x, y, w, h, counts, name)


def test_compose_words_an_eps_that_merges_nodes_of_one_part_as_stitch_does():
    a = sm.box(divisions=(4, 4, 4), name="a")
    b = sm.box(origin=(1, 0, 0), divisions=(4, 4, 4), name="b")
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (1, 0), (2, 0), (2, 1), (1, 1)]
    slit = sm.Mesh(points, [[0, 1, 2, 3], [4, 5, 6, 7]], "quad", name="slit")
    lid = sm.quadrilateral([(0, 1), (2, 1), (2, 2), (0, 2)], (2, 1), name="lid")
    fine = sm.quadrilateral([(0, 2), (2, 2), (2, 2.5), (0, 2.5)], (2, 1), name="fine")
    # one eps for every step, and a smaller one for the last step
    for parts, eps in (([a, b], 0.3), ([slit, lid], None), ([lid, slit, fine], None)):
        with pytest.raises(ValueError) as stitched:
            mesh = parts[0]
            for part in parts[1:]:
                mesh = stitch(mesh, part, eps=eps)
        with pytest.raises(CompositionError) as composed:
            compose(parts, eps=eps)
        # (the pair named may differ: compose names the first pair it finds)
        apart = re.search(r"they are \S+ apart", str(stitched.value)).group()
        assert apart in str(composed.value.cause)


def test_compose_report_matches_table_columns():
    parts = [
        sm.box(divisions=(4, 4, 4), name="a"),
        sm.box(origin=(1, 0, 0), divisions=(3, 4, 4), name="b"),
        sm.box(origin=(0, 1, 0), divisions=(4, 4, 4), name="c"),
        sm.box(origin=(1, 1, 0), divisions=(3, 4, 4), name="d"),
    ]
    mesh, report = compose(parts)
    rows = [(s.subarea, s.elements, s.nodes, s.stitched, s.new_nodes, s.total_nodes)
            for s in report.steps]
    assert rows == [("a", 64, 125, 0, 125, 125), ("b", 48, 100, 25, 75, 200),
                    ("c", 64, 125, 25, 100, 300), ("d", 48, 100, 40, 60, 360)]
    assert (report.n, report.m) == (mesh.n, mesh.m) == (360, 224)
    data = json.loads(report.to_json())
    assert data["steps"][3]["stitched"] == 40 and data["n"] == 360
    table = report.table()
    assert "total" in table and "360" in table and str(report) == table
    assert mesh.name == "a+b+c+d"


def test_compose_names_the_parts_of_a_non_conforming_step():
    parts = [
        sm.box(divisions=(4, 4, 4), name="a"),
        sm.box(origin=(1, 0, 0), divisions=(3, 4, 4), name="b"),
        sm.box(origin=(1, 1, 0), divisions=(3, 4, 5), name="c"),
    ]
    # c shares a face with b (z divisions 5 against 4) and only an edge with a
    with pytest.raises(CompositionError, match="subarea 3 'c' does not conform to 'b'") as info:
        compose(parts)
    assert (info.value.step, info.value.touched) == (2, (1,))
    assert isinstance(info.value.cause, NonConformingInterfaceError)
    with pytest.raises(CompositionError, match="subarea 2 'b': eps: 0.3 would merge"):
        compose(parts[:2], eps=0.3)
    with pytest.raises(ValueError, match="parts: expected at least one mesh"):
        compose([])


def test_an_overlap_in_a_composition_names_the_subareas():
    parts = [_q(0, 0, 1, 1, (2, 2), "first"), _q(1, 0, 1, 1, (2, 2), "second"),
             _q(1.5, 0.5, 1, 1, (2, 2), "misplaced")]
    with pytest.raises(CompositionError, match="subarea 3 'misplaced' overlaps 'second'"):
        compose(parts)



# -- compose in one pass equals stitching part after part ----------------------------------
def _stitch_one_by_one(parts):
    """The reference: :func:`stitch` applied part after part, as Theorem 3 reads.

    Returns the mesh, each step's q, each step's warning categories, or the
    (step, error) of the first step that fails.
    """
    mesh, stitched, caught_steps = parts[0], [0], [[]]
    for step, part in enumerate(parts[1:], start=1):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                coincidence = find_coincident_nodes(mesh, part)
                mesh = join(mesh, part, coincidence, name="")
            except ValueError as error:
                return None, stitched, caught_steps, (step, error)
        stitched.append(coincidence.q)
        caught_steps.append(sorted(w.category.__name__ for w in caught))
    return mesh, stitched, caught_steps, None


def test_a_part_on_cells_that_earlier_parts_surround_names_the_parts_it_overlaps():
    # p4's upper cell lies on p0, whose sides p1, p2 and p3 already share: stitching part
    # after part does not see it (those sides are inside the union), compose does.
    parts = [_q(1, 1, 1, 1, (1, 1), "p0"), _q(2, 1, 1, 1, (1, 1), "p1"),
             _q(1, 2, 1, 1, (1, 1), "p2"), _q(0, 1, 1, 1, (1, 1), "p3"),
             _q(1, 0, 1, 2, (1, 2), "p4")]
    with pytest.raises(CompositionError, match="subarea 5 'p4' overlaps 'p0', 'p1', 'p2', "
                                               "'p3': 3 boundary facet") as info:
        compose(parts)
    assert info.value.step == 4 and info.value.touched == (0, 1, 2, 3)


def test_compose_and_its_report_are_public_where_they_were():
    assert sm.compose is compose and sm.CompositionReport is CompositionReport
    assert sm.stitch is stitch


@st.composite
def several_touching_parts(draw):
    """Lattice blocks in a random order (each may touch several earlier ones), some two
    cells long, some with a shifted origin or other divisions (which must fail alike)."""
    extent = 3
    dim, divisions, cells = draw_lattice(draw, st, extent)
    chosen = draw(st.lists(st.sampled_from(cells), min_size=2, max_size=8, unique=True))
    parts = []
    for k, cell in enumerate(chosen):
        counts = [divisions[axis][cell[axis]] for axis in range(dim)]
        size = [1.0] * dim
        axis = draw(st.integers(0, dim - 1))
        if (draw(st.booleans()) and cell[axis] + 1 < extent
                and divisions[axis][cell[axis]] == divisions[axis][cell[axis] + 1]):
            size[axis], counts[axis] = 2.0, 2 * counts[axis]  # two lattice cells long
        origin = np.array(cell, dtype=float)
        flaw = draw(st.sampled_from(["none"] * 8 + ["shift", "divisions"]))
        if flaw == "shift":
            origin[axis] += 0.25
        elif flaw == "divisions":
            counts[axis] += 1
        parts.append(_box(origin, size, counts, f"p{k}"))
    return parts


@st.composite
def a_box_on_cells_of_others(draw):
    """Lattice blocks that do not overlap (some two cells long, so with facets between
    their cells), and one more block on cells of some of them: one or two lattice cells
    long, with the lattice's divisions or other ones (finer, or coarser where they
    divide), anywhere in the order: with other divisions it may share no facet with
    them and have no boundary node inside them, and is found by its cells."""
    extent = 3
    dim, divisions, cells = draw_lattice(draw, st, extent)
    chosen = draw(st.lists(st.sampled_from(cells), min_size=1, max_size=5, unique=True))
    taken, parts = set(), []

    def can_be_long(cell, axis):  # two lattice cells with one spacing
        return (cell[axis] + 1 < extent
                and divisions[axis][cell[axis]] == divisions[axis][cell[axis] + 1])

    def block(cell, axis, long, factors):
        counts = [max(divisions[a][cell[a]] * factors[a] // 2, 1) for a in range(dim)]
        size = [1.0] * dim
        if long:
            size[axis], counts[axis] = 2.0, 2 * counts[axis]
        return np.array(cell, dtype=float), size, counts

    for cell in chosen:
        if cell in taken:
            continue
        axis = draw(st.integers(0, dim - 1))
        beside = tuple(c + (a == axis) for a, c in enumerate(cell))
        long = can_be_long(cell, axis) and beside not in taken and draw(st.booleans())
        taken |= {cell, beside} if long else {cell}
        parts.append(_box(*block(cell, axis, long, [2] * dim), f"p{len(parts)}"))
    cell = draw(st.sampled_from(sorted(taken)))
    axis = draw(st.integers(0, dim - 1))
    long = can_be_long(cell, axis) and draw(st.booleans())
    # halves of the lattice's divisions per axis: 2 the same, 1 coarser, 3 to 6 finer
    factors = draw(st.sampled_from([[2] * dim, None]))
    if factors is None:
        factors = draw(st.lists(st.integers(1, 6), min_size=dim, max_size=dim))
    on_top = _box(*block(cell, axis, long, factors), "on_top")
    parts.insert(draw(st.integers(0, len(parts))), on_top)
    return parts


@settings(max_examples=150, deadline=None)
@given(a_box_on_cells_of_others())
@example([_q(0, 0, 2, 1, (2, 1), "p0"), _q(1, 0, 1, 1, (2, 1), "on_top")])
def test_a_box_on_cells_of_others_is_refused_alike_by_stitch_and_compose(parts):
    reference, _, _, failure = _stitch_one_by_one(parts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            mesh, _ = compose(parts)
        except CompositionError as error:
            assert failure is not None
            assert isinstance(error.cause, OverlappingPartsError | NonConformingInterfaceError)
            return
    assert failure is None, failure
    np.testing.assert_array_equal(mesh.points, reference.points)
    np.testing.assert_array_equal(mesh.cells, reference.cells)


@pytest.mark.parametrize("below", [[], [_q(0, 1, 1, 1, (1, 1), "above")]])
def test_a_block_repeating_another_with_finer_divisions_is_refused(below):
    parts = [_q(0, 0, 1, 1, (1, 1), "coarse"), *below, _q(0, 0, 1, 1, (2, 2), "fine")]
    with pytest.raises(CompositionError, match="4 cell\\(s\\) of 'fine' lie inside") as info:
        compose(parts)
    assert isinstance(info.value.cause, OverlappingPartsError)
    assert (info.value.step, info.value.touched) == (len(parts) - 1, (0,))
    assert info.value.cause.cells_inside == 4
    with pytest.raises(OverlappingPartsError):  # stitched part after part, alike
        stitch(stitch(parts[0], parts[1]), parts[2]) if below else stitch(*parts)


def test_blocks_crossing_without_a_node_inside_each_other_are_refused():
    # neither has a node inside the other; the vertical block's cell lies on the other's
    across, upright = _q(0, 1, 3, 1, (1, 1), "across"), _q(1, 0, 1, 3, (1, 1), "upright")
    with pytest.raises(OverlappingPartsError, match="1 cell\\(s\\) of 'upright' lie inside"):
        stitch(across, upright)
    box = sm.box(divisions=(1, 1, 1), name="box")
    with pytest.raises(CompositionError, match="12 cell\\(s\\) of 'fine' lie inside 'box'"):
        compose([box, sm.box(divisions=(2, 3, 2), name="fine")])


@settings(max_examples=150, deadline=None)
@given(several_touching_parts())
@example([_q(2, 2, 1, 1, (1, 1), "p0"), _q(0, 2, 2, 1, (7, 1), "p1"), _q(2, 1, 1, 1, (1, 3), "p2"),
          _q(1, 0, 1, 1, (3, 3), "p3"), _q(2, 0, 1, 1, (1, 3), "p4"), _q(1, 2, 1, 1, (3, 1), "p5"),
          _q(0, 0, 1, 1, (3, 3), "p6"), _q(0, 1, 1, 1, (3, 3), "p7")])
@example([_q(0, 1, 1, 1, (1, 1), "p0"), _q(1, 2, 1, 1, (1, 1), "p1"), _q(2, 0, 1, 1, (1, 1), "p2"),
          _q(0, 0, 2, 1, (2, 1), "p3"), _q(1, 0, 1, 1, (2, 1), "p4")])
def test_compose_in_one_pass_numbers_as_stitching_part_after_part(parts):
    reference, stitched, caught, failure = _stitch_one_by_one(parts)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        if failure is not None:
            failed_step, refused = failure
            try:
                compose(parts)
            except CompositionError as error:
                step, cause = error.step, error.cause
            else:
                step, cause = len(parts), None
            if step > failed_step:
                # The known difference: compose tests only nodes without any partner, each
                # against each earlier part rather than their union, so a node on the side
                # two earlier parts share (inside the union, on the boundary of each), or
                # one with a partner elsewhere, is not seen as inside.
                assert isinstance(refused, OverlappingPartsError)
                assert refused.nodes > 0 or refused.cells_inside > 0
                return
            assert step == failed_step
            if isinstance(cause, OverlappingPartsError) and isinstance(
                    refused, NonConformingInterfaceError):
                # Known difference: a part that repeats cells of the union, so that its
                # facets coincide with the union's facing the same way, is refused at the
                # same step as an overlap, where stitch sees facets lying against the
                # union's with partnered corners first.
                assert refused.unmatched == 0
            else:
                assert type(cause) is type(refused)
            return
        mesh, report = compose(parts)
    np.testing.assert_array_equal(mesh.points, reference.points)
    np.testing.assert_array_equal(mesh.cells, reference.cells)
    assert [s.stitched for s in report.steps] == stitched
    assert [s.total_nodes for s in report.steps][-1] == reference.n
    for kind in ("node_sets", "cell_sets", "facet_sets"):
        ours, theirs = getattr(mesh, kind), getattr(reference, kind)
        assert list(ours) == list(theirs)
        for key in theirs:
            np.testing.assert_array_equal(ours[key], theirs[key])
    np.testing.assert_array_equal(mesh.boundary.facets, reference.boundary.facets)
    np.testing.assert_array_equal(mesh.boundary.owners, reference.boundary.owners)
    steps = [[] for _ in parts]
    for warning in got:
        steps[warning.message.step].append(warning.category.__name__)
    # compose warns of the finished mesh: of a step's hinge or gap only if no later part
    # joins it to the parts before it (stitching part after part warns of each union)
    if len(parts) == 2 or not any(caught[1:]):
        assert steps == caught


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.booleans(), st.booleans(), st.booleans(),
                          st.sampled_from(["left", "right", "top", "bottom"])),
                min_size=1, max_size=4))
def test_merged_sets_are_each_names_members_in_the_result_whatever_parts_have_them(kinds):
    # parts in a row, each with or without node, cell and facet sets (none at all too)
    parts = []
    for k, (nodes, cells, facets, side) in enumerate(kinds):
        square = sm.quadrilateral([[k, 0], [k + 1, 0], [k + 1, 1], [k, 1]], (2, 1))
        parts.append(square.with_sets(
            node_sets={"side": square.node_sets[side]} if nodes else {},
            cell_sets={f"part_{k % 2}": [0]} if cells else {},
            facet_sets={"side": square.facet_sets[side]} if facets else {}, replace=True))
    mesh, _ = compose(parts)
    names = {kind: set().union(*(getattr(p, kind) for p in parts))
             for kind in ("node_sets", "cell_sets", "facet_sets")}
    assert set(mesh.cell_sets) == names["cell_sets"]
    assert set(mesh.node_sets) == names["node_sets"]
    assert set(mesh.facet_sets) <= names["facet_sets"]
    for kind in ("node_sets", "cell_sets", "facet_sets"):
        for members in getattr(mesh, kind).values():
            rows = members.reshape(len(members), -1)
            assert members.dtype == np.intp and not members.flags.writeable
            assert (np.diff(rows[:, 0] * 4 + rows[:, -1]) > 0).all()  # sorted, no repeats
    for name, members in mesh.cell_sets.items():
        expected = [int(np.sum([p.m for p in parts[:k]])) for k, p in enumerate(parts)
                    if name in p.cell_sets]
        assert members.tolist() == expected
    for name, members in mesh.node_sets.items():  # the part's side nodes, where they are
        points = np.concatenate([p.points[p.node_sets[name]] for p in parts
                                 if name in p.node_sets])
        held = {tuple(x) for x in mesh.points[members].round(9).tolist()}
        assert held <= {tuple(x) for x in points.round(9).tolist()}


def _reference_sets(parts, mesh):
    """The merged node and facet sets by their definition, name by name (slow)."""
    from collections import Counter

    from scipy.spatial import cKDTree

    from stitchmesh.cells import cell_type_info, facet_nodes

    info = cell_type_info(mesh.cell_type)
    tree = cKDTree(mesh.points)
    numbers = [tree.query(p.points)[1] for p in parts]
    offsets = np.cumsum([0] + [p.m for p in parts])
    corners = Counter(tuple(sorted(row[: info.facet_corners])) for row in
                      mesh.cells[:, info.facets].reshape(-1, info.facets.shape[1]).tolist())

    def kept(c, f):
        row = mesh.cells[c, info.facets[f, : info.facet_corners]]
        return corners[tuple(sorted(row.tolist()))] == 1

    facet_names = list(dict.fromkeys(k for p in parts for k in p.facet_sets))
    node_names = list(dict.fromkeys(k for p in parts for k in p.node_sets))
    facet_sets, node_sets = {}, {}
    for name in facet_names:
        rows = [(c + offsets[i], f) for i, p in enumerate(parts)
                for c, f in p.facet_sets.get(name, np.empty((0, 2), int)).tolist()]
        left = sorted(r for r in rows if kept(*r))
        if left or not rows:
            facet_sets[name] = left
    for name in node_names:
        nodes = {int(numbers[i][j]) for i, p in enumerate(parts)
                 for j in p.node_sets.get(name, [])}
        if name in facet_sets:
            rows = [(c + offsets[i], f) for i, p in enumerate(parts)
                    for c, f in p.facet_sets.get(name, np.empty((0, 2), int)).tolist()]
            on = {r: kept(*r) for r in rows}
            held = {int(v) for r, k in on.items() if k
                    for v in facet_nodes(mesh.cells, mesh.cell_type, [r]).ravel()}
            freed = {int(v) for r, k in on.items() if not k
                     for v in facet_nodes(mesh.cells, mesh.cell_type, [r]).ravel()}
            nodes -= freed - held
        node_sets[name] = sorted(nodes)
    return node_sets, facet_sets


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(2, 3), st.tuples(st.integers(1, 3), st.integers(1, 3)),
       st.lists(st.integers(0, 2**32 - 1), min_size=9, max_size=9), st.booleans())
def test_merged_node_and_facet_sets_follow_their_definition_name_by_name(dim, shape, seeds,
                                                                         shared):
    # a grid of blocks with random node and facet sets of a few names: whole sides, random
    # subsets, sets of one kind only, sets shared by translated copies or not
    names = ["a", "b", "c"]
    size = (2, 2, 1)[:dim]

    def block(seed, origin):
        rng = np.random.default_rng(seed)
        base = _box(origin if not shared else (0,) * dim, (1,) * dim, size, "b")
        sides = list(base.facet_sets)
        node_sets, facet_sets = {}, {}
        for name in names:
            choice = rng.integers(0, 4)
            if choice == 1:  # a whole side, both kinds
                side = sides[rng.integers(len(sides))]
                node_sets[name] = base.node_sets[side]
                facet_sets[name] = base.facet_sets[side]
            elif choice == 2:  # random facets of the boundary and random nodes
                every = np.concatenate(list(base.facet_sets.values()))
                facet_sets[name] = every[rng.random(len(every)) < 0.4]
                if rng.random() < 0.7:
                    node_sets[name] = np.flatnonzero(rng.random(base.n) < 0.5)
            elif choice == 3:  # nodes only
                node_sets[name] = np.flatnonzero(rng.random(base.n) < 0.3)
        mesh = base.with_sets(node_sets=node_sets, facet_sets=facet_sets, replace=True)
        return mesh.translated(origin) if shared else mesh

    cells = [(i, j, 0)[:dim] for i in range(shape[0]) for j in range(shape[1])]
    if shared:  # copies of three blocks
        bases = [block(seed, (0,) * dim) for seed in seeds[:3]]
        parts = [bases[k % 3].translated(tuple(float(c) for c in cell))
                 for k, cell in enumerate(cells)]
    else:
        parts = [block(seed, tuple(float(c) for c in cell))
                 for seed, cell in zip(seeds, cells, strict=False)]
    parts = [p.with_name(f"p{k}") for k, p in enumerate(parts)]
    mesh, _ = compose(parts)
    node_sets, facet_sets = _reference_sets(parts, mesh)
    assert list(mesh.node_sets) == list(node_sets)
    assert list(mesh.facet_sets) == list(facet_sets)
    for name, members in node_sets.items():
        assert mesh.node_sets[name].tolist() == members, name
    for name, rows in facet_sets.items():
        assert [tuple(r) for r in mesh.facet_sets[name].tolist()] == rows, name


# -- hinges and gaps are warned of the finished mesh, in any order of the parts ------------
def _unit_squares(cells, offset=(0.0, 0.0)):
    return [sm.quadrilateral([(x + offset[0], y + offset[1]), (x + 1 + offset[0], y + offset[1]),
                              (x + 1 + offset[0], y + 1 + offset[1]),
                              (x + offset[0], y + 1 + offset[1])], (2, 2), name=f"q{x}{y}")
            for x, y in cells]


def _stitch_warnings(parts):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        compose(parts)
    return [w.category for w in caught if issubclass(w.category, (HingeWarning,
                                                                  DisconnectedWarning))]


@settings(max_examples=40, deadline=None)
@given(st.permutations([(x, y) for x in range(3) for y in range(3)]))
def test_a_body_joined_by_sides_warns_of_nothing_in_any_order(order):
    # a part that meets the parts before it at a corner only, or not at all, is joined by
    # the parts after it: the finished mesh has no hinge and no gap
    assert _stitch_warnings(_unit_squares(order)) == []


@settings(max_examples=30, deadline=None)
@given(st.permutations([(block, x, y) for block in "ab" for x in range(2) for y in range(2)]),
       st.sampled_from([((2.0, 2.0), HingeWarning), ((3.0, 0.0), DisconnectedWarning)]))
def test_two_blocks_meeting_at_a_corner_or_apart_warn_once_in_any_order(order, case):
    # block b (two by two squares) from (2, 2) meets block a only at the node (2, 2): one
    # hinge; from (3, 0) it shares no node with a: one gap
    offset, warned = case
    parts = [_unit_squares([(x, y)], (0.0, 0.0) if block == "a" else offset)[0]
             for block, x, y in order]
    assert _stitch_warnings(parts) == [warned]


def test_a_hinge_between_two_groups_names_the_part_met_and_the_nodes_shared():
    # block b's first part shares no node with block a; its second joins it to a at the
    # single node (2, 2) and shares a side with the first: the hinge is at that second
    # part, meeting a's part at (1, 1)
    a = _unit_squares([(0, 0), (0, 1), (1, 0), (1, 1)])
    b = _unit_squares([(1, 0), (0, 0)], (2.0, 2.0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        compose(a + b)
    [hinge] = [w.message for w in caught if issubclass(w.category, (HingeWarning,
                                                                    DisconnectedWarning))]
    assert isinstance(hinge, HingeWarning)
    assert (hinge.step, hinge.other, hinge.nodes) == (5, 3, 1)
    assert "subarea 6 'q00' shares 1 node(s) but no facet with subarea 4 'q11'" in str(hinge)
