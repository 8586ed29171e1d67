//! `escapefield sim SCENARIO --mavlink URL`: the simulator as a PX4-like
//! autopilot on MAVLink.
//!
//! The world of the scenario ([`escapefield_sim::Simulation`]) is stepped at
//! [`PHYSICS_DT_S`](escapefield_sim::PHYSICS_DT_S) under the velocity command of the autopilot's mode
//! ([`autopilot::Autopilot`]): in OFFBOARD the companion's setpoints, else a
//! position hold. The scenario's clock starts when the vehicle is first
//! armed; until then the world waits (the GME stands at its start) while the
//! autopilot already talks. It sends HEARTBEAT (PX4, quadrotor),
//! LOCAL_POSITION_NED and ATTITUDE, GLOBAL_POSITION_INT, GPS_GLOBAL_ORIGIN and
//! HOME_POSITION (from `world.origin_lat_lon_alt`), EXTENDED_SYS_STATE,
//! SYS_STATUS, the lidar (OBSTACLE_DISTANCE and DISTANCE_SENSOR up and down
//! for a 2-D lidar, OBSTACLE_DISTANCE_3D for a 3-D one) and the GME's
//! reports (FOLLOW_TARGET, and GLOBAL_POSITION_INT from the GME's own system
//! id). It runs in real time or `--speed-factor` times faster and logs the
//! same [`RunLog`] as `escapefield run`, with empty force columns.

pub mod autopilot;
mod face;
pub mod sensors;
pub mod telemetry;

use std::path::PathBuf;

use escapefield_scenario::{Scenario, SensorKind};
use escapefield_sim::log::RunLog;

use crate::codec::DecodeCounters;
use crate::link::{Link, LinkError};
use autopilot::AutopilotCounters;

/// The command line of `escapefield sim SCENARIO --mavlink URL`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The MAVLink link, e.g. `udpout:127.0.0.1:14540` (where PX4 SITL sends
    /// its offboard stream), `udpin:0.0.0.0:14550`, `tcpin:127.0.0.1:5760`.
    #[arg(long, value_name = "URL")]
    pub mavlink: String,
    /// Simulated seconds per wall-clock second (1 = real time).
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed_factor: f64,
    /// Output folder for metrics.json, trajectory.csv and the figures
    /// (default `out/<scenario name>/mavlink`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Offboard-loss time, s (PX4 COM_OF_LOSS_T): with no setpoint for this
    /// long OFFBOARD falls back to Hold.
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub of_loss_s: f64,
    /// System id of the autopilot.
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    #[arg(long, default_value_t = 2, value_name = "ID")]
    pub gme_system_id: u8,
    /// Rate of LOCAL_POSITION_NED and ATTITUDE, Hz.
    #[arg(long, default_value_t = 100.0, value_name = "HZ")]
    pub state_rate_hz: f64,
    /// 3-D lidar: send every N-th azimuth of its beams.
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub points_azimuth_stride: usize,
    /// 3-D lidar: send every N-th ring of its beams.
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub points_ring_stride: usize,
    /// 3-D lidar: at most this many OBSTACLE_DISTANCE_3D points per second
    /// (the default fits a 921600 baud telemetry link beside the state
    /// stream); 0 for no limit (a UDP link).
    #[arg(long, default_value_t = 2000.0, value_name = "N")]
    pub points_per_second: f64,
    /// Give up when nothing has armed the vehicle within this long, s (wall clock).
    #[arg(long, default_value_t = 300.0, value_name = "S")]
    pub wait_arm_s: f64,
    /// Simulated duration after arming, s (default: the scenario's `duration_s`).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Lockstep with the companion: in OFFBOARD, before each physics step
    /// wait (up to 0.5 s of wall clock) until the setpoint of the latest
    /// control tick has come, as if the companion took no time. The
    /// companion must stamp its setpoints with the `time_boot_ms` of the
    /// state it planned on (`fly` does). Makes runs repeatable on a loaded machine.
    #[arg(long)]
    pub lockstep: bool,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
}

/// Why `sim --mavlink` could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimFaceError {
    /// The link could not be opened.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The scenario's sensor has no MAVLink form.
    #[error("scenario `{0}`: sensor.kind = \"oracle\" has no MAVLink form; use \"lidar\" or \"lidar2d\"")]
    Oracle(String),
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// Nobody armed the vehicle in time.
    #[error("no companion armed the vehicle within {0} s (wall clock); is `fly` running with --arm-and-takeoff, or a pilot arming it?")]
    NotArmed(f64),
}

/// What a MAVLink-driven simulation did.
#[derive(Debug, Clone)]
pub struct SimOutcome {
    /// The log, as `escapefield run` writes it (no forces, no planner status).
    pub log: RunLog,
    /// What the autopilot received.
    pub autopilot: AutopilotCounters,
    /// What the decoder saw.
    pub decode: DecodeCounters,
    /// Events (mode changes, failsafes), with their autopilot times, s.
    pub events: Vec<(f64, String)>,
    /// Autopilot boot time at which the scenario started (the first arming), s.
    pub start_boot_s: f64,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
}

/// Runs `scenario` as a PX4-like autopilot on the MAVLink link `args.mavlink`.
pub fn simulate(scenario: &Scenario, args: &SimArgs) -> Result<SimOutcome, SimFaceError> {
    if scenario.sensor.kind == SensorKind::Oracle {
        return Err(SimFaceError::Oracle(scenario.name.clone()));
    }
    if !(args.speed_factor.is_finite() && args.speed_factor > 0.0) {
        return Err(SimFaceError::Setting(format!(
            "--speed-factor must be a positive number, got {}",
            args.speed_factor
        )));
    }
    for (name, v) in [
        ("--of-loss-s", args.of_loss_s),
        ("--state-rate-hz", args.state_rate_hz),
        ("--wait-arm-s", args.wait_arm_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimFaceError::Setting(format!(
                "{name} must be positive, got {v}"
            )));
        }
    }
    let link = Link::open(&args.mavlink)?;
    let face = face::Face::new(scenario, args, link);
    if !args.quiet {
        eprintln!(
            "sim: scenario `{}` as a PX4-like autopilot (system {}) on {} at {}x real time; the scenario starts when the vehicle is armed{}",
            scenario.name,
            args.system_id,
            args.mavlink,
            args.speed_factor,
            face.describe()
        );
    }
    face.run()
}

/// `escapefield sim SCENARIO --mavlink URL`: runs it, writes metrics.json,
/// trajectory.csv and the figures to the output folder, prints the summary.
pub fn run_sim(args: &SimArgs) -> anyhow::Result<()> {
    let scenario = escapefield_scenario::load(&args.scenario)?;
    let outcome = simulate(&scenario, args)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name).join("mavlink"));
    let metrics = escapefield_eval::write_run_outputs(&outcome.log, &dir)?;
    println!("{}", escapefield_eval::summary_text(&outcome.log, &metrics));
    let c = &outcome.autopilot;
    let d = &outcome.decode;
    println!(
        "mavlink  {} setpoints taken, {} refused; {} commands ({} refused); {} offboard losses; {} frames in, {} malformed, {} unknown; {:.1} s wall for {:.1} s simulated",
        c.setpoints,
        c.setpoints_rejected,
        c.commands,
        c.commands_refused,
        c.offboard_losses,
        d.frames,
        d.malformed(),
        d.unknown_id,
        outcome.wall_s,
        outcome.log.end_s
    );
    println!("written to {}", dir.display());
    Ok(())
}
