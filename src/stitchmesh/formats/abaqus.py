"""Abaqus / CalculiX input files (``.inp``): the mesh part, written so that ``ccx`` runs it.

:func:`write_inp` writes ``*NODE``, one ``*ELEMENT`` block (all of it also the
element set ``EALL``, for a ``*SOLID SECTION``), ``*NSET`` for the node sets,
``*ELSET`` for the cell sets and ``*SURFACE, TYPE=ELEMENT`` for the facet sets
(element-face pairs with Abaqus face labels, for ``*DLOAD``/``*DSLOAD``
pressure). The analysis (material, section, steps) is the user's: append it
or ``*INCLUDE`` the mesh file. :func:`read_inp` reads such files back, and
the common subset of other tools' files (flat input files without parts and
instances).

Layout rules of CalculiX and Abaqus that the writer keeps:

* every coordinate fits in 20 characters (``ccx`` reads F20.0 fields): the
  shortest representation that reads back to the same float64 when it fits
  (almost every coordinate), else 14 significant digits (a relative change of
  at most 5e-14);
* at most 16 entries per line: the 21 entries of a ``C3D20`` element line
  continue on a second line (a line ending in a comma continues);
* names start with a letter and hold letters, digits, ``_``, ``.`` and ``-``
  (at most 80 characters); other names are refused, never changed.

Element names (``element_type``; defaults in :data:`DEFAULT_ELEMENTS`):

==============  ======================  ==============================================
cell type       space                   default (choices)
==============  ======================  ==============================================
``line``        2D / 3D                 ``T2D2`` / ``T3D2`` (``B21``, ``B31``, ...)
``line3``       2D / 3D                 ``T2D3`` / ``T3D3`` (``B22``, ``B32``, ...)
``quad``        2D                      ``CPS4`` plane stress, ``CPE4`` with
                                        ``plane="strain"`` (``CPS4R``, ``CAX4``, ...)
``quad8``       2D                      ``CPS8`` plane stress, ``CPE8`` with
                                        ``plane="strain"`` (``CPS8R``, ``CAX8``, ...)
``quad``        3D                      ``S4`` shell (``S4R``, ``M3D4``)
``quad8``       3D                      ``S8R`` shell
``quad9``       2D / 3D                 refused (Abaqus has no 9-node plane element,
                                        CalculiX no 9-node element at all); given
                                        ``element_type``: ``S9R5``, ``M3D9``, ``M3D9R``
``hexahedron``  3D                      ``C3D8`` (``C3D8R``, ``C3D8I``, ``DC3D8``)
``hexahedron20`` 3D                     ``C3D20`` (``C3D20R``, ``DC3D20``)
==============  ======================  ==============================================

``hexahedron27`` has no Abaqus or CalculiX element and is refused.

Node orders: Abaqus's plane, shell and solid elements share VTK's order
(corners, then mid-edge nodes in edge order); the 3-node lines list the mid
node second. Faces: Abaqus numbers the faces of a brick S1 (nodes 1-2-3-4),
S2 (5-8-7-6), S3 (1-5-6-2), S4 (2-6-7-3), S5 (3-7-8-4), S6 (4-8-5-1), and the
edges of a plane element S1 (1-2) to S4 (4-1); shell edges are E1 to E4.
"""

from __future__ import annotations

import re
import warnings
from collections import Counter
from itertools import pairwise
from pathlib import Path

import numpy as np

from ..cells import CELL_TYPES, cell_type_info
from ..errors import FormatWarning, InputError, MeshFileError, ResourceError
from ..files import atomic_output
from ..limits import check_memory
from ..mesh import Mesh
from .common import (
    check_set_names,
    digit_chars,
    digit_counts,
    refuse_options,
    text_of,
    word_table,
)

__all__ = ["DEFAULT_ELEMENTS", "ELEMENTS", "read", "read_inp", "write", "write_inp"]

ELEMENTS: dict[str, str] = {
    **dict.fromkeys(["T2D2", "T2D2H", "T3D2", "T3D2H", "B21", "B21H", "B31", "B31H",
                     "B31R"], "line"),
    **dict.fromkeys(["T2D3", "T2D3H", "T3D3", "T3D3H", "B22", "B22H", "B32", "B32H",
                     "B32R", "B33", "B33H"], "line3"),
    **dict.fromkeys(["CPS4", "CPS4R", "CPS4I", "CPE4", "CPE4R", "CPE4I", "CPE4H", "CAX4",
                     "CAX4R", "CAX4I", "CAX4P", "DC2D4", "S4", "S4R", "S4RS", "S4RSW",
                     "S4R5", "M3D4", "M3D4R"], "quad"),
    **dict.fromkeys(["CPS8", "CPS8R", "CPE8", "CPE8R", "CPE8H", "CAX8", "CAX8R", "DC2D8",
                     "S8", "S8R", "S8R5", "M3D8", "M3D8R"], "quad8"),
    **dict.fromkeys(["S9R5", "M3D9", "M3D9R"], "quad9"),
    **dict.fromkeys(["C3D8", "C3D8R", "C3D8I", "C3D8H", "C3D8RH", "C3D8IH", "DC3D8"],
                    "hexahedron"),
    **dict.fromkeys(["C3D20", "C3D20R", "C3D20H", "C3D20RH", "DC3D20"], "hexahedron20"),
}
"""The Abaqus element names stitchmesh reads and writes, and their cell types."""

DEFAULT_ELEMENTS: dict[tuple[str, int, str], str] = {
    ("line", 1, "stress"): "T2D2", ("line", 2, "stress"): "T2D2",
    ("line", 3, "stress"): "T3D2",
    ("line3", 1, "stress"): "T2D3", ("line3", 2, "stress"): "T2D3",
    ("line3", 3, "stress"): "T3D3",
    ("quad", 2, "stress"): "CPS4", ("quad", 2, "strain"): "CPE4",
    ("quad8", 2, "stress"): "CPS8", ("quad8", 2, "strain"): "CPE8",
    ("quad", 3, "stress"): "S4", ("quad8", 3, "stress"): "S8R",
    ("hexahedron", 3, "stress"): "C3D8", ("hexahedron20", 3, "stress"): "C3D20",
}
"""Default element of each (cell type, space dimension, ``plane``); ``plane`` only
changes the 2D plane elements (``"stress"``: CPS, ``"strain"``: CPE)."""

ALL_ELEMENTS = "EALL"
"""The element set holding every element."""

ALL_NODES = "NALL"
"""The node set holding every node."""

_NAME = re.compile(r"[A-Za-z][\w.\-]{0,79}")
_PER_LINE = 16
_CHUNK = 1 << 16  # rows made as text at a time
_FIELD = 20
# Abaqus face k (S1, S2, ...) by its corner nodes (0-based local)
_ABAQUS_FACES = {
    2: [[0, 1], [1, 2], [2, 3], [3, 0]],
    3: [[0, 1, 2, 3], [4, 7, 6, 5], [0, 4, 5, 1], [1, 5, 6, 2], [2, 6, 7, 3], [3, 7, 4, 0]],
}
# 3-node lines: Abaqus lists the mid node second (its own inverse)
_ORDER = {"line3": np.array([0, 2, 1])}


def abaqus_face_of_facet(cell_type: str) -> np.ndarray:
    """(f,) int ndarray: the 1-based Abaqus face number of each local facet."""
    info = cell_type_info(cell_type)
    corners = info.facet_corners
    faces = [frozenset(f) for f in _ABAQUS_FACES[info.dim]]
    return np.array([faces.index(frozenset(row[:corners].tolist())) + 1
                     for row in info.facets])


def _coordinate(value: float) -> str:
    text = repr(float(value))
    if len(text) <= _FIELD:
        return text
    for digits in range(13, 0, -1):
        text = f"{value:.{digits}e}"
        if len(text) <= _FIELD:
            return text
    raise AssertionError(value)  # pragma: no cover


def _node_lines(points: np.ndarray) -> str:
    """The ``*NODE`` lines ``k, x, y[, z]``: each coordinate as :func:`_coordinate` writes
    it, formatted once per distinct value (-0.0 apart from 0.0), the lines made by numpy
    a chunk of rows at a time."""
    if not len(points):
        return "\n"
    bits = np.ascontiguousarray(points, dtype=np.float64).view(np.int64)
    unique, inverse = np.unique(bits, return_inverse=True)
    table, written = word_table([_coordinate(v) for v in unique.view(np.float64).tolist()])
    inverse = inverse.reshape(points.shape)
    parts = []
    for start in range(0, len(points), _CHUNK):
        rows = inverse[start:start + _CHUNK]
        columns: list = [digit_chars(np.arange(start + 1, start + len(rows) + 1))]
        for j in range(rows.shape[1]):
            columns += [", ", (np.take(table, rows[:, j], axis=0),
                               np.take(written, rows[:, j], axis=0))]
        parts.append(text_of(*columns, "\n"))
    return "".join(parts)


_SEPARATORS = word_table([", ", ",\n", "\n"])
_SEPARATOR_LENGTHS = _SEPARATORS[1].sum(axis=1)


def _entries_text(values: np.ndarray, place: np.ndarray, size) -> tuple[str, np.ndarray]:
    """Entries of lists as an Abaqus data line lists them: joined by ", ", at most 16 a
    line, every line of a list but its last ending with a comma, a newline after each list.

    Parameters
    ----------
    values : (count,) int ndarray
        The entries (>= 0), list after list.
    place, size : (count,) int ndarray
        Each entry's place in its list, and its list's length.

    Returns
    -------
    text : str
    lengths : (count,) int ndarray
        The characters of each entry with what follows it.
    """
    kinds = np.where(place == size - 1, 2, np.where(place % _PER_LINE == _PER_LINE - 1, 1, 0))
    digits = digit_chars(values)
    separators = np.take(_SEPARATORS[0], kinds, axis=0), np.take(_SEPARATORS[1], kinds, axis=0)
    return text_of(digits, separators), digit_counts(values) + _SEPARATOR_LENGTHS[kinds]


def _table_lines(table: np.ndarray) -> str:
    """The rows of the (m, k) int `table` (>= 0), each listed as :func:`_entries_text`
    lists, one after the other, a chunk of rows at a time."""
    columns = table.shape[1]
    place = np.arange(columns)
    return "".join(_entries_text(chunk.ravel(), np.tile(place, len(chunk)), columns)[0]
                   for chunk in np.array_split(table, -(-len(table) // _CHUNK) or 1))


def _set_lines(sets: list[np.ndarray]) -> list[str]:
    """The text of each non-empty int array of `sets` (>= 0), listed as
    :func:`_entries_text` lists; all sets at once, up to 16 chunks of entries at a time."""
    if not sets:
        return []
    sizes = np.array([len(members) for members in sets], dtype=np.int64)
    group = np.cumsum(sizes) // (16 * _CHUNK)
    bounds = [0, *(np.flatnonzero(np.diff(group)) + 1).tolist(), len(sets)]
    texts: list[str] = []
    for lo, hi in pairwise(bounds):
        held = sizes[lo:hi]
        firsts = np.repeat(np.cumsum(held) - held, held)
        text, lengths = _entries_text(np.concatenate(sets[lo:hi]),
                                      np.arange(held.sum()) - firsts, np.repeat(held, held))
        ends = np.cumsum(lengths)[np.cumsum(held) - 1].tolist()
        texts += [text[a:b] for a, b in pairwise([0, *ends])]
    return texts


def element_name(mesh, element_type: str | None = None, plane: str | None = None) -> str:
    """The Abaqus element written for `mesh` (see the module docstring)."""
    plane = "stress" if plane is None else str(plane)
    if plane not in ("stress", "strain"):
        raise InputError(field="plane", value=plane, expected="'stress' or 'strain'")
    if mesh.cell_type not in set(ELEMENTS.values()):
        raise InputError(
            f"Abaqus and CalculiX have no element for {mesh.cell_type!r} cells (no 27-node "
            "brick); write .msh, .vtu or .xdmf, or build the mesh with serendipity=True "
            "(hexahedron20, C3D20)", field="cell_type", value=mesh.cell_type)
    choices = sorted(k for k, v in ELEMENTS.items() if v == mesh.cell_type)
    if element_type is None and mesh.cell_type == "quad9":
        raise InputError(
            "Abaqus has no 9-node plane element and CalculiX no 9-node element at all; build "
            "the mesh with serendipity=True (quad8: CPS8, or CPE8 with plane strain), write "
            ".msh, .vtu or .xdmf, or name an Abaqus shell or membrane element (S9R5, M3D9, "
            "M3D9R) as element_type", field="cell_type", value=mesh.cell_type)
    if element_type is None:
        dim = max(mesh.dim, cell_type_info(mesh.cell_type).dim)
        return DEFAULT_ELEMENTS.get((mesh.cell_type, dim, plane),
                                    DEFAULT_ELEMENTS[(mesh.cell_type, dim, "stress")])
    name = str(element_type).upper()
    if ELEMENTS.get(name) != mesh.cell_type:
        raise InputError(field="element_type", value=element_type,
                         expected=f"one of {choices} for {mesh.cell_type!r} cells")
    return name


def check_names(mesh) -> None:
    """Raise :class:`InputError` for set names Abaqus cannot spell."""
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets),
                       ("facet_sets", mesh.facet_sets)):
        for set_name in sets:
            if not _NAME.fullmatch(set_name):
                raise InputError(
                    "Abaqus set names must start with a letter and contain only letters, "
                    "digits, '_', '.' and '-' (at most 80 characters); rename it with "
                    "Mesh.with_sets", field=f"{what}[{set_name!r}]", value=set_name)
    for what, sets, reserved, size in (("cell_sets", mesh.cell_sets, ALL_ELEMENTS, mesh.m),
                                       ("node_sets", mesh.node_sets, ALL_NODES, mesh.n)):
        clash = [s for s in sets if s.upper() == reserved and
                 not (s == reserved and len(sets[s]) == size)]
        if clash:
            raise InputError(f"the name {reserved!r} is the set of all "
                             f"{'elements' if reserved == ALL_ELEMENTS else 'nodes'} in "
                             "stitchmesh's Abaqus files; rename this set",
                             field=f"{what}[{clash[0]!r}]", value=clash[0])


def write_inp(mesh, stream, element_type: str | None = None, plane: str | None = None,
              label: str = "") -> list[str]:
    """Write the mesh part of an Abaqus/CalculiX input file to the text `stream`.

    Parameters
    ----------
    mesh : Mesh
    stream : text file
    element_type : str, optional
        The Abaqus element name; default from :data:`DEFAULT_ELEMENTS`.
    plane : {"stress", "strain"}, optional
        The default plane element of 2D quads (CPS4/CPS8 or CPE4/CPE8).
    label : str
        Text for the ``*HEADING`` line (control characters become spaces).

    Returns
    -------
    list of str
        The names of sets left out (empty sets: Abaqus has none); the caller
        warns.

    Raises
    ------
    InputError
        For a cell type without an Abaqus element, an element name of another
        cell type, a bad `plane`, or a set name Abaqus cannot spell.
    """
    element = element_name(mesh, element_type, plane)
    check_names(mesh)
    write = stream.write
    heading = re.sub(r"[\x00-\x1f\x7f]", " ", label or mesh.name or "mesh")
    write(f"*HEADING\n{heading}\n** written by stitchmesh: {mesh.n} nodes, {mesh.m} "
          f"elements, space dimension {mesh.dim}\n*NODE\n")
    write(_node_lines(mesh.points))
    write(f"*NSET, NSET={ALL_NODES}, GENERATE\n1, {mesh.n}, 1\n")
    cells = mesh.cells if mesh.cell_type not in _ORDER else mesh.cells[:, _ORDER[mesh.cell_type]]
    write(f"*ELEMENT, TYPE={element}, ELSET={ALL_ELEMENTS}\n")
    write(_table_lines(np.column_stack([np.arange(1, mesh.m + 1), cells + 1])) or "\n")
    skipped, listed = [], []  # listed: (the set's line, its members) written after it
    for keyword, sets in (("NSET", mesh.node_sets), ("ELSET", mesh.cell_sets)):
        for set_name, members in sets.items():
            if set_name == (ALL_ELEMENTS if keyword == "ELSET" else ALL_NODES):
                continue
            if not members.size:
                skipped.append(set_name)
            elif members[-1] - members[0] == members.size - 1 and members.size > _PER_LINE:
                listed.append((f"*{keyword}, {keyword}={set_name}, GENERATE\n"
                               f"{members[0] + 1}, {members[-1] + 1}, 1\n", None))
            else:
                listed.append((f"*{keyword}, {keyword}={set_name}\n", members + 1))
    texts = iter(_set_lines([members for _, members in listed if members is not None]))
    for line, members in listed:
        write(line if members is None else line + next(texts))
    info = cell_type_info(mesh.cell_type)
    if mesh.facet_sets and info.dim >= 2:
        prefix = "E" if info.dim == 2 and mesh.dim == 3 else "S"
        faces = abaqus_face_of_facet(mesh.cell_type)
        for set_name, facet_rows in mesh.facet_sets.items():
            if not len(facet_rows):
                skipped.append(set_name)
                continue
            write(f"*SURFACE, NAME={set_name}, TYPE=ELEMENT\n")
            write(text_of(digit_chars(facet_rows[:, 0] + 1), f", {prefix}",
                          digit_chars(faces[facet_rows[:, 1]]), "\n"))
    return skipped


# -- reading ------------------------------------------------------------------------
_LARGEST_NUMBER = 2**62
"""Node and element numbers beyond this do not fit the int64 arrays they are read into."""


def _number(word: str) -> int:
    """A node or element number, or a ValueError naming it if it is out of range."""
    number = int(word)
    if abs(number) > _LARGEST_NUMBER:
        raise ValueError(f"the number {word} is out of range")
    return number


def _parameters(line: str, path) -> tuple[str, dict[str, str | None]]:
    words = [w.strip() for w in line[1:].split(",")]
    options = {}
    for word in words[1:]:
        if not word:
            continue
        key, _, value = word.partition("=")
        options[key.strip().upper()] = value.strip() if value else None
    return words[0].upper(), options


_GENERATE = re.compile(r"^\*[NE]SET\b[^\n]*\bGENERATE\b[^\n]*\n((?:[ \t]*[^*\s][^\n]*\n?)*)",
                       re.I | re.M)


def _check_generated(text: str, path) -> None:
    """Refuse, before anything is read, a file whose ``*NSET``/``*ELSET, GENERATE`` lines
    make more numbers in all than the memory holds (64 bytes each); a line that is not
    three integers is left to the reader's own message."""
    total = 0
    for block in _GENERATE.findall(text):
        for line in block.splitlines():
            words = [w for w in re.split(r"[,\s]+", line.strip()) if w]
            try:
                first, last, *step = (int(w) for w in words[:3])
            except ValueError:
                continue
            step = step[0] if step else 1
            if step > 0 and last >= first:
                total += (last - first) // step + 1
    if total:
        check_memory(64 * total, f"{path}: *NSET and *ELSET GENERATE lines of {total:,} "
                                 "numbers in all")


def read_inp(path):
    """Read an Abaqus/CalculiX input file.

    Returns
    -------
    dict
        ``points`` (n, dim) float, ``cells`` (m, nu) int (0-based, file order),
        ``cell_type``, ``node_sets``, ``cell_sets``, ``facet_sets`` (from
        ``*SURFACE, TYPE=ELEMENT``) and ``helper_sets`` (node sets made from
        element sets of lower-dimensional elements). The dimension is the
        largest number of coordinates on a node line.

    Raises
    ------
    MeshFileError
        Naming the file and line: unknown element names, malformed numbers,
        undefined nodes, elements or sets, several main element types.
    """
    with open(path, encoding="utf-8", errors="replace") as stream:
        text = stream.read()
    _check_generated(text, path)
    lines = text.splitlines()
    node_ids: list[int] = []
    coords: list[list[float]] = []
    blocks: list[tuple[str, list[int], list[list[int]]]] = []  # (cell type, ids, nodes)
    element_sets_at: list[tuple[str, list[int]]] = []
    node_set_raw: dict[str, list] = {}
    element_set_raw: dict[str, list] = {}
    surfaces: dict[str, list[tuple[str, str]]] = {}
    cell_of_block: dict[str, int] = {}
    heading: list[str] = []
    generated = 0  # the numbers of every *NSET/*ELSET GENERATE line so far

    def fail(number, detail):
        return MeshFileError(f"cannot read it as an Abaqus input file: {detail}",
                             file=str(path), line=number)

    k = 0
    keyword, options, start = None, {}, 0
    while k < len(lines):
        line = lines[k].strip()
        k += 1
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            keyword, options = _parameters(line, path)
            start = k
            if keyword == "ELEMENT":
                etype = (options.get("TYPE") or "").upper()
                if etype not in ELEMENTS:
                    raise fail(k, f"element type {etype or '(none)'!r} is not one stitchmesh "
                                  f"reads (it reads {', '.join(sorted(ELEMENTS))})")
                blocks.append((ELEMENTS[etype], [], []))
                if options.get("ELSET"):
                    element_sets_at.append((options["ELSET"], []))
                    cell_of_block[options["ELSET"]] = len(blocks) - 1
            elif keyword == "HEADING" and k < len(lines) and not lines[k].startswith("*"):
                heading.append(lines[k].strip())
                k += 1
            elif keyword in ("PART", "INSTANCE", "ASSEMBLY"):
                raise fail(k, f"*{keyword}: files with parts and instances are not read; "
                              "export a flat input file")
            continue
        # a data line (possibly continued)
        while line.endswith(",") and k < len(lines) and keyword == "ELEMENT":
            line += lines[k].strip()
            k += 1
        words = [w.strip() for w in line.split(",") if w.strip()]
        try:
            if keyword == "NODE":
                node_ids.append(_number(words[0]))
                coords.append([float(w) for w in words[1:]])
            elif keyword == "ELEMENT":
                numbers = [_number(w) for w in words]
                cell_type = blocks[-1][0]
                need = cell_type_info(cell_type).nodes_per_cell + 1
                while len(numbers) < need and k < len(lines) and \
                        not lines[k].lstrip().startswith("*"):
                    numbers += [_number(w) for w in lines[k].split(",") if w.strip()]
                    k += 1
                if len(numbers) != need:
                    raise fail(k, f"expected {need} numbers (element and nodes) for "
                                  f"{cell_type!r}, got {len(numbers)}")
                blocks[-1][1].append(numbers[0])
                blocks[-1][2].append(numbers[1:])
                if options.get("ELSET"):
                    element_sets_at[-1][1].append(numbers[0])
            elif keyword in ("NSET", "ELSET"):
                raw = node_set_raw if keyword == "NSET" else element_set_raw
                name = options.get(keyword)
                if not name:
                    raise fail(start, f"*{keyword} without a {keyword}= name")
                entries = raw.setdefault(name, [])
                if "GENERATE" in options:
                    first, last, *step = (_number(w) for w in words)
                    numbers = range(first, last + 1, step[0] if step else 1)
                    generated += len(numbers)
                    check_memory(64 * generated, f"*NSET and *ELSET GENERATE lines of "
                                                 f"{generated:,} numbers in all (line {k})")
                    entries += list(numbers)
                else:
                    entries += [_number(w) if re.fullmatch(r"[+-]?\d+", w) else w for w in words]
            elif keyword == "SURFACE":
                name = options.get("NAME")
                kind = (options.get("TYPE") or "ELEMENT").upper()
                if name and kind == "ELEMENT" and len(words) >= 2:
                    surfaces.setdefault(name, []).append((words[0], words[1].upper()))
        except ResourceError:
            raise
        except (ValueError, IndexError) as error:
            raise fail(k, f"bad data line {line[:60]!r} in *{keyword} ({error})") from None
    if not node_ids or not blocks or not any(b[1] for b in blocks):
        raise MeshFileError("cannot read it as an Abaqus input file: no *NODE or no "
                            "*ELEMENT data", file=str(path))
    data = _assemble(path, node_ids, coords, blocks, element_sets_at, node_set_raw,
                     element_set_raw, surfaces, fail, "** written by stitchmesh" in text)
    data["heading"] = heading[0] if heading else ""
    return data


def _assemble(path, node_ids, coords, blocks, element_sets_at, node_set_raw, element_set_raw,
              surfaces, fail, stitchmesh_file: bool):
    dim = max(len(c) for c in coords)
    points = np.zeros((len(coords), dim))
    for row, values in enumerate(coords):
        points[row, :len(values)] = values
    node_ids = np.asarray(node_ids)
    order = np.argsort(node_ids, kind="stable")
    if len(np.unique(node_ids)) != len(node_ids):
        raise fail(None, "a node number is defined twice")

    def node_index(ids, what):
        ids = np.asarray(ids, dtype=np.int64)
        where = np.searchsorted(node_ids, ids, sorter=order)
        where = np.minimum(where, len(node_ids) - 1)
        found = order[where]
        bad = node_ids[found] != ids
        if bad.any():
            raise fail(None, f"{what} refers to undefined node {int(ids[bad][0])}")
        return found

    top = max(CELL_TYPES[b[0]].dim for b in blocks if b[1])
    main_types = sorted({b[0] for b in blocks if b[1] and CELL_TYPES[b[0]].dim == top})
    if len(main_types) != 1:
        raise fail(None, f"several main ({top}D) cell types {main_types}; stitchmesh reads "
                         "meshes of one cell type")
    cell_type = main_types[0]
    main = [b for b in blocks if b[1] and b[0] == cell_type]
    element_ids = np.concatenate([np.asarray(b[1], dtype=np.int64) for b in main])
    cells = np.concatenate([np.asarray(b[2], dtype=np.int64) for b in main])
    cells = node_index(cells.ravel(), "an element").reshape(cells.shape)
    if cell_type in _ORDER:
        cells = cells[:, _ORDER[cell_type]]
    helper_nodes = {}
    for b in blocks:
        if b[1] and b[0] != cell_type:
            for i, nodes in zip(b[1], b[2], strict=True):
                helper_nodes[int(i)] = nodes
    element_order = np.argsort(element_ids, kind="stable")

    def element_index(ids):
        ids = np.asarray(ids, dtype=np.int64)
        if not len(ids):
            return ids.astype(np.intp), ids
        where = np.minimum(np.searchsorted(element_ids, ids, sorter=element_order),
                           len(element_ids) - 1)
        found = element_order[where]
        ok = element_ids[found] == ids
        return found[ok], ids[~ok]

    resolved: dict[str, list[int]] = {}

    def elements_of(name, seen=()):
        if name in resolved:
            return resolved[name]
        entries = element_set_raw.get(name)
        if entries is None:
            matches = [k for k in element_set_raw if k.upper() == name.upper()]
            entries = element_set_raw[matches[0]] if matches else None
        if entries is None:
            at = [ids for n, ids in element_sets_at if n.upper() == name.upper()]
            if at:
                return at[0]
            raise fail(None, f"undefined element set {name!r}")
        if name in seen:
            raise fail(None, f"element set {name!r} contains itself")
        out = []
        for entry in entries:
            out += [entry] if isinstance(entry, int) else elements_of(entry, (*seen, name))
        resolved[name] = out
        return out

    cell_sets, node_sets, helper_sets = {}, {}, {}
    names = list(dict.fromkeys([n for n, _ in element_sets_at] + list(element_set_raw)))
    for name in names:
        ids = elements_of(name)
        members, others = element_index(ids)
        if name.upper() == ALL_ELEMENTS and len(members) == len(cells) and stitchmesh_file:
            continue
        if members.size or not others.size:
            cell_sets[name] = members
        if others.size:
            nodes = [n for i in others.tolist() if i in helper_nodes for n in helper_nodes[i]]
            if nodes:
                helper_sets[name] = node_index(nodes, f"element set {name!r}")
    for name, entries in node_set_raw.items():
        if name.upper() == ALL_NODES and stitchmesh_file and len(entries) == len(points):
            continue
        ids = []
        for entry in entries:
            if isinstance(entry, int):
                ids.append(entry)
            elif entry in node_set_raw:
                ids += [e for e in node_set_raw[entry] if isinstance(e, int)]
            else:
                raise fail(None, f"node set {name!r} refers to undefined set {entry!r}")
        node_sets[name] = node_index(ids, f"node set {name!r}")
    facet_sets = _surfaces(surfaces, cell_type, element_index, elements_of, set(helper_nodes),
                           fail, path)
    return {"points": points, "cells": cells, "cell_type": cell_type, "node_sets": node_sets,
            "cell_sets": cell_sets, "facet_sets": facet_sets, "helper_sets": helper_sets}


def _surfaces(surfaces, cell_type, element_index, elements_of, helpers, fail, path):
    """Facet sets of ``*SURFACE, TYPE=ELEMENT`` rows; an element that is neither a main
    cell nor a helper element is refused, as node sets naming missing nodes are."""
    info = cell_type_info(cell_type)
    if info.dim < 2 or not surfaces:
        return {}
    local_of_face = np.argsort(abaqus_face_of_facet(cell_type))  # face k (1-based) -> local
    facet_sets = {}
    for name, entries in surfaces.items():
        rows = []
        for target, label in entries:
            face = re.fullmatch(r"[SE]([1-6])", label)
            if face is None or int(face.group(1)) > len(local_of_face):
                warnings.warn(f"{str(path)!r}: surface {name!r}: face label {label!r} is not "
                              "an element face stitchmesh reads; it is left out",
                              FormatWarning, stacklevel=4)
                continue
            ids = [int(target)] if re.fullmatch(r"\d+", target) else elements_of(target)
            members, missing = element_index(ids)
            undefined = [i for i in missing.tolist() if i not in helpers]
            if undefined:
                raise fail(None, f"surface {name!r} refers to undefined element {undefined[0]}")
            local = local_of_face[int(face.group(1)) - 1]
            rows += [(int(c), int(local)) for c in members]
        facet_sets[name] = np.array(rows, dtype=np.intp).reshape(-1, 2)
    return facet_sets


def write(mesh, path, element_type: str | None = None, plane: str | None = None,
          **options) -> None:
    """Write `mesh` as an Abaqus input file, atomically (see :func:`write_inp`).

    Warns (:class:`~stitchmesh.errors.FormatWarning`) about sets whose names differ
    only in case and about empty sets, which are not written.
    """
    refuse_options(options, "Abaqus files (they take element_type and plane; coordinates "
                   "are always written to fit 20 characters)")
    check_set_names(mesh)
    for what, sets in (("node_sets", mesh.node_sets), ("cell_sets", mesh.cell_sets),
                       ("facet_sets", mesh.facet_sets)):
        folded = Counter(s.lower() for s in sets)
        clashes = sorted(s for s in sets if folded[s.lower()] > 1)
        if clashes:
            warnings.warn(f"{str(path)!r}: {what} {clashes} differ only in case; Abaqus "
                          "itself treats them as one set", FormatWarning, stacklevel=3)
    with atomic_output(path) as output:
        with open(output.temp, "w", encoding="ascii", newline="\n") as stream:
            skipped = write_inp(mesh, stream, element_type, plane)
    if skipped:
        warnings.warn(f"{str(path)!r}: empty sets {skipped} are not written (Abaqus has no "
                      "empty sets)", FormatWarning, stacklevel=3)


def read(path) -> Mesh:
    """Read an Abaqus input file (:func:`read_inp`) as a Mesh named after the file."""
    data = read_inp(path)
    node_sets = dict(data["node_sets"])
    for set_name, nodes in data["helper_sets"].items():
        node_sets[set_name] = np.union1d(node_sets.get(set_name, nodes), nodes)
    try:
        return Mesh(data["points"], data["cells"], data["cell_type"], node_sets,
                    data["cell_sets"], data["heading"] or Path(path).stem, data["facet_sets"])
    except ValueError as error:
        raise MeshFileError(str(error), file=str(path)) from error
