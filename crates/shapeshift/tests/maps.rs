//! Runs on real maps: the reference planner against the MovingAI optima, the graph built
//! once per map against a graph per query, runs on the ROS turtlebot3 world. Every run is
//! audited by `verify::verify_with` and must be clean (the paper's planner with the real
//! bodies, the reference planner as the discs of its lower bound).

mod common;

use common::{builtin_with, shared};
use rand::{Rng, SeedableRng};
use shapeshift::baselines::reference::{plan_reference, shortest_path, PreparedReference, ReferenceOptions};
use shapeshift::geometry::Vec2;
use shapeshift::record::Outcome;
use shapeshift::run::verify::BodyModel;
use shapeshift::world::maps::{check_scen, load_map, load_scen, Map, MapOptions};
use shapeshift::world::robot::Robot;
use std::path::Path;

fn movingai(name: &str, cell: f64) -> (Map, Vec<shapeshift::world::maps::ScenQuery>) {
    let map = load_map(
        &shared(&format!("data/movingai/{name}.map")),
        &MapOptions { cell_size: Some(cell), ..Default::default() },
    )
    .unwrap();
    let scen = shared(&format!("data/movingai/{name}.map.scen"));
    let q = load_scen(&scen).unwrap();
    check_scen(&q, &scen.display().to_string(), Path::new(&map.file), &map.grid).unwrap();
    (map, q)
}

/// The reference on the first `n` queries: no longer than the .scen optimum times the cell
/// size, clean, and its length ratio to that optimum. The ratio may go below the 0.924 of
/// moving at any angle: the robot's narrowest configuration (0.18 m) is much narrower than
/// a 2 m cell, so it also cuts the corners that the grid optimum must go round.
fn reference_ratios(name: &str, n: usize) -> Vec<f64> {
    let (map, queries) = movingai(name, 2.0);
    let first = map.query_scenario(&queries[0], 0, Robot::default()).unwrap();
    let opts = ReferenceOptions { max_steps: Some(first.params.max_steps), ..Default::default() };
    let prepared = PreparedReference::new(&first, &opts).unwrap();
    let mut ratios = Vec::new();
    for (k, q) in queries.iter().enumerate().take(n) {
        let sc = map.query_scenario(q, k, Robot::default()).unwrap();
        let rec = prepared.plan(&sc);
        assert_eq!(rec.outcome, Outcome::Reached, "{name} query {k}");
        // the reference's discs: a lower bound on the bodies' shortest path
        let v = shapeshift::run::verify::verify_with(&sc, &rec, BodyModel::Disc);
        assert!(v.is_empty(), "{name} query {k}: {v:?}");
        let opt = map.optimal_metres(q);
        // the file prints the optimum to 6 significant digits (2.82842 for 2 sqrt 2)
        let bound = opt * (1.0 + 5e-6) + 1e-6;
        assert!(rec.path_length <= bound, "{name} query {k}: {} m > optimum {opt} m", rec.path_length);
        ratios.push(if opt > 0.0 { rec.path_length / opt } else { 1.0 });
    }
    ratios
}

fn check_ratios(name: &str, ratios: &[f64]) {
    let low: Vec<(usize, f64)> = ratios.iter().copied().enumerate().filter(|&(_, r)| r < 0.92).collect();
    assert!(ratios.iter().all(|&r| r >= 0.80), "{name}: {low:?}");
    assert!(low.len() * 100 <= 6 * ratios.len(), "{name}: {} of {} below 0.92: {low:?}", low.len(), ratios.len());
}

#[test]
fn arena_every_query_reference_within_the_optimum_and_clean() {
    let r = reference_ratios("arena", 160);
    assert_eq!(r.len(), 160);
    check_ratios("arena", &r);
}

#[test]
fn room_100_queries_reference_within_the_optimum_and_clean() {
    let r = reference_ratios("64room_000", 100);
    assert_eq!(r.len(), 100);
    check_ratios("64room_000", &r);
}

#[test]
fn the_graph_built_once_gives_the_paths_of_a_graph_per_query() {
    let (map, queries) = movingai("arena", 2.0);
    let first = map.query_scenario(&queries[0], 0, Robot::default()).unwrap();
    let opts = ReferenceOptions::default();
    let prepared = PreparedReference::new(&first, &opts).unwrap();
    for (k, q) in queries.iter().enumerate().step_by(4) {
        let sc = map.query_scenario(q, k, Robot::default()).unwrap();
        assert_eq!(prepared.shortest_path(&sc), shortest_path(&sc, &opts), "query {k}");
    }
    // free points anywhere, some close to obstacles (where the planner rebuilds the graph)
    for (world, n) in [("paper-complex", 60), ("trap-maze", 40)] {
        let base = shapeshift::scenario::builtin::get(world).unwrap();
        let prepared = PreparedReference::new(&base, &opts).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let b = base.world.bounds;
        let mut tried = 0;
        while tried < n {
            let mut p = || Vec2::new(rng.gen_range(b.min.x..b.max.x), rng.gen_range(b.min.y..b.max.y));
            let (s, g) = (p(), p());
            let mut sc = base.clone();
            sc.start = s;
            sc.goal = g;
            if sc.world.clearance(s) < 0.45 {
                continue;
            }
            tried += 1;
            assert_eq!(prepared.shortest_path(&sc), shortest_path(&sc, &opts), "{world}: {s:?} -> {g:?}");
            assert_eq!(prepared.plan(&sc), plan_reference(&sc, &opts), "{world}: {s:?} -> {g:?}");
        }
    }
}

#[test]
fn points_by_an_obstacle_vertex_get_the_paths_of_a_graph_per_query() {
    // configuration L alone: a start or goal may then lie as close as 0.18 m to a vertex,
    // inside the slivers of its arc, where the graph built once is not used
    let opts = ReferenceOptions::default();
    let base = builtin_with("paper-complex", &["L"]);
    let prepared = PreparedReference::new(&base, &opts).unwrap();
    let vertices: Vec<Vec2> = base.world.obstacles.iter().flat_map(|o| o.points.clone()).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut near = 0;
    for _ in 0..1000 {
        let mut p = || {
            let v = vertices[rng.gen_range(0..vertices.len())];
            v + Vec2::from_angle(rng.gen_range(0.0..std::f64::consts::TAU)) * rng.gen_range(0.18..0.19)
        };
        let (s, g) = (p(), p());
        let mut sc = base.clone();
        sc.start = s;
        sc.goal = g;
        if sc.world.clearance(s) < 0.18 || sc.world.clearance(g) < 0.18 {
            continue;
        }
        near += 1;
        assert_eq!(prepared.shortest_path(&sc), shortest_path(&sc, &opts), "{s:?} -> {g:?}");
    }
    assert!(near >= 50, "{near} pairs");
}

#[test]
fn turtlebot3_world_runs_between_free_points_are_clean() {
    let map = load_map(&shared("data/ros/turtlebot3_world/map.yaml"), &MapOptions::default()).unwrap();
    assert_eq!(map.name, "turtlebot3_world");
    // a robot of the turtlebot's size (the default one, 0.9 m wide in T and 1.6 m long in
    // L, stands nowhere in this 4 m arena): the default robot scaled by a third
    let mut robot = Robot::default();
    for c in &mut robot.configurations {
        c.half_width /= 3.0;
        c.half_length /= 3.0;
    }
    let reach = robot.configurations.iter().map(|c| c.half_length.hypot(c.half_width)).fold(0.0, f64::max);
    // points on a 0.25 m lattice where every body stands clear at any heading
    let b = map.world.bounds;
    let mut free = Vec::new();
    let mut y = b.min.y + 0.125;
    while y < b.max.y {
        let mut x = b.min.x + 0.125;
        while x < b.max.x {
            let p = Vec2::new(x, y);
            if map.world.clearance(p) >= reach + 0.05 {
                free.push(p);
            }
            x += 0.25;
        }
        y += 0.25;
    }
    assert!(free.len() >= 8, "{} free points", free.len());
    let pick: Vec<Vec2> = (0..6).map(|i| free[i * (free.len() - 1) / 5]).collect();
    let mut reached = 0;
    for w in pick.windows(2) {
        let sc = map.scenario("turtlebot3_world", w[0], w[1], robot.clone()).unwrap();
        let reference = plan_reference(&sc, &ReferenceOptions::default());
        assert_eq!(reference.outcome, Outcome::Reached, "{:?} -> {:?}", w[0], w[1]);
        let paper = shapeshift::run::oracle::run(&sc, &Default::default());
        for (rec, model) in [(&reference, BodyModel::Disc), (&paper, BodyModel::Rectangle)] {
            let v = shapeshift::run::verify::verify_with(&sc, rec, model);
            assert!(v.is_empty(), "{} {:?} -> {:?}: {v:?}", rec.planner, w[0], w[1]);
        }
        reached += (paper.outcome == Outcome::Reached) as usize;
    }
    assert!(reached >= 1, "the paper's planner reached none of the goals");
}
