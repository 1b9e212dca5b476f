//! Seeded random worlds for the benchmark's `random` suite.
//!
//! A world is `width` x `height` metres (default 40 x 20) with the start near the left wall
//! and the goal near the right one, at random heights. It holds:
//!
//! - **barriers**: walls across the whole world, 0.4 m thick, each with a few gaps, the only
//!   ways through. Each gap is sized for one *class*: the configurations from a chosen one
//!   down to the narrowest fit it, the wider ones do not. A class's width lies where the
//!   paper's Table 1 and plain geometry agree: above both `2 fit_half_gap(s)` (Table 1 with
//!   the scenario's coefficients) and `2 s` for its widest configuration `s`, below both for
//!   the next wider one (with the default robot and coefficients: T over 1.104 m, d
//!   0.808-0.890 m, L 0.573-0.590 m; 0.01 m kept from each bound). The class of each gap is
//!   drawn among the allowed configurations, so every barrier has a gap the narrowest fits.
//! - **clutter**: random convex polygons (3 to 7 vertices, 0.5-1.6 m in radius) placed
//!   until they cover `density` of the world's area, none within 1 m of a barrier (so the
//!   gaps stay as drawn), within 1 m plus the widest half-width of the start or goal, or
//!   touching another one's box.
//!
//! Each world is checked with the reference planner ([`crate::baselines::reference::shortest_path`],
//! length objective) for the configuration set used, and with [`RandomSpec::bodies`] also
//! with the body-aware reference ([`crate::baselines::body_reference::body_path`]: the real
//! bodies, turning in place and driving straight, can reach the goal); a world that fails
//! is drawn again (the next attempt of the same random stream), so every world returned is
//! solvable. The same spec and seed give the same world on every machine.

use crate::baselines::body_reference::{body_path, BodyReferenceOptions};
use crate::baselines::reference::{shortest_path, ReferenceOptions};
use crate::geometry::{signed_area2, Aabb, Vec2};
use crate::planning::field::fit_half_gap;
use crate::planning::params::PlannerParams;
use crate::scenario::Scenario;
use crate::world::robot::Robot;
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomSpec {
    /// World width, metres. Default 40.
    pub width: f64,
    /// World height, metres. Default 20.
    pub height: f64,
    /// Fraction of the world's area covered by clutter polygons. Default 0.10.
    pub density: f64,
    /// The allowed configurations of the default robot, the first the initial one.
    /// Default T, d, L.
    pub configurations: Vec<String>,
    /// Barriers across the world. Default 2.
    pub barriers: usize,
    /// Gaps per barrier. Default 3.
    pub gaps_per_barrier: usize,
    /// Attempts before giving up. Default 100.
    pub max_attempts: usize,
    /// Fraction of the clutter drawn as discs (regular 16-gons of radius 0.3-0.9 m), the
    /// rest as convex polygons. Default 0.
    pub discs: f64,
    /// Keep only worlds the robot's real bodies can cross, by the body-aware reference
    /// with its default options (a world its search budget does not settle counts as not
    /// solvable): a disc of a configuration's half-width passes where its longer body
    /// cannot turn. Default false (the discs' check only, which is much faster).
    pub bodies: bool,
}

impl Default for RandomSpec {
    fn default() -> Self {
        RandomSpec {
            width: 40.0,
            height: 20.0,
            density: 0.10,
            configurations: vec!["T".into(), "d".into(), "L".into()],
            barriers: 2,
            gaps_per_barrier: 3,
            max_attempts: 100,
            discs: 0.0,
            bodies: false,
        }
    }
}

/// A generated world.
#[derive(Clone, Debug)]
pub struct RandomWorld {
    /// The scenario (default robot and planner coefficients).
    pub scenario: Scenario,
    /// The reference planner's shortest path length over the allowed configurations.
    pub optimal_length: f64,
    /// The body-aware reference's path length, when [`RandomSpec::bodies`] asked for it.
    pub body_length: Option<f64>,
    /// Which attempt gave it (1 = the first draw was solvable).
    pub attempts: usize,
    /// The clutter's share of the world's area.
    pub actual_density: f64,
    /// The gap widths of each barrier, bottom to top, with the configuration class
    /// (the widest configuration that fits).
    pub gaps: Vec<Vec<(f64, String)>>,
}

/// The gap widths (lower, upper) in which configurations `s` fits and `wider` (if any) does
/// not, by both Table 1 and geometry, keeping `margin` from each bound; the upper bound of
/// the widest class is `lower + 1`. Falls back to Table 1 alone when the two leave no room.
pub fn passage_band(s: f64, wider: Option<f64>, p: &PlannerParams, margin: f64) -> (f64, f64) {
    let lo = (2.0 * fit_half_gap(s, p)).max(2.0 * s) + margin;
    match wider {
        None => (lo, lo + 1.0),
        Some(w) => {
            let hi = (2.0 * fit_half_gap(w, p)).min(2.0 * w) - margin;
            if hi > lo {
                (lo, hi)
            } else {
                let (a, b) = (2.0 * fit_half_gap(s, p) + margin, 2.0 * fit_half_gap(w, p) - margin);
                (a, b.max(a))
            }
        }
    }
}

/// FNV-1a of a text, for seeding.
fn fnv(s: &str) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn f(x: f64) -> String {
    format!("{x:?}")
}

/// A random convex polygon about `c`.
fn convex(rng: &mut impl Rng, c: Vec2) -> Vec<Vec2> {
    let n = rng.gen_range(3..=7usize);
    let r = rng.gen_range(0.5..1.6);
    let mut angles: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
    angles.sort_by(f64::total_cmp);
    // spread them: at least a quarter of the even spacing apart
    let min_gap = std::f64::consts::TAU / n as f64 * 0.25;
    for i in 1..n {
        if angles[i] - angles[i - 1] < min_gap {
            angles[i] = angles[i - 1] + min_gap;
        }
    }
    let pts: Vec<Vec2> = angles
        .iter()
        .take_while(|&&a| a < angles[0] + std::f64::consts::TAU - min_gap)
        .map(|&a| c + Vec2::from_angle(a) * (r * rng.gen_range(0.75..1.0)))
        .collect();
    hull(pts)
}

/// A disc about `c` of radius 0.3-0.9 m, as a regular 16-gon.
fn disc(rng: &mut impl Rng, c: Vec2) -> Vec<Vec2> {
    let r = rng.gen_range(0.3..0.9);
    (0..16).map(|k| c + Vec2::from_angle(std::f64::consts::TAU * k as f64 / 16.0) * r).collect()
}

/// Convex hull (Andrew's monotone chain), counter-clockwise.
fn hull(mut p: Vec<Vec2>) -> Vec<Vec2> {
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut h: Vec<Vec2> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> =
            if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while h.len() >= start + 2 && (h[h.len() - 1] - h[h.len() - 2]).cross(q - h[h.len() - 2]) <= 1e-12 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Draws the world of `spec` for `seed`, named `name`.
pub fn generate(spec: &RandomSpec, seed: u64, name: &str) -> Result<RandomWorld, String> {
    let layout = Layout::new(spec)?;
    let mut rng = stream(spec, seed);
    for attempt in 1..=spec.max_attempts.max(1) {
        let draft = layout.draw(&mut rng);
        let text = layout.scenario_text(name, seed, attempt, &draft);
        let Ok(sc) = Scenario::from_toml(&text, name) else { continue };
        let Some(p) = shortest_path(&sc, &ReferenceOptions::default()) else { continue };
        let body_length = match spec.bodies {
            true => match body_path(&sc, &BodyReferenceOptions::default()) {
                Ok(b) => Some(b.length),
                Err(_) => continue,
            },
            false => None,
        };
        return Ok(RandomWorld {
            scenario: sc,
            optimal_length: p.length,
            body_length,
            attempts: attempt,
            actual_density: draft.area / (layout.w * layout.h),
            gaps: draft.gaps,
        });
    }
    Err(format!("no solvable world in {} attempts", spec.max_attempts))
}

/// A barrier's thickness, metres.
const THICK: f64 = 0.4;

/// The random stream of `spec` and `seed`: seeded from both, so that another spec gives
/// another world for the same seed.
fn stream(spec: &RandomSpec, seed: u64) -> rand_chacha::ChaCha8Rng {
    let (w, h) = (spec.width, spec.height);
    let mut key = format!("{}|{}|{}|{}|{}|{}", w, h, spec.density, spec.configurations.join(","), spec.barriers, seed);
    if spec.discs > 0.0 {
        key.push_str(&format!("|discs {}", spec.discs));
    }
    rand_chacha::ChaCha8Rng::seed_from_u64(fnv(&key) ^ seed.wrapping_mul(0x9E3779B97F4A7C15))
}

/// What every attempt of a spec draws from: the spec, the world's size, the gap width
/// band of each class (lower, upper, class name; widest class first) and the widest
/// configuration's half-width.
struct Layout<'a> {
    spec: &'a RandomSpec,
    w: f64,
    h: f64,
    bands: Vec<(f64, f64, String)>,
    widest: f64,
}

/// One attempt's world: the start, the goal, the obstacles (barriers' walls, then
/// clutter), each barrier's gaps (width and class, bottom to top) and x, and the
/// clutter's area.
struct Draft {
    start: Vec2,
    goal: Vec2,
    obstacles: Vec<Vec<Vec2>>,
    gaps: Vec<Vec<(f64, String)>>,
    barrier_x: Vec<f64>,
    area: f64,
}

impl<'a> Layout<'a> {
    /// Checks `spec` (configurations of the default robot, density, discs, size) and
    /// sizes the gap classes by [`passage_band`] with the default coefficients.
    fn new(spec: &'a RandomSpec) -> Result<Self, String> {
        let robot = Robot::default();
        let params = PlannerParams::default();
        let mut confs = Vec::new();
        for n in &spec.configurations {
            confs.push(robot.get(n).ok_or_else(|| format!("unknown configuration '{n}'"))?.clone());
        }
        if confs.is_empty() {
            return Err("no configurations".into());
        }
        if !(spec.density.is_finite() && (0.0..0.5).contains(&spec.density)) {
            return Err(format!("density must be in [0, 0.5), got {}", spec.density));
        }
        if !(spec.discs.is_finite() && (0.0..=1.0).contains(&spec.discs)) {
            return Err(format!("discs must be in [0, 1], got {}", spec.discs));
        }
        let (w, h) = (spec.width, spec.height);
        if !(w >= 12.0 && h >= 6.0 && w.is_finite() && h.is_finite()) {
            return Err("the world must be at least 12 x 6 m".into());
        }
        // classes, widest first
        let mut by_width: Vec<usize> = (0..confs.len()).collect();
        by_width.sort_by(|&a, &b| confs[b].half_width.total_cmp(&confs[a].half_width));
        let bands = by_width
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let wider = (k > 0).then(|| confs[by_width[k - 1]].half_width);
                let (lo, hi) = passage_band(confs[c].half_width, wider, &params, 0.01);
                (lo, hi, confs[c].name.clone())
            })
            .collect();
        Ok(Layout { spec, w, h, bands, widest: confs[by_width[0]].half_width })
    }

    /// One attempt: the start and goal heights, the barriers, then the clutter.
    fn draw(&self, rng: &mut impl Rng) -> Draft {
        let (w, h) = (self.w, self.h);
        let start = Vec2::new(2.0, rng.gen_range(3.0..h - 3.0));
        let goal = Vec2::new(w - 2.0, rng.gen_range(3.0..h - 3.0));
        let mut d = Draft { start, goal, obstacles: Vec::new(), gaps: Vec::new(), barrier_x: Vec::new(), area: 0.0 };
        for k in 0..self.spec.barriers {
            let x = w * (k + 1) as f64 / (self.spec.barriers + 1) as f64 + rng.gen_range(-1.0..1.0);
            d.barrier_x.push(x);
            let gaps = self.gaps(rng);
            let mut y0 = 0.0;
            for g in &gaps {
                let y1 = g.0 - g.1 / 2.0;
                d.obstacles.push(wall(x, y0, y1));
                y0 = g.0 + g.1 / 2.0;
            }
            d.obstacles.push(wall(x, y0, h));
            d.gaps.push(gaps.iter().map(|g| (g.1, g.2.clone())).collect::<Vec<_>>());
        }
        self.clutter(rng, &mut d);
        d
    }

    /// A barrier's gaps, bottom to top, as (centre, width, class): each of a class drawn
    /// among the bands and a width in its band, at a centre that keeps 2 m from the others.
    fn gaps(&self, rng: &mut impl Rng) -> Vec<(f64, f64, String)> {
        let h = self.h;
        let mut gaps: Vec<(f64, f64, String)> = Vec::new();
        let mut tries = 0;
        while gaps.len() < self.spec.gaps_per_barrier.max(1) && tries < 1000 {
            tries += 1;
            let (lo, hi, cls) = &self.bands[rng.gen_range(0..self.bands.len())];
            let width = if hi > lo { rng.gen_range(*lo..*hi) } else { *lo };
            let y = rng.gen_range(1.5 + width / 2.0..h - 1.5 - width / 2.0);
            if gaps.iter().all(|g| (g.0 - y).abs() - (g.1 + width) / 2.0 >= 2.0) {
                gaps.push((y, width, cls.clone()));
            }
        }
        gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        gaps
    }

    /// Clutter polygons (discs for the spec's share of them) until they cover the spec's
    /// density: inside the world, 1 m off every barrier (the gaps stay as drawn), off the
    /// start and goal by 1 m plus the widest half-width, apart from each other's boxes.
    fn clutter(&self, rng: &mut impl Rng, d: &mut Draft) {
        let (w, h, spec) = (self.w, self.h, self.spec);
        let target = spec.density * w * h;
        let mut boxes: Vec<Aabb> = Vec::new();
        let keep_off = self.widest + 1.0;
        let mut tries = 0;
        while d.area < target && tries < 20_000 {
            tries += 1;
            let c = Vec2::new(rng.gen_range(3.0..w - 3.0), rng.gen_range(0.5..h - 0.5));
            let poly =
                if spec.discs > 0.0 && rng.gen_bool(spec.discs.min(1.0)) { disc(rng, c) } else { convex(rng, c) };
            if poly.len() < 3 || signed_area2(&poly).abs() < 0.1 {
                continue;
            }
            let b = Aabb::of_points(&poly);
            let inside = b.min.x > 0.3 && b.min.y > 0.3 && b.max.x < w - 0.3 && b.max.y < h - 0.3;
            let off_barriers = d.barrier_x.iter().all(|&x| b.max.x < x - 1.0 || b.min.x > x + THICK + 1.0);
            let off_ends = !b.inflated(keep_off).contains(d.start) && !b.inflated(keep_off).contains(d.goal);
            let apart = boxes.iter().all(|o| !o.inflated(0.1).overlaps(&b));
            if inside && off_barriers && off_ends && apart {
                d.area += signed_area2(&poly).abs() / 2.0;
                boxes.push(b);
                d.obstacles.push(poly);
            }
        }
    }

    /// The scenario file of attempt `attempt`'s draft `d`, named `name`; its description
    /// gives the seed, the attempt, the clutter's density and the gaps.
    fn scenario_text(&self, name: &str, seed: u64, attempt: usize, d: &Draft) -> String {
        let (w, h, spec) = (self.w, self.h, self.spec);
        let mut text = String::new();
        writeln!(text, "name = \"{name}\"").unwrap();
        let classes: Vec<String> = d
            .gaps
            .iter()
            .map(|g| g.iter().map(|(wd, c)| format!("{c} {wd:.3}")).collect::<Vec<_>>().join(", "))
            .collect();
        writeln!(
            text,
            "description = \"random world, seed {seed}, attempt {attempt}: clutter density {:.3} (asked {}), gaps {}\"",
            d.area / (w * h),
            spec.density,
            classes.join(" | ")
        )
        .unwrap();
        writeln!(text, "bounds = [0.0, 0.0, {}, {}]", f(w), f(h)).unwrap();
        writeln!(text, "start = [{}, {}]", f(d.start.x), f(d.start.y)).unwrap();
        writeln!(text, "goal = [{}, {}]", f(d.goal.x), f(d.goal.y)).unwrap();
        let names: Vec<String> = spec.configurations.iter().map(|c| format!("\"{c}\"")).collect();
        writeln!(text, "configurations = [{}]", names.join(", ")).unwrap();
        for o in &d.obstacles {
            let pts: Vec<String> = o.iter().map(|p| format!("[{}, {}]", f(p.x), f(p.y))).collect();
            writeln!(text, "\n[[obstacles]]\npoints = [{}]", pts.join(", ")).unwrap();
        }
        text
    }
}

/// A piece of a barrier at `x`, from `y0` up to `y1`.
fn wall(x: f64, y0: f64, y1: f64) -> Vec<Vec2> {
    vec![Vec2::new(x, y0), Vec2::new(x + THICK, y0), Vec2::new(x + THICK, y1), Vec2::new(x, y1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_with_the_default_robot() {
        let p = PlannerParams::default();
        let (t, d, l) = (0.45, 0.30, 0.18);
        let (lo, _) = passage_band(t, None, &p, 0.01);
        assert!((lo - 1.104).abs() < 1e-3, "T {lo}");
        let (lo, hi) = passage_band(d, Some(t), &p, 0.01);
        assert!((lo - 0.808).abs() < 1e-3 && (hi - 0.89).abs() < 1e-9, "d {lo} {hi}");
        let (lo, hi) = passage_band(l, Some(d), &p, 0.01);
        assert!((lo - 0.573).abs() < 1e-3 && (hi - 0.59).abs() < 1e-9, "L {lo} {hi}");
        // in the band: the class fits by both rules, the wider one by neither
        for (s, wider) in [(d, t), (l, d)] {
            let (lo, hi) = passage_band(s, Some(wider), &p, 0.01);
            for g in [lo, (lo + hi) / 2.0, hi] {
                assert!(crate::planning::field::fits_gap(g, s, &p) && g > 2.0 * s);
                assert!(!crate::planning::field::fits_gap(g, wider, &p) && g < 2.0 * wider);
            }
        }
    }

    #[test]
    fn same_seed_same_world_and_every_world_is_solvable() {
        let spec = RandomSpec::default();
        let a = generate(&spec, 3, "r").unwrap();
        let b = generate(&spec, 3, "r").unwrap();
        assert_eq!(a.scenario.to_toml(), b.scenario.to_toml());
        let c = generate(&spec, 4, "r").unwrap();
        assert_ne!(a.scenario.to_toml(), c.scenario.to_toml());
        for seed in 0..4 {
            for density in [0.0, 0.05, 0.15] {
                let spec = RandomSpec { density, ..RandomSpec::default() };
                let rw = generate(&spec, seed, "r").unwrap();
                assert!(rw.optimal_length > 30.0 && rw.optimal_length.is_finite());
                assert!(rw.actual_density >= density * 0.8, "{} of {density}", rw.actual_density);
                assert_eq!(rw.gaps.len(), 2);
                // the world round-trips through its TOML
                let back = Scenario::from_toml(&rw.scenario.to_toml(), "back").unwrap();
                assert_eq!(back.world.obstacles.len(), rw.scenario.world.obstacles.len());
            }
        }
    }
}
