//! The navigator's body route (`[planner.route] mode = "body"`): the real bodies' shortest
//! path over what was sensed, replanned; every run audited with the bodies.

mod common;

use common::{audited, builtin_with, one_gap, GapWall};
use shapeshift::baselines::grid::{run_grid, GridOptions};
use shapeshift::baselines::reference::{shortest_path, ReferenceOptions};
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::verify::{verify_with, BodyModel};
use shapeshift::scenario::{builtin, Scenario};

fn body() -> RunOptions {
    RunOptions { route: Some(shapeshift::planning::route::RouteMode::Body), ..RunOptions::default() }
}

fn plan(sc: &Scenario) -> RunRecord {
    audited(sc, &body())
}

#[test]
fn paper_worlds_are_reached_near_the_optimum() {
    for name in ["paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5", "two-gaps", "slalom", "gap-ladder"] {
        let sc = builtin::get(name).unwrap();
        let rec = plan(&sc);
        assert_eq!(rec.outcome, Outcome::Reached, "{name}: {:?}", rec.reason);
        let opt = shortest_path(&sc, &ReferenceOptions::default()).unwrap().length;
        // the disc reference is a lower bound; the bodies' lattice path is within a few
        // per cent of it on these worlds, and the route over memory only learns what it
        // sees: 10 % over it is far off
        assert!(rec.path_length <= 1.10 * opt, "{name}: {:.2} m against {:.2} m", rec.path_length, opt);
        assert!(rec.path_length >= opt - 1e-6, "{name}: {:.2} m below the lower bound {:.2} m", rec.path_length, opt);
    }
}

#[test]
fn traps_are_reached_without_an_escape() {
    let (mut ratios, mut grid_ratios) = (Vec::new(), Vec::new());
    for name in builtin::TRAP_SCENARIOS {
        let sc = builtin::get(name).unwrap();
        let rec = plan(&sc);
        assert_eq!(rec.outcome, Outcome::Reached, "{name}: {:?}", rec.reason);
        assert!(rec.escapes.is_empty(), "{name}");
        let opt = shortest_path(&sc, &ReferenceOptions::default()).unwrap().length;
        // the robot cannot see a trap's far side before it is inside: unknown space counts
        // free, so a dead end deeper than the sensed window (8 m) is driven in and out
        assert!(rec.path_length <= 2.2 * opt, "{name}: {:.2} m against {:.2} m", rec.path_length, opt);
        ratios.push(rec.path_length / opt);
        // the navigation stack's grid replanner with the same senses, as discs (audited so)
        let grid = run_grid(&sc, &GridOptions::default()).unwrap();
        assert_eq!(grid.outcome, Outcome::Reached, "{name}: grid {:?}", grid.reason);
        let v = verify_with(&sc, &grid, BodyModel::Disc);
        assert!(v.is_empty(), "{name}: grid {v:?}");
        grid_ratios.push(grid.path_length / opt);
    }
    let (ours, theirs) = (common::median(ratios.clone()), common::median(grid_ratios.clone()));
    assert!(ours <= 1.8, "{ratios:?}");
    // replanning over memory as the robot sees more, the bodies' route is no longer than
    // the grid's discs at the median
    assert!(ours <= theirs, "{ours:.3} against the grid's {theirs:.3}: {ratios:?} {grid_ratios:?}");
}

#[test]
fn the_papers_orderings_hold() {
    let len = |name: &str, configs: &[&str]| plan(&builtin_with(name, configs)).path_length;
    let (fig3, fig4, fig5) =
        (len("paper-fig5", &["T"]), len("paper-fig5", &["T", "d"]), len("paper-fig5", &["T", "d", "L"]));
    // L's own way through the narrowest space saves 1 mm on the optimum (36.057 m against
    // 36.056 m for discs): the path may as well stay in d, so fig5 is no longer than fig4
    assert!(fig3 > fig4 && fig4 >= fig5, "{fig3} {fig4} {fig5}");
    let (l3, l2, l1) = (len("paper-fig2", &["T"]), len("paper-fig2", &["T", "d"]), len("paper-fig2", &["T", "d", "L"]));
    assert!(l3 > l2 && l2 > l1, "{l3} {l2} {l1}");
}

#[test]
fn narrow_bodies_are_taken_only_for_the_narrow_spaces() {
    let rec = plan(&builtin::get("paper-fig5").unwrap());
    let names: Vec<&str> = rec.steps.iter().map(|s| s.configuration.as_str()).collect();
    assert!(names.contains(&"d"), "fig5's narrow spaces need a narrower body than T");
    // the widest body most of the way, and back in it at the end
    let t = names.iter().filter(|n| **n == "T").count();
    assert!(2 * t > names.len(), "{t} of {} steps in T", names.len());
    assert_eq!(names.last(), Some(&"T"));
}

#[test]
fn a_wall_whose_gaps_no_body_fits_ends_unreachable_soon() {
    // 0.3 m: narrower than L, the narrowest body (0.36 m wide)
    let sc = one_gap(0.3, 0.0, &GapWall::ACROSS);
    let rec = plan(&sc);
    assert_eq!(rec.outcome, Outcome::Unreachable);
    // by the widths alone (the narrowest body's disc has no way), not only on the lattice
    assert!(
        rec.reason.as_deref().is_some_and(|r| r.contains("closed to every allowed configuration")),
        "{:?}",
        rec.reason
    );
    // it walks up to the wall, sees all of it and stops: no 30 escapes over hundreds of metres
    assert!(rec.path_length < 20.0, "{:.1} m", rec.path_length);
    // a gap L fits is crossed
    let open = one_gap(0.62, 0.0, &GapWall::ACROSS);
    assert_eq!(plan(&open).outcome, Outcome::Reached);
}

#[test]
fn the_same_run_twice_gives_the_same_record() {
    let sc = builtin::get("trap-cup").unwrap();
    let (a, b) = (plan(&sc), plan(&sc));
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
}

#[test]
fn a_users_own_perception_drives_the_navigator_to_the_target() {
    use shapeshift::geometry::Pose;
    use shapeshift::perception::sensed::SensedObstacle;
    use shapeshift::record::Step;
    use shapeshift::run::navigator::{Navigator, SenseError};
    // a perception of its own: every obstacle whose box comes within 5 m, whole, no
    // occlusion, by its index in the world
    let sc = builtin::get("trap-bay-wall").unwrap();
    let sense = |p: Pose| -> Vec<SensedObstacle> {
        sc.world
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.aabb.inflated(5.0).contains(p.pos))
            .map(|(k, o)| SensedObstacle { id: k as u64, segments: o.edges().collect() })
            .collect()
    };
    let mut nav = Navigator::new(&sc, &body()).unwrap();
    let names: Vec<String> = nav.configurations().iter().map(|c| c.name.clone()).collect();
    let (mut pose, mut config) = (Pose { pos: sc.start, heading: sc.start_heading }, 0);
    let step = |p: &Pose, c: usize| Step {
        t: 0.0,
        x: p.pos.x,
        y: p.pos.y,
        heading: p.heading,
        configuration: names[c].clone(),
    };
    let mut steps = vec![step(&pose, config)];
    let outcome = loop {
        let cmd = nav.step_sensed(&pose, config, &sense(pose)).unwrap();
        if let Some(c) = cmd.transform {
            config = c;
            steps.push(step(&pose, config));
        }
        if let Some(next) = cmd.next {
            pose = next;
            steps.push(step(&pose, config));
        }
        if let Some(o) = cmd.outcome {
            break o;
        }
    };
    assert_eq!(outcome, Outcome::Reached);
    let rec = RunRecord::from_steps(&sc.name, "user", sc.configurations.clone(), 0, outcome, steps, Vec::new());
    let v = shapeshift::run::verify::verify(&sc, &rec);
    assert!(v.is_empty(), "{v:?}");
    let opt = shortest_path(&sc, &ReferenceOptions::default()).unwrap().length;
    assert!(rec.path_length < 2.0 * opt, "{:.1} m against {opt:.1} m", rec.path_length);
    // what it refuses: a NaN in what was sensed, a pose off the map of numbers, another route
    let nan = [SensedObstacle { id: 1, segments: vec![(sc.start, shapeshift::Vec2::new(f64::NAN, 0.0))] }];
    assert!(matches!(nav.step_sensed(&pose, 0, &nan), Err(SenseError::NotFinite(_))));
    let bad = Pose { pos: shapeshift::Vec2::new(f64::INFINITY, 0.0), heading: 0.0 };
    assert!(matches!(nav.step_sensed(&bad, 0, &[]), Err(SenseError::Pose { .. })));
    assert!(matches!(nav.step_sensed(&pose, 9, &[]), Err(SenseError::Configuration(9, 3))));
    let local = RunOptions { route: Some(shapeshift::planning::route::RouteMode::Local), ..RunOptions::default() };
    let mut other = Navigator::new(&sc, &local).unwrap();
    assert!(matches!(other.step_sensed(&pose, 0, &[]), Err(SenseError::NeedsBodyRoute(_))));
}

#[test]
fn an_edge_seen_again_clipped_elsewhere_does_not_block_the_path() {
    // a clutter world (the bench's clutter-d15, seed 1, T,d,L) where each sighting of an
    // edge the path hugs came out longer by a rounding error: the sliver counted as new,
    // blocked the path at every step, and the robot drove back and forth to a timeout
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/clutter-d15-s1.toml");
    let sc = Scenario::from_file(std::path::Path::new(file)).unwrap();
    let rec = plan(&sc);
    assert_eq!(rec.outcome, Outcome::Reached, "{:?}", rec.reason);
    let opt = shortest_path(&sc, &ReferenceOptions::default()).unwrap().length;
    assert!(rec.path_length <= 1.10 * opt, "{:.2} m against {:.2} m", rec.path_length, opt);
}

/// Drives the navigator on `sc` as `shapeshift plan` does, the horizon's estimate kept
/// on `headings` headings: the audited record and the states its searches expanded.
fn with_horizon_headings(sc: &Scenario, headings: usize) -> (RunRecord, usize) {
    let mut sc = sc.clone();
    sc.params.route.horizon_headings = headings;
    let rec = plan(&sc);
    let mut nav = shapeshift::run::navigator::Navigator::new(&sc, &body()).unwrap();
    let (mut pose, mut config) = (shapeshift::geometry::Pose { pos: sc.start, heading: sc.start_heading }, 0);
    loop {
        let cmd = nav.step(&pose, config);
        config = cmd.transform.unwrap_or(config);
        pose = cmd.next.unwrap_or(pose);
        if cmd.outcome.is_some() {
            break;
        }
    }
    (rec, nav.expanded())
}

#[test]
fn a_coarser_horizon_estimate_plans_less_and_keeps_the_paths() {
    let (mut coarse, mut fine, mut ratios) = (0, 0, Vec::new());
    for name in ["paper-fig5", "trap-cup", "trap-close-pair", "trap-bay-wall"] {
        let sc = builtin::get(name).unwrap();
        let (exact, n32) = with_horizon_headings(&sc, 32);
        let (rec, n16) = with_horizon_headings(&sc, 16);
        assert_eq!(rec.outcome, Outcome::Reached, "{name}: {:?}", rec.reason);
        ratios.push(rec.path_length / exact.path_length);
        (coarse, fine) = (coarse + n16, fine + n32);
    }
    // the estimate is at most 2.8% higher: at the median the paths are as long, though a
    // run that chooses another way through unknown space differs by more
    let median = common::median(ratios.clone());
    assert!((median - 1.0).abs() < 0.03, "{ratios:?}");
    // greedier searches: fewer states expanded in all
    assert!(2 * coarse < fine, "{coarse} states against {fine}");
}
