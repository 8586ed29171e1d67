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
        rb.planner_step_us = ra.planner_step_us; // wall time, the one column that may differ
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
