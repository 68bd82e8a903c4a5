#!/usr/bin/env bash
# Configures the clang tree the fuzz targets and the documents-scope sanitizer tests build in
# (tests/sanitize/run.sh, tests/fuzz/run_fuzz.sh): ASan + UBSan and libFuzzer coverage on the
# document parsers (schema, scene, doe and the modules they link), the server, worker and tests.
# The sim_core modules no fuzz input drives through a hot loop (geometry, dem, meters, runner,
# trace: fuzz_http_request only links them, it stores jobs and never runs one) build
# uninstrumented at -O0 -g0: they were two thirds of the compile time of the old all-instrumented
# tree. Their sanitizer coverage is the "all" scope of tests/sanitize/run.sh.
#
# usage: configure_fuzz_tree.sh <build dir> [instrument-everything]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$1
skipped="sim_core/src/geometry;sim_core/src/dem;sim_core/src/meters;sim_core/src/runner;sim_core/src/trace"
skipped_flags="-O0 -g0"
if [ "${2:-}" = instrument-everything ]; then
  skipped=""
  skipped_flags=""
fi
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DSOWSIM_SANITIZE=address,undefined -DSOWSIM_FUZZ=ON \
  "-DSOWSIM_UNINSTRUMENTED=$skipped" "-DSOWSIM_UNINSTRUMENTED_FLAGS=$skipped_flags" \
  "${launcher[@]}" >/dev/null
