//! Real-coded adaptive genetic algorithm (paper section 2.3, eqs. 8 and 9) that maximises a fitness closure.
#![deny(missing_docs)]

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How Pc and Pm are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GaMode {
    /// Eq. 8 for Pc, and eq. 9 in its corrected form (see docs/paper-notes.md) for Pm:
    /// rates fall linearly from `pc1`/`pm1` at `f_av` to `pc2`/`pm2` at `f_max`.
    #[default]
    Adaptive,
    /// Eq. 8 for Pc, and eq. 9 exactly as printed for Pm: `pm2` at `f_av`,
    /// rising to `pm1` at `f_max` (discontinuous at `f_av`). Kept for comparison.
    Printed,
    /// A simple GA with fixed rates `simple_pc` and `simple_pm`.
    Simple,
}

/// Parameters of the genetic algorithm. Missing fields deserialize to their defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaParams {
    /// How Pc and Pm are chosen. Default: [`GaMode::Adaptive`].
    pub mode: GaMode,
    /// Number of individuals (at least 1 is used). Default: `30`.
    pub population: usize,
    /// Maximum number of generations after the initial population. Default: `40`.
    pub max_generations: usize,
    /// Crossover rate for individuals at or below the average fitness (eq. 8). Default: `0.9`.
    pub pc1: f64,
    /// Crossover rate for the best individual (eq. 8). Default: `0.6`.
    pub pc2: f64,
    /// Mutation rate for individuals below the average fitness (eq. 9). Default: `0.1`.
    pub pm1: f64,
    /// Mutation rate for the best individual (corrected eq. 9). Default: `0.001`.
    pub pm2: f64,
    /// Fixed crossover probability in [`GaMode::Simple`]. Default: `0.8`.
    pub simple_pc: f64,
    /// Fixed per-gene mutation probability in [`GaMode::Simple`]. Default: `0.05`.
    pub simple_pm: f64,
    /// Number of best individuals copied unchanged (and not re-evaluated) into the
    /// next generation; clamped to `population`. Default: `1`.
    pub elite: usize,
    /// Tournament size for parent selection (at least 1 is used). Default: `2`.
    pub tournament: usize,
    /// Standard deviation of the Gaussian mutation, as a fraction of each gene's
    /// range `hi - lo`. Default: `0.1`.
    pub mutation_scale: f64,
    /// Stop as soon as the best fitness is `>= target`. Default: `None`.
    pub target_fitness: Option<f64>,
    /// Stop after this many consecutive generations without a strict improvement
    /// of the best fitness; `0` means never. Default: `15`.
    pub stall_generations: usize,
}

impl Default for GaParams {
    fn default() -> Self {
        Self {
            mode: GaMode::Adaptive,
            population: 30,
            max_generations: 40,
            pc1: 0.9,
            pc2: 0.6,
            pm1: 0.1,
            pm2: 0.001,
            simple_pc: 0.8,
            simple_pm: 0.05,
            elite: 1,
            tournament: 2,
            mutation_scale: 0.1,
            target_fitness: None,
            stall_generations: 15,
        }
    }
}

/// True when the population statistics are degenerate (converged population, or no
/// finite fitness at all): `f_max - f_avg` is not larger than a relative epsilon.
fn converged(f_avg: f64, f_max: f64) -> bool {
    let spread = f_max - f_avg;
    // A NaN spread (e.g. both infinite) counts as converged.
    spread.is_nan() || spread <= 4.0 * f64::EPSILON * f_max.abs().max(1.0)
}

/// Fraction `(x - f_avg) / (f_max - f_avg)` clamped to `[0, 1]`.
fn ratio(num: f64, f_avg: f64, f_max: f64) -> f64 {
    (num / (f_max - f_avg)).clamp(0.0, 1.0)
}

/// The adaptive schedule of Eqs. 8 and 9: `low` for a converged population, `high` for a
/// fitness `f` below the average, else `high` lowered toward `low` by the fraction
/// `num / (f_max - f_avg)` (clamped to `[0, 1]`).
fn adaptive(high: f64, low: f64, f: f64, num: f64, f_avg: f64, f_max: f64) -> f64 {
    if converged(f_avg, f_max) {
        low
    } else if f >= f_avg {
        high - (high - low) * ratio(num, f_avg, f_max)
    } else {
        high
    }
}

/// Eq. 8 with f' = the larger fitness of the two parents.
///
/// For [`GaMode::Adaptive`] and [`GaMode::Printed`],
/// `Pc1 - (Pc1-Pc2)(f' - f_av)/(f_max - f_av)` if `f' >= f_av`, else `Pc1`.
/// For [`GaMode::Simple`], the constant `simple_pc`.
///
/// Guard: when `f_max - f_avg` is NaN or at most a relative epsilon, i.e. a converged
/// population, Adaptive and Printed return `pc2`. The linear fraction is clamped to
/// `[0, 1]`, so `f' > f_max` also gives `pc2`.
pub fn crossover_probability(f_prime: f64, f_avg: f64, f_max: f64, p: &GaParams) -> f64 {
    match p.mode {
        GaMode::Simple => p.simple_pc,
        GaMode::Adaptive | GaMode::Printed => adaptive(p.pc1, p.pc2, f_prime, f_prime - f_avg, f_avg, f_max),
    }
}

/// Eq. 9, per-gene mutation probability of an individual of fitness `f`.
///
/// * [`GaMode::Adaptive`] (corrected form): `Pm1 - (Pm1-Pm2)(f - f_av)/(f_max - f_av)`
///   if `f >= f_av`, else `Pm1`: continuous, non-increasing in `f`, `Pm2` at `f_max`.
/// * [`GaMode::Printed`] (exactly as printed): `Pm1 - (Pm1-Pm2)(f_max - f)/(f_max - f_av)`
///   if `f >= f_av`, else `Pm1`: `Pm2` at `f_av`, `Pm1` at `f_max`.
/// * For [`GaMode::Simple`], the constant `simple_pm`.
///
/// Guard: when `f_max - f_avg` is NaN or at most a relative epsilon, i.e. a converged
/// population, Adaptive and Printed return `pm2`. The linear fraction is clamped to
/// `[0, 1]`.
pub fn mutation_probability(f: f64, f_avg: f64, f_max: f64, p: &GaParams) -> f64 {
    match p.mode {
        GaMode::Simple => p.simple_pm,
        GaMode::Adaptive | GaMode::Printed => {
            let num = if p.mode == GaMode::Adaptive { f - f_avg } else { f_max - f };
            adaptive(p.pm1, p.pm2, f, num, f_avg, f_max)
        }
    }
}

/// Outcome of [`optimize`] / [`optimize_seeded`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaResult {
    /// Best genome found (the best ever seen, not only in the last generation).
    pub best: Vec<f64>,
    /// Fitness of `best`; `-inf` if no finite fitness was ever seen.
    pub best_fitness: f64,
    /// Number of generations run after the initial population (0 if the initial
    /// population already met the target, or `max_generations` is 0).
    pub generations: usize,
    /// Exact number of calls made to the fitness closure.
    pub evaluations: usize,
    /// Best-so-far fitness after each generation; index 0 is the initial population,
    /// so the length is `generations + 1`. Non-decreasing.
    pub best_per_generation: Vec<f64>,
    /// Whether `best_fitness >= target_fitness` (false when there is no target).
    pub reached_target: bool,
}

/// Standard normal deviates by the Box-Muller transform, caching the second value.
struct Gauss {
    spare: Option<f64>,
}

impl Gauss {
    fn sample(&mut self, rng: &mut ChaCha8Rng) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - rng.gen::<f64>();
        let u2 = rng.gen::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// Uniform index in `0..n` (n >= 1), drawn through `u32` so it does not depend on the
/// width of `usize`.
fn index(rng: &mut ChaCha8Rng, n: usize) -> usize {
    rng.gen_range(0..n as u32) as usize
}

/// Maps a fitness value to the one the GA works with: non-finite becomes `-inf`.
fn sanitize(f: f64) -> f64 {
    if f.is_finite() {
        f
    } else {
        f64::NEG_INFINITY
    }
}

/// Maximises `fitness` over the box `bounds` (lo, hi per gene).
///
/// The genome has one real gene per entry of `bounds`; every individual ever
/// evaluated lies inside the box. The same `rng` state gives bit-identical results.
///
/// Algorithm, per generation:
/// 1. Statistics `f_av` (mean) and `f_max` over the *finite* fitness values of the
///    current population. Non-finite fitness (NaN, ±inf) is treated as `-inf`: such
///    individuals lose every tournament against finite ones and get `Pc1`/`Pm1`.
/// 2. The `elite` best individuals are copied unchanged, with their known fitness
///    (they are **not** re-evaluated).
/// 3. The rest is filled pairwise: two parents by tournament selection (size
///    `tournament`, with replacement, ties to the first drawn); with probability
///    [`crossover_probability`] (`f'` = the larger parent fitness) they are crossed by
///    BLX-0.5 (each child gene uniform in `[min - d/2, max + d/2]`, `d` = |gene
///    difference|, clamped to bounds), else copied. Each gene of a child is then
///    mutated with probability [`mutation_probability`] evaluated at the fitness of
///    the parent in the child's slot (child 1 ↔ parent 1, child 2 ↔ parent 2), by
///    adding `N(0, (mutation_scale * (hi - lo))²)` and clamping to bounds.
/// 4. Each new (non-elite) individual is evaluated exactly once.
///
/// Stops after `max_generations`, as soon as the best fitness is `>= target_fitness`
/// (checked on the initial population too), or after `stall_generations` generations
/// without strict improvement of the best.
///
/// Evaluation count: `population + generations * (population - elite)` (with
/// `population` at least 1 and `elite` clamped to `population`).
///
/// # Panics
/// If some bound is not finite or has `lo > hi`.
///
/// # Example
/// ```
/// use rand::SeedableRng;
/// use rand_chacha::ChaCha8Rng;
/// use shapeshift::planning::aga::{optimize, GaParams};
///
/// let mut rng = ChaCha8Rng::seed_from_u64(7);
/// let params = GaParams { max_generations: 100, stall_generations: 0, ..GaParams::default() };
/// // Maximum 3.0 at (1, -2).
/// let r = optimize(&[(-5.0, 5.0), (-5.0, 5.0)], &params, &mut rng, |x| {
///     3.0 - (x[0] - 1.0).powi(2) - (x[1] + 2.0).powi(2)
/// });
/// assert!((r.best[0] - 1.0).abs() < 0.05);
/// assert!((r.best[1] + 2.0).abs() < 0.05);
/// assert!(r.best_fitness > 2.99 && r.best_fitness <= 3.0);
/// assert_eq!(r.evaluations, 30 + 100 * 29);
/// ```
pub fn optimize<F: FnMut(&[f64]) -> f64>(
    bounds: &[(f64, f64)],
    params: &GaParams,
    rng: &mut ChaCha8Rng,
    fitness: F,
) -> GaResult {
    optimize_seeded(bounds, params, &[], rng, fitness)
}

/// Same as [`optimize`] but seeds part of the initial population with given genomes
/// (clamped to bounds), for warm starts.
///
/// The first `min(initial.len(), population)` individuals are the given genomes, in
/// order; the rest are drawn uniformly in the box. Extra genomes are ignored.
///
/// # Panics
/// If some bound is not finite or has `lo > hi`, or if a seed genome's length
/// differs from `bounds.len()`.
pub fn optimize_seeded<F: FnMut(&[f64]) -> f64>(
    bounds: &[(f64, f64)],
    params: &GaParams,
    initial: &[Vec<f64>],
    rng: &mut ChaCha8Rng,
    mut fitness: F,
) -> GaResult {
    let run = Shape::new(bounds, params);
    let (n, pop, elite) = (run.n, run.pop, run.elite);
    let mut gauss = Gauss { spare: None };

    // Flat genome buffers (`pop * n`) and fitness buffers, swapped each generation.
    let mut genes = run.initial_genes(initial, rng);
    let mut fit = vec![f64::NEG_INFINITY; pop];
    let mut next_genes = vec![0.0; pop * n];
    let mut next_fit = vec![f64::NEG_INFINITY; pop];
    let mut order: Vec<usize> = (0..pop).collect();
    let mut evaluations = evaluate(&genes, n, &mut fit, 0, &mut fitness);

    let mut best_idx = 0;
    for i in 1..pop {
        if fit[i] > fit[best_idx] {
            best_idx = i;
        }
    }
    let mut best = genes[best_idx * n..(best_idx + 1) * n].to_vec();
    let mut best_fitness = fit[best_idx];
    let mut history = Vec::with_capacity(params.max_generations + 1);
    history.push(best_fitness);

    let reached = |b: f64| params.target_fitness.is_some_and(|t| b >= t);
    let mut generations = 0;
    let mut stall = 0;

    while generations < params.max_generations && !reached(best_fitness) {
        let stats = finite_stats(&fit);
        run.copy_elite(&genes, &fit, &mut order, &mut next_genes, &mut next_fit);
        run.breed(&genes, &fit, stats, &mut next_genes, rng, &mut gauss);
        evaluations += evaluate(&next_genes, n, &mut next_fit, elite, &mut fitness);

        std::mem::swap(&mut genes, &mut next_genes);
        std::mem::swap(&mut fit, &mut next_fit);
        generations += 1;

        if let Some((i, f)) = improved_best(&fit, best_fitness) {
            best_fitness = f;
            best.copy_from_slice(&genes[i * n..(i + 1) * n]);
            stall = 0;
        } else {
            stall += 1;
        }
        history.push(best_fitness);
        if params.stall_generations > 0 && stall >= params.stall_generations {
            break;
        }
    }

    GaResult {
        best,
        best_fitness,
        generations,
        evaluations,
        best_per_generation: history,
        reached_target: reached(best_fitness),
    }
}

/// What a run of the GA is shaped by: the box, the settings, and the sizes taken from
/// them (genes per individual, population, elite, tournament).
struct Shape<'a> {
    bounds: &'a [(f64, f64)],
    params: &'a GaParams,
    n: usize,
    pop: usize,
    elite: usize,
    tour: usize,
}

impl<'a> Shape<'a> {
    /// The shape of a run over `bounds` with `params`: a population of at least one, the
    /// elite no larger than it, tournaments of at least one.
    ///
    /// # Panics
    /// If some bound is not finite or has `lo > hi`.
    fn new(bounds: &'a [(f64, f64)], params: &'a GaParams) -> Self {
        for (i, &(lo, hi)) in bounds.iter().enumerate() {
            assert!(lo.is_finite() && hi.is_finite() && lo <= hi, "aga: invalid bounds for gene {i}: ({lo}, {hi})");
        }
        let pop = params.population.max(1);
        Shape { bounds, params, n: bounds.len(), pop, elite: params.elite.min(pop), tour: params.tournament.max(1) }
    }

    /// The initial genomes, flat: the given ones (clamped to the box) first, then uniform
    /// draws in the box.
    fn initial_genes(&self, initial: &[Vec<f64>], rng: &mut ChaCha8Rng) -> Vec<f64> {
        let (n, bounds) = (self.n, self.bounds);
        let mut genes = vec![0.0; self.pop * n];
        for (i, ind) in genes.chunks_exact_mut(n.max(1)).take(self.pop).enumerate() {
            if let Some(seed) = initial.get(i) {
                assert_eq!(seed.len(), n, "aga: seed genome {i} has {} genes, bounds have {n}", seed.len());
                for ((g, &s), &(lo, hi)) in ind.iter_mut().zip(seed).zip(bounds) {
                    *g = s.clamp(lo, hi);
                }
            } else {
                for (g, &(lo, hi)) in ind.iter_mut().zip(bounds) {
                    *g = lo + rng.gen::<f64>() * (hi - lo);
                }
            }
        }
        genes
    }

    /// Elitism: the `elite` best of the population (ties to the lower index), copied
    /// unchanged with their fitness into the first slots of the next one.
    fn copy_elite(
        &self,
        genes: &[f64],
        fit: &[f64],
        order: &mut [usize],
        next_genes: &mut [f64],
        next_fit: &mut [f64],
    ) {
        let (n, elite) = (self.n, self.elite);
        if elite == 0 {
            return;
        }
        for (k, o) in order.iter_mut().enumerate() {
            *o = k;
        }
        order.sort_unstable_by(|&a, &b| fit[b].total_cmp(&fit[a]).then(a.cmp(&b)));
        for (slot, &src) in order[..elite].iter().enumerate() {
            next_genes[slot * n..(slot + 1) * n].copy_from_slice(&genes[src * n..(src + 1) * n]);
            next_fit[slot] = fit[src];
        }
    }

    /// The offspring, two at a time, into the slots after the elite: parents by
    /// tournament, crossed by BLX-0.5 with the crossover probability of the fitter
    /// parent, each child mutated with the mutation probability of the parent in its slot.
    /// `stats` are the population's `(f_avg, f_max)`.
    fn breed(
        &self,
        genes: &[f64],
        fit: &[f64],
        (f_avg, f_max): (f64, f64),
        next_genes: &mut [f64],
        rng: &mut ChaCha8Rng,
        gauss: &mut Gauss,
    ) {
        let (n, pop, params) = (self.n, self.pop, self.params);
        let mut slot = self.elite;
        while slot < pop {
            let a = tournament(fit, self.tour, rng);
            let b = tournament(fit, self.tour, rng);
            let (fa, fb) = (fit[a], fit[b]);
            let pc = crossover_probability(fa.max(fb), f_avg, f_max, params);
            let cross = rng.gen::<f64>() < pc;
            let two = slot + 1 < pop;
            let (head, tail) = next_genes.split_at_mut((slot + 1) * n);
            let c1 = &mut head[slot * n..];
            let c2 = if two { &mut tail[..n] } else { &mut tail[..0] };
            let pa = &genes[a * n..(a + 1) * n];
            let pb = &genes[b * n..(b + 1) * n];
            if cross {
                blend(pa, pb, c1, two.then_some(c2), self.bounds, rng);
            } else {
                c1.copy_from_slice(pa);
                if two {
                    c2.copy_from_slice(pb);
                }
            }
            let pm1 = mutation_probability(fa, f_avg, f_max, params);
            mutate(c1, self.bounds, pm1, params.mutation_scale, rng, gauss);
            if two {
                let pm2 = mutation_probability(fb, f_avg, f_max, params);
                mutate(c2, self.bounds, pm2, params.mutation_scale, rng, gauss);
            }
            slot += if two { 2 } else { 1 };
        }
    }
}

/// BLX-0.5 crossover of parents `pa` and `pb` into `c1` (and `c2` when there is a second
/// slot): each child gene uniform in `[min - d/2, max + d/2]`, `d` the parents' gene
/// difference, clamped to the box; the draws go gene by gene, child 1 before child 2.
fn blend(
    pa: &[f64],
    pb: &[f64],
    c1: &mut [f64],
    mut c2: Option<&mut [f64]>,
    bounds: &[(f64, f64)],
    rng: &mut ChaCha8Rng,
) {
    for j in 0..pa.len() {
        let (lo, hi) = bounds[j];
        let (x, y) = (pa[j], pb[j]);
        let (mn, mx) = if x <= y { (x, y) } else { (y, x) };
        let ext = 0.5 * (mx - mn);
        let (l, h) = (mn - ext, mx + ext);
        c1[j] = (l + rng.gen::<f64>() * (h - l)).clamp(lo, hi);
        if let Some(c2) = c2.as_deref_mut() {
            c2[j] = (l + rng.gen::<f64>() * (h - l)).clamp(lo, hi);
        }
    }
}

/// The mean and the largest of the finite fitness values (`-inf` for both when none is
/// finite).
fn finite_stats(fit: &[f64]) -> (f64, f64) {
    let (mut sum, mut count, mut f_max) = (0.0, 0usize, f64::NEG_INFINITY);
    for &f in fit {
        if f.is_finite() {
            sum += f;
            count += 1;
            f_max = f_max.max(f);
        }
    }
    let f_avg = if count > 0 { sum / count as f64 } else { f64::NEG_INFINITY };
    (f_avg, f_max)
}

/// Evaluates the individuals from slot `from` on (genomes of `n` genes in `genes`) into
/// `fit`, once each; returns how many were evaluated.
fn evaluate<F: FnMut(&[f64]) -> f64>(genes: &[f64], n: usize, fit: &mut [f64], from: usize, fitness: &mut F) -> usize {
    for (i, f) in fit.iter_mut().enumerate().skip(from) {
        *f = sanitize(fitness(&genes[i * n..(i + 1) * n]));
    }
    fit.len() - from.min(fit.len())
}

/// The fittest individual (the first of equals), if it is fitter than `best`: its index
/// and fitness.
fn improved_best(fit: &[f64], mut best: f64) -> Option<(usize, f64)> {
    let mut found = None;
    for (i, &f) in fit.iter().enumerate() {
        if f > best {
            best = f;
            found = Some((i, f));
        }
    }
    found
}

/// Tournament selection: `k` uniform draws with replacement, the fittest wins (ties
/// to the first drawn).
fn tournament(fit: &[f64], k: usize, rng: &mut ChaCha8Rng) -> usize {
    let mut win = index(rng, fit.len());
    for _ in 1..k {
        let c = index(rng, fit.len());
        if fit[c] > fit[win] {
            win = c;
        }
    }
    win
}

/// Per-gene Gaussian mutation with probability `pm`, clamped to bounds.
fn mutate(child: &mut [f64], bounds: &[(f64, f64)], pm: f64, scale: f64, rng: &mut ChaCha8Rng, gauss: &mut Gauss) {
    for (g, &(lo, hi)) in child.iter_mut().zip(bounds) {
        if rng.gen::<f64>() < pm {
            *g = (*g + gauss.sample(rng) * scale * (hi - lo)).clamp(lo, hi);
        }
    }
}

/// Benchmark functions (minimisation forms) and a helper comparing GA modes on them.
pub mod test_functions {
    use super::{optimize_seeded, GaMode, GaParams};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use serde::{Deserialize, Serialize};
    use std::f64::consts::TAU;

    /// Rastrigin function `10 n + Σ (x_i² - 10 cos(2π x_i))`, to minimise.
    ///
    /// Global minimum `0` at the origin; many local minima near integer points.
    /// Usual domain `[-5.12, 5.12]^n`. Maximise `-rastrigin(x)` with the GA.
    pub fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64 + x.iter().map(|&v| v * v - 10.0 * (TAU * v).cos()).sum::<f64>()
    }

    /// Schaffer's F6 function `0.5 + (sin²(√r²) - 0.5) / (1 + 0.001 r²)²` with
    /// `r² = Σ x_i²` (the usual 2-D form for two genes), to minimise.
    ///
    /// Global minimum `0` at the origin, surrounded by concentric rings of local
    /// minima; the first ring, at `r ≈ π`, has value `≈ 0.00972`. Usual domain
    /// `[-100, 100]^2`. Maximise `-schaffer_f6(x)` with the GA.
    pub fn schaffer_f6(x: &[f64]) -> f64 {
        let r2: f64 = x.iter().map(|v| v * v).sum();
        let s = r2.sqrt().sin();
        let d = 1.0 + 0.001 * r2;
        0.5 + (s * s - 0.5) / (d * d)
    }

    /// One line of a [`compare_on_seeded`] table.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct CompareRow {
        /// Name of the problem, as given.
        pub problem: String,
        /// GA mode of this row.
        pub mode: GaMode,
        /// Number of runs.
        pub runs: usize,
        /// Runs whose best fitness reached the target within the budget.
        pub successes: usize,
        /// Median generations over successful runs (NaN if none).
        pub median_generations: f64,
        /// Median fitness evaluations over successful runs (NaN if none).
        pub median_evaluations: f64,
        /// Median wall time of one run in microseconds, over all runs (NaN if none).
        pub median_time_us: f64,
        /// Median of the best fitness each run ended with, over all runs (stopping at the
        /// target ends a run early, so this is at least the target for successful runs).
        pub median_best_fitness: f64,
    }

    /// Median (mean of the two middle values for an even count); NaN when empty.
    fn median(v: &mut [f64]) -> f64 {
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_unstable_by(f64::total_cmp);
        let m = v.len() / 2;
        if v.len() % 2 == 1 {
            v[m]
        } else {
            0.5 * (v[m - 1] + v[m])
        }
    }

    /// Runs the GA `runs` times for each of `modes` on `fitness` (maximised) with
    /// `target_fitness = Some(target)`, `initial` as the given part of every initial
    /// population (as `optimize_seeded`; empty for none) and the other settings from
    /// `params`.
    ///
    /// Run `r` of every mode uses `ChaCha8Rng::seed_from_u64(seed + r)` (wrapping),
    /// so modes are compared on the same seeds. One row per mode, in order of `modes`.
    #[allow(clippy::too_many_arguments)]
    pub fn compare_on_seeded<F: Fn(&[f64]) -> f64>(
        problem: &str,
        bounds: &[(f64, f64)],
        initial: &[Vec<f64>],
        target: f64,
        params: &GaParams,
        modes: &[GaMode],
        runs: usize,
        seed: u64,
        fitness: F,
    ) -> Vec<CompareRow> {
        modes
            .iter()
            .map(|&mode| {
                let p = GaParams { mode, target_fitness: Some(target), ..params.clone() };
                let (mut gens, mut evals, mut times, mut bests) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                for r in 0..runs {
                    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(r as u64));
                    let t0 = std::time::Instant::now();
                    let res = optimize_seeded(bounds, &p, initial, &mut rng, &fitness);
                    times.push(t0.elapsed().as_secs_f64() * 1e6);
                    bests.push(res.best_fitness);
                    if res.reached_target {
                        gens.push(res.generations as f64);
                        evals.push(res.evaluations as f64);
                    }
                }
                CompareRow {
                    problem: problem.to_string(),
                    mode,
                    runs,
                    successes: gens.len(),
                    median_generations: median(&mut gens),
                    median_evaluations: median(&mut evals),
                    median_time_us: median(&mut times),
                    median_best_fitness: median(&mut bests),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::test_functions::{compare_on_seeded, rastrigin, schaffer_f6};
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng;

    fn params(mode: GaMode) -> GaParams {
        GaParams { mode, ..GaParams::default() }
    }

    const F_AVG: f64 = 2.0;
    const F_MAX: f64 = 5.0;

    #[test]
    fn defaults_match_the_paper() {
        let p = GaParams::default();
        assert_eq!(p.mode, GaMode::Adaptive);
        assert_eq!((p.population, p.max_generations), (30, 40));
        assert_eq!((p.pc1, p.pc2, p.pm1, p.pm2), (0.9, 0.6, 0.1, 0.001));
        assert_eq!((p.simple_pc, p.simple_pm), (0.8, 0.05));
        assert_eq!((p.elite, p.tournament, p.stall_generations), (1, 2, 15));
        assert_eq!(p.mutation_scale, 0.1);
        assert_eq!(p.target_fitness, None);
    }

    #[test]
    fn serde_defaults_and_lowercase_mode() {
        let p: GaParams = serde_json::from_str(r#"{"mode":"printed","population":12}"#).unwrap();
        assert_eq!(p.mode, GaMode::Printed);
        assert_eq!(p.population, 12);
        assert_eq!(p.max_generations, 40);
        let p: GaParams = toml::from_str("").unwrap();
        assert_eq!(p, GaParams::default());
        assert_eq!(serde_json::to_string(&GaMode::Simple).unwrap(), r#""simple""#);
    }

    #[test]
    fn adaptive_rates_continuous_at_f_avg() {
        let p = params(GaMode::Adaptive);
        let below = F_AVG - 1e-9;
        assert_relative_eq!(mutation_probability(below, F_AVG, F_MAX, &p), p.pm1);
        assert_relative_eq!(mutation_probability(F_AVG, F_AVG, F_MAX, &p), p.pm1);
        assert_relative_eq!(mutation_probability(F_AVG + 1e-9, F_AVG, F_MAX, &p), p.pm1, epsilon = 1e-9);
        assert_relative_eq!(crossover_probability(below, F_AVG, F_MAX, &p), p.pc1);
        assert_relative_eq!(crossover_probability(F_AVG, F_AVG, F_MAX, &p), p.pc1);
        assert_relative_eq!(crossover_probability(F_AVG + 1e-9, F_AVG, F_MAX, &p), p.pc1, epsilon = 1e-9);
    }

    #[test]
    fn adaptive_rates_non_increasing_above_f_avg() {
        let p = params(GaMode::Adaptive);
        let (mut last_m, mut last_c) = (f64::INFINITY, f64::INFINITY);
        for k in 0..=100 {
            let f = F_AVG + (F_MAX - F_AVG) * k as f64 / 100.0;
            let m = mutation_probability(f, F_AVG, F_MAX, &p);
            let c = crossover_probability(f, F_AVG, F_MAX, &p);
            assert!(m <= last_m && c <= last_c, "not monotone at f = {f}");
            assert!((p.pm2..=p.pm1).contains(&m) && (p.pc2..=p.pc1).contains(&c));
            (last_m, last_c) = (m, c);
        }
        // Midpoint is the mean of the two rates.
        let mid = 0.5 * (F_AVG + F_MAX);
        assert_relative_eq!(mutation_probability(mid, F_AVG, F_MAX, &p), 0.5 * (p.pm1 + p.pm2));
        assert_relative_eq!(crossover_probability(mid, F_AVG, F_MAX, &p), 0.5 * (p.pc1 + p.pc2));
    }

    #[test]
    fn adaptive_rates_at_f_max() {
        let p = params(GaMode::Adaptive);
        assert_relative_eq!(mutation_probability(F_MAX, F_AVG, F_MAX, &p), p.pm2);
        assert_relative_eq!(crossover_probability(F_MAX, F_AVG, F_MAX, &p), p.pc2);
        assert_relative_eq!(crossover_probability(F_MAX, F_AVG, F_MAX, &p), 0.6);
        assert_relative_eq!(mutation_probability(F_MAX, F_AVG, F_MAX, &p), 0.001);
    }

    #[test]
    fn converged_population_guard() {
        for mode in [GaMode::Adaptive, GaMode::Printed] {
            let p = params(mode);
            for (f, avg, max) in [
                (3.0, 3.0, 3.0),
                (3.0, 3.0, 3.0 + 1e-17),
                (-1e12, -1e12, -1e12),
                (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
                (0.0, f64::NAN, f64::NAN),
            ] {
                assert_eq!(mutation_probability(f, avg, max, &p), p.pm2, "{mode:?}");
                assert_eq!(crossover_probability(f, avg, max, &p), p.pc2, "{mode:?}");
            }
        }
    }

    #[test]
    fn printed_eq9_differs_from_adaptive() {
        let pa = params(GaMode::Adaptive);
        let pp = params(GaMode::Printed);
        // Printed: Pm1 at f_max (best individual mutates most) ...
        assert_relative_eq!(mutation_probability(F_MAX, F_AVG, F_MAX, &pp), pp.pm1);
        // ... and Pm2 at f_av, a jump from Pm1 just below f_av.
        assert_relative_eq!(mutation_probability(F_AVG, F_AVG, F_MAX, &pp), pp.pm2);
        assert_relative_eq!(mutation_probability(F_AVG - 1e-9, F_AVG, F_MAX, &pp), pp.pm1);
        // Increasing above f_av, the mirror image of the corrected form.
        for k in 0..=10 {
            let f = F_AVG + (F_MAX - F_AVG) * k as f64 / 10.0;
            let mirror = F_MAX + F_AVG - f;
            assert_relative_eq!(
                mutation_probability(f, F_AVG, F_MAX, &pp),
                mutation_probability(mirror, F_AVG, F_MAX, &pa),
                epsilon = 1e-15
            );
            // Eq. 8 is the same in both modes.
            assert_eq!(crossover_probability(f, F_AVG, F_MAX, &pp), crossover_probability(f, F_AVG, F_MAX, &pa));
        }
        assert_ne!(mutation_probability(F_MAX, F_AVG, F_MAX, &pp), mutation_probability(F_MAX, F_AVG, F_MAX, &pa));
    }

    #[test]
    fn simple_mode_is_fixed() {
        let p = params(GaMode::Simple);
        for f in [-10.0, F_AVG, 4.0, F_MAX] {
            assert_eq!(mutation_probability(f, F_AVG, F_MAX, &p), 0.05);
            assert_eq!(crossover_probability(f, F_AVG, F_MAX, &p), 0.8);
        }
        assert_eq!(mutation_probability(1.0, 1.0, 1.0, &p), 0.05);
    }

    fn neg_rastrigin(x: &[f64]) -> f64 {
        -rastrigin(x)
    }

    #[test]
    fn same_seed_same_result_different_seed_different() {
        let b = [(-5.12, 5.12); 3];
        for mode in [GaMode::Adaptive, GaMode::Printed, GaMode::Simple] {
            let p = params(mode);
            let run = |s| optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(s), neg_rastrigin);
            let (r1, r2, r3) = (run(11), run(11), run(12));
            assert_eq!(r1, r2);
            assert_eq!(r1.best, r2.best);
            assert_eq!(r1.best_per_generation, r2.best_per_generation);
            assert_ne!(r1.best, r3.best);
        }
    }

    // The location error after 200 generations is small on most random streams, but its
    // tail is some fifty times its median in Adaptive mode: the test fixes one stream, so
    // a change to the operators that re-rolls the stream may land in the tail.
    #[test]
    fn finds_max_of_concave_function() {
        let p = GaParams { max_generations: 200, stall_generations: 0, ..GaParams::default() };
        for mode in [GaMode::Adaptive, GaMode::Simple] {
            let p = GaParams { mode, ..p.clone() };
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let r = optimize(&[(-2.0, 2.0), (-2.0, 2.0)], &p, &mut rng, |x| {
                1.5 - (x[0] - 0.3).powi(2) - 2.0 * (x[1] + 0.7).powi(2)
            });
            assert!((r.best[0] - 0.3).abs() < 1e-3, "{mode:?}: {:?}", r.best);
            assert!((r.best[1] + 0.7).abs() < 1e-3, "{mode:?}: {:?}", r.best);
            assert_relative_eq!(r.best_fitness, 1.5, epsilon = 1e-6);
        }
    }

    #[test]
    fn respects_bounds() {
        let b = [(0.0, 1.0), (-3.0, -2.0), (4.0, 4.0)];
        let p = GaParams { mutation_scale: 2.0, stall_generations: 0, ..GaParams::default() };
        // Out-of-bounds seeds are clamped too.
        let seeds = vec![vec![10.0, 10.0, 10.0], vec![-10.0, -10.0, -10.0]];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let r = optimize_seeded(&b, &p, &seeds, &mut rng, |x| {
            for (v, &(lo, hi)) in x.iter().zip(&b) {
                assert!(lo <= *v && *v <= hi, "{x:?} out of bounds");
            }
            // Maximum outside the box, at +infinity: the GA must sit on the bound.
            x[0] + x[1]
        });
        // The clamped first seed is the optimum corner (1, -2, 4).
        assert_eq!(r.best, vec![1.0, -2.0, 4.0]);
        assert_eq!(r.best_per_generation[0], -1.0);
    }

    #[test]
    fn evaluation_count_is_exact() {
        let b = [(-5.12, 5.12); 2];
        let cases = [
            GaParams::default(),
            GaParams { elite: 0, population: 7, ..GaParams::default() },
            GaParams { elite: 3, population: 9, stall_generations: 0, ..GaParams::default() },
            GaParams { elite: 50, population: 4, ..GaParams::default() },
            GaParams { population: 1, ..GaParams::default() },
            GaParams { target_fitness: Some(-1.0), ..GaParams::default() },
            GaParams { max_generations: 0, ..GaParams::default() },
        ];
        for p in cases {
            let mut calls = 0;
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let r = optimize(&b, &p, &mut rng, |x| {
                calls += 1;
                neg_rastrigin(x)
            });
            let pop = p.population.max(1);
            assert_eq!(r.evaluations, calls);
            assert_eq!(r.evaluations, pop + r.generations * (pop - p.elite.min(pop)));
            assert_eq!(r.best_per_generation.len(), r.generations + 1);
            assert!(r.generations <= p.max_generations);
            assert!(r.best_per_generation.windows(2).all(|w| w[0] <= w[1]));
            assert_eq!(*r.best_per_generation.last().unwrap(), r.best_fitness);
            assert_eq!(r.best_fitness, neg_rastrigin(&r.best));
        }
    }

    #[test]
    fn target_and_stall_stop_early() {
        let b = [(-5.12, 5.12); 2];
        let p =
            GaParams { target_fitness: Some(-0.5), max_generations: 1000, stall_generations: 0, ..GaParams::default() };
        let r = optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(2), neg_rastrigin);
        assert!(r.reached_target && r.best_fitness >= -0.5);
        assert!(r.generations < 1000);
        let before = r.best_per_generation[r.generations - 1];
        assert!(before < -0.5, "stopped late");

        // Target met by a seed genome: no generation is run.
        let r = optimize_seeded(&b, &p, &[vec![0.0, 0.0]], &mut ChaCha8Rng::seed_from_u64(2), neg_rastrigin);
        assert_eq!((r.generations, r.evaluations), (0, 30));
        assert!(r.reached_target);
        assert_eq!(r.best, vec![0.0, 0.0]);

        // A constant function never improves: stops after `stall_generations`.
        let p = GaParams { stall_generations: 4, ..GaParams::default() };
        let r = optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(2), |_| 1.0);
        assert_eq!(r.generations, 4);
        assert!(!r.reached_target);
    }

    #[test]
    fn non_finite_fitness_does_not_poison() {
        let b = [(-1.0, 1.0); 2];
        let p = GaParams { max_generations: 60, stall_generations: 0, ..GaParams::default() };
        let r = optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(4), |x| {
            if x[0] < 0.0 {
                f64::NAN
            } else if x[1] < -0.5 {
                f64::INFINITY
            } else {
                -(x[0] - 0.5).powi(2) - x[1].powi(2)
            }
        });
        assert!(r.best_fitness.is_finite());
        assert!(r.best_fitness > -1e-3, "{r:?}");

        // All non-finite: result is -inf, no panic.
        let r = optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(4), |_| f64::NAN);
        assert_eq!(r.best_fitness, f64::NEG_INFINITY);
        assert_eq!(r.best.len(), 2);
    }

    #[test]
    fn empty_genome() {
        let r = optimize(&[], &GaParams::default(), &mut ChaCha8Rng::seed_from_u64(0), |x| x.len() as f64);
        assert!(r.best.is_empty());
        assert_eq!(r.best_fitness, 0.0);
    }

    #[test]
    #[should_panic(expected = "invalid bounds")]
    fn inverted_bounds_panic() {
        optimize(&[(1.0, 0.0)], &GaParams::default(), &mut ChaCha8Rng::seed_from_u64(0), |_| 0.0);
    }

    #[test]
    fn test_function_optima() {
        assert_eq!(rastrigin(&[0.0, 0.0, 0.0]), 0.0);
        assert_relative_eq!(rastrigin(&[1.0, 0.0]), 1.0, epsilon = 1e-12);
        assert!(rastrigin(&[0.5, 0.5]) > 0.0);
        assert_eq!(schaffer_f6(&[0.0, 0.0]), 0.0);
        assert!(schaffer_f6(&[1.0, 2.0]) > 0.0);
        let ring = schaffer_f6(&[std::f64::consts::PI, 0.0]);
        assert_relative_eq!(ring, 0.00972, epsilon = 1e-4);
    }

    #[test]
    fn compare_on_uses_same_seeds() {
        let b = [(-5.12, 5.12); 2];
        let modes = [GaMode::Adaptive, GaMode::Simple, GaMode::Adaptive];
        let rows = compare_on_seeded("rastrigin2", &b, &[], -0.5, &GaParams::default(), &modes, 6, 100, neg_rastrigin);
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0].problem, "rastrigin2");
        assert_eq!(rows[1].mode, GaMode::Simple);
        // Same mode, same seeds: same outcome (timings aside).
        assert_eq!(rows[0].successes, rows[2].successes);
        assert!(
            rows[0].median_generations == rows[2].median_generations
                || rows[0].median_generations.is_nan() && rows[2].median_generations.is_nan()
        );
        for r in &rows {
            assert_eq!(r.runs, 6);
            assert!(r.successes <= 6);
            assert!(r.median_time_us >= 0.0);
        }
        // Unreachable target: no successes, NaN medians.
        let rows = compare_on_seeded("x", &b, &[], 1.0, &GaParams::default(), &modes[..1], 2, 0, neg_rastrigin);
        assert_eq!(rows[0].successes, 0);
        assert!(rows[0].median_generations.is_nan() && rows[0].median_evaluations.is_nan());
        assert!(rows[0].median_time_us.is_finite());
    }

    /// Timing and mode comparison; run with
    /// `cargo test -p shapeshift --release --lib aga::tests::timing -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn timing_and_comparison() {
        let b = [(-5.12, 5.12); 2];
        let p = GaParams { stall_generations: 0, ..GaParams::default() };
        let n = 200;
        let t0 = std::time::Instant::now();
        let mut sink = 0.0;
        for s in 0..n {
            sink += optimize(&b, &p, &mut ChaCha8Rng::seed_from_u64(s), neg_rastrigin).best_fitness;
        }
        let us = t0.elapsed().as_secs_f64() * 1e6 / n as f64;
        println!("30x40 Rastrigin-2D: {us:.1} us per run (mean best {:.4})", sink / n as f64);
        let t0 = std::time::Instant::now();
        for _ in 0..n * 1170 {
            sink += std::hint::black_box(neg_rastrigin(std::hint::black_box(&[0.3, 0.2])));
        }
        let us_f = t0.elapsed().as_secs_f64() * 1e6 / n as f64;
        println!("  of which 1170 fitness calls alone: {us_f:.1} us ({sink:.1})");
        let modes = [GaMode::Adaptive, GaMode::Printed, GaMode::Simple];
        let sb = [(-100.0, 100.0); 2];
        for (name, bounds, target, f) in [
            ("rastrigin2", &b, -0.01, neg_rastrigin as fn(&[f64]) -> f64),
            ("schaffer_f6", &sb, -0.005, |x: &[f64]| -schaffer_f6(x)),
        ] {
            for budget in [40, 200] {
                let q = GaParams { max_generations: budget, ..p.clone() };
                for r in compare_on_seeded(name, bounds, &[], target, &q, &modes, 100, 1000, f) {
                    println!(
                        "{name:12} gens<={budget:3} {:9} {:3}/{} med gens {:6.1} med evals {:7.1} med time {:7.1} us",
                        format!("{:?}", r.mode),
                        r.successes,
                        r.runs,
                        r.median_generations,
                        r.median_evaluations,
                        r.median_time_us
                    );
                }
            }
        }
    }
}
