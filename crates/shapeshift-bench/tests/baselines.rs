//! The baselines (`fixed`, `classic`, `grid`) and the reference planner as the benchmark runs them:
//! every record passes the auditor with the body model its planner moves, on the
//! built-ins and on random worlds.

use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::verify::verify_with;
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;
use shapeshift_bench::bench::{run_planner, PlanOptions, PlannerKind};

fn audited(kind: PlannerKind, sc: &Scenario, seed: u64) -> RunRecord {
    let rec = run_planner(kind, sc, &PlanOptions { seed, ..PlanOptions::default() });
    // each planner with its own body model (the reference's discs, the others' rectangles)
    let v = verify_with(sc, &rec, kind.body_model());
    assert!(v.is_empty(), "{} on {} [{}]: {:?}", kind.name(), sc.name, sc.configurations.join(","), v);
    assert_eq!(rec.planner, kind.name());
    assert_eq!(rec.seed, seed);
    rec
}

#[test]
fn every_planner_passes_the_auditor_on_every_builtin() {
    for n in builtin::names() {
        let sc = builtin::get(n).unwrap();
        let reference = audited(PlannerKind::Reference, &sc, 0);
        assert_eq!(reference.outcome, Outcome::Reached, "{n}: every built-in is solvable");
        for kind in [PlannerKind::Paper, PlannerKind::Fixed, PlannerKind::Classic] {
            let rec = audited(kind, &sc, 1);
            if rec.outcome == Outcome::Reached {
                assert!(rec.path_length >= reference.path_length - 1e-6, "{n} {}: shorter than optimal", kind.name());
            }
            if kind != PlannerKind::Paper {
                let first = &sc.configurations[0];
                assert!(rec.steps.iter().all(|s| &s.configuration == first), "{n} {}", kind.name());
            }
        }
    }
}

#[test]
fn the_grid_baseline_reaches_every_builtin_clean_as_discs() {
    for n in builtin::names() {
        let sc = builtin::get(n).unwrap();
        let reference = audited(PlannerKind::Reference, &sc, 0);
        let rec = audited(PlannerKind::Grid, &sc, 0);
        assert_eq!(rec.outcome, Outcome::Reached, "{n}");
        assert!(rec.path_length >= reference.path_length - 1e-6, "{n}: shorter than optimal");
        // the widest disc that fits: fig2's narrow spaces need a narrower one than T
        if n == "paper-fig2" {
            assert!(rec.configurations_used().len() > 1, "{n}: {:?}", rec.configurations_used());
        }
    }
}

#[test]
fn fixed_is_the_paper_method_when_there_is_one_configuration() {
    let sc = builtin::get("paper-fig3").unwrap();
    let a = audited(PlannerKind::Paper, &sc, 0);
    let b = audited(PlannerKind::Fixed, &sc, 0);
    assert_eq!(a.steps, b.steps);
    // with more configurations it is shut out of the narrow spaces: a longer way round
    let sc = builtin::get("paper-fig2").unwrap();
    let paper = audited(PlannerKind::Paper, &sc, 0);
    let fixed = audited(PlannerKind::Fixed, &sc, 0);
    assert!(fixed.path_length > paper.path_length + 3.0);
}

#[test]
fn classic_never_collides_on_random_worlds() {
    let mut outcomes = Vec::new();
    for seed in 0..6 {
        for density in [0.05, 0.15] {
            let spec = RandomSpec { density, ..RandomSpec::default() };
            let rw = generate(&spec, seed, "r").unwrap();
            for kind in [PlannerKind::Classic, PlannerKind::Reference] {
                outcomes.push(audited(kind, &rw.scenario, seed).outcome);
            }
        }
    }
    // the reference solves them all (the generator's promise)
    assert!(outcomes.iter().skip(1).step_by(2).all(|o| *o == Outcome::Reached));
}

#[test]
fn paper_and_fixed_pass_the_auditor_on_random_worlds() {
    for seed in 0..3 {
        for configs in [vec!["T", "d", "L"], vec!["T", "d"]] {
            let spec = RandomSpec {
                density: 0.10,
                configurations: configs.iter().map(|s| s.to_string()).collect(),
                ..RandomSpec::default()
            };
            let rw = generate(&spec, seed, "r").unwrap();
            for kind in [PlannerKind::Paper, PlannerKind::Fixed] {
                audited(kind, &rw.scenario, seed);
            }
        }
    }
}
