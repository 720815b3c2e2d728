# Whole-run tests: python scripts (Debian's /usr/bin/python3 with numpy, h5py)
# that run `impact` on small meshes and check physical facts.
find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(FDEM_TEST_ENV "FDEM_IMPACT=$<TARGET_FILE:impact>" "PYTHONDONTWRITEBYTECODE=1"
    "OMPI_ALLOW_RUN_AS_ROOT=1" "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" "OMPI_MCA_rmaps_base_oversubscribe=1")
file(GLOB FDEM_RUN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(script ${FDEM_RUN_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME run.${name} COMMAND ${SYSTEM_PYTHON} ${script})
  set_tests_properties(run.${name} PROPERTIES ENVIRONMENT "${FDEM_TEST_ENV}" TIMEOUT 900)
endforeach()
set_tests_properties(run.test_mpi run.test_arkode run.test_mpi_contact run.test_mpi_contact_beam run.test_delamination run.test_restart_ranks run.test_laminated_beam run.test_mpi_contact_3d run.test_mpi_fracture_3d PROPERTIES PROCESSORS 2)
# Exits 77 only when ParaView's python modules are missing (scripts/setup.sh installs them).
set_tests_properties(run.test_paraview PROPERTIES SKIP_RETURN_CODE 77 PROCESSORS 2)
# Unit tests of python-tools/classify_regime.py (docs/REGIMES.md) on constructed joint
# patterns: one ctest entry regime.<case> per case_<case> function of regime_cases.py.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regime_cases.py)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/regime_cases.py FDEM_REGIME_DEFS REGEX "^def case_[a-z0-9_]+\\(")
foreach(def ${FDEM_REGIME_DEFS})
  string(REGEX REPLACE "^def case_([a-z0-9_]+)\\(.*" "\\1" case "${def}")
  add_test(NAME regime.${case} COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regime_cases.py ${case})
  set_tests_properties(regime.${case} PROPERTIES ENVIRONMENT "${FDEM_TEST_ENV}" TIMEOUT 60)
endforeach()
