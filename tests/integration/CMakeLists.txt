# Integration tests: real sowsim-server + sowsim-worker processes on an ephemeral loopback port
# with a temporary data directory, driven by Python 3 stdlib scripts (plus h5py) run with
# Debian's /usr/bin/python3. They need the server and worker executables of this build.
set(SOWSIM_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with h5py for the integration tests")

if(TARGET sowsim-server AND TARGET sowsim-worker AND TARGET sowsim)
  foreach(test_name service_api crash_recovery hardening trade_studies calibrations
      group_calibration forms)
    add_test(NAME integration_${test_name}
      COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${test_name}_test.py)
    set_tests_properties(integration_${test_name} PROPERTIES
      LABELS integration
      TIMEOUT 180
      ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
      FAIL_REGULAR_EXPRESSION "^FAIL ")
  endforeach()
  # Access (issue 9 item 2): read, scoped and hashed tokens, rotation without restart, TLS with
  # a self-signed certificate the test makes (openssl).
  add_test(NAME integration_access
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/access_test.py)
  set_tests_properties(integration_access PROPERTIES
    LABELS integration
    TIMEOUT 180
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
  # Sweeps (3-factor CCD with verification, the client's sweep submit) and schedules on the
  # test clock (--clock-file), with a server SIGKILL and restart.
  add_test(NAME integration_sweeps_schedules
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweeps_schedules_test.py)
  set_tests_properties(integration_sweeps_schedules PROPERTIES
    LABELS integration
    TIMEOUT 300
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
  # DEM jobs end to end: a bounded dem_coarse job per device with a DEM builder (< 60 s each),
  # trace in h5py, XDMF, geometry STL, progress and cancel of a long DEM job.
  add_test(NAME integration_dem_jobs
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dem_jobs_test.py)
  set_tests_properties(integration_dem_jobs PROPERTIES
    LABELS integration
    TIMEOUT 600
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
  # Long DEM jobs survive a dead worker (issue 9 item 3): SIGKILL mid job, resume from the
  # checkpoint, result and trace equal to an uninterrupted run's; SIGTERM: a last checkpoint at
  # the stop, the resume from it equal too; a resume at another --threads says so.
  add_test(NAME integration_checkpoint_resume
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_resume_test.py)
  set_tests_properties(integration_checkpoint_resume PROPERTIES
    LABELS integration
    TIMEOUT 480
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
else()
  message(STATUS "integration tests: sowsim-server, sowsim-worker or sowsim not built; skipped")
endif()
