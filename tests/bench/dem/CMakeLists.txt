# DEM throughput benchmark against LIGGGHTS (label bench). The program reads the anchor scenes'
# initial states and meshes from liggghts/data (copied into the repository, see liggghts/README.md); run_vs_liggghts.sh runs both codes (QUICK=1: short sowsim-only CI form).
if(NOT TARGET sowsim::dem)
  return()
endif()
add_executable(sowsim_bench_dem bench_main.cpp bench_scenes.cpp)
target_link_libraries(sowsim_bench_dem PRIVATE sowsim::dem sowsim::geometry sowsim::options)
target_compile_definitions(sowsim_bench_dem PRIVATE
  SOWSIM_LIGGGHTS_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/liggghts/data")

add_test(NAME bench_dem_quick
  COMMAND ${CMAKE_COMMAND} -E env QUICK=1 BENCH_BIN=$<TARGET_FILE:sowsim_bench_dem>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/run_vs_liggghts.sh)
set_tests_properties(bench_dem_quick PROPERTIES
  LABELS bench TIMEOUT 120
  # the script exits non-zero when a sowsim phase has no result; "FAILED" marks a crashed run
  FAIL_REGULAR_EXPRESSION "FAILED|PROBLEM")
