#!/usr/bin/env bash
# Plain (--allow-crossings) against embedded adaptive meshes, as a user
# would run them: `isoray mesh --adaptive TOL` then `isoray score`, printing
# a Markdown row per mesh (triangles, crossing pairs, % of smallest angles
# under 10°, mean smallest angle, extraction seconds, topology).
# Usage: scripts/compare-adaptive-embedded.sh   (env: B = the isoray
# binary, D = the data folder, SPECS = "name file iso" lines, TOLS, and
# EXTRA = more options for every mesh, e.g. "--placement diagonal")
# The table in docs/self-intersections.md ("Adaptive meshes") is its output.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
B=${B:-$here/build/bin/isoray}
D=${D:-$here/../shared/data}
T=$(mktemp -d)
printf "| volume | tol | mode | triangles | pairs | < 10° | mean min ∠ | extract s |\n"
run() {
  local name=$1 in=$2 iso=$3 tol=$4 mode=$5 extra="${EXTRA:-}"
  [ "$mode" = plain ] && extra="$extra --allow-crossings"
  "$B" mesh --in "$in" --iso "$iso" --adaptive "$tol" $extra --out "$T/m.ply" --stats-json "$T/m.json" > /dev/null 2>&1
  "$B" score "$T/m.ply" --json "$T/s.json" > /dev/null 2>&1
  python3 - "$T" "$name" "$tol" "$mode" <<'PY'
import json, sys
t, name, tol, mode = sys.argv[1:]
m = json.load(open(t + "/m.json")); s = json.load(open(t + "/s.json"))["quality"]
print(f"| {name} | {tol} | {mode} | {s['shape']['triangles']:,} | {s['self_intersections']['intersecting_face_pairs']:,} | "
      f"{s['shape']['percent_min_angle_below_10']:.2f} % | {s['shape']['min_angle_deg']['mean']:.2f}° | {m['extract_seconds']:.3f} | "
      f"χ {s['topology']['euler_characteristic']} c {s['topology']['components']} closed {s['topology']['is_closed']} manifold {s['topology']['is_oriented_two_manifold']} nm {s['topology']['non_manifold_edges']}+{s['topology']['non_manifold_vertices']} zero {s['topology']['zero_area_faces']} |")
PY
}
SPECS=${SPECS:-"nut $D/nut.nhdr 127.5
brainsmall $D/brainsmall.nhdr 30.5
brainsmall-ties $D/brainsmall.nhdr 30
heart $D/heart.nhdr 100.5"}
TOLS=${TOLS:-"0.25 0.5 1 2"}
while read -r name in iso; do
  for tol in $TOLS; do
    for mode in plain embedded; do run "$name" "$in" "$iso" "$tol" "$mode"; done
  done
done <<< "$SPECS"
rm -rf "$T"
