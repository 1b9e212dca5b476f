//! Local minima: every trap is real (the bare field fails) and the escape gets out. The
//! paper's method as published throughout: the local route (the default body route plans
//! round the traps and needs no escape; `tests/body_route.rs` runs it on them).

mod common;

use common::audited;
use shapeshift::planning::aga::GaMode;
use shapeshift::planning::route::RouteMode;
use shapeshift::record::Outcome;
use shapeshift::run::oracle::{run, RunOptions};
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;

/// The paper's method as published: the local route and its GA escapes.
fn paper() -> RunOptions {
    RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() }
}

const TRAPS: [&str; 5] = ["trap-cup", "trap-bay-wall", "trap-dead-end", "trap-close-pair", "trap-maze"];

#[test]
fn every_trap_is_real_and_the_escape_gets_out() {
    for n in TRAPS {
        let sc = builtin::get(n).unwrap();
        let bare = audited(&sc, &RunOptions { escape: Some(false), ..paper() });
        assert_ne!(bare.outcome, Outcome::Reached, "{n}: the bare field should be trapped");
        assert!(bare.escapes.is_empty());
        let rec = audited(&sc, &paper());
        assert_eq!(rec.outcome, Outcome::Reached, "{n}: the escape should get out");
        assert!(!rec.escapes.is_empty(), "{n}: reached by escaping");
        for e in &rec.escapes {
            assert!(e.generations >= 1 && e.evaluations >= e.generations);
            assert_eq!(e.best_fitness.len(), e.generations + 1);
            assert!(e.best_fitness.windows(2).all(|w| w[1] >= w[0]), "best-so-far never falls");
        }
    }
}

#[test]
fn every_ga_mode_escapes_and_same_seed_gives_the_same_bytes() {
    let sc = builtin::get("trap-cup").unwrap();
    for mode in [GaMode::Adaptive, GaMode::Printed, GaMode::Simple] {
        let o = RunOptions { seed: 3, ga: Some(mode), ..paper() };
        let a = audited(&sc, &o);
        assert_eq!(a.outcome, Outcome::Reached, "{mode:?}");
        assert_eq!(a.to_json(), run(&sc, &o).to_json(), "{mode:?} reproducible");
    }
    let a = run(&sc, &RunOptions { seed: 1, ..paper() });
    let b = run(&sc, &RunOptions { seed: 2, ..paper() });
    assert_ne!(a.escapes, b.escapes, "the seed matters");
}

#[test]
fn escape_leaves_the_paper_scenarios_alone() {
    for n in ["paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5"] {
        let sc = builtin::get(n).unwrap();
        let a = audited(&sc, &paper());
        let b = audited(&sc, &RunOptions { escape: Some(false), ..paper() });
        assert!(a.escapes.is_empty(), "{n}");
        assert_eq!(a.steps, b.steps, "{n}");
    }
}

fn cup(width: f64, depth: f64, dy: f64) -> String {
    let (x0, x1) = (14.0, 14.0 + depth);
    let (y0, y1) = (15.0 + dy - width / 2.0, 15.0 + dy + width / 2.0);
    format!(
        "name = \"cup-{width}-{depth}-{dy}\"\nbounds = [0.0, 0.0, 44.0, 36.0]\nstart = [4.0, 15.0]\ngoal = [40.0, 15.0]\n\
         [[obstacles]]\npoints = [[{x0}, {a}], [{b}, {a}], [{b}, {c}], [{x0}, {c}], [{x0}, {d}], [{x1}, {d}], [{x1}, {e}], [{x0}, {e}]]\n",
        a = y0 - 0.6,
        b = x1 + 0.6,
        c = y1 + 0.6,
        d = y1,
        e = y0
    )
}

fn dead_end(length: f64, width: f64) -> String {
    let (x0, x1) = (10.0, 10.0 + length);
    let (y0, y1) = (15.0 - width / 2.0, 15.0 + width / 2.0);
    format!(
        "name = \"dead-end-{length}-{width}\"\nbounds = [0.0, 0.0, 44.0, 30.0]\nstart = [4.0, 15.0]\ngoal = [40.0, 15.0]\n\
         [[obstacles]]\npoints = [[{x0}, {a}], [{b}, {a}], [{b}, {c}], [{x0}, {c}], [{x0}, {y1}], [{x1}, {y1}], [{x1}, {y0}], [{x0}, {y0}]]\n",
        a = y0 - 0.6,
        b = x1 + 0.6,
        c = y1 + 0.6
    )
}

/// Variants with other sizes and positions, so the escape is not tuned to five drawings.
#[test]
fn trap_variants_of_other_sizes_are_escaped() {
    let mut worlds = Vec::new();
    for (w, d, dy) in [(12.0, 8.0, 0.0), (20.0, 12.0, 2.0), (14.0, 6.0, -3.0), (18.0, 10.0, 4.5)] {
        worlds.push(cup(w, d, dy));
    }
    for (l, w) in [(12.0, 2.5), (20.0, 4.0), (16.0, 3.0)] {
        worlds.push(dead_end(l, w));
    }
    for text in worlds {
        let sc = Scenario::from_toml(&text, "variant").unwrap();
        for seed in [0, 1] {
            let rec = audited(&sc, &RunOptions { seed, ..paper() });
            assert_eq!(rec.outcome, Outcome::Reached, "{} seed {seed}", sc.name);
        }
    }
}
