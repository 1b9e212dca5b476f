//! Sonar mode on the body route (`SonarOptions::body_route`): the main control module
//! drives the navigator's body route on its sonar memory (`Navigator::step_memory`), and
//! the runs measured clean arrive without the real bodies touching anything, audited on
//! the true poses.

mod common;

use common::{one_gap, GapWall};
use shapeshift::geometry::{Pose, Vec2};
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::navigator::{Navigator, SenseError};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
use shapeshift::run::verify::{verify_with, BodyModel};
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;
use shapeshift::sensing::sensors::SensorNoise;

fn body_route(noise: SensorNoise) -> SonarOptions {
    let mut so = SonarOptions::with_noise(noise);
    so.body_route = true;
    so
}

/// Runs `sc` on the body route with seed `seed` and asserts arrival and a clean audit
/// with the real bodies on the true poses; the record.
fn arrives_clean(sc: &Scenario, seed: u64, so: &SonarOptions) -> RunRecord {
    let run = run_sonar_with(sc, &RunOptions { seed, ..Default::default() }, so);
    let rec = &run.record;
    assert_eq!(rec.outcome, Outcome::Reached, "{} seed {seed}: {:?}", sc.name, rec.reason);
    let v = verify_with(sc, rec, BodyModel::Rectangle);
    assert!(v.is_empty(), "{} seed {seed}: {} violations, first: {}", sc.name, v.len(), v[0]);
    run.record
}

// Not every seed is clean: the long bodies touch walls the rangers had not seen when the
// path went there, or that the memory holds some centimetres off, on about one run in
// ten of the built-ins (docs/experiments.md, "Sonar mode on the body route"); these are
// seeds measured clean.

#[test]
fn the_body_route_in_sonar_mode_passes_a_gap_with_the_real_bodies() {
    // a wall across the world with a 0.9 m gap off the line: d and L fit, T does not
    let sc = one_gap(0.9, 2.5, &GapWall::ACROSS);
    arrives_clean(&sc, 0, &body_route(SensorNoise::realistic()));
}

#[test]
fn the_body_route_in_sonar_mode_arrives_on_two_gaps() {
    let sc = builtin::get("two-gaps").unwrap();
    arrives_clean(&sc, 3, &body_route(SensorNoise::realistic()));
}

/// A new plan that starts with a turn in place at the estimate (which moves with each fix
/// while the robot stands, away from the last pose handed out) is carried out as a turn:
/// taken for a drive of no length, the robot would never turn, and the next plan would
/// change body instead, standing below l1 until its time ran out.
#[test]
fn the_body_route_turns_where_a_new_plan_starts_with_a_turn() {
    let sc = builtin::get("paper-fig2").unwrap();
    arrives_clean(&sc, 9, &body_route(SensorNoise::realistic()));
}

/// paper-complex seed 0 and clutter seed 3 touched when the robot changed to a wider body
/// standing where its side rangers had not looked along the wider body's sides (L -> d -> T
/// in contact); the route now refuses such a widening until the space is looked at, and
/// both arrive clean.
#[test]
fn the_body_route_widens_only_where_the_rangers_looked() {
    let so = body_route(SensorNoise::realistic());
    arrives_clean(&builtin::get("paper-complex").unwrap(), 0, &so);
    arrives_clean(&builtin::get("clutter").unwrap(), 3, &so);
}

/// gap-ladder's 0.65 m gap is closed by a few centimetres at the route's margin once the
/// memory's spill at its edges is in: the route keeps everything it has seen and plans
/// closer to it (the recovery margin) before it plans on its recent hits alone. The other
/// way round, the recent hits showed holes in walls seen long ago, the robot went to try
/// each, and seed 0 ran out of its plans in front of the wall.
#[test]
fn the_body_route_tries_a_lower_margin_before_forgetting() {
    arrives_clean(&builtin::get("gap-ladder").unwrap(), 0, &body_route(SensorNoise::realistic()));
}

/// A 12 x 6 m world with a wall across it whose one slit (0.2 m) no body fits: the run
/// ends short of the target (`stuck`: on the memory's holes the whole way's search runs
/// out of states before it proves the target closed), the record saying why, without
/// touching anything.
#[test]
fn the_body_route_behind_a_closed_wall_ends_short_and_says_why() {
    let text = "name = \"closed\"\nbounds = [0.0, 0.0, 12.0, 6.0]\nstart = [2.0, 3.0]\ngoal = [10.0, 3.0]\nconfigurations = [\"T\", \"d\", \"L\"]\n\
                [[obstacles]]\npoints = [[6.0, 0.0], [6.2, 0.0], [6.2, 2.9], [6.0, 2.9]]\n\
                [[obstacles]]\npoints = [[6.0, 3.1], [6.2, 3.1], [6.2, 6.0], [6.0, 6.0]]\n";
    let sc = Scenario::from_toml(text, "closed.toml").unwrap();
    let run = run_sonar_with(&sc, &RunOptions::default(), &body_route(SensorNoise::realistic()));
    let rec = &run.record;
    assert!(matches!(rec.outcome, Outcome::Unreachable | Outcome::Stuck), "{:?}: {:?}", rec.outcome, rec.reason);
    let why = rec.reason.as_deref().unwrap_or("");
    assert!(why.starts_with("6 plans in a row found no path over the sonar memory"), "{why}");
    let v = verify_with(&sc, rec, BodyModel::Rectangle);
    assert!(v.is_empty(), "{} violations, first: {}", v.len(), v[0]);
}

/// The median over a run's steps of the true body's clearance from the world, metres.
fn median_clearance(sc: &Scenario, rec: &RunRecord) -> f64 {
    use shapeshift::geometry::{body_rect, distance2_rect_segment};
    let edges: Vec<_> = sc.world.obstacles.iter().flat_map(|o| o.edges()).collect();
    let per_step = rec.steps.iter().map(|st| {
        let c = sc.robot.get(&st.configuration).unwrap();
        let r = body_rect(st.pos(), st.heading, c.half_length, c.half_width);
        edges.iter().map(|&(a, b)| distance2_rect_segment(&r, a, b)).fold(f64::INFINITY, f64::min).sqrt()
    });
    common::median(per_step.collect())
}

/// paper-fig2 seed 1, with the margin of 0.09 m and narrow bodies priced as the oracle's
/// route prices them (0.001): the memory held the block's face below l2 some centimetres
/// inside the truth, and the shortest path hugs the memory at the margin. With room
/// (`route_room`) the path keeps clear where going round costs little: the run arrives
/// clean, and its bodies keep more from the world than without room.
#[test]
fn the_body_route_keeps_room_where_it_can() {
    let sc = builtin::get("paper-fig2").unwrap();
    let hugging = SonarOptions { route_margin: 0.09, route_narrow_cost: 0.001, ..body_route(SensorNoise::realistic()) };
    let so = SonarOptions { route_room: 0.2, ..hugging };
    let roomy = arrives_clean(&sc, 1, &so);
    let tight = SonarOptions { route_room: 0.0, ..so };
    let tight = run_sonar_with(&sc, &RunOptions { seed: 1, ..Default::default() }, &tight);
    let (a, b) = (median_clearance(&sc, &roomy), median_clearance(&sc, &tight.record));
    assert!(a > b + 0.02, "with room {a:.3} m, without {b:.3} m");
}

#[test]
fn the_body_route_needs_the_body_route_mode_and_plans_with_the_bodies() {
    let sc = builtin::get("two-gaps").unwrap();
    let so = body_route(SensorNoise::ideal());
    assert!(so.uses_body_route(&sc, &RunOptions::default()));
    assert!(so.plans_bodies(&sc, &RunOptions::default()));
    let local = RunOptions { route: Some(shapeshift::planning::route::RouteMode::Local), ..Default::default() };
    assert!(!so.uses_body_route(&sc, &local));
    assert!(!SonarOptions::default().uses_body_route(&sc, &RunOptions::default()));
    // the options read back
    let text = "body_route = true\nroute_margin = 0.12\nroute_room = 0.15\nroute_room_cost = 1.0\n";
    let read = SonarOptions::from_toml(text, "t.toml").unwrap();
    assert!(read.body_route && read.route_margin == 0.12);
    assert!(read.route_room == 0.15 && read.route_room_cost == 1.0);
    assert!(SonarOptions::from_toml("route_margin = -1.0\n", "t.toml").is_err());
    assert!(SonarOptions::from_toml("route_room = nan\n", "t.toml").is_err());
    assert!(SonarOptions::from_toml("route_room_cost = 20.0\n", "t.toml").is_err());
    let read = SonarOptions::from_toml("route_narrow_cost = 0.3\n", "t.toml").unwrap();
    assert!(read.route_narrow_cost == 0.3 && SonarOptions::default().route_narrow_cost == 0.1);
    for bad in ["-0.1", "11.0", "inf"] {
        assert!(SonarOptions::from_toml(&format!("route_narrow_cost = {bad}\n"), "t.toml").is_err(), "{bad}");
    }
}

/// The navigator's whole-memory entry: what is new is what was not in the last snapshot,
/// a segment that moves counts as new, a vanished one changes nothing, and bad input is
/// refused as step_sensed refuses it.
#[test]
fn step_memory_takes_a_snapshot_of_the_callers_map() {
    let sc = one_gap(1.5, 0.0, &GapWall::ACROSS);
    let mut nav = Navigator::new(&sc, &RunOptions::default()).unwrap();
    let v = Vec2::new;
    let mut pose = Pose { pos: sc.start, heading: sc.start_heading };
    // the wall beside the gap, as a map would hold it
    let wall = vec![(v(10.0, 0.0), v(10.0, 4.25)), (v(10.0, 5.75), v(10.0, 10.0))];
    let cmd = nav.step_memory(&pose, 0, &wall).unwrap();
    assert_eq!(nav.replans(), 1);
    pose = cmd.next.unwrap();
    // the same map, and one with a segment gone: no new plan
    nav.step_memory(&pose, 0, &wall).unwrap();
    nav.step_memory(&pose, 0, &wall[..1]).unwrap();
    assert_eq!(nav.replans(), 1);
    // something new across the way near ahead: planned again
    let mut blocked = wall.clone();
    blocked.push((v(3.0, 4.0), v(3.0, 6.0)));
    nav.step_memory(&pose, 0, &blocked).unwrap();
    assert_eq!(nav.replans(), 2);
    // asked to, it plans again on the same map
    nav.replan();
    nav.step_memory(&pose, 0, &blocked).unwrap();
    assert_eq!(nav.replans(), 3);
    assert_eq!(nav.step_memory(&pose, 0, &[(v(f64::NAN, 0.0), v(1.0, 1.0))]), Err(SenseError::MemoryNotFinite(0)));
    assert!(matches!(nav.step_memory(&pose, 7, &wall), Err(SenseError::Configuration(7, _))));
    let local = RunOptions { route: Some(shapeshift::planning::route::RouteMode::Local), ..Default::default() };
    let mut other = Navigator::new(&sc, &local).unwrap();
    assert!(matches!(other.step_memory(&pose, 0, &wall), Err(SenseError::NeedsBodyRoute(_))));
}
