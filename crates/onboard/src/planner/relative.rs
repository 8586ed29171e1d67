//! The relative state of the drone and its follow point, in the follow frame
//! (method.md, "Frames and units"): `q_i = (p* - p)·e_i`, `V_i = (v_gme - v)·e_i`.

use glam::DVec3;

use crate::follow::{follow_point, FollowFrame};
use crate::gme::GmeEstimate;
use crate::trail::{TrackAhead, TrackPlace};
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
    /// The path ahead along the follow track ([`TrackAhead::NONE`] on the straight line).
    pub track_ahead: TrackAhead,
    /// The road ahead: the same path not shifted by the drone's offset from
    /// the trail, where the GME drove ([`TrackAhead::NONE`] on the straight line).
    pub road_ahead: TrackAhead,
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
            track_ahead: TrackAhead::NONE,
            road_ahead: TrackAhead::NONE,
        }
    }

    /// The relative state measured along the follow track (`place`, the
    /// drone's place on the trail of follow points) instead of the straight
    /// line: the frame is the trail's where the drone is; `q` along it is the
    /// trail's length from the drone's place to the follow point (less the
    /// drone's offset from its place along the frame), across it the drone's
    /// offset from the trail (up as in [`RelativeState::new`]);
    /// `V` along it is the GME's speed less the drone's velocity along the
    /// trail, across it the drone's velocity across the trail, negated.
    ///
    /// ```
    /// use escapefield_onboard::gme::GmeEstimate;
    /// use escapefield_onboard::planner::RelativeState;
    /// use escapefield_onboard::trail::Trail;
    /// use escapefield_onboard::types::{FollowConfig, VehicleState};
    /// use glam::DVec3;
    /// // The GME drove 30 m east, then turned north and is 10 m up the new road.
    /// let mut trail = Trail::new();
    /// for k in 0..=30 { trail.push(DVec3::new(k as f64, 0.0, 10.0)); }
    /// for k in 1..=10 { trail.push(DVec3::new(30.0, k as f64, 10.0)); }
    /// let gme = GmeEstimate { t_s: 0.0, valid: true, pos_m: DVec3::new(30.0, 10.0, 0.0),
    ///     vel_mps: DVec3::new(0.0, 5.0, 0.0), heading_rad: std::f64::consts::FRAC_PI_2,
    ///     age_s: 0.0, stale: false };
    /// let drone = VehicleState { t_s: 0.0, pos_m: DVec3::new(20.0, 1.0, 10.0),
    ///     vel_mps: DVec3::new(5.0, 0.0, 0.0), yaw_rad: 0.0 };
    /// let place = trail.locate(drone.pos_m, 3.0).unwrap();
    /// let rel = RelativeState::on_track(&gme, &drone, &FollowConfig::default(), &place);
    /// // 20 m of road to go (10 east, 10 north), 1 m left of the road: east, not across the corner.
    /// assert!((rel.q_m.x - 20.0).abs() < 1e-9 && (rel.q_m.y + 1.0).abs() < 1e-9);
    /// assert!((rel.frame.e_par.x - 1.0).abs() < 1e-9);
    /// assert!(rel.v_mps.x.abs() < 1e-9);
    /// ```
    pub fn on_track(
        gme: &GmeEstimate,
        vehicle: &VehicleState,
        follow: &FollowConfig,
        place: &TrackPlace,
    ) -> Self {
        let heading = place.dir.y.atan2(place.dir.x);
        let frame = FollowFrame::from_heading(heading);
        let follow_point_m = follow_point(gme.pos_m, gme.heading_rad, follow.offset_m);
        let follow_vel_mps = DVec3::new(gme.vel_mps.x, gme.vel_mps.y, 0.0);
        let beyond_end_m = (follow_point_m.truncate() - place.end_m).length();
        // The drone's offset from its trail point counts along the frame too
        // (a drone past a clamped end of the trail, where the GME stopped or
        // turned round, is that much farther along).
        let to_track = (place.point_m - vehicle.pos_m.truncate()).extend(0.0);
        let q_m = DVec3::new(
            place.end_s_m - place.s_m + beyond_end_m + to_track.dot(frame.e_par),
            to_track.dot(frame.e_perp),
            follow_point_m.z - vehicle.pos_m.z,
        );
        let v = frame.to_frame(vehicle.vel_mps);
        RelativeState {
            frame,
            follow_point_m,
            follow_vel_mps,
            q_m,
            v_mps: DVec3::new(follow_vel_mps.length() - v.x, -v.y, -v.z),
            track_ahead: TrackAhead::NONE,
            road_ahead: TrackAhead::NONE,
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
