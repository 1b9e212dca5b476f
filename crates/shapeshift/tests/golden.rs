//! Golden records: the run record JSON of every built-in scenario, byte for byte, as
//! `shapeshift plan NAME --route local` (the oracle run of the paper's method as
//! published, default options otherwise), `shapeshift plan NAME --perception sonar`
//! (default sonar options) and `shapeshift plan NAME --planner reference` write it,
//! hashed (FNV-1a, 64 bits) and compared with `tests/fixtures/records.txt` (`name mode
//! hash` lines).
//!
//! A change that alters any record fails here. When the change is meant to alter the
//! runs, regenerate the fixture with `SHAPESHIFT_BLESS=1 cargo test -p shapeshift --test
//! golden` and commit it with the change that explains why.

use shapeshift::baselines::reference::{plan_reference, ReferenceOptions};
use shapeshift::planning::route::RouteMode;
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::scenario::builtin;

/// FNV-1a, 64 bits: small, portable and stable across Rust versions (unlike `DefaultHasher`).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The record JSON of `name` in `mode`, as the CLI's `plan` writes it with `--out`.
fn record_json(name: &str, mode: &str) -> String {
    let sc = builtin::get(name).expect("a built-in");
    let rec = match mode {
        // `plan NAME --route local`: the paper's planner as published (its local route, not
        // the default body route), oracle perception
        "oracle" => {
            shapeshift::run::oracle::run(&sc, &RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() })
        }
        // `plan NAME --perception sonar` (the sonar run reads no route mode: the default
        // route does not reach it)
        "sonar" => run_sonar_with(&sc, &RunOptions::default(), &SonarOptions::default()).record,
        // `plan NAME --planner reference`: the step budget of the planners it is compared with
        "reference" => {
            let opts = ReferenceOptions { max_steps: Some(sc.params.max_steps), ..ReferenceOptions::default() };
            plan_reference(&sc, &opts)
        }
        _ => unreachable!("unknown mode {mode}"),
    };
    rec.to_json()
}

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/records.txt");
const MODES: [&str; 3] = ["oracle", "sonar", "reference"];

#[test]
fn every_builtin_record_is_byte_identical_to_the_fixture() {
    let actual: Vec<String> = builtin::names()
        .into_iter()
        .flat_map(|name| MODES.iter().map(move |&mode| (name, mode)))
        .map(|(name, mode)| format!("{name} {mode} {:016x}", fnv1a64(record_json(name, mode).as_bytes())))
        .collect();
    let text = actual.join("\n") + "\n";
    if std::env::var_os("SHAPESHIFT_BLESS").is_some() {
        std::fs::write(FIXTURE, &text).expect("write the fixture");
        return;
    }
    let expected = std::fs::read_to_string(FIXTURE).expect("the fixture (SHAPESHIFT_BLESS=1 writes it)");
    let expected: Vec<&str> = expected.lines().collect();
    let changed: Vec<String> = actual
        .iter()
        .zip(expected.iter().copied().chain(std::iter::repeat("<missing>")))
        .filter(|(a, e)| a.as_str() != *e)
        .map(|(a, e)| format!("got {a}, fixture {e}"))
        .collect();
    assert!(changed.is_empty(), "records changed:\n{}", changed.join("\n"));
    assert_eq!(actual.len(), expected.len(), "the fixture lists other scenarios");
}
