//! The body-aware reference planner: the shortest path of the robot's real bodies (its
//! oriented rectangles) over a lattice of poses, every move checked against the world.
//!
//! The disc reference ([`crate::baselines::reference`]) gives a lower bound on the real bodies'
//! shortest path; this planner gives a path the bodies can drive, so the two bracket the
//! real optimum. Its records pass the auditor's body model (`run::verify::verify`).
//!
//! # Method
//!
//! **States.** A state is a lattice point (the start plus `spacing` times a pair of
//! integers), an *axis* (one of the lattice's directions, taken with its opposite: a body
//! is symmetric and may drive either way along its axis, as a tracked robot reverses) and
//! a configuration. With 16 headings the directions are (1,0), (2,1), (1,1), (1,2),
//! (0,1), ... and their opposites, 8 axes; with 32 (the default) also (3,1), (3,2), (2,3),
//! (1,3), ...: every straight move lands on a lattice point.
//!
//! **Moves**, each checked with the real body keeping more than the margin
//! ([`BodyReferenceOptions::margin`], by default the scenario's `safety_margin`) from every
//! obstacle and wall ([`BodyClearance`]):
//!
//! - *drive* forward or backward along the axis to the next lattice point (the body
//!   sweeps [`crate::geometry::drive_rect`]); cost its length (Length) or its length over
//!   the configuration's speed (Time);
//! - *turn* in place to the neighbouring axis (checked by
//!   [`crate::geometry::turn_clears`]); cost [`BodyReferenceOptions::turn_cost`], which
//!   only breaks ties toward fewer turns;
//! - *transform* standing to another allowed configuration (the new body clear at the
//!   same pose); cost `turn_cost` (Length) or [`BodyReferenceOptions::transform_time`]
//!   (Time).
//!
//! The start pose keeps the scenario's `start_heading`: its first moves turn in place
//! onto each axis (by the smaller rotation to the nearer end of it) or transform. From a
//! state within the goal tolerance the search may *finish*: turn to line up with the goal
//! and drive straight onto it, when that is clear, or else stop where it is (cost as if
//! it drove on, plus two turns, so an exact finish is preferred).
//!
//! **Search.** A* (in the order of the `pathfinding` crate's `astar`) on integer costs
//! (micrometres or microseconds). The heuristic is the lattice's own free-space distance
//! (the gauge of the polygon of its unit directions, never below the Euclidean distance),
//! less what the last straight move onto the goal can save, over the fastest speed for
//! Time: admissible and consistent, so the path is optimal on the lattice up to the tie
//! costs. A budget ([`BodyReferenceOptions::max_expansions`], optionally a time limit)
//! ends a search that would take too long: outcome `timeout`, never a hang.
//!
//! # Output
//!
//! [`plan_body_reference`] gives a [`RunRecord`] (planner `reference-body`): a turn in
//! place is a step at the same position with the new heading (consecutive turns merged),
//! a transformation two steps at the same position, and straight drives cut into steps of
//! at most [`BodyReferenceOptions::max_step`]; each step's heading is the body's heading
//! during the drive into it. When the lattice holds no path the outcome is `unreachable`
//! and the start is the only step, as for [`crate::baselines::reference::plan_reference`].
//! [`body_path`] gives the same steps with the search's figures, or why it failed.

use super::body_lattice::{half_turn, DiscDistance, Lattice, NO_PATH};
use super::body_search::{Astar, Blocks};
use super::body_shortcut::{shortcut, Bodies, Move};
use super::disc_field::{DiscField, FieldKey};
use crate::baselines::reference::Objective;
use crate::geometry::{drive_rect, wrap_angle, Aabb, Pose, Vec2};
use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::Scenario;
use crate::world::robot::Configuration;
use crate::world::{BodyClearance, World};
use std::cell::RefCell;
use std::f64::consts::PI;
use std::time::Instant;

/// Options of the body-aware reference planner.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyReferenceOptions {
    /// What to minimise. Default [`Objective::Length`].
    pub objective: Objective,
    /// Lattice spacing, metres (at least 0.005). Default 0.1: on the benchmark's random
    /// worlds 0.05 m is 3.5 times slower for paths 0.2% shorter (docs/body-reference.md).
    pub spacing: f64,
    /// Lattice headings: 8, 16 or 32 (any other number counts as 32). Default 32: paths
    /// within 1.3% of the straight line in the open (16 headings: 2.8%), and on the
    /// random worlds shorter and fewer unreachable than 16 headings at 0.05 m, in less time.
    pub headings: usize,
    /// Cost of a turn in place by one lattice heading, and under Length of a
    /// transformation: metres (Length) or seconds (Time). It breaks ties toward fewer
    /// turns; no record counts it. Default 0.001.
    pub turn_cost: f64,
    /// Time of one transformation, seconds: its cost under Time, and the time it takes in
    /// the Time objective's records. Default 2.0.
    pub transform_time: f64,
    /// Clearance every move keeps from obstacles and walls, metres; `None`: the
    /// scenario's `params.safety_margin`. Default none.
    pub margin: Option<f64>,
    /// Most states the search expands before it gives up (outcome `timeout`). Default
    /// 4 000 000 (some 0.6 GB of search tables at most).
    pub max_expansions: usize,
    /// Most wall time of the search, seconds, before it gives up (outcome `timeout`);
    /// `None`: no limit (the result then depends on nothing but the inputs). Default none.
    pub time_limit: Option<f64>,
    /// Longest step of the record, metres (at most 0.5). Default 0.45.
    pub max_step: f64,
    /// At most this many steps in the record: a longer path is cut there, with outcome
    /// `timeout`. `None`: every step. Default none.
    pub max_steps: Option<usize>,
    /// Cost of a metre driven backward, over one driven forward; `None`: the body drives
    /// either way along its axis at the same cost, and states do not tell the two apart
    /// (the shortest path). With a value, each state knows which way the body faces, so a
    /// robot that senses ahead of it can be kept to driving forward. Default none.
    pub reverse_cost: Option<f64>,
    /// The heuristic's weight (weighted A*): above 1 the search expands far fewer states
    /// and its path costs at most this many times the lattice's optimum. Default 1 (the
    /// optimum).
    pub heuristic_weight: f64,
    /// The clearance beyond the margin a drive keeps where it has room, metres: a metre
    /// driven closer than that to anything costs [`BodyReferenceOptions::room_cost`] more,
    /// so the path hugs what it passes only where going round costs more (for a robot
    /// whose map is off by some centimetres here and there, as a navigation stack's
    /// inflation cost does). Default 0 (off: the shortest path).
    pub room: f64,
    /// See [`BodyReferenceOptions::room`]: the extra cost of a metre driven without that
    /// room, as a fraction. Default 0.5.
    pub room_cost: f64,
    /// Search only this far from the start, metres: the first state this far out ends
    /// the search, its cost to the goal taken as the narrowest disc's over the lattice (a
    /// receding horizon: the path is the real bodies' up to there, the disc's way
    /// beyond). `None` (or 0): the whole way to the goal. Default none.
    pub horizon: Option<f64>,
    /// With a horizon: the headings (8, 16 or 32) of the lattice on which the narrowest
    /// disc's cost beyond it is kept between plans (see `run::body_route`); fewer make
    /// the estimate coarser and higher, and the search faster. `None`: `headings`.
    /// Default none.
    pub horizon_headings: Option<usize>,
    /// Estimate with the disc of the narrowest half-width rather than of the least
    /// half-length or half-width. A body drives along its heading, so its way is its
    /// width wide wherever it moves; only where it stands (the start, the goal, a
    /// transformation) is its own rectangle shorter than that disc where it is shorter
    /// than wide (T). Tighter for such bodies alone (fewer states expanded, and the way
    /// beyond a horizon closer to theirs), but not a lower bound within that difference of
    /// those places: a search that finds no way with it proves nothing. Default false.
    pub width_estimate: bool,
    /// Drive straight between the lattice path's corners wherever the body turns and
    /// drives clear (`baselines::body_shortcut`), as a path follower does: shorter than
    /// the lattice's optimum, by up to its 1.3% in the open. Default false (the lattice's
    /// optimum).
    pub shortcut: bool,
}

impl Default for BodyReferenceOptions {
    fn default() -> Self {
        BodyReferenceOptions {
            objective: Objective::Length,
            spacing: 0.1,
            headings: 32,
            turn_cost: 0.001,
            transform_time: 2.0,
            margin: None,
            max_expansions: 4_000_000,
            time_limit: None,
            max_step: 0.45,
            max_steps: None,
            reverse_cost: None,
            heuristic_weight: 1.0,
            room: 0.0,
            room_cost: 0.5,
            horizon: None,
            horizon_headings: None,
            width_estimate: false,
            shortcut: false,
        }
    }
}

/// A path of the real bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPath {
    /// The poses of the run record, from the start.
    pub steps: Vec<Step>,
    /// Total length, metres.
    pub length: f64,
    /// The objective's value as searched, turn costs included (metres or seconds).
    pub cost: f64,
    /// Whether the path ends on the goal itself (else it stops within the goal tolerance:
    /// no clear straight drive onto the goal was found).
    pub exact_goal: bool,
    /// States the search expanded.
    pub expanded: usize,
    /// Whether the path ends at the search's horizon
    /// ([`BodyReferenceOptions::horizon`]) rather than at the goal.
    pub at_horizon: bool,
    /// The narrowest disc's cost from the start to the goal on the lattice (metres or
    /// seconds): a lower bound on `cost` when the path reaches the goal. Infinite when the
    /// disc does not fit where the body starts (with
    /// [`BodyReferenceOptions::width_estimate`]).
    pub disc_cost: f64,
}

/// Why [`body_path`] found no path.
#[derive(Clone, Debug, PartialEq)]
pub enum NoBodyPath {
    /// The search went through every reachable state: the lattice holds no path.
    Unreachable {
        /// States expanded.
        expanded: usize,
    },
    /// The budget ran out first.
    Budget {
        /// States expanded.
        expanded: usize,
        /// Which budget.
        reason: String,
    },
    /// The scenario cannot be searched (say, the start pose is not clear).
    Invalid(String),
}

impl NoBodyPath {
    /// States the search expanded before it failed.
    pub fn expanded(&self) -> usize {
        match self {
            NoBodyPath::Unreachable { expanded } | NoBodyPath::Budget { expanded, .. } => *expanded,
            NoBodyPath::Invalid(_) => 0,
        }
    }
}

impl std::fmt::Display for NoBodyPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoBodyPath::Unreachable { expanded } => {
                write!(f, "no lattice path reaches the goal ({expanded} states expanded)")
            }
            NoBodyPath::Budget { expanded, reason } => write!(f, "{reason} ({expanded} states expanded)"),
            NoBodyPath::Invalid(m) => write!(f, "{m}"),
        }
    }
}

/// One search of the lattice: the world, the bodies, where from and where to.
/// [`body_path`] makes it of a scenario; the navigator of what the robot remembers.
#[derive(Clone, Debug)]
pub struct BodyTask<'a> {
    /// The obstacles and walls every move keeps clear of.
    pub world: &'a World,
    /// The bodies; the path's configurations index this list.
    pub configurations: Vec<&'a Configuration>,
    /// Where the robot stands and which way it faces.
    pub start: Pose,
    /// Its configuration there, an index into `configurations`.
    pub start_configuration: usize,
    /// The target.
    pub goal: Vec2,
    /// How near the target counts as there, metres.
    pub goal_tolerance: f64,
    /// Clearance every move keeps from obstacles and walls, metres.
    pub margin: f64,
    /// Extra cost of a metre driven in a body, as a fraction, for each allowed body wider
    /// than it: with 0.001 a metre in the narrowest of three costs 1.002. The path then keeps
    /// the widest body that fits, as Table 1 does, and takes it back after a narrow
    /// passage. 0 for the shortest path (the reference).
    pub narrow_cost: f64,
    /// Longest record step, metres, per configuration (else
    /// [`BodyReferenceOptions::max_step`] for all).
    pub step_lengths: Option<Vec<f64>>,
}

/// Most configurations one search takes.
const MAX_CONFIGS: usize = 16;
/// Axis value of the start state (position the start, heading the scenario's).
const START: u8 = u8::MAX;
/// Axis value of the goal reached by a straight drive onto it.
const GOAL_DRIVE: u8 = u8::MAX - 1;
/// Axis value of the goal reached by stopping within the tolerance.
const GOAL_STOP: u8 = u8::MAX - 2;
/// Axis value of the end at the horizon (the state's point; the disc's cost beyond).
const HORIZON: u8 = u8::MAX - 3;

/// Whether a state ends a search.
fn is_end(n: &Node) -> bool {
    n.axis == GOAL_DRIVE || n.axis == GOAL_STOP || n.axis == HORIZON
}
/// Integer cost units per metre (Length) or second (Time).
const UNITS: f64 = 1e6;

/// A search state: lattice offsets from the start, axis (or a special value) and
/// configuration index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Node {
    i: i32,
    j: i32,
    axis: u8,
    cfg: u8,
}

/// The estimate of a state the disc cannot reach the goal from: above every real cost.
const UNREACHED: u64 = 1 << 60;

/// The heuristic `h` times `weight` (1 leaves it as it is).
fn weigh(h: u64, weight: f64) -> u64 {
    if weight == 1.0 {
        h
    } else {
        (h as f64 * weight).min(1e18) as u64
    }
}

/// A cost in integer units (rounded; negative, NaN or infinite as 0 or the largest).
fn units(x: f64) -> u64 {
    if x.is_nan() || x <= 0.0 {
        0
    } else {
        (x * UNITS).round().min(1e18) as u64
    }
}

/// What the search knows that does not change: the lattice, the task, the costs.
struct Geo<'a> {
    lat: Lattice,
    cfgs: Vec<&'a Configuration>,
    /// The cost of a metre in each configuration, relative to the widest's.
    factor: Vec<f64>,
    /// The cost of a metre backward over one forward, when states know the facing.
    reverse: Option<f64>,
    start: Vec2,
    heading0: f64,
    cfg0: usize,
    goal: Vec2,
    tol: f64,
    spacing: f64,
    margin: f64,
    time: bool,
    /// What a metre costs at best (1, or 1 / the fastest speed).
    per_metre: f64,
    turn: u64,
    transform: u64,
    /// [`BodyReferenceOptions::horizon`], squared (infinite: none).
    horizon2: f64,
    /// [`BodyReferenceOptions::room`] and the factor of a drive's cost without it.
    room: f64,
    cramped: f64,
    /// The disc's cost to the goal.
    table: RefCell<Table<'a>>,
    /// Each lattice point's estimate, once computed (`u64::MAX`: not yet): every state
    /// at a point shares it.
    estimates: RefCell<Blocks<u64>>,
    /// The cost of one lattice step along each axis in each configuration
    /// ([`Geo::drive_cost`]), at `cfg * axes + axis`.
    step: Vec<u64>,
}

/// Where the search reads the disc's cost to the goal.
enum Table<'a> {
    /// Nowhere: the lattice is too large for a table.
    None,
    /// A table on the search's own lattice, built for it.
    Exact(Box<DiscDistance<'a>>),
    /// A field kept between searches, on a lattice anchored at the goal, read between
    /// the four points of its lattice around each state's ([`DiscField::value_at`]).
    Kept { field: &'a mut DiscField, world: &'a World, start: Vec2, spacing: f64 },
}

impl Table<'_> {
    /// The disc's cost to the goal from lattice point (`i`, `j`) of the search
    /// ([`NO_PATH`]: none; `None`: no table).
    fn get(&mut self, i: i32, j: i32) -> Option<u64> {
        match self {
            Table::None => None,
            Table::Exact(t) => Some(t.get(i, j)),
            Table::Kept { field, world, start, spacing } => {
                Some(field.value_at(world, *start + Vec2::new(i as f64, j as f64) * *spacing))
            }
        }
    }
}

impl Geo<'_> {
    /// Whether the disc relaxation can reach the goal from lattice point (`i`, `j`) (true
    /// without a table).
    fn hopeful(&self, i: i32, j: i32) -> bool {
        self.estimate(i, j) < UNREACHED
    }

    fn pos(&self, n: &Node) -> Vec2 {
        self.point(n.i, n.j)
    }

    /// The lattice point (`i`, `j`) (offsets from the start).
    fn point(&self, i: i32, j: i32) -> Vec2 {
        self.start + Vec2::new(i as f64, j as f64) * self.spacing
    }

    /// How many axes a state may have: the lattice's, or twice as many (each facing)
    /// when states know which way the body faces.
    fn axes(&self) -> usize {
        self.lat.axes.len() * if self.reverse.is_some() { 2 } else { 1 }
    }

    /// The heading of a state's body (modulo pi when states do not know the facing).
    fn heading(&self, n: &Node) -> f64 {
        let k = self.lat.axes.len();
        match self.lat.angle.get(n.axis as usize % k.max(1)) {
            Some(&a) if (n.axis as usize) < self.axes() => a + if n.axis as usize >= k { PI } else { 0.0 },
            _ => self.heading0,
        }
    }

    /// The lattice step forward along axis `a`.
    fn step_of(&self, a: usize) -> (i32, i32) {
        let k = self.lat.axes.len();
        let (x, y) = self.lat.axes[a % k];
        if a >= k {
            (-x, -y)
        } else {
            (x, y)
        }
    }

    /// The neighbouring axis of `a` counter-clockwise (`up`) or clockwise, and the signed
    /// rotation to it.
    fn turn(&self, a: usize, up: bool) -> (usize, f64) {
        let k = self.lat.axes.len();
        let (b, delta) = self.lat.turn(a % k, up);
        if self.reverse.is_none() {
            return (b, delta);
        }
        let n = 2 * k;
        (if up { (a + 1) % n } else { (a + n - 1) % n }, delta)
    }

    /// The rotation from heading `h` to axis `a`: to its nearer end when states do not
    /// know the facing.
    fn rotation_to(&self, a: usize, h: f64) -> f64 {
        let to = self.heading(&Node { i: 0, j: 0, axis: a as u8, cfg: 0 });
        if self.reverse.is_some() {
            wrap_angle(to - h)
        } else {
            half_turn(to - h)
        }
    }

    /// `a`, emptied for a search over the lattice points inside `bounds`.
    fn astar(&self, bounds: Aabb, mut a: Astar<Node>) -> Astar<Node> {
        let (i0, i1, j0, j1) = self.range(bounds);
        a.reset(i0, i1, j0, j1, self.slots());
        a
    }

    /// `b`, emptied for the estimates' cache over the lattice points inside `bounds`.
    fn estimates(&self, bounds: Aabb, mut b: Blocks<u64>) -> Blocks<u64> {
        let (i0, i1, j0, j1) = self.range(bounds);
        b.reset(i0, i1, j0, j1, 1, u64::MAX);
        b
    }

    /// `b`, emptied for the checks' memo over the lattice points inside `bounds`.
    fn memo(&self, bounds: Aabb, mut b: Blocks<u8>) -> Blocks<u8> {
        let (i0, i1, j0, j1) = self.range(bounds);
        b.reset(i0, i1, j0, j1, self.lat.axes.len() * self.cfgs.len(), 0);
        b
    }

    /// The lattice offsets of the points inside `bounds` (and the start's).
    fn range(&self, bounds: Aabb) -> (i64, i64, i64, i64) {
        let lo = |v: f64, o: f64| ((v - o) / self.spacing).ceil() as i64;
        let hi = |v: f64, o: f64| ((v - o) / self.spacing).floor() as i64;
        let (i0, i1) = (lo(bounds.min.x, self.start.x), hi(bounds.max.x, self.start.x));
        let (j0, j1) = (lo(bounds.min.y, self.start.y), hi(bounds.max.y, self.start.y));
        (i0.min(0), i1.max(0), j0.min(0), j1.max(0))
    }

    /// States per lattice point: every axis and the four special values, per configuration.
    fn slots(&self) -> usize {
        (self.axes() + 4) * self.cfgs.len()
    }

    /// A state's lattice point and slot there.
    fn locate(&self, n: &Node) -> (i32, i32, usize) {
        let k = self.axes();
        let a = if (n.axis as usize) < k { n.axis as usize } else { k + (u8::MAX - n.axis) as usize };
        (n.i, n.j, n.cfg as usize * (k + 4) + a)
    }

    /// With [`Geo::step`] filled in.
    fn with_steps(mut self) -> Self {
        let k = self.lat.axes.len();
        self.step =
            (0..self.cfgs.len() * k).map(|s| self.drive_cost(self.lat.len[s % k] * self.spacing, s / k)).collect();
        self
    }

    /// The cost of driving `len` metres in configuration `cfg`.
    fn drive_cost(&self, len: f64, cfg: usize) -> u64 {
        let len = len * self.factor[cfg];
        units(if self.time { len / self.cfgs[cfg].speed } else { len })
    }

    /// A lower bound on the cost from `n` to the goal (see the module documentation).
    fn heuristic(&self, n: &Node) -> u64 {
        if is_end(n) {
            return 0;
        }
        self.estimate(n.i, n.j)
    }

    /// The estimate at lattice point (`i`, `j`): the larger of the free-space bound and
    /// the disc's cost ([`UNREACHED`] where the disc has no way).
    fn estimate(&self, i: i32, j: i32) -> u64 {
        let mut cache = self.estimates.borrow_mut();
        let slot = cache.get_mut(i, j, 0);
        if *slot == u64::MAX {
            let v = self.goal - self.point(i, j);
            let lower = v.norm().max(self.lat.norm(v) - (self.lat.ratio - 1.0) * self.tol);
            let x = lower * self.per_metre * UNITS;
            let geo = if x.is_finite() && x > 0.0 { x.floor().min(1e18) as u64 } else { 0 };
            *slot = match self.table.borrow_mut().get(i, j) {
                Some(t) => geo.max(t.min(UNREACHED)),
                None => geo,
            };
        }
        *slot
    }
}

/// What the search changes: the clearance queries' scratch space, what they found, and
/// the budget.
struct Mover<'a> {
    bc: BodyClearance<'a>,
    /// Per lattice point, axis (either facing) and configuration, the bits of [`Check`]:
    /// the states that share a sweep (both facings, both ends of a drive, both ways of a
    /// turn) share its check.
    memo: Blocks<u8>,
    expanded: usize,
    max_expansions: usize,
    deadline: Option<Instant>,
    stopped: Option<String>,
}

/// A move's check kept in [`Mover::memo`]: a bit for whether it was made and one for
/// whether it was clear.
#[derive(Clone, Copy)]
enum Check {
    /// The turn from the axis to the next one counter-clockwise.
    Turn = 1,
    /// The drive from the point one step along the axis.
    Drive = 4,
    /// The body standing along the axis.
    Stand = 16,
    /// The drive from the point one step along the axis, keeping the margin plus the room.
    Roomy = 64,
}

impl Mover<'_> {
    /// The check `check` of the body `cfg` at lattice point (`i`, `j`) along `axis` (of
    /// the lattice's, not facing), made by `test` the first time it is asked for.
    #[allow(clippy::too_many_arguments)]
    fn checked(
        &mut self,
        g: &Geo,
        (i, j): (i32, i32),
        axis: usize,
        cfg: usize,
        check: Check,
        test: impl FnOnce(&mut BodyClearance) -> bool,
    ) -> bool {
        let slot = cfg * g.lat.axes.len() + axis;
        let (made, clear) = (check as u8, 2 * check as u8);
        let bits = self.memo.get_mut(i, j, slot);
        if *bits & made != 0 {
            return *bits & clear != 0;
        }
        let ok = test(&mut self.bc);
        *bits |= made | if ok { clear } else { 0 };
        ok
    }

    /// Whether the body `cfg` drives clear between lattice point `from` and the next one
    /// along `axis` in the direction `dir` (the axis's step or its opposite).
    fn drive_clear(&mut self, g: &Geo, from: (i32, i32), dir: (i32, i32), axis: usize, cfg: usize) -> bool {
        self.drive_keeps(g, from, dir, axis, cfg, Check::Drive, g.margin)
    }

    /// Whether that drive keeps [`BodyReferenceOptions::room`] beyond the margin too (true
    /// when there is no such room to keep).
    fn drive_roomy(&mut self, g: &Geo, from: (i32, i32), dir: (i32, i32), axis: usize, cfg: usize) -> bool {
        g.room <= 0.0 || self.drive_keeps(g, from, dir, axis, cfg, Check::Roomy, g.margin + g.room)
    }

    /// The check `check` of that drive: its swept body keeps `clearance`.
    #[allow(clippy::too_many_arguments)]
    fn drive_keeps(
        &mut self,
        g: &Geo,
        from: (i32, i32),
        (di, dj): (i32, i32),
        axis: usize,
        cfg: usize,
        check: Check,
        clearance: f64,
    ) -> bool {
        let (x, y) = g.lat.axes[axis];
        // the sweep is checked from the end it leaves along the axis's own direction
        let lo = if (di, dj) == (x, y) { from } else { (from.0 + di, from.1 + dj) };
        let body = g.cfgs[cfg];
        let (a, b) = (g.point(lo.0, lo.1), g.point(lo.0 + x, lo.1 + y));
        self.checked(g, lo, axis, cfg, check, |bc| {
            bc.clear(&drive_rect(a, b, body.half_length, body.half_width), clearance)
        })
    }

    /// Whether the body `cfg` at lattice point `at` turns clear between `axis` and its
    /// neighbour counter-clockwise (`up`) or clockwise.
    fn turn_clear(&mut self, g: &Geo, at: (i32, i32), axis: usize, up: bool, cfg: usize) -> bool {
        let k = g.lat.axes.len();
        // the sweep is checked counter-clockwise from the lower axis of the two
        let lo = if up { axis } else { (axis + k - 1) % k };
        let (_, delta) = g.lat.turn(lo, true);
        let (p, h, body) = (g.point(at.0, at.1), g.lat.angle[lo], g.cfgs[cfg]);
        self.checked(g, at, lo, cfg, Check::Turn, |bc| {
            bc.turn_clear(p, h, h + delta, body.half_length, body.half_width, g.margin)
        })
    }

    /// Whether the body `cfg` stands clear at lattice point `at` along `axis`.
    fn stand_clear(&mut self, g: &Geo, at: (i32, i32), axis: usize, cfg: usize) -> bool {
        let (p, h, body) = (g.point(at.0, at.1), g.lat.angle[axis], g.cfgs[cfg]);
        self.checked(g, at, axis, cfg, Check::Stand, |bc| {
            bc.stands_clear(p, h, body.half_length, body.half_width, g.margin)
        })
    }

    /// Whether the budget allows one more expansion.
    fn charge(&mut self) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        if self.expanded >= self.max_expansions {
            self.stopped = Some(format!("the search budget of {} states ran out", self.max_expansions));
            return false;
        }
        if let Some(d) = self.deadline {
            if self.expanded % 1024 == 0 && Instant::now() >= d {
                self.stopped = Some("the search's time limit ran out".into());
                return false;
            }
        }
        self.expanded += 1;
        true
    }

    /// The successors of `n`.
    fn successors(&mut self, g: &Geo, n: &Node, out: &mut Vec<(Node, u64)>) {
        if is_end(n) || !self.charge() {
            return;
        }
        let (p, h, c) = (g.pos(n), g.heading(n), n.cfg as usize);
        // beyond the horizon the disc's cost ends the search (without a table, a lattice
        // too large for one, the search goes on to the goal)
        if n.axis != START && (p - g.start).norm2() >= g.horizon2 {
            if let Some(beyond) = g.table.borrow_mut().get(n.i, n.j) {
                if beyond != NO_PATH {
                    out.push((Node { axis: HORIZON, ..*n }, beyond));
                }
                return;
            }
        }
        let cfg = g.cfgs[c];
        if n.axis == START {
            for a in 0..g.axes() {
                let delta = g.rotation_to(a, h);
                // no turn at all where the start lies along the axis (say, it stands where
                // a drive of the last path ended): the body stands clear, as checked below
                if delta.abs() <= 1e-12 {
                    out.push((Node { axis: a as u8, ..*n }, 0));
                } else if self.bc.turn_clear(p, h, h + delta, cfg.half_length, cfg.half_width, g.margin) {
                    out.push((Node { axis: a as u8, ..*n }, g.turn));
                }
            }
        } else {
            let a = n.axis as usize;
            let (di, dj) = g.step_of(a);
            for sign in [1, -1] {
                let back = if sign < 0 { g.reverse.unwrap_or(1.0) } else { 1.0 };
                let (Some(i), Some(j)) = (n.i.checked_add(sign * di), n.j.checked_add(sign * dj)) else { continue };
                let next = Node { i, j, ..*n };
                if !g.hopeful(i, j) {
                    continue;
                }
                let (dir, axis) = ((sign * di, sign * dj), a % g.lat.axes.len());
                if self.drive_clear(g, (n.i, n.j), dir, axis, c) {
                    let mut cost = g.step[c * g.lat.axes.len() + axis];
                    if !self.drive_roomy(g, (n.i, n.j), dir, axis, c) {
                        cost = (cost as f64 * g.cramped).min(1e18) as u64;
                    }
                    out.push((next, if back == 1.0 { cost } else { (cost as f64 * back).min(1e18) as u64 }));
                }
            }
            for up in [true, false] {
                let (b, _) = g.turn(a, up);
                if self.turn_clear(g, (n.i, n.j), a % g.lat.axes.len(), up, c) {
                    out.push((Node { axis: b as u8, ..*n }, g.turn));
                }
            }
        }
        for (k, other) in g.cfgs.iter().enumerate() {
            if k == c {
                continue;
            }
            let clear = if n.axis == START {
                self.bc.stands_clear(p, h, other.half_length, other.half_width, g.margin)
            } else {
                self.stand_clear(g, (n.i, n.j), n.axis as usize % g.lat.axes.len(), k)
            };
            if clear {
                out.push((Node { cfg: k as u8, ..*n }, g.transform));
            }
        }
        if let Some(fin) = self.finish(g, p, h, c) {
            out.push(fin);
        }
    }

    /// The move onto the goal from `p` (heading `h`, configuration `c`) within the
    /// tolerance: a turn and a straight drive when clear, else a stop.
    fn finish(&mut self, g: &Geo, p: Vec2, h: f64, c: usize) -> Option<(Node, u64)> {
        let d = p.dist(g.goal);
        if d.is_nan() || d > g.tol {
            return None;
        }
        let node = |axis: u8| Node { i: 0, j: 0, axis, cfg: 0 };
        if d < 1e-9 {
            return Some((node(GOAL_DRIVE), 0));
        }
        let cfg = g.cfgs[c];
        let delta = half_turn((g.goal - p).angle() - h);
        let turn = if delta.abs() > 1e-12 { g.turn } else { 0 };
        let drive = g.drive_cost(d, c);
        if self.bc.turn_clear(p, h, h + delta, cfg.half_length, cfg.half_width, g.margin)
            && self.bc.clear(&drive_rect(p, g.goal, cfg.half_length, cfg.half_width), g.margin)
        {
            Some((node(GOAL_DRIVE), drive + turn))
        } else {
            Some((node(GOAL_STOP), drive + 2 * g.turn))
        }
    }
}

/// The moves of the node chain `path`.
fn moves_of(g: &Geo, path: &[Node]) -> Vec<Move> {
    let mut out = Vec::new();
    let mut heading = g.heading0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let p = g.pos(&a);
        if b.axis == GOAL_DRIVE {
            if p.dist(g.goal) >= 1e-9 {
                let delta = half_turn((g.goal - p).angle() - heading);
                if delta.abs() > 1e-12 {
                    out.push(Move::Turn(delta));
                }
                out.push(Move::Drive { to: g.goal, dir: (i32::MAX, i32::MAX) });
            }
        } else if b.axis == GOAL_STOP || b.axis == HORIZON {
        } else if a.cfg != b.cfg {
            out.push(Move::Transform(b.cfg as usize));
        } else if a.axis == START {
            let delta = g.rotation_to(b.axis as usize, heading);
            if delta.abs() > 1e-12 {
                out.push(Move::Turn(delta));
                heading += delta;
            }
        } else if a.axis != b.axis {
            let up = g.turn(a.axis as usize, true);
            let delta = if up.0 == b.axis as usize { up.1 } else { g.turn(a.axis as usize, false).1 };
            out.push(Move::Turn(delta));
            heading += delta;
        } else {
            let dir = (b.i.saturating_sub(a.i), b.j.saturating_sub(a.j));
            out.push(Move::Drive { to: g.pos(&b), dir });
        }
    }
    out
}

/// The record's steps of `moves`: turns in a row merged, legs cut into steps of at most
/// `max_step`.
fn steps_of(g: &Geo, moves: &[Move], names: &[String], max_step: &[f64], ttime: f64) -> Vec<Step> {
    let (mut pos, mut heading, mut cfg, mut t) = (g.start, g.heading0, g.cfg0, 0.0);
    let step =
        |t: f64, p: Vec2, h: f64, c: usize| Step { t, x: p.x, y: p.y, heading: h, configuration: names[c].clone() };
    let mut steps = vec![step(0.0, pos, heading, cfg)];
    let mut k = 0;
    while k < moves.len() {
        match moves[k] {
            Move::Turn(d) => {
                let mut total = d;
                while let Some(&Move::Turn(d2)) = moves.get(k + 1) {
                    if (total + d2).abs() >= 0.9 * PI {
                        break;
                    }
                    total += d2;
                    k += 1;
                }
                heading += total;
                steps.push(step(t, pos, heading, cfg));
            }
            Move::Transform(c) => {
                cfg = c;
                t += ttime;
                steps.push(step(t, pos, heading, cfg));
            }
            Move::Drive { to, dir } => {
                let mut end = to;
                while let Some(&Move::Drive { to: next, dir: d2 }) = moves.get(k + 1) {
                    if d2 != dir {
                        break;
                    }
                    end = next;
                    k += 1;
                }
                let len = pos.dist(end);
                let n = (len / max_step[cfg]).ceil().max(1.0) as usize;
                let dt = len / n as f64 / g.cfgs[cfg].speed;
                for s in 1..=n {
                    let p = if s == n { end } else { pos + (end - pos) * (s as f64 / n as f64) };
                    t += dt;
                    steps.push(step(t, p, heading, cfg));
                }
                pos = end;
            }
        }
        k += 1;
    }
    steps
}

/// The search's fixed part for `task`, or why it cannot be searched.
fn prepare<'a>(task: &BodyTask<'a>, opts: &BodyReferenceOptions) -> Result<Geo<'a>, NoBodyPath> {
    let cfgs = task.configurations.clone();
    if cfgs.is_empty() || cfgs.len() > MAX_CONFIGS || task.start_configuration >= cfgs.len() {
        return Err(NoBodyPath::Invalid(format!(
            "the search takes 1 to {MAX_CONFIGS} configurations and starts in one of them, got {} and {}",
            cfgs.len(),
            task.start_configuration
        )));
    }
    let margin = task.margin;
    let numbers = [
        opts.spacing,
        opts.turn_cost,
        opts.transform_time,
        margin,
        task.goal_tolerance,
        task.narrow_cost,
        opts.room,
        opts.room_cost,
        opts.horizon.unwrap_or(0.0),
    ];
    let (start, goal) = (task.start.pos, task.goal);
    let finite = start.is_finite() && goal.is_finite() && task.start.heading.is_finite();
    if !(finite && numbers.iter().all(|x| x.is_finite() && *x >= 0.0)) {
        return Err(NoBodyPath::Invalid("non-finite or negative options or scenario numbers".into()));
    }
    let time = opts.objective == Objective::Time;
    let fastest = cfgs.iter().map(|c| c.speed).fold(0.0, f64::max);
    if time && !(fastest > 0.0 && fastest.is_finite()) {
        return Err(NoBodyPath::Invalid("the Time objective needs positive speeds".into()));
    }
    let wider = |c: &Configuration| cfgs.iter().filter(|o| o.half_width > c.half_width).count() as f64;
    Ok(Geo {
        lat: Lattice::new(opts.headings),
        factor: cfgs.iter().map(|c| 1.0 + task.narrow_cost * wider(c)).collect(),
        reverse: opts.reverse_cost.filter(|r| r.is_finite() && *r >= 1.0),
        start,
        heading0: task.start.heading,
        cfg0: task.start_configuration,
        goal,
        tol: task.goal_tolerance,
        spacing: opts.spacing.max(0.005),
        margin,
        time,
        per_metre: if time { 1.0 / fastest } else { 1.0 },
        turn: units(opts.turn_cost),
        transform: units(if time { opts.transform_time } else { opts.turn_cost }),
        horizon2: opts.horizon.filter(|h| *h > 0.0).map_or(f64::INFINITY, |h| h * h),
        room: opts.room,
        cramped: 1.0 + opts.room_cost,
        table: RefCell::new(Table::None),
        estimates: RefCell::new(Blocks::default()),
        step: Vec::new(),
        cfgs,
    }
    .with_steps())
}

/// The shortest path of the real bodies on the lattice (see the module documentation), or
/// why there is none.
pub fn body_path(scenario: &Scenario, opts: &BodyReferenceOptions) -> Result<BodyPath, NoBodyPath> {
    let configurations = scenario.allowed();
    if configurations.len() != scenario.configurations.len() {
        return Err(NoBodyPath::Invalid(format!(
            "the robot lacks some of the configurations {:?}",
            scenario.configurations
        )));
    }
    let task = BodyTask {
        world: &scenario.world,
        configurations,
        start: Pose { pos: scenario.start, heading: scenario.start_heading },
        start_configuration: 0,
        goal: scenario.goal,
        goal_tolerance: scenario.goal_tolerance,
        margin: opts.margin.unwrap_or(scenario.params.safety_margin),
        narrow_cost: 0.0,
        step_lengths: None,
    };
    search(&task, opts)
}

/// The path of [`body_path`] for any task: from any pose and configuration, over any
/// world (say, the obstacles a robot remembers).
pub fn search(task: &BodyTask, opts: &BodyReferenceOptions) -> Result<BodyPath, NoBodyPath> {
    search_kept(task, opts, None, &mut SearchScratch::default())
}

/// A drive of `len` metres at `per_metre` (cost of a metre before rounding), in units.
fn drive_units(len: f64, per_metre: f64) -> u64 {
    units(len * per_metre)
}

/// A search's per-state tables, kept between the searches of one robot so that each
/// search clears what the last one wrote instead of allocating (and zeroing) tables over
/// the whole world.
#[derive(Default)]
pub(crate) struct SearchScratch {
    astar: Astar<Node>,
    memo: Blocks<u8>,
    estimates: Blocks<u64>,
}

/// A copy starts empty: the tables are memory only, no search reads what the last wrote.
impl Clone for SearchScratch {
    fn clone(&self) -> Self {
        SearchScratch::default()
    }
}

impl std::fmt::Debug for SearchScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SearchScratch")
    }
}

/// [`search`], with a horizon reading the disc's cost from `kept` (made or made anew
/// there when it is for another goal, disc or lattice) instead of a table of its own, and
/// its tables in `scratch`'s memory.
pub(crate) fn search_kept(
    task: &BodyTask,
    opts: &BodyReferenceOptions,
    kept: Option<&mut Option<DiscField>>,
    scratch: &mut SearchScratch,
) -> Result<BodyPath, NoBodyPath> {
    let g = prepare(task, opts)?;
    let mut bc = BodyClearance::new(task.world);
    let c0 = g.cfgs[g.cfg0];
    if !bc.stands_clear(g.start, g.heading0, c0.half_length, c0.half_width, g.margin) {
        return Err(NoBodyPath::Invalid(format!(
            "the start pose's body ({}) does not keep the margin of {} m from obstacles and walls",
            c0.name, g.margin
        )));
    }
    *g.estimates.borrow_mut() = g.estimates(task.world.bounds, std::mem::take(&mut scratch.estimates));
    let mut mv = Mover {
        bc,
        memo: g.memo(task.world.bounds, std::mem::take(&mut scratch.memo)),
        expanded: 0,
        max_expansions: opts.max_expansions,
        deadline: opts
            .time_limit
            .filter(|s| s.is_finite() && *s >= 0.0)
            .and_then(|s| Instant::now().checked_add(std::time::Duration::from_secs_f64(s.min(1e9)))),
        stopped: None,
    };
    let wide = opts.width_estimate;
    let half = |c: &&Configuration| if wide { c.half_width } else { c.half_length.min(c.half_width) };
    let radius = g.cfgs.iter().map(half).fold(f64::INFINITY, f64::min) + g.margin;
    let step_cost = |len: f64| drive_units(len, g.per_metre);
    let key = FieldKey {
        bounds: task.world.bounds,
        goal: g.goal,
        tol: g.tol,
        spacing: g.spacing,
        headings: opts.horizon_headings.unwrap_or(opts.headings),
        radius,
        per_metre: g.per_metre,
    };
    let field = kept.filter(|_| g.horizon2.is_finite()).and_then(|kept| {
        if kept.as_ref().is_none_or(|f| *f.key() != key) {
            *kept = DiscField::new(key, drive_units);
        }
        kept.as_mut()
    });
    *g.table.borrow_mut() = match field {
        Some(field) => {
            field.update(task.world, g.start);
            Table::Kept { field, world: task.world, start: g.start, spacing: g.spacing }
        }
        None => DiscDistance::new(task.world, &g.lat, g.start, g.spacing, radius, g.goal, g.tol, step_cost)
            .map_or(Table::None, |t| Table::Exact(Box::new(t))),
    };
    if !wide && !g.hopeful(0, 0) {
        scratch.memo = mv.memo;
        scratch.estimates = g.estimates.into_inner();
        return Err(NoBodyPath::Unreachable { expanded: 0 });
    }
    let start = Node { i: 0, j: 0, axis: START, cfg: g.cfg0 as u8 };
    let weight = if opts.heuristic_weight.is_finite() { opts.heuristic_weight.clamp(1.0, 10.0) } else { 1.0 };
    let mut astar = g.astar(task.world.bounds, std::mem::take(&mut scratch.astar));
    let found = astar.run(
        start,
        |n| g.locate(n),
        |n, out| mv.successors(&g, n, out),
        |n| weigh(g.heuristic(n), weight),
        is_end,
    );
    // the start's estimate, before the tables go back to the scratch
    let h0 = g.heuristic(&start);
    scratch.astar = astar;
    scratch.memo = std::mem::take(&mut mv.memo);
    scratch.estimates = g.estimates.take();
    let expanded = mv.expanded;
    let Some((path, cost)) = found else {
        return Err(match mv.stopped {
            Some(reason) => NoBodyPath::Budget { expanded, reason },
            None => NoBodyPath::Unreachable { expanded },
        });
    };
    let max_step = if opts.max_step.is_finite() && opts.max_step > 0.0 { opts.max_step.min(0.5) } else { 0.45 };
    let step_lengths = match &task.step_lengths {
        Some(l) if l.len() == g.cfgs.len() => {
            l.iter().map(|&x| if x > 0.0 { x.min(max_step) } else { max_step }).collect()
        }
        _ => vec![max_step; g.cfgs.len()],
    };
    let ttime = if g.time { opts.transform_time } else { 0.0 };
    let names: Vec<String> = g.cfgs.iter().map(|c| c.name.clone()).collect();
    let mut moves = moves_of(&g, &path);
    if opts.shortcut {
        let facing = g.reverse.is_some();
        let mut bodies = Bodies { bc: &mut mv.bc, cfgs: &g.cfgs, margin: g.margin, facing, axes: &g.lat.angle };
        moves = shortcut(&moves, g.start, g.heading0, g.cfg0, &mut bodies);
    }
    let steps = steps_of(&g, &moves, &names, &step_lengths, ttime);
    let length = steps.windows(2).map(|w| w[0].pos().dist(w[1].pos())).sum();
    let exact_goal = path.last().is_some_and(|n| n.axis == GOAL_DRIVE);
    let at_horizon = path.last().is_some_and(|n| n.axis == HORIZON);
    // the width's disc may not stand where the body does (see width_estimate)
    let disc_cost = if h0 >= UNREACHED { f64::INFINITY } else { h0 as f64 / UNITS };
    Ok(BodyPath { steps, length, cost: cost as f64 / UNITS, exact_goal, expanded, at_horizon, disc_cost })
}

/// The body-aware reference planner's run record (planner `reference-body`; it draws
/// nothing at random, so the record's seed is 0): the path of [`body_path`] as steps;
/// outcome `unreachable` (no path on the lattice, or the scenario cannot be searched) or
/// `timeout` (the budget ran out) with the start as the only step.
///
/// ```
/// use shapeshift::baselines::body_reference::{plan_body_reference, BodyReferenceOptions};
/// use shapeshift::record::Outcome;
/// use shapeshift::scenario::Scenario;
/// let sc = Scenario::from_toml(
///     "name = \"open\"\nbounds = [0.0, 0.0, 12.0, 6.0]\nstart = [1.0, 3.0]\ngoal = [11.0, 3.0]\n",
///     "open.toml",
/// )
/// .unwrap();
/// let rec = plan_body_reference(&sc, &BodyReferenceOptions::default());
/// assert_eq!(rec.outcome, Outcome::Reached);
/// assert!((rec.path_length - 10.0).abs() < 1e-9); // straight along a lattice axis
/// assert!(shapeshift::run::verify::verify(&sc, &rec).is_empty());
/// ```
pub fn plan_body_reference(scenario: &Scenario, opts: &BodyReferenceOptions) -> RunRecord {
    let names = &scenario.configurations;
    let record = |outcome: Outcome, steps: Vec<Step>| {
        RunRecord::from_steps(&scenario.name, "reference-body", names.clone(), 0, outcome, steps, Vec::new())
    };
    match body_path(scenario, opts) {
        Ok(path) => {
            let mut steps = path.steps;
            let mut outcome = Outcome::Reached;
            if let Some(limit) = opts.max_steps {
                if steps.len() > limit.max(1) {
                    steps.truncate(limit.max(1));
                    outcome = Outcome::Timeout;
                }
            }
            record(outcome, steps)
        }
        Err(why) => {
            let outcome =
                if matches!(why, NoBodyPath::Budget { .. }) { Outcome::Timeout } else { Outcome::Unreachable };
            let start = Step {
                t: 0.0,
                x: scenario.start.x,
                y: scenario.start.y,
                heading: scenario.start_heading,
                configuration: names.first().cloned().unwrap_or_default(),
            };
            record(outcome, vec![start])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn half_turns_go_to_the_nearer_end_of_an_axis() {
        for k in -40..=40 {
            let a = k as f64 * 0.2;
            let h = half_turn(a);
            assert!(h > -FRAC_PI_2 - 1e-12 && h <= FRAC_PI_2 + 1e-12);
            // the same axis: a multiple of pi away
            let m = (a - h) / PI;
            assert!((m - m.round()).abs() < 1e-9, "{a} {h}");
        }
        assert_eq!(units(-1.0), 0);
        assert_eq!(units(f64::NAN), 0);
        assert_eq!(units(1.5), 1_500_000);
    }

    #[test]
    fn turns_and_transformations_become_steps_at_one_place() {
        let sc = Scenario::from_toml(
            "name = \"open\"\nbounds = [0.0, 0.0, 12.0, 8.0]\nstart = [2.0, 4.0]\ngoal = [10.0, 6.0]\nstart_heading = 3.0\n",
            "open.toml",
        )
        .unwrap();
        let path = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
        let steps = &path.steps;
        assert_eq!((steps[0].heading, steps[0].configuration.as_str()), (3.0, "T"));
        for w in steps.windows(2) {
            let moved = w[0].pos().dist(w[1].pos());
            assert!(moved <= 0.45 + 1e-9);
            // a step changes its place, its heading or its configuration, one at a time
            let turned = (w[0].heading - w[1].heading).abs() > 1e-12;
            let changed = w[0].configuration != w[1].configuration;
            assert_eq!((moved > 1e-12) as u8 + turned as u8 + changed as u8, 1, "{:?}", w);
        }
        // the first turn goes to the nearer end of an axis (from 3.0 rad to pi: reversing)
        assert!((steps[1].heading - 3.0).abs() < FRAC_PI_2);
        assert!(path.exact_goal);
        let last = steps.last().unwrap();
        assert!((last.x, last.y) == (10.0, 6.0));
    }

    #[test]
    fn with_room_the_path_keeps_it_where_going_round_is_cheap_and_hugs_without() {
        let sc = Scenario::from_toml(
            "name = \"block\"\nbounds = [0.0, 0.0, 16.0, 8.0]\nstart = [2.0, 4.0]\ngoal = [14.0, 4.0]\n\
             [[obstacles]]\npoints = [[7.0, 3.2], [9.0, 3.2], [9.0, 4.8], [7.0, 4.8]]\n",
            "block.toml",
        )
        .unwrap();
        let edges: Vec<_> = sc.world.obstacles.iter().flat_map(|o| o.edges()).collect();
        let least = |p: &BodyPath| {
            p.steps
                .iter()
                .map(|s| {
                    let body = sc.robot.get(&s.configuration).unwrap();
                    let r = crate::geometry::body_rect(s.pos(), s.heading, body.half_length, body.half_width);
                    edges
                        .iter()
                        .map(|&(a, b)| crate::geometry::distance2_rect_segment(&r, a, b))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        };
        let margin = sc.params.safety_margin;
        let tight = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
        let roomy = body_path(&sc, &BodyReferenceOptions { room: 0.3, ..Default::default() }).unwrap();
        // the shortest path passes the block at the margin, the other keeps the room too
        assert!(least(&tight) < margin + 0.05, "{}", least(&tight));
        assert!(least(&roomy) >= margin + 0.3 - 1e-9, "{}", least(&roomy));
        assert!(roomy.length > tight.length && roomy.length < 1.05 * tight.length);
        assert!(crate::run::verify::verify(&sc, &plan_body_reference(&sc, &Default::default())).is_empty());
        let roomy_record = plan_body_reference(&sc, &BodyReferenceOptions { room: 0.3, ..Default::default() });
        assert!(crate::run::verify::verify(&sc, &roomy_record).is_empty());
    }

    #[test]
    fn a_horizon_ends_the_search_where_the_disc_takes_over_and_prices_the_way_beyond() {
        let sc = Scenario::from_toml(
            "name = \"wall\"\nbounds = [0.0, 0.0, 30.0, 12.0]\nstart = [2.0, 6.0]\ngoal = [28.0, 6.0]\n\
             [[obstacles]]\npoints = [[15.0, 1.0], [15.5, 1.0], [15.5, 11.0], [15.0, 11.0]]\n",
            "wall.toml",
        )
        .unwrap();
        let whole = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
        let near = body_path(&sc, &BodyReferenceOptions { horizon: Some(4.0), ..Default::default() }).unwrap();
        assert!(whole.exact_goal && !whole.at_horizon);
        assert!(near.at_horizon && !near.exact_goal);
        // in the open the path runs straight out to the horizon, 4 m, and stops there
        let end = near.steps.last().unwrap().pos();
        assert!((end.dist(sc.start) - 4.0).abs() < 0.2, "{}", end.dist(sc.start));
        assert!((near.length - end.dist(sc.start)).abs() < 0.05, "{}", near.length);
        // its cost is the bodies' 4 m and the narrowest disc's way round the wall beyond:
        // no more than the whole way, no less than the disc's from the start
        assert!(near.cost <= whole.cost + 1e-6 && near.cost >= near.disc_cost - 1e-6);
        assert!(near.disc_cost > 26.0 + 0.5 && (near.disc_cost - whole.disc_cost).abs() < 1e-9);
        assert!(near.expanded < whole.expanded, "{} {}", near.expanded, whole.expanded);
        // a horizon that is no distance is refused, as the other options are
        for h in [-1.0, f64::NAN] {
            let bad = body_path(&sc, &BodyReferenceOptions { horizon: Some(h), ..Default::default() });
            assert!(matches!(bad, Err(NoBodyPath::Invalid(_))), "{h}: {bad:?}");
        }
    }

    #[test]
    fn a_start_hugging_an_edge_along_an_axis_drives_on_without_a_turn() {
        // d's side 0.3 m from its centre, the edge 1e-5 m beyond the margin: standing and
        // driving along x keep the margin, but not a turn's guard (TURN_GUARD)
        let margin = 0.02;
        let y = 5.0 + 0.3 + margin + 1e-5;
        let sc = Scenario::from_toml(
            &format!(
                "name = \"hug\"\nbounds = [0.0, 0.0, 12.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [9.0, 5.0]\n\
                 configurations = [\"d\"]\n\
                 [[obstacles]]\npoints = [[0.5, {y}], [11.5, {y}], [11.5, 9.0], [0.5, 9.0]]\n"
            ),
            "hug.toml",
        )
        .unwrap();
        let path = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
        assert!(path.exact_goal && (path.length - 7.0).abs() < 1e-9, "{}", path.length);
        assert!(crate::run::verify::verify(&sc, &plan_body_reference(&sc, &Default::default())).is_empty());
    }

    #[test]
    fn the_width_estimate_expands_fewer_states_for_a_body_shorter_than_wide() {
        // T alone (0.8 m long, 0.9 m wide) through a 1.1 m gap: its disc of the
        // half-length (0.4 m) would pass a 0.84 m gap the body cannot drive through
        let sc = Scenario::from_toml(
            "name = \"gap\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 3.0]\ngoal = [18.0, 3.0]\n\
             configurations = [\"T\"]\n\
             [[obstacles]]\npoints = [[10.0, 0.0], [10.3, 0.0], [10.3, 6.0], [10.0, 6.0]]\n\
             [[obstacles]]\npoints = [[10.0, 7.1], [10.3, 7.1], [10.3, 10.0], [10.0, 10.0]]\n",
            "gap.toml",
        )
        .unwrap();
        let exact = body_path(&sc, &BodyReferenceOptions::default()).unwrap();
        let wide = body_path(&sc, &BodyReferenceOptions { width_estimate: true, ..Default::default() }).unwrap();
        assert!(wide.expanded < exact.expanded, "{} {}", wide.expanded, exact.expanded);
        // the same way through the gap, to the tie costs
        assert!((wide.length - exact.length).abs() < 0.05, "{} {}", wide.length, exact.length);
        assert!(wide.disc_cost > exact.disc_cost);
        let rec = plan_body_reference(&sc, &BodyReferenceOptions { width_estimate: true, ..Default::default() });
        assert!(crate::run::verify::verify(&sc, &rec).is_empty());
    }

    #[test]
    fn with_the_width_estimate_a_body_that_starts_where_the_disc_does_not_fit_backs_out() {
        // T faces a wall 0.425 m ahead of its centre (a pose a run can reach, not a
        // scenario's start): its front keeps 0.025 m, more than the margin, but the disc of
        // its half-width and the margin (0.47 m) does not fit there, nor can it turn (its
        // half-diagonal is 0.6 m): it backs away first
        let robot = crate::world::robot::Robot::default();
        let wall = crate::world::Obstacle::new(vec![
            Vec2::new(6.0, 1.0),
            Vec2::new(6.5, 1.0),
            Vec2::new(6.5, 7.0),
            Vec2::new(6.0, 7.0),
        ]);
        let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(12.0, 8.0) }, vec![wall]);
        let task = BodyTask {
            world: &world,
            configurations: vec![robot.get("T").unwrap()],
            start: Pose { pos: Vec2::new(5.575, 4.0), heading: 0.0 },
            start_configuration: 0,
            goal: Vec2::new(1.5, 4.0),
            goal_tolerance: 0.05,
            margin: 0.02,
            narrow_cost: 0.0,
            step_lengths: None,
        };
        let wide = search(&task, &BodyReferenceOptions { width_estimate: true, ..Default::default() }).unwrap();
        assert!(wide.disc_cost.is_infinite() && wide.exact_goal);
        let exact = search(&task, &BodyReferenceOptions::default()).unwrap();
        assert!(
            exact.disc_cost.is_finite() && (wide.length - exact.length).abs() < 0.05,
            "{} {}",
            wide.length,
            exact.length
        );
        // it drives straight back (away from the wall) before any turn
        let first_move = wide.steps.iter().position(|s| s.pos().dist(task.start.pos) > 1e-9).unwrap();
        assert!(wide.steps[..first_move].iter().all(|s| (s.heading - 0.0).abs() < 1e-9));
        assert!(wide.steps[first_move].x < 5.575);
    }
}
