sowsim_add_gtest(NAME dem_unit_tests
  SOURCES test_clump_template.cpp test_simulation.cpp test_determinism.cpp test_wall_api.cpp test_engine_fixes.cpp test_guard_trip.cpp test_rocking_wall.cpp test_fast_skin.cpp
  LIBS sowsim::dem
  LABELS unit
  TIMEOUT 120)
sowsim_add_gtest(NAME dem_checkpoint_tests
  SOURCES test_checkpoint.cpp
  LIBS sowsim::dem
  LABELS unit
  TIMEOUT 120)
sowsim_add_gtest(NAME dem_clump_contact_tests
  SOURCES test_clump_contact.cpp
  LIBS sowsim::dem
  LABELS unit
  TIMEOUT 60)
sowsim_add_gtest(NAME dem_stage_digest_tests
  SOURCES test_stage_digest.cpp
  LIBS sowsim::dem sowsim::geometry
  LABELS unit
  TIMEOUT 120)
