//! When to start a side-step and how fast the drone may close in: the side-step
//! time with the acceleration to reach V_s (the correction of the paper's
//! `d1 <= a_m V_o / V_m`), and the braking cap along the travel axis (our addition).

use crate::planner::num::positive;

/// Time to move `dist_m` sideways starting at `start_speed_mps` toward the side,
/// accelerating at `accel_mps2` up to `speed_mps` and holding it, s.
///
/// With no acceleration limit (`accel_mps2` infinite) this is the paper's `L / V_m`;
/// from standing it is `L / V_s + V_s / (2 a)` once the side-step is long enough
/// to reach V_s, else `sqrt(2 L / a)`. 0 for no distance, infinite for no speed.
///
/// ```
/// use escapefield_onboard::planner::escape::side_step_time_s;
/// // The exp-1 box: 5.3 m at 5 m/s, 5 m/s^2: 5.3/5 + 5/10 = 1.56 s (the paper's 1.06 s + 0.5 s).
/// assert!((side_step_time_s(5.3, 0.0, 5.0, 5.0) - 1.56).abs() < 1e-12);
/// assert!((side_step_time_s(5.3, 0.0, 5.0, f64::INFINITY) - 1.06).abs() < 1e-12);
/// // A short one: 1.6 m at 5 m/s^2 never reaches 5 m/s: sqrt(2 * 1.6 / 5) = 0.8 s.
/// assert!((side_step_time_s(1.6, 0.0, 5.0, 5.0) - 0.8).abs() < 1e-12);
/// // Already moving sideways at 5 m/s: 5.3/5 s.
/// assert!((side_step_time_s(5.3, 5.0, 5.0, 5.0) - 1.06).abs() < 1e-12);
/// ```
pub fn side_step_time_s(dist_m: f64, start_speed_mps: f64, speed_mps: f64, accel_mps2: f64) -> f64 {
    if dist_m.is_nan() || dist_m <= 0.0 {
        return 0.0;
    }
    if !positive(speed_mps) || dist_m.is_infinite() {
        return f64::INFINITY;
    }
    let v = speed_mps;
    let u = if start_speed_mps.is_finite() {
        start_speed_mps.clamp(0.0, v)
    } else {
        0.0
    };
    if !positive(accel_mps2) {
        return if u > 0.0 { dist_m / u } else { f64::INFINITY };
    }
    if accel_mps2.is_infinite() {
        return dist_m / v;
    }
    let a = accel_mps2;
    let d_acc = (v * v - u * u) / (2.0 * a);
    if dist_m <= d_acc {
        ((u * u + 2.0 * a * dist_m).sqrt() - u) / a
    } else {
        (v - u) / a + (dist_m - d_acc) / v
    }
}

/// The largest speed from which the drone stops within `dist_m`, reacting after
/// `lag_s` and then braking at `decel_mps2`: `V lag + V^2 / (2 b) = dist`, m/s.
///
/// ```
/// use escapefield_onboard::planner::escape::stop_speed_mps;
/// // 20 m at 3 m/s^2, no lag: sqrt(2 * 3 * 20) = 10.95 m/s.
/// assert!((stop_speed_mps(20.0, 3.0, 0.0) - 120f64.sqrt()).abs() < 1e-12);
/// // With 0.5 s of lag: 3 (-0.5 + sqrt(0.25 + 40/3)) = 9.56 m/s.
/// assert!((stop_speed_mps(20.0, 3.0, 0.5) - 9.556_672_2).abs() < 1e-6);
/// assert_eq!(stop_speed_mps(-1.0, 3.0, 0.5), 0.0);
/// ```
pub fn stop_speed_mps(dist_m: f64, decel_mps2: f64, lag_s: f64) -> f64 {
    if !positive(dist_m) || !positive(decel_mps2) {
        return 0.0;
    }
    if dist_m.is_infinite() {
        return f64::INFINITY;
    }
    let b = decel_mps2;
    let lag = if lag_s.is_finite() {
        lag_s.max(0.0)
    } else {
        0.0
    };
    b * (-lag + (lag * lag + 2.0 * dist_m / b).sqrt())
}

/// The braking cap on the closing speed along the travel axis, m/s: the larger of
/// the speed at which a side-step of `side_step_time_s` still finishes before the
/// drone's sphere reaches the face `time_dist_m` ahead, and the speed from which
/// it can stop `stop_dist_m` ahead (see [`stop_speed_mps`]).
///
/// ```
/// use escapefield_onboard::planner::escape::speed_cap_mps;
/// // A 40 m-off wall whose side-step takes 6.8 s: 40/6.8 = 5.9 m/s to finish it,
/// // but stopping within 38.7 m at 3 m/s^2 allows 15.2 m/s: the cap is 15.2 m/s.
/// let cap = speed_cap_mps(40.0, 6.8, 38.7, 3.0, 0.0);
/// assert!((cap - (2.0f64 * 3.0 * 38.7).sqrt()).abs() < 1e-9);
/// ```
pub fn speed_cap_mps(
    time_dist_m: f64,
    side_step_time_s: f64,
    stop_dist_m: f64,
    decel_mps2: f64,
    lag_s: f64,
) -> f64 {
    let finish = if side_step_time_s > 0.0 && time_dist_m > 0.0 {
        time_dist_m / side_step_time_s
    } else if side_step_time_s <= 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    let finish = if finish.is_nan() { 0.0 } else { finish };
    finish.max(stop_speed_mps(stop_dist_m, decel_mps2, lag_s))
}

/// The time constant of a vehicle whose velocity follows a setpoint step from
/// `start_speed_mps` to `setpoint_mps` (s): its own lag `tau_s`, or longer when
/// the step is larger than `accel_mps2` allows within `tau_s`.
///
/// ```
/// use escapefield_onboard::planner::escape::lag_time_constant_s;
/// assert_eq!(lag_time_constant_s(5.0, 4.0, 0.5, 8.0), 0.5);   // a small step: the lag
/// assert_eq!(lag_time_constant_s(10.0, 0.0, 0.5, 8.0), 1.25); // 10 m/s at 8 m/s^2
/// ```
pub fn lag_time_constant_s(
    setpoint_mps: f64,
    start_speed_mps: f64,
    tau_s: f64,
    accel_mps2: f64,
) -> f64 {
    let tau = if tau_s.is_finite() {
        tau_s.max(0.0)
    } else {
        0.0
    };
    let step = (setpoint_mps - start_speed_mps).abs();
    if positive(accel_mps2) && step.is_finite() {
        tau.max(step / accel_mps2)
    } else {
        tau
    }
}

/// How far a vehicle moves in `t_s` along an axis when its velocity there
/// starts at `start_speed_mps` and follows the setpoint `setpoint_mps` as a first-order
/// lag of time constant `tau_s`: `c t + (u - c) tau (1 - exp(-t / tau))`, m.
///
/// ```
/// use escapefield_onboard::planner::escape::lagged_distance_m;
/// // From standing toward 5 m/s with tau 0.5 s: 1 s covers 5 - 2.5 (1 - e^-2) = 2.84 m.
/// let d = lagged_distance_m(5.0, 0.0, 0.5, 1.0);
/// assert!((d - (5.0 - 2.5 * (1.0 - (-2.0f64).exp()))).abs() < 1e-12);
/// assert_eq!(lagged_distance_m(5.0, 5.0, 0.5, 1.0), 5.0); // no lag at the setpoint
/// ```
pub fn lagged_distance_m(setpoint_mps: f64, start_speed_mps: f64, tau_s: f64, t_s: f64) -> f64 {
    if !positive(t_s) {
        return 0.0;
    }
    let k = if tau_s > 0.0 {
        tau_s * (1.0 - (-t_s / tau_s).exp())
    } else {
        0.0
    };
    setpoint_mps * t_s + (start_speed_mps - setpoint_mps) * k
}

/// The setpoint (m/s) with which such a vehicle ([`lagged_distance_m`], its time
/// constant from [`lag_time_constant_s`]) covers `dist_m` in exactly `t_s`,
/// starting at `start_speed_mps`; 0 for no distance, infinite for no time or
/// when no setpoint within 100 m/s of the start can do it (the acceleration
/// limit). May be below the start speed, or negative (coasting alone carries
/// the vehicle too far).
///
/// ```
/// use escapefield_onboard::planner::escape::{
///     lag_time_constant_s, lagged_distance_m, setpoint_to_cover_mps,
/// };
/// let c = setpoint_to_cover_mps(2.84, 0.0, 1.0, 0.5, 8.0);
/// let tau = lag_time_constant_s(c, 0.0, 0.5, 8.0);
/// assert!((lagged_distance_m(c, 0.0, tau, 1.0) - 2.84).abs() < 1e-6);
/// // 4 m in 1 s from standing at 8 m/s^2 is more than the acceleration allows.
/// assert_eq!(setpoint_to_cover_mps(4.1, 0.0, 1.0, 0.5, 8.0), f64::INFINITY);
/// ```
pub fn setpoint_to_cover_mps(
    dist_m: f64,
    start_speed_mps: f64,
    t_s: f64,
    tau_s: f64,
    accel_mps2: f64,
) -> f64 {
    if !positive(dist_m) {
        return 0.0;
    }
    if !positive(t_s) || dist_m.is_infinite() {
        return f64::INFINITY;
    }
    if t_s.is_infinite() {
        return 0.0;
    }
    let u = if start_speed_mps.is_finite() {
        start_speed_mps
    } else {
        0.0
    };
    let covered =
        |c: f64| lagged_distance_m(c, u, lag_time_constant_s(c, u, tau_s, accel_mps2), t_s);
    let (mut lo, mut hi) = (u - SETPOINT_SEARCH_MPS, u + SETPOINT_SEARCH_MPS);
    if covered(hi) < dist_m {
        return f64::INFINITY;
    }
    if covered(lo) >= dist_m {
        return lo;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if covered(mid) >= dist_m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// How far from the start speed [`setpoint_to_cover_mps`] looks, m/s.
const SETPOINT_SEARCH_MPS: f64 = 100.0;

/// The time (s) such a vehicle takes to cover `dist_m` with the setpoint
/// `setpoint_mps`, starting at `start_speed_mps` (see [`setpoint_to_cover_mps`]);
/// 0 for no distance, infinite when it never gets there (no positive setpoint).
///
/// ```
/// use escapefield_onboard::planner::escape::time_to_cover_s;
/// let t = time_to_cover_s(2.84, 0.0, 5.0, 0.5, 100.0);
/// assert!((t - 1.0).abs() < 1e-2);
/// assert_eq!(time_to_cover_s(1.0, 0.0, 0.0, 0.5, 8.0), f64::INFINITY);
/// ```
pub fn time_to_cover_s(
    dist_m: f64,
    start_speed_mps: f64,
    setpoint_mps: f64,
    tau_s: f64,
    accel_mps2: f64,
) -> f64 {
    if !positive(dist_m) {
        return 0.0;
    }
    if !positive(setpoint_mps) || !dist_m.is_finite() || !setpoint_mps.is_finite() {
        return f64::INFINITY;
    }
    let u = if start_speed_mps.is_finite() {
        start_speed_mps
    } else {
        0.0
    };
    let tau = lag_time_constant_s(setpoint_mps, u, tau_s, accel_mps2);
    // D(t) >= c t - |u - c| tau: the time is below (dist + |u - c| tau) / c.
    let (mut lo, mut hi) = (
        0.0,
        (dist_m + (u - setpoint_mps).abs() * tau) / setpoint_mps,
    );
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if lagged_distance_m(setpoint_mps, u, tau, mid) >= dist_m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}
