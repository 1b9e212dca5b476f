//! The route on memory: the shortest way to the target around everything the robot has
//! sensed so far, unknown space counted free.
//!
//! The route is a cost-to-go over a grid of square cells, computed from the target
//! (Dijkstra over 16 moves: the 8 neighbours and the knight's moves) around the remembered
//! obstacle segments grown by a clearance (and never by less than half a cell's diagonal,
//! so a segment closes every cell it passes through and no route crosses it). The
//! navigator's clearance is Table 1's for the narrowest allowed configuration (the least
//! half-gap it passes, [`crate::planning::field::fit_half_gap`]): a narrower body passes wherever a
//! wider one does, so the shortest way for any sequence of configurations is the narrowest
//! one's (the reference planner's `baselines::reference::Objective::Length` rule, on what
//! was sensed), and Table 1 picks the configuration at each gap on the way. The grid is
//! slightly optimistic (a cell is open when its centre is at least the clearance less half
//! a cell from every segment): it never closes a gap the narrowest configuration fits, and
//! the planner, which checks every move exactly, closes those it does not (they come back
//! as closed-gap segments, see [`crate::planning::escape::Memory::close_gap`]).
//!
//! The grid covers the box of what was sensed, the robot and the target (a shortest way
//! never leaves the convex hull of the obstacles, its start and its end), so its size
//! follows the sensed world, not the map's. It is rebuilt only when something new is
//! sensed on or beside the route the robot would follow: an obstacle elsewhere cannot
//! lengthen that route, so it stays the shortest.
//!
//! ```
//! use shapeshift::geometry::{Aabb, Vec2};
//! use shapeshift::planning::route::{RouteGrid, RouteParams};
//! let v = Vec2::new;
//! let bounds = Aabb { min: v(0.0, 0.0), max: v(20.0, 10.0) };
//! // a wall across the arena, open above y = 8
//! let wall = [(v(10.0, 0.0), v(10.0, 8.0))];
//! let mut grid = RouteGrid::default();
//! grid.build(&bounds, &wall, v(2.0, 2.0), v(18.0, 2.0), 0.3, &RouteParams::default());
//! // round the wall's end: 2 * hypot(8, 6.3) = 20.4 m, which the grid's moves
//! // overestimate by less than 3 %
//! let cost = grid.cost(v(2.0, 2.0));
//! assert!(cost > 20.3 && cost < 20.4 * 1.03, "{cost}");
//! // the field aims at the end of the wall, not through it
//! let aim = grid.aim(v(2.0, 2.0), 20.0, 2.0).unwrap();
//! assert!(aim.0.y > 7.5 && aim.0.x > 9.0 && aim.0.x < 11.0, "{:?}", aim);
//! ```

use crate::geometry::search::BestFirst;
use crate::geometry::{distance2_point_segment, Aabb, Vec2};
use crate::validate::require_positive;
use serde::{Deserialize, Serialize};

/// How the robot chooses its way between the obstacles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RouteMode {
    /// The shortest route over everything sensed so far ([`RouteGrid`]); the field aims at
    /// its next corner.
    Memory,
    /// The paper's local choice (Figure 2) among the gaps and corners in view only: the
    /// paper's method as published.
    Local,
    /// The shortest path of the real bodies over everything sensed so far, followed pose
    /// by pose (`run::body_route`); the field and the escape stand aside. The default.
    #[default]
    Body,
}

/// The route's coefficients (the `[planner.route]` table).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RouteParams {
    /// `body`, `memory` or `local` (see [`RouteMode`]). Default `body`; `local` is the
    /// paper's method as published.
    pub mode: RouteMode,
    /// Side of the route grid's square cells, metres. Default 0.2.
    pub cell: f64,
    /// Most cells in the route grid; a larger sensed area gets larger cells. Default 1000000.
    pub max_cells: usize,
    /// The field aims at the farthest point of the route within this distance that the
    /// robot can reach straight over what it remembers, metres. Default 8.0.
    pub aim_ahead: f64,
    /// The aim lies at least this far along the route, metres: past a corner the route
    /// hugs at the narrowest body's clearance, nearer than a wider body can go. Default 3.0.
    pub carrot: f64,
    /// With the `body` route: the extra cost of a metre in a body, as a fraction, for each
    /// allowed body wider than it, so the path keeps the widest body that fits wherever a
    /// narrower one saves no more than that. Default 0.001.
    pub narrow_cost: f64,
    /// With the `body` route: the path is planned again when something newly sensed
    /// blocks it within this distance ahead along it, metres (farther off, the robot
    /// keeps to it and sees more of what blocks it first). Default 6.0.
    pub replan_ahead: f64,
    /// With the `body` route: the cost of a metre driven backward over one forward. The
    /// robot senses ahead of its heading, so backing up drives into what it has not
    /// seen; it still may, where it cannot turn. Default 2.0.
    pub reverse_cost: f64,
    /// With the `body` route: the bodies' path is searched only this far out from the
    /// robot, metres, the narrowest disc's shortest way over memory beyond (a receding
    /// horizon), and planned again when less than half of it is left; 0 searches the
    /// whole way at every plan. Default 6.0.
    pub horizon: f64,
    /// With the `body` route and a horizon: when the path to the horizon costs more than
    /// this over the disc's whole way, metres, the bodies cannot follow the disc near the
    /// robot and the whole way is searched (as it is when no way out of the horizon is
    /// found). Default 3.0.
    pub horizon_slack: f64,
    /// With the `body` route and a horizon: the headings (8, 16 or 32) of the lattice the
    /// narrowest disc's way beyond the horizon is kept on, the horizon search's estimate.
    /// Fewer than the bodies' 32 make it coarser and a little higher (a 16-heading way is
    /// up to 2.8% longer than a 32-heading one, and a body search led by it turns off
    /// the disc's way less often): plans about twice as fast, paths a few tenths of a
    /// percent longer (see docs/experiments.md). Default 32.
    pub horizon_headings: usize,
    /// With the `body` route: each plan drives straight between its lattice corners
    /// wherever the bodies turn and drive clear, as a path follower would (the body-aware
    /// reference's `shortcut` option). Default true.
    pub shortcut: bool,
}

impl Default for RouteParams {
    fn default() -> Self {
        RouteParams {
            mode: RouteMode::Body,
            cell: 0.2,
            max_cells: 1_000_000,
            aim_ahead: 8.0,
            carrot: 3.0,
            narrow_cost: 0.001,
            replan_ahead: 6.0,
            reverse_cost: 2.0,
            horizon: 6.0,
            horizon_slack: 3.0,
            horizon_headings: 32,
            shortcut: true,
        }
    }
}

impl RouteParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        require_positive(
            &mut out,
            "planner.route.",
            &[
                ("cell", self.cell),
                ("aim_ahead", self.aim_ahead),
                ("carrot", self.carrot),
                ("replan_ahead", self.replan_ahead),
            ],
        );
        if !(self.reverse_cost.is_finite() && self.reverse_cost >= 1.0) {
            out.push(format!("planner.route.reverse_cost must be a finite number >= 1, got {}", self.reverse_cost));
        }
        if !(self.narrow_cost.is_finite() && self.narrow_cost >= 0.0) {
            out.push(format!("planner.route.narrow_cost must be a finite number >= 0, got {}", self.narrow_cost));
        }
        for (name, v) in [("horizon", self.horizon), ("horizon_slack", self.horizon_slack)] {
            if !(v.is_finite() && v >= 0.0) {
                out.push(format!("planner.route.{name} must be a finite number >= 0, got {v}"));
            }
        }
        if ![8, 16, 32].contains(&self.horizon_headings) {
            out.push(format!("planner.route.horizon_headings must be 8, 16 or 32, got {}", self.horizon_headings));
        }
        if self.max_cells < 4 {
            out.push(format!("planner.route.max_cells must be at least 4, got {}", self.max_cells));
        }
        out
    }
}

/// The moves between cells: the 8 neighbours and the 8 knight's moves, which bring the
/// grid's distances within 3 % of straight ones (8 neighbours alone overestimate by up to
/// 8 %, and their ties send the route along the grid's axes).
const NEIGHBOURS: [(i64, i64); 16] = [
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (-1, 1),
    (1, -1),
    (1, 1),
    (1, 2),
    (2, 1),
    (-1, 2),
    (-2, 1),
    (1, -2),
    (2, -1),
    (-1, -2),
    (-2, -1),
];

/// The two cells a knight's move `(di, dj)` passes through, relative to its start (for the
/// 8 neighbours, the start itself twice).
fn passed(di: i64, dj: i64) -> [(i64, i64); 2] {
    if dj.abs() == 2 {
        [(0, dj / 2), (di, dj / 2)]
    } else if di.abs() == 2 {
        [(di / 2, 0), (di / 2, dj)]
    } else {
        [(0, 0), (0, 0)]
    }
}

/// The cost-to-go to the target over a grid around remembered segments (see the module
/// docs). Buffers are kept between builds.
#[derive(Clone, Debug, Default)]
pub struct RouteGrid {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Distance from each cell's centre to the nearest segment or wall, capped.
    clear: Vec<f32>,
    /// The search from the target: the cost-to-go from each cell's centre.
    search: BestFirst<f64>,
    /// Cells whose clearance is at least this are open.
    open_at: f32,
    goal: Vec2,
    path: Vec<Vec2>,
    builds: usize,
}

impl RouteGrid {
    /// Computes the cost-to-go to `goal` within `bounds` around `segments`, each grown by
    /// `clearance`, over the box of the segments, `from` and `goal`.
    pub fn build(
        &mut self,
        bounds: &Aabb,
        segments: &[(Vec2, Vec2)],
        from: Vec2,
        goal: Vec2,
        clearance: f64,
        p: &RouteParams,
    ) {
        self.builds += 1;
        self.goal = goal;
        let mut bb = Aabb::of_points(&[from, goal]);
        for &(a, b) in segments {
            for q in [a, b] {
                bb.min.x = bb.min.x.min(q.x);
                bb.min.y = bb.min.y.min(q.y);
                bb.max.x = bb.max.x.max(q.x);
                bb.max.y = bb.max.y.max(q.y);
            }
        }
        let bb = bb.inflated(clearance + 4.0 * p.cell);
        let min = Vec2::new(bb.min.x.max(bounds.min.x), bb.min.y.max(bounds.min.y));
        let max = Vec2::new(bb.max.x.min(bounds.max.x), bb.max.y.min(bounds.max.y));
        let (w, h) = ((max.x - min.x).max(0.0), (max.y - min.y).max(0.0));
        let cell = p.cell.max((w * h / p.max_cells as f64).sqrt());
        self.cell = cell;
        self.origin = min;
        self.nx = ((w / cell).ceil() as usize).max(1);
        self.ny = ((h / cell).ceil() as usize).max(1);
        let n = self.nx * self.ny;
        let cap = (clearance + 2.0 * cell) as f32;
        self.clear.clear();
        self.clear.resize(n, cap);
        // a segment closes at least every cell it passes through (within half a diagonal of
        // the cell's centre): a barrier 8-neighbour moves cannot cross
        self.open_at = (clearance - 0.5 * cell).max(cell * (0.5 * std::f64::consts::SQRT_2 + 1e-6)) as f32;
        for j in 0..self.ny {
            for i in 0..self.nx {
                let c = self.centre(i, j);
                let k = j * self.nx + i;
                self.clear[k] = self.clear[k].min(bounds.inner_distance(c) as f32);
            }
        }
        let reach = cap as f64;
        for &(a, b) in segments {
            let (i0, j0) = self.index_of(Vec2::new(a.x.min(b.x) - reach, a.y.min(b.y) - reach));
            let (i1, j1) = self.index_of(Vec2::new(a.x.max(b.x) + reach, a.y.max(b.y) + reach));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let d = distance2_point_segment(self.centre(i, j), a, b).sqrt() as f32;
                    let k = j * self.nx + i;
                    if d < self.clear[k] {
                        self.clear[k] = d;
                    }
                }
            }
        }
        self.flood();
    }

    /// Dijkstra from the target's cell over the open cells.
    fn flood(&mut self) {
        let nx = self.nx;
        let mut search = std::mem::take(&mut self.search);
        search.reset(nx * self.ny);
        let (gi, gj) = self.index_of(self.goal);
        search.push((gj * nx + gi) as u32, self.goal.dist(self.centre(gi, gj)), 0.0);
        let step: [f64; 16] = std::array::from_fn(|n| {
            let (di, dj) = NEIGHBOURS[n];
            self.cell * ((di * di + dj * dj) as f64).sqrt()
        });
        search.run(
            |_| 0.0,
            |k, d, e| {
                let (i, j) = ((k as usize % nx) as i64, (k as usize / nx) as i64);
                for (n, (di, dj)) in NEIGHBOURS.into_iter().enumerate() {
                    if !self.move_open(i, j, di, dj) {
                        continue;
                    }
                    let m = (j + dj) as usize * nx + (i + di) as usize;
                    e.relax(m as u32, d + step[n]);
                }
            },
            |_| false,
        );
        self.search = search;
    }

    /// The cost-to-go from each cell's centre.
    #[inline]
    fn dist(&self) -> &[f64] {
        self.search.costs()
    }

    /// Whether the move `(di, dj)` from cell `(i, j)` stays inside the grid on open cells.
    fn move_open(&self, i: i64, j: i64, di: i64, dj: i64) -> bool {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let open =
            |a: i64, c: i64| a >= 0 && c >= 0 && a < nx && c < ny && self.clear[(c * nx + a) as usize] >= self.open_at;
        open(i + di, j + dj) && passed(di, dj).iter().all(|&(a, c)| open(i + a, j + c))
    }

    /// How many times the grid has been built.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// Whether the grid has been built and covers `p`.
    pub fn covers(&self, p: Vec2) -> bool {
        self.nx > 0
            && p.x >= self.origin.x
            && p.y >= self.origin.y
            && p.x <= self.origin.x + self.nx as f64 * self.cell
            && p.y <= self.origin.y + self.ny as f64 * self.cell
    }

    fn centre(&self, i: usize, j: usize) -> Vec2 {
        Vec2::new(self.origin.x + (i as f64 + 0.5) * self.cell, self.origin.y + (j as f64 + 0.5) * self.cell)
    }

    fn index_of(&self, p: Vec2) -> (usize, usize) {
        let i = ((p.x - self.origin.x) / self.cell).floor().max(0.0) as usize;
        let j = ((p.y - self.origin.y) / self.cell).floor().max(0.0) as usize;
        (i.min(self.nx - 1), j.min(self.ny - 1))
    }

    /// The cell to leave `p` from: its own, or when that is closed or cut off, the
    /// neighbour (within two cells) with the least cost-to-go plus the way to it.
    fn entry(&self, p: Vec2) -> Option<(usize, f64)> {
        if self.nx == 0 {
            return None;
        }
        let (i, j) = self.index_of(p);
        let k = j * self.nx + i;
        if self.dist()[k].is_finite() && self.clear[k] >= self.open_at {
            return Some((k, self.dist()[k] + p.dist(self.centre(i, j))));
        }
        let mut best: Option<(usize, f64)> = None;
        for dj in -2i64..=2 {
            for di in -2i64..=2 {
                let (a, c) = (i as i64 + di, j as i64 + dj);
                if a < 0 || c < 0 || a >= self.nx as i64 || c >= self.ny as i64 {
                    continue;
                }
                let m = c as usize * self.nx + a as usize;
                let v = self.dist()[m] + p.dist(self.centre(a as usize, c as usize));
                if v.is_finite() && best.is_none_or(|(_, b)| v < b) {
                    best = Some((m, v));
                }
            }
        }
        best
    }

    /// The cost-to-go from `p`, metres (infinite when the remembered obstacles cut `p`
    /// off from the target, or before the first build).
    pub fn cost(&self, p: Vec2) -> f64 {
        self.entry(p).map_or(f64::INFINITY, |(_, v)| v)
    }

    /// The route from `p` down the cost-to-go, as cell centres, for up to `length` metres
    /// (ending at the target when nearer); empty when `p` is cut off.
    pub fn path(&mut self, p: Vec2, length: f64) -> &[Vec2] {
        self.path.clear();
        let Some((mut k, _)) = self.entry(p) else { return &self.path };
        let nx = self.nx as i64;
        let mut walked = 0.0;
        loop {
            let (i, j) = ((k as i64 % nx), (k as i64 / nx));
            let here = self.centre(i as usize, j as usize);
            walked += self.path.last().map_or(0.0, |q: &Vec2| q.dist(here));
            self.path.push(here);
            if walked >= length {
                break;
            }
            let mut best = (self.dist()[k], k);
            for (di, dj) in NEIGHBOURS {
                if !self.move_open(i, j, di, dj) {
                    continue;
                }
                let m = ((j + dj) * nx + i + di) as usize;
                if self.dist()[m] < best.0 {
                    best = (self.dist()[m], m);
                }
            }
            if best.1 == k {
                // the target's cell
                if here.dist(self.goal) > 1e-9 {
                    self.path.push(self.goal);
                }
                break;
            }
            k = best.1;
        }
        &self.path
    }

    /// Whether the straight way `a`-`b` stays on open cells (sampled every half cell).
    pub fn straight(&self, a: Vec2, b: Vec2) -> bool {
        self.straight_at(a, b, self.open_at)
    }

    /// Whether the straight way `a`-`b` stays on cells whose clearance is at least `at`.
    fn straight_at(&self, a: Vec2, b: Vec2, at: f32) -> bool {
        let n = ((a.dist(b) / (0.5 * self.cell)).ceil() as usize).max(1);
        (0..=n).all(|s| {
            let q = a + (b - a) * (s as f64 / n as f64);
            let (i, j) = self.index_of(q);
            self.clear[j * self.nx + i] >= at
        })
    }

    /// Where the field should aim from `p`: the farthest point of the route within `ahead`
    /// metres in sight from `p` (no remembered segment crosses the way to it), and at
    /// least `carrot` metres along the route, with the cost-to-go from there. It lies
    /// past the route's next corner, which the robot then goes round with its own body's
    /// clearance. `None` when `p` is cut off from the target.
    pub fn aim(&mut self, p: Vec2, ahead: f64, carrot: f64) -> Option<(Vec2, f64)> {
        self.entry(p)?;
        let sight = (self.cell * 0.5 * std::f64::consts::SQRT_2) as f32;
        let len = self.path(p, ahead).len();
        let mut best = 0;
        for i in 1..len {
            if !self.straight_at(p, self.path[i], sight) {
                break;
            }
            best = i;
        }
        // round a corner the route hugs (at the narrowest body's clearance, nearer than a
        // wider body can go): aim at least `carrot` metres along it, past the corner
        let mut walked = p.dist(self.path[0]);
        for i in 1..len {
            if i > best && walked >= carrot {
                break;
            }
            walked += self.path[i - 1].dist(self.path[i]);
            best = best.max(i);
        }
        let q = self.path[best];
        let rest = if q == self.goal { 0.0 } else { self.cost(q) };
        Some((q, rest))
    }

    /// Whether a new segment `a`-`b` comes within the clearance (plus a cell) of the route
    /// from `p`: only then can it lengthen that route.
    pub fn touches_route(&mut self, p: Vec2, segments: &[(Vec2, Vec2)]) -> bool {
        if segments.is_empty() {
            return false;
        }
        let r = self.open_at as f64 + 2.0 * self.cell;
        let r2 = r * r;
        self.path(p, f64::INFINITY);
        let path = &self.path;
        segments.iter().any(|&(a, b)| {
            let bb = Aabb::of_points(&[a, b]).inflated(r);
            path.iter().any(|&q| bb.contains(q) && distance2_point_segment(q, a, b) < r2)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    fn arena() -> Aabb {
        Aabb { min: v(0.0, 0.0), max: v(20.0, 10.0) }
    }

    #[test]
    fn the_horizon_and_its_slack_are_checked() {
        assert!(RouteParams::default().problems().is_empty());
        let bad = RouteParams { horizon: -1.0, horizon_slack: f64::NAN, ..Default::default() };
        let p = bad.problems();
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].contains("planner.route.horizon ") && p[1].contains("planner.route.horizon_slack"), "{p:?}");
        // 0 is no horizon: the whole way
        assert!(RouteParams { horizon: 0.0, ..Default::default() }.problems().is_empty());
        // the estimate's lattice: one the body lattice knows
        for (h, ok) in [(8, true), (16, true), (32, true), (0, false), (24, false)] {
            let p = RouteParams { horizon_headings: h, ..Default::default() }.problems();
            assert_eq!(p.is_empty(), ok, "{h}: {p:?}");
            assert!(ok || p[0].contains("planner.route.horizon_headings must be 8, 16 or 32"), "{p:?}");
        }
    }

    #[test]
    fn open_space_costs_the_straight_distance() {
        let mut g = RouteGrid::default();
        g.build(&arena(), &[], v(2.0, 5.0), v(18.0, 5.0), 0.3, &RouteParams::default());
        approx::assert_abs_diff_eq!(g.cost(v(2.0, 5.0)), 16.0, epsilon = 0.3);
        let (aim, rest) = g.aim(v(2.0, 5.0), 100.0, 2.0).unwrap();
        assert_eq!(aim, v(18.0, 5.0));
        assert_eq!(rest, 0.0);
    }

    #[test]
    fn a_closed_wall_cuts_off_the_target() {
        let mut g = RouteGrid::default();
        let wall = [(v(10.0, 0.0), v(10.0, 10.0))];
        g.build(&arena(), &wall, v(2.0, 5.0), v(18.0, 5.0), 0.3, &RouteParams::default());
        assert!(g.cost(v(2.0, 5.0)).is_infinite());
        assert!(g.aim(v(2.0, 5.0), 6.0, 2.0).is_none());
    }

    #[test]
    fn a_gap_the_clearance_fits_stays_open_and_a_narrower_one_closes() {
        let p = RouteParams::default();
        for (gap, open) in [(0.62, true), (0.35, false)] {
            let wall = [(v(10.0, 0.0), v(10.0, 5.0 - gap / 2.0)), (v(10.0, 5.0 + gap / 2.0), v(10.0, 10.0))];
            let mut g = RouteGrid::default();
            g.build(&arena(), &wall, v(2.0, 5.0), v(18.0, 5.0), 0.3, &p);
            assert_eq!(g.cost(v(2.0, 5.0)).is_finite(), open, "gap {gap}");
        }
    }

    #[test]
    fn the_grid_covers_only_what_was_sensed_around_the_robot_and_target() {
        let big = Aabb { min: v(0.0, 0.0), max: v(4000.0, 4000.0) };
        let mut g = RouteGrid::default();
        g.build(&big, &[(v(10.0, 9.0), v(10.0, 11.0))], v(5.0, 10.0), v(15.0, 10.0), 0.3, &RouteParams::default());
        assert!(g.nx * g.ny < 10_000, "{} x {}", g.nx, g.ny);
        assert!(g.cost(v(5.0, 10.0)) > 10.0);
    }

    #[test]
    fn only_a_new_segment_on_the_route_touches_it() {
        let mut g = RouteGrid::default();
        g.build(&arena(), &[], v(2.0, 5.0), v(18.0, 5.0), 0.3, &RouteParams::default());
        assert!(g.touches_route(v(2.0, 5.0), &[(v(10.0, 4.0), v(10.0, 6.0))]));
        assert!(!g.touches_route(v(2.0, 5.0), &[(v(10.0, 8.0), v(10.0, 9.0))]));
    }
}
