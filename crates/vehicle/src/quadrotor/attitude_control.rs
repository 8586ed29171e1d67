//! PX4 `AttitudeControl::update`: quaternion attitude P control with the thrust axis
//! (roll/pitch) aligned first and yaw weighted by MC_YAW_WEIGHT, rates limited.

use super::gains::Px4Gains;
use glam::{DQuat, DVec3};

/// Body-rate setpoint (rad/s, FLU) that turns `world_from_body` towards `setpoint`, with
/// the yaw-rate feedforward `yawspeed_ff_radps` (about world z, rad/s) added before the
/// rate limits, as PX4 does with `yawspeed_setpoint`.
pub(crate) fn rate_setpoint(
    world_from_body: DQuat,
    setpoint: DQuat,
    yawspeed_ff_radps: f64,
    gains: &Px4Gains,
) -> DVec3 {
    let q = world_from_body.normalize();
    let qd = setpoint.normalize();
    let yaw_w = gains.mc_yaw_weight.clamp(0.0, 1.0);

    // Reduced attitude: the shortest rotation taking the current thrust axis to the desired.
    let e_z = q * DVec3::Z;
    let e_z_d = qd * DVec3::Z;
    let arc = DQuat::from_rotation_arc(e_z, e_z_d);
    let qd_red = if arc.x.abs() > 1.0 - 1e-5 || arc.y.abs() > 1.0 - 1e-5 {
        // Thrust axes opposite: the reduced attitude is ill-defined, use the full one.
        qd
    } else {
        arc * q
    };

    // Mix the full and reduced attitude with the yaw weight.
    let mut q_mix = qd_red.inverse() * qd;
    if q_mix.w < 0.0 {
        q_mix = -q_mix;
    }
    let w = q_mix.w.clamp(-1.0, 1.0);
    let z = q_mix.z.clamp(-1.0, 1.0);
    let yaw_part = DQuat::from_xyzw(0.0, 0.0, (yaw_w * z.asin()).sin(), (yaw_w * w.acos()).cos());
    let qd_mixed = (qd_red * yaw_part.normalize()).normalize();

    // Attitude error (rotation from q to qd) in the body frame, small-angle form.
    let mut qe = q.inverse() * qd_mixed;
    if qe.w < 0.0 {
        qe = -qe;
    }
    let eq = 2.0 * qe.xyz();
    // PX4 divides the yaw gain by the yaw weight to compensate for the weighting.
    let yaw_p = if yaw_w > 1e-4 {
        gains.mc_yaw_p / yaw_w
    } else {
        gains.mc_yaw_p
    };
    let rate = eq * DVec3::new(gains.mc_roll_p, gains.mc_pitch_p, yaw_p)
        + (q.inverse() * DVec3::Z) * yawspeed_ff_radps;
    let lim = DVec3::new(
        gains.mc_rollrate_max_radps,
        gains.mc_pitchrate_max_radps,
        gains.mc_yawrate_max_radps,
    );
    rate.clamp(-lim, lim)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_roll_error_gives_roll_p_times_error() {
        let g = Px4Gains::default();
        let q = DQuat::IDENTITY;
        let qd = DQuat::from_rotation_x(0.05);
        let r = rate_setpoint(q, qd, 0.0, &g);
        // 2 sin(0.025) * 6.5 = 0.32497 rad/s about body x.
        assert!((r.x - 2.0 * 0.025f64.sin() * 6.5).abs() < 1e-9);
        assert!(r.y.abs() < 1e-12 && r.z.abs() < 1e-12);
    }

    #[test]
    fn yaw_error_is_rate_limited() {
        let g = Px4Gains::default();
        let r = rate_setpoint(DQuat::IDENTITY, DQuat::from_rotation_z(2.5), 0.0, &g);
        assert!((r.z - g.mc_yawrate_max_radps).abs() < 1e-12);
        // Small yaw error: rate = MC_YAW_P * error (the weight is compensated).
        let r = rate_setpoint(DQuat::IDENTITY, DQuat::from_rotation_z(0.02), 0.0, &g);
        assert!((r.z / 0.02 - 2.8).abs() < 0.01, "{}", r.z / 0.02);
    }

    #[test]
    fn yaw_feedforward_is_about_world_z() {
        let g = Px4Gains::default();
        // Rolled 0.5 rad about x: the feedforward is world z expressed in the body, q^-1 * Z.
        let q = DQuat::from_rotation_x(0.5);
        let r = rate_setpoint(q, q, 1.0, &g);
        let expected = q.inverse() * DVec3::Z;
        assert!((r - expected).length() < 1e-12);
    }
}
