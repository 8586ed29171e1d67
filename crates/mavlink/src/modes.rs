//! Flight modes of PX4 and ArduPilot Copter as HEARTBEAT's `custom_mode`
//! carries them, and the ids the bridge uses.

/// PX4 main mode MANUAL.
pub const PX4_MAIN_MANUAL: u8 = 1;
/// PX4 main mode ALTCTL.
pub const PX4_MAIN_ALTCTL: u8 = 2;
/// PX4 main mode POSCTL.
pub const PX4_MAIN_POSCTL: u8 = 3;
/// PX4 main mode AUTO (sub modes below).
pub const PX4_MAIN_AUTO: u8 = 4;
/// PX4 main mode OFFBOARD.
pub const PX4_MAIN_OFFBOARD: u8 = 6;
/// PX4 AUTO sub mode TAKEOFF.
pub const PX4_AUTO_TAKEOFF: u8 = 2;
/// PX4 AUTO sub mode LOITER (Hold).
pub const PX4_AUTO_LOITER: u8 = 3;
/// PX4 AUTO sub mode RTL.
pub const PX4_AUTO_RTL: u8 = 5;
/// PX4 AUTO sub mode LAND.
pub const PX4_AUTO_LAND: u8 = 6;

/// ArduPilot Copter mode GUIDED.
pub const ARDU_GUIDED: u32 = 4;
/// ArduPilot Copter mode LOITER.
pub const ARDU_LOITER: u32 = 5;
/// ArduPilot Copter mode BRAKE.
pub const ARDU_BRAKE: u32 = 17;

/// MAVLink component id of an onboard computer (MAV_COMP_ID_ONBOARD_COMPUTER).
pub const COMP_ID_ONBOARD_COMPUTER: u8 = 191;
/// MAVLink component id of the autopilot (MAV_COMP_ID_AUTOPILOT1).
pub const COMP_ID_AUTOPILOT: u8 = 1;

/// Which autopilot firmware a HEARTBEAT says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Firmware {
    /// PX4 (MAV_AUTOPILOT_PX4).
    Px4,
    /// ArduPilot (MAV_AUTOPILOT_ARDUPILOTMEGA).
    ArduPilot,
}

/// PX4's `custom_mode` of a main and sub mode (PX4 `px4_custom_mode`:
/// main mode in bits 16-23, sub mode in bits 24-31).
///
/// ```
/// use escapefield_mavlink::modes::{px4_custom_mode, PX4_MAIN_OFFBOARD};
/// assert_eq!(px4_custom_mode(PX4_MAIN_OFFBOARD, 0), 0x0006_0000);
/// ```
pub fn px4_custom_mode(main: u8, sub: u8) -> u32 {
    (u32::from(main) << 16) | (u32::from(sub) << 24)
}

/// The main and sub mode of a PX4 `custom_mode`.
pub fn px4_main_sub(custom_mode: u32) -> (u8, u8) {
    (
        ((custom_mode >> 16) & 0xFF) as u8,
        ((custom_mode >> 24) & 0xFF) as u8,
    )
}

/// The `custom_mode` the bridge commands for following: OFFBOARD on PX4, GUIDED on ArduPilot.
pub fn follow_mode(fw: Firmware) -> u32 {
    match fw {
        Firmware::Px4 => px4_custom_mode(PX4_MAIN_OFFBOARD, 0),
        Firmware::ArduPilot => ARDU_GUIDED,
    }
}

/// Whether a HEARTBEAT `custom_mode` is the follow mode of `fw` (for PX4 the sub mode is ignored).
pub fn is_follow_mode(fw: Firmware, custom_mode: u32) -> bool {
    match fw {
        Firmware::Px4 => px4_main_sub(custom_mode).0 == PX4_MAIN_OFFBOARD,
        Firmware::ArduPilot => custom_mode == ARDU_GUIDED,
    }
}

/// A readable name of a `custom_mode`.
pub fn mode_name(fw: Firmware, custom_mode: u32) -> String {
    match fw {
        Firmware::Px4 => {
            let (main, sub) = px4_main_sub(custom_mode);
            match (main, sub) {
                (PX4_MAIN_MANUAL, _) => "MANUAL".into(),
                (PX4_MAIN_ALTCTL, _) => "ALTCTL".into(),
                (PX4_MAIN_POSCTL, _) => "POSCTL".into(),
                (PX4_MAIN_AUTO, PX4_AUTO_TAKEOFF) => "AUTO.TAKEOFF".into(),
                (PX4_MAIN_AUTO, PX4_AUTO_LOITER) => "AUTO.LOITER (Hold)".into(),
                (PX4_MAIN_AUTO, PX4_AUTO_RTL) => "AUTO.RTL".into(),
                (PX4_MAIN_AUTO, PX4_AUTO_LAND) => "AUTO.LAND".into(),
                (PX4_MAIN_AUTO, s) => format!("AUTO.{s}"),
                (PX4_MAIN_OFFBOARD, _) => "OFFBOARD".into(),
                (m, s) => format!("PX4 mode {m}.{s}"),
            }
        }
        Firmware::ArduPilot => match custom_mode {
            0 => "STABILIZE".into(),
            2 => "ALT_HOLD".into(),
            3 => "AUTO".into(),
            ARDU_GUIDED => "GUIDED".into(),
            ARDU_LOITER => "LOITER".into(),
            6 => "RTL".into(),
            9 => "LAND".into(),
            16 => "POSHOLD".into(),
            ARDU_BRAKE => "BRAKE".into(),
            m => format!("ArduPilot mode {m}"),
        },
    }
}

/// A COMMAND_LONG of `command` with `params` (param1 to param7) to the
/// component `target_component` of system `target_system`, unconfirmed.
pub fn command_long(
    command: mavlink::dialects::ardupilotmega::MavCmd,
    params: [f32; 7],
    target_system: u8,
    target_component: u8,
) -> mavlink::dialects::ardupilotmega::MavMessage {
    mavlink::dialects::ardupilotmega::MavMessage::COMMAND_LONG(
        mavlink::dialects::ardupilotmega::COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system,
            target_component,
            confirmation: 0,
        },
    )
}
