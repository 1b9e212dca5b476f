//! Plane geometry kernels: vectors, poses, segments, polygons, boxes and the oriented rectangle.
//!
//! Small free functions named for what they compute, in the manner of parry. They are
//! the per-step kernels of the planner and are written for speed: no allocation. With
//! them, [`search`]: the best-first graph search every grid and graph search uses.

mod body;
pub mod search;

pub use body::{body_rect, distance2_rect_segment, distance_rect_segment, drive_rect, turn_clears, TURN_GUARD};

use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A point or vector in the plane, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec2 {
    /// x coordinate.
    pub x: f64,
    /// y coordinate.
    pub y: f64,
}

impl Vec2 {
    /// A new vector.
    #[inline]
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }
    /// The unit vector at `angle` radians counter-clockwise from +x.
    #[inline]
    pub fn from_angle(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Vec2 { x: c, y: s }
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the cross product.
    #[inline]
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Squared length.
    #[inline]
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Length.
    #[inline]
    pub fn norm(self) -> f64 {
        self.norm2().sqrt()
    }
    /// Distance to `o`.
    #[inline]
    pub fn dist(self, o: Vec2) -> f64 {
        (self - o).norm()
    }
    /// The angle of this vector, radians counter-clockwise from +x.
    #[inline]
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }
    /// This vector scaled to unit length (the zero vector stays zero).
    #[inline]
    pub fn normalized(self) -> Vec2 {
        let n = self.norm();
        if n > 0.0 {
            self * (1.0 / n)
        } else {
            self
        }
    }
    /// This vector turned a quarter turn counter-clockwise.
    #[inline]
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
    /// Both coordinates finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    #[inline]
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl AddAssign for Vec2 {
    #[inline]
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    #[inline]
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl Mul<f64> for Vec2 {
    type Output = Vec2;
    #[inline]
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}
impl Neg for Vec2 {
    type Output = Vec2;
    #[inline]
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// The point of segment `a`-`b` nearest to `p`.
///
/// ```
/// use shapeshift::geometry::{closest_point_segment, Vec2};
/// let q = closest_point_segment(Vec2::new(1.0, 2.0), Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0));
/// assert_eq!(q, Vec2::new(1.0, 0.0));
/// ```
#[inline]
pub fn closest_point_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let l2 = ab.norm2();
    if l2 <= 0.0 {
        return a;
    }
    let t = ((p - a).dot(ab) / l2).clamp(0.0, 1.0);
    a + ab * t
}

/// Squared distance from `p` to segment `a`-`b`.
#[inline]
pub fn distance2_point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let ap = p - a;
    let l2 = ab.norm2();
    if l2 <= 0.0 {
        return ap.norm2();
    }
    let t = (ap.dot(ab) / l2).clamp(0.0, 1.0);
    (ap - ab * t).norm2()
}

/// Distance from `p` to segment `a`-`b`.
///
/// ```
/// use shapeshift::geometry::{distance_point_segment, Vec2};
/// let d = distance_point_segment(Vec2::new(5.0, 3.0), Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0));
/// assert!((d - 10f64.sqrt()).abs() < 1e-12);
/// ```
#[inline]
pub fn distance_point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    distance2_point_segment(p, a, b).sqrt()
}

#[inline]
fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).cross(c - a)
}

#[inline]
fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether segments `a0`-`a1` and `b0`-`b1` share at least one point (touching counts).
#[inline]
pub fn segments_intersect(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> bool {
    let d1 = orient(b0, b1, a0);
    let d2 = orient(b0, b1, a1);
    let d3 = orient(a0, a1, b0);
    let d4 = orient(a0, a1, b1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on_segment(b0, b1, a0))
        || (d2 == 0.0 && on_segment(b0, b1, a1))
        || (d3 == 0.0 && on_segment(a0, a1, b0))
        || (d4 == 0.0 && on_segment(a0, a1, b1))
}

/// Squared distance between segments `a0`-`a1` and `b0`-`b1` (zero when they meet).
#[inline]
pub fn distance2_segment_segment(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    if segments_intersect(a0, a1, b0, b1) {
        return 0.0;
    }
    distance2_point_segment(a0, b0, b1)
        .min(distance2_point_segment(a1, b0, b1))
        .min(distance2_point_segment(b0, a0, a1))
        .min(distance2_point_segment(b1, a0, a1))
}

/// Distance between segments `a0`-`a1` and `b0`-`b1` (zero when they meet).
///
/// ```
/// use shapeshift::geometry::{distance_segment_segment, Vec2};
/// let d = distance_segment_segment(
///     Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0),
///     Vec2::new(1.0, 1.5), Vec2::new(1.0, 4.0));
/// assert!((d - 1.5).abs() < 1e-12);
/// ```
#[inline]
pub fn distance_segment_segment(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    distance2_segment_segment(a0, a1, b0, b1).sqrt()
}

/// A segment prepared for many "does this edge come within r" tests: its frame is computed
/// once, and most edges are rejected with four dot products.
#[derive(Clone, Copy, Debug)]
pub struct SweptSegment {
    a: Vec2,
    b: Vec2,
    u: Vec2,
    len: f64,
    r: f64,
    r2: f64,
}

impl SweptSegment {
    /// The segment `a`-`b` swept by a disc of radius `r`.
    #[inline]
    pub fn new(a: Vec2, b: Vec2, r: f64) -> Self {
        let d = b - a;
        let len = d.norm();
        let u = if len > 0.0 { d * (1.0 / len) } else { Vec2::new(1.0, 0.0) };
        SweptSegment { a, b, u, len, r, r2: r * r }
    }
    /// Whether segment `c`-`d` comes closer than `r` to the segment.
    #[inline]
    pub fn hits(&self, c: Vec2, d: Vec2) -> bool {
        let (rc, rd) = (c - self.a, d - self.a);
        let (yc, yd) = (self.u.cross(rc), self.u.cross(rd));
        if (yc >= self.r && yd >= self.r) || (yc <= -self.r && yd <= -self.r) {
            return false;
        }
        let (xc, xd) = (self.u.dot(rc), self.u.dot(rd));
        if (xc <= -self.r && xd <= -self.r) || (xc >= self.len + self.r && xd >= self.len + self.r) {
            return false;
        }
        distance2_segment_segment(self.a, self.b, c, d) < self.r2
    }
}

/// The closest pair of points between two segments: (point on a, point on b).
pub fn closest_points_segment_segment(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> (Vec2, Vec2) {
    let mut best = (a0, closest_point_segment(a0, b0, b1));
    let mut bd = best.0.dist(best.1);
    let mut try_pair = |p: Vec2, q: Vec2| {
        let d = p.dist(q);
        if d < bd {
            bd = d;
            best = (p, q);
        }
    };
    try_pair(a1, closest_point_segment(a1, b0, b1));
    try_pair(closest_point_segment(b0, a0, a1), b0);
    try_pair(closest_point_segment(b1, a0, a1), b1);
    if segments_intersect(a0, a1, b0, b1) {
        // the crossing point
        let r = a1 - a0;
        let s = b1 - b0;
        let den = r.cross(s);
        if den != 0.0 {
            let t = (b0 - a0).cross(s) / den;
            let p = a0 + r * t.clamp(0.0, 1.0);
            best = (p, p);
        }
    }
    best
}

/// Twice the signed area of a polygon (positive when counter-clockwise).
pub fn signed_area2(points: &[Vec2]) -> f64 {
    let n = points.len();
    let mut s = 0.0;
    for i in 0..n {
        s += points[i].cross(points[(i + 1) % n]);
    }
    s
}

/// Whether `p` lies inside the polygon `points` (even-odd rule; boundary points may go either way).
pub fn point_in_polygon(p: Vec2, points: &[Vec2]) -> bool {
    let n = points.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (points[i], points[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// The first pair of non-adjacent edges `(i, j)` (edge `i` runs from vertex `i` to `i + 1`)
/// of a closed polygon that touch or cross, or of adjacent edges that overlap, in the order
/// of `i` then `j`; `None` for a simple polygon. A sweep over the edges sorted by their
/// least `x` compares only edges whose `x` ranges overlap (a 100 000-vertex outline took
/// 37 s with every pair compared).
pub fn polygon_self_intersection(points: &[Vec2]) -> Option<(usize, usize)> {
    let n = points.len();
    let edge = |i: usize| (points[i], points[(i + 1) % n]);
    let lo = |i: usize| {
        let (a, b) = edge(i);
        a.x.min(b.x)
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| lo(a).total_cmp(&lo(b)).then(a.cmp(&b)));
    let mut first: Option<(usize, usize)> = None;
    for (k, &e) in order.iter().enumerate() {
        let (a0, a1) = edge(e);
        let hi = a0.x.max(a1.x);
        for &f in &order[k + 1..] {
            if lo(f) > hi {
                break;
            }
            let (i, j) = (e.min(f), e.max(f));
            if first.is_none_or(|b| (i, j) < b) && edges_meet(points, i, j) {
                first = Some((i, j));
            }
        }
    }
    first
}

/// Whether edges `i < j` of the closed polygon `points` touch or cross (non-adjacent), or
/// overlap (adjacent: they fold back onto each other).
fn edges_meet(points: &[Vec2], i: usize, j: usize) -> bool {
    let n = points.len();
    let (a0, a1) = (points[i], points[(i + 1) % n]);
    let (b0, b1) = (points[j], points[(j + 1) % n]);
    if j == i + 1 || (i == 0 && j == n - 1) {
        // adjacent edges share one vertex; they must not fold back onto each other
        let (shared, other_a, other_b) = if j == i + 1 { (a1, a0, b1) } else { (a0, a1, b0) };
        let u = other_a - shared;
        let v = other_b - shared;
        return u.cross(v) == 0.0 && u.dot(v) > 0.0;
    }
    segments_intersect(a0, a1, b0, b1)
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The box of a set of points (an empty set gives an inverted box).
    pub fn of_points(points: &[Vec2]) -> Aabb {
        let mut b =
            Aabb { min: Vec2::new(f64::INFINITY, f64::INFINITY), max: Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY) };
        for p in points {
            b.min.x = b.min.x.min(p.x);
            b.min.y = b.min.y.min(p.y);
            b.max.x = b.max.x.max(p.x);
            b.max.y = b.max.y.max(p.y);
        }
        b
    }
    /// Whether the two boxes overlap (touching counts).
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x && o.min.x <= self.max.x && self.min.y <= o.max.y && o.min.y <= self.max.y
    }
    /// Whether `p` is inside or on the box.
    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
    /// The box grown by `r` on every side.
    #[inline]
    pub fn inflated(&self, r: f64) -> Aabb {
        Aabb { min: Vec2::new(self.min.x - r, self.min.y - r), max: Vec2::new(self.max.x + r, self.max.y + r) }
    }
    /// Distance from `p` to the outside of the box, for `p` inside (the clearance from walls).
    #[inline]
    pub fn inner_distance(&self, p: Vec2) -> f64 {
        (p.x - self.min.x).min(self.max.x - p.x).min(p.y - self.min.y).min(self.max.y - p.y)
    }
    /// The four corners, counter-clockwise from the lower left.
    pub fn corners(&self) -> [Vec2; 4] {
        [self.min, Vec2::new(self.max.x, self.min.y), self.max, Vec2::new(self.min.x, self.max.y)]
    }
}

/// A rectangle at any orientation: the robot's visibility field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedRect {
    /// Centre of the rectangle.
    pub center: Vec2,
    /// Unit vector along the rectangle's length.
    pub axis: Vec2,
    /// Half of the length (along `axis`).
    pub half_length: f64,
    /// Half of the width (across `axis`).
    pub half_width: f64,
}

impl OrientedRect {
    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Vec2; 4] {
        let u = self.axis * self.half_length;
        let v = self.axis.perp() * self.half_width;
        [self.center - u - v, self.center + u - v, self.center + u + v, self.center - u + v]
    }
    /// The axis-aligned box around the rectangle.
    pub fn aabb(&self) -> Aabb {
        let ex = (self.axis.x * self.half_length).abs() + (self.axis.y * self.half_width).abs();
        let ey = (self.axis.y * self.half_length).abs() + (self.axis.x * self.half_width).abs();
        Aabb {
            min: Vec2::new(self.center.x - ex, self.center.y - ey),
            max: Vec2::new(self.center.x + ex, self.center.y + ey),
        }
    }
    /// Whether `p` is inside or on the rectangle.
    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        let d = p - self.center;
        d.dot(self.axis).abs() <= self.half_length && d.cross(self.axis).abs() <= self.half_width
    }
    /// The part of segment `a`-`b` inside the rectangle (Liang-Barsky in the rectangle's frame).
    #[inline]
    pub fn clip_segment(&self, a: Vec2, b: Vec2) -> Option<(Vec2, Vec2)> {
        let n = self.axis.perp();
        let ra = a - self.center;
        let rb = b - self.center;
        let (x0, y0) = (ra.dot(self.axis), ra.dot(n));
        let (x1, y1) = (rb.dot(self.axis), rb.dot(n));
        let (dx, dy) = (x1 - x0, y1 - y0);
        let mut t0 = 0.0f64;
        let mut t1 = 1.0f64;
        let checks = [
            (-dx, x0 + self.half_length),
            (dx, self.half_length - x0),
            (-dy, y0 + self.half_width),
            (dy, self.half_width - y0),
        ];
        for (p, q) in checks {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    if r > t1 {
                        return None;
                    }
                    if r > t0 {
                        t0 = r;
                    }
                } else {
                    if r < t0 {
                        return None;
                    }
                    if r < t1 {
                        t1 = r;
                    }
                }
            }
        }
        let d = b - a;
        Some((a + d * t0, a + d * t1))
    }
}

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// A position and heading in the plane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position of the robot's centre, metres.
    pub pos: Vec2,
    /// Heading, radians counter-clockwise from +x (the drive keeps it in (-pi, pi]).
    pub heading: f64,
}

impl Pose {
    /// A pose from its coordinates.
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Pose { pos: Vec2::new(x, y), heading }
    }
    /// The unit vector along the heading.
    pub fn dir(&self) -> Vec2 {
        Vec2::from_angle(self.heading)
    }
    /// A point given in the robot frame (x forward, y to the left) in world coordinates.
    pub fn to_world(&self, local: Vec2) -> Vec2 {
        let (s, c) = self.heading.sin_cos();
        self.pos + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn point_segment_distance_cases() {
        let (a, b) = (v(0.0, 0.0), v(2.0, 0.0));
        assert_relative_eq!(distance_point_segment(v(1.0, 1.0), a, b), 1.0);
        assert_relative_eq!(distance_point_segment(v(-3.0, 4.0), a, b), 5.0);
        assert_relative_eq!(distance_point_segment(v(5.0, 4.0), a, b), 5.0);
        assert_relative_eq!(distance_point_segment(v(1.0, 1.0), a, a), 2f64.sqrt());
    }

    #[test]
    fn segment_intersection_cases() {
        assert!(segments_intersect(v(0., 0.), v(2., 2.), v(0., 2.), v(2., 0.)));
        assert!(segments_intersect(v(0., 0.), v(2., 0.), v(2., 0.), v(3., 1.)));
        assert!(!segments_intersect(v(0., 0.), v(1., 0.), v(2., 0.), v(3., 0.)));
        assert!(segments_intersect(v(0., 0.), v(2., 0.), v(1., 0.), v(3., 0.)));
        assert!(!segments_intersect(v(0., 0.), v(1., 1.), v(0., 1.), v(0.4, 0.6)));
    }

    #[test]
    fn polygon_predicates() {
        let sq = [v(0., 0.), v(2., 0.), v(2., 2.), v(0., 2.)];
        assert!(point_in_polygon(v(1., 1.), &sq));
        assert!(!point_in_polygon(v(3., 1.), &sq));
        assert_relative_eq!(signed_area2(&sq), 8.0);
        assert!(polygon_self_intersection(&sq).is_none());
        let bow = [v(0., 0.), v(2., 2.), v(2., 0.), v(0., 2.)];
        assert!(polygon_self_intersection(&bow).is_some());
        let spike = [v(0., 0.), v(2., 0.), v(1., 0.), v(1., 1.)];
        assert!(polygon_self_intersection(&spike).is_some());
        // a concave U is simple
        let u = [v(0., 0.), v(3., 0.), v(3., 3.), v(2., 3.), v(2., 1.), v(1., 1.), v(1., 3.), v(0., 3.)];
        assert!(polygon_self_intersection(&u).is_none());
        // the sweep finds the same first pair as comparing every pair
        let brute = |p: &[Vec2]| {
            let n = p.len();
            (0..n).flat_map(|i| ((i + 1)..n).map(move |j| (i, j))).find(|&(i, j)| edges_meet(p, i, j))
        };
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((rng >> 33) % 7) as f64
        };
        for n in 3..12 {
            for _ in 0..300 {
                let p: Vec<Vec2> = (0..n).map(|_| Vec2::new(next(), next())).collect();
                assert_eq!(polygon_self_intersection(&p), brute(&p), "{p:?}");
            }
        }
        assert!(!point_in_polygon(v(1.5, 2.0), &u));
        assert!(point_in_polygon(v(0.5, 2.0), &u));
    }

    #[test]
    fn rect_clip() {
        let r = OrientedRect { center: v(0., 0.), axis: v(1., 0.), half_length: 2.0, half_width: 1.0 };
        let (a, b) = r.clip_segment(v(-5., 0.), v(5., 0.)).unwrap();
        assert_relative_eq!(a.x, -2.0);
        assert_relative_eq!(b.x, 2.0);
        assert!(r.clip_segment(v(-5., 3.), v(5., 3.)).is_none());
        let (a, b) = r.clip_segment(v(0.5, 0.5), v(1.0, 0.2)).unwrap();
        assert_eq!((a, b), (v(0.5, 0.5), v(1.0, 0.2)));
        let rot = OrientedRect { axis: Vec2::from_angle(0.7), ..r };
        let bb = rot.aabb();
        for c in rot.corners() {
            assert!(bb.inflated(1e-9).contains(c));
        }
    }

    fn brute_seg_seg(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let p = a0 + (a1 - a0) * (i as f64 / n as f64);
            best = best.min(distance_point_segment(p, b0, b1));
        }
        best
    }

    proptest! {
        #[test]
        fn swept_segment_agrees_with_the_distance(
            ax in -5.0..5.0f64, ay in -5.0..5.0f64, bx in -5.0..5.0f64, by in -5.0..5.0f64,
            cx in -5.0..5.0f64, cy in -5.0..5.0f64, dx in -5.0..5.0f64, dy in -5.0..5.0f64, r in 0.0..2.0f64) {
            let (a, b, c, d) = (v(ax, ay), v(bx, by), v(cx, cy), v(dx, dy));
            let dist = distance_segment_segment(a, b, c, d);
            if (dist - r).abs() > 1e-9 {
                prop_assert_eq!(SweptSegment::new(a, b, r).hits(c, d), dist < r);
            }
        }

        #[test]
        fn seg_seg_distance_matches_sampling(
            ax in -5.0..5.0f64, ay in -5.0..5.0f64, bx in -5.0..5.0f64, by in -5.0..5.0f64,
            cx in -5.0..5.0f64, cy in -5.0..5.0f64, dx in -5.0..5.0f64, dy in -5.0..5.0f64) {
            let (a0, a1, b0, b1) = (v(ax, ay), v(bx, by), v(cx, cy), v(dx, dy));
            let d = distance_segment_segment(a0, a1, b0, b1);
            let s = brute_seg_seg(a0, a1, b0, b1);
            // sampling overestimates by at most half a sample spacing
            prop_assert!(d <= s + 1e-9);
            prop_assert!(s - d <= a0.dist(a1) / 400.0 + 1e-9);
            let (p, q) = closest_points_segment_segment(a0, a1, b0, b1);
            prop_assert!((p.dist(q) - d).abs() < 1e-9);
        }

        #[test]
        fn clipped_part_is_inside_and_on_segment(
            ax in -6.0..6.0f64, ay in -6.0..6.0f64, bx in -6.0..6.0f64, by in -6.0..6.0f64,
            ang in -3.2..3.2f64) {
            let r = OrientedRect { center: v(0.5, -0.3), axis: Vec2::from_angle(ang), half_length: 4.0, half_width: 2.0 };
            let (a, b) = (v(ax, ay), v(bx, by));
            match r.clip_segment(a, b) {
                Some((p, q)) => {
                    let big = OrientedRect { half_length: 4.0 + 1e-7, half_width: 2.0 + 1e-7, ..r };
                    prop_assert!(big.contains(p) && big.contains(q));
                    prop_assert!(distance_point_segment(p, a, b) < 1e-9);
                    prop_assert!(distance_point_segment(q, a, b) < 1e-9);
                }
                None => {
                    // no sample of the segment is inside
                    for i in 0..=50 {
                        let s = a + (b - a) * (i as f64 / 50.0);
                        prop_assert!(!r.contains(s));
                    }
                }
            }
        }
    }
}
