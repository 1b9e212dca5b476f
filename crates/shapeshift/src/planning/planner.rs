//! One control step of the paper's planner: visibility field, gaps, Table 1, route, field.
//!
//! Each step the robot:
//! 1. gathers the obstacle and wall edges inside its visibility field (clipped to it);
//! 2. pairs up the nearest visible obstacles into gaps; a gap that no allowed configuration
//!    fits by Table 1 is *closed* with a virtual edge (Figure 2), so routes through it vanish;
//! 3. picks a route: straight to the target if the way is clear for the narrowest allowed
//!    configuration, else toward the silhouette corner of what it sees that makes the
//!    shortest detour (l1 before l2 before l3);
//! 4. picks the configuration by Table 1 from `F_rmax` of the gap it is about to pass,
//!    switching before it enters and back to the widest that fits once through;
//! 5. moves one step to the candidate pose of least penalty (eq. 5/7: repulsion of the
//!    visible obstacles near it plus attraction along the route), among those whose swept
//!    disc clears every visible edge by the configuration's half-width.

use crate::geometry::{
    closest_points_segment_segment, distance2_point_segment, distance2_rect_segment, distance2_segment_segment,
    drive_rect, segments_intersect, turn_clears, wrap_angle, Aabb, OrientedRect, Pose, SweptSegment, Vec2, TURN_GUARD,
};
use crate::planning::field::{attraction, fits_gap, repulsion};
use crate::planning::params::PlannerParams;
use crate::world::robot::Configuration;
use crate::world::{Stamp, World};
use std::collections::VecDeque;
use std::f64::consts::PI;

/// A visible edge, clipped to the field.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: Vec2,
    b: Vec2,
    /// Obstacle index (walls after the obstacles) in the high half, edge index in the low.
    key: u64,
}

/// How far ahead along a gap's centre line the robot aims while it lines up, metres.
const LINE_UP_LEAD: f64 = 1.0;

/// Within this of a gap's centre line the robot turns in place onto it, metres.
const LINE_UP_NEAR: f64 = 0.3;

/// A robot on the centre line heading off it by more than this turns in place, radians.
const LINE_UP_TURN: f64 = 0.1;

/// A narrow gap the robot is lining up with (`Planner::line_up`): its middle, the unit
/// normal through it pointing the way the robot passes, and how far past the middle the
/// line is followed.
#[derive(Clone, Copy, Debug)]
struct LineUp {
    mid: Vec2,
    normal: Vec2,
    until: f64,
    /// The gap's configuration by Table 1.
    config: usize,
}

/// For how many steps the edges seen near the robot count for its moves.
const RECENT_STEPS: usize = 16;

/// How many dead ends (poses with no move forward) the planner remembers.
const DEAD_ENDS: usize = 32;

/// A move ending within this of a dead end, metres ...
const DEAD_END_NEAR: f64 = 0.1;

/// ... and facing within this of its heading, radians, comes back to it.
const DEAD_END_HEADING: f64 = 0.35;

/// A sub-goal of the route nearer than this, metres, is reached: the route is searched
/// again rather than kept.
const SUB_GOAL_NEAR: f64 = 0.3;

/// Key of a virtual edge (a closed gap).
const VIRTUAL_KEY: u64 = u64::MAX;

/// What the robot sees of one obstacle (or wall, or closed gap).
#[derive(Clone, Copy, Debug)]
struct View {
    /// Range of `Planner::edges`.
    start: u32,
    end: u32,
    /// Distance from the robot.
    dist: f64,
    /// Box around the visible edges.
    aabb: Aabb,
    /// A virtual edge closing a gap.
    virtual_: bool,
}

/// A gap between two visible obstacles.
#[derive(Clone, Copy, Debug)]
struct Gap {
    p: Vec2,
    q: Vec2,
    width: f64,
}

/// What one step decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    /// The configuration (index into the allowed list) used from the current pose on.
    pub config: usize,
    /// The next pose; `None` when no move is possible.
    pub next: Option<Pose>,
    /// The point the route aimed at.
    pub aim: Vec2,
    /// Number of obstacles (including walls) seen.
    pub visible: usize,
}

/// The planner's state and scratch buffers (reused every step: no allocation once warm).
pub struct Planner<'w> {
    world: &'w World,
    params: PlannerParams,
    configs: Vec<Configuration>,
    /// Indices into `configs`, widest first.
    by_width: Vec<usize>,
    goal: Vec2,
    stamp: Stamp,
    edges: Vec<Edge>,
    views: Vec<View>,
    near: Vec<(f64, u32)>,
    gaps: Vec<Gap>,
    tangents: Vec<(f64, Vec2)>,
    /// Views a step can touch (feasibility is checked against these only).
    close: Vec<u32>,
    /// Views near enough to repel (the penalty sums over these only).
    repel: Vec<u32>,

    aim: Option<Vec2>,
    /// Steps since the last full route search.
    route_age: usize,
    /// The side (sign of the cross product of target and aim directions) the robot has
    /// committed to while going around what blocks its way.
    side: f64,
    unit: Vec<Vec2>,
    /// See [`Planner::set_recovery`].
    recovery: Option<f64>,
    /// See [`Planner::set_turn_weight`].
    turn_weight: f64,
    /// See [`Planner::set_gap_allowance`].
    gap_allowance: f64,
    /// See [`Planner::set_reverse`].
    reverse: bool,
    /// See [`Planner::set_bodies`].
    bodies: bool,
    /// The largest half-diagonal of the allowed bodies.
    largest_reach: f64,
    /// The narrow gap being lined up with.
    lineup: Option<LineUp>,
    /// The last poses with no move forward.
    dead_ends: VecDeque<Pose>,
    /// The real edges seen near the robot at each of the last [`RECENT_STEPS`] steps.
    recent: Vec<Vec<(Vec2, Vec2)>>,
    /// The visibility fields of the last [`RECENT_STEPS`] steps.
    recent_fields: [Option<OrientedRect>; RECENT_STEPS],
    /// The slot of `recent` and `recent_fields` written last.
    recent_at: usize,
    /// See [`Planner::set_target`].
    target: Option<(Vec2, f64)>,
    /// The pose [`Planner::look`] perceived at, for the step that follows it.
    looked: Option<Pose>,
}

impl<'w> Planner<'w> {
    /// A planner for `configs` (the allowed ones, the first the initial) toward `goal`.
    pub fn new(world: &'w World, params: &PlannerParams, configs: &[Configuration], goal: Vec2) -> Self {
        let mut by_width: Vec<usize> = (0..configs.len()).collect();
        by_width.sort_by(|&a, &b| configs[b].half_width.total_cmp(&configs[a].half_width).then(a.cmp(&b)));
        let n = params.candidates.max(4);
        let unit = (0..n).map(|k| Vec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64)).collect();
        Planner {
            world,
            params: params.clone(),
            configs: configs.to_vec(),
            by_width,
            goal,
            stamp: Stamp::default(),
            edges: Vec::with_capacity(256),
            views: Vec::with_capacity(64),
            near: Vec::with_capacity(64),
            gaps: Vec::with_capacity(32),
            tangents: Vec::with_capacity(64),
            close: Vec::with_capacity(64),
            repel: Vec::with_capacity(64),

            aim: None,
            route_age: 0,
            side: 0.0,
            unit,
            recovery: None,
            turn_weight: 0.0,
            gap_allowance: 0.0,
            reverse: true,
            bodies: true,
            largest_reach: configs.iter().map(|c| c.half_length.hypot(c.half_width)).fold(0.0, f64::max),
            lineup: None,
            dead_ends: VecDeque::with_capacity(DEAD_ENDS),
            recent: (0..RECENT_STEPS).map(|_| Vec::with_capacity(64)).collect(),
            recent_fields: [None; RECENT_STEPS],
            recent_at: 0,
            target: None,
            looked: None,
        }
    }

    /// The point the route leads to next and the way on from it to the target, metres
    /// (a route over memory, [`crate::planning::route`]); the step aims there instead of at the
    /// target, choosing among the corners and gaps in view when something blocks the way.
    /// `None` (the default) is the paper's own route choice toward the target.
    pub fn set_target(&mut self, target: Option<(Vec2, f64)>) {
        self.target = target;
    }

    /// The target set by [`Planner::set_target`].
    pub fn target(&self) -> Option<(Vec2, f64)> {
        self.target
    }

    /// Where the route leads: the target of [`Planner::set_target`], else the goal.
    fn route_goal(&self) -> Vec2 {
        self.target.map_or(self.goal, |t| t.0)
    }

    /// The way from `w` to the goal along the route.
    fn rest_from(&self, w: Vec2) -> f64 {
        match self.target {
            Some((t, rest)) => w.dist(t) + rest,
            None => w.dist(self.goal),
        }
    }

    /// Perceives at `pose` ahead of the step from it (which then does not perceive again),
    /// so that what is seen there can update a route first: the visible edges
    /// ([`Planner::seen_edges`]) and the gaps ([`Planner::closed_gaps`]).
    pub fn look(&mut self, pose: &Pose, sensed: Option<&[(u64, Vec2, Vec2)]>) {
        self.perceive(pose, sensed);
        self.looked = Some(*pose);
    }

    /// Senses the obstacles in the visibility field at `pose` and nothing more (no gaps,
    /// no recent memory): what [`Planner::seen_edges`] then gives, for a route that plans
    /// on its own.
    pub fn see(&mut self, pose: &Pose) {
        self.sense(pose, None);
    }

    fn perceive(&mut self, pose: &Pose, sensed: Option<&[(u64, Vec2, Vec2)]>) {
        self.sense(pose, sensed);
        if self.bodies {
            self.remember_recent(pose);
        }
        self.find_gaps(pose.pos);
    }

    /// After perceiving: the gaps among the nearest obstacles that no allowed configuration
    /// fits (closed for routing), as their two closest points.
    pub fn closed_gaps(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        self.gaps.iter().filter(move |g| !self.routable(g.width)).map(|g| (g.p, g.q))
    }

    /// Whether the robot moves its real bodies (true, the default): each configuration's
    /// oriented rectangle turning in place and driving, lining up with gaps it cannot turn
    /// in, backing up where it cannot turn. With false, each configuration is the paper's
    /// disc of its half-width, which turns anywhere: no lining up, no backing up, and the
    /// run is only as safe as that model (the auditor's `run::verify::BodyModel::Disc`).
    pub fn set_bodies(&mut self, bodies: bool) {
        self.bodies = bodies;
    }

    /// Whether the robot may back up, its heading turned away from the move, when no move
    /// forward is clear (true, the default): a long body pressed against what it drove up
    /// to cannot turn where it stands.
    pub fn set_reverse(&mut self, reverse: bool) {
        self.reverse = reverse;
    }

    /// Adds `weight` times the change of heading (radians) a move needs to its penalty: a
    /// robot on tracks stops and turns in place to change direction, so it should not
    /// zigzag. 0 (the default) is the paper's penalty.
    pub fn set_turn_weight(&mut self, weight: f64) {
        self.turn_weight = weight;
    }

    /// When the robot already stands closer to what it sees than `half_width +
    /// safety_margin` (sensed obstacles appear late, tracking is not exact), or among the
    /// virtual edges of gaps it has closed, every step would be refused. With `Some(m)`, a
    /// step that finds no move retries without the virtual edges and with the clearance
    /// lowered to what the robot has now (less 1 cm), but never below `half_width + m`: it
    /// may move, but not closer. `None` (the default) never retries.
    pub fn set_recovery(&mut self, min_margin: Option<f64>) {
        self.recovery = min_margin;
    }

    /// Routes through a gap, and keeps it open, when the narrowest configuration fits it
    /// measured `allowance` metres wider (Table 1's choice of configuration at the gap stays
    /// on the measured width). For sensed obstacles that narrow every gap: a sonar memory's
    /// arcs keep a few centimetres of "spill" beside each edge of a gap, where no cone can
    /// prove the space free (see [`crate::perception`]). 0 (the default) is the paper's rule.
    pub fn set_gap_allowance(&mut self, allowance: f64) {
        self.gap_allowance = allowance;
    }

    /// Whether the narrowest configuration fits a gap `width` wide (with the allowance):
    /// the gap stays open for routing.
    fn routable(&self, width: f64) -> bool {
        fits_gap(width + self.gap_allowance, self.narrowest(), &self.params)
    }

    /// After a step: the gaps found among the nearest obstacles that some allowed
    /// configuration fits (Table 1 on the measured width, without the gap allowance), as
    /// their two closest points.
    pub fn open_gaps(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let narrow = self.narrowest();
        self.gaps.iter().filter(move |g| fits_gap(g.width, narrow, &self.params)).map(|g| (g.p, g.q))
    }

    /// The allowed configurations.
    pub fn configs(&self) -> &[Configuration] {
        &self.configs
    }

    /// The visibility field at `pose`.
    pub fn field(&self, pose: &Pose) -> OrientedRect {
        field_rect(pose, &self.params)
    }

    fn narrowest(&self) -> f64 {
        self.configs[*self.by_width.last().unwrap()].half_width
    }

    /// Gathers what the robot sees at `pose` into `edges` / `views`: from the world's
    /// polygons (oracle perception), or from `sensed` segments when given (keys as in
    /// [`Planner::seen_edges`]: segments with the same `key >> 32` form one obstacle; they
    /// must come grouped by it).
    fn sense(&mut self, pose: &Pose, sensed: Option<&[(u64, Vec2, Vec2)]>) {
        if let Some(segs) = sensed {
            self.sense_segments(pose, segs);
            return;
        }
        self.edges.clear();
        self.views.clear();
        let rect = field_rect(pose, &self.params);
        let region = rect.aabb();
        let p = pose.pos;
        let near_limit = self.near_limit();
        let (edges, views) = (&mut self.edges, &mut self.views);
        let add_view = |edges: &mut Vec<Edge>, views: &mut Vec<View>, start: usize, whole: Option<Aabb>| {
            if edges.len() > start {
                // the box: the obstacle's own when it is wholly in view
                let bb = whole.unwrap_or_else(|| {
                    let mut bb = Aabb { min: edges[start].a, max: edges[start].a };
                    for e in &edges[start..] {
                        for q in [e.a, e.b] {
                            if q.x < bb.min.x {
                                bb.min.x = q.x;
                            }
                            if q.x > bb.max.x {
                                bb.max.x = q.x;
                            }
                            if q.y < bb.min.y {
                                bb.min.y = q.y;
                            }
                            if q.y > bb.max.y {
                                bb.max.y = q.y;
                            }
                        }
                    }
                    bb
                });
                // the exact distance only where it can matter; beyond, the box's distance
                // (a lower bound larger than every radius the step uses)
                let lower = point_aabb_distance(p, &bb);
                let dist = if lower < near_limit {
                    let mut d2 = f64::INFINITY;
                    for e in &edges[start..] {
                        let x = distance2_point_segment(p, e.a, e.b);
                        if x < d2 {
                            d2 = x;
                        }
                    }
                    d2.sqrt()
                } else {
                    lower
                };
                views.push(View { start: start as u32, end: edges.len() as u32, dist, aabb: bb, virtual_: false });
            }
        };
        let world = self.world;
        world.for_each_obstacle_in(&region, &mut self.stamp, |id| {
            let start = edges.len();
            let o = &world.obstacles[id];
            let whole = o.aabb.corners().iter().all(|&c| rect.contains(c));
            if whole {
                for (k, (a, b)) in o.edges().enumerate() {
                    edges.push(Edge { a, b, key: ((id as u64) << 32) | k as u64 });
                }
            } else {
                for (k, (a, b)) in o.edges().enumerate() {
                    if let Some((ca, cb)) = rect.clip_segment(a, b) {
                        edges.push(Edge { a: ca, b: cb, key: ((id as u64) << 32) | k as u64 });
                    }
                }
            }
            add_view(edges, views, start, whole.then_some(o.aabb));
        });
        let n = world.obstacles.len() as u64;
        for (k, (a, b)) in world.walls().into_iter().enumerate() {
            let start = edges.len();
            if let Some((ca, cb)) = rect.clip_segment(a, b) {
                edges.push(Edge { a: ca, b: cb, key: (n + k as u64) << 32 });
            }
            add_view(edges, views, start, None);
        }
    }

    fn sense_segments(&mut self, pose: &Pose, segs: &[(u64, Vec2, Vec2)]) {
        self.edges.clear();
        self.views.clear();
        let rect = field_rect(pose, &self.params);
        let p = pose.pos;
        let mut i = 0;
        while i < segs.len() {
            let id = segs[i].0 >> 32;
            let start = self.edges.len();
            while i < segs.len() && segs[i].0 >> 32 == id {
                let (key, a, b) = segs[i];
                if let Some((ca, cb)) = rect.clip_segment(a, b) {
                    self.edges.push(Edge { a: ca, b: cb, key });
                }
                i += 1;
            }
            if self.edges.len() > start {
                let mut d2 = f64::INFINITY;
                let mut bb = Aabb { min: self.edges[start].a, max: self.edges[start].a };
                for e in &self.edges[start..] {
                    d2 = d2.min(distance2_point_segment(p, e.a, e.b));
                    bb.min.x = bb.min.x.min(e.a.x).min(e.b.x);
                    bb.min.y = bb.min.y.min(e.a.y).min(e.b.y);
                    bb.max.x = bb.max.x.max(e.a.x).max(e.b.x);
                    bb.max.y = bb.max.y.max(e.a.y).max(e.b.y);
                }
                self.views.push(View {
                    start: start as u32,
                    end: self.edges.len() as u32,
                    dist: d2.sqrt(),
                    aabb: bb,
                    virtual_: false,
                });
            }
        }
    }

    /// Views farther than this need no exact distance: every radius a step uses is smaller.
    fn near_limit(&self) -> f64 {
        let p = &self.params;
        let widest = self.configs[self.by_width[0]].half_width;
        p.gap_radius.max(p.repulsion_cutoff + p.max_step).max(p.max_step + widest + p.safety_margin) + 1e-9
    }

    /// Distance from the robot to the nearest visible real edge.
    fn visible_clearance(&self) -> f64 {
        self.views.iter().filter(|v| !v.virtual_).map(|v| v.dist).fold(f64::INFINITY, f64::min)
    }

    /// Finds gaps among the nearest visible obstacles; closes those no configuration fits.
    fn find_gaps(&mut self, robot: Vec2) {
        self.gaps.clear();
        self.near.clear();
        let p = &self.params;
        for (i, v) in self.views.iter().enumerate() {
            if v.dist < p.gap_radius {
                self.near.push((v.dist, i as u32));
            }
        }
        let k = p.gap_obstacles;
        let order = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if self.near.len() > k {
            self.near.select_nth_unstable_by(k - 1, order);
            self.near.truncate(k);
        }
        self.near.sort_unstable_by(order);
        let widest = self.configs[self.by_width[0]].half_width;
        // gaps wider than this are wide open for every configuration: they change nothing
        let relevant = 2.0 * (widest + p.delta_d2) + 1e-9;
        let n = self.near.len();
        for x in 0..n {
            for y in (x + 1)..n {
                let (vi, vj) = (self.views[self.near[x].1 as usize], self.views[self.near[y].1 as usize]);
                if aabb_gap(&vi.aabb, &vj.aabb) > relevant {
                    continue;
                }
                let (ei_s, ej_s) =
                    (&self.edges[vi.start as usize..vi.end as usize], &self.edges[vj.start as usize..vj.end as usize]);
                // the closest pair; among (near) ties, the one nearest the robot (parallel
                // edges have many closest pairs)
                let mut min2 = relevant * relevant;
                let mut ties: [(u32, u32); 4] = [(0, 0); 4];
                let mut nties = 0usize;
                for (x, ei) in ei_s.iter().enumerate() {
                    for (y, ej) in ej_s.iter().enumerate() {
                        // boxes further apart than the best so far cannot beat it
                        let bx = (ej.a.x.min(ej.b.x) - ei.a.x.max(ei.b.x)).max(ei.a.x.min(ei.b.x) - ej.a.x.max(ej.b.x));
                        let by = (ej.a.y.min(ej.b.y) - ei.a.y.max(ei.b.y)).max(ei.a.y.min(ei.b.y) - ej.a.y.max(ej.b.y));
                        let lb = bx.max(0.0).powi(2) + by.max(0.0).powi(2);
                        if lb > min2 + 1e-9 {
                            continue;
                        }
                        let d2 = distance2_segment_segment(ei.a, ei.b, ej.a, ej.b);
                        if d2 < min2 - 1e-9 {
                            min2 = d2;
                            nties = 0;
                        }
                        if d2 <= min2 + 1e-9 && nties < ties.len() {
                            ties[nties] = (x as u32, y as u32);
                            nties += 1;
                        }
                    }
                }
                if nties == 0 {
                    continue;
                }
                let mut best = (min2, f64::INFINITY, Vec2::default(), Vec2::default());
                for &(x, y) in &ties[..nties] {
                    let (ei, ej) = (&ei_s[x as usize], &ej_s[y as usize]);
                    if distance2_segment_segment(ei.a, ei.b, ej.a, ej.b) > min2 + 1e-9 {
                        continue;
                    }
                    for (cp, cq) in closest_pairs(ei, ej) {
                        if cp.dist(cq).powi(2) > min2 + 1e-9 {
                            continue;
                        }
                        let md = ((cp + cq) * 0.5).dist(robot);
                        if md < best.1 {
                            best = (min2, md, cp, cq);
                        }
                    }
                }
                let best = (best.0, best.2, best.3);
                let width = best.0.sqrt();
                if width < 1e-9 || width > relevant {
                    continue;
                }
                self.gaps.push(Gap { p: best.1, q: best.2, width });
            }
        }
        // close the gaps that the narrowest allowed configuration does not fit
        for g in 0..self.gaps.len() {
            let gap = self.gaps[g];
            if !self.routable(gap.width) {
                let start = self.edges.len();
                self.edges.push(Edge { a: gap.p, b: gap.q, key: VIRTUAL_KEY });
                self.views.push(View {
                    start: start as u32,
                    end: start as u32 + 1,
                    dist: f64::INFINITY,
                    aabb: Aabb::of_points(&[gap.p, gap.q]),
                    virtual_: true,
                });
            }
        }
    }

    /// Whether the segment `a`-`b` clears every visible edge by `r` (virtual edges: not crossed
    /// and cleared by `r` too).
    fn segment_clear(&self, a: Vec2, b: Vec2, r: f64) -> bool {
        let bb = Aabb::of_points(&[a, b]).inflated(r);
        let sweep = SweptSegment::new(a, b, r);
        self.views.iter().all(|v| {
            !bb.overlaps(&v.aabb) || !self.edges[v.start as usize..v.end as usize].iter().any(|e| sweep.hits(e.a, e.b))
        })
    }

    /// The route: the point the attraction pulls toward now. Straight at the route's goal
    /// when the narrowest allowed configuration has a clear way there; else, between full
    /// route searches, the sub-goal already chosen while it stays ahead and clear; else a
    /// new search among the silhouette corners and open gap middles in view.
    fn choose_aim(&mut self, pos: Vec2) -> Vec2 {
        let r = self.narrowest() + self.params.safety_margin;
        let goal = self.route_goal();
        if self.segment_clear(pos, goal, r) {
            self.aim = None;
            self.side = 0.0;
            return goal;
        }
        if let Some(w) = self.aim_until_next_search(pos, goal, r) {
            return w;
        }
        self.route_age = 1;
        let to_goal = goal - pos;
        self.tangents.clear();
        self.push_silhouette_corners(pos, to_goal, r + 0.15);
        self.push_gap_middles(pos, to_goal);
        let best_clear = self.shortest_clear_candidate(pos, r);
        let aim = self.keep_or_switch(pos, r, best_clear);
        self.aim = aim;
        if let Some(w) = aim {
            // an aim on the line to the goal keeps the side chosen before
            let cross = to_goal.cross(w - pos);
            if cross != 0.0 {
                self.side = cross.signum();
            }
        }
        aim.unwrap_or(goal)
    }

    /// Between full route searches (every `route_period` steps), the aim without a new
    /// search: the sub-goal chosen last while it is still ahead (farther than
    /// [`SUB_GOAL_NEAR`]) and clear by `r`, or `goal` itself when the last search found no
    /// clear route (the field alone leads until the next one). `None`: search now.
    fn aim_until_next_search(&mut self, pos: Vec2, goal: Vec2, r: f64) -> Option<Vec2> {
        if self.route_age >= self.params.route_period {
            return None;
        }
        let aim = match self.aim {
            Some(w) if w.dist(pos) > SUB_GOAL_NEAR && self.segment_clear(pos, w, r) => w,
            None => goal,
            Some(_) => return None,
        };
        self.route_age += 1;
        Some(aim)
    }

    /// The length of the route from `pos` through `w` to the goal, plus the penalty for
    /// going round on the other side (of the way `to_goal`) than the robot has committed
    /// to, so that it does not swing between two ways round one obstacle.
    fn route_cost(&self, pos: Vec2, to_goal: Vec2, w: Vec2) -> f64 {
        let mut cost = pos.dist(w) + self.rest_from(w);
        if self.side != 0.0 && to_goal.cross(w - pos) * self.side < 0.0 {
            cost += self.params.side_commitment;
        }
        cost
    }

    /// Adds to the route candidates the silhouette corners of what the robot sees from
    /// `pos` (the ends of visible edges that the whole obstacle lies on one side of, as
    /// seen from the robot), each moved `off` away from its obstacle: sideways off the
    /// line of sight and beyond the corner, where a body can pass it.
    fn push_silhouette_corners(&mut self, pos: Vec2, to_goal: Vec2, off: f64) {
        for v in &self.views {
            let es = &self.edges[v.start as usize..v.end as usize];
            for (k, e) in es.iter().enumerate() {
                for (end, other) in [(e.a, e.b), (e.b, e.a)] {
                    let ray = end - pos;
                    let len = ray.norm();
                    if len < 1e-6 {
                        continue;
                    }
                    let Some(side) = silhouette_side(pos, es, k, end, other) else { continue };
                    let u = ray * (1.0 / len);
                    let w = end + u.perp() * (-side * off) + u * off;
                    let cost = self.route_cost(pos, to_goal, w);
                    self.tangents.push((cost, w));
                }
            }
        }
    }

    /// Adds to the route candidates the middles of the open gaps nearby (Corollary 1: a
    /// robot passes a gap through its centre).
    fn push_gap_middles(&mut self, pos: Vec2, to_goal: Vec2) {
        for g in &self.gaps {
            if self.routable(g.width) {
                let m = (g.p + g.q) * 0.5;
                let cost = self.route_cost(pos, to_goal, m);
                self.tangents.push((cost, m));
            }
        }
    }

    /// The cheapest of the few cheapest route candidates (`route_candidates` of them: only
    /// these are ever tested) that lies inside the arena by `r` and that the robot can
    /// reach straight from `pos` with clearance `r`, with its cost.
    fn shortest_clear_candidate(&mut self, pos: Vec2, r: f64) -> Option<(f64, Vec2)> {
        let k = self.params.route_candidates.min(self.tangents.len());
        if k > 0 && k < self.tangents.len() {
            self.tangents.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
        }
        self.tangents[..k]
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.x.total_cmp(&b.1.x)).then(a.1.y.total_cmp(&b.1.y)));
        let inside = self.world.bounds.inflated(-r);
        self.tangents.iter().take(k).copied().find(|&(_, w)| inside.contains(w) && self.segment_clear(pos, w, r))
    }

    /// The sub-goal to follow: the current one while it is still ahead, clear by `r` and
    /// not beaten by more than `route_hysteresis` by the best new candidate `best_clear`
    /// (so that near ties do not make the robot swing between routes), else that candidate.
    fn keep_or_switch(&self, pos: Vec2, r: f64, best_clear: Option<(f64, Vec2)>) -> Option<Vec2> {
        let kept = self.aim.filter(|&w| {
            w.dist(pos) > SUB_GOAL_NEAR
                && self.segment_clear(pos, w, r)
                && best_clear.is_none_or(|(c, _)| pos.dist(w) + self.rest_from(w) <= c + self.params.route_hysteresis)
        });
        kept.or(best_clear.map(|(_, w)| w))
    }

    /// The nearest gap the robot is in, or that the way toward `aim` crosses within `range`.
    fn gap_ahead(&self, pos: Vec2, aim: Vec2, range: f64) -> Option<Gap> {
        let dir = (aim - pos).normalized();
        let ahead = pos + dir * range;
        let mut nearest: Option<(f64, Gap)> = None;
        for g in &self.gaps {
            let d2 = distance2_point_segment(pos, g.p, g.q);
            let inside = d2 < (g.width * 0.5).powi(2) && {
                let t = (pos - g.p).dot(g.q - g.p) / (g.q - g.p).norm2();
                (0.0..=1.0).contains(&t)
            };
            if (inside || segments_intersect(pos, ahead, g.p, g.q)) && nearest.is_none_or(|(bd, _)| d2 < bd) {
                nearest = Some((d2, *g));
            }
        }
        nearest.map(|(_, g)| g)
    }

    /// Table 1: the widest allowed configuration that fits a gap `width` wide.
    fn table1(&self, width: f64) -> Option<usize> {
        self.by_width.iter().copied().find(|&c| fits_gap(width, self.configs[c].half_width, &self.params))
    }

    /// Table 1 at the gap the robot is about to pass: the widest allowed configuration that
    /// fits it, or `None` when no gap is ahead.
    fn gap_configuration(&self, pos: Vec2, aim: Vec2) -> Option<usize> {
        self.gap_ahead(pos, aim, self.params.lookahead).and_then(|g| self.table1(g.width))
    }

    /// Lines the robot up with a gap ahead whose configuration by Table 1 could not turn
    /// inside it (narrower than the body's diagonal): the robot follows the gap's centre
    /// line (Corollary 1), aiming a little ahead along it, from before the gap until its
    /// body is through, so that a long body enters and leaves straight. Returns the point
    /// to aim at instead of `aim`.
    fn line_up(&mut self, pos: Vec2, aim: Vec2) -> Vec2 {
        let margin = self.params.safety_margin;
        if let Some(g) = self.gap_ahead(pos, aim, self.params.gap_radius) {
            let choice = self.table1(g.width);
            let turns_inside = |c: usize| {
                let cfg = &self.configs[c];
                g.width >= 2.0 * (cfg.half_length.hypot(cfg.half_width) + margin)
            };
            if let Some(config) = choice.filter(|&c| !turns_inside(c)) {
                let cfg = &self.configs[config];
                let mid = (g.p + g.q) * 0.5;
                let same = self.lineup.is_some_and(|l| l.mid.dist(mid) < 0.5 * g.width);
                if !same {
                    let n = (g.q - g.p).perp().normalized();
                    let toward = if aim.dist(mid) > 1e-6 { aim - pos } else { mid - pos };
                    let normal = if n.dot(toward) < 0.0 { -n } else { n };
                    let until = cfg.half_length + margin + LINE_UP_LEAD / 2.0;
                    self.lineup = Some(LineUp { mid, normal, until, config });
                }
            }
        }
        let Some(l) = self.lineup else { return aim };
        let along = (pos - l.mid).dot(l.normal);
        if along > l.until || pos.dist(l.mid) > self.params.gap_radius + 1.0 {
            self.lineup = None;
            return aim;
        }
        l.mid + l.normal * (along + LINE_UP_LEAD)
    }

    /// Where the robot stands on `l`'s centre line: whether it is before the gap and near
    /// the line, and how far its heading is off the way to `aim` (the point ahead on the
    /// line), radians.
    fn on_line(pose: &Pose, l: LineUp, aim: Vec2) -> (bool, f64) {
        let d = pose.pos - l.mid;
        let near = d.dot(l.normal) <= 0.0 && d.cross(l.normal).abs() <= LINE_UP_NEAR;
        (near, wrap_angle((aim - pose.pos).angle() - pose.heading).abs())
    }

    /// Whether the robot stands near `l`'s centre line, before its gap, heading for `aim`.
    fn lined_up(&self, pose: &Pose, l: LineUp, aim: Vec2) -> bool {
        let (near, off) = Self::on_line(pose, l, aim);
        near && off < LINE_UP_TURN
    }

    /// While lining up: a turn in place toward `aim` (the point ahead on the centre line),
    /// when the robot is before the gap, near the line, more than a few degrees off it, and
    /// the body of `config` can make the turn.
    fn turn_onto_line(&self, pose: &Pose, config: usize, aim: Vec2) -> Option<Pose> {
        let l = self.lineup?;
        let (near, off) = Self::on_line(pose, l, aim);
        if !near || off < LINE_UP_TURN {
            return None;
        }
        self.turn_toward(pose, config, (aim - pose.pos).angle())
    }

    /// A turn in place at `pose` to `heading` for the body of `config`, if it clears what
    /// is in view (the robot looks that way: its visibility field turns with it).
    pub fn turn_toward(&self, pose: &Pose, config: usize, heading: f64) -> Option<Pose> {
        let cfg = &self.configs[config];
        let clearance = |r: &OrientedRect| self.body_clearance(r);
        let m = self.params.safety_margin;
        let fits = if self.bodies {
            turn_clears(pose.pos, pose.heading, heading, cfg.half_length, cfg.half_width, m, clearance)
        } else {
            self.visible_clearance() >= cfg.half_width + m
        };
        fits.then_some(Pose { pos: pose.pos, heading })
    }

    /// Eq. 5/7: the penalty at `q` is the attraction along the route through the aim plus
    /// this: `f` plus the repulsion at `q` of the obstacles that repel.
    fn add_repulsion(&self, mut f: f64, q: Vec2, cutoff2: f64) -> f64 {
        for &i in &self.repel {
            let v = &self.views[i as usize];
            let mut d2 = f64::INFINITY;
            for e in &self.edges[v.start as usize..v.end as usize] {
                d2 = d2.min(distance2_point_segment(q, e.a, e.b));
            }
            if d2 < cutoff2 {
                f += repulsion(d2.sqrt(), &self.params);
            }
        }
        f
    }

    /// Whether the step `a`-`b` clears the views a step can touch by `r`.
    fn step_clear(&self, a: Vec2, b: Vec2, r: f64) -> bool {
        let sweep = SweptSegment::new(a, b, r);
        self.close.iter().all(|&i| {
            let v = &self.views[i as usize];
            !self.edges[v.start as usize..v.end as usize].iter().any(|e| sweep.hits(e.a, e.b))
        })
    }

    /// The largest half-diagonal of the allowed bodies: no part of a body is farther from
    /// its pose.
    fn largest_reach(&self) -> f64 {
        self.largest_reach
    }

    /// Whether the body of configuration `c` turning in place at `pose` to `heading` (along
    /// the move to `q`, or against it to back up) and then driving straight to `q` keeps more than `margin` from the views a step can touch.
    fn move_clear(&self, pose: &Pose, q: Vec2, heading: f64, c: usize, margin: f64) -> bool {
        let cfg = &self.configs[c];
        let (hl, hw) = (cfg.half_length, cfg.half_width);
        if !self.bodies {
            return self.step_clear(pose.pos, q, hw + margin);
        }
        // the disc round the whole body clears: so does the body, at any heading
        let outer = hl.hypot(hw) + margin + TURN_GUARD;
        if self.step_clear(pose.pos, q, outer) && self.recent_clear(pose.pos, q, outer) {
            return true;
        }
        // the disc inside the body hits: so does the body
        let inner = hl.min(hw) + margin;
        if !self.step_clear(pose.pos, q, inner) || !self.recent_clear(pose.pos, q, inner) {
            return false;
        }
        let drive = drive_rect(pose.pos, q, hl, hw);
        // only where the robot has looked: backing up leaves the visibility field behind
        if !self.seen_recently(&drive) {
            return false;
        }
        let clearance = |r: &OrientedRect| self.body_clearance(r);
        turn_clears(pose.pos, pose.heading, heading, hl, hw, margin, clearance)
            && self.body_clearance(&drive) > margin + TURN_GUARD
    }

    /// Whether the segment `a`-`b` clears by `r` the edges seen near the robot at the last
    /// few steps.
    fn recent_clear(&self, a: Vec2, b: Vec2, r: f64) -> bool {
        let sweep = SweptSegment::new(a, b, r);
        self.recent.iter().flatten().all(|&(c, d)| !sweep.hits(c, d))
    }

    /// Keeps the visibility field and the real edges seen now within reach of the robot,
    /// for [`RECENT_STEPS`] steps: a body backing up or turning sweeps space behind the
    /// visibility field, which the robot saw on its way; it backs up only into what one of
    /// those fields covered.
    fn remember_recent(&mut self, pose: &Pose) {
        let pos = pose.pos;
        let reach = self.largest_reach() + self.params.max_step + self.params.safety_margin + 0.5;
        self.recent_at = (self.recent_at + 1) % RECENT_STEPS;
        self.recent_fields[self.recent_at] = Some(field_rect(pose, &self.params));
        let slot = &mut self.recent[self.recent_at];
        slot.clear();
        for e in self.edges.iter().filter(|e| e.key != VIRTUAL_KEY) {
            if distance2_point_segment(pos, e.a, e.b) < reach * reach {
                slot.push((e.a, e.b));
            }
        }
    }

    /// Whether the rectangle `r` lies wholly inside the visibility field of one of the last
    /// [`RECENT_STEPS`] steps (this one's included).
    fn seen_recently(&self, r: &OrientedRect) -> bool {
        let corners = r.corners();
        self.recent_fields.iter().flatten().any(|f| corners.iter().all(|&c| f.contains(c)))
    }

    /// Distance from the body `r` to the nearest edge of the views a step can touch and of
    /// the edges seen near the robot at the last few steps.
    fn body_clearance(&self, r: &OrientedRect) -> f64 {
        let bb = r.aabb();
        let mut best2 = f64::INFINITY;
        for &(a, b) in self.recent.iter().flatten() {
            let gap = aabb_gap(&bb, &Aabb::of_points(&[a, b]));
            if gap * gap < best2 {
                best2 = best2.min(distance2_rect_segment(r, a, b));
            }
        }
        for &i in &self.close {
            let v = &self.views[i as usize];
            let gap = aabb_gap(&bb, &v.aabb);
            if gap * gap >= best2 {
                continue;
            }
            for e in &self.edges[v.start as usize..v.end as usize] {
                best2 = best2.min(distance2_rect_segment(r, e.a, e.b));
            }
        }
        best2.sqrt()
    }

    /// Remembers `pose` as a dead end: no move forward from it.
    fn mark_dead_end(&mut self, pose: &Pose) {
        if self.dead_ends.len() == DEAD_ENDS {
            self.dead_ends.pop_front();
        }
        self.dead_ends.push_back(*pose);
    }

    /// Whether arriving at `q` with `heading` comes back to a remembered dead end: near its
    /// place, facing its way.
    fn is_dead_end(&self, q: Vec2, heading: f64) -> bool {
        self.dead_ends
            .iter()
            .any(|d| d.pos.dist(q) < DEAD_END_NEAR && wrap_angle(d.heading - heading).abs() < DEAD_END_HEADING)
    }

    /// The best move in configuration `c`, if any is clear.
    fn best_move(&self, pose: &Pose, c: usize, aim: Vec2, reverse: bool) -> Option<(f64, Pose)> {
        self.best_move_r(pose, c, aim, self.configs[c].half_width + self.params.safety_margin, reverse)
    }

    /// [`Planner::best_move`] keeping clearance `r`. Forward moves turn to face the way
    /// they go and never end in a dead end (see [`Planner::is_dead_end`]); with `reverse`,
    /// the moves back up along the rear half of the fan instead, turning less than a
    /// quarter turn.
    fn best_move_r(&self, pose: &Pose, c: usize, aim: Vec2, r: f64, reverse: bool) -> Option<(f64, Pose)> {
        let p = &self.params;
        let cfg = &self.configs[c];
        let step = (cfg.speed * p.dt).min(p.max_step);
        let route_rest = if aim == self.goal { 0.0 } else { self.rest_from(aim) };
        let cutoff2 = p.repulsion_cutoff * p.repulsion_cutoff;
        let mut best: Option<(f64, Pose)> = None;
        let h = Vec2::from_angle(pose.heading);
        // `reverse`: the robot drives backward, its heading turned away from the move
        let consider = |q: Vec2, reverse: bool, best: &mut Option<(f64, Pose)>| {
            if !self.world.bounds.contains(q) {
                return;
            }
            // the repulsion only adds: a candidate whose attraction alone is no better than
            // the best so far cannot win (exactly the same choice, less work)
            let d = q - pose.pos;
            let heading = if reverse { wrap_angle(d.y.atan2(d.x) + PI) } else { d.y.atan2(d.x) };
            let mut fa = attraction(q.dist(aim) + route_rest, &self.params);
            if self.turn_weight > 0.0 {
                fa += self.turn_weight * wrap_angle(heading - pose.heading).abs();
            }
            if best.is_some_and(|(bf, _)| fa >= bf)
                || (!reverse && self.is_dead_end(q, heading))
                || !self.move_clear(pose, q, heading, c, r - cfg.half_width)
            {
                return;
            }
            let f = self.add_repulsion(fa, q, cutoff2);
            if best.is_none_or(|(bf, _)| f < bf) {
                *best = Some((f, Pose { pos: q, heading }));
            }
        };
        if reverse {
            for u in self.unit.iter().filter(|u| u.x < -1e-9) {
                let dir = Vec2::new(h.x * u.x - h.y * u.y, h.x * u.y + h.y * u.x);
                consider(pose.pos + dir * step, true, &mut best);
            }
            return best;
        }
        let to_goal = self.goal.dist(pose.pos);
        if to_goal <= step {
            consider(self.goal, false, &mut best);
        }
        if aim != pose.pos {
            let d = aim - pose.pos;
            consider(pose.pos + d * (step.min(d.norm()) / d.norm()), false, &mut best);
        }
        for u in &self.unit {
            // rotate the fan so that its first ray is the current heading
            let dir = Vec2::new(h.x * u.x - h.y * u.y, h.x * u.y + h.y * u.x);
            consider(pose.pos + dir * step, false, &mut best);
        }
        best
    }

    /// The last short step straight onto the target, if the robot is within one step of it
    /// and the way is clear for `config`.
    pub fn final_step(&mut self, pose: &Pose, config: usize) -> Option<Pose> {
        self.final_step_sensed(pose, config, None)
    }

    /// [`Planner::final_step`] on sensed segments (see [`Planner::step_sensed`]).
    pub fn final_step_sensed(
        &mut self,
        pose: &Pose,
        config: usize,
        sensed: Option<&[(u64, Vec2, Vec2)]>,
    ) -> Option<Pose> {
        let (speed, r) = (self.configs[config].speed, self.configs[config].half_width + self.params.safety_margin);
        let step = (speed * self.params.dt).min(self.params.max_step);
        let d = self.goal - pose.pos;
        if d.norm() > step.max(self.params.max_step) || d.norm() < 1e-12 {
            return None;
        }
        self.sense(pose, sensed);
        self.close.clear();
        self.close.extend(0..self.views.len() as u32);
        let margin = r - self.configs[config].half_width;
        let heading = d.y.atan2(d.x);
        self.move_clear(pose, self.goal, heading, config, margin).then_some(Pose { pos: self.goal, heading })
    }

    /// The real (not virtual) edges seen at the last step, clipped to the field, with their
    /// keys: obstacle index (walls after the obstacles: bottom, right, top, left) times 2^32
    /// plus the edge's index in its polygon.
    pub fn seen_edges(&self) -> impl Iterator<Item = (u64, Vec2, Vec2)> + '_ {
        self.edges.iter().filter(|e| e.key != VIRTUAL_KEY).map(|e| (e.key, e.a, e.b))
    }

    /// One control step from `pose` in configuration `config`.
    pub fn step(&mut self, pose: &Pose, config: usize) -> StepResult {
        self.step_toward(pose, config, None)
    }

    /// One control step, heading for `via` instead of the planner's own route when given
    /// (an escape's via-point).
    pub fn step_toward(&mut self, pose: &Pose, config: usize, via: Option<Vec2>) -> StepResult {
        self.step_sensed(pose, config, via, None)
    }

    /// One control step on what the robot sensed rather than the world's polygons: the
    /// field, the gaps, Table 1 and the route all run on `sensed` (a local obstacle memory
    /// in world coordinates, e.g. built from sonar returns at the estimated pose). `None`
    /// reads the world (oracle perception).
    pub fn step_sensed(
        &mut self,
        pose: &Pose,
        config: usize,
        via: Option<Vec2>,
        sensed: Option<&[(u64, Vec2, Vec2)]>,
    ) -> StepResult {
        let seen = self.perceive_for_step(pose, sensed);
        self.select_step_views();
        let aim = self.step_aim(pose.pos, via);
        let want = self.choose_configuration(pose, config, aim);
        // on a narrow gap's centre line, heading elsewhere: turn to it first (a long body
        // can stand there, and enter, only lined up)
        if let Some(turned) = self.turn_onto_line(pose, config, aim) {
            return StepResult { config, next: Some(turned), aim, visible: seen };
        }
        match self.find_move(pose, config, want, aim) {
            Some((c, next)) => StepResult { config: c, next: Some(next), aim, visible: seen },
            None => StepResult { config, next: None, aim, visible: seen },
        }
    }

    /// Perceives at `pose`, unless [`Planner::look`] already did there, and measures how far
    /// the robot is from each closed gap's virtual edge. Returns how many real obstacles
    /// (walls included) are in view.
    fn perceive_for_step(&mut self, pose: &Pose, sensed: Option<&[(u64, Vec2, Vec2)]>) -> usize {
        if self.looked.take() != Some(*pose) {
            self.perceive(pose, sensed);
        }
        for v in self.views.iter_mut().filter(|v| v.virtual_) {
            let e = self.edges[v.start as usize];
            v.dist = distance2_point_segment(pose.pos, e.a, e.b).sqrt();
        }
        self.views.iter().filter(|v| !v.virtual_).count()
    }

    /// Picks the views this step deals with: those a move of any configuration can touch
    /// (within the longest step, the largest body's reach and the safety margin), which
    /// the moves are checked against, and those near enough to repel a candidate pose
    /// (within the repulsion cutoff of it), of which at most `repulsion_obstacles`, the
    /// nearest, count in the penalty.
    fn select_step_views(&mut self) {
        let max_step =
            self.configs.iter().map(|c| (c.speed * self.params.dt).min(self.params.max_step)).fold(0.0, f64::max);
        let reach = max_step + self.largest_reach() + self.params.safety_margin;
        let repel_reach = self.params.repulsion_cutoff + max_step;
        self.close.clear();
        self.repel.clear();
        for (i, v) in self.views.iter().enumerate() {
            if v.dist < reach {
                self.close.push(i as u32);
            }
            if v.dist < repel_reach {
                self.repel.push(i as u32);
            }
        }
        let k = self.params.repulsion_obstacles;
        if k > 0 && self.repel.len() > k {
            let views = &self.views;
            let key = |&i: &u32| (views[i as usize].dist, i);
            self.repel.select_nth_unstable_by(k - 1, |a, b| key(a).partial_cmp(&key(b)).unwrap());
            self.repel.truncate(k);
        }
    }

    /// The point this step heads for: an escape's via-point when given (it leads
    /// elsewhere: no lining up with a gap on the way), else the route's aim, bent onto the
    /// centre line of a narrow gap ahead when the robot moves real bodies.
    fn step_aim(&mut self, pos: Vec2, via: Option<Vec2>) -> Vec2 {
        match via {
            Some(v) => {
                self.lineup = None;
                v
            }
            None if self.bodies => {
                let aim = self.choose_aim(pos);
                self.line_up(pos, aim)
            }
            None => self.choose_aim(pos),
        }
    }

    /// The configuration wanted from `pose` (now in `config`) on the way to `aim`: Table 1
    /// at the gap ahead; wider again only where the wider configuration fits both here and
    /// along the way ahead, and never wider than the robot has room for where it stands;
    /// once lined up with a narrow gap, that gap's configuration.
    fn choose_configuration(&self, pose: &Pose, config: usize, aim: Vec2) -> usize {
        let clearance = self.visible_clearance();
        let width = |c: usize| self.configs[c].half_width;
        let gap_choice = self.gap_configuration(pose.pos, aim);
        let mut want = self.widen(pose.pos, aim, gap_choice.unwrap_or(config), gap_choice, clearance);
        if width(want) > width(config) && !self.fits_here(clearance, want, 0.0) {
            want = config;
        }
        if let Some(l) = self.lineup.filter(|l| width(l.config) < width(want) && self.lined_up(pose, *l, aim)) {
            want = l.config;
        }
        want
    }

    /// Whether configuration `c` keeps its safety margin, and `extra` more, from what the
    /// robot sees (`clearance` away) where it stands.
    fn fits_here(&self, clearance: f64, c: usize, extra: f64) -> bool {
        clearance >= self.configs[c].half_width + self.params.safety_margin + extra
    }

    /// The widest configuration wider than `want` (and no wider than `gap_choice`, Table 1
    /// at the gap ahead) that fits here and along the way toward `aim` for `lookahead`
    /// metres, both by `widen_margin` more than its safety margin: a robot widens only
    /// where it will not have to narrow again at once. `want` when none does.
    fn widen(&self, pos: Vec2, aim: Vec2, want: usize, gap_choice: Option<usize>, clearance: f64) -> usize {
        let p = &self.params;
        let width = |c: usize| self.configs[c].half_width;
        let ahead = self.point_ahead(pos, aim);
        for &c in &self.by_width {
            if width(c) <= width(want) {
                break;
            }
            if gap_choice.is_some_and(|g| width(c) > width(g)) {
                continue;
            }
            if self.fits_here(clearance, c, p.widen_margin)
                && self.segment_clear(pos, ahead, width(c) + p.safety_margin + p.widen_margin)
            {
                return c;
            }
        }
        want
    }

    /// The point `lookahead` metres from `pos` toward `aim` (`aim` itself when nearer).
    fn point_ahead(&self, pos: Vec2, aim: Vec2) -> Vec2 {
        let d = aim - pos;
        let n = d.norm();
        if n > 1e-9 {
            pos + d * (self.params.lookahead.min(n) / n)
        } else {
            pos
        }
    }

    /// The configurations a move is tried in, in order: `want` first, then the narrower
    /// ones, widest first; and, with real bodies, last the present `config` when it is
    /// wider than `want` (a narrower body may not fit where the robot stands, so it goes on
    /// as it is).
    fn config_order(&self, config: usize, want: usize) -> impl Iterator<Item = usize> + '_ {
        let want_w = self.configs[want].half_width;
        let keep = (self.bodies && self.configs[config].half_width > want_w).then_some(config);
        std::iter::once(want)
            .chain(self.by_width.iter().copied().filter(move |&c| self.configs[c].half_width < want_w))
            .chain(keep)
    }

    /// The first configuration of [`Planner::config_order`] that has a clear move toward
    /// `aim` (backing up with `reverse`), and that move.
    fn first_move(&self, pose: &Pose, config: usize, want: usize, aim: Vec2, reverse: bool) -> Option<(usize, Pose)> {
        self.config_order(config, want).find_map(|c| self.best_move(pose, c, aim, reverse).map(|(_, next)| (c, next)))
    }

    /// The move of this step and its configuration: forward in the first configuration
    /// that has one; else, with recovery on, a move that keeps only the clearance the
    /// robot has now; else, with real bodies that may back up, a move backward.
    fn find_move(&mut self, pose: &Pose, config: usize, want: usize, aim: Vec2) -> Option<(usize, Pose)> {
        if let Some(found) = self.first_move(pose, config, want, aim, false) {
            return Some(found);
        }
        if let Some(m) = self.recovery {
            if let Some(found) = self.recovery_move(pose, config, want, aim, m) {
                return Some(found);
            }
        }
        if self.reverse && self.bodies {
            return self.back_up(pose, config, want, aim);
        }
        None
    }

    /// A move for a robot that stands too close to what it sees for any move to keep the
    /// full clearance: the closed gaps' virtual edges are for routing, so a robot that
    /// finds itself among them may leave; real edges keep it at its present clearance
    /// (less 1 cm), but never below `half_width + min_margin`.
    fn recovery_move(
        &mut self,
        pose: &Pose,
        config: usize,
        want: usize,
        aim: Vec2,
        min_margin: f64,
    ) -> Option<(usize, Pose)> {
        let views = &self.views;
        self.close.retain(|&i| !views[i as usize].virtual_);
        let here = self.visible_clearance();
        for c in self.config_order(config, want) {
            let hw = self.configs[c].half_width;
            let r = (here - 0.01).min(hw + self.params.safety_margin).max(hw + min_margin);
            if let Some((_, next)) = self.best_move_r(pose, c, aim, r, false) {
                return Some((c, next));
            }
        }
        None
    }

    /// Nowhere to go forward: a long body pressed against what it drove up to cannot turn
    /// where it stands. It backs up, and remembers `pose` as a dead end so as not to come
    /// back this way until the body has found room to turn. When it cannot back up either,
    /// the dead ends that keep it from going forward are moot here: they are forgotten and
    /// the forward moves tried again.
    fn back_up(&mut self, pose: &Pose, config: usize, want: usize, aim: Vec2) -> Option<(usize, Pose)> {
        if let Some(found) = self.first_move(pose, config, want, aim, true) {
            self.mark_dead_end(pose);
            return Some(found);
        }
        if self.dead_ends.is_empty() {
            return None;
        }
        self.dead_ends.clear();
        self.first_move(pose, config, want, aim, false)
    }
}

/// Whether the end `end` of the edge `es[k]` (its other end `other`) is a silhouette
/// corner of its obstacle seen from `pos`: every edge of the obstacle meeting there lies on
/// one side of the line of sight through it, so a way past the obstacle can graze it.
/// Returns that side (the sign of the cross product of the line of sight and the edges).
fn silhouette_side(pos: Vec2, es: &[Edge], k: usize, end: Vec2, other: Vec2) -> Option<f64> {
    let ray = end - pos;
    let mut side = ray.cross(other - pos).signum();
    let mut silhouette = side != 0.0;
    for (m, f) in es.iter().enumerate() {
        if m == k {
            continue;
        }
        let o = if f.a == end {
            f.b
        } else if f.b == end {
            f.a
        } else {
            continue;
        };
        let s = ray.cross(o - pos).signum();
        if side == 0.0 {
            side = s;
            silhouette = s != 0.0;
        } else if s != 0.0 && s != side {
            silhouette = false;
        }
    }
    silhouette.then_some(side)
}

/// Candidate closest pairs of two segments: each end with its projection on the other,
/// or the crossing point.
fn closest_pairs(e: &Edge, f: &Edge) -> [(Vec2, Vec2); 5] {
    use crate::geometry::closest_point_segment as cp;
    [
        (e.a, cp(e.a, f.a, f.b)),
        (e.b, cp(e.b, f.a, f.b)),
        (cp(f.a, e.a, e.b), f.a),
        (cp(f.b, e.a, e.b), f.b),
        closest_points_segment_segment(e.a, e.b, f.a, f.b),
    ]
}

/// Distance from a point to a box (zero inside).
fn point_aabb_distance(p: Vec2, b: &Aabb) -> f64 {
    let dx = (b.min.x - p.x).max(p.x - b.max.x).max(0.0);
    let dy = (b.min.y - p.y).max(p.y - b.max.y).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

/// Distance between two boxes (zero when they overlap).
fn aabb_gap(a: &Aabb, b: &Aabb) -> f64 {
    let dx = (b.min.x - a.max.x).max(a.min.x - b.max.x).max(0.0);
    let dy = (b.min.y - a.max.y).max(a.min.y - b.max.y).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

/// The visibility field at `pose`: `field_length` along the heading from `field_rear`
/// behind the centre, `field_width` across, centred.
pub fn field_rect(pose: &Pose, p: &PlannerParams) -> OrientedRect {
    let axis = Vec2::from_angle(pose.heading);
    OrientedRect {
        center: pose.pos + axis * (p.field_length / 2.0 - p.field_rear),
        axis,
        half_length: p.field_length / 2.0,
        half_width: p.field_width / 2.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{body_rect, distance_rect_segment};
    use crate::scenario::Scenario;

    /// A 20 x 10 m world, the robot at (`start_x`, 5) heading for (18, 5), and a wall
    /// across it at x = 10-10.6 with one gap `width` wide centred on the line y = 5.
    fn one_gap(width: f64, start_x: f64) -> Scenario {
        let (lo, hi) = (5.0 - width / 2.0, 5.0 + width / 2.0);
        let text = format!(
            "name = \"gap\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [{start_x:?}, 5.0]\ngoal = [18.0, 5.0]\n\
             [[obstacles]]\npoints = [[10.0, 0.0], [10.6, 0.0], [10.6, {lo:?}], [10.0, {lo:?}]]\n\
             [[obstacles]]\npoints = [[10.0, {hi:?}], [10.6, {hi:?}], [10.6, 10.0], [10.0, 10.0]]\n"
        );
        Scenario::from_toml(&text, "gap").unwrap()
    }

    /// The wall with a 0.6 m gap, the robot just before it: by Table 1 only L fits.
    fn gap_wall() -> Scenario {
        one_gap(0.6, 9.35)
    }

    /// The distance of a body at `pose` to the scenario's obstacles and walls.
    fn clearance(sc: &Scenario, cfg: &Configuration, pose: &Pose) -> f64 {
        let r = body_rect(pose.pos, pose.heading, cfg.half_length, cfg.half_width);
        let walls = sc.world.walls();
        sc.world
            .obstacles
            .iter()
            .flat_map(|o| o.edges())
            .chain(walls)
            .map(|(a, b)| distance_rect_segment(&r, a, b))
            .fold(f64::INFINITY, f64::min)
    }

    /// The allowed configurations of `sc` and the index of the one named `name`.
    fn allowed_and(sc: &Scenario, name: &str) -> (Vec<Configuration>, usize) {
        let allowed: Vec<Configuration> = sc.allowed().into_iter().cloned().collect();
        let i = allowed.iter().position(|c| c.name == name).unwrap();
        (allowed, i)
    }

    #[test]
    fn a_step_in_the_open_goes_straight_at_the_goal_one_step_long() {
        // a box beside the way (its near side 1.2 m above the line) and nothing on it
        let text = "name = \"open\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
                    [[obstacles]]\npoints = [[6.0, 6.2], [7.0, 6.2], [7.0, 7.0], [6.0, 7.0]]\n";
        let sc = Scenario::from_toml(text, "open").unwrap();
        let allowed: Vec<Configuration> = sc.allowed().into_iter().cloned().collect();
        let mut planner = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
        let mut pose = Pose { pos: sc.start, heading: 0.0 };
        let mut config = 0;
        for k in 0..20 {
            let r = planner.step(&pose, config);
            let next = r.next.unwrap_or_else(|| panic!("step {k}: no move from {pose:?}"));
            let cfg = &allowed[r.config];
            let step = (cfg.speed * sc.params.dt).min(sc.params.max_step);
            assert_eq!(r.aim, sc.goal, "step {k}: the way is clear, the route is the goal");
            let moved = next.pos.dist(pose.pos);
            assert!(moved <= step + 1e-9, "step {k}: {moved} m, the step is {step} m");
            // the line to the goal is clear: each step lies on it, a whole step closer
            let closer = pose.pos.dist(sc.goal) - next.pos.dist(sc.goal);
            assert!((closer - step).abs() < 1e-9 && (next.pos.y - 5.0).abs() < 1e-9, "step {k}: {next:?}");
            assert!(clearance(&sc, cfg, &next) > sc.params.safety_margin, "step {k}: {next:?} too close");
            (pose, config) = (next, r.config);
        }
        assert!(pose.pos.x > 2.0 + 19.0 * 0.3, "{pose:?}");
    }

    #[test]
    fn a_narrow_gap_ahead_takes_the_widest_configuration_that_fits_it_by_table1() {
        let p = PlannerParams::default();
        // (gap width, Table 1's choice): T fits a wide gap; d fits 0.95 m, T does not; only
        // L fits 0.6 m
        for (width, expect) in [(2.0, "T"), (0.95, "d"), (0.6, "L")] {
            let sc = one_gap(width, 8.8);
            let (allowed, want) = allowed_and(&sc, expect);
            for c in &allowed {
                let wider = c.half_width > allowed[want].half_width;
                assert_eq!(fits_gap(width, c.half_width, &p), !wider, "gap {width}: {}", c.name);
            }
            // the real bodies line up with a gap they cannot turn in; the paper's discs go
            // by the gap ahead alone
            for bodies in [true, false] {
                let mut planner = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
                planner.set_bodies(bodies);
                let pose = Pose { pos: sc.start, heading: 0.0 };
                let r = planner.step(&pose, 0);
                let what = format!("gap {width}, bodies {bodies}: {r:?}");
                assert_eq!(allowed[r.config].name, expect, "{what}");
                let next = r.next.expect("a move");
                assert!(next.pos.x > pose.pos.x, "{what}");
                assert!(clearance(&sc, &allowed[r.config], &next) > sc.params.safety_margin, "{what}");
            }
        }
    }

    #[test]
    fn a_transformation_into_a_longer_body_where_it_does_not_fit_is_refused() {
        let sc = gap_wall();
        let (allowed, l) = allowed_and(&sc, "L");
        // T stands before the wall, turned 0.5 rad off the gap: L standing here would put
        // its nose into the wall
        let pose = Pose { pos: sc.start, heading: 0.5 };
        assert!(clearance(&sc, &allowed[0], &pose) > sc.params.safety_margin);
        assert!(clearance(&sc, &allowed[l], &pose) <= 0.0);
        let mut planner = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
        let r = planner.step(&pose, 0);
        assert_ne!(r.config, l, "transformed into L where its body does not fit");
        // it turns onto the gap's centre line first; there L fits and the robot transforms
        let next = r.next.expect("a move");
        assert!(next.pos.dist(pose.pos) < 1e-9 && next.heading.abs() < 0.05, "{next:?}");
        let r = planner.step(&next, r.config);
        assert_eq!(r.config, l);
        assert!(clearance(&sc, &allowed[l], &next) > sc.params.safety_margin);
    }

    #[test]
    fn with_discs_the_planner_moves_as_the_paper_does() {
        let sc = gap_wall();
        let allowed: Vec<Configuration> = sc.allowed().into_iter().cloned().collect();
        let pose = Pose { pos: sc.start, heading: 0.5 };
        let mut planner = Planner::new(&sc.world, &sc.params, &allowed, sc.goal);
        planner.set_bodies(false);
        let r = planner.step(&pose, 0);
        // no lining up: the disc transforms and steps on at once
        assert!(r.next.is_some_and(|n| n.pos.dist(pose.pos) > 0.1), "{r:?}");
    }
}
