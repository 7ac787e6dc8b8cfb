#!/usr/bin/env bash
# Mesh benchmark: time and quality of mesh_point_cloud (bench_mesh) on the
# cube, closed cylinder, open box, sphere and fandisk at 100k points, noise 0
# and 0.2 spacing, features on; the cube without features; the fandisk at 1M
# points (one run). Prints the markdown table of docs/benchmarks.md (Meshing).
#
#   bench/run_mesh.sh [BUILD_DIR] [--build-dir DIR] [--threads T] [--runs R] [--quick]
#                     [--no-build] [--jobs J]
#
# BUILD_DIR (or --build-dir; default build-bench in the source tree) is a
# Release build directory, configured (tests off) when it has no
# CMakeCache.txt; bench_mesh is built in it with -jJ (default 2) unless
# --no-build. Times: medians of R runs (default 3) at 100k. --quick: one run
# a row and no 1M row. Each row runs in its own process, so its peak RSS is
# its own. Installs nothing.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
RUNS=3
QUICK=0
DO_BUILD=1
JOBS=2
if [[ $# -gt 0 && $1 != -* ]]; then BUILD=$(realpath -m "$1"); shift; fi
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --threads) THREADS=$2; shift ;;
    --runs) RUNS=$2; shift ;;
    --quick) QUICK=1 ;;
    --no-build) DO_BUILD=0 ;;
    --jobs) JOBS=$2; shift ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_mesh.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ $THREADS =~ ^[1-9][0-9]*$ && $RUNS =~ ^[1-9][0-9]*$ && $JOBS =~ ^[1-9][0-9]*$ ]] ||
  { echo "run_mesh.sh: --threads, --runs and --jobs must be positive integers" >&2; exit 2; }
[[ $QUICK == 1 ]] && RUNS=1

if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$BUILD" -j"$JOBS" --target bench_mesh >/dev/null
fi
EXE=$BUILD/bench/bench_mesh
[[ -x $EXE ]] || { echo "run_mesh.sh: $EXE is missing (build with FEATLINE_BUILD_BENCH=ON)" >&2; exit 1; }
BUILD_TYPE=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD/CMakeCache.txt" 2>/dev/null || true)
[[ $BUILD_TYPE == Release ]] || echo "run_mesh.sh: warning: $BUILD is a '${BUILD_TYPE:-unknown}' build, not Release" >&2
export OMP_NUM_THREADS=$THREADS

field() { printf '%s\n' "$1" | tr '\t' '\n' | sed -n "s/^$2=//p" | head -n 1; }
ERR=$(mktemp)
trap 'rm -f "$ERR"' EXIT

START=$SECONDS
echo "# featline mesh benchmark"
echo
echo "- machine: $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1), $(getconf _NPROCESSORS_ONLN) CPUs; $THREADS threads"
echo "- build: ${BUILD_TYPE:-unknown}; commit: $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "Distances in mu (MeshResult::mu) against the true surface, both ways (vertices and 4 points a"
echo "triangle to the truth; 100k or 1M clean samples of another seed to the mesh); sharp recall: share of"
echo "the true crease length within 1 mu of a mesh edge sharper than 30 degrees; false sharp: length of the"
echo "sharp edges whose midpoint is over 2 mu from every true crease. Times: medians of the runs."
echo
echo "| shape | N | noise | features | runs | extract s | mesh s | triangles | hausdorff | mean | sharp recall | false sharp mu | <20° % | min angle | problems | closed / loops | euler | peak MiB |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
row() {  # shape n noise runs [extra args]
  local shape=$1 n=$2 noise=$3 runs=$4 line closed
  shift 4
  echo "run_mesh.sh: $shape $n $noise $*" >&2
  if ! line=$("$EXE" "$shape" "$n" "$noise" --runs "$runs" --threads "$THREADS" "$@" 2>"$ERR"); then
    echo "| $shape | $n | $noise | $([[ " $* " == *" --no-features "* ]] && echo off || echo on) | $runs |" \
         "failed: $(grep 'error:' "$ERR" | head -n 1 | sed 's/^bench_mesh: error: //; s/|/\\|/g') |"
    return 0
  fi
  closed=$(field "$line" closed); [[ $closed == yes ]] && closed=closed || closed="open / $(field "$line" border_loops)"
  echo "| $shape | $n | $noise | $(field "$line" features) | $runs | $(field "$line" extract_s) |" \
       "$(field "$line" mesh_s) | $(field "$line" triangles) | $(field "$line" hausdorff_mu) |" \
       "$(field "$line" mean_mu) | $(field "$line" sharp_recall) | $(field "$line" false_sharp_mu) |" \
       "$(field "$line" below20_pct) | $(field "$line" min_angle_deg) | $(field "$line" problems) | $closed |" \
       "$(field "$line" euler) | $(field "$line" peak_mib) |"
}
for shape in cube cylinder box sphere fandisk; do
  for noise in 0 0.2; do row "$shape" 100000 "$noise" "$RUNS"; done
done
row cube 100000 0 "$RUNS" --no-features
[[ $QUICK == 1 ]] || row fandisk 1000000 0 1
echo
echo "Problems: kinds of check_mesh problems (non-manifold, inconsistent, degenerate, folded,"
echo "intersecting); the counts are in bench_mesh's output. Peak RSS: sampling, extraction and meshing."
echo
echo "_Run time: $((SECONDS - START)) s._"
