//! Small geometric and filtering helpers shared by the models.

use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::{PI, TAU};

/// Wraps an angle (rad) into (-pi, pi].
pub(crate) fn wrap_pi(angle_rad: f64) -> f64 {
    let a = (angle_rad + PI).rem_euclid(TAU) - PI;
    if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Yaw (rad, CCW from east) of the body x axis of `world_from_body`, as the ZYX Euler yaw.
pub(crate) fn yaw_of(world_from_body: DQuat) -> f64 {
    let x = world_from_body * DVec3::X;
    if x.x.abs() < 1e-12 && x.y.abs() < 1e-12 {
        // Body x vertical: take the heading of body y instead, turned back by 90 deg.
        let y = world_from_body * DVec3::Y;
        return wrap_pi(y.y.atan2(y.x) - PI / 2.0);
    }
    x.y.atan2(x.x)
}

/// Angle between body z and world z, rad.
pub(crate) fn tilt_of(world_from_body: DQuat) -> f64 {
    (world_from_body * DVec3::Z).z.clamp(-1.0, 1.0).acos()
}

/// Clamps a velocity setpoint (m/s, ENU) to a horizontal speed and a climb / descent speed
/// (PX4 `PositionControl`: horizontal norm to MPC_XY_VEL_MAX, vertical to
/// MPC_Z_VEL_MAX_UP / MPC_Z_VEL_MAX_DN). Non-finite components become zero.
pub(crate) fn clamp_velocity_setpoint(
    vel_mps: DVec3,
    max_speed_mps: f64,
    climb_speed_mps: f64,
    descent_speed_mps: f64,
) -> DVec3 {
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let v = DVec3::new(finite(vel_mps.x), finite(vel_mps.y), finite(vel_mps.z));
    let xy = v.truncate();
    let max_h = max_speed_mps.max(0.0);
    let xy = if xy.length() > max_h {
        xy.normalize_or_zero() * max_h
    } else {
        xy
    };
    let z =
        v.z.clamp(-descent_speed_mps.max(0.0), climb_speed_mps.max(0.0));
    DVec3::new(xy.x, xy.y, z)
}

/// Rotates the unit vector `body_z` towards world z so that its angle to world z is at most
/// `max_tilt_rad` (PX4 `ControlMath::limitTilt`, in ENU).
pub(crate) fn limit_tilt(body_z: DVec3, max_tilt_rad: f64) -> DVec3 {
    let max_tilt = max_tilt_rad.clamp(0.0, PI);
    let cos_tilt = body_z.z.clamp(-1.0, 1.0);
    if cos_tilt.acos() <= max_tilt {
        return body_z;
    }
    let horizontal = DVec3::new(body_z.x, body_z.y, 0.0);
    let dir = if horizontal.length_squared() > 1e-24 {
        horizontal.normalize()
    } else {
        // Pointing straight down: any horizontal direction is as good.
        DVec3::X
    };
    dir * max_tilt.sin() + DVec3::Z * max_tilt.cos()
}

/// The attitude whose body z is `body_z` (unit, ENU) and whose heading is `yaw_rad`
/// (PX4 `ControlMath::bodyzToAttitude`, in ENU/FLU).
pub(crate) fn attitude_from_body_z(body_z: DVec3, yaw_rad: f64) -> DQuat {
    let z = body_z.try_normalize().unwrap_or(DVec3::Z);
    // Desired body-left direction in the horizontal plane.
    let y_c = DVec3::new(-yaw_rad.sin(), yaw_rad.cos(), 0.0);
    let mut x = y_c.cross(z);
    if z.z < 0.0 {
        x = -x;
    }
    if z.z.abs() < 1e-6 || x.length_squared() < 1e-18 {
        x = DVec3::Z;
    }
    let x = x.normalize();
    let y = z.cross(x);
    DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize()
}

/// First-order low-pass filter of a vector, with a cutoff frequency in Hz.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LowPass {
    cutoff_hz: f64,
    value: Option<DVec3>,
}

impl LowPass {
    /// A filter with the given cutoff (Hz); a cutoff <= 0 passes the input through.
    pub(crate) fn new(cutoff_hz: f64) -> Self {
        Self {
            cutoff_hz,
            value: None,
        }
    }

    /// Feeds one sample taken `dt_s` after the previous one and returns the filtered value.
    pub(crate) fn update(&mut self, sample: DVec3, dt_s: f64) -> DVec3 {
        let out = match self.value {
            Some(prev) if self.cutoff_hz > 0.0 && dt_s > 0.0 => {
                let rc = 1.0 / (2.0 * PI * self.cutoff_hz);
                let alpha = dt_s / (dt_s + rc);
                prev + (sample - prev) * alpha
            }
            _ => sample,
        };
        self.value = Some(out);
        out
    }

    /// Forgets the filter state.
    pub(crate) fn reset(&mut self) {
        self.value = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_pi_maps_into_half_open_interval() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(0.5) - 0.5).abs() < 1e-12);
        assert!((wrap_pi(-7.0) - (-7.0 + TAU)).abs() < 1e-12);
    }

    #[test]
    fn limit_tilt_caps_the_angle_and_keeps_the_heading() {
        let z = DVec3::new(1.0, 1.0, 0.2).normalize();
        let limited = limit_tilt(z, 0.5);
        assert!((limited.z.acos() - 0.5).abs() < 1e-12);
        assert!((limited.x - limited.y).abs() < 1e-12);
        let small = DVec3::new(0.1, 0.0, 1.0).normalize();
        assert_eq!(limit_tilt(small, 0.5), small);
    }

    #[test]
    fn attitude_from_body_z_has_the_requested_yaw_and_axis() {
        let z = DVec3::new(0.3, -0.2, 1.0).normalize();
        let q = attitude_from_body_z(z, 1.2);
        assert!(((q * DVec3::Z) - z).length() < 1e-12);
        assert!((yaw_of(q) - 1.2).abs() < 1e-9);
        let level = attitude_from_body_z(DVec3::Z, -2.0);
        assert!((yaw_of(level) + 2.0).abs() < 1e-12);
        assert!(tilt_of(level) < 1e-9);
    }

    #[test]
    fn clamp_velocity_setpoint_respects_each_limit() {
        let v = clamp_velocity_setpoint(DVec3::new(30.0, 40.0, -5.0), 25.0, 3.0, 1.5);
        assert!((v.truncate().length() - 25.0).abs() < 1e-12);
        assert_eq!(v.z, -1.5);
        let v = clamp_velocity_setpoint(DVec3::new(f64::NAN, 1.0, 9.0), 25.0, 3.0, 1.5);
        assert_eq!(v, DVec3::new(0.0, 1.0, 3.0));
    }
}
