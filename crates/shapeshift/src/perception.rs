//! Sonar perception: the robot's own obstacle memory, built from its rangers' returns.
//!
//! An ultrasonic ranger reports the distance `r` to the nearest echoing point inside its
//! 30-degree cone, not where in the cone that point lies. The memory keeps what such a
//! return proves, and nothing more:
//!
//! * **An arc of possible echo points.** The echo came from some point on the arc of
//!   radius `r` across the cone (widened by [`MemoryParams::arc_widen_deg`] for heading
//!   error). The arc is sampled every [`MemoryParams::arc_spacing`] and each sample is kept
//!   as a remembered hit. For every bearing inside the cone the arc lies no farther than
//!   the real obstacle in that bearing, so the arc is a conservative stand-in.
//! * **A free sector.** Nothing echoes inside the cone nearer than `r`: the sector of
//!   radius `min(r, free_range) - tolerance` (the tolerance covers range noise and the
//!   drift of the pose estimate between readings; the sector is also narrowed by an
//!   angular and a lateral margin) is free. Remembered hits inside it are removed, and its
//!   cells are marked free; for [`MemoryParams::free_lifetime`] seconds a later arc
//!   sample that falls in a free cell is dropped ("free wins": an arc only says the echo
//!   came from *somewhere* on it, the free sector says where it did not). A return
//!   without echo proves nothing (it may be a dropout) and is ignored.
//!
//! Arcs therefore shrink, reading after reading, to the places no other cone has seen
//! through: the real surfaces, plus "spill" where the robot has not looked from another
//! angle. With two forward rangers at the front corners a narrow gap straight ahead is
//! such a place (both cones see a gap edge at about the same range as the gap's middle):
//! it opens only once a cone fits through it, close to it or by turning toward it; the
//! run loop in [`crate::robotsim`] looks around for that reason.
//!
//! The memory is a grid of [`MemoryParams::cell`]-sized cells, each holding one hit (exact positions, with their time) and the time it was last marked free. It lives
//! in the robot's *local* frame (odometry distances along the estimated heading: smooth,
//! free of GPS jumps) and is shifted into the world frame by the current difference
//! between the pose estimate and the local pose when the planner asks for it. Hits expire
//! after [`MemoryParams::hit_lifetime`] seconds.
//!
//! For the planner, [`SonarMemory::segments`] turns the hits in a region into obstacles:
//! hits closer than [`MemoryParams::link`] to each other form one obstacle; each obstacle
//! is walked into chains (nearest neighbour within the link distance), which are
//! simplified (Douglas-Peucker, [`MemoryParams::simplify`]) into segments. A lone hit is
//! a segment of length zero.

use crate::geometry::{Aabb, Vec2};
use serde::{Deserialize, Serialize};

/// Coefficients of the sonar memory. Defaults in each field's doc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MemoryParams {
    /// Side of a grid cell, metres. Default 0.1.
    pub cell: f64,
    /// Seconds a confirmed hit is remembered after it was last seen. Default 120.
    pub hit_lifetime: f64,
    /// Seconds an unconfirmed hit is remembered after it was last seen. Default 0.6.
    pub tentative_lifetime: f64,
    /// A hit is confirmed when a return from a ranger at least this far from the one that
    /// last saw it puts an arc sample on it again, metres. Default 0.03.
    pub confirm_baseline: f64,
    /// Seconds a free mark keeps later arc samples out of its cell. Default 10.
    pub free_lifetime: f64,
    /// Free sectors reach at most this far, metres (beyond, returns only add arcs). Default 3.0.
    pub free_range: f64,
    /// The free sector stops this much short of the range, metres, plus
    /// `free_tolerance_rel` times the range. Default 0.06.
    pub free_tolerance: f64,
    /// Relative part of the free sector's shortfall. Default 0.03 (3 sigma of the
    /// realistic 1 % range noise).
    pub free_tolerance_rel: f64,
    /// The free sector is this much narrower than the cone on each side, degrees. Default 2.0.
    pub free_angle_margin_deg: f64,
    /// And keeps this far inside its boundary rays, metres. Default 0.03.
    pub free_lateral_margin: f64,
    /// Arc samples are at most this far apart, metres. Default 0.04.
    pub arc_spacing: f64,
    /// The arc spans this much more than the cone on each side, degrees. Default 1.0.
    pub arc_widen_deg: f64,
    /// A sample within this distance of a remembered hit refreshes it instead of adding
    /// one, metres. Default 0.03.
    pub merge_distance: f64,
    /// Hits closer than this belong to one obstacle, metres. Default 0.2 (narrower than
    /// any configuration).
    pub link: f64,
    /// Douglas-Peucker tolerance of the obstacles' chains, metres. Default 0.02.
    pub simplify: f64,
}

impl Default for MemoryParams {
    fn default() -> Self {
        MemoryParams {
            cell: 0.1,
            hit_lifetime: 120.0,
            tentative_lifetime: 0.6,
            confirm_baseline: 0.03,
            free_lifetime: 10.0,
            free_range: 3.0,
            free_tolerance: 0.06,
            free_tolerance_rel: 0.03,
            free_angle_margin_deg: 2.0,
            free_lateral_margin: 0.03,
            arc_spacing: 0.04,
            arc_widen_deg: 1.0,
            merge_distance: 0.03,
            link: 0.2,
            simplify: 0.02,
        }
    }
}

impl MemoryParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (k, v) in [
            ("cell", self.cell),
            ("hit_lifetime", self.hit_lifetime),
            ("arc_spacing", self.arc_spacing),
            ("link", self.link),
        ] {
            if !(v.is_finite() && v > 0.0) {
                out.push(format!("memory.{k} must be a positive finite number, got {v}"));
            }
        }
        for (k, v) in [
            ("free_lifetime", self.free_lifetime),
            ("tentative_lifetime", self.tentative_lifetime),
            ("confirm_baseline", self.confirm_baseline),
            ("free_range", self.free_range),
            ("free_tolerance", self.free_tolerance),
            ("free_tolerance_rel", self.free_tolerance_rel),
            ("free_angle_margin_deg", self.free_angle_margin_deg),
            ("free_lateral_margin", self.free_lateral_margin),
            ("arc_widen_deg", self.arc_widen_deg),
            ("merge_distance", self.merge_distance),
            ("simplify", self.simplify),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                out.push(format!("memory.{k} must be a non-negative finite number, got {v}"));
            }
        }
        if self.cell.is_finite() && self.cell < 0.02 {
            out.push(format!("memory.cell must be at least 0.02 m, got {}", self.cell));
        }
        out
    }
}

#[derive(Clone, Copy, Debug)]
struct Hit {
    x: f32,
    y: f32,
    /// Time of the last refresh; `NEG_INFINITY`: empty.
    t: f32,
    /// The ranger that last refreshed it.
    ax: f32,
    ay: f32,
    /// How often it was seen again from elsewhere (0: tentative).
    seen: u8,
}

impl Hit {
    #[inline]
    fn alive(&self, confirmed_since: f32, tentative_since: f32) -> bool {
        self.t >= if self.seen > 0 { confirmed_since } else { tentative_since }
    }
}

/// Hits kept per cell.
const SLOTS: usize = 1;

const EMPTY: Hit = Hit { x: 0.0, y: 0.0, t: f32::NEG_INFINITY, ax: 0.0, ay: 0.0, seen: 0 };

#[derive(Clone, Copy, Debug)]
struct Cell {
    free: f32,
    hits: [Hit; SLOTS],
}

/// Counters of a [`SonarMemory`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MemoryStats {
    /// Returns with an echo taken in.
    pub returns: u64,
    /// Arc samples stored or refreshed.
    pub samples: u64,
    /// Arc samples dropped because their cell was marked free.
    pub suppressed: u64,
    /// Remembered hits removed by a free sector.
    pub carved: u64,
}

/// The robot's sonar memory (see the module docs).
#[derive(Clone, Debug)]
pub struct SonarMemory {
    params: MemoryParams,
    origin: Vec2,
    nx: usize,
    ny: usize,
    cells: Vec<Cell>,
    stats: MemoryStats,
    // scratch for `segments`
    pts: Vec<Vec2>,
    pt_cell: Vec<u32>,
    parent: Vec<u32>,
    local_start: Vec<u32>,
    used: Vec<bool>,
    chain: std::collections::VecDeque<u32>,
    order: Vec<u32>,
}

/// Sector geometry shared by the free tests.
#[derive(Clone, Copy)]
struct Wedge {
    apex: Vec2,
    u: Vec2,
    /// Right boundary ray (`u` turned by minus the half-angle) and left one.
    r1: Vec2,
    r2: Vec2,
    radius: f64,
}

impl Wedge {
    fn new(apex: Vec2, u: Vec2, half: f64, radius: f64) -> Self {
        let (s, c) = half.sin_cos();
        Wedge {
            apex,
            u,
            r1: Vec2::new(u.x * c + u.y * s, -u.x * s + u.y * c),
            r2: Vec2::new(u.x * c - u.y * s, u.x * s + u.y * c),
            radius,
        }
    }
    /// Whether `p` is inside, at least `m` from the boundary rays and `m` short of the radius.
    #[inline]
    fn inside(&self, p: Vec2, m: f64) -> bool {
        let d = p - self.apex;
        d.dot(self.u) > 0.0 && self.r1.cross(d) >= m && self.r2.cross(d) <= -m && d.norm() + m < self.radius
    }
}

impl SonarMemory {
    /// An empty memory covering `bounds` (local coordinates; give it some margin over the
    /// world, the local frame drifts from it).
    pub fn new(bounds: Aabb, params: MemoryParams) -> Self {
        let cell = params.cell;
        let nx = (((bounds.max.x - bounds.min.x) / cell).ceil() as usize).max(1);
        let ny = (((bounds.max.y - bounds.min.y) / cell).ceil() as usize).max(1);
        SonarMemory {
            origin: bounds.min,
            nx,
            ny,
            cells: vec![Cell { free: f32::NEG_INFINITY, hits: [EMPTY; SLOTS] }; nx * ny],
            params,
            stats: MemoryStats::default(),
            pts: Vec::new(),
            pt_cell: Vec::new(),
            parent: Vec::new(),
            local_start: Vec::new(),
            used: Vec::new(),
            chain: Default::default(),
            order: Vec::new(),
        }
    }

    /// The coefficients.
    pub fn params(&self) -> &MemoryParams {
        &self.params
    }

    /// Hits gathered by the last [`SonarMemory::segments`].
    pub fn last_gathered(&self) -> usize {
        self.pts.len()
    }

    /// The counters.
    pub fn stats(&self) -> MemoryStats {
        self.stats
    }

    #[inline]
    fn cell_ij(&self, p: Vec2) -> Option<(usize, usize)> {
        let fx = (p.x - self.origin.x) / self.params.cell;
        let fy = (p.y - self.origin.y) / self.params.cell;
        if fx >= 0.0 && fy >= 0.0 && fx < self.nx as f64 && fy < self.ny as f64 {
            Some((fx as usize, fy as usize))
        } else {
            None
        }
    }

    /// Cell index range (inclusive) covering `b`, clamped to the grid; `None` when outside.
    fn cell_range(&self, b: &Aabb) -> Option<(usize, usize, usize, usize)> {
        let c = self.params.cell;
        let lo = |v: f64, o: f64| ((v - o) / c).floor();
        let (x0, y0) = (lo(b.min.x, self.origin.x), lo(b.min.y, self.origin.y));
        let (x1, y1) = (lo(b.max.x, self.origin.x), lo(b.max.y, self.origin.y));
        if x1 < 0.0 || y1 < 0.0 || x0 >= self.nx as f64 || y0 >= self.ny as f64 {
            return None;
        }
        let cl = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        Some((cl(x0, self.nx), cl(y0, self.ny), cl(x1, self.nx), cl(y1, self.ny)))
    }

    /// Takes in one return at time `t`: the ranger at `apex` facing unit vector `dir`, cone
    /// half-angle `half_angle` (radians), range `range` (`None`: no echo, ignored).
    pub fn insert(&mut self, t: f64, apex: Vec2, dir: Vec2, half_angle: f64, range: Option<f64>) {
        let Some(r) = range else { return };
        if !(r.is_finite() && r >= 0.0) || !apex.is_finite() {
            return;
        }
        let u = dir.normalized();
        if u.norm2() == 0.0 {
            return;
        }
        self.stats.returns += 1;
        self.carve(t, apex, u, half_angle, r);
        self.add_arc(t, apex, u, half_angle, r);
    }

    fn carve(&mut self, t: f64, apex: Vec2, u: Vec2, half_angle: f64, r: f64) {
        let p = &self.params;
        let radius = r.min(p.free_range) - (p.free_tolerance + p.free_tolerance_rel * r);
        let half = (half_angle - p.free_angle_margin_deg.to_radians()).min(std::f64::consts::FRAC_PI_2);
        if radius <= 0.0 || half <= 0.0 {
            return;
        }
        let w = Wedge::new(apex, u, half, radius);
        let bb = crate::sensors::sector_aabb(apex, u, half, radius);
        let Some((x0, y0, x1, y1)) = self.cell_range(&bb) else { return };
        let c = p.cell;
        let m = p.free_lateral_margin;
        let full = m + c * std::f64::consts::FRAC_1_SQRT_2;
        let tf = t as f32;
        for j in y0..=y1 {
            let cy = self.origin.y + (j as f64 + 0.5) * c;
            for i in x0..=x1 {
                let cx = self.origin.x + (i as f64 + 0.5) * c;
                let cell = &mut self.cells[j * self.nx + i];
                if w.inside(Vec2::new(cx, cy), full) {
                    cell.free = tf;
                    for h in cell.hits.iter_mut() {
                        if h.t > f32::NEG_INFINITY {
                            *h = EMPTY;
                            self.stats.carved += 1;
                        }
                    }
                } else {
                    for h in cell.hits.iter_mut() {
                        if h.t > f32::NEG_INFINITY && w.inside(Vec2::new(h.x as f64, h.y as f64), m) {
                            *h = EMPTY;
                            self.stats.carved += 1;
                        }
                    }
                }
            }
        }
    }

    fn add_arc(&mut self, t: f64, apex: Vec2, u: Vec2, half_angle: f64, r: f64) {
        let p = &self.params;
        let half = half_angle + p.arc_widen_deg.to_radians();
        let n = ((2.0 * half * r / p.arc_spacing).ceil() as usize + 1).clamp(2, 4096);
        let base = u.angle();
        let tf = t as f32;
        let free_since = (t - p.free_lifetime) as f32;
        let (cs, ts) = self.since(t);
        let merge2 = (p.merge_distance * p.merge_distance) as f32;
        let base2 = (p.confirm_baseline * p.confirm_baseline) as f32;
        let (ax, ay) = (apex.x as f32, apex.y as f32);
        for k in 0..n {
            let a = base - half + 2.0 * half * k as f64 / (n - 1) as f64;
            let q = apex + Vec2::from_angle(a) * r;
            let Some((i, j)) = self.cell_ij(q) else { continue };
            let cell = &mut self.cells[j * self.nx + i];
            if cell.free > free_since {
                self.stats.suppressed += 1;
                continue;
            }
            self.stats.samples += 1;
            let (qx, qy) = (q.x as f32, q.y as f32);
            let mut done = false;
            for h in cell.hits.iter_mut() {
                if h.t > f32::NEG_INFINITY && (h.x - qx).powi(2) + (h.y - qy).powi(2) <= merge2 {
                    // seen again: from elsewhere, it is confirmed
                    if (h.ax - ax).powi(2) + (h.ay - ay).powi(2) >= base2 {
                        h.seen = h.seen.saturating_add(1);
                        h.ax = ax;
                        h.ay = ay;
                    }
                    h.t = h.t.max(tf);
                    done = true;
                    break;
                }
            }
            if done {
                continue;
            }
            // a free slot, or the oldest tentative or expired one; a live confirmed hit stays
            let mut slot = None;
            for (s, h) in cell.hits.iter().enumerate() {
                if !h.alive(cs, ts) {
                    slot = Some(s);
                    break;
                }
                if h.seen == 0 && slot.is_none_or(|o: usize| h.t < cell.hits[o].t) {
                    slot = Some(s);
                }
            }
            if let Some(s) = slot {
                cell.hits[s] = Hit { x: qx, y: qy, t: tf, ax, ay, seen: 0 };
            }
        }
    }

    /// The times since which confirmed and tentative hits are alive at `now`.
    #[inline]
    fn since(&self, now: f64) -> (f32, f32) {
        ((now - self.params.hit_lifetime) as f32, (now - self.params.tentative_lifetime) as f32)
    }

    /// The hits remembered at time `now` (not expired), in local coordinates.
    pub fn hits(&self, now: f64) -> Vec<Vec2> {
        let (cs, ts) = self.since(now);
        self.cells
            .iter()
            .flat_map(|c| c.hits.iter())
            .filter(|h| h.t > f32::NEG_INFINITY && h.alive(cs, ts))
            .map(|h| Vec2::new(h.x as f64, h.y as f64))
            .collect()
    }

    /// Whether the cell of `p` (local coordinates) is marked free at time `now`.
    pub fn is_free(&self, now: f64, p: Vec2) -> bool {
        self.cell_ij(p)
            .is_some_and(|(i, j)| self.cells[j * self.nx + i].free > (now - self.params.free_lifetime) as f32)
    }

    /// The remembered obstacles whose hits lie in `region` (world coordinates) at time
    /// `now`, as segments in world coordinates (local ones plus `offset`), appended to
    /// `out` grouped by obstacle with keys as [`crate::planner::Planner::step_sensed`] wants
    /// them: obstacle number (from `first_id`) times 2^32 plus the segment's number.
    /// Returns the number of obstacles.
    pub fn segments(
        &mut self,
        now: f64,
        region: &Aabb,
        offset: Vec2,
        first_id: u64,
        out: &mut Vec<(u64, Vec2, Vec2)>,
    ) -> u64 {
        let local = Aabb { min: region.min - offset, max: region.max - offset };
        let Some((x0, y0, x1, y1)) = self.cell_range(&local) else { return 0 };
        let (cs, ts) = self.since(now);
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        // gather the hits, bucketed by cell (counting sort into local_items)
        self.pts.clear();
        self.pt_cell.clear();
        for j in y0..=y1 {
            for i in x0..=x1 {
                for hh in &self.cells[j * self.nx + i].hits {
                    if hh.t > f32::NEG_INFINITY && hh.alive(cs, ts) {
                        let p = Vec2::new(hh.x as f64, hh.y as f64);
                        if local.contains(p) {
                            self.pts.push(p + offset);
                            self.pt_cell.push(((j - y0) * w + (i - x0)) as u32);
                        }
                    }
                }
            }
        }
        let n = self.pts.len();
        if n == 0 {
            return 0;
        }
        // points are gathered in cell order: the start of each cell's run
        self.local_start.clear();
        self.local_start.resize(w * h + 1, 0);
        for &c in &self.pt_cell {
            self.local_start[c as usize + 1] += 1;
        }
        for k in 0..w * h {
            self.local_start[k + 1] += self.local_start[k];
        }
        let reach = (self.params.link / self.params.cell).ceil() as i64;
        let link2 = self.params.link * self.params.link;
        // union-find over links
        self.parent.clear();
        self.parent.extend(0..n as u32);
        fn find(parent: &mut [u32], mut a: u32) -> u32 {
            while parent[a as usize] != a {
                let g = parent[parent[a as usize] as usize];
                parent[a as usize] = g;
                a = g;
            }
            a
        }
        for a in 0..n {
            let c = self.pt_cell[a] as i64;
            let (ci, cj) = (c % w as i64, c / w as i64);
            for dj in -reach..=reach {
                let jj = cj + dj;
                if jj < 0 || jj >= h as i64 {
                    continue;
                }
                for di in -reach..=reach {
                    let ii = ci + di;
                    if ii < 0 || ii >= w as i64 {
                        continue;
                    }
                    let k = (jj * w as i64 + ii) as usize;
                    for b in self.local_start[k]..self.local_start[k + 1] {
                        let b = b as usize;
                        if b <= a || (self.pts[a] - self.pts[b]).norm2() > link2 {
                            continue;
                        }
                        let (ra, rb) = (find(&mut self.parent, a as u32), find(&mut self.parent, b as u32));
                        if ra != rb {
                            self.parent[ra.max(rb) as usize] = ra.min(rb);
                        }
                    }
                }
            }
        }
        // obstacles in order of their first point; points of each in `order`
        for a in 0..n {
            let r = find(&mut self.parent, a as u32);
            self.parent[a] = r;
        }
        self.order.clear();
        self.order.extend(0..n as u32);
        let parent = &self.parent;
        self.order.sort_by_key(|&a| (parent[a as usize], a));
        self.used.clear();
        self.used.resize(n, false);
        let mut id = first_id;
        let mut s = 0;
        let mut chain_pts: Vec<Vec2> = Vec::new();
        let mut simplified: Vec<Vec2> = Vec::new();
        while s < n {
            let root = self.parent[self.order[s] as usize];
            let mut e = s;
            while e < n && self.parent[self.order[e] as usize] == root {
                e += 1;
            }
            let mut k: u64 = 0;
            // chains start at the obstacle's extremities: farthest from its centroid first
            let mut cen = Vec2::default();
            for q in s..e {
                cen += self.pts[self.order[q] as usize];
            }
            cen = cen * (1.0 / (e - s) as f64);
            let pts = &self.pts;
            self.order[s..e].sort_by(|&a, &b| {
                (pts[b as usize] - cen).norm2().total_cmp(&(pts[a as usize] - cen).norm2()).then(a.cmp(&b))
            });
            let mut next_start = s;
            loop {
                while next_start < e && self.used[self.order[next_start] as usize] {
                    next_start += 1;
                }
                let start = (next_start < e).then(|| self.order[next_start] as usize);
                let Some(start) = start else { break };
                self.used[start] = true;
                self.chain.clear();
                self.chain.push_back(start as u32);
                // grow at the back, then at the front, by nearest unused neighbour in reach
                for back in [true, false] {
                    loop {
                        let end = if back { *self.chain.back().unwrap() } else { *self.chain.front().unwrap() };
                        let Some(nb) = self.nearest_unused(end as usize, w, h, reach, link2) else { break };
                        self.used[nb] = true;
                        if back {
                            self.chain.push_back(nb as u32);
                        } else {
                            self.chain.push_front(nb as u32);
                        }
                    }
                }
                chain_pts.clear();
                chain_pts.extend(self.chain.iter().map(|&a| self.pts[a as usize]));
                simplify(&chain_pts, self.params.simplify, &mut simplified);
                if simplified.len() == 1 {
                    out.push(((id << 32) | k, simplified[0], simplified[0]));
                    k += 1;
                } else {
                    for seg in simplified.windows(2) {
                        out.push(((id << 32) | k, seg[0], seg[1]));
                        k += 1;
                    }
                }
            }
            id += 1;
            s = e;
        }
        id - first_id
    }

    fn nearest_unused(&self, a: usize, w: usize, h: usize, reach: i64, link2: f64) -> Option<usize> {
        let c = self.pt_cell[a] as i64;
        let (ci, cj) = (c % w as i64, c / w as i64);
        let mut best: Option<(f64, usize)> = None;
        for dj in -reach..=reach {
            let jj = cj + dj;
            if jj < 0 || jj >= h as i64 {
                continue;
            }
            for di in -reach..=reach {
                let ii = ci + di;
                if ii < 0 || ii >= w as i64 {
                    continue;
                }
                let k = (jj * w as i64 + ii) as usize;
                for b in self.local_start[k]..self.local_start[k + 1] {
                    let b = b as usize;
                    if self.used[b] {
                        continue;
                    }
                    let d = (self.pts[a] - self.pts[b]).norm2();
                    if d <= link2 && best.is_none_or(|(bd, bb)| (d, b) < (bd, bb)) {
                        best = Some((d, b));
                    }
                }
            }
        }
        best.map(|(_, b)| b)
    }
}

/// Douglas-Peucker: the vertices of `pts` kept so that every point is within `eps` of the
/// simplified polyline, into `out` (first and last always kept).
fn simplify(pts: &[Vec2], eps: f64, out: &mut Vec<Vec2>) {
    out.clear();
    let n = pts.len();
    if n <= 2 {
        out.extend_from_slice(pts);
        return;
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let mut worst = (0.0, a);
        for (k, &p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let d = crate::geometry::distance_point_segment(p, pts[a], pts[b]);
            if d > worst.0 {
                worst = (d, k);
            }
        }
        if worst.0 > eps {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    out.extend(pts.iter().zip(&keep).filter(|(_, &k)| k).map(|(p, _)| *p));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance_point_segment;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    fn mem() -> SonarMemory {
        SonarMemory::new(Aabb { min: v(-5.0, -5.0), max: v(25.0, 25.0) }, MemoryParams::default())
    }

    const H: f64 = 0.2618; // 15 degrees

    #[test]
    fn a_return_leaves_an_arc_across_the_cone() {
        let mut m = mem();
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        let hits = m.hits(0.0);
        assert!(!hits.is_empty());
        for p in &hits {
            assert!((p.norm() - 2.0).abs() < 1e-5, "{p:?} on the arc");
            assert!(p.y.abs() <= 2.0 * (H + 1f64.to_radians()).sin() + 1e-5);
        }
        // covers the whole cone
        let (lo, hi) = hits.iter().fold((0.0f64, 0.0f64), |(lo, hi), p| (lo.min(p.y), hi.max(p.y)));
        assert!(lo < -0.5 && hi > 0.5, "{lo} {hi}");
        // no echo: nothing
        let mut m = mem();
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, None);
        assert!(m.hits(0.0).is_empty());
    }

    #[test]
    fn a_longer_return_through_the_arc_carves_it_and_keeps_it_out() {
        let mut m = mem();
        // an arc 2 m ahead, then a ranger nearer by looking through its middle reads 4 m
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        let before = m.hits(0.0).len();
        m.insert(0.1, v(0.5, 0.0), v(1.0, 0.0), H, Some(3.5));
        let after = m.hits(0.1);
        let first = after.iter().filter(|p| p.x < 2.5).count();
        assert!(first * 2 < before, "{before} -> {first}");
        // what is left of the first arc lies outside the second cone's free part
        for p in after.iter().filter(|p| p.x < 2.5) {
            let d = *p - v(0.5, 0.0);
            assert!(d.y.abs() >= d.x * (H - 2f64.to_radians()).tan() - 0.04, "{p:?} should be carved");
        }
        // a later arc sample in the carved middle is dropped (free wins)
        let s0 = m.stats().suppressed;
        m.insert(2.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert!(m.stats().suppressed > s0);
        assert!(!m.hits(2.0).iter().any(|p| p.x < 2.5 && p.y.abs() < 0.1), "the middle stays free");
        // free marks expire
        m.insert(20.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert!(m.hits(20.0).iter().any(|p| p.x < 2.5 && p.y.abs() < 0.1));
    }

    #[test]
    fn the_real_echo_point_is_never_carved() {
        // a post at (3, 0.5); rangers all around it, each reads its true distance if the
        // post is in the cone; the post's neighbourhood always keeps a hit
        let post = v(3.0, 0.5);
        let mut m = mem();
        let mut t = 0.0;
        for k in 0..72 {
            let a = k as f64 * 5f64.to_radians();
            let apex = post + Vec2::from_angle(a) * (1.0 + 0.02 * k as f64);
            for off in [-0.2, -0.1, 0.0, 0.1, 0.2] {
                let dir = Vec2::from_angle(a + std::f64::consts::PI + off);
                let d = post - apex;
                let inside = d.normalized().dot(dir) >= H.cos();
                m.insert(t, apex, dir, H, inside.then(|| d.norm()));
                t += 0.01;
            }
        }
        let near = m.hits(t).into_iter().filter(|p| p.dist(post) < 0.05).count();
        assert!(near >= 1, "the post is remembered");
        // and the spill of the arcs around it is carved away or forgotten
        let later = t + 1.0;
        let far = m.hits(later).into_iter().filter(|p| p.dist(post) > 0.3).count();
        assert!(far * 50 < m.stats().samples as usize, "far {far} of {}", m.stats().samples);
        assert!(m.hits(later).into_iter().any(|p| p.dist(post) < 0.05), "the post is confirmed");
    }

    #[test]
    fn hits_seen_again_from_elsewhere_are_confirmed_and_others_expire_soon() {
        let mut m = mem();
        // a post at (2, 0) seen from two places: its arcs meet there
        let post = v(2.0, 0.0);
        for apex in [v(0.0, 0.0), v(0.2, 0.1)] {
            let d = post - apex;
            m.insert(0.0, apex, d, H, Some(d.norm()));
        }
        assert!(m.hits(0.5).len() > 10, "all samples alive for a while");
        let kept = m.hits(1.0);
        assert!(!kept.is_empty() && kept.len() < 5, "{kept:?}");
        assert!(kept.iter().all(|p| p.dist(post) < 0.05), "only the post is confirmed: {kept:?}");
        assert_eq!(m.hits(100.0).len(), kept.len());
        assert!(m.hits(121.0).is_empty());
        // the same ranger again does not confirm
        let mut m = mem();
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        m.insert(0.1, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert!(m.hits(1.0).is_empty());
    }

    #[test]
    fn segments_group_obstacles_and_cover_every_hit() {
        let mut m = mem();
        // two walls seen by side rangers walking along them: y = 2 and y = -1, x 0..6
        let mut t = 0.0;
        for k in 0..60 {
            let x = k as f64 * 0.1;
            m.insert(t, v(x, 0.0), v(0.0, 1.0), H, Some(2.0));
            m.insert(t, v(x, 0.0), v(0.0, -1.0), H, Some(1.0));
            t += 0.05;
        }
        let region = Aabb { min: v(-3.0, -3.0), max: v(9.0, 5.0) };
        let mut out = Vec::new();
        let n = m.segments(t, &region, v(0.0, 0.0), 0, &mut out);
        assert_eq!(n, 2, "two obstacles");
        // grouped by key
        let ids: Vec<u64> = out.iter().map(|s| s.0 >> 32).collect();
        assert!(ids.windows(2).all(|w| w[0] <= w[1]));
        // simplified: few segments for two straight-ish walls
        assert!(out.len() < 40, "{} segments", out.len());
        // every hit within the simplify tolerance of a segment of its obstacle
        for p in m.hits(t) {
            let d = out.iter().map(|s| distance_point_segment(p, s.1, s.2)).fold(f64::INFINITY, f64::min);
            assert!(d <= m.params().simplify + 1e-9, "{p:?} {d}");
        }
        // the offset shifts everything
        let mut shifted = Vec::new();
        m.segments(t, &Aabb { min: v(7.0, 7.0), max: v(19.0, 15.0) }, v(10.0, 10.0), 5, &mut shifted);
        assert_eq!(shifted.len(), out.len());
        for (a, b) in out.iter().zip(&shifted) {
            assert_eq!(b.0 >> 32, (a.0 >> 32) + 5);
            assert!((b.1 - a.1 - v(10.0, 10.0)).norm() < 1e-9);
        }
    }

    #[test]
    fn douglas_peucker() {
        let pts: Vec<Vec2> = (0..=10).map(|k| v(k as f64, if k == 5 { 0.5 } else { 0.0 })).collect();
        let mut out = Vec::new();
        simplify(&pts, 0.1, &mut out);
        assert_eq!(out, vec![v(0.0, 0.0), v(4.0, 0.0), v(5.0, 0.5), v(6.0, 0.0), v(10.0, 0.0)]);
        simplify(&pts, 1.0, &mut out);
        assert_eq!(out, vec![v(0.0, 0.0), v(10.0, 0.0)]);
        simplify(&pts[..1], 1.0, &mut out);
        assert_eq!(out.len(), 1);
    }
}
