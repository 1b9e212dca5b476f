//! Drives the navigator on built-in scenarios and prints, per run, the body route's
//! plans, the states its searches expanded and the wall time.
//!
//! `cargo run --release --example route_stats -- [NAME ...]` (built-in scenarios or
//! scenario files; none: every built-in)

use shapeshift::geometry::Pose;
use shapeshift::run::navigator::Navigator;
use shapeshift::run::oracle::RunOptions;
use shapeshift::scenario::builtin;

fn main() {
    let mut names: Vec<String> = std::env::args().skip(1).collect();
    if names.is_empty() {
        names = builtin::names().iter().map(|s| s.to_string()).collect();
    }
    for name in names {
        let sc = match builtin::load(&name) {
            Ok(sc) => sc,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        };
        let t0 = std::time::Instant::now();
        let mut nav = match Navigator::new(&sc, &RunOptions::default()) {
            Ok(nav) => nav,
            Err(e) => {
                eprintln!("error: {name}: {e}");
                std::process::exit(2);
            }
        };
        let (mut pose, mut config, mut steps) = (Pose { pos: sc.start, heading: sc.start_heading }, 0, 0);
        let outcome = loop {
            let cmd = nav.step(&pose, config);
            steps += 1;
            config = cmd.transform.unwrap_or(config);
            pose = cmd.next.unwrap_or(pose);
            if let Some(o) = cmd.outcome {
                break o;
            }
        };
        let dt = t0.elapsed().as_secs_f64() * 1e3;
        println!("{name:18} {outcome:?} steps {steps} plans {} expanded {} {dt:.1} ms", nav.replans(), nav.expanded());
    }
}
