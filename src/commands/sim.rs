//! `escapefield sim SCENARIO --mavlink URL`: the command line of the
//! simulator acting as a PX4-like autopilot.

use std::path::PathBuf;

use anyhow::Result;
use escapefield_sitl::{Firmware, SimOptions};

/// The command line of `escapefield sim SCENARIO --mavlink URL`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The MAVLink link, e.g. `udpout:127.0.0.1:14540` (where PX4 SITL sends
    /// its offboard stream), `udpin:0.0.0.0:14550`, `tcpin:127.0.0.1:5760`.
    #[arg(long, value_name = "URL")]
    pub mavlink: String,
    /// A second link, as PX4's ground-station instance beside its onboard
    /// one: the same stream goes out on it and commands are taken from it
    /// (e.g. for `escapefield world --mavlink`).
    #[arg(long, value_name = "URL")]
    pub gcs: Option<String>,
    /// Only the vehicle, as PX4 SIH is: no obstacles, no range data, no GME
    /// reports (`escapefield world` supplies them).
    #[arg(long)]
    pub vehicle_only: bool,
    /// Simulated seconds per wall-clock second (1 = real time).
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed_factor: f64,
    /// Output folder for metrics.json, trajectory.csv and the figures
    /// (default `out/<scenario name>/mavlink`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Offboard-loss time, s: PX4's COM_OF_LOSS_T (default 1; with no
    /// setpoint for this long OFFBOARD falls back to Hold) or ArduPilot's
    /// GUID_TIMEOUT (default 3; GUIDED then holds position).
    #[arg(long, value_name = "S")]
    pub of_loss_s: Option<f64>,
    /// PX4's `MPC_XY_VEL_MAX`, m/s: offboard velocity setpoints are clamped
    /// at it horizontally, as PX4 does (its default 12).
    #[arg(long = "mpc-xy-vel-max", default_value_t = 12.0, value_name = "MPS")]
    pub xy_vel_max_mps: f64,
    /// System id of the autopilot.
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    #[arg(long, default_value_t = 2, value_name = "ID")]
    pub gme_system_id: u8,
    /// Rate of LOCAL_POSITION_NED and ATTITUDE, Hz.
    #[arg(long, default_value_t = 100.0, value_name = "HZ")]
    pub state_rate_hz: f64,
    /// How a 3-D lidar's scans are thinned for the link.
    #[command(flatten)]
    pub points: super::PointsArgs,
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
    /// Do not write the MCAP flight log `run.mcap`.
    #[arg(long)]
    pub no_mcap: bool,
    /// The autopilot to behave as: `px4` (OFFBOARD, COM_OF_LOSS_T, the
    /// MPC_XY_VEL_MAX clamp) or `ardupilot` (ArduCopter: GUIDED with its
    /// takeoff, GUID_TIMEOUT = --of-loss-s, WPNAV_SPEED = --mpc-xy-vel-max,
    /// no EXTENDED_SYS_STATE).
    #[arg(long, value_enum, default_value = "px4")]
    pub firmware: FirmwareArg,
    /// The range sensor's and the GME tracker's clocks run this far ahead
    /// of the autopilot's (negative: behind), s: their time stamps are theirs.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub sender_clock_offset_s: f64,
    /// Home lies this far above the local frame's origin (PX4 SIH: 0.17), m:
    /// local positions are reported from an origin that much lower.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "M",
        allow_negative_numbers = true
    )]
    pub home_above_origin_m: f64,
    /// A pilot takes off first: at 1 s of boot time the vehicle arms in
    /// POSCTL (LOITER) and climbs to this height, m; a companion then
    /// takes over in the air.
    #[arg(long, value_name = "M")]
    pub pilot_takeoff_m: Option<f64>,
    /// The autopilot restarts once at this boot time, s, if still disarmed
    /// (a reboot before takeoff: silent for 1 s of wall clock, then its
    /// clock from 0, mode and parameters as at power-on).
    #[arg(long, value_name = "S")]
    pub reboot_at_s: Option<f64>,
    /// Set a parameter of the simulated autopilot before boot, in its own
    /// name and units, e.g. `--param WPNAV_ACCEL=500` (ArduPilot, cm/s/s)
    /// or `--param MPC_ACC_HOR=5` (PX4, m/s^2); repeatable.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    pub params: Vec<(String, f32)>,
}

/// `NAME=VALUE` of `--param`.
fn parse_param(text: &str) -> Result<(String, f32), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}`: expected NAME=VALUE"))?;
    let value: f32 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: the value is not a number"))?;
    Ok((name.trim().to_string(), value))
}

/// `--firmware`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FirmwareArg {
    /// PX4.
    Px4,
    /// ArduPilot (ArduCopter).
    Ardupilot,
}

/// Runs the scenario as an autopilot, writes its outputs, prints the summary.
pub fn run(args: &SimArgs) -> Result<()> {
    let scenario = escapefield_scenario::load(&args.scenario)?;
    let options = SimOptions {
        mavlink: args.mavlink.clone(),
        gcs: args.gcs.clone(),
        vehicle_only: args.vehicle_only,
        speed_factor: args.speed_factor,
        of_loss_s: args.of_loss_s.unwrap_or(match args.firmware {
            FirmwareArg::Px4 => 1.0,
            FirmwareArg::Ardupilot => 3.0,
        }),
        xy_vel_max_mps: args.xy_vel_max_mps,
        system_id: args.system_id,
        gme_system_id: args.gme_system_id,
        state_rate_hz: args.state_rate_hz,
        points: escapefield_sitl::PointsOptions {
            azimuth_stride: args.points.azimuth_stride,
            ring_stride: args.points.ring_stride,
            per_second: args.points.per_second,
        },
        wait_arm_s: args.wait_arm_s,
        duration_s: args.duration_s,
        lockstep: args.lockstep,
        quiet: args.quiet,
        firmware: match args.firmware {
            FirmwareArg::Px4 => Firmware::Px4,
            FirmwareArg::Ardupilot => Firmware::ArduPilot,
        },
        sender_clock_offset_s: args.sender_clock_offset_s,
        pilot_takeoff_m: args.pilot_takeoff_m,
        reboot_at_s: args.reboot_at_s,
        home_above_origin_m: args.home_above_origin_m,
        params: args.params.clone(),
    };
    let outcome = escapefield_sitl::simulate(&scenario, &options)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name).join("mavlink"));
    let metrics = super::write_run(&outcome.log, &dir, !args.no_mcap)?;
    let c = &outcome.autopilot;
    let d = &outcome.decode;
    say!(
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
    say!("written to {}", dir.display());
    super::diverged_is_failure(&metrics)
}
