// beam-half.geo -- the left half of examples/beam-vibration (2 m x 20 mm
// clamped-clamped glass beam), for the frequency tests: the first mode is
// symmetric, so the half beam with the mid-span face x = 1 held in x ("mid",
// -fdem_fix_x) has the same first frequency at half the cost.
// Structured triangles, alternating diagonals, 2.5 mm x 2.5 mm cells.
DefineConstant[ nx = {400, Name "nx"} ];  // columns over the half span (2.5 mm)
DefineConstant[ ny = {8, Name "ny"} ];    // layers through the depth
L = 2.0;  H = 0.02;
Point(1) = {0, 0, 0};  Point(2) = {L/2, 0, 0};  Point(3) = {L/2, H, 0};  Point(4) = {0, H, 0};
Line(1) = {1, 2};  Line(2) = {2, 3};  Line(3) = {3, 4};  Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};  Plane Surface(1) = {1};
Transfinite Curve{1, 3} = nx + 1;
Transfinite Curve{2, 4} = ny + 1;
Transfinite Surface{1} Alternate;
Physical Surface("beam") = {1};
Physical Curve("left") = {4};
Physical Curve("mid") = {2};
Physical Curve("bottom") = {1};
Physical Curve("top") = {3};
Mesh.ElementOrder = 1;
