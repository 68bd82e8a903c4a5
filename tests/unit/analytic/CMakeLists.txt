sowsim_add_gtest(NAME analytic_unit_test
  SOURCES kinematics_test.cpp flight_test.cpp motor_profile_test.cpp simulate_test.cpp seeds_test.cpp
          calibration_test.cpp compensation_test.cpp known_cases_test.cpp mechanisms_test.cpp
  LIBS sowsim::analytic
  LABELS unit
  TIMEOUT 120)
# motor_profile_test reaches into the module's internal header.
target_include_directories(analytic_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/sim_core/src/analytic)
# The not_modelled lists checked end to end: every scene field changed in a job document, parsed,
# run at the analytic level and its metrics compared.
sowsim_add_gtest(NAME analytic_disclosure_test
  SOURCES disclosure_test.cpp
  LIBS sowsim::runner sowsim::scene sowsim::schema nlohmann_json::nlohmann_json
  LABELS unit
  TIMEOUT 120)
# The fill calibration fit: a known surface recovered from synthetic counts.
sowsim_add_gtest(NAME analytic_fill_calibration_test
  SOURCES fill_calibration_test.cpp
  LIBS sowsim::analytic
  LABELS unit
  TIMEOUT 120)
