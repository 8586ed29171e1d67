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
