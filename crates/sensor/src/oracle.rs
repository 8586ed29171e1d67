//! The `oracle` sensor: exact geometry of the obstacles within range.

use escapefield_onboard::perception::ExactObstacle;
use escapefield_world::obstacles::World;
use glam::DVec3;

/// Exact geometry and velocity of every obstacle whose surface is within
/// `range_m` (m) of `origin_m` (or which contains it), in scenario order; the
/// id is the obstacle's index in the scenario file.
pub fn oracle_obstacles(world: &World, origin_m: DVec3, range_m: f64) -> Vec<ExactObstacle> {
    world
        .near(origin_m, range_m)
        .into_iter()
        .filter(|&i| world.clearance_to(i, origin_m, 0.0) <= range_m)
        .map(|i| ExactObstacle {
            id: i as u64,
            geometry: world.geometry(i),
            vel_mps: world.obstacle(i).vel_mps,
        })
        .collect()
}
