"""The ``[parameters]`` of a model file: named numbers and expressions for its numeric fields.

::

    [parameters]
    hole_d = 1.2
    radius = "hole_d / 2"          # an expression (a string) of other parameters
    n = 6

    [[subarea]]
    shape = "notched_rectangle"
    notch_radii = ["radius", "radius"]
    divisions = ["n", "n", "n - 2"]

A parameter is a number or an expression of :mod:`stitchmesh.model.expressions`
naming other parameters in any order (a cycle is an error naming it). In
every numeric field of the model (shape parameters, transforms, set boxes,
``[model]`` options, the numbers of ``[material]``, ``[[support]]`` and
``[[load]]``) a string is such an expression, also inside arrays. An
expression in an integer field (divisions) must give a whole number.
The values then go through the same checks as numbers written out.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from .expressions import ExpressionError, parse_expression, resolve_parameters

__all__ = ["NUMERIC_KINDS", "read_parameters", "substitute", "substitute_problem"]

NUMERIC_KINDS = frozenset({"number", "integer", "numbers", "integers", "number|numbers",
                           "integer|integers", "points", "axis", "edges"})
"""The field kinds (:class:`~stitchmesh.model.Param`) whose strings are expressions;
the string of an ``axis`` is its name (``"x"``), its array items are expressions."""

Fail = Callable[..., None]

_LARGEST_INTEGER = 2**63 - 1  # TOML's integers are 64-bit


def read_parameters(table, overrides: Mapping[str, object] | None, fail: Fail
                    ) -> dict[str, float]:
    """The values of the ``[parameters]`` table, with `overrides` in place of file values.

    Parameters
    ----------
    table : object
        The parsed ``parameters`` value of the file (a dict when well formed).
    overrides : mapping of str to (number or str), optional
        New definitions of parameters the file has (numbers or expressions).
    fail : callable
        ``fail(field, detail, subject=None)`` raises the model's error.
    """
    if not isinstance(table, dict):
        fail("parameters", f"expected a table of name = number or \"expression\", got "
                           f"{table!r}")
    definitions = dict(table)
    for name, value in (overrides or {}).items():
        if name not in definitions:
            have = ", ".join(definitions) or "none"
            fail(f"parameters.{name}", f"no parameter {name!r} to set in this model "
                                       f"(it has: {have})", f"parameter override {name!r}")
        definitions[name] = value
    try:
        return resolve_parameters(definitions)
    except ExpressionError as error:
        name = error.field
        involved = [n for n in (name, *getattr(error, "cycle", ())) if n in (overrides or {})]
        fail(f"parameters.{name}", error.detail,
             f"parameter override {involved[0]!r}" if involved else None)


def substitute(value, kind: str, parameters: Mapping[str, float], field: str, fail: Fail):
    """`value` with each expression (string) in a numeric place replaced by its value.

    Parameters
    ----------
    value : object
        A field's parsed TOML value.
    kind : str
        The field's kind; values of other kinds than :data:`NUMERIC_KINDS`
        are returned unchanged.
    parameters : mapping of str to float
    field : str
        The field, for errors.
    fail : callable
        ``fail(field, detail)`` raises the model's error.

    Returns
    -------
    object
        A number for a string, integers for an integer kind (a whole-number
        result), arrays rebuilt; anything else as it was, for the usual checks.
    """
    if kind not in NUMERIC_KINDS or (kind == "axis" and isinstance(value, str)):
        return value
    integer = kind.startswith("integer")

    def one(item):
        if isinstance(item, list):
            return [one(v) for v in item]
        if isinstance(item, dict) and kind == "edges":  # {"a-b": {curve: points}}
            return {key: one(v) for key, v in item.items()}
        if not isinstance(item, str):
            return item
        try:
            number = parse_expression(item).evaluate(parameters)
        except ExpressionError as error:
            fail(field, error.detail)
        if not integer:
            return number
        if not number.is_integer():
            fail(field, f"expected an integer, got {item!r} = {number:.6g}")
        if abs(number) > _LARGEST_INTEGER:
            fail(field, f"expected an integer of at most 64 bits (as TOML's), got {item!r} = "
                        f"{number:.6g}")
        return int(number)

    return one(value)


# numeric fields of the finite element tables (stitchmesh.fem.modelfile reads them)
_PROBLEM_NUMBERS = {"material": None, "support": ("value",), "load": ("value",)}
_PROBLEM_STRINGS = {"material": ("plane",)}


def substitute_problem(reserved: Mapping[str, object], parameters: Mapping[str, float],
                       fail: Fail) -> dict:
    """The ``material``, ``support`` and ``load`` tables with their expressions evaluated.

    In ``[material]`` every key but ``plane`` is a number; in ``[[support]]``
    and ``[[load]]`` the ``value``. Tables of another structure are returned
    as they are, for :mod:`stitchmesh.fem.modelfile` to report.
    """
    out = {}
    for name, raw in reserved.items():
        tables = [raw] if isinstance(raw, dict) else raw
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            out[name] = raw
            continue
        keys = _PROBLEM_NUMBERS[name]
        new = []
        for k, table in enumerate(tables, start=1):
            where = name if isinstance(raw, dict) else f"{name}[{k}]"
            new.append({key: (substitute(value, "number|numbers", parameters,
                                         f"{where}.{key}", fail)
                              if (keys is None and key not in _PROBLEM_STRINGS.get(name, ()))
                              or (keys is not None and key in keys) else value)
                        for key, value in table.items()})
        out[name] = new[0] if isinstance(raw, dict) else new
    return out
