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
packages=(libvtk9-dev libopenvdb-dev libboost-iostreams-dev)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} > 0)); then
  echo "bench-peers: installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build-peers -DCMAKE_BUILD_TYPE=Release -DISORAY_BUILD_TESTS=OFF
cmake --build build-peers -j2 --target isoray_peers

data=../shared/data
build-peers/bench/peers/isoray_peers \
  "$data/brainsmall.nhdr" "$data/nut.nhdr" gen:sphere:256 gen:gyroid:256 \
  | tee build-peers/peers.md
