#!/usr/bin/env bash
# One-time set-up on a fresh machine: system packages (scripts/system-deps.sh: libclang-dev
# for the Rust importer test), the release build of the beamfmu binary and library, and a
# local Python virtual environment (.venv) with the FMU tools used by the demos and the FMU
# compliance tests, libcosim for the out-of-the-box test (libcosimpy, a manylinux wheel with
# libcosim's C library inside), the co-simulation examples (Dask), the VTK reader test
# (meshio) and the Gmsh section script, at the versions of scripts/requirements.txt. Safe to
# run again.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/system-deps.sh

echo "== cargo build --release"
cargo build --release --quiet

if [ ! -x .venv/bin/python ]; then
  echo "== python virtual environment (.venv)"
  python3 -m venv .venv
fi
# the versions pinned in scripts/requirements.txt; pip only downloads what is missing or differs
echo "== pip install -r scripts/requirements.txt"
.venv/bin/pip install --quiet --disable-pip-version-check -r scripts/requirements.txt
