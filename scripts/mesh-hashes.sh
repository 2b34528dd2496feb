#!/usr/bin/env bash
# Refactoring guard: prints a hash of every mesh the library suite makes
# (isoray_mesh_hashes) and of every file, exit code and message the CLI
# suite below gives. Run at two commits and diff the outputs; a change
# meant to keep output must give no diff.
#   scripts/mesh-hashes.sh build > before.txt
set -uo pipefail
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
cli="$build/bin/isoray"
"$build/bench/isoray_mesh_hashes"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
nut="$root/../shared/data/nut.nhdr"
run() {  # run LABEL ARGS...: the exit code, stdout/stderr without timings, files
  local label=$1; shift
  rm -rf "$tmp"/out*
  "$cli" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  echo "cli | $label | rc=$rc | stderr: $(sed -E -e 's/[0-9.]+ (s|ms)\b/T/g' -e "s|$tmp|TMP|g" "$tmp/stderr" | tr '\n' ' ')"
  echo "cli | $label | stdout $(grep -viE "seconds|time|[0-9] ?m?s\b" "$tmp/stdout" | sed "s|$tmp|TMP|g" | sha256sum | cut -c1-16)"
  for f in "$tmp"/out*; do
    [ -f "$f" ] && echo "cli | $label | $(basename "$f") $(sha256sum <"$f" | cut -c1-16)"
  done
}
run default-ply mesh --in "$root/data/nut.nhdr" --out "$tmp/out.ply"
run obj-diag mesh --in "$nut" --placement diagonal --out "$tmp/out.obj"
run off-quads mesh --in gen:gyroid:40 --faces quads --out "$tmp/out.off"
run stl-closed mesh --in gen:torus:40 --close-boundary --out "$tmp/out.stl"
run ascii-float mesh --in gen:sphere:24 --ascii --float --out "$tmp/out.ply"
run plain mesh --in "$nut" --allow-crossings --out "$tmp/out.ply"
run mc mesh --in "$nut" --method mc --out "$tmp/out.ply"
run adaptive mesh --in "$nut" --adaptive 1 --out "$tmp/out.ply"
run adaptive-quads mesh --in gen:marschner-lobb:41 --adaptive 0.5 --faces quads --close-boundary --out "$tmp/out.ply"
run ties mesh --in gen:random:16:seed=3:levels=4 --iso 0.5 --out "$tmp/out.ply"
run empty mesh --in gen:sphere:16 --iso 1e9 --out "$tmp/out.ply"
run bad-method mesh --in gen:sphere:16 --method nope --out "$tmp/out.ply"
run bad-file mesh --in /nonexistent.nhdr --out "$tmp/out.ply"
run bad-ext mesh --in gen:sphere:16 --out "$tmp/out.xyz"
run mc-quads mesh --in gen:sphere:16 --method mc --faces quads --out "$tmp/out.ply"
run bad-tol mesh --in gen:sphere:16 --adaptive -1 --out "$tmp/out.ply"
run info info --in "$nut"
run cells cells
"$cli" mesh --in "$nut" --out "$tmp/m.ply" >/dev/null 2>&1
run score score "$tmp/m.ply" --in "$nut" --no-self-intersections
