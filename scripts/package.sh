#!/usr/bin/env bash
# Builds the command-line tool and the FMU library, and packages every shipped model
# (fmu/<Name>/model.toml) as out/fmu/<Name>.fmu, and the FMU tests' model as
# out/test-fmu/StaticCantilever.fmu and out/test-fmu/SlewingBeam.fmu.
# The FMU library is built without the tool's feature `cli` (exporter, pictures and their
# crates) in its own target directory, and packaged stripped (objcopy --strip-unneeded: the
# debug information and the local symbols; the exported fmi2 symbols stay), the debug part
# kept beside it for crash reports: out/lib/libbeamfmu.so (packaged) and
# out/lib/libbeamfmu.so.debug (gdb finds it through the library's .gnu_debuglink).
# The generated modelDescription.xml of each shipped FMU must equal modelDescription/<Name>.xml
# (FMI 3.0: modelDescription/fmi3/<Name>.xml) and its variable list docs/variables/<Name>.md
# (tests/model_description.rs, tests/fmi3.rs and tests/variable_docs.rs check them;
# BEAMFMU_BLESS=1 here rewrites the kept copies). The FMI 3.0 FMUs are packaged only then
# (out/fmu3/): `beamfmu export MODEL --fmi 3` makes one (tests/python/test_fmi3.py does).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
echo "== cargo build --release (the command-line tool)"
cargo build --release --quiet
echo "== cargo build --release --lib --no-default-features (the FMU library)"
cargo build --release --quiet --lib --no-default-features --target-dir "$target/fmu"
mkdir -p out/fmu out/test-fmu out/lib
lib=out/lib/libbeamfmu.so
objcopy --only-keep-debug "$target/fmu/release/libbeamfmu.so" "$lib.debug"
objcopy --strip-unneeded --add-gnu-debuglink="$lib.debug" "$target/fmu/release/libbeamfmu.so" "$lib"
for model in fmu/*/model.toml; do
  name=$(basename "$(dirname "$model")")
  if [ -n "${BEAMFMU_BLESS:-}" ]; then
    "$target/release/beamfmu" export "$model" -o "out/fmu/$name.fmu" --binary "$lib" --xml "modelDescription/$name.xml"
    mkdir -p docs/variables
    "$target/release/beamfmu" variables "$model" --out "docs/variables/$name.md"
    mkdir -p out/fmu3 modelDescription/fmi3
    "$target/release/beamfmu" export "$model" -o "out/fmu3/$name.fmu" --binary "$lib" --fmi 3 --xml "modelDescription/fmi3/$name.xml"
  else
    "$target/release/beamfmu" export "$model" -o "out/fmu/$name.fmu" --binary "$lib"
  fi
done
"$target/release/beamfmu" export tests/models/fmu_static.toml -o out/test-fmu/StaticCantilever.fmu --binary "$lib"
"$target/release/beamfmu" export tests/models/slewing_beam.toml -o out/test-fmu/SlewingBeam.fmu --binary "$lib"
