//! The fixed-step run loop: from a scenario to a run record.

use crate::geometry::{Pose, Vec2};
use crate::planning::aga::GaMode;
use crate::planning::escape::{DistanceField, EscapeProblem, Memory};
use crate::record::{RunRecord, Step};
use crate::run::navigator::Navigator;
use crate::scenario::{Scenario, ScenarioError};

/// Options of a run that are not planner coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Seed of the run's random choices. Default 0.
    pub seed: u64,
    /// Override of `PlannerParams::max_steps`. Default `None`.
    pub max_steps: Option<usize>,
    /// Planner name written into the record. Default `"paper"`.
    pub planner: String,
    /// Override of `escape.enabled` (`--no-escape` sets false). Default `None`.
    pub escape: Option<bool>,
    /// Override of the GA's mode (`--ga`). Default `None`.
    pub ga: Option<GaMode>,
    /// A wall-clock bound on the run (`--time-limit`): when it has passed, the run ends
    /// with outcome `timeout` at the next step. The record holds no time of the clock, but
    /// where a run is cut depends on the machine: with a limit, the same seed may give a
    /// different (shorter) record. Default `None`.
    pub time_limit: Option<std::time::Duration>,
    /// Override of `planner.route.mode` (`--route`). Default `None`.
    pub route: Option<crate::planning::route::RouteMode>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            seed: 0,
            max_steps: None,
            planner: "paper".into(),
            escape: None,
            ga: None,
            time_limit: None,
            route: None,
        }
    }
}

/// Runs the paper's planner on `scenario` until it reaches the target, is stuck or times
/// out: [`Navigator`] driven by a fixed-step loop, each step `speed * dt` long.
///
/// The scenario must be valid, as every loader and [`Scenario::from_world`] make it; one
/// built in code is checked by [`try_run`] (or [`Scenario::validate`]). Panics with the
/// validation's message on an invalid one.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> RunRecord {
    try_run(scenario, opts).unwrap_or_else(|e| panic!("{e}"))
}

/// [`run`] on a scenario that is first validated as the file loader validates a file.
pub fn try_run(scenario: &Scenario, opts: &RunOptions) -> Result<RunRecord, ScenarioError> {
    run_navigator(scenario, opts, false).map(|(rec, _)| rec)
}

/// Everything an escape's GA saw at one trap, owned, so the problem can be posed again
/// (`ga-compare` runs the three GA modes on it).
#[derive(Clone, Debug)]
pub struct EscapeSnapshot {
    /// The scenario's name.
    pub scenario: String,
    /// Where the robot stood.
    pub from: Vec2,
    /// Remembered obstacle segments near it.
    pub segments: Vec<(Vec2, Vec2)>,
    /// The memory (visits).
    pub memory: Memory,
    /// The cost-to-go over memory.
    pub field: DistanceField,
    /// The robot's path so far.
    pub trail: Vec<Vec2>,
    /// Clearance of the escape path.
    pub clearance: f64,
    /// The escape coefficients.
    pub params: crate::planning::escape::EscapeParams,
}

impl EscapeSnapshot {
    /// The escape problem again.
    pub fn problem<'a>(&'a self, scenario: &'a Scenario) -> EscapeProblem<'a> {
        EscapeProblem {
            from: self.from,
            goal: scenario.goal,
            segments: &self.segments,
            world: &scenario.world,
            clearance: self.clearance,
            memory: &self.memory,
            field: Some(&self.field),
            trail: &self.trail,
            params: &self.params,
        }
    }
}

/// [`run`], keeping a snapshot of every escape problem in `snapshots` when given.
pub fn run_collecting(
    scenario: &Scenario,
    opts: &RunOptions,
    snapshots: Option<&mut Vec<EscapeSnapshot>>,
) -> RunRecord {
    let (rec, snaps) = run_navigator(scenario, opts, snapshots.is_some()).unwrap_or_else(|e| panic!("{e}"));
    if let Some(out) = snapshots {
        out.extend(snaps);
    }
    rec
}

/// The loop: the navigator says what to do, the robot does it, each pose a step.
fn run_navigator(
    scenario: &Scenario,
    opts: &RunOptions,
    collect: bool,
) -> Result<(RunRecord, Vec<EscapeSnapshot>), ScenarioError> {
    let mut nav = Navigator::new(scenario, opts)?;
    if collect {
        nav.collect_snapshots();
    }
    let names: Vec<String> = nav.configurations().iter().map(|c| c.name.clone()).collect();
    let speeds: Vec<f64> = nav.configurations().iter().map(|c| c.speed).collect();
    let mut pose = Pose { pos: scenario.start, heading: scenario.start_heading };
    let mut config = 0usize;
    let mut t = 0.0;
    let step_at = |t: f64, pose: &Pose, c: usize| Step {
        t,
        x: pose.pos.x,
        y: pose.pos.y,
        heading: pose.heading,
        configuration: names[c].clone(),
    };
    let mut steps = vec![step_at(t, &pose, config)];
    let outcome = loop {
        let cmd = nav.step(&pose, config);
        if let Some(c) = cmd.transform {
            // transform standing here: a new step at the same pose in the new configuration
            config = c;
            steps.push(step_at(t, &pose, config));
        }
        if let Some(next) = cmd.next {
            t += next.pos.dist(pose.pos) / speeds[config];
            pose = next;
            steps.push(step_at(t, &pose, config));
        }
        if let Some(o) = cmd.outcome {
            break o;
        }
    };
    let escapes = nav.take_escapes();
    let snapshots = nav.take_snapshots();
    let mut rec = RunRecord::from_steps(
        &scenario.name,
        &opts.planner,
        scenario.configurations.clone(),
        opts.seed,
        outcome,
        steps,
        escapes,
    );
    rec.reason = nav.reason().map(str::to_string);
    Ok((rec, snapshots))
}
