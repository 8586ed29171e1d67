//! The files of a run's output folder, and the terminal summary.

mod common;

use std::path::PathBuf;

use common::*;
use escapefield_eval::figure::{Camera, Marker, MarkerShape, PathFigure, PathSeries, Rgb, View};
use escapefield_eval::{compute_metrics, summary_text, write_run_outputs, write_trajectory_csv};
use glam::DVec3;

/// A fresh empty folder for one test.
fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("escapefield-eval-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Removes a test's folder unless `ESCAPEFIELD_KEEP_TEST_OUTPUT` is set (to look at the figures).
fn clean(dir: &std::path::Path) {
    if std::env::var_os("ESCAPEFIELD_KEEP_TEST_OUTPUT").is_none() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// The columns interfaces.md requires, in its order.
const SPEC_COLUMNS: &str = "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,cmd_vx_mps,cmd_vy_mps,\
cmd_vz_mps,fa_x,fa_y,fa_z,fr_x,fr_y,fr_z,fs_x,fs_y,fs_z,escape_case,escape_side,status,\
gme_x_m,gme_y_m,follow_x_m,follow_y_m,follow_z_m,clearance_m";

#[test]
fn trajectory_csv_starts_with_the_columns_of_the_spec_and_has_a_row_per_step() {
    let log = side_step_log();
    let dir = out_dir("csv");
    let path = dir.join("trajectory.csv");
    write_trajectory_csv(&log, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(SPEC_COLUMNS), "{header}");
    let ncol = header.split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), log.rows.len());
    assert!(!text.to_lowercase().contains("nan"));
    // row at t = 10 s (held 5 m to the right): forces fa = velocity, fr and fs empty
    let r: Vec<&str> = rows[200].split(',').collect();
    assert_eq!(r.len(), ncol);
    assert_eq!(r[0].parse::<f64>().unwrap(), 10.0);
    assert_eq!(r[2].parse::<f64>().unwrap(), -5.0);
    assert_eq!(r[10].parse::<f64>().unwrap(), 10.0); // fa_x
    assert!(r[13..19].iter().all(|c| c.is_empty()), "{:?}", &r[13..19]);
    assert_eq!((r[19], r[20], r[21]), ("none", "none", "following"));
    assert!((r[27].parse::<f64>().unwrap() - 2.7).abs() < 1e-9); // clearance_m
    clean(&dir);
}

#[test]
fn a_run_folder_holds_metrics_csv_and_valid_svg_and_png_figures() {
    let log = side_step_log();
    let dir = out_dir("run");
    let m = write_run_outputs(&log, &dir).unwrap();
    assert!(m.completed);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    for key in [
        "completed",
        "collided",
        "first_collision_s",
        "gme_lost",
        "min_clearance_m",
        "path_length_m",
        "duration_s",
        "tracking_error_rms_m",
        "max_left_offset_m",
        "max_right_offset_m",
        "max_altitude_m",
        "min_altitude_m",
        "jerk_rms_mps3",
        "oscillations",
        "planner_step_us_median",
        "planner_step_us_p99",
        "obstacles",
    ] {
        assert!(json.get(key).is_some(), "metrics.json lacks {key}");
    }
    assert_eq!(json["first_collision_s"], serde_json::Value::Null);
    let o = &json["obstacles"][0];
    for key in [
        "blocks_track",
        "side",
        "min_clearance_m",
        "max_sideways_offset_m",
        "max_vertical_offset_m",
        "turn_start_distance_m",
    ] {
        assert!(o.get(key).is_some(), "obstacle entry lacks {key}");
    }
    assert_eq!(o["side"], "right");
    assert_eq!(o["blocks_track"], true);

    assert!(dir.join("trajectory.csv").is_file());
    for stem in ["top", "side", "3d"] {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
        assert!(svg.len() > 2000, "{stem}.svg is {} bytes", svg.len());
        assert!(!svg.contains("NaN"), "{stem}.svg");
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
        assert_eq!(&png[12..16], b"IHDR");
        let w = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
        let h = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
        assert_eq!(w, 1200, "{stem}.png width");
        assert!(h >= 300, "{stem}.png height {h}");
        assert!(png.len() > 5000, "{stem}.png is {} bytes", png.len());
    }
    clean(&dir);
}

#[test]
fn a_run_that_collides_marks_the_collision_in_its_figures() {
    let mut log = log_of(
        scenario(BOX_TOML),
        170,
        |t| gme_at(t).1,
        |_| DVec3::new(10.0, 0.0, 0.0),
    );
    log.collision = Some(escapefield_sim::log::Collision {
        t_s: 8.47,
        pos_m: DVec3::new(89.7, 0.0, 10.0),
        with: escapefield_sim::log::CollisionWith::Obstacle(0),
    });
    let dir = out_dir("crash");
    let m = write_run_outputs(&log, &dir).unwrap();
    assert!(m.collided);
    let svg = std::fs::read_to_string(dir.join("top.svg")).unwrap();
    assert!(
        svg.contains("collision"),
        "the legend and the label name the collision"
    );
}

#[test]
fn the_summary_says_how_the_run_ended_and_which_side_was_taken() {
    let log = side_step_log();
    let m = compute_metrics(&log);
    let s = summary_text(&log, &m);
    assert!(s.contains("COMPLETED"), "{s}");
    assert!(s.contains("passed right"), "{s}");
    assert!(s.contains("min 2.70 m"), "{s}");
    assert!(s.contains("1 oscillations"), "{s}");
    assert!(s.lines().count() <= 24, "one screen: {s}");

    let stopped = log_of(
        scenario(""),
        1201,
        |_| DVec3::new(5.0, 0.0, 10.0),
        |_| DVec3::ZERO,
    );
    let s = summary_text(&stopped, &compute_metrics(&stopped));
    assert!(s.contains("NOT COMPLETED: GME lost"), "{s}");
}

#[test]
fn a_figure_draws_every_shape_in_every_view_with_markers_and_an_inset() {
    use escapefield_onboard::geometry::Geometry;
    let path: Vec<DVec3> = (0..=100)
        .map(|k| DVec3::new(2.0 * k as f64, 5.0 * (k as f64 / 10.0).sin(), 10.0))
        .collect();
    let fig = PathFigure::new("shapes")
        .path(PathSeries::new("path", path, Rgb::BLUE).shadow())
        .obstacle(
            Geometry::Cylinder {
                center_m: DVec3::new(50.0, 10.0, 5.0),
                axis: DVec3::new(1.0, 0.0, 1.0).normalize(),
                radius_m: 3.0,
                half_length_m: 5.0,
            },
            Some("tilted cylinder".into()),
        )
        .obstacle(
            Geometry::Box {
                center_m: DVec3::new(100.0, -10.0, 7.5),
                half_extents_m: DVec3::new(5.0, 3.0, 7.5),
                yaw_rad: 0.5,
            },
            None,
        )
        .obstacle(
            Geometry::Sphere {
                center_m: DVec3::new(150.0, 0.0, 10.0),
                radius_m: 2.0,
            },
            None,
        )
        .marker(
            Marker::new(
                DVec3::new(60.0, 0.0, 10.0),
                MarkerShape::Triangle,
                Rgb::ORANGE,
            )
            .label("turn starts here")
            .legend("turn start"),
        )
        .inset(escapefield_eval::figure::Region {
            lo_m: DVec3::new(80.0, -20.0, 0.0),
            hi_m: DVec3::new(120.0, 10.0, 16.0),
        });
    let cam = Camera {
        eye_m: DVec3::new(-50.0, -120.0, 80.0),
        target_m: DVec3::new(100.0, 0.0, 5.0),
        fov_deg: 40.0,
    };
    for view in [
        View::Top,
        View::Side,
        View::Perspective(None),
        View::Perspective(Some(cam)),
    ] {
        let svg = fig.to_svg_string(view).unwrap();
        assert!(svg.contains("turn starts here"), "{view:?}");
        assert!(
            svg.matches("<polygon").count() >= 3,
            "{view:?}: obstacles are filled polygons"
        );
        assert!(!svg.contains("NaN"));
    }
    let dir = out_dir("shapes");
    fig.write(View::Perspective(None), &dir.join("shapes.png"))
        .unwrap();
    let png = std::fs::read(dir.join("shapes.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    clean(&dir);
}

#[test]
fn an_empty_log_still_writes_every_file_without_nan() {
    let mut log = side_step_log();
    log.rows.clear();
    log.end_s = 0.0;
    let dir = out_dir("empty");
    let m = write_run_outputs(&log, &dir).unwrap();
    assert_eq!(m.steps, 0);
    let json = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
    for f in [
        "trajectory.csv",
        "top.svg",
        "side.svg",
        "3d.svg",
        "top.png",
        "side.png",
        "3d.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    clean(&dir);
}
