//! Comparisons that read plainly and are false for NaN.

/// `x > 0` (false for NaN).
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// `a < b` (false when either is NaN).
pub(crate) fn below(a: f64, b: f64) -> bool {
    a < b
}
