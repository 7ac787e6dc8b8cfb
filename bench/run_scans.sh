#!/usr/bin/env bash
# Meshes of the real scans of data/scans (issue 25): `featline mesh SCAN`
# with default options on each, and, with --peers, CGAL's advancing-front
# and Poisson reconstructions (bench/peer_mesh) on the same clouds in the
# same run. Per mesh: points, vertices, triangles, coverage (share of the
# points within 2 mean spacings of the mesh; the spacing is the mean
# distance of a point to its nearest other point), mean and p95 distance
# of the points to the mesh in spacings, components, border loops,
# validity (bench/scan_stats: featline's mesh check) and the median time of
# R runs. Pictures of each scan's points and featline's mesh go to
# docs/scans/. Writes the table into docs/benchmarks.md between the markers
# <!-- scans:begin --> and <!-- scans:end --> (and prints it).
#
#   bench/run_scans.sh [--build-dir DIR] [--runs R] [--no-build] [--no-write] [--peers] [--cad]
#
# --cad adds a table of the CAD models of data/ (fandisk and data/cad)
# sampled as bench/eval samples them (50k points, noise 0, 0.2 h and 0.5 h,
# seed 1), measured the same way (featline only, one run each).
#
# --peers installs Debian's libcgal-dev when it is missing (for the
# benchmark only: CGAL is never a dependency of featline) and builds
# bench/peer_mesh. Without it the peer rows are left out.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$ROOT/build-bench
RUNS=3
DO_BUILD=1
WRITE=1
PEERS=0
CAD=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) BUILD=$(realpath -m "$2"); shift ;;
    --runs) RUNS=$2; shift ;;
    --no-build) DO_BUILD=0 ;;
    --no-write) WRITE=0 ;;
    --peers) PEERS=1 ;;
    --cad) CAD=1 ;;
    -h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_scans.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ $RUNS =~ ^[1-9][0-9]*$ ]] || { echo "run_scans.sh: --runs must be a positive integer" >&2; exit 2; }

if [[ $PEERS == 1 ]] && ! dpkg-query -W -f='${Status}' libcgal-dev 2>/dev/null | grep -q "install ok installed"; then
  echo "run_scans.sh: installing libcgal-dev (benchmark peers only)" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends libcgal-dev >/dev/null
fi
if [[ $DO_BUILD == 1 ]]; then
  if [[ ! -f $BUILD/CMakeCache.txt ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DFEATLINE_BUILD_TESTS=OFF \
      -DFEATLINE_BUILD_BENCH=ON >/dev/null
  elif [[ $PEERS == 1 ]]; then
    cmake "$BUILD" >/dev/null  # finds CGAL when it was just installed
  fi
  targets=(featline scan_stats)
  [[ $CAD == 1 ]] && targets+=(eval)
  [[ $PEERS == 1 ]] && targets+=(peer_mesh)
  cmake --build "$BUILD" -j2 --target "${targets[@]}" >/dev/null
fi
FEATLINE=$BUILD/tools/featline
STATS=$BUILD/bench/scan_stats
PEER=$BUILD/bench/peer_mesh
[[ $PEERS == 1 && ! -x $PEER ]] && { echo "run_scans.sh: $PEER was not built (CGAL not found)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$ROOT/docs/scans"

median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# One table row from scan_stats' JSON line, the method and the seconds.
row() {
  python3 - "$1" "$2" "$3" <<'EOF'
import json, sys
r = json.loads(sys.argv[1])
method, secs = sys.argv[2], sys.argv[3]
f = lambda x, d: "-" if x is None else f"{x:.{d}f}"
valid = "yes" if r["valid"] else "no: " + "; ".join(r["problems"])
print(f"| {r['name']} | {method} | {r['points']} | {r['vertices']} | {r['triangles']} | {f(r['coverage'], 3)} | "
      f"{f(r['mean'], 2)} | {f(r['p95'], 2)} | {r['components']} | {r['border_loops']} | {valid} | {secs} |")
EOF
}

out=$work/table.md
{
  echo "Made by \`bench/run_scans.sh\` at commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
    "$(date -u '+%Y-%m-%d'); default options; times are medians of $RUNS runs (featline: read, extraction," \
    "meshing and writing; peers: the reconstruction alone)."
  echo
  echo "| scan | method | points | vertices | triangles | coverage | mean | p95 | components | border loops | valid | s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
} > "$out"
for scan in "$ROOT"/data/scans/*; do
  name=$(basename "${scan%.*}")
  echo "run_scans.sh: $name" >&2
  mesh=$work/$name.ply
  times=()
  ok=1
  for ((r = 0; r < RUNS; ++r)); do
    t=$(python3 "$ROOT/bench/timed.py" "$FEATLINE" mesh "$scan" -o "$mesh" -q 2>"$work/err") || { ok=0; break; }
    times+=("${t%% *}")
  done
  if [[ $ok == 1 ]]; then
    secs=$(printf '%s\n' "${times[@]}" | median)
    row "$("$STATS" "$scan" "$mesh" --name "$name")" featline "$secs" >> "$out"
    "$FEATLINE" render "$scan" -o "$ROOT/docs/scans/$name-points.png" --size 480x360 --no-features -q
    "$FEATLINE" render "$scan" --mesh "$mesh" -o "$ROOT/docs/scans/$name-mesh.png" --size 480x360 --no-features -q
  else
    echo "| $name | featline | - | - | - | 0 | - | - | - | - | no: $(head -c 200 "$work/err" | tr '\n|' '  ') | - |" >> "$out"
  fi
  if [[ $PEERS == 1 ]]; then
    for method in afs poisson; do
      peer=$work/$name-$method.off
      times=()
      ok=1
      for ((r = 0; r < RUNS; ++r)); do
        t=$("$PEER" "$method" "$scan" "$peer" 2>"$work/err") || { ok=0; break; }
        times+=("$t")
      done
      label="CGAL $method"
      [[ $method == afs ]] && label="CGAL advancing front"
      [[ $method == poisson ]] && label="CGAL Poisson"
      if [[ $ok == 1 ]]; then
        secs=$(printf '%s\n' "${times[@]}" | median)
        row "$("$STATS" "$scan" "$peer" --name "$name")" "$label" "$secs" >> "$out"
      else
        echo "| $name | $label | - | - | - | 0 | - | - | - | - | no: $(head -c 200 "$work/err" | tr '\n|' '  ') | - |" >> "$out"
      fi
    done
  fi
done
if [[ $CAD == 1 ]]; then
  mkdir -p "$work/cad"
  "$BUILD/bench/eval" --points 50000 --dump "$work/cad" "$ROOT/data/fandisk.off" "$ROOT"/data/cad/*.off >/dev/null
  {
    echo
    echo "CAD models sampled by \`bench/eval\` (50k points, seed 1; noise in h, the mean nearest-neighbour distance):"
    echo
    echo "| cloud | method | points | vertices | triangles | coverage | mean | p95 | components | border loops | valid | s |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
  } >> "$out"
  for cloud in "$work"/cad/*.xyz; do
    name=$(basename "${cloud%.xyz}")
    echo "run_scans.sh: $name" >&2
    mesh=$work/$name.ply
    if t=$(python3 "$ROOT/bench/timed.py" "$FEATLINE" mesh "$cloud" -o "$mesh" -q 2>"$work/err"); then
      row "$("$STATS" "$cloud" "$mesh" --name "$name")" featline "${t%% *}" >> "$out"
    else
      echo "| $name | featline | - | - | - | 0 | - | - | - | - | no: $(head -c 200 "$work/err" | tr '\n|' '  ') | - |" >> "$out"
    fi
  done
fi
{
  echo
  echo "| scan | points | featline's mesh |"
  echo "|---|---|---|"
  for scan in "$ROOT"/data/scans/*; do
    name=$(basename "${scan%.*}")
    [[ -f $ROOT/docs/scans/$name-mesh.png ]] &&
      echo "| $name | ![$name: points](scans/$name-points.png) | ![$name: mesh](scans/$name-mesh.png) |"
  done
} >> "$out"
cat "$out"
if [[ $WRITE == 1 ]]; then
  doc=$ROOT/docs/benchmarks.md
  grep -q '<!-- scans:begin -->' "$doc" || { echo "run_scans.sh: no scans markers in $doc" >&2; exit 1; }
  awk -v table="$out" '
    /<!-- scans:begin -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- scans:end -->/ { skip = 0 }
    !skip { print }' "$doc" > "$doc.tmp"
  mv "$doc.tmp" "$doc"
  echo "run_scans.sh: wrote the table into $doc" >&2
fi
