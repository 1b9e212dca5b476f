//! Obstacles as a robot's own perception reports them, and the memory that merges them
//! from one control period to the next.
//!
//! ```
//! use shapeshift::geometry::Vec2;
//! use shapeshift::perception::sensed::{ObstacleMemory, SensedObstacle};
//! let v = Vec2::new;
//! let mut memory = ObstacleMemory::default();
//! let mut fresh = Vec::new();
//! // a wall seen from x 0 to 2, then from 1 to 3: one segment from 0 to 3
//! memory.observe(&[SensedObstacle { id: 7, segments: vec![(v(0.0, 1.0), v(2.0, 1.0))] }], &mut fresh).unwrap();
//! memory.observe(&[SensedObstacle { id: 7, segments: vec![(v(1.0, 1.0), v(3.0, 1.0))] }], &mut fresh).unwrap();
//! let mut all = Vec::new();
//! memory.segments(&mut all);
//! assert_eq!(all, vec![(v(0.0, 1.0), v(3.0, 1.0))]);
//! // what was new at the second period: the part from 2 to 3
//! assert_eq!(fresh.last(), Some(&(v(2.0, 1.0), v(3.0, 1.0))));
//! ```

use crate::geometry::Vec2;
use std::collections::BTreeMap;

/// One obstacle as perception reports it at one control period.
#[derive(Clone, Debug, PartialEq)]
pub struct SensedObstacle {
    /// Stays the same for the same obstacle from one period to the next (a tracker's id;
    /// the oracle's is the world edge's key). Walls inside the arena come in as obstacles;
    /// the arena's bounds are known from the scenario.
    pub id: u64,
    /// The parts of its outline seen, world coordinates, metres.
    pub segments: Vec<(Vec2, Vec2)>,
}

/// A sensed segment that is not a pair of finite points.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("sensed obstacle {id}: segment {index} has a coordinate that is not a finite number")]
pub struct NotFinite {
    /// The obstacle's id.
    pub id: u64,
    /// The segment's index in its list.
    pub index: usize,
}

/// How far off a segment's line a point may be and still continue it, metres.
const ON_LINE: f64 = 1e-6;

/// Everything sensed so far, per obstacle id: a reported segment that continues a
/// remembered one of the same id (on its line, overlapping or touching it) extends it to
/// their hull, any other is kept beside it. Nothing is forgotten.
#[derive(Clone, Debug, Default)]
pub struct ObstacleMemory {
    by_id: BTreeMap<u64, Vec<(Vec2, Vec2)>>,
}

impl ObstacleMemory {
    /// Merges what was sensed, appending to `fresh` the parts not remembered before; an
    /// error (and nothing merged) when a segment is not finite.
    pub fn observe(&mut self, sensed: &[SensedObstacle], fresh: &mut Vec<(Vec2, Vec2)>) -> Result<(), NotFinite> {
        for o in sensed {
            if let Some(index) = o.segments.iter().position(|(a, b)| !(a.is_finite() && b.is_finite())) {
                return Err(NotFinite { id: o.id, index });
            }
        }
        for o in sensed {
            for &(a, b) in &o.segments {
                self.observe_segment(o.id, a, b, fresh);
            }
        }
        Ok(())
    }

    /// Merges one finite segment `a`-`b` of obstacle `id` (see [`ObstacleMemory::observe`]).
    pub fn observe_segment(&mut self, id: u64, a: Vec2, b: Vec2, fresh: &mut Vec<(Vec2, Vec2)>) {
        let known = self.by_id.entry(id).or_default();
        for (p, q) in known.iter_mut() {
            if let Some((lo, hi)) = continuation(*p, *q, a, b) {
                let at = |t: f64| *p + (*q - *p) * t;
                let (start, end) = (at(lo), at(hi));
                if lo < 0.0 {
                    fresh.push((start, *p));
                }
                if hi > 1.0 {
                    fresh.push((*q, end));
                }
                (*p, *q) = (start, end);
                return;
            }
        }
        known.push((a, b));
        fresh.push((a, b));
    }

    /// Every remembered segment, appended to `out` (by id, then in the order first seen).
    pub fn segments(&self, out: &mut Vec<(Vec2, Vec2)>) {
        out.extend(self.by_id.values().flatten().copied());
    }

    /// How many segments are remembered.
    pub fn len(&self) -> usize {
        self.by_id.values().map(Vec::len).sum()
    }

    /// Whether nothing is remembered.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// When `a`-`b` lies on the line of `p`-`q` and overlaps or touches it: the hull's ends as
/// parameters along `p`-`q` (0 at `p`, 1 at `q`; an end beyond by less than the line's
/// tolerance stays where it was).
fn continuation(p: Vec2, q: Vec2, a: Vec2, b: Vec2) -> Option<(f64, f64)> {
    let d = q - p;
    let l2 = d.norm2();
    if l2 < 1e-18 {
        return (a.dist(p) < ON_LINE && b.dist(p) < ON_LINE).then_some((0.0, 1.0));
    }
    let len = l2.sqrt();
    let off = |x: Vec2| d.cross(x - p).abs() / len;
    if off(a) > ON_LINE || off(b) > ON_LINE {
        return None;
    }
    let (ta, tb) = ((a - p).dot(d) / l2, (b - p).dot(d) / l2);
    let (lo, hi) = (ta.min(tb), ta.max(tb));
    let slack = ON_LINE / len;
    // a part beyond an end counts only when longer than the line's tolerance: the same
    // edge seen again, clipped elsewhere, must not grow by rounding (a sliver at the end
    // of a known edge would block a path that hugs it)
    let overlaps = hi >= -slack && lo <= 1.0 + slack;
    overlaps.then_some((if lo < -slack { lo } else { 0.0 }, if hi > 1.0 + slack { hi } else { 1.0 }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_of_one_edge_merge_and_other_edges_stay_apart() {
        let v = Vec2::new;
        let mut m = ObstacleMemory::default();
        let mut fresh = Vec::new();
        m.observe_segment(1, v(0.0, 0.0), v(1.0, 1.0), &mut fresh);
        // inside what is known: nothing new
        m.observe_segment(1, v(0.2, 0.2), v(0.5, 0.5), &mut fresh);
        assert_eq!(fresh.len(), 1);
        // the same edge again up to rounding at its ends: nothing new, and it does not grow
        m.observe_segment(1, v(-1e-15, -1e-15), v(1.0 + 1e-13, 1.0 + 1e-13), &mut fresh);
        assert_eq!(fresh.len(), 1);
        let mut known = Vec::new();
        m.segments(&mut known);
        assert_eq!(known, vec![(v(0.0, 0.0), v(1.0, 1.0))]);
        // beyond both ends, reversed
        m.observe_segment(1, v(2.0, 2.0), v(-1.0, -1.0), &mut fresh);
        assert_eq!(m.len(), 1);
        assert_eq!(fresh.len(), 3);
        let mut all = Vec::new();
        m.segments(&mut all);
        assert!(all[0].0.dist(v(-1.0, -1.0)) < 1e-12 && all[0].1.dist(v(2.0, 2.0)) < 1e-12);
        // on the line but apart, and another edge of the same id: kept beside
        m.observe_segment(1, v(5.0, 5.0), v(6.0, 6.0), &mut fresh);
        m.observe_segment(1, v(2.0, 2.0), v(3.0, 0.0), &mut fresh);
        // the same points under another id: another obstacle
        m.observe_segment(2, v(0.0, 0.0), v(1.0, 1.0), &mut fresh);
        assert_eq!(m.len(), 4);
        // a NaN is refused with its place, and nothing of that call is merged
        let bad = [
            SensedObstacle { id: 3, segments: vec![(v(0.0, 0.0), v(1.0, 0.0))] },
            SensedObstacle { id: 4, segments: vec![(v(0.0, 0.0), v(1.0, 0.0)), (v(f64::NAN, 0.0), v(1.0, 0.0))] },
        ];
        assert_eq!(m.observe(&bad, &mut fresh), Err(NotFinite { id: 4, index: 1 }));
        assert_eq!(m.len(), 4);
    }
}
