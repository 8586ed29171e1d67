//! The paper's claims about the escape-force method, one test each, on the
//! scenario files of `scenarios/paper/` with the lidar as the sensor. Each
//! asserts its claim through the report's own evaluation
//! (`escapefield_report::claims`, the claims table of `escapefield paper`),
//! so that a threshold is defined once; the claims that compare methods are
//! measured in that table, not here. Claims 2.4 and 2.5 do not reproduce
//! (the report says why): their tests are named for the part that does.
//!
//! "Went right/over" is the way the drone went round an obstacle: its track
//! offset when it passed the obstacle's centre
//! (`escapefield_report::passage`). Each scenario is flown once per test
//! binary and shared by the tests that need it.

use std::path::PathBuf;
use std::sync::OnceLock;

use escapefield_onboard::planner::PlannerKind;
use escapefield_report::claims::{
    comparison_escape_claims, exp1_claims, exp2_claims, exp3_claims, turn_start_step, Claim,
    RunFacts, CLEARANCE, NO_COLLISION,
};
use escapefield_report::experiments::{
    ExperimentId, RunSpec, Variant, COMPARISON_FILE, EXP1_FILE, EXP2_FILES, EXP3_FILE,
};
use escapefield_report::runs::{fly, PaperRun, ScenarioSource};
use escapefield_scenario::SensorKind;

/// The accepted clearance of every paper scenario, m.
const D0_M: f64 = 1.0;

fn scenarios_dir() -> ScenarioSource {
    ScenarioSource::Dir(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join("paper"),
    )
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

/// Claim `id` of the report's evaluation, from the runs of its experiment.
fn claim(id: &str) -> Claim {
    let claims = match id.split('.').next() {
        Some("1") => exp1_claims(&RunFacts::of(exp1())),
        Some("2") => {
            let runs: Vec<RunFacts<'_>> = (0..EXP2_FILES.len())
                .map(|k| RunFacts::of(exp2(k)))
                .collect();
            exp2_claims(&runs)
        }
        Some("3") => exp3_claims(
            &RunFacts::of(exp3()),
            &RunFacts::of(exp3_intruder_held_still()),
        ),
        Some("4") => comparison_escape_claims(&RunFacts::of(comparison())),
        _ => panic!("no experiment for claim {id}"),
    }
    .unwrap_or_else(|e| panic!("claim {id}: {e}"));
    claims
        .into_iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no claim {id}"))
}

/// Claim `id` reproduced, or its reason and numbers.
fn assert_reproduced(id: &str) {
    let c = claim(id);
    assert!(
        c.reproduced,
        "claim {} ({}) not reproduced: {}\nexpected: {}\nmeasured: {}",
        c.id,
        c.title,
        c.reason.as_deref().unwrap_or("?"),
        c.expected,
        c.measured
    );
}

/// The named condition `name` of claim `id` met, or the claim's reason and numbers.
fn assert_met(id: &str, name: &str) {
    let c = claim(id);
    assert_eq!(
        c.met(name),
        Some(true),
        "claim {} ({}): condition `{name}` not met: {}\nmeasured: {}",
        c.id,
        c.title,
        c.reason.as_deref().unwrap_or("?"),
        c.measured
    );
}

// ---- Experiment 1 (Fig. 6): shapes at 10 m/s ----

#[test]
fn experiment_1_cylinder_whose_surface_is_1_5_m_away_leaves_the_path_unchanged() {
    assert_reproduced("1.1");
}

#[test]
fn experiment_1_box_is_side_stepped_to_the_right_by_4_to_7_m_at_constant_altitude() {
    assert_reproduced("1.2");
}

#[test]
fn experiment_1_lying_cylinder_is_climbed_over_by_5_to_8_m() {
    assert_reproduced("1.3");
}

#[test]
fn experiment_1_symmetric_pair_is_flown_straight_through() {
    assert_reproduced("1.4");
}

#[test]
fn experiment_1_has_no_collision_a_clearance_of_at_least_0_8_d0_and_keeps_the_gme() {
    assert_reproduced("1.5");
}

#[test]
fn experiment_1_path_is_smooth_with_one_reversal_per_obstacle_in_the_way() {
    assert_reproduced("1.6");
}

// ---- Experiment 2 (Fig. 7): the head-on box at 5 to 20 m/s ----

#[test]
fn experiment_2_box_is_avoided_at_5_mps() {
    assert_reproduced("2.1");
}

#[test]
fn experiment_2_box_is_avoided_at_10_mps() {
    assert_reproduced("2.2");
}

#[test]
fn experiment_2_box_is_avoided_at_15_mps() {
    assert_reproduced("2.3");
}

/// Claim 2.4, "the box is avoided at 20 m/s", does not reproduce: the GME is
/// not kept within 50 m, and cannot be (the paper's drone climbs 10 m first,
/// so the GME is about 80 m ahead when the drone sets off; the report says
/// so). Asserted are the claim's other two conditions, no collision and a
/// clearance of at least 0.8 d0; that the drone follows at the speed it can
/// stop from within its lidar's range (`[shield] range_speed`, 20.6 m/s,
/// which gains only 0.6 m/s on the GME), not faster; and that with that
/// rule off, at the 25 m/s speed limit, it closes on the GME by more than
/// 10 m over the run and passes the box all the same.
#[test]
fn experiment_2_box_is_passed_without_collision_with_a_clearance_of_at_least_0_8_d0_at_20_mps_at_the_range_speed(
) {
    assert_met("2.4", NO_COLLISION);
    assert_met("2.4", CLEARANCE);
    use escapefield_sim::log::{LogRow, RunLog};
    fn gap(row: &LogRow) -> f64 {
        (row.follow_m - row.pos_m).length()
    }
    /// The gap to the follow point when the climb ends, and the rows from then on.
    fn climbed(log: &RunLog, min_altitude_m: f64) -> (f64, &[LogRow]) {
        let row = log
            .rows
            .iter()
            .position(|row| row.pos_m.z >= min_altitude_m - 0.5)
            .expect("the climb ends");
        (gap(&log.rows[row]), &log.rows[row..])
    }
    fn top_speed(rows: &[LogRow]) -> f64 {
        rows.iter()
            .map(|r| r.vel_mps.truncate().length())
            .fold(0.0, f64::max)
    }
    let r = exp2(3);
    let s = r.scenario();
    assert!(s.shield.range_speed && !s.shield.enabled);
    let range_mps = s
        .onboard()
        .pilot_config(Default::default())
        .shield
        .max_speed_in_range_mps(s.drone.radius_m, 1.0 / s.drone.control_rate_hz);
    let (_, after) = climbed(&r.log, s.drone.min_altitude_m);
    let top = top_speed(after);
    assert!(
        top <= range_mps + 1.0,
        "flew at {top:.2} m/s, the range speed is {range_mps:.2} m/s"
    );

    let mut alone = s.clone();
    alone.shield.range_speed = false;
    let log = escapefield_sim::run(&alone, PlannerKind::Escape).expect("run");
    let (gap_climbed, after) = climbed(&log, s.drone.min_altitude_m);
    let last = log.rows.last().expect("rows");
    assert!(log.collision.is_none(), "{:?}", log.collision);
    assert!(top_speed(after) > range_mps + 1.0);
    assert!(
        gap(last) < gap_climbed - 10.0,
        "the drone did not close on the GME: {gap_climbed:.1} m behind after the climb, {:.1} m at the end",
        gap(last)
    );
}

/// Claim 2.5, "the turn starts farther from the box the faster the GME",
/// holds from 5 to 10 m/s only. From 10 m/s on, the drone (still catching up
/// with the GME at about 20 m/s) would have to start turning farther out than
/// its 40 m lidar sees, so it turns as soon as the lidar shows the box's
/// edges: the sensor, not the speed, sets the turn start (the report shows
/// the claim as not reproduced, with that reason). Asserted: the claim's
/// step from 5 to 10 m/s, and at 15 and 20 m/s a turn start at least 85 %
/// as far out as at 10 m/s (the distance flown in the vehicle's reaction).
#[test]
fn experiment_2_turn_starts_farther_out_at_10_than_at_5_mps_and_at_15_and_20_mps_at_least_85_percent_as_far_as_at_10(
) {
    assert_met("2.5", &turn_start_step(5.0, 10.0));
    let d: Vec<f64> = (0..4)
        .map(|k| {
            exp2(k).metrics.obstacles[0]
                .turn_start_distance_m
                .unwrap_or_else(|| panic!("{}: no turn start", EXP2_FILES[k]))
        })
        .collect();
    for k in 2..4 {
        assert!(
            d[k] >= 0.85 * d[1],
            "turn starts {:.1} m out at {}, nearer than 85 % of the {:.1} m at 10 m/s (all: {d:?})",
            d[k],
            EXP2_FILES[k],
            d[1]
        );
    }
}

/// Why claim 2.5 stops at 10 m/s, measured: at 10, 15 and 20 m/s the
/// drone, still catching up after its climb, closes at 18 to 23 m/s whatever
/// the GME's speed, and its side-step is commanded within two lidar scans
/// (0.25 s) of the box coming within the lidar's 40 m, more than 30 m from
/// it: no rule could start it earlier on what the sensor shows.
#[test]
fn experiment_2_side_step_starts_at_first_sight_from_10_mps_on() {
    for (k, file) in EXP2_FILES.iter().enumerate().skip(1) {
        let start = RunFacts::of(exp2(k))
            .side_step_start
            .unwrap_or_else(|| panic!("{file}: no head-on side-step"));
        let after = start
            .after_in_range_s
            .unwrap_or_else(|| panic!("{file}: the box was never out of range"));
        assert!(
            after <= 0.25 && start.clearance_m > 30.0,
            "{file}: side-step {after:.2} s after first sight, {:.1} m from the box",
            start.clearance_m
        );
    }
}

// ---- Experiment 3 (Fig. 8): an intruder head-on at 3 m/s, GME at 5 m/s ----

#[test]
fn experiment_3_intruder_is_side_stepped_horizontally() {
    assert_reproduced("3.1");
}

#[test]
fn experiment_3_turn_starts_farther_from_the_intruder_closing_at_8_mps_than_from_it_held_still() {
    assert_reproduced("3.2");
}

// ---- Section IV-B (Fig. 9): the escape force's part of the comparison, GME at 5 m/s ----

#[test]
fn comparison_escape_force_flies_straight_between_the_symmetric_pair() {
    assert_reproduced("4.1");
}

#[test]
fn comparison_escape_force_side_steps_the_box_to_the_right_by_4_to_7_m_at_constant_altitude() {
    assert_reproduced("4.2");
}

#[test]
fn comparison_escape_force_has_no_collision_a_clearance_of_at_least_0_8_d0_and_keeps_the_gme() {
    assert_reproduced("4.3");
}

#[test]
fn comparison_escape_force_path_is_smooth_with_one_reversal_for_the_box() {
    assert_reproduced("4.4");
}
