#!/usr/bin/env bash
# Installs every Debian 12 package facet needs to build, test, render and chart, and clang
# with its sanitizer and libFuzzer runtimes for scripts/fuzz.sh.
# Run as root on a fresh machine: bash scripts/install-deps.sh
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config g++ clang-format
  libbullet-dev libbullet-extras-dev
  libeigen3-dev libqhull-dev
  libassimp-dev
  libosmesa6-dev libpng-dev ffmpeg
  catch2
  libtomlplusplus-dev nlohmann-json3-dev
  python3 python3-matplotlib python3-numpy python3-dev python3-pytest pybind11-dev
  libcli11-dev
  openmpi-bin python3-mpi4py
  paraview python3-paraview xvfb xauth  # python3-paraview also gives python3 VTK (it conflicts with python3-vtk9)
  clang libclang-rt-14-dev libomp-14-dev
  valgrind  # scripts/count_instructions.sh: instruction counts, steady where wall time is not
)
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: must run as root (it calls apt-get)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps.sh: installing ${missing[*]}"
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps.sh: all ${#PACKAGES[@]} packages already installed"
fi
