"""Band storage, banded Cholesky and SuperLU: the direct solvers scipy provides.

What every solver returns (:class:`SolverReport`) lives here too. See
:mod:`stitchmesh.fem.solvers` for the solvers and the choice among them.
"""

from __future__ import annotations

import os
import time
from contextlib import nullcontext
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg import get_lapack_funcs, solve_triangular

from ..errors import ParameterError, SingularSystemError
from ..optional import available, require
from ..tolerances import SINGULAR_PIVOT_RELATIVE

__all__ = [
    "CHUNK_OPERATIONS",
    "SINGULAR",
    "Estimate",
    "SolverReport",
    "banded_cholesky",
    "factor_band",
    "lower_band",
    "matrix_half_bandwidth",
    "one_blas_thread",
    "sparse_direct",
    "square_matrix",
    "substitute_band",
]

BYTES = np.dtype(np.float64).itemsize
"""Bytes of a stored matrix value."""


@dataclass(frozen=True)
class Estimate:
    """What :func:`estimate_costs` expects one solver to need.

    Attributes
    ----------
    solver : str
    bytes : int
        Peak memory of the solve (factor or hierarchy, the matrix copies it makes).
    seconds : float
        Factorization (setup) plus substitution (iterations), on one core.
    installed : bool
        Whether its package can be imported.
    """

    solver: str
    bytes: int
    seconds: float
    installed: bool = True

    def to_dict(self) -> dict:
        """Plain Python values."""
        return asdict(self)


@dataclass(frozen=True)
class SolverReport:
    """What a linear solve took.

    Attributes
    ----------
    solver : str
        The solver that ran: ``"banded"``, ``"sparse"``, ``"pardiso"`` or ``"amg"``.
    dofs : int
        Unknowns of the system solved (the free DOFs).
    half_bandwidth : int
        ``l``: stored entries per column of the lower band, diagonal included.
    band_bytes : int
        ``8 l dofs``, the storage of the band (what the banded solver uses,
        whichever solver ran).
    factor_bytes : int
        Storage of what the solver actually built: the band for the banded
        solver; the values (8 bytes) and row indices (4 bytes) of ``L`` and
        ``U`` for SuperLU; PARDISO's own count of its factor and permanent
        memory; the matrices of the multigrid hierarchy (values and indices)
        for AMG.
    factor_seconds, substitution_seconds : float
        Wall time of the factorization (for PARDISO with its ordering; for
        AMG the setup of the hierarchy) and of the triangular solves (for AMG
        the CG iterations).
    requested : str
        The solver asked for: `solver`, or ``"auto"`` (empty when a solver
        function was called directly).
    reason : str
        Why ``auto`` chose `solver` (empty when a solver was named).
    iterations : int or None
        CG iterations (AMG only).
    relative_residual : float or None
        ``||b - A x|| / ||b||`` of the result (AMG only).
    estimates : tuple of Estimate
        ``auto``'s estimates for every candidate (empty when a solver was named).
    """

    solver: str
    dofs: int
    half_bandwidth: int
    band_bytes: int
    factor_bytes: int
    factor_seconds: float
    substitution_seconds: float
    requested: str = ""
    reason: str = ""
    iterations: int | None = None
    relative_residual: float | None = None
    estimates: tuple[Estimate, ...] = field(default=())

    @property
    def solve_seconds(self) -> float:
        """Factorization plus substitution."""
        return self.factor_seconds + self.substitution_seconds

    def to_dict(self) -> dict:
        """Plain Python values, with ``solve_seconds`` added and ``estimates`` a list of dicts."""
        out = {**asdict(self), "solve_seconds": self.solve_seconds}
        out["estimates"] = [e.to_dict() for e in self.estimates]
        return out


def square_matrix(matrix, what: str = "matrix") -> sp.csr_matrix:
    """`matrix` as CSR, or a ParameterError unless it is square."""
    matrix = sp.csr_matrix(matrix)
    if matrix.shape[0] != matrix.shape[1]:
        raise ParameterError(f"{what}: expected a square matrix, got shape {matrix.shape}")
    return matrix


def matrix_half_bandwidth(matrix) -> int:
    """``l = max(i - j) + 1`` over the stored entries of the lower triangle.

    Parameters
    ----------
    matrix : (N, N) sparse matrix or array_like
        Symmetric in pattern (only the lower triangle is read).

    Returns
    -------
    int
        1 for a diagonal matrix.
    """
    coo = square_matrix(matrix).tocoo()
    if coo.nnz == 0:
        return 1
    return int(max((coo.row - coo.col).max(), 0)) + 1


def lower_band(matrix, half_bandwidth: int | None = None) -> np.ndarray:
    """The lower band of a symmetric matrix in LAPACK's storage.

    Parameters
    ----------
    matrix : (N, N) sparse matrix
    half_bandwidth : int, optional
        ``l``; default :func:`matrix_half_bandwidth`.

    Returns
    -------
    (l, N) float ndarray
        ``ab[i - j, j] = A[i, j]`` for ``0 <= i - j < l`` (the lower form of
        :func:`scipy.linalg.cholesky_banded`), in column-major (Fortran) order,
        so that LAPACK factors it in place instead of a copy.
    """
    coo = sp.tril(square_matrix(matrix)).tocoo()
    width = matrix_half_bandwidth(coo) if half_bandwidth is None else int(half_bandwidth)
    offset = coo.row - coo.col
    if offset.size and offset.max() >= width:
        raise ParameterError(f"half_bandwidth: the matrix has entries {offset.max()} below the "
                             f"diagonal, more than half_bandwidth - 1 = {width - 1}")
    band = np.zeros((coo.shape[0], width)).T  # column-major: LAPACK factors it in place
    band[offset, coo.col] = coo.data
    return band


SINGULAR = ("the system matrix is singular or not positive definite{where}: the supports "
             "probably leave a rigid-body motion (or, for heat, no temperature is prescribed)")



CHUNK_OPERATIONS = 1e9
"""The banded Cholesky factors (and substitutes) at most about this many floating-point
operations in one LAPACK call (a tenth of a second or so), so that a signal (Ctrl-C) is
acted on between calls: LAPACK holds the interpreter while it runs."""

_dpbtrf, _dtbtrs = get_lapack_funcs(("pbtrf", "tbtrs"), dtype=np.float64)


def _coupling_indices(band: np.ndarray, start: int, stop: int):
    """Where the entries of rows ``stop .. stop + r - 1`` and columns ``first .. stop - 1``
    lie in `band`: (offsets, columns, inside), each (r, q), and `first`."""
    width, n = band.shape
    rows = min(width - 1, n - stop)
    first = max(start, stop - width + 1)
    offsets = stop + np.arange(rows)[:, None] - np.arange(first, stop)[None, :]
    inside = offsets < width
    columns = np.broadcast_to(np.arange(first, stop), offsets.shape)
    return np.minimum(offsets, width - 1), columns, inside, first


def _coupling(band: np.ndarray, start: int, stop: int):
    """The entries below column block ``[start, stop)`` as a dense (r, q) array (rows
    ``stop ..``, columns ``first .. stop - 1``), and `first`."""
    offsets, columns, inside, first = _coupling_indices(band, start, stop)
    return np.where(inside, band[offsets, columns], 0.0), first


def _triangle(band: np.ndarray, first: int, stop: int) -> np.ndarray:
    """The dense lower triangle of rows and columns ``first .. stop - 1`` of the band."""
    q = stop - first
    a, b = np.tril_indices(q)
    dense = np.zeros((q, q))
    dense[a, b] = band[a - b, first + b]
    return dense


def _chunk_columns(width: int, operations: float) -> int:
    return max(1, int(CHUNK_OPERATIONS / operations))


def factor_band(band: np.ndarray) -> np.ndarray:
    """Cholesky-factor a lower band in place (LAPACK ``dpbtrf``), in column blocks.

    Parameters
    ----------
    band : (l, N) float ndarray, column-major
        As :func:`lower_band` gives it; overwritten by the band of ``L``.

    Returns
    -------
    (l, N) float ndarray
        `band`, factored.

    Raises
    ------
    SingularSystemError
        If a leading minor is not positive definite.

    Notes
    -----
    A block of ``K`` columns (``K l^2`` about :data:`CHUNK_OPERATIONS`) is
    factored by ``dpbtrf`` as if it were the whole matrix; the entries below it
    follow by one triangular solve (``L21 = A21 L11^-T``) and their outer
    products are taken from the next ``l - 1`` columns (``A22 -= L21 L21^T``)
    before the next block: the right-looking block Cholesky, in the band's own
    storage.
    """
    width, n = band.shape
    size = _chunk_columns(width, float(width) * width)
    for start in range(0, n, size):
        stop = min(start + size, n)
        piece = band[:, start:stop]
        factored, info = _dpbtrf(piece, lower=1, overwrite_ab=1)
        if info > 0:
            raise SingularSystemError(SINGULAR.format(
                where=f" ({start + info}-th leading minor not positive definite)"))
        if not np.shares_memory(factored, piece):
            piece[...] = factored
        if stop < n:  # L21 = A21 L11^-T, then A22 -= L21 L21^T
            offsets, columns, inside, first = _coupling_indices(band, start, stop)
            coupling = np.where(inside, band[offsets, columns], 0.0)
            coupling = solve_triangular(_triangle(band, first, stop), coupling.T,
                                        lower=True, check_finite=False).T
            band[offsets[inside], columns[inside]] = coupling[inside]
            update = coupling @ coupling.T
            a, b = np.tril_indices(len(update))
            band[a - b, stop + b] -= update[a, b]
    return band


def substitute_band(factor: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``L L^T x = b`` with the band of ``L`` (:func:`factor_band`), in row blocks.

    Parameters
    ----------
    factor : (l, N) float ndarray
    rhs : (N,) or (N, k) float array_like

    Returns
    -------
    ndarray, the shape of `rhs`
    """
    width, n = factor.shape
    x = np.array(rhs, dtype=float, order="F").reshape(n, -1)
    size = _chunk_columns(width, 4.0 * width * x.shape[1])
    starts = list(range(0, n, size))
    for start in starts:  # L y = b
        stop = min(start + size, n)
        x[start:stop], _ = _dtbtrs(factor[:, start:stop], x[start:stop], uplo="L")
        if stop < n:
            coupling, first = _coupling(factor, start, stop)
            x[stop:stop + len(coupling)] -= coupling @ x[first:stop]
    for start in reversed(starts):  # L^T x = y
        stop = min(start + size, n)
        if stop < n:
            coupling, first = _coupling(factor, start, stop)
            x[first:stop] -= coupling.T @ x[stop:stop + len(coupling)]
        x[start:stop], _ = _dtbtrs(factor[:, start:stop], x[start:stop], uplo="L",
                                   trans="T")
    return x.reshape(np.shape(rhs))

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""Environment variables that set the BLAS threads; when one is set, it is obeyed."""


def one_blas_thread():
    """A context manager that runs BLAS on one thread (threadpoolctl), if it can.

    The banded factor's cost model (:mod:`stitchmesh.fem.solvers`) is for one
    thread, and a multi-threaded OpenBLAS on a busy machine can be a hundred
    times slower than one thread on the narrow bands of renumbered meshes. Does
    nothing when threadpoolctl is not installed (``pip install
    'stitchmesh[solvers]'``) or when one of :data:`THREAD_VARIABLES` is set.
    """
    if any(os.environ.get(name) for name in THREAD_VARIABLES) or not available(
            "threadpoolctl"):
        return nullcontext()
    return require("threadpoolctl", "limiting the BLAS threads").threadpool_limits(
        1, user_api="blas")


def banded_cholesky(matrix, rhs) -> tuple[np.ndarray, SolverReport]:
    """Solve ``A x = b`` for symmetric positive definite `A` by banded Cholesky.

    Parameters
    ----------
    matrix : (N, N) sparse matrix
    rhs : (N,) or (N, k) array_like

    Returns
    -------
    x : ndarray, the shape of `rhs`
    report : SolverReport

    Raises
    ------
    SingularSystemError
        If `A` is not positive definite (a support missing).

    Notes
    -----
    Factored by :func:`factor_band` and solved by :func:`substitute_band`, in
    blocks of about :data:`CHUNK_OPERATIONS` operations, so that Ctrl-C stops
    it within a fraction of a second; on one BLAS thread (:func:`one_blas_thread`).
    """
    matrix = square_matrix(matrix)
    width = matrix_half_bandwidth(matrix)
    band = lower_band(matrix, width)
    began = time.perf_counter()
    with one_blas_thread():
        factor = factor_band(band)
    factored = time.perf_counter()
    pivots = factor[0] ** 2 / np.abs(matrix.diagonal())
    if pivots.min() < SINGULAR_PIVOT_RELATIVE:
        raise SingularSystemError(SINGULAR.format(where=f" (pivot {int(pivots.argmin())} is "
                                                f"{pivots.min():.2g} of its diagonal entry)"))
    with one_blas_thread():
        x = substitute_band(factor, rhs)
    done = time.perf_counter()
    n = matrix.shape[0]
    report = SolverReport("banded", n, width, BYTES * width * n, factor.nbytes,
                          factored - began, done - factored)
    return x, report


def sparse_direct(matrix, rhs) -> tuple[np.ndarray, SolverReport]:
    """Solve ``A x = b`` with SuperLU (:func:`scipy.sparse.linalg.splu`).

    The columns are ordered by minimum degree on ``A^T + A``
    (``permc_spec="MMD_AT_PLUS_A"``), which suits symmetric matrices.

    Parameters and returns as :func:`banded_cholesky`.
    """
    matrix = square_matrix(matrix)
    width = matrix_half_bandwidth(matrix)
    began = time.perf_counter()
    try:
        lu = spla.splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A")
    except RuntimeError as error:
        raise SingularSystemError(SINGULAR.format(where=f" ({error})")) from None
    factored = time.perf_counter()
    pivots = np.abs(lu.U.diagonal()) / np.abs(matrix.diagonal()).max()
    if pivots.min() < SINGULAR_PIVOT_RELATIVE:
        raise SingularSystemError(SINGULAR.format(where=f" (a pivot is {pivots.min():.2g} of the "
                                                "largest diagonal entry)"))
    x = lu.solve(np.asarray(rhs, dtype=float))
    done = time.perf_counter()
    if not np.isfinite(x).all():
        raise SingularSystemError(SINGULAR.format(where=""))
    n = matrix.shape[0]
    factor_bytes = (lu.L.nnz + lu.U.nnz) * (BYTES + 4)
    report = SolverReport("sparse", n, width, BYTES * width * n, factor_bytes,
                          factored - began, done - factored)
    return x, report
