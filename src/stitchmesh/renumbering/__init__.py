"""Renumbering of nodes and cells to minimize the bandwidth (sections 3.3 to 3.5 of the paper).

The package, by concept:

* :mod:`.fronts`: the candidate initial fronts (vertices, edges, side surfaces, named
  node sets of a mesh; pseudo-peripheral and low-degree nodes of a pattern);
* :mod:`.search`: the frontal search from those fronts (its level structures and runs in
  :mod:`._levels`), midpoint sweeps, the RCM candidate;
* :mod:`.combined`: combined level structures (Gibbs, Poole and Stockmeyer) from the
  fronts of the search's finalists and the far end, which refine its numbering;
* :mod:`.symmetry`: the mirror and axis-swap symmetries of a mesh, by which the screening
  of a large component skips fronts that are images of fronts it has numbered;
* :mod:`.options`: the methods, their defaults, and :class:`RenumberOptions`, the one
  object that tunes a search;
* :mod:`.entry`: :func:`renumber` (a mesh) and :func:`renumber_pattern` (a sparsity
  pattern), with their results;
* :mod:`.metrics`: bandwidth, half bandwidth and profile.

``stitchmesh.renumber``, ``stitchmesh.fronts``, ``stitchmesh.frontal`` and
``stitchmesh.metrics`` give the same names.
"""

from .entry import PatternRenumberResult, RenumberResult, renumber, renumber_pattern
from .fronts import Front, FrontSearch, candidate_fronts, find_fronts, pattern_fronts
from .metrics import bandwidth, half_bandwidth, mesh_metrics, profile
from .options import METHODS, ORDERS, RenumberOptions

__all__ = [
    "METHODS",
    "ORDERS",
    "Front",
    "FrontSearch",
    "PatternRenumberResult",
    "RenumberOptions",
    "RenumberResult",
    "bandwidth",
    "candidate_fronts",
    "find_fronts",
    "half_bandwidth",
    "mesh_metrics",
    "pattern_fronts",
    "profile",
    "renumber",
    "renumber_pattern",
]
