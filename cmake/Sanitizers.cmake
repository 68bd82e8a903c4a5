# Sanitizer and fuzzing builds, applied through sowsim::options like every other project flag.
#
#   -DSOWSIM_SANITIZE=address,undefined   instrument every sowsim target (tests/sanitize/run.sh)
#   -DSOWSIM_FUZZ=ON                      clang only: coverage instrumentation for libFuzzer on
#                                         every sowsim target, and the targets in tests/fuzz
#   -DSOWSIM_UNINSTRUMENTED="sim_core"    folders (;-list, relative to the project root) whose
#                                         targets get neither: the service sanitizer run leaves
#                                         sim_core as the Release build compiles it (same flags,
#                                         so ccache hands back the Release objects) and
#                                         instruments what the requests reach (server, worker,
#                                         client, tests). Partial instrumentation is supported by
#                                         both sanitizers: it misses errors inside the skipped
#                                         code, it reports none falsely.
#   -DSOWSIM_UNINSTRUMENTED_FLAGS="-O0 -g0"  extra flags of those targets (a fuzz tree whose
#                                         inputs never reach their hot loops compiles them cheaply)
#
# A sanitizer build runs at -O1 whatever the build type: -O0 makes the DEM code too slow to test,
# and -O2/-O3 fold away some of the undefined behaviour UBSan is there to see. Line tables only:
# the reports need file:line, not variables, and full debug info doubles the build time.

set(SOWSIM_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
option(SOWSIM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)

if(SOWSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SOWSIM_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(SOWSIM_UNINSTRUMENTED "" CACHE STRING
  "Source folders (;-list, relative to the project root) built without sanitizer and fuzzer flags")
set(SOWSIM_UNINSTRUMENTED_FLAGS "" CACHE STRING "Extra compile flags of the SOWSIM_UNINSTRUMENTED targets")

# 1 for a target under one of the SOWSIM_UNINSTRUMENTED folders. The options below are usage
# requirements of sowsim::options, so $<TARGET_PROPERTY:SOURCE_DIR> is the consuming target's.
set(_sowsim_skip_terms "")
foreach(_dir IN LISTS SOWSIM_UNINSTRUMENTED)
  cmake_path(ABSOLUTE_PATH _dir BASE_DIRECTORY "${PROJECT_SOURCE_DIR}" NORMALIZE OUTPUT_VARIABLE _abs)
  if(NOT IS_DIRECTORY "${_abs}")
    message(FATAL_ERROR "SOWSIM_UNINSTRUMENTED: '${_dir}' is not a folder of the project (${_abs})")
  endif()
  list(APPEND _sowsim_skip_terms "$<PATH:IS_PREFIX,NORMALIZE,${_abs},$<TARGET_PROPERTY:SOURCE_DIR>>")
endforeach()
if(_sowsim_skip_terms)
  list(JOIN _sowsim_skip_terms "," _sowsim_skip_joined)
  set(_sowsim_skipped "$<OR:${_sowsim_skip_joined}>")
else()
  set(_sowsim_skipped "0")
endif()
set(_sowsim_instrumented "$<NOT:${_sowsim_skipped}>")
if(SOWSIM_UNINSTRUMENTED_FLAGS)
  separate_arguments(_sowsim_plain_flags UNIX_COMMAND "${SOWSIM_UNINSTRUMENTED_FLAGS}")
  target_compile_options(sowsim_options INTERFACE "$<${_sowsim_skipped}:${_sowsim_plain_flags}>")
endif()

if(SOWSIM_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(_sowsim_line_tables -gline-tables-only)
    set(_sowsim_false_warnings_off)
  else()
    # GCC's manual: the sanitizers raise the rate of false -Wmaybe-uninitialized warnings; at this
    # tree's -O1 g++ 12 reports them inside std::regex's std::function (route_table.cpp and the
    # route tests), code the Release build compiles clean.
    set(_sowsim_line_tables -g1)
    set(_sowsim_false_warnings_off -Wno-maybe-uninitialized)
  endif()
  # Later options win: these come after SowsimCompileOptions' -O3/-O2.
  set(_sowsim_sanitize_flags
    -fsanitize=${SOWSIM_SANITIZE} -fno-omit-frame-pointer -O1 ${_sowsim_line_tables}
    ${_sowsim_false_warnings_off})
  target_compile_options(sowsim_options INTERFACE
    "$<${_sowsim_instrumented}:${_sowsim_sanitize_flags}>")
  # Linking only matters for executables, which all live outside sim_core; a skipped folder's
  # executable (none today) links without the runtime, as it was compiled.
  target_link_options(sowsim_options INTERFACE
    "$<${_sowsim_instrumented}:-fsanitize=${SOWSIM_SANITIZE}>")
endif()

if(SOWSIM_FUZZ)
  # Coverage callbacks in every library; only the fuzz targets link libFuzzer's main.
  target_compile_options(sowsim_options INTERFACE "$<${_sowsim_instrumented}:-fsanitize=fuzzer-no-link>")
endif()
