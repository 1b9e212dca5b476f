//! Baselines: the optimal reference planner and Khatib's classic potential field.

pub mod classic;
pub mod reference;
