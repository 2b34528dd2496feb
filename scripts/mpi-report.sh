#!/usr/bin/env bash
# isoray-mpi at 1..8 ranks (oversubscribed on this machine) on a generated
# 512³ field: per rank, its bricks, surface bricks, vertices numbered, seam
# keys, bytes exchanged and times; prints a markdown table
# (docs/performance.md, "MPI"). Needs a Release build in build/ with the
# benchmarks and isoray-mpi.
#
#   scripts/mpi-report.sh [gen:SPEC] [MAX_RANKS]   (default gen:sphere:512, 8)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
spec="${1:-gen:sphere:512}"
max="${2:-8}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=$(build/bench/isoray_write_volume "$spec" "$work/volume.raw")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for ((np = 1; np <= max; ++np)); do
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  mpirun --oversubscribe -np "$np" build/bin/isoray-mpi --in "$work/volume.raw" $flags \
    --iso 0 --out "$work/mesh.ply" --stats-json "$work/stats-$np.json" >/dev/null
  end=$(date +%s.%N)
  echo "$end - $start" | bc > "$work/wall-$np"
done
python3 - "$work" "$max" "$spec" <<'PY'
import json, sys
work, top, spec = sys.argv[1], int(sys.argv[2]), sys.argv[3]
print(f"| ranks | wall s | surface bricks per rank (min–max) | mesh s per rank (max) | seam keys (sum) | bytes exchanged (sum) | bytes gathered by rank 0 |")
print("|---:|---:|---|---:|---:|---:|---:|")
for np in range(1, top + 1):
    s = json.load(open(f"{work}/stats-{np}.json"))
    r = s["per_rank"]
    wall = float(open(f"{work}/wall-{np}").read())
    sb = [x["surface_bricks"] for x in r]
    print(f"| {np} | {wall:.1f} | {min(sb)}–{max(sb)} | {max(x['seconds']['mesh'] for x in r):.2f} | "
          f"{sum(x['seam_keys'] for x in r):,} | {sum(x['bytes_exchanged'] for x in r):,} | "
          f"{r[0]['bytes_gathered']:,} |")
print(f"\n{spec}: {s['bricks']} bricks of {s['brick_cells']}³ cells, {s['surface_bricks']} with surface, {s['vertices']:,} vertices")
PY
