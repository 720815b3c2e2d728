// hertz-sphere.geo -- Hertz impact in 3D (issue 13; closed form in
// ../shared/docs/CASES.md): a steel sphere dropped at V onto a glass block
// that does not break. 3D; awaits the 3D assembly (issue 13).
//
// Geometry (SI units, m; 3D, OpenCASCADE kernel):
//   steel sphere: radius R = 25 mm (CASES.md's 25 mm ball: m = 0.511 kg at
//   7800 kg/m^3), centre (0, 0, R + gap), its lowest point at z = gap =
//   0.05 mm above the block (no contact at t = 0);
//   glass block: a cylinder of radius Lb = 50 mm and depth Hblk = 50 mm, axis
//   z, top face z = 0, bottom face z = -Hblk (held fixed: the half-space's
//   far field). At the peak of CASES.md's 0.5 m/s case the contact radius is
//   sqrt(R w) = 1.06 mm and the block is 47 contact radii deep: the elastic
//   field of the contact has decayed to about 1% of the approach w there;
//   a wave crosses the block in 10 us against a contact time of 266 us, so the
//   quasi-static Hertz contact applies.
//   point A = (0, 0, 0): the block's top at the contact point (a mesh node);
//   point B = (0, 0, gap): the sphere's lowest point (a mesh node).
//
// Mesh: unstructured linear tetrahedra; size h_contact within r_contact =
//   3 mm of the contact point (A), in both bodies, growing linearly with the
//   distance from A to h_far at d_grow = 30 mm. Default h_contact = 0.25 mm
//   (about four elements across the peak contact radius; the fine run for
//   docs/results); h_contact = 0.5 mm is the suite's coarse variant
//   (-fdem_mesh_parameters h_contact=0.5e-3). Counts with gmsh 4.8.4 in
//   README.md.
//
// Physical names:
//   Volume  "sphere"          : the steel sphere (no fracture)
//   Volume  "block"           : the glass block (unbreakable)
//   Surface "sphere_boundary" : the sphere's surface
//   Surface "block_top"       : z = 0
//   Surface "block_bottom"    : z = -Hblk (fixed)
//   Surface "block_side"      : the cylindrical face r = Lb
//   Point   "A", "B"          : see above (1-node elements, gmsh type 15)
//   Surface "sym_x", "sym_y"  : with quarter = 1 only, the planes x = 0, y = 0
// Parameter quarter = 1: only the quarter x, y >= 0 of both bodies, to be run
//   with -fdem_fix_x sym_x -fdem_fix_y sym_y (the fine run of docs/results).

SetFactory("OpenCASCADE");

// ---- parameters -----------------------------------------------------------
R    = 0.025;     // sphere radius [m]
Lb   = 0.05;      // block radius [m]
Hblk = 0.05;      // block depth [m]
DefineConstant[ gap       = {0.05e-3, Name "gap"} ];       // initial gap [m]
DefineConstant[ h_contact = {0.25e-3, Name "h_contact"} ]; // size near the contact point [m]
DefineConstant[ h_far     = {5e-3,    Name "h_far"} ];     // size far from it [m]
DefineConstant[ r_contact = {3e-3,    Name "r_contact"} ]; // radius of the fine zone [m]
DefineConstant[ d_grow    = {0.03,    Name "d_grow"} ];    // distance where the size reaches h_far [m]
e = 1e-7;         // tolerance of the bounding-box selections [m]

// ---- bodies ----------------------------------------------------------------
DefineConstant[ quarter   = {0,       Name "quarter"} ];   // 1: the quarter x, y >= 0 only [-]

Sphere(1)   = {0, 0, gap + R, R};
Cylinder(2) = {0, 0, -Hblk, 0, 0, Hblk, Lb};
If (quarter)
  // The quarter x >= 0, y >= 0: the planes x = 0 and y = 0 are symmetry planes
  // (sym_x, sym_y: -fdem_fix_x sym_x -fdem_fix_y sym_y); forces, masses and
  // energies are a quarter of the whole model's.
  Box(3) = {0, 0, -2 * Hblk, 2 * Lb, 2 * Lb, 4 * Hblk};
  BooleanIntersection(11) = { Volume{1}; Delete; }{ Volume{3}; };
  BooleanIntersection(12) = { Volume{2}; Delete; }{ Volume{3}; Delete; };
  Coherence;
EndIf
sv = quarter ? 11 : 1;  // the sphere's and the block's volumes
bv = quarter ? 12 : 2;

es = 1e-5;        // of the surface selections (OCC's boxes of curved faces are loose) [m]
top()    = Surface In BoundingBox{-Lb - es, -Lb - es, -es, Lb + es, Lb + es, es};
bottom() = Surface In BoundingBox{-Lb - es, -Lb - es, -Hblk - es, Lb + es, Lb + es, -Hblk + es};
sym_x() = Surface In BoundingBox{-es, -Lb - es, -Hblk - es, es, Lb + es, gap + 2 * R + es};
sym_y() = Surface In BoundingBox{-Lb - es, -es, -Hblk - es, Lb + es, es, gap + 2 * R + es};
side()   = Abs(Boundary{ Volume{bv}; });
side() -= {top(), bottom(), sym_x(), sym_y()};
sphere_surface() = Abs(Boundary{ Volume{sv}; });
sphere_surface() -= {sym_x(), sym_y()};

If (quarter)
  A() = Point In BoundingBox{-e, -e, -e, e, e, e};  // the top face's corner on the axis
Else
  Point(1001) = {0, 0, 0};
  Point{1001} In Surface{top(0)};
  A() = {1001};
EndIf
pole() = Point In BoundingBox{-e, -e, gap - e, e, e, gap + e};

// ---- mesh sizes ------------------------------------------------------------
Field[1] = MathEval;
Field[1].F = Sprintf("%g + %g * Min(1, Max(0, Sqrt(x*x + y*y + z*z) - %g) / %g)", h_contact, h_far - h_contact, r_contact, d_grow - r_contact);
Background Field = 1;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.ElementOrder = 1;

// ---- physical groups -------------------------------------------------------
Physical Volume("sphere")           = {sv};
Physical Volume("block")            = {bv};
Physical Surface("sphere_boundary") = {sphere_surface()};
Physical Surface("block_top")       = {top()};
Physical Surface("block_bottom")    = {bottom()};
Physical Surface("block_side")      = {side()};
Physical Point("A") = {A()};
Physical Point("B") = {pole()};
If (quarter)
  Physical Surface("sym_x") = {sym_x()};
  Physical Surface("sym_y") = {sym_y()};
EndIf
