"""Every numerical tolerance of stitchmesh, in one place.

All are relative to a length of the mesh at hand, so that results do not depend
on the unit of length.
"""

STITCH_EPS_RELATIVE = 1e-4
"""Default coincidence radius ``eps`` of criterion (2), as a fraction of the
smallest element edge length of the two parts being stitched."""

MIN_EDGE_RELATIVE = 1e-10
"""Shortest element edge of a model's part, as a fraction of its largest coordinate or
extent: the coincidence radius (``STITCH_EPS_RELATIVE`` of it) then spans some fifty
rounding units of the coordinates, so coincident nodes placed by different transforms
are still found (a box of ``size = [1e-300, 1, 1]`` was built with eps = 0 and infinite
aspect ratios)."""

SIDE_MATCH_RELATIVE = 0.05
"""Matched divisions (:mod:`stitchmesh.model.divisions`): two sides of different
subareas with coincident end points are the same side (glued) when the points
at half their lengths lie closer than this fraction of the longer one. Trial
meshes of a curved side at different counts differ by far less (a quarter
circle in four chords: 1 %); a straight side and an arc between the same ends
differ by far more (20 % for a quarter circle)."""

TOUCH_RELATIVE = 0.1
"""A boundary facet with a node that found no partner, lying on a facet of the
other part that faces it, closer than this fraction of the finest local length
(facet sides, cell thickness), is a sign of a non-conforming interface: the
parts touch, but their node grids differ."""

CURVED_TOUCH_RELATIVE = 0.3
"""The same test for two facets that share a node (the parts are joined there)
but are not glued to each other, with this fraction of their length (the
shorter of the two facets' longest sides) instead: where two parts are already
joined, a facet that runs on against the other part's boundary means
differently divided sides. Curved sides need the larger fraction: straight
facets (chords) of one arc divided in two ways lie apart by up to about a fifth
of their length (a quarter circle in one facet against two), far more than a
tenth of a thin cell. Every corner of the facet must lie within this fraction of
the longer facet's length of the other one, too: so the two sides of a wedge
that opens from the shared node are not taken for a mismatch unless the wedge is
thinner than about 17 degrees."""

FACING_COSINE = 0.9
"""Two boundary facets face each other when the cosine of the angle between one
normal and the reverse of the other exceeds this (about 26 degrees): a curved
surface divided differently on its two sides still qualifies."""

JOINED_FACING_COSINE = 0.8
"""The same for a facet that shares a node with the other part (about 37
degrees): a quarter circle in one facet against three or four still qualifies.
The price: where two parts meet at a node or an edge and their free sides
leave a wedge thinner than about 17 degrees (see ``CURVED_TOUCH_RELATIVE``),
the wedge is taken for a non-conforming interface (a wedge that thin is
nearly a crack, which stitching cannot model: criterion (2) would merge its
faces' nodes)."""

MIN_SCALED_JACOBIAN = 1e-10
"""Cells whose smallest corner scaled Jacobian is at or below this value are
degenerate (or, below zero, inverted) and are rejected."""

FEATURE_ANGLE_DEGREES = 30.0
"""Two boundary faces that meet at an edge fold there (the edge is a *feature
edge*, a line of the shape) when their outward normals differ by more than this
angle; likewise a boundary line (the 2D boundary polygon, a 3D feature line, a
bar of a frame) has a corner at a node where its direction turns by more than
this angle. An arc divided into segments of less than this angle stays one
edge; a coarser one is split at its nodes."""

# -- the finite element solution (stitchmesh.fem) --

PLANE_RELATIVE = 1e-8
"""A node set is a symmetry plane x = c (or y, z) when its nodes' spread along that
axis is at most this fraction of the mesh's largest extent."""

SINGULAR_PIVOT_RELATIVE = 1e-12
"""A factorization is singular (a support missing) when a pivot falls below this
fraction of its diagonal entry (Cholesky: ``L_ii² / A_ii``) or of the largest
diagonal entry (LU: ``|U_ii| / max |A_jj|``)."""

AMG_RELATIVE_RESIDUAL = 1e-10
"""The algebraic-multigrid CG solver stops when ``||b - A x|| <= 1e-10 ||b||``: the
displacements then agree with the direct solvers' to about 1e-11 of their largest value on
the tested meshes (``tests/test_solvers.py``), far below discretisation errors."""

RIGID_MODE_RELATIVE = 1e-12
"""A rigid-body motion of a part is free (the supports do not hold it) when at most this
share of its size (the sum of squares of its DOF values, coordinates divided by the part's
extent) lies at the fixed DOFs. A motion held at one DOF of a part of a million nodes has a
share of about 1e-7; a free one, round-off (1e-16)."""

SUPPORT_VALUE_RELATIVE = 1e-12
"""Two supports that fix the same DOF agree when their values differ by at most this
fraction of the larger; otherwise they conflict and the problem is refused."""
