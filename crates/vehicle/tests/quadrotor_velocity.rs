//! The quadrotor's velocity tracking, tilt limit and yaw.

mod common;

use common::{fly, quad_hovering_after_takeoff, range, vel, Sample};
use escapefield_vehicle::{Quadrotor, QuadrotorConfig, VehicleModel, VelocityCommand};
use glam::DVec3;
use std::f64::consts::PI;

/// Time after which `f` stays within `band` of `target` (0 if always), s.
fn settling_time(log: &[Sample], target: f64, band: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    log.iter()
        .filter(|s| (f(s) - target).abs() > band)
        .map(|s| s.t_s)
        .fold(0.0, f64::max)
}

#[test]
fn a_0_to_10_mps_step_settles_within_3_s_without_overshoot_or_altitude_loss() {
    let mut quad = quad_hovering_after_takeoff(5.0);
    let z0 = quad.state().pos_m.z;
    let log = fly(&mut quad, 10.0, vel(10.0, 0.0, 0.0), DVec3::ZERO);
    let settle = settling_time(&log, 10.0, 0.5, |s| s.state.vel_mps.x);
    let (_, v_max) = range(&log, |s| s.state.vel_mps.x);
    let overshoot_pct = (v_max - 10.0) / 10.0 * 100.0;
    let (dz_lo, dz_hi) = range(&log, |s| s.state.pos_m.z - z0);
    let (_, v_side) = range(&log, |s| s.state.vel_mps.y.abs());
    let t90 = log
        .iter()
        .find(|s| s.state.vel_mps.x >= 9.0)
        .map_or(f64::NAN, |s| s.t_s);
    println!(
        "10 m/s step: 90 % at {t90:.2} s, within 5 % from {settle:.2} s, overshoot {overshoot_pct:.2} %, \
         dz in [{dz_lo:.3}, {dz_hi:.3}] m, |vy| <= {v_side:.3}"
    );
    assert!(settle <= 3.0, "settles at {settle} s");
    assert!(overshoot_pct < 15.0, "overshoot {overshoot_pct} %");
    assert!(dz_lo > -0.5 && dz_hi < 0.5, "altitude [{dz_lo}, {dz_hi}]");
    assert!(v_side < 0.05);
}

#[test]
fn level_flight_at_20_mps_is_reached_and_held_for_20_s_within_1_m_of_altitude() {
    let mut quad = quad_hovering_after_takeoff(5.0);
    let z0 = quad.state().pos_m.z;
    let reach = fly(&mut quad, 10.0, vel(20.0, 0.0, 0.0), DVec3::ZERO);
    let t_reach = reach
        .iter()
        .find(|s| (s.state.vel_mps.x - 20.0).abs() < 0.5)
        .map_or(f64::INFINITY, |s| s.t_s);
    let hold = fly(&mut quad, 20.0, vel(20.0, 0.0, 0.0), DVec3::ZERO);
    let (v_lo, v_hi) = range(&hold, |s| s.state.vel_mps.x);
    let all: Vec<Sample> = reach.iter().chain(&hold).copied().collect();
    let (dz_lo, dz_hi) = range(&all, |s| s.state.pos_m.z - z0);
    let (_, tilt_max) = range(&hold, |s| s.tilt_rad);
    println!(
        "20 m/s: within 0.5 m/s at {t_reach:.2} s; held {v_lo:.3}..{v_hi:.3} m/s for 20 s; \
         dz in [{dz_lo:.3}, {dz_hi:.3}] m; cruise tilt {:.1} deg; rotors {:?} rad/s",
        tilt_max.to_degrees(),
        quad.rotor_speeds_radps().map(|w| w.round())
    );
    assert!(t_reach < 10.0);
    assert!(v_lo > 19.5 && v_hi < 20.5, "speed [{v_lo}, {v_hi}]");
    assert!(dz_lo > -1.0 && dz_hi < 1.0, "altitude [{dz_lo}, {dz_hi}]");
}

/// Flies 20 m/s reversals along x, mixed with climbs, descents, side-steps and yaw
/// swings, in `wind_mps`; returns the largest tilt (rad) and the lowest altitude (m).
fn aggressive_flight(max_tilt_rad: f64, wind_mps: DVec3) -> (f64, f64) {
    let mut quad = Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(0.0, 0.0, 40.0),
        max_tilt_rad,
        ..QuadrotorConfig::default()
    });
    let mut max_tilt: f64 = 0.0;
    let mut z_min = f64::INFINITY;
    for k in 0..12 {
        let vx = if k % 2 == 0 { 20.0 } else { -20.0 };
        let vy = if k % 4 == 3 { 10.0 } else { 0.0 };
        let vz = [0.0, 0.0, 3.0, 0.0, -1.5, 0.0][k % 6];
        let yaw_rad = [None, Some(1.0), Some(-2.5)][k % 3];
        let cmd = VelocityCommand {
            vel_mps: DVec3::new(vx, vy, vz),
            yaw_rad,
        };
        for s in fly(&mut quad, 6.0, cmd, wind_mps) {
            max_tilt = max_tilt.max(s.tilt_rad);
            z_min = z_min.min(s.state.pos_m.z);
        }
    }
    (max_tilt, z_min)
}

#[test]
fn tilt_never_exceeds_the_limit_in_20_mps_reversals_climbs_and_yaw_swings() {
    for (limit_deg, wind) in [
        (45.0, DVec3::ZERO),
        (45.0, DVec3::new(-6.0, 0.0, 0.0)),
        (45.0, DVec3::new(0.0, 6.0, 0.0)),
        (35.0, DVec3::ZERO),
        (25.0, DVec3::new(4.0, 0.0, 0.0)),
    ] {
        let limit = f64::to_radians(limit_deg);
        let (max_tilt, z_min) = aggressive_flight(limit, wind);
        println!(
            "limit {limit_deg} deg, wind {wind:?}: max tilt {:.2} deg, lowest altitude {z_min:.1} m",
            max_tilt.to_degrees()
        );
        assert!(
            max_tilt <= limit,
            "tilt {} deg over {limit_deg}",
            max_tilt.to_degrees()
        );
        // The manoeuvres do drive it to the limit, so the check means something.
        assert!(max_tilt > limit - f64::to_radians(4.0));
        assert!(z_min > 5.0);
    }
}

#[test]
fn yaw_follows_the_commanded_yaw_at_most_at_200_deg_per_s() {
    let mut quad = quad_hovering_after_takeoff(3.0);
    let yaw0 = quad.yaw_rad();
    let target = yaw0 + 2.0;
    let log = fly(
        &mut quad,
        4.0,
        VelocityCommand {
            vel_mps: DVec3::ZERO,
            yaw_rad: Some(target),
        },
        DVec3::ZERO,
    );
    let settle = settling_time(&log, target, 0.02, |s| s.yaw_rad);
    let (_, rate_max) = range(&log, |s| s.state.omega_body_radps.z.abs());
    let (_, yaw_max) = range(&log, |s| s.yaw_rad);
    let (_, tilt) = range(&log, |s| s.tilt_rad);
    println!(
        "yaw step 2 rad: within 0.02 rad from {settle:.2} s, peak rate {:.1} deg/s, overshoot {:.2} deg, tilt <= {:.2} deg",
        rate_max.to_degrees(),
        (yaw_max - target).to_degrees(),
        tilt.to_degrees()
    );
    assert!(settle < 3.0, "settles at {settle} s");
    // 2 rad at MC_YAWRATE_MAX = 200 deg/s takes at least 0.57 s.
    assert!(settle > 2.0 / 200f64.to_radians());
    assert!(
        rate_max <= 200f64.to_radians() * 1.02,
        "rate {}",
        rate_max.to_degrees()
    );
    assert!(
        yaw_max - target < 3f64.to_radians(),
        "overshoot {}",
        yaw_max - target
    );
    assert!(tilt < 1f64.to_radians());
}

#[test]
fn yaw_takes_the_short_way_round_and_none_holds_the_heading() {
    let mut quad = Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(0.0, 0.0, 10.0),
        start_yaw_rad: 3.0,
        ..QuadrotorConfig::default()
    });
    let log = fly(
        &mut quad,
        3.0,
        VelocityCommand {
            vel_mps: DVec3::new(2.0, 0.0, 0.0),
            yaw_rad: Some(-3.0),
        },
        DVec3::ZERO,
    );
    // From 3.0 to -3.0 rad through pi (0.28 rad), never through 0.
    assert!(
        log.iter().all(|s| s.yaw_rad.abs() > 2.9),
        "went the long way"
    );
    assert!((quad.yaw_rad() + 3.0).abs() < 0.01);
    // While flying with yaw None, the heading is held. During the 7 m/s turn-around (tilt
    // up to 43 deg) the projected (Euler) heading moves a little, as tilting about an axis
    // diagonal to body x moves it by up to tilt^2 / 4 = 0.14 rad; in steady flight it is back.
    let yaw_hold = quad.yaw_rad();
    let held = fly(&mut quad, 5.0, vel(-5.0, 3.0, 0.0), DVec3::ZERO);
    let (lo, hi) = range(&held, |s| s.yaw_rad - yaw_hold);
    let (s_lo, s_hi) = range(&held[1500..], |s| s.yaw_rad - yaw_hold);
    println!(
        "yaw None: heading moved [{lo:.4}, {hi:.4}] rad in the turn-around, [{s_lo:.4}, {s_hi:.4}] in steady flight"
    );
    assert!(lo > -0.1 && hi < 0.1);
    assert!(s_lo > -0.01 && s_hi < 0.01);
    // The yaw is independent of the flight direction: the body x still points at -3 rad.
    let x = quad.state().world_from_body * DVec3::X;
    assert!((x.y.atan2(x.x) - yaw_hold).abs() < 0.01);
    assert!((yaw_hold + 3.0).abs() < 0.01 && (PI - 3.0) < 0.15);
}

#[test]
fn horizontal_speed_setpoints_are_clamped_to_max_speed() {
    let mut quad = Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(0.0, 0.0, 30.0),
        max_speed_mps: 8.0,
        descent_speed_mps: 1.0,
        ..QuadrotorConfig::default()
    });
    fly(&mut quad, 10.0, vel(30.0, 40.0, -5.0), DVec3::ZERO);
    let log = fly(&mut quad, 2.0, vel(30.0, 40.0, -5.0), DVec3::ZERO);
    let (lo, hi) = range(&log, |s| s.state.vel_mps.truncate().length());
    let (zlo, zhi) = range(&log, |s| s.state.vel_mps.z);
    println!("clamped: horizontal [{lo:.3}, {hi:.3}] m/s, vertical [{zlo:.3}, {zhi:.3}] m/s");
    assert!(lo > 7.9 && hi < 8.1);
    assert!(zlo > -1.05 && zhi < -0.95);
}
