#!/usr/bin/env bash
# The main job: set up (release build, .venv with fmpy), package the shipped FMUs, then
# co-simulate the layered cantilever FMU in fmpy with and without a tip-velocity feedback
# controller and write the plot out/tip_damping.png (also the section properties of the
# paper's four-layer section to out/LayeredCantilever.section.json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/package.sh
mkdir -p out
"${CARGO_TARGET_DIR:-target}/release/beamfmu" section fmu/LayeredCantilever/model.toml --json > out/LayeredCantilever.section.json
echo "wrote out/LayeredCantilever.section.json"
.venv/bin/python scripts/tip_damping.py --plot out/tip_damping.png
