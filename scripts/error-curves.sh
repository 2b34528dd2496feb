#!/usr/bin/env bash
# Triangles against two-sided p99 error for isoray's adaptive mesher and
# OpenVDB's volumeToMesh (bench/peers/error_curves.cpp), on the analytic
# fields and the real volumes of the comparison: writes the tables to
# docs/error-curves.md and one PNG per input to docs/error-curves/.
#
# Installs OpenVDB from Debian packages when missing (large and optional,
# so scripts/install-deps.sh leaves it out), configures a Release build in
# build-peers (or $BUILD, when set, configured as it is) and builds only
# isoray_error_curves, with 2 jobs.
# Run from anywhere; paths are relative to the repository root.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/ensure-packages.sh error-curves libopenvdb-dev libboost-iostreams-dev

build=${BUILD:-build-peers}
if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DISORAY_BUILD_TESTS=OFF > /dev/null
fi
cmake --build "$build" -j2 --target isoray_error_curves

data=../shared/data
inputs=(gen:sphere:128 gen:torus:128 gen:gyroid:128 "$data/nut.nhdr" "$data/brainsmall.nhdr"
        "$data/em_1c3w.nhdr")
mkdir -p docs/error-curves
{
  echo "<!-- Written by scripts/error-curves.sh on $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD); do not edit. -->"
  "$build/bench/peers/isoray_error_curves" --out docs/error-curves "${inputs[@]}"
} > docs/error-curves.md.tmp
mv docs/error-curves.md.tmp docs/error-curves.md
echo "error-curves: wrote docs/error-curves.md and docs/error-curves/*.png" >&2
