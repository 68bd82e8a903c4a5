# Tests of sowsim::meters: seed clumps and the DEM meter run.
sowsim_add_gtest(NAME meters_seed_shapes_tests
  SOURCES seed_shapes_test.cpp
  LIBS sowsim::meters
  LABELS unit
  TIMEOUT 120)
