//! shapeshift: path planning for shape-shifting (reconfigurable) mobile robots.
//!
//! A modified potential field limited to the robot's visibility field, passing between the
//! two nearest obstacles, switching configuration (T, d, L) by Table 1 to fit narrow gaps,
//! after Li, Xia, Zhang and Liu, "A Path Planning Method Based on Adaptive Genetic
//! Algorithm for a Shape-shifting Robot".
#![deny(missing_docs)]

pub mod aga;
pub mod bench;
pub mod builtin;
pub mod can;
pub mod classic;
pub mod drive;
pub mod escape;
pub mod field;
pub mod gacompare;
pub mod geometry;
pub mod params;
pub mod perception;
pub mod planner;
pub mod randworld;
pub mod record;
pub mod reference;
pub mod render;
pub mod robot;
pub mod robotsim;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod verify;
pub mod world;
