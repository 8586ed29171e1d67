//! `escapefield fly --connect URL`: the companion-computer program. It flies
//! the on-board planner (the same `escapefield-onboard` code the simulator
//! runs) against a PX4 or ArduPilot autopilot over MAVLink.
//!
//! Time is the autopilot's (`time_boot_ms`), so it works against a simulator
//! running faster than real time: the planner runs at `drone.control_rate_hz`
//! of autopilot time, on each LOCAL_POSITION_NED that crosses the next tick,
//! and each run sends one SET_POSITION_TARGET_LOCAL_NED (velocity only,
//! type_mask 3527, or 2503 with a yaw toward the GME). ENU becomes NED only
//! in [`crate::frames`].
//!
//! Failsafes, each logged: GME reports stale ([`config::FailsafeSection::gme_stale_s`]):
//! hold position at altitude; obstacle data stale
//! ([`config::FailsafeSection::obstacle_stale_s`]): brake to zero horizontal velocity;
//! the autopilot leaves the commanded mode or disarms: stop sending and say
//! so; no HEARTBEAT: stop; malformed or foreign messages: ignored and counted.

pub mod config;
pub mod engage;
pub mod log;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use escapefield_onboard::gme::{GmeEstimate, GmeEstimator, GmeEstimatorConfig, GmeReport};
use escapefield_onboard::perception::{Perception, PerceptionConfig, TrackedObstacle};
use escapefield_onboard::planner::{PlanInput, PlanOutput, Planner};
use escapefield_onboard::types::{Setpoint, VehicleLimits, VehicleState};
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavCmd, MavFrame, MavLandedState, MavMessage, MavModeFlag, MavResult, MavState,
    MavType, PositionTargetTypemask, COMMAND_LONG_DATA, HEARTBEAT_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use crate::codec::{Decoder, Encoder, Frame};
use crate::frames::{enu_to_ned, ned_to_enu, world_from_body, yaw_enu_to_ned, yaw_ned_to_enu};
use crate::geodetic::{LatLonAlt, LocalOrigin};
use crate::inputs::{
    boot_time_of_usec, decode_distance_sensor, decode_obstacle_distance, gme_from_follow_target,
    gme_from_global_position, vehicle_state, vertical_obstacle, CloudAssembler, Facing, GmeFix,
    Grid3d, Pose, PoseHistory, RawRing, VerticalRange,
};
use crate::link::{Link, LinkError};
use crate::modes::{follow_mode, is_follow_mode, mode_name, px4_main_sub, Firmware};
use config::{FlyConfig, GmeSource, GmeTimestamps};
use engage::{Phase, StopReason};
use log::{FlyCounters, FlyRow, FlySummary};

/// Velocity-only SET_POSITION_TARGET_LOCAL_NED type_mask (0x0DC7): ignore
/// position, acceleration, yaw and yaw rate.
pub const TYPE_MASK_VELOCITY: u16 = 3527;
/// Velocity and yaw type_mask (0x09C7): [`TYPE_MASK_VELOCITY`] with the yaw used.
pub const TYPE_MASK_VELOCITY_YAW: u16 = 2503;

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
    /// Planner name (overrides the config's `fly.planner`).
    #[arg(long, value_name = "NAME")]
    pub planner: Option<String>,
    /// Write fly.csv and fly-summary.json to this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Give up when no autopilot HEARTBEAT arrives within this long, s
    /// (wall clock; 0 waits for ever).
    #[arg(long, default_value_t = 0.0, value_name = "S")]
    pub wait_s: f64,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
}

/// Why `fly` could not run.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// The link could not be opened.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The configuration is wrong.
    #[error(transparent)]
    Config(#[from] config::ConfigError),
}

/// What a flight did.
#[derive(Debug, Clone)]
pub struct FlyOutcome {
    /// Why it stopped.
    pub stop: StopReason,
    /// Counters, events and rates.
    pub summary: FlySummary,
    /// One row per setpoint sent.
    pub rows: Vec<FlyRow>,
}

/// The autopilot as its HEARTBEATs show it.
#[derive(Debug, Clone, Copy)]
struct Autopilot {
    system_id: u8,
    component_id: u8,
    firmware: Firmware,
    armed: bool,
    custom_mode: u32,
    last_heartbeat: Instant,
    in_air: Option<bool>,
}

/// Failsafes in force.
#[derive(Debug, Clone, Default)]
struct Failsafes {
    /// GME stale: the point held, m.
    gme_hold_m: Option<DVec3>,
    /// Obstacle data stale: the altitude held, m.
    obstacle_hold_z_m: Option<f64>,
    /// No vehicle state.
    state_lost: bool,
}

struct Fly<'a> {
    cfg: &'a FlyConfig,
    arm_and_takeoff: bool,
    quiet: bool,
    wait_s: f64,
    link: Link,
    decoder: Decoder,
    enc: Encoder,
    limits: VehicleLimits,
    planner: Box<dyn Planner>,
    perception: Perception,
    estimator: GmeEstimator,
    grid: Grid3d,
    ap: Option<Autopilot>,
    now_s: Option<f64>,
    state: Option<VehicleState>,
    state_wall: Option<Instant>,
    attitude: Option<(f64, DQuat)>,
    poses: PoseHistory,
    origin: Option<LocalOrigin>,
    origin_from_gps: bool,
    home_m: Option<DVec3>,
    pending_ring: Option<RawRing>,
    vertical: [Option<VerticalRange>; 2],
    clouds: CloudAssembler,
    last_obstacle_s: Option<f64>,
    phase: Phase,
    next_tick_s: Option<f64>,
    period_s: f64,
    last_sp: Setpoint,
    activate: bool,
    fs: Failsafes,
    counters: FlyCounters,
    events: Vec<(f64, String)>,
    rows: Vec<FlyRow>,
    stream_first: Option<(f64, Instant)>,
    stream_last: Option<(f64, Instant)>,
    stream_count: u64,
    phase_setpoints: u64,
    engaged_since_s: Option<f64>,
    engaged_s: f64,
    started: Instant,
    last_heartbeat_sent: Option<Instant>,
    last_origin_request: Option<Instant>,
    last_brake_sent: Option<Instant>,
    rates_requested: bool,
    waiting_for: String,
    takeoff_z_m: f64,
}

/// Wall-clock time of one wait for bytes.
const RECV_SLICE: Duration = Duration::from_millis(5);

impl<'a> Fly<'a> {
    fn new(cfg: &'a FlyConfig, args: &FlyArgs) -> Result<Fly<'a>, FlyError> {
        let mut planner_kind = cfg.planner;
        if let Some(name) = &args.planner {
            planner_kind =
                escapefield_onboard::planner::PlannerKind::from_name(name).ok_or_else(|| {
                    config::ConfigError::Value {
                        file: "--planner".into(),
                        key: "planner".into(),
                        message: format!("unknown planner `{name}`"),
                    }
                })?;
        }
        let planner = escapefield_sim::make_planner(&cfg.scenario, planner_kind)
            .map_err(config::ConfigError::from)?;
        let limits = cfg.limits();
        let link = Link::open(&args.connect)?;
        let period_s = 1.0 / limits.control_rate_hz.max(1e-3);
        Ok(Fly {
            cfg,
            arm_and_takeoff: args.arm_and_takeoff,
            quiet: args.quiet,
            wait_s: args.wait_s,
            link,
            decoder: Decoder::new(),
            enc: Encoder::new(cfg.mavlink.system_id, cfg.mavlink.component_id),
            limits,
            planner,
            perception: Perception::new(PerceptionConfig::from_limits(&limits)),
            estimator: GmeEstimator::new(GmeEstimatorConfig {
                stale_after_s: cfg.failsafe.gme_stale_s,
                ..GmeEstimatorConfig::default()
            }),
            grid: cfg.grid_3d(),
            ap: None,
            now_s: None,
            state: None,
            state_wall: None,
            attitude: None,
            poses: PoseHistory::default(),
            origin: None,
            origin_from_gps: false,
            home_m: None,
            pending_ring: None,
            vertical: [None, None],
            clouds: CloudAssembler::default(),
            last_obstacle_s: None,
            phase: Phase::WaitAutopilot,
            next_tick_s: None,
            period_s,
            last_sp: Setpoint::HOLD,
            activate: false,
            fs: Failsafes::default(),
            counters: FlyCounters::default(),
            events: Vec::new(),
            rows: Vec::new(),
            stream_first: None,
            stream_last: None,
            stream_count: 0,
            phase_setpoints: 0,
            engaged_since_s: None,
            engaged_s: 0.0,
            started: Instant::now(),
            last_heartbeat_sent: None,
            last_origin_request: None,
            last_brake_sent: None,
            rates_requested: false,
            waiting_for: String::new(),
            takeoff_z_m: 0.0,
        })
    }

    fn t(&self) -> f64 {
        self.now_s.unwrap_or(0.0)
    }

    fn event(&mut self, text: String) {
        let t = self.t();
        if !self.quiet {
            eprintln!("[fly t={t:.3} s] {text}");
        }
        self.events.push((t, text));
    }

    fn send(&mut self, msg: &MavMessage) {
        let bytes = self.enc.encode(msg);
        if !self.link.send(&bytes) {
            self.counters.send_failures += 1;
        }
    }

    fn command(&mut self, command: MavCmd, params: [f32; 7]) {
        let Some(ap) = self.ap else { return };
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system: ap.system_id,
            target_component: ap.component_id,
            confirmation: 0,
        }));
    }

    fn send_setpoint(&mut self, sp: &Setpoint) {
        let Some(ap) = self.ap else { return };
        let v = enu_to_ned(sp.vel_mps);
        let (yaw, mask) = match sp.yaw_rad {
            Some(y) if y.is_finite() => (yaw_enu_to_ned(y) as f32, TYPE_MASK_VELOCITY_YAW),
            _ => (0.0, TYPE_MASK_VELOCITY),
        };
        let fin = |x: f64| if x.is_finite() { x as f32 } else { 0.0 };
        let msg = MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: (self.t() * 1000.0).round().max(0.0) as u32,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            vx: fin(v[0]),
            vy: fin(v[1]),
            vz: fin(v[2]),
            afx: 0.0,
            afy: 0.0,
            afz: 0.0,
            yaw,
            yaw_rate: 0.0,
            type_mask: PositionTargetTypemask::from_bits_truncate(mask),
            target_system: ap.system_id,
            target_component: ap.component_id,
            coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
        });
        self.send(&msg);
        self.counters.setpoints_sent += 1;
        self.phase_setpoints += 1;
        self.stream_count += 1;
        let now = (self.t(), Instant::now());
        self.stream_first.get_or_insert(now);
        self.stream_last = Some(now);
        self.last_sp = *sp;
    }

    /// The whole flight: until a stop reason.
    fn run(&mut self) -> StopReason {
        loop {
            if let Phase::Stopped(r) = &self.phase {
                return r.clone();
            }
            let datagram = self.link.is_datagram();
            let bytes = self.link.recv(RECV_SLICE).to_vec();
            if !bytes.is_empty() {
                for f in self.decoder.decode(&bytes, datagram) {
                    self.handle(f);
                }
            }
            self.housekeeping();
            self.engage_step();
        }
    }

    fn handle(&mut self, f: Frame) {
        let m = &self.cfg.mavlink;
        if f.system_id == m.system_id && f.component_id == m.component_id {
            return; // our own messages echoed by a router
        }
        if self.ap.is_none() {
            if let MavMessage::HEARTBEAT(hb) = &f.msg {
                self.maybe_autopilot(&f, hb);
            }
            if self.ap.is_none() {
                self.counters.before_autopilot += 1;
                return;
            }
        }
        let Some(ap) = self.ap else { return };
        let gme_ok_ft = m.gme_source != GmeSource::GlobalPositionInt;
        let gme_ok_gpi = m.gme_source != GmeSource::FollowTarget;
        if let MavMessage::FOLLOW_TARGET(ft) = &f.msg {
            if gme_ok_ft {
                match &self.origin {
                    Some(o) => {
                        if let Some(fix) = gme_from_follow_target(ft, o) {
                            self.gme_fix(fix);
                        }
                    }
                    None => self.counters.gme_without_origin += 1,
                }
            } else {
                self.counters.unused += 1;
            }
            return;
        }
        if f.system_id == m.gme_system_id && f.system_id != ap.system_id {
            match &f.msg {
                MavMessage::GLOBAL_POSITION_INT(g) if gme_ok_gpi => match &self.origin {
                    Some(o) => {
                        if let Some(fix) = gme_from_global_position(g, o) {
                            self.gme_fix(fix);
                        }
                    }
                    None => self.counters.gme_without_origin += 1,
                },
                _ => self.counters.unused += 1,
            }
            return;
        }
        if f.system_id != ap.system_id {
            self.counters.foreign += 1;
            return;
        }
        let from_autopilot = f.component_id == ap.component_id;
        match &f.msg {
            MavMessage::HEARTBEAT(hb) if from_autopilot => self.heartbeat(hb),
            MavMessage::LOCAL_POSITION_NED(lp) if from_autopilot => {
                let t = f64::from(lp.time_boot_ms) * 1e-3;
                self.clock(t);
                let yaw = self.attitude.map_or(0.0, |(_, q)| yaw_of(q));
                if let Some(s) = vehicle_state(lp, yaw) {
                    self.counters.states += 1;
                    self.state = Some(s);
                    self.state_wall = Some(Instant::now());
                    if self.fs.state_lost {
                        self.fs.state_lost = false;
                        self.activate = true;
                        self.event("vehicle state back: resuming".into());
                    }
                    let q = self
                        .attitude
                        .map_or(DQuat::from_rotation_z(yaw), |(_, q)| q);
                    self.poses.push(Pose {
                        t_s: s.t_s,
                        pos_m: s.pos_m,
                        world_from_body: q,
                    });
                    self.clouds.on_state(s.t_s);
                    self.maybe_tick(s.t_s);
                }
            }
            MavMessage::ATTITUDE(a) if from_autopilot => {
                let t = f64::from(a.time_boot_ms) * 1e-3;
                let (r, p, y) = (f64::from(a.roll), f64::from(a.pitch), f64::from(a.yaw));
                if r.is_finite() && p.is_finite() && y.is_finite() {
                    self.clock(t);
                    self.attitude = Some((t, world_from_body(r, p, y)));
                }
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) => {
                let g = LatLonAlt::from_int(o.latitude, o.longitude, o.altitude);
                if g.is_valid() {
                    let new = LocalOrigin::new(g);
                    if self
                        .origin
                        .is_none_or(|old| !self.origin_from_gps || old.origin() != g)
                    {
                        let had = self.origin.is_some() && self.origin_from_gps;
                        self.origin = Some(new);
                        self.origin_from_gps = true;
                        self.event(format!(
                            "local origin {}: {:.7}, {:.7}, {:.2} m (GPS_GLOBAL_ORIGIN)",
                            if had { "moved" } else { "known" },
                            g.lat_deg,
                            g.lon_deg,
                            g.alt_m
                        ));
                    }
                } else {
                    self.counters.sensor_rejected += 1;
                }
            }
            MavMessage::HOME_POSITION(h) => {
                let home_m = ned_to_enu([f64::from(h.x), f64::from(h.y), f64::from(h.z)]);
                let g = LatLonAlt::from_int(h.latitude, h.longitude, h.altitude);
                if home_m.is_finite() && g.is_valid() {
                    self.home_m = Some(home_m);
                    if self.origin.is_none() {
                        // The origin is where home's local position points back to.
                        let at_home = LocalOrigin::new(g);
                        let o = at_home.to_geodetic(-home_m);
                        self.origin = Some(LocalOrigin::new(o));
                        self.event(format!(
                            "local origin known: {:.7}, {:.7}, {:.2} m (from HOME_POSITION)",
                            o.lat_deg, o.lon_deg, o.alt_m
                        ));
                    }
                } else {
                    self.counters.sensor_rejected += 1;
                }
            }
            MavMessage::EXTENDED_SYS_STATE(e) if from_autopilot => {
                if let Some(ap) = self.ap.as_mut() {
                    ap.in_air = match e.landed_state {
                        MavLandedState::MAV_LANDED_STATE_UNDEFINED => None,
                        MavLandedState::MAV_LANDED_STATE_ON_GROUND => Some(false),
                        _ => Some(true),
                    };
                }
            }
            MavMessage::OBSTACLE_DISTANCE(od) => {
                let now = self.t();
                let t = boot_time_of_usec(od.time_usec)
                    .filter(|t| (t - now).abs() <= 5.0)
                    .unwrap_or(now);
                match decode_obstacle_distance(od, t) {
                    Ok(ring) => self.pending_ring = Some(ring),
                    Err(_) => self.counters.sensor_rejected += 1,
                }
            }
            MavMessage::DISTANCE_SENSOR(ds) => match decode_distance_sensor(ds) {
                Ok(mut r) => {
                    let now = self.t();
                    if (r.t_s - now).abs() > 5.0 {
                        r.t_s = now;
                    }
                    let i = usize::from(r.facing == Facing::Down);
                    self.vertical[i] = Some(r);
                }
                Err(_) => self.counters.sensor_rejected += 1,
            },
            MavMessage::OBSTACLE_DISTANCE_3D(p) => {
                let pose = self.poses.at(f64::from(p.time_boot_ms) * 1e-3);
                if self.clouds.push(p, pose.as_ref()).is_err() {
                    self.counters.sensor_rejected += 1;
                }
                self.counters.points_out_of_range = self.clouds.out_of_range;
            }
            MavMessage::COMMAND_ACK(a) if from_autopilot => {
                let ours = a.target_system == 0 || a.target_system == self.cfg.mavlink.system_id;
                let watched = matches!(
                    a.command,
                    MavCmd::MAV_CMD_DO_SET_MODE
                        | MavCmd::MAV_CMD_COMPONENT_ARM_DISARM
                        | MavCmd::MAV_CMD_NAV_TAKEOFF
                );
                if ours && watched && a.result != MavResult::MAV_RESULT_ACCEPTED {
                    self.event(format!(
                        "autopilot answered {:?} to {:?}",
                        a.result, a.command
                    ));
                }
            }
            MavMessage::STATUSTEXT(s) => {
                let text = s
                    .text
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string();
                if !text.is_empty() {
                    self.event(format!("autopilot says: {text}"));
                }
            }
            _ => self.counters.unused += 1,
        }
    }

    fn maybe_autopilot(&mut self, f: &Frame, hb: &HEARTBEAT_DATA) {
        let m = &self.cfg.mavlink;
        let fw = match hb.autopilot {
            MavAutopilot::MAV_AUTOPILOT_PX4 => Some(Firmware::Px4),
            MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA => Some(Firmware::ArduPilot),
            _ => None,
        };
        let wanted = if m.autopilot_system_id != 0 {
            f.system_id == m.autopilot_system_id && f.component_id == m.autopilot_component_id
        } else {
            f.component_id == m.autopilot_component_id && fw.is_some()
        };
        if !wanted {
            return;
        }
        let firmware = fw.unwrap_or(Firmware::Px4);
        self.ap = Some(Autopilot {
            system_id: f.system_id,
            component_id: f.component_id,
            firmware,
            armed: hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
            custom_mode: hb.custom_mode,
            last_heartbeat: Instant::now(),
            in_air: None,
        });
        self.event(format!(
            "autopilot found: system {} component {}, {:?}{}, mode {}, {}",
            f.system_id,
            f.component_id,
            firmware,
            if fw.is_none() {
                " (assumed: it says neither PX4 nor ArduPilot)"
            } else {
                ""
            },
            mode_name(firmware, hb.custom_mode),
            if hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
            {
                "armed"
            } else {
                "disarmed"
            }
        ));
    }

    fn heartbeat(&mut self, hb: &HEARTBEAT_DATA) {
        if let Some(ap) = self.ap.as_mut() {
            ap.armed = hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
            ap.custom_mode = hb.custom_mode;
            ap.last_heartbeat = Instant::now();
        }
        self.engage_step();
    }

    /// Advances the autopilot clock; a jump back of more than 1 s is a reboot.
    fn clock(&mut self, t_s: f64) {
        match self.now_s {
            Some(now) if t_s < now - 1.0 => {
                self.event(format!(
                    "autopilot clock went back from {now:.3} s to {t_s:.3} s (reboot?): state, obstacles and GME reset"
                ));
                self.now_s = Some(t_s);
                self.poses = PoseHistory::default();
                self.next_tick_s = None;
                self.perception = Perception::new(PerceptionConfig::from_limits(&self.limits));
                self.estimator = GmeEstimator::new(*self.estimator.config());
                self.last_obstacle_s = None;
                self.activate = true;
            }
            Some(now) if t_s <= now => {}
            _ => self.now_s = Some(t_s),
        }
    }

    fn gme_fix(&mut self, fix: GmeFix) {
        let now = self.t();
        let plausible = fix.t_msg_s <= now + 0.5 && fix.t_msg_s >= now - 10.0;
        let t_s = match self.cfg.mavlink.gme_timestamps {
            GmeTimestamps::Message => fix.t_msg_s,
            GmeTimestamps::Arrival => now,
            GmeTimestamps::Auto if plausible => fix.t_msg_s,
            GmeTimestamps::Auto => now,
        };
        if t_s == now && fix.t_msg_s != now {
            self.counters.gme_arrival_stamped += 1;
        }
        self.counters.gme_reports += 1;
        self.estimator.push(GmeReport {
            t_s,
            pos_m: fix.pos_m,
        });
    }

    fn maybe_tick(&mut self, t_s: f64) {
        let due = self.next_tick_s.is_none_or(|n| t_s >= n - 1e-6);
        if !due {
            return;
        }
        let mut next = self.next_tick_s.unwrap_or(t_s) + self.period_s;
        if next <= t_s + 1e-6 {
            // Fell behind (a gap in the stream): restart the grid here.
            next = t_s + self.period_s;
        }
        self.next_tick_s = Some(next);
        self.tick(t_s);
    }

    /// Takes the obstacle data received since the last tick into perception.
    fn perceive(&mut self, state: &VehicleState) {
        let now = state.t_s;
        if let Some(ring) = self.pending_ring.take() {
            if let Some(pose) = self.poses.at(ring.t_s) {
                let scan = ring.to_scan(&pose);
                self.perception.update_scan(&scan, state);
                self.counters.scans_2d += 1;
                self.last_obstacle_s =
                    Some(self.last_obstacle_s.map_or(ring.t_s, |t| t.max(ring.t_s)));
            }
        }
        if let Some(mut cloud) = self.clouds.take() {
            if (cloud.t_s - now).abs() > 5.0 {
                cloud.t_s = now;
            }
            if let Some(pose) = self.poses.at(cloud.t_s) {
                let scan = cloud.to_scan(&pose, &self.grid);
                self.perception.update_scan(&scan, state);
                self.counters.scans_3d += 1;
                self.last_obstacle_s =
                    Some(self.last_obstacle_s.map_or(cloud.t_s, |t| t.max(cloud.t_s)));
            }
        }
    }

    fn obstacles(&self, now: f64) -> Vec<TrackedObstacle> {
        let mut obs = self.perception.obstacles().to_vec();
        if let Some(pose) = self.poses.latest() {
            for r in self.vertical.iter().flatten() {
                if now - r.t_s <= self.cfg.failsafe.obstacle_stale_s {
                    obs.extend(vertical_obstacle(
                        r,
                        &pose,
                        self.perception.config().ground_margin_m,
                    ));
                }
            }
        }
        obs
    }

    fn tick(&mut self, t_s: f64) {
        let Some(state) = self.state else { return };
        self.perceive(&state);
        let estimate = self.estimator.estimate(t_s);
        let obstacles = self.obstacles(t_s);
        let (sp, plan, mode): (Option<Setpoint>, Option<PlanOutput>, &'static str) = match &self
            .phase
        {
            Phase::Engaged => {
                let (sp, plan, mode) = self.engaged_setpoint(t_s, &state, &estimate, &obstacles);
                (Some(sp), plan, mode)
            }
            Phase::Streaming { .. } => (Some(Setpoint::HOLD), None, "streaming"),
            Phase::RequestMode { .. } => (Some(Setpoint::HOLD), None, "requesting-mode"),
            Phase::Arming { .. } => (Some(Setpoint::HOLD), None, "arming"),
            // ArduPilot flies its own takeoff: a setpoint would cut it short.
            Phase::TakingOff { .. } => (None, None, "taking-off"),
            Phase::WaitAutopilot | Phase::WaitReady | Phase::Stopped(_) => (None, None, "idle"),
        };
        if let Some(sp) = sp {
            self.send_setpoint(&sp);
            self.rows.push(FlyRow {
                t_s,
                vehicle: state,
                setpoint: sp,
                plan,
                mode,
                gme_m: if estimate.valid {
                    estimate.pos_m
                } else {
                    DVec3::ZERO
                },
                gme_age_s: estimate.age_s,
                obstacles: obstacles.len(),
            });
        }
    }

    fn engaged_setpoint(
        &mut self,
        t_s: f64,
        state: &VehicleState,
        estimate: &GmeEstimate,
        obstacles: &[TrackedObstacle],
    ) -> (Setpoint, Option<PlanOutput>, &'static str) {
        let fs_cfg = &self.cfg.failsafe;
        let gain = fs_cfg.hold_gain_per_s;
        let obstacle_age = self.last_obstacle_s.map_or(f64::INFINITY, |t| t_s - t);
        let obstacle_stale = obstacle_age > fs_cfg.obstacle_stale_s;
        let gme_stale = estimate.stale || !estimate.valid;
        if obstacle_stale {
            if self.fs.obstacle_hold_z_m.is_none() {
                self.fs.obstacle_hold_z_m = Some(state.pos_m.z);
                let age = if obstacle_age.is_finite() {
                    format!("{obstacle_age:.2} s old")
                } else {
                    "none yet".into()
                };
                self.event(format!(
                    "failsafe: obstacle data stale ({age}, limit {:.2} s): braking to zero horizontal velocity",
                    fs_cfg.obstacle_stale_s
                ));
            }
            let z = self.fs.obstacle_hold_z_m.unwrap_or(state.pos_m.z);
            let v = DVec3::new(0.0, 0.0, (z - state.pos_m.z) * gain);
            let sp = Setpoint {
                vel_mps: self.limits.clamp_velocity(v),
                yaw_rad: None,
            };
            return (sp, None, "obstacle-stale");
        }
        if self.fs.obstacle_hold_z_m.take().is_some() {
            self.activate = true;
            self.event("obstacle data back: resuming".into());
        }
        if gme_stale {
            if self.fs.gme_hold_m.is_none() {
                let p = state.pos_m;
                let hold = DVec3::new(p.x, p.y, p.z.max(self.limits.min_altitude_m));
                self.fs.gme_hold_m = Some(hold);
                let age = if estimate.valid {
                    format!("newest {:.2} s old", estimate.age_s)
                } else {
                    "none yet".into()
                };
                self.event(format!(
                    "failsafe: GME reports stale ({age}, limit {:.2} s): holding position at ({:.1}, {:.1}, {:.1}) m",
                    fs_cfg.gme_stale_s, hold.x, hold.y, hold.z
                ));
            }
            let hold = self.fs.gme_hold_m.unwrap_or(state.pos_m);
            let mut v = (hold - state.pos_m) * gain;
            let h = v.truncate().length();
            if h > fs_cfg.hold_max_speed_mps {
                let k = fs_cfg.hold_max_speed_mps / h;
                v.x *= k;
                v.y *= k;
            }
            let sp = Setpoint {
                vel_mps: self.limits.clamp_velocity(v),
                yaw_rad: None,
            };
            return (sp, None, "gme-stale");
        }
        if self.fs.gme_hold_m.take().is_some() {
            self.activate = true;
            self.event("GME reports back: following".into());
        }
        if self.activate {
            self.activate = false;
            let last = self.last_sp;
            self.planner.activate(t_s, &last, state);
        }
        let out = self.planner.plan(&PlanInput {
            t_s,
            vehicle: state,
            gme: estimate,
            obstacles,
        });
        (out.setpoint, Some(out), "engaged")
    }

    fn housekeeping(&mut self) {
        let now = Instant::now();
        if self
            .last_heartbeat_sent
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
        {
            self.last_heartbeat_sent = Some(now);
            self.send(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        let Some(ap) = self.ap else {
            if self.wait_s > 0.0 && self.started.elapsed().as_secs_f64() > self.wait_s {
                self.stop(StopReason::NoAutopilot);
            }
            return;
        };
        if ap.last_heartbeat.elapsed().as_secs_f64() > self.cfg.failsafe.link_lost_s {
            self.stop(StopReason::LinkLost);
            return;
        }
        if self.origin.is_none()
            && self
                .last_origin_request
                .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(2))
        {
            self.last_origin_request = Some(now);
            self.command(
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                [49.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            );
            self.command(
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            );
        }
        if !self.rates_requested && self.cfg.mavlink.request_rates {
            self.rates_requested = true;
            for id in [32.0f32, 30.0] {
                self.command(
                    MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                    [id, 20_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                );
            }
        }
        // No vehicle state while setpoints are due: brake, on the wall clock.
        let streaming = matches!(
            self.phase,
            Phase::Streaming { .. }
                | Phase::RequestMode { .. }
                | Phase::Arming { .. }
                | Phase::Engaged
        );
        let stale = self
            .state_wall
            .is_none_or(|t| t.elapsed().as_secs_f64() > self.cfg.failsafe.state_stale_s);
        if streaming && stale {
            if !self.fs.state_lost {
                self.fs.state_lost = true;
                self.event(format!(
                    "failsafe: no vehicle state (LOCAL_POSITION_NED) for {:.2} s: sending zero velocity",
                    self.cfg.failsafe.state_stale_s
                ));
            }
            if self
                .last_brake_sent
                .is_none_or(|t| t.elapsed().as_secs_f64() >= self.period_s)
            {
                self.last_brake_sent = Some(Instant::now());
                self.send_setpoint(&Setpoint::HOLD);
            }
        }
    }

    fn stop(&mut self, reason: StopReason) {
        if matches!(self.phase, Phase::Stopped(_)) {
            return;
        }
        if let Some(t0) = self.engaged_since_s.take() {
            self.engaged_s += self.t() - t0;
        }
        self.event(format!("stop: {reason}"));
        self.phase = Phase::Stopped(reason);
    }

    fn set_phase(&mut self, phase: Phase) {
        if phase == Phase::Engaged && self.phase != Phase::Engaged {
            self.engaged_since_s = Some(self.t());
            self.activate = true;
            // The planner's ticks start at the next state.
            self.next_tick_s = None;
        }
        self.phase = phase;
        self.phase_setpoints = 0;
    }

    fn missing_for_engage(&self) -> Vec<&'static str> {
        let mut missing = Vec::new();
        if self.state.is_none() {
            missing.push("the vehicle state (LOCAL_POSITION_NED)");
        }
        if self.origin.is_none() {
            missing.push("the local origin (GPS_GLOBAL_ORIGIN or HOME_POSITION)");
        }
        if let Some(ap) = self.ap {
            if !self.arm_and_takeoff {
                if !ap.armed {
                    missing.push("an armed vehicle (fly arms only with --arm-and-takeoff)");
                } else if !self.airborne(self.cfg.engage.min_height_m) {
                    missing
                        .push("the vehicle in the air (fly takes off only with --arm-and-takeoff)");
                }
            }
        }
        missing
    }

    fn airborne(&self, min_height_m: f64) -> bool {
        let Some(ap) = self.ap else { return false };
        let height = self
            .state
            .map(|s| s.pos_m.z - self.home_m.map_or(0.0, |h| h.z));
        match ap.in_air {
            Some(a) => a,
            None => height.is_some_and(|h| h >= min_height_m),
        }
    }

    fn follow_mode_name(&self) -> String {
        match self.ap.map(|a| a.firmware) {
            Some(Firmware::ArduPilot) => "GUIDED".into(),
            _ => "OFFBOARD".into(),
        }
    }

    fn request_mode(&mut self) {
        let Some(ap) = self.ap else { return };
        let mode = follow_mode(ap.firmware);
        let (p2, p3) = match ap.firmware {
            Firmware::Px4 => {
                let (main, sub) = px4_main_sub(mode);
                (f32::from(main), f32::from(sub))
            }
            Firmware::ArduPilot => (mode as f32, 0.0),
        };
        self.command(
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, p2, p3, 0.0, 0.0, 0.0, 0.0],
        );
    }

    fn engage_step(&mut self) {
        let Some(ap) = self.ap else { return };
        let now = self.t();
        let retry = self.cfg.engage.retry_s;
        let attempts = self.cfg.engage.attempts;
        let in_mode = is_follow_mode(ap.firmware, ap.custom_mode);
        match self.phase.clone() {
            Phase::Stopped(_) => {}
            Phase::WaitAutopilot => self.set_phase(Phase::WaitReady),
            Phase::WaitReady => {
                let missing = self.missing_for_engage();
                if missing.is_empty() {
                    self.waiting_for.clear();
                    self.event(format!(
                        "streaming hold setpoints for {:.1} s before asking for {}",
                        self.cfg.engage.stream_before_mode_s,
                        self.follow_mode_name()
                    ));
                    self.set_phase(Phase::Streaming { since_s: now });
                } else {
                    let w = missing.join(", ");
                    if w != self.waiting_for {
                        self.event(format!("waiting for {w}"));
                        self.waiting_for = w;
                    }
                }
            }
            Phase::Streaming { since_s } => {
                let rate_hz = self.limits.control_rate_hz;
                let needed = (self.cfg.engage.stream_before_mode_s * rate_hz * 0.5)
                    .floor()
                    .max(1.0) as u64;
                if now - since_s >= self.cfg.engage.stream_before_mode_s
                    && self.phase_setpoints >= needed
                {
                    self.event(format!("asking for {}", self.follow_mode_name()));
                    self.request_mode();
                    self.phase = Phase::RequestMode {
                        attempts: 1,
                        last_s: now,
                    };
                }
            }
            Phase::RequestMode {
                attempts: a,
                last_s,
            } => {
                if in_mode {
                    self.event(format!(
                        "autopilot in {}",
                        mode_name(ap.firmware, ap.custom_mode)
                    ));
                    if ap.armed
                        && (ap.firmware == Firmware::Px4
                            || self.airborne(self.limits.min_altitude_m - 1.0))
                    {
                        self.event("engaged: the planner flies".into());
                        self.set_phase(Phase::Engaged);
                    } else if ap.armed {
                        // ArduPilot armed on the ground (only with --arm-and-takeoff).
                        self.start_takeoff(now);
                    } else if self.arm_and_takeoff {
                        self.event("arming".into());
                        self.command(
                            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                        );
                        self.set_phase(Phase::Arming {
                            attempts: 1,
                            last_s: now,
                        });
                    } else {
                        self.stop(StopReason::Disarmed);
                    }
                } else if now - last_s >= retry {
                    if a >= attempts {
                        let what = self.follow_mode_name();
                        self.stop(StopReason::Refused { what });
                    } else {
                        self.request_mode();
                        self.phase = Phase::RequestMode {
                            attempts: a + 1,
                            last_s: now,
                        };
                    }
                }
            }
            Phase::Arming {
                attempts: a,
                last_s,
            } => {
                if !in_mode {
                    self.stop(StopReason::ModeLeft {
                        now: mode_name(ap.firmware, ap.custom_mode),
                    });
                } else if ap.armed {
                    match ap.firmware {
                        Firmware::Px4 => {
                            self.event("armed; engaged: the planner climbs and follows".into());
                            self.set_phase(Phase::Engaged);
                        }
                        Firmware::ArduPilot => self.start_takeoff(now),
                    }
                } else if now - last_s >= retry {
                    if a >= attempts {
                        self.stop(StopReason::Refused {
                            what: "arming".into(),
                        });
                    } else {
                        self.command(
                            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                        );
                        self.phase = Phase::Arming {
                            attempts: a + 1,
                            last_s: now,
                        };
                    }
                }
            }
            Phase::TakingOff {
                attempts: a,
                last_s,
            } => {
                let z = self.state.map_or(0.0, |s| s.pos_m.z);
                if !in_mode {
                    self.stop(StopReason::ModeLeft {
                        now: mode_name(ap.firmware, ap.custom_mode),
                    });
                } else if !ap.armed {
                    self.stop(StopReason::Disarmed);
                } else if z >= self.limits.min_altitude_m - escapefield_sim::CLIMB_DONE_MARGIN_M {
                    self.event("takeoff done; engaged: the planner follows".into());
                    self.set_phase(Phase::Engaged);
                } else if now - last_s >= 5.0 * retry && z < self.takeoff_z_m + 0.3 {
                    if a >= attempts {
                        self.stop(StopReason::Refused {
                            what: "takeoff".into(),
                        });
                    } else {
                        self.send_takeoff();
                        self.takeoff_z_m = z;
                        self.phase = Phase::TakingOff {
                            attempts: a + 1,
                            last_s: now,
                        };
                    }
                } else if now - last_s >= 5.0 * retry {
                    self.takeoff_z_m = z;
                    self.phase = Phase::TakingOff {
                        attempts: a,
                        last_s: now,
                    };
                }
            }
            Phase::Engaged => {
                if !in_mode {
                    self.stop(StopReason::ModeLeft {
                        now: mode_name(ap.firmware, ap.custom_mode),
                    });
                } else if !ap.armed {
                    self.stop(StopReason::Disarmed);
                }
            }
        }
    }

    fn send_takeoff(&mut self) {
        let alt = self.limits.min_altitude_m as f32;
        self.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, alt],
        );
    }

    fn start_takeoff(&mut self, now: f64) {
        self.event(format!("taking off to {:.1} m", self.limits.min_altitude_m));
        self.takeoff_z_m = self.state.map_or(0.0, |s| s.pos_m.z);
        self.send_takeoff();
        self.set_phase(Phase::TakingOff {
            attempts: 1,
            last_s: now,
        });
    }

    fn summary(&self, stop: &StopReason) -> FlySummary {
        let (rate, rate_wall) = match (self.stream_first, self.stream_last) {
            (Some((t0, w0)), Some((t1, w1))) if self.stream_count > 1 => {
                let n = (self.stream_count - 1) as f64;
                let dt = t1 - t0;
                let dw = w1.duration_since(w0).as_secs_f64();
                (
                    if dt > 0.0 { n / dt } else { 0.0 },
                    if dw > 0.0 { n / dw } else { 0.0 },
                )
            }
            _ => (0.0, 0.0),
        };
        let d = self.decoder.counters();
        FlySummary {
            stop_reason: stop.to_string(),
            counters: self.counters,
            decode: d,
            malformed: d.malformed(),
            setpoint_rate_hz: rate,
            setpoint_rate_wall_hz: rate_wall,
            engaged_s: self.engaged_s + self.engaged_since_s.map_or(0.0, |t0| self.t() - t0),
            events: self.events.clone(),
        }
    }
}

/// The yaw (ENU, rad) of a FLU-to-ENU attitude.
fn yaw_of(q: DQuat) -> f64 {
    let (_, _, yaw_ned) = crate::frames::euler_ned_frd(q);
    yaw_ned_to_enu(yaw_ned)
}

/// Flies with `cfg` on the link of `args` until a stop reason: the
/// autopilot left the mode, disarmed, the link was lost, or engaging failed.
pub fn fly(cfg: &FlyConfig, args: &FlyArgs) -> Result<FlyOutcome, FlyError> {
    let mut f = Fly::new(cfg, args)?;
    if !f.quiet {
        eprintln!(
            "fly: planner {} on {}{}",
            f.planner.name(),
            args.connect,
            if args.arm_and_takeoff {
                ", will arm and take off"
            } else {
                ", will not arm or take off"
            }
        );
    }
    let stop = f.run();
    let summary = f.summary(&stop);
    Ok(FlyOutcome {
        stop,
        summary,
        rows: std::mem::take(&mut f.rows),
    })
}

/// `escapefield fly --connect URL [--config FILE]`: flies, writes the log
/// with `--out`, prints the summary. A stop by the autopilot or the pilot
/// (mode left, disarm, link lost) is a normal end; failing to engage is an error.
pub fn run_fly(args: &FlyArgs) -> anyhow::Result<()> {
    let cfg = match &args.config {
        Some(p) => FlyConfig::load(p)?,
        None => FlyConfig::defaults()?,
    };
    let outcome = fly(&cfg, args)?;
    let s = &outcome.summary;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
        log::write_csv(&outcome.rows, &dir.join("fly.csv"))?;
        log::write_summary(s, &dir.join("fly-summary.json"))?;
    }
    println!("fly: {}", s.stop_reason);
    println!(
        "fly: {} setpoints at {:.1} Hz (autopilot clock), {:.1} s engaged; ignored: {} malformed frames, {} unknown messages, {} foreign, {} unused",
        s.counters.setpoints_sent, s.setpoint_rate_hz, s.engaged_s, s.malformed, s.decode.unknown_id,
        s.counters.foreign, s.counters.unused
    );
    if outcome.stop.is_failure() {
        anyhow::bail!("fly: {}", outcome.stop);
    }
    Ok(())
}
