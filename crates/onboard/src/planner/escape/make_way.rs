//! Out of the way of a mover gaining on the drone from behind (our addition,
//! part of `predict_movers`): the head-on case seen backwards. Braking cannot
//! keep clear of something faster coming up behind, so the drone side-steps
//! out of its corridor to the side that clears soonest, starting when the
//! time until it arrives falls to the side-step time plus the activation
//! margin, and holds there (the attraction's sideways pull gated) until it
//! has gone by.

use glam::DVec3;

use super::head_on::{head_on_step, HeadOnState};
use super::side::{choose_side, side_dir};
use super::EscapeParams;
use crate::follow::FollowFrame;
use crate::perception::{is_mover, TrackedObstacle, MOVER_MIN_SPEED_MPS};
use crate::planner::views::obstacle_views;
use crate::planner::Side;
use crate::types::VehicleLimits;

/// What making way does this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct MakeWay {
    /// The side, in the follow frame.
    pub side: Side,
    /// The world direction of the side-step.
    pub dir_world: DVec3,
    /// The side-step force, m/s (0 once far enough aside: the drone holds).
    pub force_mps: f64,
}

/// The follow frame turned round: ahead is behind, left is right.
fn backwards(frame: &FollowFrame) -> FollowFrame {
    FollowFrame {
        e_par: -frame.e_par,
        e_perp: -frame.e_perp,
        e_z: frame.e_z,
    }
}

/// The follow-frame side of a side of the turned-round frame.
fn unturned(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
        other => other,
    }
}

/// Making way for the most urgent mover behind the drone at `pos_m` (moving
/// at `vel_mps`) that gains on it along the travel axis by more than
/// [`MOVER_MIN_SPEED_MPS`] and whose extent comes within the corridor
/// widened by d0 (radius + 2 d0 of the travel line), once the time until it
/// arrives is within the side-step time plus `activation_margin_s`; `None`
/// when there is none.
pub(super) fn make_way(
    obstacles: &[TrackedObstacle],
    pos_m: DVec3,
    vel_mps: DVec3,
    frame: &FollowFrame,
    lim: &VehicleLimits,
    p: &EscapeParams,
) -> Option<MakeWay> {
    let back = backwards(frame);
    let gaining = |o: &TrackedObstacle| {
        is_mover(o.vel_mps) && (vel_mps - o.vel_mps).dot(back.e_par) > MOVER_MIN_SPEED_MPS
    };
    if !vel_mps.is_finite() || !obstacles.iter().any(gaining) {
        return None;
    }
    let movers: Vec<TrackedObstacle> = obstacles.iter().filter(|o| gaining(o)).cloned().collect();
    let (r, d0) = (lim.radius_m, lim.clearance_m);
    let reach = r + d0;
    let mut best: Option<(f64, MakeWay)> = None;
    for view in obstacle_views(&movers, pos_m, &back, lim, p.grouping()) {
        let along_m = (view.nearest_m - pos_m).dot(back.e_par);
        if along_m <= -reach {
            continue; // gone by
        }
        let e = &view.edges;
        let nearest_edge_m = e
            .left
            .offset_m
            .min(e.right.offset_m)
            .min(e.over.offset_m)
            .min(e.under.offset_m);
        if nearest_edge_m < -(reach + d0) {
            continue; // wholly aside of the widened corridor
        }
        let closing_mps = (vel_mps - view.vel_mps).dot(back.e_par);
        if closing_mps <= MOVER_MIN_SPEED_MPS {
            continue;
        }
        let Some(opt) = choose_side(e, pos_m.z, lim, p.goal_margin_m) else {
            continue;
        };
        let t_reach_s = (along_m - r).max(0.0) / closing_mps;
        if t_reach_s > opt.time_s + p.activation_margin_s {
            continue;
        }
        if best.as_ref().is_some_and(|(t, _)| *t <= t_reach_s) {
            continue;
        }
        let dir_world = side_dir(&back, opt.side);
        let step = head_on_step(
            p,
            lim,
            &HeadOnState {
                side: opt.side,
                remaining_m: opt.dist_m,
                side_speed_mps: vel_mps.dot(dir_world),
                face_m: along_m.max(0.0),
                closing_mps,
            },
            0.0,
        );
        best = Some((
            t_reach_s,
            MakeWay {
                side: unturned(opt.side),
                dir_world,
                force_mps: step.force_mps.max(0.0),
            },
        ));
    }
    best.map(|(_, m)| m)
}
