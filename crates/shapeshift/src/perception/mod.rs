//! Perception: the sonar robot's own obstacle memory, built from its rangers' returns (this
//! module), and obstacles as any perception reports them ([`sensed`]).
//!
//! Sonar perception:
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
//! run loop (`run::sonar`) looks around for that reason.
//!
//! The memory is a grid of [`MemoryParams::cell`]-sized cells, each holding one hit (exact positions, with their time) and the time it was last marked free. It lives
//! in the robot's *local* frame (odometry distances along the estimated heading: smooth,
//! free of GPS jumps) and is shifted into the world frame by the current difference
//! between the pose estimate and the local pose when the planner asks for it. Hits expire
//! after [`MemoryParams::hit_lifetime`] seconds.
//!
//! For the planner, [`SonarMemory::segments`] turns the hits in a region into obstacles:
//! hits in neighbouring cells form one obstacle; each obstacle
//! is walked into chains (nearest unused neighbour), which are
//! simplified (every hit within [`MemoryParams::simplify`] of a segment) into segments. A lone hit is
//! a segment of length zero.

pub mod sensed;

use crate::geometry::{Aabb, OrientedRect, Vec2};
use serde::{Deserialize, Serialize};

/// Coefficients of the sonar memory. Defaults in each field's doc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MemoryParams {
    /// Side of a grid cell, metres. Each cell keeps one hit, so the cell bounds how far
    /// the hit kept for a stretch of surface can lie from its other points (a convex
    /// corner's tip is lost to a hit in the wall behind it). A coarser cell blurs a
    /// narrow channel's walls toward its middle, so a gap a configuration fits measures
    /// too narrow; a finer one keeps the chance crossings of two returns' arcs apart from
    /// the surface they lie near, so more of them survive as phantom hits that close
    /// traps and graze the robot (docs/experiments.md). Default 0.07.
    pub cell: f64,
    /// Seconds a hit seen again from elsewhere at least twice is remembered after it was
    /// last seen, for the planner. Default 30.
    pub hit_lifetime: f64,
    /// Seconds such a hit is recalled for the escape ([`SonarMemory::segments`] with
    /// `recall`): a trap's walls seen long ago still matter. A robot that escapes a V
    /// many times comes back to its arms long after it last saw them; had it forgotten
    /// them, each escape would plan through an arm again. The walls do not move, so the
    /// recall may be long: it only has to outlast the time a run spends in one trap.
    /// Default 3600.
    pub recall_lifetime: f64,
    /// Seconds a hit seen again from elsewhere only once is remembered (arcs of two
    /// returns cross by chance; real surfaces are seen again and again). Default 3.
    pub once_lifetime: f64,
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
    /// one, metres, plus `merge_distance_rel` times the range (range noise grows with the
    /// range), at most one cell. Default 0.03.
    pub merge_distance: f64,
    /// Relative part of the merge distance. Default 0.03 (3 sigma of the realistic 1 %).
    pub merge_distance_rel: f64,
    /// Simplification tolerance of the obstacles' chains, metres. Default 0.02.
    pub simplify: f64,
    /// A return whose arc passes a hit seen again from elsewhere at least this often is
    /// explained by that surface: the rest of its arc adds no new hits, though it still
    /// refreshes (and may confirm) the hits it passes, tentative ones included (0: never
    /// explained). Tentative hits are refreshed too: otherwise a convex corner's tip, kept
    /// once tentatively, expires while the returns through it are explained by the walls
    /// beside it, and the robot drives into the tip. Default 5.
    pub explained_by: u8,
    /// A reading without echo after one without echo ([`SonarMemory::insert_no_echo`])
    /// keeps the hits seen again from elsewhere at least this often and last seen within
    /// [`MemoryParams::no_echo_keeps_for`] (0: it removes every hit in its sector). A
    /// dropout (a reading without echo where there is a surface) is rare, two in a row
    /// rarer, but a front ranger turning past a funnel's tip may get them: without this, its
    /// free sector would carve away a tip seen many times a moment before, and the robot
    /// would drive into it. A surface seen that often and that recently is believed over
    /// two silent readings. Default 5.
    pub no_echo_keeps_seen: u8,
    /// Seconds, see [`MemoryParams::no_echo_keeps_seen`]. Default 2.
    pub no_echo_keeps_for: f64,
}

impl Default for MemoryParams {
    fn default() -> Self {
        MemoryParams {
            cell: 0.07,
            hit_lifetime: 30.0,
            recall_lifetime: 3600.0,
            tentative_lifetime: 0.6,
            once_lifetime: 3.0,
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
            merge_distance_rel: 0.03,
            simplify: 0.02,
            explained_by: 5,
            no_echo_keeps_seen: 5,
            no_echo_keeps_for: 2.0,
        }
    }
}

impl MemoryParams {
    /// Problems with the values, one message each (empty when all is well).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        crate::validate::require_positive(
            &mut out,
            "memory.",
            &[
                ("cell", self.cell),
                ("hit_lifetime", self.hit_lifetime),
                ("recall_lifetime", self.recall_lifetime),
                ("arc_spacing", self.arc_spacing),
            ],
        );
        crate::validate::require_non_negative(
            &mut out,
            "memory.",
            &[
                ("free_lifetime", self.free_lifetime),
                ("tentative_lifetime", self.tentative_lifetime),
                ("once_lifetime", self.once_lifetime),
                ("confirm_baseline", self.confirm_baseline),
                ("free_range", self.free_range),
                ("free_tolerance", self.free_tolerance),
                ("free_tolerance_rel", self.free_tolerance_rel),
                ("free_angle_margin_deg", self.free_angle_margin_deg),
                ("free_lateral_margin", self.free_lateral_margin),
                ("arc_widen_deg", self.arc_widen_deg),
                ("merge_distance", self.merge_distance),
                ("merge_distance_rel", self.merge_distance_rel),
                ("simplify", self.simplify),
                ("no_echo_keeps_for", self.no_echo_keeps_for),
            ],
        );
        // cells a hit stands for: coarser than the safety margin, the robot meets walls
        // its memory put a cell away
        if self.cell.is_finite() && !(0.02..=0.25).contains(&self.cell) {
            out.push(format!("memory.cell must be in [0.02, 0.25] m, got {}", self.cell));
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

/// The times since which hits seen again twice or more, once, and never are alive.
#[derive(Clone, Copy)]
struct Since(f32, f32, f32);

impl Hit {
    #[inline]
    fn alive(&self, s: Since) -> bool {
        self.t
            >= match self.seen {
                0 => s.2,
                1 => s.1,
                _ => s.0,
            }
    }
}

/// Hits kept per cell.
const SLOTS: usize = 1;
/// Cells a side of the blocks whose hits are counted (to skip empty ones).
const BLOCK: usize = 8;

const EMPTY: Hit = Hit { x: 0.0, y: 0.0, t: f32::NEG_INFINITY, ax: 0.0, ay: 0.0, seen: 0 };

#[derive(Clone, Copy, Debug)]
struct Cell {
    free: f32,
    /// Last time the cell lay wholly inside a carved sector (a cone looked through it).
    seen: f32,
    hits: [Hit; SLOTS],
}

impl Cell {
    /// Whether a ranger ever looked through the cell or the robot stood on it.
    fn looked(&self) -> bool {
        self.seen > f32::NEG_INFINITY || self.free > f32::NEG_INFINITY
    }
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
    /// Readings without echo taken in as free sectors ([`SonarMemory::insert_no_echo`]).
    pub clear_readings: u64,
    /// Returns whose arc fell wholly on cells marked free, kept against the marks.
    pub contradicted: u64,
    /// Returns explained by a hit seen again from elsewhere (the rest of the arc not added).
    pub explained: u64,
}

/// The robot's sonar memory (see the module docs).
#[derive(Clone, Debug)]
pub struct SonarMemory {
    params: MemoryParams,
    origin: Vec2,
    nx: usize,
    ny: usize,
    cells: Vec<Cell>,
    /// Hits stored per block of `BLOCK` x `BLOCK` cells (expired ones included).
    blocks: Vec<u16>,
    bx: usize,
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
            cells: vec![Cell { free: f32::NEG_INFINITY, seen: f32::NEG_INFINITY, hits: [EMPTY; SLOTS] }; nx * ny],
            blocks: vec![0; nx.div_ceil(BLOCK) * ny.div_ceil(BLOCK)],
            bx: nx.div_ceil(BLOCK),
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
        if !(r.is_finite() && r >= 0.0 && apex.is_finite()) {
            return;
        }
        let u = dir.normalized();
        if u.norm2() == 0.0 {
            return;
        }
        self.stats.returns += 1;
        self.carve(t, apex, u, half_angle, r, true);
        self.add_arc(t, apex, u, half_angle, r);
    }

    /// Takes in a reading without echo at time `t` from a ranger of range `max_range`
    /// whose previous reading had no echo either: nothing echoes inside its cone out to
    /// `max_range`, so the hits in the sector out to [`MemoryParams::free_range`] (less
    /// the tolerances) are removed, but for surfaces seen again and again just now
    /// ([`MemoryParams::no_echo_keeps_seen`]). A single reading without echo may be a
    /// dropout and proves nothing; two in a row are rare, and even then the cells are not
    /// marked free: a wall wrongly carved comes back whole with its next echo.
    pub fn insert_no_echo(&mut self, t: f64, apex: Vec2, dir: Vec2, half_angle: f64, max_range: f64) {
        let u = dir.normalized();
        if !(max_range.is_finite() && max_range > 0.0 && apex.is_finite()) || u.norm2() == 0.0 {
            return;
        }
        self.stats.clear_readings += 1;
        self.carve(t, apex, u, half_angle, max_range, false);
    }

    /// Where the robot stands is free: removes the hits within `r` of `c` (local
    /// coordinates) and marks the cells wholly inside free at time `t` (the robot's own
    /// footprint, less a margin for the estimate's drift, clears phantoms from its trail).
    pub fn clear_disc(&mut self, t: f64, c: Vec2, r: f64) {
        if !(r > 0.0 && c.is_finite()) {
            return;
        }
        let b = Aabb { min: c - Vec2::new(r, r), max: c + Vec2::new(r, r) };
        let Some((x0, y0, x1, y1)) = self.cell_range(&b) else { return };
        let cell = self.params.cell;
        let inner = r - cell * std::f64::consts::FRAC_1_SQRT_2;
        let tf = t as f32;
        for j in y0..=y1 {
            for i in x0..=x1 {
                let centre =
                    Vec2::new(self.origin.x + (i as f64 + 0.5) * cell, self.origin.y + (j as f64 + 0.5) * cell);
                if centre.dist(c) < inner {
                    self.cells[j * self.nx + i].free = tf;
                }
                self.drop_hits(i, j, |p| p.dist(c) < r);
            }
        }
    }

    /// [`SonarMemory::clear_disc`] for a rectangle: the hits inside `r` are removed and the
    /// cells wholly inside it marked free at `t` (the robot's body stands there).
    pub fn clear_rect(&mut self, t: f64, r: &OrientedRect) {
        if !(r.half_length > 0.0 && r.half_width > 0.0 && r.center.is_finite()) {
            return;
        }
        let Some((x0, y0, x1, y1)) = self.cell_range(&r.aabb()) else { return };
        let cell = self.params.cell;
        let inner = OrientedRect {
            half_length: r.half_length - cell * std::f64::consts::FRAC_1_SQRT_2,
            half_width: r.half_width - cell * std::f64::consts::FRAC_1_SQRT_2,
            ..*r
        };
        let tf = t as f32;
        for j in y0..=y1 {
            for i in x0..=x1 {
                let centre =
                    Vec2::new(self.origin.x + (i as f64 + 0.5) * cell, self.origin.y + (j as f64 + 0.5) * cell);
                if inner.half_length > 0.0 && inner.half_width > 0.0 && inner.contains(centre) {
                    self.cells[j * self.nx + i].free = tf;
                }
                self.drop_hits(i, j, |p| r.contains(p));
            }
        }
    }

    /// Whether a ranger looked through the cell holding `p` (local coordinates) at or after
    /// `since`: the cell lay wholly inside a carved sector (of a return beyond it, or of
    /// readings without echo). Unknown is not seen.
    pub fn seen_since(&self, p: Vec2, since: f64) -> bool {
        self.cell_ij(p).is_some_and(|(i, j)| self.cells[j * self.nx + i].seen >= since as f32)
    }

    /// The centres (local coordinates) of the cells in `region` (local coordinates) that
    /// no ranger has ever looked through (never wholly inside a carved sector) and the
    /// robot never stood on (never marked free): space the memory knows nothing of.
    pub fn unlooked_in(&self, region: &Aabb) -> Vec<Vec2> {
        let Some((x0, y0, x1, y1)) = self.cell_range(region) else { return vec![] };
        let c = self.params.cell;
        let mut out = Vec::new();
        for j in y0..=y1 {
            for i in x0..=x1 {
                if !self.cells[j * self.nx + i].looked() {
                    out.push(Vec2::new(self.origin.x + (i as f64 + 0.5) * c, self.origin.y + (j as f64 + 0.5) * c));
                }
            }
        }
        out
    }

    /// Whether a ranger ever looked through the cell holding `p` (local coordinates) or the
    /// robot stood on it (see [`SonarMemory::unlooked_in`]); outside the grid, no.
    pub fn looked(&self, p: Vec2) -> bool {
        self.cell_ij(p).is_some_and(|(i, j)| self.cells[j * self.nx + i].looked())
    }

    /// Removes the hits of cell `(i, j)` at the points `inside` takes, and counts them.
    #[inline]
    fn drop_hits(&mut self, i: usize, j: usize, inside: impl Fn(Vec2) -> bool) {
        self.drop_hits_but(i, j, inside, |_| false)
    }

    /// [`SonarMemory::drop_hits`] keeping the hits `keep` takes.
    #[inline]
    fn drop_hits_but(&mut self, i: usize, j: usize, inside: impl Fn(Vec2) -> bool, keep: impl Fn(&Hit) -> bool) {
        let mut removed = 0u16;
        for h in self.cells[j * self.nx + i].hits.iter_mut() {
            if h.t > f32::NEG_INFINITY && inside(Vec2::new(h.x as f64, h.y as f64)) && !keep(h) {
                *h = EMPTY;
                removed += 1;
            }
        }
        if removed > 0 {
            self.stats.carved += removed as u64;
            let b = self.block_of(i, j);
            self.blocks[b] = self.blocks[b].saturating_sub(removed);
        }
    }

    /// Removes the hits in the free sector of a return at range `r`; with `mark`, marks
    /// its cells free too.
    fn carve(&mut self, t: f64, apex: Vec2, u: Vec2, half_angle: f64, r: f64, mark: bool) {
        let p = &self.params;
        let radius = r.min(p.free_range) - (p.free_tolerance + p.free_tolerance_rel * r);
        let half = (half_angle - p.free_angle_margin_deg.to_radians()).min(std::f64::consts::FRAC_PI_2);
        if radius <= 0.0 || half <= 0.0 {
            return;
        }
        let w = Wedge::new(apex, u, half, radius);
        let bb = crate::sensing::sensors::sector_aabb(apex, u, half, radius);
        let Some((_, y0, _, y1)) = self.cell_range(&bb) else { return };
        let c = p.cell;
        let m = p.free_lateral_margin;
        let full = m + c * std::f64::consts::FRAC_1_SQRT_2;
        let tf = t as f32;
        // a reading without echo may be a dropout (two in a row happen): it keeps the
        // surfaces seen again and again just now
        let (keep_seen, keep_since) = (p.no_echo_keeps_seen, (t - p.no_echo_keeps_for) as f32);
        let keep = move |h: &Hit| !mark && keep_seen > 0 && h.seen >= keep_seen && h.t >= keep_since;
        // the sector as a convex polygon holding it (apex and the arc's tangent polygon)
        let mut poly = [apex; 6];
        let k = 4;
        let rr = radius / (half / k as f64).cos();
        for (q, slot) in poly.iter_mut().skip(1).enumerate() {
            let a = u.angle() - half + 2.0 * half * q as f64 / k as f64;
            *slot = apex + Vec2::from_angle(a) * if q == 0 || q == k { radius } else { rr };
        }
        for j in y0..=y1 {
            let cy = self.origin.y + (j as f64 + 0.5) * c;
            // the row's span over the polygon, widened by a cell
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for e in 0..poly.len() {
                let (a, b) = (poly[e], poly[(e + 1) % poly.len()]);
                let (ylo, yhi) = (a.y.min(b.y) - c, a.y.max(b.y) + c);
                if cy < ylo || cy > yhi {
                    continue;
                }
                let x = if (b.y - a.y).abs() < 1e-12 {
                    lo = lo.min(a.x.min(b.x));
                    hi = hi.max(a.x.max(b.x));
                    continue;
                } else {
                    a.x + (b.x - a.x) * ((cy - a.y) / (b.y - a.y)).clamp(0.0, 1.0)
                };
                lo = lo.min(x);
                hi = hi.max(x);
            }
            if lo > hi {
                continue;
            }
            let (i0, i1) = {
                let f = |x: f64| ((x - self.origin.x) / c).floor();
                let (a, b) = (f(lo - c), f(hi + c));
                if b < 0.0 || a >= self.nx as f64 {
                    continue;
                }
                ((a.max(0.0) as usize).min(self.nx - 1), (b.max(0.0) as usize).min(self.nx - 1))
            };
            for i in i0..=i1 {
                let cx = self.origin.x + (i as f64 + 0.5) * c;
                let idx = j * self.nx + i;
                if w.inside(Vec2::new(cx, cy), full) {
                    self.cells[idx].seen = tf;
                    if mark {
                        self.cells[idx].free = tf;
                    }
                    self.drop_hits_but(i, j, |_| true, keep);
                } else {
                    self.drop_hits_but(i, j, |p| w.inside(p, m), keep);
                }
            }
        }
    }

    #[inline]
    fn block_of(&self, i: usize, j: usize) -> usize {
        (j / BLOCK) * self.bx + i / BLOCK
    }

    /// Adds the arc of a return of range `r` from a ranger at `apex` facing `u` with cone
    /// `half_angle`: samples along the arc (widened by `arc_widen_deg`) refresh the hits
    /// they meet, confirm those seen from elsewhere, and add tentative hits elsewhere; see
    /// [`SonarMemory::judge_arc`] for arcs that contradict the free marks or are explained
    /// by a known surface.
    fn add_arc(&mut self, t: f64, apex: Vec2, u: Vec2, half_angle: f64, r: f64) {
        let p = &self.params;
        let half = half_angle + p.arc_widen_deg.to_radians();
        let n = ((2.0 * half * r / p.arc_spacing).ceil() as usize + 1).clamp(2, 4096);
        let base = u.angle();
        let tf = t as f32;
        let free_since = (t - p.free_lifetime) as f32;
        let sn = self.since(t);
        let merge = (p.merge_distance + p.merge_distance_rel * r).min(p.cell) as f32;
        let merge2 = merge * merge;
        let base2 = (p.confirm_baseline * p.confirm_baseline) as f32;
        let (ax, ay) = (apex.x as f32, apex.y as f32);
        let nx = self.nx;
        let (contradicted, explained) = self.judge_arc(arc_points(apex, base, half, r, n), free_since, merge2, sn);
        if contradicted {
            self.stats.contradicted += 1;
        }
        if explained {
            self.stats.explained += 1;
        }
        for q in arc_points(apex, base, half, r, n) {
            let Some((i, j)) = self.cell_ij(q) else { continue };
            if contradicted {
                self.cells[j * nx + i].free = f32::NEG_INFINITY;
            } else if self.cells[j * nx + i].free > free_since {
                self.stats.suppressed += 1;
                continue;
            }
            // a remembered hit close by (this cell or a neighbour) is seen again
            let found = self.nearest_hit(i, j, q, merge2, sn);
            if explained && found.is_none() {
                // explained: no new hits, but what is remembered is seen again (a convex
                // corner's tip, kept once tentatively, is confirmed by the returns that
                // also pass the walls beside it)
                continue;
            }
            self.stats.samples += 1;
            let h = match found {
                Some((c, s, _)) => &mut self.cells[c].hits[s],
                None => {
                    self.add_hit(i, j, Hit { x: q.x as f32, y: q.y as f32, t: tf, ax, ay, seen: 0 }, sn);
                    continue;
                }
            };
            // from elsewhere, it is confirmed
            if (h.ax - ax).powi(2) + (h.ay - ay).powi(2) >= base2 {
                h.seen = h.seen.saturating_add(1);
                h.ax = ax;
                h.ay = ay;
            }
            h.t = h.t.max(tf);
        }
    }

    /// What an arc's samples `points` say about the memory: contradicted (`.0`) when every
    /// sample lies in the grid on a cell marked free since `free_since` (the marks are
    /// wrong, a wall carved by a dropout or a drifted estimate: the return wins over
    /// them); explained (`.1`) when a sample lies on a hit seen again from elsewhere at
    /// least [`MemoryParams::explained_by`] times (that surface explains the echo: the rest
    /// of the arc adds no hits).
    fn judge_arc(&self, points: impl Iterator<Item = Vec2>, free_since: f32, merge2: f32, sn: Since) -> (bool, bool) {
        let explain = self.params.explained_by;
        let (mut contradicted, mut explained) = (true, false);
        for q in points {
            let Some((i, j)) = self.cell_ij(q) else {
                contradicted = false;
                continue;
            };
            let free = self.cells[j * self.nx + i].free > free_since;
            if !free {
                contradicted = false;
                if explain > 0 {
                    if let Some((c, s, _)) = self.nearest_hit(i, j, q, merge2, sn) {
                        explained |= self.cells[c].hits[s].seen >= explain;
                    }
                }
            }
        }
        (contradicted, explained)
    }

    /// Puts the new tentative hit `hit` into cell `(i, j)`: in a free slot, or over the
    /// oldest tentative or expired one (`sn`); a live confirmed hit stays, and with no
    /// such slot the hit is not kept.
    fn add_hit(&mut self, i: usize, j: usize, hit: Hit, sn: Since) {
        let cell = &mut self.cells[j * self.nx + i];
        let mut slot = None;
        for (s, h) in cell.hits.iter().enumerate() {
            if !h.alive(sn) {
                slot = Some(s);
                break;
            }
            if h.seen == 0 && slot.is_none_or(|o: usize| h.t < cell.hits[o].t) {
                slot = Some(s);
            }
        }
        if let Some(s) = slot {
            let was_empty = cell.hits[s].t == f32::NEG_INFINITY;
            cell.hits[s] = hit;
            if was_empty {
                let b = self.block_of(i, j);
                self.blocks[b] = self.blocks[b].saturating_add(1);
            }
        }
    }

    /// The live hit nearest `q` within `sqrt(merge2)` in cell `(i, j)` or a neighbour: (cell,
    /// slot, squared distance).
    #[inline]
    fn nearest_hit(&self, i: usize, j: usize, q: Vec2, merge2: f32, sn: Since) -> Option<(usize, usize, f32)> {
        let (nx, ny) = (self.nx, self.ny);
        let (qx, qy) = (q.x as f32, q.y as f32);
        let mut found: Option<(usize, usize, f32)> = None;
        for jj in j.saturating_sub(1)..=(j + 1).min(ny - 1) {
            for ii in i.saturating_sub(1)..=(i + 1).min(nx - 1) {
                for (s, h) in self.cells[jj * nx + ii].hits.iter().enumerate() {
                    if h.t > f32::NEG_INFINITY && h.alive(sn) {
                        let d2 = (h.x - qx).powi(2) + (h.y - qy).powi(2);
                        if d2 <= merge2 && found.is_none_or(|f| d2 < f.2) {
                            found = Some((jj * nx + ii, s, d2));
                        }
                    }
                }
            }
        }
        found
    }

    /// The times since which hits are alive at `now`.
    #[inline]
    fn since(&self, now: f64) -> Since {
        let p = &self.params;
        Since((now - p.hit_lifetime) as f32, (now - p.once_lifetime) as f32, (now - p.tentative_lifetime) as f32)
    }

    /// The hits remembered at time `now` (not expired), in local coordinates.
    pub fn hits(&self, now: f64) -> Vec<Vec2> {
        let sn = self.since(now);
        self.cells
            .iter()
            .flat_map(|c| c.hits.iter())
            .filter(|h| h.t > f32::NEG_INFINITY && h.alive(sn))
            .map(|h| Vec2::new(h.x as f64, h.y as f64))
            .collect()
    }

    /// The hits alive at `now` within `r` of `c` (local coordinates): position, how often
    /// seen again from elsewhere, seconds since last seen.
    pub fn hits_near(&self, now: f64, c: Vec2, r: f64) -> Vec<(Vec2, u8, f64)> {
        let sn = self.since(now);
        let b = Aabb { min: c - Vec2::new(r, r), max: c + Vec2::new(r, r) };
        let Some((x0, y0, x1, y1)) = self.cell_range(&b) else { return vec![] };
        let mut out = Vec::new();
        for j in y0..=y1 {
            for i in x0..=x1 {
                for h in &self.cells[j * self.nx + i].hits {
                    let p = Vec2::new(h.x as f64, h.y as f64);
                    if h.t > f32::NEG_INFINITY && h.alive(sn) && p.dist(c) <= r {
                        out.push((p, h.seen, now - h.t as f64));
                    }
                }
            }
        }
        out
    }

    /// Whether the cell of `p` (local coordinates) is marked free at time `now`.
    pub fn is_free(&self, now: f64, p: Vec2) -> bool {
        self.cell_ij(p)
            .is_some_and(|(i, j)| self.cells[j * self.nx + i].free > (now - self.params.free_lifetime) as f32)
    }

    /// The remembered obstacles whose hits lie in `region` (world coordinates) at time
    /// `now`, as segments in world coordinates (local ones plus `offset`), appended to
    /// `out` grouped by obstacle with keys as `planning::planner::Planner::step_sensed` wants
    /// them: obstacle number times 2^32 plus the segment's number.
    /// Hits in neighbouring cells (eight-neighbourhood) belong to one obstacle. With
    /// `recall`, hits seen again twice or more are kept for `recall_lifetime` instead of
    /// `hit_lifetime`. Returns the number of obstacles.
    pub fn segments(
        &mut self,
        now: f64,
        region: &Aabb,
        offset: Vec2,
        recall: bool,
        out: &mut Vec<(u64, Vec2, Vec2)>,
    ) -> u64 {
        let local = Aabb { min: region.min - offset, max: region.max - offset };
        let Some(range) = self.cell_range(&local) else { return 0 };
        let mut sn = self.since(now);
        if recall {
            sn.0 = (now - self.params.recall_lifetime) as f32;
        }
        let (w, h) = self.collect_hits(sn, &local, offset, range);
        if self.pts.is_empty() {
            return 0;
        }
        self.join_neighbours(w as i64, h as i64);
        self.chain_obstacles(w as i64, h as i64, out)
    }

    /// The hits alive (`sn`) in the cells `range` (x0, y0, x1, y1) and inside `local`
    /// (local coordinates), into `pts` (world coordinates: plus `offset`) with each one's
    /// cell of a local grid over the range (`pt_cell`) and each cell's hit
    /// (`local_start`). Returns the local grid's width and height.
    fn collect_hits(
        &mut self,
        sn: Since,
        local: &Aabb,
        offset: Vec2,
        (x0, y0, x1, y1): (usize, usize, usize, usize),
    ) -> (usize, usize) {
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        self.pts.clear();
        self.pt_cell.clear();
        self.local_start.clear();
        self.local_start.resize(w * h, u32::MAX);
        for j in y0..=y1 {
            for i in x0..=x1 {
                if self.blocks[self.block_of(i, j)] == 0 {
                    continue;
                }
                let hh = &self.cells[j * self.nx + i].hits[0];
                if hh.t > f32::NEG_INFINITY && hh.alive(sn) {
                    let p = Vec2::new(hh.x as f64, hh.y as f64);
                    if local.contains(p) {
                        let c = (j - y0) * w + (i - x0);
                        self.local_start[c] = self.pts.len() as u32;
                        self.pts.push(p + offset);
                        self.pt_cell.push(c as u32);
                    }
                }
            }
        }
        (w, h)
    }

    /// Groups the collected hits into obstacles: hits in neighbouring cells of the local
    /// grid (`wi` by `hi`, eight-neighbourhood) belong to one, by union-find; `parent`
    /// then holds each hit's obstacle (its lowest-numbered hit).
    fn join_neighbours(&mut self, wi: i64, hi: i64) {
        let n = self.pts.len();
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
            let (ci, cj) = (c % wi, c / wi);
            // the four neighbours already visited in row order are enough
            for (di, dj) in [(1i64, 0i64), (-1, 1), (0, 1), (1, 1)] {
                let (ii, jj) = (ci + di, cj + dj);
                if ii < 0 || ii >= wi || jj >= hi {
                    continue;
                }
                let b = self.local_start[(jj * wi + ii) as usize];
                if b == u32::MAX {
                    continue;
                }
                let (ra, rb) = (find(&mut self.parent, a as u32), find(&mut self.parent, b));
                if ra != rb {
                    self.parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
        for a in 0..n {
            let r = find(&mut self.parent, a as u32);
            self.parent[a] = r;
        }
    }

    /// The obstacles in order of their first hit, each walked into chains from its
    /// extremities (farthest from its centroid first), each chain simplified and appended
    /// to `out` as segments keyed obstacle number times 2^32 plus the segment's number.
    /// Returns the number of obstacles.
    fn chain_obstacles(&mut self, wi: i64, hi: i64, out: &mut Vec<(u64, Vec2, Vec2)>) -> u64 {
        let n = self.pts.len();
        self.order.clear();
        self.order.extend(0..n as u32);
        let parent = &self.parent;
        self.order.sort_unstable_by_key(|&a| (parent[a as usize], a));
        self.used.clear();
        self.used.resize(n, false);
        let mut id = 0;
        let mut s = 0;
        let mut chain_pts: Vec<Vec2> = Vec::new();
        let mut simplified: Vec<Vec2> = Vec::new();
        while s < n {
            let e = self.sort_from_extremities(s);
            let mut k: u64 = 0;
            let mut next_start = s;
            loop {
                while next_start < e && self.used[self.order[next_start] as usize] {
                    next_start += 1;
                }
                if next_start >= e {
                    break;
                }
                self.grow_chain(self.order[next_start] as usize, wi, hi);
                chain_pts.clear();
                chain_pts.extend(self.chain.iter().map(|&a| self.pts[a as usize]));
                simplify(&chain_pts, self.params.simplify, &mut simplified);
                k = push_chain(id, k, &simplified, out);
            }
            id += 1;
            s = e;
        }
        id
    }

    /// Sorts the hits of the obstacle whose first hit is at `order[s]` (the run of `order`
    /// from `s` with the same root) farthest from their centroid first; returns the run's
    /// end.
    fn sort_from_extremities(&mut self, s: usize) -> usize {
        let n = self.order.len();
        let root = self.parent[self.order[s] as usize];
        let mut e = s;
        let mut cen = Vec2::default();
        while e < n && self.parent[self.order[e] as usize] == root {
            cen += self.pts[self.order[e] as usize];
            e += 1;
        }
        cen = cen * (1.0 / (e - s) as f64);
        let pts = &self.pts;
        self.order[s..e].sort_unstable_by(|&a, &b| {
            (pts[b as usize] - cen).norm2().total_cmp(&(pts[a as usize] - cen).norm2()).then(a.cmp(&b))
        });
        e
    }

    /// A chain of hits from `start` into `chain`: grown at the back, then at the front,
    /// by the nearest unused neighbour, each hit taken marked used.
    fn grow_chain(&mut self, start: usize, wi: i64, hi: i64) {
        self.used[start] = true;
        self.chain.clear();
        self.chain.push_back(start as u32);
        for back in [true, false] {
            loop {
                let end = if back { *self.chain.back().unwrap() } else { *self.chain.front().unwrap() };
                let Some(nb) = self.nearest_unused(end as usize, wi, hi) else { break };
                self.used[nb] = true;
                if back {
                    self.chain.push_back(nb as u32);
                } else {
                    self.chain.push_front(nb as u32);
                }
            }
        }
    }

    /// The nearest unused hit in the eight cells around hit `a`'s.
    fn nearest_unused(&self, a: usize, w: i64, h: i64) -> Option<usize> {
        let c = self.pt_cell[a] as i64;
        let (ci, cj) = (c % w, c / w);
        let mut best: Option<(f64, usize)> = None;
        for dj in -1..=1 {
            let jj = cj + dj;
            if jj < 0 || jj >= h {
                continue;
            }
            for di in -1..=1 {
                let ii = ci + di;
                if ii < 0 || ii >= w || (di == 0 && dj == 0) {
                    continue;
                }
                let b = self.local_start[(jj * w + ii) as usize];
                if b == u32::MAX || self.used[b as usize] {
                    continue;
                }
                let d = (self.pts[a] - self.pts[b as usize]).norm2();
                if best.is_none_or(|(bd, bb)| (d, b as usize) < (bd, bb)) {
                    best = Some((d, b as usize));
                }
            }
        }
        best.map(|(_, b)| b)
    }
}

/// The `n` sample points of an arc of radius `r` about `apex`, from heading
/// `base - half` to `base + half` in equal turns (each sample's direction is the last
/// one's turned by the step, so the arc costs one sine and cosine).
fn arc_points(apex: Vec2, base: f64, half: f64, r: f64, n: usize) -> impl Iterator<Item = Vec2> {
    let step = 2.0 * half / (n - 1) as f64;
    let (rs, rc) = step.sin_cos();
    let mut dir = Vec2::from_angle(base - half);
    (0..n).map(move |k| {
        if k > 0 {
            dir = Vec2::new(dir.x * rc - dir.y * rs, dir.x * rs + dir.y * rc);
        }
        apex + dir * r
    })
}

/// Appends a simplified chain to `out` as obstacle `id`'s segments from number `k` on (a
/// chain of one point as a segment of zero length); returns the next segment number.
fn push_chain(id: u64, mut k: u64, simplified: &[Vec2], out: &mut Vec<(u64, Vec2, Vec2)>) -> u64 {
    if simplified.len() == 1 {
        out.push(((id << 32) | k, simplified[0], simplified[0]));
        k += 1;
    } else {
        for seg in simplified.windows(2) {
            out.push(((id << 32) | k, seg[0], seg[1]));
            k += 1;
        }
    }
    k
}

/// Simplifies the polyline `pts` into `out`: greedily, each kept vertex is followed by
/// the farthest vertex such that every vertex between lies within `eps` of the segment
/// joining them (first and last always kept). Linear in practice: the runs are short where
/// the chain is ragged, and long only where it is straight.
fn simplify(pts: &[Vec2], eps: f64, out: &mut Vec<Vec2>) {
    out.clear();
    let n = pts.len();
    if n <= 2 {
        out.extend_from_slice(pts);
        return;
    }
    let mut a = 0;
    out.push(pts[0]);
    while a < n - 1 {
        let mut b = a + 1;
        // extend while every vertex strictly between a and b+1 is within eps
        while b + 1 < n
            && pts[a + 1..=b].iter().all(|&p| crate::geometry::distance_point_segment(p, pts[a], pts[b + 1]) <= eps)
        {
            b += 1;
        }
        out.push(pts[b]);
        a = b;
    }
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
    fn space_a_cone_looked_through_or_the_robot_stood_on_is_looked_at_and_the_rest_not() {
        let mut m = mem();
        let box_ = Aabb { min: v(-1.0, -1.0), max: v(4.0, 1.0) };
        let all = m.unlooked_in(&box_).len();
        assert!(all > 0 && !m.looked(v(1.0, 0.0)));
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        // short of the echo, inside the cone: looked through
        assert!(m.looked(v(1.0, 0.0)));
        // beyond the echo, and beside the cone: not
        assert!(!m.looked(v(2.5, 0.0)) && !m.looked(v(1.0, 0.8)));
        let after = m.unlooked_in(&box_);
        assert!(after.len() < all && after.iter().all(|&p| !m.looked(p)));
        assert!(after.iter().any(|p| p.dist(v(2.5, 0.0)) < 0.05));
        // where the robot stands
        m.clear_disc(1.0, v(3.0, -0.5), 0.3);
        assert!(m.looked(v(3.0, -0.5)));
        // outside the grid
        assert!(!m.looked(v(100.0, 0.0)));
    }

    #[test]
    fn a_longer_return_through_the_arc_carves_it_and_keeps_it_out() {
        let mut m = mem();
        // an arc 2 m ahead, then a ranger nearer by looking through its middle reads 3.5 m
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        let first = |m: &SonarMemory, t: f64| m.hits(t).into_iter().filter(|p| p.x < 2.5).collect::<Vec<_>>();
        assert!(first(&m, 0.0).iter().any(|p| p.y.abs() < 0.1));
        m.insert(0.1, v(0.5, 0.0), v(1.0, 0.0), H, Some(3.5));
        let left = first(&m, 0.1);
        assert!(!left.iter().any(|p| p.y.abs() < 0.25), "the middle is carved: {left:?}");
        assert!(left.iter().any(|p| p.y.abs() > 0.4), "the ends, outside the second cone, stay");
        assert!(m.stats().carved > 0);
        // a later arc sample in the carved middle is dropped (free wins)
        let s0 = m.stats().suppressed;
        m.insert(2.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert!(m.stats().suppressed > s0);
        assert!(!first(&m, 2.0).iter().any(|p| p.y.abs() < 0.1), "the middle stays free");
        // free marks expire
        m.insert(20.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert!(first(&m, 20.0).iter().any(|p| p.y.abs() < 0.1));
        // no echo proves nothing
        let mut m = mem();
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        m.insert(0.1, v(0.5, 0.0), v(1.0, 0.0), H, None);
        assert!(first(&m, 0.1).iter().any(|p| p.y.abs() < 0.1));
    }

    #[test]
    fn readings_without_echo_carve_out_to_the_free_range() {
        let mut m = mem();
        // phantoms 2 m and 3.5 m ahead (arcs of earlier returns)
        m.insert(0.0, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        m.insert(0.0, v(-1.5, 0.0), v(1.0, 0.0), H, Some(5.0));
        let ahead = |m: &SonarMemory, t: f64, lo: f64, hi: f64| {
            m.hits(t).into_iter().filter(|p| p.x > lo && p.x < hi && p.y.abs() < 0.2).count()
        };
        assert!(ahead(&m, 0.0, 1.5, 2.5) > 0 && ahead(&m, 0.0, 3.0, 4.0) > 0);
        // nothing echoes out to 5 m: free out to free_range (3 m) less the tolerance
        m.insert_no_echo(0.1, v(0.0, 0.0), v(1.0, 0.0), H, 5.0);
        assert_eq!(ahead(&m, 0.1, 1.5, 2.5), 0, "the phantom at 2 m is carved");
        assert!(ahead(&m, 0.1, 3.0, 4.0) > 0, "beyond the free range it stays");
        assert_eq!(m.stats().clear_readings, 1);
    }

    #[test]
    fn readings_without_echo_keep_a_surface_seen_again_and_again_just_now() {
        // a wall 2 m ahead, seen from many spots along it (its hits confirmed many times)
        let see_wall = |m: &mut SonarMemory| {
            for k in 0..40 {
                m.insert(0.01 * k as f64, v(0.0, -0.2 + 0.01 * k as f64), v(1.0, 0.0), H, Some(2.0));
            }
        };
        let wall = |m: &SonarMemory, t: f64| {
            m.hits(t).into_iter().filter(|p| (p.x - 2.0).abs() < 0.1 && p.y.abs() < 0.1).count()
        };
        let mut m = mem();
        see_wall(&mut m);
        let seen = m.hits_near(0.4, v(2.0, 0.0), 0.1).iter().map(|h| h.1).max().unwrap();
        assert!(seen >= 5, "seen {seen}");
        let before = wall(&m, 0.4);
        assert!(before > 0);
        // two readings without echo (dropouts) just after: the wall stays
        m.insert_no_echo(0.5, v(0.0, 0.0), v(1.0, 0.0), H, 5.0);
        assert!(wall(&m, 0.5) > 0, "a surface seen again and again 0.1 s ago is kept");
        // long after its last echo it is carved, and with the keeping off at once
        let mut late = m.clone();
        late.insert_no_echo(2.5, v(0.0, 0.0), v(1.0, 0.0), H, 5.0);
        assert_eq!(wall(&late, 2.5), 0);
        let mut off = SonarMemory::new(
            Aabb { min: v(-10.0, -10.0), max: v(10.0, 10.0) },
            MemoryParams { no_echo_keeps_seen: 0, ..MemoryParams::default() },
        );
        see_wall(&mut off);
        assert!(wall(&off, 0.4) > 0);
        off.insert_no_echo(0.5, v(0.0, 0.0), v(1.0, 0.0), H, 5.0);
        assert_eq!(wall(&off, 0.5), 0);
    }

    #[test]
    fn an_echo_wholly_on_free_cells_wins_over_them() {
        // returns of 3.5 m from a row of rangers mark the band ahead free; then something
        // echoes at 2 m from the middle: its whole arc lies on free cells, and it wins
        let mut m = mem();
        for k in 0..21 {
            m.insert(0.0, v(0.0, -1.0 + 0.1 * k as f64), v(1.0, 0.0), H, Some(3.5));
        }
        m.insert(0.15, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert_eq!(m.stats().contradicted, 1);
        assert!(m.hits(0.15).iter().any(|p| (p.x - 2.0).abs() < 0.05 && p.y.abs() < 0.1), "the echo is kept");
        // an arc only partly on free cells: the free part is dropped as before
        let mut m = mem();
        m.insert(0.0, v(0.5, 0.0), v(1.0, 0.0), H, Some(3.5));
        let s0 = m.stats().suppressed;
        m.insert(0.1, v(0.0, 0.0), v(1.0, 0.0), H, Some(2.0));
        assert_eq!(m.stats().contradicted, 0);
        assert!(m.stats().suppressed > s0);
    }

    #[test]
    fn an_echo_explained_by_a_surface_seen_again_adds_no_phantoms() {
        // a post at (2, 0) seen from many places: confirmed
        let post = v(2.0, 0.0);
        let mut m = mem();
        let mut t = 0.0;
        for k in 0..12 {
            let apex = v(0.0, -0.3 + 0.05 * k as f64);
            m.insert(t, apex, (post - apex).normalized(), H, Some(apex.dist(post)));
            t += 0.05;
        }
        let seen = m.hits_near(t, post, 0.05).iter().map(|h| h.1).max().unwrap_or(0);
        assert!(seen >= m.params().explained_by, "confirmed {seen} times");
        // a new return whose arc passes the post adds nothing across the cone
        let before = m.hits(t).len();
        let apex = v(0.0, 0.8);
        m.insert(t, apex, (post - apex).normalized(), H, Some(apex.dist(post)));
        assert!(m.stats().explained >= 1);
        assert!(m.hits(t).len() <= before, "no new samples");
        // off: the arc is added
        let p = MemoryParams { explained_by: 0, ..Default::default() };
        let mut m2 = SonarMemory::new(Aabb { min: v(-10.0, -10.0), max: v(10.0, 10.0) }, p);
        m2.insert(0.0, apex, (post - apex).normalized(), H, Some(apex.dist(post)));
        assert!(m2.hits(0.0).len() > 10);
    }

    #[test]
    fn an_explained_return_still_confirms_a_tentative_hit_it_passes() {
        // a post at (2, 0) seen from the left, from many directions: confirmed
        let post = v(2.0, 0.0);
        let mut m = mem();
        let mut t = 0.0;
        for k in 0..9 {
            let apex = post + Vec2::from_angle((160.0 + 5.0 * k as f64).to_radians()) * 1.5;
            m.insert(t, apex, (post - apex).normalized(), H, Some(1.5));
            t += 0.05;
        }
        // a corner's tip at (2.3, 0), seen once from the right: a tentative hit
        let tip = v(2.3, 0.0);
        m.insert(t, v(3.3, 0.0), v(-1.0, 0.0), H, Some(1.0));
        let seen_at = |m: &SonarMemory, t: f64| m.hits_near(t, tip, 0.045).iter().map(|h| h.1).max();
        assert_eq!(seen_at(&m, t), Some(0));
        // returns from above whose arcs pass both the post and the tip are explained by
        // the post: they add no new hits ...
        let before = m.hits(t).len();
        let explained = m.stats().explained;
        for apex in [v(2.15, 1.5), v(2.15, 1.6)] {
            t += 0.05;
            m.insert(t, apex, v(0.0, -1.0), H, Some(apex.dist(tip)));
        }
        assert_eq!(m.stats().explained, explained + 2);
        assert!(m.hits(t).len() <= before, "no new hits");
        // ... but the tip's hit is seen again from elsewhere: confirmed, it outlives a
        // tentative one
        assert!(seen_at(&m, t).is_some_and(|s| s >= 1), "{:?}", seen_at(&m, t));
        let later = t + 2.0 * m.params().tentative_lifetime;
        assert!(seen_at(&m, later).is_some(), "still remembered at {later}");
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
        let p = MemoryParams::default();
        let post = v(2.0, 0.0);
        let near_post = |m: &SonarMemory, t: f64| m.hits(t).into_iter().filter(|q| q.dist(post) < 0.1).count();
        let far = |m: &SonarMemory, t: f64| m.hits(t).into_iter().filter(|q| q.dist(post) > 0.3).count();
        // seen from one place only: tentative, gone after tentative_lifetime
        let mut m = mem();
        for k in 0..5 {
            m.insert(0.1 * k as f64, v(0.0, 0.0), post, H, Some(2.0));
        }
        assert!(near_post(&m, 0.4) > 0);
        assert_eq!(m.hits(0.4 + p.tentative_lifetime + 0.01).len(), 0);
        // seen from three places: the arcs meet at the post, which is kept long; the rest of
        // the arcs (spill) is forgotten soon
        let mut m = mem();
        for (k, apex) in [v(0.0, 0.0), v(0.3, 0.25), v(0.3, -0.25)].into_iter().enumerate() {
            let d = post - apex;
            m.insert(0.1 * k as f64, apex, d, H, Some(d.norm()));
        }
        let spill = far(&m, 0.3);
        assert!(spill > 4, "spill at first");
        let t = 0.2 + p.once_lifetime + 0.01;
        assert!(near_post(&m, t) > 0, "the post is confirmed");
        // most of it (arcs from three places also cross by chance away from the post)
        assert!(far(&m, t) * 2 < spill, "spill forgotten: {} of {spill}", far(&m, t));
        assert!(near_post(&m, 0.2 + p.hit_lifetime - 1.0) > 0);
        assert_eq!(m.hits(0.2 + p.recall_lifetime + 1.0).len(), 0);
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
        let n = m.segments(t, &region, v(0.0, 0.0), false, &mut out);
        assert!(n >= 2, "{n} obstacles");
        // grouped by key, and no obstacle has hits of both walls
        let ids: Vec<u64> = out.iter().map(|s| s.0 >> 32).collect();
        assert!(ids.windows(2).all(|w| w[0] <= w[1]));
        for id in 0..n {
            let ys: Vec<f64> = out.iter().filter(|s| s.0 >> 32 == id).flat_map(|s| [s.1.y, s.2.y]).collect();
            assert!(ys.iter().all(|&y| y > 0.5) || ys.iter().all(|&y| y < 0.5), "obstacle {id} spans both walls");
        }
        // simplified: fewer segments than hits
        assert!(out.len() < m.hits(t).len(), "{} segments for {} hits", out.len(), m.hits(t).len());
        // every hit within the simplify tolerance of a segment
        for p in m.hits(t) {
            let d = out.iter().map(|s| distance_point_segment(p, s.1, s.2)).fold(f64::INFINITY, f64::min);
            assert!(d <= m.params().simplify + 1e-9, "{p:?} {d}");
        }
        // the offset shifts everything
        let mut shifted = Vec::new();
        m.segments(t, &Aabb { min: v(7.0, 7.0), max: v(19.0, 15.0) }, v(10.0, 10.0), false, &mut shifted);
        assert_eq!(shifted.len(), out.len());
        for (a, b) in out.iter().zip(&shifted) {
            assert_eq!(b.0, a.0);
            assert!((b.1 - a.1 - v(10.0, 10.0)).norm() < 1e-9);
        }
    }

    #[test]
    fn simplification_keeps_every_vertex_within_tolerance() {
        let pts: Vec<Vec2> = (0..=10).map(|k| v(k as f64, if k == 5 { 0.5 } else { 0.0 })).collect();
        let mut out = Vec::new();
        simplify(&pts, 0.1, &mut out);
        assert_eq!(out, vec![v(0.0, 0.0), v(4.0, 0.0), v(5.0, 0.5), v(6.0, 0.0), v(10.0, 0.0)]);
        simplify(&pts, 1.0, &mut out);
        assert_eq!(out, vec![v(0.0, 0.0), v(10.0, 0.0)]);
        // a ragged chain: every vertex within eps of the result
        let ragged: Vec<Vec2> = (0..200).map(|k| v(k as f64 * 0.1, 0.03 * ((k * 7919) % 13) as f64 / 13.0)).collect();
        simplify(&ragged, 0.02, &mut out);
        assert!(out.len() < ragged.len());
        for p in &ragged {
            let d = out.windows(2).map(|w| distance_point_segment(*p, w[0], w[1])).fold(f64::INFINITY, f64::min);
            assert!(d <= 0.02 + 1e-12);
        }
        simplify(&pts[..1], 1.0, &mut out);
        assert_eq!(out.len(), 1);
    }
}
