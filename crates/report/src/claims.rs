//! The claims table: every expectation the paper's experiments set,
//! the paper's words behind it, the number measured in our runs, and whether
//! it reproduced (with the reason when not). Everything is computed from the
//! runs; nothing here knows what a planner will do.
//!
//! Each claim is evaluated from [`RunFacts`], what the claims read of a run
//! (its scenario, metrics, passages and how far it got), by the function of
//! its experiment: [`exp1_claims`], [`exp2_claims`], [`exp3_claims`],
//! [`comparison_escape_claims`] and [`comparison_baseline_claims`].
//! [`evaluate_claims`] runs them all on the report's runs; the integration
//! tests (`tests/paper_claims.rs`) call them on the runs they fly, so the
//! thresholds below are the only ones.

use escapefield_eval::metrics::{GME_LOST_AFTER_CLIMB_S, GME_LOST_DISTANCE_M};
use escapefield_eval::{Metrics, ObstacleMetrics, PassSide};
use escapefield_onboard::planner::apf::ApfParams;
use escapefield_onboard::planner::{PlannerKind, CLIMB_DONE_WITHIN_M};
use escapefield_scenario::{GmeSpeed, MotionCfg, Scenario};
use escapefield_world::obstacles::World;
use glam::DVec3;

use crate::error::ReportError;
use crate::experiments::{
    ExperimentId, RunSpec, Variant, COMPARISON_FILE, EXP1_FILE, EXP2_FILES, EXP3_FILE,
};
use crate::fmt::{m, num2, opt_m};
use crate::passage::{passage, Passage};
use crate::runs::{PaperRun, Runs};

/// What the claims read of one run.
#[derive(Debug, Clone)]
pub struct RunFacts<'a> {
    /// The run's key (`<scenario>[-still]/<planner>`), for error messages.
    pub key: String,
    /// The scenario flown.
    pub scenario: &'a Scenario,
    /// Its metrics.
    pub metrics: &'a Metrics,
    /// How it passed each obstacle, in the scenario's order (see [`passage`]).
    pub passages: Vec<Passage>,
    /// The largest x the drone reached, m.
    pub max_x_m: f64,
    /// When the first head-on side-step started (see [`SideStepStart`]).
    pub side_step_start: Option<SideStepStart>,
    /// How far the drone was from the follow point when its climb ended
    /// (it first came within [`CLIMB_DONE_WITHIN_M`] of its minimum
    /// altitude), m.
    pub climb_gap_m: Option<f64>,
}

/// A side-step that began at most this long after its obstacle came within
/// the sensor's range began at first sight (two scans of the 10 Hz lidar), s.
const FIRST_SIGHT_S: f64 = 0.25;

/// Where the run's first head-on side-step started, from its log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideStepStart {
    /// The drone's clearance to the nearest obstacle then, m.
    pub clearance_m: f64,
    /// The drone's horizontal speed then, m/s.
    pub speed_mps: f64,
    /// How long after the nearest obstacle first came within the sensor's
    /// range, s (`None` if it never had been out of range).
    pub after_in_range_s: Option<f64>,
}

/// The first head-on side-step of `r`'s log, with how long after the nearest
/// obstacle came within `range_m` of the drone (radius `radius_m`) it began.
fn side_step_start(r: &PaperRun, radius_m: f64, range_m: f64) -> Option<SideStepStart> {
    use escapefield_onboard::planner::EscapeCase;
    let rows = &r.log.rows;
    let k = rows
        .iter()
        .position(|w| w.escape_case == EscapeCase::HeadOn)?;
    let row = &rows[k];
    let out_of_range = rows[..k]
        .iter()
        .rposition(|w| w.clearance_m + radius_m > range_m);
    let after_in_range_s = out_of_range
        .and_then(|j| rows.get(j + 1))
        .map(|w| row.t_s - w.t_s);
    Some(SideStepStart {
        clearance_m: row.clearance_m,
        speed_mps: row.vel_mps.truncate().length(),
        after_in_range_s,
    })
}

impl<'a> RunFacts<'a> {
    /// The facts of a finished run.
    pub fn of(r: &'a PaperRun) -> Self {
        let n = r.metrics.obstacles.len();
        let s = r.scenario();
        RunFacts {
            key: r.spec.key(),
            scenario: s,
            metrics: &r.metrics,
            passages: (0..n).map_while(|i| passage(&r.log, i)).collect(),
            max_x_m: r
                .log
                .rows
                .iter()
                .map(|row| row.pos_m.x)
                .fold(f64::NEG_INFINITY, f64::max),
            side_step_start: side_step_start(r, s.drone.radius_m, s.sensor.range_m),
            climb_gap_m: r
                .log
                .rows
                .iter()
                .find(|row| row.pos_m.z >= s.drone.min_altitude_m - CLIMB_DONE_WITHIN_M)
                .map(|row| (row.follow_m - row.pos_m).length()),
        }
    }

    /// The scenario flown.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }
}

/// Largest sideways or vertical track offset while abeam of an obstacle that
/// still counts as "no change of path", m.
pub const NO_CHANGE_M: f64 = 0.5;
/// Largest vertical track offset while abeam that counts as "no change of altitude", m.
pub const LEVEL_M: f64 = 0.5;
/// The box's side-step, as a range of the largest sideways offset abeam of it, m:
/// the paper reports 4 m; clearing its edge at y = -4 m by d0 with the airframe's
/// radius takes 5.3 m; a little overshoot is allowed.
pub const BOX_SIDESTEP_M: (f64, f64) = (4.0, 7.0);
/// The climb over the lying cylinder (the paper: 6 m), as a range of the largest
/// vertical offset abeam of it, m.
pub const CLIMB_OVER_M: (f64, f64) = (5.0, 8.0);
/// D-APF's climb over the box ("about 6 m"), as a range of the largest vertical
/// offset abeam of it, m.
pub const DAPF_CLIMB_M: (f64, f64) = (5.0, 8.0);
/// The smallest clearance accepted, as a fraction of d0 (the drone may dip a
/// little inside d0 while the escape force settles, never far).
pub const MIN_CLEARANCE_FRACTION_OF_D0: f64 = 0.8;

/// Whose claim it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimScope {
    /// A claim about the escape-force method alone (each has an integration test).
    EscapeAlone,
    /// A claim that compares methods, or about a baseline (measured and shown, not tested).
    Comparison,
}

impl ClaimScope {
    /// `escape force` or `comparison`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ClaimScope::EscapeAlone => "escape force",
            ClaimScope::Comparison => "comparison",
        }
    }
}

/// One row of the claims table.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Its number, `experiment.n` (e.g. `1.2`; the comparison is `4.n`).
    pub id: String,
    /// A short title, as a test would be named.
    pub title: String,
    /// The experiment it belongs to.
    pub experiment: ExperimentId,
    /// Whose claim it is.
    pub scope: ClaimScope,
    /// What the paper says (its words, quoted).
    pub paper: &'static str,
    /// The expectation, as a condition on measured numbers.
    pub expected: String,
    /// What we measured (numbers with units).
    pub measured: String,
    /// Whether the measurement meets the expectation.
    pub reproduced: bool,
    /// Why not, when it did not reproduce.
    pub reason: Option<String>,
    /// The named conditions and whether each was met (the parts of the
    /// safety claims, each step of a growth with speed); the other conditions
    /// count in `reproduced` and `reason` only.
    pub conditions: Vec<Condition>,
}

impl Claim {
    /// Whether its condition `name` was met; `None` when it has no such condition.
    pub fn met(&self, name: &str) -> Option<bool> {
        self.conditions
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.met)
    }
}

/// One named condition of a claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Its name: [`NO_COLLISION`], [`GME_KEPT`], [`CLEARANCE`], or
    /// [`turn_start_step`] of two speeds.
    pub name: String,
    /// Whether the run met it.
    pub met: bool,
}

/// The condition "no collision" of a safety claim.
pub const NO_COLLISION: &str = "no collision";
/// The condition "the GME kept" of a safety claim.
pub const GME_KEPT: &str = "GME kept";
/// The condition "the clearance at least 0.8 d0" of a safety claim.
pub const CLEARANCE: &str = "clearance at least 0.8 d0";

/// The condition of claim 2.5 that the turn starts farther out at `to_mps` than at `from_mps`.
pub fn turn_start_step(from_mps: f64, to_mps: f64) -> String {
    format!("turn start farther out at {to_mps:.0} than at {from_mps:.0} m/s")
}

/// What names a claim: its number, a short title, its experiment and scope, the paper's words.
struct Head {
    id: String,
    title: String,
    experiment: ExperimentId,
    scope: ClaimScope,
    paper: &'static str,
}

impl Head {
    fn new(
        id: &str,
        title: &str,
        experiment: ExperimentId,
        scope: ClaimScope,
        paper: &'static str,
    ) -> Self {
        Head {
            id: id.to_string(),
            title: title.to_string(),
            experiment,
            scope,
            paper,
        }
    }
}

/// Collects the failed conditions of one claim, and the named ones met or not.
#[derive(Debug, Default)]
struct Checks {
    failed: Vec<String>,
    named: Vec<Condition>,
}

impl Checks {
    /// Records `fail()` unless `ok`.
    fn check(&mut self, ok: bool, fail: impl FnOnce() -> String) {
        if !ok {
            self.failed.push(fail());
        }
    }

    /// Records the condition `name`, and `fail()` unless `ok`.
    fn check_named(&mut self, name: String, ok: bool, fail: impl FnOnce() -> String) {
        self.named.push(Condition { name, met: ok });
        self.check(ok, fail);
    }

    /// Records every failed condition of a safe, completed run: no collision,
    /// the GME kept, the clearance at least 0.8 d0.
    fn safe(&mut self, r: &RunFacts<'_>) {
        let mt = r.metrics;
        self.check_named(NO_COLLISION.to_string(), !mt.collided, || {
            collision_text(mt)
        });
        self.check_named(GME_KEPT.to_string(), !mt.gme_lost, || {
            format!("lost the GME at {:.1} s", mt.gme_lost_s.unwrap_or(0.0))
        });
        let floor = clearance_floor_m(r.scenario());
        self.check_named(
            CLEARANCE.to_string(),
            !mt.collided && mt.min_clearance_m.unwrap_or(f64::INFINITY) >= floor,
            || {
                format!(
                    "min clearance {} < 0.8 d0 = {}{}",
                    opt_m(mt.min_clearance_m),
                    m(floor),
                    nearest_obstacle_text(mt)
                )
            },
        );
    }

    /// The claim, reproduced when no condition failed; `note` is added to the reason.
    fn claim(self, head: Head, expected: String, measured: String, note: Option<String>) -> Claim {
        let Head {
            id,
            title,
            experiment,
            scope,
            paper,
        } = head;
        let reproduced = self.failed.is_empty();
        let reason = (!reproduced).then(|| {
            let mut text = self.failed.join("; ");
            if let Some(n) = note {
                text.push_str(". ");
                text.push_str(&n);
            }
            text
        });
        Claim {
            id,
            title,
            experiment,
            scope,
            paper,
            expected,
            measured,
            reproduced,
            reason,
            conditions: self.named,
        }
    }
}

/// 0.8 d0, m.
fn clearance_floor_m(s: &Scenario) -> f64 {
    MIN_CLEARANCE_FRACTION_OF_D0 * s.drone.clearance_m
}

fn collision_text(mt: &Metrics) -> String {
    format!(
        "collided with {} at {:.2} s",
        mt.collision_with.as_deref().unwrap_or("?"),
        mt.first_collision_s.unwrap_or(0.0)
    )
}

/// ` (obstacle #i)`: the obstacle of the smallest clearance.
fn nearest_obstacle_text(mt: &Metrics) -> String {
    mt.obstacles
        .iter()
        .min_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m))
        .map(|o| format!(" (at obstacle #{})", o.index))
        .unwrap_or_default()
}

/// How a run ended, in a few words.
fn outcome_text(mt: &Metrics) -> String {
    if mt.collided {
        collision_text(mt)
    } else if mt.gme_lost {
        format!("lost the GME at {:.1} s", mt.gme_lost_s.unwrap_or(0.0))
    } else {
        "completed".to_string()
    }
}

/// Obstacle `i`'s metrics in a run and how the run passed it.
fn seen<'a>(r: &RunFacts<'a>, i: usize) -> Result<(&'a ObstacleMetrics, Passage), ReportError> {
    let missing = || ReportError::MissingObstacle {
        run: r.key.clone(),
        index: i,
    };
    let o = r.metrics.obstacles.get(i).ok_or_else(missing)?;
    let p = r.passages.get(i).copied().ok_or_else(missing)?;
    Ok((o, p))
}

/// `went right (-5.31 m sideways, +0.08 m up passing its centre); abeam at most
/// 5.31 m sideways / 0.08 m vertical; clearance 1.97 m; closest-approach side right`.
fn obstacle_text(p: &Passage, o: &ObstacleMetrics) -> String {
    let offsets = format!(
        "{} sideways, {} vertical",
        signed_m(p.sideways_m),
        signed_m(p.vertical_m)
    );
    let way = match p.side {
        PassSide::None => format!("went straight on ({offsets} passing its centre)"),
        PassSide::Ahead => format!("never passed it ({offsets} at the end)"),
        side => format!("went {side} ({offsets} passing its centre)"),
    };
    format!(
        "{way}; abeam at most {} sideways / {} vertical; clearance {}; closest-approach side {}",
        m(o.max_sideways_offset_m),
        m(o.max_vertical_offset_m),
        m(o.min_clearance_m),
        o.side
    )
}

/// A signed length: `+0.08 m`, `-5.31 m`, `0.00 m`.
fn signed_m(x_m: f64) -> String {
    if x_m.abs() < 0.005 {
        m(0.0)
    } else {
        format!("{x_m:+.2} m")
    }
}

/// Checks that the path did not change abeam of `o`.
fn check_no_change(c: &mut Checks, o: &ObstacleMetrics) {
    c.check(o.max_sideways_offset_m <= NO_CHANGE_M, || {
        format!(
            "moved {} sideways abeam of #{} (> {})",
            m(o.max_sideways_offset_m),
            o.index,
            m(NO_CHANGE_M)
        )
    });
    c.check(o.max_vertical_offset_m <= NO_CHANGE_M, || {
        format!(
            "moved {} vertically abeam of #{} (> {})",
            m(o.max_vertical_offset_m),
            o.index,
            m(NO_CHANGE_M)
        )
    });
}

fn check_side(c: &mut Checks, p: &Passage, i: usize, wanted: &[PassSide]) {
    c.check(wanted.contains(&p.side), || {
        let names: Vec<&str> = wanted
            .iter()
            .map(|w| match w {
                PassSide::None => "straight on",
                w => w.as_str(),
            })
            .collect();
        let went = match p.side {
            PassSide::None => "went straight on past".to_string(),
            PassSide::Ahead => "never passed".to_string(),
            side => format!("went {side} of"),
        };
        format!("{went} #{i}, not {}", names.join(" or "))
    });
}

fn check_range(c: &mut Checks, what: &str, x: f64, (lo, hi): (f64, f64)) {
    c.check((lo..=hi).contains(&x), || {
        format!("{what} {} outside {} to {}", m(x), m(lo), m(hi))
    });
}

/// The GME's speed of a scenario, m/s (its first profile point for a profile).
pub fn gme_speed_mps(s: &Scenario) -> f64 {
    match &s.gme.speed {
        GmeSpeed::Constant(v) => *v,
        GmeSpeed::Profile(p) => p.first().map_or(0.0, |&(_, v)| v),
    }
}

/// The drone's closing speed on obstacle `i` at t = 0 when flying at the GME's
/// speed along +x, m/s.
fn closing_speed_mps(s: &Scenario, i: usize) -> f64 {
    let v_obs = match s.obstacles.get(i).map(|o| &o.motion) {
        Some(MotionCfg::Velocity(v)) => *v,
        _ => DVec3::ZERO,
    };
    gme_speed_mps(s) - v_obs.x
}

/// The sideways offset that clears a box's edge at `y_lo` by d0 with the airframe's radius, m.
fn needed_right_m(s: &Scenario, i: usize) -> f64 {
    let (lo, _) = World::new(s).bounds(i);
    -lo.y + s.drone.radius_m + s.drone.clearance_m
}

/// The climb that clears an obstacle's top by d0 with the airframe's radius, m.
fn needed_climb_m(s: &Scenario, i: usize) -> f64 {
    let (_, hi) = World::new(s).bounds(i);
    hi.z + s.drone.radius_m + s.drone.clearance_m - s.drone.min_altitude_m
}

/// Every claim, in the paper's order, computed from the runs.
pub fn evaluate_claims(runs: &Runs) -> Result<Vec<Claim>, ReportError> {
    use ExperimentId::{Comparison, Exp1, Exp2, Exp3};
    let facts = |spec: RunSpec| runs.get(&spec).map(RunFacts::of);
    let escape = |e, file| facts(RunSpec::new(e, file, PlannerKind::Escape));
    let mut claims = exp1_claims(&escape(Exp1, EXP1_FILE)?)?;
    let exp2 = EXP2_FILES
        .iter()
        .map(|file| escape(Exp2, file))
        .collect::<Result<Vec<_>, _>>()?;
    claims.extend(exp2_claims(&exp2)?);
    let still = facts(RunSpec {
        variant: Variant::ObstaclesStill,
        ..RunSpec::new(Exp3, EXP3_FILE, PlannerKind::Escape)
    })?;
    claims.extend(exp3_claims(&escape(Exp3, EXP3_FILE)?, &still)?);
    let esc = escape(Comparison, COMPARISON_FILE)?;
    claims.extend(comparison_escape_claims(&esc)?);
    let dapf = facts(RunSpec::new(Comparison, COMPARISON_FILE, PlannerKind::Dapf))?;
    let apf = facts(RunSpec::new(Comparison, COMPARISON_FILE, PlannerKind::Apf))?;
    claims.extend(comparison_baseline_claims(&esc, &dapf, &apf)?);
    Ok(claims)
}

/// Claims 1.1 to 1.6, from the escape planner's run of experiment 1.
pub fn exp1_claims(r: &RunFacts<'_>) -> Result<Vec<Claim>, ReportError> {
    use ClaimScope::EscapeAlone;
    use ExperimentId::Exp1;
    let s = r.scenario();
    let mut out = Vec::new();

    let (o, p) = seen(r, 0)?;
    let mut c = Checks::default();
    check_side(&mut c, &p, o.index, &[PassSide::None]);
    check_no_change(&mut c, o);
    out.push(c.claim(
        Head::new(
            "1.1",
            "no change of path past the cylinder whose surface is 1.5 m away",
            Exp1,
            EscapeAlone,
            "The drone does not change its path when passing the first cylindrical object as the \
         displacement between the drone and the cylinder's surface is greater than 1 m.",
        ),
        format!("upright cylinder #0 beside the path: offsets abeam ≤ {NO_CHANGE_M} m"),
        obstacle_text(&p, o),
        None,
    ));

    let (o, p) = seen(r, 1)?;
    let c = box_side_step_checks(&p, o);
    out.push(c.claim(
        Head::new(
            "1.2",
            "the box is side-stepped to the right by 4 to 7 m at constant altitude",
            Exp1,
            EscapeAlone,
            "The drone automatically selects to change its horizontal direction in the Y-axis to \
         avoid the bridge-shaped flat surface.",
        ),
        format!(
            "box #1: passed right (-y); sideways offset {} to {} m ({} clears its edge by d0); \
             vertical ≤ {LEVEL_M} m",
            BOX_SIDESTEP_M.0,
            BOX_SIDESTEP_M.1,
            m(needed_right_m(s, 1))
        ),
        obstacle_text(&p, o),
        None,
    ));

    let (o, p) = seen(r, 2)?;
    let mut c = Checks::default();
    check_side(&mut c, &p, o.index, &[PassSide::Over]);
    check_range(&mut c, "climb", o.max_vertical_offset_m, CLIMB_OVER_M);
    c.check(o.max_sideways_offset_m <= NO_CHANGE_M, || {
        format!(
            "moved {} sideways (> {NO_CHANGE_M} m)",
            m(o.max_sideways_offset_m)
        )
    });
    out.push(c.claim(
        Head::new(
            "1.3",
            "the lying cylinder is climbed over by 5 to 8 m",
            Exp1,
            EscapeAlone,
            "Similarly, the drone chooses changing of its vertical direction when encountering the \
         curved surface bridge."),
        format!(
            "lying cylinder #2: passed over; climb {} to {} m ({} clears its top by d0); \
             sideways ≤ {NO_CHANGE_M} m",
            CLIMB_OVER_M.0,
            CLIMB_OVER_M.1,
            m(needed_climb_m(s, 2))
        ),
        obstacle_text(&p, o),
        None,
    ));

    let ((a, pa), (b, pb)) = (seen(r, 3)?, seen(r, 4)?);
    let mut c = Checks::default();
    check_side(&mut c, &pa, a.index, &[PassSide::None]);
    check_side(&mut c, &pb, b.index, &[PassSide::None]);
    check_no_change(&mut c, a);
    check_no_change(&mut c, b);
    let floor = clearance_floor_m(s);
    for o in [a, b] {
        c.check(o.min_clearance_m >= floor, || {
            format!(
                "clearance {} to #{} < 0.8 d0",
                m(o.min_clearance_m),
                o.index
            )
        });
    }
    out.push(c.claim(
        Head::new(
            "1.4",
            "straight through the symmetric pair",
            Exp1,
            EscapeAlone,
            "Finally, the drone successfully follows the GME without changing its path in the \
         presence of symmetrical obstacles.",
        ),
        format!(
            "symmetric pair #3, #4: offsets abeam ≤ {NO_CHANGE_M} m; clearance ≥ 0.8 d0 = {}",
            m(floor)
        ),
        format!(
            "#3: {}. #4: {}",
            obstacle_text(&pa, a),
            obstacle_text(&pb, b)
        ),
        None,
    ));

    out.push(safety_claim(
        "1.5",
        "no collision, clearance of at least 0.8 d0, GME kept",
        Exp1,
        r,
        "The simulation results confirm that the presented obstacle avoidance technique can \
         successfully avoid static and dynamic obstacles while following the GME.",
    ));
    out.push(smoothness_claim(
        "1.6",
        "a smooth path: one velocity reversal per obstacle in the way",
        Exp1,
        r,
        "The simulation results confirm that the presented obstacle avoidance generates a \
         smooth path without oscillations.",
    ));
    Ok(out)
}

/// No collision, GME kept, clearance ≥ 0.8 d0.
fn safety_claim(
    id: &str,
    title: &str,
    e: ExperimentId,
    r: &RunFacts<'_>,
    paper: &'static str,
) -> Claim {
    let mut c = Checks::default();
    c.safe(r);
    let mt = r.metrics;
    c.claim(
        Head::new(id, title, e, ClaimScope::EscapeAlone, paper),
        format!(
            "no collision, GME kept, min clearance ≥ 0.8 d0 = {}",
            m(clearance_floor_m(r.scenario()))
        ),
        format!(
            "{}; min clearance {}{}",
            outcome_text(mt),
            opt_m(mt.min_clearance_m),
            nearest_obstacle_text(mt)
        ),
        None,
    )
}

/// Number of obstacles of a run that block the follow track.
fn blockers(mt: &Metrics) -> u32 {
    mt.obstacles.iter().filter(|o| o.blocks_track).count() as u32
}

/// At most one velocity reversal per obstacle in the way.
fn smoothness_claim(
    id: &str,
    title: &str,
    e: ExperimentId,
    r: &RunFacts<'_>,
    paper: &'static str,
) -> Claim {
    let mt = r.metrics;
    let allowed = blockers(mt);
    let mut c = Checks::default();
    c.check(mt.oscillations <= allowed, || {
        format!(
            "{} reversals for {} obstacle(s) in the way",
            mt.oscillations, allowed
        )
    });
    c.claim(
        Head::new(id, title, e, ClaimScope::EscapeAlone, paper),
        format!(
            "at most one velocity reversal per obstacle in the way (a clean side-step and \
             return counts 1): ≤ {allowed}"
        ),
        format!(
            "{} reversals ({} sideways, {} vertical); jerk RMS {:.2} m/s³",
            mt.oscillations, mt.sideways_reversals, mt.vertical_reversals, mt.jerk_rms_mps3
        ),
        None,
    )
}

/// The paper's words on avoiding the box at every speed (experiment 2).
const EXP2_AVOIDED: &str = "Unlike the existing obstacle avoidance techniques, the presented \
    collision avoidance technique can successfully avoid the obstacle while following GME at \
    high speeds.";

/// Time to move `dist_m` sideways from rest, accelerating at `accel_mps2` up
/// to `speed_mps` and holding it, s.
///
/// ```
/// use escapefield_report::claims::side_step_time_s;
/// // 5.8 m at up to 5 m/s with 5 m/s²: 1 s to reach 5 m/s (2.5 m), then 3.3 m at 5 m/s.
/// assert!((side_step_time_s(5.8, 5.0, 5.0) - 1.66).abs() < 1e-9);
/// // 1 m is covered before reaching 5 m/s: sqrt(2 * 1 / 5).
/// assert!((side_step_time_s(1.0, 5.0, 5.0) - 0.4f64.sqrt()).abs() < 1e-12);
/// ```
pub fn side_step_time_s(dist_m: f64, speed_mps: f64, accel_mps2: f64) -> f64 {
    let ramp_m = speed_mps * speed_mps / (2.0 * accel_mps2);
    if dist_m <= ramp_m {
        (2.0 * dist_m / accel_mps2).sqrt()
    } else {
        speed_mps / accel_mps2 + (dist_m - ramp_m) / speed_mps
    }
}

/// What the vehicle can physically do against the box of an experiment-2
/// scenario: the latest turn start that still clears it sideways, against
/// how far ahead the lidar sees it, and the distance to stop.
pub fn box_feasibility_text(s: &Scenario) -> String {
    let d = &s.drone;
    let v = gme_speed_mps(s);
    let side_m = needed_right_m(s, 0);
    let t_s = side_step_time_s(side_m, d.sideways_speed_mps, d.max_accel_mps2);
    let latest_m = v * t_s;
    let stop_m = v * v / (2.0 * d.max_accel_mps2);
    let verdict = if latest_m < s.sensor.range_m || stop_m < s.sensor.range_m {
        "the vehicle can do it"
    } else {
        "the vehicle cannot side-step in time, it must slow down"
    };
    format!(
        "Physically: a {} side-step at up to V_m = {} m/s with {} m/s² takes {t_s:.2} s, so at \
         {v:.0} m/s it must start at least {latest_m:.1} m before the box; the lidar sees it \
         {:.0} m ahead, and stopping from {v:.0} m/s takes {stop_m:.1} m: {verdict}",
        m(side_m),
        num2(d.sideways_speed_mps),
        num2(d.max_accel_mps2),
        s.sensor.range_m
    )
}

/// Why a run that lost the GME could not catch up: how far behind the
/// follow point its climb left it and how much faster than the GME it may
/// fly (its speed limit, or the range speed where `[shield] range_speed`
/// holds it to that); `None` for a run that kept the GME or has no climb.
pub fn catch_up_text(r: &RunFacts<'_>) -> Option<String> {
    let gap_m = r.climb_gap_m.filter(|_| r.metrics.gme_lost)?;
    let s = r.scenario();
    let v = gme_speed_mps(s);
    let pilot = s.onboard().pilot_config(Default::default());
    let range_mps = if pilot.shield.range_speed && !pilot.shield.enabled {
        pilot
            .shield
            .range_speed_for(&pilot.limits, pilot.limits.control_period_s())
    } else {
        f64::INFINITY
    };
    let (top_mps, why) = if range_mps < s.drone.max_speed_mps {
        (
            range_mps,
            "the speed it stops from within the lidar's range",
        )
    } else {
        (s.drone.max_speed_mps, "its speed limit")
    };
    let gain_mps = top_mps - v;
    let behind = format!(
        "Its climb left it {} behind the follow point, and it may fly at most {top_mps:.1} m/s \
         ({why})",
        m(gap_m)
    );
    Some(if gain_mps > 0.0 {
        format!(
            "{behind}, {gain_mps:.1} m/s faster than the GME: at least {:.0} s to come within \
             {GME_LOST_DISTANCE_M:.0} m, where the GME counts as lost from {GME_LOST_AFTER_CLIMB_S:.0} s \
             after the climb on",
            (gap_m - GME_LOST_DISTANCE_M).max(0.0) / gain_mps
        )
    } else {
        format!("{behind}, no faster than the GME: it cannot catch up")
    })
}

/// Claims 2.1 to 2.5, from the escape planner's runs of experiment 2, one
/// per speed in the order of [`EXP2_FILES`].
pub fn exp2_claims(runs: &[RunFacts<'_>]) -> Result<Vec<Claim>, ReportError> {
    use ExperimentId::Exp2;
    let mut out = Vec::new();
    let mut turns: Vec<(f64, Option<f64>)> = Vec::new();
    let mut latest: Vec<String> = Vec::new();
    let mut starts: Vec<String> = Vec::new();
    // The speeds at which the side-step began within a scan or two of first sight.
    let mut at_first_sight: Vec<f64> = Vec::new();
    let (mut latest_max_m, mut range_m) = (0.0_f64, f64::INFINITY);
    for (k, r) in runs.iter().enumerate() {
        let s = r.scenario();
        let v = gme_speed_mps(s);
        let (o, p) = seen(r, 0)?;
        turns.push((v, o.turn_start_distance_m));
        if let Some(st) = r.side_step_start {
            if st.after_in_range_s.is_some_and(|a| a <= FIRST_SIGHT_S) {
                at_first_sight.push(v);
            }
            starts.push(format!(
                "{v:.0} m/s: {} from it at {:.1} m/s{}",
                m(st.clearance_m),
                st.speed_mps,
                st.after_in_range_s.map_or(String::new(), |a| format!(
                    ", {a:.2} s after it came within range"
                ))
            ));
        }
        let t_s = side_step_time_s(
            needed_right_m(s, 0),
            s.drone.sideways_speed_mps,
            s.drone.max_accel_mps2,
        );
        latest.push(format!("{v:.0} m/s: {:.1} m", v * t_s));
        latest_max_m = latest_max_m.max(v * t_s);
        range_m = range_m.min(s.sensor.range_m);
        let mut c = Checks::default();
        c.safe(r);
        let head = Head::new(
            &format!("2.{}", k + 1),
            &format!("the box is avoided at {v:.0} m/s"),
            Exp2,
            ClaimScope::EscapeAlone,
            EXP2_AVOIDED,
        );
        let expected = format!(
            "at {v:.0} m/s: no collision, GME kept, min clearance ≥ 0.8 d0 = {}",
            m(clearance_floor_m(s))
        );
        let measured = format!("{}; {}", outcome_text(r.metrics), obstacle_text(&p, o));
        let why = match catch_up_text(r) {
            Some(t) => format!("{}. {t}", box_feasibility_text(s)),
            None => box_feasibility_text(s),
        };
        out.push(c.claim(head, expected, measured, Some(why)));
    }
    let mut c = Checks::default();
    for w in turns.windows(2) {
        let ((v0, d0), (v1, d1)) = (w[0], w[1]);
        let ok = matches!((d0, d1), (Some(a), Some(b)) if b > a);
        c.check_named(turn_start_step(v0, v1), ok, || match (d0, d1) {
            (_, None) => format!("no turn start at {v1:.0} m/s"),
            (None, Some(b)) => format!(
                "the turn starts {} out at {v1:.0} m/s, but there is none at {v0:.0} m/s",
                m(b)
            ),
            (Some(a), Some(b)) => format!(
                "the turn starts {} out at {v1:.0} m/s, not farther than {} at {v0:.0} m/s",
                m(b),
                m(a)
            ),
        });
    }
    let measured: Vec<String> = turns
        .iter()
        .map(|(v, d)| format!("{v:.0} m/s: {}", opt_m(*d)))
        .collect();
    out.push(
        c.claim(
            Head::new(
                &format!("2.{}", runs.len() + 1),
                "the turn starts farther from the box the faster the GME",
                Exp2,
                ClaimScope::EscapeAlone,
                "The drone automatically selects the escape force activation point based on the \
         velocity and the turning distance from the obstacle increases for higher drone speeds.",
            ),
            "the turn-start distance (clearance to the box when the turn starts) grows from each \
         speed to the next"
                .to_string(),
            measured.join(", "),
            Some(format!(
                "Physically, the latest turn start that still clears the box sideways grows \
                 with the speed ({}); the lidar sees {:.0} m ahead{}. The side-step was \
                 commanded ({}); the turn start is where the drone last was 0.2 m or less off \
                 the track toward its side, the vehicle's lag later{}",
                latest.join(", "),
                range_m,
                if latest_max_m < range_m {
                    ", so the vehicle can do it at every speed"
                } else {
                    ""
                },
                if starts.is_empty() {
                    "never".to_string()
                } else {
                    starts.join("; ")
                },
                match at_first_sight.as_slice() {
                    [] => String::new(),
                    speeds => format!(
                        ". At {} m/s the side-step began within {FIRST_SIGHT_S} s of the box \
                         coming within range: there the sensor's range, not the activation rule, \
                         sets where it starts",
                        speeds
                            .iter()
                            .map(|v| format!("{v:.0}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                }
            )),
        ),
    );
    Ok(out)
}

/// Claims 3.1 and 3.2, from the escape planner's runs of experiment 3 as
/// written (`r`) and with the intruder held still (`still`).
pub fn exp3_claims(r: &RunFacts<'_>, still: &RunFacts<'_>) -> Result<Vec<Claim>, ReportError> {
    use ExperimentId::Exp3;
    let (o, p) = seen(r, 0)?;
    let mut out = Vec::new();

    let mut c = Checks::default();
    check_side(&mut c, &p, o.index, &[PassSide::Left, PassSide::Right]);
    c.check(o.max_vertical_offset_m <= LEVEL_M, || {
        format!(
            "altitude changed by {} (> {LEVEL_M} m)",
            m(o.max_vertical_offset_m)
        )
    });
    c.safe(r);
    out.push(c.claim(
        Head::new(
            "3.1",
            "the intruder is side-stepped horizontally",
            Exp3,
            ClaimScope::EscapeAlone,
            "The drone changes its horizontal direction to avoid the obstacle.",
        ),
        format!(
            "intruder #0: passed left or right; vertical ≤ {LEVEL_M} m; no collision; clearance ≥ \
             0.8 d0 = {}",
            m(clearance_floor_m(r.scenario()))
        ),
        format!("{}; {}", outcome_text(r.metrics), obstacle_text(&p, o)),
        None,
    ));

    let (os, _) = seen(still, 0)?;
    let (v_moving, v_still) = (
        closing_speed_mps(r.scenario(), 0),
        closing_speed_mps(still.scenario(), 0),
    );
    let mut c = Checks::default();
    c.check(
        matches!((o.turn_start_distance_m, os.turn_start_distance_m), (Some(a), Some(b)) if a > b),
        || {
            format!(
                "the turn starts {} out closing at {v_moving:.0} m/s, not farther than {} at \
                 {v_still:.0} m/s",
                opt_m(o.turn_start_distance_m),
                opt_m(os.turn_start_distance_m)
            )
        },
    );
    let ratio = match (o.turn_start_distance_m, os.turn_start_distance_m) {
        (Some(a), Some(b)) if b > 0.0 => format!(
            " ({:.2} times; closing speeds {:.2} times)",
            a / b,
            v_moving / v_still.max(f64::EPSILON)
        ),
        _ => String::new(),
    };
    out.push(c.claim(
        Head::new(
            "3.2",
            "the turn start follows from the relative velocity",
            Exp3,
            ClaimScope::EscapeAlone,
            "The path initial turning position is calculated automatically by using the relative \
         velocity of the drone and the obstacle.",
        ),
        format!(
            "the turn starts farther from the intruder closing at {v_moving:.0} m/s than from \
             the same sphere held still (closing at {v_still:.0} m/s)"
        ),
        format!(
            "{} closing at {v_moving:.0} m/s, {} at {v_still:.0} m/s{ratio}",
            opt_m(o.turn_start_distance_m),
            opt_m(os.turn_start_distance_m)
        ),
        None,
    ));
    Ok(out)
}

/// Whether the run collided with obstacle `i`.
fn hit(mt: &Metrics, i: usize) -> bool {
    mt.collision_with.as_deref() == Some(format!("obstacle {i}").as_str())
}

/// The far (largest-x) face of obstacles `ids` of a scenario, m.
fn far_x_m(s: &Scenario, ids: &[usize]) -> f64 {
    let world = World::new(s);
    ids.iter()
        .filter(|&&i| i < world.len())
        .map(|&i| world.bounds(i).1.x)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The escape force's claims of section IV-B, 4.1 to 4.4, from its run.
pub fn comparison_escape_claims(esc: &RunFacts<'_>) -> Result<Vec<Claim>, ReportError> {
    use ClaimScope::EscapeAlone;
    use ExperimentId::Comparison as Cmp;
    let s = esc.scenario();
    let floor = clearance_floor_m(s);
    let mut out = Vec::new();

    // 4.1 escape straight through the pair
    let ((a, pa), (b, pb)) = (seen(esc, 0)?, seen(esc, 1)?);
    let mut c = Checks::default();
    for (o, p) in [(a, &pa), (b, &pb)] {
        check_side(&mut c, p, o.index, &[PassSide::None]);
        check_no_change(&mut c, o);
        c.check(o.min_clearance_m >= floor, || {
            format!(
                "clearance {} to #{} < 0.8 d0",
                m(o.min_clearance_m),
                o.index
            )
        });
    }
    out.push(c.claim(
        Head::new(
            "4.1",
            "escape: straight through the symmetric pair",
            Cmp,
            EscapeAlone,
            "The proposed obstacle avoidance technique and the D-APF can avoid symmetrical \
         obstacles.",
        ),
        format!(
            "escape: straight between the pair #0, #1: offsets abeam ≤ {NO_CHANGE_M} m; clearance \
             ≥ 0.8 d0 = {}",
            m(floor)
        ),
        format!(
            "#0: {}. #1: {}",
            obstacle_text(&pa, a),
            obstacle_text(&pb, b)
        ),
        None,
    ));

    // 4.2 escape side-steps the box
    let (o, p) = seen(esc, 2)?;
    let c = box_side_step_checks(&p, o);
    out.push(c.claim(
        Head::new(
            "4.2",
            "escape: the box is side-stepped to the right by 4 to 7 m at constant altitude",
            Cmp,
            EscapeAlone,
            "The proposed obstacle avoidance technique chooses the shortest path by changing the \
         horizontal displacement to 4 m and follows the movement of the GME at 5 m/s.",
        ),
        format!(
            "escape: box #2 passed right; sideways offset {} to {} m (the paper: 4 m; {} clears \
             its edge by d0 with the airframe's radius); vertical ≤ {LEVEL_M} m",
            BOX_SIDESTEP_M.0,
            BOX_SIDESTEP_M.1,
            m(needed_right_m(s, 2))
        ),
        obstacle_text(&p, o),
        None,
    ));

    out.push(safety_claim(
        "4.3",
        "escape: no collision, clearance of at least 0.8 d0, GME kept",
        Cmp,
        esc,
        "The proposed obstacle avoidance technique ... follows the movement of the GME at 5 m/s \
         in the positive X-direction.",
    ));
    out.push(smoothness_claim(
        "4.4",
        "escape: a smooth path",
        Cmp,
        esc,
        "The proposed obstacle avoidance technique has smooth path compare to the D-APF as \
         shown in the enlarged section of Fig. 9.",
    ));

    Ok(out)
}

/// The claims of section IV-B that compare the escape force with D-APF and
/// the general APF, or are about those alone: 4.5 to 4.10.
pub fn comparison_baseline_claims(
    esc: &RunFacts<'_>,
    dapf: &RunFacts<'_>,
    apf: &RunFacts<'_>,
) -> Result<Vec<Claim>, ReportError> {
    use ClaimScope::Comparison;
    use ExperimentId::Comparison as Cmp;
    let s = esc.scenario();
    let pair_end_x = far_x_m(s, &[0, 1]);
    let mut out = Vec::new();

    // 4.5 D-APF passes the pair
    let ((da, _), (db, _)) = (seen(dapf, 0)?, seen(dapf, 1)?);
    let mut c = Checks::default();
    for i in [0, 1] {
        c.check(!hit(dapf.metrics, i), || collision_text(dapf.metrics));
    }
    let dapf_x = dapf.max_x_m;
    c.check(dapf_x > pair_end_x, || {
        format!(
            "never got past the pair (x ≤ {:.1} m; the pair ends at x = {pair_end_x:.1} m)",
            dapf_x
        )
    });
    out.push(c.claim(
        Head::new(
            "4.5",
            "D-APF passes the symmetric pair",
            Cmp,
            Comparison,
            "The proposed obstacle avoidance technique and the D-APF can avoid symmetrical \
         obstacles.",
        ),
        format!("D-APF: past the pair (x > {pair_end_x:.1} m) without touching it"),
        format!(
            "reached x = {dapf_x:.1} m; clearance {} to #0, {} to #1",
            m(da.min_clearance_m),
            m(db.min_clearance_m)
        ),
        None,
    ));

    // 4.6 D-APF climbs about 6 m over the box
    let (o, p) = seen(dapf, 2)?;
    let mut c = Checks::default();
    check_side(&mut c, &p, o.index, &[PassSide::Over]);
    check_range(&mut c, "climb", o.max_vertical_offset_m, DAPF_CLIMB_M);
    out.push(c.claim(
        Head::new(
            "4.6",
            "D-APF climbs about 6 m over the box",
            Cmp,
            Comparison,
            "The D-APF changes its vertical direction and achieves 6 m of displacement from the \
         original path to avoid the bridge-shaped obstacle."),
        format!(
            "D-APF: box #2 passed over; climb {} to {} m ({} clears its top by d0)",
            DAPF_CLIMB_M.0,
            DAPF_CLIMB_M.1,
            m(needed_climb_m(s, 2))
        ),
        format!("{}; {}", outcome_text(dapf.metrics), obstacle_text(&p, o)),
        Some(
            "Our D-APF is built from the paper's description of its ref. [20] (whose text is not \
             at hand, see docs/method.md), so its climb need not match the paper's"
                .to_string(),
        ),
    ));

    // 4.7 fewer oscillations than D-APF
    let (me, md) = (esc.metrics, dapf.metrics);
    let mut c = Checks::default();
    c.check(me.oscillations < md.oscillations, || {
        format!(
            "the escape reversed {} times ({} sideways, {} vertical), D-APF {} times ({} \
             sideways, {} vertical)",
            me.oscillations,
            me.sideways_reversals,
            me.vertical_reversals,
            md.oscillations,
            md.sideways_reversals,
            md.vertical_reversals
        )
    });
    let osc_note = (md.oscillations <= blockers(md)).then(|| {
        "Our D-APF climbs over and comes back down in one clean reversal, without the \
         oscillation the paper's D-APF shows: it is built from the paper's description of ref. \
         [20], whose text is not at hand"
            .to_string()
    });
    out.push(c.claim(
        Head::new(
            "4.7",
            "the escape force oscillates less than D-APF",
            Cmp,
            Comparison,
            "Similar to the general APFs, the D-APF produces some oscillations when the obstacles \
         are encountered.",
        ),
        "fewer velocity reversals for the escape force than for D-APF".to_string(),
        format!(
            "escape {}, D-APF {}{}",
            me.oscillations,
            md.oscillations,
            if md.collided { " (D-APF collided)" } else { "" }
        ),
        osc_note,
    ));

    // 4.8 lower jerk than D-APF
    let mut c = Checks::default();
    c.check(me.jerk_rms_mps3 < md.jerk_rms_mps3, || {
        format!(
            "the escape's RMS jerk {:.2} m/s³ is not below D-APF's {:.2} m/s³",
            me.jerk_rms_mps3, md.jerk_rms_mps3
        )
    });
    out.push(c.claim(
        Head::new(
            "4.8",
            "the escape force has a lower jerk than D-APF",
            Cmp,
            Comparison,
            "The proposed obstacle avoidance technique has smooth path compare to the D-APF.",
        ),
        "lower RMS jerk for the escape force than for D-APF".to_string(),
        format!(
            "escape {:.2} m/s³, D-APF {:.2} m/s³",
            me.jerk_rms_mps3, md.jerk_rms_mps3
        ),
        None,
    ));

    // 4.9 the general APF fails between the pair
    let ma = apf.metrics;
    let apf_x = apf.max_x_m;
    let stuck = apf_x <= pair_end_x;
    let hit_pair = hit(ma, 0) || hit(ma, 1);
    let ((aa, _), (ab, _)) = (seen(apf, 0)?, seen(apf, 1)?);
    let mut c = Checks::default();
    c.check(stuck || hit_pair, || {
        format!(
            "the APF got through the pair (clearance {} and {}) and reached x = {apf_x:.1} m; \
             then: {}",
            m(aa.min_clearance_m),
            m(ab.min_clearance_m),
            outcome_text(ma)
        )
    });
    let rho0 = apf_rho0_m(apf.scenario());
    let pair_clearance_m = aa.min_clearance_m.min(ab.min_clearance_m);
    let apf_note = (!stuck && !hit_pair).then(|| {
        if pair_clearance_m < rho0 {
            format!(
                "Both cylinders came within the APF's influence distance rho0 = {rho0:.1} m \
                 (clearance {}); on the centre line their sideways pushes cancel, and their \
                 backward parts did not outweigh the attraction toward the follow point moving \
                 ahead, so our textbook APF (Khatib 1986, parameters in the apf module) passed; \
                 the paper does not give its APF's parameters",
                m(pair_clearance_m)
            )
        } else {
            format!(
                "The pair stayed beyond the APF's influence distance rho0 = {rho0:.1} m \
                 (clearance {}), so the APF never felt it; the paper does not give its APF's \
                 parameters",
                m(pair_clearance_m)
            )
        }
    });
    out.push(c.claim(
        Head::new(
            "4.9",
            "the general APF fails at the symmetric pair",
            Cmp,
            Comparison,
            "The general APF fails to avoid symmetrical obstacles and to continue following the \
             GME.",
        ),
        format!(
            "general APF: collides with the pair or never gets past it (x ≤ {pair_end_x:.1} m)"
        ),
        format!(
            "reached x = {apf_x:.1} m; clearance {} to #0, {} to #1; {}",
            m(aa.min_clearance_m),
            m(ab.min_clearance_m),
            outcome_text(ma)
        ),
        apf_note,
    ));

    // 4.10 shorter path than D-APF
    let mut c = Checks::default();
    c.check(!me.collided && !md.collided, || {
        format!(
            "not comparable: {}",
            [(&"escape", me), (&"D-APF", md)]
                .iter()
                .filter(|(_, mt)| mt.collided)
                .map(|(n, mt)| format!("{n} {}", collision_text(mt)))
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    c.check(me.path_length_m < md.path_length_m, || {
        format!(
            "the escape flew {:.1} m, D-APF {:.1} m",
            me.path_length_m, md.path_length_m
        )
    });
    out.push(c.claim(
        Head::new(
            "4.10",
            "the escape force flies a shorter path than D-APF",
            Cmp,
            Comparison,
            "The D-APF ... adapts the drone altitude to prevent collisions while following the \
             GME, but the generated path is usually and unnecessarily longer.",
        ),
        "a shorter path for the escape force than for D-APF over the same run".to_string(),
        format!(
            "escape {:.1} m, D-APF {:.1} m",
            me.path_length_m, md.path_length_m
        ),
        None,
    ));
    Ok(out)
}

/// The APF's influence distance in a scenario (its `[planner.apf]` override or the default), m.
fn apf_rho0_m(s: &Scenario) -> f64 {
    s.planner
        .get("apf")
        .and_then(|t| t.get("rho0_m"))
        .and_then(|v| v.as_float())
        .unwrap_or(ApfParams::default().rho0_m)
}

/// How many claims reproduced, of how many, for one scope (or all with `None`).
pub fn tally(claims: &[Claim], scope: Option<ClaimScope>) -> (usize, usize) {
    let of_scope: Vec<&Claim> = claims
        .iter()
        .filter(|c| scope.is_none_or(|s| c.scope == s))
        .collect();
    (
        of_scope.iter().filter(|c| c.reproduced).count(),
        of_scope.len(),
    )
}

/// The checks of "the box is side-stepped to the right by 4 to 7 m at constant
/// altitude" (claims 1.2 and 4.2): the side, the sideways offset, the altitude.
fn box_side_step_checks(p: &Passage, o: &ObstacleMetrics) -> Checks {
    let mut c = Checks::default();
    check_side(&mut c, p, o.index, &[PassSide::Right]);
    check_range(
        &mut c,
        "sideways offset",
        o.max_sideways_offset_m,
        BOX_SIDESTEP_M,
    );
    c.check(o.max_vertical_offset_m <= LEVEL_M, || {
        format!(
            "altitude changed by {} (> {LEVEL_M} m)",
            m(o.max_vertical_offset_m)
        )
    });
    c
}

#[cfg(test)]
mod tests {
    //! The claims fed hand-made run facts: the verdict and the reason.

    use std::path::PathBuf;

    use super::*;

    /// A paper scenario of this repository.
    fn scenario(file: &str) -> Scenario {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/paper")
            .join(format!("{file}.toml"));
        escapefield_scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
    }

    /// An obstacle passed with these offsets and clearance.
    fn obstacle(
        index: usize,
        blocks: bool,
        sideways_m: f64,
        vertical_m: f64,
        clear_m: f64,
    ) -> ObstacleMetrics {
        ObstacleMetrics {
            index,
            shape: "box".to_string(),
            blocks_track: blocks,
            side: PassSide::None,
            min_clearance_m: clear_m,
            closest_approach_s: 10.0,
            closest_approach_m: DVec3::ZERO,
            abeam: true,
            max_sideways_offset_m: sideways_m,
            max_vertical_offset_m: vertical_m,
            turn_start_distance_m: None,
            turn_start_s: None,
            turn_start_m: None,
        }
    }

    /// A completed run past `obstacles`, its clearance the smallest of theirs.
    fn metrics(obstacles: Vec<ObstacleMetrics>, oscillations: u32) -> Metrics {
        let min_clearance_m = obstacles.iter().map(|o| o.min_clearance_m).reduce(f64::min);
        Metrics {
            scenario: "hand-made".to_string(),
            planner: "escape".to_string(),
            outcome: "completed".to_string(),
            completed: true,
            diverged: false,
            diverged_s: None,
            diverged_quantity: None,
            collided: false,
            first_collision_s: None,
            collision_with: None,
            collision_pos_m: None,
            gme_lost: false,
            gme_lost_s: None,
            min_clearance_m,
            path_length_m: 500.0,
            duration_s: 60.0,
            climb_end_s: Some(3.5),
            tracking_error_rms_m: 5.0,
            tracking_error_max_m: 10.0,
            max_left_offset_m: 0.0,
            max_right_offset_m: 0.0,
            max_up_offset_m: 0.0,
            max_down_offset_m: 0.0,
            max_altitude_m: 10.0,
            min_altitude_m: 10.0,
            jerk_rms_mps3: 3.0,
            oscillations,
            sideways_reversals: oscillations,
            vertical_reversals: 0,
            planner_step_us_median: 30.0,
            planner_step_us_p99: 300.0,
            planner_step_us_max: 500.0,
            planner_cpu_us_median: 25.0,
            planner_cpu_us_p99: 200.0,
            planner_cpu_us_max: 400.0,
            steps: 1200,
            obstacles,
        }
    }

    fn passed(side: PassSide, sideways_m: f64, vertical_m: f64) -> Passage {
        Passage {
            side,
            t_s: 20.0,
            pos_m: DVec3::ZERO,
            sideways_m,
            vertical_m,
        }
    }

    fn facts<'a>(s: &'a Scenario, mt: &'a Metrics, passages: Vec<Passage>) -> RunFacts<'a> {
        RunFacts {
            key: "hand-made/escape".to_string(),
            scenario: s,
            metrics: mt,
            passages,
            max_x_m: 500.0,
            side_step_start: None,
            climb_gap_m: None,
        }
    }

    /// Experiment 1 flown as the paper says: the cylinder beside the path
    /// left alone, the box side-stepped 5.5 m right, the lying cylinder
    /// climbed 6.3 m, straight through the pair.
    fn exp1_as_the_paper_says() -> (Metrics, Vec<Passage>) {
        let mt = metrics(
            vec![
                obstacle(0, false, 0.1, 0.1, 1.5),
                obstacle(1, true, 5.5, 0.2, 1.1),
                obstacle(2, true, 0.2, 6.3, 1.0),
                obstacle(3, false, 0.1, 0.1, 1.5),
                obstacle(4, false, 0.1, 0.1, 1.5),
            ],
            2,
        );
        let passages = vec![
            passed(PassSide::None, 0.1, 0.0),
            passed(PassSide::Right, -5.5, 0.1),
            passed(PassSide::Over, 0.1, 6.3),
            passed(PassSide::None, 0.0, 0.1),
            passed(PassSide::None, 0.0, 0.1),
        ];
        (mt, passages)
    }

    fn by_id<'c>(claims: &'c [Claim], id: &str) -> &'c Claim {
        claims
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no claim {id}"))
    }

    #[test]
    fn experiment_1_as_the_paper_says_reproduces_every_claim() {
        let s = scenario(EXP1_FILE);
        let (mt, passages) = exp1_as_the_paper_says();
        let claims = exp1_claims(&facts(&s, &mt, passages)).unwrap();
        let ids: Vec<&str> = claims.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["1.1", "1.2", "1.3", "1.4", "1.5", "1.6"]);
        for c in &claims {
            assert!(c.reproduced, "{}: {:?}", c.id, c.reason);
            assert_eq!(c.reason, None, "{}", c.id);
        }
        let safety = by_id(&claims, "1.5");
        for name in [NO_COLLISION, GME_KEPT, CLEARANCE] {
            assert_eq!(safety.met(name), Some(true), "{name}");
        }
        assert_eq!(safety.met("no such condition"), None);
    }

    #[test]
    fn a_side_step_past_the_range_is_not_reproduced_and_says_by_how_much() {
        let s = scenario(EXP1_FILE);
        let (mut mt, mut passages) = exp1_as_the_paper_says();
        mt.obstacles[1].max_sideways_offset_m = 7.5;
        passages[1].sideways_m = -7.5;
        let claims = exp1_claims(&facts(&s, &mt, passages)).unwrap();
        let c = by_id(&claims, "1.2");
        assert!(!c.reproduced);
        assert_eq!(
            c.reason.as_deref(),
            Some("sideways offset 7.50 m outside 4.00 m to 7.00 m")
        );
        assert!(by_id(&claims, "1.1").reproduced);
    }

    #[test]
    fn the_wrong_way_round_and_a_climb_when_none_was_needed_are_each_a_reason() {
        let s = scenario(EXP1_FILE);
        let (mut mt, mut passages) = exp1_as_the_paper_says();
        passages[1] = passed(PassSide::Left, 5.5, 0.1);
        mt.obstacles[0].max_vertical_offset_m = 2.0;
        let claims = exp1_claims(&facts(&s, &mt, passages)).unwrap();
        let side = by_id(&claims, "1.2");
        assert!(!side.reproduced);
        assert_eq!(side.reason.as_deref(), Some("went left of #1, not right"));
        let unchanged = by_id(&claims, "1.1");
        assert!(!unchanged.reproduced);
        assert_eq!(
            unchanged.reason.as_deref(),
            Some("moved 2.00 m vertically abeam of #0 (> 0.50 m)")
        );
    }

    #[test]
    fn a_collision_fails_the_safety_claim_on_its_collision_and_clearance_only() {
        let s = scenario(EXP1_FILE);
        let (mut mt, passages) = exp1_as_the_paper_says();
        mt.collided = true;
        mt.completed = false;
        mt.first_collision_s = Some(12.3);
        mt.collision_with = Some("obstacle 1".to_string());
        mt.min_clearance_m = Some(-0.1);
        mt.obstacles[1].min_clearance_m = -0.1;
        let claims = exp1_claims(&facts(&s, &mt, passages)).unwrap();
        let c = by_id(&claims, "1.5");
        assert!(!c.reproduced);
        assert_eq!(c.met(NO_COLLISION), Some(false));
        assert_eq!(c.met(GME_KEPT), Some(true));
        assert_eq!(c.met(CLEARANCE), Some(false));
        assert_eq!(
            c.reason.as_deref(),
            Some(
                "collided with obstacle 1 at 12.30 s; min clearance -0.10 m < 0.8 d0 = 0.80 m \
                 (at obstacle #1)"
            )
        );
    }

    #[test]
    fn more_reversals_than_obstacles_in_the_way_is_not_smooth() {
        let s = scenario(EXP1_FILE);
        let (mut mt, passages) = exp1_as_the_paper_says();
        mt.oscillations = 3;
        let claims = exp1_claims(&facts(&s, &mt, passages)).unwrap();
        let c = by_id(&claims, "1.6");
        assert!(!c.reproduced);
        assert_eq!(
            c.reason.as_deref(),
            Some("3 reversals for 2 obstacle(s) in the way")
        );
    }

    #[test]
    fn a_turn_start_that_stops_growing_fails_that_step_of_claim_2_5_only() {
        let scenarios: Vec<Scenario> = EXP2_FILES.iter().map(|f| scenario(f)).collect();
        let turn_starts = [12.0, 24.0, 24.0, 30.0];
        let runs: Vec<Metrics> = turn_starts
            .iter()
            .map(|&d| {
                let mut o = obstacle(0, true, 5.5, 0.2, 1.1);
                o.turn_start_distance_m = Some(d);
                metrics(vec![o], 1)
            })
            .collect();
        let all: Vec<RunFacts<'_>> = scenarios
            .iter()
            .zip(&runs)
            .map(|(s, mt)| facts(s, mt, vec![passed(PassSide::Right, -5.5, 0.1)]))
            .collect();
        let claims = exp2_claims(&all).unwrap();
        let ids: Vec<&str> = claims.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["2.1", "2.2", "2.3", "2.4", "2.5"]);
        for c in &claims[..4] {
            assert!(c.reproduced, "{}: {:?}", c.id, c.reason);
        }
        let c = &claims[4];
        assert!(!c.reproduced);
        assert_eq!(c.met(&turn_start_step(5.0, 10.0)), Some(true));
        assert_eq!(c.met(&turn_start_step(10.0, 15.0)), Some(false));
        assert_eq!(c.met(&turn_start_step(15.0, 20.0)), Some(true));
        let reason = c.reason.as_deref().unwrap_or("");
        assert!(
            reason.starts_with(
                "the turn starts 24.00 m out at 15 m/s, not farther than 24.00 m at 10 m/s. "
            ),
            "{reason}"
        );
    }

    #[test]
    fn a_missing_obstacle_is_an_error_naming_the_run() {
        let s = scenario(EXP1_FILE);
        let (mt, mut passages) = exp1_as_the_paper_says();
        passages.truncate(2);
        let err = exp1_claims(&facts(&s, &mt, passages)).unwrap_err();
        assert!(err.to_string().contains("hand-made/escape"), "{err}");
    }

    #[test]
    fn a_gme_lost_in_the_catch_up_says_how_far_behind_and_how_much_faster_it_may_fly() {
        let s = scenario(EXP2_FILES[3]);
        let mut mt = metrics(vec![], 0);
        assert_eq!(catch_up_text(&facts(&s, &mt, vec![])), None);
        mt.gme_lost = true;
        mt.completed = false;
        // No climb in the log: nothing to say.
        assert_eq!(catch_up_text(&facts(&s, &mt, vec![])), None);
        let held = RunFacts {
            climb_gap_m: Some(85.0),
            ..facts(&s, &mt, vec![])
        };
        let t = catch_up_text(&held).expect("a reason");
        assert!(
            t.contains("85.00 m") && t.contains("20.6 m/s") && t.contains("lidar's range"),
            "{t}"
        );
        let mut alone = s.clone();
        alone.shield.range_speed = false;
        let t = catch_up_text(&RunFacts {
            climb_gap_m: Some(85.0),
            ..facts(&alone, &mt, vec![])
        })
        .expect("a reason");
        // 35 m to make up at 25 - 20 m/s.
        assert!(
            t.contains("25.0 m/s") && t.contains("speed limit") && t.contains("at least 7 s"),
            "{t}"
        );
    }
}
