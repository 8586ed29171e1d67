//! Round toward the road (`round_toward_road`, our addition): a drone off
//! the road (it overshot a corner, or came out of the last side-step there)
//! that meets an obstacle the road itself passes goes round it on the road's
//! side, where the road is free, not on the far side, which keeps the
//! obstacle between the drone and the road for its whole length.

use glam::DVec3;

use super::passage::time_to_face_braking_s;
use super::side::{fastest_side_speed, side_dir, side_option, SideOption};
use super::timing::side_step_time_s;
use super::{on_track, Judge, Seen};
use crate::follow::FollowFrame;
use crate::perception::{ObstacleView, SideEdges, TrackedObstacle};
use crate::planner::Side;
use crate::trail::TrackAhead;

/// A drone at least this far from the road is off it, m: beyond the
/// offset a side-step round a pole on the road ends at (its radius, d0 +
/// r and the goal margin: about 3 m), so that the poles of a forest the
/// road runs through, met after such a side-step, are gone round as before.
pub const ROAD_SIDE_MIN_OFF_M: f64 = 4.0;

/// The side of `view` on which the road ahead (`road`, the trail not
/// shifted by the drone's offset) passes it: left or right where no part of
/// the view (of its members among `obstacles`) comes within `w_m` of the
/// road, in the band of `w_m` about the drone's altitude, the drone is
/// more than [`ROAD_SIDE_MIN_OFF_M`] from the road, and the road's
/// point nearest the view's nearest point lies beyond the view's whole
/// lateral extent on that side (its known far edge, else what is seen of
/// it). `None` with no road, where the road meets the view, or where it
/// runs within the view's lateral span.
///
/// `pos_m` is the drone (world, m), `frame` the follow frame.
pub(super) fn road_side(
    view: &ObstacleView,
    obstacles: &[TrackedObstacle],
    road: &TrackAhead,
    pos_m: DVec3,
    frame: &FollowFrame,
    w_m: f64,
) -> Option<Side> {
    let near = road.nearest_point_m(view.nearest_m)?;
    let off_road_m = road.distance_m(pos_m);
    if off_road_m.is_nan()
        || off_road_m <= ROAD_SIDE_MIN_OFF_M
        || on_track(view, obstacles, road, pos_m.z, w_m)
    {
        return None;
    }
    let road_left_m = (near.extend(pos_m.z) - pos_m).dot(frame.e_perp);
    let extent = |known: f64, seen: f64| if known.is_finite() { known } else { seen };
    let left_m = extent(view.edges.left.offset_m, view.seen_edges.left.offset_m);
    let right_m = extent(view.edges.right.offset_m, view.seen_edges.right.offset_m);
    if !road_left_m.is_finite() {
        None
    } else if road_left_m > left_m {
        Some(Side::Left)
    } else if -road_left_m > right_m {
        Some(Side::Right)
    } else {
        None
    }
}

/// The side-step toward the road round the still view of `s` (its far edges
/// `edges`; [`road_side`] against `j.track`, the road ahead), when it can
/// be made in time: at the urgent side-step speed from the drone's sideways
/// velocity now (`vel_mps`, world, m/s), within the time to the face braking
/// at the whole `max_accel_mps2` with no lag (the most in its favour).
/// `None` otherwise.
pub(super) fn toward_road(
    s: &Seen<'_>,
    edges: &SideEdges,
    pos_m: DVec3,
    vel_mps: DVec3,
    frame: &FollowFrame,
    j: &Judge<'_>,
) -> Option<SideOption> {
    if s.moving {
        return None;
    }
    let side = road_side(s.view, j.obstacles, j.track, pos_m, frame, j.reach_m)?;
    let o = side_option(edges, side, j.z_m, j.lim, j.p.goal_margin_m)?;
    let (v_fast, accel) = fastest_side_speed(j.lim, j.p, side);
    let u = vel_mps.dot(side_dir(frame, side));
    let t_face = time_to_face_braking_s(
        s.view.a_m - j.lim.radius_m,
        s.closing_par_mps,
        j.lim.max_accel_mps2,
    );
    (t_face >= side_step_time_s(o.dist_m, u, v_fast, accel)).then_some(o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;
    use crate::perception::{describe, ObstacleShape};
    use crate::trail::Trail;
    use glam::DVec2;

    /// The side [`road_side`] gives for a block from y = -10 to -4 (x 120
    /// to 160, 30 m tall) seen from the drone at (100, -8, 10), with a
    /// straight road along y = `road_y_m` from x = 0 to 200 (none: no road).
    fn side_of_block(road_y_m: Option<f64>) -> Option<Side> {
        let b = Geometry::Box {
            center_m: DVec3::new(140.0, -7.0, 15.0),
            half_extents_m: DVec3::new(20.0, 3.0, 15.0),
            yaw_rad: 0.0,
        };
        let obstacles = [TrackedObstacle {
            id: 1,
            t_s: 0.0,
            vel_mps: DVec3::ZERO,
            shape: ObstacleShape::Exact(b),
        }];
        let pos = DVec3::new(100.0, -8.0, 10.0);
        let frame = FollowFrame::from_heading(0.0);
        let view = &describe(&obstacles, pos, &frame, 0.3, 1.0)[0];
        let road = match road_y_m {
            Some(y) => {
                let mut trail = Trail::new();
                for k in 0..=200 {
                    trail.push(DVec3::new(k as f64, y, 10.0));
                }
                let place = trail.locate(pos, 3.0).expect("place");
                trail.ahead(&place, place.point_m, DVec2::X, 20.0, f64::INFINITY)
            }
            None => TrackAhead::NONE,
        };
        road_side(view, &obstacles, &road, pos, &frame, 1.3)
    }

    #[test]
    fn the_road_s_side_of_a_block_it_passes_and_none_where_it_meets_it() {
        // The drone 8 m right of the road, in line with the block, which
        // the road passes 4 m to its left.
        assert_eq!(side_of_block(Some(0.0)), Some(Side::Left));
        // The road 4 m beyond the block's other side.
        assert_eq!(side_of_block(Some(-14.0)), Some(Side::Right));
        // A road 1 m from the block's face meets it (within 1.3 m).
        assert_eq!(side_of_block(Some(-3.0)), None);
        // The road 1.5 m beyond the block's right face: the drone 3.5 m
        // from it is on the road (a side-step's offset), 4.5 m is off it.
        assert_eq!(side_of_block(Some(-11.5)), None);
        assert_eq!(side_of_block(Some(-12.5)), Some(Side::Right));
        assert_eq!(side_of_block(None), None);
    }
}
