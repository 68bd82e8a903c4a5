sowsim_add_gtest(NAME doe_unit_tests
  SOURCES test_fdist.cpp test_designs.cpp test_analysis.cpp test_maize_ccd.cpp test_desirability.cpp
          test_json_api.cpp
  LIBS sowsim::doe Eigen3::Eigen nlohmann_json::nlohmann_json
  LABELS unit
  TIMEOUT 120)
# Same g++ 12 false positive inside Eigen's AVX-512 kernels as in sim_core/src/doe/analysis.cpp.
set_source_files_properties(test_maize_ccd.cpp PROPERTIES COMPILE_OPTIONS
                          $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
