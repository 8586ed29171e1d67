//! The MAVLink bridge of escapefield.
//!
//! - [`fly`]: `escapefield fly --connect URL`, the companion-computer program
//!   that flies the on-board planner (`escapefield-onboard`, the same code the
//!   simulator runs) against a PX4 or ArduPilot autopilot.
//! - [`sim`]: `escapefield sim SCENARIO --mavlink URL`, the simulator acting as
//!   a PX4-like autopilot.
//!
//! The layers: [`link`] (UDP, TCP, serial bytes), [`codec`] (MAVLink frames,
//! counted when malformed), [`frames`] and [`geodetic`] (NED, FRD and
//! latitude/longitude exist only there), [`inputs`] (messages to the on-board
//! inputs), [`modes`] (PX4 and ArduPilot flight modes).

#![warn(missing_docs)]

pub mod codec;
pub mod fly;
pub mod frames;
pub mod geodetic;
pub mod inputs;
pub mod link;
pub mod modes;
pub mod sim;

pub use fly::{run_fly, FlyArgs};
pub use sim::{run_sim, SimArgs};
