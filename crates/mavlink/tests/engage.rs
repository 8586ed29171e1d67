//! How `fly` engages, against a scripted autopilot on loopback UDP: setpoints
//! streamed for at least a second before OFFBOARD (PX4) or GUIDED
//! (ArduPilot) is asked for; arming and takeoff only with --arm-and-takeoff.

mod common;

use std::time::Duration;

use escapefield_mavlink::fly::engage::StopReason;
use escapefield_mavlink::modes::Firmware;
use glam::DVec3;
use mavlink::dialects::ardupilotmega::*;

use common::mock::Mock;
use common::{event, free_udp_port, join_fly, start_fly};

const SPEED: f64 = 5.0;
const DT_MS: u32 = 10;

fn fly_for(m: &mut Mock, secs: f64) {
    let steps = (secs * 1000.0 / f64::from(DT_MS)).round() as u32;
    for _ in 0..steps {
        if m.t_ms.is_multiple_of(300) {
            let p = DVec3::new(30.0 + 5.0 * m.t_s(), 0.0, 0.0);
            m.send_gme(p);
        }
        if m.t_ms.is_multiple_of(100) {
            m.send_empty_ring();
        }
        m.step(DT_MS, SPEED);
    }
}

fn first_command(m: &Mock, cmd: MavCmd) -> Option<(u32, COMMAND_LONG_DATA)> {
    m.commands().into_iter().find(|(_, c)| c.command == cmd)
}

#[test]
fn px4_arm_and_takeoff_streams_a_second_then_offboard_then_arms_and_climbs() {
    let port = free_udp_port();
    let h = start_fly(port, "", true);
    let mut m = Mock::new(port, Firmware::Px4);
    fly_for(&mut m, 6.0);
    let setpoints = m.setpoints();
    // Stamped with fly's clock when sent: the mode request arrives a second later at least.
    let t_first = setpoints
        .first()
        .expect("setpoints streamed")
        .1
        .time_boot_ms;
    let (t_mode, mode) =
        first_command(&m, MavCmd::MAV_CMD_DO_SET_MODE).expect("OFFBOARD asked for");
    assert_eq!(
        (mode.param1, mode.param2, mode.param3),
        (1.0, 6.0, 0.0),
        "PX4 OFFBOARD: custom, main 6"
    );
    assert!(
        t_mode >= t_first + 1000,
        "streamed {} ms before asking",
        t_mode - t_first
    );
    let before_mode = setpoints.iter().filter(|(t, _)| *t < t_mode).count();
    assert!(
        before_mode >= 20,
        "{before_mode} setpoints before the mode request"
    );
    let (t_arm, arm) = first_command(&m, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM).expect("armed");
    assert_eq!(arm.param1, 1.0);
    assert!(t_arm >= t_mode, "arms after OFFBOARD");
    assert!(m.armed && m.in_follow_mode());
    // Every setpoint: local NED frame, velocity only (with or without yaw), to system 1 component 1.
    for (_, s) in &setpoints {
        assert_eq!(s.coordinate_frame, MavFrame::MAV_FRAME_LOCAL_NED);
        assert!(
            matches!(s.type_mask.bits(), 3527 | 2503),
            "type_mask {}",
            s.type_mask.bits()
        );
        assert_eq!((s.target_system, s.target_component), (1, 1));
    }
    // Before arming they hold (zero velocity); after, the planner climbs first (NED vz < 0).
    assert!(setpoints
        .iter()
        .filter(|(t, _)| *t < t_arm)
        .all(|(_, s)| (s.vx, s.vy, s.vz) == (0.0, 0.0, 0.0)));
    let climbing = setpoints
        .iter()
        .filter(|(t, _)| *t > t_arm + 500)
        .any(|(_, s)| s.vz < -1.0);
    assert!(climbing, "climbs after arming");
    assert!(m.pos_m.z > 3.0, "the vehicle rose to {:.1} m", m.pos_m.z);
    // 20 Hz or more of the autopilot's clock: the planner's 20 Hz ticks, each
    // repeated at most once half a period later while state messages come faster.
    let stamps: Vec<u32> = setpoints.iter().map(|(_, s)| s.time_boot_ms).collect();
    let span = f64::from(stamps[stamps.len() - 1] - stamps[0]) * 1e-3;
    let rate = (stamps.len() - 1) as f64 / span;
    assert!((19.5..=41.0).contains(&rate), "setpoint rate {rate:.2} Hz");
    m.take_over();
    let out = join_fly(h, Duration::from_secs(10), || m.step(DT_MS, SPEED));
    assert!(matches!(out.stop, StopReason::ModeLeft { .. }));
}

#[test]
fn without_the_flag_fly_never_arms_and_engages_only_in_the_air() {
    let port = free_udp_port();
    let h = start_fly(port, "", false);
    let mut m = Mock::new(port, Firmware::Px4);
    fly_for(&mut m, 3.0);
    assert!(
        m.setpoints().is_empty(),
        "no setpoints to a disarmed vehicle on the ground"
    );
    assert!(m.commands().iter().all(|(_, c)| !matches!(
        c.command,
        MavCmd::MAV_CMD_DO_SET_MODE
            | MavCmd::MAV_CMD_COMPONENT_ARM_DISARM
            | MavCmd::MAV_CMD_NAV_TAKEOFF
    )));
    // A pilot arms: still on the ground, still nothing.
    m.armed = true;
    m.heartbeat();
    fly_for(&mut m, 2.0);
    assert!(
        first_command(&m, MavCmd::MAV_CMD_DO_SET_MODE).is_none(),
        "not while on the ground"
    );
    // The pilot takes off to 5 m: now fly streams and asks for OFFBOARD.
    m.pos_m.z = 5.0;
    fly_for(&mut m, 3.0);
    let (t_mode, _) = first_command(&m, MavCmd::MAV_CMD_DO_SET_MODE).expect("OFFBOARD asked for");
    let t_first = m.setpoints()[0].1.time_boot_ms;
    assert!(t_mode >= t_first + 1000);
    assert!(
        first_command(&m, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM).is_none(),
        "never arms"
    );
    m.take_over();
    let out = join_fly(h, Duration::from_secs(10), || m.step(DT_MS, SPEED));
    assert!(event(&out, "waiting for an armed vehicle").is_some());
    assert!(event(&out, "waiting for the vehicle in the air").is_some());
}

#[test]
fn ardupilot_arm_and_takeoff_asks_guided_arms_takes_off_then_streams() {
    let port = free_udp_port();
    let h = start_fly(port, "", true);
    let mut m = Mock::new(port, Firmware::ArduPilot);
    fly_for(&mut m, 12.0);
    let (t_mode, mode) = first_command(&m, MavCmd::MAV_CMD_DO_SET_MODE).expect("GUIDED asked for");
    assert_eq!(
        (mode.param1, mode.param2),
        (1.0, 4.0),
        "ArduPilot GUIDED is custom mode 4"
    );
    let t_first = m.setpoints()[0].1.time_boot_ms;
    assert!(t_mode >= t_first + 1000);
    let (t_arm, _) = first_command(&m, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM).expect("armed");
    let (t_takeoff, takeoff) = first_command(&m, MavCmd::MAV_CMD_NAV_TAKEOFF).expect("takeoff");
    assert!(t_mode <= t_arm && t_arm <= t_takeoff);
    assert_eq!(takeoff.param7, 10.0, "to the minimum altitude");
    // ArduPilot flies its takeoff: no setpoint until 9.5 m, then the planner streams.
    let during: Vec<_> = m
        .setpoints()
        .into_iter()
        .filter(|(t, _)| *t > t_takeoff + 50 && *t < t_takeoff + 3000)
        .collect();
    assert!(
        during.is_empty(),
        "{} setpoints during the takeoff",
        during.len()
    );
    assert!(m.pos_m.z > 9.0, "took off to {:.1} m", m.pos_m.z);
    let after = m
        .setpoints()
        .into_iter()
        .filter(|(t, _)| *t > t_takeoff + 3000)
        .count();
    assert!(after > 20, "streams after the takeoff: {after}");
    m.take_over();
    let out = join_fly(h, Duration::from_secs(10), || m.step(DT_MS, SPEED));
    assert!(event(&out, "takeoff done").is_some());
}

#[test]
fn a_refused_mode_is_retried_then_given_up() {
    let port = free_udp_port();
    let h = start_fly(port, "[engage]\nattempts = 3\n", true);
    let mut m = Mock::new(port, Firmware::Px4);
    m.grant_modes = false;
    let out = join_fly(h, Duration::from_secs(20), || {
        if m.t_ms.is_multiple_of(100) {
            m.send_empty_ring();
        }
        m.step(DT_MS, SPEED)
    });
    assert_eq!(
        out.stop,
        StopReason::Refused {
            what: "OFFBOARD".into()
        }
    );
    let requests = m
        .commands()
        .into_iter()
        .filter(|(_, c)| c.command == MavCmd::MAV_CMD_DO_SET_MODE)
        .count();
    assert_eq!(requests, 3);
    assert!(first_command(&m, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM).is_none());
}
