# Chaos (label chaos): random worker SIGKILLs and server SIGKILL + restart under submit load for a
# bounded time, then exactly-once and integrity checks (chaos_test.py says what and how long).
if(TARGET sowsim-server AND TARGET sowsim-worker)
  add_test(NAME chaos_kill_restart
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/chaos_test.py)
  set_tests_properties(chaos_kill_restart PROPERTIES
    LABELS chaos
    TIMEOUT 480
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()

# 64 workers against one server under submit load: no "database is locked", no 5xx, each job once.
if(TARGET sowsim-server AND TARGET sowsim-worker)
  add_test(NAME chaos_many_workers
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/many_workers_test.py)
  set_tests_properties(chaos_many_workers PROPERTIES
    LABELS chaos
    TIMEOUT 240
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()

# sowsim-server backup under load, and a fresh server started on the copy.
if(TARGET sowsim-server AND TARGET sowsim-worker)
  add_test(NAME integration_backup
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/backup_test.py)
  set_tests_properties(integration_backup PROPERTIES
    LABELS integration
    TIMEOUT 300
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()

# A SIGTERM in the first milliseconds of sowsim-server ends it (40 starts, each within 10 s):
# httplib's stop() before its accept loop ran was lost and the process waited in accept for good.
if(TARGET sowsim-server)
  add_test(NAME integration_sigterm_at_start
    COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sigterm_at_start_test.py)
  set_tests_properties(integration_sigterm_at_start PROPERTIES
    LABELS integration
    TIMEOUT 240
    ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}"
    FAIL_REGULAR_EXPRESSION "^FAIL ")
endif()
