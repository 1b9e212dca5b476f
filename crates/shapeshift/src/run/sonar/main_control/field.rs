//! The field step: the planner's step on the memory, scans and probes, back-offs, traps and escapes.

use super::{MainControl, MainEvent, State};
use crate::geometry::{wrap_angle, Pose, Vec2};
use crate::planning::escape::{DistanceField, EscapeFollow, EscapeProblem, FollowStep};
use crate::planning::planner;
use crate::record::{Escape, Outcome};
use crate::sensing::can::Message;
use std::f64::consts::{FRAC_PI_2, PI};

#[cfg(doc)]
use super::super::SonarHeuristics;

/// A gap counts as looked through when a cone carved the cell beyond its middle within
/// this many seconds.
const PROBE_SEEN: f64 = 30.0;
/// A gap is looked at again, from anywhere, only after this many seconds.
const PROBE_AGAIN: f64 = 60.0;

/// Back-offs (each one planned step retraced) in a row before "no move" counts as a trap.
const MAX_BACKOFFS: usize = 6;
/// Where the robot planned its last steps from, kept for backing off: at most this many.
pub(super) const PATH_BACK: usize = 32;

impl<'w> MainControl<'w> {
    /// One planning step: the memory brought up to date, the planner asked for a step on
    /// what it holds, and the answer turned into the next state (a final step, a scan or a
    /// probe, a change of configuration, a turn in place, a back-off or a tracked step).
    pub(super) fn plan(&mut self, now: f64, out: &mut Vec<Message>) {
        if self.body.is_some() {
            self.plan_body(now, out);
            return;
        }
        let est = self.est.pose();
        let offset = est.pos - self.local.pos;
        self.clear_footprint(now);
        self.gather(now, None);
        self.extend_path_back();
        self.plans += 1;
        self.events.push(MainEvent::Planned { config: self.config, estimate: est });
        if self.plans > self.max_steps {
            self.finish(Outcome::Timeout);
            return;
        }
        if est.pos.dist(self.goal) <= self.goal_tolerance && self.final_step(now, &est, offset) {
            return;
        }
        let via = self.follow.as_ref().and_then(|f| f.aim(est.pos, &self.params.escape));
        let mut r = self.step_toward(&est, via);
        if self.scan_or_probe(now, &est, offset, via, &r) {
            return;
        }
        self.keep_width(&mut r);
        if r.config != self.config {
            self.change_configuration(r.config, out);
            return;
        }
        if self.turn_in_place(&r, &est) {
            return;
        }
        let trapped = match r.next.filter(|n| n.pos.dist(est.pos) >= 0.03) {
            None => {
                if self.back_off(now) {
                    return;
                }
                Some("no move")
            }
            Some(next) => {
                if !self.track_step(now, next.pos - offset, next.heading) {
                    return;
                }
                None
            }
        };
        self.after_step(now, est.pos, trapped);
    }

    /// Adds where the robot plans from to [`MainControl::path_back`] when it has moved 3 cm
    /// or more since the last point, keeping the last [`PATH_BACK`] points.
    fn extend_path_back(&mut self) {
        if self.path_back.back().is_none_or(|p| p.dist(self.local.pos) >= 0.03) {
            if self.path_back.len() >= PATH_BACK {
                self.path_back.pop_front();
            }
            self.path_back.push_back(self.local.pos);
        }
    }

    /// Within the goal tolerance: tracks the planner's final step onto the target, if it
    /// has one (`true`).
    fn final_step(&mut self, now: f64, est: &Pose, offset: Vec2) -> bool {
        let Some(last) = self.planner.final_step_sensed(est, self.config, Some(&self.segs)) else {
            return false;
        };
        self.state = State::Track {
            from: self.local.pos,
            to: last.pos - offset,
            since: now,
            look: false,
            last: true,
            reverse: false,
        };
        true
    }

    /// The planner's step from `est` toward `via` (or the target). When it aims at where
    /// the robot stands (the middle of a gap it has reached), it is asked again to head on
    /// beyond it, toward the via-point or the target.
    fn step_toward(&mut self, est: &Pose, via: Option<Vec2>) -> planner::StepResult {
        let r = self.planner.step_sensed(est, self.config, via, Some(&self.segs));
        if r.next.is_some_and(|n| n.pos.dist(est.pos) < 0.03) && r.config == self.config {
            let beyond = via.filter(|v| v.dist(est.pos) > 0.3).unwrap_or(self.goal);
            return self.planner.step_sensed(est, self.config, Some(beyond), Some(&self.segs));
        }
        r
    }

    /// Starts a probe of a suspected gap, or else a scan toward the aim, when one is due and
    /// its turns are clear (stopping first if the robot moves); `true` when it does.
    fn scan_or_probe(
        &mut self,
        now: f64,
        est: &Pose,
        offset: Vec2,
        via: Option<Vec2>,
        r: &planner::StepResult,
    ) -> bool {
        let probe = self.probe_due(now, est.pos, offset);
        let scan = probe
            .map(|p| (p.0, Some(p.1)))
            .or_else(|| self.scan_due(est.pos, via.unwrap_or(self.goal), r).map(|h| (h, None)));
        let Some((headings, probed)) = scan.filter(|(h, _)| self.turns_clear(h)) else {
            return false;
        };
        if self.moving() {
            self.state = State::Stop;
            return true;
        }
        match probed {
            Some(m) => {
                self.probed.retain(|&(_, t)| now - t < PROBE_AGAIN);
                self.probed.push((m, now));
                self.probes += 1;
            }
            None => self.scans += 1,
        }
        self.last_scan = self.travelled;
        self.state = State::Scan { headings, k: 0, until: None };
        true
    }

    /// Widens back only some way on from the last change of configuration: what the
    /// rangers measure differs from one configuration to the next, so the choice could
    /// flip back and forth on the spot. The move was cleared for the wider configuration,
    /// so it is clear for this one too.
    fn keep_width(&self, r: &mut planner::StepResult) {
        if r.config != self.config
            && self.allowed[r.config].half_width > self.allowed[self.config].half_width
            && self.travelled - self.last_transform < self.widen_after
        {
            r.config = self.config;
        }
    }

    /// A step of less than 3 cm (where the robot stands: a wider configuration's step kept
    /// for this one, or the middle of a gap it has reached) is no move; tracking it would
    /// turn toward an arbitrary heading and plan again on the spot, and the trap detector,
    /// fed by real steps only, would never see it. When such a step turns the robot
    /// (onto a narrow gap's centre line), it turns in place (`true`).
    fn turn_in_place(&mut self, r: &planner::StepResult, est: &Pose) -> bool {
        let Some(n) = r.next.filter(|n| n.pos.dist(est.pos) < 0.03 && wrap_angle(n.heading - est.heading).abs() > 0.05)
        else {
            return false;
        };
        if self.moving() {
            self.state = State::Stop;
        } else {
            self.state = State::Turn { heading: wrap_angle(self.local.heading + (n.heading - est.heading)) };
        }
        true
    }

    /// No move: backs off along the path the robot came by, one step at a time (where the
    /// robot has been is free, and its disc turns in place anywhere), `true`. After
    /// [`MAX_BACKOFFS`] in a row, or with no way back, it looks for a tick instead
    /// (`false`: it is trapped).
    fn back_off(&mut self, now: f64) -> bool {
        self.backoffs += 1;
        let back = self.back_off_point(self.local.pos).filter(|_| self.backoffs <= MAX_BACKOFFS);
        match back.and_then(|b| self.back_off_way(b).map(|reverse| (b, reverse))) {
            Some((back, reverse)) => {
                self.state =
                    State::Track { from: self.local.pos, to: back, since: now, look: false, last: false, reverse };
                true
            }
            _ => {
                self.backoffs = 0;
                self.state = State::Look { until: now + self.params.dt };
                false
            }
        }
    }

    /// The headings of a scan toward `aim` from `pos` when one is due (see
    /// [`SonarHeuristics::scan_range`]), given the planner's answer `r`: each points one
    /// front ranger at the nearest remembered point toward the aim.
    fn scan_due(&self, pos: Vec2, aim: Vec2, r: &planner::StepResult) -> Option<[f64; 2]> {
        let range = self.scan_range?;
        if self.travelled - self.last_scan < self.scan_every || aim.dist(pos) < 0.5 {
            return None;
        }
        let bearing = (aim - pos).angle();
        let heads_for_aim = r.config == self.config
            && r.next.is_some_and(|n| {
                let d = n.pos - pos;
                d.norm() >= 0.03 && wrap_angle(d.angle() - bearing).abs() <= 75f64.to_radians()
            });
        if heads_for_aim {
            return None;
        }
        let window = 25f64.to_radians();
        let mut nearest = f64::INFINITY;
        for &(_, a, b) in &self.segs {
            let q = crate::geometry::closest_point_segment(pos, a, b);
            for p in [q, a, b] {
                let d = p.dist(pos);
                if d <= range && d < nearest && d > 1e-9 && wrap_angle((p - pos).angle() - bearing).abs() <= window {
                    nearest = d;
                }
            }
        }
        if !nearest.is_finite() {
            return None;
        }
        Some(self.look_headings(bearing, nearest))
    }

    /// The two headings that point the left and then the right front ranger at a point
    /// `d` ahead on `bearing` (the rangers sit about a half-width off the centre line).
    fn look_headings(&self, bearing: f64, d: f64) -> [f64; 2] {
        let off = self.allowed[self.config].half_width.atan2(d.max(0.3));
        [bearing - off, bearing + off]
    }

    /// The headings of a look at a suspected gap ([`SonarHeuristics::probe_range`]), and
    /// the gap's middle.
    fn probe_due(&self, now: f64, pos: Vec2, offset: Vec2) -> Option<([f64; 2], Vec2)> {
        let range = self.probe_range?;
        let cos_front = self.probe_front.cos();
        let to_goal = self.goal - pos;
        let mut best: Option<(f64, Vec2)> = None;
        for (p, q) in self.planner.open_gaps() {
            let m = (p + q) * 0.5;
            let d = m.dist(pos);
            if !(0.3..=range).contains(&d) || to_goal.dot(m - pos) <= 0.0 {
                continue;
            }
            let mut n = (q - p).perp().normalized();
            if n.dot(m - pos) < 0.0 {
                n = n * -1.0;
            }
            // in front of the gap: the robot within probe_front_deg of its normal
            if n.dot((m - pos).normalized()) < cos_front {
                continue;
            }
            if self.memory.seen_since(m + n * 0.15 - offset, now - PROBE_SEEN) {
                continue;
            }
            if self.probed.iter().any(|&(pm, t)| pm.dist(m) < 0.4 && now - t < PROBE_AGAIN) {
                continue;
            }
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, m));
            }
        }
        let (d, m) = best?;
        let bearing = (m - pos).angle();
        Some((self.look_headings(bearing, d), m))
    }

    /// Where the robot planned from before it came to `pos` (odometry frame), taken off
    /// [`MainControl::path_back`]: the straight way back to it is the step the robot took
    /// from there, which its body swept. (A point of the trail farther back would be
    /// joined to `pos` by a chord that can cut a corner the robot drove round: backing out
    /// of a narrow channel along it, the robot would leave the channel through the corner
    /// of its mouth.)
    fn back_off_point(&mut self, pos: Vec2) -> Option<Vec2> {
        while self.path_back.back().is_some_and(|p| p.dist(pos) < 0.05) {
            self.path_back.pop_back();
        }
        self.path_back.pop_back()
    }

    /// Trap detection and escapes after a step (as [`crate::run::oracle`] does, on the memory).
    fn after_step(&mut self, now: f64, pos: Vec2, mut trapped: Option<&'static str>) {
        let esc = self.params.escape.clone();
        if esc.enabled {
            self.visits.visit(pos, 1);
        }
        // the trail is kept in the odometry frame, as the memory is: where the robot has
        // been is free relative to what it sensed, not to the GPS-corrected estimate
        self.extend_trail(self.local.pos);
        let d = pos.dist(self.goal);
        if d < self.best - 0.05 {
            self.best = d;
            self.since_best = 0;
        } else {
            self.since_best += 1;
        }
        // the escape's cost-to-go keeps the widest configuration's clearance: the memory's
        // walls have holes where no ranger looked, and these must not look like ways out;
        // its via-points keep the narrowest one's (the robot stands that close to walls)
        let widest = self.allowed.iter().map(|c| c.half_width).fold(0.0, f64::max);
        let narrowest = self.allowed.iter().map(|c| c.half_width).fold(f64::INFINITY, f64::min);
        let clearance = widest + self.params.safety_margin;
        let via_clearance = narrowest + self.params.safety_margin;
        let mut rebuild = false;
        if let Some(f) = self.follow.as_mut() {
            let step = f.advance(pos, d, trapped.is_some(), &esc);
            rebuild = step == FollowStep::NeedField;
            let guided = f.guided();
            if step == FollowStep::Done {
                self.follow = None;
                self.detector.reset();
                self.since_best = 0;
            } else if guided && self.detector.update(pos, d, &esc) == Some("oscillation") {
                // as in the oracle loop: going away from the target is expected while
                // guided round a trap, so only oscillation counts
                trapped = Some("oscillation while guided");
            }
        } else if esc.enabled && trapped.is_none() {
            trapped = self.detector.update(pos, d, &esc);
        }
        if rebuild {
            let field = self.distance_field(now, clearance);
            if let Some(f) = self.follow.as_mut() {
                f.set_field(field);
            }
        }
        let can_escape = esc.enabled && self.escapes < esc.max_escapes;
        if self.since_best == 0 {
            self.looked_for_trap = false;
        }
        if trapped.is_some()
            && !self.looked_for_trap
            && (self.travelled - self.last_look_around.0 >= self.look_around_every
                || now - self.last_look_around.1 >= 20.0)
        {
            // first look around: a phantom in a blind spot may be all that holds it
            self.last_look_around = (self.travelled, now);
            self.looked_for_trap = true;
            let h = self.est.pose().heading;
            let quarters = [1.0, 2.0, 3.0, 4.0].map(|k| h + k * FRAC_PI_2);
            // only where the body can make the whole turn
            if self.turns_clear(&quarters) {
                self.detector.reset();
                self.state = State::LookAround { turned: 0.0, last_heading: self.local.heading };
                return;
            }
        }
        if let Some(why) = trapped {
            if !can_escape {
                self.finish(Outcome::Stuck);
                return;
            }
            let (segments, trail) = self.escape_inputs(now);
            self.visits.visit(pos, 10);
            let field =
                DistanceField::build_with_trail(self.world, &segments, self.goal, clearance, esc.field_cells, &trail);
            let problem = EscapeProblem {
                trail: &trail,
                field: Some(&field),
                from: pos,
                goal: self.goal,
                segments: &segments,
                world: self.world,
                clearance: via_clearance,
                memory: &self.visits,
                params: &esc,
            };
            let res = problem.solve(&mut self.rng);
            let via = problem.via_points(&res.best);
            self.events.push(MainEvent::Escaped(Escape::from_ga(0, why, &res, &via)));
            self.escapes += 1;
            self.follow = Some(EscapeFollow::new(via, d));
            self.detector.reset();
            self.since_best = 0;
        } else if self.since_best >= self.params.stuck_window && !can_escape {
            self.finish(Outcome::Stuck);
        }
    }

    /// How to drive back to `back` (local frame): backing up (`Some(true)`) or forward
    /// (`Some(false)`), whichever needs the smaller turn in place that the body can make;
    /// `None` when it can make neither.
    fn back_off_way(&self, back: Vec2) -> Option<bool> {
        if !self.bodies {
            // a disc turns anywhere: forward, as the paper's robot does
            return Some(false);
        }
        let d = back - self.local.pos;
        if d.norm() < 1e-9 {
            return None;
        }
        let facing = |reverse: bool| if reverse { wrap_angle(d.angle() + PI) } else { d.angle() };
        let turn = |reverse: bool| wrap_angle(facing(reverse) - self.local.heading).abs();
        let first = turn(true) <= turn(false);
        let est = self.est.pose().heading - self.local.heading;
        [first, !first].into_iter().find(|&reverse| self.turns_clear(&[facing(reverse) + est]))
    }

    fn distance_field(&mut self, now: f64, clearance: f64) -> DistanceField {
        let (segments, trail) = self.escape_inputs(now);
        let cells = self.params.escape.field_cells;
        DistanceField::build_with_trail(self.world, &segments, self.goal, clearance, cells, &trail)
    }
}
