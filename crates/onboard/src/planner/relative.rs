//! The relative state of the drone and its follow point, in the follow frame
//! (method.md, "Frames and units"): `q_i = (p* - p)·e_i`, `V_i = (v_gme - v)·e_i`.

use glam::DVec3;

use crate::follow::{follow_point, FollowFrame};
use crate::gme::GmeEstimate;
use crate::types::{FollowConfig, VehicleState};

/// Where the follow point is and how the drone stands to it, for one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeState {
    /// The follow frame of the estimated GME heading.
    pub frame: FollowFrame,
    /// The follow point p*, world frame, m.
    pub follow_point_m: DVec3,
    /// The follow point's velocity (the GME's horizontal velocity), world frame, m/s.
    pub follow_vel_mps: DVec3,
    /// `q = (p* - p)` in the follow frame (along, left, up), m.
    pub q_m: DVec3,
    /// `V = (v_gme - v)` in the follow frame (along, left, up), m/s.
    pub v_mps: DVec3,
}

impl RelativeState {
    /// The relative state of `vehicle` to the follow point of the GME estimate `gme`
    /// under `follow` (offset in the follow frame, its up part an altitude above the ground).
    ///
    /// The GME's vertical velocity is ignored: the follow point keeps its altitude.
    ///
    /// ```
    /// use escapefield_onboard::gme::GmeEstimate;
    /// use escapefield_onboard::planner::RelativeState;
    /// use escapefield_onboard::types::{FollowConfig, VehicleState};
    /// use glam::DVec3;
    /// let gme = GmeEstimate { t_s: 0.0, valid: true, pos_m: DVec3::new(20.0, 0.0, 0.0),
    ///     vel_mps: DVec3::new(10.0, 0.0, 0.0), heading_rad: 0.0, age_s: 0.0, stale: false };
    /// let drone = VehicleState { t_s: 0.0, pos_m: DVec3::new(15.0, 1.0, 9.0),
    ///     vel_mps: DVec3::new(8.0, 0.0, 0.0), yaw_rad: 0.0 };
    /// let rel = RelativeState::new(&gme, &drone, &FollowConfig::default());
    /// // p* = (20, 0, 10): 5 m ahead, 1 m to the right, 1 m up; 2 m/s slower than the GME.
    /// assert_eq!(rel.q_m, DVec3::new(5.0, -1.0, 1.0));
    /// assert_eq!(rel.v_mps, DVec3::new(2.0, 0.0, 0.0));
    /// ```
    pub fn new(gme: &GmeEstimate, vehicle: &VehicleState, follow: &FollowConfig) -> Self {
        let frame = FollowFrame::from_heading(gme.heading_rad);
        let follow_point_m = follow_point(gme.pos_m, gme.heading_rad, follow.offset_m);
        let follow_vel_mps = DVec3::new(gme.vel_mps.x, gme.vel_mps.y, 0.0);
        RelativeState {
            frame,
            follow_point_m,
            follow_vel_mps,
            q_m: frame.to_frame(follow_point_m - vehicle.pos_m),
            v_mps: frame.to_frame(follow_vel_mps - vehicle.vel_mps),
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.follow_point_m.is_finite()
            && self.follow_vel_mps.is_finite()
            && self.q_m.is_finite()
            && self.v_mps.is_finite()
            && self.frame.e_par.is_finite()
    }
}
