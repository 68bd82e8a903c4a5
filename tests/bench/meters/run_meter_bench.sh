#!/usr/bin/env bash
# Cost of the DEM meter levels on this machine: per device and level, wall and CPU seconds per
# 100 released seeds, particles, particle-steps/s and the indices, from one replicate each.
#   BUILD_DIR  build folder with sowsim_bench_meters (default <repo>/build)
#   DEVICES    devices to run (default: all four)
#   LEVELS     levels to run (default: dem_coarse dem_fine)
#   SPACINGS   spacings per replicate (default 100; 101 releases are wanted)
#   THREADS    OMP_NUM_THREADS (default: all cores)
#   SEED       with DEM: the jobs' seed (default -: the example's; a build before the "-" needs it)
#   DEM        the jobs' "dem" override block as JSON, e.g. '{"spheres_per_seed": 3}' (default none)
# Targets (issue 7, 2-core machine): dem_coarse <= 60 s wall per 100 released seeds for the disc
# and the finger spoon, <= 120 s for the cell wheel and the potato meter.
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
build=${BUILD_DIR:-$root/build}
bench=$build/tests/bench/meters/sowsim_bench_meters
[[ -x $bench ]] || { echo "missing $bench: build target sowsim_bench_meters" >&2; exit 1; }
devices=${DEVICES:-"horizontal_disc finger_spoon cell_wheel pickup_finger"}
levels=${LEVELS:-"dem_coarse dem_fine"}
spacings=${SPACINGS:-100}
[[ -n ${THREADS:-} ]] && export OMP_NUM_THREADS=$THREADS
declare -A target=([horizontal_disc]=60 [finger_spoon]=60 [cell_wheel]=120 [pickup_finger]=120)

echo "# load $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores, OMP_NUM_THREADS=${OMP_NUM_THREADS:-all}"
printf '| %-15s | %-10s | %8s | %9s | %9s | %9s | %8s | %9s | %9s | %8s | %6s | %6s | %7s |\n' \
    device level released wall_s/100 cpu_s/100 target_s particles ptps qualified multiple miss single spheres
for device in $devices; do
    for level in $levels; do
        extra=()
        [[ -n ${DEM:-} ]] && extra=("${SEED:--}" "$DEM")
        if ! line=$("$bench" "$device" "$level" "$spacings" "${extra[@]}" 2>&1); then
            echo "| $device | $level | failed: $line"
            continue
        fi
        declare -A f=()
        for kv in ${line#meter }; do f[${kv%%=*}]=${kv#*=}; done
        tgt=${target[$device]}
        [[ $level == dem_coarse ]] || tgt=-
        printf '| %-15s | %-10s | %8s | %9s | %9s | %9s | %8s | %9s | %9s | %8s | %6s | %6s | %7s |\n' \
            "$device" "$level" "${f[released]}" "${f[wall_s_per_100]}" "${f[cpu_s_per_100]}" "$tgt" \
            "${f[particles]}" "${f[ptps]}" "${f[qualified_pct]}" "${f[multiple_pct]}" \
            "${f[miss_pct]}" "${f[single_fill_pct]}" "${f[dem_spheres_per_seed]:-level}"
        echo "$line" >&2
        unset f
    done
done
