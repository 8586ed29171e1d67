//! The paper's claims about the escape-force method, one test each, on the
//! scenario files of `scenarios/paper/` with the lidar as the sensor. Each
//! asserts what the paper says (`shared/spec/paper-experiments.md`); the
//! claims that compare methods are measured in the report's claims table
//! (`escapefield paper`), not here.
//!
//! "Went right/over" is the way the drone went round an obstacle: its track
//! offset when it passed the obstacle's centre
//! (`escapefield_report::passage`). Each scenario is flown once per test
//! binary and shared by the tests that need it.

use std::path::PathBuf;
use std::sync::OnceLock;

use escapefield_eval::{ObstacleMetrics, PassSide};
use escapefield_onboard::planner::PlannerKind;
use escapefield_report::experiments::{
    ExperimentId, RunSpec, Variant, COMPARISON_FILE, EXP1_FILE, EXP2_FILES, EXP3_FILE,
};
use escapefield_report::passage::{passage, Passage};
use escapefield_report::runs::{fly, PaperRun};
use escapefield_scenario::SensorKind;

/// The accepted clearance of every paper scenario, m.
const D0_M: f64 = 1.0;

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join("paper")
}

/// Flies one paper scenario with the escape planner and checks it uses the lidar and d0 = 1 m.
fn escape_run(experiment: ExperimentId, file: &'static str, variant: Variant) -> PaperRun {
    let spec = RunSpec {
        variant,
        ..RunSpec::new(experiment, file, PlannerKind::Escape)
    };
    let run = fly(&spec, &scenarios_dir(), None).unwrap_or_else(|e| panic!("{file}: {e}"));
    assert_eq!(run.scenario().sensor.kind, SensorKind::Lidar, "{file}");
    assert_eq!(run.scenario().drone.clearance_m, D0_M, "{file}");
    run
}

fn exp1() -> &'static PaperRun {
    static RUN: OnceLock<PaperRun> = OnceLock::new();
    RUN.get_or_init(|| escape_run(ExperimentId::Exp1, EXP1_FILE, Variant::AsWritten))
}

/// Experiment 2 at 5, 10, 15 or 20 m/s (k = 0 to 3).
fn exp2(k: usize) -> &'static PaperRun {
    static RUNS: [OnceLock<PaperRun>; 4] = [const { OnceLock::new() }; 4];
    RUNS[k].get_or_init(|| escape_run(ExperimentId::Exp2, EXP2_FILES[k], Variant::AsWritten))
}

fn exp3() -> &'static PaperRun {
    static RUN: OnceLock<PaperRun> = OnceLock::new();
    RUN.get_or_init(|| escape_run(ExperimentId::Exp3, EXP3_FILE, Variant::AsWritten))
}

fn exp3_intruder_held_still() -> &'static PaperRun {
    static RUN: OnceLock<PaperRun> = OnceLock::new();
    RUN.get_or_init(|| escape_run(ExperimentId::Exp3, EXP3_FILE, Variant::ObstaclesStill))
}

fn comparison() -> &'static PaperRun {
    static RUN: OnceLock<PaperRun> = OnceLock::new();
    RUN.get_or_init(|| {
        escape_run(
            ExperimentId::Comparison,
            COMPARISON_FILE,
            Variant::AsWritten,
        )
    })
}

fn obstacle(r: &PaperRun, i: usize) -> (&ObstacleMetrics, Passage) {
    let o = &r.metrics.obstacles[i];
    let p = passage(&r.log, i).expect("obstacle in range");
    (o, p)
}

/// No collision, the GME kept, and a clearance of at least 0.8 d0.
fn assert_safe(r: &PaperRun) {
    let m = &r.metrics;
    assert!(
        !m.collided,
        "{}: collided with {:?} at {:?} s",
        r.spec.key(),
        m.collision_with,
        m.first_collision_s
    );
    assert!(
        !m.gme_lost,
        "{}: lost the GME at {:?} s",
        r.spec.key(),
        m.gme_lost_s
    );
    let c = m.min_clearance_m.expect("a scene with obstacles");
    assert!(
        c >= 0.8 * D0_M,
        "{}: min clearance {c:.2} m < 0.8 d0",
        r.spec.key()
    );
}

/// Both obstacles of a symmetric pair: no side taken, the path unchanged
/// abeam of them, a clearance of at least 0.8 d0 to each.
fn assert_pair_flown_straight_through(r: &PaperRun, pair: [usize; 2]) {
    for i in pair {
        let (o, p) = obstacle(r, i);
        assert_eq!(p.side, PassSide::None, "#{i}: {p:?}");
        assert_unchanged(o);
        assert!(
            o.min_clearance_m >= 0.8 * D0_M,
            "#{i}: {:.2} m",
            o.min_clearance_m
        );
    }
}

/// The path did not change abeam of an obstacle: both offsets within 0.5 m.
fn assert_unchanged(o: &ObstacleMetrics) {
    assert!(
        o.max_sideways_offset_m <= 0.5 && o.max_vertical_offset_m <= 0.5,
        "#{}: moved {:.2} m sideways, {:.2} m vertically abeam",
        o.index,
        o.max_sideways_offset_m,
        o.max_vertical_offset_m
    );
}

/// Side-stepped to the right by 4 to 7 m, altitude kept within 0.5 m.
fn assert_box_side_stepped_right(r: &PaperRun, i: usize) {
    let (o, p) = obstacle(r, i);
    assert_eq!(p.side, PassSide::Right, "{}: {p:?}", r.spec.key());
    assert!(
        (4.0..=7.0).contains(&o.max_sideways_offset_m),
        "{}: side-step {:.2} m",
        r.spec.key(),
        o.max_sideways_offset_m
    );
    assert!(
        o.max_vertical_offset_m <= 0.5,
        "{}: altitude changed by {:.2} m",
        r.spec.key(),
        o.max_vertical_offset_m
    );
}

/// At most one velocity reversal per obstacle in the way (a side-step and return counts 1).
fn assert_smooth(r: &PaperRun) {
    let m = &r.metrics;
    let in_the_way = m.obstacles.iter().filter(|o| o.blocks_track).count() as u32;
    assert!(
        m.oscillations <= in_the_way,
        "{}: {} reversals ({} sideways, {} vertical) for {in_the_way} obstacles in the way",
        r.spec.key(),
        m.oscillations,
        m.sideways_reversals,
        m.vertical_reversals
    );
}

// ---- Experiment 1 (Fig. 6): shapes at 10 m/s ----

#[test]
fn experiment_1_cylinder_whose_surface_is_1_5_m_away_leaves_the_path_unchanged() {
    let (o, p) = obstacle(exp1(), 0);
    assert_eq!(p.side, PassSide::None, "{p:?}");
    assert_unchanged(o);
}

#[test]
fn experiment_1_box_is_side_stepped_to_the_right_by_4_to_7_m_at_constant_altitude() {
    assert_box_side_stepped_right(exp1(), 1);
}

#[test]
fn experiment_1_lying_cylinder_is_climbed_over_by_5_to_8_m() {
    let (o, p) = obstacle(exp1(), 2);
    assert_eq!(p.side, PassSide::Over, "{p:?}");
    assert!(
        (5.0..=8.0).contains(&o.max_vertical_offset_m),
        "climb {:.2} m",
        o.max_vertical_offset_m
    );
    assert!(
        o.max_sideways_offset_m <= 0.5,
        "moved {:.2} m sideways",
        o.max_sideways_offset_m
    );
}

#[test]
fn experiment_1_symmetric_pair_is_flown_straight_through() {
    assert_pair_flown_straight_through(exp1(), [3, 4]);
}

#[test]
fn experiment_1_has_no_collision_and_a_clearance_of_at_least_0_8_d0() {
    assert_safe(exp1());
}

#[test]
fn experiment_1_path_is_smooth_with_one_reversal_per_obstacle_in_the_way() {
    assert_smooth(exp1());
}

// ---- Experiment 2 (Fig. 7): the head-on box at 5 to 20 m/s ----

#[test]
fn experiment_2_box_is_avoided_at_5_mps() {
    assert_safe(exp2(0));
}

#[test]
fn experiment_2_box_is_avoided_at_10_mps() {
    assert_safe(exp2(1));
}

#[test]
fn experiment_2_box_is_avoided_at_15_mps() {
    assert_safe(exp2(2));
}

/// At 20 m/s the box is avoided: no collision and a clearance of at least
/// 0.8 d0. The GME itself is not kept within 50 m, and cannot be: the paper's
/// drone climbs 10 m first, so the GME is about 80 m ahead when the drone sets
/// off, and at the 25 m/s speed limit the drone gains at most 5 m/s on it;
/// the report shows the run as "GME lost" with that reason. What the vehicle
/// can do is asserted instead: it closes on the GME over the run.
#[test]
fn experiment_2_box_is_avoided_at_20_mps() {
    let r = exp2(3);
    let m = &r.metrics;
    assert!(!m.collided, "collided at {:?} s", m.first_collision_s);
    let c = m.min_clearance_m.expect("a scene with obstacles");
    assert!(c >= 0.8 * D0_M, "min clearance {c:.2} m < 0.8 d0");
    let log = &r.log;
    let gap = |row: &escapefield_sim::log::LogRow| (row.follow_m - row.pos_m).length();
    let climbed = log
        .rows
        .iter()
        .find(|row| row.pos_m.z >= r.scenario().drone.min_altitude_m - 0.5)
        .expect("the climb ends");
    let last = log.rows.last().expect("rows");
    assert!(
        gap(last) < gap(climbed) - 10.0,
        "the drone did not close on the GME: {:.1} m behind after the climb, {:.1} m at the end",
        gap(climbed),
        gap(last)
    );
}

/// The paper: the turn starts farther from the box the faster the GME. It
/// does from 5 to 10 m/s. From 10 m/s on, the drone (still catching up with
/// the GME at about 20 m/s) would have to start turning farther out than its
/// 40 m lidar sees, so it turns as soon as the lidar shows the box's edges:
/// the sensor, not the speed, sets the turn start, and it cannot grow any more
/// (the report's claims table shows this claim as not reproduced, with that
/// reason). What the vehicle can do is asserted: farther out at 10 than at
/// 5 m/s, and at 15 and 20 m/s no nearer than at 10 m/s but for the distance
/// flown in the vehicle's reaction (15 %).
#[test]
fn experiment_2_turn_starts_farther_out_at_10_than_at_5_mps_and_at_the_sensor_horizon_above() {
    let d: Vec<f64> = (0..4)
        .map(|k| {
            exp2(k).metrics.obstacles[0]
                .turn_start_distance_m
                .unwrap_or_else(|| panic!("{}: no turn start", EXP2_FILES[k]))
        })
        .collect();
    assert!(
        d[1] > d[0] + 5.0,
        "turn starts {:.1} m out at 10 m/s, {:.1} m at 5 m/s (all: {d:?})",
        d[1],
        d[0]
    );
    for k in 2..4 {
        assert!(
            d[k] >= 0.85 * d[1],
            "turn starts {:.1} m out at {}, nearer than the horizon-limited {:.1} m at 10 m/s (all: {d:?})",
            d[k],
            EXP2_FILES[k],
            d[1]
        );
    }
}

// ---- Experiment 3 (Fig. 8): an intruder head-on at 3 m/s, GME at 5 m/s ----

#[test]
fn experiment_3_intruder_is_side_stepped_horizontally() {
    let r = exp3();
    let (o, p) = obstacle(r, 0);
    assert!(
        matches!(p.side, PassSide::Left | PassSide::Right),
        "went {:?}",
        p.side
    );
    assert!(
        o.max_vertical_offset_m <= 0.5,
        "altitude changed by {:.2} m",
        o.max_vertical_offset_m
    );
    assert_safe(r);
}

#[test]
fn experiment_3_turn_starts_farther_from_the_intruder_closing_at_8_mps_than_from_it_held_still() {
    let flying = exp3().metrics.obstacles[0].turn_start_distance_m;
    let still = exp3_intruder_held_still().metrics.obstacles[0].turn_start_distance_m;
    let (flying, still) = (
        flying.expect("a turn start, intruder flying"),
        still.expect("a turn start, intruder held still"),
    );
    assert!(
        flying > still,
        "turn starts {flying:.2} m out closing at 8 m/s, {still:.2} m at 5 m/s"
    );
}

// ---- Section IV-B (Fig. 9): the escape force's part of the comparison, GME at 5 m/s ----

#[test]
fn comparison_escape_force_flies_straight_between_the_symmetric_pair() {
    assert_pair_flown_straight_through(comparison(), [0, 1]);
}

#[test]
fn comparison_escape_force_side_steps_the_box_to_the_right_by_4_to_7_m_at_constant_altitude() {
    assert_box_side_stepped_right(comparison(), 2);
}

#[test]
fn comparison_escape_force_has_no_collision_and_a_clearance_of_at_least_0_8_d0() {
    assert_safe(comparison());
}

#[test]
fn comparison_escape_force_path_is_smooth_with_one_reversal_for_the_box() {
    assert_smooth(comparison());
}
