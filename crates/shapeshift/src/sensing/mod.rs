//! Sensing: the rangers and their noise, the tracked drive and odometry, the CAN bus.

pub mod can;
pub mod drive;
pub mod sensors;
