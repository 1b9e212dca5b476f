//! Runs: the navigator a control loop drives, the oracle run loop, the sonar robot's
//! control modules, the run record and its independent auditor.

pub mod navigator;
pub mod oracle;
pub mod sonar;
pub mod verify;
