"""Reading and writing meshes through meshio: VTU, Gmsh 4.1 and 2.2, Abaqus and XDMF.

:func:`write` and :func:`read` are inverses: a mesh written and read back has
array-equal ``points`` (same shape, so the space dimension is kept), array-equal
``cells`` (node and element numbering unchanged) and the same ``cell_type``, in
every format. Named node sets and cell sets are kept as far as each format can
hold them; where it cannot, the behaviour is stated below and is explicit (an
error or a :class:`FormatWarning`), never a silently wrong set.

Formats
-------
===========  =================  =========================================================
format       extensions         what it keeps besides points and cells
===========  =================  =========================================================
``vtu``      ``.vtu``           node sets and cell sets as 0/1 ``point_data`` and
                                ``cell_data`` arrays named ``"set:NAME"`` (any names,
                                overlapping and empty sets)
``gmsh``     ``.msh``           Gmsh 4.1 (the default for ``.msh``). Named physical
                                groups: each cell set is a group of the main cells,
                                each node set a group of ``vertex`` elements; the
                                mesh name. Overlapping and empty sets are kept.
``gmsh22``   (``.msh``)         Gmsh 2.2, chosen with ``file_format="gmsh22"``. The
                                same groups as 4.1, each element once, with its
                                first cell set (overlaps: a FormatWarning).
``abaqus``   ``.inp``           ``*NSET``, ``*ELSET`` and ``*SURFACE`` (facet sets as
                                element faces), plus ``NALL`` and ``EALL``; empty
                                sets are not written (with a warning). Written and
                                read by :mod:`stitchmesh.abaqus` so that CalculiX
                                runs the file unchanged. The dimension is native.
``xdmf``     ``.xdmf``,         XDMF 3 with the data inline in the XML file, or with
             ``.xmf``           ``data_format="HDF"`` in a ``.h5`` file beside it
                                (both atomic). Sets as for ``vtu``. meshio needs
                                ``h5py`` even for the XML variant.
===========  =================  =========================================================

Gmsh 4.1 or 2.2
---------------
``.msh`` files are written in Gmsh 4.1 unless ``file_format="gmsh22"`` is given
(``"gmsh41"`` is an alias of ``"gmsh"``). Reading detects the version from the
file. Choose 2.2 only for solvers and converters that read nothing newer than
MSH 2 (legacy converters such as ``dolfin-convert``); choose 4.1 otherwise.
Both keep exactly the same information.

Details of the Gmsh files
-------------------------
* All main cells carry a reserved physical group ``stitchmesh:dim=D[:name=NAME]``
  (Gmsh stores 3 coordinates per node, so this records the space dimension ``D``
  and the mesh name). Set names starting with ``stitchmesh:`` are reserved.
* A node set and a cell set may not share a name (Gmsh physical names are unique
  in meshio); names may not contain ``"``, ``\\`` or line breaks. Both raise
  ``ValueError`` on writing.
* Gmsh 4.1 attaches groups to entities, not elements: the main cells are split
  into consecutive runs with the same set membership, one entity per run, so the
  element order is unchanged. Every node lies on the first entity. Sets that are
  ranges of cells (as parts stitched one after another give) make few entities;
  a set of every other cell makes one entity per cell, which meshio writes and
  reads much more slowly.
* meshio cannot read MSH 4.1 files in which only some entities belong to
  physical groups (Gmsh's ``Mesh.SaveAll=1``); the error says so.
* Gmsh 2.2 has one physical tag per element: each cell is written once, with
  its first cell set (or the domain group). A mesh with two identical cells
  cannot be written in 2.2 (``ValueError``).
* Facet sets are physical groups of boundary elements of dimension d - 1; the
  groups come in the order cell sets, facet sets, node sets, domain group.

Facet sets in VTU and XDMF are cell arrays ``facets:NAME`` (bit k set when
local facet k of the cell is in the set); an integer cell array ``subarea``
numbers each cell's first cell set from 1. docs/io.md has the details and the
table of the clients tested on these files.

Cells with mid nodes
--------------------
``line3``, ``quad8``, ``quad9``, ``hexahedron20`` and ``hexahedron27`` keep every
node where it was in every format, with these orders in the files:

* VTU and XDMF store VTK's order, which is stitchmesh's.
* Gmsh's order is VTK's for ``line3``, ``quad8`` and ``quad9``; for
  ``hexahedron20`` and ``hexahedron27`` meshio 5.3.5 permutes the nodes to and
  from Gmsh's order (its mid-edge nodes follow another edge order, and its face
  centres another face order). The tests read the files back with the ``gmsh``
  package itself and compare each element's nodes, in Gmsh's own order, with
  Gmsh's reference element.
* Abaqus: the element names and node orders of :mod:`stitchmesh.abaqus`
  (plane, shell and solid elements share VTK's order; 3-node lines list the
  mid node second). ``hexahedron27`` has no Abaqus element and is refused.

Reading other tools' files
--------------------------
The main cells are the cells of the highest topological dimension in the file;
they must all be of one supported type (``line``, ``quad``, ``hexahedron``, or
one of the types with mid nodes above),
otherwise ``ValueError`` names the types found. Lower-dimensional cells are
helpers: in a Gmsh file, a named physical group of them becomes the node set of
their nodes (e.g. a physical surface ``"bottom"`` of a hexahedral mesh); in an
Abaqus file an ``*ELSET`` of helper elements does the same; otherwise they are
dropped. Unnamed physical groups are ignored with a warning. Where the file does
not record the space dimension (VTU, Gmsh not written by stitchmesh), it is the
number of coordinates up to the last one that is not zero everywhere, but at
least the dimension of the cells: a 2D quad mesh exported with ``z = 0`` reads
back as 2D. The mesh name is the file's stem unless the file stores one (Gmsh).
Partitioned Gmsh 4.1 files (Gmsh's and :func:`stitchmesh.partition.write_partitioned`'s)
are read as one mesh; :func:`stitchmesh.partition.read_partitioned` also gives each
cell's partition.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import warnings
from pathlib import Path

import numpy as np

from .cells import CELL_TYPES
from .errors import (
    InputError,
    MeshFileError,
    OutputPathError,
    ParameterError,
    ParameterTypeError,
)
from .files import atomic_output
from .mesh import Mesh

__all__ = ["EXTENSIONS", "FORMATS", "SIZE_T", "FormatWarning", "from_meshio",
           "gmsh_entities_section", "gmsh_entity_tail",
           "gmsh_model", "read", "to_meshio", "write", "write_gmsh_model"]


class FormatWarning(UserWarning):
    """Something of the mesh or file cannot be represented and was left out."""


FORMATS: dict[str, str] = {
    "vtu": "VTK XML unstructured grid",
    "gmsh": "Gmsh MSH 4.1",
    "gmsh22": "Gmsh MSH 2.2 (legacy)",
    "abaqus": "Abaqus input file",
    "xdmf": "XDMF 3 with inline XML data",
}
"""The supported formats by name (the ``file_format`` argument)."""

EXTENSIONS: dict[str, str] = {
    ".vtu": "vtu",
    ".msh": "gmsh",
    ".inp": "abaqus",
    ".xdmf": "xdmf",
    ".xmf": "xdmf",
}
"""The format chosen for each file extension when ``file_format`` is not given."""

_ALIASES = {"gmsh41": "gmsh"}
_MESHIO_NAME = {"vtu": "vtu", "gmsh": "gmsh", "gmsh22": "gmsh22", "abaqus": "abaqus",
                "xdmf": "xdmf"}
_SET_PREFIX = "set:"
_FACET_PREFIX = "facets:"
SUBAREA_ARRAY = "subarea"
_DIM_ARRAY = "stitchmesh:dim"
_RESERVED = "stitchmesh:"
_DOMAIN_RE = re.compile(r"stitchmesh:dim=([123])(?::name=(.*))?", re.DOTALL)
_GMSH_BAD_NAME = re.compile(r'["\\\r\n]')
SIZE_T = np.dtype("P")
"""The integer type of the sizes in binary Gmsh 4.1 files (meshio writes the native
``size_t``)."""
_MAX_LISTED = 10


@contextlib.contextmanager
def quiet_meshio():
    """Silence meshio's messages (it prints them to stderr) and numpy's warnings.

    What matters is turned into errors or :class:`FormatWarning` by this module.
    """
    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            yield


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def check_set_names(mesh: Mesh) -> None:
    """Refuse set names with control characters (tab, line breaks, ...) in every format.

    XML formats would change them (attribute values are normalized), the
    others cannot hold them; every other character is kept where the format
    can spell it (XML formats escape ``&``, ``<``, ``>`` and ``"``) or refused
    by the format's own check (Gmsh, Abaqus).
    """
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets),
                       ("facet_sets", mesh.facet_sets)):
        for set_name in sets:
            if _CONTROL.search(set_name):
                raise InputError("set names may not contain control characters (tabs, line "
                                 "breaks); rename it with Mesh.with_sets",
                                 field=f"{what}[{set_name!r}]", value=set_name)


def _xml_name(key: str) -> str:
    """`key` escaped for an XML attribute written verbatim (meshio's VTU writer)."""
    return (key.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


# -- format selection ---------------------------------------------------------------
def _supported() -> str:
    extensions = ", ".join(sorted(EXTENSIONS))
    names = ", ".join(repr(name) for name in sorted([*FORMATS, *_ALIASES]))
    return f"supported extensions: {extensions}; file_format: {names}"


def _meshio_reads(suffix: str) -> bool:
    from meshio._helpers import extension_to_filetypes

    return suffix in extension_to_filetypes


def _resolve_format(path: Path, file_format: str | None, reading: bool = False) -> str:
    if file_format is not None:
        name = _ALIASES.get(str(file_format).lower(), str(file_format).lower())
        if name not in FORMATS:
            raise ParameterError(f"file_format: unknown format {file_format!r} for {str(path)!r} "
                                 f"({_supported()})")
        return name
    suffix = path.suffix.lower()
    if suffix not in EXTENSIONS and reading and _meshio_reads(suffix):
        return "meshio"
    if suffix not in EXTENSIONS:
        raise ParameterError(f"{str(path)!r}: cannot tell the format from the extension "
                             f"{suffix or '(none)'!r} ({_supported()})")
    return EXTENSIONS[suffix]


# -- writing ------------------------------------------------------------------------
def write(mesh: Mesh, path, file_format: str | None = None, **options) -> None:
    """Write `mesh` to `path` through meshio, atomically.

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
    name = _resolve_format(path, file_format)
    import meshio

    check_set_names(mesh)
    options = dict(options)
    if name in ("gmsh", "gmsh22"):
        out, entities = _to_gmsh(mesh, path, version=name)
        binary = bool(options.get("binary", True))
    elif name == "abaqus":
        _write_abaqus(mesh, path, options)
        return
    elif name == "vtu":
        out = _to_vtk_like(mesh, width=3, dtype=np.uint8, native=False)
    else:
        data_format = options.setdefault("data_format", "XML")
        if data_format not in ("XML", "HDF"):
            raise ParameterError(field="data_format", value=data_format,
                                 expected="'XML' (data inline) or 'HDF' (heavy data in a .h5 "
                                          "file beside the .xdmf)")
        _require_h5py("writing XDMF")
        out = _to_vtk_like(mesh, width=max(mesh.dim, 2), dtype=np.int32, native=True)
        if data_format == "HDF":
            _write_xdmf_hdf(out, path, options)
            return

    with atomic_output(path) as output:
        with quiet_meshio():
            meshio.write(output.temp, out, file_format=_MESHIO_NAME[name], **options)
        if name == "gmsh":
            output.final = output.new_temp()
            _replace_entities(output.temp, output.final, _entities_section(entities, binary))


def gmsh_model(mesh: Mesh, path) -> tuple:
    """What :func:`write` writes to a Gmsh 4.1 file, before it is written.

    Returns
    -------
    out : meshio.Mesh
        Points (n, 3); one cell block per entity (the main cells first, in the
        mesh's order, then facet-set and node-set elements), with per-block
        ``cell_data`` ``gmsh:physical`` and ``gmsh:geometrical`` (the entity
        tag), ``point_data["gmsh:dim_tags"]`` (n, 2) the entity of each node,
        and ``field_data`` the physical names.
    entities : list of (dim, tag, low, high, physicals)
        Every entity with its bounding box corners (3,) float and its physical
        tags, for :func:`gmsh_entities_section`.
    """
    check_set_names(mesh)
    return _to_gmsh(mesh, Path(os.fspath(path)), version="gmsh")


def gmsh_entities_section(entities, binary: bool = True) -> bytes:
    """The ``$Entities`` section of `entities` (as :func:`gmsh_model` returns them)."""
    return _entities_section(entities, binary)


def write_gmsh_model(out, path, sections: bytes, binary: bool = True, tail: bytes = b"") -> None:
    """Write the meshio mesh `out` as Gmsh 4.1 with `sections` in place of meshio's
    ``$Entities`` section (e.g. ``$Entities`` and ``$PartitionedEntities``) and `tail`
    (e.g. ``$GhostElements``) at the end, atomically."""
    import meshio

    with atomic_output(Path(os.fspath(path))) as output:
        with quiet_meshio():
            meshio.write(output.temp, out, file_format="gmsh", binary=binary)
        output.final = output.new_temp()
        _replace_entities(output.temp, output.final, sections)
        if tail:
            with open(output.final, "ab") as stream:
                stream.write(tail)


def facet_bitmasks(mesh: Mesh) -> dict[str, np.ndarray]:
    """``{"facets:NAME": (m,) uint8}``: bit ``k`` of a cell's value is set when its local
    facet ``k`` is in the facet set NAME (the VTU/XDMF form of facet sets)."""
    out = {}
    for set_name, rows in mesh.facet_sets.items():
        bits = np.zeros(mesh.m, dtype=np.uint8)
        np.bitwise_or.at(bits, rows[:, 0], (1 << rows[:, 1]).astype(np.uint8))
        out[_FACET_PREFIX + set_name] = bits
    return out


def subarea_ids(mesh: Mesh) -> np.ndarray:
    """(m,) int32: 1 + the index of the first cell set holding each cell (0: none).

    The cells of a composed mesh are in one cell set per subarea, in the order
    of composition, so this numbers the subareas 1, 2, ... for colouring.
    """
    ids = np.zeros(mesh.m, dtype=np.int32)
    for number, members in reversed(list(enumerate(mesh.cell_sets.values(), start=1))):
        ids[members] = number
    return ids


def _facet_rows(bits: np.ndarray, cell_type: str, path: Path) -> np.ndarray:
    bits = np.asarray(bits).astype(np.int64)
    facets = len(CELL_TYPES[cell_type].facets)
    if (bits < 0).any() or (bits >> facets).any():
        raise MeshFileError(f"facet set bit masks must be in [0, {2 ** facets}) for "
                            f"{cell_type!r} cells", file=str(path))
    cell, local = np.nonzero((bits[:, None] >> np.arange(facets)) & 1)
    return np.column_stack([cell, local])


RESULT_FORMATS = {".vtu": "vtu", ".xdmf": "xdmf", ".xmf": "xdmf"}
"""The formats of result files (:func:`write_results`) by extension."""


def write_results(mesh: Mesh, path, point_data=None, cell_data=None,
                  component_names=None) -> None:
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
    import meshio

    path = Path(os.fspath(path))
    name = RESULT_FORMATS.get(path.suffix.lower())
    if name is None:
        raise OutputPathError(f"results are written as {', '.join(RESULT_FORMATS)}, got the "
                              f"extension {path.suffix or '(none)'!r}", file=str(path),
                              value=str(path))
    check_set_names(mesh)
    if name == "xdmf":
        _require_h5py("writing XDMF")
    base = _to_vtk_like(mesh, width=3 if name == "vtu" else max(mesh.dim, 2),
                        dtype=np.uint8 if name == "vtu" else np.int32, native=name == "xdmf")
    extra = dict(point_data or {})
    names = dict(component_names or {})
    if name == "xdmf":
        for key, labels in names.items():
            values = np.asarray(extra[key])
            extra.update({f"{key}_{label}": values[:, k] for k, label in enumerate(labels)})
    rename = _xml_name if name == "vtu" else (lambda k: k)
    out = meshio.Mesh(base.points, base.cells,
                      point_data={**base.point_data, **{rename(k): v for k, v in extra.items()}},
                      cell_data={**base.cell_data, **{rename(k): [np.asarray(v)] for k, v in
                                                      (cell_data or {}).items()}})
    with atomic_output(path) as output:
        with quiet_meshio():
            meshio.write(output.temp, out, file_format=name, **(
                {"data_format": "XML"} if name == "xdmf" else {}))
        if name == "vtu" and names:
            output.final = output.new_temp()
            _name_components(output.temp, output.final,
                             {rename(k): v for k, v in names.items()})


def _name_components(source: Path, target: Path, names: dict[str, list[str]]) -> None:
    """Copy a VTU file, adding ``ComponentName<k>`` attributes to the named arrays."""
    data = source.read_bytes()
    for key, labels in names.items():
        tag = f'Name="{key}"'.encode()
        start = data.find(tag)
        if start < 0:
            continue
        attributes = "".join(f' ComponentName{k}="{_xml_name(label)}"'
                             for k, label in enumerate(labels)).encode()
        data = data[:start + len(tag)] + attributes + data[start + len(tag):]
    target.write_bytes(data)


def _write_xdmf_hdf(out, path: Path, options: dict) -> None:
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


def _padded(points: np.ndarray, width: int) -> np.ndarray:
    if points.shape[1] >= width:
        return points
    return np.hstack([points, np.zeros((len(points), width - points.shape[1]))])


def _apparent_dim(points: np.ndarray, cell_type: str) -> int:
    """The space dimension of coordinates padded with zero columns."""
    used = np.flatnonzero((points != 0).any(axis=0))
    last = int(used[-1]) + 1 if used.size else 0
    return max(last, CELL_TYPES[cell_type].dim, 1)


def _masks(sets, size: int, dtype) -> dict[str, np.ndarray]:
    masks = {}
    for set_name, members in sets.items():
        mask = np.zeros(size, dtype=dtype)
        mask[members] = 1
        masks[_SET_PREFIX + set_name] = mask
    return masks


def _to_vtk_like(mesh: Mesh, width: int, dtype, native: bool):
    """VTU and XDMF: sets as 0/1 data arrays, the dimension only if padding hides it.

    With `native`, the reader takes the number of coordinates in the file as
    the dimension (XDMF), otherwise it guesses it from the zero columns (VTU).
    """
    import meshio

    points = _padded(mesh.points, width)
    cell_data = {key: [mask] for key, mask in _masks(mesh.cell_sets, mesh.m, dtype).items()}
    cell_data.update({key: [bits.astype(dtype)] for key, bits in facet_bitmasks(mesh).items()})
    cell_data[SUBAREA_ARRAY] = [subarea_ids(mesh)]
    shown = width if native else _apparent_dim(points, mesh.cell_type)
    if shown != mesh.dim:
        cell_data[_DIM_ARRAY] = [np.full(mesh.m, mesh.dim, dtype=np.int32)]
    point_data = _masks(mesh.node_sets, mesh.n, dtype)
    if not native:  # meshio writes VTU names into the XML verbatim
        point_data = {_xml_name(k): v for k, v in point_data.items()}
        cell_data = {_xml_name(k): v for k, v in cell_data.items()}
    return meshio.Mesh(points, [(mesh.cell_type, mesh.cells)], point_data=point_data,
                       cell_data=cell_data)


def _write_abaqus(mesh: Mesh, path: Path, options: dict) -> None:
    from .abaqus import write_inp

    unknown = sorted(set(options) - {"element_type", "plane"})
    if unknown:
        raise InputError("not an option of Abaqus files (they take element_type and plane; "
                         "coordinates are always written to fit 20 characters)",
                         field=unknown[0], value=options[unknown[0]])
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets),
                       ("facet_sets", mesh.facet_sets)):
        folded = [s.lower() for s in sets]
        clashes = sorted({s for s in sets if folded.count(s.lower()) > 1})
        if clashes:
            warnings.warn(f"{str(path)!r}: {what} {clashes} differ only in case; Abaqus "
                          "itself treats them as one set", FormatWarning, stacklevel=4)
    with atomic_output(path) as output:
        with open(output.temp, "w", encoding="ascii", newline="\n") as stream:
            skipped = write_inp(mesh, stream, options.get("element_type"),
                                options.get("plane"))
    if skipped:
        warnings.warn(f"{str(path)!r}: empty sets {skipped} are not written (Abaqus has no "
                      "empty sets)", FormatWarning, stacklevel=4)


def _check_gmsh_names(mesh: Mesh) -> None:
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets)):
        for set_name in sets:
            if set_name.startswith(_RESERVED) or _GMSH_BAD_NAME.search(set_name):
                raise ParameterError(
                    f"{what}[{set_name!r}]: Gmsh physical names may not start with "
                    f"{_RESERVED!r} or contain '\"', '\\\\' or line breaks; rename it with "
                    "Mesh.with_sets"
                )
    shared = sorted(set(mesh.node_sets) & set(mesh.cell_sets))
    if shared:
        raise ParameterError(
            f"node_sets and cell_sets: {shared} name both a node set and a cell set, but a "
            "Gmsh physical name can only be used once; rename one of them with Mesh.with_sets"
        )


def _domain_name(mesh: Mesh) -> str:
    name = f"{_RESERVED}dim={mesh.dim}"
    if mesh.name and not _GMSH_BAD_NAME.search(mesh.name):
        name += f":name={mesh.name}"
    return name


_FACET_TYPES = {"quad": "line", "quad8": "line3", "quad9": "line3", "hexahedron": "quad",
                "hexahedron20": "quad8", "hexahedron27": "quad9"}


def _to_gmsh(mesh: Mesh, path: Path, version: str):
    """The meshio mesh for Gmsh, and for 4.1 the entities ``(dim, tag, bbox, physicals)``.

    Physical groups in this order: the cell sets (dimension d), the facet sets
    (d - 1, with boundary elements), the node sets (0, with vertex elements),
    and last the reserved group that records the space dimension, so that
    readers that keep one group per element (meshio's ``gmsh:physical``,
    scikit-fem) see the model's own sets.
    """
    import meshio

    from .cells import facet_nodes

    _check_gmsh_names(mesh)
    dim = CELL_TYPES[mesh.cell_type].dim
    points = _padded(mesh.points, 3)
    field_data = {}

    def group(set_name, group_dim):
        field_data[set_name] = np.array([len(field_data) + 1, group_dim])
        return len(field_data)

    cell_tags = {set_name: group(set_name, dim) for set_name in mesh.cell_sets}
    facet_type = _FACET_TYPES.get(mesh.cell_type)
    facet_sets = {k: v for k, v in mesh.facet_sets.items() if facet_type is not None}
    facet_tags = {set_name: group(set_name, dim - 1) for set_name in facet_sets}
    # a node set named like a facet set is read back as the nodes of its facets
    node_sets = {k: v for k, v in mesh.node_sets.items() if k not in facet_sets}
    differ = [k for k in mesh.node_sets if k in facet_sets and not np.array_equal(
        mesh.node_sets[k], np.unique(facet_nodes(mesh.cells, mesh.cell_type, facet_sets[k])))]
    if differ:
        warnings.warn(f"{str(path)!r}: node sets {differ} are not the nodes of the facet sets of "
                      "the same names; a Gmsh physical name is used once, so they are written "
                      "as the facet sets (and read back as their nodes)", FormatWarning,
                      stacklevel=4)
    node_tags = {set_name: group(set_name, 0) for set_name in node_sets}
    domain = group(_domain_name(mesh), dim)

    blocks = []  # (cell type, cells, physical tag, entity tag), tags scalar or per cell
    entities = []  # (dim, entity tag, lower corner, upper corner, physical tags)
    runs = _runs(mesh, cell_tags)
    if version == "gmsh22":
        # one physical tag per element: each cell once, in its first cell set (or the
        # domain group); elements in the same sets share an elementary entity
        _check_unique_cells(mesh, path)
        sizes = [stop - start for start, stop, _ in runs]
        entity_of = np.repeat(np.arange(1, len(runs) + 1), sizes)
        physical = np.repeat([tags[0] if tags else domain for _, _, tags in runs], sizes)
        if any(len(tags) > 1 for _, _, tags in runs):
            several = sorted({s for _, _, tags in runs if len(tags) > 1 for s, t in
                              cell_tags.items() if t in tags[1:]})
            warnings.warn(f"{str(path)!r}: Gmsh 2.2 keeps one physical group per element; "
                          f"cells that are also in the cell sets {several} keep only their "
                          "first set (use Gmsh 4.1, VTU or XDMF to keep overlapping sets)",
                          FormatWarning, stacklevel=4)
        blocks.append((mesh.cell_type, mesh.cells, physical, entity_of))
    else:
        corners = points[mesh.cells]  # (m, nu, 3)
        starts = [start for start, _, _ in runs]
        lows = np.minimum.reduceat(corners.min(axis=1), starts)
        highs = np.maximum.reduceat(corners.max(axis=1), starts)
        for entity, (start, stop, physicals) in enumerate(runs, start=1):
            blocks.append((mesh.cell_type, mesh.cells[start:stop],
                           physicals[0] if physicals else domain, entity))
            entities.append((dim, entity, lows[entity - 1], highs[entity - 1],
                             [*physicals, domain]))
    entity = len(runs) if version == "gmsh22" else 0
    for set_name, rows in facet_sets.items():
        if not len(rows):
            continue
        entity += 1
        nodes = facet_nodes(mesh.cells, mesh.cell_type, rows)
        blocks.append((facet_type, nodes, facet_tags[set_name], entity))
        where = points[nodes.ravel()]
        entities.append((dim - 1, entity, where.min(axis=0), where.max(axis=0),
                         [facet_tags[set_name]]))
    entity = entity if version == "gmsh22" else 0
    for set_name, members in node_sets.items():
        if not members.size:
            continue
        entity += 1
        blocks.append(("vertex", members[:, None], node_tags[set_name], entity))
        entities.append((0, entity, points[members[0]], points[members[0]],
                         [node_tags[set_name]]))

    def per_cell(value, cells):
        if np.ndim(value):
            return np.asarray(value, dtype=np.int32)
        return np.full(len(cells), value, dtype=np.int32)

    out = meshio.Mesh(
        points,
        [(cell_type, cells) for cell_type, cells, _, _ in blocks],
        cell_data={
            "gmsh:physical": [per_cell(p, c) for _, c, p, _ in blocks],
            "gmsh:geometrical": [per_cell(e, c) for _, c, _, e in blocks],
        },
        field_data=field_data,
    )
    if version == "gmsh":
        out.point_data["gmsh:dim_tags"] = _node_entities(mesh.n, entities)
    return out, entities


def _node_entities(n: int, entities) -> np.ndarray:
    """(n, 2) int: the (dim, tag) of the entity each node is listed on in ``$Nodes``.

    meshio writes one node block per entity in (dim, tag) order and reads the
    nodes back in block order; and it writes (when a file it read is written
    again) only the entities that hold nodes. So every entity gets nodes, as
    consecutive runs of node numbers in (dim, tag) order: one node on each
    entity but the last (a block of main cells), which takes the rest. The
    numbering survives, and so does a meshio read/write round trip.
    """
    order = sorted((e[0], e[1]) for e in entities)
    if len(order) > n:  # more entities than nodes: all nodes on the first block
        order = [min((e[0], e[1]) for e in entities if e[0] == max(o[0] for o in order))]
    counts = np.ones(len(order), dtype=np.intp)
    counts[-1] = n - (len(order) - 1)
    return np.repeat(np.array(order, dtype=np.int64), counts, axis=0)


def _runs(mesh: Mesh, cell_tags: dict[str, int]):
    """Maximal runs of consecutive cells in the same cell sets: (start, stop, tags)."""
    if not mesh.cell_sets:
        return [(0, mesh.m, [])]
    member = np.zeros((mesh.m, len(mesh.cell_sets)), dtype=bool)
    for column, members in enumerate(mesh.cell_sets.values()):
        member[members, column] = True
    starts = np.concatenate([[0], np.flatnonzero((member[1:] != member[:-1]).any(axis=1)) + 1])
    stops = np.append(starts[1:], mesh.m)
    tags = np.array([cell_tags[s] for s in mesh.cell_sets])
    return [(int(a), int(b), tags[member[a]].tolist()) for a, b in zip(starts, stops, strict=True)]


def _check_unique_cells(mesh: Mesh, path: Path) -> None:
    _, first, inverse = np.unique(mesh.cells, axis=0, return_index=True, return_inverse=True)
    repeated = np.flatnonzero(first[inverse.ravel()] != np.arange(mesh.m))
    if repeated.size:
        shown = ", ".join(str(int(i)) for i in repeated[:_MAX_LISTED])
        raise ParameterError(
            f"{str(path)!r}: cells [{shown}{', ...' if repeated.size > _MAX_LISTED else ''}] "
            "repeat earlier cells node for node; Gmsh 2.2 stores an element once per physical "
            "group, so identical cells would be merged on reading (use Gmsh 4.1 or VTU)"
        )


def gmsh_entity_tail(dim: int, low, high, physicals, binary: bool) -> bytes | str:
    """The end of one entity's record in a Gmsh 4.1 ``$Entities`` or
    ``$PartitionedEntities`` section: its box, its physical tags and (above
    dimension 0) an empty list of bounding entities.

    Parameters
    ----------
    dim : int
        The entity's dimension; a point (0) has one corner, ``low``.
    low, high : (3,) array_like of float
        The corners of its bounding box.
    physicals : sequence of int
        Its physical tags.
    binary : bool
        Bytes in the native sizes meshio writes, or the ASCII words joined by spaces.

    Returns
    -------
    bytes or str
    """
    box = low if dim == 0 else np.concatenate([low, high])
    if binary:
        parts = [np.asarray(box, dtype=np.float64).tobytes(),
                 np.array([len(physicals)], dtype=SIZE_T).tobytes(),
                 np.array(physicals, dtype=np.int32).tobytes()]
        if dim > 0:
            parts.append(np.array([0], dtype=SIZE_T).tobytes())
        return b"".join(parts)
    words = [*(f"{x:.16e}" for x in box), str(len(physicals)), *(str(p) for p in physicals)]
    return " ".join(words + (["0"] if dim > 0 else []))


def _entities_section(entities, binary: bool) -> bytes:
    """A Gmsh 4.1 ``$Entities`` section with several physical tags per entity."""
    entities = sorted(entities, key=lambda e: (e[0], e[1]))
    counts = np.bincount([e[0] for e in entities], minlength=4)
    if binary:
        parts = [b"$Entities\n", counts.astype(SIZE_T).tobytes()]
        for dim, tag, low, high, physicals in entities:
            parts += [np.array([tag], dtype=np.int32).tobytes(),
                      gmsh_entity_tail(dim, low, high, physicals, binary)]
        parts.append(b"\n$EndEntities\n")
        return b"".join(parts)
    lines = ["$Entities", " ".join(str(int(c)) for c in counts)]
    for dim, tag, low, high, physicals in entities:
        lines.append(f"{tag} {gmsh_entity_tail(dim, low, high, physicals, binary)}")
    lines.append("$EndEntities\n")
    return "\n".join(lines).encode()


def _replace_entities(source: Path, target: Path, section: bytes) -> None:
    """Copy meshio's Gmsh 4.1 file `source` to `target` with `section` as its entities.

    meshio writes one physical tag per entity and only entities that hold nodes;
    the section written here lists every entity with all its physical groups.
    """
    begin, end = b"\n$Entities\n", b"\n$EndEntities\n"
    with open(source, "rb") as src:
        head = b""
        while end not in head:
            chunk = src.read(1 << 16)
            if not chunk:
                break
            head += chunk
        start, stop = head.find(begin), head.find(end)
        if start < 0 or stop < start:
            raise RuntimeError(f"{str(source)!r}: meshio wrote no $Entities section to replace")
        with open(target, "wb") as dst:
            dst.write(head[: start + 1])
            dst.write(section)
            dst.write(head[stop + len(end):])
            shutil.copyfileobj(src, dst)


# -- reading ------------------------------------------------------------------------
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
    name = _resolve_format(path, file_format, reading=True)
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no such file")
    import meshio

    if name == "abaqus":
        return _read_abaqus(path)
    if name == "xdmf":
        _require_h5py("reading XDMF")
    if name in ("gmsh", "gmsh22"):
        _check_msh22_tags(path)
        from .partition import is_partitioned, read_partitioned

        if is_partitioned(path):  # meshio reads no $PartitionedEntities
            return read_partitioned(path)[0]
    try:
        with quiet_meshio():  # meshio's messages and numpy's warnings: the errors say enough
            if name == "meshio":
                data = meshio.read(str(path))
            else:
                reader = {"vtu": meshio.vtu, "gmsh": meshio.gmsh, "gmsh22": meshio.gmsh,
                          "xdmf": meshio.xdmf}[name]
                data = reader.read(str(path))
    except OSError:
        raise
    except Exception as error:  # meshio raises many kinds on malformed files
        hint = ""
        if "Incompatible cell data 'gmsh:physical'" in str(error):
            hint = (" (meshio cannot read MSH 4.1 files in which only some entities belong to "
                    "physical groups, as Gmsh writes with Mesh.SaveAll=1; save without SaveAll "
                    "or as MSH 2.2)")
        what = FORMATS.get(name, f"a {path.suffix} file (through meshio)")
        if name in ("gmsh", "gmsh22"):
            what = f"Gmsh MSH {_msh_version_of(path)}"
        raise MeshFileError(f"{str(path)!r}: cannot read it as {what}: "
                            f"{type(error).__name__}: {error}{hint}") from error
    return _from_data(data, name, path, path.stem)


def from_meshio(data, name: str = "mesh") -> Mesh:
    """A :class:`~stitchmesh.Mesh` from a ``meshio.Mesh``.

    The main cells are the cells of the highest dimension (one supported type);
    node sets come from ``point_sets`` and 0/1 ``point_data`` arrays
    ``set:NAME``, cell sets from ``cell_sets`` (of the main cells) and 0/1
    ``cell_data`` arrays ``set:NAME``, facet sets from ``cell_data`` bit masks
    ``facets:NAME`` (see :func:`to_meshio`); a ``cell_sets`` entry of lower
    dimensional cells becomes a node set (and a facet set when its cells are
    boundary facets). The space dimension is read as for VTU files.

    Raises
    ------
    MeshFileError
        Naming the types found when the main cells are not of one supported type,
        or what makes the mesh invalid.
    """
    return _from_data(data, "meshio", Path(name), name)


def to_meshio(mesh: Mesh):
    """The ``meshio.Mesh`` of `mesh`, as :func:`write` writes VTU files.

    Points (n, dim) as they are, one cell block, ``point_sets`` and
    ``cell_sets`` (meshio's own set fields, which formats such as Abaqus and
    MED write), and the data arrays of the VTU form: 0/1 ``set:NAME`` arrays,
    the facet bit masks ``facets:NAME`` and the integer ``subarea`` array.
    :func:`from_meshio` reads it back as the same mesh.
    """
    import meshio

    if not isinstance(mesh, Mesh):
        raise ParameterTypeError(field="mesh", value=type(mesh).__name__,
                                 expected="a stitchmesh.Mesh")
    out = _to_vtk_like(mesh, width=mesh.dim, dtype=np.uint8, native=True)
    return meshio.Mesh(out.points, out.cells, point_data=out.point_data,
                       cell_data=out.cell_data,
                       point_sets={k: np.asarray(v) for k, v in mesh.node_sets.items()},
                       cell_sets={k: [np.asarray(v)] for k, v in mesh.cell_sets.items()})


def _check_msh22_tags(path: Path) -> None:
    """Refuse node tags (and element node references) below 1 in an ASCII MSH 2 file.

    meshio subtracts one and indexes with the result, so tag 0 or a negative
    tag silently becomes another node.
    """
    with open(path, "rb") as f:
        head = f.read(1 << 12)
    found = re.search(rb"\$MeshFormat[ \t]*\r?\n[ \t]*(2[0-9.]*)[ \t]+0", head)
    if not found:
        return  # not MSH 2 in ASCII (meshio checks binary MSH 2 node tags itself)
    version = found.group(1).decode()
    text = path.read_bytes()

    def section(word: bytes) -> list[bytes]:
        start = text.find(b"$" + word)
        stop = text.find(b"$End" + word, start)
        if start < 0 or stop < 0:
            return []
        return text[start:stop].splitlines()[2:]

    def fail(detail):
        return MeshFileError(f"cannot read it as Gmsh MSH {version}: {detail}", file=str(path))

    for number, line in enumerate(section(b"Nodes"), start=1):
        words = line.split()
        try:
            tag = int(words[0])
        except (ValueError, IndexError):
            raise fail(f"node entry {number}: expected a node tag and 3 coordinates, got "
                       f"{line[:60].decode(errors='replace')!r}") from None
        if tag < 1:
            raise fail(f"node entry {number}: node tags must be positive, got {tag}")
    for number, line in enumerate(section(b"Elements"), start=1):
        words = line.split()
        try:
            fields = [int(w) for w in words]
            nodes = fields[3 + fields[2]:]
        except (ValueError, IndexError):
            raise fail(f"element entry {number}: expected integers, got "
                       f"{line[:60].decode(errors='replace')!r}") from None
        if nodes and min(nodes) < 1:
            raise fail(f"element {fields[0]}: node tags must be positive, got {min(nodes)}")


def _msh_version_of(path: Path) -> str:
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 12)
    except OSError:
        return "4.1"
    found = re.search(rb"\$MeshFormat[ \t]*\r?\n[ \t]*([0-9.]+)", head)
    return found.group(1).decode() if found else "4.1"


def _from_data(data, name: str, path: Path, mesh_name: str) -> Mesh:
    """The Mesh of what meshio read from `path` in the format `name`."""
    main = _main_blocks(data.cells, path)
    cell_type = data.cells[main[0]].type
    cells = np.concatenate([np.asarray(data.cells[k].data) for k in main])
    offsets = np.cumsum([0] + [len(data.cells[k]) for k in main])
    dim = None
    renumber = None
    node_sets: dict[str, np.ndarray] = {}
    cell_sets: dict[str, np.ndarray] = {}
    facet_sets: dict[str, np.ndarray] = {}

    def gather(per_block, blocks):
        """Global main-cell indices from per-block local indices."""
        pieces = [offsets[i] + np.asarray(per_block[k], dtype=np.intp).ravel()
                  for i, k in enumerate(blocks) if per_block[k] is not None]
        return np.concatenate(pieces) if pieces else np.empty(0, dtype=np.intp)

    helpers = sorted(set(range(len(data.cells))) - set(main))

    facet_groups: dict[str, list[np.ndarray]] = {}

    def helper_rows(per_block):
        return [np.asarray(data.cells[k].data)[np.asarray(per_block[k], dtype=np.intp)]
                for k in helpers if per_block[k] is not None and len(per_block[k])]

    def helper_nodes(per_block):
        pieces = [np.asarray(data.cells[k].data)[np.asarray(per_block[k], dtype=np.intp)].ravel()
                  for k in helpers if per_block[k] is not None and len(per_block[k])]
        return np.concatenate(pieces) if pieces else np.empty(0, dtype=np.intp)

    if name in ("vtu", "xdmf", "meshio"):
        for key, values in (getattr(data, "point_sets", None) or {}).items():
            node_sets[key] = np.asarray(values, dtype=np.intp).ravel()
        for key, per_block in (getattr(data, "cell_sets", None) or {}).items():
            per_block = list(per_block) + [None] * (len(data.cells) - len(per_block))
            members = gather(per_block, main)
            if members.size or not helpers:
                cell_sets[key] = members
            else:
                node_sets[key] = np.unique(helper_nodes(per_block))
                if data.cells[main[0]].dim >= 2:
                    facet_groups[key] = helper_rows(per_block)
        for key, values in data.point_data.items():
            if key.startswith(_SET_PREFIX) and len(key) > len(_SET_PREFIX):
                node_sets[key[len(_SET_PREFIX):]] = np.flatnonzero(np.asarray(values).ravel())
        for key, blocks in data.cell_data.items():
            if key.startswith(_SET_PREFIX) and len(key) > len(_SET_PREFIX):
                mask = np.concatenate([np.asarray(blocks[k]).ravel() for k in main])
                cell_sets[key[len(_SET_PREFIX):]] = np.flatnonzero(mask)
            elif key.startswith(_FACET_PREFIX) and len(key) > len(_FACET_PREFIX):
                bits = np.concatenate([np.asarray(blocks[k]).ravel() for k in main])
                facet_sets[key[len(_FACET_PREFIX):]] = _facet_rows(bits, cell_type, path)
            elif key == _DIM_ARRAY:
                dim = int(np.asarray(blocks[main[0]]).ravel()[0])
        if dim is None and name == "xdmf":
            dim = data.points.shape[1]
    else:
        groups, repeated = _gmsh_groups(data, path)
        main_dim = data.cells[main[0]].dim
        for group, (group_dim, per_block) in groups.items():
            marker = _DOMAIN_RE.fullmatch(group)
            if marker:
                dim = int(marker.group(1))
                mesh_name = marker.group(2) if marker.group(2) is not None else mesh_name
            elif group.startswith(_RESERVED):
                continue
            elif group_dim >= main_dim:
                cell_sets[group] = gather(per_block, main)
            else:
                node_sets[group] = helper_nodes(per_block)
                if group_dim == main_dim - 1 >= 1:
                    facet_groups[group] = helper_rows(per_block)
        if repeated:
            cells, renumber = _merge_repeated(cells)

    if renumber is not None:
        cell_sets = {s: renumber[v] for s, v in cell_sets.items()}
    points = np.asarray(data.points, dtype=np.float64)
    points = _trimmed(points, dim if dim is not None else _apparent_dim(points, cell_type), path)
    try:
        mesh = Mesh(points, cells, cell_type, node_sets, cell_sets, mesh_name, facet_sets)
    except ValueError as error:
        raise MeshFileError(f"{str(path)!r}: {error}") from error
    if facet_groups:
        mesh = _with_facet_groups(mesh, facet_groups, path)
    return mesh


def _with_facet_groups(mesh: Mesh, groups: dict[str, list[np.ndarray]], path: Path) -> Mesh:
    """`mesh` with facet sets from groups of (d - 1)-dimensional elements on its boundary.

    A group whose elements are not all boundary facets of the mesh stays a
    node set only (with a warning naming it).
    """
    from .cells import cell_type_info, local_facet_numbers
    from .topology import boundary_facets, facet_keys

    info = cell_type_info(mesh.cell_type)
    corners = info.facet_corners
    facets, owners = boundary_facets(mesh)
    keys = facet_keys(facets[:, :corners], mesh.n)
    order = np.argsort(keys, kind="stable")
    rows = np.column_stack([owners, local_facet_numbers(mesh.cells, mesh.cell_type, facets,
                                                        owners)])
    found = {}
    for set_name, pieces in groups.items():
        elements = [p for p in pieces if p.shape[1] >= corners]
        if not elements:
            continue
        wanted = facet_keys(np.concatenate([p[:, :corners] for p in elements]), mesh.n)
        where = np.minimum(np.searchsorted(keys, wanted, sorter=order), len(keys) - 1)
        hit = keys[order[where]] == wanted
        if not hit.all():
            warnings.warn(f"{str(path)!r}: group {set_name!r} has elements that are not boundary "
                          "facets of the mesh; it is read as a node set only",
                          FormatWarning, stacklevel=4)
            continue
        found[set_name] = rows[order[where]]
    return mesh.with_sets(facet_sets=found)


def _require_h5py(what: str) -> None:
    try:
        import h5py  # noqa: F401
    except ModuleNotFoundError as error:
        raise ImportError(f"{what} through meshio needs h5py, even for the XML variant: "
                          "pip install h5py") from error


def _main_blocks(blocks, path: Path) -> list[int]:
    """Indices of the blocks of main cells (the highest topological dimension)."""
    if not blocks or not any(len(b) for b in blocks):
        raise MeshFileError(f"{str(path)!r}: the file has no cells")
    blocks_with_cells = [k for k, b in enumerate(blocks) if len(b)]
    top = max(blocks[k].dim for k in blocks_with_cells)
    main = [k for k in blocks_with_cells if blocks[k].dim == top]
    types = sorted({blocks[k].type for k in main})
    if len(types) != 1 or types[0] not in CELL_TYPES:
        found = {}
        for block in blocks:
            found[block.type] = found.get(block.type, 0) + len(block)
        listing = ", ".join(f"{t} ({count})" for t, count in found.items())
        problem = (f"several main ({top}D) cell types {types}" if len(types) > 1 else
                   f"main ({top}D) cells of the unsupported type {types[0]!r}")
        raise MeshFileError(f"{str(path)!r}: {problem}; stitchmesh reads meshes of one cell type "
                            f"out of {sorted(CELL_TYPES)} (cell types found: {listing})")
    return main


def _trimmed(points: np.ndarray, dim: int, path: Path) -> np.ndarray:
    if points.ndim != 2 or not 1 <= dim <= 3:
        raise MeshFileError(f"{str(path)!r}: expected (n, dim) points, got shape {points.shape}")
    if dim > points.shape[1]:
        return _padded(points, dim)
    if (points[:, dim:] != 0).any():
        raise MeshFileError(f"{str(path)!r}: the file says the space is {dim}D but coordinates "
                            f"beyond the first {dim} are not all zero")
    return np.ascontiguousarray(points[:, :dim])


def _read_abaqus(path: Path) -> Mesh:
    from .abaqus import read_inp

    data = read_inp(path)
    node_sets = dict(data["node_sets"])
    for set_name, nodes in data["helper_sets"].items():
        node_sets[set_name] = np.union1d(node_sets.get(set_name, nodes), nodes)
    try:
        return Mesh(data["points"], data["cells"], data["cell_type"], node_sets,
                    data["cell_sets"], path.stem, data["facet_sets"])
    except ValueError as error:
        raise MeshFileError(str(error), file=str(path)) from error


def _gmsh_version(path: Path, data) -> str:
    """The MSH version of the file, e.g. ``"4.1"`` or ``"2.2"``."""
    with open(path, "rb") as f:
        head = f.read(1 << 16)
    found = re.search(rb"\$MeshFormat[ \t]*\r?\n[ \t]*([0-9.]+)", head)
    if found:
        return found.group(1).decode()
    # meshio's 4.1 reader records node entities, its 2.2 reader does not
    return "4.1" if "gmsh:dim_tags" in data.point_data else "2.2"


def _gmsh_groups(data, path: Path):
    """``{name: (dim, per-block local indices)}`` of the named physical groups.

    Also returns whether the file is MSH 2, where an element is repeated for
    each of its groups.
    """
    version = _gmsh_version(path, data)
    per_element = not version.startswith("4.1") and version != "4"
    if version.startswith("4.0") and data.field_data:
        warnings.warn(f"{str(path)!r}: in an MSH 4.0 file meshio reads only the first physical "
                      "group of each entity; groups sharing an entity may be incomplete",
                      FormatWarning, stacklevel=3)
    nblocks = len(data.cells)
    physical = data.cell_data.get("gmsh:physical")
    if physical is not None and len(physical) != nblocks:
        physical = None
    groups = {}
    named = set()
    for group, value in data.field_data.items():
        value = np.asarray(value).ravel()
        if value.size != 2:
            continue
        tag, group_dim = int(value[0]), int(value[1])
        named.add((tag, group_dim))
        if per_element:
            per_block = [
                np.flatnonzero(np.asarray(physical[k]) == tag)
                if physical is not None and data.cells[k].dim == group_dim else None
                for k in range(nblocks)
            ]
        else:
            per_block = list(data.cell_sets.get(group, [None] * nblocks))
        groups[group] = (group_dim, per_block)
    if physical is not None:
        unnamed = sorted({(int(t), data.cells[k].dim) for k in range(nblocks)
                          for t in np.unique(physical[k]) if t != 0} - named)
        if unnamed:
            warnings.warn(f"{str(path)!r}: physical groups without a name are ignored: "
                          f"(tag, dim) {unnamed}", FormatWarning, stacklevel=3)
    return groups, version.startswith("2")


def _merge_repeated(cells: np.ndarray):
    """Merge identical cells (Gmsh 2.2 repeats an element for each of its groups).

    Returns the distinct cells in order of first appearance and, for every
    input row, the index of its distinct cell (None if nothing repeats).
    """
    _, first, inverse = np.unique(cells, axis=0, return_index=True, return_inverse=True)
    if len(first) == len(cells):
        return cells, None
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return cells[first[order]], rank[inverse.ravel()]
