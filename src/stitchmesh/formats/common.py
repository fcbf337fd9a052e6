"""What the format modules share: set names, padded coordinates, set arrays, meshio's quiet.

Nothing here knows a file format; each format module in :mod:`stitchmesh.formats`
uses these to turn a :class:`~stitchmesh.Mesh` into its file and back.
"""

from __future__ import annotations

import contextlib
import io
import re
import warnings
from pathlib import Path

import numpy as np

from ..cells import CELL_TYPES
from ..errors import InputError, MeshFileError
from ..mesh import Mesh

SET_PREFIX = "set:"
"""Prefix of the 0/1 data arrays that hold named sets in VTU and XDMF files."""
FACET_PREFIX = "facets:"
"""Prefix of the cell arrays that hold facet sets as bit masks in VTU and XDMF files."""
SUBAREA_ARRAY = "subarea"
"""The integer cell array numbering each cell's first cell set from 1."""
DIM_ARRAY = "stitchmesh:dim"
"""The cell array recording the space dimension where padding hides it."""
RESERVED = "stitchmesh:"
"""Set names starting with this are reserved in Gmsh files."""
MAX_LISTED = 10
"""How many offending entries an error message lists."""

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


@contextlib.contextmanager
def quiet_meshio():
    """Silence meshio's messages (it prints them to stderr) and numpy's warnings.

    What matters is turned into errors or :class:`~stitchmesh.errors.FormatWarning`
    by the format modules.
    """
    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            yield


def read_with_meshio(reader, path: Path, what: str, hint: dict[str, str] | None = None):
    """What meshio's `reader` reads from `path`; its errors (but OSError) become a
    :class:`~stitchmesh.errors.MeshFileError` saying the file cannot be read as `what`,
    with ``hint[s]`` appended when the error's message holds ``s``."""
    try:
        with quiet_meshio():
            return reader(str(path))
    except Exception as error:  # meshio (and h5py) raise many kinds on malformed files
        extra = "".join(text for key, text in (hint or {}).items() if key in str(error))
        reason = (f"{type(error).__name__}: {error}" if str(error).strip() else
                  f"{type(error).__name__} without a reason (not a valid file of the format)")
        raise MeshFileError(f"cannot read it as {what}: {reason}{extra}",
                            file=str(path)) from error


def not_a_file(path: Path) -> str | None:
    """What `path` is when it exists but is no regular file (a directory, a FIFO, a
    device, a socket); None otherwise."""
    import stat

    try:
        mode = path.stat().st_mode
    except OSError:
        return None
    for test, what in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return what
    return None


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


def refuse_options(options: dict, takes: str) -> None:
    """Refuse the first of `options` (writer options a format does not take)."""
    if options:
        key = sorted(options)[0]
        raise InputError(f"not an option of {takes}", field=key, value=options[key])


def xml_name(key: str) -> str:
    """`key` escaped for an XML attribute value."""
    return (key.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


def text_lines(rows: np.ndarray, fmt: str) -> list[str]:
    """(count, k) numbers as text, one line each (as ``np.savetxt`` writes them with
    `fmt`), formatted a chunk of rows at a time."""
    line = " ".join([fmt] * rows.shape[1]) + "\n"
    out: list[str] = []
    for k in range(0, len(rows), 1 << 16):
        chunk = rows[k:k + (1 << 16)]
        out += ((line * len(chunk)) % tuple(chunk.ravel().tolist())).splitlines(keepends=True)
    return out


_TRIPLETS = np.frombuffer("".join(f"{k:03d}" for k in range(1000)).encode("ascii"),
                          dtype=np.uint8).reshape(1000, 3)
_POWERS = 10 ** np.arange(1, 19, dtype=np.int64)


def digit_counts(values) -> np.ndarray:
    """(count,) intp: the decimal digits of each non-negative integer (1 for zero)."""
    return np.searchsorted(_POWERS, values, side="right") + 1


def digit_chars(values) -> tuple[np.ndarray, np.ndarray]:
    """The decimal digits of non-negative integers, as :func:`text_of` joins them.

    Parameters
    ----------
    values : (count,) int array_like

    Returns
    -------
    chars : (count, w) uint8 ndarray
        The digits, right-aligned with leading zeros, three at a time from a table.
    keep : (count, w) bool ndarray
        The digits written (no leading zeros; one ``0`` for zero).
    """
    values = np.asarray(values, dtype=np.int64).ravel()
    top = int(values.max()) if values.size else 0
    width = 3 * -(-len(str(top)) // 3)
    chars = np.empty((len(values), width), dtype=np.uint8)
    rest = values
    for end in range(width, 0, -3):
        rest, low = np.divmod(rest, 1000)
        chars[:, end - 3:end] = np.take(_TRIPLETS, low, axis=0)
    return chars, np.arange(width) >= width - digit_counts(values)[:, None]


def word_table(words: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """`words` (ASCII) for :func:`text_of`: (count, w) uint8 characters left-aligned, and
    (count, w) bool of those written; rows of both taken by index (``np.take(...,
    axis=0)``, much faster than fancy indexing here) make a column of words."""
    width = max(map(len, words), default=0)
    table = np.frombuffer("".join(w.ljust(width) for w in words).encode("ascii"),
                          dtype=np.uint8).reshape(len(words), width)
    return table, np.arange(width) < np.array([len(w) for w in words])[:, None]


def text_of(*columns) -> str:
    """The text of rows of words: each row the (chars, keep) pairs of `columns` side by
    side (a str is the same in every row), the characters kept joined, row after row."""
    count = next(len(c[0]) for c in columns if not isinstance(c, str))
    widths = [len(c) if isinstance(c, str) else c[0].shape[1] for c in columns]
    chars = np.empty((count, sum(widths)), dtype=np.uint8)
    keep = np.empty((count, sum(widths)), dtype=bool)
    start = 0
    for column, width in zip(columns, widths, strict=True):
        where = slice(start, start + width)
        if isinstance(column, str):
            chars[:, where] = np.frombuffer(column.encode("ascii"), dtype=np.uint8)
            keep[:, where] = True
        else:
            chars[:, where], keep[:, where] = column
        start += width
    return chars[keep].tobytes().decode("ascii")


def padded(points: np.ndarray, width: int) -> np.ndarray:
    """`points` with zero columns appended up to `width` coordinates."""
    if points.shape[1] >= width:
        return points
    return np.hstack([points, np.zeros((len(points), width - points.shape[1]))])


def apparent_dim(points: np.ndarray, cell_type: str) -> int:
    """The space dimension of coordinates padded with zero columns."""
    used = [k for k, column in enumerate(points.T) if column.any()]  # (a column at a time)
    last = used[-1] + 1 if used else 0
    return max(last, CELL_TYPES[cell_type].dim, 1)


def trimmed(points: np.ndarray, dim: int, path: Path) -> np.ndarray:
    """The first `dim` coordinate columns; the others must be zero."""
    if points.ndim != 2 or not 1 <= dim <= 3:
        raise MeshFileError(f"{str(path)!r}: expected (n, dim) points, got shape {points.shape}")
    if dim > points.shape[1]:
        return padded(points, dim)
    if (points[:, dim:] != 0).any():
        raise MeshFileError(f"{str(path)!r}: the file says the space is {dim}D but coordinates "
                            f"beyond the first {dim} are not all zero")
    return np.ascontiguousarray(points[:, :dim])


def masks(sets, size: int, dtype) -> dict[str, np.ndarray]:
    """``{"set:NAME": (size,) 0/1 array}`` of each set."""
    out = {}
    for set_name, members in sets.items():
        mask = np.zeros(size, dtype=dtype)
        mask[members] = 1
        out[SET_PREFIX + set_name] = mask
    return out


def facet_bitmasks(mesh: Mesh) -> dict[str, np.ndarray]:
    """``{"facets:NAME": (m,) uint8}``: bit ``k`` of a cell's value is set when its local
    facet ``k`` is in the facet set NAME (the VTU/XDMF form of facet sets)."""
    out = {}
    for set_name, rows in mesh.facet_sets.items():
        bits = np.zeros(mesh.m, dtype=np.uint8)
        np.bitwise_or.at(bits, rows[:, 0], (1 << rows[:, 1]).astype(np.uint8))
        out[FACET_PREFIX + set_name] = bits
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


def facet_rows(bits: np.ndarray, cell_type: str, path: Path) -> np.ndarray:
    """(k, 2) ``(cell, local facet)`` rows of facet bit masks."""
    bits = np.asarray(bits).astype(np.int64)
    facets = len(CELL_TYPES[cell_type].facets)
    if (bits < 0).any() or (bits >> facets).any():
        raise MeshFileError(f"facet set bit masks must be in [0, {2 ** facets}) for "
                            f"{cell_type!r} cells", file=str(path))
    cell, local = np.nonzero((bits[:, None] >> np.arange(facets)) & 1)
    return np.column_stack([cell, local])
