//! Scenario tests: every planned run goes through the auditor; the paper's orderings hold.

mod common;

use common::{audited, builtin_with, one_gap, shared, with, GapWall};
use shapeshift::planning::route::RouteMode;
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::oracle::{run, RunOptions};
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;

/// A run with the default options, audited.
fn plan(sc: &Scenario) -> RunRecord {
    audited(sc, &RunOptions::default())
}

/// A run of the paper's method as published (the local route: Table 1 chooses the gaps
/// the field passes), audited.
fn plan_paper(sc: &Scenario) -> RunRecord {
    audited(sc, &RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() })
}

/// Every run arrives, and each path is shorter than the one before it.
fn assert_reached_and_shorter(runs: &[(&str, &RunRecord)]) {
    for (what, r) in runs {
        assert_eq!(r.outcome, Outcome::Reached, "{what}");
    }
    let lengths: Vec<String> = runs.iter().map(|(what, r)| format!("{what} {}", r.path_length)).collect();
    assert!(runs.windows(2).all(|p| p[0].1.path_length > p[1].1.path_length), "lengths {}", lengths.join(", "));
}

#[test]
fn every_builtin_scenario_reaches_its_target_and_passes_the_auditor() {
    for n in builtin::names() {
        let sc = builtin::get(n).unwrap();
        let rec = plan(&sc);
        assert_eq!(rec.outcome, Outcome::Reached, "{n}");
        let last = rec.steps.last().unwrap();
        assert!(last.pos().dist(sc.goal) < 1e-9, "{n}: the run ends on the target");
    }
}

#[test]
fn paper_fig2_more_configurations_take_nearer_routes() {
    // the paper's Figure 2: Table 1 closes the gaps a configuration does not fit
    let t = plan_paper(&builtin_with("paper-fig2", &["T"]));
    let td = plan_paper(&builtin_with("paper-fig2", &["T", "d"]));
    let tdl = plan_paper(&builtin_with("paper-fig2", &["T", "d", "L"]));
    assert_reached_and_shorter(&[("T", &t), ("T,d", &td), ("T,d,L", &tdl)]);
    // where each crosses the barrier (x = 9..11): l3 above 15.6, l2 in 11.6..12.6, l1 in 8.6..9.3
    let cross_y = |r: &RunRecord| {
        let s = r.steps.iter().find(|s| s.x > 10.0).unwrap();
        s.y
    };
    assert!(cross_y(&t) > 15.6, "T crosses at y {}", cross_y(&t));
    assert!((11.6..12.6).contains(&cross_y(&td)), "T,d crosses at y {}", cross_y(&td));
    assert!((8.6..9.3).contains(&cross_y(&tdl)), "T,d,L crosses at y {}", cross_y(&tdl));
    // and in the configuration that fits there
    let cfg_at = |r: &RunRecord| r.steps.iter().find(|s| s.x > 10.0).unwrap().configuration.clone();
    assert_eq!(cfg_at(&t), "T");
    assert_eq!(cfg_at(&td), "d");
    assert_eq!(cfg_at(&tdl), "L");
}

#[test]
fn paper_figs_3_4_5_lengths_fall_and_configurations_change_at_the_narrow_spaces() {
    let f3 = plan(&builtin::get("paper-fig3").unwrap());
    let f4 = plan(&builtin::get("paper-fig4").unwrap());
    let f5 = plan(&builtin::get("paper-fig5").unwrap());
    assert_reached_and_shorter(&[("fig3", &f3), ("fig4", &f4), ("fig5", &f5)]);
    assert!(f3.transformations.is_empty());
    // fig4: T -> d at the first narrow space (x 12-14.6) and back to T after it
    let first = |r: &RunRecord, x0: f64, x1: f64| -> Vec<String> {
        let mut v: Vec<String> =
            r.steps.iter().filter(|s| s.x > x0 && s.x < x1).map(|s| s.configuration.clone()).collect();
        v.dedup();
        v
    };
    assert_eq!(f4.transformations[0].from, "T");
    assert_eq!(f4.transformations[0].to, "d");
    assert!(first(&f4, 12.9, 14.2).contains(&"d".to_string()), "fig4 passes the first narrow space in d");
    assert_eq!(f4.steps.last().unwrap().configuration, "T", "fig4 goes back to T");
    // fig5: d at the first narrow space, L at the second
    assert!(first(&f5, 12.9, 14.2).contains(&"d".to_string()));
    assert!(first(&f5, 26.3, 26.9).contains(&"L".to_string()), "fig5 passes the funnel's throat in L");
    assert_eq!(f5.steps.last().unwrap().configuration, "T");
}

#[test]
fn shared_worlds_are_reached_by_every_single_configuration() {
    for f in ["two-gaps.toml", "slalom.toml"] {
        let Ok(sc) = Scenario::from_file(&shared(&format!("worlds/{f}"))) else {
            eprintln!("skipping {f}: ../shared/worlds not found beside the repo");
            continue;
        };
        for c in ["T", "d", "L"] {
            let rec = plan(&with(&sc, &[c]));
            assert_eq!(rec.outcome, Outcome::Reached, "{f} {c}");
        }
    }
}

#[test]
fn same_seed_same_record_byte_for_byte() {
    for n in ["paper-fig5", "paper-fig2"] {
        let sc = builtin::get(n).unwrap();
        let a = run(&sc, &RunOptions { seed: 7, ..Default::default() }).to_json();
        let b = run(&sc, &RunOptions { seed: 7, ..Default::default() }).to_json();
        assert_eq!(a, b);
    }
}

/// Worlds nobody drew: seeded random boxes and triangles. The planner must never touch an
/// obstacle, whatever happens; and on sparse worlds it should mostly arrive.
#[test]
fn random_worlds_never_collide() {
    use rand::{Rng, SeedableRng};
    let mut reached = 0;
    let mut total = 0;
    for seed in 0..60 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut text = String::from(
            "name = \"random\"\nbounds = [0.0, 0.0, 30.0, 20.0]\nstart = [1.5, 10.0]\ngoal = [28.5, 10.0]\n",
        );
        let n = rng.gen_range(5..25);
        for _ in 0..n {
            let (cx, cy) = (rng.gen_range(4.0..26.0), rng.gen_range(1.0..19.0));
            let (w, h) = (rng.gen_range(0.3..2.5), rng.gen_range(0.3..2.5));
            if rng.gen_bool(0.5) {
                text += &format!(
                    "[[obstacles]]\npoints = [[{}, {}], [{}, {}], [{}, {}], [{}, {}]]\n",
                    cx - w,
                    cy - h,
                    cx + w,
                    cy - h,
                    cx + w,
                    cy + h,
                    cx - w,
                    cy + h
                );
            } else {
                text += &format!(
                    "[[obstacles]]\npoints = [[{}, {}], [{}, {}], [{}, {}]]\n",
                    cx - w,
                    cy - h,
                    cx + w,
                    cy - h * 0.3,
                    cx - w * 0.2,
                    cy + h
                );
            }
        }
        let Ok(sc) = Scenario::from_toml(&text, "random") else { continue };
        total += 1;
        let rec = plan(&sc);
        if rec.outcome == Outcome::Reached {
            reached += 1;
        }
    }
    eprintln!("random worlds: reached {reached} of {total}");
    assert!(total >= 30);
    assert!(reached * 10 >= total * 6, "reached only {reached} of {total}");
}

/// At each of five gaps of known width the robot is in the widest configuration that Table 1
/// fits to that width, and back in T between them (the paper's method: the local route).
#[test]
fn gap_ladder_uses_the_widest_configuration_that_fits_each_gap() {
    use shapeshift::planning::field::fits_gap;
    let sc = builtin::get("gap-ladder").unwrap();
    // Table 1's choice, as the paper's method makes it
    let rec = plan_paper(&sc);
    assert_eq!(rec.outcome, Outcome::Reached);
    let widths = [(10.3, 1.6), (20.3, 0.9), (30.3, 0.65), (40.3, 1.2), (50.3, 0.85)];
    for (x, w) in widths {
        let want =
            sc.allowed().into_iter().find(|c| fits_gap(w, c.half_width, &sc.params)).map(|c| c.name.clone()).unwrap();
        let at =
            rec.steps.iter().filter(|s| (s.x - x).abs() < 0.3).map(|s| s.configuration.clone()).collect::<Vec<_>>();
        assert!(!at.is_empty());
        assert!(at.iter().all(|c| *c == want), "gap {w} m at x {x}: wanted {want}, got {at:?}");
        // and back to T half-way to the next wall
        let mid = rec.steps.iter().find(|s| s.x > x + 4.5).unwrap();
        assert_eq!(mid.configuration, "T", "back to T after the gap at x {x}");
    }
}

/// Whether the planner's route from the start of a short wall's one gap, `width` wide in
/// its middle (`GapWall::SHORT`: the way round the wall's ends is in view), with gap allowance
/// `allowance` goes through the gap: it aims along the line through the gap's middle (at
/// the target, or ahead on the gap's centre line while lining up with it), not round the
/// wall.
fn routes_through(width: f64, allowance: f64) -> bool {
    let sc = one_gap(width, 0.0, &GapWall::SHORT);
    let allowed: Vec<_> = sc.allowed().into_iter().cloned().collect();
    let mut pl = shapeshift::planning::planner::Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
    pl.set_gap_allowance(allowance);
    // the route is searched every `route_period` steps (the first steps follow the field)
    let pose = shapeshift::geometry::Pose { pos: sc.start, heading: 0.0 };
    let aim = (0..=sc.params.route_period).map(|_| pl.step(&pose, 0).aim).last().unwrap();
    (aim.y - sc.goal.y).abs() < 1e-9 && aim.x > pose.pos.x
}

/// Table 1 wants 0.563 m for L. A 0.53 m gap is closed (the route goes round the wall)
/// unless the planner is told that gaps are measured up to 0.06 m narrow; a 0.45 m gap
/// stays closed even then, and the allowance changes nothing at a gap L fits as measured.
#[test]
fn the_gap_allowance_opens_only_gaps_within_it_of_table_1() {
    assert!(!routes_through(0.53, 0.0));
    assert!(routes_through(0.53, 0.06));
    assert!(!routes_through(0.45, 0.06));
    assert!(routes_through(0.60, 0.0));
    assert!(routes_through(0.60, 0.06));
}

/// A scenario built in code is checked as a file is: the loader's messages, no panic, no
/// run through a wall.
#[test]
fn scenarios_built_in_code_get_the_loaders_errors() {
    use shapeshift::run::navigator::Navigator;
    use shapeshift::run::oracle::try_run;
    let base = builtin::get("two-gaps").unwrap();
    let message = |sc: &Scenario| match try_run(sc, &RunOptions::default()) {
        Ok(rec) => panic!("ran: {}", rec.outcome.as_str()),
        Err(e) => e.to_string(),
    };
    let mut inside = base.clone();
    inside.start = inside.world.obstacles[0].points[0] * 0.5 + inside.world.obstacles[0].points[2] * 0.5;
    assert!(message(&inside).contains("start ("), "{}", message(&inside));
    assert!(message(&inside).contains("is inside obstacle 1"), "{}", message(&inside));
    let mut nan = base.clone();
    nan.goal.x = f64::NAN;
    assert!(message(&nan).contains("goal (NaN, "), "{}", message(&nan));
    let mut none = base.clone();
    none.configurations.clear();
    assert!(message(&none).contains("no configuration is allowed"), "{}", message(&none));
    let mut unknown = base.clone();
    unknown.configurations = vec!["T".into(), "Q".into()];
    assert!(message(&unknown).contains("unknown configuration 'Q'"), "{}", message(&unknown));
    assert!(Navigator::new(&unknown, &RunOptions::default()).is_err());
    // a valid one runs as the loader's copy does
    assert_eq!(
        try_run(&base, &RunOptions::default()).unwrap(),
        shapeshift::run::oracle::run(&base, &RunOptions::default())
    );
}
