//! Simulated obstacle sensors.
//!
//! - [`Lidar`]: a body-mounted scanning lidar (3-D grid of rings, or one
//!   horizontal ring like an rp-Lidar) by ray casting against the
//!   [`World`](escapefield_world::obstacles::World) and the ground z = 0,
//!   with seeded range noise and beam dropout.
//! - [`oracle_obstacles`]: the exact geometry and velocity of every obstacle
//!   within range (the `oracle` sensor).
//!
//! Frames: world ENU; the body frame is x forward, y left, z up. Units SI.

#![warn(missing_docs)]

mod layout;
mod lidar;
mod oracle;

pub use layout::BeamLayout;
pub use lidar::Lidar;
pub use oracle::oracle_obstacles;
