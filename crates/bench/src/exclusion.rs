//! Scenes no planner could fly without losing the GME: the offline optimum,
//! flown at the vehicle's limits, falls more than 50 m behind the follow point.
//!
//! The model is optimistic on purpose (so that only scenes that are truly
//! out of reach are set apart): the drone flies the shortest path with no
//! acceleration limit, each stretch as fast as the horizontal speed limit and
//! the climb and descent limits allow, from the end of an ideal climb (at the
//! climb speed) on; it waits wherever going on would take it ahead of its
//! follow point along the follow track. Its progress is the time of the
//! nearest point of the follow track; while it is not waiting, how far it
//! has fallen behind is the distance from the follow point of that time to
//! the follow point now,
//! checked from 20 s after the climb on, as the run's `gme_lost` is. (Not the
//! distance to the optimum itself: where the optimum cuts a corner it runs up
//! to the corridor's width away from the road by choice, not by need.)

use escapefield_onboard::follow::follow_point;
use escapefield_scenario::Scenario;
use escapefield_world::gme::Gme;
use glam::DVec3;

/// The GME counts as lost beyond this distance, m (as in the run's metrics).
pub const LOST_DISTANCE_M: f64 = 50.0;
/// ... from this long after the climb on, s.
pub const LOST_AFTER_CLIMB_S: f64 = 20.0;

/// Time step of the model, s.
const DT_S: f64 = 0.05;
/// Spacing of the follow-track samples the progress is measured on, s.
const TRACK_DT_S: f64 = 0.1;
/// Spacing of the points along the optimum, m.
const PATH_STEP_M: f64 = 0.5;

/// What the model found for one scene at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagCheck {
    /// Largest distance the model drone fell behind its follow point in the checked window, m.
    pub max_lag_m: f64,
    /// Whether that exceeds [`LOST_DISTANCE_M`]: the scene is reported apart.
    pub excluded: bool,
}

/// Flies the optimum `path_m` (from the start after the climb to the end) in
/// `scenario` at the vehicle's limits, and measures how far behind it falls.
pub fn optimum_lag(scenario: &Scenario, path_m: &[DVec3]) -> LagCheck {
    let d = &scenario.drone;
    let gme = Gme::from_scenario(scenario);
    let offset = scenario.follow.offset_m;
    let follow = |t: f64| {
        let s = gme.state(t);
        follow_point(s.pos_m, s.heading_rad, offset)
    };
    let t_end = scenario.duration_s;
    let track: Vec<DVec3> = (0..=(t_end / TRACK_DT_S).ceil() as usize)
        .map(|k| follow(k as f64 * TRACK_DT_S))
        .collect();
    // The optimum in short steps, each with its time at the limits and the
    // follow-track time of its nearest track point (its progress).
    let mut pts = vec![path_m.first().copied().unwrap_or(DVec3::ZERO)];
    for w in path_m.windows(2) {
        let n = (w[0].distance(w[1]) / PATH_STEP_M).ceil().max(1.0) as usize;
        pts.extend((1..=n).map(|k| w[0].lerp(w[1], k as f64 / n as f64)));
    }
    let step_s: Vec<f64> = pts
        .windows(2)
        .map(|w| {
            let dv = w[1] - w[0];
            let h = dv.truncate().length() / d.max_speed_mps.max(1e-3);
            let v = if dv.z >= 0.0 {
                dv.z / d.climb_speed_mps.max(1e-3)
            } else {
                -dv.z / d.descent_speed_mps.max(1e-3)
            };
            h.max(v)
        })
        .collect();
    let progress_s: Vec<f64> = pts
        .iter()
        .map(|p| {
            let (k, _) = track
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |best, (k, q)| {
                    let dd = q.distance_squared(*p);
                    if dd < best.1 {
                        (k, dd)
                    } else {
                        best
                    }
                });
            k as f64 * TRACK_DT_S
        })
        .collect();
    let t_climb = (d.min_altitude_m - d.start.z).max(0.0) / d.climb_speed_mps.max(1e-3);
    let check_from = t_climb + LOST_AFTER_CLIMB_S;
    let (mut j, mut credit, mut t) = (0usize, 0.0f64, t_climb);
    let mut max_lag: f64 = 0.0;
    while t <= t_end {
        credit += DT_S;
        while j + 1 < pts.len() && progress_s[j + 1] <= t + 1e-9 && step_s[j] <= credit {
            credit -= step_s[j];
            j += 1;
        }
        let waiting = j + 1 < pts.len() && progress_s[j + 1] > t + 1e-9;
        if waiting {
            credit = credit.min(DT_S); // waiting for the follow point: no time banked
        }
        // Waiting, it is not behind (its next point is still ahead of the follow point).
        if t >= check_from && !waiting && progress_s[j] < t {
            max_lag = max_lag.max(follow(progress_s[j]).distance(follow(t)));
        }
        t += DT_S;
    }
    LagCheck {
        max_lag_m: max_lag,
        excluded: max_lag > LOST_DISTANCE_M,
    }
}
