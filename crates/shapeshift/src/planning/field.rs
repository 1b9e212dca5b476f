//! The modified potential field (eq. 1-7) and the configuration rule of Table 1.

use crate::planning::params::PlannerParams;

/// Eq. 1: repulsion `w1 * exp(-c1 * (d^2 + a))` of an obstacle whose nearest point is `d` away.
///
/// ```
/// use shapeshift::{planning::field::repulsion, planning::params::PlannerParams};
/// let p = PlannerParams::default(); // w1 = 1, c1 = 4, a = 0
/// assert!((repulsion(0.5, &p) - (-1.0f64).exp()).abs() < 1e-12);
/// ```
#[inline]
pub fn repulsion(d: f64, p: &PlannerParams) -> f64 {
    p.w1 * (-p.c1 * (d * d + p.a)).exp()
}

/// Eq. 3: attraction penalty at distance `d_a` from the target.
///
/// With `attraction_continuous` (the default) the bands set the slope: `k2 * w2` within
/// 3 m, `k1 * w2` within (3, 6] m and `w2` beyond, joined without steps. Otherwise exactly
/// as printed: `k * w2 * d_a` with the band's `k`.
///
/// ```
/// use shapeshift::{planning::field::attraction, planning::params::PlannerParams};
/// let p = PlannerParams::default(); // w2 = 3, k1 = 1.5, k2 = 2
/// assert!((attraction(2.0, &p) - 12.0).abs() < 1e-12);
/// assert!((attraction(7.0, &p) - (18.0 + 13.5 + 3.0)).abs() < 1e-12);
/// ```
#[inline]
pub fn attraction(d_a: f64, p: &PlannerParams) -> f64 {
    if p.attraction_continuous {
        p.w2 * (p.k2 * d_a.min(3.0) + p.k1 * (d_a - 3.0).clamp(0.0, 3.0) + (d_a - 6.0).max(0.0))
    } else {
        let k = if d_a > 6.0 {
            1.0
        } else if d_a > 3.0 {
            p.k1
        } else {
            p.k2
        };
        k * p.w2 * d_a
    }
}

/// Eq. 6: `F_rmax = F_r1 + F_r2` felt at the centre of a gap `width` wide between two
/// obstacles (Corollary 1: the field steers the robot to the centre).
#[inline]
pub fn gap_force(width: f64, p: &PlannerParams) -> f64 {
    2.0 * repulsion(width / 2.0, p)
}

/// Table 1's bound for a configuration of half-width `s`:
/// `w1 e^{-c1((s+Δd1)^2+a)} + w1 e^{-c1((s+Δd2)^2+a)}` (the printed `s_r` read as `s_T`).
#[inline]
pub fn table1_threshold(s: f64, p: &PlannerParams) -> f64 {
    repulsion(s + p.delta_d1, p) + repulsion(s + p.delta_d2, p)
}

/// Table 1: the index (into `half_widths`, which must run widest to narrowest) of the first
/// configuration whose bound exceeds `f_rmax`; `None` when even the narrowest does not fit.
pub fn table1_choice(f_rmax: f64, half_widths: &[f64]) -> impl Fn(&PlannerParams) -> Option<usize> + '_ {
    move |p| half_widths.iter().position(|&s| f_rmax < table1_threshold(s, p))
}

/// The geometric form of Table 1: the least gap half-width at which a configuration of
/// half-width `s` fits, i.e. where `gap_force` equals `table1_threshold(s)`. It lies between
/// `s + Δd1` and `s + Δd2`.
pub fn fit_half_gap(s: f64, p: &PlannerParams) -> f64 {
    let t = table1_threshold(s, p);
    ((-(t / (2.0 * p.w1)).ln()) / p.c1 - p.a).max(0.0).sqrt()
}

/// Whether a configuration of half-width `s` fits a gap `width` wide by Table 1.
#[inline]
pub fn fits_gap(width: f64, s: f64, p: &PlannerParams) -> bool {
    gap_force(width, p) < table1_threshold(s, p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn attraction_continuous_at_band_edges() {
        let p = PlannerParams::default();
        for edge in [3.0, 6.0] {
            let (lo, hi) = (attraction(edge - 1e-9, &p), attraction(edge + 1e-9, &p));
            assert!((lo - hi).abs() < 1e-6);
        }
        let printed = PlannerParams { attraction_continuous: false, ..p };
        assert!((attraction(6.0 + 1e-9, &printed) - attraction(6.0, &printed)).abs() > 1.0);
    }

    #[test]
    fn a_fitting_gap_is_downhill_to_enter_with_defaults() {
        // The steepest axial rise of two point repulsions at lateral offset h is
        // 2 * w1 * 2 c1 x e^{-c1 (x^2 + h^2)} at x = 1/sqrt(2 c1). With the defaults it must
        // stay below w2 for every gap the narrowest default configuration (L, 0.18 m) fits.
        let p = PlannerParams::default();
        let h = fit_half_gap(0.18, &p);
        let x = 1.0 / (2.0 * p.c1).sqrt();
        let rise = 2.0 * p.w1 * 2.0 * p.c1 * x * (-p.c1 * (x * x + h * h)).exp();
        assert!(rise < p.w2, "rise {rise} >= w2 {}", p.w2);
    }

    proptest! {
        #[test]
        fn table1_agrees_with_the_geometric_gap_test(s in 0.05..1.5f64, width in 0.0..5.0f64,
                                                     d1 in 0.0..0.2f64, dd in 0.0..0.2f64) {
            let p = PlannerParams { delta_d1: d1, delta_d2: d1 + dd, ..PlannerParams::default() };
            let m = fit_half_gap(s, &p);
            // the geometric margin lies between the two adjustments
            prop_assert!(m >= s + p.delta_d1 - 1e-9 && m <= s + p.delta_d2 + 1e-9);
            // away from the boundary, Table 1 and "half-gap exceeds s plus margin" agree
            if (width / 2.0 - m).abs() > 1e-7 {
                prop_assert_eq!(fits_gap(width, s, &p), width / 2.0 > m);
            }
            // the plain test with the larger adjustment always implies Table 1's fit
            if width / 2.0 > s + p.delta_d2 + 1e-9 { prop_assert!(fits_gap(width, s, &p)); }
            if width / 2.0 < s + p.delta_d1 - 1e-9 { prop_assert!(!fits_gap(width, s, &p)); }
        }

        #[test]
        fn table1_choice_is_the_widest_that_fits(width in 0.0..3.0f64) {
            let p = PlannerParams::default();
            let widths = [0.45, 0.30, 0.18];
            let got = table1_choice(gap_force(width, &p), &widths)(&p);
            let want = widths.iter().position(|&s| width / 2.0 > fit_half_gap(s, &p));
            if widths.iter().all(|&s| (width / 2.0 - fit_half_gap(s, &p)).abs() > 1e-7) {
                prop_assert_eq!(got, want);
            }
        }
    }
}
