// The L bracket of examples/bracket.toml written for Gmsh: structured hexahedra from
// transfinite quads, recombined and extruded in 2 layers. Built by tests/test_model_lines.py.
t = 0.25;    // thickness
r = 0.3;     // radius of the bolt holes
e = 1e-6;    // tolerance of the bounding boxes that pick the named surfaces
// -- the corner [0, 2.25]^2 with the fillet of radius 0.75: one block, 5 sides
Point(1) = {0, 0, 0};
Point(2) = {2.25, 0, 0};
Point(3) = {2.25, 1.5, 0};
Point(4) = {2.25, 2.25, 0};
Point(5) = {1.5, 2.25, 0};
Point(6) = {0, 2.25, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Circle(3) = {3, 4, 5};
Line(4) = {5, 6};
Line(5) = {6, 1};
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Transfinite Curve{1, 5} = 10;
Transfinite Curve{2, 4} = 7;
Transfinite Curve{3} = 19;
Transfinite Surface{1} = {2, 3, 5, 6};
// -- the vertical arm [0, 1.5] x [2.25, 4]
Point(7) = {1.5, 4, 0};
Point(8) = {0, 4, 0};
Line(6) = {5, 7};
Line(7) = {7, 8};
Line(8) = {8, 6};
Curve Loop(2) = {-4, 6, 7, 8};
Plane Surface(2) = {2};
Transfinite Curve{6, 8} = 8;
Transfinite Curve{7} = 7;
Transfinite Surface{2};
// -- its end [0, 1.5] x [4, 5.5] with a bolt hole at (0.75, 4.75): an O-grid of 4 blocks
Point(9) = {1.5, 5.5, 0};
Point(10) = {0, 5.5, 0};
Point(11) = {0.75, 4.75, 0};
For k In {0:3}
  Point(12 + k) = {0.75 + r * Cos((2 * k - 3) * Pi / 4), 4.75 + r * Sin((2 * k - 3) * Pi / 4), 0};
EndFor
Line(9) = {7, 9};
Line(10) = {9, 10};
Line(11) = {10, 8};
Line(12) = {8, 12};
Line(13) = {7, 13};
Line(14) = {9, 14};
Line(15) = {10, 15};
Circle(16) = {12, 11, 13};
Circle(17) = {13, 11, 14};
Circle(18) = {14, 11, 15};
Circle(19) = {15, 11, 12};
Curve Loop(3) = {-7, 13, -16, -12};
Curve Loop(4) = {9, 14, -17, -13};
Curve Loop(5) = {10, 15, -18, -14};
Curve Loop(6) = {11, 12, -19, -15};
Plane Surface(3) = {3};
Plane Surface(4) = {4};
Plane Surface(5) = {5};
Plane Surface(6) = {6};
Transfinite Curve{9:11, 16:19} = 7;
Transfinite Curve{12:15} = 4;
Transfinite Surface{3:6};
// -- the horizontal arm and its end: copies turned by -90 degrees about (0.75, 0.75)
Geometry.CopyMeshingMethod = 1;
Rotate {{0, 0, 1}, {0.75, 0.75, 0}, -Pi / 2} { Duplicata { Surface{2:6}; } }
Coherence;
Geometry.CopyMeshingMethod = 0;
Recombine Surface{:};
Extrude {0, 0, t} { Surface{:}; Layers{2}; Recombine; }
// -- the named sets
Physical Surface("fillet") = Surface In BoundingBox{1.5-e, 1.5-e, -e, 2.25+e, 2.25+e, t+e};
Physical Surface("bolt_hole_1") = Surface In BoundingBox{0.45-e, 4.45-e, -e, 1.05+e, 5.05+e, t+e};
Physical Surface("bolt_hole_2") = Surface In BoundingBox{4.45-e, 0.45-e, -e, 5.05+e, 1.05+e, t+e};
Physical Surface("zmin") = Surface In BoundingBox{-e, -e, -e, 5.5+e, 5.5+e, e};
Physical Surface("zmax") = Surface In BoundingBox{-e, -e, t-e, 5.5+e, 5.5+e, t+e};
Physical Volume("bracket") = Volume{:};
