//! Which way the drone went round an obstacle: its track offset at the moment
//! it passed the obstacle's centre along the GME heading.
//!
//! The `side` of `metrics.json` names the direction at the closest approach,
//! which for a drone that climbs over a box's front edge, or side-steps a box
//! farther than it needs, is mostly "ahead" (the closest point is on the front
//! face). The claims ask which way the drone went round, so they use this
//! passage; the tables show both.

use escapefield_eval::track::FollowTrack;
use escapefield_eval::{PassSide, RunLog};
use escapefield_world::obstacles::World;
use glam::DVec3;

/// Offsets at most this large, both sideways and vertically, count as
/// passing straight on (no way round), m.
pub const STRAIGHT_ON_M: f64 = 0.5;

/// How the drone passed one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passage {
    /// The way round: `left`, `right`, `over`, `under`; `none` for straight on
    /// (both offsets at most [`STRAIGHT_ON_M`]); `ahead` when it never passed
    /// the obstacle's centre (a collision, a stop).
    pub side: PassSide,
    /// When it passed the centre, s (the end of the run when it never did).
    pub t_s: f64,
    /// Where it was then, m.
    pub pos_m: DVec3,
    /// Its sideways track offset then, left positive, m.
    pub sideways_m: f64,
    /// Its vertical track offset then, up positive, m.
    pub vertical_m: f64,
}

/// The way round named by the larger of two offsets (m).
///
/// ```
/// use escapefield_eval::PassSide;
/// use escapefield_report::passage::side_of_offsets;
/// assert_eq!(side_of_offsets(-5.3, 0.1), PassSide::Right);
/// assert_eq!(side_of_offsets(0.2, 6.3), PassSide::Over);
/// assert_eq!(side_of_offsets(0.1, -0.2), PassSide::None);
/// ```
pub fn side_of_offsets(sideways_m: f64, vertical_m: f64) -> PassSide {
    if sideways_m.abs() <= STRAIGHT_ON_M && vertical_m.abs() <= STRAIGHT_ON_M {
        PassSide::None
    } else if sideways_m.abs() >= vertical_m.abs() {
        if sideways_m > 0.0 {
            PassSide::Left
        } else {
            PassSide::Right
        }
    } else if vertical_m > 0.0 {
        PassSide::Over
    } else {
        PassSide::Under
    }
}

/// How the drone of `log` passed obstacle `i`: at the first row after the
/// climb where the obstacle's centre (posed at that row's time) is no longer
/// ahead along the follow frame. `None` for an obstacle index out of range or
/// an empty log.
pub fn passage(log: &RunLog, i: usize) -> Option<Passage> {
    let mut world = World::new(&log.scenario);
    if i >= world.len() || log.rows.is_empty() {
        return None;
    }
    let track = FollowTrack::from_log(log);
    let floor_m = log.scenario.drone.min_altitude_m - 0.5;
    let after = log
        .rows
        .iter()
        .position(|r| r.pos_m.z >= floor_m)
        .unwrap_or(0);
    for row in &log.rows[after..] {
        let Some(off) = track.offset(row.pos_m) else {
            continue;
        };
        world.set_time(row.t_s);
        let to_centre = world.obstacle(i).center_m - row.pos_m;
        if to_centre.dot(off.nearest.frame.e_par) <= 0.0 {
            return Some(Passage {
                side: side_of_offsets(off.sideways_m, off.vertical_m),
                t_s: row.t_s,
                pos_m: row.pos_m,
                sideways_m: off.sideways_m,
                vertical_m: off.vertical_m,
            });
        }
    }
    let last = log.rows.last()?;
    let off = track.offset(last.pos_m);
    Some(Passage {
        side: PassSide::Ahead,
        t_s: last.t_s,
        pos_m: last.pos_m,
        sideways_m: off.map_or(0.0, |o| o.sideways_m),
        vertical_m: off.map_or(0.0, |o| o.vertical_m),
    })
}
