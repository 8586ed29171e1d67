//! Tracking of lidar clusters from scan to scan, and their velocities.
//!
//! Association: greedy nearest predicted centroid within a gate that grows
//! with the obstacle's size.
//!
//! Motion: the centroid of what a lidar sees of an obstacle is a poor
//! reference, because the visible part changes as the drone moves (it slides
//! over a large static surface). The displacement is taken per world axis
//! from the ends of the cluster's extent, between this scan and the track's
//! state up to `velocity_window_s` earlier, using only ends that are real
//! (not cut by the sensor's coverage):
//! - on an axis along the line of sight, the end facing the sensor (a surface
//!   measured in range, accurate) rather than the far end (a silhouette);
//! - on an axis across it, both ends are silhouettes: their mean.
//!
//! These per-scan velocities are smoothed by a first-order filter. A
//! component from silhouettes slower than a beam spacing over the baseline
//! is not reported (so at 25 m, with 3 deg rings, vertical motion below
//! about 2.6 m/s is not seen). A track is reported moving only when all of
//! these hold:
//! - it has been seen `min_track_hits` times, and its last
//!   `min_track_hits - 1` measurements each agreed with the one before
//!   (within `consistency_mps` or 30 %): fragments of a surface re-associated
//!   from scan to scan jump;
//! - its smoothed speed exceeds `static_speed_mps` plus the apparent speed
//!   the silhouette of a static obstacle of its size can have from a sensor
//!   moving across the line of sight: `size/2 * v_across / range`;
//! - its velocity is not within `with_sensor_fraction` of the sensor's own:
//!   where a surface is seen at grazing incidence the lidar's hit points
//!   slide along it with the sensor;
//! - it is no larger than `max_moving_size_m` (its box diagonal): what a
//!   lidar sees of a large obstacle changes with the viewpoint (faces seen
//!   at grazing incidence break into pieces that slide with the sensor,
//!   faces come into view as the drone passes) faster than any plausible
//!   motion, so it is taken as static;
//! - no part of it is hidden by a nearer obstacle, out of range or beyond the
//!   azimuth field of view (then what is seen of it changes for other
//!   reasons than its motion). So a moving obstacle is recognised against
//!   the sky, the ground or a farther background, not while partly hidden.

use std::collections::VecDeque;

use glam::DVec3;

use super::cluster::Cluster;
use super::describe::aabb_gap;
use super::{ObstacleShape, PerceptionConfig, TrackedObstacle};

/// One past observation of a track.
#[derive(Debug, Clone, Copy)]
struct Obs {
    t_s: f64,
    lo_m: DVec3,
    hi_m: DVec3,
    lo_cut: [bool; 3],
    hi_cut: [bool; 3],
}

impl Obs {
    fn of(t_s: f64, c: &Cluster) -> Obs {
        Obs {
            t_s,
            lo_m: c.lo_m,
            hi_m: c.hi_m,
            lo_cut: c.lo_cut,
            hi_cut: c.hi_cut,
        }
    }
}

#[derive(Debug, Clone)]
struct Track {
    id: u64,
    t_s: f64,
    centroid_m: DVec3,
    /// Observations within the velocity window, oldest first (the newest is now).
    history: VecDeque<Obs>,
    /// Smoothed velocity, m/s.
    vel_mps: DVec3,
    /// The speed below which this track is reported static, m/s.
    static_below_mps: f64,
    /// The sensor's velocity at the last scan, m/s.
    sensor_vel_mps: DVec3,
    /// The last per-scan velocity measurement, m/s.
    last_meas_mps: Option<DVec3>,
    /// Consecutive measurements that agreed with the one before.
    consistent: u32,
    /// Per axis, the speed a silhouette's beam spacing over the velocity
    /// baseline amounts to: components slower than it are not reported, m/s.
    quantum_mps: DVec3,
    /// The latest cluster was cut at its sides (hidden, out of range, fov edge).
    side_cut: bool,
    hits: u32,
}

impl Track {
    fn reported_vel(&self, cfg: &PerceptionConfig) -> DVec3 {
        let mut v = self.vel_mps;
        for k in 0..3 {
            if v[k].abs() < self.quantum_mps[k] {
                v[k] = 0.0;
            }
        }
        let seen = self.hits >= cfg.min_track_hits && self.consistent + 1 >= cfg.min_track_hits;
        let fast = v.length() > self.static_below_mps;
        // A point sliding along a surface seen at grazing incidence moves
        // with the sensor: an apparent velocity near the sensor's is that.
        let vs = self.sensor_vel_mps;
        let with_sensor = vs.length() > cfg.static_speed_mps
            && (v - vs).length() < cfg.with_sensor_fraction * vs.length();
        let small = self.diag_m() <= cfg.max_moving_size_m;
        if seen && fast && !with_sensor && !self.side_cut && small {
            v
        } else {
            DVec3::ZERO
        }
    }

    /// The gap between its latest box moved by `shift_m` and the box
    /// `lo_m`-`hi_m` (0 where they overlap), m.
    fn box_gap_m(&self, shift_m: DVec3, lo_m: DVec3, hi_m: DVec3) -> f64 {
        self.history.back().map_or(0.0, |o| {
            aabb_gap(o.lo_m + shift_m, o.hi_m + shift_m, lo_m, hi_m)
        })
    }

    fn diag_m(&self) -> f64 {
        self.history
            .back()
            .map_or(0.0, |o| (o.hi_m - o.lo_m).length())
    }
}

/// The tracks kept between scans.
#[derive(Debug, Clone, Default)]
pub(crate) struct Tracker {
    tracks: Vec<Track>,
    next_id: u64,
    last_t_s: f64,
}

/// Along-the-line-of-sight threshold on a component of the unit line of sight.
const ALONG_LOS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Whether [`displacement`] from `prev` to `cur` has a real (uncut) end to
/// measure on every axis.
fn measurable(prev: &Obs, cur: &Obs) -> bool {
    (0..3).all(|k| (!prev.lo_cut[k] && !cur.lo_cut[k]) || (!prev.hi_cut[k] && !cur.hi_cut[k]))
}

/// The displacement of an obstacle from `prev` to `cur`, m, seen along the
/// unit line of sight `los` (see the module comment), and per axis whether it
/// came from silhouettes (whose positions are only known to a beam spacing).
/// An axis with no real end in both is taken as not moved.
fn displacement(prev: &Obs, cur: &Obs, los: DVec3) -> (DVec3, [bool; 3]) {
    let mut d = DVec3::ZERO;
    let mut silhouette = [false; 3];
    for k in 0..3 {
        let lo_ok = !prev.lo_cut[k] && !cur.lo_cut[k];
        let hi_ok = !prev.hi_cut[k] && !cur.hi_cut[k];
        let dlo = cur.lo_m[k] - prev.lo_m[k];
        let dhi = cur.hi_m[k] - prev.hi_m[k];
        d[k] = if los[k].abs() >= ALONG_LOS {
            // The facing end: the low one when looking toward +k.
            let (front_ok, front, back_ok, back) = if los[k] > 0.0 {
                (lo_ok, dlo, hi_ok, dhi)
            } else {
                (hi_ok, dhi, lo_ok, dlo)
            };
            match (front_ok, back_ok) {
                (true, _) => front,
                (false, true) => back,
                _ => 0.0,
            }
        } else {
            silhouette[k] = true;
            match (lo_ok, hi_ok) {
                (true, true) => 0.5 * (dlo + dhi),
                (true, false) => dlo,
                (false, true) => dhi,
                (false, false) => 0.0,
            }
        };
    }
    (d, silhouette)
}

impl Tracker {
    /// Time of the last update, s (0 before any).
    pub(crate) fn last_t_s(&self) -> f64 {
        self.last_t_s
    }

    /// Folds in the clusters of a scan taken at `t_s` from `origin_m` by a
    /// sensor moving at `sensor_vel_mps`, and returns the obstacles it sees.
    pub(crate) fn update(
        &mut self,
        cfg: &PerceptionConfig,
        t_s: f64,
        origin_m: DVec3,
        sensor_vel_mps: DVec3,
        clusters: Vec<Cluster>,
    ) -> Vec<TrackedObstacle> {
        if t_s < self.last_t_s {
            // Time ran backwards (a restart): nothing to associate with.
            self.tracks.clear();
        }
        self.last_t_s = t_s;
        let keep_s = cfg.track_keep_s.max(0.0);
        self.tracks.retain(|tr| t_s - tr.t_s <= keep_s);

        // Candidate pairs within the gate, nearest first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (ti, tr) in self.tracks.iter().enumerate() {
            let dt = (t_s - tr.t_s).max(0.0);
            let predicted = tr.centroid_m + tr.reported_vel(cfg) * dt;
            for (ci, c) in clusters.iter().enumerate() {
                let dist = (c.centroid_m - predicted).length();
                let gate = cfg.track_gate_m + 0.5 * tr.diag_m().max((c.hi_m - c.lo_m).length());
                let boxes_near = !cfg.gate_by_box_gap
                    || tr.box_gap_m(predicted - tr.centroid_m, c.lo_m, c.hi_m) <= cfg.track_gate_m;
                if dist <= gate && boxes_near {
                    pairs.push((dist, ti, ci));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut track_of: Vec<Option<usize>> = vec![None; clusters.len()];
        let mut track_used = vec![false; self.tracks.len()];
        for &(_, ti, ci) in &pairs {
            if !track_used[ti] && track_of[ci].is_none() {
                track_used[ti] = true;
                track_of[ci] = Some(ti);
            }
        }

        let window_s = cfg.velocity_window_s.max(0.0);
        let gain = cfg.velocity_gain.clamp(0.0, 1.0);
        let mut next_tracks = Vec::with_capacity(clusters.len() + self.tracks.len());
        let mut out = Vec::with_capacity(clusters.len());
        for (ci, c) in clusters.into_iter().enumerate() {
            let rel = c.centroid_m - origin_m;
            let range_m = rel.length().max(1.0);
            let los = rel / range_m;
            let across_mps = (sensor_vel_mps - los * sensor_vel_mps.dot(los)).length();
            let size_m = (c.hi_m - c.lo_m).length();
            let static_below_mps = cfg.static_speed_mps + 0.5 * size_m * across_mps / range_m;
            let now = Obs::of(t_s, &c);
            let mut track = match track_of[ci] {
                Some(ti) => {
                    let mut tr = self.tracks[ti].clone();
                    while tr
                        .history
                        .front()
                        .is_some_and(|o| t_s - o.t_s > window_s + 1e-9)
                        && tr.history.len() > 1
                    {
                        tr.history.pop_front();
                    }
                    // The baseline: the oldest observation in the window with a
                    // real end on every axis to measure against (one cut by the
                    // range as the obstacle came into view measures nothing,
                    // and taken as not moved it held a crosser's velocity at
                    // zero for the whole window), else the oldest.
                    let base = if cfg.measurable_baseline {
                        tr.history
                            .iter()
                            .find(|o| measurable(o, &now))
                            .or(tr.history.front())
                    } else {
                        tr.history.front()
                    };
                    if let Some(old) = base {
                        let dt = t_s - old.t_s;
                        if dt > 1e-6 && t_s - tr.t_s > 1e-6 {
                            let (d, silhouette) = displacement(old, &now, los);
                            let v_meas = d / dt;
                            // A silhouette's position is known to a beam spacing.
                            let (az_m, el_m) = c.spacing_m;
                            let q = [az_m, az_m, el_m];
                            tr.quantum_mps = DVec3::from_array(std::array::from_fn(|k| {
                                if silhouette[k] {
                                    q[k] / dt
                                } else {
                                    0.0
                                }
                            }));
                            if v_meas.is_finite() && v_meas.length() <= cfg.max_obstacle_speed_mps {
                                tr.vel_mps += (v_meas - tr.vel_mps) * gain;
                                let agrees = tr.last_meas_mps.is_some_and(|prev| {
                                    (v_meas - prev).length()
                                        <= cfg.consistency_mps.max(0.3 * v_meas.length())
                                });
                                tr.consistent = if agrees { tr.consistent + 1 } else { 0 };
                                tr.last_meas_mps = Some(v_meas);
                            } else {
                                tr.consistent = 0;
                            }
                            tr.hits = tr.hits.saturating_add(1);
                        }
                    }
                    tr
                }
                None => {
                    self.next_id += 1;
                    Track {
                        id: self.next_id,
                        t_s,
                        centroid_m: c.centroid_m,
                        history: VecDeque::new(),
                        vel_mps: DVec3::ZERO,
                        static_below_mps,
                        sensor_vel_mps,
                        last_meas_mps: None,
                        consistent: 0,
                        quantum_mps: DVec3::ZERO,
                        side_cut: c.side_cut,
                        hits: 1,
                    }
                }
            };
            track.t_s = t_s;
            track.centroid_m = c.centroid_m;
            track.static_below_mps = static_below_mps;
            track.sensor_vel_mps = sensor_vel_mps;
            track.side_cut = c.side_cut;
            if track.history.back().is_none_or(|o| t_s - o.t_s > 1e-6) {
                track.history.push_back(now);
            }
            out.push(TrackedObstacle {
                id: track.id,
                t_s,
                shape: ObstacleShape::Points(c.points),
                vel_mps: track.reported_vel(cfg),
            });
            next_tracks.push(track);
        }
        for (ti, tr) in self.tracks.drain(..).enumerate() {
            if !track_used[ti] {
                next_tracks.push(tr);
            }
        }
        self.tracks = next_tracks;
        out
    }
}
