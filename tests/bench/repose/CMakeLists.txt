# Angle-of-repose calibration (issue 8 item 5): one lifted-cylinder run per invocation of
# sowsim_repose_probe; tests/bench/repose/run_repose_sweep.sh sweeps the friction pair and prints
# the table.
add_executable(sowsim_repose_probe repose_probe.cpp)
target_link_libraries(sowsim_repose_probe PRIVATE sowsim::meters sowsim::options)

# Bounded CI form: one small heap at the published pair, printed, not asserted.
add_test(NAME bench.repose_probe COMMAND sowsim_repose_probe seeds=1000)
set_tests_properties(bench.repose_probe PROPERTIES LABELS bench TIMEOUT 300)
