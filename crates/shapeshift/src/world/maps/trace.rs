//! Grid to polygons: the occupied cells cut into row-run pieces, each traced as a simple
//! polygon and simplified outwards.
//!
//! **Pieces.** Each row's maximal runs of occupied cells are chained from the top down: a
//! run continues the piece of the first run above it that it shares a column with, when no
//! run to its left has continued that piece already; else it starts a piece. A piece is
//! then a stack of runs in consecutive rows, each sharing a column with the next, whose
//! outline is a simple polygon with no hole. Regions with holes, and any other shape, come
//! out as several such pieces side by side (touching along cell edges), so the polygons
//! cover exactly the occupied cells. Cells that touch only at a corner are never in one
//! piece (occupied cells are 4-connected); their polygons touch at that point, which no
//! path passes (as in the MovingAI benchmarks, which forbid cutting such corners).
//!
//! **Simplification.** From a corner on the convex hull, each vertex is joined to the
//! farthest vertex ahead (at most [`MAX_SPAN`] on) such that every vertex skipped lies on
//! the inner side of the new edge, or on it, and within the tolerance of it. The polygon
//! only grows, into free space by at most the tolerance: no occupied cell is uncovered,
//! and with a tolerance below half a cell no free cell's centre is covered. A simplified
//! polygon that would cross itself is kept unsimplified.

use super::OccupancyGrid;
use crate::geometry::{polygon_self_intersection, Vec2};

/// The most vertices one simplified edge may skip (bounds the work per vertex).
pub const MAX_SPAN: usize = 48;

/// A piece: runs `[a, b)` of columns in consecutive rows from `row0` down.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Its top row.
    pub row0: usize,
    /// One run per row: first column, one past the last.
    pub runs: Vec<(u32, u32)>,
}

/// The maximal runs of occupied cells of `row`.
fn row_runs(grid: &OccupancyGrid, row: usize, out: &mut Vec<(u32, u32)>) {
    out.clear();
    let cells = &grid.occupied[row * grid.width..(row + 1) * grid.width];
    let mut c = 0;
    while c < cells.len() {
        if !cells[c] {
            c += 1;
            continue;
        }
        let a = c;
        while c < cells.len() && cells[c] {
            c += 1;
        }
        out.push((a as u32, c as u32));
    }
}

/// The row-run pieces of the occupied cells of `grid` (see the module documentation).
pub fn pieces(grid: &OccupancyGrid) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::new();
    // the runs of the row above and of this row, each with its piece
    let mut prev: Vec<(u32, u32, usize)> = Vec::new();
    let mut cur: Vec<(u32, u32, usize)> = Vec::new();
    let mut taken: Vec<bool> = Vec::new();
    let mut runs = Vec::new();
    for row in 0..grid.height {
        row_runs(grid, row, &mut runs);
        taken.clear();
        taken.resize(prev.len(), false);
        cur.clear();
        let mut j = 0;
        for &(a, b) in &runs {
            while j < prev.len() && prev[j].1 <= a {
                j += 1;
            }
            let mut chosen = None;
            let mut k = j;
            while k < prev.len() && prev[k].0 < b {
                if chosen.is_none() && !taken[k] {
                    chosen = Some(k);
                }
                k += 1;
            }
            let id = match chosen {
                Some(k) => {
                    taken[k] = true;
                    out[prev[k].2].runs.push((a, b));
                    prev[k].2
                }
                None => {
                    out.push(Piece { row0: row, runs: vec![(a, b)] });
                    out.len() - 1
                }
            };
            cur.push((a, b, id));
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    out
}

/// The outline of `piece`, counter-clockwise with y up, in cells: x the column, y the
/// number of rows below (`height - row`). No repeated or collinear vertices.
pub fn outline(piece: &Piece, height: usize) -> Vec<(i64, i64)> {
    let y = |i: usize| (height - piece.row0 - i) as i64;
    let mut pts = Vec::with_capacity(4 * piece.runs.len());
    for (i, &(a, _)) in piece.runs.iter().enumerate() {
        pts.push((a as i64, y(i)));
        pts.push((a as i64, y(i) - 1));
    }
    for (i, &(_, b)) in piece.runs.iter().enumerate().rev() {
        pts.push((b as i64, y(i) - 1));
        pts.push((b as i64, y(i)));
    }
    drop_straight(pts)
}

/// Removes repeated vertices and vertices between two collinear edges (exact: integers).
fn drop_straight(pts: Vec<(i64, i64)>) -> Vec<(i64, i64)> {
    let mut out: Vec<(i64, i64)> = Vec::with_capacity(pts.len());
    for p in pts {
        if out.last() == Some(&p) {
            continue;
        }
        while out.len() >= 2 && cross3(out[out.len() - 2], out[out.len() - 1], p) == 0 {
            out.pop();
        }
        out.push(p);
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    // the seam: the first and last vertices may be straight too
    loop {
        let n = out.len();
        if n < 4 {
            break;
        }
        if cross3(out[n - 2], out[n - 1], out[0]) == 0 {
            out.pop();
        } else if cross3(out[n - 1], out[0], out[1]) == 0 {
            out.remove(0);
        } else {
            break;
        }
    }
    out
}

fn cross3(a: (i64, i64), b: (i64, i64), c: (i64, i64)) -> i64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

/// Whether the edge `a`-`b` may replace the vertices `mid`: each on its left (inner) side
/// or on it, and within `tol` of it.
fn chord_ok(a: (i64, i64), b: (i64, i64), mid: &[(i64, i64)], tol: f64) -> bool {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    if len == 0.0 {
        return false;
    }
    mid.iter().all(|&p| {
        let c = cross3(a, b, p);
        c >= 0 && (c as f64) / len <= tol && {
            // the projection must fall on the edge (else the distance is to an end)
            let t = ((p.0 - a.0) as f64 * dx + (p.1 - a.1) as f64 * dy) / (len * len);
            (0.0..=1.0).contains(&t)
        }
    })
}

/// Simplifies the counter-clockwise outline `pts` outwards within `tol` (cells).
pub fn simplify(pts: &[(i64, i64)], tol: f64) -> Vec<(i64, i64)> {
    let n = pts.len();
    if n <= 4 || tol.is_nan() || tol <= 0.0 {
        return pts.to_vec();
    }
    let s = (0..n).min_by_key(|&i| pts[i]).unwrap_or(0);
    let at = |i: usize| pts[(s + i) % n];
    let mut out = vec![at(0)];
    let mut mid = Vec::with_capacity(MAX_SPAN);
    let mut i = 0;
    while i < n {
        let mut best = i + 1;
        let mut j = i + 2;
        while j <= n && j - i <= MAX_SPAN {
            mid.clear();
            mid.extend((i + 1..j).map(at));
            if !chord_ok(at(i), at(j), &mid, tol) {
                break;
            }
            best = j;
            j += 1;
        }
        if best < n {
            out.push(at(best));
        }
        i = best;
    }
    if out.len() < 3 {
        return pts.to_vec();
    }
    out
}

/// The polygons of the occupied cells of `grid`, in the world's coordinates: one per piece,
/// simplified within `tolerance` cells where that leaves it simple.
pub fn polygons(grid: &OccupancyGrid, tolerance: f64) -> Vec<Vec<Vec2>> {
    let to_world = |p: (i64, i64)| grid.origin + Vec2::new(p.0 as f64 * grid.cell, p.1 as f64 * grid.cell);
    pieces(grid)
        .iter()
        .map(|piece| {
            let exact = outline(piece, grid.height);
            let simple = simplify(&exact, tolerance);
            let world: Vec<Vec2> = simple.iter().map(|&p| to_world(p)).collect();
            if simple.len() < exact.len() && polygon_self_intersection(&world).is_some() {
                exact.iter().map(|&p| to_world(p)).collect()
            } else {
                world
            }
        })
        .collect()
}
