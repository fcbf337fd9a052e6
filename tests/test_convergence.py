"""Convergence studies: Richardson extrapolation, quantities, the study's stopping rules."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from stitchmesh import quadrilateral
from stitchmesh.errors import ParameterError
from stitchmesh.fem import Material, Support, Traction, solve
from stitchmesh.fem.convergence import (
    Quantity,
    convergence_figure,
    convergence_study,
    richardson,
)
from stitchmesh.fem.validation import lame_solution


@pytest.mark.parametrize("order", [1.0, 2.0, 1.5])
def test_richardson_recovers_order_and_limit_of_a_power_law(order):
    h = np.array([1.0, 0.5, 0.25])
    values = 3.0 + 0.7 * h ** order
    ex = richardson(values)
    assert ex.note == "monotone"
    assert ex.order == pytest.approx(order)
    assert ex.value == pytest.approx(3.0)
    # the uncertainty (grid convergence index) covers the true error of the finest value
    assert ex.uncertainty == pytest.approx(1.25 * abs(values[2] - 3.0))


def test_richardson_without_an_order():
    assert richardson([1.0, 1.2, 1.1]).note == "oscillatory"
    assert richardson([1.0, 1.2, 1.1]).uncertainty == pytest.approx(0.2)
    assert richardson([1.0, 1.1, 1.3]).note == "diverging"
    assert richardson([1.0, 1.1, 1.1]).note == "converged"
    two = richardson([1.0, 1.1])
    assert two.order is None and two.value == 1.1 and two.uncertainty == pytest.approx(0.1)
    assert richardson([2.0]).uncertainty is None


@pytest.mark.parametrize(("text", "expected"), [
    ("max_von_mises", Quantity("max_von_mises")),
    ("stress:bore:xx", Quantity("stress", "bore", "xx")),
    ("stress:bore", Quantity("stress", "bore")),
    ("reaction:left:y", Quantity("reaction", "left", "y")),
])
def test_quantities_parse(text, expected):
    assert Quantity.parse(text) == expected
    assert expected.label == text


@pytest.mark.parametrize(("text", "match"), [
    ("max_vonmises", "expected one of max_von_mises"),
    ("stress", "expected stress:SET or stress:SET:COMPONENT"),
    ("stress:bore:rr", "component among xx, yy"),
    ("max_displacement:left", "takes no node set"),
    ("reaction:left:w", "component among x, y, z"),
])
def test_bad_quantities_are_parameter_errors(text, match):
    with pytest.raises(ParameterError, match=match) as caught:
        Quantity.parse(text)
    assert caught.value.field == "quantity" and caught.value.value == text


def _beam(refine: int):
    mesh = quadrilateral([[0, 0], [8, 0], [8, 1], [0, 1]], (8 * refine, refine))
    return solve(mesh, Material(1000.0, 0.3, plane="stress"), [Support("left")],
                 [Traction("right", [0.0, -1.0])])


def test_quantities_of_a_solution():
    solution = _beam(1)
    assert Quantity.parse("max_displacement").of(solution) == pytest.approx(
        np.linalg.norm(solution.displacement, axis=1).max())
    # the support carries the load: the reaction balances the traction (1 x height 1)
    assert Quantity.parse("reaction:left:y").of(solution) == pytest.approx(1.0)
    assert Quantity.parse("reaction:left").of(solution) == pytest.approx(1.0)
    assert Quantity.parse("stress:left:xx").of(solution) == pytest.approx(
        solution.stress[solution.mesh.node_sets["left"], 0].max(), rel=1.0)
    with pytest.raises(ParameterError, match=r"unknown node set 'lfet' \(known: .*left"):
        Quantity.parse("stress:lfet").of(solution)
    with pytest.raises(ParameterError, match="not a quantity of a elasticity problem"):
        Quantity.parse("max_temperature").of(solution)
    with pytest.raises(ParameterError, match="no component 'z'"):
        Quantity.parse("reaction:left:z").of(solution)


def test_study_of_the_thick_cylinder_extrapolates_the_bore_stress():
    # the hoop stress at the bore seam of Lamé's cylinder, exact 1.25: refine 1, 2, 4 of
    # 7 x 8 linear quads
    def solve_at(refine):
        return lame_solution(7 * refine, 4 * refine)

    study = convergence_study(solve_at, "stress:symmetry_x:xx")
    assert [lv.refine for lv in study.levels] == [1, 2, 4]
    ex = study.extrapolation
    assert ex.order is not None and 1.5 < ex.order < 3.0, ex
    finest = abs(study.levels[-1].value - 1.25)
    assert abs(ex.value - 1.25) < finest  # extrapolation moves toward the exact value
    assert abs(ex.value - 1.25) < 2 * ex.uncertainty
    record = study.to_dict()
    assert record["stopped"] == "levels" and len(record["levels"]) == 3
    assert all(lv["error_estimate"] > 0 for lv in record["levels"])
    pytest.importorskip("matplotlib")  # the figure of the study (the rest ran)
    figure = convergence_figure(study, "lame")
    assert len(figure.axes) == 2


def test_study_stops_at_the_tolerance_and_the_size_limit():
    calls = []

    def solve_at(refine):
        calls.append(refine)
        return _beam(refine)

    study = convergence_study(solve_at, "max_displacement", tolerance=0.05)
    assert study.stopped == "tolerance" and calls == [1, 2, 4, 8]
    assert study.relative_uncertainty <= 0.05
    shorter = richardson([lv.value for lv in study.levels[:3]])
    assert shorter.uncertainty > 0.05 * abs(shorter.value)  # not met one level earlier
    calls.clear()
    study = convergence_study(solve_at, "max_displacement", levels=(1, 2, 4, 8),
                              max_nodes=300)
    # 18 nodes at refine 1, 51 at 2, 165 at 4; 8 would have about 4 x 165 > 300
    assert study.stopped == "size limit" and calls == [1, 2, 4]
    with pytest.raises(ParameterError, match="levels: expected increasing positive"):
        convergence_study(solve_at, "max_displacement", levels=(2, 1))
    with pytest.raises(ParameterError, match="tolerance"):
        convergence_study(solve_at, "max_displacement", tolerance=2.0)


@given(st.lists(st.integers(1, 64), min_size=1, max_size=5, unique=True))
def test_levels_are_accepted_only_when_each_doubles_the_one_before(levels):
    levels = sorted(levels)
    doubling = all(b == 2 * a for a, b in itertools.pairwise(levels))

    def solve_at(refine):
        raise AssertionError("levels are checked before any solve")

    if doubling:
        with pytest.raises(AssertionError, match="checked before any solve"):
            convergence_study(solve_at, "max_displacement", levels=levels)
    else:
        with pytest.raises(ParameterError, match="each twice the one before"):
            convergence_study(solve_at, "max_displacement", levels=levels)


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=4))
def test_the_extrapolation_is_finite_or_absent(values):
    ex = richardson(values)
    numbers = [ex.value, ex.uncertainty, ex.order]
    assert all(v is None or math.isfinite(v) for v in numbers), ex
    json.dumps(numbers, allow_nan=False)
