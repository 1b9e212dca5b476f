//! The robot's body: an oriented rectangle, its distance to segments, what it sweeps
//! driving straight and whether a turn in place keeps it clear.

use super::{closest_point_segment, OrientedRect, Vec2};

/// The body of a configuration at a pose: `2 half_length` along `heading`, `2 half_width`
/// across, centred on `pos`.
///
/// ```
/// use shapeshift::geometry::{body_rect, Vec2};
/// let r = body_rect(Vec2::new(1.0, 2.0), std::f64::consts::FRAC_PI_2, 0.8, 0.18);
/// let top = r.corners().iter().map(|c| c.y).fold(f64::MIN, f64::max);
/// assert!((top - 2.8).abs() < 1e-12);
/// ```
pub fn body_rect(pos: Vec2, heading: f64, half_length: f64, half_width: f64) -> OrientedRect {
    OrientedRect { center: pos, axis: Vec2::from_angle(heading), half_length, half_width }
}

/// What the body sweeps driving straight from `from` to `to` lined up with the way: the
/// rectangle round both places.
pub fn drive_rect(from: Vec2, to: Vec2, half_length: f64, half_width: f64) -> OrientedRect {
    let d = to - from;
    let len = d.norm();
    let axis = if len > 0.0 { d * (1.0 / len) } else { Vec2::new(1.0, 0.0) };
    OrientedRect { center: (from + to) * 0.5, axis, half_length: half_length + len / 2.0, half_width }
}

/// Distance from the rectangle `r` to the segment `a`-`b`, 0 when they meet.
///
/// ```
/// use shapeshift::geometry::{body_rect, distance_rect_segment, Vec2};
/// let r = body_rect(Vec2::new(0.0, 0.0), 0.0, 1.0, 0.5);
/// let d = distance_rect_segment(&r, Vec2::new(2.0, 2.0), Vec2::new(4.0, 2.0));
/// assert!((d - (1.0f64 + 1.5 * 1.5).sqrt()).abs() < 1e-12);
/// assert_eq!(distance_rect_segment(&r, Vec2::new(0.0, -3.0), Vec2::new(0.0, 3.0)), 0.0);
/// ```
pub fn distance_rect_segment(r: &OrientedRect, a: Vec2, b: Vec2) -> f64 {
    distance2_rect_segment(r, a, b).sqrt()
}

/// The square of [`distance_rect_segment`].
#[inline]
pub fn distance2_rect_segment(r: &OrientedRect, a: Vec2, b: Vec2) -> f64 {
    let n = r.axis.perp();
    let local = |p: Vec2| {
        let d = p - r.center;
        Vec2::new(d.dot(r.axis), d.dot(n))
    };
    let (la, lb) = (local(a), local(b));
    let (hl, hw) = (r.half_length, r.half_width);
    if segment_meets_box(la, lb, hl, hw) {
        return 0.0;
    }
    // two convex shapes apart: their nearest points include a vertex of one of them
    let outside2 = |p: Vec2| (p.x.abs() - hl).max(0.0).powi(2) + (p.y.abs() - hw).max(0.0).powi(2);
    let mut d2 = outside2(la).min(outside2(lb));
    for c in [Vec2::new(-hl, -hw), Vec2::new(hl, -hw), Vec2::new(hl, hw), Vec2::new(-hl, hw)] {
        d2 = d2.min((closest_point_segment(c, la, lb) - c).norm2());
    }
    d2
}

/// Whether segment `a`-`b` meets the box `[-hl, hl] x [-hw, hw]` (Liang-Barsky).
fn segment_meets_box(a: Vec2, b: Vec2, hl: f64, hw: f64) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-d.x, a.x + hl), (d.x, hl - a.x), (-d.y, a.y + hw), (d.y, hw - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    t0 <= t1
}

/// How close to its margin a turn may come before [`turn_clears`] gives up, metres (the
/// steps of the turn shrink with the spare clearance). A move that ends a turn should keep
/// at least this much more than the margin, or the next turn cannot start.
pub const TURN_GUARD: f64 = 1e-4;

/// Whether the body turning in place at `pos` from heading `from` to `to` (the smaller
/// rotation) keeps more than `margin` from everything, where `clearance(r)` is the body
/// `r`'s distance to everything. No point of the body moves farther than its
/// half-diagonal times the angle turned, so the turn advances by (clearance - margin) /
/// half-diagonal between checks; it fails within [`TURN_GUARD`] of the margin.
pub fn turn_clears(
    pos: Vec2,
    from: f64,
    to: f64,
    half_length: f64,
    half_width: f64,
    margin: f64,
    mut clearance: impl FnMut(&OrientedRect) -> f64,
) -> bool {
    let total = super::wrap_angle(to - from);
    let rho = half_length.hypot(half_width);
    let mut done = 0.0f64;
    loop {
        let spare = clearance(&body_rect(pos, from + total.signum() * done, half_length, half_width)) - margin;
        if spare <= TURN_GUARD {
            return false;
        }
        // the rest of the turn moves no point farther than rho times it: when that leaves
        // more than the guard to spare, the end pose needs no check of its own
        if (total.abs() - done) * rho < spare - TURN_GUARD {
            return true;
        }
        done = (done + spare / rho).min(total.abs());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance_segment_segment;
    use proptest::prelude::*;

    proptest! {
        /// Against the four edges (and containment) of the rectangle.
        #[test]
        fn rect_segment_distance_matches_its_edges(
            cx in -3.0..3.0f64, cy in -3.0..3.0f64, h in -4.0..4.0f64, hl in 0.05..2.0f64, hw in 0.05..2.0f64,
            ax in -5.0..5.0f64, ay in -5.0..5.0f64, bx in -5.0..5.0f64, by in -5.0..5.0f64,
        ) {
            let r = body_rect(Vec2::new(cx, cy), h, hl, hw);
            let (a, b) = (Vec2::new(ax, ay), Vec2::new(bx, by));
            let c = r.corners();
            let edges = (0..4).map(|i| distance_segment_segment(c[i], c[(i + 1) % 4], a, b)).fold(f64::INFINITY, f64::min);
            let want = if r.contains(a) || r.contains(b) { 0.0 } else { edges };
            prop_assert!((distance_rect_segment(&r, a, b) - want).abs() < 1e-9);
        }

        /// A turn is clear exactly when fine sampling of the rotation finds no contact
        /// (up to the sampling's resolution and the 0.1 mm guard).
        #[test]
        fn turn_clears_agrees_with_fine_sampling(
            wx in -2.0..2.0f64, wy in 0.3..2.0f64, from in -3.0..3.0f64, turn in -3.0..3.0f64,
        ) {
            let (hl, hw, margin) = (0.8, 0.18, 0.02);
            let (a, b) = (Vec2::new(wx - 3.0, wy), Vec2::new(wx + 3.0, wy));
            let clearance = |r: &OrientedRect| distance_rect_segment(r, a, b);
            let got = turn_clears(Vec2::default(), from, from + turn, hl, hw, margin, clearance);
            let total = crate::geometry::wrap_angle(turn);
            let worst = (0..=4000)
                .map(|k| clearance(&body_rect(Vec2::default(), from + total * k as f64 / 4000.0, hl, hw)))
                .fold(f64::INFINITY, f64::min);
            if worst > margin + 2e-3 {
                prop_assert!(got, "sampled clearance {worst} but refused");
            }
            if worst < margin {
                prop_assert!(!got, "sampled clearance {worst} but accepted");
            }
        }
    }
}
