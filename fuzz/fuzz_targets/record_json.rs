#![no_main]
//! Fuzz target `record_json`: `shapeshift::fuzz::record_json`, the entry point the stable smoke test
//! (crates/shapeshift/tests/fuzz_smoke.rs) feeds too.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = shapeshift::fuzz::record_json(data);
});
