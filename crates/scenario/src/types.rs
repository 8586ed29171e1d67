//! The validated scenario: plain data, with the defaults of the scenario file.
//!
//! Every field is in SI units and the ENU frame (x east, y north, z up; the
//! ground is z = 0). Angles keep the file's degrees where the name says `_deg`.

use std::collections::BTreeMap;

use glam::{DVec2, DVec3};

/// One validated scenario file: the drone, what it follows, what it senses and
/// what is in its way.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Short name, used for output folders (required, non-empty, no path separators).
    pub name: String,
    /// Free text describing the scene.
    pub description: String,
    /// Simulated duration of a run, s.
    pub duration_s: f64,
    /// Seed for sensor noise, report loss, gusts and anything else random.
    pub seed: u64,
    /// Where the ENU frame sits on the Earth.
    pub world: WorldCfg,
    /// The drone: start, dynamics model and limits.
    pub drone: DroneCfg,
    /// How the drone follows the GME and how GME reports reach it.
    pub follow: FollowCfg,
    /// The obstacle sensor.
    pub sensor: SensorCfg,
    /// Mean wind and gusts.
    pub wind: WindCfg,
    /// The ground vehicle the drone follows (GME) and its route.
    pub gme: GmeCfg,
    /// The obstacles, in file order (possibly none).
    pub obstacles: Vec<ObstacleCfg>,
    /// `[planner.NAME]` tables, kept raw for each planner to deserialize.
    pub planner: BTreeMap<String, toml::Table>,
    /// `[shield]`: the braking guarantee.
    pub shield: ShieldCfg,
}

/// `[shield]`: the braking guarantee's constants (docs/method.md, "The
/// braking guarantee"); the tilt comes from `[drone] max_tilt_deg`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShieldCfg {
    /// On under every planner (`false`: the planner alone, the paper's behaviour).
    pub enabled: bool,
    /// With `enabled = false`, the horizontal setpoint still no faster than
    /// the vehicle can stop from within the sensor's range (`false`: the paper's).
    pub range_speed: bool,
    /// Clearance kept beyond the drone's radius at the end of every stop, m.
    pub min_clearance_m: f64,
    /// The vehicle's reaction time constant, s.
    pub reaction_s: f64,
    /// Share of the tilt-limited deceleration counted on, dimensionless.
    pub brake_fraction: f64,
    /// The autopilot's own horizontal acceleration limit, m/s² (0: none).
    pub autopilot_accel_mps2: f64,
    /// The range sensor's reach, m (`None`: the `[sensor]`'s range, or 40 m in `fly`).
    pub sensor_range_m: Option<f64>,
    /// The time between range scans, s (`None`: the `[sensor]`'s, or 0.1 s in `fly`).
    pub scan_period_s: Option<f64>,
    /// The autopilot's horizontal velocity gain, 1/s (PX4 `MPC_XY_VEL_P_ACC`).
    pub velocity_gain_per_s: f64,
}

impl Default for ShieldCfg {
    fn default() -> Self {
        let d = escapefield_onboard::pilot::ShieldConfig::default();
        Self {
            enabled: d.enabled,
            range_speed: d.range_speed,
            min_clearance_m: d.min_clearance_m,
            reaction_s: d.reaction_s,
            brake_fraction: d.brake_fraction,
            autopilot_accel_mps2: d.autopilot_accel_mps2,
            sensor_range_m: None,
            scan_period_s: None,
            velocity_gain_per_s: d.velocity_gain_per_s,
        }
    }
}

/// `[world]`: the geodetic anchor of the ENU frame.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldCfg {
    /// Latitude (deg), longitude (deg) and altitude (m, above the ellipsoid) of the ENU origin.
    pub origin_lat_lon_alt: [f64; 3],
}

impl Default for WorldCfg {
    /// PX4 SITL's default home.
    fn default() -> Self {
        Self {
            origin_lat_lon_alt: [47.397742, 8.545594, 488.0],
        }
    }
}

/// `[drone]`: the drone's start, its model and the limits the planners count on.
#[derive(Debug, Clone, PartialEq)]
pub struct DroneCfg {
    /// Start position, m (ENU).
    pub start: DVec3,
    /// Which vehicle model flies.
    pub dynamics: Dynamics,
    /// Radius of the collision sphere, m.
    pub radius_m: f64,
    /// Lowest altitude kept after the climb, m.
    pub min_altitude_m: f64,
    /// Highest altitude allowed, m.
    pub max_altitude_m: f64,
    /// Accepted clearance d0, m, measured from the collision sphere.
    pub clearance_m: f64,
    /// Average sideways speed V_m of an escape manoeuvre, m/s.
    pub sideways_speed_mps: f64,
    /// Horizontal speed limit, m/s.
    pub max_speed_mps: f64,
    /// Climb speed limit, m/s (PX4 MPC_Z_VEL_MAX_UP).
    pub climb_speed_mps: f64,
    /// Descent speed limit, m/s (PX4 MPC_Z_VEL_MAX_DN).
    pub descent_speed_mps: f64,
    /// Horizontal acceleration the planner counts on and the point-mass model's limit, m/s².
    pub max_accel_mps2: f64,
    /// Largest tilt, deg (PX4 MPC_TILTMAX_AIR).
    pub max_tilt_deg: f64,
    /// Planner steps (velocity setpoints) per second, Hz.
    pub control_rate_hz: f64,
}

impl Default for DroneCfg {
    fn default() -> Self {
        Self {
            start: DVec3::ZERO,
            dynamics: Dynamics::Quadrotor,
            radius_m: 0.3,
            min_altitude_m: 10.0,
            max_altitude_m: 120.0,
            clearance_m: 1.0,
            sideways_speed_mps: 5.0,
            max_speed_mps: 25.0,
            climb_speed_mps: 3.0,
            descent_speed_mps: 1.5,
            max_accel_mps2: 5.0,
            max_tilt_deg: 45.0,
            control_rate_hz: 20.0,
        }
    }
}

/// The vehicle model (`drone.dynamics`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dynamics {
    /// `"quadrotor"`: an Iris-like quadrotor with a PX4-like controller.
    #[default]
    Quadrotor,
    /// `"point-mass"`: a point with bounded acceleration.
    PointMass,
}

/// `[follow]`: the follow point and the GME's position reports.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowCfg {
    /// Follow point relative to the GME, m: along, left and up of the GME heading.
    pub offset_m: DVec3,
    /// Period of the GME position reports, s.
    pub report_period_s: f64,
    /// Delay from a report's fix to its arrival on the drone, s.
    pub report_latency_s: f64,
    /// Probability that a report is lost, in [0, 1].
    pub report_loss: f64,
    /// Standard deviation of each reported horizontal coordinate, m.
    pub report_noise_m: f64,
    /// Each report's latency is `report_latency_s` plus a uniform draw in
    /// `[0, report_latency_jitter_s]`, s; reports still arrive in order
    /// (a report never overtakes the one before it).
    pub report_latency_jitter_s: f64,
    /// Probability that a report is an outlier, in [0, 1]: its position is
    /// `outlier_m` off the truth in a random horizontal direction.
    pub outlier_fraction: f64,
    /// How far off an outlier report is, m.
    pub outlier_m: f64,
    /// Windows `[t0, t1]` of the scenario's time, s, in which no report
    /// arrives (a GME link outage); the reports due then are lost.
    pub report_outages_s: Vec<[f64; 2]>,
    /// Reach the minimum altitude before moving horizontally.
    pub climb_first: bool,
    /// What the drone's yaw does.
    pub yaw: YawCfg,
}

impl Default for FollowCfg {
    fn default() -> Self {
        Self {
            offset_m: DVec3::new(0.0, 0.0, 10.0),
            report_period_s: 0.3,
            report_latency_s: 0.0,
            report_loss: 0.0,
            report_noise_m: 0.0,
            report_latency_jitter_s: 0.0,
            outlier_fraction: 0.0,
            outlier_m: 30.0,
            report_outages_s: Vec::new(),
            climb_first: true,
            yaw: YawCfg::FaceGme,
        }
    }
}

/// The drone's yaw policy (`follow.yaw`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum YawCfg {
    /// `"face-gme"`: turn toward the GME.
    #[default]
    FaceGme,
    /// `"keep"`: keep the initial yaw.
    Keep,
}

/// `[sensor]`: the obstacle sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorCfg {
    /// Which sensor.
    pub kind: SensorKind,
    /// Maximum range, m.
    pub range_m: f64,
    /// Scans per second, Hz.
    pub rate_hz: f64,
    /// Horizontal field of view, deg, centred on the heading (360 = all around).
    pub azimuth_fov_deg: f64,
    /// Angle between beams in azimuth, deg.
    pub azimuth_step_deg: f64,
    /// Lowest and highest beam elevation, deg (ignored by `lidar2d`).
    pub elevation_deg: [f64; 2],
    /// Angle between rings in elevation, deg.
    pub elevation_step_deg: f64,
    /// Standard deviation of the range noise, m.
    pub noise_std_m: f64,
    /// Probability that a beam returns nothing, in [0, 1].
    pub dropout: f64,
    /// How the sensor is mounted; `None` is the kind's default
    /// ([`SensorCfg::mount`]).
    pub mount: Option<SensorMount>,
    /// Windows `[t0, t1]` of the scenario's time, s, in which the sensor
    /// delivers nothing (an outage: no scan, no exact geometry).
    pub outages_s: Vec<[f64; 2]>,
}

/// Whether `t_s` lies in one of `windows` (`[t0, t1]`, s, both ends included).
pub fn in_windows(windows: &[[f64; 2]], t_s: f64) -> bool {
    windows.iter().any(|w| t_s >= w[0] && t_s <= w[1])
}

impl SensorCfg {
    /// The mount in effect: the one given, else `body` for a 3-D lidar and
    /// `level` for a `lidar2d` (an rp-Lidar-like ring is flown level: tilted
    /// with the body, its ring would meet the ground `h / tan(tilt)` ahead).
    pub fn mount(&self) -> SensorMount {
        self.mount.unwrap_or(match self.kind {
            SensorKind::Lidar2d => SensorMount::Level,
            SensorKind::Lidar | SensorKind::Oracle => SensorMount::Body,
        })
    }
}

/// How the lidar is mounted (`sensor.mount`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorMount {
    /// `"body"`: fixed to the body, tilting with it.
    Body,
    /// `"level"`: turns with the body's yaw, kept level in roll and pitch (a gimbal).
    Level,
}

impl Default for SensorCfg {
    fn default() -> Self {
        Self {
            kind: SensorKind::Lidar,
            range_m: 40.0,
            rate_hz: 10.0,
            azimuth_fov_deg: 360.0,
            azimuth_step_deg: 1.0,
            elevation_deg: [-45.0, 45.0],
            elevation_step_deg: 3.0,
            noise_std_m: 0.0,
            dropout: 0.0,
            mount: None,
            outages_s: Vec::new(),
        }
    }
}

/// The sensor model (`sensor.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SensorKind {
    /// `"lidar"`: a 3-D scanning lidar.
    #[default]
    Lidar,
    /// `"lidar2d"`: one horizontal ring (rp-Lidar-like).
    Lidar2d,
    /// `"oracle"`: exact geometry.
    Oracle,
}

/// `[wind]`: mean wind plus gusts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindCfg {
    /// Mean wind velocity, m/s (ENU, the direction the air moves to).
    pub mean_mps: DVec3,
    /// Standard deviation of the horizontal gusts per axis, m/s.
    pub gust_std_mps: f64,
}

/// `[gme]`: the ground vehicle and its route on the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct GmeCfg {
    /// Position at t = 0, m; always equal to `path[0]`.
    pub start: DVec2,
    /// Ground waypoints (x, y), m; at least two.
    pub path: Vec<DVec2>,
    /// The speed the GME aims for.
    pub speed: GmeSpeed,
    /// Bound on the GME's speed changes after t = 0, m/s².
    pub max_accel_mps2: f64,
    /// Corner arc radius, m; 0 = a sharp turn on the corner point.
    pub turn_radius_m: f64,
}

impl Default for GmeCfg {
    fn default() -> Self {
        Self {
            start: DVec2::new(5.0, 0.0),
            path: vec![DVec2::new(5.0, 0.0), DVec2::new(800.0, 0.0)],
            speed: GmeSpeed::Constant(10.0),
            max_accel_mps2: 3.0,
            turn_radius_m: 0.0,
        }
    }
}

/// The GME's planned speed.
#[derive(Debug, Clone, PartialEq)]
pub enum GmeSpeed {
    /// `speed_mps`: a constant speed, m/s.
    Constant(f64),
    /// `speed_profile`: (time s, speed m/s) points, strictly increasing in time,
    /// linear between them and held before the first and after the last.
    Profile(Vec<(f64, f64)>),
}

/// One `[[obstacle]]`.
///
/// Equality compares `shape` and `motion` only: `line` says where the obstacle
/// was written, not what it is (so a scenario written back by
/// [`crate::to_toml_string`] compares equal).
#[derive(Debug, Clone)]
pub struct ObstacleCfg {
    /// Its shape and pose at t = 0.
    pub shape: ShapeCfg,
    /// How it moves.
    pub motion: MotionCfg,
    /// 1-based line of its `[[obstacle]]` header in the file.
    pub line: usize,
}

impl PartialEq for ObstacleCfg {
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape && self.motion == other.motion
    }
}

/// An obstacle's shape; `center` is its geometric centre at t = 0, m.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeCfg {
    /// A solid cylinder.
    Cylinder {
        /// Centre of the axis segment, m.
        center: DVec3,
        /// Radius, m.
        radius_m: f64,
        /// Full length along the axis, m.
        length_m: f64,
        /// Unit vector along the axis.
        axis: DVec3,
    },
    /// A box, yawed about the vertical through its centre.
    Box {
        /// Centre, m.
        center: DVec3,
        /// Full extents along x, y, z before yaw, m.
        size_m: DVec3,
        /// Rotation about +z, deg (counter-clockwise seen from above).
        yaw_deg: f64,
    },
    /// A sphere.
    Sphere {
        /// Centre, m.
        center: DVec3,
        /// Radius, m.
        radius_m: f64,
    },
}

impl ShapeCfg {
    /// The shape's geometric centre at t = 0, m.
    pub fn center(&self) -> DVec3 {
        match self {
            ShapeCfg::Cylinder { center, .. }
            | ShapeCfg::Box { center, .. }
            | ShapeCfg::Sphere { center, .. } => *center,
        }
    }
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionCfg {
    /// It never moves.
    Still,
    /// It moves at this constant velocity forever, m/s (`velocity_mps`).
    Velocity(DVec3),
    /// Its centre drives along `points` (absolute positions, m; `points[0]` is
    /// its `center`) at `speed_mps` (m/s), sharp corners, instant speed
    /// changes, and stops at the last point.
    Path {
        /// Waypoints of the centre, m; at least two, the first equal to the centre.
        points: Vec<DVec3>,
        /// Speed along the path, m/s.
        speed_mps: f64,
    },
}

/// Default `speed_mps` of a path-driven obstacle, m/s (the paper's intruding drone).
pub const DEFAULT_OBSTACLE_SPEED_MPS: f64 = 3.0;
