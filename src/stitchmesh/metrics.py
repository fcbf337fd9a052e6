"""Bandwidth, half bandwidth and profile: the names of :mod:`stitchmesh.renumbering.metrics`."""

from .renumbering.metrics import *  # noqa: F403
from .renumbering.metrics import __all__  # noqa: F401
