//! The loop of `sim --mavlink`: per physics step, what the autopilot sends,
//! what comes in until the wall time of the next step (or, in lockstep, the
//! companion's setpoint), then the step under the mode's velocity command.

use std::time::{Duration, Instant};

use escapefield_mavlink::frames::enu_to_ned;
use escapefield_onboard::perception::LidarScan;
use escapefield_scenario::{Scenario, SensorKind};
use escapefield_sim::log::{LogRow, RunLog};
use escapefield_sim::{steps_per, Simulation, PHYSICS_DT_S};
use glam::DVec3;
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavFrame, MavMessage, MavModeFlag, MavSeverity, MavState, MavType,
    POSITION_TARGET_LOCAL_NED_DATA, TIMESYNC_DATA,
};

use super::autopilot::{Autopilot, Mode, Request};
use super::outbox::Outbox;
use super::sensors::{self, Thinning};
use super::telemetry;
use super::{SimFaceError, SimOptions, SimOutcome};
use escapefield_mavlink::codec::{DecodeCounters, Decoder, Encoder, Frame, Msg};
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::link::Link;
use escapefield_mavlink::modes::{Firmware, COMP_ID_AUTOPILOT};

/// Lockstep waits at most this long (wall clock) for a setpoint, then runs on.
const LOCKSTEP_TIMEOUT: Duration = Duration::from_millis(500);
/// Lockstep polls the link in slices of this length.
const POLL_SLICE: Duration = Duration::from_micros(500);
/// With `--pilot-takeoff-m`: the boot time at which the pilot arms, s.
const PILOT_TAKEOFF_AT_S: f64 = 1.0;

/// The simulated autopilot with its world, link and log.
pub(super) struct Face<'a> {
    scenario: &'a Scenario,
    args: &'a SimOptions,
    /// The links: the companion's first, then `--gcs`'s (each with its decoder).
    links: Vec<Link>,
    decoders: Vec<Decoder>,
    out: Outbox,
    sim: Simulation,
    ap: Autopilot,
    origin: LocalOrigin,
    start_m: DVec3,
    thinning: Thinning,
    three_d: bool,
    wall0: Instant,
    /// Wall time spent waiting in lockstep (the schedule moves by it).
    paused: Duration,
    boot_step: u64,
    /// Boot step of the first arming: the scenario's t = 0.
    start_step: Option<u64>,
    total_steps: u64,
    plan_every: u64,
    state_every: u64,
    /// Physics steps between lidar scans while waiting to be armed.
    scan_every_before_start: u64,
    control_period_s: f64,
    last_state_s: f64,
    gave_up_at_stamp_s: Option<f64>,
    rows: Vec<LogRow>,
    events: Vec<(f64, String)>,
    peers: Vec<(u8, u8)>,
    last_reported_behind_s: f64,
    /// `--reboot-at-s` has been done.
    rebooted: bool,
}

impl<'a> Face<'a> {
    /// The autopilot of `scenario` on the (open) `link`, landed and disarmed at boot time 0.
    pub(super) fn new(scenario: &'a Scenario, args: &'a SimOptions, links: Vec<Link>) -> Face<'a> {
        let [lat, lon, alt] = scenario.world.origin_lat_lon_alt;
        let sim = Simulation::new(scenario);
        let start_m = sim.truth().pos_m;
        let scan_hz = scenario.sensor.rate_hz.max(1e-3);
        let dur_s = args.duration_s.unwrap_or(scenario.duration_s).max(0.0);
        let plan_every = steps_per(scenario.drone.control_rate_hz);
        let total_steps = (dur_s / PHYSICS_DT_S).round() as u64;
        Face {
            scenario,
            args,
            out: Outbox::new(
                Encoder::new(args.system_id, COMP_ID_AUTOPILOT),
                Encoder::new(args.gme_system_id, COMP_ID_AUTOPILOT),
                links.iter().all(Link::is_datagram),
            ),
            decoders: links.iter().map(|_| Decoder::new()).collect(),
            links,
            ap: power_on(args, start_m),
            sim,
            origin: LocalOrigin::new(LatLonAlt {
                lat_deg: lat,
                lon_deg: lon,
                alt_m: alt,
            }),
            start_m,
            thinning: args.points.thinning(scan_hz),
            three_d: scenario.sensor.kind == SensorKind::Lidar,
            wall0: Instant::now(),
            paused: Duration::ZERO,
            boot_step: 0,
            start_step: None,
            total_steps,
            plan_every,
            state_every: steps_per(args.state_rate_hz),
            scan_every_before_start: steps_per(scenario.sensor.rate_hz),
            control_period_s: 1.0 / scenario.drone.control_rate_hz.max(1e-3),
            last_state_s: 0.0,
            gave_up_at_stamp_s: None,
            rows: Vec::with_capacity((total_steps / plan_every + 2) as usize),
            events: Vec::new(),
            peers: Vec::new(),
            last_reported_behind_s: 0.0,
            rebooted: false,
        }
    }

    /// The autopilot restarts (before the scenario's start): silent for
    /// [`crate::REBOOT_SILENT_S`] of wall clock, what arrives meanwhile
    /// lost; then a new boot at time 0 with fresh sequence numbers, the
    /// power-on mode and parameters, and the vehicle where it stands.
    fn reboot(&mut self) {
        self.event(format!(
            "rebooting (--reboot-at-s): silent for {} s of wall clock",
            crate::REBOOT_SILENT_S
        ));
        let until = Instant::now() + Duration::from_secs_f64(crate::REBOOT_SILENT_S);
        while Instant::now() < until {
            for (link, decoder) in self.links.iter_mut().zip(&mut self.decoders) {
                let datagram = link.is_datagram();
                let bytes = link.recv(POLL_SLICE);
                if !bytes.is_empty() {
                    // Heard by nobody: the autopilot is off.
                    let _ = decoder.decode(bytes, datagram);
                }
            }
        }
        let datagram = self.links.iter().all(Link::is_datagram);
        self.out = Outbox::new(
            Encoder::new(self.args.system_id, COMP_ID_AUTOPILOT),
            Encoder::new(self.args.gme_system_id, COMP_ID_AUTOPILOT),
            datagram,
        );
        self.ap = power_on(self.args, self.start_m);
        self.boot_step = 0;
        self.wall0 = Instant::now();
        self.paused = Duration::ZERO;
        self.last_state_s = 0.0;
        self.gave_up_at_stamp_s = None;
        self.last_reported_behind_s = 0.0;
        self.rebooted = true;
        self.event("booted again: boot time 0".to_string());
    }

    /// What the 3-D lidar's points are thinned to, for the start-up line.
    pub(super) fn describe(&self) -> String {
        let s = &self.scenario.sensor;
        if !self.three_d {
            return String::new();
        }
        let t = &self.thinning;
        format!(
            "; OBSTACLE_DISTANCE_3D lattice: azimuth every {} deg, elevation {} to {} every {} deg, at most {} points per scan (set fly's [obstacle_3d] to match)",
            s.azimuth_step_deg * t.azimuth_stride as f64,
            s.elevation_deg[0].min(s.elevation_deg[1]),
            s.elevation_deg[0].max(s.elevation_deg[1]),
            s.elevation_step_deg * t.ring_stride as f64,
            if t.max_points == 0 {
                "unlimited".to_string()
            } else {
                t.max_points.to_string()
            },
        )
    }

    /// What the decoders of every link saw, added up.
    fn decode_counters(&self) -> DecodeCounters {
        let mut sum = DecodeCounters::default();
        for d in &self.decoders {
            let c = d.counters();
            sum.frames += c.frames;
            sum.bad_crc += c.bad_crc;
            sum.truncated += c.truncated;
            sum.unknown_id += c.unknown_id;
            sum.bad_payload += c.bad_payload;
            sum.skipped_bytes += c.skipped_bytes;
        }
        sum
    }

    fn boot_s(&self) -> f64 {
        self.boot_step as f64 * PHYSICS_DT_S
    }

    fn event(&mut self, text: String) {
        let t = self.boot_s();
        if !self.args.quiet {
            eprintln!("[sim t={t:.3} s] {text}");
        }
        self.events.push((t, text));
    }

    fn push(&mut self, msg: &Msg) {
        self.out.push(&mut self.links, msg, false);
    }

    fn push_gme(&mut self, msg: &Msg) {
        self.out.push(&mut self.links, msg, true);
    }

    fn heartbeat(&mut self) {
        let status = if self.ap.armed {
            MavState::MAV_STATE_ACTIVE
        } else {
            MavState::MAV_STATE_STANDBY
        };
        let autopilot = match self.args.firmware {
            Firmware::Px4 => MavAutopilot::MAV_AUTOPILOT_PX4,
            Firmware::ArduPilot => MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        };
        let hb = telemetry::heartbeat(
            MavType::MAV_TYPE_QUADROTOR,
            autopilot,
            self.ap.base_mode(),
            self.ap.custom_mode(),
            status,
        );
        self.push(&hb);
        self.ap.changed = false;
    }

    /// Runs until the scenario's end or its first collision.
    pub(super) fn run(mut self) -> Result<SimOutcome, SimFaceError> {
        loop {
            self.emit();
            let was_armed = self.ap.armed;
            self.receive();
            if let Some(h) = self.args.pilot_takeoff_m {
                if self.start_step.is_none()
                    && !self.ap.armed
                    && self.boot_s() >= PILOT_TAKEOFF_AT_S
                {
                    let truth = self.sim.truth();
                    self.ap
                        .pilot_takeoff(self.boot_s(), truth.pos_m, self.sim.yaw_rad(), h);
                }
            }
            if self.start_step.is_none() {
                if self.ap.armed && !was_armed {
                    // The scenario starts now: its t = 0 is this boot time.
                    self.start_step = Some(self.boot_step);
                    let e = format!(
                        "scenario `{}` starts (t = 0) at boot time {:.3} s",
                        self.scenario.name,
                        self.boot_s()
                    );
                    self.event(e);
                    if let Some(t) = self.args.reboot_at_s.filter(|_| !self.rebooted) {
                        self.event(format!(
                            "--reboot-at-s {t}: not done, armed before it (an armed autopilot refuses to reboot)"
                        ));
                    }
                    // Send the scenario's t = 0 (reports, scan, state) before stepping.
                    continue;
                }
                if self.wall0.elapsed().as_secs_f64() > self.args.wait_arm_s {
                    return Err(SimFaceError::NotArmed(self.args.wait_arm_s));
                }
                if !self.rebooted
                    && !self.ap.armed
                    && self.args.reboot_at_s.is_some_and(|t| self.boot_s() >= t)
                {
                    self.reboot();
                    continue;
                }
                self.boot_step += 1;
                continue;
            }
            if !self.step() {
                break;
            }
        }
        let start_boot_s = self.start_step.unwrap_or(0) as f64 * PHYSICS_DT_S;
        let decode = self.decode_counters();
        Ok(SimOutcome {
            log: RunLog {
                scenario: self.scenario.clone(),
                planner: "mavlink".to_string(),
                rows: self.rows,
                collision: self.sim.collision(),
                divergence: self.sim.divergence(),
                end_s: self.sim.t_s(),
                recording: None,
            },
            autopilot: self.ap.counters,
            decode,
            events: self.events,
            start_boot_s,
            wall_s: self.wall0.elapsed().as_secs_f64(),
        })
    }

    /// Everything the autopilot (and the GME's tracker) sends at this step.
    fn emit(&mut self) {
        let boot_s = self.boot_s();
        let boot_ms = (boot_s * 1000.0).round() as u32;
        let boot_us = (boot_s * 1e6).round() as u64;
        let truth = self.sim.truth();
        let yaw = self.sim.yaw_rad();
        if self.args.vehicle_only {
            // Only the vehicle: its world is someone else's (`escapefield world`).
        } else if let Some(start) = self.start_step {
            self.emit_world(start, boot_ms, boot_us);
        } else if self.boot_step.is_multiple_of(self.scan_every_before_start) {
            // A real autopilot forwards its range sensor from boot, before
            // it is armed: the lidar from the start pose, its noise stream
            // left for the scenario.
            if let Some(scan) = self.sim.preview_scan() {
                self.emit_scan(&scan, boot_ms, boot_us);
            }
        }
        let local_step = self
            .start_step
            .map_or(self.boot_step, |s| self.boot_step - s);
        if local_step.is_multiple_of(self.state_every) {
            self.last_state_s = boot_s;
            self.push(&telemetry::attitude(&truth, boot_ms));
            self.push(&telemetry::local_position_ned(
                &truth,
                self.local_from_truth_m(),
                boot_ms,
            ));
        }
        let b = self.boot_step;
        if b.is_multiple_of(steps_per(10.0)) {
            let o = self.origin;
            let g = telemetry::global_position_int(
                &o,
                truth.pos_m,
                truth.vel_mps,
                Some(yaw),
                self.start_m.z,
                boot_ms,
            );
            self.push(&g);
        }
        if b.is_multiple_of(steps_per(1.0)) || self.ap.changed {
            self.heartbeat();
        }
        if b.is_multiple_of(steps_per(1.0)) && !self.args.vehicle_only {
            self.push_gme(&telemetry::heartbeat(
                MavType::MAV_TYPE_GROUND_ROVER,
                MavAutopilot::MAV_AUTOPILOT_INVALID,
                MavModeFlag::empty(),
                0,
                MavState::MAV_STATE_ACTIVE,
            ));
            if self.args.firmware == Firmware::Px4 {
                // ArduPilot does not stream EXTENDED_SYS_STATE.
                let landed = self.ap.landed(truth.pos_m);
                self.push(&telemetry::extended_sys_state(landed));
            }
            self.push(&telemetry::sys_status());
        }
        if b.is_multiple_of(steps_per(0.5)) {
            self.push(&self.origin_message(boot_us));
            self.push(&self.home_message(boot_us));
        }
        self.out.flush(&mut self.links);
    }

    /// What is added to a true position to give it in the local frame, m:
    /// the local origin lies `home_above_origin_m` below the true one.
    fn local_from_truth_m(&self) -> DVec3 {
        DVec3::new(0.0, 0.0, self.args.home_above_origin_m)
    }

    /// GPS_GLOBAL_ORIGIN: the local frame's origin, `home_above_origin_m`
    /// below the scenario's.
    fn origin_message(&self, time_usec: u64) -> MavMessage {
        let below = self.origin.to_geodetic(-self.local_from_truth_m());
        telemetry::gps_global_origin(&LocalOrigin::new(below), time_usec)
    }

    /// HOME_POSITION: the start, geodetic as it is, local from the local origin.
    fn home_message(&self, time_usec: u64) -> MavMessage {
        telemetry::home_position(
            &self.origin,
            self.start_m,
            self.local_from_truth_m(),
            time_usec,
        )
    }

    /// The GME's reports that arrived and the lidar scan if one is due, once the scenario runs.
    fn emit_world(&mut self, start_step: u64, boot_ms: u32, boot_us: u64) {
        let o = self.origin;
        let offset_s = self.args.sender_clock_offset_s;
        for r in self.sim.poll_reports() {
            let t_ms = ((start_step as f64 * PHYSICS_DT_S + r.t_fix_s + offset_s) * 1000.0)
                .round()
                .max(0.0);
            self.push_gme(&telemetry::follow_target(&o, r.pos_m, t_ms as u64));
            self.push_gme(&telemetry::global_position_int(
                &o,
                r.pos_m,
                DVec3::ZERO,
                None,
                0.0,
                t_ms as u32,
            ));
        }
        if !self.sim.scan_due() {
            return;
        }
        if let Some(scan) = self.sim.scan() {
            self.emit_scan(&scan, boot_ms, boot_us);
        }
    }

    /// One lidar scan as the autopilot forwards it: OBSTACLE_DISTANCE_3D
    /// points (3-D), or OBSTACLE_DISTANCE and the up/down DISTANCE_SENSORs (2-D).
    fn emit_scan(&mut self, scan: &LidarScan, boot_ms: u32, boot_us: u64) {
        // The range sensor's own clock (`--sender-clock-offset-s` from the autopilot's).
        let offset_s = self.args.sender_clock_offset_s;
        let boot_ms = (f64::from(boot_ms) + offset_s * 1000.0).round().max(0.0) as u32;
        let boot_us = (boot_us as f64 + offset_s * 1e6).round().max(0.0) as u64;
        let msgs = sensors::scan_messages(
            scan,
            &self.sim,
            self.three_d,
            &self.thinning,
            boot_ms,
            boot_us,
        );
        for m in &msgs {
            self.push(m);
        }
    }

    /// Whether lockstep holds the clock for the companion's setpoint now.
    fn behind_companion(&self) -> bool {
        self.args.lockstep
            && self.start_step.is_some()
            && self.ap.armed
            && self.ap.mode == Mode::Offboard
            && self.ap.setpoint.is_some_and(|sp| {
                sp.stamp_s <= self.last_state_s - self.control_period_s + 1e-6
                    && self.gave_up_at_stamp_s.is_none_or(|g| sp.stamp_s > g)
            })
    }

    /// Takes in what comes until the wall time of the next step (in
    /// lockstep, also until the companion has answered the latest tick).
    fn receive(&mut self) {
        let deadline = self.wall0
            + self.paused
            + Duration::from_secs_f64(
                (self.boot_step + 1) as f64 * PHYSICS_DT_S / self.args.speed_factor,
            );
        let wait_started = Instant::now();
        loop {
            let now = Instant::now();
            let mut waiting = self.behind_companion();
            if waiting && now.duration_since(wait_started) >= LOCKSTEP_TIMEOUT {
                // The companion does not answer: run free until its next setpoint.
                self.gave_up_at_stamp_s = self.ap.setpoint.map(|sp| sp.stamp_s);
                self.event(
                    "lockstep: no setpoint within 0.5 s (wall clock); running free until the next one"
                        .to_string(),
                );
                waiting = false;
            }
            let timeout = if waiting {
                POLL_SLICE
            } else {
                deadline.saturating_duration_since(now)
            };
            let mut frames = Vec::new();
            for (i, (link, decoder)) in self.links.iter_mut().zip(&mut self.decoders).enumerate() {
                // The companion's link waits; the others are only polled.
                let datagram = link.is_datagram();
                let bytes = link.recv(if i == 0 { timeout } else { Duration::ZERO });
                if !bytes.is_empty() {
                    frames.extend(decoder.decode(bytes, datagram));
                }
            }
            if frames.is_empty() {
                if Instant::now() >= deadline && !waiting {
                    break;
                }
                continue;
            }
            for f in &frames {
                self.handle(f);
            }
            if self.ap.changed {
                self.heartbeat();
            }
            self.out.flush(&mut self.links);
        }
        let drained: Vec<String> = self.ap.events.drain(..).collect();
        for e in drained {
            self.push(&telemetry::statustext(MavSeverity::MAV_SEVERITY_INFO, &e));
            self.event(e);
        }
        self.out.flush(&mut self.links);
        let waited = wait_started.elapsed();
        let planned = deadline.saturating_duration_since(wait_started);
        if self.args.lockstep && waited > planned + Duration::from_millis(1) {
            self.paused += waited - planned;
        }
    }

    /// Handles one message from a peer.
    fn handle(&mut self, f: &Frame) {
        let own = f.component_id == COMP_ID_AUTOPILOT
            && (f.system_id == self.args.system_id || f.system_id == self.args.gme_system_id);
        if own {
            return;
        }
        let from = (f.system_id, f.component_id);
        if matches!(f.msg, MavMessage::HEARTBEAT(_)) && !self.peers.contains(&from) {
            self.peers.push(from);
            self.event(format!(
                "peer system {} component {} connected",
                from.0, from.1
            ));
        }
        let t_s = self.boot_s();
        let truth = self.sim.truth();
        let yaw = self.sim.yaw_rad();
        let origin_alt_m = self.origin.origin().alt_m;
        let ours = |target: u8| target == 0 || target == self.args.system_id;
        let (ack, request) = match &f.msg {
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) => {
                if self.ap.setpoint(m, t_s) {
                    // PX4's feedback: the setpoint as it took it (clamped).
                    if let Some(v) = self.ap.setpoint.and_then(|sp| sp.vel_mps) {
                        let ned = enu_to_ned(v);
                        self.push(&MavMessage::POSITION_TARGET_LOCAL_NED(
                            POSITION_TARGET_LOCAL_NED_DATA {
                                time_boot_ms: (t_s * 1000.0).round() as u32,
                                vx: ned[0] as f32,
                                vy: ned[1] as f32,
                                vz: ned[2] as f32,
                                type_mask: m.type_mask,
                                coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
                                ..POSITION_TARGET_LOCAL_NED_DATA::default()
                            },
                        ));
                    }
                }
                return;
            }
            MavMessage::TIMESYNC(ts) if ts.tc1 == 0 && ours(ts.target_system) => {
                // As PX4 and ArduPilot answer: our clock (boot time, ns)
                // beside the requester's, mirrored.
                self.push(&MavMessage::TIMESYNC(TIMESYNC_DATA {
                    tc1: ((t_s * 1e9).round() as i64).max(1),
                    ts1: ts.ts1,
                    target_system: f.system_id,
                    target_component: f.component_id,
                }));
                return;
            }
            MavMessage::PARAM_REQUEST_READ(r) if ours(r.target_system) => {
                let name = r
                    .param_id
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string();
                if let Some(v) = self.ap.param_value(&name) {
                    self.push(&v);
                }
                return;
            }
            MavMessage::COMMAND_LONG(m) if ours(m.target_system) => {
                let p = [
                    m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7,
                ];
                self.ap
                    .command(m.command, p, from, t_s, truth.pos_m, yaw, origin_alt_m)
            }
            MavMessage::COMMAND_INT(m) if ours(m.target_system) => {
                let p = [
                    m.param1, m.param2, m.param3, m.param4, m.x as f32, m.y as f32, m.z,
                ];
                self.ap
                    .command(m.command, p, from, t_s, truth.pos_m, yaw, origin_alt_m)
            }
            #[allow(deprecated)]
            MavMessage::SET_MODE(m) if m.target_system == self.args.system_id => {
                self.ap
                    .set_mode_message(m.custom_mode, t_s, truth.pos_m, yaw);
                return;
            }
            _ => return,
        };
        self.push(&ack);
        if let Request::Message(id) = request {
            let t_us = (t_s * 1e6).round() as u64;
            match id {
                49 => self.push(&self.origin_message(t_us)),
                242 => self.push(&self.home_message(t_us)),
                148 => self.push(&telemetry::autopilot_version()),
                245 if self.args.firmware == Firmware::Px4 => {
                    let landed = self.ap.landed(truth.pos_m);
                    self.push(&telemetry::extended_sys_state(landed));
                }
                _ => {}
            }
        }
    }

    /// One physics step under the mode's command; false at the end of the
    /// scenario or at its first collision.
    fn step(&mut self) -> bool {
        let truth = self.sim.truth();
        let command = self
            .ap
            .velocity_command(self.boot_s(), truth.pos_m, self.sim.yaw_rad());
        let k = self.sim.steps();
        if k.is_multiple_of(self.plan_every) {
            let r = self.sim.log_row(command.vel_mps);
            self.rows.push(r);
        }
        if k >= self.total_steps {
            return false;
        }
        if self.sim.step(&command).is_some() {
            let r = self.sim.log_row(command.vel_mps);
            self.rows.push(r);
            if let Some(c) = self.sim.collision() {
                let e = format!("collision at t = {:.2} s with {:?}", c.t_s, c.with);
                self.push(&telemetry::statustext(
                    MavSeverity::MAV_SEVERITY_EMERGENCY,
                    &e,
                ));
                self.out.flush(&mut self.links);
                self.event(e);
            }
            return false;
        }
        if let Some(d) = self.sim.divergence() {
            self.event(format!(
                "the simulation diverged at t = {:.3} s: non-finite {}",
                d.t_s,
                d.quantity.name()
            ));
            return false;
        }
        self.boot_step += 1;
        let behind = self.wall0.elapsed().as_secs_f64()
            - self.paused.as_secs_f64()
            - self.boot_s() / self.args.speed_factor;
        if behind > self.last_reported_behind_s + 1.0 && !self.args.quiet {
            let speed = self.args.speed_factor;
            self.event(format!(
                "running {behind:.1} s behind the wall clock at {speed}x: the machine cannot keep up"
            ));
            self.last_reported_behind_s = behind;
        }
        true
    }
}

/// The autopilot as it powers on: disarmed, landed at `start_m`, its
/// parameters the firmware's defaults with the command line's.
fn power_on(args: &SimOptions, start_m: DVec3) -> Autopilot {
    let mut ap = Autopilot::on(args.firmware, args.system_id, args.of_loss_s, start_m);
    // The horizontal speed limit: PX4's in m/s, ArduCopter's in cm/s.
    let (name, scale) = match args.firmware {
        Firmware::Px4 => ("MPC_XY_VEL_MAX", 1.0),
        Firmware::ArduPilot => ("WPNAV_SPEED", 100.0),
    };
    if let Some(p) = ap.params.iter_mut().find(|(n, _)| *n == name) {
        p.1 = (args.xy_vel_max_mps * scale) as f32;
    }
    for (name, value) in &args.params {
        if let Some(p) = ap.params.iter_mut().find(|(n, _)| n == name) {
            p.1 = *value;
        }
    }
    ap
}
