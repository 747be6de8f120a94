#!/usr/bin/env bash
# Installs the dependencies, builds facet and runs the main job (writes into out/demo).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/facet demo --out out/demo
