//! The escape-force planner in the closed loop: the simulator's Iris-like
//! quadrotor, the lidar (and the oracle), the paper's scenes.

use std::path::Path;

use escapefield_eval::{compute_metrics, Metrics};
use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{Scenario, SensorKind};

fn load(rel: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(rel);
    match escapefield_scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn fly(s: &Scenario, kind: PlannerKind) -> Metrics {
    let log = escapefield_sim::run(s, kind).expect("run");
    compute_metrics(&log)
}

/// The scenario file `rel` with `setting` added as its `[planner.escape]` table.
fn with_escape_setting(rel: &str, setting: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(rel);
    let text =
        std::fs::read_to_string(&path).expect("read") + "\n[planner.escape]\n" + setting + "\n";
    escapefield_scenario::parse_str(&text, &format!("{rel} with {setting}")).expect("parse")
}

/// Flies `rel` with `escape`, `setting` in its `[planner.escape]` table: the
/// scenario flown and its metrics.
fn fly_with_setting(rel: &str, setting: &str) -> (Scenario, Metrics) {
    let s = with_escape_setting(rel, setting);
    let m = fly(&s, PlannerKind::Escape);
    (s, m)
}

/// Flies `rel` with `setting` in its `[planner.escape]` table and checks that
/// it collides (the addition that setting turns off is what kept it clear).
fn assert_hit_with_setting(rel: &str, setting: &str) {
    let (_, m) = fly_with_setting(rel, setting);
    assert!(m.collided, "outcome {}", m.outcome);
}

/// Flies `rel` with `setting` in its `[planner.escape]` table and checks that
/// it loses the GME without a collision (the addition that setting turns off
/// is what kept it).
fn assert_lost_with_setting(rel: &str, setting: &str) {
    let (_, m) = fly_with_setting(rel, setting);
    assert!(m.gme_lost && !m.collided, "outcome {}", m.outcome);
}

/// Flies `rel` with `setting` in its `[planner.escape]` table and checks that
/// it completes, keeping at least `share` of d0 from everything.
fn assert_completes_with_setting(rel: &str, setting: &str, share: f64) {
    let (s, m) = fly_with_setting(rel, setting);
    assert_completed_with_clearance(&m, &s, share);
}

/// Flies `rel` with `escape` and checks that it completes, keeping at least
/// `share` of d0 from everything.
fn assert_escape_completes(rel: &str, share: f64) {
    let s = load(rel);
    let m = fly(&s, PlannerKind::Escape);
    assert_completed_with_clearance(&m, &s, share);
}

/// The run completed, keeping at least `share` of d0 from everything.
fn assert_completed_with_clearance(m: &Metrics, s: &Scenario, share: f64) {
    assert!(m.completed, "outcome {}", m.outcome);
    let clearance_m = m.min_clearance_m.unwrap_or(f64::INFINITY);
    assert!(
        clearance_m >= share * s.drone.clearance_m,
        "min clearance {clearance_m:.2} m"
    );
}

fn check_exp1(sensor: SensorKind) {
    let mut s = load("paper/exp1-shapes.toml");
    s.sensor.kind = sensor;
    let m = fly(&s, PlannerKind::Escape);
    let d0 = s.drone.clearance_m;
    assert!(
        !m.collided,
        "{sensor:?}: collided at {:?}",
        m.first_collision_s
    );
    let clearance_m = m.min_clearance_m.unwrap_or(f64::INFINITY);
    assert!(
        clearance_m >= 0.8 * d0,
        "{sensor:?}: min clearance {clearance_m:.2} m < 0.8 d0"
    );
    assert_eq!(m.obstacles[1].side.as_str(), "right", "{sensor:?}: box");
    assert_eq!(
        m.obstacles[2].side.as_str(),
        "over",
        "{sensor:?}: lying cylinder"
    );
}

#[test]
fn experiment_1_at_10_mps_with_the_lidar_no_collision_and_clearance_of_0_8_d0() {
    check_exp1(SensorKind::Lidar);
}

#[test]
fn experiment_1_at_10_mps_with_the_oracle_no_collision_and_clearance_of_0_8_d0() {
    check_exp1(SensorKind::Oracle);
}

#[test]
fn the_side_step_of_the_box_starts_farther_out_at_20_mps_than_at_5_mps() {
    let slow = fly(&load("paper/exp2-box-5mps.toml"), PlannerKind::Escape);
    let fast = fly(&load("paper/exp2-box-20mps.toml"), PlannerKind::Escape);
    assert!(!slow.collided && !fast.collided);
    let d5 = slow.obstacles[0]
        .turn_start_distance_m
        .expect("turn start at 5 m/s");
    let d20 = fast.obstacles[0]
        .turn_start_distance_m
        .expect("turn start at 20 m/s");
    assert!(
        d20 > d5 + 2.0,
        "turn starts {d20:.1} m out at 20 m/s, {d5:.1} m at 5 m/s"
    );
}

/// The fastest horizontal speed the vehicle flew in `log` after `from_s`, m/s.
fn top_speed_mps(log: &escapefield_sim::log::RunLog, from_s: f64) -> f64 {
    log.rows
        .iter()
        .filter(|r| r.t_s >= from_s)
        .map(|r| r.vel_mps.truncate().length())
        .fold(0.0, f64::max)
}

#[test]
fn a_wall_met_in_the_catch_up_at_20_mps_is_climbed_because_the_setpoint_keeps_to_the_range_speed() {
    use escapefield_onboard::pilot::ShieldAction;
    let s = load("tests/wall-in-the-catch-up-20mps.toml");
    assert!(s.shield.range_speed && !s.shield.enabled);
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    assert!(
        log.rows
            .iter()
            .any(|r| r.shield == ShieldAction::RangeSpeed),
        "the range speed never held the setpoint"
    );
    // The quadrotor overshoots a held setpoint a little; the planner alone
    // flew at 22 m/s and more into the lidar's 40 m.
    let held = top_speed_mps(&log, 0.0);
    assert!(held < 21.5, "flew at {held:.2} m/s");

    let mut alone = s.clone();
    alone.shield.range_speed = false;
    let log = escapefield_sim::run(&alone, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.collided, "outcome {}", m.outcome);
    let top = top_speed_mps(&log, 0.0);
    assert!(top > 22.0, "flew at {top:.2} m/s");
}

#[test]
fn a_wall_too_wide_to_side_step_in_range_at_20_mps_is_passed_because_the_drone_slows() {
    let s = load("tests/wide-wall-20mps.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(!m.collided, "hit the wall at {:?}", m.first_collision_s);
    // It slowed down before the wall: the planner braked at some point.
    assert!(
        log.rows
            .iter()
            .any(|r| r.status == escapefield_onboard::planner::Status::Braking),
        "never braked"
    );
    // And it got past: some row is beyond the wall.
    assert!(
        log.rows.iter().any(|r| r.pos_m.x > 302.0),
        "never passed the wall"
    );
}

/// The paper's scene `rel` seen by the one-ring `lidar2d` (its mount the kind's default, level).
fn with_ring(rel: &str) -> Scenario {
    let mut s = load(rel);
    s.sensor.kind = SensorKind::Lidar2d;
    s
}

#[test]
fn the_one_ring_lidar_takes_experiment_1_sideways_only_without_collision() {
    let m = fly(&with_ring("paper/exp1-shapes.toml"), PlannerKind::Escape);
    assert!(!m.collided, "collided at {:?}", m.first_collision_s);
    assert!(m.completed, "outcome {}", m.outcome);
    // The ring cannot know how tall the lying cylinder is: never over it, round
    // one of its ends (12 m from the track) instead. (Its closest approach may
    // be on the front face, which the drone brakes in front of and slides
    // along while waiting for the road: the side named by the closest
    // approach is then "ahead", so the sideways offset is what is checked.)
    let o = &m.obstacles[2];
    assert!(
        !matches!(o.side.as_str(), "over" | "under"),
        "lying cylinder: {}",
        o.side.as_str()
    );
    assert!(
        o.max_sideways_offset_m > 12.0 + 0.3,
        "lying cylinder: {:.2} m sideways while abeam",
        o.max_sideways_offset_m
    );
    assert!(
        m.max_up_offset_m < 1.0,
        "climbed {:.2} m",
        m.max_up_offset_m
    );
}

#[test]
fn the_one_ring_lidar_passes_the_box_of_experiment_2_at_every_speed_without_collision() {
    for speed in [5, 10, 15, 20] {
        let m = fly(
            &with_ring(&format!("paper/exp2-box-{speed}mps.toml")),
            PlannerKind::Escape,
        );
        assert!(
            !m.collided,
            "{speed} m/s: collided at {:?}",
            m.first_collision_s
        );
        assert_eq!(m.obstacles[0].side.as_str(), "right", "{speed} m/s");
    }
}

#[test]
fn the_one_ring_lidar_avoids_the_intruder_of_experiment_3() {
    let m = fly(&with_ring("paper/exp3-intruder.toml"), PlannerKind::Escape);
    assert!(!m.collided, "collided at {:?}", m.first_collision_s);
    assert!(m.completed, "outcome {}", m.outcome);
}

/// The largest distance of the drone from the road (the GME's path, going on
/// behind its start) after the climb, over a run, m.
fn farthest_from_road_m(s: &Scenario, log: &escapefield_sim::log::RunLog) -> f64 {
    let mut road: Vec<(f64, f64)> = s.gme.path.iter().map(|p| (p.x, p.y)).collect();
    // The road goes on behind its first point (the drone starts there).
    if let [(ax, ay), (bx, by), ..] = road[..] {
        road.insert(0, (ax - 100.0 * (bx - ax), ay - 100.0 * (by - ay)));
    }
    let off = |(x, y): (f64, f64)| {
        road.windows(2)
            .map(|w| {
                let ((ax, ay), (bx, by)) = (w[0], w[1]);
                let (abx, aby) = (bx - ax, by - ay);
                let u =
                    (((x - ax) * abx + (y - ay) * aby) / (abx * abx + aby * aby)).clamp(0.0, 1.0);
                (x - ax - abx * u).hypot(y - ay - aby * u)
            })
            .fold(f64::INFINITY, f64::min)
    };
    log.rows
        .iter()
        .filter(|r| r.pos_m.z > s.drone.min_altitude_m - 0.5)
        .map(|r| off((r.pos_m.x, r.pos_m.y)))
        .fold(0.0, f64::max)
}

#[test]
fn a_left_turn_at_a_crossroads_with_corner_blocks_is_flown_along_the_road() {
    let s = load("tests/crossroads-left-5mps.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    let off_m = farthest_from_road_m(&s, &log);
    // The blocks stand 5 m back from both roads.
    assert!(off_m < 4.0, "{off_m:.1} m off the road");
    assert!(m.min_clearance_m.unwrap_or(0.0) > 1.0);
}

#[test]
fn a_right_turn_at_a_t_junction_is_not_swerved_away_from_by_the_block_at_the_road_end() {
    let s = load("tests/t-junction-right-12mps.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    // No side-step to the left (west) of the old road, away from the new one.
    let west_m = log.rows.iter().map(|r| -r.pos_m.x).fold(0.0, f64::max);
    assert!(west_m < 2.0, "{west_m:.1} m west of the old road");
}

#[test]
fn the_paper_s_straight_line_is_one_setting_away() {
    let s = with_escape_setting("tests/crossroads-left-5mps.toml", "follow_track = false");
    let straight = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let on_road = escapefield_sim::run(
        &load("tests/crossroads-left-5mps.toml"),
        PlannerKind::Escape,
    )
    .expect("run");
    // The straight line to the follow point cuts the corner (the GME is ahead
    // of the drone after the climb); the road is followed only with the switch on.
    assert!(farthest_from_road_m(&s, &straight) > farthest_from_road_m(&s, &on_road));
}

#[test]
fn a_street_canyon_is_followed_without_a_swerve() {
    let s = load("tests/canyon-10mps.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    let inside: Vec<_> = log
        .rows
        .iter()
        .filter(|r| r.pos_m.x > 150.0 && r.pos_m.x < 350.0)
        .collect();
    assert!(!inside.is_empty());
    let offset_m = inside.iter().map(|r| r.pos_m.y.abs()).fold(0.0, f64::max);
    assert!(
        offset_m < 1.0,
        "{offset_m:.2} m off the road between the faces"
    );
    assert!(inside
        .iter()
        .all(|r| r.status == escapefield_onboard::planner::Status::Following));
}

/// Issue 12's "no avoidance during the climb": a slab 9 m over the start,
/// seen by the oracle. The climb stops below it, moves out from under it
/// toward the GME and climbs on; without that (the climb ignored what is
/// above) the drone hit it at 3.5 s.
#[test]
fn a_slab_over_the_start_is_not_hit_in_the_climb() {
    let s = load("tests/slab-over-start.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    // It stopped below the slab (bottom 9 m, radius and d0 1.5 m) while under it.
    let under_max_z = log
        .rows
        .iter()
        .filter(|r| r.pos_m.x.abs() < 4.0 && r.pos_m.y.abs() < 4.0)
        .map(|r| r.pos_m.z)
        .fold(0.0, f64::max);
    assert!(under_max_z < 9.0 - 0.5, "{under_max_z:.2} m under the slab");
    // And then climbed to the band and followed.
    assert!(
        m.climb_end_s.is_some_and(|t| t < 15.0),
        "{:?}",
        m.climb_end_s
    );
}

/// A mover along the road of the file: its start x and speed along x, its
/// height and radius (m, m/s).
struct RoadMover {
    x0_m: f64,
    vx_mps: f64,
    z_m: f64,
    radius_m: f64,
}

/// Flies `rel` and checks that the climb waited below the `movers` crossing
/// the take-off column: while each is within 2 m of the drone along the
/// road, the drone's top is below its bottom; then it climbs on and completes.
fn assert_climb_waits_below(rel: &str, movers: &[RoadMover]) {
    let s = load(rel);
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert!(m.completed, "outcome {}", m.outcome);
    for (k, o) in movers.iter().enumerate() {
        let mut checked = 0;
        for row in &log.rows {
            let mover_x_m = o.x0_m + o.vx_mps * row.t_s;
            if (mover_x_m - row.pos_m.x).abs() < 2.0 && row.pos_m.y.abs() < 2.0 {
                checked += 1;
                assert!(
                    row.pos_m.z + s.drone.radius_m < o.z_m - o.radius_m,
                    "mover {k}: at {:.2} s the drone is at {:.2} m, the mover at {:.2} m",
                    row.t_s,
                    row.pos_m.z,
                    o.z_m
                );
            }
        }
        assert!(checked > 0, "mover {k} never came over the drone");
    }
    assert!(
        m.climb_end_s.is_some_and(|t| t < 10.0),
        "{:?}",
        m.climb_end_s
    );
}

/// Another drone flying down the road at the GME's speed comes through the
/// take-off column as the climb reaches its floor. The climb looked only at
/// what stands above it and was hit at 3.7 s; it now stops below the mover's
/// path while it passes, then climbs on and follows.
#[test]
fn a_mover_through_the_take_off_column_is_waited_for_in_the_climb() {
    let mover = RoadMover {
        x0_m: -19.08,
        vx_mps: 4.99,
        z_m: 9.49,
        radius_m: 0.55,
    };
    assert_climb_waits_below("tests/mover-through-climb-5mps.toml", &[mover]);
}

/// Two such drones one behind the other, the nearer hiding part of the
/// farther: as the climb changes the view, the nearer one's track is taken
/// over by the farther one's cluster and the nearer one is a new track with
/// no velocity yet, 6 m away. Without the climb's memory of the movers it
/// saw it climbed into it at 3.8 s.
#[test]
fn two_movers_one_hiding_the_other_are_both_waited_for_in_the_climb() {
    let movers = [
        RoadMover {
            x0_m: -37.89,
            vx_mps: 9.89,
            z_m: 9.16,
            radius_m: 1.0,
        },
        RoadMover {
            x0_m: -34.44,
            vx_mps: 9.80,
            z_m: 9.30,
            radius_m: 0.73,
        },
    ];
    assert_climb_waits_below("tests/mover-pair-through-climb-10mps.toml", &movers);
}

/// Issue 11's crossing drone: from the left at 4 m/s, timed to meet the
/// follow drone. On the geometry of the instant the escape stepped right,
/// into its path, and was hit; on its predicted path it is passed over (the
/// quickest side of the swept path), never to the side it is heading for.
#[test]
fn a_drone_crossing_from_the_left_is_not_side_stepped_into_its_path() {
    let s = load("tests/crosser-from-left-8mps.toml");
    let m = fly(&s, PlannerKind::Escape);
    assert_completed_with_clearance(&m, &s, 0.8);
    assert_ne!(m.obstacles[0].side.as_str(), "right", "into its path");
}

/// A drone crossing from the right at 5.6 m/s, met at 23 m/s in the catch-up
/// after the climb and first seen 1.6 s before it would be hit, cut by the
/// range: it is passed behind or over, never to the side it is heading for
/// (left), where the side-step raced it and was hit.
#[test]
fn a_crosser_met_at_20_mps_is_not_raced_to_the_side_it_is_heading_for() {
    let s = load("tests/crosser-at-20mps.toml");
    let m = fly(&s, PlannerKind::Escape);
    assert_completed_with_clearance(&m, &s, 1.0);
    // At the closest approach the drone is behind it (on the side it came
    // from, y below its centre) or above it, not ahead of it.
    let o = &m.obstacles[0];
    let (t, at) = (o.closest_approach_s, o.closest_approach_m);
    let (crosser_y_m, crosser_top_m) = (-61.76 + 4.78 * t, 10.37 + 1.44);
    assert!(
        at.y <= crosser_y_m || at.z >= crosser_top_m,
        "at {t:.2} s the drone is at {at:.2}, the crosser at y = {crosser_y_m:.2} m"
    );
}

/// With every side of the crosser's swept view an option, the side-step
/// races it and is hit, at the 23 m/s the planner asks for. (Held to the
/// range speed, `[shield] range_speed`, the drone meets it slower and
/// passes it on either setting.)
#[test]
fn with_every_side_an_option_the_crosser_at_20_mps_is_hit() {
    let mut s = with_escape_setting(
        "tests/crosser-at-20mps.toml",
        "pass_behind_crossers = false",
    );
    s.shield.range_speed = false;
    let m = fly(&s, PlannerKind::Escape);
    assert!(m.collided, "outcome {}", m.outcome);
    s.shield.range_speed = true;
    let m = fly(&s, PlannerKind::Escape);
    assert!(!m.collided, "outcome {}", m.outcome);
}

/// The paper's geometry of the instant is one setting away, and it is what
/// was hit.
#[test]
fn without_the_prediction_the_crossing_drone_is_hit() {
    assert_hit_with_setting(
        "tests/crosser-from-left-8mps.toml",
        "predict_movers = false",
    );
}

/// Issue 11's three slow drones crossing one after another (3 m/s, 15 m
/// apart) while the GME drives at 8 m/s.
#[test]
fn three_slow_drones_crossing_one_after_another_are_passed_without_collision() {
    assert_escape_completes("tests/three-crossers-8mps.toml", 0.5);
}

/// Issue 11's faster drone from behind along the track: braking cannot keep
/// clear of it, so the drone steps out of its way sideways and lets it by.
#[test]
fn a_faster_drone_from_behind_is_let_by_with_a_side_step() {
    let s = load("tests/overtaken-from-behind-5mps.toml");
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let m = compute_metrics(&log);
    assert_completed_with_clearance(&m, &s, 0.8);
    let o = &m.obstacles[0];
    assert!(
        matches!(o.side.as_str(), "left" | "right"),
        "side {}",
        o.side.as_str()
    );
    // It was let by: the drone ends ahead of where it met it, on the road.
    let last = log.rows.last().expect("rows");
    assert!(
        last.pos_m.y.abs() < 1.0,
        "{:.2} m off the road at the end",
        last.pos_m.y
    );
}

/// The streets issue's block facing the end of a road the GME turns out of:
/// waiting for the road (on by default), the due side-step waits while a stop
/// short of the block is still possible, the GME turns meanwhile, and the
/// turn is flown with the side-step no larger than the block asks.
#[test]
fn waiting_for_the_road_a_left_turn_before_a_block_at_the_road_end_is_flown() {
    let s = load("tests/t-junction-left-end-block-8mps.toml");
    let m = fly(&s, PlannerKind::Escape);
    assert_completed_with_clearance(&m, &s, 0.8);
    assert!(
        m.max_right_offset_m < 10.0,
        "{:.2} m to the right",
        m.max_right_offset_m
    );
}

/// Without the wait (and with the block's top measured over the whole view,
/// as before `climb_what_is_in_the_way`: with it the drone climbs the block
/// instead, 9.8 m up and 6.0 m to the right), the side-step starts when due,
/// before the GME has turned, and goes right, away from the turn: the drone
/// is carried more than 12 m off the road (15.8 m here, 7.3 m with the
/// wait). It is no longer carried into the block (as it was before the
/// track's direction was taken from the drone's place forward): pulled down
/// the new road, it flies the turn.
#[test]
fn without_waiting_for_the_road_the_side_step_before_the_turn_carries_the_drone_far_off_the_road() {
    let (_, m) = fly_with_setting(
        "tests/t-junction-left-end-block-8mps.toml",
        "wait_for_the_road = false\nclimb_what_is_in_the_way = false",
    );
    assert!(
        m.max_right_offset_m > 12.0,
        "{:.2} m to the right",
        m.max_right_offset_m
    );
    assert!(!m.collided, "outcome {}", m.outcome);
}

/// A side-step that went the wrong way before a right turn (the block at
/// the road's end was due before the GME turned): coming back beside the
/// block, the head-on side-step slides along its face (on by default) and
/// the turn is flown.
#[test]
fn a_side_step_the_wrong_way_before_a_turn_slides_along_the_end_block_and_the_turn_is_flown() {
    assert_escape_completes("tests/t-junction-right-wrong-side-10mps.toml", 0.8);
}

/// A side-step before a right turn released when the road turned, the drone
/// flying diagonally at the block facing the road's end: braking for the
/// face its own path meets (on by default), it stops short and the turn is
/// flown.
#[test]
fn a_side_step_released_at_a_turn_brakes_for_the_face_in_its_path_and_the_turn_is_flown() {
    assert_escape_completes("tests/t-junction-right-released-side-step-10mps.toml", 0.8);
}

/// One setting away, only the travel axis is braked along and the drone is
/// carried into the block.
#[test]
fn without_braking_for_the_face_in_its_path_the_drone_is_carried_into_the_end_block() {
    assert_hit_with_setting(
        "tests/t-junction-right-released-side-step-10mps.toml",
        "brake_in_path = false",
    );
}

/// A side-step begun in the overshoot of a right turn, its side toward the
/// new road: past its goal line, drifting back toward the road, the speed
/// along the road is not held, and the drone catches up with the GME (held
/// for good it was lost at 27.4 s; held for 1.5 s, with the trail laid from
/// the fixes, at 27.5 s).
#[test]
fn a_side_step_begun_in_the_overshoot_of_a_turn_does_not_hold_the_drone_back() {
    assert_escape_completes("tests/turn-overshoot-held-back-15mps.toml", 0.8);
}

/// Three pairs passed at 5 m/s under noisy, lossy, late GME reports (the
/// benchmark's `degraded` reports): with the trail laid from the filter's
/// fixes (`trail_from_fixes`, on by default) it points down the
/// road, and the drone passes every gap keeping d0.
#[test]
fn under_noisy_gme_reports_the_gaps_of_three_pairs_are_passed_keeping_d0() {
    assert_escape_completes("tests/pairs-noisy-reports-5mps.toml", 1.0);
}

/// The same with the trail laid from the estimate extrapolated to each
/// cycle (`trail_from_fixes = false`): its direction swings with every
/// noisy report and the drone is pushed into the first pair's left box.
#[test]
fn with_the_trail_laid_from_the_extrapolated_estimate_the_first_pair_is_hit() {
    assert_hit_with_setting(
        "tests/pairs-noisy-reports-5mps.toml",
        "trail_from_fixes = false",
    );
}

/// A gap between two boxes entered 0.8 m from one of them under the
/// degraded faults (the side-step that once steered it toward that box came
/// from the two faces' fragments swapping track ids, which the box gate of
/// perception's tracking ends): the drone flies on through the gap.
#[test]
fn a_drone_in_a_gap_too_near_one_side_flies_on_through_it() {
    assert_escape_completes("tests/pair-gap-held-still-5mps.toml", 0.5);
}

/// A 3.3 m gap 18.8 m long under the degraded faults, the drone swayed from
/// side to side in it by the noisy follow point: with `beside_is_not_ahead`
/// (on by default) the faces beside it are not faces ahead and it flies on
/// through. A close pass in those winds: 0.20 m at the least.
#[test]
fn a_drone_swayed_in_a_long_gap_flies_on_through_it() {
    assert_escape_completes("tests/pair-gap-crawl-5mps.toml", 0.15);
}

/// The same with a face beside the drone counted as 0 m ahead
/// (`beside_is_not_ahead = false`): the braking cap holds the drone crawling
/// through the gap until the GME is lost.
#[test]
fn with_the_face_beside_counted_as_ahead_the_drone_is_held_in_the_gap_and_loses_the_gme() {
    assert_lost_with_setting(
        "tests/pair-gap-crawl-5mps.toml",
        "beside_is_not_ahead = false",
    );
}

/// A crosser met while side-stepping a head-on intruder: the side-step does
/// not slide along the crosser's predicted (swept) path, which held the
/// drone in its way, and the crosser is passed.
#[test]
fn a_side_step_does_not_slide_along_a_crossers_predicted_path() {
    assert_escape_completes("tests/fast-crosser-during-side-step-5mps.toml", 0.8);
}

/// Two settings away (and without the measures that came after them, the
/// group's `beside_blocks_side` and `climb_what_is_in_the_way` and
/// `round_toward_road`, each of which now also keeps it clear), the side's
/// direction of the new road's
/// frame pushes the drone into the block's face. Either addition alone keeps
/// it clear: the slide (the test above), or braking for the face in its
/// path (below).
#[test]
fn without_sliding_along_the_face_or_braking_for_it_the_drone_is_pushed_into_the_end_block() {
    assert_hit_with_setting(
        "tests/t-junction-right-wrong-side-10mps.toml",
        "slide_along_face = false\nbrake_in_path = false\n\
         beside_blocks_side = false\nclimb_what_is_in_the_way = false\n\
         round_toward_road = false",
    );
}

/// With the slide off, braking for the face the drone's own path meets
/// stops the push into the block, and the turn is flown.
#[test]
fn braking_for_the_face_in_its_path_alone_keeps_the_drone_off_the_end_block() {
    assert_completes_with_setting(
        "tests/t-junction-right-wrong-side-10mps.toml",
        "slide_along_face = false",
        0.8,
    );
}

/// A mover coming head-on whose velocity estimate swings across as the drone
/// steps aside (`intruders` seed 4 at 15 m/s under the `degraded` faults) is
/// no crosser: the side-step begun to the right goes on, and the drone
/// passes it there (it was given up for the left, into the mover's path).
#[test]
fn a_head_on_mover_whose_estimate_swings_across_is_passed_on_the_side_taken() {
    let s = load("tests/head-on-mover-noisy-estimate-15mps.toml");
    let m = fly(&s, PlannerKind::Escape);
    assert!(m.completed, "outcome {}", m.outcome);
    let o = &m.obstacles[2];
    assert_eq!(o.side.as_str(), "right");
    assert!(
        o.min_clearance_m >= 1.0,
        "clearance to the mover {:.2} m",
        o.min_clearance_m
    );
}

/// A wall across the road that meets a taller block beside it, seen as one
/// cluster (`mixed` seed 13 at 5 m/s): the wall is climbed by its own height
/// (`climb_what_is_in_the_way`), not side-stepped round the whole cluster.
#[test]
fn a_wall_that_meets_a_block_beside_the_road_is_climbed_by_its_own_height() {
    let m = fly(
        &load("tests/wall-meets-block-beside-5mps.toml"),
        PlannerKind::Escape,
    );
    assert!(m.completed, "outcome {}", m.outcome);
    assert_eq!(m.obstacles[7].side.as_str(), "over");
    assert!(m.obstacles[0].min_clearance_m >= 1.0);
}

/// The same with the wall's height measured over the whole cluster (the
/// block's top): the side toward the block is no way past
/// (`beside_blocks_side`), so the drone goes round the wall's far end and
/// falls behind, but it does not fly into the block.
#[test]
fn with_the_clusters_top_the_side_into_the_block_beside_is_no_way_past() {
    let (_, m) = fly_with_setting(
        "tests/wall-meets-block-beside-5mps.toml",
        "climb_what_is_in_the_way = false",
    );
    assert!(!m.collided, "outcome {}", m.outcome);
    assert_ne!(m.obstacles[7].side.as_str(), "right");
}

/// Both off (as before them): the block's face beside the drone was taken
/// for the cluster's right edge and the side-step went into it.
#[test]
fn without_either_the_side_step_goes_into_the_block_beside() {
    assert_hit_with_setting(
        "tests/wall-meets-block-beside-5mps.toml",
        "climb_what_is_in_the_way = false\nbeside_blocks_side = false",
    );
}

/// A pair too narrow to pass keeping d0, met in the catch-up after the climb
/// at 23 m/s (`pairs` seed 103 at 20 m/s): the drone can neither stop short
/// of it nor go round it in time, so it flies through the 2.18 m passage
/// between the two cylinders (`thread_narrow_passage`), keeping the 0.4 m it
/// asks for from each.
#[test]
fn a_pair_that_can_neither_be_stopped_for_nor_rounded_is_flown_through_its_passage() {
    // d0 = 1 m: at least 0.7 m from both cylinders (0.77 and 0.82 m flown).
    assert_escape_completes("tests/pair-narrow-passage-20mps.toml", 0.7);
}

/// The same without the passage: the side-step round the 40 m group is
/// tried, too late, and the drone meets a cylinder.
#[test]
fn without_the_passage_the_side_step_round_the_pair_meets_it() {
    assert_hit_with_setting(
        "tests/pair-narrow-passage-20mps.toml",
        "thread_narrow_passage = false",
    );
}

/// Out of a hairpin it cannot fly at 9 m/s, the drone is 11 m off the road,
/// in line with the west wall of the street canyon the road enters
/// (`streets` seed 1048 at 10 m/s): it goes round the wall on the road's
/// side, into the canyon (`round_toward_road`), and keeps the GME.
#[test]
fn out_of_a_hairpin_the_wall_beside_the_road_is_gone_round_on_the_road_s_side() {
    assert_escape_completes("tests/hairpin-overshoot-canyon-10mps.toml", 0.7);
}

/// The same with the side that clears soonest: round the wall's far side,
/// kept behind it and then round the next block, the GME is lost.
#[test]
fn with_the_side_that_clears_soonest_the_drone_is_kept_behind_the_wall_and_loses_the_gme() {
    assert_lost_with_setting(
        "tests/hairpin-overshoot-canyon-10mps.toml",
        "round_toward_road = false",
    );
}

/// Two poles on the road 11.6 m apart, the second across the side-step
/// round the first (`forest` seed 2005 at 10 m/s): planned for while a
/// side-step is in force (`clear_the_next`), both are passed.
#[test]
fn a_pole_beyond_the_one_side_stepped_is_planned_for_on_the_way_past() {
    assert_escape_completes("tests/poles-next-on-side-10mps.toml", 0.7);
}

/// The same with the next one left until the first is passed: its
/// side-step, back across, begins 0.85 s before its face, and the drone
/// hits it.
#[test]
fn with_the_next_pole_left_until_the_first_is_passed_it_is_hit() {
    assert_hit_with_setting(
        "tests/poles-next-on-side-10mps.toml",
        "clear_the_next = false",
    );
}

/// A block at the end of the road climbed head-on when the GME turns right
/// 7.9 m before it (`streets` seed 0 at 20 m/s): the escape is kept while
/// the drone cannot stop short of the face at its speed toward it
/// (`escape_kept_while_closing`), the climb is finished and it completes.
#[test]
fn a_climb_over_the_block_at_the_road_s_end_is_kept_while_the_drone_closes_on_it() {
    assert_escape_completes("tests/block-at-the-road-end-climbed-20mps.toml", 0.3);
}

/// The same with only the travel axis counted: it turns with the road, the
/// escape is over below the top, and the drone hits the block's top edge.
#[test]
fn with_only_the_travel_axis_counted_the_climb_is_given_up_and_the_block_is_hit() {
    assert_hit_with_setting(
        "tests/block-at-the-road-end-climbed-20mps.toml",
        "escape_kept_while_closing = false",
    );
}

/// A pole beside the road 2 m beyond the goal line of the side-step round a
/// pole on it (`forest` seed 70 at 20 m/s): looked for in the side-step's
/// sweep (`clear_the_next_beside`), it is planned for and both are passed.
#[test]
fn a_pole_beside_the_road_in_the_side_step_s_sweep_is_planned_for_on_the_way_past() {
    assert_escape_completes("tests/pole-beside-the-goal-line-20mps.toml", 0.8);
}

/// The same with only the corridor ahead searched: the pole beside is not
/// looked at, and the drone flies into it from the first one's goal line.
#[test]
fn with_only_the_corridor_searched_the_pole_beside_the_goal_line_is_hit() {
    assert_hit_with_setting(
        "tests/pole-beside-the-goal-line-20mps.toml",
        "clear_the_next_beside = false",
    );
}

/// A pole beside the road cleared on the right while the side-step round a
/// pole on the road was in force (`forest` seed 29 at 20 m/s): its own
/// escape keeps the right (`next_keeps_side`) and it is passed.
#[test]
fn the_next_pole_cleared_on_a_side_keeps_that_side_in_its_own_escape() {
    assert_escape_completes("tests/next-pole-keeps-the-side-20mps.toml", 0.6);
}

/// The same with its side chosen afresh once the first is passed: back
/// across toward the gap, and the drone hits it.
#[test]
fn with_its_side_chosen_afresh_the_next_pole_is_hit_going_back_across() {
    assert_hit_with_setting(
        "tests/next-pole-keeps-the-side-20mps.toml",
        "next_keeps_side = false",
    );
}
