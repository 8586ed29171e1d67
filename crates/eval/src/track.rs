//! The follow track (the curve the true follow point traces over a run) and
//! the drone's track offset from it, split in the follow frame.

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::closest_on_segment;
use escapefield_sim::log::RunLog;
use glam::DVec3;

/// Horizontal segment length below which a segment gives no direction, m.
const MIN_SEGMENT_M: f64 = 1e-6;

/// The follow track: a polyline through the logged true follow points.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowTrack {
    points_m: Vec<DVec3>,
    headings_rad: Vec<f64>,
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
        FollowTrack {
            points_m,
            headings_rad,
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
        let mut best = (f64::INFINITY, 0usize, 0.0f64, self.points_m[0]);
        for s in 0..n - 1 {
            let (f, q) = closest_on_segment(p_m, self.points_m[s], self.points_m[s + 1]);
            let dist2 = (p_m - q).length_squared();
            if dist2 < best.0 {
                best = (dist2, s, f, q);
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
}
