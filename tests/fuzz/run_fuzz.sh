#!/usr/bin/env bash
# Runs the libFuzzer targets for a bounded time and prints, per target, the executions, the
# corpus size and the crashes (an input that crashed, leaked, hung past 10 s or went over
# 2 GiB is a crash; libFuzzer stops that target at its first one and the input is kept).
#
#   tests/fuzz/run_fuzz.sh                          10 minutes in all, shared by the targets
#   tests/fuzz/run_fuzz.sh --total-seconds 1200
#   tests/fuzz/run_fuzz.sh --seconds-per-target 20  (the CI form, from tests/sanitize/run.sh)
#   tests/fuzz/run_fuzz.sh ... fuzz_http_request    only the named targets
#
# FUZZ_BUILD_DIR (default build-asan) holds the targets (fuzz/<target>); when they are missing it
# is configured by configure_fuzz_tree.sh (clang, -DSOWSIM_FUZZ=ON, ASan + UBSan) and the
# targets are built. Seeds come from schemas/examples/ (make_seeds.py); the corpus grows in
# $FUZZ_BUILD_DIR/fuzz-corpus/<target> across runs, crashing inputs go to fuzz-artifacts/.
# Exit status 1 when any target crashed.
#
# FUZZ_TIMEOUT_S: an input running longer (wall clock, which is what libFuzzer measures) is a hang;
# default 10 s, 120 s when the script runs niced: at nice 15 on a loaded machine the first input,
# which also builds the embedded schema validators, took 12-14 s of wall time and was reported as
# a timeout after 1-2 executions. Slow units (libFuzzer keeps those over 10 s as slow-unit-*) are
# not crashes and are not counted.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${FUZZ_BUILD_DIR:-$root/build-asan}
total=600
per_target=""
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
  --total-seconds) total=$2; shift 2 ;;
  --seconds-per-target) per_target=$2; shift 2 ;;
  -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
  fuzz_*) targets+=("$1"); shift ;;
  *) echo "run_fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_job_document fuzz_sweep_document fuzz_schema_validator fuzz_http_request)
[ -n "$per_target" ] || per_target=$((total / ${#targets[@]}))

missing=()
for t in "${targets[@]}"; do [ -x "$build/fuzz/$t" ] || missing+=("$t"); done
if [ ${#missing[@]} -gt 0 ]; then
  bash "$root/tests/fuzz/configure_fuzz_tree.sh" "$build"
  cmake --build "$build" -j "$(nproc)" --target "${missing[@]}"
fi

# Seeds per invocation, so two runs over different targets can share the build (in parallel).
seeds="$build/fuzz-seeds-$$"
rm -rf "$seeds"
trap 'rm -rf "$seeds"' EXIT
/usr/bin/python3 "$root/tests/fuzz/make_seeds.py" "$seeds"
mkdir -p "$build/fuzz-artifacts" "$build/fuzz-logs"
# Leaks are crashes too; a report also goes to the sanitizer log dir when the caller set one.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export OMP_NUM_THREADS=1

niceness=$(nice)
timeout_s=${FUZZ_TIMEOUT_S:-$([ "$niceness" -gt 0 ] && echo 120 || echo 10)}
echo "per-input timeout ${timeout_s} s (niceness $niceness)"

crashed=0
printf '%-24s %8s %12s %10s %8s %s\n' target seconds executions exec/s corpus crashes
for t in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$t"
  mkdir -p "$corpus"
  log="$build/fuzz-logs/$t.log"
  before=$(find "$build/fuzz-artifacts" -name "$t-*" ! -name "$t-slow-unit-*" | wc -l)
  rc=0
  "$build/fuzz/$t" -max_total_time="$per_target" -timeout="$timeout_s" -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -dict="$seeds/$t.dict" \
    -artifact_prefix="$build/fuzz-artifacts/$t-" "$corpus" "$seeds/$t" >"$log" 2>&1 || rc=$?
  execs=$(grep -oE 'stat::number_of_executed_units:[[:space:]]+[0-9]+' "$log" | tail -1 | awk '{print $2}' || true)
  rate=$(grep -oE 'stat::average_exec_per_sec:[[:space:]]+[0-9]+' "$log" | tail -1 | awk '{print $2}' || true)
  after=$(find "$build/fuzz-artifacts" -name "$t-*" ! -name "$t-slow-unit-*" | wc -l)
  new=$((after - before))
  if [ "$rc" -ne 0 ] && [ "$new" -eq 0 ]; then
    new=1 # died without an artifact (the fuzzer itself failed): still a failure
  fi
  size=$(find "$corpus" -type f | wc -l)
  printf '%-24s %8s %12s %10s %8s %s\n' "$t" "$per_target" "${execs:-?}" "${rate:-?}" "$size" "$new"
  if [ "$new" -gt 0 ]; then
    crashed=1
    echo "  $t exited $rc; log $log; last lines:"
    grep -E 'ERROR|SUMMARY|runtime error|artifact|Test unit written|deadly signal' "$log" | head -12 | sed 's/^/    /' || true
  fi
done
exit $crashed
