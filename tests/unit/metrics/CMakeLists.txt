sowsim_add_gtest(NAME metrics_unit_test
  SOURCES spacing_test.cpp fill_test.cpp summary_test.cpp acceptance_test.cpp proportion_test.cpp
  LIBS sowsim::metrics
  LABELS unit
  TIMEOUT 60)
