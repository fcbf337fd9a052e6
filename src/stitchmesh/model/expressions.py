"""Arithmetic expressions of model files: a small grammar evaluated to a float.

A model file's ``[parameters]`` and its numeric fields may hold expressions such
as ``"hole_d / 2"`` or ``"sqrt(a^2 + b^2)"``. They are read by a hand-written
tokenizer and a recursive-descent parser of this grammar, lowest precedence
first::

    sum     := product (("+" | "-") product)*
    product := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := atom (("^" | "**") unary)?          # right-associative
    atom    := number | name | name "(" sum ("," sum)* ")" | "(" sum ")"

so ``-2^2`` is ``-4``, ``2^3^2`` is ``2^9`` and ``2^-1`` is ``0.5``, as in
Python. Numbers are decimal (``3``, ``0.5``, ``.5``, ``1e-3``); names start
with an ASCII letter and go on with letters, digits and ``_``. The functions
are :data:`FUNCTIONS` and the constants :data:`CONSTANTS`; nothing else can be
named, and nothing is ever handed to Python's ``eval``, ``exec`` or
``compile``: the parser builds its own small tree of numbers, names, operators
and calls of the listed functions, and evaluates it with floats.

Limits: an expression has at most :data:`MAX_LENGTH` characters and nests at
most :data:`MAX_DEPTH` levels (parentheses, signs, powers, calls); every
intermediate result must be a finite float, so ``10^10^10`` is refused as too
large (float arithmetic finds that at once, it is never computed exactly).

Every error is an :class:`ExpressionError` (an input error) carrying the
expression, the 0-based position of the fault and the name of the parameter or
field the expression belongs to.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ..errors import (
    ExpressionError,
    ExpressionLimitError,
    ExpressionMathError,
    ExpressionSyntaxError,
    ParameterCycleError,
    UnknownNameError,
)

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "NAME",
    "Expression",
    "ExpressionError",
    "ExpressionLimitError",
    "ExpressionMathError",
    "ExpressionSyntaxError",
    "ParameterCycleError",
    "UnknownNameError",
    "evaluate",
    "parse_expression",
    "resolve_parameters",
]

MAX_LENGTH = 1000
"""Longest expression accepted, in characters."""

MAX_DEPTH = 40
"""Deepest nesting accepted: parentheses, signs, powers and calls each count one."""

NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
"""What a name (of a parameter, function or constant) looks like."""


def _real(function: Callable) -> Callable:
    return lambda *args: float(function(*args))


FUNCTIONS: Mapping[str, tuple[Callable[..., float], int, int | None]] = MappingProxyType({
    "sqrt": (math.sqrt, 1, 1),
    "sin": (math.sin, 1, 1),
    "cos": (math.cos, 1, 1),
    "tan": (math.tan, 1, 1),
    "asin": (math.asin, 1, 1),
    "acos": (math.acos, 1, 1),
    "atan": (math.atan, 1, 1),
    "atan2": (math.atan2, 2, 2),
    "hypot": (math.hypot, 2, 2),
    "exp": (math.exp, 1, 1),
    "log": (math.log, 1, 2),
    "log10": (math.log10, 1, 1),
    "abs": (abs, 1, 1),
    "min": (min, 1, None),
    "max": (max, 1, None),
    "floor": (_real(math.floor), 1, 1),
    "ceil": (_real(math.ceil), 1, 1),
    "radians": (math.radians, 1, 1),
    "degrees": (math.degrees, 1, 1),
})
"""Name -> (function, fewest arguments, most arguments or None). Angles are in
radians; ``log(x)`` is natural, ``log(x, base)`` any base; ``floor`` and ``ceil``
round to whole numbers (e.g. ``ceil(length / size)`` for divisions)."""

CONSTANTS: Mapping[str, float] = MappingProxyType({"pi": math.pi, "e": math.e,
                                                   "tau": math.tau})
"""Names with a fixed value; no parameter may take these names or those of
:data:`FUNCTIONS`."""


# -- tokens ------------------------------------------------------------------------------
_NUMBER = re.compile(r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\r\n]*")
_OPERATORS = ("**", "+", "-", "*", "/", "^", "(", ")", ",")


def _tokens(text: str) -> list[tuple[str, str, int]]:
    """(kind, text, position) of each token, then ("end", "", len(text))."""
    tokens = []
    position = _SPACE.match(text).end()
    while position < len(text):
        char = text[position]
        match = _NUMBER.match(text, position) if char in "0123456789." else None
        if match:
            end = match.end()
            if end < len(text) and (text[end].isalnum() or text[end] in "._"):
                raise ExpressionSyntaxError(
                    f"malformed number {text[position:end + 1]!r}", text, position)
            tokens.append(("number", match.group(), position))
        elif "a" <= char.lower() <= "z":
            match = NAME.match(text, position)
            end = match.end()
            tokens.append(("name", match.group(), position))
        else:
            operator = next((o for o in _OPERATORS if text.startswith(o, position)), None)
            if operator is None:
                raise ExpressionSyntaxError(f"unexpected character {char!r}", text, position)
            end = position + len(operator)
            tokens.append(("op", operator, position))
        position = _SPACE.match(text, end).end()
    tokens.append(("end", "", len(text)))
    return tokens


# -- the tree ----------------------------------------------------------------------------
# ("number", value), ("name", name), ("negate", node), ("chain", first, ((operator,
# node, position), ...)) for a + b - c or a * b / c, ("^", base, exponent),
# ("call", name, args); each with its position last.

class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = _tokens(text)
        self.index = 0
        self.depth = 0

    def peek(self) -> tuple[str, str, int]:
        return self.tokens[self.index]

    def take(self) -> tuple[str, str, int]:
        token = self.tokens[self.index]
        self.index += 1
        return token

    def fail(self, token, expected: str):
        kind, text, position = token
        found = "the end" if kind == "end" else repr(text)
        raise ExpressionSyntaxError(f"expected {expected}, found {found}", self.text,
                                    position)

    def expect(self, operator: str, expected: str):
        token = self.take()
        if token[:2] != ("op", operator):
            self.fail(token, expected)

    def parse(self):
        node = self.sum()
        token = self.peek()
        if token[0] != "end":
            self.fail(token, "an operator or the end")
        return node

    def sum(self):
        return self.chain(self.product, "+", "-")

    def product(self):
        return self.chain(self.unary, "*", "/")

    def chain(self, operand, *operators):
        """A left-associative chain, kept flat so that evaluating it does not recurse."""
        first, rest = operand(), []
        while self.peek()[0] == "op" and self.peek()[1] in operators:
            _, operator, position = self.take()
            rest.append((operator, operand(), position))
        return first if not rest else ("chain", first, tuple(rest), first[-1])

    def unary(self):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExpressionLimitError(f"nested more than {MAX_DEPTH} levels deep", self.text,
                                       self.peek()[2])
        token = self.peek()
        if token[:2] in (("op", "-"), ("op", "+")):
            self.take()
            operand = self.unary()
            node = ("negate", operand, token[2]) if token[1] == "-" else operand
        else:
            node = self.power()
        self.depth -= 1
        return node

    def power(self):
        node = self.atom()
        token = self.peek()
        if token[:2] in (("op", "^"), ("op", "**")):
            self.take()
            node = ("^", node, self.unary(), token[2])
        return node

    def atom(self):
        token = self.take()
        kind, text, position = token
        if kind == "number":
            value = float(text)
            if not math.isfinite(value):
                raise ExpressionMathError(f"number {text!r} is too large", self.text, position)
            return ("number", value, position)
        if kind == "name":
            if self.peek()[:2] != ("op", "("):
                return ("name", text, position)
            self.take()
            args = [self.sum()]
            while self.peek()[:2] == ("op", ","):
                self.take()
                args.append(self.sum())
            self.expect(")", "',' or ')'")
            return ("call", text, tuple(args), position)
        if token[:2] == ("op", "("):
            node = self.sum()
            self.expect(")", "')'")
            return node
        self.fail(token, "a number, a name or '('")


class _NegativeBase(ArithmeticError):
    pass


_ARITHMETIC = {"+": float.__add__, "-": float.__sub__, "*": float.__mul__,
               "/": float.__truediv__}


def _names(node) -> set[str]:
    kind = node[0]
    if kind == "name":
        return {node[1]} - set(CONSTANTS)
    if kind == "number":
        return set()
    if kind == "negate":
        return _names(node[1])
    if kind == "call":
        return set().union(*(_names(arg) for arg in node[2]))
    if kind == "chain":
        return _names(node[1]).union(*(_names(item[1]) for item in node[2]))
    return _names(node[1]) | _names(node[2])


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


@dataclass(frozen=True)
class Expression:
    """A parsed expression; :func:`parse_expression` makes it.

    Attributes
    ----------
    text : str
        The expression as given.
    names : frozenset of str
        The names it refers to besides functions and constants (parameters).
    """

    text: str
    names: frozenset[str]
    _tree: tuple

    def evaluate(self, values: Mapping[str, float] | None = None,
                 name: str | None = None) -> float:
        """The value of the expression, with `values` for its names.

        Parameters
        ----------
        values : mapping of str to float, optional
            The parameters.
        name : str, optional
            The parameter or field named in errors.

        Returns
        -------
        float
            Finite.

        Raises
        ------
        UnknownNameError
            A name not in `values` (nor a constant).
        ExpressionMathError
            Division by zero, a function outside its domain, a result too large.
        """
        try:
            return self._value(self._tree, values or {})
        except ExpressionError as error:
            raise (error.named(name) if name else error) from None

    def _fail(self, kind, detail: str, position: int):
        raise kind(detail, self.text, position)

    def _value(self, node, values: Mapping[str, float]) -> float:
        kind, position = node[0], node[-1]
        if kind == "number":
            return node[1]
        if kind == "name":
            if node[1] in CONSTANTS:
                return CONSTANTS[node[1]]
            if node[1] in FUNCTIONS:
                self._fail(ExpressionSyntaxError, f"function {node[1]!r} needs arguments in "
                                                  "parentheses", position)
            if node[1] not in values:
                known = ", ".join(values) or "none"
                self._fail(UnknownNameError, f"unknown name {node[1]!r}"
                           f"{_suggest(node[1], [*values, *CONSTANTS])} (parameters: {known})",
                           position)
            value = values[node[1]]
            return float(value)
        if kind == "negate":
            return -self._value(node[1], values)
        if kind == "call":
            return self._call(node, values)
        if kind == "^":
            base, exponent = self._value(node[1], values), self._value(node[2], values)
            return self._checked(self._power, base, "^", exponent, position)
        result = self._value(node[1], values)
        for operator, operand, where in node[2]:
            result = self._checked(_ARITHMETIC[operator], result, operator,
                                   self._value(operand, values), where)
        return result

    def _checked(self, function, left: float, operator: str, right: float,
                 position: int) -> float:
        try:
            result = function(left, right)
        except ZeroDivisionError:
            self._fail(ExpressionMathError, "division by zero" if operator == "/" else
                       "zero to a negative power", position)
        except _NegativeBase:
            self._fail(ExpressionMathError, f"negative base {left:g} to the non-integer "
                                            f"power {right:g}", position)
        except OverflowError:
            result = math.inf
        if not math.isfinite(result):
            self._fail(ExpressionMathError, f"result of {left:g} {operator} {right:g} is too "
                                            "large", position)
        return result

    def _power(self, base: float, exponent: float) -> float:
        if base == 0 and exponent < 0:
            raise ZeroDivisionError
        if base < 0 and exponent != int(exponent):
            raise _NegativeBase
        return math.pow(base, exponent)

    def _call(self, node, values) -> float:
        _, name, args, position = node
        if name not in FUNCTIONS:
            self._fail(UnknownNameError, f"unknown function {name!r}"
                       f"{_suggest(name, FUNCTIONS)}; expected one of "
                       f"{', '.join(FUNCTIONS)}", position)
        function, fewest, most = FUNCTIONS[name]
        if len(args) < fewest or (most is not None and len(args) > most):
            count = str(fewest) if fewest == most else \
                f"{fewest} or {most}" if most is not None else f"at least {fewest}"
            self._fail(ExpressionSyntaxError, f"{name} takes {count} argument"
                       f"{'' if count == '1' else 's'}, got {len(args)}", position)
        numbers = [self._value(arg, values) for arg in args]
        try:
            result = function(*numbers)
        except OverflowError:
            result = math.inf
        except (ValueError, ZeroDivisionError):
            shown = ", ".join(f"{x:g}" for x in numbers)
            self._fail(ExpressionMathError, f"{name}({shown}) is outside the domain of "
                                            f"{name}", position)
        if not math.isfinite(result):
            self._fail(ExpressionMathError, f"result of {name} too large", position)
        return float(result)


def parse_expression(text: str, name: str | None = None) -> Expression:
    """Read `text` by the grammar of this module.

    Parameters
    ----------
    text : str
    name : str, optional
        The parameter or field named in errors.

    Returns
    -------
    Expression

    Raises
    ------
    ExpressionSyntaxError
        Text outside the grammar, with the position of the first fault.
    ExpressionLimitError
        Longer than :data:`MAX_LENGTH` or nested deeper than :data:`MAX_DEPTH`.
    ExpressionMathError
        A number literal too large for a float.
    """
    try:
        if not isinstance(text, str):
            raise ExpressionSyntaxError(f"expected a string, got {type(text).__name__}",
                                        repr(text), 0)
        if len(text) > MAX_LENGTH:
            raise ExpressionLimitError(f"longer than {MAX_LENGTH} characters "
                                       f"({len(text)})", text, MAX_LENGTH)
        if not text.strip():
            raise ExpressionSyntaxError("empty expression", text, 0)
        tree = _Parser(text).parse()
    except ExpressionError as error:
        raise (error.named(name) if name else error) from None
    return Expression(text, frozenset(_names(tree)), tree)


def evaluate(text: str, values: Mapping[str, float] | None = None,
             name: str | None = None) -> float:
    """:func:`parse_expression` then :meth:`Expression.evaluate`."""
    return parse_expression(text, name).evaluate(values, name)


def resolve_parameters(definitions: Mapping[str, float | str]) -> dict[str, float]:
    """The values of parameters that are numbers or expressions of each other.

    Parameters
    ----------
    definitions : mapping of str to (int, float or str)
        Numbers stand for themselves; strings are expressions, which may
        name any other parameter, in any order. Names follow :data:`NAME` and
        are not those of :data:`FUNCTIONS` or :data:`CONSTANTS`.

    Returns
    -------
    dict of str to int or float
        In the order of `definitions`; integers given as numbers stay integers,
        expressions give floats.

    Raises
    ------
    ExpressionError
        Naming the parameter: a bad name, a value that is neither a finite
        number nor a string, a bad expression, an unknown name.
    ParameterCycleError
        Parameters that depend on each other in a circle, naming them.
    """
    parsed, values = {}, {}
    for key, value in definitions.items():
        if not (isinstance(key, str) and NAME.fullmatch(key)):
            raise ExpressionSyntaxError("a parameter name starts with a letter and goes on "
                                        "with letters, digits and '_'", str(key), 0, str(key))
        if key in FUNCTIONS or key in CONSTANTS:
            raise ExpressionSyntaxError(f"{key!r} is the name of a "
                                        f"{'function' if key in FUNCTIONS else 'constant'}; "
                                        "choose another name", key, 0, key)
        if isinstance(value, str):
            parsed[key] = parse_expression(value, key)
        elif isinstance(value, int | float) and not isinstance(value, bool) \
                and math.isfinite(value):
            values[key] = value
        else:
            raise ExpressionSyntaxError("expected a finite number or an expression (a "
                                        f"string), got {value!r}", repr(value), 0, key)
    for key, expression in parsed.items():
        for name in sorted(expression.names - set(FUNCTIONS) - set(definitions)):
            raise UnknownNameError(f"unknown name {name!r}{_suggest(name, definitions)} "
                                   f"(parameters: {', '.join(definitions)})",
                                   expression.text, _position(expression, name), key)
    state: dict[str, str] = {}  # "open" while its dependencies are being resolved

    def resolve(key: str, chain: tuple[str, ...]) -> None:
        if key not in parsed or state.get(key) == "done":
            return
        if state.get(key) == "open":
            cycle = (*chain[chain.index(key):], key)
            first = parsed[cycle[0]]
            raise ParameterCycleError(cycle, first.text, _position(first, cycle[1]))
        state[key] = "open"
        expression = parsed[key]
        for name in sorted(expression.names, key=lambda n: _position(expression, n)):
            resolve(name, (*chain, key))
        values[key] = expression.evaluate(values, key)
        state[key] = "done"

    for key in definitions:
        resolve(key, ())
    return {key: values[key] for key in definitions}


def _position(expression: Expression, name: str) -> int:
    """The position of the first use of `name` in `expression`."""
    match = re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])",
                      expression.text)
    return match.start() if match else 0
