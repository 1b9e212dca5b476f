//! Shortcuts of a lattice path: straight drives between its corners where the body
//! turns and drives clear, as a path follower would take them.
//!
//! A lattice of 32 headings drives a line at an angle between two of its directions as a
//! zigzag of the two (up to 1.3% longer), and goes round a corner by lattice points. From
//! each corner the path is driven straight to the farthest later corner of the same
//! configuration that the body reaches clear: it turns in place there (the smaller
//! rotation, as the auditor turns), drives straight keeping the margin and, beyond it,
//! room to turn onto a lattice axis anywhere along the way (a plan made there starts on
//! one), and can turn back to the lattice path's heading at the corner it reaches, so the
//! rest of the lattice path stays open from there. Where no corner is reached so, the
//! lattice path is followed to the next corner. Every turn and drive is checked with the
//! body ([`BodyClearance`]), and a transformation happens where and with the heading the
//! search checked it.

use super::body_lattice::half_turn;
use crate::geometry::{drive_rect, wrap_angle, Vec2, TURN_GUARD};
use crate::world::robot::Configuration;
use crate::world::BodyClearance;
use std::f64::consts::{FRAC_PI_2, PI};

/// One move of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Move {
    /// Turn in place by this signed angle.
    Turn(f64),
    /// Transform to this configuration.
    Transform(usize),
    /// Drive straight to `to`; drives of the same `dir` in a row make one leg.
    Drive {
        /// Where the drive ends.
        to: Vec2,
        /// The lattice step (drives of the same step in a row are collinear).
        dir: (i32, i32),
    },
}

/// The `dir` of the `k`-th shortcut: no lattice step, and no other shortcut's.
fn shortcut_dir(k: usize) -> (i32, i32) {
    (i32::MIN, k.min(i32::MAX as usize) as i32)
}

/// What the shortcuts are checked with.
pub(super) struct Bodies<'b, 'w> {
    /// The clearance queries.
    pub bc: &'b mut BodyClearance<'w>,
    /// The configurations the path's transformations index.
    pub cfgs: &'b [&'w Configuration],
    /// The clearance every move keeps, metres.
    pub margin: f64,
    /// Whether the path knows which way the body faces (a drive backward stays backward).
    pub facing: bool,
    /// The lattice's axes' angles, radians, in [0, pi).
    pub axes: &'b [f64],
}

/// The rotation from `heading` to the nearest of `axes` (angles in [0, pi)), radians.
fn off_axis(heading: f64, axes: &[f64]) -> f64 {
    let h = heading.rem_euclid(PI);
    axes.iter().map(|&a| (h - a).abs().min(PI - (h - a).abs())).fold(FRAC_PI_2, f64::min)
}

/// A place the lattice path passes: where a drive ends (or the path starts), the heading
/// of the body there, and the moves that lead from the place before.
#[derive(Clone, Debug)]
struct Place {
    pos: Vec2,
    heading: f64,
    /// The moves from the place before to this one (indices into the path's moves).
    moves: std::ops::Range<usize>,
    /// Whether the drive into it went forward along the heading.
    forward: bool,
}

/// The rotation from heading `from` to `to` for a body that drives either way along its
/// axis (`facing` false: to the nearer end of the axis) or one that faces `to`.
fn rotation(from: f64, to: f64, facing: bool) -> f64 {
    if facing {
        wrap_angle(to - from)
    } else {
        half_turn(to - from)
    }
}

/// The places of the moves `moves[range]` from `pos`, `heading` (one configuration, no
/// transformation among them).
fn places(moves: &[Move], range: std::ops::Range<usize>, mut pos: Vec2, mut heading: f64) -> Vec<Place> {
    let mut out = vec![Place { pos, heading, moves: range.start..range.start, forward: true }];
    let mut from = range.start;
    for k in range {
        match moves[k] {
            Move::Turn(d) => heading += d,
            Move::Drive { to, .. } => {
                let forward = (to - pos).dot(Vec2::new(heading.cos(), heading.sin())) >= 0.0;
                pos = to;
                out.push(Place { pos, heading, moves: from..k + 1, forward });
                from = k + 1;
            }
            Move::Transform(_) => {}
        }
    }
    out
}

/// Whether place `k` is a corner: the last place, or one the next drive leaves in another
/// direction (or after a turn).
fn is_corner(moves: &[Move], places: &[Place], k: usize) -> bool {
    let Some(next) = places.get(k + 1) else { return true };
    let here = places[k].moves.end.checked_sub(1).map(|m| moves[m]);
    match (here, next.moves.len()) {
        (Some(Move::Drive { dir, .. }), 1) => {
            !matches!(moves[next.moves.start], Move::Drive { dir: d, .. } if d == dir)
        }
        _ => true,
    }
}

/// `moves` from `start` (heading `heading`, configuration `cfg`), with shortcuts.
pub(super) fn shortcut(moves: &[Move], start: Vec2, heading: f64, cfg: usize, bodies: &mut Bodies) -> Vec<Move> {
    let mut out = Vec::with_capacity(moves.len());
    let (mut pos, mut heading, mut cfg, mut from) = (start, heading, cfg, 0);
    let mut made = 0;
    loop {
        let end = moves[from..].iter().position(|m| matches!(m, Move::Transform(_))).map_or(moves.len(), |k| k + from);
        let run = places(moves, from..end, pos, heading);
        let last = end == moves.len();
        // what the run does after its last drive (turns before a transformation)
        let rest = run.last().map_or(from, |p| p.moves.end.max(from))..end;
        heading = straighten(moves, &run, cfg, !last || !rest.is_empty(), &mut made, bodies, &mut out);
        for m in &moves[rest] {
            if let Move::Turn(d) = m {
                heading += d;
            }
            out.push(*m);
        }
        pos = run.last().map_or(pos, |p| p.pos);
        if last {
            return out;
        }
        if let Move::Transform(c) = moves[end] {
            cfg = c;
        }
        out.push(moves[end]);
        from = end + 1;
    }
}

/// The moves of one configuration's `run` of places, with shortcuts, pushed to `out`;
/// returns the heading at its end. With `keep_end`, the run ends with the lattice path's
/// heading (a transformation follows, checked standing so).
fn straighten(
    moves: &[Move],
    run: &[Place],
    cfg: usize,
    keep_end: bool,
    made: &mut usize,
    bodies: &mut Bodies,
    out: &mut Vec<Move>,
) -> f64 {
    let corners: Vec<usize> = (0..run.len()).filter(|&k| is_corner(moves, run, k)).collect();
    let mut heading = run[0].heading;
    let mut a = 0;
    while a + 1 < corners.len() {
        let far = (a + 2..corners.len()).rev().find_map(|b| {
            let last = b + 1 == corners.len() && !keep_end;
            reach(run, corners[a], corners[b], heading, last, cfg, bodies).map(|turns| (b, turns))
        });
        let Some((b, (turn, back))) = far else {
            // the lattice path to the next corner
            for place in &run[corners[a] + 1..=corners[a + 1]] {
                out.extend_from_slice(&moves[place.moves.clone()]);
            }
            heading = run[corners[a + 1]].heading;
            a += 1;
            continue;
        };
        if turn.abs() > 1e-12 {
            out.push(Move::Turn(turn));
            heading += turn;
        }
        out.push(Move::Drive { to: run[corners[b]].pos, dir: shortcut_dir(*made) });
        *made += 1;
        if back.abs() > 1e-12 {
            out.push(Move::Turn(back));
            heading += back;
        }
        a = b;
    }
    heading
}

/// Whether the body `cfg` at place `a` with `heading` reaches place `b` straight: it turns
/// onto the line clear, drives it clear, and (unless `last`) turns back clear to the
/// lattice path's heading at `b`. The two turns, when it does.
fn reach(
    run: &[Place],
    a: usize,
    b: usize,
    heading: f64,
    last: bool,
    cfg: usize,
    bodies: &mut Bodies,
) -> Option<(f64, f64)> {
    let (from, to) = (&run[a], &run[b]);
    let forward = run[a + 1].forward;
    if run[a + 1..=b].iter().any(|p| p.forward != forward) {
        return None;
    }
    let body = bodies.cfgs[cfg];
    let (hl, hw, margin, facing) = (body.half_length, body.half_width, bodies.margin, bodies.facing);
    let along = (to.pos - from.pos).angle() + if forward { 0.0 } else { PI };
    let turn = rotation(heading, along, facing);
    let back = if last { 0.0 } else { rotation(heading + turn, to.heading, facing) };
    let bc = &mut *bodies.bc;
    let turns = |bc: &mut BodyClearance, at: Vec2, h: f64, by: f64| {
        by.abs() <= 1e-12 || bc.turn_clear(at, h, h + by, hl, hw, margin)
    };
    // anywhere along the drive the body can turn onto a lattice axis (its corners move by
    // at most the half-diagonal times the angle), so a plan made there has a start
    let room = hl.hypot(hw) * off_axis(along, bodies.axes) + 2.0 * TURN_GUARD;
    let ok = bc.clear(&drive_rect(from.pos, to.pos, hl, hw), margin + room)
        && turns(bc, from.pos, heading, turn)
        && turns(bc, to.pos, heading + turn, back);
    ok.then_some((turn, back))
}
