"""Superconvergent patch recovery: exactness on the fields it can represent, accuracy at
boundaries against cell averaging, the fallbacks."""

from __future__ import annotations

import numpy as np
import pytest

from stitchmesh import quadrilateral
from stitchmesh.errors import ParameterError
from stitchmesh.fem import Material, Support, Traction, solve
from stitchmesh.fem.recovery import nodal_stresses
from stitchmesh.fem.reference import shape_functions
from stitchmesh.fem.spr import patch_basis, patch_recovery, sample_points
from stitchmesh.fem.validation import (
    goodier,
    kirsch,
    lame,
    lame_convergence,
    patch_meshes,
    quadratic_patch_meshes,
)

RNG = np.random.default_rng(7)


def _meshes():
    out = []
    for name, mesh in patch_meshes().items():
        out.append((f"{name} ({mesh.cell_type})", mesh))
    for serendipity in (False, True):
        for name, mesh in patch_meshes(2, serendipity).items():
            out.append((f"{name} ({mesh.cell_type}, curved)", mesh))
        for name, mesh in quadratic_patch_meshes(serendipity).items():
            out.append((f"{name} ({mesh.cell_type})", mesh))
    return out


MESHES = _meshes()


def _field(mesh):
    """A random field of 3 components in the span of the patch polynomial: linear for
    linear cells, quadratic for cells with mid nodes."""
    exponents = patch_basis(mesh.cell_type)
    if exponents.max() == 2:  # the complete quadratic part of the biquadratic basis
        exponents = exponents[exponents.sum(axis=1) <= 2]
    coefficients = RNG.normal(size=(len(exponents), 3))
    return lambda x: np.prod(x[..., None, :] ** exponents, axis=-1) @ coefficients


@pytest.mark.parametrize(("name", "mesh"), MESHES, ids=[n for n, _ in MESHES])
def test_recovery_of_a_field_in_the_patch_space_is_exact_at_every_node(name, mesh):
    values, _ = shape_functions(mesh.cell_type, sample_points(mesh.cell_type))
    points = np.einsum("sa,mad->msd", values, mesh.points[mesh.cells])
    field = _field(mesh)
    samples = field(points)

    def fallback():
        raise AssertionError("every node of these meshes is reached by a valid patch")

    recovered = patch_recovery(mesh, samples, fallback)
    exact = field(mesh.points)
    scale = np.abs(exact).max()
    # boundary nodes included: they take the polynomials of interior patches
    assert np.abs(recovered - exact).max() < 1e-9 * scale, name


def test_the_same_field_sampled_by_the_solver_is_recovered_exactly():
    # a linear displacement on a linear mesh: constant stress, recovered at every node
    mesh = patch_meshes()["quadrilaterals"]
    material = Material(200.0, 0.3, plane="stress")
    gradient = np.array([[0.3, -0.2], [0.15, 0.25]]) * 1e-3
    u = mesh.points @ gradient.T
    stress = nodal_stresses(mesh, material, u)
    np.testing.assert_allclose(stress, np.broadcast_to(stress[0], stress.shape), atol=1e-13)


def test_a_strip_one_cell_thick_falls_back_to_its_boundary_patches():
    # no interior vertex: every node takes the valid patches of boundary vertices
    mesh = quadrilateral([[0, 0], [6, 0], [6, 1], [0, 1]], (6, 1))
    u = np.stack([0.01 * mesh.points[:, 0], -0.003 * mesh.points[:, 1]], axis=1)
    stress = nodal_stresses(mesh, Material(1.0, 0.3), u)
    np.testing.assert_allclose(stress, np.broadcast_to(stress[0], stress.shape), atol=1e-14)
    # a single cell has no valid patch at all: the fallback (cell average) is used
    one = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (1, 1))
    u = RNG.normal(size=(4, 2))
    np.testing.assert_allclose(nodal_stresses(one, Material(1.0, 0.3), u),
                               nodal_stresses(one, Material(1.0, 0.3), u, "average"))


def test_unknown_recovery_is_a_parameter_error():
    mesh = quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (2, 2))
    with pytest.raises(ParameterError, match="recovery.*spr, average.*'nodal'") as caught:
        nodal_stresses(mesh, Material(1.0, 0.3), np.zeros((mesh.n, 2)), "nodal")
    assert caught.value.field == "recovery"


def test_solve_takes_the_recovery():
    mesh = quadrilateral([[0, 0], [4, 0], [4, 1], [0, 1]], (8, 2))
    args = (mesh, Material(1.0, 0.3, plane="stress"), [Support("left")],
            [Traction("right", [0.0, -0.01])])
    spr, average = solve(*args), solve(*args, recovery="average")
    assert spr.recovery == "spr" and average.recovery == "average"
    assert spr.summary()["recovery"] == "spr"
    assert not np.allclose(spr.stress, average.stress)
    np.testing.assert_allclose(spr.displacement, average.displacement)


# -- accuracy at the boundary, linear cells (the measured figures are in docs/solve.md) --
def test_bore_stress_of_linear_cells_is_at_least_twice_as_close_as_averaging():
    for nr, nc in ((14, 8), (28, 16)):
        spr, average = lame(nr, nc), lame(nr, nc, recovery="average")
        assert spr.relative_error < 0.5 * average.relative_error, (spr, average)
    # measured: 2.65e-2 against 7.0e-2 (14 x 16), 4.6e-3 against 4.1e-2 (28 x 32)
    assert lame(14, 8, recovery="average").relative_error > 0.06


def test_bore_stress_of_linear_cells_converges_faster_than_first_order():
    _, errors, check = lame_convergence()
    assert np.all(np.diff(errors) < 0)
    assert check.computed > 1.8, check  # measured 2.5
    _, errors, check = lame_convergence(recovery="average")
    assert 0.7 < check.computed < 1.1, check  # measured 0.9


def test_kirsch_and_goodier_boundary_stresses_of_linear_cells_are_closer():
    spr, average = kirsch(16), kirsch(16, recovery="average")
    assert spr.relative_error < 0.5 * average.relative_error, (spr, average)
    spr, average = goodier(6, 6, 3), goodier(6, 6, 3, recovery="average")
    assert spr.relative_error < 0.5 * average.relative_error, (spr, average)
