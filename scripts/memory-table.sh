#!/usr/bin/env bash
# Peak RSS of `isoray mesh` (fresh processes, GNU time's "Maximum resident
# set size") against the budget volume bytes + 1.5 × the binary PLY it
# writes + 64 MiB, as a markdown table on stdout, with each run's extract
# time: uniform (the default), adaptive at TOL 0.5 over the whole grid, and
# adaptive by bricks of 64 cells.
#
# Usage: scripts/memory-table.sh [BUILD_DIR] (default build; it must hold
# bin/isoray). Run from anywhere; paths are relative to the repository root.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${1:-build}
data=../shared/data
inputs=("$data/brainsmall.nhdr" "$data/nut.nhdr" gen:sphere:256 gen:gyroid:256)
modes=("" "--adaptive 0.5" "--adaptive 0.5 --brick 64")

echo "| input | mode | extract s | peak RSS (MiB) | volume (MiB) | PLY (MiB) | budget (MiB) | within |"
echo "|---|---|---:|---:|---:|---:|---:|---|"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for in in "${inputs[@]}"; do
  for mode in "${modes[@]}"; do
    # shellcheck disable=SC2086  # $mode is empty or several words
    /usr/bin/time -v "$build/bin/isoray" mesh --in "$in" --out "$tmp/m.ply" \
      --stats-json "$tmp/s.json" $mode > /dev/null 2> "$tmp/time.txt"
    rss_kib=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$tmp/time.txt")
    ply=$(stat -c %s "$tmp/m.ply")
    read -r vol secs < <(python3 -c 'import json, sys
s = json.load(open(sys.argv[1]))
n = {"uint8": 1, "int8": 1, "uint16": 2, "int16": 2, "uint32": 4, "int32": 4,
     "float32": 4, "float64": 8}[s["dtype"]]
print(s["dims"][0] * s["dims"][1] * s["dims"][2] * n, s["seconds"]["extract"])' "$tmp/s.json")
    awk -v name="$(basename "$in")" -v mode="${mode:-uniform}" -v secs="$secs" \
      -v rss="$rss_kib" -v vol="$vol" -v ply="$ply" 'BEGIN {
      mib = 1048576; budget = vol + 1.5 * ply + 64 * mib
      printf "| %s | %s | %.3f | %.1f | %.1f | %.1f | %.1f | %s |\n", name, mode, secs,
        rss * 1024 / mib, vol / mib, ply / mib, budget / mib,
        (rss * 1024 <= budget) ? "yes" : "**no**"
    }'
  done
done
