//! The motor control module (node 1): the tracked drive, its odometer, the configuration mechanism.

use crate::sensing::can::Message;
use crate::sensing::drive::{Drive, TransformTimes};
use crate::sensing::sensors::Odometer;
use crate::world::robot::Configuration;
use rand_chacha::ChaCha8Rng;

/// The motor control module: the drive, the odometer and the configuration mechanism.
pub(super) struct MotorModule {
    pub(super) drive: Drive,
    pub(super) clock: f64,
    pub(super) odometer: Odometer,
    pub(super) rng: ChaCha8Rng,
    pub(super) robot: Vec<Configuration>,
    pub(super) times: TransformTimes,
    pub(super) heartbeat: u8,
}

impl MotorModule {
    pub(super) fn advance(&mut self, t: f64) {
        if t > self.clock {
            self.drive.step(t - self.clock);
            self.clock = t;
        }
    }

    pub(super) fn handle(&mut self, msg: Message) {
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

    pub(super) fn report(&mut self) -> [Message; 2] {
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
