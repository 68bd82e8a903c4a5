# Tests of sowsim::meters: seed clumps and the DEM meter run.

# DEM meter jobs through runner::run_job (dem_coarse / dem_fine levels). The disc's 80-spacing run
# at 12.5 mm, 4 km/h (CoarseCellsAt12_5mmAnd4KmhEmptyOneByOneNotInRuns) costs 43 CPU s and took
# 368 s wall at load 13 (timed out at 240 s there).
sowsim_add_gtest(NAME test_meters_dem_jobs
  SOURCES dem_disc_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 600)
sowsim_add_gtest(NAME meters_seed_shapes_tests
  SOURCES seed_shapes_test.cpp
  LIBS sowsim::meters
  LABELS unit
  TIMEOUT 120)

# whole-meter dem jobs of the finger spoon and the pickup finger.
sowsim_add_gtest(NAME test_meters_dem_spoon_jobs
  SOURCES dem_spoon_jobs_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 300)
# the finger spoon's dem_fine job (multi-sphere clumps; minutes of CPU): label slow (left out of
# the default run, run by CI after it; the test itself is disabled for now).
sowsim_add_gtest(NAME test_meters_dem_spoon_fine_job
  SOURCES dem_spoon_jobs_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS slow TIMEOUT 1800)
target_compile_definitions(test_meters_dem_spoon_fine_job PRIVATE SOWSIM_SPOON_FINE=1)

# the ginseng cell wheel's dem_coarse job through runner::run_job: the bounded job of the
# default run (30 mm seed layer, 20 spacings; ~35 s CPU, the timeout leaves room for a loaded
# machine) and, label slow (125 s at the last CI: the default run's bounded job checks the same
# properties), the example's 53.92 mm layer.
sowsim_add_gtest(NAME test_meters_dem_cell_wheel_job
  SOURCES dem_cell_wheel_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 300)
sowsim_add_gtest(NAME test_meters_dem_cell_wheel_bench
  SOURCES dem_cell_wheel_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  LABELS slow TIMEOUT 600)
target_compile_definitions(test_meters_dem_cell_wheel_bench PRIVATE
  SOWSIM_CELL_WHEEL_EXAMPLE_LAYER=1)

# the pickup-finger potato meter's dem_coarse job through runner::run_job.
sowsim_add_gtest(NAME test_meters_dem_pickup_job
  SOURCES dem_pickup_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 120)

# the horizontal disc's dem_fine job through runner::run_job, and its self-compensation, label slow
# (206-365 s each at the last CI; the compensation run took 245 CPU s, 1459 s wall at load 22; the
# bounded unit variant is in dem_disc_job_test.cpp).
sowsim_add_gtest(NAME test_meters_dem_disc_fine_job
  SOURCES dem_disc_fine_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS slow TIMEOUT 1800)

# checkpoints of DEM jobs: resume mid-replicate equals the uninterrupted run (issue 9 item 3)
sowsim_add_gtest(NAME test_meters_dem_checkpoint
  SOURCES dem_checkpoint_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 240)

# the maximal scene's DEM fall: a seed released at a known velocity lands where drag-free free
# flight says; a maximal pickup-finger job conserves its tubers and lands them on the belt.
sowsim_add_gtest(NAME test_meters_dem_fall
  SOURCES dem_fall_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene sowsim::analytic sowsim::dem OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 240)

# the cell wheel's dem_fine job (multi-sphere clumps; 465 s at the last CI): label slow.
sowsim_add_gtest(NAME test_meters_dem_cell_wheel_fine_job
  SOURCES dem_cell_wheel_job_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  LABELS slow TIMEOUT 1800)
target_compile_definitions(test_meters_dem_cell_wheel_fine_job PRIVATE
  SOWSIM_CELL_WHEEL_FINE=1)

# GeometryOptions::every_part of the cell wheel, finger spoon and pickup builders (geometry only).
sowsim_add_gtest(NAME meters_every_part_tests
  SOURCES every_part_test.cpp
  LIBS sowsim::meters sowsim::scene
  LABELS unit TIMEOUT 120)

# a crushed seed's event names the part or seed the overlap guard found it pressed into.
sowsim_add_gtest(NAME test_meters_dem_crush_event
  SOURCES dem_crush_event_test.cpp
  LIBS sowsim::runner sowsim::meters sowsim::scene sowsim::dem OpenMP::OpenMP_CXX
  LABELS unit TIMEOUT 120)
