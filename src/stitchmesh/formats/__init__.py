"""Every mesh file in and out: one module per format behind a small registry.

=========  =====================  ===========================================
format     module                 extensions
=========  =====================  ===========================================
``vtu``    :mod:`.vtu`            ``.vtu`` (written and read here; others' via meshio)
``gmsh``   :mod:`.gmsh41`         ``.msh``: Gmsh 4.1, partitions included
``gmsh22`` :mod:`.gmsh22`         (``.msh``) Gmsh 2.2 (through meshio)
``abaqus`` :mod:`.abaqus`         ``.inp`` (written and read here)
``xdmf``   :mod:`.xdmf`           ``.xdmf``, ``.xmf`` (written and read here; HDF5 by h5py)
=========  =====================  ===========================================

:mod:`.gmsh` holds what both Gmsh versions share, :mod:`.common` and
:mod:`.meshio_mesh` what every format shares. :func:`read` also reads any other
format meshio reads. A format's module is imported when a file of it is read or
written (a build writing ``.vtu`` imports no other format). What each format keeps
is documented in :mod:`stitchmesh.io` and docs/io.md.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import MeshFileError, OutputPathError, ParameterError, ParameterTypeError
from ..mesh import Mesh
from .common import not_a_file, read_with_meshio


@dataclass(frozen=True)
class FileFormat:
    """One format: its description, extensions, and the modules of this package that
    read and write it (imported on first use)."""

    description: str
    extensions: tuple[str, ...]
    reader: str
    writer: str

    @property
    def read(self) -> Callable[[Path], Mesh]:
        return importlib.import_module(f"{__name__}.{self.reader}").read

    @property
    def write(self) -> Callable[..., None]:
        return importlib.import_module(f"{__name__}.{self.writer}").write


REGISTRY: dict[str, FileFormat] = {
    "vtu": FileFormat("VTK XML unstructured grid", (".vtu",), "vtu", "vtu"),
    "gmsh": FileFormat("Gmsh MSH 4.1", (".msh",), "gmsh41", "gmsh41"),
    "gmsh22": FileFormat("Gmsh MSH 2.2 (legacy)", (), "gmsh41", "gmsh22"),
    "abaqus": FileFormat("Abaqus input file", (".inp",), "abaqus", "abaqus"),
    "xdmf": FileFormat("XDMF 3 with inline XML data", (".xdmf", ".xmf"), "xdmf", "xdmf"),
}
"""The formats by name (the ``file_format`` argument)."""

FORMATS: dict[str, str] = {name: f.description for name, f in REGISTRY.items()}
"""The supported formats by name, with their descriptions."""

EXTENSIONS: dict[str, str] = {ext: name for name, f in REGISTRY.items() for ext in f.extensions}
"""The format chosen for each file extension when ``file_format`` is not given."""

ALIASES = {"gmsh41": "gmsh"}
"""Other names of formats."""

RESULT_FORMATS = {".vtu": "vtu", ".xdmf": "xdmf", ".xmf": "xdmf"}
"""The formats of result files (:func:`write_results`) by extension."""


def _supported() -> str:
    extensions = ", ".join(sorted(EXTENSIONS))
    names = ", ".join(repr(name) for name in sorted([*FORMATS, *ALIASES]))
    return f"supported extensions: {extensions}; file_format: {names}"


def resolve_format(path: Path, file_format: str | None, reading: bool = False) -> str:
    """The format name for `path`: `file_format` or the extension's (``"meshio"``: any
    other format meshio reads, when `reading`)."""
    if file_format is not None:
        name = ALIASES.get(str(file_format).lower(), str(file_format).lower())
        if name not in FORMATS:
            raise ParameterError(f"file_format: unknown format {file_format!r} for {str(path)!r} "
                                 f"({_supported()})")
        return name
    suffix = path.suffix.lower()
    if suffix not in EXTENSIONS and reading:
        import meshio

        if suffix in meshio.extension_to_filetypes:
            return "meshio"
    if suffix not in EXTENSIONS:
        raise ParameterError(f"{str(path)!r}: cannot tell the format from the extension "
                             f"{suffix or '(none)'!r} ({_supported()})")
    return EXTENSIONS[suffix]


def write(mesh: Mesh, path, file_format: str | None = None, **options) -> None:
    """Write `mesh` to `path` atomically.

    Parameters
    ----------
    mesh : Mesh
        The mesh; it is not modified.
    path : str or os.PathLike
        The file to write. Its directory must exist.
    file_format : str, optional
        One of :data:`FORMATS` (``"vtu"``, ``"gmsh"`` for Gmsh 4.1, ``"gmsh22"``
        for Gmsh 2.2, ``"abaqus"``, ``"xdmf"``; ``"gmsh41"`` is an alias of
        ``"gmsh"``). By default the format follows the extension, see
        :data:`EXTENSIONS` (``.msh`` means Gmsh 4.1).
    **options
        Passed to meshio's writer: ``binary`` (vtu, gmsh; default ``True``),
        ``compression`` (vtu), ``float_fmt`` (gmsh). For Abaqus,
        ``element_type`` names the element and ``plane`` (``"stress"`` or
        ``"strain"``) picks the default 2D plane element (see
        :mod:`stitchmesh.abaqus` for the table: ``CPS4``/``CPE4``,
        ``CPS8``/``CPE8``, ``C3D8``, ``C3D20``, ...). For XDMF
        only ``data_format="XML"`` is accepted.

    Raises
    ------
    ValueError
        If the format is unknown (the message lists the supported ones), or the
        mesh has something the format cannot hold and that would otherwise be
        lost or wrong: set names the format cannot spell, a node set and a cell
        set of the same name (Gmsh), identical cells (Gmsh 2.2), a cell type
        meshio cannot read back from the format (``hexahedron27`` in Abaqus).

    Warns
    -----
    FormatWarning
        When empty sets are left out of an Abaqus file.

    Notes
    -----
    The data goes to a temporary file in the same directory, which then
    replaces `path` with :func:`os.replace`. If anything fails, the temporary
    file is removed and an existing `path` is untouched. A replaced file keeps
    its permission bits. See the module docstring for what each format keeps.
    """
    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(f"mesh: expected a stitchmesh.Mesh, got {type(mesh).__name__}")
    path = Path(os.fspath(path))
    REGISTRY[resolve_format(path, file_format)].write(mesh, path, **options)


def _read_other(path: Path) -> Mesh:
    import meshio

    from .meshio_mesh import read_vtk_like

    data = read_with_meshio(meshio.read, path, f"a {path.suffix} file (through meshio)")
    return read_vtk_like(data, path, path.stem)


def read(path, file_format: str | None = None) -> Mesh:
    """Read a mesh written by :func:`write` or by another tool.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    file_format : str, optional
        One of :data:`FORMATS`; by default it follows the extension. For Gmsh
        the version (2.2 or 4.1) is read from the file, so ``"gmsh"``,
        ``"gmsh41"`` and ``"gmsh22"`` all mean "a Gmsh file".

    Returns
    -------
    Mesh
        ``points`` (n, dim) float64 and ``cells`` (m, nu) intp in the file's
        node and element order, the node sets and cell sets the file holds
        (see the module docstring), named after the file's stem unless the file
        stores a name.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ValueError
        If the format is unknown, the file cannot be parsed, its main cells are
        of several types or of an unsupported type (the message names the types
        found), or the mesh is not valid (see :class:`~stitchmesh.Mesh`).
    """
    path = Path(os.fspath(path))
    kind = not_a_file(path)
    if kind is not None:
        raise MeshFileError(f"it is {kind}, not a mesh file", file=str(path))
    name = resolve_format(path, file_format, reading=True)
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no such file")
    return _read_other(path) if name == "meshio" else REGISTRY[name].read(path)


def write_results(mesh: Mesh, path, point_data=None, cell_data=None,
                  component_names=None, data_format: str | None = None) -> None:
    """Write `mesh` with result arrays as VTU or XDMF (by the extension), atomically.

    Parameters
    ----------
    mesh : Mesh
    path : str or os.PathLike
        ``.vtu`` (ParaView, VTK) or ``.xdmf``/``.xmf`` (inline XML data).
    point_data : dict of str to (n,) or (n, k) array, optional
    cell_data : dict of str to (m,) or (m, k) array, optional
    component_names : dict of str to sequence of str, optional
        Names of the components of a point data array (e.g. ``"stress"``:
        ``["xx", "yy", ...]``), written as VTK's ``ComponentName`` attributes in
        VTU files (ParaView shows them); XDMF has no such field and also gets
        one scalar array per component, ``stress_xx`` etc.

    The mesh's node, cell and facet sets and the ``subarea`` array are written
    as :func:`write` writes them, so :func:`read` reads the file as the mesh.
    """
    path = Path(os.fspath(path))
    name = RESULT_FORMATS.get(path.suffix.lower())
    if name is None:
        raise OutputPathError(f"results are written as {', '.join(RESULT_FORMATS)}, got the "
                              f"extension {path.suffix or '(none)'!r}", file=str(path),
                              value=str(path))
    from . import vtu, xdmf

    if name == "vtu":
        if data_format is not None:
            raise ParameterError(field="data_format", value=data_format,
                                 expected="None: it applies to .xdmf results only")
        vtu.write_results(mesh, path, point_data, cell_data, component_names)
    else:
        xdmf.write_results(mesh, path, point_data, cell_data, component_names,
                           data_format or "XML")
