// two-discs.geo -- regression-test mesh for the free-collision checks
// (CASES.md, "Closed-form checks": momentum conserved to round-off; energy
// conserved in an elastic collision; Hertz-type contact of two bodies).
// Not a paper case.
//
// Geometry (SI units, m; 2D): two separate discs of radius R = 10 mm,
// centres (-0.015, 0) and (0.015, 0), i.e. 30 mm apart on the x-axis
// (a 10 mm gap between them). The discs share no nodes.
// Mesh: irregular (Delaunay) linear triangles of about lc = 1 mm.
//
// Physical names:
//   Surface "disc_left"  : disc centred at (-0.015, 0)
//   Surface "disc_right" : disc centred at (+0.015, 0)
//   Curve   "disc_left_boundary", "disc_right_boundary" : their rims

DefineConstant[ lc = {1e-3, Name "lc"} ];   // element size [m]

R = 0.01;        // disc radius [m]
D = 0.03;        // centre-to-centre distance [m]

// left disc
Point(1) = {-D/2,     0, 0, lc};   // centre
Point(2) = {-D/2 + R, 0, 0, lc};   // right-most point (faces the other disc)
Point(3) = {-D/2,     R, 0, lc};
Point(4) = {-D/2 - R, 0, 0, lc};
Point(5) = {-D/2,    -R, 0, lc};
Circle(1) = {2, 1, 3};
Circle(2) = {3, 1, 4};
Circle(3) = {4, 1, 5};
Circle(4) = {5, 1, 2};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

// right disc
Point(11) = {D/2,     0, 0, lc};   // centre
Point(12) = {D/2 + R, 0, 0, lc};
Point(13) = {D/2,     R, 0, lc};
Point(14) = {D/2 - R, 0, 0, lc};   // left-most point (faces the other disc)
Point(15) = {D/2,    -R, 0, lc};
Circle(11) = {12, 11, 13};
Circle(12) = {13, 11, 14};
Circle(13) = {14, 11, 15};
Circle(14) = {15, 11, 12};
Curve Loop(2) = {11, 12, 13, 14};
Plane Surface(2) = {2};

Physical Surface("disc_left") = {1};
Physical Surface("disc_right") = {2};
Physical Curve("disc_left_boundary") = {1, 2, 3, 4};
Physical Curve("disc_right_boundary") = {11, 12, 13, 14};

Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 5;          // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
