//! The range every planner constant may take (a `[planner.NAME]` table is
//! refused outside it, naming the key). The bounds are wide: they keep out
//! what has no physical meaning (a negative gain, time or distance; a
//! fraction above one) and what would make a step's work unbounded, not
//! what tuning might want.

/// Largest gain in m/s (a force of Eqs. 1 to 3; four times the vehicle's 25 m/s).
pub const MAX_SPEED_GAIN_MPS: f64 = 100.0;
/// Largest rate constant (1/m, s/m, 1/s) or dimensionless gain.
pub const MAX_CONSTANT: f64 = 100.0;
/// Largest distance constant, m.
pub const MAX_DISTANCE_M: f64 = 1000.0;
/// Largest time constant, s.
pub const MAX_TIME_S: f64 = 60.0;

/// A planner's constants with the ranges they may take.
pub trait CheckedParams {
    /// `Err` naming the first constant outside its range ("field `NAME`: ...").
    fn check(&self) -> Result<(), String>;
}

/// `x` within `lo..=hi` (finite), else an error naming `field`.
///
/// ```
/// use escapefield_onboard::planner::bounds::within;
/// assert!(within("k7_mps", 2.0, 0.0, 100.0).is_ok());
/// let e = within("k7_mps", -5.0, 0.0, 100.0).unwrap_err();
/// assert!(e.starts_with("field `k7_mps`: must be within 0 to 100"));
/// ```
pub fn within(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), String> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(())
    } else {
        Err(format!(
            "field `{field}`: must be within {lo} to {hi}, got {x}"
        ))
    }
}

/// `x` above 0 and at most `hi` (finite), else an error naming `field`.
///
/// ```
/// use escapefield_onboard::planner::bounds::positive_up_to;
/// assert!(positive_up_to("rho0_m", 6.0, 1000.0).is_ok());
/// assert!(positive_up_to("rho0_m", 0.0, 1000.0).is_err());
/// ```
pub fn positive_up_to(field: &str, x: f64, hi: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 && x <= hi {
        Ok(())
    } else {
        Err(format!(
            "field `{field}`: must be above 0 and at most {hi}, got {x}"
        ))
    }
}

/// A nested table's error under its own key: "field `outer`: `inner` ...".
pub fn nested(outer: &str, r: Result<(), String>) -> Result<(), String> {
    r.map_err(|e| match e.strip_prefix("field ") {
        Some(rest) => format!("field `{outer}`: {rest}"),
        None => format!("field `{outer}`: {e}"),
    })
}

/// A speed gain, m/s: `0..=MAX_SPEED_GAIN_MPS`.
pub fn speed_gain(field: &str, x: f64) -> Result<(), String> {
    within(field, x, 0.0, MAX_SPEED_GAIN_MPS)
}

/// A rate constant or dimensionless gain: `0..=MAX_CONSTANT`.
pub fn constant(field: &str, x: f64) -> Result<(), String> {
    within(field, x, 0.0, MAX_CONSTANT)
}

/// A distance, m: `0..=MAX_DISTANCE_M`.
pub fn distance(field: &str, x: f64) -> Result<(), String> {
    within(field, x, 0.0, MAX_DISTANCE_M)
}

/// A time, s: `0..=MAX_TIME_S`.
pub fn time(field: &str, x: f64) -> Result<(), String> {
    within(field, x, 0.0, MAX_TIME_S)
}

/// An angle, rad: `0..=pi`.
pub fn angle(field: &str, x: f64) -> Result<(), String> {
    within(field, x, 0.0, std::f64::consts::PI)
}
