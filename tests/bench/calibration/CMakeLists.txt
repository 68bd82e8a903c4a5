# The shipped default calibrations: make_default_calibration runs a calibration request's DEM
# design through runner::run_job and writes schemas/calibrations/<device>.json
# (run_default_calibrations.sh). A tool, not a test: nothing registered with CTest.
add_executable(sowsim_make_default_calibration make_default_calibration.cpp)
target_link_libraries(sowsim_make_default_calibration PRIVATE sowsim::runner sowsim::scene
                      nlohmann_json::nlohmann_json)
# Which seed sizes the DEM disc seats, from a saved run's document (a diagnostic, not a test).
add_executable(sowsim_calibration_seated_sizes seated_sizes.cpp)
target_link_libraries(sowsim_calibration_seated_sizes PRIVATE sowsim::runner sowsim::meters
                      sowsim::scene nlohmann_json::nlohmann_json)
