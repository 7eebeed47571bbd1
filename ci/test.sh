#!/usr/bin/env bash
# The project's test command, for a fresh machine of this kind (Rust from rustup, CPython 3.11,
# PyPI reachable). In order, each step failing the run:
#   1. the pinned Python reference environment (.venv, ci/setup-python.sh);
#   2. formatting (`cargo fmt --check`), one feature set for build and test
#      (`ci/check-features.sh`), and lints (`cargo clippy --all-targets -D warnings`)
#      of the whole workspace, with the pyo3 bridge;
#   3. the Python self-tests of the reference scripts (trajectories, and the independent
#      analysis reference when present);
#   4. every Rust test of every crate in one (release) profile with the pyo3 bridge, including
#      the live SciPy/diffrax cross-check of the committed golden files and the doctests;
#   5. the Python package `vesicle_ks` (crates/vesicle-py, built with maturin into .venv) and
#      its pytest suite, which compares it with the `vesicle` binary to the last bit.
# The default build (no libpython) is built too, and the kernel alone without its default
# feature `parallel` (rayon), and its rustdoc with warnings denied.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TERM_COLOR=never
features="vesicle-cli/reference,vesicle-harness/reference"
bash ci/setup-python.sh
cargo fmt --all --check
# `cargo build` and `cargo test` resolve every shared dependency with the same features, so the
# dependency stack is compiled once (ci/check-features.sh says which declaration is missing)
bash ci/check-features.sh
cargo clippy --release --locked --workspace --all-targets --features "$features" -- -D warnings
# the kernel builds without its default feature `parallel` (no rayon), and its docs are clean
cargo check --release --locked -p vesicle-ks --no-default-features
RUSTDOCFLAGS="-D warnings" cargo doc --release --locked --no-deps -p vesicle-ks
.venv/bin/python reference/python/selftest.py
if [[ -f reference/python/analysis_selftest.py ]]; then
    .venv/bin/python reference/python/analysis_selftest.py
fi
.venv/bin/python reference/python/truth_selftest.py
cargo build --release --locked --workspace
cargo test --release --locked --workspace --features "$features"
VESICLE_CLI="$PWD/target/release/vesicle" bash ci/test-py-package.sh
