//! The fixed-step run loop: from a scenario to a run record.

use crate::aga::GaMode;
use crate::escape::{DistanceField, EscapeFollow, EscapeProblem, FollowStep, Memory, TrapDetector};
use crate::geometry::Vec2;
use crate::planner::{Planner, Pose};
use crate::record::{Escape, Outcome, RunRecord, Step};
use crate::scenario::Scenario;
use rand::SeedableRng;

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
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { seed: 0, max_steps: None, planner: "paper".into(), escape: None, ga: None, time_limit: None }
    }
}

/// Runs the paper's planner on `scenario` until it reaches the target, is stuck or times out.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> RunRecord {
    run_collecting(scenario, opts, None)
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
    pub params: crate::escape::EscapeParams,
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
    mut snapshots: Option<&mut Vec<EscapeSnapshot>>,
) -> RunRecord {
    let deadline = opts.time_limit.and_then(|d| std::time::Instant::now().checked_add(d));
    let allowed: Vec<_> = scenario.allowed().into_iter().cloned().collect();
    let mut params = scenario.params.clone();
    if let Some(e) = opts.escape {
        params.escape.enabled = e;
    }
    if let Some(m) = opts.ga {
        params.escape.ga.mode = m;
    }
    let esc = params.escape.clone();
    let mut planner = Planner::new(&scenario.world, &params, &allowed, scenario.goal);
    let max_steps = opts.max_steps.unwrap_or(params.max_steps);
    let narrowest = allowed.iter().map(|c| c.half_width).fold(f64::INFINITY, f64::min);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed);
    let mut memory = Memory::new(esc.visit_cell);
    let mut detector = TrapDetector::default();
    let mut follow: Option<EscapeFollow> = None;
    let mut escapes: Vec<Escape> = Vec::new();
    let mut segments = Vec::new();
    let mut trail: Vec<Vec2> = Vec::new();

    let mut pose = Pose { pos: scenario.start, heading: scenario.start_heading };
    let mut config = 0usize;
    let mut t = 0.0;
    let step_at = |t: f64, pose: &Pose, c: usize| Step {
        t,
        x: pose.pos.x,
        y: pose.pos.y,
        heading: pose.heading,
        configuration: allowed[c].name.clone(),
    };
    let mut steps = vec![step_at(t, &pose, config)];
    let mut best = pose.pos.dist(scenario.goal);
    let mut since_best = 0usize;
    let outcome = loop {
        if pose.pos.dist(scenario.goal) <= scenario.goal_tolerance {
            if let Some(last) = planner.final_step(&pose, config) {
                t += last.pos.dist(pose.pos) / allowed[config].speed;
                pose = last;
                steps.push(step_at(t, &pose, config));
            }
            break Outcome::Reached;
        }
        if steps.len() > max_steps || deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break Outcome::Timeout;
        }
        let via = follow.as_ref().and_then(|f| f.aim(pose.pos, &esc));
        let r = planner.step_toward(&pose, config, via);
        if esc.enabled {
            memory.observe(&scenario.world, planner.seen_edges());
        }
        if r.config != config {
            // transform standing here: a new step at the same pose in the new configuration
            config = r.config;
            steps.push(step_at(t, &pose, config));
        }
        let mut trapped: Option<&'static str> = None;
        match r.next {
            None => trapped = Some("no move"),
            Some(next) => {
                t += next.pos.dist(pose.pos) / allowed[config].speed;
                pose = next;
                steps.push(step_at(t, &pose, config));
                if esc.enabled {
                    memory.visit(pose.pos, 1);
                }
            }
        }
        let d = pose.pos.dist(scenario.goal);
        if d < best - 0.05 {
            best = d;
            since_best = 0;
        } else {
            since_best += 1;
        }
        let clearance = narrowest + params.safety_margin;
        if let Some(f) = follow.as_mut() {
            let mut step = f.advance(pose.pos, d, trapped.is_some(), &esc);
            if step == FollowStep::NeedField {
                segments.clear();
                memory.segments_near(&scenario.world, pose.pos, esc.memory_radius, &mut segments);
                f.set_field(DistanceField::build(
                    &scenario.world,
                    &segments,
                    scenario.goal,
                    clearance,
                    esc.field_cells,
                ));
                step = FollowStep::Go;
            }
            if step == FollowStep::Done {
                follow = None;
                detector.reset();
                since_best = 0;
            } else if f.guided() && detector.update(pose.pos, d, &esc) == Some("oscillation") {
                // the memory was wrong or incomplete: trapped again while guided (going
                // away from the target is expected here, so only oscillation counts)
                trapped = Some("oscillation while guided");
            }
        } else if esc.enabled && trapped.is_none() {
            trapped = detector.update(pose.pos, d, &esc);
        }
        let can_escape = esc.enabled && escapes.len() < esc.max_escapes;
        if let Some(why) = trapped {
            if !can_escape {
                break Outcome::Stuck;
            }
            // the GA picks via-points among what the robot has sensed
            segments.clear();
            memory.segments_near(&scenario.world, pose.pos, esc.memory_radius, &mut segments);
            memory.visit(pose.pos, 10);
            let field = DistanceField::build(
                &scenario.world,
                &segments,
                scenario.goal,
                narrowest + params.safety_margin,
                esc.field_cells,
            );
            trail.clear();
            trail.extend(steps.iter().map(|s| s.pos()));
            let problem = EscapeProblem {
                trail: &trail,
                field: Some(&field),
                from: pose.pos,
                goal: scenario.goal,
                segments: &segments,
                world: &scenario.world,
                clearance: narrowest + params.safety_margin,
                memory: &memory,
                params: &esc,
            };
            if let Some(out) = snapshots.as_deref_mut() {
                out.push(EscapeSnapshot {
                    scenario: scenario.name.clone(),
                    from: pose.pos,
                    segments: segments.clone(),
                    memory: memory.clone(),
                    field: field.clone(),
                    trail: trail.clone(),
                    clearance: narrowest + params.safety_margin,
                    params: esc.clone(),
                });
            }
            let res = problem.solve(&mut rng);
            let via = problem.via_points(&res.best);
            escapes.push(Escape::from_ga(steps.len() - 1, why, &res, &via));
            follow = Some(EscapeFollow::new(via, d));
            detector.reset();
            since_best = 0;
        } else if since_best >= params.stuck_window && !can_escape {
            break Outcome::Stuck;
        }
    };
    RunRecord::from_steps(
        &scenario.name,
        &opts.planner,
        scenario.configurations.clone(),
        opts.seed,
        outcome,
        steps,
        escapes,
    )
}
