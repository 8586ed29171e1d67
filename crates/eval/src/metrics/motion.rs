//! Motion statistics on sampled signals: reversals, jerk, percentiles.

use glam::DVec3;

use crate::stats::percentile;

/// Speed a velocity component must exceed on both sides of a sign change for
/// the change to count as a reversal, m/s.
pub const REVERSAL_THRESHOLD_MPS: f64 = 0.3;

/// Reversals of a sampled velocity component (m/s): sign changes that have
/// exceeded `threshold_mps` in magnitude on both sides of the change (a
/// hysteresis count: values within the threshold do not end an excursion).
///
/// ```
/// use escapefield_eval::metrics::motion::count_reversals;
/// // a side-step to the right and back: one reversal
/// assert_eq!(count_reversals(&[0.0, -5.0, -5.0, 0.0, 5.0, 5.0, 0.0], 0.3), 1);
/// // a wobble within the threshold does not count
/// assert_eq!(count_reversals(&[0.2, -0.2, 0.25, -0.1], 0.3), 0);
/// ```
pub fn count_reversals(values: &[f64], threshold_mps: f64) -> u32 {
    let mut last_sign = 0i8;
    let mut count = 0u32;
    for &v in values {
        let sign = if v > threshold_mps {
            1
        } else if v < -threshold_mps {
            -1
        } else {
            0
        };
        if sign != 0 {
            if last_sign != 0 && sign != last_sign {
                count += 1;
            }
            last_sign = sign;
        }
    }
    count
}

/// RMS of the jerk (m/s³) of velocities `vel_mps` sampled at times `t_s`, by
/// finite differences: acceleration between consecutive samples, jerk between
/// consecutive accelerations. 0 with fewer than three samples; pairs of
/// samples without a time step are skipped.
///
/// ```
/// use escapefield_eval::metrics::motion::jerk_rms;
/// use glam::DVec3;
/// // v = t^2/2 along x: constant jerk 1 m/s^3
/// let t: Vec<f64> = (0..10).map(|k| k as f64 * 0.1).collect();
/// let v: Vec<DVec3> = t.iter().map(|t| DVec3::new(t * t / 2.0, 0.0, 0.0)).collect();
/// assert!((jerk_rms(&t, &v) - 1.0).abs() < 1e-9);
/// ```
pub fn jerk_rms(t_s: &[f64], vel_mps: &[DVec3]) -> f64 {
    let n = t_s.len().min(vel_mps.len());
    // accelerations at the midpoints of the samples
    let mut acc: Vec<(f64, DVec3)> = Vec::with_capacity(n);
    for k in 1..n {
        let dt = t_s[k] - t_s[k - 1];
        if dt > 0.0 {
            acc.push((
                0.5 * (t_s[k] + t_s[k - 1]),
                (vel_mps[k] - vel_mps[k - 1]) / dt,
            ));
        }
    }
    let mut sum = 0.0;
    let mut count = 0usize;
    for k in 1..acc.len() {
        let dt = acc[k].0 - acc[k - 1].0;
        if dt > 0.0 {
            sum += ((acc[k].1 - acc[k - 1].1) / dt).length_squared();
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// The median and the 99th percentile of the finite values, in their unit
/// (the project's one [`percentile`], linear between order statistics); (0, 0)
/// without any.
///
/// ```
/// use escapefield_eval::metrics::motion::median_p99;
/// let v: Vec<f64> = (1..=100).map(f64::from).collect();
/// let (median, p99) = median_p99(&v);
/// assert_eq!(median, 50.5);
/// assert!((p99 - 99.01).abs() < 1e-9);
/// ```
pub fn median_p99(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    match (percentile(&v, 50.0), percentile(&v, 99.0)) {
        (Some(median), Some(p99)) => (median, p99),
        _ => (0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zig_zag_of_four_legs_has_three_reversals() {
        let v = [1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, 0.0];
        assert_eq!(count_reversals(&v, REVERSAL_THRESHOLD_MPS), 3);
    }

    #[test]
    fn a_pause_between_opposite_moves_still_counts_one() {
        let v = [-2.0, 0.0, 0.0, 0.1, 2.0];
        assert_eq!(count_reversals(&v, REVERSAL_THRESHOLD_MPS), 1);
    }

    #[test]
    fn constant_velocity_has_no_jerk() {
        let t: Vec<f64> = (0..5).map(|k| k as f64 * 0.05).collect();
        let v = vec![DVec3::new(10.0, 0.0, 0.0); 5];
        assert_eq!(jerk_rms(&t, &v), 0.0);
    }
}
