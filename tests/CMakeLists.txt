# Unit tests: every tests/unit/test_*.cxx is one GoogleTest binary, and every
# TEST in it its own ctest entry, named unit.<Suite>.<Case> (so `ctest -R
# unit.ContactKernel` runs one suite); `ctest -L <binary>` runs one binary.
# Module tests write their runs under FDEM_TEST_OUTPUT_DIR, one directory per
# case, so that cases can run alone and side by side (ctest -j).
include(GoogleTest)
file(GLOB FDEM_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cxx)
foreach(src ${FDEM_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/support/gtest_petsc_main.cxx)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE fdem GTest::gtest)
  target_compile_definitions(${name} PRIVATE FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             FDEM_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/unit-output")
  gtest_discover_tests(${name} TEST_PREFIX unit. DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${name} TIMEOUT 300)
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
