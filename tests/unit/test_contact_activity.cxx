// Which elements take part in contact (docs/DECISIONS.md 11): a cell joins
// once one of its vertices lies on an open edge, and a joint with one broken
// point already opens its edge (its faces can gape wide enough for a fragment
// to enter), while the joint's own two cells stay out of contact with each
// other until the whole joint is broken. White-box: reads the contact state after a force
// evaluation of the glass disc of two-discs.geo.
#include "contact/contact_assembly.hh"
#include "core/fdem_impl.hh"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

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
  for (const auto &pr : C.grid.pairs()) {
    const PetscInt i = C.owner_local[pr.first], j = C.owner_local[pr.second];
    if ((i == a && j == b) || (i == b && j == a)) return true;
  }
  return false;
}

} // namespace

TEST(ContactActivity, HalfBrokenJointOpensItsCellsToContactButNotToEachOther)
{
  const std::string P = "-act_fdem_";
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
  set((P + "output_dir").c_str(), "/tmp/fdem-unit-activity");
  set((P + "write_fields").c_str(), "0");
  set((P + "progress_interval").c_str(), "0");
  FDem fd;
  Vec  U, F;
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fd), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(fd, "act_"), 0);
  ASSERT_EQ(FDemSetFromOptions(fd), 0);
  ASSERT_EQ(FDemSetUp(fd), 0);
  ASSERT_EQ(FDemCreateState(fd, &U), 0);
  ASSERT_EQ(VecDuplicate(U, &F), 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  const fdem::ContactState &C = *fd->contact;
  const fdem::Joints       &J = fd->joints;
  // An interior glass cell: three glued edges, itself and its three neighbours not in contact.
  auto neighbour = [&](PetscInt e, int k) {
    const PetscInt ej = fd->elem_edge_joint[3 * e + k], j = ej >> 1;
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
  const PetscInt f = neighbour(e, 0), j = fd->elem_edge_joint[3 * e] >> 1;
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
