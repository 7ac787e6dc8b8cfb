#!/usr/bin/env bash
# Writes featline's outputs on a fixed set of clouds and prints their md5
# sums, so that a change meant to leave behaviour alone (a restructuring)
# can be checked byte for byte against the commit before it.
#
#   bench/golden.sh BUILD_DIR OUT_DIR
#
# BUILD_DIR holds tools/featline and bench/sample_mesh (configure with
# FEATLINE_BUILD_BENCH=ON, or build the target sample_mesh). The clouds:
# fandisk at 50k points clean and with noise 0.5, the cube at 30k points with
# noise 0.3, and the cube without its top face (an open box) at 30k points.
# Per cloud: LABELS.ply, LINES.obj, SPLINES.json, REPORT.json without its
# times, the mesh of `featline mesh` and the picture of `featline render`.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: bench/golden.sh BUILD_DIR OUT_DIR" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
out=$2
featline=$build/tools/featline
sample=$build/bench/sample_mesh
mkdir -p "$out"

cp "$root/tests/data/cube.off" "$out/cube.off"
# The unit cube without its top face (z = 1).
grep -v '^4 4 5 6 7$' "$root/tests/data/cube.off" | sed 's/^8 6 12$/8 5 10/' >"$out/open_box.off"

"$sample" "$root/data/fandisk.off" 50000 1 "$out/fandisk.ply"
"$sample" "$root/data/fandisk.off" 50000 2 "$out/fandisk_noisy.ply" --noise 0.5
"$sample" "$out/cube.off" 30000 3 "$out/cube.ply" --noise 0.3
"$sample" "$out/open_box.off" 30000 4 "$out/open_box.ply"

for name in fandisk fandisk_noisy cube open_box; do
  in=$out/$name.ply
  "$featline" extract -q "$in" -o "$out/$name.labels.ply" --lines "$out/$name.lines.obj" \
    --splines "$out/$name.splines.json" --report "$out/$name.report.json" --threads 2
  # Times differ from run to run: the time_ms object goes, and so does the
  # input's path.
  awk '/"time_ms": \{/ {skip = 1} !skip && !/^  "input": / {print} skip && /^  \}/ {skip = 0}' \
    "$out/$name.report.json" >"$out/$name.report.notime.json"
  "$featline" mesh -q "$in" -o "$out/$name.mesh.ply" --threads 2
  "$featline" render -q "$in" -o "$out/$name.png" --view iso --size 640x480 --threads 2
done
cd "$out"
md5sum ./*.labels.ply ./*.lines.obj ./*.splines.json ./*.report.notime.json ./*.mesh.ply ./*.png
