//! The magnitudes of Eq. 3's three cases, m/s. Their directions (along `±e_perp`
//! or `±e_z`) are set by the escape law.

use crate::planner::attraction::exp_sat;
use crate::planner::num::{below, positive};

/// Case 1, head-on: `V_s (1 - exp(-c9 L))` while `L > 0`, else 0; m/s, toward the chosen side.
///
/// `remaining_m` is L, the sideways distance still to go to the virtual goal
/// point beyond the obstacle's far edge; `side_speed_mps` is k6 = V_s, the
/// speed the side-step counts on (V_m sideways, the climb or descent speed
/// vertically); `c9_per_m` in 1/m. The force falls to zero at the goal line and
/// stays zero beyond it (the paper: F_s is zero once the clearance exceeds d0),
/// so the drone is never pulled back toward the obstacle. An unknown (infinite)
/// L gives the full V_s.
///
/// ```
/// use escapefield_onboard::planner::escape::head_on_mps;
/// // 5.3 m to go at V_m = 5 m/s, c9 = 0.5/m: 5 (1 - e^-2.65) = 4.647 m/s.
/// assert!((head_on_mps(5.3, 5.0, 0.5) - 4.646_74).abs() < 1e-5);
/// assert_eq!(head_on_mps(0.0, 5.0, 0.5), 0.0);  // on the goal line: no force
/// assert_eq!(head_on_mps(-0.5, 5.0, 0.5), 0.0); // beyond it: none either
/// ```
pub fn head_on_mps(remaining_m: f64, side_speed_mps: f64, c9_per_m: f64) -> f64 {
    if !positive(remaining_m) {
        return 0.0;
    }
    if remaining_m.is_infinite() {
        return side_speed_mps;
    }
    side_speed_mps * exp_sat(remaining_m, c9_per_m)
}

/// Case 2, sideways: `k7 (1 - exp(-c10 |d0 + r - s|))` while the path passes the
/// obstacle's nearest point at `s = d1 sin(beta1)` (`path_offset_m`, from the
/// drone's centre) closer than `reach_m = d0 + r_drone`; else 0. m/s, away from the obstacle.
///
/// ```
/// use escapefield_onboard::planner::escape::sideways_mps;
/// // Passing 0.8 m from the centre with d0 + r = 1.3 m: 2 (1 - e^-0.5) = 0.787 m/s.
/// assert!((sideways_mps(0.8, 1.3, 2.0, 1.0) - 0.786_938_7).abs() < 1e-6);
/// assert_eq!(sideways_mps(1.5, 1.3, 2.0, 1.0), 0.0); // 1.2 m of clearance > d0
/// ```
pub fn sideways_mps(path_offset_m: f64, reach_m: f64, k7_mps: f64, c10_per_m: f64) -> f64 {
    if !below(path_offset_m, reach_m) {
        return 0.0;
    }
    k7_mps * exp_sat(reach_m - path_offset_m.max(0.0), c10_per_m)
}

/// Case 3, abeam: `k9 (1 - exp(-c12 (d0 - clearance))) (1 + k8 (1 - exp(-c11 |V_o|)))`
/// while the obstacle is abeam with a `clearance_m` (from the collision sphere)
/// below `d0_m`; else 0. m/s, away from the obstacle. `closing_mps` is V_o.
///
/// ```
/// use escapefield_onboard::planner::escape::abeam_mps;
/// // 0.5 m inside d0 = 1 m, c12 = 2/m, k9 = 2 m/s, not closing: 2 (1 - e^-1) = 1.264 m/s.
/// assert!((abeam_mps(0.5, 1.0, 0.0, 2.0, 1.0, 0.5, 2.0) - 1.264_241_1).abs() < 1e-6);
/// // An intruder closing at 2 m/s, k8 = 1, c11 = 0.5 s/m: times (1 + 1 - e^-1) = 2.063 m/s.
/// assert!((abeam_mps(0.5, 1.0, 2.0, 2.0, 1.0, 0.5, 2.0) - 2.063_393_9).abs() < 1e-6);
/// assert_eq!(abeam_mps(1.0, 1.0, 3.0, 2.0, 1.0, 0.5, 2.0), 0.0); // at d0: nothing
/// ```
pub fn abeam_mps(
    clearance_m: f64,
    d0_m: f64,
    closing_mps: f64,
    k9_mps: f64,
    k8: f64,
    c11_s_per_m: f64,
    c12_per_m: f64,
) -> f64 {
    if !below(clearance_m, d0_m) {
        return 0.0;
    }
    let depth = d0_m - clearance_m.max(0.0);
    let v = if closing_mps.is_finite() {
        closing_mps.abs()
    } else {
        0.0
    };
    k9_mps * exp_sat(depth, c12_per_m) * (1.0 + k8 * exp_sat(v, c11_s_per_m))
}
