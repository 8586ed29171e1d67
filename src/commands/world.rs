//! `escapefield world SCENARIO --mavlink URL`: the command line of our
//! world around a real autopilot's simulated vehicle.

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use escapefield_sitl::surround::WorldOptions;

/// The command line of `escapefield world SCENARIO --mavlink URL`.
#[derive(Debug, Clone, clap::Args)]
pub struct WorldArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The autopilot's link, on which its telemetry arrives, e.g.
    /// `udpin:0.0.0.0:14550` (PX4 SITL's ground-station stream) or
    /// `tcp:127.0.0.1:5762` (an ArduPilot SITL serial port).
    #[arg(long, value_name = "URL")]
    pub mavlink: String,
    /// Where the range data and the GME's reports go, e.g.
    /// `udpout:127.0.0.1:14540` (where `fly --connect udpin:0.0.0.0:14540`
    /// listens); without it they go to the autopilot, for it to forward
    /// (PX4: MAV_x_FORWARD = 1 on both links).
    #[arg(long, value_name = "URL")]
    pub companion: Option<String>,
    /// Output folder for metrics.json, trajectory.csv and the figures
    /// (default `out/<scenario name>/world`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The vehicle's (the autopilot's) system id.
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    #[arg(long, default_value_t = 2, value_name = "ID")]
    pub gme_system_id: u8,
    /// Rate asked of the autopilot for LOCAL_POSITION_NED and ATTITUDE, Hz.
    #[arg(long, default_value_t = 50.0, value_name = "HZ")]
    pub state_rate_hz: f64,
    /// How a 3-D lidar's scans are thinned for the link.
    #[command(flatten)]
    pub points: super::PointsArgs,
    /// Give up when the vehicle is not armed within this long, s (wall clock).
    #[arg(long, default_value_t = 300.0, value_name = "S")]
    pub wait_arm_s: f64,
    /// After the start, the run fails when no vehicle state has come for
    /// this long, s (wall clock).
    #[arg(long, default_value_t = 3.0, value_name = "S")]
    pub state_timeout_s: f64,
    /// Simulated duration after arming, s (default: the scenario's `duration_s`).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
    /// Do not write the MCAP flight log `run.mcap`.
    #[arg(long)]
    pub no_mcap: bool,
}

/// Runs the scenario's world around the autopilot's vehicle, writes its
/// outputs, prints the summary; an error when the vehicle's state stopped
/// before the scenario's end (the outputs of what was flown are written).
pub fn run(args: &WorldArgs) -> Result<()> {
    let scenario = escapefield_scenario::load(&args.scenario)?;
    let options = WorldOptions {
        mavlink: args.mavlink.clone(),
        companion: args.companion.clone(),
        system_id: args.system_id,
        gme_system_id: args.gme_system_id,
        state_rate_hz: args.state_rate_hz,
        points: escapefield_sitl::PointsOptions {
            azimuth_stride: args.points.azimuth_stride,
            ring_stride: args.points.ring_stride,
            per_second: args.points.per_second,
        },
        wait_arm_s: args.wait_arm_s,
        state_timeout_s: args.state_timeout_s,
        duration_s: args.duration_s,
        quiet: args.quiet,
    };
    let outcome = escapefield_sitl::surround::surround(&scenario, &options)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name).join("world"));
    let metrics = super::write_run(&outcome.log, &dir, !args.no_mcap)?;
    let d = &outcome.decode;
    say!(
        "mavlink  {} vehicle states taken from boot time {:.3} s; {} frames in, {} malformed, {} unknown; {:.1} s wall for {:.1} s simulated",
        outcome.states,
        outcome.start_boot_s,
        d.frames,
        d.malformed(),
        d.unknown_id,
        outcome.wall_s,
        outcome.log.end_s
    );
    say!("written to {}", dir.display());
    if let Some(why) = outcome.cut_short {
        return Err(anyhow!("{why}"));
    }
    super::diverged_is_failure(&metrics)
}
