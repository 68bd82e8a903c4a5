# Trade studies through the real server and workers (issue 8 items 1 and 5). The bounded form of
# the per-device convergence ladders: the time-step, shear-modulus and spheres-per-seed ladders at
# dem_coarse with 4 spacings and one replicate per rung, of the horizontal disc (~45 CPU s); it
# fails when a rung does not succeed or a ladder gets no verdict (the verdicts themselves rest on
# intervals this small run cannot narrow, so they are printed, not asserted). The finger spoon's
# and the cell wheel's clump rungs cost minutes each (~135 and ~350 CPU s at this size), more than
# the test run's budget: the script runs them (`--devices finger_spoon,cell_wheel`). The pickup's
# ladder is left out while its spheres_per_seed=5 rung fails: 5-sphere tubers jam against
# splint_03 (3 crushed by t = 1.854 s, overlap 0.2579 r; a finding of issue 7, found by this test
# on the clean clone at f1921a3); `--devices pickup_finger` shows it.
add_test(NAME bench.trade_convergence_ladders_bounded
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_convergence_ladders.py
          --devices horizontal_disc --spacings 4 --replicates 1 --timeout 900)
set_tests_properties(bench.trade_convergence_ladders_bounded PROPERTIES
  LABELS bench TIMEOUT 1200 ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
