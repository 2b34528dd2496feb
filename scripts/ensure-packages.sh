#!/usr/bin/env bash
# Installs the named Debian packages that are missing (as root, or through
# sudo); does nothing, and calls no apt-get, when all are installed.
# Usage: scripts/ensure-packages.sh WHO PACKAGE... (WHO names the caller in
# the message).
set -euo pipefail

who=$1
shift
missing=()
for p in "$@"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} > 0)); then
  echo "$who: installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
