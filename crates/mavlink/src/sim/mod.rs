//! `escapefield sim SCENARIO --mavlink URL`: the simulator as a PX4-like
//! autopilot on MAVLink.
//!
//! The world of the scenario ([`escapefield_sim::Simulation`]) is stepped at
//! [`PHYSICS_DT_S`] under the velocity command of the autopilot's mode
//! ([`autopilot::Autopilot`]): in OFFBOARD the companion's setpoints, else a
//! position hold. The scenario's clock starts when the vehicle is first
//! armed; until then the world waits (the GME stands at its start) while the
//! autopilot already talks. It sends HEARTBEAT (PX4, quadrotor),
//! LOCAL_POSITION_NED and ATTITUDE, GLOBAL_POSITION_INT, GPS_GLOBAL_ORIGIN and
//! HOME_POSITION (from `world.origin_lat_lon_alt`), EXTENDED_SYS_STATE,
//! SYS_STATUS, the lidar (OBSTACLE_DISTANCE and DISTANCE_SENSOR up and down
//! for a 2-D lidar, OBSTACLE_DISTANCE_3D for a 3-D one) and the GME's
//! reports (FOLLOW_TARGET, and GLOBAL_POSITION_INT from the GME's own system
//! id). It runs in real time or `--speed-factor` times faster and logs the
//! same [`RunLog`] as `escapefield run`, with empty force columns.

pub mod autopilot;
pub mod sensors;
pub mod telemetry;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use escapefield_onboard::follow::follow_point;
use escapefield_onboard::planner::{EscapeCase, Forces, Side, Status};
use escapefield_scenario::{Scenario, SensorKind};
use escapefield_sim::log::{LogRow, RunLog};
use escapefield_sim::{steps_per, Simulation, PHYSICS_DT_S};
use escapefield_vehicle::VelocityCommand;
use glam::DVec3;
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavMessage, MavModeFlag, MavSeverity, MavState, MavType,
};

use crate::codec::{DecodeCounters, Decoder, Encoder, Msg};
use crate::geodetic::{LatLonAlt, LocalOrigin};
use crate::link::{Link, LinkError};
use crate::modes::COMP_ID_AUTOPILOT;
use autopilot::{Autopilot, AutopilotCounters, Request};
use sensors::Thinning;

/// The command line of `escapefield sim SCENARIO --mavlink URL`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The MAVLink link, e.g. `udpout:127.0.0.1:14540` (where PX4 SITL sends
    /// its offboard stream), `udpin:0.0.0.0:14550`, `tcpin:127.0.0.1:5760`.
    #[arg(long, value_name = "URL")]
    pub mavlink: String,
    /// Simulated seconds per wall-clock second (1 = real time).
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed_factor: f64,
    /// Output folder for metrics.json, trajectory.csv and the figures
    /// (default `out/<scenario name>/mavlink`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Offboard-loss time, s (PX4 COM_OF_LOSS_T): with no setpoint for this
    /// long OFFBOARD falls back to Hold.
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub of_loss_s: f64,
    /// System id of the autopilot.
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    #[arg(long, default_value_t = 2, value_name = "ID")]
    pub gme_system_id: u8,
    /// Rate of LOCAL_POSITION_NED and ATTITUDE, Hz.
    #[arg(long, default_value_t = 100.0, value_name = "HZ")]
    pub state_rate_hz: f64,
    /// 3-D lidar: send every N-th azimuth of its beams.
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub points_azimuth_stride: usize,
    /// 3-D lidar: send every N-th ring of its beams.
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub points_ring_stride: usize,
    /// 3-D lidar: at most this many OBSTACLE_DISTANCE_3D points per second
    /// (the default fits a 921600 baud telemetry link beside the state
    /// stream); 0 for no limit (a UDP link).
    #[arg(long, default_value_t = 2000.0, value_name = "N")]
    pub points_per_second: f64,
    /// Give up when nothing has armed the vehicle within this long, s (wall clock).
    #[arg(long, default_value_t = 300.0, value_name = "S")]
    pub wait_arm_s: f64,
    /// Simulated duration after arming, s (default: the scenario's `duration_s`).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Lockstep with the companion: in OFFBOARD, before each physics step
    /// wait (up to 0.5 s of wall clock) until the setpoint of the latest
    /// control tick has come, as if the companion took no time. The
    /// companion must stamp its setpoints with the `time_boot_ms` of the
    /// state it planned on (`fly` does). Makes runs repeatable on a loaded machine.
    #[arg(long)]
    pub lockstep: bool,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
}

/// Why `sim --mavlink` could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimFaceError {
    /// The link could not be opened.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The scenario's sensor has no MAVLink form.
    #[error("scenario `{0}`: sensor.kind = \"oracle\" has no MAVLink form; use \"lidar\" or \"lidar2d\"")]
    Oracle(String),
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// Nobody armed the vehicle in time.
    #[error("no companion armed the vehicle within {0} s (wall clock); is `fly` running with --arm-and-takeoff, or a pilot arming it?")]
    NotArmed(f64),
}

/// What a MAVLink-driven simulation did.
#[derive(Debug, Clone)]
pub struct SimOutcome {
    /// The log, as `escapefield run` writes it (no forces, no planner status).
    pub log: RunLog,
    /// What the autopilot received.
    pub autopilot: AutopilotCounters,
    /// What the decoder saw.
    pub decode: DecodeCounters,
    /// Events (mode changes, failsafes), with their autopilot times, s.
    pub events: Vec<(f64, String)>,
    /// Autopilot boot time at which the scenario started (the first arming), s.
    pub start_boot_s: f64,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
}

/// Lockstep waits at most this long (wall clock) for a setpoint, then runs on.
const LOCKSTEP_TIMEOUT: Duration = Duration::from_millis(500);
/// Lockstep polls the link in slices of this length.
const POLL_SLICE: Duration = Duration::from_micros(500);

/// Frames are packed into datagrams of at most this many bytes.
const DATAGRAM_BYTES: usize = 1400;

/// Frames waiting to go out, flushed per step.
struct Outbox {
    ap: Encoder,
    gme: Encoder,
    buf: Vec<u8>,
    frame: Vec<u8>,
    datagram: bool,
}

impl Outbox {
    fn push(&mut self, link: &mut Link, msg: &Msg, from_gme: bool) {
        self.frame.clear();
        if from_gme {
            self.gme.encode_into(msg, &mut self.frame);
        } else {
            self.ap.encode_into(msg, &mut self.frame);
        }
        if self.buf.len() + self.frame.len() > DATAGRAM_BYTES || !self.datagram {
            self.flush(link);
        }
        self.buf.extend_from_slice(&self.frame);
    }

    fn flush(&mut self, link: &mut Link) {
        if !self.buf.is_empty() {
            link.send(&self.buf);
            self.buf.clear();
        }
    }
}

/// Steps of the boot clock per period of `hz` (at least 1).
fn every(hz: f64) -> u64 {
    steps_per(hz)
}

/// Runs `scenario` as a PX4-like autopilot on the MAVLink link `args.mavlink`.
pub fn simulate(scenario: &Scenario, args: &SimArgs) -> Result<SimOutcome, SimFaceError> {
    if scenario.sensor.kind == SensorKind::Oracle {
        return Err(SimFaceError::Oracle(scenario.name.clone()));
    }
    if !(args.speed_factor.is_finite() && args.speed_factor > 0.0) {
        return Err(SimFaceError::Setting(format!(
            "--speed-factor must be a positive number, got {}",
            args.speed_factor
        )));
    }
    for (name, v) in [
        ("--of-loss-s", args.of_loss_s),
        ("--state-rate-hz", args.state_rate_hz),
        ("--wait-arm-s", args.wait_arm_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimFaceError::Setting(format!(
                "{name} must be positive, got {v}"
            )));
        }
    }
    let mut link = Link::open(&args.mavlink)?;
    let quiet = args.quiet;
    let wall0 = Instant::now();
    let speed = args.speed_factor;
    let [lat, lon, alt] = scenario.world.origin_lat_lon_alt;
    let origin = LocalOrigin::new(LatLonAlt {
        lat_deg: lat,
        lon_deg: lon,
        alt_m: alt,
    });
    let mut sim = Simulation::new(scenario);
    let start_m = sim.truth().pos_m;
    let mut ap = Autopilot::new(args.system_id, args.of_loss_s, start_m);
    let mut decoder = Decoder::new();
    let mut out = Outbox {
        ap: Encoder::new(args.system_id, COMP_ID_AUTOPILOT),
        gme: Encoder::new(args.gme_system_id, COMP_ID_AUTOPILOT),
        buf: Vec::with_capacity(DATAGRAM_BYTES),
        frame: Vec::with_capacity(300),
        datagram: link.is_datagram(),
    };
    let dur_s = args.duration_s.unwrap_or(scenario.duration_s).max(0.0);
    let total_steps = (dur_s / PHYSICS_DT_S).round() as u64;
    let plan_every = steps_per(scenario.drone.control_rate_hz);
    let state_every = every(args.state_rate_hz);
    let scan_hz = scenario.sensor.rate_hz.max(1e-3);
    let thinning = Thinning {
        azimuth_stride: args.points_azimuth_stride.max(1),
        ring_stride: args.points_ring_stride.max(1),
        max_points: if args.points_per_second > 0.0 {
            (args.points_per_second / scan_hz).floor().max(1.0) as usize
        } else {
            0
        },
    };
    let three_d = scenario.sensor.kind == SensorKind::Lidar;
    if !quiet {
        let lattice = if three_d {
            format!(
                "; OBSTACLE_DISTANCE_3D lattice: azimuth every {} deg, elevation {} to {} every {} deg, at most {} points per scan (set fly's [obstacle_3d] to match)",
                scenario.sensor.azimuth_step_deg * thinning.azimuth_stride as f64,
                scenario.sensor.elevation_deg[0].min(scenario.sensor.elevation_deg[1]),
                scenario.sensor.elevation_deg[0].max(scenario.sensor.elevation_deg[1]),
                scenario.sensor.elevation_step_deg * thinning.ring_stride as f64,
                if thinning.max_points == 0 { "unlimited".to_string() } else { thinning.max_points.to_string() },
            )
        } else {
            String::new()
        };
        eprintln!(
            "sim: scenario `{}` as a PX4-like autopilot (system {}) on {} at {}x real time; the scenario starts when the vehicle is armed{lattice}",
            scenario.name, args.system_id, args.mavlink, speed
        );
    }

    let mut boot_step: u64 = 0;
    let mut paused = Duration::ZERO;
    let mut last_state_s = 0.0f64;
    let mut gave_up_at_stamp_s: Option<f64> = None;
    let control_period_s = 1.0 / scenario.drone.control_rate_hz.max(1e-3);
    let mut start_boot_step: Option<u64> = None;
    let mut rows: Vec<LogRow> = Vec::with_capacity((total_steps / plan_every + 2) as usize);
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut peers: Vec<(u8, u8)> = Vec::new();
    let mut last_reported_behind = 0.0f64;

    let row_of = |sim: &mut Simulation, cmd: &VelocityCommand| {
        let truth = sim.truth();
        let g = sim.gme_state();
        LogRow {
            t_s: sim.t_s(),
            pos_m: truth.pos_m,
            vel_mps: truth.vel_mps,
            yaw_rad: sim.yaw_rad(),
            cmd_vel_mps: cmd.vel_mps,
            forces: Forces::default(),
            escape_case: EscapeCase::None,
            escape_side: Side::None,
            status: Status::Following,
            gme_pos_m: g.pos_m,
            gme_vel_mps: g.vel_mps,
            gme_heading_rad: g.heading_rad,
            follow_m: follow_point(g.pos_m, g.heading_rad, scenario.follow.offset_m),
            clearance_m: sim.take_min_clearance(),
            planner_step_us: 0.0,
        }
    };

    loop {
        let boot_s = boot_step as f64 * PHYSICS_DT_S;
        let boot_ms = (boot_s * 1000.0).round() as u32;
        let boot_us = (boot_s * 1e6).round() as u64;
        let truth = sim.truth();
        let yaw = sim.yaw_rad();
        // 1. What the autopilot sends at this time.
        if start_boot_step.is_some() {
            for r in sim.poll_reports() {
                let t_ms = ((start_boot_step.unwrap_or(0) as f64 * PHYSICS_DT_S + r.t_fix_s)
                    * 1000.0)
                    .round()
                    .max(0.0);
                out.push(
                    &mut link,
                    &telemetry::follow_target(&origin, r.pos_m, t_ms as u64),
                    true,
                );
                out.push(
                    &mut link,
                    &telemetry::global_position_int(
                        &origin,
                        r.pos_m,
                        DVec3::ZERO,
                        None,
                        0.0,
                        t_ms as u32,
                    ),
                    true,
                );
            }
            if sim.scan_due() {
                if let Some(scan) = sim.scan() {
                    let q = truth.world_from_body;
                    if three_d {
                        let pts = sensors::thin_scan(&scan, q, &thinning);
                        for m in sensors::obstacle_distance_3d(&pts, scan.max_range_m, boot_ms) {
                            out.push(&mut link, &m, false);
                        }
                    } else {
                        for m in sensors::vertical_distance_sensors(
                            sim.world(),
                            truth.pos_m,
                            q,
                            scan.max_range_m,
                            boot_ms,
                        ) {
                            out.push(&mut link, &m, false);
                        }
                        out.push(
                            &mut link,
                            &sensors::obstacle_distance(&scan, q, boot_us),
                            false,
                        );
                    }
                }
            }
        }
        let local_step = start_boot_step.map_or(boot_step, |s| boot_step - s);
        if local_step % state_every == 0 {
            last_state_s = boot_s;
            out.push(&mut link, &telemetry::attitude(&truth, boot_ms), false);
            out.push(
                &mut link,
                &telemetry::local_position_ned(&truth, boot_ms),
                false,
            );
        }
        if boot_step % every(10.0) == 0 {
            out.push(
                &mut link,
                &telemetry::global_position_int(
                    &origin,
                    truth.pos_m,
                    truth.vel_mps,
                    Some(yaw),
                    start_m.z,
                    boot_ms,
                ),
                false,
            );
        }
        if boot_step % every(1.0) == 0 || ap.changed {
            ap.changed = false;
            let status = if ap.armed {
                MavState::MAV_STATE_ACTIVE
            } else {
                MavState::MAV_STATE_STANDBY
            };
            out.push(
                &mut link,
                &telemetry::heartbeat(
                    MavType::MAV_TYPE_QUADROTOR,
                    MavAutopilot::MAV_AUTOPILOT_PX4,
                    ap.base_mode(),
                    ap.mode.custom_mode(),
                    status,
                ),
                false,
            );
        }
        if boot_step % every(1.0) == 0 {
            out.push(
                &mut link,
                &telemetry::heartbeat(
                    MavType::MAV_TYPE_GROUND_ROVER,
                    MavAutopilot::MAV_AUTOPILOT_INVALID,
                    MavModeFlag::empty(),
                    0,
                    MavState::MAV_STATE_ACTIVE,
                ),
                true,
            );
            out.push(
                &mut link,
                &telemetry::extended_sys_state(ap.landed(truth.pos_m)),
                false,
            );
            out.push(&mut link, &telemetry::sys_status(), false);
        }
        if boot_step % every(0.5) == 0 {
            out.push(
                &mut link,
                &telemetry::gps_global_origin(&origin, boot_us),
                false,
            );
            out.push(
                &mut link,
                &telemetry::home_position(&origin, start_m, boot_us),
                false,
            );
        }
        out.flush(&mut link);

        // 2. What comes in until the wall time of the next step.
        let deadline =
            wall0 + paused + Duration::from_secs_f64((boot_step + 1) as f64 * PHYSICS_DT_S / speed);
        let was_armed = ap.armed;
        let wait_started = Instant::now();
        loop {
            let now = Instant::now();
            // Lockstep: in OFFBOARD, wait for the companion's setpoint of the
            // latest control tick (stamped within one control period).
            let behind_companion = args.lockstep
                && start_boot_step.is_some()
                && ap.armed
                && ap.mode == autopilot::Mode::Offboard
                && ap.setpoint.is_some_and(|sp| {
                    sp.stamp_s <= last_state_s - control_period_s + 1e-6
                        && gave_up_at_stamp_s.is_none_or(|g| sp.stamp_s > g)
                });
            if behind_companion && now.duration_since(wait_started) >= LOCKSTEP_TIMEOUT {
                // The companion does not answer: run free until its next setpoint.
                gave_up_at_stamp_s = ap.setpoint.map(|sp| sp.stamp_s);
                let e = "lockstep: no setpoint within 0.5 s (wall clock); running free until the next one".to_string();
                if !quiet {
                    eprintln!("[sim t={boot_s:.3} s] {e}");
                }
                events.push((boot_s, e));
                continue;
            }
            let timeout = if behind_companion {
                POLL_SLICE
            } else {
                deadline.saturating_duration_since(now)
            };
            let datagram = link.is_datagram();
            let bytes = link.recv(timeout).to_vec();
            if bytes.is_empty() {
                if Instant::now() >= deadline && !behind_companion {
                    break;
                }
                continue;
            }
            for f in decoder.decode(&bytes, datagram) {
                let own = f.component_id == COMP_ID_AUTOPILOT
                    && (f.system_id == args.system_id || f.system_id == args.gme_system_id);
                if own {
                    continue;
                }
                if let MavMessage::HEARTBEAT(_) = &f.msg {
                    if !peers.contains(&(f.system_id, f.component_id)) {
                        peers.push((f.system_id, f.component_id));
                        let e = format!(
                            "peer system {} component {} connected",
                            f.system_id, f.component_id
                        );
                        if !quiet {
                            eprintln!("[sim t={boot_s:.3} s] {e}");
                        }
                        events.push((boot_s, e));
                    }
                }
                handle(
                    &mut ap,
                    &f.msg,
                    (f.system_id, f.component_id),
                    boot_s,
                    &sim,
                    origin.origin().alt_m,
                    &origin,
                    start_m,
                    &mut |m| {
                        out.push(&mut link, m, false);
                    },
                );
            }
            if ap.changed {
                let status = if ap.armed {
                    MavState::MAV_STATE_ACTIVE
                } else {
                    MavState::MAV_STATE_STANDBY
                };
                out.push(
                    &mut link,
                    &telemetry::heartbeat(
                        MavType::MAV_TYPE_QUADROTOR,
                        MavAutopilot::MAV_AUTOPILOT_PX4,
                        ap.base_mode(),
                        ap.mode.custom_mode(),
                        status,
                    ),
                    false,
                );
                ap.changed = false;
            }
            out.flush(&mut link);
        }
        for e in ap.events.drain(..) {
            if !quiet {
                eprintln!("[sim t={boot_s:.3} s] {e}");
            }
            out.push(
                &mut link,
                &telemetry::statustext(MavSeverity::MAV_SEVERITY_INFO, &e),
                false,
            );
            events.push((boot_s, e));
        }
        let waited = wait_started.elapsed();
        let planned = deadline.saturating_duration_since(wait_started);
        if waited > planned + Duration::from_millis(1) && args.lockstep {
            paused += waited - planned;
        }
        out.flush(&mut link);
        if start_boot_step.is_none() {
            if ap.armed && !was_armed {
                // The scenario starts now: its t = 0 is this boot time.
                start_boot_step = Some(boot_step);
                let e = format!(
                    "scenario `{}` starts (t = 0) at boot time {boot_s:.3} s",
                    scenario.name
                );
                if !quiet {
                    eprintln!("[sim t={boot_s:.3} s] {e}");
                }
                events.push((boot_s, e));
                // Send the scenario's t = 0 (reports, scan, state) before stepping.
                continue;
            }
            if wall0.elapsed().as_secs_f64() > args.wait_arm_s {
                return Err(SimFaceError::NotArmed(args.wait_arm_s));
            }
            boot_step += 1;
            continue;
        }

        // 3. One physics step under the mode's command.
        let truth = sim.truth();
        let command = ap.velocity_command(boot_s, truth.pos_m, sim.yaw_rad());
        let k = sim.steps();
        if k % plan_every == 0 {
            rows.push(row_of(&mut sim, &command));
        }
        if k >= total_steps {
            break;
        }
        if sim.step(&command).is_some() {
            rows.push(row_of(&mut sim, &command));
            if let Some(c) = sim.collision() {
                let e = format!("collision at t = {:.2} s with {:?}", c.t_s, c.with);
                if !quiet {
                    eprintln!("[sim t={boot_s:.3} s] {e}");
                }
                out.push(
                    &mut link,
                    &telemetry::statustext(MavSeverity::MAV_SEVERITY_EMERGENCY, &e),
                    false,
                );
                out.flush(&mut link);
                events.push((boot_s, e));
            }
            break;
        }
        boot_step += 1;
        let behind = wall0.elapsed().as_secs_f64() - boot_step as f64 * PHYSICS_DT_S / speed;
        if behind > last_reported_behind + 1.0 && !quiet {
            eprintln!("[sim t={boot_s:.3} s] running {behind:.1} s behind the wall clock at {speed}x: the machine cannot keep up");
            last_reported_behind = behind;
        }
    }
    let start_boot_s = start_boot_step.unwrap_or(0) as f64 * PHYSICS_DT_S;
    Ok(SimOutcome {
        log: RunLog {
            scenario: scenario.clone(),
            planner: "mavlink".to_string(),
            rows,
            collision: sim.collision(),
            end_s: sim.t_s(),
        },
        autopilot: ap.counters,
        decode: decoder.counters(),
        events,
        start_boot_s,
        wall_s: wall0.elapsed().as_secs_f64(),
    })
}

/// Handles one message from a peer.
#[allow(clippy::too_many_arguments)]
fn handle(
    ap: &mut Autopilot,
    msg: &MavMessage,
    from: (u8, u8),
    t_s: f64,
    sim: &Simulation,
    origin_alt_m: f64,
    origin: &LocalOrigin,
    home_m: DVec3,
    send: &mut dyn FnMut(&MavMessage),
) {
    let truth = sim.truth();
    let yaw = sim.yaw_rad();
    let t_us = (t_s * 1e6).round() as u64;
    let reply_to = |request: Request, send: &mut dyn FnMut(&MavMessage)| {
        if let Request::Message(id) = request {
            match id {
                49 => send(&telemetry::gps_global_origin(origin, t_us)),
                242 => send(&telemetry::home_position(origin, home_m, t_us)),
                148 => send(&telemetry::autopilot_version()),
                245 => send(&telemetry::extended_sys_state(ap_landed(
                    truth.pos_m,
                    home_m,
                ))),
                _ => {}
            }
        }
    };
    match msg {
        MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) => {
            ap.setpoint(m, t_s);
        }
        MavMessage::COMMAND_LONG(m) if m.target_system == 0 || m.target_system == ap.system_id => {
            let p = [
                m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7,
            ];
            let (ack, request) =
                ap.command(m.command, p, from, t_s, truth.pos_m, yaw, origin_alt_m);
            send(&ack);
            reply_to(request, send);
        }
        MavMessage::COMMAND_INT(m) if m.target_system == 0 || m.target_system == ap.system_id => {
            let p = [
                m.param1, m.param2, m.param3, m.param4, m.x as f32, m.y as f32, m.z,
            ];
            let (ack, request) =
                ap.command(m.command, p, from, t_s, truth.pos_m, yaw, origin_alt_m);
            send(&ack);
            reply_to(request, send);
        }
        #[allow(deprecated)]
        MavMessage::SET_MODE(m) if m.target_system == ap.system_id => {
            ap.set_mode_message(m.custom_mode, t_s, truth.pos_m, yaw);
        }
        _ => {}
    }
}

fn ap_landed(pos_m: DVec3, home_m: DVec3) -> bool {
    pos_m.z <= home_m.z + autopilot::LANDED_HEIGHT_M
}

/// `escapefield sim SCENARIO --mavlink URL`: runs it, writes metrics.json,
/// trajectory.csv and the figures to the output folder, prints the summary.
pub fn run_sim(args: &SimArgs) -> anyhow::Result<()> {
    let scenario = escapefield_scenario::load(&args.scenario)?;
    let outcome = simulate(&scenario, args)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name).join("mavlink"));
    let metrics = escapefield_eval::write_run_outputs(&outcome.log, &dir)?;
    println!("{}", escapefield_eval::summary_text(&outcome.log, &metrics));
    let c = &outcome.autopilot;
    let d = &outcome.decode;
    println!(
        "mavlink  {} setpoints taken, {} refused; {} commands ({} refused); {} offboard losses; {} frames in, {} malformed, {} unknown; {:.1} s wall for {:.1} s simulated",
        c.setpoints, c.setpoints_rejected, c.commands, c.commands_refused, c.offboard_losses,
        d.frames, d.malformed(), d.unknown_id, outcome.wall_s, outcome.log.end_s
    );
    println!("written to {}", dir.display());
    Ok(())
}
