#!/usr/bin/env bash
# The neighbor-graph table of docs/benchmarks.md: time, peak memory and
# edges per point of the kNN graph and the Delaunay-filtered graph at 10k,
# 50k and 200k points of a cube and a fandisk sampling, with the ratio of
# the two times taken in the same run.
#
#   bench/run_graph.sh [--build-dir DIR] [--threads T] [--reps R] [--no-build] [--sizes "N..."]
#
# Each graph runs in its own process (bench_graph), so its peak RSS is its
# own; the two graphs of a row alternate, R times each, and the table shows
# medians. Installs nothing.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
REPS=5
DO_BUILD=1
SIZES="10000 50000 200000"
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --threads) THREADS=$2; shift ;;
    --reps) REPS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    --sizes) SIZES=$2; shift ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_graph.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ $THREADS =~ ^[1-9][0-9]*$ && $REPS =~ ^[1-9][0-9]*$ ]] ||
  { echo "run_graph.sh: --threads and --reps must be positive integers" >&2; exit 2; }

if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON -DFEATLINE_BUILD_TOOLS=ON >/dev/null
  fi
  cmake --build "$BUILD" -j2 --target bench_graph >/dev/null
fi
EXE=$BUILD/bench/bench_graph
[[ -x $EXE ]] || { echo "run_graph.sh: $EXE is missing (build with FEATLINE_BUILD_BENCH=ON)" >&2; exit 1; }
export OMP_NUM_THREADS=$THREADS

field() { printf '%s\n' "$1" | tr '\t' '\n' | sed -n "s/^$2=//p" | head -n 1; }
median() { sort -g | awk '{ a[NR] = $1 } END { if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }

echo "machine: $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1), $(nproc) CPUs; $THREADS threads; medians of $REPS runs"
echo "commit: $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo
echo "| shape | points | kNN ms | kNN MiB | kNN edges/pt | Delaunay ms | Delaunay MiB | Delaunay edges/pt | Delaunay / kNN time |"
echo "|---|---|---|---|---|---|---|---|---|"
for shape in cube fandisk; do
  for n in $SIZES; do
    knn_ms=(); del_ms=(); knn_mib=(); del_mib=()
    for _ in $(seq "$REPS"); do
      a=$("$EXE" --graph knn --shape "$shape" --n "$n" --threads "$THREADS" --reps 1 --tsv)
      b=$("$EXE" --graph delaunay --shape "$shape" --n "$n" --threads "$THREADS" --reps 1 --tsv)
      knn_ms+=("$(field "$a" ms)"); del_ms+=("$(field "$b" ms)")
      knn_mib+=("$(awk -v p="$(field "$a" rss_peak_mib)" -v i="$(field "$a" rss_input_mib)" 'BEGIN { print p - i }')")
      del_mib+=("$(awk -v p="$(field "$b" rss_peak_mib)" -v i="$(field "$b" rss_input_mib)" 'BEGIN { print p - i }')")
    done
    km=$(printf '%s\n' "${knn_ms[@]}" | median); dm=$(printf '%s\n' "${del_ms[@]}" | median)
    kr=$(printf '%s\n' "${knn_mib[@]}" | median); dr=$(printf '%s\n' "${del_mib[@]}" | median)
    awk -v s="$shape" -v n="$n" -v km="$km" -v kr="$kr" -v ke="$(field "$a" edges_per_point)" \
      -v dm="$dm" -v dr="$dr" -v de="$(field "$b" edges_per_point)" \
      'BEGIN { printf "| %s | %dk | %.0f | %.0f | %s | %.0f | %.0f | %s | %.1fx |\n", s, n / 1000, km, kr, ke, dm, dr, de, dm / km }'
  done
done
echo
echo "MiB: peak RSS of the process minus its RSS before the graph (the sampled points)."
