#!/usr/bin/env bash
# The project's test command, for a fresh machine of this kind (Rust from rustup, CPython 3.11,
# PyPI reachable): sets up the pinned Python reference environment (.venv), builds in one
# (release) profile with the pyo3 bridge, and runs every test, including the live SciPy/diffrax
# cross-check of the committed golden files. The default build (no libpython) is built too.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TERM_COLOR=never
bash ci/setup-python.sh
cargo build --release --locked --workspace
cargo test --release --locked --workspace --features vesicle-cli/reference,vesicle-harness/reference
