//! The clearance of the robot's body (an oriented rectangle) from a world's obstacles and
//! walls, through the world's grid index: standing, driving straight and turning in place.

use super::{Obstacle, Stamp, World};
use crate::geometry::{body_rect, distance2_rect_segment, point_in_polygon, turn_clears, Aabb, OrientedRect, Vec2};

/// How far beyond the margin a turn check looks for obstacles, metres: nearer ones slow
/// the turn check down (it advances by the clearance), farther ones cannot stop it.
const TURN_REACH: f64 = 0.3;

/// Body clearance queries against one world. Keeps its scratch space between queries: no
/// allocation once warm.
///
/// ```
/// use shapeshift::geometry::{body_rect, Aabb, Vec2};
/// use shapeshift::world::{BodyClearance, Obstacle, World};
/// let square = |x: f64, y: f64| {
///     Obstacle::new(vec![Vec2::new(x, y), Vec2::new(x + 1.0, y), Vec2::new(x + 1.0, y + 1.0), Vec2::new(x, y + 1.0)])
/// };
/// let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(10.0, 10.0) }, vec![square(5.0, 4.5)]);
/// let mut bc = BodyClearance::new(&world);
/// // a body 1.6 m long and 0.36 m wide, 0.1 m left of the square
/// let body = body_rect(Vec2::new(4.1, 5.0), 0.0, 0.8, 0.18);
/// assert!(bc.clear(&body, 0.05));
/// assert!(!bc.clear(&body, 0.15));
/// // turned upright in place its corners pass 0.08 m from the square
/// let up = std::f64::consts::FRAC_PI_2;
/// assert!(bc.turn_clear(Vec2::new(4.1, 5.0), 0.0, up, 0.8, 0.18, 0.05));
/// // upright 0.32 m from the square it stands clear, but cannot turn to lie along x
/// assert!(bc.stands_clear(Vec2::new(4.5, 5.0), up, 0.8, 0.18, 0.05));
/// assert!(!bc.turn_clear(Vec2::new(4.5, 5.0), up, 0.0, 0.8, 0.18, 0.05));
/// ```
#[derive(Clone, Debug)]
pub struct BodyClearance<'a> {
    world: &'a World,
    stamp: Stamp,
    near: Vec<usize>,
}

impl<'a> BodyClearance<'a> {
    /// Queries against `world`.
    pub fn new(world: &'a World) -> Self {
        BodyClearance { world, stamp: Stamp::default(), near: Vec::new() }
    }

    /// Whether the rectangle `r` lies inside the walls and keeps more than `margin` from
    /// each of them and from every obstacle (a rectangle inside an obstacle touches it).
    pub fn clear(&mut self, r: &OrientedRect, margin: f64) -> bool {
        let bounds = self.world.bounds;
        if !r.corners().iter().all(|&c| bounds.inner_distance(c) > margin) {
            return false;
        }
        let m2 = margin.max(0.0).powi(2);
        let obstacles = &self.world.obstacles;
        let mut ok = true;
        self.world.for_each_obstacle_in(&r.aabb().inflated(margin.max(0.0)), &mut self.stamp, |k| {
            if ok {
                let o = &obstacles[k];
                ok = !(o.aabb.contains(r.center) && point_in_polygon(r.center, &o.points))
                    && solid_edges(o).all(|(a, b)| distance2_rect_segment(r, a, b) > m2);
            }
        });
        ok
    }

    /// Whether the body (`half_length` along the heading, `half_width` across) turning in
    /// place at `pos` from heading `from` to heading `to`, by the smaller rotation, keeps
    /// more than `margin` from everything all the way (see [`turn_clears`]: it fails
    /// within 0.1 mm of the margin).
    pub fn turn_clear(
        &mut self,
        pos: Vec2,
        from: f64,
        to: f64,
        half_length: f64,
        half_width: f64,
        margin: f64,
    ) -> bool {
        let reach = margin.max(0.0) + TURN_REACH;
        let rho = half_length.hypot(half_width);
        if !(reach.is_finite() && rho.is_finite()) {
            return false;
        }
        let region = Aabb { min: pos, max: pos }.inflated(rho + reach);
        self.near.clear();
        let near = &mut self.near;
        self.world.for_each_obstacle_in(&region, &mut self.stamp, |k| near.push(k));
        let (world, near) = (self.world, &self.near);
        let clearance = |r: &OrientedRect| clearance_within(world, near, r, reach);
        turn_clears(pos, from, to, half_length, half_width, margin, clearance)
    }

    /// Whether the body standing at `pos` with `heading` keeps more than `margin` from
    /// everything.
    pub fn stands_clear(&mut self, pos: Vec2, heading: f64, half_length: f64, half_width: f64, margin: f64) -> bool {
        self.clear(&body_rect(pos, heading, half_length, half_width), margin)
    }
}

/// The distance of the rectangle `r` from the walls of `world` and from its obstacles
/// `near`, capped at `reach` (zero when its centre is inside one), metres. Obstacles whose
/// box is no nearer than what is already found are skipped.
fn clearance_within(world: &World, near: &[usize], r: &OrientedRect, reach: f64) -> f64 {
    let mut d = r.corners().iter().map(|&c| world.bounds.inner_distance(c)).fold(reach, f64::min);
    let ra = r.aabb();
    for &k in near {
        let o = &world.obstacles[k];
        if o.aabb.contains(r.center) && point_in_polygon(r.center, &o.points) {
            return 0.0;
        }
        if aabb_distance(&ra, &o.aabb) >= d {
            continue; // no nearer than what is already known
        }
        let d2 = solid_edges(o).map(|(a, b)| distance2_rect_segment(r, a, b)).fold(f64::INFINITY, f64::min);
        d = d.min(d2.sqrt());
    }
    d
}

/// The edges of `o` as a solid's boundary: a polygon's edges, but a segment (two points)
/// once rather than there and back.
fn solid_edges(o: &Obstacle) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
    let n = if o.points.len() == 2 { 1 } else { usize::MAX };
    o.edges().take(n)
}

/// The distance between two boxes (zero where they overlap), metres.
fn aabb_distance(a: &Aabb, b: &Aabb) -> f64 {
    let dx = (b.min.x - a.max.x).max(a.min.x - b.max.x).max(0.0);
    let dy = (b.min.y - a.max.y).max(a.min.y - b.max.y).max(0.0);
    dx.hypot(dy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn boxes_apart_overlapping_and_diagonal() {
        let b = |x0: f64, y0: f64, x1: f64, y1: f64| Aabb { min: Vec2::new(x0, y0), max: Vec2::new(x1, y1) };
        assert_eq!(aabb_distance(&b(0.0, 0.0, 1.0, 1.0), &b(0.5, 0.5, 2.0, 2.0)), 0.0);
        assert!((aabb_distance(&b(0.0, 0.0, 1.0, 1.0), &b(3.0, 0.5, 4.0, 0.7)) - 2.0).abs() < 1e-12);
        assert!((aabb_distance(&b(0.0, 0.0, 1.0, 1.0), &b(4.0, 5.0, 6.0, 6.0)) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn a_segment_is_one_edge_a_point_one_and_a_triangle_three() {
        let p = |x: f64, y: f64| Vec2::new(x, y);
        assert_eq!(solid_edges(&Obstacle::new(vec![p(0.0, 0.0), p(1.0, 0.0)])).count(), 1);
        assert_eq!(solid_edges(&Obstacle::new(vec![p(0.0, 0.0)])).count(), 1);
        assert_eq!(solid_edges(&Obstacle::new(vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)])).count(), 3);
    }

    proptest! {
        /// The clearance the turn check advances by (boxes pruned, segments once) is the
        /// least distance over every obstacle's every edge and the walls, capped, on
        /// worlds of segments (as the body route's memory is) and a square.
        #[test]
        fn the_turn_checks_clearance_is_the_least_over_every_edge(
            segs in proptest::collection::vec((0.5..9.5f64, 0.5..9.5f64, -1.0..1.0f64, -1.0..1.0f64), 1..40),
            x in 1.0..9.0f64, y in 1.0..9.0f64, heading in -3.2..3.2f64,
            hl in 0.2..0.9f64, hw in 0.1..0.45f64, reach in 0.05..3.0f64,
        ) {
            let mut obstacles: Vec<Obstacle> =
                segs.iter().map(|&(ax, ay, dx, dy)| Obstacle::new(vec![Vec2::new(ax, ay), Vec2::new(ax + dx, ay + dy)])).collect();
            obstacles.push(Obstacle::new(vec![
                Vec2::new(6.0, 6.0), Vec2::new(7.0, 6.0), Vec2::new(7.0, 7.0), Vec2::new(6.0, 7.0),
            ]));
            let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(10.0, 10.0) }, obstacles);
            let r = body_rect(Vec2::new(x, y), heading, hl, hw);
            let inside = point_in_polygon(r.center, &world.obstacles.last().unwrap().points);
            let every = world
                .obstacles
                .iter()
                .flat_map(|o| o.edges())
                .map(|(a, b)| distance2_rect_segment(&r, a, b).sqrt())
                .chain(r.corners().iter().map(|&c| world.bounds.inner_distance(c)))
                .fold(reach, f64::min);
            let all: Vec<usize> = (0..world.obstacles.len()).collect();
            let got = clearance_within(&world, &all, &r, reach);
            // a segment's distance, measured from either end, may differ in the last bit
            let want = if inside { 0.0 } else { every };
            prop_assert!((got - want).abs() <= 1e-12, "{} against {}", got, want);
        }
    }
}
