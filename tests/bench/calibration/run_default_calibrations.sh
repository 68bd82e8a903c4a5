#!/usr/bin/env bash
# Regenerates the shipped default calibrations: for each device, runs its request
# (tests/bench/calibration/<device>.request.json) through make_default_calibration at dem_coarse
# and writes schemas/calibrations/<device>.json with its provenance, keeping the DEM runs in
# tests/bench/calibration/results/<device>.runs.json (refit without the DEM: --from-runs). The
# devices run side by side, one OpenMP thread each (a shared machine), under nice ${NICE:-10};
# each device's log is results/<device>.log. The version is the shipped file's plus one.
# finger_spoon.request.json is ready but main's planner refuses the spoon (its fill model lists no
# calibrated parameters yet: branch s10/calib-spoon adds capture_rate_1_s and extra_base).
#   BUILD_DIR=build DEVICES="pickup_finger horizontal_disc cell_wheel" NICE=0 \
#     bash run_default_calibrations.sh
# Rebuild afterwards: the files are embedded into sowsim::runner at build time.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="${BUILD_DIR:-build}"
[[ "$build" = /* ]] || build="$root/$build"
devices="${DEVICES:-pickup_finger horizontal_disc cell_wheel}"
commit="$(git -C "$root" rev-parse --short HEAD)"
if [[ -n "$(git -C "$root" status --porcelain -- sim_core)" ]]; then
  commit="$commit+dirty"
fi
tool="$build/tests/bench/calibration/sowsim_make_default_calibration"
mkdir -p "$root/schemas/calibrations" "$here/results"
pids=()
for device in $devices; do
  out="$root/schemas/calibrations/$device.json"
  version=1
  if [[ -f "$out" ]]; then
    version=$(( $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["version"])' "$out") + 1 ))
  fi
  echo "== $device: version $version, log $here/results/$device.log"
  OMP_NUM_THREADS=1 nice -n "${NICE:-10}" "$tool" "$here/$device.request.json" "$out" \
    --commit "$commit" --version "$version" --save-runs "$here/results/$device.runs.json" \
    >"$here/results/$device.log" 2>&1 &
  pids+=("$!")
done
status=0
for pid in "${pids[@]}"; do
  wait "$pid" || status=1
done
for device in $devices; do
  echo "== $device"
  cat "$here/results/$device.log"
done
exit "$status"
