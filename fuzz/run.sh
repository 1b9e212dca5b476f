#!/usr/bin/env bash
# fuzz/run.sh TARGET SECONDS [LIBFUZZER_ARGS...]: fuzz one target (scenario_toml,
# record_json, sonar_toml, movingai_map, movingai_scen, pgm, png, map_yaml, or all) for
# SECONDS.
# With a nightly toolchain and cargo-fuzz: `cargo +nightly fuzz run` on one core, without
# a sanitizer (the library has no unsafe code; overflow checks and debug assertions stay
# on), 2 GiB memory and 10 s an input at most, from the corpus fuzz/corpus/TARGET
# (fuzz/seed.sh builds it when it is missing). Further arguments go to libFuzzer, e.g.
# `-runs=10000000` to stop after 10^7 executions. Crashes land in fuzz/artifacts/TARGET.
# Without: the stable smoke loop (crates/shapeshift/tests/fuzz_smoke.rs, the same entry
# points, seeded mutations) for the same time, which prints its executions.
set -euo pipefail
target="${1:?usage: fuzz/run.sh TARGET SECONDS}"
seconds="${2:?usage: fuzz/run.sh TARGET SECONDS}"
here="$(cd "$(dirname "$0")" && pwd)"
if rustup toolchain list 2>/dev/null | grep -q '^nightly' && cargo +nightly fuzz --version >/dev/null 2>&1 \
    && [ "$target" != all ]; then
    shift 2
    cd "$here"
    [ -d "corpus/$target" ] || ./seed.sh
    exec cargo +nightly fuzz run --sanitizer none "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "$@"
fi
if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    echo "fuzz/run.sh: no nightly toolchain: running the stable smoke loop for ${seconds} s instead"
else
    echo "fuzz/run.sh: cargo-fuzz not installed (cargo install cargo-fuzz), or TARGET all: running the stable smoke loop for ${seconds} s instead"
fi
cd "$here/.."
SHAPESHIFT_FUZZ_TARGET="$target" SHAPESHIFT_FUZZ_SECONDS="$seconds" \
    cargo test -p shapeshift --test fuzz_smoke -- --ignored fuzz_for_a_while --nocapture
