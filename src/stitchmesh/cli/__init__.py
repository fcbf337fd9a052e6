"""The ``stitchmesh`` command line: one module per subcommand.

Each subcommand module defines ``add_parser(subparsers)`` (registering its
``argparse`` parser, with ``run`` as the ``func`` default) and
``run(args) -> int``. Library errors are turned into one line on stderr: an
:class:`~stitchmesh.errors.InputError` (bad input) or a missing input file
exits with status 2, anything else (a bug) with status 1; ``--debug`` shows
the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..errors import InputError

SUBCOMMANDS = ("build", "stitch", "renumber", "info", "schema", "solve", "demo", "plot")
"""Names of the subcommand modules, in the order ``--help`` lists them."""

EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="stitchmesh",
        description="Finite element meshes of multiply-connected bodies by stitching subareas.",
    )
    parser.add_argument("--version", action="version", version=f"stitchmesh {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line with `argv` (default ``sys.argv[1:]``); return the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    try:
        return int(args.func(args) or 0)
    except (InputError, FileNotFoundError, IsADirectoryError) as error:
        if args.debug:
            raise
        print(f"stitchmesh {args.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as error:  # the CLI's last line of defence
        if args.debug:
            raise
        print(f"stitchmesh {args.command}: internal error: {type(error).__name__}: {error} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
