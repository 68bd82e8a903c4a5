# DEM meter levels: seconds per 100 released seeds per device and level (tests/bench/meters/
# run_meter_bench.sh prints the table). The program reads the example documents from the source
# tree.
add_executable(sowsim_bench_meters meter_bench.cpp)
target_link_libraries(sowsim_bench_meters PRIVATE sowsim::runner sowsim::scene
                      nlohmann_json::nlohmann_json sowsim::options)
target_compile_definitions(sowsim_bench_meters PRIVATE SOWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Bounded CI form: the disc at dem_coarse for a handful of spacings; the figures are printed, not
# asserted (the machine is shared).
add_test(NAME bench.meters_disc_coarse
         COMMAND sowsim_bench_meters horizontal_disc dem_coarse 10)
set_tests_properties(bench.meters_disc_coarse PROPERTIES LABELS bench TIMEOUT 300)
