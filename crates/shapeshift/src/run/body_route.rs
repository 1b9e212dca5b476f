//! The body route: the shortest path of the robot's real bodies over what it remembers,
//! unknown space free, replanned when something newly sensed comes near it.
//!
//! The path is the body-aware reference's lattice search
//! ([`crate::baselines::body_reference::search`]) run on a world made of the remembered
//! obstacle edges (each a two-point obstacle) inside the known walls, from the robot's
//! pose and configuration: turns in place, straight drives and transformations standing,
//! each checked with the oriented rectangles keeping the safety margin. A metre in a
//! narrower body costs a little more ([`crate::planning::route::RouteParams::narrow_cost`]),
//! so the path keeps the widest body that fits, as Table 1 does. Between its corners the
//! path is driven straight wherever the body reaches the later corner clear
//! ([`BodyReferenceOptions::shortcut`], `[planner.route] shortcut`). The robot follows the
//! path pose by pose; a newly sensed edge within the margin of the bodies along the rest
//! of it makes it plan again from where it stands. An edge elsewhere cannot lengthen the
//! path, so it stays the shortest over memory. When the search goes through every state
//! the memory leaves open without reaching the target, again on a lattice of half the
//! spacing, and again from a few places a short straight drive along the heading away
//! (lattices anchored there), no allowed body can get there through what was sensed (up
//! to that resolution).
//!
//! With a horizon ([`BodyRoute::with_horizon`]) the search's estimate, and its price of the
//! way beyond, is the narrowest disc's cost to the target from a field the route keeps
//! from one plan to the next (`baselines::disc_field`): between two plans only what the
//! newly sensed edges block is searched again.

use crate::baselines::body_reference::{
    search_kept, BodyPath, BodyReferenceOptions, BodyTask, NoBodyPath, SearchScratch,
};
use crate::baselines::DiscField;
use crate::geometry::{distance2_point_segment, distance2_rect_segment, drive_rect, Aabb, Pose, Vec2};
use crate::world::robot::Configuration;
use crate::world::{BodyClearance, Obstacle, World};

/// The drives along the heading, in lattice spacings, from whose ends the whole way is
/// searched again before the target counts as closed.
const SHIFTS: [f64; 4] = [0.3, -0.3, 0.6, -0.6];

/// What the robot must reach: the target and the bodies it may take.
#[derive(Clone, Copy, Debug)]
pub struct BodyGoal<'a> {
    /// The target.
    pub goal: Vec2,
    /// How near counts as there, metres.
    pub tolerance: f64,
    /// The allowed bodies (the path's configuration indices index this list).
    pub configurations: &'a [Configuration],
    /// The clearance every move keeps, metres.
    pub margin: f64,
    /// See [`BodyTask::narrow_cost`].
    pub narrow_cost: f64,
    /// Longest step per configuration, metres.
    pub step_lengths: &'a [f64],
}

/// The path over memory and where the robot is along it.
#[derive(Clone, Debug)]
pub struct BodyRoute {
    bounds: Aabb,
    opts: BodyReferenceOptions,
    /// The poses to go to, each with its configuration; `plan[0]` is where it was planned.
    plan: Vec<(Pose, usize)>,
    /// The length of the path from its start to each pose, metres.
    along: Vec<f64>,
    /// The index of the next pose to go to.
    next: usize,
    /// The first pose whose move something sensed since the plan blocks.
    conflict: Option<usize>,
    /// Whether the path ends at the search's horizon, short of the target.
    at_horizon: bool,
    /// How much more than the narrowest disc's way a path to the horizon may cost before
    /// the whole way is searched, metres.
    slack: f64,
    /// The disc's cost to the goal, kept from one horizon search to the next.
    field: Option<DiscField>,
    /// The searches' tables, kept from one search to the next.
    scratch: SearchScratch,
    builds: usize,
    expanded: usize,
}

impl BodyRoute {
    /// A route inside the walls `bounds`, searched with `opts`.
    pub fn new(bounds: Aabb, opts: BodyReferenceOptions) -> Self {
        BodyRoute {
            bounds,
            opts,
            plan: Vec::new(),
            along: Vec::new(),
            next: 0,
            conflict: None,
            at_horizon: false,
            slack: f64::INFINITY,
            field: None,
            scratch: SearchScratch::default(),
            builds: 0,
            expanded: 0,
        }
    }

    /// Searches only `horizon` metres out from the robot, the narrowest disc's way
    /// beyond (see [`BodyReferenceOptions::horizon`]), unless that path costs more than
    /// `slack` metres over the disc's whole way: then the bodies cannot follow the disc
    /// near the robot, and the whole way is searched. The horizon's search estimates with
    /// the width's disc ([`BodyReferenceOptions::width_estimate`]); the whole way's, which
    /// alone may prove the target closed, with the exact one.
    pub fn with_horizon(mut self, horizon: f64, slack: f64) -> Self {
        self.opts.horizon = (horizon > 0.0).then_some(horizon);
        self.opts.width_estimate = self.opts.horizon.is_some();
        self.slack = slack;
        self
    }

    /// Whether the path ends at the horizon and less than half the horizon of it is left:
    /// time to plan again, so that the robot always has the bodies' path some way ahead.
    pub fn horizon_near(&self) -> bool {
        let (Some(&end), Some(&here)) = (self.along.last(), self.along.get(self.next.saturating_sub(1))) else {
            return false;
        };
        self.at_horizon && end - here < 0.5 * self.opts.horizon.unwrap_or(0.0)
    }

    /// How many times the path has been planned.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// States the searches expanded, in all.
    pub fn expanded(&self) -> usize {
        self.expanded
    }

    /// Whether the path has poses left to go to.
    pub fn has_next(&self) -> bool {
        self.next < self.plan.len()
    }

    /// Notes where one of `fresh` first comes within `margin` of a body along the rest of
    /// the path (see [`BodyRoute::first_touch`]), and says how far ahead of the robot the
    /// first such place is, metres along the path (`None`: the path is clear).
    pub fn blocked_ahead(&mut self, fresh: &[(Vec2, Vec2)], cfgs: &[Configuration], margin: f64) -> Option<f64> {
        if let Some(k) = self.first_touch(fresh, cfgs, margin) {
            self.conflict = Some(self.conflict.map_or(k, |c| c.min(k)));
        }
        let k = self.conflict?;
        let here = self.along.get(self.next.saturating_sub(1)).copied().unwrap_or(0.0);
        Some(self.along.get(k).copied().unwrap_or(here) - here)
    }

    /// The first pose of the rest of the path whose move one of `fresh` comes within
    /// `margin` of: the drives' swept rectangles, and at a turn or a transformation in
    /// place the circle of the larger half-diagonal.
    pub fn first_touch(&self, fresh: &[(Vec2, Vec2)], cfgs: &[Configuration], margin: f64) -> Option<usize> {
        if fresh.is_empty() || !self.has_next() {
            return None;
        }
        let m2 = margin.max(0.0).powi(2);
        let from = self.next.max(1);
        let touches = |(&(b, cb), &(a, ca)): (&(Pose, usize), &(Pose, usize))| {
            let (p, q) = (a.pos, b.pos);
            let (ra, rb) =
                (cfgs[ca].half_length.hypot(cfgs[ca].half_width), cfgs[cb].half_length.hypot(cfgs[cb].half_width));
            let reach = p.dist(q) * 0.5 + ra.max(rb) + margin.max(0.0);
            let mid = (p + q) * 0.5;
            fresh.iter().any(|&(s, t)| {
                if distance2_point_segment(mid, s, t) > reach * reach {
                    return false;
                }
                if p.dist(q) < 1e-12 {
                    let r = ra.max(rb) + margin.max(0.0);
                    return distance2_point_segment(p, s, t) <= r * r;
                }
                let rect = drive_rect(p, q, cfgs[cb].half_length, cfgs[cb].half_width);
                distance2_rect_segment(&rect, s, t) <= m2
            })
        };
        self.plan[from..].iter().zip(&self.plan[from - 1..]).position(touches).map(|k| k + from)
    }

    /// Plans from `pose` in configuration `config` over the remembered `segments`.
    pub fn plan(
        &mut self,
        segments: &[(Vec2, Vec2)],
        pose: &Pose,
        config: usize,
        goal: &BodyGoal,
    ) -> Result<(), NoBodyPath> {
        let obstacles = segments.iter().map(|&(a, b)| Obstacle::new(vec![a, b])).collect();
        let world = World::new(self.bounds, obstacles);
        let task = BodyTask {
            world: &world,
            configurations: goal.configurations.iter().collect(),
            start: *pose,
            start_configuration: config,
            goal: goal.goal,
            goal_tolerance: goal.tolerance,
            margin: goal.margin,
            narrow_cost: goal.narrow_cost,
            step_lengths: Some(goal.step_lengths.to_vec()),
        };
        self.builds += 1;
        self.plan.clear();
        self.along.clear();
        self.next = 0;
        self.conflict = None;
        self.at_horizon = false;
        // the whole way with the exact estimate: what it finds no way through is closed
        let whole = BodyReferenceOptions { horizon: None, width_estimate: false, ..self.opts.clone() };
        let (expanded, field, scratch) = (&mut self.expanded, &mut self.field, &mut self.scratch);
        let mut search_counted = |opts: &BodyReferenceOptions| {
            let path = search_kept(&task, opts, Some(&mut *field), scratch);
            *expanded += path.as_ref().map_or_else(NoBodyPath::expanded, |p| p.expanded);
            path
        };
        let mut path = search_counted(&self.opts);
        // the horizon's path stands unless the bodies fall behind the disc near the robot
        // (or find no way out of the horizon): then the whole way decides
        let behind = self.opts.horizon.is_some()
            && match &path {
                Ok(p) => p.at_horizon && (p.cost - p.disc_cost > self.slack || p.disc_cost.is_infinite()),
                Err(e) => matches!(e, NoBodyPath::Unreachable { .. }),
            };
        // the horizon's path, should the whole way be too large to decide
        let near = if behind { path.as_ref().ok().filter(|p| p.at_horizon).cloned() } else { None };
        if behind {
            path = search_counted(&whole);
        }
        if matches!(path, Err(NoBodyPath::Unreachable { .. })) {
            // a lattice anchored at an awkward pose may miss a tight way out (say, between
            // discs the robot squeezed in among): look again on a lattice of half the spacing
            path = search_counted(&BodyReferenceOptions { spacing: self.opts.spacing / 2.0, ..whole });
        }
        if matches!(path, Err(NoBodyPath::Unreachable { .. })) {
            if let Some(found) = self.search_shifted(&task, &whole) {
                // the drive onto the shifted lattice first
                self.plan.push((*pose, config));
                path = Ok(found);
            }
        }
        if let (Err(NoBodyPath::Budget { .. }), Some(near)) = (&path, near) {
            // no proof either way within the budget: drive the bodies' path to the horizon,
            // see more, and plan again from there rather than give up on a target that
            // may well be reachable
            path = Ok(near);
        }
        let path = path?;
        self.at_horizon = path.at_horizon;
        let index = |name: &str| goal.configurations.iter().position(|c| c.name == name).unwrap_or(config);
        self.plan
            .extend(path.steps.iter().map(|s| (Pose { pos: s.pos(), heading: s.heading }, index(&s.configuration))));
        let mut total = 0.0;
        self.along.push(0.0);
        for w in self.plan.windows(2) {
            total += w[0].0.pos.dist(w[1].0.pos);
            self.along.push(total);
        }
        self.next = 1;
        Ok(())
    }

    /// The whole way searched from a few places a straight drive along the heading away
    /// (fractions of the lattice spacing, forward and back): a lattice anchored there
    /// may hold a tight way that the one anchored where the robot stands does not. The
    /// path from the first that has one (it starts there).
    fn search_shifted(&mut self, task: &BodyTask, whole: &BodyReferenceOptions) -> Option<BodyPath> {
        let body = task.configurations[task.start_configuration];
        let mut bc = BodyClearance::new(task.world);
        for f in SHIFTS {
            let to = task.start.pos + Vec2::from_angle(task.start.heading) * (f * whole.spacing);
            if !bc.clear(&drive_rect(task.start.pos, to, body.half_length, body.half_width), task.margin) {
                continue;
            }
            let shifted = BodyTask { start: Pose { pos: to, heading: task.start.heading }, ..task.clone() };
            let found = search_kept(&shifted, whole, None, &mut self.scratch);
            self.expanded += found.as_ref().map_or_else(NoBodyPath::expanded, |p| p.expanded);
            match found {
                Ok(p) => return Some(p),
                Err(NoBodyPath::Unreachable { .. }) => continue,
                Err(_) => return None,
            }
        }
        None
    }

    /// The next pose to go to and its configuration, advancing along the path.
    pub fn advance(&mut self) -> Option<(Pose, usize)> {
        let p = self.plan.get(self.next).copied();
        if p.is_some() {
            self.next += 1;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::robot::Robot;

    fn bodies() -> Vec<Configuration> {
        let robot = Robot::default();
        ["T", "d", "L"].iter().map(|n| robot.get(n).unwrap().clone()).collect()
    }

    fn goal<'a>(cfgs: &'a [Configuration], steps: &'a [f64]) -> BodyGoal<'a> {
        BodyGoal {
            goal: Vec2::new(18.0, 5.0),
            tolerance: 0.05,
            configurations: cfgs,
            margin: 0.02,
            narrow_cost: 0.001,
            step_lengths: steps,
        }
    }

    #[test]
    fn a_path_in_the_open_is_straight_and_an_edge_across_it_blocks_it() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 10.0) };
        let (cfgs, steps) = (bodies(), [0.3, 0.25, 0.2]);
        let mut route = BodyRoute::new(bounds, BodyReferenceOptions { reverse_cost: Some(2.0), ..Default::default() });
        let start = Pose { pos: Vec2::new(2.0, 5.0), heading: 0.0 };
        route.plan(&[], &start, 0, &goal(&cfgs, &steps)).unwrap();
        assert_eq!(route.builds(), 1);
        // straight along x in T, in steps of at most T's 0.3 m
        let mut last = start.pos;
        let mut n = 0;
        while let Some((p, c)) = route.advance() {
            assert_eq!(c, 0);
            assert!((p.pos.y - 5.0).abs() < 1e-9 && p.pos.dist(last) <= 0.3 + 1e-9);
            last = p.pos;
            n += 1;
        }
        assert!(last.dist(Vec2::new(18.0, 5.0)) < 1e-9 && n >= 54, "{n}");
        // planned again: an edge across the way 1 m ahead blocks it, one beside it does not
        route.plan(&[], &start, 0, &goal(&cfgs, &steps)).unwrap();
        route.advance();
        let beside = [(Vec2::new(3.0, 6.0), Vec2::new(5.0, 6.0))];
        assert_eq!(route.blocked_ahead(&beside, &cfgs, 0.02), None);
        let across = [(Vec2::new(3.5, 4.0), Vec2::new(3.5, 6.0))];
        let ahead = route.blocked_ahead(&across, &cfgs, 0.02).unwrap();
        // the body's front (0.4 m) meets the edge 1.5 m ahead of the start: the first
        // blocked pose is about 1.1 m along, 0.8 m beyond where the robot stands
        assert!(ahead > 0.5 && ahead < 1.2, "{ahead}");
    }

    #[test]
    fn a_wall_with_a_slit_no_body_fits_is_unreachable_and_a_wider_gap_takes_a_narrow_body() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 10.0) };
        let (cfgs, steps) = (bodies(), [0.3, 0.25, 0.2]);
        let wall = |lo: f64, hi: f64| {
            vec![(Vec2::new(10.0, 0.0), Vec2::new(10.0, lo)), (Vec2::new(10.0, hi), Vec2::new(10.0, 10.0))]
        };
        let start = Pose { pos: Vec2::new(2.0, 5.0), heading: 0.0 };
        let mut route = BodyRoute::new(bounds, BodyReferenceOptions { reverse_cost: Some(2.0), ..Default::default() });
        let err = route.plan(&wall(4.85, 5.15), &start, 0, &goal(&cfgs, &steps)).unwrap_err();
        // the narrowest disc has no way: proved before any body state is expanded
        assert!(matches!(err, NoBodyPath::Unreachable { expanded: 0 }), "{err}");
        assert!(!route.has_next());
        // 0.5 m: L (0.36 m wide) passes, d (0.6 m) and T do not
        route.plan(&wall(4.75, 5.25), &start, 0, &goal(&cfgs, &steps)).unwrap();
        let mut used = Vec::new();
        while let Some((p, c)) = route.advance() {
            if (p.pos.x - 10.0).abs() < 0.5 {
                used.push(c);
            }
        }
        assert!(!used.is_empty() && used.iter().all(|&c| c == 2), "{used:?}");
    }

    #[test]
    fn a_slit_that_only_a_shifted_lattice_threads_is_not_called_closed() {
        // a wall 1 m deep with a slit L passes lined up only with its centre line in
        // (5.01, 5.04): no row of the lattice anchored at y = 4.95 (0.1 m) nor of the
        // half-spacing one lies there; the one anchored 0.03 m back along the heading does
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 10.0) };
        let cfgs = [bodies()[2].clone()];
        let steps = [0.2];
        let (lo, hi) = (4.81, 5.24);
        let p = Vec2::new;
        let wall = [
            (p(9.5, 0.0), p(9.5, lo)),
            (p(9.5, lo), p(10.5, lo)),
            (p(10.5, lo), p(10.5, 0.0)),
            (p(9.5, 10.0), p(9.5, hi)),
            (p(9.5, hi), p(10.5, hi)),
            (p(10.5, hi), p(10.5, 10.0)),
        ];
        let start = Pose { pos: p(2.0, 4.95), heading: std::f64::consts::FRAC_PI_2 };
        let goal = BodyGoal { goal: p(18.0, 5.025), tolerance: 0.1, ..goal(&cfgs, &steps) };
        let mut route = BodyRoute::new(bounds, BodyReferenceOptions { reverse_cost: Some(2.0), ..Default::default() });
        route.plan(&wall, &start, 0, &goal).unwrap();
        let poses: Vec<Pose> = std::iter::from_fn(|| route.advance().map(|(q, _)| q)).collect();
        let first = poses[0].pos;
        assert!((first.x - 2.0).abs() < 1e-9 && (first.y - 4.92).abs() < 1e-9, "{first:?}");
        let inside: Vec<f64> = poses.iter().filter(|q| (q.pos.x - 10.0).abs() < 0.5).map(|q| q.pos.y).collect();
        assert!(!inside.is_empty() && inside.iter().all(|y| *y > 5.01 && *y < 5.04), "{inside:?}");
    }

    #[test]
    fn with_a_horizon_the_path_ends_there_and_asks_for_a_plan_halfway() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 10.0) };
        let (cfgs, steps) = (bodies(), [0.3, 0.25, 0.2]);
        let opts = BodyReferenceOptions { reverse_cost: Some(2.0), ..Default::default() };
        let mut route = BodyRoute::new(bounds, opts.clone()).with_horizon(4.0, 1.0);
        let start = Pose { pos: Vec2::new(2.0, 5.0), heading: 0.0 };
        route.plan(&[], &start, 0, &goal(&cfgs, &steps)).unwrap();
        assert!(!route.horizon_near());
        let mut last = start.pos;
        while !route.horizon_near() {
            last = route.advance().unwrap().0.pos;
        }
        // asked for again once the robot is more than 2 m along the 4 m to the horizon
        assert!(last.x > 3.9 && last.x < 4.5, "{}", last.x);
        while let Some((p, _)) = route.advance() {
            last = p.pos;
        }
        assert!((last.x - 6.0).abs() < 0.2 && (last.y - 5.0).abs() < 1e-9, "{last:?}");
        // a slit no body fits is proved closed through the horizon too
        let wall = [(Vec2::new(10.0, 0.0), Vec2::new(10.0, 4.85)), (Vec2::new(10.0, 5.15), Vec2::new(10.0, 10.0))];
        let err = route.plan(&wall, &start, 0, &goal(&cfgs, &steps)).unwrap_err();
        assert!(matches!(err, NoBodyPath::Unreachable { .. }), "{err}");
        // when the path to the horizon may cost nothing over the disc's, the whole way is searched
        let mut strict = BodyRoute::new(bounds, opts).with_horizon(4.0, -1.0);
        strict.plan(&[], &start, 0, &goal(&cfgs, &steps)).unwrap();
        assert!(!strict.at_horizon && !strict.horizon_near());
        while let Some((p, _)) = strict.advance() {
            last = p.pos;
        }
        assert!(last.dist(Vec2::new(18.0, 5.0)) < 1e-9);
    }

    #[test]
    fn a_whole_way_too_large_to_decide_drives_the_horizons_path() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(20.0, 10.0) };
        let (cfgs, steps) = (bodies(), [0.3, 0.25, 0.2]);
        // enough states for the 4 m to the horizon, not for the 16 m to the target
        let opts = BodyReferenceOptions { reverse_cost: Some(2.0), max_expansions: 120, ..Default::default() };
        let start = Pose { pos: Vec2::new(2.0, 5.0), heading: 0.0 };
        let whole = BodyRoute::new(bounds, opts.clone()).plan(&[], &start, 0, &goal(&cfgs, &steps));
        assert!(matches!(whole, Err(NoBodyPath::Budget { .. })), "{whole:?}");
        // the whole way is searched (no slack) and runs out: the horizon's path stands
        let mut route = BodyRoute::new(bounds, opts).with_horizon(4.0, -1.0);
        route.plan(&[], &start, 0, &goal(&cfgs, &steps)).unwrap();
        assert!(route.at_horizon);
        let mut last = start.pos;
        while let Some((p, _)) = route.advance() {
            last = p.pos;
        }
        assert!((last.x - 6.0).abs() < 0.2 && (last.y - 5.0).abs() < 1e-9, "{last:?}");
    }

    #[test]
    fn a_hole_the_disc_passes_but_no_body_turns_out_of_is_closed_after_a_search() {
        // a wall with a 0.5 m hole, and 0.5 m above it a lid: the disc goes up through
        // the hole and along under the lid; L fits the hole but is 1.6 m long
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(3.0, 4.0) };
        let (cfgs, steps) = (bodies(), [0.3, 0.25, 0.2]);
        let v = Vec2::new;
        let walls = [(v(0.0, 2.0), v(1.25, 2.0)), (v(1.75, 2.0), v(3.0, 2.0)), (v(0.8, 2.5), v(2.3, 2.5))];
        let target = BodyGoal { goal: v(1.5, 3.5), ..goal(&cfgs, &steps) };
        let start = Pose { pos: v(1.5, 1.0), heading: std::f64::consts::FRAC_PI_2 };
        let mut route = BodyRoute::new(bounds, BodyReferenceOptions { reverse_cost: Some(2.0), ..Default::default() });
        let err = route.plan(&walls, &start, 0, &target).unwrap_err();
        assert!(matches!(err, NoBodyPath::Unreachable { expanded } if expanded > 0), "{err}");
        // without the lid the bodies' way is open
        route.plan(&walls[..2], &start, 0, &target).unwrap();
    }
}
