//! Sonar-mode runs on seeded random worlds ([`shapeshift::baselines::randworld`]): outcome and auditor.
//!
//! `cargo run --release -p shapeshift --example sonar_random -- [SEEDS] [FIRST]`

use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::sensing::sensors::SensorNoise;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(10);
    let first: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let (mut ok, mut bad, mut hit) = (0, 0, 0);
    for seed in first..first + seeds {
        let rw = generate(&RandomSpec::default(), seed, "random").unwrap();
        let sc = rw.scenario;
        let mut so = SonarOptions::with_noise(SensorNoise::realistic());
        if let Some(c) = std::env::var("CELL").ok().and_then(|v| v.parse().ok()) {
            so.memory.cell = c;
        }
        if let Some(m) = std::env::var("MARGIN").ok().and_then(|v| v.parse().ok()) {
            so.safety_margin = m;
        }
        let run = run_sonar_with(&sc, &RunOptions { seed, ..Default::default() }, &so);
        let v = shapeshift::run::verify::verify(&sc, &run.record);
        if std::env::var_os("VERBOSE").is_some() {
            let names = shapeshift::run::sonar::ACTIVITY_NAMES;
            let parts: Vec<String> = names.iter().zip(run.activity).map(|(n, t)| format!("{n} {t}")).collect();
            println!("    plans {} probes/scans in activity: {}", run.plans, parts.join(", "));
            if let Some(dir) = std::env::var_os("JSON_DIR") {
                std::fs::write(format!("{}/random-{seed}.json", dir.to_string_lossy()), run.record.to_json()).unwrap();
            }
        }
        let reached = run.record.outcome == shapeshift::record::Outcome::Reached;
        if !v.is_empty() {
            hit += 1;
        }
        if reached && v.is_empty() {
            ok += 1;
        } else {
            bad += 1;
        }
        println!(
            "random seed {seed}: {} len {:.2} t {:.1} escapes {} viol {} {}",
            run.record.outcome.as_str(),
            run.record.path_length,
            run.record.travel_time,
            run.record.escapes.len(),
            v.len(),
            v.first().map(|x| x.to_string()).unwrap_or_default()
        );
    }
    println!("random: {ok} arrive, {bad} do not, {hit} with a collision");
}
