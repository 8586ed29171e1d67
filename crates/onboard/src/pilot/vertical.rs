//! Upward and downward rangefinders (MAVLink DISTANCE_SENSOR pitched up or
//! down): a point straight above or below the drone.

use glam::DVec3;

use crate::perception::{ObstacleShape, SurfacePoint, TrackedObstacle};

/// Which way a rangefinder looks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Facing {
    /// Up.
    Up,
    /// Down.
    Down,
}

/// Track ids of the obstacles made from vertical range readings (above any
/// id perception hands out).
pub const UP_OBSTACLE_ID: u64 = u64::MAX - 1;
/// See [`UP_OBSTACLE_ID`].
pub const DOWN_OBSTACLE_ID: u64 = u64::MAX - 2;

/// A downward reading whose end point lies less than this above the ground
/// under the drone ([`VerticalReading::ground_z_m`]) is the ground, m: the
/// terrain and a rangefinder's noise vary by about a metre (PX4 SIH's
/// downward sensor at 10 m: end points from -0.05 to +0.9 m around home),
/// and the altitude band keeps the drone far above anything this low.
pub const DOWN_GROUND_BAND_M: f64 = 1.5;

/// One upward or downward range reading, put in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalReading {
    /// Time of the reading, s.
    pub t_s: f64,
    /// Which way it looks.
    pub facing: Facing,
    /// Range, m; `f64::INFINITY` when nothing is within the sensor's range.
    pub range_m: f64,
    /// Sensor position at the reading, world ENU, m.
    pub origin_m: DVec3,
    /// Unit beam direction, world ENU (the body's up or down axis).
    pub dir_world: DVec3,
    /// Height of the ground under the drone in the world frame, m (the
    /// home position's z for a vehicle whose local origin is not on the
    /// ground; 0 in the simulator).
    pub ground_z_m: f64,
}

impl VerticalReading {
    /// The obstacle the reading shows: one surface point, marked cut (its
    /// extent is unknown). A downward reading of the ground (the point less
    /// than [`DOWN_GROUND_BAND_M`] above [`VerticalReading::ground_z_m`]) is
    /// no obstacle; an upward one always is.
    pub fn obstacle(&self) -> Option<TrackedObstacle> {
        if !self.range_m.is_finite() || self.range_m < 0.0 {
            return None;
        }
        let id = match self.facing {
            Facing::Up => UP_OBSTACLE_ID,
            Facing::Down => DOWN_OBSTACLE_ID,
        };
        let p = self.origin_m + self.dir_world * self.range_m;
        let above_ground = p.z >= self.ground_z_m + DOWN_GROUND_BAND_M;
        let ground = self.facing == Facing::Down && !above_ground;
        if !p.is_finite() || ground {
            return None;
        }
        Some(TrackedObstacle {
            id,
            t_s: self.t_s,
            shape: ObstacleShape::Points(vec![SurfacePoint {
                pos_m: p,
                cut: true,
            }]),
            vel_mps: DVec3::ZERO,
        })
    }
}
