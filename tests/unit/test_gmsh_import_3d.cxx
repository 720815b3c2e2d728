// gmsh 3D import (issue 13): a .geo of two unit cubes side by side (Physical
// Volumes "left", "right"; Physical Surfaces "clamp" at x = 0 and "top" at
// z = 1) is meshed and read into DMPlex with the physical tags as "Cell Sets"
// and "Face Sets" values, counted against the .msh gmsh wrote (parsed here)
// and measured against the geometry (volumes 1 and 1, areas 1 and 2). Given a
// 2D gravity vector, set-up then stops with the error that it does not fit the
// 3D mesh, after the import; a 3D .msh is read the same way. The 3D examples' meshes import with
// every free face of every region in a Face Set and the volumes and areas of
// their geometry.
#include <fdem/fdem.h>
#include <gtest/gtest.h>
#include <petscdmplex.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/stat.h>

namespace {

const std::string kOut = std::string(FDEM_TEST_OUTPUT_DIR) + "/gmsh3d";

const char *kBoxGeo = R"(// Two unit cubes side by side, sharing the face x = 1 (conforming mesh).
SetFactory("OpenCASCADE");
DefineConstant[ lc = {0.35, Name "lc"} ];
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0, 0, 1, 1, 1};
Coherence;
e = 1e-6;
left() = Volume In BoundingBox{-e, -e, -e, 1 + e, 1 + e, 1 + e};
right() = Volume In BoundingBox{1 - e, -e, -e, 2 + e, 1 + e, 1 + e};
clamp() = Surface In BoundingBox{-e, -e, -e, e, 1 + e, 1 + e};
top() = Surface In BoundingBox{-e, -e, 1 - e, 2 + e, 1 + e, 1 + e};
Physical Volume("left", 1) = {left()};
Physical Volume("right", 2) = {right()};
Physical Surface("clamp", 11) = {clamp()};
Physical Surface("top", 12) = {top()};
MeshSize{ PointsOf{ Volume{:}; } } = lc;
)";

// What gmsh wrote: nodes, and per physical tag the elements of each type (MSH 2.2 ASCII).
struct MshCounts {
  long nodes = 0;
  std::map<int, long> tets, triangles;  // physical tag -> count
  std::map<std::string, int> names;
};

MshCounts read_msh(const std::string &path)
{
  MshCounts     m;
  std::ifstream in(path);
  std::string   line;
  while (std::getline(in, line)) {
    if (line == "$PhysicalNames") {
      int n;
      in >> n;
      for (int i = 0; i < n; ++i) {
        int         d, tag;
        std::string name;
        in >> d >> tag >> name;
        m.names[name.substr(1, name.size() - 2)] = tag;
      }
    } else if (line == "$Nodes") {
      in >> m.nodes;
    } else if (line == "$Elements") {
      long n;
      in >> n;
      std::getline(in, line);
      for (long i = 0; i < n; ++i) {
        std::getline(in, line);
        std::istringstream is(line);
        int                id, type, ntags, physical;
        is >> id >> type >> ntags >> physical;
        if (type == 4) m.tets[physical]++;
        if (type == 2) m.triangles[physical]++;
      }
    }
  }
  return m;
}

// The first error message of a failing call (the handler sees the initial error first).
PetscErrorCode keep_message(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  std::string *s = (std::string *)ctx;
  if (p == PETSC_ERROR_INITIAL && s->empty()) *s = mess ? mess : "";
  return n;
}

void set(const std::string &name, const std::string &value) { ASSERT_EQ(PetscOptionsSetValue(nullptr, name.c_str(), value.c_str()), 0); }

// Set-up of `mesh` under prefix p with a 2D gravity vector: it reads the 3D mesh and stops right
// after the import, at the check of vectors against the mesh's dimension; returns the imported DM's counts.
struct Imported {
  PetscInt cells = 0, vertices = 0;
  std::map<int, PetscInt> cell_sets, face_sets;
  std::map<int, double> volume, area;  // per Cell Sets / Face Sets value
  std::map<int, std::set<long>> z_levels;  // per Cell Sets value: its vertices' z in nm
  std::map<int, PetscInt> untagged_free_faces;  // per Cell Sets value: faces of one cell in no Face Set
  std::string error;
};

void import_3d(const std::string &p, const std::string &mesh, Imported *r, const std::string &parameters = "")
{
  set("-" + p + "fdem_mesh", mesh);
  set("-" + p + "fdem_output_dir", kOut + "/" + p);
  if (!parameters.empty()) set("-" + p + "fdem_mesh_parameters", parameters);
  set("-" + p + "fdem_gravity", "0,-9.81");
  FDem fd;
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fd), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(fd, p.c_str()), 0);
  ASSERT_EQ(FDemSetFromOptions(fd), 0);
  ASSERT_EQ(PetscPushErrorHandler(keep_message, &r->error), 0);
  const PetscErrorCode ierr = FDemSetUp(fd);
  ASSERT_EQ(PetscPopErrorHandler(), 0);
  EXPECT_EQ(ierr, PETSC_ERR_USER_INPUT);
  DM dm = nullptr;
  ASSERT_EQ(FDemGetDM(fd, &dm), 0);
  ASSERT_NE(dm, nullptr);
  PetscInt dim, cs, ce, vs, ve;
  ASSERT_EQ(DMGetDimension(dm, &dim), 0);
  EXPECT_EQ(dim, 3);
  ASSERT_EQ(DMPlexGetHeightStratum(dm, 0, &cs, &ce), 0);
  ASSERT_EQ(DMPlexGetDepthStratum(dm, 0, &vs, &ve), 0);
  r->cells    = ce - cs;
  r->vertices = ve - vs;
  for (const char *label : {"Cell Sets", "Face Sets"}) {
    const bool cells = std::string(label) == "Cell Sets";
    DMLabel    l;
    ASSERT_EQ(DMGetLabel(dm, label, &l), 0);
    ASSERT_NE(l, nullptr) << label;
    IS              values;
    const PetscInt *v;
    PetscInt        nv;
    ASSERT_EQ(DMLabelGetValueIS(l, &values), 0);
    ASSERT_EQ(ISGetLocalSize(values, &nv), 0);
    ASSERT_EQ(ISGetIndices(values, &v), 0);
    for (PetscInt i = 0; i < nv; ++i) {
      IS              points;
      const PetscInt *pt;
      PetscInt        np;
      ASSERT_EQ(DMLabelGetStratumIS(l, v[i], &points), 0);
      ASSERT_EQ(ISGetLocalSize(points, &np), 0);
      ASSERT_EQ(ISGetIndices(points, &pt), 0);
      double measure = 0;
      for (PetscInt k = 0; k < np; ++k) {
        PetscInt h;
        ASSERT_EQ(DMPlexGetPointHeight(dm, pt[k], &h), 0);
        EXPECT_EQ(h, cells ? 0 : 1) << label << " " << v[i] << ": a " << (cells ? "cell" : "face") << " expected";
        PetscReal vol, centroid[3], normal[3];
        ASSERT_EQ(DMPlexComputeCellGeometryFVM(dm, pt[k], &vol, centroid, normal), 0);
        measure += vol;
      }
      (cells ? r->cell_sets : r->face_sets)[(int)v[i]] = np;
      (cells ? r->volume : r->area)[(int)v[i]]         = measure;
      ASSERT_EQ(ISRestoreIndices(points, &pt), 0);
      ASSERT_EQ(ISDestroy(&points), 0);
    }
    ASSERT_EQ(ISRestoreIndices(values, &v), 0);
    ASSERT_EQ(ISDestroy(&values), 0);
  }
  // Per region: the z of its vertices, and its free faces (one cell) in no Face Set.
  PetscSection cs_section;
  Vec          coords;
  PetscInt     fs, fe;
  ASSERT_EQ(DMGetCoordinateSection(dm, &cs_section), 0);
  ASSERT_EQ(DMGetCoordinatesLocal(dm, &coords), 0);
  ASSERT_EQ(DMPlexGetHeightStratum(dm, 1, &fs, &fe), 0);
  for (PetscInt c = cs; c < ce; ++c) {
    PetscInt region, n = 0;
    ASSERT_EQ(DMGetLabelValue(dm, "Cell Sets", c, &region), 0);
    PetscScalar *x = nullptr;
    ASSERT_EQ(DMPlexVecGetClosure(dm, cs_section, coords, c, &n, &x), 0);
    for (PetscInt k = 2; k < n; k += 3) r->z_levels[(int)region].insert(std::lround(1e9 * PetscRealPart(x[k])));
    ASSERT_EQ(DMPlexVecRestoreClosure(dm, cs_section, coords, c, &n, &x), 0);
  }
  for (PetscInt f = fs; f < fe; ++f) {
    PetscInt        ns, tag, region;
    const PetscInt *support;
    ASSERT_EQ(DMPlexGetSupportSize(dm, f, &ns), 0);
    if (ns != 1) continue;
    ASSERT_EQ(DMPlexGetSupport(dm, f, &support), 0);
    ASSERT_EQ(DMGetLabelValue(dm, "Face Sets", f, &tag), 0);
    ASSERT_EQ(DMGetLabelValue(dm, "Cell Sets", support[0], &region), 0);
    r->untagged_free_faces[(int)region] += tag < 0 ? 1 : 0;
  }
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

void expect_matches(const Imported &r, const MshCounts &m)
{
  EXPECT_NE(r.error.find("-fdem_gravity has 2 components but mesh"), std::string::npos) << r.error;
  ASSERT_EQ(m.names.size(), 4u);
  EXPECT_EQ(m.names.at("left"), 1);
  EXPECT_EQ(m.names.at("right"), 2);
  EXPECT_EQ(m.names.at("clamp"), 11);
  EXPECT_EQ(m.names.at("top"), 12);
  long tets = 0;
  for (auto &t : m.tets) tets += t.second;
  EXPECT_GT(m.tets.at(1), 50);
  EXPECT_GT(m.tets.at(2), 50);
  EXPECT_EQ(r.cells, tets);
  EXPECT_EQ(r.vertices, m.nodes);
  EXPECT_EQ(r.cell_sets, (std::map<int, PetscInt>{{1, m.tets.at(1)}, {2, m.tets.at(2)}}));
  EXPECT_EQ(r.face_sets, (std::map<int, PetscInt>{{11, m.triangles.at(11)}, {12, m.triangles.at(12)}}));
  // The geometry: planar faces and cubes are meshed exactly (round-off).
  EXPECT_NEAR(r.volume.at(1), 1.0, 1e-12);
  EXPECT_NEAR(r.volume.at(2), 1.0, 1e-12);
  EXPECT_NEAR(r.area.at(11), 1.0, 1e-12);
  EXPECT_NEAR(r.area.at(12), 2.0, 1e-12);
}

} // namespace

TEST(GmshImport3D, GeoOfTwoVolumesAndTwoSurfaces)
{
  mkdir(FDEM_TEST_OUTPUT_DIR, 0755);
  mkdir(kOut.c_str(), 0755);
  const std::string geo = kOut + "/two-cubes.geo";
  std::ofstream(geo) << kBoxGeo;
  Imported r;
  import_3d("g3_", geo, &r);
  expect_matches(r, read_msh(kOut + "/g3_/mesh.msh"));
}

// The .msh gmsh wrote for the .geo, given as the mesh: the same import.
TEST(GmshImport3D, MshOfTwoVolumesAndTwoSurfaces)
{
  mkdir(FDEM_TEST_OUTPUT_DIR, 0755);
  mkdir(kOut.c_str(), 0755);
  const std::string geo = kOut + "/two-cubes-m.geo";
  std::ofstream(geo) << kBoxGeo;
  Imported first;
  import_3d("g3a_", geo, &first);
  const std::string msh = kOut + "/two-cubes.msh";
  {
    std::ifstream src(kOut + "/g3a_/mesh.msh", std::ios::binary);
    std::ofstream dst(msh, std::ios::binary);
    dst << src.rdbuf();
  }
  Imported r;
  import_3d("g3b_", msh, &r);
  expect_matches(r, read_msh(msh));
  EXPECT_EQ(r.cells, first.cells);
}

namespace {

const std::string kExamples = std::string(FDEM_SOURCE_DIR) + "/examples/";

// An example's mesh: the gravity-dimension error after the import, every free face of
// every region in a Face Set, the DM's counts those of gmsh's .msh; the
// physical tags by name.
MshCounts import_example(const std::string &p, const std::string &name, Imported *r, const std::string &parameters = "")
{
  mkdir(FDEM_TEST_OUTPUT_DIR, 0755);
  mkdir(kOut.c_str(), 0755);
  import_3d(p, kExamples + name + "/" + name + ".geo", r, parameters);
  const MshCounts m = read_msh(kOut + "/" + p + "/mesh.msh");
  EXPECT_NE(r->error.find("-fdem_gravity has 2 components but mesh"), std::string::npos) << r->error;
  long tets = 0;
  for (auto &t : m.tets) tets += t.second;
  EXPECT_EQ(r->cells, tets);
  EXPECT_EQ(r->vertices, m.nodes);
  for (auto &t : m.tets) EXPECT_EQ(r->cell_sets[t.first], t.second) << "Cell Sets " << t.first;
  for (auto &t : m.triangles) EXPECT_EQ(r->face_sets[t.first], t.second) << "Face Sets " << t.first;
  for (auto &u : r->untagged_free_faces) EXPECT_EQ(u.second, 0) << "free faces of region " << u.first << " in no physical surface";
  return m;
}

} // namespace

// C6 (CASES.md): the plate's volume pi a^2 h, its rim 2 pi a h, its faces
// pi a^2, to the faceting of the circle by chords of about 4 mm (the area of
// an inscribed 80-gon is 0.1% short: 0.2% allowed); one element through the
// thickness: no vertex of the glass off its two faces but on the rim.
TEST(GmshImport3D, PlateBulletExample)
{
  Imported        r;
  const MshCounts m = import_example("pb_", "plate-bullet", &r);
  const double    a = 0.05, h = 0.004;
  const int       glass = m.names.at("glass");
  EXPECT_NEAR(r.volume.at(glass) / (M_PI * a * a * h), 1.0, 2e-3);
  EXPECT_NEAR(r.area.at(m.names.at("rim")) / (2 * M_PI * a * h), 1.0, 2e-3);
  EXPECT_NEAR(r.area.at(m.names.at("glass_top")) / (M_PI * a * a), 1.0, 2e-3);
  EXPECT_NEAR(r.area.at(m.names.at("glass_bottom")) / (M_PI * a * a), 1.0, 2e-3);
  EXPECT_GT(r.cell_sets.at(glass), 4000); // the paper: 4,358
  EXPECT_LT(r.cell_sets.at(glass), 4700);
  EXPECT_GT(r.cell_sets.at(m.names.at("bullet")), 0);
  EXPECT_GT(r.area.at(m.names.at("bullet_boundary")), 0);
}

// Four layers: the glass's vertices lie on the five planes z = -h, -3h/4, ...,
// 0 only, and each prism of the extruded disc is three tetrahedra (in plane
// coarser than the example's 1 to 2.5 mm, to keep the test short).
TEST(GmshImport3D, PlateBulletFineHasFourLayers)
{
  Imported        r;
  const MshCounts m = import_example("pbf_", "plate-bullet-fine", &r, "lc_centre=3e-3,lc_rim=5e-3");
  const int       glass = m.names.at("glass");
  EXPECT_EQ(r.z_levels.at(glass), (std::set<long>{-4000000, -3000000, -2000000, -1000000, 0}));
  EXPECT_EQ(r.cell_sets.at(glass), 3 * 4 * r.face_sets.at(m.names.at("glass_top")));
  EXPECT_NEAR(r.volume.at(glass) / (M_PI * 0.05 * 0.05 * 0.004), 1.0, 2e-3);
}

// The quarter the example runs (quarter=1): still four layers; the glass a
// quarter of the plate, its rim a quarter of 2 pi a h; each symmetry plane
// holds the glass's a x h rectangle (exact) and the quarter bullet's half
// section Rb (Hb - Rb) + pi Rb^2 / 4 (its faceted quarter circle: measured
// 0.18% short at these sizes; 0.5% allowed); every free face tagged
// (import_example), so nothing of the cut faces is left out of sym_x, sym_y.
TEST(GmshImport3D, PlateBulletFineQuarter)
{
  Imported        r;
  const MshCounts m = import_example("pbq_", "plate-bullet-fine", &r, "quarter=1,lc_centre=3e-3,lc_rim=5e-3");
  const double    a = 0.05, h = 0.004, Rb = 0.01, Hb = 0.033;
  const int       glass = m.names.at("glass");
  EXPECT_EQ(r.z_levels.at(glass), (std::set<long>{-4000000, -3000000, -2000000, -1000000, 0}));
  EXPECT_EQ(r.cell_sets.at(glass), 3 * 4 * r.face_sets.at(m.names.at("glass_top")));
  EXPECT_NEAR(r.volume.at(glass) / (M_PI * a * a * h / 4), 1.0, 2e-3);
  EXPECT_NEAR(r.area.at(m.names.at("rim")) / (M_PI * a * h / 2), 1.0, 2e-3);
  for (const char *plane : {"sym_x", "sym_y"}) EXPECT_NEAR(r.area.at(m.names.at(plane)) / (a * h + Rb * (Hb - Rb) + M_PI * Rb * Rb / 4), 1.0, 5e-3) << plane;
}

// The suite's coarse Hertz variant: the block's volume and faces (a cylinder
// of radius and depth 50 mm, its circles cut into chords of about 10 mm: an
// inscribed 31-gon is (2 pi/31)^2/6 = 0.7% short in area; 1% allowed;
// measured -0.5% volume, -0.6% bottom, -0.1% side), the sphere's volume
// (faceted by 10 mm triangles on a 25 mm radius: measured -4.4%, 6% allowed),
// every free face tagged, and a node at the contact point A = (0, 0, 0).
TEST(GmshImport3D, HertzSphereExample)
{
  Imported        r;
  const MshCounts m = import_example("hs_", "hertz-sphere", &r, "h_contact=0.5e-3,h_far=10e-3");
  const double    L = 0.05;
  EXPECT_NEAR(r.volume.at(m.names.at("block")) / (M_PI * L * L * L), 1.0, 1e-2);
  EXPECT_NEAR(r.area.at(m.names.at("block_bottom")) / (M_PI * L * L), 1.0, 1e-2);
  EXPECT_NEAR(r.area.at(m.names.at("block_side")) / (2 * M_PI * L * L), 1.0, 1e-2);
  EXPECT_NEAR(r.volume.at(m.names.at("sphere")) / (4.0 / 3.0 * M_PI * std::pow(0.025, 3)), 1.0, 6e-2);
  EXPECT_TRUE(r.z_levels.at(m.names.at("block")).count(0));
}

// Two .geo files meshed in one process (a host's two models), each declaring
// lc with its own default: the second is meshed at its own lc, not the first's
// (gmsh keeps ONELAB parameters across gmsh::finalize). 2D squares of side 1:
// lc = 0.5 gives a handful of triangles, lc = 0.05 more than 400 (an
// equilateral triangle of side 0.05 covers 1.1e-3).
TEST(GmshImport, ParametersOfOneMeshDoNotLeakIntoTheNext)
{
  mkdir(FDEM_TEST_OUTPUT_DIR, 0755);
  mkdir(kOut.c_str(), 0755);
  long counts[2] = {0, 0};
  int  k         = 0;
  for (const char *lc : {"0.5", "0.05"}) {
    const std::string p = std::string("leak") + std::to_string(k) + "_", geo = kOut + "/square-" + lc + ".geo";
    std::ofstream(geo) << "DefineConstant[ lc = {" << lc << ", Name \"lc\"} ];\n"
                       << "Point(1) = {0, 0, 0, lc}; Point(2) = {1, 0, 0, lc}; Point(3) = {1, 1, 0, lc}; Point(4) = {0, 1, 0, lc};\n"
                       << "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
                       << "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
                       << "Physical Surface(\"plate\", 1) = {1}; Physical Curve(\"edge\", 2) = {1};\n";
    set("-" + p + "fdem_mesh", geo);
    set("-" + p + "fdem_output_dir", kOut + "/" + p);
    FDem fd;
    ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fd), 0);
    ASSERT_EQ(FDemSetOptionsPrefix(fd, p.c_str()), 0);
    ASSERT_EQ(FDemSetFromOptions(fd), 0);
    std::string error;
    ASSERT_EQ(PetscPushErrorHandler(keep_message, &error), 0);
    const PetscErrorCode ierr = FDemSetUp(fd); // stops at the missing material, after the mesh
    ASSERT_EQ(PetscPopErrorHandler(), 0);
    EXPECT_NE(ierr, 0);
    ASSERT_EQ(FDemDestroy(&fd), 0);
    std::ifstream in(kOut + "/" + p + "/mesh.msh");
    std::string   line;
    while (std::getline(in, line) && line != "$Elements") {}
    long n;
    in >> n;
    std::getline(in, line);
    for (long i = 0; i < n; ++i) {
      std::getline(in, line);
      int id, type;
      std::istringstream(line) >> id >> type;
      counts[k] += type == 2;
    }
    ++k;
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_LT(counts[0], 20);
  EXPECT_GT(counts[1], 400);
}
