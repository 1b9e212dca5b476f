//! The world: the arena and its obstacles, scenarios, robots, built-in and random worlds, maps.

mod arena;
mod body_clearance;
pub mod builtin;
pub mod maps;
pub mod randworld;
pub mod robot;
pub mod scenario;

pub use arena::*;
pub use body_clearance::BodyClearance;
