//! PX4 controller parameters (defaults of PX4 v1.14 `mc_pos_control`, `mc_att_control`,
//! `mc_rate_control` and `control_allocator`), each field named after its PX4 parameter.
//! Four defaults differ from PX4's, each saying why: MPC_Z_VEL_P_ACC, MPC_Z_VEL_I_ACC,
//! MC_ROLLRATE_K and MC_PITCHRATE_K. Two fields are not PX4 parameters:
//! `tilt_setpoint_margin_rad` and `yaw_reference_leash_rad`.

/// Gains and limits of the PX4-like cascade. Rates in rad/s, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Px4Gains {
    /// Rate of the velocity loop, Hz (brief: 50 Hz).
    pub position_loop_hz: f64,
    /// Rate of the attitude and rate loops and the mixer, Hz (brief: 250 Hz).
    pub attitude_loop_hz: f64,
    /// MPC_XY_VEL_P_ACC: horizontal velocity P gain, (m/s^2)/(m/s). Default 1.8.
    pub mpc_xy_vel_p_acc: f64,
    /// MPC_XY_VEL_I_ACC: horizontal velocity I gain, (m/s^2)/m. Default 0.4.
    pub mpc_xy_vel_i_acc: f64,
    /// MPC_XY_VEL_D_ACC: horizontal velocity D gain, (m/s^2)/(m/s^2). Default 0.2.
    pub mpc_xy_vel_d_acc: f64,
    /// MPC_Z_VEL_P_ACC: vertical velocity P gain, (m/s^2)/(m/s). Default here 6.0 (PX4: 4.0).
    pub mpc_z_vel_p_acc: f64,
    /// MPC_Z_VEL_I_ACC: vertical velocity I gain, (m/s^2)/m. Default here 4.0 (PX4: 2.0).
    /// Gazebo's rotor model loses about 30 % of thrust at 20 m/s (axial inflow); with PX4's
    /// 4.0 / 2.0 a hover-to-20 m/s step sinks 1.12 m before the integrator catches up,
    /// with 6.0 / 4.0 it sinks 0.63 m.
    pub mpc_z_vel_i_acc: f64,
    /// MPC_Z_VEL_D_ACC: vertical velocity D gain. Default 0.0.
    pub mpc_z_vel_d_acc: f64,
    /// MPC_VELD_LP: cutoff of the velocity-derivative low-pass for the D term, Hz. Default 5.
    pub mpc_veld_lp_hz: f64,
    /// MPC_THR_MIN: minimum collective thrust in flight (fraction). Default 0.12.
    pub mpc_thr_min: f64,
    /// MPC_THR_MAX: maximum collective thrust (fraction). Default 1.0.
    pub mpc_thr_max: f64,
    /// MPC_THR_XY_MARG: horizontal thrust margin kept when vertical thrust has priority
    /// (fraction). Default 0.3.
    pub mpc_thr_xy_marg: f64,
    /// MPC_THR_HOVER: hover thrust fraction. `None` (the default) uses the airframe's exact
    /// hover thrust, as PX4's hover-thrust estimator converges to (0.521 for the Iris).
    pub mpc_thr_hover: Option<f64>,
    /// Margin between the tilt limit given to the vehicle and the tilt the velocity loop
    /// may ask for, rad, so that attitude overshoot never carries the real tilt past the
    /// limit (not a PX4 parameter). Default 2 deg.
    pub tilt_setpoint_margin_rad: f64,
    /// MC_ROLL_P: roll attitude P gain, (rad/s)/rad. Default 6.5.
    pub mc_roll_p: f64,
    /// MC_PITCH_P: pitch attitude P gain, (rad/s)/rad. Default 6.5.
    pub mc_pitch_p: f64,
    /// MC_YAW_P: yaw attitude P gain, (rad/s)/rad. Default 2.8.
    pub mc_yaw_p: f64,
    /// MC_YAW_WEIGHT: weight of yaw against roll/pitch in the attitude error. Default 0.4.
    pub mc_yaw_weight: f64,
    /// MC_ROLLRATE_MAX: roll rate limit, rad/s. Default 220 deg/s.
    pub mc_rollrate_max_radps: f64,
    /// MC_PITCHRATE_MAX: pitch rate limit, rad/s. Default 220 deg/s.
    pub mc_pitchrate_max_radps: f64,
    /// MC_YAWRATE_MAX: yaw rate limit, rad/s. Default 200 deg/s.
    pub mc_yawrate_max_radps: f64,
    /// How far the yaw reference may lead the actual yaw, rad (not a PX4 parameter). The
    /// commanded yaw is reached by a reference that turns towards it at MC_YAW_P times the
    /// remaining angle (at most MC_YAWRATE_MAX), is fed forward as the yaw-rate setpoint
    /// (PX4 `yawspeed_setpoint`) and is kept within this of the actual yaw, so that the
    /// attitude error stays small and a large yaw swing does not disturb the tilt.
    /// Default 15 deg.
    pub yaw_reference_leash_rad: f64,
    /// MC_ROLLRATE_P: roll rate P gain, normalised torque per rad/s. Default 0.15.
    pub mc_rollrate_p: f64,
    /// MC_ROLLRATE_I: roll rate I gain, normalised torque per rad. Default 0.2.
    pub mc_rollrate_i: f64,
    /// MC_ROLLRATE_D: roll rate D gain, normalised torque per rad/s^2. Default 0.003.
    pub mc_rollrate_d: f64,
    /// MC_ROLLRATE_K: overall roll rate gain multiplier. Default here 3.0 (PX4: 1.0): the
    /// linear thrust map gives about 0.77 of SITL's torque per unit and the axial-inflow
    /// thrust loss halves it at 20 m/s; with 1.0 the tilt overshoots 45 deg by up to 13 deg
    /// in 20 m/s reversals, with 3.0 it stays below the limit.
    pub mc_rollrate_k: f64,
    /// MC_RR_INT_LIM: roll rate integrator limit, normalised torque. Default 0.3.
    pub mc_rr_int_lim: f64,
    /// MC_PITCHRATE_P: pitch rate P gain. Default 0.15.
    pub mc_pitchrate_p: f64,
    /// MC_PITCHRATE_I: pitch rate I gain. Default 0.2.
    pub mc_pitchrate_i: f64,
    /// MC_PITCHRATE_D: pitch rate D gain. Default 0.003.
    pub mc_pitchrate_d: f64,
    /// MC_PITCHRATE_K: overall pitch rate gain multiplier. Default here 3.0 (PX4: 1.0), as
    /// MC_ROLLRATE_K.
    pub mc_pitchrate_k: f64,
    /// MC_PR_INT_LIM: pitch rate integrator limit. Default 0.3.
    pub mc_pr_int_lim: f64,
    /// MC_YAWRATE_P: yaw rate P gain. Default 0.2.
    pub mc_yawrate_p: f64,
    /// MC_YAWRATE_I: yaw rate I gain. Default 0.1.
    pub mc_yawrate_i: f64,
    /// MC_YAWRATE_D: yaw rate D gain. Default 0.0.
    pub mc_yawrate_d: f64,
    /// MC_YAWRATE_K: overall yaw rate gain multiplier. Default 1.0.
    pub mc_yawrate_k: f64,
    /// MC_YR_INT_LIM: yaw rate integrator limit. Default 0.3.
    pub mc_yr_int_lim: f64,
    /// IMU_DGYRO_CUTOFF: cutoff of the angular-acceleration low-pass for the rate D term, Hz.
    /// Default 30.
    pub imu_dgyro_cutoff_hz: f64,
}

impl Default for Px4Gains {
    fn default() -> Self {
        Self {
            position_loop_hz: 50.0,
            attitude_loop_hz: 250.0,
            mpc_xy_vel_p_acc: 1.8,
            mpc_xy_vel_i_acc: 0.4,
            mpc_xy_vel_d_acc: 0.2,
            mpc_z_vel_p_acc: 6.0,
            mpc_z_vel_i_acc: 4.0,
            mpc_z_vel_d_acc: 0.0,
            mpc_veld_lp_hz: 5.0,
            mpc_thr_min: 0.12,
            mpc_thr_max: 1.0,
            mpc_thr_xy_marg: 0.3,
            mpc_thr_hover: None,
            tilt_setpoint_margin_rad: 2f64.to_radians(),
            mc_roll_p: 6.5,
            mc_pitch_p: 6.5,
            mc_yaw_p: 2.8,
            mc_yaw_weight: 0.4,
            mc_rollrate_max_radps: 220f64.to_radians(),
            mc_pitchrate_max_radps: 220f64.to_radians(),
            mc_yawrate_max_radps: 200f64.to_radians(),
            yaw_reference_leash_rad: 15f64.to_radians(),
            mc_rollrate_p: 0.15,
            mc_rollrate_i: 0.2,
            mc_rollrate_d: 0.003,
            mc_rollrate_k: 3.0,
            mc_rr_int_lim: 0.3,
            mc_pitchrate_p: 0.15,
            mc_pitchrate_i: 0.2,
            mc_pitchrate_d: 0.003,
            mc_pitchrate_k: 3.0,
            mc_pr_int_lim: 0.3,
            mc_yawrate_p: 0.2,
            mc_yawrate_i: 0.1,
            mc_yawrate_d: 0.0,
            mc_yawrate_k: 1.0,
            mc_yr_int_lim: 0.3,
            imu_dgyro_cutoff_hz: 30.0,
        }
    }
}
