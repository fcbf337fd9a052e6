"""Candidate initial fronts: the names of :mod:`stitchmesh.renumbering.fronts`."""

from .renumbering.fronts import *  # noqa: F403
from .renumbering.fronts import MESH_KINDS, __all__  # noqa: F401
