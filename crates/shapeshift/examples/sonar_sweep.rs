//! Sonar-mode runs over scenarios and seeds: outcome, auditor, path length, time.
//!
//! `cargo run --release -p shapeshift --example sonar_sweep -- [ideal|realistic] [SEEDS] [NAME...]`
//! (a NAME is a built-in scenario, `NAME@T,d` one with only those configurations, or
//! `random:SEED` a random world; settings from the environment, see the code)

use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::sensing::sensors::SensorNoise;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let noise = match args.first().map(String::as_str) {
        Some("ideal") => SensorNoise::ideal(),
        _ => SensorNoise::realistic(),
    };
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3);
    let names: Vec<String> = if args.len() > 2 {
        args[2..].to_vec()
    } else {
        shapeshift::scenario::builtin::names().into_iter().map(String::from).collect()
    };
    for n in &names {
        // NAME, NAME@T,d (only those configurations) or random:SEED
        let sc = if let Some(k) = n.strip_prefix("random:") {
            shapeshift::baselines::randworld::generate(&Default::default(), k.parse().unwrap(), "random")
                .unwrap()
                .scenario
        } else if let Some((name, c)) = n.split_once('@') {
            let names: Vec<String> = c.split(',').map(String::from).collect();
            shapeshift::scenario::builtin::get(name).unwrap().with_configurations(&names).unwrap()
        } else {
            shapeshift::scenario::builtin::get(n).unwrap()
        };
        let mut lens = Vec::new();
        let (mut ok, mut bad) = (0, 0);
        let t0 = std::time::Instant::now();
        let mut sim = 0.0;
        let first: u64 = std::env::var("FIRST").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
        for seed in first..first + seeds {
            // OPTS: sonar options as TOML (newlines as ';'), over the defaults
            let mut so = match std::env::var("OPTS") {
                Ok(t) => SonarOptions::from_toml(&t.replace(';', "\n"), "OPTS").unwrap(),
                Err(_) => SonarOptions::default(),
            };
            so.sensors.noise = noise.clone();
            if let Some(m) = std::env::var("MARGIN").ok().and_then(|s| s.parse().ok()) {
                so.safety_margin = m;
            }
            if let Some(f) = std::env::var("FIELD").ok().and_then(|s| s.parse().ok()) {
                so.field = Some(f);
            }
            if let Some(f) = std::env::var("CELL").ok().and_then(|s| s.parse().ok()) {
                so.memory.cell = f;
            }
            if let Some(f) = std::env::var("RECALL").ok().and_then(|s| s.parse().ok()) {
                so.memory.recall_lifetime = f;
            }
            if let Some(f) = std::env::var("FREE").ok().and_then(|s| s.parse().ok()) {
                so.memory.free_range = f;
            }
            if let Some(f) = std::env::var("EXPLAIN").ok().and_then(|s| s.parse().ok()) {
                so.memory.explained_by = f;
            }
            if let Some(f) = std::env::var("FOOT").ok().and_then(|s| s.parse::<f64>().ok()) {
                so.heuristics.footprint_margin = (f >= 0.0).then_some(f);
            }
            match std::env::var("SCAN").ok().as_deref() {
                Some("off") => so.heuristics.scan_range = None,
                Some(v) => so.heuristics.scan_range = v.parse().ok(),
                None => {}
            }
            if std::env::var("PROBE").ok().as_deref() == Some("off") {
                so.heuristics.probe_range = None;
            } else if let Some(v) = std::env::var("PROBE").ok().and_then(|v| v.parse().ok()) {
                so.heuristics.probe_range = Some(v);
            }
            if std::env::var_os("NO_CLEAR").is_some() {
                so.no_echo_free = false;
            }
            let run = run_sonar_with(&sc, &RunOptions { seed, ..Default::default() }, &so);
            let v = shapeshift::run::verify::verify(&sc, &run.record);
            if std::env::var_os("STEPS").is_some() {
                step_stats(&run.record);
                let names = shapeshift::run::sonar::ACTIVITY_NAMES;
                let parts: Vec<String> = names.iter().zip(run.activity).map(|(n, t)| format!("{n} {t:.0}")).collect();
                println!("    {}", parts.join(", "));
            }
            if let Some(dir) = std::env::var_os("JSON_DIR") {
                std::fs::write(format!("{}/{n}-{seed}.json", dir.to_string_lossy()), run.record.to_json()).unwrap();
            }
            if let Some(dir) = std::env::var_os("SVG_DIR") {
                dump(&sc, &run, &format!("{}/{n}-{seed}.svg", dir.to_string_lossy()));
            }
            sim += run.sim_time;
            let reached = run.record.outcome == shapeshift::record::Outcome::Reached;
            if reached && v.is_empty() {
                ok += 1;
                lens.push(run.record.path_length);
            } else {
                bad += 1;
            }
            if !v.is_empty() || !reached || std::env::var_os("VERBOSE").is_some() {
                println!(
                    "  {n} seed {seed}: {} len {:.2} t {:.1} plans {} escapes {} est.err {:.3} viol {} {}",
                    run.record.outcome.as_str(),
                    run.record.path_length,
                    run.record.travel_time,
                    run.plans,
                    run.record.escapes.len(),
                    run.worst_estimate_error,
                    v.len(),
                    v.first().map(|x| x.to_string()).unwrap_or_default()
                );
            }
        }
        lens.sort_by(f64::total_cmp);
        let med = if lens.is_empty() {
            f64::NAN
        } else if lens.len() % 2 == 1 {
            lens[lens.len() / 2]
        } else {
            0.5 * (lens[lens.len() / 2 - 1] + lens[lens.len() / 2])
        };
        println!(
            "{n:16} ok {ok:2} bad {bad:2} median len {med:.2} cpu {:.2}s sim {:.0}s",
            t0.elapsed().as_secs_f64(),
            sim
        );
    }
}

/// Writes `svg` of the run with the final memory (env SVG_DIR).
pub fn dump(sc: &shapeshift::scenario::Scenario, run: &shapeshift::run::sonar::SonarRun, path: &str) {
    let mut pic = shapeshift::render::svg(sc, Some(&run.record), &sc.params, &Default::default());
    let b = sc.world.bounds;
    let k = (900.0 - 20.0) / (b.max.x - b.min.x);
    let mut extra = String::new();
    for p in &run.final_memory {
        extra += &format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"1.2\" fill=\"#ff00ff\"/>\n",
            10.0 + (p.x - b.min.x) * k,
            10.0 + (b.max.y - p.y) * k
        );
    }
    pic = pic.replace("</svg>\n", &(extra + "</svg>\n"));
    std::fs::write(path, pic).unwrap();
}

/// Prints a summary of the steps' lengths and turns (env STEPS).
pub fn step_stats(rec: &shapeshift::record::RunRecord) {
    let s = &rec.steps;
    let mut back = 0.0;
    let mut fwd = 0.0;
    let mut zero = 0;
    let mut hist = [0usize; 6];
    for i in 1..s.len() {
        let d = s[i].pos().dist(s[i - 1].pos());
        if d < 1e-3 {
            zero += 1;
        }
        let k = ((d / 0.1) as usize).min(5);
        hist[k] += 1;
        if i >= 2 {
            let a = s[i - 1].pos() - s[i - 2].pos();
            let b = s[i].pos() - s[i - 1].pos();
            if a.dot(b) < 0.0 {
                back += d;
            } else {
                fwd += d;
            }
        }
    }
    let dt: Vec<f64> = (1..s.len()).map(|i| s[i].t - s[i - 1].t).collect();
    let long = dt.iter().filter(|&&d| d > 0.6).count();
    println!(
        "    steps {} zero {zero} hist {hist:?} fwd {fwd:.1} back {back:.1} dt>0.6: {long} total t {:.1}",
        s.len(),
        rec.travel_time
    );
}
