//! Perception: from lidar scans (or exact geometry) to tracked obstacles.
//!
//! The sensor side hands over either a [`LidarScan`] (world-frame beam
//! directions and ranges) or a list of [`ExactObstacle`]s (the `oracle`
//! sensor); [`Perception`] turns either into the same [`TrackedObstacle`]s.

use glam::DVec3;

use crate::geometry::Geometry;
use crate::types::{VehicleLimits, VehicleState};

mod cluster;
mod describe;
mod obstacle;
mod pass;
mod track;

pub use describe::{describe, describe_with, Grouping};
pub use pass::{
    is_mover, level_interval_s, swept_while_passing, PassPrediction, MOVER_MIN_SPEED_MPS,
};

/// One lidar beam of a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarBeam {
    /// Unit beam direction in the world frame (ENU).
    pub dir_world: DVec3,
    /// Measured range, m. No return (nothing within range, or a dropped beam)
    /// is `f64::INFINITY`; a real sensor may also send NaN or values beyond
    /// its range, which perception treats as no return.
    pub range_m: f64,
}

impl LidarBeam {
    /// Whether the beam is corrupt: a direction that is not finite, or a
    /// range that is NaN or negative (counted, and treated as no return).
    #[inline]
    pub fn is_corrupt(&self) -> bool {
        !self.dir_world.is_finite() || self.range_m.is_nan() || self.range_m < 0.0
    }
}

/// The number of corrupt beams among `beams` ([`LidarBeam::is_corrupt`]).
pub(crate) fn count_corrupt(beams: &[LidarBeam]) -> u64 {
    beams.iter().filter(|b| b.is_corrupt()).count() as u64
}

/// One lidar scan, taken at `t_s` from `origin_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct LidarScan {
    /// Time the scan was taken, s.
    pub t_s: f64,
    /// Sensor position in the world frame at the scan, m.
    pub origin_m: DVec3,
    /// Sensor's maximum range, m.
    pub max_range_m: f64,
    /// Number of azimuth steps per ring (beams are stored ring by ring,
    /// `beams[ring * azimuth_count + az]`).
    pub azimuth_count: usize,
    /// Number of elevation rings (1 for a 2-D lidar).
    pub ring_count: usize,
    /// Whether the azimuth covers the full circle (then the first and last
    /// beams of a ring are neighbours).
    pub azimuth_wraps: bool,
    /// The beams, ring by ring.
    pub beams: Vec<LidarBeam>,
}

/// An obstacle as the `oracle` sensor gives it: exact geometry and velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactObstacle {
    /// Stable identifier (the obstacle's index in the scenario file).
    pub id: u64,
    /// Its shape and pose now.
    pub geometry: Geometry,
    /// Its velocity, m/s.
    pub vel_mps: DVec3,
}

mod view;
pub use view::{Edge, ObstacleView, Passage, SideEdges};

/// A surface point of a perceived obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position in the world frame, m.
    pub pos_m: DVec3,
    /// The point lies at the edge of the sensor's coverage (its range or field
    /// of view): the obstacle may go on beyond it, so an extent that ends here
    /// is unknown, never short.
    pub cut: bool,
}

/// What is known of an obstacle's shape.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleShape {
    /// Exact geometry (the `oracle` sensor).
    Exact(Geometry),
    /// Lidar surface points of one cluster (thinned when large). Besides the
    /// measured points: where the cluster reaches down to the ground (or the
    /// ground hides its lower part), a footprint point at z = 0 below its
    /// lowest points; above (below) each point on the top (bottom) ring of
    /// the field of view, a `cut` point one ring spacing further, where the
    /// obstacle may go on.
    Points(Vec<SurfacePoint>),
}

/// An obstacle tracked from scan to scan (or handed over exactly by the oracle).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedObstacle {
    /// Track identifier, stable while the obstacle stays in view.
    pub id: u64,
    /// Time of the latest observation, s.
    pub t_s: f64,
    /// Its shape at `t_s`.
    pub shape: ObstacleShape,
    /// Estimated velocity, m/s (zero for a static obstacle).
    pub vel_mps: DVec3,
}

/// Settings of [`Perception`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionConfig {
    /// Radius of the drone's collision sphere, m.
    pub drone_radius_m: f64,
    /// Accepted clearance d0 from the collision sphere, m.
    pub clearance_m: f64,
    /// Lidar points lower than this are ground, m (default 0.3).
    pub ground_margin_m: f64,
    /// Neighbouring beams whose points are closer than this belong to the
    /// same obstacle, m (default 1.0).
    pub cluster_gap_m: f64,
    /// Neighbouring beams also belong to the same obstacle when the line
    /// between their points makes at least this angle with the farther beam,
    /// rad (default 10 deg, as Bogoslavskyi and Stachniss 2016: a surface
    /// seen up to 80 deg off its normal stays one cluster).
    pub cluster_min_angle_rad: f64,
    /// Clusters with more points are thinned to about this many, keeping the
    /// extreme points, the nearest one, the cut ones and every point near the
    /// drone's altitude (default 400).
    pub max_points_per_cluster: usize,
    /// A cluster is the same obstacle as a track if its centroid lies within
    /// `track_gate_m + half the larger of their box diagonals` of the track's
    /// predicted centroid, m (default 2.0).
    pub track_gate_m: f64,
    /// The boxes too must be near (our addition, default true): a cluster is
    /// associated with a track only if its box lies within `track_gate_m` of
    /// the track's latest box moved by its velocity. Under beam dropout a
    /// tall face breaks into fragments whose boxes' half diagonals widen the
    /// centroid gate to metres, and the fragments of the two faces of a 3.8 m
    /// gap swapped ids, so that an escape took the other face for its
    /// obstacle (false: the centroid gate alone).
    pub gate_by_box_gap: bool,
    /// Gain of the track velocity filter per scan (default 0.35: 10 % of a
    /// step left after 6 scans, 0.6 s at 10 Hz).
    pub velocity_gain: f64,
    /// Tracks slower than this are reported static, m/s (default 0.5); the
    /// threshold grows by `size/2 * v_across / range`, the apparent speed of
    /// the silhouette of a static obstacle of that size seen from a sensor
    /// moving across the line of sight at `v_across`.
    pub static_speed_mps: f64,
    /// A track's velocity is reported only after this many scans (default 3).
    pub min_track_hits: u32,
    /// Apparent speeds above this are treated as mis-associations and ignored
    /// (default 30 m/s).
    pub max_obstacle_speed_mps: f64,
    /// A track's velocity is measured over up to this long a baseline, which
    /// averages out the beam spacing in the positions of its edges, s
    /// (default 0.5).
    pub velocity_window_s: f64,
    /// Two successive velocity measurements of a track agree when they differ
    /// by less than this or 30 % of the newer, m/s (default 1.0).
    pub consistency_mps: f64,
    /// A track whose velocity is within this fraction of the sensor's speed
    /// of the sensor's velocity is reported static (default 0.3: a hit point
    /// sliding along a surface moves with the sensor; a mover gaining 1.5 to
    /// 2.5 m/s on a drone at 5 m/s is not that).
    pub with_sensor_fraction: f64,
    /// A track's velocity is measured against the oldest observation in the
    /// window that has a real (uncut) end on every axis (default true; false:
    /// the oldest, an axis without a real end counted as not moved).
    pub measurable_baseline: bool,
    /// Clusters whose bounding-box diagonal exceeds this are reported static,
    /// m (default 6.0: a car; what a lidar sees of anything larger changes
    /// with the viewpoint faster than it could move).
    pub max_moving_size_m: f64,
    /// A track that is not seen is kept this long for re-association (it is
    /// not reported meanwhile), s (default 0.5).
    pub track_keep_s: f64,
    /// A one-ring scan (a 2-D lidar) cannot tell how tall what it meets is:
    /// each of its points stands for a column from the ground up to this
    /// height, so that no side over or under it is taken on the ring's
    /// evidence alone, m (default: 10 m above the top of the altitude band).
    pub ring_column_top_m: f64,
}

/// How far above the altitude band a one-ring scan's columns reach, m.
const RING_COLUMN_ABOVE_BAND_M: f64 = 10.0;

impl PerceptionConfig {
    /// The settings for a vehicle: its radius and clearance, the other
    /// settings at their defaults.
    ///
    /// ```
    /// use escapefield_onboard::perception::PerceptionConfig;
    /// use escapefield_onboard::types::VehicleLimits;
    /// let cfg = PerceptionConfig::from_limits(&VehicleLimits::default());
    /// assert_eq!((cfg.drone_radius_m, cfg.clearance_m), (0.3, 1.0));
    /// ```
    pub fn from_limits(limits: &VehicleLimits) -> Self {
        PerceptionConfig {
            drone_radius_m: limits.radius_m,
            clearance_m: limits.clearance_m,
            ground_margin_m: 0.3,
            cluster_gap_m: 1.0,
            cluster_min_angle_rad: 10f64.to_radians(),
            max_points_per_cluster: 400,
            track_gate_m: 2.0,
            gate_by_box_gap: true,
            velocity_gain: 0.35,
            static_speed_mps: 0.5,
            min_track_hits: 3,
            max_obstacle_speed_mps: 30.0,
            velocity_window_s: 0.5,
            consistency_mps: 1.0,
            with_sensor_fraction: 0.3,
            measurable_baseline: true,
            max_moving_size_m: 6.0,
            track_keep_s: 0.5,
            ring_column_top_m: limits.max_altitude_m + RING_COLUMN_ABOVE_BAND_M,
        }
    }
}

impl Default for PerceptionConfig {
    /// [`PerceptionConfig::from_limits`] of the default [`VehicleLimits`].
    fn default() -> Self {
        PerceptionConfig::from_limits(&VehicleLimits::default())
    }
}

/// Perception: turns lidar scans (clustered and tracked) or the oracle's
/// exact obstacles into the current list of [`TrackedObstacle`]s.
#[derive(Debug, Clone)]
pub struct Perception {
    cfg: PerceptionConfig,
    obstacles: Vec<TrackedObstacle>,
    tracker: track::Tracker,
    scratch: cluster::Scratch,
    /// Time and origin of the previous scan, for the sensor's velocity.
    last_scan: Option<(f64, DVec3)>,
}

impl Perception {
    /// A perception with no obstacle yet.
    ///
    /// ```
    /// use escapefield_onboard::perception::{Perception, PerceptionConfig};
    /// let p = Perception::new(PerceptionConfig::default());
    /// assert!(p.obstacles().is_empty());
    /// ```
    pub fn new(cfg: PerceptionConfig) -> Self {
        Perception {
            cfg,
            obstacles: Vec::new(),
            tracker: track::Tracker::default(),
            scratch: cluster::Scratch::default(),
            last_scan: None,
        }
    }

    /// The settings in use.
    ///
    /// ```
    /// use escapefield_onboard::perception::{Perception, PerceptionConfig};
    /// let p = Perception::new(PerceptionConfig::default());
    /// assert_eq!(p.config().ground_margin_m, 0.3);
    /// ```
    pub fn config(&self) -> &PerceptionConfig {
        &self.cfg
    }

    /// A new lidar scan: clusters its points, associates the clusters with
    /// the tracks of earlier scans, estimates their velocities, and replaces
    /// the obstacle list with what this scan sees. `vehicle` supplies the
    /// sensor position when the scan's origin is not finite.
    ///
    /// ```
    /// use escapefield_onboard::perception::{LidarBeam, LidarScan, Perception, PerceptionConfig};
    /// use escapefield_onboard::types::VehicleState;
    /// use glam::DVec3;
    /// // Three beams of one ring hit a wall 10 m ahead; one misses.
    /// let beams = [0.0f64, 0.02, 0.04, 0.06]
    ///     .iter()
    ///     .enumerate()
    ///     .map(|(i, &az)| LidarBeam {
    ///         dir_world: DVec3::new(az.cos(), az.sin(), 0.0),
    ///         range_m: if i < 3 { 10.0 / az.cos() } else { f64::INFINITY },
    ///     })
    ///     .collect();
    /// let scan = LidarScan {
    ///     t_s: 0.0, origin_m: DVec3::new(0.0, 0.0, 10.0), max_range_m: 40.0,
    ///     azimuth_count: 4, ring_count: 1, azimuth_wraps: false, beams,
    /// };
    /// let vehicle = VehicleState { t_s: 0.0, pos_m: scan.origin_m, vel_mps: DVec3::ZERO, yaw_rad: 0.0 };
    /// let mut p = Perception::new(PerceptionConfig::default());
    /// p.update_scan(&scan, &vehicle);
    /// assert_eq!(p.obstacles().len(), 1);
    /// assert!((p.obstacles()[0].distance(scan.origin_m) - 10.0).abs() < 1e-9);
    /// ```
    ///
    /// Returns the number of corrupt beams in the scan
    /// ([`LidarBeam::is_corrupt`]), counted in the clustering's own pass.
    pub fn update_scan(&mut self, scan: &LidarScan, vehicle: &VehicleState) -> u64 {
        let origin_m = if scan.origin_m.is_finite() {
            scan.origin_m
        } else {
            vehicle.pos_m
        };
        let t_s = [scan.t_s, vehicle.t_s, self.tracker.last_t_s()]
            .into_iter()
            .find(|t| t.is_finite())
            .unwrap_or(0.0);
        if !origin_m.is_finite() {
            self.obstacles.clear();
            return count_corrupt(&scan.beams);
        }
        // The sensor's velocity: from the scan origins, else the vehicle's.
        let from_scans = self.last_scan.and_then(|(t0, o0)| {
            let dt = t_s - t0;
            let v = (origin_m - o0) / dt;
            (dt > 1e-6 && dt < 1.0 && v.is_finite()).then_some(v)
        });
        let sensor_vel_mps = from_scans
            .or_else(|| vehicle.vel_mps.is_finite().then_some(vehicle.vel_mps))
            .unwrap_or(DVec3::ZERO);
        self.last_scan = Some((t_s, origin_m));
        let (clusters, corrupt_beams) =
            cluster::cluster_scan(&self.cfg, scan, origin_m, &mut self.scratch);
        self.obstacles = self
            .tracker
            .update(&self.cfg, t_s, origin_m, sensor_vel_mps, clusters);
        corrupt_beams
    }

    /// The oracle's exact obstacles at `t_s` replace the obstacle list
    /// (shapes with a non-finite or negative parameter are dropped, a
    /// non-finite velocity counts as zero).
    ///
    /// ```
    /// use escapefield_onboard::geometry::Geometry;
    /// use escapefield_onboard::perception::{ExactObstacle, Perception, PerceptionConfig};
    /// use glam::DVec3;
    /// let mut p = Perception::new(PerceptionConfig::default());
    /// let sphere = Geometry::Sphere { center_m: DVec3::new(5.0, 0.0, 0.0), radius_m: 1.0 };
    /// p.update_exact(1.0, &[ExactObstacle { id: 7, geometry: sphere, vel_mps: DVec3::ZERO }]);
    /// assert_eq!(p.obstacles()[0].id, 7);
    /// assert!((p.obstacles()[0].distance(DVec3::ZERO) - 4.0).abs() < 1e-12);
    /// ```
    pub fn update_exact(&mut self, t_s: f64, obstacles: &[ExactObstacle]) {
        let t_s = if t_s.is_finite() { t_s } else { 0.0 };
        self.obstacles = obstacles
            .iter()
            .filter(|o| o.geometry.is_valid())
            .map(|o| TrackedObstacle {
                id: o.id,
                t_s,
                shape: ObstacleShape::Exact(o.geometry),
                vel_mps: if o.vel_mps.is_finite() {
                    o.vel_mps
                } else {
                    DVec3::ZERO
                },
            })
            .collect();
    }

    /// The current obstacles (see [`Perception::update_scan`] and
    /// [`Perception::update_exact`] for examples).
    pub fn obstacles(&self) -> &[TrackedObstacle] {
        &self.obstacles
    }
}
