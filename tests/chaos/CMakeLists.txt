# Chaos (label chaos): random worker SIGKILLs and server SIGKILL + restart under submit load for a
# bounded time, then exactly-once and integrity checks (chaos_test.py says what and how long).
# The default run's chaos_kill_restart has 40 s of chaos (server kills every 4-7 s, worker kills
# every 1-2 s: ~6 restarts and ~25 kills against the test's floor of 3 and 3); the same test with
# the script's full 150 s (209 s at the last CI) is chaos_kill_restart_long, label slow.
if(TARGET sowsim-server AND TARGET sowsim-worker)
  foreach(variant IN ITEMS short long)
    if(variant STREQUAL "short")
      set(name chaos_kill_restart)
      set(label chaos)
      set(seconds 40)
    else()
      set(name chaos_kill_restart_long)
      set(label slow)
      set(seconds 150)
    endif()
    add_test(NAME ${name}
      COMMAND ${SOWSIM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/chaos_test.py)
    set_tests_properties(${name} PROPERTIES
      LABELS ${label}
      TIMEOUT 480
      ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR};CHAOS_SECONDS=${seconds}"
      FAIL_REGULAR_EXPRESSION "^FAIL ")
  endforeach()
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
