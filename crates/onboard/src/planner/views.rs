//! The obstacles as the planners see them: [`describe`] over the tracked
//! obstacles, leaving out exact shapes that are not valid (non-finite or
//! negative sizes), which no sensor should hand over and which geometric
//! queries cannot answer.

use glam::DVec3;

use crate::follow::FollowFrame;
use crate::perception::{describe_with, Grouping, ObstacleShape, ObstacleView, TrackedObstacle};
use crate::types::VehicleLimits;

/// Whether an obstacle can be described (an exact shape must be valid).
fn usable(o: &TrackedObstacle) -> bool {
    match &o.shape {
        ObstacleShape::Exact(g) => g.is_valid(),
        ObstacleShape::Points(_) => true,
    }
}

/// The views of `obstacles` from `drone_m` travelling along `frame.e_par`,
/// grouped as `grouping` says and measured with the drone radius and
/// clearance of `limits`.
pub fn obstacle_views(
    obstacles: &[TrackedObstacle],
    drone_m: DVec3,
    frame: &FollowFrame,
    limits: &VehicleLimits,
    grouping: Grouping,
) -> Vec<ObstacleView> {
    let (r, d0) = (limits.radius_m, limits.clearance_m);
    if obstacles.iter().all(usable) {
        describe_with(obstacles, drone_m, frame, r, d0, grouping)
    } else {
        let kept: Vec<TrackedObstacle> = obstacles.iter().filter(|o| usable(o)).cloned().collect();
        describe_with(&kept, drone_m, frame, r, d0, grouping)
    }
}
