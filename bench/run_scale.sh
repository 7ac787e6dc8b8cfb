#!/usr/bin/env bash
# Scale benchmark: `featline extract` (detection and recovery, LABELS.ply and
# LINES.ply written) on fandisk samples of 1M and 10M points, read to write.
# Prints the median wall time of R runs per size, the peak RSS, and the
# ratio of the 10M and 1M medians (target: at most 12, and under 8 GB): the
# scale table of docs/benchmarks.md.
#
#   bench/run_scale.sh [BUILD_DIR] [--threads T] [--runs R] [--no-build] [--keep DIR]
#
# BUILD_DIR (default build-bench in the source tree) is a Release build
# directory, configured when it has no CMakeCache.txt; featline and
# sample_mesh are built there unless --no-build. The clouds (about 240 MB
# at 10M) go to a temporary directory, or DIR with --keep. Installs nothing.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
RUNS=3
DO_BUILD=1
KEEP=
if [[ $# -gt 0 && $1 != -* ]]; then BUILD=$(realpath -m "$1"); shift; fi
while [[ $# -gt 0 ]]; do
  case $1 in
    --threads) THREADS=$2; shift ;;
    --runs) RUNS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    --keep) KEEP=$(realpath -m "$2"); shift ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_scale.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ $THREADS =~ ^[1-9][0-9]*$ && $RUNS =~ ^[1-9][0-9]*$ ]] ||
  { echo "run_scale.sh: --threads and --runs must be positive integers" >&2; exit 2; }
command -v python3 >/dev/null || { echo "run_scale.sh: needs python3 (wall time and peak RSS)" >&2; exit 2; }

if [[ $DO_BUILD -eq 1 ]]; then
  [[ -f $BUILD/CMakeCache.txt ]] ||
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF >/dev/null
  cmake --build "$BUILD" -j2 --target featline sample_mesh >/dev/null
fi
FEATLINE=$BUILD/tools/featline
SAMPLE=$BUILD/bench/sample_mesh
if [[ -n $KEEP ]]; then WORK=$KEEP; mkdir -p "$WORK"; else WORK=$(mktemp -d); trap 'rm -rf "$WORK"' EXIT; fi

# timed CMD...: "WALL_SECONDS MAX_RSS_KIB" of one run of CMD.
timed() {
  python3 "$ROOT/bench/timed.py" "$@"
}
median() { sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }

echo "machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GB", $2 / 1048576 }' /proc/meminfo)," \
  "$(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1); threads $THREADS, runs $RUNS"
echo
echo "| points | read to write, s (median) | runs | peak RSS, MiB |"
echo "|---|---|---|---|"
declare -A MED
for n in 1000000 10000000; do
  cloud=$WORK/fandisk_$n.ply
  [[ -f $cloud ]] || "$SAMPLE" "$ROOT/data/fandisk.off" "$n" 1 "$cloud" >/dev/null
  walls=() rss=0
  for ((r = 0; r < RUNS; ++r)); do
    read -r wall kib < <(timed "$FEATLINE" extract "$cloud" -q --threads "$THREADS" \
      -o "$WORK/labels.ply" --lines "$WORK/lines.ply")
    walls+=("$wall")
    ((kib > rss)) && rss=$kib
  done
  MED[$n]=$(printf '%s\n' "${walls[@]}" | median)
  echo "| $n | ${MED[$n]} | ${walls[*]} | $((rss / 1024)) |"
done
echo
awk -v a="${MED[10000000]}" -v b="${MED[1000000]}" 'BEGIN { printf "time ratio 10M / 1M: %.2f (target <= 12)\n", a / b }'
