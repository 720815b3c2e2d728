// The embedding API (include/fdem/fdem.h): an options prefix, a TS owned by
// the caller, a host's external force, the force evaluation, and a mesh given
// as a file or as the caller's DMPlex.
#include <fdem/fdem.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

const std::string kSource = FDEM_SOURCE_DIR;

void set(const char *name, const std::string &value) { ASSERT_EQ(PetscOptionsSetValue(nullptr, name, value.c_str()), 0); }

// The two steel discs of tests/integration/two_discs.opts, at rest.
void disc_options(const char *p, const char *left = "disc_left", const char *right = "disc_right")
{
  const std::string P = std::string("-") + p + "fdem_";
  for (const char *r : {left, right}) {
    set((P + r + "_density").c_str(), "7800");
    set((P + r + "_youngs_modulus").c_str(), "200e9");
    set((P + r + "_poisson_ratio").c_str(), "0.3");
  }
  set((P + "output_dir").c_str(), std::string(FDEM_TEST_OUTPUT_DIR) + "/" + p); // one per case: cases may run side by side
  set((P + "write_fields").c_str(), "0");
  set((P + "progress_interval").c_str(), "0");
}

// Uniform acceleration a of every node from a host force m_n a.
struct Push {
  Vec       mass;
  PetscReal a[2];
};

PetscErrorCode push(FDem, PetscReal, Vec U, Vec F, void *ctx)
{
  Push              *p = (Push *)ctx;
  const PetscScalar *m;
  PetscScalar       *f;
  PetscInt           n;
  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(F, &n));
  PetscCall(VecGetArrayRead(p->mass, &m));
  PetscCall(VecGetArray(F, &f));
  // Layout per point: displacements then velocities, 2 per node: only the
  // displacement slots carry forces; the velocity slots are ignored.
  for (PetscInt i = 0; i < n; ++i) f[i] += m[i] * p->a[i % 2];
  PetscCall(VecRestoreArray(F, &f));
  PetscCall(VecRestoreArrayRead(p->mass, &m));
  PetscFunctionReturn(0);
}

} // namespace

// Constant acceleration is integrated exactly by central differences:
// u = a t^2/2 at every node, and the host's work equals the kinetic energy.
TEST(LibraryAPI, PrefixOwnTSAndExternalForce)
{
  disc_options("lib_");
  set("-lib_fdem_mesh", kSource + "/tests/integration/meshes/two-discs.geo");
  set("-lib_fdem_probes", "P");
  set("-lib_fdem_probe_P", "-0.015,0");
  FDem fd;
  TS   ts;
  Vec  U, F;
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fd), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(fd, "lib_"), 0);
  ASSERT_EQ(FDemSetFromOptions(fd), 0);
  ASSERT_EQ(FDemSetUp(fd), 0);
  PetscInt ncells, njoints;
  ASSERT_EQ(FDemGetNumElements(fd, &ncells, &njoints), 0);
  EXPECT_EQ(ncells, 1696);
  ASSERT_EQ(FDemCreateState(fd, &U), 0);
  // At the reference state every force vanishes exactly (no strain, no opening).
  ASSERT_EQ(VecDuplicate(U, &F), 0);
  ASSERT_EQ(FDemComputeForces(fd, 0.0, U, F), 0);
  PetscReal fnorm;
  ASSERT_EQ(VecNorm(F, NORM_INFINITY, &fnorm), 0);
  // Only the round-off of F = X X0^-1 - I (~1e-16) times E and the element size.
  EXPECT_LT(fnorm, 1e-13 * 200e9 * 1e-3);
  Push p;
  ASSERT_EQ(FDemGetLumpedMass(fd, &p.mass), 0);
  p.a[0] = 3e3; // large against the round-off self-forces above: nodal push m a >= 1 N
  p.a[1] = -2e3;
  ASSERT_EQ(FDemSetExternalForce(fd, push, &p), 0);
  ASSERT_EQ(TSCreate(PETSC_COMM_WORLD, &ts), 0);
  ASSERT_EQ(FDemSetUpTS(fd, ts), 0);
  PetscReal dtc;
  ASSERT_EQ(FDemGetCriticalTimeStep(fd, &dtc), 0);
  ASSERT_EQ(TSSetTimeStep(ts, 0.5 * dtc), 0);
  ASSERT_EQ(TSSetMaxSteps(ts, 200), 0);
  ASSERT_EQ(TSSolve(ts, U), 0);
  PetscReal t, disp[2], vel[2];
  ASSERT_EQ(TSGetTime(ts, &t), 0);
  ASSERT_EQ(FDemGetProbe(fd, "P", U, disp, vel), 0);
  // The round-off self-forces of the reference state (< 1e-8 N, see fnorm)
  // against pushes of >= 1 N perturb the motion by < 1e-7 of it.
  for (int d = 0; d < 2; ++d) {
    EXPECT_NEAR(disp[d], 0.5 * p.a[d] * t * t, 1e-7 * std::abs(0.5 * p.a[d] * t * t));
    EXPECT_NEAR(vel[d], p.a[d] * t, 1e-7 * std::abs(p.a[d] * t));
  }
  FDemEnergies E;
  ASSERT_EQ(FDemComputeEnergies(fd, U, &E), 0);
  // The host's work, integrated by the trapezoidal rule of f.v, is exact for
  // v linear in t: it equals the kinetic energy; nothing is strained.
  EXPECT_NEAR(E.external_work, E.kinetic, 1e-7 * E.kinetic);
  EXPECT_LT(E.elastic, 1e-10 * E.kinetic);
  ASSERT_EQ(VecDestroy(&F), 0);
  ASSERT_EQ(VecDestroy(&U), 0);
  ASSERT_EQ(TSDestroy(&ts), 0);
  ASSERT_EQ(FDemDestroy(&fd), 0);
}

// A caller's DMPlex gives the same model as the file: its regions are named
// after the "Cell Sets" values (gmsh physical tags 1 and 2 of two-discs.geo).
TEST(LibraryAPI, MeshFromCallersDM)
{
  disc_options("dma_");
  disc_options("dmb_", "cells1", "cells2");
  set("-dma_fdem_mesh", kSource + "/tests/integration/meshes/two-discs.geo");
  FDem fa, fb;
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fa), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(fa, "dma_"), 0);
  ASSERT_EQ(FDemSetFromOptions(fa), 0);
  ASSERT_EQ(FDemSetUp(fa), 0); // meshes the .geo into <output dir of dma_>/mesh.msh
  PetscReal dta, dtb;
  PetscInt  na, nb;
  ASSERT_EQ(FDemGetCriticalTimeStep(fa, &dta), 0);
  ASSERT_EQ(FDemGetNumElements(fa, &na, nullptr), 0);
  DM dm;
  ASSERT_EQ(DMPlexCreateGmshFromFile(PETSC_COMM_WORLD, (std::string(FDEM_TEST_OUTPUT_DIR) + "/dma_/mesh.msh").c_str(), PETSC_TRUE, &dm), 0);
  ASSERT_EQ(FDemCreate(PETSC_COMM_WORLD, &fb), 0);
  ASSERT_EQ(FDemSetOptionsPrefix(fb, "dmb_"), 0);
  ASSERT_EQ(FDemSetFromOptions(fb), 0);
  ASSERT_EQ(FDemSetDM(fb, dm), 0);
  ASSERT_EQ(DMDestroy(&dm), 0);
  ASSERT_EQ(FDemSetUp(fb), 0);
  ASSERT_EQ(FDemGetCriticalTimeStep(fb, &dtb), 0);
  ASSERT_EQ(FDemGetNumElements(fb, &nb, nullptr), 0);
  EXPECT_EQ(na, nb);
  EXPECT_EQ(dta, dtb); // same mesh, same canonical node order: bit-identical
  ASSERT_EQ(FDemDestroy(&fa), 0);
  ASSERT_EQ(FDemDestroy(&fb), 0);
}
