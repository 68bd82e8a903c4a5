sowsim_add_gtest(NAME test_scene
  SOURCES registry_test.cpp materials_test.cpp defaults_test.cpp parse_test.cpp
          semantic_test.cpp parse_speed_test.cpp device_list_test.cpp
  LIBS sowsim::scene sowsim::schema nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 120)
# defaults_test counts the fields of the module's internal field list (sim_core/src/scene/fields.hpp).
target_include_directories(test_scene PRIVATE ${PROJECT_SOURCE_DIR}/sim_core/src/scene)
