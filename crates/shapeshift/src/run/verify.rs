//! The run auditor: checks a run record against its world, independently of the planner.
//!
//! It shares no code with the planner's step loop, the world's grid index or its clearance
//! queries: every obstacle and wall is checked against every step segment with kernels
//! written here.

use crate::record::{Outcome, RunRecord};
use crate::scenario::Scenario;

/// The longest step a run record may contain, metres.
pub const MAX_STEP: f64 = 0.5;

/// One thing wrong with a run record.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The step it concerns, where there is one.
    pub step: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.step {
            Some(s) => write!(f, "step {s}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

type P = (f64, f64);

fn sub(a: P, b: P) -> P {
    (a.0 - b.0, a.1 - b.1)
}
fn dot(a: P, b: P) -> f64 {
    a.0 * b.0 + a.1 * b.1
}
fn cross(a: P, b: P) -> f64 {
    a.0 * b.1 - a.1 * b.0
}

/// Distance from point `p` to segment `a`-`b`, by projection.
fn point_seg(p: P, a: P, b: P) -> f64 {
    let ab = sub(b, a);
    let ap = sub(p, a);
    let len2 = dot(ab, ab);
    let t = if len2 == 0.0 { 0.0 } else { (dot(ap, ab) / len2).clamp(0.0, 1.0) };
    let c = (a.0 + ab.0 * t, a.1 + ab.1 * t);
    ((p.0 - c.0).powi(2) + (p.1 - c.1).powi(2)).sqrt()
}

/// Whether two segments cross or touch.
fn seg_meet(a: P, b: P, c: P, d: P) -> bool {
    let o1 = cross(sub(b, a), sub(c, a));
    let o2 = cross(sub(b, a), sub(d, a));
    let o3 = cross(sub(d, c), sub(a, c));
    let o4 = cross(sub(d, c), sub(b, c));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let within =
        |p: P, q: P, r: P| r.0 >= p.0.min(q.0) && r.0 <= p.0.max(q.0) && r.1 >= p.1.min(q.1) && r.1 <= p.1.max(q.1);
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

/// Crossing-number test.
fn inside(p: P, poly: &[P]) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            c = !c;
        }
    }
    c
}

/// Clearance of segment `a`-`b` from a solid polygon.
fn seg_poly(a: P, b: P, poly: &[P]) -> f64 {
    if inside(a, poly) || inside(b, poly) {
        return 0.0;
    }
    let n = poly.len();
    let mut d = f64::INFINITY;
    for i in 0..n {
        let (c, e) = (poly[i], poly[(i + 1) % n]);
        if seg_meet(a, b, c, e) {
            return 0.0;
        }
        d = d.min(point_seg(a, c, e)).min(point_seg(b, c, e)).min(point_seg(c, a, b)).min(point_seg(e, a, b));
    }
    d
}

/// Audits `record` against `scenario`; an empty list means the run is clean.
pub fn verify(scenario: &Scenario, record: &RunRecord) -> Vec<Violation> {
    let mut out = Vec::new();
    let mut bad = |step: Option<usize>, message: String| out.push(Violation { step, message });
    let steps = &record.steps;
    if steps.is_empty() {
        bad(None, "the record has no steps".into());
        return out;
    }
    let polys: Vec<Vec<P>> =
        scenario.world.obstacles.iter().map(|o| o.points.iter().map(|p| (p.x, p.y)).collect()).collect();
    let b = scenario.world.bounds;
    let wall = |p: P| (p.0 - b.min.x).min(b.max.x - p.0).min(p.1 - b.min.y).min(b.max.y - p.1);
    let allowed = &scenario.configurations;
    let half_width = |name: &str| scenario.robot.get(name).map(|c| c.half_width);

    // start pose and configuration
    let s0 = &steps[0];
    if (s0.x - scenario.start.x).abs() > 1e-9 || (s0.y - scenario.start.y).abs() > 1e-9 {
        bad(
            Some(0),
            format!(
                "starts at ({}, {}), not at the scenario's start ({}, {})",
                s0.x, s0.y, scenario.start.x, scenario.start.y
            ),
        );
    }
    if s0.t != 0.0 {
        bad(Some(0), format!("starts at t = {}, not 0", s0.t));
    }
    if allowed.first() != Some(&s0.configuration) {
        bad(
            Some(0),
            format!(
                "starts in configuration {}, not the initial {}",
                s0.configuration,
                allowed.first().cloned().unwrap_or_default()
            ),
        );
    }
    if record.configurations != *allowed {
        bad(None, format!("claims configurations {:?}, the scenario allows {:?}", record.configurations, allowed));
    }

    let mut length = 0.0;
    let mut transformations = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        if ![s.t, s.x, s.y, s.heading].iter().all(|v| v.is_finite()) {
            bad(Some(i), "non-finite number".into());
            return out;
        }
        if !allowed.contains(&s.configuration) {
            bad(Some(i), format!("configuration {} is not allowed here", s.configuration));
            continue;
        }
        if i > 0 {
            if s.t < steps[i - 1].t {
                bad(Some(i), format!("time runs backwards: {} after {}", s.t, steps[i - 1].t));
            }
            if s.configuration != steps[i - 1].configuration {
                transformations.push((i, steps[i - 1].configuration.clone(), s.configuration.clone()));
            }
        }
        let here = (s.x, s.y);
        let (seg_end, cfg_name) = match steps.get(i + 1) {
            Some(n) => ((n.x, n.y), &s.configuration),
            None => (here, &s.configuration),
        };
        let len = ((seg_end.0 - here.0).powi(2) + (seg_end.1 - here.1).powi(2)).sqrt();
        length += len;
        if len > MAX_STEP + 1e-9 {
            bad(Some(i), format!("step of {len:.4} m is longer than {MAX_STEP} m"));
        }
        let Some(hw) = half_width(cfg_name) else { continue };
        let mut clear = wall(here).min(wall(seg_end));
        let mut what = String::from("a wall");
        for (k, poly) in polys.iter().enumerate() {
            let c = seg_poly(here, seg_end, poly);
            if c < clear {
                clear = c;
                what = format!("obstacle {}", k + 1);
            }
        }
        if clear < hw - 1e-9 {
            let kind = if clear <= 0.0 { "touches" } else { "comes too close to" };
            let seg = if i + 1 < steps.len() { format!("segment to step {}", i + 1) } else { "final pose".into() };
            bad(Some(i), format!("{seg} {kind} {what}: clearance {clear:.4} m < half-width {hw} m of {cfg_name}"));
        }
    }
    // transformations: the pose where the robot changes is checked for the new configuration
    // by its outgoing segment above, and for the old one by the incoming segment.
    let claimed: Vec<(usize, String, String)> =
        record.transformations.iter().map(|t| (t.step, t.from.clone(), t.to.clone())).collect();
    if claimed != transformations {
        bad(None, format!("transformations listed {:?} but the steps change at {:?}", claimed, transformations));
    }
    if (length - record.path_length).abs() > 1e-6 * length.max(1.0) {
        bad(None, format!("path_length {} but the steps add up to {length}", record.path_length));
    }
    let last = steps.last().unwrap();
    if (record.travel_time - last.t).abs() > 1e-9 * last.t.max(1.0) {
        bad(None, format!("travel_time {} but the last step is at t = {}", record.travel_time, last.t));
    }
    let to_goal = ((last.x - scenario.goal.x).powi(2) + (last.y - scenario.goal.y).powi(2)).sqrt();
    if record.outcome == Outcome::Reached && to_goal > scenario.goal_tolerance + 1e-9 {
        bad(
            Some(steps.len() - 1),
            format!(
                "claims the target reached but ends {to_goal:.3} m from it (tolerance {})",
                scenario.goal_tolerance
            ),
        );
    }
    out
}
