#!/usr/bin/env bash
# Fuzzes the front door for a bounded time (issue 13 item 6): the scene parser + validator
# (`fuzz/fuzz_targets/scene.rs`) and the argument layer (`fuzz/fuzz_targets/cli_args.rs`),
# each for FUZZ_SECONDS (default 60) from the committed seed corpus (`fuzz/corpus/TARGET`,
# every input of issue 13 among them). A fresh machine has one stable toolchain and no
# cargo-fuzz, so libFuzzer is driven through libfuzzer-sys directly, with the
# instrumentation flags cargo-fuzz passes minus the address sanitizer (a nightly-only flag;
# safe Rust does not need it to find panics, hangs and NaNs). New inputs the fuzzer finds go
# to fuzz/target/corpus, never into the committed seeds; a crash is written to
# fuzz/artifacts/TARGET and fails the step.
# .ci/run calls it last. Measured 2026-12-17 on this 2-core machine kind: the instrumented build
# took 262 s in a fresh clone's .ci/run (1147 s niced beside a test run at load average 3-5),
# and 60 s per target ran 305,327 scene inputs (5,005/s) and 1,243 argument vectors (20/s: each
# builds the clap command of every subcommand at opt-level 0), no crash. fuzz/Cargo.lock is the workspace's lock plus
# libfuzzer-sys (copy ../Cargo.lock here and run `cargo update --workspace` when it changes),
# so the fuzzed code is built from the versions the tests use.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../fuzz"
seconds="${FUZZ_SECONDS:-60}"
host="$(rustc -vV | sed -n 's/^host: //p')"
# --target keeps the flags off build scripts and proc macros (they run on the host).
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table -Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions -Coverflow-checks"
start=$(date +%s)
cargo build --release --locked --bins --target "$host" --target-dir target
echo "fuzz: built after $(( $(date +%s) - start )) s"
for t in scene cli_args; do
    mkdir -p "target/corpus/$t" "artifacts/$t"
    "target/$host/release/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
        -artifact_prefix="artifacts/$t/" -print_final_stats=1 "target/corpus/$t" "corpus/$t"
    echo "fuzz: $t done after $(( $(date +%s) - start )) s"
done
