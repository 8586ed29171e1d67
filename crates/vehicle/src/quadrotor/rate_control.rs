//! PX4 `RateControl::update`: body-rate PID to a normalised torque, with the D term on the
//! low-passed angular acceleration and the integrator frozen in the direction the mixer
//! saturates.

use super::gains::Px4Gains;
use crate::math::LowPass;
use glam::DVec3;

/// State of the rate PID.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RateController {
    /// Integrator, normalised torque.
    rate_int: DVec3,
    /// Previous body rate, rad/s.
    prev_omega: Option<DVec3>,
    /// Angular-acceleration low-pass (IMU_DGYRO_CUTOFF).
    accel_lp: LowPass,
}

/// Which torque axes the mixer could not deliver, in each direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Saturation {
    /// Axis (roll, pitch, yaw) saturated towards positive torque.
    pub positive: [bool; 3],
    /// Axis saturated towards negative torque.
    pub negative: [bool; 3],
}

impl RateController {
    /// A controller with a zero integrator.
    pub(crate) fn new(gains: &Px4Gains) -> Self {
        Self {
            rate_int: DVec3::ZERO,
            prev_omega: None,
            accel_lp: LowPass::new(gains.imu_dgyro_cutoff_hz),
        }
    }

    /// Resets the integrator and the derivative (PX4 does this while landed).
    pub(crate) fn reset(&mut self) {
        self.rate_int = DVec3::ZERO;
        self.prev_omega = None;
        self.accel_lp.reset();
    }

    /// One update `dt_s` after the previous: the normalised torque (roll, pitch, yaw) for
    /// the rate setpoint `rate_sp` (rad/s, body) given the body rate `omega`; `sat` is the
    /// mixer's saturation from the previous update.
    pub(crate) fn update(
        &mut self,
        dt_s: f64,
        omega: DVec3,
        rate_sp: DVec3,
        sat: Saturation,
        gains: &Px4Gains,
    ) -> DVec3 {
        let ang_accel = match self.prev_omega {
            Some(prev) if dt_s > 0.0 => self.accel_lp.update((omega - prev) / dt_s, dt_s),
            _ => DVec3::ZERO,
        };
        self.prev_omega = Some(omega);

        let k = DVec3::new(
            gains.mc_rollrate_k,
            gains.mc_pitchrate_k,
            gains.mc_yawrate_k,
        );
        let p = k * DVec3::new(
            gains.mc_rollrate_p,
            gains.mc_pitchrate_p,
            gains.mc_yawrate_p,
        );
        let i = k * DVec3::new(
            gains.mc_rollrate_i,
            gains.mc_pitchrate_i,
            gains.mc_yawrate_i,
        );
        let d = k * DVec3::new(
            gains.mc_rollrate_d,
            gains.mc_pitchrate_d,
            gains.mc_yawrate_d,
        );
        let lim = DVec3::new(
            gains.mc_rr_int_lim,
            gains.mc_pr_int_lim,
            gains.mc_yr_int_lim,
        );

        let err = rate_sp - omega;
        let torque = p * err + self.rate_int - d * ang_accel;

        // Integrator: frozen against saturation, and faded out for large errors
        // (PX4: i_factor = 1 - (e / 400 deg/s)^2).
        let mut int = self.rate_int.to_array();
        let e = err.to_array();
        let ia = i.to_array();
        let la = lim.to_array();
        for axis in 0..3 {
            let mut e_axis = e[axis];
            if (sat.positive[axis] && e_axis > 0.0) || (sat.negative[axis] && e_axis < 0.0) {
                e_axis = 0.0;
            }
            let f = e_axis / 400f64.to_radians();
            let i_factor = (1.0 - f * f).max(0.0);
            let next = int[axis] + i_factor * ia[axis] * e_axis * dt_s;
            int[axis] = if next.is_finite() {
                next.clamp(-la[axis], la[axis])
            } else {
                0.0
            };
        }
        self.rate_int = DVec3::from_array(int);
        if torque.is_finite() {
            torque
        } else {
            DVec3::ZERO
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_torque_and_saturated_integrator() {
        let g = Px4Gains {
            mc_rollrate_k: 2.0,
            ..Px4Gains::default()
        };
        let mut c = RateController::new(&g);
        let t = c.update(
            0.004,
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            Saturation::default(),
            &g,
        );
        // K * P * error = 2 * 0.15 * 1 rad/s.
        assert!((t.x - 0.3).abs() < 1e-12);
        let sat = Saturation {
            positive: [true, false, false],
            negative: [false; 3],
        };
        for _ in 0..100 {
            c.update(0.004, DVec3::ZERO, DVec3::new(1.0, 0.0, 0.0), sat, &g);
        }
        // Only the first (unsaturated) update integrated: K * I * e * dt * (1 - (e / 400 deg/s)^2).
        let t = c.update(0.004, DVec3::ZERO, DVec3::new(1.0, 0.0, 0.0), sat, &g);
        let f = 1.0 / 400f64.to_radians();
        assert!((t.x - 0.3 - 2.0 * 0.2 * 0.004 * (1.0 - f * f)).abs() < 1e-12);
    }
}
