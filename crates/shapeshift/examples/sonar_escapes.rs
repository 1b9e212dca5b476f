//! Pictures of what the sonar robot knew at each escape: the world (grey), the memory's
//! obstacles the escape planned on (red), the path so far, and the GA's via-points.
//!
//! `cargo run --release -p shapeshift --example sonar_escapes -- NAME SEED OUTDIR`
//!
//! The cost-to-go is drawn (blocked cells orange, its descent from the robot green) at
//! 0.53 m clearance: the default robot's T plus the sonar safety margin.
//!
//! With `LEGS` set it also prints, per escape, how near the memory's obstacles come to
//! the robot and to each leg of the via-point chain.

use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{SonarOptions, SonarSim};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: sonar_escapes NAME SEED OUTDIR (NAME a built-in scenario)";
    let (Some(sc), Some(seed), Some(dir)) = (
        a.first().and_then(|n| shapeshift::scenario::builtin::get(n)),
        a.get(1).and_then(|s| s.parse::<u64>().ok()),
        a.get(2),
    ) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let mut so = SonarOptions::default();
    if let Some(c) = std::env::var("CELL").ok().and_then(|v| v.parse().ok()) {
        so.memory.cell = c;
    }
    let opts = RunOptions { seed, ..Default::default() };
    let mut sim = SonarSim::new(&sc, &opts, &so);
    let mut path = vec![sim.true_pose().pos];
    let mut seen = 0;
    let mut saved = Vec::new();
    let b = sc.world.bounds;
    let k = 880.0 / (b.max.x - b.min.x);
    let x = |v: f64| 10.0 + (v - b.min.x) * k;
    let y = |v: f64| 10.0 + (b.max.y - v) * k;
    loop {
        let out = sim.tick();
        let p = sim.true_pose().pos;
        if path.last().unwrap().dist(p) > 0.05 {
            path.push(p);
        }
        let n = sim.main().escapes();
        if n > seen || out.is_some() {
            seen = n;
            let t = sim.time();
            let segs = sim.main_mut().escape_obstacles(t);
            saved.push((sim.main().estimate().pos, segs.clone()));
            let mut s = String::new();
            s += &format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"900\" height=\"{:.0}\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
                (b.max.y - b.min.y) * k + 20.0
            );
            for o in &sc.world.obstacles {
                let pts: Vec<String> = o.points.iter().map(|p| format!("{:.1},{:.1}", x(p.x), y(p.y))).collect();
                s += &format!("<polygon points=\"{}\" fill=\"#ddd\"/>\n", pts.join(" "));
            }
            let pts: Vec<String> = path.iter().map(|p| format!("{:.1},{:.1}", x(p.x), y(p.y))).collect();
            s +=
                &format!("<polyline points=\"{}\" fill=\"none\" stroke=\"#39f\" stroke-width=\"1\"/>\n", pts.join(" "));
            for (p, q) in &segs {
                s +=
                    &format!(
                    "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"red\" stroke-width=\"2\"/>\n",
                    x(p.x), y(p.y), x(q.x), y(q.y)
                );
                s += &format!("<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"1.5\" fill=\"red\"/>\n", x(p.x), y(p.y));
            }
            let field = shapeshift::planning::escape::DistanceField::build(&sc.world, &segs, sc.goal, 0.53, 160);
            let c = 0.25;
            let mut gy = b.min.y + 0.5 * c;
            while gy < b.max.y {
                let mut gx = b.min.x + 0.5 * c;
                while gx < b.max.x {
                    let v = field.at(shapeshift::geometry::Vec2::new(gx, gy));
                    if !v.is_finite() {
                        s += &format!("<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#f80\" fill-opacity=\"0.3\"/>\n", x(gx - 0.5 * c), y(gy + 0.5 * c), c * k, c * k);
                    }
                    gx += c;
                }
                gy += c;
            }
            let mut q = p;
            let mut line = vec![q];
            for _ in 0..200 {
                match field.descend(q, 0.5) {
                    Some(n) if n.dist(q) > 1e-9 => {
                        q = n;
                        line.push(q);
                    }
                    _ => break,
                }
            }
            let pts: Vec<String> = line.iter().map(|p| format!("{:.1},{:.1}", x(p.x), y(p.y))).collect();
            s += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"green\" stroke-width=\"2\"/>\n",
                pts.join(" ")
            );
            s += &format!("<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"blue\"/>\n", x(p.x), y(p.y));
            s += &format!("<text x=\"20\" y=\"20\">escape {n} t {t:.0} {:?}</text>\n", out);
            s += "</svg>\n";
            std::fs::write(format!("{dir}/esc{n:02}.svg"), s).unwrap();
        }
        if out.is_some() {
            break;
        }
    }
    let run = sim.finish();
    println!("{} len {:.1} escapes {}", run.record.outcome.as_str(), run.record.path_length, run.record.escapes.len());
    for (i, e) in run.record.escapes.iter().enumerate() {
        println!(
            "  {} step {} {} via {:?}",
            i + 1,
            e.step,
            e.reason,
            e.via_points.iter().map(|v| format!("({:.1},{:.1})", v[0], v[1])).collect::<Vec<_>>()
        );
        if std::env::var_os("LEGS").is_some() {
            let (from, segs) = &saved[i];
            let dmin = |a: shapeshift::geometry::Vec2, b: shapeshift::geometry::Vec2| {
                segs.iter()
                    .map(|s| shapeshift::geometry::distance_segment_segment(a, b, s.0, s.1))
                    .fold(f64::INFINITY, f64::min)
            };
            let mut prev = *from;
            let mut legs = vec![format!("here {:.3}", dmin(prev, prev))];
            for v in &e.via_points {
                let q = shapeshift::geometry::Vec2::new(v[0], v[1]);
                legs.push(format!("{:.3}", dmin(prev, q)));
                prev = q;
            }
            println!("     from ({:.2},{:.2}) legs {}", from.x, from.y, legs.join(" "));
        }
    }
}
