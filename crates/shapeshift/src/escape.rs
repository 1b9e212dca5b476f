//! Local minima: the robot's memory of what it sensed, trap detection, and the GA escape.
//!
//! The paper (section 2.3) says only that an adaptive GA gets the robot out of local
//! minima. Our reading (NOTES.md): detect lack of progress, oscillation or a vanishing
//! step; then let the GA choose a few via-points among what the robot has sensed; follow
//! them with the field; resume. A chromosome is `via_points` points, each an offset of up to
//! `radius` metres from the robot. The fitness (maximised) is minus the sum of
//! - the distance from the last via-point to the target, plus `blocked_penalty` when the
//!   remembered obstacles block the straight way from there (still in the basin);
//! - `length_weight` times the length of the escape path;
//! - `visit_weight` times how often the robot has been near the via-points (it remembers
//!   where it has been, so it does not fall back into the same trap);
//! - `collision_penalty` (plus the depth) for every escape segment that comes closer to a
//!   remembered obstacle than the narrowest allowed configuration's half-width.

use crate::aga::{self, GaParams, GaResult};
use crate::geometry::{SweptSegment, Vec2};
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
    /// Via-points per escape. Default 2.
    pub via_points: usize,
    /// How far from the robot a via-point may be, metres. Default 8.0.
    pub radius: f64,
    /// Remembered obstacles farther than this from the robot are ignored by the fitness, metres. Default 16.0.
    pub memory_radius: f64,
    /// Fitness penalty when the way from the last via-point to the target is blocked, metres. Default 12.0.
    pub blocked_penalty: f64,
    /// Fitness weight of the escape path's length. Default 0.3.
    pub length_weight: f64,
    /// Fitness weight of each remembered visit near a via-point, metres per visit. Default 0.5.
    pub visit_weight: f64,
    /// Fitness penalty per colliding escape segment, metres. Default 100.0.
    pub collision_penalty: f64,
    /// Side of the square cells in which visits are counted, metres. Default 1.0.
    pub visit_cell: f64,
    /// Escapes allowed in one run before the run is declared stuck. Default 30.
    pub max_escapes: usize,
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
            via_points: 2,
            radius: 8.0,
            memory_radius: 16.0,
            blocked_penalty: 12.0,
            length_weight: 0.3,
            visit_weight: 0.5,
            collision_penalty: 100.0,
            visit_cell: 1.0,
            max_escapes: 30,
            follow_steps: 120,
            ga: GaParams::default(),
        }
    }
}

impl EscapeParams {
    /// Problems with the values, one message each.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (k, v) in [
            ("progress", self.progress),
            ("oscillation_radius", self.oscillation_radius),
            ("radius", self.radius),
            ("memory_radius", self.memory_radius),
            ("visit_cell", self.visit_cell),
        ] {
            if !(v.is_finite() && v > 0.0) {
                out.push(format!("planner.escape.{k} must be a positive finite number, got {v}"));
            }
        }
        for (k, v) in [
            ("blocked_penalty", self.blocked_penalty),
            ("length_weight", self.length_weight),
            ("visit_weight", self.visit_weight),
            ("collision_penalty", self.collision_penalty),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                out.push(format!("planner.escape.{k} must be a non-negative finite number, got {v}"));
            }
        }
        if self.window < 2 {
            out.push("planner.escape.window must be at least 2".into());
        }
        if self.via_points == 0 || self.via_points > 8 {
            out.push(format!("planner.escape.via_points must be 1 to 8, got {}", self.via_points));
        }
        if self.follow_steps == 0 {
            out.push("planner.escape.follow_steps must be at least 1".into());
        }
        let g = &self.ga;
        if g.population < 2 || g.population > 10_000 || g.max_generations > 100_000 {
            out.push("planner.escape.ga: population must be 2 to 10000 and max_generations at most 100000".into());
        }
        for (k, v) in [("pc1", g.pc1), ("pc2", g.pc2), ("pm1", g.pm1), ("pm2", g.pm2), ("simple_pc", g.simple_pc), ("simple_pm", g.simple_pm)]
        {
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
        Memory { edges: BTreeMap::new(), visits: BTreeMap::new(), cell }
    }

    /// Adds what was seen: clipped parts of edges, by key (see `Planner::seen_edges`).
    pub fn observe(&mut self, world: &World, seen: impl Iterator<Item = (u64, Vec2, Vec2)>) {
        for (key, ca, cb) in seen {
            let Some((a, b)) = full_edge(world, key) else { continue };
            let (t0, t1) = {
                let (x, y) = (param_on(a, b, ca), param_on(a, b, cb));
                (x.min(y), x.max(y))
            };
            self.edges
                .entry(key)
                .and_modify(|e| {
                    e.0 = e.0.min(t0);
                    e.1 = e.1.max(t1);
                })
                .or_insert((t0, t1));
        }
    }

    fn cell_of(&self, p: Vec2) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    /// Counts a visit at `p`.
    pub fn visit(&mut self, p: Vec2, times: u32) {
        let c = self.cell_of(p);
        *self.visits.entry(c).or_insert(0) += times;
    }

    /// Visits counted in the cell of `p` and its eight neighbours.
    pub fn visits_near(&self, p: Vec2) -> u32 {
        let (cx, cy) = self.cell_of(p);
        let mut n = 0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                n += self.visits.get(&(cx + dx, cy + dy)).copied().unwrap_or(0);
            }
        }
        n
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
    /// Coefficients.
    pub params: &'a EscapeParams,
}

impl EscapeProblem<'_> {
    /// The genes' bounds: an offset of up to `radius` in x and y per via-point.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        let r = self.params.radius;
        vec![(-r, r); 2 * self.params.via_points]
    }

    /// The via-points a genome encodes (clamped inside the bounds by the clearance).
    pub fn via_points(&self, genome: &[f64]) -> Vec<Vec2> {
        let b = self.world.bounds.inflated(-self.clearance);
        genome
            .chunks(2)
            .map(|g| {
                let p = self.from + Vec2::new(g[0], g[1]);
                Vec2::new(p.x.clamp(b.min.x, b.max.x), p.y.clamp(b.min.y, b.max.y))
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

    /// The fitness of a genome (higher is better).
    pub fn fitness(&self, genome: &[f64]) -> f64 {
        let p = self.params;
        let mut prev = self.from;
        let mut length = 0.0;
        let mut cost = 0.0;
        let mut first = true;
        let mut last = self.from;
        // walk the via-points in the order encoded
        for g in genome.chunks(2) {
            let b = self.world.bounds.inflated(-self.clearance);
            let q = self.from + Vec2::new(g[0], g[1]);
            let q = Vec2::new(q.x.clamp(b.min.x, b.max.x), q.y.clamp(b.min.y, b.max.y));
            length += prev.dist(q);
            if let Some(depth) = self.blocked(prev, q, self.clearance) {
                cost += p.collision_penalty + 10.0 * depth;
            }
            cost += p.visit_weight * f64::from(self.memory.visits_near(q)) * if first { 0.5 } else { 1.0 };
            first = false;
            prev = q;
            last = q;
        }
        let mut h = last.dist(self.goal);
        if self.blocked(last, self.goal, self.clearance).is_some() {
            h += p.blocked_penalty;
        }
        -(h + p.length_weight * length + cost)
    }

    /// Runs the GA on this problem.
    pub fn solve(&self, rng: &mut ChaCha8Rng) -> GaResult {
        let bounds = self.bounds();
        aga::optimize(&bounds, &self.params.ga, rng, |g| self.fitness(g))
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

    #[test]
    fn fitness_prefers_leaving_the_basin_and_penalises_collision() {
        use crate::geometry::Aabb;
        let world = World::new(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(30.0, 20.0) }, vec![]);
        // a wall across the way at x = 12 from y = 5 to 15
        let segs = vec![(Vec2::new(12.0, 5.0), Vec2::new(12.0, 15.0))];
        let mem = Memory::new(1.0);
        let params = EscapeParams { via_points: 1, ..Default::default() };
        let pr = EscapeProblem {
            from: Vec2::new(11.0, 10.0),
            goal: Vec2::new(25.0, 10.0),
            segments: &segs,
            world: &world,
            clearance: 0.3,
            memory: &mem,
            params: &params,
        };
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
    }
}
