#!/usr/bin/env bash
# Builds the release cdylib and packages every shipped model (fmu/<Name>/model.toml) as
# out/fmu/<Name>.fmu, and the FMU tests' model as out/test-fmu/StaticCantilever.fmu.
# The generated modelDescription.xml of each shipped FMU must equal modelDescription/<Name>.xml
# and its variable list docs/variables/<Name>.md (tests/model_description.rs and
# tests/variable_docs.rs check them; BEAMFMU_BLESS=1 here rewrites the kept copies).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== cargo build --release"
cargo build --release --quiet
mkdir -p out/fmu out/test-fmu
for model in fmu/*/model.toml; do
  name=$(basename "$(dirname "$model")")
  if [ -n "${BEAMFMU_BLESS:-}" ]; then
    "${CARGO_TARGET_DIR:-target}/release/beamfmu" export "$model" -o "out/fmu/$name.fmu" --xml "modelDescription/$name.xml"
    mkdir -p docs/variables
    "${CARGO_TARGET_DIR:-target}/release/beamfmu" variables "$model" --out "docs/variables/$name.md"
  else
    "${CARGO_TARGET_DIR:-target}/release/beamfmu" export "$model" -o "out/fmu/$name.fmu"
  fi
done
"${CARGO_TARGET_DIR:-target}/release/beamfmu" export tests/models/fmu_static.toml -o out/test-fmu/StaticCantilever.fmu
