"""Paths named by a model file stay inside the model file's folder.

A model file may come from someone else. The files it names (its ``output``,
and any file it asks to read) are resolved against the folder that holds it,
and must stay there: an absolute path, a ``..`` that climbs out, or a symbolic
link (of the file or of a folder on the way) that leads out is refused, naming
the field. A path the user gives on the command line is the user's own choice
and does not pass through here.
"""

from __future__ import annotations

import os
from pathlib import Path, PurePosixPath, PureWindowsPath

from ..errors import UnsafePathError

__all__ = ["UnsafePathError", "resolve_inside"]


def resolve_inside(directory, value: str, field: str) -> Path:
    """The path `value` of a model file, joined to the file's `directory`.

    Parameters
    ----------
    directory : str or os.PathLike
        The folder of the model file.
    value : str
        The path as written in the file (relative, ``/``-separated).
    field : str
        The field, for errors.

    Returns
    -------
    pathlib.Path
        ``directory / value``, as joined (not resolved), so that messages show
        what the file asked for.

    Raises
    ------
    UnsafePathError
        If `value` is absolute (or has a drive), climbs out of `directory`
        with ``..``, leads out through a symbolic link, or holds a NUL
        character.
    """
    base = Path(os.fspath(directory))
    root = base.resolve()
    if "\0" in value:
        raise UnsafePathError(field, value, root, "holds a NUL character")
    if PurePosixPath(value).is_absolute() or PureWindowsPath(value).drive or \
            PureWindowsPath(value).is_absolute():
        raise UnsafePathError(field, value, root, "is an absolute path")
    depth = 0
    for part in PurePosixPath(value.replace("\\", "/")).parts:
        depth += -1 if part == ".." else 0 if part == "." else 1
        if depth < 0:
            raise UnsafePathError(field, value, root, "climbs out of the folder with '..'")
    path = base / value
    target = path.resolve()
    if target != root and root not in target.parents:
        raise UnsafePathError(field, value, root,
                              "leads out of the folder through a symbolic link", target)
    return path
