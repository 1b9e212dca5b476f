//! Planning: the paper's parameters, potential field, control step, trap escape and GA.

pub mod aga;
pub mod escape;
pub mod field;
pub mod params;
pub mod planner;
pub mod route;
