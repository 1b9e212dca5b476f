#![no_main]
//! Fuzz target `sonar_toml`: `shapeshift::fuzz::sonar_toml`, the entry point the stable smoke test
//! (crates/shapeshift/tests/fuzz_smoke.rs) feeds too.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = shapeshift::fuzz::sonar_toml(data);
});
