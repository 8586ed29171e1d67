//! The point-mass model: limits, tracking, yaw and ground.

mod common;

use common::{fly, range, vel, Sample, DT_S};
use escapefield_vehicle::{
    PointMass, PointMassConfig, VehicleModel, VelocityCommand, POINT_MASS_VELOCITY_TIME_CONSTANT_S,
};
use glam::DVec3;

fn airborne(cfg: PointMassConfig) -> PointMass {
    PointMass::new(PointMassConfig {
        start_m: DVec3::new(0.0, 0.0, 30.0),
        ..cfg
    })
}

/// A fixed, varied command sequence: steps, reversals, diagonals, climbs, descents.
fn command_sequence() -> Vec<VelocityCommand> {
    let v = [
        (20.0, 0.0, 0.0),
        (-20.0, 0.0, 3.0),
        (0.0, 25.0, -1.5),
        (14.0, -14.0, 0.0),
        (-3.0, 1.0, 3.0),
        (0.0, 0.0, 0.0),
        (40.0, 40.0, -9.0),
    ];
    v.iter()
        .map(|&(x, y, z)| VelocityCommand {
            vel_mps: DVec3::new(x, y, z),
            yaw_rad: Some(x.atan2(1.0 + y.abs())),
        })
        .collect()
}

#[test]
fn acceleration_and_jerk_limits_are_never_exceeded() {
    for (max_accel, max_jerk) in [(5.0, 30.0), (2.0, 10.0), (9.0, 100.0)] {
        let cfg = PointMassConfig {
            max_accel_mps2: max_accel,
            max_jerk_mps3: max_jerk,
            ..PointMassConfig::default()
        };
        let mut pm = airborne(cfg);
        let mut log: Vec<Sample> = Vec::new();
        for cmd in command_sequence() {
            log.extend(fly(&mut pm, 4.0, cmd, DVec3::new(5.0, 0.0, 0.0)));
        }
        let (_, a_xy) = range(&log, |s| s.state.accel_mps2.truncate().length());
        let (_, a_z) = range(&log, |s| s.state.accel_mps2.z.abs());
        let jerk = log
            .windows(2)
            .map(|w| (w[1].state.accel_mps2 - w[0].state.accel_mps2).length() / DT_S)
            .fold(0.0, f64::max);
        // The state's acceleration is what moved the velocity.
        let dv_err = log
            .windows(2)
            .map(|w| {
                ((w[1].state.vel_mps - w[0].state.vel_mps) / DT_S - w[1].state.accel_mps2).length()
            })
            .fold(0.0, f64::max);
        println!(
            "limits {max_accel} m/s^2, {max_jerk} m/s^3: max |a_xy| {a_xy:.4}, |a_z| {a_z:.4}, jerk {jerk:.3}"
        );
        assert!(a_xy <= max_accel + 1e-9 && a_z <= max_accel + 1e-9);
        assert!(jerk <= max_jerk * (1.0 + 1e-9), "jerk {jerk}");
        assert!(dv_err < 1e-6);
        // The limits are reached, so the check means something.
        assert!(a_xy > 0.99 * max_accel && jerk > 0.99 * max_jerk);
    }
}

#[test]
fn a_10_mps_step_reaches_the_setpoint_without_overshoot() {
    let mut pm = airborne(PointMassConfig::default());
    let log = fly(&mut pm, 6.0, vel(10.0, 0.0, 0.0), DVec3::ZERO);
    let reach = log
        .iter()
        .find(|s| s.state.vel_mps.x >= 9.9)
        .map_or(f64::INFINITY, |s| s.t_s);
    let (_, v_max) = range(&log, |s| s.state.vel_mps.x);
    // Jerk ramp 5/30 = 0.17 s (0.42 m/s gained), then 5 m/s^2 until 1.5 m/s from the
    // setpoint (1.62 s more), then the 0.3 s time constant takes the remaining 1.5 m/s down
    // to 0.1 m/s in 0.3 ln 15 = 0.81 s: 9.9 m/s at about 2.6 s.
    println!(
        "point mass 10 m/s step: 9.9 m/s at {reach:.2} s, peak {v_max:.4} m/s, final {:.5}",
        pm.state().vel_mps.x
    );
    assert!(reach < 3.0 && reach > 2.0, "reach at {reach}");
    assert!(v_max <= 10.0 + 1e-6, "overshoot to {v_max}");
    assert!((pm.state().vel_mps.x - 10.0).abs() < 1e-3);
    assert_eq!(POINT_MASS_VELOCITY_TIME_CONSTANT_S, 0.3);
}

#[test]
fn speed_limits_clamp_the_setpoint() {
    let mut pm = airborne(PointMassConfig::default());
    fly(&mut pm, 12.0, vel(30.0, 40.0, 9.0), DVec3::ZERO);
    let v = pm.state().vel_mps;
    assert!((v.truncate().length() - 25.0).abs() < 1e-3, "{v:?}");
    assert!((v.z - 3.0).abs() < 1e-3);
    fly(&mut pm, 6.0, vel(0.0, 0.0, -9.0), DVec3::ZERO);
    assert!((pm.state().vel_mps.z + 1.5).abs() < 1e-3);
}

#[test]
fn yaw_turns_at_the_rate_limit_the_short_way_and_holds_on_none() {
    let cfg = PointMassConfig {
        start_yaw_rad: 3.0,
        yaw_rate_radps: 1.0,
        ..PointMassConfig::default()
    };
    let mut pm = airborne(cfg);
    let cmd = VelocityCommand {
        vel_mps: DVec3::ZERO,
        yaw_rad: Some(-3.0),
    };
    // 3.0 -> -3.0 the short way is 2 pi - 6 = 0.283 rad at 1 rad/s: 0.283 s.
    let log = fly(&mut pm, 1.0, cmd, DVec3::ZERO);
    let (_, rate) = range(&log, |s| s.state.omega_body_radps.z.abs());
    let t_reach = log
        .iter()
        .find(|s| (s.yaw_rad + 3.0).abs() < 1e-9)
        .map_or(f64::INFINITY, |s| s.t_s);
    println!("point mass yaw: reached at {t_reach:.3} s, rate <= {rate:.3} rad/s");
    assert!(log.iter().all(|s| s.yaw_rad.abs() > 2.99));
    assert!(rate <= 1.0 + 1e-9);
    assert!((t_reach - 0.2832).abs() < 0.003);
    let held = fly(&mut pm, 2.0, vel(5.0, 0.0, 0.0), DVec3::ZERO);
    assert!(held.iter().all(|s| (s.yaw_rad + 3.0).abs() < 1e-9));
    assert_eq!(pm.tilt_rad(), 0.0);
}

#[test]
fn point_mass_sits_on_the_ground_and_ignores_wind() {
    let mut pm = PointMass::new(PointMassConfig::default());
    let log = fly(
        &mut pm,
        3.0,
        vel(0.0, 0.0, -1.5),
        DVec3::new(10.0, 0.0, 0.0),
    );
    assert!(log.iter().all(|s| s.state.pos_m == DVec3::ZERO));
    // Wind is ignored: the same flight with and without wind.
    let run = |wind: DVec3| {
        let mut pm = airborne(PointMassConfig::default());
        let mut log = Vec::new();
        for cmd in command_sequence() {
            log.extend(fly(&mut pm, 1.0, cmd, wind).into_iter().map(|s| s.state));
        }
        log
    };
    assert_eq!(run(DVec3::ZERO), run(DVec3::new(7.0, -3.0, 1.0)));
}
