// block-on-support.geo -- regression-test mesh for contact between two bodies
// meshed apart that meet with zero gap (decision 30): the glass in its
// channel, reduced to a glass block resting on a steel block.
// Not a paper case.
//
// Geometry (SI units, m; 2D): glass [0, 10 mm] x [0, 5 mm] on the support
// [0, 10 mm] x [-5 mm, 0] (lowered by the parameter gap, default 0). The two rectangles have their own points and
// curves along y = 0, so their meshes have coincident vertices there but
// share none: contact only, as the paper's glass and rigid channels.
// Mesh: irregular (Delaunay) linear triangles of about lc = 1 mm, with
// coincident vertices every 1 mm along y = 0.
//
// Physical names:
//   Surface "glass"   : the upper block (FEM-DEM glass in the test)
//   Surface "support" : the lower block (shared-node FEM)

DefineConstant[ lc = {1e-3, Name "lc"} ];   // element size [m]
DefineConstant[ gap = {0, Name "gap"} ];   // support top at y = -gap [m]
W = 0.01;   // width [m]
H = 0.005;  // height of each block [m]

Point(1) = {0, 0, 0, lc};
Point(2) = {W, 0, 0, lc};
Point(3) = {W, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Point(11) = {0, -H - gap, 0, lc};
Point(12) = {W, -H - gap, 0, lc};
Point(13) = {W, -gap, 0, lc};
Point(14) = {0, -gap, 0, lc};
Line(11) = {11, 12};
Line(12) = {12, 13};
Line(13) = {14, 13};   // same direction as line 1: the same node positions
Line(14) = {14, 11};
Curve Loop(2) = {11, 12, -13, 14};
Plane Surface(2) = {2};

// 11 equally spaced nodes on both curves along y = 0, at bit-identical
// positions (as where the paper's channels meet the beam's end corners).
Transfinite Curve{1, 13} = 11;

Physical Surface("glass") = {1};
Physical Surface("support") = {2};

Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 5;          // Delaunay: irregular triangles
Mesh.ElementOrder = 1;
Mesh.RecombineAll = 0;
Geometry.AutoCoherence = 0;  // keep the coincident points apart (no shared vertex)
