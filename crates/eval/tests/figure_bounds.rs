//! Figures never hang on extreme coordinates, and a figure of a very large
//! scene stays small (issue 12).

use std::sync::mpsc;
use std::time::Duration;

use escapefield_eval::figure::{PathFigure, PathSeries, Rgb, View};
use escapefield_eval::outputs::MAX_FIGURE_OBSTACLES;
use escapefield_onboard::planner::PlannerKind;
use glam::DVec3;

/// Runs `f` on its own thread and fails if it takes longer than `secs`.
fn within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(secs))
        .unwrap_or_else(|_| panic!("did not finish within {secs} s"))
}

#[test]
fn a_path_out_to_minus_1e307_m_is_drawn_not_a_hang_in_every_view() {
    for view in [View::Top, View::Side, View::Perspective(None)] {
        let svg = within(60, move || {
            PathFigure::new("extreme")
                .path(PathSeries::new(
                    "far",
                    vec![
                        DVec3::new(0.0, 0.0, 10.0),
                        DVec3::new(-1e307, 0.0, 10.0),
                        DVec3::new(-1e307, 1e307, 1e307),
                    ],
                    Rgb::BLUE,
                ))
                .to_svg_string(view)
        });
        assert!(svg.is_ok(), "{view:?}: {svg:?}");
    }
}

#[test]
fn a_path_through_infinity_and_nan_is_drawn_not_a_hang() {
    for view in [View::Top, View::Side, View::Perspective(None)] {
        let svg = within(60, move || {
            PathFigure::new("non-finite")
                .path(PathSeries::new(
                    "broken",
                    vec![
                        DVec3::ZERO,
                        DVec3::new(f64::INFINITY, 0.0, 0.0),
                        DVec3::new(f64::NAN, f64::NEG_INFINITY, 1.0),
                    ],
                    Rgb::BLUE,
                ))
                .to_svg_string(view)
        });
        assert!(svg.is_ok(), "{view:?}: {svg:?}");
    }
}

#[test]
fn a_10000_obstacle_scene_draws_200_obstacles_and_its_3d_svg_stays_under_8_mb() {
    let mut text = String::from(
        "name = \"many\"\nduration_s = 2.0\n[sensor]\nkind = \"oracle\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n",
    );
    for i in 0..10_000 {
        text.push_str(&format!(
            "[[obstacle]]\nshape = \"sphere\"\ncenter = [{}.0, {}.0, 5.0]\nradius_m = 1.0\n",
            50 + (i % 100) * 40,
            -2000 + (i / 100) * 40
        ));
    }
    let s = escapefield_scenario::parse_str(&text, "many.toml").unwrap();
    let log = escapefield_sim::run(&s, PlannerKind::Escape).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("many-obstacles");
    let m = within(300, move || {
        let m = escapefield_eval::write_run_outputs(&log, &dir).unwrap();
        let size = |f: &str| std::fs::metadata(dir.join(f)).unwrap().len();
        (m, size("3d.svg"), size("top.svg"), size("side.svg"))
    });
    let (m, d3, top, side) = m;
    assert_eq!(m.obstacles.len(), 10_000, "metrics keep every obstacle");
    assert_eq!(MAX_FIGURE_OBSTACLES, 200);
    assert!(d3 < 8_000_000, "3d.svg is {d3} bytes");
    assert!(top < 1_000_000, "top.svg is {top} bytes");
    assert!(side < 1_000_000, "side.svg is {side} bytes");
}

#[test]
fn an_obstacle_moving_at_minus_1e307_mps_is_drawn_not_a_hang() {
    // the loader refuses such a speed now; the figure must still end
    let mut s = escapefield_scenario::parse_str(
        "name = \"fast\"\nduration_s = 3.0\n[sensor]\nkind = \"oracle\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n\
         [[obstacle]]\nshape = \"sphere\"\ncenter = [150.0, 0.0, 10.0]\nradius_m = 0.5\nvelocity_mps = [-3.0, 0.0, 0.0]\n",
        "fast.toml",
    )
    .unwrap();
    s.obstacles[0].motion = escapefield_scenario::MotionCfg::Velocity(DVec3::new(-1e307, 0.0, 0.0));
    let log = escapefield_sim::run(&s, PlannerKind::Escape).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fast-obstacle");
    let written = within(120, move || {
        escapefield_eval::write_run_outputs(&log, &dir).is_ok()
    });
    assert!(written);
}
