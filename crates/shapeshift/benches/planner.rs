//! Per-step planning time against obstacles in view, and whole runs of the paper scenarios.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use shapeshift::geometry::{Aabb, Vec2};
use shapeshift::params::PlannerParams;
use shapeshift::planner::{Planner, Pose};
use shapeshift::robot::Robot;
use shapeshift::world::{Obstacle, World};

/// `n` small squares scattered inside the visibility field of a robot at (10, 10) facing +x
/// (the field runs from x = 9 to 17, y = 8 to 12), none within 1 m of the robot.
fn world_with_in_view(n: usize) -> World {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
    let mut obs = Vec::new();
    while obs.len() < n {
        let c = Vec2::new(rng.gen_range(9.2..16.8), rng.gen_range(8.2..11.8));
        if c.dist(Vec2::new(10.0, 10.0)) < 1.2 {
            continue;
        }
        let h = 0.08;
        obs.push(Obstacle::new(vec![
            Vec2::new(c.x - h, c.y - h),
            Vec2::new(c.x + h, c.y - h),
            Vec2::new(c.x + h, c.y + h),
            Vec2::new(c.x - h, c.y + h),
        ]));
    }
    World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(40.0, 20.0) }, obs)
}

fn per_step(c: &mut Criterion) {
    let params = PlannerParams::default();
    let robot = Robot::default();
    let configs: Vec<_> = ["T", "d", "L"].iter().map(|n| robot.get(n).unwrap().clone()).collect();
    let mut g = c.benchmark_group("step");
    for n in [10usize, 50, 200] {
        let world = world_with_in_view(n);
        let mut planner = Planner::new(&world, &params, &configs, Vec2::new(38.0, 10.0));
        let pose = Pose { pos: Vec2::new(10.0, 10.0), heading: 0.0 };
        let r = planner.step(&pose, 0);
        assert_eq!(r.visible, n, "all {n} obstacles in view (walls out of view)");
        g.bench_with_input(BenchmarkId::new("obstacles_in_view", n), &n, |b, _| {
            b.iter(|| black_box(planner.step(black_box(&pose), 0)))
        });
    }
    g.finish();
}

fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("run");
    for name in ["paper-fig5", "paper-fig3", "paper-fig2"] {
        let sc = shapeshift::builtin::get(name).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(shapeshift::sim::run(&sc, &Default::default()))));
    }
    g.finish();
}

/// One escape: the cost-to-go over memory plus the GA, at the first trap of each trap scenario.
fn escapes(c: &mut Criterion) {
    let mut g = c.benchmark_group("escape");
    for name in shapeshift::gacompare::TRAP_SCENARIOS {
        let sc = shapeshift::builtin::get(name).unwrap();
        let mut snaps = Vec::new();
        shapeshift::sim::run_collecting(&sc, &Default::default(), Some(&mut snaps));
        let snap = snaps.into_iter().next().expect("a trap");
        g.bench_function(name, |b| {
            b.iter(|| {
                let field = shapeshift::escape::DistanceField::build(
                    &sc.world,
                    &snap.segments,
                    sc.goal,
                    snap.clearance,
                    snap.params.field_cells,
                );
                let mut problem = snap.problem(&sc);
                problem.field = Some(&field);
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
                black_box(problem.solve(&mut rng))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, per_step, whole_runs, escapes);
criterion_main!(benches);
