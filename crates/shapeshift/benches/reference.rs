//! Reference planner timings: `shortest_path` on the shared worlds and on a seeded world of
//! 30 random boxes (Length objective, and Time for comparison).

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapeshift::baselines::reference::{shortest_path, Objective, ReferenceOptions};
use shapeshift::scenario::Scenario;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::PathBuf;

fn world(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    Scenario::from_file(&path).expect("shared world")
}

/// 30 random boxes (0.3 to 2 m a side, axis-aligned) in a 40 x 20 m world, start on the
/// left, goal on the right; seeded, re-drawn until the scenario is valid and solvable.
fn random_boxes(n: usize, seed: u64) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let mut s = String::new();
        writeln!(s, "name = \"boxes{n}\"\nbounds = [0.0, 0.0, 40.0, 20.0]").unwrap();
        writeln!(s, "start = [1.5, 10.0]\ngoal = [38.5, 10.0]").unwrap();
        for _ in 0..n {
            let (x, y) = (rng.gen_range(4.0..36.0), rng.gen_range(0.5..19.5));
            let (w, h) = (rng.gen_range(0.3..2.0), rng.gen_range(0.3..2.0));
            writeln!(
                s,
                "[[obstacles]]\npoints = [[{x}, {y}], [{}, {y}], [{}, {}], [{x}, {}]]",
                x + w,
                x + w,
                y + h,
                y + h
            )
            .unwrap();
        }
        if let Ok(sc) = Scenario::from_toml(&s, "boxes.toml") {
            if shortest_path(&sc, &ReferenceOptions::default()).is_some() {
                return sc;
            }
        }
    }
}

fn bench(c: &mut Criterion) {
    let opts = ReferenceOptions::default();
    let cases = [
        ("slalom T,d,L", world("slalom.toml")),
        ("two-gaps T,d,L", world("two-gaps.toml")),
        ("30 boxes T,d,L", random_boxes(30, 7)),
    ];
    for (name, sc) in &cases {
        c.bench_function(&format!("shortest_path {name}"), |b| b.iter(|| shortest_path(black_box(sc), &opts)));
        let one = sc.clone().with_configurations(&["T".to_string()]).unwrap();
        c.bench_function(&format!("shortest_path {name} (T only)"), |b| {
            b.iter(|| shortest_path(black_box(&one), &opts))
        });
    }
    let time = ReferenceOptions { objective: Objective::Time, ..ReferenceOptions::default() };
    for (name, sc) in &cases {
        c.bench_function(&format!("shortest_path {name} (Time)"), |b| b.iter(|| shortest_path(black_box(sc), &time)));
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
