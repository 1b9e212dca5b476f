//! The simulation harness: the nodes on the simulated bus, the true robot and its sensors.

use super::main_control::{MainControl, MainEvent, ACTIVITIES};
use super::motor::MotorModule;
use super::options::{noise_name, sensing_body, SonarOptions, MAX_TIME_LIMIT};
use crate::geometry::{Pose, Vec2};
use crate::planning::params::PlannerParams;
use crate::record::{Escape, Outcome, RunRecord, SensedStep, Sensing, SonarRay, Step};
use crate::run::oracle::RunOptions;
use crate::scenario::Scenario;
use crate::sensing::can::{decode, encode, CanBus, CanFrame, Message, SimBus};
use crate::sensing::drive::Drive;
use crate::sensing::sensors::{sonar_mounts, Odometer, Reading, SensorNoise, SensorSuite};
use crate::world::robot::Configuration;
use crate::world::Stamp;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[cfg(doc)]
use super::ACTIVITY_NAMES;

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
        record.reason = self.main.reason().map(str::to_string);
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
