//! The world: the arena and its obstacles, scenarios, robots, built-in and random worlds, maps.

mod arena;
pub mod builtin;
pub mod maps;
pub mod randworld;
pub mod robot;
pub mod scenario;

pub use arena::*;
