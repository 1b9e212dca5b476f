//! Pictures of runs.

pub mod svg;

pub use svg::*;
