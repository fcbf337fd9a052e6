"""Direct solvers for the symmetric positive definite systems: banded Cholesky and sparse LU.

The banded solver stores only the band that the node numbering gives: the
lower half band ``ab`` of shape ``(l, N)`` for ``N`` unknowns, where ``l`` is
the half bandwidth *including the diagonal* (the paper's equation (15):
``l = (max_i h_i + 1) V`` for ``V`` DOFs per node when no DOF is fixed).
LAPACK's ``dpbtrf`` (:func:`scipy.linalg.cholesky_banded`) factors it in place
in ``O(N l^2)`` operations; the storage is ``8 l N`` bytes, so halving the
bandwidth halves the memory and quarters the factor time. This is what the
renumbering (:mod:`stitchmesh.renumber`) pays for.

The sparse solver (SuperLU through :func:`scipy.sparse.linalg.splu`) finds
its own fill-reducing column order and so hardly depends on the numbering;
it is there for comparison (``benchmarks/solve.py``).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ParameterError, SingularSystemError
from ..tolerances import SINGULAR_PIVOT_RELATIVE

__all__ = [
    "SOLVERS",
    "SolverReport",
    "banded_cholesky",
    "lower_band",
    "matrix_half_bandwidth",
    "solve_system",
    "sparse_direct",
]

SOLVERS = ("banded", "sparse")
"""Names of the linear solvers."""

_BYTES = np.dtype(np.float64).itemsize


@dataclass(frozen=True)
class SolverReport:
    """What a linear solve took.

    Attributes
    ----------
    solver : str
        ``"banded"`` or ``"sparse"``.
    dofs : int
        Unknowns of the system solved (the free DOFs).
    half_bandwidth : int
        ``l``: stored entries per column of the lower band, diagonal included.
    band_bytes : int
        ``8 l dofs``, the storage of the band (what the banded solver uses,
        whichever solver ran).
    factor_bytes : int
        Storage of the factor actually computed: the band for the banded
        solver; the values (8 bytes) and row indices (4 bytes) of ``L`` and
        ``U`` for SuperLU.
    factor_seconds, substitution_seconds : float
        Wall time of the factorization and of the triangular solves.
    """

    solver: str
    dofs: int
    half_bandwidth: int
    band_bytes: int
    factor_bytes: int
    factor_seconds: float
    substitution_seconds: float

    @property
    def solve_seconds(self) -> float:
        """Factorization plus substitution."""
        return self.factor_seconds + self.substitution_seconds

    def to_dict(self) -> dict:
        """Plain Python values, with ``solve_seconds`` added."""
        return {**asdict(self), "solve_seconds": self.solve_seconds}


def _square(matrix, what: str = "matrix") -> sp.csr_matrix:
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
    coo = _square(matrix).tocoo()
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
        :func:`scipy.linalg.cholesky_banded`).
    """
    coo = sp.tril(_square(matrix)).tocoo()
    width = matrix_half_bandwidth(coo) if half_bandwidth is None else int(half_bandwidth)
    offset = coo.row - coo.col
    if offset.size and offset.max() >= width:
        raise ParameterError(f"half_bandwidth: the matrix has entries {offset.max()} below the "
                             f"diagonal, more than half_bandwidth - 1 = {width - 1}")
    band = np.zeros((width, coo.shape[0]))
    band[offset, coo.col] = coo.data
    return band


_SINGULAR = ("the system matrix is singular or not positive definite{where}: the supports "
             "probably leave a rigid-body motion (or, for heat, no temperature is prescribed)")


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
    ValueError
        If `A` is not positive definite (a support missing).
    """
    matrix = _square(matrix)
    width = matrix_half_bandwidth(matrix)
    band = lower_band(matrix, width)
    began = time.perf_counter()
    try:
        factor = la.cholesky_banded(band, lower=True, overwrite_ab=True, check_finite=False)
    except la.LinAlgError as error:
        raise SingularSystemError(_SINGULAR.format(where=f" ({error})")) from None
    factored = time.perf_counter()
    pivots = factor[0] ** 2 / np.abs(matrix.diagonal())
    if pivots.min() < SINGULAR_PIVOT_RELATIVE:
        raise SingularSystemError(_SINGULAR.format(where=f" (pivot {int(pivots.argmin())} is "
                                                f"{pivots.min():.2g} of its diagonal entry)"))
    x = la.cho_solve_banded((factor, True), np.asarray(rhs, dtype=float), check_finite=False)
    done = time.perf_counter()
    n = matrix.shape[0]
    report = SolverReport("banded", n, width, _BYTES * width * n, factor.nbytes,
                          factored - began, done - factored)
    return x, report


def sparse_direct(matrix, rhs) -> tuple[np.ndarray, SolverReport]:
    """Solve ``A x = b`` with SuperLU (:func:`scipy.sparse.linalg.splu`).

    The columns are ordered by minimum degree on ``A^T + A``
    (``permc_spec="MMD_AT_PLUS_A"``), which suits symmetric matrices.

    Parameters and returns as :func:`banded_cholesky`.
    """
    matrix = _square(matrix)
    width = matrix_half_bandwidth(matrix)
    began = time.perf_counter()
    try:
        lu = spla.splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A")
    except RuntimeError as error:
        raise SingularSystemError(_SINGULAR.format(where=f" ({error})")) from None
    factored = time.perf_counter()
    pivots = np.abs(lu.U.diagonal()) / np.abs(matrix.diagonal()).max()
    if pivots.min() < SINGULAR_PIVOT_RELATIVE:
        raise SingularSystemError(_SINGULAR.format(where=f" (a pivot is {pivots.min():.2g} of the "
                                                "largest diagonal entry)"))
    x = lu.solve(np.asarray(rhs, dtype=float))
    done = time.perf_counter()
    if not np.isfinite(x).all():
        raise SingularSystemError(_SINGULAR.format(where=""))
    n = matrix.shape[0]
    factor_bytes = (lu.L.nnz + lu.U.nnz) * (_BYTES + 4)
    report = SolverReport("sparse", n, width, _BYTES * width * n, factor_bytes,
                          factored - began, done - factored)
    return x, report


def solve_system(matrix, rhs, solver: str = "banded") -> tuple[np.ndarray, SolverReport]:
    """Solve with the solver named `solver` (one of :data:`SOLVERS`)."""
    if solver == "banded":
        return banded_cholesky(matrix, rhs)
    if solver == "sparse":
        return sparse_direct(matrix, rhs)
    raise ParameterError(f"solver: expected one of {list(SOLVERS)}, got {solver!r}")
