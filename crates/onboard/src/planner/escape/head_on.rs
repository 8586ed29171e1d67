//! The head-on side-step in force, one cycle: how fast it goes (faster than
//! V_m when the time left before the face is short), the magnitude of its
//! force (Eq. 3, case 1, with the look-ahead and a floor that keeps it on
//! time) and the braking cap it asks for.
//!
//! The vehicle is modelled as in [`super::timing`]: its velocity toward the
//! side follows the setpoint as a first-order lag of time constant
//! `brake_lag_s` (longer for a step larger than the acceleration allows).

use super::cases::head_on_mps;
use super::side::{fastest_side_speed, side_speed};
use super::timing::{lag_time_constant_s, setpoint_to_cover_mps, speed_cap_mps, time_to_cover_s};
use super::EscapeParams;
use crate::planner::num::positive;
use crate::planner::Side;
use crate::types::VehicleLimits;

/// Where the drone stands to the obstacle of the head-on escape in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct HeadOnState {
    /// The side taken.
    pub side: Side,
    /// L: distance toward the side to the goal line, m.
    pub remaining_m: f64,
    /// The drone's speed toward the side, m/s.
    pub side_speed_mps: f64,
    /// a: along-axis distance to the face in the corridor, m (infinite if none ahead).
    pub face_m: f64,
    /// Closing speed along the travel axis, m/s.
    pub closing_mps: f64,
}

/// What the head-on escape in force does this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct HeadOnStep {
    /// Magnitude of the escape force toward the side, m/s.
    pub force_mps: f64,
    /// The side-step speed it counts on (V_s, or more when urgent), m/s.
    pub speed_mps: f64,
    /// The braking cap on the closing speed, m/s (`None`: no cap).
    pub cap_mps: Option<f64>,
}

/// One cycle of the head-on escape in force (see the module documentation).
///
/// The side-step has to come within a quarter of d0 of the goal line
/// (`to_clear = L - goal_margin_m - d0/4`) before the drone's sphere comes
/// within d0 of the face, `t_room` from now at the present closing speed. The
/// setpoint that does it ([`setpoint_to_cover_mps`]) sets the speed, between
/// V_s and `urgent_speed_factor` V_s (horizontally; vertically the climb or
/// descent speed is a hard limit), and is a floor of the force; above it the
/// force is Eq. 3's `V (1 - exp(-c9 L'))` with the look-ahead `L' = L - u
/// min(brake_lag_s, t_face)`. If even that speed cannot make it, the braking
/// cap is the larger of the closing speed that gives the side-step its time
/// ([`time_to_cover_s`]) and the one from which the drone can still stop d0
/// before the face ([`speed_cap_mps`]).
pub(super) fn head_on_step(
    p: &EscapeParams,
    lim: &VehicleLimits,
    st: &HeadOnState,
    decel_mps2: f64,
) -> HeadOnStep {
    let (r, d0) = (lim.radius_m, lim.clearance_m);
    let (v_s, accel) = side_speed(lim, st.side);
    let tau = p.brake_lag_s.max(0.0);
    let to_clear = st.remaining_m - p.goal_margin_m - 0.25 * d0;
    let ahead = st.face_m.is_finite() && st.face_m > 0.0 && positive(st.closing_mps);
    let room = st.face_m - r - d0;
    let t_room = if ahead {
        room / st.closing_mps
    } else {
        f64::INFINITY
    };
    let t_face = if ahead {
        (st.face_m - r).max(0.0) / st.closing_mps
    } else {
        f64::INFINITY
    };
    let (v_max, _) = fastest_side_speed(lim, p, st.side);
    let u = if st.side_speed_mps.is_finite() {
        st.side_speed_mps
    } else {
        0.0
    };
    let needed = if to_clear > 0.0 {
        setpoint_to_cover_mps(to_clear, u, t_room, tau, accel)
    } else {
        0.0
    };
    let speed = if needed.is_nan() {
        v_s
    } else {
        needed.clamp(v_s, v_max)
    };
    // What the present speed toward the side still carries the drone once the
    // setpoint drops (the vehicle slowing at `accel`, after its lag), but never
    // beyond the face: the force winds down before the goal line, not after it.
    let u_toward = u.max(0.0);
    let coast = u_toward * lag_time_constant_s(0.0, u_toward, tau, accel).min(t_face);
    let floor = if needed.is_nan() {
        0.0
    } else {
        needed.clamp(0.0, speed)
    };
    let force_mps = head_on_mps(st.remaining_m - coast, speed, p.c9_per_m).max(floor);
    let cap_mps = (p.braking && ahead && to_clear > 0.0).then(|| {
        let t_need = time_to_cover_s(to_clear, u, speed, tau, accel);
        speed_cap_mps(room, t_need, room, decel_mps2, p.brake_lag_s)
    });
    HeadOnStep {
        force_mps,
        speed_mps: speed,
        cap_mps,
    }
}
