#!/usr/bin/env bash
# Installs the dependencies, builds facet and runs the main job: scenes/demo.toml, 161 dice
# poured into the study's slice hopper and discharged (outputs in out/demo/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/facet run scenes/demo.toml --out out/demo --replace
