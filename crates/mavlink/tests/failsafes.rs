//! Each failsafe of `fly`, against a scripted PX4 on loopback UDP (its clock
//! runs at 5x the wall clock; `fly` takes time from it):
//! GME reports stale for 3 s: hold position at altitude; range data stale
//! for 0.5 s: brake to zero horizontal velocity; the autopilot leaves
//! OFFBOARD (pilot takeover): stop sending and say so; malformed and foreign
//! frames: ignored and counted, never a crash.

mod common;

use std::time::Duration;

use escapefield_mavlink::codec::Encoder;
use escapefield_mavlink::fly::engage::StopReason;
use escapefield_mavlink::fly::FlyOutcome;
use escapefield_mavlink::modes::Firmware;
use glam::DVec3;
use mavlink::dialects::ardupilotmega::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::mock::Mock;
use common::{event, free_udp_port, join_fly, start_fly};

/// The mock's clock runs this many times faster than the wall clock.
const SPEED: f64 = 5.0;
/// Mock step, ms.
const DT_MS: u32 = 10;

/// The GME: 30 m east of the origin at the mock's t = 1 s, driving east at 5 m/s.
fn gme_at(t_s: f64) -> DVec3 {
    DVec3::new(30.0 + 5.0 * (t_s - 1.0), 0.0, 0.0)
}

/// Steps the mock `secs` of its clock, with GME reports every 0.3 s and an
/// empty obstacle ring every 0.1 s when asked for. Returns the times of the
/// last GME fix and the last ring sent, s.
fn fly_for(m: &mut Mock, secs: f64, gme: bool, ring: bool) -> (f64, f64) {
    let steps = (secs * 1000.0 / f64::from(DT_MS)).round() as u32;
    let (mut last_gme, mut last_ring) = (f64::NAN, f64::NAN);
    for _ in 0..steps {
        if gme && m.t_ms.is_multiple_of(300) {
            let p = gme_at(m.t_s());
            m.send_gme(p);
            last_gme = m.t_s();
        }
        if ring && m.t_ms.is_multiple_of(100) {
            m.send_empty_ring();
            last_ring = m.t_s();
        }
        m.step(DT_MS, SPEED);
    }
    (last_gme, last_ring)
}

/// A PX4 armed and hovering at 12 m in POSCTL, and `fly` (no
/// --arm-and-takeoff) engaged on it, following the GME.
fn engaged(config: &str) -> (Mock, std::thread::JoinHandle<FlyOutcome>) {
    let port = free_udp_port();
    let h = start_fly(port, config, false);
    let mut m = Mock::new(port, Firmware::Px4);
    m.armed = true;
    m.pos_m = DVec3::new(0.0, 0.0, 12.0);
    let mut waited = 0.0;
    while !m.in_follow_mode() {
        fly_for(&mut m, 0.1, true, true);
        waited += 0.1;
        assert!(waited < 6.0, "fly did not ask for OFFBOARD within 6 s");
    }
    (m, h)
}

/// Ends the flight as a pilot would and returns what `fly` did.
fn finish(mut m: Mock, h: std::thread::JoinHandle<FlyOutcome>) -> (Mock, FlyOutcome) {
    m.take_over();
    let out = join_fly(h, Duration::from_secs(10), || m.step(DT_MS, SPEED));
    (m, out)
}

fn horizontal(sp: &SET_POSITION_TARGET_LOCAL_NED_DATA) -> f64 {
    f64::from(sp.vx).hypot(f64::from(sp.vy))
}

#[test]
fn gme_stale_for_3_s_holds_position_at_altitude() {
    let (mut m, h) = engaged("");
    let (last_fix_s, _) = fly_for(&mut m, 3.0, true, true);
    let following: Vec<f64> = m
        .setpoints()
        .iter()
        .filter(|(t, _)| f64::from(*t) * 1e-3 > last_fix_s - 1.0)
        .map(|(_, s)| horizontal(s))
        .collect();
    assert!(
        following.iter().any(|&v| v > 1.0),
        "following the GME before it goes quiet: {following:?}"
    );
    fly_for(&mut m, 10.0, false, true);
    let (m, out) = finish(m, h);
    let (t_ev, text) = event(&out, "GME reports stale").expect("a GME-stale event");
    assert!(
        (3.0..=3.0 + 0.06).contains(&(t_ev - last_fix_s)),
        "failsafe {:.3} s after the last fix: {text}",
        t_ev - last_fix_s
    );
    assert!(text.contains("holding position"), "{text}");
    let rows: Vec<_> = out.rows.iter().filter(|r| r.t_s > t_ev + 1e-9).collect();
    assert!(rows.len() > 50, "rows after the failsafe: {}", rows.len());
    assert!(
        rows.iter().all(|r| r.mode == "gme-stale"),
        "every later setpoint is the hold"
    );
    // Held: 6 s after the failsafe the vehicle stands (below 0.3 m/s) at the
    // altitude it had, and the setpoints ask for almost nothing (the hold
    // goes through the planner's setpoint limiter, so the overshoot past the
    // point held is flown back smoothly).
    let z_ev = rows[0].vehicle.pos_m.z;
    let late: Vec<_> = rows.iter().filter(|r| r.t_s > t_ev + 6.0).collect();
    let yaw_held = rows[0].setpoint.yaw_rad;
    assert!(!late.is_empty());
    for r in &late {
        assert!(
            r.setpoint.vel_mps.truncate().length() < 0.3,
            "hold setpoint {:?}",
            r.setpoint
        );
        assert!(
            r.setpoint.yaw_rad == yaw_held,
            "the hold keeps the yaw it had: {:?} vs {yaw_held:?}",
            r.setpoint.yaw_rad
        );
    }
    assert!(
        m.vel_mps.truncate().length() < 0.3,
        "vehicle still moving: {:?}",
        m.vel_mps
    );
    assert!(
        (m.pos_m.z - z_ev.max(10.0)).abs() < 0.5,
        "altitude {} vs {}",
        m.pos_m.z,
        z_ev
    );
}

#[test]
fn obstacle_data_stale_for_half_a_second_brakes_to_zero_horizontal_velocity() {
    let (mut m, h) = engaged("");
    let (_, last_ring_s) = fly_for(&mut m, 3.0, true, true);
    fly_for(&mut m, 2.0, true, false);
    let resumed_s = m.t_s();
    fly_for(&mut m, 2.0, true, true);
    let (m, out) = finish(m, h);
    let (t_ev, text) = event(&out, "range data stale").expect("a range-stale event");
    assert!(
        (0.5..=0.5 + 0.06).contains(&(t_ev - last_ring_s)),
        "failsafe {:.3} s after the last scan: {text}",
        t_ev - last_ring_s
    );
    assert!(
        text.contains("braking to zero horizontal velocity"),
        "{text}"
    );
    // Every setpoint stamped between the failsafe and the next scan is a brake: vx = vy = 0 exactly.
    let braking: Vec<_> = m
        .setpoints()
        .into_iter()
        .map(|(_, s)| s)
        .filter(|s| {
            let t = f64::from(s.time_boot_ms) * 1e-3;
            t >= t_ev - 1e-9 && t < resumed_s
        })
        .collect();
    assert!(braking.len() >= 25, "brake setpoints: {}", braking.len());
    for s in &braking {
        assert_eq!((s.vx, s.vy), (0.0, 0.0), "brake setpoint {s:?}");
        assert_eq!(s.type_mask.bits(), 3527);
    }
    let (t_back, _) = event(&out, "range data back").expect("a recovery event");
    assert!(
        t_back >= resumed_s && t_back < resumed_s + 0.2,
        "recovered at {t_back}"
    );
    let after: Vec<f64> = m
        .setpoints()
        .iter()
        .filter(|(_, s)| f64::from(s.time_boot_ms) * 1e-3 > t_back + 0.5)
        .map(|(_, s)| horizontal(s))
        .collect();
    assert!(
        after.iter().any(|&v| v > 1.0),
        "following again after the scans came back"
    );
}

#[test]
fn leaving_offboard_stops_the_setpoints_and_says_so() {
    let (mut m, h) = engaged("");
    fly_for(&mut m, 2.0, true, true);
    let n_before = m.setpoints().len();
    m.take_over();
    let t_takeover = m.t_ms;
    let out = join_fly(h, Duration::from_secs(10), || {
        fly_for(&mut m, 0.05, true, true);
    });
    // Keep the autopilot talking a while longer: nothing more may come.
    fly_for(&mut m, 2.0, true, true);
    assert!(
        matches!(out.stop, StopReason::ModeLeft { .. }),
        "stop: {:?}",
        out.stop
    );
    let (_, text) = event(&out, "pilot takeover").expect("a takeover event");
    assert!(
        text.contains("POSCTL") && text.contains("stopped sending"),
        "{text}"
    );
    let late: Vec<_> = m
        .setpoints()
        .into_iter()
        .filter(|(_, s)| s.time_boot_ms > t_takeover)
        .collect();
    assert!(
        late.is_empty(),
        "setpoints after the takeover: {}",
        late.len()
    );
    assert!(n_before > 30, "setpoints before: {n_before}");
    let mode_requests_after = m
        .commands()
        .into_iter()
        .filter(|(t, c)| *t > t_takeover && c.command == MavCmd::MAV_CMD_DO_SET_MODE)
        .count();
    assert_eq!(mode_requests_after, 0, "fly must not take control back");
}

/// Junk of one of several kinds: random bytes, valid frames cut short or
/// with a byte flipped, start bytes with random lengths, MAVLink 1 noise,
/// valid frames from a foreign system, junk between valid frames.
fn junk(rng: &mut ChaCha8Rng, foreign: &mut Encoder, own: &mut Encoder, t_ms: u32) -> Vec<u8> {
    let valid = |enc: &mut Encoder, t_ms: u32| {
        enc.encode(&MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: t_ms,
            roll: 0.0,
            pitch: 0.0,
            yaw: 0.0,
            rollspeed: 0.0,
            pitchspeed: 0.0,
            yawspeed: 0.0,
        }))
    };
    match rng.random_range(0..6) {
        0 => (0..rng.random_range(1..300))
            .map(|_| rng.random())
            .collect(),
        1 => {
            let mut f = valid(own, t_ms);
            let n = rng.random_range(1..f.len());
            f.truncate(n);
            f
        }
        2 => {
            let mut f = valid(own, t_ms);
            let i = rng.random_range(1..f.len());
            f[i] ^= 1 << rng.random_range(0..8);
            f
        }
        3 => {
            let mut f = vec![0xFD, rng.random(), rng.random(), 0, rng.random(), 1, 1];
            f.extend((0..rng.random_range(0..60)).map(|_| rng.random::<u8>()));
            f
        }
        4 => {
            let mut f = vec![0xFE, rng.random_range(0..40), 7, 1, 1, rng.random()];
            f.extend((0..rng.random_range(0..50)).map(|_| rng.random::<u8>()));
            f
        }
        _ => {
            let mut f = foreign.encode(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_GCS,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
            f.extend((0..rng.random_range(0..20)).map(|_| rng.random::<u8>()));
            f.extend(valid(foreign, t_ms));
            f
        }
    }
}

#[test]
fn random_and_truncated_frames_are_counted_and_survived() {
    let (mut m, h) = engaged("");
    fly_for(&mut m, 1.0, true, true);
    let mut rng = ChaCha8Rng::seed_from_u64(0x00E5_CA9E);
    let mut foreign = Encoder::new(77, 190);
    let mut own = Encoder::new(1, 1);
    let t0 = m.t_ms;
    let mut sent_junk = 0u32;
    // 4 s of the mock's clock with three junk datagrams per 10 ms step.
    for _ in 0..400 {
        for _ in 0..3 {
            let j = junk(&mut rng, &mut foreign, &mut own, m.t_ms);
            m.send_raw(&j);
            sent_junk += 1;
        }
        if m.t_ms.is_multiple_of(300) {
            let p = gme_at(m.t_s());
            m.send_gme(p);
        }
        if m.t_ms.is_multiple_of(100) {
            m.send_empty_ring();
        }
        m.step(DT_MS, SPEED);
    }
    let t1 = m.t_ms;
    let (m, out) = finish(m, h);
    assert!(
        matches!(out.stop, StopReason::ModeLeft { .. }),
        "fly survived to the takeover: {:?}",
        out.stop
    );
    let s = &out.summary;
    eprintln!(
        "fuzz: {sent_junk} junk datagrams; decoder {:?}; foreign {}; fly stopped: {}",
        s.decode, s.counters.foreign, s.stop_reason
    );
    assert!(
        s.malformed > 300,
        "malformed counted: {} of {sent_junk} junk datagrams",
        s.malformed
    );
    assert!(
        s.counters.foreign >= 100,
        "foreign counted: {}",
        s.counters.foreign
    );
    // The setpoint stream went on at 20 Hz through the junk.
    let in_window = m
        .setpoints()
        .iter()
        .filter(|(_, sp)| sp.time_boot_ms > t0 && sp.time_boot_ms <= t1)
        .count();
    let expected = f64::from(t1 - t0) * 1e-3 * 20.0;
    assert!(
        in_window as f64 >= 0.95 * expected,
        "{in_window} setpoints in {} s of junk",
        f64::from(t1 - t0) * 1e-3
    );
    assert!(out.rows.iter().all(|r| r.setpoint.vel_mps.is_finite()));
}
