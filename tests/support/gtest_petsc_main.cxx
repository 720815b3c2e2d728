// GoogleTest main shared by the unit tests: PETSc (and MPI) are initialised
// once so that module tests can create PETSc objects; kernel tests ignore it.
// Listing the cases (--gtest_list_tests, which gtest_discover_tests runs at
// build time) touches neither: it must work wherever the build runs.
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char **argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  if (GTEST_FLAG_GET(list_tests)) return RUN_ALL_TESTS();
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int rc = RUN_ALL_TESTS();
  PetscCall(PetscFinalize());
  return rc;
}
