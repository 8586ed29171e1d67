//! The simulation log: one row per planner step, everything the metrics and
//! figures are computed from.

use escapefield_onboard::planner::{EscapeCase, Forces, Side, Status};
use escapefield_scenario::Scenario;
use glam::{DQuat, DVec3};

/// One planner step.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// Simulated time, s.
    pub t_s: f64,
    /// True drone position, m.
    pub pos_m: DVec3,
    /// True drone velocity, m/s.
    pub vel_mps: DVec3,
    /// True drone yaw, rad.
    pub yaw_rad: f64,
    /// Commanded velocity (the planner's setpoint), m/s.
    pub cmd_vel_mps: DVec3,
    /// The forces the planner reported, m/s.
    pub forces: Forces,
    /// The escape case that acted.
    pub escape_case: EscapeCase,
    /// The escape side.
    pub escape_side: Side,
    /// The planner's status.
    pub status: Status,
    /// What the braking guarantee did to the setpoint.
    pub shield: escapefield_onboard::pilot::ShieldAction,
    /// True GME position, m.
    pub gme_pos_m: DVec3,
    /// True GME velocity, m/s.
    pub gme_vel_mps: DVec3,
    /// True GME heading, rad.
    pub gme_heading_rad: f64,
    /// True follow point (from the true GME state), m.
    pub follow_m: DVec3,
    /// Minimum clearance over the physics steps since the previous row, m
    /// (distance from the collision sphere to the nearest obstacle surface;
    /// negative inside; `f64::INFINITY` with no obstacle).
    pub clearance_m: f64,
    /// Wall time of the planner step, perception included, µs.
    pub planner_step_us: f64,
    /// The same step's CPU time on its thread, µs (what the step costs,
    /// whatever else the machine runs; NaN where the clock is unreadable).
    pub planner_cpu_us: f64,
}

/// What the run collided with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionWith {
    /// The obstacle of this index in the scenario file.
    Obstacle(usize),
    /// The ground (z = 0) after the climb.
    Ground,
}

/// The first collision of a run (the run stops there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Simulated time, s.
    pub t_s: f64,
    /// Drone position at contact, m.
    pub pos_m: DVec3,
    /// What it hit.
    pub with: CollisionWith,
}

/// A quantity of the simulation that went non-finite (NaN or infinite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DivergedQuantity {
    /// The wind velocity the vehicle was stepped with.
    Wind,
    /// The drone's position.
    Position,
    /// The drone's velocity.
    Velocity,
    /// The drone's attitude or angular velocity.
    Attitude,
}

impl DivergedQuantity {
    /// Its name in files and messages: `"wind"`, `"position"`, `"velocity"` or `"attitude"`.
    pub fn name(self) -> &'static str {
        match self {
            DivergedQuantity::Wind => "wind",
            DivergedQuantity::Position => "position",
            DivergedQuantity::Velocity => "velocity",
            DivergedQuantity::Attitude => "attitude",
        }
    }
}

/// The first physics step whose state was not finite: the simulation failed
/// (it is not an outcome of the flight), and the run stops there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Divergence {
    /// Simulated time at the end of the step that went non-finite, s.
    pub t_s: f64,
    /// What went non-finite first (in the order wind, position, velocity, attitude).
    pub quantity: DivergedQuantity,
    /// The last finite drone position, m (at the start of that step).
    pub last_pos_m: DVec3,
}

/// One lidar scan as the flight log keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanRecord {
    /// Time of the scan, s.
    pub t_s: f64,
    /// Its hit points (beams that returned within range) in the body frame, m.
    pub hits_body_m: Vec<[f32; 3]>,
}

/// One GME report as the drone received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportRecord {
    /// Arrival on the drone (the planner step that took it), s.
    pub t_arrival_s: f64,
    /// Time its position was fixed on the GME, s.
    pub t_fix_s: f64,
    /// The reported position, m.
    pub pos_m: DVec3,
}

/// What a run keeps beyond its rows when asked to (`run_recorded`), for the
/// MCAP flight log: per row the attitude and the pilot's GME estimate, and
/// every scan and GME report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// The drone's attitude (world from body) at each row.
    pub attitudes: Vec<DQuat>,
    /// The pilot's GME estimate at each row: position, m, and heading, rad.
    pub gme_estimates: Vec<(DVec3, f64)>,
    /// Every lidar scan.
    pub scans: Vec<ScanRecord>,
    /// Every GME report received.
    pub reports: Vec<ReportRecord>,
}

/// The log of one run.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// The planner's name, with `:bare` when flown without the braking guarantee.
    pub planner: String,
    /// One row per planner step.
    pub rows: Vec<LogRow>,
    /// The first collision, if any.
    pub collision: Option<Collision>,
    /// The first non-finite state, if any (the run stopped there).
    pub divergence: Option<Divergence>,
    /// Simulated time at the end of the run, s.
    pub end_s: f64,
    /// Scans, reports, attitudes and estimates, if the run was recorded.
    pub recording: Option<Recording>,
}
