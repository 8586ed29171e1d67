//! The follow track (the curve the true follow point traces over a run) and
//! the drone's track offset from it, split in the follow frame.

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::closest_on_segment;
use escapefield_sim::log::RunLog;
use glam::DVec3;

/// Horizontal segment length below which a segment gives no direction, m.
const MIN_SEGMENT_M: f64 = 1e-6;

/// Segments per block of the nearest-point search.
const BLOCK_SEGMENTS: usize = 32;

/// Relative (and absolute, m²) slack before a block is skipped by the
/// nearest-point search.
const PRUNE_SLACK: f64 = 1e-9;

/// The follow track: a polyline through the logged true follow points.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowTrack {
    points_m: Vec<DVec3>,
    headings_rad: Vec<f64>,
    /// Per block of `BLOCK_SEGMENTS` segments, the bounds of its points, m.
    blocks_m: Vec<(DVec3, DVec3)>,
}

/// The point of the track nearest to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// The nearest point of the track, m.
    pub point_m: DVec3,
    /// Index of the segment (from point `segment` to `segment + 1`) it lies on.
    pub segment: usize,
    /// Fraction of the way along that segment, in [0, 1].
    pub fraction: f64,
    /// The follow frame there: the track's horizontal direction, or the GME
    /// heading where the track does not move horizontally.
    pub frame: FollowFrame,
}

/// A position's displacement from its nearest track point, in the follow frame there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOffset {
    /// The nearest track point.
    pub nearest: TrackPoint,
    /// Along the track direction, m (non-zero only beyond the track's ends or at corners).
    pub along_m: f64,
    /// Sideways, left positive, m.
    pub sideways_m: f64,
    /// Vertical, up positive, m.
    pub vertical_m: f64,
}

impl FollowTrack {
    /// The track of points `points_m` (m) with the GME heading at each (rad).
    /// Missing headings count as 0 (east).
    pub fn new(points_m: Vec<DVec3>, headings_rad: Vec<f64>) -> Self {
        let mut headings_rad = headings_rad;
        headings_rad.resize(points_m.len(), 0.0);
        let segments = points_m.len().saturating_sub(1);
        let blocks_m = (0..segments.div_ceil(BLOCK_SEGMENTS))
            .map(|b| {
                let first = b * BLOCK_SEGMENTS;
                let last = (first + BLOCK_SEGMENTS).min(segments);
                points_m[first..=last]
                    .iter()
                    .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
                        (lo.min(p), hi.max(p))
                    })
            })
            .collect();
        FollowTrack {
            points_m,
            headings_rad,
            blocks_m,
        }
    }

    /// The track of a run's logged true follow points (`follow_m`) and GME headings.
    pub fn from_log(log: &RunLog) -> Self {
        Self::new(
            log.rows.iter().map(|r| r.follow_m).collect(),
            log.rows.iter().map(|r| r.gme_heading_rad).collect(),
        )
    }

    /// The track's points, m.
    pub fn points_m(&self) -> &[DVec3] {
        &self.points_m
    }

    /// Whether the track has no point.
    pub fn is_empty(&self) -> bool {
        self.points_m.is_empty()
    }

    /// The follow frame on segment `s` (between points `s` and `s + 1`) near its
    /// end `fraction` of the way.
    fn frame_on(&self, s: usize, fraction: f64) -> FollowFrame {
        let a = self.points_m[s];
        let b = self.points_m.get(s + 1).copied().unwrap_or(a);
        let d = b - a;
        if d.x.hypot(d.y) > MIN_SEGMENT_M {
            FollowFrame::from_heading(d.y.atan2(d.x))
        } else {
            let k = if fraction > 0.5 && s + 1 < self.headings_rad.len() {
                s + 1
            } else {
                s
            };
            FollowFrame::from_heading(self.headings_rad[k])
        }
    }

    /// The track point nearest to `p_m` (the first such on ties); `None` for an empty track.
    pub fn nearest(&self, p_m: DVec3) -> Option<TrackPoint> {
        let n = self.points_m.len();
        if n == 0 {
            return None;
        }
        if n == 1 {
            return Some(TrackPoint {
                point_m: self.points_m[0],
                segment: 0,
                fraction: 0.0,
                frame: self.frame_on(0, 0.0),
            });
        }
        // Blocks of segments in order; a block whose bounds lie farther
        // than a point of the track already known (the first point of each
        // block bounds the answer) holds no nearer point and no tie, and is
        // skipped (with a slack far above rounding): the answer is that of
        // the plain search.
        let bound2 = self
            .points_m
            .iter()
            .step_by(BLOCK_SEGMENTS)
            .take(self.blocks_m.len())
            .map(|&first| (p_m - first).length_squared())
            .fold(f64::INFINITY, f64::min);
        let mut best = (f64::INFINITY, 0usize, 0.0f64, self.points_m[0]);
        for (b, &(lo, hi)) in self.blocks_m.iter().enumerate() {
            let gap = (lo - p_m).max(p_m - hi).max(DVec3::ZERO);
            let limit2 = bound2.min(best.0);
            if gap.length_squared() > limit2 * (1.0 + PRUNE_SLACK) + PRUNE_SLACK {
                continue;
            }
            let first = b * BLOCK_SEGMENTS;
            for s in first..(first + BLOCK_SEGMENTS).min(n - 1) {
                let (f, q) = closest_on_segment(p_m, self.points_m[s], self.points_m[s + 1]);
                let dist2 = (p_m - q).length_squared();
                if dist2 < best.0 {
                    best = (dist2, s, f, q);
                }
            }
        }
        let (_, segment, fraction, point_m) = best;
        Some(TrackPoint {
            point_m,
            segment,
            fraction,
            frame: self.frame_on(segment, fraction),
        })
    }

    /// The track offset of `p_m`; `None` for an empty track.
    pub fn offset(&self, p_m: DVec3) -> Option<TrackOffset> {
        let nearest = self.nearest(p_m)?;
        let d = nearest.frame.to_frame(p_m - nearest.point_m);
        Some(TrackOffset {
            nearest,
            along_m: d.x,
            sideways_m: d.y,
            vertical_m: d.z,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_of_a_point_left_and_above_a_straight_east_track() {
        let track = FollowTrack::new(
            vec![DVec3::new(0.0, 0.0, 10.0), DVec3::new(100.0, 0.0, 10.0)],
            vec![0.0, 0.0],
        );
        let o = track.offset(DVec3::new(40.0, 3.0, 12.0)).unwrap();
        assert!((o.nearest.point_m - DVec3::new(40.0, 0.0, 10.0)).length() < 1e-12);
        assert!((o.sideways_m - 3.0).abs() < 1e-12);
        assert!((o.vertical_m - 2.0).abs() < 1e-12);
        assert!(o.along_m.abs() < 1e-12);
    }

    #[test]
    fn a_north_track_has_west_on_its_left() {
        let track = FollowTrack::new(
            vec![DVec3::new(0.0, 0.0, 10.0), DVec3::new(0.0, 50.0, 10.0)],
            vec![0.0, 0.0],
        );
        let o = track.offset(DVec3::new(-2.0, 20.0, 10.0)).unwrap();
        assert!((o.sideways_m - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_standing_track_uses_the_gme_heading() {
        let h = std::f64::consts::FRAC_PI_2;
        let track = FollowTrack::new(vec![DVec3::new(0.0, 0.0, 10.0); 3], vec![h; 3]);
        // heading north: left is west
        let o = track.offset(DVec3::new(-4.0, 0.0, 10.0)).unwrap();
        assert!((o.sideways_m - 4.0).abs() < 1e-12);
    }

    /// The block search gives the plain search's answer (the first nearest
    /// segment on ties, bit for bit) on long tracks that wander, double back,
    /// stand still and repeat points, for queries near and far.
    #[test]
    fn nearest_is_the_first_nearest_of_every_segment() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in 0..6 {
            let mut p = DVec3::new(0.0, 0.0, 10.0);
            let mut points = Vec::new();
            for k in 0..(50 + 300 * round) {
                match k % 97 {
                    // Standing still, then doubling back over the same points.
                    0..=4 => {}
                    5..=20 if k > 40 => p = points[k - 30],
                    _ => p += DVec3::new(next() * 4.0 - 1.0, next() * 4.0 - 2.0, 0.0),
                }
                points.push(p);
            }
            let track = FollowTrack::new(points.clone(), vec![0.0; points.len()]);
            for q in 0..400 {
                let spread = if q % 2 == 0 { 5.0 } else { 400.0 };
                let base = points[(next() * points.len() as f64) as usize % points.len()];
                let p_m = base + DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * spread;
                let mut want = (f64::INFINITY, 0usize, 0.0f64, points[0]);
                for s in 0..points.len() - 1 {
                    let (f, q) = closest_on_segment(p_m, points[s], points[s + 1]);
                    let d2 = (p_m - q).length_squared();
                    if d2 < want.0 {
                        want = (d2, s, f, q);
                    }
                }
                let got = track.nearest(p_m).unwrap();
                assert_eq!(
                    (got.segment, got.fraction.to_bits(), got.point_m),
                    (want.1, want.2.to_bits(), want.3),
                    "query {p_m}"
                );
            }
        }
    }
}
