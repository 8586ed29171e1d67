//! The pilot's failsafes: each with its threshold, each logged on entry and
//! exit whatever else is active, the brake before the hold.

use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::perception::{LidarBeam, LidarScan};
use escapefield_onboard::pilot::{FailsafeConfig, Pilot, PilotConfig, PilotStatus};
use escapefield_onboard::planner::{build_planner, PlannerContext, PlannerKind};
use escapefield_onboard::types::VehicleState;
use glam::DVec3;
use serde::de::value::{Error, UnitDeserializer};

fn pilot() -> Pilot {
    let cfg = PilotConfig::default();
    let ctx = PlannerContext {
        limits: cfg.limits,
        follow: cfg.follow,
    };
    let planner =
        build_planner(PlannerKind::Escape, &ctx, None::<UnitDeserializer<Error>>).expect("planner");
    Pilot::new(cfg, planner)
}

fn state(t_s: f64) -> VehicleState {
    VehicleState {
        t_s,
        pos_m: DVec3::new(5.0 * t_s, 0.0, 10.0),
        vel_mps: DVec3::new(5.0, 0.0, 0.0),
        yaw_rad: 0.0,
    }
}

/// An empty one-ring scan (nothing within 40 m).
fn empty_scan(t_s: f64) -> LidarScan {
    LidarScan {
        t_s,
        origin_m: state(t_s).pos_m,
        max_range_m: 40.0,
        azimuth_count: 36,
        ring_count: 1,
        azimuth_wraps: true,
        beams: (0..36)
            .map(|i| {
                let a = f64::from(i) * 10f64.to_radians();
                LidarBeam {
                    dir_world: DVec3::new(a.cos(), a.sin(), 0.0),
                    range_m: f64::INFINITY,
                }
            })
            .collect(),
    }
}

/// Steps the pilot at 20 Hz from `t0` to `t1` with reports and scans as asked.
fn run(p: &mut Pilot, t0: f64, t1: f64, gme: bool, scans: bool) -> Vec<PilotStatus> {
    let mut out = Vec::new();
    let mut k = (t0 * 20.0).round() as i64;
    while (k as f64) / 20.0 < t1 - 1e-9 {
        let t = k as f64 / 20.0;
        if gme && k % 6 == 0 {
            p.push_gme(GmeReport {
                t_s: t,
                pos_m: DVec3::new(5.0 * t + 5.0, 0.0, 0.0),
            });
        }
        if scans && k % 2 == 0 {
            p.push_scan(&empty_scan(t), &state(t));
        }
        out.push(p.step(t, &state(t)).status);
        k += 1;
    }
    out
}

#[test]
fn with_both_gme_and_range_data_stale_both_failsafes_are_logged_and_the_brake_acts() {
    let mut p = pilot();
    let s = run(&mut p, 0.0, 5.0, true, true);
    assert_eq!(s.last(), Some(&PilotStatus::Following));
    p.take_events();
    let s = run(&mut p, 5.0, 10.0, false, false);
    assert_eq!(s.last(), Some(&PilotStatus::RangeStale), "the brake acts");
    let events: Vec<String> = p.take_events().into_iter().map(|(_, e)| e).collect();
    assert!(
        events.iter().any(|e| e.contains("range data stale")),
        "{events:?}"
    );
    assert!(
        events.iter().any(|e| e.contains("GME reports stale")),
        "the GME failsafe is logged too: {events:?}"
    );
    // Scans back, GME still silent: the hold.
    let s = run(&mut p, 10.0, 11.0, false, true);
    assert_eq!(s.last(), Some(&PilotStatus::GmeStale));
    let events: Vec<String> = p.take_events().into_iter().map(|(_, e)| e).collect();
    assert!(
        events.iter().any(|e| e.contains("range data back")),
        "{events:?}"
    );
    // Both back: following, and both exits logged.
    let s = run(&mut p, 11.0, 13.0, true, true);
    assert_eq!(s.last(), Some(&PilotStatus::Following));
    let events: Vec<String> = p.take_events().into_iter().map(|(_, e)| e).collect();
    assert!(
        events.iter().any(|e| e.contains("GME reports back")),
        "{events:?}"
    );
}

#[test]
fn range_data_stale_for_half_a_second_brakes_horizontally_at_once() {
    let mut p = pilot();
    run(&mut p, 0.0, 5.0, true, true);
    let mut t = 5.0;
    let mut first_brake = None;
    while t < 6.5 {
        let out = p.step(t, &state(t));
        if out.status == PilotStatus::RangeStale && first_brake.is_none() {
            first_brake = Some(t);
            assert_eq!(out.setpoint.vel_mps.truncate(), glam::DVec2::ZERO);
        }
        t += 0.05;
    }
    // The last scan was at 4.9 s: stale once older than 0.5 s.
    let t_brake = first_brake.expect("braked");
    assert!((5.4..=5.5).contains(&t_brake), "braked at {t_brake}");
}

#[test]
fn a_vehicle_without_a_range_sensor_follows_without_range_data() {
    let cfg = PilotConfig {
        failsafe: FailsafeConfig {
            require_range_data: false,
            ..FailsafeConfig::default()
        },
        ..PilotConfig::default()
    };
    let ctx = PlannerContext {
        limits: cfg.limits,
        follow: cfg.follow,
    };
    let planner =
        build_planner(PlannerKind::Follow, &ctx, None::<UnitDeserializer<Error>>).expect("planner");
    let mut p = Pilot::new(cfg, planner);
    let s = run(&mut p, 0.0, 5.0, true, false);
    assert_eq!(s.last(), Some(&PilotStatus::Following));
}

#[test]
fn non_finite_reports_and_scans_are_refused_and_counted() {
    let mut p = pilot();
    p.push_gme(GmeReport {
        t_s: f64::NAN,
        pos_m: DVec3::ZERO,
    });
    p.push_gme(GmeReport {
        t_s: 1.0,
        pos_m: DVec3::new(f64::INFINITY, 0.0, 0.0),
    });
    let mut scan = empty_scan(1.0);
    scan.origin_m.x = f64::NAN;
    p.push_scan(&scan, &state(1.0));
    let c = p.counters();
    assert_eq!((c.gme_rejected, c.range_rejected), (2, 1));
    let out = p.step(1.0, &state(1.0));
    assert!(out.setpoint.vel_mps.is_finite());
    assert_eq!(
        out.status,
        PilotStatus::RangeStale,
        "a refused scan is no range data"
    );
}

#[test]
fn straight_above_the_gme_the_yaw_follows_its_direction_of_travel() {
    // The default offset (0, 0, 10): the drone right above a GME driving north.
    let mut p = pilot();
    let mut yaw = None;
    for k in 0..200 {
        let t = f64::from(k) / 20.0;
        let gme = DVec3::new(0.0, 5.0 * t, 0.0);
        if k % 6 == 0 {
            p.push_gme(GmeReport { t_s: t, pos_m: gme });
        }
        if k % 2 == 0 {
            let mut scan = empty_scan(t);
            scan.origin_m = gme + DVec3::Z * 10.0;
            p.push_scan(&scan, &state(t));
        }
        let s = VehicleState {
            t_s: t,
            pos_m: gme + DVec3::new(0.5, 0.0, 10.0),
            vel_mps: DVec3::new(0.0, 5.0, 0.0),
            yaw_rad: 0.0,
        };
        yaw = p.step(t, &s).setpoint.yaw_rad;
    }
    let yaw = yaw.expect("a yaw toward the GME");
    assert!(
        (yaw - std::f64::consts::FRAC_PI_2).abs() < 0.05,
        "yaw {yaw:.3} rad, the GME heads north"
    );
}
