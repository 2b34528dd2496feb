#!/usr/bin/env bash
# Times isoray's extractors against VTK Flying Edges and OpenVDB
# volumeToMesh (bench/peers/peers_bench.cpp) and writes the markdown table to
# build-peers/peers.md and stdout.
#
# Installs the peers from Debian packages when missing (they are large and
# optional, so scripts/install-deps.sh leaves them out), configures a Release
# build in build-peers and builds only isoray_peers, with 2 jobs.
# Run from anywhere; paths are relative to the repository root.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

# libboost-iostreams-dev: OpenVDB's CMake module requires Boost iostreams,
# which libopenvdb-dev does not pull in.
scripts/ensure-packages.sh bench-peers libvtk9-dev libopenvdb-dev libboost-iostreams-dev time python3

cmake -S . -B build-peers -DCMAKE_BUILD_TYPE=Release -DISORAY_BUILD_TESTS=OFF
cmake --build build-peers -j2 --target isoray_peers isoray

data=../shared/data
inputs=("$data/brainsmall.nhdr" "$data/nut.nhdr" gen:sphere:256 gen:gyroid:256)
# One process per input: Flying Edges' 2-thread time on gyroid 256³ was
# 172 ms after the other inputs had run in the same process and 60 ms in a
# process of its own (its output buffers land on fresh or on reused heap),
# so no input's figures depend on what ran before it. The first run prints
# the header and table, later ones add their rows.
for ((n = 0; n < ${#inputs[@]}; ++n)); do
  if ((n == 0)); then
    build-peers/bench/peers/isoray_peers "${inputs[n]}"
  else
    build-peers/bench/peers/isoray_peers "${inputs[n]}" |
      awk '/^\| / && !/^\| input / && !/^\|---/'
  fi
done | tee build-peers/peers.md

# Peak RSS of the CLI against its budget (scripts/memory-table.sh).
{
  echo
  scripts/memory-table.sh build-peers
} | tee -a build-peers/peers.md
