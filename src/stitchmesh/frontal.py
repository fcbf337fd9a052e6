"""The frontal search: the names of :mod:`stitchmesh.renumbering.search` and
:mod:`stitchmesh.renumbering.options`.

:func:`search_options` is the former spelling of
:func:`~stitchmesh.renumbering.options.resolve_options` with the tuning as arguments.
"""

from .renumbering import options, search
from .renumbering.options import *  # noqa: F403
from .renumbering.options import RenumberOptions, SearchOptions, resolve_options
from .renumbering.search import *  # noqa: F403

__all__ = [*options.__all__, *search.__all__, "search_options"]


def search_options(method, graph_mode, order, reverse, peripheral, refine, finalists,
                   order_fronts=None) -> SearchOptions:
    """The options of a search: ``resolve_options(method, graph_mode,
    RenumberOptions(order, reverse, peripheral, refine, finalists, order_fronts))``."""
    return resolve_options(method, graph_mode, RenumberOptions(
        order, reverse, peripheral, refine, finalists, order_fronts))
