//! Baseline: a navigation stack's grid replanner with the paper's senses (`--planner grid`).
//!
//! What a robotics engineer would run instead of the paper's method, built as a navigation
//! stack runs it (a costmap and a global grid planner replanning under the free-space
//! assumption, as ROS's NavFn or a D* Lite robot):
//!
//! - **senses**: the paper's visibility field ([`crate::planning::planner::field_rect`]), exactly as
//!   the paper's planner sees it; everything seen is remembered (merged edges,
//!   [`crate::planning::escape::Memory`]) and unknown space counts as free;
//! - **costmap**: square cells of [`GridOptions::cell`] (0.1 m), a cell open when its
//!   centre is at least the narrowest allowed configuration's half-width plus the
//!   scenario's `safety_margin` from everything remembered (the inflation by the robot's
//!   inscribed radius);
//! - **global plan**: the shortest way to the target over the open cells (Dijkstra from
//!   the target over 16 moves, [`crate::planning::route::RouteGrid`]), replanned whenever something
//!   newly seen comes near the plan;
//! - **local control**: the robot drives toward the farthest point of the plan within
//!   [`GridOptions::lookahead`] that its disc reaches straight, clear of what it
//!   remembers (a pure-pursuit follower with an exact collision check);
//! - **configuration**: the widest allowed configuration whose disc clears that straight
//!   way (wider only with the planner's `widen_margin` to spare, so it does not switch
//!   back and forth), changed standing.
//!
//! Like the navigation stacks it models, it treats the robot as a disc (its half-width):
//! the run auditor's body check reports where a long body would touch. It ends
//! `unreachable` when the remembered obstacles close every way for the narrowest disc,
//! `stuck` when its disc cannot move or makes no progress for the planner's
//! `stuck_window` steps, `timeout` after `max_steps`.

use crate::geometry::{Aabb, Pose, SweptSegment, Vec2};
use crate::planning::escape::Memory;
use crate::planning::planner::Planner;
use crate::planning::route::{RouteGrid, RouteParams};
use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::{Scenario, ScenarioError};
use crate::world::robot::Configuration;

/// The grid baseline's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct GridOptions {
    /// Side of the costmap's square cells, metres. Default 0.1.
    pub cell: f64,
    /// The follower aims at most this far along the plan, metres. Default 1.5.
    pub lookahead: f64,
    /// Most cells of the costmap (a larger sensed area gets larger cells). Default 16000000.
    pub max_cells: usize,
    /// Override of the scenario's step budget.
    pub max_steps: Option<usize>,
}

impl Default for GridOptions {
    fn default() -> Self {
        GridOptions { cell: 0.1, lookahead: 1.5, max_cells: 16_000_000, max_steps: None }
    }
}

/// The reason an unreachable grid run gives.
const UNREACHABLE: &str = "the remembered obstacles close every way to the target for the narrowest disc";

/// Runs the grid baseline on `scenario` (validated as the file loader validates it).
pub fn run_grid(scenario: &Scenario, opts: &GridOptions) -> Result<RunRecord, ScenarioError> {
    scenario.validate()?;
    let mut run = GridRun::new(scenario, opts);
    let outcome = run.drive();
    let mut rec = RunRecord::from_steps(
        &scenario.name,
        "grid",
        scenario.configurations.clone(),
        0,
        outcome,
        std::mem::take(&mut run.steps),
        Vec::new(),
    );
    if outcome == Outcome::Unreachable {
        rec.reason = Some(UNREACHABLE.to_string());
    }
    Ok(rec)
}

/// One run's state.
struct GridRun<'s> {
    sc: &'s Scenario,
    /// The allowed configurations, widest first.
    by_width: Vec<Configuration>,
    planner: Planner<'s>,
    memory: Memory,
    route: RouteGrid,
    route_params: RouteParams,
    lookahead: f64,
    max_steps: usize,
    fresh: Vec<(Vec2, Vec2)>,
    segments: Vec<(Vec2, Vec2)>,
    steps: Vec<Step>,
    pose: Pose,
    /// Index into `by_width`.
    config: usize,
    /// The point aimed at last.
    last_target: Option<Vec2>,
    t: f64,
}

impl<'s> GridRun<'s> {
    fn new(sc: &'s Scenario, opts: &GridOptions) -> Self {
        let allowed: Vec<_> = sc.allowed().into_iter().cloned().collect();
        let planner = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
        let mut by_width = allowed.clone();
        by_width.sort_by(|a, b| b.half_width.total_cmp(&a.half_width));
        let config = by_width.iter().position(|c| c.name == allowed[0].name).unwrap_or(0);
        let pose = Pose { pos: sc.start, heading: sc.start_heading };
        let route_params = RouteParams { cell: opts.cell, max_cells: opts.max_cells, ..RouteParams::default() };
        GridRun {
            sc,
            planner,
            memory: Memory::new(sc.params.escape.visit_cell),
            route: RouteGrid::default(),
            route_params,
            lookahead: opts.lookahead,
            max_steps: opts.max_steps.unwrap_or(sc.params.max_steps),
            fresh: Vec::new(),
            segments: Vec::new(),
            steps: vec![Step {
                t: 0.0,
                x: pose.pos.x,
                y: pose.pos.y,
                heading: pose.heading,
                configuration: by_width[config].name.clone(),
            }],
            by_width,
            pose,
            config,
            last_target: None,
            t: 0.0,
        }
    }

    /// The disc radius of configuration `c` (half-width and margin).
    fn radius(&self, c: usize) -> f64 {
        self.by_width[c].half_width + self.sc.params.safety_margin
    }

    /// The control loop, to the run's end.
    fn drive(&mut self) -> Outcome {
        let mut best = f64::INFINITY;
        let mut since_best = 0;
        loop {
            if self.pose.pos.dist(self.sc.goal) <= self.sc.goal_tolerance {
                self.finish();
                return Outcome::Reached;
            }
            if self.steps.len() > self.max_steps {
                return Outcome::Timeout;
            }
            if self.sense_and_plan() {
                best = f64::INFINITY;
                since_best = 0;
            }
            let to_go = self.route.cost(self.pose.pos);
            if !to_go.is_finite() {
                return Outcome::Unreachable;
            }
            if to_go < best - 0.05 {
                best = to_go;
                since_best = 0;
            } else {
                since_best += 1;
                if since_best >= self.sc.params.stuck_window {
                    return Outcome::Stuck;
                }
            }
            let Some(target) = self.target() else { return Outcome::Stuck };
            self.choose_config(target);
            self.move_toward(target);
        }
    }

    /// Senses, remembers and replans when something new comes near the plan; true when it
    /// replanned.
    fn sense_and_plan(&mut self) -> bool {
        let sc = self.sc;
        self.planner.look(&self.pose, None);
        self.fresh.clear();
        self.memory.observe_new(&sc.world, self.planner.seen_edges(), &mut self.fresh);
        let pos = self.pose.pos;
        let stale = self.route.builds() == 0 || !self.route.covers(pos) || self.route.touches_route(pos, &self.fresh);
        if stale {
            self.segments.clear();
            self.memory.segments_near(&sc.world, pos, f64::INFINITY, &mut self.segments);
            // a cell is open where its centre clears the narrowest disc by enough that the
            // straight way to any neighbour (a knight's move at most, sqrt(5) cells) clears
            // it too: a point between two others at least `c` from an obstacle is at least
            // sqrt(c^2 - l^2 / 4) from it, `l` their distance. The route grid opens a cell
            // at its clearance less half a cell
            let (r, cell) = (self.radius(self.by_width.len() - 1), self.route_params.cell);
            let clearance = (r * r + 1.25 * cell * cell).sqrt() + 0.5 * cell;
            self.route.build(&sc.world.bounds, &self.segments, pos, sc.goal, clearance, &self.route_params);
        }
        stale
    }

    /// [`disc_clear`] against the remembered segments near the robot.
    fn clear(&self, a: Vec2, b: Vec2, r: f64) -> bool {
        disc_clear(&self.sc.world.bounds, &self.segments, a, b, r)
    }

    /// The farthest point of the plan within the lookahead that the narrowest disc reaches
    /// straight from here, else the point aimed at last (the robot is on the straight way
    /// to it); `None` when neither is in reach.
    fn target(&mut self) -> Option<Vec2> {
        let pos = self.pose.pos;
        self.segments.clear();
        self.memory.segments_near(&self.sc.world, pos, self.lookahead + 2.0, &mut self.segments);
        let r = self.radius(self.by_width.len() - 1);
        let (bounds, segments) = (&self.sc.world.bounds, &self.segments);
        let reachable = |q: &Vec2| q.dist(pos) > 1e-9 && disc_clear(bounds, segments, pos, *q, r);
        let path = self.route.path(pos, self.lookahead);
        let mut best = None;
        for &q in path.iter().skip(1) {
            if q.dist(pos) > self.lookahead + 1e-9 {
                break;
            }
            if disc_clear(bounds, segments, pos, q, r) {
                best = Some(q);
            } else if best.is_some() {
                break;
            }
        }
        best = best.or_else(|| path.first().copied().filter(reachable));
        best = best.or_else(|| self.last_target.filter(reachable));
        self.last_target = best;
        best
    }

    /// Changes standing to the widest configuration whose disc clears the way to
    /// `target` (a wider one than now with `widen_margin` to spare).
    fn choose_config(&mut self, target: Vec2) {
        let pos = self.pose.pos;
        let widen = self.sc.params.widen_margin;
        let want = (0..self.by_width.len())
            .find(|&c| {
                let extra = if c < self.config { widen } else { 0.0 };
                self.clear(pos, target, self.radius(c) + extra)
            })
            .unwrap_or(self.by_width.len() - 1);
        if want != self.config {
            self.config = want;
            self.push_step();
        }
    }

    /// One control period's drive toward `target`, turning in place to face it first.
    fn move_toward(&mut self, target: Vec2) {
        let speed = self.by_width[self.config].speed;
        let p = &self.sc.params;
        let d = target - self.pose.pos;
        let len = (speed * p.dt).min(p.max_step).min(d.norm());
        let next = self.pose.pos + d * (len / d.norm());
        self.t += len / speed;
        self.pose = Pose { pos: next, heading: d.angle() };
        self.push_step();
    }

    /// Within the goal tolerance: the last short drive onto the target, where the disc
    /// clears the way (as the paper's planner ends its runs).
    fn finish(&mut self) {
        let (pos, goal) = (self.pose.pos, self.sc.goal);
        if pos.dist(goal) < 1e-9 {
            return;
        }
        self.segments.clear();
        self.memory.segments_near(&self.sc.world, pos, pos.dist(goal) + 2.0, &mut self.segments);
        if self.clear(pos, goal, self.radius(self.config)) {
            let speed = self.by_width[self.config].speed;
            self.t += pos.dist(goal) / speed;
            self.pose = Pose { pos: goal, heading: (goal - pos).angle() };
            self.push_step();
        }
    }

    fn push_step(&mut self) {
        self.steps.push(Step {
            t: self.t,
            x: self.pose.pos.x,
            y: self.pose.pos.y,
            heading: self.pose.heading,
            configuration: self.by_width[self.config].name.clone(),
        });
    }
}

/// Whether the disc of radius `r` swept from `a` to `b` stays inside `bounds` and clears
/// every segment.
fn disc_clear(bounds: &Aabb, segments: &[(Vec2, Vec2)], a: Vec2, b: Vec2, r: f64) -> bool {
    let inner = bounds.inflated(-r);
    if !inner.contains(a) || !inner.contains(b) {
        return false;
    }
    let sweep = SweptSegment::new(a, b, r);
    segments.iter().all(|&(c, d)| !sweep.hits(c, d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::verify::{verify, verify_with, BodyModel};

    #[test]
    fn the_grid_baseline_goes_round_a_wall_it_discovers() {
        let sc = Scenario::from_toml(
            "name = \"w\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
             [[obstacles]]\npoints = [[9.0, 2.0], [11.0, 2.0], [11.0, 10.0], [9.0, 10.0]]\n",
            "w",
        )
        .unwrap();
        let rec = run_grid(&sc, &GridOptions::default()).unwrap();
        assert_eq!(rec.outcome, Outcome::Reached);
        // below the wall's end: at least the straight 16 m, and not much more than the
        // way round (2 x hypot(8, 3.3) = 17.3 m)
        assert!(rec.path_length > 16.0 && rec.path_length < 17.3 * 1.1, "{}", rec.path_length);
        let disc = verify_with(&sc, &rec, BodyModel::Disc);
        assert!(disc.is_empty(), "{disc:?}");
        // a disc model: the real bodies may touch (here d's end, turning at the corner)
        assert!(verify(&sc, &rec).iter().all(|v| v.message.contains("touches")));
    }

    #[test]
    fn a_wall_closed_to_the_narrowest_disc_is_unreachable() {
        let sc = Scenario::from_toml(
            "name = \"w\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
             [[obstacles]]\npoints = [[9.0, 0.0], [11.0, 0.0], [11.0, 4.8], [9.0, 4.8]]\n\
             [[obstacles]]\npoints = [[9.0, 5.1], [11.0, 5.1], [11.0, 10.0], [9.0, 10.0]]\n",
            "w",
        )
        .unwrap();
        let rec = run_grid(&sc, &GridOptions::default()).unwrap();
        assert_eq!(rec.outcome, Outcome::Unreachable);
        assert!(rec.reason.is_some());
        assert!(rec.path_length < 20.0, "{}", rec.path_length);
    }
}
