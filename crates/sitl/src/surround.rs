//! `escapefield world SCENARIO --mavlink URL`: our world around their
//! vehicle. A real autopilot's own simulator (PX4 SIH, ArduPilot SITL)
//! flies the vehicle; this supplies the rest of the scenario around it.
//!
//! It reads the vehicle's pose from the autopilot (HEARTBEAT for the armed
//! state, HOME_POSITION and GPS_GLOBAL_ORIGIN for the frame,
//! LOCAL_POSITION_NED and ATTITUDE for the pose, asked for at
//! `state_rate_hz`), puts the scenario's start on home, and from the first
//! arming (the scenario's t = 0) moves the GME and the obstacles on the
//! autopilot's clock: between two poses the vehicle is interpolated at the
//! physics step, each step is checked for collision, the scenario's sensor
//! is cast from the pose and sent as the autopilot would forward it
//! (OBSTACLE_DISTANCE and the up/down DISTANCE_SENSORs for a 2-D lidar,
//! OBSTACLE_DISTANCE_3D for a 3-D one, from the vehicle's system id), and
//! the GME's reports go out as FOLLOW_TARGET and GLOBAL_POSITION_INT from
//! the GME's system id. Range data and reports go to `companion` (the
//! companion's port) or, without it, to the autopilot, which forwards them
//! (PX4 with `MAV_x_FORWARD` on). The log is the one `escapefield run`
//! writes, with the setpoint the autopilot reports taking
//! (POSITION_TARGET_LOCAL_NED) as the command and empty force columns.

use std::time::{Duration, Instant};

use escapefield_mavlink::codec::{DecodeCounters, Decoder, Encoder, Frame};
use escapefield_mavlink::frames::{ned_to_enu, world_from_body};
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::link::Link;
use escapefield_scenario::{Scenario, SensorKind};
use escapefield_sim::log::{LogRow, RunLog};
use escapefield_sim::{steps_per, Simulation, PHYSICS_DT_S};
use escapefield_vehicle::RigidBodyState;
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavState, MavType,
};

use super::outbox::Outbox;
use super::sensors::{self, PointsOptions, Thinning};
use super::telemetry;
use super::{check_positive, SimFaceError};
use escapefield_mavlink::modes::{command_long, COMP_ID_AUTOPILOT};

/// Component id of the simulated range sensor (MAV_COMP_ID_PERIPHERAL): it
/// is a peripheral of the vehicle, so its messages carry the vehicle's system id.
pub const COMP_ID_RANGE_SENSOR: u8 = 158;
/// Frame and origin requests are repeated this often until answered, s (wall clock).
const REQUEST_EVERY: Duration = Duration::from_secs(2);
/// The link is polled in slices of this length.
const POLL_SLICE: Duration = Duration::from_millis(2);

/// The settings of `escapefield world SCENARIO --mavlink URL`.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldOptions {
    /// The autopilot's link, on which its telemetry arrives (e.g.
    /// `udpin:0.0.0.0:14550`, PX4 SITL's ground-station stream).
    pub mavlink: String,
    /// Where the range data and the GME's reports go: the companion's port
    /// (e.g. `udpout:127.0.0.1:14540`, where `fly --connect udpin:0.0.0.0:14540`
    /// listens). `None`: to the autopilot's link, for it to forward.
    pub companion: Option<String>,
    /// The vehicle's (the autopilot's) system id.
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    pub gme_system_id: u8,
    /// Rate asked of the autopilot for LOCAL_POSITION_NED and ATTITUDE, Hz.
    pub state_rate_hz: f64,
    /// How a 3-D lidar's scans are thinned for the link.
    pub points: PointsOptions,
    /// Give up when the vehicle is not armed within this long, s (wall clock).
    pub wait_arm_s: f64,
    /// After the start, end the run (cut short, a failure) when no vehicle
    /// state has come for this long, s (wall clock).
    pub state_timeout_s: f64,
    /// Simulated duration after arming, s (default: the scenario's `duration_s`).
    pub duration_s: Option<f64>,
    /// Print only the summary.
    pub quiet: bool,
}

/// What a world flown around an autopilot's vehicle did.
#[derive(Debug, Clone)]
pub struct WorldOutcome {
    /// The log, as `escapefield run` writes it (no forces, no planner status).
    pub log: RunLog,
    /// What the decoder of the autopilot's link saw.
    pub decode: DecodeCounters,
    /// Vehicle states (LOCAL_POSITION_NED) taken.
    pub states: u64,
    /// Events (start, collision, gaps), with the scenario's times, s.
    pub events: Vec<(f64, String)>,
    /// Autopilot boot time at which the scenario started (the first arming), s.
    pub start_boot_s: f64,
    /// Why the run ended before the scenario's end without a collision (the
    /// vehicle's state stopped): the run failed; `None` when it was flown out.
    pub cut_short: Option<String>,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
}

/// A vehicle pose in the scenario's frame at an autopilot boot time.
#[derive(Debug, Clone, Copy)]
struct Pose {
    boot_s: f64,
    state: RigidBodyState,
    yaw_rad: f64,
}

/// The vehicle's pose between `a` and `b` at `boot_s` (linear, attitude slerped).
fn between(a: &Pose, b: &Pose, boot_s: f64) -> Pose {
    let span = b.boot_s - a.boot_s;
    let f = if span > 0.0 {
        ((boot_s - a.boot_s) / span).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let q = a
        .state
        .world_from_body
        .slerp(b.state.world_from_body, f)
        .normalize();
    Pose {
        boot_s,
        state: RigidBodyState {
            pos_m: a.state.pos_m.lerp(b.state.pos_m, f),
            vel_mps: a.state.vel_mps.lerp(b.state.vel_mps, f),
            accel_mps2: b.state.accel_mps2,
            world_from_body: q,
            omega_body_radps: b.state.omega_body_radps,
        },
        yaw_rad: yaw_of(q),
    }
}

/// The heading of body x on the ground, rad (ENU, counter-clockwise from east).
fn yaw_of(q: DQuat) -> f64 {
    let x = q * DVec3::X;
    x.y.atan2(x.x)
}

/// Checks the settings that have no meaning outside a range.
fn check(scenario: &Scenario, args: &WorldOptions) -> Result<(), SimFaceError> {
    if scenario.sensor.kind == SensorKind::Oracle {
        return Err(SimFaceError::Oracle(scenario.name.clone()));
    }
    args.points.check()?;
    check_positive(&[
        ("--state-rate-hz", args.state_rate_hz),
        ("--wait-arm-s", args.wait_arm_s),
        ("--state-timeout-s", args.state_timeout_s),
    ])?;
    if let Some(d) = args.duration_s {
        if !(d.is_finite() && d > 0.0 && d <= 3600.0) {
            return Err(SimFaceError::Setting(format!(
                "--duration-s must be above 0 and at most an hour, got {d}"
            )));
        }
    }
    Ok(())
}

/// Flies `scenario`'s world around the vehicle of the autopilot on `args.mavlink`.
pub fn surround(scenario: &Scenario, args: &WorldOptions) -> Result<WorldOutcome, SimFaceError> {
    check(scenario, args)?;
    let autopilot = Link::open(&args.mavlink)?;
    let companion = match &args.companion {
        Some(url) => Some(Link::open(url)?),
        None => None,
    };
    if !args.quiet {
        eprintln!(
            "world: scenario `{}` around the vehicle of system {} on {}; range data and GME reports to {}; the scenario starts when the vehicle is armed",
            scenario.name,
            args.system_id,
            args.mavlink,
            args.companion.as_deref().unwrap_or("the autopilot (to forward)"),
        );
    }
    Around::new(scenario, args, autopilot, companion).run()
}

/// The frame of the autopilot: its local origin and where home lies in it.
#[derive(Debug, Clone, Copy)]
struct Frame0 {
    origin: Option<LocalOrigin>,
    origin_from_gps: bool,
    home_local_m: Option<DVec3>,
}

/// The world around the autopilot's vehicle, with its links and log.
struct Around<'a> {
    scenario: &'a Scenario,
    args: &'a WorldOptions,
    autopilot: Link,
    companion: Option<Link>,
    decoder: Decoder,
    /// Range data (as the vehicle's peripheral) and the GME's reports.
    out: Outbox,
    /// Our requests to the autopilot.
    requests: Outbox,
    sim: Simulation,
    start_m: DVec3,
    thinning: Thinning,
    three_d: bool,
    frame: Frame0,
    heard: bool,
    armed: bool,
    attitude: Option<DQuat>,
    last_pose: Option<Pose>,
    start_boot_s: Option<f64>,
    last_preview_boot_s: f64,
    last_state_wall: Instant,
    last_heartbeat_wall: Option<Instant>,
    last_request_wall: Option<Instant>,
    cmd_vel_mps: DVec3,
    total_steps: u64,
    plan_every: u64,
    scan_every_s: f64,
    states: u64,
    rows: Vec<LogRow>,
    events: Vec<(f64, String)>,
    wall0: Instant,
}

impl<'a> Around<'a> {
    fn new(
        scenario: &'a Scenario,
        args: &'a WorldOptions,
        autopilot: Link,
        companion: Option<Link>,
    ) -> Around<'a> {
        let sim = Simulation::new(scenario);
        let start_m = sim.truth().pos_m;
        let scan_hz = scenario.sensor.rate_hz.max(1e-3);
        let dur_s = args.duration_s.unwrap_or(scenario.duration_s).max(0.0);
        let plan_every = steps_per(scenario.drone.control_rate_hz);
        let total_steps = (dur_s / PHYSICS_DT_S).round() as u64;
        let datagram = companion.as_ref().unwrap_or(&autopilot).is_datagram();
        Around {
            scenario,
            args,
            out: Outbox::new(
                Encoder::new(args.system_id, COMP_ID_RANGE_SENSOR),
                Encoder::new(args.gme_system_id, COMP_ID_AUTOPILOT),
                datagram,
            ),
            requests: Outbox::new(
                Encoder::new(args.system_id, COMP_ID_RANGE_SENSOR),
                Encoder::new(args.gme_system_id, COMP_ID_AUTOPILOT),
                autopilot.is_datagram(),
            ),
            autopilot,
            companion,
            decoder: Decoder::new(),
            sim,
            start_m,
            thinning: args.points.thinning(scan_hz),
            three_d: scenario.sensor.kind == SensorKind::Lidar,
            frame: Frame0 {
                origin: None,
                origin_from_gps: false,
                home_local_m: None,
            },
            heard: false,
            armed: false,
            attitude: None,
            last_pose: None,
            start_boot_s: None,
            last_preview_boot_s: f64::NEG_INFINITY,
            last_state_wall: Instant::now(),
            last_heartbeat_wall: None,
            last_request_wall: None,
            cmd_vel_mps: DVec3::ZERO,
            total_steps,
            plan_every,
            scan_every_s: 1.0 / scan_hz,
            states: 0,
            rows: Vec::with_capacity((total_steps / plan_every + 2) as usize),
            events: Vec::new(),
            wall0: Instant::now(),
        }
    }

    fn event(&mut self, text: String) {
        let t = self.sim.t_s();
        if !self.args.quiet {
            eprintln!("[world t={t:.3} s] {text}");
        }
        self.events.push((t, text));
    }

    /// Sends range data or a report (from the GME's tracker if `from_gme`).
    fn send(&mut self, msg: &MavMessage, from_gme: bool) {
        let link = self.companion.as_mut().unwrap_or(&mut self.autopilot);
        self.out.push(std::slice::from_mut(link), msg, from_gme);
    }

    fn flush(&mut self) {
        let link = self.companion.as_mut().unwrap_or(&mut self.autopilot);
        self.out.flush(std::slice::from_mut(link));
    }

    /// Sends a command to the autopilot.
    fn command(&mut self, command: MavCmd, params: [f32; 7]) {
        let msg = command_long(command, params, self.args.system_id, COMP_ID_AUTOPILOT);
        self.requests
            .push(std::slice::from_mut(&mut self.autopilot), &msg, false);
    }

    /// Our heartbeat (1 Hz) and, until the frame is known, the requests for it.
    fn housekeeping(&mut self) {
        let now = Instant::now();
        if self
            .last_heartbeat_wall
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
        {
            self.last_heartbeat_wall = Some(now);
            let hb = telemetry::heartbeat(
                MavType::MAV_TYPE_ONBOARD_CONTROLLER,
                MavAutopilot::MAV_AUTOPILOT_INVALID,
                MavModeFlag::empty(),
                0,
                MavState::MAV_STATE_ACTIVE,
            );
            self.requests
                .push(std::slice::from_mut(&mut self.autopilot), &hb, false);
            if self.heard {
                let gme_hb = telemetry::heartbeat(
                    MavType::MAV_TYPE_GROUND_ROVER,
                    MavAutopilot::MAV_AUTOPILOT_INVALID,
                    MavModeFlag::empty(),
                    0,
                    MavState::MAV_STATE_ACTIVE,
                );
                self.send(&gme_hb, true);
            }
        }
        let frame_known = self.frame.origin.is_some() && self.frame.home_local_m.is_some();
        if self.heard
            && !frame_known
            && self
                .last_request_wall
                .is_none_or(|t| now.duration_since(t) >= REQUEST_EVERY)
        {
            self.last_request_wall = Some(now);
            for id in [49.0f32, 242.0] {
                self.command(
                    MavCmd::MAV_CMD_REQUEST_MESSAGE,
                    [id, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                );
            }
        }
        self.requests
            .flush(std::slice::from_mut(&mut self.autopilot));
        self.flush();
    }

    /// Runs until the scenario's end, its first collision, or the loss of the vehicle's state.
    fn run(mut self) -> Result<WorldOutcome, SimFaceError> {
        let mut cut_short = None;
        loop {
            self.housekeeping();
            let datagram = self.autopilot.is_datagram();
            let bytes = self.autopilot.recv(POLL_SLICE).to_vec();
            for f in self.decoder.decode(&bytes, datagram) {
                self.handle(&f);
            }
            self.flush();
            if self.sim.stopped() || self.sim.steps() >= self.total_steps {
                break;
            }
            let waited_s = self.last_state_wall.elapsed().as_secs_f64();
            match self.start_boot_s {
                None => {
                    if self.wall0.elapsed().as_secs_f64() > self.args.wait_arm_s {
                        return Err(if self.heard {
                            SimFaceError::NotArmed(self.args.wait_arm_s)
                        } else {
                            SimFaceError::NoAutopilot(self.args.system_id, self.args.wait_arm_s)
                        });
                    }
                }
                Some(_) if waited_s > self.args.state_timeout_s => {
                    let why = format!(
                        "no vehicle state (LOCAL_POSITION_NED) for {:.1} s (wall clock) at t = {:.2} s: the scenario was not flown to its end",
                        waited_s,
                        self.sim.t_s()
                    );
                    self.event(why.clone());
                    cut_short = Some(why);
                    break;
                }
                Some(_) => {}
            }
        }
        let decode = self.decoder.counters();
        Ok(WorldOutcome {
            log: RunLog {
                scenario: self.scenario.clone(),
                planner: "world".to_string(),
                rows: self.rows,
                collision: self.sim.collision(),
                divergence: self.sim.divergence(),
                end_s: self.sim.t_s(),
                recording: None,
            },
            decode,
            states: self.states,
            events: self.events,
            start_boot_s: self.start_boot_s.unwrap_or(0.0),
            cut_short,
            wall_s: self.wall0.elapsed().as_secs_f64(),
        })
    }

    /// Handles one message of the autopilot's link.
    fn handle(&mut self, f: &Frame) {
        if f.system_id != self.args.system_id {
            return;
        }
        let from_autopilot = f.component_id == COMP_ID_AUTOPILOT;
        match &f.msg {
            MavMessage::HEARTBEAT(hb)
                if from_autopilot && hb.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID =>
            {
                if !self.heard {
                    self.heard = true;
                    self.event(format!(
                        "autopilot system {} heard ({:?}); asking for its pose at {} Hz",
                        f.system_id, hb.autopilot, self.args.state_rate_hz
                    ));
                    let us = (1e6 / self.args.state_rate_hz) as f32;
                    for id in [32.0f32, 30.0] {
                        self.command(
                            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                            [id, us, 0.0, 0.0, 0.0, 0.0, 0.0],
                        );
                    }
                }
                self.armed = hb
                    .base_mode
                    .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) => {
                let g = LatLonAlt::from_int(o.latitude, o.longitude, o.altitude);
                if g.is_valid() {
                    self.frame.origin = Some(LocalOrigin::new(g));
                    self.frame.origin_from_gps = true;
                }
            }
            MavMessage::HOME_POSITION(h) => {
                let home_m = ned_to_enu([f64::from(h.x), f64::from(h.y), f64::from(h.z)]);
                let g = LatLonAlt::from_int(h.latitude, h.longitude, h.altitude);
                if !(home_m.is_finite() && g.is_valid()) {
                    return;
                }
                if self.start_boot_s.is_some() {
                    // The scenario is placed on home once, at its start.
                    return;
                }
                if self.frame.home_local_m.is_none() {
                    self.event(format!(
                        "home at local ({:.2}, {:.2}, {:.2}) m ENU: the scenario's start ({:.1}, {:.1}, {:.1}) m is put there",
                        home_m.x, home_m.y, home_m.z, self.start_m.x, self.start_m.y, self.start_m.z
                    ));
                }
                self.frame.home_local_m = Some(home_m);
                if !self.frame.origin_from_gps {
                    let at_home = LocalOrigin::new(g);
                    self.frame.origin = Some(LocalOrigin::new(at_home.to_geodetic(-home_m)));
                }
            }
            MavMessage::ATTITUDE(a) if from_autopilot => {
                let (r, p, y) = (f64::from(a.roll), f64::from(a.pitch), f64::from(a.yaw));
                if r.is_finite() && p.is_finite() && y.is_finite() {
                    self.attitude = Some(world_from_body(r, p, y));
                }
            }
            MavMessage::POSITION_TARGET_LOCAL_NED(t) if from_autopilot => {
                let v = ned_to_enu([f64::from(t.vx), f64::from(t.vy), f64::from(t.vz)]);
                if v.is_finite() {
                    self.cmd_vel_mps = v;
                }
            }
            MavMessage::LOCAL_POSITION_NED(lp) if from_autopilot => self.state(lp),
            _ => {}
        }
    }

    /// A LOCAL_POSITION_NED: the pose in the scenario's frame; before the
    /// start a scan from it now and then, after it the world moved on to it.
    fn state(&mut self, lp: &mavlink::dialects::ardupilotmega::LOCAL_POSITION_NED_DATA) {
        let (Some(home_m), Some(q)) = (self.frame.home_local_m, self.attitude) else {
            return;
        };
        if self.frame.origin.is_none() {
            return;
        }
        let pos_local_m = ned_to_enu([f64::from(lp.x), f64::from(lp.y), f64::from(lp.z)]);
        let vel_mps = ned_to_enu([f64::from(lp.vx), f64::from(lp.vy), f64::from(lp.vz)]);
        if !(pos_local_m.is_finite() && vel_mps.is_finite()) {
            return;
        }
        let boot_s = f64::from(lp.time_boot_ms) * 1e-3;
        let pose = Pose {
            boot_s,
            state: RigidBodyState {
                pos_m: pos_local_m - home_m + self.start_m,
                vel_mps,
                accel_mps2: DVec3::ZERO,
                world_from_body: q,
                omega_body_radps: DVec3::ZERO,
            },
            yaw_rad: yaw_of(q),
        };
        self.states += 1;
        self.last_state_wall = Instant::now();
        let Some(start_boot_s) = self.start_boot_s else {
            if self.armed {
                self.start_boot_s = Some(boot_s);
                self.last_pose = Some(pose);
                let e = format!(
                    "scenario `{}` starts (t = 0) at the autopilot's boot time {boot_s:.3} s",
                    self.scenario.name
                );
                self.event(e);
                self.row();
                self.emit_world(boot_s);
            } else if boot_s - self.last_preview_boot_s >= self.scan_every_s {
                // The range sensor works before arming: a scan from the start.
                self.last_preview_boot_s = boot_s;
                if let Some(scan) = self.sim.preview_scan() {
                    self.emit_scan(&scan, boot_s);
                }
            }
            return;
        };
        let Some(prev) = self.last_pose else { return };
        if boot_s <= prev.boot_s {
            return; // a repeat or one out of order
        }
        if boot_s - prev.boot_s > 1.0 {
            let e = format!(
                "no vehicle state for {:.2} s of the autopilot's clock: the pose is interpolated across the gap",
                boot_s - prev.boot_s
            );
            self.event(e);
        }
        while self.sim.steps() < self.total_steps && !self.sim.stopped() {
            let next_boot_s = start_boot_s + (self.sim.steps() + 1) as f64 * PHYSICS_DT_S;
            if next_boot_s > boot_s + 1e-9 {
                break;
            }
            let p = between(&prev, &pose, next_boot_s);
            if let Some(c) = self.sim.step_external(p.state, p.yaw_rad) {
                let e = format!(
                    "collision at t = {:.2} s with {:?}: the scenario ends here (the autopilot's vehicle flies on)",
                    c.t_s, c.with
                );
                self.row();
                self.event(e);
                break;
            }
            if self.sim.steps().is_multiple_of(self.plan_every) {
                self.row();
            }
            self.emit_world(next_boot_s);
        }
        self.last_pose = Some(pose);
    }

    /// The GME's reports that arrived and the scan if one is due, stamped
    /// on the autopilot's clock (`boot_s`).
    fn emit_world(&mut self, boot_s: f64) {
        let (Some(origin), Some(home_m), Some(start_boot_s)) = (
            self.frame.origin,
            self.frame.home_local_m,
            self.start_boot_s,
        ) else {
            return;
        };
        for r in self.sim.poll_reports() {
            let t_ms = ((start_boot_s + r.t_fix_s) * 1000.0).round().max(0.0);
            let local_m = r.pos_m - self.start_m + home_m;
            self.send(
                &telemetry::follow_target(&origin, local_m, t_ms as u64),
                true,
            );
            self.send(
                &telemetry::global_position_int(
                    &origin,
                    local_m,
                    DVec3::ZERO,
                    None,
                    home_m.z,
                    t_ms as u32,
                ),
                true,
            );
        }
        if self.sim.scan_due() {
            if let Some(scan) = self.sim.scan() {
                self.emit_scan(&scan, boot_s);
            }
        }
    }

    /// One scan as the autopilot forwards it, stamped at `boot_s` of its clock.
    fn emit_scan(&mut self, scan: &escapefield_onboard::perception::LidarScan, boot_s: f64) {
        let boot_ms = (boot_s * 1000.0).round().max(0.0) as u32;
        let boot_us = (boot_s * 1e6).round().max(0.0) as u64;
        let msgs = sensors::scan_messages(
            scan,
            &self.sim,
            self.three_d,
            &self.thinning,
            boot_ms,
            boot_us,
        );
        for m in &msgs {
            self.send(m, false);
        }
    }

    /// The log row of now, with the setpoint the autopilot reports.
    fn row(&mut self) {
        let row = self.sim.log_row(self.cmd_vel_mps);
        self.rows.push(row);
    }
}
