//! Push to the middle, not into the other wall (`repulsion_to_the_middle`,
//! our addition, off by default): the emergency repulsion's speed capped so
//! that it never pushes the drone past the middle between what it pushes
//! away from and what lies the other way.

use glam::DVec3;

use super::timing::stop_speed_mps;
use crate::planner::num::positive;

/// Views whose nearest point lies within about 84 degrees of the push count
/// as lying ahead of it ([`repulsion_to_the_middle_mps`]).
const MIDDLE_MIN_COS: f64 = 0.1;

/// The summed repulsion `fr_mps` (m/s) with its speed capped so that it never
/// pushes the drone past the middle between what it pushes away from and
/// what lies the other way (`[planner.escape] repulsion_to_the_middle`):
/// `surfaces` gives, per view, the unit direction from the drone toward its
/// nearest point and its clearance from the collision sphere (m). Along the
/// push `n`, the room is the nearest view ahead of it, measured along `n` to
/// the plane of its nearest point (`clear / (toward·n)`, for views with
/// `toward·n` > 0.1), and the drone is to stop within half of that room less
/// the clearance to the nearest view behind it (`toward·n < 0`): reacting
/// after `lag_s`, then braking at `decel_mps2` ([`stop_speed_mps`]). Where
/// nothing lies ahead of the push, or for a non-finite surface or a
/// deceleration that is not positive and finite, `fr_mps` is returned as it
/// is (so a finite `fr_mps` gives a finite push, never longer than it).
///
/// ```
/// use escapefield_onboard::planner::escape::repulsion_to_the_middle_mps;
/// use glam::DVec3;
/// // In a gap, 0.1 m from the left wall's surface and 2.4 m from the right
/// // one's: pushed right at 7 m/s, it may go only as fast as stops it
/// // 1.15 m on (0.5 s lag, 3 m/s^2): 1.52 m/s.
/// let walls = [(DVec3::Y, 0.1), (-DVec3::Y, 2.4)];
/// let f = repulsion_to_the_middle_mps(DVec3::new(0.0, -7.0, 0.0), walls, 0.5, 3.0);
/// assert!((f.y + 1.525).abs() < 0.01 && f.x == 0.0);
/// // Nothing on the right: the push is the paper's.
/// let f = repulsion_to_the_middle_mps(DVec3::new(0.0, -7.0, 0.0), [(DVec3::Y, 0.1)], 0.5, 3.0);
/// assert_eq!(f, DVec3::new(0.0, -7.0, 0.0));
/// ```
pub fn repulsion_to_the_middle_mps(
    fr_mps: DVec3,
    surfaces: impl IntoIterator<Item = (DVec3, f64)>,
    lag_s: f64,
    decel_mps2: f64,
) -> DVec3 {
    let speed = fr_mps.length();
    if !positive(speed) || !speed.is_finite() || !positive(decel_mps2) || !decel_mps2.is_finite() {
        return fr_mps;
    }
    let n = fr_mps / speed;
    let mut room_m = f64::INFINITY;
    let mut behind_m = f64::INFINITY;
    for (toward, clear_m) in surfaces {
        let c = toward.dot(n);
        if !c.is_finite() || !clear_m.is_finite() {
            continue;
        }
        if c > MIDDLE_MIN_COS {
            room_m = room_m.min(clear_m.max(0.0) / c);
        } else if c < 0.0 {
            behind_m = behind_m.min(clear_m.max(0.0));
        }
    }
    if !room_m.is_finite() {
        return fr_mps;
    }
    let behind_m = if behind_m.is_finite() { behind_m } else { 0.0 };
    let cap = stop_speed_mps(0.5 * (room_m - behind_m), decel_mps2, lag_s);
    if cap < speed {
        n * cap
    } else {
        fr_mps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-finite surfaces, lags and decelerations never make the push to
    /// the middle NaN or longer than the paper's; a drone past the middle
    /// is not pushed on.
    #[test]
    fn the_push_to_the_middle_is_finite_and_never_longer_than_the_papers() {
        let fr = DVec3::new(0.0, -7.0, 0.0);
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 0.0, 1e300];
        for &clear in &bad {
            for &lag in &bad {
                for &decel in &bad {
                    let walls = [
                        (DVec3::Y, 0.1),
                        (-DVec3::Y, clear),
                        (DVec3::new(f64::NAN, 0.0, 0.0), 1.0),
                    ];
                    let f = repulsion_to_the_middle_mps(fr, walls, lag, decel);
                    assert!(f.is_finite(), "{clear} {lag} {decel}: {f}");
                    assert!(
                        f.length() <= fr.length() + 1e-12,
                        "{clear} {lag} {decel}: {f}"
                    );
                }
            }
        }
        // Nearer the other wall than the one pushed from: no push on.
        let past = [(DVec3::Y, 0.8), (-DVec3::Y, 0.5)];
        assert_eq!(repulsion_to_the_middle_mps(fr, past, 0.5, 3.0), DVec3::ZERO);
    }
}
