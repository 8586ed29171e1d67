//! What the planner needs of an obstacle or a group, seen from the drone in the follow frame.

use glam::DVec3;

/// The far edge of an obstacle (or group) on one side, seen from the drone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Displacement along that side's axis from the drone's centre to the far
    /// edge, m (positive toward the side; `f64::INFINITY` when the extent is
    /// cut by the sensor's range or field of view, i.e. unknown and long).
    pub offset_m: f64,
    /// Angle between the travel axis and the ray to that far edge, rad
    /// (horizontal plane for left/right, vertical plane for over/under).
    pub alpha_rad: f64,
}

/// The far edges on the four sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideEdges {
    /// Toward +e_perp.
    pub left: Edge,
    /// Toward -e_perp.
    pub right: Edge,
    /// Up.
    pub over: Edge,
    /// Down.
    pub under: Edge,
}

/// A straight passage along the travel axis between the members of a group
/// (narrower than the corridor, or the members would not be grouped): the
/// lateral offsets of its two walls from the drone's centre, toward
/// `+e_perp` (left), m; `right_m < left_m`. Measured on the members' whole
/// lateral extents, so that no part of any member, at any height, lies
/// between the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passage {
    /// The right wall: the largest left offset of the members to the right, m.
    pub right_m: f64,
    /// The left wall: the smallest left offset of the members to the left, m.
    pub left_m: f64,
}

impl Passage {
    /// The width between the walls, m.
    pub fn width_m(&self) -> f64 {
        self.left_m - self.right_m
    }

    /// The offset of its middle toward the left from the drone's centre, m.
    pub fn middle_m(&self) -> f64 {
        0.5 * (self.left_m + self.right_m)
    }
}

/// One obstacle, or a group of obstacles closer together than the drone can
/// pass between, as the escape force sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleView {
    /// Track ids of the members (one for a single obstacle).
    pub members: Vec<u64>,
    /// Nearest surface point to the drone's centre, world frame, m.
    pub nearest_m: DVec3,
    /// d1: distance from the drone's centre to that point, m.
    pub d1_m: f64,
    /// beta1: angle between the travel axis and the direction to that point, rad
    /// (0 straight ahead, positive to the left).
    pub beta1_rad: f64,
    /// a: distance along the travel axis from the drone to the obstacle's near
    /// face inside the corridor, m (`f64::INFINITY` if it does not enter the corridor).
    pub a_m: f64,
    /// Far edges on each side.
    pub edges: SideEdges,
    /// The far edges as far as the sensor has seen them: equal to `edges` where
    /// an extent is known; where it is cut (`edges` infinite), the largest offset
    /// seen so far, a lower bound of the extent. Infinite where no side can be
    /// taken at all (under a view that comes near the ground).
    pub seen_edges: SideEdges,
    /// Velocity of the obstacle (or the group's fastest member), m/s.
    pub vel_mps: DVec3,
    /// Of a group, the passage between its members whose middle lies
    /// nearest to the travel line, where one exists and both its walls are
    /// seen (`None` for a single obstacle).
    pub passage: Option<Passage>,
}
