#!/usr/bin/env bash
# Regenerates the shipped default calibrations: for each device, runs its request
# (tests/bench/calibration/<device>.request.json) through make_default_calibration at dem_coarse
# and writes schemas/calibrations/<device>.json with its provenance. One OpenMP thread under
# nice: the design runs are DEM jobs on a shared machine.
#   BUILD_DIR=build DEVICES="pickup_finger horizontal_disc cell_wheel" bash run_default_calibrations.sh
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
mkdir -p "$root/schemas/calibrations"
for device in $devices; do
  echo "== $device"
  OMP_NUM_THREADS=1 nice -n 10 "$tool" "$here/$device.request.json" \
    "$root/schemas/calibrations/$device.json" --commit "$commit" --version "${VERSION:-1}"
done
