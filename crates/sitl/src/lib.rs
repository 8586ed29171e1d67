//! `escapefield sim SCENARIO --mavlink URL`: the simulator as a PX4-like
//! autopilot on MAVLink.
//!
//! The world of the scenario ([`escapefield_sim::Simulation`]) is stepped at
//! [`PHYSICS_DT_S`](escapefield_sim::PHYSICS_DT_S) under the velocity command of the autopilot's mode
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
//!
//! [`surround`] is the other way round (`escapefield world`): a real
//! autopilot's own simulator flies the vehicle, and the scenario's world
//! (GME, obstacles, sensor, collisions) is supplied around it.

#![warn(missing_docs)]

pub mod autopilot;
mod face;
mod outbox;
pub mod sensors;
pub mod surround;
pub mod telemetry;

use escapefield_scenario::{Scenario, SensorKind};
use escapefield_sim::log::RunLog;

use autopilot::AutopilotCounters;
use escapefield_mavlink::codec::DecodeCounters;
use escapefield_mavlink::link::{Link, LinkError};
pub use escapefield_mavlink::modes::Firmware;
pub use sensors::PointsOptions;

/// How long a restarting autopilot is silent, s of wall clock (PX4 SITL
/// comes back in a few seconds; kept under `fly`'s `failsafe.link_lost_s`).
pub const REBOOT_SILENT_S: f64 = 1.0;

/// The settings of `escapefield sim SCENARIO --mavlink URL` (the binary's
/// command line fills them; see its `--help` for the defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// The MAVLink link, e.g. `udpout:127.0.0.1:14540` (where PX4 SITL sends
    /// its offboard stream), `udpin:0.0.0.0:14550`, `tcpin:127.0.0.1:5760`.
    pub mavlink: String,
    /// A second link, as PX4's ground-station instance beside its onboard
    /// one (e.g. `udpout:127.0.0.1:14550`): the same stream goes out on it,
    /// and commands are taken from it too. `escapefield world` reads the
    /// vehicle's pose from it.
    pub gcs: Option<String>,
    /// Only the vehicle, as a real autopilot's own simulator (PX4 SIH) is:
    /// the scenario's obstacles are left out, and no range data and no GME
    /// reports are sent; `escapefield world` supplies them.
    pub vehicle_only: bool,
    /// Simulated seconds per wall-clock second (1 = real time).
    pub speed_factor: f64,
    /// Offboard-loss time, s (PX4 COM_OF_LOSS_T): with no setpoint for this
    /// long OFFBOARD falls back to Hold.
    pub of_loss_s: f64,
    /// PX4's `MPC_XY_VEL_MAX`, m/s: offboard velocity setpoints are clamped
    /// at it horizontally (PX4's default 12), and it is what PARAM_REQUEST_READ answers.
    pub xy_vel_max_mps: f64,
    /// System id of the autopilot.
    pub system_id: u8,
    /// System id of the GME's tracker, which sends its GLOBAL_POSITION_INT.
    pub gme_system_id: u8,
    /// Rate of LOCAL_POSITION_NED and ATTITUDE, Hz.
    pub state_rate_hz: f64,
    /// How a 3-D lidar's scans are thinned for the link.
    pub points: PointsOptions,
    /// Give up when nothing has armed the vehicle within this long, s (wall clock).
    pub wait_arm_s: f64,
    /// Simulated duration after arming, s (default: the scenario's `duration_s`).
    pub duration_s: Option<f64>,
    /// Lockstep with the companion: in OFFBOARD, before each physics step
    /// wait (up to 0.5 s of wall clock) until the setpoint of the latest
    /// control tick has come, as if the companion took no time. The
    /// companion must stamp its setpoints with the `time_boot_ms` of the
    /// state it planned on (`fly` does). Makes runs repeatable on a loaded machine.
    pub lockstep: bool,
    /// Print only the summary.
    pub quiet: bool,
    /// The autopilot to behave as: PX4 (OFFBOARD, COM_OF_LOSS_T, the
    /// setpoint clamp, EXTENDED_SYS_STATE) or ArduCopter (GUIDED and its
    /// NAV_TAKEOFF, GUID_TIMEOUT = `of_loss_s`, no EXTENDED_SYS_STATE).
    pub firmware: Firmware,
    /// The range sensor's and the GME tracker's clocks, ahead of the
    /// autopilot's by this (negative: behind), s: their messages' time
    /// stamps are of those clocks, as a companion or tracker that powered
    /// up at another moment stamps them.
    pub sender_clock_offset_s: f64,
    /// A pilot takes off before any companion: at 1 s of boot time the
    /// vehicle arms itself in POSCTL (LOITER on ArduPilot) and climbs to
    /// this height above the start, m.
    pub pilot_takeoff_m: Option<f64>,
    /// The autopilot restarts once at this boot time, s, if it is still
    /// disarmed then (as after a reboot from the ground station before
    /// takeoff): silent for [`REBOOT_SILENT_S`] of wall clock, then a new
    /// boot, its clock from 0, its sequence numbers, mode and parameters as
    /// at power-on.
    pub reboot_at_s: Option<f64>,
    /// Home, and the start, lie this far above the local frame's origin
    /// (the EKF origin), m: LOCAL_POSITION_NED and HOME_POSITION are given
    /// from an origin (GPS_GLOBAL_ORIGIN) that much lower, as PX4's home sits
    /// a few centimetres above local z = 0 (0.17 m in SIH); the ground and
    /// every other truth stay where they are. 0: home at the origin.
    pub home_above_origin_m: f64,
    /// Parameters set before boot (`--param NAME=VALUE`), in the
    /// autopilot's own names and units (`WPNAV_ACCEL=500` is 5 m/s^2 on
    /// ArduPilot); applied after `xy_vel_max_mps`.
    pub params: Vec<(String, f32)>,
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
    /// No autopilot of this system id was heard in time (`escapefield world`).
    #[error("no autopilot of system {0} was heard within {1} s (wall clock); is it running, and is the link right?")]
    NoAutopilot(u8, f64),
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

/// Checks that each named setting is a positive number.
pub(crate) fn check_positive(settings: &[(&str, f64)]) -> Result<(), SimFaceError> {
    for (name, v) in settings {
        if !(v.is_finite() && *v > 0.0) {
            return Err(SimFaceError::Setting(format!(
                "{name} must be positive, got {v}"
            )));
        }
    }
    Ok(())
}

/// Runs `scenario` as a PX4-like (or ArduCopter-like) autopilot on the MAVLink link `args.mavlink`.
pub fn simulate(scenario: &Scenario, args: &SimOptions) -> Result<SimOutcome, SimFaceError> {
    let vehicle_only;
    let scenario = if args.vehicle_only {
        vehicle_only = Scenario {
            obstacles: Vec::new(),
            ..scenario.clone()
        };
        &vehicle_only
    } else {
        scenario
    };
    if scenario.sensor.kind == SensorKind::Oracle && !args.vehicle_only {
        return Err(SimFaceError::Oracle(scenario.name.clone()));
    }
    if !(args.speed_factor.is_finite() && args.speed_factor > 0.0) {
        return Err(SimFaceError::Setting(format!(
            "--speed-factor must be a positive number, got {}",
            args.speed_factor
        )));
    }
    args.points.check()?;
    check_positive(&[
        ("--of-loss-s", args.of_loss_s),
        ("--mpc-xy-vel-max", args.xy_vel_max_mps),
        ("--state-rate-hz", args.state_rate_hz),
        ("--wait-arm-s", args.wait_arm_s),
    ])?;
    if !args.sender_clock_offset_s.is_finite() || args.sender_clock_offset_s.abs() > 3600.0 {
        return Err(SimFaceError::Setting(format!(
            "--sender-clock-offset-s must be within an hour of the autopilot's clock, got {}",
            args.sender_clock_offset_s
        )));
    }
    if !(args.home_above_origin_m.is_finite() && args.home_above_origin_m.abs() <= 100.0) {
        return Err(SimFaceError::Setting(format!(
            "--home-above-origin-m must be within 100 m of the origin, got {}",
            args.home_above_origin_m
        )));
    }
    if let Some(t) = args.reboot_at_s {
        if !(t.is_finite() && (0.0..=3600.0).contains(&t)) {
            return Err(SimFaceError::Setting(format!(
                "--reboot-at-s must be within the first hour of boot time, got {t}"
            )));
        }
    }
    if let Some(h) = args.pilot_takeoff_m {
        if !(h.is_finite() && h > 0.0 && h <= 100.0) {
            return Err(SimFaceError::Setting(format!(
                "--pilot-takeoff-m must be above 0 and at most 100 m, got {h}"
            )));
        }
    }
    let known = match args.firmware {
        Firmware::Px4 => autopilot::PX4_DEFAULT_PARAMS.as_slice(),
        Firmware::ArduPilot => autopilot::ARDUPILOT_DEFAULT_PARAMS.as_slice(),
    };
    for (name, value) in &args.params {
        if !known.iter().any(|(n, _)| n == name) {
            let names: Vec<&str> = known.iter().map(|(n, _)| *n).collect();
            return Err(SimFaceError::Setting(format!(
                "--param {name}: not a parameter of the simulated autopilot; it has {}",
                names.join(", ")
            )));
        }
        if !(value.is_finite() && *value >= 0.0) {
            return Err(SimFaceError::Setting(format!(
                "--param {name}={value}: the value must be a finite number, 0 or more"
            )));
        }
    }
    let mut links = vec![Link::open(&args.mavlink)?];
    if let Some(gcs) = &args.gcs {
        links.push(Link::open(gcs)?);
    }
    let face = face::Face::new(scenario, args, links);
    if !args.quiet {
        eprintln!(
            "sim: scenario `{}` as a {} autopilot (system {}) on {} at {}x real time; the scenario starts when the vehicle is armed{}",
            scenario.name,
            match args.firmware {
                Firmware::Px4 => "PX4-like",
                Firmware::ArduPilot => "ArduCopter-like",
            },
            args.system_id,
            args.mavlink,
            args.speed_factor,
            if args.vehicle_only {
                "; only the vehicle: no obstacles, no range data, no GME reports".to_string()
            } else {
                face.describe()
            }
        );
    }
    face.run()
}
