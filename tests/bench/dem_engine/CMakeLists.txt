# The engine engineer's own timing program (not a test; run by hand). VERIFY's benchmark is tests/bench/dem.
add_executable(dem_engine_settle settle_bench.cpp)
target_link_libraries(dem_engine_settle PRIVATE sowsim::dem sowsim::options)
target_compile_definitions(dem_engine_settle PRIVATE SOWSIM_LIGGGHTS_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/bench/dem/liggghts/data")
add_executable(dem_engine_drum drum_bench.cpp)
target_link_libraries(dem_engine_drum PRIVATE sowsim::dem sowsim::options)
target_compile_definitions(dem_engine_drum PRIVATE SOWSIM_LIGGGHTS_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/bench/dem/liggghts/data")
