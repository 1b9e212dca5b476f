//! The navigator: the paper's planner with its trap detection and GA escape, as one object
//! that a robot's control loop drives once per control period. Its route
//! ([`RouteMode`]) is the real bodies' shortest path over what was sensed unless the
//! scenario or [`RunOptions::route`] says otherwise; [`RouteMode::Local`] is the paper's
//! method as published, which the example below runs (its escapes are the paper's).
//!
//! ```
//! use shapeshift::scenario::builtin;
//! use shapeshift::run::navigator::Navigator;
//! use shapeshift::geometry::Pose;
//! use shapeshift::planning::route::RouteMode;
//! use shapeshift::record::Outcome;
//! use shapeshift::run::oracle::{run, RunOptions};
//!
//! let trap = builtin::get("trap-bay-wall").unwrap();
//! // the paper's method as published: the local route and its GA escapes
//! let paper = RunOptions { route: Some(RouteMode::Local), ..RunOptions::default() };
//! let mut nav = Navigator::new(&trap, &paper).unwrap();
//! // the robot's own loop: where it is, what it is in; the navigator says what to do
//! let (mut pose, mut config) = (Pose { pos: trap.start, heading: trap.start_heading }, 0);
//! let mut length = 0.0;
//! let outcome = loop {
//!     let cmd = nav.step(&pose, config);
//!     if let Some(c) = cmd.transform {
//!         config = c; // change shape standing
//!     }
//!     if let Some(next) = cmd.next {
//!         length += next.pos.dist(pose.pos);
//!         pose = next; // drive there
//!     }
//!     if let Some(outcome) = cmd.outcome {
//!         break outcome;
//!     }
//! };
//! assert_eq!(outcome, Outcome::Reached);
//! assert!(nav.escapes().len() >= 1); // it got out of the bay
//! // the same run as `shapeshift plan trap-bay-wall --route local`
//! let record = run(&trap, &paper);
//! assert!((record.path_length - length).abs() < 1e-9);
//! ```

use crate::baselines::body_reference::{BodyReferenceOptions, NoBodyPath};
use crate::geometry::{Pose, Vec2};
use crate::perception::sensed::{NotFinite, ObstacleMemory, SensedObstacle};
use crate::planning::escape::{
    DistanceField, EscapeFollow, EscapeParams, EscapeProblem, FollowStep, Memory, TrapDetector,
};
use crate::planning::field::fit_half_gap;
use crate::planning::params::PlannerParams;
use crate::planning::planner::Planner;
use crate::planning::route::{RouteGrid, RouteMode};
use crate::record::{Escape, Outcome};
use crate::run::body_route::{BodyGoal, BodyRoute};
use crate::run::oracle::{EscapeSnapshot, RunOptions};
use crate::scenario::{Scenario, ScenarioError};
use crate::world::robot::Configuration;
use rand::SeedableRng;

/// A robot facing more than this away from its route's next corner turns to look, radians.
const LOOK_TURN: f64 = 0.35;

/// A new aim more than this off the last one's direction is a switch of sides, radians.
const SAME_WAY: f64 = 0.5;

/// The reason an unreachable run gives.
const UNREACHABLE: &str = "every way to the target the robot has sensed is closed to every allowed configuration";

/// Why a body route ends unreachable when the narrowest disc still has a way: the claim
/// rests on the bodies' lattice from where the robot stands, not on the widths alone.
const NO_BODY_WAY: &str = "every way to the target the robot has sensed is closed to the bodies' turns and \
                           drives on the lattice from where it stands (the narrowest body's width would pass)";

/// The exact bit patterns of segments' endpoints ([`Navigator::step_memory`]).
type SegmentKeys = std::collections::HashSet<[u64; 4]>;

/// What the robot does next, from [`Navigator::step`].
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// First change to this configuration (index into the allowed list), standing.
    pub transform: Option<usize>,
    /// Then drive to this pose: turn in place to its heading, then straight to it.
    pub next: Option<Pose>,
    /// The run has ended (after `next`, if any).
    pub outcome: Option<Outcome>,
}

/// Why [`Navigator::step_sensed`] refused what it was given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SenseError {
    /// Only the body route plans on what the caller senses; the others sense the
    /// scenario's world themselves.
    #[error("step_sensed plans on the body route only (planner.route.mode = \"body\", the default); this run's route is {0:?}")]
    NeedsBodyRoute(RouteMode),
    /// A sensed segment is not finite.
    #[error(transparent)]
    NotFinite(#[from] NotFinite),
    /// The pose is not finite.
    #[error("the pose ({x}, {y}, heading {heading}) is not finite")]
    Pose {
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
        /// Heading, radians.
        heading: f64,
    },
    /// The configuration index is not one of the allowed ones.
    #[error("configuration {0} is not one of the {1} allowed")]
    Configuration(usize, usize),
    /// A segment of a whole-memory snapshot ([`Navigator::step_memory`]) is not finite.
    #[error("memory segment {0} has a coordinate that is not a finite number")]
    MemoryNotFinite(usize),
}

/// One run's navigator (see the module docs): the body route's memory and path, or the
/// paper's planner with its route, trap detection and GA escape (which the body route
/// leaves unused).
pub struct Navigator<'s> {
    scenario: &'s Scenario,
    allowed: Vec<Configuration>,
    params: PlannerParams,
    esc: EscapeParams,
    planner: Planner<'s>,
    max_steps: usize,
    /// When the run's time limit ([`RunOptions::time_limit`]) passes.
    deadline: Option<std::time::Instant>,
    narrowest: f64,
    /// The route's clearance, Table 1 on memory: the narrowest configuration's least
    /// half-gap (never less than its half-width and the margin).
    route_clearance: f64,
    rng: rand_chacha::ChaCha8Rng,
    memory: Memory,
    detector: TrapDetector,
    follow: Option<EscapeFollow>,
    escapes: Vec<Escape>,
    segments: Vec<(Vec2, Vec2)>,
    /// Every pose of the run so far, one per record step (a transformation repeats one).
    trail: Vec<Vec2>,
    best: f64,
    since_best: usize,
    snapshots: Option<Vec<EscapeSnapshot>>,
    /// The route over memory ([`RouteMode::Memory`]).
    route: Option<RouteGrid>,
    /// What was newly sensed at this step (edges' new parts, newly closed gaps).
    fresh: Vec<(Vec2, Vec2)>,
    /// Why the run ended unreachable.
    reason: Option<String>,
    /// The real bodies' path over memory ([`RouteMode::Body`]).
    body: Option<BodyRoute>,
    /// What was sensed so far, for the body route.
    sensed: ObstacleMemory,
    /// The longest step of each allowed configuration, metres.
    step_lengths: Vec<f64>,
    /// The route's corner aimed at last, and the way on from it.
    aim: Option<(Vec2, f64)>,
    /// Where the robot last turned to look along its route, and which way.
    looked: Option<(Vec2, f64)>,
    /// The caller's whole memory at the last [`Navigator::step_memory`]: its segments, and
    /// their endpoints' bit patterns (what is new at the next call is what is not among
    /// them). `None` until that entry is used; then the body route plans on it alone.
    snapshot: Option<(Vec<(Vec2, Vec2)>, SegmentKeys)>,
    /// Plan the body route afresh at the next step ([`Navigator::replan`]).
    replan: bool,
    /// The margin what is new must come within of the path to block it
    /// ([`Navigator::set_check_margin`]; `None`: the planning margin).
    check_margin: Option<f64>,
}

impl<'s> Navigator<'s> {
    /// A navigator for `scenario` with the run options `opts` (seed, step budget, escape
    /// and GA overrides); the scenario is validated as the file loader validates it.
    pub fn new(scenario: &'s Scenario, opts: &RunOptions) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let allowed: Vec<_> = scenario.allowed().into_iter().cloned().collect();
        let mut params = scenario.params.clone();
        if let Some(e) = opts.escape {
            params.escape.enabled = e;
        }
        if let Some(m) = opts.ga {
            params.escape.ga.mode = m;
        }
        if let Some(m) = opts.route {
            params.route.mode = m;
        }
        let esc = params.escape.clone();
        let planner = Planner::new(&scenario.world, &params, &allowed, scenario.goal);
        let narrowest = allowed.iter().map(|c| c.half_width).fold(f64::INFINITY, f64::min);
        Ok(Navigator {
            scenario,
            max_steps: opts.max_steps.unwrap_or(params.max_steps),
            deadline: opts.time_limit.and_then(|d| std::time::Instant::now().checked_add(d)),
            narrowest,
            route_clearance: fit_half_gap(narrowest, &params).max(narrowest + params.safety_margin),
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed),
            memory: Memory::new(esc.visit_cell),
            detector: TrapDetector::default(),
            follow: None,
            escapes: Vec::new(),
            segments: Vec::new(),
            trail: vec![scenario.start],
            best: scenario.start.dist(scenario.goal),
            since_best: 0,
            snapshots: None,
            route: (params.route.mode == RouteMode::Memory).then(RouteGrid::default),
            body: (params.route.mode == RouteMode::Body).then(|| {
                BodyRoute::new(
                    scenario.world.bounds,
                    BodyReferenceOptions {
                        reverse_cost: Some(params.route.reverse_cost),
                        shortcut: params.route.shortcut,
                        horizon_headings: Some(params.route.horizon_headings),
                        ..BodyReferenceOptions::default()
                    },
                )
                .with_horizon(params.route.horizon, params.route.horizon_slack)
            }),
            sensed: ObstacleMemory::default(),
            step_lengths: allowed.iter().map(|c| (c.speed * params.dt).min(params.max_step)).collect(),
            fresh: Vec::new(),
            reason: None,
            looked: None,
            aim: None,
            snapshot: None,
            replan: false,
            check_margin: None,
            allowed,
            params,
            esc,
            planner,
        })
    }

    /// Keeps a snapshot of every escape problem (for comparing GA modes on them).
    pub fn collect_snapshots(&mut self) {
        self.snapshots.get_or_insert_with(Vec::new);
    }

    /// The snapshots kept since [`Navigator::collect_snapshots`].
    pub fn take_snapshots(&mut self) -> Vec<EscapeSnapshot> {
        self.snapshots.take().unwrap_or_default()
    }

    /// The allowed configurations, the first the initial one.
    pub fn configurations(&self) -> &[Configuration] {
        &self.allowed
    }

    /// The escapes so far, their `step` the index of the pose (one per record step) where
    /// each began.
    pub fn escapes(&self) -> &[Escape] {
        &self.escapes
    }

    /// Why the run ended [`Outcome::Unreachable`], if it did.
    pub fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }

    /// How many states the body route's searches have expanded, in all (0 on another
    /// route): the planning work of a run, as a count that does not depend on the machine.
    pub fn expanded(&self) -> usize {
        self.body.as_ref().map_or(0, |r| r.expanded())
    }

    /// How many times the route over memory has been planned (0 with the local route).
    pub fn replans(&self) -> usize {
        self.route.as_ref().map_or(0, |r| r.builds()) + self.body.as_ref().map_or(0, |r| r.builds())
    }

    /// Takes the escapes made so far.
    pub fn take_escapes(&mut self) -> Vec<Escape> {
        std::mem::take(&mut self.escapes)
    }

    /// One control period: the robot stands at `pose` in configuration `config` (it did
    /// what the last command said).
    pub fn step(&mut self, pose: &Pose, config: usize) -> Command {
        let sc = self.scenario;
        if self.body.is_some() {
            if let Some(end) = self.ended(pose) {
                return end;
            }
            self.planner.see(pose);
            self.fresh.clear();
            for (key, a, b) in self.planner.seen_edges() {
                self.sensed.observe_segment(key, a, b, &mut self.fresh);
            }
            return self.step_body(pose, config);
        }
        if pose.pos.dist(sc.goal) <= sc.goal_tolerance {
            let last = self.planner.final_step(pose, config);
            if let Some(l) = last {
                self.trail.push(l.pos);
            }
            return Command { transform: None, next: last, outcome: Some(Outcome::Reached) };
        }
        if self.out_of_budget() {
            return Command { transform: None, next: None, outcome: Some(Outcome::Timeout) };
        }
        if self.route.is_some() && !self.update_route(pose) {
            self.reason = Some(UNREACHABLE.into());
            return Command { transform: None, next: None, outcome: Some(Outcome::Unreachable) };
        }
        let via = self.follow.as_ref().and_then(|f| f.aim(pose.pos, &self.esc));
        let r = self.planner.step_toward(pose, config, via);
        if self.esc.enabled && self.route.is_none() {
            self.memory.observe(&sc.world, self.planner.seen_edges());
        }
        let transform = (r.config != config).then(|| {
            self.trail.push(pose.pos);
            r.config
        });
        let mut here = pose.pos;
        if let Some(next) = r.next {
            self.trail.push(next.pos);
            here = next.pos;
            if self.esc.enabled {
                self.memory.visit(next.pos, 1);
            }
        }
        let mut next = r.next;
        if next.is_none() {
            // no way forward in view: look along the route, where nothing was seen yet
            next = self.look_along_route(pose, r.config);
            if let Some(n) = next {
                self.trail.push(n.pos);
            }
        }
        let trapped = next.is_none().then_some("no move");
        let outcome = self.after_move(here, trapped);
        Command { transform, next, outcome }
    }

    /// One control period on what the robot's own perception reports (`sensed`: each
    /// obstacle by a stable id with the parts of its outline seen, world coordinates; the
    /// arena's bounds come from the scenario), instead of the scenario's world: the robot
    /// stands at `pose` in configuration `config`. The body route only (the default).
    ///
    /// ```
    /// use shapeshift::geometry::Pose;
    /// use shapeshift::record::Outcome;
    /// use shapeshift::run::navigator::Navigator;
    /// use shapeshift::run::oracle::{run, RunOptions};
    /// use shapeshift::scenario::builtin;
    ///
    /// let trap = builtin::get("trap-cup").unwrap();
    /// let mut nav = Navigator::new(&trap, &RunOptions::default()).unwrap();
    /// let (mut pose, mut config, mut length) = (Pose { pos: trap.start, heading: trap.start_heading }, 0, 0.0);
    /// let outcome = loop {
    ///     // the robot's perception; here the oracle's visibility field, as `plan` senses
    ///     let seen = nav.perceive(&pose);
    ///     let cmd = nav.step_sensed(&pose, config, &seen).unwrap();
    ///     if let Some(c) = cmd.transform {
    ///         config = c;
    ///     }
    ///     if let Some(next) = cmd.next {
    ///         length += next.pos.dist(pose.pos);
    ///         pose = next;
    ///     }
    ///     if let Some(o) = cmd.outcome {
    ///         break o;
    ///     }
    /// };
    /// assert_eq!(outcome, Outcome::Reached);
    /// // the same run as `shapeshift plan trap-cup`
    /// assert!((run(&trap, &RunOptions::default()).path_length - length).abs() < 1e-9);
    /// ```
    pub fn step_sensed(
        &mut self,
        pose: &Pose,
        config: usize,
        sensed: &[SensedObstacle],
    ) -> Result<Command, SenseError> {
        self.check_input(pose, config)?;
        self.fresh.clear();
        self.sensed.observe(sensed, &mut self.fresh)?;
        if let Some(end) = self.ended(pose) {
            return Ok(end);
        }
        Ok(self.step_body(pose, config))
    }

    /// One control period on the caller's *whole current memory* of obstacles, `memory`
    /// (segments in world coordinates; the arena's bounds come from the scenario), for a
    /// robot that keeps its own map: one that is re-derived from cells, say, whose
    /// segments move a little from one period to the next and may disappear when cells are
    /// cleared. Unlike [`Navigator::step_sensed`], nothing is accumulated: `memory`
    /// replaces the last call's, and the body route plans on it alone. What is new (and so
    /// may block the path ahead) is every segment not in the last call's memory, compared
    /// by the exact bit patterns of its endpoints; a segment that is gone can only shorten
    /// the way and does not make the navigator plan again. Validated as `step_sensed`
    /// validates (the pose, the configuration, every coordinate finite). The body route
    /// only; the start of each search must keep the margin ([`Navigator::set_margin`])
    /// from `memory`, or the run ends [`Outcome::Stuck`] (a caller can leave out what lies
    /// within the margin of the body where it stands).
    ///
    /// ```
    /// use shapeshift::geometry::{Pose, Vec2};
    /// use shapeshift::record::Outcome;
    /// use shapeshift::run::navigator::Navigator;
    /// use shapeshift::run::oracle::RunOptions;
    /// use shapeshift::scenario::builtin;
    ///
    /// let sc = builtin::get("two-gaps").unwrap();
    /// let mut nav = Navigator::new(&sc, &RunOptions::default()).unwrap();
    /// let (mut pose, mut config) = (Pose { pos: sc.start, heading: sc.start_heading }, 0);
    /// // the robot's own map: here every obstacle's outline, known from the start
    /// let map: Vec<(Vec2, Vec2)> = sc.world.obstacles.iter().flat_map(|o| o.edges()).collect();
    /// let outcome = loop {
    ///     let cmd = nav.step_memory(&pose, config, &map).unwrap();
    ///     if let Some(c) = cmd.transform {
    ///         config = c;
    ///     }
    ///     if let Some(next) = cmd.next {
    ///         pose = next;
    ///     }
    ///     if let Some(o) = cmd.outcome {
    ///         break o;
    ///     }
    /// };
    /// assert_eq!(outcome, Outcome::Reached);
    /// // nothing new blocked the path: it was planned at the start and then only each time
    /// // half of its 6 m horizon was driven, on the way of about 28 m
    /// assert!((2..=10).contains(&nav.replans()), "{}", nav.replans());
    /// ```
    pub fn step_memory(&mut self, pose: &Pose, config: usize, memory: &[(Vec2, Vec2)]) -> Result<Command, SenseError> {
        self.check_input(pose, config)?;
        if let Some(k) = memory.iter().position(|(a, b)| !(a.is_finite() && b.is_finite())) {
            return Err(SenseError::MemoryNotFinite(k));
        }
        let key = |&(a, b): &(Vec2, Vec2)| [a.x.to_bits(), a.y.to_bits(), b.x.to_bits(), b.y.to_bits()];
        let (segments, keys) = self.snapshot.get_or_insert_with(Default::default);
        self.fresh.clear();
        self.fresh.extend(memory.iter().filter(|s| !keys.contains(&key(s))).copied());
        keys.clear();
        keys.extend(memory.iter().map(key));
        segments.clear();
        segments.extend_from_slice(memory);
        if let Some(end) = self.ended(pose) {
            return Ok(end);
        }
        Ok(self.step_body(pose, config))
    }

    /// The clearance the body route keeps from what was sensed, metres (the scenario's
    /// `safety_margin` unless [`Navigator::set_margin`] changed it).
    pub fn margin(&self) -> f64 {
        self.params.safety_margin
    }

    /// Keeps `margin` (metres, at least 0) instead of the scenario's `safety_margin` in the
    /// body route's searches and in its checks of what is new against the path, from the
    /// next step on (a path planned before stays until something blocks it, or
    /// [`Navigator::replan`]). For a robot whose map or pose is less certain than the
    /// oracle's.
    pub fn set_margin(&mut self, margin: f64) {
        self.params.safety_margin = margin.max(0.0);
    }

    /// Counts something new as blocking the body route's path only when it comes within
    /// `margin` (metres) of the bodies along it (`None`, the default: the planning margin,
    /// [`Navigator::margin`]). Below the planning margin, a map whose obstacles move by a
    /// few centimetres from one period to the next does not make the navigator plan again
    /// at every step, and a plan still keeps the full margin.
    pub fn set_check_margin(&mut self, margin: Option<f64>) {
        self.check_margin = margin.map(|m| m.max(0.0));
    }

    /// Searches the body route with `opts` from the next plan on (its `reverse_cost` stays
    /// the scenario's `[planner.route] reverse_cost`): say, a budget of expansions
    /// (`max_expansions`, outcome [`Outcome::Stuck`] when it runs out) or a heuristic
    /// weight above 1 for a robot that plans often on a map with many small gaps. No
    /// effect on another route.
    pub fn set_body_search(&mut self, opts: BodyReferenceOptions) {
        if self.body.is_some() {
            let opts = BodyReferenceOptions { reverse_cost: Some(self.params.route.reverse_cost), ..opts };
            let route = &self.params.route;
            let horizon = opts.horizon.unwrap_or(route.horizon);
            self.body =
                Some(BodyRoute::new(self.scenario.world.bounds, opts).with_horizon(horizon, route.horizon_slack));
        }
    }

    /// Prices a metre of the body route in a body at `1 + cost` per allowed body wider than
    /// it (at least 0) instead of the scenario's `[planner.route] narrow_cost`, from the
    /// next plan on: a robot less sure of its long narrow bodies than of its wide ones
    /// keeps the widest that fits unless a narrower one saves more than that.
    pub fn set_narrow_cost(&mut self, cost: f64) {
        self.params.route.narrow_cost = if cost.is_finite() { cost.max(0.0) } else { 0.0 };
    }

    /// Plans the body route again when something new blocks its path within `distance`
    /// ahead along it (metres, at least 0; infinite: wherever it blocks it), instead of
    /// the scenario's `[planner.route] replan_ahead`.
    pub fn set_replan_ahead(&mut self, distance: f64) {
        self.params.route.replan_ahead = distance.max(0.0);
    }

    /// Plans the body route afresh at the next step, from where the robot then stands (say,
    /// after [`Navigator::set_margin`], or when the caller's map changed in a way the check
    /// of what is new does not see).
    pub fn replan(&mut self) {
        self.replan = true;
    }

    /// The checks of [`Navigator::step_sensed`] and [`Navigator::step_memory`]: the body
    /// route, a finite pose, an allowed configuration.
    fn check_input(&self, pose: &Pose, config: usize) -> Result<(), SenseError> {
        if self.body.is_none() {
            return Err(SenseError::NeedsBodyRoute(self.params.route.mode));
        }
        if !(pose.pos.is_finite() && pose.heading.is_finite()) {
            return Err(SenseError::Pose { x: pose.pos.x, y: pose.pos.y, heading: pose.heading });
        }
        if config >= self.allowed.len() {
            return Err(SenseError::Configuration(config, self.allowed.len()));
        }
        Ok(())
    }

    /// What the oracle's visibility field sees from `pose` (one obstacle per world edge in
    /// view, its id the edge's key), for a loop that drives [`Navigator::step_sensed`] as
    /// `plan` senses.
    pub fn perceive(&mut self, pose: &Pose) -> Vec<SensedObstacle> {
        self.planner.see(pose);
        self.planner.seen_edges().map(|(id, a, b)| SensedObstacle { id, segments: vec![(a, b)] }).collect()
    }

    /// The end of a body-route run at `pose`: reached within the tolerance once the path
    /// is driven to its end (on the target, or where it stops within the tolerance when
    /// it cannot drive on), out of steps or time.
    fn ended(&self, pose: &Pose) -> Option<Command> {
        let sc = self.scenario;
        let end = |o: Outcome| Some(Command { transform: None, next: None, outcome: Some(o) });
        let on_path = self.body.as_ref().is_some_and(|r| r.has_next());
        if pose.pos.dist(sc.goal) <= sc.goal_tolerance && !on_path {
            return end(Outcome::Reached);
        }
        if self.out_of_budget() {
            return end(Outcome::Timeout);
        }
        None
    }

    /// Whether the run has used up its steps or its time.
    fn out_of_budget(&self) -> bool {
        self.trail.len() > self.max_steps || self.deadline.is_some_and(|d| std::time::Instant::now() >= d)
    }

    /// One control period on the body route, after what was sensed is remembered: plan
    /// again when what is new blocks the path near ahead (or none is left), and go to the
    /// path's next pose.
    fn step_body(&mut self, pose: &Pose, config: usize) -> Command {
        let sc = self.scenario;
        let margin = self.params.safety_margin;
        let Some(route) = self.body.as_mut() else { return Command { transform: None, next: None, outcome: None } };
        let check = self.check_margin.map_or(margin, |m| m.min(margin));
        let ahead = route.blocked_ahead(&self.fresh, &self.allowed, check);
        if std::mem::take(&mut self.replan)
            || !route.has_next()
            || route.horizon_near()
            || ahead.is_some_and(|d| d <= self.params.route.replan_ahead)
        {
            self.segments.clear();
            match &self.snapshot {
                Some((memory, _)) => self.segments.extend_from_slice(memory),
                None => self.sensed.segments(&mut self.segments),
            }
            let goal = BodyGoal {
                goal: sc.goal,
                tolerance: sc.goal_tolerance,
                configurations: &self.allowed,
                margin,
                narrow_cost: self.params.route.narrow_cost,
                step_lengths: &self.step_lengths,
            };
            let res = route.plan(&self.segments, pose, config, &goal);
            if let Err(why) = res {
                let outcome = match why {
                    NoBodyPath::Unreachable { .. } => Outcome::Unreachable,
                    _ => Outcome::Stuck,
                };
                self.reason = Some(match why {
                    // no state expanded: the narrowest disc has no way from the start
                    NoBodyPath::Unreachable { expanded: 0 } => UNREACHABLE.to_string(),
                    NoBodyPath::Unreachable { .. } => NO_BODY_WAY.to_string(),
                    other => format!("the body route over memory failed: {other}"),
                });
                return Command { transform: None, next: None, outcome: Some(outcome) };
            }
        }
        let Some((next, c)) = route.advance() else {
            self.reason = Some("the body route over memory ended short of the target".into());
            return Command { transform: None, next: None, outcome: Some(Outcome::Stuck) };
        };
        self.trail.push(next.pos);
        if c != config {
            return Command { transform: Some(c), next: None, outcome: None };
        }
        Command { transform: None, next: Some(next), outcome: None }
    }

    /// Perceives at `pose`, remembers what is new, replans the route over memory when that
    /// touches it, and sets the planner's target to the route's next corner; false when
    /// memory proves the target out of reach.
    fn update_route(&mut self, pose: &Pose) -> bool {
        let sc = self.scenario;
        let Some(route) = self.route.as_mut() else { return true };
        self.planner.look(pose, None);
        self.fresh.clear();
        self.memory.observe_new(&sc.world, self.planner.seen_edges(), &mut self.fresh);
        for (p, q) in self.planner.closed_gaps() {
            if self.memory.close_gap(p, q) {
                self.fresh.push((p, q));
            }
        }
        let stale = route.builds() == 0 || !route.covers(pose.pos) || route.touches_route(pose.pos, &self.fresh);
        let clearance = self.route_clearance;
        let (ahead, carrot) = (self.params.route.aim_ahead, self.params.route.carrot);
        let mut aim = if stale { None } else { route.aim(pose.pos, ahead, carrot) };
        if aim.is_none() {
            self.segments.clear();
            self.memory.segments_near(&sc.world, pose.pos, f64::INFINITY, &mut self.segments);
            route.build(&sc.world.bounds, &self.segments, pose.pos, sc.goal, clearance, &self.params.route);
            aim = route.aim(pose.pos, ahead, carrot);
            // a longer way now: progress is judged afresh along it
            self.best = route.cost(pose.pos);
            self.since_best = 0;
            self.detector.reset();
        }
        // keep to the side chosen: a route round the other side of what blocks the way
        // replaces it only when clearly shorter (new sightings tip the balance back and
        // forth between two nearly equal ways)
        if let (Some((new, _)), Some((old, _))) = (aim, self.aim) {
            let (u, w) = (new - pose.pos, old - pose.pos);
            let turned = u.dot(w) < u.norm() * w.norm() * SAME_WAY.cos();
            let still = w.norm() > 0.5 && route.straight(pose.pos, old) && route.cost(old).is_finite();
            let detour = w.norm() + route.cost(old) - route.cost(pose.pos);
            if turned && still && detour <= self.params.route_hysteresis {
                aim = Some((old, route.cost(old)));
            }
        }
        self.aim = aim;
        self.planner.set_target(aim);
        aim.is_some()
    }

    /// A turn in place toward the route's next corner when the robot faces more than
    /// [`LOOK_TURN`] away from it and has not looked that way from here yet.
    fn look_along_route(&mut self, pose: &Pose, config: usize) -> Option<Pose> {
        let aim = self.planner.target()?.0;
        let heading = (aim - pose.pos).angle();
        let off = crate::geometry::wrap_angle(heading - pose.heading).abs();
        let done = self.looked.is_some_and(|(p, h)| {
            p.dist(pose.pos) < 0.05 && crate::geometry::wrap_angle(h - heading).abs() < LOOK_TURN
        });
        if off < LOOK_TURN || done {
            return None;
        }
        let turned = self.planner.turn_toward(pose, config, heading)?;
        self.looked = Some((pose.pos, heading));
        Some(turned)
    }

    /// How far the robot still has to go from `pos`: along the route over memory, or
    /// straight with the local route.
    fn to_go(&self, pos: Vec2) -> f64 {
        let straight = pos.dist(self.scenario.goal);
        match &self.route {
            Some(r) => Some(r.cost(pos)).filter(|c| c.is_finite()).unwrap_or(straight),
            None => straight,
        }
    }

    /// Trap detection and escapes after a move to `pos`: `Some(Stuck)` when the run ends.
    fn after_move(&mut self, pos: Vec2, mut trapped: Option<&'static str>) -> Option<Outcome> {
        let d = self.to_go(pos);
        if d < self.best - 0.05 {
            self.best = d;
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        if let Some(f) = self.follow.as_mut() {
            let mut step = f.advance(pos, d, trapped.is_some(), &self.esc);
            if step == FollowStep::NeedField {
                let field = self.field_here(pos);
                if let Some(f) = self.follow.as_mut() {
                    f.set_field(field);
                }
                step = FollowStep::Go;
            }
            if step == FollowStep::Done {
                self.follow = None;
                self.detector.reset();
                self.since_best = 0;
            } else if self.follow.as_ref().is_some_and(|f| f.guided())
                && self.detector.update(pos, d, &self.esc) == Some("oscillation")
            {
                // the memory was wrong or incomplete: trapped again while guided (going
                // away from the target is expected here, so only oscillation counts)
                trapped = Some("oscillation while guided");
            }
        } else if self.esc.enabled && trapped.is_none() {
            trapped = self.detector.update(pos, d, &self.esc);
        }
        let can_escape = self.esc.enabled && self.escapes.len() < self.esc.max_escapes;
        if let Some(why) = trapped {
            if !can_escape {
                return Some(Outcome::Stuck);
            }
            self.escape(pos, d, why);
        } else if self.since_best >= self.params.stuck_window && !can_escape {
            return Some(Outcome::Stuck);
        }
        None
    }

    /// The cost-to-go over what the robot remembers near `pos`.
    fn field_here(&mut self, pos: Vec2) -> DistanceField {
        let sc = self.scenario;
        self.segments.clear();
        self.memory.segments_near(&sc.world, pos, self.esc.memory_radius, &mut self.segments);
        let clearance = self.narrowest + self.params.safety_margin;
        DistanceField::build(&sc.world, &self.segments, sc.goal, clearance, self.esc.field_cells)
    }

    /// The GA picks via-points among what the robot has sensed, away from the trap at `pos`.
    fn escape(&mut self, pos: Vec2, d: f64, why: &'static str) {
        let sc = self.scenario;
        self.segments.clear();
        self.memory.segments_near(&sc.world, pos, self.esc.memory_radius, &mut self.segments);
        self.memory.visit(pos, 10);
        let clearance = self.narrowest + self.params.safety_margin;
        let field = DistanceField::build(&sc.world, &self.segments, sc.goal, clearance, self.esc.field_cells);
        let problem = EscapeProblem {
            trail: &self.trail,
            field: Some(&field),
            from: pos,
            goal: sc.goal,
            segments: &self.segments,
            world: &sc.world,
            clearance,
            memory: &self.memory,
            params: &self.esc,
        };
        if let Some(out) = self.snapshots.as_mut() {
            out.push(EscapeSnapshot {
                scenario: sc.name.clone(),
                from: pos,
                segments: self.segments.clone(),
                memory: self.memory.clone(),
                field: field.clone(),
                trail: self.trail.clone(),
                clearance,
                params: self.esc.clone(),
            });
        }
        let res = problem.solve(&mut self.rng);
        let via = problem.via_points(&res.best);
        self.escapes.push(Escape::from_ga(self.trail.len() - 1, why, &res, &via));
        self.follow = Some(EscapeFollow::new(via, d));
        self.detector.reset();
        self.since_best = 0;
    }
}
