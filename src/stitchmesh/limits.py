"""Resource limits: what a request may cost, estimated before anything is allocated.

A request whose estimate exceeds its limit raises :class:`~stitchmesh.errors.ResourceError`
at once, with the estimate and the limit as attributes, instead of running for
minutes into a ``MemoryError``. The estimates are upper bounds of the peak
memory measured for the whole ``stitchmesh build`` of a mesh of that size
(meshing, checks, renumbering, writing; see :data:`BYTES_PER_CELL_NODE`).

The memory limit is the memory available now (Linux's ``MemAvailable``, at most the
machine's physical memory), or the number of bytes in
the environment variable ``STITCHMESH_MEMORY_LIMIT`` (e.g. ``2e9``).
"""

from __future__ import annotations

import math
import os

from .errors import ResourceError

__all__ = [
    "BASE_BYTES",
    "BYTES_PER_CELL_NODE",
    "BYTES_PER_MATRIX_ENTRY",
    "BYTES_PER_MATRIX_ROW",
    "BYTES_PER_PART",
    "BYTES_PER_SEARCHED_NODE",
    "MAX_COORDINATE",
    "MAX_GRADING_RATIO",
    "MAX_HINGED_BLOCKS",
    "MAX_NUMBERED_NODES",
    "MAX_PATTERN_COPIES",
    "MAX_PIXELS",
    "MAX_PIXEL_SIDE",
    "MIN_EDGE_LENGTH",
    "available_memory",
    "check_memory",
    "check_mesh_size",
    "format_bytes",
    "memory_limit",
    "mesh_bytes",
]

BYTES_PER_CELL_NODE: dict[int, int] = {2: 250, 3: 300, 4: 160, 8: 200, 9: 250, 20: 500,
                                        27: 650}
"""Peak bytes of building a mesh per (cell, node of the cell), by the nodes of a cell
(2 ``line``, 3 ``line3``, 4 ``quad``, 8 ``quad8`` or ``hexahedron``, 9 ``quad9``, 20
``hexahedron20``, 27 ``hexahedron27``): meshing, stitching, the conformity check and
the renumbering's graph, whose entries per node grow with the nodes of a cell. Upper
bounds of the peaks ``tracemalloc`` measures in ``build_model``
(``tests/test_limits_build.py``): a 60³ box of hexahedra 123 bytes, 24³ of
``hexahedron27`` 406 (15³: 627), 20³ of ``hexahedron20`` 432, a line of 200 000 cells 152,
100 000 ``line3`` 238, 200² quadrilaterals 157."""

BYTES_PER_PART = 30_000
"""Peak bytes of a build per part (a pattern copy, a piece of a composite shape): its
mesh object, node sets and step of the stitching, whatever its size (12 kB measured
for copies of a 2 x 2 quadrilateral)."""

BASE_BYTES = 10_000_000
"""Peak bytes of any build beyond those of its cells and parts (the tables of the checks)."""

BYTES_PER_SEARCHED_NODE = 2_500
"""Peak bytes per level of renumbering a component small enough for the full search
(:data:`stitchmesh.renumbering.options.LARGE_COMPONENT` nodes: several candidates and
sweeps kept at once, each with its levels): a line of 40 001 nodes (as many levels)
peaks at 78 MB, 1 950 bytes a level."""


def mesh_bytes(cells: int, nodes_per_cell: int) -> int:
    """Peak bytes of building `cells` cells of `nodes_per_cell` nodes
    (:data:`BYTES_PER_CELL_NODE`; the largest rate for a count not in the table)."""
    rate = BYTES_PER_CELL_NODE.get(int(nodes_per_cell), max(BYTES_PER_CELL_NODE.values()))
    return int(cells) * int(nodes_per_cell) * rate


BYTES_PER_MATRIX_ROW = 200
"""Peak bytes per row of renumbering a sparsity pattern (degrees, levels,
permutations and CSR row pointers, several of each): a 2 000 000-row pattern
with 3 entries peaks at 0.52 GB in ``stitchmesh renumber``."""

BYTES_PER_MATRIX_ENTRY = 64
"""Peak bytes per stored entry of renumbering a sparsity pattern (COO and CSR
copies of both triangles)."""

MAX_COORDINATE = 1e150
"""Largest coordinate magnitude of a mesh: squared distances, areas and the
products of the stiffness stay finite (a coordinate of 1e308 made the stitching's
geometry overflow)."""

MIN_EDGE_LENGTH = 1e-100
"""Shortest element edge a model may make: its cube (a hexahedron's volume) and the
products of the stiffness stay normal floating-point numbers (a ``size`` of 1e-300 was
built with a coincidence radius of 0)."""

MAX_GRADING_RATIO = 1e12
"""Largest ratio of the largest to the smallest element a grading may make along one
direction: beyond it the smallest elements vanish next to the coordinates (and
``grading ** divisions`` soon overflows to infinity)."""

MAX_PIXELS = 2**28
"""Most pixels of a raster picture (268 M, e.g. 16384 x 16384): 1 GB of RGBA."""

MAX_PIXEL_SIDE = 2**16 - 1
"""Most pixels along a side of a raster picture (the limit of the Agg renderer)."""

MAX_NUMBERED_NODES = 5_000
"""Most node numbers a picture draws: each is a text object placed clear of its
edges; 10 201 (a 100 x 100 quadrilateral) take 27 s of CPU time."""


MAX_HINGED_BLOCKS = 400
"""Most blocks of cells joined through whole facets that one connected part may have for
the hinge check of :mod:`stitchmesh.fem.constraints` (a dense eigenproblem of 6
unknowns per block in 3D: 2400 take about a second)."""


MAX_PATTERN_COPIES = 100_000
"""Most pattern copies a model may have, over all its subareas: each copy is a step of
the stitching with its own sets (a 2D tube sheet of 80 x 80 holes has 6 400)."""


def memory_limit() -> int:
    """The memory a request may take, in bytes.

    ``STITCHMESH_MEMORY_LIMIT`` (a number of bytes) if set, else the memory available
    now (at most the physical memory of the machine).
    """
    value = os.environ.get("STITCHMESH_MEMORY_LIMIT")
    if value:
        try:
            limit = float(value)
        except ValueError:
            limit = math.nan
        if not (math.isfinite(limit) and limit > 0):
            raise ResourceError(f"expected a positive number of bytes, got {value!r}",
                                field="STITCHMESH_MEMORY_LIMIT", value=value)
        return int(limit)
    try:
        physical = int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (OSError, ValueError, AttributeError):  # pragma: no cover - not POSIX
        physical = 16 * 2**30
    return min(physical, available_memory() or physical)


def available_memory() -> int | None:
    """Bytes of memory available now (Linux's ``MemAvailable``), or None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):  # pragma: no cover - not Linux
        return None
    return None  # pragma: no cover


def format_bytes(count: float) -> str:
    """`count` bytes in words: ``"5.1 GB"``, ``"7.4e+19 bytes"`` beyond petabytes."""
    for unit, size in (("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= size:
            if count >= 1e3 * 1e15:
                return f"{float(count):.2g} bytes"
            return f"{count / size:.3g} {unit}"
    return f"{int(count)} bytes"


def check_memory(estimate: float, what: str, *, field: str | None = None) -> None:
    """Raise :class:`~stitchmesh.errors.ResourceError` if `estimate` bytes exceed the limit.

    Parameters
    ----------
    estimate : int or float
        Bytes the request needs (a Python int may be arbitrarily large).
    what : str
        The request, for the message (``"a box of 200 x 200 x 200 cells"``).
    field : str, optional
        The parameter that sets the size (``"divisions"``, ``"layers"``).
    """
    limit = memory_limit()
    if estimate > limit:
        raise ResourceError(
            f"{what} needs about {format_bytes(estimate)} of memory, more than the limit "
            f"of {format_bytes(limit)} (the memory available, or STITCHMESH_MEMORY_LIMIT)",
            field=field, estimate=estimate, limit=limit)


def check_mesh_size(cells: int, nodes_per_cell: int, what: str, *,
                    field: str = "divisions") -> None:
    """Refuse a mesh of `cells` cells of `nodes_per_cell` nodes that cannot be built here."""
    check_memory(mesh_bytes(cells, nodes_per_cell),
                 f"{what} of {int(cells):,} cells", field=field)
