// beam-postdamage.geo -- paper case C4 (Chen, Chan & Yang 2016, Sec. 4.1.4,
// post-damage behaviour): a short glass beam punched through by a heavy
// 6 mm disc at 30 m/s.
//
// Geometry (SI units, m; 2D):
//   glass beam 101 mm x 4.76 mm centred at x = 0: x in [-0.0505, 0.0505],
//   y in [-0.00476, 0]; both ends clamped (physical curves "left", "right";
//   no support bodies);
//   point A = (0, -0.00476): beam bottom at mid-span (a mesh node);
//   steel-like disc projectile, radius 6 mm, centre (0, R + gap), initial
//   gap `gap` = 0.05 mm above the beam top at mid-span;
//   point B = (0, gap): lowest point of the projectile (a mesh node).
//
// Mesh (paper: 6,080 elements of 0.4036 mm):
//   irregular (Delaunay) linear triangles of uniform size in the glass.
//   The paper's two numbers agree if "size" means the leg h of a right
//   triangle of area h^2/2: 101 x 4.76 mm / (0.4036^2/2) = 5,900 elements.
//   An irregular mesh with the target edge length 0.4036 mm would have
//   about 7,660 triangles (their area is about 0.43 h^2, not 0.5 h^2).
//   This file matches the count: h_glass = 0.452 mm (target edge length)
//   gives 6,094 glass triangles with gmsh 4.8.4 (+0.2% on 6,080), mean
//   edge about 0.43 mm, sqrt(2 x mean area) = 0.397 mm. For the paper's
//   nominal edge length use `gmsh -setnumber h_glass 0.4036e-3` (or the
//   solver's Mesh.MeshSizeFactor = 0.893).
//   Projectile: h_glass along its lower half boundary, grading to
//   h_pin = 1.5 mm inside and at the top (about 360 triangles).
//
// Physical names:
//   Surface "glass"        : the beam (FEM-DEM glass)
//   Surface "projectile"   : the disc (no fracture)
//   Curve   "left", "right": beam end faces x = -0.0505, x = +0.0505 (clamped)
//   Curve   "beam_top"     : beam top face y = 0
//   Curve   "beam_bottom"  : beam bottom face y = -0.00476
//   Curve   "projectile_boundary" : the disc's circumference
//   Point   "A"            : (0, -0.00476), beam bottom at mid-span
//   Point   "B"            : (0, gap), projectile point nearest the beam
// (Physical points are written as 1-node elements, gmsh type 15.)

// ---- parameters -----------------------------------------------------------
Lb = 0.101;       // beam length [m]
H  = 0.00476;     // beam depth [m]
R  = 0.006;       // projectile radius [m]
DefineConstant[ gap     = {0.05e-3,  Name "gap"} ];     // initial gap [m]
DefineConstant[ h_glass = {0.452e-3, Name "h_glass"} ];  // glass element size [m]
                  // (target edge length; tuned for ~6,080 triangles)
h_pb  = h_glass;  // projectile boundary size, lower half [m]
h_pin = 1.5e-3;   // projectile interior / top size [m]
d_p   = 0.004;    // distance over which projectile size grows [m]

lc = h_glass;     // characteristic size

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
// glass: uniform h_glass
Field[1] = Box;
Field[1].VIn = h_glass;  Field[1].VOut = h_glass;
Field[1].XMin = -1; Field[1].XMax = 1; Field[1].YMin = -1; Field[1].YMax = 1;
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
