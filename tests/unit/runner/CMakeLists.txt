sowsim_add_gtest(NAME test_runner
  SOURCES runner_test.cpp result_json_test.cpp
  LIBS sowsim::runner sowsim::scene sowsim::schema nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 120)
# The shipped default calibrations: each geometry field their DEM design moved moves the
# calibrated analytic level too.
sowsim_add_gtest(NAME runner_calibration_fields_test
  SOURCES calibration_fields_test.cpp
  LIBS sowsim::runner sowsim::scene sowsim::meters nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 120)
# Every key a calibration document carries has a description in schemas/calibration.schema.json.
sowsim_add_gtest(NAME runner_calibration_schema_test
  SOURCES calibration_schema_keys_test.cpp
  LIBS sowsim::runner sowsim::schema nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 60)
