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
