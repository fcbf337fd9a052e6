"""Writing a solution with its mesh as a VTK XML unstructured grid (``.vtu``) for ParaView.

Point data arrays: ``displacement`` (n, 3), ``stress`` (n, 6: ``xx, yy, zz,
xy, yz, xz``, which ParaView reads as a symmetric tensor), ``von_mises`` and
``reaction`` (n, 3) for elasticity; ``temperature``, ``heat_flux`` (n, 3) and
``reaction`` (the heat flow at prescribed nodes) for heat conduction. 2D
vectors get a zero z component. The mesh's node and cell sets are written as
0/1 arrays ``set:NAME`` as :func:`stitchmesh.io.write` does, so
:func:`stitchmesh.io.read` reads the file back as the same mesh.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import OutputPathError
from .analysis import Solution

__all__ = ["cell_data", "point_data", "write_solution"]


def _padded(values: np.ndarray, width: int = 3) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim == 1 or values.shape[1] >= width:
        return values
    return np.hstack([values, np.zeros((len(values), width - values.shape[1]))])


def point_data(solution: Solution) -> dict[str, np.ndarray]:
    """The result arrays written by :func:`write_solution`, by name."""
    if solution.kind == "elasticity":
        return {
            "displacement": _padded(solution.displacement),
            "stress": np.asarray(solution.stress, dtype=float),
            "von_mises": np.asarray(solution.von_mises, dtype=float),
            "reaction": _padded(solution.reactions),
        }
    return {
        "temperature": np.asarray(solution.temperature, dtype=float),
        "heat_flux": _padded(solution.flux),
        "reaction": np.asarray(solution.reactions, dtype=float),
    }


def cell_data(solution: Solution) -> dict[str, np.ndarray]:
    """The per-cell result arrays written by :func:`write_solution`, by name: (m,) each."""
    if solution.estimate is None:
        return {}
    return {"error_estimate": np.asarray(solution.estimate.cell_errors, dtype=float)}


def write_solution(solution: Solution, path, data_format: str | None = None) -> None:
    """Write `solution` and its mesh to `path`, a ``.vtu`` or ``.xdmf`` file, atomically
    (an ``.xdmf`` file's heavy data in a ``.h5`` file beside it with
    ``data_format="HDF"``).

    Through :func:`stitchmesh.io.write_results`: the mesh's sets as
    :func:`stitchmesh.io.write` writes them, the result arrays, and the names
    of the stress components (:data:`~stitchmesh.fem.VOIGT`). The data goes
    to a temporary file in the same directory, which then replaces `path`; on
    any failure `path` is left as it was.

    Raises
    ------
    OutputPathError
        If `path` does not end in ``.vtu`` or ``.xdmf`` or its directory does
        not exist.
    """
    from ..formats import write_results
    from .recovery import VOIGT

    path = Path(os.fspath(path))
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise OutputPathError(f"{str(path)!r}: the directory {str(directory)!r} does not exist")
    names = {"stress": list(VOIGT)} if solution.kind == "elasticity" else {}
    write_results(solution.mesh, path, point_data(solution), cell_data(solution), names,
                  data_format=data_format)
