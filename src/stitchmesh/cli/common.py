"""What the subcommands share: progress bars, output checks, reading meshes, JSON, warnings.

Progress bars (tqdm on stderr) appear only for a stage that lasts longer than
:data:`DELAY` seconds, only when stderr is a terminal, and never with the
global ``--quiet`` flag. :func:`progress_factory` returns the
``progress(desc, total)`` callable that :func:`stitchmesh.model.build_model`
takes: a context manager whose value has ``update(n=1)``; ``unit`` (default
``"subarea"``) names what ``total`` counts. A stage with ``total=None``
(renumbering, writing) is one opaque call; its bar shows the elapsed time,
refreshed by a background thread.

:func:`read_mesh` reads a mesh file of any format meshio reads: the formats of
:mod:`stitchmesh.io` directly, others converted through meshio (cells and
points only, no named sets).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError, OutputPathError, ParameterError
from ..optional import require
from ..progress import SilentBar, silent

_RST_ROLE = re.compile(r":[a-z]+:`(~?)([^`<]*?)(?:\s*<([^`]*)>)?`")
_RST_LITERAL = re.compile(r"``([^`]+)``|`([^`]+)`")


def plain_text(text: str) -> str:
    """`text` without reStructuredText markup: ``x`` and `x` become x, :class:`~a.B` becomes
    B and :func:`a.f` a.f (what the docstrings used as help texts write)."""

    def role(match: re.Match) -> str:
        tilde, target, _ = match.groups()
        return target.rpartition(".")[2] if tilde else target

    return _RST_LITERAL.sub(lambda m: m[1] or m[2], _RST_ROLE.sub(role, text))


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose help and usage are plain text (the subcommands'
    descriptions come from their module docstrings, written in reStructuredText)."""

    def format_help(self) -> str:
        return plain_text(super().format_help())

    def format_usage(self) -> str:
        return plain_text(super().format_usage())


DELAY = 1.0
"""Seconds a stage must last before its bar is shown."""

_REFRESH = 0.25


def enabled(quiet: bool = False, stream=None) -> bool:
    """Whether bars are shown: not `quiet` and `stream` (default stderr) is a terminal."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return not quiet and bool(isatty and isatty())


@contextmanager
def _bar(desc: str, total: int | None, stream, unit: str):
    from tqdm import tqdm

    if total is not None:  # refreshed below too: one long step still shows its time
        bar = tqdm(total=total, desc=desc, delay=DELAY, leave=False, file=stream,
                   unit=unit, dynamic_ncols=True)
    else:
        bar = tqdm(total=None, desc=desc, delay=DELAY, leave=False, file=stream,
                   bar_format="{desc}: {elapsed}", dynamic_ncols=True)
    stop = threading.Event()

    def refresh():
        if stop.wait(DELAY):
            return
        while not stop.is_set():
            bar.refresh()
            stop.wait(_REFRESH)

    thread = threading.Thread(target=refresh, daemon=True)
    thread.start()
    try:
        yield bar if total is not None else SilentBar()
    finally:
        stop.set()
        thread.join()
        bar.close()


def progress_factory(quiet: bool = False, stream=None):
    """The ``progress(desc, total)`` callable for :func:`~stitchmesh.model.build_model`.

    Parameters
    ----------
    quiet : bool
        The global ``--quiet`` flag: no bars at all.
    stream : file, optional
        Where bars go, default ``sys.stderr``; bars are off unless it is a terminal.
    """
    stream = sys.stderr if stream is None else stream
    if not enabled(quiet, stream):
        return silent

    def progress(desc: str, total: int | None = None, unit: str = "subarea"):
        return _bar(desc, total, stream, unit)

    return progress


# The choices and defaults of options, written out so that ``--help`` imports no numpy or
# scipy; tests check that they are the library's.
SOLVERS = ("auto", "banded", "sparse", "pardiso", "amg")
"""``stitchmesh.fem.solvers.SOLVERS``."""

RENUMBER_METHODS = ("paper", "frontal")
"""``stitchmesh.frontal.METHODS``."""

MAX_STUDY_NODES = 250_000
"""``stitchmesh.fem.convergence.MAX_NODES``."""


def check_output_file(path: Path, formats, expected: str, inputs) -> None:
    """Check an output path before the work: its extension is one of `formats` (else an
    :class:`~stitchmesh.errors.OutputPathError` saying `expected`), and it is no input, is
    writable and has a name that fits (:func:`stitchmesh.files.check_outputs`)."""
    from ..files import check_outputs

    if path.suffix.lower() not in formats:
        raise OutputPathError(f"{expected}, got the extension {path.suffix or '(none)'!r}",
                              field="-o", value=str(path), file=str(path))
    check_outputs({"-o": path}, inputs=list(inputs))


def check_mesh_output(path: Path, what: str = "-o") -> None:
    """Raise :class:`~stitchmesh.errors.OutputPathError` unless `path`'s extension names a
    format :mod:`stitchmesh.formats` writes."""
    from ..formats import EXTENSIONS

    if path.suffix.lower() not in EXTENSIONS:
        raise OutputPathError(f"unknown mesh file extension "
                              f"{path.suffix!r}; expected one of {', '.join(EXTENSIONS)}",
                              field=what, value=str(path), file=str(path))


def add_format_options(parser, files: bool = True) -> None:
    """The options of the Abaqus/CalculiX writer (``--element-type``, ``--plane``) and,
    with `files`, of the Gmsh and XDMF writers (:func:`add_file_options`)."""
    group = parser.add_argument_group("Abaqus/CalculiX output (.inp)")
    group.add_argument("--element-type", metavar="NAME",
                       help="Abaqus element name, e.g. CPE4, CPS8R, C3D8R, C3D20R (default: "
                            "CPS4/CPS8 in 2D, S4/S8R for quads in 3D, C3D8, C3D20)")
    group.add_argument("--plane", choices=("stress", "strain"),
                       help="2D plane element: stress (CPS4/CPS8, the default) or strain "
                            "(CPE4/CPE8)")
    if files:
        add_file_options(parser)


def add_file_options(parser, versions=("gmsh41", "gmsh22"), ascii: bool = True,
                     hdf5: bool = True) -> None:
    """The options of the Gmsh and XDMF writers: ``--format``, ``--ascii``, ``--hdf5``."""
    group = parser.add_argument_group("Gmsh and XDMF output (.msh, .xdmf)")
    if len(versions) > 1:
        group.add_argument("--format", choices=versions, dest="msh_format",
                           help="the .msh version: gmsh41 (MSH 4.1, the default) or gmsh22 "
                                "(MSH 2.2, for readers of nothing newer)")
    if ascii:
        group.add_argument("--ascii", action="store_true",
                           help="write a .msh file as text instead of binary")
    if hdf5:
        group.add_argument("--hdf5", action="store_true",
                           help="write a .xdmf file's heavy data as HDF5 to a .h5 file beside "
                                "it (extra stitchmesh[xdmf])")


def file_options(args, output: Path) -> dict:
    """The writer options of ``--format``, ``--ascii`` and ``--hdf5`` for `output`;
    ``OutputPathError`` if one does not apply to its format."""
    suffix = output.suffix.lower()
    flags = [("--format", getattr(args, "msh_format", None) is not None, (".msh",)),
             ("--ascii", getattr(args, "ascii", False), (".msh",)),
             ("--hdf5", getattr(args, "hdf5", False), (".xdmf", ".xmf"))]
    for flag, given, suffixes in flags:
        if given and suffix not in suffixes:
            kind = "Gmsh files (.msh)" if suffixes == (".msh",) else "XDMF files (.xdmf, .xmf)"
            raise OutputPathError(f"{flag} applies to {kind} only, not to {str(output)!r}",
                                  file=str(output), field=flag)
    options = {}
    if getattr(args, "msh_format", None) is not None:
        options["file_format"] = args.msh_format
    if getattr(args, "ascii", False):
        options["binary"] = False
    if getattr(args, "hdf5", False):
        options["data_format"] = "HDF"
    return options


def format_options(args, output: Path) -> dict:
    """The writer options of `args` for `output` (Abaqus element, Gmsh version and
    encoding, XDMF heavy data); ``OutputPathError`` if one does not apply to its format."""
    from ..formats import EXTENSIONS

    options = {k: v for k, v in (("element_type", args.element_type), ("plane", args.plane))
               if v is not None}
    if options and EXTENSIONS.get(output.suffix.lower()) != "abaqus":
        flag = "--" + next(iter(options)).replace("_", "-")
        raise OutputPathError(f"{flag} applies to Abaqus files (.inp) only, not to "
                              f"{str(output)!r}", file=str(output), field=flag)
    options.update(file_options(args, output))
    return options


def heavy_data_path(options: dict, output: Path) -> Path | None:
    """The ``.h5`` file written beside `output` with ``--hdf5`` (None without)."""
    return output.with_suffix(".h5") if options.get("data_format") == "HDF" else None


def require_output_packages(options: dict, output: Path) -> None:
    """``MissingPackageError`` if writing `output` with `options` needs a package that
    is not installed (h5py for ``--hdf5``; inline XDMF needs none)."""
    if heavy_data_path(options, output) is not None:
        require("h5py", "writing .xdmf with --hdf5")


def add_set_option(parser) -> None:
    """``--set NAME=VALUE`` (repeatable): new values of the model's ``[parameters]``."""
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        dest="parameters",
                        help="give a parameter of the model's [parameters] a new value "
                             "(a number or an expression); repeatable")


def add_order_options(parser) -> None:
    """``--order 1|2`` and ``--serendipity``: the element order of every subarea."""
    parser.add_argument("--order", type=int, choices=(1, 2), default=None,
                        help="element order of every subarea: 1 linear, 2 quadratic "
                             "(overrides [model] order and the subareas' own)")
    parser.add_argument("--serendipity", action="store_true",
                        help="with --order 2: cells without centre nodes (quad8, "
                             "hexahedron20)")


def order_options(args) -> dict:
    """``{"order": ..., "serendipity": ...}`` for ``build_model`` from ``--order`` and
    ``--serendipity`` (a ParameterError: ``--serendipity`` without ``--order 2``)."""
    if args.serendipity and args.order != 2:
        raise ParameterError("needs --order 2 (cells without centre nodes are quadratic)",
                             field="--serendipity")
    return {"order": args.order, "serendipity": True if args.serendipity else None}


def parameter_overrides(items) -> dict[str, str]:
    """``{NAME: VALUE}`` from the ``NAME=VALUE`` strings of ``--set``."""
    overrides = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"expected NAME=VALUE (e.g. hole_d=0.5), got {item!r}",
                             field="--set", value=item)
        overrides[name.strip()] = value.strip()
    return overrides


def json_text(data) -> str:
    """`data` as JSON text on one line with a final newline (json's C encoder; an indent
    would run its pure-Python one, seconds for the steps of a large build); NaN and
    infinity are refused (they are not JSON)."""
    return json.dumps(data, allow_nan=False) + "\n"


def print_warnings(command: str, messages) -> None:
    """One line on stderr per warning."""
    for message in messages:
        print(f"stitchmesh {command}: warning: {message}", file=sys.stderr)


def library_warnings(caught) -> list[str]:
    """The messages of the user-facing warnings among `caught` (no deprecations)."""
    return [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def read_mesh(path: Path):
    """Read a mesh file of any format meshio reads (:func:`stitchmesh.io.read`), refused
    when its elements are too small to stitch or measure
    (:func:`stitchmesh.model.scales.check_mesh_scale`)."""
    from ..formats import read
    from ..model.scales import check_mesh_scale

    return check_mesh_scale(read(Path(path)), path)
