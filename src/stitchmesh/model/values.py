"""Type checks of TOML values, and how messages show values and suggest names."""

from __future__ import annotations

import difflib

from .spec import Param

__all__ = ["KIND_TEXT", "check_keys", "describe", "show", "suggest", "type_problem"]


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


KIND_TEXT = {
    "number": "a number",
    "integer": "an integer",
    "numbers": "an array of numbers",
    "integers": "an array of integers",
    "number|numbers": "a number or an array of numbers",
    "integer|integers": "an integer or an array of integers",
    "points": "an array of arrays of numbers",
    "axis": "'x', 'y', 'z' or an array of numbers",
    "edges": "a table of edges \"a-b\" = { arc = point }, { polyline = points } or "
             "{ spline = points }",
    "string": "a string",
    "boolean": "true or false",
    "section": "a table",
}


def _matches(value, kind: str) -> bool:
    if kind == "number":
        return _is_number(value)
    if kind == "integer":
        return _is_integer(value)
    if kind == "numbers":
        return isinstance(value, list) and all(_is_number(v) for v in value)
    if kind == "integers":
        return isinstance(value, list) and all(_is_integer(v) for v in value)
    if kind == "points":
        return isinstance(value, list) and all(_matches(v, "numbers") for v in value)
    if kind == "edges":
        return isinstance(value, dict) and all(
            isinstance(curve, dict) and all(_matches(v, "numbers") or _matches(v, "points")
                                            for v in curve.values())
            for curve in value.values())
    if kind == "axis":
        return isinstance(value, str) or _matches(value, "numbers")
    if kind == "string":
        return isinstance(value, str)
    if kind == "boolean":
        return isinstance(value, bool)
    return any(_matches(value, part) for part in kind.split("|"))


def type_problem(value, kind: str) -> str | None:
    if _matches(value, kind):
        return None
    return f"expected {KIND_TEXT[kind]}, got {show(value)}"


def _toml_type(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def show(value) -> str:
    """`value` as the message shows it: its repr, and its TOML type unless obvious."""
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    if isinstance(value, str | bool | dict):
        return f"{text} ({_toml_type(value)})"
    return text


def describe(param: Param) -> str:
    if param.count and param.kind in ("numbers", "integers"):
        return f"an array of {param.count} {param.kind}"
    if param.count and param.kind == "points":
        return f"an array of {param.count} points"
    return KIND_TEXT[param.kind]


def suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_keys(table, known, where: str, fail, what: str = "") -> None:
    """Fail at the first key of `table` not in `known`: ``<where>.<key>: unknown key<what>
    (did you mean ...?); expected one of <known>``."""
    for key in table:
        if key not in known:
            fail(f"{where}.{key}", f"unknown key{what}{suggest(key, known)}; expected one of "
                                   f"{', '.join(known)}")

