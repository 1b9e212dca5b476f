//! Times the reference planner on a MovingAI map's queries: the graph built once
//! ([`PreparedReference`]) against a full build per query, and checks they agree.
//!
//! `cargo run --release --example map_reference -- MAP.map MAP.map.scen CELL_SIZE [QUERIES]`

use shapeshift::baselines::reference::{shortest_path, PreparedReference, ReferenceOptions};
use shapeshift::world::maps::{load_map, load_scen, MapOptions};
use std::path::Path;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 3 {
        eprintln!("usage: map_reference MAP SCEN CELL_SIZE [QUERIES]");
        std::process::exit(2);
    }
    let cell: f64 = a[2].parse().expect("a cell size");
    let n: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(100);
    let map = load_map(Path::new(&a[0]), &MapOptions { cell_size: Some(cell), ..Default::default() }).expect("the map");
    let queries = load_scen(Path::new(&a[1])).expect("the queries");
    let robot = shapeshift::world::robot::Robot::default();
    let first = map.query_scenario(&queries[0], 0, robot.clone()).expect("query 0");
    let opts = ReferenceOptions::default();
    let t0 = std::time::Instant::now();
    let prep = PreparedReference::new(&first, &opts).expect("a graph");
    println!("graph: {:?}, built in {:.1} ms", prep, t0.elapsed().as_secs_f64() * 1e3);
    let (mut tp, mut tf) = (Vec::new(), Vec::new());
    let mut worst: f64 = f64::INFINITY;
    let mut best: f64 = 0.0;
    for (k, q) in queries.iter().enumerate().take(n) {
        let sc = map.query_scenario(q, k, robot.clone()).expect("a query");
        let t = std::time::Instant::now();
        let p = prep.shortest_path(&sc);
        tp.push(t.elapsed().as_secs_f64() * 1e3);
        let t = std::time::Instant::now();
        let f = shortest_path(&sc, &opts);
        tf.push(t.elapsed().as_secs_f64() * 1e3);
        assert_eq!(p, f, "query {k}");
        if let Some(p) = p {
            let r = p.length / map.optimal_metres(q);
            worst = worst.min(r);
            if r < 0.92 {
                println!(
                    "  query {k}: {:?} -> {:?}, optimum {} cells, reference {:.3} m, ratio {r:.4}",
                    q.start, q.goal, q.optimal, p.length
                );
            }
            best = best.max(r);
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "{} queries: prepared median {:.2} ms (max {:.2}), full build median {:.2} ms; length / optimum {:.4} to {:.4}",
        tp.len(),
        med(&mut tp),
        tp.last().unwrap(),
        med(&mut tf),
        worst,
        best
    );
}
