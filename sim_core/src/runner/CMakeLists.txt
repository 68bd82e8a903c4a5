# sowsim_runner: runs a parsed job at its fidelity level, summarises the replicates and writes the
# result document.
add_library(sowsim_runner STATIC
  run_job.cpp
  analytic_level.cpp
  dem_level.cpp
  result_json.cpp)
add_library(sowsim::runner ALIAS sowsim_runner)
target_link_libraries(sowsim_runner
  PUBLIC sowsim::common sowsim::scene sowsim::analytic sowsim::metrics sowsim::meters
  PRIVATE nlohmann_json::nlohmann_json)
