//! Yaw: face the GME (`YawMode::FaceGme`), as PX4 Follow-Me does.

use glam::DVec3;

/// Within this horizontal distance of the GME the bearing to it is
/// ill-defined (straight above it): the supervisor faces the GME's heading
/// instead, m.
pub const FACE_GME_MIN_DIST_M: f64 = 2.0;

/// The yaw that points the nose from `drone_m` toward `gme_m` (horizontally),
/// rad counter-clockwise from east; `None` when the GME is within
/// [`FACE_GME_MIN_DIST_M`] horizontally or a position is not finite.
///
/// ```
/// use escapefield_onboard::planner::face_gme_yaw;
/// use glam::DVec3;
/// // The GME 10 m north of the drone: yaw pi/2.
/// let y = face_gme_yaw(DVec3::new(0.0, 0.0, 10.0), DVec3::new(0.0, 10.0, 0.0)).unwrap();
/// assert!((y - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// assert!(face_gme_yaw(DVec3::new(0.0, 0.0, 10.0), DVec3::new(1.0, 1.0, 0.0)).is_none());
/// ```
pub fn face_gme_yaw(drone_m: DVec3, gme_m: DVec3) -> Option<f64> {
    let d = gme_m - drone_m;
    let h = d.x.hypot(d.y);
    if !h.is_finite() || h <= FACE_GME_MIN_DIST_M {
        return None;
    }
    Some(d.y.atan2(d.x))
}
