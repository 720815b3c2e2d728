// beam-vibration-coarse.geo -- (coarse variant of beam-vibration.geo, for
// fast tests: lc = 10 mm, 2 elements through the depth, about 800 triangles)
// clamped-clamped glass beam, first bending frequency
// (CASES.md, "Closed-form checks": f1 = 4.730^2/(2 pi L^2) sqrt(EI/(rho A)),
// about 27.2 Hz for this 2 m x 20 mm glass beam, 27.8 Hz with E/(1-nu^2)).
// Same beam as the paper's Sec. 4.1 (C1-C3) but without projectile/supports.
//
// Beam 2 m x 20 mm (x 0..2, y 0..0.02), SI units (m), 2D, linear triangles,
// irregular (Delaunay) mesh of about lc. With lc = 5 mm: 4 elements through
// the depth, about 3,900 triangles (that is beam-vibration.geo; this file
// uses lc = 10 mm).
//
// Physical names:
//   Surface "beam"       : the beam (glass)
//   Curve   "left"       : end face x = 0  (clamped)
//   Curve   "right"      : end face x = 2  (clamped)
//   Curve   "top"        : y = 0.02
//   Curve   "bottom"     : y = 0
//   Point   "mid_bottom" : (1, 0), a mesh node at mid-span on the bottom
//   Point   "mid_top"    : (1, 0.02), a mesh node at mid-span on the top
// (The two physical points are written as 1-node elements, gmsh type 15.)

DefineConstant[ lc = {10e-3, Name "lc"} ];  // element size [m] (coarse)

L = 2.0;    // span  [m]
H = 0.02;   // depth [m]

Point(1) = {0,   0, 0, lc};
Point(2) = {L/2, 0, 0, lc};   // mid-span, bottom
Point(3) = {L,   0, 0, lc};
Point(4) = {L,   H, 0, lc};
Point(5) = {L/2, H, 0, lc};   // mid-span, top
Point(6) = {0,   H, 0, lc};

Line(1) = {1, 2};   // bottom, left half
Line(2) = {2, 3};   // bottom, right half
Line(3) = {3, 4};   // right end
Line(4) = {4, 5};   // top, right half
Line(5) = {5, 6};   // top, left half
Line(6) = {6, 1};   // left end

Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};

Physical Surface("beam") = {1};
Physical Curve("left") = {6};
Physical Curve("right") = {3};
Physical Curve("top") = {4, 5};
Physical Curve("bottom") = {1, 2};
Physical Point("mid_bottom") = {2};
Physical Point("mid_top") = {5};

Mesh.Algorithm = 5;          // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
