//! Sonar perception in the paper's control architecture: main control, motor control and
//! sensor feedback modules exchanging CAN messages over a simulated bus.
//!
//! # Modules
//!
//! * **Main control module** ([`MainControl`], node 0): pose estimate, sonar memory,
//!   planning, configuration choice, escapes. It sees the robot only through the frames it
//!   receives and acts only through the frames it sends: it holds no reference to the
//!   drive, the sensors or the world's obstacles (it knows the arena's bounds and the
//!   robot's own geometry).
//! * **Motor control module** (node 1): the tracked drive of [`crate::sensing::drive`] with its
//!   acceleration limits and turning in place, the track odometer, and the configuration
//!   mechanism ([`TransformTimes`]). Takes `WheelSpeedCommand`, `ConfigurationCommand`
//!   and `EmergencyStop`; reports `WheelOdometry` and `ConfigurationStatus` every tick.
//! * **Sensor feedback modules**: the ultrasonic controller (node 2: six rangers, one
//!   `SonarReading` per return) and the navigation sensors (node 3: `CompassHeading`,
//!   `GpsFix`, `Inclination`), on the schedules of [`crate::sensing::sensors`].
//!
//! Every node sends a `Heartbeat` once a second. The harness ([`run_sonar_with`]) moves
//! the true robot, polls the sensors at the true pose, and passes frames between the
//! nodes through [`SimBus`] (arbitration, transmission time, latency): each frame goes to
//! the nodes whose acceptance filter takes its identifier (commands to the motor module,
//! everything else to the main module). A hardware adapter implementing [`CanBus`] could
//! replace the simulated bus; the message table is in [`crate::sensing::can`].
//!
//! # Time
//!
//! One tick is [`SonarOptions::tick`] (50 ms, the rangers' firing slot). At each tick `t`
//! the motor module brings the drive to `t` (applying each command at its delivery time)
//! and reports; the sensor modules report what fell due; the main module runs at
//! `t + 2 ms` (every frame sent at `t` has arrived by then) and sends its commands.
//!
//! # The main control module's loop
//!
//! Pose: odometry, GPS and compass go into the [`PoseEstimator`] (never raw GPS). The
//! sonar memory and the tracking of planned steps use a *local* frame: odometry distances
//! along the estimated heading, which is smooth (no GPS jumps) and drifts only slowly; the
//! planner gets the estimate and the memory shifted by `estimate - local`.
//!
//! Each return goes into the [`SonarMemory`] from the ranger's mount at the local pose.
//! Every control period (`PlannerParams::dt`) the module plans one step with
//! [`Planner::step_sensed`] on the memory's obstacles inside the visibility field (field,
//! gaps, Table 1, routes: all on what the sonar saw), then:
//!
//! * a change of configuration: brake to a stop, plan again there, and if the change is
//!   still wanted send `ConfigurationCommand` and wait, standing, until
//!   `ConfigurationStatus` reports it done;
//! * a step more than [`SonarOptions::look_turn_deg`] off the heading: brake, turn in
//!   place toward it, wait [`SonarOptions::look_time`] so the front rangers look that way,
//!   then plan again (the rangers leave the diagonals blind; a robot on tracks moves only
//!   where it has just looked);
//! * otherwise follow the step with [`track_to`] until the next period.
//!
//! When trapped (no move, no progress, oscillation: [`crate::planning::escape::TrapDetector`]) the
//! robot first looks around (a full turn in place, which lets the front rangers see
//! through gaps that the cones could not resolve from afar, and clears phantoms from its
//! blind spots); if that does not help, the local-minimum escape of [`crate::planning::escape`]
//! runs on the same memory (its obstacles within `memory_radius`, recalled over
//! `recall_lifetime`, less those the robot's body has passed through:
//! [`MainControl::escape_obstacles`]), with the GA's trail kept free of loops (in the
//! odometry frame, as the memory is) and its cost-to-go at the widest configuration's
//! clearance. While the cost-to-go guides, only oscillation counts as trapped again, as
//! in [`crate::run::oracle`]: getting round a trap means going away from the target.
//!
//! Before it acts on a gap that no cone has looked through lately, toward the target and
//! within [`SonarOptions::probe_range`], the robot stops and points each front ranger at
//! the gap's middle (on by default): a hole in the memory's wall gets filled, a real gap
//! gets measured. With [`SonarOptions::scan_range`] set, before it turns away from its aim
//! the robot also points each front ranger at what blocks the way and looks (off by
//! default).
//!
//! # On the body route
//!
//! With [`SonarOptions::body_route`] on and the run's route mode body, the module drives
//! the oracle mode's [`Navigator`] instead of the field step, through
//! [`Navigator::step_memory`]: at each plan it hands the navigator the whole memory's
//! obstacles (recalled over `recall_lifetime`, in the estimate's frame, less what lies
//! within the recovery margin of the body where it stands and what the body's trail went
//! through), and carries out the command it gets back: a change of configuration standing,
//! a turn in place (and a look, when it is larger than [`SonarOptions::look_turn_deg`]), or
//! a drive straight to the next pose with [`track_to`] (backing up where the path does). A
//! command is carried out to its end before the navigator is asked again, unless what the
//! memory holds now lies across the rest of a drive (then the robot stops and the route is
//! planned again). The route keeps [`SonarOptions::route_margin`]; where the robot stands
//! closer, it keeps what there is, down to the recovery margin. When the navigator finds
//! no path, the module tries the memory's recent hits only (for 2 m of travel: a way
//! closed by spill seen long ago), then the recovery margin (2 m too), then looks around
//! and plans again, and gives up after six plans in a row without a path.
//!
//! # Safety
//!
//! The memory is partial and the pose is an estimate, so sonar mode keeps a larger
//! clearance: `safety_margin` is raised to [`SonarOptions::safety_margin`] (0.09 m: the
//! estimate's drift between readings, range noise, tracking error and the arcs' bulge;
//! the true clearance is what the auditor checks). The rangers are mounted on the
//! collision disc ([`SonarOptions::mounts_on_disc`]), the visibility field is a square
//! around the robot ([`SonarOptions::field`]), moves pay for turning
//! ([`SonarOptions::turn_weight`]), and the robot widens again only some way on from a
//! change ([`SonarOptions::widen_after`]).
//!
//! # Record
//!
//! A step per plan (the *true* pose, from the drive), a step at the same pose when a
//! change of configuration completes (its `t` later by the change's duration), and the
//! final pose. With [`SonarOptions::record_sensors`] the record also carries, per step,
//! the pose estimate and the sonar returns up to the next step.

use crate::baselines::body_reference::BodyReferenceOptions;
use crate::geometry::{body_rect, distance2_rect_segment, turn_clears, wrap_angle, Aabb, OrientedRect, Pose, Vec2};
use crate::perception::{MemoryParams, SonarMemory};
use crate::planning::escape::{DistanceField, EscapeFollow, EscapeProblem, FollowStep, Memory, TrapDetector};
use crate::planning::params::PlannerParams;
use crate::planning::planner::{self, Planner};
use crate::planning::route::RouteMode;
use crate::record::{Escape, Outcome, RunRecord, SensedStep, Sensing, SonarRay, Step};
use crate::run::navigator::{Command, Navigator};
use crate::run::oracle::RunOptions;
use crate::scenario::Scenario;
use crate::sensing::can::{decode, encode, BusParams, CanBus, CanFrame, Message, SimBus};
use crate::sensing::drive::{
    track_back, track_to, turn_to, Drive, DriveLimits, DriveParams, DriveState, TrackCommand, TrackPhase,
    TransformTimes,
};
use crate::sensing::sensors::{
    sonar_mounts, EstimatorParams, Mount, Odometer, PoseEstimator, Reading, SensorNoise, SensorParams, SensorSuite,
    SONAR_COUNT,
};
use crate::world::robot::Configuration;
use crate::world::{Stamp, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// A gap counts as looked through when a cone carved the cell beyond its middle within
/// this many seconds.
const PROBE_SEEN: f64 = 30.0;
/// A gap is looked at again, from anywhere, only after this many seconds.
const PROBE_AGAIN: f64 = 60.0;

/// Back-offs (each one planned step retraced) in a row before "no move" counts as a trap.
const MAX_BACKOFFS: usize = 6;
/// Where the robot planned its last steps from, kept for backing off: at most this many.
const PATH_BACK: usize = 32;

/// Node numbers (heartbeat identifiers `0x600 + node`).
pub mod node {
    /// The main control module.
    pub const MAIN: u8 = 0;
    /// The motor control module.
    pub const MOTOR: u8 = 1;
    /// The ultrasonic controller.
    pub const SONAR: u8 = 2;
    /// Compass, GPS and inclinometer.
    pub const NAV: u8 = 3;
}

/// The longest simulated time [`SonarOptions::max_time`] may ask for, seconds (ten hours;
/// a robot that cannot move simulates that in about 6 s).
pub const MAX_TIME_LIMIT: f64 = 36_000.0;

/// The most cells a sonar memory may have (32 bytes each: 1 GiB; an arena of about 390 m
/// square with the default 0.07 m cells). [`SonarOptions::problems_on`] refuses more.
pub const MAX_MEMORY_CELLS: usize = 1 << 25;

/// The sonar memory covers the arena's bounds and this many metres around them (the local
/// frame drifts from the world's).
const MEMORY_MARGIN: f64 = 4.0;

/// How the robot perceives the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Perception {
    /// The world's polygons inside the visibility field ([`crate::run::oracle::run`]).
    Oracle,
    /// The robot's own sonar memory ([`run_sonar`]).
    Sonar,
}

/// Everything about a sonar run that is not a planner coefficient. Defaults in each
/// field's doc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SonarOptions {
    /// The sensors (their noise is what `--noise` sets). Default [`SensorParams::default`]
    /// (realistic noise).
    pub sensors: SensorParams,
    /// The pose estimator's gains. Default [`EstimatorParams::default`].
    pub estimator: EstimatorParams,
    /// The tracked drive. Default [`DriveParams::default`].
    pub drive: DriveParams,
    /// Durations of the changes of configuration. Default [`TransformTimes::default`].
    pub transform_times: TransformTimes,
    /// The simulated bus. Default [`BusParams::default`].
    pub bus: BusParams,
    /// The sonar memory. Default [`MemoryParams::default`].
    pub memory: MemoryParams,
    /// Simulation tick, seconds (the rangers' slot), 0.001 to 0.5. Default 0.05.
    pub tick: f64,
    /// The planner's `safety_margin` is raised to at least this, metres. Default 0.09
    /// (with the memory's 0.07 m cells; 0.08 with 0.1 m cells: see [`MemoryParams::cell`]).
    pub safety_margin: f64,
    /// The planner's `widen_margin` is raised to at least this, metres: measured gaps
    /// flicker, and each change of configuration costs seconds. Default 0.25.
    pub widen_margin: f64,
    /// After a change of configuration the robot widens again only once it has travelled
    /// this far, metres. Default 0.5.
    pub widen_after: f64,
    /// The planner's visibility field becomes a square this wide centred on the robot
    /// (`None`: the paper's 8 m x 4 m field). The sonar memory is what the robot sees;
    /// a field that turns with the robot would hide what it remembers behind it and make
    /// it change its mind each time it turns. Default `Some(10.0)`.
    pub field: Option<f64>,
    /// Mount the rangers on a body of half-length `min(half_length, half_width)` (true)
    /// or on the configuration's full length (false, as [`crate::sensing::sensors`] describes).
    /// The collision model is a disc of radius `half_width`: it lets a long
    /// configuration's nose (L: 0.8 m ahead of the centre, 0.18 m wide) overlap an
    /// obstacle, and a ranger there would read from inside it; and the region between the
    /// disc and a far nose is seen by no ranger. On the disc's front corners they see
    /// where the disc goes. Default true.
    pub mounts_on_disc: bool,
    /// When the robot finds itself closer than the safety margin to what it senses, it
    /// may still move without coming closer, down to this margin, metres
    /// ([`Planner::set_recovery`]). Default 0.03.
    pub recovery_margin: f64,
    /// The planner keeps a gap open for routing when its narrowest configuration fits it
    /// measured this much wider ([`Planner::set_gap_allowance`]), metres: the memory's arcs
    /// leave 3-6 cm of spill beside each edge of a gap, hits within the free sectors'
    /// tolerance of the edge's corner that no cone can prove free, so gap-ladder's 0.65 m
    /// channel measures at most about 0.55 m where Table 1 wants 0.56 m for L. The
    /// allowance covers that spill (the upper end of it), so a gap is not closed for
    /// routing by the memory's own blur. Table 1's choice of configuration stays on the
    /// measured width: with the allowance there too, a wide configuration would be chosen
    /// for a passage it fits only by the allowance, and graze its walls. Default 0.06.
    pub gap_allowance: f64,
    /// Penalty per radian of heading change of a move ([`Planner::set_turn_weight`]),
    /// small beside one step's gain in attraction (`w2 * step`, 0.6 to 0.9). Default 0.15.
    pub turn_weight: f64,
    /// A planned step more than this off the heading is preceded by a turn in place and a
    /// look, degrees. Default 20.
    pub look_turn_deg: f64,
    /// How long the robot looks after such a turn before planning again, seconds (one
    /// firing cycle of the rangers and a little). Default 0.2.
    pub look_time: f64,
    /// Look around (a full turn in place) when no move is possible, at most once per this
    /// many metres of travel. Default 1.0.
    pub look_around_every: f64,
    /// Scan a suspected gap: when the planner will not head for its aim (the target or the
    /// escape's via-point: no move, a change of configuration, or a move more than 75
    /// degrees off its bearing) and something the memory holds lies within this distance
    /// toward it (within 25 degrees of the bearing), the robot first turns in place to point each
    /// front ranger in turn at it and looks ([`SonarOptions::scan_look`] each). The two
    /// front rangers face forward from the front corners and cannot see the middle ahead
    /// of the robot closer than `half_width / tan(half cone)` (1.7 m for T); a phantom
    /// there (two returns from a gap's edges whose arcs meet in its middle) would close
    /// the gap for good. Metres; `None`: no scans. Default `None` (off: the scans open
    /// more narrow gaps, but the turns in place they cost near walls keep the robot
    /// longer in traps and bring it closer to walls; see docs/experiments.md).
    pub scan_range: Option<f64>,
    /// At most one scan per this many metres of travel. Default 1.0.
    pub scan_every: f64,
    /// How long the robot looks at each scan heading, seconds (two firings of each ranger
    /// and a little: two readings in a row without echo clear a cone). Default 0.35.
    pub scan_look: f64,
    /// Look at a suspected gap: when the planner finds a gap that some configuration fits,
    /// whose middle is toward the target and within this distance, with the robot in
    /// front of it (within [`SonarOptions::probe_front_deg`] of its normal), and no cone
    /// has looked through it lately (the cell just beyond its middle was in no carved
    /// sector for 30 s), the robot stops, points each front ranger in turn at the gap's
    /// middle and looks ([`SonarOptions::scan_look`] each); each gap once a minute. The
    /// memory's walls have holes where no ranger looked, and the arcs of returns from a
    /// gap's edges narrow it: a look from this close (a 30-degree cone is 0.75 m wide at
    /// 1.4 m) fills a hole or shows the gap. Metres; `None`: never. Default `Some(1.4)`.
    pub probe_range: Option<f64>,
    /// See [`SonarOptions::probe_range`], degrees. Default 60.
    pub probe_front_deg: f64,
    /// Upper bound on simulated time, seconds, at most [`MAX_TIME_LIMIT`] (`None`: 4 *
    /// max_steps * dt, capped so too). Default `None`.
    pub max_time: Option<f64>,
    /// Take two readings in a row without echo from one ranger as a free sector
    /// ([`SonarMemory::insert_no_echo`]): how the robot learns that a corridor or a gap
    /// is open beyond its rangers' reach. Default true.
    pub no_echo_free: bool,
    /// Plan, turn and back up with each configuration's real body (its oriented rectangle)
    /// against the memory, as oracle mode does ([`Planner::set_bodies`]). Off, the robot
    /// plans as the paper's discs, and its runs are audited as discs. Default false: with
    /// bodies the memory's spill and holes pin long bodies too often (see
    /// docs/experiments.md).
    pub bodies: bool,
    /// Drive the navigator's body route ([`crate::run::navigator::Navigator::step_memory`])
    /// on the sonar memory when the run's route mode is [`RouteMode::Body`] (the
    /// scenario's `[planner.route] mode`, body by default): the real bodies' shortest
    /// lattice path over the whole memory (unknown space free), followed pose by pose and
    /// planned again when what the rangers report blocks it near ahead, instead of the
    /// paper's field step on discs. Plans, turns and footprints are the bodies' (as with
    /// [`SonarOptions::bodies`]), the rangers are mounted on the real body whatever
    /// [`SonarOptions::mounts_on_disc`] says, and the run is audited with the bodies.
    /// Default false (see
    /// docs/experiments.md, "Sonar mode on the body route").
    pub body_route: bool,
    /// The clearance the body route keeps from the memory's obstacles, metres: the
    /// memory's spill beside surfaces and the estimate's drift come out of it, the true
    /// clearance is what the auditor checks. Where the robot stands closer, or no path
    /// keeps it, the route keeps down to [`SonarOptions::recovery_margin`] for a while.
    /// Default 0.09.
    pub route_margin: f64,
    /// At each plan the robot's own disc, less this margin, is marked free in the memory
    /// ([`SonarMemory::clear_disc`]; `None`: not). Default `Some(0.05)`.
    pub footprint_margin: Option<f64>,
    /// Record per-step sensor readings and estimates. Default false.
    pub record_sensors: bool,
    /// Keep every frame sent on the bus. Default false.
    pub log_frames: bool,
}

impl Default for SonarOptions {
    fn default() -> Self {
        SonarOptions {
            sensors: SensorParams::default(),
            estimator: EstimatorParams::default(),
            drive: DriveParams::default(),
            transform_times: TransformTimes::default(),
            bus: BusParams::default(),
            memory: MemoryParams::default(),
            tick: 0.05,
            safety_margin: 0.09,
            widen_margin: 0.25,
            widen_after: 0.5,
            field: Some(10.0),
            mounts_on_disc: true,
            recovery_margin: 0.03,
            gap_allowance: 0.06,
            turn_weight: 0.15,
            look_turn_deg: 20.0,
            look_time: 0.2,
            look_around_every: 1.0,
            scan_range: None,
            probe_range: Some(1.4),
            probe_front_deg: 60.0,
            scan_every: 1.0,
            scan_look: 0.35,
            max_time: None,
            no_echo_free: true,
            bodies: false,
            body_route: false,
            route_margin: 0.09,
            footprint_margin: Some(0.05),
            record_sensors: false,
            log_frames: false,
        }
    }
}

impl SonarOptions {
    /// The defaults with sensor noise `noise`.
    pub fn with_noise(noise: SensorNoise) -> Self {
        let mut o = SonarOptions::default();
        o.sensors.noise = noise;
        o
    }

    /// Reads sonar options from TOML text (`file` names it in errors): any field of
    /// [`SonarOptions`], at any depth, the rest at their defaults. Unknown keys, values of
    /// the wrong type and out-of-range values are errors naming the file and, where it is
    /// known, the line.
    ///
    /// ```
    /// use shapeshift::run::sonar::SonarOptions;
    /// let text = "safety_margin = 0.12\n[sensors.noise]\nsonar_dropout = 0.05\n[memory]\ncell = 0.05\n";
    /// let so = SonarOptions::from_toml(text, "sonar.toml").unwrap();
    /// assert_eq!((so.safety_margin, so.sensors.noise.sonar_dropout, so.memory.cell), (0.12, 0.05, 0.05));
    /// assert_eq!(so.tick, SonarOptions::default().tick);
    /// let err = SonarOptions::from_toml("[memory]\ncel = 0.05\n", "sonar.toml").unwrap_err();
    /// assert!(err.to_string().starts_with("sonar.toml:2: unknown field `cel`"), "{err}");
    /// ```
    pub fn from_toml(text: &str, file: &str) -> Result<SonarOptions, crate::scenario::ScenarioError> {
        use crate::scenario::{key_line, toml_problem, Problem, ScenarioError};
        let invalid = |problems| ScenarioError::Invalid { file: file.to_string(), problems };
        let so: SonarOptions = toml::from_str(text).map_err(|e| invalid(vec![toml_problem(text, &e)]))?;
        let problems = so.problems();
        if !problems.is_empty() {
            return Err(invalid(
                problems.into_iter().map(|message| Problem { line: key_line(text, &message), message }).collect(),
            ));
        }
        Ok(so)
    }

    /// Every option as TOML text that [`SonarOptions::from_toml`] reads back to the same
    /// options (options that are `None` are left out: absent means `None` for them).
    ///
    /// ```
    /// use shapeshift::run::sonar::SonarOptions;
    /// let so = SonarOptions::default();
    /// let text = so.to_toml();
    /// assert!(text.contains("recall_lifetime = 3600.0"));
    /// assert_eq!(SonarOptions::from_toml(&text, "defaults.toml").unwrap(), so);
    /// ```
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("sonar options serialise to TOML")
    }

    /// [`SonarOptions::from_toml`] on the file at `path`.
    pub fn from_file(path: &std::path::Path) -> Result<SonarOptions, crate::scenario::ScenarioError> {
        let (text, file) = crate::scenario::read_text(path)?;
        SonarOptions::from_toml(&text, &file)
    }

    /// Problems with running on `scenario` with these options: its world's memory grid
    /// must stay within [`MAX_MEMORY_CELLS`] (the memory covers the arena's bounds and 4 m
    /// around them in cells of `memory.cell`).
    pub fn problems_on(&self, scenario: &Scenario) -> Vec<String> {
        let b = scenario.world.bounds.inflated(MEMORY_MARGIN);
        let cells = ((b.max.x - b.min.x) / self.memory.cell).ceil() * ((b.max.y - b.min.y) / self.memory.cell).ceil();
        if cells.is_finite() && cells <= MAX_MEMORY_CELLS as f64 {
            return Vec::new();
        }
        let w = &scenario.world.bounds;
        vec![format!(
            "the arena ({} m x {} m) is too large for the sonar memory: {cells:.3e} cells of {} m, at most {MAX_MEMORY_CELLS}",
            crate::scenario::num(w.max.x - w.min.x),
            crate::scenario::num(w.max.y - w.min.y),
            self.memory.cell
        )]
    }

    /// Whether a run on `scenario` with the run options `opts` drives the body route
    /// ([`SonarOptions::body_route`] and the run's route mode body).
    pub fn uses_body_route(&self, scenario: &Scenario, opts: &RunOptions) -> bool {
        self.body_route && opts.route.unwrap_or(scenario.params.route.mode) == RouteMode::Body
    }

    /// Whether a run on `scenario` with `opts` plans with the real bodies (so its record is
    /// audited with them): [`SonarOptions::bodies`] or the body route.
    pub fn plans_bodies(&self, scenario: &Scenario, opts: &RunOptions) -> bool {
        self.bodies || self.uses_body_route(scenario, opts)
    }

    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = self.sensors.problems();
        out.extend(self.estimator.problems());
        out.extend(self.drive.problems());
        out.extend(self.transform_times.problems());
        out.extend(self.bus.problems());
        out.extend(self.memory.problems());
        crate::validate::require_positive(&mut out, "", &[("look_time", self.look_time)]);
        // a tick of a microsecond would make a run of an hour take billions of ticks
        if !(0.001..=0.5).contains(&self.tick) {
            out.push(format!("tick must be in [0.001, 0.5] s, got {}", self.tick));
        }
        // a robot that cannot move never plans: the run then lasts until max_time
        if let Some(t) = self.max_time {
            if !(t > 0.0 && t <= MAX_TIME_LIMIT) {
                out.push(format!("max_time must be in (0, {MAX_TIME_LIMIT}] s, got {t}"));
            }
        }
        crate::validate::require_non_negative(
            &mut out,
            "",
            &[
                ("safety_margin", self.safety_margin),
                ("route_margin", self.route_margin),
                ("recovery_margin", self.recovery_margin),
                ("gap_allowance", self.gap_allowance),
                ("widen_margin", self.widen_margin),
                ("widen_after", self.widen_after),
                ("turn_weight", self.turn_weight),
                ("look_turn_deg", self.look_turn_deg),
                ("look_around_every", self.look_around_every),
                ("scan_every", self.scan_every),
                ("probe_front_deg", self.probe_front_deg),
                ("scan_look", self.scan_look),
            ],
        );
        crate::validate::require_at_most(
            &mut out,
            "",
            &[
                ("safety_margin", self.safety_margin, 1.0, " m"),
                ("route_margin", self.route_margin, 1.0, " m"),
                ("recovery_margin", self.recovery_margin, 1.0, " m"),
                ("gap_allowance", self.gap_allowance, 0.5, " m"),
                ("widen_margin", self.widen_margin, 2.0, " m"),
            ],
        );
        // the square the robot plans in, and the ranges of its looks: a field of 0 or NaN
        // let the robot plan on nothing and drive into walls
        let ranged = [
            ("field", self.field, 2.0, 100.0),
            ("scan_range", self.scan_range, 0.0, 10.0),
            ("probe_range", self.probe_range, 0.0, 10.0),
            ("footprint_margin", self.footprint_margin, 0.0, 1.0),
        ];
        for (k, v, lo, hi) in ranged {
            if let Some(v) = v {
                if !(v.is_finite() && v >= lo && v <= hi) {
                    out.push(format!("{k} must be in [{lo}, {hi}] m, got {v}"));
                }
            }
        }
        out
    }
}

/// A sonar run: its record and what went over the bus.
#[derive(Clone, Debug)]
pub struct SonarRun {
    /// The run record (true poses).
    pub record: RunRecord,
    /// Every frame sent, with its sending time (empty unless [`SonarOptions::log_frames`]).
    pub frames: Vec<(f64, CanFrame)>,
    /// Frames sent in all.
    pub frame_count: u64,
    /// Fraction of the time the bus was transmitting.
    pub bus_load: f64,
    /// Plans made (calls of the planner).
    pub plans: usize,
    /// Simulated time, seconds.
    pub sim_time: f64,
    /// Largest distance between the pose estimate and the true pose at a plan, metres.
    pub worst_estimate_error: f64,
    /// The hits remembered at the end, in world coordinates.
    pub final_memory: Vec<Vec2>,
    /// Seconds spent per activity of the main module ([`ACTIVITY_NAMES`]).
    pub activity: [f64; ACTIVITIES],
}

/// Runs the paper's planner on `scenario` with sonar perception and sensor noise `noise`
/// (every other option at its default): the record's steps are the true poses.
pub fn run_sonar(scenario: &Scenario, opts: &RunOptions, noise: &SensorNoise) -> RunRecord {
    run_sonar_with(scenario, opts, &SonarOptions::with_noise(noise.clone())).record
}

/// The name of a noise preset, or `custom`.
pub fn noise_name(noise: &SensorNoise) -> &'static str {
    if *noise == SensorNoise::ideal() {
        "ideal"
    } else if *noise == SensorNoise::realistic() {
        "realistic"
    } else {
        "custom"
    }
}

/// The body the rangers are mounted on (see [`SonarOptions::mounts_on_disc`]; with
/// [`SonarOptions::body_route`] on, the real body: the route drives the long bodies' ends
/// where no ranger on the disc looks).
pub fn sensing_body(config: &Configuration, so: &SonarOptions) -> Configuration {
    let mut c = config.clone();
    if so.mounts_on_disc && !so.body_route {
        c.half_length = c.half_length.min(c.half_width);
    }
    c
}

/// Routes a frame by identifier: `true` for the motor module, `false` for the main one.
fn to_motor(id: u16) -> bool {
    matches!(id, 0x010 | 0x020 | 0x030)
}

/// The bus with a frame log.
struct Hub {
    bus: SimBus,
    log: Option<Vec<(f64, CanFrame)>>,
    sent: u64,
}

impl Hub {
    fn send(&mut self, now: f64, msg: &Message) {
        let f = encode(msg);
        self.bus.send(now, f).expect("the message table's frames are valid");
        self.sent += 1;
        if let Some(l) = self.log.as_mut() {
            l.push((now, f));
        }
    }
}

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
    /// See [`SonarOptions::recovery_margin`].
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
    max_steps: usize,
    planner: Planner<'w>,
    est: PoseEstimator,
    local: Pose,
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
    /// Ticks spent per activity (see [`MainControl::activity`]).
    ticks: [u64; ACTIVITIES],
    /// The body route ([`SonarOptions::body_route`]), when the run drives it.
    body: Option<BodyDrive<'w>>,
}

/// The body route's part of the main control module: the navigator and what it said.
struct BodyDrive<'w> {
    nav: Navigator<'w>,
    /// See [`SonarOptions::route_margin`].
    margin: f64,
    /// The navigator's command being carried out (it hands each out once).
    pursuit: Option<Pursuit>,
    /// The last pose the navigator handed out (estimate's frame).
    last: Option<Pose>,
    /// Until the robot has travelled this far, the route plans on the memory's recent
    /// hits only (a way it found closed by what it saw earlier), metres.
    short_memory_until: f64,
    /// Until the robot has travelled this far, the route keeps only the recovery margin
    /// (no path kept the full one), metres.
    low_margin_until: f64,
    /// Plans in a row that found no path (each episode looks around once).
    failures: usize,
    /// Scratch: the memory's obstacles handed to the navigator.
    segments: Vec<(Vec2, Vec2)>,
}

/// A command of the navigator being carried out.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pursuit {
    /// Change to this configuration, standing.
    Transform(usize),
    /// Turn in place to this heading (local frame), then look (`look`: the turn was more
    /// than [`SonarOptions::look_turn_deg`]; the rangers face a new way).
    Turn { heading: f64, look: bool },
    /// Drive straight from `from` to `to` (local frame), arriving with `heading`.
    Drive { from: Vec2, to: Vec2, heading: f64 },
}

/// The body route's search gives up after this many states (a plan on the sonar memory's
/// many small openings can otherwise take seconds).
const BODY_EXPANSIONS: usize = 400_000;
/// The body route's heuristic weight (weighted A*: paths at most this much longer than
/// the lattice's shortest, found expanding far fewer states).
const BODY_HEURISTIC_WEIGHT: f64 = 1.0;

/// After this many plans in a row without a path, the body route gives up.
const BODY_FAILURES: usize = 6;
/// How far the robot travels on a fallback (recent hits only, the recovery margin) before
/// the route plans on the whole memory with its full margin again, metres.
const FALLBACK_TRAVEL: f64 = 2.0;

/// Number of activities counted by [`MainControl::activity`].
pub const ACTIVITIES: usize = 7;
/// Their names.
pub const ACTIVITY_NAMES: [&str; ACTIVITIES] =
    ["driving", "turning", "looking", "braking", "looking around", "transforming", "other"];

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
        let mut params = scenario.params.clone();
        if let Some(e) = opts.escape {
            params.escape.enabled = e;
        }
        if let Some(m) = opts.ga {
            params.escape.ga.mode = m;
        }
        params.safety_margin = params.safety_margin.max(so.safety_margin);
        params.widen_margin = params.widen_margin.max(so.widen_margin);
        if let Some(f) = so.field {
            params.field_length = f;
            params.field_width = f;
            params.field_rear = 0.5 * f;
        }
        let world = &scenario.world;
        let mut planner = Planner::new(world, &params, &allowed, scenario.goal);
        planner.set_recovery(Some(so.recovery_margin));
        planner.set_bodies(so.plans_bodies(scenario, opts));
        planner.set_gap_allowance(so.gap_allowance);
        planner.set_turn_weight(so.turn_weight);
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
            footprint_margin: so.footprint_margin,
            recovery_margin: so.recovery_margin,
            robot_index,
            drive_params: so.drive.clone(),
            look_turn: so.look_turn_deg.to_radians(),
            look_time: so.look_time,
            look_around_every: so.look_around_every,
            scan_range: so.scan_range,
            scan_every: so.scan_every,
            scan_look: so.scan_look,
            last_scan: f64::NEG_INFINITY,
            probe_range: so.probe_range,
            probe_front: so.probe_front_deg.to_radians(),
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
            widen_after: so.widen_after,
            heartbeat: 0,
            next_heartbeat: 0.0,
            events: Vec::new(),
            outcome: None,
            ticks: [0; ACTIVITIES],
            body: so.uses_body_route(scenario, opts).then(|| {
                let nav_opts = RunOptions { max_steps: Some(usize::MAX / 2), ..opts.clone() };
                let mut nav = Navigator::new(scenario, &nav_opts).expect("the scenario was validated");
                nav.set_margin(so.route_margin);
                // the memory's obstacles move by centimetres from plan to plan: only what
                // comes within half the margin of the path blocks it
                nav.set_check_margin(Some(0.5 * so.route_margin));
                nav.set_body_search(BodyReferenceOptions {
                    max_expansions: BODY_EXPANSIONS,
                    heuristic_weight: BODY_HEURISTIC_WEIGHT,
                    ..BodyReferenceOptions::default()
                });
                BodyDrive {
                    nav,
                    margin: so.route_margin,
                    pursuit: None,
                    last: None,
                    short_memory_until: f64::NEG_INFINITY,
                    low_margin_until: f64::NEG_INFINITY,
                    failures: 0,
                    segments: Vec::new(),
                }
            }),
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

    /// Scans made so far ([`SonarOptions::scan_range`]).
    pub fn scans(&self) -> usize {
        self.scans
    }

    /// Looks at suspected gaps made so far ([`SonarOptions::probe_range`]).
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
    /// [`SonarOptions::scan_look`] (`until` the look's end, once turned), then plans.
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

    /// One planning step: the memory brought up to date, the planner asked for a step on
    /// what it holds, and the answer turned into the next state (a final step, a scan or a
    /// probe, a change of configuration, a turn in place, a back-off or a tracked step).
    fn plan(&mut self, now: f64, out: &mut Vec<Message>) {
        if self.body.is_some() {
            self.plan_body(now, out);
            return;
        }
        let est = self.est.pose();
        let offset = est.pos - self.local.pos;
        self.clear_footprint(now);
        self.gather(now, None);
        self.extend_path_back();
        self.plans += 1;
        self.events.push(MainEvent::Planned { config: self.config, estimate: est });
        if self.plans > self.max_steps {
            self.finish(Outcome::Timeout);
            return;
        }
        if est.pos.dist(self.goal) <= self.goal_tolerance && self.final_step(now, &est, offset) {
            return;
        }
        let via = self.follow.as_ref().and_then(|f| f.aim(est.pos, &self.params.escape));
        let mut r = self.step_toward(&est, via);
        if self.scan_or_probe(now, &est, offset, via, &r) {
            return;
        }
        self.keep_width(&mut r);
        if r.config != self.config {
            self.change_configuration(r.config, out);
            return;
        }
        if self.turn_in_place(&r, &est) {
            return;
        }
        let trapped = match r.next.filter(|n| n.pos.dist(est.pos) >= 0.03) {
            None => {
                if self.back_off(now) {
                    return;
                }
                Some("no move")
            }
            Some(next) => {
                if !self.track_step(now, next.pos - offset, next.heading) {
                    return;
                }
                None
            }
        };
        self.after_step(now, est.pos, trapped);
    }

    /// One planning step on the body route: the memory brought up to date, the command
    /// being carried out continued until done, else the navigator asked for the next one
    /// on the whole memory, and its answer turned into the next state (a change of
    /// configuration, a turn in place, a tracked drive, the end). When no path keeps the
    /// margin through what the memory holds, the route tries the memory's recent hits
    /// only, then the recovery margin, then the robot looks around and plans again; it
    /// gives up after [`BODY_FAILURES`] plans in a row so.
    fn plan_body(&mut self, now: f64, out: &mut Vec<Message>) {
        let est = self.est.pose();
        let offset = est.pos - self.local.pos;
        self.clear_footprint(now);
        self.gather(now, None);
        self.plans += 1;
        self.events.push(MainEvent::Planned { config: self.config, estimate: est });
        if self.plans > self.max_steps {
            self.finish(Outcome::Timeout);
            return;
        }
        self.extend_trail(self.local.pos);
        let Some(mut body) = self.body.take() else { return };
        match body.pursuit {
            Some(p) if !self.pursuit_done(&p) => {
                if self.drive_blocked(&est, &p, &body) {
                    // what the rangers report now lies across the rest of the drive
                    body.pursuit = None;
                    body.nav.replan();
                    self.state = State::Stop;
                } else {
                    self.pursue(now, p, out);
                }
                self.body = Some(body);
                return;
            }
            Some(Pursuit::Turn { heading, look: true }) => {
                // turned to a new way: the front rangers look along it first
                body.pursuit = Some(Pursuit::Turn { heading, look: false });
                self.state = State::Look { until: now + self.look_time };
                self.body = Some(body);
                return;
            }
            _ => body.pursuit = None,
        }
        let cmd = self.next_command(now, &est, &mut body);
        match cmd.outcome {
            Some(Outcome::Reached) => {
                if self.moving() {
                    self.state = State::Stop;
                } else {
                    self.finish(Outcome::Reached);
                }
            }
            Some(Outcome::Timeout) => self.finish(Outcome::Timeout),
            Some(o) => {
                body.failures += 1;
                if body.failures >= BODY_FAILURES {
                    self.finish(o);
                } else if self.moving() {
                    self.state = State::Stop;
                } else {
                    // look around (the rangers fill holes and clear phantoms), then plan again
                    let h = est.heading;
                    let quarters = [1.0, 2.0, 3.0, 4.0].map(|k| h + k * FRAC_PI_2);
                    self.state = if self.turns_clear(&quarters) {
                        State::LookAround { turned: 0.0, last_heading: self.local.heading }
                    } else {
                        State::Look { until: now + 2.0 * self.look_time.max(self.params.dt) }
                    };
                }
            }
            None => {
                body.failures = 0;
                let from = body.last.unwrap_or(est);
                let pursuit = match (cmd.transform, cmd.next) {
                    (Some(c), _) => Some(Pursuit::Transform(c)),
                    (None, Some(next)) if next.pos.dist(from.pos) < 1e-6 => {
                        let heading = wrap_angle(self.local.heading + (next.heading - est.heading));
                        let look = wrap_angle(heading - self.local.heading).abs() > self.look_turn;
                        Some(Pursuit::Turn { heading, look })
                    }
                    (None, Some(next)) => {
                        Some(Pursuit::Drive { from: self.local.pos, to: next.pos - offset, heading: next.heading })
                    }
                    (None, None) => None,
                };
                if let Some(next) = cmd.next {
                    body.last = Some(next);
                }
                body.pursuit = pursuit;
                match pursuit {
                    Some(p) => self.pursue(now, p, out),
                    None => self.state = State::Look { until: now + self.params.dt },
                }
            }
        }
        self.body = Some(body);
    }

    /// The navigator's next command on the memory, with the fallbacks of
    /// [`MainControl::plan_body`] when it finds no path.
    fn next_command(&mut self, now: f64, est: &Pose, body: &mut BodyDrive) -> Command {
        let floor = self.recovery_margin.min(body.margin);
        if self.travelled >= body.low_margin_until && body.nav.margin() < body.margin {
            // back to the full margin once clear of where it could not be kept
            if self.clearance_at(est, body) >= body.margin + 0.005 {
                body.nav.set_margin(body.margin);
                body.nav.replan();
            }
        }
        if self.travelled >= body.short_memory_until && body.short_memory_until.is_finite() {
            body.short_memory_until = f64::NEG_INFINITY;
            body.nav.replan();
        }
        let mut tries = 0;
        loop {
            let recall = self.travelled >= body.short_memory_until;
            self.memory_snapshot(now, recall, est, floor, body);
            // where the robot stands closer than the margin (spill beside it, drift), the
            // route keeps what it has there, down to the recovery margin
            let here = self.clearance_at(est, body);
            if here < body.nav.margin() + 0.005 {
                body.nav.set_margin((here - 0.005).clamp(floor, body.margin));
                body.low_margin_until = body.low_margin_until.max(self.travelled + 0.3);
            }
            let cfg = self.config;
            // the memory's points and the estimate are finite and the configuration is an
            // allowed one; were they not, the robot would stop
            let stop = Command { transform: None, next: None, outcome: Some(Outcome::Stuck) };
            let cmd = body.nav.step_memory(est, cfg, &body.segments).unwrap_or(stop);
            let failed = matches!(cmd.outcome, Some(Outcome::Unreachable | Outcome::Stuck));
            if !failed || tries >= 2 {
                return cmd;
            }
            tries += 1;
            if recall {
                // a way closed by what the robot saw a while ago: plan on what it sees now
                body.short_memory_until = self.travelled + FALLBACK_TRAVEL;
            } else if body.nav.margin() > floor {
                body.nav.set_margin(floor);
                body.low_margin_until = self.travelled + FALLBACK_TRAVEL;
            } else {
                return cmd;
            }
        }
    }

    /// The whole memory's obstacles (recalled over `recall_lifetime` with `recall`, else
    /// its recent hits only), world coordinates, into `body.segments`, less those within
    /// `floor` of the body where the robot stands (it is there: spill or drift).
    fn memory_snapshot(&mut self, now: f64, recall: bool, est: &Pose, floor: f64, body: &mut BodyDrive) {
        let offset = est.pos - self.local.pos;
        let region = self.world.bounds.inflated(1.0);
        self.segs.clear();
        self.memory.segments(now, &region, offset, recall, &mut self.segs);
        let cfg = &self.allowed[self.config];
        let rect = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        let f2 = floor * floor;
        body.segments.clear();
        body.segments.extend(
            self.segs.iter().filter(|&&(_, a, b)| distance2_rect_segment(&rect, a, b) > f2).map(|&(_, a, b)| (a, b)),
        );
        // arcs laid across a corridor after the robot went down it would close the way back
        body.segments = self.off_trail(offset, &body.segments).0;
        // the planner's view again (turns_clear, scans)
        self.gather(now, None);
    }

    /// The body's clearance from `body.segments` where the robot stands, metres.
    fn clearance_at(&self, est: &Pose, body: &BodyDrive) -> f64 {
        let cfg = &self.allowed[self.config];
        let rect = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        body.segments.iter().map(|&(a, b)| distance2_rect_segment(&rect, a, b)).fold(f64::INFINITY, f64::min).sqrt()
    }

    /// Whether the rest of the drive `p` (from the estimate `est`) comes within the
    /// recovery margin of what the memory holds in the visibility field now, where that is
    /// not already so close to the body where it stands (spill beside it).
    fn drive_blocked(&self, est: &Pose, p: &Pursuit, body: &BodyDrive) -> bool {
        let Pursuit::Drive { to, .. } = *p else { return false };
        let offset = est.pos - self.local.pos;
        let cfg = &self.allowed[self.config];
        let m = self.recovery_margin.min(body.margin);
        let m2 = m * m;
        let here = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        let swept = crate::geometry::drive_rect(est.pos, to + offset, cfg.half_length, cfg.half_width);
        self.segs
            .iter()
            .any(|&(_, a, b)| distance2_rect_segment(&swept, a, b) <= m2 && distance2_rect_segment(&here, a, b) > m2)
    }

    /// Whether the command `p` has been carried out.
    fn pursuit_done(&self, p: &Pursuit) -> bool {
        match *p {
            Pursuit::Transform(c) => self.config == c,
            Pursuit::Turn { heading: h, .. } => {
                wrap_angle(h - self.local.heading).abs() <= self.drive_params.heading_tolerance_deg.to_radians() + 1e-3
                    && !self.moving()
            }
            Pursuit::Drive { from, to, .. } => {
                let d = to - from;
                let u = if d.norm() > 1e-9 { d * (1.0 / d.norm()) } else { return true };
                (to - self.local.pos).dot(u) <= self.drive_params.arrive_tolerance + 1e-6
            }
        }
    }

    /// Carries out (or goes on carrying out) the command `p`.
    fn pursue(&mut self, now: f64, p: Pursuit, out: &mut Vec<Message>) {
        match p {
            Pursuit::Transform(c) => self.change_configuration(c, out),
            Pursuit::Turn { heading: h, .. } => {
                self.state = if self.moving() { State::Stop } else { State::Turn { heading: h } };
            }
            Pursuit::Drive { to, heading, .. } => {
                self.track_step(now, to, heading);
            }
        }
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

    /// Adds where the robot plans from to [`MainControl::path_back`] when it has moved 3 cm
    /// or more since the last point, keeping the last [`PATH_BACK`] points.
    fn extend_path_back(&mut self) {
        if self.path_back.back().is_none_or(|p| p.dist(self.local.pos) >= 0.03) {
            if self.path_back.len() >= PATH_BACK {
                self.path_back.pop_front();
            }
            self.path_back.push_back(self.local.pos);
        }
    }

    /// Within the goal tolerance: tracks the planner's final step onto the target, if it
    /// has one (`true`).
    fn final_step(&mut self, now: f64, est: &Pose, offset: Vec2) -> bool {
        let Some(last) = self.planner.final_step_sensed(est, self.config, Some(&self.segs)) else {
            return false;
        };
        self.state = State::Track {
            from: self.local.pos,
            to: last.pos - offset,
            since: now,
            look: false,
            last: true,
            reverse: false,
        };
        true
    }

    /// The planner's step from `est` toward `via` (or the target). When it aims at where
    /// the robot stands (the middle of a gap it has reached), it is asked again to head on
    /// beyond it, toward the via-point or the target.
    fn step_toward(&mut self, est: &Pose, via: Option<Vec2>) -> planner::StepResult {
        let r = self.planner.step_sensed(est, self.config, via, Some(&self.segs));
        if r.next.is_some_and(|n| n.pos.dist(est.pos) < 0.03) && r.config == self.config {
            let beyond = via.filter(|v| v.dist(est.pos) > 0.3).unwrap_or(self.goal);
            return self.planner.step_sensed(est, self.config, Some(beyond), Some(&self.segs));
        }
        r
    }

    /// Starts a probe of a suspected gap, or else a scan toward the aim, when one is due and
    /// its turns are clear (stopping first if the robot moves); `true` when it does.
    fn scan_or_probe(
        &mut self,
        now: f64,
        est: &Pose,
        offset: Vec2,
        via: Option<Vec2>,
        r: &planner::StepResult,
    ) -> bool {
        let probe = self.probe_due(now, est.pos, offset);
        let scan = probe
            .map(|p| (p.0, Some(p.1)))
            .or_else(|| self.scan_due(est.pos, via.unwrap_or(self.goal), r).map(|h| (h, None)));
        let Some((headings, probed)) = scan.filter(|(h, _)| self.turns_clear(h)) else {
            return false;
        };
        if self.moving() {
            self.state = State::Stop;
            return true;
        }
        match probed {
            Some(m) => {
                self.probed.retain(|&(_, t)| now - t < PROBE_AGAIN);
                self.probed.push((m, now));
                self.probes += 1;
            }
            None => self.scans += 1,
        }
        self.last_scan = self.travelled;
        self.state = State::Scan { headings, k: 0, until: None };
        true
    }

    /// Widens back only some way on from the last change of configuration: what the
    /// rangers measure differs from one configuration to the next, so the choice could
    /// flip back and forth on the spot. The move was cleared for the wider configuration,
    /// so it is clear for this one too.
    fn keep_width(&self, r: &mut planner::StepResult) {
        if r.config != self.config
            && self.allowed[r.config].half_width > self.allowed[self.config].half_width
            && self.travelled - self.last_transform < self.widen_after
        {
            r.config = self.config;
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

    /// A step of less than 3 cm (where the robot stands: a wider configuration's step kept
    /// for this one, or the middle of a gap it has reached) is no move; tracking it would
    /// turn toward an arbitrary heading and plan again on the spot, and the trap detector,
    /// fed by real steps only, would never see it. When such a step turns the robot
    /// (onto a narrow gap's centre line), it turns in place (`true`).
    fn turn_in_place(&mut self, r: &planner::StepResult, est: &Pose) -> bool {
        let Some(n) = r.next.filter(|n| n.pos.dist(est.pos) < 0.03 && wrap_angle(n.heading - est.heading).abs() > 0.05)
        else {
            return false;
        };
        if self.moving() {
            self.state = State::Stop;
        } else {
            self.state = State::Turn { heading: wrap_angle(self.local.heading + (n.heading - est.heading)) };
        }
        true
    }

    /// No move: backs off along the path the robot came by, one step at a time (where the
    /// robot has been is free, and its disc turns in place anywhere), `true`. After
    /// [`MAX_BACKOFFS`] in a row, or with no way back, it looks for a tick instead
    /// (`false`: it is trapped).
    fn back_off(&mut self, now: f64) -> bool {
        self.backoffs += 1;
        let back = self.back_off_point(self.local.pos).filter(|_| self.backoffs <= MAX_BACKOFFS);
        match back.and_then(|b| self.back_off_way(b).map(|reverse| (b, reverse))) {
            Some((back, reverse)) => {
                self.state =
                    State::Track { from: self.local.pos, to: back, since: now, look: false, last: false, reverse };
                true
            }
            _ => {
                self.backoffs = 0;
                self.state = State::Look { until: now + self.params.dt };
                false
            }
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

    /// The headings of a scan toward `aim` from `pos` when one is due (see
    /// [`SonarOptions::scan_range`]), given the planner's answer `r`: each points one front
    /// ranger at the nearest remembered point toward the aim.
    fn scan_due(&self, pos: Vec2, aim: Vec2, r: &planner::StepResult) -> Option<[f64; 2]> {
        let range = self.scan_range?;
        if self.travelled - self.last_scan < self.scan_every || aim.dist(pos) < 0.5 {
            return None;
        }
        let bearing = (aim - pos).angle();
        let heads_for_aim = r.config == self.config
            && r.next.is_some_and(|n| {
                let d = n.pos - pos;
                d.norm() >= 0.03 && wrap_angle(d.angle() - bearing).abs() <= 75f64.to_radians()
            });
        if heads_for_aim {
            return None;
        }
        let window = 25f64.to_radians();
        let mut nearest = f64::INFINITY;
        for &(_, a, b) in &self.segs {
            let q = crate::geometry::closest_point_segment(pos, a, b);
            for p in [q, a, b] {
                let d = p.dist(pos);
                if d <= range && d < nearest && d > 1e-9 && wrap_angle((p - pos).angle() - bearing).abs() <= window {
                    nearest = d;
                }
            }
        }
        if !nearest.is_finite() {
            return None;
        }
        Some(self.look_headings(bearing, nearest))
    }

    /// The two headings that point the left and then the right front ranger at a point
    /// `d` ahead on `bearing` (the rangers sit about a half-width off the centre line).
    fn look_headings(&self, bearing: f64, d: f64) -> [f64; 2] {
        let off = self.allowed[self.config].half_width.atan2(d.max(0.3));
        [bearing - off, bearing + off]
    }

    /// The headings of a look at a suspected gap ([`SonarOptions::probe_range`]), and the
    /// gap's middle.
    fn probe_due(&self, now: f64, pos: Vec2, offset: Vec2) -> Option<([f64; 2], Vec2)> {
        let range = self.probe_range?;
        let cos_front = self.probe_front.cos();
        let to_goal = self.goal - pos;
        let mut best: Option<(f64, Vec2)> = None;
        for (p, q) in self.planner.open_gaps() {
            let m = (p + q) * 0.5;
            let d = m.dist(pos);
            if !(0.3..=range).contains(&d) || to_goal.dot(m - pos) <= 0.0 {
                continue;
            }
            let mut n = (q - p).perp().normalized();
            if n.dot(m - pos) < 0.0 {
                n = n * -1.0;
            }
            // in front of the gap: the robot within probe_front_deg of its normal
            if n.dot((m - pos).normalized()) < cos_front {
                continue;
            }
            if self.memory.seen_since(m + n * 0.15 - offset, now - PROBE_SEEN) {
                continue;
            }
            if self.probed.iter().any(|&(pm, t)| pm.dist(m) < 0.4 && now - t < PROBE_AGAIN) {
                continue;
            }
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, m));
            }
        }
        let (d, m) = best?;
        let bearing = (m - pos).angle();
        Some((self.look_headings(bearing, d), m))
    }

    /// Where the robot planned from before it came to `pos` (odometry frame), taken off
    /// [`MainControl::path_back`]: the straight way back to it is the step the robot took
    /// from there, which its body swept. (A point of the trail farther back would be
    /// joined to `pos` by a chord that can cut a corner the robot drove round: backing out
    /// of a narrow channel along it, the robot would leave the channel through the corner
    /// of its mouth.)
    fn back_off_point(&mut self, pos: Vec2) -> Option<Vec2> {
        while self.path_back.back().is_some_and(|p| p.dist(pos) < 0.05) {
            self.path_back.pop_back();
        }
        self.path_back.pop_back()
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

    /// Trap detection and escapes after a step (as [`crate::run::oracle`] does, on the memory).
    fn after_step(&mut self, now: f64, pos: Vec2, mut trapped: Option<&'static str>) {
        let esc = self.params.escape.clone();
        if esc.enabled {
            self.visits.visit(pos, 1);
        }
        // the trail is kept in the odometry frame, as the memory is: where the robot has
        // been is free relative to what it sensed, not to the GPS-corrected estimate
        self.extend_trail(self.local.pos);
        let d = pos.dist(self.goal);
        if d < self.best - 0.05 {
            self.best = d;
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        // the escape's cost-to-go keeps the widest configuration's clearance: the memory's
        // walls have holes where no ranger looked, and these must not look like ways out;
        // its via-points keep the narrowest one's (the robot stands that close to walls)
        let widest = self.allowed.iter().map(|c| c.half_width).fold(0.0, f64::max);
        let narrowest = self.allowed.iter().map(|c| c.half_width).fold(f64::INFINITY, f64::min);
        let clearance = widest + self.params.safety_margin;
        let via_clearance = narrowest + self.params.safety_margin;
        let mut rebuild = false;
        if let Some(f) = self.follow.as_mut() {
            let step = f.advance(pos, d, trapped.is_some(), &esc);
            rebuild = step == FollowStep::NeedField;
            let guided = f.guided();
            if step == FollowStep::Done {
                self.follow = None;
                self.detector.reset();
                self.since_best = 0;
            } else if guided && self.detector.update(pos, d, &esc) == Some("oscillation") {
                // as in the oracle loop: going away from the target is expected while
                // guided round a trap, so only oscillation counts
                trapped = Some("oscillation while guided");
            }
        } else if esc.enabled && trapped.is_none() {
            trapped = self.detector.update(pos, d, &esc);
        }
        if rebuild {
            let field = self.distance_field(now, clearance);
            if let Some(f) = self.follow.as_mut() {
                f.set_field(field);
            }
        }
        let can_escape = esc.enabled && self.escapes < esc.max_escapes;
        if self.since_best == 0 {
            self.looked_for_trap = false;
        }
        if trapped.is_some()
            && !self.looked_for_trap
            && (self.travelled - self.last_look_around.0 >= self.look_around_every
                || now - self.last_look_around.1 >= 20.0)
        {
            // first look around: a phantom in a blind spot may be all that holds it
            self.last_look_around = (self.travelled, now);
            self.looked_for_trap = true;
            let h = self.est.pose().heading;
            let quarters = [1.0, 2.0, 3.0, 4.0].map(|k| h + k * FRAC_PI_2);
            // only where the body can make the whole turn
            if self.turns_clear(&quarters) {
                self.detector.reset();
                self.state = State::LookAround { turned: 0.0, last_heading: self.local.heading };
                return;
            }
        }
        if let Some(why) = trapped {
            if !can_escape {
                self.finish(Outcome::Stuck);
                return;
            }
            let (segments, trail) = self.escape_inputs(now);
            self.visits.visit(pos, 10);
            let field =
                DistanceField::build_with_trail(self.world, &segments, self.goal, clearance, esc.field_cells, &trail);
            let problem = EscapeProblem {
                trail: &trail,
                field: Some(&field),
                from: pos,
                goal: self.goal,
                segments: &segments,
                world: self.world,
                clearance: via_clearance,
                memory: &self.visits,
                params: &esc,
            };
            let res = problem.solve(&mut self.rng);
            let via = problem.via_points(&res.best);
            self.events.push(MainEvent::Escaped(Escape::from_ga(0, why, &res, &via)));
            self.escapes += 1;
            self.follow = Some(EscapeFollow::new(via, d));
            self.detector.reset();
            self.since_best = 0;
        } else if self.since_best >= self.params.stuck_window && !can_escape {
            self.finish(Outcome::Stuck);
        }
    }

    /// How to drive back to `back` (local frame): backing up (`Some(true)`) or forward
    /// (`Some(false)`), whichever needs the smaller turn in place that the body can make;
    /// `None` when it can make neither.
    fn back_off_way(&self, back: Vec2) -> Option<bool> {
        if !self.bodies {
            // a disc turns anywhere: forward, as the paper's robot does
            return Some(false);
        }
        let d = back - self.local.pos;
        if d.norm() < 1e-9 {
            return None;
        }
        let facing = |reverse: bool| if reverse { wrap_angle(d.angle() + PI) } else { d.angle() };
        let turn = |reverse: bool| wrap_angle(facing(reverse) - self.local.heading).abs();
        let first = turn(true) <= turn(false);
        let est = self.est.pose().heading - self.local.heading;
        [first, !first].into_iter().find(|&reverse| self.turns_clear(&[facing(reverse) + est]))
    }

    /// Whether the body, turning in place where the robot stands from its heading to each
    /// of `headings` in turn (by the smaller rotation each time), keeps the safety margin
    /// from what the memory holds; a robot already closer than that may turn without
    /// coming closer, down to [`SonarOptions::recovery_margin`].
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

    fn distance_field(&mut self, now: f64, clearance: f64) -> DistanceField {
        let (segments, trail) = self.escape_inputs(now);
        let cells = self.params.escape.field_cells;
        DistanceField::build_with_trail(self.world, &segments, self.goal, clearance, cells, &trail)
    }
}

/// The motor control module: the drive, the odometer and the configuration mechanism.
struct MotorModule {
    drive: Drive,
    clock: f64,
    odometer: Odometer,
    rng: ChaCha8Rng,
    robot: Vec<Configuration>,
    times: TransformTimes,
    heartbeat: u8,
}

impl MotorModule {
    fn advance(&mut self, t: f64) {
        if t > self.clock {
            self.drive.step(t - self.clock);
            self.clock = t;
        }
    }

    fn handle(&mut self, msg: Message) {
        match msg {
            Message::WheelSpeedCommand { left_mm_s, right_mm_s } => {
                self.drive.command(left_mm_s as f64 * 1e-3, right_mm_s as f64 * 1e-3);
            }
            Message::ConfigurationCommand { target } => {
                if let Some(c) = self.robot.get(target as usize) {
                    let c = c.clone();
                    self.drive.request_configuration(&c, &self.times);
                }
            }
            Message::EmergencyStop { .. } => {
                self.drive.command(0.0, 0.0);
            }
            _ => {}
        }
    }

    fn report(&mut self) -> [Message; 2] {
        let (l, r) = self.drive.odometry();
        let (ml, mr) = self.odometer.measure(l, r, &mut self.rng);
        let index = |name: &str| self.robot.iter().position(|c| c.name == name).unwrap_or(0) as u8;
        let current = index(&self.drive.configuration().name);
        let (target, busy) = match self.drive.transforming() {
            Some((name, _)) => (index(name), true),
            None => (current, false),
        };
        [Message::odometry(ml, mr), Message::ConfigurationStatus { current, target, busy }]
    }
}

/// [`run_sonar`] with every option.
pub fn run_sonar_with(scenario: &Scenario, opts: &RunOptions, so: &SonarOptions) -> SonarRun {
    let mut sim = SonarSim::new(scenario, opts, so);
    while sim.tick().is_none() {}
    sim.finish()
}

/// A sonar run in progress, one tick at a time ([`run_sonar_with`] ticks it to the end).
pub struct SonarSim<'a> {
    scenario: &'a Scenario,
    opts: &'a RunOptions,
    so: &'a SonarOptions,
    names: Vec<String>,
    rng_sensors: ChaCha8Rng,
    motor: MotorModule,
    suite: SensorSuite,
    stamp: Stamp,
    hub: Hub,
    main: MainControl<'a>,
    steps: Vec<Step>,
    sensed: Vec<SensedStep>,
    escapes: Vec<Escape>,
    events: Vec<crate::sensing::sensors::SensorEvent>,
    main_inbox: Vec<(f64, CanFrame)>,
    motor_inbox: Vec<(f64, CanFrame)>,
    max_time: f64,
    main_delay: f64,
    worst_err: f64,
    k: u64,
    next_heartbeat: f64,
    outcome: Option<Outcome>,
}

impl<'a> SonarSim<'a> {
    /// The robot standing at the scenario's start, nothing sent yet.
    pub fn new(scenario: &'a Scenario, opts: &'a RunOptions, so: &'a SonarOptions) -> Self {
        let allowed: Vec<Configuration> = scenario.allowed().into_iter().cloned().collect();
        let mut rng_sensors = ChaCha8Rng::seed_from_u64(opts.seed);
        rng_sensors.set_stream(1);
        let mut rng_odo = ChaCha8Rng::seed_from_u64(opts.seed);
        rng_odo.set_stream(2);
        let start = Pose { pos: scenario.start, heading: scenario.start_heading };
        let odometer = Odometer::new(&so.sensors.noise, &mut rng_odo);
        let motor = MotorModule {
            drive: Drive::new(start, &allowed[0], &so.drive),
            clock: 0.0,
            odometer,
            rng: rng_odo,
            robot: scenario.robot.configurations.clone(),
            times: so.transform_times.clone(),
            heartbeat: 0,
        };
        let main = MainControl::new(scenario, opts, so);
        let names: Vec<String> = allowed.iter().map(|c| c.name.clone()).collect();
        let max_time = so.max_time.unwrap_or(4.0 * main.max_steps as f64 * scenario.params.dt).min(MAX_TIME_LIMIT);
        let step0 =
            Step { t: 0.0, x: start.pos.x, y: start.pos.y, heading: start.heading, configuration: names[0].clone() };
        SonarSim {
            scenario,
            opts,
            so,
            names,
            rng_sensors,
            motor,
            suite: SensorSuite::new(so.sensors.clone()),
            stamp: Stamp::default(),
            hub: Hub { bus: SimBus::new(so.bus.clone()), log: so.log_frames.then(Vec::new), sent: 0 },
            main,
            steps: vec![step0],
            sensed: vec![SensedStep { estimate: [start.pos.x, start.pos.y, start.heading], sonar: vec![] }],
            escapes: Vec::new(),
            events: Vec::new(),
            main_inbox: Vec::new(),
            motor_inbox: Vec::new(),
            max_time,
            main_delay: 0.002_f64.min(0.25 * so.tick),
            worst_err: 0.0,
            k: 0,
            next_heartbeat: 0.0,
            outcome: None,
        }
    }

    /// The simulated time of the next tick, seconds.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.so.tick
    }

    /// The true pose.
    pub fn true_pose(&self) -> Pose {
        self.motor.drive.state.pose
    }

    /// The main control module.
    pub fn main(&self) -> &MainControl<'a> {
        &self.main
    }

    /// The main control module, to query what needs scratch space.
    pub fn main_mut(&mut self) -> &mut MainControl<'a> {
        &mut self.main
    }

    /// [`MainControl::planner_input`] now.
    pub fn planner_input(&mut self) -> (PlannerParams, Pose, usize, Vec<(u64, Vec2, Vec2)>) {
        let t = self.time();
        self.main.planner_input(t)
    }

    fn step_at(&self, t: f64, p: Pose, c: usize) -> Step {
        Step { t, x: p.pos.x, y: p.pos.y, heading: p.heading, configuration: self.names[c].clone() }
    }

    fn route(&mut self, until: f64) {
        while let Some((td, f)) = self.hub.bus.receive_timed(until) {
            if to_motor(f.id) {
                self.motor_inbox.push((td, f));
            } else {
                self.main_inbox.push((td, f));
            }
        }
    }

    /// One tick (see the module docs); the outcome once the run has ended.
    pub fn tick(&mut self) -> Option<Outcome> {
        if self.outcome.is_some() {
            return self.outcome;
        }
        let t = self.time();
        self.motor_module(t);
        self.sensor_modules(t);
        self.heartbeats(t);
        // the main control module, its delay after the others
        let tm = t + self.main_delay;
        self.route(tm);
        self.motor.advance(tm);
        let sends = self.main.tick(tm, &self.main_inbox);
        self.main_inbox.clear();
        for m in &sends {
            self.hub.send(tm, m);
        }
        self.record_pose(tm);
        self.take_main_events();
        self.k += 1;
        self.outcome = match self.main.outcome() {
            Some(o) => Some(o),
            None if t > self.max_time => Some(Outcome::Timeout),
            None => None,
        };
        self.outcome
    }

    /// The motor module at time `t`: the commands at their delivery times, then the drive
    /// to `t`, and its reports onto the bus.
    fn motor_module(&mut self, t: f64) {
        self.route(t);
        for (td, f) in std::mem::take(&mut self.motor_inbox) {
            self.motor.advance(td);
            if let Ok(m) = decode(&f) {
                self.motor.handle(m);
            }
        }
        self.motor.advance(t);
        for m in self.motor.report() {
            self.hub.send(t, &m);
        }
    }

    /// The sensor modules at time `t`, at the true pose: the readings due onto the bus (the
    /// sonar rays into the record too, when asked).
    fn sensor_modules(&mut self, t: f64) {
        let so = self.so;
        let truth = self.motor.drive.state.pose;
        let cfg_now = sensing_body(self.motor.drive.configuration(), so);
        self.events.clear();
        self.suite.poll(
            t,
            &self.scenario.world,
            &mut self.stamp,
            truth,
            &cfg_now,
            &mut self.rng_sensors,
            &mut self.events,
        );
        for e in &self.events {
            let m = match e.reading {
                Reading::Sonar { sensor, range } => {
                    if so.record_sensors {
                        let (apex, dir) = sonar_mounts(&cfg_now, &so.sensors.sonar)[sensor].in_world(truth);
                        self.sensed.last_mut().unwrap().sonar.push(SonarRay {
                            t: e.time,
                            sensor: sensor as u8,
                            x: apex.x,
                            y: apex.y,
                            heading: dir.angle(),
                            range,
                        });
                    }
                    Message::sonar(sensor as u8, range)
                }
                Reading::Compass { heading } => Message::compass(heading),
                Reading::Gps { pos } => Message::gps(pos),
                Reading::Inclinometer { pitch, roll } => Message::inclination(pitch, roll),
            };
            self.hub.send(t, &m);
        }
    }

    /// The other modules' heartbeats, once a second.
    fn heartbeats(&mut self, t: f64) {
        if t >= self.next_heartbeat {
            for n in [node::MOTOR, node::SONAR, node::NAV] {
                self.hub.send(t, &Message::Heartbeat { node: n, counter: self.motor.heartbeat, state: 0 });
            }
            self.motor.heartbeat = self.motor.heartbeat.wrapping_add(1);
            self.next_heartbeat += 1.0;
        }
    }

    /// The record at time `tm`: the true pose whenever it or the configuration changed, so
    /// the auditor sees every turn and drive the body made (with the main module's
    /// estimate beside it).
    fn record_pose(&mut self, tm: f64) {
        let truth = self.motor.drive.state.pose;
        let config = self.main.config();
        let last = self.steps.last().unwrap();
        if last.pos().dist(truth.pos) > 1e-9
            || (last.heading - truth.heading).abs() > 1e-9
            || last.configuration != self.names[config]
        {
            let st = self.step_at(tm, truth, config);
            self.steps.push(st);
            let e = self.main.estimate();
            self.sensed.push(SensedStep { estimate: [e.pos.x, e.pos.y, e.heading], sonar: vec![] });
        }
    }

    /// What the main module did this tick: the worst estimate error where it planned or
    /// transformed, and its escapes (at the record's last step).
    fn take_main_events(&mut self) {
        let truth = self.motor.drive.state.pose;
        for ev in self.main.take_events() {
            match ev {
                MainEvent::Planned { estimate, .. } | MainEvent::Transformed { estimate, .. } => {
                    self.worst_err = self.worst_err.max(estimate.pos.dist(truth.pos));
                }
                MainEvent::Escaped(mut e) => {
                    e.step = self.steps.len() - 1;
                    self.escapes.push(e);
                }
            }
        }
    }

    /// The record of the run so far (ended as timed out if it has not ended) and its bus
    /// statistics.
    pub fn finish(mut self) -> SonarRun {
        let outcome = self.outcome.unwrap_or(Outcome::Timeout);
        let end_t = self.motor.clock;
        let truth = self.motor.drive.state.pose;
        let last = self.steps.last().unwrap();
        if last.pos().dist(truth.pos) > 1e-12 || (last.heading - truth.heading).abs() > 1e-12 {
            let st = self.step_at(end_t.max(last.t), truth, self.main.config());
            self.steps.push(st);
            let e = self.main.estimate();
            self.sensed.push(SensedStep { estimate: [e.pos.x, e.pos.y, e.heading], sonar: vec![] });
        }
        let (scenario, opts, so) = (self.scenario, self.opts, self.so);
        let mut record = RunRecord::from_steps(
            &scenario.name,
            &opts.planner,
            scenario.configurations.clone(),
            opts.seed,
            outcome,
            self.steps,
            self.escapes,
        );
        record.perception = Some("sonar".into());
        if so.record_sensors {
            record.sensing = Some(Sensing { noise: noise_name(&so.sensors.noise).into(), steps: self.sensed });
        }
        let stats = self.hub.bus.stats();
        let offset = self.main.estimate().pos - self.main.local.pos;
        let final_memory = self.main.memory().hits(end_t).into_iter().map(|p| p + offset).collect();
        let activity = self.main.activity().map(|k| k as f64 * so.tick);
        SonarRun {
            final_memory,
            activity,
            record,
            frames: self.hub.log.unwrap_or_default(),
            frame_count: self.hub.sent,
            bus_load: if end_t > 0.0 { stats.busy_time / end_t } else { 0.0 },
            plans: self.main.plans(),
            sim_time: end_t,
            worst_estimate_error: self.worst_err,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_presets_are_named_and_the_rangers_sit_on_the_disc() {
        assert_eq!(noise_name(&SensorNoise::ideal()), "ideal");
        assert_eq!(noise_name(&SensorNoise::realistic()), "realistic");
        let mut noise = SensorNoise::realistic();
        noise.sonar_dropout += 0.01;
        assert_eq!(noise_name(&noise), "custom");
        // L is long and narrow: on its collision disc the rangers stand half_width from the
        // centre, on its body as they are
        let l = Configuration::new("L", 0.18, 0.80, 0.4);
        let on_disc = sensing_body(&l, &SonarOptions { mounts_on_disc: true, ..SonarOptions::default() });
        assert_eq!((on_disc.half_length, on_disc.half_width, on_disc.speed), (0.18, 0.18, 0.4));
        let on_body = sensing_body(&l, &SonarOptions { mounts_on_disc: false, ..SonarOptions::default() });
        assert_eq!(on_body, l);
    }

    #[test]
    fn options_out_of_range_are_each_a_problem() {
        assert_eq!(SonarOptions::default().problems(), Vec::<String>::new());
        let bad = SonarOptions { tick: 0.0, gap_allowance: 0.6, field: Some(f64::NAN), ..SonarOptions::default() };
        let problems = bad.problems();
        for key in ["tick", "gap_allowance", "field"] {
            assert!(problems.iter().any(|m| m.starts_with(key)), "no problem with {key}: {problems:?}");
        }
        assert_eq!(problems.len(), 3, "{problems:?}");
    }
}
