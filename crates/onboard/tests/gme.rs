//! The GME estimator on the paper's report stream (a position every 0.3 s).

use std::f64::consts::{FRAC_PI_2, PI};

use escapefield_onboard::gme::{GmeEstimate, GmeEstimator, GmeEstimatorConfig, GmeReport};
use glam::DVec3;

mod noise_support;
use noise_support::Noise;

const PERIOD_S: f64 = 0.3;

fn report(t_s: f64, x: f64, y: f64) -> GmeReport {
    GmeReport {
        t_s,
        pos_m: DVec3::new(x, y, 0.0),
    }
}

fn angle_err(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

fn fresh() -> GmeEstimator {
    GmeEstimator::new(GmeEstimatorConfig::default())
}

#[test]
fn invalid_before_the_first_report() {
    let e = fresh().estimate(1.0);
    assert!(!e.valid);
    assert!(e.stale);
    assert!(e.pos_m.is_finite() && e.vel_mps.is_finite() && e.heading_rad.is_finite());
}

#[test]
fn settles_within_half_a_metre_per_second_after_1_5_s_at_20_mps() {
    let mut est = fresh();
    // Reports at 0, 0.3, ..., 1.5 s of a GME at 20 m/s along +x.
    for k in 0..=5 {
        let t = PERIOD_S * k as f64;
        est.push(report(t, 5.0 + 20.0 * t, 0.0));
    }
    let e = est.estimate(1.5);
    eprintln!(
        "20 m/s after 1.5 s: velocity error {} m/s",
        (e.vel_mps - DVec3::new(20.0, 0.0, 0.0)).length()
    );
    assert!(e.valid && !e.stale);
    assert!(
        (e.vel_mps - DVec3::new(20.0, 0.0, 0.0)).length() < 0.5,
        "{:?}",
        e.vel_mps
    );
    assert!((e.pos_m.x - 35.0).abs() < 0.1, "{:?}", e.pos_m);
    assert!(e.heading_rad.abs() < 0.01);
}

#[test]
fn extrapolates_between_reports() {
    let mut est = fresh();
    for k in 0..=10 {
        let t = PERIOD_S * k as f64;
        est.push(report(t, 10.0 * t, 0.0));
    }
    // 0.2 s after the last fix (x = 30) the GME is at x = 32.
    let e = est.estimate(3.2);
    assert!((e.pos_m.x - 32.0).abs() < 0.05, "{:?}", e.pos_m);
    assert!((e.age_s - 0.2).abs() < 1e-9);
}

/// A GME at 20 m/s along +x that turns sharply to +y at t = 6 s (x = 120).
fn turn_pos(t: f64) -> (f64, f64) {
    if t <= 6.0 {
        (20.0 * t, 0.0)
    } else {
        (120.0, 20.0 * (t - 6.0))
    }
}

#[test]
fn tracks_a_sharp_90_degree_turn_within_2_s() {
    let mut est = fresh();
    let mut worst_after_2s: f64 = 0.0;
    for k in 0..=60 {
        let t = PERIOD_S * k as f64;
        let (x, y) = turn_pos(t);
        est.push(report(t, x, y));
        let e = est.estimate(t);
        if t >= 8.0 {
            worst_after_2s = worst_after_2s.max(angle_err(e.heading_rad, FRAC_PI_2));
            assert!(
                (e.vel_mps - DVec3::new(0.0, 20.0, 0.0)).length() < 1.5,
                "t {t}: {:?}",
                e.vel_mps
            );
        }
    }
    eprintln!(
        "sharp turn: worst heading error from 2 s after: {} deg",
        worst_after_2s.to_degrees()
    );
    // Heading within 5 degrees of north from 2 s after the corner on.
    assert!(
        worst_after_2s < 5f64.to_radians(),
        "{}",
        worst_after_2s.to_degrees()
    );
}

#[test]
fn follows_a_rounded_turn_within_10_degrees() {
    // 10 m/s on a circle of radius 40 m: 2.5 m/s^2 sideways, within the
    // scenario's 3 m/s^2 GME limit (a quarter turn takes 6.3 s).
    let mut est = fresh();
    let (v, r) = (10.0, 40.0);
    let mut worst: f64 = 0.0;
    for k in 0..=80 {
        let t = PERIOD_S * k as f64;
        let phi = v * t / r;
        est.push(report(t, r * phi.sin(), r * (1.0 - phi.cos())));
        let e = est.estimate(t);
        if t >= 1.5 {
            worst = worst.max(angle_err(e.heading_rad, phi));
        }
    }
    assert!(
        worst < 10f64.to_radians(),
        "worst {} deg",
        worst.to_degrees()
    );
}

#[test]
fn stale_once_the_newest_fix_is_older_than_3_s() {
    let mut est = fresh();
    for k in 0..=10 {
        let t = PERIOD_S * k as f64;
        est.push(report(t, 10.0 * t, 0.0));
    }
    // Newest fix at 3.0 s.
    assert!(!est.estimate(5.9).stale);
    assert!(est.estimate(6.1).stale);
    // Extrapolation stops after 3 s: x = 30 + 10 * 3.
    let e = est.estimate(100.0);
    assert!((e.pos_m.x - 60.0).abs() < 0.2, "{:?}", e.pos_m);
    assert!(e.pos_m.is_finite());
}

#[test]
fn noisy_reports_keep_the_heading_within_10_degrees_at_10_mps() {
    let mut noise = Noise(0x5eed_1234);
    let mut est = fresh();
    let mut worst: f64 = 0.0;
    let mut sum_sq = 0.0;
    let mut n = 0;
    for k in 0..=400 {
        let t = PERIOD_S * k as f64;
        est.push(report(
            t,
            10.0 * t + 0.5 * noise.normal(),
            0.5 * noise.normal(),
        ));
        // The planner asks between reports too.
        for dt in [0.0, 0.05, 0.15, 0.25] {
            let e: GmeEstimate = est.estimate(t + dt);
            if t >= 3.0 {
                let err = angle_err(e.heading_rad, 0.0);
                worst = worst.max(err);
                sum_sq += err * err;
                n += 1;
            }
        }
    }
    let rms_deg = (sum_sq / n as f64).sqrt().to_degrees();
    eprintln!(
        "noisy 10 m/s: worst {} deg, rms {rms_deg} deg",
        worst.to_degrees()
    );
    assert!(
        worst < 10f64.to_radians(),
        "worst {} deg, rms {rms_deg} deg",
        worst.to_degrees()
    );
}

#[test]
fn heading_is_kept_while_slower_than_half_a_metre_per_second() {
    let mut est = fresh();
    // North at 5 m/s for 3 s, then stopped at y = 15.
    for k in 0..=40 {
        let t = PERIOD_S * k as f64;
        let y = if t <= 3.0 { 5.0 * t } else { 15.0 };
        est.push(report(t, 0.0, y));
    }
    let e = est.estimate(12.0);
    assert!(e.vel_mps.length() < 0.5, "{:?}", e.vel_mps);
    assert!(
        angle_err(e.heading_rad, FRAC_PI_2) < 0.05,
        "{}",
        e.heading_rad
    );
}

#[test]
fn late_duplicated_and_invalid_reports_give_the_in_order_estimate() {
    let reports: Vec<GmeReport> = (0..=12)
        .map(|k| {
            let t = PERIOD_S * k as f64;
            report(t, 8.0 * t, 2.0 * t)
        })
        .collect();
    let mut in_order = fresh();
    for r in &reports {
        in_order.push(*r);
    }
    let mut shuffled = fresh();
    // Every third report arrives one report late, every report twice, plus junk.
    let mut order: Vec<usize> = (0..reports.len()).collect();
    for k in (1..order.len()).step_by(3) {
        order.swap(k - 1, k);
    }
    for &k in &order {
        shuffled.push(reports[k]);
        shuffled.push(reports[k]);
        shuffled.push(report(f64::NAN, 1.0, 1.0));
        shuffled.push(report(reports[k].t_s + 0.1, f64::INFINITY, 0.0));
    }
    let (a, b) = (in_order.estimate(3.7), shuffled.estimate(3.7));
    assert!(
        (a.pos_m - b.pos_m).length() < 1e-9,
        "{:?} vs {:?}",
        a.pos_m,
        b.pos_m
    );
    assert!((a.vel_mps - b.vel_mps).length() < 1e-9);
    assert_eq!(a.heading_rad, b.heading_rad);
}

#[test]
fn a_nan_query_time_gives_a_finite_estimate() {
    let mut est = fresh();
    est.push(report(0.0, 1.0, 2.0));
    est.push(report(0.3, 2.0, 2.0));
    let e = est.estimate(f64::NAN);
    assert!(e.t_s.is_finite() && e.pos_m.is_finite() && e.age_s.is_finite());
}

/// Reports every 0.3 s of a GME driving east at `v` m/s, with `p(t)` its position.
fn reports_of(p: impl Fn(f64) -> DVec3, n: usize) -> Vec<GmeReport> {
    (0..n)
        .map(|k| {
            let t = 0.3 * k as f64;
            GmeReport {
                t_s: t,
                pos_m: p(t),
            }
        })
        .collect()
}

#[test]
fn a_report_30_m_off_is_set_aside_and_the_estimate_stays_on_the_gme() {
    let truth = |t: f64| DVec3::new(15.0 * t, 0.0, 0.0);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    for (k, mut r) in reports_of(truth, 20).into_iter().enumerate() {
        if k == 12 {
            r.pos_m += DVec3::new(0.0, 30.0, 0.0);
        }
        est.push(r);
    }
    assert_eq!(est.outliers(), 1);
    let t = 0.3 * 19.0;
    let e = est.estimate(t);
    assert!((e.pos_m - truth(t)).length() < 0.5, "{:?}", e.pos_m);
    // With the gate off, the same report drags the estimate.
    let mut off = GmeEstimator::new(GmeEstimatorConfig {
        outlier_gate_min_m: 0.0,
        ..GmeEstimatorConfig::default()
    });
    let mut worst: f64 = 0.0;
    for (k, mut r) in reports_of(truth, 20).into_iter().enumerate() {
        if k == 12 {
            r.pos_m += DVec3::new(0.0, 30.0, 0.0);
        }
        off.push(r);
        worst = worst.max((off.estimate(r.t_s).pos_m - truth(r.t_s)).length());
    }
    assert_eq!(off.outliers(), 0);
    assert!(worst > 10.0, "pulled {worst} m");
}

#[test]
fn a_square_corner_at_20_mps_is_not_taken_for_an_outlier() {
    // East at 20 m/s, then at t = 3 s straight north at 20 m/s.
    let truth = |t: f64| {
        if t <= 3.0 {
            DVec3::new(20.0 * t, 0.0, 0.0)
        } else {
            DVec3::new(60.0, 20.0 * (t - 3.0), 0.0)
        }
    };
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    for r in reports_of(truth, 25) {
        est.push(r);
    }
    assert_eq!(est.outliers(), 0);
}

#[test]
fn a_gme_that_really_jumped_is_followed_after_three_agreeing_reports() {
    // A position source that re-localises 50 m north at t = 3 s.
    let truth = |t: f64| DVec3::new(10.0 * t, if t >= 3.0 { 50.0 } else { 0.0 }, 0.0);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    for r in reports_of(truth, 10) {
        est.push(r);
    }
    let before = est.estimate(2.7);
    assert!(before.pos_m.y.abs() < 0.5);
    for r in reports_of(truth, 14).into_iter().skip(10) {
        est.push(r);
    }
    assert_eq!(est.outliers(), 3, "set aside until three agree");
    let e = est.estimate(3.9);
    assert!((e.pos_m - truth(3.9)).length() < 2.0, "{:?}", e.pos_m);
    assert!(!e.stale);
}

/// A flood of reports that agree with nothing is set aside, however long.
#[test]
fn a_flood_of_reports_that_agree_with_nothing_is_set_aside() {
    let truth = |t: f64| DVec3::new(10.0 * t, 0.0, 0.0);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    for r in reports_of(truth, 10) {
        est.push(r);
    }
    // 900 reports 1 ms apart, 100 m off the GME on alternate sides.
    for k in 0..900 {
        let t = 2.7 + 0.001 * (k + 1) as f64;
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        est.push(GmeReport {
            t_s: t,
            pos_m: truth(t) + DVec3::new(0.0, 100.0 * side, 0.0),
        });
    }
    assert_eq!(est.outliers(), 900);
    let e = est.estimate(3.6);
    assert!((e.pos_m - truth(3.6)).length() < 0.5, "{:?}", e.pos_m);
}

/// After a gap (a report outage) the gate widens with the GME's possible
/// acceleration but stays closed: junk 500 m off is set aside 2 s after the
/// last report taken, while the GME itself, which drove on and braked
/// meanwhile, is taken again after a 3 s outage.
#[test]
fn after_a_gap_the_gate_widens_but_stays_closed() {
    let truth = |t: f64| DVec3::new(15.0 * t, 0.0, 0.0);
    let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
    for r in reports_of(truth, 10) {
        est.push(r);
    }
    // 2 s after the last report (t = 2.7): junk 500 m to the side.
    for k in 0..5 {
        let t = 4.7 + 0.3 * k as f64;
        est.push(GmeReport {
            t_s: t,
            pos_m: truth(t) + DVec3::new(0.0, 500.0 + 97.0 * k as f64, 0.0),
        });
    }
    assert_eq!(est.outliers(), 5);
    // The GME braked at 3 m/s^2 from 15 m/s during a 3 s outage.
    let braked = |t: f64| {
        let d = t - 2.7;
        DVec3::new(truth(2.7).x + 15.0 * d - 1.5 * d * d, 0.0, 0.0)
    };
    est.push(GmeReport {
        t_s: 5.7,
        pos_m: braked(5.7),
    });
    assert_eq!(
        est.outliers(),
        5,
        "the GME itself is taken after the outage"
    );
    let e = est.estimate(5.7);
    assert!((e.pos_m - braked(5.7)).length() < 3.0, "{:?}", e.pos_m);
    // With an infinite acceleration the gate opens after a gap, as before.
    let mut open = GmeEstimator::new(GmeEstimatorConfig {
        outlier_gate_accel_mps2: f64::INFINITY,
        ..GmeEstimatorConfig::default()
    });
    for r in reports_of(truth, 10) {
        open.push(r);
    }
    open.push(GmeReport {
        t_s: 4.7,
        pos_m: truth(4.7) + DVec3::new(0.0, 500.0, 0.0),
    });
    assert_eq!(open.outliers(), 0);
}
