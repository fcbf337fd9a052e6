"""The result table of a sweep: by column (:func:`table_columns`), as CSV or Parquet."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ParameterError
from ..files import atomic_output
from ..optional import require

if TYPE_CHECKING:
    from .run import SweepResult

TABLE_FORMATS = {".csv": "csv", ".parquet": "parquet"}
"""Result table extensions and their formats (Parquet needs pyarrow)."""


def table_columns(result: SweepResult) -> dict[str, list]:
    """The result table by column: ``index``, the varied parameters, ``status``, the
    quantities, ``error_class``, ``error``, ``error_field``, ``error_value``,
    ``seconds``, ``cpu_seconds``, ``worker``, ``cached``, ``key``; None where a value is
    missing."""
    plan = result.plan
    names = ["index", *plan.names, "status", *plan.settings.quantities]
    columns: dict[str, list] = {name: [row[name] for row in result.rows] for name in names}
    errors = [row["error"] or {} for row in result.rows]
    columns["error_class"] = [e.get("class") for e in errors]
    columns["error"] = [e.get("message") for e in errors]
    columns["error_field"] = [e.get("field") for e in errors]
    columns["error_value"] = [e.get("value") for e in errors]
    for name in ("seconds", "cpu_seconds", "worker", "cached", "key"):
        columns[name] = [row[name] for row in result.rows]
    return columns


def require_pyarrow():
    """The ``pyarrow.parquet`` module, or a :class:`~stitchmesh.errors.MissingPackageError`
    saying how to install it."""
    return require("pyarrow.parquet", "writing Parquet")


def write_table(result: SweepResult, path) -> Path:
    """Write the result table (:func:`table_columns`) to a ``.csv`` or ``.parquet`` file,
    atomically. Parquet needs pyarrow; its columns are typed, with nulls."""
    path = Path(os.fspath(path))
    kind = TABLE_FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ParameterError(f"expected a table file ending in {', '.join(TABLE_FORMATS)}, "
                             f"got {str(path)!r}", field="output", value=str(path))
    columns = table_columns(result)
    if kind == "parquet":
        parquet = require_pyarrow()
        import pyarrow

        table = pyarrow.table({name: pyarrow.array(values) for name, values in columns.items()})
        with atomic_output(path) as out:
            parquet.write_table(table, out.temp)
        return path
    with atomic_output(path) as out, open(out.temp, "w", encoding="utf-8", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for values in zip(*columns.values(), strict=True):
            writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v
                             for v in values])
    return path
