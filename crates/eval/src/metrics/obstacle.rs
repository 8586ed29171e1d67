//! Per-obstacle metrics: whether it blocks the follow track, the side the
//! drone took, how close it came, how far the path moved while abeam of it,
//! and where the turn started.

use escapefield_onboard::geometry::Geometry;
use escapefield_scenario::ShapeCfg;
use escapefield_sim::log::{CollisionWith, RunLog};
use escapefield_world::obstacles::World;
use glam::DVec3;
use serde::Serialize;

use super::Analysis;
use crate::track::TrackOffset;

/// A turn has started once the track offset toward the side taken exceeds this, m.
pub const TURN_START_OFFSET_M: f64 = 0.2;
/// Sub-steps per log row when checking whether the follow point comes near an obstacle.
const BLOCK_SUBSTEPS: usize = 4;

/// The side on which the drone passed an obstacle, in the follow frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PassSide {
    /// The obstacle does not block the follow track.
    None,
    /// Passed on the left (+e_perp).
    Left,
    /// Passed on the right (-e_perp).
    Right,
    /// Passed over it.
    Over,
    /// Passed under it.
    Under,
    /// Stayed in front of it or behind it along the heading (a head-on hit, a stop).
    Ahead,
}

impl PassSide {
    /// The name used in `metrics.json`: `none`, `left`, `right`, `over`, `under` or `ahead`.
    pub fn as_str(&self) -> &'static str {
        match self {
            PassSide::None => "none",
            PassSide::Left => "left",
            PassSide::Right => "right",
            PassSide::Over => "over",
            PassSide::Under => "under",
            PassSide::Ahead => "ahead",
        }
    }

    /// The track offset toward this side, m: sideways for left/right,
    /// vertical for over/under; `None` for `none` and `ahead`.
    pub fn offset_toward_m(&self, o: &TrackOffset) -> Option<f64> {
        match self {
            PassSide::Left => Some(o.sideways_m),
            PassSide::Right => Some(-o.sideways_m),
            PassSide::Over => Some(o.vertical_m),
            PassSide::Under => Some(-o.vertical_m),
            PassSide::None | PassSide::Ahead => None,
        }
    }

    /// The side named by the largest component of a follow-frame direction (along, left, up).
    pub fn of_direction(d_frame: DVec3) -> PassSide {
        let a = d_frame.abs();
        if a.x >= a.y && a.x >= a.z {
            PassSide::Ahead
        } else if a.y >= a.z {
            if d_frame.y > 0.0 {
                PassSide::Left
            } else {
                PassSide::Right
            }
        } else if d_frame.z > 0.0 {
            PassSide::Over
        } else {
            PassSide::Under
        }
    }
}

impl std::fmt::Display for PassSide {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The metrics of one obstacle of the scenario file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleMetrics {
    /// 0-based index in the scenario file.
    pub index: usize,
    /// `cylinder`, `box` or `sphere`.
    pub shape: String,
    /// A drone on its follow track at its follow point's time would have come
    /// within `drone.radius_m + drone.clearance_m` of it.
    pub blocks_track: bool,
    /// The side the drone passed it on (`none` when it does not block the track).
    pub side: PassSide,
    /// Smallest clearance of the collision sphere to it, m (negative inside).
    pub min_clearance_m: f64,
    /// Time of the closest approach, s.
    pub closest_approach_s: f64,
    /// Drone position at the closest approach, m.
    pub closest_approach_m: DVec3,
    /// Whether the drone was ever abeam of it after the climb.
    pub abeam: bool,
    /// Largest absolute sideways track offset while abeam of it, m.
    pub max_sideways_offset_m: f64,
    /// Largest absolute vertical track offset while abeam of it, m.
    pub max_vertical_offset_m: f64,
    /// Clearance to it at the last moment before the closest approach when the
    /// track offset toward the side taken was still at most 0.2 m, m; `null`
    /// when it does not block the track or the drone was never that close.
    pub turn_start_distance_m: Option<f64>,
    /// Time of that moment, s.
    pub turn_start_s: Option<f64>,
    /// Drone position at that moment, m.
    pub turn_start_m: Option<DVec3>,
}

/// A moment the obstacles are evaluated at: a log row, or the collision.
struct Sample {
    t_s: f64,
    pos_m: DVec3,
    offset: TrackOffset,
}

/// One obstacle as seen from one sample.
#[derive(Clone, Copy)]
struct ObstacleAt {
    clearance_m: f64,
    /// Outward normal at the drone's nearest surface point (from it to the drone when outside).
    normal: DVec3,
    /// Extent of the obstacle along the track direction, m: [lo, hi] of p · e_par.
    along_lo_m: f64,
    along_hi_m: f64,
}

fn shape_name(cfg: &ShapeCfg) -> &'static str {
    match cfg {
        ShapeCfg::Cylinder { .. } => "cylinder",
        ShapeCfg::Box { .. } => "box",
        ShapeCfg::Sphere { .. } => "sphere",
    }
}

/// The extent of `g` along the unit direction `e`: (min, max) of p · e over the shape, m.
fn extent_along(g: &Geometry, e: DVec3) -> (f64, f64) {
    (-g.support(-e), g.support(e))
}

/// The per-obstacle metrics of a run, one per obstacle of its scenario, in order.
pub(crate) fn obstacle_metrics(log: &RunLog, an: &Analysis) -> Vec<ObstacleMetrics> {
    let sc = &log.scenario;
    if sc.obstacles.is_empty() {
        return Vec::new();
    }
    let mut world = World::new(sc);
    let n_obs = world.len().min(sc.obstacles.len());
    let radius_m = sc.drone.radius_m;
    let widen_m = sc.drone.radius_m + sc.drone.clearance_m;

    let mut samples: Vec<Sample> = log
        .rows
        .iter()
        .zip(&an.offsets)
        .map(|(r, o)| Sample {
            t_s: r.t_s,
            pos_m: r.pos_m,
            offset: *o,
        })
        .collect();
    if let Some(c) = log.collision {
        if let Some(offset) = an.track.offset(c.pos_m) {
            samples.push(Sample {
                t_s: c.t_s,
                pos_m: c.pos_m,
                offset,
            });
        }
    }
    if samples.is_empty() {
        // nothing flew: evaluate the start
        world.set_time(0.0);
        return (0..n_obs)
            .map(|i| ObstacleMetrics {
                index: i,
                shape: shape_name(&sc.obstacles[i].shape).to_string(),
                blocks_track: false,
                side: PassSide::None,
                min_clearance_m: world.clearance_to(i, sc.drone.start, radius_m),
                closest_approach_s: 0.0,
                closest_approach_m: sc.drone.start,
                abeam: false,
                max_sideways_offset_m: 0.0,
                max_vertical_offset_m: 0.0,
                turn_start_distance_m: None,
                turn_start_s: None,
                turn_start_m: None,
            })
            .collect();
    }

    let at: Vec<Vec<ObstacleAt>> = samples
        .iter()
        .map(|s| {
            world.set_time(s.t_s);
            let e = s.offset.nearest.frame.e_par;
            (0..n_obs)
                .map(|i| {
                    let (along_lo_m, along_hi_m) = extent_along(&world.geometry(i), e);
                    ObstacleAt {
                        clearance_m: world.clearance_to(i, s.pos_m, radius_m),
                        normal: world.normal(i, s.pos_m),
                        along_lo_m,
                        along_hi_m,
                    }
                })
                .collect()
        })
        .collect();
    let blocks = blocking(log, &mut world, n_obs);
    let collided_with = match log.collision.map(|c| c.with) {
        Some(CollisionWith::Obstacle(i)) => Some(i),
        _ => None,
    };

    (0..n_obs)
        .map(|i| {
            let clr = |k: usize| at[k][i].clearance_m;
            // closest approach: the collision itself for the obstacle hit
            let mut k_min = (0..samples.len())
                .min_by(|&a, &b| clr(a).total_cmp(&clr(b)))
                .unwrap_or(0);
            if collided_with == Some(i) && log.collision.is_some() && samples.len() > log.rows.len()
            {
                let kc = samples.len() - 1;
                if clr(kc) <= clr(k_min) {
                    k_min = kc;
                }
            }

            // abeam offsets after the climb
            let mut abeam = false;
            let (mut max_side, mut max_vert) = (0.0f64, 0.0f64);
            for (k, s) in samples.iter().enumerate().skip(an.after) {
                let q = s.offset.nearest.point_m.dot(s.offset.nearest.frame.e_par);
                let a = &at[k][i];
                if q >= a.along_lo_m - widen_m && q <= a.along_hi_m + widen_m {
                    abeam = true;
                    max_side = max_side.max(s.offset.sideways_m.abs());
                    max_vert = max_vert.max(s.offset.vertical_m.abs());
                }
            }

            let side = if blocks[i] {
                let s = &samples[k_min];
                PassSide::of_direction(s.offset.nearest.frame.to_frame(at[k_min][i].normal))
            } else {
                PassSide::None
            };

            let turn = turn_start(&samples, &at, i, k_min, side);
            ObstacleMetrics {
                index: i,
                shape: shape_name(&sc.obstacles[i].shape).to_string(),
                blocks_track: blocks[i],
                side,
                min_clearance_m: clr(k_min),
                closest_approach_s: samples[k_min].t_s,
                closest_approach_m: samples[k_min].pos_m,
                abeam,
                max_sideways_offset_m: max_side,
                max_vertical_offset_m: max_vert,
                turn_start_distance_m: turn.map(|t| t.0),
                turn_start_s: turn.map(|t| t.1),
                turn_start_m: turn.map(|t| t.2),
            }
        })
        .collect()
}

/// (clearance m, time s, position m) at the last moment up to sample `k_min`
/// when the offset toward `side` was at most [`TURN_START_OFFSET_M`],
/// interpolated between samples.
fn turn_start(
    samples: &[Sample],
    at: &[Vec<ObstacleAt>],
    i: usize,
    k_min: usize,
    side: PassSide,
) -> Option<(f64, f64, DVec3)> {
    let toward = |k: usize| side.offset_toward_m(&samples[k].offset);
    toward(k_min)?;
    let j = (0..=k_min)
        .rev()
        .find(|&k| toward(k).is_some_and(|o| o <= TURN_START_OFFSET_M))?;
    let (cj, tj, pj) = (at[j][i].clearance_m, samples[j].t_s, samples[j].pos_m);
    if j == k_min {
        return Some((cj, tj, pj));
    }
    let (a, b) = (toward(j)?, toward(j + 1)?);
    let f = if b > a {
        ((TURN_START_OFFSET_M - a) / (b - a)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cn, tn, pn) = (
        at[j + 1][i].clearance_m,
        samples[j + 1].t_s,
        samples[j + 1].pos_m,
    );
    Some((cj + f * (cn - cj), tj + f * (tn - tj), pj.lerp(pn, f)))
}

/// Whether each obstacle blocks the follow track: the follow point, at its
/// own time, comes within `radius_m + clearance_m` of it (checked at each row
/// and [`BLOCK_SUBSTEPS`] times between rows).
fn blocking(log: &RunLog, world: &mut World, n_obs: usize) -> Vec<bool> {
    let radius_m = log.scenario.drone.radius_m;
    let d0_m = log.scenario.drone.clearance_m;
    let rows = &log.rows;
    let mut blocks = vec![false; n_obs];
    for (j, r) in rows.iter().enumerate() {
        let next = rows.get(j + 1);
        let subs = if next.is_some() { BLOCK_SUBSTEPS } else { 1 };
        for sub in 0..subs {
            let f = sub as f64 / subs as f64;
            let (t_s, p_m) = match next {
                Some(n) => (r.t_s + f * (n.t_s - r.t_s), r.follow_m.lerp(n.follow_m, f)),
                None => (r.t_s, r.follow_m),
            };
            world.set_time(t_s);
            for (i, b) in blocks.iter_mut().enumerate() {
                if !*b && world.clearance_to(i, p_m, radius_m) < d0_m {
                    *b = true;
                }
            }
        }
    }
    blocks
}
