#!/usr/bin/env bash
# fuzz/seed.sh: builds the seed corpora fuzz/corpus/TARGET that fuzz/run.sh starts from
# (not committed: the shared maps are others' work, under their own licences, and the
# records are made here). From:
#   fuzz/seeds/TARGET/           small hand-made inputs (committed)
#   the built-in scenarios       `shapeshift scenarios --export NAME`
#   crates/shapeshift/scenarios/*.toml
#   run records                  `shapeshift plan NAME --out r.json` (short and full runs)
#   the sonar options            `shapeshift sonar-options`
#   shared/data maps             MovingAI .map/.scen and the ROS turtlebot3 map, when
#                                present (SHAPESHIFT_DATA, else ../shared/data from the repo)
#   tests/fuzz_regressions/TARGET/  every input that once crashed a target
# Builds the CLI in release mode first (cargo build --release -p shapeshift-cli), unless
# SHAPESHIFT_BIN names a shapeshift binary to use.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$here/.."
cd "$repo"
if [ -n "${SHAPESHIFT_BIN:-}" ]; then
    bin="$SHAPESHIFT_BIN"
else
    cargo build --release -q -j "${CARGO_BUILD_JOBS:-1}" -p shapeshift-cli
    bin="${CARGO_TARGET_DIR:-$repo/target}/release/shapeshift"
fi
data="${SHAPESHIFT_DATA:-$repo/../shared/data}"
corpus="$here/corpus"
targets="scenario_toml record_json sonar_toml movingai_map movingai_scen pgm png map_yaml"
for t in $targets; do
    mkdir -p "$corpus/$t"
    [ -d "$here/seeds/$t" ] && cp "$here/seeds/$t/"* "$corpus/$t/"
    reg="$repo/crates/shapeshift/tests/fuzz_regressions/$t"
    [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ] && cp "$reg/"* "$corpus/$t/"
done

# scenarios: the files and every built-in exported
cp crates/shapeshift/scenarios/*.toml "$corpus/scenario_toml/"
names=$("$bin" scenarios | awk '{print $1}')
for n in $names; do
    "$bin" scenarios --export "$n" > "$corpus/scenario_toml/builtin-$n.toml"
done

# records: short runs (a few steps: small inputs, fast to audit) and two whole runs
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for n in paper-fig4 paper-fig5 trap-cup slalom; do
    "$bin" plan "$n" --max-steps 15 --out "$corpus/record_json/short-$n.json" > /dev/null || true
done
"$bin" plan paper-fig5 --configs T,d --max-steps 40 --out "$corpus/record_json/short-fig5-Td.json" > /dev/null || true
"$bin" plan paper-fig4 --out "$corpus/record_json/full-paper-fig4.json" > /dev/null || true
"$bin" plan paper-fig5 --planner classic --max-steps 30 --out "$corpus/record_json/short-fig5-classic.json" > /dev/null || true

# sonar options at their defaults
"$bin" sonar-options > "$corpus/sonar_toml/defaults.toml"

# shared maps, when present
if [ -d "$data" ]; then
    for f in "$data"/movingai/*.map; do [ -e "$f" ] && cp "$f" "$corpus/movingai_map/"; done
    for f in "$data"/movingai/*.scen; do [ -e "$f" ] && cp "$f" "$corpus/movingai_scen/"; done
    for f in "$data"/ros/*/*.pgm; do [ -e "$f" ] && cp "$f" "$corpus/pgm/$(basename "$(dirname "$f")").pgm"; done
    for f in "$data"/ros/*/*.yaml; do [ -e "$f" ] && cp "$f" "$corpus/map_yaml/$(basename "$(dirname "$f")").yaml"; done
else
    echo "fuzz/seed.sh: no shared data at $data (set SHAPESHIFT_DATA): map seeds from fuzz/seeds only"
fi
for t in $targets; do
    echo "$t: $(ls "$corpus/$t" | wc -l) seeds, $(du -sk "$corpus/$t" | cut -f1) KiB"
done
