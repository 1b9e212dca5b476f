//! The sonar run's options ([`SonarOptions`] and their TOML), the perception modes, their limits.

use super::heuristics::SonarHeuristics;
use crate::perception::MemoryParams;
use crate::planning::route::RouteMode;
use crate::run::oracle::RunOptions;
use crate::scenario::Scenario;
use crate::sensing::can::BusParams;
use crate::sensing::drive::{DriveParams, TransformTimes};
use crate::sensing::sensors::{EstimatorParams, SensorNoise, SensorParams};
use crate::world::robot::Configuration;
use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::run_sonar;
#[cfg(doc)]
use crate::baselines::body_reference::BodyReferenceOptions;
#[cfg(doc)]
use crate::{perception::SonarMemory, planning::planner::Planner};

/// The longest simulated time [`SonarOptions::max_time`] may ask for, seconds (ten hours;
/// a robot that cannot move simulates that in about 6 s).
pub const MAX_TIME_LIMIT: f64 = 36_000.0;

/// The most cells a sonar memory may have (32 bytes each: 1 GiB; an arena of about 390 m
/// square with the default 0.07 m cells). [`SonarOptions::problems_on`] refuses more.
pub const MAX_MEMORY_CELLS: usize = 1 << 25;

/// The sonar memory covers the arena's bounds and this many metres around them (the local
/// frame drifts from the world's).
pub(super) const MEMORY_MARGIN: f64 = 4.0;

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
    /// The main module's control heuristics (the `[heuristics]` table): its margins beside
    /// the memory's blur, when it changes configuration, looks, scans and probes. Default
    /// [`SonarHeuristics::default`].
    pub heuristics: SonarHeuristics,
    /// Simulation tick, seconds (the rangers' slot), 0.001 to 0.5. Default 0.05.
    pub tick: f64,
    /// The planner's `safety_margin` is raised to at least this, metres. Default 0.09
    /// (with the memory's 0.07 m cells; 0.08 with 0.1 m cells: see [`MemoryParams::cell`]).
    pub safety_margin: f64,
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
    /// keeps it, the route keeps down to [`SonarHeuristics::recovery_margin`] for a while.
    /// Default 0.12 (with 0.09, as the field step's `safety_margin`, more runs touched;
    /// see docs/experiments.md, "Sonar mode on the body route").
    pub route_margin: f64,
    /// The extra cost of a metre the body route drives in a body, as a fraction, for each
    /// allowed body wider than it ([`crate::planning::route::RouteParams::narrow_cost`],
    /// instead of the scenario's): the route keeps the widest body that fits unless a
    /// narrower one saves more than this. A long narrow body is where the sonar robot
    /// touches: its ends carry the heading's error and sweep, turning, space its rangers
    /// do not face. Default 0.1 (a metre in the narrowest of three costs 1.2).
    pub route_narrow_cost: f64,
    /// The clearance beyond `route_margin` the body route keeps where it has room,
    /// metres: a metre driven closer than that to what the memory holds costs
    /// `route_room_cost` more ([`BodyReferenceOptions::room`]), so the path hugs an
    /// obstacle only where going round costs more. The memory is off the truth by some
    /// centimetres at faces seen edge-on, and a shortest path that hugs at the margin
    /// touches wherever it is off by more. Default 0 (off: with 0.2, fewer runs touched,
    /// by less on seeds it was not chosen on, runs with one body were longer, and one run
    /// changed between two bodies standing until its time ran out; see
    /// docs/experiments.md, "Sonar mode on the body route").
    pub route_room: f64,
    /// See `route_room`: the extra cost of a metre driven without that room, as a
    /// fraction. Default 0.5.
    pub route_room_cost: f64,
    /// The body route's horizon, metres ([`crate::planning::route::RouteParams::horizon`]:
    /// the bodies' path is searched this far out, the disc's way beyond); 0 searches the
    /// whole way at every plan. Default 0 (the oracle mode's default horizon has not been
    /// measured on the sonar memory, whose segments move from plan to plan).
    pub route_horizon: f64,
    /// The body route plans again when the memory blocks its path within this distance
    /// ahead along it, metres ([`crate::planning::route::RouteParams::replan_ahead`]).
    /// Default 2.0 (nearly everything near the path is new at every plan on the sonar
    /// memory).
    pub route_replan_ahead: f64,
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
            heuristics: SonarHeuristics::default(),
            tick: 0.05,
            safety_margin: 0.09,
            field: Some(10.0),
            mounts_on_disc: true,
            max_time: None,
            no_echo_free: true,
            bodies: false,
            body_route: false,
            route_margin: 0.12,
            route_narrow_cost: 0.1,
            route_room: 0.0,
            route_room_cost: 0.5,
            route_horizon: 0.0,
            route_replan_ahead: 2.0,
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
        out.extend(self.heuristics.problems());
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
                ("route_narrow_cost", self.route_narrow_cost),
                ("route_room", self.route_room),
                ("route_room_cost", self.route_room_cost),
                ("route_horizon", self.route_horizon),
            ],
        );
        if !(self.route_replan_ahead.is_finite() && self.route_replan_ahead > 0.0 && self.route_replan_ahead <= 100.0) {
            out.push(format!("route_replan_ahead must be in (0, 100] m, got {}", self.route_replan_ahead));
        }
        crate::validate::require_at_most(
            &mut out,
            "",
            &[
                ("safety_margin", self.safety_margin, 1.0, " m"),
                ("route_margin", self.route_margin, 1.0, " m"),
                ("route_narrow_cost", self.route_narrow_cost, 10.0, ""),
                ("route_room", self.route_room, 1.0, " m"),
                ("route_room_cost", self.route_room_cost, 10.0, ""),
                ("route_horizon", self.route_horizon, 100.0, " m"),
            ],
        );
        // the square the robot plans in: a field of 0 or NaN let the robot plan on nothing
        // and drive into walls
        if let Some(f) = self.field {
            if !(f.is_finite() && (2.0..=100.0).contains(&f)) {
                out.push(format!("field must be in [2, 100] m, got {f}"));
            }
        }
        out
    }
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
        let heuristics = SonarHeuristics { gap_allowance: 0.6, ..SonarHeuristics::default() };
        let bad = SonarOptions { tick: 0.0, heuristics, field: Some(f64::NAN), ..SonarOptions::default() };
        let problems = bad.problems();
        for key in ["tick", "heuristics.gap_allowance", "field"] {
            assert!(problems.iter().any(|m| m.starts_with(key)), "no problem with {key}: {problems:?}");
        }
        assert_eq!(problems.len(), 3, "{problems:?}");
    }

    #[test]
    fn the_heuristics_are_their_own_table() {
        let so = SonarOptions::from_toml("tick = 0.05\n[heuristics]\nprobe_range = 1.0\n", "h.toml").unwrap();
        assert_eq!(so.heuristics.probe_range, Some(1.0));
        assert_eq!(so.heuristics.look_time, SonarHeuristics::default().look_time);
        let err = SonarOptions::from_toml("probe_range = 1.0\n", "h.toml").unwrap_err();
        assert!(err.to_string().starts_with("h.toml:1: unknown field `probe_range`"), "{err}");
        let err = SonarOptions::from_toml("[heuristics]\n\ngap_allowance = 0.7\n", "h.toml").unwrap_err();
        assert!(err.to_string().starts_with("h.toml:3: heuristics.gap_allowance must be at most"), "{err}");
    }
}
