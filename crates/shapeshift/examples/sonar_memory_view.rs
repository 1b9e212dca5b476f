//! The sonar memory drawn as text around a point at given moments of a run, and the route
//! a fresh navigator plans on that memory from the robot's estimate, in each body.
//!
//! `cargo run --release -p shapeshift --example sonar_memory_view -- NAME SEED X Y T...`
//! (a built-in scenario or a scenario file; sonar options as TOML in the environment's
//! OPTS, newlines as ';'; the realistic noise; MARGIN overrides the route's margin, metres)
//!
//! Each cell of the drawing is 5 cm, 3.5 x 2.5 m around (X, Y): a digit is a hit the
//! memory holds in free space (how often it was seen again from elsewhere, at most 9), a
//! letter one inside an obstacle (`a` for 0), `#` an obstacle, `.` space a ranger looked
//! through, a blank space none did, `R` the robot's true position.

use shapeshift::geometry::{Pose, Vec2};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{body_route_navigator, SonarOptions, SonarSim};
use shapeshift::scenario::Scenario;
use shapeshift::sensing::sensors::SensorNoise;

/// The drawing's cell, metres, and its width and height in cells.
const RES: f64 = 0.05;
const W: usize = 70;
const H: usize = 50;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 5 {
        eprintln!("usage: sonar_memory_view NAME SEED X Y T...");
        std::process::exit(2);
    }
    let sc = shapeshift::scenario::builtin::load(&a[0]).unwrap_or_else(|e| panic!("{e}"));
    let seed: u64 = a[1].parse().expect("a seed");
    let centre = Vec2::new(a[2].parse().expect("X, metres"), a[3].parse().expect("Y, metres"));
    let times: Vec<f64> = a[4..].iter().map(|s| s.parse().expect("a time, seconds")).collect();
    let opts = std::env::var("OPTS").unwrap_or_default().replace(';', "\n");
    let mut so = SonarOptions::from_toml(&opts, "OPTS").expect("valid sonar options in OPTS");
    so.sensors.noise = SensorNoise::realistic();
    let margin = std::env::var("MARGIN").ok().and_then(|s| s.parse().ok()).unwrap_or(so.route_margin);
    let ro = RunOptions { seed, ..Default::default() };
    let mut sim = SonarSim::new(&sc, &ro, &so);
    for &t in &times {
        while sim.time() < t && sim.tick().is_none() {}
        let now = sim.time();
        let (est, local, truth) = (sim.main().estimate(), sim.main().local_pose(), sim.true_pose());
        println!(
            "t {now:.1} true ({:.2}, {:.2}, {:.2}) estimate ({:.2}, {:.2}, {:.2}) configuration {} plans {}",
            truth.pos.x,
            truth.pos.y,
            truth.heading,
            est.pos.x,
            est.pos.y,
            est.heading,
            sim.main().config(),
            sim.main().plans()
        );
        draw(&sim, &sc, centre, est.pos - local.pos, truth.pos);
        let mut memory = sim.main().memory().clone();
        let mut segs = Vec::new();
        memory.segments(now, &sc.world.bounds.inflated(1.0), est.pos - local.pos, true, &mut segs);
        let segs: Vec<(Vec2, Vec2)> = segs.iter().map(|&(_, a, b)| (a, b)).collect();
        for config in 0..sc.allowed().len() {
            println!("  from configuration {config}: {}", route(&sc, &ro, &so, margin, &segs, est, config, centre));
        }
    }
}

/// The drawing of the memory (module docs); `offset` takes local coordinates to the world.
fn draw(sim: &SonarSim, sc: &Scenario, centre: Vec2, offset: Vec2, robot: Vec2) {
    let memory = sim.main().memory();
    let hits = memory.hits_near(sim.time(), centre - offset, 3.0);
    for j in (0..H).rev() {
        let line: String = (0..W)
            .map(|i| {
                let p = centre
                    + Vec2::new((i as f64 + 0.5 - W as f64 / 2.0) * RES, (j as f64 + 0.5 - H as f64 / 2.0) * RES);
                let inside = sc.world.obstacles.iter().any(|o| o.distance(p) <= 0.0);
                let hit = hits.iter().find(|h| {
                    let d = h.0 + offset - p;
                    d.x.abs() <= RES / 2.0 && d.y.abs() <= RES / 2.0
                });
                match hit {
                    _ if p.dist(robot) < 0.06 => 'R',
                    Some(h) => (if inside { b'a' } else { b'0' } + h.1.min(9)) as char,
                    None if inside => '#',
                    None if memory.looked(p - offset) => '.',
                    None => ' ',
                }
            })
            .collect();
        println!("{line}");
    }
}

/// The first commands of the body route's navigator ([`body_route_navigator`]) planning
/// on `segs` from `est` in `config`, with `margin`, the memory held still: each change of
/// body, and the poses more than 0.3 m apart or within 2 m of `centre` in x.
#[allow(clippy::too_many_arguments)]
fn route(
    sc: &Scenario,
    ro: &RunOptions,
    so: &SonarOptions,
    margin: f64,
    segs: &[(Vec2, Vec2)],
    est: Pose,
    config: usize,
    centre: Vec2,
) -> String {
    let mut nav = body_route_navigator(sc, ro, so);
    nav.set_margin(margin);
    let (mut pose, mut c, mut out) = (est, config, String::new());
    for _ in 0..60 {
        let cmd = nav.step_memory(&pose, c, segs).expect("finite memory");
        if let Some(o) = cmd.outcome {
            out += &format!(" end: {} ({})", o.as_str(), nav.reason().unwrap_or(""));
            break;
        }
        if let Some(t) = cmd.transform {
            out += &format!(" -> {t}");
            c = t;
        }
        if let Some(n) = cmd.next {
            if n.pos.dist(pose.pos) > 0.3 || (n.pos.x - centre.x).abs() < 2.0 {
                out += &format!(" ({:.2}, {:.2}, {:.2})", n.pos.x, n.pos.y, n.heading);
            }
            pose = n;
        }
    }
    out
}
