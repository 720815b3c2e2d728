// plate-vibration.geo -- a quarter of C6's clamped circular glass plate
// (../shared/docs/CASES.md C6, issue 13): the first bending frequency of the
// 3D assembly. The first mode is axisymmetric, so a quarter with symmetry
// planes x = 0 and y = 0 holds it at a quarter of the cost.
//
// Geometry (SI units, m; 3D, OpenCASCADE kernel): the quarter disc x, y >= 0
// of radius a = 50 mm, thickness h = 4 mm, top face z = 0, bottom z = -h.
// Mesh: the quarter disc triangulated at size lc and extruded in `layers`
// equal layers, each prism cut into three tetrahedra: `layers` elements
// through the thickness everywhere (linear tetrahedra are stiff in bending,
// so the thickness resolution sets the error), in plane elements about as
// large as a layer is thick (lc = h / layers by default).
//
// Physical names: Volume "glass"; Surfaces "rim" (r = a, clamped), "sym_x"
// (x = 0), "sym_y" (y = 0), "glass_top", "glass_bottom".
// Parameters (-fdem_mesh_parameters name=value): layers, lc.

SetFactory("OpenCASCADE");

a = 0.05;   // plate radius [m]
h = 0.004;  // plate thickness [m]
DefineConstant[ layers = {8,          Name "layers"} ]; // tetrahedra through the thickness
DefineConstant[ lc     = {h / layers, Name "lc"} ];     // in-plane element size [m]
e = 1e-5;   // tolerance of the bounding-box selections [m] (the gmsh API enlarges OCC boxes more than 1e-7)

Disk(1) = {0, 0, -h, a};
Rectangle(2) = {0, 0, -h, 2 * a, 2 * a};
quarter() = BooleanIntersection{ Surface{1}; Delete; }{ Surface{2}; Delete; };
plate() = Extrude{0, 0, h}{ Surface{quarter()}; Layers{layers}; };

glass()  = Volume In BoundingBox{-e, -e, -h - e, a + e, a + e, e};
top()    = Surface In BoundingBox{-e, -e, -e, a + e, a + e, e};
bottom() = Surface In BoundingBox{-e, -e, -h - e, a + e, a + e, -h + e};
sym_x()  = Surface In BoundingBox{-e, -e, -h - e, e, a + e, e};
sym_y()  = Surface In BoundingBox{-e, -e, -h - e, a + e, e, e};
rim()    = Surface In BoundingBox{-e, -e, -h - e, a + e, a + e, e};
rim() -= {top(), bottom(), sym_x(), sym_y()};

Mesh.MeshSizeMin = lc;
Mesh.MeshSizeMax = lc;
Mesh.MeshSizeFromCurvature = 0;
Mesh.ElementOrder = 1;

Physical Volume("glass")         = {glass()};
Physical Surface("rim")          = {rim()};
Physical Surface("sym_x")        = {sym_x()};
Physical Surface("sym_y")        = {sym_y()};
Physical Surface("glass_top")    = {top()};
Physical Surface("glass_bottom") = {bottom()};
