//! Every planner coefficient in one struct, with documented defaults.

use crate::validate::{require_non_negative, require_positive};
use serde::{Deserialize, Serialize};

/// The planner's coefficients. Every field can be overridden from a scenario's `[planner]`
/// table; unknown keys there are an error. The paper gives none of the field's numbers:
/// the defaults are ours, chosen so that a gap the robot fits is downhill to enter
/// (`w2` exceeds the steepest axial rise of two repulsions at a gap of half-width 0.2 m)
/// and the repulsion is negligible beyond about 2 m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Eq. 1 amplitude `w1` of the repulsion. Default 1.0.
    pub w1: f64,
    /// Eq. 1 decay `c1`, per square metre. Default 4.0.
    pub c1: f64,
    /// Eq. 1 offset `a`, square metres. Default 0.0.
    pub a: f64,
    /// Eq. 3 attraction gain `w2`, per metre, beyond 6 m of the target. Default 3.0.
    pub w2: f64,
    /// Eq. 3 factor `k1` within (3, 6] m of the target. Default 1.5.
    pub k1: f64,
    /// Eq. 3 factor `k2` within 3 m of the target. Default 2.0.
    pub k2: f64,
    /// Eq. 3 as a continuous potential (true: the bands set the slope, so the penalty has
    /// no step at 3 m and 6 m) or exactly as printed (false: `k * w2 * d_a`, which jumps
    /// at the band edges). Default true.
    pub attraction_continuous: bool,
    /// Table 1 margin `Δd1`, metres. Default 0.05.
    pub delta_d1: f64,
    /// Table 1 margin `Δd2`, metres. Default 0.15.
    pub delta_d2: f64,
    /// Control period, seconds: a step is `speed * dt` long (at most `max_step`). Default 0.5.
    pub dt: f64,
    /// Longest step, metres (the run record allows 0.5). Default 0.5.
    pub max_step: f64,
    /// Number of candidate headings per step, spread evenly over the full circle. Default 32.
    pub candidates: usize,
    /// Visibility field length along the heading, metres. Default 8.0.
    pub field_length: f64,
    /// Visibility field width across the heading, metres. Default 4.0.
    pub field_width: f64,
    /// How far the field reaches behind the robot's centre, metres: the field runs from
    /// `field_rear` behind to `field_length - field_rear` ahead, centred across. Default 1.0.
    pub field_rear: f64,
    /// Extra clearance the planner keeps beyond the half-width, metres. Default 0.02.
    pub safety_margin: f64,
    /// How many of the nearest visible obstacles are paired up to find gaps. Default 4.
    pub gap_obstacles: usize,
    /// Gaps are sought only between obstacles within this distance of the robot, metres. Default 3.0.
    pub gap_radius: f64,
    /// How far ahead a gap is looked for to switch configuration before entering it, metres. Default 1.5.
    pub lookahead: f64,
    /// Extra clearance needed before switching back to a wider configuration, metres. Default 0.1.
    pub widen_margin: f64,
    /// Obstacles farther than this from the robot are left out of the penalty, metres
    /// (their repulsion is below `w1 * exp(-c1 * cutoff^2)`, 1.2e-4 w1 with the defaults). Default 1.5.
    pub repulsion_cutoff: f64,
    /// How many of the nearest visible obstacles repel: 2 is eq. 6-7 (`F_rmax = F_r1 + F_r2`,
    /// the two nearest, which the robot passes between); 0 sums every obstacle within
    /// `repulsion_cutoff` (eq. 5). Default 2.
    pub repulsion_obstacles: usize,
    /// Keep the current sub-goal unless another route is shorter by this much, metres. Default 0.5.
    pub route_hysteresis: f64,
    /// How many of the shortest candidate routes are tested for a clear way each step
    /// (bounds the work in clutter). Default 24.
    pub route_candidates: usize,
    /// A full route search runs every this many steps; in between the robot keeps its
    /// sub-goal while that is clear (1 = every step). Default 4.
    pub route_period: usize,
    /// Extra cost, metres, of a route round the other side of what blocks the way than the
    /// side the robot has committed to (so it does not dither between the two). Default 4.0.
    pub side_commitment: f64,
    /// Steps without getting closer to the target than before, after which the run is
    /// declared stuck. Default 150.
    pub stuck_window: usize,
    /// Upper bound on steps; reaching it ends the run as `timeout`. Default 5000.
    pub max_steps: usize,
    /// Local-minimum detection and the GA escape (`[planner.escape]`).
    pub escape: crate::planning::escape::EscapeParams,
    /// The route over what was sensed (`[planner.route]`).
    pub route: crate::planning::route::RouteParams,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            w1: 1.0,
            c1: 4.0,
            a: 0.0,
            w2: 3.0,
            k1: 1.5,
            k2: 2.0,
            attraction_continuous: true,
            delta_d1: 0.05,
            delta_d2: 0.15,
            dt: 0.5,
            max_step: 0.5,
            candidates: 32,
            field_length: 8.0,
            field_width: 4.0,
            field_rear: 1.0,
            safety_margin: 0.02,
            gap_obstacles: 4,
            gap_radius: 3.0,
            lookahead: 1.5,
            widen_margin: 0.1,
            repulsion_cutoff: 1.5,
            repulsion_obstacles: 2,
            route_hysteresis: 0.5,
            side_commitment: 4.0,
            route_candidates: 24,
            route_period: 4,
            stuck_window: 150,
            max_steps: 5000,
            escape: Default::default(),
            route: Default::default(),
        }
    }
}

impl PlannerParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let pos = [
            ("w1", self.w1),
            ("c1", self.c1),
            ("w2", self.w2),
            ("k1", self.k1),
            ("k2", self.k2),
            ("dt", self.dt),
            ("max_step", self.max_step),
            ("field_length", self.field_length),
            ("field_width", self.field_width),
            ("repulsion_cutoff", self.repulsion_cutoff),
            ("lookahead", self.lookahead),
            ("gap_radius", self.gap_radius),
        ];
        require_positive(&mut out, "planner.", &pos);
        let nonneg = [
            ("a", self.a),
            ("delta_d1", self.delta_d1),
            ("delta_d2", self.delta_d2),
            ("field_rear", self.field_rear),
            ("safety_margin", self.safety_margin),
            ("widen_margin", self.widen_margin),
            ("route_hysteresis", self.route_hysteresis),
            ("side_commitment", self.side_commitment),
        ];
        require_non_negative(&mut out, "planner.", &nonneg);
        if self.max_step > 0.5 {
            out.push(format!("planner.max_step must be at most 0.5 m (the run record's limit), got {}", self.max_step));
        }
        if self.field_rear >= self.field_length {
            out.push("planner.field_rear must be less than planner.field_length".into());
        }
        if self.candidates < 4 || self.candidates > 720 {
            out.push(format!("planner.candidates must be 4 to 720, got {}", self.candidates));
        }
        if self.gap_obstacles < 2 || self.gap_obstacles > 32 {
            out.push(format!("planner.gap_obstacles must be 2 to 32, got {}", self.gap_obstacles));
        }
        if self.max_steps == 0 || self.max_steps > MAX_STEPS_LIMIT {
            out.push(format!("planner.max_steps must be 1 to {MAX_STEPS_LIMIT}, got {}", self.max_steps));
        }
        if self.route_period == 0 {
            out.push("planner.route_period must be at least 1".into());
        }
        if self.route_candidates == 0 {
            out.push("planner.route_candidates must be at least 1".into());
        }
        out.extend(self.escape.problems());
        out.extend(self.route.problems());
        if self.stuck_window == 0 {
            out.push("planner.stuck_window must be at least 1".into());
        }
        out
    }

    /// How far around the robot the field surely sees: an obstacle within this distance
    /// of the robot's centre is inside the field whatever the heading.
    pub fn sure_sight(&self) -> f64 {
        self.field_rear.min(self.field_width / 2.0).min(self.field_length - self.field_rear)
    }
}

/// The most control steps a run may be given (`planner.max_steps`, `plan --max-steps`).
pub const MAX_STEPS_LIMIT: usize = 10_000_000;
