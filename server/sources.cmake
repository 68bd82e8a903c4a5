# sowsim-server: sowsim_server_lib (store, routes, process shell) + the sowsim-server executable.
# sim_core modules are linked PRIVATE and reached only through app/bridges.cpp, so the store and
# route layers compile and are unit-tested without them.

add_library(sowsim_server_lib STATIC
  db/sqlite.cpp
  db/migrations.cpp
  db/store.cpp
  db/store_jobs.cpp
  db/store_workers.cpp
  db/store_results.cpp
  db/store_sweeps.cpp
  db/store_schedules.cpp
  db/store_tokens.cpp
  db/store_backup.cpp
  db/store_trade_studies.cpp
  db/store_calibrations.cpp
  db/store_checkpoints.cpp
  db/wal_checkpointer.cpp
  api/problem.cpp
  api/context.cpp
  api/sha256.cpp
  api/access.cpp
  api/metrics.cpp
  api/route_table.cpp
  api/route_match.cpp
  api/openapi.cpp
  api/jobs_resource.cpp
  api/workers_resource.cpp
  api/results_resource.cpp
  api/traces_resource.cpp
  api/geometry_resource.cpp
  api/system_resource.cpp
  api/tokens_resource.cpp
  api/checkpoints_resource.cpp
  api/static_resource.cpp
  api/sweeps_resource.cpp
  api/analyses_resource.cpp
  api/schedules_resource.cpp
  api/trade_studies_resource.cpp
  api/trade_study_plan.cpp
  api/trade_study_analysis.cpp
  api/calibrations_resource.cpp
  api/job_group.cpp
  api/job_end.cpp
  app/options.cpp
  app/tokens.cpp
  app/token_command.cpp
  app/service.cpp
  app/http_server.cpp
  app/supervisor.cpp
  app/bridges.cpp
  app/geometry_bridge.cpp
  app/backup_command.cpp
)
add_library(sowsim::server_lib ALIAS sowsim_server_lib)
# TLS (--tls-cert/--tls-key) in app/http_server.cpp: Debian's libssl-dev.
find_package(OpenSSL REQUIRED)
target_link_libraries(sowsim_server_lib PRIVATE OpenSSL::SSL OpenSSL::Crypto)
target_include_directories(sowsim_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# nlohmann and httplib appear in the api layer's internal headers, which the unit tests include.
target_link_libraries(sowsim_server_lib
  PUBLIC sowsim::common nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB
  PRIVATE SQLite::SQLite3 Threads::Threads)
# Only the files that name these need them (keeps the other files' flags stable).
set_source_files_properties(app/options.cpp PROPERTIES COMPILE_DEFINITIONS
  "SOWSIM_DEFAULT_STATIC_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/../web_static\";SOWSIM_DEFAULT_SCHEMA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/../schemas\"")
target_link_libraries(sowsim_server_lib PRIVATE sowsim::scene sowsim::schema sowsim::trace sowsim::doe
                                                sowsim::cron sowsim::meters sowsim::runner sowsim::geometry)

add_executable(sowsim-server app/main.cpp)
target_link_libraries(sowsim-server PRIVATE sowsim_server_lib)
set_target_properties(sowsim-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
