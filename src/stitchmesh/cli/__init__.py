"""The ``stitchmesh`` command line: one module per subcommand.

Each subcommand module defines ``add_parser(subparsers)`` (registering its
``argparse`` parser, with ``run`` as the ``func`` default) and
``run(args) -> int``. Only the module of the subcommand that runs is imported, and
the modules import numpy, scipy, meshio and the library in ``run``, not at the top, so
that ``stitchmesh --help`` and a subcommand's ``--help`` start fast. :func:`main` turns
what goes wrong into one line on stderr and an exit status:

========================================  ======  ==================================
what                                      status  line
========================================  ======  ==================================
bad input (:class:`~stitchmesh.errors.     2       ``stitchmesh CMD: error: ...``
InputError`, a missing or unreadable
input file)
SIGINT (Ctrl-C), SIGTERM, SIGHUP          130,    ``stitchmesh CMD: interrupted
                                          143,    (SIGTERM)``
                                          129
stdout closed early (``| head``)          141     none
anything else (a bug)                     1       ``stitchmesh CMD: internal error:
                                                  ...``
========================================  ======  ==================================

Python warnings of a successful command are printed as ``stitchmesh CMD:
warning: ...`` lines; a failed command prints its error line only.
``--debug`` shows the traceback instead. Whatever ends the command, the
temporary files of unfinished writes are removed (:mod:`stitchmesh.files`),
so nothing partial is left on disk.
"""

from __future__ import annotations

import gc
import importlib
import os
import signal
import sys
import warnings
from contextlib import contextmanager

from .. import __version__
from ..errors import InputError
from .common import ArgumentParser

SUBCOMMANDS = ("build", "stitch", "renumber", "info", "schema", "solve", "converge", "demo",
               "plot", "partition", "sweep")
"""Names of the subcommand modules, in the order ``--help`` lists them."""

EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1
EXIT_BROKEN_PIPE = 128 + 13
_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")

_BAD_INPUT_OS_ERRORS = (FileNotFoundError, IsADirectoryError, NotADirectoryError,
                        PermissionError)


class Interrupted(BaseException):
    """A signal (SIGINT, SIGTERM, SIGHUP) that ends the command.

    Attributes
    ----------
    signum : int
        The signal's number; the exit status is ``128 + signum``.
    """

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name


def _interrupt(signum, frame):
    # Further signals are ignored while the cleanup of the first one runs.
    for name in _SIGNALS:
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_IGN)
    raise Interrupted(signum)


@contextmanager
def _signals_raise():
    """SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` in the block (main thread only)."""
    previous = {}
    try:
        for name in _SIGNALS:
            if hasattr(signal, name):
                number = getattr(signal, name)
                previous[number] = signal.signal(number, _interrupt)
    except ValueError:  # not the main thread: leave the handlers alone
        pass
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def build_parser(command: str | None = None) -> ArgumentParser:
    """The top-level parser with every subcommand registered, or only `command`'s.

    With a `command` of :data:`SUBCOMMANDS`, only that subcommand's module is imported and
    registered, so that running one subcommand does not import the others; any other value
    registers them all (what ``stitchmesh --help`` lists and a misspelt name is checked
    against).
    """
    parser = ArgumentParser(
        prog="stitchmesh",
        description="Finite element meshes of multiply-connected bodies by stitching subareas.",
    )
    parser.add_argument("--version", action="version", version=f"stitchmesh {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                       parser_class=ArgumentParser)
    for name in (command,) if command in SUBCOMMANDS else SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(subparsers)
    return parser


def _quiet_stdout() -> None:
    """Point stdout at the null device, so that the interpreter's last flush is quiet."""
    try:
        descriptor = os.open(os.devnull, os.O_WRONLY)
        os.dup2(descriptor, sys.stdout.fileno())
        os.close(descriptor)
    except (OSError, ValueError, AttributeError):  # stdout is not a real file (tests)
        pass


GLOBAL_OPTIONS = ("--debug", "-q", "--quiet")
"""Options of the command itself, accepted anywhere on the command line."""


def global_options_first(argv: list[str]) -> list[str]:
    """`argv` with the :data:`GLOBAL_OPTIONS` moved before the subcommand (up to ``--``)."""
    argv = list(argv)
    end = argv.index("--") if "--" in argv else len(argv)
    found = [a for a in argv[:end] if a in GLOBAL_OPTIONS]
    return found + [a for a in argv[:end] if a not in GLOBAL_OPTIONS] + argv[end:]


def requested_command(argv: list[str]) -> str | None:
    """The subcommand `argv` names (its first word after the :data:`GLOBAL_OPTIONS`), or
    None."""
    for word in argv:
        if word not in GLOBAL_OPTIONS:
            return None if word.startswith("-") else word
    return None


def main(argv: list[str] | None = None) -> int:
    """Run the command line with `argv` (default ``sys.argv[1:]``); return the exit status.

    Run as the command (`argv` None), the process ends when the command has ended, its
    output flushed, without the interpreter's shutdown (tearing down numpy, scipy and the
    last objects took 0.15-0.25 s of a small build)."""
    status = _main(argv)
    if argv is None:
        _flush_and_exit(status)
    return status


def _main(argv: list[str] | None) -> int:
    from ..files import remove_temporaries

    as_command = argv is None  # run as the stitchmesh command, not main([...]) in a program
    argv = global_options_first(sys.argv[1:] if argv is None else argv)
    parser = build_parser(requested_command(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    command = f"stitchmesh {args.command}"

    def say(line: str) -> None:
        try:
            print(f"{command}: {line}", file=sys.stderr, flush=True)
        except (OSError, ValueError):  # pragma: no cover - stderr closed too
            pass

    try:
        with _signals_raise(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            try:
                if as_command:
                    _import_uncollected(getattr(sys.modules[args.func.__module__], "IMPORTS",
                                                ()))
                status = int(args.func(args) or 0)
                sys.stdout.flush()
            finally:
                remove_temporaries()
        for line in _warning_lines(caught):  # only on success: an error is one line
            say(f"warning: {line}")
        return status
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except (KeyboardInterrupt, Interrupted) as stop:
        number = getattr(stop, "signum", signal.SIGINT)
        remove_temporaries()  # again, in case the signal came during the first removal
        if args.debug:
            raise
        say(f"interrupted ({signal.Signals(number).name})")
        if as_command:
            # the command: end the process here, output flushed. A solver may still be
            # computing on a worker thread (stitchmesh.fem.solvers), and the interpreter's
            # shutdown after a SIGTERM failed flushing stdout (exit status 120)
            _flush_and_exit(128 + int(number))
        return 128 + int(number)
    except (InputError, *_BAD_INPUT_OS_ERRORS) as error:
        if args.debug:
            raise
        say(f"error: {_one_line(error)}")
        return EXIT_BAD_INPUT
    except MemoryError as error:
        if args.debug:
            raise
        say(f"error: out of memory{': ' + _one_line(error) if str(error) else ''} (the job "
            "is too large for this machine)")
        return EXIT_FAILURE
    except Exception as error:  # the CLI's last line of defence
        if args.debug:
            raise
        say(f"internal error: {type(error).__name__}: {_one_line(error)} "
            "(run with --debug for the traceback)")
        return EXIT_FAILURE


def _import_uncollected(names) -> None:
    """Import the modules `names` (what a command's ``run`` imports: numpy, scipy, the
    library) with the cyclic garbage collector off, then keep every object made so far out
    of its later passes (:func:`gc.freeze`) and turn it back on. Imports make next to no
    garbage, and the collector would otherwise walk their objects again at each full pass
    (50-60 ms of CPU of a small build). The command line only: a program calling
    ``main([...])`` keeps its collector as it is."""
    if not names:
        return
    gc.disable()
    try:
        for name in names:
            importlib.import_module(name)
    finally:
        gc.freeze()
        gc.enable()


def _flush_and_exit(status: int) -> None:
    """Flush stdout and stderr and end the process with `status`, skipping the
    interpreter's shutdown (the command line only, never a library call)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # nothing more can be said: the status says it
            pass
    os._exit(status)


def _warning_lines(caught) -> list[str]:
    """The user-facing warnings (library warnings, numerical ones) not yet printed, one line
    each, without repetitions."""
    lines = []
    for warning in caught:
        if issubclass(warning.category, UserWarning | RuntimeWarning):
            line = " ".join(str(warning.message).split())
            if line not in lines:
                lines.append(line)
    return lines


def _one_line(error: BaseException) -> str:
    """The message of `error` on one line."""
    text = str(error)
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        text = f"{error.filename!s}: {error.strerror}"
    return " ".join(text.split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
