// GoogleTest main shared by the unit tests: PETSc (and MPI) are initialised
// once so that module tests can create PETSc objects; kernel tests ignore it.
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char **argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int rc = RUN_ALL_TESTS();
  PetscCall(PetscFinalize());
  return rc;
}
