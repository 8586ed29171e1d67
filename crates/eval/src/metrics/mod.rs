//! The metrics of one run (`metrics.json`), computed from its log.
//!
//! Definitions are those of `docs/interfaces.md`, "What a run writes
//! in DIR". In short: the climb ends at the first row within 0.5 m of the
//! minimum altitude (or above it); "after the climb" means from that row on
//! (from the first row if the drone never got there); offsets are taken from
//! the follow track, the polyline of the logged true follow points.

pub mod motion;
mod obstacle;

use escapefield_sim::log::{CollisionWith, RunLog};
use glam::DVec3;
use serde::Serialize;

use crate::track::{FollowTrack, TrackOffset};
use motion::{count_reversals, jerk_rms, median_p99, REVERSAL_THRESHOLD_MPS};

pub use obstacle::{ObstacleMetrics, PassSide};

/// The climb ends when the drone first comes this close to its minimum altitude, m.
pub const CLIMB_TOLERANCE_M: f64 = 0.5;
/// The GME counts as lost when the drone is farther than this from its follow point, m ...
pub const GME_LOST_DISTANCE_M: f64 = 50.0;
/// ... at some time from this long after the climb on, s.
pub const GME_LOST_AFTER_CLIMB_S: f64 = 20.0;

/// `outcome` of a run that finished without collision and kept the GME.
pub const OUTCOME_COMPLETED: &str = "completed";
/// `outcome` of a run that ended in a collision.
pub const OUTCOME_COLLISION: &str = "collision";
/// `outcome` of a run without collision that lost the GME.
pub const OUTCOME_GME_LOST: &str = "gme-lost";
/// `outcome` of a run whose simulated state went NaN or infinite.
pub const OUTCOME_DIVERGED: &str = "diverged";

/// Everything `metrics.json` holds. Lengths in m, times in s, speeds in m/s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// The scenario's name.
    pub scenario: String,
    /// The planner's name.
    pub planner: String,
    /// How the run ended: `"completed"`, `"collision"`, `"gme-lost"` (no
    /// collision, the GME lost) or `"diverged"` (the simulation's state went
    /// NaN or infinite: a failure of the simulation, not of the flight).
    pub outcome: String,
    /// No collision, the GME not lost and the simulation not diverged.
    pub completed: bool,
    /// The run ended in a collision (with an obstacle or the ground after the climb).
    pub collided: bool,
    /// Time of the first collision, s; `null` without one.
    pub first_collision_s: Option<f64>,
    /// What the drone hit: `"obstacle N"` (0-based index in the file) or `"ground"`; `null` without a collision.
    pub collision_with: Option<String>,
    /// Where the drone was at the collision, m; `null` without one.
    pub collision_pos_m: Option<DVec3>,
    /// From 20 s after the climb on, the drone was at some time more than 50 m from its follow point.
    pub gme_lost: bool,
    /// First time the GME counted as lost, s; `null` if it never was.
    pub gme_lost_s: Option<f64>,
    /// The simulation's state went NaN or infinite (the run stopped there).
    pub diverged: bool,
    /// When it did, s; `null` if it did not.
    pub diverged_s: Option<f64>,
    /// What went non-finite first (`"wind"`, `"position"`, `"velocity"`,
    /// `"attitude"`); `null` if nothing did.
    pub diverged_quantity: Option<String>,
    /// Smallest clearance of the collision sphere to any obstacle over the run, m
    /// (negative inside); `null` in a scene without obstacles.
    pub min_clearance_m: Option<f64>,
    /// Length of the drone's path, m.
    pub path_length_m: f64,
    /// Simulated duration of the run, s.
    pub duration_s: f64,
    /// End of the climb, s; `null` if the drone never reached its minimum altitude.
    pub climb_end_s: Option<f64>,
    /// RMS distance to the follow point after the climb, m.
    pub tracking_error_rms_m: f64,
    /// Largest distance to the follow point after the climb, m.
    pub tracking_error_max_m: f64,
    /// Largest sideways track offset to the left after the climb, m (non-negative).
    pub max_left_offset_m: f64,
    /// Largest sideways track offset to the right after the climb, m (non-negative).
    pub max_right_offset_m: f64,
    /// Largest vertical track offset upward after the climb, m (non-negative).
    pub max_up_offset_m: f64,
    /// Largest vertical track offset downward after the climb, m (non-negative).
    pub max_down_offset_m: f64,
    /// Highest altitude after the climb, m.
    pub max_altitude_m: f64,
    /// Lowest altitude after the climb, m.
    pub min_altitude_m: f64,
    /// RMS jerk after the climb, from the logged velocity by finite differences, m/s³.
    pub jerk_rms_mps3: f64,
    /// Reversals of the sideways and of the vertical velocity in the follow frame, added up.
    pub oscillations: u32,
    /// Reversals of the sideways velocity alone.
    pub sideways_reversals: u32,
    /// Reversals of the vertical velocity alone.
    pub vertical_reversals: u32,
    /// Median wall time of a planner step (perception included), µs.
    pub planner_step_us_median: f64,
    /// 99th percentile of the planner step's wall time, µs.
    pub planner_step_us_p99: f64,
    /// Largest planner step wall time, µs.
    pub planner_step_us_max: f64,
    /// Median CPU time of a planner step on its thread, µs (0 when unreadable).
    pub planner_cpu_us_median: f64,
    /// 99th percentile of the planner step's CPU time, µs.
    pub planner_cpu_us_p99: f64,
    /// Largest planner step CPU time, µs.
    pub planner_cpu_us_max: f64,
    /// Number of planner steps logged.
    pub steps: usize,
    /// One entry per obstacle of the scenario file, in order.
    pub obstacles: Vec<ObstacleMetrics>,
}

/// What the metrics, the CSV and the figures share: the follow track and
/// every row's offset from it.
#[derive(Debug, Clone)]
pub(crate) struct Analysis {
    /// The follow track of the run.
    pub track: FollowTrack,
    /// Each row's track offset (as many as rows).
    pub offsets: Vec<TrackOffset>,
    /// Index of the row where the climb ends, if it does.
    pub climb_end: Option<usize>,
    /// First row counted as "after the climb".
    pub after: usize,
}

impl Analysis {
    /// Analyses a log.
    pub fn new(log: &RunLog) -> Self {
        let track = FollowTrack::from_log(log);
        let offsets: Vec<TrackOffset> = log
            .rows
            .iter()
            .filter_map(|r| track.offset(r.pos_m))
            .collect();
        let floor_m = log.scenario.drone.min_altitude_m - CLIMB_TOLERANCE_M;
        let climb_end = log.rows.iter().position(|r| r.pos_m.z >= floor_m);
        Analysis {
            track,
            offsets,
            climb_end,
            after: climb_end.unwrap_or(0),
        }
    }
}

/// Computes the metrics of a run from its log.
pub fn compute_metrics(log: &RunLog) -> Metrics {
    let analysis = Analysis::new(log);
    compute_with(log, &analysis)
}

/// Computes the metrics with a ready analysis.
pub(crate) fn compute_with(log: &RunLog, an: &Analysis) -> Metrics {
    let rows = &log.rows;
    let after = an.after.min(rows.len());
    let after_rows = &rows[after..];
    let after_offsets = &an.offsets[after.min(an.offsets.len())..];
    let climb_end_s = an.climb_end.map(|k| rows[k].t_s);

    // tracking
    let dists: Vec<f64> = after_rows
        .iter()
        .map(|r| (r.pos_m - r.follow_m).length())
        .collect();
    let tracking_error_rms_m = rms(&dists);
    let tracking_error_max_m = dists.iter().copied().fold(0.0, f64::max);

    // GME lost
    let lost_from_s = after_rows.first().map_or(0.0, |r| r.t_s) + GME_LOST_AFTER_CLIMB_S;
    let gme_lost_s = after_rows
        .iter()
        .find(|r| r.t_s >= lost_from_s && (r.pos_m - r.follow_m).length() > GME_LOST_DISTANCE_M)
        .map(|r| r.t_s);

    // offsets and altitude
    let max_of = |f: &dyn Fn(&TrackOffset) -> f64| after_offsets.iter().map(f).fold(0.0, f64::max);
    let max_left_offset_m = max_of(&|o| o.sideways_m);
    let max_right_offset_m = max_of(&|o| -o.sideways_m);
    let max_up_offset_m = max_of(&|o| o.vertical_m);
    let max_down_offset_m = max_of(&|o| -o.vertical_m);
    let (min_altitude_m, max_altitude_m) = if after_rows.is_empty() {
        (0.0, 0.0)
    } else {
        after_rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.pos_m.z), hi.max(r.pos_m.z))
            })
    };

    // smoothness
    let (side_v, up_v): (Vec<f64>, Vec<f64>) = after_rows
        .iter()
        .zip(after_offsets)
        .map(|(r, o)| {
            let v = o.nearest.frame.to_frame(r.vel_mps);
            (v.y, v.z)
        })
        .unzip();
    let sideways_reversals = count_reversals(&side_v, REVERSAL_THRESHOLD_MPS);
    let vertical_reversals = count_reversals(&up_v, REVERSAL_THRESHOLD_MPS);
    let t: Vec<f64> = after_rows.iter().map(|r| r.t_s).collect();
    let v: Vec<DVec3> = after_rows.iter().map(|r| r.vel_mps).collect();
    let jerk_rms_mps3 = jerk_rms(&t, &v);

    // planner timing
    let step_us: Vec<f64> = rows.iter().map(|r| r.planner_step_us).collect();
    let (planner_step_us_median, planner_step_us_p99) = median_p99(&step_us);
    let planner_step_us_max = step_us
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let cpu_us: Vec<f64> = rows
        .iter()
        .map(|r| r.planner_cpu_us)
        .filter(|x| x.is_finite())
        .collect();
    let (planner_cpu_us_median, planner_cpu_us_p99) = median_p99(&cpu_us);
    let planner_cpu_us_max = cpu_us.iter().copied().fold(0.0, f64::max);

    // path
    let path_length_m = rows
        .windows(2)
        .map(|w| (w[1].pos_m - w[0].pos_m).length())
        .sum();

    // obstacles and clearance
    let obstacles = obstacle::obstacle_metrics(log, an);
    let row_min = rows
        .iter()
        .map(|r| r.clearance_m)
        .filter(|c| c.is_finite())
        .fold(f64::INFINITY, f64::min);
    let obs_min = obstacles
        .iter()
        .map(|o| o.min_clearance_m)
        .fold(f64::INFINITY, f64::min);
    let min_clearance = row_min.min(obs_min);
    let min_clearance_m = min_clearance.is_finite().then_some(min_clearance);

    let collided = log.collision.is_some();
    let gme_lost = gme_lost_s.is_some();
    let diverged = log.divergence.is_some();
    let outcome = if diverged {
        OUTCOME_DIVERGED
    } else if collided {
        OUTCOME_COLLISION
    } else if gme_lost {
        OUTCOME_GME_LOST
    } else {
        OUTCOME_COMPLETED
    };
    Metrics {
        scenario: log.scenario.name.clone(),
        planner: log.planner.clone(),
        outcome: outcome.to_string(),
        completed: !collided && !gme_lost && !diverged,
        collided,
        first_collision_s: log.collision.map(|c| c.t_s),
        collision_with: log.collision.map(|c| collision_name(c.with)),
        collision_pos_m: log.collision.map(|c| c.pos_m),
        gme_lost,
        gme_lost_s,
        diverged,
        diverged_s: log.divergence.map(|d| d.t_s),
        diverged_quantity: log.divergence.map(|d| d.quantity.name().to_string()),
        min_clearance_m,
        path_length_m,
        duration_s: log.end_s,
        climb_end_s,
        tracking_error_rms_m,
        tracking_error_max_m,
        max_left_offset_m,
        max_right_offset_m,
        max_up_offset_m,
        max_down_offset_m,
        max_altitude_m,
        min_altitude_m,
        jerk_rms_mps3,
        oscillations: sideways_reversals + vertical_reversals,
        sideways_reversals,
        vertical_reversals,
        planner_step_us_median,
        planner_step_us_p99,
        planner_step_us_max,
        planner_cpu_us_median,
        planner_cpu_us_p99,
        planner_cpu_us_max,
        steps: rows.len(),
        obstacles,
    }
}

/// `"obstacle N"` or `"ground"`.
pub(crate) fn collision_name(with: CollisionWith) -> String {
    match with {
        CollisionWith::Obstacle(i) => format!("obstacle {i}"),
        CollisionWith::Ground => "ground".to_string(),
    }
}

/// Root mean square; 0 for no values.
fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
    }
}
