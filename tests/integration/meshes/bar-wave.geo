// bar-wave.geo -- regression-test mesh for the 1D wave-speed check
// (CASES.md, "Closed-form checks": bar wave speed sqrt(E/rho) = 5,292 m/s
// for glass, plane-stress P-wave 5,401 m/s). Not a paper case.
//
// Glass bar 100 mm x 2 mm (x 0..0.1, y 0..0.002), SI units (m), 2D,
// linear triangles, irregular (Delaunay) mesh of about lc = 0.5 mm.
//
// Physical names:
//   Surface "bar"    : the bar (glass)
//   Curve   "left"   : end face x = 0   (loaded / struck end)
//   Curve   "right"  : end face x = 0.1
//   Curve   "top"    : y = 0.002
//   Curve   "bottom" : y = 0

DefineConstant[ lc = {0.5e-3, Name "lc"} ];   // element size [m]

L = 0.1;     // bar length [m]
H = 0.002;   // bar depth  [m]

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};

Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left

Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Physical Surface("bar") = {1};
Physical Curve("left") = {4};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("bottom") = {1};

Mesh.Algorithm = 5;          // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
