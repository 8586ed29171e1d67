//! A scripted autopilot for the tests: it speaks MAVLink on a loopback UDP
//! socket to a `fly` listening on `udpin`, runs its own clock (possibly
//! faster than the wall clock), flies a first-order point mass under the
//! offboard velocity setpoints, answers mode, arming and takeoff commands as
//! PX4 (or ArduPilot) would, and records everything `fly` sends.

#![allow(dead_code)]

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use escapefield_mavlink::codec::{Decoder, Encoder, Frame};
use escapefield_mavlink::frames::{enu_to_ned, yaw_enu_to_ned};
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::modes::{
    px4_custom_mode, Firmware, ARDU_GUIDED, PX4_MAIN_OFFBOARD, PX4_MAIN_POSCTL,
};
use glam::DVec3;
use mavlink::dialects::ardupilotmega::*;

/// The local origin the mock reports (PX4 SITL's default home).
pub const ORIGIN: LatLonAlt = LatLonAlt {
    lat_deg: 47.397742,
    lon_deg: 8.545594,
    alt_m: 488.0,
};

/// A message `fly` sent, with the mock's clock when it arrived.
#[derive(Debug, Clone)]
pub struct Received {
    /// Autopilot clock at arrival, ms.
    pub t_ms: u32,
    /// Wall clock at arrival.
    pub wall: Instant,
    /// The frame.
    pub frame: Frame,
}

/// The scripted autopilot.
pub struct Mock {
    sock: UdpSocket,
    peer: SocketAddr,
    enc: Encoder,
    gme_enc: Encoder,
    dec: Decoder,
    /// Which firmware it pretends to be.
    pub firmware: Firmware,
    /// Its clock, ms since boot.
    pub t_ms: u32,
    /// Armed.
    pub armed: bool,
    /// HEARTBEAT custom_mode.
    pub custom_mode: u32,
    /// Position, m (ENU).
    pub pos_m: DVec3,
    /// Velocity, m/s (ENU).
    pub vel_mps: DVec3,
    /// Yaw, rad (ENU).
    pub yaw_rad: f64,
    /// The local origin.
    pub origin: LocalOrigin,
    /// Everything `fly` sent.
    pub received: Vec<Received>,
    /// The latest velocity setpoint (ENU), with its arrival time, ms.
    pub setpoint: Option<(u32, DVec3)>,
    /// ArduPilot takeoff target altitude, m.
    pub takeoff_z_m: Option<f64>,
    /// Answer mode requests (false: refuse them).
    pub grant_modes: bool,
    /// The parameters it answers PARAM_REQUEST_READ with (name, value in
    /// the autopilot's units): PX4's or ArduPilot's defaults.
    pub params: Vec<(String, f32)>,
    last_heartbeat_ms: Option<u32>,
}

impl Mock {
    /// A mock autopilot (system 1, component 1) talking to `fly` at `127.0.0.1:fly_port`.
    pub fn new(fly_port: u16, firmware: Firmware) -> Mock {
        let sock = UdpSocket::bind("127.0.0.1:0").expect("bind mock");
        sock.set_nonblocking(true).expect("nonblocking");
        Mock {
            sock,
            peer: SocketAddr::from(([127, 0, 0, 1], fly_port)),
            enc: Encoder::new(1, 1),
            gme_enc: Encoder::new(2, 1),
            dec: Decoder::new(),
            firmware,
            t_ms: 1000,
            armed: false,
            custom_mode: match firmware {
                Firmware::Px4 => px4_custom_mode(PX4_MAIN_POSCTL, 0),
                Firmware::ArduPilot => 5, // LOITER
            },
            pos_m: DVec3::ZERO,
            vel_mps: DVec3::ZERO,
            yaw_rad: 0.0,
            origin: LocalOrigin::new(ORIGIN),
            received: Vec::new(),
            setpoint: None,
            takeoff_z_m: None,
            grant_modes: true,
            // Limits no lower than fly's defaults (25 m/s, 3 and 1.5 m/s up
            // and down, 5 m/s^2): the tests set lower ones where they mean to.
            params: match firmware {
                Firmware::Px4 => vec![
                    ("MPC_XY_VEL_MAX".into(), 25.0),
                    ("MPC_Z_VEL_MAX_UP".into(), 3.0),
                    ("MPC_Z_VEL_MAX_DN".into(), 1.5),
                    ("MPC_ACC_HOR".into(), 5.0),
                    ("MPC_TILTMAX_AIR".into(), 45.0),
                ],
                Firmware::ArduPilot => vec![
                    ("WPNAV_SPEED".into(), 2500.0),
                    ("WPNAV_SPEED_UP".into(), 300.0),
                    ("WPNAV_SPEED_DN".into(), 150.0),
                    ("WPNAV_ACCEL".into(), 500.0),
                    ("ANGLE_MAX".into(), 4500.0),
                ],
            },
            last_heartbeat_ms: None,
        }
    }

    /// Autopilot clock, s.
    pub fn t_s(&self) -> f64 {
        f64::from(self.t_ms) * 1e-3
    }

    /// Sends a message as the autopilot.
    pub fn send(&mut self, msg: &MavMessage) {
        let b = self.enc.encode(msg);
        let _ = self.sock.send_to(&b, self.peer);
    }

    /// Sends a message as the GME's tracker (system 2).
    pub fn send_as_gme(&mut self, msg: &MavMessage) {
        let b = self.gme_enc.encode(msg);
        let _ = self.sock.send_to(&b, self.peer);
    }

    /// Sends raw bytes as one datagram.
    pub fn send_raw(&mut self, bytes: &[u8]) {
        let _ = self.sock.send_to(bytes, self.peer);
    }

    /// Whether the vehicle is in the follow mode.
    pub fn in_follow_mode(&self) -> bool {
        escapefield_mavlink::modes::is_follow_mode(self.firmware, self.custom_mode)
    }

    /// A HEARTBEAT now.
    pub fn heartbeat(&mut self) {
        let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        if self.armed {
            base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
        }
        let msg = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: self.custom_mode,
            mavtype: MavType::MAV_TYPE_QUADROTOR,
            autopilot: match self.firmware {
                Firmware::Px4 => MavAutopilot::MAV_AUTOPILOT_PX4,
                Firmware::ArduPilot => MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            },
            base_mode: base,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        });
        self.send(&msg);
        self.last_heartbeat_ms = Some(self.t_ms);
    }

    /// GPS_GLOBAL_ORIGIN.
    pub fn send_origin(&mut self) {
        let (latitude, longitude) = ORIGIN.lat_lon_e7();
        self.send(&MavMessage::GPS_GLOBAL_ORIGIN(GPS_GLOBAL_ORIGIN_DATA {
            latitude,
            longitude,
            altitude: ORIGIN.alt_mm(),
            time_usec: u64::from(self.t_ms) * 1000,
        }));
    }

    /// ATTITUDE and LOCAL_POSITION_NED of the current state.
    pub fn send_state(&mut self) {
        let p = enu_to_ned(self.pos_m);
        let v = enu_to_ned(self.vel_mps);
        self.send(&MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: self.t_ms,
            roll: 0.0,
            pitch: 0.0,
            yaw: yaw_enu_to_ned(self.yaw_rad) as f32,
            rollspeed: 0.0,
            pitchspeed: 0.0,
            yawspeed: 0.0,
        }));
        self.send(&MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms: self.t_ms,
            x: p[0] as f32,
            y: p[1] as f32,
            z: p[2] as f32,
            vx: v[0] as f32,
            vy: v[1] as f32,
            vz: v[2] as f32,
        }));
    }

    /// A FOLLOW_TARGET of the GME at `pos_m` (ENU), fixed now.
    pub fn send_gme(&mut self, pos_m: DVec3) {
        let g = self.origin.to_geodetic(pos_m);
        let (lat, lon) = g.lat_lon_e7();
        self.send_as_gme(&MavMessage::FOLLOW_TARGET(FOLLOW_TARGET_DATA {
            timestamp: u64::from(self.t_ms),
            custom_state: 0,
            lat,
            lon,
            alt: g.alt_m as f32,
            vel: [0.0; 3],
            acc: [0.0; 3],
            attitude_q: [0.0; 4],
            rates: [0.0; 3],
            position_cov: [0.0; 3],
            est_capabilities: 1,
        }));
    }

    /// An OBSTACLE_DISTANCE (body FRD, 72 sectors of 5 deg) seeing nothing within 40 m.
    pub fn send_empty_ring(&mut self) {
        self.send(&MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
            time_usec: u64::from(self.t_ms) * 1000,
            distances: [4001; 72],
            min_distance: 10,
            max_distance: 4000,
            sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
            increment: 5,
            increment_f: 5.0,
            angle_offset: 0.0,
            frame: MavFrame::MAV_FRAME_BODY_FRD,
        }));
    }

    fn ack(&mut self, command: MavCmd, result: MavResult) {
        self.send(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command,
            result,
            progress: 0,
            result_param2: 0,
            target_system: 1,
            target_component: 191,
        }));
    }

    /// Takes in what `fly` sent and answers commands.
    pub fn poll(&mut self) {
        let mut buf = [0u8; 65536];
        while let Ok((n, _)) = self.sock.recv_from(&mut buf) {
            let frames = self.dec.decode(&buf[..n], true);
            for f in frames {
                self.react(&f);
                self.received.push(Received {
                    t_ms: self.t_ms,
                    wall: Instant::now(),
                    frame: f,
                });
            }
        }
    }

    fn react(&mut self, f: &Frame) {
        match &f.msg {
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) => {
                let v = escapefield_mavlink::frames::ned_to_enu([
                    f64::from(m.vx),
                    f64::from(m.vy),
                    f64::from(m.vz),
                ]);
                self.setpoint = Some((self.t_ms, v));
            }
            MavMessage::PARAM_REQUEST_READ(r) => {
                let name = r
                    .param_id
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string();
                if let Some(&(_, v)) = self.params.iter().find(|(n, _)| *n == name) {
                    self.send(&MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
                        param_value: v,
                        param_count: self.params.len() as u16,
                        param_index: 0,
                        param_id: name.as_str().into(),
                        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
                    }));
                }
            }
            MavMessage::COMMAND_LONG(c) => match c.command {
                MavCmd::MAV_CMD_DO_SET_MODE => {
                    if self.grant_modes {
                        self.custom_mode = match self.firmware {
                            Firmware::Px4 => px4_custom_mode(c.param2 as u8, c.param3 as u8),
                            Firmware::ArduPilot => c.param2 as u32,
                        };
                        self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED);
                        self.heartbeat();
                    } else {
                        self.ack(c.command, MavResult::MAV_RESULT_DENIED);
                    }
                }
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                    self.armed = c.param1 > 0.5;
                    self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED);
                    self.heartbeat();
                }
                MavCmd::MAV_CMD_NAV_TAKEOFF => {
                    self.takeoff_z_m = Some(f64::from(c.param7));
                    self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED);
                }
                MavCmd::MAV_CMD_REQUEST_MESSAGE => {
                    if c.param1 as u32 == 49 {
                        self.send_origin();
                    }
                    self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED);
                }
                _ => self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED),
            },
            _ => {}
        }
    }

    /// The velocity the vehicle is commanded now (ENU): the offboard setpoint
    /// in the follow mode (hold if it is older than 0.5 s), an ArduPilot
    /// takeoff climb, else zero.
    fn commanded(&self) -> DVec3 {
        if !self.armed {
            return DVec3::ZERO;
        }
        if let Some(z) = self.takeoff_z_m {
            if self.pos_m.z < z - 0.2 {
                return DVec3::new(0.0, 0.0, 2.5);
            }
        }
        match self.setpoint {
            Some((t, v)) if self.in_follow_mode() && self.t_ms.saturating_sub(t) <= 500 => v,
            _ => DVec3::ZERO,
        }
    }

    /// One step of `dt_ms` of the mock's clock: in, physics, state out (and
    /// a HEARTBEAT every second); then waits so that its clock runs at
    /// `speed` times the wall clock.
    pub fn step(&mut self, dt_ms: u32, speed: f64) {
        let wall0 = Instant::now();
        self.poll();
        let dt = f64::from(dt_ms) * 1e-3;
        // First-order velocity response (time constant 0.3 s).
        let cmd = self.commanded();
        self.vel_mps += (cmd - self.vel_mps) * (dt / 0.3).min(1.0);
        self.pos_m += self.vel_mps * dt;
        if self.pos_m.z < 0.0 {
            self.pos_m.z = 0.0;
            self.vel_mps.z = self.vel_mps.z.max(0.0);
        }
        self.finish_step(wall0, dt_ms, speed);
    }

    /// One step of `dt_ms` along a recorded flight: the vehicle is at
    /// `pos_m` with `vel_mps` (ENU) at the end of it, whatever was commanded.
    pub fn step_scripted(&mut self, dt_ms: u32, speed: f64, pos_m: DVec3, vel_mps: DVec3) {
        let wall0 = Instant::now();
        self.poll();
        self.pos_m = pos_m;
        self.vel_mps = vel_mps;
        self.finish_step(wall0, dt_ms, speed);
    }

    /// An OBSTACLE_DISTANCE (body FRD, 72 sectors of 5 deg from the nose,
    /// clockwise; 10 cm to 40 m) with these distances, cm.
    pub fn send_ring_cm(&mut self, distances: [u16; 72]) {
        self.send(&MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
            time_usec: u64::from(self.t_ms) * 1000,
            distances,
            min_distance: 10,
            max_distance: 4000,
            sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
            increment: 5,
            increment_f: 5.0,
            angle_offset: 0.0,
            frame: MavFrame::MAV_FRAME_BODY_FRD,
        }));
    }

    fn finish_step(&mut self, wall0: Instant, dt_ms: u32, speed: f64) {
        let dt = f64::from(dt_ms) * 1e-3;
        self.t_ms += dt_ms;
        if self
            .last_heartbeat_ms
            .is_none_or(|t| self.t_ms.saturating_sub(t) >= 1000)
        {
            self.heartbeat();
            self.send_origin();
        }
        self.send_state();
        let wall_dt = Duration::from_secs_f64(dt / speed);
        if let Some(rest) = wall_dt.checked_sub(wall0.elapsed()) {
            std::thread::sleep(rest);
        }
    }

    /// The SET_POSITION_TARGET_LOCAL_NED messages received, with their arrival time, ms.
    pub fn setpoints(&self) -> Vec<(u32, SET_POSITION_TARGET_LOCAL_NED_DATA)> {
        self.received
            .iter()
            .filter_map(|r| match &r.frame.msg {
                MavMessage::SET_POSITION_TARGET_LOCAL_NED(m) => Some((r.t_ms, m.clone())),
                _ => None,
            })
            .collect()
    }

    /// The COMMAND_LONGs received, with their arrival time, ms.
    pub fn commands(&self) -> Vec<(u32, COMMAND_LONG_DATA)> {
        self.received
            .iter()
            .filter_map(|r| match &r.frame.msg {
                MavMessage::COMMAND_LONG(m) => Some((r.t_ms, m.clone())),
                _ => None,
            })
            .collect()
    }

    /// Leaves the follow mode as a pilot taking over would (POSCTL or LOITER) and says so.
    pub fn take_over(&mut self) {
        self.custom_mode = match self.firmware {
            Firmware::Px4 => px4_custom_mode(PX4_MAIN_POSCTL, 0),
            Firmware::ArduPilot => 5,
        };
        self.heartbeat();
    }
}

/// PX4's OFFBOARD custom mode.
pub fn px4_offboard() -> u32 {
    px4_custom_mode(PX4_MAIN_OFFBOARD, 0)
}

/// ArduPilot's GUIDED custom mode.
pub fn ardu_guided() -> u32 {
    ARDU_GUIDED
}
