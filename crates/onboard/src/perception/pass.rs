//! Moving obstacles where they will be while the drone passes them: each
//! mover is replaced by copies of itself swept across the travel axis over
//! the time the drone is level with it, so that the escape's corridor test
//! and side choice see the predicted geometry (pass behind a crosser, not
//! into its path), not the geometry of this instant.

use std::borrow::Cow;

use glam::DVec3;

use super::TrackedObstacle;
use crate::follow::FollowFrame;

/// Obstacles slower than this count as still (they are left as they are), m/s.
pub const MOVER_MIN_SPEED_MPS: f64 = 0.5;

/// Whether an obstacle moving at `vel_mps` (world, m/s) is a mover: a finite
/// velocity of at least [`MOVER_MIN_SPEED_MPS`].
pub fn is_mover(vel_mps: DVec3) -> bool {
    vel_mps.is_finite() && vel_mps.length() >= MOVER_MIN_SPEED_MPS
}

/// How the pass prediction is bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassPrediction {
    /// The farthest ahead a mover is predicted, s (beyond it, the estimate of
    /// where it goes is not trusted: the sweep ends there).
    pub horizon_s: f64,
    /// Added to the pass interval at both ends (the drone's lag in reaching
    /// the speed it is predicted at, and the velocity estimate's error), s.
    pub time_margin_s: f64,
    /// The largest number of copies of one mover.
    pub max_copies: usize,
}

impl Default for PassPrediction {
    fn default() -> Self {
        PassPrediction {
            horizon_s: 4.0,
            time_margin_s: 0.5,
            max_copies: 16,
        }
    }
}

/// The interval of time from now, `[t1, t2]` in s, during which an obstacle
/// spanning `[lo_m, hi_m]` along the travel axis (from the drone's centre)
/// lies within `w_m` of the drone along it, when the drone gains on it at
/// `gain_mps` along the axis; `None` when that never happens.
///
/// ```
/// use escapefield_onboard::perception::level_interval_s;
/// // 20 m to 22 m ahead, 1.3 m of corridor half-width, gaining at 10 m/s.
/// let (t1, t2) = level_interval_s(20.0, 22.0, 1.3, 10.0).unwrap();
/// assert!((t1 - 1.87).abs() < 1e-12 && (t2 - 2.33).abs() < 1e-12);
/// // Behind and falling back: never level.
/// assert_eq!(level_interval_s(-10.0, -8.0, 1.3, 10.0), None);
/// ```
pub fn level_interval_s(lo_m: f64, hi_m: f64, w_m: f64, gain_mps: f64) -> Option<(f64, f64)> {
    // The obstacle's along-axis span relative to the drone at time t is
    // [lo - g t, hi - g t]; level while lo - g t <= w and hi - g t >= -w.
    const STILL_MPS: f64 = 1e-6;
    let (a, b) = if gain_mps.abs() < STILL_MPS {
        if lo_m <= w_m && hi_m >= -w_m {
            (0.0, f64::INFINITY)
        } else {
            return None;
        }
    } else if gain_mps > 0.0 {
        ((lo_m - w_m) / gain_mps, (hi_m + w_m) / gain_mps)
    } else {
        ((hi_m + w_m) / gain_mps, (lo_m - w_m) / gain_mps)
    };
    let a = a.max(0.0);
    (b >= a && a.is_finite()).then_some((a, b))
}

/// `obstacles` with every mover (speed at least [`MOVER_MIN_SPEED_MPS`])
/// replaced by copies of itself, all with its id and velocity, moved from
/// where its track was at its `t_s` to where it will be at `t_now_s + t`,
/// except along `frame.e_par` (the along-axis motion is the closing speed's),
/// for times `t` spread over the interval in which the drone, at
/// `drone_vel_mps`, is level with it (within `w_m` along the axis,
/// [`level_interval_s`]), widened by `time_margin_s` and cut at
/// `horizon_s`; copies lie at most `w_m` apart so that the escape's
/// description groups them into one view. A mover never level with the drone
/// is only brought to `t_now_s`. Still obstacles are kept as they are; with
/// none moving the input is returned unchanged (borrowed).
pub fn swept_while_passing<'a>(
    obstacles: &'a [TrackedObstacle],
    t_now_s: f64,
    drone_m: DVec3,
    drone_vel_mps: DVec3,
    frame: &FollowFrame,
    w_m: f64,
    cfg: &PassPrediction,
) -> Cow<'a, [TrackedObstacle]> {
    let moving = |o: &TrackedObstacle| is_mover(o.vel_mps);
    let usable = drone_m.is_finite()
        && drone_vel_mps.is_finite()
        && t_now_s.is_finite()
        && frame.e_par.is_finite();
    if !usable || !obstacles.iter().any(moving) {
        return Cow::Borrowed(obstacles);
    }
    let horizon_s = cfg.horizon_s.max(0.0);
    let mut out = Vec::with_capacity(obstacles.len() + 4);
    for o in obstacles {
        if !moving(o) {
            out.push(o.clone());
            continue;
        }
        let since_s = if o.t_s.is_finite() {
            (t_now_s - o.t_s).clamp(0.0, horizon_s)
        } else {
            0.0
        };
        let now = o.shifted(o.vel_mps * since_s);
        let Some((lo, hi)) = now.aabb() else {
            out.push(now);
            continue;
        };
        let (lo_m, hi_m) = along_span_m(lo, hi, drone_m, frame);
        let gain_mps = (drone_vel_mps - o.vel_mps).dot(frame.e_par);
        let Some((t1, t2)) = level_interval_s(lo_m, hi_m, w_m, gain_mps) else {
            out.push(now);
            continue;
        };
        let t1 = (t1 - cfg.time_margin_s).clamp(0.0, horizon_s);
        let t2 = (t2 + cfg.time_margin_s).clamp(0.0, horizon_s);
        let across_mps = o.vel_mps - frame.e_par * o.vel_mps.dot(frame.e_par);
        let sweep_m = across_mps.length() * (t2 - t1);
        let spacing_m = w_m.max(0.1);
        let copies = ((sweep_m / spacing_m).ceil() as usize + 1).clamp(1, cfg.max_copies.max(1));
        for k in 0..copies {
            let t = if copies == 1 {
                t1
            } else {
                t1 + (t2 - t1) * k as f64 / (copies - 1) as f64
            };
            out.push(now.shifted(across_mps * t));
        }
    }
    Cow::Owned(out)
}

/// The along-axis span of the box `[lo, hi]` from `drone_m`, m (its corners
/// projected on `frame.e_par`).
fn along_span_m(lo: DVec3, hi: DVec3, drone_m: DVec3, frame: &FollowFrame) -> (f64, f64) {
    let mut span = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..8 {
        let c = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let x = (c - drone_m).dot(frame.e_par);
        span = (span.0.min(x), span.1.max(x));
    }
    span
}
