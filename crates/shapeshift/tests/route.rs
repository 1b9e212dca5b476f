//! The route over memory (`[planner.route] mode = "memory"`): it gets out of the traps
//! without wandering, proves a closed wall unreachable soon, and a user's own loop on the
//! navigator gives the same run as `shapeshift plan --route memory`.

mod common;

use common::audited;
use shapeshift::geometry::Pose;
use shapeshift::planning::route::RouteMode;
use shapeshift::record::Outcome;
use shapeshift::run::navigator::Navigator;
use shapeshift::run::oracle::{run, RunOptions};
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;

fn memory() -> RunOptions {
    RunOptions { route: Some(RouteMode::Memory), ..RunOptions::default() }
}

/// The paper's local route, which the route over memory is compared with.
fn local_route() -> RunOptions {
    RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() }
}

/// A wall across the arena whose three gaps (0.3 m) are too narrow for every configuration.
fn closed_wall() -> Scenario {
    let mut toml = String::from(
        "name = \"closed-wall\"\nbounds = [0.0, 0.0, 30.0, 12.0]\nstart = [3.0, 6.0]\ngoal = [27.0, 6.0]\n",
    );
    for (y0, y1) in [(0.0, 2.8), (3.1, 5.8), (6.1, 8.8), (9.1, 12.0)] {
        toml.push_str(&format!("[[obstacles]]\npoints = [[14.0, {y0}], [15.0, {y0}], [15.0, {y1}], [14.0, {y1}]]\n"));
    }
    Scenario::from_toml(&toml, "closed-wall").unwrap()
}

#[test]
fn a_wall_whose_every_gap_is_too_narrow_is_proved_unreachable_soon() {
    let sc = closed_wall();
    let rec = audited(&sc, &memory());
    assert_eq!(rec.outcome, Outcome::Unreachable);
    assert!(rec.reason.as_deref().is_some_and(|r| r.contains("closed")), "{:?}", rec.reason);
    // it drives up to the wall and along enough of it to see every gap, no more
    assert!(rec.path_length < 40.0, "{} m before giving up", rec.path_length);
    assert!(rec.escapes.is_empty());
    // the paper's local route escapes again and again before it gives up
    let local = audited(&sc, &local_route());
    assert_ne!(local.outcome, Outcome::Reached);
    assert!(local.path_length > 5.0 * rec.path_length, "local {} m", local.path_length);
}

#[test]
fn routed_over_memory_every_trap_is_left_and_the_way_is_shorter() {
    let (mut routed, mut local) = (0.0, 0.0);
    for name in builtin::TRAP_SCENARIOS {
        let sc = builtin::get(name).unwrap();
        let r = audited(&sc, &memory());
        assert_eq!(r.outcome, Outcome::Reached, "{name}");
        let l = audited(&sc, &local_route());
        routed += r.path_length;
        local += l.path_length;
    }
    assert!(routed < 0.8 * local, "routed {routed} m, local {local} m over the traps");
}

#[test]
fn the_papers_figures_arrive_routed_over_memory() {
    for name in ["paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5"] {
        let sc = builtin::get(name).unwrap();
        let r = audited(&sc, &memory());
        assert_eq!(r.outcome, Outcome::Reached, "{name}");
        let reference = shapeshift::baselines::reference::shortest_path(&sc, &Default::default()).unwrap();
        // unknown space counts free: a gap seen closed only from near costs a detour
        assert!(r.path_length < 1.15 * reference.length, "{name}: {} m, optimum {} m", r.path_length, reference.length);
    }
}

#[test]
fn a_users_loop_on_the_routed_navigator_is_the_same_run() {
    let sc = builtin::get("trap-cup").unwrap();
    let opts = memory();
    let mut nav = Navigator::new(&sc, &opts).unwrap();
    let (mut pose, mut config) = (Pose { pos: sc.start, heading: sc.start_heading }, 0);
    let mut length = 0.0;
    let outcome = loop {
        let cmd = nav.step(&pose, config);
        if let Some(c) = cmd.transform {
            config = c;
        }
        if let Some(next) = cmd.next {
            length += next.pos.dist(pose.pos);
            pose = next;
        }
        if let Some(o) = cmd.outcome {
            break o;
        }
    };
    assert_eq!(outcome, Outcome::Reached);
    assert!(nav.replans() >= 2, "it replanned {} times", nav.replans());
    let rec = run(&sc, &opts);
    assert!((rec.path_length - length).abs() < 1e-9);
    // and the same seed gives the same record, byte for byte
    assert_eq!(rec.to_json(), run(&sc, &opts).to_json());
}
