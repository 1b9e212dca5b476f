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
//! worlds they solve), [`run`](mod@run) (the run loops and the auditor) and [`render`].
//!
//! The root re-exports the types a user needs ([`Scenario`], [`ScenarioError`], [`RunRecord`],
//! [`Outcome`], [`RunOptions`], [`run()`], [`Navigator`], [`Command`], [`SonarOptions`],
//! [`Vec2`], [`Pose`], [`PlannerParams`], [`Robot`], [`Configuration`], [`verify()`]);
//! everything else is reached by its module's path, e.g. `shapeshift::planning::field` or
//! `shapeshift::run::sonar::run_sonar_with`.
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

// The types a user of the library needs, at the root. Everything else is reached by its
// module's path (`shapeshift::planning::field`, `shapeshift::run::sonar`, ...).

/// A 2-D vector and a pose (position and heading), from [`geometry`].
pub use geometry::{Pose, Vec2};
/// The planner's coefficients, from [`planning::params`].
pub use planning::params::PlannerParams;
/// What a run writes and how it ended, from [`record`].
pub use record::{Outcome, RunRecord};
/// The step-by-step planner a run drives, and the command it gives, from [`run::navigator`].
pub use run::navigator::{Command, Navigator};
/// The oracle run (the planner seeing the true world) and its options, from [`run::oracle`].
pub use run::oracle::{run, RunOptions};
/// The sonar run's options, from [`run::sonar`] (its runs: [`run::sonar::run_sonar_with`]).
pub use run::sonar::SonarOptions;
/// The auditor: a record's violations against its scenario, from [`run::verify`].
pub use run::verify::verify;
/// A problem (world, robot, planner coefficients) and why one fails to load, from [`scenario`].
pub use scenario::{Scenario, ScenarioError};
/// The robot and its configurations (T, d, L), from [`world::robot`].
pub use world::robot::{Configuration, Robot};

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
