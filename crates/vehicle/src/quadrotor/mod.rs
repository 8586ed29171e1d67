//! The Iris-like quadrotor: the Gazebo Iris rigid body and rotors under a PX4-like cascade.
//!
//! Each physics sub-step (at most 2 ms) runs, when due: the velocity loop (50 Hz), then the
//! attitude loop, rate loop and mixer (250 Hz), then the rotor forces and the rigid-body
//! integration. The controllers see the true state (no estimator, no sensor noise).
//! The commanded yaw is reached through a yaw reference with yaw-rate feedforward (see
//! [`Px4Gains::yaw_reference_leash_rad`]). While landed and not asked to climb, the motors
//! are stopped and every integrator is reset; a climb command takes off.

pub mod airframe;
mod attitude_control;
mod body;
pub mod gains;
mod mixer;
mod rate_control;
mod rotor;
mod velocity_control;

use crate::math::{attitude_from_body_z, clamp_velocity_setpoint, tilt_of, wrap_pi, yaw_of};
use crate::{RigidBodyState, VehicleModel, VelocityCommand};
use airframe::IrisAirframe;
use body::Body;
use gains::Px4Gains;
use glam::{DQuat, DVec3};
use mixer::Mixer;
use rate_control::{RateController, Saturation};
use velocity_control::VelocityController;

/// Longest physics sub-step, s: `step` splits longer steps into sub-steps of at most this.
const MAX_PHYSICS_STEP_S: f64 = 0.002;

/// Configuration of a [`Quadrotor`]: where it starts, its limits, its airframe and gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadrotorConfig {
    /// Start position, m (ENU). z = 0 starts landed; a z below 0 is raised to 0.
    pub start_m: DVec3,
    /// Start heading, rad, CCW from east.
    pub start_yaw_rad: f64,
    /// Largest tilt of the thrust axis, rad (PX4 MPC_TILTMAX_AIR, default 45 deg). The real
    /// tilt stays below it: the velocity loop asks for at most this minus
    /// `gains.tilt_setpoint_margin_rad`.
    pub max_tilt_rad: f64,
    /// Largest horizontal speed setpoint, m/s (PX4 MPC_XY_VEL_MAX; default 25, the scenario's).
    pub max_speed_mps: f64,
    /// Largest climb-speed setpoint, m/s (PX4 MPC_Z_VEL_MAX_UP, default 3).
    pub climb_speed_mps: f64,
    /// Largest descent-speed setpoint, m/s (PX4 MPC_Z_VEL_MAX_DN, default 1.5).
    pub descent_speed_mps: f64,
    /// The physical airframe (defaults: the Gazebo Iris).
    pub airframe: IrisAirframe,
    /// The controller gains (defaults: PX4's).
    pub gains: Px4Gains,
}

impl Default for QuadrotorConfig {
    fn default() -> Self {
        Self {
            start_m: DVec3::ZERO,
            start_yaw_rad: 0.0,
            max_tilt_rad: 45f64.to_radians(),
            max_speed_mps: 25.0,
            climb_speed_mps: 3.0,
            descent_speed_mps: 1.5,
            airframe: IrisAirframe::default(),
            gains: Px4Gains::default(),
        }
    }
}

/// An Iris-like quadrotor flown by a PX4-like velocity / attitude / rate cascade.
#[derive(Clone, Debug)]
pub struct Quadrotor {
    cfg: QuadrotorConfig,
    body: Body,
    /// Rotor speeds, rad/s.
    rotor_speed_radps: [f64; 4],
    /// Rotor speed commands from the mixer, rad/s.
    rotor_cmd_radps: [f64; 4],
    /// The rotor speeds' lag over the last physics step's length.
    rotor_lag: rotor::RotorLag,
    mixer: Mixer,
    vel_ctrl: VelocityController,
    rate_ctrl: RateController,
    saturation: Saturation,
    /// Hover thrust fraction used by the velocity loop.
    hover_thrust: f64,
    /// Time since the last velocity-loop / attitude-loop update, s.
    since_pos_update_s: f64,
    since_att_update_s: f64,
    /// Current yaw setpoint, rad, and whether the last command gave a yaw.
    yaw_sp_rad: f64,
    yaw_commanded: bool,
    /// Yaw reference that turns towards `yaw_sp_rad` at MC_YAWRATE_MAX, rad.
    yaw_ref_rad: f64,
    /// Outputs of the velocity loop: thrust direction (unit, world) and collective thrust
    /// (0..1); the attitude setpoint built from that direction and the yaw reference.
    thrust_dir_sp: DVec3,
    thrust_sp: f64,
    att_sp: DQuat,
    /// True while landed and not asked to climb: motors stopped, integrators reset.
    idle: bool,
}

impl Quadrotor {
    /// A quadrotor at rest at `cfg.start_m` (landed if z = 0), motors stopped.
    pub fn new(cfg: QuadrotorConfig) -> Self {
        let yaw = if cfg.start_yaw_rad.is_finite() {
            wrap_pi(cfg.start_yaw_rad)
        } else {
            0.0
        };
        let start = if cfg.start_m.is_finite() {
            cfg.start_m
        } else {
            DVec3::ZERO
        };
        let body = Body::at_rest(start, yaw);
        let hover_thrust = cfg
            .gains
            .mpc_thr_hover
            .unwrap_or_else(|| cfg.airframe.hover_thrust())
            .clamp(0.05, 0.95);
        let mut quad = Self {
            cfg,
            body,
            rotor_speed_radps: [0.0; 4],
            rotor_cmd_radps: [0.0; 4],
            rotor_lag: rotor::RotorLag::new(MAX_PHYSICS_STEP_S, &cfg.airframe),
            mixer: Mixer::new(&cfg.airframe),
            vel_ctrl: VelocityController::new(&cfg.gains),
            rate_ctrl: RateController::new(&cfg.gains),
            saturation: Saturation::default(),
            hover_thrust,
            since_pos_update_s: f64::INFINITY,
            since_att_update_s: f64::INFINITY,
            yaw_sp_rad: yaw,
            yaw_commanded: false,
            yaw_ref_rad: yaw,
            thrust_dir_sp: DVec3::Z,
            thrust_sp: 0.0,
            att_sp: DQuat::from_rotation_z(yaw),
            idle: body.resting,
        };
        // Starting in the air: spin the rotors at hover speed so the first steps do not drop.
        if !body.resting {
            let w = quad.cfg.airframe.max_rot_velocity_radps * hover_thrust.sqrt();
            quad.rotor_speed_radps = [w; 4];
            quad.rotor_cmd_radps = [w; 4];
            quad.thrust_sp = hover_thrust;
        }
        quad
    }

    /// The configuration this quadrotor was built with.
    pub fn config(&self) -> &QuadrotorConfig {
        &self.cfg
    }

    /// Current rotor speeds, rad/s, in motor order 0..3.
    pub fn rotor_speeds_radps(&self) -> [f64; 4] {
        self.rotor_speed_radps
    }

    /// Current collective thrust setpoint of the velocity loop, fraction 0..1.
    pub fn thrust_setpoint(&self) -> f64 {
        self.thrust_sp
    }

    /// The attitude setpoint of the attitude loop (world from body).
    pub fn attitude_setpoint(&self) -> DQuat {
        self.att_sp
    }

    /// True while the vehicle rests on the ground.
    pub fn on_ground(&self) -> bool {
        self.body.resting
    }

    fn update_yaw_setpoint(&mut self, cmd: &VelocityCommand) {
        match cmd.yaw_rad.filter(|y| y.is_finite()) {
            Some(y) => {
                self.yaw_sp_rad = wrap_pi(y);
                self.yaw_commanded = true;
            }
            None => {
                if self.yaw_commanded {
                    self.yaw_sp_rad = yaw_of(self.body.world_from_body);
                    self.yaw_commanded = false;
                }
            }
        }
    }

    fn velocity_loop(&mut self, dt_s: f64, cmd: &VelocityCommand) {
        let vel_sp = clamp_velocity_setpoint(
            cmd.vel_mps,
            self.cfg.max_speed_mps,
            self.cfg.climb_speed_mps,
            self.cfg.descent_speed_mps,
        );
        self.idle = self.body.resting && vel_sp.z <= 0.0;
        if self.idle {
            self.vel_ctrl.reset();
            self.rate_ctrl.reset();
            self.yaw_sp_rad = yaw_of(self.body.world_from_body);
            self.yaw_ref_rad = self.yaw_sp_rad;
            self.thrust_dir_sp = DVec3::Z;
            self.att_sp = DQuat::from_rotation_z(self.yaw_sp_rad);
            self.thrust_sp = 0.0;
            return;
        }
        if self.body.resting {
            // Taking off: PX4 keeps the integrators reset until airborne.
            self.vel_ctrl.reset();
        }
        let g = &self.cfg.gains;
        let max_tilt = (self.cfg.max_tilt_rad - g.tilt_setpoint_margin_rad).max(0.0);
        let sp = self.vel_ctrl.update(
            dt_s,
            self.body.vel_mps,
            vel_sp,
            self.hover_thrust,
            max_tilt,
            g,
        );
        let len = sp.thrust_world.length();
        self.thrust_dir_sp = if len > 1e-9 {
            sp.thrust_world / len
        } else {
            DVec3::Z
        };
        self.thrust_sp = len;
    }

    fn attitude_loop(&mut self, dt_s: f64) {
        let max_w = self.cfg.airframe.max_rot_velocity_radps;
        if self.idle {
            self.rate_ctrl.reset();
            self.saturation = Saturation::default();
            self.rotor_cmd_radps = [0.0; 4];
            return;
        }
        if self.body.resting {
            self.rate_ctrl.reset();
        }
        let g = &self.cfg.gains;
        // Yaw reference: approaches the yaw setpoint at MC_YAW_P times the remaining error,
        // at most MC_YAWRATE_MAX, and is leashed to the actual yaw; its rate is fed forward.
        let yaw = yaw_of(self.body.world_from_body);
        let remaining = wrap_pi(self.yaw_sp_rad - self.yaw_ref_rad);
        let ref_rate = (g.mc_yaw_p.max(0.0) * remaining.abs()).min(g.mc_yawrate_max_radps.max(0.0));
        let max_step = ref_rate * dt_s;
        let step = remaining.clamp(-max_step, max_step);
        let leash = g.yaw_reference_leash_rad.max(0.0);
        let lead = wrap_pi(self.yaw_ref_rad + step - yaw).clamp(-leash, leash);
        let new_ref = wrap_pi(yaw + lead);
        let yawspeed_ff = wrap_pi(new_ref - self.yaw_ref_rad) / dt_s;
        self.yaw_ref_rad = new_ref;
        self.att_sp = attitude_from_body_z(self.thrust_dir_sp, self.yaw_ref_rad);
        let rate_sp =
            attitude_control::rate_setpoint(self.body.world_from_body, self.att_sp, yawspeed_ff, g);
        let torque = self.rate_ctrl.update(
            dt_s,
            self.body.omega_body_radps,
            rate_sp,
            self.saturation,
            g,
        );
        let out = self.mixer.mix(torque, self.thrust_sp);
        self.saturation = out.saturation;
        for (cmd, u) in self.rotor_cmd_radps.iter_mut().zip(out.rel_thrust) {
            *cmd = max_w * u.clamp(0.0, 1.0).sqrt();
        }
    }

    fn physics(&mut self, dt_s: f64, wind_mps: DVec3) {
        let af = &self.cfg.airframe;
        let b = self.body;
        let air_body =
            rotor::BodyInAir::new(b.world_from_body, b.vel_mps, b.omega_body_radps, wind_mps);
        let mut force = DVec3::ZERO;
        let mut torque = DVec3::ZERO;
        for (rotor, w) in af.rotors.iter().zip(self.rotor_speed_radps) {
            let r = rotor::rotor_wrench(rotor, w, &air_body, af);
            force += r.force_world_n;
            torque += r.torque_body_nm;
        }
        let air = b.vel_mps - wind_mps;
        force -= air * (air.length() * af.body_drag_coefficient_n_per_mps2);
        if !self.rotor_lag.is_for(dt_s) {
            self.rotor_lag = rotor::RotorLag::new(dt_s, af);
        }
        for (w, cmd) in self.rotor_speed_radps.iter_mut().zip(self.rotor_cmd_radps) {
            *w = self.rotor_lag.step(*w, cmd);
        }
        self.body
            .integrate(dt_s, force, torque, af.mass_kg, af.inertia_kgm2);
    }

    fn substep(&mut self, dt_s: f64, cmd: &VelocityCommand, wind_mps: DVec3) {
        let g = self.cfg.gains;
        let pos_period = 1.0 / g.position_loop_hz.max(1.0);
        let att_period = 1.0 / g.attitude_loop_hz.max(1.0);
        if advance_timer(&mut self.since_pos_update_s, dt_s, pos_period) {
            self.velocity_loop(pos_period, cmd);
        }
        if advance_timer(&mut self.since_att_update_s, dt_s, att_period) {
            self.attitude_loop(att_period);
        }
        self.physics(dt_s, wind_mps);
    }
}

/// Adds `dt_s` to the time since a loop last ran and says whether it is due now (a loop
/// starts due: its timer starts at infinity). A due loop's timer keeps the remainder.
fn advance_timer(since_s: &mut f64, dt_s: f64, period_s: f64) -> bool {
    *since_s += dt_s;
    if *since_s < period_s - 1e-9 {
        return false;
    }
    *since_s = if since_s.is_finite() {
        *since_s - period_s
    } else {
        0.0
    };
    if *since_s >= period_s - 1e-9 {
        // More than one period in one sub-step (a loop faster than the physics): run once.
        *since_s = 0.0;
    }
    true
}

impl VehicleModel for Quadrotor {
    fn state(&self) -> RigidBodyState {
        RigidBodyState {
            pos_m: self.body.pos_m,
            vel_mps: self.body.vel_mps,
            accel_mps2: self.body.accel_mps2,
            world_from_body: self.body.world_from_body,
            omega_body_radps: self.body.omega_body_radps,
        }
    }

    fn yaw_rad(&self) -> f64 {
        yaw_of(self.body.world_from_body)
    }

    fn step(&mut self, dt_s: f64, cmd: &VelocityCommand, wind_mps: DVec3) {
        if !dt_s.is_finite() || dt_s <= 0.0 {
            return;
        }
        let wind = if wind_mps.is_finite() {
            wind_mps
        } else {
            DVec3::ZERO
        };
        self.update_yaw_setpoint(cmd);
        let n = ((dt_s / MAX_PHYSICS_STEP_S) - 1e-9).ceil().max(1.0) as usize;
        let h = dt_s / n as f64;
        for _ in 0..n {
            self.substep(h, cmd, wind);
        }
    }

    fn tilt_rad(&self) -> f64 {
        tilt_of(self.body.world_from_body)
    }
}

#[cfg(test)]
mod tests {
    use super::advance_timer;

    #[test]
    fn loops_run_at_their_rate_from_the_first_step() {
        let mut since = f64::INFINITY;
        let runs: Vec<usize> = (0..25)
            .filter(|_| advance_timer(&mut since, 0.002, 0.02))
            .collect();
        // 50 Hz on a 500 Hz physics step: steps 0, 10 and 20.
        assert_eq!(runs, vec![0, 10, 20]);
    }
}
