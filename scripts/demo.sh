#!/usr/bin/env bash
# The main job: set up, then analyse the shipped example's cross-section (the paper's
# four-layer section) and write its properties to out/LayeredCantilever.section.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
./target/release/beamfmu section fmu/LayeredCantilever/model.toml
./target/release/beamfmu section fmu/LayeredCantilever/model.toml --json > out/LayeredCantilever.section.json
echo "wrote out/LayeredCantilever.section.json"
