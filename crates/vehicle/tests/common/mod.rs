//! Flight harness shared by the integration tests: steps a model at the simulation loop's
//! 2 ms and records what the tests measure.

#![allow(dead_code)]

use escapefield_vehicle::{
    Quadrotor, QuadrotorConfig, RigidBodyState, VehicleModel, VelocityCommand,
};
use glam::DVec3;

/// The simulation loop's physics step, s.
pub const DT_S: f64 = 0.002;

/// One recorded step.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Time since the start of this flight segment, s.
    pub t_s: f64,
    /// Body state after the step.
    pub state: RigidBodyState,
    /// Tilt after the step, rad.
    pub tilt_rad: f64,
    /// Yaw after the step, rad.
    pub yaw_rad: f64,
}

/// A velocity command with no yaw.
pub fn vel(x: f64, y: f64, z: f64) -> VelocityCommand {
    VelocityCommand {
        vel_mps: DVec3::new(x, y, z),
        yaw_rad: None,
    }
}

/// Flies `seconds` under a fixed command and wind, recording every step.
pub fn fly(
    model: &mut dyn VehicleModel,
    seconds: f64,
    cmd: VelocityCommand,
    wind_mps: DVec3,
) -> Vec<Sample> {
    let n = (seconds / DT_S).round() as usize;
    (0..n)
        .map(|i| {
            model.step(DT_S, &cmd, wind_mps);
            Sample {
                t_s: (i + 1) as f64 * DT_S,
                state: model.state(),
                tilt_rad: model.tilt_rad(),
                yaw_rad: model.yaw_rad(),
            }
        })
        .collect()
}

/// Smallest and largest of `f` over the samples.
pub fn range(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> (f64, f64) {
    samples
        .iter()
        .map(f)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// A default (Iris, PX4 gains) quadrotor that has taken off from the ground: climbed at
/// 3 m/s until 10 m, then been commanded to hold (zero velocity) for `settle_s`.
pub fn quad_hovering_after_takeoff(settle_s: f64) -> Quadrotor {
    let mut quad = Quadrotor::new(QuadrotorConfig::default());
    let climb = vel(0.0, 0.0, 3.0);
    let mut guard = 0;
    while quad.state().pos_m.z < 10.0 {
        quad.step(DT_S, &climb, DVec3::ZERO);
        guard += 1;
        assert!(guard < 10_000, "no take-off within 20 s");
    }
    fly(&mut quad, settle_s, vel(0.0, 0.0, 0.0), DVec3::ZERO);
    quad
}
