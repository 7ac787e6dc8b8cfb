#!/usr/bin/env bash
# Rendering benchmark (featline render, Sec. 5.3): time of render_points at
# 1024x768 on fandisk samples of 100k and 1M points with 1 and 2 threads,
# shading_normals beside it, render_mesh of data/fandisk.off, and whether
# every thread count drew the same picture. Prints the markdown table of
# docs/benchmarks.md (Rendering).
#
#   bench/run_render.sh [BUILD_DIR] [--build-dir DIR] [--runs R] [--threads "T ..."] [--sizes "N ..."]
#                       [--size WxH] [--out DIR] [--no-build] [--jobs J]
#
# BUILD_DIR (or --build-dir; default build-bench in the source tree) is a
# Release build directory, configured (tests off) when it has no
# CMakeCache.txt; bench_render is built in it with -jJ (default 2) unless
# --no-build. Times: medians of R runs (default 5). --out keeps the
# pictures. FEATLINE_COMMIT, when set, is printed as the commit instead of
# git's. Installs nothing.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
RUNS=5
THREADS="1 2"
SIZES="100000 1000000"
SIZE=1024x768
OUT=
DO_BUILD=1
JOBS=2
if [[ $# -gt 0 && $1 != -* ]]; then BUILD=$(realpath -m "$1"); shift; fi
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --runs) RUNS=$2; shift ;;
    --threads) THREADS=$2; shift ;;
    --sizes) SIZES=$2; shift ;;
    --size) SIZE=$2; shift ;;
    --out) OUT=$(realpath -m "$2"); shift ;;
    --no-build) DO_BUILD=0 ;;
    --jobs) JOBS=$2; shift ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_render.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ $RUNS =~ ^[1-9][0-9]*$ && $JOBS =~ ^[1-9][0-9]*$ && $SIZE =~ ^[1-9][0-9]*x[1-9][0-9]*$ ]] ||
  { echo "run_render.sh: --runs and --jobs must be positive integers, --size WxH" >&2; exit 2; }
for v in $THREADS $SIZES; do
  [[ $v =~ ^[1-9][0-9]*$ ]] || { echo "run_render.sh: --threads and --sizes take positive integers" >&2; exit 2; }
done

if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$BUILD" -j"$JOBS" --target bench_render >/dev/null
fi
EXE=$BUILD/bench/bench_render
[[ -x $EXE ]] || { echo "run_render.sh: $EXE is missing (build with FEATLINE_BUILD_BENCH=ON)" >&2; exit 1; }
BUILD_TYPE=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD/CMakeCache.txt" 2>/dev/null || true)
[[ $BUILD_TYPE == Release ]] || echo "run_render.sh: warning: $BUILD is a '${BUILD_TYPE:-unknown}' build, not Release" >&2
[[ -n $OUT ]] && mkdir -p "$OUT"

START=$SECONDS
echo "# featline render benchmark"
echo
echo "- machine: $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1), $(getconf _NPROCESSORS_ONLN) CPUs"
echo "- build: ${BUILD_TYPE:-unknown}; commit: ${FEATLINE_COMMIT:-$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)}"
echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "fandisk samples (data/fandisk.off, seed 1, no noise), the default options (iso view, $SIZE, 2x2"
echo "supersampling, splats of 1.25 mu); extract_features runs once per size and is not in the times."
echo "Times in ms: median, min and max of $RUNS runs."
echo
args=(--runs "$RUNS" --threads "$(echo $THREADS | tr ' ' ',')" --sizes "$(echo $SIZES | tr ' ' ',')" --size "$SIZE")
[[ -n $OUT ]] && args+=(--out "$OUT")
"$EXE" "${args[@]}"
echo
echo "_Run time: $((SECONDS - START)) s._"
