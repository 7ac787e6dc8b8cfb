#!/usr/bin/env bash
# The featline command's contract: exit codes, atomic outputs, the report.
# One part per run, so that each is its own ctest test with its own timeout:
# Usage: test_cli.sh PART FEATLINE TEST_DATA_DIR DATA_DIR JITTERED_CUBE
# PART: errors, extract, triangulate, mesh, enrich or render; JITTERED_CUBE:
# tests/support's generator of a cube cloud (the errors and mesh parts).
set -u
part=$1 featline=$2 tdata=$3 data=$4 cube_gen=${5:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME EXPECTED_CODE ARGS...
  local name=$1 want=$2
  shift 2
  "$featline" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL $name: exit $got, want $want"; cat "$tmp/err"; fail=1
  else
    echo "ok   $name (exit $got) $(head -c 200 "$tmp/err")"
  fi
  # The error contract: a failed run's error is one line "featline: error: ...",
  # its last line on stderr; any other line is the command's own progress or
  # warning ("featline: ..."), never a second line of the error.
  if [ "$want" -ne 0 ]; then
    [ "$(grep -c '^featline: error: ' "$tmp/err")" -eq 1 ] && tail -n 1 "$tmp/err" | grep -q '^featline: error: ' &&
      ! grep -qv '^featline: ' "$tmp/err" || { echo "FAIL $name: the error is not one line 'featline: error: ...'"; fail=1; }
  fi
}
check_one_line() {  # check_one_line NAME EXPECTED_CODE ARGS...: stderr is the error line alone
  check "$@"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || { echo "FAIL $1: stderr has $(wc -l <"$tmp/err") lines, want 1"; fail=1; }
}

part_errors() {
  # Usage errors (2), bad input (3) and failures (1): one line each.
  check_one_line "usage: no subcommand" 2
  check_one_line "usage: unknown subcommand" 2 explode "$data/fandisk.off"
  check_one_line "usage: unknown flag" 2 extract "$data/fandisk.off" --no-such-flag
  check_one_line "usage: bad k" 2 extract "$data/fandisk.off" --k 0
  check_one_line "usage: missing input" 2 mesh -o "$tmp/a.off"
  check_one_line "usage: extra argument" 2 render "$data/fandisk.off" "$data/fandisk.off" -o "$tmp/a.png"
  check_one_line "usage: bad threads" 2 triangulate "$data/fandisk.off" -o "$tmp/a.off" --threads -2
  # A number out of its range names the bound and the value, nothing else.
  check_one_line "usage: negative tuning" 2 extract "$data/fandisk.off" -o "$tmp/a.ply" --branch-rings -1
  grep -q "^featline: error: --branch-rings: must be a number >= 0, got '-1'$" "$tmp/err" ||
    { echo "FAIL: the range error is not 'must be a number >= 0, got ...'"; fail=1; }
  grep -q 'Run with --help' "$tmp/err" && { echo "FAIL: a usage error still points to --help"; fail=1; }
  check_one_line "bad input: missing file" 3 enrich "$tmp/none.ply" -q -o "$tmp/a.ply"
  # A failure (exit 1): memory runs out (address space capped at 90 MB, about
  # twice what the command needs to start, on 240000 points). Not under
  # AddressSanitizer, whose shadow memory needs the address space.
  if ! grep -q __asan_init "$featline"; then
    "$cube_gen" 200 7 >"$tmp/big.xyz"
    (ulimit -v 90000; OMP_NUM_THREADS=1 check_one_line "failure: out of memory" 1 extract "$tmp/big.xyz" -q \
      -o "$tmp/a.ply" --threads 1; exit $fail) || fail=1
    [ -e "$tmp/a.ply" ] && { echo "FAIL: a failed run wrote its output"; fail=1; }
    rm -f "$tmp/big.xyz"
  fi

  # --help and --version print to stdout and exit 0.
  check "help" 0 --help
  grep -q "extract" "$tmp/out" && grep -q "render" "$tmp/out" && [ ! -s "$tmp/err" ] ||
    { echo "FAIL: --help does not list the subcommands on stdout"; fail=1; }
  check "subcommand help" 0 mesh --help
  grep -q -- "--strict" "$tmp/out" && [ ! -s "$tmp/err" ] || { echo "FAIL: mesh --help lacks its options"; fail=1; }
  check "version" 0 --version
  [ "$(cat "$tmp/out")" = "featline 0.1.0" ] && [ ! -s "$tmp/err" ] ||
    { echo "FAIL: --version printed '$(cat "$tmp/out")'"; fail=1; }

  check "missing file" 3 extract "$tmp/none.ply" -o "$tmp/a.ply"
  check "unknown format" 3 extract "$tdata/../cli/test_cli.sh" -o "$tmp/a.ply"
  check "bad token" 3 extract "$tdata/bad_token.xyz" -o "$tmp/a.ply"
  grep -q "bad_token.xyz:[0-9]*:" "$tmp/err" || { echo "FAIL bad token: message lacks path:line"; fail=1; }
  check "too few points" 3 extract "$tdata/cube.off" -o "$tmp/a.ply"
  [ -e "$tmp/a.ply" ] && { echo "FAIL: an output was written after an error"; fail=1; }
  ls "$tmp" | grep -q tmp && { echo "FAIL: a temporary file was left behind"; fail=1; }

  # Non-finite coordinates: rejected, or dropped with a warning and a count.
  printf '0 0 0\nnan 1 2\n' >"$tmp/nan.xyz"
  for i in $(seq 1 40); do echo "$((i % 7)) $((i / 7)) 0.$i"; done >>"$tmp/nan.xyz"
  check "nan rejected" 3 extract "$tmp/nan.xyz" -o "$tmp/n.ply"
  grep -q "nan.xyz:2:" "$tmp/err" || { echo "FAIL: NaN message lacks path:line"; fail=1; }
  check "nan dropped" 0 extract "$tmp/nan.xyz" -o "$tmp/n.ply" --report "$tmp/n.json" --drop-invalid
  grep -q "dropped 1 point" "$tmp/err" || { echo "FAIL: --drop-invalid gave no warning with a count"; fail=1; }
  grep -q '"dropped_invalid": 1' "$tmp/n.json" || { echo "FAIL: report lacks the dropped count"; fail=1; }

  # An existing output survives a failed run untouched.
  echo keep >"$tmp/keep.ply"
  check "failed run keeps old output" 3 extract "$tdata/bad_token.xyz" -o "$tmp/keep.ply"
  [ "$(cat "$tmp/keep.ply")" = keep ] || { echo "FAIL: existing output was replaced"; fail=1; }

  # All outputs or none: a command whose last output cannot be written leaves
  # the earlier ones untouched (new ones unwritten, old ones as they were).
  echo keep >"$tmp/all1.ply"
  check "extract fails on its second output" 3 extract "$data/fandisk.off" -q -o "$tmp/all1.ply" --lines "$tmp/none/x.obj"
  [ "$(cat "$tmp/all1.ply")" = keep ] || { echo "FAIL: extract replaced an output although another failed"; fail=1; }
  check "mesh fails on its report" 3 mesh "$data/fandisk.off" -q -o "$tmp/all2.off" --report "$tmp/none/r.json"
  [ -e "$tmp/all2.off" ] && { echo "FAIL: mesh wrote its mesh although the report failed"; fail=1; }
  check "enrich fails on its report" 3 enrich "$data/fandisk.off" -q -o "$tmp/all3.ply" --report "$tmp/none/r.json"
  [ -e "$tmp/all3.ply" ] && { echo "FAIL: enrich wrote its cloud although the report failed"; fail=1; }
  ls "$tmp" | grep -q '\.tmp\.' && { echo "FAIL: a temporary file was left behind"; fail=1; }
}

part_extract() {
  # A successful run writes all three outputs, deterministically for any thread count.
  check "extract" 0 extract "$data/fandisk.off" -q -o "$tmp/l1.ply" --lines "$tmp/x1.obj" --report "$tmp/r.json" --threads 1
  [ -s "$tmp/out" ] && { echo "FAIL: -q printed to stdout"; fail=1; }
  check "extract 2 threads" 0 extract "$data/fandisk.off" -q -o "$tmp/l2.ply" --lines "$tmp/x2.obj" --threads 2
  cmp -s "$tmp/l1.ply" "$tmp/l2.ply" || { echo "FAIL: labels differ between 1 and 2 threads"; fail=1; }
  cmp -s "$tmp/x1.obj" "$tmp/x2.obj" || { echo "FAIL: lines differ between 1 and 2 threads"; fail=1; }
  for key in '"points": 6475' '"crease_points"' '"junctions"' '"knn graph"' '"total"' '"tau"'; do
    grep -q "$key" "$tmp/r.json" || { echo "FAIL: report lacks $key"; fail=1; }
  done
  check "lines as ply" 0 extract "$data/fandisk.off" -q --lines "$tmp/x.ply" --format off
  head -c 200 "$tmp/x.ply" | grep -q "element edge" || { echo "FAIL: LINES.ply lacks an edge element"; fail=1; }
  check "summary" 0 extract "$data/fandisk.off"
  grep -q "6475 points" "$tmp/out" || { echo "FAIL: no one-line summary"; fail=1; }

  # Recovery: recovered positions and sides in LABELS.ply, splines, options.
  check "recovery outputs" 0 extract "$data/fandisk.off" -q -o "$tmp/rl.ply" --splines "$tmp/s.json" \
    --spline-lines "$tmp/sl.obj" --report "$tmp/rr.json"
  head -c 600 "$tmp/rl.ply" | grep -q "property int side" || { echo "FAIL: LABELS.ply lacks the recovery"; fail=1; }
  grep -q '"control"' "$tmp/s.json" || { echo "FAIL: splines JSON lacks control points"; fail=1; }
  grep -q '^l ' "$tmp/sl.obj" || { echo "FAIL: spline lines lack polylines"; fail=1; }
  for key in '"recovery"' '"wedges"' '"refine_changed"' '"noise"' '"regime"' '"splines"'; do
    grep -q "$key" "$tmp/rr.json" || { echo "FAIL: report lacks $key"; fail=1; }
  done
  check "no recovery" 0 extract "$data/fandisk.off" -q -o "$tmp/nr.ply" --no-recover
  head -c 600 "$tmp/nr.ply" | grep -q "property int side" && { echo "FAIL: --no-recover still wrote sides"; fail=1; }
  check "splines need recovery" 2 extract "$data/fandisk.off" -q --no-recover --splines "$tmp/t.json"
  [ -e "$tmp/t.json" ] && { echo "FAIL: splines written without recovery"; fail=1; }
  check "no auto" 0 extract "$data/fandisk.off" -q --report "$tmp/na.json" --no-auto --rings 3
  grep -q '"regime": "fixed (--no-auto)"' "$tmp/na.json" || { echo "FAIL: --no-auto not in the report"; fail=1; }
  grep -A2 '"parameters"' "$tmp/na.json" | grep -q '"rings": 3' || { echo "FAIL: --rings 3 not used"; fail=1; }
  check "no curved" 0 extract "$data/fandisk.off" -q --no-curved --report "$tmp/nc.json"
  grep -q '"curved": false' "$tmp/nc.json" || { echo "FAIL: report does not show --no-curved"; fail=1; }
  for key in corners_split corners_passing corners_spurs corners_grown corners_widest wedges_widest widest_rings wedges_beside_junctions wedges_restarted; do
    grep -q "\"$key\"" "$tmp/rr.json" || { echo "FAIL: report lacks $key"; fail=1; }
  done
  check "widest rings" 0 extract "$data/fandisk.off" -q --widest-rings 10 --report "$tmp/wr.json"
  grep -A12 '"parameters"' "$tmp/wr.json" | grep -q '"widest_rings": 10' || { echo "FAIL: --widest-rings 10 not used"; fail=1; }
  check "usage: bad widest rings" 2 extract "$data/fandisk.off" --widest-rings 30
  check "no split junctions" 0 extract "$data/fandisk.off" -q --no-split-junctions --report "$tmp/ns.json"
  grep -q '"split_junctions": false' "$tmp/ns.json" || { echo "FAIL: report does not show --no-split-junctions"; fail=1; }
  check "no junction wedges" 0 extract "$data/fandisk.off" -q --no-junction-wedges --report "$tmp/nj.json"
  grep -q '"junction_wedges": false' "$tmp/nj.json" || { echo "FAIL: report does not show --no-junction-wedges"; fail=1; }
  grep -q '"wedges_beside_junctions": 0,' "$tmp/nj.json" || { echo "FAIL: --no-junction-wedges still fitted them"; fail=1; }
  check "no wedge restarts" 0 extract "$data/fandisk.off" -q --no-wedge-restarts --keep-spurs --report "$tmp/nw.json"
  grep -q '"wedge_restarts": false' "$tmp/nw.json" || { echo "FAIL: report does not show --no-wedge-restarts"; fail=1; }
  grep -q '"drop_spurs": false' "$tmp/nw.json" || { echo "FAIL: report does not show --keep-spurs"; fail=1; }
  grep -q '"wedges_restarted": 0,' "$tmp/nw.json" || { echo "FAIL: --no-wedge-restarts still restarted fits"; fail=1; }
  grep -q '"corners_spurs": 0,' "$tmp/nw.json" || { echo "FAIL: --keep-spurs still left spurs out"; fail=1; }
  check "refine none" 0 extract "$data/fandisk.off" -q -o "$tmp/rn.ply" --refine none
  check "usage: bad refine" 2 extract "$data/fandisk.off" --refine lbfgs
  check "recovery 2 threads" 0 extract "$data/fandisk.off" -q -o "$tmp/rl2.ply" --threads 2
  check "recovery 1 thread" 0 extract "$data/fandisk.off" -q -o "$tmp/rl1.ply" --threads 1
  cmp -s "$tmp/rl1.ply" "$tmp/rl2.ply" || { echo "FAIL: recovered labels differ between 1 and 2 threads"; fail=1; }

  # The Delaunay-filtered graph (issue 4).
  check "extract delaunay" 0 extract "$data/fandisk.off" -q -o "$tmp/d1.ply" --graph delaunay --report "$tmp/d.json" --threads 1
  grep -q '"graph": "delaunay"' "$tmp/d.json" || { echo "FAIL: report does not name the delaunay graph"; fail=1; }
  check "extract delaunay 2 threads" 0 extract "$data/fandisk.off" -q -o "$tmp/d2.ply" --graph delaunay --threads 2
  cmp -s "$tmp/d1.ply" "$tmp/d2.ply" || { echo "FAIL: delaunay labels differ between 1 and 2 threads"; fail=1; }
  check "usage: bad graph" 2 extract "$data/fandisk.off" --graph voronoi

  # Repeated runs give the same bytes (2 threads, as the first runs above).
  check "extract again" 0 extract "$data/fandisk.off" -q -o "$tmp/l2b.ply" --lines "$tmp/x2b.obj" --threads 2
  cmp -s "$tmp/l2.ply" "$tmp/l2b.ply" && cmp -s "$tmp/x2.obj" "$tmp/x2b.obj" ||
    { echo "FAIL: extract differs between two runs"; fail=1; }
}

part_triangulate() {
  check "triangulate" 0 triangulate "$data/fandisk.off" -o "$tmp/t.off"
  grep -q "Gabriel triangles" "$tmp/out" || { echo "FAIL: triangulate prints no summary"; fail=1; }
  head -n 1 "$tmp/t.off" | grep -q OFF || { echo "FAIL: triangulate wrote no OFF file"; fail=1; }
  for ext in ply obj stl; do
    check "triangulate $ext" 0 triangulate "$data/fandisk.off" -q -o "$tmp/t.$ext"
    [ -s "$tmp/t.$ext" ] || { echo "FAIL: triangulate wrote no $ext file"; fail=1; }
  done
  check "usage: triangulate without -o" 2 triangulate "$data/fandisk.off"
  check "usage: triangulate bad factor" 2 triangulate "$data/fandisk.off" -o "$tmp/u.off" --long-edge-factor -1
  echo keep >"$tmp/tk.off"
  check "triangulate bad input keeps old output" 3 triangulate "$tdata/bad_token.xyz" -o "$tmp/tk.off"
  [ "$(cat "$tmp/tk.off")" = keep ] || { echo "FAIL: a failed triangulate replaced the output"; fail=1; }
  printf '0 0 0\n1 0 0\n0 1 0\n' >"$tmp/three.xyz"
  check "triangulate too few points" 3 triangulate "$tmp/three.xyz" -o "$tmp/v.off"
  [ ! -e "$tmp/v.off" ] || { echo "FAIL: a failed triangulate wrote an output"; fail=1; }
}

part_mesh() {
  # featline mesh (Sec. 5.1). The mesher is work in progress: only the --strict
  # case on the cube below relies on a valid mesh.
  check "mesh" 0 mesh "$data/fandisk.off" -o "$tmp/m.off"
  head -n 1 "$tmp/m.off" | grep -q OFF || { echo "FAIL: mesh wrote no OFF file"; fail=1; }
  grep -q "^wrote $tmp/m.off" "$tmp/out" || { echo "FAIL: mesh does not say what it wrote"; fail=1; }
  grep -q "6475 points, .* vertices, .* triangles, .* feature edges (.* crease, .* border), .* border loops, euler" \
    "$tmp/out" || { echo "FAIL: mesh prints no summary"; fail=1; }
  for ext in ply obj stl; do
    check "mesh $ext" 0 mesh "$data/fandisk.off" -q -o "$tmp/m.$ext"
    [ -s "$tmp/m.$ext" ] || { echo "FAIL: mesh wrote no $ext file"; fail=1; }
    [ -s "$tmp/out" ] && { echo "FAIL: mesh -q printed to stdout"; fail=1; }
    [ "$(grep -c . "$tmp/err")" -le 1 ] || { echo "FAIL: mesh -q printed more than one warning line"; fail=1; }
  done
  check "mesh features and report" 0 mesh "$data/fandisk.off" -q -o "$tmp/mf.off" --features "$tmp/mf.ply" \
    --report "$tmp/mr.json"
  head -n 12 "$tmp/mf.ply" | grep -q "element edge" || { echo "FAIL: mesh FEATURES.ply lacks an edge element"; fail=1; }
  for key in '"triangles"' '"points": 6475' '"crease_edges"' '"border_loops"' '"euler"' '"problems"' '"outward"' \
    '"extract"' '"mesh"'; do
    grep -q "$key" "$tmp/mr.json" || { echo "FAIL: mesh report lacks $key"; fail=1; }
  done
  # No surface (points on a line): exit 1, one line, nothing written.
  awk 'BEGIN { for (i = 0; i < 200; ++i) printf "%.3f 0 0\n", i * 0.01 }' >"$tmp/line.xyz"
  check_one_line "mesh: no surface" 1 mesh "$tmp/line.xyz" -q -o "$tmp/me.off" --report "$tmp/me.json"
  grep -q "line.xyz: no mesh: the front made no triangle from the 200 points" "$tmp/err" ||
    { echo "FAIL: an empty mesh does not say why"; fail=1; }
  ls "$tmp" | grep -q '^me\.' && { echo "FAIL: an empty mesh wrote an output"; fail=1; }
  check "usage: mesh without -o" 2 mesh "$data/fandisk.off"
  check "usage: mesh bad edge" 2 mesh "$data/fandisk.off" -o "$tmp/mu.off" --edge -1
  check "usage: mesh min above max" 2 mesh "$data/fandisk.off" -o "$tmp/mu.off" --min-edge 3 --max-edge 2
  check "usage: mesh bad relax" 2 mesh "$data/fandisk.off" -o "$tmp/mu.off" --relax -1
  check "usage: mesh bad gradation" 2 mesh "$data/fandisk.off" -o "$tmp/mu.off" --gradation 1
  check "usage: mesh unknown extension" 2 mesh "$data/fandisk.off" -o "$tmp/mu.xyz"
  check "usage: mesh features not ply" 2 mesh "$data/fandisk.off" -o "$tmp/mu.off" --features "$tmp/mu.obj"
  ls "$tmp" | grep -q '^mu\.' && { echo "FAIL: a mesh usage error wrote an output"; fail=1; }
  echo keep >"$tmp/mk.off"
  check "mesh bad input keeps old output" 3 mesh "$tdata/bad_token.xyz" -o "$tmp/mk.off"
  [ "$(cat "$tmp/mk.off")" = keep ] || { echo "FAIL: a failed mesh replaced the output"; fail=1; }
  check "mesh 1 thread" 0 mesh "$data/fandisk.off" -q -o "$tmp/m1.ply" --features "$tmp/mf1.ply" --threads 1
  check "mesh 2 threads" 0 mesh "$data/fandisk.off" -q -o "$tmp/m2.ply" --features "$tmp/mf2.ply" --threads 2
  cmp -s "$tmp/m1.ply" "$tmp/m2.ply" || { echo "FAIL: meshes differ between 1 and 2 threads"; fail=1; }
  cmp -s "$tmp/mf1.ply" "$tmp/mf2.ply" || { echo "FAIL: mesh features differ between 1 and 2 threads"; fail=1; }
  check "mesh no features" 0 mesh "$data/fandisk.off" -o "$tmp/mn.off" --no-features
  grep -q " 0 feature edges" "$tmp/out" || { echo "FAIL: --no-features kept feature edges"; fail=1; }

  # A cube sampled on a jittered 32 x 32 grid per face (6144 points) meshes
  # cleanly: --strict passes and every edge of the OFF has two triangles.
  "$cube_gen" 32 7 >"$tmp/cube.xyz"
  [ "$(wc -l <"$tmp/cube.xyz")" -eq 6144 ] || { echo "FAIL: jittered_cube wrote no 6144 points"; fail=1; }
  check "mesh cube strict" 0 mesh "$tmp/cube.xyz" -o "$tmp/cube.off" --strict
  [ -s "$tmp/err" ] && { echo "FAIL: the cube mesh has warnings"; fail=1; }
  awk 'NR == 2 { nv = $1 } NR > 2 + nv && NF >= 4 {
      for (i = 0; i < 3; i++) { a = $(2 + i); b = $(2 + (i + 1) % 3); c[a < b ? a " " b : b " " a]++ } }
    END { for (e in c) { n++; if (c[e] != 2) bad++ }; exit (n == 0 || bad > 0) }' "$tmp/cube.off" ||
    { echo "FAIL: the cube mesh is not closed"; fail=1; }
  grep -q " 0 border loops, euler 2," "$tmp/out" || { echo "FAIL: the cube mesh is no closed sphere"; fail=1; }

  # Normal columns of zeros are placeholders: a warning, and the normals are
  # estimated (the same mesh as from the bare points).
  awk '{ print $1, $2, $3, 0, 0, 0 }' "$tmp/cube.xyz" >"$tmp/cube0.xyz"
  check "mesh zero normals" 0 mesh "$tmp/cube0.xyz" -o "$tmp/cube0.off"
  grep -q "^featline: warning: .*cube0.xyz: some normals are zero or not finite; all are estimated$" "$tmp/err" ||
    { echo "FAIL: zero normals give no warning"; fail=1; }
  cmp -s "$tmp/cube.off" "$tmp/cube0.off" || { echo "FAIL: zero normals change the mesh"; fail=1; }

  # Repeated runs give the same bytes.
  check "mesh again" 0 mesh "$data/fandisk.off" -q -o "$tmp/m2b.ply" --features "$tmp/mf2b.ply" --threads 2
  cmp -s "$tmp/m2.ply" "$tmp/m2b.ply" && cmp -s "$tmp/mf2.ply" "$tmp/mf2b.ply" ||
    { echo "FAIL: mesh differs between two runs"; fail=1; }
}

part_enrich() {
  # featline enrich (Sec. 5.2): the input points first, then the new ones.
  check "enrich" 0 enrich "$data/fandisk_points.ply" -o "$tmp/e.ply" --report "$tmp/e.json"
  head -c 400 "$tmp/e.ply" | grep -q "property uchar added" || { echo "FAIL: ENRICHED.ply lacks added"; fail=1; }
  grep -q "^wrote $tmp/e.ply" "$tmp/out" || { echo "FAIL: enrich does not say what it wrote"; fail=1; }
  for key in '"line_points"' '"crease_plane_points"' '"corner_plane_points"' '"spacing"' '"enrich"'; do
    grep -q "$key" "$tmp/e.json" || { echo "FAIL: enrich report lacks $key"; fail=1; }
  done
  n_in=$(head -c 600 "$data/fandisk_points.ply" | awk '/^element vertex/ { print $3; exit }')
  n_out=$(head -c 400 "$tmp/e.ply" | awk '/^element vertex/ { print $3; exit }')
  added=$(awk -F': ' '/"added"/ { gsub(/,/, "", $2); print $2; exit }' "$tmp/e.json")
  [ "$n_out" -eq $((n_in + added)) ] && [ "$added" -gt 0 ] ||
    { echo "FAIL: ENRICHED.ply has $n_out points, want $n_in + $added"; fail=1; }
  check "enrich snap quiet" 0 enrich "$data/fandisk_points.ply" -q --snap -o "$tmp/es.ply"
  [ -s "$tmp/out" ] || [ -s "$tmp/err" ] && { echo "FAIL: enrich -q printed"; fail=1; }
  check "triangulate enriched" 0 triangulate "$tmp/e.ply" -q -o "$tmp/et.off"
  check "enrich 1 thread" 0 enrich "$data/fandisk_points.ply" -q --snap -o "$tmp/e1.ply" --threads 1
  check "enrich 2 threads" 0 enrich "$data/fandisk_points.ply" -q --snap -o "$tmp/e2.ply" --threads 2
  cmp -s "$tmp/e1.ply" "$tmp/e2.ply" || { echo "FAIL: enriched clouds differ between 1 and 2 threads"; fail=1; }
  check "usage: enrich not ply" 2 enrich "$data/fandisk_points.ply" -o "$tmp/eu.xyz"
  check "usage: enrich band below spacing" 2 enrich "$data/fandisk_points.ply" -o "$tmp/eu.ply" --band 0.2
  check "usage: enrich bad spacing" 2 enrich "$data/fandisk_points.ply" -o "$tmp/eu.ply" --line-spacing 0
  ls "$tmp" | grep -q '^eu\.' && { echo "FAIL: an enrich usage error wrote an output"; fail=1; }
  echo keep >"$tmp/ek.ply"
  check "enrich bad input keeps old output" 3 enrich "$tdata/bad_token.xyz" -o "$tmp/ek.ply"
  [ "$(cat "$tmp/ek.ply")" = keep ] || { echo "FAIL: a failed enrich replaced the output"; fail=1; }

  # Repeated runs give the same bytes.
  check "enrich again" 0 enrich "$data/fandisk_points.ply" -q --snap -o "$tmp/e2b.ply" --threads 2
  cmp -s "$tmp/e2.ply" "$tmp/e2b.ply" || { echo "FAIL: enrich differs between two runs"; fail=1; }
}

part_render() {
  # featline render (Fig. 1): a PNG picture; usage and input errors write nothing.
  check "render" 0 render "$data/fandisk.off" -o "$tmp/v.png" --size 320x240 --threads 1
  printf '\x89PNG\r\n\x1a\n' >"$tmp/png_signature"
  cmp -s -n 8 "$tmp/v.png" "$tmp/png_signature" || { echo "FAIL: render wrote no PNG"; fail=1; }
  [ "$(od -An -tu1 -j16 -N8 "$tmp/v.png" | tr -s ' ')" = " 0 0 1 64 0 0 0 240" ] ||
    { echo "FAIL: the PNG is not 320x240"; fail=1; }
  grep -q "^wrote $tmp/v.png" "$tmp/out" || { echo "FAIL: render does not say what it wrote"; fail=1; }
  grep -q "6475 points; drew .* crease lines, 0 border lines and .* junctions; view iso, 320x240" "$tmp/out" ||
    { echo "FAIL: render prints no summary"; fail=1; }
  check "render 2 threads" 0 render "$data/fandisk.off" -q -o "$tmp/v2.png" --size 320x240 --threads 2
  cmp -s "$tmp/v.png" "$tmp/v2.png" || { echo "FAIL: pictures differ between 1 and 2 threads"; fail=1; }
  [ -s "$tmp/out" ] && { echo "FAIL: render -q printed to stdout"; fail=1; }
  check "render options" 0 render "$data/fandisk.off" -q -o "$tmp/v3.png" --size 200x100 --view 30/20 --splat 1.5 \
    --line-width 3
  cmp -s -n 8 "$tmp/v3.png" "$tmp/png_signature" || { echo "FAIL: render with options wrote no PNG"; fail=1; }
  check "render mesh" 0 render "$data/fandisk.off" -q -o "$tmp/vm.png" --mesh "$data/fandisk.off" --view front \
    --size 200x150
  cmp -s -n 8 "$tmp/vm.png" "$tmp/png_signature" || { echo "FAIL: render --mesh wrote no PNG"; fail=1; }
  check "render no features" 0 render "$data/fandisk.off" -q -o "$tmp/vn.png" --no-features --size 200x150
  check "usage: render bad size" 2 render "$data/fandisk.off" -o "$tmp/vs.png" --size 12x
  grep -q "size" "$tmp/err" || { echo "FAIL: a bad --size is not named"; fail=1; }
  check "usage: render zero size" 2 render "$data/fandisk.off" -o "$tmp/vs.png" --size 0x100
  check "usage: render bad view" 2 render "$data/fandisk.off" -o "$tmp/vs.png" --view sideways
  check "usage: render not png" 2 render "$data/fandisk.off" -o "$tmp/vs.jpg"
  check "usage: render bad splat" 2 render "$data/fandisk.off" -o "$tmp/vs.png" --splat 0
  check "render missing mesh" 3 render "$data/fandisk.off" -o "$tmp/vs.png" --mesh "$tmp/none.off"
  check "render missing input" 3 render "$tmp/none.ply" -o "$tmp/vs.png"
  check "render too few points" 3 render "$tdata/cube.off" -o "$tmp/vs.png"
  ls "$tmp" | grep -q '^vs\.' && { echo "FAIL: a failed render wrote a picture"; fail=1; }
  echo keep >"$tmp/vk.png"
  check "render bad input keeps old output" 3 render "$tdata/bad_token.xyz" -o "$tmp/vk.png"
  [ "$(cat "$tmp/vk.png")" = keep ] || { echo "FAIL: a failed render replaced the picture"; fail=1; }
  ls "$tmp" | grep -q '\.tmp\.' && { echo "FAIL: render left a temporary file"; fail=1; }
}

case $part in
  errors | extract | triangulate | mesh | enrich | render) "part_$part" ;;
  *) echo "test_cli.sh: unknown part '$part'" >&2; exit 2 ;;
esac
[ $fail -eq 0 ] && echo "cli $part: all checks passed"
exit $fail
