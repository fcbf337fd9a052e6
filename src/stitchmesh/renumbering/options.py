"""The tuning of the renumbering search: the methods' defaults and one options object.

:class:`RenumberOptions` is what a caller gives :func:`~stitchmesh.renumbering.renumber`
and :func:`~stitchmesh.renumbering.renumber_pattern` to change the search (for
measurements: each field left None keeps the method's default); :func:`resolve_options`
turns the method, the mode (mesh or pattern) and those options into the
:class:`SearchOptions` the search runs with.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError

__all__ = [
    "COMBINED_SLACK",
    "FRONT_BLOCK",
    "LARGE_COMPONENT",
    "LEVEL_STEPS",
    "LOOKAHEAD",
    "MESH_FINALISTS",
    "MESH_ORDERS",
    "MESH_REFINE_PATIENCE",
    "MESH_REFINE_SWEEPS",
    "METHODS",
    "ORDERS",
    "PATTERN_FINALISTS",
    "PATTERN_LEVEL_STEPS",
    "PATTERN_MAX_FRONTS",
    "PERIPHERAL_STARTS",
    "REFINE_SWEEPS",
    "RenumberOptions",
    "SearchOptions",
    "resolve_options",
]

METHODS = ("paper", "frontal")
"""The renumbering methods: the paper's procedure as written, and the default (see
:func:`resolve_options`)."""

ORDERS = ("found", "cm", "nearest")
"""How the nodes of a new front are ordered: ``"found"``, as found (the paper);
``"cm"``, Cuthill-McKee: by the number of the smallest numbered neighbour, then
by degree; ``"nearest"`` (meshes only), by the number of the nearest numbered
neighbour (in space; the smallest number on ties), then by degree."""

PATTERN_MAX_FRONTS = 64
"""Default number of start nodes per component tried by
:func:`~stitchmesh.renumbering.renumber_pattern`."""

PATTERN_FINALISTS = 16
"""Default number of best finished candidates that
:func:`~stitchmesh.renumbering.renumber_pattern` refines."""

REFINE_SWEEPS = 40
"""Default number of midpoint sweeps applied to each finalist of a pattern."""

MESH_ORDERS = ("nearest", "cm", "found")
"""The orders each initial front is run with by the default method on a mesh."""

MESH_FINALISTS = 8
"""Default number of best finished candidates that :func:`~stitchmesh.renumbering.renumber`
refines on a component of at most :data:`LARGE_COMPONENT` nodes (candidates are
abandoned as soon as they cannot beat the last of them). Candidates that tie on the
bandwidth differ in how far the midpoint sweeps narrow them, so refining several of
them and keeping the narrowest beats refining the first to finish. A larger component
gets no sweeps, and so keeps one finalist."""

MESH_REFINE_SWEEPS = 40
"""Default largest number of midpoint sweeps applied to each finalist of a mesh."""

MESH_REFINE_PATIENCE = 10
"""Refinement of a mesh's finalist stops after this many sweeps that gain nothing."""

LARGE_COMPONENT = 10_000
"""A mesh's components of more nodes get 2 peripheral starts (the ends of RCM), no midpoint
sweeps, and each initial front is numbered once by scipy's compiled breadth-first search
instead of the level-by-level search in three orders: there each numpy run costs several
times RCM itself (see :mod:`.search`; a tube sheet of 10 x 10 holes, 14,461 nodes, took
about 60 times the node graph + RCM in the level search, 6 times screened)."""

FRONT_BLOCK = 4_096
"""The fewest nodes of an initial front whose rows the screening's next-front bound
gathers at once (a front of a million nodes whose next front stays below a bandwidth of
1, a whole line, takes a few hundred numpy steps, not a million)."""

LEVEL_STEPS = 1_000
"""On a component of more than :data:`LARGE_COMPONENT` nodes, the best screened front of
``s`` nodes is also run by the level search (about ``n / s`` numpy steps per order) when
``n <= LEVEL_STEPS * s``; from a smaller front (a long strip numbered from its end: 30,000
steps of a few nodes, about 500 times the node graph + RCM) the screened numbering gets
midpoint sweeps instead."""

PATTERN_LEVEL_STEPS = 20_000
"""A pattern's component whose level search would take more numpy steps than this (one per
run and level: its start nodes times the levels of the breadth-first search from the
first) is screened like a mesh's large component, each start numbered once by scipy's
compiled breadth-first search. A path of 20,000 nodes from 64 start nodes took about 1.3
million steps (110 s); the largest of the 46 reference matrices (dwt_758, 106 levels) takes
6,800."""

PERIPHERAL_STARTS = 8
"""Start nodes added per component when ``peripheral`` is on: the two ends of scipy's
RCM numbering (its pseudo-peripheral start and the far end) and low-degree nodes near
either end."""

COMBINED_SLACK = 1.3
"""A numbering from combined level structures (see :mod:`.combined`) that is wider than
this many times the best bandwidth so far gets no midpoint sweeps (they seldom make up
that much)."""

LOOKAHEAD = 32
"""Levels of an initial front's breadth-first search found ahead of its runs, for the
lower bound of their bandwidth (the widest level)."""


def _check_count(name: str, value, least: int) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
        what = "positive" if least else "non-negative"
        raise ParameterError(f"{name}: expected a {what} integer, got {value!r}")


@dataclass(frozen=True)
class RenumberOptions:
    """Tuning of the frontal search, for measurements; a field left None keeps the
    method's default (see :func:`resolve_options`).

    Attributes
    ----------
    order : str or tuple of str, optional
        The orders of the nodes of each new front each initial front is run
        with (see :data:`ORDERS`; default ``"found"`` for the paper's method,
        :data:`MESH_ORDERS` for the frontal one on a mesh, ``"cm"`` on a pattern).
    reverse : bool, optional
        Reverse a numbering when that lowers its profile (default: frontal only).
    peripheral : bool, optional
        Also start from :data:`PERIPHERAL_STARTS` nodes at both ends of scipy's
        RCM numbering of each component, and take that numbering as a candidate
        (default: frontal on a mesh only; one such start for a component that no
        front touches).
    refine : int, optional
        Largest number of midpoint sweeps applied to the finalists (default
        :data:`MESH_REFINE_SWEEPS` on a mesh, :data:`REFINE_SWEEPS` on a pattern,
        0 for the paper's method).
    finalists : int, optional
        How many best finished candidates are refined (default
        :data:`MESH_FINALISTS` on a mesh, :data:`PATTERN_FINALISTS` on a pattern);
        one on a mesh's component of more than :data:`LARGE_COMPONENT` nodes,
        which gets no sweeps.
    order_fronts : bool, optional
        Order the nodes of each initial front of three or more nodes by a
        frontal numbering of the front itself, from the boundary edges that lie
        in it (default: frontal on a mesh only); otherwise a front keeps its own
        order (the path of an edge, increasing node numbers otherwise).
    combined : bool, optional
        Also renumber the winner and each finalist from another initial front
        from the combined level structures of its front and the far end
        (:mod:`.combined`), with midpoint sweeps, keeping a numbering that is
        narrower (default: frontal; it needs `refine`, and is not done on a
        mesh's component of more than :data:`LARGE_COMPONENT` nodes).

    Raises
    ------
    ParameterError
        On an unknown or repeated order, or a bad `refine` or `finalists`.
    """

    order: str | tuple[str, ...] | None = None
    reverse: bool | None = None
    peripheral: bool | None = None
    refine: int | None = None
    finalists: int | None = None
    order_fronts: bool | None = None
    combined: bool | None = None

    def __post_init__(self):
        if self.order is not None and not isinstance(self.order, str):
            object.__setattr__(self, "order", tuple(self.order))
        if self.order is not None:
            _orders(self.order, ORDERS)
        _check_count("refine", self.refine, 0)
        _check_count("finalists", self.finalists, 1)


def _orders(order, allowed) -> tuple[str, ...]:
    orders = (order,) if isinstance(order, str) else tuple(order)
    allowed = list(allowed)
    if not orders or any(o not in allowed for o in orders) or len(set(orders)) < len(orders):
        raise ParameterError(f"order: expected one or more distinct of {allowed}, got {order!r}")
    return orders


@dataclass(frozen=True)
class SearchOptions:
    """How the search runs (see :func:`resolve_options` for the defaults)."""

    orders: tuple[str, ...]  # each initial front is run once per order
    reverse: bool
    peripheral: bool
    refine: int
    finalists: int
    order_fronts: bool = False
    profile_ties: bool = True  # run ties in bandwidth to the end to compare profiles
    rcm: bool = False  # scipy's RCM of each component is a finished candidate
    patience: int | None = None  # stop refining after this many sweeps without a gain
    # Components of more nodes keep one finalist and get no sweeps (None: no such size).
    large_component: int | None = None
    combined: bool = False  # finalists renumbered from combined level structures too
    # Components whose level search would take more numpy steps are screened (None: any).
    level_steps: int | None = None


def resolve_options(method: str, graph_mode: bool,
                    tuning: RenumberOptions | None = None) -> SearchOptions:
    """The options of a search: the method's defaults, with every field of `tuning`
    that is not None in their place.

    `graph_mode` is True for a pattern without elements (no ``"nearest"`` order
    there). ``tuning.peripheral`` switches the extra start nodes and the RCM
    candidate together.

    Raises
    ------
    ParameterError
        On an unknown method, or the order ``"nearest"`` on a pattern.
    """
    if method not in METHODS:
        raise ParameterError(f"method: expected one of {list(METHODS)}, got {method!r}")
    if tuning is not None and not isinstance(tuning, RenumberOptions):
        raise ParameterError(
            f"options: expected a RenumberOptions, got {type(tuning).__name__}")
    if method == "paper":
        options = SearchOptions(("found",), False, False, 0, 1,
                                level_steps=PATTERN_LEVEL_STEPS if graph_mode else None)
    elif graph_mode:
        options = SearchOptions(("cm",), True, False, REFINE_SWEEPS, PATTERN_FINALISTS,
                                combined=True, level_steps=PATTERN_LEVEL_STEPS)
    else:
        # Ties in bandwidth are not run to the end to compare profiles: a tie (the other
        # end face of a box) costs a whole run.
        options = SearchOptions(MESH_ORDERS, True, True, MESH_REFINE_SWEEPS, MESH_FINALISTS,
                                True, profile_ties=False, rcm=True,
                                patience=MESH_REFINE_PATIENCE,
                                large_component=LARGE_COMPONENT, combined=True)
    if tuning is None:
        return options
    changes = {}
    if tuning.order is not None:
        changes["orders"] = _orders(tuning.order,
                                    [o for o in ORDERS if not (graph_mode and o == "nearest")])
    if tuning.reverse is not None:
        changes["reverse"] = bool(tuning.reverse)
    if tuning.peripheral is not None:
        changes["peripheral"] = changes["rcm"] = bool(tuning.peripheral)
    if tuning.order_fronts is not None:
        changes["order_fronts"] = bool(tuning.order_fronts)
    if tuning.combined is not None:
        changes["combined"] = bool(tuning.combined)
    if tuning.refine is not None:
        changes["refine"] = int(tuning.refine)
    if tuning.finalists is not None:
        changes["finalists"] = int(tuning.finalists)
    return replace(options, **changes)
