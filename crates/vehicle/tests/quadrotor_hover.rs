//! The quadrotor on the ground, taking off and hovering.

mod common;

use common::{fly, quad_hovering_after_takeoff, range, vel, DT_S};
use escapefield_vehicle::{Quadrotor, QuadrotorConfig, VehicleModel, VelocityCommand};
use glam::DVec3;

#[test]
fn landed_quadrotor_sits_on_the_ground_without_sinking() {
    let mut quad = Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(3.0, -2.0, 0.0),
        start_yaw_rad: 0.7,
        ..QuadrotorConfig::default()
    });
    // Zero command, then a descent command, then a horizontal one: it stays put.
    let mut log = fly(&mut quad, 5.0, vel(0.0, 0.0, 0.0), DVec3::ZERO);
    log.extend(fly(&mut quad, 5.0, vel(0.0, 0.0, -1.5), DVec3::ZERO));
    log.extend(fly(
        &mut quad,
        5.0,
        vel(5.0, 0.0, 0.0),
        DVec3::new(3.0, 0.0, 0.0),
    ));
    for s in &log {
        assert_eq!(s.state.pos_m, DVec3::new(3.0, -2.0, 0.0));
        assert_eq!(s.state.vel_mps, DVec3::ZERO);
        assert!(s.tilt_rad < 1e-12);
        assert!((s.yaw_rad - 0.7).abs() < 1e-12);
    }
    assert!(quad.on_ground());
}

#[test]
fn take_off_climbs_at_the_climb_speed_limit() {
    let mut quad = Quadrotor::new(QuadrotorConfig::default());
    let log = fly(&mut quad, 6.0, vel(0.0, 0.0, 5.0), DVec3::ZERO);
    // 5 m/s asked, MPC_Z_VEL_MAX_UP = 3 m/s given: after 2 s the climb rate is 3 m/s.
    let (lo, hi) = range(&log[1000..], |s| s.state.vel_mps.z);
    println!(
        "climb rate 2..6 s: [{lo:.3}, {hi:.3}] m/s, z at 6 s {:.2} m",
        quad.state().pos_m.z
    );
    assert!(lo > 2.95 && hi < 3.05, "climb rate [{lo}, {hi}]");
    assert!(!quad.on_ground());
    // Lift-off is quick: above 0.5 m within 1 s.
    assert!(
        log[499].state.pos_m.z > 0.5,
        "z at 1 s {}",
        log[499].state.pos_m.z
    );
}

#[test]
fn hover_after_take_off_holds_altitude_within_0_1_m_for_20_s() {
    // Climb at 3 m/s to 10 m, command zero velocity, let the climb stop (5 s), then hold.
    let mut quad = quad_hovering_after_takeoff(5.0);
    let z0 = quad.state().pos_m.z;
    let log = fly(&mut quad, 20.0, vel(0.0, 0.0, 0.0), DVec3::ZERO);
    let (lo, hi) = range(&log, |s| s.state.pos_m.z - z0);
    let (h_lo, h_hi) = range(&log, |s| s.state.vel_mps.truncate().length());
    println!("hover from z0 = {z0:.3} m: dz in [{lo:.4}, {hi:.4}] m over 20 s, horizontal speed <= {h_hi:.2e}");
    // The stop from 3 m/s carries it about 0.9 m past 10 m.
    assert!((10.0..11.2).contains(&z0), "z0 = {z0}");
    assert!(lo > -0.1 && hi < 0.1, "altitude band [{lo}, {hi}]");
    assert!(h_lo >= 0.0 && h_hi < 0.01);
}

#[test]
fn hover_in_a_steady_wind_holds_ground_velocity_and_leans_into_the_wind() {
    let mut quad = Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(0.0, 0.0, 20.0),
        ..QuadrotorConfig::default()
    });
    let wind = DVec3::new(8.0, 0.0, 0.0);
    fly(&mut quad, 15.0, vel(0.0, 0.0, 0.0), wind);
    let log = fly(&mut quad, 5.0, vel(0.0, 0.0, 0.0), wind);
    let (_, speed) = range(&log, |s| s.state.vel_mps.length());
    let body_z = quad.state().world_from_body * DVec3::Z;
    println!(
        "8 m/s east wind: ground speed <= {speed:.3} m/s, tilt {:.2} deg towards x = {:.3}",
        quad.tilt_rad().to_degrees(),
        body_z.x
    );
    assert!(speed < 0.05, "drifts at {speed} m/s");
    // Rotor drag pushes it east; it holds by tilting west (body z towards -x).
    assert!(body_z.x < -0.05, "body z {body_z:?}");
}

#[test]
fn the_same_inputs_give_the_same_flight() {
    let run = || {
        let mut quad = Quadrotor::new(QuadrotorConfig::default());
        let mut log = fly(&mut quad, 4.0, vel(0.0, 0.0, 3.0), DVec3::ZERO);
        log.extend(fly(
            &mut quad,
            4.0,
            VelocityCommand {
                vel_mps: DVec3::new(6.0, -3.0, 0.5),
                yaw_rad: Some(2.0),
            },
            DVec3::new(1.0, 2.0, 0.0),
        ));
        log.iter().map(|s| s.state).collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_long_step_is_split_into_2_ms_substeps() {
    let cmd = VelocityCommand {
        vel_mps: DVec3::new(4.0, 1.0, 2.0),
        yaw_rad: Some(-1.0),
    };
    let mut fine = Quadrotor::new(QuadrotorConfig::default());
    let mut coarse = Quadrotor::new(QuadrotorConfig::default());
    for _ in 0..400 {
        for _ in 0..5 {
            fine.step(DT_S, &cmd, DVec3::ZERO);
        }
        coarse.step(5.0 * DT_S, &cmd, DVec3::ZERO);
    }
    let (a, b) = (fine.state(), coarse.state());
    assert!(
        (a.pos_m - b.pos_m).length() < 1e-9,
        "{:?} vs {:?}",
        a.pos_m,
        b.pos_m
    );
    assert!((a.vel_mps - b.vel_mps).length() < 1e-9);
}

#[test]
fn non_finite_inputs_never_produce_nan() {
    let mut quad = Quadrotor::new(QuadrotorConfig::default());
    fly(&mut quad, 3.0, vel(0.0, 0.0, 3.0), DVec3::ZERO);
    let bad = VelocityCommand {
        vel_mps: DVec3::new(f64::NAN, f64::INFINITY, 1.0),
        yaw_rad: Some(f64::NAN),
    };
    for _ in 0..1000 {
        quad.step(DT_S, &bad, DVec3::new(f64::NAN, 0.0, 0.0));
        quad.step(f64::NAN, &bad, DVec3::ZERO);
        quad.step(-1.0, &bad, DVec3::ZERO);
    }
    let s = quad.state();
    assert!(s.pos_m.is_finite() && s.vel_mps.is_finite() && s.accel_mps2.is_finite());
    assert!(s.world_from_body.is_finite() && s.omega_body_radps.is_finite());
    assert!(quad.tilt_rad().is_finite() && quad.yaw_rad().is_finite());
    // The NaN horizontal components count as zero: it just climbs at 1 m/s.
    assert!((s.vel_mps.z - 1.0).abs() < 0.05 && s.vel_mps.truncate().length() < 0.05);
}
