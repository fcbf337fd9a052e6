"""Numbers that describe a mesh's node numbering: bandwidth, half bandwidth, profile."""

from __future__ import annotations

from .mesh import Mesh

__all__ = ["mesh_metrics"]


def mesh_metrics(mesh: Mesh, dofs_per_node: int | None = None) -> dict:
    """Bandwidth, half bandwidth and profile of the node numbering of `mesh`.

    The metrics of :mod:`stitchmesh.renumber`.

    Returns
    -------
    dict
        ``bandwidth`` (max over cells of n_max - n_min, eq. 14),
        ``half_bandwidth`` ((bandwidth + 1) * dofs_per_node, eq. 15),
        ``profile`` and ``dofs_per_node`` (default the space dimension).
    """
    from .renumber import bandwidth, half_bandwidth, profile

    dofs = mesh.dim if dofs_per_node is None else int(dofs_per_node)
    return {"bandwidth": bandwidth(mesh), "half_bandwidth": half_bandwidth(mesh, dofs),
            "profile": profile(mesh), "dofs_per_node": dofs}

