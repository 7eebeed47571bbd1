#!/usr/bin/env bash
# Fails when `cargo build --workspace` and `cargo test --workspace --features ...` would compile a
# shared dependency with different features (cargo's resolver 2 unifies features per
# invocation, so a dev-dependency that turns on a feature of, say, num-traits or either makes
# the test build compile faer, diffsol and every crate above them a second time: minutes of
# CI). Declare the feature in a normal dependency instead (see the "Not used directly" entries
# in the Cargo.toml files). pyo3's `auto-initialize` is the one expected difference (the
# reference feature embeds Python).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
features="vesicle-cli/reference,vesicle-harness/reference"
tree() {
    cargo tree --locked --workspace "$@" -f "{p} {f}" --prefix none | sed 's/ (\*)$//' | sort -u
}
build=$(tree -e normal,build)
test=$(tree -e normal,build,dev --features "$features")
# package@version -> its feature sets (a package built for the host, by a proc-macro, and for
# the target can appear twice with different features in one build: compare the sets), for the
# packages in both builds
sets() {
    awk '{print $1"@"$2, ($3 == "" ? "-" : $3)}' | sort -u |
        awk '{a[$1] = ($1 in a) ? a[$1] "|" $2 : $2} END {for (k in a) print k, a[k]}' | sort
}
diffs=$(join -j1 <(sets <<<"$build") <(sets <<<"$test") |
        awk '$2 != $3 && $1 !~ /^pyo3@/')
if [[ -n "$diffs" ]]; then
    echo "check-features: these packages get other features in the test build than in the build"
    echo "(package, build features, test features); declare the test's features in a normal dependency:"
    echo "$diffs"
    exit 1
fi
echo "check-features: build and test share every dependency's features"
