//! Eq. 2, the exponential repulsion: `F_r = n_o k4 exp(-c7 |q_o|) (1 + k5 g(V_o))`
//! within an influence distance of the collision sphere (d0 for the escape
//! planner's emergency repulsion, farther for D-APF), with
//! `g(V_o) = 1 - exp(-c8 V_o)` while closing (`V_o > 0`), else 0.
//!
//! Reading (docs/method.md): the exponential is shifted and scaled so that the
//! force is `k4` at contact and falls continuously to 0 at the influence
//! distance, where the paper's form jumps from `k4 exp(-c7 d0)` to 0.

use glam::DVec3;
use serde::Deserialize;

use super::attraction::exp_sat;
use super::num::{below, positive};

/// The constants of Eq. 2 (a `repulsion` sub-table of a planner's table).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RepulsionParams {
    /// k4: the largest repulsion (at contact, not closing), m/s.
    pub k4_mps: f64,
    /// c7: distance constant, 1/m.
    pub c7_per_m: f64,
    /// k5: the extra share while closing in fast, dimensionless (the force reaches `k4 (1 + k5)`).
    pub k5: f64,
    /// c8: closing-speed constant, s/m.
    pub c8_s_per_m: f64,
}

impl Default for RepulsionParams {
    /// The escape planner's emergency repulsion: 10 m/s at contact (twice V_m, "large"),
    /// c7 = 2/m (half of it left 0.35 m inside d0), k5 = 1, c8 = 0.5 s/m
    /// (two thirds of the extra at 2 m/s of closing speed).
    fn default() -> Self {
        RepulsionParams {
            k4_mps: 10.0,
            c7_per_m: 2.0,
            k5: 1.0,
            c8_s_per_m: 0.5,
        }
    }
}

/// The magnitude of Eq. 2, m/s, for a `clearance_m` from the collision sphere
/// (m, negative inside), an `influence_m` within which it acts (m) and a closing
/// speed `closing_mps` (m/s, positive approaching). 0 outside the influence
/// distance or for non-finite input.
///
/// ```
/// use escapefield_onboard::planner::{repulsion_magnitude_mps, RepulsionParams};
/// let p = RepulsionParams::default(); // k4 10, c7 2, k5 1, c8 0.5
/// // Half-way into d0 = 1 m, not closing: 10 (e^-1 - e^-2) / (1 - e^-2) = 2.690 m/s.
/// let f = repulsion_magnitude_mps(0.5, 1.0, 0.0, &p);
/// assert!((f - 2.689_414_2).abs() < 1e-6);
/// // Closing at 2 m/s: times (1 + 1 - e^-1) = 1.632: 4.390 m/s.
/// let f = repulsion_magnitude_mps(0.5, 1.0, 2.0, &p);
/// assert!((f - 4.389_448_2).abs() < 1e-6);
/// assert_eq!(repulsion_magnitude_mps(1.0, 1.0, 5.0, &p), 0.0);
/// ```
pub fn repulsion_magnitude_mps(
    clearance_m: f64,
    influence_m: f64,
    closing_mps: f64,
    p: &RepulsionParams,
) -> f64 {
    if !below(clearance_m, influence_m) || !positive(influence_m) || !influence_m.is_finite() {
        return 0.0;
    }
    let x = clearance_m.max(0.0);
    let c = p.c7_per_m.max(0.0);
    let far = (-c * influence_m).exp();
    let base = if 1.0 - far > 1e-9 {
        ((-c * x).exp() - far) / (1.0 - far)
    } else {
        1.0 - x / influence_m
    };
    let g = if closing_mps > 0.0 {
        exp_sat(closing_mps, p.c8_s_per_m)
    } else {
        0.0
    };
    let f = p.k4_mps * base * (1.0 + p.k5 * g);
    if f.is_finite() {
        f.max(0.0)
    } else {
        0.0
    }
}

/// The summed repulsion `fr_mps` (m/s) with its speed capped so that it never
/// pushes the drone past the middle between what it pushes away from and
/// what lies the other way (our addition, `[planner.escape]
/// repulsion_to_the_middle`): `surfaces` gives, per view, the unit direction
/// from the drone toward its nearest point and its clearance from the
/// collision sphere (m). Along the push `n`, the room is the nearest view
/// ahead of it, measured along `n` to the plane of its nearest point
/// (`clear / (toward·n)`, for views with `toward·n` > 0.1), and the drone is
/// to stop within half of that room less the clearance to the nearest view
/// behind it (`toward·n < 0`): reacting after `lag_s`, then braking at
/// `decel_mps2`. Where nothing lies ahead of the push, or for a non-finite
/// surface, lag or deceleration, `fr_mps` is returned as it is (so a finite
/// `fr_mps` gives a finite push, never longer than it).
///
/// ```
/// use escapefield_onboard::planner::repulsion_to_the_middle_mps;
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
    if !positive(speed) || !speed.is_finite() {
        return fr_mps;
    }
    let n = fr_mps / speed;
    let cap = middle_speed_cap_mps(n, surfaces, lag_s, decel_mps2);
    if cap < speed {
        n * cap
    } else {
        fr_mps
    }
}

/// The speed (m/s) along the unit push `n` from which the drone stops
/// half-way between the nearest of `surfaces` behind it and the nearest
/// ahead of it ([`repulsion_to_the_middle_mps`]); infinite where nothing
/// lies ahead, or for non-finite input. Never NaN.
fn middle_speed_cap_mps(
    n: DVec3,
    surfaces: impl IntoIterator<Item = (DVec3, f64)>,
    lag_s: f64,
    decel_mps2: f64,
) -> f64 {
    if !n.is_finite() || !positive(decel_mps2) || !decel_mps2.is_finite() {
        return f64::INFINITY;
    }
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
        return f64::INFINITY;
    }
    let behind_m = if behind_m.is_finite() { behind_m } else { 0.0 };
    let half_m = 0.5 * (room_m - behind_m);
    if !positive(half_m) {
        return 0.0;
    }
    // v lag + v^2 / (2 b) = half.
    let lag = if lag_s.is_finite() {
        lag_s.max(0.0)
    } else {
        0.0
    };
    let b = decel_mps2;
    b * ((lag * lag + 2.0 * half_m / b).sqrt() - lag)
}

/// Views whose nearest point lies within about 84 degrees of the push count
/// as lying ahead of it ([`repulsion_to_the_middle_mps`]).
const MIDDLE_MIN_COS: f64 = 0.1;

/// The unit vector from an obstacle's nearest surface point `nearest_m` to the
/// drone's centre `drone_m` (n_o); `fallback` when they coincide or are not finite.
pub fn away_unit(drone_m: DVec3, nearest_m: DVec3, fallback: DVec3) -> DVec3 {
    let d = drone_m - nearest_m;
    let n = d.length();
    if n.is_finite() && n > 1e-9 {
        d / n
    } else {
        fallback
    }
}

/// The closing speed of the drone (velocity `drone_vel_mps`) on an obstacle moving at
/// `obstacle_vel_mps`, along the unit direction `toward_obstacle` from the drone to it, m/s
/// (positive approaching); 0 for non-finite input.
///
/// ```
/// use escapefield_onboard::planner::closing_speed_mps;
/// use glam::DVec3;
/// // Drone at 5 m/s east, intruder at 3 m/s west, straight ahead: closing at 8 m/s.
/// let v = closing_speed_mps(DVec3::new(5.0, 0.0, 0.0), DVec3::new(-3.0, 0.0, 0.0), DVec3::X);
/// assert_eq!(v, 8.0);
/// ```
pub fn closing_speed_mps(
    drone_vel_mps: DVec3,
    obstacle_vel_mps: DVec3,
    toward_obstacle: DVec3,
) -> f64 {
    let v = (drone_vel_mps - obstacle_vel_mps).dot(toward_obstacle);
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

impl crate::planner::bounds::CheckedParams for RepulsionParams {
    /// `k4_mps` 0 to 100 m/s, the other constants 0 to 100.
    fn check(&self) -> Result<(), String> {
        use crate::planner::bounds::{constant, speed_gain};
        speed_gain("k4_mps", self.k4_mps)?;
        constant("c7_per_m", self.c7_per_m)?;
        constant("k5", self.k5)?;
        constant("c8_s_per_m", self.c8_s_per_m)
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
