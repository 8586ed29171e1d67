//! The benchmark's fault profiles: what each puts into a scene, that the
//! pilot's failsafes act in the outages they bring, and how a collision is
//! put down to a cause.

use escapefield_bench::faults::{collision_cause, failsafe_misses, FaultProfile};
use escapefield_bench::generate::{generate, Family};
use escapefield_onboard::planner::{PlannerKind, Status};
use escapefield_scenario::in_windows;
use escapefield_sim::log::{Collision, CollisionWith};
use glam::DVec3;

#[test]
fn each_profile_puts_its_faults_into_the_scene_and_nominal_none() {
    let scene = generate(Family::Walls, 3).expect("scene");
    let plain = scene.scenario(10.0);
    let mut nominal = plain.clone();
    FaultProfile::Nominal.apply(&mut nominal);
    assert_eq!(nominal, plain);
    assert_eq!(nominal.name, plain.name);

    let mut degraded = plain.clone();
    FaultProfile::Degraded.apply(&mut degraded);
    assert_eq!(degraded.name, format!("{}-degraded", plain.name));
    assert_eq!(degraded.sensor.noise_std_m, 0.05);
    assert_eq!(degraded.sensor.dropout, 0.15);
    assert_eq!(degraded.follow.report_loss, 0.30);
    assert_eq!(degraded.follow.report_latency_s, 0.1);
    assert_eq!(degraded.follow.report_noise_m, 0.5);
    assert!((degraded.wind.mean_mps.length() - 4.0).abs() < 1e-9);
    assert_eq!(degraded.wind.mean_mps.z, 0.0);
    assert_eq!(degraded.wind.gust_std_mps, 2.0);
    assert!(degraded.sensor.outages_s.is_empty() && degraded.follow.report_outages_s.is_empty());
    assert_eq!(degraded.follow.outlier_fraction, 0.0);

    let mut harsh = plain.clone();
    FaultProfile::Harsh.apply(&mut harsh);
    assert_eq!(harsh.sensor.noise_std_m, 0.10);
    assert_eq!(harsh.sensor.dropout, 0.30);
    assert_eq!(harsh.follow.report_loss, 0.50);
    assert_eq!(harsh.follow.report_latency_s, 0.3);
    assert_eq!(harsh.follow.report_noise_m, 1.0);
    assert_eq!(harsh.follow.outlier_fraction, 0.01);
    assert_eq!(harsh.follow.outlier_m, 30.0);
    assert!((harsh.wind.mean_mps.length() - 8.0).abs() < 1e-9);
    assert_eq!(harsh.wind.gust_std_mps, 3.0);
    let [s] = harsh.sensor.outages_s[..] else {
        panic!("one sensor outage")
    };
    let [g] = harsh.follow.report_outages_s[..] else {
        panic!("one GME outage")
    };
    assert!((s[1] - s[0] - 1.0).abs() < 1e-9 && (g[1] - g[0] - 3.0).abs() < 1e-9);
    for w in [s, g] {
        assert!(
            w[0] >= 8.0 && w[1] <= harsh.duration_s - 5.0,
            "{w:?} in {}",
            harsh.duration_s
        );
    }
    // The same scene gets the same faults.
    let mut again = plain.clone();
    FaultProfile::Harsh.apply(&mut again);
    assert_eq!(again, harsh);
    // Another scene gets others.
    let mut other = generate(Family::Walls, 4).expect("scene").scenario(10.0);
    FaultProfile::Harsh.apply(&mut other);
    assert_ne!(other.sensor.outages_s, harsh.sensor.outages_s);
    assert_eq!(FaultProfile::from_name("harsh"), Some(FaultProfile::Harsh));
    assert_eq!(FaultProfile::from_name("bad"), None);
}

/// A sensor outage brakes (range data stale) from its threshold on, a GME
/// outage holds (GME stale) from its: no step misses either.
#[test]
fn in_a_sensor_outage_the_pilot_brakes_and_in_a_gme_outage_it_holds() {
    let mut s = generate(Family::Walls, 1).expect("scene").scenario(5.0);
    s.sensor.outages_s = vec![[12.0, 14.0]];
    s.follow.report_outages_s = vec![[25.0, 30.0]];
    assert!(s.duration_s > 35.0, "long enough: {}", s.duration_s);
    let log = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    assert!(log.end_s > 31.0, "flown past the outages");
    let status_in = |lo: f64, hi: f64| -> Vec<Status> {
        log.rows
            .iter()
            .filter(|r| r.t_s >= lo && r.t_s <= hi)
            .map(|r| r.status)
            .collect()
    };
    let braking = status_in(12.7, 14.0);
    assert!(!braking.is_empty());
    assert!(
        braking.iter().all(|st| *st == Status::RangeStale),
        "{braking:?}"
    );
    let holding = status_in(28.2, 30.0);
    assert!(
        holding.iter().all(|st| *st == Status::GmeStale),
        "{holding:?}"
    );
    // Braking means slowing: horizontal speed at the outage's end is far below the start's.
    let speed_at = |t: f64| {
        log.rows
            .iter()
            .find(|r| r.t_s >= t)
            .map(|r| r.vel_mps.truncate().length())
            .expect("row")
    };
    assert!(speed_at(11.9) > 3.0 && speed_at(14.0) < 0.5 * speed_at(11.9));
    assert!(
        !status_in(16.0, 24.0).contains(&Status::RangeStale),
        "it recovers"
    );
    assert_eq!(failsafe_misses(&log), (0, None));
    assert!(in_windows(&log.scenario.sensor.outages_s, 13.0));
}

#[test]
fn a_collision_is_put_down_to_the_first_cause_that_fits() {
    let mut s = generate(Family::Intruders, 0)
        .expect("scene")
        .scenario(10.0);
    s.duration_s = 20.0;
    s.sensor.outages_s = vec![[5.0, 6.0]];
    s.follow.report_outages_s = vec![[12.0, 15.0]];
    let mut log = escapefield_sim::run(&s, PlannerKind::Follow).expect("run");
    let with = |log: &mut escapefield_sim::log::RunLog, t_s: f64, with: CollisionWith| {
        log.collision = Some(Collision {
            t_s,
            pos_m: DVec3::ZERO,
            with,
        });
        collision_cause(log, failsafe_misses(log).1)
    };
    let still = s
        .obstacles
        .iter()
        .position(|o| o.motion == escapefield_scenario::MotionCfg::Still);
    let mover = s
        .obstacles
        .iter()
        .position(|o| o.motion != escapefield_scenario::MotionCfg::Still)
        .expect("intruders move");
    // `follow` flies on through the outages: its failsafes still act (they
    // are the pilot's), so no step misses.
    assert_eq!(failsafe_misses(&log).0, 0);
    assert_eq!(
        with(&mut log, 5.5, CollisionWith::Obstacle(mover)),
        Some("sensor-outage")
    );
    assert_eq!(
        with(&mut log, 8.9, CollisionWith::Obstacle(mover)),
        Some("sensor-outage")
    );
    assert_eq!(
        with(&mut log, 16.0, CollisionWith::Obstacle(mover)),
        Some("gme-outage")
    );
    assert_eq!(
        with(&mut log, 10.0, CollisionWith::Obstacle(mover)),
        Some("mover")
    );
    assert_eq!(with(&mut log, 10.0, CollisionWith::Ground), Some("ground"));
    if let Some(i) = still {
        assert_eq!(
            with(&mut log, 10.0, CollisionWith::Obstacle(i)),
            Some("still-obstacle")
        );
    }
    // A step in the GME outage past its threshold that does not hold is a miss,
    // and a collision after it is the failsafe's.
    for r in log.rows.iter_mut().filter(|r| r.t_s > 15.2 && r.t_s < 15.5) {
        r.status = Status::Following;
    }
    log.scenario.follow.report_outages_s = vec![[12.0, 15.5]];
    let (misses, first) = failsafe_misses(&log);
    assert!(
        misses > 0 && first.is_some_and(|t| t > 15.1),
        "{misses} {first:?}"
    );
    assert_eq!(
        with(&mut log, 17.0, CollisionWith::Ground),
        Some("failsafe-missed")
    );
    log.collision = None;
    assert_eq!(collision_cause(&log, failsafe_misses(&log).1), None);
}
