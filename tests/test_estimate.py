"""The Zienkiewicz-Zhu error estimate: zero where recovery is exact, the energy norm of
the solution, effectivity near 1 on the validation cases, convergence under refinement."""

from __future__ import annotations

import numpy as np
import pytest

from stitchmesh import quadrilateral
from stitchmesh.fem import Material, Support, ThermalMaterial, Traction, solve
from stitchmesh.fem.analysis import assemble_system
from stitchmesh.fem.estimate import energy_error, zz_estimate
from stitchmesh.fem.exact import kirsch_stress, lame_stress
from stitchmesh.fem.validation import (
    effectivity,
    effectivity_checks,
    kirsch_solution,
    lame_solution,
    patch_meshes,
    patch_test,
    voigt,
)


def test_estimate_vanishes_on_a_patch_test():
    mesh = patch_meshes()["notched box + slab"]
    check = patch_test(mesh, "traction")
    assert check.computed < 1e-12
    # the same solve: constant stress, recovered exactly, so the estimate is round-off
    gradient = np.array([[0.3, -0.2, 0.1], [0.15, 0.25, -0.05], [-0.1, 0.2, 0.4]]) * 1e-3
    solution = solve(mesh, Material(200.0, 0.3), [Support("boundary",
                                                          value=lambda x: x @ gradient.T)])
    assert solution.estimate.relative < 1e-10
    assert solution.estimate.cell_errors.shape == (mesh.m,)


def test_energy_norm_is_that_of_the_stiffness_matrix():
    mesh = quadrilateral([[0, 0], [4, 0], [4.5, 1.2], [0.5, 1.2]], (8, 3))  # both rules exact
    material = Material(3.0, 0.3, plane="strain", thickness=2.5)
    supports, loads = [Support("left")], [Traction("right", [0.1, -0.05])]
    solution = solve(mesh, material, supports, loads)
    system = assemble_system(mesh, material, supports, loads)
    u = solution.displacement.ravel()
    assert solution.estimate.norm ** 2 == pytest.approx(u @ (system.matrix @ u), rel=1e-10)
    # the estimate of the same stresses averaged is another number, in the same norm
    other = zz_estimate(mesh, material, solution.displacement,
                        solve(*(mesh, material, supports, loads), recovery="average").stress)
    assert other.norm == pytest.approx(solution.estimate.norm)


def test_heat_estimate():
    mesh = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (6, 3))
    solution = solve(mesh, ThermalMaterial(3.0), [Support("boundary" if "boundary" in
                                                          mesh.node_sets else "left",
                                                          value=lambda x: 2 * x[:, 0]),
                                                  Support("right", value=lambda x: 2 * x[:, 0])])
    assert solution.estimate.relative < 1e-12  # a linear temperature
    assert solution.summary()["error_estimate"] == solution.estimate.relative


def test_true_energy_error_is_small_and_positive():
    solution = kirsch_solution(8)
    error, norm = energy_error(solution.mesh, solution.material, solution.displacement,
                               lambda x: voigt(kirsch_stress(x, 1.0), 0.3))
    assert norm == pytest.approx(solution.estimate.norm)
    assert 0 < error < 0.1 * norm


def test_effectivity_index_is_near_one_on_the_validation_cases():
    checks = effectivity_checks()
    assert len(checks) == 4
    for check in checks:  # measured 1.04 (Kirsch), 1.30 (quad9), 1.08 (Lamé), 1.03 (Goodier)
        assert 0.85 < check.computed < 1.4, check


def test_averaged_stresses_of_quadratic_cells_underestimate_the_error():
    # why SPR is the default for cells with mid nodes too: the average of the cells' own
    # values is nearly as inaccurate as they are (effectivity 0.33 measured)
    checks = {c.case: c for c in effectivity_checks("average")}
    quad9 = checks["ZZ error estimate effectivity index (kirsch, quad9, n=8, average)"]
    assert quad9.computed < 0.5


def test_estimate_converges_at_first_order_with_linear_cells():
    estimates, errors = [], []
    for nr, nc in ((7, 4), (14, 8), (28, 16)):
        solution = lame_solution(nr, nc)
        index, true = effectivity(solution, lambda x: voigt(lame_stress(x, 1.0, 3.0), 0.3))
        estimates.append(solution.estimate.relative)
        errors.append(true)
        assert 0.8 < index < 1.3
    rates = np.log2(np.array(estimates[:-1]) / np.array(estimates[1:]))
    assert np.all((rates > 0.8) & (rates < 1.4)), rates  # measured 1.27, 1.09


def test_solve_cli_reports_the_estimate_and_writes_it_per_cell(tmp_path, capsys):
    import json
    from pathlib import Path

    import meshio

    from stitchmesh.cli import main

    model = Path(__file__).parent.parent / "examples" / "plate_hole_tension.toml"
    out = tmp_path / "plate.vtu"
    assert main(["-q", "solve", str(model), "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["recovery"] == "spr"
    assert 0 < report["error_estimate"] < 0.2
    assert report["estimated_error"] > 0 and report["energy_norm"] > 0
    cells = meshio.read(out).cell_data["error_estimate"][0]
    assert cells.shape == (report["m"],)
    assert np.sqrt((cells ** 2).sum()) == pytest.approx(report["estimated_error"])
    assert main(["-q", "solve", str(model), "-o", str(out), "--recovery", "average"]) == 0
    text = capsys.readouterr().out
    assert "error estimate (Zienkiewicz-Zhu, energy norm, average stresses)" in text
