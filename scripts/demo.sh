#!/usr/bin/env bash
# The main job: set up (release build, .venv with fmpy), package the shipped FMUs, then
# co-simulate the layered cantilever FMU in fmpy with and without a tip-velocity feedback
# controller and write the plot out/tip_damping.png (also the section properties of the
# paper's four-layer section to out/LayeredCantilever.section.json, a ParaView series of the
# cantilever to out/vtk/LayeredCantilever.pvd and a drawing of its section to out/section.svg).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/package.sh
mkdir -p out
"${CARGO_TARGET_DIR:-target}/release/beamfmu" section fmu/LayeredCantilever/model.toml --json > out/LayeredCantilever.section.json
echo "wrote out/LayeredCantilever.section.json"
# pictures: a ParaView series of the cantilever's first 20 ms, its section with γ13 under N3
rm -rf out/vtk
"${CARGO_TARGET_DIR:-target}/release/beamfmu" simulate fmu/LayeredCantilever/model.toml --t-end 0.02 --interval 5e-4 --out out/cantilever.csv --vtk out/vtk
"${CARGO_TARGET_DIR:-target}/release/beamfmu" section fmu/LayeredCantilever/model.toml --plot out/section.svg --field gamma13:N3
.venv/bin/python scripts/tip_damping.py --plot out/tip_damping.png
