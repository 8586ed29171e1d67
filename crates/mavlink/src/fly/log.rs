//! What `fly` writes with `--out DIR`: `fly.csv`, one row per setpoint sent
//! (the planner's forces included), `fly-summary.json` (counters, events,
//! setpoint rate, why it stopped) and, unless `--no-mcap`, the MCAP flight
//! log `run.mcap` (`escapefield_flightlog`, stamped with the autopilot's
//! boot time).

use std::io::Write;
use std::path::Path;

use escapefield_flightlog::{hits_in_body, FlightLog, PlannerStep};
use escapefield_onboard::perception::LidarScan;
use escapefield_onboard::pilot::PilotStatus;
use escapefield_onboard::planner::PlanOutput;
use escapefield_onboard::types::{Setpoint, VehicleState};
use glam::{DQuat, DVec3};
use serde::Serialize;

use crate::codec::DecodeCounters;

/// One row of `fly.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlyRow {
    /// Autopilot time, s.
    pub t_s: f64,
    /// The vehicle state the setpoint was planned on.
    pub vehicle: VehicleState,
    /// The setpoint sent.
    pub setpoint: Setpoint,
    /// The planner's output, if the planner made the setpoint.
    pub plan: Option<PlanOutput>,
    /// The pilot's status, when the pilot made the setpoint (not while engaging).
    pub status: Option<PilotStatus>,
    /// Engage phase or failsafe in force ("engaged", "streaming", "gme-stale", ...).
    pub mode: &'static str,
    /// Estimated GME position, m (NaN-free: zero when none).
    pub gme_m: DVec3,
    /// Age of the newest GME report, s.
    pub gme_age_s: f64,
    /// Obstacles handed to the planner.
    pub obstacles: usize,
}

/// The columns of `fly.csv`.
pub const FLY_COLUMNS: &[&str] = &[
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "yaw_rad",
    "cmd_vx_mps",
    "cmd_vy_mps",
    "cmd_vz_mps",
    "cmd_yaw_rad",
    "fa_x",
    "fa_y",
    "fa_z",
    "fr_x",
    "fr_y",
    "fr_z",
    "fs_x",
    "fs_y",
    "fs_z",
    "escape_case",
    "escape_side",
    "status",
    "mode",
    "gme_x_m",
    "gme_y_m",
    "gme_age_s",
    "obstacles",
];

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        String::new()
    }
}

fn vec3(v: Option<DVec3>) -> [String; 3] {
    match v {
        Some(v) => [num(v.x), num(v.y), num(v.z)],
        None => [String::new(), String::new(), String::new()],
    }
}

/// The `fly.csv` record of one row.
fn record(r: &FlyRow) -> Vec<String> {
    let f = r.plan.map(|p| p.forces).unwrap_or_default();
    let mut rec: Vec<String> = vec![
        num(r.t_s),
        num(r.vehicle.pos_m.x),
        num(r.vehicle.pos_m.y),
        num(r.vehicle.pos_m.z),
        num(r.vehicle.vel_mps.x),
        num(r.vehicle.vel_mps.y),
        num(r.vehicle.vel_mps.z),
        num(r.vehicle.yaw_rad),
        num(r.setpoint.vel_mps.x),
        num(r.setpoint.vel_mps.y),
        num(r.setpoint.vel_mps.z),
        r.setpoint.yaw_rad.map_or(String::new(), num),
    ];
    rec.extend(vec3(f.attract_mps));
    rec.extend(vec3(f.repulse_mps));
    rec.extend(vec3(f.escape_mps));
    rec.push(r.plan.map_or(String::new(), |p| p.escape_case.to_string()));
    rec.push(r.plan.map_or(String::new(), |p| p.escape_side.to_string()));
    rec.push(r.status.map_or(String::new(), |s| s.as_str().to_string()));
    rec.push(r.mode.to_string());
    rec.push(num(r.gme_m.x));
    rec.push(num(r.gme_m.y));
    rec.push(num(r.gme_age_s));
    rec.push(r.obstacles.to_string());
    rec
}

/// Writes `rows` as `fly.csv` at `path`.
pub fn write_csv(rows: &[FlyRow], path: &Path) -> std::io::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(FLY_COLUMNS)?;
    for r in rows {
        w.write_record(record(r))?;
    }
    w.flush()
}

/// The flight log written as the flight goes (`fly --out DIR`): each
/// `fly.csv` row flushed as it is written, `fly-summary.json` replaced
/// whole (written aside, then renamed), so that even a killed `fly` leaves
/// readable files.
pub struct FlyLogWriter {
    csv: csv::Writer<std::fs::File>,
    summary_path: std::path::PathBuf,
    mcap: Option<FlightLog>,
}

impl FlyLogWriter {
    /// Creates `dir`, its `fly.csv` with the header and, with `mcap`, its `run.mcap`.
    pub fn create(dir: &Path, mcap: bool) -> std::io::Result<FlyLogWriter> {
        std::fs::create_dir_all(dir)?;
        let mut csv = csv::Writer::from_path(dir.join("fly.csv"))?;
        csv.write_record(FLY_COLUMNS)?;
        csv.flush()?;
        let mcap = if mcap {
            Some(FlightLog::create(&dir.join("run.mcap")).map_err(std::io::Error::other)?)
        } else {
            None
        };
        Ok(FlyLogWriter {
            csv,
            summary_path: dir.join("fly-summary.json"),
            mcap,
        })
    }

    /// Appends one row to `fly.csv` and flushes it; logs the pose, the
    /// planner's step and the GME estimate in `run.mcap`.
    pub fn row(&mut self, r: &FlyRow) -> std::io::Result<()> {
        if let Some(m) = &self.mcap {
            let v = &r.vehicle;
            m.pose(r.t_s, v.pos_m, DQuat::from_rotation_z(v.yaw_rad));
            let plan = r.plan.as_ref();
            m.planner(
                r.t_s,
                &PlannerStep {
                    pos_m: v.pos_m,
                    forces: plan.map(|p| p.forces).unwrap_or_default(),
                    setpoint_mps: r.setpoint.vel_mps,
                    status: r.status.as_ref().map_or(r.mode, PilotStatus::as_str),
                    escape_case: plan.map_or("none", |p| p.escape_case.as_str()),
                    escape_side: plan.map_or("none", |p| p.escape_side.as_str()),
                },
            );
            m.gme_estimate(r.t_s, r.gme_m, 0.0);
        }
        self.csv.write_record(record(r))?;
        self.csv.flush()
    }

    /// A scan handed to the pilot, logged in `run.mcap` in the body frame of
    /// the vehicle state it came with (yaw only: `fly` keeps no roll and pitch).
    pub fn scan(&self, scan: &LidarScan, vehicle: &VehicleState) {
        if let Some(m) = &self.mcap {
            let q = DQuat::from_rotation_z(vehicle.yaw_rad);
            m.scan(scan.t_s, &hits_in_body(scan, vehicle.pos_m, q));
        }
    }

    /// A GME report accepted at `t_arrival_s`, fixed at `t_fix_s`, in `run.mcap`.
    pub fn gme_report(&self, t_arrival_s: f64, t_fix_s: f64, pos_m: DVec3) {
        if let Some(m) = &self.mcap {
            m.gme_report(t_arrival_s, t_fix_s, pos_m);
        }
    }

    /// An event of the flight (`/autopilot` in `run.mcap`).
    pub fn event(&self, t_s: f64, text: &str) {
        if let Some(m) = &self.mcap {
            m.autopilot_event(t_s, text);
        }
    }

    /// Closes `run.mcap` (its index written). Dropping the writer closes it
    /// too; a process killed outright leaves the chunks written so far,
    /// which `mcap recover` reads.
    pub fn finish(&mut self) -> std::io::Result<()> {
        match self.mcap.take() {
            Some(m) => m.finish().map(|_| ()).map_err(std::io::Error::other),
            None => Ok(()),
        }
    }

    /// Replaces `fly-summary.json` with `summary`.
    pub fn summary(&self, summary: &FlySummary) -> std::io::Result<()> {
        let tmp = self.summary_path.with_extension("json.part");
        write_summary(summary, &tmp)?;
        std::fs::rename(&tmp, &self.summary_path)
    }
}

/// What `fly` counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FlyCounters {
    /// Setpoints sent.
    pub setpoints_sent: u64,
    /// Messages from systems that are neither the autopilot nor the GME (ignored).
    pub foreign: u64,
    /// Known messages from the autopilot that the bridge does not use (ignored).
    pub unused: u64,
    /// Messages before the autopilot was known (ignored).
    pub before_autopilot: u64,
    /// Sensor messages refused (frame or values).
    pub sensor_rejected: u64,
    /// 2-D scans (OBSTACLE_DISTANCE) used.
    pub scans_2d: u64,
    /// 3-D point sets (OBSTACLE_DISTANCE_3D) used.
    pub scans_3d: u64,
    /// 3-D points outside their min/max distance (scan markers included).
    pub points_out_of_range: u64,
    /// Frames missing from the autopilot's and the GME's sequence numbers
    /// (lost on the link).
    pub frames_lost: u64,
    /// Cells of 3-D point sets with lost frames filled from earlier sets
    /// (`obstacle_3d.fill_lost_s`).
    pub points_filled: u64,
    /// GME reports used.
    pub gme_reports: u64,
    /// GME reports dropped because the local origin was not known yet.
    pub gme_without_origin: u64,
    /// GME reports (FOLLOW_TARGET) from a system other than `mavlink.gme_system_id`.
    pub gme_rejected_source: u64,
    /// GME reports refused as implausible: no valid position, not finite,
    /// out of range of the origin, or a jump faster than a ground vehicle.
    pub gme_rejected_implausible: u64,
    /// GME reports the pilot's estimator set aside as outliers (beyond its
    /// innovation gate; docs/method.md).
    pub gme_outliers: u64,
    /// GME reports stamped with their arrival time (their own was not on the autopilot's clock).
    pub gme_arrival_stamped: u64,
    /// Range data (OBSTACLE_DISTANCE, DISTANCE_SENSOR) stamped with their arrival time.
    pub range_arrival_stamped: u64,
    /// Rows that could not be written to `fly.csv`.
    pub log_write_failures: u64,
    /// Vehicle states (LOCAL_POSITION_NED) used.
    pub states: u64,
    /// Sends the link could not make.
    pub send_failures: u64,
}

/// `fly-summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FlySummary {
    /// Why `fly` stopped.
    pub stop_reason: String,
    /// Counters of the messages `fly` handled.
    pub counters: FlyCounters,
    /// Counters of the decoder (malformed frames).
    pub decode: DecodeCounters,
    /// Frames dropped as malformed (bad checksum, truncated, unparsable payload).
    pub malformed: u64,
    /// Setpoints per second of autopilot time while streaming (the gaps of
    /// an autopilot's own takeoff, when none are sent, left out), Hz.
    pub setpoint_rate_hz: f64,
    /// Setpoints per second of wall time while streaming, Hz.
    pub setpoint_rate_wall_hz: f64,
    /// Autopilot time engaged, s.
    pub engaged_s: f64,
    /// The link's round trip in autopilot seconds (TIMESYNC, the median of
    /// the last answers), s; `null` when the autopilot did not answer.
    pub link_round_trip_s: Option<f64>,
    /// Events: (autopilot time s, text).
    pub events: Vec<(f64, String)>,
}

/// Writes the summary as pretty JSON at `path`.
pub fn write_summary(summary: &FlySummary, path: &Path) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let mut f = std::fs::File::create(path)?;
    f.write_all(json.as_bytes())?;
    f.write_all(b"\n")
}
