//! The simulated sensors as MAVLink messages: a 2-D lidar ring as
//! OBSTACLE_DISTANCE's 72 sectors plus upward and downward DISTANCE_SENSORs,
//! a 3-D lidar as OBSTACLE_DISTANCE_3D points (body FRD, ArduPilot's form),
//! thinned to a beam lattice and a points-per-scan budget.

use escapefield_onboard::perception::LidarScan;
use escapefield_sim::Simulation;
use escapefield_world::World;
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{
    MavDistanceSensor, MavFrame, MavMessage, MavSensorOrientation, DISTANCE_SENSOR_DATA,
    OBSTACLE_DISTANCE_3D_DATA, OBSTACLE_DISTANCE_DATA,
};

use escapefield_mavlink::frames::flu_to_frd;

/// Sectors of OBSTACLE_DISTANCE.
pub const SECTORS: usize = 72;
/// Width of one sector, deg.
pub const SECTOR_DEG: f64 = 5.0;
/// The smallest distance the simulated sensors report, m.
pub const MIN_RANGE_M: f64 = 0.1;
/// Lidar points lower than this are ground (as perception's default), m.
pub const GROUND_MARGIN_M: f64 = 0.3;

/// Centimetres of a range for a u16 field, clamped to `[min_cm, max_cm]`.
fn cm(range_m: f64, min_cm: u16, max_cm: u16) -> u16 {
    let v = (range_m * 100.0).round();
    if v.is_nan() {
        return max_cm;
    }
    v.clamp(f64::from(min_cm), f64::from(max_cm)) as u16
}

/// The maximum range in cm, leaving room for "max + 1" (no obstacle).
fn max_cm_of(range_m: f64) -> u16 {
    ((range_m * 100.0).round()).clamp(1.0, f64::from(u16::MAX - 2)) as u16
}

/// OBSTACLE_DISTANCE of a 2-D lidar scan: per 5 deg sector (clockwise from
/// the nose, sector 0 centred on it) the nearest return of the beams in it;
/// `max_distance + 1` where none returns, UINT16_MAX where no beam falls.
pub fn obstacle_distance(scan: &LidarScan, world_from_body: DQuat, time_usec: u64) -> MavMessage {
    let min_cm = cm(MIN_RANGE_M, 0, u16::MAX);
    let max_cm = max_cm_of(scan.max_range_m);
    let mut best = [f64::NAN; SECTORS];
    let body_from_world = world_from_body.normalize().inverse();
    for b in &scan.beams {
        let d = body_from_world * b.dir_world;
        // FLU azimuth counter-clockwise; FRD angles are clockwise.
        let cw_deg = (-d.y.atan2(d.x).to_degrees()).rem_euclid(360.0);
        let i = ((cw_deg / SECTOR_DEG).round() as usize) % SECTORS;
        let r = if b.range_m.is_finite() && b.range_m <= scan.max_range_m {
            b.range_m
        } else {
            f64::INFINITY
        };
        if best[i].is_nan() || r < best[i] {
            best[i] = r;
        }
    }
    let mut distances = [u16::MAX; SECTORS];
    for (d, r) in distances.iter_mut().zip(best) {
        if r.is_nan() {
            continue;
        }
        *d = if r.is_finite() {
            cm(r, min_cm, max_cm)
        } else {
            max_cm + 1
        };
    }
    MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
        time_usec,
        distances,
        min_distance: min_cm,
        max_distance: max_cm,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        increment: SECTOR_DEG as u8,
        increment_f: SECTOR_DEG as f32,
        angle_offset: 0.0,
        frame: MavFrame::MAV_FRAME_BODY_FRD,
    })
}

/// Upward and downward DISTANCE_SENSORs of a drone at `pos_m` with attitude
/// `world_from_body`: ray casts along body up and down against the world's
/// obstacles (and, downward, the ground), within `max_range_m`.
pub fn vertical_distance_sensors(
    world: &World,
    pos_m: DVec3,
    world_from_body: DQuat,
    max_range_m: f64,
    time_boot_ms: u32,
) -> [MavMessage; 2] {
    let min_cm = cm(MIN_RANGE_M, 0, u16::MAX);
    let max_cm = max_cm_of(max_range_m);
    let q = world_from_body.normalize();
    let cast = |dir: DVec3| {
        let mut best = world
            .cast_ray(pos_m, dir, max_range_m)
            .map_or(f64::INFINITY, |(t, _)| t);
        if dir.z < -1e-9 && pos_m.z > 0.0 {
            best = best.min(pos_m.z / -dir.z);
        }
        if best <= max_range_m {
            cm(best, min_cm, max_cm)
        } else {
            max_cm + 1
        }
    };
    let msg = |id: u8, orientation, current_distance| {
        MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
            time_boot_ms,
            min_distance: min_cm,
            max_distance: max_cm,
            current_distance,
            mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
            id,
            orientation,
            covariance: u8::MAX,
            horizontal_fov: 0.0,
            vertical_fov: 0.0,
            quaternion: [0.0; 4],
            signal_quality: 0,
        })
    };
    [
        msg(
            1,
            MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_90,
            cast(q * DVec3::Z),
        ),
        msg(
            2,
            MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
            cast(q * -DVec3::Z),
        ),
    ]
}

/// How a 3-D scan is thinned for the link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thinning {
    /// Keep every this-many-th azimuth of the lidar's beams (1 = all).
    pub azimuth_stride: usize,
    /// Keep every this-many-th ring (1 = all).
    pub ring_stride: usize,
    /// At most this many points per scan (0 = no limit); past it, the
    /// points nearest the drone's altitude are kept.
    pub max_points: usize,
}

/// How a 3-D lidar's scans are to be thinned for the link, as the command
/// line gives it (`--points-azimuth-stride`, `--points-ring-stride`,
/// `--points-per-second`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointsOptions {
    /// Send every N-th azimuth of the lidar's beams.
    pub azimuth_stride: usize,
    /// Send every N-th ring of its beams.
    pub ring_stride: usize,
    /// At most this many OBSTACLE_DISTANCE_3D points per second (the
    /// default 2000 fits a 921600 baud telemetry link beside the state
    /// stream); 0 for no limit (a UDP link).
    pub per_second: f64,
}

impl PointsOptions {
    /// Strides of at least 1, a points budget of 0 or more.
    pub fn check(&self) -> Result<(), crate::SimFaceError> {
        if self.azimuth_stride == 0 || self.ring_stride == 0 {
            return Err(crate::SimFaceError::Setting(format!(
                "--points-azimuth-stride and --points-ring-stride must be at least 1, got {} and {}",
                self.azimuth_stride, self.ring_stride
            )));
        }
        if !(self.per_second.is_finite() && self.per_second >= 0.0) {
            return Err(crate::SimFaceError::Setting(format!(
                "--points-per-second must be 0 or more, got {}",
                self.per_second
            )));
        }
        Ok(())
    }

    /// The thinning of a lidar scanning `scan_hz` times a second: the
    /// strides (at least 1) and the budget per scan (0: no limit).
    pub fn thinning(&self, scan_hz: f64) -> Thinning {
        Thinning {
            azimuth_stride: self.azimuth_stride.max(1),
            ring_stride: self.ring_stride.max(1),
            max_points: if self.per_second > 0.0 {
                (self.per_second / scan_hz.max(1e-3)).floor().max(1.0) as usize
            } else {
                0
            },
        }
    }
}

/// The messages of one scan as an autopilot forwards its range sensor, from
/// the vehicle's pose in `sim`, stamped `boot_ms` / `boot_us` of the
/// sender's clock: a 3-D lidar's thinned OBSTACLE_DISTANCE_3D points
/// (`three_d`), else the upward and downward DISTANCE_SENSORs and the
/// ring's OBSTACLE_DISTANCE.
pub fn scan_messages(
    scan: &LidarScan,
    sim: &Simulation,
    three_d: bool,
    thinning: &Thinning,
    boot_ms: u32,
    boot_us: u64,
) -> Vec<MavMessage> {
    let truth = sim.truth();
    let q = truth.world_from_body;
    if three_d {
        let pts = thin_scan(scan, q, thinning);
        return obstacle_distance_3d(&pts, scan.max_range_m, boot_ms);
    }
    let mut out: Vec<MavMessage> =
        vertical_distance_sensors(sim.world(), truth.pos_m, q, scan.max_range_m, boot_ms).into();
    out.push(obstacle_distance(scan, q, boot_us));
    out
}

/// The points of a 3-D scan to send, relative to the drone in the FLU body
/// frame, m: the returns of the kept lattice of beams, without the ground
/// except where it touches an obstacle in the lattice, at most
/// `max_points`, nearest the drone's altitude first.
pub fn thin_scan(scan: &LidarScan, world_from_body: DQuat, t: &Thinning) -> Vec<DVec3> {
    let n_az = scan.azimuth_count.max(1);
    let n_ring = scan.ring_count.min(scan.beams.len() / n_az);
    let (sa, sr) = (t.azimuth_stride.max(1), t.ring_stride.max(1));
    // The lattice: (ring index, azimuth index) of kept beams.
    let la = n_az.div_ceil(sa);
    let lr = n_ring.div_ceil(sr);
    // 0: nothing, 1: ground, 2: obstacle.
    let mut kind = vec![0u8; la * lr];
    let mut pts = vec![DVec3::ZERO; la * lr];
    for j in 0..lr {
        for i in 0..la {
            let b = &scan.beams[j * sr * n_az + i * sa];
            if !(b.range_m.is_finite() && b.range_m <= scan.max_range_m && b.range_m > 0.0) {
                continue;
            }
            let rel = b.dir_world * b.range_m;
            let k = j * la + i;
            pts[k] = rel;
            kind[k] = if scan.origin_m.z + rel.z < GROUND_MARGIN_M {
                1
            } else {
                2
            };
        }
    }
    let wraps = scan.azimuth_wraps && la > 2;
    let near_obstacle = |j: usize, i: usize| {
        let mut nb = Vec::with_capacity(4);
        if i > 0 {
            nb.push(j * la + i - 1);
        } else if wraps {
            nb.push(j * la + la - 1);
        }
        if i + 1 < la {
            nb.push(j * la + i + 1);
        } else if wraps {
            nb.push(j * la);
        }
        if j > 0 {
            nb.push((j - 1) * la + i);
        }
        if j + 1 < lr {
            nb.push((j + 1) * la + i);
        }
        nb.into_iter().any(|k| kind[k] == 2)
    };
    let mut keep: Vec<DVec3> = Vec::new();
    for j in 0..lr {
        for i in 0..la {
            let k = j * la + i;
            if kind[k] == 2 || (kind[k] == 1 && near_obstacle(j, i)) {
                keep.push(pts[k]);
            }
        }
    }
    if t.max_points > 0 && keep.len() > t.max_points {
        keep.sort_by(|a, b| {
            (a.z.abs(), a.length_squared())
                .partial_cmp(&(b.z.abs(), b.length_squared()))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        keep.truncate(t.max_points);
    }
    let body_from_world = world_from_body.normalize().inverse();
    keep.into_iter().map(|p| body_from_world * p).collect()
}

/// The OBSTACLE_DISTANCE_3D messages of one thinned scan (body FRD, one
/// point each, all with the scan's `time_boot_ms`); an empty scan sends one
/// marker point at the origin, which lies below `min_distance`, so that the
/// receiver knows the scan happened and saw nothing.
pub fn obstacle_distance_3d(
    points_body_m: &[DVec3],
    max_range_m: f64,
    time_boot_ms: u32,
) -> Vec<MavMessage> {
    let one = |p: DVec3| {
        let frd = flu_to_frd(p);
        MavMessage::OBSTACLE_DISTANCE_3D(OBSTACLE_DISTANCE_3D_DATA {
            time_boot_ms,
            x: frd[0] as f32,
            y: frd[1] as f32,
            z: frd[2] as f32,
            min_distance: MIN_RANGE_M as f32,
            max_distance: max_range_m as f32,
            obstacle_id: u16::MAX,
            sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
            frame: MavFrame::MAV_FRAME_BODY_FRD,
        })
    };
    let mut msgs: Vec<MavMessage> = points_body_m
        .iter()
        .filter(|p| p.length() >= MIN_RANGE_M)
        .map(|&p| one(p))
        .collect();
    if msgs.is_empty() {
        msgs.push(one(DVec3::ZERO));
    }
    msgs
}
