// plate-bullet-fine.geo -- paper case C6 (Chen, Chan & Yang 2016, Sec. 4.2;
// ../shared/docs/CASES.md) on a mesh fine enough through the thickness for
// bending: the geometry of examples/plate-bullet/plate-bullet.geo with
// `layers` tetrahedra through the 4 mm plate (4 by default), whole or a
// quarter (`quarter`).
//
// Geometry (SI units, m; 3D, OpenCASCADE kernel): as plate-bullet.geo:
//   glass plate: radius a = 50 mm, thickness h = 4 mm, axis z, top face z = 0,
//   bottom face z = -h; clamped around the whole rim (its cylindrical face);
//   steel bullet: cylinder of radius Rb = 10 mm with a hemispherical nose,
//   Hb = 33 mm high in all, nose down, its lowest point at z = gap = 0.05 mm;
//   points A = (0, 0, -h), (0, 0, 0) (plate centre, bottom and top) and
//   B = (0, 0, gap) (the nose) are mesh nodes.
//
// Mesh: the plate is the extrusion of a triangulated disc in `layers` equal
//   layers (h/layers = 1 mm thick by default), each prism cut into three
//   tetrahedra (gmsh's extrusion without Recombine), so that the plate has
//   `layers` element layers everywhere; in plane the triangles are
//   lc_centre = 1 mm out to r_fine = 10 mm (the bullet's radius: where the
//   damage and the hole are), growing linearly to lc_rim = 2.5 mm at the rim.
//   (An unstructured mesh with four elements through the thickness everywhere
//   needs about 1 mm elements everywhere: 147,936 tetrahedra in the plate.) The
//   bullet: lc_nose = 1 mm at the nose, growing linearly with height to
//   lc_bullet = 4 mm at d_nose = 15 mm above it. With gmsh 4.8.4 (gmsh -3):
//   glass 78,984 (6,582 triangles x 4 layers x 3), bullet 2,148, 81,132
//   tetrahedra and 17,359 nodes in all.
//
// quarter = 1 (the options file's choice): only the quarter x, y >= 0 of plate
//   and bullet, with the symmetry planes as the Physical Surfaces "sym_x"
//   (x = 0) and "sym_y" (y = 0), the faces of both bodies there; 19,968 + 679
//   = 20,647 tetrahedra. quarter = 0 (the default) is the whole plate above,
//   the same mesh as before the parameter existed.
//
// Physical names: as plate-bullet.geo:
//   Volume  "glass", "bullet"; Surface "rim" (clamped), "glass_top",
//   "glass_bottom", "bullet_boundary" (and "sym_x", "sym_y"); Point "A", "B".

SetFactory("OpenCASCADE");

// ---- parameters -----------------------------------------------------------
a  = 0.05;        // plate radius [m]
h  = 0.004;       // plate thickness [m]
Rb = 0.01;        // bullet radius (cylinder and nose) [m]
Hb = 0.033;       // bullet height, nose included [m]
DefineConstant[ gap       = {0.05e-3, Name "gap"} ];       // initial gap [m]
DefineConstant[ layers    = {4,       Name "layers"} ];    // tetrahedra through the thickness
DefineConstant[ lc_centre = {1e-3,    Name "lc_centre"} ]; // in-plane size for r < r_fine [m]
DefineConstant[ lc_rim    = {2.5e-3,  Name "lc_rim"} ];    // in-plane size at the rim [m]
DefineConstant[ r_fine    = {0.01,    Name "r_fine"} ];    // radius of the fine zone [m]
DefineConstant[ lc_nose   = {1e-3,    Name "lc_nose"} ];   // bullet size at the nose [m]
DefineConstant[ lc_bullet = {4e-3,    Name "lc_bullet"} ]; // bullet size far from the nose [m]
DefineConstant[ quarter   = {0,       Name "quarter"} ];   // 1: the quarter x, y >= 0 only
d_nose = 0.015;   // height over which the bullet's size grows from lc_nose to lc_bullet [m]
// Tolerance of the bounding-box selections [m]: OCC enlarges the boxes of the
// quarter's entities, cut by booleans, by more than 1e-7.
e = quarter ? 1e-5 : 1e-7;

// ---- bodies ----------------------------------------------------------------
Disk(1) = {0, 0, -h, a};
If (quarter)
  // The quarter disc: the centre (0, 0, -h) is its corner, a vertex already.
  Rectangle(4) = {0, 0, -h, 2 * a, 2 * a};
  disc() = BooleanIntersection{ Surface{1}; Delete; }{ Surface{4}; Delete; };
Else
  disc() = {1};
  Point(1001) = {0, 0, -h};
  Point{1001} In Surface{1};
EndIf
plate() = Extrude{0, 0, h}{ Surface{disc()}; Layers{layers}; };
Sphere(2)   = {0, 0, gap + Rb, Rb};
Cylinder(3) = {0, 0, gap + Rb, 0, 0, Hb - Rb, Rb};
bullet() = BooleanUnion{ Volume{2}; Delete; }{ Volume{3}; Delete; };
If (quarter)
  Box(5) = {0, 0, 0, 2 * Rb, 2 * Rb, 2 * Hb};
  bullet() = BooleanIntersection{ Volume{bullet()}; Delete; }{ Volume{5}; Delete; };
EndIf

glass()  = Volume In BoundingBox{-a - e, -a - e, -h - e, a + e, a + e, e};
top()    = Surface In BoundingBox{-a - e, -a - e, -e, a + e, a + e, e};
bottom() = Surface In BoundingBox{-a - e, -a - e, -h - e, a + e, a + e, -h + e};
rim()    = Surface In BoundingBox{-a - e, -a - e, -h - e, a + e, a + e, e};
rim() -= {top(), bottom()};
bullet_surface() = Abs(Boundary{ Volume{bullet()}; });
If (quarter)
  sym_x() = Surface In BoundingBox{-e, -e, -h - e, e, a + e, gap + Hb + e};
  sym_y() = Surface In BoundingBox{-e, -e, -h - e, a + e, e, gap + Hb + e};
  rim() -= {sym_x(), sym_y()};
  bullet_surface() -= {sym_x(), sym_y()};
EndIf
nose() = Point In BoundingBox{-e, -e, gap - e, e, e, gap + e};

// ---- mesh sizes ------------------------------------------------------------
// size = max(plate size at radius r, bullet size at height z): in the plate
// (z <= 0) the bullet term is lc_nose <= the plate term; in the bullet
// (r <= Rb = r_fine) the plate term is lc_centre <= the bullet term.
Field[1] = MathEval;
Field[1].F = Sprintf("Max(%g + %g * Min(1, Max(0, Sqrt(x*x + y*y) - %g) / %g), %g + %g * Min(1, Max(0, z - %g) / %g))",
                     lc_centre, lc_rim - lc_centre, r_fine, a - r_fine, lc_nose, lc_bullet - lc_nose, gap, d_nose);
Background Field = 1;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.ElementOrder = 1;

// ---- physical groups -------------------------------------------------------
Physical Volume("glass")            = {glass()};
Physical Volume("bullet")           = {bullet()};
Physical Surface("rim")             = {rim()};
Physical Surface("glass_top")       = {top()};
Physical Surface("glass_bottom")    = {bottom()};
Physical Surface("bullet_boundary") = {bullet_surface()};
If (quarter)
  Physical Surface("sym_x") = {sym_x()};
  Physical Surface("sym_y") = {sym_y()};
  Physical Point("A") = Point In BoundingBox{-e, -e, -h - e, e, e, -h + e};
Else
  Physical Point("A") = {1001};
EndIf
Physical Point("B") = {nose()};
// (0, 0, 0), the top of the plate at the centre, is a node too (the
// extrusion copies A's node up through the layers), not a physical point.
