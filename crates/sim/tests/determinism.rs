//! The same scenario and seed, run twice, give the same log.

mod common;

use escapefield_onboard::planner::PlannerKind;

#[test]
fn same_scenario_and_seed_give_identical_logs() {
    let mut s = common::load("paper/exp3-intruder.toml");
    s.duration_s = 15.0;
    s.sensor.noise_std_m = 0.02;
    s.sensor.dropout = 0.05;
    s.follow.report_noise_m = 0.3;
    s.follow.report_loss = 0.1;
    s.wind.gust_std_mps = 1.0;
    let a = escapefield_sim::run(&s, PlannerKind::Escape).expect("run a");
    let b = escapefield_sim::run(&s, PlannerKind::Escape).expect("run b");
    assert_eq!(a.rows.len(), b.rows.len());
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        let mut rb = rb.clone();
        rb.planner_step_us = ra.planner_step_us; // wall and CPU time, the columns that may differ
        rb.planner_cpu_us = ra.planner_cpu_us;
        assert_eq!(ra, &rb);
    }
    assert_eq!(a.collision, b.collision);
}

#[test]
fn a_different_seed_changes_a_noisy_run() {
    let mut s = common::load("paper/exp3-intruder.toml");
    s.duration_s = 8.0;
    s.follow.report_noise_m = 0.3;
    let a = escapefield_sim::run(&s, PlannerKind::Follow).expect("run a");
    s.seed += 1;
    let b = escapefield_sim::run(&s, PlannerKind::Follow).expect("run b");
    assert!(a.rows.iter().zip(&b.rows).any(|(x, y)| x.pos_m != y.pos_m));
}

#[test]
fn a_recorded_run_flies_the_same_as_an_unrecorded_one_and_records_every_row() {
    let mut s = common::load("paper/exp3-intruder.toml");
    s.duration_s = 10.0;
    s.follow.report_loss = 0.2;
    let plain = escapefield_sim::run(&s, PlannerKind::Escape).expect("run");
    let recorded = escapefield_sim::run_recorded(&s, PlannerKind::Escape).expect("recorded");
    assert!(plain.recording.is_none());
    assert_eq!(plain.rows.len(), recorded.rows.len());
    for (a, b) in plain.rows.iter().zip(&recorded.rows) {
        let mut b = b.clone();
        b.planner_step_us = a.planner_step_us;
        b.planner_cpu_us = a.planner_cpu_us;
        assert_eq!(a, &b);
    }
    let rec = recorded.recording.expect("a recording");
    assert_eq!(rec.attitudes.len(), recorded.rows.len());
    assert_eq!(rec.gme_estimates.len(), recorded.rows.len());
    // 10 Hz scans over 10 s, the first at t = 0.
    assert_eq!(rec.scans.len(), 101);
    assert!(rec.scans.iter().any(|s| !s.hits_body_m.is_empty()));
    let range_m = s.sensor.range_m as f32 + 0.01;
    for scan in &rec.scans {
        for p in &scan.hits_body_m {
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            assert!(r <= range_m, "a hit {r} m from the sensor");
        }
    }
    // Reports every 0.3 s, a fifth of them lost, each after its fix.
    assert!(
        rec.reports.len() > 15 && rec.reports.len() < 34,
        "{}",
        rec.reports.len()
    );
    assert!(rec.reports.iter().all(|r| r.t_arrival_s >= r.t_fix_s));
}
