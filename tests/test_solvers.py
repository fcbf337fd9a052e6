"""Tests of ``stitchmesh.fem.solvers``: every solver against the banded one, and ``auto``."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.sparse as sp

from stitchmesh import box, compose, quadrilateral
from stitchmesh.fem import (
    Material,
    Support,
    ThermalMaterial,
    Traction,
    assemble_system,
    solve,
)
from stitchmesh.fem import solvers as solvers_module
from stitchmesh.fem.problem import Source
from stitchmesh.fem.solvers import (
    MEMORY_FRACTION,
    SOLVERS,
    NotConvergedError,
    SolverUnavailableError,
    amg_cg,
    available_memory,
    banded_cholesky,
    choose_solver,
    estimate_costs,
    installed_solvers,
    pardiso,
    rigid_body_modes,
    solve_system,
)
from stitchmesh.optional import available
from stitchmesh.renumber import renumber
from stitchmesh.tolerances import AMG_RELATIVE_RESIDUAL


def _needs(solver: str):
    package = solvers_module.OPTIONAL_PACKAGES.get(solver)
    missing = package is not None and not available(package)  # absent, or does not import
    return pytest.param(solver, marks=pytest.mark.skipif(
        missing, reason=f"{package} is not installed or does not import (pip install "
                        f"'stitchmesh[solvers]')"))


OTHERS = [_needs("sparse"), _needs("pardiso"), _needs("amg")]
ALL = [_needs(name) for name in SOLVERS]


def stitched_2d():
    """Two quadrilaterals stitched along x = 2, clamped at x = 0, pulled and sheared at x = 5."""
    left = quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1.2]], (8, 5), name="left")
    right = quadrilateral([[2, 0], [5, 0.3], [5, 1.1], [2, 1]], (9, 5), name="right")
    mesh, _ = compose([left, right])
    ends = mesh.points[:, 0]
    sets = {"clamp": np.flatnonzero(ends < 1e-9), "end": np.flatnonzero(ends > 5 - 1e-9)}
    return (renumber(_with_sets(mesh, sets)).mesh, Material(1.0, 0.3, plane="stress"),
            [Traction("end", [0.2, -0.1])])


def stitched_3d():
    """Two boxes stitched along z = 1, clamped at z = 0, sheared at z = 2."""
    a = box((1, 1, 1), (3, 3, 4), origin=(0, 0, 0), name="lower")
    b = box((1, 1, 1), (3, 3, 4), origin=(0, 0, 1), name="upper")
    mesh, _ = compose([a, b])
    z = mesh.points[:, 2]
    sets = {"clamp": np.flatnonzero(z < 1e-9), "end": np.flatnonzero(z > 2 - 1e-9)}
    return (renumber(_with_sets(mesh, sets)).mesh, Material(1.0, 0.3),
            [Traction("end", [0.1, 0.05, -0.2])])


def _with_sets(mesh, sets):
    from stitchmesh import Mesh

    return Mesh(mesh.points, mesh.cells, mesh.cell_type, {**mesh.node_sets, **sets},
                dict(mesh.cell_sets), mesh.name)


MODELS = {"2D": stitched_2d, "3D": stitched_3d}


def _condition_number(matrix) -> float:
    values = np.linalg.eigvalsh(matrix.toarray())
    return float(values[-1] / values[0])


@pytest.mark.parametrize("solver", OTHERS)
@pytest.mark.parametrize("dim", list(MODELS))
def test_every_solver_gives_the_banded_displacements(dim, solver):
    mesh, material, loads = MODELS[dim]()
    reference = solve(mesh, material, [Support("clamp")], loads, solver="banded")
    other = solve(mesh, material, [Support("clamp")], loads, solver=solver)
    assert other.report.solver == solver and other.report.requested == solver
    scale = np.abs(reference.displacement).max()
    error = np.abs(other.displacement - reference.displacement).max() / scale
    if solver != "amg":
        assert error < 1e-11  # direct solvers: round-off of a matrix with l ~ 100
        return
    # CG stops at ||r|| <= 1e-10 ||b||, so ||x - x*|| / ||x*|| <= cond(K) ||r|| / ||b||:
    # that bound (a theorem, cond(K) ~ 1e3 here) is the tolerance, and the measured error
    # is far below it
    system = assemble_system(mesh, material, [Support("clamp")], loads)
    matrix, _ = system.reduced()
    assert other.report.relative_residual <= 10 * AMG_RELATIVE_RESIDUAL
    free = system.free  # the unknowns, in the 2-norm of the bound
    u, u_ref = other.displacement.ravel()[free], reference.displacement.ravel()[free]
    bound = _condition_number(matrix) * other.report.relative_residual
    assert np.linalg.norm(u - u_ref) / np.linalg.norm(u_ref) <= bound
    assert error < 1e-7
    assert 0 < other.report.iterations < 100


@pytest.mark.parametrize("solver", OTHERS)
def test_every_solver_solves_heat(solver):
    mesh = renumber(box((1, 2, 1), (4, 6, 3), origin=(0, 0, 0))).mesh
    supports, loads = [Support("ymin", value=1.0)], [Source(2.0)]
    reference = solve(mesh, ThermalMaterial(3.0), supports, loads, solver="banded")
    other = solve(mesh, ThermalMaterial(3.0), supports, loads, solver=solver)
    np.testing.assert_allclose(other.temperature, reference.temperature, rtol=1e-7)


def test_rigid_body_modes_are_the_nullspace_of_the_free_stiffness():
    for mesh, material, _ in (stitched_2d(), stitched_3d()):
        system = assemble_system(mesh, material)
        modes = rigid_body_modes(mesh.points, mesh.dim)
        assert modes.shape == (mesh.dim * mesh.n, 3 if mesh.dim == 2 else 6)
        assert np.linalg.matrix_rank(modes) == modes.shape[1]
        scale = abs(system.matrix).max() * np.abs(modes).max()
        assert np.abs(system.matrix @ modes).max() < 1e-12 * scale
    assert rigid_body_modes(np.zeros((4, 3)), 1).shape == (4, 1)
    with pytest.raises(ValueError, match="dofs_per_node: expected 1 or the dimension 3"):
        rigid_body_modes(np.zeros((4, 3)), 2)


@pytest.mark.parametrize("solver", [_needs("pardiso"), _needs("amg")])
def test_a_support_missing_is_reported(solver):
    mesh, material, loads = stitched_3d()
    with pytest.raises(ValueError, match="singular|rigid-body|residual"):
        solve(mesh, material, [Support("clamp", components=["z"])], loads, solver=solver)


def test_auto_is_the_default_and_says_why():
    mesh, material, loads = stitched_3d()
    solution = solve(mesh, material, [Support("clamp")], loads)
    report = solution.summary()
    assert report["requested"] == "auto" and report["solver"] == "banded"
    assert report["reason"].startswith("banded: the fastest estimate that fits")
    assert {e["solver"] for e in report["estimates"]} == {"banded", "sparse", "pardiso", "amg"}


# -- the decision, on given sizes ------------------------------------------------------------
EVERYTHING = {"banded", "sparse", "pardiso", "amg"}
PLENTY = 24 << 30


@pytest.mark.parametrize(("dofs", "width", "nnz", "dim", "expected"), [
    (3_000, 200, 200_000, 3, "banded"),            # small 3D
    (18_900, 700, 1_365_000, 3, "banded"),         # issue 12's first row
    (141_288, 2_600, 10_500_000, 3, "amg"),        # issue 12's last row
    (20_000, 150, 350_000, 2, "banded"),           # 2D plate, 20k DOFs
])
def test_auto_choice_on_given_sizes(dofs, width, nnz, dim, expected):
    choice = choose_solver(dofs, width, nnz, dim, available_bytes=PLENTY, installed=EVERYTHING)
    assert choice.solver == expected, choice.reason
    assert choice.reason.startswith(f"{expected}: the fastest estimate that fits in 25.8 GB")


def test_auto_without_the_extras_and_without_amg():
    large = (141_288, 2_600, 10_500_000, 3)
    choice = choose_solver(*large, available_bytes=PLENTY, installed={"banded", "sparse"})
    assert choice.solver == "banded"
    assert "not installed: pardiso, amg (pip install 'stitchmesh[solvers]')" in choice.reason
    choice = choose_solver(*large, available_bytes=PLENTY,
                           installed={"banded", "sparse", "pardiso"})
    assert choice.solver == "pardiso"


def test_auto_never_takes_what_does_not_fit():
    large = (141_288, 2_600, 10_500_000, 3)
    estimates = {e.solver: e for e in estimate_costs(*large, installed=EVERYTHING)}
    # just enough for PARDISO, not for the band
    budget = int(estimates["pardiso"].bytes / MEMORY_FRACTION) + 1
    assert estimates["banded"].bytes > MEMORY_FRACTION * budget
    choice = choose_solver(*large, available_bytes=budget,
                           installed={"banded", "sparse", "pardiso"})
    assert choice.solver == "pardiso" and "too big: banded, sparse" in choice.reason
    # nothing fits: the smallest
    choice = choose_solver(*large, available_bytes=1 << 20, installed=EVERYTHING)
    assert choice.solver == "amg"
    assert choice.reason.startswith("amg: no estimate fits in 0.00105 GB available")
    # the band's storage is 8 l N
    assert estimates["banded"].bytes >= 8 * 2_600 * 141_288


def test_estimates_grow_with_size():
    for dim in (2, 3):
        small = estimate_costs(10_000, 300, 500_000, dim, installed=EVERYTHING)
        large = estimate_costs(100_000, 1_500, 5_000_000, dim, installed=EVERYTHING)
        for a, b in zip(small, large, strict=True):
            assert a.solver == b.solver and b.seconds > a.seconds and b.bytes > a.bytes


def test_available_memory_and_installed_solvers():
    assert available_memory() > 0
    assert {"banded", "sparse"} <= set(installed_solvers()) <= set(SOLVERS[1:])


def test_a_missing_extra_names_the_package_and_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pypardiso", None)  # import pypardiso -> ImportError
    monkeypatch.setitem(sys.modules, "pyamg", None)
    matrix, rhs = sp.identity(3, format="csr"), np.ones(3)
    with pytest.raises(SolverUnavailableError, match=r"pip install 'stitchmesh\[solvers\]'") \
            as caught:
        pardiso(matrix, rhs)
    assert (caught.value.solver, caught.value.package, caught.value.extra) == (
        "pardiso", "pypardiso", "solvers")
    assert isinstance(caught.value, ImportError) and isinstance(caught.value, ValueError)
    with pytest.raises(SolverUnavailableError, match="needs pyamg"):
        amg_cg(matrix, rhs)


def test_auto_falls_back_to_a_direct_solver_when_amg_does_not_converge(monkeypatch):
    mesh, material, loads = stitched_3d()
    system = assemble_system(mesh, material, [Support("clamp")], loads)
    matrix, rhs = system.reduced()
    real = choose_solver

    def amg_first(*args, **kwargs):
        choice = real(*args, **kwargs)
        return type(choice)("amg", "amg: forced", choice.estimates, choice.available_bytes)

    def no_convergence(*args, **kwargs):
        raise NotConvergedError("amg", 500, 1e-3, 1e-10)

    monkeypatch.setattr(solvers_module, "choose_solver", amg_first)
    monkeypatch.setattr(solvers_module, "amg_cg", no_convergence)
    x, report = solve_system(matrix, rhs, "auto", points=mesh.points, free=system.free,
                             dofs_per_node=3)
    assert report.solver == "banded" and report.requested == "auto"
    assert report.reason.startswith("banded: amg did not converge")
    np.testing.assert_allclose(x, banded_cholesky(matrix, rhs)[0])


def test_unknown_solver():
    with pytest.raises(ValueError, match=r"solver: expected one of \['auto', 'banded'"):
        solve_system(sp.identity(2, format="csr"), np.ones(2), "cg")


def test_the_banded_solver_runs_blas_on_one_thread_unless_told(monkeypatch):
    from stitchmesh.fem import linear

    threadpoolctl = pytest.importorskip("threadpoolctl")
    seen = []
    original = linear.factor_band

    def factor(band):
        seen.append(max([info["num_threads"] for info in threadpoolctl.threadpool_info()
                         if info["user_api"] == "blas"], default=1))
        return original(band)

    monkeypatch.setattr(linear, "factor_band", factor)
    for name in linear.THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    matrix = sp.diags([np.full(50, 4.0), np.full(49, -1.0), np.full(49, -1.0)], [0, 1, -1])
    banded_cholesky(matrix, np.ones(50))
    assert seen == [1]


def test_auto_passes_over_an_installed_package_that_does_not_import(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyamg", None)  # there, but import pyamg fails
    monkeypatch.setattr(solvers_module, "installed_solvers",
                        lambda: ("banded", "sparse", "amg"))

    def amg_first(*args, **kwargs):
        installed = kwargs.get("installed") or ("banded", "sparse", "amg")
        return solvers_module.Choice(
            "amg" if "amg" in installed else "sparse", "test", tuple(
                solvers_module.Estimate(name, 1, 1.0, name in installed)
                for name in ("banded", "sparse", "pardiso", "amg")), 1 << 30)

    monkeypatch.setattr(solvers_module, "choose_solver", amg_first)
    matrix = sp.diags([np.full(20, 4.0), np.full(19, -1.0), np.full(19, -1.0)], [0, 1, -1])
    x, report = solve_system(matrix.tocsr(), np.ones(20), "auto")
    assert report.solver == "sparse" and np.allclose(matrix @ x, 1.0)


@pytest.mark.skipif(not available("pyamg"), reason="pyamg is not installed")
def test_amg_on_a_mechanism_is_caught_by_the_model_check_or_its_residual():
    from stitchmesh.errors import RigidBodyModeError

    mesh = quadrilateral([[0, 0], [10, 0], [10, 1], [0, 1]], (20, 4))
    held_in_x = [Support("left", "x")]
    # a load along the free motion: CG cannot reach the tolerance, and says so
    system = assemble_system(mesh, Material(1.0, 0.3), held_in_x, [Traction("right", [0, 1])])
    matrix, rhs = system.reduced()
    with pytest.raises(NotConvergedError):
        amg_cg(matrix, rhs, rigid_body_modes(mesh.points, 2), free=system.free,
               dofs_per_node=2)
    # a load across it: CG converges to one of infinitely many answers; the model check
    # refuses the problem before any solver runs
    with pytest.raises(RigidBodyModeError, match="translation in y"):
        solve(mesh, Material(1.0, 0.3), held_in_x, [Traction("right", [1, 0])], "amg")
