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

/// The sideways speed a side-step of `dist_m` needs to finish within `time_s`,
/// starting at `start_speed_mps` toward the side and accelerating at
/// `accel_mps2`: never below `min_speed_mps` (V_m, the paper's speed), never
/// above `max_speed_mps`, m/s.
///
/// It is the smallest V with [`side_step_time_s`]`(dist, u, V, a) <= time_s`:
/// `V = a (t + u/a - sqrt((t + u/a)^2 - 2 (L + u^2/(2a)) / a))`. When even a
/// side-step that only accelerates cannot finish in time, it is the speed such
/// a side-step reaches at the goal, `sqrt(u^2 + 2 a L)` (a higher one would
/// not come sooner): the braking cap then makes up the difference.
///
/// ```
/// use escapefield_onboard::planner::escape::{side_step_time_s, urgent_speed_mps};
/// // 5.8 m in 3 s from standing at 8 m/s^2: V_m = 5 m/s does it (1.47 s).
/// assert_eq!(urgent_speed_mps(5.8, 0.0, 8.0, 3.0, 5.0, 25.0), 5.0);
/// // In 1.3 s it takes 6.5 m/s ...
/// let v = urgent_speed_mps(5.8, 0.0, 8.0, 1.3, 5.0, 25.0);
/// assert!((side_step_time_s(5.8, 0.0, v, 8.0) - 1.3).abs() < 1e-9);
/// assert!((v - 6.480_816).abs() < 1e-6);
/// // ... and no speed does it in 1.1 s: the one reached accelerating all the way, 9.6 m/s.
/// let v = urgent_speed_mps(5.8, 0.0, 8.0, 1.1, 5.0, 25.0);
/// assert!((v - (2.0f64 * 8.0 * 5.8).sqrt()).abs() < 1e-9);
/// ```
pub fn urgent_speed_mps(
    dist_m: f64,
    start_speed_mps: f64,
    accel_mps2: f64,
    time_s: f64,
    min_speed_mps: f64,
    max_speed_mps: f64,
) -> f64 {
    let v_min = if min_speed_mps.is_finite() {
        min_speed_mps.max(0.0)
    } else {
        0.0
    };
    let v_max = if max_speed_mps.is_finite() {
        max_speed_mps.max(v_min)
    } else {
        v_min
    };
    if !(dist_m > 0.0) || !dist_m.is_finite() || !positive(accel_mps2) || accel_mps2.is_infinite() {
        return v_min;
    }
    let a = accel_mps2;
    let u = if start_speed_mps.is_finite() {
        start_speed_mps.clamp(0.0, v_max)
    } else {
        0.0
    };
    if side_step_time_s(dist_m, u, v_min, a) <= time_s {
        return v_min;
    }
    // The speed an accelerate-only side-step reaches at the goal.
    let v_reach = (u * u + 2.0 * a * dist_m).sqrt();
    let t = if time_s.is_finite() { time_s } else { 0.0 };
    let b = t + u / a;
    let disc = b * b - 2.0 * (dist_m + u * u / (2.0 * a)) / a;
    let v = if disc >= 0.0 && t > 0.0 {
        (a * (b - disc.sqrt())).min(v_reach)
    } else {
        v_reach
    };
    v.clamp(v_min, v_max)
}
