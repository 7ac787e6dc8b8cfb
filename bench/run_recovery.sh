#!/usr/bin/env bash
# Feature recovery benchmark (Sec. 4): line accuracy before and after
# recovery, and the cost of each recovery stage. Prints the markdown tables of
# the recovery part of docs/benchmarks.md.
#
#   bench/run_recovery.sh [--quick] [--build-dir DIR] [--threads T] [--no-build]
#
# Accuracy: one run per row (the output is deterministic). Times: medians of
# --reps runs of bench_recovery; the ratio recovery / detection is taken in
# the same process, so it is robust to the machine's drift.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
QUICK=0
DO_BUILD=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) QUICK=1 ;;
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --threads) THREADS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "run_recovery.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$BUILD" -j2 --target bench_recovery bench_extract >/dev/null
fi
BENCH=$BUILD/bench/bench_recovery
export OMP_NUM_THREADS=$THREADS

field() { printf '%s\n' "$1" | tr '\t' '\n' | sed -n "s/^$2=//p" | head -n 1; }
start=$(date +%s)
COMMIT=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
echo "# featline recovery benchmark"
echo
"$BUILD/bench/bench_extract" --about --commit "$COMMIT" | sed 's/^/- /'
echo "- threads: $THREADS; date: $(date -u '+%Y-%m-%d %H:%M UTC')"
echo
echo "## Line accuracy (100k points, automatic parameters)"
echo
echo "RMS distance to the true creases, in mu, of the non-junction crease vertices whose detected point"
echo "lies within 1.5 mu of a true crease (the same vertices in every column); corners: RMS distance of"
echo "the junctions within 4.5 mu of a true corner. Noise: std. dev. along the normal, in units of the"
echo "clean sample's mu (1 mu = 1.47 spacings sqrt(area / N) here; the column in brackets)."
echo
echo "| shape | noise | regime | vertices | detected | splines | linear | Ceres | Ceres, hard sides | Ceres, every vertex fitted | Ceres, lines not smoothed | Ceres, junctions not split | corners | corner detected | corner linear | corner Ceres | split | passing | corners grown | corners widest | refined | changed | curved | grown | widest | between fits |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
NOISES=(0 0.2 0.5 1)
[[ $QUICK == 1 ]] && NOISES=(0 0.5)
for shape in cube fandisk; do
  for noise in "${NOISES[@]}"; do
    line=$("$BENCH" --shape "$shape" --n 100000 --noise-mu "$noise" --threads "$THREADS" --tsv)
    hard=$("$BENCH" --shape "$shape" --n 100000 --noise-mu "$noise" --threads "$THREADS" --mixture 0 --tsv)
    every=$("$BENCH" --shape "$shape" --n 100000 --noise-mu "$noise" --threads "$THREADS" --fit-stride 1 --tsv)
    raw=$("$BENCH" --shape "$shape" --n 100000 --noise-mu "$noise" --threads "$THREADS" --line-window 0 --tsv)
    whole=$("$BENCH" --shape "$shape" --n 100000 --noise-mu "$noise" --threads "$THREADS" --split 0 --tsv)
    printf '| %s | %s (%s) | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$shape" "$noise" "$(field "$line" noise)" \
      "$(field "$line" regime)" "$(field "$line" measured)" "$(field "$line" rms_detected_mu)" \
      "$(field "$line" rms_spline_mu)" "$(field "$line" rms_linear_mu)" "$(field "$line" rms_ceres_mu)" \
      "$(field "$hard" rms_ceres_mu)" "$(field "$every" rms_ceres_mu)" "$(field "$raw" rms_ceres_mu)" \
      "$(field "$whole" rms_ceres_mu)" \
      "$(field "$line" corners)" "$(field "$line" corner_detected_mu)" "$(field "$line" corner_linear_mu)" \
      "$(field "$line" corner_ceres_mu)" "$(field "$line" corners_split)" "$(field "$line" corners_passing)" "$(field "$line" corners_grown)" "$(field "$line" corners_widest)" "$(field "$line" refined)" "$(field "$line" refine_changed)" \
      "$(field "$line" wedges_curved)" "$(field "$line" wedges_grown)" "$(field "$line" wedges_widest)" "$(field "$line" wedges_interpolated)"
  done
done
line=$("$BENCH" --shape random-cube --n 10000 --threads "$THREADS" --tsv)
hard=$("$BENCH" --shape random-cube --n 10000 --threads "$THREADS" --mixture 0 --tsv)
every=$("$BENCH" --shape random-cube --n 10000 --threads "$THREADS" --fit-stride 1 --tsv)
raw=$("$BENCH" --shape random-cube --n 10000 --threads "$THREADS" --line-window 0 --tsv)
whole=$("$BENCH" --shape random-cube --n 10000 --threads "$THREADS" --split 0 --tsv)
printf '| random cube (10k, paper) | 20%% | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' \
  "$(field "$line" regime)" "$(field "$line" measured)" "$(field "$line" rms_detected_mu)" \
  "$(field "$line" rms_spline_mu)" "$(field "$line" rms_linear_mu)" "$(field "$line" rms_ceres_mu)" \
  "$(field "$hard" rms_ceres_mu)" "$(field "$every" rms_ceres_mu)" "$(field "$raw" rms_ceres_mu)" \
  "$(field "$whole" rms_ceres_mu)" \
  "$(field "$line" corners)" "$(field "$line" corner_detected_mu)" "$(field "$line" corner_linear_mu)" \
  "$(field "$line" corner_ceres_mu)" "$(field "$line" corners_split)" "$(field "$line" corners_passing)" "$(field "$line" corners_grown)" "$(field "$line" corners_widest)" "$(field "$line" refined)" "$(field "$line" refine_changed)" \
  "$(field "$line" wedges_curved)" "$(field "$line" wedges_grown)" "$(field "$line" wedges_widest)" "$(field "$line" wedges_interpolated)"
echo
echo "## Line accuracy against the number of points (noise 0.5 mu)"
echo
echo "The same measures with Ceres, as the number of points grows: the noise stays 0.5 mu, while every"
echo "feature of the model becomes wider in units of mu."
echo
echo "| shape | N | vertices | detected | Ceres | corners | corner Ceres | split | passing | corners grown | corners widest |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
DENSITIES=(100000 200000 300000 500000 1000000)
[[ $QUICK == 1 ]] && DENSITIES=(100000 200000)
for shape in fandisk cube; do
  for n in "${DENSITIES[@]}"; do
    line=$("$BENCH" --shape "$shape" --n "$n" --noise-mu 0.5 --threads "$THREADS" --tsv)
    printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$shape" "$n" "$(field "$line" measured)" \
      "$(field "$line" rms_detected_mu)" "$(field "$line" rms_ceres_mu)" "$(field "$line" corners)" \
      "$(field "$line" corner_ceres_mu)" "$(field "$line" corners_split)" "$(field "$line" corners_passing)" \
      "$(field "$line" corners_grown)" "$(field "$line" corners_widest)"
  done
done
echo
echo "## Line accuracy over samplings (noise 0.5 mu)"
echo
echo "Ceres line RMS, in mu, of each of the samplings 1-8 (the tables above use sampling 1), and the"
echo "RMS and largest over them: how much the figures above owe to one sampling."
echo
echo "| shape | N | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | RMS | largest |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
SEEDS=(1 2 3 4 5 6 7 8)
SAMPLED=(100000 200000)
[[ $QUICK == 1 ]] && SEEDS=(1 2) && SAMPLED=(100000)
for shape in fandisk cube; do
  for n in "${SAMPLED[@]}"; do
    row="| $shape | $n |"
    values=()
    for seed in "${SEEDS[@]}"; do
      line=$("$BENCH" --shape "$shape" --n "$n" --noise-mu 0.5 --seed "$seed" --threads "$THREADS" --tsv)
      values+=("$(field "$line" rms_ceres_mu)")
      row="$row ${values[-1]} |"
    done
    for ((i = ${#SEEDS[@]}; i < 8; ++i)); do row="$row |"; done
    summary=$(printf '%s\n' "${values[@]}" | awk '{s += $1 * $1; if ($1 > m) m = $1} END {printf "%.3f | %.3f", sqrt(s / NR), m}')
    echo "$row $summary |"
  done
done
echo
time_row() {  # label shape n reps [options]
  local label=$1 shape=$2 n=$3 reps=$4
  shift 4
  local line
  line=$("$BENCH" --shape "$shape" --n "$n" --noise-mu "$NOISE" --threads "$THREADS" --reps "$reps" --tsv "$@")
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$label" "$n" "$reps" \
    "$(field "$line" t_detection)" "$(field "$line" t_ceres_splines)" "$(field "$line" t_ceres_wedge_grouping)" \
    "$(field "$line" t_ceres_wedge_fits)" "$(field "$line" t_ceres_wedge_refinement)" "$(field "$line" t_ceres_curved_sides)" \
    "$(field "$line" t_ceres_sides)" "$(field "$line" t_ceres_junctions)" "$(field "$line" t_ceres_line_smoothing)" \
    "$(field "$line" t_ceres_total)" \
    "$(field "$line" t_linear_total)" "$(field "$line" ceres_over_detection)"
}
for NOISE in 0 0.5; do
echo "## Recovery time (noise $NOISE mu)"
echo
echo "Median ms over R runs; detection: all stages before recovery; ratio: recovery with Ceres / detection."
echo
echo "| shape | N | R | detection | splines | wedge grouping | wedge fits | wedge refinement | curved sides | sides | junctions | line smoothing | recovery (Ceres) | recovery (linear) | ratio |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
SIZES=(100000 1000000)
for shape in fandisk cube; do
  for n in "${SIZES[@]}"; do
    reps=5
    [[ $n == 1000000 ]] && reps=3
    [[ $QUICK == 1 ]] && reps=1
    time_row "$shape" "$shape" "$n" "$reps"
  done
done
# The same with a fit at every crease vertex (docs/design.md#fit-stride), for comparison.
reps=3
[[ $QUICK == 1 ]] && reps=1
time_row "fandisk, every vertex fitted" fandisk 1000000 "$reps" --fit-stride 1
echo
done
echo "Targets: at noise 0.5 mu the recovered lines within 0.15 mu RMS; recovery at most 50% of detection at 1M."
echo
echo "_Run time: $(( $(date +%s) - start )) s._"
