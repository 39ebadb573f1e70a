#!/usr/bin/env bash
# The whole test suite: formatting and lints, every Rust test (unit, integration, doc), then
# the FMU compliance tests: release build, packaging of every shipped FMU, pytest (tests/python)
# through .venv (fmpy validate, fmutool -check, symbols, libraries, simulations).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --all-targets --quiet -- -D warnings
echo "== cargo test"
cargo test
echo "== set-up (release build, .venv)"
bash scripts/setup.sh
echo "== package the FMUs"
bash scripts/package.sh
echo "== pytest tests/python"
.venv/bin/python -m pytest tests/python -q
