//! The main control module (node 0): its state machine and the actions its two planners share.

mod body;
mod field;

pub use body::body_route_navigator;

use super::node;
use super::options::{sensing_body, SonarOptions, MEMORY_MARGIN};
use crate::geometry::{body_rect, distance2_rect_segment, turn_clears, wrap_angle, Aabb, OrientedRect, Pose, Vec2};
use crate::perception::SonarMemory;
use crate::planning::escape::{EscapeFollow, Memory, TrapDetector};
use crate::planning::params::PlannerParams;
use crate::planning::planner::Planner;
use crate::record::{Escape, Outcome};
use crate::run::oracle::RunOptions;
use crate::scenario::Scenario;
use crate::sensing::can::{decode, CanFrame, Message};
use crate::sensing::drive::{
    track_back, track_to, turn_to, DriveLimits, DriveParams, DriveState, TrackCommand, TrackPhase,
};
use crate::sensing::sensors::{sonar_mounts, Mount, PoseEstimator, SONAR_COUNT};
use crate::world::robot::Configuration;
use crate::world::World;
use body::BodyDrive;
use field::PATH_BACK;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

#[cfg(doc)]
use super::SonarHeuristics;

/// What the main control module tells the harness (for the record only).
#[derive(Clone, Debug, PartialEq)]
pub enum MainEvent {
    /// A plan was made in configuration `config` (index into the allowed list) with the
    /// pose estimate `estimate`.
    Planned {
        /// Configuration in use.
        config: usize,
        /// The estimate.
        estimate: Pose,
    },
    /// A change of configuration completed.
    Transformed {
        /// The configuration now in use.
        config: usize,
        /// The estimate.
        estimate: Pose,
    },
    /// An escape was planned.
    Escaped(Escape),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    /// Waiting for the first readings.
    Start { until: f64 },
    /// Plan at this tick.
    Plan,
    /// Following a planned step (local frame); `reverse`: backing up along it.
    Track { from: Vec2, to: Vec2, since: f64, look: bool, last: bool, reverse: bool },
    /// Turning in place to a heading (local frame), then plan.
    Turn { heading: f64 },
    /// Standing still, the rangers looking, until then; then plan.
    Look { until: f64 },
    /// Braking to a stop; then plan.
    Stop,
    /// Turning in place a full turn.
    LookAround { turned: f64, last_heading: f64 },
    /// Scanning: turning in place to each heading, looking at each until then.
    Scan { headings: [f64; 2], k: usize, until: Option<f64> },
    /// Waiting for a change of configuration.
    Transform { target: usize },
    /// Finished.
    Done,
}

/// The main control module (see the module docs). Feed it the frames delivered to it
/// with [`MainControl::tick`]; send what it returns.
pub struct MainControl<'w> {
    world: &'w World,
    goal: Vec2,
    goal_tolerance: f64,
    allowed: Vec<Configuration>,
    /// Allowed index -> index in the robot's configuration list (the CAN table's numbering).
    robot_index: Vec<u8>,
    mounts: Vec<[Mount; SONAR_COUNT]>,
    half_angle: f64,
    max_range: f64,
    /// Per ranger: its last reading had no echo.
    no_echo: [bool; SONAR_COUNT],
    no_echo_free: bool,
    /// See [`SonarOptions::bodies`].
    bodies: bool,
    footprint_margin: Option<f64>,
    /// See [`SonarHeuristics::recovery_margin`].
    recovery_margin: f64,
    params: PlannerParams,
    drive_params: DriveParams,
    look_turn: f64,
    look_time: f64,
    look_around_every: f64,
    scan_range: Option<f64>,
    scan_every: f64,
    scan_look: f64,
    /// Travel at the last scan.
    last_scan: f64,
    probe_range: Option<f64>,
    /// Radians.
    probe_front: f64,
    /// Suspected gaps looked at within the last `PROBE_AGAIN` seconds (their middles) and when.
    probed: Vec<(Vec2, f64)>,
    /// Looks at suspected gaps so far.
    probes: usize,
    scans: usize,
    pub(super) max_steps: usize,
    planner: Planner<'w>,
    est: PoseEstimator,
    pub(super) local: Pose,
    odo_raw: Option<(i32, i32)>,
    odo: (f64, f64),
    odo_t: f64,
    speeds: (f64, f64),
    memory: SonarMemory,
    config: usize,
    status: Option<(u8, u8, bool)>,
    state: State,
    segs: Vec<(u64, Vec2, Vec2)>,
    // escapes
    detector: TrapDetector,
    follow: Option<EscapeFollow>,
    escapes: usize,
    visits: Memory,
    /// Where the robot has been (odometry frame), with the half-width of the configuration
    /// it had there.
    trail: Vec<(Vec2, f64)>,
    /// Back-offs since the last planned move.
    backoffs: usize,
    /// Where the robot planned its last steps from (odometry frame), at least 3 cm apart:
    /// backing off retraces them, one step at a time.
    path_back: std::collections::VecDeque<Vec2>,
    rng: ChaCha8Rng,
    best: f64,
    since_best: usize,
    plans: usize,
    travelled: f64,
    /// Travel at the last change of configuration.
    last_transform: f64,
    widen_after: f64,
    /// A look around was made for the present trap (until the robot gets nearer the target).
    looked_for_trap: bool,
    /// Travel and time of the last look around.
    last_look_around: (f64, f64),
    heartbeat: u8,
    next_heartbeat: f64,
    events: Vec<MainEvent>,
    outcome: Option<Outcome>,
    /// See [`MainControl::reason`].
    reason: Option<String>,
    /// Ticks spent per activity (see [`MainControl::activity`]).
    ticks: [u64; ACTIVITIES],
    /// The body route ([`SonarOptions::body_route`]), when the run drives it.
    body: Option<BodyDrive<'w>>,
}

/// Number of activities counted by [`MainControl::activity`].
pub const ACTIVITIES: usize = 7;
/// Their names.
pub const ACTIVITY_NAMES: [&str; ACTIVITIES] =
    ["driving", "turning", "looking", "braking", "looking around", "transforming", "other"];

/// The planner's coefficients in sonar mode: the scenario's, with the run's choices of
/// escape and GA, the margins raised to sonar mode's ([`SonarOptions::safety_margin`],
/// [`SonarHeuristics::widen_margin`]) and the visibility field made a square
/// ([`SonarOptions::field`]).
fn sonar_params(scenario: &Scenario, opts: &RunOptions, so: &SonarOptions) -> PlannerParams {
    let mut params = scenario.params.clone();
    if let Some(e) = opts.escape {
        params.escape.enabled = e;
    }
    if let Some(m) = opts.ga {
        params.escape.ga.mode = m;
    }
    params.safety_margin = params.safety_margin.max(so.safety_margin);
    params.widen_margin = params.widen_margin.max(so.heuristics.widen_margin);
    if let Some(f) = so.field {
        params.field_length = f;
        params.field_width = f;
        params.field_rear = 0.5 * f;
    }
    params
}

/// The field step's planner on `params` for the configurations `allowed`, with sonar
/// mode's recovery margin, gap allowance and turn weight, planning with the real bodies
/// when the run does ([`SonarOptions::plans_bodies`]).
fn sonar_planner<'w>(
    scenario: &'w Scenario,
    opts: &RunOptions,
    so: &SonarOptions,
    params: &PlannerParams,
    allowed: &[Configuration],
) -> Planner<'w> {
    let mut planner = Planner::new(&scenario.world, params, allowed, scenario.goal);
    planner.set_recovery(Some(so.heuristics.recovery_margin));
    planner.set_bodies(so.plans_bodies(scenario, opts));
    planner.set_gap_allowance(so.heuristics.gap_allowance);
    planner.set_turn_weight(so.heuristics.turn_weight);
    planner
}

impl<'w> MainControl<'w> {
    /// The main control module of a robot starting at the scenario's start, knowing the
    /// arena's bounds (`world.bounds`; the obstacles are never read), its own geometry and
    /// the target.
    pub fn new(scenario: &'w Scenario, opts: &RunOptions, so: &SonarOptions) -> Self {
        let allowed: Vec<Configuration> = scenario.allowed().into_iter().cloned().collect();
        let robot_index = allowed
            .iter()
            .map(|c| scenario.robot.configurations.iter().position(|r| r.name == c.name).unwrap() as u8)
            .collect();
        let params = sonar_params(scenario, opts, so);
        let world = &scenario.world;
        let planner = sonar_planner(scenario, opts, so, &params, &allowed);
        let start = Pose { pos: scenario.start, heading: scenario.start_heading };
        let b = world.bounds.inflated(MEMORY_MARGIN);
        MainControl {
            world,
            goal: scenario.goal,
            goal_tolerance: scenario.goal_tolerance,
            mounts: allowed.iter().map(|c| sonar_mounts(&sensing_body(c, so), &so.sensors.sonar)).collect(),
            half_angle: so.sensors.sonar.half_angle(),
            max_range: so.sensors.sonar.max_range,
            no_echo: [false; SONAR_COUNT],
            no_echo_free: so.no_echo_free,
            bodies: so.plans_bodies(scenario, opts),
            footprint_margin: so.heuristics.footprint_margin,
            recovery_margin: so.heuristics.recovery_margin,
            robot_index,
            drive_params: so.drive.clone(),
            look_turn: so.heuristics.look_turn_deg.to_radians(),
            look_time: so.heuristics.look_time,
            look_around_every: so.heuristics.look_around_every,
            scan_range: so.heuristics.scan_range,
            scan_every: so.heuristics.scan_every,
            scan_look: so.heuristics.scan_look,
            last_scan: f64::NEG_INFINITY,
            probe_range: so.heuristics.probe_range,
            probe_front: so.heuristics.probe_front_deg.to_radians(),
            probed: Vec::new(),
            probes: 0,
            scans: 0,
            max_steps: opts.max_steps.unwrap_or(params.max_steps),
            planner,
            est: PoseEstimator::new(start, 2.0 * allowed[0].half_width, so.estimator.clone()),
            local: start,
            odo_raw: None,
            odo: (0.0, 0.0),
            odo_t: 0.0,
            speeds: (0.0, 0.0),
            memory: SonarMemory::new(b, so.memory.clone()),
            config: 0,
            status: None,
            state: State::Start { until: 3.0 * so.sensors.sonar.slot + 1e-9 },
            segs: Vec::with_capacity(512),
            detector: TrapDetector::default(),
            follow: None,
            escapes: 0,
            visits: Memory::new(params.escape.visit_cell),
            trail: Vec::new(),
            backoffs: 0,
            path_back: std::collections::VecDeque::with_capacity(PATH_BACK),
            rng: ChaCha8Rng::seed_from_u64(opts.seed),
            best: scenario.start.dist(scenario.goal),
            since_best: 0,
            plans: 0,
            travelled: 0.0,
            last_look_around: (f64::NEG_INFINITY, f64::NEG_INFINITY),
            looked_for_trap: false,
            last_transform: f64::NEG_INFINITY,
            widen_after: so.heuristics.widen_after,
            heartbeat: 0,
            next_heartbeat: 0.0,
            events: Vec::new(),
            outcome: None,
            reason: None,
            ticks: [0; ACTIVITIES],
            body: so.uses_body_route(scenario, opts).then(|| BodyDrive::new(scenario, opts, so)),
            allowed,
            params,
        }
    }

    /// The pose estimate.
    pub fn estimate(&self) -> Pose {
        self.est.pose()
    }

    /// The odometry pose the memory is kept in (see the module docs).
    pub fn local_pose(&self) -> Pose {
        self.local
    }

    /// The configuration in use (index into the allowed list).
    pub fn config(&self) -> usize {
        self.config
    }

    /// How the run ended, once it has.
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// Why the run ended as it did, when the route says (a body route that found no path).
    pub fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }

    /// Plans made so far.
    pub fn plans(&self) -> usize {
        self.plans
    }

    /// The sonar memory.
    pub fn memory(&self) -> &SonarMemory {
        &self.memory
    }

    /// Escapes planned so far.
    pub fn escapes(&self) -> usize {
        self.escapes
    }

    /// Scans made so far ([`SonarHeuristics::scan_range`]).
    pub fn scans(&self) -> usize {
        self.scans
    }

    /// Looks at suspected gaps made so far ([`SonarHeuristics::probe_range`]).
    pub fn probes(&self) -> usize {
        self.probes
    }

    /// The obstacles the escape plans on at time `now`: the memory's within the escape's
    /// `memory_radius` of the estimate, recalled over `recall_lifetime`, as segments in
    /// world coordinates; less those that come within the half-width (less 5 cm) of the
    /// configuration the robot had along each leg of the trail: its body has been there,
    /// so they are phantoms (arcs laid across a corridor after the robot went down it
    /// would otherwise make every way back out look blocked, and a way through a wall no
    /// dearer).
    pub fn escape_obstacles(&mut self, now: f64) -> Vec<(Vec2, Vec2)> {
        self.escape_inputs(now).0
    }

    /// [`MainControl::escape_obstacles`] and the trail they were filtered by (estimate's
    /// frame), which the escape uses too.
    fn escape_inputs(&mut self, now: f64) -> (Vec<(Vec2, Vec2)>, Vec<Vec2>) {
        self.gather(now, Some(self.params.escape.memory_radius));
        let offset = self.est.pose().pos - self.local.pos;
        let segs: Vec<(Vec2, Vec2)> = self.segs.iter().map(|s| (s.1, s.2)).collect();
        self.off_trail(offset, &segs)
    }

    /// `segs` less what the robot's body went through, which is not an obstacle: within
    /// the half-width of the configuration it had along each leg of its trail, less 5 cm
    /// for the odometry's drift; and that trail, both in the estimate's frame (`offset`
    /// from the local one).
    fn off_trail(&self, offset: Vec2, segs: &[(Vec2, Vec2)]) -> (Vec<(Vec2, Vec2)>, Vec<Vec2>) {
        let trail: Vec<Vec2> = self.trail.iter().map(|&(p, _)| p + offset).collect();
        let radii: Vec<f64> = self.trail.iter().map(|&(_, hw)| (hw - 0.05).max(0.0)).collect();
        (crate::planning::escape::segments_off_path(segs, &trail, &radii), trail)
    }

    /// What the planner is given at time `now`: its coefficients (sonar mode's), the pose
    /// estimate, the configuration in use and the memory's obstacles in the visibility
    /// field (world coordinates).
    pub fn planner_input(&mut self, now: f64) -> (PlannerParams, Pose, usize, Vec<(u64, Vec2, Vec2)>) {
        self.gather(now, None);
        (self.params.clone(), self.est.pose(), self.config, self.segs.clone())
    }

    /// The events since the last call.
    pub fn take_events(&mut self) -> Vec<MainEvent> {
        std::mem::take(&mut self.events)
    }

    /// The memory's obstacles within `radius` (a square) of the estimate, or in the
    /// visibility field when `radius` is `None`, in world coordinates, into `segs`.
    fn gather(&mut self, now: f64, radius: Option<f64>) {
        let est = self.est.pose();
        let offset = est.pos - self.local.pos;
        let region = match radius {
            Some(r) => Aabb { min: est.pos - Vec2::new(r, r), max: est.pos + Vec2::new(r, r) },
            None => self.planner.field(&est).aabb().inflated(0.3),
        };
        self.segs.clear();
        self.memory.segments(now, &region, offset, radius.is_some(), &mut self.segs);
    }

    fn moving(&self) -> bool {
        self.speeds.0.abs().max(self.speeds.1.abs()) > 0.005
    }

    /// One tick: takes in the frames delivered since the last tick (with their delivery
    /// times), returns the messages to send now.
    pub fn tick(&mut self, now: f64, frames: &[(f64, CanFrame)]) -> Vec<Message> {
        for &(td, f) in frames {
            let Ok(msg) = decode(&f) else { continue };
            self.take(td, msg);
        }
        let mut out = Vec::new();
        if now >= self.next_heartbeat {
            out.push(Message::Heartbeat { node: node::MAIN, counter: self.heartbeat, state: 0 });
            self.heartbeat = self.heartbeat.wrapping_add(1);
            self.next_heartbeat += 1.0;
        }
        let (l, r) = self.control(now, &mut out);
        let a = match self.state {
            State::Track { .. } if (l - r).abs() > 1e-6 && (l + r).abs() < 1e-6 => 1,
            State::Turn { .. } => 1,
            State::Track { .. } => 0,
            State::Look { .. } | State::Scan { .. } => 2,
            State::Stop => 3,
            State::LookAround { .. } => 4,
            State::Transform { .. } => 5,
            _ => 6,
        };
        self.ticks[a] += 1;
        out.push(Message::wheel_speed(l, r));
        out
    }

    /// Ticks spent so far driving, turning in place, looking after a turn, braking,
    /// looking around, transforming and otherwise ([`ACTIVITY_NAMES`]).
    pub fn activity(&self) -> [u64; ACTIVITIES] {
        self.ticks
    }

    fn take(&mut self, t: f64, msg: Message) {
        match msg {
            Message::WheelOdometry { left_mm, right_mm } => {
                let (l, r) = match self.odo_raw {
                    Some((l0, r0)) => (
                        self.odo.0 + left_mm.wrapping_sub(l0) as f64 * 1e-3,
                        self.odo.1 + right_mm.wrapping_sub(r0) as f64 * 1e-3,
                    ),
                    None => (left_mm as f64 * 1e-3, right_mm as f64 * 1e-3),
                };
                if self.odo_raw.is_some() {
                    let dt = t - self.odo_t;
                    if dt > 1e-6 {
                        self.speeds = ((l - self.odo.0) / dt, (r - self.odo.1) / dt);
                    }
                    let ds = 0.5 * ((l - self.odo.0) + (r - self.odo.1));
                    let h0 = self.est.pose().heading;
                    self.est.odometry(l, r);
                    let h1 = self.est.pose().heading;
                    let mid = h0 + 0.5 * wrap_angle(h1 - h0);
                    self.local.pos += Vec2::from_angle(mid) * ds;
                    self.local.heading = h1;
                    self.travelled += ds.abs();
                } else {
                    self.est.odometry(l, r);
                }
                self.odo_raw = Some((left_mm, right_mm));
                self.odo = (l, r);
                self.odo_t = t;
            }
            Message::CompassHeading { centideg } => {
                self.est.compass(wrap_angle((centideg % 36000) as f64 * 0.01f64.to_radians()));
                self.local.heading = self.est.pose().heading;
            }
            Message::GpsFix { x_mm, y_mm } => self.est.gps(Vec2::new(x_mm as f64 * 1e-3, y_mm as f64 * 1e-3)),
            Message::SonarReading { sensor, range_mm, valid } if (sensor as usize) < SONAR_COUNT => {
                let (apex, dir) = self.mounts[self.config][sensor as usize].in_world(self.local);
                let k = sensor as usize;
                if valid {
                    self.memory.insert(t, apex, dir, self.half_angle, Some(range_mm as f64 * 1e-3));
                } else if self.no_echo[k] && self.no_echo_free {
                    self.memory.insert_no_echo(t, apex, dir, self.half_angle, self.max_range);
                }
                self.no_echo[k] = !valid;
            }
            Message::ConfigurationStatus { current, target, busy } => self.status = Some((current, target, busy)),
            _ => {}
        }
    }

    /// The state machine: returns the track speed commands for now.
    fn control(&mut self, now: f64, out: &mut Vec<Message>) -> (f64, f64) {
        // a few passes so that a decision and its first command fall in the same tick;
        // each state's step returns the speeds to command now, or `None` when it moved on
        // to another state
        for _ in 0..4 {
            let speeds = match self.state {
                State::Done => Some((0.0, 0.0)),
                State::Start { until } => self.wait_then_plan(now < until),
                State::Plan => {
                    self.plan(now, out);
                    None
                }
                State::Stop => self.wait_then_plan(self.moving()),
                State::Look { until } => self.wait_then_plan(now < until || self.moving()),
                State::Transform { target } => self.transforming(target),
                State::Scan { headings, k, until } => self.scanning(now, headings, k, until),
                State::LookAround { turned, last_heading } => self.looking_around(turned, last_heading),
                State::Turn { heading } => self.turning(heading),
                State::Track { from, to, since, look, last, reverse } => {
                    let cmd = self.track_command(from, to, reverse);
                    self.tracking(now, &cmd, since, look, last)
                }
            };
            if let Some(speeds) = speeds {
                return speeds;
            }
        }
        (0.0, 0.0)
    }

    /// Stands still while `wait`, else plans.
    fn wait_then_plan(&mut self, wait: bool) -> Option<(f64, f64)> {
        if wait {
            return Some((0.0, 0.0));
        }
        self.state = State::Plan;
        None
    }

    /// Stands still until the drive reports configuration `target` reached, then takes
    /// it up (the estimator's track width too) and plans.
    fn transforming(&mut self, target: usize) -> Option<(f64, f64)> {
        let want = self.robot_index[target];
        match self.status {
            Some((cur, _, false)) if cur == want => {
                self.config = target;
                self.est.set_track_width(2.0 * self.allowed[target].half_width);
                self.events.push(MainEvent::Transformed { config: target, estimate: self.est.pose() });
                self.state = State::Plan;
                None
            }
            _ => Some((0.0, 0.0)),
        }
    }

    /// A scan: turns in place to each of `headings` in turn and looks for
    /// [`SonarHeuristics::scan_look`] (`until` the look's end, once turned), then plans.
    fn scanning(&mut self, now: f64, headings: [f64; 2], k: usize, until: Option<f64>) -> Option<(f64, f64)> {
        if k >= headings.len() {
            self.state = State::Plan;
            return None;
        }
        match until {
            Some(t) => {
                if now < t || self.moving() {
                    return Some((0.0, 0.0));
                }
                self.state = State::Scan { headings, k: k + 1, until: None };
                None
            }
            None => {
                let (st, lim) = self.drive_now();
                let cmd = turn_to(&st, &lim, &self.drive_params, headings[k]);
                if cmd.phase != TrackPhase::Arrived {
                    return Some((cmd.left, cmd.right));
                }
                self.state = State::Scan { headings, k, until: Some(now + self.scan_look) };
                Some((0.0, 0.0))
            }
        }
    }

    /// A full turn in place, counted from the headings seen on the way (`turned` so far,
    /// `last_heading` at the last tick), then a stop.
    fn looking_around(&mut self, turned: f64, last_heading: f64) -> Option<(f64, f64)> {
        let h = self.local.heading;
        let turned = turned + wrap_angle(h - last_heading).abs();
        if turned >= std::f64::consts::TAU {
            self.state = State::Stop;
            return None;
        }
        self.state = State::LookAround { turned, last_heading: h };
        let lim = DriveLimits::new(&self.allowed[self.config], &self.drive_params);
        // slow enough that the front rangers' cones overlap from firing to firing
        let w = (0.5 * lim.max_speed).min(0.6 * lim.track_width);
        Some((-w, w))
    }

    /// A turn in place onto `heading`, then a plan.
    fn turning(&mut self, heading: f64) -> Option<(f64, f64)> {
        let (st, lim) = self.drive_now();
        let cmd = turn_to(&st, &lim, &self.drive_params, heading);
        if cmd.phase != TrackPhase::Arrived {
            return Some((cmd.left, cmd.right));
        }
        self.state = State::Plan;
        None
    }

    /// The drive's command for the step from `from` to `to` (odometry frame), in reverse
    /// or not.
    fn track_command(&self, from: Vec2, to: Vec2, reverse: bool) -> TrackCommand {
        let (st, lim) = self.drive_now();
        if reverse {
            track_back(&st, &lim, &self.drive_params, from, to)
        } else {
            track_to(&st, &lim, &self.drive_params, from, to)
        }
    }

    /// Follows a tracked step's command `cmd`. Arrived: plans, or at the final step (`last`)
    /// stops and has reached the target. Turning: brakes first. Driving: looks first after
    /// a large turn (`look`), plans again a control period after `since` (but for the final
    /// step).
    fn tracking(&mut self, now: f64, cmd: &TrackCommand, since: f64, look: bool, last: bool) -> Option<(f64, f64)> {
        let forward = (0.5 * (self.speeds.0 + self.speeds.1)).abs();
        match cmd.phase {
            TrackPhase::Arrived => {
                if last {
                    if !self.moving() {
                        self.outcome = Some(Outcome::Reached);
                        self.state = State::Done;
                    }
                    return Some((0.0, 0.0));
                }
                self.state = State::Plan;
                None
            }
            TrackPhase::Turning => {
                if forward > 0.02 {
                    // brake before turning in place (no swerving off the plan)
                    return Some((0.0, 0.0));
                }
                Some((cmd.left, cmd.right))
            }
            TrackPhase::Driving => {
                if look {
                    self.state = State::Look { until: now + self.look_time };
                    return None;
                }
                if now - since >= self.params.dt - 1e-9 && !last {
                    self.state = State::Plan;
                    return None;
                }
                Some((cmd.left, cmd.right))
            }
        }
    }

    /// The drive's state as the main module knows it (its odometry pose and track
    /// speeds) and the limits of the current configuration.
    fn drive_now(&self) -> (DriveState, DriveLimits) {
        let st = DriveState { pose: self.local, v_left: self.speeds.0, v_right: self.speeds.1 };
        (st, DriveLimits::new(&self.allowed[self.config], &self.drive_params))
    }

    /// With a footprint margin set, what lies within the robot's own footprint (shrunk by
    /// the margin) cannot be an obstacle: the memory forgets it.
    fn clear_footprint(&mut self, now: f64) {
        if let Some(m) = self.footprint_margin {
            let cfg = &self.allowed[self.config];
            if self.bodies {
                let body = body_rect(self.local.pos, self.local.heading, cfg.half_length - m, cfg.half_width - m);
                self.memory.clear_rect(now, &body);
            } else {
                self.memory.clear_disc(now, self.local.pos, cfg.half_width - m);
            }
        }
    }

    /// Asks the drive for configuration `target` (stopping first if the robot moves).
    fn change_configuration(&mut self, target: usize, out: &mut Vec<Message>) {
        if self.moving() {
            self.state = State::Stop;
        } else {
            out.push(Message::ConfigurationCommand { target: self.robot_index[target] });
            self.last_transform = self.travelled;
            self.status = None;
            self.state = State::Transform { target };
        }
    }

    /// Tracks the planner's step to `to` (odometry frame), arriving with `heading`: in
    /// reverse when the planner backs up (its heading turned away from the move), with a
    /// look first when the step turns more than the look angle (stopping first if the
    /// robot moves). `false` while only turning: the escape bookkeeping waits for the real
    /// step.
    fn track_step(&mut self, now: f64, to: Vec2, heading: f64) -> bool {
        self.backoffs = 0;
        let d = to - self.local.pos;
        let reverse = d.norm() > 1e-9 && wrap_angle(heading - d.angle()).abs() > FRAC_PI_2;
        let face = if reverse { wrap_angle(d.angle() + PI) } else { d.angle() };
        let turn = if d.norm() > 1e-9 { wrap_angle(face - self.local.heading).abs() } else { 0.0 };
        let look = turn > self.look_turn;
        if look && self.moving() {
            self.state = State::Stop;
            return false;
        }
        self.state = State::Track { from: self.local.pos, to, since: now, look, last: false, reverse };
        !look
    }

    /// Keeps the trail a path without loops, its points at least 0.5 m apart: the GA
    /// retraces it as a way back out, and a robot that dithered in a trap has walked the
    /// same ground many times.
    fn extend_trail(&mut self, pos: Vec2) {
        const SPACING: f64 = 0.5;
        if self.trail.last().is_some_and(|l| l.0.dist(pos) < SPACING) {
            return;
        }
        let n = self.trail.len();
        if let Some(k) = self.trail[..n.saturating_sub(2)].iter().position(|p| p.0.dist(pos) < SPACING) {
            self.trail.truncate(k + 1);
        }
        self.trail.push((pos, self.allowed[self.config].half_width));
    }

    fn finish(&mut self, outcome: Outcome) {
        self.outcome = Some(outcome);
        self.state = State::Done;
    }

    /// Whether the body, turning in place where the robot stands from its heading to each
    /// of `headings` in turn (by the smaller rotation each time), keeps the safety margin
    /// from what the memory holds; a robot already closer than that may turn without
    /// coming closer, down to [`SonarHeuristics::recovery_margin`].
    fn turns_clear(&self, headings: &[f64]) -> bool {
        if !self.bodies {
            return true;
        }
        let est = self.est.pose();
        let cfg = &self.allowed[self.config];
        let clearance = |r: &OrientedRect| {
            self.segs.iter().map(|&(_, a, b)| distance2_rect_segment(r, a, b)).fold(f64::INFINITY, f64::min).sqrt()
        };
        let here = clearance(&body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width));
        let margin = self.params.safety_margin.min(here - 0.01).max(self.recovery_margin);
        let mut from = est.heading;
        headings.iter().all(|&to| {
            let ok = turn_clears(est.pos, from, to, cfg.half_length, cfg.half_width, margin, clearance);
            from = to;
            ok
        })
    }
}
