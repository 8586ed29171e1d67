//! Number formatting shared by the claims and the tables.

/// A length with two decimals and its unit, never `-0.00 m`.
///
/// ```
/// assert_eq!(escapefield_report::fmt::m(5.306), "5.31 m");
/// assert_eq!(escapefield_report::fmt::m(-0.001), "0.00 m");
/// ```
pub fn m(x_m: f64) -> String {
    format!("{} m", num2(x_m))
}

/// A length as [`m`], or `none` when there is none.
pub fn opt_m(x_m: Option<f64>) -> String {
    x_m.map_or_else(|| "none".to_string(), m)
}

/// A number with two decimals, never `-0.00`; `n/a` for a non-finite one.
pub fn num2(x: f64) -> String {
    if !x.is_finite() {
        "n/a".to_string()
    } else if x.abs() < 0.005 {
        "0.00".to_string()
    } else {
        format!("{x:.2}")
    }
}
