//! The subcommands with clap arguments of their own, and what `run`,
//! `sim` and `world` share: writing a run's outputs and the exit status of
//! a diverged simulation.

use std::path::Path;

use anyhow::{Context, Result};
use escapefield_eval::{Metrics, RunLog};

pub mod bench;
pub mod fly;
pub mod sim;
pub mod world;

/// How a 3-D lidar's scans are thinned for the MAVLink link
/// (`sim --mavlink` and `world`).
#[derive(Debug, Clone, clap::Args)]
pub struct PointsArgs {
    /// 3-D lidar: send every N-th azimuth of its beams.
    #[arg(long = "points-azimuth-stride", default_value_t = 2, value_name = "N")]
    pub azimuth_stride: usize,
    /// 3-D lidar: send every N-th ring of its beams.
    #[arg(long = "points-ring-stride", default_value_t = 2, value_name = "N")]
    pub ring_stride: usize,
    /// 3-D lidar: at most this many OBSTACLE_DISTANCE_3D points per second
    /// (the default fits a 921600 baud telemetry link beside the state
    /// stream); 0 for no limit (a UDP link).
    #[arg(long = "points-per-second", default_value_t = 2000.0, value_name = "N")]
    pub per_second: f64,
}

/// A run whose simulation diverged: its outputs are written, the status says so.
#[derive(Debug)]
pub struct Diverged;

impl std::fmt::Display for Diverged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the simulation diverged (a NaN or infinite state); the run stopped there")
    }
}

impl std::error::Error for Diverged {}

/// Writes a run's outputs into `dir` (metrics.json, trajectory.csv, the
/// figures, and run.mcap when `mcap`) and prints its summary.
pub fn write_run(log: &RunLog, dir: &Path, mcap: bool) -> Result<Metrics> {
    let metrics = escapefield_eval::write_run_outputs(log, dir)
        .with_context(|| format!("writing the outputs to {}", dir.display()))?;
    if mcap {
        escapefield_eval::write_run_mcap(log, &dir.join("run.mcap"))?;
    }
    say!("{}", escapefield_eval::summary_text(log, &metrics));
    Ok(metrics)
}

/// [`Diverged`] when the run's simulation diverged (exit status 3), else Ok.
pub fn diverged_is_failure(metrics: &Metrics) -> Result<()> {
    if metrics.diverged {
        return Err(Diverged.into());
    }
    Ok(())
}
