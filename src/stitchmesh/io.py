"""Reading and writing meshes: VTU, Gmsh 4.1 and 2.2, Abaqus and XDMF (others through meshio).

:func:`write` and :func:`read` are inverses: a mesh written and read back has
array-equal ``points`` (same shape, so the space dimension is kept), array-equal
``cells`` (node and element numbering unchanged) and the same ``cell_type``, in
every format. Named node sets and cell sets are kept as far as each format can
hold them; where it cannot, the behaviour is stated below and is explicit (an
error or a :class:`FormatWarning`), never a silently wrong set.

Formats
-------
===========  =================  =========================================================
format       extensions         what it keeps besides points and cells
===========  =================  =========================================================
``vtu``      ``.vtu``           node sets and cell sets as 0/1 ``point_data`` and
                                ``cell_data`` arrays named ``"set:NAME"`` (any names,
                                overlapping and empty sets)
``gmsh``     ``.msh``           Gmsh 4.1 (the default for ``.msh``). Named physical
                                groups: each cell set is a group of the main cells,
                                each node set a group of ``vertex`` elements; the
                                mesh name. Overlapping and empty sets are kept.
``gmsh22``   (``.msh``)         Gmsh 2.2, chosen with ``file_format="gmsh22"``. The
                                same groups as 4.1, each element once, with its
                                first cell set (overlaps: a FormatWarning).
``abaqus``   ``.inp``           ``*NSET``, ``*ELSET`` and ``*SURFACE`` (facet sets as
                                element faces), plus ``NALL`` and ``EALL``; empty
                                sets are not written (with a warning). Written and
                                read by :mod:`stitchmesh.abaqus` so that CalculiX
                                runs the file unchanged. The dimension is native.
``xdmf``     ``.xdmf``,         XDMF 3 with the data inline in the XML file, or with
             ``.xmf``           ``data_format="HDF"`` in a ``.h5`` file beside it
                                (both atomic, through h5py). Sets as for ``vtu``;
                                the grid is named after the mesh.
===========  =================  =========================================================

Gmsh 4.1 or 2.2
---------------
``.msh`` files are written in Gmsh 4.1 unless ``file_format="gmsh22"`` is given
(``"gmsh41"`` is an alias of ``"gmsh"``). Reading detects the version from the
file. Choose 2.2 only for solvers and converters that read nothing newer than
MSH 2 (legacy converters such as ``dolfin-convert``); choose 4.1 otherwise.
Both keep exactly the same information.

Details of the Gmsh files
-------------------------
* A reserved physical group ``stitchmesh:dim=D[:name=NAME]`` records the space
  dimension ``D`` (Gmsh stores 3 coordinates per node) and the mesh name. It
  holds the main cells in no cell set (every 4.1 entity must be in a group for
  meshio), or, when every cell is in a set, one vertex of its own, so that
  scikit-fem's loader sees no subdomain of every cell. Set names starting with
  ``stitchmesh:`` are reserved.
* A node set and a cell set may not share a name (Gmsh physical names are unique
  in meshio); names may not contain ``"``, ``\\`` or line breaks. Both raise
  ``ValueError`` on writing.
* Gmsh 4.1 attaches groups to entities, not elements: the main cells are split
  into consecutive runs with the same set membership, one entity per run, so the
  element order is unchanged. Every node lies on the first entity. Sets that are
  ranges of cells (as parts stitched one after another give) make few entities;
  a set of every other cell makes one entity per cell (meshio reads such files
  much more slowly). The runs are found from the sets' index arrays (cost of the
  members, never cells x sets); each entity is one element block.
* meshio cannot read MSH 4.1 files in which only some entities belong to
  physical groups (Gmsh's ``Mesh.SaveAll=1``); the error says so.
* Gmsh 2.2 has one physical tag per element: each cell is written once, with
  its first cell set (or the domain group). A mesh with two identical cells
  cannot be written in 2.2 (``ValueError``).
* Facet sets are physical groups of boundary elements of dimension d - 1; the
  groups come in the order cell sets, facet sets, node sets, domain group.

Facet sets in VTU and XDMF are cell arrays ``facets:NAME`` (bit k set when
local facet k of the cell is in the set); an integer cell array ``subarea``
numbers each cell's first cell set from 1. docs/io.md has the details and the
table of the clients tested on these files.

Cells with mid nodes
--------------------
``line3``, ``quad8``, ``quad9``, ``hexahedron20`` and ``hexahedron27`` keep every
node where it was in every format, with these orders in the files:

* VTU and XDMF store VTK's order, which is stitchmesh's.
* Gmsh's order is VTK's for ``line3``, ``quad8`` and ``quad9``; for
  ``hexahedron20`` and ``hexahedron27`` the nodes are permuted to Gmsh's order
  on writing (and back by meshio 5.3.5 on reading): Gmsh's mid-edge nodes follow
  another edge order, and its face centres another face order. The tests read
  the files back with the ``gmsh`` package itself and compare each element's
  nodes, in Gmsh's own order, with Gmsh's reference element.
* Abaqus: the element names and node orders of :mod:`stitchmesh.abaqus`
  (plane, shell and solid elements share VTK's order; 3-node lines list the
  mid node second). ``hexahedron27`` has no Abaqus element and is refused.

Reading other tools' files
--------------------------
The main cells are the cells of the highest topological dimension in the file;
they must all be of one supported type (``line``, ``quad``, ``hexahedron``, or
one of the types with mid nodes above),
otherwise ``ValueError`` names the types found. Lower-dimensional cells are
helpers: in a Gmsh file, a named physical group of them becomes the node set of
their nodes (e.g. a physical surface ``"bottom"`` of a hexahedral mesh); in an
Abaqus file an ``*ELSET`` of helper elements does the same; otherwise they are
dropped. Unnamed physical groups are ignored with a warning. Where the file does
not record the space dimension (VTU, Gmsh not written by stitchmesh), it is the
number of coordinates up to the last one that is not zero everywhere, but at
least the dimension of the cells: a 2D quad mesh exported with ``z = 0`` reads
back as 2D. The mesh name is the file's stem unless the file stores one (Gmsh, VTU's
field data ``stitchmesh:name``, Abaqus ``*HEADING``).
Partitioned Gmsh 4.1 files (Gmsh's and :func:`stitchmesh.partition.write_partitioned`'s)
are read as one mesh; :func:`stitchmesh.partition.read_partitioned` also gives each
cell's partition.
"""

from __future__ import annotations

from pathlib import Path

from .errors import FormatWarning
from .formats import EXTENSIONS, FORMATS, RESULT_FORMATS, read, write, write_results
from .formats.common import (
    SUBAREA_ARRAY,
    check_set_names,
    facet_bitmasks,
    quiet_meshio,
    subarea_ids,
)
from .formats.gmsh import model as _model
from .formats.gmsh41 import SIZE_T
from .formats.gmsh41 import entities_section as gmsh_entities_section
from .formats.gmsh41 import entity_tail as gmsh_entity_tail
from .formats.gmsh41 import write_file as write_gmsh_model
from .formats.meshio_mesh import from_meshio, to_meshio

__all__ = ["EXTENSIONS", "FORMATS", "RESULT_FORMATS", "SIZE_T", "SUBAREA_ARRAY",
           "FormatWarning", "check_set_names", "facet_bitmasks", "from_meshio",
           "gmsh_entities_section", "gmsh_entity_tail", "gmsh_model", "quiet_meshio", "read",
           "subarea_ids", "to_meshio", "write", "write_gmsh_model", "write_results"]


def gmsh_model(mesh, path):
    """What :func:`write` writes to a Gmsh 4.1 file, before it is written: the
    :class:`stitchmesh.formats.gmsh.Model` and its entities."""
    check_set_names(mesh)
    out = _model(mesh, Path(path), "gmsh")
    return out, out.entities
