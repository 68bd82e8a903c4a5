# The angle-of-repose calibration scene (issue 8 item 5): the read-out on synthetic cones (unit)
# and the lifted-cylinder scene's friction trends (physics, ~30 s CPU).
sowsim_add_gtest(NAME repose_fit_test
  SOURCES repose_fit_test.cpp
  LIBS sowsim::meters
  LABELS unit TIMEOUT 60)
sowsim_add_gtest(NAME repose_scene_test
  SOURCES repose_scene_test.cpp
  LIBS sowsim::meters
  LABELS physics TIMEOUT 240)
# the calibrated material row: selected by a job, reproduces its angle (~15 s CPU)
sowsim_add_gtest(NAME repose_calibrated_row_test
  SOURCES repose_calibrated_row_test.cpp
  LIBS sowsim::meters sowsim::scene
  LABELS physics TIMEOUT 240)
