//! The documented example and the defaults.

use std::path::Path;

use escapefield_scenario::*;
use glam::{DVec2, DVec3};

mod common;

#[test]
fn interfaces_example_parses_to_the_documented_values() {
    let example = common::interfaces_example();
    let s = parse_str(&example, "example.toml").unwrap();
    assert_eq!(s.name, "paper-exp1");
    assert_eq!(s.description, "");
    assert_eq!(s.duration_s, 60.0);
    assert_eq!(s.seed, 1);
    assert_eq!(s.world.origin_lat_lon_alt, [47.397742, 8.545594, 488.0]);

    let d = &s.drone;
    assert_eq!(d.start, DVec3::ZERO);
    assert_eq!(d.dynamics, Dynamics::Quadrotor);
    assert_eq!(
        (
            d.radius_m,
            d.min_altitude_m,
            d.max_altitude_m,
            d.clearance_m
        ),
        (0.3, 10.0, 120.0, 1.0)
    );
    assert_eq!(
        (
            d.sideways_speed_mps,
            d.max_speed_mps,
            d.climb_speed_mps,
            d.descent_speed_mps
        ),
        (5.0, 25.0, 3.0, 1.5)
    );
    assert_eq!(
        (d.max_accel_mps2, d.max_tilt_deg, d.control_rate_hz),
        (5.0, 45.0, 20.0)
    );

    let f = &s.follow;
    assert_eq!(f.offset_m, DVec3::new(0.0, 0.0, 10.0));
    assert_eq!(
        (
            f.report_period_s,
            f.report_latency_s,
            f.report_loss,
            f.report_noise_m
        ),
        (0.3, 0.0, 0.0, 0.0)
    );
    assert!(f.climb_first);
    assert_eq!(f.yaw, YawCfg::FaceGme);

    let n = &s.sensor;
    assert_eq!(n.kind, SensorKind::Lidar);
    assert_eq!(
        (n.range_m, n.rate_hz, n.azimuth_fov_deg, n.azimuth_step_deg),
        (40.0, 10.0, 360.0, 1.0)
    );
    assert_eq!(n.elevation_deg, [-45.0, 45.0]);
    assert_eq!(
        (n.elevation_step_deg, n.noise_std_m, n.dropout),
        (3.0, 0.0, 0.0)
    );

    assert_eq!(s.wind.mean_mps, DVec3::ZERO);
    assert_eq!(s.wind.gust_std_mps, 0.0);

    let g = &s.gme;
    assert_eq!(g.start, DVec2::new(5.0, 0.0));
    assert_eq!(g.path, vec![DVec2::new(5.0, 0.0), DVec2::new(800.0, 0.0)]);
    assert_eq!(g.speed, GmeSpeed::Constant(10.0));
    assert_eq!((g.max_accel_mps2, g.turn_radius_m), (3.0, 0.0));

    assert_eq!(s.obstacles.len(), 3);
    assert_eq!(
        s.obstacles[0].shape,
        ShapeCfg::Cylinder {
            center: DVec3::new(60.0, 11.5, 7.5),
            radius_m: 10.0,
            length_m: 15.0,
            axis: DVec3::Z
        }
    );
    assert_eq!(s.obstacles[0].motion, MotionCfg::Still);
    assert_eq!(
        s.obstacles[1].shape,
        ShapeCfg::Box {
            center: DVec3::new(137.5, 3.0, 7.5),
            size_m: DVec3::new(25.0, 14.0, 15.0),
            yaw_deg: 0.0
        }
    );
    assert_eq!(
        s.obstacles[2].shape,
        ShapeCfg::Sphere {
            center: DVec3::new(150.0, 0.0, 10.0),
            radius_m: 0.5
        }
    );
    assert_eq!(
        s.obstacles[2].motion,
        MotionCfg::Velocity(DVec3::new(-3.0, 0.0, 0.0))
    );
    // each obstacle carries the line of its `[[obstacle]]` header in the example
    let headers: Vec<usize> = example
        .lines()
        .enumerate()
        .filter(|(_, l)| l.trim() == "[[obstacle]]")
        .map(|(k, _)| k + 1)
        .collect();
    assert_eq!(headers.len(), 3, "three obstacle headers in the example");
    let lines: Vec<usize> = s.obstacles.iter().map(|o| o.line).collect();
    assert_eq!(lines, headers);
    assert!(s.planner.is_empty());
}

#[test]
fn minimal_file_gets_every_default() {
    let s = parse_str(
        "name = \"min\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n",
        "min.toml",
    )
    .unwrap();
    assert_eq!(s.name, "min");
    assert_eq!(s.description, "");
    assert_eq!(s.duration_s, 60.0);
    assert_eq!(s.seed, 1);
    assert_eq!(s.world, WorldCfg::default());
    assert_eq!(s.drone, DroneCfg::default());
    assert_eq!(s.follow, FollowCfg::default());
    assert_eq!(s.sensor, SensorCfg::default());
    assert_eq!(s.wind, WindCfg::default());
    assert_eq!(s.gme, GmeCfg::default());
    assert!(s.obstacles.is_empty());
    assert!(s.planner.is_empty());
    // and the defaults are the documented numbers
    assert_eq!(DroneCfg::default().min_altitude_m, 10.0);
    assert_eq!(FollowCfg::default().report_period_s, 0.3);
    assert_eq!(SensorCfg::default().elevation_step_deg, 3.0);
    assert_eq!(GmeCfg::default().max_accel_mps2, 3.0);
}

#[test]
fn the_example_file_equals_the_minimal_file_plus_its_obstacles() {
    let example_text = common::interfaces_example();
    let example = parse_str(&example_text, "example.toml").unwrap();
    let minimal = parse_str(
        "name = \"paper-exp1\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n",
        "m.toml",
    )
    .unwrap();
    assert_eq!(
        Scenario {
            obstacles: vec![],
            ..example
        },
        minimal
    );
}

#[test]
fn gme_start_defaults_to_the_first_path_point() {
    let s = parse_str(
        "name = \"g\"\n[gme]\npath = [[-3.0, 2.0], [100.0, 2.0]]\n",
        "g.toml",
    )
    .unwrap();
    assert_eq!(s.gme.start, DVec2::new(-3.0, 2.0));
}

#[test]
fn planner_table_is_kept_as_written() {
    let text = "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n\
                [planner.escape]\nc9_per_m = 0.5\n[planner.escape.repulsion]\n[planner.apf]\n";
    let s = parse_str(text, "p.toml").unwrap();
    let escape = &s.planner["escape"];
    assert_eq!(escape["c9_per_m"], toml::Value::Float(0.5));
    assert!(escape["repulsion"].as_table().is_some_and(|t| t.is_empty()));
    assert!(s.planner["apf"].is_empty());
    assert_eq!(s.planner.len(), 2);
}

#[test]
fn planner_table_of_an_unknown_planner_is_refused_at_its_line() {
    let text =
        "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n[planner.nosuch]\nk = 1.0\n";
    let e = parse_str(text, "p.toml").unwrap_err();
    assert_eq!((e.line, e.key.as_str()), (4, "planner.nosuch"), "{e}");
    assert!(e.message.contains("unknown planner"), "{e}");
}

#[test]
fn planner_table_with_an_unknown_key_is_refused_at_its_line() {
    let text = "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n[planner.escape]\nc9_per_m = 0.5\nbogus_gain = 1.0\n";
    let e = parse_str(text, "p.toml").unwrap_err();
    assert_eq!(
        (e.line, e.key.as_str()),
        (6, "planner.escape.bogus_gain"),
        "{e}"
    );
}

#[test]
fn planner_constant_out_of_its_range_is_refused_at_its_line() {
    let text = "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n[planner.escape]\nc9_per_m = 0.5\nk7_mps = -5.0\n";
    let e = parse_str(text, "p.toml").unwrap_err();
    assert_eq!(
        (e.line, e.key.as_str()),
        (6, "planner.escape.k7_mps"),
        "{e}"
    );
    assert!(e.message.contains("must be within 0 to 100, got -5"), "{e}");
    // A distance that must be above 0, in another planner's table.
    let text =
        "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n[planner.apf]\nrho0_m = 0.0\n";
    let e = parse_str(text, "p.toml").unwrap_err();
    assert_eq!((e.line, e.key.as_str()), (5, "planner.apf.rho0_m"), "{e}");
    assert!(e.message.contains("must be above 0"), "{e}");
    // A nested table's constant names its table and itself.
    let text = "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n[planner.dapf.repulsion]\nk4_mps = 1e9\n";
    let e = parse_str(text, "p.toml").unwrap_err();
    assert!(e.key.starts_with("planner.dapf"), "{e}");
    assert!(e.message.contains("`repulsion`: `k4_mps`"), "{e}");
}

#[test]
fn every_planners_default_constants_are_within_their_ranges() {
    use escapefield_onboard::planner::PlannerKind;
    let text = "name = \"p\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n";
    let s = parse_str(text, "p.toml").unwrap();
    for kind in PlannerKind::ALL {
        assert!(s.onboard().planner_for(*kind).is_ok(), "{}", kind.name());
    }
}

#[test]
fn integers_are_accepted_for_numbers_and_seeds_span_u64() {
    let text = "name = \"i\"\nduration_s = 30\nseed = 18446744073709551615\n\
                [drone]\nradius_m = 1\n[gme]\npath = [[5, 0], [800, 0]]\n";
    let s = parse_str(text, "i.toml").unwrap();
    assert_eq!(s.duration_s, 30.0);
    assert_eq!(s.seed, u64::MAX);
    assert_eq!(s.drone.radius_m, 1.0);
    assert_eq!(s.gme.path[1], DVec2::new(800.0, 0.0));
}

#[test]
fn speed_profile_overrides_speed_and_axis_is_normalised() {
    let text = "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\nspeed_mps = 7.0\n\
                speed_profile = [[0.0, 5.0], [30.0, 20.0]]\n\
                [[obstacle]]\nshape = \"cylinder\"\ncenter = [250.0, 0.0, 10.0]\nradius_m = 5.0\n\
                length_m = 24.0\naxis = [0.0, 2.0, 0.0]\n\
                [[obstacle]]\nshape = \"sphere\"\ncenter = [100.0, 0.0, 10.0]\nradius_m = 0.5\n\
                path = [[100.0, 0.0, 10.0], [100.0, 50.0, 10.0]]\n";
    let s = parse_str(text, "x.toml").unwrap();
    assert_eq!(
        s.gme.speed,
        GmeSpeed::Profile(vec![(0.0, 5.0), (30.0, 20.0)])
    );
    match s.obstacles[0].shape {
        ShapeCfg::Cylinder { axis, .. } => assert_eq!(axis, DVec3::Y),
        ref other => panic!("not a cylinder: {other:?}"),
    }
    assert_eq!(
        s.obstacles[1].motion,
        MotionCfg::Path {
            points: vec![DVec3::new(100.0, 0.0, 10.0), DVec3::new(100.0, 50.0, 10.0)],
            speed_mps: DEFAULT_OBSTACLE_SPEED_MPS
        }
    );
}

#[test]
fn load_reads_a_file_and_names_it_in_errors() {
    let dir =
        std::env::temp_dir().join(format!("escapefield-scenario-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.toml");
    let text = "name = \"g\"\n[gme]\npath = [[5.0, 0.0], [80.0, 0.0]]\n";
    std::fs::write(&good, text).unwrap();
    assert_eq!(load(&good).unwrap(), parse_str(text, "x").unwrap());

    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"b\"\n[gme]\npath = [[5.0, 0.0]]\n").unwrap();
    let e = load(&bad).unwrap_err();
    assert_eq!(e.file, bad.display().to_string());
    assert!(
        e.to_string()
            .starts_with(&format!("{}:3:1: key `gme.path`", bad.display())),
        "{e}"
    );

    let missing = load(Path::new("/nonexistent/escapefield.toml")).unwrap_err();
    assert_eq!(missing.file, "/nonexistent/escapefield.toml");
    assert!(missing.message.contains("cannot read"), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
}
