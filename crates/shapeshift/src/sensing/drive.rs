//! Tracked differential drive: track speed and acceleration limits, exact arc integration, segment tracking, reconfiguration timing.
//!
//! The motor control module's model. The robot runs on two tracks a track width apart;
//! the width is the configuration's full width `2 * half_width` and each track's speed is
//! limited to the configuration's `speed`. A robot on tracks turns in place by running the
//! tracks in opposite directions.
//!
//! * [`Drive`] holds the true [`DriveState`] (pose and track speeds), takes track speed
//!   commands ([`Drive::command`]) and advances time ([`Drive::step`]). Track speeds move
//!   towards the commands at most at [`DriveParams::accel_limit`]; the two tracks are
//!   ramped together (the one with the larger change at the limit, the other scaled so
//!   both arrive at once). While the speeds are constant the motion is a circular arc (or a
//!   straight line, or a turn in place) and is integrated in closed form
//!   ([`integrate_arc`]), whatever the step length. While they ramp, the step is cut into
//!   sub-steps of at most 1 ms, each an arc at the sub-step's mean speeds: the heading is
//!   still exact (it is the integral of a linear rate), the position is second order.
//! * [`track_to`] gives the track commands that follow a straight segment: turn in place
//!   to the segment heading, then drive along it, braking to stop at its end.
//! * [`TransformTimes`] gives how long each change of configuration takes; the drive
//!   brakes to a stop, stands still for that time, then takes the new configuration's
//!   track width and speed limit ([`Drive::request_configuration`]).
//!
//! Not modelled: track slip (the true motion is the ideal kinematic one; the odometer in
//! [`crate::sensing::sensors`] adds measurement error), motor torque limits beyond the
//! acceleration limit, terrain.

use crate::geometry::{wrap_angle, Pose, Vec2};
use crate::world::robot::Configuration;
use serde::{Deserialize, Serialize};

/// `sin(x) / x`, stable near zero.
#[inline]
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// The pose after moving for `dt` seconds at forward speed `v` (m/s) and turn rate
/// `omega` (rad/s), both constant: a circular arc of radius `v / omega`, a straight line
/// when `omega` is zero, a turn in place when `v` is zero. Exact (closed form) for any
/// `dt`; the chord is `v dt sin(omega dt / 2) / (omega dt / 2)` along the mean heading.
pub fn integrate_arc(pose: Pose, v: f64, omega: f64, dt: f64) -> Pose {
    let half = 0.5 * omega * dt;
    let chord = v * dt * sinc(half);
    let mid = pose.heading + half;
    Pose { pos: pose.pos + Vec2::from_angle(mid) * chord, heading: wrap_angle(pose.heading + omega * dt) }
}

/// Forward speed and turn rate `(v, omega)` of track speeds `left`, `right` (m/s) on a
/// track width `track_width` (m).
#[inline]
pub fn body_velocity(left: f64, right: f64, track_width: f64) -> (f64, f64) {
    (0.5 * (left + right), (right - left) / track_width)
}

/// The drive's coefficients (and the segment tracker's). The paper gives none: all
/// defaults are placeholders of plausible size for a tracked robot of about a metre.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DriveParams {
    /// Largest change of a track's speed, m/s^2 (both when speeding up and braking).
    /// Default 1.0: a track reaches 0.6 m/s in 0.6 s.
    pub accel_limit: f64,
    /// [`track_to`] turns in place while the heading is more than this off the segment's
    /// heading (four times this once driving forward, so small corrections do not stop
    /// the robot), degrees. Default 3.0.
    pub heading_tolerance_deg: f64,
    /// [`track_to`] reports arrival within this distance (along the segment) of its end,
    /// metres. Default 0.02.
    pub arrive_tolerance: f64,
    /// [`track_to`] steers back onto the segment's line aiming this far ahead, metres.
    /// Default 0.5.
    pub lookahead: f64,
    /// [`track_to`] turn rate per radian of heading error while driving, 1/s. Default 2.0.
    pub steer_gain: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        DriveParams {
            accel_limit: 1.0,
            heading_tolerance_deg: 3.0,
            arrive_tolerance: 0.02,
            lookahead: 0.5,
            steer_gain: 2.0,
        }
    }
}

impl DriveParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        crate::validate::require_positive(
            &mut out,
            "drive.",
            &[
                ("accel_limit", self.accel_limit),
                ("heading_tolerance_deg", self.heading_tolerance_deg),
                ("arrive_tolerance", self.arrive_tolerance),
                ("lookahead", self.lookahead),
                ("steer_gain", self.steer_gain),
            ],
        );
        if self.heading_tolerance_deg >= 45.0 {
            out.push(format!("drive.heading_tolerance_deg must be below 45, got {}", self.heading_tolerance_deg));
        }
        out
    }
}

/// The limits of the drive in one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveLimits {
    /// Distance between the tracks' centre lines, metres: `2 * half_width`.
    pub track_width: f64,
    /// Largest track speed, m/s: the configuration's `speed`.
    pub max_speed: f64,
    /// Largest track acceleration, m/s^2: [`DriveParams::accel_limit`].
    pub accel: f64,
}

impl DriveLimits {
    /// The limits of configuration `config`.
    pub fn new(config: &Configuration, params: &DriveParams) -> Self {
        DriveLimits { track_width: 2.0 * config.half_width, max_speed: config.speed, accel: params.accel_limit }
    }
    /// The fastest turn in place, rad/s: both tracks at `max_speed`, opposite ways.
    pub fn max_turn_rate(&self) -> f64 {
        2.0 * self.max_speed / self.track_width
    }
}

/// The drive's state: pose and the two track speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveState {
    /// Pose of the robot's centre.
    pub pose: Pose,
    /// Left track speed, m/s (positive forward).
    pub v_left: f64,
    /// Right track speed, m/s (positive forward).
    pub v_right: f64,
}

#[derive(Clone, Debug, PartialEq)]
struct Transform {
    target: Configuration,
    remaining: f64,
}

/// The longest sub-step while the track speeds ramp, seconds.
const RAMP_SUBSTEP: f64 = 1e-3;

/// A simulated tracked drive: the motor control module and the true motion of the robot.
#[derive(Clone, Debug)]
pub struct Drive {
    /// The true state.
    pub state: DriveState,
    params: DriveParams,
    config: Configuration,
    limits: DriveLimits,
    cmd: (f64, f64),
    odometry: (f64, f64),
    transform: Option<Transform>,
}

impl Drive {
    /// A drive standing at `pose` in configuration `config`.
    pub fn new(pose: Pose, config: &Configuration, params: &DriveParams) -> Self {
        Drive {
            state: DriveState { pose, v_left: 0.0, v_right: 0.0 },
            params: params.clone(),
            config: config.clone(),
            limits: DriveLimits::new(config, params),
            cmd: (0.0, 0.0),
            odometry: (0.0, 0.0),
            transform: None,
        }
    }

    /// The current configuration (the old one until a change completes).
    pub fn configuration(&self) -> &Configuration {
        &self.config
    }

    /// The limits of the current configuration.
    pub fn limits(&self) -> DriveLimits {
        self.limits
    }

    /// The commanded track speeds (after clamping), m/s.
    pub fn commanded(&self) -> (f64, f64) {
        self.cmd
    }

    /// Distance travelled by each track since the start, metres (signed: reversing
    /// subtracts). This is the truth; [`crate::sensing::sensors::Odometer`] measures it with error.
    pub fn odometry(&self) -> (f64, f64) {
        self.odometry
    }

    /// Sets the track speed commands, m/s, each clamped to the configuration's speed
    /// (non-finite values count as zero). Ignored while a change of configuration is
    /// under way: returns whether the command was taken.
    pub fn command(&mut self, left: f64, right: f64) -> bool {
        if self.transform.is_some() {
            return false;
        }
        let m = self.limits.max_speed;
        let clamp = |v: f64| if v.is_finite() { v.clamp(-m, m) } else { 0.0 };
        self.cmd = (clamp(left), clamp(right));
        true
    }

    /// Starts a change to configuration `target`, taking `times.duration(current,
    /// target)` seconds once the robot has braked to a stop; the commands are zeroed and
    /// further commands ignored until it completes, and then the drive takes the new track
    /// width and speed limit. Returns the standing time (zero, and nothing happens, when
    /// `target` is the current configuration or the one already being changed to).
    pub fn request_configuration(&mut self, target: &Configuration, times: &TransformTimes) -> f64 {
        if let Some(t) = &self.transform {
            if t.target.name == target.name {
                return t.remaining;
            }
        }
        if target.name == self.config.name && self.transform.is_none() {
            return 0.0;
        }
        let remaining = times.duration(&self.config.name, &target.name);
        self.cmd = (0.0, 0.0);
        self.transform = Some(Transform { target: target.clone(), remaining });
        remaining
    }

    /// While a change of configuration is under way: its target and the standing time
    /// still to go, seconds (the full duration while still braking).
    pub fn transforming(&self) -> Option<(&str, f64)> {
        self.transform.as_ref().map(|t| (t.target.name.as_str(), t.remaining))
    }

    /// Advances the simulation by `dt` seconds.
    pub fn step(&mut self, dt: f64) {
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        let mut rem = dt;
        while rem > 0.0 {
            let (tl, tr) = if self.transform.is_some() { (0.0, 0.0) } else { self.cmd };
            let s = &mut self.state;
            let (dl, dr) = (tl - s.v_left, tr - s.v_right);
            let dmax = dl.abs().max(dr.abs());
            if dmax == 0.0 {
                if let Some(t) = &mut self.transform {
                    // standing still (the speeds are exactly zero): count down
                    let h = rem.min(t.remaining);
                    t.remaining -= h;
                    rem -= h;
                    if t.remaining <= 0.0 {
                        let target = self.transform.take().expect("transform").target;
                        self.limits = DriveLimits::new(&target, &self.params);
                        self.config = target;
                        self.cmd = (0.0, 0.0);
                    }
                    continue;
                }
                let (v, w) = body_velocity(s.v_left, s.v_right, self.limits.track_width);
                s.pose = integrate_arc(s.pose, v, w, rem);
                self.odometry.0 += s.v_left * rem;
                self.odometry.1 += s.v_right * rem;
                rem = 0.0;
            } else {
                let t_ramp = dmax / self.limits.accel;
                // the last sub-step of the ramp lands on the commands exactly (a relative
                // 1e-9 of slack absorbs rounding in the accumulated speeds)
                let (h, nl, nr) = if rem.min(RAMP_SUBSTEP) >= t_ramp * (1.0 - 1e-9) {
                    (t_ramp.min(rem), tl, tr)
                } else {
                    let h = rem.min(RAMP_SUBSTEP);
                    let f = h / t_ramp;
                    (h, s.v_left + dl * f, s.v_right + dr * f)
                };
                let (ml, mr) = (0.5 * (s.v_left + nl), 0.5 * (s.v_right + nr));
                let (v, w) = body_velocity(ml, mr, self.limits.track_width);
                s.pose = integrate_arc(s.pose, v, w, h);
                self.odometry.0 += ml * h;
                self.odometry.1 += mr * h;
                s.v_left = nl;
                s.v_right = nr;
                rem -= h;
            }
        }
    }
}

/// What [`track_to`] is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackPhase {
    /// Turning in place towards the segment's heading.
    Turning,
    /// Driving along the segment.
    Driving,
    /// At (or past) the segment's end: the commands are zero.
    Arrived,
}

/// Track speed commands from [`track_to`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackCommand {
    /// Left track speed, m/s.
    pub left: f64,
    /// Right track speed, m/s.
    pub right: f64,
    /// What the commands do.
    pub phase: TrackPhase,
}

/// Track commands that follow the straight segment `from`-`to` from `state` (use the
/// pose *estimate* and the measured track speeds on the robot). Call it every control
/// period and pass the result to [`Drive::command`].
///
/// * Arrived (zero commands) once the robot is within `arrive_tolerance` of `to`
///   measured along the segment, or past it.
/// * Turning in place while the heading differs from the segment's by more than
///   `heading_tolerance_deg` (four times that if already driving forward), and until a
///   turn in place has slowed to under 0.02 m/s of track speed: the tracks
///   run at `±min(max_speed, sqrt(2 * 0.8 * accel * s))`, `s` the arc the tracks still
///   have to run, so the turn brakes to a stop on the heading without overshoot.
/// * Driving: forward speed `min(max_speed, sqrt(2 * 0.8 * accel * remaining))` (brakes
///   to stop at `to`; 0.8 leaves a fifth of the braking capacity for control lag), turn
///   rate `steer_gain` times the error to the heading that aims `lookahead` ahead on the
///   segment's line; both tracks scaled down together if one would exceed `max_speed`.
pub fn track_to(state: &DriveState, limits: &DriveLimits, params: &DriveParams, from: Vec2, to: Vec2) -> TrackCommand {
    let stop = TrackCommand { left: 0.0, right: 0.0, phase: TrackPhase::Arrived };
    let seg = to - from;
    let len = seg.norm();
    let p = state.pose.pos;
    // a degenerate segment: aim straight at `to`
    let u = if len > 1e-9 { seg * (1.0 / len) } else { (to - p).normalized() };
    if u.norm2() == 0.0 {
        return stop;
    }
    let remaining = (to - p).dot(u);
    if remaining <= params.arrive_tolerance {
        return stop;
    }
    let brake = 0.8 * limits.accel;
    let seg_heading = u.angle();
    let e_seg = wrap_angle(seg_heading - state.pose.heading);
    let moving = 0.5 * (state.v_left + state.v_right) > 0.01;
    // still spinning from a turn in place: finish braking the turn on the heading first,
    // or the remaining spin carries over into the drive as a heading error
    let spinning = !moving && 0.5 * (state.v_right - state.v_left).abs() > 0.02;
    let tol = params.heading_tolerance_deg.to_radians() * if moving { 4.0 } else { 1.0 };
    if e_seg.abs() > tol || spinning {
        let s = e_seg.abs() * 0.5 * limits.track_width;
        let w = limits.max_speed.min((2.0 * brake * s).sqrt()).copysign(e_seg);
        return TrackCommand { left: -w, right: w, phase: TrackPhase::Turning };
    }
    let cte = u.cross(p - from);
    let desired = seg_heading - (cte / params.lookahead).atan();
    let e = wrap_angle(desired - state.pose.heading);
    let v = limits.max_speed.min((2.0 * brake * remaining).sqrt());
    let dw = params.steer_gain * e * 0.5 * limits.track_width;
    let (mut l, mut r) = (v - dw, v + dw);
    let m = l.abs().max(r.abs());
    if m > limits.max_speed {
        let k = limits.max_speed / m;
        l *= k;
        r *= k;
    }
    TrackCommand { left: l, right: r, phase: TrackPhase::Driving }
}

/// Track commands that follow the segment `from`-`to` backing up: [`track_to`] for the
/// robot turned about (its rear leading), the tracks' roles swapped and reversed. A long
/// body backs out of where it cannot turn.
pub fn track_back(
    state: &DriveState,
    limits: &DriveLimits,
    params: &DriveParams,
    from: Vec2,
    to: Vec2,
) -> TrackCommand {
    let pose = Pose { pos: state.pose.pos, heading: wrap_angle(state.pose.heading + std::f64::consts::PI) };
    let turned = DriveState { pose, v_left: -state.v_right, v_right: -state.v_left };
    let c = track_to(&turned, limits, params, from, to);
    TrackCommand { left: -c.right, right: -c.left, phase: c.phase }
}

/// The command that turns the robot in place to `heading`: [`TrackPhase::Turning`] until
/// it faces it (within the heading tolerance) and has stopped spinning, then
/// [`TrackPhase::Arrived`] with zero speeds. Braked like the turns of [`track_to`].
pub fn turn_to(state: &DriveState, limits: &DriveLimits, params: &DriveParams, heading: f64) -> TrackCommand {
    let e = wrap_angle(heading - state.pose.heading);
    let spinning = 0.5 * (state.v_right - state.v_left).abs() > 0.02;
    if e.abs() <= params.heading_tolerance_deg.to_radians() && !spinning {
        return TrackCommand { left: 0.0, right: 0.0, phase: TrackPhase::Arrived };
    }
    let s = e.abs() * 0.5 * limits.track_width;
    let w = limits.max_speed.min((2.0 * 0.8 * limits.accel * s).sqrt()).copysign(e);
    TrackCommand { left: -w, right: w, phase: TrackPhase::Turning }
}

/// How long each change of configuration takes, seconds; the robot stands still
/// meanwhile. **Placeholders**: the paper gives no times. A change is symmetric (T to d
/// takes as long as d to T).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransformTimes {
    /// T to d and back, seconds. Default 3.0.
    pub t_d: f64,
    /// d to L and back, seconds. Default 3.0.
    pub d_l: f64,
    /// T to L and back, seconds. Default 5.0.
    pub t_l: f64,
    /// Any change to or from R, seconds. Default 4.0.
    pub with_r: f64,
    /// Any other pair (configurations with other names), seconds. Default 4.0.
    pub other: f64,
}

impl Default for TransformTimes {
    fn default() -> Self {
        TransformTimes { t_d: 3.0, d_l: 3.0, t_l: 5.0, with_r: 4.0, other: 4.0 }
    }
}

impl TransformTimes {
    /// The time to change from the configuration named `from` to the one named `to`
    /// (names as in [`crate::world::robot::Robot::default`]: `R`, `T`, `d`, `L`, case-sensitive);
    /// zero when they are the same.
    pub fn duration(&self, from: &str, to: &str) -> f64 {
        if from == to {
            return 0.0;
        }
        match (from, to) {
            ("T", "d") | ("d", "T") => self.t_d,
            ("d", "L") | ("L", "d") => self.d_l,
            ("T", "L") | ("L", "T") => self.t_l,
            _ if from == "R" || to == "R" => self.with_r,
            _ => self.other,
        }
    }

    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        crate::validate::require_non_negative(
            &mut out,
            "transform_times.",
            &[("t_d", self.t_d), ("d_l", self.d_l), ("t_l", self.t_l), ("with_r", self.with_r), ("other", self.other)],
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::robot::Robot;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn t_config() -> Configuration {
        Robot::default().get("T").unwrap().clone()
    }

    #[test]
    fn straight_line_from_rest_matches_ramp_then_cruise() {
        let c = t_config(); // speed 0.6, half-width 0.45
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::new(1.0, 2.0, 0.0), &c, &p);
        assert!(d.command(0.6, 0.6));
        let mut t = 0.0;
        for _ in 0..300 {
            d.step(0.01);
            t += 0.01;
        }
        // ramp 0.6 s covering v^2 / 2a = 0.18 m, then 0.6 m/s
        let want = 1.0 + 0.18 + 0.6 * (t - 0.6);
        assert_relative_eq!(d.state.pose.pos.x, want, epsilon = 1e-9);
        assert_eq!(d.state.pose.pos.y, 2.0);
        assert_eq!(d.state.pose.heading, 0.0);
        assert_eq!((d.state.v_left, d.state.v_right), (0.6, 0.6));
        let (ol, or) = d.odometry();
        assert_relative_eq!(ol, want - 1.0, epsilon = 1e-9);
        assert_relative_eq!(or, want - 1.0, epsilon = 1e-9);
        // commands are clamped to the configuration's speed
        d.command(5.0, -5.0);
        assert_eq!(d.commanded(), (0.6, -0.6));
    }

    #[test]
    fn turn_in_place_keeps_position_and_heading_is_exact() {
        let c = t_config();
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::new(3.0, -1.0, 0.5), &c, &p);
        d.command(-0.3, 0.3);
        d.step(2.0);
        assert_relative_eq!(d.state.pose.pos.x, 3.0, epsilon = 1e-12);
        assert_relative_eq!(d.state.pose.pos.y, -1.0, epsilon = 1e-12);
        // track ramp 0.3 s: track arc 0.045 m, then 0.3 m/s for 1.7 s; omega = track / (W/2)
        let track_arc = 0.045 + 0.3 * 1.7;
        let want = wrap_angle(0.5 + track_arc / 0.45);
        assert_relative_eq!(d.state.pose.heading, want, epsilon = 1e-12);
    }

    #[test]
    fn arc_matches_closed_form_circle_for_any_step() {
        let c = t_config(); // track width 0.9
        let p = DriveParams::default();
        let start = Pose::new(0.0, 0.0, 0.3);
        let (l, r) = (0.2, 0.5);
        let mk = || {
            let mut d = Drive::new(start, &c, &p);
            d.state.v_left = l;
            d.state.v_right = r;
            d.command(l, r);
            d
        };
        let (v, w) = body_velocity(l, r, 0.9);
        let radius = v / w;
        let t = 7.3;
        // centre to the left of the heading
        let centre = start.pos + Vec2::from_angle(start.heading).perp() * radius;
        let th = start.heading + w * t;
        let want = centre + Vec2::new(th.sin(), -th.cos()) * radius;
        let mut one = mk();
        one.step(t);
        let mut many = mk();
        for _ in 0..730 {
            many.step(0.01);
        }
        for d in [&one, &many] {
            assert_relative_eq!(d.state.pose.pos.x, want.x, epsilon = 1e-9);
            assert_relative_eq!(d.state.pose.pos.y, want.y, epsilon = 1e-9);
            assert_relative_eq!(d.state.pose.heading, wrap_angle(th), epsilon = 1e-9);
        }
        // straight and tiny-omega limits agree
        let a = integrate_arc(start, 1.0, 1e-12, 2.0);
        let b = integrate_arc(start, 1.0, 0.0, 2.0);
        // they differ by the true effect of the turn, about omega * dt * 2 m
        assert_relative_eq!(a.pos.x, b.pos.x, epsilon = 1e-11);
        assert_relative_eq!(a.pos.y, b.pos.y, epsilon = 1e-11);
    }

    #[test]
    fn ramp_is_synchronised_and_heading_exact() {
        // from rest to (0.2, 0.6): the right track changes most, both arrive at 0.6 s
        let c = t_config();
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::default(), &c, &p);
        d.command(0.2, 0.6);
        d.step(0.3);
        assert_relative_eq!(d.state.v_right, 0.3, epsilon = 1e-12);
        assert_relative_eq!(d.state.v_left, 0.1, epsilon = 1e-12);
        d.step(0.3);
        assert_eq!((d.state.v_left, d.state.v_right), (0.2, 0.6));
        // heading = integral of a linear omega: mean omega over the ramp times its length
        let w_end = (0.6 - 0.2) / 0.9;
        assert_relative_eq!(d.state.pose.heading, 0.5 * w_end * 0.6, epsilon = 1e-12);
    }

    proptest! {
        #[test]
        fn acceleration_and_speed_limits_hold(
            cmds in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64, 1usize..40), 1..20)) {
            let c = t_config();
            let p = DriveParams::default();
            let mut d = Drive::new(Pose::default(), &c, &p);
            let dt = 0.01;
            for (l, r, n) in cmds {
                d.command(l, r);
                for _ in 0..n {
                    let (l0, r0) = (d.state.v_left, d.state.v_right);
                    d.step(dt);
                    prop_assert!((d.state.v_left - l0).abs() <= p.accel_limit * dt + 1e-12);
                    prop_assert!((d.state.v_right - r0).abs() <= p.accel_limit * dt + 1e-12);
                    prop_assert!(d.state.v_left.abs() <= c.speed + 1e-12);
                    prop_assert!(d.state.v_right.abs() <= c.speed + 1e-12);
                }
            }
        }
    }

    /// Runs `track_to` at 50 Hz on the true state; returns the drive and the phases seen.
    fn follow(d: &mut Drive, p: &DriveParams, from: Vec2, to: Vec2) -> Vec<(TrackPhase, Pose)> {
        let mut seen = Vec::new();
        for _ in 0..5000 {
            let cmd = track_to(&d.state, &d.limits(), p, from, to);
            seen.push((cmd.phase, d.state.pose));
            d.command(cmd.left, cmd.right);
            d.step(0.02);
            if cmd.phase == TrackPhase::Arrived && d.state.v_left == 0.0 && d.state.v_right == 0.0 {
                break;
            }
        }
        seen
    }

    #[test]
    fn turn_to_turns_in_place_to_the_heading() {
        let c = t_config();
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::new(1.0, 2.0, 0.0), &c, &p);
        let lim = d.limits();
        let mut t = 0.0;
        loop {
            let cmd = turn_to(&d.state, &lim, &p, 2.0);
            if cmd.phase == TrackPhase::Arrived {
                break;
            }
            d.command(cmd.left, cmd.right);
            d.step(0.01);
            t += 0.01;
            assert!(t < 30.0, "never faced the heading");
        }
        let pose = d.state.pose;
        assert!(wrap_angle(pose.heading - 2.0).abs() <= p.heading_tolerance_deg.to_radians() + 1e-9);
        assert!(pose.pos.dist(Vec2::new(1.0, 2.0)) < 1e-6, "it moved: {:?}", pose.pos);
    }

    #[test]
    fn track_to_turns_in_place_then_drives_to_the_end() {
        let c = t_config();
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::new(0.0, 0.0, 0.0), &c, &p);
        let (from, to) = (Vec2::new(0.0, 0.0), Vec2::new(-2.0, 3.0));
        let seen = follow(&mut d, &p, from, to);
        assert_eq!(seen.first().unwrap().0, TrackPhase::Turning);
        // while turning the centre does not move
        for (ph, pose) in &seen {
            if *ph == TrackPhase::Turning {
                assert!(pose.pos.norm() < 1e-9, "moved while turning: {:?}", pose);
            }
        }
        assert!(seen.iter().any(|(ph, _)| *ph == TrackPhase::Driving));
        let end = d.state.pose.pos;
        assert!(end.dist(to) < 0.02, "ended at {:?}", end);
        // stayed near the segment's line all along
        let u = (to - from).normalized();
        let worst = seen.iter().map(|(_, pose)| u.cross(pose.pos - from).abs()).fold(0.0, f64::max);
        assert!(worst < 0.01, "strayed {worst} m from the line");
        assert_eq!((d.state.v_left, d.state.v_right), (0.0, 0.0));
    }

    #[test]
    fn track_back_backs_up_along_the_segment_without_turning_round() {
        let c = t_config();
        let p = DriveParams::default();
        // facing +x, backing up 1.5 m toward -x, a little off the axis
        let mut d = Drive::new(Pose::new(0.0, 0.0, 0.0), &c, &p);
        let (from, to) = (Vec2::new(0.0, 0.0), Vec2::new(-1.5, 0.1));
        let mut worst_turn = 0.0f64;
        for _ in 0..5000 {
            let cmd = track_back(&d.state, &d.limits(), &p, from, to);
            worst_turn = worst_turn.max(wrap_angle(d.state.pose.heading).abs());
            d.command(cmd.left, cmd.right);
            d.step(0.02);
            if cmd.phase == TrackPhase::Arrived && d.state.v_left == 0.0 && d.state.v_right == 0.0 {
                break;
            }
        }
        assert!(d.state.pose.pos.dist(to) < 0.02, "ended at {:?}", d.state.pose.pos);
        // it turned only by the segment's small angle, never round
        assert!(worst_turn < 0.1, "turned {worst_turn} rad");
    }

    #[test]
    fn track_to_corrects_an_offset_start() {
        let c = t_config();
        let p = DriveParams::default();
        let mut d = Drive::new(Pose::new(0.0, 0.3, 0.0), &c, &p);
        let (from, to) = (Vec2::new(0.0, 0.0), Vec2::new(6.0, 0.0));
        follow(&mut d, &p, from, to);
        assert!(d.state.pose.pos.dist(to) < 0.05, "ended at {:?}", d.state.pose.pos);
    }

    #[test]
    fn reconfiguration_brakes_stands_still_and_switches() {
        let robot = Robot::default();
        let (t, l) = (robot.get("T").unwrap(), robot.get("L").unwrap());
        let p = DriveParams::default();
        let times = TransformTimes::default();
        let mut d = Drive::new(Pose::default(), t, &p);
        d.command(0.6, 0.6);
        d.step(1.0);
        assert_eq!(d.request_configuration(l, &times), 5.0);
        assert!(!d.command(0.6, 0.6), "commands are refused while changing");
        // brake 0.6 s (0.18 m), then stand 5 s
        let x0 = d.state.pose.pos.x;
        d.step(0.6);
        assert_eq!((d.state.v_left, d.state.v_right), (0.0, 0.0));
        assert_relative_eq!(d.state.pose.pos.x - x0, 0.18, epsilon = 1e-9);
        let x1 = d.state.pose.pos.x;
        d.step(4.9);
        assert_eq!(d.configuration().name, "T");
        assert_relative_eq!(d.transforming().unwrap().1, 0.1, epsilon = 1e-9);
        d.step(0.2);
        assert_eq!(d.state.pose.pos.x, x1);
        assert_eq!(d.configuration().name, "L");
        assert!(d.transforming().is_none());
        assert_relative_eq!(d.limits().track_width, 0.36);
        assert_eq!(d.limits().max_speed, 0.4);
        assert!(d.command(1.0, 1.0));
        assert_eq!(d.commanded(), (0.4, 0.4));
        assert_eq!(d.request_configuration(l, &times), 0.0);
    }

    #[test]
    fn transform_times_table() {
        let t = TransformTimes::default();
        assert_eq!(t.duration("T", "d"), 3.0);
        assert_eq!(t.duration("d", "T"), 3.0);
        assert_eq!(t.duration("d", "L"), 3.0);
        assert_eq!(t.duration("L", "T"), 5.0);
        assert_eq!(t.duration("R", "T"), 4.0);
        assert_eq!(t.duration("L", "R"), 4.0);
        assert_eq!(t.duration("T", "X"), 4.0);
        assert_eq!(t.duration("d", "d"), 0.0);
        assert!(t.problems().is_empty());
        assert!(TransformTimes { t_l: -1.0, ..t }.problems().len() == 1);
        let back: TransformTimes = toml::from_str("t_l = 6.5").unwrap();
        assert_eq!(back, TransformTimes { t_l: 6.5, ..TransformTimes::default() });
        let back: DriveParams = serde_json::from_str("{}").unwrap();
        assert_eq!(back, DriveParams::default());
        assert!(DriveParams::default().problems().is_empty());
    }
}
