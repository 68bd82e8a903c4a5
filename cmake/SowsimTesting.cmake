# sowsim_add_gtest(NAME name SOURCES a.cpp b.cpp LIBS lib... LABELS unit|physics|integration|bench|slow
#                  [TIMEOUT seconds] [ENVIRONMENT VAR=value ...])
# One helper so that every test gets the same options, labels and discovery. One label per test:
# gtest_discover_tests (CMake 3.25) writes a list's items as separate words, so a second label
# would be read as a property name. `slow` marks what deploy/test.sh leaves out by default.
include(GoogleTest)

# The data the tests read, all inside this repository (tests/data/README.md names each file's
# source): the verification cases and the material table, and the LIGGGHTS anchor scenes' initial
# states and meshes. Nothing at build, test or run time reads outside the repository.
set(SOWSIM_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")
set(SOWSIM_LIGGGHTS_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/bench/dem/liggghts/data")

function(sowsim_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;ENVIRONMENT" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main sowsim::options)
  target_compile_definitions(${T_NAME} PRIVATE
    SOWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SOWSIM_DATA_DIR="${SOWSIM_DATA_DIR}"
    SOWSIM_LIGGGHTS_DATA_DIR="${SOWSIM_LIGGGHTS_DATA_DIR}"
    SOWSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  list(LENGTH T_LABELS n_labels)
  if(NOT n_labels EQUAL 1)
    message(FATAL_ERROR "sowsim_add_gtest(${T_NAME}): LABELS takes one label, got '${T_LABELS}'")
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${T_NAME}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} ENVIRONMENT "${T_ENVIRONMENT}"
    DISCOVERY_TIMEOUT 60)
endfunction()
