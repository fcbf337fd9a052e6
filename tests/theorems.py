"""Theorems 1 and 2 of the paper checked step by step on a stitching sequence (shared by
the tests of linear and quadratic parts), and the lattice that random compositions of
blocks are drawn on."""

import warnings

import numpy as np

from stitchmesh.stitch import DisconnectedWarning, HingeWarning, find_coincident_nodes, join


def reference_join(a, b, a_nodes, b_nodes):
    """Theorem 2 written out with loops, 0-based, as the paper states it."""
    partner = dict(zip(b_nodes.tolist(), a_nodes.tolist(), strict=True))
    numbers = []
    for i in range(b.n):
        if i in partner:
            numbers.append(partner[i])
        else:
            z = sum(1 for j in b_nodes if j < i)
            numbers.append(i + a.n - z)
    numbers = np.array(numbers)
    points = np.vstack([a.points] + [b.points[i] for i in range(b.n) if i not in partner])
    cells = np.vstack([a.cells, numbers[b.cells]])
    return points, cells


def unique_rows(points):
    return np.unique(np.round(points * 1e8).astype(np.int64), axis=0)


def stitch_checking_theorems(parts):
    """Stitch `parts` in order, checking Theorems 1 and 2 at every step; return the mesh.

    Also checks that every original coordinate is in the result exactly once.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DisconnectedWarning)  # partial unions may be apart
        warnings.simplefilter("ignore", HingeWarning)  # or touch along an edge only
        mesh = parts[0]
        for part in parts[1:]:
            coincidence = find_coincident_nodes(mesh, part)
            result = join(mesh, part, coincidence)
            # Theorem 1: m = m1 + m2, n = n1 + n2 - q
            assert result.m == mesh.m + part.m
            assert result.n == mesh.n + part.n - coincidence.q
            # Theorem 2: the exact numbering rule
            points, cells = reference_join(mesh, part, coincidence.a_nodes,
                                           coincidence.b_nodes)
            np.testing.assert_array_equal(result.points, points)
            np.testing.assert_array_equal(result.cells, cells)
            result.validate()
            mesh = result
    everything = unique_rows(np.vstack([p.points for p in parts]))
    assert mesh.n == len(everything)
    np.testing.assert_array_equal(unique_rows(mesh.points), everything)
    assert mesh.m == sum(p.m for p in parts)
    return mesh


def draw_lattice(draw, st, extent: int):
    """A 2D or 3D lattice of extent**dim unit cells, with 1 to 3 divisions per lattice
    line: (dim, divisions per axis and line, every cell's integer corner), drawn with
    hypothesis's `draw` from the strategies module `st`."""
    dim = draw(st.sampled_from([2, 3]))
    divisions = [draw(st.lists(st.integers(1, 3), min_size=extent, max_size=extent))
                 for _ in range(dim)]
    cells = [tuple(int(c) for c in np.unravel_index(i, (extent,) * dim))
             for i in range(extent**dim)]
    return dim, divisions, cells
