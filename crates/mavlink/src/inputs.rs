//! Decoding MAVLink messages into the on-board stack's inputs: the vehicle
//! state, lidar scans for [`Perception`](escapefield_onboard::perception::Perception)
//! (from OBSTACLE_DISTANCE's sectors and OBSTACLE_DISTANCE_3D's points),
//! extra obstacles from upward and downward DISTANCE_SENSORs, and GME
//! position reports (FOLLOW_TARGET, GLOBAL_POSITION_INT) in the local frame.

use std::collections::VecDeque;

use escapefield_onboard::perception::{LidarBeam, LidarScan};
pub use escapefield_onboard::pilot::Facing;
use escapefield_onboard::pilot::VerticalReading;
use escapefield_onboard::types::VehicleState;
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{
    MavFrame, MavSensorOrientation, DISTANCE_SENSOR_DATA, FOLLOW_TARGET_DATA,
    GLOBAL_POSITION_INT_DATA, LOCAL_POSITION_NED_DATA, OBSTACLE_DISTANCE_3D_DATA,
    OBSTACLE_DISTANCE_DATA,
};

use crate::frames::{frd_to_flu, ned_to_enu};
use crate::geodetic::{LatLonAlt, LocalOrigin};

/// Why a sensor message was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// A coordinate frame the bridge does not take.
    Frame,
    /// Values that make no sense (zero sectors, NaN, no range).
    Values,
}

/// The vehicle's pose at one time: what turns body-frame sensor data into
/// the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Time, s (autopilot clock).
    pub t_s: f64,
    /// Position, m (ENU).
    pub pos_m: DVec3,
    /// Rotation taking FLU body vectors to ENU world vectors.
    pub world_from_body: DQuat,
}

/// The recent poses, to look one up by time.
#[derive(Debug, Clone, Default)]
pub struct PoseHistory {
    poses: VecDeque<Pose>,
}

/// How long a pose is kept, s.
const POSE_KEEP_S: f64 = 2.0;

impl PoseHistory {
    /// Adds a pose (poses older than 2 s before it are dropped; a pose from
    /// the past, as after an autopilot reboot, clears the history first).
    pub fn push(&mut self, pose: Pose) {
        if !(pose.t_s.is_finite() && pose.pos_m.is_finite() && pose.world_from_body.is_finite()) {
            return;
        }
        if self.poses.back().is_some_and(|p| p.t_s > pose.t_s) {
            self.poses.clear();
        }
        self.poses.push_back(pose);
        while self
            .poses
            .front()
            .is_some_and(|p| p.t_s < pose.t_s - POSE_KEEP_S)
        {
            self.poses.pop_front();
        }
    }

    /// The pose nearest in time to `t_s`.
    pub fn at(&self, t_s: f64) -> Option<Pose> {
        self.poses.iter().copied().min_by(|a, b| {
            (a.t_s - t_s)
                .abs()
                .partial_cmp(&(b.t_s - t_s).abs())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    }

    /// The newest pose.
    pub fn latest(&self) -> Option<Pose> {
        self.poses.back().copied()
    }
}

/// The vehicle state of a LOCAL_POSITION_NED with the yaw from ATTITUDE (ENU, rad);
/// `None` when a value is not finite.
pub fn vehicle_state(m: &LOCAL_POSITION_NED_DATA, yaw_rad: f64) -> Option<VehicleState> {
    let pos_m = ned_to_enu([f64::from(m.x), f64::from(m.y), f64::from(m.z)]);
    let vel_mps = ned_to_enu([f64::from(m.vx), f64::from(m.vy), f64::from(m.vz)]);
    (pos_m.is_finite() && vel_mps.is_finite() && yaw_rad.is_finite()).then_some(VehicleState {
        t_s: f64::from(m.time_boot_ms) * 1e-3,
        pos_m,
        vel_mps,
        yaw_rad,
    })
}

/// A timestamp in µs that may be since boot or since 1970 (OBSTACLE_DISTANCE,
/// GPS_GLOBAL_ORIGIN: "inferred by magnitude"), as boot time in s; `None`
/// for an epoch time or zero.
pub fn boot_time_of_usec(time_usec: u64) -> Option<f64> {
    // 1e15 us is 1978 as an epoch time and 31 years as an uptime.
    (time_usec > 0 && time_usec < 1_000_000_000_000_000).then_some(time_usec as f64 * 1e-6)
}

/// A ring of distances (OBSTACLE_DISTANCE) as it came, before it is put in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct RawRing {
    /// Time of the measurement, s (autopilot clock).
    pub t_s: f64,
    /// Whether the angles are in the body frame (else in the world's horizontal plane).
    pub body: bool,
    /// Direction of each sector, counter-clockwise from body forward (or from east), rad.
    pub angles_rad: Vec<f64>,
    /// Range per sector, m; `f64::INFINITY` for no obstacle or unknown.
    pub ranges_m: Vec<f64>,
    /// The sensor's maximum range, m.
    pub max_range_m: f64,
}

/// Decodes an OBSTACLE_DISTANCE taken at `t_s` (the caller's choice of
/// clock). Frames: MAV_FRAME_BODY_FRD (angles from the nose), and
/// MAV_FRAME_GLOBAL or MAV_FRAME_LOCAL_NED (angles from north). Sectors with
/// UINT16_MAX (unused) after the last used one are dropped; a reading above
/// `max_distance` means no obstacle.
pub fn decode_obstacle_distance(m: &OBSTACLE_DISTANCE_DATA, t_s: f64) -> Result<RawRing, Reject> {
    let body = match m.frame {
        MavFrame::MAV_FRAME_BODY_FRD => true,
        MavFrame::MAV_FRAME_GLOBAL | MavFrame::MAV_FRAME_LOCAL_NED => false,
        _ => return Err(Reject::Frame),
    };
    let inc_deg = if m.increment_f > 0.0 && m.increment_f.is_finite() {
        f64::from(m.increment_f)
    } else {
        f64::from(m.increment)
    };
    let offset_deg = if m.angle_offset.is_finite() {
        f64::from(m.angle_offset)
    } else {
        0.0
    };
    let used = m
        .distances
        .iter()
        .rposition(|&d| d != u16::MAX)
        .map_or(0, |i| i + 1);
    if inc_deg.is_nan()
        || inc_deg <= 0.0
        || used == 0
        || m.max_distance == 0
        || m.max_distance <= m.min_distance
    {
        return Err(Reject::Values);
    }
    // A full circle holds at most 360 / increment sectors.
    let n = used.min((360.0 / inc_deg).round().max(1.0) as usize);
    let max_range_m = f64::from(m.max_distance) * 0.01;
    let mut angles_rad = Vec::with_capacity(n);
    let mut ranges_m = Vec::with_capacity(n);
    for (i, &d) in m.distances.iter().take(n).enumerate() {
        let cw_deg = offset_deg + i as f64 * inc_deg;
        let angle = if body {
            // FRD: clockwise from the nose; FLU azimuth is counter-clockwise.
            -cw_deg.to_radians()
        } else {
            // Clockwise from north; ENU azimuth is counter-clockwise from east.
            (90.0f64 - cw_deg).to_radians()
        };
        angles_rad.push(angle);
        ranges_m.push(if d == u16::MAX || d > m.max_distance {
            f64::INFINITY
        } else {
            f64::from(d.max(m.min_distance)) * 0.01
        });
    }
    Ok(RawRing {
        t_s,
        body,
        angles_rad,
        ranges_m,
        max_range_m,
    })
}

impl RawRing {
    /// The ring as a one-ring [`LidarScan`] in the world frame from `pose`
    /// (a body-frame ring tilts with the vehicle).
    pub fn to_scan(&self, pose: &Pose) -> LidarScan {
        let beams = self
            .angles_rad
            .iter()
            .zip(&self.ranges_m)
            .map(|(&a, &r)| {
                let d = DVec3::new(a.cos(), a.sin(), 0.0);
                LidarBeam {
                    dir_world: if self.body {
                        pose.world_from_body * d
                    } else {
                        d
                    },
                    range_m: r,
                }
            })
            .collect::<Vec<_>>();
        let n = beams.len();
        LidarScan {
            t_s: self.t_s,
            origin_m: pose.pos_m,
            max_range_m: self.max_range_m,
            azimuth_count: n,
            ring_count: 1,
            azimuth_wraps: n >= 3,
            beams,
        }
    }
}

/// One upward or downward range reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalRange {
    /// Time of the reading, s (autopilot clock).
    pub t_s: f64,
    /// Which way it looks.
    pub facing: Facing,
    /// Range, m; `f64::INFINITY` when nothing is within the sensor's range.
    pub range_m: f64,
}

/// Decodes an upward or downward DISTANCE_SENSOR; other orientations are
/// `Err(Reject::Frame)`.
pub fn decode_distance_sensor(m: &DISTANCE_SENSOR_DATA) -> Result<VerticalRange, Reject> {
    let facing = match m.orientation {
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_90 => Facing::Up,
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270 => Facing::Down,
        _ => return Err(Reject::Frame),
    };
    if m.max_distance == 0 || m.max_distance <= m.min_distance {
        return Err(Reject::Values);
    }
    let d = m.current_distance;
    let range_m = if d > m.max_distance || d < m.min_distance {
        f64::INFINITY
    } else {
        f64::from(d) * 0.01
    };
    Ok(VerticalRange {
        t_s: f64::from(m.time_boot_ms) * 1e-3,
        facing,
        range_m,
    })
}

/// A decoded reading put in the world with the vehicle's `pose`, the ground
/// under the drone at `ground_z_m` (home's local z): the pilot's input.
pub fn vertical_reading(r: &VerticalRange, pose: &Pose, ground_z_m: f64) -> VerticalReading {
    let dir_body = match r.facing {
        Facing::Up => DVec3::Z,
        Facing::Down => -DVec3::Z,
    };
    VerticalReading {
        t_s: r.t_s,
        facing: r.facing,
        range_m: r.range_m,
        origin_m: pose.pos_m,
        dir_world: pose.world_from_body * dir_body,
        ground_z_m,
    }
}

/// The beam grid 3-D points are binned into (body frame), the lidar's
/// pattern as the autopilot side thinned it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid3d {
    /// Azimuth step, rad (the grid covers the full circle).
    pub azimuth_step_rad: f64,
    /// Lowest ring's elevation, rad.
    pub elevation_min_rad: f64,
    /// Elevation step, rad.
    pub elevation_step_rad: f64,
    /// Number of rings.
    pub ring_count: usize,
}

impl Grid3d {
    /// A grid of `azimuth_step_deg` over the full circle and rings from
    /// `elevation_deg[0]` to `elevation_deg[1]` every `elevation_step_deg`.
    pub fn from_degrees(
        azimuth_step_deg: f64,
        elevation_deg: [f64; 2],
        elevation_step_deg: f64,
    ) -> Grid3d {
        let lo = elevation_deg[0].min(elevation_deg[1]);
        let hi = elevation_deg[0].max(elevation_deg[1]);
        let ring_count = if elevation_step_deg > 0.0 {
            ((hi - lo) / elevation_step_deg + 1e-9).floor() as usize + 1
        } else {
            1
        };
        Grid3d {
            azimuth_step_rad: azimuth_step_deg.to_radians(),
            elevation_min_rad: lo.to_radians(),
            elevation_step_rad: elevation_step_deg.to_radians(),
            ring_count,
        }
    }

    /// Number of azimuth steps per ring.
    pub fn azimuth_count(&self) -> usize {
        ((std::f64::consts::TAU / self.azimuth_step_rad) - 1e-9)
            .ceil()
            .max(1.0) as usize
    }

    /// The (ring, azimuth) cell of a body-frame direction, if within the rings.
    pub fn cell(&self, dir_body: DVec3) -> Option<(usize, usize)> {
        let h = dir_body.truncate().length();
        let az = dir_body
            .y
            .atan2(dir_body.x)
            .rem_euclid(std::f64::consts::TAU);
        let el = dir_body.z.atan2(h);
        let n_az = self.azimuth_count();
        let a = ((az / self.azimuth_step_rad).round() as usize) % n_az;
        let r = if self.ring_count > 1 && self.elevation_step_rad > 0.0 {
            ((el - self.elevation_min_rad) / self.elevation_step_rad).round()
        } else {
            0.0
        };
        (r >= 0.0 && (r as usize) < self.ring_count && r.is_finite() && az.is_finite())
            .then_some((r as usize, a))
    }

    /// The body-frame unit direction of a cell's centre.
    pub fn dir_body(&self, ring: usize, az: usize) -> DVec3 {
        let a = az as f64 * self.azimuth_step_rad;
        let e = self.elevation_min_rad + ring as f64 * self.elevation_step_rad;
        DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
    }
}

/// One 3-D point set (the OBSTACLE_DISTANCE_3D messages of one timestamp).
#[derive(Debug, Clone, PartialEq)]
pub struct RawCloud {
    /// Time of the scan, s (autopilot clock).
    pub t_s: f64,
    /// The points relative to the vehicle, FLU body frame, m.
    pub points_body_m: Vec<DVec3>,
    /// The sensor's maximum range, m.
    pub max_range_m: f64,
    /// Frames may have been lost from it (a gap in its sender's sequence
    /// while it was gathered): its empty cells are not known to be free.
    pub lossy: bool,
}

impl RawCloud {
    /// The points binned into `grid` as a [`LidarScan`] from `pose`: the
    /// nearest point of each cell; cells without a point are no return.
    pub fn to_scan(&self, pose: &Pose, grid: &Grid3d) -> LidarScan {
        self.to_scan_filled(pose, grid, &[]).0
    }

    /// [`RawCloud::to_scan`], with `fill_body_m` (points in the body frame
    /// of `pose`, m) put only into the cells that none of the set's own
    /// points fall in, the nearest per cell; also returns the indices of
    /// the fill points that gave a cell its return.
    pub fn to_scan_filled(
        &self,
        pose: &Pose,
        grid: &Grid3d,
        fill_body_m: &[DVec3],
    ) -> (LidarScan, Vec<usize>) {
        let n_az = grid.azimuth_count();
        let n = n_az * grid.ring_count;
        let mut best = vec![f64::INFINITY; n];
        let mut point = vec![DVec3::ZERO; n];
        let mut from_fill: Vec<Option<usize>> = vec![None; n];
        // The cell of a point and its range.
        let cell = |p: DVec3| {
            let r = p.length();
            (r > 0.0 && r.is_finite())
                .then(|| grid.cell(p / r))
                .flatten()
                .map(|(ring, az)| (ring * n_az + az, r))
        };
        for &p in &self.points_body_m {
            if let Some((i, r)) = cell(p) {
                if r < best[i] {
                    (best[i], point[i]) = (r, p);
                }
            }
        }
        // The set's own cells are closed to the fill.
        let own: Vec<bool> = best.iter().map(|b| b.is_finite()).collect();
        for (k, &p) in fill_body_m.iter().enumerate() {
            if let Some((i, r)) = cell(p) {
                if !own[i] && r < best[i] {
                    (best[i], point[i], from_fill[i]) = (r, p, Some(k));
                }
            }
        }
        let beams = (0..n)
            .map(|i| {
                let (ring, az) = (i / n_az, i % n_az);
                if best[i].is_finite() {
                    LidarBeam {
                        dir_world: pose.world_from_body * (point[i] / best[i]),
                        range_m: best[i],
                    }
                } else {
                    LidarBeam {
                        dir_world: pose.world_from_body * grid.dir_body(ring, az),
                        range_m: f64::INFINITY,
                    }
                }
            })
            .collect();
        let scan = LidarScan {
            t_s: self.t_s,
            origin_m: pose.pos_m,
            max_range_m: self.max_range_m,
            azimuth_count: n_az,
            ring_count: grid.ring_count,
            azimuth_wraps: true,
            beams,
        };
        (scan, from_fill.into_iter().flatten().collect())
    }
}

/// Fills the gaps that lost frames leave in a point set (`[obstacle_3d]
/// fill_lost_s`): a set from which frames were lost has cells with no
/// point that are not known to be free (a lost datagram takes about 30
/// points at once, a patch of a face); those cells take the points of the
/// last sets, no older than the hold, seen from where the vehicle is now.
/// A set without loss is used as it came. What it holds is world-frame
/// (ENU) points with the time they were measured.
#[derive(Debug, Clone, Default)]
pub struct LossFill {
    hold_s: f64,
    held: Vec<(DVec3, f64)>,
    /// Cells filled so far from earlier sets.
    pub filled: u64,
}

impl LossFill {
    /// A fill that keeps points `hold_s` seconds (0: never fills).
    pub fn new(hold_s: f64) -> LossFill {
        LossFill {
            hold_s: if hold_s.is_finite() {
                hold_s.max(0.0)
            } else {
                0.0
            },
            held: Vec::new(),
            filled: 0,
        }
    }

    /// `cloud` as a scan from `pose` ([`RawCloud::to_scan`]), its empty
    /// cells filled from the held points when it is lossy; its points (and
    /// the fill it took) are held for the next sets.
    pub fn scan(&mut self, cloud: &RawCloud, pose: &Pose, grid: &Grid3d) -> LidarScan {
        let body_from_world = pose.world_from_body.inverse();
        let mut fill_body: Vec<DVec3> = Vec::new();
        let mut fill_t: Vec<f64> = Vec::new();
        if cloud.lossy && self.hold_s > 0.0 {
            for &(p_m, t_s) in &self.held {
                let age_s = cloud.t_s - t_s;
                let rel = body_from_world * (p_m - pose.pos_m);
                let r = rel.length();
                if (0.0..=self.hold_s).contains(&age_s) && r > 0.0 && r <= cloud.max_range_m {
                    fill_body.push(rel);
                    fill_t.push(t_s);
                }
            }
        }
        let (scan, used) = cloud.to_scan_filled(pose, grid, &fill_body);
        self.filled += used.len() as u64;
        self.held.clear();
        self.held.extend(
            cloud
                .points_body_m
                .iter()
                .map(|&p| (pose.pos_m + pose.world_from_body * p, cloud.t_s)),
        );
        self.held.extend(
            used.into_iter()
                .map(|k| (pose.pos_m + pose.world_from_body * fill_body[k], fill_t[k])),
        );
        scan
    }

    /// Forgets what it holds (the autopilot restarted).
    pub fn reset(&mut self) {
        self.held.clear();
    }
}

/// Gathers OBSTACLE_DISTANCE_3D points into point sets, one per timestamp,
/// as ArduPilot's proximity library does: a new `time_boot_ms` starts a new
/// set. A set is complete when a point with another time arrives, or when a
/// vehicle state at least as new arrives after it ([`CloudAssembler::on_state`]).
/// Points that come after their set was handed over reopen it, and the set
/// is handed over again, fuller.
#[derive(Debug, Clone, Default)]
pub struct CloudAssembler {
    open: Option<RawCloud>,
    open_ms: u32,
    closed: bool,
    ready: Option<RawCloud>,
    loss_pending: bool,
    /// Points outside their message's [min, max] distance (ignored, as ArduPilot does).
    pub out_of_range: u64,
}

impl CloudAssembler {
    /// Adds one OBSTACLE_DISTANCE_3D. Frames: MAV_FRAME_BODY_FRD (relative to
    /// the vehicle) and MAV_FRAME_LOCAL_NED (absolute; put relative with
    /// `pose`, the pose at the point's time). A point outside its
    /// [min_distance, max_distance] counts as a marker of its set only.
    pub fn push(
        &mut self,
        m: &OBSTACLE_DISTANCE_3D_DATA,
        pose: Option<&Pose>,
    ) -> Result<(), Reject> {
        let xyz = [f64::from(m.x), f64::from(m.y), f64::from(m.z)];
        let p_body = match m.frame {
            MavFrame::MAV_FRAME_BODY_FRD => frd_to_flu(xyz),
            MavFrame::MAV_FRAME_LOCAL_NED => {
                let pose = pose.ok_or(Reject::Values)?;
                pose.world_from_body.inverse() * (ned_to_enu(xyz) - pose.pos_m)
            }
            _ => return Err(Reject::Frame),
        };
        let (min_d, max_d) = (f64::from(m.min_distance), f64::from(m.max_distance));
        if !(max_d.is_finite() && max_d > 0.0 && min_d.is_finite()) {
            return Err(Reject::Values);
        }
        let t = m.time_boot_ms;
        let same = self.open.is_some() && self.open_ms == t;
        if !same {
            self.close();
            self.open = Some(RawCloud {
                t_s: f64::from(t) * 1e-3,
                points_body_m: Vec::new(),
                max_range_m: max_d,
                lossy: std::mem::take(&mut self.loss_pending),
            });
            self.open_ms = t;
            self.closed = false;
        } else if self.closed {
            self.closed = false;
        }
        let r = p_body.length();
        if let Some(c) = self.open.as_mut() {
            if p_body.is_finite() && r >= min_d && r <= max_d && r > 0.0 {
                c.points_body_m.push(p_body);
            } else {
                self.out_of_range += 1;
            }
        }
        Ok(())
    }

    /// Frames were lost on the link from the sender of the points: the
    /// set being gathered (and the one handed over and not taken yet) may
    /// have lost points, and so may the next set to open (the lost frames
    /// may have been its first).
    pub fn on_loss(&mut self) {
        for c in [self.open.as_mut(), self.ready.as_mut()]
            .into_iter()
            .flatten()
        {
            c.lossy = true;
        }
        self.loss_pending = true;
    }

    /// A vehicle state of time `t_s` arrived: a set no newer than it is complete.
    pub fn on_state(&mut self, t_s: f64) {
        if let Some(c) = &self.open {
            if !self.closed && c.t_s <= t_s + 1e-9 {
                self.close();
            }
        }
    }

    fn close(&mut self) {
        if self.closed {
            return;
        }
        if let Some(c) = &self.open {
            self.ready = Some(c.clone());
            self.closed = true;
        }
    }

    /// The newest complete set not taken yet.
    pub fn take(&mut self) -> Option<RawCloud> {
        self.ready.take()
    }
}

/// A GME position report decoded from a message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmeFix {
    /// The message's own timestamp, s (its sender's clock).
    pub t_msg_s: f64,
    /// Position in the local frame, m (ENU).
    pub pos_m: DVec3,
}

/// The GME position of a FOLLOW_TARGET; `None` if it has no usable position.
pub fn gme_from_follow_target(m: &FOLLOW_TARGET_DATA, origin: &LocalOrigin) -> Option<GmeFix> {
    let g = LatLonAlt {
        lat_deg: f64::from(m.lat) * 1e-7,
        lon_deg: f64::from(m.lon) * 1e-7,
        alt_m: if m.alt.is_finite() {
            f64::from(m.alt)
        } else {
            origin.origin().alt_m
        },
    };
    if !g.is_valid() || (m.lat == 0 && m.lon == 0) {
        return None;
    }
    let pos_m = origin.to_local(g);
    pos_m.is_finite().then_some(GmeFix {
        t_msg_s: m.timestamp as f64 * 1e-3,
        pos_m,
    })
}

/// The GME position of a GLOBAL_POSITION_INT; `None` if it has no usable position.
pub fn gme_from_global_position(
    m: &GLOBAL_POSITION_INT_DATA,
    origin: &LocalOrigin,
) -> Option<GmeFix> {
    let g = LatLonAlt::from_int(m.lat, m.lon, m.alt);
    if !g.is_valid() || (m.lat == 0 && m.lon == 0) {
        return None;
    }
    let pos_m = origin.to_local(g);
    pos_m.is_finite().then_some(GmeFix {
        t_msg_s: f64::from(m.time_boot_ms) * 1e-3,
        pos_m,
    })
}
