# Trade studies through the real server and workers (issue 8 items 1 and 5). The bounded form of
# the per-device convergence ladders: the time-step, shear-modulus and spheres-per-seed ladders at
# dem_coarse with 4 spacings and one replicate per rung, of the pickup finger and the horizontal
# disc (~5 and ~45 CPU s); it
# fails when a rung does not succeed or a ladder gets no verdict (the verdicts themselves rest on
# intervals this small run cannot narrow, so they are printed, not asserted). The finger spoon's
# and the cell wheel's clump rungs cost minutes each (~135 and ~350 CPU s at this size), more than
# the test run's budget: the script runs them (`--devices finger_spoon,cell_wheel`). The pickup's
# spheres_per_seed=5 rung jammed at the level's floor softening x 0.05 (3 tubers crushed against
# splint_03 by t = 1.854 s; found by this test on the clean clone at f1921a3): clumps now take the
# softening rule's bound on their smallest sphere (issue 7, DemPickupJob.FiveSphereTubers...).
add_test(NAME bench.trade_convergence_ladders_bounded
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_convergence_ladders.py
          --devices pickup_finger,horizontal_disc --spacings 4 --replicates 1 --timeout 900)
set_tests_properties(bench.trade_convergence_ladders_bounded PROPERTIES
  LABELS bench TIMEOUT 1200 ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}")
