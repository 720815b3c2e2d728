// beam-elastic.geo -- paper cases C1/C2 (Chen, Chan & Yang 2016, Sec. 4.1.1
// elastic impact at 0.5 m/s, Sec. 4.1.2 fracture at 5.85 m/s), mesh A.
// The same file is copied as examples/beam-cone/beam-cone.geo.
//
// Geometry (SI units, m; 2D; plane stress, unit thickness in the solver):
//   glass beam 2 m x 20 mm, x in [-1, 1], y in [-0.02, 0];
//   point A = (0, -0.02): bottom surface at mid-span (a mesh node);
//   steel disc projectile, radius 25 mm, centre (0, R + gap) with an initial
//   gap `gap` = 0.05 mm above the beam top at mid-span;
//   point B = (0, gap): lowest point of the projectile (a mesh node);
//   two steel U-channel supports ("rigid channels"): flanges of length
//   Ls = 50 mm lying on the top and bottom faces of the last 50 mm of the
//   beam, and a web against the beam end face; thickness ts = 10 mm.
//   The supports touch the glass (zero gap) but are separate bodies: they
//   share no nodes with the glass (contact only).
//
// Mesh A (paper: 26,976 elements in the beam, 0.5 mm in the impact zone):
//   irregular (Delaunay) linear triangles; h_fine = 0.5 mm for |x| < Xf
//   through the full depth, linear grading over Xt to h_far = 5 mm
//   (4 elements through the depth) in the far field. Xf = 45.3 mm was tuned
//   so that the glass has 26,904 triangles with gmsh 4.8.4 (paper: 26,976,
//   -0.3%); projectile about 2,060, supports 252 triangles.
//   Projectile: 0.5 mm along its lower half boundary, grading to 3 mm
//   inside and at the top. Supports: 5 mm.
//
// Physical names:
//   Surface "glass"          : the beam (FEM-DEM glass)
//   Surface "projectile"     : the steel disc (no fracture)
//   Surface "supports"       : both U-channels (steel, no fracture)
//   Curve   "left", "right"  : beam end faces x = -1, x = +1
//   Curve   "beam_top"       : beam top face y = 0 (whole length)
//   Curve   "beam_bottom"    : beam bottom face y = -0.02 (whole length)
//   Curve   "support_fixed"  : outer faces of the U-channels (top of the
//                              upper flange, bottom of the lower flange,
//                              outside of the web); held fixed
//   Curve   "projectile_boundary" : the disc's circumference
//   Point   "A"              : (0, -0.02), beam bottom at mid-span
//   Point   "B"              : (0, gap), projectile point nearest the beam
// (Physical points are written as 1-node elements, gmsh type 15.)

// ---- parameters -----------------------------------------------------------
Lb  = 2.0;        // beam length [m]
H   = 0.02;       // beam depth [m]
R   = 0.025;      // projectile radius [m]
DefineConstant[ gap = {0.05e-3, Name "gap"} ];  // initial projectile gap [m]
Ls  = 0.05;       // support flange length (overlap with the beam) [m]
ts  = 0.01;       // support flange / web thickness [m]

DefineConstant[ h_fine = {0.5e-3, Name "h_fine"} ]; // impact-zone size [m]
DefineConstant[ h_far  = {5e-3,   Name "h_far"} ];  // far-field size [m]
DefineConstant[ Xf     = {0.0453, Name "Xf"} ];     // fine zone |x| < Xf [m]
DefineConstant[ Xt     = {0.10,   Name "Xt"} ];     // grading length [m]
h_pb  = h_fine;   // projectile boundary size, lower half [m]
h_pin = 3e-3;     // projectile interior / top size [m]
d_p   = 0.012;    // distance over which projectile size grows [m]
h_sup = 5e-3;     // support size [m]

lc = h_far;       // nominal characteristic size (sizes come from fields)

x0 = -Lb/2; x1 = Lb/2; yb = -H; yt = 0;
xs0 = x0 + Ls; xs1 = x1 - Ls;   // inner ends of the support flanges

// ---- glass beam --------------------------------------------------------------
// bottom: x0 -> xs0 -> 0 (A) -> xs1 -> x1 ; top likewise (split where the
// support flanges end and at mid-span)
Point(1)  = {x0,  yb, 0, lc};
Point(2)  = {xs0, yb, 0, lc};
Point(3)  = {0,   yb, 0, lc};   // A
Point(4)  = {xs1, yb, 0, lc};
Point(5)  = {x1,  yb, 0, lc};
Point(6)  = {x1,  yt, 0, lc};
Point(7)  = {xs1, yt, 0, lc};
Point(8)  = {0,   yt, 0, lc};   // beam top at mid-span
Point(9)  = {xs0, yt, 0, lc};
Point(10) = {x0,  yt, 0, lc};

Line(1)  = {1, 2};    // bottom
Line(2)  = {2, 3};
Line(3)  = {3, 4};
Line(4)  = {4, 5};
Line(5)  = {5, 6};    // right end
Line(6)  = {6, 7};    // top
Line(7)  = {7, 8};
Line(8)  = {8, 9};
Line(9)  = {9, 10};
Line(10) = {10, 1};   // left end

Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
Plane Surface(1) = {1};          // glass

// ---- projectile ---------------------------------------------------------------
yc = gap + R;                     // centre height
Point(20) = {0,  yc, 0, lc};     // centre
Point(21) = {0,  gap, 0, lc};    // B (bottom)
Point(22) = {R,  yc, 0, lc};     // right
Point(23) = {0,  yc + R, 0, lc}; // top
Point(24) = {-R, yc, 0, lc};     // left

Circle(21) = {21, 20, 22};       // lower right quarter
Circle(22) = {22, 20, 23};       // upper right
Circle(23) = {23, 20, 24};       // upper left
Circle(24) = {24, 20, 21};       // lower left

Curve Loop(2) = {21, 22, 23, 24};
Plane Surface(2) = {2};          // projectile

// ---- supports (U-channels) ----------------------------------------------------
// left channel: outline counter-clockwise
Point(31) = {x0 - ts, yb - ts, 0, lc};
Point(32) = {xs0,     yb - ts, 0, lc};
Point(33) = {xs0,     yb,      0, lc};
Point(34) = {x0,      yb,      0, lc};   // same position as Point 1 (distinct)
Point(35) = {x0,      yt,      0, lc};   // same position as Point 10
Point(36) = {xs0,     yt,      0, lc};
Point(37) = {xs0,     yt + ts, 0, lc};
Point(38) = {x0 - ts, yt + ts, 0, lc};
Line(31) = {31, 32};   // outer bottom      (fixed)
Line(32) = {32, 33};   // lower flange tip
Line(33) = {33, 34};   // on beam bottom
Line(34) = {34, 35};   // against beam end
Line(35) = {35, 36};   // on beam top
Line(36) = {36, 37};   // upper flange tip
Line(37) = {37, 38};   // outer top         (fixed)
Line(38) = {38, 31};   // outer web         (fixed)
Curve Loop(3) = {31, 32, 33, 34, 35, 36, 37, 38};
Plane Surface(3) = {3};

// right channel: mirror image
Point(41) = {x1 + ts, yb - ts, 0, lc};
Point(42) = {x1 + ts, yt + ts, 0, lc};
Point(43) = {xs1,     yt + ts, 0, lc};
Point(44) = {xs1,     yt,      0, lc};
Point(45) = {x1,      yt,      0, lc};   // same position as Point 6 (distinct)
Point(46) = {x1,      yb,      0, lc};   // same position as Point 5
Point(47) = {xs1,     yb,      0, lc};
Point(48) = {xs1,     yb - ts, 0, lc};
Line(41) = {41, 42};   // outer web         (fixed)
Line(42) = {42, 43};   // outer top         (fixed)
Line(43) = {43, 44};   // upper flange tip
Line(44) = {44, 45};   // on beam top
Line(45) = {45, 46};   // against beam end
Line(46) = {46, 47};   // on beam bottom
Line(47) = {47, 48};   // lower flange tip
Line(48) = {48, 41};   // outer bottom      (fixed)
Curve Loop(4) = {41, 42, 43, 44, 45, 46, 47, 48};
Plane Surface(4) = {4};

// ---- physical groups ------------------------------------------------------
Physical Surface("glass") = {1};
Physical Surface("projectile") = {2};
Physical Surface("supports") = {3, 4};
Physical Curve("left") = {10};
Physical Curve("right") = {5};
Physical Curve("beam_top") = {6, 7, 8, 9};
Physical Curve("beam_bottom") = {1, 2, 3, 4};
Physical Curve("support_fixed") = {31, 37, 38, 41, 42, 48};
Physical Curve("projectile_boundary") = {21, 22, 23, 24};
Physical Point("A") = {3};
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
Field[2].PointsList = {1:10};
Field[2].CurvesList = {1:10};
Field[2].SurfacesList = {1};

// projectile: h_pb on the lower half boundary, growing to h_pin over d_p
Field[3] = Distance;
Field[3].CurvesList = {21, 24};
Field[3].NumPointsPerCurve = 400;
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

// supports: uniform h_sup
Field[6] = Box;
Field[6].VIn = h_sup;  Field[6].VOut = h_sup;
Field[6].XMin = -10; Field[6].XMax = 10; Field[6].YMin = -10; Field[6].YMax = 10;
Field[7] = Restrict;
Field[7].InField = 6;
Field[7].PointsList = {31:38, 41:48};
Field[7].CurvesList = {31:38, 41:48};
Field[7].SurfacesList = {3, 4};

Field[8] = Min;
Field[8].FieldsList = {2, 5, 7};
Background Field = 8;

Mesh.MeshSizeFromPoints = 0;          // sizes come from the fields only
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 5;                   // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
