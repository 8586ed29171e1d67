//! The subcommands with clap arguments of their own.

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
