# Server unit tests: the store against a real SQLite file with a fake clock, and the routes
# against an in-process server on an ephemeral loopback port.
sowsim_add_gtest(NAME server_unit_tests
  SOURCES test_store.cpp test_routes.cpp test_http.cpp test_worker_protocol.cpp test_sweeps.cpp
    test_hardening.cpp test_trade_studies.cpp test_sweep_names.cpp test_access.cpp
    test_write_path.cpp test_problems.cpp test_storage_full.cpp
    test_wal_checkpointer.cpp test_route_match.cpp
  LIBS sowsim::server_lib
  LABELS unit
  TIMEOUT 120)
target_compile_definitions(server_unit_tests PRIVATE
  SOWSIM_SERVER_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../..")
if(TARGET sowsim::trace)
  target_link_libraries(server_unit_tests PRIVATE sowsim::trace)
  target_compile_definitions(server_unit_tests PRIVATE SOWSIM_TEST_HAVE_TRACE=1)
else()
  target_compile_definitions(server_unit_tests PRIVATE SOWSIM_TEST_HAVE_TRACE=0)
endif()
