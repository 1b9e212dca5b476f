//! The sonar run's options ([`SonarOptions`] and their TOML), the perception modes, their limits.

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
        let bad = SonarOptions { tick: 0.0, gap_allowance: 0.6, field: Some(f64::NAN), ..SonarOptions::default() };
        let problems = bad.problems();
        for key in ["tick", "gap_allowance", "field"] {
            assert!(problems.iter().any(|m| m.starts_with(key)), "no problem with {key}: {problems:?}");
        }
        assert_eq!(problems.len(), 3, "{problems:?}");
    }
}
