// beam-short.geo -- regression-test mesh: a shortened, coarse version of the
// paper's beam impact cases C1/C2 (Chen, Chan & Yang 2016, Sec. 4.1.1-4.1.2).
//
// Geometry (SI units, m; 2D):
//   glass beam 200 mm x 20 mm, x in [-0.1, 0.1], y in [-0.02, 0]; both ends
//   clamped through physical curves "left"/"right" (no support bodies);
//   point A = (0, -0.02): beam bottom at mid-span (a mesh node);
//   steel disc projectile, radius R = 25 mm (as in C1/C2), centre
//   (0, R + gap), initial gap `gap` = 0.05 mm above the beam top;
//   point B = (0, gap): lowest point of the projectile (a mesh node).
//
// Mesh: irregular (Delaunay) linear triangles; h_fine = 1 mm for |x| < Xf =
//   15 mm through the full depth, linear growth over Xt = 15 mm to
//   h_far = 4 mm elsewhere. Projectile: 1 mm along its lower half boundary,
//   growing to 5 mm inside and at the top. With gmsh 4.8.4: glass 2,478,
//   projectile 502, 2,980 triangles in all.
//
// Physical names:
//   Surface "glass"        : the beam (FEM-DEM glass)
//   Surface "projectile"   : the disc (no fracture)
//   Curve   "left", "right": beam end faces x = -0.1, x = +0.1 (clamped)
//   Curve   "beam_top"     : beam top face y = 0
//   Curve   "beam_bottom"  : beam bottom face y = -0.02
//   Curve   "projectile_boundary" : the disc's circumference
//   Point   "A"            : (0, -0.02), beam bottom at mid-span
//   Point   "B"            : (0, gap), projectile point nearest the beam
// (Physical points are written as 1-node elements, gmsh type 15.)

// ---- parameters -----------------------------------------------------------
Lb = 0.2;         // beam length [m]
H  = 0.02;        // beam depth [m]
R  = 0.025;       // projectile radius [m]
DefineConstant[ gap    = {0.05e-3, Name "gap"} ];    // initial gap [m]
DefineConstant[ h_fine = {1e-3,    Name "h_fine"} ]; // impact-zone size [m]
DefineConstant[ h_far  = {4e-3,    Name "h_far"} ];  // far-field size [m]
Xf    = 0.015;    // fine zone |x| < Xf [m]
Xt    = 0.015;    // grading length [m]
h_pb  = h_fine;   // projectile boundary size, lower half [m]
h_pin = 5e-3;     // projectile interior / top size [m]
d_p   = 0.006;    // distance over which projectile size grows [m]

lc = h_far;       // characteristic size (sizes come from the fields)

x0 = -Lb/2; x1 = Lb/2; yb = -H; yt = 0;

// ---- glass beam -------------------------------------------------------------
Point(1) = {x0, yb, 0, lc};
Point(2) = {0,  yb, 0, lc};   // A
Point(3) = {x1, yb, 0, lc};
Point(4) = {x1, yt, 0, lc};
Point(5) = {0,  yt, 0, lc};   // beam top at mid-span
Point(6) = {x0, yt, 0, lc};

Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};
Line(3) = {3, 4};   // right end
Line(4) = {4, 5};   // top
Line(5) = {5, 6};
Line(6) = {6, 1};   // left end

Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};          // glass

// ---- projectile -------------------------------------------------------------
yc = gap + R;
Point(20) = {0,  yc, 0, lc};     // centre
Point(21) = {0,  gap, 0, lc};    // B (bottom)
Point(22) = {R,  yc, 0, lc};
Point(23) = {0,  yc + R, 0, lc};
Point(24) = {-R, yc, 0, lc};

Circle(21) = {21, 20, 22};       // lower right quarter
Circle(22) = {22, 20, 23};       // upper right
Circle(23) = {23, 20, 24};       // upper left
Circle(24) = {24, 20, 21};       // lower left

Curve Loop(2) = {21, 22, 23, 24};
Plane Surface(2) = {2};          // projectile

// ---- physical groups ------------------------------------------------------
Physical Surface("glass") = {1};
Physical Surface("projectile") = {2};
Physical Curve("left") = {6};
Physical Curve("right") = {3};
Physical Curve("beam_top") = {4, 5};
Physical Curve("beam_bottom") = {1, 2};
Physical Curve("projectile_boundary") = {21, 22, 23, 24};
Physical Point("A") = {2};
Physical Point("B") = {21};

// ---- mesh size fields -------------------------------------------------------
// glass: h_fine inside |x| < Xf (full depth), linear growth to h_far over Xt
Field[1] = Box;
Field[1].VIn = h_fine;
Field[1].VOut = h_far;
Field[1].XMin = -Xf;  Field[1].XMax = Xf;
Field[1].YMin = yb - 1; Field[1].YMax = yt + 1;
Field[1].Thickness = Xt;
Field[2] = Restrict;
Field[2].InField = 1;
Field[2].PointsList = {1:6};
Field[2].CurvesList = {1:6};
Field[2].SurfacesList = {1};

// projectile: h_pb on the lower half boundary, growing to h_pin over d_p
Field[3] = Distance;
Field[3].CurvesList = {21, 24};
Field[3].NumPointsPerCurve = 200;
Field[4] = Threshold;
Field[4].InField = 3;
Field[4].SizeMin = h_pb;
Field[4].SizeMax = h_pin;
Field[4].DistMin = 0;
Field[4].DistMax = d_p;
Field[5] = Restrict;
Field[5].InField = 4;
Field[5].PointsList = {21:24};
Field[5].CurvesList = {21:24};
Field[5].SurfacesList = {2};

Field[6] = Min;
Field[6].FieldsList = {2, 5};
Background Field = 6;

Mesh.MeshSizeFromPoints = 0;          // sizes come from the fields only
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 5;                   // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
