//! The climb with what is above it: the climb-first phase looks up the
//! column over the drone in the perceived obstacles, slows so that it stops
//! below the lowest one, and, blocked, moves out from under it toward the
//! GME at its altitude before climbing on (docs/method.md, "The climb").
//! Movers are looked at where they will be: the climb stops below one that
//! will cross its column, and steps out of the path of one that will come
//! through where the drone is.

use glam::{DVec2, DVec3};

use crate::perception::{is_mover, TrackedObstacle};

/// Smallest step of the march up the column, m.
const COLUMN_STEP_M: f64 = 0.2;
/// The climb is blocked with this little room left under an obstacle: it
/// stops there and moves out from under it, m.
pub const CLIMB_BLOCKED_GAP_M: f64 = 0.5;
/// Horizontal speed of a blocked climb moving out from under, m/s.
pub const CLIMB_SIDESTEP_MPS: f64 = 2.0;
/// The farthest the column is looked up, m: more than any climb's stopping
/// distance, and a bound on the march (at most 250 steps) whatever the
/// altitude, limits or garbage the pilot is given.
pub const MAX_LOOK_UP_M: f64 = 50.0;

/// How far the drone at `pos_m` can climb before a sphere of `radius_m`
/// (its radius and the clearance) touches a perceived obstacle, looking up
/// to `up_to_m` (at most [`MAX_LOOK_UP_M`]), m; `None` when nothing is in that column. A march up the
/// vertical, each step the distance to the nearest obstacle less
/// `radius_m` (at least [`COLUMN_STEP_M`]), so it never steps past a surface
/// and is short where the column is empty.
pub fn room_above_m(
    obstacles: &[TrackedObstacle],
    pos_m: DVec3,
    radius_m: f64,
    up_to_m: f64,
) -> Option<f64> {
    if obstacles.is_empty() || !(pos_m.is_finite() && up_to_m.is_finite()) {
        return None;
    }
    let up_to_m = up_to_m.min(MAX_LOOK_UP_M);
    let mut h = 0.0;
    while h <= up_to_m {
        let p = pos_m + DVec3::new(0.0, 0.0, h);
        let d = obstacles
            .iter()
            .map(|o| o.distance(p))
            .fold(f64::INFINITY, f64::min);
        if d <= radius_m {
            return Some((h - COLUMN_STEP_M).max(0.0));
        }
        h += (d - radius_m).clamp(COLUMN_STEP_M, up_to_m.max(COLUMN_STEP_M));
    }
    None
}

/// Time step of the look at movers crossing the climb's column, s.
const MOVER_STEP_S: f64 = 0.1;
/// The farthest ahead a mover is followed along its velocity, s (as the
/// escape's pass prediction: beyond, where it goes is not trusted).
pub const MOVER_HORIZON_S: f64 = 4.0;
/// Movers are looked at this long past the end of the climb, s (the drone
/// still stands in the column while it speeds up along the track).
pub const MOVER_MARGIN_S: f64 = 1.0;
/// A mover whose track has lost its velocity (hidden in part, or its track
/// taken over by a neighbour's cluster) is still taken to move on along its
/// last velocity for this long after it was last seen moving, s.
pub const MOVER_MEMORY_S: f64 = 1.0;

/// What the movers leave of the climb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MoverClimb {
    /// No mover comes into the column above the drone.
    Free,
    /// The climb must stop this far above the drone, m: below the lowest
    /// height a mover will come within reach of.
    Below(f64),
    /// A mover will come within reach of the drone where it is: the level
    /// direction out of its path (away from the line it moves along), unit.
    InPath(DVec2),
}

/// The movers the climb has seen, kept for [`MOVER_MEMORY_S`] after they
/// were last seen moving.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MoverMemory {
    movers: Vec<TrackedObstacle>,
}

impl MoverMemory {
    /// Folds in the obstacles perceived at `t_s` (s) and returns the movers
    /// to look at: those perceived moving now, and those remembered whose
    /// track no longer reports them moving.
    pub fn update(&mut self, t_s: f64, obstacles: &[TrackedObstacle]) -> &[TrackedObstacle] {
        let now: Vec<&TrackedObstacle> = obstacles.iter().filter(|o| is_mover(o.vel_mps)).collect();
        self.movers
            .retain(|m| t_s - m.t_s <= MOVER_MEMORY_S && !now.iter().any(|o| o.id == m.id));
        self.movers.extend(now.into_iter().cloned());
        &self.movers
    }

    /// Forgets every mover.
    pub fn clear(&mut self) {
        self.movers.clear();
    }
}

/// What the `movers` (each moved along its velocity from its own time, in
/// steps of 0.1 s, over the next `horizon_s` from `t_s`, at most
/// [`MOVER_HORIZON_S`]) leave of a climb from `pos_m`: the column above the
/// drone looked up to `up_to_m` against each as in [`room_above_m`], with
/// `radius_m` (its radius and the clearance) of reach.
///
/// ```
/// use escapefield_onboard::geometry::Geometry;
/// use escapefield_onboard::perception::{ObstacleShape, TrackedObstacle};
/// use escapefield_onboard::planner::climb::{movers_over_climb, MoverClimb};
/// use glam::DVec3;
/// // A 0.5 m drone 10 m up, 20 m west, flying east at 10 m/s.
/// let m = TrackedObstacle {
///     id: 1, t_s: 0.0, vel_mps: DVec3::new(10.0, 0.0, 0.0),
///     shape: ObstacleShape::Exact(Geometry::Sphere { center_m: DVec3::new(-20.0, 0.0, 10.0), radius_m: 0.5 }),
/// };
/// // From the ground, climbing to 10 m: stop at 10 - 0.5 - 1.3 = 8.2 m (found within a step).
/// match movers_over_climb(&[m.clone()], 0.0, DVec3::ZERO, 1.3, 10.0, 4.0) {
///     MoverClimb::Below(room) => assert!((room - 8.2).abs() <= 0.2 + 1e-9, "{room}"),
///     other => panic!("{other:?}"),
/// }
/// // Already at 9.5 m: out of its path, sideways.
/// assert!(matches!(movers_over_climb(&[m.clone()], 0.0, DVec3::new(0.0, 0.0, 9.5), 1.3, 1.0, 4.0), MoverClimb::InPath(_)));
/// // It arrives in 2 s; looked at over 1 s only, it does not count.
/// assert_eq!(movers_over_climb(&[m], 0.0, DVec3::ZERO, 1.3, 10.0, 1.0), MoverClimb::Free);
/// ```
pub fn movers_over_climb(
    movers: &[TrackedObstacle],
    t_s: f64,
    pos_m: DVec3,
    radius_m: f64,
    up_to_m: f64,
    horizon_s: f64,
) -> MoverClimb {
    if !(t_s.is_finite() && pos_m.is_finite() && horizon_s.is_finite()) {
        return MoverClimb::Free;
    }
    let steps = (horizon_s.clamp(0.0, MOVER_HORIZON_S) / MOVER_STEP_S).ceil() as usize;
    let mut room: Option<f64> = None;
    for o in movers.iter().filter(|o| is_mover(o.vel_mps)) {
        let one = std::slice::from_ref(o);
        for k in 0..=steps {
            let dt = t_s + k as f64 * MOVER_STEP_S - o.t_s;
            if !dt.is_finite() {
                break;
            }
            // The column against the mover moved by dt is the column moved
            // back by dt against the mover as seen.
            let Some(r) = room_above_m(one, pos_m - o.vel_mps * dt, radius_m, up_to_m) else {
                continue;
            };
            if r <= 0.0 {
                let dir = o.vel_mps.truncate().try_normalize().unwrap_or(DVec2::X);
                let from_path = (pos_m - o.nearest_point(pos_m)).truncate();
                let across = from_path - dir * from_path.dot(dir);
                return MoverClimb::InPath(across.try_normalize().unwrap_or_else(|| dir.perp()));
            }
            room = Some(room.map_or(r, |x: f64| x.min(r)));
        }
    }
    room.map_or(MoverClimb::Free, MoverClimb::Below)
}

/// The climb's velocity under an obstacle `room_m` above (see
/// [`room_above_m`]): the climb speed `climb_mps`, capped at what stops
/// within the room less [`CLIMB_BLOCKED_GAP_M`] at `accel_mps2`; `None` when
/// the room is used up (blocked).
pub fn capped_climb_mps(climb_mps: f64, room_m: Option<f64>, accel_mps2: f64) -> Option<f64> {
    let Some(room) = room_m else {
        return Some(climb_mps);
    };
    let left = room - CLIMB_BLOCKED_GAP_M;
    if left <= 0.0 {
        return None;
    }
    Some(climb_mps.min((2.0 * accel_mps2 * left).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;
    use crate::perception::ObstacleShape;

    fn slab(bottom_z_m: f64) -> TrackedObstacle {
        TrackedObstacle {
            id: 1,
            t_s: 0.0,
            vel_mps: DVec3::ZERO,
            shape: ObstacleShape::Exact(Geometry::Box {
                center_m: DVec3::new(0.0, 0.0, bottom_z_m + 1.0),
                half_extents_m: DVec3::new(4.0, 4.0, 1.0),
                yaw_rad: 0.0,
            }),
        }
    }

    #[test]
    fn the_room_above_is_the_gap_to_the_slab_less_the_radius() {
        let room = room_above_m(&[slab(9.0)], DVec3::new(0.0, 0.0, 2.0), 1.5, 10.0).unwrap();
        // 9 - 2 - 1.5 = 5.5, found within a step.
        assert!((room - 5.5).abs() <= COLUMN_STEP_M + 1e-9, "{room}");
        // Beside the slab (6 m off its edge) the column is free.
        assert!(room_above_m(&[slab(9.0)], DVec3::new(10.0, 0.0, 2.0), 1.5, 10.0).is_none());
        assert!(room_above_m(&[], DVec3::ZERO, 1.5, 10.0).is_none());
        // Far below (a garbage state): the look is bounded, and it ends.
        let far = DVec3::new(0.0, 0.0, -1e9);
        assert!(room_above_m(&[slab(9.0)], far, 1.5, 1e12).is_none());
    }

    fn ball(id: u64, t_s: f64, x_m: f64, vx_mps: f64) -> TrackedObstacle {
        TrackedObstacle {
            id,
            t_s,
            vel_mps: DVec3::new(vx_mps, 0.0, 0.0),
            shape: ObstacleShape::Exact(Geometry::Sphere {
                center_m: DVec3::new(x_m, 0.0, 10.0),
                radius_m: 0.5,
            }),
        }
    }

    #[test]
    fn a_mover_that_loses_its_velocity_is_remembered_for_a_second() {
        let mut mem = MoverMemory::default();
        assert_eq!(mem.update(0.0, &[ball(1, 0.0, -20.0, 10.0)]).len(), 1);
        // Its track no longer reports it moving (hidden in part): kept, as last seen moving.
        let kept = mem.update(0.5, &[ball(1, 0.5, -15.0, 0.0)]).to_vec();
        assert_eq!(kept.len(), 1);
        assert_eq!((kept[0].t_s, kept[0].vel_mps.x), (0.0, 10.0));
        // Seen moving again: the new sighting replaces the old one.
        let now = mem.update(0.6, &[ball(1, 0.6, -14.0, 10.0)]).to_vec();
        assert_eq!((now.len(), now[0].t_s), (1, 0.6));
        // Not seen moving for more than MOVER_MEMORY_S: forgotten.
        assert!(mem.update(0.6 + MOVER_MEMORY_S + 0.1, &[]).is_empty());
        // A still obstacle is never a mover.
        assert!(mem.update(5.0, &[ball(2, 5.0, 0.0, 0.0)]).is_empty());
    }

    #[test]
    fn the_climb_slows_to_stop_below_and_is_blocked_at_the_gap() {
        assert_eq!(capped_climb_mps(3.0, None, 2.0), Some(3.0));
        assert_eq!(capped_climb_mps(3.0, Some(10.0), 2.0), Some(3.0));
        let v = capped_climb_mps(3.0, Some(1.0), 2.0).unwrap();
        assert!((v - (2.0f64 * 2.0 * 0.5).sqrt()).abs() < 1e-12);
        assert_eq!(capped_climb_mps(3.0, Some(0.4), 2.0), None);
    }
}
