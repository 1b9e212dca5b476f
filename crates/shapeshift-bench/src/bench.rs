//! The benchmark (`shapeshift bench`): planners, suites, one run, and the output files.
//!
//! A *job* is one run of one planner on one *instance* (a world with a configuration set)
//! with one seed. Jobs are independent and deterministic, so the CLI runs them in any
//! order on any number of threads and sorts nothing: it keeps the job order given here.
//! Only the planning time (measured around the planner call, not around the auditor) is
//! not reproducible; it is the last column of `results.csv` and appears in no run record.
//!
//! Outputs: [`results_csv`] (one row per run), [`summary_md`] (per suite and planner) and
//! [`ompl_log`] (one OMPL benchmark log per experiment, the text format of
//! `ompl::tools::Benchmark::saveResultsToFile`, for `ompl_benchmark_statistics` and Planner
//! Arena).

use shapeshift::baselines::body_reference::{plan_body_reference, BodyReferenceOptions};
use shapeshift::baselines::classic::{run_classic, ClassicParams};
use shapeshift::baselines::grid::{run_grid, GridOptions};
use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::baselines::reference::{plan_reference, shortest_path, Objective, ReferenceOptions};
use shapeshift::planning::aga::GaMode;
use shapeshift::planning::route::RouteMode;
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::oracle::RunOptions;
use shapeshift::scenario::Scenario;
use std::fmt::Write as _;

/// The planners the project can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlannerKind {
    /// The paper's method as published (visibility field, gaps, Table 1 switching, GA
    /// escape): the local route, not the navigator's default body route, unless
    /// [`PlanOptions::route`] says otherwise.
    Paper,
    /// The paper's method with configuration switching off: the first configuration only
    /// (the local route, as [`PlannerKind::Paper`]).
    Fixed,
    /// The paper's method routed over everything it has sensed ([`shapeshift::planning::route`],
    /// `[planner.route] mode = "memory"`); its records say planner `paper-memory`.
    PaperMemory,
    /// The navigator's body route ([`shapeshift::run::body_route`], `[planner.route] mode =
    /// "body"`): the real bodies' shortest path over everything sensed, replanned; its
    /// records say planner `body`.
    Body,
    /// Khatib's classic potential field ([`shapeshift::baselines::classic`]).
    Classic,
    /// A navigation stack's grid replanner with the same senses ([`shapeshift::baselines::grid`]):
    /// a costmap of what was sensed, unknown space free, the narrowest disc.
    Grid,
    /// The length- or time-optimal reference planner ([`shapeshift::baselines::reference`]): discs,
    /// a lower bound on the real bodies' shortest path.
    Reference,
    /// The body-aware reference planner ([`shapeshift::baselines::body_reference`]): the real bodies
    /// on a lattice of poses, a path they can drive. Not in the default benchmark.
    ReferenceBody,
    /// The paper's method on the robot's own sonar memory, realistic sensor noise
    /// ([`shapeshift::run::sonar::run_sonar`]; its records say planner `paper`, perception
    /// `sonar`). Not in the default benchmark: a run takes about a thousand times longer.
    Sonar,
    /// The sonar robot on the navigator's body route over its whole memory
    /// (`SonarOptions::body_route`), realistic sensor noise: the real bodies' shortest
    /// path over what its rangers returned, replanned; its records say planner `body`,
    /// perception `sonar`. Not in the default benchmark, as `paper-sonar`.
    BodySonar,
}

impl PlannerKind {
    /// Every planner, in the benchmark's order.
    pub const ALL: [PlannerKind; 10] = [
        PlannerKind::Paper,
        PlannerKind::Fixed,
        PlannerKind::PaperMemory,
        PlannerKind::Body,
        PlannerKind::Classic,
        PlannerKind::Grid,
        PlannerKind::Reference,
        PlannerKind::ReferenceBody,
        PlannerKind::Sonar,
        PlannerKind::BodySonar,
    ];

    /// The name used on the command line and in records.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Paper => "paper",
            PlannerKind::Fixed => "fixed",
            PlannerKind::PaperMemory => "paper-memory",
            PlannerKind::Body => "body",
            PlannerKind::Classic => "classic",
            PlannerKind::Grid => "grid",
            PlannerKind::Reference => "reference",
            PlannerKind::ReferenceBody => "reference-body",
            PlannerKind::Sonar => "paper-sonar",
            PlannerKind::BodySonar => "body-sonar",
        }
    }

    /// How the auditor models the robot's body on this planner's runs: the model the
    /// planner moves. The paper's planner (oracle) and the body-aware reference drive the
    /// real bodies; the reference planner's discs give a (near) lower bound on their
    /// shortest path; the classic field, the grid baseline and the sonar robot (by
    /// default) move discs.
    pub fn body_model(self) -> shapeshift::run::verify::BodyModel {
        match self {
            PlannerKind::Paper
            | PlannerKind::Fixed
            | PlannerKind::PaperMemory
            | PlannerKind::Body
            | PlannerKind::ReferenceBody
            | PlannerKind::BodySonar => shapeshift::run::verify::BodyModel::Rectangle,
            // a lower bound, Khatib's field of a disc robot, the sonar robot planning as
            // discs (`SonarOptions::bodies` off)
            PlannerKind::Reference | PlannerKind::Classic | PlannerKind::Grid | PlannerKind::Sonar => {
                shapeshift::run::verify::BodyModel::Disc
            }
        }
    }

    /// The planner named `s`.
    pub fn parse(s: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|p| p.name() == s.trim())
    }
}

/// Options of one run that are not in the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// Seed of the run's random choices (only the paper's escape GA uses one).
    pub seed: u64,
    /// Override of the step budget (paper, fixed, classic).
    pub max_steps: Option<usize>,
    /// Override of the escape (paper, fixed).
    pub escape: Option<bool>,
    /// Override of the GA's mode (paper, fixed).
    pub ga: Option<GaMode>,
    /// What the reference planner minimises.
    pub objective: Objective,
    /// A wall-clock bound on each run (paper, fixed, body-sonar): see `RunOptions::time_limit`.
    pub time_limit: Option<std::time::Duration>,
    /// Override of the route mode (paper, fixed; `None`: the paper's local route): see
    /// `RunOptions::route`.
    pub route: Option<RouteMode>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            seed: 0,
            max_steps: None,
            escape: None,
            ga: None,
            objective: Objective::Length,
            time_limit: None,
            route: None,
        }
    }
}

/// Runs planner `kind` on `scenario`. Every record lists the scenario's allowed
/// configurations (so the auditor checks it against the same scenario), and its seed.
pub fn run_planner(kind: PlannerKind, scenario: &Scenario, o: &PlanOptions) -> RunRecord {
    let sim_opts = |planner: &str| RunOptions {
        seed: o.seed,
        max_steps: o.max_steps,
        planner: planner.into(),
        escape: o.escape,
        ga: o.ga,
        time_limit: o.time_limit,
        route: o.route,
    };
    // paper and fixed are the paper's method as published: its local route unless told
    // otherwise, whatever the navigator's default route is
    let paper_opts =
        |planner: &str| RunOptions { route: Some(o.route.unwrap_or(RouteMode::Local)), ..sim_opts(planner) };
    match kind {
        PlannerKind::Paper => shapeshift::run::oracle::run(scenario, &paper_opts("paper")),
        PlannerKind::PaperMemory => shapeshift::run::oracle::run(
            scenario,
            &RunOptions { route: Some(RouteMode::Memory), ..sim_opts("paper-memory") },
        ),
        PlannerKind::Body => {
            shapeshift::run::oracle::run(scenario, &RunOptions { route: Some(RouteMode::Body), ..sim_opts("body") })
        }
        PlannerKind::Fixed => {
            let mut one = scenario.clone();
            one.configurations.truncate(1);
            let mut rec = shapeshift::run::oracle::run(&one, &paper_opts("fixed"));
            rec.configurations = scenario.configurations.clone();
            rec
        }
        PlannerKind::Classic => run_classic(scenario, &ClassicParams::default(), o.seed, o.max_steps),
        PlannerKind::Grid => {
            let opts = GridOptions { max_steps: o.max_steps, ..GridOptions::default() };
            let mut rec = run_grid(scenario, &opts).unwrap_or_else(|e| panic!("{e}"));
            rec.seed = o.seed;
            rec
        }
        PlannerKind::Reference => {
            // the step budget of the planners it is compared with
            let max_steps = Some(o.max_steps.unwrap_or(scenario.params.max_steps));
            let mut rec = plan_reference(
                scenario,
                &ReferenceOptions { objective: o.objective, max_steps, ..ReferenceOptions::default() },
            );
            rec.seed = o.seed;
            rec
        }
        PlannerKind::ReferenceBody => {
            let max_steps = Some(o.max_steps.unwrap_or(scenario.params.max_steps));
            let mut rec = plan_body_reference(
                scenario,
                &BodyReferenceOptions { objective: o.objective, max_steps, ..BodyReferenceOptions::default() },
            );
            rec.seed = o.seed;
            rec
        }
        PlannerKind::Sonar => shapeshift::run::sonar::run_sonar(
            scenario,
            &sim_opts("paper"),
            &shapeshift::sensing::sensors::SensorNoise::realistic(),
        ),
        PlannerKind::BodySonar => {
            use shapeshift::run::sonar::{run_sonar_with, SonarOptions};
            let so = SonarOptions {
                body_route: true,
                ..SonarOptions::with_noise(shapeshift::sensing::sensors::SensorNoise::realistic())
            };
            run_sonar_with(scenario, &sim_opts("body"), &so).record
        }
    }
}

/// A benchmark suite.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Suite {
    /// The paper's scenarios (fig. 2 with T / T,d / T,d,L; figs. 3-5) and the shared worlds.
    Paper,
    /// The trap scenarios.
    Traps,
    /// Seeded random worlds ([`shapeshift::baselines::randworld`]).
    Random,
    /// Dense clutter: random worlds of density 0.15 and 0.20, half of the obstacles discs, no
    /// barriers.
    Clutter,
    /// The queries of a MovingAI `.scen` file on its map (`bench --scen`; not in
    /// [`Suite::ALL`]).
    Map,
}

impl Suite {
    /// Every suite, in order.
    pub const ALL: [Suite; 4] = [Suite::Paper, Suite::Traps, Suite::Random, Suite::Clutter];

    /// The suite's name.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Paper => "paper",
            Suite::Traps => "traps",
            Suite::Random => "random",
            Suite::Clutter => "clutter",
            Suite::Map => "map",
        }
    }

    /// The suite named `s`.
    pub fn parse(s: &str) -> Option<Suite> {
        Suite::ALL.into_iter().find(|x| x.name() == s.trim())
    }
}

/// Clutter densities of the random suite.
pub const RANDOM_DENSITIES: [f64; 3] = [0.05, 0.10, 0.15];

/// Clutter densities of the clutter suite.
pub const CLUTTER_DENSITIES: [f64; 2] = [0.15, 0.20];

/// Configuration sets of the random suite when none are given.
pub const RANDOM_CONFIGS: [&[&str]; 2] = [&["T", "d", "L"], &["T", "d"]];

/// Where an instance's world comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A built-in scenario, with its configurations replaced when given.
    Builtin(String, Option<Vec<String>>),
    /// A random world of this spec and seed.
    Random(RandomSpec, u64),
    /// Query `query` of a MovingAI `.scen` file on the map `map` (built by
    /// [`crate::maps::map_instances`]).
    Map {
        /// The map file.
        map: String,
        /// The query's index in the `.scen` file.
        query: usize,
    },
}

/// An instance before its world is built (building a random one runs the reference
/// planner, so the CLI builds them in parallel).
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceSpec {
    /// The suite.
    pub suite: Suite,
    /// The world's name (the scenario's, or `random-d10-s3`).
    pub world: String,
    /// The experiment it belongs to in the OMPL logs: the built-in's name, or the random
    /// family (`random-d10`), whose runs are its seeds' worlds.
    pub experiment: String,
    /// The seeds to run; a random world has its own seed only.
    pub seeds: Vec<u64>,
    /// Where the world comes from.
    pub source: Source,
}

/// A built instance.
#[derive(Clone, Debug)]
pub struct Instance {
    /// What it was built from.
    pub spec: InstanceSpec,
    /// The scenario.
    pub scenario: Scenario,
    /// The allowed configurations, comma-separated.
    pub configs: String,
    /// The reference planner's shortest length over the allowed configurations (`None`:
    /// unreachable).
    pub optimal_length: Option<f64>,
    /// A map query's optimal length from its `.scen` file, metres (cells times the cell
    /// size); `None` for the other suites.
    pub scen_optimum: Option<f64>,
    /// The reference planner's graph of the instance's world, shared by the queries of a
    /// map (built once); `None`: each reference run builds its own.
    pub reference: Option<std::sync::Arc<shapeshift::baselines::reference::PreparedReference>>,
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// The instances of `suite` for `seeds`. `config_sets` replaces every world's configuration
/// set(s) by these; `None` keeps the suite's own (paper: fig. 2 with T / T,d / T,d,L, figs.
/// 3-5, two-gaps and slalom; traps: T,d,L; random: T,d,L and T,d).
pub fn instances(suite: Suite, seeds: &[u64], config_sets: Option<&[Vec<String>]>) -> Vec<InstanceSpec> {
    let mut out = Vec::new();
    let mut builtin = |world: &str, configs: Option<Vec<String>>| {
        out.push(InstanceSpec {
            suite,
            world: world.into(),
            experiment: world.into(),
            seeds: seeds.to_vec(),
            source: Source::Builtin(world.into(), configs),
        });
    };
    match suite {
        Suite::Paper => match config_sets {
            None => {
                for c in [&["T"][..], &["T", "d"], &["T", "d", "L"]] {
                    builtin("paper-fig2", Some(names(c)));
                }
                for w in ["paper-fig3", "paper-fig4", "paper-fig5", "two-gaps", "slalom"] {
                    builtin(w, None);
                }
            }
            Some(sets) => {
                for w in ["paper-fig2", "paper-complex", "two-gaps", "slalom"] {
                    for s in sets {
                        builtin(w, Some(s.clone()));
                    }
                }
            }
        },
        Suite::Traps => {
            for w in shapeshift::scenario::builtin::names().into_iter().filter(|n| n.starts_with("trap-")) {
                match config_sets {
                    None => builtin(w, None),
                    Some(sets) => {
                        for s in sets {
                            builtin(w, Some(s.clone()));
                        }
                    }
                }
            }
        }
        // built from a .scen file by maps::map_instances
        Suite::Map => {}
        Suite::Random | Suite::Clutter => {
            let default_sets: Vec<Vec<String>> = RANDOM_CONFIGS.iter().map(|c| names(c)).collect();
            let sets = config_sets.unwrap_or(&default_sets);
            let clutter = suite == Suite::Clutter;
            let densities: &[f64] = if clutter { &CLUTTER_DENSITIES } else { &RANDOM_DENSITIES };
            for &density in densities {
                for s in sets {
                    for &seed in seeds {
                        let family = format!("{}-d{:02}", suite.name(), (density * 100.0).round() as u32);
                        let spec = if clutter {
                            RandomSpec {
                                density,
                                configurations: s.clone(),
                                barriers: 0,
                                discs: 0.5,
                                bodies: true,
                                ..RandomSpec::default()
                            }
                        } else {
                            RandomSpec { density, configurations: s.clone(), bodies: true, ..RandomSpec::default() }
                        };
                        out.push(InstanceSpec {
                            suite,
                            world: format!("{family}-s{seed}"),
                            experiment: family,
                            seeds: vec![seed],
                            source: Source::Random(spec, seed),
                        });
                    }
                }
            }
        }
    }
    out
}

/// Builds an instance: loads or draws its world and computes the optimal length.
pub fn build(spec: &InstanceSpec) -> Result<Instance, String> {
    let (scenario, optimal_length) = match &spec.source {
        Source::Builtin(name, configs) => {
            let sc =
                shapeshift::scenario::builtin::get(name).ok_or_else(|| format!("no built-in scenario '{name}'"))?;
            let sc = match configs {
                Some(c) => sc.with_configurations(c).map_err(|e| format!("{name} with {}: {e}", c.join(",")))?,
                None => sc,
            };
            let opt = shortest_path(&sc, &ReferenceOptions::default()).map(|p| p.length);
            (sc, opt)
        }
        Source::Random(rs, seed) => {
            let rw = generate(rs, *seed, &spec.world).map_err(|e| format!("{}: {e}", spec.world))?;
            (rw.scenario, Some(rw.optimal_length))
        }
        Source::Map { map, .. } => return Err(format!("{map}: map queries are built by maps::map_instances")),
    };
    let configs = scenario.configurations.join(",");
    Ok(Instance { spec: spec.clone(), scenario, configs, optimal_length, scen_optimum: None, reference: None })
}

/// One job: instance index, planner, seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Index into the instance list.
    pub instance: usize,
    /// The planner.
    pub planner: PlannerKind,
    /// The seed.
    pub seed: u64,
}

/// Every job over `instances`: instance by instance, planner by planner (in the order
/// given), seed by seed.
pub fn jobs(instances: &[Instance], planners: &[PlannerKind]) -> Vec<Job> {
    let mut out = Vec::new();
    for (i, inst) in instances.iter().enumerate() {
        for &planner in planners {
            for &seed in &inst.spec.seeds {
                out.push(Job { instance: i, planner, seed });
            }
        }
    }
    out
}

/// The result of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The suite's name.
    pub suite: &'static str,
    /// The world's name.
    pub world: String,
    /// The OMPL experiment.
    pub experiment: String,
    /// The allowed configurations, comma-separated.
    pub configs: String,
    /// The planner.
    pub planner: PlannerKind,
    /// The seed.
    pub seed: u64,
    /// How the run ended.
    pub outcome: Outcome,
    /// Why it ended so, when the planner says (an unreachable target's reason).
    pub reason: Option<String>,
    /// Path length, metres (of the partial path when not reached).
    pub path_length: f64,
    /// The reference's shortest length, metres.
    pub optimal_length: Option<f64>,
    /// `path_length / optimal_length` of a reached run.
    pub ratio: Option<f64>,
    /// A map query's `.scen` optimum, metres.
    pub scen_optimum: Option<f64>,
    /// `path_length / scen_optimum` of a reached run.
    pub scen_ratio: Option<f64>,
    /// `path_length` over the body-aware reference's path length on the same instance,
    /// of a reached run, when the benchmark ran that planner there and it arrived (set by
    /// [`fill_body_ratios`]).
    pub ratio_body: Option<f64>,
    /// Poses in the run record.
    pub steps: usize,
    /// Transformations.
    pub transformations: usize,
    /// Local-minimum escapes.
    pub escapes: usize,
    /// Travel time, seconds.
    pub travel_time: f64,
    /// Distance from the last pose to the target, metres.
    pub goal_distance: f64,
    /// Violations the auditor found (0 = clean), with the planner's body model
    /// ([`PlannerKind::body_model`]).
    pub violations: usize,
    /// Planning time, microseconds (the only column that differs between runs).
    pub time_us: u64,
}

/// Fills in every row's [`Row::ratio_body`]: its length over that of the body-aware
/// reference's reached run on the same world, configuration set and seed (the first such
/// run when seeds differ only in their number: the planner uses no seed). Rows of an
/// instance where that planner did not run, or did not arrive, keep `None`.
pub fn fill_body_ratios(rows: &mut [Row]) {
    let body: Vec<((String, String), f64)> = rows
        .iter()
        .filter(|r| r.planner == PlannerKind::ReferenceBody && r.outcome == Outcome::Reached)
        .map(|r| ((r.world.clone(), r.configs.clone()), r.path_length))
        .collect();
    for r in rows.iter_mut() {
        let len = body.iter().find(|(k, _)| k.0 == r.world && k.1 == r.configs).map(|b| b.1);
        r.ratio_body = len.filter(|&l| l > 0.0 && r.outcome == Outcome::Reached).map(|l| r.path_length / l);
    }
}

/// Runs one job: the planner (timed), then the auditor.
pub fn run_job(instances: &[Instance], job: &Job) -> Row {
    run_job_with(instances, job, None)
}

/// [`run_job`] with a wall-clock bound on the paper, fixed and body-sonar runs (a run cut
/// by it ends `timeout`; see `RunOptions::time_limit`).
pub fn run_job_with(instances: &[Instance], job: &Job, time_limit: Option<std::time::Duration>) -> Row {
    let inst = &instances[job.instance];
    let opts = PlanOptions { seed: job.seed, time_limit, ..PlanOptions::default() };
    let t0 = std::time::Instant::now();
    let rec = match (&inst.reference, job.planner) {
        (Some(prepared), PlannerKind::Reference) => {
            let mut rec = prepared.plan(&inst.scenario);
            rec.seed = job.seed;
            rec
        }
        _ => run_planner(job.planner, &inst.scenario, &opts),
    };
    let time_us = t0.elapsed().as_micros() as u64;
    let violations = shapeshift::run::verify::verify_with(&inst.scenario, &rec, job.planner.body_model()).len();
    let reached = rec.outcome == Outcome::Reached;
    let last = rec.steps.last().map(|s| s.pos()).unwrap_or(inst.scenario.start);
    Row {
        suite: inst.spec.suite.name(),
        world: inst.spec.world.clone(),
        experiment: inst.spec.experiment.clone(),
        configs: inst.configs.clone(),
        planner: job.planner,
        seed: job.seed,
        outcome: rec.outcome,
        reason: rec.reason.clone(),
        path_length: rec.path_length,
        optimal_length: inst.optimal_length,
        ratio: inst.optimal_length.filter(|&o| reached && o > 0.0).map(|o| rec.path_length / o),
        scen_optimum: inst.scen_optimum,
        scen_ratio: inst.scen_optimum.filter(|&o| reached && o > 0.0).map(|o| rec.path_length / o),
        ratio_body: None,
        steps: rec.steps.len(),
        transformations: rec.transformations.len(),
        escapes: rec.escapes.len(),
        travel_time: rec.travel_time,
        goal_distance: last.dist(inst.scenario.goal),
        violations,
        time_us,
    }
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}")).unwrap_or_default()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The header of `results.csv`.
pub const CSV_HEADER: &str = "suite,world,configs,planner,seed,outcome,path_length,optimal_length,ratio,ratio_body,steps,transformations,escapes,violations,time_us";

/// The columns `results.csv` has before `time_us` when its runs are map queries: the
/// `.scen` optimum in metres and the path length over it.
pub const MAP_CSV_COLUMNS: &str = "scen_optimum,scen_ratio";

/// `results.csv`: one row per run, in job order (map queries: with [`MAP_CSV_COLUMNS`]).
/// Lengths in metres (4 decimals); `ratio`, `ratio_body` and `optimal_length` empty where
/// undefined; `time_us` (planning time, µs) last, the
/// only column that changes from one run of the benchmark to the next.
pub fn results_csv(rows: &[Row]) -> String {
    let map = rows.iter().any(|r| r.scen_optimum.is_some());
    let mut s = String::from(CSV_HEADER);
    if map {
        s = s.replace(",time_us", &format!(",{MAP_CSV_COLUMNS},time_us"));
    }
    s.push('\n');
    for r in rows {
        let extra = if map { format!("{},{},", opt(r.scen_optimum, 4), opt(r.scen_ratio, 4)) } else { String::new() };
        writeln!(
            s,
            "{},{},{},{},{},{},{:.4},{},{},{},{},{},{},{},{extra}{}",
            r.suite,
            csv_field(&r.world),
            csv_field(&r.configs),
            r.planner.name(),
            r.seed,
            r.outcome.as_str(),
            r.path_length,
            opt(r.optimal_length, 4),
            opt(r.ratio, 4),
            opt(r.ratio_body, 4),
            r.steps,
            r.transformations,
            r.escapes,
            r.violations,
            r.time_us
        )
        .unwrap();
    }
    s
}

/// The median (mean of the middle two for an even count); `None` when empty.
pub fn median(v: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// The `p`-th percentile by nearest rank (the smallest value with at least `p`% of the
/// values at or below it); `None` when empty.
pub fn percentile(v: &[f64], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return None;
    }
    let rank = ((p / 100.0) * v.len() as f64).ceil().max(1.0) as usize;
    Some(v[rank.min(v.len()) - 1])
}

/// Statistics of a group of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    /// Runs.
    pub runs: usize,
    /// Runs that reached the target.
    pub reached: usize,
    /// Runs whose instance the reference can solve.
    pub solvable: usize,
    /// Reached runs of solvable instances.
    pub reached_solvable: usize,
    /// Median length ratio of the reached runs.
    pub median_ratio: Option<f64>,
    /// 90th percentile of the length ratio of the reached runs.
    pub p90_ratio: Option<f64>,
    /// Median ratio to the body-aware reference ([`Row::ratio_body`]) of the reached runs.
    pub median_ratio_body: Option<f64>,
    /// Median planning time, microseconds.
    pub median_time_us: Option<f64>,
    /// Runs the auditor found fault with.
    pub unclean: usize,
}

/// Statistics of `rows`.
pub fn stats<'a>(rows: impl IntoIterator<Item = &'a Row>) -> Stats {
    let rows: Vec<&Row> = rows.into_iter().collect();
    let ratios: Vec<f64> = rows.iter().filter_map(|r| r.ratio).collect();
    let times: Vec<f64> = rows.iter().map(|r| r.time_us as f64).collect();
    let solvable = rows.iter().filter(|r| r.optimal_length.is_some()).count();
    Stats {
        runs: rows.len(),
        reached: rows.iter().filter(|r| r.outcome == Outcome::Reached).count(),
        solvable,
        reached_solvable: rows.iter().filter(|r| r.optimal_length.is_some() && r.outcome == Outcome::Reached).count(),
        median_ratio: median(&ratios),
        p90_ratio: percentile(&ratios, 90.0),
        median_ratio_body: median(&rows.iter().filter_map(|r| r.ratio_body).collect::<Vec<f64>>()),
        median_time_us: median(&times),
        unclean: rows.iter().filter(|r| r.violations > 0).count(),
    }
}

fn time_text(us: Option<f64>) -> String {
    match us {
        None => "-".into(),
        Some(t) if t < 1000.0 => format!("{t:.0} µs"),
        Some(t) if t < 1e6 => format!("{:.2} ms", t / 1e3),
        Some(t) => format!("{:.2} s", t / 1e6),
    }
}

fn ratio_text(r: Option<f64>) -> String {
    r.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into())
}

fn groups<'a, K: PartialEq>(
    rows: impl IntoIterator<Item = &'a Row>,
    key: impl Fn(&Row) -> K,
) -> Vec<(K, Vec<&'a Row>)> {
    let mut out: Vec<(K, Vec<&'a Row>)> = Vec::new();
    for r in rows {
        let k = key(r);
        match out.iter_mut().find(|(g, _)| *g == k) {
            Some((_, v)) => v.push(r),
            None => out.push((k, vec![r])),
        }
    }
    out
}

/// `summary.md`: per suite and planner, the success rate (reached / runs; with solvable
/// runs only when some are not), the median and 90th-percentile length ratio of the
/// reached runs to the reference's shortest path, and the median planning time; then the
/// same per world and configuration set. The only columns that change from one run of the
/// benchmark to the next are the planning times (the last column of each table).
pub fn summary_md(rows: &[Row], command: &str) -> String {
    let mut s = String::new();
    writeln!(s, "# Benchmark summary\n").unwrap();
    writeln!(s, "Command: `{command}`\n").unwrap();
    writeln!(
        s,
        "Ratio: path length over the reference planner's shortest path for the same world and \
         configuration set (reached runs only); that planner's discs make it a lower bound. \
         Ratio (body): path length over the body-aware reference's (`reference-body`: the \
         real bodies on a lattice, a path they can drive), where the benchmark ran it and it \
         arrived. Success: runs that reached the target; on \
         worlds the reference proves unreachable no planner can, so those are counted apart. \
         Planning time: wall time of the planner call on one core.\n"
    )
    .unwrap();
    let table = |s: &mut String, title: &str, by_world: bool| {
        writeln!(s, "## {title}\n").unwrap();
        if by_world {
            writeln!(s, "| suite | world | configurations | planner | runs | success | median ratio | p90 ratio | escapes (median) | median planning time |").unwrap();
            writeln!(s, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
        } else {
            writeln!(
                s,
                "| suite | planner | runs | success | median ratio | p90 ratio | median ratio (body) | median planning time |"
            )
            .unwrap();
            writeln!(s, "|---|---|---|---|---|---|---|---|").unwrap();
        }
        let gs = groups(rows, |r| {
            if by_world {
                (r.suite, r.experiment.clone(), r.configs.clone(), r.planner)
            } else {
                (r.suite, String::new(), String::new(), r.planner)
            }
        });
        // planners of a suite (or world) together, in the order they appear
        for (k, g) in gs {
            let st = stats(g.iter().copied());
            let pct = |a: usize, b: usize| if b == 0 { 0.0 } else { 100.0 * a as f64 / b as f64 };
            let mut success = format!("{}/{} ({:.0}%)", st.reached, st.runs, pct(st.reached, st.runs));
            if st.solvable < st.runs {
                write!(
                    success,
                    "; {}/{} solvable ({:.0}%)",
                    st.reached_solvable,
                    st.solvable,
                    pct(st.reached_solvable, st.solvable)
                )
                .unwrap();
            }
            if st.unclean > 0 {
                write!(success, "; **{} failed the auditor**", st.unclean).unwrap();
            }
            if by_world {
                let esc: Vec<f64> = g.iter().map(|r| r.escapes as f64).collect();
                writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    k.0,
                    k.1,
                    k.2,
                    k.3.name(),
                    st.runs,
                    success,
                    ratio_text(st.median_ratio),
                    ratio_text(st.p90_ratio),
                    median(&esc).map(|e| format!("{e}")).unwrap_or_default(),
                    time_text(st.median_time_us)
                )
                .unwrap();
            } else {
                writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} |",
                    k.0,
                    k.3.name(),
                    st.runs,
                    success,
                    ratio_text(st.median_ratio),
                    ratio_text(st.p90_ratio),
                    ratio_text(st.median_ratio_body),
                    time_text(st.median_time_us)
                )
                .unwrap();
            }
        }
        writeln!(s).unwrap();
    };
    table(&mut s, "Per suite and planner", false);
    table(&mut s, "Per world and planner", true);
    endings_table(&mut s, rows);
    if rows.iter().any(|r| r.scen_optimum.is_some()) {
        map_table(&mut s, rows);
    }
    s
}

/// The runs that did not arrive, per suite and planner: how they ended and why.
fn endings_table(s: &mut String, rows: &[Row]) {
    let failed: Vec<&Row> = rows.iter().filter(|r| r.outcome != Outcome::Reached).collect();
    if failed.is_empty() {
        return;
    }
    writeln!(
        s,
        "## Runs that did not arrive
"
    )
    .unwrap();
    writeln!(s, "| suite | planner | stuck | timeout | unreachable | reasons given |").unwrap();
    writeln!(s, "|---|---|---|---|---|---|").unwrap();
    for (k, g) in groups(failed, |r| (r.suite, r.planner)) {
        let count = |o: Outcome| g.iter().filter(|r| r.outcome == o).count();
        let reasons = groups(g.iter().copied().filter(|r| r.reason.is_some()), |r| r.reason.clone());
        let reasons: Vec<String> =
            reasons.iter().map(|(why, rs)| format!("{} ({})", why.as_deref().unwrap_or_default(), rs.len())).collect();
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            k.0,
            k.1.name(),
            count(Outcome::Stuck),
            count(Outcome::Timeout),
            count(Outcome::Unreachable),
            if reasons.is_empty() { "-".into() } else { reasons.join("; ") }
        )
        .unwrap();
    }
    writeln!(s).unwrap();
}

/// The table of map queries: path lengths against the `.scen` optimum (metres) as well as
/// against the reference planner.
fn map_table(s: &mut String, rows: &[Row]) {
    writeln!(s, "## Map queries against the .scen optimum\n").unwrap();
    writeln!(
        s,
        "Ratio to the .scen optimum: path length over the query's optimal 8-connected grid length \
         times the cell size (reached runs). A planner free to move at any angle, and narrower \
         than a cell, may be shorter than it.\n"
    )
    .unwrap();
    writeln!(s, "| map | configurations | planner | runs | success | median ratio to reference | median ratio to .scen | min / max ratio to .scen | median planning time |").unwrap();
    writeln!(s, "|---|---|---|---|---|---|---|---|---|").unwrap();
    let map_rows = rows.iter().filter(|r| r.scen_optimum.is_some());
    for (k, g) in groups(map_rows, |r| (r.experiment.clone(), r.configs.clone(), r.planner)) {
        let st = stats(g.iter().copied());
        let sr: Vec<f64> = g.iter().filter_map(|r| r.scen_ratio).collect();
        let lo = sr.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = sr.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let range = if sr.is_empty() { "-".into() } else { format!("{lo:.3} / {hi:.3}") };
        let pct = if st.runs == 0 { 0.0 } else { 100.0 * st.reached as f64 / st.runs as f64 };
        let mut success = format!("{}/{} ({pct:.0}%)", st.reached, st.runs);
        if st.unclean > 0 {
            write!(success, "; **{} failed the auditor**", st.unclean).unwrap();
        }
        writeln!(
            s,
            "| {} | {} | {} | {} | {success} | {} | {} | {range} | {} |",
            k.0,
            k.1,
            k.2.name(),
            st.runs,
            ratio_text(st.median_ratio),
            ratio_text(median(&sr)),
            time_text(st.median_time_us)
        )
        .unwrap();
    }
    writeln!(s).unwrap();
}

/// What an OMPL log says about the machine and the benchmark as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct LogMeta {
    /// The library's version (`shapeshift version X`).
    pub version: String,
    /// Host name (no whitespace).
    pub hostname: String,
    /// Start of the benchmark, e.g. `2025-Jan-31 12:00:00` (UTC).
    pub date: String,
    /// CPU description, one or more lines (empty: left out).
    pub cpuinfo: String,
    /// Wall time of the whole benchmark, seconds.
    pub total_seconds: f64,
    /// The command that ran it.
    pub command: String,
}

/// The run properties a map query's OMPL log has after [`OMPL_PROPERTIES`]: the `.scen`
/// optimum (metres) and the path length over it.
pub const MAP_OMPL_PROPERTIES: [(&str, &str); 2] = [("scen optimal length", "REAL"), ("scen length ratio", "REAL")];

/// The outcome enum of the OMPL logs, in code order.
pub const OUTCOME_ENUM: [Outcome; 4] = [Outcome::Reached, Outcome::Stuck, Outcome::Timeout, Outcome::Unreachable];

/// The run properties of the OMPL logs, with their types.
pub const OMPL_PROPERTIES: [(&str, &str); 15] = [
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("correct solution", "BOOLEAN"),
    ("solution length", "REAL"),
    ("solution segments", "INTEGER"),
    ("solution difference", "REAL"),
    ("optimal length", "REAL"),
    ("length ratio", "REAL"),
    ("travel time", "REAL"),
    ("transformations", "INTEGER"),
    ("escapes", "INTEGER"),
    ("steps", "INTEGER"),
    ("seed", "INTEGER"),
    ("outcome", "INTEGER"),
    ("auditor violations", "INTEGER"),
];

fn no_ws(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join("_")
}

/// The OMPL experiment name of an experiment and configuration set (no whitespace).
pub fn experiment_name(experiment: &str, configs: &str) -> String {
    no_ws(&format!("{experiment}.{configs}"))
}

/// One OMPL benchmark log for the runs of one experiment and configuration set (`rows`
/// all of the same experiment and configurations): the grammar of OMPL's benchmark
/// documentation ("The benchmark logfile format"). The experiment is the world (for a
/// random family: the family, one world per seed); each planner has one run per seed.
/// Planner names, property values and host name carry no whitespace; a measurement that
/// does not apply (the length of a run that did not arrive) is empty. No time or memory
/// limit applies to a run: both are written as 0.
pub fn ompl_log(rows: &[&Row], meta: &LogMeta, instance: &Instance) -> String {
    let first = rows.first().copied();
    let mut s = String::new();
    writeln!(s, "{}", meta.version).unwrap();
    let exp = first.map(|r| experiment_name(&r.experiment, &r.configs)).unwrap_or_else(|| "empty".into());
    writeln!(s, "Experiment {exp}").unwrap();
    let sc = &instance.scenario;
    let random = matches!(instance.spec.source, Source::Random(..));
    let map = matches!(instance.spec.source, Source::Map { .. });
    writeln!(s, "{} experiment properties", if random { 1 } else { 2 }).unwrap();
    writeln!(s, "configurations INTEGER = {}", sc.configurations.len()).unwrap();
    if !random {
        writeln!(s, "obstacles INTEGER = {}", sc.world.obstacles.len()).unwrap();
    }
    writeln!(s, "Running on {}", no_ws(&meta.hostname)).unwrap();
    writeln!(s, "Starting at {}", meta.date).unwrap();
    writeln!(s, "<<<|").unwrap();
    writeln!(s, "shapeshift bench: suite {}, world {}", instance.spec.suite.name(), instance.spec.experiment).unwrap();
    if random {
        writeln!(s, "one seeded random world per seed (random-dNN-sSEED), each solvable by the reference planner")
            .unwrap();
    } else if let Source::Map { map, .. } = &instance.spec.source {
        let b = sc.world.bounds;
        writeln!(
            s,
            "map {map}: bounds [{}, {}, {}, {}], {} obstacles; one run per query and seed (world MAP-qK: query K of the .scen file)",
            b.min.x,
            b.min.y,
            b.max.x,
            b.max.y,
            sc.world.obstacles.len()
        )
        .unwrap();
    } else {
        let b = sc.world.bounds;
        writeln!(
            s,
            "bounds [{}, {}, {}, {}], start ({}, {}), goal ({}, {}), {} obstacles",
            b.min.x,
            b.min.y,
            b.max.x,
            b.max.y,
            sc.start.x,
            sc.start.y,
            sc.goal.x,
            sc.goal.y,
            sc.world.obstacles.len()
        )
        .unwrap();
    }
    writeln!(s, "configurations {}", sc.configurations.join(",")).unwrap();
    for c in sc.allowed() {
        writeln!(s, "  {}: half-width {} m, speed {} m/s", c.name, c.half_width, c.speed).unwrap();
    }
    writeln!(s, "command: {}", meta.command).unwrap();
    writeln!(s, "|>>>").unwrap();
    if !meta.cpuinfo.trim().is_empty() {
        writeln!(s, "<<<|").unwrap();
        for l in meta.cpuinfo.lines().filter(|l| !l.starts_with("|>>>")) {
            writeln!(s, "{l}").unwrap();
        }
        writeln!(s, "|>>>").unwrap();
    }
    let seed0 = rows.iter().map(|r| r.seed).min().unwrap_or(0);
    writeln!(s, "{seed0} is the random seed").unwrap();
    writeln!(s, "0 seconds per run").unwrap();
    writeln!(s, "0 MB per run").unwrap();
    let planners =
        groups(rows.iter().copied(), |r| r.planner).into_iter().map(|(p, g)| (p, g.len())).collect::<Vec<_>>();
    if let Some(&(_, n)) = planners.first() {
        if planners.iter().all(|&(_, m)| m == n) {
            writeln!(s, "{n} runs per planner").unwrap();
        }
    }
    writeln!(s, "{} seconds spent to collect the data", meta.total_seconds).unwrap();
    writeln!(s, "1 enum type").unwrap();
    let values: Vec<&str> = OUTCOME_ENUM.iter().map(|o| o.as_str()).collect();
    writeln!(s, "outcome|{}", values.join("|")).unwrap();
    writeln!(s, "{} planners", planners.len()).unwrap();
    for (p, _) in &planners {
        writeln!(s, "{}", p.name()).unwrap();
        let common: Vec<(&str, String)> = match p {
            PlannerKind::Paper => {
                vec![("configuration switching", "Table1".into()), ("escape", "adaptive_GA".into())]
            }
            PlannerKind::Fixed => {
                vec![("configuration switching", "off".into()), ("escape", "adaptive_GA".into())]
            }
            PlannerKind::PaperMemory => vec![
                ("configuration switching", "Table1".into()),
                ("escape", "adaptive_GA".into()),
                ("route", "memory".into()),
            ],
            PlannerKind::Body => vec![("configuration switching", "body_lattice".into()), ("route", "body".into())],
            PlannerKind::Classic => {
                let c = ClassicParams::default();
                vec![("k_att", c.k_att.to_string()), ("eta", c.eta.to_string()), ("rho0", c.rho0.to_string())]
            }
            PlannerKind::Grid => {
                let g = GridOptions::default();
                vec![("cell", g.cell.to_string()), ("lookahead", g.lookahead.to_string()), ("unknown", "free".into())]
            }
            PlannerKind::Reference => vec![("objective", "length".into())],
            PlannerKind::ReferenceBody => {
                let b = BodyReferenceOptions::default();
                vec![
                    ("objective", "length".into()),
                    ("lattice spacing", b.spacing.to_string()),
                    ("headings", b.headings.to_string()),
                ]
            }
            PlannerKind::Sonar => vec![
                ("configuration switching", "Table1".into()),
                ("escape", "adaptive_GA".into()),
                ("perception", "sonar".into()),
                ("noise", "realistic".into()),
            ],
            PlannerKind::BodySonar => {
                let so = shapeshift::run::sonar::SonarOptions::default();
                vec![
                    ("route", "body".into()),
                    ("route margin", so.route_margin.to_string()),
                    ("narrow cost", so.route_narrow_cost.to_string()),
                    ("perception", "sonar".into()),
                    ("noise", "realistic".into()),
                ]
            }
        };
        writeln!(s, "{} common properties", common.len()).unwrap();
        for (k, v) in common {
            writeln!(s, "{k} = {}", no_ws(&v)).unwrap();
        }
        let extra: &[(&str, &str)] = if map { &MAP_OMPL_PROPERTIES } else { &[] };
        writeln!(s, "{} properties for each run", OMPL_PROPERTIES.len() + extra.len()).unwrap();
        for (name, ty) in OMPL_PROPERTIES.iter().chain(extra) {
            writeln!(s, "{name} {ty}").unwrap();
        }
        let runs: Vec<&&Row> = rows.iter().filter(|r| r.planner == *p).collect();
        writeln!(s, "{} runs", runs.len()).unwrap();
        for r in runs {
            let reached = r.outcome == Outcome::Reached;
            let real = |x: f64| if x.is_finite() { format!("{x}") } else { String::new() };
            let code = OUTCOME_ENUM.iter().position(|o| *o == r.outcome).unwrap_or(0);
            let vals = [
                format!("{:.6}", r.time_us as f64 * 1e-6),
                (reached as u8).to_string(),
                ((r.violations == 0) as u8).to_string(),
                if reached { real(r.path_length) } else { String::new() },
                if reached { r.steps.saturating_sub(1).to_string() } else { String::new() },
                real(r.goal_distance),
                r.optimal_length.map(real).unwrap_or_default(),
                r.ratio.map(real).unwrap_or_default(),
                real(r.travel_time),
                r.transformations.to_string(),
                r.escapes.to_string(),
                r.steps.to_string(),
                r.seed.to_string(),
                code.to_string(),
                r.violations.to_string(),
            ];
            for v in vals {
                write!(s, "{v}; ").unwrap();
            }
            if map {
                for v in [r.scen_optimum, r.scen_ratio] {
                    write!(s, "{}; ", v.map(real).unwrap_or_default()).unwrap();
                }
            }
            s.push('\n');
        }
        writeln!(s, ".").unwrap();
    }
    s
}

/// The UTC date `secs` seconds after 1970 as OMPL writes it (`2025-Jan-31 12:00:00`).
pub fn ompl_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // days to civil date (H. Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    const MONTHS: [&str; 12] = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"];
    format!("{y}-{}-{d:02} {:02}:{:02}:{:02}", MONTHS[(m - 1) as usize], rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_percentile() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(percentile(&v, 90.0), Some(9.0));
        assert_eq!(percentile(&v, 100.0), Some(10.0));
        assert_eq!(percentile(&[5.0], 90.0), Some(5.0));
    }

    #[test]
    fn dates() {
        assert_eq!(ompl_date(0), "1970-Jan-01 00:00:00");
        assert_eq!(ompl_date(951_782_400 + 3661), "2000-Feb-29 01:01:01");
        assert_eq!(ompl_date(1_767_225_599), "2025-Dec-31 23:59:59");
    }

    #[test]
    fn every_planner_passes_the_auditor_on_a_paper_scenario() {
        let sc = shapeshift::scenario::builtin::get("paper-fig4").unwrap();
        for p in PlannerKind::ALL {
            let rec = run_planner(p, &sc, &PlanOptions::default());
            if p == PlannerKind::Sonar {
                assert_eq!((rec.planner.as_str(), rec.perception.as_deref()), ("paper", Some("sonar")));
            } else if p == PlannerKind::BodySonar {
                assert_eq!((rec.planner.as_str(), rec.perception.as_deref()), ("body", Some("sonar")));
            } else {
                assert_eq!(rec.planner, p.name());
            }
            assert_eq!(rec.configurations, sc.configurations);
            let v = shapeshift::run::verify::verify_with(&sc, &rec, p.body_model());
            assert!(v.is_empty(), "{}: {v:?}", p.name());
        }
        let fixed = run_planner(PlannerKind::Fixed, &sc, &PlanOptions::default());
        assert!(fixed.transformations.is_empty() && fixed.steps.iter().all(|s| s.configuration == "T"));
    }

    #[test]
    fn the_summary_says_how_and_why_runs_did_not_arrive() {
        let spec = instances(Suite::Paper, &[0], None).into_iter().next().unwrap();
        let inst = vec![build(&spec).unwrap()];
        let job = Job { instance: 0, planner: PlannerKind::Paper, seed: 0 };
        let reached = run_job(&inst, &job);
        assert!(!summary_md(std::slice::from_ref(&reached), "x").contains("did not arrive"));
        let stuck = Row { outcome: Outcome::Stuck, ..reached.clone() };
        let closed = Row { outcome: Outcome::Unreachable, reason: Some("all closed".into()), ..reached.clone() };
        let md = summary_md(&[reached, stuck, closed.clone(), closed], "x");
        assert!(md.contains("## Runs that did not arrive"), "{md}");
        assert!(md.contains("| paper | paper | 1 | 0 | 2 | all closed (2) |"), "{md}");
    }
}
