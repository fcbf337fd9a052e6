"""The solvers behind the extra ``stitchmesh[solvers]``: MKL PARDISO and algebraic multigrid.

Their packages (``pypardiso``, ``pyamg``) are imported through
:func:`stitchmesh.optional.require` when the solver runs; a missing one is a
:class:`~stitchmesh.errors.SolverUnavailableError` naming the package and the extra.
"""

from __future__ import annotations

import ctypes
import time
import warnings

import numpy as np
import scipy.sparse as sp

from ..errors import (
    MissingPackageError,
    NotConvergedError,
    ParameterError,
    SingularSystemError,
    SolverUnavailableError,
)
from ..optional import require
from ..tolerances import AMG_RELATIVE_RESIDUAL, SINGULAR_PIVOT_RELATIVE
from .linear import BYTES, SINGULAR, SolverReport, matrix_half_bandwidth, square_matrix

__all__ = ["EXTRA", "OPTIONAL_PACKAGES", "amg_cg", "pardiso"]

EXTRA = "solvers"
"""The extra that installs the optional solvers: ``pip install 'stitchmesh[solvers]'``."""

OPTIONAL_PACKAGES = {"pardiso": "pypardiso", "amg": "pyamg"}
"""The package each optional solver imports."""


def _import(solver: str):
    package = OPTIONAL_PACKAGES[solver]
    try:
        return require(package, f"the solver {solver!r}", extra=EXTRA)
    except MissingPackageError:
        raise SolverUnavailableError(solver, package, EXTRA) from None


def pardiso(matrix, rhs) -> tuple[np.ndarray, SolverReport]:
    """Solve ``A x = b`` for symmetric positive definite `A` with MKL PARDISO.

    Matrix type 2 (real symmetric positive definite, the upper triangle
    passed), METIS nested-dissection ordering (``iparm[2] = 2``), then
    numerical Cholesky and substitution. The pivots are read back
    (``pardiso_getdiag``) and checked as the banded solver checks its own.
    Threads: MKL's (``MKL_NUM_THREADS``).

    Parameters and returns as :func:`banded_cholesky`.

    Raises
    ------
    SolverUnavailableError
        If ``pypardiso`` is not installed.
    SingularSystemError
        If `A` is not positive definite.
    """
    pypardiso = _import("pardiso")

    matrix = square_matrix(matrix)
    n = matrix.shape[0]
    width = matrix_half_bandwidth(matrix)
    upper = sp.triu(matrix, format="csr")
    upper.sort_indices()
    rhs = np.asarray(rhs, dtype=float)
    began = time.perf_counter()
    solver = pypardiso.PyPardisoSolver(mtype=2)
    for index, value in ((1, 1), (2, 2), (18, -1), (19, -1), (56, 1)):
        solver.set_iparm(index, value)  # own settings, METIS, report nnz(L) and flops, pivots
    try:
        solver.factorize(upper)
    except pypardiso.pardiso_wrapper.PyPardisoError as error:
        solver.free_memory(everything=True)
        raise SingularSystemError(SINGULAR.format(where=f" (PARDISO error {error.value})")) \
            from None
    factored = time.perf_counter()
    pivot, diagonal = np.zeros(n), np.zeros(n)
    status = ctypes.c_int32(0)
    double = ctypes.POINTER(ctypes.c_double)
    solver.libmkl.pardiso_getdiag(solver.pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
                                  pivot.ctypes.data_as(double), diagonal.ctypes.data_as(double),
                                  ctypes.byref(ctypes.c_int32(1)), ctypes.byref(status))
    if status.value == 0:
        ratios = pivot / np.abs(matrix.diagonal())
        if ratios.min() < SINGULAR_PIVOT_RELATIVE:
            solver.free_memory(everything=True)
            raise SingularSystemError(SINGULAR.format(where=f" (pivot {int(ratios.argmin())} is "
                                                    f"{ratios.min():.2g} of its diagonal entry)"))
    factor_bytes = 1024 * int(solver.get_iparm(16) + solver.get_iparm(17))
    substituted = time.perf_counter()
    x = solver.solve(upper, rhs.reshape(n, -1)).reshape(rhs.shape)
    done = time.perf_counter()
    solver.free_memory(everything=True)
    if not np.isfinite(x).all():
        raise SingularSystemError(SINGULAR.format(where=""))
    return x, SolverReport("pardiso", n, width, BYTES * width * n, factor_bytes,
                           factored - began, done - substituted)


def amg_cg(matrix, rhs, near_nullspace=None, *, free=None, dofs_per_node: int = 1,
           rtol: float = AMG_RELATIVE_RESIDUAL,
           maxiter: int = 500) -> tuple[np.ndarray, SolverReport]:
    """Solve ``A x = b`` by CG preconditioned with smoothed-aggregation AMG (pyamg).

    With `free` and ``dofs_per_node > 1`` the system is embedded in the
    system of all ``n dofs_per_node`` DOFs (the fixed ones as identity rows
    with zero load), so that it is a block matrix of ``dofs_per_node`` square
    blocks, one per pair of nodes, and the aggregates are sets of whole nodes.
    One symmetric V-cycle (block Gauss-Seidel) per CG iteration.

    Parameters
    ----------
    matrix : (N, N) sparse matrix
    rhs : (N,) array_like
    near_nullspace : (M, k) array_like, optional
        Vectors the matrix nearly annihilates (:func:`rigid_body_modes`); M
        is the number of all DOFs when `free` is given, else N. Default the
        constant vector.
    free : (N,) int array_like, optional
        The DOFs of the full system that the rows of `matrix` are.
    dofs_per_node : int
    rtol : float
        Stop when ``||b - A x|| <= rtol ||b||``.
    maxiter : int

    Returns
    -------
    x : (N,) ndarray
    report : SolverReport
        With ``iterations`` and ``relative_residual``.

    Raises
    ------
    SolverUnavailableError
        If ``pyamg`` is not installed.
    NotConvergedError
        If the residual is still above ``rtol`` after `maxiter` iterations.
    """
    pyamg = _import("amg")
    matrix = square_matrix(matrix)
    n = matrix.shape[0]
    width = matrix_half_bandwidth(matrix)
    rhs = np.asarray(rhs, dtype=float)
    if rhs.shape != (n,):
        raise ParameterError(f"rhs: expected shape ({n},), got {rhs.shape}")
    began = time.perf_counter()
    system, load, modes = matrix, rhs, near_nullspace
    if free is not None:
        free = np.asarray(free, dtype=np.intp)
        total = len(modes) if modes is not None else int(free.max(initial=-1)) + 1
        total = -(-total // dofs_per_node) * dofs_per_node
        fixed = np.setdiff1d(np.arange(total), free)
        coo = matrix.tocoo()
        rows = np.concatenate([free[coo.row], fixed])
        cols = np.concatenate([free[coo.col], fixed])
        data = np.concatenate([coo.data, np.ones(len(fixed))])
        system = sp.csr_matrix((data, (rows, cols)), shape=(total, total))
        load = np.zeros(total)
        load[free] = rhs
        if modes is not None:
            modes = np.array(modes, dtype=float)
            modes[fixed] = 0.0
    if dofs_per_node > 1 and system.shape[0] % dofs_per_node == 0:
        system = system.tobsr(blocksize=(dofs_per_node, dofs_per_node))
    hierarchy = pyamg.smoothed_aggregation_solver(
        system, B=None if modes is None else np.asarray(modes, dtype=float))
    set_up = time.perf_counter()
    residuals: list[float] = []
    # an indefinite (singular) system: the residual says so. pyamg's CG turns its own
    # warnings to "always" while it runs, so they are recorded here rather than ignored
    with warnings.catch_warnings(record=True):
        x = hierarchy.solve(load, tol=rtol, accel="cg", maxiter=maxiter, residuals=residuals)
    done = time.perf_counter()
    if free is not None:
        x = x[free]
    scale = np.linalg.norm(rhs) or 1.0
    residual = float(np.linalg.norm(rhs - matrix @ x) / scale)
    iterations = max(len(residuals) - 1, 0)
    if not np.isfinite(residual) or residual > 10 * rtol:
        raise NotConvergedError("amg", iterations, residual, rtol)
    stored = sum(m.data.nbytes + m.indices.nbytes + m.indptr.nbytes
                 for level in hierarchy.levels
                 for m in (getattr(level, name, None) for name in ("A", "P", "R"))
                 if m is not None)
    return x, SolverReport("amg", n, width, BYTES * width * n, int(stored),
                           set_up - began, done - set_up, iterations=iterations,
                           relative_residual=residual)
