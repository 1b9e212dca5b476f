//! Per-step planning time against obstacles in view, and whole runs of the paper scenarios.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use shapeshift::geometry::Pose;
use shapeshift::geometry::{Aabb, Vec2};
use shapeshift::planning::params::PlannerParams;
use shapeshift::planning::planner::Planner;
use shapeshift::world::robot::Robot;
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

/// The paper's method as published: the local route (the default is the body route).
fn paper() -> shapeshift::run::oracle::RunOptions {
    shapeshift::run::oracle::RunOptions {
        route: Some(shapeshift::planning::route::RouteMode::Local),
        ..Default::default()
    }
}

/// Whole runs of the paper's method (the local route).
fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("run");
    let opts = paper();
    for name in ["paper-fig5", "paper-fig3", "paper-fig2"] {
        let sc = shapeshift::scenario::builtin::get(name).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(shapeshift::run::oracle::run(&sc, &opts))));
    }
    g.finish();
}

/// Whole runs on the body route over memory (each replan a lattice search).
fn body_route_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("body_route");
    g.sample_size(10);
    let opts = shapeshift::run::oracle::RunOptions {
        route: Some(shapeshift::planning::route::RouteMode::Body),
        ..Default::default()
    };
    for name in ["paper-fig5", "paper-fig2", "trap-cup", "clutter"] {
        let sc = shapeshift::scenario::builtin::get(name).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(shapeshift::run::oracle::run(&sc, &opts))));
    }
    g.finish();
}

/// One escape: the cost-to-go over memory plus the GA, at the first trap of each trap scenario
/// (on the local route: the body route makes no escapes).
fn escapes(c: &mut Criterion) {
    let mut g = c.benchmark_group("escape");
    for name in shapeshift::scenario::builtin::TRAP_SCENARIOS {
        let sc = shapeshift::scenario::builtin::get(name).unwrap();
        let mut snaps = Vec::new();
        shapeshift::run::oracle::run_collecting(&sc, &paper(), Some(&mut snaps));
        let snap = snaps.into_iter().next().expect("a trap");
        g.bench_function(name, |b| {
            b.iter(|| {
                let field = shapeshift::planning::escape::DistanceField::build(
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

/// Sonar perception beside the oracle on paper-fig5 (realistic noise, default run options): one
/// planner step on the sonar memory and on the world's polygons at the same moment (30 s
/// into the run), one control period of the whole module loop (0.5 s simulated: ten ticks
/// of bus, sensors, drive, pose estimate and memory, and one plan), and whole runs.
fn sonar(c: &mut Criterion) {
    use shapeshift::run::sonar::{SonarOptions, SonarSim};
    use shapeshift::sensing::sensors::SensorNoise;
    let sc = shapeshift::scenario::builtin::get("paper-fig5").unwrap();
    let opts = shapeshift::run::oracle::RunOptions::default();
    let so = SonarOptions::with_noise(SensorNoise::realistic());
    let at = 30.0;
    let mut sim = SonarSim::new(&sc, &opts, &so);
    while sim.time() < at {
        assert!(sim.tick().is_none(), "still under way at {at} s");
    }
    let (params, pose, config, segs) = sim.planner_input();
    let allowed: Vec<_> = sc.allowed().into_iter().cloned().collect();
    let mut g = c.benchmark_group("sonar");
    {
        let mut planner = Planner::new(&sc.world, &params, &allowed, sc.goal);
        g.bench_function("step_sensed/paper-fig5", |b| {
            b.iter(|| black_box(planner.step_sensed(black_box(&pose), config, None, Some(&segs))))
        });
        let mut oracle = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
        let truth = sim.true_pose();
        let tp = Pose { pos: truth.pos, heading: truth.heading };
        g.bench_function("oracle_step/paper-fig5", |b| b.iter(|| black_box(oracle.step(black_box(&tp), config))));
    }
    let ticks = (sc.params.dt / so.tick).round() as usize;
    g.bench_function("control_period/paper-fig5", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            let mut s = SonarSim::new(&sc, &opts, &so);
            for _ in 0..iters {
                if s.time() > 120.0 {
                    s = SonarSim::new(&sc, &opts, &so);
                }
                let t0 = std::time::Instant::now();
                let mut ended = false;
                for _ in 0..ticks {
                    if s.tick().is_some() {
                        ended = true;
                        break;
                    }
                }
                total += t0.elapsed();
                if ended {
                    s = SonarSim::new(&sc, &opts, &so);
                }
            }
            total
        })
    });
    g.sample_size(10);
    g.bench_function("run/paper-fig5", |b| {
        b.iter(|| black_box(shapeshift::run::sonar::run_sonar_with(&sc, &opts, &so).record.path_length))
    });
    g.finish();
}

criterion_group!(benches, per_step, whole_runs, body_route_runs, escapes, sonar);
criterion_main!(benches);
