# Service throughput benchmark (label bench): a bounded run of 300 jobs through server + 2
# workers; fails if a job fails or the rate falls below a floor far under the 1000 jobs/s target
# (the machine is shared). The full 5000-job run: tests/bench/service/run_service_bench.sh.
if(TARGET sowsim-server AND TARGET sowsim-worker)
  add_test(NAME bench_service_throughput
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_service_bench.sh --jobs 300 --min-rate 20)
  set_tests_properties(bench_service_throughput PROPERTIES
    LABELS bench
    TIMEOUT 240
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()

# The submit path's CPU work before the store (validation bridge + job row) per example document.
add_executable(sowsim_bench_submit submit_bench.cpp)
target_link_libraries(sowsim_bench_submit PRIVATE sowsim_server_lib benchmark::benchmark
                      sowsim::options)
target_compile_definitions(sowsim_bench_submit PRIVATE SOWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench.submit_validate COMMAND sowsim_bench_submit --benchmark_min_time=0.05)
set_tests_properties(bench.submit_validate PROPERTIES LABELS bench TIMEOUT 120)

# The gate's route lookup: match_route against every route's regex in turn.
add_executable(sowsim_bench_routes route_bench.cpp)
target_link_libraries(sowsim_bench_routes PRIVATE sowsim_server_lib benchmark::benchmark
                      sowsim::options)
add_test(NAME bench.route_match COMMAND sowsim_bench_routes --benchmark_min_time=0.05)
set_tests_properties(bench.route_match PROPERTIES LABELS bench TIMEOUT 60)
