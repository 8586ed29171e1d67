//! The MAVLink bridge of escapefield: `fly`, the companion-computer program
//! that flies the on-board [`Pilot`](escapefield_onboard::pilot::Pilot)
//! (the same one the simulator and the benchmark run) against a PX4 or
//! ArduPilot autopilot. It depends on nothing of the simulator; the
//! simulated autopilot that stands in for a real one is `escapefield-sitl`.
//!
//! The layers: [`link`] (UDP, TCP, serial bytes), [`codec`] (MAVLink frames,
//! counted when malformed), [`frames`] and [`geodetic`] (NED, FRD and
//! latitude/longitude exist only there), [`inputs`] (messages to the
//! pilot's inputs), [`modes`] (PX4 and ArduPilot flight modes),
//! [`sequence`] (frames lost on the link), [`timesync`] (its round trip),
//! [`fly`].

#![warn(missing_docs)]

pub mod codec;
pub mod fly;
pub mod frames;
pub mod geodetic;
pub mod inputs;
pub mod link;
pub mod modes;
pub mod sequence;
pub mod timesync;

pub use fly::{fly, FlyOptions, FlyOutcome};
