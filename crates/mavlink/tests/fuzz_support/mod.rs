//! Shared by the bounded mutation fuzz (`tests/mutation_fuzz.rs`) and the
//! `cargo fuzz` targets `mavlink` and `fly_config` (`fuzz/fuzz_targets/`):
//! the checks of `fly`'s configuration ([`check_fly_config`]), the seed
//! frames, made with the project's own [`Encoder`], and a handler that
//! feeds decoded frames to the message decoders of
//! [`escapefield_mavlink::inputs`] and to a pilot, as `fly` does, checking
//! what comes out.

#![allow(dead_code)]

use escapefield_mavlink::codec::{Decoder, Encoder, Frame, Msg};
use escapefield_mavlink::fly::config::{ConfigError, FlyConfig};
use escapefield_mavlink::frames::{euler_ned_frd, world_from_body, yaw_ned_to_enu};
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::inputs::*;
use escapefield_mavlink::sequence::SequenceWatch;
use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::perception::LidarScan;
use escapefield_onboard::pilot::{Pilot, PilotConfig};
use escapefield_onboard::planner::{build_planner, PlannerContext, PlannerKind};
use escapefield_onboard::types::{VehicleLimits, VehicleState};
use glam::DQuat;
use mavlink::dialects::ardupilotmega::*;
use mavlink::Message;

type NoOverrides = serde::de::value::UnitDeserializer<serde::de::value::Error>;

/// The local origin the seeds' positions are near (PX4 SITL's home).
pub const ORIGIN: LatLonAlt = LatLonAlt {
    lat_deg: 47.397742,
    lon_deg: 8.545594,
    alt_m: 488.0,
};

fn heartbeat() -> Msg {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_PX4,
        base_mode: MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

fn attitude(time_boot_ms: u32, yaw: f32) -> Msg {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms,
        roll: 0.05,
        pitch: -0.1,
        yaw,
        rollspeed: 0.0,
        pitchspeed: 0.0,
        yawspeed: 0.0,
    })
}

fn local_position(time_boot_ms: u32, x: f32) -> Msg {
    MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms,
        x,
        y: 0.5,
        z: -12.0,
        vx: 5.0,
        vy: 0.0,
        vz: -0.2,
    })
}

fn origin() -> Msg {
    let (latitude, longitude) = ORIGIN.lat_lon_e7();
    MavMessage::GPS_GLOBAL_ORIGIN(GPS_GLOBAL_ORIGIN_DATA {
        latitude,
        longitude,
        altitude: ORIGIN.alt_mm(),
        time_usec: 1_000_000,
    })
}

fn ring(time_usec: u64) -> Msg {
    let mut distances = [u16::MAX; 72];
    for (i, d) in distances.iter_mut().enumerate() {
        *d = if (10..20).contains(&i) { 800 } else { 4100 };
    }
    MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
        time_usec,
        distances,
        min_distance: 20,
        max_distance: 4000,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        increment: 5,
        increment_f: 5.0,
        angle_offset: 0.0,
        frame: MavFrame::MAV_FRAME_BODY_FRD,
    })
}

fn rangefinder(time_boot_ms: u32, up: bool, current_distance: u16) -> Msg {
    MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
        time_boot_ms,
        min_distance: 10,
        max_distance: 4000,
        current_distance,
        mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        id: u8::from(up),
        orientation: if up {
            MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_90
        } else {
            MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270
        },
        covariance: u8::MAX,
        horizontal_fov: 0.0,
        vertical_fov: 0.0,
        quaternion: [0.0; 4],
        signal_quality: 0,
    })
}

fn point(time_boot_ms: u32, x: f32, y: f32, z: f32, frame: MavFrame) -> Msg {
    MavMessage::OBSTACLE_DISTANCE_3D(OBSTACLE_DISTANCE_3D_DATA {
        time_boot_ms,
        x,
        y,
        z,
        min_distance: 0.2,
        max_distance: 40.0,
        obstacle_id: u16::MAX,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        frame,
    })
}

fn follow_target(timestamp: u64, dlat: i32) -> Msg {
    let (lat, lon) = ORIGIN.lat_lon_e7();
    MavMessage::FOLLOW_TARGET(FOLLOW_TARGET_DATA {
        timestamp,
        custom_state: 0,
        lat: lat + dlat,
        lon,
        alt: 488.0,
        vel: [0.0; 3],
        acc: [0.0; 3],
        attitude_q: [0.0; 4],
        rates: [0.0; 3],
        position_cov: [0.0; 3],
        est_capabilities: 1,
    })
}

fn global_position(time_boot_ms: u32, dlon: i32) -> Msg {
    let (lat, lon) = ORIGIN.lat_lon_e7();
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms,
        lat,
        lon: lon + dlon,
        alt: ORIGIN.alt_mm(),
        relative_alt: 0,
        vx: 500,
        vy: 0,
        vz: 0,
        hdg: 9000,
    })
}

/// The messages of a short flight, in order: what the autopilot, its
/// sensors and the GME send over 1 s.
pub fn flight_messages() -> Vec<(u8, Msg)> {
    let mut out = vec![(1, heartbeat()), (1, origin())];
    for k in 0..10u32 {
        let ms = 1000 + 100 * k;
        out.push((1, attitude(ms, 0.1 * k as f32)));
        out.push((1, local_position(ms, 0.5 * k as f32)));
        out.push((1, ring(u64::from(ms) * 1000)));
        out.push((1, rangefinder(ms, k % 2 == 0, 600 + k as u16)));
        for j in 0..4 {
            let a = j as f32 * 0.3;
            out.push((
                1,
                point(
                    ms,
                    8.0 * a.cos(),
                    8.0 * a.sin(),
                    -1.0,
                    MavFrame::MAV_FRAME_BODY_FRD,
                ),
            ));
        }
        out.push((
            1,
            point(ms, 10.0, 0.0, -12.0, MavFrame::MAV_FRAME_LOCAL_NED),
        ));
        if k % 3 == 0 {
            out.push((2, follow_target(u64::from(ms), 50 * k as i32)));
            out.push((2, global_position(ms, 60 * k as i32)));
        }
    }
    out
}

/// The seed inputs of the `mavlink` fuzz target, by name: byte 0 is the mode
/// (bit 0: datagrams; the rest: the planner), byte 1 the chunk length (0:
/// one piece), then MAVLink 2 frames made with [`Encoder`].
pub fn seeds() -> Vec<(String, Vec<u8>)> {
    let msgs = flight_messages();
    let mut enc = [Encoder::new(1, 1), Encoder::new(2, 1)];
    let frames: Vec<Vec<u8>> = msgs
        .iter()
        .map(|(sys, m)| enc[usize::from(*sys == 2)].encode(m))
        .collect();
    let mut out = Vec::new();
    // One seed per message type: the first frame of each.
    let mut seen = Vec::new();
    for ((_, m), f) in msgs.iter().zip(&frames) {
        let name = m.message_name().to_ascii_lowercase();
        if !seen.contains(&name) {
            let mut bytes = vec![1, 0];
            bytes.extend_from_slice(f);
            out.push((format!("{name}.bin"), bytes));
            seen.push(name);
        }
    }
    // The whole flight as one stream, cut into 61-byte pieces, escape planner.
    let mut bytes = vec![0, 61];
    bytes.extend(frames.iter().flatten());
    out.push(("flight-stream.bin".into(), bytes));
    // The same as datagrams of 255 bytes (frames cut at datagram ends), D-APF.
    let mut bytes = vec![5, 255];
    bytes.extend(frames.iter().flatten());
    out.push(("flight-datagrams.bin".into(), bytes));
    out
}

/// Feeds decoded frames to the input decoders and a pilot, as `fly` does,
/// and checks what each gives.
pub struct Handler {
    origin: LocalOrigin,
    attitude: Option<DQuat>,
    poses: PoseHistory,
    clouds: CloudAssembler,
    fill: LossFill,
    sequences: SequenceWatch,
    grid: Grid3d,
    pilot: Pilot,
    limits: VehicleLimits,
    state: Option<VehicleState>,
    /// Pilot steps taken.
    pub steps: u64,
}

fn check_scan(scan: &LidarScan) {
    assert_eq!(scan.beams.len(), scan.azimuth_count * scan.ring_count);
    for b in &scan.beams {
        assert!(b.dir_world.is_finite(), "{b:?}");
        assert!(b.range_m.is_nan() || b.range_m >= 0.0, "{b:?}");
    }
}

impl Handler {
    /// A handler whose pilot flies `kind` with the default limits.
    pub fn new(kind: PlannerKind) -> Handler {
        let cfg = PilotConfig::default();
        let ctx = PlannerContext {
            limits: cfg.limits,
            follow: cfg.follow,
        };
        let planner = build_planner(kind, &ctx, None::<NoOverrides>)
            .unwrap_or_else(|e| panic!("{kind}: {e}"));
        Handler {
            origin: LocalOrigin::new(ORIGIN),
            attitude: None,
            poses: PoseHistory::default(),
            clouds: CloudAssembler::default(),
            // fly's default fill of sets with lost frames.
            fill: LossFill::new(0.3),
            sequences: SequenceWatch::default(),
            // fly's default [obstacle_3d] grid.
            grid: Grid3d::from_degrees(2.0, [-45.0, 45.0], 6.0),
            pilot: Pilot::new(cfg, planner),
            limits: cfg.limits,
            state: None,
            steps: 0,
        }
    }

    fn gme(&mut self, fix: Option<GmeFix>) {
        if let Some(fix) = fix {
            assert!(fix.pos_m.is_finite() && fix.t_msg_s.is_finite(), "{fix:?}");
            self.pilot.push_gme(GmeReport {
                t_s: fix.t_msg_s,
                pos_m: fix.pos_m,
            });
        }
    }

    /// Handles one decoded frame.
    pub fn handle(&mut self, f: &Frame) {
        // Garbage has gaps everywhere in its sequence numbers: every set is
        // lossy, and the fill works on whatever came before.
        if self
            .sequences
            .observe(f.system_id, f.component_id, f.sequence)
            > 0
        {
            self.clouds.on_loss();
        }
        match &f.msg {
            MavMessage::ATTITUDE(a) => {
                let (r, p, y) = (f64::from(a.roll), f64::from(a.pitch), f64::from(a.yaw));
                if r.is_finite() && p.is_finite() && y.is_finite() {
                    self.attitude = Some(world_from_body(r, p, y));
                }
            }
            MavMessage::LOCAL_POSITION_NED(lp) => {
                let yaw = self.attitude.map_or(0.0, |q| {
                    let (_, _, yaw_ned) = euler_ned_frd(q);
                    yaw_ned_to_enu(yaw_ned)
                });
                if let Some(s) = vehicle_state(lp, yaw) {
                    assert!(s.pos_m.is_finite() && s.vel_mps.is_finite() && s.t_s.is_finite());
                    let q = self.attitude.unwrap_or(DQuat::from_rotation_z(yaw));
                    self.poses.push(Pose {
                        t_s: s.t_s,
                        pos_m: s.pos_m,
                        world_from_body: q,
                    });
                    self.clouds.on_state(s.t_s);
                    self.state = Some(s);
                    self.tick(s);
                }
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) => {
                let g = LatLonAlt::from_int(o.latitude, o.longitude, o.altitude);
                if g.is_valid() {
                    self.origin = LocalOrigin::new(g);
                }
            }
            MavMessage::OBSTACLE_DISTANCE(od) => {
                let t = boot_time_of_usec(od.time_usec).unwrap_or(0.0);
                if let Ok(ring) = decode_obstacle_distance(od, t) {
                    assert!(!ring.ranges_m.is_empty());
                    assert_eq!(ring.angles_rad.len(), ring.ranges_m.len());
                    assert!(ring.max_range_m.is_finite() && ring.max_range_m > 0.0);
                    assert!(ring.angles_rad.iter().all(|a| a.is_finite()), "{ring:?}");
                    assert!(ring.ranges_m.iter().all(|&r| r > 0.0), "{ring:?}");
                    if let (Some(pose), Some(state)) = (self.poses.at(ring.t_s), self.state) {
                        let scan = ring.to_scan(&pose);
                        check_scan(&scan);
                        self.pilot.push_scan(&scan, &state);
                    }
                }
            }
            MavMessage::DISTANCE_SENSOR(ds) => {
                if let Ok(r) = decode_distance_sensor(ds) {
                    assert!(r.t_s.is_finite());
                    assert!(
                        r.range_m == f64::INFINITY || (r.range_m.is_finite() && r.range_m >= 0.0)
                    );
                    if let Some(pose) = self.poses.latest() {
                        let reading = vertical_reading(&r, &pose, 0.0);
                        assert!(reading.dir_world.is_finite() && reading.origin_m.is_finite());
                        self.pilot.push_vertical(reading);
                    }
                }
            }
            MavMessage::OBSTACLE_DISTANCE_3D(p) => {
                let pose = self.poses.at(f64::from(p.time_boot_ms) * 1e-3);
                let _ = self.clouds.push(p, pose.as_ref());
            }
            MavMessage::FOLLOW_TARGET(ft) => {
                let fix = gme_from_follow_target(ft, &self.origin);
                self.gme(fix);
            }
            MavMessage::GLOBAL_POSITION_INT(g) => {
                let fix = gme_from_global_position(g, &self.origin);
                self.gme(fix);
            }
            _ => {}
        }
    }

    fn tick(&mut self, state: VehicleState) {
        if let Some(cloud) = self.clouds.take() {
            assert!(cloud.points_body_m.iter().all(|p| p.is_finite()));
            if let Some(pose) = self.poses.at(cloud.t_s) {
                let scan = self.fill.scan(&cloud, &pose, &self.grid);
                check_scan(&scan);
                self.pilot.push_scan(&scan, &state);
            }
        }
        let out = self.pilot.step(state.t_s, &state);
        self.steps += 1;
        let v = out.setpoint.vel_mps;
        assert!(v.is_finite(), "{out:?}");
        let h = v.truncate().length();
        assert!(h <= self.limits.max_speed_mps * (1.0 + 1e-9), "{out:?}");
        assert!(
            v.z <= self.limits.climb_speed_mps && v.z >= -self.limits.descent_speed_mps,
            "{out:?}"
        );
        assert!(out.setpoint.yaw_rad.is_none_or(f64::is_finite), "{out:?}");
    }
}

/// Runs one fuzz input (the seeds' format, see [`seeds`]): decodes it in
/// chunks, re-encodes and decodes every frame again, and handles it.
/// Returns the frames decoded.
pub fn run_input(data: &[u8]) -> u64 {
    let Some((&mode, rest)) = data.split_first() else {
        return 0;
    };
    let Some((&chunk, rest)) = rest.split_first() else {
        return 0;
    };
    let datagram = mode & 1 == 1;
    let kind = PlannerKind::ALL[usize::from(mode >> 1) % PlannerKind::ALL.len()];
    let mut h = Handler::new(kind);
    let mut decoder = Decoder::new();
    let mut decoded = 0u64;
    let chunk = if chunk == 0 {
        rest.len().max(1)
    } else {
        usize::from(chunk)
    };
    for piece in rest.chunks(chunk) {
        let frames = decoder.decode(piece, datagram);
        decoded += frames.len() as u64;
        for f in &frames {
            // What we decoded, our encoder writes and we decode again.
            let mut enc = Encoder::new(f.system_id, f.component_id);
            let again = Decoder::new().decode(&enc.encode(&f.msg), true);
            assert_eq!(again.len(), 1, "{:?}", f.msg);
            assert_eq!(again[0].msg.message_id(), f.msg.message_id());
            h.handle(f);
        }
    }
    assert_eq!(decoder.counters().frames, decoded);
    decoded
}

/// `fly`'s configuration read from `text`: an accepted one gives a finite
/// 3-D grid of at most 2^20 cells and builds a pilot for its planner; a
/// refusal names the file and a line and column inside the text.
pub fn check_fly_config(text: &str) {
    match FlyConfig::parse_str(text, "fly.toml") {
        Ok(c) => {
            let grid = c.grid_3d();
            assert!(grid.azimuth_step_rad.is_finite() && grid.azimuth_step_rad > 0.0);
            assert!(
                grid.azimuth_count() * grid.ring_count <= 1 << 20,
                "{grid:?}"
            );
            let _ = c.pilot(c.planner);
        }
        Err(e) => {
            let lines = text.split('\n').count();
            let (line, column) = match &e {
                ConfigError::Toml { line, column, .. }
                | ConfigError::Value { line, column, .. } => (*line, *column),
                ConfigError::Scenario(s) => (s.line, s.column),
                ConfigError::Read { .. } => panic!("parse_str reads no file: {e}"),
            };
            assert!(line >= 1 && line <= lines, "line {line} of {lines}: {e}");
            assert!(column >= 1, "{e}");
            assert!(
                e.to_string().starts_with(&format!("fly.toml:{line}:")),
                "{e}"
            );
        }
    }
}
