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
from ..files import atomic_output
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


def _masks(sets, size: int) -> dict[str, np.ndarray]:
    out = {}
    for name, members in sets.items():
        mask = np.zeros(size, dtype=np.uint8)
        mask[members] = 1
        out[f"set:{name}"] = mask
    return out


def write_solution(solution: Solution, path) -> None:
    """Write `solution` and its mesh to the ``.vtu`` file `path`, atomically.

    The data goes to a temporary file in the same directory, which then
    replaces `path`; on any failure `path` is left as it was. A replaced file
    keeps its permission bits.

    Raises
    ------
    ValueError
        If `path` does not end in ``.vtu`` or its directory does not exist.
    """
    import meshio

    path = Path(os.fspath(path))
    if path.suffix.lower() != ".vtu":
        raise OutputPathError(f"{str(path)!r}: results are written as .vtu, got the extension "
                              f"{path.suffix or '(none)'!r}")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise OutputPathError(f"{str(path)!r}: the directory {str(directory)!r} does not exist")
    mesh = solution.mesh
    data = {**_masks(mesh.node_sets, mesh.n), **point_data(solution)}
    cells = {**_masks(mesh.cell_sets, mesh.m), **cell_data(solution)}
    out = meshio.Mesh(_padded(mesh.points), [(mesh.cell_type, np.asarray(mesh.cells))],
                      point_data=data, cell_data={key: [value] for key, value in cells.items()})
    with atomic_output(path) as output:
        meshio.write(output.temp, out, file_format="vtu")
