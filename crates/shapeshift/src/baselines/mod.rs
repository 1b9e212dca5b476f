//! Baselines: the optimal reference planners (discs: a lower bound; real bodies on a
//! lattice: a feasible path), Khatib's classic potential field, a navigation stack's grid
//! replanner, and the random worlds the reference solves.

mod body_lattice;
pub mod body_reference;
mod body_search;
mod body_shortcut;
pub mod classic;
mod disc_checks;
mod disc_field;
pub mod grid;
pub mod randworld;
pub mod reference;

pub use body_reference::{body_path, plan_body_reference, BodyPath, BodyReferenceOptions, NoBodyPath};
pub(crate) use disc_field::DiscField;
