//! A diverged run is reported as its own outcome (issue 12).

mod common;

use escapefield_eval::{compute_metrics, summary_text};
use escapefield_sim::log::{DivergedQuantity, Divergence};
use glam::DVec3;

#[test]
fn a_diverged_run_is_reported_diverged_and_not_completed() {
    let mut log = common::straight_log();
    log.divergence = Some(Divergence {
        t_s: 12.5,
        quantity: DivergedQuantity::Position,
        last_pos_m: DVec3::new(130.0, 0.0, 10.0),
    });
    let m = compute_metrics(&log);
    assert_eq!(m.outcome, "diverged");
    assert!(!m.completed);
    assert!(m.diverged);
    assert_eq!(m.diverged_s, Some(12.5));
    assert_eq!(m.diverged_quantity.as_deref(), Some("position"));
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(json["outcome"], "diverged");
    assert_eq!(json["completed"], false);
    let summary = summary_text(&log, &m);
    assert!(
        summary.contains("FAILED: simulation diverged: non-finite position at 12.500 s"),
        "{summary}"
    );
    assert!(!summary.contains("COMPLETED"), "{summary}");
}

#[test]
fn a_finite_run_keeps_its_outcome() {
    let m = compute_metrics(&common::straight_log());
    assert_eq!(m.outcome, "completed");
    assert!(m.completed && !m.diverged);
    assert_eq!(m.diverged_s, None);
}
