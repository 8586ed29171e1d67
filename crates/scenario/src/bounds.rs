//! The range of every number of the scenario file, and the estimate of what a
//! run will cost before it starts.
//!
//! Each bound follows from physics or from the hardware a scenario stands for
//! (a multicopter, a car, a lidar, the weather in which one flies); the table
//! with the reason for each is `docs/scenario-bounds.md`. A file outside them
//! is refused at load with the usual `file:line:col: key `KEY`: message`.
//! [`estimate`] then counts what the run will do (physics steps, log rows,
//! lidar beams, obstacle checks) and [`crate::parse_str`] refuses a scenario
//! past one of the `MAX_*` budget limits below, naming the limit.

use crate::types::{Scenario, SensorCfg, SensorKind};

/// Longest simulated duration, s (one hour: longer than any battery of a multicopter).
pub const MAX_DURATION_S: f64 = 3600.0;
/// Largest absolute value of any coordinate of a position (start, path point,
/// obstacle centre), m: 100 km, farther than any radio link to a follow drone.
pub const MAX_COORD_M: f64 = 100_000.0;
/// Highest altitude limit of the drone, m (10 km, above any multicopter's ceiling).
pub const MAX_ALTITUDE_M: f64 = 10_000.0;
/// Lowest and highest altitude of the geodetic origin, m (the Dead Sea shore to Everest).
pub const ORIGIN_ALT_RANGE_M: (f64, f64) = (-500.0, 9000.0);
/// Largest radius of the drone's collision sphere, m (a large agricultural multicopter).
pub const MAX_DRONE_RADIUS_M: f64 = 5.0;
/// Largest accepted clearance d0, m.
pub const MAX_CLEARANCE_M: f64 = 100.0;
/// Largest horizontal speed of the drone, m/s (racing multicopters reach about 50).
pub const MAX_DRONE_SPEED_MPS: f64 = 50.0;
/// Largest climb or descent speed of the drone, m/s.
pub const MAX_VERTICAL_SPEED_MPS: f64 = 20.0;
/// Largest horizontal acceleration of the drone, m/s² (about 5 g).
pub const MAX_DRONE_ACCEL_MPS2: f64 = 50.0;
/// Lowest and highest planner rate, Hz (below 1 Hz nothing flies; above 1 kHz
/// the setpoint is faster than any autopilot's velocity loop).
pub const CONTROL_RATE_HZ: (f64, f64) = (1.0, 1000.0);
/// Largest absolute value of each coordinate of the follow offset, m.
pub const MAX_FOLLOW_OFFSET_M: f64 = 1000.0;
/// Shortest and longest period of the GME reports, s (1 kHz to once a minute).
pub const REPORT_PERIOD_S: (f64, f64) = (0.001, 60.0);
/// Longest report latency, s.
pub const MAX_REPORT_LATENCY_S: f64 = 10.0;
/// Largest standard deviation of the report noise, m.
pub const MAX_REPORT_NOISE_M: f64 = 100.0;
/// Farthest an outlier GME report lies off the truth, m.
pub const MAX_OUTLIER_M: f64 = 10_000.0;
/// Most fault windows (`sensor.outages_s`, `follow.report_outages_s`) in one list.
pub const MAX_FAULT_WINDOWS: usize = 1000;
/// Longest sensor range, m (long-range lidars reach about 300 m).
pub const MAX_SENSOR_RANGE_M: f64 = 1000.0;
/// Lowest and highest scan rate, Hz.
pub const SENSOR_RATE_HZ: (f64, f64) = (0.1, 100.0);
/// Smallest angle between beams, in azimuth and in elevation, deg (finer than
/// any scanning lidar's resolution).
pub const MIN_BEAM_STEP_DEG: f64 = 0.1;
/// Largest standard deviation of the range noise, m.
pub const MAX_RANGE_NOISE_M: f64 = 10.0;
/// Largest mean wind speed (the norm and each component), m/s: no multicopter
/// flies in a storm of 40 m/s.
pub const MAX_WIND_MPS: f64 = 40.0;
/// Largest standard deviation of the gusts, m/s.
pub const MAX_GUST_STD_MPS: f64 = 20.0;
/// Highest GME speed, m/s (144 km/h).
pub const MAX_GME_SPEED_MPS: f64 = 40.0;
/// Largest GME acceleration, m/s² (about 2 g, beyond any car).
pub const MAX_GME_ACCEL_MPS2: f64 = 20.0;
/// Largest GME corner radius, m.
pub const MAX_TURN_RADIUS_M: f64 = 10_000.0;
/// Most points of a path (the GME's, an obstacle's, a speed profile).
pub const MAX_PATH_POINTS: usize = 100_000;
/// Largest size of an obstacle (radius, length, box extent), m.
pub const MAX_OBSTACLE_SIZE_M: f64 = 10_000.0;
/// Largest absolute value of each component of a cylinder's axis (a direction; any scale).
pub const MAX_AXIS_COMPONENT: f64 = 1e6;
/// Largest absolute box yaw, deg.
pub const MAX_YAW_DEG: f64 = 360.0;
/// Largest speed of a moving obstacle (each velocity component, or along its path), m/s.
pub const MAX_OBSTACLE_SPEED_MPS: f64 = 100.0;
/// Most obstacles in one scenario.
pub const MAX_OBSTACLES: usize = 10_000;

/// Most log rows (planner steps) of a run: the log, its analysis and
/// `trajectory.csv` take about [`BYTES_PER_LOG_ROW`] each, so about 1 GB.
pub const MAX_LOG_ROWS: u64 = 1_000_000;
/// Memory a log row takes with its analysis, bytes (an estimate).
pub const BYTES_PER_LOG_ROW: u64 = 1000;
/// Most lidar beams per scan (the densest lidars have 128 x 2048 = 262,144).
pub const MAX_BEAMS_PER_SCAN: u64 = 300_000;
/// Most lidar beams cast over a run (scans x beams per scan): about ten
/// minutes of ray casting at the 17 million beams per second measured on one core.
pub const MAX_BEAMS_PER_RUN: u64 = 10_000_000_000;
/// Most obstacle checks over a run (physics steps x obstacles: every physics
/// step checks the clearance to each obstacle and sweeps the drone past it):
/// about ten minutes on one core.
pub const MAX_OBSTACLE_CHECKS: u64 = 5_000_000_000;

/// What a run of a scenario will do, counted before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunEstimate {
    /// Physics steps (duration / 2 ms).
    pub physics_steps: u64,
    /// Log rows: one per planner step (duration x control rate, plus one).
    pub log_rows: u64,
    /// Lidar beams per scan (0 for the oracle sensor).
    pub beams_per_scan: u64,
    /// Lidar scans over the run (0 for the oracle sensor).
    pub scans: u64,
    /// Lidar beams cast over the run.
    pub beams_total: u64,
    /// Obstacle checks over the run: physics steps x obstacles.
    pub obstacle_checks: u64,
}

/// The physics step the simulator runs at, s (as `escapefield-sim`'s `PHYSICS_DT_S`).
const PHYSICS_DT_S: f64 = 0.002;
/// Slack when counting how many steps fit in a span, in steps (as the lidar's layout).
const COUNT_SLACK: f64 = 1e-9;

/// Beams per scan of the sensor `cfg` (as the lidar lays them out), 0 for the oracle.
pub fn beams_per_scan(cfg: &SensorCfg) -> u64 {
    if cfg.kind == SensorKind::Oracle {
        return 0;
    }
    let az_step = cfg.azimuth_step_deg.to_radians();
    let azimuths = if cfg.azimuth_fov_deg >= 360.0 {
        (std::f64::consts::TAU / az_step - COUNT_SLACK)
            .ceil()
            .max(1.0)
    } else {
        (cfg.azimuth_fov_deg.max(0.0).to_radians() / az_step + COUNT_SLACK).floor() + 1.0
    };
    let rings = match cfg.kind {
        SensorKind::Lidar2d => 1.0,
        _ => {
            let lo = cfg.elevation_deg[0].min(cfg.elevation_deg[1]).to_radians();
            let hi = cfg.elevation_deg[0].max(cfg.elevation_deg[1]).to_radians();
            ((hi - lo) / cfg.elevation_step_deg.to_radians() + COUNT_SLACK).floor() + 1.0
        }
    };
    saturating(azimuths * rings)
}

/// A non-negative count as u64, saturating (NaN counts as the maximum).
fn saturating(x: f64) -> u64 {
    if x.is_nan() || x >= u64::MAX as f64 {
        u64::MAX
    } else {
        x.max(0.0) as u64
    }
}

/// Counts what a run of `s` will do.
pub fn estimate(s: &Scenario) -> RunEstimate {
    let physics_steps = saturating((s.duration_s / PHYSICS_DT_S).round());
    let log_rows = saturating((s.duration_s * s.drone.control_rate_hz).floor()).saturating_add(1);
    let beams_per_scan = beams_per_scan(&s.sensor);
    let scans = if beams_per_scan == 0 {
        0
    } else {
        saturating((s.duration_s * s.sensor.rate_hz).floor()).saturating_add(1)
    };
    RunEstimate {
        physics_steps,
        log_rows,
        beams_per_scan,
        scans,
        beams_total: beams_per_scan.saturating_mul(scans),
        obstacle_checks: physics_steps.saturating_mul(s.obstacles.len() as u64),
    }
}
