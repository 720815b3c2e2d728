// Which elements take part in contact and which pairs never touch
// (docs/DECISIONS.md 11): a cell joins once one of its vertices lies on an
// open edge, and a joint with one broken point already opens its edge (its
// faces can gape wide enough for a fragment to enter), while the joint's own
// two cells stay out of contact with each other until the whole joint is
// broken; two cells sharing one vertex stay out of contact while joints that
// are not fully broken link them around it. White-box: reads the contact
// state after force evaluations of the glass disc of two-discs.geo.
#include "contact/contact_assembly.hh"
#include "contact/contact_kernel.hh"
#include "core/fdem_impl.hh"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <string>
#include <vector>

namespace {

void set(const char *name, const std::string &value) { ASSERT_EQ(PetscOptionsSetValue(nullptr, name, value.c_str()), 0); }

bool active(const fdem::ContactState &C, PetscInt e) { return std::find(C.local_active.begin(), C.local_active.end(), e) != C.local_active.end(); }

// Cells holding the reference point X among their corners.
bool has_vertex(FDem fd, PetscInt e, const PetscReal *X)
{
  for (int c = 0; c < 3; ++c)
    if (fd->elem_Xref[2 * (3 * e + c)] == X[0] && fd->elem_Xref[2 * (3 * e + c) + 1] == X[1]) return true;
  return false;
}

bool pair_listed(const fdem::ContactState &C, PetscInt a, PetscInt b)
{
  for (const auto &pr : C.pairs()) {
    const PetscInt i = C.owner_local[pr.first], j = C.owner_local[pr.second];
    if ((i == a && j == b) || (i == b && j == a)) return true;
  }
  return false;
}

// The model of the options under prefix, at rest: U = 0, forces evaluated once.
void create(const std::string &prefix, FDem *fd, Vec *U, Vec *F)
{
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, fd), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(*fd, prefix.c_str()), 0);
  ASSERT_EQ(FDemSetFromOptions(*fd), 0);
  ASSERT_EQ(FDemSetUp(*fd), 0);
  ASSERT_EQ(FDemCreateState(*fd, U), 0);
  ASSERT_EQ(VecDuplicate(*U, F), 0);
  ASSERT_EQ(FDemComputeForces(*fd, 0.0, *U, *F), 0);
}

// The glass disc of two-discs.geo as a fracturing FEM-DEM region (the other
// disc shared-node FEM), contact on, at rest: U = 0, forces evaluated once.
void make_discs(const std::string &prefix, FDem *fd, Vec *U, Vec *F)
{
  const std::string P = "-" + prefix + "fdem_";
  set((P + "mesh").c_str(), std::string(FDEM_SOURCE_DIR) + "/tests/integration/meshes/two-discs.geo");
  for (const char *r : {"disc_left", "disc_right"}) {
    set((P + r + "_density").c_str(), "2500");
    set((P + r + "_youngs_modulus").c_str(), "70e9");
    set((P + r + "_poisson_ratio").c_str(), "0.2");
  }
  set((P + "disc_left_tensile_strength").c_str(), "30e6"); // a fracturing FEM-DEM disc
  set((P + "disc_left_fracture_energy").c_str(), "4");
  set((P + "disc_right_discretisation").c_str(), "fem");
  set((P + "contact").c_str(), "1");
  set((P + "output_dir").c_str(), std::string(FDEM_TEST_OUTPUT_DIR) + "/" + prefix);
  set((P + "write_fields").c_str(), "0");
  set((P + "progress_interval").c_str(), "0");
  create(prefix, fd, U, F);
}

// Current node coordinates x = X + u of every owned cell (serial: U indexed by the local offsets).
std::vector<fdem::contact::Tri> current_triangles(FDem fd, Vec U)
{
  std::vector<fdem::contact::Tri> x(fd->n_owned_cells);
  const PetscScalar              *u;
  EXPECT_EQ(VecGetArrayRead(U, &u), 0);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 2; ++d) x[e](d, c) = fd->elem_Xref[2 * (3 * e + c) + d] + u[fd->elem_uoff[3 * e + c] + d];
  EXPECT_EQ(VecRestoreArrayRead(U, &u), 0);
  return x;
}

// The glass block of block-on-support.geo (FEM-DEM) on its steel block (shared-node FEM),
// the support's top at y = -gap, contact on, at rest: U = 0, forces evaluated once.
void make_blocks(const std::string &prefix, const char *gap, FDem *fd, Vec *U, Vec *F)
{
  const std::string P = "-" + prefix + "fdem_";
  set((P + "mesh").c_str(), std::string(FDEM_SOURCE_DIR) + "/tests/integration/meshes/block-on-support.geo");
  for (const char *r : {"glass", "support"}) set((P + r + "_poisson_ratio").c_str(), "0.2");
  set((P + "glass_density").c_str(), "2500");
  set((P + "glass_youngs_modulus").c_str(), "70e9");
  set((P + "glass_tensile_strength").c_str(), "30e6");
  set((P + "glass_fracture_energy").c_str(), "4");
  set((P + "support_density").c_str(), "7800");
  set((P + "support_youngs_modulus").c_str(), "200e9");
  set((P + "support_discretisation").c_str(), "fem");
  set((P + "contact").c_str(), "1");
  set((P + "output_dir").c_str(), std::string(FDEM_TEST_OUTPUT_DIR) + "/" + prefix);
  set((P + "write_fields").c_str(), "0");
  set((P + "progress_interval").c_str(), "0");
  set((P + "mesh_parameters").c_str(), std::string("gap=") + gap);
  create(prefix, fd, U, F);
}

} // namespace

TEST(ContactActivity, HalfBrokenJointOpensItsCellsToContactButNotToEachOther)
{
  FDem fd;
  Vec  U, F;
  ASSERT_NO_FATAL_FAILURE(make_discs("act_", &fd, &U, &F));
  const fdem::ContactState &C = *fd->contact;
  const fdem::Joints       &J = fd->joints;
  // An interior glass cell: three glued edges, itself and its three neighbours not in contact.
  auto neighbour = [&](PetscInt e, int k) {
    const PetscInt ej = fd->elem_face_joint[3 * e + k], j = ej >> 1;
    return J.cells[2 * j] == e ? J.cells[2 * j + 1] : J.cells[2 * j];
  };
  // A glass cell none of whose vertices is on the surface: it and every cell around it out of contact.
  auto shares_vertex = [&](PetscInt a, PetscInt b) {
    for (int c = 0; c < 3; ++c)
      if (has_vertex(fd, b, &fd->elem_Xref[2 * (3 * a + c)])) return true;
    return false;
  };
  PetscInt e = -1;
  for (PetscInt c = 0; c < fd->n_owned_cells && e < 0; ++c) {
    if (fd->elem_region[c] != 0 || active(C, c)) continue;
    bool quiet = true;
    for (PetscInt o = 0; o < fd->n_owned_cells && quiet; ++o) quiet = !(shares_vertex(c, o) && active(C, o));
    if (quiet) e = c;
  }
  ASSERT_GE(e, 0) << "no interior cell in the glass disc";
  const PetscInt f = neighbour(e, 0), j = fd->elem_face_joint[3 * e] >> 1;
  EXPECT_FALSE(active(C, e));
  EXPECT_FALSE(active(C, f));
  const PetscReal *XA = &fd->elem_Xref[2 * (3 * e)], *XB = &fd->elem_Xref[2 * (3 * e + 1)]; // ends of edge 0
  // Break one point of the joint between e and f (the other still holds).
  fd->joints.damage[2 * j] = 1.0;
  ASSERT_EQ(fdem::CommitDamage(fd, U, false), 0);
  EXPECT_EQ(fd->joints.n_broken_points, 1);
  EXPECT_EQ(fd->joints.n_broken, 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  EXPECT_TRUE(active(C, e));
  EXPECT_TRUE(active(C, f));
  EXPECT_FALSE(pair_listed(C, e, f)); // still glued to each other
  // Every cell with a corner at either end of the opened edge is on the new
  // surface (the corner cells of a crack, which a sliding face can dig into);
  // the cells around e's third vertex only are not.
  PetscInt corner_cells = 0, untouched = 0;
  for (PetscInt o = 0; o < fd->n_owned_cells; ++o) {
    if (o == e || o == f || !shares_vertex(e, o)) continue;
    if (has_vertex(fd, o, XA) || has_vertex(fd, o, XB)) {
      corner_cells++;
      EXPECT_TRUE(active(C, o)) << "cell " << o << " meets the opened edge at a vertex";
    } else {
      untouched++;
      EXPECT_FALSE(active(C, o)) << "cell " << o << " does not meet the opened edge";
    }
  }
  EXPECT_GE(corner_cells, 4);
  EXPECT_GE(untouched, 1);
  // Both points broken: the joint is gone and its faces are a contact pair.
  fd->joints.damage[2 * j + 1] = 1.0;
  ASSERT_EQ(fdem::CommitDamage(fd, U, false), 0);
  EXPECT_EQ(fd->joints.n_broken, 1);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  EXPECT_TRUE(pair_listed(C, e, f));
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

// Corner neighbours (decision 11): two glass cells a, b sharing only an
// interior vertex V. While one way around V from a to b crosses only joints
// that are not fully broken (here each with one point broken, the rest of the
// disc fully broken), the pair stays out of contact: b pushed onto a exerts
// no contact force on it. Once one of those joints is fully broken too (the
// whole disc broken), b pushed onto a gets exactly the force the contact
// kernel gives for that geometry, as an edge neighbour does (the old code
// excluded corner neighbours forever: zero force).
TEST(ContactActivity, CornerNeighboursTouchOnceNoIntactJointLinksThemAroundTheVertex)
{
  FDem fd;
  Vec  U, F, Z;
  ASSERT_NO_FATAL_FAILURE(make_discs("corner_", &fd, &U, &F));
  ASSERT_TRUE(fd->alias_local) << "serial test: the state vector is indexed by the local offsets";
  ASSERT_EQ(VecDuplicate(U, &Z), 0); // the reference state, for the damage commits
  const fdem::ContactState &C = *fd->contact;
  fdem::Joints             &J = fd->joints;
  auto slot_of = [&](PetscInt e, const PetscReal *X) {
    for (int c = 0; c < 3; ++c)
      if (fd->elem_Xref[2 * (3 * e + c)] == X[0] && fd->elem_Xref[2 * (3 * e + c) + 1] == X[1]) return c;
    return -1;
  };
  auto n_shared = [&](PetscInt a, PetscInt b) {
    int n = 0;
    for (int c = 0; c < 3; ++c) n += slot_of(b, &fd->elem_Xref[2 * (3 * a + c)]) >= 0;
    return n;
  };
  // An interior vertex V of the glass disc (a corner of a cell not in contact
  // at rest, so no cell around V has an open edge) with a corner-neighbour pair.
  PetscReal V[2] = {0, 0};
  PetscInt  a = -1, b = -1;
  for (PetscInt e = 0; e < fd->n_owned_cells && b < 0; ++e) {
    if (fd->elem_region[e] != 0 || std::find(C.local_active.begin(), C.local_active.end(), e) != C.local_active.end()) continue;
    for (int c = 0; c < 3 && b < 0; ++c) {
      V[0] = fd->elem_Xref[2 * (3 * e + c)], V[1] = fd->elem_Xref[2 * (3 * e + c) + 1];
      bool interior = true;
      for (PetscInt o = 0; o < fd->n_owned_cells; ++o)
        if (slot_of(o, V) >= 0) interior = interior && std::find(C.local_active.begin(), C.local_active.end(), o) == C.local_active.end();
      for (PetscInt o = 0; o < fd->n_owned_cells && interior && b < 0; ++o)
        if (o != e && slot_of(o, V) >= 0 && n_shared(e, o) == 1) a = e, b = o;
    }
  }
  ASSERT_GE(b, 0) << "no interior vertex with corner neighbours in the glass disc";
  // One way around V from a to b: the joints on the edges at V.
  std::vector<PetscInt> way;
  for (PetscInt c = a, came = -1; c != b && way.size() < 20;) {
    PetscInt next = -1;
    for (int k = 0; k < 3 && next < 0; ++k) {
      const PetscInt ej = fd->elem_face_joint[3 * c + k], j = ej >> 1;
      const bool     at_V = slot_of(c, V) == k || slot_of(c, V) == (k + 1) % 3;
      if (ej < 0 || !at_V || j == came) continue;
      way.push_back(j);
      next = J.cells[2 * j] == c ? J.cells[2 * j + 1] : J.cells[2 * j];
      came = j;
    }
    ASSERT_GE(next, 0) << "the cells around V are not linked by joints";
    c = next;
  }
  ASSERT_GE(way.size(), 2u);
  // Everything broken except the joints of that way, which keep one point each.
  for (PetscInt j = 0; j < J.size(); ++j) {
    const bool kept = std::find(way.begin(), way.end(), j) != way.end();
    J.damage[2 * j] = 1.0;
    if (!kept) J.damage[2 * j + 1] = 1.0;
  }
  ASSERT_EQ(fdem::CommitDamage(fd, Z, false), 0);
  EXPECT_EQ(J.n_broken, J.size() - (PetscInt)way.size());
  // b pushed rigidly onto a: its corner at V moves into a, towards a's centroid,
  // by a twentieth of the element size.
  PetscReal dir[2] = {-V[0], -V[1]};
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 2; ++d) dir[d] += fd->elem_Xref[2 * (3 * a + c) + d] / 3;
  const PetscReal h = std::sqrt(2 * fd->elem_volume[b] / fd->thickness), len = std::hypot(dir[0], dir[1]);
  PetscScalar    *u;
  ASSERT_EQ(VecGetArray(U, &u), 0);
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 2; ++d) u[fd->elem_uoff[3 * b + c] + d] = 0.05 * h * dir[d] / len;
  ASSERT_EQ(VecRestoreArray(U, &u), 0);
  auto force_on_a = [&](fdem::contact::Tri *f) {
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 2; ++d) (*f)(d, c) = C.elem_force[6 * a + 2 * c + d];
  };
  fdem::contact::Tri fa;
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  EXPECT_FALSE(pair_listed(C, a, b)) << "linked around V on one side by joints that still hold";
  force_on_a(&fa);
  EXPECT_EQ(fa.cwiseAbs().maxCoeff(), 0.0);
  // The kernel for the same two triangles (a at rest, b displaced), called
  // directly; a touches nothing else (its other neighbours are at rest and
  // meet it along whole edges or at a point: no overlap area). The pair may
  // be evaluated with the roles swapped, which changes the conservative
  // force only by round-off.
  fdem::contact::Tri xa, xb;
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 2; ++d) {
      xa(d, c) = fd->elem_Xref[2 * (3 * a + c) + d];
      xb(d, c) = fd->elem_Xref[2 * (3 * b + c) + d] + 0.05 * h * dir[d] / len;
    }
  ASSERT_TRUE(C.conservative);
  const fdem::contact::ContactResult r = fdem::contact::triangle_contact_conservative(xb, xa, C.pair_penalty[0]);
  ASSERT_TRUE(r.touching);
  const fdem::contact::Tri expected = fd->thickness * r.force_t;
  ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.0);
  auto expect_kernel_force = [&](const char *when) {
    ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
    EXPECT_TRUE(pair_listed(C, a, b)) << when;
    force_on_a(&fa);
    EXPECT_LE((fa - expected).cwiseAbs().maxCoeff(), 1e-10 * expected.cwiseAbs().maxCoeff())
        << when << ": contact force on a:\n" << fa << "\nkernel:\n" << expected;
    // It pushes a away from b, along the push.
    EXPECT_GT(fa.row(0).sum() * dir[0] + fa.row(1).sum() * dir[1], 0.0) << when;
  };
  // One joint of the way fully broken: both ways around V are cut.
  J.damage[2 * way[way.size() / 2] + 1] = 1.0;
  ASSERT_EQ(fdem::CommitDamage(fd, Z, false), 0);
  EXPECT_EQ(J.n_broken, J.size() - (PetscInt)way.size() + 1);
  expect_kernel_force("one joint of each way around V broken");
  // The whole disc broken.
  for (PetscInt j : way) J.damage[2 * j + 1] = 1.0;
  ASSERT_EQ(fdem::CommitDamage(fd, Z, false), 0);
  EXPECT_EQ(J.n_broken, J.size());
  expect_kernel_force("every joint broken");
  ASSERT_EQ(VecDestroy(&Z), 0);
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

// Corner groups in 3D (decision 29): the cells around a vertex form a graph,
// linked through the faces containing the vertex whose joints are not fully
// broken; its components are the groups. The left cube of two-blocks-3d.geo
// as a fracturing region: at an interior vertex V, two cells a, b sharing V
// only (or V and one edge). With every joint through V fully broken but a path
// of faces through V from a to b (each of its joints with one point broken:
// open, still glued), a and b are in one group at V and never a candidate
// pair; once the path is broken too, every cell around V is a piece of its own
// there, and the pair is listed (their boxes meet: they share V).
TEST(ContactActivity, CornerGroups3DAreComponentsOfTheGlueGraph)
{
  const std::string P = "-c3d_fdem_";
  set((P + "mesh").c_str(), std::string(FDEM_SOURCE_DIR) + "/tests/integration/meshes/two-blocks-3d.geo");
  set((P + "mesh_parameters").c_str(), "lc=2e-3");
  for (const char *r : {"block_left", "block_right"}) {
    set((P + r + "_density").c_str(), "2500");
    set((P + r + "_youngs_modulus").c_str(), "70e9");
    set((P + r + "_poisson_ratio").c_str(), "0.2");
  }
  set((P + "block_left_tensile_strength").c_str(), "30e6");
  set((P + "block_left_fracture_energy").c_str(), "40");
  set((P + "block_left_joint_penalty").c_str(), "7e13");
  set((P + "block_right_discretisation").c_str(), "fem");
  set((P + "contact").c_str(), "1");
  set((P + "output_dir").c_str(), std::string(FDEM_TEST_OUTPUT_DIR) + "/c3d_");
  set((P + "write_fields").c_str(), "0");
  set((P + "progress_interval").c_str(), "0");
  FDem fd;
  Vec  U, F;
  ASSERT_NO_FATAL_FAILURE(create("c3d_", &fd, &U, &F));
  ASSERT_EQ(fd->dim, 3);
  const fdem::ContactState &C = *fd->contact;
  fdem::Joints             &J = fd->joints;
  const int                 nen = 4;
  auto slot_of = [&](PetscInt e, const PetscReal *X) {
    for (int c = 0; c < nen; ++c)
      if (std::equal(X, X + 3, &fd->elem_Xref[3 * (nen * e + c)])) return c;
    return -1;
  };
  auto n_shared = [&](PetscInt a, PetscInt b) {
    int n = 0;
    for (int c = 0; c < nen; ++c) n += slot_of(b, &fd->elem_Xref[3 * (nen * a + c)]) >= 0;
    return n;
  };
  // An interior vertex V of the left cube: no face through it is open (group -1 at V).
  const PetscReal *V = nullptr;
  std::vector<PetscInt> around;
  for (PetscInt e = 0; e < fd->n_owned_cells && !V; ++e) {
    if (fd->elem_region[e] != 0) continue;
    for (int c = 0; c < nen && !V; ++c) {
      if (C.corner_group[nen * e + c] >= 0) continue;
      const PetscReal *X = &fd->elem_Xref[3 * (nen * e + c)];
      if (X[0] < -0.0099 || X[0] > -0.0001 || X[1] < 1e-4 || X[1] > 0.0099 || X[2] < 1e-4 || X[2] > 0.0099) continue;
      V = X;
    }
  }
  ASSERT_NE(V, nullptr) << "no interior vertex in the left cube";
  for (PetscInt o = 0; o < fd->n_owned_cells; ++o)
    if (slot_of(o, V) >= 0) around.push_back(o);
  for (PetscInt o : around) EXPECT_LT(C.corner_group[nen * o + slot_of(o, V)], 0) << "interior vertex: no open face at it";
  // Faces through V: the joints between the cells around V (face k of e holds V when V's slot is k, k+1 or k+2).
  auto joints_at_V = [&](PetscInt e) {
    std::vector<std::pair<PetscInt, PetscInt>> out; // (joint, other cell)
    const int s = slot_of(e, V);
    for (int k = 0; k < nen; ++k) {
      const PetscInt ej = fd->elem_face_joint[nen * e + k];
      if (ej < 0 || (s - k + nen) % nen >= 3) continue;
      const PetscInt j = ej >> 1;
      out.emplace_back(j, J.cells[2 * j] == e ? J.cells[2 * j + 1] : J.cells[2 * j]);
    }
    return out;
  };
  // a, b sharing V and fewer than three vertices, as far apart in the graph as possible: a path by BFS.
  const PetscInt a = around[0];
  std::map<PetscInt, std::pair<PetscInt, PetscInt>> came; // cell -> (previous cell, joint)
  std::vector<PetscInt> queue{a};
  came[a] = {-1, -1};
  for (size_t q = 0; q < queue.size(); ++q)
    for (auto [j, o] : joints_at_V(queue[q]))
      if (!came.count(o)) came[o] = {queue[q], j}, queue.push_back(o);
  ASSERT_EQ(queue.size(), around.size()) << "the cells around an interior vertex are linked by the faces through it";
  PetscInt b = -1;
  for (auto it = queue.rbegin(); it != queue.rend() && b < 0; ++it)
    if (n_shared(a, *it) < 3) b = *it;
  ASSERT_GE(b, 0);
  std::vector<PetscInt> path;
  for (PetscInt c = b; came[c].first >= 0; c = came[c].first) path.push_back(came[c].second);
  ASSERT_GE(path.size(), 2u);
  // Every joint through V broken, those of the path only opened (one point of three).
  std::vector<PetscInt> at_V;
  for (PetscInt o : around)
    for (auto [j, other] : joints_at_V(o)) at_V.push_back(j);
  for (PetscInt j : at_V) {
    const bool kept = std::find(path.begin(), path.end(), j) != path.end();
    for (int i = 0; i < 3; ++i) J.damage[3 * j + i] = (kept && i > 0) ? 0.0 : 1.0;
  }
  ASSERT_EQ(fdem::CommitDamage(fd, U, false), 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  const PetscInt ga = C.corner_group[nen * a + slot_of(a, V)], gb = C.corner_group[nen * b + slot_of(b, V)];
  EXPECT_GE(ga, 0) << "V is on open faces now";
  EXPECT_EQ(ga, gb) << "linked through the path's glued faces";
  EXPECT_FALSE(pair_listed(C, a, b));
  // The groups are the components: a cell off the path is alone at V.
  PetscInt alone = 0;
  for (PetscInt o : around) {
    const bool on_path = o == a || std::any_of(path.begin(), path.end(), [&](PetscInt j) { return J.cells[2 * j] == o || J.cells[2 * j + 1] == o; });
    if (!on_path) alone += C.corner_group[nen * o + slot_of(o, V)] != ga;
  }
  EXPECT_EQ(alone + 1 + (PetscInt)path.size(), (PetscInt)around.size());
  // The path broken too.
  for (PetscInt j : path)
    for (int i = 0; i < 3; ++i) J.damage[3 * j + i] = 1.0;
  ASSERT_EQ(fdem::CommitDamage(fd, U, false), 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  EXPECT_NE(C.corner_group[nen * a + slot_of(a, V)], C.corner_group[nen * b + slot_of(b, V)]);
  EXPECT_TRUE(pair_listed(C, a, b)) << "separate pieces at V: they may touch";
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

// Two bodies meshed apart that meet with zero gap (decision 30): the glass
// block of block-on-support.geo on its steel block, whose meshes have
// coincident vertices along y = 0 but share none. Pushed rigidly into the
// support by a fiftieth of an element, every glass cell must feel every
// support cell it overlaps: the contact force on each glass cell equals the
// kernel's, called directly on all glass-support pairs (brute force). Cells
// of the two bodies that meet at one coincident vertex are not corner
// neighbours: nothing links them, and their corner group labels (positions
// within two different vertices' rings) must not be compared.
TEST(ContactActivity, BodiesMeetingAtCoincidentVerticesTouchEverywhere)
{
  FDem fd;
  Vec  U, F;
  ASSERT_NO_FATAL_FAILURE(make_blocks("coincident_", "0", &fd, &U, &F));
  ASSERT_TRUE(fd->alias_local) << "serial test: the state vector is indexed by the local offsets";
  const fdem::ContactState &C = *fd->contact;
  const PetscInt            glass = fd->elem_region[0] == 0 ? 0 : 1, n_regions = (PetscInt)fd->regions.size();
  ASSERT_EQ(n_regions, 2);
  // Precondition: glass and support cells with coincident reference corners.
  PetscInt coincident = 0;
  for (PetscInt g = 0; g < fd->n_owned_cells; ++g)
    for (PetscInt s = 0; s < fd->n_owned_cells; ++s)
      if (fd->elem_region[g] == glass && fd->elem_region[s] != glass)
        for (int c = 0; c < 3; ++c) coincident += has_vertex(fd, s, &fd->elem_Xref[2 * (3 * g + c)]);
  ASSERT_GT(coincident, 20) << "the two blocks' meshes have no coincident vertices along y = 0";
  // The glass rigidly down by h/50 (no elastic or joint force).
  const PetscReal delta = 2e-5;
  PetscScalar    *u;
  ASSERT_EQ(VecGetArray(U, &u), 0);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    if (fd->elem_region[e] == glass)
      for (int c = 0; c < 3; ++c) u[fd->elem_uoff[3 * e + c] + 1] = -delta;
  ASSERT_EQ(VecRestoreArray(U, &u), 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  ASSERT_TRUE(C.conservative);
  const std::vector<fdem::contact::Tri> x = current_triangles(fd, U);
  PetscInt  touching = 0;
  PetscReal fmax = 0, total_expected = 0, total_computed = 0;
  for (PetscInt g = 0; g < fd->n_owned_cells; ++g) {
    if (fd->elem_region[g] != glass) continue;
    fdem::contact::Tri expected = fdem::contact::Tri::Zero(), computed;
    for (PetscInt s = 0; s < fd->n_owned_cells; ++s) {
      if (fd->elem_region[s] == glass) continue;
      const fdem::contact::ContactResult r = fdem::contact::triangle_contact_conservative(x[g], x[s], C.pair_penalty[glass * n_regions + fd->elem_region[s]]);
      if (!r.touching) continue;
      touching++;
      expected += fd->thickness * r.force_c;
      EXPECT_TRUE(pair_listed(C, g, s)) << "glass cell " << g << " overlaps support cell " << s << " (area " << r.overlap_area << " m^2) unseen";
    }
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 2; ++d) computed(d, c) = C.elem_force[6 * g + 2 * c + d];
    fmax = std::max(fmax, expected.cwiseAbs().maxCoeff());
    EXPECT_LE((computed - expected).cwiseAbs().maxCoeff(), 1e-9 * std::max(fmax, 1.0)) << "glass cell " << g << ": contact force\n" << computed << "\nkernel, all support cells:\n" << expected;
    total_expected += expected.row(1).sum();
    total_computed += computed.row(1).sum();
  }
  EXPECT_GT(touching, 20);
  // The support pushes the glass up, and all of it arrives.
  EXPECT_GT(total_expected, 0.0);
  EXPECT_NEAR(total_computed, total_expected, 1e-9 * total_expected);
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

// The candidate list of a search must hold every pair that can touch before the next
// (decision 31: pairs are dropped when a face plane of one has the other more than the
// buffer beyond it). The support 0.3 buffer below the glass at the search; then every node
// moves by less than half the buffer (no new search), the two blocks towards each other by
// 0.22 buffer each and at random: every glass-support pair that now overlaps must be listed
// (a filter at zero distance instead of the buffer misses them).
TEST(ContactActivity, CandidatesHoldEveryPairThatCanTouchBeforeTheNextSearch)
{
  FDem fd;
  Vec  U, F;
  ASSERT_NO_FATAL_FAILURE(make_blocks("candidates_", "5e-5", &fd, &U, &F));
  ASSERT_TRUE(fd->alias_local) << "serial test: the state vector is indexed by the local offsets";
  const fdem::ContactState &C = *fd->contact;
  const PetscInt            glass = fd->elem_region[0] == 0 ? 0 : 1, searches = C.searches;
  ASSERT_GT(5e-5, 0.2 * C.buffer);
  ASSERT_LT(5e-5, 0.4 * C.buffer) << "the gap must be a fraction of the buffer (" << C.buffer << " m)";
  const PetscReal approach = 0.22 * C.buffer, step = 0.1 * C.buffer; // |motion| <= 0.22 + 0.14 buffer
  std::srand(7);
  PetscScalar *u;
  ASSERT_EQ(VecGetArray(U, &u), 0);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 2; ++d) {
        const PetscInt k = fd->elem_uoff[3 * e + c] + d;
        if (fd->elem_region[e] != glass && u[k] != 0.0) continue; // a shared support node moved already
        u[k] = step * (2.0 * std::rand() / RAND_MAX - 1.0) + (d == 1 ? (fd->elem_region[e] == glass ? -approach : approach) : 0.0);
      }
  ASSERT_EQ(VecRestoreArray(U, &u), 0);
  const std::vector<fdem::contact::Tri> moved = current_triangles(fd, U);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  ASSERT_EQ(C.searches, searches) << "the motion is below half the buffer: no new search";
  PetscInt overlapping = 0;
  for (PetscInt g = 0; g < fd->n_owned_cells; ++g)
    for (PetscInt s = 0; s < fd->n_owned_cells; ++s)
      if (fd->elem_region[g] == glass && fd->elem_region[s] != glass && fdem::contact::triangle_contact(moved[g], moved[s], 1.0).touching) {
        overlapping++;
        EXPECT_TRUE(pair_listed(C, g, s)) << "glass cell " << g << " overlaps support cell " << s << " unlisted";
      }
  EXPECT_GT(overlapping, 10);
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}
