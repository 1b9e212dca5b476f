//! The body route: the navigator's commands on the whole memory, carried out, and their fallbacks.

use super::{MainControl, MainEvent, State};
use crate::baselines::body_reference::BodyReferenceOptions;
use crate::geometry::{body_rect, distance2_rect_segment, drive_rect, wrap_angle, OrientedRect, Pose, Vec2};
use crate::perception::SonarMemory;
use crate::record::Outcome;
use crate::run::navigator::{Command, Navigator};
use crate::run::oracle::RunOptions;
use crate::scenario::Scenario;
use crate::sensing::can::Message;
use std::f64::consts::FRAC_PI_2;

#[cfg(doc)]
use super::super::SonarHeuristics;
use super::super::SonarOptions;

/// The body route's part of the main control module: the navigator and what it said.
pub(super) struct BodyDrive<'w> {
    nav: Navigator<'w>,
    /// See [`SonarOptions::route_margin`].
    margin: f64,
    /// The navigator's command being carried out (it hands each out once).
    pursuit: Option<Pursuit>,
    /// The last pose the navigator handed out (estimate's frame).
    last: Option<Pose>,
    /// Until the robot has travelled this far, the route plans on the memory's recent
    /// hits only (a way it found closed by what it saw earlier), metres.
    short_memory_until: f64,
    /// Until the robot has travelled this far, the route keeps only the recovery margin
    /// (no path kept the full one), metres.
    low_margin_until: f64,
    /// Plans in a row that found no path (each episode looks around once).
    failures: usize,
    /// Scratch: the memory's obstacles handed to the navigator.
    segments: Vec<(Vec2, Vec2)>,
    /// Cells (their centres, local frame) no ranger had looked through that a refused
    /// command would have brought inside its body's margin ([`MainControl::unlooked_reach`]):
    /// obstacles to the route until a ranger looks through them, the robot stands on them
    /// or it has travelled to `suspects_until`.
    suspects: Vec<Vec2>,
    /// See `suspects`, metres of travel.
    suspects_until: f64,
    /// Until the robot has travelled this far, no command is refused for unlooked space
    /// (no path avoided the suspects), metres.
    unlooked_ok_until: f64,
}

/// A command of the navigator being carried out.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pursuit {
    /// Change to this configuration, standing.
    Transform(usize),
    /// Turn in place to this heading (local frame), then look (`look`: the turn was more
    /// than [`SonarHeuristics::look_turn_deg`]; the rangers face a new way).
    Turn { heading: f64, look: bool },
    /// Drive straight from `from` to `to` (local frame), arriving with `heading`.
    Drive { from: Vec2, to: Vec2, heading: f64 },
}

/// The body route's search gives up after this many states (a plan on the sonar memory's
/// many small openings can otherwise take seconds).
const BODY_EXPANSIONS: usize = 400_000;
/// The body route's heuristic weight (weighted A*: paths at most this much longer than
/// the lattice's shortest, found expanding far fewer states).
const BODY_HEURISTIC_WEIGHT: f64 = 1.0;

/// After this many plans in a row without a path, the body route gives up.
const BODY_FAILURES: usize = 6;
/// How far the robot travels on a fallback (the recovery margin, recent hits only) before
/// the route plans on the whole memory with its full margin again, metres.
const FALLBACK_TRAVEL: f64 = 2.0;
/// An unlooked cell this near a hit the memory holds is the surface's own (the band in
/// front of a surface that no free sector reaches, [`crate::perception::MemoryParams::free_tolerance`]):
/// the route already keeps its margin from the hit, metres.
const SURFACE_BAND: f64 = 0.1;
/// An unlooked cell farther than this from every hit the memory holds is open space the
/// rangers have not reached, not the unseen part of something they found, metres.
const NEAR_KNOWN: f64 = 0.7;
/// Commands refused for unlooked space per plan, at most; the next is carried out.
const REFUSALS: usize = 3;
/// Refused commands' cells stay obstacles for this much travel, metres (and after no path avoided
/// them, nothing is refused for this much travel).
const SUSPECT_TRAVEL: f64 = 1.0;

impl<'w> BodyDrive<'w> {
    /// The body route of a run on `scenario` with `opts`, before its first plan: the
    /// navigator of [`body_route_navigator`].
    pub(super) fn new(scenario: &'w Scenario, opts: &RunOptions, so: &SonarOptions) -> Self {
        let margin = so.route_margin;
        let nav = body_route_navigator(scenario, opts, so);
        BodyDrive {
            nav,
            margin,
            pursuit: None,
            last: None,
            short_memory_until: f64::NEG_INFINITY,
            low_margin_until: f64::NEG_INFINITY,
            failures: 0,
            segments: Vec::new(),
            suspects: Vec::new(),
            suspects_until: f64::NEG_INFINITY,
            unlooked_ok_until: f64::NEG_INFINITY,
        }
    }
}

/// The navigator as the sonar run's body route ([`SonarOptions::body_route`]) sets it up
/// for `scenario` with `opts`: keeping [`SonarOptions::route_margin`] (and where it has room
/// [`SonarOptions::route_room`]), pricing narrow bodies at
/// [`SonarOptions::route_narrow_cost`], searching within the body route's budget of
/// states, with no step budget of its own (the run keeps its own). Hand it the sonar
/// memory through [`Navigator::step_memory`] to see what the route would do.
///
/// # Panics
/// When `scenario` is not valid (the sonar run validates it first).
pub fn body_route_navigator<'w>(scenario: &'w Scenario, opts: &RunOptions, so: &SonarOptions) -> Navigator<'w> {
    let margin = so.route_margin;
    let nav_opts = RunOptions { max_steps: Some(usize::MAX / 2), ..opts.clone() };
    let mut nav = Navigator::new(scenario, &nav_opts).expect("the scenario was validated");
    nav.set_margin(margin);
    nav.set_narrow_cost(so.route_narrow_cost);
    // the memory's obstacles move by centimetres from plan to plan: only what
    // comes within half the margin of the path blocks it
    nav.set_check_margin(Some(0.5 * margin));
    nav.set_body_search(BodyReferenceOptions {
        max_expansions: BODY_EXPANSIONS,
        heuristic_weight: BODY_HEURISTIC_WEIGHT,
        room: so.route_room,
        room_cost: so.route_room_cost,
        horizon: Some(so.route_horizon),
        ..BodyReferenceOptions::default()
    });
    nav.set_replan_ahead(so.route_replan_ahead);
    nav
}

impl<'w> MainControl<'w> {
    /// One planning step on the body route: the memory brought up to date, the command
    /// being carried out continued until done, else the navigator asked for the next one
    /// on the whole memory, and its answer turned into the next state (a change of
    /// configuration, a turn in place, a tracked drive, the end). When no path keeps the
    /// margin through what the memory holds, the route tries the recovery margin, then
    /// the memory's recent hits only, then the robot looks around and plans again; it
    /// gives up after [`BODY_FAILURES`] plans in a row so.
    pub(super) fn plan_body(&mut self, now: f64, out: &mut Vec<Message>) {
        let est = self.est.pose();
        self.clear_footprint(now);
        self.gather(now, None);
        self.plans += 1;
        self.events.push(MainEvent::Planned { config: self.config, estimate: est });
        if self.plans > self.max_steps {
            self.finish(Outcome::Timeout);
            return;
        }
        self.extend_trail(self.local.pos);
        let Some(mut body) = self.body.take() else { return };
        match body.pursuit {
            Some(p) if !self.pursuit_done(&p) => {
                if self.drive_blocked(&est, &p, &body) {
                    // what the rangers report now lies across the rest of the drive
                    body.pursuit = None;
                    body.nav.replan();
                    self.state = State::Stop;
                } else {
                    self.pursue(now, p, out);
                }
                self.body = Some(body);
                return;
            }
            Some(Pursuit::Turn { heading, look: true }) => {
                // turned to a new way: the front rangers look along it first
                body.pursuit = Some(Pursuit::Turn { heading, look: false });
                self.state = State::Look { until: now + self.look_time };
                self.body = Some(body);
                return;
            }
            _ => body.pursuit = None,
        }
        let mut cmd = self.next_command(now, &est, &mut body);
        for _ in 0..REFUSALS {
            if cmd.outcome.is_some() || self.travelled < body.unlooked_ok_until {
                break;
            }
            let unlooked = self.unlooked_reach(now, &est, &cmd, &body);
            if unlooked.is_empty() {
                break;
            }
            // a command whose body newly reaches space no ranger has looked through near
            // what the memory holds: that space is an obstacle to the route until seen
            // (the route goes round, or changes body where it has looked)
            body.suspects.extend(unlooked);
            body.suspects_until = self.travelled + SUSPECT_TRAVEL;
            body.nav.replan();
            cmd = self.next_command(now, &est, &mut body);
        }
        match cmd.outcome {
            Some(Outcome::Reached) => {
                if self.moving() {
                    self.state = State::Stop;
                } else {
                    self.finish(Outcome::Reached);
                }
            }
            Some(Outcome::Timeout) => self.finish(Outcome::Timeout),
            Some(o) => {
                body.failures += 1;
                if body.failures >= BODY_FAILURES {
                    let why = body.nav.reason().unwrap_or("no path");
                    self.reason = Some(format!(
                        "{BODY_FAILURES} plans in a row found no path over the sonar memory, looking around \
                         (or waiting) between them: {why}"
                    ));
                    self.finish(o);
                } else if self.moving() {
                    self.state = State::Stop;
                } else {
                    // look around (the rangers fill holes and clear phantoms), then plan again
                    let h = est.heading;
                    let quarters = [1.0, 2.0, 3.0, 4.0].map(|k| h + k * FRAC_PI_2);
                    self.state = if self.turns_clear(&quarters) {
                        State::LookAround { turned: 0.0, last_heading: self.local.heading }
                    } else {
                        State::Look { until: now + 2.0 * self.look_time.max(self.params.dt) }
                    };
                }
            }
            None => {
                body.failures = 0;
                let pursuit = pursuit_of(&cmd, body.last, &est, &self.local, self.look_turn);
                if let Some(next) = cmd.next {
                    body.last = Some(next);
                }
                body.pursuit = pursuit;
                match pursuit {
                    Some(p) => self.pursue(now, p, out),
                    None => self.state = State::Look { until: now + self.params.dt },
                }
            }
        }
        self.body = Some(body);
    }

    /// The navigator's next command on the memory, with the fallbacks of
    /// [`MainControl::plan_body`] when it finds no path.
    fn next_command(&mut self, now: f64, est: &Pose, body: &mut BodyDrive) -> Command {
        let floor = self.recovery_margin.min(body.margin);
        if self.travelled >= body.low_margin_until && body.nav.margin() < body.margin {
            // back to the full margin once clear of where it could not be kept
            if self.clearance_at(est, body) >= body.margin + 0.005 {
                body.nav.set_margin(body.margin);
                body.nav.replan();
            }
        }
        if self.travelled >= body.short_memory_until && body.short_memory_until.is_finite() {
            body.short_memory_until = f64::NEG_INFINITY;
            body.nav.replan();
        }
        let mut tries = 0;
        loop {
            let recall = self.travelled >= body.short_memory_until;
            self.memory_snapshot(now, recall, est, floor, body);
            // where the robot stands closer than the margin (spill beside it, drift), the
            // route keeps what it has there, down to the recovery margin
            let here = self.clearance_at(est, body);
            if here < body.nav.margin() + 0.005 {
                body.nav.set_margin((here - 0.005).clamp(floor, body.margin));
                body.low_margin_until = body.low_margin_until.max(self.travelled + 0.3);
            }
            let cfg = self.config;
            // the memory's points and the estimate are finite and the configuration is an
            // allowed one; were they not, the robot would stop
            let stop = Command { transform: None, next: None, outcome: Some(Outcome::Stuck) };
            let cmd = body.nav.step_memory(est, cfg, &body.segments).unwrap_or(stop);
            let failed = matches!(cmd.outcome, Some(Outcome::Unreachable | Outcome::Stuck));
            if failed && !body.suspects.is_empty() {
                // no way round the unlooked space: the route takes it as free again, and
                // does not refuse a command for unlooked space until the robot has moved on
                body.suspects.clear();
                body.unlooked_ok_until = self.travelled + SUSPECT_TRAVEL;
                body.nav.replan();
                continue;
            }
            if !failed || tries >= 2 {
                return cmd;
            }
            tries += 1;
            if body.nav.margin() > floor {
                // a way closed by a few centimetres (a narrow gap and the memory's spill
                // at its edges): keep everything seen, closer to it
                body.nav.set_margin(floor);
                body.low_margin_until = self.travelled + FALLBACK_TRAVEL;
            } else if recall {
                // a way closed by what the robot saw a while ago: plan on what it sees now
                body.short_memory_until = self.travelled + FALLBACK_TRAVEL;
            } else {
                return cmd;
            }
        }
    }

    /// The whole memory's obstacles (recalled over `recall_lifetime` with `recall`, else
    /// its recent hits only), world coordinates, into `body.segments`, less those within
    /// `floor` of the body where the robot stands (it is there: spill or drift).
    fn memory_snapshot(&mut self, now: f64, recall: bool, est: &Pose, floor: f64, body: &mut BodyDrive) {
        let offset = est.pos - self.local.pos;
        let region = self.world.bounds.inflated(1.0);
        self.segs.clear();
        self.memory.segments(now, &region, offset, recall, &mut self.segs);
        let cfg = &self.allowed[self.config];
        let rect = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        let f2 = floor * floor;
        body.segments.clear();
        body.segments.extend(
            self.segs.iter().filter(|&&(_, a, b)| distance2_rect_segment(&rect, a, b) > f2).map(|&(_, a, b)| (a, b)),
        );
        // the unlooked space a refused command would have covered, until looked at
        if self.travelled >= body.suspects_until {
            body.suspects.clear();
        }
        let memory = &self.memory;
        body.suspects.retain(|&p| !memory.looked(p));
        body.segments.extend(
            body.suspects
                .iter()
                .map(|&p| (p + offset, p + offset + Vec2::new(1e-3, 0.0)))
                .filter(|&(a, b)| distance2_rect_segment(&rect, a, b) > f2),
        );
        // arcs laid across a corridor after the robot went down it would close the way back
        body.segments = self.off_trail(offset, &body.segments).0;
        // the planner's view again (turns_clear, scans)
        self.gather(now, None);
    }

    /// The cells (centres, local frame) that `cmd`'s body with the route's margin would newly
    /// reach beyond the body where the robot stands (a change of configuration standing: the
    /// new body; a drive: the body swept to the next pose), that no ranger has looked
    /// through and the robot never stood on, near what the memory holds ([`SURFACE_BAND`],
    /// [`NEAR_KNOWN`]): most likely the unseen part of a surface the rangers found (a
    /// wider body's sides, which the narrower body's side rangers do not look along; a
    /// stretch of wall that gave no echo). None for a turn in place or the end. `est` is the
    /// estimate the command was planned from.
    fn unlooked_reach(&self, now: f64, est: &Pose, cmd: &Command, body: &BodyDrive) -> Vec<Vec2> {
        let here = self.local;
        let from = &self.allowed[self.config];
        let m = body.nav.margin();
        let grow = 0.5 * self.memory.params().cell;
        // the cells whose centres the new body's margin reaches (grown by half a cell: a
        // cell it overlaps), but not the current body's
        let reach = match (cmd.transform, cmd.next) {
            (Some(c), _) => {
                let to = &self.allowed[c];
                body_rect(here.pos, here.heading, to.half_length + m + grow, to.half_width + m + grow)
            }
            (None, Some(next)) => {
                let to = next.pos - (est.pos - here.pos);
                if to.dist(here.pos) < 1e-6 {
                    return vec![];
                }
                drive_rect(here.pos, to, from.half_length + m + grow, from.half_width + m + grow)
            }
            (None, None) => return vec![],
        };
        let now_rect = body_rect(here.pos, here.heading, from.half_length + m + 0.01, from.half_width + m + 0.01);
        let mut out = unlooked_near_hits(&self.memory, now, &reach, &now_rect);
        out.retain(|&p| !body.suspects.iter().any(|&s| (s - p).norm2() < 1e-6));
        out
    }

    /// The body's clearance from `body.segments` where the robot stands, metres.
    fn clearance_at(&self, est: &Pose, body: &BodyDrive) -> f64 {
        let cfg = &self.allowed[self.config];
        let rect = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        body.segments.iter().map(|&(a, b)| distance2_rect_segment(&rect, a, b)).fold(f64::INFINITY, f64::min).sqrt()
    }

    /// Whether the rest of the drive `p` (from the estimate `est`) comes within the
    /// recovery margin of what the memory holds in the visibility field now, where that is
    /// not already so close to the body where it stands (spill beside it).
    fn drive_blocked(&self, est: &Pose, p: &Pursuit, body: &BodyDrive) -> bool {
        let Pursuit::Drive { to, .. } = *p else { return false };
        let offset = est.pos - self.local.pos;
        let cfg = &self.allowed[self.config];
        let m = self.recovery_margin.min(body.margin);
        let m2 = m * m;
        let here = body_rect(est.pos, est.heading, cfg.half_length, cfg.half_width);
        let swept = crate::geometry::drive_rect(est.pos, to + offset, cfg.half_length, cfg.half_width);
        self.segs
            .iter()
            .any(|&(_, a, b)| distance2_rect_segment(&swept, a, b) <= m2 && distance2_rect_segment(&here, a, b) > m2)
    }

    /// Whether the command `p` has been carried out.
    fn pursuit_done(&self, p: &Pursuit) -> bool {
        match *p {
            Pursuit::Transform(c) => self.config == c,
            Pursuit::Turn { heading: h, .. } => {
                wrap_angle(h - self.local.heading).abs() <= self.drive_params.heading_tolerance_deg.to_radians() + 1e-3
                    && !self.moving()
            }
            Pursuit::Drive { from, to, .. } => {
                let d = to - from;
                let u = if d.norm() > 1e-9 { d * (1.0 / d.norm()) } else { return true };
                (to - self.local.pos).dot(u) <= self.drive_params.arrive_tolerance + 1e-6
            }
        }
    }

    /// Carries out (or goes on carrying out) the command `p`.
    fn pursue(&mut self, now: f64, p: Pursuit, out: &mut Vec<Message>) {
        match p {
            Pursuit::Transform(c) => self.change_configuration(c, out),
            Pursuit::Turn { heading: h, .. } => {
                self.state = if self.moving() { State::Stop } else { State::Turn { heading: h } };
            }
            Pursuit::Drive { to, heading, .. } => {
                self.track_step(now, to, heading);
            }
        }
    }
}

/// The centres of `memory`'s cells (local frame) inside `reach` and outside `here` that
/// no ranger has looked through and the robot never stood on, farther than
/// [`SURFACE_BAND`] from every hit alive at `now` and within [`NEAR_KNOWN`] of one.
fn unlooked_near_hits(memory: &SonarMemory, now: f64, reach: &OrientedRect, here: &OrientedRect) -> Vec<Vec2> {
    let region = reach.aabb();
    let centre = (region.min + region.max) * 0.5;
    let radius = 0.5 * (region.max - region.min).norm() + NEAR_KNOWN;
    let hits: Vec<Vec2> = memory.hits_near(now, centre, radius).into_iter().map(|h| h.0).collect();
    if hits.is_empty() {
        return vec![];
    }
    memory
        .unlooked_in(&region)
        .into_iter()
        .filter(|&p| reach.contains(p) && !here.contains(p))
        .filter(|&p| {
            let near = hits.iter().map(|&h| (h - p).norm2()).fold(f64::INFINITY, f64::min);
            near > SURFACE_BAND * SURFACE_BAND && near <= NEAR_KNOWN * NEAR_KNOWN
        })
        .collect()
}

/// What carrying out the navigator's command `cmd` means for the robot standing at `local`
/// (odometry frame) with the estimate `est`, the navigator's last pose handed out being
/// `last`: a change of configuration, a turn in place (and a look when larger than
/// `look_turn`, radians), a drive, or nothing. A next pose where the last one was (on a
/// path being followed) or where the estimate is (a new plan starts at the robot) is a
/// turn in place; the estimate moves with each fix while the robot stands, so the two
/// differ after a plan.
fn pursuit_of(cmd: &Command, last: Option<Pose>, est: &Pose, local: &Pose, look_turn: f64) -> Option<Pursuit> {
    let from = last.unwrap_or(*est);
    match (cmd.transform, cmd.next) {
        (Some(c), _) => Some(Pursuit::Transform(c)),
        (None, Some(next)) if next.pos.dist(from.pos) < 1e-6 || next.pos.dist(est.pos) < 1e-6 => {
            let heading = wrap_angle(local.heading + (next.heading - est.heading));
            let look = wrap_angle(heading - local.heading).abs() > look_turn;
            Some(Pursuit::Turn { heading, look })
        }
        (None, Some(next)) => {
            Some(Pursuit::Drive { from: local.pos, to: next.pos - (est.pos - local.pos), heading: next.heading })
        }
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn next(x: f64, y: f64, heading: f64) -> Command {
        Command { transform: None, next: Some(Pose::new(x, y, heading)), outcome: None }
    }

    #[test]
    fn a_new_plans_turn_at_the_estimate_is_a_turn_though_the_last_pose_was_elsewhere() {
        // the estimate moved by 5 cm since the last pose handed out (a fix while standing)
        let last = Some(Pose::new(8.19, 11.85, -1.17));
        let est = Pose::new(8.175, 11.832, -1.172);
        let local = Pose::new(1.0, 2.0, -1.1);
        let p = pursuit_of(&next(8.175, 11.832, 0.32), last, &est, &local, 0.5);
        let Some(Pursuit::Turn { heading, look }) = p else { panic!("{p:?}") };
        assert!((heading - (-1.1 + 0.32 + 1.172)).abs() < 1e-12 && look);
        // and from the last pose handed out, as on a path being followed
        let p = pursuit_of(&next(8.19, 11.85, -1.0), last, &est, &local, 0.5);
        assert!(matches!(p, Some(Pursuit::Turn { look: false, .. })), "{p:?}");
    }

    /// A wall at x = 2 seen by rangers 0.5 m in front of it, but for a stretch of it that
    /// gave no echo: the stretch is unlooked near the hits, so a body reaching into it
    /// meets suspects; one reaching only where the rangers looked does not.
    #[test]
    fn a_stretch_of_wall_without_echo_is_suspect_where_a_body_would_reach_it() {
        use crate::geometry::Aabb;
        use crate::perception::MemoryParams;
        let bounds = Aabb { min: Vec2::new(-1.0, -3.0), max: Vec2::new(4.0, 3.0) };
        let mut memory = SonarMemory::new(bounds, MemoryParams::default());
        let half = 15f64.to_radians();
        for k in -20..=20 {
            let y = 0.1 * k as f64;
            if y.abs() < 0.45 {
                continue; // no echo
            }
            for t in [0.0, 0.1] {
                memory.insert(t, Vec2::new(1.5, y), Vec2::new(1.0, 0.0), half, Some(0.5));
            }
        }
        // and one from farther off, whose cone looks through the space before the wall
        for t in [0.0, 0.1] {
            memory.insert(t, Vec2::new(0.5, 1.0), Vec2::new(1.0, 0.0), half, Some(1.5));
        }
        let here = body_rect(Vec2::new(1.0, 0.0), 0.0, 0.2, 0.2);
        let into_hole = body_rect(Vec2::new(1.95, 0.0), 0.0, 0.2, 0.2);
        let suspects = unlooked_near_hits(&memory, 0.2, &into_hole, &here);
        assert!(!suspects.is_empty());
        assert!(suspects.iter().all(|p| into_hole.contains(*p) && !here.contains(*p)));
        let near_hits = memory.hits(0.2);
        for p in &suspects {
            let d = near_hits.iter().map(|h| h.dist(*p)).fold(f64::INFINITY, f64::min);
            assert!(d > SURFACE_BAND && d <= NEAR_KNOWN, "{p:?} at {d}");
        }
        // short of the wall, where the cones looked
        let looked = body_rect(Vec2::new(1.6, 1.0), 0.0, 0.1, 0.1);
        assert_eq!(unlooked_near_hits(&memory, 0.2, &looked, &here), vec![]);
    }

    #[test]
    fn a_next_pose_elsewhere_is_a_drive_in_the_odometry_frame() {
        let est = Pose::new(5.0, 5.0, 0.0);
        let local = Pose::new(1.0, 2.0, 0.1);
        let p = pursuit_of(&next(5.5, 5.0, 0.0), None, &est, &local, 0.5);
        assert_eq!(p, Some(Pursuit::Drive { from: local.pos, to: Vec2::new(1.5, 2.0), heading: 0.0 }));
        let change = Command { transform: Some(2), next: None, outcome: None };
        assert_eq!(pursuit_of(&change, None, &est, &local, 0.5), Some(Pursuit::Transform(2)));
    }
}
