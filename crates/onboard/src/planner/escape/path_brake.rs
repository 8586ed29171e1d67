//! Braking for a still face in the drone's own path (our addition,
//! `[planner.escape] brake_in_path`). The paper's escape, and our braking cap,
//! look along the travel axis only; a drone whose velocity points off that
//! axis (a side-step released when the road turned, the overshoot of a turn)
//! can fly into a face beside the road at full speed. Here the drone's own
//! velocity is followed out to the distance it needs to stop
//! ([`path_hit_m`]); a face that comes within `radius + d0` of that line caps,
//! in the law's step, the setpoint's component toward its nearest point so
//! that the drone can still stop `d0` short of it.

use glam::DVec3;

use crate::geometry::Geometry;
use crate::perception::{ObstacleShape, TrackedObstacle};

/// The smallest step of the march along the line past an exact shape, m.
const MARCH_MIN_STEP_M: f64 = 0.05;

/// How near `w_m` the march counts as there, m.
const MARCH_TOLERANCE_M: f64 = 1e-6;

/// The most steps the march takes.
const MARCH_MAX_STEPS: usize = 256;

/// How far along the unit direction `dir` from `pos_m` a part of the
/// obstacles `members` (of `obstacles`) first comes within `w_m` of the
/// line, out to `max_m`, m; `None` when nothing does: for lidar points the
/// distance along the line of the first point within `w_m` of it, for an
/// exact shape the first place on the line within `w_m` of it.
pub(super) fn path_hit_m(
    members: &[u64],
    obstacles: &[TrackedObstacle],
    pos_m: DVec3,
    dir: DVec3,
    w_m: f64,
    max_m: f64,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    let mut take = |t: f64| {
        if best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    for o in obstacles.iter().filter(|o| members.contains(&o.id)) {
        match &o.shape {
            ObstacleShape::Points(pts) => {
                for p in pts {
                    let rel = p.pos_m - pos_m;
                    let t = rel.dot(dir);
                    if !(t > 0.0 && t <= max_m) {
                        continue;
                    }
                    if (rel - dir * t).length_squared() <= w_m * w_m {
                        take(t);
                    }
                }
            }
            ObstacleShape::Exact(g) => {
                if let Some(t) = march_m(g, pos_m, dir, w_m, max_m) {
                    take(t);
                }
            }
        }
    }
    best
}

/// The first distance along the line at which `g` is within `w_m` (to
/// [`MARCH_TOLERANCE_M`]), by sphere tracing (the exact distance bounds each
/// step; at most [`MARCH_MAX_STEPS`] steps, a line that grazes the shape
/// that long counting as meeting it), m.
fn march_m(g: &Geometry, pos_m: DVec3, dir: DVec3, w_m: f64, max_m: f64) -> Option<f64> {
    let mut s = 0.0;
    for _ in 0..MARCH_MAX_STEPS {
        if s > max_m {
            return None;
        }
        let d = g.distance(pos_m + dir * s);
        if !d.is_finite() {
            return None;
        }
        if d <= w_m + MARCH_TOLERANCE_M {
            return Some(s);
        }
        s += (d - w_m).max(MARCH_MIN_STEP_M);
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::SurfacePoint;

    fn points_obstacle(id: u64, pts: &[DVec3]) -> TrackedObstacle {
        TrackedObstacle {
            id,
            t_s: 0.0,
            shape: ObstacleShape::Points(
                pts.iter()
                    .map(|&p| SurfacePoint {
                        pos_m: p,
                        cut: false,
                    })
                    .collect(),
            ),
            vel_mps: DVec3::ZERO,
        }
    }

    #[test]
    fn the_first_point_near_the_line_is_met_and_one_beside_it_is_not() {
        let o = points_obstacle(
            1,
            &[
                DVec3::new(12.0, 0.5, 10.0),
                DVec3::new(10.0, 3.0, 10.0),
                DVec3::new(-4.0, 0.0, 10.0),
            ],
        );
        let pos = DVec3::new(0.0, 0.0, 10.0);
        let obstacles = [o];
        let hit = path_hit_m(&[1], &obstacles, pos, DVec3::X, 1.3, 30.0);
        assert_eq!(hit, Some(12.0));
        // Beyond the stopping distance it is not looked at; nor another track's points.
        assert_eq!(path_hit_m(&[1], &obstacles, pos, DVec3::X, 1.3, 11.0), None);
        assert_eq!(path_hit_m(&[2], &obstacles, pos, DVec3::X, 1.3, 30.0), None);
    }

    #[test]
    fn an_exact_box_is_met_where_the_line_comes_within_reach_of_its_face() {
        let g = Geometry::Box {
            center_m: DVec3::new(20.0, 0.0, 10.0),
            half_extents_m: DVec3::new(1.0, 5.0, 10.0),
            yaw_rad: 0.0,
        };
        let o = TrackedObstacle {
            id: 3,
            t_s: 0.0,
            shape: ObstacleShape::Exact(g),
            vel_mps: DVec3::ZERO,
        };
        let hit = path_hit_m(&[3], &[o], DVec3::new(0.0, 0.0, 10.0), DVec3::X, 1.3, 40.0)
            .unwrap_or(f64::NAN);
        // The face at x = 19, reached within 1.3 m at 17.7 m.
        assert!((hit - 17.7).abs() < 1e-3, "hit at {hit} m");
    }
}
