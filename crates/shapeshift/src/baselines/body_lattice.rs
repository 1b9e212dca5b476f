//! The pose lattice of the body-aware reference planner: its directions, its free-space
//! distance, and the distance to the goal of a disc on it (the search's heuristic).

use super::disc_checks::DiscChecks;
use crate::geometry::search::BestFirst;
use crate::geometry::{wrap_angle, Vec2};
use crate::world::World;
use std::f64::consts::{FRAC_PI_2, PI};
use std::rc::Rc;

/// The rotation to the nearer end of the axis at `angle`: in (-pi/2, pi/2].
pub(crate) fn half_turn(angle: f64) -> f64 {
    let w = wrap_angle(angle);
    if w > FRAC_PI_2 {
        w - PI
    } else if w <= -FRAC_PI_2 {
        w + PI
    } else {
        w
    }
}

/// The lattice's directions: `axes` over [0, pi) (each with its opposite), their angles
/// and lengths in lattice units, and the facets of the polygon of unit directions.
#[derive(Clone, Debug)]
pub(crate) struct Lattice {
    /// The integer steps along each axis, counter-clockwise from (1, 0).
    pub axes: Vec<(i32, i32)>,
    /// The angle of each axis, radians, in [0, pi).
    pub angle: Vec<f64>,
    /// The length of each axis's step, lattice units.
    pub len: Vec<f64>,
    /// Facet normals `n` of the polygon of unit directions (`n . u = 1` on its vertices)
    /// between 0 and pi/4: the polygon is symmetric about both axes and the diagonal.
    octant: Vec<Vec2>,
    /// The largest ratio of lattice to Euclidean distance.
    pub ratio: f64,
}

impl Lattice {
    /// The lattice of 8, 16 or 32 headings (any other number: 32).
    pub fn new(headings: usize) -> Lattice {
        let quadrant: &[(i32, i32)] = match headings {
            8 => &[(1, 0), (1, 1)],
            16 => &[(1, 0), (2, 1), (1, 1), (1, 2)],
            _ => &[(1, 0), (3, 1), (2, 1), (3, 2), (1, 1), (2, 3), (1, 2), (1, 3)],
        };
        let mut axes: Vec<(i32, i32)> = quadrant.to_vec();
        axes.extend(quadrant.iter().map(|&(x, y)| (-y, x)));
        let unit = |(x, y): (i32, i32)| Vec2::new(x as f64, y as f64).normalized();
        let angle = axes.iter().map(|&d| unit(d).angle()).collect();
        let len = axes.iter().map(|&(x, y)| (x as f64).hypot(y as f64)).collect();
        let dirs: Vec<Vec2> = axes.iter().map(|&d| unit(d)).chain(axes.iter().map(|&d| unit(d) * -1.0)).collect();
        let facets: Vec<Vec2> = (0..dirs.len())
            .map(|k| {
                let (u, v) = (dirs[k], dirs[(k + 1) % dirs.len()]);
                (u + v) * (1.0 / (1.0 + u.dot(v)))
            })
            .collect();
        let ratio = facets.iter().map(|n| n.norm()).fold(1.0, f64::max);
        let octant = facets.into_iter().filter(|n| n.x > 0.0 && n.y >= 0.0 && n.y <= n.x * (1.0 + 1e-12)).collect();
        Lattice { axes, angle, len, octant, ratio }
    }

    /// The neighbouring axis of `a` counter-clockwise (`up`) or clockwise, and the signed
    /// rotation to it.
    pub fn turn(&self, a: usize, up: bool) -> (usize, f64) {
        let n = self.axes.len();
        if up {
            let b = (a + 1) % n;
            let to = if b == 0 { PI } else { self.angle[b] };
            (b, to - self.angle[a])
        } else {
            let b = (a + n - 1) % n;
            let from = if a == 0 { PI } else { self.angle[a] };
            (b, self.angle[b] - from)
        }
    }

    /// The lattice's free-space distance of the vector `v`: the length of the shortest
    /// sum of multiples (integer or not) of its directions making `v`, the gauge of the
    /// polygon of unit directions; never less than `|v|`, at most `ratio` times it.
    pub fn norm(&self, v: Vec2) -> f64 {
        let (x, y) = (v.x.abs(), v.y.abs());
        let folded = if y > x { Vec2::new(y, x) } else { Vec2::new(x, y) };
        self.octant.iter().map(|n| n.dot(folded)).fold(v.norm(), f64::max)
    }
}

/// Most lattice points the disc distance table covers; a larger lattice goes without it.
const MAX_TABLE: usize = 8_000_000;

/// The cost to the goal of a disc of radius `radius` driving the lattice's straight moves
/// that keep that clearance all along them, finishing by a
/// straight line from a lattice point within the tolerance: a relaxation of every body
/// that contains the disc. A backward A* from the goal toward the table's origin (the
/// body search's start), resumed on demand (Silver's reverse resumable A*): a query runs
/// it until the point asked for is settled. Costs are integer units, each move's rounded as the body search rounds
/// it, so the table is a consistent heuristic of that search.
pub(crate) struct DiscDistance<'a> {
    world: &'a World,
    origin: Vec2,
    spacing: f64,
    /// Lattice offsets of the table's first point, and its size.
    i0: i64,
    j0: i64,
    nx: usize,
    ny: usize,
    /// Where the disc fits, point by point and move by move.
    checks: DiscChecks,
    /// The backward search: its cost is the table, its closed nodes the settled points.
    search: BestFirst<u64>,
    /// Cost of each direction's step (both ends of every axis), with its offsets.
    steps: Vec<((i32, i32), u64)>,
    /// The lattice, for the distance back to the origin (shared with a query's estimate
    /// while the query borrows the table).
    lat: Rc<Lattice>,
    /// Cost units per metre of that distance, a little less than a move's so that the
    /// estimate stays consistent through the moves' rounding.
    per_metre: f64,
}

/// No path: the table's value for a point the disc cannot reach the goal from.
pub(crate) const NO_PATH: u64 = u64::MAX;

impl<'a> DiscDistance<'a> {
    /// The table for `world`'s lattice anchored at `origin` with `spacing`, a disc of
    /// `radius`, the goal `goal` within `tol`; `step_cost(len)` prices a straight drive of
    /// `len` metres (also the finish). `None` when the lattice is too large.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        world: &'a World,
        lat: &Lattice,
        origin: Vec2,
        spacing: f64,
        radius: f64,
        goal: Vec2,
        tol: f64,
        step_cost: impl Fn(f64) -> u64,
    ) -> Option<DiscDistance<'a>> {
        let b = world.bounds;
        let lo = |v: f64, o: f64| ((v - o) / spacing).ceil();
        let hi = |v: f64, o: f64| ((v - o) / spacing).floor();
        let (i0, i1) = (lo(b.min.x, origin.x), hi(b.max.x, origin.x));
        let (j0, j1) = (lo(b.min.y, origin.y), hi(b.max.y, origin.y));
        let (nx, ny) = (i1 - i0 + 1.0, j1 - j0 + 1.0);
        if !(nx >= 1.0 && ny >= 1.0 && nx * ny <= MAX_TABLE as f64) {
            return None;
        }
        let (nx, ny) = (nx as usize, ny as usize);
        let steps = lat
            .axes
            .iter()
            .zip(&lat.len)
            .flat_map(|(&(x, y), &l)| [((x, y), step_cost(l * spacing)), ((-x, -y), step_cost(l * spacing))])
            .collect();
        let mut d = DiscDistance {
            world,
            origin,
            spacing,
            i0: i0 as i64,
            j0: j0 as i64,
            nx,
            ny,
            checks: DiscChecks::new(lat, spacing, radius, nx * ny),
            search: BestFirst::new(nx * ny),
            steps,
            lat: Rc::new(lat.clone()),
            per_metre: step_cost(1.0) as f64 * (1.0 - 2e-5),
        };
        // the seeds: lattice points within the tolerance, priced by the straight line on
        let reach = |v: f64, o: f64, r: f64| (((v - o) / spacing).floor() - r, ((v - o) / spacing).ceil() + r);
        let r = (tol / spacing).ceil().min(nx.max(ny) as f64);
        let (gi0, gi1) = reach(goal.x, origin.x, r);
        let (gj0, gj1) = reach(goal.y, origin.y, r);
        for j in gj0.max(j0) as i64..=gj1.min(j1) as i64 {
            for i in gi0.max(i0) as i64..=gi1.min(i1) as i64 {
                let Some(k) = d.index(i, j) else { continue };
                let p = d.point(i, j);
                if p.dist(goal) <= tol && d.free(k, p) {
                    let back = d.frame().back(lat, k as u32);
                    d.search.push(k as u32, step_cost(p.dist(goal)), back);
                }
            }
        }
        Some(d)
    }

    fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (x, y) = (i.checked_sub(self.i0)?, j.checked_sub(self.j0)?);
        (x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    fn point(&self, i: i64, j: i64) -> Vec2 {
        self.origin + Vec2::new(i as f64, j as f64) * self.spacing
    }

    /// Whether the disc at lattice point `k` (at `p`) keeps its radius from everything.
    fn free(&mut self, k: usize, p: Vec2) -> bool {
        self.checks.free(self.world, k, || p)
    }

    /// The disc's cost to the goal from lattice point (`i`, `j`) (offsets from the
    /// origin): [`NO_PATH`] when it has none or the point is off the table.
    pub fn get(&mut self, i: i32, j: i32) -> u64 {
        let Some(k) = self.index(i as i64, j as i64) else { return NO_PATH };
        let k = k as u32;
        if self.search.is_closed(k) {
            return self.search.cost(k);
        }
        // a point the disc does not fit at is never settled: say so before the search
        // goes through every point it can reach to find that out
        if !self.free(k as usize, self.point(i as i64, j as i64)) {
            return NO_PATH;
        }
        // resumed: settle points until `k` is, the search out of `self` while it runs; it
        // heads for the forward search's start (Silver's reverse resumable A*), so it
        // settles the points between the goal and the start before the rest
        let mut search = std::mem::take(&mut self.search);
        let lat = Rc::clone(&self.lat);
        let frame = self.frame();
        let mut back = |v: u32| frame.back(&lat, v);
        while !search.is_closed(k) {
            let Some(u) = search.pop() else { break };
            search.expand(u, &mut back, |u, c, e| {
                let u = u as usize;
                let (ui, uj) = ((u % self.nx) as i64 + self.i0, (u / self.nx) as i64 + self.j0);
                let (origin, spacing, (i0, j0, nx)) = (self.origin, self.spacing, (self.i0, self.j0, self.nx));
                let at = |k: usize| {
                    origin + Vec2::new(((k % nx) as i64 + i0) as f64, ((k / nx) as i64 + j0) as f64) * spacing
                };
                for s in 0..self.steps.len() {
                    let ((di, dj), w) = self.steps[s];
                    let (vi, vj) = (ui + di as i64, uj + dj as i64);
                    let Some(v) = self.index(vi, vj) else { continue };
                    let nc = c.saturating_add(w);
                    if e.improves(v as u32, nc)
                        && self.checks.free(self.world, v, || at(v))
                        && self.checks.move_free(self.world, u, v, at)
                    {
                        e.set(v as u32, nc);
                    }
                }
            });
        }
        let found = if search.is_closed(k) { search.cost(k) } else { NO_PATH };
        self.search = search;
        found
    }

    fn frame(&self) -> Frame {
        Frame { i0: self.i0, j0: self.j0, nx: self.nx, spacing: self.spacing, per_metre: self.per_metre }
    }
}

/// Where the table's points lie, for the estimate of the way back to the origin.
#[derive(Clone, Copy)]
struct Frame {
    i0: i64,
    j0: i64,
    nx: usize,
    spacing: f64,
    per_metre: f64,
}

impl Frame {
    /// A lower bound on the cost from table point `k` back to the origin (the forward
    /// search's start): the lattice's free-space distance, in cost units rounded down and
    /// shrunk by 2e-5, so that it never exceeds a move's cost plus the bound at its end.
    fn back(&self, lat: &Lattice, k: u32) -> u64 {
        let k = k as usize;
        let (i, j) = ((k % self.nx) as i64 + self.i0, (k / self.nx) as i64 + self.j0);
        let x = lat.norm(Vec2::new(i as f64, j as f64) * self.spacing) * self.per_metre;
        if x.is_finite() && x > 0.0 {
            x.floor().min(1e18) as u64
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;

    #[test]
    fn the_lattice_norm_lies_between_the_line_and_its_direction_error() {
        for headings in [8, 16, 32] {
            let lat = Lattice::new(headings);
            assert_eq!(lat.axes.len(), headings / 2);
            // the turns between neighbouring axes go once round half a circle
            let half: f64 = (0..lat.axes.len()).map(|a| lat.turn(a, true).1).sum();
            assert!((half - PI).abs() < 1e-12);
            for a in 0..lat.axes.len() {
                let (b, d) = lat.turn(a, true);
                assert_eq!(lat.turn(b, false), (a, -d));
                assert!(d > 0.0);
                // exact along a direction
                let (x, y) = lat.axes[a];
                let v = Vec2::new(x as f64, y as f64) * 3.0;
                assert!((lat.norm(v) - v.norm()).abs() < 1e-12);
                assert!((lat.norm(v * -1.0) - v.norm()).abs() < 1e-12);
            }
            for k in 0..360 {
                let v = Vec2::from_angle(k as f64 * PI / 180.0) * 2.5;
                let n = lat.norm(v);
                assert!(n >= v.norm() - 1e-12 && n <= lat.ratio * v.norm() + 1e-12);
            }
        }
        // the octant's facets give the gauge of the whole polygon
        for headings in [8, 16, 32] {
            let lat = Lattice::new(headings);
            let unit = |(x, y): (i32, i32)| Vec2::new(x as f64, y as f64).normalized();
            let dirs: Vec<Vec2> =
                lat.axes.iter().map(|&d| unit(d)).chain(lat.axes.iter().map(|&d| unit(d) * -1.0)).collect();
            let all: Vec<Vec2> = (0..dirs.len())
                .map(|k| {
                    let (u, v) = (dirs[k], dirs[(k + 1) % dirs.len()]);
                    (u + v) * (1.0 / (1.0 + u.dot(v)))
                })
                .collect();
            for k in 0..720 {
                let v = Vec2::from_angle(k as f64 * PI / 360.0 + 0.001) * (1.0 + k as f64 / 100.0);
                let full = all.iter().map(|n| n.dot(v)).fold(v.norm(), f64::max);
                assert!((lat.norm(v) - full).abs() < 1e-9 * full, "{headings} {k}");
            }
        }
        // (1,0) then (2,1): 26.57 degrees apart
        assert!((Lattice::new(16).ratio - 1.0 / (0.5f64.atan() / 2.0).cos()).abs() < 1e-12);
        // half-way between (1,0) and (1,1): a combination of the two
        let lat = Lattice::new(8);
        let v = Vec2::new(2.0, 1.0);
        assert!((lat.norm(v) - (1.0 + 2f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn the_disc_does_not_hop_through_a_slit_narrower_than_itself() {
        // a wall of no thickness with a 0.3 m slit, for a disc 0.36 m across: the lattice
        // points (9.8, 4.9) and (10.1, 5.0) on either side are each clear of the slit's
        // ends, and the (3, 1) move between them passes 0.11 m from one
        let v = Vec2::new;
        let wall = |y0: f64, y1: f64| crate::world::Obstacle::new(vec![v(10.0, y0), v(10.0, y1)]);
        let bounds = Aabb { min: v(0.0, 0.0), max: v(20.0, 10.0) };
        let lat = Lattice::new(32);
        let cost = |len: f64| (len * 1e6).round() as u64;
        for (gap, open) in [(0.3, false), (0.4, true)] {
            let world = World::new(bounds, vec![wall(0.0, 5.0 - gap / 2.0), wall(5.0 + gap / 2.0, 10.0)]);
            let mut d = DiscDistance::new(&world, &lat, v(2.0, 5.0), 0.1, 0.18, v(18.0, 5.0), 0.05, cost).unwrap();
            assert_eq!(d.get(0, 0) != NO_PATH, open, "{gap} m");
        }
    }

    #[test]
    fn the_disc_distance_goes_round_a_wall() {
        // a wall across the middle with a gap at the top: the disc goes through it
        let wall = crate::world::Obstacle::new(vec![
            Vec2::new(4.9, 0.0),
            Vec2::new(5.1, 0.0),
            Vec2::new(5.1, 8.0),
            Vec2::new(4.9, 8.0),
        ]);
        let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(10.0, 10.0) }, vec![wall]);
        let lat = Lattice::new(16);
        let (start, goal) = (Vec2::new(2.0, 2.0), Vec2::new(8.0, 2.0));
        let cost = |len: f64| (len * 1e6).round() as u64;
        let mut d = DiscDistance::new(&world, &lat, start, 0.1, 0.3, goal, 0.05, cost).unwrap();
        // a point inside the wall is answered without settling the points the disc can reach
        assert_eq!(d.get(30, 5), NO_PATH);
        let settled = |d: &DiscDistance| (0..(d.nx * d.ny) as u32).filter(|&k| d.search.is_closed(k)).count();
        assert_eq!(settled(&d), 0);
        let at_start = d.get(0, 0) as f64 / 1e6;
        // over the wall's top: no shorter than by its corners, no longer than by points
        // 0.3 m above them, give or take the lattice's direction error and spacing
        let by_corners = 2.0 * 2.9f64.hypot(6.0) + 0.2;
        let above = 2.0 * 2.9f64.hypot(6.3) + 0.2;
        assert!(at_start >= by_corners && at_start < above * lat.ratio + 0.3, "{at_start}");
        // inside the wall, and off the table: no path
        assert_eq!(d.get(30, 0), NO_PATH);
        assert_eq!(d.get(-1000, 0), NO_PATH);
        // the goal itself costs nothing
        assert_eq!(d.get(60, 0), 0);
    }
}
