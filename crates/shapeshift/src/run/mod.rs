//! Runs: the navigator a control loop drives, the oracle run loop, the sonar robot's
//! control modules and the independent auditor of their records.

pub mod body_route;
pub mod navigator;
pub mod oracle;
pub mod sonar;
pub mod verify;

use crate::geometry::Vec2;
use crate::planning::aga::GaResult;
use crate::record::Escape;

/// The record of a GA escape: the record stage does not know the GA, the run loops that
/// call it do.
impl Escape {
    /// The escape the GA's result `res` made at step `step` for `reason`, with its
    /// via-points `via` (an infinite fitness is written as `f64::MIN`: JSON has no infinity).
    pub fn from_ga(step: usize, reason: &str, res: &GaResult, via: &[Vec2]) -> Self {
        Escape {
            step,
            reason: reason.to_string(),
            generations: res.generations,
            evaluations: res.evaluations,
            via_points: via.iter().map(|v| [v.x, v.y]).collect(),
            best_fitness: res.best_per_generation.iter().map(|f| if f.is_finite() { *f } else { f64::MIN }).collect(),
        }
    }
}
