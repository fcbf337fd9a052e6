"""``stitchmesh info``: what a mesh file holds and how good it is.

Reads any format meshio reads (as ``stitchmesh stitch`` does). Prints the
number of nodes n (for cells with mid nodes: how many are corners and how many
mid nodes) and elements m, the cell type (with its nodes per element and order:
``quad8`` is "8 nodes, order 2, serendipity"), the named node and cell sets
with their sizes (and the facet sets: element faces, or edges in 2D, with
their numbers of facets), the bandwidth, half bandwidth and profile of the node
numbering (:mod:`stitchmesh.renumber`'s metrics), the element quality
(smallest and largest scaled Jacobian, for cells with mid nodes that of the
curved map at the corner and mid-edge nodes; aspect ratio = longest / shortest
edge of each element, edges measured corner to corner), the number of
connected components and the conformity check
(:func:`stitchmesh.conformity.check_conformity`: boundary nodes that coincide with
other boundary nodes, a sign of parts that were not stitched, and hanging nodes).
"""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import ParameterError

IMPORTS = ("stitchmesh.formats", "stitchmesh.conformity", "stitchmesh.renumbering.metrics",
           "scipy.sparse.csgraph")  # run's imports: see cli


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "info", help="sizes, sets, bandwidth, quality and conformity of a mesh file",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("mesh", type=Path, metavar="MESH", help="a mesh file")
    parser.add_argument("--json", action="store_true", help="print the facts as JSON")
    parser.add_argument("--eps", type=float, default=None,
                        help="coincidence radius of the conformity check; default 1e-4 times "
                             "the shortest boundary edge")
    parser.add_argument("--dofs-per-node", type=int, default=None, metavar="V",
                        help="degrees of freedom per node of the half bandwidth; default the "
                             "space dimension")
    parser.set_defaults(func=run)


def mesh_info(mesh, eps: float | None = None, dofs_per_node: int | None = None) -> dict:
    """The facts ``stitchmesh info`` prints, as a JSON-ready dictionary.

    Keys: ``name``, ``n``, ``m``, ``dim``, ``cell_type``, ``nodes_per_cell``,
    ``order`` (1, or 2 for cells with mid nodes), ``serendipity`` (True for
    ``quad8`` and ``hexahedron20``), ``corner_nodes`` and ``mid_nodes`` (nodes
    that are a corner of some element, and the others: mid-edge nodes, and the
    face and cell centres of ``quad9`` and ``hexahedron27``), ``node_sets``,
    ``cell_sets`` and ``facet_sets`` (name: size; a facet set's size is its
    number of element faces, or edges in 2D), ``bandwidth``, ``half_bandwidth``,
    ``dofs_per_node``, ``profile``, ``quality`` (``scaled_jacobian_min``,
    ``scaled_jacobian_max``, ``aspect_ratio_min``, ``aspect_ratio_max``; None
    where they do not apply: no Jacobian for lines or for quads in 3D, no
    aspect ratio for lines), ``components`` and ``conformity``.
    """
    import numpy as np  # here, not at the top: --help starts without numpy (see cli/__init__)
    from scipy.sparse.csgraph import connected_components

    from ..cells import cell_type_info
    from ..conformity import check_conformity
    from ..quality import edge_lengths, scaled_jacobians
    from ..renumbering.metrics import mesh_metrics
    from ..topology import node_adjacency

    if dofs_per_node is not None and dofs_per_node < 1:
        raise ParameterError(f"--dofs-per-node: expected a positive integer, got {dofs_per_node}")
    metrics = mesh_metrics(mesh, dofs_per_node)
    quality = {"scaled_jacobian_min": None, "scaled_jacobian_max": None,
               "aspect_ratio_min": None, "aspect_ratio_max": None}
    info = cell_type_info(mesh.cell_type)
    if info.dim > 1 and mesh.dim == info.dim:
        jacobians = scaled_jacobians(mesh.points, mesh.cells, mesh.cell_type)
        quality["scaled_jacobian_min"] = _finite(jacobians.min())
        quality["scaled_jacobian_max"] = _finite(jacobians.max())
    if info.dim > 1:
        lengths = edge_lengths(mesh.points, mesh.cells, mesh.cell_type)
        with np.errstate(divide="ignore"):
            ratio = lengths.max(axis=1) / lengths.min(axis=1)
        quality["aspect_ratio_min"] = _finite(ratio.min())
        quality["aspect_ratio_max"] = _finite(ratio.max())
    corner_nodes = int(np.unique(mesh.cells[:, : info.corners]).size)
    conformity = check_conformity(mesh, eps)
    components, _ = connected_components(node_adjacency(mesh), directed=False)
    return {
        "name": mesh.name,
        "n": mesh.n,
        "m": mesh.m,
        "dim": mesh.dim,
        "cell_type": mesh.cell_type,
        "nodes_per_cell": info.nodes_per_cell,
        "order": info.order,
        "serendipity": info.is_serendipity,
        "corner_nodes": corner_nodes,
        "mid_nodes": mesh.n - corner_nodes,
        "node_sets": {name: int(v.size) for name, v in sorted(mesh.node_sets.items())},
        "cell_sets": {name: int(v.size) for name, v in sorted(mesh.cell_sets.items())},
        "facet_sets": {name: len(v) for name, v in sorted(mesh.facet_sets.items())},
        "bandwidth": metrics["bandwidth"],
        "half_bandwidth": metrics["half_bandwidth"],
        "dofs_per_node": metrics["dofs_per_node"],
        "profile": metrics["profile"],
        "quality": quality,
        "components": int(components),
        "conformity": {**conformity.to_dict(), "summary": conformity.summary()},
    }


def _finite(value) -> float | None:
    """`value` as a float, None when it is not finite (JSON holds no NaN or Infinity)."""
    value = float(value)
    return value if math.isfinite(value) else None


def _sets(sets: dict) -> str:
    return ", ".join(f"{name} ({size})" for name, size in sets.items()) or "none"


def _range(low, high) -> str:
    if low is None and high is None:
        return "n/a"
    return ", ".join(f"{word} {'not finite' if v is None else format(v, '.4g')}"
                     for word, v in (("min", low), ("max", high)))


def format_info(data: dict, path) -> str:
    """The text ``stitchmesh info`` prints for `data` from :func:`mesh_info`."""
    quality = data["quality"]
    nodes, cells = str(data["n"]), f"{data['m']} {data['cell_type']}"
    if data["order"] > 1:
        centres = not data["serendipity"] and data["cell_type"] != "line3"  # quad9, hex27
        others = "mid and centre nodes" if centres else "mid nodes"
        nodes += f" ({data['corner_nodes']} corner nodes, {data['mid_nodes']} {others})"
        kind = ", serendipity" if data["serendipity"] else ""
        cells += f" ({data['nodes_per_cell']} nodes, order {data['order']}{kind})"
    rows = [
        ("mesh", f"{data['name']!r} ({path})"),
        ("nodes n", nodes),
        ("elements m", f"{cells}, space dimension {data['dim']}"),
        ("node sets", _sets(data["node_sets"])),
        ("cell sets", _sets(data["cell_sets"])),
        ("facet sets", _sets(data["facet_sets"])),
        ("bandwidth", f"{data['bandwidth']} (max n_max - n_min over the elements)"),
        ("half bandwidth", f"{data['half_bandwidth']} ((bandwidth + 1) * V, "
                           f"V = {data['dofs_per_node']})"),
        ("profile", str(data["profile"])),
        ("scaled Jacobian", _range(quality["scaled_jacobian_min"],
                                   quality["scaled_jacobian_max"])),
        ("aspect ratio", _range(quality["aspect_ratio_min"], quality["aspect_ratio_max"])),
        ("components", str(data["components"])),
        ("conformity", data["conformity"]["summary"]),
    ]
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"{label.ljust(width)}  {value}" for label, value in rows)


def run(args) -> int:
    from .common import json_text, progress_factory, read_mesh

    progress = progress_factory(args.quiet)
    with progress("reading", None):
        mesh = read_mesh(args.mesh)
    with progress("checking", None):
        data = mesh_info(mesh, args.eps, args.dofs_per_node)
    if args.json:
        print(json_text(data), end="")
    else:
        print(format_info(data, args.mesh))
    return 0
