//! Diagnostics of sonar runs on the body route: each run's outcome, the auditor's count
//! (real bodies), and the true poses' least clearance from the world (where, in which
//! configuration).
//!
//! `cargo run --release -p shapeshift --example sonar_body_probe -- [ideal|realistic] SEEDS NAME...`
//! (NAME: a built-in scenario or a scenario file)
//! (sonar options as TOML in the environment's OPTS, newlines as ';'; FIRST the first seed;
//! DETAIL set: the worst step's estimate and the first violations; CONTACTS set: each
//! stretch of touching steps, what the robot was doing (turning in place, driving forward
//! or in reverse), in which configuration, and how near the final memory held a hit to
//! the touched point)

use shapeshift::geometry::{body_rect, distance2_rect_segment};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::sensing::sensors::SensorNoise;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let noise =
        if args.first().map(String::as_str) == Some("ideal") { SensorNoise::ideal() } else { SensorNoise::realistic() };
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let first: u64 = std::env::var("FIRST").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    for n in &args[2..] {
        let sc = shapeshift::scenario::builtin::load(n).unwrap_or_else(|e| panic!("{e}"));
        let edges: Vec<_> = sc.world.obstacles.iter().flat_map(|o| o.edges()).collect();
        for seed in first..first + seeds {
            let mut so = match std::env::var("OPTS") {
                Ok(t) => SonarOptions::from_toml(&t.replace(';', "\n"), "OPTS").unwrap(),
                Err(_) => SonarOptions::default(),
            };
            so.sensors.noise = noise.clone();
            so.record_sensors = true;
            let t0 = std::time::Instant::now();
            let run = run_sonar_with(&sc, &RunOptions { seed, ..Default::default() }, &so);
            let cpu = t0.elapsed().as_secs_f64();
            let v = shapeshift::run::verify::verify(&sc, &run.record);
            let mut worst = (f64::INFINITY, 0, String::new());
            for (k, st) in run.record.steps.iter().enumerate() {
                let c = sc.robot.get(&st.configuration).unwrap();
                let r = body_rect(st.pos(), st.heading, c.half_length, c.half_width);
                let d =
                    edges.iter().map(|&(a, b)| distance2_rect_segment(&r, a, b)).fold(f64::INFINITY, f64::min).sqrt();
                if d < worst.0 {
                    worst = (d, k, st.configuration.clone());
                }
            }
            let st = &run.record.steps[worst.1];
            let est = run.record.sensing.as_ref().map(|s| s.steps[worst.1].estimate).unwrap_or([0.0; 3]);
            let nearest = run.final_memory.iter().map(|p| p.dist(st.pos())).fold(f64::INFINITY, f64::min);
            if std::env::var_os("DETAIL").is_some() {
                println!(
                    "  estimate ({:.3}, {:.3}, {:.3}) true ({:.3}, {:.3}, {:.3}); nearest final hit {nearest:.2} m",
                    est[0], est[1], est[2], st.x, st.y, st.heading
                );
                for w in v.iter().take(3) {
                    println!("  {w}");
                }
            }
            if std::env::var_os("CONTACTS").is_some() {
                contacts(&run.record, &sc, &edges, &run.final_memory);
            }
            println!(
                "{n} seed {seed}: {} len {:.2} sim {:.0}s cpu {cpu:.1}s plans {} viol {} least clearance {:.3} at step {} ({:.2}, {:.2}) in {} {}",
                run.record.outcome.as_str(),
                run.record.path_length,
                run.sim_time,
                run.plans,
                v.len(),
                worst.0,
                worst.1,
                st.x,
                st.y,
                worst.2,
                run.record.reason.clone().unwrap_or_default()
            );
        }
    }
}

/// Prints each stretch of steps whose true body touches the world (see the module docs).
fn contacts(
    rec: &shapeshift::record::RunRecord,
    sc: &shapeshift::scenario::Scenario,
    edges: &[(shapeshift::geometry::Vec2, shapeshift::geometry::Vec2)],
    memory: &[shapeshift::geometry::Vec2],
) {
    use shapeshift::geometry::{wrap_angle, Vec2};
    let mut last: Option<(usize, String)> = None;
    for (k, st) in rec.steps.iter().enumerate() {
        let c = sc.robot.get(&st.configuration).unwrap();
        let r = body_rect(st.pos(), st.heading, c.half_length, c.half_width);
        let touch = edges.iter().find(|&&(a, b)| distance2_rect_segment(&r, a, b) < 1e-12);
        let Some(&(a, b)) = touch else {
            last = None;
            continue;
        };
        let prev = &rec.steps[k.saturating_sub(1)];
        let d = st.pos() - prev.pos();
        let turn = wrap_angle(st.heading - prev.heading);
        let what = if d.norm() < 2e-3 && turn.abs() > 1e-4 {
            "turning"
        } else if d.norm() < 2e-3 {
            "standing"
        } else if d.dot(Vec2::from_angle(st.heading)) >= 0.0 {
            "forward"
        } else {
            "reverse"
        };
        let key = format!("{what} {}", st.configuration);
        if last.as_ref().is_some_and(|(_, l)| *l == key) {
            continue;
        }
        // the touched point: the edge's point nearest the body's centre
        let ab = b - a;
        let t = ((st.pos() - a).dot(ab) / ab.norm2().max(1e-12)).clamp(0.0, 1.0);
        let q = a + ab * t;
        let near = memory.iter().map(|p| p.dist(q)).fold(f64::INFINITY, f64::min);
        // where on the body: its frame's coordinates of the touched point
        let l = q - st.pos();
        let h = Vec2::from_angle(st.heading);
        let (lx, ly) = (l.dot(h), h.cross(l));
        println!(
            "  contact from step {k} (t {:.2}): {key} at ({:.2}, {:.2}), body frame ({lx:.2}, {ly:.2}) of ({:.2} x {:.2}); nearest final hit {near:.2} m",
            st.t, q.x, q.y, c.half_length, c.half_width
        );
        last = Some((k, key));
    }
}
