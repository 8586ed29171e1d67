//! Clustering of one lidar scan: beams to world points, ground removed,
//! obstacles found by a flood fill over the beam grid (O(beams)), the points
//! where the sensor's coverage ends marked `cut`, large clusters thinned.
//!
//! Two neighbouring beams see the same obstacle when their points are closer
//! than `cluster_gap_m`, or when the line between the points makes at least
//! `cluster_min_angle_rad` with the farther beam (the criterion of
//! Bogoslavskyi and Stachniss, "Fast range image-based segmentation of
//! sparse 3D laser scans", 2016): a surface seen up to 90 deg minus that
//! angle off its normal stays one cluster at any range, a jump in depth
//! splits.

use glam::DVec3;

use super::obstacle::SUPPORT_TIE_M;
use super::{LidarScan, PerceptionConfig, SurfacePoint};

/// Beam kinds in the scratch grid.
const NO_RETURN: u8 = 0;
const GROUND: u8 = 1;
const POINT: u8 = 2;

/// Per-point flags.
const F_CUT: u8 = 1;
const F_CONTACT: u8 = 2;
const F_BOUNDARY: u8 = 4;
/// Cut for a reason other than the top or bottom ring of the field of view:
/// hidden, out of range, or at the azimuth edge.
const F_SIDE_CUT: u8 = 8;
/// Kept when the cluster is thinned (an extreme or the nearest point).
const F_KEEP: u8 = 16;

/// Beam angle assumed where the scan's directions do not give one, rad (3 deg).
const FALLBACK_BEAM_ANGLE_RAD: f64 = 0.052;

/// Points within this height of the drone's altitude, beyond its corridor's
/// half-width, are never thinned away (the corridor test needs them), m.
const BAND_MARGIN_M: f64 = 1.0;

/// A point within this many azimuth beam spacings (at the maximum range) of
/// the maximum range, next to a beam without return, is where a surface runs
/// on out of range.
const RANGE_CUT_BEAMS: f64 = 2.0;

/// Spacing of the points kept near the drone's altitude in a thinned
/// cluster, m (well below the corridor's 2.6 m width, so that a face across
/// the corridor keeps a point in it).
const BAND_SPACING_M: f64 = 0.5;

/// Label of a beam not (yet) in a cluster.
const UNLABELED: u32 = u32::MAX;

/// One obstacle as one scan sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cluster {
    /// Its surface points (thinned), with footprint points at z = 0 where it
    /// reaches down to the ground, m.
    pub points: Vec<SurfacePoint>,
    /// Mean of all its points, m.
    pub centroid_m: DVec3,
    /// Bounds of all its points, m.
    pub lo_m: DVec3,
    /// Bounds of all its points, m.
    pub hi_m: DVec3,
    /// Per world axis: the lower bound is reached only at cut points.
    pub lo_cut: [bool; 3],
    /// Per world axis: the upper bound is reached only at cut points.
    pub hi_cut: [bool; 3],
    /// Spacing of neighbouring beams in azimuth and in elevation at the
    /// cluster's mean range, m.
    pub spacing_m: (f64, f64),
    /// Some of it is hidden, out of range or beyond the azimuth field of
    /// view: what is seen of it may change for reasons other than its motion.
    pub side_cut: bool,
}

/// Buffers reused from scan to scan.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    pts: Vec<DVec3>,
    range: Vec<f64>,
    kind: Vec<u8>,
    label: Vec<u32>,
    flags: Vec<u8>,
    stack: Vec<u32>,
    members: Vec<u32>,
    az_chord: Vec<f64>,
    el_chord: Vec<f64>,
    az_sc: Vec<(f64, f64)>,
    el_sc: Vec<(f64, f64)>,
}

/// The chord between two beam directions (about the angle between them, rad),
/// or the fallback when it is not finite.
fn chord(a: DVec3, b: DVec3) -> f64 {
    let c = (a - b).length();
    if c.is_finite() {
        c
    } else {
        FALLBACK_BEAM_ANGLE_RAD
    }
}

/// Clusters `scan`, taken from `origin_m`.
pub(crate) fn cluster_scan(
    cfg: &PerceptionConfig,
    scan: &LidarScan,
    origin_m: DVec3,
    s: &mut Scratch,
) -> Vec<Cluster> {
    let n_az = scan.azimuth_count;
    if n_az == 0 {
        return Vec::new();
    }
    let n_ring = scan.ring_count.min(scan.beams.len() / n_az);
    let n = n_ring * n_az;
    if n == 0 {
        return Vec::new();
    }
    let max_range = if scan.max_range_m.is_finite() && scan.max_range_m > 0.0 {
        scan.max_range_m
    } else {
        f64::INFINITY
    };
    let gap = if cfg.cluster_gap_m.is_finite() {
        cfg.cluster_gap_m.max(0.0)
    } else {
        1.0
    };
    let tan_min = if cfg.cluster_min_angle_rad.is_finite() {
        cfg.cluster_min_angle_rad.clamp(0.0, 1.5).tan()
    } else {
        (10f64).to_radians().tan()
    };
    let ground = if cfg.ground_margin_m.is_finite() {
        cfg.ground_margin_m
    } else {
        0.3
    };
    let beams = &scan.beams[..n];

    // Beam angles per ring (azimuth) and per pair of rings (elevation).
    s.az_chord.clear();
    s.el_chord.clear();
    for ring in 0..n_ring {
        let b0 = beams[ring * n_az].dir_world;
        s.az_chord.push(if n_az > 1 {
            chord(b0, beams[ring * n_az + 1].dir_world)
        } else {
            FALLBACK_BEAM_ANGLE_RAD
        });
        if ring + 1 < n_ring {
            s.el_chord
                .push(chord(b0, beams[(ring + 1) * n_az].dir_world));
        }
    }
    let max_el_chord = if s.el_chord.is_empty() {
        FALLBACK_BEAM_ANGLE_RAD
    } else {
        s.el_chord.iter().copied().fold(0.0f64, f64::max)
    };
    let max_az_chord = s.az_chord.iter().copied().fold(0.0f64, f64::max);
    let range_cut_from = max_range - (gap + RANGE_CUT_BEAMS * max_range * max_az_chord);
    let gap2 = gap * gap;
    // Same surface: closer than the gap, or the line between the two points
    // makes at least the minimum angle with the farther beam (Bogoslavskyi &
    // Stachniss 2016); the sine and cosine of the beam angle from its chord.
    let sin_cos = |c: f64| (c * (1.0 - 0.25 * c * c).max(0.0).sqrt(), 1.0 - 0.5 * c * c);
    s.az_sc.clear();
    s.az_sc.extend(s.az_chord.iter().map(|&c| sin_cos(c)));
    s.el_sc.clear();
    s.el_sc.extend(s.el_chord.iter().map(|&c| sin_cos(c)));
    let same = |pi: DVec3, ri: f64, pj: DVec3, rj: f64, (sin, cos): (f64, f64)| {
        if (pi - pj).length_squared() <= gap2 {
            return true;
        }
        let (near, far) = if ri < rj { (ri, rj) } else { (rj, ri) };
        let den = far - near * cos;
        den <= 0.0 || near * sin >= tan_min * den
    };

    // Beams to points.
    s.pts.clear();
    s.pts.resize(n, DVec3::ZERO);
    s.range.clear();
    s.range.resize(n, f64::INFINITY);
    s.kind.clear();
    s.kind.resize(n, NO_RETURN);
    for (i, b) in beams.iter().enumerate() {
        let r = b.range_m;
        if r > 0.0 && r <= max_range && r.is_finite() {
            let p = origin_m + b.dir_world * r;
            if p.is_finite() {
                s.pts[i] = p;
                s.range[i] = r;
                s.kind[i] = if p.z < ground { GROUND } else { POINT };
            }
        }
    }
    s.label.clear();
    s.label.resize(n, UNLABELED);
    s.flags.clear();
    s.flags.resize(n, 0);

    let band = cfg.drone_radius_m.max(0.0) + cfg.clearance_m.max(0.0) + BAND_MARGIN_M;
    let mut clusters = Vec::new();
    for seed in 0..n {
        if s.kind[seed] != POINT || s.label[seed] != UNLABELED {
            continue;
        }
        let id = clusters.len() as u32;
        s.label[seed] = id;
        s.stack.clear();
        s.stack.push(seed as u32);
        s.members.clear();
        while let Some(i) = s.stack.pop() {
            let i = i as usize;
            s.members.push(i as u32);
            let (ring, az) = (i / n_az, i % n_az);
            let (pi, ri) = (s.pts[i], s.range[i]);
            let mut flags = 0u8;
            // (neighbour index or None at the grid's edge, beam angle)
            let left = if az > 0 {
                Some(i - 1)
            } else if scan.azimuth_wraps && n_az > 2 {
                Some(i + n_az - 1)
            } else {
                None
            };
            let right = if az + 1 < n_az {
                Some(i + 1)
            } else if scan.azimuth_wraps && n_az > 2 {
                Some(i + 1 - n_az)
            } else {
                None
            };
            let down = (ring > 0).then(|| i - n_az);
            let up = (ring + 1 < n_ring).then_some(i + n_az);
            let el_down = if ring > 0 {
                s.el_sc[ring - 1]
            } else {
                (0.0, 1.0)
            };
            let el_up = s.el_sc.get(ring).copied().unwrap_or((0.0, 1.0));
            // (neighbour, sine and cosine of the beam angle, whether it is an
            // azimuth neighbour)
            let nbrs = [
                (left, s.az_sc[ring], true),
                (right, s.az_sc[ring], true),
                (down, el_down, false),
                (up, el_up, false),
            ];
            for (nb, beam_angle, azimuth) in nbrs {
                let Some(j) = nb else {
                    flags |= F_CUT | F_BOUNDARY;
                    if azimuth {
                        flags |= F_SIDE_CUT;
                    }
                    continue;
                };
                match s.kind[j] {
                    POINT => {
                        let rj = s.range[j];
                        if same(pi, ri, s.pts[j], rj, beam_angle) {
                            if s.label[j] == UNLABELED {
                                s.label[j] = id;
                                s.stack.push(j as u32);
                            }
                        } else {
                            flags |= F_BOUNDARY;
                            if rj < ri {
                                // A nearer obstacle hides what lies beyond this point.
                                flags |= F_CUT | F_SIDE_CUT;
                            }
                        }
                    }
                    GROUND => {
                        flags |= F_BOUNDARY;
                        let rj = s.range[j];
                        if rj < ri || same(pi, ri, s.pts[j], rj, beam_angle) {
                            // It stands on the ground, or the ground hides its lower part.
                            flags |= F_CONTACT;
                        }
                    }
                    _ => {
                        flags |= F_BOUNDARY;
                        if ri >= range_cut_from {
                            // The surface runs on out of range.
                            flags |= F_CUT | F_SIDE_CUT;
                        }
                    }
                }
            }
            s.flags[i] = flags;
        }
        clusters.push(build_cluster(cfg, s, n_az, origin_m, band, (max_az_chord, max_el_chord)));
    }
    clusters
}

/// The cluster of the beams in `s.members`.
fn build_cluster(
    cfg: &PerceptionConfig,
    s: &mut Scratch,
    n_az: usize,
    origin_m: DVec3,
    band_m: f64,
    chords: (f64, f64),
) -> Cluster {
    let count = s.members.len();
    let mut sum = DVec3::ZERO;
    let mut range_sum = 0.0;
    let mut nearest = s.members[0] as usize;
    let mut n_contact = 0usize;
    let mut side_cut = false;
    // Per axis: extremes over all points and over the points not cut, with
    // the beams that reach them (kept when thinning).
    let mut lo = [(f64::INFINITY, usize::MAX); 3];
    let mut hi = [(f64::NEG_INFINITY, usize::MAX); 3];
    let mut lo_known = [(f64::INFINITY, usize::MAX); 3];
    let mut hi_known = [(f64::NEG_INFINITY, usize::MAX); 3];
    for &i in &s.members {
        let i = i as usize;
        let p = s.pts[i].to_array();
        let f = s.flags[i];
        sum += s.pts[i];
        range_sum += s.range[i];
        if s.range[i] < s.range[nearest] {
            nearest = i;
        }
        n_contact += usize::from(f & F_CONTACT != 0);
        side_cut |= f & F_SIDE_CUT != 0;
        let known = f & F_CUT == 0;
        for k in 0..3 {
            if p[k] < lo[k].0 {
                lo[k] = (p[k], i);
            }
            if p[k] > hi[k].0 {
                hi[k] = (p[k], i);
            }
            if known && p[k] < lo_known[k].0 {
                lo_known[k] = (p[k], i);
            }
            if known && p[k] > hi_known[k].0 {
                hi_known[k] = (p[k], i);
            }
        }
    }
    for &(_, i) in lo.iter().chain(&hi).chain(&lo_known).chain(&hi_known) {
        if i != usize::MAX {
            s.flags[i] |= F_KEEP;
        }
    }
    s.flags[nearest] |= F_KEEP;
    let centroid_m = sum / count as f64;
    let mean_range = range_sum / count as f64;
    let spacing_m = (mean_range * chords.0, mean_range * chords.1);

    // Thin: keep the points that carry the shape (the cluster's boundary in
    // the beam grid, which holds its silhouette and its cut points; the
    // nearest point; the extremes) and a sub-lattice of the rest: every
    // `stride`-th beam in both directions, and near the drone's altitude,
    // where the corridor test needs them, at about BAND_SPACING_M.
    let cap = cfg.max_points_per_cluster.max(1);
    let stride = if count <= cap {
        1
    } else {
        ((2.0 * count as f64 / cap as f64).sqrt().ceil() as usize).max(2)
    };
    let mut points = Vec::with_capacity(if stride == 1 { count } else { 2 * cap } + n_contact);
    for &i in &s.members {
        let i = i as usize;
        let p = s.pts[i];
        let f = s.flags[i];
        let keep = stride == 1 || f & (F_BOUNDARY | F_KEEP) != 0 || {
            let (ring, az) = (i / n_az, i % n_az);
            (ring % stride == 0 && az % stride == 0)
                || ((p.z - origin_m.z).abs() <= band_m && {
                    let el = s
                        .el_chord
                        .get(ring)
                        .copied()
                        .unwrap_or(FALLBACK_BEAM_ANGLE_RAD);
                    let r = s.range[i];
                    // Truncating casts: floor, saturating, NaN to 0.
                    let k_az = ((BAND_SPACING_M / (r * s.az_chord[ring])) as usize).clamp(1, 64);
                    let k_el = ((BAND_SPACING_M / (r * el)) as usize).clamp(1, 64);
                    ring % k_el == 0 && az % k_az == 0
                })
        };
        if !keep {
            continue;
        }
        points.push(SurfacePoint {
            pos_m: p,
            cut: f & F_CUT != 0,
        });
        if f & F_CONTACT != 0 {
            points.push(SurfacePoint {
                pos_m: DVec3::new(p.x, p.y, 0.0),
                cut: false,
            });
        }
    }
    let mut lo_m = DVec3::new(lo[0].0, lo[1].0, lo[2].0);
    let hi_m = DVec3::new(hi[0].0, hi[1].0, hi[2].0);
    // Which bounds are reached only at cut points (footprints are not cut).
    let mut lo_cut: [bool; 3] = std::array::from_fn(|k| lo_known[k].0 > lo[k].0 + SUPPORT_TIE_M);
    let hi_cut: [bool; 3] = std::array::from_fn(|k| hi_known[k].0 < hi[k].0 - SUPPORT_TIE_M);
    if n_contact > 0 {
        lo_m.z = lo_m.z.min(0.0);
        lo_cut[2] = false;
    }
    Cluster {
        points,
        centroid_m,
        lo_m,
        hi_m,
        lo_cut,
        hi_cut,
        spacing_m,
        side_cut,
    }
}
