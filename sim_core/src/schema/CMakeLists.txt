# sowsim_schema: JSON Schema subset validator + the schemas of schemas/ embedded at build time.
set(SOWSIM_SCHEMA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../../schemas)
set(SOWSIM_SCHEMA_FILES scene.schema.json job.schema.json result.schema.json error.schema.json
                        sweep.schema.json trade_study.schema.json service.schema.json
                        calibration.schema.json)
set(schema_paths "")
foreach(name IN LISTS SOWSIM_SCHEMA_FILES)
  list(APPEND schema_paths ${SOWSIM_SCHEMA_DIR}/${name})
endforeach()
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas_generated.cpp)
string(REPLACE ";" "," schema_list "${SOWSIM_SCHEMA_FILES}")
add_custom_command(
  OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_cpp} -DSCHEMA_DIR=${SOWSIM_SCHEMA_DIR}
          "-DSCHEMAS=${schema_list}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  DEPENDS ${schema_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  COMMENT "Embedding schemas/*.schema.json"
  VERBATIM)

add_library(sowsim_schema STATIC validator.cpp embedded.cpp ${embedded_cpp})
add_library(sowsim::schema ALIAS sowsim_schema)
target_link_libraries(sowsim_schema PUBLIC sowsim::common PRIVATE nlohmann_json::nlohmann_json)
