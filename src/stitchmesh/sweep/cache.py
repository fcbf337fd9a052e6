"""The cache of a sweep: one JSON file per variant, named by the SHA-256 of what decides its
result (:func:`variant_key`), written atomically by the calling side."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import OutputPathError
from ..files import write_text
from .variant import VariantSettings

CACHE_FORMAT = 1
"""Version of the cache files' content; part of every key."""

# -- the key --------------------------------------------------------------------------
_UNHASHED_MODEL_FIELDS = ("source", "output", "description", "parameters", "_locator")


def _plain(value):
    """`value` as JSON-ready data that says exactly what it is (floats by their repr)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"@": type(value).__name__,
                **{f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float):
        return {"float": repr(value)}
    if value is None or isinstance(value, bool | int | str):
        return value
    return {type(value).__name__: str(value)}


def variant_key(model, settings: VariantSettings) -> str:
    """The SHA-256 (hex) naming a variant's cache file: the resolved model (not its file
    name, description, output or parameter values), `settings` and the version."""
    from .. import __version__

    plain = _plain(model)
    for name in _UNHASHED_MODEL_FIELDS:
        plain.pop(name, None)
    data = {"format": CACHE_FORMAT, "version": __version__, "model": plain,
            "settings": _plain(settings)}
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_cache(path, field: str = "cache") -> Path:
    """`path`, checked to be a directory that exists or can be made (it is made by the
    first cache write, so that a sweep that fails at once leaves nothing behind)."""
    def fail(detail):
        raise OutputPathError(detail, field=field, file=path, value=str(path))

    path = Path(os.fspath(path))
    if path.exists() and not path.is_dir():
        fail("exists and is not a directory")
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not existing.is_dir():
        fail(f"{str(existing)!r} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        fail(f"the directory {str(existing)!r} is not writable")
    return path



def read_cached(cache: Path | None, key: str | None, quantities) -> dict | None:
    """The cached record of `key` holding `quantities`, or None (no cache, no file, a file
    that does not read or holds other quantities)."""
    if cache is None or key is None:
        return None
    try:
        record = json.loads((cache / f"{key}.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = (isinstance(record, dict) and record.get("key") == key
          and record.get("status") in ("ok", "failed")
          and isinstance(record.get("values"), dict)
          and (record["status"] == "failed" or set(quantities) <= set(record["values"])))
    return record if ok else None


def write_cached(cache: Path | None, key: str | None, record: dict) -> None:
    """Cache `record` as ``KEY.json`` (atomically), unless it is an error (those run again)."""
    if cache is None or key is None or record["status"] == "error":
        return
    cache.mkdir(parents=True, exist_ok=True)
    write_text(cache / f"{key}.json",
               json.dumps({**record, "key": key}, allow_nan=False, indent=1) + "\n")
