//! x

pub mod aga;
