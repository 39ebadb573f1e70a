#!/usr/bin/env bash
# System packages the build needs beyond Rust and Python: libclang-dev, for the bindgen step
# of the `fmi` crate (dev-dependency of the Rust FMU importer test, tests/fmi_import.rs), and
# valgrind, for the memory check of scripts/leaks.sh.
# Idempotent and quiet; uses sudo when not root. Debian/Ubuntu (apt-get).
set -euo pipefail
PACKAGES=(libclang-dev valgrind)
if ! command -v dpkg >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "== no apt-get here: install libclang (for bindgen) and valgrind with the system's package manager"
  exit 0
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
echo "== apt-get install ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1 || {
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
}
