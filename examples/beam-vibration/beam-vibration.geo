// beam-vibration.geo -- clamped-clamped glass beam of CASES.md (closed-form
// checks): 2 m x 20 mm, first bending frequency f1 = 4.730^2/(2 pi L^2)
// sqrt(E I/(rho A)) = 27.2 Hz in plane stress.
//
// Structured triangles (transfinite, alternating diagonals): ny layers through
// the depth. Constant-strain triangles are stiff in bending (a piecewise
// constant axial strain through the depth); 8 layers keep that error near 1%.
//
// Physical names:
//   Surface "beam"               : the glass beam
//   Curve   "left", "right"      : clamped ends x = 0 and x = L
//   Curve   "top", "bottom"      : faces y = H and y = 0
//   Point   "mid_bottom"/"mid_top": mid-span points on the faces
DefineConstant[ nx = {100, Name "nx"} ];  // columns per half span
DefineConstant[ ny = {8, Name "ny"} ];    // layers through the depth

L = 2.0;    // span  [m]
H = 0.02;   // depth [m]

Point(1) = {0,   0, 0};
Point(2) = {L/2, 0, 0};
Point(3) = {L,   0, 0};
Point(4) = {L,   H, 0};
Point(5) = {L/2, H, 0};
Point(6) = {0,   H, 0};

Line(1) = {1, 2};  Line(2) = {2, 3};  Line(3) = {3, 4};
Line(4) = {4, 5};  Line(5) = {5, 6};  Line(6) = {6, 1};  Line(7) = {2, 5};

Curve Loop(1) = {1, 7, 5, 6};  Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7}; Plane Surface(2) = {2};
Transfinite Curve{1, 2, 4, 5} = nx + 1;
Transfinite Curve{3, 6, 7} = ny + 1;
Transfinite Surface{1} Alternate;
Transfinite Surface{2} Alternate;

Physical Surface("beam") = {1, 2};
Physical Curve("left") = {6};
Physical Curve("right") = {3};
Physical Curve("top") = {4, 5};
Physical Curve("bottom") = {1, 2};
Physical Point("mid_bottom") = {2};
Physical Point("mid_top") = {5};

Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
