"""Argument checks shared by the library's public functions.

Each returns the checked value in its canonical type, or raises a
:class:`~stitchmesh.errors.ParameterTypeError` (wrong type: a string for a
number, None for a mesh) or a :class:`~stitchmesh.errors.ParameterError`
(right type, bad value), naming the argument.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from .errors import ParameterError, ParameterTypeError

__all__ = ["finite_number", "is_finite_real", "optional_eps", "type_name"]


def type_name(value) -> str:
    """How messages name the type of `value` (an array by its shape)."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    return type(value).__name__


def finite_number(value, field: str, *, positive: bool = False) -> float:
    """`value` as a float: a real number (not a bool, a string or an array), finite,
    and above 0 if `positive`."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        raise ParameterTypeError(
            f"expected a{' positive' if positive else ''} number, got {value!r} "
            f"({type_name(value)})", field=field, value=value)
    try:
        number = float(value)
    except OverflowError:  # an int beyond the float range
        number = math.inf
    if not math.isfinite(number) or (positive and number <= 0):
        raise ParameterError(field=field, value=value,
                             expected=f"a{' positive' if positive else ''} finite number")
    return number


def is_finite_real(value) -> bool:
    """Whether `value` is a real number (not a bool) whose float is finite; an int too
    large for a float is not."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def optional_eps(eps, field: str = "eps") -> float | None:
    """A coincidence radius: None (the default) or a positive finite number."""
    return None if eps is None else finite_number(eps, field, positive=True)
