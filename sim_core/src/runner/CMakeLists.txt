# sowsim_runner: runs a parsed job at its fidelity level, summarises the replicates and writes the
# result document.
# The shipped default calibrations (schemas/calibrations/<device>.json) embedded at build time.
set(SOWSIM_CALIBRATION_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../../schemas/calibrations)
file(GLOB SOWSIM_CALIBRATION_FILES CONFIGURE_DEPENDS ${SOWSIM_CALIBRATION_DIR}/*.json)
# The list itself is a dependency: a removed file must re-embed too (CONFIGURE_DEPENDS re-runs
# this when the glob changes; file(CONFIGURE) rewrites the list only when it differs).
set(calibration_list ${CMAKE_CURRENT_BINARY_DIR}/calibration_files.txt)
file(CONFIGURE OUTPUT ${calibration_list} CONTENT "${SOWSIM_CALIBRATION_FILES}\n")
set(embedded_calibrations_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_calibrations_generated.cpp)
add_custom_command(
  OUTPUT ${embedded_calibrations_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_calibrations_cpp}
          -DCALIBRATION_DIR=${SOWSIM_CALIBRATION_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_calibrations.cmake
  DEPENDS ${SOWSIM_CALIBRATION_FILES} ${calibration_list}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_calibrations.cmake
  COMMENT "Embedding schemas/calibrations/*.json"
  VERBATIM)

add_library(sowsim_runner STATIC
  run_job.cpp
  analytic_level.cpp
  dem_level.cpp
  result_json.cpp
  calibration_json.cpp
  calibration_plan.cpp
  ${embedded_calibrations_cpp})
add_library(sowsim::runner ALIAS sowsim_runner)
target_link_libraries(sowsim_runner
  PUBLIC sowsim::common sowsim::scene sowsim::analytic sowsim::metrics sowsim::meters
         sowsim::doe
  PRIVATE nlohmann_json::nlohmann_json)
