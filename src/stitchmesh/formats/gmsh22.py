"""Gmsh MSH 2.2 (``.msh`` with ``file_format="gmsh22"``), written through meshio.

MSH 2 has one physical tag per element: each cell is written once, with its
first cell set (or the reserved domain group), the facet sets and node sets as
elements of their own (:func:`stitchmesh.formats.gmsh.model`). Reading is
:func:`stitchmesh.formats.gmsh41.read`, which detects the version.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import atomic_output
from ..mesh import Mesh
from .common import check_set_names, quiet_meshio, refuse_options
from .gmsh import model


def _per_cell(value, count: int) -> np.ndarray:
    if np.ndim(value):
        return np.asarray(value, dtype=np.int32)
    return np.full(count, value, dtype=np.int32)


def write(mesh: Mesh, path: Path, binary: bool = True, float_fmt: str = ".16e",
          **options) -> None:
    """Write `mesh` as Gmsh 2.2, atomically."""
    import meshio

    refuse_options(options, "Gmsh files (they take binary and float_fmt)")
    check_set_names(mesh)
    out = model(mesh, path, "gmsh22")
    data = meshio.Mesh(
        out.points,
        [(block.cell_type, block.cells) for block in out.blocks],
        cell_data={
            "gmsh:physical": [_per_cell(b.physical, len(b.cells)) for b in out.blocks],
            "gmsh:geometrical": [_per_cell(b.entity, len(b.cells)) for b in out.blocks],
        },
        field_data={name: np.array([tag, dim]) for name, (tag, dim) in
                    out.physical_names.items()},
    )
    with atomic_output(path) as output:
        with quiet_meshio():
            meshio.write(output.temp, data, file_format="gmsh22", binary=bool(binary),
                         float_fmt=float_fmt)
