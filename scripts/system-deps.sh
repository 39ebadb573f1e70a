#!/usr/bin/env bash
# System packages the build needs beyond Rust and Python: libclang-dev, for the bindgen step
# of the `fmi` crate (dev-dependency of the Rust FMU importer test, tests/fmi_import.rs).
# Idempotent and quiet; uses sudo when not root. Debian/Ubuntu (apt-get).
set -euo pipefail
if dpkg -s libclang-dev >/dev/null 2>&1; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
echo "== apt-get install libclang-dev"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y -qq libclang-dev >/dev/null 2>&1 || {
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq libclang-dev >/dev/null
}
