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
//! The on-board loop is the [`Pilot`] (the same one `escapefield run` and the
//! benchmark fly): `fly` only feeds it the autopilot's messages and clock
//! and sends what it returns. The pilot's failsafes (GME reports stale:
//! hold position at altitude; range data stale: brake to zero horizontal
//! velocity; no vehicle state: zero velocity), with their thresholds in
//! [`FailsafeConfig`], are logged as events; the bridge's own stops: the
//! autopilot leaves the commanded mode or disarms: stop sending and say so;
//! no HEARTBEAT: stop; malformed or foreign messages: ignored and counted.

pub mod config;
pub mod engage;
mod failsafe;
pub mod log;
mod messages;
pub mod params;

use std::time::{Duration, Instant};

use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::pilot::{FailsafeConfig, Pilot, PilotStatus};
use escapefield_onboard::types::{Setpoint, VehicleLimits, VehicleState};
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavCmd, MavFrame, MavLandedState, MavMessage, MavModeFlag, MavResult, MavState,
    MavType, PositionTargetTypemask, HEARTBEAT_DATA, PARAM_REQUEST_READ_DATA, PARAM_VALUE_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA, TIMESYNC_DATA,
};

use crate::codec::{Decoder, Encoder, Frame};
use crate::frames::{enu_to_ned, ned_to_enu, world_from_body, yaw_enu_to_ned, yaw_ned_to_enu};
use crate::geodetic::{LatLonAlt, LocalOrigin};
use crate::inputs::{
    boot_time_of_usec, decode_distance_sensor, decode_obstacle_distance, gme_from_follow_target,
    gme_from_global_position, vehicle_state, vertical_reading, CloudAssembler, GmeFix, Grid3d,
    LossFill, Pose, PoseHistory, RawRing,
};
use crate::link::{Link, LinkError};
use crate::modes::{follow_mode, is_follow_mode, mode_name, px4_main_sub, Firmware};
use crate::sequence::SequenceWatch;
use crate::timesync::RoundTrip;
use config::{FlyConfig, GmeSource, SourceTimestamps};
use engage::{Phase, StopReason};
use log::{FlyCounters, FlyRow, FlySummary};

/// Velocity-only SET_POSITION_TARGET_LOCAL_NED type_mask (0x0DC7): ignore
/// position, acceleration, yaw and yaw rate.
pub const TYPE_MASK_VELOCITY: u16 = 3527;
/// Velocity and yaw type_mask (0x09C7): [`TYPE_MASK_VELOCITY`] with the yaw used.
pub const TYPE_MASK_VELOCITY_YAW: u16 = 2503;

/// The settings of `escapefield fly` (the binary's command line fills
/// them; see its `--help`).
#[derive(Debug, Clone, Default)]
pub struct FlyOptions {
    /// The autopilot link, e.g. `udpin:0.0.0.0:14540` (PX4 SITL's offboard
    /// port), `tcpout:127.0.0.1:5762` (ArduPilot SITL), `serial:/dev/ttyAMA0:921600`.
    pub connect: String,
    /// Arm, take off to the minimum altitude and follow. Without it `fly`
    /// never arms or takes off: it engages once a pilot has the vehicle armed in the air.
    pub arm_and_takeoff: bool,
    /// Planner name (overrides the config's `fly.planner`).
    pub planner: Option<String>,
    /// Give up when no autopilot HEARTBEAT arrives within this long, s
    /// (wall clock; 0 waits for ever).
    pub wait_s: f64,
    /// Print only the summary.
    pub quiet: bool,
    /// Write `fly.csv` (row by row, flushed), `fly-summary.json` (each
    /// second and at the end) and `run.mcap` to this folder.
    pub out: Option<std::path::PathBuf>,
    /// With `out`: do not write the MCAP flight log `run.mcap`.
    pub no_mcap: bool,
    /// Set (by a SIGINT or SIGTERM handler) to end the flight: `fly` hands
    /// the vehicle back to the autopilot's hold mode, writes the logs and
    /// returns.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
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
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// The log folder cannot be written.
    #[error("cannot write the flight log in {dir}: {source}")]
    Log {
        /// The folder.
        dir: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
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
    /// The pilot's status at the end ([`PilotStatus::Stopped`] once the
    /// bridge stopped).
    pub pilot_status: PilotStatus,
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

struct Fly<'a> {
    cfg: &'a FlyConfig,
    arm_and_takeoff: bool,
    quiet: bool,
    wait_s: f64,
    link: Link,
    decoder: Decoder,
    enc: Encoder,
    pilot: Pilot,
    grid: Grid3d,
    ap: Option<Autopilot>,
    now_s: Option<f64>,
    state: Option<VehicleState>,
    state_wall: Option<Instant>,
    attitude: Option<(f64, DQuat)>,
    poses: PoseHistory,
    origin: Option<LocalOrigin>,
    origin_from_gps: bool,
    /// Home in the autopilot's local frame (ENU), m.
    home_m: Option<DVec3>,
    pending_ring: Option<RawRing>,
    clouds: CloudAssembler,
    fill: LossFill,
    sequences: SequenceWatch,
    round_trip: RoundTrip,
    last_timesync_sent: Option<Instant>,
    phase: Phase,
    next_tick_s: Option<f64>,
    period_s: f64,
    last_sp: Setpoint,
    last_send_s: Option<f64>,
    activate: bool,
    state_lost: bool,
    counters: FlyCounters,
    events: Vec<(f64, String)>,
    rows: Vec<FlyRow>,
    stream_last: Option<(f64, Instant)>,
    /// Intervals between consecutive planner setpoints, summed over the
    /// streaming time only (gaps of a second or more left out): count,
    /// autopilot s, wall s.
    stream_intervals: (u64, f64, f64),
    log: Option<log::FlyLogWriter>,
    last_summary_write: Option<Instant>,
    phase_setpoints: u64,
    phase_first_sp_s: Option<f64>,
    engaged_since_s: Option<f64>,
    engaged_s: f64,
    started: Instant,
    last_heartbeat_sent: Option<Instant>,
    last_origin_request: Option<Instant>,
    last_brake_sent: Option<Instant>,
    rates_requested: bool,
    waiting_for: String,
    takeoff_z_m: f64,
    stop_flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// The last GME fix taken: arrival time (autopilot clock, s), position (m).
    last_gme_fix: Option<(f64, DVec3)>,
    planner_choice: escapefield_onboard::planner::PlannerChoice,
    ap_limits: params::AutopilotLimits,
}

/// A GME fix farther than this from the local origin horizontally is
/// implausible, m (a follow flight stays within radio range).
pub const GME_MAX_RANGE_M: f64 = 20_000.0;
/// A GME fix more than this above or below the local origin is implausible, m.
pub const GME_MAX_HEIGHT_M: f64 = 2_000.0;
/// A GME fix that implies a faster move than this from the last one taken is
/// implausible, m/s (a ground vehicle; the planner's design speed is 20 m/s).
pub const GME_MAX_SPEED_MPS: f64 = 60.0;
/// Position noise allowed on top of [`GME_MAX_SPEED_MPS`], m.
pub const GME_JUMP_SLACK_M: f64 = 20.0;

/// Wall-clock time of one wait for bytes.
const RECV_SLICE: Duration = Duration::from_millis(5);

/// A home farther than this above or below the local origin is not taken as
/// the ground (a bogus HOME_POSITION): altitudes stay above the origin, m.
const HOME_ABOVE_ORIGIN_MAX_M: f64 = 100.0;

impl<'a> Fly<'a> {
    /// Home's local altitude, m: what is taken off every local altitude so
    /// that altitudes are above home (the ground); 0 while home is not known
    /// or is implausibly far from the origin.
    fn home_local_z_m(&self) -> f64 {
        self.home_m.map_or(0.0, |h| {
            if h.z.abs() <= HOME_ABOVE_ORIGIN_MAX_M {
                h.z
            } else {
                0.0
            }
        })
    }

    fn new(cfg: &'a FlyConfig, args: &FlyOptions) -> Result<Fly<'a>, FlyError> {
        if !(args.wait_s.is_finite() && args.wait_s >= 0.0) {
            return Err(FlyError::Setting(format!(
                "--wait-s must be zero (wait for ever) or a positive number of seconds, got {}",
                args.wait_s
            )));
        }
        let mut planner_choice = cfg.planner;
        if let Some(name) = &args.planner {
            planner_choice = escapefield_onboard::planner::PlannerChoice::from_name(name)
                .ok_or_else(|| config::ConfigError::Value {
                    file: "--planner".into(),
                    line: 1,
                    column: 1,
                    key: "planner".into(),
                    message: format!("unknown planner `{name}`"),
                })?;
        }
        let pilot = cfg.pilot(planner_choice)?;
        let link = Link::open(&args.connect)?;
        let period_s = pilot.config().limits.control_period_s();
        Ok(Fly {
            cfg,
            arm_and_takeoff: args.arm_and_takeoff,
            quiet: args.quiet,
            wait_s: args.wait_s,
            link,
            decoder: Decoder::new(),
            enc: Encoder::new(cfg.mavlink.system_id, cfg.mavlink.component_id),
            pilot,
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
            clouds: CloudAssembler::default(),
            fill: LossFill::new(cfg.obstacle_3d.fill_lost_s),
            sequences: SequenceWatch::default(),
            round_trip: RoundTrip::default(),
            last_timesync_sent: None,
            phase: Phase::WaitAutopilot,
            next_tick_s: None,
            period_s,
            last_sp: Setpoint::HOLD,
            last_send_s: None,
            activate: false,
            state_lost: false,
            counters: FlyCounters::default(),
            events: Vec::new(),
            rows: Vec::new(),
            stream_last: None,
            stream_intervals: (0, 0.0, 0.0),
            log: None,
            last_summary_write: None,
            phase_setpoints: 0,
            phase_first_sp_s: None,
            engaged_since_s: None,
            engaged_s: 0.0,
            started: Instant::now(),
            last_heartbeat_sent: None,
            last_origin_request: None,
            last_brake_sent: None,
            rates_requested: false,
            waiting_for: String::new(),
            takeoff_z_m: 0.0,
            stop_flag: args.stop.clone(),
            last_gme_fix: None,
            planner_choice,
            ap_limits: params::AutopilotLimits::default(),
        })
    }

    /// The vehicle's limits the pilot flies with (the configuration's,
    /// lowered to the autopilot's once known).
    fn limits(&self) -> VehicleLimits {
        self.pilot.config().limits
    }

    /// The failsafes' thresholds (the pilot's).
    fn failsafe(&self) -> FailsafeConfig {
        self.pilot.config().failsafe
    }

    fn t(&self) -> f64 {
        self.now_s.unwrap_or(0.0)
    }

    fn event(&mut self, text: String) {
        let t = self.t();
        if !self.quiet {
            eprintln!("[fly t={t:.3} s] {text}");
        }
        if let Some(w) = self.log.as_ref() {
            w.event(t, &text);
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
        self.send(&crate::modes::command_long(
            command,
            params,
            ap.system_id,
            ap.component_id,
        ));
    }

    /// Sends `sp` as SET_POSITION_TARGET_LOCAL_NED (NED, velocity only or with a
    /// yaw); false when no autopilot is known yet.
    fn send_setpoint_message(&mut self, sp: &Setpoint) -> bool {
        let Some(ap) = self.ap else { return false };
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
        self.last_send_s = Some(self.t());
        true
    }

    /// Sends `sp` to the autopilot, and counts it as a planner tick of the stream.
    fn send_setpoint(&mut self, sp: &Setpoint) {
        if !self.send_setpoint_message(sp) {
            return;
        }
        self.counters.setpoints_sent += 1;
        self.phase_setpoints += 1;
        self.phase_first_sp_s
            .get_or_insert(self.now_s.unwrap_or(0.0));
        if !self.state_lost {
            // The rate counts the planner's ticks, not the wall-clock brakes,
            // over the time setpoints are streamed: an autopilot's own
            // takeoff, when none are sent by design, is left out.
            let now = (self.t(), Instant::now());
            if let Some((t0, w0)) = self.stream_last {
                let dt = now.0 - t0;
                if dt > 0.0 && dt < 1.0 {
                    let (n, ts, ws) = self.stream_intervals;
                    self.stream_intervals =
                        (n + 1, ts + dt, ws + now.1.duration_since(w0).as_secs_f64());
                }
            }
            self.stream_last = Some(now);
        }
        self.last_sp = *sp;
    }

    /// The whole flight: until a stop reason.
    fn run(&mut self) -> StopReason {
        loop {
            if let Phase::Stopped(r) = &self.phase {
                return r.clone();
            }
            if let Some(flag) = &self.stop_flag {
                if flag.load(std::sync::atomic::Ordering::SeqCst) {
                    self.hand_back();
                    continue;
                }
            }
            let datagram = self.link.is_datagram();
            let bytes = self.link.recv(RECV_SLICE).to_vec();
            if !bytes.is_empty() {
                let had_autopilot = self.ap.is_some();
                for f in self.decoder.decode(&bytes, datagram) {
                    self.handle(f);
                }
                if !had_autopilot && self.ap.is_some() {
                    if let Some(addr) = self.link.last_sender() {
                        self.link.lock_peer(addr);
                        self.event(format!(
                            "sending to the autopilot at {addr} only (udpin locked)"
                        ));
                    }
                }
            }
            self.housekeeping();
            self.engage_step();
            self.write_summary(None, false);
        }
    }

    fn maybe_tick(&mut self, t_s: f64) {
        let due = self.next_tick_s.is_none_or(|n| t_s >= n - 1e-6);
        if !due {
            // Between planner ticks, the last setpoint is repeated once half a
            // period has passed since it was sent: the stream then stays at
            // 20 Hz or more at the autopilot when a state message comes late
            // and a tick has to wait for the next one. The planner still steps
            // at its own rate, and the stream's rate counts its ticks only.
            let streaming = matches!(
                self.phase,
                Phase::Engaged
                    | Phase::Streaming { .. }
                    | Phase::RequestMode { .. }
                    | Phase::Arming { .. }
            );
            if streaming
                && !self.state_lost
                && self
                    .last_send_s
                    .is_some_and(|t| t_s - t >= 0.5 * self.period_s - 1e-6)
            {
                let sp = self.last_sp;
                self.send_setpoint_message(&sp);
            }
            return;
        }
        let mut next = self.next_tick_s.unwrap_or(t_s) + self.period_s;
        if next <= t_s + 1e-6 {
            // A gap in the stream: the next grid point after this state.
            next += ((t_s - next) / self.period_s).floor().max(0.0) * self.period_s + self.period_s;
        }
        self.next_tick_s = Some(next);
        self.tick(t_s);
    }

    /// Our clock for TIMESYNC, ns since `fly` started (never 0, which
    /// marks a request).
    fn timesync_now_ns(&self) -> i64 {
        i64::try_from(self.started.elapsed().as_nanos())
            .unwrap_or(i64::MAX)
            .max(1)
    }

    /// Hands the obstacle data received since the last tick to the pilot.
    fn perceive(&mut self, state: &VehicleState) {
        let now = state.t_s;
        if let Some(ring) = self.pending_ring.take() {
            if let Some(pose) = self.poses.at(ring.t_s) {
                let scan = ring.to_scan(&pose);
                if let Some(w) = self.log.as_ref() {
                    w.scan(&scan, state);
                }
                self.pilot.push_scan(&scan, state);
                self.counters.scans_2d += 1;
            }
        }
        if let Some(mut cloud) = self.clouds.take() {
            // Its stamp is the sender's clock: mapped as range data are
            // (the arrival time by default), never farther than `now`.
            cloud.t_s = self.range_time(Some(cloud.t_s)).min(now);
            if let Some(pose) = self.poses.at(cloud.t_s) {
                let scan = self.fill.scan(&cloud, &pose, &self.grid);
                if let Some(w) = self.log.as_ref() {
                    w.scan(&scan, state);
                }
                self.pilot.push_scan(&scan, state);
                self.counters.scans_3d += 1;
            }
        }
    }

    /// The pilot's failsafe events, into the flight's events.
    fn pilot_events(&mut self) {
        for (_, text) in self.pilot.take_events() {
            self.event(text);
        }
    }

    fn tick(&mut self, t_s: f64) {
        let Some(state) = self.state else { return };
        self.perceive(&state);
        let (sp, out, mode): (Option<Setpoint>, Option<_>, &'static str) = match &self.phase {
            Phase::Engaged => {
                if self.activate {
                    self.activate = false;
                    let last = self.last_sp;
                    self.pilot.activate(t_s, &last, &state);
                }
                let out = self.pilot.step(t_s, &state);
                self.pilot_events();
                let mode = if out.status.is_failsafe() {
                    out.status.as_str()
                } else {
                    "engaged"
                };
                (Some(out.setpoint), Some(out), mode)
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
            let estimate = out.map_or_else(|| self.pilot.gme_estimate(t_s), |o| o.gme);
            self.push_row(FlyRow {
                t_s,
                vehicle: state,
                setpoint: sp,
                plan: out.and_then(|o| o.plan),
                status: out.map(|o| o.status),
                mode,
                gme_m: if estimate.valid {
                    estimate.pos_m
                } else {
                    DVec3::ZERO
                },
                gme_age_s: estimate.age_s,
                obstacles: out.map_or(0, |o| o.obstacles),
            });
        }
    }

    /// Keeps a row and writes it to `fly.csv` at once (with `--out`).
    fn push_row(&mut self, row: FlyRow) {
        if let Some(w) = self.log.as_mut() {
            if w.row(&row).is_err() {
                self.counters.log_write_failures += 1;
            }
        }
        self.rows.push(row);
    }

    /// Replaces `fly-summary.json` (with `--out`), at most once a second
    /// unless `now_or_never`.
    fn write_summary(&mut self, stop: Option<&StopReason>, now_or_never: bool) {
        if self.log.is_none() {
            return;
        }
        if !now_or_never
            && self
                .last_summary_write
                .is_some_and(|t| t.elapsed() < Duration::from_secs(1))
        {
            return;
        }
        self.last_summary_write = Some(Instant::now());
        let running = StopReason::Running;
        let summary = self.summary(stop.unwrap_or(&running));
        if let Some(w) = self.log.as_ref() {
            if w.summary(&summary).is_err() {
                self.counters.log_write_failures += 1;
            }
        }
    }

    fn summary(&self, stop: &StopReason) -> FlySummary {
        let (n, dt, dw) = self.stream_intervals;
        let n = n as f64;
        let (rate, rate_wall) = (
            if dt > 0.0 { n / dt } else { 0.0 },
            if dw > 0.0 { n / dw } else { 0.0 },
        );
        let d = self.decoder.counters();
        FlySummary {
            stop_reason: stop.to_string(),
            counters: FlyCounters {
                gme_outliers: self.pilot.counters().gme_outliers,
                frames_lost: self.sequences.lost,
                points_filled: self.fill.filled,
                ..self.counters
            },
            decode: d,
            malformed: d.malformed(),
            setpoint_rate_hz: rate,
            setpoint_rate_wall_hz: rate_wall,
            engaged_s: self.engaged_s + self.engaged_since_s.map_or(0.0, |t0| self.t() - t0),
            link_round_trip_s: self.round_trip.round_trip_s(),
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
pub fn fly(cfg: &FlyConfig, args: &FlyOptions) -> Result<FlyOutcome, FlyError> {
    let mut f = Fly::new(cfg, args)?;
    if !f.quiet {
        eprintln!(
            "fly: planner {} on {}{}",
            f.pilot.planner_name(),
            args.connect,
            if args.arm_and_takeoff {
                ", will arm and take off"
            } else {
                ", will not arm or take off"
            }
        );
    }
    if let Some(dir) = &args.out {
        f.log = Some(
            log::FlyLogWriter::create(dir, !args.no_mcap).map_err(|source| FlyError::Log {
                dir: dir.display().to_string(),
                source,
            })?,
        );
    }
    let stop = f.run();
    if let Some(w) = f.log.as_mut() {
        w.event(f.now_s.unwrap_or(0.0), &format!("stopped: {stop}"));
        if w.finish().is_err() {
            f.counters.log_write_failures += 1;
        }
    }
    f.write_summary(Some(&stop), true);
    let summary = f.summary(&stop);
    let pilot_status = f.pilot.step_without_state(f.t()).status;
    Ok(FlyOutcome {
        stop,
        summary,
        rows: std::mem::take(&mut f.rows),
        pilot_status,
    })
}
