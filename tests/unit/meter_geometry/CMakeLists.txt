# Tests of the per-device DEM geometry builders (sim_core/src/meters/<device>_geometry.cpp), one
# target per device.

sowsim_add_gtest(NAME finger_spoon_geometry_test
  SOURCES finger_spoon_geometry_test.cpp
  LIBS sowsim::meters
  LABELS unit)
