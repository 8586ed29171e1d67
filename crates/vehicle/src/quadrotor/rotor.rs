//! The rotor model of `gazebo_motor_model.cpp`: first-order speed lag, thrust k w^2 scaled
//! down with axial air speed, rotor drag and rolling moment from the air velocity
//! perpendicular to the rotor axis, and drag (yaw) torque from the moment constant.

use super::airframe::{IrisAirframe, RotorSpec};
use glam::{DQuat, DVec3};

/// The first-order lag of the rotors' speeds to their commands over one step
/// (Gazebo's `FirstOrderFilter`: time constant `up` when speeding up, `down`
/// when slowing down, exact discretisation), its factors exp(-dt/tau) worked
/// out once for a step length (`None`: a time constant that is not positive,
/// the speed follows its command at once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RotorLag {
    dt_s: f64,
    up: Option<f64>,
    down: Option<f64>,
}

impl RotorLag {
    /// The lag over steps of `dt_s` (s) with the airframe's time constants.
    pub(crate) fn new(dt_s: f64, airframe: &IrisAirframe) -> RotorLag {
        let factor = |tau_s: f64| (tau_s > 0.0).then(|| (-dt_s / tau_s).exp());
        RotorLag {
            dt_s,
            up: factor(airframe.time_constant_up_s),
            down: factor(airframe.time_constant_down_s),
        }
    }

    /// Whether this is the lag over steps of `dt_s` (the same number to the
    /// bit; a quadrotor's airframe does not change).
    pub(crate) fn is_for(&self, dt_s: f64) -> bool {
        self.dt_s.to_bits() == dt_s.to_bits()
    }

    /// The rotor speed after one step from `speed_radps` toward `cmd_radps`, rad/s.
    pub(crate) fn step(&self, speed_radps: f64, cmd_radps: f64) -> f64 {
        let alpha = if cmd_radps > speed_radps {
            self.up
        } else {
            self.down
        };
        match alpha {
            Some(alpha) => alpha * speed_radps + (1.0 - alpha) * cmd_radps,
            None => cmd_radps,
        }
    }
}

/// What the rotors' wrenches share in one step: the body's attitude
/// (`world_from_body`), its rotor axis in the world (the body's z), its
/// centre-of-mass velocity and the wind (world ENU, m/s), its body rate
/// (body FLU, rad/s).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyInAir {
    pub world_from_body: DQuat,
    pub axis_world: DVec3,
    pub vel_mps: DVec3,
    pub omega_body_radps: DVec3,
    pub wind_mps: DVec3,
}

impl BodyInAir {
    /// The body with attitude `world_from_body` moving at `vel_mps` and
    /// turning at `omega_body_radps` in the wind `wind_mps`.
    pub(crate) fn new(
        world_from_body: DQuat,
        vel_mps: DVec3,
        omega_body_radps: DVec3,
        wind_mps: DVec3,
    ) -> BodyInAir {
        BodyInAir {
            world_from_body,
            axis_world: world_from_body * DVec3::Z,
            vel_mps,
            omega_body_radps,
            wind_mps,
        }
    }
}

/// Force (world ENU, N) and torque about the centre of mass (body FLU, N m) of all rotors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct RotorWrench {
    /// Total force, world frame, N.
    pub force_world_n: DVec3,
    /// Total torque about the centre of mass, body frame, N m.
    pub torque_body_nm: DVec3,
}

/// The wrench of one rotor spinning at `speed_radps` on the body `body`.
pub(crate) fn rotor_wrench(
    rotor: &RotorSpec,
    speed_radps: f64,
    body: &BodyInAir,
    airframe: &IrisAirframe,
) -> RotorWrench {
    let world_from_body = body.world_from_body;
    let axis_world = body.axis_world;
    // Velocity of the rotor link (Gazebo uses the link's world velocity), minus the wind.
    let rotor_vel = body.vel_mps + world_from_body * body.omega_body_radps.cross(rotor.pos_body_m);
    let air_vel = rotor_vel - body.wind_mps;
    let v_axial = air_vel.dot(axis_world);
    let v_perp = air_vel - axis_world * v_axial;

    let force_n = airframe.motor_constant_n_per_radps2 * speed_radps * speed_radps.abs();
    let scale = if airframe.thrust_zero_axial_speed_mps > 0.0 {
        (1.0 - v_axial.abs() / airframe.thrust_zero_axial_speed_mps).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let thrust_body = DVec3::Z * (force_n * scale);

    // Rotor drag (Martin & Salaun 2010), applied at the rotor hub.
    let drag_world = v_perp * (-speed_radps.abs() * airframe.rotor_drag_coefficient);
    let drag_body = world_from_body.inverse() * drag_world;
    // Drag torque uses the unscaled force, as gazebo_motor_model does.
    let yaw_torque_body = DVec3::Z * (-rotor.spin.sign() * force_n * airframe.moment_constant_m);
    let rolling_world = v_perp * (-speed_radps.abs() * airframe.rolling_moment_coefficient);

    RotorWrench {
        force_world_n: axis_world * (force_n * scale) + drag_world,
        torque_body_nm: rotor.pos_body_m.cross(thrust_body + drag_body)
            + yaw_torque_body
            + world_from_body.inverse() * rolling_world,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_speed_rotors_carry_the_weight_without_net_torque() {
        let af = IrisAirframe::default();
        let w = (af.mass_kg * crate::GRAVITY_MPS2 / (4.0 * af.motor_constant_n_per_radps2)).sqrt();
        let mut total = RotorWrench::default();
        for rotor in &af.rotors {
            let r = rotor_wrench(
                rotor,
                w,
                &BodyInAir::new(DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO),
                &af,
            );
            total.force_world_n += r.force_world_n;
            total.torque_body_nm += r.torque_body_nm;
        }
        // 4 * 5.84e-6 * w^2 = 1.5 * 9.80665 = 14.71 N at w = 793.6 rad/s.
        assert!((w - 793.6).abs() < 0.1);
        assert!((total.force_world_n.z - 14.709975).abs() < 1e-6);
        assert!(total.torque_body_nm.length() < 1e-9);
    }

    #[test]
    fn axial_speed_scales_thrust_and_perpendicular_speed_drags() {
        let af = IrisAirframe::default();
        let rotor = RotorSpec {
            pos_body_m: DVec3::ZERO,
            spin: super::super::airframe::SpinDirection::Ccw,
        };
        // Climbing at 5 m/s: thrust scaled by 1 - 5/25 = 0.8.
        let r = rotor_wrench(
            &rotor,
            800.0,
            &BodyInAir::new(
                DQuat::IDENTITY,
                DVec3::new(0.0, 0.0, 5.0),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
            &af,
        );
        assert!((r.force_world_n.z - 5.84e-6 * 640000.0 * 0.8).abs() < 1e-9);
        // A 10 m/s wind towards -x on a still body drags it towards -x: 800 * 8.06428e-5 * 10 N.
        let r = rotor_wrench(
            &rotor,
            800.0,
            &BodyInAir::new(
                DQuat::IDENTITY,
                DVec3::ZERO,
                DVec3::ZERO,
                DVec3::new(-10.0, 0.0, 0.0),
            ),
            &af,
        );
        assert!((r.force_world_n.x + 800.0 * 8.06428e-5 * 10.0).abs() < 1e-9);
        // Thrust is not scaled by a purely perpendicular air speed.
        assert!((r.force_world_n.z - 5.84e-6 * 640000.0).abs() < 1e-9);
        // The CCW rotor's drag torque is clockwise: -0.06 * thrust.
        assert!((r.torque_body_nm.z + 0.06 * 5.84e-6 * 640000.0).abs() < 1e-9);
    }

    #[test]
    fn lag_uses_the_up_and_down_time_constants() {
        let af = IrisAirframe::default();
        let up = RotorLag::new(0.0125, &af).step(0.0, 1000.0);
        assert!((up - 1000.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9);
        let down = RotorLag::new(0.025, &af).step(1000.0, 0.0);
        assert!((down - 1000.0 * (-1.0f64).exp()).abs() < 1e-9);
    }
}
