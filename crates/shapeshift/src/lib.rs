//! shapeshift: path planning for shape-shifting (reconfigurable) mobile robots.
//!
//! A modified potential field limited to the robot's visibility field, passing between the
//! two nearest obstacles, switching configuration (T, d, L) by Table 1 to fit narrow gaps,
//! after Li, Xia, Zhang and Liu, "A Path Planning Method Based on Adaptive Genetic
//! Algorithm for a Shape-shifting Robot".
//!
//! The modules follow the pipeline, each using only those listed before it (the test
//! `tests/layers.rs` checks it): [`validate`] (the input checks every stage shares),
//! [`geometry`], [`world`] (the arena, robots, maps), [`sensing`] (rangers, drive, CAN bus),
//! [`perception`] (the sonar memory), [`planning`] (the paper's field, Table 1, the escape
//! GA), [`scenario`] (a problem: world, robot, planner coefficients; files and built-ins),
//! [`record`] (what a run writes), [`baselines`] (reference and classic planners, random
//! worlds they solve), [`run`] (the run loops and the auditor) and [`render`].
#![deny(missing_docs)]

pub mod baselines;
pub mod fuzz;
pub mod geometry;
pub mod perception;
pub mod planning;
pub mod record;
pub mod render;
pub mod run;
pub mod scenario;
pub mod sensing;
pub mod validate;
pub mod world;

pub use baselines::{body_reference, classic, randworld, reference};
pub use planning::{aga, escape, field, params, planner, route};
pub use run::{navigator, oracle as sim, sonar as robotsim, verify};
pub use scenario::builtin;
pub use sensing::{can, drive, sensors};
pub use world::robot;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
