"""Model-wide changes of the cells: refinement (divisions times a factor) and element order.

:func:`with_element_order` makes every subarea linear or quadratic at once
(``[model] order``, ``build --order 2 [--serendipity]``).

:func:`refined_params` scales the parameters of one subarea using its shape's
specification (:data:`stitchmesh.model.spec.SHAPES`): every integer parameter
of the shape (divisions along each side, radial divisions, the layers of an
extrusion, the bars of a line) is multiplied by the factor ``K``, a parameter
left out taking the shape function's default (a ``box`` without ``divisions``
has ``[1, 1, 1]``), and every grading (a ratio of successive element sizes) is
replaced by its ``K``-th root. Each old element is then divided into ``K``
(``K^2``, ``K^3``) along the same geometric progression, so the refined
meshes are nested and two subareas that matched along a side still match:
conformity is kept. The element order (``order``) is not a division and is
left alone.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Mapping
from types import MappingProxyType

from ..errors import ParameterError
from .parse import Model, Subarea
from .spec import ELEMENT_ORDER_PARAMS, SHAPES, ShapeSpec

__all__ = ["check_refine", "refined_params", "with_element_order"]


def check_refine(factor) -> int:
    """`factor` as an int, or a :class:`~stitchmesh.errors.ParameterError` unless it is a
    positive integer."""
    if isinstance(factor, bool) or not isinstance(factor, int) or factor < 1:
        raise ParameterError(field="refine", value=factor, expected="a positive integer")
    return int(factor)


def _is_grading(name: str) -> bool:
    return "grading" in name


def refined_params(spec: ShapeSpec, params: Mapping[str, object], factor: int) -> dict:
    """The parameters of a subarea of shape `spec`, refined `factor` times.

    Parameters
    ----------
    spec : ShapeSpec
    params : mapping
        The subarea's parameters as the model file gives them.
    factor : int
        ``K >= 1``; 1 returns the parameters unchanged.

    Returns
    -------
    dict
        Integer parameters (and their defaults, when left out) times ``K``,
        gradings to the power ``1 / K``, the rest unchanged.
    """
    factor = check_refine(factor)
    out = dict(params)
    if factor == 1:
        return out
    defaults = inspect.signature(spec.function).parameters
    for name, param in spec.params.items():
        if name in ELEMENT_ORDER_PARAMS:
            continue
        value = out.get(name)
        if value is None and name in defaults:
            default = defaults[name].default
            value = None if default is inspect.Parameter.empty else default
        if value is None:
            continue
        if param.kind.startswith("integer"):
            out[name] = ([int(v) * factor for v in value] if isinstance(value, list | tuple)
                         else int(value) * factor)
        elif _is_grading(name):
            out[name] = ([float(v) ** (1.0 / factor) for v in value]
                         if isinstance(value, list | tuple) else float(value) ** (1.0 / factor))
    return out


def with_element_order(model: Model, order: int | None = None,
                       serendipity: bool | None = None) -> Model:
    """`model` with every subarea (and section) of the element order given.

    Parameters
    ----------
    model : Model
    order : int, optional
        1 (linear cells) or 2 (cells with mid nodes: ``line3``, ``quad9``,
        ``hexahedron27``); default ``model.order``. None and no
        ``model.order``: `model` itself, each subarea keeping its own.
    serendipity : bool, optional
        With ``order=2``, cells without centre nodes (``quad8``,
        ``hexahedron20``); default ``model.serendipity``, else False.

    Returns
    -------
    Model
        Every table whose shape takes an element order (an ``extrude`` or a
        ``revolve`` follows its section's) with ``order`` and ``serendipity``
        set, its own values replaced.

    Raises
    ------
    ParameterError
        `order` not 1 or 2, or `serendipity` without ``order=2`` (``field``
        ``"order"`` or ``"serendipity"``).
    """
    order = model.order if order is None else order
    if order is None:
        return model
    if serendipity is None:
        serendipity = bool(model.serendipity) if model.order == order else False
    if isinstance(order, bool) or order not in (1, 2):
        raise ParameterError(field="order", value=order, expected="1 or 2")
    if serendipity and order != 2:
        raise ParameterError("serendipity cells are quadratic: give order 2 with it",
                             field="serendipity", value=serendipity)

    def ordered(table: Subarea) -> Subarea:
        section = ordered(table.section) if table.section is not None else None
        params = dict(table.params)
        if "order" in SHAPES[table.shape].params:
            params.update(order=order, serendipity=bool(serendipity))
        return dataclasses.replace(table, params=MappingProxyType(params), section=section)

    return dataclasses.replace(model, subareas=tuple(ordered(s) for s in model.subareas),
                               order=order, serendipity=bool(serendipity))
