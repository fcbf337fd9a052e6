"""Pictures of meshes with matplotlib (an optional dependency: ``pip install stitchmesh[plot]``).

The pictures are those of the paper's figures:

* :func:`plot_mesh`: a 2D quad mesh with its subareas (cell sets) coloured and,
  for small meshes, the node numbers (Figs. 1-3); a 3D hexahedral mesh by its
  visible boundary faces, shaded, with their edges and nodes, coloured by subarea
  (as Fig. 4(b), and ParaView's "Surface With Edges"); a 1D mesh of bars.
* :func:`plot_renumbering`: node numbers before and after renumbering, side by
  side, with the bandwidth of each.
* :func:`plot_sparsity`: the sparsity pattern of the node graph (nodes sharing
  a cell) before and after renumbering.
* :func:`plot_node_sets`: the named node sets (supports, loads, interfaces).
* :func:`save_figure`: an atomic PNG, SVG or PDF write.

Cells with mid nodes (``line3``, ``quad8``, ``quad9``, ``hexahedron20``,
``hexahedron27``) are drawn with their curved edges as two straight pieces
through the mid node (``CellType.segments``, ``CellType.facet_segments``), 2D
cells as the polygon of their corners and mid nodes in turn
(``CellType.outline``), and their mid nodes (with the centres of ``quad9`` and
the face centres of ``hexahedron27``) as smaller dots than the corners, always
shown, numbered like the corners when numbers are on.

The package's modules: ``common`` (the figure, Axes, palette, legend and what the
pictures share), ``planar`` (meshes in the plane and their node numbers), ``spatial``
(meshes in 3D space; a solid by its visible faces), ``picture`` (:func:`plot_mesh`,
:func:`plot_node_sets`), ``numbering`` (:func:`plot_renumbering`, :func:`plot_sparsity`)
and ``save`` (:func:`save_figure`).

matplotlib is imported inside the functions, so ``import stitchmesh`` (and
``import stitchmesh.plot``) does not need it. Figures are made with
:class:`matplotlib.figure.Figure` and the Agg canvas, not with ``pyplot``: nothing is
shown, no global state is touched, and a figure is freed when it is no longer
referenced. Pass ``ax`` to draw into an Axes of your own (e.g. from ``pyplot.subplots``).

Node numbers are shown 0-based, as everywhere in stitchmesh (the paper counts
from 1); ``number_base=1`` shows the paper's numbering.
"""

from .common import AUTO_NUMBERS_MAX_NODES, require_matplotlib
from .numbering import SPY_MAX_NODES, plot_renumbering, plot_sparsity
from .picture import plot_mesh, plot_node_sets
from .save import FORMATS, save_figure

__all__ = [
    "AUTO_NUMBERS_MAX_NODES",
    "FORMATS",
    "SPY_MAX_NODES",
    "plot_mesh",
    "plot_node_sets",
    "plot_renumbering",
    "plot_sparsity",
    "require_matplotlib",
    "save_figure",
]
