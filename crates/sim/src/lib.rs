//! The fixed-step simulation loop: scenario → world → sensor → perception →
//! planner → vehicle → log.
//!
//! [`run`] flies one scenario with one planner and returns its [`log::RunLog`];
//! the metrics, files and figures are made from that log by `escapefield-eval`.

pub mod log;
mod runner;

pub use runner::{run, SimError, PHYSICS_DT_S};
