//! The reference planner: the shortest (or quickest) path over every allowed configuration
//! sequence, with full knowledge of the world.
//!
//! The robot in configuration `c` is a disc of radius `half_width(c)`; a pose is free for
//! `c` when its distance to every obstacle and wall is at least that radius.
//!
//! That disc lies inside the configuration's real body (its rectangle is at least
//! `2 half_width` wide whatever its heading), so a path the real robot can drive keeps the
//! disc clear too: this planner's length is a **lower bound** on the shortest path of the
//! real bodies, not a path they can always drive (a long body swings its ends out on a
//! turn). Its records pass the auditor's disc model (`run::verify::BodyModel::Disc`).
//!
//! # Method
//!
//! **Free space per configuration.** Growing an obstacle by a radius `r` gives straight
//! offset edges joined by circular arcs at the convex vertices. Each arc is replaced by the
//! polygon *circumscribed* about it: the arc is cut into equal pieces of at most
//! [`ReferenceOptions::arc_step_deg`] degrees, and a piece of angle `θ` contributes the
//! vertex at distance `(r + ε) / cos(θ/2)` from the obstacle vertex, along the piece's
//! middle normal (`ε = 1e-6 m + 1e-9 × the world's size`). The polygon contains the
//! obstacle grown by `r + ε`, so every segment supported by it keeps a clearance of at
//! least `r + ε`; going around an arc along it is longer than along the arc by the factor
//! `tan(θ/2) / (θ/2)` (1.0025 at 10°), on the arc parts of a path only. These vertices (the
//! corner nodes) are kept when their true clearance from every obstacle and wall is at
//! least `r + ε/2`. The reflex vertices of an obstacle, the corners of the walls and the
//! points where grown obstacles meet are never on a shortest path and give no nodes.
//!
//! Two refinements keep the polygon from closing what is open:
//!
//! - *Pinches.* A circumscribed vertex sticks out beyond its arc by `r (1/cos(θ/2) - 1)`,
//!   so a passage between a vertex and another obstacle narrower than that much plus `2r`
//!   would be lost. A piece whose vertex is blocked while some of its true arc is clear is
//!   halved, recursively, down to pieces of 0.05° (then the vertex sticks out by at most
//!   `1e-7 r`). Passages narrower than `2 (r + ε)` count as closed.
//! - *Free points in the sliver.* The start, the goal and any other free point that lies
//!   between an arc and its polygon (clearance about `r` from a vertex) gets a piece break
//!   at its own normal; it is then on or outside the polygon (at most `ε` inside), and its
//!   support test is relaxed by `2ε`.
//!
//! **Edges.** A shortest path bends only at corner nodes, and leaves each one along a line
//! that supports the obstacle there (both boundary neighbours on one side). Instead of
//! trying all node pairs, the candidate edges come from the four common tangents of the
//! radius-`r` circles of every pair of convex obstacle vertices (the two tangents from a
//! free point such as the start): the pieces whose normals come within half a piece of the
//! tangent's normal are tested with the exact supporting-line test at both ends. (A
//! polygon's tangent is turned from the circle's by much less than that; circles closer
//! than `2.2 r`, or a point closer than `1.5 r`, try every piece.) Consecutive nodes of one
//! arc are joined too. A candidate becomes an edge only when the segment keeps at least
//! `r + ε/4` (or, from a free point, that point's own clearance if less) from every
//! obstacle edge: an exact segment-to-segment distance against the original polygons,
//! after a box and separating-axis prefilter per obstacle. The walls need no test: both
//! ends lie inside the shrunk bounds, which are convex. This visibility test is made
//! lazily during the search, only for an edge that would improve its end's cost.
//!
//! **Layers and transformations.** The search runs over (node, configuration) with A*
//! (Euclidean heuristic; [`crate::geometry::search`]'s kernel: a binary heap, no allocation
//! in the loop but the heap). Within a layer an edge costs its length over the
//! configuration's speed ([`Objective::Time`]);
//! a transformation, made standing at a point clear for both configurations, costs
//! [`ReferenceOptions::transform_time`]. The robot starts in the first allowed
//! configuration.
//!
//! - **Length is exact with one layer.** A narrower disc is free wherever a wider one is,
//!   so the whole of any mixed path is free for the narrowest configuration it uses, with
//!   the same length; and the start, clear for the initial configuration, is clear for any
//!   narrower one. So the shortest path over all configuration sequences is the shortest
//!   path of the narrowest allowed configuration, reached by a transformation at the start.
//!   [`Objective::Length`] searches that layer only, then labels the path: the initial
//!   configuration as far as the path fits it, then the widest allowed configuration that
//!   fits all the rest (the change is at a vertex ending a segment clear for the initial
//!   configuration, or at the start, so clear for both). The length is the same.
//! - **Time: dominated configurations** (no narrower and no faster than another) are left
//!   out, except the initial one: any segment or transformation point free for one is free
//!   for the configuration dominating it, which is at least as fast.
//! - **Time: where to change.** Going wide and fast as far as possible, then narrow
//!   through a passage, can pay. With different speeds the best place for a change is
//!   never inside the free space of the wider configuration `W` (moving it along the
//!   direction of travel would gain), so it lies on the boundary of that free space, or at
//!   the start. The candidate change points are the start, every corner node of `W`
//!   (dense on arcs: one per piece) and points every
//!   [`ReferenceOptions::transfer_spacing`] metres along the straight offset edges of `W`;
//!   each is clear for `W` and for every narrower layer, and is a free node in all of
//!   them. The result is optimal over those candidates. Against the continuous optimum a
//!   change point moved by `δ` along the boundary costs at most `δ (1/v_W + 1/v_N)`, and
//!   much less (second order) where the boundary is smooth; in the tests the loss is well
//!   under 0.5%. Change points on the shrunk walls and at the points where two grown
//!   obstacles meet are not candidates (their neighbours on the arcs are). Time has many
//!   more (free) nodes than Length and is about a hundred times slower: a few
//!   milliseconds on the shared worlds, some 45 ms on 30 boxes.
//!
//! # Output
//!
//! [`shortest_path`] gives the polyline and the configuration of each segment;
//! [`plan_reference`] gives an ordinary [`RunRecord`] (planner `reference`): the path cut
//! into steps of at most [`ReferenceOptions::max_step`], each with the heading it arrived
//! with (the start's is the scenario's), time from each segment's length and speed. A transformation is recorded as two
//! steps at the same position, the second in the new configuration (for Time its `t` is
//! later by the transform time); that pose is clear for both. When no allowed
//! configuration sequence reaches the goal the record's outcome is
//! [`Outcome::Unreachable`] and its only step is the start.

use crate::geometry::search::BestFirst;
use crate::geometry::{distance2_point_segment, distance2_segment_segment, point_in_polygon, signed_area2, Aabb, Vec2};
use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::Scenario;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// What the reference planner minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Path length, metres (transformations are free).
    #[default]
    Length,
    /// Travel time, seconds: length over the speed of the configuration in use, plus
    /// [`ReferenceOptions::transform_time`] per transformation.
    Time,
}

/// Options of the reference planner.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceOptions {
    /// What to minimise. Default [`Objective::Length`].
    pub objective: Objective,
    /// Largest angle of one piece of a polygonised arc, degrees (clamped to 0.5..=60).
    /// Default 10 (arc parts of a path at most 0.26% long).
    pub arc_step_deg: f64,
    /// Time one transformation takes, seconds. Used by the Time objective (in the cost and
    /// in the record's times); under Length a transformation takes no time. Default 2.0.
    pub transform_time: f64,
    /// Longest step of the record, metres (clamped to at most 0.5). Default 0.45.
    pub max_step: f64,
    /// Time objective only: spacing of the candidate transformation points along the
    /// straight parts of a wider configuration's free-space boundary, metres; 0 for none
    /// (corner nodes and the start only). Default 0.25.
    pub transfer_spacing: f64,
    /// At most this many steps in the record: a longer path is cut there, with outcome
    /// `timeout` (as a planner's run out of steps; a path across a 10 000 km arena made a
    /// record of 5 GB). `None`: every step. Default none.
    pub max_steps: Option<usize>,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        ReferenceOptions {
            objective: Objective::Length,
            arc_step_deg: 10.0,
            transform_time: 2.0,
            max_step: 0.45,
            transfer_spacing: 0.25,
            max_steps: None,
        }
    }
}

/// A reference path.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferencePath {
    /// The polyline, from the start to the goal (exactly); consecutive points differ.
    pub points: Vec<Vec2>,
    /// The configuration of each segment (`configs[i]` from `points[i]` to
    /// `points[i + 1]`), as an index into the scenario's `configurations`. The robot starts
    /// in configuration 0; it transforms at `points[i]` when the configuration before it
    /// (configuration 0 before the first segment) differs from `configs[i]`.
    pub configs: Vec<usize>,
    /// Total length, metres.
    pub length: f64,
    /// The objective's value: the length (Length) or the travel time including
    /// transformations (Time).
    pub cost: f64,
}

impl ReferencePath {
    /// How many transformations the path makes.
    pub fn transformations(&self) -> usize {
        let mut prev = 0;
        let mut n = 0;
        for &c in &self.configs {
            if c != prev {
                n += 1;
                prev = c;
            }
        }
        n
    }
}

const NONE: u32 = u32::MAX;

/// An obstacle prepared for the queries: counter-clockwise, its box and its edge range.
struct Obs {
    aabb: Aabb,
    start: usize,
    end: usize,
}

/// The world prepared for fast clearance and visibility tests.
struct Env {
    bounds: Aabb,
    pts: Vec<Vec2>,
    edges: Vec<[Vec2; 2]>,
    obs: Vec<Obs>,
}

impl Env {
    fn new(world: &World) -> Env {
        let mut pts = Vec::new();
        let mut edges = Vec::new();
        let mut obs = Vec::new();
        for o in &world.obstacles {
            let mut p: Vec<Vec2> = Vec::with_capacity(o.points.len());
            for &q in &o.points {
                if p.last() != Some(&q) {
                    p.push(q);
                }
            }
            while p.len() > 1 && p.first() == p.last() {
                p.pop();
            }
            if p.is_empty() {
                continue;
            }
            if signed_area2(&p) < 0.0 {
                p.reverse();
            }
            let start = pts.len();
            for i in 0..p.len() {
                edges.push([p[i], p[(i + 1) % p.len()]]);
            }
            pts.extend_from_slice(&p);
            obs.push(Obs { aabb: Aabb::of_points(&p), start, end: pts.len() });
        }
        Env { bounds: world.bounds, pts, edges, obs }
    }

    /// Whether `p` is at least `thr` from every wall and obstacle.
    fn clear(&self, p: Vec2, thr: f64) -> bool {
        self.clear_of(p, thr, self.obs.iter())
    }

    /// Like [`Env::clear`], testing only the obstacles `ids`.
    fn clear_among(&self, p: Vec2, thr: f64, ids: &[u32]) -> bool {
        self.clear_of(p, thr, ids.iter().map(|&i| &self.obs[i as usize]))
    }

    /// Whether `p` is at least `thr` from every wall and from each of `obs`.
    fn clear_of<'a>(&'a self, p: Vec2, thr: f64, obs: impl Iterator<Item = &'a Obs>) -> bool {
        let wall = self.bounds.inner_distance(p);
        if wall.is_nan() || wall < thr {
            return false;
        }
        let t2 = thr * thr;
        for o in obs {
            if !o.aabb.inflated(thr).contains(p) {
                continue;
            }
            if point_in_polygon(p, &self.pts[o.start..o.end]) {
                return false;
            }
            for e in &self.edges[o.start..o.end] {
                if distance2_point_segment(p, e[0], e[1]) < t2 {
                    return false;
                }
            }
        }
        true
    }

    /// The obstacles whose box comes within `reach` of `p`.
    fn near(&self, p: Vec2, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        for (i, o) in self.obs.iter().enumerate() {
            if o.aabb.inflated(reach).contains(p) {
                out.push(i as u32);
            }
        }
    }

    /// Whether the segment `a`-`b` stays at least `thr` from every obstacle edge (the
    /// caller guarantees both ends are inside the shrunk bounds and outside obstacles).
    fn visible(&self, a: Vec2, b: Vec2, thr: f64) -> bool {
        let t2 = thr * thr;
        let sb = Aabb {
            min: Vec2::new(a.x.min(b.x) - thr, a.y.min(b.y) - thr),
            max: Vec2::new(a.x.max(b.x) + thr, a.y.max(b.y) + thr),
        };
        let d = b - a;
        let len = d.norm();
        let n = if len > 0.0 { d.perp() * (1.0 / len) } else { Vec2::default() };
        for o in &self.obs {
            if !o.aabb.overlaps(&sb) {
                continue;
            }
            let c = (o.aabb.min + o.aabb.max) * 0.5;
            let h = (o.aabb.max - o.aabb.min) * 0.5;
            if n.dot(c - a).abs() > thr + n.x.abs() * h.x + n.y.abs() * h.y {
                continue;
            }
            for e in &self.edges[o.start..o.end] {
                if e[0].x.max(e[1].x) < sb.min.x
                    || e[0].x.min(e[1].x) > sb.max.x
                    || e[0].y.max(e[1].y) < sb.min.y
                    || e[0].y.min(e[1].y) > sb.max.y
                {
                    continue;
                }
                if distance2_segment_segment(a, b, e[0], e[1]) < t2 {
                    return false;
                }
            }
        }
        true
    }
}

/// One polygonised arc: a convex obstacle vertex grown by the layer's radius.
#[derive(Clone)]
struct Arc {
    /// The obstacle vertex (the circle's centre).
    c: Vec2,
    /// Outward normal of the incoming edge (the arc's first normal).
    n_in: Vec2,
    /// The arc's middle normal.
    mid: Vec2,
    /// Normals with `dot(n, mid)` below this are far outside the arc.
    cos_lim: f64,
    /// How far (radians) a polygon tangent's normal may be from the circle tangent's.
    margin: f64,
    /// Number of pieces.
    k: usize,
    /// Index of piece 0 in `Graph::piece_node`.
    first: usize,
    /// Index of the first break in `Graph::breaks`: piece `j` spans the normals from
    /// `breaks[bfirst + j]` to `breaks[bfirst + j + 1]` (radians from `n_in`).
    bfirst: usize,
}

/// One configuration's layer.
#[derive(Clone)]
struct Layer {
    /// Index into the scenario's `configurations`.
    config: usize,
    /// Disc radius.
    r: f64,
    /// Cost per metre.
    weight: f64,
    /// Visibility threshold between corner nodes.
    thr: f64,
    /// The arcs.
    arcs: Vec<Arc>,
    /// The free nodes (start, goal, transformation candidates): global ids.
    free: Vec<u32>,
}

/// The layered graph: nodes of every layer, candidate edges (visibility not yet tested).
#[derive(Clone, Default)]
struct Graph {
    pos: Vec<Vec2>,
    layer: Vec<u16>,
    /// Corner nodes: unit directions to the previous and next boundary points.
    dp: Vec<Vec2>,
    dn: Vec<Vec2>,
    corner: Vec<bool>,
    /// Visibility threshold cap of a free node (its own clearance); infinite for others.
    cap: Vec<f64>,
    goal: Vec<bool>,
    group: Vec<u32>,
    group_off: Vec<u32>,
    group_nodes: Vec<u32>,
    piece_node: Vec<u32>,
    /// Per arc its `k + 1` piece break angles (see `Arc::bfirst`).
    breaks: Vec<f64>,
    cand: Vec<(u32, u32)>,
    /// Extra slack (metres) of the support test at a corner whose partner is a free node
    /// (a free point may lie up to `ε` inside the polygonised boundary).
    tol_free: f64,
    adj_off: Vec<u32>,
    adj: Vec<u32>,
}

impl Graph {
    fn add_node(&mut self, p: Vec2, layer: usize, corner: Option<(Vec2, Vec2)>, cap: f64) -> u32 {
        let id = self.pos.len() as u32;
        self.pos.push(p);
        self.layer.push(layer as u16);
        let (dp, dn) = corner.unwrap_or_default();
        self.dp.push(dp);
        self.dn.push(dn);
        self.corner.push(corner.is_some());
        self.cap.push(cap);
        self.goal.push(false);
        self.group.push(NONE);
        id
    }

    /// Whether the line from corner node `u` in direction `w` supports the obstacle at `u`.
    #[inline]
    fn supports(&self, u: usize, w: Vec2, slack: f64) -> bool {
        // the cross products are the partner's offsets from the boundary lines, metres:
        // allow round-off, a hair, and `slack`
        let tol = 1e-9 * (w.x.abs() + w.y.abs()) + 1e-9 + slack;
        let s1 = w.cross(self.dp[u]);
        let s2 = w.cross(self.dn[u]);
        !((s1 > tol && s2 < -tol) || (s1 < -tol && s2 > tol))
    }

    /// Records the candidate edge `u`-`v` if it supports the obstacle at each corner end.
    fn try_pair(&mut self, u: u32, v: u32) {
        if u == NONE || v == NONE || u == v {
            return;
        }
        let (pu, pv) = (self.pos[u as usize], self.pos[v as usize]);
        let w = pv - pu;
        let (cu, cv) = (self.corner[u as usize], self.corner[v as usize]);
        let slack = if cu && cv { 0.0 } else { self.tol_free };
        if cu && !self.supports(u as usize, w, slack) {
            return;
        }
        if cv && !self.supports(v as usize, -w, slack) {
            return;
        }
        self.cand.push((u, v));
    }

    fn build_adjacency(&mut self) {
        let n = self.pos.len();
        let mut deg = vec![0u32; n + 1];
        for &(u, v) in &self.cand {
            deg[u as usize] += 1;
            deg[v as usize] += 1;
        }
        let mut off = vec![0u32; n + 1];
        for i in 0..n {
            off[i + 1] = off[i] + deg[i];
        }
        let mut fill = off.clone();
        let mut adj = vec![0u32; off[n] as usize];
        for &(u, v) in &self.cand {
            adj[fill[u as usize] as usize] = v;
            fill[u as usize] += 1;
            adj[fill[v as usize] as usize] = u;
            fill[v as usize] += 1;
        }
        self.adj_off = off;
        self.adj = adj;
    }
}

/// The pieces of `arc` whose node may carry a supporting line with normal `n` (unit): those
/// whose normals come within the arc's margin of `n`, as an inclusive range.
#[inline]
fn pieces_for(arc: &Arc, breaks: &[f64], n: Vec2) -> Option<(usize, usize)> {
    if n.dot(arc.mid) < arc.cos_lim {
        return None;
    }
    let rel = arc.n_in.cross(n).atan2(arc.n_in.dot(n));
    let bs = &breaks[arc.bfirst..arc.bfirst + arc.k + 1];
    if rel + arc.margin < 0.0 || rel - arc.margin > bs[arc.k] {
        return None;
    }
    let inner = &bs[1..arc.k];
    let j0 = inner.partition_point(|&b| b <= rel - arc.margin);
    let j1 = inner.partition_point(|&b| b <= rel + arc.margin);
    Some((j0, j1))
}

#[inline]
fn rotate(u: Vec2, c: f64, s: f64) -> Vec2 {
    Vec2::new(u.x * c - u.y * s, u.x * s + u.y * c)
}

/// Candidate edges between the nodes of two arcs of one layer (their circles' common tangents).
fn arc_pair_candidates(g: &mut Graph, a: &Arc, b: &Arc, r: f64) {
    let d = b.c - a.c;
    let dist = d.norm();
    // A polygon's support distance exceeds the circle's by at most dR = r (1/cos(θ/2) - 1)
    // (+ ε), which turns a common tangent by at most about dR / dist (outer) or
    // 2 dR / (dist sin β) (inner, cos β = 2r / dist): well inside half a piece from
    // dist = 2.2 r on. Closer circles: try every piece pair.
    if dist < 2.2 * r {
        for i in 0..a.k {
            for j in 0..b.k {
                let (u, v) = (g.piece_node[a.first + i], g.piece_node[b.first + j]);
                g.try_pair(u, v);
            }
        }
        return;
    }
    let u = d * (1.0 / dist);
    let cb = 2.0 * r / dist;
    let sb = (1.0 - cb * cb).max(0.0).sqrt();
    let tangents = [
        (u.perp(), u.perp()),
        (-u.perp(), -u.perp()),
        (rotate(u, cb, sb), -rotate(u, cb, sb)),
        (rotate(u, cb, -sb), -rotate(u, cb, -sb)),
    ];
    for (na, nb) in tangents {
        if na.dot(a.mid) < a.cos_lim || nb.dot(b.mid) < b.cos_lim {
            continue;
        }
        let Some((a0, a1)) = pieces_for(a, &g.breaks, na) else {
            continue;
        };
        let Some((b0, b1)) = pieces_for(b, &g.breaks, nb) else {
            continue;
        };
        for i in a0..=a1 {
            for j in b0..=b1 {
                let (x, y) = (g.piece_node[a.first + i], g.piece_node[b.first + j]);
                g.try_pair(x, y);
            }
        }
    }
}

/// Candidate edges from the free node `f` (at `p`) to the nodes of `arc`.
fn point_arc_candidates(g: &mut Graph, f: u32, p: Vec2, a: &Arc, r: f64) {
    let d = p - a.c;
    let dist = d.norm();
    // as above: the tangent from a point turns by at most about dR / (dist sin γ)
    if dist < 1.5 * r {
        for i in 0..a.k {
            let v = g.piece_node[a.first + i];
            g.try_pair(f, v);
        }
        return;
    }
    let w = d * (1.0 / dist);
    let c = r / dist;
    let s = (1.0 - c * c).max(0.0).sqrt();
    for n in [rotate(w, c, s), rotate(w, c, -s)] {
        let Some((a0, a1)) = pieces_for(a, &g.breaks, n) else {
            continue;
        };
        for i in a0..=a1 {
            let v = g.piece_node[a.first + i];
            g.try_pair(f, v);
        }
    }
}

/// Smallest piece the refinement makes, radians (0.05 degrees: a circumscribed vertex then
/// lies at most `r * 1e-7` beyond the circle).
const THETA_MIN: f64 = 0.05 * std::f64::consts::PI / 180.0;

/// Makes the pieces of one arc.
struct ArcGen<'a> {
    c: Vec2,
    a0: f64,
    r: f64,
    eps: f64,
    layer: usize,
    /// Free points (start, goal, ...) near the arc: (normal angle from `a0`, distance).
    pins: &'a [(f64, f64)],
    /// The obstacles that can come near the arc's pieces.
    near: &'a [u32],
}

impl ArcGen<'_> {
    /// The piece from normal `lo` to `hi` (radians from the first normal): its
    /// circumscribed vertex when that is clear; else, when some of the true arc there is
    /// clear (a pinch: the vertex sticks out beyond the arc by `r (1/cos(θ/2) - 1)`), the
    /// two halves, down to [`THETA_MIN`]; else a dropped piece. Pushes the piece's node
    /// (or `NONE`) and its end break.
    ///
    /// A free point inside the piece's sliver (between the circle and the vertex) first
    /// splits the piece at its own normal: it is then on or outside the polygon (or less
    /// than `ε` inside), so its tangents to the polygon are clear.
    fn pieces(&self, g: &mut Graph, env: &Env, lo: f64, hi: f64) {
        let h = 0.5 * (hi - lo);
        let re = self.r + self.eps;
        let split = 1e-9 * (hi - lo);
        if let Some(&(a, _)) = self.pins.iter().find(|&&(a, d)| a > lo + split && a < hi - split && d < re / h.cos()) {
            self.pieces(g, env, lo, a);
            self.pieces(g, env, a, hi);
            return;
        }
        let pos = self.c + Vec2::from_angle(self.a0 + lo + h) * (re / h.cos());
        let thr = self.r + 0.5 * self.eps;
        if env.clear_among(pos, thr, self.near) {
            let (nl, nh) = (Vec2::from_angle(self.a0 + lo), Vec2::from_angle(self.a0 + hi));
            let id = g.add_node(pos, self.layer, Some((-nl.perp(), nh.perp())), f64::INFINITY);
            g.piece_node.push(id);
        } else if 2.0 * h > THETA_MIN
            && [lo, lo + h, hi]
                .iter()
                .any(|&b| env.clear_among(self.c + Vec2::from_angle(self.a0 + b) * re, thr, self.near))
        {
            self.pieces(g, env, lo, lo + h);
            self.pieces(g, env, lo + h, hi);
            return;
        } else {
            g.piece_node.push(NONE);
        }
        g.breaks.push(hi);
    }
}

/// The corner nodes and arcs of one layer.
fn build_corners(g: &mut Graph, env: &Env, layer: usize, r: f64, theta_max: f64, eps: f64, free: &[Vec2]) -> Vec<Arc> {
    let mut arcs = Vec::new();
    let mut pins: Vec<(f64, f64)> = Vec::new();
    let mut near: Vec<u32> = Vec::new();
    for o in &env.obs {
        let p = &env.pts[o.start..o.end];
        let m = p.len();
        for i in 0..m {
            let (prev, v, next) = (p[(i + m - 1) % m], p[i], p[(i + 1) % m]);
            let (ei, eo) = (v - prev, next - v);
            let (li, lo) = (ei.norm(), eo.norm());
            if li == 0.0 || lo == 0.0 || ei.cross(eo) <= 1e-12 * li * lo {
                continue; // reflex or straight: no arc
            }
            let n_in = Vec2::new(ei.y, -ei.x) * (1.0 / li);
            let n_out = Vec2::new(eo.y, -eo.x) * (1.0 / lo);
            let phi = n_in.cross(n_out).atan2(n_in.dot(n_out));
            if phi.is_nan() || phi <= 0.0 {
                continue;
            }
            let k0 = (phi / theta_max).ceil().max(1.0) as usize;
            let theta = phi / k0 as f64;
            pins.clear();
            let reach = (r + eps) / (0.5 * theta).cos();
            for &f in free {
                let d = f - v;
                if d.norm2() < reach * reach {
                    let a = n_in.cross(d).atan2(n_in.dot(d));
                    if a > 0.0 && a < phi {
                        pins.push((a, d.norm()));
                    }
                }
            }
            env.near(v, reach + r + eps, &mut near);
            let arc0 = ArcGen { c: v, a0: n_in.angle(), r, eps, layer, pins: &pins, near: &near };
            let first = g.piece_node.len();
            let bfirst = g.breaks.len();
            g.breaks.push(0.0);
            for j in 0..k0 {
                arc0.pieces(g, env, j as f64 * theta, (j + 1) as f64 * theta);
            }
            if g.piece_node[first..].iter().all(|&x| x == NONE) {
                g.piece_node.truncate(first);
                g.breaks.truncate(bfirst);
                continue;
            }
            let mid = Vec2::from_angle(arc0.a0 + 0.5 * phi);
            let margin = 0.5 * theta;
            let lim = 0.5 * phi + margin;
            let cos_lim = if lim >= std::f64::consts::PI { -2.0 } else { lim.cos() };
            arcs.push(Arc { c: v, n_in, mid, cos_lim, margin, k: g.piece_node.len() - first, first, bfirst });
        }
    }
    // consecutive pieces of one arc, and tangents between arcs
    for a in &arcs {
        for j in 0..a.k.saturating_sub(1) {
            let (u, v) = (g.piece_node[a.first + j], g.piece_node[a.first + j + 1]);
            g.try_pair(u, v);
        }
    }
    for i in 0..arcs.len() {
        for j in (i + 1)..arcs.len() {
            arc_pair_candidates(g, &arcs[i], &arcs[j], r);
        }
    }
    arcs
}

/// Points every `spacing` along the straight offset edges of radius `r` (clear for `r`).
fn edge_samples(env: &Env, r: f64, eps: f64, spacing: f64, out: &mut Vec<Vec2>) {
    for e in &env.edges {
        let d = e[1] - e[0];
        let len = d.norm();
        if len == 0.0 {
            continue;
        }
        let n = Vec2::new(d.y, -d.x) * (1.0 / len);
        let (a, b) = (e[0] + n * (r + eps), e[1] + n * (r + eps));
        let m = (len / spacing).ceil().max(1.0) as usize;
        for i in 0..=m {
            let p = a + (b - a) * (i as f64 / m as f64);
            if env.clear(p, r + 0.5 * eps) {
                out.push(p);
            }
        }
    }
}

/// A free point waiting to become a node.
#[derive(Clone, Copy)]
struct Pending {
    p: Vec2,
    group: u32,
    cap: f64,
    goal: bool,
}

/// Everything the search needs.
struct Problem {
    env: std::sync::Arc<Env>,
    g: Graph,
    layers: Vec<Layer>,
    start_node: u32,
    tcost: f64,
    hw: f64,
    tiny: f64,
}

fn build(scenario: &Scenario, opts: &ReferenceOptions) -> Option<Problem> {
    let world = &scenario.world;
    let allowed = scenario.allowed();
    if allowed.is_empty() || allowed.len() != scenario.configurations.len() {
        return None;
    }
    let env = Env::new(world);
    let b = world.bounds;
    let scale = b.min.x.abs().max(b.min.y.abs()).max(b.max.x.abs()).max(b.max.y.abs()).max(1.0);
    let eps = 1e-6 + 1e-9 * scale;
    let tiny = 1e-12 * scale;
    let theta_max = if opts.arc_step_deg.is_finite() { opts.arc_step_deg.clamp(0.5, 60.0) } else { 10.0 }.to_radians();
    let time = opts.objective == Objective::Time;
    let speed = |i: usize| if time { allowed[i].speed } else { 1.0 };
    let radius = |i: usize| allowed[i].half_width;
    let dominated = |i: usize| {
        (0..allowed.len()).any(|j| {
            j != i
                && radius(j) <= radius(i)
                && speed(j) >= speed(i)
                && (radius(j) < radius(i) || speed(j) > speed(i) || j < i)
        })
    };
    // Length: the narrowest layer alone (see the module documentation; the start, clear
    // for the initial configuration, is clear for it). Time: every undominated layer, the
    // initial one first.
    let kept: Vec<usize> = if time {
        (0..allowed.len()).filter(|&i| i == 0 || !dominated(i)).collect()
    } else {
        let narrowest = (0..allowed.len()).min_by(|&a, &b| radius(a).total_cmp(&radius(b)).then(a.cmp(&b))).unwrap();
        vec![narrowest]
    };

    let start_clear = world.clearance(scenario.start);
    let goal_clear = world.clearance(scenario.goal);
    if start_clear < radius(0) || !kept.iter().any(|&i| goal_clear >= radius(i)) {
        return None;
    }

    let mut g = Graph { tol_free: 2.0 * eps, ..Graph::default() };
    let mut layers: Vec<Layer> = kept
        .iter()
        .map(|&ci| Layer {
            config: ci,
            r: radius(ci),
            weight: 1.0 / speed(ci),
            thr: radius(ci) + 0.25 * eps,
            arcs: Vec::new(),
            free: Vec::new(),
        })
        .collect();

    // free points per layer, made nodes once every layer's corners exist: the start (one
    // group over every layer it is clear for), the goal, the transformation candidates
    let mut pending: Vec<Vec<Pending>> = vec![Vec::new(); layers.len()];
    let mut n_groups = 1u32;
    for (li, layer) in layers.iter().enumerate() {
        if start_clear >= layer.r {
            pending[li].push(Pending { p: scenario.start, group: 0, cap: start_clear, goal: false });
        }
        if goal_clear >= layer.r {
            pending[li].push(Pending { p: scenario.goal, group: NONE, cap: goal_clear, goal: true });
        }
    }
    if !matches!(pending[0].first(), Some(f) if f.group == 0) {
        return None;
    }
    // widest first: a layer's transformation candidates are free points of the narrower ones
    let mut order: Vec<usize> = (0..layers.len()).collect();
    order.sort_by(|&a, &b| layers[b].r.total_cmp(&layers[a].r).then(a.cmp(&b)));
    let mut samples = Vec::new();
    for &w in &order {
        let r = layers[w].r;
        let pins: Vec<Vec2> = pending[w].iter().map(|f| f.p).collect();
        let first_node = g.pos.len();
        layers[w].arcs = build_corners(&mut g, &env, w, r, theta_max, eps, &pins);
        if !time {
            continue;
        }
        let narrower: Vec<usize> = (0..layers.len()).filter(|&n| layers[n].r < r).collect();
        if narrower.is_empty() {
            continue;
        }
        samples.clear();
        samples.extend_from_slice(&g.pos[first_node..]);
        if opts.transfer_spacing > 0.0 && opts.transfer_spacing.is_finite() {
            edge_samples(&env, r, eps, opts.transfer_spacing.max(0.01), &mut samples);
        }
        for &p in &samples {
            for &li in std::iter::once(&w).chain(narrower.iter()) {
                pending[li].push(Pending { p, group: n_groups, cap: f64::INFINITY, goal: false });
            }
            n_groups += 1;
        }
    }
    let start_node = finish_graph(&mut g, &mut layers, &pending, n_groups);
    let hw = layers.iter().map(|l| l.weight).fold(f64::INFINITY, f64::min);
    let tcost = if time { opts.transform_time.max(0.0) } else { 1e-9 };
    Some(Problem { env: std::sync::Arc::new(env), g, layers, start_node, tcost, hw, tiny })
}

/// Makes the free points nodes (grouped: one group per point over the layers it is a node
/// in), adds their candidate edges to the corner nodes and builds the adjacency; the start
/// node of the initial layer.
fn finish_graph(g: &mut Graph, layers: &mut [Layer], pending: &[Vec<Pending>], n_groups: u32) -> u32 {
    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); n_groups as usize];
    let mut start_node = NONE;
    for (li, list) in pending.iter().enumerate() {
        for f in list {
            let id = g.add_node(f.p, li, None, f.cap);
            g.goal[id as usize] = f.goal;
            layers[li].free.push(id);
            if f.group != NONE {
                g.group[id as usize] = f.group;
                groups[f.group as usize].push(id);
                if f.group == 0 && li == 0 {
                    start_node = id;
                }
            }
        }
    }
    g.group_off.push(0);
    for grp in &groups {
        g.group_nodes.extend_from_slice(grp);
        g.group_off.push(g.group_nodes.len() as u32);
    }
    // free-to-corner candidates
    for layer in layers.iter() {
        for &f in &layer.free {
            let p = g.pos[f as usize];
            for a in &layer.arcs {
                point_arc_candidates(g, f, p, a, layer.r);
            }
        }
    }
    g.build_adjacency();
    start_node
}

/// A* over the layered graph; the node chain from the start to a goal node.
fn search(pb: &Problem, goal: Vec2) -> Option<Vec<u32>> {
    let g = &pb.g;
    let mut search = BestFirst::with_parents(g.pos.len());
    let h = |v: u32| g.pos[v as usize].dist(goal) * pb.hw;
    search.push(pb.start_node, 0.0, h(pb.start_node));
    let found = search.run(
        h,
        |u, du, e| {
            let u = u as usize;
            let layer = &pb.layers[g.layer[u] as usize];
            let pu = g.pos[u];
            // an edge in the layer, checked (the costly test) only when it would improve its end
            let mut relax = |v: u32| {
                let pv = g.pos[v as usize];
                let c = du + pu.dist(pv) * layer.weight;
                if e.improves(v, c) {
                    let thr = layer.thr.min(g.cap[u]).min(g.cap[v as usize]) - pb.tiny;
                    if pb.env.visible(pu, pv, thr) {
                        e.set(v, c);
                    }
                }
            };
            for &v in &g.adj[g.adj_off[u] as usize..g.adj_off[u + 1] as usize] {
                relax(v);
            }
            if !g.corner[u] {
                for &v in &layer.free {
                    if v as usize != u {
                        relax(v);
                    }
                }
                let gi = g.group[u];
                if gi != NONE {
                    let gi = gi as usize;
                    for &v in &g.group_nodes[g.group_off[gi] as usize..g.group_off[gi + 1] as usize] {
                        if v as usize != u {
                            e.relax(v, du + pb.tcost);
                        }
                    }
                }
            }
        },
        |u| g.goal[u as usize],
    )?;
    Some(search.path(found))
}

/// Length objective: the path (found for the narrowest configuration) is travelled in the
/// initial configuration as far as it fits, then in the widest configuration that fits all
/// the rest. The change is at a vertex that ends a segment clear for the initial one (or at
/// the start), so clear for both.
fn relabel(env: &Env, allowed: &[&crate::world::robot::Configuration], points: &[Vec2], configs: &mut [usize]) {
    let fits = |i: usize, r: f64| {
        let (a, b) = (points[i], points[i + 1]);
        env.bounds.inner_distance(a) >= r && env.bounds.inner_distance(b) >= r && env.visible(a, b, r)
    };
    let r0 = allowed[0].half_width;
    let prefix = (0..configs.len()).take_while(|&i| fits(i, r0)).count();
    let mut rest = configs.get(prefix).copied().unwrap_or(0);
    for (c, conf) in allowed.iter().enumerate() {
        let better =
            conf.half_width > allowed[rest].half_width || (conf.half_width == allowed[rest].half_width && c < rest);
        if better && (prefix..configs.len()).all(|i| fits(i, conf.half_width)) {
            rest = c;
        }
    }
    for (i, c) in configs.iter_mut().enumerate() {
        *c = if i < prefix { 0 } else { rest };
    }
}

/// The optimal path of `scenario` over its allowed configurations (see the module
/// documentation), or `None` when no allowed configuration sequence reaches the goal.
pub fn shortest_path(scenario: &Scenario, opts: &ReferenceOptions) -> Option<ReferencePath> {
    if scenario.start == scenario.goal {
        return standing_path(scenario);
    }
    let pb = build(scenario, opts)?;
    let chain = search(&pb, scenario.goal)?;
    Some(path_of(scenario, opts, &pb, &chain))
}

/// The path of a scenario whose goal is its start: the start alone, when clear.
fn standing_path(scenario: &Scenario) -> Option<ReferencePath> {
    let clear = scenario.allowed().first().is_some_and(|c| scenario.world.clearance(scenario.start) >= c.half_width);
    clear.then(|| ReferencePath { points: vec![scenario.start], configs: Vec::new(), length: 0.0, cost: 0.0 })
}

/// The path along the node chain the search found.
fn path_of(scenario: &Scenario, opts: &ReferenceOptions, pb: &Problem, chain: &[u32]) -> ReferencePath {
    let allowed = scenario.allowed();
    let g = &pb.g;
    let mut points = vec![scenario.start];
    let mut configs = Vec::new();
    for w in chain.windows(2) {
        let (a, b) = (w[0] as usize, w[1] as usize);
        if g.layer[a] != g.layer[b] {
            continue; // a transformation: the next segment's configuration differs
        }
        let p = g.pos[b];
        if p != *points.last().unwrap() {
            points.push(p);
            configs.push(pb.layers[g.layer[b] as usize].config);
        }
    }
    *points.last_mut().unwrap() = scenario.goal;
    if opts.objective == Objective::Length {
        relabel(&pb.env, &allowed, &points, &mut configs);
    }
    let mut length = 0.0;
    let mut time = 0.0;
    for (i, &c) in configs.iter().enumerate() {
        let l = points[i].dist(points[i + 1]);
        length += l;
        time += l / allowed[c].speed;
    }
    let mut path = ReferencePath { points, configs, length, cost: length };
    if opts.objective == Objective::Time {
        path.cost = time + path.transformations() as f64 * opts.transform_time.max(0.0);
    }
    path
}

/// The reference planner's graph of one world for the Length objective, built once and
/// queried with many starts and goals (the queries of a map): the corner nodes and their
/// candidate edges, which do not depend on the start and goal.
///
/// A query gives the same path as [`shortest_path`] on its scenario, node for node: the
/// start and goal are added as in [`shortest_path`]'s own graph, with the same node ids and
/// the same order of edges. A start or goal so close to an obstacle vertex that it would
/// change that vertex's arc (less than `(r + ε) / cos(θ/2)` from it, a few per cent more
/// than the narrowest configuration's half-width), a scenario of another world or
/// configuration list, and the Time objective are planned by [`shortest_path`] itself.
pub struct PreparedReference {
    opts: ReferenceOptions,
    configurations: Vec<String>,
    bounds: Aabb,
    obstacles: usize,
    env: std::sync::Arc<Env>,
    g: Graph,
    layer: Layer,
    /// A start or goal at least this clear of every obstacle changes no arc.
    reach: f64,
    tiny: f64,
}

impl std::fmt::Debug for PreparedReference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedReference")
            .field("configurations", &self.configurations)
            .field("obstacles", &self.obstacles)
            .field("nodes", &self.g.pos.len())
            .field("candidate_edges", &self.g.cand.len())
            .finish()
    }
}

impl PreparedReference {
    /// The graph of `scenario`'s world and allowed configurations (its start and goal are
    /// not used); `None` for the Time objective or when no configuration is allowed.
    pub fn new(scenario: &Scenario, opts: &ReferenceOptions) -> Option<PreparedReference> {
        let allowed = scenario.allowed();
        if opts.objective != Objective::Length || allowed.is_empty() || allowed.len() != scenario.configurations.len() {
            return None;
        }
        let world = &scenario.world;
        let env = Env::new(world);
        let b = world.bounds;
        let scale = b.min.x.abs().max(b.min.y.abs()).max(b.max.x.abs()).max(b.max.y.abs()).max(1.0);
        let eps = 1e-6 + 1e-9 * scale;
        let theta_max =
            if opts.arc_step_deg.is_finite() { opts.arc_step_deg.clamp(0.5, 60.0) } else { 10.0 }.to_radians();
        // as `build` does for Length: the narrowest layer alone
        let narrowest = (0..allowed.len())
            .min_by(|&a, &c| allowed[a].half_width.total_cmp(&allowed[c].half_width).then(a.cmp(&c)))
            .unwrap_or(0);
        let r = allowed[narrowest].half_width;
        let mut g = Graph { tol_free: 2.0 * eps, ..Graph::default() };
        let arcs = build_corners(&mut g, &env, 0, r, theta_max, eps, &[]);
        let layer = Layer { config: narrowest, r, weight: 1.0, thr: r + 0.25 * eps, arcs, free: Vec::new() };
        let reach = (r + eps) / (0.5 * theta_max).cos() * (1.0 + 1e-9) + 1e-9 * scale;
        Some(PreparedReference {
            opts: opts.clone(),
            configurations: scenario.configurations.clone(),
            bounds: b,
            obstacles: world.obstacles.len(),
            env: std::sync::Arc::new(env),
            g,
            layer,
            reach,
            tiny: 1e-12 * scale,
        })
    }

    /// The options it was built with.
    pub fn options(&self) -> &ReferenceOptions {
        &self.opts
    }

    /// The optimal path of `scenario`, a scenario on the world this graph was built for
    /// (see the type's documentation).
    pub fn shortest_path(&self, scenario: &Scenario) -> Option<ReferencePath> {
        let world = &scenario.world;
        if scenario.start == scenario.goal {
            return standing_path(scenario);
        }
        let same = scenario.configurations == self.configurations
            && world.bounds == self.bounds
            && world.obstacles.len() == self.obstacles;
        let allowed = scenario.allowed();
        if !same || allowed.len() != self.configurations.len() {
            return shortest_path(scenario, &self.opts);
        }
        let (start_clear, goal_clear) = (world.clearance(scenario.start), world.clearance(scenario.goal));
        if start_clear < allowed[0].half_width || goal_clear < self.layer.r {
            return None;
        }
        if start_clear < self.reach || goal_clear < self.reach {
            return shortest_path(scenario, &self.opts);
        }
        let pending = vec![vec![
            Pending { p: scenario.start, group: 0, cap: start_clear, goal: false },
            Pending { p: scenario.goal, group: NONE, cap: goal_clear, goal: true },
        ]];
        let mut g = self.g.clone();
        let mut layers = vec![self.layer.clone()];
        let start_node = finish_graph(&mut g, &mut layers, &pending, 1);
        let pb = Problem { env: self.env.clone(), g, layers, start_node, tcost: 1e-9, hw: 1.0, tiny: self.tiny };
        let chain = search(&pb, scenario.goal)?;
        Some(path_of(scenario, &self.opts, &pb, &chain))
    }

    /// The reference planner's run record on `scenario`, as [`plan_reference`] makes it with
    /// the options this graph was built with.
    pub fn plan(&self, scenario: &Scenario) -> RunRecord {
        record_of(scenario, &self.opts, self.shortest_path(scenario))
    }
}

/// The shortest path length over the scenario's allowed configurations (default options),
/// or `None` when the goal cannot be reached.
pub fn optimal_length(scenario: &Scenario) -> Option<f64> {
    shortest_path(scenario, &ReferenceOptions::default()).map(|p| p.length)
}

/// The reference planner's run record (planner `reference`; it draws nothing at random, so
/// the record's seed is 0): the optimal path cut into steps, or outcome `unreachable` with
/// the start as the only step.
pub fn plan_reference(scenario: &Scenario, opts: &ReferenceOptions) -> RunRecord {
    record_of(scenario, opts, shortest_path(scenario, opts))
}

/// The run record of `path` (the optimal path of `scenario`, `None`: unreachable).
fn record_of(scenario: &Scenario, opts: &ReferenceOptions, path: Option<ReferencePath>) -> RunRecord {
    let names = &scenario.configurations;
    let first = names.first().cloned().unwrap_or_default();
    let step = |t: f64, p: Vec2, c: &str| Step {
        t,
        x: p.x,
        y: p.y,
        heading: scenario.start_heading,
        configuration: c.to_string(),
    };
    let Some(path) = path else {
        let steps = vec![step(0.0, scenario.start, &first)];
        return RunRecord::from_steps(
            &scenario.name,
            "reference",
            names.clone(),
            0,
            Outcome::Unreachable,
            steps,
            Vec::new(),
        );
    };
    let allowed = scenario.allowed();
    let max_step = if opts.max_step.is_finite() && opts.max_step > 0.0 { opts.max_step.min(0.5) } else { 0.45 };
    let ttime = if opts.objective == Objective::Time { opts.transform_time.max(0.0) } else { 0.0 };
    let mut steps = vec![step(0.0, scenario.start, &first)];
    let mut t = 0.0;
    let mut cur = 0usize;
    let limit = opts.max_steps.unwrap_or(usize::MAX).max(1);
    let mut outcome = Outcome::Reached;
    'legs: for (i, &c) in path.configs.iter().enumerate() {
        let (a, b) = (path.points[i], path.points[i + 1]);
        if c != cur {
            t += ttime;
            steps.push(step(t, a, &names[c]));
            cur = c;
        }
        let len = a.dist(b);
        let n = (len / max_step).ceil().max(1.0) as usize;
        let dt = len / n as f64 / allowed[c].speed;
        for k in 1..=n {
            if steps.len() > limit {
                outcome = Outcome::Timeout;
                break 'legs;
            }
            let p = if k == n { b } else { a + (b - a) * (k as f64 / n as f64) };
            t += dt;
            steps.push(step(t, p, &names[c]));
        }
    }
    // headings: the one the robot arrived with, as in the planners' records (it turns in
    // place to the next movement's direction, then drives)
    for i in 1..steps.len() {
        let d = steps[i].pos() - steps[i - 1].pos();
        steps[i].heading = if d.norm2() > 0.0 { d.angle() } else { steps[i - 1].heading };
    }
    RunRecord::from_steps(&scenario.name, "reference", names.clone(), 0, outcome, steps, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc_of(g: &mut Graph, env: &Env, r: f64) -> Vec<Arc> {
        build_corners(g, env, 0, r, 10f64.to_radians(), 1e-6, &[])
    }

    #[test]
    fn circumscribed_nodes_are_outside_the_grown_square() {
        let world = World::new(
            Aabb { min: Vec2::new(-10.0, -10.0), max: Vec2::new(10.0, 10.0) },
            vec![crate::world::Obstacle::new(vec![
                Vec2::new(-1.0, -1.0),
                Vec2::new(-1.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, -1.0),
            ])],
        );
        let env = Env::new(&world);
        let mut g = Graph::default();
        let arcs = arc_of(&mut g, &env, 0.5);
        assert_eq!(arcs.len(), 4);
        // 90 degrees in 10-degree pieces
        assert!(arcs.iter().all(|a| a.k == 9));
        assert_eq!(g.pos.len(), 36);
        for &p in &g.pos {
            let c = world.clearance(p);
            assert!(c > 0.5 && c < 0.5 / 5f64.to_radians().cos() + 1e-5, "clearance {c}");
        }
        // every candidate edge keeps the clearance
        for &(u, v) in &g.cand {
            let (a, b) = (g.pos[u as usize], g.pos[v as usize]);
            if env.visible(a, b, 0.5) {
                assert!(world.segment_clearance(a, b) >= 0.5);
            }
        }
    }

    #[test]
    fn support_test() {
        let mut g = Graph::default();
        // a corner at the origin of an obstacle lying below-left: boundary comes from
        // (0,-1) direction and leaves towards (-1,0)
        let u = g.add_node(Vec2::new(0.0, 0.0), 0, Some((Vec2::new(0.0, -1.0), Vec2::new(-1.0, 0.0))), f64::INFINITY)
            as usize;
        assert!(g.supports(u, Vec2::new(1.0, -1.0), 0.0));
        assert!(g.supports(u, Vec2::new(-1.0, 1.0), 0.0));
        assert!(!g.supports(u, Vec2::new(1.0, 1.0), 0.0));
        assert!(!g.supports(u, Vec2::new(-1.0, -1.0), 0.0));
        assert!(g.supports(u, Vec2::new(0.0, 1.0), 0.0));
    }
}
