#!/usr/bin/env bash
# The whole test suite: formatting and lints, every Rust test (unit, integration, doc), then
# the FMU compliance tests: release build, packaging of every shipped FMU, pytest (tests/python)
# through .venv (fmpy validate, fmutool -check, symbols, libraries, simulations), and the
# short form of scripts/leaks.sh (RSS over 200 FMU life cycles, valgrind memcheck).
set -euo pipefail
cd "$(dirname "$0")/.."
# the apt packages the build needs (libclang-dev for the fmi crate's bindgen, valgrind): a
# clean clone on a fresh machine runs this script alone
bash scripts/system-deps.sh
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --all-targets --quiet -- -D warnings
echo "== cargo clippy --lib --no-default-features (the FMU library alone)"
cargo clippy --lib --no-default-features --quiet -- -D warnings
echo "== cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
echo "== cargo test"
cargo test
echo "== set-up (release build, .venv)"
bash scripts/setup.sh
echo "== package the FMUs"
bash scripts/package.sh
echo "== pytest tests/python"
.venv/bin/python -m pytest tests/python -q
echo "== leaks and lifetime (short form: 200 cycles, valgrind 2 cycles)"
bash scripts/leaks.sh 200 2
