//! One pilot, two paths: a recorded input sequence (a vehicle's flight, the
//! GME's reports and a 2-D lidar ring, quantized to what MAVLink carries)
//! goes through the simulator's path (the inputs handed to a
//! [`Pilot`] as `escapefield run` hands them: reports, then the scan, then
//! the step) and through `fly`'s path (a scripted PX4 on loopback UDP
//! sending the same sequence as LOCAL_POSITION_NED, ATTITUDE, FOLLOW_TARGET
//! and OBSTACLE_DISTANCE). Both give the same setpoints, tick by tick, equal
//! within MAVLink's resolution, and the sequence visits every status of the
//! pilot that a flight can reach: climbing, following, escaping, the GME
//! stale hold, the range-data brake and stopped.

mod common;

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Duration;

use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::frames::{
    enu_to_ned, ned_to_enu, world_from_body, yaw_enu_to_ned, yaw_ned_to_enu,
};
use escapefield_mavlink::geodetic::LocalOrigin;
use escapefield_mavlink::inputs::gme_from_follow_target;
use escapefield_mavlink::modes::Firmware;
use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::perception::{LidarBeam, LidarScan};
use escapefield_onboard::pilot::PilotStatus;
use escapefield_onboard::planner::PlannerKind;
use escapefield_onboard::types::{Setpoint, VehicleState};
use glam::{DQuat, DVec2, DVec3};
use mavlink::dialects::ardupilotmega::FOLLOW_TARGET_DATA;

use common::mock::{Mock, ORIGIN};
use common::{free_udp_port, join_fly, start_fly};

/// The mock's clock runs this many times faster than the wall clock.
const SPEED: f64 = 5.0;
/// Step of the recording, ms.
const DT_MS: u32 = 10;
/// Length of the recording, ms.
const RECORD_MS: u32 = 32_000;
/// The obstacle: an upright cylinder across the track, centre (m) and radius (m).
const POLE_XY_M: DVec2 = DVec2::new(70.0, -1.0);
const POLE_RADIUS_M: f64 = 1.5;

/// The recorded vehicle at `t_ms` of the recording (ENU): a climb from 8 m
/// to 10 m, then east at 5 m/s, 4 m to the left past the pole (late, so
/// that the pilot sees it ahead) and back.
fn vehicle_at(t_ms: u32) -> (DVec3, DVec3) {
    let t = f64::from(t_ms) * 1e-3;
    let z = (8.0 + t).min(10.0);
    let vz = if t < 2.0 { 1.0 } else { 0.0 };
    let x = if t < 2.0 { 0.0 } else { 5.0 * (t - 2.0) };
    let vx = if t < 2.0 { 0.0 } else { 5.0 };
    // y: a smooth step to 4 m between x = 60 and 66 m, back between 80 and 90 m.
    let bump = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        (3.0 * u * u - 2.0 * u * u * u, 6.0 * u * (1.0 - u))
    };
    let (up, dup) = bump((x - 60.0) / 6.0);
    let (down, ddown) = bump((x - 80.0) / 10.0);
    let y = 4.0 * (up - down);
    let vy = 4.0 * (dup / 6.0 - ddown / 10.0) * vx;
    (DVec3::new(x, y, z), DVec3::new(vx, vy, vz))
}

/// The GME's position at `t_ms` of the recording: 5 m ahead, east at 5 m/s from 2 s.
fn gme_at(t_ms: u32) -> DVec3 {
    let t = f64::from(t_ms) * 1e-3;
    DVec3::new(5.0 + 5.0 * (t - 2.0).max(0.0), 0.0, 0.0)
}

/// Whether a GME report is sent at `t_ms` (every 0.3 s, none from 22 s to 26 s).
fn gme_due(t_ms: u32) -> bool {
    t_ms.is_multiple_of(300) && !(22_000..26_000).contains(&t_ms)
}

/// Whether a ring is sent at `t_ms` (10 Hz, none from 28.0 s to 29.2 s).
fn ring_due(t_ms: u32) -> bool {
    t_ms.is_multiple_of(100) && !(28_000..29_200).contains(&t_ms)
}

/// A value as it comes through a MAVLink float.
fn f32q(x: f64) -> f64 {
    f64::from(x as f32)
}

/// The vehicle state as LOCAL_POSITION_NED and ATTITUDE carry it (yaw 0 ENU).
fn quantized_state(t_s: f64, pos_m: DVec3, vel_mps: DVec3) -> (VehicleState, DQuat) {
    let p = enu_to_ned(pos_m);
    let v = enu_to_ned(vel_mps);
    let yaw_ned = f32q(yaw_enu_to_ned(0.0));
    let q = world_from_body(0.0, 0.0, yaw_ned);
    let state = VehicleState {
        t_s,
        pos_m: ned_to_enu([f32q(p[0]), f32q(p[1]), f32q(p[2])]),
        vel_mps: ned_to_enu([f32q(v[0]), f32q(v[1]), f32q(v[2])]),
        yaw_rad: yaw_ned_to_enu(yaw_ned),
    };
    (state, q)
}

/// The 72 sector distances of the ring from `pos_m` with yaw 0 (ENU), cm;
/// 4001 (beyond the 40 m range) where the pole is not hit.
fn ring_cm(pos_m: DVec3) -> [u16; 72] {
    let mut d = [4001u16; 72];
    let o = pos_m.truncate();
    for (i, cell) in d.iter_mut().enumerate() {
        // FRD sectors clockwise from the nose; the nose points east.
        let a = -(i as f64) * 5.0 * PI / 180.0;
        let dir = DVec2::new(a.cos(), a.sin());
        let oc = o - POLE_XY_M;
        let b = oc.dot(dir);
        let c = oc.length_squared() - POLE_RADIUS_M * POLE_RADIUS_M;
        let disc = b * b - c;
        if disc >= 0.0 {
            let t = -b - disc.sqrt();
            if t > 0.0 && t < 40.0 {
                *cell = (t * 100.0).round().max(10.0) as u16;
            }
        }
    }
    d
}

/// The ring as the simulator's 2-D lidar hands it to the pilot: world-frame
/// beams from the pose at the scan.
fn ring_scan(t_s: f64, cm: &[u16; 72], pos_m: DVec3, q: DQuat) -> LidarScan {
    let beams = cm
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let a = -((i as f64) * 5.0).to_radians();
            LidarBeam {
                dir_world: q * DVec3::new(a.cos(), a.sin(), 0.0),
                range_m: if d > 4000 {
                    f64::INFINITY
                } else {
                    f64::from(d) * 0.01
                },
            }
        })
        .collect();
    LidarScan {
        t_s,
        origin_m: pos_m,
        max_range_m: 40.0,
        azimuth_count: 72,
        ring_count: 1,
        azimuth_wraps: true,
        beams,
    }
}

#[test]
fn one_recorded_sequence_gives_the_same_setpoints_through_the_simulator_path_and_fly() {
    // --- fly's path: engage, then play the recording to `fly`.
    let port = free_udp_port();
    let h = start_fly(port, "", false);
    let mut m = Mock::new(port, Firmware::Px4);
    m.armed = true;
    let (p0, _) = vehicle_at(0);
    // What was sent, on the autopilot clock: GME reports as `fly` decodes
    // them, rings, states.
    let mut reports: Vec<(u32, GmeReport)> = Vec::new();
    let mut rings: Vec<(u32, [u16; 72])> = Vec::new();
    let mut states: BTreeMap<u32, (VehicleState, DQuat)> = BTreeMap::new();
    // Engaging: the vehicle hovers at the start, its lidar already on (fly
    // engages only with range data).
    let mut waited_ms = 0;
    while !m.in_follow_mode() || waited_ms < 300 {
        if m.in_follow_mode() {
            waited_ms += DT_MS;
        }
        if m.t_ms.is_multiple_of(100) {
            let cm = ring_cm(quantized_state(0.0, p0, DVec3::ZERO).0.pos_m);
            rings.push((m.t_ms, cm));
            m.send_ring_cm(cm);
        }
        m.step_scripted(DT_MS, SPEED, p0, DVec3::ZERO);
        states.insert(
            m.t_ms,
            quantized_state(f64::from(m.t_ms) * 1e-3, p0, DVec3::ZERO),
        );
        assert!(m.t_ms < 10_000, "fly did not engage within 10 s");
    }
    let t0_ms = m.t_ms;
    let origin = LocalOrigin::new(ORIGIN);
    for k in 0..RECORD_MS / DT_MS {
        let rec_ms = k * DT_MS;
        let t_ms = m.t_ms;
        let (pos_now, _) = vehicle_at(rec_ms);
        if gme_due(rec_ms) {
            let g = origin.to_geodetic(gme_at(rec_ms));
            let (lat, lon) = g.lat_lon_e7();
            let msg = FOLLOW_TARGET_DATA {
                timestamp: u64::from(t_ms),
                lat,
                lon,
                alt: g.alt_m as f32,
                est_capabilities: 1,
                ..FOLLOW_TARGET_DATA::default()
            };
            let fix = gme_from_follow_target(&msg, &origin).expect("a fix");
            reports.push((
                t_ms,
                GmeReport {
                    t_s: fix.t_msg_s,
                    pos_m: fix.pos_m,
                },
            ));
            m.send_as_gme(&mavlink::dialects::ardupilotmega::MavMessage::FOLLOW_TARGET(msg));
        }
        if ring_due(rec_ms) {
            let cm = ring_cm(quantized_state(0.0, pos_now, DVec3::ZERO).0.pos_m);
            rings.push((t_ms, cm));
            m.send_ring_cm(cm);
        }
        let (pos, vel) = vehicle_at(rec_ms + DT_MS);
        m.step_scripted(DT_MS, SPEED, pos, vel);
        states.insert(m.t_ms, quantized_state(f64::from(m.t_ms) * 1e-3, pos, vel));
    }
    m.take_over();
    let out = join_fly(h, Duration::from_secs(10), || {
        m.step_scripted(DT_MS, SPEED, m.pos_m, DVec3::ZERO)
    });
    assert_eq!(
        out.pilot_status,
        PilotStatus::Stopped,
        "fly's pilot at the end"
    );

    // --- the simulator's path: the same inputs into a pilot built from the
    // same configuration, at the ticks `fly` planned on.
    let cfg = FlyConfig::defaults().expect("defaults");
    let mut pilot = cfg.pilot(PlannerKind::Escape).expect("pilot");
    let all_rows: Vec<_> = out.rows.iter().collect();
    let rows: Vec<_> = all_rows.iter().filter(|r| r.status.is_some()).collect();
    assert!(rows.len() > 500, "engaged ticks: {}", rows.len());
    assert!(rows[0].t_s * 1000.0 >= f64::from(t0_ms) - 300.5);
    let (mut next_report, mut next_ring) = (0, 0);
    let mut seen: Vec<PilotStatus> = Vec::new();
    let wire = m.setpoints();
    let mut engaged = 0;
    for r in &all_rows {
        let t_ms = (r.t_s * 1000.0).round() as u32;
        let (state, _) = states.get(&t_ms).copied().unwrap_or_else(|| {
            let (p, _) = vehicle_at(0);
            quantized_state(r.t_s, p, DVec3::ZERO)
        });
        assert_eq!(r.vehicle.pos_m, state.pos_m, "fly's state at {t_ms} ms");
        // What had arrived before this state: sent at an earlier step.
        while next_report < reports.len() && reports[next_report].0 < t_ms {
            pilot.push_gme(reports[next_report].1);
            next_report += 1;
        }
        let mut latest_ring = None;
        while next_ring < rings.len() && rings[next_ring].0 < t_ms {
            latest_ring = Some(rings[next_ring]);
            next_ring += 1;
        }
        if let Some((ring_ms, cm)) = latest_ring {
            let (pose, q) = states[&ring_ms];
            pilot.push_scan(&ring_scan(pose.t_s, &cm, pose.pos_m, q), &state);
        }
        if r.status.is_none() {
            // Engaging: fly streams holds; the pilot only takes the data.
            continue;
        }
        if engaged == 0 {
            pilot.activate(r.t_s, &Setpoint::HOLD, &state);
        }
        engaged += 1;
        let sim = pilot.step(r.t_s, &state);
        let fly_status = r.status.expect("engaged row");
        assert_eq!(sim.status, fly_status, "status at {t_ms} ms");
        let d = (sim.setpoint.vel_mps - r.setpoint.vel_mps)
            .abs()
            .max_element();
        assert!(
            d < 1e-9,
            "setpoint at {t_ms} ms: simulator path {:?}, fly {:?}",
            sim.setpoint,
            r.setpoint
        );
        assert_eq!(sim.setpoint.yaw_rad.is_some(), r.setpoint.yaw_rad.is_some());
        // On the wire: the same within a MAVLink float.
        let sent = wire
            .iter()
            .find(|(_, s)| s.time_boot_ms == t_ms)
            .map(|(_, s)| ned_to_enu([f64::from(s.vx), f64::from(s.vy), f64::from(s.vz)]))
            .expect("the setpoint of this tick on the wire");
        let dw = (sent - sim.setpoint.vel_mps).abs().max_element();
        assert!(
            dw <= 1e-5 * (1.0 + sim.setpoint.vel_mps.abs().max_element()),
            "wire at {t_ms} ms: {sent} vs {:?}",
            sim.setpoint
        );
        if !seen.contains(&sim.status) {
            seen.push(sim.status);
        }
    }
    pilot.stop();
    let last = pilot.step(
        rows[rows.len() - 1].t_s + 0.05,
        &rows[rows.len() - 1].vehicle,
    );
    assert_eq!(last.status, PilotStatus::Stopped);
    seen.push(PilotStatus::Stopped);
    let names: Vec<&str> = seen.iter().map(PilotStatus::as_str).collect();
    for wanted in [
        "climbing",
        "following",
        "escaping",
        "gme-stale",
        "range-stale",
        "stopped",
    ] {
        assert!(
            names.contains(&wanted),
            "status {wanted} not visited: {names:?}"
        );
    }
}
