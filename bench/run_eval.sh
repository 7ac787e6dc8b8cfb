#!/usr/bin/env bash
# The yardstick of detection and recovery (bench/eval): every CAD model of
# data/ (fandisk and data/cad) and the analytic shapes at 50k points, the
# analytic shapes and fandisk again at 200k, noise 0, 0.2 h and 0.5 h, default
# options. Writes the tables into docs/benchmarks.md between the markers
# <!-- eval:begin --> and <!-- eval:end --> (and prints them).
#
#   bench/run_eval.sh [--build-dir DIR] [--threads T] [--no-build] [--no-write] [--quick]
#
# --quick: 50k points only. The output is deterministic; the times are of
# one run each, on the machine of the date line.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
DO_BUILD=1
WRITE=1
QUICK=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --threads) THREADS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    --no-write) WRITE=0 ;;
    --quick) QUICK=1 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "run_eval.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$BUILD" -j2 --target eval >/dev/null
fi
EVAL=$BUILD/bench/eval
export OMP_NUM_THREADS=$THREADS
SHAPES=(shape:cube shape:cylinder shape:sphere shape:open-box shape:plane-hole shape:slab shape:plate-2mu shape:narrow-face
        shape:wedge-40 shape:fillet-2mu shape:fillet-5mu shape:small-hole shape:cube-graded shape:cube-rows)
MODELS=("$ROOT"/data/fandisk.off "$ROOT"/data/cad/*.off)

out=$(mktemp)
trap 'rm -f "$out"' EXIT
{
  echo "Made by \`bench/run_eval.sh\` at commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
    "$(date -u '+%Y-%m-%d'), $THREADS threads; default options (automatic parameters)."
  echo
  echo "### 50k points"
  echo
  "$EVAL" --points 50000 "${MODELS[@]}" "${SHAPES[@]}"
  if [[ $QUICK == 0 ]]; then
    echo
    echo "### 200k points"
    echo
    "$EVAL" --points 200000 "$ROOT"/data/fandisk.off "${SHAPES[@]}"
  fi
} > "$out"
cat "$out"
if [[ $WRITE == 1 ]]; then
  doc=$ROOT/docs/benchmarks.md
  grep -q '<!-- eval:begin -->' "$doc" || { echo "run_eval.sh: no eval markers in $doc" >&2; exit 1; }
  awk -v table="$out" '
    /<!-- eval:begin -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- eval:end -->/ { skip = 0 }
    !skip { print }' "$doc" > "$doc.tmp"
  mv "$doc.tmp" "$doc"
  echo "run_eval.sh: wrote the tables into $doc" >&2
fi
