//! The velocity loop of PX4 `PositionControl` (velocity-only mode, as in offboard velocity
//! control), in ENU: a PID from velocity error to an acceleration setpoint, then a thrust
//! vector with the tilt limited, vertical thrust prioritised with a horizontal margin,
//! and anti-windup (vertical: stop integrating when saturated; horizontal: tracking
//! anti-reset windup).

use super::gains::Px4Gains;
use crate::math::{limit_tilt, LowPass};
use crate::GRAVITY_MPS2;
use glam::{DVec2, DVec3};

/// State of the velocity PID.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VelocityController {
    /// Integral of the (anti-windup adjusted) velocity error times the I gains, m/s^2.
    vel_int_mps2: DVec3,
    /// Previous velocity, for the derivative, m/s.
    prev_vel_mps: Option<DVec3>,
    /// Low-pass of the velocity derivative (MPC_VELD_LP).
    vel_dot_lp: LowPass,
}

/// What the velocity loop asks of the attitude loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ThrustSetpoint {
    /// Normalised thrust vector (world ENU; its length is the collective thrust fraction,
    /// its direction the desired body z).
    pub thrust_world: DVec3,
}

impl VelocityController {
    /// A controller with zero integrators.
    pub(crate) fn new(gains: &Px4Gains) -> Self {
        Self {
            vel_int_mps2: DVec3::ZERO,
            prev_vel_mps: None,
            vel_dot_lp: LowPass::new(gains.mpc_veld_lp_hz),
        }
    }

    /// Resets the integrators and the derivative (PX4 does this while landed).
    pub(crate) fn reset(&mut self) {
        self.vel_int_mps2 = DVec3::ZERO;
        self.prev_vel_mps = None;
        self.vel_dot_lp.reset();
    }

    /// The integrator, m/s^2 (for inspection).
    #[cfg(test)]
    pub(crate) fn integral_mps2(&self) -> DVec3 {
        self.vel_int_mps2
    }

    /// One velocity-loop update, `dt_s` after the previous one.
    ///
    /// `vel_sp_mps` is the (already clamped) velocity setpoint, `vel_mps` the velocity,
    /// `hover_thrust` the collective thrust fraction that balances gravity and
    /// `max_tilt_rad` the largest tilt of the thrust vector.
    pub(crate) fn update(
        &mut self,
        dt_s: f64,
        vel_mps: DVec3,
        vel_sp_mps: DVec3,
        hover_thrust: f64,
        max_tilt_rad: f64,
        gains: &Px4Gains,
    ) -> ThrustSetpoint {
        let vel_dot = match self.prev_vel_mps {
            Some(prev) if dt_s > 0.0 => self.vel_dot_lp.update((vel_mps - prev) / dt_s, dt_s),
            _ => DVec3::ZERO,
        };
        self.prev_vel_mps = Some(vel_mps);

        let p = DVec3::new(
            gains.mpc_xy_vel_p_acc,
            gains.mpc_xy_vel_p_acc,
            gains.mpc_z_vel_p_acc,
        );
        let i = DVec3::new(
            gains.mpc_xy_vel_i_acc,
            gains.mpc_xy_vel_i_acc,
            gains.mpc_z_vel_i_acc,
        );
        let d = DVec3::new(
            gains.mpc_xy_vel_d_acc,
            gains.mpc_xy_vel_d_acc,
            gains.mpc_z_vel_d_acc,
        );

        let mut vel_err = vel_sp_mps - vel_mps;
        let acc_sp = p * vel_err + self.vel_int_mps2 - d * vel_dot;

        // PositionControl::_accelerationControl: the thrust direction assumes standard
        // gravity, then the collective thrust is projected on it.
        let hover = hover_thrust.clamp(0.01, 1.0);
        let body_z = DVec3::new(acc_sp.x, acc_sp.y, GRAVITY_MPS2).normalize();
        let body_z = limit_tilt(body_z, max_tilt_rad);
        let collective = (acc_sp.z + GRAVITY_MPS2) * (hover / GRAVITY_MPS2) / body_z.z.max(1e-3);
        let collective = collective.max(gains.mpc_thr_min);
        let mut thr = body_z * collective;

        // Vertical anti-windup: stop integrating into a saturated vertical thrust.
        if (thr.z <= gains.mpc_thr_min && vel_err.z <= 0.0)
            || (thr.z >= gains.mpc_thr_max && vel_err.z >= 0.0)
        {
            vel_err.z = 0.0;
        }

        // Vertical priority with a horizontal margin.
        let thr_max = gains.mpc_thr_max;
        let thr_xy = DVec2::new(thr.x, thr.y);
        let thr_xy_norm = thr_xy.length();
        let allocated_xy = thr_xy_norm.min(gains.mpc_thr_xy_marg);
        let thr_z_max = (thr_max * thr_max - allocated_xy * allocated_xy)
            .max(0.0)
            .sqrt();
        thr.z = thr.z.min(thr_z_max);
        let thr_xy_max = (thr_max * thr_max - thr.z * thr.z).max(0.0).sqrt();
        let thr_xy = if thr_xy_norm > thr_xy_max && thr_xy_norm > 0.0 {
            thr_xy * (thr_xy_max / thr_xy_norm)
        } else {
            thr_xy
        };
        thr.x = thr_xy.x;
        thr.y = thr_xy.y;

        // Horizontal tracking anti-reset windup (Rundqwist 1990), as PX4.
        let acc_xy_produced = thr_xy * (GRAVITY_MPS2 / hover);
        let acc_sp_xy = DVec2::new(acc_sp.x, acc_sp.y);
        let acc_limited_xy = if acc_sp_xy.length_squared() > acc_xy_produced.length_squared() {
            acc_xy_produced
        } else {
            acc_sp_xy
        };
        if gains.mpc_xy_vel_p_acc > 0.0 {
            let arw_gain = 2.0 / gains.mpc_xy_vel_p_acc;
            let corr = (acc_sp_xy - acc_limited_xy) * arw_gain;
            vel_err.x -= corr.x;
            vel_err.y -= corr.y;
        }

        self.vel_int_mps2 += i * vel_err * dt_s;
        self.vel_int_mps2.z = self.vel_int_mps2.z.clamp(-GRAVITY_MPS2, GRAVITY_MPS2);
        if !self.vel_int_mps2.is_finite() {
            self.vel_int_mps2 = DVec3::ZERO;
        }

        // The saturation above can only shrink the horizontal part; re-apply the tilt
        // limit anyway so that the attitude setpoint never asks for more.
        let len = thr.length();
        let thrust_world = if len > 1e-9 {
            limit_tilt(thr / len, max_tilt_rad) * len
        } else {
            DVec3::ZERO
        };
        ThrustSetpoint { thrust_world }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_hover_with_zero_error_it_asks_for_hover_thrust_straight_up() {
        let g = Px4Gains::default();
        let mut c = VelocityController::new(&g);
        let sp = c.update(0.02, DVec3::ZERO, DVec3::ZERO, 0.52, 0.7, &g);
        assert!((sp.thrust_world - DVec3::new(0.0, 0.0, 0.52)).length() < 1e-12);
    }

    #[test]
    fn a_large_horizontal_error_is_tilt_limited() {
        let g = Px4Gains::default();
        let mut c = VelocityController::new(&g);
        let max_tilt = 40f64.to_radians();
        let sp = c.update(
            0.02,
            DVec3::ZERO,
            DVec3::new(20.0, 0.0, 0.0),
            0.52,
            max_tilt,
            &g,
        );
        let t = sp.thrust_world;
        let tilt = (t.z / t.length()).acos();
        assert!(tilt <= max_tilt + 1e-12, "tilt {tilt}");
        assert!(t.x > 0.0);
        assert!(t.length() <= g.mpc_thr_max + 1e-12);
    }

    #[test]
    fn vertical_integrator_is_bounded_by_gravity() {
        let g = Px4Gains::default();
        let mut c = VelocityController::new(&g);
        for _ in 0..10_000 {
            c.update(0.02, DVec3::ZERO, DVec3::new(0.0, 0.0, -1.5), 0.52, 0.7, &g);
        }
        assert!(c.integral_mps2().z >= -GRAVITY_MPS2 - 1e-12);
    }
}
