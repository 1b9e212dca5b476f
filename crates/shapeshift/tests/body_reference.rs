//! The body-aware reference planner (`reference-body`): its records pass the auditor's body
//! model on every built-in scenario and on seeded random worlds, it is never shorter than
//! the disc reference (a lower bound), and a long body that cannot turn where a disc can is
//! routed another way or not at all.

use shapeshift::baselines::body_reference::{body_path, plan_body_reference, BodyReferenceOptions, NoBodyPath};
use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::baselines::reference::{shortest_path, Objective, ReferenceOptions};
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::verify::verify;
use shapeshift::scenario::Scenario;

/// The record's length, plus what it stops short of the goal.
fn to_goal(sc: &Scenario, rec: &RunRecord) -> f64 {
    rec.path_length + rec.steps.last().unwrap().pos().dist(sc.goal)
}

/// A reached, body-clean record no shorter than the disc reference's path (a lower bound
/// for bodies at least as long as they are wide; the tolerance leaves room for T, whose
/// half-length is less than its half-width, and for the record's rounding).
fn check_reached(sc: &Scenario, rec: &RunRecord, what: &str) {
    assert_eq!(rec.planner, "reference-body");
    assert_eq!(rec.outcome, Outcome::Reached, "{what}");
    let v = verify(sc, rec);
    assert!(v.is_empty(), "{what}: {v:?}");
    let disc = shortest_path(sc, &ReferenceOptions::default()).expect("the disc reference reaches it").length;
    assert!(to_goal(sc, rec) >= disc - 0.02, "{what}: {} < disc {disc}", to_goal(sc, rec));
}

#[test]
fn every_builtin_scenario_gives_a_body_clean_path_no_shorter_than_the_discs() {
    for name in shapeshift::scenario::builtin::names() {
        let sc = shapeshift::scenario::builtin::get(name).unwrap();
        let rec = plan_body_reference(&sc, &BodyReferenceOptions::default());
        check_reached(&sc, &rec, name);
        // each step's heading is the body's during the drive into it: along the step
        for w in rec.steps.windows(2) {
            let d = w[1].pos() - w[0].pos();
            if d.norm() > 1e-9 {
                let off = (d.angle() - w[1].heading).sin().abs();
                assert!(off < 1e-9, "{name}: a step drives {off} off its heading");
            }
        }
    }
}

/// A seeded random world of 20 x 10 m with one barrier, at `density`, for `configs`.
fn small_world(density: f64, configs: &str, seed: u64, name: &str) -> Scenario {
    let spec = RandomSpec {
        width: 20.0,
        height: 10.0,
        density,
        barriers: 1,
        configurations: configs.split(',').map(String::from).collect(),
        ..RandomSpec::default()
    };
    generate(&spec, seed, name).unwrap().scenario
}

#[test]
fn seeded_random_worlds_give_body_clean_records() {
    let mut reached = 0;
    let mut runs = 0;
    for (k, (density, configs)) in [(0.05, "T,d,L"), (0.10, "T,d,L"), (0.10, "T,d"), (0.15, "T,d")].iter().enumerate() {
        for seed in 0..3u64 {
            let name = format!("small-{k}-s{seed}");
            let sc = small_world(*density, configs, seed, &name);
            let rec = plan_body_reference(&sc, &BodyReferenceOptions::default());
            runs += 1;
            match rec.outcome {
                Outcome::Reached => {
                    check_reached(&sc, &rec, &name);
                    reached += 1;
                }
                Outcome::Unreachable => {
                    assert_eq!(rec.steps.len(), 1, "{name}");
                    assert!(verify(&sc, &rec).is_empty(), "{name}");
                }
                o => panic!("{name}: outcome {o:?}"),
            }
        }
    }
    assert!(reached * 2 > runs, "reached {reached} of {runs}");
}

#[test]
fn on_an_empty_world_the_path_is_within_the_lattice_direction_error_of_the_line() {
    let sc = Scenario::from_toml(
        "name = \"empty\"\nbounds = [0.0, 0.0, 14.0, 9.0]\nstart = [1.5, 1.5]\ngoal = [12.0, 7.3]\nstart_heading = 1.0\n",
        "empty.toml",
    )
    .unwrap();
    let line = sc.start.dist(sc.goal);
    let coarse = BodyReferenceOptions { headings: 16, ..BodyReferenceOptions::default() };
    let path = body_path(&sc, &coarse).unwrap();
    assert!(path.exact_goal);
    // 16 headings: at most 1 / cos(half the widest angle between neighbours) = 1.0275
    let widest = (2.0f64.atan2(1.0) - 1.0f64.atan2(1.0)).max(1.0f64.atan2(2.0));
    assert!(path.length >= line - 1e-9 && path.length <= line / (widest / 2.0).cos() + 1e-9, "{}", path.length);
    let rec = plan_body_reference(&sc, &coarse);
    assert!((rec.path_length - path.length).abs() < 1e-9);
    assert!(verify(&sc, &rec).is_empty());
    // the default 32 headings come closer
    let fine = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
    assert!(fine.length <= path.length + 0.01 && fine.length <= line * 1.014, "{}", fine.length);
}

/// An L-shaped corridor 1 m wide: along x from the start, then up to the goal. A body
/// 0.3 x 2.6 m cannot go round its corner (at 45 degrees, straddling the corner, it has at
/// most 2.23 m; along the diagonal 1.41 m), one 0.6 x 0.8 m turns in it (a disc of 0.586 m
/// fits the corner, its half-diagonal and margin need 0.52 m); both fit the corridor lined
/// up.
fn corridor(configs: &str) -> Scenario {
    let text = format!(
        "name = \"corner\"
bounds = [0.5, 0.5, 5.0, 6.0]
start = [2.2, 1.0]
goal = [4.5, 4.5]
start_heading = 0.0
configurations = [{configs}]
[[obstacles]]
points = [[0.5, 1.5], [4.0, 1.5], [4.0, 6.0], [0.5, 6.0]]
[robot]
[[robot.configuration]]
name = \"d\"
half_width = 0.3
half_length = 0.4
speed = 0.5
[[robot.configuration]]
name = \"L\"
half_width = 0.15
half_length = 1.3
speed = 0.4
"
    );
    Scenario::from_toml(&text, "corner.toml").unwrap()
}

#[test]
fn a_long_body_that_cannot_turn_where_a_disc_can_is_routed_otherwise_or_not_at_all() {
    // the disc of L's half-width goes round the corner; L's body cannot
    let only_l = corridor("\"L\"");
    assert!(shortest_path(&only_l, &ReferenceOptions::default()).is_some());
    let why = body_path(&only_l, &BodyReferenceOptions::default()).unwrap_err();
    assert!(matches!(why, NoBodyPath::Unreachable { .. }), "{why}");
    let rec = plan_body_reference(&only_l, &BodyReferenceOptions::default());
    assert_eq!((rec.outcome, rec.steps.len()), (Outcome::Unreachable, 1));
    // d turns in the corner
    let only_d = corridor("\"d\"");
    check_reached(&only_d, &plan_body_reference(&only_d, &BodyReferenceOptions::default()), "d");
    // starting as L, the robot changes to d before the corner (the disc reference, which
    // needs no change, stays L all the way)
    let both = corridor("\"L\", \"d\"");
    let disc = shortest_path(&both, &ReferenceOptions::default()).unwrap();
    assert_eq!(disc.transformations(), 0);
    let rec = plan_body_reference(&both, &BodyReferenceOptions::default());
    check_reached(&both, &rec, "L, d");
    assert!(!rec.transformations.is_empty());
    let corner = shapeshift::geometry::Vec2::new(4.5, 1.0);
    let nearest = rec.steps.iter().min_by(|a, b| a.pos().dist(corner).total_cmp(&b.pos().dist(corner))).unwrap();
    assert_eq!(nearest.configuration, "d");
}

#[test]
fn the_time_objective_and_the_budgets_give_clean_records() {
    let sc = shapeshift::scenario::builtin::get("two-gaps").unwrap();
    let opts = BodyReferenceOptions { objective: Objective::Time, ..BodyReferenceOptions::default() };
    let rec = plan_body_reference(&sc, &opts);
    assert_eq!(rec.outcome, Outcome::Reached);
    assert!(verify(&sc, &rec).is_empty());
    let length = plan_body_reference(&sc, &BodyReferenceOptions::default());
    let changes = |r: &RunRecord| r.transformations.len() as f64;
    assert!(rec.travel_time <= length.travel_time + 2.0 * changes(&length) + 1e-6);
    // a budget of ten states runs out: timeout, the start as the only step
    let tight = BodyReferenceOptions { max_expansions: 10, ..BodyReferenceOptions::default() };
    let rec = plan_body_reference(&sc, &tight);
    assert_eq!((rec.outcome, rec.steps.len()), (Outcome::Timeout, 1));
    assert!(verify(&sc, &rec).is_empty());
    let rec =
        plan_body_reference(&sc, &BodyReferenceOptions { time_limit: Some(0.0), ..BodyReferenceOptions::default() });
    assert_eq!(rec.outcome, Outcome::Timeout);
    // the record's step budget cuts the path
    let cut = plan_body_reference(&sc, &BodyReferenceOptions { max_steps: Some(5), ..BodyReferenceOptions::default() });
    assert_eq!((cut.outcome, cut.steps.len()), (Outcome::Timeout, 5));
    // nonsense options give a reason, not a panic
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let o = BodyReferenceOptions { spacing: bad, ..BodyReferenceOptions::default() };
        assert!(matches!(body_path(&sc, &o), Err(NoBodyPath::Invalid(_))));
        assert_eq!(plan_body_reference(&sc, &o).outcome, Outcome::Unreachable);
    }
}

/// With states that know the body's facing (32 headings: 16 axes, each either way), a
/// start may turn onto any of them: a body already facing its target along a heading of
/// the lower half-plane drives straight off, with no turn at all.
#[test]
fn a_facing_aware_start_drives_off_along_any_of_its_axes() {
    use shapeshift::baselines::body_reference::{search, BodyTask};
    use shapeshift::geometry::{Aabb, Pose, Vec2};
    use shapeshift::world::robot::Robot;
    use shapeshift::world::World;
    let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 20.0) }, vec![]);
    let robot = Robot::default();
    let opts = BodyReferenceOptions { reverse_cost: Some(2.0), ..BodyReferenceOptions::default() };
    let start = Vec2::new(10.0, 10.0);
    // lattice directions of the lower half-plane (the second facing of an axis) and 180 degrees
    for (x, y) in [(3, -2), (1, -3), (0, -1), (-2, -1), (-1, 0), (2, -3)] {
        let dir = Vec2::new(x as f64, y as f64);
        let goal = start + dir * (0.1 * 12.0);
        let task = BodyTask {
            world: &world,
            configurations: vec![robot.get("T").unwrap()],
            start: Pose { pos: start, heading: dir.angle() },
            start_configuration: 0,
            goal,
            goal_tolerance: 0.05,
            margin: 0.02,
            narrow_cost: 0.0,
            step_lengths: None,
        };
        let path = search(&task, &opts).unwrap();
        assert!((path.length - goal.dist(start)).abs() < 1e-9, "({x}, {y}): {}", path.length);
        // no turn paid (a turn costs 1 mm): the cost is the length, to the micrometres it is counted in
        assert!((path.cost - path.length).abs() < 1e-4, "({x}, {y}): cost {} length {}", path.cost, path.length);
    }
}

#[test]
fn with_shortcuts_a_path_in_the_open_is_the_straight_line() {
    let sc = Scenario::from_toml(
        "name = \"empty\"\nbounds = [0.0, 0.0, 14.0, 9.0]\nstart = [1.5, 1.5]\ngoal = [12.0, 7.3]\nstart_heading = 1.0\n",
        "empty.toml",
    )
    .unwrap();
    let opts = BodyReferenceOptions { headings: 16, shortcut: true, ..BodyReferenceOptions::default() };
    let rec = plan_body_reference(&sc, &opts);
    assert_eq!(rec.outcome, Outcome::Reached);
    let line = sc.start.dist(sc.goal);
    assert!((rec.path_length - line).abs() < 1e-9, "{} against {line}", rec.path_length);
    assert!(verify(&sc, &rec).is_empty());
}

/// Shortcuts replace stretches of the lattice path by straight drives between the same
/// places, each checked with the body: never longer, still clean with the bodies, with
/// either kind of state (facing or not) and through the changes of configuration.
#[test]
fn shortcuts_never_lengthen_a_path_and_keep_it_body_clean() {
    let mut worlds: Vec<Scenario> =
        shapeshift::scenario::builtin::names().iter().map(|n| shapeshift::scenario::builtin::get(n).unwrap()).collect();
    for (k, (density, configs)) in [(0.10, "T,d,L"), (0.15, "T,d"), (0.15, "T,d,L")].iter().enumerate() {
        for seed in 0..3u64 {
            worlds.push(small_world(*density, configs, seed, &format!("small-{k}-s{seed}")));
        }
    }
    let (mut shorter, mut reached) = (0, 0);
    for sc in &worlds {
        for reverse_cost in [None, Some(2.0)] {
            let lattice = BodyReferenceOptions { reverse_cost, ..BodyReferenceOptions::default() };
            let straight = BodyReferenceOptions { shortcut: true, ..lattice.clone() };
            let (a, b) = (plan_body_reference(sc, &lattice), plan_body_reference(sc, &straight));
            let what = format!("{} {reverse_cost:?}", sc.name);
            assert_eq!(a.outcome, b.outcome, "{what}");
            assert!(verify(sc, &b).is_empty(), "{what}: {:?}", verify(sc, &b));
            if b.outcome == Outcome::Reached {
                reached += 1;
                assert!(b.path_length <= a.path_length + 1e-9, "{what}: {} > {}", b.path_length, a.path_length);
                let changes = |r: &RunRecord| {
                    r.transformations.iter().map(|t| (t.from.clone(), t.to.clone())).collect::<Vec<_>>()
                };
                assert_eq!(changes(&a), changes(&b), "{what}");
                shorter += usize::from(b.path_length < a.path_length - 1e-3);
            }
        }
    }
    assert!(shorter * 2 > reached, "shorter on {shorter} of {reached}");
}
