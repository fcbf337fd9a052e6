"""Linear solvers for the symmetric positive definite systems, and the choice among them.

Five names (:data:`SOLVERS`):

``"banded"``
    Banded Cholesky. The lower half band ``ab`` of shape ``(l, N)`` for ``N``
    unknowns, where ``l`` is the half bandwidth *including the diagonal* (the
    paper's equation (15): ``l = (max_i h_i + 1) V`` for ``V`` DOFs per node
    when no DOF is fixed), factored in place by LAPACK's ``dpbtrf`` in blocks
    of columns (:func:`stitchmesh.fem.linear.factor_band`, so that Ctrl-C acts
    between them) in ``O(N l^2)`` operations; the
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
SuperLU, PARDISO and AMG run on a worker thread while the main thread waits
(:func:`interruptible`), so that a signal is acted on at once. The solvers
themselves live in :mod:`.linear` (band storage, banded Cholesky, SuperLU)
and :mod:`.optional_solvers` (PARDISO, AMG); this module chooses and runs them.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import threading
from dataclasses import dataclass, replace

import numpy as np

from ..errors import (
    NotConvergedError,
    ParameterError,
    ResourceError,
    SolverUnavailableError,
)
from ..optional import available
from .constraints import rigid_body_modes
from .linear import (
    BYTES,
    Estimate,
    SolverReport,
    banded_cholesky,
    lower_band,
    matrix_half_bandwidth,
    sparse_direct,
    square_matrix,
)
from .optional_solvers import EXTRA, OPTIONAL_PACKAGES, amg_cg, pardiso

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

MEMORY_FRACTION = 0.8
"""``auto`` takes only solvers whose estimated memory is at most this fraction of the
memory available (:func:`available_memory`)."""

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


def installed_solvers() -> tuple[str, ...]:
    """The solvers whose packages are installed (not importing them), in :data:`SOLVERS`
    order. ``auto`` imports the one it picks before it runs, and picks again without it
    if it does not import (pypardiso without its MKL library)."""
    return tuple(name for name in SOLVERS[1:]
                 if name not in OPTIONAL_PACKAGES
                 or importlib.util.find_spec(OPTIONAL_PACKAGES[name]) is not None)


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
AMGBYTES_PER_ENTRY = 60.0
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
    (:data:`AMG_SECONDS_PER_ENTRY`, :data:`AMGBYTES_PER_ENTRY`).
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
        Estimate("banded", int(BYTES * width * n + 2.0 * matrix_bytes),
                 band_ops / rate, "banded" in installed),
        Estimate("sparse", int(SUPERLU_MEMORY * nd_bytes),
                 SUPERLU_SLOWDOWN * nd_seconds, "sparse" in installed),
        Estimate("pardiso", int(nd_bytes), nd_seconds, "pardiso" in installed),
        Estimate("amg", int(AMGBYTES_PER_ENTRY * nnz), AMG_SECONDS_PER_ENTRY[dim] * nnz,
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
    matrix = square_matrix(matrix)
    dim = 3 if points is None else np.shape(points)[1]
    size = (matrix.shape[0], matrix_half_bandwidth(matrix), matrix.nnz, dim, dofs_per_node)
    if solver != "auto":
        refuse_if_too_big(solver, estimate_costs(*size))
        x, report = _run(solver, matrix, rhs, points, free, dofs_per_node)
        return x, replace(report, requested=solver)
    choice = choose_solver(*size)
    broken = []
    while choice.solver in OPTIONAL_PACKAGES and not available(OPTIONAL_PACKAGES[choice.solver]):
        broken.append(choice.solver)  # installed, but it does not import
        choice = choose_solver(*size, installed=[e.solver for e in choice.estimates
                                                 if e.installed and e.solver not in broken])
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
    if solver == "banded":  # in blocks, on this thread: LAPACK would hold a worker's GIL
        return banded_cholesky(matrix, rhs)
    if solver == "sparse":
        return interruptible(sparse_direct, matrix, rhs)
    if solver == "pardiso":
        return interruptible(pardiso, matrix, rhs)
    modes = None
    if points is not None:
        modes = rigid_body_modes(points, dofs_per_node)
        if free is None:
            modes = modes[: square_matrix(matrix).shape[0]]
    return interruptible(amg_cg, matrix, rhs, modes, free=free, dofs_per_node=dofs_per_node)


SIGNAL_POLL_SECONDS = 0.05
"""How often the main thread wakes while a solver runs on a worker thread."""

_SIGNALS = {getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP")
            if hasattr(signal, name)}


def interruptible(function, *args, **kwargs):
    """``function(*args, **kwargs)`` on a worker thread while the main thread waits.

    SuperLU, PARDISO and pyamg release the interpreter while they compute, but
    a signal handler (Ctrl-C, SIGTERM) runs only on the main thread, between
    Python instructions: waiting in short joins keeps it responsive. If the
    wait is interrupted, the worker (a daemon thread) is left to finish or to
    end with the process. The worker blocks SIGINT, SIGTERM and SIGHUP, so that
    they reach the main thread and never interrupt a system call inside BLAS.
    Called from another thread, it just calls `function`.
    """
    if threading.current_thread() is not threading.main_thread():
        return function(*args, **kwargs)
    outcome: dict = {}

    def work():
        if hasattr(signal, "pthread_sigmask"):  # signals go to the main thread only: one
            signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)  # in BLAS corrupted its memory
        try:
            outcome["value"] = function(*args, **kwargs)
        except BaseException as error:  # handed to the caller below
            outcome["error"] = error

    worker = threading.Thread(target=work, name="stitchmesh-solver", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(SIGNAL_POLL_SECONDS)
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]
