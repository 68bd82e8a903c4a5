# Tests of the per-device DEM geometry builders (sim_core/src/meters/<device>_geometry.cpp), one
# target per device.

sowsim_add_gtest(NAME finger_spoon_geometry_test
  SOURCES finger_spoon_geometry_test.cpp
  LIBS sowsim::meters
  LABELS unit)

sowsim_add_gtest(NAME meter_geometry_cell_wheel_tests
  SOURCES cell_wheel_geometry_test.cpp
  LIBS sowsim::meters
  LABELS unit)

sowsim_add_gtest(NAME pickup_finger_geometry_test
  SOURCES pickup_finger_geometry_test.cpp
  LIBS sowsim::meters
  LABELS unit)

# horizontal disc builder (every geometry field, cross-section from the seed).
sowsim_add_gtest(NAME horizontal_disc_geometry_test
  SOURCES horizontal_disc_geometry_test.cpp
  LIBS sowsim::meters
  LABELS unit)
