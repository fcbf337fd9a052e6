"""Linear solvers for the symmetric positive definite systems, and the choice among them.

Five names (:data:`SOLVERS`):

``"banded"``
    Banded Cholesky. The lower half band ``ab`` of shape ``(l, N)`` for ``N``
    unknowns, where ``l`` is the half bandwidth *including the diagonal* (the
    paper's equation (15): ``l = (max_i h_i + 1) V`` for ``V`` DOFs per node
    when no DOF is fixed), factored in place by LAPACK's ``dpbtrf``
    (:func:`scipy.linalg.cholesky_banded`) in ``O(N l^2)`` operations; the
    storage is ``8 l N`` bytes, so halving the bandwidth halves the memory and
    quarters the factor time. This is what the renumbering
    (:mod:`stitchmesh.renumber`) pays for.
``"sparse"``
    SuperLU (:func:`scipy.sparse.linalg.splu`), a general sparse LU with its
    own fill-reducing column order: part of scipy, for comparison.
``"pardiso"``
    Intel MKL PARDISO through ``pypardiso`` (extra ``stitchmesh[solvers]``): a
    supernodal sparse Cholesky (matrix type 2, symmetric positive definite)
    after a METIS nested-dissection ordering.
``"amg"``
    Conjugate gradients preconditioned by a smoothed-aggregation algebraic
    multigrid V-cycle (``pyamg``, extra ``stitchmesh[solvers]``), with the
    rigid-body modes as near-nullspace for elasticity. Memory grows like the
    matrix, not like a factor.
``"auto"``
    :func:`choose_solver` estimates the memory and time of each installed
    solver from the number of unknowns, the half bandwidth, the stored
    entries and the dimension, and takes the fastest whose memory fits in
    :data:`MEMORY_FRACTION` of the available memory; the report says which and
    why.

The optional packages are imported only when their solver runs; a missing
one is a :class:`SolverUnavailableError` naming the package and the extra.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import (
    MissingPackageError,
    NotConvergedError,
    ParameterError,
    ResourceError,
    SingularSystemError,
    SolverUnavailableError,
)
from ..optional import available, require
from ..tolerances import AMG_RELATIVE_RESIDUAL, SINGULAR_PIVOT_RELATIVE
from .constraints import rigid_body_modes

__all__ = [
    "EXTRA",
    "MEMORY_FRACTION",
    "OPTIONAL_PACKAGES",
    "SOLVERS",
    "Choice",
    "Estimate",
    "NotConvergedError",
    "SolverReport",
    "SolverUnavailableError",
    "amg_cg",
    "available_memory",
    "banded_cholesky",
    "choose_solver",
    "estimate_costs",
    "installed_solvers",
    "lower_band",
    "matrix_half_bandwidth",
    "pardiso",
    "rigid_body_modes",
    "solve_system",
    "sparse_direct",
]

SOLVERS = ("auto", "banded", "sparse", "pardiso", "amg")
"""Names of the linear solvers; ``"auto"`` picks one of the other four."""

EXTRA = "solvers"
"""The extra that installs the optional solvers: ``pip install 'stitchmesh[solvers]'``."""

OPTIONAL_PACKAGES = {"pardiso": "pypardiso", "amg": "pyamg"}
"""The package each optional solver imports."""

MEMORY_FRACTION = 0.8
"""``auto`` takes only solvers whose estimated memory is at most this fraction of the
memory available (:func:`available_memory`)."""

_BYTES = np.dtype(np.float64).itemsize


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
class Choice:
    """What ``auto`` chose and why.

    Attributes
    ----------
    solver : str
        One of ``"banded"``, ``"sparse"``, ``"pardiso"``, ``"amg"``.
    reason : str
        One sentence: the estimates that decided.
    estimates : tuple of Estimate
        Every candidate, installed or not.
    available_bytes : int
    """

    solver: str
    reason: str
    estimates: tuple[Estimate, ...]
    available_bytes: int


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
        :func:`scipy.linalg.cholesky_banded`), in column-major (Fortran) order,
        so that LAPACK factors it in place instead of a copy.
    """
    coo = sp.tril(_square(matrix)).tocoo()
    width = matrix_half_bandwidth(coo) if half_bandwidth is None else int(half_bandwidth)
    offset = coo.row - coo.col
    if offset.size and offset.max() >= width:
        raise ParameterError(f"half_bandwidth: the matrix has entries {offset.max()} below the "
                             f"diagonal, more than half_bandwidth - 1 = {width - 1}")
    band = np.zeros((coo.shape[0], width)).T  # column-major: LAPACK factors it in place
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




def _import(solver: str):
    package = OPTIONAL_PACKAGES[solver]
    try:
        return require(package, f"the solver {solver!r}", extra=EXTRA)
    except MissingPackageError:
        raise SolverUnavailableError(solver, package, EXTRA) from None


def installed_solvers() -> tuple[str, ...]:
    """The solvers whose packages import (a package that is there but fails to load, such
    as pypardiso without its MKL library, does not count), in :data:`SOLVERS` order."""
    return tuple(name for name in SOLVERS[1:]
                 if name not in OPTIONAL_PACKAGES or available(OPTIONAL_PACKAGES[name]))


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
    import ctypes

    matrix = _square(matrix)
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
        raise SingularSystemError(_SINGULAR.format(where=f" (PARDISO error {error.value})")) \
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
            raise SingularSystemError(_SINGULAR.format(where=f" (pivot {int(ratios.argmin())} is "
                                                    f"{ratios.min():.2g} of its diagonal entry)"))
    factor_bytes = 1024 * int(solver.get_iparm(16) + solver.get_iparm(17))
    substituted = time.perf_counter()
    x = solver.solve(upper, rhs.reshape(n, -1)).reshape(rhs.shape)
    done = time.perf_counter()
    solver.free_memory(everything=True)
    if not np.isfinite(x).all():
        raise SingularSystemError(_SINGULAR.format(where=""))
    return x, SolverReport("pardiso", n, width, _BYTES * width * n, factor_bytes,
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
    matrix = _square(matrix)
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
    with warnings.catch_warnings():  # an indefinite (singular) system: the residual says so
        warnings.simplefilter("ignore", UserWarning)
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
    return x, SolverReport("amg", n, width, _BYTES * width * n, int(stored),
                           set_up - began, done - set_up, iterations=iterations,
                           relative_residual=residual)


# -- the choice -------------------------------------------------------------------------
# Cost models, per core; the constants are fitted to benchmarks/solve.py (3D boxes of
# trilinear hexahedra, 2D plates of bilinear quads, elasticity) on the 2-core
# development machine, one BLAS thread. Only their ratios matter to the choice.

BANDED_RATE = 2.6e10
"""``N l^2`` per second of ``dpbtrf`` when the band is wide (``l`` of thousands)."""
BANDED_HALF_RATE_WIDTH = 700.0
"""The half bandwidth at which ``dpbtrf`` runs at half :data:`BANDED_RATE` (narrow bands
are memory-bound): rate ``BANDED_RATE l / (l + BANDED_HALF_RATE_WIDTH)``."""
PARDISO_RATE = 1.4e10
"""Floating-point operations per second of PARDISO's numerical factorization."""
PARDISO_SECONDS_PER_DOF = 1.5e-5
"""PARDISO's ordering and symbolic analysis, per unknown."""
PARDISO_SECONDS = 0.3
"""PARDISO's fixed cost (MKL's first call in a process)."""
FILL = {2: (15.5, 1.15, 46.7, 1.5), 3: (5.0, 1.43, 3.3, 2.0)}
"""Nested dissection by dimension: ``nnz(L) = a N^p`` and flops ``= c V^(q-1) N^q`` (V DOFs per
node), fitted to PARDISO's own counts on the boxes and plates."""
AMG_SECONDS_PER_ENTRY = {2: 6.0e-6, 3: 1.2e-6}
"""Setup plus CG iterations of smoothed-aggregation AMG per stored matrix entry."""
AMG_BYTES_PER_ENTRY = 60.0
"""Peak memory of AMG (the embedded block matrix, the hierarchy, CG's vectors) per entry."""
SUPERLU_SLOWDOWN = 15.0
"""SuperLU's time against PARDISO's (a general LU, no supernodal Cholesky)."""
SUPERLU_MEMORY = 6.0
"""SuperLU's peak memory against PARDISO's."""


def available_memory() -> int:
    """Bytes of memory available to a new computation (``MemAvailable`` of /proc/meminfo).

    Elsewhere half the physical memory; 4 GiB if even that is unknown.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    except (ValueError, OSError, AttributeError):
        return 4 << 30


def estimate_costs(dofs: int, half_bandwidth: int, nnz: int, dim: int = 3,
                   dofs_per_node: int | None = None,
                   installed=None) -> tuple[Estimate, ...]:
    """Expected memory and time of each solver on a system of this size.

    Parameters
    ----------
    dofs : int
        ``N``, unknowns.
    half_bandwidth : int
        ``l`` of the matrix in its numbering (diagonal included).
    nnz : int
        Stored entries of the whole (symmetric) matrix.
    dim : {2, 3}
        Space dimension of the mesh (decides the fill of nested dissection).
    dofs_per_node : int, optional
        Default `dim` (elasticity).
    installed : collection of str, optional
        Default :func:`installed_solvers`.

    Returns
    -------
    tuple of Estimate
        For ``banded``, ``sparse``, ``pardiso``, ``amg`` in that order.

    Notes
    -----
    Banded: ``8 l N`` bytes (plus the matrix) and ``N l^2`` operations.
    PARDISO: ``nnz(L)`` and operations of nested dissection on a mesh of
    dimension `dim` (:data:`FILL`), never more than the band's, 11 bytes per
    factor entry, plus ordering time per unknown. SuperLU:
    :data:`SUPERLU_SLOWDOWN` and :data:`SUPERLU_MEMORY` times PARDISO. AMG: per stored entry
    (:data:`AMG_SECONDS_PER_ENTRY`, :data:`AMG_BYTES_PER_ENTRY`).
    """
    n, width, nnz = float(dofs), float(half_bandwidth), float(nnz)
    dim = 3 if dim not in FILL else dim
    per_node = float(dofs_per_node or dim)
    installed = set(installed_solvers() if installed is None else installed)
    matrix_bytes = 12.0 * nnz
    band_ops = n * width * width
    rate = BANDED_RATE * width / (width + BANDED_HALF_RATE_WIDTH)
    a, p, c, q = FILL[dim]
    fill = min(a * n ** p, n * width)
    ops = min(c * per_node ** (q - 1.0) * n ** q, band_ops)
    nd_seconds = PARDISO_SECONDS + PARDISO_SECONDS_PER_DOF * n + ops / PARDISO_RATE
    nd_bytes = 11.0 * fill + 2.0 * matrix_bytes
    return (
        Estimate("banded", int(_BYTES * width * n + 2.0 * matrix_bytes),
                 band_ops / rate, "banded" in installed),
        Estimate("sparse", int(SUPERLU_MEMORY * nd_bytes),
                 SUPERLU_SLOWDOWN * nd_seconds, "sparse" in installed),
        Estimate("pardiso", int(nd_bytes), nd_seconds, "pardiso" in installed),
        Estimate("amg", int(AMG_BYTES_PER_ENTRY * nnz), AMG_SECONDS_PER_ENTRY[dim] * nnz,
                 "amg" in installed),
    )


def _describe(estimate: Estimate) -> str:
    return f"{estimate.solver} {estimate.seconds:.2g} s, {estimate.bytes / 1e6:.3g} MB"


def choose_solver(dofs: int, half_bandwidth: int, nnz: int, dim: int = 3,
                  dofs_per_node: int | None = None, *, available_bytes: int | None = None,
                  installed=None) -> Choice:
    """The fastest installed solver whose memory fits, by :func:`estimate_costs`.

    A solver fits when its estimated memory is at most :data:`MEMORY_FRACTION`
    of `available_bytes` (default :func:`available_memory`). When none fits,
    the one that needs the least memory.

    Parameters
    ----------
    dofs, half_bandwidth, nnz, dim, dofs_per_node, installed
        As :func:`estimate_costs`.
    available_bytes : int, optional

    Returns
    -------
    Choice
        Its ``reason`` names the estimates that decided, for example
        ``"banded: the fastest estimate that fits in 19.6 GB (banded 0.31 s,
        110 MB; pardiso 0.55 s, ...)"``.
    """
    estimates = estimate_costs(dofs, half_bandwidth, nnz, dim, dofs_per_node, installed)
    available = int(available_memory() if available_bytes is None else available_bytes)
    budget = MEMORY_FRACTION * available
    candidates = [e for e in estimates if e.installed]
    fitting = [e for e in candidates if e.bytes <= budget]
    others = "; ".join(_describe(e) for e in candidates)
    missing = [e.solver for e in estimates if not e.installed]
    note = (f"; not installed: {', '.join(missing)} (pip install 'stitchmesh[{EXTRA}]')"
            if missing else "")
    if fitting:
        best = min(fitting, key=lambda e: e.seconds)
        refused = [e.solver for e in candidates if e not in fitting]
        too_big = f"; too big: {', '.join(refused)}" if refused else ""
        reason = (f"{best.solver}: the fastest estimate that fits in {available / 1e9:.3g} GB "
                  f"available ({others}){too_big}{note}")
    else:
        best = min(candidates, key=lambda e: e.bytes)
        reason = (f"{best.solver}: no estimate fits in {available / 1e9:.3g} GB available, "
                  f"this one needs the least ({others}){note}")
    return Choice(best.solver, reason, estimates, available)


def refuse_if_too_big(solver: str, estimates) -> None:
    """Raise :class:`~stitchmesh.errors.ResourceError` before solving if `solver`'s
    estimated memory exceeds :func:`stitchmesh.limits.memory_limit`, naming a solver
    that fits, if one does."""
    from ..limits import format_bytes, memory_limit

    chosen = next(e for e in estimates if e.solver == solver)
    limit = memory_limit()
    if chosen.bytes <= limit:
        return
    fits = [e.solver for e in estimates if e.installed and e.bytes <= limit]
    hint = (f"; --solver {fits[0]} needs less" if fits else
            "; no solver fits: a coarser mesh, or a machine with more memory")
    raise ResourceError(f"the {solver} solver needs about {format_bytes(chosen.bytes)} of "
                        f"memory, more than the limit of {format_bytes(limit)}{hint}",
                        field="solver", estimate=chosen.bytes, limit=limit)


def solve_system(matrix, rhs, solver: str = "auto", *, points=None, free=None,
                 dofs_per_node: int = 1) -> tuple[np.ndarray, SolverReport]:
    """Solve with the solver named `solver` (one of :data:`SOLVERS`).

    Parameters
    ----------
    matrix : (N, N) sparse matrix
        Symmetric positive definite.
    rhs : (N,) array_like
    solver : str
    points : (n, d) array_like, optional
        The mesh's nodes: their dimension decides ``auto``'s fill estimate
        (default 3) and they give AMG its rigid-body modes.
    free : (N,) int array_like, optional
        The DOFs of all ``n dofs_per_node`` that the unknowns are.
    dofs_per_node : int

    Returns
    -------
    x : (N,) ndarray
    report : SolverReport
        For ``auto``, with ``requested="auto"``, the ``reason`` and the
        ``estimates``. If AMG was chosen and does not converge, the fastest
        direct solver that fits runs instead, and the reason says so.
    """
    if solver not in SOLVERS:
        raise ParameterError(f"solver: expected one of {list(SOLVERS)}, got {solver!r}")
    matrix = _square(matrix)
    dim = 3 if points is None else np.shape(points)[1]
    size = (matrix.shape[0], matrix_half_bandwidth(matrix), matrix.nnz, dim, dofs_per_node)
    if solver != "auto":
        refuse_if_too_big(solver, estimate_costs(*size))
        x, report = _run(solver, matrix, rhs, points, free, dofs_per_node)
        return x, replace(report, requested=solver)
    choice = choose_solver(*size)
    refuse_if_too_big(choice.solver, choice.estimates)
    reason = choice.reason
    try:
        x, report = _run(choice.solver, matrix, rhs, points, free, dofs_per_node)
    except NotConvergedError as error:
        budget = MEMORY_FRACTION * choice.available_bytes
        direct = [e for e in choice.estimates
                  if e.installed and e.solver != "amg" and e.bytes <= budget] or [
                      e for e in choice.estimates if e.installed and e.solver != "amg"]
        fallback = min(direct, key=lambda e: e.seconds).solver
        reason = f"{fallback}: amg did not converge ({error}); {reason}"
        x, report = _run(fallback, matrix, rhs, points, free, dofs_per_node)
    return x, replace(report, requested="auto", reason=reason, estimates=choice.estimates)


def _run(solver, matrix, rhs, points, free, dofs_per_node):
    if solver == "banded":
        return banded_cholesky(matrix, rhs)
    if solver == "sparse":
        return sparse_direct(matrix, rhs)
    if solver == "pardiso":
        return pardiso(matrix, rhs)
    modes = None
    if points is not None:
        modes = rigid_body_modes(points, dofs_per_node)
        if free is None:
            modes = modes[: _square(matrix).shape[0]]
    return amg_cg(matrix, rhs, modes, free=free, dofs_per_node=dofs_per_node)
