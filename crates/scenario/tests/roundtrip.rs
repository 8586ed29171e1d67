//! `to_toml_string` writes files that read back to an equal scenario.

use escapefield_scenario::*;
use glam::{DVec2, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;

fn round_trip(s: &Scenario) -> Scenario {
    let text = to_toml_string(s);
    match parse_str(&text, "written.toml") {
        Ok(back) => back,
        Err(e) => panic!("written file refused: {e}\n{text}"),
    }
}

#[test]
fn the_example_round_trips() {
    let example = common::interfaces_example();
    let s = parse_str(&example, "example.toml").unwrap();
    assert_eq!(round_trip(&s), s);
}

#[test]
fn every_feature_round_trips() {
    let text = "name = \"all \\\"quoted\\\" ünïcode\"\ndescription = \"two\\nlines\"\nseed = 18446744073709551615\n\
                duration_s = 0.30000000000000004\n\
                [drone]\ndynamics = \"point-mass\"\nstart = [1e-9, -2.5, 3.0]\n\
                [follow]\nyaw = \"keep\"\nclimb_first = false\nreport_loss = 0.125\n\
                [sensor]\nkind = \"lidar2d\"\nelevation_deg = [-10.0, 12.5]\n\
                [wind]\nmean_mps = [1.0, 2.0, 0.0]\ngust_std_mps = 0.7\n\
                [gme]\npath = [[5.0, 0.0], [100.0, 0.0], [100.0, 100.0]]\n\
                speed_profile = [[0.0, 5.0], [30.0, 20.0]]\nturn_radius_m = 12.0\n\
                [[obstacle]]\nshape = \"cylinder\"\ncenter = [250.0, 0.0, 10.0]\nradius_m = 5.0\n\
                length_m = 24.0\naxis = [1.0, 1.0, 1.0]\n\
                [[obstacle]]\nshape = \"box\"\ncenter = [137.5, 3.0, 7.5]\nsize_m = [25.0, 15.0, 15.0]\nyaw_deg = 33.3\n\
                [[obstacle]]\nshape = \"sphere\"\ncenter = [100.0, 0.0, 10.0]\nradius_m = 0.5\n\
                path = [[100.0, 0.0, 10.0], [100.0, 50.0, 10.0], [0.0, 50.0, 20.0]]\nspeed_mps = 4.5\n\
                [planner.escape]\nc9_per_m = 0.3\nk7_mps = 4\n[planner.escape.repulsion]\nk5 = 2.5\n[planner.dapf]\n";
    let s = parse_str(text, "all.toml").unwrap();
    assert_eq!(s.seed, u64::MAX);
    assert_eq!(s.description, "two\nlines");
    let back = round_trip(&s);
    assert_eq!(back, s);
    assert_eq!(
        back.planner["escape"]["repulsion"]["k5"],
        toml::Value::Float(2.5)
    );
    assert_eq!(back.planner["escape"]["k7_mps"], toml::Value::Integer(4));
    assert!(back.planner["dapf"].is_empty());
}

fn any_f64(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    // awkward binary fractions, not just round numbers
    lo + (hi - lo) * rng.random::<f64>()
}

fn v3(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> DVec3 {
    DVec3::new(
        any_f64(rng, lo, hi),
        any_f64(rng, lo, hi),
        any_f64(rng, lo, hi),
    )
}

/// A random valid scenario: obstacles at x >= 50 m, away from the drone's start near the origin.
fn random_scenario(rng: &mut ChaCha8Rng) -> Scenario {
    let path: Vec<DVec2> = (0..rng.random_range(2..6))
        .map(|i| DVec2::new(5.0 + 100.0 * i as f64, any_f64(rng, -50.0, 50.0)))
        .collect();
    let speed = if rng.random_bool(0.5) {
        GmeSpeed::Constant(any_f64(rng, 0.5, 40.0))
    } else {
        let mut t = any_f64(rng, 0.0, 5.0);
        GmeSpeed::Profile(
            (0..rng.random_range(1..5))
                .map(|_| {
                    t += any_f64(rng, 0.1, 20.0);
                    (t, any_f64(rng, 0.5, 40.0))
                })
                .collect(),
        )
    };
    let obstacles = (0..rng.random_range(0..5))
        .map(|_| {
            let center = v3(rng, 50.0, 500.0);
            let shape = match rng.random_range(0..3) {
                0 => ShapeCfg::Cylinder {
                    center,
                    radius_m: any_f64(rng, 0.1, 10.0),
                    length_m: any_f64(rng, 0.1, 20.0),
                    axis: v3(rng, -1.0, 1.0).normalize(),
                },
                1 => ShapeCfg::Box {
                    center,
                    size_m: v3(rng, 0.1, 20.0),
                    yaw_deg: any_f64(rng, -180.0, 180.0),
                },
                _ => ShapeCfg::Sphere {
                    center,
                    radius_m: any_f64(rng, 0.1, 10.0),
                },
            };
            let motion = match rng.random_range(0..3) {
                0 => MotionCfg::Still,
                1 => MotionCfg::Velocity(v3(rng, -5.0, 5.0)),
                _ => MotionCfg::Path {
                    points: vec![center, v3(rng, 50.0, 500.0), v3(rng, 50.0, 500.0)],
                    speed_mps: any_f64(rng, 0.1, 10.0),
                },
            };
            ObstacleCfg {
                shape,
                motion,
                line: 0,
            }
        })
        .collect();
    let min_altitude_m = any_f64(rng, 0.0, 30.0);
    let mut s = Scenario {
        name: format!("gen-{}", rng.random::<u32>()),
        description: "generated".into(),
        duration_s: any_f64(rng, 1.0, 3600.0),
        seed: rng.random(),
        world: WorldCfg {
            origin_lat_lon_alt: [
                any_f64(rng, -90.0, 90.0),
                any_f64(rng, -180.0, 180.0),
                any_f64(rng, -100.0, 4000.0),
            ],
        },
        drone: DroneCfg {
            start: DVec3::new(
                any_f64(rng, -1.0, 1.0),
                any_f64(rng, -1.0, 1.0),
                any_f64(rng, 0.0, 1.0),
            ),
            dynamics: if rng.random_bool(0.5) {
                Dynamics::Quadrotor
            } else {
                Dynamics::PointMass
            },
            radius_m: any_f64(rng, 0.1, 1.0),
            min_altitude_m,
            max_altitude_m: min_altitude_m + any_f64(rng, 0.0, 100.0),
            clearance_m: any_f64(rng, 0.1, 3.0),
            sideways_speed_mps: any_f64(rng, 0.1, 10.0),
            max_speed_mps: any_f64(rng, 0.1, 30.0),
            climb_speed_mps: any_f64(rng, 0.1, 5.0),
            descent_speed_mps: any_f64(rng, 0.1, 5.0),
            max_accel_mps2: any_f64(rng, 0.1, 10.0),
            max_tilt_deg: any_f64(rng, 1.0, 89.0),
            control_rate_hz: any_f64(rng, 1.0, 100.0),
        },
        follow: FollowCfg {
            offset_m: v3(rng, -10.0, 10.0),
            report_period_s: any_f64(rng, 0.01, 2.0),
            report_latency_s: any_f64(rng, 0.0, 1.0),
            report_loss: any_f64(rng, 0.0, 1.0),
            report_noise_m: any_f64(rng, 0.0, 2.0),
            climb_first: rng.random_bool(0.5),
            yaw: if rng.random_bool(0.5) {
                YawCfg::FaceGme
            } else {
                YawCfg::Keep
            },
            ..FollowCfg::default()
        },
        sensor: SensorCfg {
            kind: [SensorKind::Lidar, SensorKind::Lidar2d, SensorKind::Oracle]
                [rng.random_range(0..3)],
            range_m: any_f64(rng, 1.0, 100.0),
            rate_hz: any_f64(rng, 1.0, 50.0),
            azimuth_fov_deg: any_f64(rng, 1.0, 360.0),
            azimuth_step_deg: any_f64(rng, 0.1, 5.0),
            elevation_deg: [any_f64(rng, -90.0, 0.0), any_f64(rng, 0.0, 90.0)],
            elevation_step_deg: any_f64(rng, 0.1, 10.0),
            noise_std_m: any_f64(rng, 0.0, 0.5),
            dropout: any_f64(rng, 0.0, 1.0),
            mount: [None, Some(SensorMount::Body), Some(SensorMount::Level)]
                [rng.random_range(0..3)],
            ..SensorCfg::default()
        },
        wind: WindCfg {
            mean_mps: v3(rng, -10.0, 10.0),
            gust_std_mps: any_f64(rng, 0.0, 3.0),
        },
        gme: GmeCfg {
            start: path[0],
            path,
            speed,
            max_accel_mps2: any_f64(rng, 0.1, 10.0),
            turn_radius_m: any_f64(rng, 0.0, 20.0),
        },
        obstacles,
        planner: Default::default(),
        shield: ShieldCfg::default(),
    };
    // From a stream of its own, so that the rest of the draws stay as they were.
    let mut r = ChaCha8Rng::seed_from_u64(s.seed);
    s.shield = ShieldCfg {
        enabled: r.random_bool(0.5),
        min_clearance_m: any_f64(&mut r, 0.0, 5.0),
        reaction_s: any_f64(&mut r, 0.0, 2.0),
        brake_fraction: any_f64(&mut r, 0.01, 1.0),
        autopilot_accel_mps2: any_f64(&mut r, 0.0, 10.0),
        sensor_range_m: r.random_bool(0.5).then(|| any_f64(&mut r, 1.0, 100.0)),
        scan_period_s: r.random_bool(0.5).then(|| any_f64(&mut r, 0.0, 1.0)),
        velocity_gain_per_s: any_f64(&mut r, 0.1, 10.0),
        range_speed: r.random_bool(0.5),
    };
    // The fault keys, from a third stream.
    let mut r = ChaCha8Rng::seed_from_u64(s.seed ^ 0xFA17);
    s.follow.report_latency_jitter_s = any_f64(&mut r, 0.0, 0.5);
    s.follow.outlier_fraction = any_f64(&mut r, 0.0, 0.1);
    s.follow.outlier_m = any_f64(&mut r, 0.0, 50.0);
    s.follow.report_outages_s = windows(&mut r);
    s.sensor.outages_s = windows(&mut r);
    s
}

#[test]
fn one_thousand_random_scenarios_round_trip_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..1000 {
        let s = random_scenario(&mut rng);
        assert_eq!(round_trip(&s), s);
    }
}

#[test]
fn written_obstacles_carry_their_new_lines() {
    let example = common::interfaces_example();
    let s = parse_str(&example, "example.toml").unwrap();
    let text = to_toml_string(&s);
    let back = parse_str(&text, "w.toml").unwrap();
    let lines: Vec<&str> = text.lines().collect();
    for o in &back.obstacles {
        assert_eq!(lines[o.line - 1], "[[obstacle]]");
    }
}

/// Zero to two fault windows `[t0, t1]`, s.
fn windows(rng: &mut ChaCha8Rng) -> Vec<[f64; 2]> {
    (0..rng.random_range(0..3))
        .map(|_| {
            let t0 = any_f64(rng, 0.0, 100.0);
            [t0, t0 + any_f64(rng, 0.1, 5.0)]
        })
        .collect()
}
