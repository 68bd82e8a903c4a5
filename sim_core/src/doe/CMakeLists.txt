# sowsim_doe: experimental designs, response-surface analysis, desirability optimisation and the
# JSON entry points the REST layer calls.
add_library(sowsim_doe STATIC
  design.cpp
  fractional.cpp
  fdist.cpp
  analysis.cpp
  desirability.cpp
  json_util.cpp
  json_analyze.cpp
  json_design.cpp)
add_library(sowsim::doe ALIAS sowsim_doe)
target_link_libraries(sowsim_doe
  PUBLIC sowsim::common
  PRIVATE sowsim::metrics Eigen3::Eigen nlohmann_json::nlohmann_json)
# g++ 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels inlined into the QR
# code (the warning points into avx512fintrin.h), so it is silenced for that one file only.
set_source_files_properties(analysis.cpp PROPERTIES COMPILE_OPTIONS
                          $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
