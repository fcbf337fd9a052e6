"""The entry points of the renumbering: the names of :mod:`stitchmesh.renumbering.entry`.

(``stitchmesh.renumber`` is also the function: ``from stitchmesh.renumber import
renumber`` and ``stitchmesh.renumber(mesh)`` both work.)
"""

from .renumbering.entry import *  # noqa: F403
from .renumbering.entry import __all__  # noqa: F401
