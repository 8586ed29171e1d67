//! The evaluation of one benchmark run: its outcome, its clearance and
//! smoothness (from the run's metrics) and its path excess over the offline
//! optimum, per obstacle encounter.

use escapefield_eval::{compute_metrics, RunLog};
use glam::DVec3;
use serde::Serialize;

use crate::stats::StepHistogram;

/// The drone has reached the end of its road once it comes this close to the
/// optimum's end point, m.
pub const END_REACHED_M: f64 = 2.0;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// No collision and the GME kept.
    Success,
    /// A collision (with an obstacle or the ground after the climb).
    Collision,
    /// No collision, but more than 50 m from the follow point at some time
    /// from 20 s after the climb on.
    GmeLost,
    /// The simulation's state went NaN or infinite: a failure of the
    /// simulation, counted apart from the flight's outcomes.
    Diverged,
}

impl Outcome {
    /// Its name in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Collision => "collision",
            Outcome::GmeLost => "gme-lost",
            Outcome::Diverged => "diverged",
        }
    }
}

/// One run's record.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// The planner's name.
    pub planner: String,
    /// The fault profile the run was flown under (`nominal`, `degraded`, `harsh`).
    #[serde(default = "nominal")]
    pub faults: String,
    /// The family's name.
    pub family: String,
    /// The seed.
    pub seed: u64,
    /// The GME's (top) speed of the row, m/s.
    pub speed_mps: f64,
    /// How it ended.
    pub outcome: Outcome,
    /// The scene is out of reach of any planner (reported apart).
    pub excluded: bool,
    /// Smallest clearance over the run, m (negative inside; `null` without obstacles).
    pub min_clearance_m: Option<f64>,
    /// Time of the first collision, s.
    pub collision_s: Option<f64>,
    /// What it hit (`obstacle N`, `ground`).
    pub collision_with: Option<String>,
    /// What the collision is put down to ([`crate::faults::collision_cause`]).
    #[serde(default)]
    pub collision_cause: Option<String>,
    /// Planner steps at which a failsafe should have acted (inside a
    /// sensor or GME outage, past its threshold) and did not.
    #[serde(default)]
    pub failsafe_misses: u32,
    /// Length flown from the start after the climb to the end, m (successful runs).
    pub path_length_m: Option<f64>,
    /// That length less the optimum's, m (successful runs).
    pub path_excess_m: Option<f64>,
    /// The excess divided by the scene's obstacle encounters, m.
    pub path_excess_per_encounter_m: Option<f64>,
    /// The scene's obstacle encounters.
    pub encounters: u32,
    /// RMS jerk after the climb, m/s^3.
    pub jerk_rms_mps3: f64,
    /// Velocity reversals (sideways and vertical).
    pub oscillations: u32,
    /// 99th percentile of this run's planner step time, µs.
    pub planner_step_us_p99: f64,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Wall time of the simulation, s.
    pub wall_s: f64,
    /// The replayable scenario file of a failed run, relative to the output folder.
    pub scenario_file: Option<String>,
    /// Planner step times of the run (not in `runs.csv`; kept in a shard's `part.json`).
    #[serde(default)]
    pub steps: StepHistogram,
    /// The same steps' CPU times on their thread (likewise).
    #[serde(default)]
    pub cpu_steps: StepHistogram,
}

/// Length of the flight from the optimum's start `start_m` to its end `end_m`:
/// from the start to the position where the climb ends, along the logged path
/// until it first comes within [`END_REACHED_M`] of the end (or its nearest
/// approach), and from there to the end, m.
pub fn flown_length_m(log: &RunLog, start_m: DVec3, end_m: DVec3) -> Option<f64> {
    let floor = log.scenario.drone.min_altitude_m - 0.5;
    let rows = &log.rows;
    let first = rows.iter().position(|r| r.pos_m.z >= floor)?;
    let after = &rows[first..];
    let last = after
        .iter()
        .position(|r| r.pos_m.distance(end_m) <= END_REACHED_M)
        .or_else(|| {
            after
                .iter()
                .enumerate()
                .min_by(|a, b| {
                    a.1.pos_m
                        .distance(end_m)
                        .total_cmp(&b.1.pos_m.distance(end_m))
                })
                .map(|(k, _)| k)
        })?;
    let along: f64 = after[..=last]
        .windows(2)
        .map(|w| w[0].pos_m.distance(w[1].pos_m))
        .sum();
    Some(start_m.distance(after[0].pos_m) + along + after[last].pos_m.distance(end_m))
}

/// Everything the evaluation of a run needs to know about its scene.
#[derive(Debug, Clone, Copy)]
pub struct SceneFacts<'a> {
    /// The family's name.
    pub family: &'a str,
    /// The seed.
    pub seed: u64,
    /// The row's speed, m/s.
    pub speed_mps: f64,
    /// The optimum's vertices.
    pub optimum_m: &'a [DVec3],
    /// The optimum's length, m.
    pub optimum_length_m: f64,
    /// Obstacle encounters of the scene.
    pub encounters: u32,
    /// Whether the scene is reported apart.
    pub excluded: bool,
    /// The fault profile's name.
    pub faults: &'a str,
}

fn nominal() -> String {
    "nominal".to_string()
}

impl RunRecord {
    /// The planner with its fault profile, as the summary's rows and
    /// figures name it: `escape`, or `escape@harsh` under faults.
    pub fn label(&self) -> String {
        label(&self.planner, &self.faults)
    }
}

/// `planner`, or `planner@faults` for a profile other than `nominal`.
pub fn label(planner: &str, faults: &str) -> String {
    if faults == "nominal" {
        planner.to_string()
    } else {
        format!("{planner}@{faults}")
    }
}

/// Evaluates one run's log.
pub fn evaluate(log: &RunLog, facts: &SceneFacts<'_>, wall_s: f64) -> RunRecord {
    let m = compute_metrics(log);
    let outcome = if m.diverged {
        Outcome::Diverged
    } else if m.collided {
        Outcome::Collision
    } else if m.gme_lost {
        Outcome::GmeLost
    } else {
        Outcome::Success
    };
    let (path_length_m, path_excess_m) = match (outcome, facts.optimum_m) {
        (Outcome::Success, [start, .., end]) => {
            let l = flown_length_m(log, *start, *end);
            (l, l.map(|l| l - facts.optimum_length_m))
        }
        _ => (None, None),
    };
    let (mut steps, mut cpu_steps) = (StepHistogram::default(), StepHistogram::default());
    for r in &log.rows {
        steps.add(r.planner_step_us);
        cpu_steps.add(r.planner_cpu_us);
    }
    let (failsafe_misses, first_miss_s) = crate::faults::failsafe_misses(log);
    RunRecord {
        planner: m.planner.clone(),
        faults: facts.faults.to_string(),
        family: facts.family.to_string(),
        seed: facts.seed,
        speed_mps: facts.speed_mps,
        outcome,
        excluded: facts.excluded,
        min_clearance_m: m.min_clearance_m,
        collision_s: m.first_collision_s,
        collision_with: m.collision_with.clone(),
        collision_cause: crate::faults::collision_cause(log, first_miss_s).map(str::to_string),
        failsafe_misses,
        path_length_m,
        path_excess_m,
        path_excess_per_encounter_m: path_excess_m.map(|e| e / f64::from(facts.encounters.max(1))),
        encounters: facts.encounters.max(1),
        jerk_rms_mps3: m.jerk_rms_mps3,
        oscillations: m.oscillations,
        planner_step_us_p99: m.planner_step_us_p99,
        sim_s: log.end_s,
        wall_s,
        scenario_file: None,
        steps,
        cpu_steps,
    }
}
