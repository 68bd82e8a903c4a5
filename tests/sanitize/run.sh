#!/usr/bin/env bash
# ASan + UBSan run. Builds the targets of the scope in up to two trees, runs their unit tests,
# (service scope) a bounded integration subset against the instrumented server and worker
# processes, and each fuzz target for FUZZ_SECONDS (tests/fuzz/run_fuzz.sh). Any sanitizer report
# fails the run, including one from a server or worker process whose exit status no test looks
# at: every process writes its reports under $build/sanitizer-logs/.
#
# Trees:
#   clang ($SANITIZE_BUILD_DIR, default build-asan; tests/fuzz/configure_fuzz_tree.sh): the fuzz
#     targets and the document tests; libFuzzer coverage and both sanitizers on the document
#     parsers, server and worker; the sim_core modules no input runs (geometry, dem, meters,
#     runner, trace) uninstrumented at -O0 -g0.
#   gcc ($SANITIZE_SERVICE_BUILD_DIR, default build-asan-service; service scope): a Release tree
#     with -DSOWSIM_UNINSTRUMENTED=sim_core: sim_core compiles exactly as in the Release build
#     (ccache hands its objects back, so a run after deploy/test.sh builds only the service), the
#     server, worker, client and their tests get ASan + UBSan at -O1. gcc, not clang, because
#     the Release tree's objects are gcc's: the second toolchain build of sim_core was the cost
#     that kept this scope from finishing on the shared machine (session 5: 59 of 120 steps in
#     92 min). sim_core's own sanitizer coverage is the "all" scope.
#
# SANITIZE_SCOPE:
#   documents (default): the schema validator, the job and sweep document parsers:
#     test_schema_validator, test_scene, fuzz_job_document, fuzz_sweep_document,
#     fuzz_schema_validator (clang tree only)
#   service (the CI form): also request_limits_tests, server_unit_tests and the integration tests
#     service_api, hardening and crash_recovery in the gcc tree, and fuzz_http_request
#   all: every unit test but the DEM job tests, everything instrumented in the clang tree (the
#     whole core built with clang at -O1: long), plus the service scope's gcc tree
# Environment: SANITIZE_BUILD_DIR, SANITIZE_SERVICE_BUILD_DIR, FUZZ_SECONDS per target (default
# 20; 0 skips fuzzing), SANITIZE_JOBS (build parallelism, default nproc).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${SANITIZE_BUILD_DIR:-$root/build-asan}
service_build=${SANITIZE_SERVICE_BUILD_DIR:-$root/build-asan-service}
fuzz_seconds=${FUZZ_SECONDS:-20}
jobs=${SANITIZE_JOBS:-$(nproc)}
cd "$root"
t_start=$(date +%s)
command -v clang++ >/dev/null 2>&1 || bash deploy/install_deps.sh

if command -v ccache >/dev/null 2>&1; then
  # Hits across checkouts (CI clones into another folder): paths relative to the source tree.
  export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
fi

scope=${SANITIZE_SCOPE:-documents}
unit_targets=(test_schema_validator test_scene)
fuzz_targets=(fuzz_job_document fuzz_sweep_document fuzz_schema_validator)
service_targets=()
service_unit_targets=()
clang_mode=""
case "$scope" in
documents) ;;
service | all)
  service_targets=(sowsim-server sowsim-worker sowsim)
  service_unit_targets=(request_limits_tests server_unit_tests)
  fuzz_targets+=(fuzz_http_request)
  if [ "$scope" = all ]; then
    clang_mode=instrument-everything
    mapfile -t unit_targets < <(
      grep -rhoE 'sowsim_add_gtest\(NAME [A-Za-z0-9_]+' tests/unit --include=CMakeLists.txt |
        awk '{print $2}' | grep -vE '^test_meters_dem_|^(request_limits_tests|server_unit_tests)$' |
        sort -u)
  fi
  ;;
*) echo "sanitize: SANITIZE_SCOPE is documents, service or all, not '$scope'" >&2; exit 2 ;;
esac
bash tests/fuzz/configure_fuzz_tree.sh "$build" $clang_mode
cmake --build "$build" -j "$jobs" --target "${unit_targets[@]}" "${fuzz_targets[@]}"
if [ ${#service_targets[@]} -gt 0 ]; then
  launcher=()
  if command -v ccache >/dev/null 2>&1; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S "$root" -B "$service_build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
    -DSOWSIM_SANITIZE=address,undefined -DSOWSIM_UNINSTRUMENTED=sim_core "${launcher[@]}" >/dev/null
  cmake --build "$service_build" -j "$jobs" --target "${service_targets[@]}" \
    "${service_unit_targets[@]}"
fi
t_built=$(date +%s)

logs="$build/sanitizer-logs"
out="$build/sanitize-output"
rm -rf "$logs" "$out"
mkdir -p "$logs" "$out"
# halt_on_error: the first report ends the process with an error, so no test can pass over it.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:log_path=$logs/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$logs/ubsan"
export OMP_NUM_THREADS=2

status=0
passed=0
failed=0
# The executables of this scope: ctest -R on their tests' names would be fragile, so run each
# gtest binary directly (ctest lists what was not built as NOT_BUILT).
run_unit() { # <tree> <target>
  local exe
  exe=$(find "$1/tests/unit" -type f -name "$2" -perm -u+x | head -1)
  if [ -z "$exe" ]; then
    echo "sanitize: $2 was not built in $1" >&2
    status=1
    failed=$((failed + 1))
    return
  fi
  # The DEM job tests are minutes each under ASan, and timings (ParseSpeed) mean nothing here;
  # both run uninstrumented in the README command.
  if ! "$exe" --gtest_brief=1 --gtest_filter='-DemDiscJob.*:DemCellWheelJob.*:ParseSpeed.*' >"$out/$2.out" 2>&1; then
    echo "sanitize: $2 failed:"
    tail -40 "$out/$2.out"
    status=1
    failed=$((failed + 1))
  else
    echo "sanitize: $2 $(grep -E '^\[  PASSED  \]' "$out/$2.out" | head -1)"
    passed=$((passed + 1))
  fi
}
for t in "${unit_targets[@]}"; do run_unit "$build" "$t"; done
for t in "${service_unit_targets[@]}"; do run_unit "$service_build" "$t"; done
t_unit=$(date +%s)
if [ ${#service_targets[@]} -gt 0 ]; then
  # The REST API end to end, the hardening probes and crash recovery (server and worker
  # processes SIGKILLed), all with instrumented binaries.
  if ctest --test-dir "$service_build" -R '^integration_(service_api|hardening|crash_recovery)$' \
    --output-on-failure --timeout 900 -j 1; then
    passed=$((passed + 1))
  else
    status=1
    failed=$((failed + 1))
  fi
fi
t_integration=$(date +%s)

if [ "$fuzz_seconds" -gt 0 ]; then
  if FUZZ_BUILD_DIR="$build" bash tests/fuzz/run_fuzz.sh --seconds-per-target "$fuzz_seconds" \
    "${fuzz_targets[@]}"; then
    passed=$((passed + 1))
  else
    status=1
    failed=$((failed + 1))
  fi
fi
t_fuzz=$(date +%s)

reports=$(find "$logs" -type f | sort)
if [ -n "$reports" ]; then
  echo "sanitizer reports:"
  for f in $reports; do
    echo "== $f"
    head -60 "$f"
  done
  status=1
  failed=$((failed + 1))
fi
echo "sanitize: build $((t_built - t_start)) s, unit $((t_unit - t_built)) s," \
  "integration $((t_integration - t_unit)) s, fuzz $((t_fuzz - t_integration)) s;" \
  "$(echo "$reports" | grep -c . || true) sanitizer report file(s)"
echo "sanitize: $passed passed, $failed failed"
exit $status
