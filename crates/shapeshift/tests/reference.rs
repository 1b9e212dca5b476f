//! Tests of the reference planner: analytic lengths, the shared worlds, unreachable goals,
//! and an independent clearance check of every record produced.

mod common;

use common::{with, world_file};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapeshift::baselines::reference::{
    optimal_length, plan_reference, shortest_path, Objective, ReferenceOptions, ReferencePath,
};
use shapeshift::geometry::Vec2;
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::scenario::Scenario;
use std::f64::consts::PI;
use std::fmt::Write as _;

fn v(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y)
}

/// A scenario with the default robot (T 0.45 / 0.6 m/s, d 0.30 / 0.5, L 0.18 / 0.4, R 0.6 / 0.4).
fn scenario(bounds: [f64; 4], start: Vec2, goal: Vec2, obstacles: &[Vec<Vec2>], configs: &[&str]) -> Scenario {
    try_scenario(bounds, start, goal, obstacles, configs).expect("valid scenario")
}

fn try_scenario(
    bounds: [f64; 4],
    start: Vec2,
    goal: Vec2,
    obstacles: &[Vec<Vec2>],
    configs: &[&str],
) -> Option<Scenario> {
    let mut s = String::new();
    writeln!(s, "name = \"test\"").unwrap();
    writeln!(s, "bounds = [{:?}, {:?}, {:?}, {:?}]", bounds[0], bounds[1], bounds[2], bounds[3]).unwrap();
    writeln!(s, "start = [{:?}, {:?}]", start.x, start.y).unwrap();
    writeln!(s, "goal = [{:?}, {:?}]", goal.x, goal.y).unwrap();
    let names: Vec<String> = configs.iter().map(|c| format!("\"{c}\"")).collect();
    writeln!(s, "configurations = [{}]", names.join(", ")).unwrap();
    for o in obstacles {
        let pts: Vec<String> = o.iter().map(|p| format!("[{:?}, {:?}]", p.x, p.y)).collect();
        writeln!(s, "[[obstacles]]\npoints = [{}]", pts.join(", ")).unwrap();
    }
    Scenario::from_toml(&s, "test.toml").ok()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
    vec![v(x0, y0), v(x1, y0), v(x1, y1), v(x0, y1)]
}

fn half_width(sc: &Scenario, name: &str) -> f64 {
    sc.robot.get(name).unwrap().half_width
}

/// The independent check of a record: every segment keeps its configuration's clearance,
/// every transformation pose is clear for both, steps are short, the sums are right.
fn check_record(sc: &Scenario, rec: &RunRecord, opts: &ReferenceOptions) {
    let w = &sc.world;
    assert_eq!(rec.planner, "reference");
    assert!(!rec.steps.is_empty());
    let s0 = &rec.steps[0];
    assert_eq!((s0.x, s0.y), (sc.start.x, sc.start.y));
    assert_eq!(s0.configuration, sc.configurations[0], "the robot starts in the first configuration");
    assert_eq!(s0.t, 0.0);
    if rec.outcome == Outcome::Unreachable {
        assert_eq!(rec.steps.len(), 1);
        return;
    }
    assert_eq!(rec.outcome, Outcome::Reached);
    let last = rec.steps.last().unwrap();
    assert_eq!((last.x, last.y), (sc.goal.x, sc.goal.y), "ends exactly at the goal");
    let mut sum = 0.0;
    for i in 0..rec.steps.len() - 1 {
        let (a, b) = (&rec.steps[i], &rec.steps[i + 1]);
        let r = half_width(sc, &a.configuration);
        let len = a.pos().dist(b.pos());
        assert!(len <= 0.5, "step {i} is {len} m long");
        assert!(b.t >= a.t, "time goes back at step {i}");
        let c = w.segment_clearance(a.pos(), b.pos());
        assert!(
            c >= r - 1e-9,
            "segment {i} ({:?} -> {:?}) in {} has clearance {c} < {r}",
            a.pos(),
            b.pos(),
            a.configuration
        );
        sum += len;
    }
    assert!((sum - rec.path_length).abs() <= 1e-9 * (1.0 + sum), "path_length {} vs sum {sum}", rec.path_length);
    for tr in &rec.transformations {
        let p = rec.steps[tr.step].pos();
        let need = half_width(sc, &tr.from).max(half_width(sc, &tr.to));
        let c = w.clearance(p);
        assert!(c >= need - 1e-9, "transformation at step {} ({p:?}) has clearance {c} < {need}", tr.step);
        assert!(sc.configurations.contains(&tr.to));
    }
    let path = shortest_path(sc, opts).unwrap();
    assert!((path.length - rec.path_length).abs() <= 1e-9 * (1.0 + sum));
    if opts.objective == Objective::Time {
        assert!(
            (path.cost - rec.travel_time).abs() <= 1e-6 * (1.0 + path.cost),
            "cost {} vs travel time {}",
            path.cost,
            rec.travel_time
        );
    }
    check_path(sc, &path);
}

/// The same check on the raw path.
fn check_path(sc: &Scenario, p: &ReferencePath) {
    assert_eq!(p.points.len(), p.configs.len() + 1);
    assert_eq!(p.points[0], sc.start);
    assert_eq!(*p.points.last().unwrap(), sc.goal);
    let allowed = sc.allowed();
    let mut prev = 0;
    let mut len = 0.0;
    for (i, &c) in p.configs.iter().enumerate() {
        let r = allowed[c].half_width;
        let (a, b) = (p.points[i], p.points[i + 1]);
        assert!(sc.world.segment_clearance(a, b) >= r - 1e-9);
        if c != prev {
            assert!(sc.world.clearance(a) >= r.max(allowed[prev].half_width) - 1e-9);
        }
        prev = c;
        len += a.dist(b);
    }
    assert!((len - p.length).abs() < 1e-9 * (1.0 + len));
}

fn run(sc: &Scenario, opts: &ReferenceOptions) -> RunRecord {
    let rec = plan_reference(sc, opts);
    check_record(sc, &rec, opts);
    rec
}

fn length_opts() -> ReferenceOptions {
    ReferenceOptions::default()
}

fn time_opts() -> ReferenceOptions {
    ReferenceOptions { objective: Objective::Time, ..ReferenceOptions::default() }
}

/// Length from `p` around the circle of radius `r` about the top-left corner `c` of a box,
/// to the top of the circle: the tangent plus the arc (the tangent touches the arc's
/// upper-left quarter).
fn tangent_and_arc(p: Vec2, c: Vec2, r: f64) -> f64 {
    let d = p - c;
    let dist = d.norm();
    let mut ang = d.angle();
    if ang < 0.0 {
        ang += 2.0 * PI;
    }
    let psi = ang - (r / dist).acos();
    assert!(psi > PI / 2.0 && psi < PI, "geometry as assumed");
    (dist * dist - r * r).sqrt() + r * (psi - PI / 2.0)
}

fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want, "{what}: got {got}, want {want} (within {:.2}%)", rel * 100.0);
}

#[test]
fn empty_world_is_a_straight_line() {
    let (s, g) = (v(2.0, 5.0), v(18.0, 3.0));
    for configs in [&["T"][..], &["d"], &["L"], &["R"], &["T", "d", "L"], &["L", "T"]] {
        let sc = scenario([0.0, 0.0, 20.0, 10.0], s, g, &[], configs);
        let rec = run(&sc, &length_opts());
        assert_close(rec.path_length, s.dist(g), 1e-12, "straight");
        assert!(rec.transformations.is_empty(), "no needless transformation");
        assert_eq!(rec.steps.len(), (s.dist(g) / 0.45).ceil() as usize + 1);
        let h = (g - s).angle();
        // each pose has the heading it arrived with; the start's is the scenario's
        assert_eq!(rec.steps[0].heading, sc.start_heading);
        assert!(rec.steps[1..].iter().all(|st| (st.heading - h).abs() < 1e-12));
        let speed = sc.robot.get(configs[0]).unwrap().speed;
        assert_close(rec.travel_time, s.dist(g) / speed, 1e-12, "time");
        run(&sc, &time_opts());
    }
}

#[test]
fn one_box_matches_two_tangents_and_arcs() {
    let (s, g) = (v(-5.0, 0.0), v(5.0, 0.0));
    for (name, r) in [("T", 0.45), ("d", 0.30), ("L", 0.18), ("R", 0.6)] {
        let sc = scenario([-10.0, -10.0, 10.0, 10.0], s, g, &[rect(-1.0, -1.0, 1.0, 1.0)], &[name]);
        let want = 2.0 * tangent_and_arc(s, v(-1.0, 1.0), r) + 2.0;
        let rec = run(&sc, &length_opts());
        assert!(rec.path_length >= want * (1.0 - 1e-9), "{name}: {} below the exact optimum {want}", rec.path_length);
        assert_close(rec.path_length, want, 0.005, name);
        // finer arcs get closer
        let fine = shortest_path(&sc, &ReferenceOptions { arc_step_deg: 2.0, ..length_opts() }).unwrap();
        assert_close(fine.length, want, 0.0005, "2-degree arcs");
    }
    // a rotated (diamond) box and a clockwise polygon: still clear and close to the symmetric value
    let diamond = vec![v(0.0, -1.5), v(-1.5, 0.0), v(0.0, 1.5), v(1.5, 0.0)];
    let sc = scenario([-10.0, -10.0, 10.0, 10.0], s, g, &[diamond], &["T"]);
    let rec = run(&sc, &length_opts());
    assert!(rec.path_length > 10.0);
}

/// A wall at x = 10..11 with three gaps on the way from (2, 10) to (20, 10): 0.5 m on the
/// line (only L), 0.7 m 3 m off it (d and L), 2 m 6 m off it (all).
fn three_gaps() -> (Vec<Vec<Vec2>>, [f64; 4]) {
    let obs = vec![
        rect(10.0, 0.0, 11.0, 9.75),
        rect(10.0, 10.25, 11.0, 13.0),
        rect(10.0, 13.7, 11.0, 16.0),
        rect(10.0, 18.0, 11.0, 20.0),
    ];
    (obs, [0.0, 0.0, 22.0, 20.0])
}

/// Where the path crosses x = 10.5.
fn crossing_y(p: &ReferencePath) -> f64 {
    for w in p.points.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a.x - 10.5) * (b.x - 10.5) <= 0.0 && a.x != b.x {
            return a.y + (b.y - a.y) * (10.5 - a.x) / (b.x - a.x);
        }
    }
    panic!("the path does not cross the wall");
}

#[test]
fn wall_with_gaps_each_configuration_takes_the_gap_it_fits() {
    let (obs, b) = three_gaps();
    let (s, g) = (v(2.0, 10.0), v(20.0, 10.0));
    // the goal mirrored about the wall's middle, x = 10.5, to use the left corner's formula
    let gm = v(21.0 - g.x, g.y);
    let d_len = tangent_and_arc(s, v(10.0, 13.0), 0.30) + tangent_and_arc(gm, v(10.0, 13.0), 0.30) + 1.0;
    let t_len = tangent_and_arc(s, v(10.0, 16.0), 0.45) + tangent_and_arc(gm, v(10.0, 16.0), 0.45) + 1.0;
    let cases: [(&[&str], f64, (f64, f64)); 6] = [
        (&["L"], 18.0, (9.75, 10.25)),
        (&["d"], d_len, (13.0, 13.7)),
        (&["T"], t_len, (16.0, 18.0)),
        (&["T", "d"], d_len, (13.0, 13.7)),
        (&["T", "d", "L"], 18.0, (9.75, 10.25)),
        (&["d", "T"], d_len, (13.0, 13.7)),
    ];
    for (configs, want, (y0, y1)) in cases {
        let sc = scenario(b, s, g, &obs, configs);
        let rec = run(&sc, &length_opts());
        assert_close(rec.path_length, want, 0.005, &format!("{configs:?}"));
        assert!(rec.path_length >= want * (1.0 - 1e-9));
        let p = shortest_path(&sc, &length_opts()).unwrap();
        let y = crossing_y(&p);
        assert!(y > y0 && y < y1, "{configs:?} crosses at y = {y}, not in the gap {y0}..{y1}");
    }
    // with T first and d allowed, the robot changes to d at the start
    let sc = scenario(b, s, g, &obs, &["T", "d"]);
    let rec = run(&sc, &length_opts());
    assert_eq!(rec.transformations.len(), 1);
    assert_eq!(rec.transformations[0].step, 1);
    assert_eq!(rec.steps[1].pos(), s);
    assert_eq!(rec.configurations_used(), vec!["T".to_string(), "d".to_string()]);
}

#[test]
fn only_the_narrowest_can_cross() {
    let obs = vec![rect(10.0, 0.0, 11.0, 9.75), rect(10.0, 10.25, 11.0, 20.0)];
    let b = [0.0, 0.0, 22.0, 20.0];
    let (s, g) = (v(2.0, 10.0), v(20.0, 10.0));
    for configs in [&["T"][..], &["d"], &["T", "d"], &["R", "T", "d"]] {
        let sc = scenario(b, s, g, &obs, configs);
        assert!(shortest_path(&sc, &length_opts()).is_none());
        let rec = run(&sc, &length_opts());
        assert_eq!(rec.outcome, Outcome::Unreachable);
        assert_eq!(rec.steps.len(), 1);
        assert_eq!(plan_reference(&sc, &time_opts()).outcome, Outcome::Unreachable);
    }
    let sc = scenario(b, s, g, &obs, &["T", "L"]);
    let rec = run(&sc, &length_opts());
    assert_close(rec.path_length, 18.0, 1e-9, "straight through");
    assert_eq!(rec.configurations_used(), vec!["T".to_string(), "L".to_string()]);

    // quickest: T up to the gap, L through it, T again. The best change points are where
    // the line y = 10 leaves T's free space: x = 10 - sqrt(0.45^2 - 0.25^2) and its mirror.
    let rec = run(&sc, &time_opts());
    assert_eq!(rec.transformations.len(), 2, "{:?}", rec.transformations);
    assert_eq!(rec.transformations[0].to, "L");
    assert_eq!(rec.transformations[1].to, "T");
    let x1 = 10.0 - (0.45f64.powi(2) - 0.25f64.powi(2)).sqrt();
    let x2 = 21.0 - x1;
    let want = (x1 - 2.0 + 20.0 - x2) / 0.6 + (x2 - x1) / 0.4 + 2.0 * 2.0;
    assert!(rec.travel_time >= want * (1.0 - 1e-9), "{} below the optimum {want}", rec.travel_time);
    assert_close(rec.travel_time, want, 0.002, "quickest time");
    // and that beats doing it all in L
    assert!(rec.travel_time < 2.0 + 18.0 / 0.4);
}

#[test]
fn time_objective_prefers_the_fast_detour_when_it_pays() {
    let sc = Scenario::from_file(&world_file("two-gaps.toml")).unwrap();
    let rec = run(&sc, &time_opts());
    // T around through the far gap (19.36 m at 0.6 m/s) beats d or L through the near one
    assert!(rec.transformations.is_empty());
    assert_close(rec.travel_time, 19.360 / 0.6, 0.005, "T all the way");
    // with a slow T, the near gap in d wins
    let mut slow = sc.clone();
    slow.robot.configurations.iter_mut().find(|c| c.name == "T").unwrap().speed = 0.2;
    let rec = run(&slow, &time_opts());
    assert_eq!(rec.configurations_used(), vec!["T".to_string(), "d".to_string()]);
    // a long transformation makes staying in T best again
    let rec = run(&slow, &ReferenceOptions { transform_time: 100.0, ..time_opts() });
    assert!(rec.transformations.is_empty());
}

/// The shared worlds' table (`/work/shared/worlds/README.md`: shortest lengths for a disc
/// of each half-width, computed independently, accurate to about 0.2%), per configuration
/// (L, d, T). The worlds are the copies in `scenarios/`.
const TABLE: [(&str, [f64; 3]); 2] =
    [("two-gaps.toml", [18.000, 18.000, 19.360]), ("slalom.toml", [24.629, 24.702, 24.798])];

#[test]
fn shared_worlds_match_the_readme_table() {
    for (file, lens) in TABLE {
        let sc = Scenario::from_file(&world_file(file)).unwrap();
        for (name, want) in ["L", "d", "T"].into_iter().zip(lens) {
            let one = with(&sc, &[name]);
            let rec = run(&one, &length_opts());
            eprintln!(
                "{file} {name}: {:.4} (README {want:.3}, {:+.3}%)",
                rec.path_length,
                (rec.path_length / want - 1.0) * 100.0
            );
            assert_close(rec.path_length, want, 0.005, &format!("{file} {name}"));
            assert_close(optimal_length(&one).unwrap(), want, 0.005, "optimal_length");
        }
        let all = with(&sc, &["T", "d", "L"]);
        let rec = run(&all, &length_opts());
        eprintln!(
            "{file} T,d,L: {:.4} (README {:.3}, {:+.3}%), configurations used {:?}",
            rec.path_length,
            lens[0],
            (rec.path_length / lens[0] - 1.0) * 100.0,
            rec.configurations_used()
        );
        assert_close(rec.path_length, lens[0], 0.005, &format!("{file} T,d,L"));
        run(&all, &time_opts());
        // as the file says (T, d, L by default)
        run(&sc, &length_opts());
    }
}

#[test]
fn unreachable_is_quick() {
    // a 0.3 m gap: too narrow for every configuration (L needs 0.36 m)
    let obs = vec![rect(10.0, 0.0, 11.0, 9.85), rect(10.0, 10.15, 11.0, 20.0)];
    let sc = scenario([0.0, 0.0, 22.0, 20.0], v(2.0, 10.0), v(20.0, 10.0), &obs, &["T", "d", "L"]);
    let t0 = std::time::Instant::now();
    let rec = plan_reference(&sc, &length_opts());
    let rec_t = plan_reference(&sc, &time_opts());
    let dt = t0.elapsed();
    assert_eq!(rec.outcome, Outcome::Unreachable);
    assert_eq!(rec_t.outcome, Outcome::Unreachable);
    assert_eq!(rec.steps.len(), 1);
    assert_eq!(rec.path_length, 0.0);
    assert!(dt.as_millis() < 500, "took {dt:?}");
    check_record(&sc, &rec, &length_opts());
}

#[test]
fn start_at_goal_and_obstacles_on_the_walls() {
    let sc = scenario([0.0, 0.0, 10.0, 10.0], v(5.0, 5.0), v(5.0, 5.0), &[], &["T"]);
    let rec = run(&sc, &length_opts());
    assert_eq!(rec.outcome, Outcome::Reached);
    assert_eq!(rec.steps.len(), 1);
    // a U-shaped (non-convex) obstacle touching the bottom wall, start inside the U
    let u =
        vec![v(3.0, 0.0), v(7.0, 0.0), v(7.0, 6.0), v(6.0, 6.0), v(6.0, 1.0), v(4.0, 1.0), v(4.0, 6.0), v(3.0, 6.0)];
    let sc = scenario([0.0, 0.0, 10.0, 10.0], v(5.0, 2.0), v(9.0, 1.0), &[u], &["T", "L"]);
    let rec = run(&sc, &length_opts());
    assert_eq!(rec.outcome, Outcome::Reached);
    assert!(rec.path_length > 4.0 + 5.0, "up out of the U and down again");
    run(&sc, &time_opts());
}

/// A random world of boxes, rotated rectangles, L-shapes and triangles (overlaps allowed).
fn random_world(rng: &mut ChaCha8Rng, n: usize, w: f64, h: f64) -> Vec<Vec<Vec2>> {
    let mut out = Vec::new();
    for _ in 0..n {
        let c = v(rng.gen_range(1.0..w - 1.0), rng.gen_range(1.0..h - 1.0));
        let ang: f64 = rng.gen_range(0.0..PI);
        let (sx, sy) = (rng.gen_range(0.2..1.5), rng.gen_range(0.2..1.5));
        let local: Vec<Vec2> = match rng.gen_range(0..4) {
            0 => vec![v(-sx, -sy), v(sx, -sy), v(sx, sy), v(-sx, sy)],
            1 => vec![v(-sx, -sy), v(sx, -sy), v(sx, -sy + 0.4), v(-sx + 0.4, -sy + 0.4), v(-sx + 0.4, sy), v(-sx, sy)],
            2 => vec![v(-sx, -sy), v(sx, -sy * 0.5), v(-sx * 0.2, sy)],
            _ => (0..5).map(|i| Vec2::from_angle(i as f64 * 2.0 * PI / 5.0) * sx.max(sy)).collect(),
        };
        let axis_aligned = out.len() % 2 == 0;
        let rot = if axis_aligned { 0.0 } else { ang };
        let (s, co) = rot.sin_cos();
        let pts: Vec<Vec2> = local.iter().map(|p| c + v(p.x * co - p.y * s, p.x * s + p.y * co)).collect();
        if pts.iter().all(|p| p.x > 0.0 && p.x < w && p.y > 0.0 && p.y < h) {
            out.push(pts);
        }
    }
    out
}

fn random_scenario(seed: u64, n: usize) -> Option<Scenario> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (20.0, 12.0);
    let obs = random_world(&mut rng, n, w, h);
    let s = v(rng.gen_range(0.7..w - 0.7), rng.gen_range(0.7..h - 0.7));
    let g = v(rng.gen_range(0.7..w - 0.7), rng.gen_range(0.7..h - 0.7));
    let all = ["T", "d", "L", "R"];
    let k = rng.gen_range(1..=3);
    let mut configs: Vec<&str> = Vec::new();
    while configs.len() < k {
        let c = all[rng.gen_range(0..all.len())];
        if !configs.contains(&c) {
            configs.push(c);
        }
    }
    try_scenario([0.0, 0.0, w, h], s, g, &obs, &configs)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, max_global_rejects: 100_000, ..ProptestConfig::default() })]
    #[test]
    fn random_box_worlds_never_collide(seed in 0u64..1_000_000, n in 1usize..12, time in any::<bool>()) {
        let sc = random_scenario(seed, n);
        prop_assume!(sc.is_some());
        let sc = sc.unwrap();
        let opts = if time { time_opts() } else { length_opts() };
        let rec = plan_reference(&sc, &opts);
        check_record(&sc, &rec, &opts);
        if rec.outcome == Outcome::Reached {
            prop_assert!(rec.path_length >= sc.start.dist(sc.goal) * (1.0 - 1e-12));
            if time {
                // no slower than the best single configuration (changed to at the start)
                let path = shortest_path(&sc, &opts).unwrap();
                for (c, name) in sc.configurations.iter().enumerate() {
                    let conf = sc.robot.get(name).unwrap();
                    // (only where it can stand at the start and at the goal)
                    let Ok(alone) = sc.clone().with_configurations(std::slice::from_ref(name)) else {
                        continue;
                    };
                    if let Some(l) = optimal_length(&alone) {
                        let t = l / conf.speed + if c == 0 { 0.0 } else { opts.transform_time };
                        prop_assert!(path.cost <= t * (1.0 + 1e-9), "time {} > {t} of {name} alone", path.cost);
                    }
                }
            }
            // coarse and fine arcs agree (nothing missed by the tangent candidates)
            if !time {
                let fine = shortest_path(&sc, &ReferenceOptions { arc_step_deg: 3.0, ..length_opts() }).unwrap();
                prop_assert!((fine.length - rec.path_length).abs() <= 0.005 * rec.path_length,
                    "10 deg {} vs 3 deg {}", rec.path_length, fine.length);
            }
        }
    }
}

/// Shortest path on a 16-connected grid of spacing `h` (every edge checked for clearance):
/// an independent upper bound (up to the grid's detour) on the optimum.
fn grid_length(sc: &Scenario, r: f64, h: f64) -> Option<f64> {
    let b = sc.world.bounds;
    let nx = ((b.max.x - b.min.x) / h).floor() as i64;
    let ny = ((b.max.y - b.min.y) / h).floor() as i64;
    let pos = |i: i64, j: i64| v(b.min.x + i as f64 * h, b.min.y + j as f64 * h);
    let n = ((nx + 1) * (ny + 1)) as usize;
    let free: Vec<bool> =
        (0..n).map(|k| sc.world.clearance(pos(k as i64 % (nx + 1), k as i64 / (nx + 1))) >= r).collect();
    let mut dist = vec![f64::INFINITY; n + 1];
    let goal_id = n;
    let mut heap = std::collections::BinaryHeap::new();
    // start: connect to grid points within 2 h
    for k in 0..n {
        let p = pos(k as i64 % (nx + 1), k as i64 / (nx + 1));
        if free[k] && p.dist(sc.start) <= 2.0 * h && sc.world.segment_clearance(sc.start, p) >= r {
            dist[k] = p.dist(sc.start);
            heap.push(std::cmp::Reverse((dist[k].to_bits(), k)));
        }
    }
    let moves: Vec<(i64, i64)> = (-2i64..=2)
        .flat_map(|a| (-2i64..=2).map(move |b| (a, b)))
        .filter(|&(a, b)| {
            (a, b) != (0, 0)
                && (a.abs() + b.abs() < 4)
                && !(a.abs() == 2 && b == 0)
                && !(b.abs() == 2 && a == 0)
                && !(a.abs() == 2 && b.abs() == 2)
        })
        .collect();
    let mut done = vec![false; n + 1];
    while let Some(std::cmp::Reverse((d, k))) = heap.pop() {
        let d = f64::from_bits(d);
        if done[k] {
            continue;
        }
        done[k] = true;
        if k == goal_id {
            return Some(d);
        }
        let (i, j) = (k as i64 % (nx + 1), k as i64 / (nx + 1));
        let p = pos(i, j);
        if p.dist(sc.goal) <= 2.0 * h && sc.world.segment_clearance(p, sc.goal) >= r {
            let c = d + p.dist(sc.goal);
            if c < dist[goal_id] {
                dist[goal_id] = c;
                heap.push(std::cmp::Reverse((c.to_bits(), goal_id)));
            }
        }
        for &(a, b2) in &moves {
            let (i2, j2) = (i + a, j + b2);
            if i2 < 0 || j2 < 0 || i2 > nx || j2 > ny {
                continue;
            }
            let k2 = (j2 * (nx + 1) + i2) as usize;
            if !free[k2] || done[k2] {
                continue;
            }
            let q = pos(i2, j2);
            let c = d + p.dist(q);
            if c < dist[k2] && sc.world.segment_clearance(p, q) >= r {
                dist[k2] = c;
                heap.push(std::cmp::Reverse((c.to_bits(), k2)));
            }
        }
    }
    None
}

#[test]
fn no_grid_path_is_shorter() {
    let mut checked = 0;
    for seed in 0..40u64 {
        if checked == 4 {
            break;
        }
        let Some(sc) = random_scenario(1000 + seed, 10) else {
            continue;
        };
        let name = sc.configurations[0].clone();
        let one = with(&sc, &[&name]);
        let r = half_width(&one, &name);
        let ours = optimal_length(&one);
        let grid = grid_length(&one, r, 0.1);
        match (ours, grid) {
            (Some(a), Some(b)) => {
                // our path is within 0.3% of the optimum, the grid's is not shorter than it
                assert!(a <= b * 1.003 + 1e-9, "seed {seed}: ours {a} > grid {b}");
                // and the grid's detour is bounded (sanity of the comparison)
                assert!(b <= a * 1.08 + 0.5, "seed {seed}: grid {b} far above ours {a}");
                checked += 1;
            }
            (None, None) => {}
            (a, b) => {
                // the grid may miss passages narrower than its spacing allows; we must not
                assert!(a.is_some(), "seed {seed}: grid found {b:?}, we found none");
            }
        }
    }
    assert!(checked >= 2);
}

/// Worlds the property test once found wrong: a passage between two vertices barely wider
/// than the disc (closed by a 10-degree circumscribed polygon), and goals at clearance
/// about r from a vertex (inside the polygon's sliver).
#[test]
fn found_by_the_property_test() {
    for (seed, n) in [(9169, 10), (863492, 11), (427250, 3)] {
        let sc = random_scenario(seed, n).unwrap();
        let coarse = run(&sc, &length_opts());
        let fine = shortest_path(&sc, &ReferenceOptions { arc_step_deg: 2.0, ..length_opts() }).unwrap();
        assert_close(coarse.path_length, fine.length, 0.003, &format!("seed {seed}"));
    }
}

#[test]
fn pinch_between_two_corners() {
    // A fills the lower left, B the upper right; they leave only the neck between the
    // corners (0, 0) and (c, c), of width w
    for (w, open) in [(0.6 + 1e-4, true), (0.6 - 1e-4, false), (0.6 + 0.05, true)] {
        let c = w / 2f64.sqrt();
        let obs = vec![rect(-5.0, -5.0, 0.0, 0.0), rect(c, c, 5.0, 5.0)];
        let sc = scenario([-5.0, -5.0, 5.0, 5.0], v(-3.0, 3.0), v(3.0, -3.0), &obs, &["d"]);
        let rec = run(&sc, &length_opts());
        assert_eq!(rec.outcome == Outcome::Reached, open, "neck {w}");
        if open {
            // through the neck's middle, whose clearance is w / 2
            let want = 2.0 * (18.0 + c * c / 2.0).sqrt();
            assert!(rec.path_length >= want * (1.0 - 1e-3));
            assert_close(rec.path_length, want, 0.005, "through the neck");
        }
    }
}

#[test]
fn start_and_goal_on_the_grown_boundary() {
    for r_name in ["T", "d", "L"] {
        let r = match r_name {
            "T" => 0.45,
            "d" => 0.30,
            _ => 0.18,
        };
        // clearance r (just above, for the scenario check) from the box's top-right corner
        let on = v(1.0, 1.0) + v(1.0, 1.0) * ((r + 1e-12) / 2f64.sqrt());
        let far = v(-5.0, 0.0);
        let want = r * PI / 4.0 + 2.0 + tangent_and_arc(far, v(-1.0, 1.0), r);
        for (s, g) in [(on, far), (far, on)] {
            let sc = scenario([-10.0, -10.0, 10.0, 10.0], s, g, &[rect(-1.0, -1.0, 1.0, 1.0)], &[r_name]);
            let rec = run(&sc, &length_opts());
            assert_eq!(rec.outcome, Outcome::Reached);
            assert!(rec.path_length >= want * (1.0 - 1e-9));
            assert_close(rec.path_length, want, 0.005, "around from the boundary");
        }
    }
}

/// A path longer than the step budget is cut there, with outcome `timeout` (a path across
/// a 10 000 km arena made a 5 GB record).
#[test]
fn a_record_past_its_step_budget_is_cut_with_a_timeout() {
    let sc = scenario([0.0, 0.0, 2000.0, 20.0], v(5.0, 10.0), v(1995.0, 10.0), &[], &["T"]);
    let full = plan_reference(&sc, &ReferenceOptions::default());
    assert_eq!(full.outcome, Outcome::Reached);
    assert!(full.steps.len() > 4000, "{}", full.steps.len());
    let cut = plan_reference(&sc, &ReferenceOptions { max_steps: Some(100), ..ReferenceOptions::default() });
    assert_eq!(cut.outcome, Outcome::Timeout);
    assert_eq!(cut.steps.len(), 101);
    assert_eq!(cut.steps[..], full.steps[..101]);
}
