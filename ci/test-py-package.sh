#!/usr/bin/env bash
# The Python package's test suite: sets up the package (ci/setup-py-package.sh), builds the
# `vesicle` binary the suite compares against (release, the same profile as ci/test.sh; skipped
# when $VESICLE_CLI names a binary already built), and runs pytest on crates/vesicle-py/tests.
# Extra arguments go to pytest (e.g. `-k pickle`).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"
start_s=$SECONDS

bash ci/setup-py-package.sh
if [[ -z "${VESICLE_CLI:-}" ]]; then
    cargo build --release --locked -p vesicle-cli --bin vesicle
    export VESICLE_CLI="$repo_root/target/release/vesicle"
fi
.venv/bin/python -m pytest -rA -q crates/vesicle-py/tests "$@"
echo "test-py-package: done in $((SECONDS - start_s)) s"
