//! Clear the next one on the way past (`clear_the_next`, our addition): while
//! a side-step round one obstacle is in force, a second one beyond it, on
//! that side-step's path, whose time has come, is planned for now rather
//! than once the first is passed.
//!
//! One whose quickest side is over or under is left to its own escape.
//! Otherwise its side is the side in force when going the other way round it, after
//! the first is passed, would not make it in the time between the two (at
//! the urgent side-step speed, from standing on the first one's goal line):
//! then the goal line is moved out to beyond the second one's far edge on
//! that side, with the second one's own face to time it by. Otherwise it is
//! left for later, as before (it may be gone round the other way).
//!
//! With `clear_the_next_beside`, one beside the corridor is looked at too
//! where the side-step sweeps ([`in_sweep`]: between the drone and the goal
//! line in force, at the drone's height), met at its nearest point; with
//! `next_keeps_side`, the one taken keeps the side in force in its own
//! escape once the first is passed (`EscapeLaw::next_side`).

use super::side::{choose_side, edge_of, fastest_side_speed, is_horizontal, side_option};
use super::timing::side_step_time_s;
use super::{on_track, overlaps, Judge, Seen};
use crate::planner::num::positive;
use crate::planner::Side;

/// The side-step in force, as the search for the next obstacle needs it.
pub(super) struct InForce<'a> {
    /// Its side (left or right).
    pub side: Side,
    /// How far toward the side its goal line lies from the drone, m.
    pub remaining_m: f64,
    /// Time until the drone reaches its obstacle's face, s.
    pub t_reach_s: f64,
    /// Its obstacle's member ids.
    pub members: &'a [u64],
    /// The member ids of the next obstacle taken in an earlier cycle
    /// (kept while it is seen ahead; empty: none yet).
    pub next_members: &'a [u64],
}

/// The next obstacle on the way past, as [`next_on_side`] finds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Next {
    /// Its index in `seen`.
    pub index: usize,
    /// How far toward the side in force its goal line lies from the drone, m.
    pub need_m: f64,
    /// Distance along the travel axis from the drone to its near face, m:
    /// the face in the corridor, or for one beside the corridor in the
    /// side-step's sweep, its nearest point.
    pub face_m: f64,
}

/// Whether the view `b`, beside the corridor, lies in the sweep of the
/// side-step in force: ahead, at the drone's height within `reach_m`, its
/// near edge (the far edge on the other side) known and toward the side in
/// force nearer than the goal line plus `reach_m` (the drone's sphere
/// there), without lying wholly on the other side. One whose extent toward
/// the other side is unknown (cut by the range or the field of view) is not
/// placed by it.
fn in_sweep(b: &Seen<'_>, act: &InForce<'_>, other: Side, reach_m: f64) -> bool {
    let e = &b.view.edges;
    let (Some(near), Some(far)) = (edge_of(e, other), edge_of(e, act.side)) else {
        return false;
    };
    let at_height = e.over.offset_m > -reach_m && e.under.offset_m > -reach_m;
    b.rel_m.x > 0.0
        && at_height
        && near.offset_m.is_finite()
        && -near.offset_m < act.remaining_m + reach_m
        && far.offset_m > -reach_m
}

/// The next obstacle on the way past; `None` when none is in the way or
/// each can be left for later.
pub(super) fn next_on_side(act: &InForce<'_>, seen: &[Seen<'_>], j: &Judge<'_>) -> Option<Next> {
    let other = match act.side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
        _ => return None,
    };
    let mut best: Option<(Next, f64)> = None;
    for (i, b) in seen.iter().enumerate() {
        if overlaps(&b.view.members, act.members) || b.moving || !positive(b.closing_par_mps) {
            continue;
        }
        // In the corridor, or beside it where the side-step sweeps
        // (`clear_the_next_beside`): met at its nearest point.
        let swept = !b.ahead_in_corridor()
            && j.p.clear_the_next_beside
            && in_sweep(b, act, other, j.reach_m);
        let face_m = if b.ahead_in_corridor() {
            b.view.a_m
        } else if swept {
            b.rel_m.x
        } else {
            continue;
        };
        let t_b = (face_m - j.lim.radius_m).max(0.0) / b.closing_par_mps;
        if !t_b.is_finite() || t_b <= act.t_reach_s {
            continue;
        }
        let Some(on_side) = side_option(&b.view.edges, act.side, j.z_m, j.lim, j.p.goal_margin_m)
        else {
            continue;
        };
        // Where the goal line past it lies (unclamped: negative where the
        // drone is already beyond it).
        let Some(edge) = edge_of(&b.view.edges, act.side) else {
            continue;
        };
        let need_m = edge.offset_m + j.reach_m + j.p.goal_margin_m;
        if need_m.is_nan() || need_m <= act.remaining_m {
            continue;
        }
        // One best gone over or under is left to its own escape, later.
        if choose_side(&b.view.edges, j.z_m, j.lim, j.p.goal_margin_m)
            .is_some_and(|o| !is_horizontal(o.side))
        {
            continue;
        }
        let kept = !act.next_members.is_empty() && overlaps(&b.view.members, act.next_members);
        if !kept {
            if t_b > on_side.time_s + j.p.activation_margin_s
                || !(swept || on_track(b.view, j.obstacles, j.track, j.z_m, j.reach_m))
            {
                continue;
            }
            // The other way round it, from the goal line in force once the
            // first is passed: in time, and it is left for later.
            let back_m = edge_of(&b.view.edges, other)
                .filter(|e| e.offset_m.is_finite())
                .map(|e| act.remaining_m + e.offset_m + j.reach_m + j.p.goal_margin_m);
            if let Some(back_m) = back_m {
                let (v, accel) = fastest_side_speed(j.lim, j.p, other);
                if side_step_time_s(back_m.max(0.0), 0.0, v, accel) <= t_b - act.t_reach_s {
                    continue;
                }
            }
        }
        if best.is_none_or(|(_, t)| t_b < t) {
            best = Some((
                Next {
                    index: i,
                    need_m,
                    face_m,
                },
                t_b,
            ));
        }
    }
    best.map(|(n, _)| n)
}
