//! Steps the planner many times with N obstacles in view (for profiling).
use rand::{Rng, SeedableRng};
use shapeshift::geometry::{Aabb, Vec2};
use shapeshift::params::PlannerParams;
use shapeshift::planner::{Planner, Pose};
use shapeshift::robot::Robot;
use shapeshift::world::{Obstacle, World};

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let iters: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(20000);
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
    let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(40.0, 20.0) }, obs);
    let params = PlannerParams::default();
    let robot = Robot::default();
    let configs: Vec<_> = ["T", "d", "L"].iter().map(|n| robot.get(n).unwrap().clone()).collect();
    let mut planner = Planner::new(&world, &params, &configs, Vec2::new(38.0, 10.0));
    let pose = Pose { pos: Vec2::new(10.0, 10.0), heading: 0.0 };
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..iters {
        let r = planner.step(&pose, 0);
        acc += r.aim.x;
    }
    let dt = t.elapsed().as_secs_f64() / iters as f64;
    println!("{n} obstacles: {:.2} us/step ({acc})", dt * 1e6);
}
