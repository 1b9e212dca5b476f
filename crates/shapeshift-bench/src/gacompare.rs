//! Adaptive vs printed vs simple GA on the trap scenarios' escape problems and on two
//! standard test functions, with the same budget and seeds (`shapeshift ga-compare`).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use shapeshift::planning::aga::test_functions::{compare_on_seeded, rastrigin, schaffer_f6, CompareRow};
use shapeshift::planning::aga::{self, GaMode, GaParams};
use shapeshift::planning::route::RouteMode;
use shapeshift::run::oracle::{run_collecting, RunOptions};

/// The trap scenarios whose first escape problem is compared.
pub use shapeshift::scenario::builtin::TRAP_SCENARIOS;

/// The modes compared, in table order.
pub const MODES: [GaMode; 3] = [GaMode::Adaptive, GaMode::Printed, GaMode::Simple];

/// Every mode on one problem, stall stopping off so the budget is the same for all.
#[allow(clippy::too_many_arguments)]
fn compare<F: Fn(&[f64]) -> f64>(
    problem: &str,
    bounds: &[(f64, f64)],
    seeds: &[Vec<f64>],
    target: f64,
    params: &GaParams,
    runs: usize,
    seed: u64,
    fitness: F,
) -> Vec<CompareRow> {
    let p = GaParams { stall_generations: 0, ..params.clone() };
    compare_on_seeded(problem, bounds, seeds, target, &p, &MODES, runs, seed, fitness)
}

/// The whole comparison: one row per (problem, mode).
///
/// The escape problems are the first trap of each trap scenario (the paper's method as
/// published: the local route, default planner and run options otherwise). Their optimum
/// is unknown, so the target is the best fitness any mode found with ten times the budget
/// (three random streams each), less 3% (at least 1 m of cost). The test functions'
/// targets are near their known optimum 0: Rastrigin-2D -0.05, Schaffer F6 -0.005 (below
/// the first ring of local minima at 0.0097).
pub fn ga_compare(runs: usize, seed: u64) -> Vec<CompareRow> {
    let mut rows = Vec::new();
    for name in TRAP_SCENARIOS {
        let sc = shapeshift::scenario::builtin::get(name).expect("built-in");
        let mut snaps = Vec::new();
        // the paper's local route: the body route stands the escape aside
        let opts = RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() };
        run_collecting(&sc, &opts, Some(&mut snaps));
        let Some(snap) = snaps.first() else { continue };
        let problem = snap.problem(&sc);
        let bounds = problem.bounds();
        let seeds = problem.trail_seeds();
        let params = snap.params.ga.clone();
        let big = GaParams {
            population: params.population * 2,
            max_generations: params.max_generations * 5,
            stall_generations: 0,
            ..params.clone()
        };
        let start = problem.start_clearance();
        let mut best = f64::NEG_INFINITY;
        for mode in MODES {
            for s in 0..3 {
                let mut rng = ChaCha8Rng::seed_from_u64(1_000_000 + s);
                let r = aga::optimize_seeded(&bounds, &GaParams { mode, ..big.clone() }, &seeds, &mut rng, |g| {
                    problem.fitness_from(g, start)
                });
                best = best.max(r.best_fitness);
            }
        }
        let target = best - (0.03 * best.abs()).max(1.0);
        rows.extend(compare(
            &format!("escape {name} (best known {best:.1})"),
            &bounds,
            &seeds,
            target,
            &params,
            runs,
            seed,
            |g| problem.fitness_from(g, start),
        ));
    }
    let params = shapeshift::planning::escape::EscapeParams::default().ga;
    rows.extend(compare("rastrigin-2d", &[(-5.12, 5.12); 2], &[], -0.05, &params, runs, seed, |x| -rastrigin(x)));
    rows.extend(compare("schaffer-f6", &[(-100.0, 100.0); 2], &[], -0.005, &params, runs, seed, |x| -schaffer_f6(x)));
    rows
}

/// The rows as a Markdown table.
pub fn table(rows: &[CompareRow]) -> String {
    let mut s = String::from(
        "| problem | GA | success | median generations | median evaluations | median final fitness | median time (µs) |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let f = |x: f64| if x.is_nan() { "-".to_string() } else { format!("{x:.0}") };
        s += &format!(
            "| {} | {} | {}/{} | {} | {} | {:.3} | {:.0} |\n",
            r.problem,
            format!("{:?}", r.mode).to_lowercase(),
            r.successes,
            r.runs,
            f(r.median_generations),
            f(r.median_evaluations),
            r.median_best_fitness,
            r.median_time_us
        );
    }
    s
}
