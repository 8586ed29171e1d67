//! `escapefield fly`: the command line of the companion-computer program.

use std::path::PathBuf;

use anyhow::Result;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::FlyOptions;

/// The command line of `escapefield fly`.
#[derive(Debug, Clone, clap::Args)]
pub struct FlyArgs {
    /// The autopilot link, e.g. `udpin:0.0.0.0:14540` (PX4 SITL's offboard
    /// port), `tcpout:127.0.0.1:5762` (ArduPilot SITL), `serial:/dev/ttyAMA0:921600`.
    #[arg(long, value_name = "URL")]
    pub connect: String,
    /// Config file (TOML; see docs/flying.md). Without it every key has its default.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Arm, take off to the minimum altitude and follow. Without it `fly`
    /// never arms or takes off: it engages once a pilot has the vehicle armed in the air.
    #[arg(long)]
    pub arm_and_takeoff: bool,
    /// Planner name (overrides the config's `fly.planner`); `NAME:bare`
    /// flies it without the braking guarantee.
    #[arg(long, value_name = "NAME")]
    pub planner: Option<String>,
    /// Write fly.csv, fly-summary.json and the MCAP flight log run.mcap to this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// With --out: do not write run.mcap.
    #[arg(long)]
    pub no_mcap: bool,
    /// Give up when no autopilot HEARTBEAT arrives within this long, s
    /// (wall clock; 0 waits for ever).
    #[arg(long, default_value_t = 0.0, value_name = "S")]
    pub wait_s: f64,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
}

/// Flies, writes the log with `--out` as it goes, prints the summary. A
/// stop by the autopilot or the pilot (mode left, disarm, link lost) or by
/// SIGINT/SIGTERM (the vehicle handed back to the autopilot's hold mode) is a
/// normal end; failing to engage is an error.
pub fn run(args: &FlyArgs) -> Result<()> {
    let cfg = match &args.config {
        Some(p) => FlyConfig::load(p)?,
        None => FlyConfig::defaults()?,
    };
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&stop))?;
    }
    let options = FlyOptions {
        connect: args.connect.clone(),
        arm_and_takeoff: args.arm_and_takeoff,
        planner: args.planner.clone(),
        wait_s: args.wait_s,
        quiet: args.quiet,
        out: args.out.clone(),
        no_mcap: args.no_mcap,
        stop: Some(stop),
    };
    let outcome = escapefield_mavlink::fly(&cfg, &options)?;
    let s = &outcome.summary;
    say!("fly: {}", s.stop_reason);
    say!(
        "fly: {} setpoints at {:.1} Hz (autopilot clock), {:.1} s engaged; ignored: {} malformed frames, {} unknown messages, {} foreign, {} unused",
        s.counters.setpoints_sent, s.setpoint_rate_hz, s.engaged_s, s.malformed, s.decode.unknown_id,
        s.counters.foreign, s.counters.unused
    );
    if outcome.stop.is_failure() {
        anyhow::bail!("fly: {}", outcome.stop);
    }
    Ok(())
}
