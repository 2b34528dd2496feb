#!/usr/bin/env bash
# Installs isoray's build and test dependencies from Debian 12 packages.
# Idempotent: packages that are already installed are skipped, and apt-get is
# not called at all when nothing is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libopenmesh-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libteem-dev zlib1g-dev
  libcgal-dev libplplot-dev plplot-driver-cairo libtinygltf-dev
  libgdal-dev libnoise-dev libosmesa6-dev libstb-dev
  openmpi-bin libopenmpi-dev
  dpkg-dev
  clang-14 libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
