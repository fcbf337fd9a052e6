"""Tests of stitchmesh.named_sets: the two ways of finding the merged node sets agree."""

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import named_sets


def _grid_of_boxes(shape):
    base = sm.box(origin=(0, 0, 0), size=(1, 1, 1), divisions=(2, 2, 1))
    return [base.translated(tuple(float(c) for c in cell)).with_name(f"block {i}")
            for i, cell in enumerate(np.ndindex(*shape))]


def _plate_with_named_holes():
    hole = sm.rectangle_with_hole((1.0, 1.0), (0.3, 0.3), (4, 4, 2))
    return [hole.translated((float(i), float(j))).with_sets(
        node_sets={f"hole_{i}_{j}": hole.node_sets["hole"]},
        facet_sets={f"hole_{i}_{j}": hole.facet_sets["hole"]})
        for j in range(3) for i in range(3)]


@pytest.mark.parametrize("parts", [_grid_of_boxes((3, 2, 2)), _grid_of_boxes((1, 1, 1)),
                                   _plate_with_named_holes()])
def test_merged_node_sets_by_a_mask_and_by_a_sort_are_the_same(parts, monkeypatch):
    by_mask, by_sort = [], []
    for dense, found in ((10**9, by_mask), (0, by_sort)):
        monkeypatch.setattr(named_sets, "DENSE_KEYS", dense)
        mesh, _ = sm.compose(parts)
        found.append(mesh)
    mask, sort = by_mask[0], by_sort[0]
    for kind in ("node_sets", "cell_sets", "facet_sets"):
        assert getattr(mask, kind).keys() == getattr(sort, kind).keys()
        for name, members in getattr(mask, kind).items():
            assert np.array_equal(members, getattr(sort, kind)[name])
            assert members.dtype == np.intp and not members.flags.writeable
    assert len(mask.node_sets["xmin" if "xmin" in mask.node_sets else "hole_0_0"])
