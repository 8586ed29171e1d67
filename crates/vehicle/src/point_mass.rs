//! A point-mass vehicle: tracks the velocity setpoint with a first-order time constant,
//! under a horizontal and a vertical acceleration limit and a jerk limit. Yaw turns
//! towards the commanded yaw at a constant rate limit. The attitude is level (yaw only).
//!
//! Wind is ignored: the point mass is the idealised vehicle that flies exactly the
//! kinematics the planner counts on, so that planner and dynamics effects can be told apart.

use crate::math::{clamp_velocity_setpoint, wrap_pi};
use crate::{RigidBodyState, VehicleModel, VelocityCommand};
use glam::{DQuat, DVec3};

/// Time constant of the point mass's first-order velocity tracking, s: the acceleration
/// asked for is (v_sp - v) / 0.3 s before the limits (about PX4's closed velocity loop).
pub const POINT_MASS_VELOCITY_TIME_CONSTANT_S: f64 = 0.3;

/// Configuration of a [`PointMass`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMassConfig {
    /// Start position, m (ENU). A z below 0 is raised to 0.
    pub start_m: DVec3,
    /// Start heading, rad, CCW from east.
    pub start_yaw_rad: f64,
    /// Largest horizontal acceleration, m/s^2 (default 5, the scenario's `max_accel_mps2`);
    /// the vertical acceleration is limited to the same value.
    pub max_accel_mps2: f64,
    /// Largest jerk (norm of the 3-D acceleration change rate), m/s^3 (default 30).
    pub max_jerk_mps3: f64,
    /// Largest horizontal speed setpoint, m/s (default 25).
    pub max_speed_mps: f64,
    /// Largest climb-speed setpoint, m/s (default 3).
    pub climb_speed_mps: f64,
    /// Largest descent-speed setpoint, m/s (default 1.5).
    pub descent_speed_mps: f64,
    /// Yaw rate limit, rad/s (default 200 deg/s, PX4 MC_YAWRATE_MAX).
    pub yaw_rate_radps: f64,
}

impl Default for PointMassConfig {
    fn default() -> Self {
        Self {
            start_m: DVec3::ZERO,
            start_yaw_rad: 0.0,
            max_accel_mps2: 5.0,
            max_jerk_mps3: 30.0,
            max_speed_mps: 25.0,
            climb_speed_mps: 3.0,
            descent_speed_mps: 1.5,
            yaw_rate_radps: 200f64.to_radians(),
        }
    }
}

/// An acceleration- and jerk-limited point mass (see the module documentation).
#[derive(Clone, Debug)]
pub struct PointMass {
    cfg: PointMassConfig,
    pos_m: DVec3,
    vel_mps: DVec3,
    accel_mps2: DVec3,
    yaw_rad: f64,
    yaw_rate_radps: f64,
    yaw_sp_rad: f64,
    yaw_commanded: bool,
}

impl PointMass {
    /// A point mass at rest at `cfg.start_m`.
    pub fn new(cfg: PointMassConfig) -> Self {
        let start = if cfg.start_m.is_finite() {
            cfg.start_m
        } else {
            DVec3::ZERO
        };
        let yaw = if cfg.start_yaw_rad.is_finite() {
            wrap_pi(cfg.start_yaw_rad)
        } else {
            0.0
        };
        Self {
            cfg,
            pos_m: DVec3::new(start.x, start.y, start.z.max(0.0)),
            vel_mps: DVec3::ZERO,
            accel_mps2: DVec3::ZERO,
            yaw_rad: yaw,
            yaw_rate_radps: 0.0,
            yaw_sp_rad: yaw,
            yaw_commanded: false,
        }
    }

    /// The configuration this point mass was built with.
    pub fn config(&self) -> &PointMassConfig {
        &self.cfg
    }

    fn limit_accel(&self, a: DVec3) -> DVec3 {
        let max = self.cfg.max_accel_mps2.max(0.0);
        let xy = a.truncate();
        let xy = if xy.length() > max {
            xy.normalize_or_zero() * max
        } else {
            xy
        };
        DVec3::new(xy.x, xy.y, a.z.clamp(-max, max))
    }
}

impl VehicleModel for PointMass {
    fn state(&self) -> RigidBodyState {
        RigidBodyState {
            pos_m: self.pos_m,
            vel_mps: self.vel_mps,
            accel_mps2: self.accel_mps2,
            world_from_body: DQuat::from_rotation_z(self.yaw_rad),
            omega_body_radps: DVec3::new(0.0, 0.0, self.yaw_rate_radps),
        }
    }

    fn yaw_rad(&self) -> f64 {
        self.yaw_rad
    }

    fn step(&mut self, dt_s: f64, cmd: &VelocityCommand, _wind_mps: DVec3) {
        if !dt_s.is_finite() || dt_s <= 0.0 {
            return;
        }
        let vel_sp = clamp_velocity_setpoint(
            cmd.vel_mps,
            self.cfg.max_speed_mps,
            self.cfg.climb_speed_mps,
            self.cfg.descent_speed_mps,
        );
        // First-order tracking, then the acceleration limits.
        let a_des = self.limit_accel((vel_sp - self.vel_mps) / POINT_MASS_VELOCITY_TIME_CONSTANT_S);
        // Jerk limit on the change of acceleration. The new acceleration lies between the
        // old one and a_des, both inside the (convex) acceleration limits.
        let da = a_des - self.accel_mps2;
        let max_da = self.cfg.max_jerk_mps3.max(0.0) * dt_s;
        let da = if da.length() > max_da {
            da.normalize_or_zero() * max_da
        } else {
            da
        };
        let mut accel = self.accel_mps2 + da;
        let mut vel = self.vel_mps + accel * dt_s;
        let mut pos = self.pos_m + vel * dt_s;
        if pos.z <= 0.0 {
            // Ground contact: no sinking, no downward velocity or acceleration.
            pos.z = 0.0;
            vel.z = vel.z.max(0.0);
            accel.z = accel.z.max(0.0);
        }
        self.pos_m = pos;
        self.vel_mps = vel;
        self.accel_mps2 = accel;

        match cmd.yaw_rad.filter(|y| y.is_finite()) {
            Some(y) => {
                self.yaw_sp_rad = wrap_pi(y);
                self.yaw_commanded = true;
            }
            None => {
                if self.yaw_commanded {
                    self.yaw_sp_rad = self.yaw_rad;
                    self.yaw_commanded = false;
                }
            }
        }
        let max_dyaw = self.cfg.yaw_rate_radps.max(0.0) * dt_s;
        let dyaw = wrap_pi(self.yaw_sp_rad - self.yaw_rad).clamp(-max_dyaw, max_dyaw);
        self.yaw_rad = wrap_pi(self.yaw_rad + dyaw);
        self.yaw_rate_radps = dyaw / dt_s;
    }

    /// Always 0: the point mass is level.
    fn tilt_rad(&self) -> f64 {
        0.0
    }
}
