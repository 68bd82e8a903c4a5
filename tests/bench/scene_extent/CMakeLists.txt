# Model only what the scene requires, measured (issue 8 item 6): run_scene_extent.py answers each
# device's question with the minimal and the maximal scene through sowsim_run_job_document (one
# job document run in-process, its result document on stdout). The bench test runs its bounded
# form: the two cheapest devices, 8 spacings, one replicate each.
add_executable(sowsim_run_job_document run_job_document.cpp)
target_link_libraries(sowsim_run_job_document PRIVATE sowsim::runner sowsim::scene sowsim::options)

add_test(NAME bench.scene_extent_bounded
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_scene_extent.py
          --devices pickup_finger,horizontal_disc --spacings 8 --replicates 1 --nice 0)
set_tests_properties(bench.scene_extent_bounded PROPERTIES
  LABELS bench TIMEOUT 900 ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
