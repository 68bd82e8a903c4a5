#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds everything in build/ (or
# BUILD_DIR), and runs every CTest label but `slow` (unit, physics, integration, chaos, browser,
# bench; ctest 659 s on 2 cores at the last CI). Extra arguments go to ctest (e.g. -L unit); when they choose tests
# themselves (-L/-LE/-R or their long forms) nothing is left out: `-L slow` runs the long DEM
# meter jobs and the 150 s chaos that .ci/run runs after the default run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
cd "$root"

bash deploy/install_deps.sh
launcher=()
if command -v ccache >/dev/null 2>&1; then
  # The service sanitizer tree (tests/sanitize/run.sh) compiles sim_core with these same flags:
  # through ccache it reuses these objects instead of building the core a second time.
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build "$build" -j "$(nproc)"
select=(-LE '^slow$')
for a in "$@"; do
  case "$a" in
    -L | -LE | -R | --label-regex* | --label-exclude* | --tests-regex* | -L?* | -LE?* | -R?*) select=() ;;
  esac
done
ctest --test-dir "$build" --output-on-failure --timeout 900 -j 2 "${select[@]}" "$@"
