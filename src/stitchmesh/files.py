"""Atomic file output: a file is either its old self or complete, never half-written.

Everything stitchmesh writes (meshes, reports, patterns, results, pictures) goes
through :func:`atomic_output`: the data is written to a temporary file in the
target's directory, flushed to disk, and moved over the target with
:func:`os.replace`. If anything fails (an exception, or a signal that the
command line turns into one), the temporary files are removed and an existing
target is untouched. A replaced file keeps its permission bits; a new one gets
the usual ``0666`` less the umask.

Several outputs of one command are written all or none inside
:func:`output_transaction`: each :func:`atomic_output` then keeps its finished
temporary file, and the targets are replaced together when the transaction
ends; if one replacement fails, the targets already replaced get their old
contents back. :func:`check_outputs` checks every output path before any work
starts: its directory exists and is writable, it is not a directory, not an
input and not another output, and its name fits the file-name limit.
"""

from __future__ import annotations

import contextvars
import os
import secrets
import shutil
import stat
from collections.abc import Iterable, Mapping
from contextlib import contextmanager
from pathlib import Path

from .errors import OutputPathError

__all__ = [
    "AtomicOutput",
    "atomic_output",
    "check_outputs",
    "output_transaction",
    "remove_temporaries",
    "write_text",
]

_TOKEN_BYTES = 6
_SUFFIX = ".tmp"
_DEFAULT_NAME_MAX = 255

_live: set[Path] = set()
"""Temporary files that exist now; :func:`remove_temporaries` removes them."""

_transaction: contextvars.ContextVar[_Transaction | None] = contextvars.ContextVar(
    "stitchmesh_output_transaction", default=None)


def _directory(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def name_max(directory) -> int:
    """The longest file name, in bytes, that `directory`'s file system allows."""
    try:
        return int(os.pathconf(directory, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return _DEFAULT_NAME_MAX


def _temp_path(path: Path, limit: int) -> Path:
    """A hidden name beside `path` that fits in `limit` bytes: ``.NAME.HEX.tmp``.

    A long NAME is shortened (by whole characters) so that the temporary name
    fits wherever the target's name fits.
    """
    tail = f".{secrets.token_hex(_TOKEN_BYTES)}{_SUFFIX}"
    room = limit - 1 - len(tail)
    name = path.name
    while len(os.fsencode(name)) > room:
        name = name[:-1]
    return _directory(path) / f".{name}{tail}"


def _new_temp(path: Path) -> Path:
    limit = name_max(_directory(path))
    while True:
        temp = _temp_path(path, limit)
        try:  # 0o666 so that the umask applies, as for an ordinary new file
            os.close(os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:  # pragma: no cover - a 48-bit collision
            continue
        except OSError as error:  # name the target, not the hidden temporary file
            raise OutputPathError(f"cannot write it: {error.strerror or error} (in the "
                                  f"directory {str(_directory(path))!r})", file=str(path),
                                  value=str(path)) from None
        _live.add(temp)
        return temp


def _unlink(temp: Path) -> None:
    try:
        temp.unlink(missing_ok=True)
    except OSError:  # pragma: no cover - the directory vanished or became read-only
        pass
    _live.discard(temp)


def remove_temporaries() -> None:
    """Remove every temporary file of an unfinished write (the command line's last step)."""
    for temp in list(_live):
        _unlink(temp)


def _flush(temp: Path, target: Path) -> None:
    """Give `temp` the permission bits of an existing `target` and flush it to disk."""
    if target.exists():
        os.chmod(temp, stat.S_IMODE(target.stat().st_mode))
    descriptor = os.open(temp, os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


class AtomicOutput:
    """The temporary files of one atomic write; use through :func:`atomic_output`.

    Attributes
    ----------
    path : pathlib.Path
        The target.
    temp : pathlib.Path
        The first temporary file, created empty beside the target.
    final : pathlib.Path
        The temporary file that replaces the target on success (default
        `temp`; set it when the data ends up in another one from `new_temp`).
    """

    def __init__(self, path):
        self.path = Path(os.fspath(path))
        directory = _directory(self.path)
        if not directory.is_dir():
            raise OutputPathError(f"the directory {str(directory)!r} does not exist",
                                  file=self.path, value=str(self.path))
        if self.path.is_dir():
            raise OutputPathError("is a directory", file=self.path, value=str(self.path))
        self._temps: list[Path] = []
        self.temp = self.new_temp()
        self.final = self.temp

    def new_temp(self) -> Path:
        """Another empty temporary file beside the target, removed unless it becomes final."""
        temp = _new_temp(self.path)
        self._temps.append(temp)
        return temp

    def __enter__(self) -> AtomicOutput:
        return self

    def __exit__(self, kind, error, traceback) -> None:
        kept = None
        try:
            if kind is None:
                _flush(self.final, self.path)
                transaction = _transaction.get()
                if transaction is None:
                    try:
                        os.replace(self.final, self.path)
                    except OSError as error:  # name the target, not the temporary file
                        raise OutputPathError(f"cannot replace it: {error.strerror or error}",
                                              file=str(self.path),
                                              value=str(self.path)) from None
                    _live.discard(self.final)
                else:
                    transaction.stage(self.final, self.path)
                kept = self.final
        finally:
            for temp in self._temps:
                if temp != kept:
                    _unlink(temp)


def atomic_output(path) -> AtomicOutput:
    """A context manager whose ``temp`` file replaces `path` when the block succeeds.

    Inside :func:`output_transaction` the replacement waits for the end of the
    transaction.

    Raises
    ------
    OutputPathError
        If the directory of `path` does not exist or `path` is a directory.

    Examples
    --------
    >>> with atomic_output("report.json") as out:          # doctest: +SKIP
    ...     out.temp.write_text("{}")
    """
    return AtomicOutput(path)


def write_text(path, text: str) -> None:
    """Write `text` (UTF-8) to `path` atomically."""
    with atomic_output(path) as out:
        out.temp.write_text(text, encoding="utf-8")


class _Transaction:
    """Finished temporary files waiting to replace their targets, all or none."""

    def __init__(self):
        self.staged: list[tuple[Path, Path]] = []

    def stage(self, temp: Path, target: Path) -> None:
        for index, (old, staged_target) in enumerate(self.staged):
            if staged_target == target:  # written twice: the last write wins
                _unlink(old)
                del self.staged[index]
                break
        self.staged.append((temp, target))

    def discard(self) -> None:
        for temp, _ in self.staged:
            _unlink(temp)
        self.staged.clear()

    def commit(self) -> None:
        done: list[tuple[Path, Path | None]] = []
        try:
            for temp, target in self.staged:
                backup = None
                if target.is_file():
                    backup = _new_temp(target)
                    try:
                        _copy_or_link(target, backup)
                    except OSError:
                        _unlink(backup)
                        raise
                os.replace(temp, target)
                _live.discard(temp)
                done.append((target, backup))
        except BaseException:
            for target, backup in reversed(done):
                try:
                    if backup is None:
                        target.unlink(missing_ok=True)
                    else:
                        os.replace(backup, target)
                        _live.discard(backup)
                except OSError:  # pragma: no cover - nothing more can be done
                    pass
            raise
        finally:
            for _, backup in done:
                if backup is not None:
                    _unlink(backup)
            self.discard()


def _copy_or_link(target: Path, backup: Path) -> None:
    """Make `backup` a copy of `target` (a hard link where the file system allows)."""
    backup.unlink()
    try:
        os.link(target, backup)
    except OSError:
        shutil.copy2(target, backup)
    _live.add(backup)


@contextmanager
def output_transaction():
    """Write every :func:`atomic_output` of the block together at its end, or none of them.

    Nested transactions join the outer one.

    Examples
    --------
    >>> with output_transaction():                          # doctest: +SKIP
    ...     write(mesh, "out.vtu")
    ...     write_text("report.json", "{}")
    """
    if _transaction.get() is not None:
        yield
        return
    transaction = _Transaction()
    token = _transaction.set(transaction)
    try:
        yield
    except BaseException:
        _transaction.reset(token)
        transaction.discard()
        raise
    _transaction.reset(token)
    transaction.commit()


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(outputs: Mapping[str, object], inputs: Iterable = ()) -> dict[str, Path]:
    """Check output paths before any work, so that a bad one fails fast.

    Parameters
    ----------
    outputs : mapping of str to path or None
        The outputs, keyed by what names them for the user (``"-o"``,
        ``"--report"``); None values are skipped.
    inputs : iterable of path
        Files the command reads: no output may be one of them.

    Returns
    -------
    dict of str to pathlib.Path
        The outputs that are not None.

    Raises
    ------
    OutputPathError
        If an output's directory does not exist or is not writable, the output
        is a directory or another non-regular file, its name is longer than
        the file system allows, or it is an input or another output.
    """
    checked: dict[str, Path] = {}
    sources = [Path(os.fspath(p)) for p in inputs]
    for label, value in outputs.items():
        if value is None:
            continue
        path = Path(os.fspath(value))

        def fail(detail, label=label, path=path):
            raise OutputPathError(detail, file=path, field=label, value=str(path))

        directory = _directory(path)
        if not directory.is_dir():
            fail(f"the directory {str(directory)!r} does not exist")
        length, limit = len(os.fsencode(path.name)), name_max(directory)
        if length > limit:
            fail(f"the file name is {length} bytes long, the file system allows {limit}")
        if not path.name or path.is_dir():
            fail("is a directory")
        if not os.access(directory, os.W_OK | os.X_OK):
            fail(f"the directory {str(directory)!r} is not writable")
        if path.exists() and not path.is_file():
            fail("exists and is not a regular file")
        for source in sources:
            if _same_file(path, source):
                fail(f"is an input of this command ({str(source)!r}); writing it would "
                     "replace it")
        for other_label, other in checked.items():
            if _same_file(path, other):
                fail(f"is also the output {other_label} {str(other)!r}")
        checked[label] = path
    return checked
