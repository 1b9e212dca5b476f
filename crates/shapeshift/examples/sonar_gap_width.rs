//! How narrow a gap the sonar robot finds: one wall across a 20 x 10 m world with a single
//! gap of each width, on the straight line to the target or off it; sonar mode with the
//! realistic noise over several random streams, every run audited, next to one oracle run
//! (default run options).
//!
//! `cargo run --release -p shapeshift --example sonar_gap_width -- [SEEDS] [OFFSET_M] [WIDTH...]`
//! (other sonar options as TOML in the environment's OPTS, newlines as ';', e.g.
//! `OPTS="body_route = true"`; the realistic noise either way)
//!
//! The default robot: T 0.9 m wide, d 0.6 m, L 0.36 m; sonar mode keeps 0.09 m from what it
//! has sensed, so L needs a gap that its memory shows at least 0.54 m wide.

use shapeshift::record::Outcome;
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::scenario::Scenario;
use shapeshift::sensing::sensors::SensorNoise;

/// A 20 x 10 m world, start (2, 5), target (18, 5), a 0.6 m-thick wall at x = 10 with one
/// gap `width` wide centred `offset` metres above the line.
fn world(width: f64, offset: f64) -> Scenario {
    let (lo, hi) = (5.0 + offset - width / 2.0, 5.0 + offset + width / 2.0);
    let text = format!(
        "name = \"gap-{width:.2}\"\n\
         description = \"one wall, one gap {width:.2} m wide, {offset:.1} m off the line\"\n\
         bounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[10.0, 0.0], [10.6, 0.0], [10.6, {lo}], [10.0, {lo}]]\n\
         [[obstacles]]\npoints = [[10.0, {hi}], [10.6, {hi}], [10.6, 10.0], [10.0, 10.0]]\n"
    );
    Scenario::from_toml(&text, "<gap-width>").expect("a valid scenario")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(20);
    let offset: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let widths: Vec<f64> = if args.len() > 2 {
        args[2..].iter().filter_map(|s| s.parse().ok()).collect()
    } else {
        vec![0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 0.9, 1.0, 1.2]
    };
    println!("| gap | oracle | sonar: reached | collisions | median path | median time |");
    println!("|---|---|---|---|---|---|");
    for w in widths {
        let sc = world(w, offset);
        let oracle = shapeshift::run::oracle::run(&sc, &RunOptions::default());
        let oracle_clean = shapeshift::run::verify::verify(&sc, &oracle).is_empty();
        let (mut ok, mut hit, mut lens, mut times) = (0, 0, Vec::new(), Vec::new());
        for seed in 0..seeds {
            let mut so = match std::env::var("OPTS") {
                Ok(t) => SonarOptions::from_toml(&t.replace(';', "\n"), "OPTS").expect("valid sonar options in OPTS"),
                Err(_) => SonarOptions::default(),
            };
            so.sensors.noise = SensorNoise::realistic();
            let run = run_sonar_with(&sc, &RunOptions { seed, ..Default::default() }, &so);
            let violations = shapeshift::run::verify::verify(&sc, &run.record);
            let clean = violations.is_empty();
            if !clean {
                hit += 1;
                eprintln!("{w:.2} m, seed {seed}: {}", violations[0]);
            }
            if clean && run.record.outcome == Outcome::Reached {
                ok += 1;
                lens.push(run.record.path_length);
                times.push(run.record.travel_time);
            }
        }
        println!(
            "| {w:.2} m | {}{} {:.1} m | {ok}/{seeds} | {hit} | {:.1} m | {:.0} s |",
            oracle.outcome.as_str(),
            if oracle_clean { "" } else { " (collides)" },
            oracle.path_length,
            median(&lens).unwrap_or(f64::NAN),
            median(&times).unwrap_or(f64::NAN)
        );
    }
}

/// The median of `v`, `None` when empty.
fn median(v: &[f64]) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    (n > 0).then(|| if n % 2 == 1 { s[n / 2] } else { (s[n / 2 - 1] + s[n / 2]) / 2.0 })
}
