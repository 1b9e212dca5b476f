//! The fixed-step run loop: from a scenario to a run record.

use crate::planner::{Planner, Pose};
use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::Scenario;

/// Options of a run that are not planner coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Seed of the run's random choices. Default 0.
    pub seed: u64,
    /// Override of `PlannerParams::max_steps`. Default `None`.
    pub max_steps: Option<usize>,
    /// Planner name written into the record. Default `"paper"`.
    pub planner: String,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { seed: 0, max_steps: None, planner: "paper".into() }
    }
}

/// Runs the paper's planner on `scenario` until it reaches the target, is stuck or times out.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> RunRecord {
    let allowed: Vec<_> = scenario.allowed().into_iter().cloned().collect();
    let params = &scenario.params;
    let mut planner = Planner::new(&scenario.world, params, &allowed, scenario.goal);
    let max_steps = opts.max_steps.unwrap_or(params.max_steps);
    let mut pose = Pose { pos: scenario.start, heading: scenario.start_heading };
    let mut config = 0usize;
    let mut t = 0.0;
    let mut steps =
        vec![Step { t, x: pose.pos.x, y: pose.pos.y, heading: pose.heading, configuration: allowed[0].name.clone() }];
    let mut best = pose.pos.dist(scenario.goal);
    let mut since_best = 0usize;
    let outcome = loop {
        if pose.pos.dist(scenario.goal) <= scenario.goal_tolerance {
            if let Some(last) = planner.final_step(&pose, config) {
                t += last.pos.dist(pose.pos) / allowed[config].speed;
                pose = last;
                steps.push(Step {
                    t,
                    x: pose.pos.x,
                    y: pose.pos.y,
                    heading: pose.heading,
                    configuration: allowed[config].name.clone(),
                });
            }
            break Outcome::Reached;
        }
        if steps.len() > max_steps {
            break Outcome::Timeout;
        }
        let r = planner.step(&pose, config);
        if r.config != config {
            // transform standing here: a new step at the same pose in the new configuration
            config = r.config;
            steps.push(Step {
                t,
                x: pose.pos.x,
                y: pose.pos.y,
                heading: pose.heading,
                configuration: allowed[config].name.clone(),
            });
        }
        let Some(next) = r.next else { break Outcome::Stuck };
        t += next.pos.dist(pose.pos) / allowed[config].speed;
        pose = next;
        steps.push(Step {
            t,
            x: pose.pos.x,
            y: pose.pos.y,
            heading: pose.heading,
            configuration: allowed[config].name.clone(),
        });
        let d = pose.pos.dist(scenario.goal);
        if d < best - 0.05 {
            best = d;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= params.stuck_window {
                break Outcome::Stuck;
            }
        }
    };
    RunRecord::from_steps(
        &scenario.name,
        &opts.planner,
        scenario.configurations.clone(),
        opts.seed,
        outcome,
        steps,
        Vec::new(),
    )
}
