//! The simulated world: obstacles (shapes, motion, BVH, collision and
//! clearance), the GME's route and its position reports, and the wind.

pub mod gme;
pub mod obstacles;
pub mod route;
pub mod wind;

pub use obstacles::{RayFan, Shape, World, WorldObstacle};
