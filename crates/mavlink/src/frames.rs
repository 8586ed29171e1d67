//! Frame conversions at the MAVLink edge: the only place NED and FRD exist.
//!
//! MAVLink's local frame is NED (x north, y east, z down) and its body frame
//! FRD (x forward, y right, z down); everything inside escapefield is ENU
//! (x east, y north, z up) with a FLU body (x forward, y left, z up). Yaw in
//! MAVLink is clockwise from north; ours is counter-clockwise from east.

use glam::{DMat3, DQuat, DVec3, EulerRot};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The rotation taking NED vectors to ENU vectors (and back: it is its own inverse).
const ENU_FROM_NED: DMat3 = DMat3::from_cols_array(&[0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);

/// The rotation taking FRD vectors to FLU vectors (and back: it is its own inverse).
const FLU_FROM_FRD: DMat3 =
    DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]);

/// A NED vector (north, east, down) in ENU (east, north, up), any unit.
///
/// ```
/// use escapefield_mavlink::frames::ned_to_enu;
/// let v = ned_to_enu([1.0, 2.0, 3.0]);
/// assert_eq!(v.to_array(), [2.0, 1.0, -3.0]);
/// ```
pub fn ned_to_enu(ned: [f64; 3]) -> DVec3 {
    DVec3::new(ned[1], ned[0], -ned[2])
}

/// An ENU vector as NED components `[north, east, down]`, any unit.
pub fn enu_to_ned(enu: DVec3) -> [f64; 3] {
    [enu.y, enu.x, -enu.z]
}

/// An FRD body vector (forward, right, down) in FLU (forward, left, up), any unit.
pub fn frd_to_flu(frd: [f64; 3]) -> DVec3 {
    DVec3::new(frd[0], -frd[1], -frd[2])
}

/// A FLU body vector as FRD components `[forward, right, down]`, any unit.
pub fn flu_to_frd(flu: DVec3) -> [f64; 3] {
    [flu.x, -flu.y, -flu.z]
}

/// An angle wrapped to (-pi, pi], rad; a non-finite angle becomes 0.
pub fn wrap_pi(a_rad: f64) -> f64 {
    if !a_rad.is_finite() {
        return 0.0;
    }
    let w = (a_rad + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// A NED yaw (clockwise from north, rad) as an ENU yaw (counter-clockwise from east, rad), in (-pi, pi].
///
/// ```
/// use escapefield_mavlink::frames::yaw_ned_to_enu;
/// // Facing east: 90 deg in NED, 0 in ENU.
/// assert!(yaw_ned_to_enu(std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn yaw_ned_to_enu(yaw_ned_rad: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - yaw_ned_rad)
}

/// An ENU yaw (counter-clockwise from east, rad) as a NED yaw (clockwise from north, rad), in (-pi, pi].
pub fn yaw_enu_to_ned(yaw_enu_rad: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - yaw_enu_rad)
}

/// The attitude from MAVLink Euler angles (roll, pitch, yaw of the FRD body
/// in NED, rad; yaw-pitch-roll order as in ATTITUDE) as the rotation taking
/// FLU body vectors to ENU world vectors.
pub fn world_from_body(roll_rad: f64, pitch_rad: f64, yaw_ned_rad: f64) -> DQuat {
    let ned_from_frd = DMat3::from_euler(EulerRot::ZYX, yaw_ned_rad, pitch_rad, roll_rad);
    DQuat::from_mat3(&(ENU_FROM_NED * ned_from_frd * FLU_FROM_FRD)).normalize()
}

/// The MAVLink Euler angles `(roll, pitch, yaw)` (FRD body in NED, rad) of a
/// rotation taking FLU body vectors to ENU world vectors.
///
/// ```
/// use escapefield_mavlink::frames::{euler_ned_frd, world_from_body};
/// let q = world_from_body(0.1, -0.2, 2.0);
/// let (r, p, y) = euler_ned_frd(q);
/// assert!((r - 0.1).abs() < 1e-12 && (p + 0.2).abs() < 1e-12 && (y - 2.0).abs() < 1e-12);
/// ```
pub fn euler_ned_frd(world_from_body: DQuat) -> (f64, f64, f64) {
    let enu_from_flu = DMat3::from_quat(world_from_body.normalize());
    let ned_from_frd = ENU_FROM_NED * enu_from_flu * FLU_FROM_FRD;
    let (yaw, pitch, roll) = ned_from_frd.to_euler(EulerRot::ZYX);
    (roll, pitch, yaw)
}

/// The MAVLink attitude quaternion `[w, x, y, z]` (FRD body to NED) of a
/// rotation taking FLU body vectors to ENU world vectors.
pub fn quat_ned_frd(world_from_body: DQuat) -> [f64; 4] {
    let enu_from_flu = DMat3::from_quat(world_from_body.normalize());
    let q = DQuat::from_mat3(&(ENU_FROM_NED * enu_from_flu * FLU_FROM_FRD)).normalize();
    [q.w, q.x, q.y, q.z]
}
