//! The side an escape takes: the one among left, right, over and under that
//! clears soonest (method.md's reading of the paper's smallest-alpha rule).

use glam::DVec3;

use super::timing::side_step_time_s;
use super::EscapeParams;
use crate::follow::FollowFrame;
use crate::perception::{Edge, SideEdges};
use crate::planner::limiter::VERTICAL_ACCEL_MPS2;
use crate::planner::num::positive;
use crate::planner::Side;
use crate::types::VehicleLimits;

/// A side the drone could take around an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideOption {
    /// The side.
    pub side: Side,
    /// L: sideways distance to the virtual goal point `d0 + r_drone` beyond the far edge, m.
    pub dist_m: f64,
    /// V_s: the speed the side-step counts on, m/s.
    pub speed_mps: f64,
    /// The acceleration it counts on to reach V_s, m/s^2.
    pub accel_mps2: f64,
    /// Time to side-step L from standing ([`side_step_time_s`]), s.
    pub time_s: f64,
}

/// The far edge of `edges` on `side` (`None` for `Side::None`).
pub fn edge_of(edges: &SideEdges, side: Side) -> Option<Edge> {
    match side {
        Side::Left => Some(edges.left),
        Side::Right => Some(edges.right),
        Side::Over => Some(edges.over),
        Side::Under => Some(edges.under),
        Side::None => None,
    }
}

/// The world unit vector of `side` in `frame` (zero for `Side::None`).
pub fn side_dir(frame: &FollowFrame, side: Side) -> DVec3 {
    match side {
        Side::Left => frame.e_perp,
        Side::Right => -frame.e_perp,
        Side::Over => frame.e_z,
        Side::Under => -frame.e_z,
        Side::None => DVec3::ZERO,
    }
}

/// Whether `side` is horizontal (left or right).
pub fn is_horizontal(side: Side) -> bool {
    matches!(side, Side::Left | Side::Right)
}

/// V_s and the acceleration a side-step on `side` counts on, (m/s, m/s^2).
pub fn side_speed(limits: &VehicleLimits, side: Side) -> (f64, f64) {
    match side {
        Side::Left | Side::Right => (limits.sideways_speed_mps, limits.max_accel_mps2),
        Side::Over => (limits.climb_speed_mps, VERTICAL_ACCEL_MPS2),
        Side::Under => (limits.descent_speed_mps, VERTICAL_ACCEL_MPS2),
        Side::None => (0.0, 0.0),
    }
}

/// The option of one side, if it is possible: its edge known (finite), its
/// speed positive, and, vertically, the goal within the altitude band. The goal
/// lies `d0 + r_drone + goal_margin_m` beyond the far edge.
pub fn side_option(
    edges: &SideEdges,
    side: Side,
    drone_z_m: f64,
    limits: &VehicleLimits,
    goal_margin_m: f64,
) -> Option<SideOption> {
    let edge = edge_of(edges, side)?;
    if !edge.offset_m.is_finite() {
        return None;
    }
    let dist_m = (edge.offset_m + limits.clearance_m + limits.radius_m + goal_margin_m).max(0.0);
    let ok_band = match side {
        Side::Over => drone_z_m + dist_m <= limits.max_altitude_m,
        Side::Under => drone_z_m - dist_m >= limits.min_altitude_m,
        _ => true,
    };
    let (speed_mps, accel_mps2) = side_speed(limits, side);
    if !ok_band || !positive(speed_mps) {
        return None;
    }
    Some(SideOption {
        side,
        dist_m,
        speed_mps,
        accel_mps2,
        time_s: side_step_time_s(dist_m, 0.0, speed_mps, accel_mps2),
    })
}

/// The side that clears soonest (smallest side-step time; with no acceleration
/// limit that is `L_s / V_s`), or `None` when no side is possible. Ties go, in
/// this order, to right, left, over, under (an exact left/right tie goes right,
/// as the paper's `alpha1 >= alpha2` does).
///
/// ```
/// use escapefield_onboard::perception::{Edge, SideEdges};
/// use escapefield_onboard::planner::escape::choose_side;
/// use escapefield_onboard::planner::Side;
/// use escapefield_onboard::types::VehicleLimits;
/// let e = |o: f64| Edge { offset_m: o, alpha_rad: 0.0 };
/// // The exp-1 box seen from (x, 0, 10): y from -4 to 10, top 15, on the ground.
/// let edges = SideEdges { left: e(10.0), right: e(4.0), over: e(5.0), under: e(10.0) };
/// let best = choose_side(&edges, 10.0, &VehicleLimits::default(), 0.0).unwrap();
/// assert_eq!(best.side, Side::Right);
/// assert!((best.dist_m - 5.3).abs() < 1e-12); // 4 + d0 1 + r 0.3
/// ```
pub fn choose_side(
    edges: &SideEdges,
    drone_z_m: f64,
    limits: &VehicleLimits,
    goal_margin_m: f64,
) -> Option<SideOption> {
    let mut best: Option<SideOption> = None;
    for side in [Side::Right, Side::Left, Side::Over, Side::Under] {
        if let Some(o) = side_option(edges, side, drone_z_m, limits, goal_margin_m) {
            if best.is_none_or(|b| o.time_s < b.time_s) {
                best = Some(o);
            }
        }
    }
    best
}

/// What the side choice knows of one view whose far edges may be partly unknown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideChoice {
    /// The side that clears soonest among those whose far edge is known.
    pub best: Option<SideOption>,
    /// The smallest side-step time any side whose far edge is still unknown
    /// could have (from the extent seen so far, a lower bound), s; infinite
    /// when every possible side is known.
    pub unknown_lower_bound_s: f64,
}

impl SideChoice {
    /// Whether the best known side is sure to clear soonest: no side still
    /// unknown could be quicker (a tie goes to the known side).
    pub fn is_decided(&self) -> bool {
        self.best
            .is_some_and(|b| b.time_s <= self.unknown_lower_bound_s)
    }
}

/// [`choose_side`] over the known far edges `edges`, and the lower bound of the
/// side-step time over the sides whose edge is unknown (infinite in `edges`),
/// computed from `seen` (the extents seen so far; see
/// [`crate::perception::ObstacleView::seen_edges`]). A side whose seen extent
/// already puts its goal outside the altitude band is impossible, not unknown.
///
/// ```
/// use escapefield_onboard::perception::{Edge, SideEdges};
/// use escapefield_onboard::planner::escape::choose_side_seen;
/// use escapefield_onboard::planner::Side;
/// use escapefield_onboard::types::VehicleLimits;
/// let e = |o: f64| Edge { offset_m: o, alpha_rad: 0.0 };
/// let inf = f64::INFINITY;
/// // The lying cylinder at first sight: its right end known 11 m off, its top
/// // cut by the range at 2 m above the drone, its left end cut at 8 m.
/// let edges = SideEdges { left: e(inf), right: e(11.0), over: e(inf), under: e(inf) };
/// let seen = SideEdges { left: e(8.0), right: e(11.0), over: e(2.0), under: e(inf) };
/// let c = choose_side_seen(&edges, &seen, 10.0, &VehicleLimits::default(), 0.1);
/// assert_eq!(c.best.unwrap().side, Side::Right);
/// // Over could take (2 + 1.4) / 3 + 3 / 6 = 1.63 s, right takes 12.4 / 5 + 0.5 = 2.98 s.
/// assert!((c.unknown_lower_bound_s - (3.4 / 3.0 + 0.5)).abs() < 1e-9);
/// assert!(!c.is_decided());
/// ```
pub fn choose_side_seen(
    edges: &SideEdges,
    seen: &SideEdges,
    drone_z_m: f64,
    limits: &VehicleLimits,
    goal_margin_m: f64,
) -> SideChoice {
    let best = choose_side(edges, drone_z_m, limits, goal_margin_m);
    let mut lower = f64::INFINITY;
    for side in [Side::Right, Side::Left, Side::Over, Side::Under] {
        let known = edge_of(edges, side).is_some_and(|e| e.offset_m.is_finite());
        if known {
            continue;
        }
        if let Some(o) = side_option(seen, side, drone_z_m, limits, goal_margin_m) {
            lower = lower.min(o.time_s);
        }
    }
    SideChoice {
        best,
        unknown_lower_bound_s: lower,
    }
}

/// The fastest the drone may go toward `side` and the acceleration it
/// counts on there: the urgent side-step's speed (`urgent_speed_factor`
/// V_m, at most the speed limit) horizontally, the climb or descent speed
/// (PX4's hard limits) vertically; (m/s, m/s^2).
pub(super) fn fastest_side_speed(lim: &VehicleLimits, p: &EscapeParams, side: Side) -> (f64, f64) {
    let (v_s, accel) = side_speed(lim, side);
    if is_horizontal(side) {
        let v = (p.urgent_speed_factor * v_s)
            .min(lim.max_speed_mps)
            .max(v_s);
        (v, accel)
    } else {
        (v_s, accel)
    }
}
