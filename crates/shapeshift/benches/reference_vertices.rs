//! Reference planner time against the number of obstacle vertices: `shortest_path`
//! (length objective, T,d,L) on worlds of `n` convex hexagons on a jittered grid in a
//! 40 x 20 m world, and on the benchmark's random worlds at its three densities.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::baselines::reference::{shortest_path, ReferenceOptions};
use shapeshift::scenario::Scenario;
use std::fmt::Write as _;
use std::hint::black_box;

/// `n` hexagons (radius 0.5-0.9 m, so every gap is at least 0.6 m) on a jittered grid.
fn hexagons(n: usize) -> Scenario {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
    let cols = ((n as f64 * 2.0).sqrt().ceil() as usize).max(1);
    let rows = n.div_ceil(cols);
    let (x0, x1, y0, y1) = (4.0, 36.0, 1.0, 19.0);
    let (dx, dy) = ((x1 - x0) / cols as f64, (y1 - y0) / rows as f64);
    let mut s = String::from(
        "name = \"hexagons\"\nbounds = [0.0, 0.0, 40.0, 20.0]\nstart = [1.5, 10.0]\ngoal = [38.5, 10.0]\n",
    );
    let r_max = (dx.min(dy) / 2.0 - 0.35).clamp(0.1, 0.9);
    for k in 0..n {
        let (i, j) = (k % cols, k / cols);
        let c = (x0 + (i as f64 + 0.5) * dx, y0 + (j as f64 + 0.5) * dy);
        let r = rng.gen_range(r_max * 0.6..=r_max);
        let phase = rng.gen_range(0.0..1.0f64);
        let pts: Vec<String> = (0..6)
            .map(|v| {
                let a = (v as f64 + phase) * std::f64::consts::TAU / 6.0;
                format!("[{:?}, {:?}]", c.0 + r * a.cos(), c.1 + r * a.sin())
            })
            .collect();
        writeln!(s, "[[obstacles]]\npoints = [{}]", pts.join(", ")).unwrap();
    }
    Scenario::from_toml(&s, "hexagons.toml").expect("a valid world")
}

fn bench(c: &mut Criterion) {
    let opts = ReferenceOptions::default();
    let mut g = c.benchmark_group("reference_vertices");
    g.sample_size(20);
    for n in [10usize, 20, 40, 80, 160] {
        let sc = hexagons(n);
        assert!(shortest_path(&sc, &opts).is_some(), "{n} hexagons: solvable");
        g.bench_with_input(BenchmarkId::new("hexagons", n * 6), &sc, |b, sc| {
            b.iter(|| shortest_path(black_box(sc), &opts))
        });
    }
    for density in [0.05, 0.10, 0.15] {
        let rw = generate(&RandomSpec { density, ..RandomSpec::default() }, 0, "r").unwrap();
        let v: usize = rw.scenario.world.obstacles.iter().map(|o| o.points.len()).sum();
        let id = format!("random-d{:02}", (density * 100.0).round() as u32);
        g.bench_with_input(BenchmarkId::new(id, v), &rw.scenario, |b, sc| {
            b.iter(|| shortest_path(black_box(sc), &opts))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
