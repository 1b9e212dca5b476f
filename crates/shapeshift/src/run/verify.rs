//! The run auditor: checks a run record against its world, independently of the planner.
//!
//! It shares no code with the planner's step loop, the world's grid index or its clearance
//! queries: every obstacle and wall is checked against every step segment with kernels
//! written here.

use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::Scenario;
use crate::world::robot::Configuration;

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

/// How the auditor models the robot's body in each configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BodyModel {
    /// The configuration's oriented rectangle, `2 half_length` along the heading and
    /// `2 half_width` across, centred on the pose: the real robot (the default).
    #[default]
    Rectangle,
    /// A disc of radius `half_width` about the pose: the paper's model. The disc of every
    /// configuration fits inside its rectangle's width, so a disc-clean run may still hit.
    Disc,
}

/// Audits `record` against `scenario` with the robot's real bodies (see [`verify_with`]);
/// an empty list means the run is clean.
pub fn verify(scenario: &Scenario, record: &RunRecord) -> Vec<Violation> {
    verify_with(scenario, record, BodyModel::Rectangle)
}

/// The obstacles and walls in the auditor's own terms.
struct Audit {
    polys: Vec<Vec<P>>,
    boxes: Vec<(P, P)>,
    bounds: (P, P),
}

impl Audit {
    fn wall(&self, p: P) -> f64 {
        let (lo, hi) = self.bounds;
        (p.0 - lo.0).min(hi.0 - p.0).min(p.1 - lo.1).min(hi.1 - p.1)
    }
}

/// A body within this of an obstacle touches it (the turn check steps its rotation by
/// what the clearance allows, so it must stop somewhere short of zero).
const TOUCH: f64 = 1e-7;

/// The rotation steps one turn check may take before it gives up (a body grazing an
/// obstacle along an arc within [`TOUCH`] of it).
const MAX_TURN_CHECKS: usize = 100_000;

impl Audit {
    fn name(&self, k: Option<usize>) -> String {
        match k {
            Some(k) => format!("obstacle {}", k + 1),
            None => "a wall".into(),
        }
    }

    /// The disc model: the segment `a`-`b` keeps `hw` from everything.
    fn disc_motion(&self, a: P, b: P, hw: f64) -> Option<String> {
        let mut clear = self.wall(a).min(self.wall(b));
        let mut what = None;
        for (k, poly) in self.polys.iter().enumerate() {
            let c = seg_poly(a, b, poly);
            if c < clear {
                clear = c;
                what = Some(k);
            }
        }
        (clear < hw - 1e-9).then(|| {
            let kind = if clear <= 0.0 { "touches" } else { "comes too close to" };
            format!("{kind} {}: clearance {clear:.4} m < half-width {hw} m", self.name(what))
        })
    }

    /// The body model: turn in place at `from` to `to`'s heading, drive straight to `to`
    /// (the body sweeps the hull of its two places); `to` is `None` for the final pose
    /// (checked standing).
    fn body_motion(&self, from: (P, f64), to: Option<(P, f64)>, cfg: &Configuration) -> Option<String> {
        let (hl, hw) = (cfg.half_length, cfg.half_width);
        let in_cfg = |m: String| format!("{m} with the body of {}", cfg.name);
        let (p, h) = from;
        let Some((q, hq)) = to else {
            return self.turn(p, h, h, hl, hw).map(|m| in_cfg(format!("standing {m}")));
        };
        if let Some(m) = self.turn(p, h, hq, hl, hw) {
            return Some(in_cfg(format!("turning in place {m}")));
        }
        if dot(sub(q, p), sub(q, p)) < 1e-24 {
            return None;
        }
        let mut corners = Rect::new(p, hq, hl, hw).corners().to_vec();
        corners.extend(Rect::new(q, hq, hl, hw).corners());
        let (c, k) = self.convex_clearance(&convex_hull(corners));
        (c <= TOUCH).then(|| in_cfg(format!("driving straight touches {}", self.name(k))))
    }

    /// Turning in place at `c` from heading `h0` to `h1` by the smaller rotation. Steps the
    /// rotation by clearance / half-diagonal: no point of the body moves farther than that.
    fn turn(&self, c: P, h0: f64, h1: f64, hl: f64, hw: f64) -> Option<String> {
        let pi = std::f64::consts::PI;
        let mut total = (h1 - h0).rem_euclid(2.0 * pi);
        if total > pi {
            total -= 2.0 * pi;
        }
        let rho = (hl * hl + hw * hw).sqrt();
        let mut done = 0.0f64;
        for _ in 0..MAX_TURN_CHECKS {
            let heading = h0 + total.signum() * done;
            let (clear, k) = self.convex_clearance(&Rect::new(c, heading, hl, hw).corners());
            if clear <= TOUCH {
                return Some(format!(
                    "touches {} at heading {heading:.4} rad ({done:.4} of a {:.4} rad turn)",
                    self.name(k),
                    total.abs()
                ));
            }
            if done >= total.abs() {
                return None;
            }
            done = (done + clear / rho).min(total.abs());
        }
        Some(format!("turns within {TOUCH} m of an obstacle or a wall along its arc"))
    }

    /// Clearance of the convex polygon `hull` (counter-clockwise) from everything, and what
    /// is nearest (`None`: a wall).
    fn convex_clearance(&self, hull: &[P]) -> (f64, Option<usize>) {
        let mut clear = hull.iter().map(|&c| self.wall(c)).fold(f64::INFINITY, f64::min);
        let mut what = None;
        let (lo, hi) = bounding_box(hull);
        for (k, poly) in self.polys.iter().enumerate() {
            let (blo, bhi) = self.boxes[k];
            let gap = (blo.0 - hi.0).max(lo.0 - bhi.0).max(blo.1 - hi.1).max(lo.1 - bhi.1);
            if gap >= clear {
                continue;
            }
            let c = if inside(hull[0], poly) { 0.0 } else { convex_polygon(hull, poly) };
            if c < clear {
                clear = c;
                what = Some(k);
            }
        }
        (clear, what)
    }
}

/// Distance from the convex polygon `hull` (counter-clockwise) to the boundary of `poly`
/// (0 when they meet; `poly` wholly inside `hull` meets it too). For two convex shapes
/// apart, the nearest points include a vertex of one of them.
fn convex_polygon(hull: &[P], poly: &[P]) -> f64 {
    let inside_hull =
        |p: P| (0..hull.len()).all(|i| cross(sub(hull[(i + 1) % hull.len()], hull[i]), sub(p, hull[i])) >= 0.0);
    let mut best = f64::INFINITY;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if inside_hull(a) {
            return 0.0;
        }
        for j in 0..hull.len() {
            let (c, d) = (hull[j], hull[(j + 1) % hull.len()]);
            if seg_meet(a, b, c, d) {
                return 0.0;
            }
            best = best.min(point_seg(c, a, b)).min(point_seg(a, c, d));
        }
    }
    best
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
fn convex_hull(mut points: Vec<P>) -> Vec<P> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut hull: Vec<P> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        for &p in &points {
            while hull.len() >= start + 2
                && cross(sub(hull[hull.len() - 1], hull[hull.len() - 2]), sub(p, hull[hull.len() - 2])) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
        if pass == 0 {
            points.reverse();
        }
    }
    hull
}

/// The box around a polygon: lower-left and upper-right corners.
fn bounding_box(poly: &[P]) -> (P, P) {
    poly.iter().fold(((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY)), |(lo, hi), p| {
        ((lo.0.min(p.0), lo.1.min(p.1)), (hi.0.max(p.0), hi.1.max(p.1)))
    })
}

/// An oriented rectangle: centre, unit axis, half-length along it, half-width across.
struct Rect {
    c: P,
    u: P,
    hl: f64,
    hw: f64,
}

impl Rect {
    fn new(c: P, heading: f64, hl: f64, hw: f64) -> Rect {
        Rect { c, u: (heading.cos(), heading.sin()), hl, hw }
    }
    fn corners(&self) -> [P; 4] {
        let (u, v) = ((self.u.0 * self.hl, self.u.1 * self.hl), (-self.u.1 * self.hw, self.u.0 * self.hw));
        let c = self.c;
        [
            (c.0 - u.0 - v.0, c.1 - u.1 - v.1),
            (c.0 + u.0 - v.0, c.1 + u.1 - v.1),
            (c.0 + u.0 + v.0, c.1 + u.1 + v.1),
            (c.0 - u.0 + v.0, c.1 - u.1 + v.1),
        ]
    }
}

/// Audits `record` against `scenario`, the robot's body modelled by `body`; an empty list
/// means the run is clean.
///
/// The motion between two poses: at pose `i` the robot turns in place, by the smallest
/// rotation, until its axis lies along the segment to pose `i + 1` (a body is symmetric,
/// so it may drive either way along its axis), drives straight to pose `i + 1`, and there
/// turns in place to pose `i + 1`'s heading, all in pose `i`'s configuration. A
/// transformation is two poses at the same place: both bodies are checked standing there.
/// With [`BodyModel::Disc`] the headings play no part: each step's segment keeps the
/// half-width of its configuration from every obstacle and wall.
pub fn verify_with(scenario: &Scenario, record: &RunRecord, body: BodyModel) -> Vec<Violation> {
    let mut out = Vec::new();
    let mut bad = |step: Option<usize>, message: String| out.push(Violation { step, message });
    if record.steps.is_empty() {
        bad(None, "the record has no steps".into());
        return out;
    }
    start_problems(scenario, record, &mut bad);
    // a non-finite number ends the audit: what follows cannot be measured
    if let Some((length, transformations)) = audit_steps(scenario, record, body, &mut bad) {
        summary_problems(scenario, record, length, &transformations, &mut bad);
    }
    out
}

/// Where a violation goes: the step it is at, if any, and the message.
type Bad<'a> = dyn FnMut(Option<usize>, String) + 'a;

/// A change of configuration the steps make: at step, from, to.
type Change = (usize, String, String);

impl Audit {
    /// The scenario's obstacles and walls.
    fn of(scenario: &Scenario) -> Audit {
        let polys: Vec<Vec<P>> =
            scenario.world.obstacles.iter().map(|o| o.points.iter().map(|p| (p.x, p.y)).collect()).collect();
        let b = scenario.world.bounds;
        Audit {
            boxes: polys.iter().map(|p| bounding_box(p)).collect(),
            polys,
            bounds: ((b.min.x, b.min.y), (b.max.x, b.max.y)),
        }
    }
}

/// The first step is the scenario's start, at time 0, in the initial configuration, and
/// the record claims the scenario's configurations.
fn start_problems(scenario: &Scenario, record: &RunRecord, bad: &mut Bad) {
    let allowed = &scenario.configurations;
    let s0 = &record.steps[0];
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
}

/// Every step: finite, in a configuration of the robot that the scenario allows, not back
/// in time, changing configuration only standing, no longer than [`MAX_STEP`], and its
/// motion to the next clear of obstacles and walls for `body`. Returns the path's length
/// and the changes of configuration, `None` at a non-finite number.
fn audit_steps(scenario: &Scenario, record: &RunRecord, body: BodyModel, bad: &mut Bad) -> Option<(f64, Vec<Change>)> {
    let audit = Audit::of(scenario);
    let steps = &record.steps;
    let mut length = 0.0;
    let mut transformations = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        if ![s.t, s.x, s.y, s.heading].iter().all(|v| v.is_finite()) {
            bad(Some(i), "non-finite number".into());
            return None;
        }
        if !configuration_allowed(scenario, i, &s.configuration, bad) {
            continue;
        }
        if i > 0 {
            if let Some(change) = change_problems(&steps[i - 1], s, i, bad) {
                transformations.push(change);
            }
        }
        let here = (s.x, s.y);
        let seg_end = steps.get(i + 1).map_or(here, |n| (n.x, n.y));
        let len = ((seg_end.0 - here.0).powi(2) + (seg_end.1 - here.1).powi(2)).sqrt();
        length += len;
        if len > MAX_STEP + 1e-9 {
            bad(Some(i), format!("step of {len:.4} m is longer than {MAX_STEP} m"));
        }
        let Some(cfg) = scenario.robot.get(&s.configuration) else { continue };
        let next = steps.get(i + 1).map(|n| ((n.x, n.y), n.heading));
        let problem = match body {
            BodyModel::Disc => audit.disc_motion(here, seg_end, cfg.half_width),
            BodyModel::Rectangle => audit.body_motion((here, s.heading), next, cfg),
        };
        if let Some(message) = problem {
            let seg = if i + 1 < steps.len() { format!("segment to step {}", i + 1) } else { "final pose".into() };
            bad(Some(i), format!("{seg} {message}"));
        }
    }
    Some((length, transformations))
}

/// Whether step `i`'s configuration `name` is one of the robot's and allowed by the
/// scenario (else a violation).
fn configuration_allowed(scenario: &Scenario, i: usize, name: &str, bad: &mut Bad) -> bool {
    if scenario.robot.get(name).is_none() {
        let known: Vec<&str> = scenario.robot.configurations.iter().map(|c| c.name.as_str()).collect();
        bad(Some(i), format!("configuration {name:?} is not one of the robot's ({})", known.join(", ")));
        return false;
    }
    if !scenario.configurations.iter().any(|c| c == name) {
        bad(Some(i), format!("configuration {name} is not allowed here"));
        return false;
    }
    true
}

/// From step `prev` to step `s` (number `i`): time does not run backwards, and a change
/// of configuration (returned) is made standing: a new pose at the same place.
fn change_problems(prev: &Step, s: &Step, i: usize, bad: &mut Bad) -> Option<Change> {
    if s.t < prev.t {
        bad(Some(i), format!("time runs backwards: {} after {}", s.t, prev.t));
    }
    if s.configuration == prev.configuration {
        return None;
    }
    let moved = ((s.x - prev.x).powi(2) + (s.y - prev.y).powi(2)).sqrt();
    if moved > 1e-9 {
        bad(
            Some(i),
            format!(
                "changes configuration from {} to {} while moving ({moved:.4} m from step {}): \
                 a transformation is made standing",
                prev.configuration,
                s.configuration,
                i - 1
            ),
        );
    }
    Some((i, prev.configuration.clone(), s.configuration.clone()))
}

/// What the record claims of the whole run against its steps: the transformations (the
/// steps' `transformations`), the escapes' steps, the path length (`length`), the travel
/// time, and the target reached within the tolerance.
fn summary_problems(scenario: &Scenario, record: &RunRecord, length: f64, transformations: &[Change], bad: &mut Bad) {
    let steps = &record.steps;
    // the pose where the robot changes is checked for the new configuration by its
    // outgoing segment, and for the old one by the incoming segment
    let claimed: Vec<Change> = record.transformations.iter().map(|t| (t.step, t.from.clone(), t.to.clone())).collect();
    if claimed != transformations {
        bad(None, format!("transformations listed {:?} but the steps change at {:?}", claimed, transformations));
    }
    for e in &record.escapes {
        if e.step >= steps.len() {
            bad(None, format!("an escape at step {} but the record has {} steps", e.step, steps.len()));
        }
    }
    if record.path_length.is_nan() || (length - record.path_length).abs() > 1e-6 * length.max(1.0) {
        bad(None, format!("path_length {} but the steps add up to {length}", record.path_length));
    }
    let last = steps.last().unwrap();
    if record.travel_time.is_nan() || (record.travel_time - last.t).abs() > 1e-9 * last.t.max(1.0) {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Step;

    /// A 10 m square with a small box 0.6-0.8 m from (5, 5) at 45 degrees, the robot in L
    /// only (0.8 m half-length, 0.18 m half-width).
    fn box_world() -> Scenario {
        let text = "name = \"box\"\nbounds = [0.0, 0.0, 10.0, 10.0]\nstart = [5.0, 5.0]\ngoal = [9.0, 9.0]\n\
                    configurations = [\"L\"]\n\
                    [[obstacles]]\npoints = [[5.45, 5.45], [5.6, 5.45], [5.6, 5.6], [5.45, 5.6]]\n";
        Scenario::from_toml(text, "box").unwrap()
    }

    fn step(t: f64, x: f64, y: f64, heading: f64) -> Step {
        Step { t, x, y, heading, configuration: "L".into() }
    }

    fn record(steps: Vec<Step>) -> RunRecord {
        RunRecord::from_steps("box", "paper", vec!["L".into()], 0, Outcome::Stuck, steps, vec![])
    }

    #[test]
    fn a_long_body_swinging_its_end_into_an_obstacle_while_turning_is_rejected() {
        let sc = box_world();
        // standing at heading 0 and at a quarter turn both clear the box; the turn between
        // sweeps the body's end through it
        let rec = record(vec![
            step(0.0, 5.0, 5.0, 0.0),
            step(1.0, 5.0, 5.0, std::f64::consts::FRAC_PI_2),
            step(2.0, 5.0, 5.4, std::f64::consts::FRAC_PI_2),
        ]);
        let v = verify(&sc, &rec);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].step, Some(0));
        assert!(v[0].message.contains("turning in place touches obstacle 1"), "{}", v[0]);
        // the paper's disc turns anywhere
        assert!(verify_with(&sc, &rec, BodyModel::Disc).is_empty());
        // turning the other way round (through 3 quarters) keeps clear of the box
        let rec = record(vec![step(0.0, 5.0, 5.0, 0.0), step(1.0, 5.0, 5.0, -std::f64::consts::FRAC_PI_2)]);
        assert!(verify(&sc, &rec).is_empty(), "{:?}", verify(&sc, &rec));
    }

    #[test]
    fn driving_sideways_sweeps_the_hull_of_both_places() {
        let sc = box_world();
        // heading 0, sliding up past the box: its two places clear the box, the hull not
        let rec = record(vec![step(0.0, 5.0, 5.0, 0.0), step(1.0, 5.0, 5.4, 0.0)]);
        let v = verify(&sc, &rec);
        assert!(v.iter().any(|x| x.message.contains("driving straight touches obstacle 1")), "{v:?}");
    }

    #[test]
    fn the_hull_and_the_box_distance_are_exact() {
        let hull = convex_hull(vec![(0.0, 0.0), (2.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 2.0), (1.0, 0.5)]);
        assert_eq!(hull, vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]);
        let square = [(3.0, 0.0), (4.0, 0.0), (4.0, 1.0), (3.0, 1.0)];
        assert!((convex_polygon(&hull, &square) - 1.0).abs() < 1e-12);
        let inside = [(0.5, 0.5), (0.6, 0.5), (0.6, 0.6)];
        assert_eq!(convex_polygon(&hull, &inside), 0.0);
    }

    /// A 10 m square with one box, the robot in `configs` (L: 0.8 m half-length, 0.18 m
    /// half-width; T: 0.40 and 0.45).
    fn world_with(configs: &str, bx: [f64; 4]) -> Scenario {
        let text = format!(
            "name = \"box\"\nbounds = [0.0, 0.0, 10.0, 10.0]\nstart = [5.0, 5.0]\ngoal = [9.0, 9.0]\n\
             start_heading = 0.0\nconfigurations = {configs}\n\
             [[obstacles]]\npoints = [[{0}, {1}], [{2}, {1}], [{2}, {3}], [{0}, {3}]]\n",
            bx[0], bx[1], bx[2], bx[3]
        );
        Scenario::from_toml(&text, "box").unwrap()
    }

    fn rec_of(configs: &[&str], steps: Vec<Step>) -> RunRecord {
        let c = configs.iter().map(|s| s.to_string()).collect();
        RunRecord::from_steps("box", "paper", c, 0, Outcome::Stuck, steps, vec![])
    }

    fn at(t: f64, x: f64, cfg: &str) -> Step {
        Step { t, x, y: 5.0, heading: 0.0, configuration: cfg.into() }
    }

    #[test]
    fn a_transformation_pose_is_checked_for_both_bodies() {
        // a box 0.3 m above the robot: L's 0.18 m half-width fits, T's 0.45 m does not
        let sc = world_with("[\"L\", \"T\"]", [4.5, 5.3, 5.5, 5.5]);
        let ok = rec_of(&["L", "T"], vec![at(0.0, 5.0, "L"), at(1.0, 5.2, "L")]);
        assert!(verify(&sc, &ok).is_empty(), "{:?}", verify(&sc, &ok));
        let into_t = rec_of(&["L", "T"], vec![at(0.0, 5.0, "L"), at(3.0, 5.0, "T")]);
        let v = verify(&sc, &into_t);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].step, Some(1));
        assert!(v[0].message.contains("with the body of T"), "{}", v[0]);
        // a box 0.6 m ahead: T's 0.40 m half-length fits, L's 0.8 m does not (the old
        // body is checked where it stands, the new one where it starts from)
        let sc = world_with("[\"T\", \"L\"]", [5.6, 4.9, 5.8, 5.1]);
        let into_l = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(3.0, 5.0, "L"), at(4.0, 4.6, "L")]);
        let v = verify(&sc, &into_l);
        assert!(!v.is_empty() && v.iter().all(|x| x.step == Some(1)), "{v:?}");
        assert!(v[0].message.contains("with the body of L"), "{}", v[0]);
        let stay_t = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(1.0, 4.8, "T")]);
        assert!(verify(&sc, &stay_t).is_empty(), "{:?}", verify(&sc, &stay_t));
    }

    #[test]
    fn a_change_of_configuration_while_moving_is_rejected() {
        let sc = world_with("[\"T\", \"L\"]", [8.0, 8.0, 8.5, 8.5]);
        let rec = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(1.0, 4.7, "L"), at(2.0, 4.5, "L")]);
        let v = verify(&sc, &rec);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].step, Some(1));
        assert!(v[0].message.contains("from T to L while moving"), "{}", v[0]);
        // standing, then moving, is clean
        let rec = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(3.0, 5.0, "L"), at(4.0, 4.5, "L")]);
        assert!(verify(&sc, &rec).is_empty(), "{:?}", verify(&sc, &rec));
    }

    #[test]
    fn a_configuration_the_robot_lacks_is_named_with_its_step() {
        let sc = world_with("[\"T\", \"L\"]", [8.0, 8.0, 8.5, 8.5]);
        let rec = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(1.0, 5.0, "X"), at(2.0, 4.5, "X")]);
        let v = verify(&sc, &rec);
        assert!(v.iter().any(|x| x.step == Some(1) && x.message.contains("\"X\" is not one of the robot's")), "{v:?}");
        assert!(v.iter().any(|x| x.step == Some(2)), "{v:?}");
        // one the robot has but the scenario does not allow
        let rec = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(1.0, 5.0, "d")]);
        let v = verify(&sc, &rec);
        assert!(v.iter().any(|x| x.step == Some(1) && x.message.contains("d is not allowed")), "{v:?}");
    }

    #[test]
    fn an_escape_beyond_the_steps_is_rejected() {
        let sc = world_with("[\"T\", \"L\"]", [8.0, 8.0, 8.5, 8.5]);
        let mut rec = rec_of(&["T", "L"], vec![at(0.0, 5.0, "T"), at(1.0, 4.7, "T")]);
        rec.escapes.push(crate::record::Escape {
            step: 7,
            reason: "oscillation".into(),
            generations: 0,
            evaluations: 0,
            via_points: vec![],
            best_fitness: vec![],
        });
        let v = verify(&sc, &rec);
        assert!(v.iter().any(|x| x.message.contains("escape at step 7")), "{v:?}");
    }
}
