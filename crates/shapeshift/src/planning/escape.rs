//! Local minima: the robot's memory of what it sensed, trap detection, and the GA escape.
//!
//! The paper (section 2.3) says only that an adaptive GA gets the robot out of local
//! minima. Our reading (docs/paper-notes.md): detect lack of progress, oscillation or a
//! vanishing step; then let the GA choose a few via-points among what the robot has sensed; follow
//! them with the field; resume. A chromosome is `via_points` points, each an offset of up to
//! `radius` metres from the robot. The fitness (maximised) is minus the sum of
//! - the distance from the last via-point to the target, plus `blocked_penalty` when the
//!   remembered obstacles block the straight way from there (still in the basin);
//! - `length_weight` times the length of the escape path;
//! - `visit_weight` times how often the robot has been near the via-points (it remembers
//!   where it has been, so it does not fall back into the same trap);
//! - `collision_penalty` (plus the depth) for every escape segment that comes closer to a
//!   remembered obstacle than the narrowest allowed configuration's half-width.

use crate::geometry::search::BestFirst;
use crate::geometry::{Aabb, SweptSegment, Vec2};
use crate::planning::aga::{self, GaParams, GaResult};
use crate::world::World;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Trap detection and escape coefficients (the `[planner.escape]` table).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EscapeParams {
    /// Escape from local minima at all (`--no-escape` turns it off). Default true.
    pub enabled: bool,
    /// Steps over which progress and oscillation are judged. Default 40.
    pub window: usize,
    /// Trapped when the best distance to the target improved less than this over the
    /// window, metres. Default 0.5.
    pub progress: f64,
    /// Trapped when every pose of the window lies within this radius of their mean, metres. Default 0.6.
    pub oscillation_radius: f64,
    /// Via-points per escape, each an offset of up to `radius` from the one before. Default 3.
    pub via_points: usize,
    /// How far a via-point may be from the one before (the first from the robot), metres. Default 6.0.
    pub radius: f64,
    /// Remembered obstacles farther than this from the robot are ignored by the fitness, metres. Default 40.0.
    pub memory_radius: f64,
    /// Fitness penalty when the way from the last via-point to the target is blocked, metres. Default 12.0.
    pub blocked_penalty: f64,
    /// Fitness weight of the escape path's length. Default 0.3.
    pub length_weight: f64,
    /// Fitness weight of each remembered visit in a via-point's cell, metres per visit. Default 0.3.
    pub visit_weight: f64,
    /// Fitness penalty per colliding escape segment, metres. Default 1000.0.
    pub collision_penalty: f64,
    /// Cells a side of the grid on which the cost-to-go over what was sensed is computed. Default 160.
    pub field_cells: usize,
    /// Side of the square cells in which visits are counted, metres. Default 1.0.
    pub visit_cell: f64,
    /// Escapes allowed in one run before the run is declared stuck. Default 30.
    pub max_escapes: usize,
    /// After the via-points, the robot keeps to the cost-to-go over what it has sensed (and
    /// does not fall back into the trap) until it is this much nearer the target than where
    /// it was trapped, metres. Default 1.0.
    pub leave_margin: f64,
    /// While so guided, the aim is this far down the cost-to-go, metres. Default 2.0.
    pub guide_ahead: f64,
    /// While so guided, the cost-to-go is rebuilt from memory every this many steps. Default 25.
    pub guide_rebuild: usize,
    /// Steps allowed to reach one via-point before the escape is abandoned. Default 120.
    pub follow_steps: usize,
    /// The genetic algorithm (`[planner.escape.ga]`); `mode` is what `--ga` sets.
    pub ga: GaParams,
}

impl Default for EscapeParams {
    fn default() -> Self {
        EscapeParams {
            enabled: true,
            window: 40,
            progress: 0.5,
            oscillation_radius: 0.6,
            via_points: 3,
            radius: 6.0,
            memory_radius: 40.0,
            blocked_penalty: 12.0,
            length_weight: 0.3,
            visit_weight: 0.3,
            collision_penalty: 1000.0,
            field_cells: 160,
            visit_cell: 1.0,
            max_escapes: 30,
            leave_margin: 1.0,
            guide_ahead: 2.0,
            guide_rebuild: 25,
            follow_steps: 120,
            ga: GaParams::default(),
        }
    }
}

impl EscapeParams {
    /// Problems with the values, one message each.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        crate::validate::require_positive(
            &mut out,
            "planner.escape.",
            &[
                ("progress", self.progress),
                ("oscillation_radius", self.oscillation_radius),
                ("radius", self.radius),
                ("memory_radius", self.memory_radius),
                ("visit_cell", self.visit_cell),
                ("guide_ahead", self.guide_ahead),
            ],
        );
        crate::validate::require_non_negative(
            &mut out,
            "planner.escape.",
            &[
                ("blocked_penalty", self.blocked_penalty),
                ("length_weight", self.length_weight),
                ("visit_weight", self.visit_weight),
                ("collision_penalty", self.collision_penalty),
                ("leave_margin", self.leave_margin),
            ],
        );
        if self.window < 2 {
            out.push("planner.escape.window must be at least 2".into());
        }
        if self.via_points == 0 || self.via_points > 8 {
            out.push(format!("planner.escape.via_points must be 1 to 8, got {}", self.via_points));
        }
        if self.field_cells < 8 || self.field_cells > 2000 {
            out.push(format!("planner.escape.field_cells must be 8 to 2000, got {}", self.field_cells));
        }
        if self.follow_steps == 0 || self.guide_rebuild == 0 {
            out.push("planner.escape.follow_steps and guide_rebuild must be at least 1".into());
        }
        let g = &self.ga;
        if g.population < 2 || g.population > 10_000 || g.max_generations > 100_000 {
            out.push("planner.escape.ga: population must be 2 to 10000 and max_generations at most 100000".into());
        }
        for (k, v) in [
            ("pc1", g.pc1),
            ("pc2", g.pc2),
            ("pm1", g.pm1),
            ("pm2", g.pm2),
            ("simple_pc", g.simple_pc),
            ("simple_pm", g.simple_pm),
        ] {
            if !(0.0..=1.0).contains(&v) {
                out.push(format!("planner.escape.ga.{k} must be a probability in [0, 1], got {v}"));
            }
        }
        out
    }
}

/// What the robot remembers: every obstacle edge it has seen (the hull of the seen parts
/// of each edge) and how often it has been in each cell.
#[derive(Clone, Debug, Default)]
pub struct Memory {
    /// key -> (parameter interval seen along the full edge)
    edges: BTreeMap<u64, (f64, f64)>,
    visits: BTreeMap<(i64, i64), u32>,
    cell: f64,
    /// Gaps found too narrow for every allowed configuration, as segments that close them.
    closed: Vec<(Vec2, Vec2)>,
}

fn full_edge(world: &World, key: u64) -> Option<(Vec2, Vec2)> {
    let (id, k) = ((key >> 32) as usize, (key & 0xffff_ffff) as usize);
    if id < world.obstacles.len() {
        let pts = &world.obstacles[id].points;
        Some((pts[k], pts[(k + 1) % pts.len()]))
    } else {
        world.walls().get(id - world.obstacles.len()).copied()
    }
}

fn param_on(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let d = b - a;
    let l2 = d.norm2();
    if l2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    }
}

impl Memory {
    /// An empty memory counting visits in cells of `cell` metres.
    pub fn new(cell: f64) -> Self {
        Memory { edges: BTreeMap::new(), visits: BTreeMap::new(), cell, closed: Vec::new() }
    }

    /// Adds what was seen: clipped parts of edges, by key (see `Planner::seen_edges`).
    pub fn observe(&mut self, world: &World, seen: impl Iterator<Item = (u64, Vec2, Vec2)>) {
        self.observe_into(world, seen, None);
    }

    /// [`Memory::observe`], appending to `new` the parts of edges not remembered before.
    pub fn observe_new(
        &mut self,
        world: &World,
        seen: impl Iterator<Item = (u64, Vec2, Vec2)>,
        new: &mut Vec<(Vec2, Vec2)>,
    ) {
        self.observe_into(world, seen, Some(new));
    }

    fn observe_into(
        &mut self,
        world: &World,
        seen: impl Iterator<Item = (u64, Vec2, Vec2)>,
        mut new: Option<&mut Vec<(Vec2, Vec2)>>,
    ) {
        const GROWN: f64 = 1e-9;
        for (key, ca, cb) in seen {
            let Some((a, b)) = full_edge(world, key) else { continue };
            let (t0, t1) = {
                let (x, y) = (param_on(a, b, ca), param_on(a, b, cb));
                (x.min(y), x.max(y))
            };
            let at = |t: f64| a + (b - a) * t;
            match self.edges.get_mut(&key) {
                Some(e) => {
                    if let Some(out) = new.as_deref_mut() {
                        if t0 < e.0 - GROWN {
                            out.push((at(t0), at(e.0)));
                        }
                        if t1 > e.1 + GROWN {
                            out.push((at(e.1), at(t1)));
                        }
                    }
                    e.0 = e.0.min(t0);
                    e.1 = e.1.max(t1);
                }
                None => {
                    if let Some(out) = new.as_deref_mut() {
                        out.push((at(t0), at(t1)));
                    }
                    self.edges.insert(key, (t0, t1));
                }
            }
        }
    }

    /// Remembers the gap `p`-`q` as closed (no allowed configuration fits it), unless it
    /// is already; returns whether it is new.
    pub fn close_gap(&mut self, p: Vec2, q: Vec2) -> bool {
        const SAME: f64 = 0.05;
        let known = self
            .closed
            .iter()
            .any(|&(a, b)| (a.dist(p) < SAME && b.dist(q) < SAME) || (a.dist(q) < SAME && b.dist(p) < SAME));
        if !known {
            self.closed.push((p, q));
        }
        !known
    }

    fn cell_of(&self, p: Vec2) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    /// Counts a visit at `p`.
    pub fn visit(&mut self, p: Vec2, times: u32) {
        let c = self.cell_of(p);
        *self.visits.entry(c).or_insert(0) += times;
    }

    /// Visits counted in the cell of `p`.
    pub fn visits_near(&self, p: Vec2) -> u32 {
        self.visits.get(&self.cell_of(p)).copied().unwrap_or(0)
    }

    /// The remembered segments within `r` (by box) of `c`, appended to `out`.
    pub fn segments_near(&self, world: &World, c: Vec2, r: f64, out: &mut Vec<(Vec2, Vec2)>) {
        for (&key, &(t0, t1)) in &self.edges {
            let Some((a, b)) = full_edge(world, key) else { continue };
            let (p, q) = (a + (b - a) * t0, a + (b - a) * t1);
            let (lo_x, hi_x) = (p.x.min(q.x), p.x.max(q.x));
            let (lo_y, hi_y) = (p.y.min(q.y), p.y.max(q.y));
            if lo_x <= c.x + r && hi_x >= c.x - r && lo_y <= c.y + r && hi_y >= c.y - r {
                out.push((p, q));
            }
        }
        out.extend(self.closed.iter().copied());
    }

    /// Number of remembered edges.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether nothing has been seen yet.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }
}

/// Distance to the target over a grid, going round the remembered obstacles and treating
/// unknown space as free (an optimistic cost-to-go on what the robot has sensed).
#[derive(Clone, Debug, Default)]
pub struct DistanceField {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    dist: Vec<f64>,
}

impl DistanceField {
    /// Builds the field over the bounds (at most `max_cells` cells a side) from `goal`,
    /// with cells nearer than `clearance` to a segment blocked.
    pub fn build(world: &World, segments: &[(Vec2, Vec2)], goal: Vec2, clearance: f64, max_cells: usize) -> Self {
        Self::build_with_trail(world, segments, goal, clearance, max_cells, &[])
    }

    /// [`DistanceField::build`], with the cells the polyline `trail` passes through kept
    /// open whatever lies near them: where the robot has been is free (a sensed memory
    /// may hold phantoms there).
    pub fn build_with_trail(
        world: &World,
        segments: &[(Vec2, Vec2)],
        goal: Vec2,
        clearance: f64,
        max_cells: usize,
        trail: &[Vec2],
    ) -> Self {
        let b = world.bounds;
        let (w, h) = (b.max.x - b.min.x, b.max.y - b.min.y);
        let cell = (w.max(h) / max_cells as f64).max(0.25);
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut blocked = vec![false; nx * ny];
        let centre =
            |i: usize, j: usize| Vec2::new(b.min.x + (i as f64 + 0.5) * cell, b.min.y + (j as f64 + 0.5) * cell);
        for (i, blk) in blocked.iter_mut().enumerate() {
            let c = centre(i % nx, i / nx);
            if b.inner_distance(c) < clearance {
                *blk = true;
            }
        }
        let r = clearance;
        for &(p, q) in segments {
            let lo = |v: f64, o: f64, n: usize| (((v - o) / cell).floor().max(0.0) as usize).min(n - 1);
            let (i0, i1) = (lo(p.x.min(q.x) - r, b.min.x, nx), lo(p.x.max(q.x) + r, b.min.x, nx));
            let (j0, j1) = (lo(p.y.min(q.y) - r, b.min.y, ny), lo(p.y.max(q.y) + r, b.min.y, ny));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if crate::geometry::distance_point_segment(centre(i, j), p, q) < r {
                        blocked[j * nx + i] = true;
                    }
                }
            }
        }
        for w in trail.windows(2) {
            let (p, q) = (w[0], w[1]);
            let n = ((p.dist(q) / (0.5 * cell)).ceil() as usize).max(1);
            for k in 0..=n {
                let c = p + (q - p) * (k as f64 / n as f64);
                let i = ((c.x - b.min.x) / cell).floor();
                let j = ((c.y - b.min.y) / cell).floor();
                if i >= 0.0 && j >= 0.0 && (i as usize) < nx && (j as usize) < ny {
                    blocked[j as usize * nx + i as usize] = false;
                }
            }
        }
        let gi = (((goal.x - b.min.x) / cell) as usize).min(nx - 1);
        let gj = (((goal.y - b.min.y) / cell) as usize).min(ny - 1);
        let mut search = BestFirst::new(nx * ny);
        search.push((gj * nx + gi) as u32, goal.dist(centre(gi, gj)), 0.0);
        let diag = cell * std::f64::consts::SQRT_2;
        search.run(
            |_| 0.0,
            |k, d, e| {
                let (i, j) = ((k as usize % nx) as i64, (k as usize / nx) as i64);
                for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)] {
                    let (a, c) = (i + di, j + dj);
                    if a < 0 || c < 0 || a >= nx as i64 || c >= ny as i64 {
                        continue;
                    }
                    let m = c as usize * nx + a as usize;
                    if blocked[m] {
                        continue;
                    }
                    let step = if di != 0 && dj != 0 { diag } else { cell };
                    e.relax(m as u32, d + step);
                }
            },
            |_| false,
        );
        let dist = search.into_costs();
        DistanceField { origin: b.min, cell, nx, ny, dist }
    }

    /// The point about `ahead` metres down the field from `p` (steepest descent over the
    /// grid), or `None` when `p` is cut off.
    pub fn descend(&self, p: Vec2, ahead: f64) -> Option<Vec2> {
        if self.nx == 0 || !self.at(p).is_finite() {
            return None;
        }
        let mut i = (((p.x - self.origin.x) / self.cell).max(0.0) as usize).min(self.nx - 1) as i64;
        let mut j = (((p.y - self.origin.y) / self.cell).max(0.0) as usize).min(self.ny - 1) as i64;
        let mut walked = 0.0;
        while walked < ahead {
            let here = self.dist[j as usize * self.nx + i as usize];
            let mut best = (here, i, j);
            for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)] {
                let (a, c) = (i + di, j + dj);
                if a < 0 || c < 0 || a >= self.nx as i64 || c >= self.ny as i64 {
                    continue;
                }
                let d = self.dist[c as usize * self.nx + a as usize];
                if d < best.0 {
                    best = (d, a, c);
                }
            }
            if best.1 == i && best.2 == j {
                break;
            }
            walked += self.cell * if best.1 != i && best.2 != j { std::f64::consts::SQRT_2 } else { 1.0 };
            (i, j) = (best.1, best.2);
        }
        Some(Vec2::new(self.origin.x + (i as f64 + 0.5) * self.cell, self.origin.y + (j as f64 + 0.5) * self.cell))
    }

    /// The cost-to-go at `p` (infinite where blocked or cut off).
    pub fn at(&self, p: Vec2) -> f64 {
        if self.nx == 0 {
            return f64::INFINITY;
        }
        let i = (((p.x - self.origin.x) / self.cell).max(0.0) as usize).min(self.nx - 1);
        let j = (((p.y - self.origin.y) / self.cell).max(0.0) as usize).min(self.ny - 1);
        self.dist[j * self.nx + i]
    }
}

/// The segments of `segments` that come no nearer to the polyline `path` than its radius
/// there (`radii[i]` at `path[i]`, the smaller of its two ends along each leg; a single
/// point when `path` has one; nothing is dropped when it is empty): what a body that went
/// along `path` did not pass through. A robot that changes shape: where it went as T,
/// nothing was within T's half-width.
///
/// ```
/// use shapeshift::planning::escape::segments_off_path;
/// use shapeshift::geometry::Vec2;
/// let v = Vec2::new;
/// let path = [v(0.0, 0.0), v(10.0, 0.0)];
/// // one across the path (a phantom), one beside it at 0.5 m, one at 0.1 m
/// let segs = [(v(5.0, -1.0), v(5.0, 1.0)), (v(0.0, 0.5), v(10.0, 0.5)), (v(2.0, 0.1), v(3.0, 0.1))];
/// assert_eq!(segments_off_path(&segs, &path, &[0.13, 0.13]), vec![segs[1]]);
/// // 0.3 m beside a leg passed with radius 0.4, and beside one passed with 0.2
/// let path = [v(0.0, 0.0), v(10.0, 0.0), v(20.0, 0.0)];
/// let segs = [(v(2.0, 0.3), v(3.0, 0.3)), (v(12.0, 0.3), v(13.0, 0.3))];
/// assert_eq!(segments_off_path(&segs, &path, &[0.4, 0.4, 0.2]), vec![segs[1]]);
/// ```
pub fn segments_off_path(segments: &[(Vec2, Vec2)], path: &[Vec2], radii: &[f64]) -> Vec<(Vec2, Vec2)> {
    debug_assert_eq!(path.len(), radii.len());
    let legs: Vec<(Vec2, Vec2, f64, Aabb)> = path
        .windows(2)
        .zip(radii.windows(2))
        .map(|(w, r)| {
            let r = r[0].min(r[1]).max(0.0);
            (w[0], w[1], r * r, Aabb::of_points(&[w[0], w[1]]).inflated(r))
        })
        .chain((path.len() == 1).then(|| {
            let r = radii[0].max(0.0);
            (path[0], path[0], r * r, Aabb::of_points(&path[..1]).inflated(r))
        }))
        .collect();
    segments
        .iter()
        .filter(|&&(p, q)| {
            let bb = Aabb::of_points(&[p, q]);
            !legs.iter().any(|(a, b, r2, lb)| {
                lb.overlaps(&bb) && crate::geometry::distance2_segment_segment(p, q, *a, *b) < *r2
            })
        })
        .copied()
        .collect()
}

/// The escape problem posed to the GA at one trap.
pub struct EscapeProblem<'a> {
    /// Where the robot stands.
    pub from: Vec2,
    /// The target.
    pub goal: Vec2,
    /// Remembered obstacle segments near the robot.
    pub segments: &'a [(Vec2, Vec2)],
    /// The world's bounds (walls).
    pub world: &'a World,
    /// Clearance the escape path must keep (the narrowest allowed configuration's).
    pub clearance: f64,
    /// The robot's memory (for visits).
    pub memory: &'a Memory,
    /// Cost-to-go over what was sensed; `None` uses the straight line plus a penalty when blocked.
    pub field: Option<&'a DistanceField>,
    /// The robot's own path so far, oldest first: known to be free, it seeds the population
    /// with ways back out.
    pub trail: &'a [Vec2],
    /// Coefficients.
    pub params: &'a EscapeParams,
}

impl EscapeProblem<'_> {
    /// The genes' bounds: an offset of up to `radius` in x and y per via-point.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        let r = self.params.radius;
        vec![(-r, r); 2 * self.params.via_points]
    }

    /// The via-points a genome encodes: each an offset from the one before (the first from
    /// the robot), clamped inside the bounds by the clearance.
    pub fn via_points(&self, genome: &[f64]) -> Vec<Vec2> {
        let b = self.world.bounds.inflated(-self.clearance);
        let mut prev = self.from;
        genome
            .chunks(2)
            .map(|g| {
                let p = prev + Vec2::new(g[0], g[1]);
                prev = Vec2::new(p.x.clamp(b.min.x, b.max.x), p.y.clamp(b.min.y, b.max.y));
                prev
            })
            .collect()
    }

    fn blocked(&self, a: Vec2, b: Vec2, r: f64) -> Option<f64> {
        let sweep = SweptSegment::new(a, b, r);
        let mut worst: Option<f64> = None;
        for &(p, q) in self.segments {
            if sweep.hits(p, q) {
                let d = crate::geometry::distance_segment_segment(a, b, p, q);
                worst = Some(worst.map_or(r - d, |w: f64| w.max(r - d)));
            }
        }
        worst
    }

    /// How many remembered segments the way `a`-`b` runs into.
    fn crossings(&self, a: Vec2, b: Vec2, r: f64) -> usize {
        let sweep = SweptSegment::new(a, b, r);
        self.segments.iter().filter(|&&(p, q)| sweep.hits(p, q)).count()
    }

    /// The clearance the first leg of every escape keeps: the problem's, or the robot's own
    /// (less a hair) when it already stands nearer than that to something. Else every
    /// genome would pay the collision penalty once, and a way through a wall would cost no
    /// more than the way round.
    pub fn start_clearance(&self) -> f64 {
        let here = self
            .segments
            .iter()
            .map(|&(p, q)| crate::geometry::distance_point_segment(self.from, p, q))
            .fold(self.clearance, f64::min);
        (here - 1e-3).max(0.0)
    }

    /// The fitness of a genome (higher is better).
    pub fn fitness(&self, genome: &[f64]) -> f64 {
        self.fitness_from(genome, self.start_clearance())
    }

    /// [`EscapeProblem::fitness`] with the first leg's clearance `start` given
    /// ([`EscapeProblem::start_clearance`], computed once per problem).
    pub fn fitness_from(&self, genome: &[f64], start: f64) -> f64 {
        let p = self.params;
        let mut prev = self.from;
        let mut length = 0.0;
        let mut cost = 0.0;
        let mut first = true;
        let mut last = self.from;
        // the first leg starts where the robot stands (see start_clearance)
        let mut r = start;
        // walk the via-points in the order encoded
        let b = self.world.bounds.inflated(-self.clearance);
        for g in genome.chunks(2) {
            let q = prev + Vec2::new(g[0], g[1]);
            let q = Vec2::new(q.x.clamp(b.min.x, b.max.x), q.y.clamp(b.min.y, b.max.y));
            length += prev.dist(q);
            let hit = self.blocked(prev, q, r);
            r = self.clearance;
            if let Some(depth) = hit {
                cost += p.collision_penalty + 10.0 * depth;
            }
            cost += p.visit_weight * f64::from(self.memory.visits_near(q)) * if first { 0.5 } else { 1.0 };
            first = false;
            prev = q;
            last = q;
        }
        let straight = last.dist(self.goal);
        let h = match self.field.map(|f| f.at(last)) {
            Some(d) if d.is_finite() => d,
            Some(_) => straight + 2.0 * p.blocked_penalty,
            None => {
                let crossings = self.crossings(last, self.goal, self.clearance);
                if crossings > 0 {
                    straight + p.blocked_penalty * (1.0 + 0.25 * (crossings.min(8) as f64 - 1.0))
                } else {
                    straight
                }
            }
        };
        -(h + p.length_weight * length + cost)
    }

    /// Genomes that retrace the trail backwards, spaced `k` metres apart for a few `k`.
    pub fn trail_seeds(&self) -> Vec<Vec<f64>> {
        let n = self.params.via_points;
        let r = self.params.radius;
        let mut seeds = Vec::new();
        for frac in [1.0, 0.75, 0.5, 0.25] {
            let spacing = r * frac;
            let mut genome = Vec::with_capacity(2 * n);
            let mut prev = self.from;
            let mut walked = 0.0;
            let mut target = spacing;
            let mut last = self.from;
            for &p in self.trail.iter().rev() {
                walked += last.dist(p);
                last = p;
                if walked >= target && genome.len() < 2 * n {
                    let off = p - prev;
                    if off.x.abs() > r || off.y.abs() > r {
                        break;
                    }
                    genome.extend_from_slice(&[off.x, off.y]);
                    prev = p;
                    target += spacing;
                }
            }
            if genome.len() == 2 * n {
                seeds.push(genome);
            }
        }
        seeds
    }

    /// Runs the GA on this problem, its population seeded with the trail back.
    pub fn solve(&self, rng: &mut ChaCha8Rng) -> GaResult {
        let bounds = self.bounds();
        let seeds = self.trail_seeds();
        let start = self.start_clearance();
        aga::optimize_seeded(&bounds, &self.params.ga, &seeds, rng, |g| self.fitness_from(g, start))
    }
}

/// An escape being followed: the GA's via-points in turn, then the cost-to-go over
/// memory until the robot is `leave_margin` nearer the target than where it was trapped.
#[derive(Clone, Debug)]
pub struct EscapeFollow {
    via: Vec<Vec2>,
    next: usize,
    steps: usize,
    trap_distance: f64,
    guide: Option<(DistanceField, usize)>,
}

/// What [`EscapeFollow::advance`] asks of its caller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FollowStep {
    /// Keep following.
    Go,
    /// The escape is over (done, abandoned or trapped): drop it.
    Done,
    /// Build the cost-to-go from memory now and hand it over with [`EscapeFollow::set_field`].
    NeedField,
}

impl EscapeFollow {
    /// Follows `via`, trapped at `trap_distance` from the target.
    pub fn new(via: Vec<Vec2>, trap_distance: f64) -> Self {
        EscapeFollow { via, next: 0, steps: 0, trap_distance, guide: None }
    }

    /// Whether the via-points are done and the cost-to-go guides.
    pub fn guided(&self) -> bool {
        self.guide.is_some()
    }

    /// Where to head from `pos`: the next via-point, or down the cost-to-go.
    pub fn aim(&self, pos: Vec2, p: &EscapeParams) -> Option<Vec2> {
        match &self.guide {
            None => Some(self.via[self.next]),
            Some((field, _)) => field.descend(pos, p.guide_ahead),
        }
    }

    /// Hands over a (re)built cost-to-go.
    pub fn set_field(&mut self, field: DistanceField) {
        self.guide = Some((field, 0));
    }

    /// One step done at `pos`, `d` from the target; `trapped` ends the escape.
    pub fn advance(&mut self, pos: Vec2, d: f64, trapped: bool, p: &EscapeParams) -> FollowStep {
        self.steps += 1;
        let mut done = trapped;
        let mut need = false;
        match &mut self.guide {
            None => {
                if pos.dist(self.via[self.next]) < 0.4 {
                    self.next += 1;
                    self.steps = 0;
                }
                if self.next >= self.via.len() {
                    // via-points done: keep to the cost-to-go until past the trap
                    need = true;
                    self.steps = 0;
                } else if self.steps > p.follow_steps {
                    done = true;
                }
            }
            Some((_, age)) => {
                *age += 1;
                if d < self.trap_distance - p.leave_margin || self.steps > 4 * p.follow_steps {
                    done = true;
                } else if *age >= p.guide_rebuild {
                    need = true;
                }
            }
        }
        if done {
            FollowStep::Done
        } else if need {
            FollowStep::NeedField
        } else {
            FollowStep::Go
        }
    }
}

/// Trap detection over a window of recent poses.
#[derive(Clone, Debug, Default)]
pub struct TrapDetector {
    recent: std::collections::VecDeque<(Vec2, f64)>,
}

impl TrapDetector {
    /// Forgets the window (after an escape).
    pub fn reset(&mut self) {
        self.recent.clear();
    }

    /// Records a pose with its distance to the target; returns why the robot is trapped,
    /// if it is.
    pub fn update(&mut self, pos: Vec2, to_goal: f64, p: &EscapeParams) -> Option<&'static str> {
        self.recent.push_back((pos, to_goal));
        if self.recent.len() > p.window {
            self.recent.pop_front();
        }
        if self.recent.len() < p.window {
            return None;
        }
        let first = self.recent.front().unwrap().1;
        let best = self.recent.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
        let n = self.recent.len() as f64;
        let mean = self.recent.iter().fold(Vec2::default(), |acc, r| acc + r.0) * (1.0 / n);
        if self.recent.iter().all(|r| r.0.dist(mean) <= p.oscillation_radius) {
            return Some("oscillation");
        }
        if first - best < p.progress {
            return Some("no progress");
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detector_sees_oscillation_and_no_progress() {
        let p = EscapeParams { window: 10, ..Default::default() };
        let mut d = TrapDetector::default();
        let mut why = None;
        for i in 0..10 {
            let x = if i % 2 == 0 { 0.0 } else { 0.3 };
            why = d.update(Vec2::new(x, 0.0), 10.0, &p);
        }
        assert_eq!(why, Some("oscillation"));
        let mut d = TrapDetector::default();
        for i in 0..10 {
            why = d.update(Vec2::new(i as f64, 0.0), 10.0 - 0.01 * i as f64, &p);
        }
        assert_eq!(why, Some("no progress"));
        let mut d = TrapDetector::default();
        for i in 0..10 {
            why = d.update(Vec2::new(i as f64 * 0.3, 0.0), 10.0 - 0.3 * i as f64, &p);
        }
        assert_eq!(why, None);
    }

    /// A 30 m x 20 m arena with a wall across the way at x = 12 from y = 5 to 15, the
    /// target at (25, 10), one via-point of up to 8 m, clearance 0.3 m.
    struct WallCase {
        world: World,
        segs: Vec<(Vec2, Vec2)>,
        mem: Memory,
        params: EscapeParams,
    }

    impl WallCase {
        fn new() -> Self {
            use crate::geometry::Aabb;
            WallCase {
                world: World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(30.0, 20.0) }, vec![]),
                segs: vec![(Vec2::new(12.0, 5.0), Vec2::new(12.0, 15.0))],
                mem: Memory::new(1.0),
                params: EscapeParams { via_points: 1, radius: 8.0, ..Default::default() },
            }
        }

        fn problem(&self, from: Vec2) -> EscapeProblem<'_> {
            EscapeProblem {
                from,
                goal: Vec2::new(25.0, 10.0),
                segments: &self.segs,
                world: &self.world,
                clearance: 0.3,
                memory: &self.mem,
                params: &self.params,
                field: None,
                trail: &[],
            }
        }
    }

    #[test]
    fn fitness_prefers_leaving_the_basin_and_penalises_collision() {
        let case = WallCase::new();
        let (world, segs) = (&case.world, &case.segs);
        let pr = case.problem(Vec2::new(11.0, 10.0));
        let stay = pr.fitness(&[0.0, 0.0]);
        let round = pr.fitness(&[-1.0, 7.0]); // (10, 17): past the wall's end
        let through = pr.fitness(&[3.0, 0.0]); // straight through the wall
        assert!(round > stay, "{round} {stay}");
        assert!(round > through, "{round} {through}");
        // the GA finds a way round
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let best = pr.solve(&mut rng);
        let v = pr.via_points(&best.best)[0];
        assert!(v.y > 15.3 || v.y < 4.7, "via-point {v:?} goes round an end of the wall");
        assert!(best.best_fitness > stay);
        // and with the distance field over what was sensed
        let df = DistanceField::build(world, segs, pr.goal, 0.3, 200);
        assert!(df.at(Vec2::new(11.0, 10.0)) > 14.0 + 5.0, "round the wall: {}", df.at(Vec2::new(11.0, 10.0)));
        assert!((df.at(Vec2::new(24.0, 10.0)) - 1.0).abs() < 0.3);
        let pr = EscapeProblem { field: Some(&df), ..pr };
        let best = pr.solve(&mut rng);
        let v = *pr.via_points(&best.best).last().unwrap();
        assert!(pr.fitness(&best.best) > pr.fitness(&[0.0; 2]), "{v:?}");
    }

    #[test]
    fn standing_near_a_wall_the_way_through_it_still_costs_a_collision() {
        let case = WallCase::new();
        // 0.2 m from the wall, nearer than the clearance of 0.3 m
        let pr = case.problem(Vec2::new(11.8, 10.0));
        assert!((pr.start_clearance() - 0.199).abs() < 1e-9);
        let away = pr.fitness(&[-2.0, 0.0]); // back from the wall: no collision
        let through = pr.fitness(&[3.0, 0.0]);
        let round = pr.fitness(&[-1.8, 7.0]);
        assert!(away > -100.0, "moving away from a wall it stands near costs no collision: {away}");
        assert!(through < -1000.0, "through the wall: {through}");
        assert!(round > through + 900.0, "{round} {through}");
        assert_eq!(pr.fitness(&[3.0, 0.0]), pr.fitness_from(&[3.0, 0.0], pr.start_clearance()));
    }
}
