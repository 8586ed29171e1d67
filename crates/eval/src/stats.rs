//! The one percentile definition of the project (the run metrics and the
//! benchmark's summary both use it): linear interpolation between order
//! statistics, the default of numpy and R (type 7).

/// The `p`-th percentile (0 to 100, clamped) of `values`, in their unit,
/// linear between order statistics: the value at rank `p / 100 · (n - 1)` of
/// the sorted values, interpolated between its two neighbours. NaN values
/// are ignored; `None` if none are left.
///
/// ```
/// use escapefield_eval::stats::percentile;
/// assert_eq!(percentile(&[3.0, 1.0, 2.0], 50.0), Some(2.0));
/// assert_eq!(percentile(&[0.0, 10.0], 5.0), Some(0.5));
/// assert_eq!(percentile(&[], 50.0), None);
/// ```
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = (p.clamp(0.0, 100.0) / 100.0) * (v.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    let frac = rank - lo as f64;
    Some(v[lo] + (v[hi] - v[lo]) * frac)
}

/// The median (the 50th [`percentile`]) of `values`, in their unit; `None` if
/// there are none.
///
/// ```
/// use escapefield_eval::stats::median;
/// assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
/// ```
pub fn median(values: &[f64]) -> Option<f64> {
    percentile(values, 50.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ends_are_the_smallest_and_the_largest_value() {
        let v = [5.0, -1.0, 7.0, 2.0];
        assert_eq!(percentile(&v, 0.0), Some(-1.0));
        assert_eq!(percentile(&v, 100.0), Some(7.0));
        assert_eq!(percentile(&v, 250.0), Some(7.0));
    }

    #[test]
    fn nan_values_are_left_out() {
        assert_eq!(percentile(&[f64::NAN, 1.0, 3.0], 50.0), Some(2.0));
        assert_eq!(percentile(&[f64::NAN], 50.0), None);
    }

    #[test]
    fn the_99th_of_1_to_100_lies_between_99_and_100() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let p99 = percentile(&v, 99.0).unwrap_or(f64::NAN);
        assert!((p99 - 99.01).abs() < 1e-9, "{p99}");
    }
}
