# DEM meter levels: seconds per 100 released seeds per device and level (tests/bench/meters/
# run_meter_bench.sh prints the table). The program reads the example documents from the source
# tree.
add_library(sowsim_bench_examples STATIC bench_examples.cpp)
target_link_libraries(sowsim_bench_examples PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE sowsim::options)
target_compile_definitions(sowsim_bench_examples PRIVATE SOWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sowsim_bench_meters meter_bench.cpp)
target_link_libraries(sowsim_bench_meters PRIVATE sowsim::runner sowsim::scene
                      sowsim_bench_examples sowsim::options)

# Diagnostics of the meter levels (read-outs, events, the pickup's clamps frame by frame): the
# probes that were DISABLED_ tests; nothing asserted, nothing registered with CTest.
add_executable(sowsim_probe_meters meter_probe.cpp)
target_link_libraries(sowsim_probe_meters PRIVATE sowsim::runner sowsim::meters sowsim::scene
                      sowsim_bench_examples sowsim::options)

# Bounded CI form: the disc at dem_coarse for a handful of spacings; the figures are printed, not
# asserted (the machine is shared).
add_test(NAME bench.meters_disc_coarse
         COMMAND sowsim_bench_meters horizontal_disc dem_coarse 10)
set_tests_properties(bench.meters_disc_coarse PROPERTIES LABELS bench TIMEOUT 300)

# Finger-spoon diagnosis (where the seeds are, per-pocket read-outs, events): not a test.
add_executable(sowsim_probe_finger_spoon finger_spoon_probe.cpp)
target_link_libraries(sowsim_probe_finger_spoon PRIVATE sowsim::runner sowsim::meters sowsim::scene
                      nlohmann_json::nlohmann_json sowsim::options)
target_compile_definitions(sowsim_probe_finger_spoon PRIVATE
                           SOWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Cell-wheel diagnosis (where the seeds of each read-out lie in the cell's rim coordinates): not
# a test.
add_executable(sowsim_probe_cell_wheel cell_wheel_probe.cpp)
target_link_libraries(sowsim_probe_cell_wheel PRIVATE sowsim::runner sowsim::meters sowsim::scene
                      sowsim_bench_examples sowsim::options)

# Minimal against maximal scene (GeometryOptions::every_part) per device, bounded: the three
# devices whose every_part parts are built in <device>_every_part.cpp, 6 spacings, one replicate;
# fails when a run fails (a maximal scene that does not build or does not conserve its seeds).
add_test(NAME bench.meters_every_part_bounded
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_every_part.py
          --devices pickup_finger,finger_spoon,cell_wheel --spacings 6 --replicates 1 --nice 0)
set_tests_properties(bench.meters_every_part_bounded PROPERTIES
  LABELS bench TIMEOUT 1800 ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
