"""XDMF 3 (``.xdmf``, ``.xmf``) through meshio: data inline in the XML or in an HDF5 file.

Sets as in VTU files (0/1 ``set:NAME`` arrays, ``facets:NAME`` bit masks,
``subarea``). With ``data_format="HDF"`` the heavy data goes to a ``.h5`` file
beside the ``.xdmf``; both are written atomically. meshio's XDMF module needs
h5py even for the XML variant (``pip install 'stitchmesh[xdmf]'``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..files import atomic_output
from ..mesh import Mesh
from .common import check_set_names, quiet_meshio, read_with_meshio, require_h5py
from .meshio_mesh import read_vtk_like, to_vtk_like

DATA_FORMATS = ("XML", "HDF")


def _check_data_format(options: dict) -> str:
    data_format = options.setdefault("data_format", "XML")
    if data_format not in DATA_FORMATS:
        raise ParameterError(field="data_format", value=data_format,
                             expected="'XML' (data inline) or 'HDF' (heavy data in a .h5 "
                                      "file beside the .xdmf)")
    return data_format


def _meshio_mesh(mesh: Mesh):
    return to_vtk_like(mesh, width=max(mesh.dim, 2), dtype=np.int32, native=True)


def write(mesh: Mesh, path: Path, **options) -> None:
    """Write `mesh` as XDMF, atomically (``data_format`` ``"XML"`` or ``"HDF"``)."""
    options = dict(options)
    check_set_names(mesh)
    _check_data_format(options)
    require_h5py("writing .xdmf")
    write_meshio(_meshio_mesh(mesh), path, **options)


def write_meshio(out, path: Path, **options) -> None:
    """Write the meshio mesh `out` as XDMF, atomically (``data_format`` ``"XML"``, the
    default, or ``"HDF"``)."""
    import meshio

    options.setdefault("data_format", "XML")
    if options["data_format"] == "HDF":
        _write_hdf(out, path, options)
        return
    with atomic_output(path) as output:
        with quiet_meshio():
            meshio.write(output.temp, out, file_format="xdmf", **options)


def write_results(mesh: Mesh, path: Path, point_data=None, cell_data=None,
                  component_names=None, data_format: str = "XML") -> None:
    """`mesh` with result arrays as XDMF (`data_format` ``"XML"``: inline, ``"HDF"``: in
    a ``.h5`` file beside it); each named component of a point array also as its own
    scalar array ``NAME_COMPONENT``."""
    import meshio

    check_set_names(mesh)
    _check_data_format({"data_format": data_format})
    require_h5py("writing .xdmf")
    base = _meshio_mesh(mesh)
    extra = dict(point_data or {})
    for key, labels in dict(component_names or {}).items():
        values = np.asarray(extra[key])
        extra.update({f"{key}_{label}": values[:, k] for k, label in enumerate(labels)})
    out = meshio.Mesh(base.points, base.cells, point_data={**base.point_data, **extra},
                      cell_data={**base.cell_data, **{k: [np.asarray(v)] for k, v in
                                                      (cell_data or {}).items()}})
    write_meshio(out, path, data_format=data_format)


def _write_hdf(out, path: Path, options: dict) -> None:
    """XDMF with its heavy data in ``path.with_suffix(".h5")``: both written atomically.

    meshio names the HDF5 file after the (temporary) XDMF file; it is moved to
    its own temporary name and the XML's references are rewritten to the final
    name before both replace their targets.
    """
    import meshio

    h5_path = path.with_suffix(".h5")
    with atomic_output(path) as output, atomic_output(h5_path) as h5_output:
        written = output.temp.with_suffix(".h5")
        try:
            with quiet_meshio():
                meshio.write(output.temp, out, file_format="xdmf", **options)
            os.replace(written, h5_output.temp)
        finally:
            written.unlink(missing_ok=True)
        text = output.temp.read_text(encoding="utf-8")
        output.temp.write_text(text.replace(f">{written.name}:", f">{h5_path.name}:"),
                               encoding="utf-8")


def read(path: Path) -> Mesh:
    """Read an XDMF file through meshio (the space dimension is the file's)."""
    import meshio

    require_h5py("reading .xdmf")
    data = read_with_meshio(meshio.xdmf.read, path, "XDMF 3 with inline XML data")
    return read_vtk_like(data, path, path.stem, native_dim=True)
