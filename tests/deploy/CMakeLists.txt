# Deploy files checked as they would be used (tests/deploy/*.py say what each checks), and the
# engines and failure modes run for real (tests/integration/{slurm_sweep,disk_full}_test.py).
# Exit status 77 is a skip that names its reason (no systemd-analyze, not root, ...), never a pass.
set(SOWSIM_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with h5py for the integration tests")

foreach(check systemd_units kubernetes_manifests)
  add_test(NAME deploy_${check}
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${check}_test.py)
  set_tests_properties(deploy_${check} PROPERTIES
    LABELS unit
    TIMEOUT 120
    SKIP_RETURN_CODE 77
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endforeach()

if(TARGET sowsim-server AND TARGET sowsim-worker)
  # A real single-node Slurm (deploy/slurm/local_slurm.sh) runs the worker array of
  # deploy/slurm/sowsim-workers.sbatch until an 11-run sweep completes (root; about 20 s).
  add_test(NAME integration_slurm_sweep
    COMMAND ${SOWSIM_TEST_PYTHON} ${PROJECT_SOURCE_DIR}/tests/integration/slurm_sweep_test.py)
  set_tests_properties(integration_slurm_sweep PROPERTIES
    LABELS integration
    TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()

if(TARGET sowsim-server AND TARGET sowsim-worker)
  # The data directory on a tmpfs of a few MB that fills up: clear refusals naming the disk,
  # nothing stored lost, reads served, recovery when space returns (root for the mount).
  add_test(NAME integration_disk_full
    COMMAND ${SOWSIM_TEST_PYTHON} ${PROJECT_SOURCE_DIR}/tests/integration/disk_full_test.py)
  set_tests_properties(integration_disk_full PROPERTIES
    LABELS integration
    TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()
