//! The world: a walled rectangle with simple-polygon obstacles, and a grid index over them.

use crate::geometry::{distance2_point_segment, distance2_segment_segment, point_in_polygon, Aabb, Vec2};

/// A simple polygon obstacle (convex or not, either orientation).
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// The vertices in order; the polygon closes from the last back to the first.
    pub points: Vec<Vec2>,
    /// The box around the vertices.
    pub aabb: Aabb,
}

impl Obstacle {
    /// An obstacle from its vertices.
    pub fn new(points: Vec<Vec2>) -> Self {
        let aabb = Aabb::of_points(&points);
        Obstacle { points, aabb }
    }
    /// The edges as (start, end) pairs.
    pub fn edges(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let pts = &self.points;
        let closing = match (pts.last(), pts.first()) {
            (Some(&l), Some(&f)) => Some((l, f)),
            _ => None,
        };
        pts.windows(2).map(|w| (w[0], w[1])).chain(closing)
    }
    /// Distance from `p` to the polygon's boundary.
    pub fn boundary_distance(&self, p: Vec2) -> f64 {
        self.edges().map(|(a, b)| distance2_point_segment(p, a, b)).fold(f64::INFINITY, f64::min).sqrt()
    }
    /// Distance from `p` to the polygon as a solid (zero inside).
    pub fn distance(&self, p: Vec2) -> f64 {
        if point_in_polygon(p, &self.points) {
            0.0
        } else {
            self.boundary_distance(p)
        }
    }
}

/// Uniform grid over the bounds; each cell lists the obstacles whose box overlaps it.
#[derive(Clone, Debug, Default)]
struct Grid {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    offsets: Vec<u32>,
    ids: Vec<u32>,
}

impl Grid {
    fn build(bounds: &Aabb, obstacles: &[Obstacle]) -> Grid {
        let w = (bounds.max.x - bounds.min.x).max(1e-9);
        let h = (bounds.max.y - bounds.min.y).max(1e-9);
        let cell = (w.max(h) / 128.0).max(1.0);
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        let mut g = Grid { origin: bounds.min, cell, nx, ny, offsets: Vec::new(), ids: Vec::new() };
        for (i, o) in obstacles.iter().enumerate() {
            let (x0, y0, x1, y1) = g.cell_range(&o.aabb);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    lists[cy * nx + cx].push(i as u32);
                }
            }
        }
        g.offsets.push(0);
        for l in &lists {
            g.ids.extend_from_slice(l);
            g.offsets.push(g.ids.len() as u32);
        }
        g
    }

    fn cell_range(&self, b: &Aabb) -> (usize, usize, usize, usize) {
        // `as` rounds toward zero and takes what is below zero (or NaN) to 0: the cell
        // rounded down, clamped, without `f64::floor`'s library call
        let f = |v: f64, o: f64, n: usize| -> usize { (((v - o) / self.cell) as usize).min(n - 1) };
        (
            f(b.min.x, self.origin.x, self.nx),
            f(b.min.y, self.origin.y, self.ny),
            f(b.max.x, self.origin.x, self.nx),
            f(b.max.y, self.origin.y, self.ny),
        )
    }
}

/// A bounded plane (the bounds are walls) with polygon obstacles.
#[derive(Clone, Debug)]
pub struct World {
    /// The walls: xmin, ymin to xmax, ymax.
    pub bounds: Aabb,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    grid: Grid,
}

/// Which wall of the bounds: the ids after the obstacles' ids.
pub const WALLS: usize = 4;

impl World {
    /// A world from its bounds and obstacles; builds the grid index.
    pub fn new(bounds: Aabb, obstacles: Vec<Obstacle>) -> Self {
        let grid = Grid::build(&bounds, &obstacles);
        World { bounds, obstacles, grid }
    }

    /// The wall segments, bottom, right, top, left; wall `k` has obstacle id `obstacles.len() + k`.
    pub fn walls(&self) -> [(Vec2, Vec2); 4] {
        let c = self.bounds.corners();
        [(c[0], c[1]), (c[1], c[2]), (c[2], c[3]), (c[3], c[0])]
    }

    /// Calls `f` once with the index of every obstacle whose box overlaps `region`.
    /// `stamp` is scratch space kept by the caller between calls (no allocation once warm).
    #[inline]
    pub fn for_each_obstacle_in(&self, region: &Aabb, stamp: &mut Stamp, mut f: impl FnMut(usize)) {
        stamp.next(self.obstacles.len());
        if !region.overlaps(&self.bounds) {
            return;
        }
        let (x0, y0, x1, y1) = self.grid.cell_range(region);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let c = cy * self.grid.nx + cx;
                let (s, e) = (self.grid.offsets[c] as usize, self.grid.offsets[c + 1] as usize);
                for &id in &self.grid.ids[s..e] {
                    let id = id as usize;
                    if stamp.mark(id) && self.obstacles[id].aabb.overlaps(region) {
                        f(id);
                    }
                }
            }
        }
    }

    /// Clearance of `p`: the distance to the nearest obstacle (zero inside one) or wall
    /// (zero outside the bounds). Checks every obstacle: for validation, not the step loop.
    pub fn clearance(&self, p: Vec2) -> f64 {
        if !self.bounds.contains(p) {
            return 0.0;
        }
        let mut d = self.bounds.inner_distance(p);
        for o in &self.obstacles {
            if o.aabb.inflated(d).contains(p) {
                d = d.min(o.distance(p));
            }
        }
        d
    }

    /// Clearance of the segment `a`-`b` from every obstacle and wall (zero if it touches one).
    pub fn segment_clearance(&self, a: Vec2, b: Vec2) -> f64 {
        if !self.bounds.contains(a) || !self.bounds.contains(b) {
            return 0.0;
        }
        let mut d2 = self.bounds.inner_distance(a).min(self.bounds.inner_distance(b)).powi(2);
        for o in &self.obstacles {
            if point_in_polygon(a, &o.points) {
                return 0.0;
            }
            for (p, q) in o.edges() {
                d2 = d2.min(distance2_segment_segment(a, b, p, q));
            }
        }
        d2.sqrt()
    }
}

/// Visit marks for de-duplicating grid queries without clearing (a generation counter).
#[derive(Clone, Debug, Default)]
pub struct Stamp {
    marks: Vec<u32>,
    generation: u32,
}

impl Stamp {
    fn next(&mut self, n: usize) {
        if self.marks.len() < n {
            self.marks.resize(n, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.marks.iter_mut().for_each(|m| *m = 0);
            self.generation = 1;
        }
    }
    fn mark(&mut self, i: usize) -> bool {
        if self.marks[i] == self.generation {
            false
        } else {
            self.marks[i] = self.generation;
            true
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_query_finds_exactly_the_overlapping_boxes() {
        let mut obs = Vec::new();
        for i in 0..20 {
            for j in 0..10 {
                let (x, y) = (i as f64 * 5.0 + 1.0, j as f64 * 5.0 + 1.0);
                obs.push(Obstacle::new(vec![Vec2::new(x, y), Vec2::new(x + 1.0, y), Vec2::new(x + 1.0, y + 1.0)]));
            }
        }
        let w = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(100.0, 50.0) }, obs);
        let mut st = Stamp::default();
        let region = Aabb { min: Vec2::new(12.0, 7.0), max: Vec2::new(31.5, 20.0) };
        let mut got = Vec::new();
        w.for_each_obstacle_in(&region, &mut st, |i| got.push(i));
        got.sort();
        let want: Vec<usize> = (0..w.obstacles.len()).filter(|&i| w.obstacles[i].aabb.overlaps(&region)).collect();
        assert_eq!(got, want);
        assert!(!want.is_empty());
    }

    #[test]
    fn clearance_inside_outside() {
        let w = World::new(
            Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(10.0, 10.0) },
            vec![Obstacle::new(vec![
                Vec2::new(4.0, 4.0),
                Vec2::new(6.0, 4.0),
                Vec2::new(6.0, 6.0),
                Vec2::new(4.0, 6.0),
            ])],
        );
        assert_eq!(w.clearance(Vec2::new(5.0, 5.0)), 0.0);
        assert!((w.clearance(Vec2::new(2.0, 5.0)) - 2.0).abs() < 1e-12);
        assert!((w.clearance(Vec2::new(0.5, 5.0)) - 0.5).abs() < 1e-12);
        assert_eq!(w.clearance(Vec2::new(-1.0, 5.0)), 0.0);
        assert!((w.segment_clearance(Vec2::new(1.0, 1.0), Vec2::new(9.0, 1.0)) - 1.0).abs() < 1e-12);
        assert_eq!(w.segment_clearance(Vec2::new(1.0, 5.0), Vec2::new(9.0, 5.0)), 0.0);
    }
}
