//! How `fly` takes control, step by step, as PX4 and ArduPilot require:
//! setpoints streamed first, then OFFBOARD (PX4) or GUIDED (ArduPilot) asked
//! for; arming and takeoff only with `--arm-and-takeoff`.

use crate::modes::Firmware;

/// Where the bridge is in taking control.
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// No autopilot HEARTBEAT yet.
    WaitAutopilot,
    /// Autopilot found; waiting for what engaging needs (state, local
    /// origin, and without `--arm-and-takeoff` an armed vehicle in the air).
    WaitReady,
    /// Streaming hold setpoints since this time (autopilot clock, s) before
    /// asking for the mode.
    Streaming {
        /// Start of the stream, s.
        since_s: f64,
    },
    /// Asked for OFFBOARD or GUIDED; waiting for the HEARTBEAT to show it.
    RequestMode {
        /// Requests sent.
        attempts: u32,
        /// Time of the last request, s.
        last_s: f64,
    },
    /// In the follow mode; arming (only with `--arm-and-takeoff`).
    Arming {
        /// Requests sent.
        attempts: u32,
        /// Time of the last request, s.
        last_s: f64,
    },
    /// ArduPilot with `--arm-and-takeoff`: NAV_TAKEOFF sent, climbing to the minimum altitude.
    TakingOff {
        /// Requests sent.
        attempts: u32,
        /// Time of the last request, s.
        last_s: f64,
    },
    /// Following: the planner flies.
    Engaged,
    /// Stopped sending setpoints, for this reason.
    Stopped(StopReason),
}

/// Why the bridge stopped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StopReason {
    /// The autopilot left the commanded mode (a pilot took over, or an autopilot failsafe).
    ModeLeft {
        /// The mode it is in now.
        now: String,
    },
    /// The vehicle was disarmed.
    Disarmed,
    /// No HEARTBEAT for the link-loss time.
    LinkLost,
    /// A request was not granted after the configured attempts.
    Refused {
        /// What was asked.
        what: String,
    },
    /// No autopilot answered within `--wait-s`.
    NoAutopilot,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::ModeLeft { now } => write!(
                f,
                "the autopilot left the commanded mode, now {now} (pilot takeover or autopilot failsafe): stopped sending setpoints"
            ),
            StopReason::Disarmed => write!(f, "the vehicle was disarmed: stopped sending setpoints"),
            StopReason::LinkLost => write!(
                f,
                "link lost (no autopilot HEARTBEAT): stopped; the autopilot's offboard-loss failsafe takes over"
            ),
            StopReason::Refused { what } => write!(f, "the autopilot did not grant {what}: gave up"),
            StopReason::NoAutopilot => write!(f, "no autopilot HEARTBEAT arrived: gave up"),
        }
    }
}

impl StopReason {
    /// Whether this end is a failure to fly at all (rather than a normal end of a flight).
    pub fn is_failure(&self) -> bool {
        matches!(self, StopReason::Refused { .. } | StopReason::NoAutopilot)
    }
}

/// The vehicle as the autopilot's messages describe it, for the engage logic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleStatus {
    /// Firmware.
    pub firmware: Firmware,
    /// Armed (HEARTBEAT base_mode).
    pub armed: bool,
    /// HEARTBEAT custom_mode.
    pub custom_mode: u32,
    /// EXTENDED_SYS_STATE says in the air (`None`: not known).
    pub in_air: Option<bool>,
    /// Height above home, m (`None`: not known).
    pub height_m: Option<f64>,
    /// Altitude in the local frame, m.
    pub z_m: Option<f64>,
}

impl VehicleStatus {
    /// Whether the vehicle is in the air: EXTENDED_SYS_STATE if known, else
    /// at least `min_height_m` above home.
    pub fn airborne(&self, min_height_m: f64) -> bool {
        match self.in_air {
            Some(a) => a,
            None => self.height_m.is_some_and(|h| h >= min_height_m),
        }
    }
}

/// What the engage logic wants sent now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Nothing.
    None,
    /// Ask for the follow mode (OFFBOARD or GUIDED).
    RequestMode,
    /// Arm.
    Arm,
    /// ArduPilot: take off to the minimum altitude.
    Takeoff,
}
