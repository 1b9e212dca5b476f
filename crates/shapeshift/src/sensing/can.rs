//! A simulated CAN 2.0A bus: 11-bit frames, the robot's message table with fixed-point encodings, arbitration and latency.
//!
//! The paper's controllers talk over CAN (controller 11 gathers the ultrasonic
//! controllers' data over it). This module gives the frame ([`CanFrame`]), the message
//! set ([`Message`], [`encode`], [`decode`]), the bus interface a hardware adapter would
//! implement ([`CanBus`]) and a simulated bus ([`SimBus`]).
//!
//! # Message table
//!
//! Lower identifiers win arbitration, so the table runs from the most urgent down: stop
//! and motor commands, then the feedback the control loop needs every period, then the
//! rangers (safety), then the slower absolute sensors, then heartbeats. All multi-byte
//! fields are **little-endian**; "bool" is one byte, 0 or 1 (anything else is rejected).
//! Identifiers 0x7F0 to 0x7FF, which the original Bosch CAN 2.0 specification forbids,
//! are not used.
//!
//! | id | message | bytes | payload | unit, scale |
//! |---|---|---|---|---|
//! | 0x010 | [`Message::EmergencyStop`] | 1 | `reason: u8` | code (0: operator) |
//! | 0x020 | [`Message::WheelSpeedCommand`] | 4 | `left: i16, right: i16` | mm/s, +-32.767 m/s |
//! | 0x030 | [`Message::ConfigurationCommand`] | 1 | `target: u8` | index into `Robot::configurations` |
//! | 0x080 | [`Message::WheelOdometry`] | 8 | `left: i32, right: i32` | mm, cumulative since power-up, wrapping |
//! | 0x090 | [`Message::ConfigurationStatus`] | 3 | `current: u8, target: u8, busy: bool` | indices as 0x030 |
//! | 0x100 + s | [`Message::SonarReading`] | 3 | `range: u16, valid: bool` | mm; ranger `s` = 0 to 255 (0 to 5 as in [`crate::sensing::sensors`]) |
//! | 0x200 | [`Message::CompassHeading`] | 2 | `heading: u16` | 0.01 degree, 0 to 35999, counter-clockwise from +x |
//! | 0x210 | [`Message::Inclination`] | 4 | `pitch: i16, roll: i16` | 0.01 degree, +-327.67 |
//! | 0x220 | [`Message::GpsFix`] | 8 | `x: i32, y: i32` | mm in the world frame, +-2147 km |
//! | 0x600 + n | [`Message::Heartbeat`] | 2 | `counter: u8, state: u8` | node `n` = 0 to 255; state 0 = ok |
//!
//! Each ranger and each node sends under its own identifier: on CAN two nodes must never
//! send the same identifier, or arbitration cannot separate them. A reading with
//! `valid = false` carries no echo (its range is 0). The compass heading uses the
//! project's angle convention (counter-clockwise from +x), not a bearing; receivers
//! reduce values of 36000 and above modulo 36000. Odometry counters wrap: take
//! differences with `wrapping_sub`.
//!
//! [`encode`] and [`decode`] convert exactly between [`Message`] and [`CanFrame`] (every
//! field value round-trips). The `Message::from_*`-style constructors ([`Message::sonar`],
//! [`Message::compass`], ...) convert from SI units, rounding to the nearest step and
//! saturating at the field's range (odometry wraps instead).
//!
//! # Timing
//!
//! A frame of `n` data bytes takes [`worst_case_bits`]`(n)` bit times: 47 + 8n bits of
//! frame (start of frame, identifier, control, data, CRC, delimiters, acknowledge, end of
//! frame, intermission) plus the worst-case stuff bits, `floor((34 + 8n - 1) / 4)`, over
//! the 34 + 8n bits that are stuffed: 55 bits for an empty frame, 135 for 8 bytes (135 us
//! at the default 1 Mbit/s). [`SimBus`] delivers a frame at the end of its transmission
//! plus [`BusParams::fixed_latency`] (controller buffers and interrupt handling, default
//! 0.1 ms). When the bus falls idle, the pending frame with the lowest identifier goes
//! next (ties, which real CAN forbids, go in sending order); a frame being transmitted is
//! never interrupted.

use crate::geometry::Vec2;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Why a frame or message was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CanError {
    /// The identifier does not fit in 11 bits.
    #[error("identifier {0:#x} is above 0x7FF (CAN 2.0A has 11-bit identifiers)")]
    BadId(u16),
    /// More than 8 data bytes.
    #[error("data length {0} is above 8")]
    BadLength(u8),
    /// No message of the table has this identifier.
    #[error("no message has identifier {0:#05x}")]
    UnknownId(u16),
    /// The data length does not match the message's.
    #[error("{name} (identifier {id:#05x}) has {expected} data bytes, the frame has {got}")]
    WrongLength {
        /// The message's name.
        name: &'static str,
        /// The frame's identifier.
        id: u16,
        /// The message's data length.
        expected: u8,
        /// The frame's data length.
        got: u8,
    },
    /// A bool byte other than 0 or 1.
    #[error("{name}: byte {index} must be 0 or 1, got {value}")]
    BadFlag {
        /// The message's name.
        name: &'static str,
        /// Which data byte.
        index: usize,
        /// Its value.
        value: u8,
    },
}

/// A CAN 2.0A data frame: an 11-bit identifier and up to 8 data bytes.
///
/// The fields are public so a hardware adapter can fill them in; [`CanFrame::validate`]
/// checks them, and [`CanFrame::new`], [`decode`] and [`CanBus::send`] reject invalid
/// frames. Bytes beyond `len` are not part of the frame ([`encode`] leaves them zero).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct CanFrame {
    /// Identifier, 0 to 0x7FF; lower wins arbitration.
    pub id: u16,
    /// Number of data bytes, 0 to 8.
    pub len: u8,
    /// The data bytes (the first `len` count).
    pub data: [u8; 8],
}

impl CanFrame {
    /// The largest 11-bit identifier.
    pub const MAX_ID: u16 = 0x7FF;

    /// A frame with identifier `id` and data `data` (at most 8 bytes).
    pub fn new(id: u16, data: &[u8]) -> Result<CanFrame, CanError> {
        if data.len() > 8 {
            return Err(CanError::BadLength(data.len().min(255) as u8));
        }
        let mut f = CanFrame { id, len: data.len() as u8, data: [0; 8] };
        f.data[..data.len()].copy_from_slice(data);
        f.validate()?;
        Ok(f)
    }

    /// Checks the identifier (at most 0x7FF) and the length (at most 8).
    pub fn validate(&self) -> Result<(), CanError> {
        if self.id > Self::MAX_ID {
            return Err(CanError::BadId(self.id));
        }
        if self.len > 8 {
            return Err(CanError::BadLength(self.len));
        }
        Ok(())
    }

    /// The data bytes in use (the first `len`, at most 8).
    pub fn payload(&self) -> &[u8] {
        &self.data[..(self.len as usize).min(8)]
    }
}

/// First identifier of the rangers' readings: ranger `s` sends `SONAR_BASE + s`.
pub const SONAR_BASE: u16 = 0x100;
/// First identifier of the heartbeats: node `n` sends `HEARTBEAT_BASE + n`.
pub const HEARTBEAT_BASE: u16 = 0x600;

/// The messages of the robot's bus (table in the module docs). Fields are the encoded
/// integers; the constructors below convert from SI units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Message {
    /// Stop the tracks now (id 0x010).
    EmergencyStop {
        /// Why (0: operator; other codes are the sending node's).
        reason: u8,
    },
    /// Track speed set-points for the motor modules (id 0x020).
    WheelSpeedCommand {
        /// Left track, mm/s.
        left_mm_s: i16,
        /// Right track, mm/s.
        right_mm_s: i16,
    },
    /// Change to a configuration (id 0x030).
    ConfigurationCommand {
        /// Index into the robot's configuration list.
        target: u8,
    },
    /// Cumulative track distances from the motor modules (id 0x080).
    WheelOdometry {
        /// Left track, mm, wrapping.
        left_mm: i32,
        /// Right track, mm, wrapping.
        right_mm: i32,
    },
    /// The configuration mechanism's state (id 0x090).
    ConfigurationStatus {
        /// Index of the configuration in effect.
        current: u8,
        /// Index of the configuration being changed to (equal to `current` when idle).
        target: u8,
        /// A change is under way (the robot stands still).
        busy: bool,
    },
    /// One ranger's reading (id 0x100 + sensor).
    SonarReading {
        /// Which ranger.
        sensor: u8,
        /// Range, mm (0 when not valid).
        range_mm: u16,
        /// An echo came back.
        valid: bool,
    },
    /// Compass heading (id 0x200).
    CompassHeading {
        /// Heading, 0.01 degree counter-clockwise from +x, 0 to 35999.
        centideg: u16,
    },
    /// Inclinometer (id 0x210).
    Inclination {
        /// Pitch, 0.01 degree, nose up positive.
        pitch_centideg: i16,
        /// Roll, 0.01 degree, right side down positive.
        roll_centideg: i16,
    },
    /// GPS fix in the world frame (id 0x220).
    GpsFix {
        /// x, mm.
        x_mm: i32,
        /// y, mm.
        y_mm: i32,
    },
    /// A node's periodic sign of life (id 0x600 + node).
    Heartbeat {
        /// The node's number.
        node: u8,
        /// Increments by one per heartbeat, wrapping.
        counter: u8,
        /// 0 when all is well, else the node's error code.
        state: u8,
    },
}

/// SI value times `scale`, rounded to nearest, saturated to the target's range
/// (float-to-integer casts saturate; NaN gives 0).
fn fixed_i16(x: f64, scale: f64) -> i16 {
    (x * scale).round() as i16
}

impl Message {
    /// The frame identifier.
    pub fn id(&self) -> u16 {
        match *self {
            Message::EmergencyStop { .. } => 0x010,
            Message::WheelSpeedCommand { .. } => 0x020,
            Message::ConfigurationCommand { .. } => 0x030,
            Message::WheelOdometry { .. } => 0x080,
            Message::ConfigurationStatus { .. } => 0x090,
            Message::SonarReading { sensor, .. } => SONAR_BASE + sensor as u16,
            Message::CompassHeading { .. } => 0x200,
            Message::Inclination { .. } => 0x210,
            Message::GpsFix { .. } => 0x220,
            Message::Heartbeat { node, .. } => HEARTBEAT_BASE + node as u16,
        }
    }

    /// The message's name, as in the table.
    pub fn name(&self) -> &'static str {
        match self {
            Message::EmergencyStop { .. } => "EmergencyStop",
            Message::WheelSpeedCommand { .. } => "WheelSpeedCommand",
            Message::ConfigurationCommand { .. } => "ConfigurationCommand",
            Message::WheelOdometry { .. } => "WheelOdometry",
            Message::ConfigurationStatus { .. } => "ConfigurationStatus",
            Message::SonarReading { .. } => "SonarReading",
            Message::CompassHeading { .. } => "CompassHeading",
            Message::Inclination { .. } => "Inclination",
            Message::GpsFix { .. } => "GpsFix",
            Message::Heartbeat { .. } => "Heartbeat",
        }
    }

    /// Track speed commands from m/s (1 mm/s steps, saturating at +-32.767 m/s).
    pub fn wheel_speed(left: f64, right: f64) -> Message {
        Message::WheelSpeedCommand { left_mm_s: fixed_i16(left, 1000.0), right_mm_s: fixed_i16(right, 1000.0) }
    }

    /// Odometry from cumulative track distances in metres (1 mm steps, wrapping at 2^32 mm).
    pub fn odometry(left: f64, right: f64) -> Message {
        let w = |m: f64| ((m * 1000.0).round() as i64) as i32;
        Message::WheelOdometry { left_mm: w(left), right_mm: w(right) }
    }

    /// A ranger's reading from metres (`None`: no echo); 1 mm steps, saturating at 65.535 m.
    pub fn sonar(sensor: u8, range: Option<f64>) -> Message {
        match range {
            Some(r) => Message::SonarReading { sensor, range_mm: (r * 1000.0).round() as u16, valid: true },
            None => Message::SonarReading { sensor, range_mm: 0, valid: false },
        }
    }

    /// A compass heading from radians (any value; reduced to 0 to 35999 centidegrees).
    pub fn compass(heading: f64) -> Message {
        let c = ((heading.to_degrees() * 100.0).round() as i64).rem_euclid(36000);
        Message::CompassHeading { centideg: c as u16 }
    }

    /// An inclination from radians (0.01 degree steps, saturating at +-327.67 degrees).
    pub fn inclination(pitch: f64, roll: f64) -> Message {
        Message::Inclination {
            pitch_centideg: fixed_i16(pitch.to_degrees(), 100.0),
            roll_centideg: fixed_i16(roll.to_degrees(), 100.0),
        }
    }

    /// A GPS fix from metres (1 mm steps, saturating at +-2147 km).
    pub fn gps(pos: Vec2) -> Message {
        Message::GpsFix { x_mm: (pos.x * 1000.0).round() as i32, y_mm: (pos.y * 1000.0).round() as i32 }
    }
}

/// The frame carrying `msg` (exact: [`decode`] gives `msg` back).
pub fn encode(msg: &Message) -> CanFrame {
    let mut d = [0u8; 8];
    let len: usize = match *msg {
        Message::EmergencyStop { reason } => {
            d[0] = reason;
            1
        }
        Message::WheelSpeedCommand { left_mm_s, right_mm_s } => {
            d[0..2].copy_from_slice(&left_mm_s.to_le_bytes());
            d[2..4].copy_from_slice(&right_mm_s.to_le_bytes());
            4
        }
        Message::ConfigurationCommand { target } => {
            d[0] = target;
            1
        }
        Message::WheelOdometry { left_mm, right_mm } => {
            d[0..4].copy_from_slice(&left_mm.to_le_bytes());
            d[4..8].copy_from_slice(&right_mm.to_le_bytes());
            8
        }
        Message::ConfigurationStatus { current, target, busy } => {
            d[0] = current;
            d[1] = target;
            d[2] = busy as u8;
            3
        }
        Message::SonarReading { range_mm, valid, .. } => {
            d[0..2].copy_from_slice(&range_mm.to_le_bytes());
            d[2] = valid as u8;
            3
        }
        Message::CompassHeading { centideg } => {
            d[0..2].copy_from_slice(&centideg.to_le_bytes());
            2
        }
        Message::Inclination { pitch_centideg, roll_centideg } => {
            d[0..2].copy_from_slice(&pitch_centideg.to_le_bytes());
            d[2..4].copy_from_slice(&roll_centideg.to_le_bytes());
            4
        }
        Message::GpsFix { x_mm, y_mm } => {
            d[0..4].copy_from_slice(&x_mm.to_le_bytes());
            d[4..8].copy_from_slice(&y_mm.to_le_bytes());
            8
        }
        Message::Heartbeat { counter, state, .. } => {
            d[0] = counter;
            d[1] = state;
            2
        }
    };
    CanFrame { id: msg.id(), len: len as u8, data: d }
}

/// The message a frame carries: the frame must be valid, its identifier in the table and
/// its length the message's.
pub fn decode(frame: &CanFrame) -> Result<Message, CanError> {
    frame.validate()?;
    let id = frame.id;
    let (name, expected): (&'static str, u8) = match id {
        0x010 => ("EmergencyStop", 1),
        0x020 => ("WheelSpeedCommand", 4),
        0x030 => ("ConfigurationCommand", 1),
        0x080 => ("WheelOdometry", 8),
        0x090 => ("ConfigurationStatus", 3),
        0x100..=0x1FF => ("SonarReading", 3),
        0x200 => ("CompassHeading", 2),
        0x210 => ("Inclination", 4),
        0x220 => ("GpsFix", 8),
        0x600..=0x6FF => ("Heartbeat", 2),
        _ => return Err(CanError::UnknownId(id)),
    };
    if frame.len != expected {
        return Err(CanError::WrongLength { name, id, expected, got: frame.len });
    }
    let d = &frame.data;
    let i16_at = |i: usize| i16::from_le_bytes([d[i], d[i + 1]]);
    let u16_at = |i: usize| u16::from_le_bytes([d[i], d[i + 1]]);
    let i32_at = |i: usize| i32::from_le_bytes([d[i], d[i + 1], d[i + 2], d[i + 3]]);
    let flag = |i: usize| match d[i] {
        0 => Ok(false),
        1 => Ok(true),
        value => Err(CanError::BadFlag { name, index: i, value }),
    };
    Ok(match id {
        0x010 => Message::EmergencyStop { reason: d[0] },
        0x020 => Message::WheelSpeedCommand { left_mm_s: i16_at(0), right_mm_s: i16_at(2) },
        0x030 => Message::ConfigurationCommand { target: d[0] },
        0x080 => Message::WheelOdometry { left_mm: i32_at(0), right_mm: i32_at(4) },
        0x090 => Message::ConfigurationStatus { current: d[0], target: d[1], busy: flag(2)? },
        0x100..=0x1FF => {
            Message::SonarReading { sensor: (id - SONAR_BASE) as u8, range_mm: u16_at(0), valid: flag(2)? }
        }
        0x200 => Message::CompassHeading { centideg: u16_at(0) },
        0x210 => Message::Inclination { pitch_centideg: i16_at(0), roll_centideg: i16_at(2) },
        0x220 => Message::GpsFix { x_mm: i32_at(0), y_mm: i32_at(4) },
        _ => Message::Heartbeat { node: (id - HEARTBEAT_BASE) as u8, counter: d[0], state: d[1] },
    })
}

/// Worst-case length on the wire of a CAN 2.0A data frame with `len` data bytes, bits,
/// including stuff bits and the 3-bit intermission (see the module docs).
pub fn worst_case_bits(len: u8) -> u32 {
    let n = len.min(8) as u32;
    let stuffed = 34 + 8 * n;
    stuffed + 13 + (stuffed - 1) / 4
}

/// A CAN bus as one node sees it: what the simulation and a hardware adapter both provide.
/// Times are seconds on the caller's clock and must not go backwards between calls.
pub trait CanBus {
    /// Queues `frame` for sending at time `now`; rejects an invalid frame (a hardware
    /// adapter would also report a full transmit buffer or bus-off here).
    fn send(&mut self, now: f64, frame: CanFrame) -> Result<(), CanError>;
    /// The next frame delivered by time `now`, oldest first; `None` when there is none yet.
    fn receive(&mut self, now: f64) -> Option<CanFrame>;
}

/// The simulated bus's timing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BusParams {
    /// Bit rate, bits per second, from [`MIN_BITRATE`] to 1e6. Default 1e6 (1 Mbit/s, CAN's
    /// highest classical rate).
    pub bitrate: f64,
    /// Delay added to every frame after its transmission ends, seconds: controller
    /// buffering and interrupt handling. Default 1e-4.
    pub fixed_latency: f64,
}

impl Default for BusParams {
    fn default() -> Self {
        BusParams { bitrate: 1e6, fixed_latency: 1e-4 }
    }
}

/// The slowest bus [`BusParams::problems`] accepts, bits per second.
pub const MIN_BITRATE: f64 = 20_000.0;

impl BusParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        // below about 12 kbit/s the modules' traffic (1.2 % of 1 Mbit/s) fills the bus and the
        // queue grows without end; at 20 kbit/s it is 62 % busy
        if !(MIN_BITRATE..=1e6).contains(&self.bitrate) {
            out.push(format!("bus.bitrate must be in [{MIN_BITRATE}, 1000000] bit/s, got {}", self.bitrate));
        }
        if !(self.fixed_latency.is_finite() && self.fixed_latency >= 0.0) {
            out.push(format!("bus.fixed_latency must be a non-negative finite number, got {}", self.fixed_latency));
        }
        out
    }
}

/// Counters of a [`SimBus`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BusStats {
    /// Frames transmitted so far.
    pub frames: u64,
    /// Time the bus spent transmitting, seconds (divide by elapsed time for the load).
    pub busy_time: f64,
}

#[derive(Clone, Copy, Debug)]
struct Pending {
    ready: f64,
    seq: u64,
    frame: CanFrame,
}

/// A simulated bus: every frame sent is delivered to the one receive queue (the bus as a
/// listener sees it, e.g. the main control module; route by identifier), after
/// arbitration, transmission and the fixed latency. Deterministic.
///
/// Transmissions are settled lazily, on [`CanBus::receive`]: every transmission that
/// starts at or before `now` is then final. A frame sent with a time earlier than the
/// latest `receive` is treated as sent at that time.
#[derive(Clone, Debug)]
pub struct SimBus {
    params: BusParams,
    pending: Vec<Pending>,
    delivered: VecDeque<(f64, CanFrame)>,
    free_at: f64,
    clock: f64,
    seq: u64,
    stats: BusStats,
}

impl SimBus {
    /// An idle bus at time 0.
    pub fn new(params: BusParams) -> Self {
        SimBus {
            params,
            pending: Vec::new(),
            delivered: VecDeque::new(),
            free_at: f64::NEG_INFINITY,
            clock: f64::NEG_INFINITY,
            seq: 0,
            stats: BusStats::default(),
        }
    }

    /// Worst-case transmission time of a frame of `len` data bytes, seconds.
    pub fn frame_time(&self, len: u8) -> f64 {
        worst_case_bits(len) as f64 / self.params.bitrate
    }

    /// Frames waiting for the bus (not yet transmitting).
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// The counters.
    pub fn stats(&self) -> BusStats {
        self.stats
    }

    /// Settles every transmission that starts at or before `now`.
    fn advance(&mut self, now: f64) {
        while !self.pending.is_empty() {
            let earliest = self.pending.iter().map(|p| p.ready).fold(f64::INFINITY, f64::min);
            let start = self.free_at.max(earliest);
            if start > now {
                break;
            }
            // arbitration among the frames waiting at the start of frame
            let mut win = usize::MAX;
            for (i, p) in self.pending.iter().enumerate() {
                if p.ready <= start {
                    let better = match self.pending.get(win) {
                        None => true,
                        Some(w) => (p.frame.id, p.seq) < (w.frame.id, w.seq),
                    };
                    if better {
                        win = i;
                    }
                }
            }
            let p = self.pending.swap_remove(win);
            let t = self.frame_time(p.frame.len);
            self.free_at = start + t;
            self.stats.frames += 1;
            self.stats.busy_time += t;
            self.delivered.push_back((self.free_at + self.params.fixed_latency, p.frame));
        }
        self.clock = self.clock.max(now);
    }

    /// Like [`CanBus::receive`], with the frame's delivery time.
    pub fn receive_timed(&mut self, now: f64) -> Option<(f64, CanFrame)> {
        self.advance(now);
        match self.delivered.front() {
            Some(&(t, _)) if t <= now => self.delivered.pop_front(),
            _ => None,
        }
    }
}

impl Default for SimBus {
    fn default() -> Self {
        SimBus::new(BusParams::default())
    }
}

impl CanBus for SimBus {
    fn send(&mut self, now: f64, frame: CanFrame) -> Result<(), CanError> {
        frame.validate()?;
        let ready = if now > self.clock { now } else { self.clock };
        self.pending.push(Pending { ready, seq: self.seq, frame });
        self.seq += 1;
        Ok(())
    }

    fn receive(&mut self, now: f64) -> Option<CanFrame> {
        self.receive_timed(now).map(|(_, f)| f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn any_message() -> impl Strategy<Value = Message> {
        prop_oneof![
            any::<u8>().prop_map(|reason| Message::EmergencyStop { reason }),
            (any::<i16>(), any::<i16>()).prop_map(|(l, r)| Message::WheelSpeedCommand { left_mm_s: l, right_mm_s: r }),
            any::<u8>().prop_map(|target| Message::ConfigurationCommand { target }),
            (any::<i32>(), any::<i32>()).prop_map(|(l, r)| Message::WheelOdometry { left_mm: l, right_mm: r }),
            (any::<u8>(), any::<u8>(), any::<bool>())
                .prop_map(|(current, target, busy)| { Message::ConfigurationStatus { current, target, busy } }),
            (any::<u8>(), any::<u16>(), any::<bool>())
                .prop_map(|(sensor, range_mm, valid)| { Message::SonarReading { sensor, range_mm, valid } }),
            any::<u16>().prop_map(|centideg| Message::CompassHeading { centideg }),
            (any::<i16>(), any::<i16>())
                .prop_map(|(p, r)| Message::Inclination { pitch_centideg: p, roll_centideg: r }),
            (any::<i32>(), any::<i32>()).prop_map(|(x, y)| Message::GpsFix { x_mm: x, y_mm: y }),
            (any::<u8>(), any::<u8>(), any::<u8>())
                .prop_map(|(node, counter, state)| { Message::Heartbeat { node, counter, state } }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        #[test]
        fn round_trip(m in any_message()) {
            let f = encode(&m);
            prop_assert!(f.validate().is_ok());
            prop_assert!(f.id < 0x7F0, "identifier {:#x} in the forbidden range", f.id);
            prop_assert_eq!(decode(&f), Ok(m));
            prop_assert_eq!(f.id, m.id());
            prop_assert!(f.data[f.len as usize..].iter().all(|&b| b == 0));
        }
    }

    #[test]
    fn extremes_round_trip() {
        let ms = [
            Message::EmergencyStop { reason: 0 },
            Message::EmergencyStop { reason: 255 },
            Message::WheelSpeedCommand { left_mm_s: i16::MIN, right_mm_s: i16::MAX },
            Message::ConfigurationCommand { target: 255 },
            Message::WheelOdometry { left_mm: i32::MIN, right_mm: i32::MAX },
            Message::ConfigurationStatus { current: 0, target: 255, busy: true },
            Message::SonarReading { sensor: 0, range_mm: 0, valid: false },
            Message::SonarReading { sensor: 255, range_mm: u16::MAX, valid: true },
            Message::CompassHeading { centideg: 35999 },
            Message::CompassHeading { centideg: u16::MAX },
            Message::Inclination { pitch_centideg: i16::MIN, roll_centideg: i16::MAX },
            Message::GpsFix { x_mm: i32::MIN, y_mm: i32::MAX },
            Message::Heartbeat { node: 0, counter: 0, state: 0 },
            Message::Heartbeat { node: 255, counter: 255, state: 255 },
        ];
        for m in ms {
            assert_eq!(decode(&encode(&m)), Ok(m), "{}", m.name());
        }
        assert_eq!(encode(&ms[7]).id, 0x1FF);
        assert_eq!(encode(&ms[13]).id, 0x6FF);
        // little-endian
        let f = encode(&Message::WheelSpeedCommand { left_mm_s: 0x0102, right_mm_s: -2 });
        assert_eq!(f.payload(), &[0x02, 0x01, 0xFE, 0xFF]);
    }

    #[test]
    fn priorities_put_commands_first() {
        let stop = Message::EmergencyStop { reason: 0 }.id();
        let speed = Message::wheel_speed(0.0, 0.0).id();
        let odo = Message::odometry(0.0, 0.0).id();
        let sonar = Message::sonar(0, None).id();
        let gps = Message::gps(Vec2::default()).id();
        let hb = Message::Heartbeat { node: 0, counter: 0, state: 0 }.id();
        assert!(stop < speed && speed < odo && odo < sonar && sonar < gps && gps < hb);
    }

    #[test]
    fn invalid_frames_are_rejected() {
        assert_eq!(CanFrame::new(0x800, &[]), Err(CanError::BadId(0x800)));
        assert_eq!(CanFrame::new(0x10, &[0; 9]), Err(CanError::BadLength(9)));
        let bad_len = CanFrame { id: 0x020, len: 9, data: [0; 8] };
        assert_eq!(decode(&bad_len), Err(CanError::BadLength(9)));
        let bad_id = CanFrame { id: 0xFFFF, len: 0, data: [0; 8] };
        assert_eq!(decode(&bad_id), Err(CanError::BadId(0xFFFF)));
        for id in [0x000, 0x011, 0x7FF, 0x300, 0x5FF] {
            assert_eq!(decode(&CanFrame::new(id, &[0]).unwrap()), Err(CanError::UnknownId(id)));
        }
        let short = CanFrame::new(0x020, &[1, 2, 3]).unwrap();
        assert!(matches!(decode(&short), Err(CanError::WrongLength { expected: 4, got: 3, .. })));
        let flag = CanFrame::new(0x103, &[0x10, 0x00, 2]).unwrap();
        assert_eq!(decode(&flag), Err(CanError::BadFlag { name: "SonarReading", index: 2, value: 2 }));
        let flag = CanFrame::new(0x090, &[0, 1, 7]).unwrap();
        assert!(matches!(decode(&flag), Err(CanError::BadFlag { index: 2, value: 7, .. })));
        let mut bus = SimBus::default();
        assert_eq!(bus.send(0.0, bad_id), Err(CanError::BadId(0xFFFF)));
        assert_eq!(bus.pending(), 0);
        // messages are readable
        assert!(CanError::BadId(0x800).to_string().contains("0x800"));
    }

    #[test]
    fn si_constructors_round_and_saturate() {
        assert_eq!(Message::sonar(3, Some(1.2346)), Message::SonarReading { sensor: 3, range_mm: 1235, valid: true });
        assert_eq!(Message::sonar(3, None), Message::SonarReading { sensor: 3, range_mm: 0, valid: false });
        assert_eq!(Message::sonar(3, Some(100.0)), Message::SonarReading { sensor: 3, range_mm: 65535, valid: true });
        assert_eq!(
            Message::wheel_speed(100.0, -100.0),
            Message::WheelSpeedCommand { left_mm_s: 32767, right_mm_s: -32768 }
        );
        assert_eq!(Message::wheel_speed(0.6004, -0.3), Message::WheelSpeedCommand { left_mm_s: 600, right_mm_s: -300 });
        assert_eq!(Message::compass(std::f64::consts::PI), Message::CompassHeading { centideg: 18000 });
        assert_eq!(Message::compass(-0.01), Message::CompassHeading { centideg: 35943 });
        assert_eq!(Message::compass(4.0 * std::f64::consts::PI), Message::CompassHeading { centideg: 0 });
        assert_eq!(
            Message::inclination(0.1f64.to_radians(), -0.05f64.to_radians()),
            Message::Inclination { pitch_centideg: 10, roll_centideg: -5 }
        );
        assert_eq!(Message::gps(Vec2::new(12.3456, -0.0004)), Message::GpsFix { x_mm: 12346, y_mm: 0 });
        // odometry wraps: differences stay right across the wrap
        let a = Message::odometry(2_147_483.0, 0.0);
        let b = Message::odometry(2_147_484.0, 0.0);
        match (a, b) {
            (Message::WheelOdometry { left_mm: x, .. }, Message::WheelOdometry { left_mm: y, .. }) => {
                assert!(y < x, "wrapped");
                assert_eq!(y.wrapping_sub(x), 1000);
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn frame_bits() {
        assert_eq!(worst_case_bits(0), 55);
        assert_eq!(worst_case_bits(8), 135);
        assert_eq!(worst_case_bits(3), 47 + 24 + 14);
        let bus = SimBus::default();
        assert_relative_eq!(bus.frame_time(8), 135e-6);
    }

    #[test]
    fn latency() {
        let mut bus = SimBus::default();
        let f = encode(&Message::gps(Vec2::new(1.0, 2.0))); // 8 bytes
        bus.send(1.0, f).unwrap();
        let due = 1.0 + 135e-6 + 1e-4;
        assert_eq!(bus.receive(due - 1e-7), None);
        let (t, g) = bus.receive_timed(due + 1e-12).unwrap();
        assert_relative_eq!(t, due, epsilon = 1e-12);
        assert_eq!(g, f);
        assert_eq!(bus.receive(2.0), None);
        // a slower bus takes proportionally longer
        let mut slow = SimBus::new(BusParams { bitrate: 125e3, fixed_latency: 0.0 });
        slow.send(0.0, f).unwrap();
        let (t, _) = slow.receive_timed(1.0).unwrap();
        assert_relative_eq!(t, 135.0 / 125e3, epsilon = 1e-12);
        assert_relative_eq!(slow.stats().busy_time, 135.0 / 125e3, epsilon = 1e-12);
        assert_eq!(slow.stats().frames, 1);
    }

    fn ids(bus: &mut SimBus, now: f64) -> Vec<u16> {
        std::iter::from_fn(|| bus.receive(now)).map(|f| f.id).collect()
    }

    #[test]
    fn arbitration_by_identifier() {
        let mut bus = SimBus::default();
        let frames = [
            encode(&Message::gps(Vec2::default())),
            encode(&Message::sonar(4, Some(1.0))),
            encode(&Message::Heartbeat { node: 2, counter: 0, state: 0 }),
            encode(&Message::wheel_speed(0.1, 0.1)),
            encode(&Message::sonar(1, None)),
        ];
        for f in frames {
            bus.send(0.0, f).unwrap();
        }
        assert_eq!(ids(&mut bus, 1.0), vec![0x020, 0x101, 0x104, 0x220, 0x602]);
        // back to back: each starts when the previous ends
        let mut bus = SimBus::new(BusParams { fixed_latency: 0.0, ..BusParams::default() });
        for f in frames {
            bus.send(0.0, f).unwrap();
        }
        let mut t_prev = 0.0;
        let mut lens = Vec::new();
        while let Some((t, f)) = bus.receive_timed(1.0) {
            lens.push(f.len);
            assert_relative_eq!(t - t_prev, bus.frame_time(f.len), epsilon = 1e-12);
            t_prev = t;
        }
        assert_eq!(lens.len(), 5);
    }

    #[test]
    fn a_frame_on_the_wire_is_not_preempted() {
        let mut bus = SimBus::new(BusParams { fixed_latency: 0.0, ..BusParams::default() });
        let low = encode(&Message::gps(Vec2::default())); // 0x220, 135 us
        let mid = encode(&Message::sonar(0, Some(1.0))); // 0x100
        let stop = encode(&Message::EmergencyStop { reason: 1 }); // 0x010
        bus.send(0.0, low).unwrap();
        assert_eq!(bus.receive(0.0), None); // settles: 0x220 starts at 0
        bus.send(10e-6, mid).unwrap();
        bus.send(20e-6, stop).unwrap();
        // the stop waits for 0x220 to finish, then beats the earlier-queued sonar frame
        assert_eq!(ids(&mut bus, 1.0), vec![0x220, 0x010, 0x100]);
        // equal identifiers (not allowed on a real bus) go in sending order
        let mut bus = SimBus::default();
        let a = CanFrame::new(0x100, &[1, 0, 1]).unwrap();
        let b = CanFrame::new(0x100, &[2, 0, 1]).unwrap();
        bus.send(0.0, a).unwrap();
        bus.send(0.0, b).unwrap();
        assert_eq!(bus.receive(1.0), Some(a));
        assert_eq!(bus.receive(1.0), Some(b));
    }

    #[test]
    fn late_sends_are_clamped_to_the_settled_time() {
        let mut bus = SimBus::new(BusParams { fixed_latency: 0.0, ..BusParams::default() });
        assert_eq!(bus.receive(5.0), None);
        let f = encode(&Message::EmergencyStop { reason: 0 });
        bus.send(1.0, f).unwrap();
        let (t, _) = bus.receive_timed(6.0).unwrap();
        assert_relative_eq!(t, 5.0 + bus.frame_time(1), epsilon = 1e-12);
        assert!(BusParams::default().problems().is_empty());
        assert_eq!(BusParams { bitrate: 0.0, ..BusParams::default() }.problems().len(), 1);
        assert_eq!(BusParams { bitrate: 10.0, ..BusParams::default() }.problems().len(), 1);
        assert_eq!(BusParams { bitrate: 2e6, ..BusParams::default() }.problems().len(), 1);
        assert!(BusParams { bitrate: 125e3, ..BusParams::default() }.problems().is_empty());
    }
}
