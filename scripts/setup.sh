#!/usr/bin/env bash
# setup.sh — everything a fresh Debian 12 machine needs: installs the
# packages (as root, or through sudo) and builds the Release tree in build/.
# Safe to run again; the install step is skipped when nothing is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libcli11-dev libgtest-dev nlohmann-json3-dev
  coinor-libclp-dev libsuitesparse-dev libamplsolver-dev
  coinor-libipopt-dev gnuplot-nox
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)"
