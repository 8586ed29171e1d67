//! Vehicle dynamics for the escapefield simulator.
//!
//! Two models fly a velocity setpoint ([`VelocityCommand`]) through the same
//! [`VehicleModel`] trait:
//! - [`Quadrotor`]: a 6-DOF rigid body with the parameters of PX4-SITL's
//!   Gazebo "Iris" (`iris.sdf`, `gazebo_motor_model.cpp`), flown by a PX4-like
//!   cascade (velocity PID at 50 Hz, attitude P and rate PID at 250 Hz, a
//!   sequential-desaturation mixer with airmode off).
//! - [`PointMass`]: an acceleration- and jerk-limited point that tracks the
//!   velocity setpoint with a first-order time constant.
//!
//! Frames: the world is ENU (x east, y north, z up, ground at z = 0); the body
//! is FLU (x forward, y left, z up). Units are SI; angles are radians.
//! Both models sit on the ground (z = 0) without sinking below it.

#![warn(missing_docs)]

mod math;
mod point_mass;
mod quadrotor;

use glam::{DQuat, DVec3};

pub use point_mass::{PointMass, PointMassConfig, POINT_MASS_VELOCITY_TIME_CONSTANT_S};
pub use quadrotor::airframe::{IrisAirframe, RotorSpec, SpinDirection};
pub use quadrotor::gains::Px4Gains;
pub use quadrotor::{Quadrotor, QuadrotorConfig};

/// Standard gravity in m/s^2 (PX4 `CONSTANTS_ONE_G`), used by the physics and the controllers.
pub const GRAVITY_MPS2: f64 = 9.80665;

/// The kinematic state of a vehicle's body, in the world ENU frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBodyState {
    /// Position of the centre of mass, m (ENU).
    pub pos_m: DVec3,
    /// Velocity of the centre of mass, m/s (ENU).
    pub vel_mps: DVec3,
    /// Kinematic acceleration dv/dt over the last physics step, m/s^2 (ENU; gravity is
    /// included, so a body at rest or in steady flight reads zero).
    pub accel_mps2: DVec3,
    /// Attitude: rotation taking body FLU vectors to world ENU vectors.
    pub world_from_body: DQuat,
    /// Angular velocity in the body FLU frame, rad/s.
    pub omega_body_radps: DVec3,
}

/// A velocity setpoint, as a planner sends it (PX4 offboard velocity mode).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityCommand {
    /// Desired velocity, m/s (ENU). Each model clamps it to its horizontal speed,
    /// climb-speed and descent-speed limits.
    pub vel_mps: DVec3,
    /// Desired yaw, rad, counter-clockwise from east (the heading of body x).
    /// `None` holds the heading the vehicle had when the command became `None`.
    pub yaw_rad: Option<f64>,
}

/// A vehicle the simulation loop can fly with velocity setpoints.
pub trait VehicleModel: Send {
    /// The current body state.
    fn state(&self) -> RigidBodyState;
    /// The current yaw (heading of body x projected on the ground), rad, CCW from east, in (-pi, pi].
    fn yaw_rad(&self) -> f64;
    /// Advances the model by `dt_s` seconds (the loop uses 0.002 s) under the latest
    /// command `cmd` and the wind velocity `wind_mps` (m/s, ENU) at the vehicle.
    /// Non-finite inputs are ignored (treated as zero velocity / no yaw / no wind).
    fn step(&mut self, dt_s: f64, cmd: &VelocityCommand, wind_mps: DVec3);
    /// The tilt: the angle between body z and world z, rad, in [0, pi].
    fn tilt_rad(&self) -> f64;
}
