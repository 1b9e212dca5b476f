//! Where the disc of the lattice's distance tables fits: at a lattice point, and along a
//! straight move between two, each answer kept per point.
//!
//! A disc checked only at the lattice points would hop through a slit narrower than
//! itself by a long move whose two ends are clear; each move is checked along its length,
//! at once where both ends have room for the disc grown by half the longest move (no
//! point of the move is farther than that from an end), else against the obstacles near
//! the move.

use super::body_lattice::Lattice;
use crate::geometry::{distance2_point_segment, distance2_segment_segment, point_in_polygon, Aabb, Vec2};
use crate::world::{Obstacle, Stamp, World};

/// Unknown, free or blocked, per lattice point.
const UNKNOWN: u8 = 0;
const FREE: u8 = 1;
const BLOCKED: u8 = 2;

/// Whether the disc of radius `r` at `p` keeps clear of obstacle `o` (outside it, at least
/// `r` from each edge).
pub(crate) fn disc_clear(p: Vec2, r: f64, o: &Obstacle) -> bool {
    !point_in_polygon(p, &o.points) && o.edges().all(|(a, b)| distance2_point_segment(p, a, b) >= r * r)
}

/// Whether the disc of radius `r` at `p` stays inside the walls and keeps `r` from every
/// obstacle of `world`.
pub(crate) fn disc_clear_of(world: &World, stamp: &mut Stamp, p: Vec2, r: f64) -> bool {
    if world.bounds.inner_distance(p) < r {
        return false;
    }
    let obstacles = &world.obstacles;
    let mut ok = true;
    world.for_each_obstacle_in(&Aabb { min: p, max: p }.inflated(r), stamp, |o| {
        ok = ok && disc_clear(p, r, &obstacles[o]);
    });
    ok
}

/// Whether the disc of radius `r` keeps `r` from every obstacle edge of `world` all along
/// the straight move from `a` to `b`, both ends already clear (so the move stays inside
/// the walls and outside every obstacle).
pub(crate) fn move_clear_of(world: &World, stamp: &mut Stamp, a: Vec2, b: Vec2, r: f64) -> bool {
    let obstacles = &world.obstacles;
    let span = Aabb { min: Vec2::new(a.x.min(b.x), a.y.min(b.y)), max: Vec2::new(a.x.max(b.x), a.y.max(b.y)) };
    let mut ok = true;
    world.for_each_obstacle_in(&span.inflated(r), stamp, |o| {
        ok = ok && obstacles[o].edges().all(|(p, q)| distance2_segment_segment(a, b, p, q) >= r * r);
    });
    ok
}

/// The disc's checks on a table of lattice points, each point's kept.
#[derive(Clone, Debug)]
pub(crate) struct DiscChecks {
    radius: f64,
    /// Half the longest move's length, metres.
    half_move: f64,
    /// Per point, whether the disc fits there.
    fits: Vec<u8>,
    /// Per point, whether the disc grown by `half_move` fits there: a move between two
    /// such points needs no check along it.
    room: Vec<u8>,
    stamp: Stamp,
}

impl DiscChecks {
    /// Nothing checked yet, for `n` points of a lattice of `lat`'s moves at `spacing` and
    /// a disc of `radius`.
    pub fn new(lat: &Lattice, spacing: f64, radius: f64, n: usize) -> Self {
        let half_move = lat.len.iter().fold(0.0, |m: f64, &l| m.max(l)) * spacing / 2.0;
        DiscChecks { radius, half_move, fits: vec![UNKNOWN; n], room: vec![UNKNOWN; n], stamp: Stamp::default() }
    }

    /// How far from a point an obstacle can block the disc there or a move from it:
    /// the radius and half the longest move.
    #[inline]
    pub fn reach(&self) -> f64 {
        self.radius + self.half_move
    }

    /// Forgets every answer.
    pub fn reset(&mut self) {
        self.fits.fill(UNKNOWN);
        self.room.fill(UNKNOWN);
    }

    /// Whether the disc fits at point `k`, which lies at `at()`.
    #[inline]
    pub fn free(&mut self, world: &World, k: usize, at: impl FnOnce() -> Vec2) -> bool {
        if self.fits[k] == UNKNOWN {
            let ok = disc_clear_of(world, &mut self.stamp, at(), self.radius);
            self.fits[k] = if ok { FREE } else { BLOCKED };
        }
        self.fits[k] == FREE
    }

    /// Whether the disc keeps its radius all along the move between the free points `u`
    /// and `v`, point `k` lying at `at(k)`.
    #[inline]
    pub fn move_free(&mut self, world: &World, u: usize, v: usize, at: impl Fn(usize) -> Vec2) -> bool {
        let grown = self.reach();
        for k in [u, v] {
            if self.room[k] == UNKNOWN {
                let ok = disc_clear_of(world, &mut self.stamp, at(k), grown);
                self.room[k] = if ok { FREE } else { BLOCKED };
            }
        }
        (self.room[u] == FREE && self.room[v] == FREE)
            || move_clear_of(world, &mut self.stamp, at(u), at(v), self.radius)
    }

    /// After obstacle `o` was added: whether it may block the disc at the free point `k`
    /// (at `p`) or a move from it, in which case the point's answers are brought up to
    /// it (blocked if the disc no longer fits, its room asked again).
    pub fn touched_by(&mut self, k: usize, p: Vec2, o: &Obstacle) -> bool {
        if self.fits[k] != FREE || disc_clear(p, self.reach(), o) {
            return false;
        }
        self.room[k] = UNKNOWN;
        if !disc_clear(p, self.radius, o) {
            self.fits[k] = BLOCKED;
        }
        true
    }
}
