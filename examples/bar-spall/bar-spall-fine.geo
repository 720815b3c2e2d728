// bar-spall-fine.geo -- (finer variant of bar-spall.geo, lc = 0.35e-3)
// 1D-like spall / cohesive-energy check (CASES.md,
// "Closed-form checks": a bar pulled apart dissipates Gf per unit crack area).
// Not a paper case; it supports the cohesive-energy test of METHOD.md Sec. 4.
//
// Glass bar 20 mm x 2 mm (x 0..0.02, y 0..0.002), SI units (m), 2D,
// linear triangles, irregular (Delaunay) mesh.
// The bar is built from two surfaces that share the vertical line x = 0.01,
// so the mesh always has a straight line of element edges at mid-length,
// above a V-notch: a crack along it has a known area (1.6 mm x thickness).
//
// Physical names:
//   Surface "bar"    : the whole bar (both halves), glass
//   Curve   "left"   : end face x = 0
//   Curve   "right"  : end face x = 0.02
//   Curve   "middle" : internal line x = 0.01 (the predefined crack plane;
//                      tagged only so it can be located; not a boundary)
//
// Mesh size: lc (m); impact -fdem_mesh_parameters lc=... overrides it. At lc <= 0.3 mm,
// about the cohesive length E Gf/ft^2 = 0.31 mm, the running crack tip damages
// the joints beside its path too and the dissipation exceeds Gf x area by 1-2%.



DefineConstant[ lc = {0.35e-3, Name "lc"} ];  // element size [m] (finer)

L = 0.02;    // bar length [m]
H = 0.002;   // bar depth  [m]
a = 0.4e-3;  // depth of the V-notch at mid-length, bottom face [m]
w = 0.1e-3;  // half-width of each notch mouth [m]
ln = lc;     // element size at the notch [m]
// A V-notch at x = L/2 localises the crack on the ligament x = L/2,
// a <= y <= H (length H - a = 1.6 mm): without it every vertical edge of the
// uniformly stretched bar reaches ft at the same time. One notch, not two:
// two cracks meeting mid-depth branch at the meeting point.

Point(1) = {0,       0,     0, lc};
Point(2) = {L/2 - w, 0,     0, ln};
Point(3) = {L/2,     a,     0, ln};
Point(4) = {L/2 + w, 0,     0, ln};
Point(5) = {L,       0,     0, lc};
Point(6) = {L,       H,     0, lc};
Point(8) = {L/2,     H,     0, ln};
Point(10) = {0,      H,     0, lc};

Line(1) = {1, 2};  Line(2) = {2, 3};  Line(3) = {3, 4};  Line(4) = {4, 5};   // bottom with notch
Line(5) = {5, 6};                                                            // right end
Line(6) = {6, 8};  Line(9) = {8, 10};                                        // top
Line(10) = {10, 1};                                                          // left end
Line(11) = {3, 8};                                                           // ligament x = L/2

Curve Loop(1) = {1, 2, 11, 9, 10};
Plane Surface(1) = {1};      // left half
Curve Loop(2) = {3, 4, 5, 6, -11};
Plane Surface(2) = {2};      // right half

Physical Surface("bar") = {1, 2};
Physical Curve("left") = {10};
Physical Curve("right") = {5};
Physical Curve("middle") = {11};
Physical Curve("top") = {6, 9};
Physical Curve("bottom") = {1, 2, 3, 4};

Mesh.Algorithm = 5;          // Delaunay: irregular triangles (6, Frontal-Delaunay,
                             // gives near-equilateral rows in this thin strip)
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
Mesh.MeshSizeExtendFromBoundary = 1;
