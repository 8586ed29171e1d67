//! Through a narrow passage as the last resort (`thread_narrow_passage`, our
//! addition): where the drone can neither stop short of a group nor go round
//! it in time, it flies through the straight passage between the group's
//! members ([`Passage`]) if that leaves `passage_clearance_m` either side of
//! its sphere, steered to the passage's middle and repelled by each member.

use glam::DVec3;

use super::side::{fastest_side_speed as fastest_mps, side_option};
use super::timing::side_step_time_s;
use super::EscapeParams;
use crate::follow::FollowFrame;
use crate::perception::{ObstacleShape, ObstacleView, Passage, SideEdges, TrackedObstacle};
use crate::planner::num::{below, positive};
use crate::planner::repulsion::{away_unit, closing_speed_mps, repulsion_magnitude_mps};
use crate::planner::Side;
use crate::types::VehicleLimits;

/// The gain of the sideways setpoint toward the passage's middle, 1/s: with
/// the vehicle's velocity lagging its setpoint by about 0.5 s the loop is
/// damped at 0.58 (2 /s overshot by a sixth of the step, out of a narrow
/// room; 1 /s took 1.7 s to bring the drone 1.7 m, and `pairs` at 15 and
/// 20 m/s lost 1 and 6 runs of 200 that 1.5 /s completes).
pub(super) const PASSAGE_GAIN_PER_S: f64 = 1.5;

/// The shortest time any side of a view could be cleared in, from the
/// drone's present velocity and at the fastest side-step
/// ([`fastest_mps`]): the known far edges `edges`, and where one is unknown
/// the extent seen so far (`seen`, a lower bound), s; infinite when no side
/// is possible.
pub(super) fn quickest_round_s(
    edges: &SideEdges,
    seen: &SideEdges,
    drone_z_m: f64,
    vel_mps: DVec3,
    frame: &FollowFrame,
    lim: &VehicleLimits,
    p: &EscapeParams,
) -> f64 {
    let mut best = f64::INFINITY;
    for side in [Side::Right, Side::Left, Side::Over, Side::Under] {
        let opt = side_option(edges, side, drone_z_m, lim, p.goal_margin_m)
            .or_else(|| side_option(seen, side, drone_z_m, lim, p.goal_margin_m));
        if let Some(o) = opt {
            let (v, accel) = fastest_mps(lim, p, side);
            let u = vel_mps.dot(super::side::side_dir(frame, side));
            best = best.min(side_step_time_s(o.dist_m, u, v, accel));
        }
    }
    best
}

/// The time until the drone's sphere reaches a face `dist_m` ahead (m),
/// closing at `closing_mps` and braking from now at `decel_mps2` (no lag:
/// the most time it could have), s; infinite when it stops short or is not
/// closing.
pub(super) fn time_to_face_braking_s(dist_m: f64, closing_mps: f64, decel_mps2: f64) -> f64 {
    if dist_m.is_nan() {
        return f64::INFINITY;
    }
    if !positive(dist_m) {
        return 0.0;
    }
    if !positive(closing_mps) {
        return f64::INFINITY;
    }
    let v = closing_mps;
    if !positive(decel_mps2) {
        return dist_m / v;
    }
    let disc = v * v - 2.0 * decel_mps2 * dist_m;
    if disc <= 0.0 {
        return f64::INFINITY;
    }
    (v - disc.sqrt()) / decel_mps2
}

/// The step of [`can_thread`]'s model of the sideways motion, s.
const MODEL_STEP_S: f64 = 0.05;

/// How long after the face [`can_thread`] checks that the drone stays in
/// the room, s.
const MODEL_AFTER_S: f64 = 1.0;

/// How much sooner than the face [`can_thread`] wants the drone in the
/// room, s: what its model leaves out (wind, gusts, the lidar's noise). Under
/// the `degraded` faults' 4 m/s of wind a drone judged to be in the room
/// 0.04 s before the face (`pairs` seed 1005 at 15 m/s) was still 0.6 m
/// outside it there.
pub(super) const PASSAGE_MARGIN_S: f64 = 0.5;

/// Whether `passage` leaves at least `p.passage_clearance_m` either side of
/// the drone's sphere (the room: how far off the middle the drone's centre
/// may be), and the steering to its middle ([`toward_middle_mps`]) brings
/// the drone's centre into the room [`PASSAGE_MARGIN_S`] before `t_reach_s`
/// and keeps it there
/// until [`MODEL_AFTER_S`] past it. The sideways motion is modelled as the
/// escape's timing models it: the velocity follows the setpoint with the
/// time constant `brake_lag_s`, at most at the side-step's acceleration,
/// from the drone's sideways velocity now.
pub(super) fn can_thread(
    passage: &Passage,
    vel_mps: DVec3,
    frame: &FollowFrame,
    t_reach_s: f64,
    lim: &VehicleLimits,
    p: &EscapeParams,
) -> bool {
    let room_m = room_m(passage, lim, p);
    let (_, accel) = fastest_mps(lim, p, Side::Left);
    let mut w = vel_mps.dot(frame.e_perp);
    if below(room_m, 0.0)
        || room_m.is_nan()
        || !positive(accel)
        || !w.is_finite()
        || t_reach_s.is_nan()
        || below(t_reach_s, 0.0)
    {
        return false;
    }
    let tau = p.brake_lag_s.max(MODEL_STEP_S);
    // The drone's offset from the middle, toward the left, m.
    let mut e = -passage.middle_m();
    let end_s = t_reach_s.min(60.0) + MODEL_AFTER_S;
    let mut t = 0.0;
    let mut inside_since: Option<f64> = None;
    while t <= end_s {
        if e.abs() <= room_m {
            inside_since.get_or_insert(t);
        } else if inside_since.is_some() || t > t_reach_s {
            return false;
        }
        let cmd = toward_middle_mps(-e, lim, p);
        let dv =
            ((cmd - w) * MODEL_STEP_S / tau).clamp(-accel * MODEL_STEP_S, accel * MODEL_STEP_S);
        w += dv;
        e += w * MODEL_STEP_S;
        t += MODEL_STEP_S;
    }
    inside_since.is_some_and(|t_in| t_in + PASSAGE_MARGIN_S <= t_reach_s)
}

/// How far off the middle of `passage` the drone's centre may be and keep
/// `p.passage_clearance_m` from both walls (the room), m; negative where the
/// passage is too narrow.
fn room_m(passage: &Passage, lim: &VehicleLimits, p: &EscapeParams) -> f64 {
    0.5 * passage.width_m() - lim.radius_m - p.passage_clearance_m
}

/// Whether the drone's centre (at 0) lies in the room of `passage`.
pub(super) fn in_room(passage: &Passage, lim: &VehicleLimits, p: &EscapeParams) -> bool {
    passage.middle_m().abs() <= room_m(passage, lim, p)
}

/// The sideways setpoint toward the passage's middle, `offset_m` toward
/// `dir` from the drone, m/s along `dir`: proportional, at most the urgent
/// side-step's speed.
pub(super) fn toward_middle_mps(offset_m: f64, lim: &VehicleLimits, p: &EscapeParams) -> f64 {
    let (v, _) = fastest_mps(lim, p, Side::Left);
    if offset_m.is_nan() {
        return 0.0;
    }
    (PASSAGE_GAIN_PER_S * offset_m).clamp(-v, v)
}

/// Eq. 2 from each member of `view` on its own (its nearest point among
/// `obstacles`, as they are now) rather than from the group's nearest point
/// alone, which in a passage narrower than `2 d0` flips from wall to wall
/// and pushes the drone toward the other one, m/s (world).
pub(super) fn member_repulsion_mps(
    view: &ObstacleView,
    obstacles: &[TrackedObstacle],
    pos_m: DVec3,
    vel_mps: DVec3,
    fallback: DVec3,
    lim: &VehicleLimits,
    p: &EscapeParams,
) -> DVec3 {
    let mut f = DVec3::ZERO;
    for o in obstacles.iter().filter(|o| view.members.contains(&o.id)) {
        if matches!(&o.shape, ObstacleShape::Points(pts) if pts.is_empty()) {
            continue;
        }
        let nearest = o.nearest_point(pos_m);
        if !nearest.is_finite() {
            continue;
        }
        let clear_m = (nearest - pos_m).length() - lim.radius_m;
        let toward = away_unit(nearest, pos_m, fallback);
        let obs_vel = if o.vel_mps.is_finite() {
            o.vel_mps
        } else {
            DVec3::ZERO
        };
        let closing = closing_speed_mps(vel_mps, obs_vel, toward);
        let m = repulsion_magnitude_mps(clear_m, lim.clearance_m, closing, &p.repulsion);
        if m > 0.0 {
            f += away_unit(pos_m, nearest, -fallback) * m;
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_passage_is_threaded_only_when_wide_enough_and_reachable_in_time() {
        let lim = VehicleLimits::default(); // r 0.3, d0 1, V_m 5, 5 m/s^2
        let p = EscapeParams::default(); // 0.4 m either side, urgent 10 m/s
        let frame = FollowFrame::from_heading(0.0);
        let still = DVec3::new(20.0, 0.0, 0.0);
        // 2.18 m wide about the road: 0.79 m either side of the sphere.
        let wide = Passage {
            right_m: -1.09,
            left_m: 1.09,
        };
        assert!(can_thread(&wide, still, &frame, 0.5, &lim, &p));
        assert!(!can_thread(&wide, still, &frame, 0.4, &lim, &p));
        // 1.3 m wide: 0.35 m either side, below 0.4.
        let narrow = Passage {
            right_m: -0.65,
            left_m: 0.65,
        };
        assert!(!can_thread(&narrow, still, &frame, 10.0, &lim, &p));
        // The middle 2 m to the left, 0.3 m of room: 1.7 m to go at 1.5 /s
        // through a 0.5 s lag, 1.25 s, and the 0.5 s margin.
        let off = Passage {
            right_m: 1.0,
            left_m: 3.0,
        };
        assert!(can_thread(&off, still, &frame, 1.8, &lim, &p));
        assert!(!can_thread(&off, still, &frame, 1.7, &lim, &p));
        // Moving left at 2 m/s toward it: in 0.85 s.
        let toward = DVec3::new(20.0, 2.0, 0.0);
        assert!(can_thread(&off, toward, &frame, 1.4, &lim, &p));
        assert!(!can_thread(&off, still, &frame, 1.4, &lim, &p));
        // Moving left at 4 m/s toward a middle 0.3 m off: carried past the
        // room's far side.
        let near = Passage {
            right_m: -0.7,
            left_m: 1.3,
        };
        assert!(!can_thread(
            &near,
            DVec3::new(20.0, 4.0, 0.0),
            &frame,
            10.0,
            &lim,
            &p
        ));
        assert!(can_thread(
            &near,
            DVec3::new(20.0, 0.3, 0.0),
            &frame,
            10.0,
            &lim,
            &p
        ));
    }

    #[test]
    fn braking_gives_the_most_time_before_the_face_or_none_when_the_drone_stops_short() {
        // 23 m/s, 30 m, 5 m/s^2: 53 m to stop; the face in (23 - sqrt(229)) / 5 s.
        let t = time_to_face_braking_s(30.0, 23.0, 5.0);
        assert!((t - (23.0 - 229f64.sqrt()) / 5.0).abs() < 1e-12);
        assert_eq!(time_to_face_braking_s(30.0, 15.0, 5.0), f64::INFINITY);
        assert_eq!(time_to_face_braking_s(30.0, 0.0, 5.0), f64::INFINITY);
        assert_eq!(time_to_face_braking_s(30.0, 10.0, 0.0), 3.0);
        assert_eq!(time_to_face_braking_s(0.0, 10.0, 5.0), 0.0);
    }

    #[test]
    fn the_setpoint_to_the_middle_is_proportional_and_bounded() {
        let lim = VehicleLimits::default();
        let p = EscapeParams::default();
        assert!((toward_middle_mps(0.5, &lim, &p) - 0.75).abs() < 1e-12);
        assert!((toward_middle_mps(-0.5, &lim, &p) + 0.75).abs() < 1e-12);
        assert_eq!(toward_middle_mps(100.0, &lim, &p), 10.0);
        assert_eq!(toward_middle_mps(f64::NEG_INFINITY, &lim, &p), -10.0);
    }
}
