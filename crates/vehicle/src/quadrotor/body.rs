//! 6-DOF rigid-body integration with quaternion attitude, and ground contact.

use crate::GRAVITY_MPS2;
use glam::{DQuat, DVec3};

/// Position, velocity and attitude of the body, with its last acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Body {
    /// Centre-of-mass position, m, ENU.
    pub pos_m: DVec3,
    /// Centre-of-mass velocity, m/s, ENU.
    pub vel_mps: DVec3,
    /// dv/dt over the last step, m/s^2, ENU.
    pub accel_mps2: DVec3,
    /// World-from-body attitude.
    pub world_from_body: DQuat,
    /// Body rate, rad/s, FLU.
    pub omega_body_radps: DVec3,
    /// True while the body rests on the ground (z = 0 and the applied forces do not lift it).
    pub resting: bool,
}

impl Body {
    /// A body at rest at `pos_m` with heading `yaw_rad`.
    pub(crate) fn at_rest(pos_m: DVec3, yaw_rad: f64) -> Self {
        let pos_m = DVec3::new(pos_m.x, pos_m.y, pos_m.z.max(0.0));
        Self {
            pos_m,
            vel_mps: DVec3::ZERO,
            accel_mps2: DVec3::ZERO,
            world_from_body: DQuat::from_rotation_z(yaw_rad),
            omega_body_radps: DVec3::ZERO,
            resting: pos_m.z <= 0.0,
        }
    }

    /// Advances the body by `dt_s` under the applied force `force_world_n` (ENU, without
    /// gravity) and torque `torque_body_nm` (FLU), with semi-implicit (symplectic) Euler:
    /// velocities first, then positions and attitude with the new velocities.
    ///
    /// Ground contact: the body never goes below z = 0. There, a downward velocity is
    /// zeroed; if the applied force does not exceed the weight, the body rests: its
    /// velocity and body rate are zeroed and its attitude is levelled (kept heading).
    pub(crate) fn integrate(
        &mut self,
        dt_s: f64,
        force_world_n: DVec3,
        torque_body_nm: DVec3,
        mass_kg: f64,
        inertia_kgm2: DVec3,
    ) {
        let old_vel = self.vel_mps;
        let accel = force_world_n / mass_kg - DVec3::Z * GRAVITY_MPS2;
        let mut vel = self.vel_mps + accel * dt_s;
        let mut pos = self.pos_m + vel * dt_s;

        let w = self.omega_body_radps;
        let gyroscopic = w.cross(inertia_kgm2 * w);
        let omega_dot = (torque_body_nm - gyroscopic) / inertia_kgm2;
        let mut omega = w + omega_dot * dt_s;
        let mut q = (self.world_from_body * DQuat::from_scaled_axis(omega * dt_s)).normalize();

        let mut resting = false;
        if pos.z <= 0.0 {
            pos.z = 0.0;
            if vel.z < 0.0 {
                vel.z = 0.0;
            }
            if force_world_n.z <= mass_kg * GRAVITY_MPS2 {
                resting = true;
                vel = DVec3::ZERO;
                omega = DVec3::ZERO;
                q = DQuat::from_rotation_z(crate::math::yaw_of(q));
            }
        }

        self.accel_mps2 = if dt_s > 0.0 {
            (vel - old_vel) / dt_s
        } else {
            DVec3::ZERO
        };
        self.pos_m = pos;
        self.vel_mps = vel;
        self.world_from_body = q;
        self.omega_body_radps = omega;
        self.resting = resting;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const INERTIA: DVec3 = DVec3::new(0.029125, 0.029125, 0.055225);

    #[test]
    fn resting_body_does_not_sink() {
        let mut b = Body::at_rest(DVec3::ZERO, 0.3);
        for _ in 0..1000 {
            b.integrate(0.002, DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, 1.5, INERTIA);
        }
        assert_eq!(b.pos_m, DVec3::ZERO);
        assert!(b.resting);
        assert!((crate::math::yaw_of(b.world_from_body) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn free_fall_follows_gravity() {
        let mut b = Body::at_rest(DVec3::new(0.0, 0.0, 100.0), 0.0);
        for _ in 0..500 {
            b.integrate(0.002, DVec3::ZERO, DVec3::ZERO, 1.5, INERTIA);
        }
        // After 1 s: v = -g, z = 100 - g t^2 / 2 (semi-implicit Euler adds g dt t / 2).
        assert!((b.vel_mps.z + GRAVITY_MPS2).abs() < 1e-9);
        let expected = 100.0 - 0.5 * GRAVITY_MPS2 * (1.0 + 0.002);
        assert!((b.pos_m.z - expected).abs() < 1e-9);
    }

    #[test]
    fn constant_torque_spins_up_at_torque_over_inertia() {
        let mut b = Body::at_rest(DVec3::new(0.0, 0.0, 10.0), 0.0);
        for _ in 0..50 {
            b.integrate(
                0.002,
                DVec3::new(0.0, 0.0, 1.5 * GRAVITY_MPS2),
                DVec3::new(0.0, 0.0, 0.055225),
                1.5,
                INERTIA,
            );
        }
        // omega_z = (tau / Izz) * t = 1 rad/s^2 * 0.1 s.
        assert!((b.omega_body_radps.z - 0.1).abs() < 1e-9);
        assert!(b.pos_m.z > 9.999);
    }
}
