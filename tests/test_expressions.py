"""Tests of stitchmesh.model.expressions: the grammar, its limits, hostile input, properties."""

import math
import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stitchmesh.errors import InputError
from stitchmesh.model.expressions import (
    CONSTANTS,
    FUNCTIONS,
    MAX_DEPTH,
    MAX_LENGTH,
    ExpressionError,
    ExpressionLimitError,
    ExpressionMathError,
    ExpressionSyntaxError,
    ParameterCycleError,
    UnknownNameError,
    evaluate,
    parse_expression,
    resolve_parameters,
)


@pytest.mark.parametrize("text, value", [
    ("1 + 2 * 3", 7.0),
    ("(1 + 2) * 3", 9.0),
    ("10 - 4 - 3", 3.0),
    ("24 / 4 / 3", 2.0),
    ("-2^2", -4.0),
    ("-2**2", -4.0),
    ("2^3^2", 512.0),
    ("2^-1", 0.5),
    ("--3", 3.0),
    ("+3", 3.0),
    ("(-2)^2", 4.0),
    ("(-8)^(1/3*3)", -8.0),
    (".5e1", 5.0),
    ("1E-3", 0.001),
    ("sqrt(3^2 + 4^2)", 5.0),
    ("hypot(3, 4)", 5.0),
    ("atan2(1, 1) * 4", math.pi),
    ("log(8, 2)", 3.0),
    ("log(e)", 1.0),
    ("log10(1000)", 3.0),
    ("min(3, 1, 2) + max(1, 5)", 6.0),
    ("abs(-2.5)", 2.5),
    ("ceil(10 / 3) + floor(2.7)", 6.0),
    ("degrees(pi) + radians(180) - pi", 180.0),
    ("cos(0) + sin(0) + tan(0) + exp(0)", 2.0),
    ("asin(1) + acos(1) + atan(0)", math.pi / 2),
    ("tau / 2", math.pi),
    (" \t1\n+\r2 ", 3.0),
])
def test_values(text, value):
    assert evaluate(text) == pytest.approx(value, rel=1e-14, abs=1e-14)


def test_names_are_parameters():
    expression = parse_expression("hole_d / 2 + pi * w2 + sqrt(hole_d)")
    assert expression.names == {"hole_d", "w2"}
    assert expression.evaluate({"hole_d": 4, "w2": 0}) == 4.0


@pytest.mark.parametrize("text, kind, position", [
    # injection attempts: no attribute, import, call of anything but the list, string, lambda
    ("__import__('os').system('true')", ExpressionSyntaxError, 0),
    ("().__class__.__bases__", ExpressionSyntaxError, 2),
    ("(1).__class__", ExpressionSyntaxError, 3),
    ("x.real", ExpressionSyntaxError, 1),
    ("lambda: 1", ExpressionSyntaxError, 6),
    ("lambda x: x", ExpressionSyntaxError, 8),
    ("'a' * 3", ExpressionSyntaxError, 0),
    ('"rm -rf /"', ExpressionSyntaxError, 0),
    ("open('/etc/passwd')", ExpressionSyntaxError, 5),
    ("eval(1)", UnknownNameError, 0),
    ("exec(1)", UnknownNameError, 0),
    ("globals()", ExpressionSyntaxError, 8),
    ("sqrt.__self__", ExpressionSyntaxError, 4),
    ("[1, 2]", ExpressionSyntaxError, 0),
    ("{1: 2}", ExpressionSyntaxError, 0),
    ("1 if 1 else 2", ExpressionSyntaxError, 2),
    ("a = 1", ExpressionSyntaxError, 2),
    ("1; 2", ExpressionSyntaxError, 1),
    ("1 # comment", ExpressionSyntaxError, 2),
    ("0x10", ExpressionSyntaxError, 0),
    ("1_000", ExpressionSyntaxError, 0),
    ("\u0663", ExpressionSyntaxError, 0),  # an Arabic-Indic digit
    ("sqrt", ExpressionSyntaxError, 0),
    # syntax
    ("", ExpressionSyntaxError, 0),
    ("   ", ExpressionSyntaxError, 0),
    ("1 +", ExpressionSyntaxError, 3),
    ("(1 + 2", ExpressionSyntaxError, 6),
    ("1 + 2)", ExpressionSyntaxError, 5),
    ("1 2", ExpressionSyntaxError, 2),
    ("2x", ExpressionSyntaxError, 0),
    ("1.2.3", ExpressionSyntaxError, 0),
    ("min()", ExpressionSyntaxError, 4),
    ("atan2(1)", ExpressionSyntaxError, 0),
    ("sqrt(1, 2)", ExpressionSyntaxError, 0),
    ("* 2", ExpressionSyntaxError, 0),
    # names
    ("hole_dd / 2", UnknownNameError, 0),
    ("squirt(2)", UnknownNameError, 0),
    # arithmetic
    ("1 / 0", ExpressionMathError, 2),
    ("1 / (2 - 2)", ExpressionMathError, 2),
    ("0 ^ -1", ExpressionMathError, 2),
    ("(-8) ^ (1/3)", ExpressionMathError, 5),
    ("sqrt(-1)", ExpressionMathError, 0),
    ("log(0)", ExpressionMathError, 0),
    ("log(2, 1)", ExpressionMathError, 0),
    ("acos(2)", ExpressionMathError, 0),
    ("exp(1000)", ExpressionMathError, 0),
    ("1e308 * 10", ExpressionMathError, 6),
    ("1e999", ExpressionMathError, 0),
    ("10**10**10", ExpressionMathError, 2),
    ("9^9^9^9", ExpressionMathError, 3),
    ("2 ^ 100000", ExpressionMathError, 2),
    ("(-2) ^ 1e300", ExpressionMathError, 5),
])
def test_refusals(text, kind, position):
    with pytest.raises(kind) as caught:
        evaluate(text, {"hole_d": 1.0}, name="radius")
    error = caught.value
    assert isinstance(error, ExpressionError) and isinstance(error, InputError)
    assert (error.expression, error.position, error.name) == (text, position, "radius")
    assert (error.field, error.value) == ("radius", text)
    assert error.detail == str(error).removeprefix("radius: ")
    assert str(error).startswith("radius: ") and f"column {position + 1}" in str(error)
    assert "\n" not in str(error)


def test_unknown_name_suggests():
    with pytest.raises(UnknownNameError, match=r"did you mean 'hole_d'\?"):
        evaluate("hole_dd / 2", {"hole_d": 1.0})


def test_huge_exponent_is_not_computed():
    # integer arithmetic would take hours on 10**10**10; floats refuse it at once
    import time

    start = time.perf_counter()
    with pytest.raises(ExpressionMathError, match="too large"):
        evaluate("10**10**10**10")
    assert time.perf_counter() - start < 0.5


def test_length_limit():
    text = "1+" * (MAX_LENGTH // 2) + "1"
    with pytest.raises(ExpressionLimitError, match=f"longer than {MAX_LENGTH}") as caught:
        evaluate(text)
    assert caught.value.position == MAX_LENGTH
    assert len(str(caught.value)) < 200  # the message shows an excerpt
    assert evaluate("+".join(["1"] * (MAX_LENGTH // 2))) == MAX_LENGTH // 2


@pytest.mark.parametrize("make", [
    lambda n: "(" * n + "1" + ")" * n,
    lambda n: "-" * n + "1",
    lambda n: "sqrt(" * n + "1" + ")" * n,
    lambda n: "^".join(["1"] * (n + 1)),
])
def test_depth_limit(make):
    assert evaluate(make(MAX_DEPTH - 1)) in (1.0, -1.0)
    with pytest.raises(ExpressionLimitError, match=f"more than {MAX_DEPTH}"):
        evaluate(make(MAX_DEPTH + 1))
    with pytest.raises(ExpressionError):  # far deeper than Python's recursion limit
        evaluate(make(MAX_LENGTH)[:MAX_LENGTH])


def test_long_flat_chain_evaluates_without_recursion():
    text = "-".join(["1"] * (MAX_LENGTH // 2))
    assert evaluate(text) == 1 - (MAX_LENGTH // 2 - 1)


def test_not_a_string():
    with pytest.raises(ExpressionSyntaxError, match="expected a string"):
        parse_expression(3)


def test_resolve_parameters_any_order():
    values = resolve_parameters({"r": "d / 2", "d": 0.5, "n": 4, "m": "2 * n",
                                 "area": "pi * r^2"})
    assert values == {"r": 0.25, "d": 0.5, "n": 4, "m": 8.0,
                      "area": pytest.approx(math.pi / 16)}
    assert isinstance(values["n"], int)


@pytest.mark.parametrize("definitions, cycle", [
    ({"a": "a + 1"}, ("a", "a")),
    ({"a": "b", "b": "a"}, ("a", "b", "a")),
    ({"x": 1, "a": "x + b", "b": "2 * c", "c": "a - x"}, ("a", "b", "c", "a")),
])
def test_cycles_are_named(definitions, cycle):
    with pytest.raises(ParameterCycleError) as caught:
        resolve_parameters(definitions)
    assert caught.value.cycle == cycle
    assert " -> ".join(cycle) in str(caught.value)
    assert caught.value.name == cycle[0]
    copy = pickle.loads(pickle.dumps(caught.value))  # e.g. from a worker process
    assert (type(copy), copy.cycle, str(copy)) == (ParameterCycleError, cycle,
                                                   str(caught.value))


@pytest.mark.parametrize("definitions, name, match", [
    ({"pi": 3}, "pi", "constant"),
    ({"sqrt": 3}, "sqrt", "function"),
    ({"1x": 3}, "1x", "starts with a letter"),
    ({"_x": 3}, "_x", "starts with a letter"),
    ({"a b": 3}, "a b", "starts with a letter"),
    ({"t": True}, "t", "finite number"),
    ({"t": [1, 2]}, "t", "finite number"),
    ({"t": math.inf}, "t", "finite number"),
    ({"t": math.nan}, "t", "finite number"),
    ({"a": 1, "t": "a + b"}, "t", "unknown name 'b'"),
    ({"a": 1, "t": "1 / (a - 1)"}, "t", "division by zero"),
])
def test_bad_parameters_are_named(definitions, name, match):
    with pytest.raises(ExpressionError, match=match) as caught:
        resolve_parameters(definitions)
    assert caught.value.name == name


# -- properties ------------------------------------------------------------------------
# A random tree, rendered with as few parentheses as the grammar needs, must give the
# value computed from the tree itself (the reference), or an ExpressionError exactly
# when the reference fails (division by zero, domain, overflow).

_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "neg": 3, "^": 4, "atom": 5}
_REFERENCE = {"sqrt": math.sqrt, "sin": math.sin, "exp": math.exp, "abs": abs,
              "atan2": math.atan2, "min": min, "max": max, "hypot": math.hypot}
_ARITY = {"sqrt": 1, "sin": 1, "exp": 1, "abs": 1, "atan2": 2, "min": 3, "max": 2,
          "hypot": 2}

_leaves = st.one_of(
    st.floats(0, 1e6, allow_nan=False).map(lambda x: ("num", x)),
    st.integers(0, 50).map(lambda n: ("num", float(n))),
    st.sampled_from(["a", "b", "pi"]).map(lambda n: ("name", n)),
)


def _extend(children):
    return st.one_of(
        st.tuples(st.sampled_from(["+", "-", "*", "/", "^"]), children, children),
        st.tuples(st.just("neg"), children),
        st.sampled_from(sorted(_ARITY)).flatmap(
            lambda f: st.tuples(st.just("call"), st.just(f),
                                st.lists(children, min_size=_ARITY[f], max_size=_ARITY[f]))),
    )


_trees = st.recursive(_leaves, _extend, max_leaves=12)


def _kind(tree):
    return tree[0] if tree[0] in ("+", "-", "*", "/", "^", "neg") else "atom"


def _render(tree, spaces) -> str:
    kind = tree[0]
    if kind == "num":
        return repr(tree[1])
    if kind == "name":
        return tree[1]
    if kind == "call":
        return f"{tree[1]}({', '.join(_render(arg, spaces) for arg in tree[2])})"
    if kind == "neg":
        operand = _render(tree[1], spaces)
        if _PRECEDENCE[_kind(tree[1])] < _PRECEDENCE["neg"]:
            operand = f"({operand})"
        return "-" + operand
    left, right = _render(tree[1], spaces), _render(tree[2], spaces)
    mine = _PRECEDENCE[kind]
    left_kind, right_kind = _kind(tree[1]), _kind(tree[2])
    if kind == "^":  # right-associative; the base is an atom, the exponent any unary
        if left_kind != "atom":
            left = f"({left})"
        if _PRECEDENCE[right_kind] < _PRECEDENCE["neg"]:
            right = f"({right})"
    else:  # left-associative
        if _PRECEDENCE[left_kind] < mine:
            left = f"({left})"
        if _PRECEDENCE[right_kind] <= mine:
            right = f"({right})"
    operator = "**" if kind == "^" and spaces % 2 else kind
    gap = " " * (spaces % 3)
    return f"{left}{gap}{operator}{gap}{right}"


class _Fails(Exception):
    pass


def _reference(tree, values) -> float:
    kind = tree[0]
    try:
        if kind == "num":
            result = tree[1]
        elif kind == "name":
            result = values.get(tree[1], {"pi": math.pi}.get(tree[1]))
        elif kind == "neg":
            result = -_reference(tree[1], values)
        elif kind == "call":
            result = float(_REFERENCE[tree[1]](*(_reference(a, values) for a in tree[2])))
        else:
            x, y = _reference(tree[1], values), _reference(tree[2], values)
            if kind == "^":
                if x < 0 and y != int(y):
                    raise _Fails
                result = math.pow(x, y)
            else:
                result = {"+": x + y, "-": x - y, "*": x * y}[kind] if kind != "/" else x / y
    except (ZeroDivisionError, OverflowError, ValueError):
        raise _Fails from None
    if not math.isfinite(result):
        raise _Fails
    return result


def _depth(tree) -> int:
    if tree[0] in ("num", "name"):
        return 0
    children = tree[2] if tree[0] == "call" else tree[1:]
    return 1 + max(_depth(child) for child in children)


@settings(max_examples=400, deadline=None)
@given(_trees, st.floats(-100, 100), st.floats(-100, 100), st.integers(0, 5))
def test_agrees_with_reference(tree, a, b, spaces):
    text = _render(tree, spaces)
    values = {"a": a, "b": b}
    if _depth(tree) * 2 >= MAX_DEPTH or len(text) > MAX_LENGTH:
        return
    try:
        expected = _reference(tree, values)
    except _Fails:
        with pytest.raises(ExpressionMathError):
            evaluate(text, values)
        return
    assert evaluate(text, values) == pytest.approx(expected, rel=1e-9, abs=1e-9), text


_ALPHABET = "0123456789.eE+-*/^() ,abxpisqrt_'\"[]{}:;=<>!@#$%&|~`\\\n\t"


@settings(max_examples=400, deadline=None)
@given(st.one_of(st.text(max_size=80), st.text(_ALPHABET, max_size=80)))
def test_garbage_raises_only_expression_errors(text):
    try:
        value = evaluate(text, {"a": 1.0, "b": -2.0})
    except ExpressionError as error:
        assert 0 <= error.position <= len(error.expression)
        return
    assert isinstance(value, float) and math.isfinite(value)


def test_vocabulary_is_fixed():
    assert set(CONSTANTS) == {"pi", "e", "tau"}
    assert {"sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log",
            "abs", "min", "max", "radians", "degrees"} <= set(FUNCTIONS)


def test_vocabulary_cannot_be_extended_at_run_time():
    with pytest.raises(TypeError):
        FUNCTIONS["system"] = (print, 1, 1)
    with pytest.raises(TypeError):
        CONSTANTS["x"] = 1.0
