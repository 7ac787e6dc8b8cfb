#!/usr/bin/env bash
# Runs the featline benchmarks and prints the markdown tables of
# docs/benchmarks.md: (a) crease quality, (b) per-stage times of
# extract_features, (c) the `featline extract` command read-to-write.
#
#   bench/run_bench.sh [--quick] [--build-dir DIR] [--threads T] [--no-build] [--keep DIR]
#
# Each configuration runs in its own process (bench_extract), so its peak
# RSS is its own. Raw output goes to a work directory (removed at the end
# unless --keep). Installs nothing.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: bench/run_bench.sh [--quick] [--build-dir DIR] [--threads T] [--no-build] [--keep DIR]
  --quick         smaller run: no 1M quality rows, timing medians of 3 (100k) and
                  1 (1M) runs, the command line once on the 1M fandisk cloud only
  --build-dir     build directory (default: build-bench in the source tree); configured
                  as Release with tests off when it has no CMakeCache.txt
  --threads       worker threads of every run (default 2)
  --no-build      use the binaries as they are
  --keep DIR      keep the raw outputs (tsv lines, reports, clouds) in DIR
EOF
}

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
THREADS=2
QUICK=0
DO_BUILD=1
KEEP=
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) QUICK=1 ;;
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --threads) THREADS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    --keep) KEEP=$(realpath -m "$2"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run_bench.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
  shift
done
[[ $THREADS =~ ^[1-9][0-9]*$ ]] || { echo "run_bench.sh: --threads must be a positive integer" >&2; exit 2; }

log() { echo "run_bench: $*" >&2; }

# --- build -------------------------------------------------------------------
if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    log "configuring $BUILD (Release)"
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON -DFEATLINE_BUILD_TOOLS=ON >/dev/null
  fi
  log "building bench_extract, sample_mesh, featline in $BUILD"
  cmake --build "$BUILD" -j2 --target bench_extract sample_mesh featline >/dev/null
fi
BENCH=$BUILD/bench/bench_extract
SAMPLE=$BUILD/bench/sample_mesh
FEATLINE=$BUILD/tools/featline
for exe in "$BENCH" "$SAMPLE" "$FEATLINE"; do
  [[ -x $exe ]] || { echo "run_bench.sh: $exe is missing (build with FEATLINE_BUILD_BENCH=ON)" >&2; exit 1; }
done
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD/CMakeCache.txt" 2>/dev/null || true)
[[ $build_type == Release ]] || log "warning: $BUILD is a '${build_type:-unset}' build; times are not comparable"

if [[ -n $KEEP ]]; then
  mkdir -p "$KEEP"
  WORK=$KEEP
else
  WORK=$(mktemp -d /tmp/featline-bench.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi

# Read-only git queries: GIT_OPTIONAL_LOCKS=0 keeps `status` from refreshing the index.
COMMIT=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ $COMMIT != unknown && -n $(GIT_OPTIONAL_LOCKS=0 git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null) ]]; then
  COMMIT="$COMMIT+dirty"
fi
# Content hash of the library and tool sources (tracked and untracked), to tell
# apart runs of one commit with different local changes.
SOURCES=$(cd "$ROOT" && git ls-files -co --exclude-standard -- libfeature tools bench 2>/dev/null | LC_ALL=C sort |
  xargs -r cat 2>/dev/null | sha1sum | cut -c1-10)
# density and the Morton order run OpenMP loops without a thread count: pin them too.
export OMP_NUM_THREADS=$THREADS

if [[ $QUICK == 1 ]]; then
  REPS_100K=3; REPS_1M=1; CLI_RUNS=1; CLI_SHAPES=(fandisk); QUALITY_1M=0
else
  REPS_100K=5; REPS_1M=3; CLI_RUNS=3; CLI_SHAPES=(fandisk cube); QUALITY_1M=1
fi
NOISES=(0 0.2 0.5)
SHAPES=(cube fandisk)

# --- helpers -----------------------------------------------------------------
# field LINE KEY: the value of KEY in a tab-separated key=value line.
field() { printf '%s\n' "$1" | tr '\t' '\n' | sed -n "s/^$2=//p" | head -n 1; }
median() { sort -g | awk '{ a[NR] = $1 } END { if (NR == 0) print "nan"; else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
fmt() { awk -v v="$1" -v d="$2" 'BEGIN { printf "%.*f", d, v }'; }
ratio() { awk -v a="$1" -v b="$2" -v d="${3:-2}" 'BEGIN { if (b > 0) printf "%.*f", d, a / b; else print "n/a" }'; }
nlabel() { case $1 in 1000000) echo 1M ;; 100000) echo 100k ;; *) echo "$1" ;; esac; }

# bench ARGS...: one bench_extract run (tsv line on stdout, also kept in WORK).
bench() {
  local line
  line=$("$BENCH" --threads "$THREADS" --commit "$COMMIT" --tsv "$@")
  printf '%s\n' "$line" >>"$WORK/bench.tsv"
  printf '%s\n' "$line"
}

# timed CMD...: runs CMD, prints "WALL_SECONDS MAX_RSS_KIB" (rss "nan" if unknown).
if [[ -x /usr/bin/time ]]; then
  timed() {
    /usr/bin/time -v -o "$WORK/time.txt" "$@" >/dev/null
    awk -F': ' '
      /Elapsed \(wall clock\)/ { n = split($2, p, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + p[i]; wall = s }
      /Maximum resident set size/ { rss = $2 }
      END { printf "%s %s\n", wall, rss }' "$WORK/time.txt"
  }
  TIMER="/usr/bin/time -v"
elif command -v python3 >/dev/null; then
  timed() {
    python3 "$ROOT/bench/timed.py" "$@"
  }
  TIMER="python3 (perf_counter, RUSAGE_CHILDREN)"
else
  timed() {
    local t0 t1
    t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N)
    echo "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }') nan"
  }
  TIMER="date (no RSS)"
fi

# json_ms FILE NAME: a number from the report's time_ms (nlohmann's dump(2): one key a line).
json_ms() { sed -n "s/^ *\"$2\": *\([-0-9.eE+]*\),\{0,1\}$/\1/p" "$1" | head -n 1; }

START=$SECONDS
# --- header ------------------------------------------------------------------
echo "# featline benchmark"
echo
"$BENCH" --about --commit "$COMMIT" | sed 's/^/- /'
echo "- sources: libfeature, tools and bench hash to $SOURCES"
echo "- threads: $THREADS (OMP_NUM_THREADS=$THREADS)"
echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "- mode: $([[ $QUICK == 1 ]] && echo quick || echo full); timer of the command line: $TIMER"
echo

# --- (a) quality -------------------------------------------------------------
log "(a) quality"
echo "## Crease quality"
echo
echo "Tolerance 1.5 mu (mu: mean density of the result); precision over detected crease points,"
echo "recall over the length of the true sharp edges (cube: 12 edges; fandisk: edges over 30 degrees)."
echo "Noise: standard deviation along the normal in units of the spacing. Default options"
echo "(k 13, parameters chosen from the noise estimate: rings 2, tau 1.1 on clean clouds, rings 3, tau 0.9"
echo "and no bridging from noise 0.5 on; see docs/cli.md), seed 1, one run each; the last columns are that run's"
echo "crease spanning graph, pruning and extract_features times ($THREADS threads)."
echo
echo "| shape | N | noise | reading | precision | recall | F1 | crease pts | strips | loops | junctions | ends | corners found | crease MSG ms | pruning ms | total ms |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
declare -A F1
quality_row() {  # shape n noise reading
  local l
  l=$(bench --shape "$1" --n "$2" --noise "$3" --directional "$4" --reps 1)
  F1[$1,$2,$3,$4]=$(field "$l" f1)
  echo "| $1 | $(nlabel "$2") | $3 | $4 | $(field "$l" precision) | $(field "$l" recall) | $(field "$l" f1) |" \
       "$(field "$l" crease_points) | $(field "$l" crease_strips) | $(field "$l" crease_loops) |" \
       "$(field "$l" junctions) | $(field "$l" ends) | $(field "$l" corners_found)/$(field "$l" corners_true) |" \
       "$(field "$l" t_crease_spanning_graph) | $(field "$l" t_pruning) | $(field "$l" t_total) |"
}
for shape in "${SHAPES[@]}"; do
  for noise in "${NOISES[@]}"; do
    for reading in along printed; do quality_row "$shape" 100000 "$noise" "$reading"; done
  done
done
if [[ $QUALITY_1M == 1 ]]; then
  for shape in "${SHAPES[@]}"; do
    for noise in "${NOISES[@]}"; do quality_row "$shape" 1000000 "$noise" along; done
  done
fi
echo
echo "F1 of the two readings of the directional term (100k points):"
echo
echo "| shape | noise | F1 along | F1 printed | along / printed |"
echo "|---|---|---|---|---|"
for shape in "${SHAPES[@]}"; do
  for noise in "${NOISES[@]}"; do
    a=${F1[$shape,100000,$noise,along]}; p=${F1[$shape,100000,$noise,printed]}
    echo "| $shape | $noise | $a | $p | $(ratio "$a" "$p") |"
  done
done
echo

# --- (b) timing --------------------------------------------------------------
log "(b) stage times"
echo "## Stage times of extract_features"
echo
echo "Median wall time per stage in ms over R runs (FeatureResult::timings), noise 0, default"
echo "options, $THREADS threads; total: the whole call (median and fastest run); points/s from the"
echo "median; RSS: peak of the process (includes the sampled shape and its truth)."
echo
header_done=0
for n in 100000 1000000; do
  reps=$REPS_100K; [[ $n == 1000000 ]] && reps=$REPS_1M
  for shape in "${SHAPES[@]}"; do
    l=$(bench --shape "$shape" --n "$n" --noise 0 --reps "$reps")
    mapfile -t stages < <(printf '%s\n' "$l" | tr '\t' '\n' | sed -n 's/^t_\([a-z_]*\)=.*/\1/p' | grep -v '^total')
    if [[ $header_done == 0 ]]; then
      printf '| shape | N | R |'; for s in "${stages[@]}"; do printf ' %s |' "${s//_/ }"; done
      printf ' total ms | min total ms | points/s | peak RSS MiB |\n'
      printf '|---|---|---|'; for _ in "${stages[@]}"; do printf -- '---|'; done; printf -- '---|---|---|---|\n'
      header_done=1
    fi
    printf '| %s | %s | %s |' "$shape" "$(nlabel "$n")" "$reps"
    for s in "${stages[@]}"; do printf ' %s |' "$(field "$l" "t_$s")"; done
    printf ' %s | %s | %s | %s |\n' "$(field "$l" t_total)" "$(field "$l" t_total_min)" "$(field "$l" points_per_s)" \
      "$(field "$l" rss_peak_mib)"
  done
done
echo

# --- (c) command line --------------------------------------------------------
log "(c) command line"
cat >"$WORK/cube.off" <<'EOF'
OFF
8 12 0
-1 -1 -1
1 -1 -1
-1 1 -1
1 1 -1
-1 -1 1
1 -1 1
-1 1 1
1 1 1
3 0 2 3
3 0 3 1
3 4 5 7
3 4 7 6
3 0 1 5
3 0 5 4
3 2 6 7
3 2 7 3
3 0 4 6
3 0 6 2
3 1 3 7
3 1 7 5
EOF
echo "## Command line, read to write (1M points)"
echo
echo "\`featline extract IN.ply -o LABELS.ply --lines LINES.obj --report REPORT.json --threads $THREADS -q [--no-recover]\`;"
echo "IN.ply: 1M float points from sample_mesh (seed 1, noise 0). Wall and max RSS of the process"
echo "($TIMER), median of $CLI_RUNS; read, knn graph, write: the report's time_ms (medians). The"
echo "targets below are for detection alone (\`--no-recover\`); the second row of each shape is the"
echo "default run with recovery."
echo
echo "| input | runs | wall s | max RSS MiB | read ms | knn graph ms | write ms | wall / knn |"
echo "|---|---|---|---|---|---|---|---|"
declare -A CLI_WALL CLI_RSS CLI_RATIO
for shape in "${CLI_SHAPES[@]}"; do
  mesh=$ROOT/data/fandisk.off; [[ $shape == cube ]] && mesh=$WORK/cube.off
  cloud=$WORK/${shape}_1M.ply
  "$SAMPLE" "$mesh" 1000000 1 "$cloud" >/dev/null
  for mode in detection recovery; do
    extra=(--no-recover)
    [[ $mode == recovery ]] && extra=()
    : >"$WORK/cli_${shape}_$mode.txt"
    for ((r = 0; r < CLI_RUNS; ++r)); do
      rm -f "$WORK/x.json"
      read -r wall rss < <(timed "$FEATLINE" extract "$cloud" -o "$WORK/x.ply" --lines "$WORK/x.obj" \
        --report "$WORK/x.json" --threads "$THREADS" -q "${extra[@]}")
      [[ -s $WORK/x.json ]] || { echo "run_bench.sh: featline extract $cloud failed" >&2; exit 1; }
      echo "$wall $rss $(json_ms "$WORK/x.json" read) $(json_ms "$WORK/x.json" 'knn graph') $(json_ms "$WORK/x.json" write)" \
        >>"$WORK/cli_${shape}_$mode.txt"
    done
    col() { awk -v c="$1" '{ print $c }' "$WORK/cli_${shape}_$mode.txt" | median; }
    wall=$(col 1); knn=$(col 4)
    rss=$(awk '{ print $2 }' "$WORK/cli_${shape}_$mode.txt" | sort -g | tail -n 1)
    rss_mib=nan; [[ $rss != nan ]] && rss_mib=$(fmt "$(ratio "$rss" 1024 3)" 0)
    cli_ratio=$(ratio "$(awk -v w="$wall" 'BEGIN { print w * 1000 }')" "$knn")
    if [[ $mode == detection ]]; then
      CLI_WALL[$shape]=$wall; CLI_RSS[$shape]=$rss_mib; CLI_RATIO[$shape]=$cli_ratio
    fi
    echo "| $shape 1M, $mode | $CLI_RUNS | $(fmt "$wall" 2) | $rss_mib | $(fmt "$(col 3)" 0) | $(fmt "$knn" 0) |" \
         "$(fmt "$(col 5)" 0) | $cli_ratio |"
  done
done
echo
echo "Targets: wall under 2.5 s, wall within 2x the kNN graph stage, max RSS under 1 GiB."
echo
echo "| input | wall < 2.5 s | wall / knn <= 2 | RSS < 1024 MiB |"
echo "|---|---|---|---|"
verdict() {  # value limit unit
  awk -v v="$1" -v l="$2" -v u="$3" 'BEGIN {
    if (v == "nan" || v == "n/a") print "n/a";
    else if (v + 0 <= l + 0) printf "met (%s%s)\n", v, u;
    else printf "missed: %s%s, %.1fx the target\n", v, u, v / l }'
}
for shape in "${CLI_SHAPES[@]}"; do
  echo "| $shape 1M, detection | $(verdict "$(fmt "${CLI_WALL[$shape]}" 2)" 2.5 " s") | $(verdict "${CLI_RATIO[$shape]}" 2 x) |" \
       "$(verdict "${CLI_RSS[$shape]}" 1024 " MiB") |"
done
echo
echo "_Run time of this benchmark: $((SECONDS - START)) s._"
log "done in $((SECONDS - START)) s${KEEP:+; raw outputs in $KEEP}"
