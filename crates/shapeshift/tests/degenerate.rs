//! Degenerate worlds plan and verify cleanly: the goal at the start, no obstacles,
//! obstacles touching each other or the walls, collinear and repeated vertices.

mod common;

use common::audited;
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::verify::verify;
use shapeshift::scenario::Scenario;

fn world(body: &str) -> Scenario {
    let text = format!("name = \"degenerate\"\nbounds = [0.0, 0.0, 20.0, 10.0]\n{body}");
    Scenario::from_toml(&text, "degenerate.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// An audited run whose record, read back, is audited clean too.
fn plan_clean(sc: &Scenario) -> RunRecord {
    let rec = audited(sc, &RunOptions::default());
    // the record read back is the same record
    let back = RunRecord::from_json(&rec.to_json()).unwrap();
    assert!(verify(sc, &back).is_empty());
    rec
}

#[test]
fn the_goal_at_the_start_is_reached_at_once() {
    let sc = world("start = [5.0, 5.0]\ngoal = [5.0, 5.0]\n");
    let rec = plan_clean(&sc);
    assert_eq!(rec.outcome, Outcome::Reached);
    assert!(rec.steps.len() <= 2, "{} steps", rec.steps.len());
    assert_eq!(rec.path_length, 0.0);
}

#[test]
fn an_empty_world_is_crossed_straight() {
    let sc = world("start = [2.0, 5.0]\ngoal = [18.0, 5.0]\n");
    let rec = plan_clean(&sc);
    assert_eq!(rec.outcome, Outcome::Reached);
    assert!(rec.path_length < 16.0 + 1e-6, "{}", rec.path_length);
}

#[test]
fn obstacles_touching_each_other_and_the_walls() {
    // two boxes sharing an edge, standing on the bottom wall; one hanging from the top
    // wall touching a corner of the other
    let sc = world(
        "start = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[8.0, 0.0], [9.0, 0.0], [9.0, 3.0], [8.0, 3.0]]\n\
         [[obstacles]]\npoints = [[9.0, 0.0], [10.0, 0.0], [10.0, 3.0], [9.0, 3.0]]\n\
         [[obstacles]]\npoints = [[10.0, 3.0], [11.0, 3.0], [11.0, 10.0], [10.0, 10.0]]\n",
    );
    let rec = plan_clean(&sc);
    // the boxes close the world: the run must not claim the goal
    assert_ne!(rec.outcome, Outcome::Reached);
}

#[test]
fn obstacles_on_the_walls_with_a_gap() {
    let sc = world(
        "start = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[9.0, 0.0], [10.0, 0.0], [10.0, 3.5], [9.0, 3.5]]\n\
         [[obstacles]]\npoints = [[9.0, 6.5], [10.0, 6.5], [10.0, 10.0], [9.0, 10.0]]\n",
    );
    let rec = plan_clean(&sc);
    assert_eq!(rec.outcome, Outcome::Reached);
}

#[test]
fn collinear_and_repeated_vertices() {
    // a box with a vertex halfway along each side, one vertex written twice, and the
    // outline closed by writing the first vertex again
    let sc = world(
        "start = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[9.0, 3.0], [9.5, 3.0], [10.0, 3.0], [10.0, 3.0], [10.0, 5.0], \
         [10.0, 7.0], [9.5, 7.0], [9.0, 7.0], [9.0, 5.0], [9.0, 3.0]]\n",
    );
    assert_eq!(sc.world.obstacles[0].points.len(), 8);
    let rec = plan_clean(&sc);
    assert_eq!(rec.outcome, Outcome::Reached);
}

#[test]
fn a_goal_beside_an_obstacle_and_a_wall() {
    // the goal in a corner pocket, just wide enough for T
    let sc = world(
        "start = [2.0, 5.0]\ngoal = [19.4, 0.6]\n\
         [[obstacles]]\npoints = [[18.5, 1.3], [20.0, 1.3], [20.0, 2.0], [18.5, 2.0]]\n",
    );
    plan_clean(&sc);
}
