//! Simulated sensors (six ultrasonic rangers, compass, GPS, inclinometer, track odometry) and a complementary-filter pose estimate.
//!
//! All randomness comes from a caller-supplied [`ChaCha8Rng`], and every measurement
//! draws the same count of random numbers whatever its outcome (a dropout still draws its
//! noise sample), so a run is bit-reproducible from its seed and the stream does not shift
//! when the world changes. Gaussian samples are made by hand (Box-Muller, [`gaussian`]).
//!
//! # Ultrasonic rangers
//!
//! Six rangers, mounted as the paper says (section 1), in the robot frame (x forward,
//! y to the left; `hl`, `hw` the configuration's half-length and half-width, `f` =
//! [`SonarParams::side_mount`]):
//!
//! | index | name | position | faces |
//! |---|---|---|---|
//! | 0 [`FRONT_LEFT`] | front, left corner | (hl, hw) | forward |
//! | 1 [`FRONT_RIGHT`] | front, right corner | (hl, -hw) | forward |
//! | 2 [`RIGHT_FRONT`] | right side, front | (f hl, -hw) | right |
//! | 3 [`RIGHT_REAR`] | right side, rear | (-f hl, -hw) | right |
//! | 4 [`LEFT_FRONT`] | left side, front | (f hl, hw) | left |
//! | 5 [`LEFT_REAR`] | left side, rear | (-f hl, hw) | left |
//!
//! The mounts move with the configuration (the body changes shape).
//!
//! A reading is the distance to the nearest point of any obstacle edge or wall inside
//! the beam: a circular sector with its apex at the sensor, half-angle half of
//! [`SonarParams::cone_angle_deg`] about the facing, radius [`SonarParams::max_range`]. It
//! is computed exactly ([`nearest_in_sector`]); the nearest point in a convex sector is
//! never hidden behind another edge, so it is also the first echo. The default cone, 30
//! degrees full angle, is typical of 40 kHz rangers of the MaxBotix / SRF05 / HC-SR04
//! class (their -6 dB beam is 15 to 30 degrees wide depending on the target). Specular
//! reflection (a wall struck at a grazing angle returning no echo) is not modelled
//! geometrically: it is part of the dropout rate.
//!
//! * Nothing in the beam: no echo (`None`).
//! * A measured range (true range plus noise) beyond `max_range`: no echo (the echo
//!   comes back after the listening window closes).
//! * A measured range below [`SonarParams::min_range`] (4 cm): reported as `min_range`
//!   (the ranger's blanking interval; saturating keeps "something very close" visible).
//!
//! ## Firing schedule
//!
//! The paper says the rangers fire asynchronously. They fire in pairs, one pair per slot
//! of [`SonarParams::slot`] (default 50 ms), cycling through
//! [`FIRING_PAIRS`]: (front-left, right-rear), (front-right, left-rear), (left-front,
//! right-front). The two of a pair face apart (perpendicular or opposite) from far-apart
//! spots on the body, so neither hears the other's ping; 50 ms is more than the 29 ms
//! round trip of sound over 5 m (343 m/s) plus ring-down, and is the ping interval the
//! SRF05's data sheet recommends. Slot `k` starts at `k * slot` seconds; each ranger fires
//! every `3 * slot` = 150 ms (6.7 Hz). A reading is computed at the pose given at the poll
//! that finds it due and is stamped with its firing time.
//!
//! # Compass, GPS, inclinometer
//!
//! * Compass: heading plus Gaussian noise, wrapped to (-pi, pi]; [`SensorParams::compass_rate`] (10 Hz).
//! * GPS: position plus Gaussian noise per axis, a new fix at [`SensorParams::gps_rate`]
//!   (5 Hz, the navigation rate of u-blox M8-class receivers; many ship at 1 Hz: set 1.0
//!   to model that); between updates the last fix holds ([`SensorSuite::gps_fix`]). The
//!   error may be made time-correlated ([`SensorNoise::gps_correlation_time`]).
//! * Inclinometer: pitch and roll, zero on the flat world, plus Gaussian noise;
//!   [`SensorParams::inclinometer_rate`] (10 Hz).
//!
//! # Noise presets ([`SensorNoise`])
//!
//! | quantity | `ideal()` | `realistic()` (the default) |
//! |---|---|---|
//! | sonar range sigma | 0 | 1 % of range + 1 cm |
//! | sonar dropout (no echo) | 0 | 2 % |
//! | compass sigma | 0 | 2 degrees |
//! | GPS sigma per axis | 0 | 0.3 m, white |
//! | inclinometer sigma | 0 | 0.5 degrees |
//! | odometry scale error per track (fixed per run) | 0 | 1 % |
//! | odometry noise per increment | 0 | 2 % of the increment |
//!
//! The realistic GPS sigma is large beside the clearances the planner keeps (a few cm):
//! raw GPS must not be used as the pose. [`PoseEstimator`] fuses dead reckoning from the
//! track odometry with GPS and compass through a complementary filter, which brings the
//! position error to a few centimetres (see its docs); and gap clearances should come
//! from sonar ranges, which are relative to the robot and need no pose at all.
//! 0.3 m per fix is itself optimistic for a plain receiver (1 to 3 m without correction,
//! with errors correlated over minutes): it stands for an SBAS/DGPS-corrected fix.

use crate::geometry::{wrap_angle, Aabb, Pose, Vec2};
use crate::sensing::drive::integrate_arc;
use crate::world::robot::Configuration;
use crate::world::{Stamp, World};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, TAU};

/// Number of ultrasonic rangers.
pub const SONAR_COUNT: usize = 6;
/// Index of the ranger at the front left corner, facing forward.
pub const FRONT_LEFT: usize = 0;
/// Index of the ranger at the front right corner, facing forward.
pub const FRONT_RIGHT: usize = 1;
/// Index of the ranger at the front of the right side, facing right.
pub const RIGHT_FRONT: usize = 2;
/// Index of the ranger at the rear of the right side, facing right.
pub const RIGHT_REAR: usize = 3;
/// Index of the ranger at the front of the left side, facing left.
pub const LEFT_FRONT: usize = 4;
/// Index of the ranger at the rear of the left side, facing left.
pub const LEFT_REAR: usize = 5;
/// The rangers' names, by index.
pub const SONAR_NAMES: [&str; SONAR_COUNT] =
    ["front-left", "front-right", "right-front", "right-rear", "left-front", "left-rear"];
/// The pairs fired together, slot after slot (see the module docs).
pub const FIRING_PAIRS: [[usize; 2]; 3] =
    [[FRONT_LEFT, RIGHT_REAR], [FRONT_RIGHT, LEFT_REAR], [LEFT_FRONT, RIGHT_FRONT]];
/// Speed of sound in air at 20 degrees C, m/s.
pub const SPEED_OF_SOUND: f64 = 343.0;

/// A standard normal sample (mean 0, sigma 1) by the Box-Muller transform; draws two
/// uniform numbers from `rng` and uses the cosine branch only.
pub fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // u1 in (0, 1] so the logarithm is finite
    let u1 = 1.0 - rng.gen::<f64>();
    let u2 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// The ultrasonic rangers' geometry and timing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SonarParams {
    /// Shortest range, metres (the paper: 4 cm). Closer echoes read as this. Default 0.04.
    pub min_range: f64,
    /// Longest range, metres (the paper: 5 m). Default 5.0.
    pub max_range: f64,
    /// Full angle of the beam cone, degrees (at most 180). Default 30.0, typical of
    /// 40 kHz rangers (MaxBotix, SRF05 class).
    pub cone_angle_deg: f64,
    /// Time between firing slots, seconds: a pair fires per slot, each ranger every three
    /// slots. At least the round trip over `max_range` (29 ms for 5 m). Default 0.05.
    pub slot: f64,
    /// Where the side rangers sit along the body, as a fraction of the half-length from
    /// the centre (front ones ahead, rear ones behind). Default 0.75.
    pub side_mount: f64,
}

impl Default for SonarParams {
    fn default() -> Self {
        SonarParams { min_range: 0.04, max_range: 5.0, cone_angle_deg: 30.0, slot: 0.05, side_mount: 0.75 }
    }
}

impl SonarParams {
    /// Half of the cone's full angle, radians.
    pub fn half_angle(&self) -> f64 {
        0.5 * self.cone_angle_deg.to_radians()
    }
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if !(self.min_range.is_finite() && self.min_range >= 0.0) {
            out.push(format!("sonar.min_range must be a non-negative finite number, got {}", self.min_range));
        }
        if !(self.max_range.is_finite() && self.max_range > self.min_range) {
            out.push(format!("sonar.max_range must be finite and above min_range, got {}", self.max_range));
        }
        if !(self.cone_angle_deg > 0.0 && self.cone_angle_deg <= 180.0) {
            out.push(format!("sonar.cone_angle_deg must be in (0, 180], got {}", self.cone_angle_deg));
        }
        let round_trip = 2.0 * self.max_range / SPEED_OF_SOUND;
        if !(self.slot.is_finite() && self.slot >= round_trip) {
            out.push(format!(
                "sonar.slot must be at least the {round_trip:.4} s round trip over max_range, got {}",
                self.slot
            ));
        }
        if !(self.side_mount.is_finite() && (0.0..=1.0).contains(&self.side_mount)) {
            out.push(format!("sonar.side_mount must be in [0, 1], got {}", self.side_mount));
        }
        out
    }
}

/// Noise of every sensor. `Default` is [`SensorNoise::realistic`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// Sonar range sigma, proportional part (fraction of the range). Default 0.01.
    pub sonar_sigma_rel: f64,
    /// Sonar range sigma, constant part, metres. Default 0.01.
    pub sonar_sigma_abs: f64,
    /// Probability that a ranger with a target in its beam hears no echo. Default 0.02.
    pub sonar_dropout: f64,
    /// Compass heading sigma, degrees. Default 2.0.
    pub compass_sigma_deg: f64,
    /// GPS position sigma per axis, metres. Default 0.3.
    pub gps_sigma: f64,
    /// GPS error correlation time, seconds: each fix's error is `phi` times the last
    /// one's plus fresh noise, `phi = exp(-interval / time)`, keeping the sigma
    /// `gps_sigma` (first-order Gauss-Markov). 0 makes fixes independent (white).
    /// Default 0.0.
    pub gps_correlation_time: f64,
    /// Inclinometer pitch and roll sigma, degrees. Default 0.5.
    pub inclinometer_sigma_deg: f64,
    /// Odometry: each track's scale error (slip, sprocket wear) has this sigma and is
    /// drawn once per [`Odometer`]; a fraction. Default 0.01.
    pub odometry_scale_sigma: f64,
    /// Odometry: sigma of fresh noise on each measured increment, as a fraction of the
    /// increment. Default 0.02.
    pub odometry_sigma_rel: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        SensorNoise::realistic()
    }
}

impl SensorNoise {
    /// No noise and no dropouts: every sensor reads the truth (quantised only by the CAN
    /// encoding, if used).
    pub fn ideal() -> Self {
        SensorNoise {
            sonar_sigma_rel: 0.0,
            sonar_sigma_abs: 0.0,
            sonar_dropout: 0.0,
            compass_sigma_deg: 0.0,
            gps_sigma: 0.0,
            gps_correlation_time: 0.0,
            inclinometer_sigma_deg: 0.0,
            odometry_scale_sigma: 0.0,
            odometry_sigma_rel: 0.0,
        }
    }
    /// Plausible noise for the robot's class of sensors (table in the module docs): sonar
    /// 1 % + 1 cm and 2 % dropouts, compass 2 degrees, GPS 0.3 m white, inclinometer 0.5
    /// degrees, odometry 1 % scale and 2 % per increment.
    pub fn realistic() -> Self {
        SensorNoise {
            sonar_sigma_rel: 0.01,
            sonar_sigma_abs: 0.01,
            sonar_dropout: 0.02,
            compass_sigma_deg: 2.0,
            gps_sigma: 0.3,
            gps_correlation_time: 0.0,
            inclinometer_sigma_deg: 0.5,
            odometry_scale_sigma: 0.01,
            odometry_sigma_rel: 0.02,
        }
    }
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        crate::validate::require_non_negative(
            &mut out,
            "sensors.noise.",
            &[
                ("sonar_sigma_rel", self.sonar_sigma_rel),
                ("sonar_sigma_abs", self.sonar_sigma_abs),
                ("compass_sigma_deg", self.compass_sigma_deg),
                ("gps_sigma", self.gps_sigma),
                ("gps_correlation_time", self.gps_correlation_time),
                ("inclinometer_sigma_deg", self.inclinometer_sigma_deg),
                ("odometry_scale_sigma", self.odometry_scale_sigma),
                ("odometry_sigma_rel", self.odometry_sigma_rel),
            ],
        );
        // beyond these a sensor tells nothing, and the estimate's arithmetic runs away
        crate::validate::require_at_most(
            &mut out,
            "sensors.noise.",
            &[
                ("sonar_sigma_rel", self.sonar_sigma_rel, 1.0, ""),
                ("sonar_sigma_abs", self.sonar_sigma_abs, 5.0, " m"),
                ("compass_sigma_deg", self.compass_sigma_deg, 180.0, " degrees"),
                ("gps_sigma", self.gps_sigma, 100.0, " m"),
                ("gps_correlation_time", self.gps_correlation_time, 3600.0, " s"),
                ("inclinometer_sigma_deg", self.inclinometer_sigma_deg, 90.0, " degrees"),
                ("odometry_scale_sigma", self.odometry_scale_sigma, 0.5, ""),
                ("odometry_sigma_rel", self.odometry_sigma_rel, 1.0, ""),
            ],
        );
        if !(0.0..=1.0).contains(&self.sonar_dropout) {
            out.push(format!("sensors.noise.sonar_dropout must be in [0, 1], got {}", self.sonar_dropout));
        }
        out
    }
}

/// Everything about the simulated sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Ranger geometry and timing. Default [`SonarParams::default`].
    pub sonar: SonarParams,
    /// Noise of every sensor. Default [`SensorNoise::realistic`].
    pub noise: SensorNoise,
    /// Compass readings per second (0 turns it off). Default 10.0.
    pub compass_rate: f64,
    /// GPS fixes per second (0 turns it off). Default 5.0.
    pub gps_rate: f64,
    /// Inclinometer readings per second (0 turns it off). Default 10.0.
    pub inclinometer_rate: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams {
            sonar: SonarParams::default(),
            noise: SensorNoise::realistic(),
            compass_rate: 10.0,
            gps_rate: 5.0,
            inclinometer_rate: 10.0,
        }
    }
}

impl SensorParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = self.sonar.problems();
        out.extend(self.noise.problems());
        crate::validate::require_non_negative(
            &mut out,
            "sensors.",
            &[
                ("compass_rate", self.compass_rate),
                ("gps_rate", self.gps_rate),
                ("inclinometer_rate", self.inclinometer_rate),
            ],
        );
        // a compass read a billion times a second made a run endless
        crate::validate::require_at_most(
            &mut out,
            "sensors.",
            &[
                ("compass_rate", self.compass_rate, 1000.0, " per second"),
                ("gps_rate", self.gps_rate, 1000.0, " per second"),
                ("inclinometer_rate", self.inclinometer_rate, 1000.0, " per second"),
            ],
        );
        out
    }
}

/// Where a ranger sits on the body and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mount {
    /// Position in the robot frame (x forward, y to the left), metres.
    pub offset: Vec2,
    /// Facing relative to the heading, radians (0 forward, +pi/2 left).
    pub direction: f64,
}

impl Mount {
    /// The sensor's position and unit facing in the world, the robot being at `pose`.
    pub fn in_world(&self, pose: Pose) -> (Vec2, Vec2) {
        (pose.to_world(self.offset), Vec2::from_angle(pose.heading + self.direction))
    }
}

/// The six rangers' mounts on a robot in configuration `config` (table in the module docs).
pub fn sonar_mounts(config: &Configuration, params: &SonarParams) -> [Mount; SONAR_COUNT] {
    let (hl, hw) = (config.half_length, config.half_width);
    let s = params.side_mount * hl;
    let m = |x: f64, y: f64, direction: f64| Mount { offset: Vec2::new(x, y), direction };
    [
        m(hl, hw, 0.0),
        m(hl, -hw, 0.0),
        m(s, -hw, -FRAC_PI_2),
        m(-s, -hw, -FRAC_PI_2),
        m(s, hw, FRAC_PI_2),
        m(-s, hw, FRAC_PI_2),
    ]
}

/// The segment parameter `t` and distance from `apex` of the nearest point of segment
/// `a`-`b` inside the sector, or `None` when no point is inside.
fn nearest_param_in_sector(
    apex: Vec2,
    dir: Vec2,
    half_angle: f64,
    max_range: f64,
    a: Vec2,
    b: Vec2,
) -> Option<(f64, f64)> {
    // written to be false on NaN
    if !(max_range >= 0.0 && half_angle >= 0.0) {
        return None;
    }
    let u = dir.normalized();
    if u.norm2() == 0.0 {
        return None;
    }
    let (s, c) = half_angle.min(FRAC_PI_2).sin_cos();
    // the two boundary rays: u turned by -h and by +h
    let r1 = Vec2::new(u.x * c + u.y * s, -u.x * s + u.y * c);
    let r2 = Vec2::new(u.x * c - u.y * s, u.x * s + u.y * c);
    let p = a - apex;
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    // the wedge (half-angle at most pi/2) is the intersection of three half-planes
    // n . q >= 0: left of r1, right of r2, ahead of the apex (needed when h = 0)
    for n in [r1.perp(), -r2.perp(), u] {
        let f0 = n.dot(p);
        let fd = n.dot(d);
        if fd == 0.0 {
            if f0 < 0.0 {
                return None;
            }
        } else {
            let t = -f0 / fd;
            if fd > 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
        if t0 > t1 {
            return None;
        }
    }
    // the disc: |p + t d|^2 <= R^2
    let dd = d.norm2();
    let pd = p.dot(d);
    let pp = p.norm2();
    let rr = max_range * max_range;
    let t_star = if dd == 0.0 {
        if pp > rr {
            return None;
        }
        0.0
    } else {
        let disc = pd * pd - dd * (pp - rr);
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        t0 = t0.max((-pd - sq) / dd);
        t1 = t1.min((-pd + sq) / dd);
        if t0 > t1 {
            return None;
        }
        -pd / dd
    };
    // |p + t d|^2 is convex in t: its least value on [t0, t1] is at the clamped minimiser
    let t = t_star.clamp(t0, t1);
    Some((t, (p + d * t).norm()))
}

/// Distance from `apex` to the nearest point of segment `a`-`b` inside the circular
/// sector with apex `apex`, axis `dir` (any length), half-angle `half_angle` (radians,
/// taken as at most pi/2) and radius `max_range`; `None` when no point of the segment is
/// inside. Boundaries count as inside. Exact up to rounding, no sampling.
///
/// The segment's part inside the sector is one sub-segment (the sector is convex): the
/// segment is clipped to the two half-planes of the boundary rays and to the disc, and the
/// nearest point of the clipped part is its point nearest the apex, clamped. This is the
/// least of: the endpoints inside the sector, the segment's point nearest the apex if
/// inside the angular span, and the crossings with the two boundary rays.
///
/// ```
/// use shapeshift::geometry::Vec2;
/// use shapeshift::sensing::sensors::nearest_in_sector;
/// let apex = Vec2::new(0.0, 0.0);
/// let ahead = Vec2::new(1.0, 0.0);
/// // a wall across the beam 2 m ahead
/// let d = nearest_in_sector(apex, ahead, 0.26, 5.0, Vec2::new(2.0, -3.0), Vec2::new(2.0, 3.0));
/// assert!((d.unwrap() - 2.0).abs() < 1e-12);
/// // a post 2 m ahead and 1 m aside is outside a 15-degree half-angle
/// let p = Vec2::new(2.0, 1.0);
/// assert!(nearest_in_sector(apex, ahead, 0.26, 5.0, p, p).is_none());
/// ```
pub fn nearest_in_sector(apex: Vec2, dir: Vec2, half_angle: f64, max_range: f64, a: Vec2, b: Vec2) -> Option<f64> {
    nearest_param_in_sector(apex, dir, half_angle, max_range, a, b).map(|(_, d)| d)
}

/// The axis-aligned box of the sector (exact: apex, both ray ends, and the arc's
/// extreme points along the axes that lie within the angular span).
pub fn sector_aabb(apex: Vec2, dir: Vec2, half_angle: f64, max_range: f64) -> Aabb {
    let u = dir.normalized();
    let h = half_angle.clamp(0.0, FRAC_PI_2);
    let (s, c) = h.sin_cos();
    let r1 = Vec2::new(u.x * c + u.y * s, -u.x * s + u.y * c);
    let r2 = Vec2::new(u.x * c - u.y * s, u.x * s + u.y * c);
    let mut pts = [apex; 7];
    pts[1] = apex + r1 * max_range;
    pts[2] = apex + r2 * max_range;
    let mut n = 3;
    for axis in [Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0), Vec2::new(-1.0, 0.0), Vec2::new(0.0, -1.0)] {
        if axis.dot(u) >= c {
            pts[n] = apex + axis * max_range;
            n += 1;
        }
    }
    Aabb::of_points(&pts[..n])
}

/// Distance to the nearest point of any obstacle edge or wall of `world` inside the
/// sector (see [`nearest_in_sector`]); obstacles are found through the world's grid on the
/// sector's box. `None` when nothing is inside. An apex inside an obstacle or beyond the
/// walls reads 0 (a ranger on a corner of the body can stick out of the collision disc
/// into a surface; pressed against it, a transducer hears its own ringing at once, and
/// must not look through the obstacle to its far side).
pub fn sector_range(
    world: &World,
    stamp: &mut Stamp,
    apex: Vec2,
    dir: Vec2,
    half_angle: f64,
    max_range: f64,
) -> Option<f64> {
    if !world.bounds.contains(apex) {
        return Some(0.0);
    }
    let mut best: Option<f64> = None;
    let consider = |a: Vec2, b: Vec2, best: &mut Option<f64>| {
        // only nearer points matter: shrink the radius to the best so far
        let r = best.unwrap_or(max_range);
        if let Some(d) = nearest_in_sector(apex, dir, half_angle, r, a, b) {
            match *best {
                Some(bd) if bd <= d => {}
                _ => *best = Some(d),
            }
        }
    };
    for (a, b) in world.walls() {
        consider(a, b, &mut best);
    }
    let region = sector_aabb(apex, dir, half_angle, max_range);
    let mut inside = false;
    world.for_each_obstacle_in(&region, stamp, |i| {
        let o = &world.obstacles[i];
        if inside {
            return;
        }
        if o.aabb.contains(apex) && crate::geometry::point_in_polygon(apex, &o.points) {
            inside = true;
            return;
        }
        for (a, b) in o.edges() {
            consider(a, b, &mut best);
        }
    });
    if inside {
        Some(0.0)
    } else {
        best
    }
}

/// The true (noise-free) range that ranger `sensor` of a robot at `pose` in configuration
/// `config` would see: [`sector_range`] from its mount, before the range limits and
/// noise of [`sonar_measure`].
pub fn range(
    world: &World,
    stamp: &mut Stamp,
    pose: Pose,
    config: &Configuration,
    params: &SonarParams,
    sensor: usize,
) -> Option<f64> {
    let (apex, dir) = sonar_mounts(config, params)[sensor].in_world(pose);
    sector_range(world, stamp, apex, dir, params.half_angle(), params.max_range)
}

/// A ranger's reading from the true range `truth` (`None`: nothing in the beam): drops
/// out with probability `sonar_dropout`, else adds Gaussian noise of sigma
/// `sonar_sigma_rel * truth + sonar_sigma_abs`; a result beyond `max_range` is no echo,
/// one below `min_range` reads `min_range`. Always draws one uniform and one Gaussian.
pub fn sonar_measure(
    truth: Option<f64>,
    params: &SonarParams,
    noise: &SensorNoise,
    rng: &mut ChaCha8Rng,
) -> Option<f64> {
    let u = rng.gen::<f64>();
    let z = gaussian(rng);
    let r = truth?;
    if u < noise.sonar_dropout {
        return None;
    }
    let m = r + z * (noise.sonar_sigma_rel * r + noise.sonar_sigma_abs);
    if m > params.max_range {
        None
    } else {
        Some(m.max(params.min_range))
    }
}

/// A compass reading of true heading `heading`: plus Gaussian noise, wrapped to (-pi, pi].
pub fn compass_measure(heading: f64, noise: &SensorNoise, rng: &mut ChaCha8Rng) -> f64 {
    wrap_angle(heading + gaussian(rng) * noise.compass_sigma_deg.to_radians())
}

/// An inclinometer reading `(pitch, roll)` of the true values, radians, plus Gaussian
/// noise (the world is flat: pass zeros).
pub fn inclinometer_measure(pitch: f64, roll: f64, noise: &SensorNoise, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let s = noise.inclinometer_sigma_deg.to_radians();
    let p = pitch + gaussian(rng) * s;
    let r = roll + gaussian(rng) * s;
    (p, r)
}

/// What a sensor read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// An ultrasonic ranger: range in metres, `None` for no echo.
    Sonar {
        /// Which ranger (index into [`SONAR_NAMES`]).
        sensor: usize,
        /// Range, metres; `None` when no echo came back.
        range: Option<f64>,
    },
    /// The compass.
    Compass {
        /// Heading, radians, in (-pi, pi].
        heading: f64,
    },
    /// A new GPS fix.
    Gps {
        /// Position, metres.
        pos: Vec2,
    },
    /// The inclinometer.
    Inclinometer {
        /// Pitch (nose up positive), radians.
        pitch: f64,
        /// Roll (right side down positive), radians.
        roll: f64,
    },
}

/// A reading and when it was taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorEvent {
    /// Time of the reading, seconds (a ranger's firing time).
    pub time: f64,
    /// The reading.
    pub reading: Reading,
}

/// Every exteroceptive sensor on the robot, each on its own schedule.
///
/// Call [`SensorSuite::poll`] with the true pose every simulation step (at most a slot,
/// 50 ms, apart for accurate ranger poses); it returns the readings that fell due since
/// the last poll, in time order (ties: rangers, compass, GPS, inclinometer). Random
/// numbers are drawn in that order, so the readings do not depend on how often polls come
/// (only the poses they are taken at do).
#[derive(Clone, Debug)]
pub struct SensorSuite {
    params: SensorParams,
    next: [u64; 4],
    gps_error: Vec2,
    gps_fix: Option<(f64, Vec2)>,
}

const SONAR: usize = 0;
const COMPASS: usize = 1;
const GPS: usize = 2;
const INCLINOMETER: usize = 3;

impl SensorSuite {
    /// A suite with nothing read yet; its clock starts at time 0 (the first slot, fix and
    /// readings are due at 0).
    pub fn new(params: SensorParams) -> Self {
        SensorSuite { params, next: [0; 4], gps_error: Vec2::default(), gps_fix: None }
    }

    /// The parameters.
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// The last GPS fix and its time; it holds between updates (`None` before the first).
    pub fn gps_fix(&self) -> Option<(f64, Vec2)> {
        self.gps_fix
    }

    /// The time of stream `k`'s next reading (`INFINITY` if off).
    fn due_time(&self, k: usize) -> f64 {
        let period = match k {
            SONAR => self.params.sonar.slot,
            COMPASS => 1.0 / self.params.compass_rate,
            GPS => 1.0 / self.params.gps_rate,
            _ => 1.0 / self.params.inclinometer_rate,
        };
        if period.is_finite() && period > 0.0 {
            self.next[k] as f64 * period
        } else {
            f64::INFINITY
        }
    }

    /// Appends to `out` every reading due at or before `now`, taken with the robot at
    /// `pose` in configuration `config`.
    #[allow(clippy::too_many_arguments)]
    pub fn poll(
        &mut self,
        now: f64,
        world: &World,
        stamp: &mut Stamp,
        pose: Pose,
        config: &Configuration,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<SensorEvent>,
    ) {
        loop {
            let mut k = 0;
            let mut t = self.due_time(0);
            for j in 1..4 {
                let tj = self.due_time(j);
                if tj < t {
                    (k, t) = (j, tj);
                }
            }
            if t.is_nan() || now.is_nan() || t > now {
                break;
            }
            let slot = self.next[k];
            self.next[k] += 1;
            let noise = &self.params.noise;
            match k {
                SONAR => {
                    let pair = FIRING_PAIRS[(slot % FIRING_PAIRS.len() as u64) as usize];
                    for sensor in pair {
                        let truth = range(world, stamp, pose, config, &self.params.sonar, sensor);
                        let r = sonar_measure(truth, &self.params.sonar, noise, rng);
                        out.push(SensorEvent { time: t, reading: Reading::Sonar { sensor, range: r } });
                    }
                }
                COMPASS => {
                    let heading = compass_measure(pose.heading, noise, rng);
                    out.push(SensorEvent { time: t, reading: Reading::Compass { heading } });
                }
                GPS => {
                    let (zx, zy) = (gaussian(rng), gaussian(rng));
                    let fresh = Vec2::new(zx, zy) * noise.gps_sigma;
                    let tau = noise.gps_correlation_time;
                    self.gps_error = match self.gps_fix {
                        Some((t_last, _)) if tau > 0.0 => {
                            let phi = (-(t - t_last) / tau).exp();
                            self.gps_error * phi + fresh * (1.0 - phi * phi).sqrt()
                        }
                        _ => fresh,
                    };
                    let pos = pose.pos + self.gps_error;
                    self.gps_fix = Some((t, pos));
                    out.push(SensorEvent { time: t, reading: Reading::Gps { pos } });
                }
                INCLINOMETER => {
                    let (pitch, roll) = inclinometer_measure(0.0, 0.0, noise, rng);
                    out.push(SensorEvent { time: t, reading: Reading::Inclinometer { pitch, roll } });
                }
                _ => unreachable!(),
            }
        }
    }
}

/// The motor module's track odometer: measures the drive's cumulative track distances
/// ([`crate::sensing::drive::Drive::odometry`]) with a fixed per-track scale error and fresh noise
/// on each increment.
#[derive(Clone, Debug)]
pub struct Odometer {
    scale: (f64, f64),
    sigma_rel: f64,
    last_true: (f64, f64),
    measured: (f64, f64),
}

impl Odometer {
    /// An odometer reading zero at true distances zero; draws its two scale errors.
    pub fn new(noise: &SensorNoise, rng: &mut ChaCha8Rng) -> Self {
        let sl = 1.0 + noise.odometry_scale_sigma * gaussian(rng);
        let sr = 1.0 + noise.odometry_scale_sigma * gaussian(rng);
        Odometer { scale: (sl, sr), sigma_rel: noise.odometry_sigma_rel, last_true: (0.0, 0.0), measured: (0.0, 0.0) }
    }

    /// The measured cumulative distances `(left, right)`, metres, given the true ones.
    /// Always draws two Gaussians.
    pub fn measure(&mut self, true_left: f64, true_right: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
        let dl = true_left - self.last_true.0;
        let dr = true_right - self.last_true.1;
        let (zl, zr) = (gaussian(rng), gaussian(rng));
        self.measured.0 += dl * (self.scale.0 + self.sigma_rel * zl);
        self.measured.1 += dr * (self.scale.1 + self.sigma_rel * zr);
        self.last_true = (true_left, true_right);
        self.measured
    }
}

/// The pose estimator's gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorParams {
    /// Fraction of the gap to each GPS fix that the position estimate closes, in [0, 1].
    /// Default 0.05: with white fix noise `sigma` at `rate` fixes per second the estimate
    /// keeps `sigma * sqrt(k / (2 - k))` of it (0.048 m of 0.3 m), and odometry drift is
    /// corrected with a time constant `1 / (k * rate)` (4 s at 5 Hz).
    pub gps_gain: f64,
    /// Fraction of the gap to each compass reading that the heading estimate closes, in
    /// [0, 1]. Default 0.1: keeps 23 % of the compass noise (0.46 of 2 degrees) and
    /// corrects odometric heading drift with a time constant of 1 s at 10 Hz.
    pub compass_gain: f64,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams { gps_gain: 0.05, compass_gain: 0.1 }
    }
}

impl EstimatorParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (k, v) in [("gps_gain", self.gps_gain), ("compass_gain", self.compass_gain)] {
            if !(0.0..=1.0).contains(&v) {
                out.push(format!("estimator.{k} must be in [0, 1], got {v}"));
            }
        }
        out
    }
}

/// The main control module's pose estimate: a complementary filter.
///
/// Dead reckoning from the track odometry carries the pose between absolute fixes (it is
/// smooth and precise over short distances but drifts); each GPS fix pulls the position,
/// and each compass reading the heading, a fixed fraction of the way to the measurement
/// (noisy but drift-free). Equivalently: the high-frequency part of the pose comes from
/// odometry, the low-frequency part from GPS and compass. The gains are in
/// [`EstimatorParams`].
///
/// Use this, not raw GPS, as the robot's pose. With the realistic noise, on a 2-minute
/// closed-loop drive round a 10 m square, the position error is 6 to 7.5 cm
/// RMS and at most 16 cm, the heading error 0.6 to 1.1 degrees RMS; raw GPS is 42 cm RMS
/// and dead reckoning alone ends 1.5 to 12 m off. That is still several times the
/// planner's safety margin: measure gap clearances with the rangers (relative to the
/// robot, no pose needed), and use the estimate for global progress.
#[derive(Clone, Debug)]
pub struct PoseEstimator {
    pose: Pose,
    params: EstimatorParams,
    track_width: f64,
    last_odometry: Option<(f64, f64)>,
}

impl PoseEstimator {
    /// An estimator starting at the known pose `initial`, on tracks `track_width` apart.
    pub fn new(initial: Pose, track_width: f64, params: EstimatorParams) -> Self {
        PoseEstimator { pose: initial, params, track_width, last_odometry: None }
    }

    /// The estimate.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Changes the track width (after a change of configuration).
    pub fn set_track_width(&mut self, track_width: f64) {
        self.track_width = track_width;
    }

    /// Dead reckoning from the measured cumulative track distances, metres: moves the
    /// estimate along the arc of the increments since the last call (the first call only
    /// records the reading).
    pub fn odometry(&mut self, left: f64, right: f64) {
        if let Some((l0, r0)) = self.last_odometry {
            let (dl, dr) = (left - l0, right - r0);
            let ds = 0.5 * (dl + dr);
            let dth = (dr - dl) / self.track_width;
            self.pose = integrate_arc(self.pose, ds, dth, 1.0);
        }
        self.last_odometry = Some((left, right));
    }

    /// Pulls the position towards a GPS fix by `gps_gain`.
    pub fn gps(&mut self, fix: Vec2) {
        self.pose.pos += (fix - self.pose.pos) * self.params.gps_gain;
    }

    /// Pulls the heading towards a compass reading by `compass_gain` (the short way round).
    pub fn compass(&mut self, heading: f64) {
        let e = wrap_angle(heading - self.pose.heading);
        self.pose.heading = wrap_angle(self.pose.heading + self.params.compass_gain * e);
    }

    /// Applies a GPS or compass reading; other readings are ignored.
    pub fn apply(&mut self, event: &SensorEvent) {
        match event.reading {
            Reading::Gps { pos } => self.gps(pos),
            Reading::Compass { heading } => self.compass(heading),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::drive::{track_to, Drive, DriveParams};
    use crate::world::robot::Robot;
    use crate::world::Obstacle;
    use proptest::prelude::*;
    use rand::SeedableRng;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    fn in_sector(apex: Vec2, u: Vec2, h: f64, r: f64, q: Vec2) -> bool {
        let d = q - apex;
        let n = d.norm();
        n <= r && (n == 0.0 || d.dot(u) >= n * h.cos())
    }

    /// The brief's formulation, independently: the least of the endpoints inside, the
    /// closest point if inside, the crossings with the boundary rays and with the arc.
    fn reference(apex: Vec2, dir: Vec2, h: f64, r: f64, a: Vec2, b: Vec2) -> Option<f64> {
        let u = dir.normalized();
        let mut best: Option<f64> = None;
        let mut take = |q: Vec2| {
            let d = q.dist(apex);
            match best {
                Some(b) if b <= d => {}
                _ => best = Some(d),
            }
        };
        for q in [a, b, crate::geometry::closest_point_segment(apex, a, b)] {
            if in_sector(apex, u, h, r, q) {
                take(q);
            }
        }
        let seg = b - a;
        for ang in [-h, h] {
            let ray = Vec2::from_angle(u.angle() + ang);
            // apex + s ray = a + t seg
            let den = ray.cross(seg);
            if den != 0.0 {
                let w = a - apex;
                let s = w.cross(seg) / den;
                let t = w.cross(ray) / den;
                if (0.0..=r).contains(&s) && (0.0..=1.0).contains(&t) {
                    take(apex + ray * s);
                }
            }
        }
        // the arc
        let p = a - apex;
        let (dd, pd, pp) = (seg.norm2(), p.dot(seg), p.norm2());
        let disc = pd * pd - dd * (pp - r * r);
        if dd > 0.0 && disc >= 0.0 {
            for t in [(-pd - disc.sqrt()) / dd, (-pd + disc.sqrt()) / dd] {
                let q = a + seg * t;
                if (0.0..=1.0).contains(&t) && (q - apex).dot(u) >= r * h.cos() - 1e-12 {
                    take(q);
                }
            }
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn kernel_matches_reference_and_sampling(
            ax in -2.0..2.0f64, ay in -2.0..2.0f64, ang in -3.2..3.2f64,
            h in 0.01..FRAC_PI_2, r in 0.1..6.0f64,
            x0 in -6.0..6.0f64, y0 in -6.0..6.0f64, x1 in -6.0..6.0f64, y1 in -6.0..6.0f64) {
            let (apex, dir) = (v(ax, ay), Vec2::from_angle(ang) * 2.5);
            let u = dir.normalized();
            let (a, b) = (v(x0, y0), v(x1, y1));
            let got = nearest_param_in_sector(apex, dir, h, r, a, b);
            let want = reference(apex, dir, h, r, a, b);
            match (got, want) {
                (Some((t, d)), Some(w)) => {
                    prop_assert!((d - w).abs() < 1e-9, "kernel {d} reference {w}");
                    // the point found is on the segment and inside the sector
                    prop_assert!((0.0..=1.0).contains(&t));
                    let q = a + (b - a) * t;
                    prop_assert!(in_sector(apex, u, h + 1e-9, r + 1e-9, q));
                    prop_assert!((q.dist(apex) - d).abs() < 1e-12);
                }
                (None, None) => {}
                _ => prop_assert!(false, "kernel {got:?} reference {want:?}"),
            }
            // dense sampling: no sample strictly inside is nearer, and if any is inside
            // the kernel finds something
            let n = 4000;
            for i in 0..=n {
                let q = a + (b - a) * (i as f64 / n as f64);
                if in_sector(apex, u, h - 1e-9, r - 1e-9, q) {
                    let d = got.map(|g| g.1);
                    prop_assert!(d.is_some(), "sample {q:?} inside, kernel None");
                    prop_assert!(d.unwrap() <= q.dist(apex) + 1e-9);
                }
            }
        }
    }

    #[test]
    fn kernel_cases() {
        let o = v(0.0, 0.0);
        let x = v(1.0, 0.0);
        let h = 15f64.to_radians();
        // across the beam
        assert_eq!(nearest_in_sector(o, x, h, 5.0, v(2.0, -1.0), v(2.0, 1.0)), Some(2.0));
        // beyond the range
        assert_eq!(nearest_in_sector(o, x, h, 5.0, v(5.5, -1.0), v(5.5, 1.0)), None);
        // behind
        assert_eq!(nearest_in_sector(o, x, h, 5.0, v(-2.0, -1.0), v(-2.0, 1.0)), None);
        // through the apex
        assert_eq!(nearest_in_sector(o, x, h, 5.0, v(-1.0, 0.0), v(1.0, 0.0)), Some(0.0));
        // a segment beside the beam, entering it only far away: the crossing with the ray
        let d = nearest_in_sector(o, x, h, 5.0, v(0.0, 1.0), v(5.0, 1.0)).unwrap();
        assert!((d - 1.0 / h.sin()).abs() < 1e-12);
        // a zero half-angle is a ray
        assert_eq!(nearest_in_sector(o, x, 0.0, 5.0, v(3.0, -1.0), v(3.0, 1.0)), Some(3.0));
        assert_eq!(nearest_in_sector(o, x, 0.0, 5.0, v(-3.0, -1.0), v(-3.0, 1.0)), None);
        // a half-angle of 90 degrees is the front half-disc
        let d = nearest_in_sector(o, x, FRAC_PI_2, 5.0, v(1e-3, 2.0), v(1e-3, 3.0));
        assert!((d.unwrap() - 2.0).abs() < 1e-6);
        assert_eq!(nearest_in_sector(o, x, FRAC_PI_2, 5.0, v(-1e-3, 2.0), v(-1e-3, 3.0)), None);
        // the box holds the sector
        for ang in [0.0, 0.7, 1.6, 2.5, -2.0, 3.1] {
            let dir = Vec2::from_angle(ang);
            let bb = sector_aabb(o, dir, h, 5.0).inflated(1e-9);
            for k in 0..=60 {
                let a = ang - h + 2.0 * h * k as f64 / 60.0;
                assert!(bb.contains(Vec2::from_angle(a) * 5.0));
            }
            assert!(bb.contains(o));
        }
    }

    fn open_world() -> World {
        World::new(Aabb { min: v(0.0, 0.0), max: v(20.0, 20.0) }, vec![])
    }

    fn square(cx: f64, cy: f64, half: f64) -> Obstacle {
        Obstacle::new(vec![
            v(cx - half, cy - half),
            v(cx + half, cy - half),
            v(cx + half, cy + half),
            v(cx - half, cy + half),
        ])
    }

    fn t_config() -> Configuration {
        Robot::default().get("T").unwrap().clone()
    }

    fn rng(seed: u64) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(seed)
    }

    #[test]
    fn range_limits() {
        let p = SonarParams::default();
        let ideal = SensorNoise::ideal();
        let mut g = rng(1);
        assert_eq!(sonar_measure(Some(0.03), &p, &ideal, &mut g), Some(0.04));
        assert_eq!(sonar_measure(Some(0.0), &p, &ideal, &mut g), Some(0.04));
        assert_eq!(sonar_measure(Some(4.9), &p, &ideal, &mut g), Some(4.9));
        assert_eq!(sonar_measure(Some(5.0), &p, &ideal, &mut g), Some(5.0));
        assert_eq!(sonar_measure(None, &p, &ideal, &mut g), None);
        // geometry: a wall 5.1 m ahead of the front rangers is out of range, 4.9 m is in
        let c = t_config();
        let mut st = Stamp::default();
        for (wall_x, want) in [(5.1, None), (4.9, Some(4.9)), (0.03, Some(0.03))] {
            // robot at x = 10; front rangers at x = 10 + hl = 10.4
            let x = 10.4 + wall_x;
            let w = World::new(Aabb { min: v(0.0, 0.0), max: v(20.0, 20.0) }, vec![square(x + 0.5, 10.0, 0.5)]);
            let pose = Pose::new(10.0, 10.0, 0.0);
            for s in [FRONT_LEFT, FRONT_RIGHT] {
                let got = range(&w, &mut st, pose, &c, &p, s);
                match (got, want) {
                    (Some(g), Some(w)) => assert!((g - w).abs() < 1e-9, "{s}: {g} vs {w}"),
                    (None, None) => {}
                    _ => panic!("{s}: {got:?} vs {want:?}"),
                }
            }
        }
        // noisy readings just beyond max range are no echo; never below min range
        let noisy = SensorNoise { sonar_dropout: 0.0, ..SensorNoise::realistic() };
        for _ in 0..1000 {
            if let Some(m) = sonar_measure(Some(4.98), &p, &noisy, &mut g) {
                assert!(m <= 5.0);
            }
            assert!(sonar_measure(Some(0.041), &p, &noisy, &mut g).unwrap() >= 0.04);
        }
    }

    #[test]
    fn a_ranger_inside_an_obstacle_reads_zero() {
        // a block 1 m thick whose near face is 0.1 m behind the front rangers: from inside
        // it, a ranger must not see the far face
        let p = SonarParams::default();
        let c = t_config();
        let mut st = Stamp::default();
        let w = World::new(Aabb { min: v(0.0, 0.0), max: v(20.0, 20.0) }, vec![square(10.8, 10.0, 0.5)]);
        let pose = Pose::new(10.0, 10.0, 0.0); // front rangers at (10.4, 10 +- 0.45), inside
        for s in [FRONT_LEFT, FRONT_RIGHT] {
            assert_eq!(range(&w, &mut st, pose, &c, &p, s), Some(0.0));
        }
        // the rear side rangers, outside it, see nothing within range to the side
        assert_eq!(range(&w, &mut st, pose, &c, &p, 3), range(&open_world(), &mut st, pose, &c, &p, 3));
        // beyond the walls
        let edge = Pose::new(19.8, 10.0, 0.0);
        assert_eq!(range(&open_world(), &mut st, edge, &c, &p, FRONT_LEFT), Some(0.0));
        assert_eq!(sonar_measure(Some(0.0), &p, &SensorNoise::ideal(), &mut rng(2)), Some(p.min_range));
    }

    #[test]
    fn cone_edges() {
        // a 2 cm post 3 m ahead of the front-left ranger, just inside and just outside 15 degrees
        let c = t_config();
        let p = SonarParams::default();
        let h = p.half_angle();
        let pose = Pose::new(5.0, 10.0, 0.0);
        let apex = pose.to_world(v(c.half_length, c.half_width));
        let mut st = Stamp::default();
        for (off, seen) in [(-0.01, true), (0.01, false)] {
            // the post's nearest corner sits on the ray at angle h + off (to the left)
            let q = apex + Vec2::from_angle(h + off) * 3.0;
            let post = Obstacle::new(vec![q, q + v(0.02, 0.0), q + v(0.02, 0.02), q + v(0.0, 0.02)]);
            let w = World::new(Aabb { min: v(0.0, 0.0), max: v(40.0, 40.0) }, vec![post]);
            let got = range(&w, &mut st, pose, &c, &p, FRONT_LEFT);
            assert_eq!(got.is_some(), seen, "offset {off}: {got:?}");
            if let Some(g) = got {
                assert!((g - 3.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn mounting_left_sees_left_wall_only() {
        let c = t_config();
        let p = SonarParams::default();
        let mut st = Stamp::default();
        // a wall 1 m to the robot's left, 3 m long, whatever the heading (a longer one
        // would reach into the front-left beam, which widens by tan 15 deg = 0.27 m per m)
        for heading in [0.0, FRAC_PI_2, 2.5, -1.0] {
            let pose = Pose::new(10.0, 10.0, heading);
            let left = pose.dir().perp();
            let fwd = pose.dir();
            let base = pose.pos + left * 1.0;
            let wall = Obstacle::new(vec![
                base - fwd * 1.5,
                base + fwd * 1.5,
                base + fwd * 1.5 + left * 0.2,
                base - fwd * 1.5 + left * 0.2,
            ]);
            let w = World::new(Aabb { min: v(0.0, 0.0), max: v(20.0, 20.0) }, vec![wall]);
            for (s, name) in SONAR_NAMES.iter().enumerate() {
                let got = range(&w, &mut st, pose, &c, &p, s);
                match s {
                    LEFT_FRONT | LEFT_REAR => {
                        let g = got.expect("left rangers see the wall");
                        assert!((g - (1.0 - c.half_width)).abs() < 1e-9, "{s}: {g}");
                    }
                    _ => assert_eq!(got, None, "heading {heading}: {name} sees {got:?}"),
                }
            }
        }
        // mounts scale with the configuration
        let l = Robot::default().get("L").unwrap().clone();
        let m = sonar_mounts(&l, &p);
        assert_eq!(m[FRONT_LEFT].offset, v(0.8, 0.18));
        assert_eq!(m[RIGHT_REAR].offset, v(-0.6000000000000001, -0.18));
        assert_eq!(m[LEFT_FRONT].direction, FRAC_PI_2);
        assert_eq!(m[RIGHT_FRONT].direction, -FRAC_PI_2);
    }

    #[test]
    fn walls_are_seen() {
        let c = t_config();
        let p = SonarParams::default();
        let mut st = Stamp::default();
        let w = open_world();
        // 2 m from the right wall (x = 20), heading +x: the front rangers see 2 - hl
        let pose = Pose::new(18.0, 10.0, 0.0);
        let g = range(&w, &mut st, pose, &c, &p, FRONT_RIGHT).unwrap();
        assert!((g - 1.6).abs() < 1e-9);
        // near the bottom wall (y = 0) the right rangers see it
        let pose = Pose::new(10.0, 1.0, 0.0);
        let g = range(&w, &mut st, pose, &c, &p, RIGHT_REAR).unwrap();
        assert!((g - 0.55).abs() < 1e-9);
    }

    fn mean_sigma(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
        (m, var.sqrt())
    }

    #[test]
    fn gaussian_statistics() {
        let mut g = rng(7);
        let xs: Vec<f64> = (0..100_000).map(|_| gaussian(&mut g)).collect();
        let (m, s) = mean_sigma(&xs);
        assert!(m.abs() < 0.015, "mean {m}");
        assert!((s - 1.0).abs() < 0.01, "sigma {s}");
        let tail = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / xs.len() as f64;
        assert!((tail - 0.0455).abs() < 0.004, "tail {tail}");
    }

    #[test]
    fn sonar_noise_statistics_and_dropout() {
        let p = SonarParams::default();
        let noise = SensorNoise::realistic();
        let mut g = rng(11);
        let n = 40_000;
        let reads: Vec<Option<f64>> = (0..n).map(|_| sonar_measure(Some(2.0), &p, &noise, &mut g)).collect();
        let dropped = reads.iter().filter(|r| r.is_none()).count() as f64 / n as f64;
        // binomial sigma sqrt(0.02 * 0.98 / 40000) = 0.0007
        assert!((dropped - 0.02).abs() < 0.003, "dropout {dropped}");
        let xs: Vec<f64> = reads.iter().flatten().copied().collect();
        let (m, s) = mean_sigma(&xs);
        let want = 0.01 * 2.0 + 0.01;
        assert!((m - 2.0).abs() < 4.0 * want / (xs.len() as f64).sqrt(), "mean {m}");
        assert!((s / want - 1.0).abs() < 0.03, "sigma {s} want {want}");
        // ideal: exact and never dropped
        let ideal = SensorNoise::ideal();
        assert!((0..1000).all(|_| sonar_measure(Some(2.0), &p, &ideal, &mut g) == Some(2.0)));
    }

    #[test]
    fn firing_schedule() {
        let c = t_config();
        let w = open_world();
        let mut st = Stamp::default();
        let mut g = rng(3);
        let params = SensorParams { compass_rate: 0.0, gps_rate: 0.0, inclinometer_rate: 0.0, ..Default::default() };
        let mut s = SensorSuite::new(params);
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < 0.3 + 1e-9 {
            s.poll(t, &w, &mut st, Pose::new(10.0, 10.0, 0.0), &c, &mut g, &mut out);
            t += 0.01;
        }
        let fired: Vec<(f64, usize)> = out
            .iter()
            .map(|e| match e.reading {
                Reading::Sonar { sensor, .. } => (e.time, sensor),
                _ => panic!("only rangers are on"),
            })
            .collect();
        let want = [
            (0.00, FRONT_LEFT),
            (0.00, RIGHT_REAR),
            (0.05, FRONT_RIGHT),
            (0.05, LEFT_REAR),
            (0.10, LEFT_FRONT),
            (0.10, RIGHT_FRONT),
            (0.15, FRONT_LEFT),
            (0.15, RIGHT_REAR),
            (0.20, FRONT_RIGHT),
            (0.20, LEFT_REAR),
            (0.25, LEFT_FRONT),
            (0.25, RIGHT_FRONT),
            (0.30, FRONT_LEFT),
            (0.30, RIGHT_REAR),
        ];
        assert_eq!(fired.len(), want.len());
        for ((t, s), (wt, ws)) in fired.iter().zip(want) {
            assert!((t - wt).abs() < 1e-12 && *s == ws, "{t} {s} vs {wt} {ws}");
        }
        // each ranger every 150 ms; the pair partners face apart
        for pair in FIRING_PAIRS {
            let m = sonar_mounts(&c, &SonarParams::default());
            assert!((m[pair[0]].direction - m[pair[1]].direction).abs() >= FRAC_PI_2);
        }
    }

    #[test]
    fn readings_do_not_depend_on_poll_rate() {
        let c = t_config();
        let w = World::new(Aabb { min: v(0.0, 0.0), max: v(20.0, 20.0) }, vec![square(12.0, 10.0, 0.5)]);
        let pose = Pose::new(10.0, 10.0, 0.3);
        let run = |step: f64| {
            let mut st = Stamp::default();
            let mut g = rng(99);
            let mut s = SensorSuite::new(SensorParams::default());
            let mut out = Vec::new();
            let mut k = 0u32;
            loop {
                let t = k as f64 * step;
                if t > 2.0 + 1e-9 {
                    break;
                }
                s.poll(t, &w, &mut st, pose, &c, &mut g, &mut out);
                k += 1;
            }
            out
        };
        let a = run(0.01);
        let b = run(0.5);
        assert_eq!(a, b);
        assert_eq!(a, run(0.01), "same seed, same readings");
        // 41 slots x 2 rangers, 21 compass, 11 GPS, 21 inclinometer readings in [0, 2]
        assert_eq!(a.len(), 82 + 21 + 11 + 21);
        assert!(a.windows(2).all(|p| p[0].time <= p[1].time));
    }

    #[test]
    fn compass_wraps() {
        let mut g = rng(5);
        let noise = SensorNoise::realistic();
        let (mut sx, mut sy) = (0.0, 0.0);
        let mut crossed = 0;
        for _ in 0..20_000 {
            let h = compass_measure(std::f64::consts::PI - 0.01, &noise, &mut g);
            assert!(h > -std::f64::consts::PI && h <= std::f64::consts::PI);
            if h < 0.0 {
                crossed += 1;
            }
            sx += h.cos();
            sy += h.sin();
        }
        assert!(crossed > 1000, "noise carries readings past pi: {crossed}");
        let mean = sy.atan2(sx);
        assert!(wrap_angle(mean - (std::f64::consts::PI - 0.01)).abs() < 0.002);
        // circular spread near 2 degrees
        let r = (sx * sx + sy * sy).sqrt() / 20_000.0;
        let sigma = (-2.0 * r.ln()).sqrt().to_degrees();
        assert!((sigma - 2.0).abs() < 0.05, "sigma {sigma}");
        assert_eq!(compass_measure(7.0, &SensorNoise::ideal(), &mut g), wrap_angle(7.0));
    }

    #[test]
    fn gps_rate_hold_and_noise() {
        let c = t_config();
        let w = open_world();
        let mut st = Stamp::default();
        let mut g = rng(8);
        let params = SensorParams { compass_rate: 0.0, inclinometer_rate: 0.0, ..Default::default() };
        let mut s = SensorSuite::new(params.clone());
        let mut out = Vec::new();
        let pose = Pose::new(10.0, 10.0, 0.0);
        let mut fixes = Vec::new();
        for k in 0..=200 {
            let t = k as f64 * 0.01;
            let before = s.gps_fix();
            s.poll(t, &w, &mut st, pose, &c, &mut g, &mut out);
            let got: Vec<_> = out.drain(..).filter(|e| matches!(e.reading, Reading::Gps { .. })).collect();
            if got.is_empty() && k > 0 {
                assert_eq!(s.gps_fix(), before, "the fix holds between updates");
            }
            fixes.extend(got.iter().map(|e| e.time));
        }
        let want: Vec<f64> = (0..=10).map(|k| k as f64 * 0.2).collect();
        assert_eq!(fixes.len(), want.len());
        for (a, b) in fixes.iter().zip(&want) {
            assert!((a - b).abs() < 1e-12);
        }
        // the noise: per-axis sigma 0.3
        let mut s = SensorSuite::new(params);
        let mut errs = Vec::new();
        let mut k = 0;
        while errs.len() < 20_000 {
            s.poll(k as f64 * 0.2, &w, &mut st, pose, &c, &mut g, &mut out);
            k += 1;
            for e in out.drain(..) {
                if let Reading::Gps { pos } = e.reading {
                    errs.push(pos.x - 10.0);
                    errs.push(pos.y - 10.0);
                }
            }
        }
        let (m, sd) = mean_sigma(&errs);
        assert!(m.abs() < 0.01 && (sd - 0.3).abs() < 0.01, "mean {m} sigma {sd}");
    }

    #[test]
    fn gps_correlated_error_keeps_sigma() {
        let c = t_config();
        let w = open_world();
        let mut st = Stamp::default();
        let mut g = rng(21);
        let mut params = SensorParams { compass_rate: 0.0, inclinometer_rate: 0.0, ..Default::default() };
        params.noise.gps_correlation_time = 2.0;
        let mut s = SensorSuite::new(params);
        let mut out = Vec::new();
        let pose = Pose::new(10.0, 10.0, 0.0);
        let mut xs = Vec::new();
        for k in 0..100_000 {
            s.poll(k as f64 * 0.2, &w, &mut st, pose, &c, &mut g, &mut out);
            for e in out.drain(..) {
                if let Reading::Gps { pos } = e.reading {
                    xs.push(pos.x - 10.0);
                }
            }
        }
        let (_, sd) = mean_sigma(&xs);
        assert!((sd - 0.3).abs() < 0.015, "sigma {sd}");
        let lag1 = xs.windows(2).map(|p| p[0] * p[1]).sum::<f64>() / (xs.len() - 1) as f64 / (sd * sd);
        let phi = (-0.2f64 / 2.0).exp();
        assert!((lag1 - phi).abs() < 0.01, "lag-1 correlation {lag1} want {phi}");
    }

    #[test]
    fn inclinometer_flat_world() {
        let mut g = rng(4);
        assert_eq!(inclinometer_measure(0.0, 0.0, &SensorNoise::ideal(), &mut g), (0.0, 0.0));
        let noise = SensorNoise::realistic();
        let (ps, rs): (Vec<f64>, Vec<f64>) =
            (0..20_000).map(|_| inclinometer_measure(0.0, 0.0, &noise, &mut g)).unzip();
        for xs in [ps, rs] {
            let (m, s) = mean_sigma(&xs);
            let want = 0.5f64.to_radians();
            assert!(m.abs() < 4.0 * want / 141.0 && (s / want - 1.0).abs() < 0.03, "{m} {s}");
        }
    }

    #[test]
    fn odometer_ideal_is_exact_and_realistic_has_scale_error() {
        let mut g = rng(2);
        let mut o = Odometer::new(&SensorNoise::ideal(), &mut g);
        assert_eq!(o.measure(1.0, 2.0, &mut g), (1.0, 2.0));
        assert_eq!(o.measure(-1.0, 5.0, &mut g), (-1.0, 5.0));
        let mut errs = Vec::new();
        for seed in 0..2000 {
            let mut g = rng(seed);
            let mut o = Odometer::new(&SensorNoise::realistic(), &mut g);
            let mut m = (0.0, 0.0);
            for k in 1..=100 {
                m = o.measure(k as f64 * 0.1, 0.0, &mut g);
            }
            errs.push(m.0 / 10.0 - 1.0);
        }
        // scale 1 % plus 2 % per increment over 100 increments: sqrt(0.01^2 + 0.02^2 / 100)
        let (_, s) = mean_sigma(&errs);
        let want = (0.01f64.powi(2) + 0.02f64.powi(2) / 100.0).sqrt();
        assert!((s / want - 1.0).abs() < 0.08, "sigma {s} want {want}");
    }

    /// Drives a closed loop on the estimate around a square for `secs` seconds; returns
    /// the RMS position errors of the estimate, of raw GPS, and the final error of pure
    /// odometry, the RMS heading error of the estimate (radians) and its largest position
    /// error.
    fn drive_square(seed: u64, secs: f64) -> (f64, f64, f64, f64, f64) {
        let c = t_config();
        let w = World::new(Aabb { min: v(0.0, 0.0), max: v(30.0, 30.0) }, vec![]);
        let dp = DriveParams::default();
        let start = Pose::new(10.0, 10.0, 0.0);
        let mut drive = Drive::new(start, &c, &dp);
        let mut g = rng(seed);
        let params = SensorParams::default();
        let mut suite = SensorSuite::new(params.clone());
        let mut odo = Odometer::new(&params.noise, &mut g);
        let mut est = PoseEstimator::new(start, 2.0 * c.half_width, EstimatorParams::default());
        let mut dead = PoseEstimator::new(start, 2.0 * c.half_width, EstimatorParams::default());
        let corners = [v(10.0, 10.0), v(20.0, 10.0), v(20.0, 20.0), v(10.0, 20.0)];
        let mut leg = 0;
        let mut st = Stamp::default();
        let mut out = Vec::new();
        let (mut e2, mut g2, mut h2, mut ng, mut n) = (0.0, 0.0, 0.0, 0, 0);
        let mut emax: f64 = 0.0;
        let dt = 0.02;
        let mut last_odo = (0.0, 0.0);
        for k in 0..(secs / dt) as usize {
            let t = k as f64 * dt;
            let (ol, or) = drive.odometry();
            let m = odo.measure(ol, or, &mut g);
            est.odometry(m.0, m.1);
            dead.odometry(m.0, m.1);
            suite.poll(t, &w, &mut st, drive.state.pose, &c, &mut g, &mut out);
            for e in out.drain(..) {
                est.apply(&e);
                if let Reading::Gps { pos } = e.reading {
                    g2 += pos.dist(drive.state.pose.pos).powi(2);
                    ng += 1;
                }
            }
            let (from, to) = (corners[leg % 4], corners[(leg + 1) % 4]);
            // the estimate with the measured track speeds
            let mut sensed = drive.state;
            sensed.pose = est.pose();
            sensed.v_left = (m.0 - last_odo.0) / dt;
            sensed.v_right = (m.1 - last_odo.1) / dt;
            last_odo = m;
            let cmd = track_to(&sensed, &drive.limits(), &dp, from, to);
            if cmd.phase == crate::sensing::drive::TrackPhase::Arrived {
                leg += 1;
            }
            drive.command(cmd.left, cmd.right);
            drive.step(dt);
            let e = est.pose().pos.dist(drive.state.pose.pos);
            e2 += e * e;
            emax = emax.max(e);
            h2 += wrap_angle(est.pose().heading - drive.state.pose.heading).powi(2);
            n += 1;
        }
        assert!(leg >= 4, "went round the square ({leg} legs)");
        let dead_err = dead.pose().pos.dist(drive.state.pose.pos);
        ((e2 / n as f64).sqrt(), (g2 / ng as f64).sqrt(), dead_err, (h2 / n as f64).sqrt(), emax)
    }

    #[test]
    fn estimator_beats_gps_and_dead_reckoning() {
        for seed in [1, 2, 3] {
            let (est, gps, dead, heading, worst) = drive_square(seed, 120.0);
            assert!(worst < 0.25, "seed {seed}: largest estimate error {worst} m");
            assert!((gps - 0.3 * 2f64.sqrt()).abs() < 0.05, "raw GPS RMS {gps}");
            assert!(est < 0.1, "seed {seed}: estimate RMS {est} m");
            assert!(est < gps / 4.0, "seed {seed}: estimate {est} vs GPS {gps}");
            assert!(heading.to_degrees() < 1.5, "seed {seed}: heading RMS {} deg", heading.to_degrees());
            // dead reckoning alone drifts further than the fused estimate strays
            assert!(dead > est, "seed {seed}: dead reckoning {dead} vs {est}");
        }
    }

    #[test]
    fn estimator_ideal_odometry_is_exact() {
        let c = t_config();
        let dp = DriveParams::default();
        let start = Pose::new(1.0, 2.0, 0.4);
        let mut drive = Drive::new(start, &c, &dp);
        let mut est = PoseEstimator::new(start, 0.9, EstimatorParams::default());
        est.odometry(0.0, 0.0);
        drive.command(0.3, 0.5);
        for _ in 0..500 {
            drive.step(0.01);
            let (l, r) = drive.odometry();
            est.odometry(l, r);
        }
        // exact once the speeds are constant; the ramp (0.5 s) is integrated at 10 ms
        assert!(est.pose().pos.dist(drive.state.pose.pos) < 1e-3);
        assert!(wrap_angle(est.pose().heading - drive.state.pose.heading).abs() < 1e-9);
        // gains: the compass pulls the short way round
        let mut e =
            PoseEstimator::new(Pose::new(0.0, 0.0, 3.0), 0.9, EstimatorParams { compass_gain: 0.5, gps_gain: 0.5 });
        e.compass(-3.0);
        assert!((e.pose().heading - wrap_angle(3.0 + 0.5 * (TAU - 6.0))).abs() < 1e-12);
        e.gps(v(2.0, 0.0));
        assert_eq!(e.pose().pos, v(1.0, 0.0));
    }

    #[test]
    fn params_serde_and_problems() {
        let p: SensorParams = toml::from_str("gps_rate = 1.0\n[noise]\ngps_sigma = 0.5\n").unwrap();
        assert_eq!(p.gps_rate, 1.0);
        assert_eq!(p.noise.gps_sigma, 0.5);
        assert_eq!(p.noise.compass_sigma_deg, 2.0);
        assert_eq!(p.sonar, SonarParams::default());
        assert!(toml::from_str::<SensorParams>("gps_rat = 1.0").is_err());
        let back: SensorParams = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        assert!(SensorParams::default().problems().is_empty());
        let bad = SonarParams { slot: 0.02, ..SonarParams::default() };
        assert_eq!(bad.problems().len(), 1, "{:?}", bad.problems());
        assert_eq!(SensorNoise { sonar_dropout: 1.5, ..SensorNoise::ideal() }.problems().len(), 1);
        assert!(EstimatorParams::default().problems().is_empty());
        assert_eq!(SensorNoise::default(), SensorNoise::realistic());
    }
}
