#!/bin/sh
# Service throughput benchmark. BUILD_DIR points at a build with bin/sowsim-server and
# bin/sowsim-worker (default: <repo>/build). Arguments go to service_bench.py
# (--jobs N, default 5000; --submit-threads T; --workers W; --min-rate R; --durability normal|full;
# --steady-rate R --steady-seconds S for the steady-load p99; --baseline-build DIR or
# BASELINE_BUILD_DIR=DIR with --rounds K to measure old and new binaries alternately in one run).
# The issue's figures: run_service_bench.sh --steady-rate 500 (burst jobs/s and steady p99).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)
BUILD_DIR=${BUILD_DIR:-$repo/build}
export BUILD_DIR
if [ ! -x "$BUILD_DIR/bin/sowsim-server" ] || [ ! -x "$BUILD_DIR/bin/sowsim-worker" ]; then
  echo "run_service_bench.sh: no sowsim-server/sowsim-worker in $BUILD_DIR/bin (set BUILD_DIR)" >&2
  exit 2
fi
exec /usr/bin/python3 "$here/service_bench.py" "$@"
