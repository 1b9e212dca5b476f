//! The narrowest disc's cost to the goal on a lattice fixed in the world, kept from one
//! plan to the next, re-aimed at the robot and repaired where obstacles were added.
//!
//! [`super::body_lattice::DiscDistance`] is built afresh for each search, on a lattice
//! anchored at the search's start. A robot that plans again and again over a memory that
//! grows a little between plans pays for that table each time, although most of it is
//! unchanged. This field is the same backward A* from the goal, on a lattice anchored at
//! the goal, and it lives between plans:
//! - **Re-aimed.** The search heads for the robot (a consistent estimate: the lattice's
//!   free-space distance). When the robot moves, the open points are queued again with the
//!   distance to where it is now; a settled point's cost does not depend on the estimate,
//!   so everything settled stays.
//! - **Repaired.** An added obstacle blocks the free points within the disc's radius of
//!   it, and may block the moves (each checked along its length) from the points within
//!   that radius plus half the longest move. Those points, and every settled or queued
//!   point whose way to the goal went through one (its descendants in the search tree),
//!   are forgotten, and the settled points next to a forgotten one are expanded again.
//!   Added obstacles only lengthen ways, so every other settled point keeps its cost. A
//!   removed obstacle that does not lie on one still there (an edge seen longer) may free
//!   a point or a move (a way may have shortened): the field starts over.
//!
//! The costs are the exact least costs on the field's lattice whatever the history, so a
//! search that reads them gives the same path however the field got there. A body search
//! on a lattice anchored elsewhere reads the field between the four lattice points around
//! each of its states ([`DiscField::value_at`]): an estimate within a spacing's worth of
//! the table's, not a lower bound, which is why only the body route's horizon search uses
//! it.

use super::body_lattice::{Lattice, NO_PATH};
use super::disc_checks::DiscChecks;
use crate::geometry::{distance2_point_segment, Aabb, Vec2};
use crate::world::{Obstacle, World};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

/// No point: a seed's parent.
const NONE: u32 = u32::MAX;

/// Most lattice points a field covers; a larger lattice goes without one.
const MAX_POINTS: usize = 8_000_000;

/// What a field is for; it is kept while this stays the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FieldKey {
    /// The walls.
    pub bounds: Aabb,
    /// The goal (a lattice point) and how near counts as there.
    pub goal: Vec2,
    pub tol: f64,
    /// The lattice's spacing and headings.
    pub spacing: f64,
    pub headings: usize,
    /// The disc's radius, margin included.
    pub radius: f64,
    /// What a metre costs, before the body search's rounding to units.
    pub per_metre: f64,
}

/// A queued point: (cost plus estimate, `u64::MAX` minus cost, point): the least estimate
/// first, and among equal estimates the deeper (nearer the robot) first.
type Entry = Reverse<(u64, u64, u32)>;

/// The kept field (see the module documentation).
#[derive(Clone)]
pub(crate) struct DiscField {
    key: FieldKey,
    lat: Lattice,
    i0: i64,
    j0: i64,
    nx: usize,
    ny: usize,
    /// Where the disc fits, point by point and move by move.
    checks: DiscChecks,
    cost: Vec<u64>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    /// Settled points to expand again (a neighbour of theirs was forgotten).
    reopen: Vec<bool>,
    /// The settled points in the order they were settled (parents before children).
    order: Vec<u32>,
    heap: BinaryHeap<Entry>,
    /// Each direction's lattice step and cost.
    steps: Vec<((i32, i32), u64)>,
    /// Where the search heads, and the estimate's cost units per metre.
    origin: Vec2,
    /// Whether points were queued without the estimate (they are until the next aim).
    unaimed: bool,
    estimate_per_metre: f64,
    /// The obstacles the field was computed over (`None`: not computed yet).
    obstacles: Option<Vec<Obstacle>>,
    /// Scratch: forgotten points, and their marks.
    forgotten: Vec<u32>,
    mark: Vec<bool>,
    step_cost: fn(f64, f64) -> u64,
}

impl DiscField {
    /// An empty field for `key` (`None`: the lattice is too large). `step_cost(len,
    /// per_metre)` prices a straight drive of `len` metres as the body search does.
    pub fn new(key: FieldKey, step_cost: fn(f64, f64) -> u64) -> Option<DiscField> {
        let (b, s, o) = (key.bounds, key.spacing, key.goal);
        let lo = |v: f64, o: f64| ((v - o) / s).ceil();
        let hi = |v: f64, o: f64| ((v - o) / s).floor();
        let (i0, i1) = (lo(b.min.x, o.x), hi(b.max.x, o.x));
        let (j0, j1) = (lo(b.min.y, o.y), hi(b.max.y, o.y));
        let (nx, ny) = (i1 - i0 + 1.0, j1 - j0 + 1.0);
        if !(s > 0.0 && nx >= 1.0 && ny >= 1.0 && nx * ny <= MAX_POINTS as f64) {
            return None;
        }
        let (nx, ny) = (nx as usize, ny as usize);
        let n = nx * ny;
        let lat = Lattice::new(key.headings);
        let checks = DiscChecks::new(&lat, s, key.radius, n);
        let steps = lat
            .axes
            .iter()
            .zip(&lat.len)
            .flat_map(|(&(x, y), &l)| {
                let w = step_cost(l * s, key.per_metre);
                [((x, y), w), ((-x, -y), w)]
            })
            .collect();
        Some(DiscField {
            key,
            lat,
            i0: i0 as i64,
            j0: j0 as i64,
            nx,
            ny,
            checks,
            cost: vec![NO_PATH; n],
            parent: vec![NONE; n],
            closed: vec![false; n],
            reopen: vec![false; n],
            order: Vec::new(),
            heap: BinaryHeap::new(),
            steps,
            origin: o,
            unaimed: false,
            estimate_per_metre: step_cost(1.0, key.per_metre) as f64 * (1.0 - 2e-5),
            obstacles: None,
            forgotten: Vec::new(),
            mark: vec![false; n],
            step_cost,
        })
    }

    /// What the field is for.
    pub fn key(&self) -> &FieldKey {
        &self.key
    }

    /// Brings the field up to `world` (whose bounds are the key's) and aims it at `origin`.
    pub fn update(&mut self, world: &World, origin: Vec2) {
        let repaired = match self.obstacles.take() {
            Some(old) => self.repair(world, &old),
            None => false,
        };
        if !repaired {
            self.restart(world);
        }
        self.obstacles = Some(world.obstacles.clone());
        self.aim(origin);
    }

    /// The disc's cost to the goal from `p`: interpolated bilinearly between the four
    /// lattice points around it when each has a way, else the least of theirs
    /// ([`NO_PATH`]: none has one).
    pub fn value_at(&mut self, world: &World, p: Vec2) -> u64 {
        let (x, y) = ((p.x - self.key.goal.x) / self.key.spacing, (p.y - self.key.goal.y) / self.key.spacing);
        if !(x.is_finite() && y.is_finite()) {
            return NO_PATH;
        }
        let (fi, fj) = (floor(x), floor(y));
        let (tx, ty) = (x - fi, y - fj);
        let (fi, fj) = (fi as i64, fj as i64);
        let c = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(di, dj)| self.get(world, fi + di, fj + dj));
        if c.iter().all(|&v| v != NO_PATH) {
            let [a, b, d, e] = c.map(|v| v as f64);
            let v = (a * (1.0 - tx) + b * tx) * (1.0 - ty) + (d * (1.0 - tx) + e * tx) * ty;
            return v as u64;
        }
        c.into_iter().min().unwrap_or(NO_PATH)
    }

    /// The disc's cost to the goal from lattice point (`i`, `j`) (offsets from the goal),
    /// settling points until it is settled.
    pub fn get(&mut self, world: &World, i: i64, j: i64) -> u64 {
        let Some(k) = self.index(i, j) else { return NO_PATH };
        if self.closed[k] {
            return self.cost[k];
        }
        if !self.free(world, k) {
            return NO_PATH;
        }
        while !self.closed[k] {
            let Some(Reverse((_, deep, u))) = self.heap.pop() else { break };
            let u = u as usize;
            if u64::MAX - deep != self.cost[u] {
                continue;
            }
            if self.closed[u] {
                if !self.reopen[u] {
                    continue;
                }
                self.reopen[u] = false;
            } else {
                self.closed[u] = true;
                self.order.push(u as u32);
            }
            self.expand(world, u);
        }
        if self.closed[k] {
            self.cost[k]
        } else {
            NO_PATH
        }
    }

    /// Relaxes the moves out of settled point `u`.
    fn expand(&mut self, world: &World, u: usize) {
        let cu = self.cost[u];
        let (ux, uy) = ((u % self.nx) as i64, (u / self.nx) as i64);
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        for s in 0..self.steps.len() {
            let ((di, dj), w) = self.steps[s];
            let (x, y) = (ux + di as i64, uy + dj as i64);
            if !(0..nx).contains(&x) || !(0..ny).contains(&y) {
                continue;
            }
            let v = (y * nx + x) as usize;
            let nc = cu.saturating_add(w);
            if nc < self.cost[v] && !self.closed[v] && self.free(world, v) && self.move_free(world, u, v) {
                self.cost[v] = nc;
                self.parent[v] = u as u32;
                let f = nc.saturating_add(self.estimate(v));
                self.heap.push(Reverse((f, u64::MAX - nc, v as u32)));
            }
        }
    }

    /// Forgets everything and queues the goal's points.
    fn restart(&mut self, world: &World) {
        self.checks.reset();
        self.cost.fill(NO_PATH);
        self.parent.fill(NONE);
        self.closed.fill(false);
        self.reopen.fill(false);
        self.order.clear();
        self.heap.clear();
        self.unaimed = true;
        self.seed(world);
    }

    /// Queues the free points within the goal's tolerance, each at the cost of the
    /// straight line onto the goal where it has none lower.
    fn seed(&mut self, world: &World) {
        let (s, tol, goal) = (self.key.spacing, self.key.tol, self.key.goal);
        let r = (tol / s).ceil().min(self.nx.max(self.ny) as f64) as i64;
        for j in -r..=r {
            for i in -r..=r {
                let Some(k) = self.index(i, j) else { continue };
                let p = self.point(k);
                let c = (self.step_cost)(p.dist(goal), self.key.per_metre);
                if p.dist(goal) <= tol && c < self.cost[k] && self.free(world, k) {
                    self.cost[k] = c;
                    self.heap.push(Reverse((c, u64::MAX - c, k as u32)));
                }
            }
        }
    }

    /// Brings the field from the obstacles `old` to `world`'s without starting over; false
    /// when it must start over (an obstacle gone frees a point).
    fn repair(&mut self, world: &World, old: &[Obstacle]) -> bool {
        let bits = |o: &Obstacle| o.points.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]).collect::<Vec<u64>>();
        let before: HashSet<Vec<u64>> = old.iter().map(bits).collect();
        let now: HashSet<Vec<u64>> = world.obstacles.iter().map(bits).collect();
        // an obstacle gone may free a point or a move near it, and ways may shorten: the
        // field starts over, unless the obstacle lies on one still there (an edge seen
        // longer), which frees nothing
        let covered = |o: &Obstacle| {
            world
                .obstacles
                .iter()
                .any(|n| o.points.iter().all(|&p| n.edges().any(|(a, b)| distance2_point_segment(p, a, b) < 1e-18)))
        };
        if old.iter().any(|o| !now.contains(&bits(o)) && !covered(o)) {
            return false;
        }
        self.forgotten.clear();
        for o in world.obstacles.iter().filter(|o| !before.contains(&bits(o))) {
            self.for_each_point_near(o, |f, k| {
                // the disc here or a move from here may now pass too near it: this
                // point's way is searched again
                let p = f.point(k);
                if f.checks.touched_by(k, p, o) {
                    f.forgotten.push(k as u32);
                }
            });
        }
        if !self.forgotten.is_empty() {
            self.forget();
            // a point of the goal forgotten though the disc still fits there: its own
            // cost again, the way onto the goal being no move of the lattice
            self.seed(world);
        }
        true
    }

    /// Forgets the blocked points in `self.forgotten` and every point whose way went
    /// through one, and queues again the settled points next to them.
    fn forget(&mut self) {
        for &k in &self.forgotten {
            self.mark[k as usize] = true;
        }
        // parents are settled before their children: one pass finds every descendant
        for &k in &self.order {
            let p = self.parent[k as usize];
            if p != NONE && self.mark[p as usize] && !self.mark[k as usize] {
                self.mark[k as usize] = true;
                self.forgotten.push(k);
            }
        }
        // queued points reached from a forgotten one
        for Reverse((_, deep, u)) in self.heap.iter() {
            let u = *u as usize;
            let p = self.parent[u];
            if !self.closed[u] && u64::MAX - deep == self.cost[u] && p != NONE && self.mark[p as usize] && !self.mark[u]
            {
                self.mark[u] = true;
                self.forgotten.push(u as u32);
            }
        }
        let mark = &self.mark;
        self.order.retain(|&k| !mark[k as usize]);
        for &k in &self.forgotten {
            let k = k as usize;
            (self.cost[k], self.parent[k], self.closed[k], self.reopen[k]) = (NO_PATH, NONE, false, false);
        }
        // the settled points beside a forgotten one relax their moves again (queued at
        // their cost alone until the field is aimed)
        self.unaimed = true;
        for f in 0..self.forgotten.len() {
            let k = self.forgotten[f] as usize;
            let at = self.coords(k);
            for s in 0..self.steps.len() {
                let Some(v) = self.neighbour(at, s) else { continue };
                if self.closed[v] && !self.reopen[v] {
                    self.reopen[v] = true;
                    let c = self.cost[v];
                    self.heap.push(Reverse((c, u64::MAX - c, v as u32)));
                }
            }
        }
        for &k in &self.forgotten {
            self.mark[k as usize] = false;
        }
        self.forgotten.clear();
    }

    /// Queues the open points again with the estimate to `origin`.
    fn aim(&mut self, origin: Vec2) {
        if origin == self.origin && !self.unaimed {
            return;
        }
        (self.origin, self.unaimed) = (origin, false);
        let mut entries = std::mem::take(&mut self.heap).into_vec();
        entries.retain(|Reverse((_, deep, u))| {
            let u = *u as usize;
            u64::MAX - deep == self.cost[u] && (!self.closed[u] || self.reopen[u])
        });
        for Reverse((f, deep, u)) in entries.iter_mut() {
            *f = (u64::MAX - *deep).saturating_add(self.estimate(*u as usize));
        }
        self.heap = BinaryHeap::from(entries);
    }

    /// A lower bound on the cost from point `k` to the origin: the lattice's free-space
    /// distance, in cost units rounded down and shrunk by 2e-5 (so that it never exceeds
    /// a move's rounded cost plus the bound at the move's end).
    fn estimate(&self, k: usize) -> u64 {
        let x = self.lat.norm(self.point(k) - self.origin) * self.estimate_per_metre;
        if x.is_finite() && x > 0.0 {
            x.min(1e18) as u64
        } else {
            0
        }
    }

    /// Calls `f(self, k)` for each point `k` whose disc an obstacle could touch, or the
    /// moves from it (within the radius and half the longest move).
    fn for_each_point_near(&mut self, o: &Obstacle, mut f: impl FnMut(&mut Self, usize)) {
        let b = o.aabb.inflated(self.checks.reach());
        let (s, g) = (self.key.spacing, self.key.goal);
        let lo = |v: f64, o: f64, base: i64| (((v - o) / s).floor() as i64 - base).max(0);
        let (x0, x1) = (lo(b.min.x, g.x, self.i0), lo(b.max.x, g.x, self.i0) + 1);
        let (y0, y1) = (lo(b.min.y, g.y, self.j0), lo(b.max.y, g.y, self.j0) + 1);
        for y in y0..=y1.min(self.ny as i64 - 1) {
            for x in x0..=x1.min(self.nx as i64 - 1) {
                f(self, y as usize * self.nx + x as usize);
            }
        }
    }

    /// Point `k`'s column and row.
    #[inline]
    fn coords(&self, k: usize) -> (i64, i64) {
        ((k % self.nx) as i64, (k / self.nx) as i64)
    }

    /// The point one step `s` from the point at column and row `at`, if it is on the
    /// lattice.
    #[inline]
    fn neighbour(&self, at: (i64, i64), s: usize) -> Option<usize> {
        let ((di, dj), _) = self.steps[s];
        let (x, y) = (at.0 + di as i64, at.1 + dj as i64);
        (x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (x, y) = (i.checked_sub(self.i0)?, j.checked_sub(self.j0)?);
        (x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    fn point(&self, k: usize) -> Vec2 {
        point_at(self.key.goal, self.key.spacing, self.i0, self.j0, self.nx, k)
    }

    /// Whether the disc at point `k` keeps its radius from everything in `world`.
    fn free(&mut self, world: &World, k: usize) -> bool {
        let (goal, spacing, (i0, j0, nx)) = (self.key.goal, self.key.spacing, (self.i0, self.j0, self.nx));
        self.checks.free(world, k, || point_at(goal, spacing, i0, j0, nx, k))
    }

    /// Whether the disc keeps its radius all along the move between the free points `u`
    /// and `v`.
    fn move_free(&mut self, world: &World, u: usize, v: usize) -> bool {
        let (goal, spacing, (i0, j0, nx)) = (self.key.goal, self.key.spacing, (self.i0, self.j0, self.nx));
        self.checks.move_free(world, u, v, |k| point_at(goal, spacing, i0, j0, nx, k))
    }
}

impl std::fmt::Debug for DiscField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DiscField").field("key", &self.key).field("settled", &self.order.len()).finish()
    }
}

/// `x` rounded down, for `x` within the range of `i64` (without the library call that
/// `f64::floor` is on a baseline x86-64).
#[inline]
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// Point `k` of a field whose rows are `nx` points long, its first at lattice offsets
/// (`i0`, `j0`) from `goal` at `spacing`.
fn point_at(goal: Vec2, spacing: f64, i0: i64, j0: i64, nx: usize, k: usize) -> Vec2 {
    let (i, j) = ((k % nx) as i64 + i0, (k / nx) as i64 + j0);
    goal + Vec2::new(i as f64, j as f64) * spacing
}

#[cfg(test)]
mod tests {
    use super::super::body_lattice::DiscDistance;
    use super::*;

    fn cost(len: f64, per_metre: f64) -> u64 {
        (len * per_metre * 1e6).round() as u64
    }

    fn wall(x: f64, y0: f64, y1: f64) -> Obstacle {
        Obstacle::new(vec![Vec2::new(x, y0), Vec2::new(x, y1)])
    }

    /// The field, kept through added walls and a moving origin, against a table built
    /// afresh on each world, on points of the field's lattice.
    #[test]
    fn a_kept_field_has_the_costs_of_a_fresh_table_after_walls_are_added() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(12.0, 8.0) };
        let goal = Vec2::new(10.0, 4.0);
        let key = FieldKey { bounds, goal, tol: 0.05, spacing: 0.1, headings: 16, radius: 0.3, per_metre: 1.0 };
        let lat = Lattice::new(16);
        let walls = [wall(7.0, 1.0, 7.5), wall(4.0, 0.5, 6.0), wall(5.5, 6.0, 8.0), wall(8.0, 0.0, 3.0)];
        let origins = [Vec2::new(1.0, 4.0), Vec2::new(2.0, 3.0), Vec2::new(2.5, 1.5), Vec2::new(5.0, 7.0)];
        // each world's points asked for everywhere, or only near the robot until the last
        for everywhere in [true, false] {
            let mut field = DiscField::new(key, cost).unwrap();
            for n in 0..=walls.len() {
                let world = World::new(bounds, walls[..n].to_vec());
                let origin = origins[n.min(origins.len() - 1)];
                field.update(&world, origin);
                let per_metre = |l: f64| cost(l, 1.0);
                let mut fresh = DiscDistance::new(&world, &lat, goal, 0.1, 0.3, goal, 0.05, per_metre).unwrap();
                let (o, p) = (((origin.x - goal.x) / 0.1).round() as i64, ((origin.y - goal.y) / 0.1).round() as i64);
                let near = (-3..=3).flat_map(|a| (-3..=3).map(move |b| (o + a, p + b)));
                let all = (-100..=20).step_by(3).flat_map(|i| (-40..=40).step_by(3).map(move |j| (i, j)));
                let last = everywhere || n == walls.len();
                for (i, j) in near.chain(all.filter(|_| last)) {
                    assert_eq!(field.get(&world, i, j), fresh.get(i as i32, j as i32), "walls {n}, point ({i}, {j})");
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Walls added a few at a time (some of them extending an earlier one, as memory
        /// merges edges) while the robot moves: after each batch the kept field has the
        /// fresh table's cost at every point asked, wherever the earlier queries left it.
        #[test]
        fn the_kept_field_matches_a_fresh_table_through_any_additions(
            walls in proptest::collection::vec((0.5..11.5f64, 0.5..7.5f64, 0.3..4.0f64, 0.0..6.3f64, proptest::bool::ANY), 1..10),
            origins in proptest::collection::vec((0.3..11.7f64, 0.3..7.7f64), 4),
            batch in 1..4usize,
        ) {
            let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(12.0, 8.0) };
            let goal = Vec2::new(11.0, 4.0);
            let key = FieldKey { bounds, goal, tol: 0.05, spacing: 0.2, headings: 16, radius: 0.25, per_metre: 1.0 };
            let mut field = DiscField::new(key, cost).unwrap();
            let lat = Lattice::new(16);
            let mut obstacles: Vec<Obstacle> = Vec::new();
            for (n, chunk) in walls.chunks(batch).enumerate() {
                for &(x, y, len, angle, extend) in chunk {
                    let a = Vec2::new(x, y);
                    let b = a + Vec2::from_angle(angle) * len;
                    match obstacles.last_mut() {
                        // an edge seen further: the old one replaced by one that contains it
                        Some(last) if extend => {
                            let (p, q) = (last.points[0], last.points[1]);
                            *last = Obstacle::new(vec![p, q + (q - p) * 0.5]);
                        }
                        _ => obstacles.push(Obstacle::new(vec![a, b])),
                    }
                }
                let world = World::new(bounds, obstacles.clone());
                let (ox, oy) = origins[n % origins.len()];
                field.update(&world, Vec2::new(ox, oy));
                let mut fresh = DiscDistance::new(&world, &lat, goal, 0.2, 0.25, goal, 0.05, |l| cost(l, 1.0)).unwrap();
                let (oi, oj) = (((ox - goal.x) / 0.2).round() as i64, ((oy - goal.y) / 0.2).round() as i64);
                let near = (-2..=2).flat_map(|a| (-2..=2).map(move |b| (oi + a, oj + b)));
                let some = (-55..=5).step_by(6).flat_map(|i| (-20..=20).step_by(5).map(move |j| (i, j)));
                for (i, j) in near.chain(some.filter(|_| n % 2 == 1)) {
                    proptest::prop_assert_eq!(field.get(&world, i, j), fresh.get(i as i32, j as i32), "batch {}, ({}, {})", n, i, j);
                }
            }
        }
    }

    /// The field made to see its wall again.
    fn closed_again(field: &mut DiscField) -> World {
        let closed = World::new(field.key.bounds, vec![wall(6.0, 0.0, 8.0)]);
        field.update(&closed, Vec2::new(2.0, 4.0));
        closed
    }

    #[test]
    fn a_wall_removed_starts_the_field_over_and_frees_the_way() {
        let bounds = Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(12.0, 8.0) };
        let goal = Vec2::new(10.0, 4.0);
        let key = FieldKey { bounds, goal, tol: 0.05, spacing: 0.1, headings: 16, radius: 0.3, per_metre: 1.0 };
        let mut field = DiscField::new(key, cost).unwrap();
        let closed = World::new(bounds, vec![wall(6.0, 0.0, 8.0)]);
        field.update(&closed, Vec2::new(2.0, 4.0));
        assert_eq!(field.get(&closed, -80, 0), NO_PATH);
        let open = World::new(bounds, vec![]);
        field.update(&open, Vec2::new(2.0, 4.0));
        assert_eq!(field.get(&open, -80, 0), 8_000_000);
        // off the lattice: between the costs of the points around it (7.9 and 8.0 m along
        // the axis, a little more a row below)
        let v = field.value_at(&open, Vec2::new(2.01, 3.98));
        assert!((7_990_000..8_005_000).contains(&v), "{v}");
        // where no point around has a way, none
        let closed = closed_again(&mut field);
        assert_eq!(field.value_at(&closed, Vec2::new(2.0, 4.0)), NO_PATH);
    }
}
