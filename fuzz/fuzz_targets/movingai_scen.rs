#![no_main]
//! Fuzz target `movingai_scen`: `shapeshift::fuzz::movingai_scen`, the entry point the stable smoke test
//! (crates/shapeshift/tests/fuzz_smoke.rs) feeds too.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = shapeshift::fuzz::movingai_scen(data);
});
