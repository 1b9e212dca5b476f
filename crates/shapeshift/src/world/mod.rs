//! The world: the arena and its obstacles, robots, maps.

mod arena;
mod body_clearance;
pub mod maps;
pub mod robot;

pub use arena::*;
pub use body_clearance::BodyClearance;
