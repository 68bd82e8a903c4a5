# Trade studies through the real server and workers (issue 8 items 1 and 5). The bounded form of
# the per-device convergence ladders: every device's time-step, shear-modulus and spheres-per-seed
# ladders at dem_coarse with 4 spacings and one replicate per rung; it fails when a rung does not
# succeed or a ladder gets no verdict (the verdicts themselves rest on intervals this small run
# cannot narrow, so they are printed, not asserted).
add_test(NAME bench.trade_convergence_ladders_bounded
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_convergence_ladders.py
          --spacings 4 --replicates 1 --timeout 2400)
set_tests_properties(bench.trade_convergence_ladders_bounded PROPERTIES
  LABELS bench TIMEOUT 5400 ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
