#!/bin/bash
# Runs the LIGGGHTS anchor scenes (tests/bench/dem/liggghts) and the same scenes in sowsim, one after
# the other on this machine, for 1 and 2 cores (LIGGGHTS MPI ranks / sowsim OpenMP threads), and
# prints a table plus one line per scene and core count:
#   ratio <scene>_<phase> cores=<n> <sowsim PTPS / LIGGGHTS PTPS>   (phase fall and settled)
#
# Environment:
#   BUILD_DIR       build tree holding tests/bench/dem/sowsim_bench_dem (default <repo>/build)
#   BENCH_BIN       the benchmark program itself (overrides BUILD_DIR)
#   LIGGGHTS_REF    the anchor inputs: in.settle, in.drum, data/ (default: liggghts/ beside this
#                   script, a copy of the anchor folder; see its README.md)
#   SCENES          space-separated scene list (default: the five anchor scenes; QUICK:
#                   settle_mono_5000 drum_5000); settle_clump_5000 is the 4-sphere clump form of
#                   settle_mono_5000 (sowsim only)
#   CORES           default "1 2"
#   QUICK=1         short step counts (bounded CI run); LIGGGHTS is skipped unless LIGGGHTS=1
#   STEPS2=N        phase-2 steps for both codes (default: the scene's own count)
#   STEPS1=N        phase-1 steps for both codes (default: the scene's own count); a shorter fall
#                   is its early part (fewer contacts), so quote it with the figures
#   LIGGGHTS=0|1    run LIGGGHTS (default 1, QUICK: 0)
#   LIGGGHTS_DIR    keep LIGGGHTS logs here; with REUSE_LIGGGHTS=1 existing logs are reused
#   OUT_DIR         where all logs go (default: a fresh temporary folder)
#   SOWSIM=0        skip the sowsim runs (e.g. to record LIGGGHTS first, then REUSE_LIGGGHTS=1)
#   LIMIT           wall-clock cap per run in seconds (default 900)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
BUILD_DIR=${BUILD_DIR:-$root/build}
ref=${LIGGGHTS_REF:-$here/liggghts}
QUICK=${QUICK:-0}
CORES=${CORES:-"1 2"}
LIMIT=${LIMIT:-900}
if [ "$QUICK" = 1 ]; then
  SCENES=${SCENES:-"settle_mono_5000 drum_5000"}
  LIGGGHTS=${LIGGGHTS:-0}
  quick_args=(--steps1 400 --steps2 400)
else
  SCENES=${SCENES:-"settle_mono_5000 settle_mono_20000 settle_poly_5000 drum_5000 drum_20000"}
  LIGGGHTS=${LIGGGHTS:-1}
  quick_args=()
fi
# STEPS2=N shortens phase 2 for both codes alike (e.g. on a loaded machine); the ratio stays fair.
if [ -n "${STEPS2:-}" ]; then quick_args+=(--steps2 "$STEPS2"); fi
if [ -n "${STEPS1:-}" ]; then quick_args+=(--steps1 "$STEPS1"); fi
OUT_DIR=${OUT_DIR:-$(mktemp -d /tmp/sowsim_vs_liggghts.XXXXXX)}
LIGGGHTS_DIR=${LIGGGHTS_DIR:-$OUT_DIR/liggghts}
mkdir -p "$OUT_DIR/sowsim" "$LIGGGHTS_DIR"

bench=${BENCH_BIN:-$BUILD_DIR/tests/bench/dem/sowsim_bench_dem}
SOWSIM=${SOWSIM:-1}
if [ "$SOWSIM" = 1 ] && [ ! -x "$bench" ]; then
  echo "error: $bench not found; build it: cmake --build $BUILD_DIR --target sowsim_bench_dem" >&2
  exit 2
fi

timer=()
if [ -x /usr/bin/time ]; then timer=(/usr/bin/time -v); fi

if [ "$LIGGGHTS" = 1 ]; then
  if ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null || [ ! -x /usr/bin/time ]; then
    # the packages the anchor runs used (liggghts/README.md)
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts time python3
  fi
  timer=(/usr/bin/time -v)
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  work=$(mktemp -d /tmp/liggghts_inputs.XXXXXX)
  cp "$ref/in.settle" "$ref/in.drum" "$work/"
  # Bulk-state columns for the comparison (centre-of-mass x, z and highest centre); thermo is
  # printed every 10000 steps, so the extra computes do not change the timing.
  for f in in.settle in.drum; do
    sed -i -E 's/^thermo_style .*/compute zmaxb all reduce max z\ncompute comb all com\nthermo_style custom step atoms ke c_rke c_zmaxb c_comb[1] c_comb[3] cpu/' "$work/$f"
  done
fi

# The LIGGGHTS arguments of the anchor runs (liggghts/README.md). sowsim_bench_dem has the same table built
# in; the summary compares the dt and step counts each code reports and flags any difference.
scene_param() {  # scene key
  local kind csv stl="" dt=1.1687e-5 n1=17113 n2 ly=0.084
  case $1 in
    settle_mono_5000)  kind=settle; n2=68448 ;;
    settle_mono_20000) kind=settle; n2=17113; ly=0.336 ;;
    settle_poly_5000)  kind=settle; dt=1.0226e-5; n1=19557; n2=78227 ;;
    drum_5000)         kind=drum; n1=21390; n2=64171 ;;
    drum_20000)        kind=drum; n1=21390; n2=21390; ly=0.336 ;;
    *) echo "unknown scene $1" >&2; return 1 ;;
  esac
  csv=$1.csv
  if [ "$kind" = drum ]; then stl=$1.stl; fi
  case $2 in
    kind) echo $kind ;; csv) echo "$csv" ;; stl) echo "$stl" ;; dt_s) echo $dt ;;
    steps1) echo $n1 ;; steps2) echo $n2 ;; ly_m) echo $ly ;;
  esac
}

# LIGGGHTS read_data file from the scene's CSV, boxes exactly as gen_settle.py / gen_drum.py write them.
write_data() {  # csv out kind Ly
  /usr/bin/python3 - "$1" "$2" "$3" "$4" <<'PY'
import sys
csv, out, kind, ly = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
rows = [l.strip().split(",") for l in open(csv).read().splitlines()[1:] if l.strip()]
W = 0.084
with open(out, "w") as f:
    f.write("converted from %s\n\n%d atoms\n2 atom types\n\n" % (csv, len(rows)))
    if kind == "settle":
        zmax = max(float(r[5]) + 0.5 * float(r[1]) for r in rows)
        box = ((-0.001, W + 0.001), (-0.001, ly + 0.001), (-0.001, zmax + 0.010))
    else:
        xc, zc, rd, m = W / 2, 0.042, 0.060, 0.002
        box = ((xc - rd - m, xc + rd + m), (-m, ly + m), (zc - rd - m, zc + rd + m))
    for (lo, hi), ax in zip(box, "xyz"):
        f.write("%.6f %.6f %slo %shi\n" % (lo, hi, ax, ax))
    f.write("\nAtoms\n\n")
    for r in rows:
        f.write("%s 1 %s %s %s %s %s\n" % (r[0], r[1], r[2], r[3], r[4], r[5]))
PY
}

run_liggghts() {  # scene np
  local scene=$1 np=$2 kind dt n1 n2 ly csv name log
  name=${scene}_np$np
  log=$LIGGGHTS_DIR/$name
  if [ "${REUSE_LIGGGHTS:-0}" = 1 ] && grep -q "Loop time" "$log.stdout" 2>/dev/null \
     && [ "$(grep -c 'Loop time' "$log.stdout")" = 2 ]; then
    echo "== LIGGGHTS $name: reusing $log.stdout"; return
  fi
  kind=$(scene_param "$scene" kind); dt=$(scene_param "$scene" dt_s)
  n1=$(scene_param "$scene" steps1); n2=$(scene_param "$scene" steps2); ly=$(scene_param "$scene" ly_m)
  if [ "$QUICK" = 1 ]; then n1=${quick_args[1]}; n2=${quick_args[3]}; fi
  if [ -n "${STEPS2:-}" ]; then n2=$STEPS2; fi
  if [ -n "${STEPS1:-}" ]; then n1=$STEPS1; fi
  csv=$(scene_param "$scene" csv)
  write_data "$ref/data/$csv" "$work/$scene.data" "$kind" "$ly"
  local launch=()
  if [ "$np" != 1 ]; then launch=(mpirun --allow-run-as-root -np "$np" --bind-to core); fi
  local vars=(-var datafile "$work/$scene.data" -var dt "$dt" -var n1 "$n1" -var n2 "$n2" -var thermoevery 10000)
  if [ "$kind" = settle ]; then
    vars+=(-var W 0.084 -var Ly "$ly" -var outdump "$log.dump")
    inp=$work/in.settle
  else
    vars+=(-var stl "$ref/data/$(scene_param "$scene" stl)" -var xc 0.042 -var zc 0.042)
    inp=$work/in.drum
  fi
  echo "== LIGGGHTS $name (load before: $(cut -d' ' -f1-3 /proc/loadavg))"
  (cd "$work" && timeout "$LIMIT" "${timer[@]}" -o "$log.time" "${launch[@]}" \
      liggghts -in "$inp" -log "$log.log" "${vars[@]}" > "$log.stdout" 2>&1) \
    || echo "   LIGGGHTS FAILED rc=$? (see $log.stdout)"
  grep "Loop time" "$log.stdout" || true
}

run_sowsim() {  # scene threads
  local scene=$1 nt=$2 log=$OUT_DIR/sowsim/${1}_t$2
  echo "== sowsim $scene threads=$nt (load before: $(cut -d' ' -f1-3 /proc/loadavg))"
  local t=()
  if [ ${#timer[@]} -gt 0 ]; then t=("${timer[@]}" -o "$log.time"); fi
  OMP_NUM_THREADS=$nt timeout "$LIMIT" "${t[@]}" "$bench" --scene "$scene" --threads "$nt" \
      --data-dir "$ref/data" "${quick_args[@]}" > "$log.stdout" 2>&1 \
    || echo "   sowsim FAILED rc=$? (see $log.stdout)"
  grep -E "^(RESULT|phase|error)" "$log.stdout" || tail -5 "$log.stdout"
}

for scene in $SCENES; do
  for n in $CORES; do
    # clump scenes are sowsim's own (LIGGGHTS-PUBLIC 3.8 has no multisphere); the summary prints
    # their cost per sphere against the sphere scene of the same initial state
    if [ "$LIGGGHTS" = 1 ] && [[ $scene != *clump* ]]; then run_liggghts "$scene" "$n"; fi
    if [ "$SOWSIM" = 1 ]; then run_sowsim "$scene" "$n"; fi
  done
done

require=()
if [ "$SOWSIM" = 1 ]; then require=(--require-sowsim); fi
status=0
/usr/bin/python3 "$here/summarize_vs_liggghts.py" --sowsim "$OUT_DIR/sowsim" --liggghts "$LIGGGHTS_DIR" \
  --scenes "$SCENES" --cores "$CORES" "${require[@]}" > "$OUT_DIR/summary.txt" || status=$?
cat "$OUT_DIR/summary.txt"
echo "logs: $OUT_DIR"
exit $status
