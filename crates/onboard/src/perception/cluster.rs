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
use super::{count_corrupt, LidarScan, PerceptionConfig, SurfacePoint};

/// Labels of the beams in the scratch grid that are not (yet) in a cluster.
const NO_RETURN: u32 = u32::MAX;
const GROUND: u32 = u32::MAX - 1;
const UNLABELED: u32 = u32::MAX - 2;
// The label pass adds "below the ground" to UNLABELED.
const _: () = assert!(GROUND == UNLABELED + 1);

/// Per-point flags.
const F_CUT: u8 = 1;
const F_CONTACT: u8 = 2;
const F_BOUNDARY: u8 = 4;
/// Cut for a reason other than the top or bottom ring of the field of view:
/// hidden, out of range, or at the azimuth edge.
const F_SIDE_CUT: u8 = 8;
/// Kept when the cluster is thinned (an extreme or the nearest point).
const F_KEEP: u8 = 16;
/// On the ring at the upper / lower edge of the field of view: the
/// obstacle may go on above / below it.
const F_TOP: u8 = 32;
const F_BOTTOM: u8 = 64;

/// Beam angle assumed where the scan's directions do not give one, rad (3 deg).
const FALLBACK_BEAM_ANGLE_RAD: f64 = 0.052;

/// Height of a one-ring scan's columns above the sensor where the configured
/// top is not finite, m.
const FALLBACK_COLUMN_HEIGHT_M: f64 = 1000.0;

/// Returns beyond this are not lidar returns, whatever the scan's stated
/// maximum range, m (10 km).
const MAX_PLAUSIBLE_RANGE_M: f64 = 1e4;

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

/// A beam of the cluster being grown: where it is in the grid, its point
/// and range, and its flags.
#[derive(Debug, Clone, Copy, Default)]
struct Member {
    pos_m: DVec3,
    range_m: f64,
    ring: u32,
    az: u32,
    flags: u8,
}

/// Buffers reused from scan to scan.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Per beam: its cluster, or NO_RETURN, GROUND or UNLABELED (a point not
    /// yet in a cluster).
    label: Vec<u32>,
    /// Flood-fill stack: beam index, ring, azimuth step.
    stack: Vec<(u32, u32, u32)>,
    /// The cluster being grown.
    members: Vec<Member>,
    az_chord: Vec<f64>,
    el_chord: Vec<f64>,
    /// Sine and cosine of the beam angles.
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

/// The scan's beams as a grid, with what the same-surface test needs.
struct Grid<'a> {
    beams: &'a [super::LidarBeam],
    origin_m: DVec3,
    /// Squared `cluster_gap_m`, m².
    gap2_m2: f64,
    /// Tangent of `cluster_min_angle_rad`.
    tan_min: f64,
    /// A point at this range or beyond, next to a beam without return, is
    /// where a surface runs on out of range, m.
    range_cut_from_m: f64,
}

/// The beam being grown from: its cluster, point (m) and range (m).
struct Here {
    id: u32,
    pi: DVec3,
    ri: f64,
}

impl Grid<'_> {
    /// Beam `j`'s point and range, m (valid where its label is not NO_RETURN).
    #[inline(always)]
    fn point(&self, j: usize) -> (DVec3, f64) {
        let b = &self.beams[j];
        (self.origin_m + b.dir_world * b.range_m, b.range_m)
    }

    /// Same surface: closer than the gap, or the line between the two points
    /// makes at least the minimum angle with the farther beam (Bogoslavskyi &
    /// Stachniss 2016); `(sin, cos)` of the angle between the beams.
    #[inline(always)]
    fn same(&self, pi: DVec3, ri: f64, pj: DVec3, rj: f64, (sin, cos): (f64, f64)) -> bool {
        if (pi - pj).length_squared() <= self.gap2_m2 {
            return true;
        }
        let (near, far) = if ri < rj { (ri, rj) } else { (rj, ri) };
        let den = far - near * cos;
        den <= 0.0 || near * sin >= self.tan_min * den
    }

    /// The neighbour `j` (at `(ring, azimuth step)`, `sc` the sine and
    /// cosine of the angle between the two beams) of the beam `here`: joins
    /// it to `here`'s cluster (and to the stack) when it is an unlabelled
    /// point of the same surface; `here`'s flags that it gives.
    #[inline(always)]
    fn neighbour(
        &self,
        here: &Here,
        j: usize,
        (ring_j, az_j): (usize, usize),
        sc: (f64, f64),
        label: &mut [u32],
        stack: &mut Vec<(u32, u32, u32)>,
    ) -> u8 {
        let label_j = label[j];
        match label_j {
            NO_RETURN => {
                if here.ri >= self.range_cut_from_m {
                    // The surface runs on out of range.
                    F_BOUNDARY | F_CUT | F_SIDE_CUT
                } else {
                    F_BOUNDARY
                }
            }
            GROUND => {
                let (pj, rj) = self.point(j);
                if rj < here.ri || self.same(here.pi, here.ri, pj, rj, sc) {
                    // It stands on the ground, or the ground hides its lower part.
                    F_BOUNDARY | F_CONTACT
                } else {
                    F_BOUNDARY
                }
            }
            _ if label_j == here.id => 0,
            _ => {
                let (pj, rj) = self.point(j);
                if self.same(here.pi, here.ri, pj, rj, sc) {
                    if label_j == UNLABELED {
                        label[j] = here.id;
                        stack.push((j as u32, ring_j as u32, az_j as u32));
                    }
                    0
                } else if rj < here.ri {
                    // A nearer obstacle hides what lies beyond this point.
                    F_BOUNDARY | F_CUT | F_SIDE_CUT
                } else {
                    F_BOUNDARY
                }
            }
        }
    }
}

/// Clusters `scan`, taken from `origin_m` (finite); also the number of its
/// corrupt beams ([`super::LidarBeam::is_corrupt`]), counted in the same pass.
pub(crate) fn cluster_scan(
    cfg: &PerceptionConfig,
    scan: &LidarScan,
    origin_m: DVec3,
    s: &mut Scratch,
) -> (Vec<Cluster>, u64) {
    let n_az = scan.azimuth_count;
    if n_az == 0 {
        return (Vec::new(), count_corrupt(&scan.beams));
    }
    let n_ring = scan.ring_count.min(scan.beams.len() / n_az);
    let n = n_ring * n_az;
    if n == 0 || n >= UNLABELED as usize {
        return (Vec::new(), count_corrupt(&scan.beams));
    }
    // Beams beyond the grid are not clustered, only counted.
    let mut corrupt = count_corrupt(&scan.beams[n..]);
    let max_range = if scan.max_range_m.is_finite() && scan.max_range_m > 0.0 {
        scan.max_range_m.min(MAX_PLAUSIBLE_RANGE_M)
    } else {
        MAX_PLAUSIBLE_RANGE_M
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
    let sin_cos = |c: f64| (c * (1.0 - 0.25 * c * c).max(0.0).sqrt(), 1.0 - 0.5 * c * c);
    s.az_sc.clear();
    s.az_sc.extend(s.az_chord.iter().map(|&c| sin_cos(c)));
    s.el_sc.clear();
    s.el_sc.extend(s.el_chord.iter().map(|&c| sin_cos(c)));
    let grid = Grid {
        beams,
        origin_m,
        gap2_m2: gap * gap,
        tan_min,
        range_cut_from_m: range_cut_from,
    };

    // Labels of the beams: no return, ground, or a point of an obstacle.
    // Branch-free: a scan mixes the three kinds beam by beam. (`r <= max_range`
    // with a finite `max_range` also refuses an infinite or NaN range.)
    s.label.clear();
    s.label.resize(n, NO_RETURN);
    let origin_z = origin_m.z;
    // Whether a beam without a return may be corrupt: anything but a unit
    // direction with a range beyond the maximum (a sensor's plain "no return").
    let mut suspect = false;
    for (label, b) in s.label.iter_mut().zip(beams) {
        let r = b.range_m;
        // A direction that is not unit (or not finite) is a corrupt beam.
        let unit = (b.dir_world.length_squared() - 1.0).abs() < 0.01;
        let returned = (r > 0.0) & (r <= max_range) & unit;
        let below = origin_z + b.dir_world.z * r < ground;
        *label = if returned {
            UNLABELED + u32::from(below)
        } else {
            NO_RETURN
        };
        suspect |= !returned & !(unit & (r > max_range));
    }
    // The corrupt ones, counted only where there may be any (a beam with a
    // return is never corrupt).
    if suspect {
        corrupt += count_corrupt(beams);
    }

    let band = cfg.drone_radius_m.max(0.0) + cfg.clearance_m.max(0.0) + BAND_MARGIN_M;
    // One ring says nothing of how tall what it meets is: each point stands
    // for a column from the ground to above the altitude band.
    let column_top_m = (n_ring == 1).then(|| {
        if cfg.ring_column_top_m.is_finite() {
            cfg.ring_column_top_m.max(origin_m.z)
        } else {
            origin_m.z + FALLBACK_COLUMN_HEIGHT_M
        }
    });
    let mut clusters = Vec::new();
    let wraps = scan.azimuth_wraps && n_az > 2;
    // Whether the ring index grows upward (the rings' order is the sensor's).
    let up_is_higher = beams[(n_ring - 1) * n_az].dir_world.z >= beams[0].dir_world.z;
    // The seeds in beam order: each unlabelled point the fills before it left.
    let mut next_seed = 0;
    while let Some(seed) = next_unlabeled(&s.label, next_seed) {
        next_seed = seed + 1;
        let id = clusters.len() as u32;
        s.label[seed] = id;
        s.stack.clear();
        s.stack
            .push((seed as u32, (seed / n_az) as u32, (seed % n_az) as u32));
        s.members.clear();
        while let Some((i, ring, az)) = s.stack.pop() {
            let (i, ring, az) = (i as usize, ring as usize, az as usize);
            let (pi, ri) = grid.point(i);
            let here = Here { id, pi, ri };
            let mut flags = 0u8;
            // The neighbours left, right, down and up, in that order (the
            // order the cluster's members come in); a missing one at the
            // grid's edge says what lies beyond it.
            let az_sc = s.az_sc[ring];
            let side_edge = F_CUT | F_SIDE_CUT;
            let left = if az > 0 {
                Some((i - 1, az - 1))
            } else if wraps {
                Some((i + n_az - 1, n_az - 1))
            } else {
                None
            };
            flags |= match left {
                Some((j, az_j)) => {
                    grid.neighbour(&here, j, (ring, az_j), az_sc, &mut s.label, &mut s.stack)
                }
                None => F_BOUNDARY | side_edge,
            };
            let right = if az + 1 < n_az {
                Some((i + 1, az + 1))
            } else if wraps {
                Some((i + 1 - n_az, 0))
            } else {
                None
            };
            flags |= match right {
                Some((j, az_j)) => {
                    grid.neighbour(&here, j, (ring, az_j), az_sc, &mut s.label, &mut s.stack)
                }
                None => F_BOUNDARY | side_edge,
            };
            flags |= if ring > 0 {
                grid.neighbour(
                    &here,
                    i - n_az,
                    (ring - 1, az),
                    s.el_sc[ring - 1],
                    &mut s.label,
                    &mut s.stack,
                )
            } else {
                F_BOUNDARY | if up_is_higher { F_BOTTOM } else { F_TOP }
            };
            flags |= if ring + 1 < n_ring {
                grid.neighbour(
                    &here,
                    i + n_az,
                    (ring + 1, az),
                    s.el_sc[ring],
                    &mut s.label,
                    &mut s.stack,
                )
            } else {
                F_BOUNDARY | if up_is_higher { F_TOP } else { F_BOTTOM }
            };
            s.members.push(Member {
                // A one-ring scan's point stands for a column at the sensor's
                // altitude, wherever the tilted ring met it.
                pos_m: if column_top_m.is_some() {
                    DVec3::new(pi.x, pi.y, origin_m.z)
                } else {
                    pi
                },
                range_m: ri,
                ring: ring as u32,
                az: az as u32,
                flags,
            });
        }
        clusters.push(build_cluster(
            cfg,
            s,
            origin_m,
            band,
            (max_az_chord, max_el_chord),
            column_top_m,
        ));
    }
    (clusters, corrupt)
}

/// The first beam at or after `from` whose label is UNLABELED. Blocks of
/// labels are tested whole (a loop without an early exit, which the compiler
/// vectorizes), and only a block with one is searched beam by beam: most
/// beams of a scan are ground or no return.
fn next_unlabeled(label: &[u32], from: usize) -> Option<usize> {
    const BLOCK: usize = 32;
    let rest = label.get(from..)?;
    let has = |block: &[u32]| block.iter().fold(false, |any, &l| any | (l == UNLABELED));
    let mut blocks = rest.chunks_exact(BLOCK);
    let mut start = from;
    for block in blocks.by_ref() {
        if has(block) {
            return block
                .iter()
                .position(|&l| l == UNLABELED)
                .map(|k| start + k);
        }
        start += BLOCK;
    }
    blocks
        .remainder()
        .iter()
        .position(|&l| l == UNLABELED)
        .map(|k| start + k)
}

/// The cluster of `s.members`; with `column_top_m` (a one-ring scan) each
/// point also stands for a column from the ground up to that height, carried
/// by two points that are not cut (its foot at z = 0 and its top), while the
/// cluster's bounds stay those of the ring.
fn build_cluster(
    cfg: &PerceptionConfig,
    s: &mut Scratch,
    origin_m: DVec3,
    band_m: f64,
    chords: (f64, f64),
    column_top_m: Option<f64>,
) -> Cluster {
    let count = s.members.len();
    let mut sum = DVec3::ZERO;
    let mut range_sum = 0.0;
    let mut nearest = (f64::INFINITY, 0usize);
    let mut n_contact = 0usize;
    let mut side_cut = false;
    // Per axis: extremes over all points and over the points not cut, with
    // the members that reach them (kept when thinning).
    let mut lo = [(f64::INFINITY, usize::MAX); 3];
    let mut hi = [(f64::NEG_INFINITY, usize::MAX); 3];
    let mut lo_known = [(f64::INFINITY, usize::MAX); 3];
    let mut hi_known = [(f64::NEG_INFINITY, usize::MAX); 3];
    // A point on the top (bottom) ring stands for the obstacle going on
    // upward (downward) beyond the field of view: a cut point one ring
    // spacing above (below) it, where the next ring would have looked,
    // carries that, so that the point itself still gives a known extent
    // sideways (for a 2-D lidar every point is on both).
    // (Nothing is below the ground.)
    let virtual_z = |m: &Member, sign: f64| (m.pos_m.z + sign * m.range_m * chords.1).max(0.0);
    for (i, m) in s.members.iter().enumerate() {
        if column_top_m.is_some() {
            // The column's top and foot are not cut: nothing virtual here.
        } else if m.flags & F_TOP != 0 {
            let z = virtual_z(m, 1.0);
            if z > hi[2].0 {
                hi[2] = (z, usize::MAX);
            }
        }
        if m.flags & F_BOTTOM != 0 {
            let z = virtual_z(m, -1.0);
            if z < lo[2].0 {
                lo[2] = (z, usize::MAX);
            }
        }
        let p = m.pos_m.to_array();
        sum += m.pos_m;
        range_sum += m.range_m;
        if m.range_m < nearest.0 {
            nearest = (m.range_m, i);
        }
        n_contact += usize::from(m.flags & F_CONTACT != 0 && column_top_m.is_none());
        side_cut |= m.flags & F_SIDE_CUT != 0;
        let known = m.flags & F_CUT == 0;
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
        if let Some(m) = s.members.get_mut(i) {
            m.flags |= F_KEEP;
        }
    }
    s.members[nearest.1].flags |= F_KEEP;
    let centroid_m = sum / count as f64;
    let mean_range = range_sum / count as f64;
    let spacing_m = (mean_range * chords.0, mean_range * chords.1);

    // Thin: keep the points that carry the shape (the cluster's boundary in
    // the beam grid, which holds its silhouette and its cut points; the
    // nearest point; the extremes) and a sub-lattice of the rest: every
    // `stride`-th beam in both directions, and near the drone's altitude,
    // where the corridor test needs them, at about BAND_SPACING_M. Strides
    // are powers of two, so that the lattice tests are bit masks.
    let cap = cfg.max_points_per_cluster.max(1);
    let stride_mask = if count <= cap {
        0
    } else {
        ((2.0 * count as f64 / cap as f64).sqrt().ceil() as u32)
            .max(2)
            .next_power_of_two()
            - 1
    };
    let pow2_floor = |x: f64| -> u32 {
        // Truncating cast: floor, saturating, NaN to 0.
        let k = (x as u32).clamp(1, 64);
        1 << (31 - k.leading_zeros())
    };
    let mut points = Vec::with_capacity(if stride_mask == 0 { count } else { 2 * cap } + n_contact);
    for m in &s.members {
        let (ring, az, f) = (m.ring, m.az, m.flags);
        let keep = stride_mask == 0
            || f & (F_BOUNDARY | F_KEEP) != 0
            || (ring & stride_mask == 0 && az & stride_mask == 0)
            || ((m.pos_m.z - origin_m.z).abs() <= band_m && {
                let el = s
                    .el_chord
                    .get(ring as usize)
                    .copied()
                    .unwrap_or(FALLBACK_BEAM_ANGLE_RAD);
                let spacing_per_m = BAND_SPACING_M / m.range_m;
                let k_az = pow2_floor(spacing_per_m / s.az_chord[ring as usize]);
                let k_el = pow2_floor(spacing_per_m / el);
                ring & (k_el - 1) == 0 && az & (k_az - 1) == 0
            });
        if !keep {
            continue;
        }
        points.push(SurfacePoint {
            pos_m: m.pos_m,
            cut: f & F_CUT != 0,
        });
        if let Some(top) = column_top_m {
            for z in [0.0, top] {
                points.push(SurfacePoint {
                    pos_m: DVec3::new(m.pos_m.x, m.pos_m.y, z),
                    cut: false,
                });
            }
            continue;
        }
        for (flag, sign) in [(F_TOP, 1.0), (F_BOTTOM, -1.0)] {
            if f & flag != 0 {
                points.push(SurfacePoint {
                    pos_m: DVec3::new(m.pos_m.x, m.pos_m.y, virtual_z(m, sign)),
                    cut: true,
                });
            }
        }
        if f & F_CONTACT != 0 {
            points.push(SurfacePoint {
                pos_m: DVec3::new(m.pos_m.x, m.pos_m.y, 0.0),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `next_unlabeled` finds what a plain search finds: across block
    /// boundaries, in the remainder, at the ends and past them.
    #[test]
    fn the_next_seed_is_the_first_unlabelled_beam_at_or_after_the_start() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut draw = |n: u64| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) % n
        };
        for len in [0usize, 1, 31, 32, 33, 64, 95, 200] {
            for _ in 0..20 {
                // Mostly ground or no return, a few points (as in a scan).
                let label: Vec<u32> = (0..len)
                    .map(|_| match draw(10) {
                        0 => UNLABELED,
                        1..=4 => GROUND,
                        5 => 3,
                        _ => NO_RETURN,
                    })
                    .collect();
                for from in 0..=len + 2 {
                    let plain = (from..len).find(|&i| label[i] == UNLABELED);
                    assert_eq!(next_unlabeled(&label, from), plain, "len {len} from {from}");
                }
            }
        }
    }
}
