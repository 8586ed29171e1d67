//! Metrics of hand-made logs whose answers are known.

mod common;

use common::*;
use escapefield_eval::{compute_metrics, PassSide};
use escapefield_sim::log::{Collision, CollisionWith};
use glam::DVec3;

#[test]
fn a_straight_run_on_the_follow_point_has_no_offset_no_oscillation_and_completes() {
    let log = straight_log();
    let m = compute_metrics(&log);
    assert!(m.completed && !m.collided && !m.gme_lost);
    assert_eq!(m.first_collision_s, None);
    assert_eq!(m.climb_end_s, Some(0.0));
    assert_eq!(m.min_clearance_m, None, "no obstacle, no clearance");
    assert!(m.tracking_error_rms_m < 1e-12);
    assert!(m.max_left_offset_m < 1e-12 && m.max_right_offset_m < 1e-12);
    assert!(m.max_up_offset_m < 1e-12 && m.max_down_offset_m < 1e-12);
    assert_eq!(m.oscillations, 0);
    assert!(m.jerk_rms_mps3 < 1e-9);
    // 60 s at 10 m/s
    assert!((m.path_length_m - 600.0).abs() < 1e-6);
    assert!((m.duration_s - 60.0).abs() < 1e-9);
    assert!((m.min_altitude_m - 10.0).abs() < 1e-12 && (m.max_altitude_m - 10.0).abs() < 1e-12);
    // step times 0, 1, ..., 1200 us: median 600, p99 the 1189th value = 1188
    assert_eq!(m.planner_step_us_median, 600.0);
    assert_eq!(m.planner_step_us_p99, 1188.0);
    assert!(m.obstacles.is_empty());
}

#[test]
fn the_climb_ends_within_half_a_metre_of_the_minimum_altitude() {
    // climbing at 2.5 m/s from the ground: z = 9.5 m at t = 3.8 s
    let log = log_of(
        scenario(""),
        400,
        |t| DVec3::new(5.0, 0.0, (2.5 * t).min(10.0)),
        |t| DVec3::new(0.0, 0.0, if t < 4.0 { 2.5 } else { 0.0 }),
    );
    let m = compute_metrics(&log);
    assert!((m.climb_end_s.unwrap() - 3.8).abs() < 1e-9);
    assert!((m.min_altitude_m - 9.5).abs() < 1e-9);
}

#[test]
fn a_clean_side_step_of_5_m_to_the_right_around_a_box() {
    let log = side_step_log();
    let m = compute_metrics(&log);
    assert!(m.completed, "{m:?}");
    assert!(
        (m.max_right_offset_m - 5.0).abs() < 1e-9,
        "{}",
        m.max_right_offset_m
    );
    assert!(m.max_left_offset_m < 1e-9);
    // out and back: one reversal of the sideways velocity, none vertically
    assert_eq!(
        (m.sideways_reversals, m.vertical_reversals, m.oscillations),
        (1, 0, 1)
    );

    let b = &m.obstacles[0];
    assert_eq!(b.shape, "box");
    assert!(b.blocks_track);
    assert_eq!(b.side, PassSide::Right);
    // 3 m from the box's side y = -2 while held at y = -5, minus the 0.3 m radius
    assert!(
        (b.min_clearance_m - 2.7).abs() < 1e-9,
        "{}",
        b.min_clearance_m
    );
    assert!((m.min_clearance_m.unwrap() - 2.7).abs() < 1e-9);
    assert!(b.abeam);
    assert!((b.max_sideways_offset_m - 5.0).abs() < 1e-9);
    assert!(b.max_vertical_offset_m < 1e-9);
    // the right offset passes 0.2 m at t = 5.58 s, x = 60.8 m: 29.2 m from the
    // box's face x = 90 m, so a clearance of 28.9 m
    let d = b.turn_start_distance_m.unwrap();
    assert!((d - 28.9).abs() < 1e-6, "{d}");
    assert!((b.turn_start_s.unwrap() - 5.58).abs() < 1e-6);
}

#[test]
fn an_obstacle_off_the_track_is_none_and_has_no_turn_start() {
    // a sphere 30 m north of the track
    let sc = scenario(
        "[[obstacle]]\nshape = \"sphere\"\ncenter = [100.0, 30.0, 10.0]\nradius_m = 2.0\n",
    );
    let log = log_of(
        sc,
        401,
        |t| gme_at(t).1,
        |_| DVec3::new(GME_SPEED_MPS, 0.0, 0.0),
    );
    let m = compute_metrics(&log);
    let o = &m.obstacles[0];
    assert!(!o.blocks_track);
    assert_eq!(o.side, PassSide::None);
    assert_eq!(o.turn_start_distance_m, None);
    // closest approach abeam of it: 30 - 2 - 0.3
    assert!((o.min_clearance_m - 27.7).abs() < 1e-9);
    // abeam from x = 98 - 1.3 to 102 + 1.3 m, on the track all along
    assert!(o.abeam && o.max_sideways_offset_m < 1e-12);
}

#[test]
fn a_zig_zag_of_ten_legs_reverses_nine_times() {
    // sideways velocity +1, -1, ... m/s for 1 s each; a vertical wobble of 0.2 m/s stays under the threshold
    let vy = |t: f64| {
        if ((t / 1.0).floor() as i64) % 2 == 0 {
            1.0
        } else {
            -1.0
        }
    };
    let y = |t: f64| {
        let k = (t / 1.0).floor();
        let frac = t - k;
        if (k as i64) % 2 == 0 {
            frac
        } else {
            1.0 - frac
        }
    };
    let log = log_of(
        scenario(""),
        200, // t = 0 .. 9.95 s: ten legs
        |t| gme_at(t).1 + DVec3::new(0.0, y(t), 0.02 * (10.0 * t).sin()),
        |t| DVec3::new(GME_SPEED_MPS, vy(t), 0.2 * (10.0 * t).cos()),
    );
    let m = compute_metrics(&log);
    assert_eq!(m.sideways_reversals, 9);
    assert_eq!(m.vertical_reversals, 0);
    assert_eq!(m.oscillations, 9);
    assert!((m.max_left_offset_m - 1.0).abs() < 0.06);
}

#[test]
fn a_drone_that_stops_loses_the_gme_20_s_after_its_climb() {
    // hovering at the start at 10 m while the GME drives away at 10 m/s
    let log = log_of(
        scenario(""),
        1201,
        |_| DVec3::new(5.0, 0.0, 10.0),
        |_| DVec3::ZERO,
    );
    let m = compute_metrics(&log);
    assert!(m.gme_lost && !m.completed && !m.collided);
    assert_eq!(m.gme_lost_s, Some(20.0));
}

#[test]
fn lagging_far_behind_only_before_20_s_is_not_losing_the_gme() {
    let log = log_of(
        scenario(""),
        1201,
        |t| gme_at(t).1 - DVec3::new(if t < 15.0 { 60.0 } else { 0.0 }, 0.0, 0.0),
        |_| DVec3::new(GME_SPEED_MPS, 0.0, 0.0),
    );
    let m = compute_metrics(&log);
    assert!(!m.gme_lost && m.completed);
    assert!(m.tracking_error_max_m > 59.0);
}

#[test]
fn flying_straight_into_the_box_is_a_collision_ahead_of_it() {
    // the run stops when the drone's sphere touches the face x = 90 m (t = 8.47 s)
    let mut log = log_of(
        scenario(BOX_TOML),
        170, // up to t = 8.45 s, x = 89.5 m
        |t| gme_at(t).1,
        |_| DVec3::new(GME_SPEED_MPS, 0.0, 0.0),
    );
    log.collision = Some(Collision {
        t_s: 8.47,
        pos_m: DVec3::new(89.7, 0.0, 10.0),
        with: CollisionWith::Obstacle(0),
    });
    log.end_s = 8.47;
    let m = compute_metrics(&log);
    assert!(m.collided && !m.completed);
    assert_eq!(m.first_collision_s, Some(8.47));
    assert_eq!(m.collision_with.as_deref(), Some("obstacle 0"));
    let b = &m.obstacles[0];
    assert!(b.blocks_track);
    assert_eq!(b.side, PassSide::Ahead);
    assert!(b.min_clearance_m.abs() < 1e-9, "{}", b.min_clearance_m);
    assert!(m.min_clearance_m.unwrap().abs() < 1e-9);
    assert_eq!(b.turn_start_distance_m, None, "no side was taken");
}

#[test]
fn touching_the_ground_is_a_collision_with_the_ground() {
    let mut log = straight_log();
    log.collision = Some(Collision {
        t_s: 60.0,
        pos_m: DVec3::new(605.0, 0.0, 0.3),
        with: CollisionWith::Ground,
    });
    let m = compute_metrics(&log);
    assert!(m.collided && !m.completed);
    assert_eq!(m.collision_with.as_deref(), Some("ground"));
}
